"""Exact (and, for the damping ratio, estimated) predicates the search and the verification decide with.

Each takes a canonical :class:`UDEDesign` or a loop in physical parameters
(:class:`ParametricUDEDesign`); the family model decides which exact test
applies (a finite test set, or the mapping theorem for multilinear
dependence, where a verdict that runs out of its budget counts as a no).
Coefficients lowest power first.
"""

from __future__ import annotations

from fractions import Fraction

from ..exact._poly import exact_poly, poly_shift, to_fraction
from ..stability._routh import is_hurwitz, root_counts_exact

__all__ = ["shift_exact", "hurwitz_shifted", "family_stable", "decay_ok_exact", "damping_ok", "filter_loop_ok",
           "is_parametric", "gain_ratio_range"]


def is_parametric(design) -> bool:
    """Whether ``design`` is a loop in physical parameters (a :class:`ParametricUDEDesign`).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> is_parametric(ku.load_spec("examples/servo-lag.toml").parametric), is_parametric(ku.example("servo"))
    (True, False)
    """
    from ..families._kinds import is_kind

    return is_kind(design, "parametric_ude")


def family_stable(design, T: float) -> bool:
    """The exact family verdict at ``T`` (gains as in ``design``), without the design warnings.

    :func:`check_family` on a finite test set; the mapping theorem on a
    multilinear family (None, the budget exhausted, is a False).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> d = ku.example("first-order").with_k((0.5,))     # Hurwitz iff T < 1 / (1 - k1) = 2
    >>> family_stable(d, 1.5), family_stable(d, 2.5)
    (True, False)
    """
    from ..analysis._robust import check_family

    family = design.family(T)
    if family.is_mapping:
        from ..analysis._parametric_check import mapping_verdict

        verdict = mapping_verdict(family.characteristic, family.box())
        return verdict is not None and verdict.robustly_stable is True
    return bool(check_family(family).robustly_stable)


def shift_exact(coeffs, alpha: float) -> list[Fraction]:
    """``p(s - alpha)`` on the rationals the floats represent."""
    return list(poly_shift(exact_poly(coeffs), -to_fraction(alpha, "alpha")))


def hurwitz_shifted(coeffs, alpha: float) -> bool:
    """Exact: every root of ``coeffs`` has real part < ``-alpha``."""
    if not alpha:
        return is_hurwitz(coeffs)
    lhp, _, _ = root_counts_exact(shift_exact(coeffs, alpha))
    return lhp == len(coeffs) - 1


def decay_ok_exact(design, T: float, alpha: float) -> bool:
    """Exact: every member at ``T`` has its roots at real part < ``-alpha``.

    The edge theorem with Bialas' segment test, exact when the float test is
    in doubt (a multilinear family: the mapping theorem on ``Pc(s - alpha)``):
    the predicate whose bisection in ``alpha`` is
    :func:`kharitonov_ude.decay_rate` (one evaluation instead of a bisection).
    """
    from ..analysis._margins import decays_faster_than

    return bool(decays_faster_than(design.with_T(T), alpha))


def damping_ok(design, T: float, zeta: float) -> bool:
    """Every member at ``T`` has damping ratio at least ``zeta`` (by :func:`._performance.damping_ratio`)."""
    from ._performance import damping_ratio

    return damping_ratio(design.with_T(T)).value >= zeta


def gain_ratio_range(design) -> tuple[float, ...]:
    """The extreme gain ratios ``r = b0 / b`` of the design (one value when ``b`` is known).

    For a loop in physical parameters whose ``den`` has the controller order,
    ``b = num / lead`` (``lead`` the coefficient of ``s^n``): a ratio of
    functions affine in each parameter, so monotone in each, extreme at the
    vertices of the box.  None when ``den`` has a higher degree (unmodelled
    dynamics: no canonical gain).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> d = ku.ParametricUDEDesign("J s^2 + s", {"J": (0.5, 2)}, ku.ReferenceModel([1, 2]), a=[0, 0], b_nominal=1)
    >>> gain_ratio_range(d)           # r = b0 J
    (0.5, 2.0)
    """
    if not is_parametric(design):
        if not design.plant.b_uncertain:
            return (float(design.gain_ratio()),)
        return tuple(float(design.gain_ratio(b)) for b in design.plant.b_interval)
    n = design.n
    if design.den.degree != n:
        return None
    from ..families._parametric_family import box_corners

    b0 = Fraction(design.b_nominal)
    values = set()
    for q in box_corners([(Fraction(lo), Fraction(hi)) for lo, hi in zip(design.lower, design.upper)]):
        values.add(b0 * design.den.evaluate(q)[n] / design.num.evaluate(q)[0])
    lo, hi = min(values), max(values)
    return (float(lo),) if lo == hi else (float(lo), float(hi))


def filter_loop_ok(design) -> bool:
    """Whether ``Nf + r (Df - Nf)`` (in ``x = T s``) is Hurwitz for every gain ratio ``r``.

    For small ``T`` the fast roots of ``Pc`` are those of this polynomial over
    ``T``; if it is not Hurwitz for some ``r`` in the gain range, no small
    ``T`` works whatever the gains.  Exact (a segment in ``r``).  A plant in
    physical parameters of a degree above the controller order has no
    canonical gain ratio: True (the search's exact tests decide).
    """
    from ..stability._segments import segment_is_stable

    num = list(design.filter_num) + [0.0] * (len(design.filter_den) - len(design.filter_num))
    den = list(design.filter_den)
    ends = gain_ratio_range(design)
    if ends is None:
        return True

    def poly(r):
        return [Fraction(a) + Fraction(r) * (Fraction(b) - Fraction(a)) for a, b in zip(num, den)]

    if len(ends) == 1:
        return is_hurwitz(poly(ends[0]))
    return segment_is_stable(poly(ends[0]), poly(ends[1]))
