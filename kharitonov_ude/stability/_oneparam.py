"""Exact one-parameter stability sets: ``{q : p(s, q) is Hurwitz}``.

``p(s, q) = sum_i c_i(q) s^i`` with each coefficient a polynomial in ``q``
(``D + q N`` is the affine case; a UDE ``Pc`` is polynomial in ``T``).
Conventions (``../shared/DESIGN.md``): coefficients lowest power first.

Why a finite computation is exact: the roots of ``p_q`` move continuously
with ``q`` while the degree is fixed, so ``p_q`` can gain or lose stability
only where a root crosses the imaginary axis or passes through infinity: at
``s = 0`` (the constant coefficient ``c_0(q)`` vanishes), at ``s = +-j w`` (the
Hurwitz determinant ``Delta_(m-1)(q)`` vanishes, by Orlando's formula
``Delta_(m-1) = +- c_m^(m-1) prod_(i<k) (s_i + s_k)``) or at infinity (the
leading coefficient ``c_m(q)`` vanishes).  These are polynomials in ``q``;
``Delta_(m-1)`` is computed exactly by evaluating it at enough integers
(Bareiss determinants) and interpolating.  Their real roots, isolated exactly
(:mod:`kharitonov_ude.exact._realroots`), split the line into open pieces of
constant verdict; one exact Routh test per piece decides it.  At a root of
``c_0`` or ``Delta_(m-1)`` (full degree) the polynomial is never Hurwitz; at a
rational root of ``c_m`` the degree drops and the point is tested on its own
(an irrational root of a non-affine ``c_m`` is conservatively left out).  No
grid and no assumption that the set is one interval.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from fractions import Fraction

from .._errors import SpecError
from .._validate import exact_number  # the one number-to-Fraction conversion, re-exported
from ..exact import _realroots as rr
from ..exact._poly import denominator_lcm, exact_poly, pad, poly_eval
from ._routh import hurwitz_exact

__all__ = [
    "exact_number",
    "exact_coefficients",
    "OneParameterFamily",
    "affine_family",
    "polynomial_family",
    "SetEnd",
    "StablePiece",
    "stable_pieces",
    "ParameterRange",
    "to_range",
    "range_bounds",
    "parameter_range",
    "common_parameter_range",
]


# ----------------------------------------------------------------------------
# exact helpers
# ----------------------------------------------------------------------------


def exact_coefficients(field_name: str, values) -> list[Fraction]:
    """A non-empty list of finite numbers as exact rationals (lowest power first).

    Examples
    --------
    >>> exact_coefficients("p", [1, 0.25])
    [Fraction(1, 1), Fraction(1, 4)]
    """
    if isinstance(values, (str, bytes, Mapping, AbstractSet)) or not hasattr(values, "__len__"):  # keys, no order
        raise SpecError(field_name, f"expected a list of numbers (lowest power first), got {type(values).__name__}")
    out = list(exact_poly(values, field_name))  # names the entry f"{field_name}[{i}]" when it is refused
    if not out:
        raise SpecError(field_name, "expected at least one coefficient, got an empty list")
    return out


@dataclass
class OneParameterFamily:
    """One family ``p(s, q) = sum_i c_i(q) s^i``, exact, with its candidate polynomials in ``q``.

    ``C[i][k]`` is the coefficient of ``q^k s^i`` (both lowest power first);
    build it with :func:`affine_family` (``D + q N``) or :func:`polynomial_family`.
    """

    C: list[list[Fraction]]
    m: int  # the generic degree in s
    raw_factors: list[list[int]] = field(default_factory=list)  # primitive, non-constant
    drops: frozenset = frozenset()  # rational q where c_m(q) = 0 (the degree drops)
    _squarefree: list | None = None

    @property
    def factors(self) -> list[list[int]]:
        """The candidate polynomials made square-free (computed when first needed)."""
        if self._squarefree is None:
            out = []
            for p in self.raw_factors:
                sq = rr.squarefree_int(p)
                if sq not in out:
                    out.append(sq)
            self._squarefree = out
        return self._squarefree

    def at(self, q: Fraction) -> list[Fraction]:
        """The member at ``q`` (exact coefficients, lowest power first)."""
        return [poly_eval(row, q) for row in self.C]

    def stable_at(self, q: Fraction) -> bool:
        """Whether the member at the rational ``q`` is Hurwitz (exact)."""
        return hurwitz_exact(self.at(q))


def _delta_poly(Ci: list[list[int]], m: int, K: int) -> list[Fraction]:
    """``Delta_(m-1)(q)`` of ``sum_i (sum_k Ci[i][k] q^k) s^i`` (generic degree m), exactly.

    A determinant of order ``m - 1`` whose entries are polynomials of degree
    ``<= K`` in ``q`` has degree at most ``(m - 1) K``: that many evaluations
    plus one determine it.
    """
    xs = list(range((m - 1) * K + 1))
    ys = []
    for q in xs:
        c = [poly_eval(row, q) for row in Ci]
        H = [[(c[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(m - 1)]
             for i in range(m - 1)]
        ys.append(rr.bareiss_det(H))
    return rr.interpolate_int(xs, ys)


def polynomial_family(C, name: str = "") -> OneParameterFamily:
    """The family ``sum_i (sum_k C[i][k] q^k) s^i`` (coefficients polynomial in ``q``).

    Parameters
    ----------
    C : sequence of sequence of number
        ``C[i][k]`` multiplies ``q^k s^i``; rows may have different lengths.
    name : str
        Prefix of the field names in error messages.

    Examples
    --------
    ``1 + (1 + q^2) s``: Hurwitz for every real ``q``.

    >>> fam = polynomial_family([[1], [1, 0, 1]])
    >>> fam.m, fam.at(Fraction(2))
    (1, [Fraction(1, 1), Fraction(5, 1)])
    """
    prefix = f"{name}." if name else ""
    if isinstance(C, (str, bytes)) or not hasattr(C, "__len__") or not len(C):
        raise SpecError(f"{prefix}C", "expected a non-empty list of coefficient rows")
    rows = [exact_coefficients(f"{prefix}C[{i}]", row) for i, row in enumerate(C)]
    K = max(len(r) for r in rows) - 1
    rows = [pad(r, K + 1) for r in rows]
    m = max((i for i, r in enumerate(rows) if any(r)), default=-1)
    if m < 0:
        raise SpecError(f"{prefix}C", "the zero polynomial for every q; nothing to decide")
    rows = rows[: m + 1]
    while K > 0 and all(r[K] == 0 for r in rows):
        K -= 1
    rows = [r[: K + 1] for r in rows]
    fam = OneParameterFamily(rows, m)
    lead = rows[m]
    lead_deg = max((k for k, a in enumerate(lead) if a != 0), default=0)
    if lead_deg == 1:
        fam.drops = frozenset({-lead[0] / lead[1]})
    elif lead_deg > 1 and lead[0] == 0:
        fam.drops = frozenset({Fraction(0)})
    # Scale to integers (the roots in q do not change).
    den = denominator_lcm(x for r in rows for x in r)
    Ci = [[int(x * den) for x in r] for r in rows]
    candidates = [Ci[0], Ci[m]]
    if m >= 2:
        candidates.append(_delta_poly(Ci, m, K))
    for poly in candidates:
        p = rr.int_primitive(poly)
        if len(p) >= 2 and p not in fam.raw_factors:  # constant or zero: no candidate points
            fam.raw_factors.append(p)
    return fam


def affine_family(D, N, name: str = "") -> OneParameterFamily:
    """The family ``D(s) + q N(s)`` (coefficients lowest power first; lengths may differ).

    Examples
    --------
    >>> affine_family([1, 2, 1], [0, -1]).at(Fraction(1))
    [Fraction(1, 1), Fraction(1, 1), Fraction(1, 1)]
    """
    prefix = f"{name}." if name else ""
    D = exact_coefficients(f"{prefix}D", D)
    N = exact_coefficients(f"{prefix}N", N)
    L = max(len(D), len(N))
    D, N = pad(D, L), pad(N, L)
    if not any(D) and not any(N):
        raise SpecError(f"{prefix}D", "D + q N is the zero polynomial for every q; nothing to decide")
    return polynomial_family([[d, n] for d, n in zip(D, N)], name)


# ----------------------------------------------------------------------------
# the set
# ----------------------------------------------------------------------------


@dataclass
class SetEnd:
    """An interval end: an algebraic number (``root`` isolates it) with the
    indices of the families for which it is a candidate point."""

    root: rr.RealRoot
    factor: list[int] | None  # a square-free factor it is a root of (None: a rational bound)
    sources: frozenset = frozenset()

    def __float__(self) -> float:
        return float(self.root)

    def sympy(self):
        import sympy as sp  # exact mode only

        r = self.root
        if r.is_rational:
            return sp.Rational(r.lo.numerator, r.lo.denominator)
        x = sp.Symbol("x")
        lo = sp.Rational(r.lo.numerator, r.lo.denominator)
        hi = sp.Rational(r.hi.numerator, r.hi.denominator)
        poly = sp.Poly(list(reversed(self.factor)), x)
        for value in poly.real_roots():
            if bool(lo < value) and bool(value < hi):
                return value
        raise ArithmeticError("sympy found no root in the isolating interval")  # pragma: no cover


@dataclass
class StablePiece:
    lo: SetEnd | None  # None: -infinity
    hi: SetEnd | None  # None: +infinity
    lo_closed: bool
    hi_closed: bool


def bound_end(value: Fraction) -> SetEnd:
    return SetEnd(rr.RealRoot([], value, value), None)


def coprime_basis(polys: list[list[int]]) -> tuple[list[list[int]], list[set[int]]]:
    """A pairwise coprime, square-free basis of the given square-free
    polynomials (every one is a product of basis elements), and for each basis
    element the indices of the inputs it divides."""
    basis: list[list[int]] = []
    owners: list[set[int]] = []
    for index, f in enumerate(polys):
        f = list(f)
        new_basis, new_owners = [], []
        for b, own in zip(basis, owners):
            g = rr.gcd_int(f, b) if len(f) > 1 else [1]
            if len(g) <= 1:
                new_basis.append(b)
                new_owners.append(own)
                continue
            rest = rr.divexact_int(b, g)
            f = rr.divexact_int(f, g)
            new_basis.append(g)
            new_owners.append(own | {index})
            if len(rest) > 1:
                new_basis.append(rest)
                new_owners.append(set(own))
        if len(f) > 1:
            new_basis.append(f)
            new_owners.append({index})
        basis, owners = new_basis, new_owners
    return basis, owners


def separate_roots(roots: list[rr.RealRoot]) -> list[rr.RealRoot]:
    """Sort roots of pairwise coprime polynomials and refine them until their
    intervals are disjoint (touching only at a point that is no root)."""
    while True:
        roots.sort(key=lambda r: (r.lo, r.hi))
        clash = False
        for u, v in zip(roots, roots[1:]):
            if u.hi > v.lo or (u.hi == v.lo and (u.is_rational or v.is_rational)):
                # distinct numbers (coprime polynomials): narrowing the wider
                # interval separates them eventually; an exact root has width 0
                (u if (u.hi - u.lo) >= (v.hi - v.lo) else v).bisect()
                clash = True
        if not clash:
            return roots


def stable_pieces(
    pairs: list,
    lower: Fraction | None,
    upper: Fraction | None,
    *,
    gap_test=None,
    point_test=None,
    trace: list | None = None,
) -> list[StablePiece]:
    """The set of ``q`` in ``(lower, upper)`` where every family is stable.

    Parameters
    ----------
    pairs : list
        The families.  Each has ``factors`` (square-free integer polynomials
        in ``q`` whose real roots are the only points where its verdict can
        change), ``drops`` (rational points to make exact; for point families
        the degree-drop points) and, unless ``gap_test`` is given,
        ``stable_at(q)`` (the exact verdict at a rational ``q``):
        :class:`OneParameterFamily` or a segment family.
    lower, upper : Fraction or None
        The open range.
    gap_test : callable, optional
        ``gap_test(q) -> bool``: the verdict of all families at a rational
        ``q`` inside a gap between candidate points (default: every family's
        ``stable_at``).
    point_test : callable, optional
        ``point_test(end, left_ok, right_ok) -> bool``: whether the candidate
        point ``end`` (a :class:`SetEnd`, never a range bound) is in the set,
        given the verdicts of the two gaps beside it.  The default keeps only
        rational degree-drop points (``drops``) where the lower-degree
        polynomial passes ``gap_test``; every other candidate of a point
        family is a root of ``c_0`` or ``Delta_(m-1)`` at full degree, never
        Hurwitz.
    trace : list, optional
        Receives ``(q, ok)`` for every gap tested inside the range, in order
        (``q`` the rational test point), so a caller can tell which family
        fails just beyond an end.
    """
    # All candidate points: the real roots of every factor, through a coprime
    # basis so that a point shared by several factors is found once, exactly.
    factors, factor_pairs = [], []
    for i, p in enumerate(pairs):
        for f in p.factors:
            if f in factors:
                factor_pairs[factors.index(f)].add(i)
            else:
                factors.append(f)
                factor_pairs.append({i})
    # Factors without a root in the range cannot give a candidate point: leave
    # them out before the (quadratic) coprime basis.
    inside = [j for j, f in enumerate(factors) if rr.may_have_roots_in(f, lower, upper)]
    factors = [factors[j] for j in inside]
    factor_pairs = [factor_pairs[j] for j in inside]
    basis, owners = coprime_basis(factors)
    positive_only = lower is not None and lower >= 0
    roots = []
    sources_of = []
    for b, own in zip(basis, owners):
        srcs = frozenset().union(*(factor_pairs[j] for j in own))
        for lo, hi in rr.isolate_real_roots(b, positive_only=positive_only):
            r = rr.RealRoot(b, lo, hi)
            # Clip to the open range (lower, upper): refine roots that straddle a bound.
            for bound in (lower, upper):
                if bound is not None and r.lo < bound < r.hi:
                    r.split_at(bound)
            if lower is not None and r.hi <= lower:
                continue
            if upper is not None and r.lo >= upper:
                continue
            roots.append(r)
            sources_of.append((id(r), srcs))
    lookup = dict(sources_of)
    roots = separate_roots(roots)
    ends = [SetEnd(r, r.poly, lookup[id(r)]) for r in roots]

    # Degree-drop points are rational: mark them exact, they are tested on their own.
    drops = set().union(*(p.drops for p in pairs))
    for e in ends:
        for q in drops:
            if e.root.lo <= q <= e.root.hi and rr.sign_at(e.root.poly, q) == 0:
                e.root.lo = e.root.hi = q

    # Breakpoints: lower bound, candidate roots, upper bound.  Gaps between them
    # have one verdict each.
    left = bound_end(lower) if lower is not None else None
    right = bound_end(upper) if upper is not None else None
    points = ([left] if left else []) + ends + ([right] if right else [])

    def gap_point(a: SetEnd | None, b: SetEnd | None) -> Fraction:
        if a is None and b is None:
            return Fraction(0)
        if a is None:
            return Fraction(math.floor(b.root.lo) - 1)
        if b is None:
            return Fraction(math.floor(a.root.hi) + 1)
        while True:
            x, y = a.root.hi, b.root.lo
            if x < y:
                return rr.simplest_between(x, y)
            if not a.root.is_rational and not b.root.is_rational:
                return x  # a shared end of two isolating intervals is no root
            # an exact point (a bound, an exact root) touches an open interval: narrow it
            (b if a.root.is_rational else a).root.bisect()

    if gap_test is None:
        def gap_test(q: Fraction) -> bool:
            return all(p.stable_at(q) for p in pairs)

    if point_test is None:
        def point_test(e: SetEnd, left_ok: bool, right_ok: bool) -> bool:
            return e.root.is_rational and e.root.lo in drops and gap_test(e.root.lo)

    # Sequence: gap0, point0, gap1, point1, ..., gapK, each with its verdict.
    # The gaps first: a point's verdict may depend on both of its neighbours.
    bounds = [None] + points + [None]
    gap_ok = []
    for k in range(len(points) + 1):
        outside = (k == 0 and left is not None) or (k == len(points) and right is not None)
        if outside:
            gap_ok.append(False)
            continue
        q = gap_point(bounds[k], bounds[k + 1])
        ok = gap_test(q)
        gap_ok.append(ok)
        if trace is not None:
            trace.append((q, ok))
    seq = []
    for k in range(len(points) + 1):
        seq.append(("gap", gap_ok[k], None))
        if k < len(points):
            e = points[k]
            ok = e is not left and e is not right and point_test(e, gap_ok[k], gap_ok[k + 1])
            seq.append(("point", ok, e))

    pieces = []
    current = None  # [lo_end, lo_closed]
    prev_end = None
    for kind, ok, e in seq:
        if kind == "point":
            if ok:
                if current is None:
                    current = [e, True]
            else:
                if current is not None:
                    pieces.append(StablePiece(current[0], e, current[1], False))
                    current = None
            prev_end = e
        else:
            if ok:
                if current is None:
                    current = [prev_end, False]
            else:
                if current is not None:
                    # the set ended at the previous point, which was in it
                    pieces.append(StablePiece(current[0], prev_end, current[1], True))
                    current = None
    if current is not None:
        pieces.append(StablePiece(current[0], None, current[1], False))
    return pieces


# ----------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------


def float_or_none(e: SetEnd | None):
    return None if e is None else float(e)


@dataclass(frozen=True)
class ParameterRange:
    """The exact set of real ``q`` for which ``D(s) + q N(s)`` is Hurwitz.

    Attributes
    ----------
    intervals : tuple of (lo, hi)
        Disjoint, sorted; ``None`` for an infinite end.  Float ends are within
        1e-9 relative (in fact ~1e-16) of the exact algebraic numbers; an end
        beyond the float range is ``+-inf`` here (exact in ``exact_intervals``)
        and ``null`` in :meth:`to_dict`.
    closed : tuple of (bool, bool)
        Whether each end belongs to the set.  Ends are open except at a point
        where the degree drops and the lower-degree polynomial is Hurwitz (an
        isolated point is ``(q, q)`` closed at both ends).
    exact_intervals : tuple of (sympy.Expr or None, sympy.Expr or None), or None
        With ``exact=True``: the ends as sympy algebraic numbers (rationals,
        radicals or ``CRootOf``).
    lower, upper : float or None
        The open range the set was restricted to.

    Examples
    --------
    ``1 + s + q s^2`` is Hurwitz for ``q > 0``; at ``q = 0`` the degree drops and
    ``1 + s`` is Hurwitz, so that end is closed:

    >>> import kharitonov_ude as ku
    >>> r = ku.parameter_range([1, 1], [0, 0, 1])
    >>> r.intervals, r.closed, r.contains(0.0), r.is_empty
    (((0.0, None),), ((True, False),), True, False)
    """

    intervals: tuple[tuple[float | None, float | None], ...]
    closed: tuple[tuple[bool, bool], ...]
    exact_intervals: tuple | None = None
    lower: float | None = None
    upper: float | None = None
    #: indices of the families each end is a candidate point of (for ``admissible_T``)
    _sources: tuple = field(default=(), repr=False, compare=False)

    @property
    def is_empty(self) -> bool:
        return not self.intervals

    @property
    def sources(self) -> tuple[tuple[frozenset, frozenset], ...]:
        """For each interval, the indices of the families that limit it at its
        lower and upper end (empty at an infinite end or a range bound)."""
        return self._sources

    def contains(self, q) -> bool:
        """Whether the float ``q`` lies in the set (ends compared as floats)."""
        q = float(q)
        for (lo, hi), (lc, hc) in zip(self.intervals, self.closed):
            above = lo is None or q > lo or (lc and q == lo)
            below = hi is None or q < hi or (hc and q == hi)
            if above and below:
                return True
        return False

    def to_dict(self) -> dict:
        def num(x):  # JSON has no infinity: an end beyond the float range is null too
            return None if x is None or math.isinf(x) else x

        out = {
            "intervals": [[num(lo), num(hi)] for lo, hi in self.intervals],
            "closed": [[a, b] for a, b in self.closed],
            "lower": self.lower,
            "upper": self.upper,
        }
        if self.exact_intervals is not None:
            out["exact"] = [[None if a is None else str(a), None if b is None else str(b)] for a, b in self.exact_intervals]
        return out


def to_range(pieces: list[StablePiece], exact: bool, lower, upper) -> ParameterRange:
    intervals = tuple((float_or_none(p.lo), float_or_none(p.hi)) for p in pieces)
    closed = tuple((p.lo_closed, p.hi_closed) for p in pieces)
    exact_intervals = None
    if exact:
        exact_intervals = tuple(
            (None if p.lo is None else p.lo.sympy(), None if p.hi is None else p.hi.sympy()) for p in pieces
        )
    sources = tuple(
        (frozenset() if p.lo is None else p.lo.sources, frozenset() if p.hi is None else p.hi.sources) for p in pieces
    )
    return ParameterRange(
        intervals, closed, exact_intervals,
        None if lower is None else float(lower), None if upper is None else float(upper), sources,
    )


def range_bounds(lower, upper, positive, exact=False):
    """The open range ``(lower, upper)`` as exact rationals (``None``: infinite), validated."""
    for name, flag in (("exact", exact), ("positive", positive)):
        if not isinstance(flag, bool):
            raise SpecError(name, f"expected True or False, got {flag!r}")
    lo = None if lower is None else exact_number("lower", lower)
    hi = None if upper is None else exact_number("upper", upper)
    if positive:
        lo = Fraction(0) if lo is None else max(lo, Fraction(0))
    if lo is not None and hi is not None and not lo < hi:
        raise SpecError("upper", f"expected upper > lower, got lower = {float(lo)!r}, upper = {float(hi)!r}")
    return lo, hi


def parameter_range(D, N, exact: bool = False, *, lower=None, upper=None, positive: bool = False) -> ParameterRange:
    """The exact set of real ``q`` for which ``D(s) + q N(s)`` is Hurwitz.

    Parameters
    ----------
    D, N : sequence of int, float or Fraction
        Coefficients, lowest power first; the lengths may differ.  Floats are
        the rationals they represent.
    exact : bool
        Also give the ends as sympy algebraic numbers (``exact_intervals``).
    lower, upper : number, optional
        Restrict to the open range ``lower < q < upper``.
    positive : bool
        Restrict to ``q > 0`` (same as ``lower=0``).

    Returns
    -------
    ParameterRange

    Raises
    ------
    SpecError
        A coefficient is not a finite number, or ``D + q N`` is identically zero.

    Notes
    -----
    Candidate points are the real roots of ``c_0(q)``, ``c_m(q)`` and the
    Hurwitz determinant ``Delta_(m-1)(q)``; between two consecutive ones the
    verdict is constant and decided by one exact Routh test.  Where the
    leading coefficient vanishes the degree drops and the point is tested on
    its own, so the set may have closed ends or isolated points there.

    Examples
    --------
    The PolyX ``stabint`` demo: ``s^4 + 6 s^3 + 12 s^2 + 10 s + 3 + q (s^3 + s)``
    is stable exactly for ``q > -(17 - sqrt(33))/2``:

    >>> r = parameter_range([3, 10, 12, 6, 1], [0, 1, 0, 1], exact=True)
    >>> round(r.intervals[0][0], 12), r.intervals[0][1]
    (-5.627718676731, None)
    >>> r.exact_intervals[0][0]
    -17/2 + sqrt(33)/2
    """
    lo, hi = range_bounds(lower, upper, positive, exact)
    pair = affine_family(D, N)
    return to_range(stable_pieces([pair], lo, hi), exact, lo, hi)


def common_parameter_range(families, exact: bool = False, *, lower=None, upper=None, positive: bool = False) -> ParameterRange:
    """The set of ``q`` for which every ``D_j + q N_j`` is Hurwitz at once.

    Exact like :func:`parameter_range`: the candidate polynomials of all
    families are split into a pairwise coprime basis (exact gcds) whose roots
    are isolated and separated, so coinciding ends of different families are
    recognised exactly rather than compared as floats.

    Parameters
    ----------
    families : sequence of (D, N)
    exact, lower, upper, positive
        As in :func:`parameter_range`.

    Examples
    --------
    ``(1 - q) + s`` needs ``q < 1``, ``(q - 1) + s`` needs ``q > 1``: no common ``q``.

    >>> import kharitonov_ude as ku
    >>> ku.common_parameter_range([([1, 1], [-1]), ([-1, 1], [1])]).intervals
    ()
    >>> ku.common_parameter_range([([1, 1], [-1]), ([0, 1], [1])]).intervals   # 0 < q < 1
    ((0.0, 1.0),)
    """
    lo, hi = range_bounds(lower, upper, positive, exact)
    if isinstance(families, (str, bytes)) or not hasattr(families, "__iter__"):
        raise SpecError("families", f"expected a list of (D, N) pairs, got {type(families).__name__}")
    families = list(families)
    for i, pair in enumerate(families):
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise SpecError(f"families[{i}]", "expected a pair (D, N) of coefficient lists")
    pairs = [affine_family(D, N, f"families[{i}]") for i, (D, N) in enumerate(families)]
    if not pairs:
        raise SpecError("families", "expected at least one (D, N) pair, got none")
    return to_range(stable_pieces(pairs, lo, hi), exact, lo, hi)


