"""Pictures: the data behind each figure is checked against independent methods
(the exact vertex test, Routh-Hurwitz conditions solved by hand, direct
polynomial evaluation); the drawings are checked for labels, legend and title."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import kharitonov_ude as ku  # noqa: E402
from kharitonov_ude import (  # noqa: E402
    IntervalPlant,
    IntervalPolynomial,
    ReferenceModel,
    SpecError,
    UDEDesign,
    check_design,
    example,
    is_hurwitz,
    root_counts_exact,
    sample_members,
    sample_roots,
)
from kharitonov_ude.cli._cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def soft_servo(T=0.02, k=(0.0, 0.0)):
    """The paper's servo (section 4.2, b = 1/J = 2500, Pm = s^2 + 10 s + 25) with a spring that may
    soften: ks/J in [-425, 425] instead of [0, 425]; bs/J in [0, 25]."""
    plant = IntervalPlant((0.0, 0.0), (-425.0, 0.0), (425.0, 25.0), 2500.0)
    return UDEDesign(plant, ReferenceModel((25.0, 10.0), 25.0), k, T)


@pytest.fixture(autouse=True)
def _close_figures(monkeypatch):
    def no_show(*args, **kwargs):  # drawing functions must never show
        raise AssertionError("show() was called")

    monkeypatch.setattr(plt, "show", no_show)
    yield
    plt.close("all")


# ----------------------------------------------------------------------------
# import hygiene
# ----------------------------------------------------------------------------


def test_import_and_data_functions_do_not_import_matplotlib():
    code = (
        "import sys, kharitonov_ude as k\n"
        "assert 'matplotlib' not in sys.modules, 'import'\n"
        "k.stability_region_data(k.example('servo'), 'k1', 'k2', [0, 1], [0, 1])\n"
        "k.value_set_data(k.example('servo'))\n"
        "k.root_cloud_data(k.example('servo'), 10)\n"
        "assert 'matplotlib' not in sys.modules, 'data'\n"
        "from kharitonov_ude.cli._cli import main\n"
        "assert main(['--example', 'servo']) == 0\n"
        "assert 'matplotlib' not in sys.modules, 'cli'\n"
    )
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_public_names_are_lazy_exports():
    for name in ku._PLOTTING:
        assert name in ku.__all__
        assert callable(getattr(ku, name))
    with pytest.raises(AttributeError):
        ku.no_such_plot  # noqa: B018


# ----------------------------------------------------------------------------
# stability regions
# ----------------------------------------------------------------------------


def _exact_robust(design, k, T):
    with warnings.catch_warnings():  # grids cross gains where Pm + Pk is not Hurwitz, on purpose
        warnings.simplefilter("ignore", ku.KharitonovWarning)
        return check_design(design.with_k(k), T).robustly_stable


def test_region_k1_k2_matches_vertex_test_at_sample_points():
    design = soft_servo()
    k1 = np.linspace(-60, 200, 53)
    k2 = np.linspace(-15, 30, 46)
    region = ku.stability_region_data(design, "k1", "k2", k1, k2)
    assert region.robust.shape == (46, 53)
    assert region.robust.any() and not region.robust.all()
    assert (region.nominal & ~region.robust).any(), "the price of robustness should be visible"
    rng = np.random.default_rng(1)
    picks = list(zip(rng.integers(0, 46, 40), rng.integers(0, 53, 40)))
    # and points on both sides of the boundary
    edge = np.argwhere(region.robust[:, 1:] != region.robust[:, :-1])[:10]
    picks += [(i, j) for i, j in edge] + [(i, j + 1) for i, j in edge]
    for i, j in picks:
        k = (k1[j], k2[i])
        assert region.robust[i, j] == _exact_robust(design, k, 0.02), (k, region.robust[i, j])
        nominal_pc = design.with_k(k).pc(region.nominal_f, 0.02)
        assert region.nominal[i, j] == (root_counts_exact(nominal_pc)[0] == 3)


def test_region_k_T_plane_matches_vertex_test():
    design = soft_servo()
    k2 = np.linspace(-20, 80, 41)
    T = np.geomspace(1e-3, 1.0, 37)
    region = ku.stability_region_data(design, "k2", "T", k2, T)
    assert region.T is None and region.point == (0.0, 0.02)
    assert region.robust.any() and not region.robust.all()
    rng = np.random.default_rng(2)
    for i, j in zip(rng.integers(0, 37, 40), rng.integers(0, 41, 40)):
        assert region.robust[i, j] == _exact_robust(design, (0.0, k2[j]), T[i])


def test_region_boundary_matches_routh_hurwitz_solved_by_hand():
    """For n = 2, Pc = c0 + c1 s + c2 s^2 + T s^3 with c0 = 25 + k1, c1 = u + T (c0 + f1),
    c2 = 1 + T (u + f2), u = 10 + k2.  For c0 > 0 the cubic is Hurwitz iff c1 c2 > T c0
    (Routh-Hurwitz), i.e. iff u exceeds the larger root of
    T u^2 + (1 + T f2 + T^2 (c0 + f1)) u + T (c0 + f1)(1 + T f2) - T c0.
    The traced boundary must follow the largest of the four vertices' roots."""
    T = 0.02
    design = soft_servo(T)
    k1 = np.linspace(-20, 200, 45)
    k2 = np.linspace(-6, 4, 81)
    region = ku.stability_region_data(design, "k1", "k2", k1, k2)
    vertex_f = list(design.vertex_f().values())

    def k2_star(k1v):
        c0 = 25 + k1v
        roots = []
        for f1, f2 in vertex_f:
            A, B = T * (c0 + f1), T * f2
            roots.append(max(np.roots([T, 1 + B + T * A, A * (1 + B) - T * c0]).real))
        return max(roots) - 10

    dy = k2[1] - k2[0]
    points = np.vstack(region.boundary)
    inner = points[(points[:, 0] > -19) & (points[:, 0] < 199)]
    assert inner.shape[0] > 20
    for x, y in inner:
        assert abs(y - k2_star(x)) < dy, (x, y, k2_star(x))


