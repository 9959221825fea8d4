"""The exact polynomial kernel (exact/_poly.py) and the one float-then-exact decision (stability/_segments.py).

The arithmetic is checked against numpy.polynomial on object arrays of Fractions (an independent
implementation, exact equality); the decisions against the roots (numpy eigenvalues, where clearly
away from the boundary) and against a direct exact Routh table written here.
"""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from numpy.polynomial import polynomial as npp

from kharitonov_ude._errors import SpecError
from kharitonov_ude.exact import _poly as kp
from kharitonov_ude.stability._segments import point_verdicts, segment_verdicts

rationals = st.fractions(min_value=-50, max_value=50, max_denominator=12)
integers = st.integers(-30, 30)
rat_polys = st.lists(rationals, min_size=1, max_size=6).map(tuple)
int_polys = st.lists(integers, min_size=1, max_size=6).map(tuple)


def _np(p):
    return np.array(list(p) or [0], dtype=object)


def _same(kernel_result, numpy_result) -> bool:
    """Equal as polynomials (numpy trims trailing zeros, the kernel does not)."""
    return list(kp.trim(tuple(kernel_result))) == list(kp.trim(tuple(numpy_result)))


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@given(rat_polys, rat_polys)
def test_add_sub_mul_against_numpy(a, b):
    assert _same(kp.poly_add(a, b), npp.polyadd(_np(a), _np(b)))
    assert _same(kp.poly_sub(a, b), npp.polysub(_np(a), _np(b)))
    assert _same(kp.poly_mul(a, b), npp.polymul(_np(a), _np(b)))
    assert _same(kp.poly_add(a, b, a), npp.polyadd(npp.polyadd(_np(a), _np(b)), _np(a)))


@given(int_polys, int_polys)
def test_integer_polynomials_stay_integer(a, b):
    assert all(type(c) is int for c in kp.poly_mul(a, b) + kp.poly_add(a, b) + kp.poly_shift(a, 3))


@given(rationals, rat_polys, rationals)
def test_scale_and_eval_against_numpy(c, p, x):
    assert _same(kp.poly_scale(c, p), _np(p) * c)
    assert kp.poly_eval(p, x) == npp.polyval(x, _np(p))


@given(rat_polys, rationals, rationals)
def test_shift_is_composition_with_s_plus_a(p, a, x):
    shifted = kp.poly_shift(p, a)
    assert _same(shifted, kp.poly_compose(p, (a, 1)))
    assert kp.poly_eval(shifted, x) == kp.poly_eval(p, x + a)


@given(rat_polys, st.lists(rationals, min_size=1, max_size=3).map(tuple), rationals)
def test_compose_against_evaluation(p, q, x):
    # independent: numpy's polyval of p at the value q(x)
    assert kp.poly_eval(kp.poly_compose(p, q), x) == npp.polyval(npp.polyval(x, _np(q)), _np(p))


@given(rat_polys, rationals)
def test_bilinear_image_by_evaluation(p, x):
    # (1 - x)^n p((1 + x)/(1 - x)) computed pointwise
    assume(x != 1)
    n = len(p) - 1
    direct = (1 - x) ** n * npp.polyval((1 + x) / (1 - x), _np(p))
    assert kp.poly_eval(kp.bilinear_image(p), x) == direct


@given(rat_polys, st.booleans())
def test_scaled_integers_reconstruct(p, primitive):
    ints, scale = kp.scaled_integers(p, primitive=primitive)
    assert all(type(c) is int for c in ints) and scale > 0
    assert tuple(scale * c for c in ints) == tuple(p) == kp.from_scaled_integers(ints, scale)
    assert kp.denominator_lcm(p) == math.lcm(*(c.denominator for c in p))
    if primitive and any(ints):
        assert kp.integer_content(ints) == 1


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@given(st.lists(st.lists(rationals, min_size=1, max_size=3), min_size=1, max_size=3),
       st.lists(st.lists(rationals, min_size=1, max_size=3), min_size=1, max_size=3), rationals, rationals)
def test_bivariate_against_evaluation(a, b, s, T):
    def value(P, s, T):
        return sum(c * s**i * T**k for i, row in enumerate(P) for k, c in enumerate(row))

    assert value(kp.bivariate_mul(a, b), s, T) == value(a, s, T) * value(b, s, T)
    assert value(kp.bivariate_sub(a, b), s, T) == value(a, s, T) - value(b, s, T)
    assert kp.poly_eval(kp.bivariate_at(a, T), s) == value(a, s, T)
    padded = kp.bivariate_pad(a, len(a) + 2)
    assert len(padded) == len(a) + 2 and len({len(r) for r in padded}) == 1 and value(padded, s, T) == value(a, s, T)


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_to_fraction_floats_are_the_binary_value(x):
    f = kp.to_fraction(x)
    assert f == Fraction(x) and float(f) == x and kp.to_float(f) == x


