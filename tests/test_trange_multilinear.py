"""Certified bounds on the admissible T of UDE loops without a finite test set (issue 14, item 4).

Every bound is checked against an independent method: numpy roots of densely sampled members (corners
included) below ``T_max_lower``, the exact Routh test of the reported member just above ``T_max_upper``,
the exact ``admissible_T`` where it applies.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import SpecError
from kharitonov_ude.cli._cli import main
from kharitonov_ude.cli._cli_parametric import t_range_bounds_text
from kharitonov_ude.stability._routh import hurwitz_exact

ROOT = Path(__file__).resolve().parents[1]
SERVO = ku.ReferenceModel([25, 10], 25)
REF = ku.ReferenceModel([25, 10])


def servo_lag():
    return ku.load_spec(ROOT / "examples/servo-lag.toml").parametric


def lag_family(seed):
    """An actuator lag on a randomly drawn second-order plant: b tau and k tau are products."""
    rng = np.random.default_rng(seed)
    b_lo, k_lo, t_lo = rng.uniform(-20, -5), rng.uniform(100, 400), rng.uniform(0.001, 0.01)
    box = {"b": (round(b_lo, 3), round(b_lo + rng.uniform(5, 30), 3)),
           "k": (round(k_lo, 3), round(k_lo + rng.uniform(50, 300), 3)),
           "tau": (round(t_lo, 5), round(t_lo + rng.uniform(0.005, 0.03), 5))}
    return ku.ParametricUDEDesign("(s^2 + b*s + k)*(tau*s + 1)", box, REF, a=[0, 0], b_nominal=1)


def product_family(seed):
    """The damping is a product of two uncertain parameters, c d."""
    rng = np.random.default_rng(seed)
    c_lo, d_lo = rng.uniform(-2, -0.5), rng.uniform(3, 8)
    box = {"c": (round(c_lo, 3), round(c_lo + rng.uniform(1, 3), 3)),
           "d": (round(d_lo, 3), round(d_lo + rng.uniform(1, 5), 3))}
    return ku.ParametricUDEDesign("(s^2 + c*d*s + 400)*(0.01*s + 1)", box, REF, a=[0, 0], b_nominal=1)


def interior_family():
    """The spring ``0.4 q (3/2 - q)`` is stiffest at q = 3/4, neither a corner nor the centre of [0, 1]: the stiffest
    spring limits T, so the corners and the centre give a wider outer bound than the truth (polynomial in q: the
    mapping engine duplicates q; a multilinear loop with an interior limiter is in test_multilinear_interior.py)."""
    return ku.ParametricUDEDesign("(3.6e-4*s^2 - 0.006*s + 0.4*q*(3/2 - q))*(tau*s + 1)",
                                  {"q": (0, 1), "tau": (0.005, 0.02)}, SERVO, a=[0, 0], b_nominal=2500)


def members(model, n, seed):
    """``n`` uniform members of the box and all its corners, as an (N, p) float array."""
    lo, hi = np.array(model.lower), np.array(model.upper)
    rng = np.random.default_rng(seed)
    corners = np.array(list(itertools.product((0, 1), repeat=len(lo))), dtype=float)
    return np.vstack([lo + (hi - lo) * rng.random((n, len(lo))), lo + (hi - lo) * corners])


def max_real_part(model, T, Q) -> float:
    """The largest real part of a root over the members ``Q`` at ``T``: numpy, independent of the engines."""
    pc = model.characteristic_in_T()
    C = pc.evaluate_batch(np.hstack([Q, np.full((len(Q), 1), T)]))
    return max(np.roots(c[::-1]).real.max() for c in C)


def hurwitz_at(model, member: dict, T) -> bool:
    """The exact Routh verdict of one member at a rational T."""
    pc = model.characteristic_in_T()
    return hurwitz_exact(list(pc.evaluate([Fraction(member[n]) for n in model.names] + [Fraction(T)])))


def check_bounds(model, r, samples=3000, seed=0):
    """The two bounds against sampling (below) and the exact test of the limiting member (above)."""
    assert r.T_max_lower <= r.T_max_upper and r.t0 < r.T_max_lower
    assert r.certified == ((r.t0, r.T_max_lower),)
    Q = members(model, samples, seed)
    for T in np.geomspace(r.t0, r.T_max_lower, 6):
        assert max_real_part(model, T, Q) < 0, T
    assert r.limiting, "a finite T_max_upper comes with a member that sets it"
    for member in r.limiting:
        assert hurwitz_at(model, member, r.T_max_upper * (1 - 1e-6))
        assert not hurwitz_at(model, member, r.T_max_upper * (1 + 1e-6))
    assert max_real_part(model, r.T_max_upper * (1 + 1e-6), np.array([[float(m[n]) for n in model.names]
                                                                       for m in r.limiting])) > 0


# ----------------------------------------------------------------------------
# the bounds against independent methods
# ----------------------------------------------------------------------------


def test_servo_lag_bounds_are_tight_and_hold():
    model = servo_lag()
    r = ku.admissible_T(model)
    assert isinstance(r, ku.AdmissibleTBounds) and r.method == "mapping" and r.converged
    assert r.gap <= 1e-3 and r.members_tested == 17  # 16 corners and the centre
    check_bounds(model, r, samples=4000)
    # the stiff spring, the negative damping, the light rotor and the slowest actuator set it
    assert {k: float(v) for k, v in r.limiting[0].items()} == {"J": 0.00036, "bs": -0.006, "ks": 0.17, "tau": 0.02}
    # the fixed-T check agrees on either side (docs/parameters.md: unstable at T = 0.07)
    assert ku.check(model.with_T(r.T_max_lower)).robustly_stable
    assert ku.check(model.with_T(r.T_max_upper * (1 + 1e-6))).robustly_stable is False


@pytest.mark.parametrize("make, seed", [(lag_family, 0), (lag_family, 2), (product_family, 1), (product_family, 3)])
def test_random_multilinear_families(make, seed):
    model = make(seed)
    assert model.with_T(0.01).family().dependence == "multilinear"
    r = ku.admissible_T(model)
    assert r.converged and r.gap <= 1e-3
    check_bounds(model, r, seed=seed)


def test_a_second_order_filter_makes_T_enter_polynomially():
    # 1/(T s + 1)^2: Pc has T^2 terms; the mapping engine takes T as two copies (a larger hull: still sound)
    model = dataclasses.replace(servo_lag(), filter_num=(1.0,), filter_den=(1.0, 2.0, 1.0))
    assert model.characteristic_in_T().parameter_degrees()[-1] == 2
    r = ku.admissible_T(model)
    assert r.converged and r.gap <= 1e-3
    check_bounds(model, r, samples=2000)


def test_an_interval_away_from_0_is_reported_not_certified():
    # (1 + 3 T s)/(1 + 3 T s + T^2 s^2): no small T works, the tested members are all Hurwitz on an interval above
    model = dataclasses.replace(servo_lag(), filter_num=(1.0, 3.0), filter_den=(1.0, 3.0, 1.0))
    r = ku.admissible_T(model)
    assert r.T_max_upper == r.T_max_lower == 0.0 and r.certified == () and len(r.outer.intervals) == 1
    lo, hi = r.outer.intervals[0]
    assert 0 < lo < hi
    assert max_real_part(model, lo / 2, members(model, 0, 0)) > 0  # a corner fails below it
    text = t_range_bounds_text("x", model, r)
    assert "T_max = 0" in text and "are not examined" in text


def test_a_tighter_tolerance_closes_the_gap():
    model = lag_family(1)
    r = ku.admissible_T_bounds(model, tolerance=1e-7)
    assert r.converged and r.gap <= 1e-7
    check_bounds(model, r, samples=1000)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_an_interior_member_that_limits_T_is_found():
    model = interior_family()
    r = ku.admissible_T(model)
    assert r.converged and r.gap <= 1e-3
    assert r.members_tested > 5  # the 4 corners and the centre, then a counterexample of the mapping test
    check_bounds(model, r, samples=2000)
    # the corners and the centre alone allow more: an exact bisection on each of them
    def t_max_of(q, tau):
        lo, hi = Fraction(1, 1000), Fraction(1, 5)
        assert hurwitz_at(model, {"q": q, "tau": tau}, lo) and not hurwitz_at(model, {"q": q, "tau": tau}, hi)
        for _ in range(40):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if hurwitz_at(model, {"q": q, "tau": tau}, mid) else (lo, mid)
        return float(lo)
    naive = min(t_max_of(q, tau) for q, tau in [(0, 0.005), (0, 0.02), (1, 0.005), (1, 0.02), (0.5, 0.0125)])
    assert r.T_max_upper < 0.99 * naive
    # and sampling sees members unstable between the truth and that naive bound
    grid = np.array([[q, tau] for q in np.linspace(0, 1, 41) for tau in (0.005, 0.02)])
    assert max_real_part(model, (r.T_max_upper + naive) / 2, grid) > 0
    q = float(r.limiting[0]["q"])
    assert 0.6 < q < 0.9 and q != 0.5


def test_bounds_bracket_the_exact_set_of_an_affine_family():
    soft = ku.ParametricUDEDesign("J*s^2 + bs*s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (-0.006, 0.01),
                                  "ks": (-0.04, 0.17)}, SERVO, T=0.05, a=[0, 0], b_nominal=2500)
    exact = ku.admissible_T(soft)  # an affine family: the exact set
    assert isinstance(exact, ku.AdmissibleT)
    r = ku.admissible_T_bounds(soft)
    assert r.T_max_lower <= exact.T_max <= r.T_max_upper and r.gap <= 1e-3
    assert r.T_max_upper == pytest.approx(exact.T_max, rel=1e-12)  # a corner sets it: the outer bound is exact


def test_unbounded_sets_are_certified_up_to_a_cap():
    model = ku.ParametricUDEDesign("(s + f)*(tau*s + 1)", {"f": (0.5, 2), "tau": (0.01, 0.1)}, ku.ReferenceModel([1]),
                                   a=[0], b_nominal=1)
    r = ku.admissible_T(model)
    assert r.T_max_upper is None and r.limiting == () and r.outer.intervals == ((0.0, None),)
    assert r.T_cap == 10.0 and r.T_max_lower == 10.0 and r.converged  # ten times the reference's time constant
    assert r.to_dict()["T_max_upper"] is None and r.to_dict()["limiting_member"] is None
    Q = members(model, 1000, 1)
    for T in np.geomspace(r.t0, r.T_cap, 5):
        assert max_real_part(model, T, Q) < 0
    assert ku.admissible_T_bounds(model, T_cap=100).T_max_lower == 100.0


def test_a_family_unstable_for_every_small_T():
    # (s - 2)(s + r) with a lag: the corner r = -3 has two unstable poles and the small-T loop cannot fix it
    model = ku.ParametricUDEDesign("(s + p)*(s + r)*(0.2*s + 1)", {"p": (-3, 3), "r": (-3, 3)}, REF, a=[0, 0],
                                   b_nominal=1)
    r = ku.admissible_T(model)
    assert r.T_max_upper == 0.0 and r.T_max_lower == 0.0 and r.certified == () and r.boxes == 0
    assert max_real_part(model, 1e-4, members(model, 0, 0)) > 0  # a corner is unstable at small T


# ----------------------------------------------------------------------------
# the budget and bad input
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("budget", [1, 3, 10, 50, 200])
def test_a_small_budget_gives_wider_bounds_never_wrong_ones(budget):
    model = interior_family()
    full = ku.admissible_T(model)
    r = ku.admissible_T(model, budget=budget)
    assert r.boxes <= budget and r.budget == budget and not r.converged
    assert r.T_max_lower <= full.T_max_lower and r.T_max_upper >= full.T_max_upper  # inner <= truth <= outer
    if r.certified:
        Q = members(model, 1000, budget)
        assert max_real_part(model, r.T_max_lower, Q) < 0
    assert not hurwitz_at(model, r.limiting[0], r.T_max_upper * (1 + 1e-6))


def test_budgets_widen_the_bounds_monotonically_on_servo_lag():
    model = servo_lag()
    small, large = ku.admissible_T(model, budget=1), ku.admissible_T(model)
    assert small.T_max_lower <= large.T_max_lower and small.T_max_upper >= large.T_max_upper


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"budget": 0}, "budget"),
        ({"budget": True}, "budget"),
        ({"budget": 2.5}, "budget"),
        ({"tolerance": 0}, "tolerance"),
        ({"tolerance": 1e-13}, "tolerance"),
        ({"tolerance": 1}, "tolerance"),
        ({"tolerance": float("nan")}, "tolerance"),
        ({"tolerance": "small"}, "tolerance"),
        ({"t0": -1.0}, "t0"),
        ({"t0": float("inf")}, "t0"),
        ({"t0": 1.0}, "t0"),  # above the target
        ({"T_cap": 0}, "T_cap"),
    ],
)
def test_bad_arguments_raise_one_spec_error(kwargs, field):
    with pytest.raises(SpecError) as info:
        ku.admissible_T_bounds(servo_lag(), **kwargs)
    assert info.value.field == field


def test_bad_models_and_exact():
    with pytest.raises(SpecError, match="^model: expected a ParametricUDEDesign"):
        ku.admissible_T_bounds(ku.example("servo"))
    with pytest.raises(SpecError, match="^exact: .*certified bounds"):
        ku.admissible_T(servo_lag(), exact=True)
    with pytest.raises(SpecError, match="^budget: "):
        ku.admissible_T(servo_lag(), budget=0)


def test_a_parameter_named_T_does_not_clash():
    model = ku.ParametricUDEDesign("(s^2 + b*s + 400)*(T*s + 1)", {"b": (-16, 25), "T": (0.001, 0.02)}, REF,
                                   a=[0, 0], b_nominal=1)
    r = ku.admissible_T(model)
    assert set(r.to_dict()["limiting_member"]) == {"b", "T"} and r.converged
    with pytest.raises(SpecError, match="names a parameter"):
        model.characteristic_in_T("T")


# ----------------------------------------------------------------------------
# the command line
# ----------------------------------------------------------------------------


def run(capsys, *args):
    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_text_and_json(capsys):
    code, out, err = run(capsys, ROOT / "examples/servo-lag.toml", "--t-range")
    assert code == 0 and err == ""
    r = ku.admissible_T(servo_lag())
    assert f"T_max in [{r.T_max_lower:.10g}, {r.T_max_upper:.10g}]" in out
    assert "J = 0.00036, bs = -0.006, ks = 0.17, tau = 0.02" in out and "not covered: (0, " in out
    code, out, _ = run(capsys, ROOT / "examples/servo-lag.toml", "--t-range", "--json")
    data = json.loads(out)
    assert code == 0 and data == json.loads(json.dumps(r.to_dict()))
    assert "T_max" not in data and "admissible_T" not in data  # one T_max would claim more than is known
    assert data["certified_T"] == [[r.t0, r.T_max_lower]] and data["method"] == "mapping"


def test_cli_budget_and_exact(capsys):
    code, out, _ = run(capsys, ROOT / "examples/servo-lag.toml", "--t-range", "--budget", "1", "--json")
    assert code == 0 and json.loads(out)["budget"] == 1
    code, out, err = run(capsys, ROOT / "examples/servo-lag.toml", "--t-range", "--exact")
    assert code == 2 and out == "" and err.startswith("kharitonov-check: error: --exact: ") and err.count("\n") == 1


def test_cli_reports_a_budget_that_ran_out(tmp_path, capsys):
    spec = tmp_path / "interior.toml"
    spec.write_text('[parameters]\nq = [0, 1]\ntau = [0.005, 0.02]\n[plant]\n'
                    'den = "(3.6e-4*s^2 - 0.006*s + 0.4*q*(3/2 - q))*(tau*s + 1)"\n'
                    '[reference]\npm = "(s + 5)^2"\n[controller]\nk = [0.0, 0.0]\na = [0.0, 0.0]\nb_nominal = 2500.0\n')
    code, out, _ = run(capsys, spec, "--t-range", "--budget", "20")
    assert code == 0 and "note: the budget of 20 sub-boxes ran out" in out


@pytest.mark.slow
def test_dask_gives_the_same_bounds():
    pytest.importorskip("distributed")
    model = interior_family()
    assert ku.admissible_T(model, dask="local") == ku.admissible_T(model)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(b_lo=st.integers(-20, 0), b_w=st.integers(2, 30), k_lo=st.integers(50, 500), k_w=st.integers(10, 300),
       t_lo=st.integers(1, 20), t_w=st.integers(1, 30))
def test_bounds_hold_on_drawn_lag_families(b_lo, b_w, k_lo, k_w, t_lo, t_w):
    box = {"b": (b_lo, b_lo + b_w), "k": (k_lo, k_lo + k_w), "tau": (t_lo / 1000, (t_lo + t_w) / 1000)}
    model = ku.ParametricUDEDesign("(s^2 + b*s + k)*(tau*s + 1)", box, REF, a=[0, 0], b_nominal=1)
    r = ku.admissible_T(model, budget=2000)
    Q = members(model, 300, 0)
    if r.T_max_upper == 0.0:  # a corner or the centre is unstable for every small T
        tested = np.vstack([Q[-8:], [(np.array(model.lower) + np.array(model.upper)) / 2]])
        small = min(r.outer.intervals[0][0] / 2, 1e-6) if r.outer.intervals else 1e-6
        assert r.certified == () and max_real_part(model, small, tested) > 0
        return
    for T in np.geomspace(r.t0, r.T_max_lower, 4):
        assert max_real_part(model, T, Q) < 0
    if r.T_max_upper is not None:
        assert not hurwitz_at(model, r.limiting[0], r.T_max_upper * (1 + 1e-6))


# ----------------------------------------------------------------------------
# a decay rate, and an interval away from 0 (what the gain synthesis asks for)
# ----------------------------------------------------------------------------


def test_decay_rate_bounds_against_sampled_roots():
    lag = servo_lag()
    r = ku.admissible_T_bounds(lag, alpha=2.0)
    plain = ku.admissible_T(lag)
    assert r.converged and r.gap < 1e-3 and r.T_max_upper < plain.T_max_lower  # a stricter requirement
    Q = members(lag, 1500, seed=3)
    for T in np.linspace(r.certified[0][0], r.T_max_lower, 5)[1:]:
        assert max_real_part(lag, T, Q) < -2.0
    worst = max(max_real_part(lag, r.T_max_upper * (1 + 1e-6), np.array([[float(m[n]) for n in lag.names]]))
                for m in r.limiting)
    assert worst > -2.0  # the limiting member decays more slowly than 2 just beyond the upper bound


def test_an_interval_away_from_zero_is_certified_from_a_given_T():
    # the synthesis's gains for examples/servo-lag.toml: with the 20 ms lag a fast pair is unstable at small T
    # (at T = 0.01 the corner tau = 0.02, J = 0.00036 has roots 7.1 +- 100.6j), so the decay rate 2.5 holds on
    # an interval away from 0 only (measured outer set (0.0399, 0.0504))
    lag = servo_lag().with_k((235.2534029319579, 69.93881254552404))
    from_zero = ku.admissible_T_bounds(lag, alpha=2.5)
    assert from_zero.certified == () and from_zero.T_max_upper == 0.0
    (lo, hi), = from_zero.outer.intervals
    r = ku.admissible_T_bounds(lag, alpha=2.5, from_T=0.045)
    assert r.certified[0][0] == 0.045 and r.converged and r.gap < 1e-3 and r.T_max_upper == pytest.approx(hi)
    Q = members(lag, 1500, seed=4)
    for T in np.linspace(0.045, r.T_max_lower, 5):
        assert max_real_part(lag, T, Q) < -2.5
    assert max_real_part(lag, lo * (1 - 1e-3), Q) > -2.5  # below the interval's start some member is slower
    with pytest.raises(SpecError, match="^from_T: "):
        ku.admissible_T_bounds(lag, from_T=-1)
    with pytest.raises(SpecError, match="^alpha: "):
        ku.admissible_T_bounds(lag, alpha=-1)


def test_review_refusals_and_the_kwargs_of_exact_sets():
    lag = ku.ParametricUDEDesign("(s^2 + b*s + 400)*(tau*s + 1)", {"b": (-16, 25), "tau": (0.001, 0.02)}, REF,
                                 a=[0, 0], b_nominal=1)
    with pytest.raises(SpecError, match="^from_T: 10.0 is outside the stable set of the tested members"):
        ku.admissible_T_bounds(lag, from_T=10.0)  # every corner with tau = 0.02 is unstable there
    for kwargs in (dict(budget=-5), dict(tolerance="x"), dict(dask=12), dict(budget=100)):
        with pytest.raises(SpecError) as exc:  # an exact T set has no mapping test to tune: not silently ignored
            ku.admissible_T(ku.example("servo"), **kwargs)
        assert exc.value.field == next(iter(kwargs)) and "exact" in str(exc.value)


@pytest.mark.slow  # about 3 s: 700 sub-boxes from t0 = 1e-200
def test_a_tiny_t0_is_decided_without_a_traceback():
    # review finding: at t0 = 1e-200 the float segment test's SVD did not converge (LinAlgError); the exact
    # test now decides those segments
    lag = ku.ParametricUDEDesign("(s^2 + b*s + 400)*(tau*s + 1)", {"b": (-16, 25), "tau": (0.001, 0.02)}, REF,
                                 a=[0, 0], b_nominal=1)
    r = ku.admissible_T_bounds(lag, t0=1e-200)
    assert r.converged and r.certified[0][0] == 1e-200 and r.T_max_upper == pytest.approx(0.06444, rel=1e-4)
