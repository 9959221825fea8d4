"""Robustness margins of any family (a UDE design at fixed ``k`` and ``T``, an
interval polynomial, an interval-plant loop, an affine polytope).

* ``decay_rate``: the largest ``alpha`` such that every root of every member
  ``Pc(f)``, ``f`` in the box, has real part ``<= -alpha``.  Vertices are not
  enough for this (a shifted interval family is no longer an interval
  family).  ``Pc`` is affine in ``f`` and the shift ``s -> s - alpha`` is
  linear in the coefficients, so the shifted family is a polytope of
  polynomials of fixed degree whose edges are the images of the box's
  ``n 2^(n-1)`` edges; by the edge theorem (Bartlett, Hollot & Lin 1988) it is
  Hurwitz iff every edge is.  Each edge is a segment, decided by Bialas'
  criterion (1985): ``p0 + l (p1 - p0)`` is Hurwitz for all ``l`` in ``[0, 1]``
  iff ``p0, p1`` are and ``H(p0)^-1 H(p1)`` has no real eigenvalue in
  ``(-inf, 0]``, equivalently ``det H(p_l) = c_0(l) Delta_(m-1)(l)`` has no
  root in ``(0, 1)``.  Robust stability after the shift is monotone in
  ``alpha``, so ``alpha`` is found by bisection to 1e-8 relative.  The
  polytope is the family's own (:meth:`PolynomialFamily.polytope`); for a UDE
  loop with an uncertain gain it is the frustum ``{(r, r f)}``, whose edges
  are again segments of polynomials.
* ``box_scaling``: the largest ``rho`` such that the box scaled by ``rho``
  about its centre stays robustly stable (boxes are nested, so the stable
  ``rho`` form one interval ``[0, rho*)``).  The family is affine in its
  parameters (for a UDE loop with an uncertain gain, only ``f`` is scaled and
  the gain interval kept), so each point of the test set of the scaled box is
  ``p(centre) + rho (p(vertex) - p(centre))``: the one-parameter method of
  :mod:`kharitonov_ude.stability._oneparam` gives ``rho*`` exactly when the
  test set holds points only; segments are scaled alike, and the exact
  stability set of segment families in ``rho``
  (:func:`~kharitonov_ude.stability._segment_range.segment_parameter_range`)
  gives ``rho*`` exactly.  A Schur family (``domain = "discrete"``, its test
  set the box's edges) goes the same way after the bilinear map
  ``z = (1 + s)/(1 - s)``, linear in the coefficients, so segments stay
  segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..exact import _realroots as rr
from .._errors import SpecError
from .._validate import real_number
from ..families._family import PolynomialFamily
from ..families._kinds import family_of, filter_constant, is_ude_loop
from ..exact._poly import denominator_lcm
from ..stability._oneparam import affine_family, stable_pieces
from ..stability._segments import point_verdicts, segment_is_stable, segment_verdicts
from ..stability._regions import int_shift, rows_to_float
from ._margin_types import Margins

__all__ = [
    "damping_ratio",
    "spectral_radius",
    "Margins",
    "margins",
    "decay_rate",
    "decays_faster_than",
    "box_scaling",
    "segment_is_stable",
    "MAX_EDGE_DIMENSION",
]

#: Uncertain coefficients (free box dimensions) above which the edge count
#: ``d 2^(d-1)`` makes the decay rate impractical.
MAX_EDGE_DIMENSION = 12

#: Relative accuracy of the decay rate (the issue asks for 1e-6).
DECAY_RTOL = 1e-8


# ----------------------------------------------------------------------------
# the polytope, exactly in integers
# ----------------------------------------------------------------------------




def _dyadic(x: float, resolution: float) -> Fraction:
    """A dyadic rational within ``resolution`` of ``x`` with few bits, so that
    the exact shifts stay small."""
    k = max(0, 1 - math.floor(math.log2(resolution)))
    return Fraction(round(Fraction(x) * 2**k), 2**k)


@dataclass
class ExactPolytope:
    """A family's polytope with its corners as integer polynomials (one common positive factor)."""

    corners_f: list[tuple[float, ...]]  # the corners' parameters
    corners: list[list[int]]
    edges: np.ndarray  # (E, 2) corner indices


