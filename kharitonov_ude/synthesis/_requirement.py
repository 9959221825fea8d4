"""The exact set of ``T`` at fixed gains where a decay-rate requirement holds, and the interval designed in.

With the gains fixed, every member of the family is a polynomial in ``s`` and
``T``.  :func:`kharitonov_ude.decays_faster_than` decides "every root of every
member left of ``-alpha``" by the edge theorem: every edge of the family's
polytope (corners at the vertices of the parameter box, which do not depend on
``T``), shifted to ``p(s - alpha)``, is Hurwitz.  Each shifted edge is a
segment whose ends are polynomials in ``T``, so the set of ``T > 0`` where the
requirement holds is the exact stability set of those segment families
(:func:`kharitonov_ude.stability._segment_range.segment_parameter_range`): a
finite union of open intervals, which need not be connected (the slow root of
a high-gain design can leave the half plane ``Re s < -alpha`` and come back).

The corners as polynomials in ``T`` are found by exact interpolation of the
family's own corners at integer ``T`` (the family model decides what a member
is, for every kind of UDE loop), checked at one more ``T``.  A family with no
finite test set (multilinear in its parameters) has no such polytope: None.

Coefficients lowest power first.
"""

from __future__ import annotations

import math
from fractions import Fraction

__all__ = ["decay_T_set", "widest_interval", "MAX_EXACT_EDGES"]

#: Most polytope edges for the exact set (each edge is one segment family in ``T``, decided by resultants:
#: measured 1 s for the 80 edges of an n = 5 box, 5 s for the 192 of n = 6); above it None, and the
#: synthesis bisects on the exact decay test instead.
MAX_EXACT_EDGES = 96


def _interpolate(values: list[list[Fraction]], points: list[int]) -> list[list[Fraction]]:
    """``X[i][j]`` (``s^i T^j``) from the coefficient lists ``values[t]`` at ``T = points[t]`` (Lagrange)."""
    width = max(len(v) for v in values)
    X = [[Fraction(0)] * len(points) for _ in range(width)]
    for t, (x_t, v) in enumerate(zip(points, values)):
        basis = [Fraction(1)]  # prod_{u != t} (T - x_u) / (x_t - x_u), lowest power first
        for u, x_u in enumerate(points):
            if u == t:
                continue
            scale = Fraction(1, x_t - x_u)
            basis = [(b_prev - x_u * b) * scale for b, b_prev in zip(basis + [Fraction(0)], [Fraction(0)] + basis)]
        for i, c in enumerate(v):
            if c:
                for j, b in enumerate(basis):
                    X[i][j] += c * b
    return X


def _at(X, T: int) -> list[Fraction]:
    return [sum((c * T**j for j, c in enumerate(row)), Fraction(0)) for row in X]


def _shift(X, alpha: Fraction) -> list[list[Fraction]]:
    """Rows in ``T`` of ``p(s - alpha)``: ``Y[i] = sum_l C(l, i) (-alpha)^(l - i) X[l]``."""
    m = len(X) - 1
    return [[sum((math.comb(l, i) * (-alpha) ** (l - i) * X[l][j] for l in range(i, m + 1)), Fraction(0))
             for j in range(len(X[0]))] for i in range(m + 1)]


def decay_T_set(design, alpha) -> tuple[tuple[float, float | None], ...] | None:
    """The exact set of ``T > 0`` at the design's gains where every root of every member lies left of ``-alpha``.

    Open intervals ``(lo, hi)`` (``hi`` None for infinity), sorted and
    disjoint; None when the family has no polytope to test (multilinear in its
    parameters: the certified bounds of
    :func:`~kharitonov_ude.analysis._trange_bounds.admissible_T_bounds` apply)
    or more than :data:`MAX_EXACT_EDGES` edges.
    ``alpha`` (a float) is taken as the rational it is, as
    :func:`kharitonov_ude.decays_faster_than` takes it; ``design.T`` is ignored.

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``am = 1``, ``k = 0``: the members are
    ``T s^2 + (1 + T (1 - f)) s + 1``.  Shifted by ``1/4``, the member ``f = 2``
    is ``T s^2 + (1 - 3 T / 2) s + 3/4 + 5 T / 16``, Hurwitz iff ``T < 2/3``
    (the member ``f = 1/2`` allows ``T < 12``), and so is every edge:

    >>> import kharitonov_ude as ku
    >>> decay_T_set(ku.example("first-order"), 0.25)
    ((0.0, 0.666666...),)
    >>> ku.decays_faster_than(ku.example("first-order").with_T(0.66), 0.25)
    True
    """
    from .._errors import SpecError
    from ..stability._segment_range import segment_parameter_range

    alpha = Fraction(alpha)
    degree_in_T = len(design.filter_den) - 1  # Pc depends on T through Df(T s) and Nf(T s) only
    points = list(range(1, degree_in_T + 3))  # one point more than the degree needs: the check
    corners_at, members = [], None
    for T in points:
        family = design.with_T(float(T)).family()
        if family.is_mapping:  # multilinear: no finite test set, no polytope of members
            return None
        try:
            poly = family.polytope()
        except SpecError:  # too many uncertain parameters for the edges: the bisection on the exact test decides
            return None
        if members is None:
            members, edges = poly.members, poly.edges
            if len(edges) > MAX_EXACT_EDGES:
                return None
        elif poly.members != members:  # pragma: no cover - the box does not depend on T
            return None
        corners_at.append([list(p) for p in poly.corners])
    corners = []
    for c in range(len(members)):
        values = [corners_at[t][c] for t in range(len(points))]
        X = _interpolate(values[:-1], points[:-1])
        check = _at(X, points[-1])
        last = values[-1] + [Fraction(0)] * (len(check) - len(values[-1]))
        if check != last:  # pragma: no cover - Pc is a polynomial of degree deg Df in T
            return None
        corners.append(_shift(X, alpha))
    pairs = [(int(a), int(b)) for a, b in edges] if len(edges) else [(0, 0)]
    segments = [(corners[a], [[y - x for x, y in zip(ra, rb)] for ra, rb in zip(corners[a], corners[b])])
                for a, b in pairs]
    rng = segment_parameter_range(segments, lower=0)
    return tuple((0.0 if lo is None else lo, hi) for lo, hi in rng.intervals)


def widest_interval(intervals):
    """The widest of the intervals ``(lo, hi)`` (an unbounded one is widest; ties: the higher), or None.

    Examples
    --------
    >>> widest_interval(((0.0, 0.05), (0.16, 0.17)))
    (0.0, 0.05)
    >>> widest_interval(((0.0, 0.05), (0.1, None)))
    (0.1, None)
    """
    if not intervals:
        return None
    return max(intervals, key=lambda iv: (math.inf if iv[1] is None else iv[1] - iv[0], iv[0]))
