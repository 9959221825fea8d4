"""Fast float guides for the search: admissible ``T`` sets and edge tests.

These only propose; every answer the synthesis returns comes from the exact
layer (:func:`kharitonov_ude.check_design`, :func:`kharitonov_ude.admissible_T`).
Coefficients lowest power first.
"""

from __future__ import annotations

import math

import numpy as np

from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz_rows
from ..stability._segments import bialas_float, hurwitz_matrices, segment_is_stable

__all__ = [
    "crossing_T",
    "t_intervals",
    "vertex_t_intervals",
    "interval_containing",
    "edges_ok_float",
    "segments_ok",
    "scan_sup",
    "bisect",
]


def crossing_T(D: np.ndarray, N: np.ndarray) -> list[float]:
    """``T > 0`` at which ``D + T N`` has a root ``jw``, ``w >= 0`` (floats)."""
    m = max(len(D), len(N))
    jp = 1j ** np.arange(m)
    Dw = np.zeros(m, complex)
    Nw = np.zeros(m, complex)
    Dw[: len(D)] = D * jp[: len(D)]
    Nw[: len(N)] = N * jp[: len(N)]
    P = np.polynomial.polynomial
    out = []
    if N[0] != 0 and -D[0] / N[0] > 0:  # a real root through 0 (shifted polynomials)
        out.append(float(-D[0] / N[0]))
    g = np.trim_zeros(P.polysub(P.polymul(Dw.imag, Nw.real), P.polymul(Dw.real, Nw.imag)), "b")
    if len(g) < 2:
        return out
    for w in np.roots(g[::-1]):
        if abs(w.imag) > 1e-7 * max(1.0, abs(w)) or w.real <= 0:
            continue
        z = 1j * w.real
        nz = P.polyval(z, N)
        if nz == 0:
            continue
        t = -P.polyval(z, D) / nz
        if t.real > 0 and abs(t.imag) <= 1e-6 * abs(t):
            out.append(float(t.real))
    return out


def t_intervals(pairs) -> tuple[tuple[float, float | None], ...]:
    """Open intervals of ``T > 0`` on which every ``D_j + T N_j`` is Hurwitz.

    The leading coefficient is ``T``, so stability changes only where a root
    crosses the imaginary axis; testing one ``T`` between consecutive
    crossings decides each piece.
    """
    cands = sorted({t for D, N in pairs for t in crossing_T(D, N)})
    tests = [cands[0] / 2] if cands else [1.0]
    tests += [math.sqrt(a * b) for a, b in zip(cands, cands[1:])]
    if cands:
        tests.append(cands[-1] * 2)
    rows = np.array([D + t * N for t in tests for D, N in pairs])
    ok = is_hurwitz_rows(rows).reshape(len(tests), len(pairs)).all(axis=1)
    edges = [0.0] + cands + [None]
    out = []
    for i, good in enumerate(ok):
        if not good:
            continue
        lo, hi = edges[i], edges[i + 1]
        if out and out[-1][1] == lo:
            out[-1] = (out[-1][0], hi)
        else:
            out.append((lo, hi))
    return tuple(out)


def vertex_t_intervals(design: UDEDesign):
    """The admissible ``T`` set of a design (the four vertices), floats: a
    fast guide; :func:`kharitonov_ude.admissible_T` is the exact answer."""
    D = np.concatenate([np.array(design.pm_plus_pk), [0.0]])
    return t_intervals([(D, np.concatenate([[0.0], D[:-1] + np.concatenate([f, [0.0]])]))
                         for f in design.vertex_f().values()])


def interval_containing(intervals, T: float):
    for lo, hi in intervals:
        if lo < T and (hi is None or T < hi):
            return lo, hi
    return None


def edges_ok_float(P: np.ndarray, edges: np.ndarray) -> bool:
    """Float Bialas test of the segments between Hurwitz corners ``P[e0], P[e1]``:
    a segment is stable iff ``H(p0)^-1 H(p1)`` has no real eigenvalue ``<= 0``."""
    H0 = hurwitz_matrices(P[edges[:, 0]])
    H1 = hurwitz_matrices(P[edges[:, 1]])
    with np.errstate(all="ignore"):
        lam = np.linalg.eigvals(np.linalg.solve(H0, H1))
    real = np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))
    return not np.any(real & (lam.real <= 0))


def segments_ok(P0: np.ndarray, P1: np.ndarray) -> np.ndarray:
    """Whether each segment between the rows ``P0[i]`` and ``P1[i]`` (both
    Hurwitz) is Hurwitz throughout: the float Bialas test, and the exact
    segment test where it is in doubt."""
    if len(P0) == 0:
        return np.zeros(0, dtype=bool)
    sign = np.sign(P0[:, -1:])
    with np.errstate(all="ignore"):
        stable, sure = bialas_float(P0 * sign, P1 * sign)
    for i in np.flatnonzero(~sure):
        stable[i] = segment_is_stable(P0[i].tolist(), P1[i].tolist())
    return stable


def scan_sup(ok_many, T: float, growth: float = 1.25, span: float = 2.0**40, rel: float = 1e-9, cap=None):
    """Supremum of the ``t >= T`` up to which ``ok`` holds, scanning a geometric
    grid and refining the first failing step.

    ``ok_many`` maps an array of ``t`` to an array of verdicts.  The grid has
    ratio ``growth`` up to ``T span``, or, with a ``cap``, 16 points from
    ``T`` to just below ``cap``.  Returns 0 when ``ok(T)`` fails and None when
    every grid point passes.  A float guide: a failing stretch narrower than
    one grid step can be missed (the exact tests decide afterwards).
    """
    if not ok_many(np.array([T]))[0]:
        return 0.0
    if cap is None:
        count = int(math.ceil(math.log(span) / math.log(growth)))
        grid = T * growth ** np.arange(1, count + 1)
    else:
        grid = T * (cap / T) ** (np.arange(1, 17) / 16.0)
        grid[-1] = cap * (1 - 1e-9)
    ok = np.asarray(ok_many(grid), dtype=bool)
    if ok.all():
        return None
    i = int(np.argmin(ok))
    good, bad = (T if i == 0 else float(grid[i - 1])), float(grid[i])
    while bad - good > rel * bad:
        trial = good + (bad - good) * np.arange(1, 16) / 16.0
        ok = np.asarray(ok_many(trial), dtype=bool)
        j = int(np.argmin(ok)) if not ok.all() else len(trial)
        good, bad = (good if j == 0 else float(trial[j - 1])), (bad if j == len(trial) else float(trial[j]))
    return good


def bisect(ok, good: float, bad: float, rel: float = 1e-9) -> float:
    """Boundary between ``ok(good)`` and not ``ok(bad)``, returned on the good side."""
    while abs(bad - good) > rel * abs(bad):
        mid = 0.5 * (good + bad)
        if ok(mid):
            good = mid
        else:
            bad = mid
    return good

