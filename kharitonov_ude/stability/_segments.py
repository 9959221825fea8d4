"""Exact and float tests of segments of polynomials ``(1 - l) p0 + l p1``, ``0 <= l <= 1``.

Bialas' criterion (1985): with ``p0, p1`` Hurwitz of the same degree and
same-sign leading coefficients, every member is Hurwitz iff ``H(p0)^-1 H(p1)``
has no real eigenvalue in ``(-inf, 0]``, equivalently iff
``det H(p_l) = c_0(l) Delta_(m-1)(l)`` has no root in ``(0, 1)`` (the exact form
used here, by root isolation).  Every edge, Kharitonov segment and GKT
extremal segment of the package is decided by these two functions.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..exact import _realroots as rr
from ._oneparam import affine_family, exact_coefficients, stable_pieces
from ._routh import hurwitz_exact

__all__ = ["segment_is_stable", "segment_is_stable_exact", "bialas_float", "hurwitz_matrices"]

#: Margin by which the float Bialas test must be clear to be trusted.
BIALAS_TOL = 1e-7


def _pad(a: list, b: list) -> tuple[list, list]:
    n = max(len(a), len(b))
    return a + [Fraction(0)] * (n - len(a)), b + [Fraction(0)] * (n - len(b))


def segment_is_stable_exact(p0: list[Fraction], p1: list[Fraction]) -> bool:
    """Exact segment test on rational coefficients (lowest power first)."""
    p0, p1 = _pad(list(p0), list(p1))
    if not (hurwitz_exact(p0) and hurwitz_exact(p1)):
        return False
    m = max(i for i, (a, b) in enumerate(zip(p0, p1)) if a != 0 or b != 0)
    if p0[m] != 0 and p1[m] != 0:
        if (p0[m] > 0) != (p1[m] > 0):
            return False  # the leading coefficient vanishes inside: a root escapes through infinity
        # Both ends Hurwitz of degree m: the segment is iff no candidate point
        # (c_0, c_m or Delta_(m-1) vanishing) lies strictly inside.
        pair = affine_family(p0, [b - a for a, b in zip(p0, p1)])
        return not any(rr.has_root_in_unit(f) for f in pair.raw_factors)
    # A lower-degree end: fall back to the general one-parameter set.
    pieces = stable_pieces([affine_family(p0, [b - a for a, b in zip(p0, p1)])], None, None)
    for piece in pieces:
        lo_ok = piece.lo is None or rr.compare(piece.lo.root, 0) < 0 or (
            piece.lo_closed and rr.compare(piece.lo.root, 0) == 0)
        hi_ok = piece.hi is None or rr.compare(piece.hi.root, 1) > 0 or (
            piece.hi_closed and rr.compare(piece.hi.root, 1) == 0)
        if lo_ok and hi_ok:
            return True
    return False


def segment_is_stable(p0, p1) -> bool:
    """Whether every polynomial on the segment ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, is Hurwitz.

    Exact (floats are taken as the rationals they represent): Bialas'
    criterion in the form ``det H(p_l) != 0`` on ``(0, 1)``, with ``p0, p1``
    Hurwitz, decided by exact root isolation.  When the two ends have
    different degrees the members are tested as in :func:`parameter_range`.

    Parameters
    ----------
    p0, p1 : sequence of number
        Coefficients, lowest power first (lengths may differ).

    Examples
    --------
    Both ends are Hurwitz but the midpoint ``s^2 + 1`` is not:

    >>> segment_is_stable([1, 2, 1], [1, -2, 1])
    False
    >>> segment_is_stable([1, 2, 1], [2, 3, 1])
    True
    """
    return segment_is_stable_exact(exact_coefficients("p0", p0), exact_coefficients("p1", p1))


def hurwitz_matrices(C: np.ndarray) -> np.ndarray:
    """Hurwitz matrices of a batch of coefficient rows (lowest power first)."""
    m = C.shape[1] - 1
    i = np.arange(m)[:, None]
    j = np.arange(m)[None, :]
    idx = m - 2 * (j + 1) + (i + 1)
    valid = (idx >= 0) & (idx <= m)
    return np.where(valid[None], C[:, np.clip(idx, 0, m)], 0.0)


def bialas_float(P0: np.ndarray, P1: np.ndarray):
    """Float Bialas test on rows whose ends are Hurwitz with positive leads.

    Returns ``(stable, confident)``; a verdict is trusted only when the
    Hurwitz matrix is reasonably conditioned and no eigenvalue of
    ``H0^-1 H1`` is within ``max(BIALAS_TOL, 1e4 eps cond(H0))`` (relative)
    of the ray ``(-inf, 0]``, or a clearly negative, well separated real
    eigenvalue exists.  Everything else goes to the exact test.
    """
    m = P0.shape[1] - 1
    # Balance both ends with the same exact scaling s -> 2^e s (roots scale, the
    # segment's verdict does not).
    with np.errstate(divide="ignore"):
        e0 = np.frexp(P0[:, 0])[1].astype(float)
        em = np.frexp(P0[:, -1])[1].astype(float)
    shift = np.rint((e0 - em) / m)
    # Extreme scales (a row that overflows or underflows to 0) give infs and NaNs: not finite, so the
    # rows are left to the exact test below.
    with np.errstate(all="ignore"):
        powers = np.ldexp(1.0, (shift[:, None] * np.arange(m + 1)[None, :]).astype(int))
        Q0, Q1 = P0 * powers, P1 * powers
        Q0 /= np.max(np.abs(Q0), axis=1, keepdims=True)
        Q1 /= np.max(np.abs(Q1), axis=1, keepdims=True)
    H0 = hurwitz_matrices(Q0)
    H1 = hurwitz_matrices(Q1)
    try:
        with np.errstate(all="ignore"):
            cond = np.linalg.cond(H0)
            singular = ~np.isfinite(cond) | (cond > 1e15)
            H0 = np.where(singular[:, None, None], np.eye(m)[None], H0)  # decided exactly below
            M = np.linalg.solve(H0, H1)
            mu = np.linalg.eigvals(M)
    except np.linalg.LinAlgError:  # extreme scales (an SVD or QR that does not converge): the exact test decides
        undecided = np.zeros(len(P0), dtype=bool)
        return undecided, undecided
    finite = np.all(np.isfinite(mu), axis=1) & ~singular
    mu = np.where(finite[:, None], mu, 0.0)
    # Relative to the spectral radius (at least 1: M = I + H0^-1 (H1 - H0) has
    # eigenvalues near 1), not to ||M||, which non-normality inflates.
    scale = np.maximum(np.abs(mu).max(axis=1), 1.0)[:, None]
    # The error of the computed M grows with cond(H0): ask for a margin well above it.
    tol = np.maximum(BIALAS_TOL, 1e4 * np.finfo(float).eps * np.where(finite, cond, 1.0))[:, None] * scale
    dist = np.where(mu.real <= 0, np.abs(mu.imag), np.abs(mu))
    near = dist <= tol
    gaps = np.abs(mu[:, :, None] - mu[:, None, :]) + np.where(np.eye(m, dtype=bool), np.inf, 0.0)[None]
    simple = gaps.min(axis=2) > 1e3 * tol
    clearly_negative = (mu.imag == 0) & (mu.real < -tol) & simple
    well = finite & (cond < 1e11)
    stable = well & ~near.any(axis=1)
    unstable = well & clearly_negative.any(axis=1)
    return stable, stable | unstable


