"""Frequency-response envelopes (issue 12, pictures): the robust Bode envelope and the Nyquist band of
a fixed controller around an interval plant, the disturbance-response envelope of a UDE loop.

Each is checked against an independent brute force: dense sampling of the parameter box (random
members, every corner, and members along the 32 GKT segment plants for the local refinement) times a
frequency grid.  The envelope contains every sampled member's response, and it is attained (the
sampled extremes come within a small tolerance of it).
"""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import kharitonov_ude as ku  # noqa: E402
from kharitonov_ude.analysis._worstcase import ude_arrays  # noqa: E402
from kharitonov_ude.plotting._envelopes import _radial_range  # noqa: E402
from kharitonov_ude.spec._spec import load_spec  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PI_LOOP = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
PID_OK = ku.IntervalPlantLoop([4.5, 4.87, 2.23], [0, 1], [2.0], [3.0], [1.09, 1.88, 3.38, 1], [1.11, 1.92, 3.42, 1])


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def random_loop(rng):
    nc = list(rng.uniform(0.5, 3, int(rng.integers(1, 4))))
    dc = list(rng.uniform(0.2, 3, int(rng.integers(1, 3)))) + [1.0]
    nl = rng.uniform(0.3, 2, int(rng.integers(1, 3)))
    dl = rng.uniform(0.3, 3, int(rng.integers(2, 4)))
    return ku.IntervalPlantLoop(nc, dc, list(nl), list(nl * rng.uniform(1, 1.6, nl.size)), list(dl) + [1.0],
                                list(dl * rng.uniform(1, 1.6, dl.size)) + [1.0])


def _pv(coeffs, s):
    """Values of polynomials (N, m + 1) or one polynomial at the points s (W,): shape (N, W) or (W,)."""
    c = np.atleast_2d(np.asarray(coeffs, dtype=float))
    out = c @ (s[None, :] ** np.arange(c.shape[1])[:, None])
    return out if np.ndim(coeffs) == 2 else out[0]


def _kharitonov(lo, hi):
    pats = ("lluu", "uull", "luul", "ullu")
    return np.array([[h if p[i % 4] == "u" else low for i, (low, h) in enumerate(zip(lo, hi))] for p in pats])


def plant_samples(loop, rng, count=1500, along=41):
    """Plants (num, den): random ones, every corner of the box, and the 32 GKT segment plants sampled
    at ``along`` points (a Kharitonov corner of one polynomial, an edge of the other)."""
    nl, nu, dl, du = (np.asarray(x, dtype=float) for x in (loop.num_lower, loop.num_upper, loop.den_lower,
                                                             loop.den_upper))
    nums = [nl + (nu - nl) * rng.random((count, nl.size))]
    dens = [dl + (du - dl) * rng.random((count, dl.size))]
    corners = list(itertools.product(list(itertools.product(*zip(nl, nu))), list(itertools.product(*zip(dl, du)))))
    nums.append(np.array([c[0] for c in corners]))
    dens.append(np.array([c[1] for c in corners]))
    NK, DK = _kharitonov(nl, nu), _kharitonov(dl, du)
    lam = np.linspace(0, 1, along)[:, None]
    for a, b in ((0, 2), (0, 3), (1, 2), (1, 3)):
        for k in range(4):
            nums.append(NK[a] + lam * (NK[b] - NK[a]))
            dens.append(np.repeat(DK[k][None, :], along, axis=0))
            nums.append(np.repeat(NK[k][None, :], along, axis=0))
            dens.append(DK[a] + lam * (DK[b] - DK[a]))
    return np.concatenate(nums), np.concatenate(dens)


def loop_responses(loop, num, den, w):
    s = 1j * w
    c = _pv(loop.controller_num, s) / _pv(loop.controller_den, s)
    return c[None, :] * _pv(num, s) / _pv(den, s)  # (N, W)


# ----------------------------------------------------------------------------
# robust Bode envelope
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_bode_envelope_holds_every_sampled_plant_and_is_attained(seed):
    rng = np.random.default_rng(seed)
    loop = random_loop(rng)
    w = np.geomspace(0.03, 30, 60)
    data = ku.bode_envelope_data(loop, w)
    num, den = plant_samples(loop, rng)
    L = loop_responses(loop, num, den, w)
    mag = np.abs(L)
    assert np.all(mag >= data.magnitude_lower * (1 - 1e-9)) and np.all(mag <= data.magnitude_upper * (1 + 1e-9))
    # attained: the sampled extremes (segment plants included) come within 1e-3 of the envelope
    np.testing.assert_allclose(mag.max(axis=0), data.magnitude_upper, rtol=1e-3)
    np.testing.assert_allclose(mag.min(axis=0), data.magnitude_lower, rtol=1e-3)
    # phase: every member's arg L, on the nominal branch, lies in the band; the corners attain its ends
    nominal = data.nominal_magnitude * np.exp(1j * np.radians(data.nominal_phase))
    rel = np.degrees(np.angle(L / nominal[None, :]))
    lo, hi = data.phase_lower - data.nominal_phase, data.phase_upper - data.nominal_phase
    assert np.all(rel >= lo - 1e-7) and np.all(rel <= hi + 1e-7)
    np.testing.assert_allclose(rel.max(axis=0), hi, atol=1e-7)
    np.testing.assert_allclose(rel.min(axis=0), lo, atol=1e-7)


