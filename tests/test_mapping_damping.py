"""The damping ratio of a multilinear family (branch and bound on vertex polytopes) against dense sampling
with numpy roots and a value derived by hand."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude.analysis._parametric_check import DAMPING_BOX_BUDGET, DAMPING_RTOL, mapping_damping


def damping(coeffs) -> float:
    """Smallest -Re/|s| of the roots (numpy), the independent reference."""
    roots = np.roots(np.asarray(coeffs, dtype=float)[::-1])
    return float(np.min(-roots.real / np.abs(roots)))


def dense_minimum(family, points: int) -> float:
    grids = [np.linspace(lo, hi, points) if lo != hi else [lo] for lo, hi in zip(family.lower, family.upper)]
    Q = np.array(list(itertools.product(*grids)))
    return min(damping(p) for p in family.polynomials(Q))


def test_interior_minimum_by_hand():
    # (s + a)(s^2 + (1 + t) s + 1 + 4 t): the quadratic's damping ratio (1 + t) / (2 sqrt(1 + 4 t)) has its
    # least value at t = 1/2 (derivative: 2 (1 + 4 t) = 4 (1 + t)), sqrt(3)/4 = 0.4330127, for every a;
    # the real root -a has damping 1.  The vertices alone give 0.4472 (t = 1): refinement is needed.
    fam = ku.UncertainPolynomial("(s + a)(s^2 + (1 + t) s + 1 + 4 t)", {"a": (1, 2), "t": (0, 1)}).family()
    d = mapping_damping(fam)
    truth = math.sqrt(3) / 4
    assert d.certified and d.boxes > 1
    assert d.value <= truth <= d.upper * (1 + 1e-12)  # upper: float roots
    assert d.upper - d.value <= DAMPING_RTOL * d.upper * (1 + 1e-9)
    assert d.member[1] == 0.5 and damping(d.coefficients) == pytest.approx(d.upper, rel=1e-12)
    assert min(damping(p) for p in fam.polynomials(list(itertools.product((1, 2), (0, 1))))) > truth + 0.01


def test_servo_lag_against_dense_grid():
    lag = ku.load_spec("examples/servo-lag.toml").parametric
    fam = lag.family()
    d = mapping_damping(fam)
    sampled = dense_minimum(fam, 7)
    assert d.certified
    assert d.value <= sampled + 1e-12
    assert sampled >= d.upper - 1e-9  # the least damped member found is a corner, on the grid
    assert damping(fam.polynomial(d.member)) == pytest.approx(d.upper, rel=1e-9)
    m = ku.margins(lag)
    assert m.damping_ratio == d.value and ku.damping_ratio(lag) == d.value
    assert m.damping_limit["kind"] == "corner" and m.to_dict()["damping_ratio"] == d.value


def test_unstable_family_reports_an_unstable_member():
    lag = ku.load_spec("examples/servo-lag.toml").parametric.with_T(0.07)  # docs/parameters.md: not robust at 0.07
    d = mapping_damping(lag.family())
    assert not d.certified and d.value <= 0
    assert np.max(np.roots(np.array(d.coefficients)[::-1]).real) >= 0


def test_polynomial_dependence_has_no_damping():
    fam = ku.UncertainPolynomial("s^3 + 2 s^2 + (J^2 + 1) s + J", {"J": (1, 2)})  # Hurwitz: 2 (J^2 + 1) > J
    assert mapping_damping(fam.family()) is None
    assert ku.margins(fam).damping_ratio is None
    with pytest.raises(ku.SpecError, match="polynomial in the parameters"):
        ku.damping_ratio(fam)


ranges = st.tuples(st.floats(0.2, 3.0), st.floats(0.0, 2.0)).map(lambda t: (round(t[0], 3), round(t[0] + t[1], 3)))


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(a=ranges, b=ranges, c=ranges, e=st.floats(-0.5, 0.5).map(lambda x: round(x, 3)))
def test_random_multilinear_families_against_dense_sampling(a, b, c, e):
    # (s + a)(s^2 + b s + c) + e a s: coefficients multilinear in (a, b, c)
    fam = ku.UncertainPolynomial(f"(s + a)(s^2 + b s + c) + {e} a s", {"a": a, "b": b, "c": c}).family()
    assume(getattr(fam, "dependence", "") == "multilinear")  # a fixed parameter can make it affine
    d = mapping_damping(fam)
    sampled = dense_minimum(fam, 6)
    assert damping(fam.polynomial(d.member)) == pytest.approx(d.upper, rel=1e-9, abs=1e-12)
    if d.certified:
        assert d.value <= sampled + 1e-12
        assert d.value <= d.upper
        if d.boxes < DAMPING_BOX_BUDGET - 2:
            assert d.upper - d.value <= DAMPING_RTOL * max(abs(d.upper), 1e-12) * (1 + 1e-9)
    else:  # a member with a root in the closed right half-plane
        assert d.value <= 0 and np.max(np.roots(np.array(d.coefficients)[::-1]).real) >= -1e-12


def test_a_tiny_budget_still_gives_a_safe_bound():
    fam = ku.UncertainPolynomial("(s + a)(s^2 + (1 + t) s + 1 + 4 t)", {"a": (1, 2), "t": (0, 1)}).family()
    d = mapping_damping(fam, max_boxes=3)
    assert d.certified and d.boxes == 3
    assert d.value <= math.sqrt(3) / 4 <= d.upper * (1 + 1e-12)


def test_an_unstable_member_found_when_the_budget_runs_out_is_reported():
    # review finding: the open sub-boxes left at the end of the budget have vertices and centres never
    # examined; here the member x = 1/2, y = 0 (a vertex of the first halves) has roots 0.019 +- 1.25j, while the
    # corners and the centre of the box are Hurwitz (a2 a1 - a0 = (1 + x)^2 - 9/10 - 3x < 0 near x = 1/2, y = 0)
    fam = ku.UncertainPolynomial("s^3 + (1 + x) s^2 + (1 + x + 5 y) s + 9/10 + 3 x + x y/100",
                                 {"x": (0, 1), "y": (0, 1)}).family()
    for budget in (1, 2, 3, DAMPING_BOX_BUDGET):
        d = mapping_damping(fam, max_boxes=budget)
        assert not d.certified and d.value <= 0, budget
        assert np.max(np.roots(np.array(d.coefficients)[::-1]).real) > 0


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_no_bound_within_the_budget_is_said_not_guessed():
    # review finding: lightly damped members ((1 + t)/10 s in the quadratic) over a wide range of a: the vertex
    # polytopes of the sub-boxes still reach the right half-plane after 400 of them (the family is Hurwitz)
    model = ku.UncertainPolynomial("(s + a)*(s^2 + (1 + t)/10*s + 1 + 4*t)", {"a": (0.1, 10), "t": (0, 1)})
    assert ku.check(model).robustly_stable is True
    d = mapping_damping(model.family())
    assert math.isnan(d.value) and not d.certified
    with pytest.raises(ku.SpecError) as exc:
        ku.damping_ratio(model)
    assert exc.value.field == "parameters" and "no bound within" in str(exc.value) and "\n" not in str(exc.value)