def test_region_k1_T_boundary_of_the_first_order_example_is_T_equals_1_over_1_minus_k1():
    """Section 4.1's plant x' = f x + u, 0.5 <= f <= 2 (f1 = -f in [-2, -0.5]), am = 1:
    Pc = T s^2 + (1 + T (1 + k1 + f1)) s + (1 + k1) is robustly stable iff k1 > -1 and
    1 + T (k1 - 1) > 0, so the boundary is T = 1 / (1 - k1) for -1 < k1 < 1 (T_max = 1 at k1 = 0)."""
    k1 = np.linspace(-0.9, 0.8, 35)
    T = np.geomspace(0.1, 20.0, 120)
    region = ku.stability_region_data(example("first-order"), "k1", "T", k1, T)
    points = np.vstack(region.boundary)
    curve = points[points[:, 0] > -0.89]
    assert curve.shape[0] > 30
    ratio = T[1] / T[0]
    exact = 1 / (1 - curve[:, 0])
    assert np.all(np.abs(np.log(curve[:, 1] / exact)) < np.log(ratio))
    at_zero = curve[np.argmin(np.abs(curve[:, 0]))]
    assert abs(at_zero[0]) < 0.03 and abs(at_zero[1] - 1.0) < 0.1


def test_region_boundary_lies_between_opposite_exact_verdicts():
    design = soft_servo()
    k2 = np.linspace(-20, 80, 26)
    T = np.geomspace(1e-3, 1.0, 24)
    region = ku.stability_region_data(design, "k2", "T", k2, T)
    points = np.vstack(region.boundary)
    assert points.shape[0] > 10
    for x, y in points[::3]:
        # marching squares puts every vertex on a grid edge: find the two nodes it lies between
        j = np.searchsorted(k2, x)
        i = np.searchsorted(T, y)
        on_vertical = np.isclose(x, k2).any()
        if on_vertical:
            j = int(np.argmin(abs(k2 - x)))
            a, b = (k2[j], T[i - 1]), (k2[j], T[i])
        else:
            i = int(np.argmin(abs(T - y)))
            a, b = (k2[j - 1], T[i]), (k2[j], T[i])
        verdicts = {_exact_robust(design, (0.0, p[0]), p[1]) for p in (a, b)}
        assert verdicts == {True, False}, (x, y, a, b)


def test_nominal_region_contains_robust_region_and_margins_agree():
    design = soft_servo(0.01)
    region = ku.stability_region_data(design, "k1", "k2", np.linspace(-40, 100, 30), np.linspace(-20, 20, 30))
    assert not (region.robust & ~region.nominal).any()
    clear = np.abs(region.margin) > 1e-6
    assert np.array_equal(region.robust[clear], region.margin[clear] > 0)
    clear = np.abs(region.nominal_margin) > 1e-6
    assert np.array_equal(region.nominal[clear], region.nominal_margin[clear] > 0)


