"""A safe parser for polynomials written as text: ``"J*s^2 + bs*s + ks"``, ``"(s + 5)^3"``.

Nothing is evaluated: a small recursive-descent parser reads numbers,
parameter names, ``s``, ``+ - *``, unary minus, ``^`` or ``**`` with a
non-negative integer exponent, parentheses and division by a number, and
multiplies out exactly (:class:`fractions.Fraction`; ``0.1`` is ``1/10`` as
written).  A factor written right after another one is multiplied
(``2 s``, ``J tau s^3``, ``(s + 1)(s + 2)``), so the textbook text of
:meth:`ParametricPolynomial.to_text` reads back.

Grammar (``*`` and implicit products bind tighter than ``+ -``; ``^`` tighter
than unary minus, so ``-s^2`` is ``-(s^2)``)::

    expr     := term (('+' | '-') term)*
    term     := unary (('*' | '/') unary | power)*     a bare power: implicit product
    unary    := ('+' | '-')* power
    power    := primary (('^' | '**') exponent)?
    primary  := NUMBER | NAME | '(' expr ')'
    exponent := INTEGER | '(' INTEGER ')'

Every limit below is checked before the work it guards is done, so hostile
input is refused in milliseconds with one :class:`SpecError` line.
"""

from __future__ import annotations

import difflib
import math
import sys
from fractions import Fraction

from .._errors import SpecError
from .._validate import MAX_ORDER, describe
from ..exact._poly import denominator_lcm
from ..families._parametric import ParametricPolynomial, from_terms, check_names

__all__ = [
    "parse_polynomial",
    "MAX_LENGTH",
    "MAX_NESTING",
    "MAX_DIGITS",
    "MAX_DEGREE",
    "MAX_PARAMETER_DEGREE",
    "MAX_TERMS",
    "MAX_WORK",
    "MAX_NUMBER_DIGITS",
]

#: Longest expression accepted, in characters.
MAX_LENGTH = 10_000
#: Deepest nesting of parentheses.
MAX_NESTING = 50
#: Most digits in one number.
MAX_DIGITS = 300
#: Highest degree in ``s`` (that of ``Pc`` for a plant of order ``MAX_ORDER``).
MAX_DEGREE = MAX_ORDER + 1
#: Highest power of any one parameter.
MAX_PARAMETER_DEGREE = MAX_ORDER + 1
#: Most terms (monomials in ``s`` and the parameters) in any intermediate result.
MAX_TERMS = 20_000
#: Most products of two terms while multiplying out one expression.
MAX_WORK = 100_000
#: Most digits of a numerator or denominator while multiplying out (exact
#: arithmetic on longer numbers would be slow, not wrong).
MAX_NUMBER_DIGITS = 2000
MAX_BITS = int(MAX_NUMBER_DIGITS * math.log2(10)) + 1

_FLOAT_MAX = Fraction(sys.float_info.max)
_FLOAT_MIN = Fraction(sys.float_info.min)  # smallest normal float

_SPACE = " \t\r\n"
_OPS = "+-*/^()"
_DIGITS = "0123456789"
_NAME_START = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_"
_NAME_REST = _NAME_START + _DIGITS


class _Tok:
    __slots__ = ("kind", "text", "col")

    def __init__(self, kind: str, text: str, col: int) -> None:
        self.kind, self.text, self.col = kind, text, col


def _number_end(text: str, i: int) -> int:
    """End of the number starting at ``i``: ``12``, ``1.5``, ``.5``, ``1.``, ``2e-3``."""
    n = len(text)
    while i < n and text[i] in _DIGITS:
        i += 1
    if i < n and text[i] == ".":
        i += 1
        while i < n and text[i] in _DIGITS:
            i += 1
    if i < n and text[i] in "eE":  # an exponent only if digits follow: "2e" is 2 times e
        j = i + 1
        if j < n and text[j] in "+-":
            j += 1
        if j < n and text[j] in _DIGITS:
            while j < n and text[j] in _DIGITS:
                j += 1
            i = j
    return i


