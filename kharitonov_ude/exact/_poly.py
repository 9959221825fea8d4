"""The one exact polynomial kernel of the package.

A polynomial is a tuple of exact numbers (:class:`fractions.Fraction`, or
``int`` for integer polynomials), lowest power first: ``p[i]`` multiplies
``s**i`` (``../shared/DESIGN.md``).  The zero polynomial is ``()``; results are
not trimmed unless the function says so.  The functions also accept lists
and return tuples (except :func:`trim` and :func:`pad`, which keep the
sequence type), and they keep ``int`` coefficients ``int``: the integer
polynomials of root isolation take the same paths as the rational ones.

Plain tuples with functions rather than a class: the hot paths (candidate
polynomials of the one-parameter ranges, the exact segment test) build many
short polynomials, and a tuple is the cheapest to build, hash and compare
(measured: 7 Fractions into a tuple 81 ns, into a frozen slotted dataclass
around the tuple 431 ns, into a tuple subclass 199 ns).

Numbers enter through :func:`to_fraction` (the one number-to-Fraction
conversion: ints, floats as the binary rationals they are, Fractions,
Decimals and decimal strings exactly) and leave through :func:`to_float`
(overflow-safe).  Polynomials in two variables, ``a[i][k]`` multiplying
``s^i T^k``, are tuples of such polynomials (:func:`bivariate_mul`, ...).
"""

from __future__ import annotations

import itertools
import math
import re
from decimal import Decimal
from fractions import Fraction
from numbers import Rational, Real

from .._errors import SpecError, describe, shorten

__all__ = [
    "Poly",
    "to_fraction",
    "exact_poly",
    "trim",
    "pad",
    "poly_add",
    "poly_sub",
    "poly_mul",
    "poly_scale",
    "poly_eval",
    "poly_shift",
    "poly_compose",
    "bilinear_image",
    "denominator_lcm",
    "scaled_integers",
    "from_scaled_integers",
    "integer_content",
    "to_float",
    "to_floats",
    "bivariate_mul",
    "bivariate_sub",
    "bivariate_pad",
    "bivariate_at",
    "box_corners",
    "MAX_CORNER_PARAMETERS",
]

#: The one polynomial type: a tuple of Fractions (or ints), lowest power first.
Poly = tuple

_ZERO = Fraction(0)


def _zero_like(x, y=0):
    """A zero of the type ``x + y`` has, without Fraction arithmetic (about a microsecond each)."""
    tx, ty = type(x), type(y)
    if tx is int and ty is int:
        return 0
    if (tx is Fraction or tx is int) and (ty is Fraction or ty is int):
        return _ZERO
    return x * 0 + y * 0


# ----------------------------------------------------------------------------
# numbers
# ----------------------------------------------------------------------------


#: A decimal as text (what a decimal string must look like): no names, no code, no ``1/3``.
_DECIMAL_TEXT = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
#: Decimal exponents beyond these are refused (10**n of a huge n would take forever to build).
_LARGEST_EXPONENT, _SMALLEST_EXPONENT = 308, -4000
def _from_decimal(field: str, value: Decimal) -> Fraction:
    if not value.is_finite():
        raise SpecError(field, f"expected a finite number, got {float(value)!r}")
    if value and value.adjusted() > _LARGEST_EXPONENT:
        raise SpecError(field, "expected a number of magnitude below 1.8e308 (the float range), got "
                        f"{shorten(str(value))}")
    if value and value.adjusted() < _SMALLEST_EXPONENT:
        raise SpecError(field, f"expected a number of magnitude above 1e{_SMALLEST_EXPONENT}, got "
                        f"{shorten(str(value))}")
    return Fraction(value)


