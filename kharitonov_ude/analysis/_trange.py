"""Exact one-parameter stability sets: ``{q : D(s) + q N(s) is Hurwitz}`` and
the admissible filter time constants ``T`` of a UDE design.

Conventions (``../shared/DESIGN.md``): coefficients lowest power first.

Why a finite computation is exact: the roots of ``p_q = D + q N`` move
continuously with ``q`` while the degree is fixed, so ``p_q`` can gain or lose
stability only where a root crosses the imaginary axis or passes through
infinity: at ``s = 0`` (the constant coefficient ``c_0(q)`` vanishes), at
``s = +-j w`` (the Hurwitz determinant ``Delta_(m-1)(q)`` vanishes, by
Orlando's formula ``Delta_(m-1) = +- c_m^(m-1) prod_(i<k) (s_i + s_k)``) or at
infinity (the leading coefficient ``c_m(q)`` vanishes).  These are
polynomials in ``q``; ``Delta_(m-1)`` is computed exactly by evaluating it at
``m`` integers (Bareiss determinants) and interpolating.  Their real roots,
isolated exactly (:mod:`kharitonov_ude._realroots`), split the line into open
pieces of constant verdict; one exact Routh test per piece decides it.  At a
root of ``c_0`` or ``Delta_(m-1)`` (full degree) the polynomial is never
Hurwitz; at a root of ``c_m`` the degree drops and the (rational) point is
tested on its own.  No grid and no assumption that the set is one interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from numbers import Rational, Real

from ..exact import _realroots as rr
from .._errors import SpecError
from ..families._model import VERTEX_NAMES, UDEDesign
from ..stability._routh import hurwitz_exact

__all__ = ["ParameterRange", "AdmissibleT", "parameter_range", "admissible_T", "common_parameter_range"]


# ----------------------------------------------------------------------------
# exact helpers
# ----------------------------------------------------------------------------


def _fraction(field_name: str, value) -> Fraction:
    if isinstance(value, bool):
        raise SpecError(field_name, f"expected a number, got the boolean {str(value).lower()}")
    if isinstance(value, Fraction):
        return value
    if isinstance(value, Rational):
        return Fraction(int(value.numerator), int(value.denominator))
    if isinstance(value, Real):
        x = float(value)
        if not math.isfinite(x):
            raise SpecError(field_name, f"expected a finite number, got {x!r}")
        return Fraction(x)
    raise SpecError(field_name, f"expected a number, got {type(value).__name__} {value!r}")


def _coefficients(field_name: str, values) -> list[Fraction]:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise SpecError(field_name, f"expected a list of numbers (lowest power first), got {type(values).__name__}")
    out = [_fraction(f"{field_name}[{i}]", v) for i, v in enumerate(values)]
    if not out:
        raise SpecError(field_name, "expected at least one coefficient, got an empty list")
    return out


@dataclass
class _Pair:
    """One family ``D + q N``, exact, with its candidate polynomials in ``q``."""

    D: list[Fraction]
    N: list[Fraction]
    m: int
    raw_factors: list[list[int]] = field(default_factory=list)  # primitive, non-constant
    drop: Fraction | None = None  # where c_m(q) = 0 (the degree drops)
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
        return [d + q * n for d, n in zip(self.D, self.N)]


def _delta_poly(Di: list[int], Ni: list[int], m: int) -> list[Fraction]:
    """``Delta_(m-1)(q)`` of ``sum (Di + q Ni) s^i`` (generic degree m), exactly.

    A determinant of order ``m - 1`` whose entries are affine in ``q`` is a
    polynomial of degree at most ``m - 1``: ``m`` evaluations determine it.
    """
    xs = list(range(m))
    ys = []
    for q in xs:
        c = [d + q * n for d, n in zip(Di, Ni)]
        H = [[(c[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(m - 1)]
             for i in range(m - 1)]
        ys.append(rr.bareiss_det(H))
    return rr.interpolate_int(xs, ys)


def _make_pair(D, N, name: str = "") -> _Pair:
    prefix = f"{name}." if name else ""
    D = _coefficients(f"{prefix}D", D)
    N = _coefficients(f"{prefix}N", N)
    L = max(len(D), len(N))
    D = D + [Fraction(0)] * (L - len(D))
    N = N + [Fraction(0)] * (L - len(N))
    m = max((i for i in range(L) if D[i] != 0 or N[i] != 0), default=-1)
    if m < 0:
        raise SpecError(f"{prefix}D", "D + q N is the zero polynomial for every q; nothing to decide")
    D, N = D[: m + 1], N[: m + 1]
    pair = _Pair(D, N, m)
    if N[m] != 0:
        pair.drop = -D[m] / N[m]
    # Scale to integers (the roots in q do not change).
    den = 1
    for x in D + N:
        den = den * x.denominator // math.gcd(den, x.denominator)
    Di = [int(x * den) for x in D]
    Ni = [int(x * den) for x in N]
    candidates = [[Di[0], Ni[0]], [Di[m], Ni[m]]]
    if m >= 2:
        candidates.append(_delta_poly(Di, Ni, m))
    for poly in candidates:
        p = rr.int_primitive(poly)
        if len(p) >= 2 and p not in pair.raw_factors:  # constant or zero: no candidate points
            pair.raw_factors.append(p)
    return pair


# ----------------------------------------------------------------------------
# the set
# ----------------------------------------------------------------------------


@dataclass
class _End:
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
class _Piece:
    lo: _End | None  # None: -infinity
    hi: _End | None  # None: +infinity
    lo_closed: bool
    hi_closed: bool


def _bound_end(value: Fraction) -> _End:
    return _End(rr.RealRoot([], value, value), None)


def _coprime_basis(polys: list[list[int]]) -> tuple[list[list[int]], list[set[int]]]:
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
            rest = rr._divexact_int(b, g)
            f = rr._divexact_int(f, g)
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


def _separate(roots: list[rr.RealRoot]) -> list[rr.RealRoot]:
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


def _stable_pieces(pairs: list[_Pair], lower: Fraction | None, upper: Fraction | None) -> list[_Piece]:
    """The set of ``q`` in ``(lower, upper)`` where every family is Hurwitz."""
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
    basis, owners = _coprime_basis(factors)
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
    roots = _separate(roots)
    ends = [_End(r, r.poly, lookup[id(r)]) for r in roots]

    # Degree-drop points are rational: mark them exact, they are tested on their own.
    drops = {p.drop for p in pairs if p.drop is not None}
    for e in ends:
        for q in drops:
            if e.root.lo <= q <= e.root.hi and rr.sign_at(e.root.poly, q) == 0:
                e.root.lo = e.root.hi = q

    # Breakpoints: lower bound, candidate roots, upper bound.  Gaps between them
    # have one verdict each.
    left = _bound_end(lower) if lower is not None else None
    right = _bound_end(upper) if upper is not None else None
    points = ([left] if left else []) + ends + ([right] if right else [])

    def gap_point(a: _End | None, b: _End | None) -> Fraction:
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

    def stable(q: Fraction) -> bool:
        return all(hurwitz_exact(p.at(q)) for p in pairs)

    # Sequence: gap0, point0, gap1, point1, ..., gapK, each with its verdict.
    seq = []
    bounds = [None] + points + [None]
    for k in range(len(points) + 1):
        outside = (k == 0 and left is not None) or (k == len(points) and right is not None)
        seq.append(("gap", (not outside) and stable(gap_point(bounds[k], bounds[k + 1])), None))
        if k < len(points):
            e = points[k]
            ok = e is not left and e is not right and e.root.is_rational and e.root.lo in drops and stable(e.root.lo)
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
                    pieces.append(_Piece(current[0], e, current[1], False))
                    current = None
            prev_end = e
        else:
            if ok:
                if current is None:
                    current = [prev_end, False]
            else:
                if current is not None:
                    # the set ended at the previous point, which was in it
                    pieces.append(_Piece(current[0], prev_end, current[1], True))
                    current = None
    if current is not None:
        pieces.append(_Piece(current[0], None, current[1], False))
    return pieces


# ----------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------


def _float_or_none(e: _End | None):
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


def _to_range(pieces: list[_Piece], exact: bool, lower, upper) -> ParameterRange:
    intervals = tuple((_float_or_none(p.lo), _float_or_none(p.hi)) for p in pieces)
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


def _bounds(lower, upper, positive, exact=False):
    for name, flag in (("exact", exact), ("positive", positive)):
        if not isinstance(flag, bool):
            raise SpecError(name, f"expected True or False, got {flag!r}")
    lo = None if lower is None else _fraction("lower", lower)
    hi = None if upper is None else _fraction("upper", upper)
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
    lo, hi = _bounds(lower, upper, positive, exact)
    pair = _make_pair(D, N)
    return _to_range(_stable_pieces([pair], lo, hi), exact, lo, hi)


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
    """
    lo, hi = _bounds(lower, upper, positive, exact)
    if isinstance(families, (str, bytes)) or not hasattr(families, "__iter__"):
        raise SpecError("families", f"expected a list of (D, N) pairs, got {type(families).__name__}")
    families = list(families)
    for i, pair in enumerate(families):
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise SpecError(f"families[{i}]", "expected a pair (D, N) of coefficient lists")
    pairs = [_make_pair(D, N, f"families[{i}]") for i, (D, N) in enumerate(families)]
    if not pairs:
        raise SpecError("families", "expected at least one (D, N) pair, got none")
    return _to_range(_stable_pieces(pairs, lo, hi), exact, lo, hi)