def test_bode_envelope_of_the_pi_loop_by_hand():
    """At w = 1: |C| = |2 + j| = sqrt 5, |Np| in [1, 2], Dp(j) = d0 - 1 + j d1: |Dp| from 2 (d0 = 1,
    d1 = 2) to |0.5 + 3j|; arg Dp from atan2(2, 0.5) to 90 degrees, arg C = atan(1/2) - 90."""
    data = ku.bode_envelope_data(PI_LOOP, [0.5, 1.0, 2.0])
    assert data.magnitude_upper[1] == pytest.approx(np.sqrt(5) * 2 / 2)
    assert data.magnitude_lower[1] == pytest.approx(np.sqrt(5) / abs(0.5 + 3j))
    arg_c = np.degrees(np.arctan(0.5)) - 90
    assert data.phase_upper[1] == pytest.approx(arg_c - np.degrees(np.arctan2(2, 0.5)))
    assert data.phase_lower[1] == pytest.approx(arg_c - 90)
    assert data.robustly_stable and data.gain_margin_upper is None


def test_bode_margins_come_from_the_worst_case_engine():
    data = ku.bode_envelope_data(PID_OK, count=50)
    from kharitonov_ude.analysis import _worstcase as wc
    from kharitonov_ude.analysis._worstcase import loop_arrays

    pm = wc.phase_margin(*loop_arrays(PID_OK))
    gm = wc.gain_margins(*loop_arrays(PID_OK))
    assert data.phase_margin == pm.phase_margin and data.gain_margin_lower == gm.lower
    # independent: the K = 2 vertex plant (the least gain) crosses 0 dB with the thinnest phase
    # margin among sampled plants, and the envelope's value is not above it
    w = np.geomspace(0.5, 5, 20001)
    L = loop_responses(PID_OK, np.array([[2.0]]), np.array([[1.09, 1.88, 3.42, 1]]), w)[0]
    i = np.argmin(np.abs(np.abs(L) - 1))
    assert data.phase_margin <= 180 - abs(np.degrees(np.angle(L[i]))) + 1e-2


# ----------------------------------------------------------------------------
# Nyquist band
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_nyquist_band_holds_every_sampled_plant_and_is_attained(seed):
    rng = np.random.default_rng(10 + seed)
    loop = random_loop(rng)
    w = np.geomspace(0.05, 20, 25)
    band = ku.nyquist_band_data(loop, w, angles=64)
    num, den = plant_samples(loop, rng, count=800)
    L = loop_responses(loop, num, den, w)  # (N, W)
    base = band.nominal / np.abs(band.nominal)
    rel = np.angle(L / base[None, :])  # the direction of each member relative to the centre plant
    first, last = band.angle[:, 0] - np.angle(base), band.angle[:, -1] - np.angle(base)
    assert np.all(rel >= first[None, :] - 1e-6) and np.all(rel <= last[None, :] + 1e-6)
    # along each member's own direction the value set is [inner, outer]: the member lies in it
    from kharitonov_ude.plotting._envelopes import _loop_values

    v = _loop_values(loop, w)
    u = (L / np.abs(L)).T  # (W, N)
    inner, outer = _radial_range(v.c[:, None] * v.NK, v.DK, u)
    mag = np.abs(L).T
    ok = np.isfinite(inner)  # the rays at the sector's very ends may miss by rounding
    assert ok.mean() > 0.99
    assert np.all(mag[ok] >= inner[ok] * (1 - 1e-7)) and np.all(mag[ok] <= outer[ok] * (1 + 1e-7))
    # attained: the farthest point of each value set is the largest |L| of the envelope
    env = ku.bode_envelope_data(loop, w)
    np.testing.assert_allclose(np.nanmax(band.outer, axis=1), env.magnitude_upper, rtol=2e-2)
    assert np.all(np.nanmax(band.outer, axis=1) <= env.magnitude_upper * (1 + 1e-9))
    assert np.all(np.nanmin(band.inner, axis=1) >= env.magnitude_lower * (1 - 1e-9))


