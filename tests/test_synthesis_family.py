"""Gain synthesis on the family model: any UDE filter and an uncertain input gain (issue 11, item 2).

The synthesis reads ``design.family(T).tests`` (points and segments), imposes the
SOS condition at every test point and segment end, and verifies the result with
the exact family verdict (``check_design``); its T comes from bisection on that
verdict where ``admissible_T`` does not cover the family.  Checked here against
hand-derived optima, against Monte Carlo (``kharitonov_ude.monte_carlo``) and
against the family's own test polynomials.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import IntervalPlant, ReferenceModel, UDEDesign, check_design, decay_rate, example, monte_carlo, synthesize
from kharitonov_ude.synthesis._testset import test_set as build_test_set

pytestmark = pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")

FIRST = example("first-order")  # x' = f x + u: f1 = -f in [-2, -0.5], am = 1, b = 1
SECOND_ORDER = ((1.0,), (1.0, 2.0, 1.0))  # Gf = 1/(Ts + 1)^2: Df - Nf = Ts (Ts + 2), special (vertices)
THIRD_ORDER = ((1.0,), (1.0, 3.0, 3.0, 1.0))  # Gf = 1/(Ts + 1)^3: Df - Nf = Ts (T^2 s^2 + 3 Ts + 3), not special
SOFT = UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -15.0], [425.0, 25.0], 2500.0), ReferenceModel([25.0, 10.0], 25.0))


def with_filter(design, filt):
    return dataclasses.replace(design, filter_num=filt[0], filter_den=filt[1])


def with_gain(design, b, b0):
    p = design.plant
    return dataclasses.replace(design, plant=IntervalPlant(p.a, p.f_lower, p.f_upper, b), b_nominal=b0)


def assert_verified(result, samples=20_000):
    """The design passes the exact family verdict and Monte Carlo at T_design, and T is the boundary."""
    assert result.robustly_stable and check_design(result.design).robustly_stable
    assert monte_carlo(result.design, samples, seed=3).unstable == 0
    if result.alpha is not None:
        assert decay_rate(result.design) >= result.alpha
    if result.T is not None and result.alpha is None and result.zeta is None:
        assert check_design(result.design.with_T(result.T * (1 - 1e-5))).robustly_stable
        above = result.design.with_T(result.T * (1 + 1e-5))
        assert not check_design(above).robustly_stable
        assert monte_carlo(result.design.with_T(result.T * 1.05), samples, seed=3).unstable > 0


# ----------------------------------------------------------------------------
# the test set the programs read
# ----------------------------------------------------------------------------


filters = st.sampled_from([((1.0,), (1.0, 1.0)), SECOND_ORDER, THIRD_ORDER, ((1.0, 3.0), (1.0, 3.0, 3.0, 1.0)),
                           ((1.0,), (1.0, 1.0, 1.0))])


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 3), filters, st.lists(st.floats(-20, 5), min_size=3, max_size=3),
       st.lists(st.floats(0, 20), min_size=3, max_size=3), st.lists(st.floats(-5, 5), min_size=3, max_size=3),
       st.sampled_from([1.0, (0.5, 2.0), (1.0, 3.0)]), st.floats(0.01, 2.0))
def test_test_set_is_the_family_affine_in_k(n, filt, lo, width, k, b, T):
    plant = IntervalPlant([0.5] * n, lo[:n], [a + w for a, w in zip(lo[:n], width[:n])], b)
    design = UDEDesign(plant, ReferenceModel([2.0] * n), k[:n], filter_num=filt[0], filter_den=filt[1],
                       b_nominal=1.5 if isinstance(b, tuple) else None)
    ts = build_test_set(design)
    family = design.family(T)
    P = ts.at(design.k, T)
    assert ts.method == family.method and len(ts.groups) == len(family.tests)
    for t, g in zip(family.tests, ts.groups):
        ends = [t.start] + ([t.end] if t.end is not None else [])
        assert len(ends) == len(g)
        for exact, e in zip(ends, g):
            assert np.allclose([float(c) for c in exact], P[e], rtol=1e-12, atol=1e-12 * np.abs(P[e]).max())
    corners = np.array([[float(c) for c in p] for p in family.polytope().corners])
    assert np.allclose(corners, ts.at(design.k, T, "corners"), rtol=1e-12, atol=1e-9)
    # the gains enter every member through Df(T s) Pk, the same linear map
    zero = ts.at(np.zeros(n), T)
    assert np.allclose(P - zero, (ts.gain_matrix(T) @ np.array(design.k))[None, :], atol=1e-9)


# ----------------------------------------------------------------------------
# filters other than the paper's
# ----------------------------------------------------------------------------


def test_second_order_filter_matches_the_hand_derived_optimum():
    # Gf = 1/(Ts+1)^2 on x' = f x + u: Pc = (1 + Ts)^2 (s + b) + (2 Ts + T^2 s^2) f1, b = 1 + k1.  With
    # g = b + f1: T^2 s^3 + T (2 + T g) s^2 + (1 + 2 T g) s + b, Hurwitz iff 1 + 2 T g > 0, 2 + T g > 0 and
    # (2 + T g)(1 + 2 T g) > T b.  At f1 = -2 with u = 1 - k1: 2 u^2 T^2 - (2 + 4 u) T + 2 > 0, i.e.
    # T < ((1 + 2u) - sqrt(1 + 4u)) / (2 u^2), decreasing in u; f1 = -0.5 never binds for |k1| <= 0.5.
    # So k1 = 0.5 (u = 1/2) and T = 4 - 2 sqrt(3).
    result = synthesize(with_filter(FIRST, SECOND_ORDER), k_bound=0.5, alpha=0)
    assert result.status == "converged" and result.method == "vertices"
    assert result.k == (0.5,)
    assert result.T == pytest.approx(4 - 2 * math.sqrt(3), rel=1e-12)
    # admissible_T reads the family (any filter): the exact T set, cross-checked against the verdict
    assert result.T_exact and result.admissible_T[0][1] == pytest.approx(4 - 2 * math.sqrt(3), rel=1e-12)
    assert_verified(result)


def test_third_order_filter_is_decided_on_segments():
    result = synthesize(with_filter(FIRST, THIRD_ORDER), k_bound=0.5, alpha=0)
    assert result.method == "segments" and result.verdict.segments
    assert all(s.hurwitz for s in result.verdict.segments)
    assert_verified(result)
    assert "from [" in result.report(symbolic=False)  # the segments are listed


# ----------------------------------------------------------------------------
# an uncertain input gain
# ----------------------------------------------------------------------------


def test_uncertain_gain_matches_the_hand_derived_optimum():
    # b in [0.5, 2], b0 = 1, so r = b0/b in [0.5, 2]: Pc = (1 + Ts)(s + b1) - T s^2 + r T s (s + f1)
    # = r T s^2 + (1 + T (b1 + r f1)) s + b1 with b1 = 1 + k1: Hurwitz iff 1 + T (b1 + r f1) > 0; the worst
    # member is r = 2, f1 = -2: T < 1 / (4 - b1) = 1 / (3 - k1), so k1 = 0.5 and T = 0.4.  The exact test
    # sweeps each vertex over the gain interval (segments in r).
    design = with_gain(FIRST, (0.5, 2.0), 1.0)
    result = synthesize(design, k_bound=0.5, alpha=0)
    assert result.method == "segments" and result.k == (0.5,)
    assert result.T == pytest.approx(0.4, rel=1e-6)
    assert_verified(result)


def test_uncertain_gain_default_requirement_on_the_soft_servo():
    design = with_gain(SOFT, (2000.0, 3000.0), 2500.0)
    result = synthesize(design, k_bound=20.0)
    assert result.alpha == 2.5 and result.alpha_default
    assert_verified(result)
    assert result.decay_rate >= 2.5


@pytest.mark.slow
def test_second_order_filter_on_the_soft_servo_beats_a_grid():
    design = with_filter(SOFT, SECOND_ORDER)
    result = synthesize(design, k_bound=20.0, alpha=0)
    assert_verified(result)

    def t_sup(k):  # float bisection on the exact verdict, from a T that works
        d = design.with_k(k)
        lo, hi = 1e-4, 10.0
        if not check_design(d.with_T(lo)).robustly_stable:
            return 0.0
        for _ in range(30):
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if check_design(d.with_T(mid)).robustly_stable else (lo, mid)
        return lo

    best = max(t_sup(k) for k in [(a, b) for a in np.linspace(-20, 20, 5) for b in np.linspace(-20, 20, 5)])
    assert result.T >= 0.99 * best


# ----------------------------------------------------------------------------
# random families of every kind: a returned design is always verified
# ----------------------------------------------------------------------------


families = st.builds(
    lambda n, roots, lo, width, filt, b: UDEDesign(
        IntervalPlant([0.0] * n, lo[:n], [a + w for a, w in zip(lo[:n], width[:n])], b),
        ReferenceModel(list(np.poly([-r for r in roots[:n]])[::-1][:-1])),
        filter_num=filt[0], filter_den=filt[1],
    ),
    st.integers(1, 2),
    st.lists(st.floats(0.3, 4), min_size=2, max_size=2),
    st.lists(st.floats(-20, 5), min_size=2, max_size=2),
    st.lists(st.floats(0, 20), min_size=2, max_size=2),
    filters,
    st.sampled_from([1.0, (0.5, 2.0), (0.8, 1.5)]),
)


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(families, st.floats(0.5, 5), st.sampled_from([0.0, None]))
def test_returned_designs_of_any_family_are_verified(design, kb, alpha):
    result = synthesize(design, k_bound=kb, alpha=alpha)
    if not result.robustly_stable:
        assert result.k is None and result.status in ("infeasible", "solver_error", "inaccurate")
        return
    assert all(abs(k) <= b for k, b in zip(result.k, result.k_bound))
    assert_verified(result, samples=5000)
