"""Gain synthesis on UDE loops written in physical parameters (issue 14, item 4).

Every design returned is checked here independently of the package's exact
tests: numpy roots of a dense grid of members of the parameter box (corners
included) at ``(k, T_design)``, and, just beyond the reported supremum
``T (1 + 1e-3)``, a member that fails (unstable, or slower than the required
decay rate) - so ``T`` really is the boundary.
"""

from __future__ import annotations

import itertools
import math
import json
import time
import warnings
from fractions import Fraction

import numpy as np
import pytest

import kharitonov_ude as ku
from kharitonov_ude._errors import SpecError
from kharitonov_ude.analysis._parametric_check import mapping_verdict, shifted
from kharitonov_ude.cli._cli import main
from kharitonov_ude.spec._spec import load_spec
from kharitonov_ude.synthesis._testset import test_set as build_test_set

pytest.importorskip("cvxpy")

REF = ku.ReferenceModel([25, 10], 25)  # Pm = (s + 5)^2
SERVO = "J*s^2 + bs*s + ks"


def servo(J=(3.6e-4, 4.4e-4), bs=(0.0, 0.01), ks=(0.0, 0.17)):
    """The paper's servo in its physical parameters, the paper's controller (Pa = s^2, b0 = 2500)."""
    return ku.ParametricUDEDesign(SERVO, {"J": J, "bs": bs, "ks": ks}, REF, a=[0, 0], b_nominal=2500)


def quiet(f, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ku.KharitonovWarning)
        return f(*args, **kwargs)


def grid_members(model, T, points=7):
    """Pc at (k, T) of every point of a points^d grid of the box (corners included), floats, lowest power first."""
    fam = model.with_T(T).family()
    axes = [np.linspace(lo, hi, points) if lo != hi else np.array([lo]) for lo, hi in zip(fam.lower, fam.upper)]
    Q = np.array(list(itertools.product(*axes)))
    return Q, fam.polynomials(Q)


def max_real_parts(P):
    return np.array([np.roots(p[::-1]).real.max() for p in P])


def worst_grid_real_part(model, T, points=7):
    return max_real_parts(grid_members(model, T, points)[1]).max()


# ----------------------------------------------------------------------------
# the test set of a parametric loop
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("path", ["examples/servo-physical.toml", "examples/servo-lag.toml"])
def test_test_set_corners_are_the_members_divided_by_num(path):
    model = load_spec(path).parametric
    ts = build_test_set(model)
    k, T = np.array([3.0, 1.5]), 0.01
    pc = model.with_k(tuple(k)).characteristic(T)
    for q, row in zip(ts.corner_members, ts.at(k, T, "corners")):
        exact = [float(c) for c in pc.evaluate(list(q))]
        assert row == pytest.approx(exact, rel=1e-12)
    assert ts.hull == (path.endswith("lag.toml")) and len(ts.corners) == 2 ** len(model.names)


def test_test_set_with_an_uncertain_gain_is_divided_by_it():
    # num = K uncertain: each member is Pc / K, so the gain part is Df(T s) s^(j-1) for all of them
    model = ku.ParametricUDEDesign("s^2 + c*s + 1", {"c": (1, 2), "K": (0.5, 2)}, REF, num="K", a=[0, 0],
                                   b_nominal=1)
    ts = build_test_set(model)
    k, T = np.array([2.0, -1.0]), 0.1
    pc = model.with_k(tuple(k)).characteristic(T)
    for q, row in zip(ts.corner_members, ts.at(k, T, "corners")):
        exact = np.array([float(c) for c in pc.evaluate(list(q))]) / q[model.names.index("K")]
        assert row == pytest.approx(exact, rel=1e-12)


# ----------------------------------------------------------------------------
# a parametric loop that is exactly a canonical box: the same design
# ----------------------------------------------------------------------------


def ends(intervals) -> list[float]:
    """The ends of open intervals, an unbounded end as infinity."""
    return [math.inf if x is None else x for iv in intervals for x in iv]


def assert_guaranteed(model, k, T, T_design, alpha, backoff=0.1):
    """What the synthesis guarantees for gains ``k`` on ``model``, whatever gains the solver returned: the
    exact verdict and decay rate at ``T_design``, ``T`` the end of the widest interval of the exact set of
    ``T`` meeting the requirement at ``k``, ``T_design`` inside it with the back-off."""
    from kharitonov_ude.synthesis._requirement import decay_T_set, widest_interval

    d = model.with_k(tuple(k))
    assert quiet(ku.check, d.with_T(T_design)).robustly_stable is True
    if alpha:
        assert ku.decays_faster_than(d.with_T(T_design), alpha)
    exact = decay_T_set(d, alpha) if alpha else ku.admissible_T(d).intervals
    lo, hi = widest_interval(exact)
    assert hi == pytest.approx(T, rel=1e-12) and lo < T_design < hi
    assert T_design == pytest.approx(T / (1 + backoff), rel=1e-12)
    return exact