class _KeepsExact(float):
    """A float that reports an exact value through as_integer_ratio (as the spec reader's decimals do)."""

    def as_integer_ratio(self):
        return (1, 10)


@pytest.mark.parametrize("text, value", [("0.1", Fraction(1, 10)), (" -1e-3 ", Fraction(-1, 1000)),
                                         (".5", Fraction(1, 2)),
                                         ("-2.5E+2", Fraction(-250)), (Decimal("0.30"), Fraction(3, 10)),
                                         (np.int64(7), Fraction(7)), (np.float64(0.5), Fraction(1, 2)),
                                         (np.float32(0.25), Fraction(1, 4)), (_KeepsExact(0.1), Fraction(1, 10)),
                                         (10**400, Fraction(10**400))])
def test_to_fraction_decimals_strings_numpy(text, value):
    assert kp.to_fraction(text) == value


@pytest.mark.parametrize("bad, words", [(True, "the boolean true"), ("abc", "the string 'abc'"), ("1/10", "the string"),
                                        ("1_0", "the string"), ("nan", "the string"), ("0x1p-3", "the string"),
                                        (float("nan"), "finite"), (float("inf"), "finite"), (Decimal("NaN"), "finite"),
                                        ("1e999999999", "float range"), (Decimal("1e-999999"), "magnitude above"),
                                        (None, "None"), ([1], "a list of 1 item"), ({}, "a table")])
def test_to_fraction_refuses_with_the_field_name(bad, words):
    with pytest.raises(SpecError, match="^plant.a: ") as info:
        kp.to_fraction(bad, "plant.a")
    assert words in info.value.problem and "\n" not in str(info.value)


def test_to_float_overflow():
    assert kp.to_floats((Fraction(10**400, 3), -(10**400), Fraction(1, 3))) == (math.inf, -math.inf, 1 / 3)


def test_trim_and_pad():
    assert kp.trim((Fraction(1), 0, Fraction(0))) == (1,) and kp.trim([0]) == []
    assert kp.pad((1,), 3) == (1, 0, 0) and kp.pad([1, 0, 0], 1) == [1]
    with pytest.raises(ValueError):
        kp.pad((1, 2), 1)


# ----------------------------------------------------------------------------
# the decision: against the roots and an independent exact Routh array
# ----------------------------------------------------------------------------


def _routh_exact(p) -> bool:
    """Hurwitz by the Routh array in Fractions (first column all of one sign, no zero): independent of
    the Bareiss determinants of hurwitz_exact."""
    c = list(kp.trim(tuple(Fraction(x) for x in p)))
    if not c:
        return False
    if len(c) == 1:
        return True
    h = c[::-1]  # highest power first
    rows = [h[0::2], h[1::2]]
    rows[1] += [Fraction(0)] * (len(rows[0]) - len(rows[1]))
    first = [rows[0][0], rows[1][0]]
    for _ in range(len(h) - 2):
        a, b = rows[-2], rows[-1]
        if b[0] == 0:
            return False
        new = [(b[0] * a[k + 1] - a[0] * b[k + 1]) / b[0] for k in range(len(a) - 1)] + [Fraction(0)]
        rows.append(new)
        first.append(new[0])
    return all(x > 0 for x in first) or all(x < 0 for x in first)


small = st.integers(-6, 6)


@given(st.lists(small, min_size=2, max_size=6).filter(lambda p: p[-1] != 0))
def test_point_verdicts_against_routh_and_roots(p):
    got = bool(point_verdicts([tuple(p)])[0])
    assert got == _routh_exact(p)
    roots = np.roots(p[::-1])
    if np.all(np.abs(roots.real) > 1e-6):  # clearly off the axis: the roots decide too
        assert got == bool(np.all(roots.real < 0))


@given(st.lists(small, min_size=2, max_size=5).filter(lambda p: p[-1] != 0))
def test_schur_verdicts_against_roots(p):
    got = bool(point_verdicts([tuple(Fraction(c, 4) for c in p)], discrete=True)[0])
    moduli = np.abs(np.roots(p[::-1]))
    if np.all(np.abs(moduli - 1) > 1e-6):
        assert got == bool(np.all(moduli < 1))


@given(st.lists(small, min_size=3, max_size=5), st.lists(small, min_size=3, max_size=5))
def test_segment_verdicts_against_a_dense_grid(a, b):
    n = max(len(a), len(b))
    a, b = tuple(a) + (0,) * (n - len(a)), tuple(b) + (0,) * (n - len(b))
    got = bool(segment_verdicts([(a, b)])[0])
    grid = [Fraction(k, 64) for k in range(65)]
    members = [tuple((1 - l) * x + l * y for x, y in zip(a, b)) for l in grid]
    sampled = all(_routh_exact(m) for m in members)
    if got:  # a stable segment has every sampled member stable
        assert sampled
    elif sampled:  # a failure the grid misses must lie between grid points: find it exactly
        from kharitonov_ude.analysis._robust import unstable_point_on_segment

        l = unstable_point_on_segment(a, b)
        m = tuple((1 - l) * x + l * y for x, y in zip(a, b))
        assert not _routh_exact(m)