def to_fraction(value, field: str = "value") -> Fraction:
    """A finite real number as the exact rational it is: the one number-to-Fraction conversion.

    An ``int`` or ``Fraction`` is itself; a float (Python or numpy) the
    binary rational it represents, not rounded to a decimal (``0.1`` is
    ``3602879701896397/36028797018963968``), and a float subclass that knows
    its exact value through ``as_integer_ratio`` that value; a
    :class:`decimal.Decimal` or a decimal string (``"0.1"``, ``"-2.5e-3"``)
    the decimal it spells.

    Parameters
    ----------
    value : int, float, Fraction, Decimal, str or numpy scalar
    field : str
        Names the value in the error message.

    Raises
    ------
    SpecError
        A boolean, nan or inf, a string that is not a decimal (``"1/3"``,
        ``"nan"``), a decimal beyond the float range, or anything else.

    Examples
    --------
    >>> to_fraction(0.5), to_fraction(3), to_fraction("0.1"), to_fraction(Decimal("2.50"))
    (Fraction(1, 2), Fraction(3, 1), Fraction(1, 10), Fraction(5, 2))
    >>> to_fraction(0.1) == Fraction(1, 10)
    False
    >>> to_fraction(float("inf"), "T")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: T: expected a finite number, got inf
    """
    t = type(value)
    if t is Fraction:
        return value
    if t is int:
        return Fraction(value)
    if isinstance(value, float):  # also numpy float64 and float subclasses that keep an exact value
        if not math.isfinite(value):
            raise SpecError(field, f"expected a finite number, got {float(value)!r}")
        return Fraction(value)
    if isinstance(value, bool):
        raise SpecError(field, f"expected a number, got {describe(value)}")
    if isinstance(value, Fraction):
        return value
    if isinstance(value, Rational):  # numpy integers, other rationals
        return Fraction(int(value.numerator), int(value.denominator))
    if isinstance(value, Decimal):
        return _from_decimal(field, value)
    if isinstance(value, str):
        text = value.strip()
        if not re.fullmatch(_DECIMAL_TEXT, text, re.ASCII):
            raise SpecError(field, f"expected a number, got {describe(value)}")
        return _from_decimal(field, Decimal(text))
    if isinstance(value, Real):  # numpy float32 and other reals
        x = float(value)
        if not math.isfinite(x):
            raise SpecError(field, f"expected a finite number, got {x!r}")
        return Fraction(x)
    raise SpecError(field, f"expected a number, got {describe(value)}")


def exact_poly(coeffs, field: str = "coefficients") -> Poly:
    """Numbers as an exact polynomial: a tuple of Fractions (not trimmed), via :func:`to_fraction`.

    Examples
    --------
    >>> exact_poly([1, 0.5, "0.25"])
    (Fraction(1, 1), Fraction(1, 2), Fraction(1, 4))
    """
    out = []
    for i, c in enumerate(coeffs):
        t = type(c)
        if t is Fraction:
            out.append(c)
        elif t is int:
            out.append(Fraction(c))
        elif t is float and c - c == 0:  # finite (inf - inf and nan - nan are nan)
            out.append(Fraction(c))
        else:  # the field name is built only here: this is the hot path of every exact member
            out.append(to_fraction(c, f"{field}[{i}]"))
    return tuple(out)


def to_float(x) -> float:
    """``float(x)`` for an exact number, ``+-inf`` where it overflows (instead of raising).

    Examples
    --------
    >>> to_float(Fraction(1, 4)), to_float(10**400), to_float(-10**400)
    (0.25, inf, -inf)
    """
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


def to_floats(p) -> tuple[float, ...]:
    """The coefficients of an exact polynomial as floats, ``+-inf`` where they overflow.

    Examples
    --------
    >>> to_floats((Fraction(1, 2), 10**400))
    (0.5, inf)
    """
    try:
        return tuple(float(c) for c in p)
    except OverflowError:
        return tuple(to_float(c) for c in p)


# ----------------------------------------------------------------------------
# arithmetic
# ----------------------------------------------------------------------------


def trim(p):
    """``p`` without trailing (highest-power) zeros; the same sequence type as ``p``.

    Examples
    --------
    >>> trim((1, 2, 0, 0)), trim([0, 0]), trim(())
    ((1, 2), [], ())
    """
    n = len(p)
    while n and p[n - 1] == 0:
        n -= 1
    return p[:n]