@pytest.mark.parametrize("kwargs", [dict(k_bound=20, alpha=0), {}])
def test_an_exact_coefficient_box_gives_the_canonical_design(kwargs):
    # The loop in parameters and its coefficient box are one family, so at the same gains they have the
    # same exact verdicts, T sets and decay rates.  The two searches need not return the same gains (the
    # SOS optimum is not unique and the solver's iterates differ between releases: cvxpy 1.9.4 with
    # clarabel 0.11.1 gave decay rates 2.6535576 and 2.6535275): each design is checked exactly in both
    # models, and the two T agree to the continuation's tolerance rel_tol = 1e-3.
    soft = servo(J=(4e-4, 4e-4), bs=(-0.006, 0.01), ks=(-0.04, 0.17))
    box = soft.coefficient_box()
    assert soft.coefficient_box_is_exact
    r = quiet(ku.synthesize, soft, **kwargs)
    c = quiet(ku.synthesize, box, **kwargs)
    assert r.status == c.status == "converged" and r.method == c.method == "vertices"
    assert r.T_exact and c.T_exact and r.requirement_T_exact and c.requirement_T_exact
    assert r.alpha == c.alpha
    for res in (r, c):
        sets = [assert_guaranteed(m, res.k, res.T, res.T_design, res.alpha) for m in (soft, box)]
        assert ends(sets[0]) == pytest.approx(ends(sets[1]), rel=1e-9)
        assert ends(res.requirement_T) == pytest.approx(ends(sets[0]), rel=1e-12)
        # decay_rate bisects to 1e-8 relative, on either model of the same family
        assert res.decay_rate == pytest.approx(ku.decay_rate(soft.with_k(res.k).with_T(res.T_design)), rel=1e-7)
        assert res.decay_rate == pytest.approx(ku.decay_rate(box.with_k(res.k).with_T(res.T_design)), rel=1e-7)
    assert r.T == pytest.approx(c.T, rel=1e-3)
    if not kwargs.get("alpha", 1):  # robust stability only: the optimum is the gain-box corner, by hand
        # T = (35 + sqrt(2215)) / 165 at k = (20, 20) (the soft servo, tests/test_synthesis.py)
        assert r.k == c.k == (20.0, 20.0)
        assert r.T == c.T == pytest.approx((35 + math.sqrt(2215)) / 165, rel=1e-12)


# ----------------------------------------------------------------------------
# J uncertain: a box in (J, bs, ks), not in the canonical coefficients
# ----------------------------------------------------------------------------


def test_soft_servo_with_uncertain_inertia_robust_stability_boundary():
    soft = servo(bs=(-0.006, 0.01), ks=(-0.04, 0.17))
    assert not soft.coefficient_box_is_exact
    r = quiet(ku.synthesize, soft, k_bound=20, alpha=0)
    box = quiet(ku.synthesize, soft.coefficient_box(), k_bound=20, alpha=0)
    assert r.status == "converged" and r.robustly_stable and r.T is not None
    assert isinstance(r.design, ku.ParametricUDEDesign) and r.design.T == r.T_design and r.design.k == r.k
    assert ku.check(r.design).robustly_stable
    # measured: T = 0.49261 for the physical family, 0.34449 for its coefficient box (both k = (20, 20))
    assert r.T >= box.T * (1 - 1e-9)
    assert worst_grid_real_part(r.design, r.T_design, 9) < 0
    assert worst_grid_real_part(r.design, r.T * (1 - 1e-3), 9) < 0
    assert worst_grid_real_part(r.design, r.T * (1 + 1e-3), 9) > 0  # an unstable member just beyond T


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("J", [(2e-4, 6e-4), (3.6e-4, 4.4e-4)])
def test_servo_with_uncertain_inertia_default_decay_rate(J):
    model = servo(J=J)
    r = quiet(ku.synthesize, model)
    box = quiet(ku.synthesize, model.coefficient_box())
    assert r.status == "converged" and r.alpha == 2.5 and r.decay_rate >= 2.5
    # measured: J in [2e-4, 6e-4]: T = 0.14963 vs 0.06200 (box); J to 10 %: 0.15388 vs 0.13536
    assert r.T >= box.T * (1 - 1e-9)
    assert ku.check(r.design).robustly_stable
    assert worst_grid_real_part(r.design, r.T_design) < -2.5
    # beyond T (the decay-rate boundary) some member is slower than 2.5: the corners hold the extremes
    # of this box family's coefficients, and the finer grid finds the member
    assert worst_grid_real_part(r.design, r.T * (1 + 1e-3), 9) > -2.5


