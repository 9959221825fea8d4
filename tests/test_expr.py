"""The safe polynomial parser: textbook forms, precedence, exact values, and hostile input.

The reference for random expressions is sympy's own parser (used here, in the test only,
on the same text with explicit ``*`` and ``**``).
"""

from __future__ import annotations

import builtins
import time
from fractions import Fraction as Fr

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError
from kharitonov_ude.families._parametric import ParametricPolynomial
from kharitonov_ude.families import _expr
from kharitonov_ude.families._expr import MAX_DEGREE, MAX_DIGITS, MAX_LENGTH, MAX_NESTING, parse_polynomial

SERVO = ("J", "bs", "ks", "tau")


def coeffs(text, names=()):
    """Exact coefficients of a parameter-free polynomial, lowest power first."""
    return list(parse_polynomial(text, names).evaluate([0] * len(names)))


# ----------------------------------------------------------------------------
# textbook forms, precedence, exact values
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("(s + 5)^2", [25, 10, 1]),
        ("(s + 5)^3", [125, 75, 15, 1]),  # 5^3, 3*25, 3*5
        ("(s+5)**3", [125, 75, 15, 1]),
        ("s^2 + 10 s + 25", [25, 10, 1]),
        ("4*s^2 + 1.6*s + 8.4", [Fr(42, 5), Fr(8, 5), 4]),
        ("0.005 s^3 + 1.175 s^2 + 12.25 s + 25", [25, Fr(49, 4), Fr(47, 40), Fr(1, 200)]),
        ("(s + 1)(s + 2)", [2, 3, 1]),
        ("2(s + 1)", [2, 2]),
        ("2s + 3", [3, 2]),
        ("-s^2", [0, 0, -1]),  # ^ binds tighter than unary minus
        ("-2^2", [-4]),
        ("(-2)^2", [4]),
        ("2*3 + 4", [10]),
        ("2*(3 + 4)", [14]),
        ("2 + 3*4", [14]),
        ("10 - 4 - 3", [3]),  # left to right
        ("1/2 s", [0, Fr(1, 2)]),
        ("s/2/2", [0, Fr(1, 4)]),
        ("(s^2 + 1)/(2*2)", [Fr(1, 4), 0, Fr(1, 4)]),
        ("s^(2)", [0, 0, 1]),
        ("s^0", [1]),
        ("--s", [0, 1]),
        ("s - -1", [1, 1]),
        ("+s", [0, 1]),
        ("2 * -s", [0, -2]),
        ("1e-3 s", [0, Fr(1, 1000)]),
        ("1.5E2", [150]),
        (".5", [Fr(1, 2)]),
        ("1.", [1]),
        ("0e99999", [0]),
        ("s - s", [0]),
        ("\ts\n+ 1 ", [1, 1]),
    ],
)
def test_textbook_forms(text, expected):
    assert coeffs(text) == [Fr(x) for x in expected]


def test_decimals_are_exact_as_written():
    assert coeffs("0.1 + 0.2") == [Fr(3, 10)]  # not 0.30000000000000004
    assert coeffs("0.1") == [Fr(1, 10)] != [Fr(0.1)]
    assert coeffs("123456789.123456789") == [Fr("123456789.123456789")]


def test_parameters_and_the_servo_with_a_lag():
    p = parse_polynomial("(J*s^2 + bs*s + ks)*(tau*s + 1)", SERVO)
    assert p.names == SERVO
    # J tau s^3 + (J + bs tau) s^2 + (bs + ks tau) s + ks, evaluated at J=2, bs=3, ks=5, tau=7
    assert p.evaluate([2, 3, 5, 7]) == (5, 3 + 5 * 7, 2 + 3 * 7, 2 * 7)
    assert p.dependence == "multilinear"
    assert parse_polynomial("J*s^2 + bs*s + ks", SERVO).dependence == "box"
    assert parse_polynomial("J s^2 + J s", ("J",)).dependence == "affine"
    assert parse_polynomial("J^2 s + 1", ("J",)).dependence == "polynomial"
    # implicit products between names need a space: "J tau" is J*tau, "Jtau" a name
    assert parse_polynomial("J tau", SERVO) == parse_polynomial("J*tau", SERVO)


def test_unused_parameters_are_kept_in_names():
    p = parse_polynomial("s + 1", ("J", "k"))
    assert p.names == ("J", "k") and p.evaluate({"J": 9, "k": 9}) == (1, 1)


@st.composite
def expressions(draw, depth=0):
    """Random expressions as (text for our parser, text for sympy)."""
    choice = draw(st.integers(0, 6 if depth < 3 else 2))
    if choice == 0:
        n = draw(st.integers(0, 99))
        frac = draw(st.sampled_from(["", ".5", ".25", ".1"]))
        return f"{n}{frac}", f"{n}{frac}"
    if choice == 1:
        name = draw(st.sampled_from(["s", "a", "b"]))
        return name, name
    if choice == 2:
        a = draw(expressions(depth + 1))
        return f"(-{a[0]})", f"(-{a[1]})"
    a = draw(expressions(depth + 1))
    b = draw(expressions(depth + 1))
    if choice == 3:
        return f"({a[0]} + {b[0]})", f"({a[1]} + {b[1]})"
    if choice == 4:
        return f"({a[0]} - {b[0]})", f"({a[1]} - {b[1]})"
    if choice == 5:
        implicit = draw(st.booleans())
        return (f"({a[0]})({b[0]})" if implicit else f"{a[0]} * {b[0]}"), f"({a[1]}) * ({b[1]})"
    k = draw(st.integers(0, 3))
    return f"({a[0]})^{k}", f"({a[1]})**{k}"


