"""Synthesis designs for performance by default (issue 12, item 4).

Unless told otherwise ``synthesize`` requires the decay rate alpha = half the
slowest real part of the reference model's poles, reports the exact decay
rate and the damping ratio of the result, warns when the family is slower than
the reference model, and accepts a damping requirement ``zeta``.  ``alpha=0``
gives the earlier behaviour (robust stability only).
"""

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import (
    IntervalPlant,
    KharitonovWarning,
    ReferenceModel,
    UDEDesign,
    check_design,
    decay_rate,
    example,
    load_spec,
    sample_members,
    synthesize,
)
from kharitonov_ude.cli._cli import main
from kharitonov_ude.analysis._montecarlo import damping_of_rows
from kharitonov_ude.synthesis._performance import (
    damping_ratio,
    default_alpha,
    reference_decay_rate,
)

SOFT_SPEC = "examples/soft-servo.toml"


def quiet(**kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", KharitonovWarning)
        return synthesize(**kwargs)


# ----------------------------------------------------------------------------
# the default requirement
# ----------------------------------------------------------------------------


def test_default_synthesis_of_the_soft_servo_decays_at_half_the_reference_rate():
    # issue 12, "done when": the default --synthesize on the servo with the softened spring box
    # (f in [-100, 425] x [-15, 25]) returns a design whose family decays at least at half the
    # reference model's rate.  Pm = s^2 + 10 s + 25 = (s + 5)^2: rate 5, so alpha = 2.5.
    design = load_spec(SOFT_SPEC).design
    assert design.plant.f_lower == (-100.0, -15.0) and design.plant.f_upper == (425.0, 25.0)
    with pytest.warns(KharitonovWarning, match="slower than the reference model"):
        result = synthesize(design)
    assert result.alpha == 2.5 and result.alpha_default and result.reference_decay_rate == 5.0
    assert result.robustly_stable and check_design(result.design).robustly_stable
    assert decay_rate(result.design) >= 2.5 and result.decay_rate == decay_rate(result.design)
    # the T reported is where the decay rate reaches 2.5: just above it the family is slower
    assert decay_rate(result.design.with_T(result.T * (1 + 1e-5))) < 2.5 <= decay_rate(
        result.design.with_T(result.T * (1 - 1e-5)))
    # independently: sampled members have every root left of -2.5
    roots = ku.sample_roots(result.design, 5000, seed=4)
    assert roots.real.max() < -2.5
    text = result.report(symbolic=False)
    assert "the default: half the reference model's 5" in text and "decay rate at T" in text
    assert "damping ratio at T" in text and "warning: the family decays at rate" in text


def test_default_alpha_from_the_reference_model():
    assert reference_decay_rate(example("servo")) == 5.0 and default_alpha(example("servo")) == 2.5
    # Pm = s^2 + 3 s + 2 = (s + 1)(s + 2): the slowest pole is -1
    design = UDEDesign(IntervalPlant([0.0, 0.0], [0.0, 0.0], [1.0, 1.0]), ReferenceModel([2.0, 3.0]))
    assert reference_decay_rate(design) == pytest.approx(1.0) and default_alpha(design) == pytest.approx(0.5)
    # a reference model that is not Hurwitz gets no default requirement
    unstable = UDEDesign(IntervalPlant([0.0, 0.0], [0.0, 0.0], [4.0, 2.0]), ReferenceModel([-1.0, -1.0]))
    assert default_alpha(unstable) == 0.0
    result = quiet(design=unstable, k_bound=20.0)
    assert result.alpha is None and not result.alpha_default and result.to_dict()["alpha_required"] == 0.0


def test_alpha_zero_is_the_earlier_synthesis():
    # hand-derived optima of the synthesis without a decay rate (tests/test_synthesis.py derives them):
    r = quiet(design=example("first-order"), k_bound=0.5, alpha=0)
    assert (r.k, r.T, r.alpha, r.alpha_default) == ((0.5,), 2.0, None, False)
    soft = load_spec(SOFT_SPEC).design
    r = quiet(design=soft, k_bound=20.0, alpha=0)
    assert r.k == (20.0, 20.0) and r.T == pytest.approx((35 + math.sqrt(2215)) / 165, rel=1e-12)
    assert "no decay rate (alpha = 0)" in r.report(symbolic=False)
    # ... and the default asks for more: a faster family, a faster filter
    d = quiet(design=soft, k_bound=20.0)
    assert d.decay_rate >= 2.5 > r.decay_rate and d.T < r.T


def test_every_result_reports_its_decay_rate_and_damping_ratio():
    r = quiet(design=example("first-order"), k_bound=0.5, alpha=0)
    assert r.decay_rate == decay_rate(r.design)
    assert r.damping_ratio == damping_ratio(r.design).value and r.damping_certified is True
    data = r.to_dict()
    assert data["decay_rate"] == r.decay_rate and data["damping_ratio"] == r.damping_ratio
    assert data["damping_ratio_certified"] is True and data["zeta_required"] is None
    json.dumps(r.to_dict(full=True))


def test_no_warning_when_the_family_is_as_fast_as_the_reference():
    # Maximising T drives the decay rate down to what is required; asking for the reference model's
    # own rate (Pm = s + 1: rate 1) leaves nothing to warn about.
    with warnings.catch_warnings():
        warnings.simplefilter("error", KharitonovWarning)
        r = synthesize(example("first-order"), k_bound=5.0, alpha=1.0)
    assert r.decay_rate >= r.reference_decay_rate == 1.0 and not r.warnings


# ----------------------------------------------------------------------------
# damping
# ----------------------------------------------------------------------------


def test_damping_finds_a_minimum_inside_an_edge():
    # s^2 + a1 s + a0 on the segment (a1, a0) = (1 + 2 l, 1 + 8 l): zeta = (1 + 2 l) / (2 sqrt(1 + 8 l)),
    # 1/2 at both ends, smallest at l = 1/4: sqrt(3)/4 (d zeta / dl = 0 <=> 2 (1 + 8 l) = 4 (1 + 2 l)).
    family = ku.AffinePolynomial([1.0, 1.0, 1.0], {"l": ((0.0, 1.0), [8.0, 2.0, 0.0])})
    r = damping_ratio(family)
    assert r.value == pytest.approx(math.sqrt(3) / 4, rel=1e-8) and r.value <= math.sqrt(3) / 4 and r.certified
    assert list(r.member) == pytest.approx([3.0, 1.5, 1.0], rel=1e-4)


def test_damping_estimate_on_a_box_corner():
    # s^2 + [1, 2] s + [1, 4]: zeta = a1 / (2 sqrt(a0)) is smallest at a1 = 1, a0 = 4: 1/4.
    family = ku.IntervalPolynomial([1.0, 1.0, 1.0], [4.0, 2.0, 1.0])
    value = damping_ratio(family).value
    assert value == pytest.approx(0.25, rel=1e-8) and value <= 0.25  # certified: on the safe side


def test_damping_of_rows_against_numpy_roots():
    rows = np.array([[2.0, 3.0, 1.0], [1.0, 0.2, 1.0], [1.0, -1.0, 1.0], [0.0, 1.0, 1.0]])
    expected = [min(-r.real / abs(r) if abs(r) > 0 else 0.0 for r in np.roots(p[::-1])) for p in rows]
    assert damping_of_rows(rows) == pytest.approx(expected)


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 4), st.lists(st.floats(0.5, 3), min_size=4, max_size=4),
       st.lists(st.floats(0.0, 1.5), min_size=4, max_size=4), st.integers(0, 1000))
