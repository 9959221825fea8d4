"""Numbers mean what they spell (issue 18, item 2 of "Why", item 4 of "What to build").

A decimal in a spec file, a Fraction, a Decimal and a decimal string are the exact numbers they
spell; a float is the binary number it is.  Each expected value below is derived by hand in a comment
and checked against an independent exact computation (Fractions), never taken from the code under test.
"""

from __future__ import annotations

import contextlib
import io
import json
import pickle
from decimal import Decimal
from fractions import Fraction

import pytest

import kharitonov_ude as ku
from kharitonov_ude._errors import SpecError
from kharitonov_ude._validate import ExactFloat, exact_number, real_number, real_vector
from kharitonov_ude.cli._cli import main as cli_main

# The motor of issue 18: J y'' + b y' + k y = u + d, J in [0.8e-3, 1.2e-3], b in [0, 0.02], k in [-0.1, 0.1],
# Pm = (s + 10)^2, the controller designed at the midpoint (Pa = s^2 + 10 s, b0 = 1/J_mid = 1000), Gf = 1/(Ts+1).
# Pc = (1 + T s)(s^2 + 20 s + 100) - T s (s^2 + 10 s) + 1000 T s (J s^2 + b s + k), so
#   c3 = 1000 T J, c2 = 1 + 10 T + 1000 T b, c1 = 20 + T (100 + 1000 k) >= 20, c0 = 100,
# and c2 c1 - c3 c0 >= (1 + 10 T) 20 - 120 T = 20 + 80 T > 0: every member is Hurwitz for every T > 0.
MOTOR = """
[parameters]
J = [0.8e-3, 1.2e-3]
b = [0, 0.02]
k = [-0.1, 0.1]

[plant]
den = "J*s^2 + b*s + k"

[reference]
pm = "(s + 10)^2"

[controller]
T = 0.01
"""

# The same with an actuator lag tau in [1, 20] ms, as in examples/servo-lag.toml (the controller's model given).
LAG = """
[parameters]
J = [0.8e-3, 1.2e-3]
b = [0, 0.02]
k = [-0.1, 0.1]
tau = [0.001, 0.02]

[plant]
den = "(J*s^2 + b*s + k)*(tau*s + 1)"

[reference]
pm = "(s + 10)^2"

[controller]
T = 0.01
a = [0, 10]
b_nominal = 1000
"""

# Ogata's sampled loop K (0.3679 z + 0.2642) / ((z - 1)(z - 0.3679)): z^2 - 1.3679 z + 0.3679 + K (0.3679 z + 0.2642).
# At K = 0 it is (z - 1)(z - 0.3679) exactly (1 - 1.3679 + 0.3679 = 0): a root on the unit circle.
SCHUR = """
[affine_polynomial]
constant = "0.3679 - 1.3679*s + s^2"
domain = "discrete"

[affine_polynomial.parameters.K]
range = [0, 2]
coefficients = "0.2642 + 0.3679*s"
"""


def _cli(tmp_path, text: str, *args) -> tuple[int, str]:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = cli_main([str(path), *args])
    return code, out.getvalue()


def _motor(k, J=("0.8e-3", "1.2e-3"), b=(0, "0.02")):
    return ku.ParametricUDEDesign("J*s^2 + b*s + k", {"J": J, "b": b, "k": k}, ku.ReferenceModel([100, 20]), T=0.01)


# ----------------------------------------------------------------------------
# the spec files of the issue
# ----------------------------------------------------------------------------


def test_the_motor_s_coefficient_is_exactly_20_at_the_lowest_k():
    motor = ku.parse_spec(MOTOR).parametric
    pc = motor.characteristic_in_T()  # over (J, b, k, T)
    row = {e: c for (i, e), c in pc.terms().items() if i == 1}  # the coefficient of s
    # 20 + 100 T + 1000 k T: at k = -1/10 the T terms cancel exactly
    assert row == {(0, 0, 0, 0): 20, (0, 0, 0, 1): 100, (0, 0, 1, 1): 1000}
    assert Fraction(motor.lower[2]) == Fraction(-1, 10) and Fraction(motor.b_nominal) == 1000


