"""``kharitonov-check`` on specs in named parameters (``[parameters]`` and polynomial expressions).

The check (text and JSON, exit 3 when the mapping test runs out of its
``--budget``), ``--samples``, ``--plot``, ``--t-range``, ``--margins`` and
``--synthesize``, kept apart from :mod:`kharitonov_ude.cli._cli` so that each
file stays small; the shared formatting lives there.
"""

from __future__ import annotations

import json
import sys
import warnings

from .._errors import KharitonovWarning, SpecError
from ..families._kinds import counted, filter_constant, is_ude_loop, kind_of, require_analysis
from ._common import PLOT_SAMPLES, cli_spelling, run_monte_carlo
from ._format import format_number as _fmt
from ._format import format_poly as _poly
from ._format import format_real_part, segment_lines, stable_because

EXIT_STABLE, EXIT_UNSTABLE, EXIT_UNDECIDED = 0, 1, 3


def _members(names, values) -> str:
    return ", ".join(f"{n} = {_fmt(v)}" for n, v in zip(names, values))


def _box(model) -> str:
    parts = []
    for name, (lo, hi) in model.parameters.items():
        parts.append(f"{name} = {_fmt(lo)}" if lo == hi else f"{name} in [{_fmt(lo)}, {_fmt(hi)}]")
    return ", ".join(parts) or "none"


#: The JSON ``model`` of each kind in named parameters (by its registry key).
JSON_MODEL = {"parametric_ude": "ude", "parametric_loop": "interval_plant", "parametric_polynomial": "polynomial"}


def _model_kind(model) -> str:
    return JSON_MODEL[kind_of(model).key]


def _ude_header(spec, model) -> list[str]:
    num = model.num.to_text(6)
    plant = f"den(s) y = {'' if num == '1' else num + ' '}u + d with den = {model.den.to_text(6)}"
    lines = [f"{spec.name}: UDE design around the plant {plant}; controller order n = {model.n}, "
             f"T = {_fmt(model.T)}, k = {list(model.k)}"]
    if not model.default_filter:
        lines[0] += f", filter {list(model.filter_num)}/{list(model.filter_den)} in T s"
    lines.append(f"  parameters: {_box(model)}")
    pa = _poly(tuple(model.a) + (1.0,))
    lines.append(f"  the controller's model: Pa = {pa}, b0 = {_fmt(model.b_nominal)}")
    lines.append(f"  Pc = {model.characteristic().to_text(6)}")
    return lines


def _loop_header(spec, model) -> list[str]:
    lines = [f"{spec.name}: fixed controller ({_poly(model.controller_num)})/({_poly(model.controller_den)}) "
             f"around the plant ({model.plant_num.to_text(6)})/({model.plant_den.to_text(6)}), unity feedback"]
    lines.append(f"  parameters: {_box(model)}")
    lines.append(f"  Nc Np + Dc Dp = {model.characteristic().to_text(6)}")
    return lines


def _polynomial_header(spec, model) -> list[str]:
    return [f"{spec.name}: polynomial {model.polynomial.to_text(6)}", f"  parameters: {_box(model)}"]


#: The first lines of the report of each kind in named parameters (by its registry key).
HEADERS = {"parametric_ude": _ude_header, "parametric_loop": _loop_header, "parametric_polynomial": _polynomial_header}


def header(spec) -> list[str]:
    """The first lines of the report: what the spec holds, its parameters, the controller's model."""
    return HEADERS[kind_of(spec.parametric).key](spec, spec.parametric)