def _tokens(text: str) -> list[_Tok]:
    out, i, n = [], 0, len(text)
    while i < n:
        ch = text[i]
        if ch in _SPACE:
            i += 1
        elif ch in _DIGITS or (ch == "." and i + 1 < n and text[i + 1] in _DIGITS):
            j = _number_end(text, i)
            out.append(_Tok("num", text[i:j], i + 1))
            i = j
        elif ch in _NAME_START:
            j = i + 1
            while j < n and text[j] in _NAME_REST:
                j += 1
            out.append(_Tok("name", text[i:j], i + 1))
            i = j
        elif text.startswith("**", i):
            out.append(_Tok("op", "**", i + 1))
            i += 2
        elif ch in _OPS:
            out.append(_Tok("op", ch, i + 1))
            i += 1
        else:
            out.append(_Tok("bad", ch, i + 1))
            break  # nothing after an unexpected character is read
    out.append(_Tok("end", "", n + 1))
    return out


def _found(tok: _Tok) -> str:
    if tok.kind == "end":
        return "the end"
    if tok.kind == "bad":
        return f"{tok.text!r}" if tok.text.isprintable() else f"the character {ascii(tok.text)}"
    return repr(tok.text if len(tok.text) <= 20 else tok.text[:17] + "...")


class _Parser:
    """Recursive descent over the tokens; values are term dictionaries
    ``{(power of s, e_1, ..., e_d): Fraction}``."""

    def __init__(self, text: str, names: tuple[str, ...], field: str) -> None:
        self.names = names
        self.index = {n: j for j, n in enumerate(names)}
        self.field = field
        self.toks = _tokens(text)
        self.pos = 0
        self.depth = 0
        self.work = 0
        self.width = len(names) + 1

    # -- helpers ---------------------------------------------------------

    @property
    def tok(self) -> _Tok:
        return self.toks[self.pos]

    def fail(self, problem: str) -> SpecError:
        return SpecError(self.field, problem)

    def at(self, tok: _Tok) -> str:
        return f"at the end (character {tok.col})" if tok.kind == "end" else f"at character {tok.col}"

    def where(self, tok: _Tok) -> str:
        """``at character 7 (found ';')`` or ``at the end (character 9)``."""
        return self.at(tok) if tok.kind == "end" else f"at character {tok.col} (found {_found(tok)})"

    def is_op(self, *ops: str) -> bool:
        return self.tok.kind == "op" and self.tok.text in ops

    def constant(self, value: Fraction) -> dict:
        return {(0,) * self.width: value} if value else {}

    # -- grammar ---------------------------------------------------------

    def parse(self) -> dict:
        value = self.expr()
        if self.tok.kind != "end":
            raise self.fail(f"expected an operator (+ - * / ^) or the end {self.where(self.tok)}")
        return value

    def expr(self) -> dict:
        left = self.term()
        while self.is_op("+", "-"):
            sign = self.tok.text
            self.pos += 1
            right = self.term()
            left = self.add(left, right, -1 if sign == "-" else 1)
        return left

    def term(self) -> dict:
        left = self.unary()
        while True:
            tok = self.tok
            if self.is_op("*"):
                self.pos += 1
                left = self.mul(left, self.unary(), tok)
            elif self.is_op("/"):
                self.pos += 1
                right = self.unary()
                if any(any(key) for key in right):
                    raise self.fail(
                        f"division by an expression in s or the parameters {self.at(tok)}: only division by a "
                        "number keeps a polynomial; multiply through"
                    )
                c = right.get((0,) * self.width, Fraction(0))
                if c == 0:
                    raise self.fail(f"division by zero {self.at(tok)}")
                self.work += len(left)
                left = {key: v / c for key, v in left.items()}
            elif tok.kind == "name" or self.is_op("("):
                left = self.mul(left, self.power(), tok)  # implicit product: "2 s", "(s+1)(s+2)"
            else:
                return left

    def unary(self) -> dict:
        negative = False
        while self.is_op("+", "-"):
            negative ^= self.tok.text == "-"
            self.pos += 1
        value = self.power()
        return {key: -v for key, v in value.items()} if negative else value

    def power(self) -> dict:
        base = self.primary()
        if not self.is_op("^", "**"):
            return base
        op = self.tok
        self.pos += 1
        k = self.exponent(op)
        if self.is_op("^", "**"):
            raise self.fail(f"chained powers {self.at(self.tok)} are ambiguous; write (x^a)^b or x^(a*b) as one power")
        return self.pow(base, k, op)

    def exponent(self, op: _Tok) -> int:
        paren = self.is_op("(")
        if paren:
            self.pos += 1
        tok = self.tok
        if tok.kind != "num":
            raise self.fail(f"expected a non-negative integer exponent after {op.text!r} {self.where(tok)}")
        if not tok.text.isdigit():
            raise self.fail(f"the power {_found(tok)} {self.at(tok)} is not a non-negative integer")
        digits = tok.text.lstrip("0") or "0"
        if len(digits) > 6:
            raise self.fail(f"the power {_found(tok)} {self.at(tok)} is too large (limit {MAX_DEGREE} for s)")
        self.pos += 1
        if paren:
            if not self.is_op(")"):
                raise self.fail(f"expected ')' after the exponent {self.where(self.tok)}")
            self.pos += 1
        return int(digits)

    def primary(self) -> dict:
        tok = self.tok
        if tok.kind == "num":
            self.pos += 1
            return self.constant(self.number(tok))
        if tok.kind == "name":
            self.pos += 1
            key = [0] * self.width
            if tok.text == "s":
                key[0] = 1
            elif tok.text in self.index:
                key[1 + self.index[tok.text]] = 1
            else:
                raise self.fail(self.unknown(tok))
            return {tuple(key): Fraction(1)}
        if self.is_op("("):
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise self.fail(f"parentheses nested deeper than {MAX_NESTING} {self.at(tok)}")
            self.pos += 1
            value = self.expr()
            if not self.is_op(")"):
                raise self.fail(f"expected ')' to close the '(' at character {tok.col}, {self.where(self.tok)}")
            self.pos += 1
            self.depth -= 1
            return value
        raise self.fail(f"expected a number, a name or '(' {self.where(tok)}")

    def unknown(self, tok: _Tok) -> str:
        allowed = ["s", *self.names]
        close = difflib.get_close_matches(tok.text, allowed, n=1, cutoff=0.6) if len(tok.text) <= 100 else []
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        listed = ", ".join(allowed) if len(allowed) <= 12 else ", ".join(allowed[:12]) + ", ..."
        which = f"the names allowed are {listed}" if self.names else "the only name allowed is s (no parameters are declared)"
        return f"unknown name {_found(tok)} {self.at(tok)}{hint}; {which}"

    def number(self, tok: _Tok) -> Fraction:
        text = tok.text
        mantissa, _, exp = text.lower().partition("e")
        whole, _, frac = mantissa.partition(".")
        digits = whole + frac
        if len(digits) > MAX_DIGITS:
            raise self.fail(f"a number of {len(digits)} digits {self.at(tok)}; the limit is {MAX_DIGITS}")
        M = int(digits) if digits else 0
        if M == 0:
            return Fraction(0)
        sign = -1 if exp.startswith("-") else 1
        exp_digits = exp.lstrip("+-").lstrip("0") or "0"
        if len(exp_digits) > 5:
            raise self.fail(self.range_problem(tok, sign > 0))
        e = sign * int(exp_digits) - len(frac)
        order = len(str(M)) - 1 + e  # decimal order of magnitude
        if order > 309 or order < -309:
            raise self.fail(self.range_problem(tok, order > 0))
        value = Fraction(M * 10**e) if e >= 0 else Fraction(M, 10**-e)
        if value > _FLOAT_MAX or value < _FLOAT_MIN:
            raise self.fail(self.range_problem(tok, value > 1))
        return value

    def range_problem(self, tok: _Tok, big: bool) -> str:
        what = "beyond the float range (|x| <= 1.8e308)" if big else "below the float range (|x| >= 2.2e-308 or 0)"
        return f"the number {_found(tok)} {self.at(tok)} is {what}"

    # -- arithmetic with limits ----------------------------------------

    def add(self, a: dict, b: dict, sign: int) -> dict:
        out = a  # in place: the left operand is never shared, so a sum costs the size of its right side
        for key, v in b.items():
            w = out.get(key, Fraction(0)) + sign * v
            if w:
                out[key] = w
            else:
                out.pop(key, None)
        return out

    def degrees(self, a: dict) -> list[int]:
        out = [0] * self.width
        for key in a:
            for i, e in enumerate(key):
                if e > out[i]:
                    out[i] = e
        return out

    def check_degrees(self, degs: list[int], tok: _Tok) -> None:
        if degs[0] > MAX_DEGREE:
            raise self.fail(f"the degree in s would be {degs[0]} {self.at(tok)}, above the limit {MAX_DEGREE}")
        for j, e in enumerate(degs[1:]):
            if e > MAX_PARAMETER_DEGREE:
                raise self.fail(
                    f"the power of {self.names[j]} would be {e} {self.at(tok)}, above the limit {MAX_PARAMETER_DEGREE}"
                )

    def mul(self, a: dict, b: dict, tok: _Tok) -> dict:
        if not a or not b:
            return {}
        da, db = self.degrees(a), self.degrees(b)
        self.check_degrees([x + y for x, y in zip(da, db)], tok)
        bound = min(len(a) * len(b), math.prod(x + y + 1 for x, y in zip(da, db)))
        if bound > MAX_TERMS:
            raise self.fail(f"the expansion {self.at(tok)} could have {bound} terms, above the limit {MAX_TERMS}")
        self.work += len(a) * len(b)
        if self.work > MAX_WORK:
            raise self.fail(f"multiplying out {self.at(tok)} takes more than {MAX_WORK} term products; expand by hand or simplify")
        # Integers over one denominator per operand: Fraction products would cost a gcd each.
        la, lb = denominator_lcm(a.values()), denominator_lcm(b.values())
        ia = [(k, int(v * la)) for k, v in a.items()]
        ib = [(k, int(v * lb)) for k, v in b.items()]
        top = max(abs(v).bit_length() for _, v in ia) + max(abs(v).bit_length() for _, v in ib) + min(len(a), len(b)).bit_length()
        if max(top, (la * lb).bit_length()) > MAX_BITS:
            raise self.fail(self.too_long(tok))
        acc: dict = {}
        get = acc.get
        for ka, va in ia:
            for kb, vb in ib:
                key = tuple(x + y for x, y in zip(ka, kb))
                acc[key] = get(key, 0) + va * vb
        den = la * lb
        return {k: Fraction(v, den) for k, v in acc.items() if v}

    def too_long(self, tok: _Tok) -> str:
        return (
            f"the exact numbers multiplied out {self.at(tok)} would have more than {MAX_NUMBER_DIGITS} digits; "
            "use fewer digits or a smaller power"
        )

    def pow(self, base: dict, k: int, tok: _Tok) -> dict:
        if k == 0:
            return self.constant(Fraction(1))
        if not base:
            return {}
        self.check_degrees([k * e for e in self.degrees(base)], tok)
        if len(base) == 1 and not any(next(iter(base))):  # a constant: bound its size first
            c = next(iter(base.values()))
            if k * max(c.numerator.bit_length(), c.denominator.bit_length()) > MAX_BITS:
                raise self.fail(self.too_long(tok))
            if abs(c) != 1:
                order = k * (math.log10(abs(c.numerator)) - math.log10(c.denominator))
                if not -309 < order < 309:
                    raise self.fail(f"the power {self.at(tok)} is {'beyond' if order > 0 else 'below'} the float range")
            return self.constant(c**k)
        result, square = None, base
        while True:  # k <= MAX_DEGREE here (the degree check above), so this is short
            if k & 1:
                result = square if result is None else self.mul(result, square, tok)
            k >>= 1
            if not k:
                return result
            square = self.mul(square, square, tok)


