"""Routh–Hurwitz: exact counts, special cases, batched float test."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kharitonov_ude import (
    SpecError,
    hurwitz_matrix,
    is_hurwitz,
    is_hurwitz_batch,
    root_counts_exact,
    routh_array,
)
from kharitonov_ude.stability._routh import hurwitz_float_verdicts


def asc(*descending):
    """Coefficients written highest power first, as in textbooks, to our lowest-first order."""
    return list(descending)[::-1]


# --- special cases with known answers ----------------------------------------------------------


def test_zero_first_entry_two_rhp_roots():
    # s^4 + s^3 + 3 s^2 + 3 s + 3: the s^2 row starts with 0 (3 - 3), the epsilon method gives
    # two sign changes; the roots (numpy: 0.17 +- 1.28j, -0.67 +- 1.04j) confirm two in the RHP.
    p = asc(1, 1, 3, 3, 3)
    r = routh_array(p)
    assert (r.lhp, r.imaginary, r.rhp) == (2, 0, 2)
    assert r.sign_changes == 2
    assert any("zero first entry" in e for e in r.events)
    assert np.sum(np.roots(p[::-1]).real > 0) == 2
    assert not is_hurwitz(p)


def test_zero_row_four_imaginary_roots():
    # s^6 + 2 s^5 + 8 s^4 + 12 s^3 + 20 s^2 + 16 s + 16 = (s^2 + 4)(s^2 + 2)(s^2 + 2 s + 2)
    # (expand to check): roots +-2j, +-j sqrt(2) on the axis, -1 +- j in the LHP.  The s^3 row is
    # all zero; the auxiliary polynomial 2 s^4 + 12 s^2 + 16 = 2 (s^2 + 4)(s^2 + 2).
    p = asc(1, 2, 8, 12, 20, 16, 16)
    factors = np.polynomial.polynomial.polymul(
        np.polynomial.polynomial.polymul([4, 0, 1], [2, 0, 1]), [2, 2, 1]
    )
    assert factors.tolist() == p
    r = routh_array(p)
    assert (r.lhp, r.imaginary, r.rhp) == (2, 4, 0)
    assert any("all zero" in e for e in r.events)
    assert r.rows[3][:3] == (Fraction(8), Fraction(24), Fraction(0))  # d/ds of 2s^4 + 12s^2 + 16
    assert not r.hurwitz and not is_hurwitz(p)


@pytest.mark.parametrize(
    "descending, counts",
    [
        ((1, 0, 1), (0, 2, 0)),  # s^2 + 1
        ((1, 0), (0, 1, 0)),  # s
        ((1, 1, 0), (1, 1, 0)),  # s (s + 1)
        ((1, 0, -1), (1, 0, 1)),  # (s - 1)(s + 1): a mirror pair off the axis
        ((1, 3, 3, 1), (3, 0, 0)),  # (s + 1)^3
        ((1, 0, 2, 0, 1), (0, 4, 0)),  # (s^2 + 1)^2: double imaginary pair
        ((1, -3, 3, -1), (0, 0, 3)),  # (s - 1)^3
        ((1, 1, 1, 1), (1, 2, 0)),  # (s + 1)(s^2 + 1)
        ((1, 2, 3, 6, 5, 3), (3, 0, 2)),  # zero first entry in the s^3 row; numpy roots: 2 RHP
    ],
)
def test_counts_on_known_factorizations(descending, counts):
    p = asc(*descending)
    assert root_counts_exact(p) == counts
    assert is_hurwitz(p) == (counts[0] == len(p) - 1)


def test_exact_accepts_fractions_and_ints():
    assert is_hurwitz([Fraction(1, 3), Fraction(1), Fraction(1)])
    assert root_counts_exact([Fraction(1, 10**30), 1, 1]) == (2, 0, 0)


def test_zero_polynomial_is_an_error():
    with pytest.raises(SpecError):
        root_counts_exact([0, 0])


def test_hurwitz_matrix_layout():
    # a0 + a1 s + a2 s^2 + a3 s^3: H = [[a2, a0, 0], [a3, a1, 0], [0, a2, a0]]
    H = hurwitz_matrix([1.0, 2.0, 3.0, 4.0])
    assert H.tolist() == [[3, 1, 0], [4, 2, 0], [0, 3, 1]]


# --- float test: confidence and fallback -----------------------------------------------------------


def test_float_test_doubts_imaginary_axis_roots_and_exact_decides():
    # (s + 1)(s^2 + 1): a float Routh entry is 0 up to rounding; the row is left in doubt.
    verdict, confident = hurwitz_float_verdicts([[1.0, 1.0, 1.0, 1.0]])
    assert not confident[0]
    assert not is_hurwitz_batch([[1.0, 1.0, 1.0, 1.0]])[0]


def test_hair_inside_is_hurwitz_and_hair_outside_is_not():
    # (s + 1)(s^2 + e s + 1) = s^3 + (1 + e) s^2 + (1 + e) s + 1 is Hurwitz iff e > 0.
    for e, expected in ((1e-13, True), (-1e-13, False), (0.0, False)):
        c = [1.0, 1.0 + e, 1.0 + e, 1.0]
        exact = root_counts_exact(c)[0] == 3
        assert exact == expected  # 1 + 1e-13 is a float distinct from 1
        assert is_hurwitz_batch([c])[0] == exact


def test_scaling_does_not_change_verdicts():
    base = np.array([25, 12.25, 1.175, 0.005])  # the servo's P22 vertex
    for scale in (1e-150, 1e-30, 1.0, 1e30, 1e150):
        assert is_hurwitz_batch([base * scale])[0]
        assert not is_hurwitz_batch([np.array([1.0, 1.0, 1.0, 1.0]) * scale])[0]


def test_negative_leading_coefficient():
    assert is_hurwitz_batch([[-1.0, -3.0, -3.0, -1.0]])[0]  # -(s+1)^3


# --- property tests ----------------------------------------------------------------------------------


@st.composite
def well_conditioned_roots(draw):
    """Roots with real parts bounded away from the imaginary axis (|Re| >= 0.05), modulus <= 10."""
    m = draw(st.integers(1, 10))
    roots = []
    while len(roots) < m:
        re = draw(st.floats(0.05, 5.0)) * draw(st.sampled_from([-1.0, -1.0, 1.0]))
        if m - len(roots) >= 2 and draw(st.booleans()):
            im = draw(st.floats(0.05, 8.0))
            roots += [complex(re, im), complex(re, -im)]
        else:
            roots.append(re)
    return roots


@given(well_conditioned_roots(), st.floats(0.01, 100.0))
def test_batched_routh_agrees_with_roots(roots, gain):
    coeffs = gain * np.real(np.poly(roots))[::-1]
    expected = max(r.real for r in roots) < 0
    assert is_hurwitz_batch(coeffs[None, :])[0] == expected
    assert (root_counts_exact(coeffs.tolist())[0] == len(roots)) == expected


@given(st.lists(st.floats(-10, 10), min_size=2, max_size=9), st.floats(0.1, 10))
def test_exact_agrees_with_float_away_from_the_boundary(low, lead):
    coeffs = np.array(low + [lead])
    roots = np.roots(coeffs[::-1])
    assume(np.min(np.abs(roots.real)) > 1e-3 * max(1.0, np.max(np.abs(roots))))
    lhp, imag, rhp = root_counts_exact(coeffs.tolist())
    assert imag == 0
    assert rhp == int(np.sum(roots.real > 0))
    assert is_hurwitz_batch(coeffs[None, :], exact_fallback=False)[0] == (rhp == 0)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@given(st.lists(st.integers(-6, 6), min_size=2, max_size=8))
def test_exact_counts_agree_with_roots_for_integer_polynomials(low):
    # Integer coefficients hit the special cases often; numpy roots decide where they are clear.
    coeffs = low + [1]
    lhp, imag, rhp = root_counts_exact(coeffs)
    assert lhp + imag + rhp == len(coeffs) - 1
    roots = np.roots(coeffs[::-1])
    clear = np.abs(roots.real) > 1e-6
    assert rhp >= int(np.sum(clear & (roots.real > 0)))
    assert lhp >= int(np.sum(clear & (roots.real < 0)))
    assert is_hurwitz_batch([coeffs])[0] == (lhp == len(coeffs) - 1)


def test_empty_input_is_a_spec_error():
    with pytest.raises(SpecError, match="coefficients"):
        is_hurwitz([])
    with pytest.raises(SpecError, match="coefficients"):
        is_hurwitz_batch(np.zeros((3, 0)))


@given(st.lists(st.integers(-6, 6), min_size=1, max_size=9), st.integers(1, 3))
def test_the_two_exact_tests_agree(low, lead):
    # Two independent exact methods: Bareiss pivots of the Hurwitz matrix (the verdict used for
    # rows in doubt) and the Sturm/Cauchy-index root counts.  Small integers hit the zero-pivot
    # and zero-row special cases often.
    from kharitonov_ude.stability._routh import hurwitz_exact

    coeffs = low + [lead]
    assert hurwitz_exact(coeffs) == (root_counts_exact(coeffs)[0] == len(coeffs) - 1)
    assert hurwitz_exact([Fraction(c, 7) for c in coeffs]) == hurwitz_exact(coeffs)