def _verdict_lines(verdict, family) -> list[str]:
    lines = []
    names = family.names
    members = {t.name: t.start_member for t in getattr(family, "tests", ()) if not t.is_segment}
    if verdict.vertices:
        lines.append("vertex polynomials (at corners of the parameter box):")
        width = max(7, max(len(v.name) for v in verdict.vertices) + 1)
        rows = [(v, _poly(v.coefficients)) for v in verdict.vertices]
        pw = max(len(p) for _, p in rows)
        lines.append(f"  {'vertex':<{width}}{'Hurwitz':<9}{'max Re(root)':>14}   {'polynomial':<{pw}}   parameters")
        for v, p in rows:
            lines.append(f"  {v.name:<{width}}{'yes' if v.hurwitz else 'NO':<9}{format_real_part(v.max_real_part):>14}   "
                         f"{p:<{pw}}   {_members(names, members.get(v.name, ()))}")
    if verdict.segments:
        lines += segment_lines(verdict.segments,
                               lambda sg: f"{_members(names, sg.start_member)} -- {_members(names, sg.end_member)}")
    lines.append(f"method: {verdict.method} (dependence: {verdict.dependence}): {verdict.reason}")
    if verdict.robustly_stable:
        what = stable_because(verdict.method, family.domain)
        if verdict.method == "mapping":
            boxes = verdict.mapping["boxes"]
            what = ("the mapping theorem certifies the whole box at once" if boxes == 1 else
                    f"the mapping theorem certifies all {boxes} sub-boxes examined")
        lines.append(f"verdict: ROBUSTLY STABLE ({what})")
    elif verdict.robustly_stable is None:
        m = verdict.mapping
        lines.append(f"verdict: UNDECIDED: the budget of {m['budget']} sub-boxes ran out with "
                     f"{100 * m['certified_fraction']:.4g} % of the box certified and no unstable member found "
                     "(raise it with --budget N)")
    else:
        member = verdict.counterexample_member["parameters"]
        lines.append(f"verdict: NOT ROBUSTLY STABLE; unstable member: {_members(member, member.values())}")
        lines.append(f"  its characteristic polynomial: {_poly(verdict.counterexample_coefficients)}")
    return lines


def run_check(spec, args, prog: str) -> int:
    """The robustness check of a spec in named parameters: 0 stable, 1 not, 3 undecided."""
    from ..analysis._robust import check

    model = spec.parametric
    with warnings.catch_warnings():  # printed below as one line each
        warnings.simplefilter("ignore", KharitonovWarning)
        try:
            verdict = check(model, budget=args.budget, dask=args.dask)
        except SpecError as exc:
            if exc.field == "budget":
                raise SpecError("--budget", exc.problem) from None
            raise
    family = model.family()
    for message in verdict.warnings:
        print(f"{prog}: warning: {message}", file=sys.stderr)
    mc = None
    if args.samples:
        mc = run_monte_carlo(model, args)
    # The figure first: if it cannot be written, stdout stays empty (exit 2, nothing half-done).
    plot_samples = _write_plot(model, verdict, args) if args.plot else None
    if args.json:
        out = verdict.to_dict()
        out["model"] = _model_kind(model)
        out["parameters"] = {n: [lo, hi] for n, (lo, hi) in model.parameters.items()}
        members = {t.name: t.start_member for t in getattr(family, "tests", ()) if not t.is_segment}
        for v in out["vertices"]:
            v["parameters"] = dict(zip(family.names, members.get(v["name"], ())))
        if mc is not None:
            out["monte_carlo"] = mc.to_dict()
        if args.plot:
            out["plot"] = {"file": args.plot, "samples": plot_samples}
        print(json.dumps(out, indent=2))
    else:
        lines = header(spec) + _verdict_lines(verdict, family)
        if mc is not None:
            line = (f"monte carlo: {mc.samples} members tested ({counted(mc.corners, 'corner')}, seed {mc.seed}), "
                    f"{mc.unstable} unstable")
            if mc.unstable_sample is not None:
                line += ", e.g. " + _members(family.names, mc.unstable_sample)
            lines.append(line)
        if args.plot:
            left = "values of sampled members" if family.is_mapping else "value sets"  # sampled or exact
            lines.append(f"figure written to {args.plot} ({left} and a root cloud of {plot_samples} sampled members)")
        print("\n".join(lines))
    if verdict.robustly_stable is None:
        return EXIT_UNDECIDED
    return EXIT_STABLE if verdict.robustly_stable else EXIT_UNSTABLE


