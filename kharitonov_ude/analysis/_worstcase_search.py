"""Worst case in frequency: the two frequency bands and the certified branch-and-bound search on one band.

See :mod:`kharitonov_ude.analysis._worstcase` for the method and the bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._worstcase_numeric import (
    GOLDEN,
    K_NAMES,
    LOOP_SEGMENTS,
    MAX_EVALUATIONS,
    UDE_EDGES,
    at_j,
    max_modulus,
    min_segment_distance,
    poly_derivative,
    ratio_max,
    second_derivative_bound,
    segment_distance,
)


# ----------------------------------------------------------------------------
# bands: the two halves of the frequency axis, each a compact x in [0, 1]
# ----------------------------------------------------------------------------


def _between(x, a, b) -> np.ndarray:
    """``x`` clipped between ``a`` and ``b`` elementwise: a point of a segment computed in floats may
    round an ulp past its ends, and a reported member must lie in the box."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.clip(np.asarray(x, dtype=float), np.minimum(a, b), np.maximum(a, b))


@dataclass
class UDEBand:
    """``N/D = M / (t F0 + F2 p)`` in the band variable (``w = w0 x`` or ``w = w0 / x``)."""

    w0: float
    high: bool
    F0: np.ndarray
    F2: np.ndarray
    M: np.ndarray
    K: np.ndarray  # (4, d+1) Kharitonov rows of the band's interval polynomial
    K_members: np.ndarray  # the same polynomials in original coordinates
    dK: np.ndarray  # Kharitonov rows of the derivative p' (an interval polynomial too)
    t: np.ndarray  # (t1, t2)
    Nabs: np.ndarray  # bounds on the magnitudes of the coefficients of N and D over the family
    Dabs: np.ndarray
    r_ends: tuple = ()  # r = 1/t at t[0] and t[1], as the family states them (1 / (1 / r) may differ by an ulp)

    def frequency(self, x):
        x = np.asarray(x, dtype=float)
        if not self.high:
            return self.w0 * x
        with np.errstate(divide="ignore"):
            return np.where(x > 0, self.w0 / np.where(x > 0, x, 1), np.inf)

    def evaluate(self, x):
        x = np.asarray(x, dtype=float)
        F0v = at_j(self.F0, x)[:, 0]
        F2v = at_j(self.F2, x)[:, 0]
        Mv = np.abs(at_j(self.M, x)[:, 0])
        Kv = at_j(self.K, x)
        e = np.array(UDE_EDGES)
        P = self.t[e[:, 0]][None, :] * F0v[:, None] + F2v[:, None] * Kv[:, e[:, 1]]
        Q = self.t[e[:, 2]][None, :] * F0v[:, None] + F2v[:, None] * Kv[:, e[:, 3]]
        d, lam = segment_distance(P, Q)
        i = np.argmin(d, axis=1)
        r = np.arange(len(x))
        dmin = d[r, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(dmin > 0, Mv / np.where(dmin > 0, dmin, 1), np.inf)
        return g, dmin, (i, lam[r, i])

    def slope(self, c, h, g, dmin):
        """``sup |H_m'|`` on ``[c - h, c + h]`` (:func:`_slope`): first derivatives bounded at ``c``
        by the triangle inequality over rectangle corners, plus ``h`` times a coefficient bound of
        the second derivative."""
        end = c + h
        N1 = np.abs(at_j(poly_derivative(self.M), c)[:, 0]) + h * second_derivative_bound(self.Nabs, end)
        D1 = (
            self.t[1] * np.abs(at_j(poly_derivative(self.F0), c)[:, 0])
            + np.abs(at_j(poly_derivative(self.F2), c)[:, 0]) * max_modulus(self.K, c)
            + np.abs(at_j(self.F2, c)[:, 0]) * max_modulus(self.dK, c)
        ) + h * second_derivative_bound(self.Dabs, end)
        return _slope(N1, g, D1, dmin, h)

    def member(self, info, k: int) -> dict:
        i, lam = int(info[0][k]), float(info[1][k])
        ta, ka, tb, kb = UDE_EDGES[i]
        t = (1 - lam) * self.t[ta] + lam * self.t[tb]
        p = _between((1 - lam) * self.K_members[ka] + lam * self.K_members[kb], self.K_members[ka], self.K_members[kb])
        r = float(1.0 / t)
        if self.r_ends:  # the reported member lies in the box: r in [r1, r2] exactly
            ra, rb = self.r_ends[ta], self.r_ends[tb]
            r = ra if ta == tb else min(max(r, min(ra, rb)), max(ra, rb))
        if ka == kb:
            where = f"p = {K_NAMES[ka]}, r on [r1, r2]"
        else:
            where = f"p on ({K_NAMES[ka]}, {K_NAMES[kb]}), r = r{2 - ta}"
        return {"r": r, "p": [float(v) for v in p], "segment": where, "l": lam}


@dataclass
class LoopBand:
    """``S = Dc Dp / delta`` or ``T = Nc Np / delta``, ``delta = Dc Dp + Nc Np``, in the band variable."""

    w0: float
    high: bool
    kind: str  # "S" or "T"
    Nc: np.ndarray
    Dc: np.ndarray
    NpK: np.ndarray
    DpK: np.ndarray
    Np_members: np.ndarray
    Dp_members: np.ndarray
    dNpK: np.ndarray
    dDpK: np.ndarray
    Aabs: np.ndarray  # bounds on the magnitudes of the coefficients of Nc Np and Dc Dp
    Babs: np.ndarray

    frequency = UDEBand.frequency

    def segment_values(self, x):
        """At ``x``: ``Nc``, ``Dc``, the Kharitonov corners of ``Np`` and ``Dp``, and the 32 segment plants'
        start and step of ``Nc Np`` and of ``Dc Dp`` (shared with the phase margin)."""
        Ncv = at_j(self.Nc, x)[:, :1]
        Dcv = at_j(self.Dc, x)[:, :1]
        Nv = at_j(self.NpK, x)
        Dv = at_j(self.DpK, x)
        s = np.array(LOOP_SEGMENTS)
        n0, dn = Nv[:, s[:, 0]], Nv[:, s[:, 1]] - Nv[:, s[:, 0]]
        d0, dd = Dv[:, s[:, 2]], Dv[:, s[:, 3]] - Dv[:, s[:, 2]]
        return Ncv, Dcv, Nv, Dv, Ncv * n0, Ncv * dn, Dcv * d0, Dcv * dd

    def evaluate(self, x):
        x = np.asarray(x, dtype=float)
        *_, u0, u1, v0, v1 = self.segment_values(x)
        a, b = u0 + v0, u1 + v1  # delta along each segment plant
        c, e = (v0, v1) if self.kind == "S" else (u0, u1)
        f, lam = ratio_max(c, e, a, b)
        f = np.where(np.isnan(f), np.inf, f)
        i = np.argmax(f, axis=1)
        r = np.arange(len(x))
        li = lam[r, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            den = np.abs(a[r, i] + li * b[r, i])
            g = np.where(den > 0, np.abs(c[r, i] + li * e[r, i]) / np.where(den > 0, den, 1), np.inf)
        return g, min_segment_distance(a, b), (i, li)

    def slope(self, c, h, g, dmin):
        """``sup |S'| = sup |T'|`` on ``[c - h, c + h]`` (``S + T = 1``): the smaller of the bounds of
        :func:`_slope` through ``S = B/delta`` and through ``T = A/delta`` (``A = Nc Np``,
        ``B = Dc Dp``); the other quantity's ``max`` at ``c`` is bounded by ``max |A| / min |delta|``.
        Near ``|S| = 1`` (high frequencies) the bound through the small ``T`` is far tighter."""
        end = c + h
        Ncv, Dcv = np.abs(at_j(self.Nc, c)[:, 0]), np.abs(at_j(self.Dc, c)[:, 0])
        A1 = np.abs(at_j(poly_derivative(self.Nc), c)[:, 0]) * max_modulus(self.NpK, c) + Ncv * max_modulus(self.dNpK, c)
        B1 = np.abs(at_j(poly_derivative(self.Dc), c)[:, 0]) * max_modulus(self.DpK, c) + Dcv * max_modulus(self.dDpK, c)
        A1 = A1 + h * second_derivative_bound(self.Aabs, end)
        B1 = B1 + h * second_derivative_bound(self.Babs, end)
        D1 = A1 + B1
        with np.errstate(divide="ignore", invalid="ignore"):
            Amax = Ncv * max_modulus(self.NpK, c) / dmin
            Bmax = Dcv * max_modulus(self.DpK, c) / dmin
        gS, gT = (g, np.minimum(g + 1, Amax)) if self.kind == "S" else (np.minimum(g + 1, Bmax), g)
        return np.minimum(_slope(B1, gS, D1, dmin, h), _slope(A1, gT, D1, dmin, h))

    def member(self, info, k: int) -> dict:
        i, lam = int(info[0][k]), float(info[1][k])
        return loop_member(self.Np_members, self.Dp_members, i, lam)


def loop_member(Np_members, Dp_members, i: int, lam: float) -> dict:
    na, nb, da, db = LOOP_SEGMENTS[i]
    Np = _between((1 - lam) * Np_members[na] + lam * Np_members[nb], Np_members[na], Np_members[nb])
    Dp = _between((1 - lam) * Dp_members[da] + lam * Dp_members[db], Dp_members[da], Dp_members[db])
    if na == nb:
        where = f"Np = {K_NAMES[na]}, Dp on ({K_NAMES[da]}, {K_NAMES[db]})"
    else:
        where = f"Np on ({K_NAMES[na]}, {K_NAMES[nb]}), Dp = {K_NAMES[da]}"
    return {"np": [float(v) for v in Np], "dp": [float(v) for v in Dp], "segment": where, "l": lam}


# ----------------------------------------------------------------------------
# the certified search on one band
# ----------------------------------------------------------------------------


@dataclass
class _BandMax:
    value: float
    x: float
    member: dict
    upper: float
    evaluations: int


def golden_max(f, a: np.ndarray, b: np.ndarray, iters: int = 64):
    """Vectorised golden-section search for a maximum of ``f`` on each ``[a_i, b_i]``."""
    c = b - GOLDEN * (b - a)
    d = a + GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    best_x = np.where(fc >= fd, c, d)
    best_f = np.maximum(fc, fd)
    for _ in range(iters):
        left = fc >= fd
        a, b = np.where(left, a, c), np.where(left, d, b)
        p = np.where(left, b - GOLDEN * (b - a), a + GOLDEN * (b - a))
        fp = f(p)
        c, fc, d, fd = (
            np.where(left, p, d),
            np.where(left, fp, fd),
            np.where(left, c, p),
            np.where(left, fc, fp),
        )
        better = fp > best_f
        best_x, best_f = np.where(better, p, best_x), np.where(better, fp, best_f)
    return best_x, best_f


def _bound(band, c: np.ndarray, h: np.ndarray, g: np.ndarray, dmin: np.ndarray) -> np.ndarray:
    """An upper bound of ``g`` on each ``[c - h, c + h]``: ``g(c) + h L`` with ``L`` from ``band.slope``
    (``inf`` where the bound on ``|D|`` over the interval does not stay positive)."""
    L = band.slope(c, h, g, dmin)
    with np.errstate(invalid="ignore", over="ignore"):
        ub = (g + h * L) * (1 + 1e-12)
    return np.where(np.isnan(ub), np.inf, ub)


def _slope(num1: np.ndarray, gbar: np.ndarray, D1: np.ndarray, dmin: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``sup |H_m'|`` on an interval of half-width ``h``, for ``H = N/D`` over the family.

    ``num1 >= |N_m'|`` and ``D1 >= |D_m'|`` on the interval, ``gbar >= max |H_m(c)|``.  With
    ``Dlow = dmin(c) - h D1 <= |D_m|``: ``|H_m'| <= |N_m'|/|D_m| + |H_m| |D_m'|/|D_m|``, and
    ``|H_m| <= gbar + h L`` with ``L`` the supremum sought, so ``L <= (num1 + gbar D1)/(Dlow - h D1)``.
    """
    den = dmin - 2 * h * D1
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        L = (num1 + gbar * D1) / den
    return np.where(den > 0, L, np.inf)


_NODES = np.unique(np.concatenate([np.linspace(0, 1, 33), np.geomspace(1e-6, 1, 48)]))


def _maximize(band, rtol: float, floor: float = 0.0) -> _BandMax:
    """Branch and bound on ``x`` in ``[0, 1]`` with the derivative bound of :func:`_bound`.

    ``floor`` is a value already attained elsewhere (on the other band): intervals whose bound is
    below ``floor (1 + rtol)`` are discarded too.
    """
    nodes = _NODES
    g, _, info = band.evaluate(nodes)
    k = int(np.argmax(g))
    best, best_x, best_info = float(g[k]), float(nodes[k]), (info, k)
    a, b = nodes[:-1], nodes[1:]
    evaluations = len(nodes)
    upper = best
    survivors = []  # (c, h, g, ub) of intervals whose bound reached the final best: where to polish
    log = []
    while a.size:
        c, h = (a + b) / 2, (b - a) / 2
        g, dmin, info = band.evaluate(c)
        evaluations += len(c)
        k = int(np.argmax(g))
        if g[k] > best:
            best, best_x, best_info = float(g[k]), float(c[k]), (info, k)
        ub = _bound(band, c, h, g, dmin)
        keep = ub > max(best, floor) * (1 + rtol)
        log.append((c[~keep], h[~keep], g[~keep], ub[~keep]))  # the leaves
        if np.any(~keep):
            upper = max(upper, float(ub[~keep].max()))
        if evaluations > MAX_EVALUATIONS:
            if np.any(keep):
                upper = max(upper, float(ub[keep].max()))
                log.append((c[keep], h[keep], g[keep], ub[keep]))
            break
        a, b = np.concatenate([a[keep], c[keep]]), np.concatenate([c[keep], b[keep]])
    # Polish: golden-section on the clusters of leaf intervals whose bound reaches the best value
    # (the only places where g can exceed it).
    for c, h, g, ub in log:
        sel = ub >= max(best, floor)
        if np.any(sel):
            survivors.append(np.stack([c[sel] - h[sel], c[sel] + h[sel], g[sel]], axis=1))
    if survivors:
        S = np.concatenate(survivors)
        S = S[np.argsort(S[:, 0])]
        clusters = []
        lo, hi, top = S[0]
        for row in S[1:]:
            if row[0] <= hi:
                hi, top = max(hi, row[1]), max(top, row[2])
            else:
                clusters.append((top, lo, hi))
                lo, hi, top = row
        clusters.append((top, lo, hi))
        clusters.sort(reverse=True)  # the most promising first
        clusters = np.array(clusters[:64])[:, 1:]
        xs, fs = golden_max(lambda x: band.evaluate(x)[0], np.clip(clusters[:, 0], 0, 1), np.clip(clusters[:, 1], 0, 1))
        evaluations += 66 * len(clusters)
        k = int(np.argmax(fs))
        if fs[k] > best:
            g, _, info = band.evaluate(xs[k : k + 1])
            if g[0] >= best:
                best, best_x, best_info = float(g[0]), float(xs[k]), (info, 0)
    member = band.member(*best_info)
    return _BandMax(best, best_x, member, max(upper, best), evaluations)


def peak_over_bands(bands, rtol):
    # The best value at the nodes of every band first: a shared floor, so that a peak near the
    # split frequency is certified once, not on both sides.
    floor = max(float(band.evaluate(_NODES)[0].max()) for band in bands)
    results = []
    for band in bands:
        res = _maximize(band, rtol, floor)
        floor = max(floor, res.value)
        results.append((res, band))
    (top, band) = max(results, key=lambda r: r[0].value)
    upper = max(r.upper for r, _ in results)
    frequency = float(band.frequency(np.array([top.x]))[0])
    return top.value, frequency, top.member, upper, sum(r.evaluations for r, _ in results)