def test_segment_verdicts_ends_and_schur():
    # the ends themselves decide: (1, -1, 1) is not Hurwitz
    assert segment_verdicts([((1, 2, 1), (1, -1, 1)), ((1, 2, 1), (2, 3, 1))]).tolist() == [False, True]
    # z^2 - 1/4 to z^2 + 1/4 (roots +-1/2 to +-j/2) and (z + 1/2)^2 to (z - 1/2)^2 (through z^2 + 1/4):
    # Schur throughout (the roots of z^2 + b z + c, |c| < 1, |b| < 1 + c, stay inside)
    q = Fraction(1, 4)
    assert segment_verdicts([((-q, 0, 1), (q, 0, 1)), ((q, 1, 1), (q, -1, 1))], discrete=True).tolist() == [True, True]
    # families-math note, section 3.3 (b), also the example of segment_is_schur: Schur corners, the edge
    # a4 in [0.012, 0.404] is not Schur throughout (exact decimals)
    f = lambda a4: kp.exact_poly(["-0.028", "-0.127", "-0.118", "0.868", a4, 1])
    assert point_verdicts([f("0.012"), f("0.404")], discrete=True).tolist() == [True, True]
    assert segment_verdicts([(f("0.012"), f("0.404"))], discrete=True).tolist() == [False]


def test_float_inputs_are_the_rationals_they_represent():
    # c0 + c1 s + s^2 + s^3 is Hurwitz iff c1 > c0 (Routh).  (s + 1)(s^2 + 1) is on the boundary; the float
    # 0.1 is a little above 1/10, so c1 = 0.1 > c0 = 1/10 is Hurwitz and the reverse is not, though the
    # float test sees c1 - c0 = 0 in both
    assert point_verdicts([(1.0, 1.0, 1.0, 1.0), (0.1, 0.1, 1.0, 1.0)]).tolist() == [False, False]
    assert Fraction(0.1) > Fraction(1, 10)
    assert point_verdicts([(Fraction(1, 10), 0.1, 1, 1), (0.1, Fraction(1, 10), 1, 1)]).tolist() == [True, False]
    assert segment_verdicts([((1.0, 2.0, 1.0), (1.0, -2.0, 1.0)), ((1.0, 2.0, 1.0), (2.0, 3.0, 1.0))],
                            ends_stable=False).tolist() == [False, True]


def test_caller_floats_give_the_same_verdicts():
    # rows scaled by powers of two (as the decay-rate shift's rows_to_float does) and one row marked unfaithful:
    # the answers are those of the exact polynomials
    polys = [(6, 11, 6, 1), (1, 1, 1, 1), (1, -1, 1, 1), (Fraction(1, 10), 0.1, 1, 1)]
    F = np.array([[float(c) * 2.0**-40 for c in p] for p in polys])
    ok = np.array([True, True, True, False])
    expected = [True, False, False, True]
    assert point_verdicts(polys, floats=(F, ok)).tolist() == point_verdicts(polys).tolist() == expected
    # Hurwitz ends; on the first segment Delta_2(l) = (7 - 3l)^2 - (8 + l)(6 - 5l) = 1 - 8l + 14l^2 < 0
    # for l in ((4 - sqrt 2)/14, (4 + sqrt 2)/14); on the second only the leading coefficient moves
    pairs = [((6, 7, 7, 8), (1, 4, 4, 9)), ((6, 11, 6, 1), (6, 11, 6, 2))]
    P0 = np.array([[float(c) for c in a] for a, _ in pairs]) * 8.0
    P1 = np.array([[float(c) for c in b] for _, b in pairs]) * 8.0
    for ok in ([True, True], [False, True]):
        assert segment_verdicts(pairs, floats=(P0, P1, np.array(ok))).tolist() == [False, True]
    assert segment_verdicts(pairs).tolist() == [False, True]


def test_decimal_strings_reach_the_exact_paths():
    # a decimal string is the decimal it spells (issue 18, item 4), like the Fraction
    from kharitonov_ude.stability._oneparam import parameter_range

    assert parameter_range(["0.1", 1], [1]) == parameter_range([Fraction(1, 10), 1], [1])


def test_box_corners_backstop():
    assert len(kp.box_corners([(0, 1)] * 3 + [(2, 2)])) == 8
    with pytest.raises(SpecError, match="^parameters: 21 uncertain parameters"):
        kp.box_corners([(0, 1)] * 21)
