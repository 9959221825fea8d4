"""Exact root regions: the extreme values over a polytope (smallest damping ratio, largest root modulus, largest real part).

See :mod:`kharitonov_ude.stability._regions` for the method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ._region_kinds import damping_sector, disc, half_plane
from ._region_polytope import (
    Polytope,
    ROOT_METRICS,
    edge_evaluator,
    edge_step,
    make_polytope,
    polytope_witness,
    root_metric,
)
from ._region_shift import dyadic_near


#: Relative accuracy of the bisections of the extreme values.
EXTREME_RTOL = 1e-9


# ----------------------------------------------------------------------------
# extreme values
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Extreme:
    """An extreme root measure over a polytope of polynomials, and where it occurs.

    Attributes
    ----------
    quantity : str
        ``"damping_ratio"`` (smallest ``-Re s / |s|``), ``"spectral_radius"``
        (largest ``|z|``) or ``"spectral_abscissa"`` (largest ``Re s``).
    value : float
        The certified bound, within ``1e-9`` relative of the exact value and on
        the safe side: every root of every member has a damping ratio above it
        (resp. a modulus or real part below it).
    kind : str
        ``"corner"`` or ``"edge"``: where the extreme occurs.
    index : int
        The corner's index, or the edge's index in ``edges``.
    corners : tuple of int
        ``(i,)`` or the edge's ``(a, b)``.
    l : float or None
        On an edge, the member ``(1 - l) corners[a] + l corners[b]`` where the
        extreme occurs (located by float refinement on that edge).
    member : tuple of float
        That member's coefficients.
    certified : bool
        False only for :func:`smallest_damping_ratio` of a family that is not
        robustly Hurwitz: ``value`` is then the damping ratio (``<= 0``) of a
        member with a root in the closed right half-plane, an upper bound.

    Examples
    --------
    >>> e = largest_root_modulus([[0.25, 0, 1], [0.5, 0, 1]], [(0, 1)])
    >>> round(e.value, 7), e.kind, e.corners
    (0.7071068, 'corner', (1,))
    """

    quantity: str
    value: float
    kind: str
    index: int
    corners: tuple
    l: float | None
    member: tuple
    certified: bool = True

    def to_dict(self) -> dict:
        """JSON form: ``{quantity: value, "where": {...}, "certified": bool}``."""
        where = {"kind": self.kind, "index": self.index, "corners": list(self.corners),
                 "l": self.l, "member": list(self.member)}
        return {self.quantity: self.value, "where": where, "certified": self.certified}


class _Search:
    """The region test at a parameter ``t``, keeping only the items that may
    still fail (every later test must be easier than the last failing one)."""

    def __init__(self, poly: Polytope, make):
        self.poly, self.make = poly, make
        self.ac = np.arange(len(poly.ints))
        self.ae = np.arange(len(poly.edges))
        self.failing: list = []

    def __call__(self, t: Fraction) -> bool:
        ok, ac, ae, failing = edge_step(edge_evaluator(self.poly, self.make(t)), self.ac, self.ae)
        if not ok:
            self.ac, self.ae, self.failing = ac, ae, failing
        return ok


def _bisect(test, ok: Fraction, fail: Fraction, rtol: float, atol: float):
    """Shrink ``(ok, fail)`` (``test(ok)`` true, ``test(fail)`` false) to ``rtol`` relative."""
    while True:
        width = abs(fail - ok)
        if width <= rtol * max(abs(ok), abs(fail)) or width <= atol:
            return ok, fail
        if ok == 0 or fail == 0:
            # the value may lie many decades below the other end: shrink geometrically
            other = fail if ok == 0 else ok
            target, res = other / 16, abs(other) / 128
        else:
            target, res = (ok + fail) / 2, width / 8
        t = dyadic_near(target, float(res))
        if not min(ok, fail) < t < max(ok, fail):
            t = (ok + fail) / 2
        if test(t):
            ok = t
        else:
            fail = t


def _refine_edge(poly: Polytope, e: int, quantity: str):
    """Float location of the extreme of ``quantity`` on an edge: a grid, then
    golden-section search around the best grid point."""
    _, sense = ROOT_METRICS[quantity]
    a, b = (int(x) for x in poly.edges[e])
    Fa, Fb = poly.floats[a], poly.floats[b]
    ls = np.linspace(0.0, 1.0, 129)
    vals = root_metric(quantity, (1 - ls)[:, None] * Fa + ls[:, None] * Fb) * sense
    if not np.any(np.isfinite(vals)):
        return 0.5, math.nan
    j = int(np.nanargmax(vals))
    lo, hi = ls[max(j - 1, 0)], ls[min(j + 1, len(ls) - 1)]
    g = (math.sqrt(5) - 1) / 2

    def f(l):
        v = root_metric(quantity, ((1 - l) * Fa + l * Fb)[None])[0] * sense
        return -math.inf if not math.isfinite(v) else v

    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(40):
        if f1 >= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
    best_l, best_v = (x1, f1) if f1 >= f2 else (x2, f2)
    if vals[j] > best_v:
        best_l, best_v = float(ls[j]), float(vals[j])
    return float(best_l), best_v * sense


def _where(poly: Polytope, failing: list, quantity: str, value: float, certified: bool = True) -> Extreme:
    _, sense = ROOT_METRICS[quantity]
    corners = [i for k, i in failing if k == "corner"]
    if corners:
        v = root_metric(quantity, poly.floats[corners]) * sense
        i = corners[int(np.nanargmax(v))] if np.any(np.isfinite(v)) else corners[0]
        return Extreme(quantity, value, "corner", i, (i,), None, tuple(poly.floats[i].tolist()), certified)
    edges = [i for k, i in failing if k == "edge"][:16]
    if not edges:  # pragma: no cover - a failing test always names an item
        raise ArithmeticError("no limiting corner or edge recorded")
    best = None
    for e in edges:
        l, v = _refine_edge(poly, e, quantity)
        if best is None or (math.isfinite(v) and not v * sense <= best[2] * sense):
            best = (e, l, v)
    e, l, _ = best
    a, b = (int(x) for x in poly.edges[e])
    member = tuple(((1 - l) * poly.floats[a] + l * poly.floats[b]).tolist())
    return Extreme(quantity, value, "edge", e, (a, b), l, member, certified)


def _sqrt_down(x: Fraction) -> float:
    """The largest float whose square is at most ``x`` (about)."""
    f = math.sqrt(float(x))
    while f > 0 and Fraction(f) ** 2 > x:
        f = math.nextafter(f, 0.0)
    return f


def _float_up(x: Fraction) -> float:
    f = float(x)
    return math.nextafter(f, math.inf) if Fraction(f) < x else f


def smallest_damping_ratio(corners, edges) -> Extreme:
    """The smallest damping ratio ``-Re s / |s|`` of any root of any member of the polytope.

    Bisection on ``zeta^2`` with the exact sector test of every edge
    (:func:`family_in_region`), started from the float roots of the corners
    (an upper bound); ``value`` is within ``1e-9`` relative and on the safe
    side (every root's damping ratio is above it).  For a family that is not
    robustly Hurwitz the sector test does not apply: ``certified`` is then
    False and ``value`` is the damping ratio of a member with a root in
    ``Re s >= 0`` (``<= 0``).

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    Math note, section 3.2: the corner ``2 + 4 s + 9 s^2 + s^3`` limits the box
    (its complex pair ``-0.22 +- 0.4304 j`` has damping ratio 0.455):

    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> e = smallest_damping_ratio(C, E)
    >>> round(e.value, 3), e.kind, e.index
    (0.455, 'corner', 3)
    """
    poly = make_polytope(corners, edges)
    w = polytope_witness(poly, half_plane(0))
    if w is not None:
        # Not robustly Hurwitz: report the worst float damping ratio seen on the witness.
        if w.kind == "corner":
            v = float(root_metric("damping_ratio", poly.floats[[w.index]])[0]) + 0.0  # no -0.0
            return Extreme("damping_ratio", v, "corner", w.index, w.corners, None,
                           tuple(poly.floats[w.index].tolist()), False)
        out = _where(poly, [("edge", w.index)], "damping_ratio", 0.0, False)
        seen = root_metric("damping_ratio", np.array([out.member, [float(c) for c in w.member]]))
        v = float(np.nanmin(seen)) + 0.0 if np.any(np.isfinite(seen)) else 0.0
        return Extreme("damping_ratio", min(v, 0.0) if w.strict else v, "edge", w.index, w.corners,
                       out.l, out.member, False)
    damp = root_metric("damping_ratio", poly.floats)
    z0 = float(np.nanmin(damp)) if np.any(np.isfinite(damp)) else 1.0
    z0 = min(max(z0, 0.0), 1.0)
    search = _Search(poly, damping_sector)
    # the failing end: just above the corners' smallest damping ratio (squared)
    fail = None
    delta = 1e-9
    while fail is None:
        t2 = z0 * z0 * (1 + delta) + delta * 1e-12
        if t2 >= 1 - 1e-15:
            fail = Fraction(1)  # the empty sector
            break
        t = dyadic_near(t2, t2 * delta / 8)
        if 0 < t < 1 and not search(t):
            fail = t
        delta *= 16
    width = fail * Fraction(1, 10**6)
    ok = None
    while ok is None:
        t = fail - width
        if t <= 0:
            ok = Fraction(0)  # the half-plane, tested above
            break
        t = dyadic_near(t, float(width) / 8)
        if 0 < t < fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, 1e-30)
    value = _sqrt_down(ok)
    if not search.failing:  # the corners' bracket never failed: the empty sector (zeta = 1)
        i = int(np.nanargmin(damp)) if np.any(np.isfinite(damp)) else 0
        return Extreme("damping_ratio", value, "corner", i, (i,), None, tuple(poly.floats[i].tolist()))
    return _where(poly, search.failing, "damping_ratio", value)


def largest_root_modulus(corners, edges) -> Extreme:
    """The spectral radius of the polytope: the largest ``|z|`` of any root of any member.

    Bisection on ``r`` with the exact disc test of every edge, started from the
    float roots of the corners (a lower bound); ``value`` is within ``1e-9``
    relative and on the safe side (every root has ``|z| < value``).  The family
    is robustly Schur iff ``value <= 1`` and the unit disc test passes
    (:func:`family_in_region` with :func:`disc`).

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    Math note, section 3.3 (a): ``c0`` in ``[-1/10, 1/5]``, ``c1`` in ``[-4/5, -2/5]``,
    ``c2`` in ``[-3/10, 1/10]``, ``c3 = 1``; the corner ``(-1/10, -4/5, -3/10, 1)``
    has a root of modulus 1.1055:

    >>> import itertools
    >>> box = [(-0.1, 0.2), (-0.8, -0.4), (-0.3, 0.1)]
    >>> C = [list(v) + [1] for v in itertools.product(*box)]
    >>> E = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]
    >>> e = largest_root_modulus(C, E)
    >>> round(e.value, 4), e.kind, e.index
    (1.1055, 'corner', 0)
    """
    poly = make_polytope(corners, edges)
    mod = root_metric("spectral_radius", poly.floats)
    r0 = float(np.nanmax(mod)) if np.any(np.isfinite(mod)) else 1.0
    if all(all(c == 0 for c in P[:-1]) for P in poly.ints):  # every member is c z^n
        return Extreme("spectral_radius", 0.0, "corner", 0, (0,), None, tuple(poly.floats[0].tolist()))
    if not r0 > 0:
        r0 = 1e-300
    search = _Search(poly, disc)
    fail = None
    delta = 1e-9
    while fail is None:
        if delta >= 1:
            fail = Fraction(0)  # the empty disc
            break
        t = dyadic_near(r0 * (1 - delta), r0 * delta / 8)
        if t > 0 and not search(t):
            fail = t
        delta *= 16
    width = max(r0, float(fail)) * 1e-6
    ok = None
    while ok is None:
        t = dyadic_near(float(fail) + width, width / 8)
        if t > fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, 0.0)
    return _where(poly, search.failing, "spectral_radius", _float_up(ok))


def largest_real_part(corners, edges) -> Extreme:
    """The spectral abscissa of the polytope: the largest ``Re s`` of any root of
    any member (minus the decay rate).

    Bisection on ``sigma`` with the exact shifted-half-plane test of every edge,
    started from the float roots of the corners (a lower bound); ``value`` is
    within ``1e-9`` relative (absolute ``1e-13`` of the roots' scale when the
    family is not robustly Hurwitz) and on the safe side: every root has
    ``Re s < value``.

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    ``s + c0`` with ``c0`` in ``[1, 2]``:

    >>> e = largest_real_part([[1, 1], [2, 1]], [(0, 1)])
    >>> round(e.value, 7), e.kind, e.index
    (-1.0, 'corner', 0)
    """
    poly = make_polytope(corners, edges)
    re = root_metric("spectral_abscissa", poly.floats)
    mod = root_metric("spectral_radius", poly.floats)
    s0 = float(np.nanmax(re)) if np.any(np.isfinite(re)) else 0.0
    scale = max(float(np.nanmax(mod)) if np.any(np.isfinite(mod)) else 1.0, abs(s0), 1e-300)
    robust = polytope_witness(poly, half_plane(0)) is None
    atol = 0.0 if robust else 1e-13 * scale
    search = _Search(poly, lambda t: half_plane(-t))
    fail = None
    delta = 1e-9
    while fail is None:
        target = s0 - delta * scale
        if robust and target >= 0:
            target = -2 * scale  # below every corner root: fails
        t = dyadic_near(target, delta * scale / 8)
        if not search(t):
            fail = t
        delta *= 16
    width = scale * 1e-6
    ok = None
    while ok is None:
        target = float(fail) + width
        if robust and target >= 0:
            ok = Fraction(0)  # tested above
            break
        t = dyadic_near(target, width / 8)
        if t > fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, atol)
    return _where(poly, search.failing, "spectral_abscissa", _float_up(ok))
