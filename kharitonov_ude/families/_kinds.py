"""The registry of family kinds: what each kind of model declares once, and every analysis asks.

Each model class of :mod:`kharitonov_ude.families` registers one :class:`ModelKind` in its own module
(:func:`register_kind`): its name in specs and reports, its display name for messages, the spec table
it reads and writes, whether it has a filter time constant ``T`` and error-feedback gains ``k``, and the
analyses it supports.  Every model also implements the small protocol below, so an analysis asks the
model or its kind instead of testing its class:

* ``family()`` (``family(T)`` for a kind with ``T``): the family model, a
  :class:`~kharitonov_ude.families._family.PolynomialFamily` with its exact test set (``method``,
  ``reason``) or a :class:`~kharitonov_ude.families._parametric_family.ParametricFamily` (decided by
  the mapping theorem; ``family.is_mapping`` is True);
* for a kind with ``T``: the attributes ``T``, ``k``, ``n`` and the methods ``with_T``, ``with_k``,
  ``warn`` and ``design_warnings``.

The family models themselves (``PolynomialFamily``, ``ParametricFamily``) are registered too, as the
kind ``"family"``: an analysis takes a model or its family alike.  :func:`family_of` is the one way to
the family, :func:`model_kind` the one check that a target is a model at all.

The model readers at the end (:func:`ude_design`, :func:`ude_loop`, :func:`interval_polynomial`,
:func:`design_or_family`) are the input checks of a model argument that every layer above calls: they ask the
registry, and their one-line errors say what was probably meant (``spec.design``, ``example('servo')``, the
function that decides that kind).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from numbers import Real

from .._errors import SpecError, SpecTypeError, describe, shorten
from .._io import example_names

__all__ = ["ANALYSES", "COMMON", "EXPECTED", "FAMILY_KIND", "ModelKind", "register_kind", "unregister_kind", "kind_of",
           "kind_named", "registered_kinds", "model_kind", "is_kind", "is_ude_loop", "family_of", "check_T",
           "filter_constant", "require_analysis", "describe_target", "describe_member", "named_member", "counted", "ude_design", "ude_loop",
           "interval_polynomial", "design_or_family"]

#: The analyses a kind may support, and how a refusal names each (what it needs).
ANALYSES = {
    "check": "a model with a family",
    "monte_carlo": "a model with a family",
    "margins": "a model with a family",
    "pictures": "a model with a family",
    "t_range": "a UDE design ([plant], [reference], [controller])",
    "synthesis": "a UDE design ([plant] and [reference])",
    "worst_case": "a UDE design ([plant], [reference], [controller]) or a fixed controller around an interval "
                  "plant ([interval_plant], [fixed_controller])",
}

#: The analyses every kind supports.
COMMON = frozenset(("check", "monte_carlo", "margins", "pictures"))


@dataclass(frozen=True)
class ModelKind:
    """What one kind of model declares: read by the analyses, the messages, the spec files and the CLI.

    Attributes
    ----------
    key : str
        Unique among the kinds (``"ude"``, ``"parametric_ude"``, ``"interval"``...).
    name : str
        Its name in specs and reports (``Spec.kind``, ``RobustVerdict.kind``, the JSON ``kind``):
        ``"ude"``, ``"interval"``, ``"interval_plant"``, ``"affine_polynomial"`` or ``"parametric"``.
    display : str
        How a message names one, with its article ("an interval polynomial").
    spec_attribute : str
        The :class:`~kharitonov_ude.Spec` attribute that holds it (``"design"``, ``"family"``...).
    spec_tables : tuple of str
        The spec tables it reads (and, where it is written, writes).
    has_T : bool
        Whether it has a filter time constant ``T`` (and a UDE controller).
    has_gains : bool
        Whether it has error-feedback gains ``k``.
    analyses : frozenset of str
        The analyses (keys of :data:`ANALYSES`) it supports.
    checker : str
        The documented function that decides it (``check`` decides every kind).
    member_json : callable or None
        ``member_json(family, q) -> dict``: a member of its family as the JSON shows it besides its
        coefficients (``{"f": [...]}`` for a UDE design...); None: the coefficients say it all.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial
    >>> kind = kind_of(IntervalPolynomial([1, 2, 1], [2, 3, 1]))
    >>> kind.name, kind.display, kind.spec_tables, kind.has_T
    ('interval', 'an interval polynomial', ('interval_polynomial',), False)
    """

    key: str
    name: str
    display: str
    spec_attribute: str
    spec_tables: tuple[str, ...]
    has_T: bool = False
    has_gains: bool = False
    analyses: frozenset = COMMON
    checker: str = "check"
    member_json: Callable | None = None

    def supports(self, analysis: str) -> bool:
        """Whether this kind supports ``analysis`` (a key of :data:`ANALYSES`)."""
        if analysis not in ANALYSES:
            raise SpecError("analysis", f"expected one of {', '.join(ANALYSES)}, got {analysis!r}")
        return analysis in self.analyses


#: The kind of the family models themselves (``PolynomialFamily``, ``ParametricFamily``): an analysis
#: takes a model or its family alike; a family's own ``kind`` names the model it came from.
FAMILY_KIND = ModelKind("family", "family", "a family model", "", ())

#: The modules that register a kind, imported on the first question to the registry.
_MODULES = ("._model", "._interval", "._loop", "._affine", "._parametric_models", "._family",
            "._parametric_family")
#: The order in which listings and messages name the kinds (a kind registered later comes after them).
_ORDER = ("ude", "parametric_ude", "interval", "interval_plant", "parametric_loop", "affine_polynomial",
          "parametric_polynomial", "family")
_BY_CLASS: dict[type, ModelKind] = {}
_BY_KEY: dict[str, ModelKind] = {}
_loaded = False


def register_kind(cls: type, kind: ModelKind) -> type:
    """Register ``kind`` as the kind of the model class ``cls`` (each kind's module does, once).

    Examples
    --------
    >>> class Toy:
    ...     pass
    >>> _ = register_kind(Toy, ModelKind("toy", "toy", "a toy", "target", ("toy",)))
    >>> kind_of(Toy()).display
    'a toy'
    >>> unregister_kind(Toy).key          # (the example leaves the registry as it was)
    'toy'
    """
    if not isinstance(kind, ModelKind):
        raise SpecTypeError("kind", f"expected a ModelKind, got {type(kind).__name__}")
    held = _BY_KEY.get(kind.key)
    if held is not None and held != kind:
        raise SpecError("kind", f"the key {kind.key!r} is registered already")
    _BY_CLASS[cls] = kind
    _BY_KEY[kind.key] = kind
    return cls


def unregister_kind(cls: type) -> ModelKind:
    """Remove the kind registered for ``cls`` (a kind defined for a while, as in a test); returns it."""
    kind = _BY_CLASS.pop(cls)
    if kind not in _BY_CLASS.values():
        _BY_KEY.pop(kind.key, None)
    return kind


def _load() -> None:
    global _loaded
    if not _loaded:
        for module in _MODULES:
            importlib.import_module(module, __package__)
        _loaded = True


def kind_of(target) -> ModelKind | None:
    """The registered kind of ``target``, or None when it is not a model.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> kind_of(example("servo")).name, kind_of(example("servo").family()).key, kind_of([1, 2])
    ('ude', 'family', None)
    """
    _load()
    for cls in type(target).__mro__:
        kind = _BY_CLASS.get(cls)
        if kind is not None:
            return kind
    return None


def kind_named(key: str) -> ModelKind:
    """The kind registered under ``key``.

    Examples
    --------
    >>> kind_named("interval_plant").display
    'a fixed-controller loop'
    """
    _load()
    if key not in _BY_KEY:
        raise SpecError("kind", f"expected one of {', '.join(sorted(_BY_KEY))}, got {key!r}")
    return _BY_KEY[key]


def registered_kinds() -> tuple[ModelKind, ...]:
    """Every registered kind, in the order messages and listings name them.

    Examples
    --------
    >>> [k.key for k in registered_kinds()][:3]
    ['ude', 'parametric_ude', 'interval']
    """
    _load()
    rank = {key: i for i, key in enumerate(_ORDER)}
    return tuple(sorted(_BY_KEY.values(), key=lambda k: rank.get(k.key, len(rank))))


#: What a target must be, as an API error names it (the model classes, then their family models).
EXPECTED = ("a UDEDesign, an IntervalPolynomial, an IntervalPlantLoop, an AffinePolynomial or a model in named "
            "parameters")


def model_kind(field: str, target, hint: str = "") -> ModelKind:
    """The kind of ``target``, or a :class:`SpecTypeError` naming what is expected.

    Examples
    --------
    >>> model_kind("target", 3.0)
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecTypeError: target: expected a UDEDesign, ... or a model in named parameters, got float
    """
    kind = kind_of(target)
    if kind is None:
        raise SpecTypeError(field, f"expected {EXPECTED}, got {type(target).__name__}{hint}")
    return kind


def is_kind(target, key: str) -> bool:
    """Whether ``target`` is a model of the kind registered under ``key`` (``"ude"``, ``"interval"``...).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> is_kind(example("servo"), "ude"), is_kind(example("servo").family(), "ude"), is_kind(3, "ude")
    (True, False, False)
    """
    kind = kind_of(target)
    return kind is not None and kind.key == kind_named(key).key


def is_ude_loop(target) -> bool:
    """Whether ``target`` is a UDE loop (a kind with a filter time constant ``T`` and gains ``k``).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> is_ude_loop(example("servo")), is_ude_loop(example("bck-6.1"))
    (True, False)
    """
    kind = kind_of(target)
    return kind is not None and kind.has_T


def filter_constant(target, purpose: str):
    """``target.T`` of a UDE loop, or the one-line SpecError that it is missing (None for other kinds);
    ``purpose`` says what needs it, with its verb (``"the margins need"``).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> filter_constant(example("servo"), "a check needs")
    0.005
    >>> filter_constant(example("servo").with_T(None), "the margins need")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: controller.T: missing required key (the margins need the filter time constant)
    """
    if not is_ude_loop(target):
        return None
    if target.T is None:
        raise SpecError("controller.T", f"missing required key ({purpose} the filter time constant)")
    return target.T


def check_T(kind: ModelKind, T) -> None:
    """Refuse a ``T`` for a kind that has no filter time constant (one line)."""
    if T is not None and not kind.has_T:
        raise SpecError("T", f"{kind.display} has no filter time constant T; leave out T")


def family_of(target, T=None, purpose: str = "a robustness check needs", field: str = "target"):
    """The family model of any model (a family model is its own), with ``T`` overriding a UDE loop's.

    Parameters
    ----------
    target
        Any registered model, or a family model.
    T : float, optional
        The filter time constant, for a kind that has one (default: the model's own ``T``); refused
        for the other kinds.
    purpose : str
        What needs ``T``, with its verb, for the message when a UDE loop has none.
    field : str
        Names the argument in the message when ``target`` is not a model.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial, example
    >>> family_of(example("first-order"), T=0.5).tests[0].start
    (Fraction(1, 1), Fraction(1, 2), Fraction(1, 2))
    >>> family_of(IntervalPolynomial([1, 2, 1], [2, 3, 1]), T=0.5)
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: T: an interval polynomial has no filter time constant T; leave out T
    """
    kind = kind_of(design_or_family(field, target))
    check_T(kind, T)
    if kind.key == "family":
        return target
    if kind.has_T:
        if T is None:
            filter_constant(target, purpose)
        return target.family(T)
    return target.family()


def require_analysis(field: str, target, analysis: str, needs: str | None = None):
    """``target`` if its kind supports ``analysis``, else one line: what the analysis needs, what the spec
    holds (the kind's display name) and the options it supports instead.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> require_analysis("--t-range", example("bck-6.1"), "t_range")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: --t-range: needs a UDE design ([plant], [reference], [controller]); this spec holds an interval polynomial, which has no filter time constant T (it supports --check, --monte-carlo, --margins and --plot)
    """
    kind = model_kind(field, target)
    if kind.supports(analysis):
        return target
    options = {"check": "--check", "margins": "--margins", "monte_carlo": "--monte-carlo", "pictures": "--plot",
               "t_range": "--t-range", "synthesis": "--synthesize", "worst_case": "--worst-case"}
    supported = [options[a] for a in ANALYSES if a in kind.analyses]
    instead = ", ".join(supported[:-1]) + " and " + supported[-1] if len(supported) > 1 else supported[0]
    why = ", which has no filter time constant T" if analysis in ("t_range", "synthesis") and not kind.has_T else ""
    raise SpecError(field, f"needs {needs or ANALYSES[analysis]}; this spec holds {kind.display}{why} (it supports "
                    f"{instead})")


def describe_member(family, q) -> dict:
    """A member ``q`` of ``family`` as the JSON counterexample shows it, by the kind the family came from.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> fam = example("servo").family()
    >>> describe_member(fam, fam.tests[0].start_member)
    {'f': [0.0, 0.0]}
    """
    for kind in registered_kinds():
        if kind.name == family.kind and kind.member_json is not None:
            return kind.member_json(family, q)
    return {}


def named_member(family, q) -> dict:
    """``{"parameters": {name: value}}``: a member of a family in named parameters, as the JSON shows it.

    Examples
    --------
    >>> from kharitonov_ude import UncertainPolynomial
    >>> fam = UncertainPolynomial("s^2 + a s + b", {"a": (1, 2), "b": (1, 3)}).family()
    >>> named_member(fam, [1.0, 3.0])
    {'parameters': {'a': 1.0, 'b': 3.0}}
    """
    return {"parameters": dict(zip(family.names, q))}


def describe_target(target) -> str:
    """How a message names ``target``: its kind's display name, or, for a family model, the model it came
    from (``"the family of an interval polynomial"``) or its dependence (``"a multilinear family in named
    parameters"``).

    Examples
    --------
    >>> from kharitonov_ude import UncertainPolynomial, example
    >>> describe_target(example("bck-6.1")), describe_target(example("bck-6.1").family())
    ('an interval polynomial', 'the family of an interval polynomial')
    >>> describe_target(UncertainPolynomial("(s + a)(s + b)", {"a": (1, 2), "b": (1, 2)}).family())
    'a multilinear family in named parameters'
    >>> describe_target(3.0)
    'float'
    """
    kind = kind_of(target)
    if kind is None:
        return type(target).__name__
    if kind.key != "family":
        return kind.display
    if target.is_mapping:
        return f"a {target.dependence} family in named parameters"
    if target.kind == "parametric":
        return "the family of a model in named parameters"
    source = next((k for k in registered_kinds() if k.name == target.kind), None)
    return f"the family of {source.display}" if source is not None else f"a family ({target.kind})"


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """``"1 edge"``, ``"4 edges"``: a count with its noun in the right number.

    Examples
    --------
    >>> counted(1, "edge"), counted(4, "edge"), counted(1, "vertex", "vertices"), counted(0, "parameter")
    ('1 edge', '4 edges', '1 vertex', '0 parameters')
    """
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"


# ----------------------------------------------------------------------------
# model readers: the input check of a model argument, with a hint at what was meant
# ----------------------------------------------------------------------------


def _an(name: str) -> str:
    return f"an {name}" if name[0] in "AEIO" else f"a {name}"  # "a UDEDesign"


def _kind(value) -> str:
    if value is None or isinstance(value, (bool, str, bytes, Real, list, tuple, Mapping)):
        return "None" if value is None else describe(value)
    return _an(type(value).__name__)


def _hint(value, wanted: str) -> str:
    """What was probably meant when ``value`` was passed where a ``wanted`` is expected (the registry of kinds
    names what a spec or a model holds and which function decides it)."""
    if getattr(value, "is_spec", False) is True:  # a Spec (its class says so; the spec layer sits above this one)
        kind = kind_of(value.target)
        held = kind.spec_attribute
        if held == "parametric" and wanted in ("design", "design or family"):
            return f"; did you mean spec.parametric ({kind.display}: check, synthesize)?"
        if held == "parametric":
            return f"; this spec holds {kind.display} (spec.parametric): use check"
        if wanted in (held, "design or family"):
            return f"; did you mean spec.{held}?"
        return f"; this spec holds {kind.display} (spec.{held}): use {kind.checker}"
    if isinstance(value, (str, os.PathLike)):
        name = os.fspath(value)
        attribute = "" if wanted == "design or family" else f".{wanted}"
        if isinstance(name, str) and name in example_names():
            return f"; did you mean example({name!r})?"
        return f"; did you mean load_spec({shorten(repr(name))}){attribute}?"
    if wanted == "family" and isinstance(value, (list, tuple)):
        return "; build one with IntervalPolynomial(lower, upper)"
    kind = kind_of(value)
    if kind is None or kind.key == "family":
        return ""
    if wanted == "design" and not kind.has_T:
        return f"; {kind.display} is checked with {kind.checker}"
    if wanted == "family" and kind.key != "interval":
        detail = " (design.q_family() is its interval polynomial Q)" if kind.key == "ude" else ""
        return f"; {kind.display} is checked with {kind.checker}{detail}"
    return ""


def ude_design(field: str, value):
    """``value`` if it is a :class:`UDEDesign`, else :class:`SpecTypeError` saying what was meant.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> ude_design("design", example("servo")).T
    0.005
    >>> ude_design("design", "servo")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecTypeError: design: expected a UDEDesign, got the string 'servo'; did you mean example('servo')?
    """
    if is_kind(value, "ude"):
        return value
    raise SpecTypeError(field, f"expected a UDEDesign, got {_kind(value)}{_hint(value, 'design')}")


def ude_loop(field: str, value):
    """``value`` if it is a UDE loop: a :class:`UDEDesign` or a :class:`ParametricUDEDesign`
    (a plant in physical parameters), else :class:`SpecTypeError`.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> ude_loop("design", example("bck-6.1"))
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecTypeError: design: expected a UDEDesign or a ParametricUDEDesign (a UDE loop), got an IntervalPolynomial; an interval polynomial is checked with check_interval_polynomial
    """
    if is_ude_loop(value):
        return value
    raise SpecTypeError(field, f"expected a UDEDesign or a ParametricUDEDesign (a UDE loop), got "
                        f"{_kind(value)}{_hint(value, 'design')}")


def interval_polynomial(field: str, value):
    """``value`` if it is an :class:`IntervalPolynomial`, else :class:`SpecTypeError`.

    Examples
    --------
    >>> interval_polynomial("family", [(1, 2), (2, 3)])
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecTypeError: family: expected an IntervalPolynomial, got a list of 2 items; build one with IntervalPolynomial(lower, upper)
    """
    if is_kind(value, "interval"):
        return value
    raise SpecTypeError(field, f"expected an IntervalPolynomial, got {_kind(value)}{_hint(value, 'family')}")


def design_or_family(field: str, value):
    """``value`` if it is a model of a registered kind (a :class:`UDEDesign`, an :class:`IntervalPolynomial`,
    an :class:`IntervalPlantLoop`, an :class:`AffinePolynomial`, a model in named parameters) or a family model.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> design_or_family("target", example("servo").family()).kind
    'ude'
    >>> design_or_family("target", example("servo").with_T)
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecTypeError: target: expected a UDEDesign, an IntervalPolynomial, ... or a model in named parameters, got a method
    """
    if kind_of(value) is not None:
        return value
    raise SpecTypeError(field, f"expected {EXPECTED}, got {_kind(value)}{_hint(value, 'design or family')}")