def exact_polytope(family: PolynomialFamily) -> ExactPolytope:
    """The corners and edges of a family's polytope, corners scaled to integers.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> len(exact_polytope(example("servo").family()).corners)
    4
    """
    poly = family.polytope(MAX_EDGE_DIMENSION)
    den = denominator_lcm(c for p in poly.corners for c in p)
    ints = [[int(c * den) for c in p] for p in poly.corners]
    if ints and ints[0][-1] < 0:  # a negative leading coefficient (degree invariance: all corners alike)
        ints = [[-c for c in p] for p in ints]
    return ExactPolytope(list(poly.members), ints, poly.edges)


def polytope_decays_faster(box: ExactPolytope, *args):
    """Whether every member shifted by ``alpha`` (a dyadic rational, or a
    float taken exactly) is Hurwitz; with the failing corners (indices) or,
    if all corners pass, the failing edges.

    Called as ``polytope_decays_faster(box, alpha)``; the older form
    ``polytope_decays_faster(box, corners, alpha)`` is still accepted (the
    float corners are not needed any more).

    The shifted corners are computed exactly and rounded once, so every float
    coefficient has its exact sign and a relative error below 2^-53; the
    float Routh and Bialas tests decide only when clear by a margin, the rest
    is decided exactly on the integers.
    """
    alpha = Fraction(args[-1])
    k = alpha.denominator.bit_length() - 1
    R = [int_shift(P, alpha) for P in box.corners]
    S, lossless = rows_to_float(R, k)
    verdict = point_verdicts(R, floats=(S, lossless))
    bad = np.flatnonzero(~verdict)
    if bad.size:
        return False, ("vertex", bad.tolist())
    if box.edges.size == 0:
        return True, None
    failing = []
    for start in range(0, len(box.edges), 4096):
        block = box.edges[start : start + 4096]
        stable = segment_verdicts([(R[a], R[b]) for a, b in block.tolist()],
                                  floats=(S[block[:, 0]], S[block[:, 1]], lossless[block[:, 0]] & lossless[block[:, 1]]))
        failing += (start + np.flatnonzero(~stable)).tolist()
    if failing:
        return False, ("edge", failing)
    return True, None


@dataclass(frozen=True)
class DecayRate:
    """The decay rate and what limits it (see :func:`decay_rate`)."""

    value: float
    kind: str  # "vertex" or "edge"
    limits: tuple  # f of the limiting corners, or (f_start, f_end) of the limiting edges


def _decay(family: PolynomialFamily) -> DecayRate:
    box = exact_polytope(family)
    Cf = rows_to_float(box.corners, 0)[0]  # the corners, scaled
    # An upper bound: no member decays faster than its own slowest root.
    try:
        with np.errstate(all="ignore"):
            roots = [np.roots(row[::-1]) for row in Cf]
        if not all(np.all(np.isfinite(r)) for r in roots):
            raise np.linalg.LinAlgError("non-finite roots")
    except np.linalg.LinAlgError:
        field_name, what = ("controller.T", "Pc") if family.kind == "ude" else (family.kind, "the family")
        raise SpecError(
            field_name,
            f"the coefficients of {what} span more than the float range, so the decay-rate search cannot start",
        ) from None
    slowest = max(float(np.max(r.real)) for r in roots)
    scale = max(max(float(np.max(np.abs(r))) for r in roots), abs(slowest), 1e-300)
    floor = 1e-13 * scale  # absolute resolution, for a decay rate at 0
    # A robustly stable family decays at a rate >= 0 however stiff it is (a slow root far below
    # the fast ones' rounding level): bracket from 0 and resolve relatively, not to `floor`.
    robust = polytope_decays_faster(box, Fraction(0))[0]
    finest = 1e-300 if robust else floor * 1e-3

    def test(x: float, resolution: float):
        a = _dyadic(x, max(resolution, finest))
        ok, limit = polytope_decays_faster(box, a)
        return ok, limit, float(a)

    hi, step = -slowest, 1e-9 * scale
    while True:
        ok, limit, hi = test(hi, step * 1e-3)
        if not ok:
            break
        hi += step
        step *= 4
    width = max(1e-3 * scale, abs(hi) * 1e-3)
    while True:
        ok, _, lo = test(hi - width, width * 1e-3)
        if ok:
            break
        width *= 4
    if robust and lo < 0:
        lo = 0.0
    absolute = 1e-300 if robust else floor
    while hi - lo > DECAY_RTOL * max(abs(lo), abs(hi)) and hi - lo > absolute:
        # from lo = 0, shrink geometrically: the rate may lie many decades below hi
        target, resolution = (hi / 16, hi / 128) if lo == 0.0 else (0.5 * (lo + hi), (hi - lo) / 8)
        ok, failing, mid = test(target, resolution)
        if ok:
            lo = mid
        else:
            hi, limit = mid, failing
    kind, idx = limit
    if kind == "vertex":
        limits = tuple(box.corners_f[i] for i in idx)
    else:
        limits = tuple((box.corners_f[box.edges[i][0]], box.corners_f[box.edges[i][1]]) for i in idx)
    return DecayRate(float(lo), kind, limits)


