"""ParametricPolynomial: exact evaluation, arithmetic, dependence classes, text, sympy constructor.

The references are independent: coefficient lists multiplied by hand-written convolution,
numpy's float evaluation, and sympy's expansion of the same expressions.
"""

from __future__ import annotations

import json
from fractions import Fraction as Fr

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError
from kharitonov_ude.families._parametric import ParametricPolynomial as PP
from kharitonov_ude.families._parametric import format_number, format_polynomial
from kharitonov_ude.spec._expr import parse_polynomial

NAMES = ("J", "tau")

exponents = st.tuples(st.integers(0, 2), st.integers(0, 2))
values = st.integers(-50, 50).map(lambda n: Fr(n, 4))
polys = st.lists(st.dictionaries(exponents, values, max_size=3), min_size=1, max_size=4).map(lambda c: PP(NAMES, c))
points = st.tuples(values, values)


def convolve(a, b):
    out = [Fr(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def trim(c):
    c = list(c)
    while len(c) > 1 and c[-1] == 0:
        c.pop()
    return c


# ----------------------------------------------------------------------------
# construction
# ----------------------------------------------------------------------------


def test_normalised_on_construction():
    p = PP(NAMES, [{(0, 0): 1, (1, 0): 0}, 0, {(0, 1): 2}, 0, {}])
    assert p.degree == 2
    assert p.coefficients == (((((0, 0), Fr(1)),), (), (((0, 1), Fr(2)),)))
    assert p == PP(NAMES, [1, 0, [((0, 1), 2)]])  # pairs work as well as mappings
    assert PP(NAMES, [0, 0]).is_zero and PP(NAMES, []).is_zero


@pytest.mark.parametrize(
    "names, coefficients, match",
    [
        (("s",), [1], "Laplace variable"),
        (("J", "J"), [1], "named twice"),
        (("2J",), [1], "parameter names"),
        (("J",), "1 + s", "list of coefficients"),
        (("J",), [{(0, 1): 1}], "1 non-negative integer exponents"),
        (("J",), [{(-1,): 1}], "non-negative integer exponents"),
        (("J",), [{(1,): "x"}], "expected a number"),
        (("J",), [float("nan")], "finite"),
        (("J",), [True], "expected a number"),
    ],
)
def test_construction_errors(names, coefficients, match):
    with pytest.raises(SpecError, match=match):
        PP(names, coefficients)


def test_floats_are_the_rationals_they_represent():
    assert PP((), [0.1]).evaluate([]) == (Fr(0.1),)
    assert PP.from_coefficients([0.5, 2]).evaluate([]) == (Fr(1, 2), Fr(2))


# ----------------------------------------------------------------------------
# evaluation
# ----------------------------------------------------------------------------


def test_evaluate_exact_by_hand():
    # (J s + 1)(tau s + 2) = J tau s^2 + (2 J + tau) s + 2 at J = 1/3, tau = 3/7
    p = parse_polynomial("(J s + 1)(tau s + 2)", NAMES)
    assert p.evaluate({"J": Fr(1, 3), "tau": Fr(3, 7)}) == (Fr(2), Fr(2, 3) + Fr(3, 7), Fr(1, 7))
    assert p.evaluate([Fr(1, 3), Fr(3, 7)]) == p.evaluate({"tau": Fr(3, 7), "J": Fr(1, 3)})


@pytest.mark.parametrize(
    "q, match", [({"J": 1}, "missing a value for 'tau'"), ({"J": 1, "tau": 1, "x": 2}, "unknown parameter 'x'"),
                 ([1], "expected 2 parameter values"), ([1, "a"], "expected a number"), (3, "mapping")]
)
def test_evaluate_errors(q, match):
    with pytest.raises(SpecError, match=match):
        PP(NAMES, [1]).evaluate(q)


@settings(max_examples=40, deadline=None)
@given(polys, st.lists(points, min_size=1, max_size=5))
def test_evaluate_batch_agrees_with_exact_evaluation(p, qs):
    Q = np.array([[float(a), float(b)] for a, b in qs])
    got = p.evaluate_batch(Q)
    want = np.array([[float(c) for c in p.evaluate(q)] for q in qs])
    assert got.shape == (len(qs), p.degree + 1)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)


def test_evaluate_batch_shapes():
    s, J = PP.symbols(["J"])
    assert (J * s + 1).evaluate_batch(np.array([1.0, 2.0])).shape == (2, 2)  # one parameter: a vector is fine
    assert PP.from_coefficients([1, 2]).evaluate_batch(np.zeros((3, 0))).tolist() == [[1, 2]] * 3
    with pytest.raises(SpecError, match=r"\(N, 1\) array"):
        (J * s).evaluate_batch(np.zeros((2, 3)))


# ----------------------------------------------------------------------------
# arithmetic, against convolution of evaluated coefficients
# ----------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(polys, polys, points, st.integers(0, 3), st.integers(1, 9))
def test_arithmetic_commutes_with_evaluation(a, b, q, k, c):
    ea, eb = list(a.evaluate(q)), list(b.evaluate(q))
    n = max(len(ea), len(eb))
    pa, pb = ea + [Fr(0)] * (n - len(ea)), eb + [Fr(0)] * (n - len(eb))
    assert trim((a + b).evaluate(q)) == trim([x + y for x, y in zip(pa, pb)])
    assert trim((a - b).evaluate(q)) == trim([x - y for x, y in zip(pa, pb)])
    assert trim((a * b).evaluate(q)) == trim(convolve(ea, eb))
    power = [Fr(1)]
    for _ in range(k):
        power = convolve(power, ea)
    assert trim((a**k).evaluate(q)) == trim(power)
    assert trim((a / c).evaluate(q)) == trim([x / c for x in ea])
    assert trim((c - a).evaluate(q)) == trim([(c if i == 0 else 0) - x for i, x in enumerate(ea)])
    assert (a * 2 + 3 * a) == 5 * a and a - a == 0 * a and -(-a) == a


def test_names_are_merged():
    s, J = PP.symbols(["J"])
    _, tau = PP.symbols(["tau"])
    p = (J * s + 1) * (tau * s + 1)
    assert p.names == ("J", "tau")
    assert p.evaluate({"J": 2, "tau": 3}) == (1, 5, 6)


def test_arithmetic_refuses_other_types():
    s = PP.symbols(())[0]
    with pytest.raises(TypeError):
        s + "1"
    with pytest.raises(TypeError):
        s / s
    with pytest.raises(TypeError):
        s ** -1
    with pytest.raises(ZeroDivisionError):
        s / 0


def test_ude_closed_loop_matches_sympy():
    # Pc = Df (Pm + Pk) - (Df - Nf) Pa + (Df - Nf) b0 den(s, q), built both ways.
    import sympy as sp

    names = ("J", "bs", "ks", "tau")
    den = parse_polynomial("(J s^2 + bs s + ks)(tau s + 1)", names)
    Pm = parse_polynomial("(s + 5)^3")
    Pk = parse_polynomial("2 s^2 + 3 s")
    Pa = parse_polynomial("s^3 + 1000 s^2 + 20 s + 400")
    T, b0 = Fr(1, 200), Fr(2500000)
    s = PP.symbols(())[0]
    Df, Nf = T * s + 1, 1
    Pc = Df * (Pm + Pk) - (Df - Nf) * Pa + (Df - Nf) * b0 * den

    S, J, bs, ks, tau = sp.symbols("s J bs ks tau")
    Ts, b0s = sp.Rational(1, 200), sp.Integer(2500000)
    ref = (Ts * S + 1) * ((S + 5) ** 3 + 2 * S**2 + 3 * S) - Ts * S * (S**3 + 1000 * S**2 + 20 * S + 400) + Ts * S * b0s * (
        J * S**2 + bs * S + ks
    ) * (tau * S + 1)
    assert Pc == PP.from_sympy(ref, S, [J, bs, ks, tau])
    assert Pc.dependence == "multilinear" and Pc.degree == 4
    lead = Pc.coefficients[4]
    assert lead == (((1, 0, 0, 1), T * b0),)  # T s^4 - T s^4 cancels: T b0 J tau s^4


# ----------------------------------------------------------------------------
# dependence and affine parts
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, kind",
    [
        ("s^2 + 3 s + 2", "box"),
        ("J s^2 + tau s + 1", "box"),
        ("s^2 + (J + tau) s + 1", "box"),  # two parameters in one coefficient: still an interval
        ("J s^2 + J s + 1", "affine"),
        ("J s^2 + tau s + J", "affine"),
        ("(J s + 1)(tau s + 1)", "multilinear"),
        ("J tau", "multilinear"),
        ("J^2 s + 1", "polynomial"),
        ("(J s + 1)^2", "polynomial"),
    ],
)
def test_dependence(text, kind):
    assert parse_polynomial(text, NAMES).dependence == kind


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(values, values, values), min_size=1, max_size=4), points)
def test_affine_parts_rebuild_the_polynomial(rows, q):
    p = PP(NAMES, [{(0, 0): a, (1, 0): b, (0, 1): c} for a, b, c in rows])
    p0, (pJ, ptau) = p.affine_parts()
    rebuilt = [x + q[0] * y + q[1] * z for x, y, z in zip(p0, pJ, ptau)]
    assert trim(rebuilt) == trim(p.evaluate(q))


