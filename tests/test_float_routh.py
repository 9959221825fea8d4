"""The float Routh test: the fast batched path gives the reference path's verdicts and flags
(mixed rows, near the axis, across scales and chunk sizes, nan/inf, zero pivots), and the
batched verdicts equal the exact test and numpy's roots.

Speed itself is measured by ``benchmarks/bench_performance.py``, not here.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import is_hurwitz_batch, root_counts_exact
from kharitonov_ude.stability import _routh
from kharitonov_ude.stability._routh import (
    SMALL_BATCH,
    _float_verdicts_normalised,
    _small_float_verdicts,
    chunk_rows,
    float_verdicts_columns,
    hurwitz_float_verdicts,
    is_hurwitz_columns,
    max_real_part,
    max_real_parts,
)


def _numpy_path(c):
    """hurwitz_float_verdicts without the small-batch Python path."""
    return _routh._verdicts(np.asarray(c, dtype=float), _routh.FLOAT_CONFIDENCE, columns=False)


def _same(a, b):
    return np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


# ----------------------------------------------------------------------------
# the fast float path against the normalised reference path (same verdicts and flags)
# ----------------------------------------------------------------------------

coefficient = st.one_of(
    st.floats(0.01, 100.0),
    st.floats(-1.0, 1.0),
    st.sampled_from([0.0, 1.0, 2.0, 1e-200, 1e200, 2.0**-101, 2.0**101]),
)


@given(m=st.integers(1, 13), data=st.data())
def test_fast_path_equals_reference_on_mixed_rows(m, data):
    rows = data.draw(st.lists(st.lists(coefficient, min_size=m + 1, max_size=m + 1), min_size=1, max_size=40))
    c = np.array(rows)
    ref = _float_verdicts_normalised(c)
    assert _same(_numpy_path(c), ref)
    assert _same(hurwitz_float_verdicts(c), ref)
    assert _same(float_verdicts_columns(np.ascontiguousarray(c.T)), ref)


@settings(max_examples=40)
@given(
    st.lists(st.tuples(st.floats(1e-7, 2.0), st.floats(0.0, 10.0)), min_size=1, max_size=10),
    st.integers(-6, 6),
    st.integers(0, 2**32 - 1),
)
def test_fast_path_equals_reference_near_the_axis_and_across_scales(pairs, scale, seed):
    # Products of quadratics with roots close to the imaginary axis (where the rounding-error
    # bounds decide) and time scales 10^scale (large and small Routh ratios); with perturbed copies.
    roots = []
    for re, im in pairs:
        roots += [complex(-re, im), complex(-re, -im)] if im > 0 else [complex(-re, 0)]
    base = np.real(np.polynomial.polynomial.polyfromroots(np.array(roots) * 10.0**scale))
    rng = np.random.default_rng(seed)
    c = base * (1 + rng.normal(0, 1e-6, (300, base.size)))
    ref = _float_verdicts_normalised(c)
    assert _same(_numpy_path(c), ref)
    assert _same(hurwitz_float_verdicts(c[:SMALL_BATCH]), _float_verdicts_normalised(c[:SMALL_BATCH]))


@settings(max_examples=30)
@given(
    st.integers(4, 16),
    st.sampled_from([1e-9, 1e-12, 1e-14, 1e-15, 1e-16]),
    st.floats(0.0, 3.0),
    st.integers(0, 2**32 - 1),
)
def test_per_row_bounds_decide_as_the_full_bounds(m, tol, spread, seed):
    # With a small tol the rounding-error bounds, not tol, set the margin: rows whose per-row
    # bounds were too small would then be decided differently from the reference.
    rng = np.random.default_rng(seed)
    base = np.polynomial.polynomial.polyfromroots(-rng.uniform(0.05, 3.0, m) * np.exp(rng.uniform(-spread, spread, m)))
    c = base * np.exp(rng.normal(0, 1e-3, (700, m + 1)))
    ref = _float_verdicts_normalised(c, tol)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(_routh, "SCALAR_BOUNDS_GIVE_UP", 2.0)  # never give the per-row bounds up
        got = _routh._verdicts(c, tol, columns=False)
    assert _same(got, ref)


def _reference_error_bounds(c):
    """The reference's running error bounds, step by step (its loop, recorded): a list of
    (rows clearly positive so far, bounds of the new row's entries)."""
    z = _routh._normalise(np.asarray(c, dtype=float))
    n, m = z.shape[0], z.shape[1] - 1
    d, width = z[:, ::-1], m // 2 + 1
    prev, cur = np.zeros((n, width)), np.zeros((n, width))
    prev[:, : (m + 2) // 2], cur[:, : (m + 1) // 2] = d[:, 0::2], d[:, 1::2]
    ep, ec = np.zeros_like(prev), np.zeros_like(cur)
    u, tiny, tol = np.finfo(float).eps / 2, 2.0**-1070, _routh.FLOAT_CONFIDENCE
    ok, out = np.ones(n, dtype=bool), []
    with np.errstate(all="ignore"):
        for _ in range(m - 1):
            ratio = prev[:, 0] / cur[:, 0]
            terms = ratio[:, None] * cur[:, 1:]
            nxt = prev[:, 1:] - terms
            r = 2.01 * (ep[:, 0] / prev[:, 0] + ec[:, 0] / cur[:, 0]) + 1.01 * u
            en = (np.abs(ratio) * (1.0 + r))[:, None] * ec[:, 1:]
            en += ep[:, 1:]
            en += np.abs(terms) * (r + 1.01 * u)[:, None]
            en += 1.01 * u * np.abs(nxt) + tiny
            out.append((ok.copy(), en))
            margin = np.maximum(tol * (np.abs(prev[:, 1]) + np.abs(terms[:, 0])), 2.0 * en[:, 0])
            ok &= nxt[:, 0] > margin
            prev, ep = cur, ec
            cur, ec = np.zeros_like(cur), np.zeros_like(ec)
            cur[:, : width - 1], ec[:, : width - 1] = nxt, en
    return out


@settings(max_examples=30)
@given(st.integers(4, 16), st.floats(0.0, 3.0), st.floats(1e-6, 0.3), st.integers(0, 2**32 - 1))
def test_per_row_bounds_dominate_the_reference_bounds(m, spread, noise, seed):
    # The soundness of the per-row bounds: at every step, for every row still undecided,
    # F >= the reference's bound of the first column, G of the second, H of all others.
    rng = np.random.default_rng(seed)
    base = np.polynomial.polynomial.polyfromroots(-rng.uniform(0.05, 3.0, m) * np.exp(rng.uniform(-spread, spread, m)))
    c = np.abs(base * np.exp(rng.normal(0, noise, (300, m + 1))))
    c = c[np.all((c >= 2.0**-100) & (c <= 2.0**100), axis=1)]
    ws = _routh._Workspace(m, c.shape[0])
    ws.flags[0].fill(True)
    ws.flags[1].fill(False)
    record = []
    with np.errstate(all="ignore"):
        _routh._normalise_tame(np.ascontiguousarray(c.T), ws)
        _routh._routh_values(m, c.shape[0], _routh.FLOAT_CONFIDENCE, ws, record)
    reference = _reference_error_bounds(c)
    assert record
    for (ok, (F, G, H)), (ok_ref, en) in zip(record, reference):
        assert np.array_equal(ok, ok_ref)  # the same rows are still undecided (same entries)
        assert np.all(F[ok] >= en[ok, 0])
        assert np.all(G[ok] >= en[ok, 1]) if en.shape[1] > 1 else True
        if en.shape[1] > 2:
            assert np.all(H[ok] >= en[ok, 2:].max(axis=1))


@pytest.mark.parametrize("per_row_bounds", [True, False])
@pytest.mark.parametrize("m", [1, 2, 3, 4, 5, 7, 8, 11, 16, 31])
@pytest.mark.parametrize("spread", [0.001, 0.05, 3.0])
def test_fast_path_equals_reference_across_chunks(monkeypatch, m, spread, per_row_bounds):
    # More rows than one chunk; stable and unstable members of a box around a stable polynomial;
    # with the per-row bounds first (default from degree 6) and with the full bounds only.
    if not per_row_bounds:
        monkeypatch.setattr(_routh, "SCALAR_BOUNDS_FROM", 99)
    rng = np.random.default_rng(m)
    base = np.polynomial.polynomial.polyfromroots(-rng.uniform(0.2, 3.0, m))
    n = chunk_rows(m) + 777
    c = base * np.exp(rng.uniform(-spread, spread, (n, m + 1)))
    ref = _float_verdicts_normalised(c)
    assert _same(hurwitz_float_verdicts(c), ref)
    assert 0 < ref[0].sum() or spread > 0.001 or m > 16  # the test sees stable rows


def test_extreme_scales_nan_inf_and_signs_go_the_careful_way():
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
    ]
    c = np.array(rows * 3, dtype=float)
    ref = _float_verdicts_normalised(c)
    assert _same(_numpy_path(c), ref)
    assert _same(hurwitz_float_verdicts(c), ref)
    assert list(is_hurwitz_batch(np.array(rows, dtype=float))) == [True, True, False, False, False, True, False, False, True, False]


def test_zero_pivots_in_a_batch():
    # s^4 + s^3 + s^2 + s + 1 meets a zero pivot; the rows after it divide by zero.
    rng = np.random.default_rng(0)
    c = np.vstack([np.ones((1, 5)), 1 + rng.random((99, 5)), [[1, 2, 3, 2, 1]]])
    assert _same(_numpy_path(c), _float_verdicts_normalised(c))
    exact = [root_counts_exact(row.tolist())[0] == 4 for row in c]
    assert list(is_hurwitz_batch(c)) == exact and not exact[0]


def test_the_fast_path_takes_moderate_rows_without_the_reference(monkeypatch):
    monkeypatch.setattr(_routh, "_float_verdicts_normalised", None)  # would raise if called
    c = np.polynomial.polynomial.polyfromroots([-1, -2, -3, -4, -5]) * (1 + np.random.default_rng(1).random((500, 6)))
    verdict, confident = hurwitz_float_verdicts(c)
    assert confident.all() and verdict.shape == (500,)


@given(st.lists(st.lists(st.floats(-5, 5), min_size=2, max_size=12).filter(lambda r: r[-1] != 0), min_size=1, max_size=SMALL_BATCH))
def test_small_python_path_equals_numpy_path(rows):
    width = max(len(r) for r in rows)
    rows = [r for r in rows if len(r) == width]
    small = _small_float_verdicts(rows, _routh.FLOAT_CONFIDENCE)
    if small is not None:
        assert _same((np.array(small[0]), np.array(small[1])), _numpy_path(rows))
        assert _same((np.array(small[0]), np.array(small[1])), _float_verdicts_normalised(np.array(rows)))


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
