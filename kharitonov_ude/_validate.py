"""One validator for all input, with the exact error text users see.

Values (numbers, coefficient lists, counts) that are wrong raise
:class:`SpecError` naming the field; an object of the wrong kind where a model
object is expected (a :class:`Spec` or a file name where a :class:`UDEDesign`
is expected) raises :class:`SpecTypeError`, with what was probably meant.
Messages never name a command-line flag: the CLI adds its own.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Set
from numbers import Integral, Real

import numpy as np

from ._errors import SpecError, SpecTypeError

#: Largest plant order n (Pc has degree n + 1) and interval-polynomial degree accepted.
#: The exact fallback of the Routh test works on rationals whose size grows with the
#: degree; above this limit a verdict could take minutes instead of milliseconds.
MAX_ORDER = 30

#: Longest text of a value quoted in an error message (messages stay one short line).
_QUOTE_LIMIT = 40


def real_number(field: str, value) -> float:
    """A finite real number (bool is refused: ``true`` is not 1 in a spec)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise SpecError(field, f"expected a number, got {describe(value)}")
    try:
        number = float(value)
    except OverflowError:  # a huge int or Fraction: TOML integers are unbounded
        raise SpecError(
            field, f"expected a number of magnitude below 1.8e308 (the float range), got {describe(value)}"
        ) from None
    if not math.isfinite(number):
        raise SpecError(field, f"expected a finite number, got {number!r}")
    return number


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
        raise SpecError(field, f"expected a list of {_count(length, 'number')}{hint}, got {count}")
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


def quote(text: str) -> str:
    """A key or table name as it may appear in a one-line message."""
    if text.isidentifier() and len(text) <= _QUOTE_LIMIT:
        return text
    return _shorten(repr(text))


def describe(value) -> str:
    """A short one-line description of a value that was not what was expected."""
    if value is None:
        return "None"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {_shorten(repr(value))}"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, (list, tuple)):
        return f"a list of {_count(len(value), 'item')}"
    if isinstance(value, int):
        text = str(value)
        if len(text) > _QUOTE_LIMIT:
            return f"an integer of {len(text.lstrip('-'))} digits ({text[:6]}...)"
        return f"the integer {text}"
    if isinstance(value, float):
        return f"the number {value!r}"
    return f"{type(value).__name__} {_shorten(repr(value))}"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _shorten(text: str) -> str:
    return text if len(text) <= _QUOTE_LIMIT else text[: _QUOTE_LIMIT - 3] + "..."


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

    The values are returned as given (a ``Fraction`` stays exact); a bool, a
    string, a nested list or a non-finite number is refused.  With ``exact``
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


# ----------------------------------------------------------------------------
# model objects
# ----------------------------------------------------------------------------


def _an(name: str) -> str:
    return f"an {name}" if name[0] in "AEIO" else f"a {name}"  # "a UDEDesign"


def _kind(value) -> str:
    if value is None or isinstance(value, (bool, str, bytes, Real, list, tuple, Mapping)):
        return "None" if value is None else describe(value)
    return _an(type(value).__name__)


def _hint(value, wanted: str) -> str:
    """What was probably meant when ``value`` was passed where a ``wanted`` is expected."""
    from .families._interval import IntervalPolynomial
    from .families._model import UDEDesign
    from .spec._spec import Spec, example_names

    checker = {"design": "check_design", "family": "check_interval_polynomial", "loop": "check", "polytope": "check"}
    if isinstance(value, Spec) and value.kind == "parametric":  # the model in named parameters
        if wanted in ("design", "design or family"):
            return "; did you mean spec.parametric (a model in named parameters: check, synthesize)?"
        return "; this spec holds a model in named parameters (spec.parametric): use check"
    if isinstance(value, Spec):
        held = {"ude": "design", "interval": "family", "interval_plant": "loop", "affine_polynomial": "polytope"}[
            value.kind]
        if wanted in (held, "design or family"):
            return f"; did you mean spec.{held}?"
        what = {"design": "a UDE design", "family": "an interval polynomial", "loop": "an interval-plant loop",
                "polytope": "an affine polytope"}[held]
        return f"; this spec holds {what} (spec.{held}): use {checker[held]}"
    if isinstance(value, (str, os.PathLike)):
        name = os.fspath(value)
        attribute = "" if wanted == "design or family" else f".{wanted}"
        if isinstance(name, str) and name in example_names():
            return f"; did you mean example({name!r})?"
        return f"; did you mean load_spec({_shorten(repr(name))}){attribute}?"
    if wanted == "design" and isinstance(value, IntervalPolynomial):
        return "; an interval polynomial is checked with check_interval_polynomial"
    if wanted == "family" and isinstance(value, (list, tuple)):
        return "; build one with IntervalPolynomial(lower, upper)"
    if wanted == "family" and isinstance(value, UDEDesign):
        return "; a UDE design is checked with check_design (design.q_family() is its interval polynomial Q)"
    return ""


def ude_design(field: str, value):
    """``value`` if it is a :class:`UDEDesign`, else :class:`SpecTypeError` saying what was meant."""
    from .families._model import UDEDesign

    if isinstance(value, UDEDesign):
        return value
    raise SpecTypeError(field, f"expected a UDEDesign, got {_kind(value)}{_hint(value, 'design')}")


def ude_loop(field: str, value):
    """``value`` if it is a UDE loop: a :class:`UDEDesign` or a :class:`ParametricUDEDesign`
    (a plant in physical parameters), else :class:`SpecTypeError`."""
    from .families._model import UDEDesign
    from .families._parametric_models import ParametricUDEDesign

    if isinstance(value, (UDEDesign, ParametricUDEDesign)):
        return value
    raise SpecTypeError(field, f"expected a UDEDesign or a ParametricUDEDesign (a UDE loop), got "
                        f"{_kind(value)}{_hint(value, 'design')}")


def interval_polynomial(field: str, value):
    """``value`` if it is an :class:`IntervalPolynomial`, else :class:`SpecTypeError`."""
    from .families._interval import IntervalPolynomial

    if isinstance(value, IntervalPolynomial):
        return value
    raise SpecTypeError(field, f"expected an IntervalPolynomial, got {_kind(value)}{_hint(value, 'family')}")


def design_or_family(field: str, value):
    """``value`` if it is a model with a family (a :class:`UDEDesign`, an :class:`IntervalPolynomial`,
    an :class:`IntervalPlantLoop`, an :class:`AffinePolynomial`, a model in named parameters) or a
    :class:`PolynomialFamily` or :class:`ParametricFamily`."""
    from .families._affine import AffinePolynomial
    from .families._family import PolynomialFamily
    from .families._interval import IntervalPolynomial
    from .families._loop import IntervalPlantLoop
    from .families._model import UDEDesign

    from .families._parametric_family import ParametricFamily
    from .families._parametric_models import is_parametric_model

    if isinstance(value, (UDEDesign, IntervalPolynomial, IntervalPlantLoop, AffinePolynomial, PolynomialFamily,
                          ParametricFamily)) or is_parametric_model(value):
        return value
    raise SpecTypeError(
        field, f"expected a UDEDesign, an IntervalPolynomial, an IntervalPlantLoop, an AffinePolynomial or a model "
        "in named parameters, got "
        f"{_kind(value)}{_hint(value, 'design or family')}"
    )