def test_damping_estimate_is_never_above_any_member(m, centre_roots, widths, seed):
    # A robustly stable interval polynomial around prod (s + c_i); its smallest damping ratio over the
    # whole family is at most that of any sampled member (interior ones included), and the estimate,
    # taken on the edges (edge theorem), must not exceed the smallest sampled value.
    centre = np.polynomial.polynomial.polyfromroots([-c for c in centre_roots[:m]])
    width = np.array(widths[:m] + [0.0]) * 0.2 * np.abs(centre)
    family = ku.IntervalPolynomial(list(centre - width), list(centre + width))
    if not ku.check_interval_polynomial(family).robustly_stable:
        return
    est = damping_ratio(family).value
    members = sample_members(family, 3000, seed=seed)
    rows = np.array([list(map(float, family.family().polynomial(q))) for q in members[:300]])
    # numpy places a root of multiplicity k only to ~eps^(1/k): allow for it on the sampled side
    assert est <= damping_of_rows(rows).min() + 1e-6


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_zeta_requirement_is_met():
    soft = load_spec(SOFT_SPEC).design
    r = quiet(design=soft, k_bound=20.0, alpha=0, zeta=0.5)
    assert r.robustly_stable and r.zeta == 0.5
    assert damping_ratio(r.design).value >= 0.5
    # independently: the roots of sampled members and of the corners
    roots = ku.sample_roots(r.design, 5000, seed=5)
    assert np.min(-roots.real / np.abs(roots)) >= 0.5 - 1e-9
    # T is where the (estimated) damping ratio reaches 0.5
    assert damping_ratio(r.design.with_T(r.T * (1 + 1e-4))).value < 0.5
    assert "damping ratio >= 0.5" in r.report(symbolic=False)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_cli_zeta_and_the_new_json_keys(capsys):
    code = main([SOFT_SPEC, "--synthesize", "--k-bound", "20", "--zeta", "0.5", "--json"])
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert code == 0 and data["zeta_required"] == 0.5 and data["damping_ratio"] >= 0.5
    assert data["alpha_required"] == 2.5 and data["alpha_default"] is True and data["decay_rate"] >= 2.5
    assert data["robustly_stable"] is True and set(data) >= {"k", "T", "robustly_stable", "status"}
    assert main(["--example", "servo", "--zeta", "0.5"]) == 2
    assert "need --synthesize" in capsys.readouterr().err