def pad(p, n: int):
    """``p`` with zeros appended (or trailing zeros dropped) to length ``n``; the same sequence type.

    Raises
    ------
    ValueError
        ``p`` has a non-zero coefficient at a power ``>= n``.

    Examples
    --------
    >>> pad((1, 2), 4), pad([1, 2, 0], 2)
    ((1, 2, 0, 0), [1, 2])
    """
    if len(p) > n:
        if any(p[n:]):
            raise ValueError(f"pad: degree {len(trim(p)) - 1} does not fit in length {n}")
        return p[:n]
    tail = [_zero_like(p[0]) if p else 0] * (n - len(p))
    return p + (tuple(tail) if isinstance(p, tuple) else type(p)(tail))


def poly_add(*polys) -> Poly:
    """The sum of polynomials.

    Examples
    --------
    >>> poly_add((1, 2), (0, 0, 3), (Fraction(1, 2),))
    (Fraction(3, 2), 2, 3)
    """
    if len(polys) == 2:
        a, b = polys
        if len(a) < len(b):
            a, b = b, a
        out = list(a)
        for i, c in enumerate(b):
            out[i] += c
        return tuple(out)
    n = max((len(p) for p in polys), default=0)
    out = [0] * n
    for p in polys:
        for i, c in enumerate(p):
            out[i] += c
    return tuple(out)


def poly_sub(a, b) -> Poly:
    """``a - b``.

    Examples
    --------
    >>> poly_sub((1, 2, 3), (1, 1))
    (0, 1, 3)
    """
    out = list(a) + [0] * (len(b) - len(a))
    for i, c in enumerate(b):
        out[i] -= c
    return tuple(out)


def poly_mul(a, b) -> Poly:
    """The product of two polynomials (``()`` when either is ``()``).

    Examples
    --------
    >>> poly_mul((1, 1), (1, 1))
    (1, 2, 1)
    >>> poly_mul((Fraction(1, 2), 0), (2, 0))
    (Fraction(1, 1), Fraction(0, 1), Fraction(0, 1))
    """
    if not a or not b:
        return ()
    out = [_zero_like(a[0], b[0])] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if x:
            for j, y in enumerate(b):
                if y:
                    out[i + j] += x * y
    return tuple(out)


def poly_scale(c, p) -> Poly:
    """``c p``.

    Examples
    --------
    >>> poly_scale(Fraction(1, 2), (1, 4))
    (Fraction(1, 2), Fraction(2, 1))
    """
    return tuple(c * x for x in p)


def poly_eval(p, x):
    """``p(x)`` by Horner's rule, exact for exact ``p`` and ``x`` (``0`` for ``()``).

    Examples
    --------
    >>> poly_eval((1, 2, 1), Fraction(1, 2))
    Fraction(9, 4)
    """
    v = 0
    for c in reversed(p):
        v = v * x + c
    return v


def poly_shift(p, a) -> Poly:
    """The coefficients of ``p(s + a)`` (Taylor shift, ``O(deg^2)`` additions).

    Examples
    --------
    ``(s + 1)^2`` at ``s - 1`` is ``s^2``:

    >>> poly_shift((1, 2, 1), -1)
    (0, 0, 1)
    >>> poly_shift((Fraction(1, 8), Fraction(3, 4), Fraction(3, 2), 1), Fraction(-1, 2))  # (s + 1/2)^3 -> s^3
    (Fraction(0, 1), Fraction(0, 1), Fraction(0, 1), 1)
    """
    q = list(p)
    m = len(q) - 1
    if a:
        for i in range(m):
            for j in range(m - 1, i - 1, -1):
                q[j] += a * q[j + 1]
    return tuple(q)