# ----------------------------------------------------------------------------
# admissible filter time constants
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class AdmissibleT:
    """The exact set of filter time constants ``T > 0`` for which a UDE design
    with fixed gains is robustly stable.

    Attributes
    ----------
    intervals : tuple of (lo, hi)
        Open intervals, sorted and disjoint; ``hi`` is ``None`` for infinity.
    T_max : float or None
        Supremum of the interval that starts at 0 (every ``0 < T < T_max`` is
        admissible); ``None`` when that interval is unbounded, ``0.0`` when no
        small ``T`` works (for example ``Pm + Pk`` not Hurwitz).
    per_vertex : dict of str to ParameterRange
        The set of ``T > 0`` of each vertex polynomial ``P11, P12, P21, P22``.
    limiting : tuple of str
        The vertices that are unstable at ``T_max`` (they set it); empty when
        ``T_max`` is ``None`` or 0.
    exact_intervals, T_max_exact
        With ``exact=True``: the same as sympy algebraic numbers.
    k : tuple of float
        The gains the set is for.
    """

    intervals: tuple[tuple[float, float | None], ...]
    T_max: float | None
    per_vertex: dict
    limiting: tuple[str, ...] = ()
    exact_intervals: tuple | None = None
    T_max_exact: object = None
    k: tuple[float, ...] = ()

    def contains(self, T) -> bool:
        """Whether the float ``T`` is admissible."""
        T = float(T)
        return any(T > lo and (hi is None or T < hi) for lo, hi in self.intervals)

    def to_dict(self, detail: bool = False) -> dict:
        """JSON form: ``admissible_T`` (list of ``[lo, hi]``, ``hi`` null for
        infinity) and ``T_max`` (number or null); with ``detail`` also the
        per-vertex sets, the limiting vertices and, in exact mode, the exact ends."""
        def num(x):  # an end beyond the float range is unbounded for JSON
            return None if x is None or math.isinf(x) else x

        out = {"admissible_T": [[lo, num(hi)] for lo, hi in self.intervals], "T_max": num(self.T_max)}
        if detail:
            out["per_vertex"] = {name: [[lo, hi] for lo, hi in r.intervals] for name, r in self.per_vertex.items()}
            out["limiting"] = list(self.limiting)
            if self.exact_intervals is not None:
                out["admissible_T_exact"] = [[str(a), None if b is None else str(b)] for a, b in self.exact_intervals]
                out["T_max_exact"] = None if self.T_max_exact is None else str(self.T_max_exact)
        return out


