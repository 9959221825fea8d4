"""Worst case in frequency (analysis/_worstcase.py) against an independent brute force and the note.

The brute force here shares no code with the engine: members are sampled from the box (all
corners, points on random box edges, random interior points; for loops every Np corner with every
Dp sample and the other way round), evaluated with ``np.polyval`` on a fine logarithmic grid, and
the best few members are refined with scipy's bounded Brent search.  Every sampled value is
attained by a member, so the exact peak is never below it; the engine's reported member is
re-evaluated here too, so the peak is attained.
"""

from __future__ import annotations

import doctest
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from kharitonov_ude import SpecError, SpecTypeError
from kharitonov_ude.analysis import _worstcase as wc
from kharitonov_ude.analysis import _worstcase_gain as wc_gain
from kharitonov_ude.analysis import _worstcase_loop as wc_loop
from kharitonov_ude.analysis import _worstcase_numeric as wc_numeric
from kharitonov_ude.analysis._worstcase import (
    complementary_peak,
    disturbance_envelope,
    disturbance_peak,
    gain_margins,
    loop_envelope,
    loop_worst_case,
    phase_margin,
    sensitivity_peak,
)

# Note 1.3 / 5.3 / 5.4 (families-math.md): controller and interval plant.
NC = [3, 0.6, 3]
DC = [1.5, 1.1, 2.2]
NP_LO, NP_HI = [0.5, 1.5], [2, 2.3]
DP_LO, DP_HI = [0.3, 1, 1.4, 1], [0.9, 2.1, 1.5, 1]
NC_012 = [0.12 * c for c in NC]  # note 5.4: C = 0.12 (3 + 0.6 s + 3 s^2)/(1.5 + 1.1 s + 2.2 s^2)


# ----------------------------------------------------------------------------
# the independent brute force
# ----------------------------------------------------------------------------


def pv(c, s):
    return np.polyval(np.asarray(c, dtype=float)[::-1], s)


def box_samples(lo, hi, rng, n_interior=120, n_edges=25, n_l=11):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = len(lo)
    corners = np.array([[hi[i] if (m >> i) & 1 else lo[i] for i in range(d)] for m in range(2**d)])
    out = [corners]
    lam = np.linspace(0, 1, n_l)
    for _ in range(n_edges):
        a = corners[rng.integers(len(corners))].copy()
        i = rng.integers(d)
        b = a.copy()
        b[i] = hi[i] if a[i] == lo[i] else lo[i]
        out.append(a[None] + lam[:, None] * (b - a)[None])
    out.append(rng.uniform(lo, hi, (n_interior, d)))
    return np.concatenate(out)


def refine_max(fun, w, vals, top=4):
    best = float(vals.max())
    for i in np.argsort(vals)[-top:]:
        a, b = np.log(w[max(i - 1, 0)]), np.log(w[min(i + 1, len(w) - 1)])
        r = minimize_scalar(lambda t: -fun(np.exp(t)), bounds=(a, b), method="bounded", options={"xatol": 1e-12})
        best = max(best, -float(r.fun))
    return best


GRID = np.geomspace(1e-3, 1e3, 1500)


def loop_pairs(npl, npu, dpl, dpu, rng):
    """Indices into (N samples, D samples): every Np corner with every Dp sample, every Np sample
    with every Dp corner, and random pairs."""
    N, D = box_samples(npl, npu, rng), box_samples(dpl, dpu, rng)
    cn, cd = 2 ** len(npl), 2 ** len(dpl)
    idx = [(i, j) for i in range(cn) for j in range(len(D))] + [(i, j) for i in range(len(N)) for j in range(cd)]
    idx += [tuple(v) for v in rng.integers(0, [len(N), len(D)], (200, 2))]
    return N, D, np.array(idx)


