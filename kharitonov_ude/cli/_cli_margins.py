"""``kharitonov-check --t-range`` and ``--margins``: text tables and JSON.

Kept apart from :mod:`kharitonov_ude._cli` so the plain check imports none of it.
"""

from __future__ import annotations

import json
import sys

from ..families._kinds import filter_constant, is_ude_loop, require_analysis
from ._format import format_vector as _vec


def format_end(x) -> str:
    return "inf" if x is None else f"{x:.10g}"


def format_intervals(intervals, closed=None) -> str:
    if not intervals:
        return "(empty)"
    parts = []
    for k, (lo, hi) in enumerate(intervals):
        lc, hc = closed[k] if closed else (False, False)
        parts.append(f"{'[' if lc else '('}{format_end(lo)}, {format_end(hi)}{']' if hc else ')'}")
    return " U ".join(parts)


#: Exact values whose text is longer than this are shown as ~15 digits and a polynomial.
READABLE_LENGTH = 40


def readable_exact(value) -> str:
    """An exact algebraic number as a person reads it.

    Short forms as they are (``1``, ``-17/2 + sqrt(33)/2``); a long one (floats
    are exact binary fractions, so radicals and ``CRootOf`` objects often carry
    50-digit integers) as 15 significant digits and the monic minimal
    polynomial with rounded coefficients, e.g.
    ``10.2791279016354 (root of x^2 - 28.3 x + 185, coefficients rounded)``.
    The exact value stays in the JSON output.
    """
    import sympy as sp

    if value is None:
        return "oo"
    text = str(value)
    if len(text) <= READABLE_LENGTH:
        return text
    approx = sp.N(value, 15)
    x = sp.Symbol("x")
    if isinstance(value, sp.Rational):
        return f"{approx} (a rational with a {len(str(value.q))}-digit denominator)"
    try:
        poly = value.poly if isinstance(value, sp.CRootOf) else sp.minimal_polynomial(value, x, polys=True)
        poly = sp.Poly(poly.as_expr().subs(poly.gens[0], x), x)
    except (NotImplementedError, ValueError, TypeError, AttributeError):  # pragma: no cover - sympy cannot say
        return f"{approx} (algebraic)"
    lead = poly.LC()
    terms = []
    for (power,), c in poly.terms():
        c = float(c / lead)
        mono = "" if power == 0 else ("x" if power == 1 else f"x^{power}")
        size = f"{abs(c):.6g}"
        body = mono if (size == "1" and mono) else (f"{size} {mono}".strip())
        sign = "-" if c < 0 else "+"
        terms.append((sign, body))
    first_sign, first = terms[0]
    shown = ("-" if first_sign == "-" else "") + first + "".join(f" {sg} {b}" for sg, b in terms[1:])
    return f"{approx} (root of {shown}, coefficients rounded)"


def format_exact_intervals(intervals) -> str:
    if not intervals:
        return "(empty)"
    return " U ".join(f"({readable_exact(a)}, {readable_exact(b)})" for a, b in intervals)


def _require_design(spec, option: str):
    return require_analysis(option, spec.target, "t_range")  # the kind's own name when it has no T


def t_range_report(spec, exact: bool):
    """``(dict for JSON, text)`` of the admissible ``T`` of a spec's design."""
    from ..analysis._trange import admissible_T

    design = _require_design(spec, "--t-range")
    return t_range_text(spec.name, design, admissible_T(design, exact=exact), exact)


def t_range_text(name: str, model, result, exact: bool):
    """``(dict for JSON, text)`` of an :class:`AdmissibleT` of ``model`` (a design with ``k`` and ``T``)."""
    out = result.to_dict()
    if exact:
        out["admissible_T_exact"] = [[str(a), None if b is None else str(b)] for a, b in result.exact_intervals]
        out["T_max_exact"] = None if result.T_max_exact is None else str(result.T_max_exact)
    ignored = "" if model.T is None else f"; the spec's T = {model.T:g} is ignored"
    lines = [f"{name}: admissible filter time constants T > 0 (k = {list(model.k)}{ignored})"]
    width = max([8] + [len(n) + 2 for n in result.per_vertex])
    label = "vertex" if all(n in ("P11", "P12", "P21", "P22") for n in result.per_vertex) else "test"
    lines.append(f"  {label:<{width}}Hurwitz for T in")
    for n, r in result.per_vertex.items():
        lines.append(f"  {n:<{width}}{format_intervals(r.intervals)}")
    lines.append(f"  {'all':<{width}}{format_intervals(result.intervals)}")
    if exact:
        lines.append(f"  {'exact':<{width}}{format_exact_intervals(result.exact_intervals)}")
    if result.T_max is None:
        lines.append("T_max: none (every small T works and the interval from 0 is unbounded)")
    elif result.T_max == 0.0:
        lines.append("T_max = 0: no small T works (Pm + Pk is not Hurwitz, or a vertex fails as T -> 0)")
    else:
        exact_text = f" = {readable_exact(result.T_max_exact)}" if exact and str(result.T_max_exact) != format_end(result.T_max) else ""
        lines.append(f"T_max = {format_end(result.T_max)}{exact_text} (set by {', '.join(result.limiting)})")
    if len(result.intervals) > 1:
        lines.append(f"note: the admissible set has {len(result.intervals)} separate intervals")
    return out, "\n".join(lines)