def test_region_nominal_argument_is_the_paper_nominal_plant():
    design = example("servo")  # robust for every T: the nominal region (ks = bs = 0) is a superset
    region = ku.stability_region_data(design, "k1", "k2", np.linspace(-30, 10, 9), np.linspace(-12, 5, 9), nominal=(0, 0))
    assert region.nominal_f == (0.0, 0.0)
    for i, j in [(0, 0), (4, 4), (8, 8), (2, 7)]:
        k = (region.x[j], region.y[i])
        assert region.nominal[i, j] == is_hurwitz(design.with_k(k).pc((0.0, 0.0)))


@st.composite
def designs(draw):
    n = draw(st.integers(1, 3))
    poles = draw(st.lists(st.floats(0.5, 8.0), min_size=n, max_size=n))
    am = np.polynomial.polynomial.polyfromroots([-p for p in poles])[:-1]
    centre = draw(st.lists(st.floats(-5, 5), min_size=n, max_size=n))
    width = draw(st.lists(st.floats(0, 6), min_size=n, max_size=n))
    plant = IntervalPlant(tuple(0.0 for _ in range(n)), tuple(c - w for c, w in zip(centre, width)),
                          tuple(c + w for c, w in zip(centre, width)))  # fmt: skip
    T = draw(st.floats(1e-3, 2.0))
    return UDEDesign(plant, ReferenceModel(tuple(am), 1.0), None, T)


@settings(max_examples=25, deadline=None)
@given(designs(), st.integers(0, 2**31))
def test_region_property_every_point_matches_check_design(design, seed):
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(-10, 10, 5)) + np.arange(5) * 1e-3
    if design.n == 1:
        names, y = ("k1", "T"), np.geomspace(1e-3, 3.0, 4)
    else:
        names, y = ("k1", f"k{design.n}"), np.sort(rng.uniform(-10, 10, 4)) + np.arange(4) * 1e-3
    region = ku.stability_region_data(design, *names, x, y)
    for i, yv in enumerate(y):
        for j, xv in enumerate(x):
            k = list(design.k)
            k[0] = xv
            T = design.T
            if names[1] == "T":
                T = yv
            else:
                k[design.n - 1] = yv
            assert region.robust[i, j] == _exact_robust(design, k, T)


def test_region_bad_input_is_a_spec_error():
    design = soft_servo()
    with pytest.raises(SpecError, match="unknown design parameter 'k3'"):
        ku.stability_region_data(design, "k1", "k3", [0, 1], [0, 1])
    with pytest.raises(SpecError, match="different"):
        ku.stability_region_data(design, "k1", "k1", [0, 1], [0, 1])
    with pytest.raises(SpecError, match="increasing"):
        ku.stability_region_data(design, "k1", "k2", [1, 0], [0, 1])
    with pytest.raises(SpecError, match="> 0"):
        ku.stability_region_data(design, "k1", "T", [0, 1], [0, 1])
    with pytest.raises(SpecError, match="controller.T"):
        ku.stability_region_data(UDEDesign(design.plant, design.reference), "k1", "k2", [0, 1], [0, 1])


# ----------------------------------------------------------------------------
# T_max map
# ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tmax_map():
    # k1 from below -25 (Pm + Pk not Hurwitz: no T works) to above 400 (c0 + f1 > 0 at every vertex:
    # T_max unbounded for large k2); k2 across the band where the admissible set is disconnected
    return ku.tmax_map_data(soft_servo(0.02), "k1", "k2", np.linspace(-40, 560, 9), np.linspace(-8, 40, 7))


def test_tmax_map_inside_is_robust_outside_is_not(tmax_map):
    design = soft_servo()
    tm = tmax_map.T_max
    assert (tm == 0).any() and np.isinf(tm).any() and (np.isfinite(tm) & (tm > 0)).any()
    for i, k2 in enumerate(tmax_map.y):
        for j, k1 in enumerate(tmax_map.x):
            k, t = (k1, k2), tm[i, j]
            if t == 0:
                assert not _exact_robust(design, k, 1e-6), k
            elif np.isinf(t):
                assert all(_exact_robust(design, k, T) for T in (1e-4, 0.1, 10.0, 1e4)), k
            else:
                assert _exact_robust(design, k, 0.999 * t) and _exact_robust(design, k, 0.5 * t), (k, t)
                assert not _exact_robust(design, k, 1.001 * t), (k, t)


