"""Exact root regions: integer polynomial helpers, the Taylor shift and exact polynomials from input.

The shift is shared with the decay rate of analysis/_margins.py.  See :mod:`kharitonov_ude.stability._regions`.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from ..exact import _exactpoly as xp
from ..exact import _poly as kp
from ..exact import _realroots as rr
from ._oneparam import exact_coefficients, exact_number


# ----------------------------------------------------------------------------
# integer helpers
# ----------------------------------------------------------------------------


#: The kernel's lcm of denominators (this module's name kept: _region_polytope imports it).
lcm_denominator = kp.denominator_lcm


def trim(p) -> list:
    """``p`` without trailing zeros, always as a new list (the kernel's :func:`trim` keeps the type)."""
    return kp.trim(list(p))


#: The kernel's product; every caller passes non-empty integer polynomials and only iterates the result.
int_multiply = kp.poly_mul


def eval_int(p: list[int], x: Fraction) -> Fraction:
    """``p(x)`` by the kernel's Horner rule, always a Fraction (also for ``()`` or an int ``x``)."""
    return Fraction(kp.poly_eval(p, x))


def _no_root_in(q: list[int], lo: Fraction, hi: Fraction) -> bool:
    """True only if ``q`` certainly has no root in ``[lo, hi]`` (``lo < hi``):
    no sign variation in ``(1 + t)^d q((lo + hi t) / (1 + t))`` (Descartes)."""
    if rr.sign_at(q, lo) == 0 or rr.sign_at(q, hi) == 0:
        return False
    den = kp.denominator_lcm((lo, hi))
    A, B = int(lo * den), int(hi * den)
    d = len(q) - 1
    total = [0] * (d + 1)
    lin = [1]  # (A + B t)^i
    ones = [[1]]  # (1 + t)^j for j = 0..d
    for _ in range(d):
        ones.append(int_multiply(ones[-1], [1, 1]))
    for i, c in enumerate(q):
        if c:
            term = int_multiply(lin, ones[d - i])
            w = c * den ** (d - i)
            for k, t in enumerate(term):
                total[k] += w * t
        lin = int_multiply(lin, [A, B])
    return xp.sign_variations(total) == 0


def sign_at_root(q: list[int], root: rr.RealRoot) -> int:
    """Exact sign of the integer polynomial ``q`` at the real algebraic number ``root``
    (refines the root's interval)."""
    if root.lo == root.hi:
        return rr.sign_at(q, root.lo)
    g = rr.gcd_int(root.poly, q)
    if len(g) > 1 and rr.sign_at(g, root.lo) * rr.sign_at(g, root.hi) < 0:
        return 0  # g divides the square-free poly: its root in (lo, hi) is ours
    while True:
        if root.lo == root.hi:
            return rr.sign_at(q, root.lo)
        if _no_root_in(q, root.lo, root.hi):
            return rr.sign_at(q, root.lo)
        root.bisect()


def dyadic_near(x, resolution: float) -> Fraction:
    """A dyadic rational within ``resolution`` of ``x``, with few bits (the exact
    arithmetic of the tests stays small)."""
    k = max(0, 1 - math.floor(math.log2(resolution)))
    return Fraction(round(Fraction(x) * 2**k), 2**k)


def float_rows(rows: list[list[int]]):
    """Each integer row divided by a power of two so that its largest entry is
    about 1, correctly rounded (a positive factor per row changes no region
    verdict); and whether every non-zero entry stayed a normal float."""
    m = len(rows[0]) if rows else 0
    out = np.empty((len(rows), m))
    lossless = np.ones(len(rows), dtype=bool)
    tiny = 2.0**-1000
    for r, row in enumerate(rows):
        d = 1 << max(abs(c) for c in row).bit_length()
        vals = [c / d for c in row]
        out[r] = vals
        if any(c and abs(v) < tiny for c, v in zip(row, vals)):
            lossless[r] = False
    return out, lossless


# ----------------------------------------------------------------------------
# the Taylor shift (shared with the decay rate of analysis/_margins.py)
# ----------------------------------------------------------------------------


def int_shift(P: list[int], alpha: Fraction) -> list[int]:
    """Integer coefficients of ``c p(s - alpha)`` in the variable ``x = d s``.

    ``alpha = a / d`` (lowest terms), ``c = d^m > 0``: ``R(x) = P'(x - a)`` with
    ``P'_i = P_i d^(m - i)``.  ``R`` is Hurwitz iff ``p(s - alpha)`` is (the roots
    only scale by ``d``), and the map is linear, so segments stay segments.
    For a dyadic ``alpha = a / 2^k`` the ``P'_i`` are shifts ``P_i << k (m - i)``.

    Examples
    --------
    ``(s + 1)^2`` shifted by ``alpha = 1/2`` is ``(s + 1/2)^2``; in ``x = 2 s``
    that is ``(x + 1)^2``:

    >>> int_shift([1, 2, 1], Fraction(1, 2))
    [1, 2, 1]
    """
    a, den = alpha.numerator, alpha.denominator
    m = len(P) - 1
    if den & (den - 1) == 0:
        k = den.bit_length() - 1
        R = [c << (k * (m - i)) for i, c in enumerate(P)]
    else:
        R = [c * den ** (m - i) for i, c in enumerate(P)]
    shift = -a
    for i in range(m):
        for j in range(m - 1, i - 1, -1):
            R[j] += shift * R[j + 1]
    return R


def rows_to_float(rows: list[list[int]], k: int):
    """Correctly rounded floats of the coefficients of ``p(s - alpha)`` (up to
    a positive factor) from the rows of :func:`int_shift` with
    ``alpha = a / 2^k``: ``R_i / 2^(k (m - i))`` (int true division rounds
    once), all rows scaled by one common power of two; and whether each row
    converted without underflow.

    Examples
    --------
    >>> S, ok = rows_to_float([int_shift([1, 2, 1], Fraction(1, 2))], 1)
    >>> (S[0] / S[0, -1]).tolist(), ok.tolist()
    ([0.25, 1.0, 1.0], [True])
    """
    m = len(rows[0]) - 1
    top = max(max(abs(c).bit_length() - k * (m - i) for i, c in enumerate(r)) for r in rows)
    out = np.empty((len(rows), m + 1))
    for r, row in enumerate(rows):
        for i, c in enumerate(row):
            e = k * (m - i) + top  # scale the largest to about 1: no overflow
            out[r, i] = c / (1 << e) if e >= 0 else float(c << -e)
    exact_zero = np.array([[c == 0 for c in row] for row in rows])
    lossless = ~np.any((out == 0) & ~exact_zero, axis=1)
    return out, lossless


def shift_polynomial(p, alpha) -> list[Fraction]:
    """The exact coefficients of ``q(s) = p(s - alpha)`` (lowest power first).

    ``p`` has all roots in ``Re s < -alpha`` iff ``q`` is Hurwitz;
    ``q_k = sum_(i >= k) C(i, k) (-alpha)^(i - k) p_i``.

    Examples
    --------
    ``(s + 1)^3`` shifted by ``1/2`` is ``(s + 1/2)^3`` (math note, section 3.1):

    >>> [str(c) for c in shift_polynomial([1, 3, 3, 1], Fraction(1, 2))]
    ['1/8', '3/4', '3/2', '1']
    """
    q = exact_coefficients("p", p)
    return list(kp.poly_shift(q, -exact_number("alpha", alpha)))


# ----------------------------------------------------------------------------
# exact polynomials from user input
# ----------------------------------------------------------------------------


def exact_polynomial(field: str, p) -> list[Fraction]:
    q = trim(exact_coefficients(field, p))
    if not q:
        raise SpecError(field, "the zero polynomial has no roots to locate")
    return q


def pair_ints(p0, p1):
    """Both ends as integers with one common positive factor (so ``l`` keeps its
    meaning), padded to the nominal degree; ``None`` when a member has a root at
    infinity (an end's leading coefficient zero, or of the other sign)."""
    a, b = exact_polynomial("p0", p0), exact_polynomial("p1", p1)
    n = max(len(a), len(b)) - 1
    a += [Fraction(0)] * (n + 1 - len(a))
    b += [Fraction(0)] * (n + 1 - len(b))
    if a[n] == 0 or b[n] == 0 or (a[n] > 0) != (b[n] > 0):
        return None
    den = lcm_denominator(a + b)
    sign = 1 if a[n] > 0 else -1
    return [int(x * den) * sign for x in a], [int(x * den) * sign for x in b]


def integer_coefficients(p: list[Fraction]) -> list[int]:
    den = lcm_denominator(p)
    sign = 1 if p[-1] > 0 else -1
    return [int(x * den) * sign for x in p]
