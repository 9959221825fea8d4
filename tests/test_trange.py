"""Exact one-parameter stability sets and admissible filter time constants (issue 3)."""

from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kharitonov_ude import (
    IntervalPlant,
    ReferenceModel,
    SpecError,
    UDEDesign,
    admissible_T,
    check_design,
    common_parameter_range,
    example,
    is_hurwitz,
    parameter_range,
)
from kharitonov_ude.exact import _poly as kp
from kharitonov_ude.exact import _realroots as rr
from kharitonov_ude.cli._cli import main
from kharitonov_ude.symbolic._symbolic_trange import solve_T_conditions, vertex_conditions

ROOT = Path(__file__).resolve().parents[1]


def design(am, f_lower, f_upper, k=None, T=None):
    n = len(am)
    return UDEDesign(IntervalPlant([0.0] * n, f_lower, f_upper), ReferenceModel(am), k, T)


def member(D, N, q):
    L = max(len(D), len(N))
    D = list(D) + [0] * (L - len(D))
    N = list(N) + [0] * (L - len(N))
    return [Fraction(d) + Fraction(q) * Fraction(n) for d, n in zip(D, N)]


def exact_hurwitz(coeffs) -> bool:
    c = [Fraction(x) for x in coeffs]
    while c and c[-1] == 0:
        c.pop()
    if len(c) <= 1:
        return bool(c)  # a non-zero constant has no roots; the zero polynomial is not Hurwitz
    return is_hurwitz(c)


# ----------------------------------------------------------------------------
# published and hand-derived values
# ----------------------------------------------------------------------------


def test_servo_box_has_no_upper_bound_on_T():
    # Paper, section 4.2: ks/J in [0, 425], bs/J in [0, 25], Pm = s^2 + 10 s + 25, K = 0.
    # Pc = T s^3 + (1 + T(10 + f2)) s^2 + (10 + T(25 + f1)) s + 25 has positive
    # coefficients and (1 + T(10 + f2))(10 + T(25 + f1)) - 25 T > 0 for every T > 0.
    result = admissible_T(example("servo"), exact=True)
    assert result.intervals == ((0.0, None),)
    assert result.T_max is None and result.T_max_exact is None
    assert all(r.intervals == ((0.0, None),) for r in result.per_vertex.values())
    for T in np.geomspace(1e-6, 1e6, 49):
        assert check_design(example("servo"), T).robustly_stable


def test_first_order_T_max_is_exactly_one():
    # x' = f x + u, 0.5 <= f <= 2, am = 1, k = 0 (paper, section 4.1, linearised):
    # Pc = T s^2 + (1 + T(1 + f1)) s + 1, f1 = -f in [-2, -0.5]: stable iff T < 1.
    result = admissible_T(example("first-order"))
    assert result.T_max == 1.0 and result.intervals == ((0.0, 1.0),)
    assert set(result.limiting) == {"P11", "P12"}  # the vertices with f1 = -2
    exact = admissible_T(example("first-order"), exact=True)
    assert exact.T_max_exact == 1 and isinstance(exact.T_max_exact, sp.Integer)
    assert exact.exact_intervals == ((0, 1),)


def test_polyx_stabint_demo_exact():
    # PolyX (Polynomial Toolbox for Matlab) `stabint` demo: s^4+6s^3+12s^2+10s+3 + q(s^3+s)
    # is stable exactly for q > -(17 - sqrt(33))/2.  By hand: Hurwitz iff 6 + q > 0, 10 + q > 0,
    # 12(6+q) - (10+q) = 62 + 11q > 0 and (10+q)(62+11q) - 3(6+q)^2 = 8(q^2 + 17q + 64) > 0.
    r = parameter_range([3, 10, 12, 6, 1], [0, 1, 0, 1], exact=True)
    expected = -(17 - sp.sqrt(33)) / 2
    assert len(r.intervals) == 1 and r.intervals[0][1] is None
    assert r.intervals[0][0] == pytest.approx(float(expected), rel=1e-12)
    assert sp.simplify(r.exact_intervals[0][0] - expected) == 0
    assert r.exact_intervals[0][1] is None
    assert not r.contains(float(expected) - 1e-9) and r.contains(float(expected) + 1e-9)


