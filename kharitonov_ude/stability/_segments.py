"""Exact and float tests of segments of polynomials ``(1 - l) p0 + l p1``, ``0 <= l <= 1``.

Bialas' criterion (1985): with ``p0, p1`` Hurwitz of the same degree and
same-sign leading coefficients, every member is Hurwitz iff ``H(p0)^-1 H(p1)``
has no real eigenvalue in ``(-inf, 0]``, equivalently iff
``det H(p_l) = c_0(l) Delta_(m-1)(l)`` has no root in ``(0, 1)`` (the exact form
used here, by root isolation).  Every edge, Kharitonov segment and GKT
extremal segment of the package is decided by these two functions.

:func:`point_verdicts` and :func:`segment_verdicts` are the one float-then-exact
decision of the package for batches of exact points and segments (Hurwitz, or
Schur through the bilinear map): the float Routh / Bialas test decides where it
is sure, the exact test everywhere else.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..exact import _realroots as rr
from ..exact._poly import bilinear_image, pad, to_floats, trim
from ._oneparam import affine_family, exact_coefficients, stable_pieces
from ._routh import hurwitz_exact, hurwitz_float_verdicts

__all__ = [
    "segment_is_stable",
    "segment_is_stable_exact",
    "bialas_float",
    "hurwitz_matrices",
    "point_verdicts",
    "segment_verdicts",
]

#: Margin by which the float Bialas test must be clear to be trusted.
BIALAS_TOL = 1e-7


def segment_is_stable_exact(p0: list[Fraction], p1: list[Fraction]) -> bool:
    """Exact segment test on rational coefficients (lowest power first).

    Examples
    --------
    >>> segment_is_stable_exact([Fraction(1), Fraction(2), Fraction(1)], [Fraction(2), Fraction(3), Fraction(1)])
    True
    """
    n = max(len(p0), len(p1))
    p0, p1 = pad(list(p0), n), pad(list(p1), n)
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
    """Hurwitz matrices of a batch of coefficient rows (lowest power first).

    Examples
    --------
    ``s^3 + 2 s^2 + 3 s + 4``: ``H = [[a2, a0, 0], [a3, a1, 0], [0, a2, a0]]``:

    >>> hurwitz_matrices(np.array([[4.0, 3.0, 2.0, 1.0]]))[0].tolist()
    [[2.0, 4.0, 0.0], [1.0, 3.0, 0.0], [0.0, 2.0, 4.0]]
    """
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

    Examples
    --------
    ``(s + 1)(s + 2)(s + 3)`` to ``(s + 1)^3``: ``a2 a1 - a3 a0 = 60 - 76 l + 24 l^2 > 0`` on ``[0, 1]``:

    >>> stable, sure = bialas_float(np.array([[6.0, 11.0, 6.0, 1.0]]), np.array([[1.0, 3.0, 3.0, 1.0]]))
    >>> stable.tolist(), sure.tolist()
    ([True], [True])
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




def _float_rows(polys, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Float rows (padded to length ``m``, overflow to inf) and which rows are finite."""
    rows = np.array([to_floats(p) + (0.0,) * (m - len(p)) for p in polys], dtype=float).reshape(len(polys), m)
    with np.errstate(all="ignore"):
        finite = np.all(np.isfinite(rows), axis=1)
    return rows, finite


def _schur_images(polys) -> list:
    """The bilinear images, each of its own nominal degree; ``None`` where the degree drops (a root at -1)."""
    out = []
    for p in polys:
        p = trim(tuple(p))
        g = bilinear_image(p) if p else ()
        out.append(g if g and g[-1] != 0 else None)
    return out


def point_verdicts(polys, discrete: bool = False, floats=None) -> np.ndarray:
    """Exact Hurwitz (``discrete``: Schur) verdicts of exact polynomials, float test first.

    The float Routh test (:func:`hurwitz_float_verdicts`) decides where it is
    sure; every row it leaves in doubt (near the boundary, overflowing to inf)
    is decided exactly (:func:`hurwitz_exact`), so the answers are exact for the
    rationals given.  A polynomial is Schur when the bilinear image of its own
    degree (:func:`~kharitonov_ude.exact._poly.bilinear_image`) is Hurwitz of
    that degree.

    Parameters
    ----------
    polys : sequence of sequence of Fraction, int or float
        Coefficients, lowest power first (lengths may differ); floats are
        the rationals they represent.
    discrete : bool
        Roots in the open unit disc instead of the open left half plane.
    floats : (ndarray, ndarray of bool), optional
        The caller's own float rows ``(N, m + 1)`` (each any positive
        multiple of its polynomial, e.g. scaled to avoid overflow) and which
        rows are faithful (converted without overflow or underflow); the
        exact polynomials are then read only where the float test is in
        doubt.  Hurwitz only.

    Examples
    --------
    >>> point_verdicts([(6, 11, 6, 1), (1, 1, 1, 1), (1, 2, 1)]).tolist()  # (s+1)(s^2+1) is on the boundary
    [True, False, True]
    >>> from fractions import Fraction
    >>> point_verdicts([(Fraction(1, 4), 0, 1), (1, 0, 1)], discrete=True).tolist()
    [True, False]
    """
    polys = list(polys)
    if not polys:
        return np.zeros(0, dtype=bool)
    if floats is not None:
        rows, finite = floats
        rows = np.asarray(rows, dtype=float)
        with np.errstate(all="ignore"):
            finite = np.asarray(finite, dtype=bool) & np.all(np.isfinite(rows), axis=1)
            verdict, confident = hurwitz_float_verdicts(np.where(finite[:, None], rows, 1.0))
        confident &= finite
        for i in np.flatnonzero(~confident):
            verdict[i] = hurwitz_exact(list(polys[i]))
        return verdict
    if discrete:
        images = _schur_images(polys)
        out = np.zeros(len(polys), dtype=bool)
        idx = [i for i, g in enumerate(images) if g is not None]
        if idx:
            out[idx] = point_verdicts([images[i] for i in idx])
        return out
    rows, finite = _float_rows(polys, max(len(p) for p in polys))
    with np.errstate(all="ignore"):
        verdict, confident = hurwitz_float_verdicts(np.where(finite[:, None], rows, 1.0))
    confident &= finite
    for i in np.flatnonzero(~confident):
        verdict[i] = hurwitz_exact(list(polys[i]))
    return verdict