def margins_report(spec, exact: bool):
    """``(dict for JSON, text)`` of the decay rate and box scaling of a spec's design."""
    from ..analysis._margins import margins

    target = spec.target
    if is_ude_loop(target):
        design = spec.design
        filter_constant(design, "--margins needs")
        lines = [f"{spec.name}: robustness margins at T = {design.T:g}, k = {list(design.k)}"]
        what = "f = "
    else:
        lines = [f"{spec.name}: robustness margins of the family"]
        what = "parameters "
    result = margins(target, exact=exact)
    out = result.to_dict()
    if exact:  # null where no exact value exists (unbounded, or a multilinear family's bisection)
        out["box_scaling_exact"] = None if result.box_scaling_exact is None else str(result.box_scaling_exact)
    if result.decay_rate is not None:
        if result.decay_limit_kind == "vertex":
            where = f"the corner {what}" + " and ".join(_vec(f) for f in result.decay_limits)
        else:
            where = "the edge " + "; ".join(f"{_vec(a)} -- {_vec(b)}" for a, b in result.decay_limits)
        a = result.decay_rate
        lines.append(f"  decay rate   {a:.7g}: every root of every member has Re <= {-a:.7g}; set by {where}")
    if result.damping_ratio is not None:
        z = result.damping_ratio
        place = _where(result.damping_limit)
        if z > 0:
            lines.append(f"  damping      {z:.7g}: every root of every member has damping ratio -Re/|s| >= {z:.6g}; "
                         f"least damped at {place}")
        else:
            lines.append(f"  damping      {z:.7g}: some member has a root in the closed right half-plane ({place})")
    if result.spectral_radius is not None:
        lines.append(f"  spectral radius {result.spectral_radius:.7g}: every root of every member has |z| <= "
                     f"{result.spectral_radius:.7g}; largest at {_where(result.spectral_limit)}")
    if result.box_scaling is None:
        lines.append("  box scaling  unbounded: the box scaled about its centre by any rho stays robustly stable")
    elif result.box_scaling == 0.0:
        lines.append("  box scaling  0: the centre of the box is not stable")
    else:
        exact_text = ""
        if exact:
            exact_text = (" (no exact value: bisection on exact verdicts)" if result.box_scaling_exact is None
                          else f" = {readable_exact(result.box_scaling_exact)}")
        lines.append(
            f"  box scaling  {result.box_scaling:.10g}{exact_text}: the box scaled about its centre by "
            f"rho < {result.box_scaling:.6g} stays robustly stable"
            + (f"; set by {', '.join(result.box_limiting)}" if result.box_limiting else "")
        )
    return out, "\n".join(lines)


def _where(limit: dict) -> str:
    member = limit.get("member", {})
    if "f" in member:
        text = f"f = {_vec(member['f'])}" + (f", b = {member['b']:g}" if "b" in member else "")
    elif "num" in member:
        text = f"plant num = {_vec(member['num'])}, den = {_vec(member['den'])}"
    elif "q" in member:
        text = ", ".join(f"{k} = {v:g}" for k, v in member["q"].items())
    else:
        text = f"coefficients {_vec(limit['coefficients'])}"
    return f"the {limit['kind']} member {text}"


def run(spec, args, prog: str) -> int:
    """Run ``--t-range`` and/or ``--margins``; 0 when computed."""
    if is_ude_loop(spec.target):
        for message in spec.target.design_warnings():
            print(f"{prog}: warning: {message}", file=sys.stderr)
    outs, texts = {}, []
    if args.t_range:
        out, text = t_range_report(spec, args.exact)
        outs.update(out)
        texts.append(text)
    if args.margins:
        out, text = margins_report(spec, args.exact)
        outs.update(out)
        texts.append(text)
    if args.json:
        print(json.dumps(outs, indent=2))
    else:
        print("\n".join(texts))
    return 0
