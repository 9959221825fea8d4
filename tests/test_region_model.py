"""The gain/filter-constant maps read the model: any filter, an uncertain gain (issue 18, item 1).

Every grid point of ``stability_region_data`` must give the verdict ``check_design`` gives for the
design at that point (the exact test set of ``design.with_k(k).family(T)``), and ``tmax_map_data``
must agree with it just below and above each ``T_max``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import example, is_hurwitz

pytestmark = pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")


def _soft_servo(**changes):
    design = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),  # examples/soft-servo.toml
                          ku.ReferenceModel([25, 10], bm=25), k=[0, 0], T=0.1)
    return replace(design, **changes)


def _first_order(**changes):
    return replace(example("first-order"), **changes)


def _uncertain_gain(design, lo, hi):
    return replace(design, plant=replace(design.plant, b=(lo, hi)), b_nominal=None)


def _at(design, names, xv, yv):
    k, T = list(design.k), design.T
    for name, v in zip(names, (xv, yv)):
        if name == "T":
            T = float(v)
        else:
            k[int(name[1:]) - 1] = float(v)
    return design.with_k(k), T


def _assert_matches_check_design(design, names, xs, ys, **kwargs):
    region = ku.stability_region_data(design, *names, xs, ys, **kwargs)
    wrong = []
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            d, T = _at(design, names, xv, yv)
            if "T" in kwargs:
                T = kwargs["T"]
            expected = ku.check_design(d, T).robustly_stable
            if bool(region.robust[i, j]) != expected:
                wrong.append((xv, yv, expected))
    assert not wrong, f"{len(wrong)} of {region.robust.size} grid points disagree with check_design: {wrong[:5]}"
    return region


# The grid of the issue: k1 in 13 values from -3 to 6, T in 15 values from 0.05 to 3 (40 of the 195 points
# were wrong for filter_den = [1, 0.5, 1] when the map built the paper's Pc for every filter).
K1 = np.linspace(-3, 6, 13)
T_AXIS = np.linspace(0.05, 3, 15)


@pytest.mark.parametrize("changes", [
    {},                                              # the paper's 1 / (T s + 1)
    {"filter_den": (1, 2, 1)},                       # 1 / (T s + 1)^2
    {"filter_den": (1, 0.5, 1)},                     # 1 / (T^2 s^2 + 0.5 T s + 1)
    {"filter_num": (1, 3), "filter_den": (1, 3, 3, 1)},  # (1 + 3 T s) / (1 + T s)^3: not special, segments
], ids=["paper", "1-2-1", "1-0.5-1", "1+3x-over-(1+x)^3"])
def test_first_order_region_in_k1_T_matches_check_design_for_every_filter(changes):
    region = _assert_matches_check_design(_first_order(**changes), ("k1", "T"), K1, T_AXIS)
    assert region.robust.any() and not region.robust.all()  # the grid crosses the boundary


def test_first_order_region_with_an_uncertain_gain_matches_check_design():
    design = _uncertain_gain(_first_order(), 0.5, 2.0)  # r = b0 / b in [0.625, 2.5]
    region = _assert_matches_check_design(design, ("k1", "T"), K1, T_AXIS)
    assert region.method == "segments"
    assert region.robust.any() and not region.robust.all()
    # the uncertain gain shrinks the region: every robust point is robust for the fixed gain too
    fixed = ku.stability_region_data(_first_order(), "k1", "T", K1, T_AXIS)
    assert not (region.robust & ~fixed.robust).any() and (fixed.robust & ~region.robust).any()


def test_uncertain_gain_and_a_filter_together_match_check_design():
    design = _uncertain_gain(_first_order(filter_den=(1, 0.5, 1)), 0.5, 2.0)
    _assert_matches_check_design(design, ("k1", "T"), K1[::2], T_AXIS[::2])


def test_a_known_gain_other_than_b0_is_the_ratio_r_of_the_model():
    # b = 2 with b0 = 1: r = 1/2 scales the plant's part of Pc (check_design folds it in)
    design = replace(_first_order(filter_den=(1, 2, 1)), plant=replace(example("first-order").plant, b=2.0),
                     b_nominal=1.0)
    _assert_matches_check_design(design, ("k1", "T"), K1, T_AXIS)


@pytest.mark.parametrize("changes", [{"filter_den": (1, 0.5, 1)}, {"filter_den": (1, 2, 1)}, {}],
                         ids=["1-0.5-1", "1-2-1", "paper"])
def test_second_order_region_in_k1_k2_matches_check_design(changes):
    design = _soft_servo(**changes)
    grid = np.linspace(-20, 40, 7)
    _assert_matches_check_design(design, ("k1", "k2"), grid, grid, T=0.03)


def test_second_order_region_with_an_uncertain_gain_matches_check_design():
    design = _uncertain_gain(_soft_servo(filter_den=(1, 2, 1)), 1500, 3500)
    _assert_matches_check_design(design, ("k2", "T"), np.linspace(-20, 80, 6), np.geomspace(1e-3, 0.5, 6))


def test_points_on_the_exact_boundary_are_decided_exactly():
    """The paper's first-order loop: ``Pc = T s^2 + (1 + T (1 + k1 + f1)) s + (1 + k1)`` with
    ``f1`` in ``[-2, -0.5]`` is robust iff ``k1 > -1`` and ``1 + T (k1 - 1) > 0`` (section 4.1).
    On ``k1 = -1`` and on ``T = 1 / (1 - k1)`` (``(k1, T) = (0, 1), (0.5, 2), (0.75, 4)``, all exact
    in binary) a root lies on the imaginary axis: not robust, exactly."""
    k1 = np.array([-1.0, 0.0, 0.5, 0.75])
    T = np.array([0.5, 1.0, 2.0, 4.0])
    region = _assert_matches_check_design(_first_order(), ("k1", "T"), k1, T)
    expected = np.array([[k > -1 and 1 + Fraction(t) * (Fraction(k) - 1) > 0 for k in k1] for t in T])
    assert expected.sum() == 6 and (~expected).sum() == 10
    assert np.array_equal(region.robust, expected)


def test_nominal_verdict_is_the_nominal_members_pc_for_any_filter():
    design = _first_order(filter_den=(1, 0.5, 1))
    region = ku.stability_region_data(design, "k1", "T", K1, T_AXIS)
    for i, T in enumerate(T_AXIS):
        for j, k in enumerate(K1):
            assert region.nominal[i, j] == is_hurwitz(design.with_k([k]).pc(region.nominal_f, T))
    assert not (region.robust & ~region.nominal).any()


@pytest.mark.parametrize("design", [_first_order(filter_den=(1, 0.5, 1)), _uncertain_gain(_first_order(), 0.5, 2.0)],
                         ids=["filter", "gain"])
def test_margins_have_the_sign_of_the_exact_verdicts(design):
    region = ku.stability_region_data(design, "k1", "T", K1, T_AXIS)
    assert np.array_equal(region.margin > 0, region.robust)
    assert np.array_equal(region.nominal_margin > 0, region.nominal)


@pytest.mark.parametrize("design", [_soft_servo(filter_den=(1, 0.5, 1)), _uncertain_gain(_soft_servo(), 2000, 3000)],
                         ids=["filter", "gain"])
def test_tmax_map_agrees_with_check_design_around_each_T_max(design):
    """``tmax_map_data`` asks ``admissible_T`` of the model at each point: just below ``T_max`` the
    design is robust, just above it is not (unless the admissible set is disconnected)."""
    m = ku.tmax_map_data(design, "k1", "k2", [0, 20], [0, 20])
    assert np.all(np.isfinite(m.T_max)) and np.all(m.T_max > 0)
    for i, y in enumerate(m.y):
        for j, x in enumerate(m.x):
            d, t = design.with_k([x, y]), float(m.T_max[i, j])
            assert ku.check_design(d, t * (1 - 1e-3)).robustly_stable
            if not m.disconnected[i, j]:
                assert not ku.check_design(d, t * (1 + 1e-3)).robustly_stable
    # the filter changes T_max: the map is not the paper's filter's map
    paper = ku.tmax_map_data(_soft_servo(), "k1", "k2", [0, 20], [0, 20])
    assert not np.allclose(paper.T_max, m.T_max, rtol=1e-2)
    assert math.isfinite(float(paper.T_max[0, 0]))


def test_pictures_ask_the_model_what_kind_it_is():
    from kharitonov_ude.plotting._common import describe_kind

    loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    affine = ku.AffinePolynomial([0.9, 1, 1, 1], {"q1": ((0, 1), [0, 3, 3, 0])})
    lag = ku.ParametricUDEDesign("s - f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), a=[0], b_nominal=1)
    assert describe_kind(replace(example("servo"), T=None)) == "a UDE design"  # no family without T
    assert describe_kind(example("bck-6.1")) == "an interval polynomial"
    assert describe_kind(loop) == "an interval-plant loop (fixed controller)"
    assert describe_kind(affine) == "an affine polytope"
    assert describe_kind(lag) == "a model in named parameters (ParametricUDEDesign)"
    assert describe_kind(loop.family()) == "a interval_plant family"
    with pytest.raises(ku.SpecError, match="A stability-region map sweeps .* an interval polynomial has neither"):
        ku.stability_region_data(example("bck-6.1"), "k1", "T", [0, 1], [1, 2])


@settings(max_examples=15, deadline=None)
@given(st.floats(0.2, 3.0), st.floats(0.3, 1.0), st.floats(1.0, 3.0), st.booleans(), st.integers(0, 2**31))
def test_region_property_any_filter_and_gain_matches_check_design(two_zeta, b_lo, b_hi, uncertain, seed):
    """Random second-order filters ``1 / (1 + 2 zeta x + x^2)`` and gains (known ``b = b_lo`` with
    ``b0 = 1``, or ``b`` in ``[b_lo, b_hi]``) on the first-order plant: every grid point of the map is
    ``check_design``'s verdict there."""
    rng = np.random.default_rng(seed)
    plant = replace(example("first-order").plant, b=(b_lo, b_hi) if uncertain else b_lo)
    design = _first_order(filter_den=(1.0, two_zeta, 1.0), plant=plant, b_nominal=1.0)
    k1 = np.sort(rng.uniform(-3, 6, 4)) + np.arange(4) * 1e-3
    T = np.sort(rng.uniform(0.05, 3, 4)) + np.arange(4) * 1e-3
    _assert_matches_check_design(design, ("k1", "T"), k1, T)


