"""Spec files (TOML): parsing and validation, and the built-in examples.

A spec is data, never code: values are read with :mod:`tomllib` and checked
field by field; nothing in a file is evaluated.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import os

from .._errors import SpecError, SpecTypeError
from ..families._interval import IntervalPolynomial
from ..families._model import IntervalPlant, ReferenceModel, UDEDesign
from .._validate import describe, quote, real_number

__all__ = ["Spec", "parse_spec", "load_spec", "example", "example_names", "example_spec", "spec_text", "write_spec"]

_UDE_TABLES = {
    "plant": {"a": True, "f_lower": True, "f_upper": True, "b": False},
    "reference": {"am": True, "bm": False},
    "controller": {"k": False, "T": False},
}
_INTERVAL_TABLES = {"interval_polynomial": {"lower": True, "upper": True}}


@dataclass(frozen=True)
class Spec:
    """A parsed spec: a UDE design or a plain interval polynomial.

    Attributes
    ----------
    name : str
        The file name or the example's name.
    design : UDEDesign or None
    family : IntervalPolynomial or None
        Exactly one of ``design`` and ``family`` is set.
    """

    name: str
    design: UDEDesign | None = None
    family: IntervalPolynomial | None = None

    @property
    def kind(self) -> str:
        return "ude" if self.design is not None else "interval"


def _check_keys(data: dict) -> None:
    allowed = _UDE_TABLES | _INTERVAL_TABLES
    tables = ", ".join(f"[{t}]" for t in sorted(allowed))
    for table, content in data.items():
        if table not in allowed:
            if isinstance(content, dict):
                raise SpecError(quote(table), f"unknown table [{quote(table)}]; expected one of {tables}")
            raise SpecError(quote(table), f"unknown top-level key; a spec holds only the tables {tables}")
        if not isinstance(content, dict):
            raise SpecError(table, f"expected a table [{table}], got {describe(content)}")
        for key, value in content.items():
            if key not in allowed[table]:
                what = "unknown table" if isinstance(value, dict) else "unknown key"
                raise SpecError(f"{table}.{quote(key)}", f"{what}; [{table}] takes {', '.join(allowed[table])}")
        for key, required in allowed[table].items():
            if required and key not in content:
                raise SpecError(f"{table}.{key}", "missing required key")


def spec_from_dict(data: dict, name: str = "spec") -> Spec:
    """Validate an already-parsed TOML document (a dict of tables)."""
    ude = [t for t in data if t in _UDE_TABLES]
    if "interval_polynomial" in data and ude:
        raise SpecError(
            ude[0], "a spec holds either [interval_polynomial] or a UDE design ([plant], [reference]), not both"
        )
    _check_keys(data)
    if "interval_polynomial" in data:
        table = data["interval_polynomial"]
        try:
            family = IntervalPolynomial(table["lower"], table["upper"])
        except SpecError as exc:
            raise SpecError(f"interval_polynomial.{exc.field}", exc.problem) from None
        return Spec(name, family=family)
    for table in ("plant", "reference"):
        if table not in data:
            raise SpecError(table, f"missing table [{table}] (or give [interval_polynomial])")
    plant_t, ref_t = data["plant"], data["reference"]
    ctrl_t = data.get("controller", {})
    plant = IntervalPlant(plant_t["a"], plant_t["f_lower"], plant_t["f_upper"], plant_t.get("b", 1.0))
    am = ref_t["am"]
    if "bm" in ref_t:
        bm = ref_t["bm"]
    else:  # unity steady-state gain
        bm = real_number("reference.am[0]", am[0]) if isinstance(am, list) and am else 1.0
    reference = ReferenceModel(am, bm)
    design = UDEDesign(plant, reference, ctrl_t.get("k"), ctrl_t.get("T"))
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
    >>> spec = parse_spec("[interval_polynomial]\\nlower = [1, 2, 1]\\nupper = [2, 3, 1]")
    >>> spec.kind, spec.family.degree
    ('interval', 2)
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
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # its message ends with "(at line L, column C)"
        raise SpecError(name, f"malformed TOML: {exc}") from None
    except RecursionError:  # tomllib recurses once per nesting level of arrays and inline tables
        raise SpecError(name, "malformed TOML: arrays or inline tables nested too deeply") from None
    return spec_from_dict(data, name)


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
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "family.toml").write_text("[interval_polynomial]\\nlower = [1, 2, 1]\\nupper = [2, 3, 1]\\n")
    >>> load_spec(folder / "family.toml").name
    'family.toml'
    """
    if not isinstance(path, (str, os.PathLike)):
        raise SpecTypeError("path", f"expected a file name (str or os.PathLike), got {type(path).__name__}")
    path = Path(path)
    shown = quote_path(path)
    try:
        raw = path.read_bytes()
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


def example_names() -> tuple[str, ...]:
    """Names of the built-in example specs."""
    folder = resources.files("kharitonov_ude") / "_examples"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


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
    >>> example("servo").T
    0.005
    """
    spec = example_spec(name)
    return spec.design if spec.design is not None else spec.family


def _toml_list(values) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"  # repr: the shortest text that reads back exactly


def spec_text(target, comment: str | None = None) -> str:
    """The TOML text of a spec holding ``target``, which :func:`parse_spec` reads back exactly.

    Parameters
    ----------
    target : UDEDesign or IntervalPolynomial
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
    from .._validate import design_or_family

    target = design_or_family("target", target)
    if comment is not None and not isinstance(comment, str):
        raise SpecTypeError("comment", f"expected a str or None, got {type(comment).__name__}")
    lines = [f"# {line}".rstrip() for line in comment.splitlines()] + [""] if comment else []
    if isinstance(target, IntervalPolynomial):
        lines += ["[interval_polynomial]", f"lower = {_toml_list(target.lower)}", f"upper = {_toml_list(target.upper)}"]
        return "\n".join(lines) + "\n"
    plant, reference = target.plant, target.reference
    lines += [
        "[plant]",
        f"a = {_toml_list(plant.a)}",
        f"f_lower = {_toml_list(plant.f_lower)}",
        f"f_upper = {_toml_list(plant.f_upper)}",
        f"b = {plant.b!r}",
        "",
        "[reference]",
        f"am = {_toml_list(reference.am)}",
        f"bm = {reference.bm!r}",
        "",
        "[controller]",
        f"k = {_toml_list(target.k)}",
    ]
    if target.T is not None:
        lines.append(f"T = {target.T!r}")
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
