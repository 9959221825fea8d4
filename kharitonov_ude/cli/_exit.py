"""How both command lines end when their output cannot be written or the run is stopped.

* A write error on stdout (``> /dev/full``) or on an output file: one line on
  stderr and exit status :data:`EXIT_IO_ERROR` (74, ``EX_IOERR`` of
  ``sysexits.h``), never 0 or 1, which are verdicts.
* Standard output closed at start (``>&-``): the same, before any work is done
  (Python then has no ``sys.stdout`` and would drop every answer silently).
* The reader of a pipe went away (``| head -c 1``): no message, no traceback,
  exit status :data:`EXIT_BROKEN_PIPE` (141 = 128 + SIGPIPE, what a shell
  reports for a command ended by a closed pipe), as in the "Note on SIGPIPE"
  of Python's :mod:`signal` docs.
* Ctrl-C: one line ``PROG: interrupted`` and exit status
  :data:`EXIT_INTERRUPTED` (130 = 128 + SIGINT).
"""

from __future__ import annotations

import os
import sys
from typing import Callable

from .._errors import OutputError

__all__ = ["EXIT_IO_ERROR", "EXIT_BROKEN_PIPE", "EXIT_INTERRUPTED", "run_guarded"]

EXIT_IO_ERROR = 74
EXIT_BROKEN_PIPE = 141
EXIT_INTERRUPTED = 130


def _say(prog: str, text: str) -> None:
    # stderr itself may be closed or full: then there is nobody to tell.
    if sys.stderr is None:
        return
    try:
        print(f"{prog}: {text}", file=sys.stderr)
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _silence_stdout() -> None:
    """Point stdout at the null device, so that the interpreter's own flush at exit
    neither fails again nor prints "Exception ignored ..." (Python's signal docs)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a capture object in tests: nothing to do
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    except OSError:
        pass


def write_error_line(exc: OSError) -> str:
    """The one line of a failed write: the file and the system's reason."""
    if isinstance(exc, OutputError):
        return f"error: {exc}"
    reason = exc.strerror or str(exc) or type(exc).__name__
    if getattr(exc, "filename", None):
        return f"error: cannot write {exc.filename}: {reason}"
    return f"error: cannot write the output: {reason}"


def run_guarded(prog: str, body: Callable[[], int], needs_stdout: bool = True) -> int:
    """Run ``body()`` (the command) and return its exit status, or the status of a lost
    output or an interruption (module docstring).  The output is flushed here, so a
    failed write is seen here and not at interpreter exit."""
    if sys.stderr is None:  # started with stderr closed: print(file=None) would write to stdout
        sys.stderr = open(os.devnull, "w")
    if needs_stdout and sys.stdout is None:
        _say(prog, "error: cannot write the output: standard output is closed")
        return EXIT_IO_ERROR
    try:
        status = body()
        if sys.stdout is not None:
            sys.stdout.flush()
        return status
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt:
        _say(prog, "interrupted")
        return EXIT_INTERRUPTED
    except OSError as exc:  # an output file (OutputError) or stdout itself
        _silence_stdout()
        _say(prog, write_error_line(exc))
        return EXIT_IO_ERROR
