"""Exception and warning types.

Every error raised on purpose by the package derives from :class:`KharitonovError`
and from the built-in exception it refines, so callers may catch either.
"""

from __future__ import annotations

__all__ = ["KharitonovError", "SpecError", "SpecTypeError", "OutputError", "KharitonovWarning"]


class KharitonovError(Exception):
    """Base class of all errors raised on purpose by ``kharitonov_ude``."""


class SpecError(KharitonovError, ValueError):
    """Invalid input: a spec file, a coefficient list, a gain or a filter constant.

    Parameters
    ----------
    field : str
        Dotted name of the offending field (``"plant.f_upper"``, ``"T"``, ...).
    problem : str
        What is wrong with it, including the value seen and what was expected.
    """

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}" if field else problem)


class SpecTypeError(SpecError, TypeError):
    """The wrong kind of object for an argument (a :class:`Spec` where a
    :class:`UDEDesign` is expected, a file name where a design is expected, ...).

    A :class:`TypeError`, and also a :class:`SpecError` so that code catching
    the package's input errors sees it too.  The message names the argument,
    what was expected and, where it is clear, what was probably meant
    (``"design: expected a UDEDesign, got a Spec; did you mean spec.design?"``).
    """


class OutputError(KharitonovError, OSError):
    """An output file could not be written (disk full, permission denied, ...).

    Also an :class:`OSError`, with ``filename`` the path and ``errno`` the
    system's error number when there is one; ``str(error)`` is ``"{path}: {problem}"``.
    """

    def __init__(self, path: str, problem: str, errno: int | None = None) -> None:
        super().__init__(errno, problem)
        self.filename = path
        self.field = path
        self.problem = problem

    def __str__(self) -> str:
        return f"{self.field}: {self.problem}"


class KharitonovWarning(UserWarning):
    """A design that can be analysed but is probably not what was meant
    (for example a reference model that is not Hurwitz)."""