def _margin_family(target, multilinear: bool = False) -> PolynomialFamily:
    """The family of ``target`` for the edge theorem; with ``multilinear`` a ParametricFamily passes too."""
    family = family_of(target, purpose="the margins need", field="design")
    if family.is_mapping and not multilinear:
        free = [n for n, lo, hi in zip(family.names, family.lower, family.upper) if lo != hi]
        raise SpecError("parameters", f"the coefficients are {family.dependence} in the parameters "
                        f"({', '.join(free)}): the decay rate, damping and box scaling are computed by the edge "
                        "theorem, for families affine in their parameters")
    return family


def decays_faster_than(target, alpha) -> bool:
    """Whether every root of every member has real part ``< -alpha`` (exact).

    The predicate whose bisection gives :func:`decay_rate`: the edge theorem
    on the box with the Bialas segment test on each edge shifted by
    ``alpha`` (a float is taken as the rational it is).  A family multilinear
    in its parameters: the mapping theorem on ``p(s - alpha, q)`` (a verdict
    that runs out of its budget is a False).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> d = example("first-order").with_T(0.5)
    >>> decays_faster_than(d, 0.49), decays_faster_than(d, 0.5)
    (True, False)
    """
    alpha = Fraction(real_number("alpha", alpha)) if not isinstance(alpha, Fraction) else alpha
    family = _margin_family(target, multilinear=True)
    if family.is_mapping:  # one exact mapping verdict on p(s - alpha, q); its budget is a no
        from ._parametric_check import mapping_verdict, shifted

        verdict = mapping_verdict(shifted(family.characteristic, alpha), family.box())
        return verdict is not None and verdict.robustly_stable is True
    return polytope_decays_faster(exact_polytope(family), alpha)[0]


def decay_rate(target) -> float:
    """The largest ``alpha`` such that every root of every member has ``Re <= -alpha``.

    Edge theorem on the box in ``f`` with an exact-when-in-doubt Bialas test
    on each shifted edge, bisection on ``alpha`` to 1e-8 relative.  The value
    returned is on the safe side: every member's roots satisfy
    ``Re < -decay_rate``.  Negative when the family is not robustly stable.
    A family multilinear in its parameters: bisection on exact mapping
    verdicts to 1e-6 relative (as :func:`margins` does).

    Examples
    --------
    ``x' = f x + u`` with ``0.5 <= f <= 2``, ``am = 1``, ``k = 0``, ``T = 0.5``:
    the slowest member is ``f = 2`` (``0.5 s^2 + 0.5 s + 1``, roots ``-1/2 +- j sqrt(7)/2``).

    >>> from kharitonov_ude import example
    >>> round(decay_rate(example("first-order").with_T(0.5)), 6)
    0.5
    """
    family = _margin_family(target, multilinear=True)
    if family.is_mapping:
        from ._parametric_check import mapping_decay_rate

        return float(mapping_decay_rate(family)[0])
    return _decay(family).value


# ----------------------------------------------------------------------------
# box scaling
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class BoxScaling:
    value: float | None
    limiting: tuple[str, ...]
    exact: object = None