def test_bounded_gain_interval():
    # s^5 + s^4 + 4 s^3 + 4K s^2 + 2K s + K: stable for 0.53611597593 < K < 0.932634024069
    # (Routh-Hurwitz textbook exercise; the ends are where s^2 + alpha divides the polynomial,
    # alpha^2 - 4 alpha + 2K = alpha^2 - 4K alpha + K = 0).
    r = parameter_range([0, 0, 0, 4, 1, 1], [1, 2, 4], exact=True)
    (lo, hi), = r.intervals
    assert lo == pytest.approx(0.53611597593, abs=1e-11) and hi == pytest.approx(0.932634024069, abs=1e-11)
    alpha, K = sp.symbols("alpha K")
    ends = sp.solve([alpha**2 - 4 * alpha + 2 * K, alpha**2 - 4 * K * alpha + K], [alpha, K])
    values = sorted(float(k) for a, k in ends if float(a) > 0)
    assert values == pytest.approx([lo, hi], rel=1e-12)
    for exact_end, value in zip(r.exact_intervals[0], (lo, hi)):
        assert abs(float(exact_end) - value) < 1e-14


@pytest.mark.slow  # dense sampling of 3001 T values against the exact set
def test_disconnected_T_set_with_radical_ends():
    # Constructed (found by a search over small integer designs): Pm = s^2 + 2 s + 7, k = 0,
    # f1 in [-6, -5], f2 in [-1, 0].  Vertex P11 (K = s^2 + s + 1) gives
    # Pc = T s^3 + (1 + T) s^2 + (2 + T) s + 7, Hurwitz iff (1+T)(2+T) > 7T, i.e. T^2 - 4T + 2 > 0:
    # T < 2 - sqrt(2) or T > 2 + sqrt(2).
    d = design([7.0, 2.0], [-6.0, -1.0], [-5.0, 0.0])
    r = admissible_T(d, exact=True)
    assert len(r.intervals) == 2
    assert r.exact_intervals[0] == (0, 2 - sp.sqrt(2))
    assert r.exact_intervals[1] == (2 + sp.sqrt(2), None)
    assert r.T_max == pytest.approx(2 - np.sqrt(2), rel=1e-14)
    assert r.limiting == ("P11",)
    _agrees_with_dense_sampling(d, r, np.geomspace(1e-3, 1e3, 3001))


@pytest.mark.slow  # 4001 sampled T values and sympy's solution against the exact set
def test_bounded_disconnected_T_set_order_three():
    # Two bounded intervals (found by a random search): stable for small T, unstable, stable
    # again, unstable for large T.
    d = design([0.91, 3.38, 3.62], [-1.1, -2.4, -3.5], [-1.0, -2.4, -2.5])
    r = admissible_T(d)
    assert len(r.intervals) == 2 and all(hi is not None for _, hi in r.intervals)
    assert r.intervals[0][0] == 0.0 and r.intervals[0][1] < r.intervals[1][0]
    _agrees_with_dense_sampling(d, r, np.linspace(1e-3, 20, 4001))
    sym = solve_T_conditions(d)
    assert len(sym.intervals) == 2
    for (a, b), (c, e) in zip(sym.intervals, r.intervals):
        assert a == pytest.approx(c, abs=1e-12) and b == pytest.approx(e, rel=1e-9)


def _agrees_with_dense_sampling(d, r, grid):
    verdicts = np.array([check_design(d, float(T)).robustly_stable for T in grid])
    predicted = np.array([r.contains(T) for T in grid])
    assert (verdicts == predicted).all()
    assert verdicts.any() and not verdicts.all()  # the grid crosses the boundary


def test_degree_drop_gives_closed_end_and_isolated_point():
    # 1 + s + q s^2: Hurwitz for q >= 0 (q = 0 is the first-degree 1 + s).
    r = parameter_range([1, 1], [0, 0, 1])
    assert r.intervals == ((0.0, None),) and r.closed == ((True, False),)
    assert r.contains(0.0) and not r.contains(-1e-12)
    # 1 + s + q (s^2 - s^3): mixed signs for every q != 0, Hurwitz at q = 0 only.
    r = parameter_range([1, 1], [0, 0, 1, -1])
    assert r.intervals == ((0.0, 0.0),) and r.closed == ((True, True),)
    # With q > 0 the closed end is excluded.
    assert parameter_range([1, 1], [0, 0, 1], positive=True).closed == ((False, False),)