def test_tmax_map_agrees_with_the_stability_region_at_fixed_T(tmax_map):
    """Two exact methods: T < T_max must be robust at the region's fixed T, unless the set is disconnected."""
    for T in (0.005, 0.02, 0.1):
        region = ku.stability_region_data(soft_servo(T), "k1", "k2", tmax_map.x, tmax_map.y)
        below = tmax_map.T_max > T
        assert np.array_equal(region.robust[below], np.ones(below.sum(), dtype=bool))
        connected = ~tmax_map.disconnected
        assert np.array_equal(region.robust[connected], below[connected])
    # the map marks disconnected sets honestly: some T above T_max is robust again
    assert tmax_map.disconnected.any()
    for i, j in np.argwhere(tmax_map.disconnected):
        k = (tmax_map.x[j], tmax_map.y[i])
        lo, hi = ku.admissible_T(soft_servo().with_k(k)).intervals[1]
        T = 2 * lo if hi is None else (lo + hi) / 2
        assert lo > tmax_map.T_max[i, j] and _exact_robust(soft_servo(), k, T)


def test_tmax_map_bad_input():
    with pytest.raises(SpecError, match="T is its value"):
        ku.tmax_map_data(soft_servo(), "k1", "T", [0, 1], [1e-3, 1e-2])


# ----------------------------------------------------------------------------
# value sets
# ----------------------------------------------------------------------------


def _pv(coeffs, s):
    return np.polynomial.polynomial.polyval(s, np.asarray(coeffs, dtype=float))


def test_value_set_vertices_are_the_vertex_polynomials_at_jw():
    design = soft_servo(0.005)
    w = np.array([0.0, 0.7, 3.0, 11.0, 150.0])
    data = ku.value_set_data(design, w, normalize=False)
    for name, coeffs in design.vertex_polynomials().items():
        np.testing.assert_allclose(data.pc_vertices[name], _pv(coeffs, 1j * w), rtol=1e-12, atol=1e-9)
    normed = ku.value_set_data(design, w)
    for name in data.pc_vertices:
        np.testing.assert_allclose(normed.pc_vertices[name] * normed.pc_scale, data.pc_vertices[name], rtol=1e-12)
    np.testing.assert_array_equal(normed.contains_origin, data.contains_origin)


def test_pc_rectangle_is_the_rotated_scaled_shifted_q_rectangle_and_holds_every_member():
    design = soft_servo(0.01)
    w = np.geomspace(0.3, 300, 15)
    data = ku.value_set_data(design, w, normalize=False)
    T = design.T
    # Q rectangle: axis-parallel, corners = Kharitonov values
    q = data.q_rectangle
    assert np.allclose(q[:, 0].imag, q[:, 1].imag) and np.allclose(q[:, 1].real, q[:, 2].real)
    d = _pv(design.pm_plus_pk, 1j * w)
    np.testing.assert_allclose(data.pc_rectangle, d[:, None] + 1j * w[:, None] * T * q, rtol=1e-12)
    # every member's Pc(jw) lies in the Pc rectangle (checked back in Q coordinates)
    members = sample_members(design, 300, seed=5)
    for f in members[:50]:
        value = _pv(design.pc(f), 1j * w)
        z = (value - d) / (1j * w * T)
        lo, hi = q[:, 0], q[:, 2]
        tol = 1e-9 * np.abs(q).max(axis=1)
        assert np.all((lo.real - tol <= z.real) & (z.real <= hi.real + tol))
        assert np.all((lo.imag - tol <= z.imag) & (z.imag <= hi.imag + tol))


def test_zero_exclusion_for_a_robust_design():
    design = soft_servo(0.005)
    assert check_design(design).robustly_stable
    data = ku.value_set_data(design, np.concatenate([[0.0], np.geomspace(1e-2, 1e4, 3000)]))
    assert not data.contains_origin.any()


def test_failing_family_shows_the_origin_entering_and_it_is_a_real_member():
    """At a frequency where 0 is in the value set, solve Q(jw) = -D(jw)/(jwT) for f: that f is in
    the box and its Pc has the root jw (by continuity, members nearby are unstable): an independent
    witness that the family is not robustly stable."""
    design = soft_servo(0.05)
    assert not check_design(design).robustly_stable
    assert is_hurwitz(design.pc(((-425 + 425) / 2, 12.5)))  # the centre is stable: 0 must enter
    data = ku.value_set_data(design)  # automatic sweep picks frequencies where 0 enters
    assert data.contains_origin.any() and not data.contains_origin.all()
    beta = design.pm_plus_pk
    for w in data.omega[data.contains_origin]:
        z = -_pv(beta, 1j * w) / (1j * w * design.T)
        f1 = z.real - beta[0] + w**2
        f2 = z.imag / w - beta[1]
        assert -425 - 1e-9 <= f1 <= 425 + 1e-9 and -1e-9 <= f2 <= 25 + 1e-9
        assert abs(_pv(design.pc((f1, f2)), 1j * w)) < 1e-9 * abs(_pv(beta, 1j * w)) + 1e-9
        # that member has a root at jw (up to rounding): on the stability boundary
        assert abs(ku.max_real_part(design.pc((f1, f2)))) < 1e-7


