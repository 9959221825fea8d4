"""Spec files (TOML): parsing and validation, and the built-in examples.

A spec is data, never code: values are read with :mod:`tomllib` and checked
field by field; nothing in a file is evaluated.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from decimal import Decimal, localcontext
from fractions import Fraction
from importlib import resources
from pathlib import Path

import os

from .._errors import SpecError, SpecTypeError
from .._io import example_names
from ..families._affine import AffinePolynomial
from ..families._interval import IntervalPolynomial
from ..families._kinds import design_or_family, kind_of
from ..families._loop import IntervalPlantLoop
from ..families._model import IntervalPlant, UDEDesign
from .._validate import ExactFloat, describe, exact_float, quote

__all__ = ["Spec", "parse_spec", "load_spec", "example", "example_names", "example_spec", "spec_text", "write_spec"]

_UDE_TABLES = {
    "plant": {"a": True, "f_lower": True, "f_upper": True, "b": False, "den": False, "num": False},
    "reference": {"am": True, "bm": False, "pm": False},
    "controller": {"k": False, "T": False, "filter_num": False, "filter_den": False, "b_nominal": False,
                   "a": False},
}
_INTERVAL_TABLES = {"interval_polynomial": {"lower": True, "upper": True, "domain": False}}
_LOOP_TABLES = {
    "interval_plant": {"num_lower": True, "num_upper": True, "den_lower": True, "den_upper": True, "num": False,
                       "den": False},
    "fixed_controller": {"num": True, "den": True},
}
_AFFINE_TABLES = {"affine_polynomial": {"constant": True, "parameters": False, "domain": False}}
_POLYNOMIAL_TABLES = {"polynomial": {"p": True}}
#: ``[parameters]`` holds ``NAME = [lo, hi]`` for any names; it goes with any kind that takes expressions.
_PARAMETER_TABLES = {"parameters": {}}
#: The kinds of spec, each a group of tables that belong together.
_KINDS = {"ude": _UDE_TABLES, "interval": _INTERVAL_TABLES, "interval_plant": _LOOP_TABLES,
          "affine_polynomial": _AFFINE_TABLES, "polynomial": _POLYNOMIAL_TABLES}
#: Keys that replace others: with ``(table, key)`` present, the listed keys are neither required nor allowed.
_ALTERNATIVES = {
    ("plant", "den"): ("a", "f_lower", "f_upper", "b"),
    ("reference", "pm"): ("am",),
    ("interval_plant", "num"): ("num_lower", "num_upper", "den_lower", "den_upper"),
    ("interval_plant", "den"): ("num_lower", "num_upper", "den_lower", "den_upper"),
}
_ALTERNATIVE_TEXT = {
    ("plant", "den"): "[plant] holds either den (and num), the plant in named parameters, or a, f_lower, f_upper "
                      "and b, the canonical box, not both",
    ("reference", "pm"): "[reference] takes either pm (the polynomial) or am (its coefficients), not both",
    ("interval_plant", "num"): "[interval_plant] takes either num and den (polynomials in named parameters) or "
                               "num_lower, num_upper, den_lower and den_upper, not both",
}
_ALTERNATIVE_TEXT[("interval_plant", "den")] = _ALTERNATIVE_TEXT[("interval_plant", "num")]


@dataclass(frozen=True)
class Spec:
    """A parsed spec: a UDE design, an interval polynomial, an interval-plant loop or an affine polytope.

    Attributes
    ----------
    name : str
        The file name or the example's name.
    design : UDEDesign or None
    family : IntervalPolynomial or None
    loop : IntervalPlantLoop or None
    polytope : AffinePolynomial or None
    parametric : ParametricUDEDesign, ParametricPlantLoop or UncertainPolynomial, or None
        A model in named parameters (``[parameters]`` and polynomial expressions).
        Exactly one of them is set.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> spec = ku.parse_spec("[interval_polynomial]\\nlower = [1.0, 2.0, 1.0]\\nupper = [2.0, 3.0, 1.0]\\n", "mine")
    >>> spec.name, spec.kind, spec.design
    ('mine', 'interval', None)
    >>> spec.family
    IntervalPolynomial(lower=(1.0, 2.0, 1.0), upper=(2.0, 3.0, 1.0))
    """

    name: str
    design: UDEDesign | None = None
    family: IntervalPolynomial | None = None
    loop: IntervalPlantLoop | None = None
    polytope: AffinePolynomial | None = None
    parametric: object = None
    #: Says "a spec" to the model readers (families._kinds), whose hints name the model it holds
    #: (``spec.design``) without importing this layer above theirs.
    is_spec = True

    @property
    def kind(self) -> str:
        """``"ude"``, ``"interval"``, ``"interval_plant"``, ``"affine_polynomial"`` or ``"parametric"``: the
        registered name of the kind of model it holds."""
        return kind_of(self.target).name

    @property
    def target(self):
        """The model the spec holds (whichever of ``design``, ``family``, ``loop``, ``polytope``, ``parametric`` is set)."""
        for t in (self.design, self.family, self.loop, self.polytope, self.parametric):
            if t is not None:
                return t
        raise AssertionError("empty spec")  # pragma: no cover


def _check_keys(data: dict) -> None:
    allowed = _UDE_TABLES | _INTERVAL_TABLES | _LOOP_TABLES | _AFFINE_TABLES | _POLYNOMIAL_TABLES | _PARAMETER_TABLES
    tables = ", ".join(f"[{t}]" for t in sorted(allowed))
    for table, content in data.items():
        if table not in allowed:
            if isinstance(content, dict):
                raise SpecError(quote(table), f"unknown table [{quote(table)}]; expected one of {tables}")
            raise SpecError(quote(table), f"unknown top-level key; a spec holds only the tables {tables}")
        if not isinstance(content, dict):
            raise SpecError(table, f"expected a table [{table}], got {describe(content)}")
        if table in _PARAMETER_TABLES:  # any names: checked with their ranges
            continue
        for key, value in content.items():
            if key not in allowed[table]:
                what = "unknown table" if isinstance(value, dict) else "unknown key"
                raise SpecError(f"{table}.{quote(key)}", f"{what}; [{table}] takes {', '.join(allowed[table])}")
        replaced: set[str] = set()
        for (t, key), others in _ALTERNATIVES.items():
            if t == table and key in content:
                clash = next((k for k in others if k in content), None)
                if clash is not None:
                    raise SpecError(f"{table}.{clash}", _ALTERNATIVE_TEXT[(t, key)])
                replaced |= set(others)
        for key, required in allowed[table].items():
            if required and key not in content and key not in replaced:
                raise SpecError(f"{table}.{key}", "missing required key")


def _kind_of(data: dict) -> str | None:
    kinds = [k for k, tables in _KINDS.items() if any(t in data for t in tables)]
    if set(kinds) == {"ude", "interval"}:
        raise SpecError(next(t for t in data if t in _UDE_TABLES),
                        "a spec holds either [interval_polynomial] or a UDE design ([plant], [reference]), not both")
    if len(kinds) > 1:
        first, second = (next(t for t in data if t in _KINDS[k]) for k in kinds[:2])
        raise SpecError(second, f"a spec holds one model: [{first}] and [{second}] belong to different kinds "
                        "(a UDE design, [interval_polynomial], [interval_plant] with [fixed_controller], "
                        "[affine_polynomial], or [polynomial])")
    return kinds[0] if kinds else None


def _sub(table: str, exc: SpecError) -> SpecError:
    field = exc.field if exc.field.startswith(table) else f"{table}.{exc.field}"
    return SpecError(field, exc.problem)


def _domain(field: str, table: dict) -> str:
    domain = table.get("domain", "continuous")
    if domain not in ("continuous", "discrete"):
        raise SpecError(field, f"expected \"continuous\" or \"discrete\", got {describe(domain)}")
    return domain


def _affine_from_table(table: dict) -> AffinePolynomial:
    params = table.get("parameters", {})
    if not isinstance(params, dict):
        raise SpecError("affine_polynomial.parameters", f"expected tables [affine_polynomial.parameters.NAME], "
                        f"got {describe(params)}")
    out = {}
    for pname, entry in params.items():
        field = f"affine_polynomial.parameters.{quote(pname)}"
        if not isinstance(entry, dict):
            raise SpecError(field, f"expected a table with range and coefficients, got {describe(entry)}")
        for key in entry:
            if key not in ("range", "coefficients"):
                raise SpecError(f"{field}.{quote(key)}", "unknown key; a parameter takes range, coefficients")
        for key in ("range", "coefficients"):
            if key not in entry:
                raise SpecError(f"{field}.{key}", "missing required key")
        if not isinstance(entry["range"], list) or len(entry["range"]) != 2:
            raise SpecError(f"{field}.range", f"expected [lo, hi], got {describe(entry['range'])}")
        out[pname] = (tuple(entry["range"]), entry["coefficients"])
    return AffinePolynomial(table["constant"], out, _domain("affine_polynomial.domain", table))


def spec_from_dict(data: dict, name: str = "spec") -> Spec:
    """Validate an already-parsed TOML document (a dict of tables)."""
    from ._spec_parametric import expressions_to_lists, parametric_target

    kind = _kind_of(data)
    _check_keys(data)
    data = expressions_to_lists(data)
    model = parametric_target(data)
    if model is not None:
        return Spec(name, parametric=model)
    names = list(data.get("parameters", {}))
    if names:
        raise SpecError(f"parameters.{quote(names[0])}", "declared but used in no polynomial (parameters enter "
                        "[plant] den and num, [interval_plant] num and den, or [polynomial] p)")
    if "a" in data.get("controller", {}):
        raise SpecError("controller.a", "the controller's known part Pa goes with a plant in named parameters "
                        "([plant] den); for the canonical plant it is plant.a")
    if kind == "interval_plant":
        for table in ("interval_plant", "fixed_controller"):
            if table not in data:
                raise SpecError(table, f"missing table [{table}] ([interval_plant] and [fixed_controller] go "
                                "together)")
        p, c = data["interval_plant"], data["fixed_controller"]
        loop = IntervalPlantLoop(c["num"], c["den"], p["num_lower"], p["num_upper"], p["den_lower"], p["den_upper"])
        return Spec(name, loop=loop)
    if kind == "affine_polynomial":
        return Spec(name, polytope=_affine_from_table(data["affine_polynomial"]))
    if "interval_polynomial" in data:
        table = data["interval_polynomial"]
        try:
            family = IntervalPolynomial(table["lower"], table["upper"], _domain("domain", table))
        except SpecError as exc:
            raise SpecError(f"interval_polynomial.{exc.field}", exc.problem) from None
        return Spec(name, family=family)
    for table in ("plant", "reference"):
        if table not in data:
            raise SpecError(table, f"missing table [{table}] (or give [interval_polynomial])")
    plant_t, ref_t = data["plant"], data["reference"]
    ctrl_t = data.get("controller", {})
    plant = IntervalPlant(plant_t["a"], plant_t["f_lower"], plant_t["f_upper"], plant_t.get("b", 1.0))
    from ._spec_parametric import reference_from_table

    reference = reference_from_table(ref_t)
    filter_t = {key: ctrl_t[key] for key in ("filter_num", "filter_den", "b_nominal") if key in ctrl_t}
    design = UDEDesign(plant, reference, ctrl_t.get("k"), ctrl_t.get("T"), **filter_t)
    return Spec(name, design=design)


def parse_spec(text: str, name: str = "spec") -> Spec:
    """Parse and validate the text of a TOML spec.

    Raises
    ------
    SpecError
        Malformed TOML (with its line), an unknown table or key, a missing
        key, a wrong type or a value out of range; the message names the field.
    SpecTypeError
        ``text`` is not a str (a path: use :func:`load_spec`).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> text = '''
    ... [plant]
    ... a = [0.0]
    ... f_lower = [-2.0]
    ... f_upper = [-0.5]
    ... [reference]
    ... am = [1.0]
    ... [controller]
    ... T = 0.01
    ... '''
    >>> design = ku.parse_spec(text).design
    >>> design == ku.example("first-order"), design.reference.bm   # bm defaults to am[0]
    (True, 1.0)
    >>> ku.parse_spec(text.replace("T = 0.01", "T = '10 ms'"), "my.toml")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: controller.T: expected a number, got the string '10 ms'
    """
    if isinstance(text, os.PathLike):
        raise SpecTypeError("text", f"expected the TOML text (a str), got {type(text).__name__}; "
                            "did you mean load_spec(path)?")
    if isinstance(text, (bytes, bytearray)):
        raise SpecTypeError("text", "expected the TOML text (a str), got bytes; decode it first, "
                            "e.g. text.decode('utf-8')")
    if not isinstance(text, str):
        raise SpecTypeError("text", f"expected the TOML text (a str), got {type(text).__name__}")
    if not isinstance(name, str):
        raise SpecTypeError("name", f"expected a str (used in messages), got {type(name).__name__}")
    if text.startswith("\ufeff"):  # a byte-order mark written by some editors
        text = text[1:]
    try:
        data = tomllib.loads(text, parse_float=spec_float)
    except tomllib.TOMLDecodeError as exc:  # its message ends with "(at line L, column C)"
        raise SpecError(name, f"malformed TOML: {exc}") from None
    except RecursionError:  # tomllib recurses once per nesting level of arrays and inline tables
        raise SpecError(name, "malformed TOML: arrays or inline tables nested too deeply") from None
    except ValueError as exc:  # an integer of over 4300 digits (int()'s limit): not a number a spec means
        raise SpecError(name, f"a number that cannot be read: {str(exc).split(';')[0]}") from None
    return spec_from_dict(data, name)


def spec_float(text: str) -> float:
    """A TOML float as the decimal it spells (``tomllib``'s ``parse_float``): ``0.1`` is ``1/10``.

    The value is a float (numpy and the numeric paths see the nearest binary
    one) that keeps the decimal for the exact paths (:func:`exact_float`).

    Examples
    --------
    >>> from fractions import Fraction
    >>> x = spec_float("0.1")
    >>> x, Fraction(x), Fraction(float("0.1")) == Fraction(1, 10)
    (0.1, Fraction(1, 10), False)
    """
    number = Decimal(text)  # tomllib has removed the underscores
    x = float(number)
    if not math.isfinite(x) or not number or number.adjusted() < -4000:  # nan, inf, beyond the float range
        return x  # refused by the field's validator; -0.0 keeps its sign; a decimal far below the range is 0.0
    return exact_float(Fraction(number))


def load_spec(path) -> Spec:
    """Read and validate a TOML spec file.

    Raises
    ------
    SpecError
        The file cannot be read, or its content is not a valid spec (the
        message names the field).
    SpecTypeError
        ``path`` is not a str or os.PathLike.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import kharitonov_ude as ku
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = pathlib.Path(folder) / "bck.toml"
    ...     _ = path.write_text("[interval_polynomial]\\nlower = [9.5, 14, 6, 1]\\nupper = [10.5, 18, 8, 1]\\n")
    ...     spec = ku.load_spec(path)
    >>> spec.name, spec.family == ku.example("bck-6.1")
    ('bck.toml', True)
    >>> ku.load_spec("no/such/file.toml")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: no/such/file.toml: no such file
    """
    if not isinstance(path, (str, os.PathLike)):
        raise SpecTypeError("path", f"expected a file name (str or os.PathLike), got {type(path).__name__}")
    path = Path(path)
    shown = quote_path(path)
    from .._io import read_bounded

    try:
        raw = read_bounded(path)  # refuses a device (/dev/zero) or a file over 1 MiB before reading it
    except FileNotFoundError:
        stem = path.name[:-5] if path.name.endswith(".toml") else path.name
        hint = f"; a built-in example of that name is example({stem!r})" if stem in example_names() else ""
        if "\n" in str(path) and "=" in str(path):
            shown, hint = "path", " (given the text of a spec?); did you mean parse_spec(text)?"
        raise SpecError(shown, f"no such file{hint}") from None
    except IsADirectoryError:
        raise SpecError(shown, "is a directory, expected a TOML spec file") from None
    except OSError as exc:
        raise SpecError(shown, f"cannot read file: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(shown, f"not UTF-8 text (byte {exc.start})") from None
    return parse_spec(text, quote_path(Path(path.name)))


def quote_path(path: Path) -> str:
    """A path as it may appear in a one-line message (control characters escaped)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def example_text(name: str) -> str:
    """The TOML text of a built-in example (SpecError ``name`` when there is none)."""
    if not isinstance(name, str):
        raise SpecTypeError("name", f"expected an example name (a str), got {type(name).__name__}; "
                            f"the examples are {', '.join(example_names())}")
    if name not in example_names():
        raise SpecError("name", f"unknown example {name!r}; expected one of {', '.join(example_names())}")
    return (resources.files("kharitonov_ude") / "_examples" / f"{name}.toml").read_text("utf-8")


def example_spec(name: str) -> Spec:
    """A built-in example as a :class:`Spec`."""
    return parse_spec(example_text(name), name)


def example(name: str):
    """A built-in example: the :class:`UDEDesign` or :class:`IntervalPolynomial` it holds.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.example("servo").T
    0.005
    >>> ku.example("bck-6.1")
    IntervalPolynomial(lower=(9.5, 14.0, 6.0, 1.0), upper=(10.5, 18.0, 8.0, 1.0))
    """
    return example_spec(name).target


def _toml_list(values) -> str:
    return "[" + ", ".join(toml_number(v) for v in values) + "]"


def toml_number(value) -> str:
    """A number as TOML text that :func:`parse_spec` reads back as the same float, and exactly when it can.

    A float is written as the shortest decimal that gives it back (``repr``); an
    :class:`~kharitonov_ude._validate.ExactFloat` whose value is a decimal of at most 40 digits as that decimal.

    Examples
    --------
    >>> from kharitonov_ude._validate import real_number
    >>> toml_number(0.1), toml_number(real_number("x", "0.10000000000000000001")), toml_number(2)
    ('0.1', '0.10000000000000000001', '2.0')
    """
    if not isinstance(value, ExactFloat):
        return repr(float(value))
    exact, twos, fives = value.exact, 0, 0
    den = exact.denominator
    while den % 2 == 0:
        den, twos = den // 2, twos + 1
    while den % 5 == 0:
        den, fives = den // 5, fives + 1
    digits = max(twos, fives)
    scaled = exact.numerator * 10**digits // exact.denominator
    if den != 1 or len(str(abs(scaled))) > 40:  # not a finite decimal, or a long one: the nearest float
        return repr(float(value))
    with localcontext() as context:
        context.prec = 50
        return str(Decimal(scaled).scaleb(-digits))


#: The kinds (registry keys) whose spec tables :func:`spec_text` writes.
SPEC_WRITTEN = ("ude", "interval", "interval_plant", "affine_polynomial")
SPEC_WRITTEN_TEXT = "a UDE design, an interval polynomial, a fixed-controller loop or an affine polytope"


def spec_text(target, comment: str | None = None) -> str:
    """The TOML text of a spec holding ``target``, which :func:`parse_spec` reads back exactly.

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, IntervalPlantLoop or AffinePolynomial
    comment : str, optional
        Put at the top, each line as a ``#`` comment.

    Examples
    --------
    >>> d = example("first-order")
    >>> parse_spec(spec_text(d)).design == d
    True
    >>> print(spec_text(d))
    [plant]
    a = [0.0]
    f_lower = [-2.0]
    f_upper = [-0.5]
    b = 1.0
    <BLANKLINE>
    [reference]
    am = [1.0]
    bm = 1.0
    <BLANKLINE>
    [controller]
    k = [0.0]
    T = 0.01
    <BLANKLINE>
    """
    kind = kind_of(design_or_family("target", target))  # the registry: which spec tables the kind writes
    if kind.key not in SPEC_WRITTEN:
        raise SpecTypeError("target", f"spec_text writes {SPEC_WRITTEN_TEXT}; {kind.display} is not written as a spec "
                            "(write its tables by hand, as in docs/spec-format.md)")
    if comment is not None and not isinstance(comment, str):
        raise SpecTypeError("comment", f"expected a str or None, got {type(comment).__name__}")
    lines = [f"# {line}".rstrip() for line in comment.splitlines()] + [""] if comment else []
    if kind.key == "interval":
        lines += ["[interval_polynomial]", f"lower = {_toml_list(target.lower)}", f"upper = {_toml_list(target.upper)}"]
        if target.domain != "continuous":
            lines.append(f'domain = "{target.domain}"')
        return "\n".join(lines) + "\n"
    if kind.key == "interval_plant":
        lines += ["[fixed_controller]", f"num = {_toml_list(target.controller_num)}",
                  f"den = {_toml_list(target.controller_den)}", "", "[interval_plant]",
                  f"num_lower = {_toml_list(target.num_lower)}", f"num_upper = {_toml_list(target.num_upper)}",
                  f"den_lower = {_toml_list(target.den_lower)}", f"den_upper = {_toml_list(target.den_upper)}"]
        return "\n".join(lines) + "\n"
    if kind.key == "affine_polynomial":
        lines += ["[affine_polynomial]", f"constant = {_toml_list(target.constant)}"]
        if target.domain != "continuous":
            lines.append(f'domain = "{target.domain}"')
        for name, ((lo, hi), coeffs) in target.parameters.items():
            key = name if name.replace("_", "").replace("-", "").isalnum() else '"' + name.replace('"', '\\"') + '"'
            lines += ["", f"[affine_polynomial.parameters.{key}]", f"range = {_toml_list((lo, hi))}",
                      f"coefficients = {_toml_list(coeffs)}"]
        return "\n".join(lines) + "\n"
    plant, reference = target.plant, target.reference  # a UDE design
    b = _toml_list(plant.b) if isinstance(plant.b, tuple) else toml_number(plant.b)
    lines += [
        "[plant]",
        f"a = {_toml_list(plant.a)}",
        f"f_lower = {_toml_list(plant.f_lower)}",
        f"f_upper = {_toml_list(plant.f_upper)}",
        f"b = {b}",
        "",
        "[reference]",
        f"am = {_toml_list(reference.am)}",
        f"bm = {toml_number(reference.bm)}",
        "",
        "[controller]",
        f"k = {_toml_list(target.k)}",
    ]
    if target.T is not None:
        lines.append(f"T = {toml_number(target.T)}")
    if not target.default_filter:
        lines += [f"filter_num = {_toml_list(target.filter_num)}", f"filter_den = {_toml_list(target.filter_den)}"]
    if plant.b_uncertain or target.b_nominal != plant.b_interval[0]:
        lines.append(f"b_nominal = {toml_number(target.b_nominal)}")
    return "\n".join(lines) + "\n"


def write_spec(path, target, *, comment: str | None = None, force: bool = False) -> Path:
    """Write :func:`spec_text` of ``target`` to ``path`` atomically; :func:`load_spec` reads it back.

    Parameters
    ----------
    path : str or os.PathLike
    target : UDEDesign or IntervalPolynomial
    comment : str, optional
        Written at the top as ``#`` comments.
    force : bool
        Overwrite an existing file (otherwise it is left untouched and
        :class:`SpecError` is raised).

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "servo-designed.toml"
    >>> d = example("servo").with_k((3.0, 1.5))
    >>> load_spec(write_spec(path, d, comment="k chosen by hand")).design == d
    True
    """
    from .._io import atomic_write_text

    if not isinstance(path, (str, os.PathLike)):
        raise SpecTypeError("path", f"expected a file name (str or os.PathLike), got {type(path).__name__}")
    return atomic_write_text(path, spec_text(target, comment), force=force)
