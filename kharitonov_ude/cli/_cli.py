"""``kharitonov-check``: the command line, a thin layer over the public API.

Exit status: 0 robustly stable (or the requested answer was computed, as
with ``--t-range`` and ``--margins``), 1 not robustly stable (with
``--synthesize``: no design found), 2 bad input or usage (one line on stderr),
3 undecided (the mapping test of a spec in named parameters ran out of its
budget of sub-boxes, ``--budget``), 74 the output could not be written (stdout or
a file), 130 interrupted (Ctrl-C), 141 stdout was a pipe closed early (quietly).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from .._errors import KharitonovError, KharitonovWarning, OutputError, SpecError
from ..families._kinds import counted, family_of, kind_of, require_analysis
from ._common import PLOT_SAMPLES, cli_spelling, run_monte_carlo
from ._exit import run_guarded
from ._format import segment_lines, stable_because
from ._format import format_number as _fmt
from ._format import format_poly as _poly
from ._format import format_real_part as _fmt_re
from ._format import format_vector as _vec

EXIT_STABLE, EXIT_UNSTABLE, EXIT_BAD_INPUT, EXIT_UNDECIDED = 0, 1, 2, 3
PROG = "kharitonov-check"


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise _UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Robust stability of a UDE-controlled interval plant, or of an interval polynomial.",
        epilog="Exit status: 0 robustly stable, 1 not robustly stable, 2 bad input or usage, 3 undecided (the "
               "mapping test ran out of its --budget of sub-boxes), 74 the output could not be written, "
               "130 interrupted, 141 stdout closed early (a pipe).",
    )
    parser.add_argument("spec", nargs="?", help="TOML spec file (see README: 'Spec format')")
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    parser.add_argument("--example", metavar="NAME", help="check a built-in example instead of a file")
    parser.add_argument("--list-examples", action="store_true", help="list the built-in examples and exit")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--samples", type=_sample_count, default=0, metavar="N",
                        help="also test N random members of the box (Monte Carlo); 1e6 is read as 1000000")
    parser.add_argument("--seed", type=_nonnegative_int, default=0, metavar="S",
                        help="seed of the Monte-Carlo draws, >= 0 (default 0)")
    parser.add_argument("--dask", metavar="ADDRESS",
                        help="run the Monte Carlo on dask: 'local' (a LocalCluster of 2 workers) or a scheduler "
                             "address such as tcp://host:8786; same answer as without (needs dask[distributed])")
    parser.add_argument("--plot", type=_file_name, metavar="FILE.png",
                        help=f"also write the check's figure (value sets and a root cloud of --samples members, "
                             f"default {PLOT_SAMPLES})")
    parser.add_argument("--plot-samples", type=_plot_sample_count, metavar="N",
                        help="with --plot: members drawn in the root cloud, overriding --samples (which also "
                             "sets the Monte Carlo)")
    parser.add_argument("--force", action="store_true", help="let --plot or --write-spec overwrite an existing file")
    parser.add_argument("--synthesize", action="store_true",
                        help="choose the gains k and the largest admissible T (k and T in the spec are ignored)")
    parser.add_argument("--k-bound", type=_finite_float, metavar="KB",
                        help="with --synthesize: bound |k_i| <= KB (default 10 max(1, max|am_i|))")
    parser.add_argument("--alpha", type=_finite_float, metavar="A",
                        help="with --synthesize: require every root at real part < -A (default: half the "
                             "reference model's decay rate; 0 for robust stability only)")
    parser.add_argument("--zeta", type=_finite_float, metavar="Z",
                        help="with --synthesize: also require a damping ratio >= Z (0 <= Z < 1) for every root")
    parser.add_argument("--write-spec", type=_file_name, metavar="FILE.toml",
                        help="with --synthesize: write the designed controller (k, T_design) as a spec file")
    parser.add_argument("--t-range", action="store_true",
                        help="the exact set of filter time constants T > 0 that keep the design robustly stable "
                             "(the spec's T is ignored and may be absent)")
    parser.add_argument("--margins", action="store_true",
                        help="decay rate, damping ratio (or spectral radius) and box scaling of the family")
    parser.add_argument("--worst-case", action="store_true",
                        help="the worst case in frequency over the family: the disturbance peak of a UDE loop; "
                             "sensitivity and complementary peaks, gain and phase margins of a fixed controller "
                             "around an interval plant")
    parser.add_argument("--exact", action="store_true",
                        help="with --t-range/--margins: also give the ends as exact algebraic numbers (sympy)")
    parser.add_argument("--budget", type=_positive_int, metavar="N",
                        help="most sub-boxes the mapping test examines for a spec whose coefficients are "
                             "multilinear in its [parameters] (default 20000); when they run out the verdict is "
                             "undecided, exit 3")
    return parser


def _file_name(text: str) -> str:
    """An output file name: an empty one would be skipped or taken for the folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a file name, got {text!r}")
    return text