def _scaled_tests(family: PolynomialFamily):
    """The test set as functions of ``rho``: for each element, ``(name, D, N_start, N_end)`` with the
    element's ends ``D + rho N`` (``N_end`` None for a point), exactly.

    The members are scaled about the centre of the box (the gain, if
    uncertain, is kept); the family is affine in the scaled parameters.
    """
    centre = [(Fraction(a) + Fraction(b)) / 2 for a, b in zip(family.lower, family.upper)]
    g = family.gain_index
    out = []
    for t in family.tests:
        def at(member):
            m = [Fraction(x) for x in member]
            c = list(centre)
            if g is not None:
                c[g] = m[g]
            pc = family.polynomial(c)
            pm = family.polynomial(m)
            return pc, tuple(x - y for x, y in zip(pm, pc))

        D, N0 = at(t.start_member)
        if t.end_member is None:
            out.append((t.name, D, N0, None))
        else:
            D1, N1 = at(t.end_member)
            out.append((t.name, D, N0, (D1, N1)))
    return out


def _scaled_stable(scaled, rho: Fraction, discrete: bool = False) -> bool:
    from ._robust import segment_verdicts, point_verdicts

    if discrete:
        from ..stability._regions import is_schur, segment_is_schur

        for _name, D, N0, end in scaled:
            start = [d + rho * n for d, n in zip(D, N0)]
            if end is None:
                if not is_schur(start):
                    return False
            elif not segment_is_schur(start, [d + rho * n for d, n in zip(*end)]):
                return False
        return True

    points, segs = [], []
    for _name, D, N0, end in scaled:
        start = [d + rho * n for d, n in zip(D, N0)]
        if end is None:
            points.append(start)
        else:
            segs.append((start, [d + rho * n for d, n in zip(*end)]))
    ends = points + [p for s in segs for p in s]
    if not point_verdicts(ends).all():
        return False
    return bool(segment_verdicts(segs).all()) if segs else True


def _box_scaling(family: PolynomialFamily, exact: bool = False) -> BoxScaling:
    scaled = _scaled_tests(family)
    discrete = family.domain == "discrete"
    zero = None
    if not _scaled_stable(scaled, Fraction(0), discrete):
        if exact:
            import sympy as sp

            zero = sp.Integer(0)
        return BoxScaling(0.0, (), zero)
    if not discrete and all(end is None for _n, _D, _N, end in scaled):
        names = [name for name, *_ in scaled]
        pairs = [affine_family(D, N, name) for name, D, N, _ in scaled]
        for piece in stable_pieces(pairs, None, None):
            below = piece.lo is None or rr.compare(piece.lo.root, 0) < 0
            above = piece.hi is None or rr.compare(piece.hi.root, 0) > 0
            if below and above:
                if piece.hi is None:
                    return BoxScaling(None, (), None)
                limiting = tuple(names[i] for i in sorted(piece.hi.sources))
                return BoxScaling(float(piece.hi), limiting, piece.hi.sympy() if exact else None)
        raise ArithmeticError("the centre is stable but no piece contains rho = 0")  # pragma: no cover
    # Segments (and, in discrete time, points as segments of length zero): each end is affine in rho, so
    # each segment is A(rho) + l B(rho) with coefficients affine in rho: the exact stability set of segment
    # families in rho.  On the disc the bilinear map z = (1 + s)/(1 - s) (linear in the coefficients, so
    # segments stay segments) makes "Schur" "Hurwitz of the nominal degree" (the degree drops only where
    # a member has the root z = -1, which is not Schur: the end condition c_m = 0 is a candidate point).
    from ..stability._segment_range import segment_parameter_range

    if discrete:
        from ..stability._regions import schur_to_hurwitz as to_continuous
    else:
        def to_continuous(p):
            return p
    names, segments = [], []
    for name, D, N0, end in scaled:
        D1, N1 = end if end is not None else (D, N0)
        D, N0, D1, N1 = (to_continuous(list(p)) for p in (D, N0, D1, N1))
        segments.append(([[d, n] for d, n in zip(D, N0)],
                         [[d1 - d, n1 - n] for d, n, d1, n1 in zip(D, N0, D1, N1)]))
        names.append(name)
    r = segment_parameter_range(segments, exact=exact)
    for k, (lo, hi) in enumerate(r.intervals):
        if (lo is None or lo < 0 or (lo == 0 and r.closed[k][0])) and (hi is None or hi > 0):
            if hi is None:
                return BoxScaling(None, (), None)
            limiting = tuple(names[i] for i in sorted(r.sources[k][1]))
            return BoxScaling(hi, limiting, r.exact_intervals[k][1] if exact else None)
    raise ArithmeticError("the centre is stable but no piece contains rho = 0")  # pragma: no cover