def _write_plot(model, verdict, args) -> int:
    """The check's figure, titled by the verdict already computed (the mapping test is not run twice);
    the number of members drawn."""
    from ..plotting._figure import check_figure, save_figure  # matplotlib only when a picture is asked for

    samples = PLOT_SAMPLES if args.plot_samples is None else args.plot_samples
    fig = check_figure(model, samples, args.seed, verdict=verdict)
    try:
        save_figure(fig, args.plot, force=args.force)
    except SpecError as exc:
        raise cli_spelling(exc, "--plot") from None
    except OSError as exc:
        raise SpecError("--plot", f"cannot write {args.plot}: {exc.strerror or exc}") from None
    return samples


def _require_ude(spec, option: str):
    analysis = "synthesis" if option == "--synthesize" else "t_range"
    return require_analysis(option, spec.parametric, analysis, "a UDE design ([plant] den, [reference], [controller])")


def t_range_report(spec, exact: bool, budget=None, dask=None):
    """``(dict for JSON, text)`` of the admissible ``T`` of a UDE loop in named parameters: the exact
    set for a box or affine family, certified bounds for a multilinear or polynomial one."""
    from ..analysis._trange import admissible_T
    from ..analysis._trange_bounds import AdmissibleTBounds
    from ._cli_margins import t_range_text

    model = _require_ude(spec, "--t-range")
    try:
        result = admissible_T(model, exact=exact, budget=budget, dask=dask)
    except SpecError as exc:
        if exc.field in ("exact", "budget"):
            raise SpecError(f"--{exc.field}", exc.problem.replace("leave out exact", "leave out --exact")) from None
        raise
    if isinstance(result, AdmissibleTBounds):
        return result.to_dict(), t_range_bounds_text(spec.name, model, result)
    return t_range_text(spec.name, model, result, exact)


def _end(x) -> str:
    return f"{x:.10g}"


def _boxes(n: int) -> str:
    return f"{n} sub-box" + ("" if n == 1 else "es")


def t_range_bounds_text(name: str, model, result) -> str:
    """The report of an :class:`AdmissibleTBounds` (a family without a finite test set)."""
    ignored = "" if model.T is None else f"; the spec's T = {model.T:g} is ignored"
    lines = [f"{name}: admissible filter time constants T > 0 (k = {list(model.k)}{ignored})",
             f"  {model.with_T(1.0).family().dependence} family, no finite test set: certified bounds "
             "(mapping theorem on slabs of T)"]
    from ._cli_margins import format_intervals

    lines.append(f"  outer      {format_intervals(result.outer.intervals)}: where all {result.members_tested} tested "
                 "members (corners, centre, counterexamples) are Hurwitz")
    if result.certified:
        lo, hi = result.certified[0]
        lines.append(f"  certified  [{_end(lo)}, {_end(hi)}]: every member Hurwitz ({_boxes(result.boxes)} of "
                     f"the budget {result.budget})")
        lines.append(f"  not covered: (0, {_end(result.t0)}) (the degree of Pc drops at T = 0)")
    else:
        lines.append(f"  certified  nothing ({_boxes(result.boxes)} of the budget {result.budget})")
    upper, lower = result.T_max_upper, result.T_max_lower
    if upper is None:
        lines.append(f"T_max >= {_end(lower)}: every tested member is Hurwitz for all T > 0; certified up to "
                     f"the cap {_end(result.T_cap)}")
    elif upper == 0.0:
        lines.append("T_max = 0: a tested member is unstable for every small T")
    else:
        member = result.to_dict()["limiting_member"]
        lines.append(f"T_max in [{_end(lower)}, {_end(upper)}] (gap {100 * result.gap:.2g} %) if no member is unstable "
                     f"in (0, {result.t0:.3g}); unstable just above {_end(upper)}: {_members(member, member.values())}")
    away = [iv for iv in result.outer.intervals if iv[0] > 0]
    if away:
        lines.append(f"note: the outer set's intervals away from 0, {format_intervals(away)}, are not examined "
                     "(only T_max is bounded)")
    if not result.converged:
        lines.append(f"note: the budget of {result.budget} sub-boxes ran out before the gap closed to "
                     f"{result.tolerance:g} (raise it with --budget N)")
    return "\n".join(lines)


