"""Pictures of every family kind (issue 11): value sets and root clouds read the family.

Checked against independent methods: the value set at one frequency against the images of densely
sampled members and of every box corner (it is their convex hull), whether 0 lies in it against a
linear program in the parameters (a member with ``p(jw) = 0``), the lines of a root cloud against
the sampled roots they must bound; and ``kharitonov-check --plot`` for every kind of spec.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import kharitonov_ude as ku  # noqa: E402
from kharitonov_ude.analysis._montecarlo import family_of  # noqa: E402
from kharitonov_ude.cli._cli import main  # noqa: E402
from kharitonov_ude.spec._spec import load_spec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


# ----------------------------------------------------------------------------
# random families of every kind
# ----------------------------------------------------------------------------


def random_interval(rng, domain="continuous"):
    m = int(rng.integers(2, 6))
    if domain == "discrete":
        lo = rng.uniform(-0.4, 0.2, m)
        return ku.IntervalPolynomial(list(lo) + [1.0], list(lo + rng.uniform(0, 0.2, m)) + [1.0], domain=domain)
    lo = rng.uniform(0.5, 5, m)
    return ku.IntervalPolynomial(list(lo) + [1.0], list(lo * rng.uniform(1, 1.5, m)) + [1.0])


def random_loop(rng):
    nc = list(rng.uniform(0.5, 3, int(rng.integers(1, 4))))
    dc = list(rng.uniform(0.5, 3, int(rng.integers(1, 3)))) + [1.0]
    nl = rng.uniform(0.3, 2, int(rng.integers(1, 3)))
    dl = rng.uniform(0.3, 3, int(rng.integers(2, 4)))
    return ku.IntervalPlantLoop(nc, dc, list(nl), list(nl * rng.uniform(1, 1.6, nl.size)), list(dl) + [1.0],
                                list(dl * rng.uniform(1, 1.6, dl.size)) + [1.0])


def random_affine(rng, domain="continuous"):
    m = int(rng.integers(3, 5))
    scale = 0.15 if domain == "discrete" else 2.0
    constant = list(rng.uniform(-scale, scale, m)) + [1.0]
    params = {}
    for j in range(int(rng.integers(1, 4))):
        coeffs = list(rng.uniform(-scale, scale, m)) + [0.0]
        params[f"q{j + 1}"] = ((float(-rng.uniform(0, 1)), float(rng.uniform(0, 1))), coeffs)
    return ku.AffinePolynomial(constant, params, domain=domain)


def random_ude(rng):
    plant = ku.IntervalPlant((0.0, 0.0), (float(-rng.uniform(0, 50)), 0.0), (float(rng.uniform(50, 400)), 20.0),
                             (2000.0, 3000.0) if rng.random() < 0.7 else 2500.0)
    filt = [([1.0], [1.0, 1.0]), ([1.0], [1.0, 2.0, 1.0]), ([1.0], [1.0, 3.0, 3.0, 1.0])][int(rng.integers(0, 3))]
    return ku.UDEDesign(plant, ku.ReferenceModel((25.0, 10.0), 25.0), (float(rng.uniform(0, 30)), 5.0),
                        float(rng.uniform(0.002, 0.02)), filter_num=filt[0], filter_den=filt[1], b_nominal=2500.0)


MAKERS = {
    "interval": random_interval,
    "interval-discrete": lambda rng: random_interval(rng, "discrete"),
    "loop": random_loop,
    "affine": random_affine,
    "affine-discrete": lambda rng: random_affine(rng, "discrete"),
    "ude": random_ude,
}


def _inside_polygon(points, polygon, rtol=1e-9):
    """Each point (N,) inside the convex counter-clockwise polygon (V,), up to rounding."""
    edge = np.roll(polygon, -1) - polygon
    rel = points[:, None] - polygon[None, :]
    cross = edge.real[None, :] * rel.imag - edge.imag[None, :] * rel.real
    scale = max(np.abs(polygon).max(), np.abs(points).max())
    return np.all(cross >= -rtol * scale**2, axis=1)


def _values(polys, z):
    """Values of polynomials (N, m + 1), lowest power first, at the points z (W,): shape (W, N)."""
    polys = np.asarray(polys, dtype=float)
    return (z[:, None] ** np.arange(polys.shape[1])[None, :]) @ polys.T


def _frequencies(family, count=9):
    if family.domain == "discrete":
        return np.linspace(0.05, np.pi - 0.05, count)
    return np.geomspace(0.05, 50, count)


# ----------------------------------------------------------------------------
# value sets
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("kind, seed", [(k, s) for k in MAKERS for s in range(4)])
def test_value_set_is_the_hull_of_the_corner_images_and_holds_every_sampled_member(kind, seed):
    rng = np.random.default_rng(seed)
    model = MAKERS[kind](rng)
    family = family_of(model)
    w = _frequencies(family)
    data = ku.value_set_data(model, w, normalize=False)
    z = np.exp(1j * w) if family.domain == "discrete" else 1j * w
    members = ku.sample_members(family, 400, seed=seed)
    values = _values(family.polynomials(members), z)
    corners = np.array(list(itertools.product(*zip(family.lower, family.upper))))
    corner_values = _values(family.polynomials(corners), z)
    for i in range(w.size):
        polygon = data.polygon[i]
        assert _inside_polygon(values[i], polygon).all()
        assert _inside_polygon(corner_values[i], polygon).all()
        # ... and the polygon is no larger: each of its corners is the image of a box corner
        gap = np.abs(polygon[:, None] - corner_values[i][None, :]).min(axis=1)
        assert gap.max() <= 1e-9 * np.abs(corner_values[i]).max()
        for name, v in data.points.items():  # the test set's points are members, inside
            assert _inside_polygon(np.array([v[i]]), polygon).all(), name


def _lp_member_at_zero(family, z: complex) -> bool:
    """Independent: is there a member with ``p(z) = 0``?  A linear program in the box parameters
    (and ``t = 1/r`` for an uncertain UDE gain: ``B + sum q_j C_j + t (A - B) = 0``)."""
    from scipy.optimize import linprog

    def val(p):
        return complex(np.polynomial.polynomial.polyval(z, [float(c) for c in p]))

    free = [j for j in range(family.dimension) if j != family.gain_index]
    cols = [val(family.C[j]) for j in free]
    bounds = [(family.lower[j], family.upper[j]) for j in free]
    if family.gain_index is None:
        rhs = -val(family.A)
    else:
        g, b0 = family.gain_index, float(family.gain_nominal)
        A, B = val(family.A), val(family.B)
        cols.append(A - B)
        t = sorted((family.lower[g] / b0, family.upper[g] / b0))
        bounds.append((t[0], t[1]))
        rhs = -B
    # minimise |residual|_1 with slacks: feasible with zero residual iff a member has p(z) = 0
    k = len(cols)
    Aeq = np.zeros((2, k + 4))
    Aeq[0, :k] = [c.real for c in cols]
    Aeq[1, :k] = [c.imag for c in cols]
    Aeq[:, k:] = [[1, -1, 0, 0], [0, 0, 1, -1]]
    cost = np.r_[np.zeros(k), np.ones(4)]
    res = linprog(cost, A_eq=Aeq, b_eq=[rhs.real, rhs.imag], bounds=bounds + [(0, None)] * 4, method="highs")
    scale = max(abs(rhs), *(abs(c) * max(abs(lo), abs(hi)) for c, (lo, hi) in zip(cols, bounds)))
    return res.status == 0 and res.fun <= 1e-9 * scale


@pytest.mark.parametrize("name", ["gkt-loop", "pid-uncertain-gain", "polytope-edges", "schur-interval",
                                  "servo-gain-filter"])
def test_origin_in_the_value_set_agrees_with_a_linear_program(name):
    model = load_spec(EXAMPLES / f"{name}.toml").target
    family = family_of(model)
    if family.domain == "discrete":
        w = np.linspace(0, np.pi, 61)
    else:
        band = ku.value_set_data(model).origin_band
        w = np.geomspace(0.05, 50, 41)
        if band is not None:  # frequencies inside and around the band where 0 enters
            w = np.sort(np.concatenate([w, np.geomspace(band[0] / 1.2, band[1] * 1.2, 25)]))
    data = ku.value_set_data(model, w)
    z = np.exp(1j * w) if family.domain == "discrete" else 1j * w
    expected = np.array([_lp_member_at_zero(family, zi) for zi in z])
    if name != "servo-gain-filter":
        assert expected.any()  # the failing examples: 0 does enter
    np.testing.assert_array_equal(data.contains_origin, expected)


def test_uncertain_gain_value_set_is_the_hull_at_the_two_extreme_gains():
    """The frustum {(r, r f)} is convex: no gain between the extremes adds values outside the hull."""
    design = load_spec(EXAMPLES / "servo-gain-filter.toml").target
    w = np.geomspace(0.5, 300, 7)
    data = ku.value_set_data(design, w, normalize=False)
    z = 1j * w
    for b in np.linspace(2000, 3000, 11):
        fixed = design.with_gain_fixed(b).family()
        corners = np.array(list(itertools.product(*zip(fixed.lower, fixed.upper))))
        vals = _values(fixed.polynomials(corners), z)
        for i in range(w.size):
            assert _inside_polygon(vals[i], data.polygon[i]).all()
    assert data.gain == (2000.0, 3000.0) and data.pc_rectangle is None


def test_discrete_value_sets_are_on_the_unit_circle():
    schur = ku.IntervalPolynomial([0.1, 0.2, 1], [0.2, 0.3, 1], domain="discrete")
    sweep = ku.frequency_sweep(schur, 7)
    assert sweep[0] == 0 and sweep[-1] == pytest.approx(np.pi) and np.allclose(np.diff(sweep), np.pi / 6)
    data = ku.value_set_data(schur, [0.0, np.pi / 2, np.pi], normalize=False)
    # at z = 1 the values are the real interval [sum lower, sum upper]
    assert data.polygon[0].real.min() == pytest.approx(1.3) and data.polygon[0].real.max() == pytest.approx(1.5)
    assert not data.contains_origin.any() and data.domain == "discrete"
    with pytest.raises(ku.SpecError, match="omegas"):
        ku.value_set_data(schur, [4.0])


@pytest.mark.parametrize("name, title", [("gkt-loop", r"\delta(j\omega)"), ("polytope-edges", "polytope"),
                                         ("schur-interval", "unit circle"), ("servo-gain-filter", "both extreme gains")])
def test_value_set_drawings_of_every_kind_are_labelled(name, title):
    model = load_spec(EXAMPLES / f"{name}.toml").target
    fig, ax = plt.subplots(figsize=(7, 6), layout="constrained")
    ku.plot_value_sets(model, ax=ax)
    fig.canvas.draw()
    assert title in ax.get_title()
    assert ax.get_xlabel().startswith("Re $") and "dimensionless" in ax.get_xlabel()
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    assert legend.y1 <= ax.get_window_extent(renderer).y0  # below the Axes, clear of the data
    unit = "rad/sample" if name == "schur-interval" else "rad/s"
    assert fig.axes[-1].get_ylabel() == rf"frequency $\omega$ ({unit})"  # the colour bar
    if name == "schur-interval":
        assert "e^{j\\omega}" in ax.get_xlabel()


# ----------------------------------------------------------------------------
# root clouds
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("kind, seed", [(k, s) for k in MAKERS for s in range(3)])
def test_root_cloud_lines_bound_every_sampled_root(kind, seed):
    model = MAKERS[kind](np.random.default_rng(100 + seed))
    cloud = ku.root_cloud_data(model, 400, seed=seed)
    roots = cloud.roots.ravel()
    if cloud.domain == "discrete":
        assert cloud.alpha is None and cloud.zeta is None
        assert np.abs(roots).max() <= cloud.radius * (1 + 1e-9)
        assert cloud.stable.tolist() == (np.abs(cloud.roots).max(axis=1) < 1).tolist()
        return
    assert cloud.alpha_source == "exact" and cloud.zeta_source == "exact"
    assert roots.real.max() <= -cloud.alpha + 1e-9 * max(1.0, abs(cloud.alpha))
    if cloud.alpha > 0:  # robustly stable: the damping sector holds every root too
        assert (-roots.real / np.abs(roots)).min() >= cloud.zeta - 1e-9
    assert cloud.stable.tolist() == (cloud.roots.real.max(axis=1) < 0).tolist()


def test_root_loci_of_the_test_segments_show_the_unstable_member():
    loop = load_spec(EXAMPLES / "gkt-loop.toml").target
    cloud = ku.root_cloud_data(loop, 200)
    verdict = ku.check(loop)
    failing = {s.name for s in verdict.segments if not s.hurwitz}
    assert failing == {"Np:K1-K4 Dp:K1"}
    drawn_unstable = {name for name, ok in cloud.segment_stable.items() if not ok.all()}
    assert drawn_unstable == failing  # the locus of the failing segment crosses, and only that one
    roots = cloud.segment_roots["Np:K1-K4 Dp:K1"]
    assert roots.shape == (41, 5) and roots.real.max() > 0  # Dc Dp: degree 2 + 3
    assert len(cloud.vertex_roots) == 16 and len(cloud.segment_roots) == 32


def test_root_cloud_drawings_of_every_kind():
    for name in ("gkt-loop", "polytope-edges", "schur-interval", "servo-gain-filter"):
        model = load_spec(EXAMPLES / f"{name}.toml").target
        fig, ax = plt.subplots(figsize=(7, 6), layout="constrained")
        ku.plot_root_cloud(model, 300, ax=ax)
        fig.canvas.draw()
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        if name == "schur-interval":
            assert "unit circle |z| = 1" in labels and any("spectral radius" in t for t in labels)
            assert ax.get_xlabel() == "Re $z$ (dimensionless)"
        else:
            assert "imaginary axis" in labels and ax.get_xlabel().startswith("Re $s$ (1/s")
        if name == "servo-gain-filter":  # robustly stable: the damping rays are drawn and labelled
            assert any("smallest damping ratio of the family" in t for t in labels)
        if name in ("gkt-loop", "polytope-edges"):  # not robustly stable: the failing test element is red
            assert any(t.startswith("roots of unstable members on 1 of the") for t in labels)
        renderer = fig.canvas.get_renderer()
        title = ax.title.get_window_extent(renderer)
        assert fig.bbox.x0 <= title.x0 and title.x1 <= fig.bbox.x1  # the title fits on the page


def test_damping_rays_touch_the_least_damped_roots():
    """The rays are at the exact smallest damping ratio: the least damped vertex roots lie on them."""
    cloud = ku.root_cloud_data(ku.example("servo"), 0)
    damping = min(float(np.min(-r.real / np.abs(r))) for r in cloud.vertex_roots.values())
    assert cloud.zeta == pytest.approx(damping, rel=1e-8)  # the servo's least damped member is a vertex
    assert cloud.zeta == pytest.approx(ku.damping_ratio(ku.example("servo")))


def test_root_cloud_bad_input():
    schur = load_spec(EXAMPLES / "schur-interval.toml").target
    with pytest.raises(ku.SpecError, match="alpha"):
        ku.root_cloud_data(schur, 10, alpha=0.5)
    with pytest.raises(ku.SpecError, match="zeta"):
        ku.root_cloud_data(ku.example("servo"), 10, zeta=2.0)
    with pytest.raises(ku.SpecError, match="^T: "):
        ku.root_cloud_data(schur, 10, T=0.1)


# ----------------------------------------------------------------------------
# pictures that sweep k and T refuse other kinds; the CLI draws every kind
# ----------------------------------------------------------------------------


def test_region_and_tmax_maps_refuse_other_kinds_in_one_line():
    loop = load_spec(EXAMPLES / "gkt-loop.toml").target
    for call, picture in ((ku.stability_region_data, "stability-region map"), (ku.tmax_map_data, "T_max map")):
        with pytest.raises(ku.SpecError) as info:
            call(loop, "k1", "k2", [0, 1], [0, 1])
        message = str(info.value)
        assert "\n" not in message and picture in message and "interval-plant loop" in message
        assert isinstance(info.value, TypeError)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("name, status", [("gkt-loop", 1), ("polytope-edges", 1), ("schur-interval", 1),
                                          ("servo-gain-filter", 0)])
def test_cli_plot_draws_every_kind_of_spec(tmp_path, capsys, name, status):
    out = tmp_path / f"{name}.png"
    assert main([str(EXAMPLES / f"{name}.toml"), "--plot", str(out), "--plot-samples", "50"]) == status
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    captured = capsys.readouterr()
    assert f"figure written to {out}" in captured.out and captured.err == ""


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("name, status, left", [("servo-physical", 0, "value sets"),
                                                ("servo-lag", 0, "values of sampled members")])
def test_cli_plot_draws_models_in_named_parameters(tmp_path, capsys, name, status, left):
    """A box family in named parameters gets the exact value sets; a multilinear one (the mapping
    theorem's) the values of sampled members."""
    out = tmp_path / f"{name}.png"
    assert main([str(EXAMPLES / f"{name}.toml"), "--plot", str(out), "--plot-samples", "50"]) == status
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"figure written to {out} ({left} and a root cloud of 50 sampled members)" in capsys.readouterr().out
    model = load_spec(EXAMPLES / f"{name}.toml").target
    cloud = ku.root_cloud_data(model, 100)
    exact = name == "servo-physical"
    assert (cloud.alpha_source, cloud.zeta_source) == (("exact", "exact") if exact else ("sampled", "sampled"))
    if not exact:
        with pytest.raises(ku.SpecError, match="mapping theorem"):
            ku.value_set_data(model)
        with pytest.raises(ku.SpecError, match="^alpha: "):
            ku.root_cloud_data(model, 10, alpha="exact")