def _count_at_most(limit: int):
    def count(text: str) -> int:
        from ..analysis._montecarlo import count_text

        value = _nonnegative_int(text)
        if value > limit:  # refused before any work (1e99 would run for ever)
            raise argparse.ArgumentTypeError(f"{count_text(value)} members is above the limit of {count_text(limit)}")
        return value

    return count


def _sample_count(text: str) -> int:
    from ..analysis._montecarlo import MAX_SAMPLES

    return _count_at_most(MAX_SAMPLES)(text)


def _plot_sample_count(text: str) -> int:
    from ..analysis._montecarlo import MAX_RETURNED_SAMPLES

    return _count_at_most(MAX_RETURNED_SAMPLES)(text)


def _positive_int(text: str) -> int:
    value = _nonnegative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _nonnegative_int(text: str) -> int:
    """A count: ``1000``, or an integer-valued float such as ``1e6`` (``1.5`` is refused)."""
    try:
        value = int(text)
    except ValueError:
        try:
            number = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not math.isfinite(number) or not number.is_integer():
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        value = int(number)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def _load(args):
    from ..spec._spec import example_spec, load_spec

    if args.example and args.spec:
        raise _UsageError("give a SPEC file or --example NAME, not both")
    if args.example:
        try:
            return example_spec(args.example)
        except SpecError as exc:  # the library names its argument; here it is the flag
            raise SpecError("--example", exc.problem) from None
    if not args.spec:
        raise _UsageError("missing SPEC file (or --example NAME, --list-examples)")
    if not os.path.lexists(args.spec):
        from ..spec._spec import example_names, quote_path

        stem = args.spec[:-5] if args.spec.endswith(".toml") else args.spec
        if stem in example_names():
            raise SpecError(quote_path(Path(args.spec)), f"no such file; did you mean --example {stem}?")
    return load_spec(args.spec)


def _member_text(verdict) -> str:
    member = verdict.counterexample_member or {}
    if verdict.kind == "ude":
        text = f"f = {_vec(member.get('f', verdict.counterexample))}"
        return text + (f", b = {_fmt(member['b'])}" if "b" in member else "")
    if verdict.kind == "interval_plant":
        return f"plant num = {_vec(member['num'])}, den = {_vec(member['den'])}"
    if verdict.kind == "affine_polynomial":
        return ", ".join(f"{k} = {_fmt(v)}" for k, v in member["q"].items())
    return f"coefficients {_vec(verdict.counterexample)}"


def _header(spec) -> list[str]:
    kind = spec.kind
    if kind == "ude":
        d = spec.design
        extra = ""
        if not d.default_filter:
            extra += f", filter {list(d.filter_num)}/{list(d.filter_den)} in T s"
        if d.plant.b_uncertain:
            extra += f", b in [{_fmt(d.plant.b_interval[0])}, {_fmt(d.plant.b_interval[1])}], b0 = {_fmt(d.b_nominal)}"
        return [f"{spec.name}: UDE design, plant order n = {d.n}, T = {_fmt(d.T)}, k = {list(d.k)}{extra}"]
    if kind == "interval":
        time = " (discrete time: Schur stability, roots in |z| < 1)" if spec.family.domain == "discrete" else ""
        return [f"{spec.name}: interval polynomial of degree {spec.family.degree}{time}"]
    if kind == "interval_plant":
        loop = spec.loop
        return [f"{spec.name}: fixed controller around an interval plant, closed loop Nc Np + Dc Dp of degree "
                f"{loop.family().degree}"]
    time = " (discrete time: Schur stability, roots in |z| < 1)" if spec.polytope.domain == "discrete" else ""
    return [f"{spec.name}: affine polytope of degree {spec.polytope.family().degree} in "
            f"{counted(len(spec.polytope.names), 'parameter')} ({', '.join(spec.polytope.names)}){time}"]