def _critical_point_in_band(loop, w):
    """Zero exclusion, independently of the verdict: is -1 in the value set of L at some w?"""
    from kharitonov_ude.plotting._envelopes import _loop_values

    v = _loop_values(loop, w)
    u = -np.ones((w.size, 1), dtype=complex)
    inner, outer = _radial_range(v.c[:, None] * v.NK, v.DK, u)
    return bool(np.any((inner <= 1) & (1 <= outer)))


def test_nyquist_band_reaches_minus_one_exactly_when_not_robustly_stable():
    unstable = load_spec(ROOT / "examples" / "pid-uncertain-gain.toml").target
    w = np.geomspace(0.05, 20, 4001)
    band = ku.nyquist_band_data(unstable, [0.5, 1.0], angles=5)
    assert not band.robustly_stable and not ku.check(unstable).robustly_stable
    assert _critical_point_in_band(unstable, w)
    for loop in (PID_OK, PI_LOOP):
        assert ku.check(loop).robustly_stable and not _critical_point_in_band(loop, w)


def test_nyquist_closest_approach_is_the_sensitivity_peak():
    band = ku.nyquist_band_data(PID_OK, count=60)
    rng = np.random.default_rng(3)
    num, den = plant_samples(PID_OK, rng, count=300, along=201)
    f = band.sensitivity_frequency
    w = np.geomspace(f / 1.3, f * 1.3, 601)  # near the worst frequency (elsewhere the band is farther)
    distance = np.abs(1 + loop_responses(PID_OK, num, den, w)).min()
    assert 1 / band.sensitivity_peak <= distance * (1 + 1e-9)  # certified: no member comes nearer
    assert 1 / band.sensitivity_peak == pytest.approx(distance, rel=1e-3)  # and it is attained


# ----------------------------------------------------------------------------
# disturbance-response envelope
# ----------------------------------------------------------------------------


def random_ude(rng):
    b = (2000.0, 3000.0) if rng.random() < 0.6 else 2500.0
    plant = ku.IntervalPlant((0.0, 0.0), (float(-rng.uniform(0, 50)), 0.0), (float(rng.uniform(50, 400)), 20.0), b)
    filt = [([1.0], [1.0, 1.0]), ([1.0], [1.0, 2.0, 1.0]), ([1.0, 3.0], [1.0, 3.0, 3.0, 1.0])][int(rng.integers(0, 3))]
    return ku.UDEDesign(plant, ku.ReferenceModel((25.0, 10.0), 25.0), (float(rng.uniform(0, 30)), 5.0),
                        float(rng.uniform(0.002, 0.02)), filter_num=filt[0], filter_den=filt[1], b_nominal=2500.0)


def test_ude_arrays_rebuild_the_family():
    """Pc = F0 + r F2 P, member by member, against the family model (independent construction)."""
    rng = np.random.default_rng(1)
    for _ in range(5):
        design = random_ude(rng)
        family = design.family()
        F0, F2, p_lower, _, r1, r2 = ude_arrays(design)
        for q in ku.sample_members(family, 20, seed=2):
            r = family.gain_ratio(q)
            P = np.array(p_lower, dtype=float)
            P[: design.n] += q[: design.n] - np.asarray(design.plant.f_lower)
            pc = np.polynomial.polynomial.polyadd(F0, r * np.polynomial.polynomial.polymul(F2, P))
            np.testing.assert_allclose(pc, [float(c) for c in family.polynomial(q)], rtol=1e-12, atol=1e-12)
            assert r1 - 1e-12 <= r <= r2 + 1e-12


@pytest.mark.parametrize("seed", range(6))
def test_disturbance_envelope_holds_every_sampled_member_and_the_peak_bounds_them(seed):
    rng = np.random.default_rng(20 + seed)
    design = random_ude(rng)
    family = design.family()
    w = np.geomspace(0.1, 1000, 80)
    data = ku.disturbance_envelope_data(design, w)
    corners = np.array(list(itertools.product(*zip(family.lower, family.upper))))
    q = np.concatenate([ku.sample_members(family, 1500, seed=seed), corners])
    s = 1j * w
    F2 = ude_arrays(design)[1]
    r = np.array([family.gain_ratio(x) for x in q])
    yd = r[:, None] * np.abs(_pv(F2, s))[None, :] / np.abs(_pv(family.polynomials(q), s))
    assert np.all(yd <= data.upper * (1 + 1e-9)) and np.all(yd >= data.lower * (1 - 1e-9))
    if data.robustly_stable:
        assert yd.max() <= data.peak * (1 + 1e-9) and data.upper.max() <= data.peak * (1 + 2e-4)
        np.testing.assert_allclose(yd.min(axis=0), data.lower, rtol=0.05)  # attained at corners, nearly
    assert data.nominal.shape == w.shape and np.all(data.nominal <= data.upper * (1 + 1e-9))


