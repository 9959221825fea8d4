"""Spec tables in named parameters: ``[parameters]``, polynomial expressions, ``[polynomial]``.

A spec in named parameters gives ranges in ``[parameters]`` (``NAME = [lo, hi]``,
or a number for a fixed value) and polynomials as text in ``s`` and those names,
read by the safe parser :func:`kharitonov_ude.families._expr.parse_polynomial` (never
evaluated):

* ``[plant] den = "J*s^2 + bs*s + ks"`` (and optionally ``num``): a UDE loop
  around ``den(s, q) y = num(q) u + d``
  (:class:`~kharitonov_ude.families._parametric_models.ParametricUDEDesign`);
* ``[interval_plant] num = "K"``, ``den = "J*s^2 + c*s"`` with a
  ``[fixed_controller]``: a fixed controller around that plant;
* ``[polynomial] p = "..."``: the polynomial itself.

Elsewhere a numeric polynomial may replace a coefficient list:
``[reference] pm = "(s + 5)^2"`` instead of ``am``, ``[fixed_controller] num``
and ``den``, ``[controller] a`` (the controller's monic ``Pa``), ``filter_num``
and ``filter_den`` (in ``x = T s``), ``[affine_polynomial] constant`` and each
parameter's ``coefficients``.
"""

from __future__ import annotations

from decimal import Decimal

from .._errors import SpecError
from .._validate import describe, real_number
from ..families._model import ReferenceModel
from ..families._parametric_family import parameter_box
from ..families._parametric_models import ParametricPlantLoop, ParametricUDEDesign, UncertainPolynomial
from ..families._expr import parse_polynomial

__all__ = ["expressions_to_lists", "parametric_target", "parameter_table", "reference_from_table"]


def parameter_table(data: dict) -> dict:
    """``[parameters]`` as ``{name: (lo, hi)}`` (a number is a fixed value), validated."""
    table = data.get("parameters", {})
    if not isinstance(table, dict):
        raise SpecError("parameters", f"expected a table [parameters] of ranges NAME = [lo, hi], got {describe(table)}")
    ranges = {}
    for name, value in table.items():
        if isinstance(value, (int, float, Decimal)) and not isinstance(value, bool):
            value = [value, value]
        ranges[name] = value
    parameter_box("parameters", ranges)  # names and ranges checked here, each naming its field
    return ranges


def _numeric(field: str, text) -> list[float]:
    """A numeric polynomial in ``s`` as floats that keep their exact values, lowest power first."""
    p = parse_polynomial(text, (), field)
    return [real_number(field, c) for c in p.evaluate([])]


def _prototype(field: str, text) -> list[float]:
    """A filter prototype in ``x = T s`` as floats, lowest power of ``x`` first."""
    p = parse_polynomial(text, ("x",), field)
    if p.degree > 0:
        raise SpecError(field, "the filter is a prototype in x = T s: write it in x, e.g. '1/(1 + x)' has "
                        "filter_num = \"1\" and filter_den = \"1 + x\"")
    top = p.parameter_degrees()[0]
    out = [0.0] * (top + 1)
    for (_, (e,)), c in p.terms().items():
        out[e] = real_number(field, c)
    return out


def reference_from_table(table: dict) -> ReferenceModel:
    """``[reference]`` with ``am`` (list) or ``pm`` (text, monic), and ``bm`` (default ``Pm(0)``)."""
    if "pm" in table:
        p = parse_polynomial(table["pm"], (), "reference.pm")
        c = p.evaluate([])
        if p.degree < 1 or c[-1] != 1:
            raise SpecError("reference.pm", f"expected a monic polynomial Pm(s) = s^n + ... of degree n >= 1, got "
                            f"{p.to_text()}")
        am = [real_number("reference.pm", x) for x in c[:-1]]
    else:
        am = table["am"]
    if "bm" in table:
        bm = table["bm"]
    else:  # unity steady-state gain
        bm = real_number("reference.am[0]", am[0]) if isinstance(am, list) and am else 1.0
    return ReferenceModel(am, bm)