def test_points_whose_floats_cancel_are_decided_exactly():
    """At ``T = 0.6666666666666666`` (the double just below 2/3) and ``k1 = -0.5`` the ``s`` coefficient
    ``1 + T (k1 - 1)`` of the vertex ``f1 = -2`` is about ``5.6e-17 > 0`` exactly, while its terms are
    of size 1: floats cannot tell its sign, the point goes to the exact test and is robust (section 4.1's
    condition, in Fractions).  The nominal ``f1 = -1.25`` at ``T = 1.3333333333333333`` likewise."""
    from kharitonov_ude.plotting._common import grid_plan, grid_polynomials

    design = _first_order()
    k1 = np.array([-0.5, -0.25])
    T = np.array([0.6666666666666666, 1.3333333333333333])
    plan = grid_plan(design, (-1.25,))
    K, Tg = np.array([[-0.5], [-0.5]]), T
    _, clean = grid_polynomials(plan, K, Tg)
    assert not clean[0, 0] and not clean[1, plan.nominal]  # in doubt in floats: decided exactly
    region = _assert_matches_check_design(design, ("k1", "T"), k1, T)

    def robust(k, t):
        return k > -1 and 1 + Fraction(t) * (Fraction(k) - 1) > 0

    def nominal(k, t):
        return k > -1 and 1 + Fraction(t) * (Fraction(k) - Fraction(1, 4)) > 0

    assert region.robust.tolist() == [[robust(k, t) for k in k1] for t in T]
    assert region.nominal.tolist() == [[nominal(k, t) for k in k1] for t in T]
    assert region.robust[0, 0] and region.nominal[1, 0]  # both right at their boundaries, on the stable side