@settings(max_examples=60, deadline=None)
@given(expressions())
def test_agrees_with_sympy_on_random_expressions(pair):
    import sympy as sp

    ours, theirs = pair
    p = parse_polynomial(ours, ("a", "b"))
    s, a, b = sp.symbols("s a b")
    ref = sp.Poly(sp.sympify(theirs, rational=True), s, a, b)  # the reference parses decimals as written
    got = {(k,) + e: c for (k, e), c in p.terms().items()}
    want = {m: Fr(int(c.p), int(c.q)) for m, c in ref.terms() if c != 0}
    assert got == want


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.dictionaries(
            st.tuples(st.integers(0, 2), st.integers(0, 1)),
            st.integers(-999, 999).map(lambda n: Fr(n, 8)),
            max_size=3,
        ),
        min_size=1,
        max_size=5,
    )
)
def test_to_text_reads_back_exactly(coefficients):
    p = ParametricPolynomial(("J", "tau"), coefficients)
    assert parse_polynomial(p.to_text(), ("J", "tau")) == p


# ----------------------------------------------------------------------------
# error messages: what was expected, at which character
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        ("s +", "expected a number, a name or '(' at the end (character 4)"),
        ("2 * )", "expected a number, a name or '(' at character 5 (found ')')"),
        ("J*s^2 + ; 1", "expected a number, a name or '(' at character 9 (found ';')"),
        ("s 2", "expected an operator (+ - * / ^) or the end at character 3 (found '2')"),
        ("(s + 1", "expected ')' to close the '(' at character 1, at the end (character 7)"),
        ("s)", "expected an operator (+ - * / ^) or the end at character 2 (found ')')"),
        ("Jx*s", "unknown name 'Jx' at character 1 (did you mean 'J'?)"),
        ("J*s + kss", "unknown name 'kss' at character 7 (did you mean 'ks'?)"),
        ("s^-1", "expected a non-negative integer exponent after '^' at character 3 (found '-')"),
        ("s^2.5", "the power '2.5' at character 3 is not a non-negative integer"),
        ("s^J", "expected a non-negative integer exponent after '^' at character 3 (found 'J')"),
        ("s^2^2", "chained powers at character 4"),
        ("s/J", "division by an expression in s or the parameters at character 2"),
        ("1/(s + 1)", "multiply through"),
        ("s/0", "division by zero at character 2"),
        ("s/(1 - 1)", "division by zero at character 2"),
        ("", "expected a polynomial, got an empty string"),
        ("   ", "expected a polynomial, got an empty string"),
    ],
)
def test_error_says_what_was_expected_where(text, message):
    with pytest.raises(SpecError) as info:
        parse_polynomial(text, SERVO, "plant.den")
    assert str(info.value).startswith("plant.den: ")
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_no_parameters_declared_is_said():
    with pytest.raises(SpecError, match="the only name allowed is s"):
        parse_polynomial("J*s")


@pytest.mark.parametrize("names", [("s",), ("J", "J"), ("1x",), ("a-b",), ("",), "J", (3,)])
def test_bad_parameter_names(names):
    with pytest.raises(SpecError, match="parameters"):
        parse_polynomial("s", names)


@pytest.mark.parametrize("text", [None, 3, b"s+1", ["s"]])
def test_not_a_string(text):
    with pytest.raises(SpecError, match="expected a polynomial as a string"):
        parse_polynomial(text)


