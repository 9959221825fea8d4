"""Polynomials in ``s`` whose coefficients are polynomials in named parameters.

``J s^2 + bs s + ks`` with uncertain ``J, bs, ks``; ``(J s^2 + bs s + ks)(tau s + 1)``
with an uncertain actuator lag.  Arithmetic is exact (:class:`fractions.Fraction`);
coefficients are lowest power of ``s`` first, as everywhere in the package.

The dependence on the parameters decides which exact test applies (see
:attr:`ParametricPolynomial.dependence`): a box of coefficients (Kharitonov,
GKT), a polytope (edge theorem), or multilinear / polynomial (mapping theorem,
:mod:`kharitonov_ude.analysis._mapping`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from collections.abc import Set as AbstractSet
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from numbers import Rational, Real

import numpy as np

from .._errors import SpecError
from .._validate import describe, exact_number

__all__ = ["ParametricPolynomial", "format_polynomial", "format_number", "check_names", "from_terms", "multiply_terms",
           "parametric_polynomial"]


#: Significant digits of the numbers in :meth:`ParametricPolynomial.to_text` and :func:`format_polynomial`.
TEXT_DIGITS = 12

Term = tuple[tuple[int, ...], Fraction]  # (exponent of each parameter, coefficient)
Coefficient = tuple[Term, ...]


def check_names(field: str, names) -> tuple[str, ...]:
    """Parameter names: distinct ASCII identifiers, none of them ``s``.

    Examples
    --------
    >>> check_names("parameters", ["J", "bs"])
    ('J', 'bs')
    """
    if isinstance(names, (str, bytes)) or not hasattr(names, "__iter__"):
        raise SpecError(field, f"expected a list of parameter names, got {describe(names)}")
    out = tuple(names)
    for name in out:
        if not isinstance(name, str) or not (name.isascii() and name.isidentifier()):
            raise SpecError(field, f"expected parameter names of letters, digits and _ (not starting with a digit), got {describe(name)}")
        if name == "s":
            raise SpecError(field, "'s' is the Laplace variable and cannot be a parameter name")
    if len(set(out)) != len(out):
        dup = next(n for n in out if out.count(n) > 1)
        raise SpecError(field, f"parameter {dup!r} is named twice")
    return out


def _normal_coefficient(field: str, value, d: int) -> Coefficient:
    """One coefficient (a number, a mapping or pairs ``exponents -> value``) as sorted non-zero terms."""
    if isinstance(value, (Real, Decimal, str)) and not isinstance(value, bool):
        c = exact_number(field, value)
        return (((0,) * d, c),) if c else ()
    items = value.items() if isinstance(value, Mapping) else value
    acc: dict[tuple[int, ...], Fraction] = {}
    try:
        for exps, c in items:
            exps = tuple(exps)
            if len(exps) != d or not all(isinstance(e, int) and not isinstance(e, bool) and e >= 0 for e in exps):
                raise SpecError(field, f"expected {d} non-negative integer exponents per term, got {exps!r}")
            acc[exps] = acc.get(exps, Fraction(0)) + exact_number(field, c)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, SpecError):
            raise
        raise SpecError(field, f"expected a number or pairs (exponents, value), got {describe(value)}") from None
    return tuple(sorted((e, c) for e, c in acc.items() if c))


def from_terms(names: tuple[str, ...], terms: Mapping[tuple[int, tuple[int, ...]], Fraction]) -> "ParametricPolynomial":
    """A polynomial from ``{(power of s, exponents): Fraction}`` over checked ``names``.

    For callers that built the terms themselves (the parser, the mapping
    test): nothing is validated, zero terms are dropped.
    """
    top = max((k for (k, _), c in terms.items() if c), default=0)
    coeffs: list[list[Term]] = [[] for _ in range(top + 1)]
    for (k, exps), c in terms.items():
        if c:
            coeffs[k].append((exps, c))
    p = object.__new__(ParametricPolynomial)
    object.__setattr__(p, "names", names)
    object.__setattr__(p, "coefficients", tuple(tuple(sorted(c)) for c in coeffs))
    return p


@dataclass(frozen=True)
class ParametricPolynomial:
    """``p(s, q) = sum_k c_k(q) s^k``, each ``c_k`` a polynomial in the parameters ``q``.

    Parameters
    ----------
    names : sequence of str
        The parameter names (identifiers other than ``s``), in the order used
        by exponent tuples, :meth:`evaluate` and :meth:`evaluate_batch`.
    coefficients : sequence
        ``coefficients[k]`` multiplies ``s**k`` (lowest power first).  Each is a
        number (a constant) or the terms of a polynomial in the parameters:
        a mapping or pairs ``(exponents, value)``, ``exponents`` one
        non-negative integer per name.  Values are exact: ints, Fractions, or
        floats taken as the rationals they represent.

    Attributes
    ----------
    names : tuple of str
    coefficients : tuple of tuple of (tuple of int, Fraction)
        Normalised: terms sorted, no zero terms, highest coefficient non-zero
        (the zero polynomial is one empty coefficient).

    See Also
    --------
    parse_polynomial : the same from text such as ``"J*s^2 + bs*s + ks"``.

    Examples
    --------
    ``J s^2 + 2 s + k``:

    >>> p = ParametricPolynomial(("J", "k"), [{(0, 1): 1}, 2, {(1, 0): 1}])
    >>> p.to_text()
    'J s^2 + 2 s + k'
    >>> p.evaluate({"J": 2, "k": 5})
    (Fraction(5, 1), Fraction(2, 1), Fraction(2, 1))
    >>> p.dependence
    'box'

    Arithmetic, for building a closed loop from its parts:

    >>> s, J, k = ParametricPolynomial.symbols(("J", "k"))
    >>> ((J * s + 1) * (s + k)).to_text()
    'J s^2 + (J k + 1) s + k'
    """

    names: tuple[str, ...]
    coefficients: tuple[Coefficient, ...]

    def __post_init__(self) -> None:
        names = check_names("names", self.names)
        coeffs = self.coefficients
        if isinstance(coeffs, (str, bytes, Mapping, AbstractSet)) or not hasattr(coeffs, "__iter__"):  # a set has no order
            raise SpecError("coefficients", f"expected a list of coefficients (lowest power first), got {describe(coeffs)}")
        normal = [_normal_coefficient(f"coefficients[{k}]", c, len(names)) for k, c in enumerate(coeffs)]
        while len(normal) > 1 and not normal[-1]:
            normal.pop()
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "coefficients", tuple(normal) if normal else ((),))

    # ------------------------------------------------------------------
    # constructors
    # ------------------------------------------------------------------

    @classmethod
    def from_coefficients(cls, coeffs, names=()) -> "ParametricPolynomial":
        """A polynomial with numeric coefficients (lowest power first), as a member of the class.

        Examples
        --------
        >>> ParametricPolynomial.from_coefficients([25, 12.25, 1.175, 0.005]).to_text()
        '0.005 s^3 + 1.175 s^2 + 12.25 s + 25'
        """
        if isinstance(coeffs, (str, bytes, Mapping, AbstractSet)) or not hasattr(coeffs, "__iter__"):  # a set has no order
            raise SpecError("coefficients", f"expected a list of numbers (lowest power first), got {describe(coeffs)}")
        values = list(coeffs)
        for i, c in enumerate(values):
            if isinstance(c, bool) or not isinstance(c, Real):
                raise SpecError(f"coefficients[{i}]", f"expected a number, got {describe(c)}")
        return cls(tuple(names), values)

    @classmethod
    def symbols(cls, names) -> tuple["ParametricPolynomial", ...]:
        """``(s, q_1, ..., q_d)`` as polynomials over ``names``, to build families by arithmetic.

        Examples
        --------
        >>> s, tau = ParametricPolynomial.symbols(["tau"])
        >>> (tau * s + 1).to_text()
        'tau s + 1'
        """
        names = check_names("names", names)
        d = len(names)
        zero = (0,) * d
        out = [from_terms(names, {(1, zero): Fraction(1)})]
        for j in range(d):
            e = tuple(int(i == j) for i in range(d))
            out.append(from_terms(names, {(0, e): Fraction(1)}))
        return tuple(out)

    @classmethod
    def from_sympy(cls, expr, s, parameters) -> "ParametricPolynomial":
        """A sympy expression, polynomial in ``s`` and the parameters, with rational coefficients.

        Parameters
        ----------
        expr : sympy expression (not a string: text goes to :func:`parse_polynomial`)
        s : sympy Symbol
            The Laplace variable.
        parameters : sequence of sympy Symbol
            The uncertain parameters; their names become :attr:`names`.

        Raises
        ------
        SpecError
            Not a polynomial in ``s`` and the parameters (``1/J``, ``sqrt(k)``,
            ``exp(s)``), other free symbols, complex or non-finite coefficients.

        Examples
        --------
        >>> import sympy as sp
        >>> s, J, b = sp.symbols("s J b")
        >>> ParametricPolynomial.from_sympy((J * s + b) * (s + 1), s, [J, b]).to_text()
        'J s^2 + (J + b) s + b'
        """
        try:
            import sympy as sp
        except ImportError:  # pragma: no cover - sympy is a dependency
            raise SpecError("expression", "from_sympy needs sympy") from None
        if isinstance(expr, str):
            raise SpecError("expression", "expected a sympy expression; parse text with parse_polynomial")
        if not isinstance(s, sp.Symbol):
            raise SpecError("s", f"expected a sympy Symbol, got {describe(s)}")
        params = list(parameters) if not isinstance(parameters, (str, sp.Basic)) else None
        if params is None or not all(isinstance(q, sp.Symbol) for q in params):
            raise SpecError("parameters", f"expected a list of sympy Symbols, got {describe(parameters)}")
        names = check_names("parameters", [q.name for q in params])
        if s in params:
            raise SpecError("parameters", f"{s.name!r} is the Laplace variable and cannot be a parameter")
        if isinstance(expr, Real) and not isinstance(expr, bool):
            expr = sp.Rational(*exact_number("expression", expr).as_integer_ratio())
        elif not isinstance(expr, sp.Basic):
            raise SpecError("expression", f"expected a sympy expression, got {describe(expr)}")
        extra = expr.free_symbols - set(params) - {s}
        if extra:
            raise SpecError("expression", f"has symbols other than {s.name} and the parameters: {', '.join(sorted(map(str, extra)))}")
        # Floats as the rationals they represent, before sympy rounds the rest into its float domain.
        expr = expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})
        try:
            poly = sp.Poly(sp.expand(expr), s, *params)
        except (sp.PolynomialError, sp.GeneratorsNeeded) as exc:
            raise SpecError("expression", f"is not a polynomial in {s.name} and the parameters ({type(exc).__name__})") from None
        dom = poly.domain
        if not (dom.is_ZZ or dom.is_QQ or dom.is_RR):
            raise SpecError("expression", f"has coefficients that are not real numbers (sympy domain {dom}); use rationals or floats")
        from .._validate import MAX_ORDER

        terms: dict = {}
        for monom, c in poly.terms():
            if not c.is_real or not c.is_finite:
                raise SpecError("expression", f"coefficient {c} is not a finite real number")
            value = Fraction(int(sp.Rational(c).p), int(sp.Rational(c).q))
            terms[(monom[0], tuple(monom[1:]))] = value
        if poly.degree(s) > MAX_ORDER + 1:
            raise SpecError("expression", f"degree {poly.degree(s)} in {s.name} is above the limit {MAX_ORDER + 1}")
        return from_terms(names, terms)

    # ------------------------------------------------------------------
    # structure
    # ------------------------------------------------------------------

    @property
    def degree(self) -> int:
        """Degree in ``s`` (of the polynomial in ``s`` and ``q``); 0 for constants and for zero."""
        return len(self.coefficients) - 1

    @property
    def is_zero(self) -> bool:
        return self.coefficients == ((),)

    def terms(self) -> dict[tuple[int, tuple[int, ...]], Fraction]:
        """All terms as ``{(power of s, parameter exponents): value}``.

        Examples
        --------
        >>> s, J = ParametricPolynomial.symbols(["J"])
        >>> (2 * J * s + 1).terms()
        {(0, (0,)): Fraction(1, 1), (1, (1,)): Fraction(2, 1)}
        """
        return {(k, e): c for k, coeff in enumerate(self.coefficients) for e, c in coeff}

    def parameter_degrees(self) -> tuple[int, ...]:
        """The highest power of each parameter.

        Examples
        --------
        >>> s, J, k = ParametricPolynomial.symbols(["J", "k"])
        >>> (J**2 * s + J * k).parameter_degrees()
        (2, 1)
        """
        out = [0] * len(self.names)
        for coeff in self.coefficients:
            for exps, _ in coeff:
                for j, e in enumerate(exps):
                    out[j] = max(out[j], e)
        return tuple(out)

    @property
    def dependence(self) -> str:
        """How the coefficients depend on the parameters.

        ``"box"``
            Affine, and each parameter appears in one coefficient at most: the
            coefficient vector ranges over an axis-parallel box (an interval
            polynomial).
        ``"affine"``
            Every coefficient affine in the parameters: a polytope of polynomials.
        ``"multilinear"``
            Affine in each parameter separately (products such as ``J tau``).
        ``"polynomial"``
            Some parameter appears with a power above 1.

        Examples
        --------
        >>> s, J, b, tau = ParametricPolynomial.symbols(["J", "b", "tau"])
        >>> [p.dependence for p in (J * s + b, J * s + J, J * tau * s + 1, J**2 * s + 1)]
        ['box', 'affine', 'multilinear', 'polynomial']
        """
        if any(e > 1 for e in self.parameter_degrees()):
            return "polynomial"
        if any(sum(exps) > 1 for coeff in self.coefficients for exps, _ in coeff):
            return "multilinear"
        seen = [0] * len(self.names)
        for coeff in self.coefficients:
            for j in {j for exps, _ in coeff for j, e in enumerate(exps) if e}:
                seen[j] += 1
        return "box" if all(n <= 1 for n in seen) else "affine"

    def affine_parts(self) -> tuple[tuple[Fraction, ...], tuple[tuple[Fraction, ...], ...]]:
        """``(p0, (p_1, ..., p_d))`` with ``p(s, q) = p0(s) + sum_j q_j p_j(s)`` (each lowest power first).

        Raises
        ------
        SpecError
            The dependence is multilinear or polynomial.

        Examples
        --------
        >>> s, a, b = ParametricPolynomial.symbols(["a", "b"])
        >>> p0, (pa, pb) = (s**2 + (a + b) * s + 3 * b).affine_parts()
        >>> [int(c) for c in p0], [int(c) for c in pa], [int(c) for c in pb]
        ([0, 0, 1], [0, 1, 0], [3, 1, 0])
        """
        if self.dependence not in ("box", "affine"):
            raise SpecError("polynomial", f"the coefficients are {self.dependence} in the parameters, not affine")
        d, n = len(self.names), len(self.coefficients)
        p0 = [Fraction(0)] * n
        parts = [[Fraction(0)] * n for _ in range(d)]
        for k, coeff in enumerate(self.coefficients):
            for exps, c in coeff:
                if not any(exps):
                    p0[k] += c
                else:
                    parts[exps.index(1)][k] += c
        return tuple(p0), tuple(tuple(p) for p in parts)

    # ------------------------------------------------------------------
    # evaluation
    # ------------------------------------------------------------------

    def _point(self, q) -> list[Fraction]:
        d = len(self.names)
        if isinstance(q, Mapping):
            unknown = [k for k in q if k not in self.names]
            if unknown:
                raise SpecError("q", f"unknown parameter {unknown[0]!r}; the parameters are {', '.join(self.names) or 'none'}")
            missing = [n for n in self.names if n not in q]
            if missing:
                raise SpecError("q", f"missing a value for {missing[0]!r}")
            return [exact_number(f"q.{n}", q[n]) for n in self.names]
        if isinstance(q, (str, bytes)) or not hasattr(q, "__len__"):
            raise SpecError("q", f"expected a mapping name -> value or a list of {d} numbers, got {describe(q)}")
        if len(q) != d:
            raise SpecError("q", f"expected {d} parameter values ({', '.join(self.names)}), got {len(q)}")
        return [exact_number(f"q[{j}]", v) for j, v in enumerate(q)]

    def evaluate(self, q) -> tuple[Fraction, ...]:
        """The coefficients at one parameter point, exactly (lowest power first).

        Parameters
        ----------
        q : mapping name -> number, or sequence of number in the order of :attr:`names`
            Floats are taken as the rationals they represent.

        Examples
        --------
        >>> s, J = ParametricPolynomial.symbols(["J"])
        >>> (J * s + 1).evaluate([Fraction(1, 3)])
        (Fraction(1, 1), Fraction(1, 3))
        """
        x = self._point(q)
        out = []
        for coeff in self.coefficients:
            total = Fraction(0)
            for exps, c in coeff:
                for v, e in zip(x, exps):
                    if e:
                        c = c * v**e
                total += c
            out.append(total)
        return tuple(out)

    def evaluate_batch(self, Q) -> np.ndarray:
        """The coefficients at many parameter points, in floats, vectorised.

        Parameters
        ----------
        Q : array_like, shape (N, d)
            One point per row, columns in the order of :attr:`names`.

        Returns
        -------
        ndarray, shape (N, degree + 1)
            Lowest power first.

        Examples
        --------
        >>> s, J = ParametricPolynomial.symbols(["J"])
        >>> (J * s**2 + 2).evaluate_batch([[1.0], [3.0]])
        array([[2., 0., 1.],
               [2., 0., 3.]])
        """
        d = len(self.names)
        try:
            Q = np.asarray(Q, dtype=float)
        except (TypeError, ValueError):
            raise SpecError("Q", f"expected an (N, {d}) array of numbers, got {describe(Q)}") from None
        if Q.ndim == 1 and d == 1:
            Q = Q[:, None]
        if Q.ndim != 2 or Q.shape[1] != d:
            raise SpecError("Q", f"expected an (N, {d}) array of parameter points, got shape {Q.shape}")
        monomials = sorted({exps for coeff in self.coefficients for exps, _ in coeff})
        index = {e: i for i, e in enumerate(monomials)}
        C = np.zeros((len(monomials), len(self.coefficients)))
        for k, coeff in enumerate(self.coefficients):
            for exps, c in coeff:
                C[index[exps], k] = float(c)
        if not monomials:
            return np.zeros((Q.shape[0], len(self.coefficients)))
        E = np.array(monomials, dtype=int).reshape(len(monomials), d)
        with np.errstate(over="ignore", invalid="ignore"):
            V = np.prod(Q[:, None, :] ** E[None, :, :], axis=2) if d else np.ones((Q.shape[0], 1))
            return V @ C

    # ------------------------------------------------------------------
    # arithmetic
    # ------------------------------------------------------------------

    def _lift(self, other) -> tuple[tuple[str, ...], dict, dict] | None:
        """Both operands' terms over the union of their names (self's first)."""
        if isinstance(other, ParametricPolynomial):
            names = self.names + tuple(n for n in other.names if n not in self.names)
            return names, _widen(self, names), _widen(other, names)
        if isinstance(other, Real) and not isinstance(other, bool):
            c = exact_number("operand", other)
            zero = (0,) * len(self.names)
            return self.names, self.terms(), ({(0, zero): c} if c else {})
        return None

    def __add__(self, other):
        lifted = self._lift(other)
        if lifted is None:
            return NotImplemented
        names, a, b = lifted
        out = dict(a)
        for key, c in b.items():
            out[key] = out.get(key, Fraction(0)) + c
        return from_terms(names, out)

    __radd__ = __add__

    def __neg__(self):
        return from_terms(self.names, {key: -c for key, c in self.terms().items()})

    def __pos__(self):
        return self

    def __sub__(self, other):
        lifted = self._lift(other)
        if lifted is None:
            return NotImplemented
        names, a, b = lifted
        out = dict(a)
        for key, c in b.items():
            out[key] = out.get(key, Fraction(0)) - c
        return from_terms(names, out)

    def __rsub__(self, other):
        return (-self).__add__(other)

    def __mul__(self, other):
        lifted = self._lift(other)
        if lifted is None:
            return NotImplemented
        names, a, b = lifted
        return from_terms(names, multiply_terms(a, b))

    __rmul__ = __mul__

    def __truediv__(self, other):
        if isinstance(other, ParametricPolynomial) or isinstance(other, bool) or not isinstance(other, Real):
            return NotImplemented
        c = exact_number("divisor", other)
        if c == 0:
            raise ZeroDivisionError("division of a polynomial by zero")
        return from_terms(self.names, {key: v / c for key, v in self.terms().items()})

    def __pow__(self, k):
        if isinstance(k, bool) or not isinstance(k, int) or k < 0:
            return NotImplemented
        result = from_terms(self.names, {(0, (0,) * len(self.names)): Fraction(1)})
        base = self
        while k:
            if k & 1:
                result = result * base
            k >>= 1
            if k:
                base = base * base
        return result

    # ------------------------------------------------------------------
    # text
    # ------------------------------------------------------------------

    def to_text(self, digits: int = TEXT_DIGITS) -> str:
        """Textbook notation, highest power first: ``'J tau s^3 + (J + bs tau) s^2 + ks'``.

        Numbers are short decimals (``digits`` significant digits; integers
        in full).  The text is read back by :func:`parse_polynomial` (exactly
        when every number is a short decimal).

        Examples
        --------
        >>> ParametricPolynomial.from_coefficients([1, -1, 0, 2]).to_text()
        '2 s^3 - s + 1'
        """
        parts: list[tuple[str, str]] = []  # (sign, body)
        for k in range(len(self.coefficients) - 1, -1, -1):
            coeff = self.coefficients[k]
            if not coeff:
                continue
            power = "" if k == 0 else ("s" if k == 1 else f"s^{k}")
            ordered = sorted(coeff, key=lambda t: t[0], reverse=True)
            if len(ordered) == 1 or k == 0:
                for exps, c in ordered:
                    parts.append(_term_text(c, self._monomial(exps), power, digits))
            else:
                inner = [_term_text(c, self._monomial(e), "", digits) for e, c in ordered]
                sign = "-" if all(sg == "-" for sg, _ in inner) else "+"
                if sign == "-":  # -(J + 2) s rather than (-J - 2) s
                    inner = [("+", body) for _, body in inner]
                body = _join(inner)
                parts.append((sign, f"({body}) {power}"))
        return _join(parts) if parts else "0"

    def _monomial(self, exps: tuple[int, ...]) -> str:
        return " ".join(n if e == 1 else f"{n}^{e}" for n, e in zip(self.names, exps) if e)

    def __str__(self) -> str:
        return self.to_text()

    def to_dict(self) -> dict:
        """JSON form: names and, per power of s (lowest first), the terms with exact values as strings.

        Examples
        --------
        >>> s, J = ParametricPolynomial.symbols(["J"])
        >>> (J * s + Fraction(1, 3)).to_dict()
        {'names': ['J'], 'coefficients': [[[[0], '1/3']], [[[1], '1']]], 'text': 'J s + 0.333333333333'}
        """
        return {
            "names": list(self.names),
            "coefficients": [[[list(e), str(c)] for e, c in coeff] for coeff in self.coefficients],
            "text": self.to_text(),
        }


def parametric_polynomial(field: str, value) -> "ParametricPolynomial":
    """``value`` if it is a :class:`ParametricPolynomial`, else a one-line SpecError naming ``field``.

    Examples
    --------
    >>> parametric_polynomial("polynomial", "s + a")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: polynomial: expected a ParametricPolynomial, got the string 's + a'
    """
    if not isinstance(value, ParametricPolynomial):
        raise SpecError(field, f"expected a ParametricPolynomial, got {describe(value)}")
    return value


def multiply_terms(a: Mapping, b: Mapping) -> dict:
    """Product of two term dictionaries ``{(power of s, exponents): value}`` over the same names."""
    out: dict = {}
    for (ka, ea), ca in a.items():
        for (kb, eb), cb in b.items():
            key = (ka + kb, tuple(x + y for x, y in zip(ea, eb)))
            out[key] = out.get(key, Fraction(0)) + ca * cb
    return out


def _widen(p: ParametricPolynomial, names: tuple[str, ...]) -> dict:
    if p.names == names:
        return p.terms()
    where = [names.index(n) for n in p.names]
    out = {}
    for (k, exps), c in p.terms().items():
        e = [0] * len(names)
        for j, x in zip(where, exps):
            e[j] = x
        out[(k, tuple(e))] = c
    return out


def format_number(x, digits: int = TEXT_DIGITS) -> str:
    """A short decimal: integers in full (below 10^15), others to ``digits`` significant digits.

    Examples
    --------
    >>> format_number(Fraction(1, 8)), format_number(25.0), format_number(1e-7), format_number(2.0**70)
    ('0.125', '25', '1e-07', '1.18059162072e+21')
    >>> format_number(-3 * 10**400)
    '-3e+400'
    """
    if isinstance(x, Fraction) and x.denominator == 1 and abs(x.numerator) < 10**15:
        return str(x.numerator)
    if isinstance(x, int) and not isinstance(x, bool) and abs(x) < 10**15:
        return str(x)
    try:
        f = float(x)
    except OverflowError:  # an exact number beyond the float range (10**400): from its own digits
        from decimal import Context, Decimal

        q = Fraction(x)
        return format(Context(prec=digits).divide(Decimal(q.numerator), Decimal(q.denominator)).normalize(), "g")
    if f.is_integer() and abs(f) < 1e15:
        return str(int(f))
    return format(f, f".{digits}g")


def _term_text(c: Fraction, monomial: str, power: str, digits: int) -> tuple[str, str]:
    sign = "-" if c < 0 else "+"
    c = abs(c)
    factors = [f for f in (monomial, power) if f]
    if c != 1 or not factors:
        factors.insert(0, format_number(c, digits))
    return sign, " ".join(factors)


def _join(parts: list[tuple[str, str]]) -> str:
    text = ("-" if parts[0][0] == "-" else "") + parts[0][1]
    for sign, body in parts[1:]:
        text += f" {sign} {body}"
    return text


def format_polynomial(coeffs, digits: int = TEXT_DIGITS, var: str = "s") -> str:
    """Textbook text of a numeric polynomial given lowest power first: ``'0.005 s^3 + 1.175 s^2 + 25'``.

    Parameters
    ----------
    coeffs : sequence of number
        Lowest power first (ints, floats or Fractions).
    digits : int
        Significant digits of non-integer numbers.
    var : str
        The variable's name.

    Examples
    --------
    >>> format_polynomial([25, 12.25, 1.175, 0.005])
    '0.005 s^3 + 1.175 s^2 + 12.25 s + 25'
    >>> format_polynomial([0, -1, 0.5], var="T")
    '0.5 T^2 - T'
    >>> format_polynomial([0, 0])
    '0'
    """
    if isinstance(coeffs, (str, bytes, Mapping, AbstractSet)) or not hasattr(coeffs, "__iter__"):  # a set has no order
        raise SpecError("coefficients", f"expected a list of numbers (lowest power first), got {describe(coeffs)}")
    values = list(coeffs)
    parts = []
    for k in range(len(values) - 1, -1, -1):
        c = values[k]
        if isinstance(c, bool) or not isinstance(c, Real):
            raise SpecError(f"coefficients[{k}]", f"expected a number, got {describe(c)}")
        if not isinstance(c, Rational) and not math.isfinite(float(c)):
            raise SpecError(f"coefficients[{k}]", f"expected a finite number, got {float(c)!r}")
        if c == 0:
            continue
        power = "" if k == 0 else (var if k == 1 else f"{var}^{k}")
        sign = "-" if c < 0 else "+"
        mag = -c if c < 0 else c
        body = power if (mag == 1 and power) else " ".join(f for f in (format_number(mag, digits), power) if f)
        parts.append((sign, body))
    return _join(parts) if parts else "0"