def test_affine_parts_refuses_products():
    with pytest.raises(SpecError, match="multilinear in the parameters, not affine"):
        parse_polynomial("J tau s + 1", NAMES).affine_parts()


# ----------------------------------------------------------------------------
# text
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "coeffs, text",
    [
        ([25, 12.25, 1.175, 0.005], "0.005 s^3 + 1.175 s^2 + 12.25 s + 25"),
        ([1, -1, 0, 2], "2 s^3 - s + 1"),
        ([-1, 0, -1], "-s^2 - 1"),
        ([0, 0, 0], "0"),
        ([Fr(1, 3)], "0.333333333333"),
        ([1e-7, 2.5e20], "2.5e+20 s + 1e-07"),
        ([0.1 + 0.2], "0.3"),  # 12 significant digits hide the float's rounding
    ],
)
def test_textbook_text(coeffs, text):
    assert format_polynomial(coeffs) == text
    assert PP.from_coefficients(coeffs).to_text() == text


def test_parametric_text():
    p = parse_polynomial("(J s^2 + 2 s + 3)(tau s + 1) - 3", NAMES)
    assert p.to_text() == "J tau s^3 + (J + 2 tau) s^2 + (3 tau + 2) s"
    assert parse_polynomial("-(J + 2) s - J tau", NAMES).to_text() == "-(J + 2) s - J tau"
    assert parse_polynomial("(J - 2) s + J^2 tau", NAMES).to_text() == "(J - 2) s + J^2 tau"
    assert str(p) == p.to_text()
    json.dumps(p.to_dict())