def test_the_motor_T_range_is_everything_from_the_api():
    r = ku.admissible_T(ku.parse_spec(MOTOR).parametric)
    assert r.T_max is None and r.intervals == ((0.0, None),)


def test_the_motor_T_range_is_everything_from_the_cli(tmp_path):
    code, text = _cli(tmp_path, MOTOR, "--t-range")
    assert code == 0
    assert "all     (0, inf)" in text and "T_max: none" in text and "e+15" not in text
    code, text = _cli(tmp_path, MOTOR, "--t-range", "--json")
    data = json.loads(text)
    assert data["T_max"] is None and data["admissible_T"] == [[0.0, None]]


def test_the_lag_spec_certifies_a_practical_T_range(tmp_path):
    lag = ku.parse_spec(LAG).parametric
    bounds = ku.admissible_T_bounds(lag)
    (lo, hi), = bounds.certified
    # before the fix: certified [1144179289, 1.2e+15], no practical T
    assert lo < 1e-5 and hi >= 0.5
    for T in (1e-3, 0.01, 0.1, 0.5):  # the exact verdict (mapping theorem, checked exactly) agrees
        assert ku.check(lag.with_T(T)).robustly_stable is True
    code, text = _cli(tmp_path, LAG, "--t-range", "--json")
    data = json.loads(text)
    assert data["certified_T"][0][0] < 1e-5 and data["certified_T"][0][1] >= 0.5


def test_the_schur_family_is_not_robustly_schur_at_K_0(tmp_path):
    fam = ku.parse_spec(SCHUR).target
    v = ku.check(fam)
    assert v.robustly_stable is False and v.counterexample == (0.0,)
    # the member at K = 0 from the model's own numbers, exactly: z = 1 is a root
    member = [Fraction(c) for c in fam.constant]
    assert member == [Fraction("0.3679"), Fraction("-1.3679"), 1]
    assert sum(member) == 0  # p(1) = 0
    code, text = _cli(tmp_path, SCHUR, "--json")
    data = json.loads(text)
    assert code == 1 and data["robustly_stable"] is False and data["counterexample"]["q"] == {"K": 0.0}


# ----------------------------------------------------------------------------
# the API: Fraction, Decimal, decimal strings exactly; floats as the binary values they are
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("k", [(Fraction("-1/10"), Fraction("1/10")), (Decimal("-0.1"), Decimal("0.1")),
                               ("-0.1", "0.1")], ids=["Fraction", "Decimal", "str"])
def test_exact_numbers_give_the_exact_T_range(k):
    motor = _motor(k)
    assert Fraction(motor.parameters["k"][0]) == Fraction(-1, 10)
    assert ku.admissible_T(motor).T_max is None


def test_a_float_is_the_binary_number_it_is():
    # Fraction(-0.1) < -1/10, so c1 = 20 + T (100 + 1000 k) falls for large T: a finite (absurd) T_max
    assert 100 + 1000 * Fraction(-0.1) < 0
    motor = _motor((-0.1, 0.1))
    T_max = ku.admissible_T(motor).T_max
    assert T_max is not None and 1e14 < T_max < 1e16
    assert ku.check(motor.with_T(T_max / 2)).robustly_stable is True
    assert ku.check(motor.with_T(T_max * 2)).robustly_stable is False


@pytest.mark.parametrize("c", [["0.3679", "-1.3679", 1], [Decimal("0.3679"), Decimal("-1.3679"), 1],
                               [Fraction("0.3679"), Fraction("-1.3679"), 1]], ids=["str", "Decimal", "Fraction"])
def test_the_schur_polytope_from_the_api(c):
    fam = ku.AffinePolynomial(c, {"K": ((0, 2), ["0.2642", "0.3679", 0])}, domain="discrete")
    v = ku.check(fam)
    assert v.robustly_stable is False and v.counterexample == (0.0,)


