"""The registry of family kinds and the one front door for verdicts (issue 18, items 1 and 3)."""

from fractions import Fraction

import pytest

import kharitonov_ude as ku
from kharitonov_ude import SpecError
from kharitonov_ude.families._kinds import (
    FAMILY_KIND,
    ModelKind,
    counted,
    family_of,
    kind_named,
    kind_of,
    register_kind,
    registered_kinds,
    require_analysis,
)
from kharitonov_ude.stability._routh import hurwitz_exact

EXAMPLES = "examples/"


def models():
    """One model of every registered kind, with the name its spec reports."""
    return {
        "ude": ku.example("servo"),
        "parametric_ude": ku.load_spec(EXAMPLES + "servo-physical.toml").parametric,
        "interval": ku.example("bck-6.1"),
        "interval_plant": ku.load_spec(EXAMPLES + "gkt-loop.toml").loop,
        "parametric_loop": ku.ParametricPlantLoop([2, 1], [0, 1], "K", "J s^2 + c s + 1",
                                                  {"K": (1, 2), "J": (0.5, 1), "c": (2, 3)}),
        "affine_polynomial": ku.load_spec(EXAMPLES + "polytope-edges.toml").polytope,
        "parametric_polynomial": ku.UncertainPolynomial("(s + a)(s + b)(s + 1) + 1/2", {"a": (1, 2), "b": (1, 2)}),
    }


def test_every_model_class_has_one_registered_kind():
    found = {key: kind_of(model) for key, model in models().items()}
    assert {key: kind.key for key, kind in found.items()} == {key: key for key in found}
    assert {k.key for k in registered_kinds()} == set(found) | {"family"}
    for model in models().values():
        assert kind_of(model.family() if not kind_of(model).has_T else model.family()) is FAMILY_KIND


def test_the_kind_names_what_the_spec_and_the_verdict_call_it():
    # the kind's name is Spec.kind and RobustVerdict.kind; its spec_attribute is where the Spec holds it
    for name in ("servo.toml", "servo-physical.toml", "gkt-loop.toml", "polytope-edges.toml", "schur-interval.toml"):
        spec = ku.load_spec(EXAMPLES + name)
        kind = kind_of(spec.target)
        assert kind.name == spec.kind
        assert getattr(spec, kind.spec_attribute) is spec.target
        assert ku.check(spec.target).kind == spec.kind


def test_a_key_is_registered_once():
    with pytest.raises(SpecError, match="registered already"):
        register_kind(object, ModelKind("interval", "x", "a thing", "target", ()))
    assert kind_named("interval").display == "an interval polynomial"


def test_kinds_with_a_filter_time_constant_are_the_ude_loops():
    assert {k.key for k in registered_kinds() if k.has_T} == {"ude", "parametric_ude"}
    assert {k.key for k in registered_kinds() if k.supports("t_range")} == {"ude", "parametric_ude"}
    assert {k.key for k in registered_kinds() if k.supports("worst_case")} == {"ude", "interval_plant"}


def test_a_refused_analysis_is_one_line_naming_the_kind_and_what_it_supports():
    with pytest.raises(SpecError) as err:
        require_analysis("--t-range", models()["interval_plant"], "t_range")
    message = str(err.value)
    assert "\n" not in message and "holds a fixed-controller loop" in message and "--worst-case" in message


def test_counts_of_one_take_the_singular():
    assert [counted(n, "edge") for n in (0, 1, 2)] == ["0 edges", "1 edge", "2 edges"]


# -- the front door ------------------------------------------------------------


def test_check_gives_the_same_counterexample_for_an_interval_polynomial_and_its_family():
    # s^2 + [-1, 2] s + [1, 2]: K1 = 1 - s + s^2 is not Hurwitz (negative s coefficient).  Before issue 18,
    # check(p) dropped counterexample_coefficients and check(p.family()) kept them.
    p = ku.IntervalPolynomial([1, -1, 1], [2, 2, 1])
    direct, via_family = ku.check(p), ku.check(p.family())
    assert direct.counterexample_coefficients == via_family.counterexample_coefficients
    assert direct.counterexample == via_family.counterexample == direct.counterexample_coefficients
    assert not hurwitz_exact([Fraction(c) for c in direct.counterexample_coefficients])
    assert ku.check_interval_polynomial(p).counterexample_coefficients == direct.counterexample_coefficients
    assert direct.to_dict() == via_family.to_dict()


def test_check_takes_T_for_a_ude_design():
    # first-order example: x' = f x + u, f in [0.5, 2], am = 1: robustly stable iff T < 1 (its admissible T)
    design = ku.example("first-order")
    assert ku.check(design, T=0.5).robustly_stable
    stiff = ku.check(design, T=2.0)
    assert not stiff.robustly_stable
    assert stiff == ku.check_design(design, T=2.0) == ku.check(design.with_T(2.0))


