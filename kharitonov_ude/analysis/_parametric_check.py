"""Verdicts on families in named parameters: the exact test set of their class, or the mapping theorem.

:func:`kharitonov_ude.check` sends the models of
:mod:`kharitonov_ude.families._parametric_models` and :class:`ParametricFamily`
here.  A family whose plant polynomials are interval polynomials in their
parameters (``"box"``) or whose coefficients are affine in them (``"affine"``) is
a :class:`PolynomialFamily` with an exact finite test set, decided by
:func:`decide_test_set`; a multilinear or polynomial one by
:func:`kharitonov_ude.check_multilinear`, whose verdict may be None (budget).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from .._errors import SpecError
from .._validate import describe
from ..families._kinds import FAMILY_KIND, kind_of
from ..families._parametric_family import ParametricFamily, box_corners
from ._mapping import MAPPING_BUDGET, check_mapping_dimension, check_multilinear
from ._margin_types import Margins
from ._robust import RobustVerdict, check, family_dependence

__all__ = ["check_parametric", "family_dependence", "mapping_verdict", "mapping_decay_rate", "mapping_damping",
           "MappingDamping", "shifted"]


def check_parametric(target, *, budget: int | None = None, dask=None) -> RobustVerdict:
    """Robust stability of a model in named parameters (or of its family model): :func:`check`, kept as a name.

    Parameters
    ----------
    target : UncertainPolynomial, ParametricPlantLoop, ParametricUDEDesign, PolynomialFamily or ParametricFamily
    budget : int, optional
        Most sub-boxes of the mapping test (default 20 000).
    dask : None, str or distributed.Client
        Sub-boxes (mapping) or segments (edges, GKT) on dask; the same answer.

    Returns
    -------
    RobustVerdict
        ``kind = "parametric"``, ``dependence`` set; ``counterexample_member`` is
        ``{"parameters": {name: value}}``; for the mapping test ``mapping`` holds
        the certified share of the box and the boxes examined, and
        ``robustly_stable`` is None when the budget ran out.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> v = check_parametric(ku.UncertainPolynomial("(s + a)(s + b)(s + 1) + 1/2", {"a": (0, 2), "b": (0, 2)}))
    >>> v.robustly_stable, v.method, v.dependence, v.counterexample_member["parameters"]
    (False, 'mapping', 'multilinear', {'a': 0.0, 'b': 0.0})
    """
    kind = kind_of(target)
    if kind is None or (kind.name != "parametric" and kind is not FAMILY_KIND):
        raise SpecError("target", f"expected a model in named parameters, got {describe(target)}")
    return check(target, budget=budget, dask=dask)


# ----------------------------------------------------------------------------
# margins of a multilinear family: bisection on exact mapping verdicts
# ----------------------------------------------------------------------------

#: Relative resolution of the decay rate and the box scaling of a multilinear family.
MAPPING_MARGIN_RTOL = 1e-6


def shifted(poly, alpha):
    """``p(s - alpha, q)``, exactly: its roots are those of ``p`` moved right by ``alpha``.

    Examples
    --------
    >>> from kharitonov_ude import parse_polynomial
    >>> shifted(parse_polynomial("s^2 + a s + 1", ("a",)), 1).to_text()
    's^2 + (a - 2) s - a + 2'
    """

    from ..families._parametric import from_terms

    alpha = Fraction(alpha)
    terms: dict = {}
    import math

    for (k, e), c in poly.terms().items():
        for i in range(k + 1):  # (s - alpha)^k = sum_i C(k, i) s^i (-alpha)^(k - i)
            v = c * math.comb(k, i) * (-alpha) ** (k - i)
            if v:
                terms[(i, e)] = terms.get((i, e), Fraction(0)) + v
    return from_terms(poly.names, terms)


def mapping_verdict(poly, box, budget=None):
    """:func:`check_multilinear` of ``poly`` on ``box``, None when a leading coefficient vanishes on it.

    The verdict's ``robustly_stable`` is True, False or None (budget); callers
    that must be sure take only True.

    Examples
    --------
    >>> from fractions import Fraction
    >>> from kharitonov_ude import parse_polynomial
    >>> p = parse_polynomial("(s + a)(s + b)", ("a", "b"))
    >>> mapping_verdict(p, [(Fraction(1), Fraction(2)), (Fraction(3), Fraction(4))]).robustly_stable
    True
    """
    budget = MAPPING_BUDGET if budget is None else budget
    try:
        return check_multilinear(poly, box, budget)
    except SpecError as exc:
        if "leading coefficient" in exc.problem:
            return None
        raise


def mapping_decay_rate(family: ParametricFamily, budget: int | None = None):
    """``(decay rate, limit)`` of a multilinear family by bisection on exact mapping verdicts
    (see :func:`mapping_margins`); ``limit`` the unstable member found just beyond it (or None).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> fam = ku.UncertainPolynomial("(s + a)(s + b)", {"a": (1, 2), "b": (3, 4)}).family()
    >>> round(mapping_decay_rate(fam)[0], 5)
    1.0
    """

    import numpy as np

    budget = MAPPING_BUDGET if budget is None else budget
    poly = family.characteristic
    box = family.box()
    centre = family.polynomials([family.centre()])[0]
    slowest = float(np.roots(centre[::-1]).real.max())
    # decay rate: hi from the centre member (no member decays faster than it), lo searched downwards
    hi = -slowest
    lo, step, limit = hi - max(1.0, abs(hi)), max(1.0, abs(hi)), None
    while True:
        r = mapping_verdict(shifted(poly, Fraction(lo)), box, budget)
        if r is not None and r.robustly_stable:
            break
        if r is not None and r.counterexample is not None:
            limit = r.counterexample
        hi, lo, step = lo, lo - 2 * step, 2 * step
    while hi - lo > MAPPING_MARGIN_RTOL * max(abs(lo), abs(hi), 1e-12):
        mid = (lo + hi) / 2
        r = mapping_verdict(shifted(poly, Fraction(mid)), box, budget)
        if r is not None and r.robustly_stable:
            lo = mid
        else:
            hi = mid
            if r is not None and r.counterexample is not None:
                limit = r.counterexample
    return lo, limit


def mapping_margins(family: ParametricFamily, budget: int | None = None):
    """Decay rate and box scaling of a multilinear family, by bisection on exact mapping verdicts.

    The decay rate is the largest ``alpha`` such that ``p(s - alpha, q)`` is robustly Hurwitz (every
    root of every member at ``Re s < -alpha``); the box scaling the largest ``rho`` such that the
    box scaled by ``rho`` about its centre is robustly stable.  Both are monotone, so bisection to
    :data:`MAPPING_MARGIN_RTOL` finds them; each step is an exact verdict of
    :func:`check_multilinear`, and a step that runs out of its budget counts as a failure, so both
    values are certified (on the safe side).  The damping ratio is :func:`mapping_damping`'s (set by
    :func:`kharitonov_ude.margins`).

    Returns
    -------
    Margins
        ``decay_limit_kind = "member"`` with the unstable member found just beyond the decay rate.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> fam = ku.UncertainPolynomial("(s + a)(s + b)", {"a": (1, 2), "b": (3, 4)}).family()
    >>> m = mapping_margins(fam)
    >>> round(m.decay_rate, 5), round(m.box_scaling, 5)      # the slowest root is -a = -1; a reaches 0 at rho = 3
    (1.0, 3.0)
    """

    budget = MAPPING_BUDGET if budget is None else budget
    poly = family.characteristic
    box = family.box()
    decay, limit = mapping_decay_rate(family, budget)
    # box scaling about the centre
    c = [(a + b) / 2 for a, b in box]
    w = [(b - a) / 2 for a, b in box]

    def scaled(rho):
        rho = Fraction(rho)
        return [(ci - rho * wi, ci + rho * wi) for ci, wi in zip(c, w)]

    def ok(rho):
        r = mapping_verdict(poly, scaled(rho), budget)
        return r is not None and r.robustly_stable

    if not ok(0):
        rho = 0.0
    else:
        lo_r, hi_r = 0.0, 1.0
        while ok(hi_r):
            lo_r, hi_r = hi_r, 2 * hi_r
            if hi_r > 2.0**40:
                lo_r = None
                break
        if lo_r is None:
            rho = None
        else:
            while hi_r - lo_r > MAPPING_MARGIN_RTOL * hi_r:
                mid = (lo_r + hi_r) / 2
                lo_r, hi_r = (mid, hi_r) if ok(mid) else (lo_r, mid)
            rho = lo_r
    member = () if limit is None else (tuple(float(limit[n]) for n in family.names),)
    return Margins(float(decay), rho, "member", member, ())


# ----------------------------------------------------------------------------
# damping ratio of a multilinear family: branch and bound on vertex polytopes
# ----------------------------------------------------------------------------

#: Most sub-boxes the damping-ratio branch and bound examines.
DAMPING_BOX_BUDGET = 400
#: The branch and bound stops when the certified bound is this close (relative) to a member's damping.
DAMPING_RTOL = 1e-3


@dataclass(frozen=True)
class MappingDamping:
    """The smallest damping ratio of a multilinear family, bracketed.

    Attributes
    ----------
    value : float
        The certified lower bound (every root of every member has damping ratio ``-Re s / |s|`` above it)
        when ``certified``; otherwise the damping ratio (``<= 0``) of a member that is not Hurwitz.
    upper : float
        The smallest damping ratio of a member found (``member``): the true value lies in ``[value, upper]``.
    member : tuple of float
        That member's parameters.
    coefficients : tuple of float
        Its characteristic polynomial, lowest power first.
    certified : bool
    boxes : int
        Sub-boxes examined.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> fam = ku.UncertainPolynomial("(s + a)(s^2 + b s + 1)", {"a": (1, 2), "b": (1, 2)}).family()
    >>> d = mapping_damping(fam)
    >>> d.member, round(d.upper, 6), d.certified      # s^2 + s + 1 at b = 1: damping ratio 1/2
    ((1.0, 1.0), 0.5, True)
    """

    value: float
    upper: float
    member: tuple
    coefficients: tuple
    certified: bool
    boxes: int


#: With at most this many certified sub-boxes, each one's own bound (a bisection to 1e-9) tightens the value.
TIGHTEN_LEAVES = 8
#: When the budget runs out, an open sub-box is certified at the first of these fractions of the value that it passes.
BUDGET_LADDER = (Fraction(9, 10), Fraction(1, 2), Fraction(1, 10), Fraction(0))


def _all_pairs(corners) -> list[tuple[int, int]]:
    return [(a, b) for a in range(len(corners)) for b in range(a + 1, len(corners))]


def mapping_damping(family: ParametricFamily, rtol: float = DAMPING_RTOL,
                    max_boxes: int = DAMPING_BOX_BUDGET) -> MappingDamping | None:
    """The smallest damping ratio of a family multilinear in its parameters, certified on the safe side.

    A multilinear coefficient map sends a box into the convex hull of its vertex images, so the
    members over a sub-box lie in the polytope of its vertex polynomials, whose roots lie in a damping
    sector iff those of every edge do (the edge theorem; every pair of vertices is taken as an edge).
    With ``best`` the least damping ratio of a member seen so far (the vertices and centres of the
    sub-boxes, float roots), every sub-box is tested exactly against the sector of
    ``zeta = best (1 - rtol)`` (:func:`kharitonov_ude.stability._regions.family_in_region`) and halved
    until it passes; a sub-box that passed stays certified as ``best`` falls.  ``value`` is that ``zeta``
    once every sub-box passed (or, with at most :data:`TIGHTEN_LEAVES` sub-boxes, the larger of it and
    their own certified bounds), so the true value lies in ``[value, upper]`` with ``upper = best``.  When
    ``max_boxes`` runs out first, the open sub-boxes' own certified bounds
    (:func:`~kharitonov_ude.stability._regions.smallest_damping_ratio`) lower ``value``.  None for
    polynomial dependence (the vertex hull does not hold the family).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> lag = ku.load_spec("examples/servo-lag.toml").parametric
    >>> d = mapping_damping(lag.family())
    >>> d.certified, d.value <= d.upper <= d.value * (1 + 1e-3)
    (True, True)

    The quadratic factor's damping ratio ``(1 + t) / (2 sqrt(1 + 4 t))`` is least at ``t = 1/2`` (``sqrt(3)/4``),
    inside the box, for every ``a``:

    >>> fam = ku.UncertainPolynomial("(s + a)(s^2 + (1 + t) s + 1 + 4 t)", {"a": (1, 2), "t": (0, 1)}).family()
    >>> d = mapping_damping(fam)
    >>> round(d.upper, 6), d.member[1], d.value <= 3 ** 0.5 / 4 <= d.upper * (1 + 1e-12)
    (0.433013, 0.5, True)
    """
    import numpy as np

    from ..stability._regions import damping_sector, family_in_region, smallest_damping_ratio
    from ..stability._routh import is_hurwitz
    from ._montecarlo import damping_of_rows

    if family.dependence != "multilinear":
        return None
    check_mapping_dimension(family.characteristic, family.free_parameters())  # before 2^d corners per box
    best = [np.inf, None, None]  # the least damped member seen: damping ratio, parameters, coefficients

    def members(box):
        """The vertex polynomials of ``box`` (and its centre's), updating ``best``; or the unstable member found."""
        qs = box_corners(box) + [[(a + b) / 2 for a, b in box]]
        polys = [family.polynomial(q) for q in qs]
        damp = damping_of_rows(np.array([[float(c) for c in p] for p in polys]))
        for q, p, z in zip(qs, polys, damp):
            if not z > 0 and not is_hurwitz(p):
                return None, (q, p)
            if z < best[0]:
                best[:] = [float(z), q, p]
        return [list(p) for p in polys[:-1]], None

    def result(value, certified, where=None):
        q, p = where if where is not None else best[1:]
        return MappingDamping(value, best[0] if where is None else value, tuple(float(x) for x in q),
                              tuple(float(c) for c in p), certified, boxes)

    def unstable_result(found):
        z = float(damping_of_rows(np.array([[float(c) for c in found[1]]]))[0])
        return result(min(z, 0.0), False, found)

    def threshold() -> Fraction:
        return Fraction(max(best[0] * (1 - rtol), 0.0))

    root = family.box()
    widths = [max(b - a, Fraction(0)) for a, b in root]
    boxes = 0
    open_boxes, leaves = [root], []
    while open_boxes:
        if boxes >= max_boxes:
            break
        box = open_boxes.pop()
        boxes += 1
        corners, unstable = members(box)
        if unstable is not None:
            return unstable_result(unstable)
        zeta = threshold()
        if family_in_region(corners, _all_pairs(corners), damping_sector(zeta * zeta)):
            leaves.append(corners)
            continue
        j = max(range(len(box)), key=lambda i: (box[i][1] - box[i][0]) / widths[i] if widths[i] else -1)
        mid = (box[j][0] + box[j][1]) / 2
        for half in ((box[j][0], mid), (mid, box[j][1])):
            child = list(box)
            child[j] = half
            open_boxes.append(child)
    value = float(threshold())
    if not open_boxes and len(leaves) <= TIGHTEN_LEAVES:  # few sub-boxes: their own bounds are tighter
        value = max(value, min(smallest_damping_ratio(c, _all_pairs(c)).value for c in leaves))
    for box in open_boxes:  # the budget ran out: each open sub-box's bound from a short ladder of sectors
        corners, unstable = members(box)  # its vertices and centre are new (midpoints of its parent's edges)
        if unstable is not None:
            return unstable_result(unstable)
        for factor in BUDGET_LADDER:
            zeta = Fraction(value) * factor
            if family_in_region(corners, _all_pairs(corners), damping_sector(zeta * zeta)):
                value = float(zeta)
                break
        else:  # even the left half-plane fails on its vertex polytope: no bound
            return result(float("nan"), False)
    return result(value + 0.0, True)