def test_number_readers():
    for value in ("0.1", " 0.1 ", Decimal("0.1"), Fraction(1, 10), ExactFloat(Fraction(1, 10))):
        x = real_number("x", value)
        assert x == 0.1 and Fraction(x) == Fraction(1, 10) and exact_number("x", value) == Fraction(1, 10)
    assert exact_number("x", 0.1) == Fraction(0.1) != Fraction(1, 10)
    assert type(real_number("x", 0.1)) is float and type(real_number("x", "0.5")) is float  # 1/2 is a float
    assert [Fraction(x) for x in real_vector("x", ["1e-3", Decimal("-2.5"), 3])] == [Fraction(1, 1000), -2.5, 3]
    assert exact_number("x", "-2.5E+2") == -250 and exact_number("x", ".5") == Fraction(1, 2)
    big = 10**20 + 1  # an int that no float holds stays exact
    assert Fraction(real_number("x", big)) == big


@pytest.mark.parametrize("value", ["1/10", "0.1.2", "1e", "", "nan", "inf", "0x1p-3", "__import__('os')", "1_0"])
def test_text_that_is_not_a_decimal_is_refused(value):
    with pytest.raises(SpecError) as info:
        real_number("controller.T", value)
    assert info.value.field == "controller.T" and "expected a number, got the string" in info.value.problem


def test_huge_exponents_are_refused_fast():
    for value in ("1e999999999", Decimal("1e999999999")):
        with pytest.raises(SpecError, match="float range"):
            exact_number("x", value)
    with pytest.raises(SpecError, match="magnitude above"):
        exact_number("x", "1e-999999999")


def test_an_exact_float_survives_pickling_negation_and_json():
    x = real_number("x", "0.1")
    assert Fraction(pickle.loads(pickle.dumps(x))) == Fraction(1, 10)
    assert Fraction(-x) == Fraction(-1, 10) and Fraction(abs(-x)) == Fraction(1, 10)
    assert json.dumps([x]) == "[0.1]"
    assert type(x + 0) is float  # arithmetic gives plain floats


def test_spec_floats_are_decimals_and_keep_their_sign():
    spec = ku.parse_spec("[interval_polynomial]\nlower = [-0.0, 0.1, 1_000.5, 1.0]\nupper = [0.3, 0.2, 2000, 1.0]\n")
    lower = spec.family.lower
    assert [Fraction(x) for x in lower] == [0, Fraction(1, 10), Fraction(2001, 2), 1]
    assert str(lower[0]) == "-0.0"
    with pytest.raises(SpecError, match="finite"):
        ku.parse_spec("[interval_polynomial]\nlower = [1e400, 1.0]\nupper = [2.0, 1.0]\n")


def test_the_servo_box_scaling_is_exact_at_T_one_two_hundredth():
    # examples servo: Pc = T s^3 + (1 + 10 T + T f2) s^2 + (10 + 25 T + T f1) s + 25 with T = 1/200, f in
    # [0, 425] x [0, 25] scaled by rho about (212.5, 12.5).  At the lowest corner, u = 1 - rho, Hurwitz iff
    # (21/20 + u/16)(81/8 + 17 u/16) > 1/8, i.e. 85 u^2 + 2238 u + 13448 > 0: u > (-1119 + sqrt(109081))/85,
    # rho < (1204 - sqrt(109081))/85 = 10.2791279.  (With the binary 0.005 the value carries 50-digit integers.)
    import sympy as sp

    exact = ku.margins(ku.example("servo"), exact=True).box_scaling_exact
    assert sp.simplify(exact - (1204 - sp.sqrt(109081)) / 85) == 0


def test_spec_text_writes_exact_numbers_back_exactly():
    text = ku.spec_text(ku.example("first-order")).replace("T = 0.01", "T = 0.01000000000000000001")
    design = ku.parse_spec(text).design
    assert Fraction(design.T) == Fraction("0.01000000000000000001")
    again = ku.parse_spec(ku.spec_text(design)).design
    assert Fraction(again.T) == Fraction(design.T) and again == design
    # a float from Python is written as the shortest decimal that gives it back, and read as that decimal
    assert "T = 0.01\n" in ku.spec_text(design.with_T(0.01))


def test_the_family_of_a_decimal_T_is_not_the_family_of_the_float():
    design = ku.example("servo")
    binary, decimal = design.family(0.1), design.family("0.1")
    assert Fraction(binary.tests[0].start[3]) == Fraction(0.1) and Fraction(decimal.tests[0].start[3]) == Fraction(1, 10)
