"""Verdicts on families in named parameters: the exact test set of their class, or the mapping theorem.

:func:`kharitonov_ude.check` sends the models of
:mod:`kharitonov_ude.families._parametric_models` and :class:`ParametricFamily`
here.  A family whose plant polynomials are interval polynomials in their
parameters (``"box"``) or whose coefficients are affine in them (``"affine"``) is
a :class:`PolynomialFamily` with an exact finite test set, decided by
:func:`check_family`; a multilinear or polynomial one by
:func:`kharitonov_ude.check_multilinear`, whose verdict may be None (budget).
"""

from __future__ import annotations

from dataclasses import replace

from .._errors import SpecError
from .._validate import describe
from ..families._family import PolynomialFamily
from ..families._parametric_family import ParametricFamily
from ..families._parametric_models import ParametricUDEDesign, is_parametric_model
from ._mapping import MAPPING_BUDGET, check_multilinear
from ._robust import RobustVerdict, check_family

__all__ = ["check_parametric", "family_dependence", "mapping_verdict", "mapping_decay_rate"]


def family_dependence(family) -> str:
    """``"box"`` (generalized Kharitonov test set), ``"affine"`` (edges), ``"multilinear"`` or ``"polynomial"``."""
    if isinstance(family, ParametricFamily):
        return family.dependence
    return "affine" if family.method == "edges" else "box"


def check_parametric(target, *, budget: int | None = None, dask=None) -> RobustVerdict:
    """Robust stability of a model in named parameters (or of its family model).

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
    messages: tuple[str, ...] = ()
    if isinstance(target, (PolynomialFamily, ParametricFamily)):
        family = target
    elif is_parametric_model(target):
        if isinstance(target, ParametricUDEDesign) and target.T is None:
            raise SpecError("controller.T", "missing required key (a robustness check needs the filter time constant)")
        family = target.family()
        if isinstance(target, ParametricUDEDesign):
            messages = target.warn()
    else:
        raise SpecError("target", f"expected a model in named parameters, got {describe(target)}")
    dependence = family_dependence(family)
    if isinstance(family, PolynomialFamily):
        verdict = check_family(family, dask=dask)
        return replace(verdict, warnings=messages, dependence=dependence)
    result = check_multilinear(family.characteristic, family.box(), MAPPING_BUDGET if budget is None else budget,
                               dask=dask)
    counterexample = coeffs = member = None
    if result.counterexample is not None:
        q = [result.counterexample[n] for n in family.names]
        counterexample = tuple(float(x) for x in q)
        coeffs = tuple(float(c) for c in result.counterexample_coefficients)
        member = {"parameters": dict(zip(family.names, counterexample)),
                  "parameters_exact": {n: str(x) for n, x in zip(family.names, q)}}
    mapping = {"certified_fraction": result.certified_fraction, "boxes": result.boxes, "budget": result.budget,
               "open_boxes": result.open_boxes}
    return RobustVerdict(result.robustly_stable, (), counterexample, family.kind, messages, "mapping", family.reason,
                         (), coeffs, member, dependence, mapping)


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
    from fractions import Fraction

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
    from fractions import Fraction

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
    values are certified (on the safe side).  The damping ratio is not computed (None).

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
    from fractions import Fraction

    from ._margins import Margins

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
