"""``kharitonov-paper OUTDIR``: reproduce the paper's section 4 (figures 2-8 and metrics.json).

Exit status: 0 written, 2 bad usage (one line on stderr), 74 a file (or stdout) could not be
written (one line; it was 1 before), 130 interrupted (Ctrl-C), 141 stdout was a pipe closed early.
Only the fixed names ``fig2.png`` .. ``fig8.png`` and ``metrics.json`` are written, each
to a temporary file in OUTDIR first and then moved into place (:mod:`._io`); existing
files are not overwritten without ``--force``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys

from .._errors import KharitonovError, OutputError
from .._io import atomic_write_bytes
from ._exit import EXIT_IO_ERROR, run_guarded

EXIT_OK, EXIT_USAGE = 0, 2
#: A file could not be written: EX_IOERR, as ``kharitonov-check`` (was 1, which reads as a failed check).
EXIT_WRITE_FAILED = EXIT_IO_ERROR
PROG = "kharitonov-paper"


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise _UsageError(message)


def _dpi(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 20 <= value <= 600:
        raise argparse.ArgumentTypeError(f"expected a resolution between 20 and 600, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Simulate the paper's examples (section 4) and write fig2.png .. fig8.png and metrics.json to OUTDIR.",
        epilog="Exit status: 0 written, 2 bad usage, 74 a file could not be written, 130 interrupted.",
    )
    parser.add_argument("outdir", metavar="OUTDIR", help="output directory (created if missing)")
    parser.add_argument("--no-figures", action="store_true", help="write metrics.json only (no matplotlib)")
    parser.add_argument("--dpi", type=_dpi, default=120, help="resolution of the PNG files (default 120)")
    parser.add_argument("--quiet", action="store_true", help="do not list the files written")
    parser.add_argument("--force", action="store_true", help="overwrite existing files in OUTDIR")
    return parser


def _prepare(outdir: str) -> str:
    if not outdir.strip():
        raise _UsageError("OUTDIR must not be empty")
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        raise _UsageError(f"OUTDIR {outdir!r} exists and is not a directory")
    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as exc:
        raise _UsageError(f"cannot create OUTDIR {outdir!r}: {exc.strerror or exc}") from None
    return os.path.realpath(outdir)


def _target(root: str, name: str) -> str:
    # Fixed names only, and never through a path that leaves OUTDIR.
    path = os.path.join(root, name)
    if os.path.dirname(os.path.abspath(path)) != root or os.path.basename(name) != name:
        raise _UsageError(f"refusing to write {name!r} outside OUTDIR")
    return path


def _write_atomic(root: str, name: str, data: bytes, force: bool) -> str:
    path = _target(root, name)
    atomic_write_bytes(path, data, force=force)  # readers see the old file or the new one
    return path


def _refuse_overwrite(root: str, names) -> None:
    # Checked before the (slow) simulations so that nothing is half-done; the writes
    # themselves refuse again if a file appears meanwhile.
    for name in names:
        path = _target(root, name)
        if os.path.exists(path):
            raise _UsageError(f"{path} exists; not overwritten without --force")


def _png(fig, dpi: int) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def main(argv=None) -> int:
    """Entry point of ``kharitonov-paper``; returns the exit status.

    A file or stdout that cannot be written (exit 74), a closed pipe (141) and Ctrl-C (130)
    end as :mod:`._exit` says.
    """
    return run_guarded(PROG, lambda: _main(argv), needs_stdout=False)


def _main(argv) -> int:
    try:
        args = build_parser().parse_args(argv)
        if not args.quiet and sys.stdout is None:  # the list of files would be lost: say so before the work
            print(f"{PROG}: error: cannot write the output: standard output is closed (give --quiet)",
                  file=sys.stderr)
            return EXIT_WRITE_FAILED
        root = _prepare(args.outdir)
        from ..simulation._paper import PAPER_FIGURES, paper_metrics, run_paper_scenarios

        figures = [] if args.no_figures else sorted(PAPER_FIGURES)
        if not args.force:
            _refuse_overwrite(root, [f"fig{number}.png" for number in figures] + ["metrics.json"])
        results = run_paper_scenarios()
        written = []
        if figures:
            from ..simulation._paper import paper_figure

            for number in figures:
                png = _png(paper_figure(number, results), args.dpi)
                written.append(_write_atomic(root, f"fig{number}.png", png, args.force))
        text = json.dumps(paper_metrics(results), indent=2) + "\n"
        written.append(_write_atomic(root, "metrics.json", text.encode("utf-8"), args.force))
        if not args.quiet:
            for path in written:
                print(path)
        return EXIT_OK
    except _UsageError as exc:
        print(f"{PROG}: usage error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OutputError:  # run_guarded: one line, exit 74
        raise
    except KharitonovError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
