"""Worst case in frequency: the smallest phase margin over a fixed controller around an interval plant.

See :mod:`kharitonov_ude.analysis._worstcase` for the method (exact per frequency, an estimate over frequency).
"""

from __future__ import annotations

import math

import numpy as np

from ._worstcase_loop import LOOP_PARAMETERS_DOC, LoopFamily, loop_family, loop_inputs, unstable_member
from ._worstcase_numeric import K_NAMES, at_j, common_scale, pad_to
from ._worstcase_results import PhaseMargin
from ._worstcase_search import LoopBand, golden_max, loop_member


# ----------------------------------------------------------------------------
# phase margin
# ----------------------------------------------------------------------------


def phase_margin_branches(band: LoopBand, x: np.ndarray):
    """Per segment plant and root of ``|L| = 1`` in ``l``: the angle to -1 (radians; inf: no crossing)."""
    *_, u0, u1, v0, v1 = band.segment_values(x)
    k = common_scale(u0, u1, v0, v1)  # |L| = 1 and arg L do not change
    u0, u1, v0, v1 = u0 / k, u1 / k, v0 / k, v1 / k
    al = np.abs(u1) ** 2 - np.abs(v1) ** 2
    be = 2 * ((u0 * np.conj(u1)).real - (v0 * np.conj(v1)).real)
    ga = np.abs(u0) ** 2 - np.abs(v0) ** 2
    scale = np.abs(u1) ** 2 + np.abs(v1) ** 2
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        disc = be * be - 4 * al * ga
        sq = np.sqrt(np.maximum(disc, 0))
        q = -0.5 * (be + np.where(be >= 0, sq, -sq))
        quadratic = np.abs(al) > 1e-13 * scale
        r1 = np.where(quadratic, q / al, np.where(be != 0, -ga / be, np.nan))
        r2 = np.where(quadratic & (q != 0), ga / q, np.nan)
        lam = np.stack([np.fmin(r1, r2), np.fmax(r1, r2)], axis=-1)
        lam = np.where((disc >= 0)[..., None], lam, np.nan)
        ok = np.isfinite(lam) & (lam >= -1e-12) & (lam <= 1 + 1e-12)
        lam = np.clip(np.where(ok, lam, 0.0), 0, 1)
        u = u0[..., None] + lam * u1[..., None]
        v = v0[..., None] + lam * v1[..., None]
        angle = np.pi - np.abs(np.angle(u * np.conj(v)))
    return np.where(ok, angle, np.inf), lam


def _even_square(p: np.ndarray) -> np.ndarray:
    """Coefficients in ``y = w^2`` of ``|p(jw)|^2`` (``p`` real, lowest power first)."""
    m = np.convolve(p, p * (-1.0) ** np.arange(len(p)))  # p(s) p(-s), even in s
    even = m[0::2]
    return even * (-1.0) ** np.arange(len(even))


def _vertex_crossovers(band: LoopBand):
    """Exact crossovers of the 16 vertex plants: ``(pm radians, x, i, j)`` rows."""
    out = []
    for i in range(4):
        A = np.convolve(band.Nc, band.NpK[i])
        for j in range(4):
            B = np.convolve(band.Dc, band.DpK[j])
            ea, eb = _even_square(A), _even_square(B)
            n = max(len(ea), len(eb))
            h = np.trim_zeros(pad_to(ea, n) - pad_to(eb, n), "b")
            if len(h) < 2:
                continue
            for y in np.roots(h[::-1]):
                if abs(y.imag) > 1e-6 * max(1.0, abs(y)) or y.real <= 0:
                    continue
                y = y.real
                dh = np.polyder(h[::-1])
                for _ in range(3):  # Newton polish in y
                    d = np.polyval(dh, y)
                    if d == 0:
                        break
                    y = max(y - np.polyval(h[::-1], y) / d, y / 2)
                x = math.sqrt(y)
                a = at_j(A, np.array([x]))[0, 0]
                b = at_j(B, np.array([x]))[0, 0]
                if b == 0 or abs(math.log(abs(a / b))) > 1e-6:
                    continue
                out.append((math.pi - abs(np.angle(a / b)), x, i, j))
    return out


def _envelope_crossing_possible(band: LoopBand, x: np.ndarray) -> np.ndarray:
    """Whether some member has ``|L(jx)| = 1``: ``min |L| <= 1 <= max |L|`` (the value set is connected)."""
    Ncv = np.abs(at_j(band.Nc, x)[:, 0])
    Dcv = np.abs(at_j(band.Dc, x)[:, 0])
    Nv, Dv = at_j(band.NpK, x), at_j(band.DpK, x)
    nmin, _ = rect_min(Nv)
    dmin, _ = rect_min(Dv)
    with np.errstate(divide="ignore", invalid="ignore"):
        hi = Ncv * np.abs(Nv).max(axis=1) / (Dcv * dmin)
        lo = Ncv * nmin / (Dcv * np.abs(Dv).max(axis=1))
    return (lo <= 1) & (hi >= 1)


def rect_min(V: np.ndarray):
    """Distance from 0 to the rectangle with Kharitonov corners ``V[:, 0..3]`` (K1 = (Emin, Omin), K2 = (Emax, Omax))."""
    x1, x2 = V[:, 0].real, V[:, 1].real
    y1, y2 = V[:, 0].imag, V[:, 1].imag
    dx = np.maximum(np.maximum(x1, -x2), 0)
    dy = np.maximum(np.maximum(y1, -y2), 0)
    return np.hypot(dx, dy), None