def margins_report(spec, exact: bool):
    """``(dict for JSON, text)`` of the margins of a family in named parameters (affine families)."""
    from ..analysis._margins import margins

    model = spec.parametric
    filter_constant(model, "--margins needs")
    result = margins(model, exact=exact)
    out = result.to_dict()
    if exact and result.box_scaling_exact is not None:
        out["box_scaling_exact"] = str(result.box_scaling_exact)
    names = model.names
    where_t = f" at T = {model.T:g}, k = {list(model.k)}" if is_ude_loop(model) else ""
    lines = [f"{spec.name}: robustness margins{where_t}"]
    if result.decay_limit_kind == "member":  # a multilinear family: bisection on exact mapping verdicts
        lines[0] += " (multilinear: certified values from exact mapping verdicts and vertex polytopes)"
        where = (f"the member {_members(names, result.decay_limits[0])} (found slower just beyond it)"
                 if result.decay_limits else "the bisection")
    elif result.decay_limit_kind == "vertex":
        where = "the corner " + " and ".join(_members(names, q) for q in result.decay_limits)
    else:
        where = "the edge " + "; ".join(f"{_members(names, a)} -- {_members(names, b)}" for a, b in result.decay_limits)
    a = result.decay_rate
    lines.append(f"  decay rate   {a:.7g}: every root of every member has Re <= {-a:.7g}; set by {where}")
    if result.damping_ratio is None and (result.damping_limit or {}).get("kind") == "undecided":
        lines.append(f"  damping      undecided: {result.damping_limit['reason']}")
    if result.damping_ratio is not None:
        z = result.damping_ratio
        member = (result.damping_limit or {}).get("member", {}).get("parameters", {})
        limit = result.damping_limit or {}
        kind = limit.get("kind", "")
        place = f"the {'' if kind == 'member' else kind + ' '}member {_members(member, member.values())}"
        upper = limit.get("upper_bound")
        if z > 0 and upper is not None and upper - z > 1e-6 * abs(upper):  # a branch and bound's bracket
            lines.append(f"  damping      {z:.7g}: every root of every member has damping ratio -Re/|s| >= {z:.6g}; "
                         f"the least damped member found, {_members(member, member.values())}, has {upper:.6g}")
        elif z > 0:
            lines.append(f"  damping      {z:.7g}: every root of every member has damping ratio -Re/|s| >= {z:.6g}; "
                         f"least damped at {place}")
        else:
            lines.append(f"  damping      {z:.7g}: some member has a root in the closed right half-plane ({place})")
    if result.box_scaling is None:
        lines.append("  box scaling  unbounded: the box scaled about its centre by any rho stays robustly stable")
    elif result.box_scaling == 0.0:
        lines.append("  box scaling  0: the centre of the box is not stable")
    else:
        exact_text = f" = {result.box_scaling_exact}" if exact and result.box_scaling_exact is not None else ""
        lines.append(f"  box scaling  {result.box_scaling:.10g}{exact_text}: the parameter box scaled about its centre "
                     f"by rho < {result.box_scaling:.6g} stays robustly stable"
                     + (f"; set by {', '.join(result.box_limiting)}" if result.box_limiting else ""))
    return out, "\n".join(lines)


def run_margins(spec, args, prog: str) -> int:
    """``--t-range`` and/or ``--margins`` of a spec in named parameters; 0 when computed."""
    if is_ude_loop(spec.parametric):
        for message in spec.parametric.design_warnings():
            print(f"{prog}: warning: {message}", file=sys.stderr)
    outs, texts = {}, []
    if args.t_range:
        out, text = t_range_report(spec, args.exact, args.budget, args.dask)
        outs.update(out)
        texts.append(text)
    if args.margins:
        out, text = margins_report(spec, args.exact)
        outs.update(out)
        texts.append(text)
    print(json.dumps(outs, indent=2) if args.json else "\n".join(texts))
    return 0


def synthesis_model(spec):
    """The UDE loop in named parameters that ``--synthesize`` designs the gains of (or a clear refusal)."""
    return _require_ude(spec, "--synthesize")