def test_common_range_recognises_coinciding_ends_exactly():
    # (1 - q) + s needs q < 1, (q - 1) + s needs q > 1: nothing in common, no sliver.
    assert common_parameter_range([([1, 1], [-1]), ([-1, 1], [1])]).intervals == ()
    # Ends that differ by 1e-17 (the same float): the thin interval between them is kept.
    eps = Fraction(1, 10**17)
    r = common_parameter_range([([1, 1], [-1]), ([-(1 - eps), 1], [1])], exact=True)
    assert r.intervals == ((1.0, 1.0),) and r.closed == ((False, False),)
    assert r.exact_intervals == ((sp.Rational(1) - sp.Rational(1, 10**17), 1),)


def test_input_errors():
    with pytest.raises(SpecError, match="D"):
        parameter_range([0, 0], [0])
    with pytest.raises(SpecError, match=r"N\[1\]"):
        parameter_range([1, 1], [0, float("nan")])
    with pytest.raises(SpecError, match=r"D\[0\]"):
        parameter_range(["one"], [1])
    with pytest.raises(SpecError, match="upper"):
        parameter_range([1, 1], [1], lower=2, upper=1)
    with pytest.raises(SpecError, match="design"):
        admissible_T("servo")


def test_bounds_restrict_the_set():
    r = parameter_range([3, 10, 12, 6, 1], [0, 1, 0, 1], lower=-5, upper=7)
    assert r.intervals == ((-5.0, 7.0),) and r.closed == ((False, False),)
    r = parameter_range([3, 10, 12, 6, 1], [0, 1, 0, 1], upper=-6)
    assert r.intervals == ()


def test_T_max_zero_when_pm_plus_pk_unstable():
    d = design([1.0, 2.0], [0.0, 0.0], [1.0, 1.0], k=[0.0, -3.0])  # Pm + Pk = s^2 - s + 1
    r = admissible_T(d)
    assert r.T_max == 0.0 and not r.contains(1e-9)
    assert all(lo > 0 for lo, _ in r.intervals)


# ----------------------------------------------------------------------------
# symbolic conditions agree
# ----------------------------------------------------------------------------


def test_symbolic_conditions_first_order():
    conds = vertex_conditions(example("first-order"))
    T = sp.Symbol("T", positive=True)
    assert conds["P11"] == [sp.StrictGreaterThan(1 - T, 0)]
    assert conds["P21"] == []
    with_k = vertex_conditions(example("first-order"), keep=("T", "k"))
    assert sp.Symbol("k1", real=True) in set().union(*(c.free_symbols for c in with_k["P11"]))
    assert solve_T_conditions(example("first-order")).intervals == ((0.0, 1.0),)


def test_symbolic_solution_matches_disconnected_case():
    d = design([7.0, 2.0], [-6.0, -1.0], [-5.0, 0.0])
    sym = solve_T_conditions(d)
    assert sym.solution == sp.Union(sp.Interval.open(0, 2 - sp.sqrt(2)), sp.Interval.open(2 + sp.sqrt(2), sp.oo))
    num = admissible_T(d).intervals
    assert [iv[0] for iv in sym.intervals] == pytest.approx([iv[0] for iv in num], rel=1e-12)
    assert sym.intervals[0][1] == pytest.approx(num[0][1], rel=1e-12) and sym.intervals[1][1] is num[1][1] is None


# ----------------------------------------------------------------------------
# property tests against independent methods
# ----------------------------------------------------------------------------

coef = st.integers(-20, 20).map(lambda x: x / 4)


