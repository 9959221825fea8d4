"""Models in physical parameters: a polynomial, a fixed controller around a plant, a UDE loop.

Each model holds polynomials in ``s`` and named parameters (``J s^2 + bs s + ks``)
with a box of parameter ranges, and builds its family model with
:func:`~kharitonov_ude.families._parametric_family.classify_family`: the exact
test set of its dependence class (generalized Kharitonov vertices or segments,
edges), or the mapping theorem for multilinear and polynomial dependence.

The UDE loop around ``den(s, q) y = num(q) u + d``
---------------------------------------------------
The controller is the UDE of section 3 of the paper with its own model of the
plant: the known part ``Pa`` (monic, degree ``n``, the controller order
``n = len(reference.am)``) and the gain ``b0``.  For the canonical plant
``P y = b u + d`` with ``r = b0 / b`` the characteristic polynomial is
``Pc = Df (Pm + Pk) - (Df - Nf) Pa + r (Df - Nf) P`` (:mod:`._model`); the plant
``den y = num u + d`` is that plant with ``P = den / lead`` and ``b = num / lead``,
so ``r P = b0 den / num`` and (multiplied by ``num``, of one strict sign over the
box, which keeps the roots)

    Pc = Df (Pm + Pk) - (Df - Nf) Pa + (b0 / num) (Df - Nf) den(s, q)      (num a number)
    Pc = num(q) [Df (Pm + Pk) - (Df - Nf) Pa] + b0 (Df - Nf) den(s, q)     (num uncertain).

By default the controller's model is the plant at the midpoint ``q_mid`` of the
box: ``Pa = den(s, q_mid) / lead(q_mid)`` and ``b0 = num(q_mid) / lead(q_mid)``,
``lead`` the coefficient of ``s^n`` in ``den`` (for ``den = J s^2 + bs s + ks``,
``b0 = 1 / J_mid`` and ``Pa = s^2 + (bs/J)_mid s + (ks/J)_mid``).  That is the
nominal plant the controller would be designed for; the paper's servo instead
uses ``Pa = s^2`` (``a = [0, 0]``) and ``b0 = 1/J``, which a spec states.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from fractions import Fraction
from numbers import Real

from .._errors import SpecError
from .._validate import MAX_ORDER, describe, finite_coefficients, real_number, real_vector
from ..exact._poly import box_corners, to_floats
from ._kinds import COMMON, ModelKind, named_member, register_kind
from ._model import IntervalPlant, ReferenceModel, UDEDesign
from ._parametric import ParametricPolynomial, from_terms
from ._parametric_family import (GKTGroup, ParametricFamily, classify_family, free_dependence, over_names,
                                 parameter_box, substitute_fixed)

__all__ = ["UncertainPolynomial", "ParametricPlantLoop", "ParametricUDEDesign", "polynomial_argument",
           "member_rows_in_T", "free_T_name"]

#: The paper's names of the four vertices of the UDE loop, by Kharitonov polynomial (in the paper's order).
UDE_VERTEX_LABELS = {"K1": "P11", "K3": "P12", "K4": "P21", "K2": "P22"}


def polynomial_argument(field: str, value, names: tuple[str, ...], *, numeric: bool = False) -> ParametricPolynomial:
    """A polynomial given as a ParametricPolynomial, text (parsed safely), a number or,
    with ``numeric``, a list of coefficients (lowest power first), over ``names``.

    Examples
    --------
    >>> polynomial_argument("plant.den", "J*s^2 + 1", ("J",)).to_text()
    'J s^2 + 1'
    >>> polynomial_argument("plant.num", 2.5, ("J",)).to_text()
    '2.5'
    """
    if isinstance(value, ParametricPolynomial):
        return over_names(field, value, names)
    if isinstance(value, str):
        from ._expr import parse_polynomial  # the safe parser (no evaluation), loaded only for a text

        return parse_polynomial(value, names, field)
    if isinstance(value, Real) and not isinstance(value, bool):
        return ParametricPolynomial(names, [real_number(field, value)])
    if numeric and isinstance(value, (list, tuple)):
        return ParametricPolynomial(names, list(real_vector(field, value)))
    hint = "; for a sympy expression use from_sympy" if type(value).__module__.startswith("sympy") else ""
    what = "a polynomial (text such as 'J*s^2 + b*s + k', a number" + (", a list" if numeric else "")
    raise SpecError(field, f"expected {what} or a ParametricPolynomial), got {describe(value)}{hint}")


def _check_used(names, polys, field: str = "parameters") -> None:
    used = set()
    for p in polys:
        used |= {n for n, e in zip(p.names, p.parameter_degrees()) if e}
    for n in names:
        if n not in used:
            raise SpecError(f"{field}.{n}", "declared but used in no polynomial")


def _sympy_parameters(s, parameters):
    """``{sympy Symbol: (lo, hi)}`` -> (list of Symbols, {name: (lo, hi)})."""
    if not isinstance(parameters, Mapping):
        raise SpecError("parameters", f"expected a mapping sympy Symbol -> (lo, hi), got {describe(parameters)}")
    symbols = list(parameters)
    for q in symbols:
        if not hasattr(q, "name") or not hasattr(q, "free_symbols"):
            raise SpecError("parameters", f"expected sympy Symbols as keys, got {describe(q)}")
    return symbols, {q.name: parameters[q] for q in symbols}


def _from_sympy(field: str, expr, s, symbols) -> ParametricPolynomial:
    try:
        return ParametricPolynomial.from_sympy(expr, s, symbols)
    except SpecError as exc:
        raise SpecError(field, exc.problem) from None


def _used_box(lower, upper, used) -> list[tuple[Fraction, Fraction]]:
    """The box with every parameter outside ``used`` fixed at its lower end (for :func:`box_corners`)."""
    used = set(used)
    return [(Fraction(lo), Fraction(hi if j in used else lo)) for j, (lo, hi) in enumerate(zip(lower, upper))]


def _range(poly: ParametricPolynomial, lower, upper) -> tuple[Fraction, Fraction]:
    """Exact range over the box of a polynomial of degree 0 in ``s`` that is multilinear in the
    parameters (extremes at the vertices of the parameters it uses)."""
    used = [j for j, e in enumerate(poly.parameter_degrees()) if e and lower[j] != upper[j]]
    values = [poly.evaluate(q)[0] if poly.coefficients else Fraction(0)
              for q in box_corners(_used_box(lower, upper, used))]
    return min(values), max(values)


def _coefficient(poly: ParametricPolynomial, k: int) -> ParametricPolynomial:
    terms = {(0, e): c for (i, e), c in poly.terms().items() if i == k}
    return from_terms(poly.names, terms)


def _sign_invariant(field: str, poly: ParametricPolynomial, lower, upper, what: str) -> int:
    """The strict sign of a parameter-only polynomial over the box, or a SpecError naming ``field``."""
    if free_dependence(poly, lower, upper) == "polynomial":
        raise SpecError(field, f"{what} must be affine or multilinear in the parameters (no powers), got "
                        f"{poly.to_text()}")
    lo, hi = _range(poly, lower, upper)
    if lo <= 0 <= hi:
        raise SpecError(field, f"{what} {poly.to_text()} ranges over [{float(lo):.6g}, {float(hi):.6g}], which "
                        "holds 0: a parameter range holds its zero (the degree must be the same for every member)")
    return 1 if lo > 0 else -1


def free_T_name(names) -> str:
    """A name for the filter time constant that no parameter has: ``T``, or ``T_``, ``T__``...

    Examples
    --------
    >>> free_T_name(("J", "bs")), free_T_name(("T", "tau"))
    ('T', 'T_')
    """
    name = "T"
    while name in names:
        name += "_"
    return name


def member_rows_in_T(pc: ParametricPolynomial, q) -> tuple[tuple[Fraction, ...], ...]:
    """One member of ``Pc(s, q, T)`` (:meth:`ParametricUDEDesign.characteristic_in_T`, ``T`` its last
    name) as ``rows[i][k]``, the coefficient of ``s^i T^k``, exactly (floats in ``q`` taken as the
    rationals they are); every row as long as the highest power of ``T``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> d = ku.ParametricUDEDesign("s + f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), a=[0], b_nominal=1)
    >>> member_rows_in_T(d.characteristic_in_T(), [2])      # T s^2 + (1 + 3 T) s + 1
    ((Fraction(1, 1), Fraction(0, 1)), (Fraction(1, 1), Fraction(3, 1)), (Fraction(0, 1), Fraction(1, 1)))
    """
    values = [Fraction(x) for x in q]
    terms = pc.terms()
    width = 1 + max((exps[-1] for _, exps in terms), default=0)
    out = [[Fraction(0)] * width for _ in range(pc.degree + 1)]
    for (i, exps), c in terms.items():
        v = c
        for x, e in zip(values, exps[:-1]):
            if e:
                v *= x**e
        out[i][exps[-1]] += v
    return tuple(tuple(r) for r in out)


# ----------------------------------------------------------------------------
# a polynomial
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class UncertainPolynomial:
    """A polynomial ``p(s, q)`` in named parameters with a box of ranges.

    Parameters
    ----------
    polynomial : ParametricPolynomial or str
        ``p(s, q)``; text is read by :func:`kharitonov_ude.parse_polynomial`.
    parameters : mapping of str to (lo, hi)
        The range of each parameter (``lo == hi`` fixes one).  Every parameter
        must appear in the polynomial, and every name in it must have a range.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> fam = ku.UncertainPolynomial("(s + a)(s + b)(s + 1) + 1/2", {"a": (1, 2), "b": (1, 2)})
    >>> fam.dependence, ku.check(fam).robustly_stable, ku.check(fam).method
    ('multilinear', True, 'mapping')
    >>> ku.check(ku.UncertainPolynomial("s^2 + a s + b", {"a": (1, 2), "b": (1, 3)})).method
    'vertices'
    """

    polynomial: object
    parameters: Mapping

    def __post_init__(self) -> None:
        names, lower, upper = parameter_box("parameters", self.parameters)
        p = polynomial_argument("polynomial", self.polynomial, names)
        if p.is_zero or p.degree < 1:
            raise SpecError("polynomial", f"expected a polynomial of degree >= 1 in s, got {p.to_text()}")
        if p.degree > MAX_ORDER + 1:
            raise SpecError("polynomial", f"degree {p.degree} is above the limit {MAX_ORDER + 1}")
        _check_used(names, [p])
        object.__setattr__(self, "polynomial", p)
        object.__setattr__(self, "parameters", {n: (lo, hi) for n, lo, hi in zip(names, lower, upper)})
        self.family()  # degree invariance and the size limits: refuse now, not in a later analysis

    @classmethod
    def from_sympy(cls, expr, s, parameters) -> "UncertainPolynomial":
        """From a sympy expression, polynomial in ``s`` and the parameters (``{Symbol: (lo, hi)}``).

        Examples
        --------
        >>> import sympy as sp
        >>> import kharitonov_ude as ku
        >>> s, J, b = sp.symbols("s J b")
        >>> fam = ku.UncertainPolynomial.from_sympy(J * s**2 + b * s + 1, s, {J: (1, 2), b: (0.5, 1)})
        >>> fam.polynomial.to_text()
        'J s^2 + b s + 1'
        """
        symbols, ranges = _sympy_parameters(s, parameters)
        return cls(_from_sympy("polynomial", expr, s, symbols), ranges)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.parameters)

    @property
    def dependence(self) -> str:
        lower, upper = zip(*self.parameters.values()) if self.parameters else ((), ())
        return free_dependence(self.polynomial, lower, upper)

    def family(self):
        """The family model: a PolynomialFamily (box: Kharitonov vertices; affine: edges) or a ParametricFamily."""
        names = self.names
        lower = tuple(lo for lo, _ in self.parameters.values())
        upper = tuple(hi for _, hi in self.parameters.values())
        return classify_family(self.polynomial, names, lower, upper, field="polynomial", what="the polynomial",
                               reasons={"vertices": (
                                   "each coefficient is affine in parameters that appear in no other coefficient: "
                                   "an interval polynomial, so by Kharitonov's theorem its four Kharitonov "
                                   "polynomials decide")})


# ----------------------------------------------------------------------------
# a fixed controller around a plant in physical parameters
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ParametricPlantLoop:
    """A fixed controller ``Nc / Dc`` around a plant ``Np(s, q) / Dp(s, q)``, unity negative feedback.

    The characteristic polynomial is ``Nc Np + Dc Dp``.  When ``Np`` and ``Dp``
    are interval polynomials in parameters of their own (each parameter in one
    coefficient), the generalized Kharitonov theorem decides on the 16 vertex
    plants and, for a controller polynomial without the special form, the
    extremal segments; shared parameters make it a polytope (edges); products
    of parameters the mapping theorem.

    Parameters
    ----------
    controller_num, controller_den : sequence of float, str or ParametricPolynomial
        ``Nc``, ``Dc``: numbers only (lists lowest power first, or text in ``s``).
    plant_num, plant_den : str, number or ParametricPolynomial
        ``Np(s, q)``, ``Dp(s, q)``.
    parameters : mapping of str to (lo, hi)

    Examples
    --------
    A PI controller ``(s + 2)/s`` around ``K / (J s^2 + c s + 1)``:

    >>> import kharitonov_ude as ku
    >>> loop = ku.ParametricPlantLoop([2, 1], [0, 1], "K", "J s^2 + c s + 1",
    ...                               {"K": (1, 2), "J": (0.5, 1), "c": (2, 3)})
    >>> v = ku.check(loop)
    >>> v.robustly_stable, v.method, len(v.vertices)     # 2 values of K times the 4 vertices of Dp
    (True, 'vertices', 8)
    """

    controller_num: object
    controller_den: object
    plant_num: object
    plant_den: object
    parameters: Mapping

    def __post_init__(self) -> None:
        names, lower, upper = parameter_box("parameters", self.parameters)
        nc = polynomial_argument("fixed_controller.num", self.controller_num, (), numeric=True)
        dc = polynomial_argument("fixed_controller.den", self.controller_den, (), numeric=True)
        if nc.is_zero:
            raise SpecError("fixed_controller.num", "the controller numerator is zero (no feedback)")
        if dc.is_zero:
            raise SpecError("fixed_controller.den", "the controller denominator is zero")
        npl = polynomial_argument("interval_plant.num", self.plant_num, names)
        dpl = polynomial_argument("interval_plant.den", self.plant_den, names)
        if dpl.is_zero:
            raise SpecError("interval_plant.den", "the plant denominator is zero")
        for field_name, p in (("fixed_controller.num", nc), ("fixed_controller.den", dc),
                              ("interval_plant.num", npl), ("interval_plant.den", dpl)):
            if p.degree > MAX_ORDER + 1:
                raise SpecError(field_name, f"degree {p.degree} is above the limit {MAX_ORDER + 1}")
        _check_used(names, [npl, dpl])
        for key, p in (("num", nc), ("den", dc)):  # floats that keep the exact coefficients
            object.__setattr__(self, f"controller_{key}", tuple(real_number(f"fixed_controller.{key}", c)
                                                                for c in p.evaluate([])))
        object.__setattr__(self, "plant_num", npl)
        object.__setattr__(self, "plant_den", dpl)
        object.__setattr__(self, "parameters", {n: (lo, hi) for n, lo, hi in zip(names, lower, upper)})
        self.family()

    @classmethod
    def from_sympy(cls, controller_num, controller_den, plant_num, plant_den, s, parameters) -> "ParametricPlantLoop":
        """From sympy expressions: the controller in ``s`` only, the plant in ``s`` and the parameters.

        Examples
        --------
        >>> import sympy as sp
        >>> import kharitonov_ude as ku
        >>> s, K, J = sp.symbols("s K J")
        >>> loop = ku.ParametricPlantLoop.from_sympy(s + 2, s, K, J * s**2 + s + 1, s, {K: (1, 2), J: (0.5, 1)})
        >>> loop.plant_den.to_text()
        'J s^2 + s + 1'
        """
        symbols, ranges = _sympy_parameters(s, parameters)
        nc = _from_sympy("fixed_controller.num", controller_num, s, [])
        dc = _from_sympy("fixed_controller.den", controller_den, s, [])
        return cls(nc, dc, _from_sympy("interval_plant.num", plant_num, s, symbols),
                   _from_sympy("interval_plant.den", plant_den, s, symbols), ranges)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.parameters)

    def characteristic(self) -> ParametricPolynomial:
        """``Nc Np + Dc Dp`` as a polynomial in ``s`` and the parameters."""
        names = self.names
        nc = ParametricPolynomial(names, list(self.controller_num))
        dc = ParametricPolynomial(names, list(self.controller_den))
        return nc * self.plant_num + dc * self.plant_den

    def family(self):
        """The family model of ``Nc Np + Dc Dp`` over the box (see the class docstring)."""
        lower = tuple(lo for lo, _ in self.parameters.values())
        upper = tuple(hi for _, hi in self.parameters.values())
        groups = [GKTGroup("Np", tuple(Fraction(c) for c in self.controller_num), self.plant_num),
                  GKTGroup("Dp", tuple(Fraction(c) for c in self.controller_den), self.plant_den)]
        return classify_family(self.characteristic(), self.names, lower, upper, groups, field="interval_plant",
                               what="the closed loop Nc Np + Dc Dp")


# ----------------------------------------------------------------------------
# the UDE loop
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ParametricUDEDesign:
    """The UDE loop around a plant ``den(s, q) y = num(q) u + d`` in physical parameters.

    Parameters
    ----------
    den : str or ParametricPolynomial
        ``den(s, q)``, e.g. ``"J*s^2 + bs*s + ks"``; its degree in ``s`` is at least
        the controller order ``n = len(reference.am)`` (above it: unmodelled
        dynamics such as an actuator lag, then ``a`` and ``b_nominal`` are required).
    parameters : mapping of str to (lo, hi)
        The range of each parameter.
    reference : ReferenceModel
        ``Gm = bm / Pm`` of order ``n``.
    num : number, str or ParametricPolynomial
        The input gain ``num(q)`` (no ``s``: the UDE needs a plant without
        zeros); default 1.
    k, T, filter_num, filter_den
        As in :class:`UDEDesign`.
    b_nominal : float, optional
        The controller's gain ``b0``.  Default ``num(q_mid) / lead(q_mid)``, the
        input gain of the plant at the midpoint ``q_mid`` of the box written
        with a monic ``s^n`` term (``1 / J_mid`` for ``den = J s^2 + ...``).
    a : sequence of float or str, optional
        The controller's known part ``Pa(s) = s^n + a[n-1] s^(n-1) + ... + a[0]``
        (a list of ``n`` numbers, or the monic polynomial as text).  Default the
        plant at the midpoint: ``den(s, q_mid) / lead(q_mid)``.

    Attributes
    ----------
    controller : UDEDesign
        The controller's own design: its model ``b0 / Pa`` of the plant (an
        interval plant with an empty box), ``reference``, ``k``, ``T``, filter.
    names : tuple of str
    n : int

    Examples
    --------
    The paper's servo (section 4.2) with ``J`` known to 10 %: ``den = J s^2 + bs s + ks``,
    the controller of the paper (``Pa = s^2``, ``b0 = 1/J = 2500``):

    >>> import kharitonov_ude as ku
    >>> servo = ku.ParametricUDEDesign("J*s^2 + bs*s + ks",
    ...     {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01), "ks": (0, 0.17)},
    ...     ku.ReferenceModel([25, 10], 25), k=[0, 0], T=0.005, a=[0, 0], b_nominal=2500)
    >>> v = ku.check(servo)
    >>> v.robustly_stable, v.method, [t.name for t in v.vertices]
    (True, 'vertices', ['P11', 'P12', 'P21', 'P22'])
    >>> servo.characteristic().to_text()
    '12.5 J s^3 + (12.5 bs + 1.05) s^2 + (12.5 ks + 10.125) s + 25'
    """

    den: object
    parameters: Mapping
    reference: ReferenceModel
    num: object = 1
    k: tuple | None = None
    T: float | None = None
    filter_num: tuple = (1.0,)
    filter_den: tuple = (1.0, 1.0)
    b_nominal: float | None = None
    a: object = None

    def __post_init__(self) -> None:
        names, lower, upper = parameter_box("parameters", self.parameters)
        if not isinstance(self.reference, ReferenceModel):
            raise SpecError("reference", f"expected a ReferenceModel, got {describe(self.reference)}")
        n = len(self.reference.am)
        if n < 1:
            raise SpecError("reference.am", "expected at least one coefficient (controller order n >= 1), got 0")
        den = polynomial_argument("plant.den", self.den, names)
        num = polynomial_argument("plant.num", self.num, names)
        if den.is_zero:
            raise SpecError("plant.den", "the zero polynomial")
        if den.degree > MAX_ORDER:
            raise SpecError("plant.den", f"plant order {den.degree} is above the limit {MAX_ORDER}")
        if den.degree < n:
            raise SpecError("plant.den", f"degree {den.degree} in s is below the controller order n = {n} "
                            "(len(reference.am))")
        if num.degree > 0:
            raise SpecError("plant.num", "the UDE needs a plant without zeros: num may depend on the parameters "
                            f"but not on s, got {num.to_text()}")
        _check_used(names, [den, num])
        lead_sign = _sign_invariant("plant.den", _coefficient(den, den.degree), lower, upper,
                                    f"the leading coefficient (of s^{den.degree})")
        num_sign = _sign_invariant("plant.num", num, lower, upper, "the input gain num")
        mid = [(Fraction(lo) + Fraction(hi)) / 2 for lo, hi in zip(lower, upper)]
        exact_model = den.degree == n
        if self.b_nominal is None:
            if not exact_model:
                raise SpecError("controller.b_nominal", f"the plant has degree {den.degree} in s, above the controller "
                                f"order n = {n}: give the controller's model [controller] b_nominal and a")
            b0 = real_number("controller.b_nominal", num.evaluate(mid)[0] / den.evaluate(mid)[n])
        else:
            b0 = real_number("controller.b_nominal", self.b_nominal)
            if b0 == 0 or (exact_model and (b0 > 0) != (lead_sign * num_sign > 0)):
                raise SpecError("controller.b_nominal", "expected a non-zero gain of the same sign as the plant's "
                                f"input gain num/lead, got {b0!r}")
        a = self._known_part(den, mid, n, exact_model)
        controller = UDEDesign(IntervalPlant(a, (0.0,) * n, (0.0,) * n, b0), self.reference, self.k, self.T,
                               self.filter_num, self.filter_den, b0)
        for key, value in (("den", den), ("num", num), ("a", a), ("b_nominal", b0), ("k", controller.k),
                           ("T", controller.T), ("filter_num", controller.filter_num),
                           ("filter_den", controller.filter_den)):
            object.__setattr__(self, key, value)
        object.__setattr__(self, "parameters", {nm: (lo, hi) for nm, lo, hi in zip(names, lower, upper)})
        object.__setattr__(self, "controller", controller)
        if self.T is not None:
            self.family()  # degree invariance, overflow and the size limits: refuse now

    def _known_part(self, den, mid, n: int, exact_model: bool) -> tuple[float, ...]:
        a = self.a
        if a is None:
            if not exact_model:
                raise SpecError("controller.a", f"the plant has degree {den.degree} in s, above the controller order "
                                f"n = {n}: give the controller's model [controller] a (and b_nominal)")
            c = den.evaluate(mid)
            return tuple(real_number("controller.a", x / c[n]) for x in c[:n])
        if isinstance(a, (str, ParametricPolynomial)):
            p = polynomial_argument("controller.a", a, ())
            c = p.evaluate([])
            if p.degree != n or c[-1] != 1:
                raise SpecError("controller.a", f"expected the monic known part Pa(s) of degree n = {n} "
                                f"(s^{n} + ...), got {p.to_text()}")
            return tuple(real_number("controller.a", x) for x in c[:n])
        return real_vector("controller.a", a, n, "the controller order n = len(reference.am)")

    @classmethod
    def from_sympy(cls, den, s, parameters, reference, num=1, **controller) -> "ParametricUDEDesign":
        """From sympy expressions ``den(s, q)`` and ``num(q)``; ``parameters`` maps Symbols to ``(lo, hi)``.

        Examples
        --------
        >>> import sympy as sp
        >>> import kharitonov_ude as ku
        >>> s, J, bs, ks = sp.symbols("s J bs ks")
        >>> d = ku.ParametricUDEDesign.from_sympy(J * s**2 + bs * s + ks, s,
        ...     {J: (3.6e-4, 4.4e-4), bs: (0, 0.01), ks: (0, 0.17)}, ku.ReferenceModel([25, 10], 25), T=0.005)
        >>> d.b_nominal, d.a     # the plant at the midpoint of the box: 1/J_mid, (ks/J, bs/J) at the midpoint
        (2500.0, (212.5, 12.5))
        """
        symbols, ranges = _sympy_parameters(s, parameters)
        num_p = num if isinstance(num, (int, float)) and not isinstance(num, bool) else _from_sympy("plant.num", num, s, symbols)
        return cls(_from_sympy("plant.den", den, s, symbols), ranges, reference, num_p, **controller)

    # -- basic properties ------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.parameters)

    @property
    def lower(self) -> tuple[float, ...]:
        return tuple(lo for lo, _ in self.parameters.values())

    @property
    def upper(self) -> tuple[float, ...]:
        return tuple(hi for _, hi in self.parameters.values())

    @property
    def n(self) -> int:
        return len(self.reference.am)

    @property
    def pm_plus_pk(self) -> tuple[float, ...]:
        return self.controller.pm_plus_pk

    @property
    def default_filter(self) -> bool:
        return self.controller.default_filter

    @property
    def num_is_constant(self) -> bool:
        """Whether the input gain ``num`` is fixed (no uncertain parameter in it)."""
        return not any(substitute_fixed(self.num, self.lower, self.upper).parameter_degrees())

    def with_T(self, T) -> "ParametricUDEDesign":
        return replace(self, T=T)

    def with_k(self, k) -> "ParametricUDEDesign":
        return replace(self, k=k)

    def design_warnings(self) -> tuple[str, ...]:
        return self.controller.design_warnings()

    def warn(self) -> tuple[str, ...]:
        return self.controller.warn()

    def multiplier_is_special(self) -> bool:
        """Whether ``Df - Nf`` has the special form of the generalized Kharitonov theorem."""
        return self.controller.multiplier_is_special()

    # -- the characteristic polynomial ------------------------------------------
    def _parts(self, T=None):
        """``(F0, G)``: ``Pc = F0 + (b0/num) G den`` (``num`` fixed) or ``num F0 + b0 G den``, exactly."""
        A, B, C = self.controller.pc_parts(T)
        return tuple(x - y for x, y in zip(A, B)), C[0]

    def _groups(self, F0, G, T_varies: bool = False):
        b0 = Fraction(self.b_nominal)
        if self.num_is_constant:
            c = self.num.evaluate([Fraction(x) for x in self.lower])[0]
            return [GKTGroup("den", tuple(b0 / c * g for g in G), self.den)], c
        return [GKTGroup("num", F0, self.num, False if T_varies else None),
                GKTGroup("den", tuple(b0 * g for g in G), self.den)], None

    def characteristic(self, T=None) -> ParametricPolynomial:
        """``Pc(s, q)`` at ``T`` (default the design's), exactly, over :attr:`names`.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.ParametricUDEDesign("s + f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), T=0.5, a=[0], b_nominal=1)
        >>> d.characteristic().to_text()      # (T s + 1)(s + 1) - T s^2 + T s (s + f)
        '0.5 s^2 + (0.5 f + 1.5) s + 1'
        """
        F0, G = self._parts(T)
        groups, c = self._groups(F0, G)
        names = self.names
        F0p = ParametricPolynomial(names, list(F0))
        out = F0p if c is not None else self.num * F0p
        for g in groups:
            if g.label == "den":
                out = out + ParametricPolynomial(names, list(g.multiplier)) * self.den
        return out

    def characteristic_in_T(self, name: str = "T") -> ParametricPolynomial:
        """``Pc(s, q, T)`` with the filter time constant as one more parameter, exactly, over
        ``names + (name,)`` (``name`` must not be a parameter's name).

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.ParametricUDEDesign("s + f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), a=[0], b_nominal=1)
        >>> d.characteristic_in_T().to_text()      # (T s + 1)(s + 1) - T s^2 + T s (s + f)
        'T s^2 + (f T + T + 1) s + 1'
        """
        if name in self.names:
            raise SpecError("parameters", f"{name!r} names a parameter and the filter time constant at once")
        A, B, C = self.controller.pc_parts_in_T()
        names = self.names
        width = len(names)

        def in_T(rows) -> ParametricPolynomial:
            terms = {(i, (0,) * width + (k,)): Fraction(x) for i, r in enumerate(rows) for k, x in enumerate(r) if x}
            return from_terms(names + (name,), terms)

        F0 = in_T([[x - y for x, y in zip(ra, rb)] for ra, rb in zip(A, B)])
        G = in_T(C[0]) * Fraction(self.b_nominal)
        if self.num_is_constant:
            c = self.num.evaluate([Fraction(x) for x in self.lower])[0]
            return F0 + G * self.den / c
        return self.num * F0 + G * self.den

    def family(self, T=None):
        """The family model at ``T``: a PolynomialFamily (GKT vertices or segments, or edges) or a ParametricFamily.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.ParametricUDEDesign("J s^2 + bs s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01),
        ...     "ks": (0, 0.17)}, ku.ReferenceModel([25, 10], 25), T=0.005)
        >>> fam = d.family()
        >>> fam.kind, fam.method, fam.names
        ('parametric', 'vertices', ('J', 'bs', 'ks'))
        """
        return self._family(T)

    def _family(self, T=None, T_varies: bool = False):
        T = self.controller.require_T(T)
        F0, G = self._parts(T)
        groups, c = self._groups(F0, G, T_varies)
        if c is not None:
            reasons = {
                "vertices": ("the plant polynomial den(s, q) is an interval polynomial in its parameters (each "
                             "enters one coefficient), multiplied in Pc by b0 (Df - Nf), which has the special form "
                             "s^t (a s + b) U(s) R(s) of the generalized Kharitonov theorem: its four Kharitonov "
                             "vertices decide"),
                "segments": ("the plant polynomial den(s, q) is an interval polynomial in its parameters, multiplied "
                             "in Pc by b0 (Df - Nf), which lacks the special form s^t (a s + b) U(s) R(s): the "
                             "generalized Kharitonov theorem tests its four Kharitonov segments"),
            }
            labels = UDE_VERTEX_LABELS
        else:
            reasons, labels = None, None
        fam = classify_family(self.characteristic(T), self.names, self.lower, self.upper, groups,
                              field="plant.den", what=f"Pc(s) with T = {T!r}", labels=labels, reasons=reasons)
        if not isinstance(fam, ParametricFamily):
            for t in fam.tests:  # sums of finite floats can still overflow: refuse here, not as inf in a verdict
                for p in (t.start, t.end or ()):
                    finite_coefficients("controller.T", f"Pc(s) with T = {T!r}", list(to_floats(p)))
        return fam

    def family_for_all_T(self):
        """The family model at ``T = 1`` with a test set that is valid for every ``T > 0``.

        The multiplier ``F0`` of an uncertain ``num`` depends on ``T``, so its
        special form is not taken for granted (segments instead of vertices
        where ``num`` enters); the members (parameter points) of the test set
        and the dependence class do not depend on ``T``.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.ParametricUDEDesign("J s^2 + bs s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01),
        ...     "ks": (0, 0.17)}, ku.ReferenceModel([25, 10], 25), a=[0, 0], b_nominal=2500)
        >>> d.family_for_all_T().method      # no T needed
        'vertices'
        """
        return self._family(1.0, T_varies=True)

    def has_finite_T_test_set(self) -> bool:
        """Whether one finite test set (vertices, segments or edges) is valid for every ``T > 0``:
        the family is ``box`` or ``affine`` in the parameters; multilinear and polynomial ones have none.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> lag = ku.ParametricUDEDesign("(s + f)*(tau*s + 1)", {"f": (0.5, 2), "tau": (0.01, 0.1)},
        ...                              ku.ReferenceModel([1]), a=[0], b_nominal=1)     # f tau: multilinear
        >>> lag.has_finite_T_test_set(), lag.with_T(0.1).family().dependence
        (False, 'multilinear')
        """
        return not isinstance(self.family_for_all_T(), ParametricFamily)

    def element_polynomials_in_T(self) -> list[tuple[str, tuple, tuple | None]]:
        """Each element of the test set as a polynomial in ``s`` and ``T``: ``(name, start, end)``,
        ``start[i][k]`` the coefficient of ``s^i T^k`` (``end`` None for a point).

        The test set is one that is valid for every ``T > 0``; for a family
        without a finite test set (multilinear, polynomial) a SpecError.
        """
        fam = self.family_for_all_T()
        if isinstance(fam, ParametricFamily):
            free = [n for n, lo, hi in zip(self.names, self.lower, self.upper) if lo != hi]
            raise SpecError("plant.den", f"the coefficients of Pc are {fam.dependence} in the parameters "
                            f"({', '.join(free)}): the exact set of admissible T needs a family affine in them (a "
                            "finite test set); check given values of T instead")
        pc = self.characteristic_in_T(free_T_name(self.names))
        return [(t.name, member_rows_in_T(pc, t.start_member),
                 None if t.end_member is None else member_rows_in_T(pc, t.end_member)) for t in fam.tests]

    # -- the canonical form -------------------------------------------------------
    def coefficient_box(self) -> UDEDesign:
        """The canonical UDE design over the box of plant coefficients that contains this family.

        ``P = den / lead`` (monic) and ``b = num / lead``: ``f_i = den_i / lead - a_i`` and ``b``
        each range over an interval (exact ranges over the parameter box: each is a ratio of
        functions affine in each parameter, so monotone in each, with its extremes at vertices),
        and the design of :class:`UDEDesign` takes them as independent intervals.  That is the
        coefficient box the paper's method needs; it holds members that are no plant of this
        family (a high ``ks/J`` with a high ``1/J``), so it can only be more conservative
        (:attr:`coefficient_box_is_exact` says when it is the same family).

        Raises
        ------
        SpecError
            The plant's degree is above the controller order (no canonical form of order ``n``),
            or the dependence is polynomial.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.ParametricUDEDesign("J s^2 + bs s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (0, 0.01),
        ...     "ks": (0, 0.17)}, ku.ReferenceModel([25, 10], 25), T=0.005, a=[0, 0], b_nominal=2500)
        >>> box = d.coefficient_box()
        >>> [round(x, 3) for x in box.plant.f_upper], [round(b, 2) for b in box.plant.b_interval]
        ([472.222, 27.778], [2272.73, 2777.78])
        """
        n = self.n
        if self.den.degree != n:
            raise SpecError("plant.den", f"degree {self.den.degree} in s is above the controller order n = {n}: the "
                            "plant has no canonical form of order n (a box of f and b)")
        lower, upper = self.lower, self.upper
        lead = _coefficient(self.den, n)
        used_all = set()
        for p in [self.num] + [_coefficient(self.den, i) for i in range(n + 1)]:
            if free_dependence(p, lower, upper) == "polynomial":
                raise SpecError("plant.den", "the coefficient box needs den and num affine or multilinear in the "
                                "parameters")
            used_all |= {j for j, e in enumerate(p.parameter_degrees()) if e}

        def ratio_range(top: ParametricPolynomial) -> tuple[float, float]:
            used = [j for j, e in enumerate(top.parameter_degrees()) if e and lower[j] != upper[j]]
            used += [j for j, e in enumerate(lead.parameter_degrees()) if e and lower[j] != upper[j] and j not in used]
            values = [top.evaluate(q)[0] / lead.evaluate(q)[0] for q in box_corners(_used_box(lower, upper, used))]
            return float(min(values)), float(max(values))

        f_lo, f_hi = [], []
        for i in range(n):
            lo, hi = ratio_range(_coefficient(self.den, i))
            f_lo.append(lo - self.a[i])
            f_hi.append(hi - self.a[i])
        b_lo, b_hi = ratio_range(self.num)
        b = b_lo if b_lo == b_hi else (b_lo, b_hi)
        plant = IntervalPlant(self.a, tuple(f_lo), tuple(f_hi), b)
        return UDEDesign(plant, self.reference, self.k, self.T, self.filter_num, self.filter_den, self.b_nominal)

    @property
    def coefficient_box_is_exact(self) -> bool:
        """Whether :meth:`coefficient_box` is this family itself (up to rounding its bounds to floats):
        the leading coefficient and the gain fixed, each parameter in one coefficient of ``den``."""
        if self.den.degree != self.n:
            return False
        lower, upper = self.lower, self.upper
        fixed = [substitute_fixed(_coefficient(self.den, self.n), lower, upper),
                 substitute_fixed(self.num, lower, upper)]
        if any(any(p.parameter_degrees()) for p in fixed):
            return False
        return free_dependence(self.den, lower, upper) == "box"


register_kind(UncertainPolynomial, ModelKind("parametric_polynomial", "parametric", "a polynomial in named parameters",
              "parametric", ("polynomial", "parameters"), member_json=named_member))
register_kind(ParametricPlantLoop, ModelKind("parametric_loop", "parametric", "a fixed controller around a plant in "
              "named parameters", "parametric", ("fixed_controller", "interval_plant", "parameters"),
              member_json=named_member))
register_kind(ParametricUDEDesign, ModelKind("parametric_ude", "parametric", "a UDE design in physical parameters",
              "parametric", ("plant", "reference", "controller", "parameters"), has_T=True, has_gains=True,
              analyses=COMMON | {"t_range", "synthesis"}, member_json=named_member))