def family_phase_margin(fam: LoopFamily, unstable) -> PhaseMargin:
    if unstable is not None:
        return PhaseMargin(0.0, None, unstable_member(fam, unstable), None, False)
    w0 = fam.w0()
    band = fam.band("T", w0, False)
    NK, DK = band.Np_members, band.Dp_members
    vertex = _vertex_crossovers(band)
    # The span of the grid: every vertex crossover and every root modulus, widened until no
    # member can cross over beyond its ends.
    moduli = [1.0] + [x for _, x, _, _ in vertex]
    for p in [band.Nc, band.Dc, *band.NpK, *band.DpK]:
        r = np.abs(np.roots(np.trim_zeros(p, "b")[::-1])) if len(np.trim_zeros(p, "b")) > 1 else []
        moduli += [v for v in r if v > 0 and np.isfinite(v)]
    lo, hi = min(moduli) / 30, max(moduli) * 30
    for _ in range(8):
        if not _envelope_crossing_possible(band, np.array([hi]))[0]:
            break
        hi *= 10
    for _ in range(8):
        if not _envelope_crossing_possible(band, np.array([lo]))[0]:
            break
        lo /= 10
    n = int(min(4000, max(400, 80 * math.log10(hi / lo))))
    x = np.geomspace(lo, hi, n)
    V = phase_margin_branches(band, x)[0].reshape(n, -1)
    best = (math.inf, None, None)  # (angle, x, (segment, l) or ("vertex", i, j))
    for angle, xv, i, j in vertex:
        if angle < best[0]:
            best = (angle, xv, ("vertex", i, j))
    vertex_pm = best[0]
    if np.isfinite(V).any():
        # Local minima of every branch along the grid (a branch's ends count), refined by golden section.
        pad = np.full((1, V.shape[1]), np.inf)
        Vp = np.concatenate([pad, V, pad])
        mid = Vp[1:-1]
        is_min = np.isfinite(mid) & (mid <= Vp[:-2]) & (mid <= Vp[2:])
        rows, cols = np.nonzero(is_min)
        if rows.size:
            a = x[np.maximum(rows - 1, 0)]
            b = x[np.minimum(rows + 1, n - 1)]

            def f(xx, cols=cols):
                return -phase_margin_branches(band, xx)[0].reshape(len(xx), -1)[np.arange(len(xx)), cols]

            xs, fs = golden_max(f, a, b)
            for xv, fv, col, row in zip(xs, fs, cols, rows):
                for cand_x, cand in ((xv, -fv), (x[row], V[row, col])):
                    if cand < best[0]:
                        best = (float(cand), float(cand_x), ("segment", int(col)))
    if not math.isfinite(best[0]):
        return PhaseMargin(None, None, None, None, True)
    angle, xv, where = best
    if where[0] == "vertex":
        _, i, j = where
        member = {"np": [float(v) for v in NK[i]], "dp": [float(v) for v in DK[j]],
                  "segment": f"Np = {K_NAMES[i]}, Dp = {K_NAMES[j]} (vertex plant)", "l": 0.0}
    else:
        col = where[1]
        seg = col // 2  # columns are (segment, root of the quadratic)
        _, lam_v = phase_margin_branches(band, np.array([xv]))
        member = loop_member(NK, DK, seg, float(lam_v.reshape(1, -1)[0, col]))
    return PhaseMargin(
        math.degrees(angle), xv * w0, member, math.degrees(vertex_pm) if math.isfinite(vertex_pm) else None, True
    )


def phase_margin(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None) -> PhaseMargin:
    """The smallest phase margin over the interval plant (degrees; an estimate, see below).

    The margin of one member is ``min |arg L(jw_c) - 180 deg|`` over its crossovers
    ``|L(jw_c)| = 1``, ``L = C G``: the smallest phase lag or lead that puts its Nyquist plot
    through ``-1``.  At each frequency the worst member is found exactly (the crossings of the 32
    segment plants with the unit circle, a quadratic in the segment parameter, and the vertex
    plants' crossovers as exact polynomial roots); over frequencies the local minima of every
    branch on a logarithmic grid spanning all crossovers (60-80 points per decade) are refined by
    golden-section search.  That last step is not certified (note 5.4: no exact finite algorithm
    is verified), so this is an estimate from above of the true worst case.  ``0.0`` when the
    closed loop is not robustly stable; ``None`` when no member crosses over.
    {params}

    Returns
    -------
    PhaseMargin

    Examples
    --------
    ``C = 2``, ``G = 1/(s + a)``, ``a`` in ``[0.5, 1]``: ``|L| = 1`` at ``w = sqrt(4 - a^2)``, phase
    margin ``180 - atan(w/a)``, smallest for ``a = 0.5``:

    >>> res = phase_margin([2], [1], [1], [1], [0.5, 1], [1, 1])
    >>> round(res.phase_margin, 6), round(180 - math.degrees(math.atan(math.sqrt(3.75) / 0.5)), 6)
    (104.477512, 104.477512)
    >>> import kharitonov_ude as ku
    >>> phase_margin(ku.IntervalPlantLoop([2], [1], [1], [1], [0.5, 1], [1, 1])) == res   # one model
    True
    """
    fam = loop_family(*loop_inputs("the phase margin", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper)))
    return family_phase_margin(fam, fam.unstable_segment())


phase_margin.__doc__ = phase_margin.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)