def test_interval_polynomial_value_sets():
    # Bhattacharyya, Chapellat & Keel, Ex. 6.1: robustly stable -> 0 excluded
    data = ku.value_set_data(example("bck-6.1"), np.geomspace(1e-2, 1e2, 2000))
    assert data.kind == "interval" and data.pc_rectangle is None
    assert not data.contains_origin.any()
    # s^3 + s^2 + s + c, c in [0.5, 2]: c < 1 stable, c = 1 has roots +-j, so 0 is in the value set at w = 1
    family = IntervalPolynomial((0.5, 1, 1, 1), (2, 1, 1, 1))
    data = ku.value_set_data(family, [0.5, 1.0, 2.0])
    assert data.contains_origin.tolist() == [False, True, False]


def test_value_set_bad_input():
    with pytest.raises(SpecError, match="omegas"):
        ku.value_set_data(soft_servo(), [-1.0, 2.0])
    with pytest.raises(SpecError, match="target"):
        ku.value_set_data("servo")


# ----------------------------------------------------------------------------
# root clouds
# ----------------------------------------------------------------------------


def test_root_cloud_data_matches_sampling_and_vertex_roots():
    design = soft_servo(0.05)
    data = ku.root_cloud_data(design, 400, seed=3)
    np.testing.assert_allclose(np.sort_complex(data.roots), np.sort_complex(sample_roots(design, 400, 3)))
    members = sample_members(design, 400, 3)
    for i in range(0, 400, 37):
        assert data.stable[i] == is_hurwitz(design.pc(members[i]))
    assert data.stable.any() and not data.stable.all()
    clear = np.abs(data.roots.real.max(axis=1)) > 1e-6
    np.testing.assert_array_equal(data.stable[clear], data.roots.real.max(axis=1)[clear] < 0)
    for name, coeffs in design.vertex_polynomials().items():
        np.testing.assert_allclose(
            np.sort_complex(data.vertex_roots[name]), np.sort_complex(np.roots(coeffs[::-1])), rtol=1e-8
        )
    sampled = ku.root_cloud_data(design, 400, seed=3, alpha="sampled")
    assert sampled.alpha_source == "sampled"
    assert sampled.alpha == pytest.approx(-max(np.concatenate([data.roots.ravel(), *data.vertex_roots.values()]).real))
    given_alpha = ku.root_cloud_data(design, 10, alpha=2.5)
    assert (given_alpha.alpha, given_alpha.alpha_source) == (2.5, "given")


def test_root_cloud_decay_line_is_the_exact_decay_rate_and_bounds_every_sampled_root():
    design = soft_servo(0.02)
    data = ku.root_cloud_data(design, 3000, seed=4)
    assert data.alpha_source == "exact" and data.alpha == ku.decay_rate(design)
    assert data.alpha > 0 and data.stable.all()
    # the edge theorem's decay rate is a bound for every member: no sampled root right of the line
    assert data.roots.real.max() <= -data.alpha + 1e-9
    # ... and it is attained in the box, so the sampled estimate is not far above it
    assert -data.roots.real.max() < 1.5 * data.alpha
    # every kind now gets the exact decay rate by default (the margins engine reads the family);
    # an interval polynomial's line bounds its sampled roots as well
    cloud = ku.root_cloud_data(example("bck-6.1"), 500)
    assert cloud.alpha_source == "exact" and cloud.alpha == ku.decay_rate(example("bck-6.1"))
    assert cloud.roots.real.max() <= -cloud.alpha + 1e-9


# ----------------------------------------------------------------------------
# drawings: labels with units, legend, title; ax handling
# ----------------------------------------------------------------------------