def poly_compose(p, q) -> Poly:
    """The coefficients of ``p(q(s))`` (Horner's rule on polynomials).

    Examples
    --------
    >>> poly_compose((0, 0, 1), (1, 1))  # (1 + s)^2
    (1, 2, 1)
    >>> poly_compose((5,), (1, 1)), poly_compose((), (1, 1))
    ((5,), ())
    """
    out: tuple = ()
    for c in reversed(p):
        out = poly_add(poly_mul(out, q), (c,))
    return out


def bilinear_image(p, degree: int | None = None) -> Poly:
    """``(1 - s)^n p((1 + s)/(1 - s))``, ``n = degree`` (default ``len(p) - 1``).

    ``p`` has all its roots in the open unit disc iff the image is Hurwitz of
    degree ``n``; its leading coefficient is ``(-1)^n p(-1)`` and its constant
    ``p(1)``.  The map is linear in the coefficients: segments stay segments.

    Examples
    --------
    >>> bilinear_image((0, 0, 1))  # z^2 -> (1 + s)^2
    (1, 2, 1)
    >>> bilinear_image((Fraction(1, 4), 0, 1))
    (Fraction(5, 4), Fraction(3, 2), Fraction(5, 4))
    """
    n = len(p) - 1 if degree is None else degree
    out: tuple = (0,) * (n + 1)
    plus, minus = (1, 1), (1, -1)
    # powers of (1 + s) and (1 - s), built once
    pp, mp = [(1,)], [(1,)]
    for _ in range(n):
        pp.append(poly_mul(pp[-1], plus))
        mp.append(poly_mul(mp[-1], minus))
    for i, c in enumerate(p):
        if c:
            out = poly_add(out, poly_scale(c, poly_mul(pp[i], mp[n - i])))
    return out


# ----------------------------------------------------------------------------
# denominators, integers
# ----------------------------------------------------------------------------


def denominator_lcm(values) -> int:
    """The least common multiple of the denominators of exact numbers (``1`` for none).

    Examples
    --------
    >>> denominator_lcm([Fraction(1, 4), Fraction(5, 6), 3])
    12
    """
    den = 1
    for x in values:
        d = x.denominator
        if d != 1:
            den = den * d // math.gcd(den, d)
    return den


def integer_content(ints) -> int:
    """The gcd of integer coefficients (``0`` for the zero polynomial).

    Examples
    --------
    >>> integer_content((4, -6, 10))
    2
    """
    return math.gcd(*ints) if ints else 0


