"""Gain margins of a fixed loop without the resultants of every segment: float screening, exact
certificates over whole gain ranges.

The gain margins are the ends of the piece around ``k = 1`` of the set of ``k > 0`` where every GKT
segment ``p(s; k, l) = B(s) + k A(s) + l (dB(s) + k dA(s))``, ``0 <= l <= 1``, of ``Dc Dp + k Nc Np`` is
Hurwitz.  That piece is the intersection of the elements' own pieces around 1 (the elements: the
vertex polynomials and the segments), so its upper end is the smallest of their upper ends and its
lower end the largest of their lower ends: only the elements that set them need exact one-parameter
ranges; every other one only needs a proof that it stays Hurwitz a little beyond
(``_worstcase_gain._limiting_gain_piece`` runs the loop).

**Certificate (exact, no resultant).**  Let ``X`` be a connected set of ``(k, l)`` on which ``p`` is
Hurwitz at one point.  If the leading coefficient ``c_m``, the constant coefficient ``c_0`` and the
Hurwitz determinant ``Delta_(m-1)`` of ``p`` (polynomials in ``(k, l)``) have no zero on ``X``, then
``p`` is Hurwitz on all of ``X``: the degree is fixed, so the roots move continuously, and a root that
reaches the imaginary axis is either ``0`` (then ``c_0 = 0``) or one of a pair ``+-jw`` (then
``lambda_i + lambda_j = 0`` and Orlando's formula ``Delta_(m-1) = +- c_m^(m-1) prod_(i<j) (lambda_i +
lambda_j)`` vanishes).  :func:`hurwitz_on_box` proves the three have no zero on ``[a, b] x [0, 1]``: the
range of ``k`` is mapped to ``t`` in ``[0, 1]`` (``k = a + (b - a) t``; ``k = b t`` for a range open at
``k = 0``; ``k = a / t`` for ``[a, inf)``, times ``t^deg``), the power of ``t`` that divides the result is
removed when ``t = 0`` is not part of the range (it has no zero for ``t > 0``), and on the unit square a
polynomial is a convex combination of its Bernstein coefficients: all of one strict sign means no zero.
Where they are not, the square is halved (de Casteljau as Taylor shifts, in integers) up to a budget;
a corner value of the wrong sign or a spent budget means "not proven", never "unstable".  When an end
of the segment (a vertex) sets the margin, ``Delta_(m-1)`` vanishes there and cannot be zero-free on a
box reaching beyond it; but the ends are Hurwitz up to the margin (shown for the vertices first), so
``P_0 = P(k, 0)`` and ``P_1 = P(k, 1)`` keep their sign there, and ``P`` is proven non-zero by one of
``P = (1 - l) P_0 + l P_1 + l (1 - l) E``, ``P = P_0 + l G_0``, ``P = P_1 + (1 - l) G_1`` with the
remainder ``E``, ``G_0`` or ``G_1`` of that sign or zero (on the box, or near the margin on each half in
``l``).  Everything is exact integer arithmetic.

**Screening (floats, only a guide).**  For a member ``l`` that is Hurwitz at ``k = 1``, the first ``k``
above 1 (or below) where it stops being Hurwitz is the nearest real root of ``Delta_(m-1)(., l)``,
``c_0(., l)`` or ``c_m(., l)`` (a Hurwitz polynomial has ``Delta_(m-1) != 0``).  :func:`screen_margins`
computes those roots in floats on a grid of ``l`` (batched companion eigenvalues), an estimate of
each element's margins.  The estimate only chooses which elements get exact ranges.  It cannot make
the answer wrong: every other element must pass the exact certificate on ``[1, r]`` with a rational
``r`` beyond the exact margin so found (and likewise below 1); an element that fails it joins the
exact ones and the margin is recomputed, so the result is the exact margin of the whole family, at
worst after the full computation.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..exact._bivariate import interpolate_grid
from ..exact._realroots import bareiss_det
from ..exact._poly import denominator_lcm

#: Subdivisions of the unit square allowed per polynomial before a certificate gives up.
MAX_BOXES = 256
#: Grid of the segment parameter ``l`` for the float screening.
SCREEN_POINTS = 33


# ----------------------------------------------------------------------------
# the polynomials of a segment family in (k, l), exactly
# ----------------------------------------------------------------------------


def segment_polynomials(start, step) -> list[list[list[int]]]:
    """``c_0``, ``c_m`` and (for ``m >= 2``) ``Delta_(m-1)`` of ``sum_i (start_i(k) + l step_i(k)) s^i`` as
    integer bivariate polynomials ``P[i][j]`` (of ``l^i k^j``), each a positive multiple of the true one.

    ``start[i]`` and ``step[i]`` are the coefficients of ``s^i`` as polynomials in ``k`` (Fractions,
    lowest power first, one length ``K + 1``).

    Examples
    --------
    ``1 + k + (2 + l) s + s^2``: ``c_0 = 1 + k``, ``c_2 = 1``, ``Delta_1 = 2 + l``:

    >>> F = Fraction
    >>> segment_polynomials([[F(1), F(1)], [F(2), F(0)], [F(1), F(0)]], [[F(0), F(0)], [F(1), F(0)], [F(0), F(0)]])
    [[[1, 1]], [[1]], [[2], [1]]]
    """
    den = denominator_lcm(x for row in list(start) + list(step) for x in row)
    A = [[int(x * den) for x in row] for row in start]
    B = [[int(x * den) for x in row] for row in step]
    m = max(i for i in range(len(A)) if any(A[i]) or any(B[i]))
    K = len(A[0]) - 1
    out = [_trim([A[0], B[0]]), _trim([A[m], B[m]])]
    if m >= 2:
        out.append(_delta(A, B, m, K))
    return out


def _trim(P):
    rows = [list(r) for r in P]
    for r in rows:
        while r and r[-1] == 0:
            r.pop()
    while rows and not rows[-1]:
        rows.pop()
    return rows or [[0]]


def _delta(A, B, m: int, K: int) -> list[list[int]]:
    # Delta_(m-1) has degree <= (m - 1) K in k and <= m - 1 in l: a grid of integer (k, l) determines it
    # (the same interpolation as the segment engine's, kept here for the screening and the certificate).
    n = m - 1
    # The determinant is linear in each row of the Hurwitz matrix, whose entries are linear in l and of
    # degree <= K in k: its degree in l is at most the number of rows with an entry that depends on l
    # (a Kharitonov edge moves only the even or only the odd coefficients: about half the rows).
    rows = [[m - 1 + i - 2 * j for j in range(n) if 0 <= m - 1 + i - 2 * j <= m] for i in range(n)]
    in_l = sum(1 for r in rows if any(any(B[x]) for x in r))
    in_k = sum(1 for r in rows if any(any(A[x][1:]) or any(B[x][1:]) for x in r))
    values = []
    for k in range(in_k * K + 1):
        a = [sum(c * k**j for j, c in enumerate(r)) for r in A]
        b = [sum(c * k**j for j, c in enumerate(r)) for r in B]
        row = []
        for l in range(in_l + 1):
            c = [x + l * y for x, y in zip(a, b)]
            H = [[(c[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(n)]
                 for i in range(n)]
            row.append(bareiss_det(H))
        values.append(row)
    return interpolate_grid(values)


# ----------------------------------------------------------------------------
# no zero on a box: Bernstein coefficients in integers
# ----------------------------------------------------------------------------


def _to_unit(P: list[list[int]], lo: Fraction, hi: Fraction | None) -> list[list[int]] | None:
    """``G[p][q]`` (of ``t^p l^q``), a positive multiple of ``P`` with ``k`` mapped to ``t`` in ``[0, 1]``
    (``hi`` None: ``k = lo / t``; ``lo == 0``: ``k = hi t``), the power of ``t`` dividing it removed where
    ``t = 0`` is outside the range (``k = 0`` or ``k = inf``).  None if ``P`` is zero.  Integers only."""
    dk = max(len(r) for r in P) - 1
    dl = len(P) - 1
    cols = [[0] * (dl + 1) for _ in range(dk + 1)]  # cols[p][q]
    an, ad = lo.numerator, lo.denominator
    if hi is None:  # k = lo / t, times (ad t)^dk: k^j -> an^j ad^(dk - j) t^(dk - j)
        for q, row in enumerate(P):
            for j, c in enumerate(row):
                cols[dk - j][q] += c * an**j * ad ** (dk - j)
        open_at_zero = True
    else:  # k = lo + w t, times (ad wd)^dk
        w = hi - lo
        wn, wd = w.numerator, w.denominator
        for q, row in enumerate(P):
            for j, c in enumerate(row):
                if c:
                    for p in range(j + 1):
                        cols[p][q] += (c * math.comb(j, p) * an ** (j - p) * ad ** (dk - j + p)
                                       * wn**p * wd ** (dk - p))
        open_at_zero = lo == 0
    if open_at_zero:
        while cols and all(x == 0 for x in cols[0]):
            cols.pop(0)
    if not cols or not any(any(r) for r in cols):
        return None
    g = 0
    for r in cols:
        for x in r:
            g = math.gcd(g, x)
    return [[x // g for x in r] for r in cols]


def _bernstein(G: list[list[int]]) -> list[list[int]]:
    """Bernstein coefficients of ``G`` on the unit square, each times the positive ``C(n, i) C(d, j)``:
    ``sum_(p <= i) C(n - p, i - p) a_p`` along each axis (integers, same signs)."""
    n, d = len(G) - 1, len(G[0]) - 1
    T = [[sum(math.comb(n - p, i - p) * G[p][q] for p in range(i + 1)) for q in range(d + 1)] for i in range(n + 1)]
    return [[sum(math.comb(d - q, j - q) * T[i][q] for q in range(j + 1)) for j in range(d + 1)] for i in range(n + 1)]


def _halves(G: list[list[int]], axis: int):
    """The polynomial on the two halves of the unit square along ``axis`` (0: ``t``, 1: ``l``), each
    mapped back to the unit square and times ``2^deg`` (integers)."""
    if axis == 1:
        return [_transpose(h) for h in _halves(_transpose(G), 0)]
    n = len(G) - 1
    left = [[c << (n - p) for c in G[p]] for p in range(n + 1)]  # G(t / 2) 2^n
    right = [list(r) for r in left]  # then t -> t + 1: Taylor shift, row-wise in t
    for i in range(n):
        for p in range(n - 1, i - 1, -1):
            right[p] = [x + y for x, y in zip(right[p], right[p + 1])]
    return left, right


def _transpose(G):
    return [list(r) for r in zip(*G)]


def no_zero_on_unit_square(G: list[list[int]], sign: int = 0, strict: bool = True, max_boxes: int = MAX_BOXES) -> bool:
    """Whether ``sign * G > 0`` (``strict``) or ``>= 0`` is proven on ``[0, 1]^2`` for the integer polynomial
    ``G[p][q]`` (of ``t^p l^q``); ``sign = 0``: the sign of ``G(0, 0)`` (a strict zero-free proof).

    Examples
    --------
    >>> no_zero_on_unit_square([[1, -1], [1]])        # 1 - l + t is 0 at (0, 1)
    False
    >>> no_zero_on_unit_square([[3, -4, 2], [0, 2]])   # 3 - 4 l + 2 l^2 + 2 t l >= 1 (after halving)
    True
    >>> no_zero_on_unit_square([[0, 1]], sign=1, strict=False)   # l >= 0
    True
    """
    width = max(len(r) for r in G)
    G = [list(r) + [0] * (width - len(r)) for r in G]
    if sign == 0:
        sign = 1 if G[0][0] > 0 else -1 if G[0][0] < 0 else 0
        if sign == 0:
            return False
    stack = [G]
    boxes = 0
    while stack:
        H = stack.pop()
        boxes += 1
        if boxes > max_boxes:
            return False
        b = _bernstein(H)
        corners = (b[0][0], b[0][-1], b[-1][0], b[-1][-1])  # the values at the corners (positive multiples)
        if any(c * sign < 0 or (strict and c == 0) for c in corners):
            return False  # a zero (or the wrong sign) in the closed square
        if all(x * sign > 0 or (not strict and x == 0) for r in b for x in r):
            continue
        # halve along the axis where the coefficients vary more
        spread_t = max((abs(b[i + 1][j] - b[i][j]) for i in range(len(b) - 1) for j in range(len(b[0]))), default=0)
        spread_l = max((abs(r[j + 1] - r[j]) for r in b for j in range(len(r) - 1)), default=0)
        stack.extend(_halves(H, 0 if spread_t >= spread_l else 1))
    return True


def _forms(P: list[list[int]]) -> list[list[list[int]]]:
    """Three remainders of ``P`` (rows in ``l``) against its ends ``P_0 = P(k, 0)``, ``P_1 = P(k, 1)``:
    ``E`` with ``P = (1 - l) P_0 + l P_1 + l (1 - l) E``, ``G_0 = (P - P_0) / l`` and
    ``G_1 = (P - P_1) / (1 - l)`` (integers; ``[[0]]`` for a zero remainder)."""
    n = len(P) - 1
    width = max(len(r) for r in P)
    rows = [list(r) + [0] * (width - len(r)) for r in P]
    if n < 1:
        return [[[0]], [[0]], [[0]]]
    G0 = rows[1:]
    G1 = [[-sum(rows[i][j] for i in range(q + 1, n + 1)) for j in range(width)] for q in range(n)]
    if n < 2:
        E = [[0]]
    else:
        one = [sum(r[j] for r in rows) for j in range(width)]
        R = [list(r) for r in rows]  # P - (1 - l) P0 - l P1, then / l, then / (1 - l) from the top down
        R[1] = [x + z - y for x, y, z in zip(R[1], one, rows[0])]
        R = R[1:]
        E = [[0] * width for _ in range(len(R) - 1)]
        for i in range(len(R) - 1, 0, -1):  # R_i = E_i - E_(i-1)
            nxt = E[i] if i < len(E) else [0] * width
            E[i - 1] = [a - b for a, b in zip(nxt, R[i])]
    return [E, G0, G1]


def _value(P: list[list[int]], k: Fraction, l: int) -> Fraction:
    return sum((sum(c * k**j for j, c in enumerate(r)) * l**i for i, r in enumerate(P)), Fraction(0))


def _nonnegative(P, lo, hi, sign: int, half: int | None = None) -> bool:
    """``sign * P >= 0`` proven on the k range times ``l`` in ``[0, 1]`` (``half`` 0 or 1: ``[0, 1/2]`` or
    ``[1/2, 1]``); a zero polynomial passes."""
    G = _to_unit(P, lo, hi)
    if G is None:
        return True
    if half is not None:
        width = max(len(r) for r in G)
        G = _halves([list(r) + [0] * (width - len(r)) for r in G], 1)[half]
    return no_zero_on_unit_square(G, sign, strict=False)


def _zero_free(P, lo, hi, half: int | None = None) -> bool:
    G = _to_unit(P, lo, hi)
    if G is None:
        return False
    if half is not None:
        width = max(len(r) for r in G)
        G = _halves([list(r) + [0] * (width - len(r)) for r in G], 1)[half]
    return no_zero_on_unit_square(G)


def _polynomial_proven(P, lo: Fraction, hi: Fraction | None, ends_hurwitz: bool) -> bool:
    """``P`` (one of ``c_0``, ``c_m``, ``Delta_(m-1)``) has no zero on the box, or (``ends_hurwitz``) no zero
    up to where the ends stop being Hurwitz (see :func:`hurwitz_on_box`)."""
    if _zero_free(P, lo, hi):
        return True
    near = Fraction(1)
    if not ends_hurwitz or near not in (lo, hi):
        return False
    if len(P) == 1:
        return True  # P does not depend on l: it is P_0, non-zero while the end is Hurwitz
    sign = 1 if _value(P, near, 0) > 0 else -1  # P_0 and P_1 keep this sign while the ends are Hurwitz
    E, G0, G1 = _forms(P)
    if any(_nonnegative(F, lo, hi, sign) for F in (E, G0, G1)):
        return True  # P = (1 - l) P_0 + l P_1 + l (1 - l) E, P_0 + l G_0, P_1 + (1 - l) G_1
    far = lo if hi == near else hi
    if far is None or far == 0:
        return False
    # split: zero-free on the part near k = 1; near the margin, by halves in l
    mid = near + (far - near) * Fraction(99, 100)
    if not _zero_free(P, *sorted((near, mid))):
        return False
    outer = sorted((mid, far))
    return all(
        _zero_free(P, *outer, half=h) or _nonnegative(E, *outer, sign, half=h) or _nonnegative(G, *outer, sign, half=h)
        for h, G in ((0, G0), (1, G1))
    )


def hurwitz_on_box(polys, lo: Fraction, hi: Fraction | None, *, ends_hurwitz: bool = False) -> bool:
    """Whether ``c_0``, ``c_m`` and ``Delta_(m-1)`` (:func:`segment_polynomials`) are proven non-zero for
    every ``l`` in ``[0, 1]`` and ``k`` in ``[lo, hi]`` (open at ``lo = 0``; ``hi`` None: ``[lo, inf)``).

    With the segment Hurwitz at one such ``(k, l)`` this proves it Hurwitz on the whole box (module
    docstring); ``False`` only means "not proven".  ``ends_hurwitz``: ``k = 1`` is an end of the range
    and the caller knows both ends of the segment (``l = 0, 1``) Hurwitz from ``k = 1`` up to some ``k*``
    beyond or at the range's far end, so ``P_0 = P(k, 0)`` and ``P_1 = P(k, 1)`` keep the sign they have at
    ``k = 1``.  Then ``P`` may pass instead by one of ``P = (1 - l) P_0 + l P_1 + l (1 - l) E``,
    ``P = P_0 + l G_0``, ``P = P_1 + (1 - l) G_1`` with the remainder of that sign or zero (on the box, or
    near the far end on each half in ``l``), and the proof holds for ``k`` short of ``k*``: this is how
    a segment whose end vertex sets the margin is certified.

    Examples
    --------
    ``1 + k + (2 + l) s + s^2`` is Hurwitz for every ``k > -1``:

    >>> F = Fraction
    >>> polys = segment_polynomials([[F(1), F(1)], [F(2), F(0)], [F(1), F(0)]], [[F(0), F(0)], [F(1), F(0)], [F(0), F(0)]])
    >>> hurwitz_on_box(polys, F(0), None), hurwitz_on_box(polys, F(-2), F(1))
    (True, False)
    """
    lo = Fraction(lo)
    hi = None if hi is None else Fraction(hi)
    if lo == 0 and hi is None:
        return (hurwitz_on_box(polys, lo, Fraction(1), ends_hurwitz=ends_hurwitz)
                and hurwitz_on_box(polys, Fraction(1), None, ends_hurwitz=ends_hurwitz))
    return all(_polynomial_proven(P, lo, hi, ends_hurwitz) for P in polys)


# ----------------------------------------------------------------------------
# screening in floats
# ----------------------------------------------------------------------------


def _float_rows(P: list[list[int]], scale: int) -> np.ndarray:
    dk = max(len(r) for r in P)
    out = np.zeros((len(P), dk))
    for i, r in enumerate(P):
        for j, c in enumerate(r):
            out[i, j] = c / scale  # exact int division, correctly rounded
    return out


def screen_margins(polys_list) -> np.ndarray:
    """``(n, 2)`` float estimates of each segment's nearest loss of stability below and above ``k = 1``
    (``0`` and ``inf`` when none is seen): the nearest real roots in ``k`` of its ``c_0``, ``c_m`` and
    ``Delta_(m-1)`` over a grid of ``l`` (module docstring).  Only a guide for what to certify.

    Examples
    --------
    ``1 + (1 + l) s + (3 - k) s^2`` loses stability at ``k = 3`` (``c_2 = 0``):

    >>> F = Fraction
    >>> polys = segment_polynomials([[F(1), F(0)], [F(1), F(0)], [F(3), F(-1)]], [[F(0), F(0)], [F(1), F(0)], [F(0), F(0)]])
    >>> screen_margins([polys]).tolist()
    [[0.0, 3.0]]
    """
    ls = np.linspace(0.0, 1.0, SCREEN_POINTS)
    out = np.empty((len(polys_list), 2))
    companions, owners = [], []
    for idx, polys in enumerate(polys_list):
        lo, hi = 0.0, math.inf
        for P in polys:
            scale = max((abs(c) for r in P for c in r), default=1) or 1
            C = _float_rows(P, scale)  # C[i, j]: l^i k^j
            coeffs = (ls[:, None] ** np.arange(C.shape[0])[None, :]) @ C  # (L, dk + 1) in k, lowest first
            d = C.shape[1] - 1
            if d == 0:
                continue
            if d == 1:
                with np.errstate(divide="ignore", invalid="ignore"):
                    roots = -coeffs[:, 0] / coeffs[:, 1]
                roots = roots[np.isfinite(roots)]
                above, below = roots[roots > 1], roots[(roots < 1) & (roots > 0)]
                hi = min(hi, above.min()) if above.size else hi
                lo = max(lo, below.max()) if below.size else lo
                continue
            lead = coeffs[:, -1]
            ok = np.abs(lead) > 1e-300
            if not ok.all():
                continue  # a degree drop in k somewhere on the grid: screen by the others
            comp = np.zeros((len(ls), d, d))
            comp[:, 1:, :-1] = np.eye(d - 1)[None]
            comp[:, :, -1] = -coeffs[:, :-1] / lead[:, None]
            companions.append(comp)
            owners.append(np.full(len(ls), idx))
        out[idx] = lo, hi
    if companions:
        eig = np.linalg.eigvals(np.concatenate(companions))
        who = np.concatenate(owners)
        real = np.abs(eig.imag) <= 1e-7 * np.maximum(1.0, np.abs(eig.real))
        vals = np.where(real, eig.real, np.nan)
        for idx in np.unique(who):
            v = vals[who == idx].ravel()
            above, below = v[v > 1], v[(v < 1) & (v > 0)]
            if above.size:
                out[idx, 1] = min(out[idx, 1], above.min())
            if below.size:
                out[idx, 0] = max(out[idx, 0], below.max())
    return out