def _assert_figure_quality(ax):
    assert ax.get_xlabel() and "(" in ax.get_xlabel(), ax.get_xlabel()
    assert ax.get_ylabel() and "(" in ax.get_ylabel(), ax.get_ylabel()
    assert ax.get_title()
    legend = ax.get_legend()
    assert legend is not None and len(legend.get_texts()) >= 2


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_drawing_functions_return_the_axes_they_draw_on():
    design = soft_servo(0.05)
    region = ku.stability_region_data(design, "k1", "k2", np.linspace(-40, 60, 12), np.linspace(-20, 20, 12))
    calls = [
        lambda ax: ku.plot_stability_region(region, ax=ax),
        lambda ax: ku.plot_stability_region(design, "k2", "T", np.linspace(-20, 60, 10), np.geomspace(1e-3, 1, 10), ax=ax),
        lambda ax: ku.plot_value_sets(design, ax=ax),
        lambda ax: ku.plot_value_sets(design, which="q", ax=ax),
        lambda ax: ku.plot_value_sets(example("bck-6.1"), ax=ax),
        lambda ax: ku.plot_root_cloud(design, 200, ax=ax),
        lambda ax: ku.plot_root_cloud(ku.root_cloud_data(example("servo"), 100), ax=ax),
        lambda ax: ku.plot_tmax_map(design, "k1", "k2", np.linspace(-40, 560, 5), np.linspace(-8, 40, 4), ax=ax),
    ]
    for call in calls:
        fig, ax = plt.subplots()
        assert call(ax) is ax
        _assert_figure_quality(ax)
        fig.canvas.draw()  # renders without error
        plt.close(fig)
    fig, ax = plt.subplots()
    assert ku.plot_root_cloud(design, 50) is ax  # ax=None: the current Axes


def test_region_drawing_shows_log_T_axis_and_design_point():
    design = soft_servo(0.02)
    fig, ax = plt.subplots()
    ku.plot_stability_region(design, "k2", "T", np.linspace(-20, 60, 10), np.geomspace(1e-3, 1, 10), ax=ax)
    assert ax.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "the design" in labels and "robust boundary" in labels
    assert ax.get_ylabel().endswith("$T$ (s)") and "s}^{-1}" in ax.get_xlabel()


def test_value_set_drawing_reports_the_origin_entering():
    fig, ax = plt.subplots()
    ku.plot_value_sets(soft_servo(0.05), ax=ax)
    assert "0 lies in the value set" in ax.get_title()
    assert "value set holding 0" in [t.get_text() for t in ax.get_legend().get_texts()]
    fig, ax = plt.subplots()
    ku.plot_value_sets(soft_servo(0.005), ax=ax)
    assert "0 excluded" in ax.get_title()


# ----------------------------------------------------------------------------
# readability: legends clear of the data, readable scales, round contours, few value sets
# ----------------------------------------------------------------------------


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_legends_sit_outside_the_axes():
    design = soft_servo(0.05)
    calls = [
        lambda ax: ku.plot_root_cloud(design, 200, ax=ax),
        lambda ax: ku.plot_root_cloud(example("servo"), 200, ax=ax),
        lambda ax: ku.plot_value_sets(design, ax=ax),
        lambda ax: ku.plot_stability_region(design, "k1", "k2", np.linspace(-40, 60, 12), np.linspace(-20, 20, 12), ax=ax),
        lambda ax: ku.plot_tmax_map(design, "k1", "k2", np.linspace(-40, 560, 5), np.linspace(-8, 40, 4), ax=ax),
    ]
    for call in calls:
        fig, ax = plt.subplots(figsize=(7, 6), layout="constrained")
        call(ax)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        legend = ax.get_legend().get_window_extent(renderer)
        assert not _overlap(legend, ax.get_window_extent(renderer))
        assert not _overlap(legend, ax.xaxis.label.get_window_extent(renderer))  # and clear of the x label
        assert fig.bbox.contains(legend.x0, legend.y0) and fig.bbox.contains(legend.x1, legend.y1)  # on the page
        plt.close(fig)


def test_symlog_threshold_separates_slow_and_fast_roots():
    from kharitonov_ude.plotting._rootcloud import symlog_threshold

    rng = np.random.default_rng(0)
    slow, fast = -rng.uniform(2.6, 9.5, 200), -rng.uniform(190, 230, 100)  # the servo's two groups
    assert symlog_threshold(np.concatenate([slow, fast])) == 20.0  # 1.5 x 9.5 = 14.25 -> 20
    assert symlog_threshold(-rng.uniform(0.1, 60, 300)) is None  # one spread: a linear axis
    assert symlog_threshold(-rng.uniform(0.1, 60, 300), forced=True) > 0
    assert symlog_threshold(np.array([])) is None