def test_limits_at_their_edges():
    assert parse_polynomial(f"s^{MAX_DEGREE}").degree == MAX_DEGREE
    assert parse_polynomial(f"(s + 1)^{MAX_DEGREE}").evaluate([])[1] == MAX_DEGREE
    with pytest.raises(SpecError, match=f"degree in s would be {MAX_DEGREE + 1}"):
        parse_polynomial(f"s^{MAX_DEGREE} * s")
    assert coeffs("9" * MAX_DIGITS + "e-250") == [Fr(int("9" * MAX_DIGITS), 10**250)]
    with pytest.raises(SpecError, match=f"{MAX_DIGITS + 1} digits"):
        parse_polynomial("1" * (MAX_DIGITS + 1))
    assert coeffs("1.7e308") == [Fr(17 * 10**307)]
    with pytest.raises(SpecError, match="beyond the float range"):
        parse_polynomial("1.8e308")
    assert coeffs("2.3e-308") == [Fr(23, 10**309)]
    with pytest.raises(SpecError, match="below the float range"):
        parse_polynomial("1e-310")
    nested = "(" * MAX_NESTING + "s" + ")" * MAX_NESTING
    assert parse_polynomial(nested).degree == 1
    with pytest.raises(SpecError, match=f"nested deeper than {MAX_NESTING}"):
        parse_polynomial("(" + nested + ")")
    long = "+".join(["s"] * (MAX_LENGTH // 2))  # 9999 characters
    assert coeffs(long) == [0, MAX_LENGTH // 2]
    with pytest.raises(SpecError, match=f"more than the limit {MAX_LENGTH}"):
        parse_polynomial(long + "+s")


def test_long_exact_numbers_are_fine_up_to_the_digit_limit():
    # 17 significant digits to the power 31: denominators of 10^527, well inside MAX_NUMBER_DIGITS
    p = parse_polynomial("(0.12345678901234567 s + 1)^31")
    assert p.evaluate([])[31] == Fr("0.12345678901234567") ** 31


def test_products_of_huge_and_tiny_numbers_are_refused_after_expansion():
    with pytest.raises(SpecError, match="coefficient .* beyond the float range"):
        parse_polynomial("1e300 * 1e300 s")
    with pytest.raises(SpecError, match="below the float range"):
        parse_polynomial("1e-300 * 1e-300 s")


# ----------------------------------------------------------------------------
# hostile input: one line, quickly, and nothing executed
# ----------------------------------------------------------------------------

HOSTILE = [
    "__import__('os').system('echo pwned')",
    "exec('import os')",
    "eval('1')",
    "J.real",
    "(1).__class__",
    "s.__class__.__bases__[0].__subclasses__()",
    "lambda x: x",
    "lambda: s",
    "import os",
    "from os import system",
    "x = 1",
    "J := 2",
    "def f(): pass",
    "s; s",
    "s\ns = 2",
    "[x for x in ()]",
    "{'a': 1}",
    "'abc'",
    "f'{s}'",
    "s if J else 1",
    "s @ J",
    "s % 2",
    "s // 2",
    "s ** -1",
    "s ~ 1",
    "s\x00",
    "s \u00b2",
    "1" * 400,
    "0." + "1" * 400,
    "1e999999999999999999999",
    "9" * 300 + "e99",
    "s^100000",
    "s^99999999999999999999",
    "J^100000",
    "2^999999",
    "(s + 1)^100000",
    "(" * 10000,
    "(" * 4000 + "s" + ")" * 4000,
    "-" * 9000 + "(",
    "(s + J + bs + ks + tau + 1)^31",
    "(s + 1)^31 * (J + 1)^31 * (bs + 1)^31",
    "((s + J + bs + ks + tau + 1)^6)^5",
    "(" + " + ".join(f"J^{i % 20} s^{i % 30}" for i in range(1200)) + ")^2",
    "(0." + "7" * 298 + " s + 0." + "3" * 298 + ")^31",  # exact numbers of 9000 digits
    "((0." + "7" * 298 + " s + 1)^31)((0." + "3" * 298 + " J + 1)^31)",
    "(0." + "7" * 298 + ")^9999",
    "A" * 5000,
    "s" * 20000,
]


@pytest.mark.parametrize("text", HOSTILE, ids=lambda t: repr(t[:30]))
def test_hostile_input_is_refused_quickly_in_one_line(text):
    start = time.perf_counter()
    with pytest.raises(SpecError) as info:
        parse_polynomial(text, SERVO, "plant.den")
    elapsed = time.perf_counter() - start
    message = str(info.value)
    assert message.startswith("plant.den: ") and "\n" not in message and len(message) < 300
    assert elapsed < 5.0  # milliseconds when quiet; the bound catches a runaway parse, not machine noise


def test_nothing_is_executed(tmp_path, monkeypatch):
    # If any text were evaluated, these would create a file or set a global.
    target = tmp_path / "pwned.txt"
    attacks = [
        f"__import__('pathlib').Path({str(target)!r}).write_text('x')",
        f"open({str(target)!r}, 'w').write('x')",
        "globals().__setitem__('PWNED', 1)",
        "__builtins__.__setattr__('PWNED', 1)",
        "setattr(__import__('builtins'), 'PWNED', 1)",
    ]

    # Nothing that could evaluate text may be called while parsing.
    def refuse(*args, **kwargs):
        raise AssertionError("the parser called an evaluator")

    import ast

    import sympy

    for module, name in [(builtins, "eval"), (builtins, "exec"), (ast, "parse"), (ast, "literal_eval"),
                         (sympy, "sympify"), (sympy, "parse_expr")]:
        monkeypatch.setattr(module, name, refuse)
    try:
        for text in attacks:
            with pytest.raises(SpecError):
                parse_polynomial(text, SERVO)
        good = parse_polynomial("(J s^2 + bs s + ks)(tau s + 1)", SERVO)  # parsing works without them
    finally:
        monkeypatch.undo()
    assert good.degree == 3
    assert not target.exists()
    assert "PWNED" not in globals() and not hasattr(builtins, "PWNED")


def test_the_parser_module_uses_no_evaluator():
    source = open(_expr.__file__, encoding="utf-8").read()
    for word in ("eval(", "exec(", "compile(", "sympify", "parse_expr", "import ast", "literal_eval", "__import__", "import re"):
        assert word not in source