def expressions_to_lists(data: dict) -> dict:
    """The spec with numeric expressions replaced by the coefficient lists they stand for."""
    out = {table: dict(content) if isinstance(content, dict) else content for table, content in data.items()}
    fc = out.get("fixed_controller")
    if isinstance(fc, dict):
        for key in ("num", "den"):
            if isinstance(fc.get(key), str):
                fc[key] = _numeric(f"fixed_controller.{key}", fc[key])
    ctrl = out.get("controller")
    if isinstance(ctrl, dict):
        for key in ("filter_num", "filter_den"):
            if isinstance(ctrl.get(key), str):
                ctrl[key] = _prototype(f"controller.{key}", ctrl[key])
    aff = out.get("affine_polynomial")
    if isinstance(aff, dict):
        lists = {}
        if isinstance(aff.get("constant"), str):
            lists[("constant",)] = _numeric("affine_polynomial.constant", aff["constant"])
        params = aff.get("parameters")
        if isinstance(params, dict):
            params = {k: dict(v) if isinstance(v, dict) else v for k, v in params.items()}
            aff["parameters"] = params
            for pname, entry in params.items():
                if isinstance(entry, dict) and isinstance(entry.get("coefficients"), str):
                    lists[("parameters", pname)] = _numeric(f"affine_polynomial.parameters.{pname}.coefficients",
                                                            entry["coefficients"])
        if lists:  # expressions give only the powers they use: pad every list to the longest
            width = max([len(v) for v in lists.values()] + [len(aff["constant"]) if isinstance(
                aff.get("constant"), list) else 0])
            for where, values in lists.items():
                padded = values + [0.0] * (width - len(values))
                if where == ("constant",):
                    aff["constant"] = padded
                else:
                    params[where[1]]["coefficients"] = padded
            if isinstance(aff.get("constant"), list) and len(aff["constant"]) < width:
                aff["constant"] = list(aff["constant"]) + [0.0] * (width - len(aff["constant"]))
    return out


def _sub(prefix: str, exc: SpecError) -> SpecError:
    return exc if exc.field.startswith(prefix) or "." in exc.field else SpecError(f"{prefix}.{exc.field}", exc.problem)


def parametric_target(data: dict):
    """The model of a spec in named parameters, or None when the spec holds none."""
    plant = data.get("plant") if isinstance(data.get("plant"), dict) else {}
    ip = data.get("interval_plant") if isinstance(data.get("interval_plant"), dict) else {}
    if "den" in plant:
        return _ude(data)
    if "num" in ip or "den" in ip:
        return _loop(data)
    if "polynomial" in data:
        ranges = parameter_table(data)
        names = tuple(ranges)
        p = parse_polynomial(data["polynomial"]["p"], names, "polynomial.p")
        try:
            return UncertainPolynomial(p, ranges)
        except SpecError as exc:
            raise (SpecError("polynomial.p", exc.problem) if exc.field == "polynomial" else exc) from None
    return None


def _ude(data: dict) -> ParametricUDEDesign:
    ranges = parameter_table(data)
    names = tuple(ranges)
    plant = data["plant"]
    if "reference" not in data:
        raise SpecError("reference", "missing table [reference] (a UDE design around [plant] den needs its "
                        "reference model)")
    den = parse_polynomial(plant["den"], names, "plant.den")
    num = plant.get("num", 1)
    num = parse_polynomial(num, names, "plant.num") if isinstance(num, str) else num
    reference = reference_from_table(data["reference"])
    ctrl = data.get("controller", {})
    keys = {key: ctrl[key] for key in ("k", "T", "filter_num", "filter_den", "b_nominal", "a") if key in ctrl}
    return ParametricUDEDesign(den, ranges, reference, num, **keys)


def _loop(data: dict) -> ParametricPlantLoop:
    ranges = parameter_table(data)
    names = tuple(ranges)
    ip = data["interval_plant"]
    for key in ("num", "den"):
        if key not in ip:
            raise SpecError(f"interval_plant.{key}", "missing required key (the plant is given by num and den)")
    if "fixed_controller" not in data:
        raise SpecError("fixed_controller", "missing table [fixed_controller] ([interval_plant] and "
                        "[fixed_controller] go together)")
    fc = data["fixed_controller"]
    npl = ip["num"]
    npl = parse_polynomial(npl, names, "interval_plant.num") if isinstance(npl, str) else npl
    dpl = parse_polynomial(ip["den"], names, "interval_plant.den")
    return ParametricPlantLoop(fc["num"], fc["den"], npl, dpl, ranges)