def test_servo_root_cloud_is_readable_near_the_imaginary_axis():
    """The servo (T = 5 ms) has a filter pole near -1/T = -200 and its slow roots within -10 < Re s < -2.
    The slow roots must fill the linear part of the axis, and the axis must carry enough tick labels."""
    data = ku.root_cloud_data(example("servo"), 500, seed=1)
    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    ku.plot_root_cloud(data, ax=ax)
    fig.canvas.draw()
    assert ax.get_xscale() == "symlog"
    threshold = ax.xaxis.get_transform().linthresh
    re = data.roots.real.ravel()
    slow = re[re > -50]
    assert slow.size == 2 * data.samples  # two slow roots per member, one fast
    assert slow.min() > -threshold and -slow.min() > threshold / 4  # inside the linear part, and filling it
    lo, hi = ax.get_xlim()
    assert lo < re.min() and hi > 0  # every root and the imaginary axis are in view
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert len(labels) >= 6, labels
    # the slow part spans more than a quarter of the axis width (it was a 3 % stripe)
    x = ax.transData.transform(np.column_stack([[slow.min(), 0.0], [0.0, 0.0]]))[:, 0]
    assert (x[1] - x[0]) / ax.get_window_extent().width > 1 / 4


def test_round_levels():
    from kharitonov_ude.plotting._common import nice_ceil, round_levels

    assert round_levels(0.0095, 0.65) == [0.01, 0.02, 0.05, 0.1, 0.2, 0.5]
    many = round_levels(1e-4, 1e4)
    assert 2 <= len(many) <= 7 and all(1e-4 < v < 1e4 for v in many)
    assert round_levels(0.3, 0.4) == [] and round_levels(0.0, 1.0) == []
    assert [nice_ceil(x) for x in (0.7, 1.0, 1.2, 3.0, 14.25, 60.0)] == [1.0, 1.0, 2.0, 5.0, 20.0, 100.0]


def test_tmax_contours_are_round_unbroken_and_labelled(tmax_map):
    from matplotlib.contour import ContourSet

    fig, ax = plt.subplots(layout="constrained")
    ku.plot_tmax_map(tmax_map, ax=ax)
    sets = [c for c in ax.get_children() if isinstance(c, ContourSet)]
    white = [c for c in sets if list(c.levels) != [tmax_map.T]]
    assert len(white) == 1
    levels = list(white[0].levels)
    assert levels
    for v in levels:
        mantissa = v / 10.0 ** np.floor(np.log10(v) + 1e-12)
        assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9, v
    assert all(abs(np.log(v / tmax_map.T)) > np.log(1.05) for v in levels)  # the design's T is drawn in red
    assert len(white[0].labelTexts) >= len(levels)  # every level labelled
    # labels drawn beside, not cut into, the lines: the segments are contourpy's own
    import contourpy

    z = np.where(np.isfinite(tmax_map.T_max) & (tmax_map.T_max > 0), tmax_map.T_max, np.nan)
    gen = contourpy.contour_generator(tmax_map.x, tmax_map.y, z, line_type=contourpy.LineType.Separate)
    for level, segments in zip(levels, white[0].allsegs):
        assert len(segments) == len(gen.lines(level))


def _band_by_solving(design, omega):
    """Where 0 is in the Pc value set, found independently: solve Q(jw) = -D(jw)/(jwT) for the plant
    parameters (Re Q = beta_1 + f_1 - w^2, Im Q = w (beta_2 + f_2)) and ask whether they are in the box."""
    beta = design.pm_plus_pk
    z = -_pv(beta, 1j * omega) / (1j * omega * design.T)
    f1 = z.real - beta[0] + omega**2
    f2 = z.imag / omega - beta[1]
    (lo1, lo2), (hi1, hi2) = design.plant.f_lower, design.plant.f_upper
    return (lo1 <= f1) & (f1 <= hi1) & (lo2 <= f2) & (f2 <= hi2)