def _exact(x) -> Fraction:
    return Fraction(x)


def vertex_families(design: UDEDesign) -> dict[str, tuple[list[Fraction], list[Fraction]]]:
    """Each vertex polynomial as ``D + T N``: ``D = Pm + Pk``, ``N = s K_j``, exactly.

    ``beta_i = am_i + k_i`` and ``beta_i + f_i`` are summed as exact rationals
    of the floats given, not rounded.
    """
    n = design.n
    beta = [_exact(a) + _exact(k) for a, k in zip(design.reference.am, design.k)]
    D = beta + [Fraction(1), Fraction(0)]
    out = {}
    for name, f in design.vertex_f().items():
        K = [b + _exact(fi) for b, fi in zip(beta, f)] + [Fraction(1)]
        out[name] = (D, [Fraction(0)] + K)
    assert len(D) == n + 2
    return out


def admissible_T(design: UDEDesign, exact: bool = False) -> AdmissibleT:
    """The exact set of ``T > 0`` for which the design (gains fixed) is robustly stable.

    By the paper's theorem the loop is robustly stable iff the four vertex
    polynomials ``Pm + Pk + T s K_j`` are Hurwitz; each is ``D + T N``, so the
    set is the intersection of four one-parameter stability sets
    (:func:`common_parameter_range` with ``T > 0``).  ``design.T`` is ignored.

    Parameters
    ----------
    design : UDEDesign
    exact : bool
        Also give the ends as sympy algebraic numbers.

    Returns
    -------
    AdmissibleT

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``am = 1``, ``k = 0``: ``T_max = 1``.

    >>> from kharitonov_ude import example
    >>> r = admissible_T(example("first-order"), exact=True)
    >>> r.T_max, r.T_max_exact
    (1.0, 1)
    """
    from .._validate import ude_design

    design = ude_design("design", design)
    if not isinstance(exact, bool):
        raise SpecError("exact", f"expected True or False, got {exact!r}")
    fams = vertex_families(design)
    names = list(fams)
    pairs = [_make_pair(D, N, name) for name, (D, N) in fams.items()]
    zero = Fraction(0)
    common = _to_range(_stable_pieces(pairs, zero, None), exact, zero, None)
    per_vertex = {name: _to_range(_stable_pieces([p], zero, None), False, zero, None) for name, p in zip(names, pairs)}
    T_max, T_max_exact, limiting = 0.0, None, ()
    if common.intervals and common.intervals[0][0] == 0.0:
        T_max = common.intervals[0][1]
        if exact:
            T_max_exact = common.exact_intervals[0][1]
        if T_max is not None:
            limiting = tuple(names[i] for i in sorted(common._sources[0][1]))
    elif exact:
        import sympy as sp

        T_max_exact = sp.Integer(0)
    intervals = tuple((0.0 if lo is None else lo, hi) for lo, hi in common.intervals)
    return AdmissibleT(intervals, T_max, per_vertex, limiting, common.exact_intervals, T_max_exact, tuple(design.k))


assert set(VERTEX_NAMES) == {"P11", "P12", "P21", "P22"}
