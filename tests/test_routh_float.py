"""The float Routh test (``hurwitz_float_verdicts``): against a plain one-polynomial-at-a-time
version of the same computation (bit for bit: verdict and confidence flag), and against
independent answers (exact root counts on the rationals the floats represent, numpy roots).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError, is_hurwitz_batch, root_counts_exact
from kharitonov_ude.stability import _routh_float
from kharitonov_ude.stability._routh import hurwitz_exact, hurwitz_float_verdicts, is_hurwitz_columns, is_hurwitz_rows
from kharitonov_ude.stability._routh_float import FLOAT_CONFIDENCE, chunk_rows, float_verdicts_columns

P = np.polynomial.polynomial

# ----------------------------------------------------------------------------
# the oracle: the same computation, one polynomial at a time, in Python floats
# ----------------------------------------------------------------------------

U = 1.01 * 2.0**-53  # unit roundoff, with room for the rounding of the bounds
TINY = 2.0**-900  # covers the absolute error of a product that underflows (2^-1075)
NORMAL = 2.0**-1022  # the smallest normal float


def _pow2(k: int) -> float:
    return math.inf if k > 1023 else math.ldexp(1.0, k)


def _nan_max(x: float, y: float) -> float:
    """``np.maximum``: NaN if either is NaN."""
    return math.nan if math.isnan(x) or math.isnan(y) else max(x, y)


def reference_verdict(coeffs, tol: float = FLOAT_CONFIDENCE) -> tuple[bool, bool]:
    """(verdict, confident) of one polynomial (lowest power first), the plain way.

    The Routh array is built row by row, highest power first; every entry carries an upper
    bound ``E`` of its rounding error, and a first-column entry counts only when it is clear of
    zero by ``max(tol * (|p_1| + |t_0|), 2 E)``.  Operations in the order the batched code uses
    (so the same floats come out).  Twice the bounds are carried; ``tau`` is their part from
    underflow, the same for every entry of a row.
    """
    c = [float(x) for x in coeffs]
    m = len(c) - 1
    if m < 0 or not all(map(math.isfinite, c)) or c[-1] == 0:
        return False, False
    if c[-1] < 0:
        c = [-x for x in c]
    if any(x <= 0 for x in c):
        return False, True  # a necessary condition fails: certainly not Hurwitz
    if m <= 2:
        return True, True  # positive coefficients suffice
    # s -> 2^shift s balances c_0 and c_m; dividing by 2^e_0 brings z_0 to [1/2, 1).
    e0, em = math.frexp(c[0])[1], math.frexp(c[m])[1]
    shift = (e0 - em + m // 2) // m
    factor, step_factor, z = _pow2(-e0), _pow2(shift), []
    for x in c:
        z.append(x * factor)
        factor *= step_factor
    if not all(NORMAL <= v < math.inf for v in z):
        return False, False  # the scaling would not be exact

    def entry(row, j):
        return row[j] if j < len(row) else 0.0  # the array is zero-padded

    prev, cur = z[m::-2], z[m - 1 :: -2]  # rows s^m and s^(m-1): exact
    e_prev, e_cur = [0.0] * len(prev), [0.0] * len(cur)
    tau_prev = tau_cur = rho_prev = rho_cur = 0.0  # rho: 2 E / entry of the first column
    for step in range(m - 2):  # rows s^(m-2) .. s^1; row s^0 is z_0 > 0
        ratio = prev[0] / cur[0]
        real = (m - step) // 2
        terms = [entry(cur, j + 1) * ratio for j in range(real)]
        nxt = [prev[j + 1] - terms[j] for j in range(real)]
        q = rho_prev + rho_cur
        ratio_b = max(ratio, TINY)  # a quotient that underflows is off by up to 2^-1075
        a = (q * 1.005 + (1.0 + U)) * ratio_b  # ratio (1 + r), r = 1.005 q + 1.01 u
        k = (q * 2.01 + 4.0 * U) * ratio_b  # 2 ratio (r + 1.01 u)
        e_nxt = [
            ((a * entry(e_cur, j + 1) + entry(e_prev, j + 1)) + k * abs(entry(cur, j + 1))) + 2.0 * U * abs(nxt[j])
            for j in range(real)
        ]
        tau_nxt = (a * tau_cur + tau_prev) + 2.0 * TINY
        bound = e_nxt[0] + tau_nxt
        margin = _nan_max((abs(entry(cur, 1)) * ratio + abs(prev[1])) * tol, bound)
        if not nxt[0] > margin:
            return False, nxt[0] < -margin
        prev, cur, e_prev, e_cur = cur, nxt, e_cur, e_nxt
        tau_prev, tau_cur, rho_prev, rho_cur = tau_cur, tau_nxt, rho_cur, bound / nxt[0]
    return True, True


def reference(rows, tol: float = FLOAT_CONFIDENCE):
    out = [reference_verdict(r, tol) for r in np.atleast_2d(np.asarray(rows, dtype=float)).tolist()]
    return np.array([v for v, _ in out], dtype=bool), np.array([k for _, k in out], dtype=bool)


def same(a, b) -> bool:
    return np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def exact_hurwitz(row) -> bool:
    return root_counts_exact([Fraction(x) for x in row])[0] == len(row) - 1


def assert_sound(rows, tol: float = FLOAT_CONFIDENCE):
    """Confident verdicts are the exact ones; the batch verdicts (with the exact fallback) too."""
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    exact = np.array([exact_hurwitz(r) for r in rows.tolist()])
    verdict, confident = hurwitz_float_verdicts(rows, tol)
    assert np.array_equal(verdict[confident], exact[confident]), "a confident float verdict is wrong"
    assert np.array_equal(is_hurwitz_batch(rows), exact)
    return exact, confident


# ----------------------------------------------------------------------------
# the oracle itself against independent answers
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "coeffs, want",
    [
        ([6, 11, 6, 1], (True, True)),  # (s+1)(s+2)(s+3)
        ([1, 1, 1, 1], (False, False)),  # (s+1)(s^2+1): an entry is zero
        ([1, 2, 3, 4], (True, True)),  # c1 c2 = 6 > c0 c3 = 4
        ([4, 1, 1, 1], (False, True)),  # c1 c2 = 1 < c0 c3 = 4: the s^1 entry is -3
        ([-6, -11, -6, -1], (True, True)),  # a negative leading coefficient
        ([1, 3, 0, 1], (False, True)),  # a zero coefficient
        ([1, 3, 3, 0], (False, False)),  # a zero leading coefficient: degree unknown
        ([1, 1, 1, math.nan], (False, False)),
        ([2.0], (True, True)),  # a non-zero constant has no roots
        ([1, 0, 1], (False, True)),  # s^2 + 1: a zero coefficient
        ([3, 3, 3, 1, 1], (False, False)),  # s^4 + s^3 + 3 s^2 + 3 s + 3: a zero pivot
    ],
)
def test_oracle_on_known_cases(coeffs, want):
    assert reference_verdict(coeffs) == want
    assert same(hurwitz_float_verdicts([coeffs]), (np.array([want[0]]), np.array([want[1]])))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-20, 40), min_size=1, max_size=10), st.integers(1, 9))
def test_oracle_confident_verdicts_are_exact(ints, lead):
    # Small integers hit zero pivots and imaginary-axis roots often.
    row = [float(v) for v in ints] + [float(lead)]
    verdict, confident = reference_verdict(row)
    if confident:
        assert verdict == hurwitz_exact([int(v) for v in row])


# ----------------------------------------------------------------------------
# the batched implementation against the oracle, bit for bit
# ----------------------------------------------------------------------------

coefficient = st.one_of(
    st.floats(0.01, 100.0),
    st.floats(-1.0, 1.0),
    st.sampled_from([0.0, 1.0, 2.0, -3.0, 1e-200, 1e200, 2.0**-101, 2.0**101, 5e-324, math.inf, math.nan]),
)


@settings(max_examples=80, deadline=None)
@given(m=st.integers(0, 13), data=st.data())
def test_batch_equals_the_oracle_on_mixed_rows(m, data):
    rows = data.draw(st.lists(st.lists(coefficient, min_size=m + 1, max_size=m + 1), min_size=1, max_size=30))
    c = np.array(rows)
    ref = reference(c)
    assert same(hurwitz_float_verdicts(c), ref)
    assert same(float_verdicts_columns(np.ascontiguousarray(c.T)), ref)
    assert same(float_verdicts_columns(c.T), ref)  # a strided view, read in place


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.floats(1e-7, 2.0), st.floats(0.0, 10.0)), min_size=1, max_size=10),
    st.integers(-6, 6),
    st.sampled_from([FLOAT_CONFIDENCE, 1e-12, 1e-15, 0.0]),
    st.integers(0, 2**32 - 1),
)
def test_batch_equals_the_oracle_near_the_axis_and_across_scales(pairs, scale, tol, seed):
    # Products of quadratics with roots close to the imaginary axis (where the rounding-error
    # bounds decide, the more so for a small tol) at time scales 10^scale, with perturbed copies.
    roots = []
    for re, im in pairs:
        roots += [complex(-re, im), complex(-re, -im)] if im > 0 else [complex(-re, 0)]
    base = np.real(P.polyfromroots(np.array(roots) * 10.0**scale))
    rng = np.random.default_rng(seed)
    c = base * (1 + rng.normal(0, 1e-6, (200, base.size)))
    ref = reference(c, tol)
    assert same(hurwitz_float_verdicts(c, tol), ref)
    assert same(hurwitz_float_verdicts(c[:4], tol), (ref[0][:4], ref[1][:4]))


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("m", [1, 2, 3, 4, 5, 7, 8, 11, 16, 31])
@pytest.mark.parametrize("spread", [0.001, 0.05, 3.0])
def test_batch_equals_the_oracle_across_chunks(m, spread):
    # More polynomials than one chunk; Hurwitz and not, in a box around a Hurwitz polynomial.
    rng = np.random.default_rng(m)
    base = P.polyfromroots(-rng.uniform(0.2, 3.0, m))
    n = chunk_rows(m) + 777
    c = base * np.exp(rng.uniform(-spread, spread, (n, m + 1)))
    ref = reference(c)
    assert same(hurwitz_float_verdicts(c), ref)
    assert same(float_verdicts_columns(np.ascontiguousarray(c.T)), ref)
    assert ref[0].any() or spread > 0.001 or m > 16  # the test sees Hurwitz rows


def test_extreme_scales_nan_inf_and_signs():
    rows = [
        [1e-300, 3e-300, 3e-300, 1e-300],  # (s + 1)^3 scaled: Hurwitz
        [1e300, 3e300, 3e300, 1e300],
        [np.nan, 1, 1, 1],
        [np.inf, 1, 1, 1],
        [1, 1, 1, -np.inf],
        [-1, -3, -3, -1],  # negative leading: the negative of a Hurwitz polynomial
        [1, 3, 0, 1],
        [1, 3, 3, 0],  # zero leading
        [1, 2, 3, 4],  # c2 c1 = 6 > c3 c0 = 4: Hurwitz
        [4, 1, 1, 1],  # c2 c1 = 1 < c3 c0 = 4: not
        [1e-320, 1, 1, 1e300],  # a subnormal constant (its scaling factor overflows); c1 c2 > c0 c3: Hurwitz
    ]
    c = np.array(rows * 3, dtype=float)
    assert same(hurwitz_float_verdicts(c), reference(c))
    want = [True, True, False, False, False, True, False, False, True, False, True]
    assert not hurwitz_float_verdicts(rows[-1])[1][0]  # decided exactly
    assert list(is_hurwitz_rows(np.array(rows, dtype=float))) == want  # the package's arrays: nan, inf not Hurwitz
    with pytest.raises(SpecError, match=r"coefficients\[2, 0\]"):
        is_hurwitz_batch(np.array(rows, dtype=float))  # the public batch refuses them, as is_hurwitz does
    assert list(is_hurwitz_columns(np.array(rows, dtype=float).T)) == want


def test_zero_pivots_in_a_batch():
    # s^4 + s^3 + s^2 + s + 1 meets a zero pivot; the rows after it divide by zero.
    rng = np.random.default_rng(0)
    c = np.vstack([np.ones((1, 5)), 1 + rng.random((99, 5)), [[1, 2, 3, 2, 1]]])
    assert same(hurwitz_float_verdicts(c), reference(c))
    exact = [root_counts_exact(row.tolist())[0] == 4 for row in c]
    assert list(is_hurwitz_batch(c)) == exact and not exact[0]


def test_degrees_above_the_tame_limit_check_their_scaling(monkeypatch):
    # Past _TAME_DEGREE every row is checked for an exact scaling; the answers do not change.
    rng = np.random.default_rng(5)
    c = P.polyfromroots(-rng.uniform(0.5, 2.0, 9)) * np.exp(rng.uniform(-0.3, 0.3, (500, 10)))
    ref = hurwitz_float_verdicts(c)
    monkeypatch.setattr(_routh_float, "_TAME_DEGREE", 2)
    assert same(hurwitz_float_verdicts(c), ref)


def test_empty_and_degenerate_shapes():
    assert [a.shape for a in hurwitz_float_verdicts(np.zeros((0, 4)))] == [(0,), (0,)]
    assert [a.tolist() for a in hurwitz_float_verdicts(np.zeros((2, 0)))] == [[False, False], [False, False]]
    assert [a.tolist() for a in hurwitz_float_verdicts([1.0, 3.0, 3.0, 1.0])] == [[True], [True]]
    assert [a.tolist() for a in float_verdicts_columns(np.zeros((4, 0)))] == [[], []]


# ----------------------------------------------------------------------------
# the batched implementation against independent answers
# ----------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.integers(1, 12), st.integers(-3, 3), st.integers(0, 60)), min_size=1, max_size=9),
    st.sampled_from([FLOAT_CONFIDENCE, 1e-15, 0.0]),
    st.sampled_from([0, -600, 400]),
)
def test_near_axis_products_get_no_wrong_confident_verdict(factors, tol, exponent):
    # Products of s^2 + eps s + w^2 with eps = +-2^-k (tiny, either sign) and dyadic w^2, times
    # 2^exponent: the floats are the exact coefficients; with tol = 0 only the error bounds decide.
    c = [Fraction(2) ** exponent]
    for w2, sign, k in factors:
        c = polymul(c, [Fraction(w2, 4), Fraction(sign, 2**k), Fraction(1)])
    floats = [float(x) for x in c]
    if [Fraction(x) for x in floats] != c:
        return  # not exact in binary64
    assert_sound([floats], tol)


def polymul(a, b):
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.05, 4.0), st.floats(0.0, 4.0), st.booleans(), st.booleans()), min_size=1, max_size=6),
    st.floats(0.01, 100.0),
)
def test_verdicts_equal_numpy_roots_away_from_the_axis(factors, gain):
    roots = []
    for re, im, pair, unstable in factors:
        re = re if unstable else -re
        roots += [complex(re, im), complex(re, -im)] if pair and im > 0 else [complex(re, 0)]
    c = gain * np.real(P.polyfromroots(roots))
    want = max(r.real for r in roots) < 0
    assert bool(np.all(np.roots(c[::-1]).real < 0)) == want
    verdict, confident = hurwitz_float_verdicts(c)
    assert verdict[0] == want or not confident[0]
    assert is_hurwitz_batch(c[None, :])[0] == want


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0.1, 10.0), min_size=4, max_size=12), st.integers(-900, 900), st.integers(-40, 40))
def test_power_of_two_scalings_give_identical_answers(coeffs, j, k):
    # c -> 2^j c (overall) and s -> 2^k s: the scaled floats are exact, the answers identical.
    c = np.array(coeffs)
    with np.errstate(over="ignore"):
        scaled = np.ldexp(c, j + k * np.arange(c.size))
    if not (np.all(np.isfinite(scaled)) and np.all(np.abs(scaled) >= np.finfo(float).tiny)):
        return
    assert same(hurwitz_float_verdicts(scaled), hurwitz_float_verdicts(c))


@pytest.mark.parametrize("scale", [1e-150, 1e150, 2.0**-600])
def test_decimal_scalings_keep_the_verdict(scale):
    base = np.array([[25, 12.25, 1.175, 0.005], [1 - 1e-12, 1, 1, 1], [1 + 1e-12, 1, 1, 1], [1, 1, 1, 1]])
    exact, _ = assert_sound(base)
    assert exact.tolist() == [True, True, False, False]
    assert np.array_equal(assert_sound(base * scale)[0], exact)


def _near_axis_degree_19(seed: int, count: int) -> np.ndarray:
    """Products of quadratics s^2 + a s + w^2, some with |a| in 1e-14 .. 1e-4, and a linear factor."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(count):
        c = np.array([1.0])
        for _ in range(9):
            w = rng.uniform(0.1, 10)
            a = rng.choice([1, -1]) * 10 ** rng.uniform(-14, -4) if rng.random() < 0.3 else rng.uniform(0.01, 3)
            c = P.polymul(c, [w * w, a, 1.0])
        rows.append(P.polymul(c, [rng.uniform(0.1, 5), 1.0]))
    return np.array(rows)


@pytest.mark.parametrize("tol", [FLOAT_CONFIDENCE, 0.0])
def test_the_error_bounds_alone_keep_confident_verdicts_exact(monkeypatch, tol):
    # With tol = 0 only the running rounding-error bounds stand between a float sign and a
    # wrong verdict; without them (u = tiny = 0) some of these rows get wrong confident verdicts.
    rows = _near_axis_degree_19(2025, 300)
    exact = np.array([hurwitz_exact(r.tolist()) for r in rows])
    assert 0 < exact.sum() < len(rows)
    verdict, confident = hurwitz_float_verdicts(rows, tol)
    assert np.array_equal(verdict[confident], exact[confident]) and confident.any()
    assert same((verdict, confident), reference(rows, tol))
    if tol == 0.0:
        monkeypatch.setattr(_routh_float, "_U", 0.0)
        monkeypatch.setattr(_routh_float, "_TINY", 0.0)
        verdict, confident = hurwitz_float_verdicts(rows, tol)
        assert np.any(verdict[confident] != exact[confident])