def test_check_takes_T_for_a_ude_design_in_physical_parameters():
    design = models()["parametric_ude"]
    assert ku.check(design, T=0.02).to_dict() == ku.check(design.with_T(0.02)).to_dict()


def test_check_refuses_T_for_a_kind_without_one():
    for key in ("interval", "interval_plant", "affine_polynomial", "parametric_polynomial"):
        model = models()[key]
        with pytest.raises(SpecError, match=f"^T: {kind_of(model).display} has no filter time constant T"):
            ku.check(model, T=0.1)
    with pytest.raises(SpecError, match="^T: a family model has no filter time constant"):
        ku.check(ku.example("servo").family(), T=0.1)


def test_check_of_a_design_without_T_says_which_key_is_missing():
    with pytest.raises(SpecError, match=r"^controller.T: missing required key \(a robustness check needs"):
        ku.check(ku.example("servo").with_T(None))


def test_check_passes_dask_on_to_the_segments_of_a_ude_design(monkeypatch):
    # A UDE design whose test set has segments (third-order filter, shared/notes/families-math.md, 1.4):
    # before issue 18, check(design, dask=...) went to check_design and decided them without dask.
    from kharitonov_ude import _parallel

    calls = []

    def serial(fn, chunks, dask=None):
        calls.append(dask)
        return [fn(*chunk) for chunk in chunks]

    monkeypatch.setattr(_parallel, "map_chunks", serial)
    plant = ku.IntervalPlant([0, 0], [-42583 / 2050, -22153 / 410], [-78927 / 10250, -22153 / 410], b=2000.0)
    design = ku.UDEDesign(plant, ku.ReferenceModel([1, 2], 1), k=[-0.3, -0.2], T=0.1, filter_num=[1],
                          filter_den=[1, 3, 3, 1], b_nominal=41.0)
    assert design.family().method == "segments"
    with_dask = ku.check(design, dask="sentinel")
    assert all(v.hurwitz for v in with_dask.vertices)  # so the segments are decided (between Hurwitz ends)
    assert calls == ["sentinel"]
    assert with_dask == ku.check(design)


def test_check_passes_budget_on_to_the_mapping_test():
    lag = ku.load_spec(EXAMPLES + "servo-lag.toml").parametric
    small = ku.check(lag, budget=3)
    assert small.method == "mapping" and small.mapping["budget"] == 3 and small.mapping["boxes"] <= 3
    assert ku.check(lag.family(), budget=3).to_dict() == {**small.to_dict(), "warnings": []}


def test_the_aliases_are_the_front_door():
    design = ku.example("servo")
    assert ku.check_design(design) == ku.check(design)
    assert ku.check_family(design.family()) == ku.check(design.family())
    p = ku.example("bck-6.1")
    assert ku.check_interval_polynomial(p) == ku.check(p)


def test_family_of_is_the_family_of_every_kind():
    for model in models().values():
        fam = family_of(model)
        assert kind_of(fam) is FAMILY_KIND
        assert family_of(fam) is fam


def test_a_new_kind_describes_its_members_through_the_registry():
    # A kind added outside the package: its family's members are shown by its own member_json, and
    # check, the messages and family_of take it with no other change (the protocol of docs/architecture.md).
    from dataclasses import dataclass, replace

    from kharitonov_ude.families import _kinds

    @dataclass(frozen=True)
    class Shifted:  # s^2 + s + c, c in [lo, hi]: Hurwitz iff c > 0
        lo: float
        hi: float

        def family(self):
            fam = ku.IntervalPolynomial([self.lo, 1, 1], [self.hi, 1, 1]).family()
            return replace(fam, kind="shifted")

    kind = ModelKind("shifted", "shifted", "a shifted quadratic", "target", ("shifted",),
                     member_json=lambda family, q: {"c": q[0]})
    register_kind(Shifted, kind)
    try:
        verdict = ku.check(Shifted(-1.0, 1.0))
        assert verdict.robustly_stable is False and verdict.kind == "shifted"
        assert verdict.to_dict()["counterexample"] == {"coefficients": [-1.0, 1.0, 1.0], "c": -1.0}
        with pytest.raises(SpecError, match="^T: a shifted quadratic has no filter time constant"):
            ku.check(Shifted(1.0, 2.0), T=0.1)
        assert _kinds.describe_target(Shifted(1.0, 2.0)) == "a shifted quadratic"
    finally:
        _kinds.unregister_kind(Shifted)
    assert kind_of(Shifted(1.0, 2.0)) is None