def scaled_integers(p, primitive: bool = False) -> tuple[tuple[int, ...], Fraction]:
    """``(ints, scale)`` with ``p = scale * ints``, ``ints`` integers, ``scale > 0`` rational.

    Without ``primitive`` the scale is ``1 / lcm(denominators)``; with it the
    content is divided out too (``ints`` coprime; their signs are kept).

    Examples
    --------
    >>> scaled_integers((Fraction(1, 2), Fraction(1, 3)))
    ((3, 2), Fraction(1, 6))
    >>> scaled_integers((Fraction(2, 3), Fraction(4, 3)), primitive=True)
    ((1, 2), Fraction(2, 3))
    """
    den = denominator_lcm(p)
    ints = tuple(int(c * den) for c in p) if den != 1 else tuple(int(c) for c in p)
    scale = Fraction(1, den)
    if primitive:
        g = integer_content(ints)
        if g > 1:
            ints = tuple(c // g for c in ints)
            scale *= g
    return ints, scale


def from_scaled_integers(ints, scale=1) -> Poly:
    """``scale * ints`` as Fractions: the inverse of :func:`scaled_integers`.

    Examples
    --------
    >>> from_scaled_integers(*scaled_integers((Fraction(1, 2), Fraction(1, 3))))
    (Fraction(1, 2), Fraction(1, 3))
    """
    scale = scale if type(scale) is Fraction else to_fraction(scale, "scale")
    return tuple(scale * c for c in ints)


# ----------------------------------------------------------------------------
# polynomials in two variables: a[i][k] multiplies s^i T^k
# ----------------------------------------------------------------------------


def bivariate_mul(a, b) -> tuple[Poly, ...]:
    """The product of two polynomials in ``(s, T)`` given as rows ``a[i][k]`` (``s^i T^k``).

    Every row of the product has the same length (zeros padded).

    Examples
    --------
    ``(1 + T s)(1 + T s) = 1 + 2 T s + T^2 s^2``:

    >>> bivariate_mul(((1,), (0, 1)), ((1,), (0, 1)))
    ((1, 0, 0), (0, 2, 0), (0, 0, 1))
    """
    w = max(len(r) for r in a) + max(len(r) for r in b) - 1
    out = [[0] * w for _ in range(len(a) + len(b) - 1)]
    for i, ra in enumerate(a):
        for k, x in enumerate(ra):
            if x:
                for j, rb in enumerate(b):
                    row = out[i + j]
                    for l, y in enumerate(rb):
                        if y:
                            row[k + l] += x * y
    return tuple(tuple(r) for r in out)


def bivariate_sub(a, b) -> tuple[Poly, ...]:
    """``a - b`` for polynomials in ``(s, T)`` (rows padded to one length).

    Examples
    --------
    >>> bivariate_sub(((1, 2), (3,)), ((1,),))
    ((0, 2), (3, 0))
    """
    n = max(len(a), len(b))
    w = max(len(r) for r in list(a) + list(b))
    out = [[0] * w for _ in range(n)]
    for i, r in enumerate(a):
        for k, x in enumerate(r):
            out[i][k] += x
    for i, r in enumerate(b):
        for k, x in enumerate(r):
            out[i][k] -= x
    return tuple(tuple(r) for r in out)


def bivariate_pad(a, m: int) -> tuple[Poly, ...]:
    """The first ``m`` rows of ``a`` (zero rows appended), every row of one length.

    Examples
    --------
    >>> bivariate_pad(((1,), (2, 3)), 3)
    ((1, 0), (2, 3), (0, 0))
    """
    w = max(len(r) for r in a)
    rows = [tuple(r) + (0,) * (w - len(r)) for r in a[:m]]
    return tuple(rows) + ((0,) * w,) * (m - len(rows))


def bivariate_at(a, T) -> Poly:
    """The polynomial in ``s`` at a value of the second variable: ``sum_k a[i][k] T^k``.

    Examples
    --------
    >>> bivariate_at(((1, 1), (0, 2)), Fraction(1, 2))
    (Fraction(3, 2), Fraction(1, 1))
    """
    return tuple(poly_eval(r, T) for r in a)


# ----------------------------------------------------------------------------
# boxes
# ----------------------------------------------------------------------------


#: Most uncertain parameters whose box corners :func:`box_corners` lists (2^20, about a million).
MAX_CORNER_PARAMETERS = 20


def box_corners(box) -> list[list]:
    """The corners of a box of ``(lo, hi)`` pairs: each parameter with ``lo != hi`` at either end (a fixed
    one stays), the first free parameter varying slowest.

    The one corner enumerator of the package: the order is the binary count
    over the free parameters, which the edge lists (corner ``a`` to ``a | bit``)
    rely on.

    Examples
    --------
    >>> box_corners([(0, 1), (5, 5), (2, 3)])
    [[0, 5, 2], [0, 5, 3], [1, 5, 2], [1, 5, 3]]
    """
    free = [j for j, (lo, hi) in enumerate(box) if lo != hi]
    if len(free) > MAX_CORNER_PARAMETERS:  # a backstop: each analysis has its own, lower limit
        raise SpecError("parameters", f"{len(free)} uncertain parameters make 2^{len(free)} box corners; "
                        f"at most 2^{MAX_CORNER_PARAMETERS} are enumerated")
    out = []
    for bits in itertools.product((0, 1), repeat=len(free)):
        q = [lo for lo, _ in box]
        for bit, j in zip(bits, free):
            q[j] = box[j][1] if bit else box[j][0]
        out.append(q)
    return out