def segment_verdicts(pairs, discrete: bool = False, ends_stable: bool = False, floats=None) -> np.ndarray:
    """Exact verdicts of segments ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, float test first.

    Every member must be Hurwitz (``discrete``: Schur).  The float Bialas test
    (:func:`bialas_float`) decides the pairs of one full degree where it is
    sure; the rest go to :func:`segment_is_stable_exact`.  For Schur both ends
    are mapped by the bilinear map of their common nominal degree (linear, so
    the segment stays a segment); a sign change of its leading coefficient
    ``(-1)^n p_l(-1)`` along the segment puts a root at ``z = -1``.

    Parameters
    ----------
    pairs : sequence of (p0, p1)
        Coefficients, lowest power first: Fractions, ints, or floats (the
        rationals they represent).
    discrete : bool
        Roots in the open unit disc instead of the open left half plane.
    ends_stable : bool
        The caller has checked that both ends are stable (skips that test).
    floats : (ndarray, ndarray, ndarray of bool), optional
        The caller's own float rows of the starts and the ends (one positive
        scaling per pair: the same for both ends) and which pairs are
        faithful; implies ``ends_stable``.  Hurwitz only.

    Examples
    --------
    Both ends are Hurwitz, the midpoint ``s^2 + 1`` is not:

    >>> segment_verdicts([((1, 2, 1), (1, -2, 1)), ((1, 2, 1), (2, 3, 1))]).tolist()
    [False, True]
    >>> segment_verdicts([((Fraction(1, 4), 0, 1), (Fraction(-1, 4), 0, 1))], discrete=True).tolist()
    [True]
    """
    pairs = [(tuple(a), tuple(b)) for a, b in pairs]
    out = np.zeros(len(pairs), dtype=bool)
    if not pairs:
        return out
    if floats is not None:
        P0, P1, ok = (np.asarray(x) for x in floats)
        sure = np.zeros(len(pairs), dtype=bool)
        if P0.shape[1] >= 2:
            with np.errstate(all="ignore"):
                ok = ok.astype(bool) & np.all(np.isfinite(P0), axis=1) & np.all(np.isfinite(P1), axis=1)
                sign = np.sign(P0[:, -1:])
                stable, confident = bialas_float(np.where(ok[:, None], P0 * sign, 1.0),
                                                 np.where(ok[:, None], P1 * sign, 1.0))
            sure = confident & ok & (P0[:, -1] != 0) & (P1[:, -1] != 0)
            out[sure] = stable[sure]
        for i in np.flatnonzero(~sure):
            out[i] = segment_is_stable_exact(list(pairs[i][0]), list(pairs[i][1]))
        return out
    if discrete:
        mapped, idx = [], []
        for i, (a, b) in enumerate(pairs):
            a, b = trim(a), trim(b)
            n = max(len(a), len(b)) - 1
            if n < 0:
                continue
            g0, g1 = bilinear_image(a, n), bilinear_image(b, n)
            if g0[-1] != 0 and g1[-1] != 0 and (g0[-1] > 0) == (g1[-1] > 0):
                mapped.append((g0, g1))
                idx.append(i)
        if idx:
            out[idx] = segment_verdicts(mapped, ends_stable=ends_stable)
        return out
    if not ends_stable:
        ends = point_verdicts([p for pair in pairs for p in pair])
        keep = [i for i in range(len(pairs)) if ends[2 * i] and ends[2 * i + 1]]
        if len(keep) < len(pairs):
            if keep:
                out[keep] = segment_verdicts([pairs[i] for i in keep], ends_stable=True)
            return out
    m = max(max(len(a), len(b)) for a, b in pairs)
    idx = [i for i, (a, b) in enumerate(pairs) if len(a) == len(b) == m and a[-1] != 0 and b[-1] != 0]
    sure = np.zeros(len(pairs), dtype=bool)
    if idx and m >= 2:
        P0, f0 = _float_rows([pairs[i][0] for i in idx], m)
        P1, f1 = _float_rows([pairs[i][1] for i in idx], m)
        finite = f0 & f1
        sign = np.sign(P0[:, -1:])
        with np.errstate(all="ignore"):
            stable, confident = bialas_float(np.where(finite[:, None], P0 * sign, 1.0),
                                             np.where(finite[:, None], P1 * sign, 1.0))
        for k, i in enumerate(idx):
            if confident[k] and finite[k]:
                out[i], sure[i] = stable[k], True
    for i in np.flatnonzero(~sure):
        out[i] = segment_is_stable_exact(list(pairs[i][0]), list(pairs[i][1]))
    return out
