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

__all__ = ["check_parametric", "family_dependence"]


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
