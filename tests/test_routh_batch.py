"""The batched float Routh verdicts against independent answers: the exact test and numpy's roots (the
float recursion itself is tested against its plain oracle in test_routh_float.py).

Speed itself is measured by ``benchmarks/bench_performance.py``, not here.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError, is_hurwitz, is_hurwitz_batch, root_counts_exact
from kharitonov_ude.stability._routh import is_hurwitz_columns, is_hurwitz_rows, max_real_part, max_real_parts


# ----------------------------------------------------------------------------
# verdicts against independent methods
# ----------------------------------------------------------------------------


@settings(max_examples=40)
@given(
    st.lists(st.lists(st.integers(-20, 60), min_size=4, max_size=10), min_size=1, max_size=30),
    st.integers(1, 8),
)
def test_batched_verdicts_equal_the_exact_test(rows, denominator):
    # Rationals k/denominator: exact counts on Fractions decide; rows on the boundary
    # (imaginary-axis roots) are included, the float test must then defer to the exact one.
    width = len(rows[0])
    rows = [r for r in rows if len(r) == width and r[-1] != 0]
    if not rows:
        return
    c = np.array(rows, dtype=float) / denominator
    exact = [root_counts_exact([Fraction(v, denominator) for v in r])[0] == width - 1 for r in rows]
    assert list(is_hurwitz_batch(c)) == exact
    assert list(is_hurwitz_columns(np.ascontiguousarray(c.T))) == exact


@settings(max_examples=40)
@given(
    st.lists(st.tuples(st.floats(0.05, 4.0), st.floats(0.0, 4.0), st.booleans()), min_size=1, max_size=5),
    st.lists(st.booleans(), min_size=5, max_size=5),
    st.integers(0, 2**32 - 1),
)
def test_batched_verdicts_equal_numpy_roots_away_from_the_axis(factors, flips, seed):
    # Polynomials with known roots, real parts at least 0.05 away from the imaginary axis.
    rng = np.random.default_rng(seed)
    polys = []
    for _ in range(20):
        roots = []
        for (re, im, pair), flip in zip(factors, flips):
            re = (re if flip and rng.random() < 0.3 else -re) * rng.uniform(0.9, 1.1)
            roots += [complex(re, im), complex(re, -im)] if pair and im > 0 else [complex(re, 0)]
        polys.append(np.real(np.polynomial.polynomial.polyfromroots(roots)))
    m = max(len(p) for p in polys)
    polys = np.array([p for p in polys if len(p) == m])
    expected = [bool(np.all(np.roots(p[::-1]).real < 0)) for p in polys]
    assert list(is_hurwitz_batch(polys)) == expected


def test_max_real_parts_equals_numpy_roots_row_by_row():
    rng = np.random.default_rng(3)
    for m in range(1, 10):
        c = rng.normal(size=(12, m + 1))
        c[2, 0] = 0.0  # a root at 0: the np.roots path
        assert np.array_equal(max_real_parts(c), [max_real_part(r) for r in c])


# ----------------------------------------------------------------------------
# bad input: refused as is_hurwitz refuses it (issue 18, "Why" item 5)
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_row_is_refused_as_is_hurwitz_refuses_it(bad):
    # [1, 2, 1] = (s + 1)^2 is Hurwitz; a row with nan or inf has no verdict: before the fix the batch
    # answered [True, False] while is_hurwitz([1, nan, 1]) raised
    with pytest.raises(SpecError, match="finite") as single:
        is_hurwitz([1, bad, 1])
    with pytest.raises(SpecError, match=r"\(row 1\)") as batch:
        is_hurwitz_batch([[1, 2, 1], [1, bad, 1]])
    assert single.value.field == "coefficients[1]" and batch.value.field == "coefficients[1, 1]"
    assert str(batch.value).count("\n") == 0  # one line
    with pytest.raises(SpecError, match=r"coefficients\[0, 2\]"):
        is_hurwitz_batch(np.array([1, 2, bad]))  # one polynomial as a 1-D array


def test_the_package_s_own_arrays_still_report_an_overflowed_row_as_not_hurwitz():
    # the internal entry point keeps "one overflowed member does not stop a batch"
    assert is_hurwitz_rows(np.array([[1.0, 2.0, 1.0], [1.0, np.nan, 1.0]])).tolist() == [True, False]