@st.composite
def designs(draw, max_n=3):
    n = draw(st.integers(1, max_n))
    # A stable reference model from real roots and complex pairs in the left half-plane.
    roots = []
    while len(roots) < n:
        re = -draw(st.integers(1, 12)) / 4
        if n - len(roots) >= 2 and draw(st.booleans()):
            im = draw(st.integers(1, 12)) / 4
            roots += [complex(re, im), complex(re, -im)]
        else:
            roots.append(re)
    am = [float(c) for c in np.real(np.poly(roots))[::-1][:-1]]
    lower = [draw(coef) - 2 for _ in range(n)]
    width = [draw(st.integers(0, 8)) / 4 for _ in range(n)]
    k = [draw(st.integers(-4, 4)) / 4 for _ in range(n)]
    return design(am, lower, [lo + w for lo, w in zip(lower, width)], k=k)


def _probe_points(intervals):
    """T just inside and just outside each reported end."""
    inside, outside = [], []
    ends = [(lo, hi) for lo, hi in intervals]
    for i, (lo, hi) in enumerate(ends):
        top = hi if hi is not None else max(10.0, 10 * lo)
        width = top - lo
        d_in = min(1e-6, width / (3 * max(top, 1e-300)))
        inside.append(0.5 * (lo + top))
        if lo > 0:
            inside.append(lo * (1 + d_in))
            prev_hi = ends[i - 1][1] if i else 0.0
            gap = (lo - prev_hi) / lo
            if gap > 0:
                outside.append(lo * (1 - min(1e-6, gap / 3)))
        else:
            inside.append(top * 1e-6)
        if hi is not None:
            inside.append(hi * (1 - d_in))
            nxt = ends[i + 1][0] if i + 1 < len(ends) else None
            gap = np.inf if nxt is None else (nxt - hi) / hi
            if gap > 0:
                outside.append(hi * (1 + min(1e-6, gap / 3)))
    return inside, outside


@pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")  # random gains may make Pm + Pk unstable
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs())
def test_T_just_inside_is_stable_and_just_outside_is_not(d):
    r = admissible_T(d)
    inside, outside = _probe_points(r.intervals)
    for T in inside:
        assert check_design(d, T).robustly_stable, (T, r.intervals)
    for T in outside:
        assert not check_design(d, T).robustly_stable, (T, r.intervals)
    if not r.intervals:
        for T in np.geomspace(1e-4, 1e4, 17):
            assert not check_design(d, T).robustly_stable
    # The common set is the intersection of the per-vertex sets.
    for T in list(np.geomspace(1e-3, 1e3, 25)) + inside + outside:
        assert r.contains(T) == all(v.contains(T) for v in r.per_vertex.values())


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs(max_n=2))
def test_symbolic_solution_agrees_with_admissible_T(d):
    num = admissible_T(d).intervals
    sym = solve_T_conditions(d).intervals
    assert len(num) == len(sym)
    for (a, b), (c, e) in zip(num, sym):
        assert a == pytest.approx(c, rel=1e-9, abs=1e-300)
        assert (b is None and e is None) or b == pytest.approx(e, rel=1e-9)


small = st.integers(-6, 6)


@settings(max_examples=60, deadline=None)
@given(st.lists(small, min_size=1, max_size=6), st.lists(small, min_size=1, max_size=6))
def test_parameter_range_against_exact_test_at_sample_points(D, N):
    if not any(D) and not any(N):
        return
    r = parameter_range(D, N)
    ends = [e for iv in r.intervals for e in iv if e is not None]
    for q in list(np.linspace(-12, 12, 97)) + [e + s for e in ends for s in (-1e-7, 1e-7)]:
        if any(abs(q - e) < 1e-9 for e in ends):
            continue
        assert r.contains(q) == exact_hurwitz(member(D, N, Fraction(q))), (q, r)
    # Closed ends only where the degree drops, and then exactly when that polynomial is Hurwitz.
    L = max(len(D), len(N))
    Dp, Np = list(D) + [0] * (L - len(D)), list(N) + [0] * (L - len(N))
    m = max(i for i in range(L) if Dp[i] or Np[i])
    drop = Fraction(-Dp[m], Np[m]) if Np[m] else None
    for (lo, hi), (lc, hc) in zip(r.intervals, r.closed):
        for e, closed in ((lo, lc), (hi, hc)):
            if closed:
                assert drop is not None and e == float(drop) and exact_hurwitz(member(D, N, drop))
            elif e is not None and drop is not None and e == float(drop):
                assert not exact_hurwitz(member(D, N, drop))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.lists(small, min_size=2, max_size=5), st.lists(small, min_size=1, max_size=5)),
                min_size=2, max_size=3))