def _table(spec, verdict, mc) -> str:
    lines = _header(spec)
    domain = family_of(spec.target).domain
    if verdict.vertices:
        if spec.kind == "ude" and verdict.method == "vertices":
            lines.append("the theorem's four polynomials Pm + Pk + T s P_pq:")
        elif spec.kind == "interval":
            lines.append("Kharitonov's four polynomials:")
        else:
            lines.append("vertex polynomials:")
        width = max(7, max(len(v.name) for v in verdict.vertices) + 1)
        lines.append(f"  {'vertex':<{width}}{'Hurwitz':<9}{'max Re(root)':>14}   polynomial")
        for v in verdict.vertices:
            lines.append(f"  {v.name:<{width}}{'yes' if v.hurwitz else 'NO':<9}{_fmt_re(v.max_real_part):>14}   "
                         f"{_poly(v.coefficients)}")
    if verdict.segments:
        lines += segment_lines(verdict.segments, lambda sg: f"{_poly(sg.start)} -- {_poly(sg.end)}", domain)
    lines.append(f"method: {verdict.method}: {verdict.reason}")
    if verdict.robustly_stable:
        what = stable_because(verdict.method, domain)
        if spec.kind in ("ude", "interval") and verdict.method == "vertices":
            what = "all four vertex polynomials are Hurwitz"
        lines.append(f"verdict: ROBUSTLY STABLE ({what})")
    else:
        if spec.kind in ("ude", "interval"):
            what = "f" if spec.kind == "ude" else "coefficients"
            example = _vec(verdict.counterexample)
            if spec.kind == "ude" and "b" in (verdict.counterexample_member or {}):
                what, example = "f, b", _member_text(verdict)
            lines.append(f"verdict: NOT ROBUSTLY STABLE; destabilizing {what} in the box: {example}")
        else:
            lines.append(f"verdict: NOT ROBUSTLY STABLE; unstable member: {_member_text(verdict)}")
        if verdict.counterexample_coefficients is not None and spec.kind != "interval":
            lines.append(f"  its characteristic polynomial: {_poly(verdict.counterexample_coefficients)}")
    if mc is not None:
        line = (f"monte carlo: {mc.samples} members tested ({counted(mc.corners, 'corner')}, seed {mc.seed}), "
                f"{mc.unstable} unstable")
        if mc.unstable_sample is not None:
            line += ", e.g. " + _vec(mc.unstable_sample)
        lines.append(line)
    return "\n".join(lines)


def _run_check(spec, args) -> int:
    from ..analysis._robust import check

    if spec.kind == "ude" and spec.design.T is None:
        raise SpecError("controller.T", "missing required key (a robustness check needs the filter time constant)")
    with warnings.catch_warnings():  # printed below as one line each
        warnings.simplefilter("ignore", KharitonovWarning)
        verdict = check(spec.target)
    target = spec.target
    for message in verdict.warnings:
        print(f"{PROG}: warning: {message}", file=sys.stderr)
    mc = run_monte_carlo(target, args) if args.samples else None
    # The figure first: if it cannot be written, stdout stays empty (exit 2, nothing half-done).
    plot_samples = _write_plot(target, args) if args.plot else None
    if args.json:
        out = verdict.to_dict()
        if mc is not None:
            out["monte_carlo"] = mc.to_dict()
        if args.plot:
            out["plot"] = {"file": args.plot, "samples": plot_samples}
        print(json.dumps(out, indent=2))
    else:
        print(_table(spec, verdict, mc))
        if args.plot:
            print(f"figure written to {args.plot} (value sets and a root cloud of {plot_samples} sampled members)")
    return EXIT_STABLE if verdict.robustly_stable else EXIT_UNSTABLE


def _check_plot_target(args) -> None:
    """Refuse a bad --plot file (one that exists, without --force) before any work is done."""
    if args.force and not (args.plot or args.write_spec):
        raise _UsageError("--force only applies together with --plot FILE or --write-spec FILE")
    if args.plot_samples is not None and not args.plot:
        raise _UsageError("--plot-samples only applies together with --plot FILE")
    if args.plot:
        from ..plotting._figure import check_plot_path  # matplotlib only when a picture is asked for

        try:
            check_plot_path(args.plot, args.force)
        except SpecError as exc:
            raise cli_spelling(exc, "--plot") from None