def box_scaling(target) -> float | None:
    """The largest ``rho`` such that the box scaled by ``rho`` about its centre is robustly stable.

    ``1`` is the given box; ``None`` when every scaling is stable; ``0.0`` when
    even the centre is not.  Exact (the one-parameter method on the four
    vertex polynomials ``Pc(centre) + rho T s (f_vertex - centre)``).

    Examples
    --------
    For ``x' = f x + u`` (``f1 = -f`` in ``[-2, -0.5]``) at ``T = 0.5``,
    ``Pc = T s^2 + (1 + T (1 + f1)) s + 1``; the vertex
    ``f1 = -1.25 - 0.75 rho`` loses stability where ``1 + T (1 + f1) = 0``,
    i.e. ``rho = 7/3``:

    >>> from kharitonov_ude import example
    >>> round(box_scaling(example("first-order").with_T(0.5)), 12)
    2.333333333333
    """
    return _box_scaling(_margin_family(target)).value


# ----------------------------------------------------------------------------
# both
# ----------------------------------------------------------------------------


def margins(target, exact: bool = False) -> Margins:
    """Decay rate and box scaling of a family (a UDE design needs its ``T``).

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, IntervalPlantLoop, AffinePolynomial, a model in named parameters, or PolynomialFamily
        A family multilinear in its parameters gets the decay rate and box
        scaling by bisection on exact mapping verdicts, to 1e-6 relative and
        on the safe side
        (:func:`kharitonov_ude.analysis._parametric_check.mapping_margins`), and
        the damping ratio by branch and bound on sub-box vertex polytopes, a
        certified lower bound within 1e-3 (:func:`~kharitonov_ude.analysis._parametric_check.mapping_damping`).
    exact : bool
        Also give ``box_scaling`` as a sympy algebraic number (families affine
        in their parameters, continuous or discrete time).

    Returns
    -------
    Margins

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> m = margins(example("first-order").with_T(0.5))
    >>> round(m.decay_rate, 6), round(m.box_scaling, 6)
    (0.5, 2.333333)
    >>> import kharitonov_ude as ku
    >>> m = ku.margins(ku.example("servo"), exact=True)
    >>> round(m.decay_rate, 6), m.decay_limit_kind, m.decay_limits
    (2.623314, 'vertex', ((425.0, 0.0),))
    >>> round(m.box_scaling, 6), m.box_limiting
    (10.279128, ('P11',))
    """
    if not isinstance(exact, bool):
        raise SpecError("exact", f"expected True or False, got {exact!r}")
    from dataclasses import replace

    family = family_of(target, purpose="the margins need", field="design")
    T = filter_constant(target, "the margins need")  # None for a kind without a filter time constant
    k = tuple(target.k) if is_ude_loop(target) else ()
    if family.is_mapping:  # multilinear: bisection on exact mapping verdicts
        from ._parametric_check import mapping_margins

        zeta, where = _mapping_damping(family)
        return replace(mapping_margins(family), T=T, k=k, damping_ratio=zeta, damping_limit=where)
    bs = _box_scaling(family, exact)
    if family.domain == "discrete":
        radius, where = _extreme(family, "spectral_radius")
        return Margins(None, bs.value, "", (), bs.limiting, bs.exact, T, k, None, None, radius, where)
    dr = _decay(family)
    zeta, where = _extreme(family, "damping_ratio")
    return Margins(dr.value, bs.value, dr.kind, dr.limits, bs.limiting, bs.exact, T, k, zeta, where)