def parse_polynomial(text, parameters=(), field: str = "expression") -> ParametricPolynomial:
    """Read a polynomial in ``s`` and the named parameters from text, safely and exactly.

    Parameters
    ----------
    text : str
        For example ``"J*s^2 + bs*s + ks"``, ``"(J s^2 + bs s + ks)(tau s + 1)"``,
        ``"(s + 5)^3"``, ``"0.005 s^3 + 1.175 s^2 + 12.25 s + 25"``.  At most
        :data:`MAX_LENGTH` characters.
    parameters : sequence of str
        The names allowed besides ``s``.
    field : str
        The field named in error messages (``"plant.den"``).

    Returns
    -------
    ParametricPolynomial
        Over ``parameters`` (all of them, used or not).

    Raises
    ------
    SpecError
        One line naming ``field`` and the 1-based character where the text
        stops making sense: an unexpected character or token, an unknown name
        (with the closest allowed one), a power that is not a non-negative
        integer, division by ``s`` or a parameter ("multiply through"), a
        number beyond the float range or of more than :data:`MAX_DIGITS`
        digits, a degree above :data:`MAX_DEGREE`, nesting deeper than
        :data:`MAX_NESTING`, an expansion above :data:`MAX_TERMS` terms or
        :data:`MAX_WORK` products or numbers of more than :data:`MAX_NUMBER_DIGITS`
        digits, a coefficient beyond the float range.

    Examples
    --------
    >>> p = parse_polynomial("(J*s^2 + bs*s + ks)*(tau*s + 1)", ("J", "bs", "ks", "tau"))
    >>> p.to_text()
    'J tau s^3 + (J + bs tau) s^2 + (bs + ks tau) s + ks'
    >>> p.dependence
    'multilinear'
    >>> parse_polynomial("(s + 5)^3 / 2").evaluate([])
    (Fraction(125, 2), Fraction(75, 2), Fraction(15, 2), Fraction(1, 2))
    >>> parse_polynomial("0.1 s").evaluate([])[1]
    Fraction(1, 10)
    >>> parse_polynomial("J*s^2 + 1/J", ("J",), "plant.den")
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: plant.den: division by an expression in s or the parameters at character 10: only division by a number keeps a polynomial; multiply through
    """
    names = check_names("parameters", parameters)
    if not isinstance(text, str):
        raise SpecError(field, f"expected a polynomial as a string, got {describe(text)}")
    if len(text) > MAX_LENGTH:
        raise SpecError(field, f"the expression has {len(text)} characters, more than the limit {MAX_LENGTH}")
    if not text.strip():
        raise SpecError(field, "expected a polynomial, got an empty string")
    parser = _Parser(text, names, field)
    try:
        terms = parser.parse()
    except RecursionError:  # pragma: no cover - MAX_NESTING keeps the depth far below the limit
        raise SpecError(field, "the expression is nested too deeply") from None
    out = {}
    for key, c in terms.items():
        if abs(c) > _FLOAT_MAX or abs(c) < _FLOAT_MIN:
            where = "beyond" if abs(c) > 1 else "below"
            raise SpecError(field, f"a coefficient of the multiplied-out polynomial is {where} the float range")
        out[(key[0], key[1:])] = c
    return from_terms(names, out)
