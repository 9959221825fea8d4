"""Integer polynomials in two variables ``k`` and ``l``, exactly, by evaluation and interpolation.

A bivariate polynomial is a list over the powers of ``l`` (lowest first) of
integer polynomials in ``k`` (lists of ``int``, lowest first):
``P[i][j]`` multiplies ``l^i k^j``.  Everything stays in integers: Hurwitz
determinants, resultants and subresultant coefficients in ``l`` are
determinants whose entries are polynomials in ``k``, so they are computed as
integer (Bareiss) determinants at ``k = 0, 1, ..., d`` and interpolated, with
``d`` a proven bound on their degree in ``k``.  The engine behind the exact
parameter sets of segment families (:mod:`kharitonov_ude.stability._segment_range`).
"""

from __future__ import annotations

import math
from fractions import Fraction

from . import _exactpoly as xp
from . import _poly as kp
from . import _realroots as rr

__all__ = [
    "trim",
    "interpolate_grid",
    "interpolate_range",
    "at_k",
    "at_l01",
    "derivative_l",
    "degree_k",
    "total_degree",
    "primitive_k",
    "resultant_l",
    "subresultant_l",
    "squarefree_l",
    "unit_transform_l",
]


# ----------------------------------------------------------------------------
# integer polynomials in k
# ----------------------------------------------------------------------------


def _trim1(p) -> list[int]:
    return kp.trim(list(p))


def _add(a: list[int], b: list[int]) -> list[int]:
    return kp.trim(list(kp.poly_add(a, b)))


def _sub(a: list[int], b: list[int]) -> list[int]:
    return kp.trim(list(kp.poly_sub(a, b)))


def _mul(a: list[int], b: list[int]) -> list[int]:
    return list(kp.poly_mul(a, b))


def _divexact(a: list[int], b: list[int]) -> list[int]:
    """``a / b`` for integer polynomials when ``b`` divides ``a`` in ``Z[k]`` (``b`` primitive)."""
    q, r = xp.divmod_poly([Fraction(c) for c in a], [Fraction(c) for c in b])
    if any(r) or any(c.denominator != 1 for c in q):  # pragma: no cover - callers divide by a content
        raise ArithmeticError("inexact polynomial division")
    return _trim1([int(c) for c in q])


def _eval(p: list[int], x: int) -> int:
    return kp.poly_eval(p, x)


# ----------------------------------------------------------------------------
# bivariate polynomials
# ----------------------------------------------------------------------------


def trim(P) -> list[list[int]]:
    """Drop zero coefficients: trailing zeros in ``k`` and zero top powers of ``l``."""
    out = [_trim1([int(c) for c in row]) for row in P]
    while out and not out[-1]:
        out.pop()
    return out


def interpolate_grid(values: list[list[int]]) -> list[list[int]]:
    """The polynomial with ``P(k=i, l=j) = values[i][j]`` of degree ``< len(values)``
    in ``k`` and ``< len(values[0])`` in ``l`` (integer coefficients expected).

    Examples
    --------
    ``P = 1 + k l``:

    >>> interpolate_grid([[1, 1, 1], [1, 2, 3]])
    [[1], [0, 1]]
    """
    nl = len(values[0])
    # in l for every k, then in k for every power of l (each an integer polynomial)
    rows = [interpolate_range(list(v)) for v in values]
    return trim([interpolate_range([r[i] for r in rows]) for i in range(nl)])


def interpolate_range(ys: list[int]) -> list[int]:
    """The integer polynomial of degree ``< len(ys)`` with ``p(x) = ys[x]`` at ``x = 0, 1, ...``
    (Newton's forward differences over falling factorials, in integers).

    Raises ``ArithmeticError`` if that polynomial does not have integer coefficients.

    Examples
    --------
    >>> interpolate_range([1, 2, 5, 10])   # 1 + x^2
    [1, 0, 1, 0]
    """
    total, fact = rr.interpolate_range_scaled(ys)
    out = []
    for c in total:
        q, r = divmod(c, fact)
        if r:
            raise ArithmeticError("interpolated a non-integer polynomial")  # pragma: no cover - integer inputs
        out.append(q)
    return out


def at_k(P: list[list[int]], k: int) -> list[int]:
    """The polynomial in ``l`` at the integer ``k`` (all powers of ``l`` kept: formal degree)."""
    return [_eval(row, k) for row in P]


def at_l01(P: list[list[int]]) -> tuple[list[int], list[int]]:
    """``P(k, 0)`` and ``P(k, 1)`` as polynomials in ``k``."""
    zero = P[0] if P else []
    one: list[int] = []
    for row in P:
        one = _add(one, row)
    return _trim1(zero), one