def test_disturbance_envelope_of_the_servo_by_hand():
    """The paper's servo, T = 5 ms: Pc = (1 + Ts)(s + 5)^2 + Ts (f1 + f2 s) and Y/D = Ts / Pc.  The
    corner f = 0 gives |Y/D| = T w / (|1 + jwT| (w^2 + 25)), largest near w = 5 at about T/10; the
    certified peak of the family is that value, and no sampled member exceeds it."""
    design = ku.example("servo")
    data = ku.disturbance_envelope_data(design, count=200)
    assert data.robustly_stable and data.n == 2
    T = design.T
    w = np.geomspace(1, 25, 200001)
    corner = T * w / (np.abs(1 + 1j * w * T) * (w**2 + 25))
    assert data.peak == pytest.approx(corner.max(), rel=1e-8)
    assert data.peak_frequency == pytest.approx(w[np.argmax(corner)], rel=1e-3)
    family = design.family()
    f = ku.sample_members(family, 3000, seed=0)
    s = 1j * np.geomspace(0.1, 1e4, 801)
    yd = np.abs(T * s)[None, :] / np.abs(_pv(family.polynomials(f), s))
    assert yd.max() <= data.peak * (1 + 1e-9)


# ----------------------------------------------------------------------------
# drawings, bad input, import hygiene
# ----------------------------------------------------------------------------


def _below(fig, ax, legend_axes):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legend = legend_axes.get_legend().get_window_extent(renderer)
    return legend.y1 <= legend_axes.get_window_extent(renderer).y0 and fig.bbox.contains(legend.x0, legend.y0)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_drawings_are_labelled_and_legends_clear_of_the_data():
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    mag, phase = ku.plot_bode_envelope(PID_OK, count=80, ax=fig.subplots(2, 1, sharex=True))
    assert mag.get_ylabel() == "|L(jω)| (dB)" and phase.get_xlabel() == "frequency ω (rad/s)"
    assert "smallest phase margin" in mag.get_title() and mag.get_xscale() == "log"
    assert _below(fig, mag, phase)
    fig, ax = plt.subplots(figsize=(7, 7), layout="constrained")
    ku.plot_nyquist_band(PID_OK, count=80, ax=ax)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("closest approach to −1:\n1/max|S|") for t in labels) and _below(fig, ax, ax)
    x0, x1 = ax.get_xlim()
    assert x0 < -1 < x1
    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    ku.plot_disturbance_envelope(ku.example("servo"), count=80, ax=ax)
    assert ax.get_yscale() == "log" and "s²" in ax.get_ylabel() and "largest |Y/D|" in ax.get_title()
    assert _below(fig, ax, ax)
    fig, ax = plt.subplots()
    ku.plot_nyquist_band(load_spec(ROOT / "examples" / "pid-uncertain-gain.toml").target, count=60, ax=ax)
    assert ax.get_title().splitlines()[1].startswith("NOT robustly stable")


def test_bad_input_is_one_line():
    cases = [
        (lambda: ku.bode_envelope_data(ku.example("servo")), "disturbance_envelope"),
        (lambda: ku.nyquist_band_data(ku.example("bck-6.1")), "interval polynomial"),
        (lambda: ku.disturbance_envelope_data(PI_LOOP), "UDE design"),
        (lambda: ku.bode_envelope_data(PI_LOOP, [1.0, 0.5]), "increasing"),
        (lambda: ku.nyquist_band_data(PI_LOOP, angles=1), "angles"),
        (lambda: ku.plot_bode_envelope(PI_LOOP, count=10, ax=plt.gca()), "pair of Axes"),
        (lambda: ku.disturbance_envelope_data(ku.example("servo").with_T(None)), "controller.T"),
    ]
    for call, message in cases:
        with pytest.raises(ku.SpecError) as info:
            call()
        assert message in str(info.value) and "\n" not in str(info.value)


def test_data_functions_do_not_import_matplotlib():
    code = (
        "import sys, kharitonov_ude as k\n"
        "loop = k.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])\n"
        "k.bode_envelope_data(loop, count=20); k.nyquist_band_data(loop, count=20)\n"
        "k.disturbance_envelope_data(k.example('servo'), count=20)\n"
        "assert 'matplotlib' not in sys.modules\n"
    )
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr


def test_results_are_json_ready():
    import json

    for result in (ku.bode_envelope_data(PI_LOOP, count=20), ku.nyquist_band_data(PI_LOOP, count=20, angles=4),
                   ku.disturbance_envelope_data(ku.example("servo"), count=20)):
        assert json.loads(json.dumps(result.to_dict(), allow_nan=False))