def test_format_number_and_errors():
    assert format_number(Fr(10**20)) == "1e+20" and format_number(7) == "7"
    with pytest.raises(SpecError, match=r"coefficients\[1\]"):
        format_polynomial([1, "x"])
    with pytest.raises(SpecError, match="finite"):
        format_polynomial([1, float("inf")])
    with pytest.raises(SpecError, match="list of numbers"):
        format_polynomial("1, 2")


# ----------------------------------------------------------------------------
# sympy
# ----------------------------------------------------------------------------


def test_from_sympy_exact_and_in_parameter_order():
    import sympy as sp

    s, J, b = sp.symbols("s J b")
    p = PP.from_sympy(sp.Rational(1, 3) * J * s**2 + b * s + sp.Float(0.5), s, [b, J])
    assert p.names == ("b", "J")
    assert p.evaluate({"J": 3, "b": 2}) == (Fr(1, 2), Fr(2), Fr(1))
    assert PP.from_sympy(sp.Integer(4), s, []).evaluate([]) == (Fr(4),)


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda s, J: 1 / J + s, "not a polynomial"),
        (lambda s, J: s + 1 / s, "not a polynomial"),
        (lambda s, J: __import__("sympy").sqrt(J) * s, "not a polynomial"),
        (lambda s, J: __import__("sympy").sin(s), "not a polynomial"),
        (lambda s, J: __import__("sympy").Symbol("x") * s, "other than s"),
        (lambda s, J: __import__("sympy").I * s, "not real numbers"),
        (lambda s, J: __import__("sympy").sqrt(2) * s, "not real numbers"),
        (lambda s, J: "J*s + 1", "parse text with parse_polynomial"),
        (lambda s, J: s**40, "above the limit"),
    ],
)
def test_from_sympy_refuses(build, match):
    import sympy as sp

    s, J = sp.symbols("s J")
    with pytest.raises(SpecError, match=match):
        PP.from_sympy(build(s, J), s, [J])


def test_from_sympy_argument_errors():
    import sympy as sp

    s, J = sp.symbols("s J")
    with pytest.raises(SpecError, match="parameters"):
        PP.from_sympy(J * s, s, "J")
    with pytest.raises(SpecError, match="Laplace variable"):
        PP.from_sympy(J * s, s, [J, s])
    with pytest.raises(SpecError, match="sympy Symbol"):
        PP.from_sympy(J * s, "s", [J])