def _write_plot(target, args) -> int:
    """Write the figure of ``--plot``; return the number of members drawn."""
    from ..plotting._figure import check_figure, save_figure  # matplotlib only when a picture is asked for

    if args.plot_samples is not None:
        samples = args.plot_samples
    else:
        from ..analysis._montecarlo import MAX_RETURNED_SAMPLES

        # the documented --samples N (0, no Monte Carlo: the default), at most the members a picture can hold
        samples = min(args.samples or PLOT_SAMPLES, MAX_RETURNED_SAMPLES)
    fig = check_figure(target, samples, args.seed)
    try:
        save_figure(fig, args.plot, force=args.force)
    except SpecError as exc:
        raise cli_spelling(exc, "--plot") from None
    except OutputError:  # the file system refused it: exit 74, not bad input
        raise
    except OSError as exc:
        raise OutputError(args.plot, f"cannot write: {exc.strerror or exc}", exc.errno) from None
    return samples


def _check_spec_target(args) -> None:
    """Refuse a bad --write-spec file before the synthesis runs (it may take a while)."""
    from .._io import output_path_problem

    path = args.write_spec
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise SpecError("--write-spec", f"{path} is a directory, expected a file name")
    problem = output_path_problem(path)
    if problem is not None:
        raise SpecError("--write-spec", f"{path} {problem.replace('force=True', '--force')}")
    if os.path.lexists(path) and not args.force:
        raise SpecError("--write-spec", f"{path} already exists; pass --force to overwrite it")
    if not os.path.isdir(folder):
        raise SpecError("--write-spec", f"folder {folder} does not exist")


def _write_spec(spec, result, args) -> None:
    from .. import __version__
    from .._errors import OutputError
    from ..spec._spec import write_spec

    ends = ("every larger T is admissible too" if result.T is None
            else f"the admissible interval of T holding it ends at {result.T!r}")
    comment = (
        f"Designed by {PROG} {__version__} --synthesize from {spec.name} (status {result.status}).\n"
        f"k and T = T_design are certified robustly stable; {ends}."
    )
    try:  # an OutputError (the file system refused it) goes on to exit 74
        write_spec(args.write_spec, result.design, comment=comment, force=args.force)
    except OutputError:
        raise
    except SpecError as exc:
        raise cli_spelling(exc, "--write-spec") from None


def _synthesis_target(design) -> str:
    """The first line's description of what is synthesised for."""
    if kind_of(design).name == "parametric":  # a UDE loop in physical parameters
        ranges = ", ".join(f"{n} in [{lo:g}, {hi:g}]" for n, (lo, hi) in design.parameters.items())
        return f"controller order n = {design.n}, den = {design.den.to_text(6)} with {ranges}"
    return f"plant order n = {design.n}"


def _run_synthesis(spec, args) -> int:
    from ..synthesis._synthesis import synthesize

    if spec.kind == "parametric":  # the loop in physical parameters itself, or a clear refusal
        from ._cli_parametric import synthesis_model

        design = synthesis_model(spec)
        if args.write_spec:
            raise SpecError("--write-spec", "writes canonical UDE specs ([plant] a, f_lower, f_upper); a spec in "
                            "named parameters takes the designed k and T by hand")
    else:  # the kind's own name when it is not a UDE design
        design = require_analysis("--synthesize", spec.target, "synthesis")
    if args.write_spec:
        _check_spec_target(args)
    try:
        # The exact checks inside warn about a non-Hurwitz Pm (or Pm + Pk) as they go;
        # print each message once, as one line, like the plain check does.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", KharitonovWarning)
            result = synthesize(design, k_bound=args.k_bound, alpha=args.alpha, zeta=args.zeta)
        for message in dict.fromkeys(str(w.message) for w in caught if issubclass(w.category, KharitonovWarning)):
            print(f"{PROG}: warning: {message}", file=sys.stderr)
        for w in caught:  # anything else (from cvxpy, say) as it would have been shown
            if not issubclass(w.category, KharitonovWarning):
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    except SpecError as exc:
        flag = {"k_bound": "--k-bound", "alpha": "--alpha", "zeta": "--zeta"}.get(exc.field)
        if flag is None:
            raise
        raise SpecError(flag, exc.problem) from None
    written = bool(args.write_spec and result.robustly_stable)
    if written:
        _write_spec(spec, result, args)
    if args.json:
        out = result.to_dict()
        if spec.kind == "parametric":  # as the check's JSON of such a spec says it
            out["kind"] = "parametric"
            out["dependence"] = None if result.verdict is None else result.verdict.dependence
        if written:
            out["spec_file"] = args.write_spec
        print(json.dumps(out, indent=2))
        if not result.robustly_stable:
            print(f"{PROG}: {result.status}: {result.message}", file=sys.stderr)
    else:
        print(f"{spec.name}: gain synthesis, {_synthesis_target(design)}")
        print(result.report(symbolic=False))
        if written:
            print(f"spec written to {args.write_spec} (k and T = T_design = {result.T_design:.6g})")
    if args.write_spec and not result.robustly_stable:
        print(f"{PROG}: no design found, so {args.write_spec} was not written", file=sys.stderr)
    return EXIT_STABLE if result.robustly_stable else EXIT_UNSTABLE