# ----------------------------------------------------------------------------
# an actuator lag: multilinear, decided by the mapping theorem
# ----------------------------------------------------------------------------


def lag():
    return load_spec("examples/servo-lag.toml").parametric


@pytest.mark.slow  # about 2.5 s of synthesis alone, 5 s with the checks on a loaded machine
def test_actuator_lag_with_the_default_decay_rate():
    start = time.perf_counter()
    r = quiet(ku.synthesize, lag())
    seconds = time.perf_counter() - start
    assert seconds < 20  # measured 2.5 s alone
    assert r.status == "converged" and r.method == "mapping" and not r.T_exact
    assert r.alpha == 2.5 and r.decay_rate >= 2.5 and r.damping_certified
    Q, P = grid_members(r.design, r.T_design, points=5)  # the damping ratio is a lower bound over the family
    assert min(float(np.min(-z.real / np.abs(z))) for z in (np.roots(p[::-1]) for p in P)) >= r.damping_ratio - 1e-12
    v = ku.check(r.design)
    assert v.robustly_stable is True and v.method == "mapping"
    assert worst_grid_real_part(r.design, r.T_design, 5) < -2.5  # 5^4 members, the 16 corners among them
    # just beyond T (the certified lower bound, within 1e-3 of the supremum) some member decays more slowly
    # than 2.5: the mapping test's counterexample, confirmed by numpy
    fam = r.design.with_T(r.T * (1 + 2e-3)).family()
    bad = mapping_verdict(shifted(fam.characteristic, Fraction(2.5)), fam.box())
    assert bad.robustly_stable is False
    q = [float(bad.counterexample[n]) for n in fam.names]
    assert max_real_parts(fam.polynomials([q]))[0] > -2.5
    text = r.report()
    assert "mapping theorem" in text and "J tau s^4" in text


def test_actuator_lag_robust_stability_only():
    r = quiet(ku.synthesize, lag(), alpha=0)
    assert r.robustly_stable and r.method == "mapping" and r.alpha is None
    assert ku.check(r.design).robustly_stable is True
    assert worst_grid_real_part(r.design, r.T_design, 5) < 0
    if r.T is None:  # "unbounded": no T up to 2^40 T_design fails; spot-check large T by sampling
        assert r.status == "unbounded"
        for T in (1.0, 100.0):
            assert worst_grid_real_part(r.design, T, 4) < 0
    else:  # pragma: no cover - depends on the gains found
        assert worst_grid_real_part(r.design, r.T * (1 + 1e-3), 7) > 0


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_actuator_lag_robust_stability_boundary():
    r = quiet(ku.synthesize, lag(), k_bound=20, alpha=0)
    assert r.status == "converged" and r.method == "mapping" and r.k == (20.0, 20.0)
    # measured: T = 0.49300 (the soft servo without the lag, J to 10 %: 0.49261)
    assert ku.check(r.design).robustly_stable is True
    assert worst_grid_real_part(r.design, r.T_design, 5) < 0
    assert worst_grid_real_part(r.design, r.T * (1 - 1e-3), 5) < 0
    # T is the certified lower bound of admissible_T_bounds, within its tolerance 1e-3 of the supremum:
    # members are unstable just beyond that
    assert worst_grid_real_part(r.design, r.T * (1 + 2e-3), 5) > 0
    assert "certified for every T in" in r.message and "admissible_T_bounds" in r.verification


def test_decay_rate_of_a_multilinear_family_by_mapping_verdicts():
    # (s + a)(s + b), a in [1, 2], b in [3, 4]: the slowest root is -a = -1
    fam = ku.UncertainPolynomial("(s + a)(s + b)", {"a": (1, 2), "b": (3, 4)})
    assert fam.dependence == "multilinear"
    assert ku.decay_rate(fam) == pytest.approx(1.0, rel=2e-6) and ku.decay_rate(fam) <= 1.0
    from kharitonov_ude.analysis._margins import decays_faster_than

    assert decays_faster_than(fam, 0.999) and not decays_faster_than(fam, 1.0)


def test_an_affine_family_takes_its_edges():
    # c enters two coefficients of den: an affine family, decided by the edge theorem
    model = ku.ParametricUDEDesign("J*s^2 + (bs + c)*s + 10*c - 0.02", {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01),
                                   "c": (0, 0.02)}, REF, a=[0, 0], b_nominal=2500)
    r = quiet(ku.synthesize, model)
    assert r.status == "converged" and r.method == "edges" and r.T_exact and r.decay_rate >= 2.5
    assert worst_grid_real_part(r.design, r.T_design) < -2.5
    assert worst_grid_real_part(r.design, r.T * (1 + 1e-3), 9) > -2.5


# ----------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------


