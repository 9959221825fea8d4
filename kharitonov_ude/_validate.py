"""One validator for all input, with the exact error text users see.

Values (numbers, coefficient lists, counts) that are wrong raise
:class:`SpecError` naming the field.  The readers of a model argument (an
object of the wrong kind where a :class:`UDEDesign` is expected raises
:class:`SpecTypeError`, with what was probably meant) ask the registry of
kinds, so they sit with it: :mod:`kharitonov_ude.families._kinds`.
Messages never name a command-line flag: the CLI adds its own.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Set
from decimal import Decimal
from fractions import Fraction
from numbers import Integral, Rational, Real

import numpy as np

from ._errors import SpecError, counted_noun, describe, quote  # noqa: F401 (quote, describe: re-exported)
from .exact._poly import to_fraction

#: Largest plant order n (Pc has degree n + 1) and interval-polynomial degree accepted.
#: The exact fallback of the Routh test works on rationals whose size grows with the
#: degree; above this limit a verdict could take minutes instead of milliseconds.
MAX_ORDER = 30



class ExactFloat(float):
    """A float that remembers the exact rational it was given as.

    A decimal written in a spec (``0.1``), a :class:`~decimal.Decimal`, a
    :class:`~fractions.Fraction` or a decimal string that no binary float
    holds exactly becomes one: its float value (what numpy and every batched
    numeric path see) is the nearest binary float, and :class:`Fraction` of it
    (what the exact paths use) is the number as given.  Arithmetic on it gives
    plain floats; equality is float equality.

    Examples
    --------
    >>> from fractions import Fraction
    >>> x = ExactFloat(Fraction(1, 10))
    >>> x, Fraction(x), Fraction(0.1) == Fraction(1, 10)
    (0.1, Fraction(1, 10), False)
    """

    __slots__ = ("_ratio",)

    def __new__(cls, value: Fraction):
        self = super().__new__(cls, float(value))
        self._ratio = (value.numerator, value.denominator)
        return self

    def as_integer_ratio(self) -> tuple[int, int]:
        # Fraction(x) and Fraction.from_float(x) read this: the exact value, not the binary one.
        return self._ratio

    @property
    def exact(self) -> Fraction:
        """The exact value as a Fraction."""
        return Fraction(*self._ratio)

    def __neg__(self):
        return ExactFloat(-self.exact)

    def __pos__(self):
        return self

    def __abs__(self):
        return self if self >= 0 else -self

    def __reduce__(self):
        return (ExactFloat, (self.exact,))


def exact_number(field: str, value) -> Fraction:
    """A finite real number as the exact rational it is: the one number-to-Fraction conversion.

    An int or Fraction is itself, a float the binary value it is (an
    :class:`ExactFloat` the value it was given as), a :class:`~decimal.Decimal`
    or a decimal string (``"0.1"``, ``"-2.5e-3"``) the decimal it spells.  A
    bool, a string that is not a decimal, nan and inf are refused naming ``field``.

    Examples
    --------
    >>> from decimal import Decimal
    >>> exact_number("k", "0.1"), exact_number("k", Decimal("0.1")), exact_number("k", 3)
    (Fraction(1, 10), Fraction(1, 10), Fraction(3, 1))
    >>> exact_number("k", 0.1)       # a float is the binary number it is
    Fraction(3602879701896397, 36028797018963968)
    >>> exact_number("k", "1/0")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: k: expected a number, got the string '1/0'
    """
    return to_fraction(value, field)  # the kernel's conversion (an ExactFloat through as_integer_ratio)


def exact_float(value: Fraction) -> float:
    """``value`` as a float that keeps it exactly: a plain float when one holds it, else an :class:`ExactFloat`.

    Raises OverflowError beyond the float range.

    Examples
    --------
    >>> from fractions import Fraction
    >>> type(exact_float(Fraction(1, 4))).__name__, type(exact_float(Fraction(1, 10))).__name__
    ('float', 'ExactFloat')
    """
    x = float(value)
    if x.as_integer_ratio() == (value.numerator, value.denominator):
        return x
    return ExactFloat(value)


def real_number(field: str, value) -> float:
    """A finite real number (bool is refused: ``true`` is not 1 in a spec).

    A float is returned as it is; an int, Fraction, Decimal or decimal string as
    a float that keeps its exact value (:func:`exact_float`).

    Examples
    --------
    >>> from fractions import Fraction
    >>> x = real_number("T", "0.1")
    >>> x, Fraction(x), Fraction(real_number("T", 0.1)) == Fraction(1, 10)
    (0.1, Fraction(1, 10), False)
    """
    if isinstance(value, float) and type(value) in (float, ExactFloat):
        if not math.isfinite(value):
            raise SpecError(field, f"expected a finite number, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (Real, Decimal, str)):
        raise SpecError(field, f"expected a number, got {describe(value)}")
    if isinstance(value, Real) and not isinstance(value, Rational):  # numpy floats and the like
        return real_number(field, float(value))
    exact = exact_number(field, value)
    try:
        return exact_float(exact)
    except OverflowError:  # a huge int or Fraction: TOML integers are unbounded
        raise SpecError(
            field, f"expected a number of magnitude below 1.8e308 (the float range), got {describe(value)}"
        ) from None


def real_vector(field: str, values, length: int | None = None, length_hint: str = "") -> tuple[float, ...]:
    """A tuple of finite reals, optionally of a given length."""
    # Mappings and sets have a length too, but no order of coefficients.
    if isinstance(values, (str, bytes, Mapping, Set)) or not hasattr(values, "__len__"):
        raise SpecError(field, f"expected a list of numbers, got {describe(values)}")
    try:
        count = len(values)
    except TypeError:  # e.g. a 0-d numpy array
        raise SpecError(field, f"expected a list of numbers, got {describe(values)}") from None
    numbers = tuple(real_number(f"{field}[{i}]", v) for i, v in enumerate(values))
    if length is not None and count != length:
        hint = f" ({length_hint})" if length_hint else ""
        raise SpecError(field, f"expected a list of {counted_noun(length, 'number')}{hint}, got {count}")
    return numbers


def finite_coefficients(field: str, what: str, coeffs) -> tuple[float, ...]:
    """Refuse a computed polynomial whose coefficients overflowed the float range."""
    coeffs = tuple(coeffs)
    for i, c in enumerate(coeffs):
        if not math.isfinite(c):
            raise SpecError(
                field,
                f"{what} has a coefficient of s^{i} beyond the float range (|c| > 1.8e308); "
                "rescale the time unit or the coefficients",
            )
    return coeffs


# ----------------------------------------------------------------------------
# counts, coefficient lists and arrays
# ----------------------------------------------------------------------------


def whole_number(field: str, value, minimum: int = 0) -> int:
    """A whole number ``>= minimum`` (an int or numpy integer; bool and 2.0 are refused)."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise SpecError(field, f"expected a whole number >= {minimum}, got {describe(value)}")
    if value < minimum:
        raise SpecError(field, f"expected a whole number >= {minimum}, got {int(value)}")
    return int(value)


