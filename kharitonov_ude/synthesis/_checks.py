"""Exact (and, for the damping ratio, estimated) predicates the search and the verification decide with.

Coefficients lowest power first.
"""

from __future__ import annotations

import math
from fractions import Fraction

from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz, root_counts_exact

__all__ = ["shift_exact", "hurwitz_shifted", "decay_ok_exact", "damping_ok", "filter_loop_ok"]


def shift_exact(coeffs, alpha: float) -> list[Fraction]:
    """``p(s - alpha)`` on the rationals the floats represent."""
    a = Fraction(alpha)
    p = [Fraction(c) for c in coeffs]
    m = len(p) - 1
    return [sum((math.comb(j, i) * (-a) ** (j - i) * p[j] for j in range(i, m + 1)), Fraction(0)) for i in range(m + 1)]


def hurwitz_shifted(coeffs, alpha: float) -> bool:
    """Exact: every root of ``coeffs`` has real part < ``-alpha``."""
    if not alpha:
        return is_hurwitz(coeffs)
    lhp, _, _ = root_counts_exact(shift_exact(coeffs, alpha))
    return lhp == len(coeffs) - 1


def decay_ok_exact(design: UDEDesign, T: float, alpha: float) -> bool:
    """Exact: every member at ``T`` has its roots at real part < ``-alpha``.

    The edge theorem with Bialas' segment test, exact when the float test is
    in doubt: the predicate whose bisection in ``alpha`` is
    :func:`kharitonov_ude.decay_rate` (one evaluation instead of a bisection).
    """
    from ..analysis._margins import decays_faster_than

    return bool(decays_faster_than(design.with_T(T), alpha))


def damping_ok(design: UDEDesign, T: float, zeta: float) -> bool:
    """Every member at ``T`` has damping ratio at least ``zeta`` (by :func:`._performance.damping_ratio`)."""
    from ._performance import damping_ratio

    return damping_ratio(design.with_T(T)).value >= zeta


def filter_loop_ok(design: UDEDesign) -> bool:
    """Whether ``Nf + r (Df - Nf)`` (in ``x = T s``) is Hurwitz for every gain ratio ``r``.

    For small ``T`` the fast roots of ``Pc`` are those of this polynomial over
    ``T``; if it is not Hurwitz for some ``r`` in the gain range, no small
    ``T`` works whatever the gains.  Exact (a segment in ``r``).
    """
    from ..stability._segments import segment_is_stable

    num = list(design.filter_num) + [0.0] * (len(design.filter_den) - len(design.filter_num))
    den = list(design.filter_den)
    lo, hi = design.plant.b_interval
    ends = [float(design.gain_ratio(b)) for b in (lo, hi)] if design.plant.b_uncertain else [float(design.gain_ratio())]

    def poly(r):
        return [Fraction(a) + Fraction(r) * (Fraction(b) - Fraction(a)) for a, b in zip(num, den)]

    if len(ends) == 1:
        return is_hurwitz(poly(ends[0]))
    return segment_is_stable(poly(ends[0]), poly(ends[1]))