def test_models_without_a_ude_loop_are_refused_in_one_line():
    poly = ku.UncertainPolynomial("s^2 + a s + 1", {"a": (1, 2)})
    loop = ku.ParametricPlantLoop([2, 1], [0, 1], "K", "J s^2 + s + 1", {"K": (1, 2), "J": (0.5, 1)})
    for target in (poly, loop):
        with pytest.raises(SpecError) as exc:
            ku.synthesize(target)
        assert exc.value.field == "design" and "ParametricUDEDesign" in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(SpecError, match="did you mean spec.parametric"):  # the spec, not its model
        ku.synthesize(load_spec("examples/servo-physical.toml"))


def test_powers_of_a_parameter_are_refused():
    square = ku.ParametricUDEDesign("J*s^2 + bs*s + w^2*J", {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01), "w": (1, 20)},
                                    REF, a=[0, 0], b_nominal=2500)  # the spring written J w^2
    with pytest.raises(SpecError) as exc:
        ku.synthesize(square)
    assert exc.value.field == "plant.den" and "polynomial in the parameters" in str(exc.value)


@pytest.mark.slow  # about 9 s: every exact step runs the mapping test and the damping branch and bound
def test_actuator_lag_with_a_damping_requirement():
    r = quiet(ku.synthesize, lag(), k_bound=20, alpha=0, zeta=0.1)
    assert r.status == "converged" and r.damping_ratio >= 0.1 and r.damping_certified
    Q, P = grid_members(r.design, r.T_design, points=6)
    roots = [np.roots(p[::-1]) for p in P]
    assert min(float(np.min(-z.real / np.abs(z))) for z in roots) >= r.damping_ratio - 1e-12


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_a_lag_that_fails_as_T_shrinks_is_reported_as_such():
    # Pm + Pk = (s + 5)^2 meets the damping requirement, but no small T does: the message says so, quickly
    start = time.perf_counter()
    r = quiet(ku.synthesize, lag(), zeta=0.3)
    assert r.status == "infeasible" and "every small filter time constant tried" in r.message
    assert time.perf_counter() - start < 20  # a loose bound: the exact tests of 60 halvings took 25 s before


# ----------------------------------------------------------------------------
# the command line
# ----------------------------------------------------------------------------


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_cli_synthesize_on_a_physical_spec(capsys):
    code, out, _ = run(capsys, "examples/servo-physical.toml", "--synthesize", "--json")
    data = json.loads(out)
    canonical = json.loads(run(capsys, "--example", "servo", "--synthesize", "--json")[1])
    assert code == 0 and set(canonical) <= set(data)
    model = load_spec("examples/servo-physical.toml").parametric
    r = quiet(ku.synthesize, model)
    # the CLI's design and the API's are each what the synthesis guarantees (two solver runs need not
    # agree to the digit), and they reach the same T to the continuation's tolerance
    assert_guaranteed(model, data["k"], data["T"], data["T_design"], data["alpha_required"])
    assert_guaranteed(model, r.k, r.T, r.T_design, r.alpha)
    assert data["T"] == pytest.approx(r.T, rel=1e-3)
    assert data["method"] == "vertices" and data["robustly_stable"]
    assert data["kind"] == "parametric" and data["dependence"] == "box"
    code, out, _ = run(capsys, "examples/servo-physical.toml", "--synthesize", "--alpha", "0", "--k-bound", "20")
    assert code == 0 and out.startswith("servo-physical.toml: gain synthesis, controller order n = 2, den = J s^2")
    assert "Pc(s) at T = " in out and "P11:" in out


@pytest.mark.parametrize("argv, field", [
    (["examples/marginal-polynomial.toml", "--synthesize"], "--synthesize"),
])
def test_cli_refusals_are_one_line_with_exit_2(capsys, argv, field):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and err.startswith(f"kharitonov-check: error: {field}: ") and err.count("\n") == 1


@pytest.mark.slow  # about 4 s
def test_an_unbounded_multilinear_design_is_certified_up_to_the_span():
    # review finding: "no T from T_design to 2^40 T_design fails" rested on a 10 % grid of verdicts; it is now
    # certified by admissible_T_bounds with that cap (and checked here by sampled roots on a log grid)
    d = ku.ParametricUDEDesign("(s^2 + b*s + k)*(tau*s + 1)", {"b": (-17.43, 6.81), "k": (56.6, 293.6),
                               "tau": (0.001, 0.0092)}, ku.ReferenceModel([25, 10]), a=[0, 0], b_nominal=1)
    r = quiet(ku.synthesize, d, k_bound=50, alpha=0)
    assert r.status == "unbounded" and r.T is None
    assert "certified by admissible_T_bounds for every T in" in r.message
    for T in np.geomspace(r.T_design, 1e6, 12):
        assert worst_grid_real_part(r.design, T, 4) < 0