def test_common_range_is_the_intersection(families):
    families = [(D, N) for D, N in families if any(D) or any(N)]
    if len(families) < 2:
        return
    common = common_parameter_range(families)
    singles = [parameter_range(D, N) for D, N in families]
    ends = [e for r in singles for iv in r.intervals for e in iv if e is not None]
    for q in list(np.linspace(-12, 12, 73)) + [e + d for e in ends for d in (-1e-7, 1e-7)]:
        if any(abs(q - e) < 1e-9 for e in ends):
            continue
        assert common.contains(q) == all(r.contains(q) for r in singles)
        assert common.contains(q) == all(exact_hurwitz(member(D, N, Fraction(q))) for D, N in families)


def test_coprime_basis_splits_shared_factors():
    from kharitonov_ude.stability._oneparam import coprime_basis as _coprime_basis

    def mul(*ps):
        out = [1]
        for p in ps:
            out = list(kp.poly_mul(out, p))
        return out

    a, b, c = [-1, 1], [-2, 1], [-3, 0, 1]  # q - 1, q - 2, q^2 - 3
    basis, owners = _coprime_basis([mul(a, b), mul(b, c), c])
    assert sorted(map(tuple, basis)) == sorted([tuple(a), tuple(b), tuple(c)])
    assert owners[basis.index(b)] == {0, 1} and owners[basis.index(c)] == {1, 2} and owners[basis.index(a)] == {0}


def test_real_root_isolation_against_numpy():
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = [int(c) for c in rng.integers(-30, 31, size=rng.integers(2, 12))]
        sq = rr.squarefree_int(p)
        if len(sq) < 2:
            continue
        roots = np.roots(np.array(sq[::-1], dtype=float))
        real = np.sort(roots[np.abs(roots.imag) < 1e-7 * np.maximum(1, np.abs(roots))].real)
        iso = rr.isolate_real_roots(sq)
        assert len(iso) == len(real)
        for (lo, hi), x in zip(iso, real):
            assert float(rr.RealRoot(sq, lo, hi)) == pytest.approx(x, rel=1e-6, abs=1e-9)


# ----------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------


def test_cli_t_range_json(capsys):
    assert main(["--example", "first-order", "--t-range", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"admissible_T": [[0.0, 1.0]], "T_max": 1.0}
    assert main(["--example", "servo", "--t-range", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"admissible_T": [[0.0, None]], "T_max": None}


def test_cli_t_range_text_and_exact(capsys, tmp_path):
    spec = tmp_path / "no_T.toml"
    spec.write_text(
        "[plant]\na = [0.0, 0.0]\nf_lower = [-6.0, -1.0]\nf_upper = [-5.0, 0.0]\n"
        "[reference]\nam = [7.0, 2.0]\n"
    )
    assert main([str(spec), "--t-range", "--exact"]) == 0
    text = capsys.readouterr().out
    assert "(0, 0.5857864376) U (3.414213562, inf)" in text
    assert "2 - sqrt(2)" in text and "separate intervals" in text
    assert main([str(spec), "--t-range", "--json", "--exact"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["T_max_exact"] == "2 - sqrt(2)" and len(out["admissible_T"]) == 2


def test_cli_t_range_bad_input(capsys, tmp_path):
    assert main(["--example", "bck-6.1", "--t-range"]) == 2
    assert "--t-range" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[plant]\na = [0.0]\nf_lower = [1.0]\nf_upper = [0.0]\n[reference]\nam = [1.0]\n")
    assert main([str(bad), "--t-range"]) == 2
    assert "plant.f_lower[0]" in capsys.readouterr().err
    assert main(["--example", "servo", "--t-range", "--samples", "5"]) == 2
    assert main(["--example", "servo", "--exact"]) == 2


def test_cli_t_range_does_not_import_sympy():
    code = (
        "import sys; from kharitonov_ude.cli._cli import main; rc = main(['--example', 'first-order', '--t-range']);"
        "print(rc, 'sympy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "0 False"
