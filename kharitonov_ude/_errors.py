"""Exception and warning types.

Every error raised on purpose by the package derives from :class:`KharitonovError`
and from the built-in exception it refines, so callers may catch either.
"""

from __future__ import annotations

from collections.abc import Mapping
from decimal import Decimal

__all__ = ["KharitonovError", "SpecError", "SpecTypeError", "OutputError", "KharitonovWarning"]


class KharitonovError(Exception):
    """Base class of all errors raised on purpose by ``kharitonov_ude``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> try:
    ...     ku.example("no-such-example")
    ... except ku.KharitonovError as exc:
    ...     print(type(exc).__name__, "|", exc)
    SpecError | name: unknown example 'no-such-example'; expected one of bck-6.1, first-order, servo
    """


class SpecError(KharitonovError, ValueError):
    """Invalid input: a spec file, a coefficient list, a gain or a filter constant.

    Parameters
    ----------
    field : str
        Dotted name of the offending field (``"plant.f_upper"``, ``"T"``, ...).
    problem : str
        What is wrong with it, including the value seen and what was expected.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> try:
    ...     ku.IntervalPolynomial(lower=[1.0, 2.0], upper=[0.5, 3.0])
    ... except ku.SpecError as exc:
    ...     print(exc.field, "|", exc.problem, "|", isinstance(exc, ValueError))
    lower[0] | lower bound 1.0 exceeds upper bound 0.5 | True
    >>> str(ku.SpecError("controller.T", "expected a number"))
    'controller.T: expected a number'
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

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> try:
    ...     ku.check_design("servo.toml")          # a file name where a design is expected
    ... except TypeError as exc:
    ...     print(type(exc).__name__, isinstance(exc, ku.SpecError))
    SpecTypeError True
    """


class OutputError(KharitonovError, OSError):
    """An output file could not be written (disk full, permission denied, ...).

    Also an :class:`OSError`, with ``filename`` the path and ``errno`` the
    system's error number when there is one; ``str(error)`` is ``"{path}: {problem}"``.
    Raised by the package's file writers (``kharitonov-paper``, ``--plot``).

    Examples
    --------
    >>> import errno
    >>> import kharitonov_ude as ku
    >>> error = ku.OutputError("out/fig2.png", "cannot write: No space left on device", errno.ENOSPC)
    >>> str(error), error.filename, isinstance(error, OSError), error.errno == errno.ENOSPC
    ('out/fig2.png: cannot write: No space left on device', 'out/fig2.png', True, True)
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
    (for example a reference model that is not Hurwitz).

    Examples
    --------
    >>> import warnings
    >>> import kharitonov_ude as ku
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     verdict = ku.check_design(ku.example("servo").with_k([-50.0, 0.0]))   # Pm + Pk = s^2 + 10 s - 25
    >>> [w.category.__name__ for w in caught], verdict.robustly_stable
    (['KharitonovWarning'], False)
    >>> verdict.warnings[0].split(":")[0]
    'controller.k'
    """


# ----------------------------------------------------------------------------
# how a message shows a value (shared by every layer: this module is the bottom one)
# ----------------------------------------------------------------------------

#: The longest text a one-line message quotes whole.
_QUOTE_LIMIT = 40


def quote(text: str) -> str:
    """A key or table name as it may appear in a one-line message."""
    if text.isidentifier() and len(text) <= _QUOTE_LIMIT:
        return text
    return shorten(repr(text))


def describe(value) -> str:
    """A short one-line description of a value that was not what was expected."""
    if value is None:
        return "None"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {shorten(repr(value))}"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, (list, tuple)):
        return f"a list of {counted_noun(len(value), 'item')}"
    if isinstance(value, int):
        text = str(value)
        if len(text) > _QUOTE_LIMIT:
            return f"an integer of {len(text.lstrip('-'))} digits ({text[:6]}...)"
        return f"the integer {text}"
    if isinstance(value, float):
        return f"the number {value!r}"
    if isinstance(value, Decimal):
        return f"the number {shorten(str(value))}"
    return f"{type(value).__name__} {shorten(repr(value))}"


def counted_noun(n: int, noun: str) -> str:
    """``"1 item"``, ``"3 items"``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def shorten(text: str) -> str:
    """``text`` cut to the length a one-line message quotes."""
    return text if len(text) <= _QUOTE_LIMIT else text[: _QUOTE_LIMIT - 3] + "..."
