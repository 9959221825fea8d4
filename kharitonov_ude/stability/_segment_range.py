"""Exact parameter sets of segment families: ``{k : A(s, k) + l B(s, k) is Hurwitz for every l in [0, 1]}``.

The coefficients of ``A`` and ``B`` are polynomials in the real parameter
``k`` (exact rationals, lowest power first in ``s`` and in ``k``).  Uses: the
worst-case gain set of a fixed controller around an interval plant (the 32 GKT
segments ``k Nc Np + Dc Dp``, bilinear in ``(k, l)``), admissible filter
constants ``T`` of a UDE loop decided by segments, the box scaling of
segment-decided families.

Why a finite computation is exact (``../shared/notes/families-math.md`` 2.2,
5.3).  For fixed ``k`` the segment is Hurwitz iff both ends are, the leading
coefficient keeps its sign along it, and the Hurwitz determinant
``Delta_(m-1)(k, l)`` has no root ``l`` in ``(0, 1)`` (Bialas, in polynomial
form).  So the verdict can change only at ``k`` where

- an end changes: the candidate points of the ends as one-parameter families
  in ``k`` (roots of their ``c_0``, leading coefficient and ``Delta``), and
  ``c_m(k, 0)``, ``c_m(k, 1)``, ``Delta_(m-1)(k, 0)``, ``Delta_(m-1)(k, 1)``
  at the segment's degree ``m``; ``c_m`` is affine in ``l``, so it keeps its
  sign along the segment iff it does at the ends;
- a root ``l(k)`` of ``Delta_(m-1)(k, .)`` enters ``(0, 1)`` other than
  through an end: it becomes a double root there, a root in ``k`` of
  ``Res_l(D, dD/dl)`` with ``D`` the square-free part of ``Delta_(m-1)`` in
  ``l``.  That resultant contains the leading coefficient of ``D`` in ``l``
  (a root escaping to infinity), a harmless extra candidate.

``Delta_(m-1)(k, l)`` is interpolated from integer Bareiss determinants on a
grid of integer ``(k, l)``, the resultant from Sylvester determinants at
integer ``k`` (:mod:`kharitonov_ude.exact._bivariate`).  The candidates' real
roots are isolated exactly and the gaps between them decided by one exact
segment test each, through the same sweep as the point families
(:func:`~kharitonov_ude.stability._oneparam.stable_pieces` with a segment gap
test).  A candidate point itself is decided exactly when it is rational (one
more segment test); an irrational one is in the set only when both gaps beside
it are (the set is open away from degree drops) and no segment fails there:
an end factor vanishing means an end fails (or drops a degree: left out,
conservatively), otherwise ``Delta(k0, .)`` is checked for a root in
``(0, 1)`` by Descartes' rule with exact signs at the algebraic ``k0`` or, at a
double root, by the first subresultant, which gives that root as
``-s_10(k0) / s_11(k0)``.  The only conservative answers are at irrational
points where an end's degree drops or where ``Delta(k0, .)`` has a root of
multiplicity above two (never met in the tests); both leave out one point.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from fractions import Fraction

from .._errors import SpecError
from ..exact import _bivariate as bv
from ..exact import _poly as kp
from ..exact import _realroots as rr
from ._oneparam import (
    ParameterRange,
    SetEnd,
    exact_coefficients,
    polynomial_family,
    range_bounds,
    stable_pieces,
    to_range,
)
from ._routh import hurwitz_exact
from ._segments import segment_is_stable_exact

__all__ = ["SegmentFamily", "segment_family", "segment_parameter_range"]

#: Bisection depth in ``l`` for the Descartes test at an algebraic ``k`` before the subresultant decides.
DESCARTES_DEPTH = 12


def _add(a: list[int], b: list[int]) -> list[int]:
    return kp.trim(list(kp.poly_add(a, b)))


@dataclass(frozen=True)
class SegmentFamily:
    """The segments ``p(s; k, l) = A(s, k) + l B(s, k)``, ``0 <= l <= 1``, one for every real ``k``.

    Build it with :func:`segment_family`.  ``A[i][j]`` and ``B[i][j]``
    multiply ``k^j s^i`` (exact rationals, padded to one shape).

    Attributes
    ----------
    A, B : tuple of tuple of Fraction
    name : str
    m : int
        The generic degree in ``s`` of ``A + l B``.
    factors : tuple of list of int
        Square-free integer polynomials in ``k``: the segment's verdict can
        change only at their real roots.
    end_factors : tuple of list of int
        Those of them (primitive, before square-freeing) at whose roots an end
        of the segment fails or drops a degree.
    drops : frozenset of Fraction
        Rational candidate points known exactly (roots of linear factors, and
        ``0``): the sweep decides them by one exact segment test each.
    delta : list of list of int or None
        The square-free part in ``l`` of ``Delta_(m-1)(k, l)`` (``delta[i][j]``
        multiplies ``l^i k^j``); ``None`` when it does not depend on ``l``.
    resultant : list of int
        ``Res_l(delta, d delta / dl)`` (``[]`` when ``delta`` is ``None``).

    Examples
    --------
    >>> fam = segment_family([[1], [2], [1]], [[0], [0, 1]])   # 1 + 2 s + s^2 + l k s
    >>> fam.m, fam.ends_at(Fraction(-1))
    (2, ([Fraction(1, 1), Fraction(2, 1), Fraction(1, 1)], [Fraction(1, 1), Fraction(1, 1), Fraction(1, 1)]))
    >>> fam.stable_at(Fraction(-1)), fam.stable_at(Fraction(-3))
    (True, False)
    """

    A: tuple
    B: tuple
    name: str
    m: int
    factors: tuple
    end_factors: tuple
    drops: frozenset
    delta: list | None
    resultant: list
    _Ai: tuple = field(default=(), repr=False, compare=False)  # den * A (integers)
    _Bi: tuple = field(default=(), repr=False, compare=False)
    _delta_full: list = field(default_factory=list, repr=False, compare=False)  # Delta_(m-1)(k, l) itself
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def ends_at(self, k: Fraction) -> tuple[list[Fraction], list[Fraction]]:
        """The two ends ``A(s, k)`` and ``A(s, k) + B(s, k)`` at a rational ``k`` (lowest power first)."""
        k = Fraction(k)
        a = [kp.poly_eval(row, k) for row in self.A]
        b = [kp.poly_eval(row, k) for row in self.B]
        return a, [x + y for x, y in zip(a, b)]

    def stable_at(self, k: Fraction, cache: dict | None = None) -> bool:
        """Whether the whole segment at the rational ``k`` is Hurwitz (exact).

        Bialas' test in polynomial form on integers: both ends Hurwitz of the
        full degree with same-sign leading coefficients, and ``Delta_(m-1)(k, .)``
        (already known as a polynomial) without a root in ``(0, 1)``.  Where an
        end's degree drops, :func:`segment_is_stable_exact` decides.  ``cache``
        may hold end verdicts shared by several segments at the same ``k``.
        """
        k = Fraction(k)
        u, v = k.numerator, k.denominator
        K = len(self._Ai[0]) - 1
        pw = [u**j * v ** (K - j) for j in range(K + 1)]  # v^K k^j, positive scale
        e0 = [sum(c * x for c, x in zip(row, pw)) for row in self._Ai]
        e1 = [a + sum(c * x for c, x in zip(row, pw)) for a, row in zip(e0, self._Bi)]
        m = self.m
        if e0[m] == 0 or e1[m] == 0:
            return segment_is_stable_exact(*self.ends_at(k))
        if (e0[m] > 0) != (e1[m] > 0):
            return False  # the leading coefficient vanishes inside: a root escapes through infinity
        for e in (e0, e1):
            key = tuple(e)
            ok = cache.get(key) if cache is not None else None
            if ok is None:
                ok = hurwitz_exact(e)
                if cache is not None:
                    cache[key] = ok
            if not ok:
                return False
        if m < 2 or len(self._delta_full) < 2:
            return True  # Delta does not depend on l: it is non-zero at the ends
        dk = max(len(row) for row in self._delta_full) - 1
        pw = [u**j * v ** (dk - j) for j in range(dk + 1)]
        line = [sum(c * x for c, x in zip(row, pw)) for row in self._delta_full]
        return not rr.has_root_in_unit(line)

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "A": [[float(x) for x in row] for row in self.A],
            "B": [[float(x) for x in row] for row in self.B],
            "degree": self.m,
        }

    # -- the verdict at an algebraic candidate point ---------------------------

    def stable_at_root(self, root: rr.RealRoot) -> bool:
        """Whether the segment at the algebraic ``k0`` (isolated by ``root``) is Hurwitz,
        given that it is Hurwitz on both sides of ``k0``.

        ``False`` is conservative (one point left out) only at an end's degree
        drop, and where ``gcd(D, dD/dl)`` at ``k0`` has degree >= 2 or the leading
        coefficient of ``D`` in ``l`` vanishes and Descartes' rule does not decide
        in ``DESCARTES_DEPTH`` bisections of ``(0, 1)``."""
        if any(rr.sign_at_root(f, root) == 0 for f in self.end_factors):
            return False  # an end has a root at 0 or on the axis, or drops a degree
        if self.delta is None:
            return True  # no end changes at k0 and Delta does not depend on l: as on both sides
        lc_zero = rr.sign_at_root(self.delta[-1], root) == 0
        res_zero = not lc_zero and rr.sign_at_root(self.resultant, root) == 0
        if not lc_zero and not res_zero:
            return True  # no candidate of this segment at k0
        if res_zero:
            # Delta(k0, .) has a multiple root; beside k0 it has none in (0, 1), so a root
            # there has even multiplicity.  If the gcd of D and D' is linear (s_11(k0) != 0),
            # that root is l0 = -s_10(k0) / s_11(k0).
            s10, s11 = self._first_subresultant()
            g11 = rr.sign_at_root(s11, root)
            if g11 != 0:
                g10 = rr.sign_at_root(s10, root)
                g1 = rr.sign_at_root(_add(s10, s11), root)
                return not (g10 == -g11 and g1 == g11)
        found = _root_in_unit_at(self.delta, root, DESCARTES_DEPTH)
        return found is False  # None (undecided): conservatively not in the set

    def _first_subresultant(self):
        if "s1" not in self._cache:
            s = bv.subresultant_l(self.delta, bv.derivative_l(self.delta), 1)
            self._cache["s1"] = (s[0], s[1])
        return self._cache["s1"]


def _root_in_unit_at(D: list[list[int]], root: rr.RealRoot, max_depth: int | None):
    """Whether ``D(k0, l)`` (``k0`` the algebraic number ``root``) has a root ``l``
    in ``(0, 1)``: Descartes' rule on halves of ``(0, 1)`` with exact signs at
    ``k0``.  ``None`` when ``max_depth`` bisections do not decide (a multiple root)."""
    stack = [(Fraction(0), Fraction(1), 0)]
    while stack:
        a, w, depth = stack.pop()
        signs = [rr.sign_at_root(c, root) for c in bv.unit_transform_l(D, a, w)]
        signs = [g for g in signs if g]
        variations = sum(1 for x, y in zip(signs, signs[1:]) if x != y)
        if variations == 0:
            continue
        if variations == 1:
            return True
        if max_depth is not None and depth >= max_depth:
            return None
        mid = a + w / 2
        if rr.sign_at_root(_at_l(D, mid), root) == 0:
            return True
        stack.append((mid, w / 2, depth + 1))
        stack.append((a, w / 2, depth + 1))
    return False


def _at_l(D: list[list[int]], l: Fraction) -> list[int]:
    """``c D(k, l)`` (``c > 0``) at a rational ``l``, as an integer polynomial in ``k``."""
    num, den = l.numerator, l.denominator
    n = len(D) - 1
    out: list[int] = []
    for i, row in enumerate(D):
        scale = num**i * den ** (n - i)
        out = _add(out, [scale * c for c in row])
    return out


def segment_family(A, B, name: str = "") -> SegmentFamily:
    """The segment family ``A(s, k) + l B(s, k)``, ``0 <= l <= 1``, with its candidate polynomials in ``k``.

    Parameters
    ----------
    A, B : sequence of sequence of number
        ``A[i][j]`` multiplies ``k^j s^i`` (both lowest power first; floats
        are the rationals they represent).  Rows and lists may have different
        lengths; missing entries are 0.
    name : str
        Prefix of the field names in error messages.

    Raises
    ------
    SpecError
        A coefficient is not a finite number, a list is empty, or ``A + l B``
        is the zero polynomial.

    Examples
    --------
    ``(1 + k) + 2 s + s^2 + l (1 - k) s``: a gain ``k`` in the constant
    coefficient and the damping running from ``2`` to ``3 - k``:

    >>> fam = segment_family([[1, 1], [2], [1]], [[0], [1, -1]])
    >>> fam.m, len(fam.factors) > 0
    (2, True)
    """
    prefix = f"{name}." if name else ""
    rows = {}
    for key, value in (("A", A), ("B", B)):
        field_name = f"{prefix}{key}"
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or not len(value):
            raise SpecError(field_name, "expected a non-empty list of coefficient rows (lowest power of s first)")
        rows[key] = [exact_coefficients(f"{field_name}[{i}]", row) for i, row in enumerate(value)]
    A_rows, B_rows = rows["A"], rows["B"]
    n_s = max(len(A_rows), len(B_rows))
    n_k = max(len(r) for r in A_rows + B_rows)
    zero_row = [Fraction(0)] * n_k
    A_rows = [kp.pad(r, n_k) for r in A_rows] + [zero_row] * (n_s - len(A_rows))
    B_rows = [kp.pad(r, n_k) for r in B_rows] + [zero_row] * (n_s - len(B_rows))
    m = max((i for i in range(n_s) if any(A_rows[i]) or any(B_rows[i])), default=-1)
    if m < 0:
        raise SpecError(f"{prefix}A", "A + l B is the zero polynomial for every k and l; nothing to decide")
    K = max((j for r in A_rows + B_rows for j, x in enumerate(r) if x != 0), default=0)
    A_rows = [r[: K + 1] for r in A_rows[: m + 1]]
    B_rows = [r[: K + 1] for r in B_rows[: m + 1]]

    # Integers (the roots in k do not change).
    den = kp.denominator_lcm(x for r in A_rows + B_rows for x in r)
    Ai = [[int(x * den) for x in r] for r in A_rows]
    Bi = [[int(x * den) for x in r] for r in B_rows]

    end_factors: list[list[int]] = []

    def add(target: list, poly) -> None:
        p = rr.int_primitive(poly)
        if len(p) >= 2 and p not in target:
            target.append(p)

    # The ends as one-parameter families in k (each with its own generic degree).
    E0 = A_rows
    E1 = [[a + b for a, b in zip(ra, rb)] for ra, rb in zip(A_rows, B_rows)]
    for E in (E0, E1):
        if any(x for r in E for x in r):
            for f in polynomial_family(E).raw_factors:
                add(end_factors, f)
    # The segment's leading coefficient at both ends.
    add(end_factors, Ai[m])
    add(end_factors, [a + b for a, b in zip(Ai[m], Bi[m])])

    delta, resultant, full = None, [], []
    if m >= 2:
        full = _delta_bivariate(Ai, Bi, m, K)
        d0, d1 = bv.at_l01(full)
        add(end_factors, d0)
        add(end_factors, d1)
        if len(full) >= 2:
            delta, resultant = bv.squarefree_l(full)
            if len(delta) < 2:  # pragma: no cover - the square-free part keeps the degree in l
                delta, resultant = None, []

    raw = list(end_factors)
    if delta is not None:
        add(raw, resultant)
        add(raw, delta[-1])
    factors = []
    for p in raw:
        sq = rr.squarefree_int(p)
        if sq not in factors:
            factors.append(sq)
    # Rational candidate points known exactly (linear factors, k = 0): the sweep
    # makes them exact, so they are decided by one exact segment test each.
    drops = set()
    for p in factors:
        if p[0] == 0:
            drops.add(Fraction(0))
        if len(p) == 2:
            drops.add(Fraction(-p[0], p[1]))
    return SegmentFamily(
        tuple(tuple(r) for r in A_rows), tuple(tuple(r) for r in B_rows), name, m,
        tuple(factors), tuple(end_factors), frozenset(drops), delta, resultant,
        tuple(tuple(r) for r in Ai), tuple(tuple(r) for r in Bi), full,
    )


def _delta_bivariate(Ai: list[list[int]], Bi: list[list[int]], m: int, K: int) -> list[list[int]]:
    """``Delta_(m-1)(k, l)`` of ``sum_i (Ai_i(k) + l Bi_i(k)) s^i`` exactly.

    An order ``m - 1`` determinant whose entries have degree ``<= K`` in ``k``
    and ``<= 1`` in ``l`` has degree ``<= (m - 1) K`` in ``k`` and ``<= m - 1``
    in ``l``: the grid ``k = 0..(m-1)K``, ``l = 0..m-1`` determines it.
    """
    n = m - 1
    values = []
    for k in range((m - 1) * K + 1):
        a = [sum(c * k**j for j, c in enumerate(r)) for r in Ai]
        b = [sum(c * k**j for j, c in enumerate(r)) for r in Bi]
        row = []
        for l in range(m):
            c = [x + l * y for x, y in zip(a, b)]
            H = [[(c[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(n)]
                 for i in range(n)]
            row.append(rr.bareiss_det(H))
        values.append(row)
    return bv.interpolate_grid(values)


def _as_family(item, index: int) -> SegmentFamily:
    if isinstance(item, SegmentFamily):
        return item
    if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != 2:
        raise SpecError(f"segments[{index}]", f"expected a SegmentFamily or a pair (A, B), got {type(item).__name__}")
    return segment_family(item[0], item[1], f"segments[{index}]")


def segment_parameter_range(segments, lower=None, upper=None, positive: bool = False, exact: bool = False) -> ParameterRange:
    """The exact set of real ``k`` for which every segment ``A_j(s, k) + l B_j(s, k)``, ``0 <= l <= 1``, is Hurwitz.

    Parameters
    ----------
    segments : sequence of SegmentFamily or (A, B)
        The segments (:func:`segment_family`; a pair is passed to it).
    lower, upper : number, optional
        Restrict to the open range ``lower < k < upper``.
    positive : bool
        Restrict to ``k > 0`` (same as ``lower=0``).
    exact : bool
        Also give the ends as sympy algebraic numbers (``exact_intervals``).

    Returns
    -------
    ParameterRange
        As :func:`parameter_range`.  ``sources[i]`` holds, for the lower and
        upper end of interval ``i``, the indices of the segments that fail
        just beyond that end (or at it, for an isolated point left out).

    Raises
    ------
    SpecError
        Bad coefficients (the message names the field, e.g.
        ``segments[2].B[1][0]``), no segments, or ``upper <= lower``.

    Notes
    -----
    Exact: the candidate points are the real roots of the end conditions and
    of ``Res_l(Delta, d Delta/dl)`` (module docstring); each gap between them
    is decided by one exact segment test per segment.  Ends are open except at
    rational candidate points (linear candidate factors, ``k = 0``) where the
    segment test passes, e.g. where a degree drops.

    Examples
    --------
    ``s^2 + 2 s + 1 + k (l s + 1)``: the ends ``(1 + k) + 2 s + s^2`` and
    ``(1 + k) + (2 + k) s + s^2`` are Hurwitz for ``k > -1``; every member is:

    >>> r = segment_parameter_range([([[1, 1], [2], [1]], [[0], [0, 1]])])
    >>> r.intervals
    ((-1.0, None),)

    Bialas' example, the segment from ``5 + 5s + 5s^2 + 3s^3 + s^4`` to
    ``1 + 2s + 3s^2 + 5s^3 + s^4`` shortened to ``l <= k``: Hurwitz exactly
    for ``k < 0.243842`` (where ``Delta_3`` first vanishes):

    >>> A = [[5], [5], [5], [3], [1]]
    >>> B = [[0, -4], [0, -3], [0, -2], [0, 2], [0]]
    >>> r = segment_parameter_range([(A, B)], lower=0)
    >>> [[round(x, 6) for x in iv] for iv in r.intervals]
    [[0.0, 0.243842]]
    """
    if isinstance(segments, (str, bytes)) or not hasattr(segments, "__len__"):
        raise SpecError("segments", f"expected a list of segment families, got {type(segments).__name__}")
    fams = [_as_family(item, i) for i, item in enumerate(segments)]
    if not fams:
        raise SpecError("segments", "expected at least one segment family, got none")
    lo, hi = range_bounds(lower, upper, positive)

    order = list(range(len(fams)))

    def gap_test(q: Fraction) -> bool:
        ends: dict = {}  # the ends' verdicts at q, shared by segments with a common end
        for pos, j in enumerate(order):
            if not fams[j].stable_at(q, ends):
                order.insert(0, order.pop(pos))  # the failing segment is tried first next time
                return False
        return True

    def point_test(e: SetEnd, left_ok: bool, right_ok: bool) -> bool:
        if e.root.is_rational:
            return gap_test(e.root.lo)
        if not (left_ok and right_ok):
            return False  # the set is open away from degree drops (irrational ones: conservative)
        # Segments without a candidate here are stable at k0 as on both sides.
        return all(fams[j].stable_at_root(e.root) for j in sorted(e.sources))

    trace: list = []
    pieces = stable_pieces(fams, lo, hi, gap_test=gap_test, point_test=point_test, trace=trace)
    result = to_range(pieces, exact, lo, hi)
    sources = tuple((_limiting(fams, p.lo, trace, -1), _limiting(fams, p.hi, trace, +1)) for p in pieces)
    return dataclasses.replace(result, _sources=sources)


def _limiting(fams: list[SegmentFamily], e: SetEnd | None, trace: list, side: int) -> frozenset:
    """The segments (among the end's sources) that fail just beyond ``e`` on ``side``
    (+1: above, -1: below), or at ``e`` itself when the gap beyond is stable."""
    if e is None or not e.sources:
        return frozenset()
    beyond = None
    for q, ok in trace:
        c = rr.compare(e.root, q)
        if side > 0 and c < 0:
            beyond = (q, ok)
            break
        if side < 0 and c > 0:
            beyond = (q, ok)
    if beyond is not None and not beyond[1]:
        failing = frozenset(j for j in e.sources if not fams[j].stable_at(beyond[0]))
        if failing:
            return failing
    if e.root.is_rational:
        failing = frozenset(j for j in e.sources if not fams[j].stable_at(e.root.lo))
    else:
        failing = frozenset(j for j in e.sources if not fams[j].stable_at_root(e.root))
    return failing or e.sources