def derivative_l(P: list[list[int]]) -> list[list[int]]:
    """``dP / dl``."""
    return trim([[i * c for c in row] for i, row in enumerate(P)][1:])


def degree_k(P: list[list[int]]) -> int:
    """The degree in ``k`` (-1 for the zero polynomial)."""
    return max((len(row) - 1 for row in P), default=-1)


def total_degree(P: list[list[int]]) -> int:
    """The total degree in ``(k, l)`` (-1 for the zero polynomial)."""
    return max((i + len(row) - 1 for i, row in enumerate(P) if row), default=-1)


def primitive_k(P: list[list[int]]) -> list[list[int]]:
    """``P`` divided by its content in ``k`` (the gcd of its coefficients in ``l``), top coefficient positive."""
    P = trim(P)
    if not P:
        return P
    g: list[int] = []
    for row in P:
        if row:
            g = list(row) if not g else rr.gcd_int(g, row)
            if len(g) == 1:
                break
    if len(g) > 1:
        P = [_divexact(row, g) if row else [] for row in P]
    c = kp.integer_content([x for row in P for x in row])
    sign = -1 if P[-1][-1] < 0 else 1
    return [[sign * x // c for x in row] for row in P]


def _sylvester_block(f: list[int], g: list[int], j: int) -> list[list[int]]:
    """Rows ``l^(n'-j-1-a) f`` and ``l^(n-j-1-a) g`` of the ``j``-th subresultant,
    as coefficient rows over the powers ``n + n' - j - 1`` down to ``0``."""
    n, n2 = len(f) - 1, len(g) - 1
    width = n + n2 - j
    rows = []
    for count, p in ((n2 - j, f), (n - j, g)):
        for a in range(count):
            shift = count - 1 - a  # the row is l^shift p
            row = [0] * width
            for i, c in enumerate(p):
                row[width - 1 - (i + shift)] = c
            rows.append(row)
    return rows


def _subres_coefficients_at(f: list[int], g: list[int], j: int) -> list[int]:
    """The coefficients ``s_(j,0), ..., s_(j,j)`` of the ``j``-th subresultant of
    two integer polynomials of formal degrees ``len - 1`` (determinants)."""
    rows = _sylvester_block(f, g, j)
    size = len(rows)
    width = len(rows[0]) if rows else 0
    lead_cols = list(range(size - 1))  # the powers n + n' - j - 1 down to j + 1
    out = []
    for i in range(j + 1):
        col = width - 1 - i
        out.append(rr.bareiss_det([[r[c] for c in lead_cols] + [r[col]] for r in rows]))
    return out


def subresultant_l(F: list[list[int]], G: list[list[int]], j: int) -> list[list[int]]:
    """Coefficients ``s_(j,0..j)(k)`` of the ``j``-th subresultant in ``l`` of ``F`` and ``G``
    (formal degrees: their degrees in ``l``), as polynomials in ``k``.

    ``j = 0`` is the resultant.  A determinant of order ``n + n' - 2j`` whose
    rows have entries of degree at most ``deg_k F`` (``n' - j`` rows) and
    ``deg_k G`` (``n - j`` rows) has degree at most their sum.  For the
    resultant the weighted (Bezout) bound ``n' d_F + n d_G - n n'`` with total
    degrees ``d_F, d_G`` is used when smaller.

    Examples
    --------
    ``Res_l(l^2 - k, 2 l) = 4 k`` (up to sign):

    >>> subresultant_l([[0, -1], [], [1]], [[], [2]], 0)
    [[0, -4]]
    """
    F, G = trim(F), trim(G)
    n, n2 = len(F) - 1, len(G) - 1
    if n < 0 or n2 < 0 or not 0 <= j <= min(n, n2) or (j == n == n2):
        raise ValueError("subresultant index out of range")
    bound = (n2 - j) * max(degree_k(F), 0) + (n - j) * max(degree_k(G), 0)
    if j == 0:
        bound = min(bound, max(n2 * total_degree(F) + n * total_degree(G) - n * n2, 0))
    values = [_subres_coefficients_at(at_k(F, k), at_k(G, k), j) for k in range(bound + 1)]
    return [_trim1(interpolate_range([v[i] for v in values])) for i in range(j + 1)]


def resultant_l(F: list[list[int]], G: list[list[int]]) -> list[int]:
    """``Res_l(F, G)`` as an integer polynomial in ``k`` (formal degrees in ``l``).

    Examples
    --------
    >>> resultant_l([[0, -1], [], [1]], [[], [2]])
    [0, -4]
    """
    return subresultant_l(F, G, 0)[0]


def _prem(A: list[list[int]], B: list[list[int]]) -> list[list[int]]:
    """Pseudo-remainder in ``l`` of bivariate ``A`` by ``B`` (``lc(B)^e A = Q B + R``)."""
    A = trim(A)
    lcB = B[-1]
    while A and len(A) >= len(B):
        lead = A[-1]
        shift = len(A) - len(B)
        A = [_mul(c, lcB) for c in A]
        for i, b in enumerate(B):
            A[shift + i] = _sub(A[shift + i], _mul(lead, b))
        A = trim(A)
    return A


def _pquo(A: list[list[int]], B: list[list[int]]) -> list[list[int]]:
    """Pseudo-quotient ``Q`` (``lc(B)^e A = Q B`` when ``B`` divides ``A`` in ``Q(k)[l]``)."""
    A = trim(A)
    lcB = B[-1]
    Q: list[list[int]] = [[] for _ in range(max(len(A) - len(B) + 1, 0))]
    while A and len(A) >= len(B):
        lead = A[-1]
        shift = len(A) - len(B)
        A = [_mul(c, lcB) for c in A]
        Q = [_mul(c, lcB) for c in Q]
        Q[shift] = _add(Q[shift], lead)
        for i, b in enumerate(B):
            A[shift + i] = _sub(A[shift + i], _mul(lead, b))
        A = trim(A)
    if A:  # pragma: no cover - callers pass divisors
        raise ArithmeticError("inexact bivariate division")
    return trim(Q)


def _gcd_l(A: list[list[int]], B: list[list[int]]) -> list[list[int]]:
    """Greatest common divisor in ``Q(k)[l]`` (primitive in ``Z[k][l]``), by the primitive PRS."""
    a, b = primitive_k(A), primitive_k(B)
    if len(a) < len(b):
        a, b = b, a
    while len(b) > 1:
        r = _prem(a, b)
        if not r:
            return b
        a, b = b, primitive_k(r)
    return [[1]]


def squarefree_l(P: list[list[int]]) -> tuple[list[list[int]], list[int]]:
    """The square-free part of ``P`` in ``l`` over ``Q(k)``, primitive in ``Z[k][l]``,
    and its discriminant-type resultant ``Res_l(P, dP/dl)`` (a polynomial in ``k``).

    ``P`` is square-free in ``l`` iff that resultant is not identically zero;
    otherwise ``P / gcd(P, dP/dl)`` is taken (integer pseudo-division).  The
    content in ``k`` is dropped.  For degree ``< 1`` in ``l`` the resultant is ``[]``.

    Examples
    --------
    ``(l - k)^2 (k + 1)`` has the square-free part ``l - k``; ``Res_l(l - k, 1) = 1``:

    >>> squarefree_l([[0, 0, 1, 1], [0, -2, -2], [1, 1]])
    ([[0, -1], [1]], [1])
    """
    P = primitive_k(P)
    if len(P) < 2:
        return P, []
    R = resultant_l(P, derivative_l(P))
    if R:
        return P, R
    D = primitive_k(_pquo(P, _gcd_l(P, derivative_l(P))))
    return D, (resultant_l(D, derivative_l(D)) if len(D) >= 2 else [])


def unit_transform_l(P: list[list[int]], a: Fraction, w: Fraction) -> list[list[int]]:
    """Coefficients (polynomials in ``k``, times a positive constant) of
    ``(x + 1)^n P(k, a + w / (x + 1))``, ``n = deg_l P``: their sign variations
    at a fixed ``k`` bound the roots ``l`` of ``P(k, .)`` in ``(a, a + w)``
    (Descartes' rule; exact when 0 or 1).

    Examples
    --------
    ``P = l - k``: one variation for ``k`` in ``(0, 1)``:

    >>> unit_transform_l([[0, -1], [1]], Fraction(0), Fraction(1))
    [[1, -1], [0, -1]]
    """
    n = len(P) - 1
    # Q(y) = P(a + w y) with rational coefficients in k ...
    Q: list[list] = [[] for _ in range(n + 1)]
    # binomial expansion (a + w y)^i = sum_t C(i, t) a^(i-t) w^t y^t
    for i, row in enumerate(P):
        for t in range(i + 1):
            c = math.comb(i, t) * a ** (i - t) * w**t
            if c:
                Q[t] = _addf(Q[t], [c * x for x in row])
    # ... reversed (y -> 1/y, times y^n) and shifted by 1 (y -> x + 1), Taylor shift in integers
    den = kp.denominator_lcm(c for row in Q for c in row)
    T = [[int(c * den) for c in row] for row in reversed(Q)]
    for i in range(n):
        for j in range(n - 1, i - 1, -1):
            T[j] = _add(T[j], T[j + 1])
    return [_trim1(row) for row in T]


def _addf(a: list, b: list) -> list:
    return list(kp.poly_add(a, b))