def loop_brute(Nc, Dc, npl, npu, dpl, dpu, kind, rng):
    s = 1j * GRID
    N, D, idx = loop_pairs(npl, npu, dpl, dpu, rng)
    Ncv, Dcv = pv(Nc, s), pv(Dc, s)
    A = Ncv * np.array([pv(n, s) for n in N])  # Nc Np per sample
    B = Dcv * np.array([pv(d, s) for d in D])  # Dc Dp per sample
    best, top = 0.0, []
    for chunk in np.array_split(idx, max(1, len(idx) // 500)):
        a, b = A[chunk[:, 0]], B[chunk[:, 1]]
        H = np.abs((b if kind == "S" else a) / (a + b))
        m = H.max(axis=1)
        best = max(best, float(m.max()))
        top += [(float(m[k]), tuple(chunk[k]), H[k]) for k in np.argsort(m)[-3:]]
    for _, (i, j), H in sorted(top, key=lambda t: t[0])[-3:]:
        best = max(best, refine_max(lambda x, i=i, j=j: loop_value(Nc, Dc, N[i], D[j], x, kind), GRID, H))
    return best


def loop_value(Nc, Dc, n, d, w, kind):
    s = 1j * w
    a, b = pv(Nc, s) * pv(n, s), pv(Dc, s) * pv(d, s)
    return abs((b if kind == "S" else a) / (a + b))


def member_pm(Nc, Dc, n, d):
    """Phase margin (radians) of one member: exact crossovers from numpy roots in w^2."""
    A, B = np.convolve(Nc, n), np.convolve(Dc, d)

    def sq(p):
        m = np.convolve(p, p * (-1.0) ** np.arange(len(p)))[0::2]
        return m * (-1.0) ** np.arange(len(m))

    a, b = sq(A), sq(B)
    L = max(len(a), len(b))
    h = np.trim_zeros(np.pad(a, (0, L - len(a))) - np.pad(b, (0, L - len(b))), "b")
    best = math.inf
    if len(h) >= 2:
        for y in np.roots(h[::-1]):
            if abs(y.imag) < 1e-9 * max(1, abs(y)) and y.real > 0:
                x = math.sqrt(y.real)
                best = min(best, math.pi - abs(np.angle(pv(A, 1j * x) / pv(B, 1j * x))))
    return best


def ude_brute(F0, F2, pl, pu, r1, r2, rng):
    s = 1j * GRID
    P = box_samples(pl, pu, rng)
    F0v, F2v = pv(F0, s), pv(F2, s)
    best = 0.0
    for r in np.concatenate([[r1, r2], rng.uniform(r1, r2, 4)]):
        Pv = np.array([pv(p, s) for p in P])
        H = np.abs(r * F2v / (F0v + r * F2v * Pv))
        for j in np.argsort(H.max(axis=1))[-2:]:
            best = max(best, refine_max(lambda x, p=P[j], r=r: ude_value(F0, F2, p, r, x), GRID, H[j]))
    return best


def ude_value(F0, F2, p, r, w):
    s = 1j * w
    return abs(r * pv(F2, s) / (pv(F0, s) + r * pv(F2, s) * pv(p, s)))


# ----------------------------------------------------------------------------
# random families (robustly stable ones; the engine's own verdict is checked by sampling)
# ----------------------------------------------------------------------------


def random_loop(seed):
    rng = np.random.default_rng(seed)
    for _ in range(100):
        dn, dd = int(rng.integers(0, 2)), int(rng.integers(2, 4))
        Np = rng.uniform(0.5, 2, dn + 1)
        Dp = np.poly(-rng.uniform(0.2, 3, dd))[::-1] if rng.random() < 0.5 else rng.uniform(0.3, 3, dd + 1)
        Dp[-1] = 1.0
        wn, wd = rng.uniform(0, 0.3, dn + 1) * Np, rng.uniform(0, 0.3, dd + 1) * np.abs(Dp)
        wd[-1] = 0
        Nc = rng.uniform(0.1, 3, int(rng.integers(1, 3)))
        Dc = np.array([0.0, 1.0]) if rng.random() < 0.3 else rng.uniform(0.2, 2, int(rng.integers(1, 3)))
        fam = (Nc, Dc, Np - wn, Np + wn, Dp - wd, Dp + wd)
        res = loop_worst_case(*fam)
        if res.robustly_stable:
            return rng, fam, res
    raise AssertionError("no robustly stable random loop")


def random_ude(seed):
    rng = np.random.default_rng(seed)
    for _ in range(100):
        n = int(rng.integers(1, 4))
        pmk = np.poly(-rng.uniform(0.3, 3, n))[::-1]
        T = rng.uniform(0.02, 0.5)
        Df = [np.array([1, T]), np.array([1, 2 * T, T * T]), np.array([1, 3 * T, 3 * T * T, T**3])][rng.integers(3)]
        F2 = Df.copy()
        F2[0] -= 1  # Df - Nf with Nf = 1
        Pa = np.concatenate([rng.uniform(-1, 1, n), [1.0]])
        F0 = np.polysub(np.convolve(Df, pmk)[::-1], np.convolve(F2, Pa)[::-1])[::-1]
        centre = Pa + np.concatenate([rng.uniform(-0.5, 0.5, n), [0.0]])
        width = np.concatenate([rng.uniform(0, 0.6, n), [0.0]])
        r1 = rng.uniform(0.5, 1.0)
        r2 = r1 * rng.uniform(1, 1.5) if rng.random() < 0.6 else r1
        fam = (F0, F2, centre - width, centre + width, r1, r2)
        res = disturbance_peak(*fam)
        if res.robustly_stable:
            return rng, fam, res
    raise AssertionError("no robustly stable random UDE family")


def all_hurwitz(polys):
    return all(np.all(np.roots(np.trim_zeros(np.asarray(p, float), "b")[::-1]).real < 0) for p in polys)


# ----------------------------------------------------------------------------
# against the brute force
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@pytest.mark.parametrize("seed", range(6))
def test_loop_peaks_never_below_brute_force_and_attained(seed):
    rng, fam, res = random_loop(seed)
    Nc, Dc = fam[0], fam[1]
    for kind, peak in (("S", res.sensitivity), ("T", res.complementary)):
        brute = loop_brute(*fam, kind, rng)
        assert peak.peak >= brute * (1 - 1e-12)
        assert peak.peak <= brute * 1.02  # close: the sampled box gets within 2 %
        assert peak.peak <= peak.upper_bound <= peak.peak * (1 + wc.DEFAULT_RTOL) * (1 + 1e-9)
        if math.isfinite(peak.frequency):  # the reported member attains the peak
            m = peak.member
            assert loop_value(Nc, Dc, m["np"], m["dp"], peak.frequency, kind) == pytest.approx(peak.peak, rel=1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_phase_margin_against_brute_force(seed):
    rng, fam, res = random_loop(seed)
    Nc, Dc = fam[0], fam[1]
    N, D, idx = loop_pairs(*fam[2:], rng)
    brute = min(member_pm(Nc, Dc, N[i], D[j]) for i, j in idx[::3])
    if res.phase.phase_margin is None:
        assert brute == math.inf
        return
    # an estimate attained by a member: never above the samples, and that member's own margin
    assert res.phase.phase_margin <= math.degrees(brute) + 1e-7
    m = res.phase.member
    assert math.degrees(member_pm(Nc, Dc, np.array(m["np"]), np.array(m["dp"]))) == pytest.approx(
        res.phase.phase_margin, abs=1e-6
    )
    assert res.phase.phase_margin >= math.degrees(brute) - 0.5


@pytest.mark.parametrize("seed", range(6))
def test_disturbance_peak_never_below_brute_force_and_attained(seed):
    rng, fam, res = random_ude(seed)
    brute = ude_brute(*fam, rng)
    assert res.peak >= brute * (1 - 1e-12)
    assert res.peak <= brute * 1.02
    m = res.member
    assert ude_value(fam[0], fam[1], m["p"], m["r"], res.frequency) == pytest.approx(res.peak, rel=1e-9)
    assert fam[4] * (1 - 1e-12) <= m["r"] <= fam[5] * (1 + 1e-12)
    assert np.all(np.array(m["p"]) >= fam[2] - 1e-12) and np.all(np.array(m["p"]) <= fam[3] + 1e-12)


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10**6))
def test_random_families_property(seed):
    # the guarantee: peak <= sup <= upper_bound <= peak (1 + rtol); a sampled value lies below the certificate
    # and may lie above the reported peak, by at most the tolerance (seed 324044: by 9e-10 relative)
    rng, fam, res = random_loop(seed)
    for kind, peak in (("S", res.sensitivity), ("T", res.complementary)):
        brute = loop_brute(*fam, kind, rng)
        assert brute <= peak.upper_bound * (1 + 1e-12)
        assert peak.peak >= brute / (1 + wc.DEFAULT_RTOL) * (1 - 1e-12)
    rng, fam, res = random_ude(seed)
    brute = ude_brute(*fam, rng)
    assert brute <= res.upper_bound * (1 + 1e-12)
    assert res.peak >= brute / (1 + wc.DEFAULT_RTOL) * (1 - 1e-12)


def test_robust_stability_verdict_agrees_with_sampled_roots():
    for seed in range(3):
        rng, fam, res = random_loop(seed)
        assert res.robustly_stable
        Nc, Dc = fam[0], fam[1]
        N, D, idx = loop_pairs(*fam[2:], rng)
        polys = [np.polyadd(np.convolve(Dc, D[j])[::-1], np.convolve(Nc, N[i])[::-1])[::-1] for i, j in idx[::5]]
        assert all_hurwitz(polys)
    # Note 1.3: the failing segment reported contains a member that numpy's roots show unstable
    # (the note: l = 0.61 on Np from (1/2, 3/2) to (2, 3/2) over Dp = K1).
    m = loop_worst_case(NC, DC, NP_LO, NP_HI, DP_LO, DP_HI).sensitivity.member
    (n0, n1), (d0, d1) = np.array(m["np"]), np.array(m["dp"])
    members = [np.polyadd(np.convolve(DC, (1 - l) * d0 + l * d1)[::-1], np.convolve(NC, (1 - l) * n0 + l * n1)[::-1])[::-1]
               for l in np.linspace(0, 1, 101)]
    assert all_hurwitz([members[0], members[-1]]) and not all_hurwitz(members)


def test_segment_interior_worst_case_beats_every_vertex_and_sample():
    """Note 5.4's loop: the worst |S| sits inside a Dp segment (l strictly between 0 and 1); no
    vertex plant and no sample reaches it."""
    res = sensitivity_peak(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI)
    assert 0.05 < res.member["l"] < 0.95
    rng = np.random.default_rng(7)
    brute = loop_brute(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI, "S", rng)
    assert brute <= res.peak and brute >= 0.99 * res.peak
    NK, DK = wc_numeric.kharitonov_corners(np.array(NP_LO, float), np.array(NP_HI, float)), wc_numeric.kharitonov_corners(
        np.array(DP_LO, float), np.array(DP_HI, float)
    )
    w = np.linspace(0.5, 1.2, 20001)
    vertex = max(max(loop_value(NC_012, DC, n, d, w, "S")) for n in NK for d in DK)
    assert vertex < res.peak * (1 - 1e-4)


# ----------------------------------------------------------------------------
# the note's figures (families-math.md)
# ----------------------------------------------------------------------------


def test_note_5_1_polygon_distance_is_the_hull_of_the_16_vertex_values():
    # Note 5.1 quotes 0.37753 at w = 0.95 for the 1.3 family.  That is not reproducible: the
    # distance from 0 to the hull of the 16 vertex values (computed here independently, over all
    # vertex pairs) is 0.0206305, and box samples reach 0.03 < 0.37753, so 0.37753 cannot lie
    # below all samples.  The engine agrees with the hull and no sample is below it.
    env = loop_envelope(NC, DC, NP_LO, NP_HI, DP_LO, DP_HI, [0.95, 0.3, 2.0])
    rng = np.random.default_rng(3)
    for w, dist in zip(env.w, env.min_closed_loop):
        s = 1j * w
        NK, DK = wc_numeric.kharitonov_corners(np.array(NP_LO, float), np.array(NP_HI, float)), wc_numeric.kharitonov_corners(
            np.array(DP_LO, float), np.array(DP_HI, float)
        )
        pts = np.array([pv(NC, s) * pv(n, s) + pv(DC, s) * pv(d, s) for n in NK for d in DK])
        hull = min(
            abs(a + np.clip(-((a.conjugate() * (b - a)).real) / max(abs(b - a) ** 2, 1e-300), 0, 1) * (b - a))
            for a in pts for b in pts
        )
        assert dist == pytest.approx(hull, rel=1e-12)
        N, D, idx = loop_pairs(NP_LO, NP_HI, DP_LO, DP_HI, rng)
        A = pv(NC, s) * np.array([pv(n, s) for n in N])
        B = pv(DC, s) * np.array([pv(d, s) for d in D])
        assert np.abs(A[idx[:, 0]] + B[idx[:, 1]]).min() >= dist * (1 - 1e-12)
    assert env.min_closed_loop[0] == pytest.approx(0.0206305, abs=1e-7)


def test_note_5_3_gain_set_and_margins():
    # Note 5.3: the 16 vertices give (0, 0.20018) u (0.99073, inf); the true set (32 segments) is
    # (0, 0.18315) u (1.01975, inf), so the nominal K = 1 is unstable.
    gm = gain_margins(NC, DC, NP_LO, NP_HI, DP_LO, DP_HI)
    (a, b), (c, d) = gm.gain_set  # the exact set over the 32 segments, not the vertices' wider one
    assert a == 0 and b == pytest.approx(0.18315, abs=5e-6) and c == pytest.approx(1.01975, abs=5e-6) and d is None
    assert (gm.lower, gm.upper) == (1.0, 1.0)  # not robustly stable at k = 1
    vertices = wc_gain._stable_gain_set(wc_loop.loop_family(NC, DC, NP_LO, NP_HI, DP_LO, DP_HI))
    (a, b), (c, d) = vertices.intervals  # the 16 vertices alone are wrong on both gaps
    assert b == pytest.approx(0.20018, abs=5e-6) and c == pytest.approx(0.99073, abs=5e-6)
    # The same loop with C scaled by 0.12 (note 5.4) is robustly stable; its upper margin is
    # 0.18315 / 0.12 by the true set, which the vertex set (0.20018 / 0.12) overestimates.
    gm = gain_margins(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI)
    assert gm.lower is None
    assert gm.upper == pytest.approx(0.18315 / 0.12, abs=1e-4)
    assert gm.gain_set[0][1] == pytest.approx(0.18315 / 0.12, abs=1e-4)
    assert gm.checked and "32 GKT extremal segments" in gm.method


def test_gain_margins_vertex_set_checked_when_segments_agree():
    # PI controller (special: the vertices decide, note 5.3) around 1/((s+1)(s+2)(s+3)) +- 10 %.
    fam = ([0.5, 1], [0, 1], [1], [1.2], [5.4, 9.9, 5.4, 1], [6.6, 12.1, 6.6, 1])
    gm = gain_margins(*fam)
    assert gm.checked and gm.lower is None and gm.upper is not None
    assert gm.upper == pytest.approx(wc_gain._segment_gain_set(wc_loop.loop_family(*fam)).intervals[0][1], rel=1e-12)
    k = gm.upper
    # brute force: the sampled members at k (1 - 1e-4) are stable, some member at k (1 + 1e-3) is not
    rng = np.random.default_rng(0)
    N, D = box_samples(fam[2], fam[3], rng, 40, 4, 3), box_samples(fam[4], fam[5], rng, 40, 4, 3)

    def closed(n, d, kk):
        return np.polyadd(np.convolve(fam[1], d)[::-1], kk * np.convolve(fam[0], n)[::-1])[::-1]

    assert all_hurwitz([closed(n, d, k * (1 - 1e-4)) for n in N for d in D])
    assert not all_hurwitz([closed(n, d, k * (1 + 1e-3)) for n in N[:2] for d in D[:16]])


@pytest.mark.parametrize("seed", range(4))
def test_gain_margins_agree_with_the_exact_segment_engine(seed):
    # The interim margins (vertex set, exact segment checks, bisection when a check fails) against
    # the exact one-parameter range over the 32 GKT segments.
    _, fam, res = random_loop(seed)
    exact = wc_gain._segment_gain_set(wc_loop.loop_family(*fam))
    piece = [(a, b) for a, b in exact.intervals if (a is None or a < 1) and (b is None or b > 1)]
    assert len(piece) == 1
    lo, hi = piece[0]
    lower = None if lo is None or lo <= 0 else lo
    upper = None if hi is None else hi
    gm = res.gain
    for mine, true in ((gm.lower, lower), (gm.upper, upper)):
        assert (mine is None) == (true is None)
        if true is not None:
            assert mine == pytest.approx(true, rel=1e-8)


def test_note_5_4_phase_margin():
    # Note 5.4: 21.97 deg over the 16 vertex plants, 21.005 deg over the 32 segment plants (an
    # l grid of 401), 21.38 deg over 20 000 box samples.
    pm = phase_margin(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI)
    assert pm.vertex_phase_margin == pytest.approx(21.97, abs=0.005)
    assert pm.phase_margin == pytest.approx(21.005, abs=0.001)
    assert pm.phase_margin < 21.38 < pm.vertex_phase_margin
    assert 0 < pm.member["l"] < 1 and pm.member["segment"].startswith("Np = K4, Dp on")


# ----------------------------------------------------------------------------
# narrow peaks
# ----------------------------------------------------------------------------


def test_narrow_resonance_loop_missed_by_a_plain_grid():
    # G = 1/(s^2 + a s + b), a in [1e-3, 2e-3], b in [1, 1 + 1e-5], C = 0.1: |T| peaks near 95 in a
    # band of relative width ~1e-3 around w = 1.0488.
    fam = ([0.1], [1], [1], [1], [1, 1e-3, 1], [1 + 1e-5, 2e-3, 1])
    res = complementary_peak(*fam)
    plain = max(loop_envelope(*fam, np.geomspace(1e-2, 1e2, 200)).complementary)
    dense = max(loop_envelope(*fam, np.linspace(1.0484, 1.0492, 16001)).complementary)
    assert plain < 0.05 * res.peak
    assert res.peak >= dense * (1 - 1e-12) and res.peak <= dense * (1 + 1e-6)
    assert res.peak == pytest.approx(0.1 / (1e-3 * math.sqrt(1.1 - 1e-6 / 2)), rel=1e-4)


def test_narrow_resonance_ude_missed_by_a_plain_grid():
    # Pc / r = (s^2 + 2e-3 s + 1)/r + p0 + p1 s with tiny p: a disturbance peak near 330 at w ~ 1.
    fam = ([1.0, 2e-3, 1.0], [1.0], [0.0, 1e-4], [1e-4, 5e-4], 1.0, 1.01)
    res = disturbance_peak(*fam)
    plain = max(disturbance_envelope(*fam[:4], np.geomspace(1e-2, 1e2, 200), *fam[4:]).upper)
    dense = max(disturbance_envelope(*fam[:4], np.linspace(0.998, 1.002, 80001), *fam[4:]).upper)
    assert plain < 0.05 * res.peak
    assert res.peak >= dense * (1 - 1e-12) and res.peak <= dense * (1 + 1e-6)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_certificate_holds_on_a_dense_grid_of_the_exact_envelope():
    res = loop_worst_case(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI, rtol=1e-3)
    w = np.concatenate([np.linspace(0, 3, 15001), np.geomspace(3, 1e4, 2000)])
    env = loop_envelope(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI, w)
    for peak, values in ((res.sensitivity, env.sensitivity), (res.complementary, env.complementary)):
        assert max(values) <= peak.upper_bound and peak.upper_bound <= peak.peak * (1 + 1e-3) * (1 + 1e-9)
        assert max(values) <= peak.peak * (1 + 1e-12)


# ----------------------------------------------------------------------------
# results, limits, errors
# ----------------------------------------------------------------------------


def test_json_keys_and_infinite_peaks_when_not_robustly_stable():
    res = loop_worst_case(NC, DC, NP_LO, NP_HI, DP_LO, DP_HI)  # note 1.3: one GKT segment fails
    d = res.to_dict()
    for key in ("sensitivity_peak", "complementary_peak", "gain_margin_lower", "gain_margin_upper", "phase_margin"):
        assert key in d
    assert d["robustly_stable"] is False
    assert d["sensitivity_peak"] is None and res.sensitivity.peak == math.inf
    assert d["phase_margin"] == 0.0
    assert "Np on (K1, K4), Dp = K1" in d["sensitivity_member"]["segment"]  # the segment of note 1.3
    json.dumps(d, allow_nan=False)
    d = loop_worst_case(NC_012, DC, NP_LO, NP_HI, DP_LO, DP_HI).to_dict()
    assert d["robustly_stable"] and d["sensitivity_peak"] > 1
    json.dumps(d, allow_nan=False)
    u = disturbance_peak([1], [1], [1, 1], [2, 1]).to_dict()
    assert set(u) >= {"disturbance_peak", "disturbance_frequency"}
    json.dumps(u, allow_nan=False)


def test_ude_not_robustly_stable_is_infinite():
    # Pc = (s^2 + s + 1) + r s (p0 + s): p0 in [-3, 0] makes some members unstable.
    res = disturbance_peak([1, 1, 1], [0, 1], [-3, 1], [0, 1], 0.5, 1.0)
    assert not res.robustly_stable and res.peak == math.inf
    assert res.to_dict()["disturbance_peak"] is None


def test_peak_at_infinity_and_at_zero():
    s = sensitivity_peak([1], [1], [1], [1], [1, 1], [2, 1])  # S = (s + a)/(s + a + 1) -> 1
    assert s.frequency == math.inf and s.peak == pytest.approx(1.0, abs=1e-12)
    assert s.to_dict()["sensitivity_frequency"] is None
    t = complementary_peak([1], [1], [1], [1], [1, 1], [2, 1])
    assert t.frequency == 0.0 and t.peak == pytest.approx(0.5, rel=1e-12)


def test_no_crossover_phase_margin_is_none():
    # |L| = 0.1/|s + a| < 1: no member crosses over.
    pm = phase_margin([0.1], [1], [1], [1], [1, 1], [2, 1])
    assert pm.phase_margin is None and pm.to_dict()["phase_margin"] is None


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: disturbance_peak([], [1], [1, 1], [2, 1]), "F0"),
        (lambda: disturbance_peak([1], [0, 0], [1, 1], [2, 1]), "F2"),
        (lambda: disturbance_peak([1], [1], [2, 1], [1, 1]), "p_lower[0]"),
        (lambda: disturbance_peak([1], [1], [1, -1], [2, 1]), "p_lower[1]"),
        (lambda: disturbance_peak([1], [1], [1, 1], [2, 1, 3]), "p_upper"),
        (lambda: disturbance_peak([1], [1], [1, 1], [2, 1], 0.0), "r1"),
        (lambda: disturbance_peak([1], [1], [1, 1], [2, 1], 2.0, 1.0), "r2"),
        (lambda: disturbance_peak([1], [1], [1, 1], [2, 1], rtol=0), "rtol"),
        (lambda: disturbance_peak([0, -1], [1], [1, 1], [2, 1]), "p_lower"),  # lead of Pc can vanish
        (lambda: sensitivity_peak([1, -1], [1, 1], [1, 1], [2, 2], [1, 1], [1, 1]), "dp_lower"),
        (lambda: sensitivity_peak([1], [1], [1], [1], [1, 1], [2, float("nan")]), "dp_upper[1]"),
        (lambda: loop_envelope([1], [1], [1], [1], [1, 1], [2, 1], [-1.0]), "w"),
        (lambda: gain_margins("1", [1], [1], [1], [1, 1], [2, 1]), "Nc"),
    ],
)
def test_errors_name_the_field(call, field):
    with pytest.raises(SpecError) as info:
        call()
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_scaled_coefficients_give_the_same_peaks_without_overflow():
    import warnings

    base = loop_worst_case([1], [1], [1], [1], [2, 3, 1], [2.2, 3.3, 1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warnings on the way
        big = loop_worst_case([1e150], [1], [1], [1], [2e150, 3e150, 1e150], [2.2e150, 3.3e150, 1e150])
        ude = disturbance_peak([1e-200, 1e-200], [0, 1e-200], [1, 1], [2, 1])
    assert big.sensitivity.peak == pytest.approx(base.sensitivity.peak, rel=1e-12)
    assert big.complementary.peak == pytest.approx(base.complementary.peak, rel=1e-12)
    assert ude.peak == pytest.approx(disturbance_peak([1, 1], [0, 1], [1, 1], [2, 1]).peak, rel=1e-12)


def test_speed_degree_six():
    import time

    # closed-loop degree 6: PI with roll-off (0.5 + s)/(s + 0.1 s^2) around (1 + 0.1 s)/((s+1)(s+2)(s+3)(s+4)), +- 5 %
    Dp = np.poly([-1, -2, -3, -4])[::-1]
    spread = 0.05 * np.r_[np.ones(4), 0]
    fam = ([0.5, 1.0], [0.0, 1.0, 0.1], [0.95, 0.095], [1.05, 0.105], Dp * (1 - spread), Dp * (1 + spread))
    t = time.perf_counter()
    res = loop_worst_case(*fam)
    elapsed = time.perf_counter() - t
    assert res.robustly_stable and wc_loop.loop_family(*fam).degree == 6
    assert elapsed < 3.0  # the benchmark measures the real figure; this only guards against regressions


def test_doctests():
    result = doctest.testmod(wc, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


# ----------------------------------------------------------------------------
# the loop functions take a model as worst_case does (issue 18, "What to build" 3)
# ----------------------------------------------------------------------------


def test_the_loop_functions_take_an_interval_plant_loop_or_the_six_arrays():
    import kharitonov_ude as ku

    # C = 1 around G = 1/(s + a), a in [1, 2]: S = (s + a)/(s + a + 1) tends to 1 as w -> inf and
    # T = 1/(s + a + 1) is largest (1/2) at w = 0 for a = 1 (by hand)
    arrays = ([1], [1], [1], [1], [1, 1], [2, 1])
    loop = ku.IntervalPlantLoop(*arrays)
    s = ku.sensitivity_peak(loop)
    assert s.peak == pytest.approx(1.0, rel=1e-9) and s.frequency == math.inf
    assert ku.complementary_peak(loop).peak == pytest.approx(0.5, rel=1e-12)
    assert ku.sensitivity_peak(loop, rtol=1e-6) == sensitivity_peak(*arrays, rtol=1e-6)
    assert ku.complementary_peak(loop) == complementary_peak(*arrays)
    assert ku.gain_margins(loop) == gain_margins(*arrays)
    assert ku.phase_margin(loop) == phase_margin(*arrays)
    assert ku.worst_case(loop) == loop_worst_case(loop) == loop_worst_case(*arrays)
    names = dict(zip(("Nc", "Dc", "np_lower", "np_upper", "dp_lower", "dp_upper"), arrays))
    assert ku.sensitivity_peak(**names) == s  # the documented keyword form


@pytest.mark.parametrize("function", [sensitivity_peak, complementary_peak, gain_margins, phase_margin,
                                      loop_worst_case])
def test_the_loop_functions_say_what_is_wrong_with_their_input(function):
    import kharitonov_ude as ku

    with pytest.raises(SpecTypeError, match="IntervalPlantLoop") as exc:
        function(ku.example("servo"))  # a UDE design: worst_case gives its disturbance peak
    assert exc.value.field == "model" and "UDEDesign" in str(exc.value)
    with pytest.raises(SpecError, match="six arrays") as exc:
        function([1], [1], [1], [1], [1, 1])  # dp_upper left out
    assert exc.value.field == "dp_upper"
    with pytest.raises(SpecTypeError, match="alone"):
        function(ku.IntervalPlantLoop([1], [1], [1], [1], [1, 1], [2, 1]), [1])