def _extreme(family: PolynomialFamily, quantity: str) -> tuple[float, dict]:
    """The smallest damping ratio or the largest root modulus over the family's polytope, and where."""
    from ..stability._regions import largest_root_modulus, smallest_damping_ratio

    poly = family.polytope(MAX_EDGE_DIMENSION)
    corners = [list(c) for c in poly.corners]
    edges = [tuple(int(x) for x in e) for e in poly.edges]
    extreme = (smallest_damping_ratio if quantity == "damping_ratio" else largest_root_modulus)(corners, edges)
    if extreme.kind == "corner":
        q = poly.members[extreme.index]
    else:
        q = family.member_at(family.edge_element(poly, extreme.index), extreme.l)
    where = {"kind": extreme.kind, "member": family.describe_member(q) or {"coefficients": list(q)},
             "coefficients": [float(c) for c in extreme.member]}
    if quantity == "damping_ratio" and not extreme.certified:
        where["certified"] = False
    return float(extreme.value), where


def _mapping_damping(family) -> tuple[float | None, dict | None]:
    """The damping ratio of a multilinear family (branch and bound on vertex polytopes) and where;
    ``(None, None)`` for polynomial dependence."""
    from ..families._parametric_family import box_corners
    from ._parametric_check import mapping_damping

    got = mapping_damping(family)
    if got is None:  # polynomial dependence
        return None, None
    if math.isnan(got.value):  # no bound within the budget: say so
        return None, {"kind": "undecided", "boxes": got.boxes,
                      "reason": f"no bound within {got.boxes} sub-boxes of the branch and bound: the vertex "
                                "polytope of some sub-box still reaches the right half-plane (lightly damped "
                                "members over a wide box)"}
    corners = {tuple(float(x) for x in c) for c in box_corners(list(zip(family.lower, family.upper)))}
    where = {"kind": "corner" if got.member in corners else "member", "member": family.describe_member(got.member),
             "coefficients": list(got.coefficients), "upper_bound": got.upper, "boxes": got.boxes}
    if not got.certified:
        where["certified"] = False
    return got.value, where


def damping_ratio(target) -> float:
    """The smallest damping ratio ``-Re(s)/|s|`` of any root of any member (exact edge tests, bisection).

    By the edge theorem on the damping sector (Bartlett, Hollot & Lin 1988):
    every edge of the family's polytope is tested exactly on the sector's
    boundary.  Certified on the safe side, to ~1e-9 relative.  A family
    multilinear in its parameters: a certified lower bound within 1e-3 of a
    member's damping ratio, by branch and bound on the vertex polytopes of
    sub-boxes (:func:`~kharitonov_ude.analysis._parametric_check.mapping_damping`).

    Raises
    ------
    SpecError
        A family polynomial in its parameters, a discrete-time family, or a
        multilinear family that the branch and bound cannot bound within its
        budget (a member near the stability boundary).

    Examples
    --------
    The servo at ``T = 5 ms``: the least damped member is the corner ``f = (0, 25)``.

    >>> import kharitonov_ude as ku
    >>> round(ku.damping_ratio(ku.example("servo")), 4)
    0.9418
    """
    family = _margin_family(target, multilinear=True)
    if family.is_mapping:
        if family.dependence != "multilinear":
            raise SpecError("parameters", "the coefficients are polynomial in the parameters: the damping ratio "
                            "needs a family affine or multilinear in them (the hull of the vertex images)")
        value, where = _mapping_damping(family)
        if value is None:
            raise SpecError("parameters", f"the damping ratio: {where['reason']}")
        return value
    if family.domain == "discrete":
        raise SpecError("domain", "the damping ratio is a continuous-time measure; a discrete-time family has "
                        "spectral_radius")
    return _extreme(family, "damping_ratio")[0]


def spectral_radius(target) -> float:
    """The largest ``|z|`` of any root of any member of a discrete-time family (exact edge tests).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> round(ku.spectral_radius(ku.IntervalPolynomial([0.1, 0.2, 1], [0.2, 0.3, 1], domain="discrete")), 6)
    0.447214
    """
    family = _margin_family(target)
    if family.domain != "discrete":
        raise SpecError("domain", "the spectral radius is for discrete-time families (domain = \"discrete\")")
    return _extreme(family, "spectral_radius")[0]