def test_failing_value_sets_show_one_clear_frequency_and_the_band():
    design = soft_servo(0.05)
    data = ku.value_set_data(design)
    fine = np.geomspace(1.0, 10.0, 200_001)
    inside = _band_by_solving(design, fine)
    true_lo, true_hi = fine[inside].min(), fine[inside].max()
    assert inside[np.argmax(inside) : len(inside) - np.argmax(inside[::-1])].all()  # one band
    band_lo, band_hi = data.origin_band
    step = np.log(1.01)  # the dense sweep's step is about 0.2 % here
    assert abs(np.log(band_lo / true_lo)) < step and abs(np.log(band_hi / true_hi)) < step
    hits = data.omega[data.contains_origin]
    assert hits.size == 1 and true_lo < hits[0] < true_hi  # one value set holding 0, inside the band
    others = data.omega[~data.contains_origin]
    assert np.all((others < band_lo / 1.5) | (others > band_hi * 1.5))  # neighbours clearly outside
    assert data.to_dict()["origin_band"] == [band_lo, band_hi]
    fig, ax = plt.subplots()
    ku.plot_value_sets(data, ax=ax)
    assert f"0 enters at ω = {band_lo:.4g}" in ax.get_title()
    assert any(t.get_text().startswith("ω = ") for t in ax.texts)  # the red rectangle's frequency is written
    # frequencies that miss the band: the picture says 0 is excluded at those, and where it is not
    fig, ax = plt.subplots()
    ku.plot_value_sets(design, [1.0, 10.0], ax=ax)
    assert "0 excluded at the 2 frequencies shown, but it lies in the value sets" in ax.get_title()
    assert ku.value_set_data(soft_servo(0.005)).origin_band is None


# ----------------------------------------------------------------------------
# CLI --plot
# ----------------------------------------------------------------------------

FAILING_SPEC = """
[plant]
a = [0.0, 0.0]
f_lower = [-425.0, 0.0]
f_upper = [425.0, 25.0]
b = 2500.0
[reference]
am = [25.0, 10.0]
[controller]
k = [0.0, 0.0]
T = 0.05
"""


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_cli_plot_writes_png_and_keeps_the_verdict_exit_code(tmp_path, capsys):
    out = tmp_path / "servo.png"
    assert main(["--example", "servo", "--plot", str(out), "--samples", "200", "--plot-samples", "200"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    spec = tmp_path / "soft.toml"
    spec.write_text(FAILING_SPEC)
    out2 = tmp_path / "soft.png"
    assert main([str(spec), "--plot", str(out2), "--samples", "200", "--plot-samples", "200"]) == 1
    assert out2.stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["servo.png", "soft.png", "soft.toml"]  # no temp files


def test_cli_plot_adds_no_warning_lines(tmp_path, capsys):
    spec = tmp_path / "bad_pk.toml"
    spec.write_text(FAILING_SPEC.replace("k = [0.0, 0.0]", "k = [-30.0, 0.0]"))  # Pm + Pk not Hurwitz
    assert main([str(spec), "--plot", str(tmp_path / "x.png"), "--samples", "50", "--plot-samples", "50"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("kharitonov-check: warning: controller.k")


def test_cli_plot_refuses_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "fig.png"
    out.write_bytes(b"keep me")
    assert main(["--example", "servo", "--plot", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # refused before any work
    assert captured.err.count("\n") == 1 and "already exists" in captured.err and "--force" in captured.err
    assert out.read_bytes() == b"keep me"
    assert main(["--example", "servo", "--plot", str(out), "--force", "--samples", "50", "--plot-samples", "50"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--force"], "--force only applies"),
        (["--plot", "{tmp}/missing/x.png"], "does not exist"),
        (["--plot", "{tmp}/x.nosuchformat"], "unknown image type"),
        (["--plot", "{tmp}"], "is a directory"),
    ],
)
def test_cli_plot_bad_targets(tmp_path, capsys, args, message):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["--example", "servo", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_save_is_atomic_a_failed_save_leaves_the_old_file(tmp_path, monkeypatch):
    from kharitonov_ude.plotting._figure import save_figure

    out = tmp_path / "fig.png"
    out.write_bytes(b"old")
    fig = matplotlib.figure.Figure()

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(OSError):
        save_figure(fig, out, force=True)
    assert out.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["fig.png"]


def test_results_are_json_ready():
    import json

    design = soft_servo(0.05)
    results = [
        ku.stability_region_data(design, "k1", "k2", [0, 10, 20], [-5, 0, 5]),
        ku.tmax_map_data(design, "k1", "k2", [-30, 500], [0, 20]),
        ku.value_set_data(design, [0.0, 1.0, 3.5]),
        ku.value_set_data(example("bck-6.1"), [1.0]),
        ku.root_cloud_data(design, 5),
    ]
    for result in results:
        text = json.dumps(result.to_dict(), allow_nan=False)
        assert json.loads(text)
    tm = results[1].to_dict()["T_max"]
    assert None in tm[1] and 0.0 in tm[0]  # inf -> null, "no T works" -> 0