def main(argv=None) -> int:
    """Entry point of ``kharitonov-check``; returns the exit status.

    A lost output (exit 74), a closed pipe (141) and Ctrl-C (130) end as :mod:`._exit` says.
    """
    return run_guarded(PROG, lambda: _main(argv))


def _main(argv) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.version:
            from .. import __version__

            print(f"{PROG} {__version__}")
            return EXIT_STABLE
        if args.list_examples:
            from ..spec._spec import example_names, example_text

            for name in example_names():
                first = example_text(name).splitlines()[0].lstrip("# ").strip()
                print(f"{name:<14}{first}")
            return EXIT_STABLE
        if not args.synthesize and (args.k_bound is not None or args.alpha is not None or args.zeta is not None):
            raise _UsageError("--k-bound, --alpha and --zeta need --synthesize")
        if args.write_spec and not args.synthesize:
            raise _UsageError("--write-spec writes the result of --synthesize: give --synthesize as well")
        spec = _load(args)
        if args.dask is not None and not args.samples and spec.kind != "parametric":
            raise _UsageError("--dask runs the Monte Carlo: give --samples N as well")
        if args.synthesize:
            if args.samples:
                raise _UsageError("--samples does not combine with --synthesize")
            if args.plot or args.plot_samples is not None:
                raise _UsageError("--plot does not combine with --synthesize")
            if args.force and not args.write_spec:
                raise _UsageError("--force only applies together with --plot FILE or --write-spec FILE")
            if args.t_range or args.margins or args.exact or args.worst_case:
                raise _UsageError("--synthesize does not combine with --t-range, --margins, --worst-case or --exact")
            return _run_synthesis(spec, args)
        if args.worst_case:
            if args.t_range or args.margins or args.exact:
                raise _UsageError("--worst-case does not combine with --t-range, --margins or --exact")
            if args.samples or args.plot or args.force or args.plot_samples is not None:
                raise _UsageError("--samples and --plot apply to the robustness check, not to --worst-case")
            from ._cli_worstcase import run as run_worst_case

            return run_worst_case(spec, args, PROG)
        if args.t_range or args.margins:
            if args.samples:
                raise _UsageError("--samples applies to the robustness check, not to --t-range or --margins")
            if args.plot or args.force or args.plot_samples is not None:
                raise _UsageError("--plot applies to the robustness check, not to --t-range or --margins")
            if spec.kind == "parametric":  # a spec in named parameters: its own reports
                from ._cli_parametric import run_margins as run
            else:
                from ._cli_margins import run

            return run(spec, args, PROG)
        if args.exact:
            raise _UsageError("--exact applies to --t-range and --margins")
        _check_plot_target(args)
        if spec.kind == "parametric":
            from ._cli_parametric import run_check

            return run_check(spec, args, PROG)
        return _run_check(spec, args)
    except _UsageError as exc:
        print(f"{PROG}: usage error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OutputError:  # a file that could not be written: run_guarded gives exit 74
        raise
    except (SpecError, KharitonovError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        # Last line of defence: input that passed validation but is beyond float range somewhere
        # gets one line and exit 2, not a traceback (each such case found is a bug to fix upstream).
        print(f"{PROG}: error: numbers out of floating-point range: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
