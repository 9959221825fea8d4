"""Certified bounds on the admissible filter time constants ``T`` of a UDE loop
whose family has no finite test set (coefficients multilinear or polynomial in
the physical parameters, e.g. an actuator lag ``(J s^2 + bs s + ks)(tau s + 1)``).

There is no finite exact method, so the answer is a pair of bounds, each certified:

* **Outer (necessary).**  For one member ``q``, ``Pc(s; q, T)`` is a polynomial
  in ``(s, T)``: its exact stable ``T`` set comes from the one-parameter engine
  (:func:`~kharitonov_ude.stability._oneparam.stable_pieces`).  The family cannot
  be stable at a ``T`` where a member is not, so the intersection over the tested
  members (the ``2^p`` corners of the box, its centre, every counterexample found
  later) holds the true set.  ``T_max_upper`` is the end of its interval from 0,
  with the members that fail just beyond it as evidence.
* **Inner (sufficient).**  ``T`` is one more parameter: the mapping theorem
  (:func:`~kharitonov_ude.analysis._mapping.check_multilinear`) on
  ``Pc(s; q, T)`` over the box times a slab ``[a, b]`` of ``T`` certifies every
  ``T`` of the slab for every member.  Slabs are certified from ``t0`` upwards;
  one that is not certified within its share of the budget is halved; a
  counterexample ``(q*, T*)`` (exact) adds ``q*`` to the outer bound, which is
  recomputed (slabs above it are dropped).  Each time that end moves, the mapping
  test first looks for a member unstable at the new target ``T`` alone.
  ``[t0, T_max_lower]`` is certified.

Near ``T = 0`` the degree of ``Pc`` drops (its leading coefficient is
proportional to ``T``), so no slab reaches 0: ``(0, t0)`` is not covered.  ``t0``
is ``2^-20`` (about 1e-6) of the scale of the answer (``T_max_upper``); the slabs
are ``[t0, 2 t0], [2 t0, 4 t0], ...`` at first (the roots of ``Pc`` scale like
``1/T`` near 0).

The search stops when ``T_max_lower >= (1 - tolerance) T_max_upper`` or the
budget of sub-boxes (summed over all slabs) runs out: the bounds are valid either
way, only wider.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from .._errors import SpecError
from .._validate import describe, real_number
from ..exact._poly import box_corners
from ..exact._realroots import compare
from ..families._kinds import kind_named, kind_of
from ..families._parametric_models import free_T_name, member_rows_in_T
from ..stability._oneparam import polynomial_family, stable_pieces, to_range
from ._mapping import MAPPING_BUDGET, check_multilinear

__all__ = ["AdmissibleTBounds", "admissible_T_bounds", "T_BOUNDS_TOLERANCE", "T0_FRACTION", "SLAB_PARTS", "SLAB_SHARE"]

#: Default relative gap between the certified and the outer ``T_max`` at which the search stops.
T_BOUNDS_TOLERANCE = 1e-3

#: The smallest tolerance accepted (the outer end is isolated to tolerance / 1024 exactly).
MIN_TOLERANCE = 1e-12

#: ``t0`` as a fraction of the answer's scale (``T_max_upper``): 2^-20, about 1e-6.
T0_FRACTION = 2.0**-20

#: A slab of T may spend budget / SLAB_PARTS sub-boxes (at least SLAB_SHARE) before it is halved;
#: looking for a member unstable at the target T, twice that (each time the target moves).
SLAB_PARTS = 32
SLAB_SHARE = 8


@dataclass(frozen=True)
class AdmissibleTBounds:
    """Certified bounds on the admissible filter time constants of a UDE loop whose
    family has no finite test set (:func:`admissible_T_bounds`).

    Attributes
    ----------
    certified : tuple of (lo, hi)
        Closed intervals of ``T`` where every member is certified Hurwitz (mapping
        theorem); ``((t0, T_max_lower),)`` or empty.
    outer : ParameterRange
        The exact set of ``T > 0`` where every tested member is Hurwitz: the true
        set lies inside it.
    T_max_lower : float
        Every ``T`` in ``[t0, T_max_lower]`` is admissible (0.0: nothing certified).
    T_max_upper : float or None
        The end of the outer set's interval from 0: ``limiting`` members are
        unstable just above it, so ``T_max <= T_max_upper``.  ``None``: that
        interval is unbounded (then ``T_max_lower`` stops at a cap, ``T_cap``);
        0.0: some tested member is unstable for every small ``T``.
    t0 : float
        The certificate starts here; ``(0, t0)`` is not covered.
    limiting : tuple of dict
        The tested members (``{name: Fraction}``) unstable just above ``T_max_upper``.
    members_tested : int
        Members whose exact ``T`` set makes up ``outer`` (corners, centre, counterexamples).
    boxes, budget : int
        Sub-boxes examined over all slabs, and the most allowed.
    tolerance : float
        The relative gap the search aimed for.
    converged : bool
        Whether ``T_max_lower >= (1 - tolerance) T_max_upper`` (or the cap was reached).
    T_cap : float or None
        The highest ``T`` certified towards when the outer interval is unbounded.
    method : str
        ``"mapping"``.

    Examples
    --------
    A plant ``s^2 + b s + 400`` with a damping ``b`` in [-16, 25] and an actuator lag
    ``tau`` in [1, 20] ms (``b tau`` is a product: multilinear):

    >>> import kharitonov_ude as ku
    >>> lag = ku.ParametricUDEDesign("(s^2 + b*s + 400)*(tau*s + 1)", {"b": (-16, 25), "tau": (0.001, 0.02)},
    ...                              ku.ReferenceModel([25, 10]), a=[0, 0], b_nominal=1)
    >>> r = ku.admissible_T(lag)
    >>> r.method, r.converged, round(r.T_max_lower, 5), round(r.T_max_upper, 5), r.gap < 1e-3
    ('mapping', True, 0.06437, 0.06444, True)
    >>> r.to_dict()["limiting_member"]          # unstable just above T_max_upper
    {'b': -16.0, 'tau': 0.02}
    """

    certified: tuple
    outer: object
    T_max_lower: float
    T_max_upper: float | None
    t0: float
    limiting: tuple = ()
    members_tested: int = 0
    boxes: int = 0
    budget: int = MAPPING_BUDGET
    tolerance: float = T_BOUNDS_TOLERANCE
    converged: bool = False
    T_cap: float | None = None
    method: str = "mapping"
    certified_exact: tuple = field(default=(), repr=False)

    @property
    def gap(self) -> float | None:
        """``(T_max_upper - T_max_lower) / T_max_upper`` (None when the outer interval is unbounded)."""
        if self.T_max_upper is None:
            return None
        if self.T_max_upper == 0.0:
            return 0.0
        return (self.T_max_upper - self.T_max_lower) / self.T_max_upper

    def certifies(self, T) -> bool:
        """Whether the float ``T`` lies in a certified interval."""
        T = float(T)
        return any(lo <= T <= hi for lo, hi in self.certified)

    def to_dict(self) -> dict:
        """JSON form: ``T_max_lower``, ``T_max_upper`` (null: unbounded), ``certified_T`` and
        ``outer_T`` (lists of ``[lo, hi]``, ``hi`` null for infinity), ``limiting_member``
        (``{name: value}`` or null), ``t0``, ``members_tested``, ``boxes``, ``budget``,
        ``tolerance``, ``converged``, ``T_cap`` and ``method``."""
        def num(x):
            return None if x is None or math.isinf(x) else x

        return {
            "T_max_lower": self.T_max_lower,
            "T_max_upper": num(self.T_max_upper),
            "certified_T": [[lo, hi] for lo, hi in self.certified],
            "outer_T": [[lo, num(hi)] for lo, hi in self.outer.intervals],
            "limiting_member": ({k: float(v) for k, v in self.limiting[0].items()} if self.limiting else None),
            "t0": self.t0,
            "members_tested": self.members_tested,
            "boxes": self.boxes,
            "budget": self.budget,
            "tolerance": self.tolerance,
            "converged": self.converged,
            "T_cap": self.T_cap,
            "method": self.method,
        }


def _float_below(x: Fraction) -> float:
    """The largest float not above ``x`` (slab ends are floats: short to print, exact as rationals)."""
    f = float(x)
    return math.nextafter(f, -math.inf) if Fraction(f) > x else f


class _Outer:
    """The exact T set of the tested members, kept up to date as members are added."""

    def __init__(self, pc, names, tname):
        self.pc, self.names, self.tname = pc, names, tname
        self.members: list[dict] = []
        self.families = []
        self.keys: set = set()

    def rows(self, q: dict) -> tuple:
        """``Pc(s; q, T)`` as ``C[i][k]`` (coefficient of ``s^i T^k``), exactly."""
        return member_rows_in_T(self.pc, [q[n] for n in self.names])

    def add(self, q: dict) -> bool:
        key = tuple(q[n] for n in self.names)
        if key in self.keys:
            return False
        self.keys.add(key)
        self.members.append(dict(q))
        self.families.append(polynomial_family(self.rows(q), "Pc"))
        return True

    def compute(self, at: Fraction | None = None):
        """``(range, end of the piece from 0 (or holding ``at``) or None, limiting members, found)``."""
        zero = Fraction(0)
        pieces = stable_pieces(self.families, zero, None)
        rng = to_range(pieces, False, zero, None)
        if at is None:
            found = [p for p in pieces[:1] if p.lo is not None and p.lo.root.is_rational and p.lo.root.lo == 0]
        else:  # the open piece that holds ``at``
            found = [p for p in pieces if (p.lo is None or compare(p.lo.root, at) < 0)
                     and (p.hi is None or compare(p.hi.root, at) > 0)]
        if not found:
            return rng, None, (), False
        end = found[0].hi
        limiting = () if end is None else tuple(self.members[i] for i in sorted(end.sources))
        return rng, end, limiting, True


def admissible_T_bounds(model, *, budget: int = MAPPING_BUDGET, tolerance: float = T_BOUNDS_TOLERANCE,
                        t0=None, T_cap=None, dask=None, alpha=0, from_T=None) -> AdmissibleTBounds:
    """Certified bounds on the admissible ``T`` of a UDE loop in physical parameters (gains fixed).

    Works on any :class:`~kharitonov_ude.ParametricUDEDesign` (it is what
    :func:`~kharitonov_ude.admissible_T` returns for one whose family is
    multilinear or polynomial; a box or affine family has the exact set there).

    Parameters
    ----------
    model : ParametricUDEDesign
        ``model.T`` is ignored.
    budget : int
        Most sub-boxes of the mapping test over all slabs (default
        :data:`~kharitonov_ude.analysis._mapping.MAPPING_BUDGET`); a slab of
        ``T`` spends at most ``budget / 32`` (at least 8) before it is halved.
    tolerance : float
        Stop when ``T_max_lower >= (1 - tolerance) T_max_upper`` (1e-12 <= tolerance < 1).
    t0 : float, optional
        Where the certificate starts (default ``2^-20`` of the scale of ``T_max_upper``).
    T_cap : float, optional
        How far to certify when every tested member is stable for all ``T > 0``
        (default ten times the slowest time constant of ``Pm + Pk``, or the spec's
        ``T`` if larger).
    dask : None, str or distributed.Client
        Passed to the mapping test (same answer).
    alpha : float
        Bound the ``T`` for which every root of every member lies left of
        ``-alpha`` (a decay rate), instead of robust stability (``alpha = 0``):
        the same bounds on ``Pc(s - alpha)``, exactly.
    from_T : float, optional
        Certify upwards from this ``T`` instead of from ``t0``: the bounds are
        then on the supremum of the interval that holds ``from_T`` (an
        interval away from 0, such as a decay rate's at high gains), and
        ``certified`` starts at ``from_T``.

    Returns
    -------
    AdmissibleTBounds

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> d = ku.ParametricUDEDesign("s + f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), a=[0], b_nominal=1)
    >>> r = admissible_T_bounds(d, T_cap=10)    # an interval plant: every T > 0 works (admissible_T: exact)
    >>> r.T_max_upper, r.T_max_lower, r.certified
    (None, 10.0, ((9.5367431640625e-06, 10.0),))

    With a decay rate: the members are ``T s^2 + (1 + T (1 + f)) s + 1``; shifted by ``1/4``, the
    constant coefficient ``1 + T/16 - (1 + T (1 + f))/4`` stays positive iff ``T (f + 3/4) < 3``, so
    the member ``f = 2`` limits, at ``T = 12/11``:

    >>> r = admissible_T_bounds(d, alpha=0.25)
    >>> round(r.T_max_upper, 6), round(12 / 11, 6), r.gap < 1e-3, r.limiting
    (1.090909, 1.090909, True, ({'f': Fraction(2, 1)},))
    """
    if kind_of(model) is not kind_named("parametric_ude"):
        raise SpecError("model", "expected a ParametricUDEDesign (a UDE loop in named parameters), got "
                        f"{describe(model)}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise SpecError("budget", f"expected a positive whole number of boxes, got {describe(budget)}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not MIN_TOLERANCE <= tolerance < 1:
        raise SpecError("tolerance", f"expected a number in [{MIN_TOLERANCE:g}, 1), got {describe(tolerance)}")
    for label, value in (("t0", t0), ("T_cap", T_cap), ("from_T", from_T)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float, Fraction))
                                  or not math.isfinite(value) or value <= 0):
            raise SpecError(label, f"expected a positive finite number, got {describe(value)}")
    alpha = real_number("alpha", alpha)
    if not alpha >= 0:
        raise SpecError("alpha", f"expected a decay rate >= 0, got {alpha!r}")
    if dask is not None:  # one cluster for all the mapping tests
        from .._parallel import dask_client

        with dask_client(dask) as client:
            return _bounds(model, budget, tolerance, t0, T_cap, client, alpha, from_T)
    return _bounds(model, budget, tolerance, t0, T_cap, None, alpha, from_T)


def _bounds(model, budget: int, tolerance: float, t0, T_cap, dask, alpha: float = 0.0,
            from_T=None) -> AdmissibleTBounds:
    names = model.names
    tname = free_T_name(names)
    pc = model.characteristic_in_T(tname)
    if alpha:
        from ._parametric_check import shifted

        pc = shifted(pc, Fraction(alpha))  # roots left of -alpha iff Pc(s - alpha) is Hurwitz
    box = {n: (Fraction(lo), Fraction(hi)) for n, (lo, hi) in model.parameters.items()}
    outer = _Outer(pc, names, tname)
    for corner in box_corners([box[n] for n in names]):
        outer.add(dict(zip(names, corner)))
    outer.add({n: (box[n][0] + box[n][1]) / 2 for n in names})
    at = None if from_T is None else Fraction(from_T)
    rng, end, limiting, from_zero = outer.compute(at)

    def result(certified_exact, spent, converged, cap=None, t0_=None):
        certified = tuple((float(a), float(b)) for a, b in certified_exact)
        upper = (None if end is None else float(end)) if from_zero else 0.0
        lower = certified[0][1] if certified else 0.0
        if upper is not None and lower > upper:  # a member fails inside (0, t0): no T_max above 0 is certified
            lower = 0.0
        return AdmissibleTBounds(certified, rng, lower, upper, float(t0_ or 0.0), limiting if from_zero else (),
                                 len(outer.members), spent, budget, float(tolerance), converged,
                                 None if cap is None else float(cap), "mapping", tuple(certified_exact))

    if not from_zero and at is not None:
        raise SpecError("from_T", f"{float(at)!r} is outside the stable set of the tested members (the corners "
                        "and the centre): a member is unstable there")
    if not from_zero:  # some corner or the centre fails for every small T: nothing to certify
        return result((), 0, True)

    def target_of(end) -> Fraction | None:
        """The highest slab end aimed for: (1 - tolerance) of the outer end, or the cap."""
        if end is None:
            return None
        r = end.root
        while r.hi - r.lo > r.lo * Fraction(tolerance) / 1024:  # rationals just around the algebraic end
            r.bisect()
        # (1 - tolerance) of the end from above, with a little slack so that the float gap is within it too
        aim = r.hi * (1 - Fraction(tolerance) * (1 - Fraction(1, 1 << 20)))
        up = float(aim)
        up = up if Fraction(up) >= aim else math.nextafter(up, math.inf)
        return Fraction(up) if Fraction(up) < r.lo else Fraction(_float_below(r.lo))

    cap = None
    if end is None:
        cap = Fraction(T_cap) if T_cap is not None else _default_cap(model)
    target = target_of(end) if end is not None else cap
    scale = target
    if at is not None:
        start = at
    else:
        start = Fraction(t0) if t0 is not None else Fraction(_float_below(scale * Fraction(T0_FRACTION)))
    if start >= target and at is not None:  # from_T is within the tolerance of the end: nothing to certify
        return result((), 0, False, cap, start)
    if start >= target:
        raise SpecError("t0", f"expected t0 below the certified target {float(target):.6g}, got {float(start):.6g}")
    # Slabs of ratio 2 from t0 (the roots of Pc scale like 1/T near 0, and the mapping test bisects T
    # arithmetically), then the rest; each may spend a share of the budget before it is halved.
    share = max(SLAB_SHARE, budget // SLAB_PARTS)
    slabs, a = [], start
    while 2 * a < target:
        b = Fraction(_float_below(2 * a))
        slabs.append((a, b, share))
        a = b
    slabs.append((a, target, share))
    spent = 0
    certified_to = None  # [start, certified_to] is certified
    probed = None

    def refute(cex) -> bool:
        """Add an unstable member to the outer bound; False when nothing is left to certify."""
        nonlocal rng, end, limiting, from_zero, target, slabs
        outer.add({n: Fraction(cex[n]) for n in names})
        rng, end, limiting, from_zero = outer.compute(at)
        if not from_zero or (end is not None and float(end) <= float(certified_to or start)):
            return False  # the new member fails below the certified part's end: that end is the answer
        target = target_of(end) if end is not None else cap
        slabs = [(x, min(y, target), sh) for x, y, sh in slabs if x < target]
        return True

    while spent < budget:
        if probed != target:
            # First look for a member unstable at the target itself (the parameter box at that one T):
            # an interior member that limits T is found here without certifying the slabs below.
            probed = target
            res = check_multilinear(pc, {**box, tname: (target, target)}, budget=min(2 * share, budget - spent),
                                    dask=dask)
            spent += res.boxes
            if res.robustly_stable is False and not refute(res.counterexample):
                break
            continue
        if not slabs:
            break
        a, b, share = slabs[0]
        res = check_multilinear(pc, {**box, tname: (a, b)}, budget=min(share, budget - spent), dask=dask)
        spent += res.boxes
        if res.robustly_stable:
            certified_to = b
            slabs.pop(0)
            continue
        if res.robustly_stable is False:
            if not refute(res.counterexample):
                break
            continue
        # Undecided: halve the slab, so that the part below a hard spot gets certified.
        mid = Fraction(_float_below((a + b) / 2))
        if not a < mid < b:  # pragma: no cover - a slab one float wide
            break
        slabs[0:1] = [(a, mid, share), (mid, b, share)]
    certified_exact = () if certified_to is None else ((start, certified_to),)
    if end is None:
        converged = certified_to is not None and certified_to >= cap
    else:
        converged = certified_to is not None and certified_to >= target
    return result(certified_exact, spent, converged, cap, start)


def _default_cap(model) -> Fraction:
    """Ten times the slowest time constant of ``Pm + Pk`` (or the spec's T if larger)."""
    import numpy as np

    roots = np.roots(list(reversed(model.pm_plus_pk)))
    slowest = min((abs(r) for r in roots if abs(r) > 0), default=1.0)
    cap = 10.0 / slowest
    if model.T is not None:
        cap = max(cap, float(model.T))
    return Fraction(cap)