def _sequence(field: str, values, what: str):
    if isinstance(values, (str, bytes, Mapping, Set)) or not hasattr(values, "__len__"):
        raise SpecError(field, f"expected {what}, got {describe(values)}")
    try:
        return list(values)
    except TypeError:  # a 0-d numpy array has __len__ but no length
        raise SpecError(field, f"expected {what}, got {describe(values)}") from None


def _symbolic(value) -> bool:
    return hasattr(value, "free_symbols") and not isinstance(value, Real)


def coefficients(field: str, values, exact: bool = False, symbolic: bool = False) -> list:
    """A non-empty list of finite real coefficients (lowest power first).

    The values are returned as given (a ``Fraction`` stays exact; a
    ``Decimal`` or decimal string becomes its exact value, see
    :func:`real_number`); a bool, another string, a nested list or a non-finite
    number is refused.  With ``exact``
    integers and fractions of any size are accepted (else every value must
    fit a float); with ``symbolic`` a sympy expression is accepted too.
    """
    items = _sequence(field, values, "a list of coefficients (lowest power first)")
    if not items:
        raise SpecError(field, "expected at least one coefficient, got an empty list")
    for i, v in enumerate(items):
        if isinstance(v, np.ndarray) and v.ndim == 0:
            v = items[i] = v[()]
        if symbolic and _symbolic(v):
            continue
        if isinstance(v, (Decimal, str)):  # a decimal: its exact value, as a Fraction or an ExactFloat
            items[i] = exact_number(f"{field}[{i}]", v) if exact else real_number(f"{field}[{i}]", v)
            continue
        if exact and isinstance(v, Real) and not isinstance(v, bool) and not isinstance(v, (float, np.floating)):
            continue  # int, Fraction, numpy integer: exact, any size
        real_number(f"{field}[{i}]", v)
    return items


def real_matrix(field: str, values, columns: int | None = None, hint: str = "", finite: bool = True) -> np.ndarray:
    """A 2-D float array of finite numbers, ``(N, columns)`` when ``columns`` is given
    (with ``finite=False`` nan and inf pass)."""
    if isinstance(values, (str, bytes, Mapping, Set)) or not hasattr(values, "__len__"):
        raise SpecError(field, f"expected a 2-D array of numbers, got {describe(values)}")
    raw = np.asarray(values, dtype=object) if not isinstance(values, np.ndarray) else values
    if raw.dtype.kind in "USb" or (raw.dtype == object and any(isinstance(v, (str, bytes, bool)) for v in raw.flat)):
        raise SpecError(field, "expected an array of numbers, got strings or booleans")
    if raw.dtype == object and any(v is None for v in raw.flat):  # numpy would read None as nan
        raise SpecError(field, "expected an array of numbers, got None")
    try:
        array = np.asarray(values, dtype=float)
    except OverflowError:  # an int such as 10**400
        raise SpecError(field, "a number is beyond the float range (|x| > 1.8e308)") from None
    except (TypeError, ValueError):
        raise SpecError(field, "expected a 2-D array of numbers (rows of equal length)") from None
    if array.ndim != 2 or (columns is not None and array.shape[1] != columns):
        want = "(N, m+1)" if columns is None else f"(N, {columns})"
        hint = f" ({hint})" if hint else ""
        raise SpecError(field, f"expected an array of shape {want}{hint}, got shape {array.shape}")
    bad = np.argwhere(~np.isfinite(array)) if finite else ()
    if len(bad):
        i, j = (int(x) for x in bad[0])
        raise SpecError(f"{field}[{i}, {j}]", f"expected a finite number, got {float(array[i, j])!r}")
    return array
