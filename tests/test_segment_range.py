"""Exact parameter sets of segment families ``A(s, k) + l B(s, k)``, ``0 <= l <= 1`` (issues 11 and 12)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import (
    SegmentFamily,
    SpecError,
    common_parameter_range,
    segment_family,
    segment_parameter_range,
)
from kharitonov_ude.stability._routh import hurwitz_exact
from kharitonov_ude.stability._segments import segment_is_stable_exact

F = Fraction


# ----------------------------------------------------------------------------
# helpers (independent of the package)
# ----------------------------------------------------------------------------


def mul(a, b):
    out = [F(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def pad(v, n):
    return list(v) + [F(0)] * (n - len(v))


def kharitonov(lo, hi):
    """The four Kharitonov polynomials, project numbering (families-math.md 1.1): the
    pattern of lower (l) and upper (u) bounds repeats with the power mod 4."""
    patterns = {"K1": "lluu", "K2": "uull", "K3": "luul", "K4": "ullu"}
    return {k: [F(lo[i]) if p[i % 4] == "l" else F(hi[i]) for i in range(len(lo))] for k, p in patterns.items()}


def kharitonov_segments(K):
    """The four Kharitonov segments: the pairs sharing the even part or the odd part."""
    out = []
    names = sorted(K)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            same_even = all(K[a][j] == K[b][j] for j in range(0, len(K[a]), 2))
            same_odd = all(K[a][j] == K[b][j] for j in range(1, len(K[a]), 2))
            if same_even or same_odd:
                out.append((a, b))
    return out


def gkt_gain_segments(Nc, Dc, Np_lo, Np_hi, Dp_lo, Dp_hi):
    """The 32 GKT extremal segments of ``k Nc Np + Dc Dp`` as (A, B) in ``(s, k)``, with names,
    and the 16 vertex families ``(Dc Dp^j, Nc Np^i)``."""
    KN, KD = kharitonov(Np_lo, Np_hi), kharitonov(Dp_lo, Dp_hi)

    def family(Np0, dNp, Dp0, dDp):
        a1, a0, b1, b0 = mul(Nc, Np0), mul(Dc, Dp0), mul(Nc, dNp), mul(Dc, dDp)
        n = max(map(len, (a1, a0, b1, b0)))
        a1, a0, b1, b0 = (pad(v, n) for v in (a1, a0, b1, b0))
        return [[x, y] for x, y in zip(a0, a1)], [[x, y] for x, y in zip(b0, b1)]

    segs, names = [], []
    for a, b in kharitonov_segments(KN):
        for j, Dv in KD.items():
            segs.append(family(KN[a], [y - x for x, y in zip(KN[a], KN[b])], Dv, [F(0)]))
            names.append(f"Np({a},{b}) Dp {j}")
    for a, b in kharitonov_segments(KD):
        for i, Nv in KN.items():
            segs.append(family(Nv, [F(0)], KD[a], [y - x for x, y in zip(KD[a], KD[b])]))
            names.append(f"Np {i} Dp({a},{b})")
    vertices = [(mul(Dc, Dv), mul(Nc, Nv)) for Nv in KN.values() for Dv in KD.values()]
    return segs, names, vertices


def max_real_parts(C):
    """Largest real part of the roots of each row of ``C`` (lowest power first, non-zero lead)."""
    C = np.asarray(C, dtype=float)
    m = C.shape[1] - 1
    monic = C[:, :-1] / C[:, -1:]
    comp = np.zeros((C.shape[0], m, m))
    comp[:, 0, :] = -monic[:, ::-1]
    comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
    return np.linalg.eigvals(comp).real.max(axis=1)


# ----------------------------------------------------------------------------
# (1) the worked example of families-math.md 1.3 / 5.3
# ----------------------------------------------------------------------------

NOTE_NC = [F(3), F(3, 5), F(3)]
NOTE_DC = [F(3, 2), F(11, 10), F(11, 5)]
NOTE_NP = ([F(1, 2), F(3, 2)], [F(2), F(23, 10)])
NOTE_DP = ([F(3, 10), F(1), F(7, 5), F(1)], [F(9, 10), F(21, 10), F(3, 2), F(1)])


@pytest.fixture(scope="module")
def note_example():
    segs, names, vertices = gkt_gain_segments(NOTE_NC, NOTE_DC, *NOTE_NP, *NOTE_DP)
    fams = [segment_family(A, B, name) for (A, B), name in zip(segs, names)]
    return fams, names, vertices


def test_note_gain_set_over_the_32_segments(note_example):
    # families-math.md 5.3: K in (0, 0.18315) U (1.01975, inf) over the extremal segments.
    fams, names, _ = note_example
    assert len(fams) == 32 and len(set(names)) == 32
    r = segment_parameter_range(fams, positive=True)
    assert len(r.intervals) == 2
    (a, b), (c, d) = r.intervals
    assert a == 0.0 and d is None
    assert round(b, 5) == 0.18315 and round(c, 5) == 1.01975
    assert r.closed == ((False, False), (False, False))
    assert not r.contains(1.0)  # the nominal gain is unstable (the note)
    # The segment that fails at K = 1 (the note: Np along (K1, K4), Dp at K1) limits the upper piece.
    assert {names[j] for j in r.sources[1][0]} == {"Np(K1,K4) Dp K1"}


def test_note_vertices_alone_give_a_wrong_set(note_example):
    _, _, vertices = note_example
    r = common_parameter_range(vertices, positive=True)
    (a, b), (c, d) = r.intervals
    assert a == 0.0 and d is None
    assert round(b, 5) == 0.20018 and round(c, 5) == 0.99073


def test_note_failing_segment_at_the_nominal_gain(note_example):
    # The note's ends of the failing segment at K = 1 and its unstable member at lambda = 61/100.
    fams, names, _ = note_example
    fam = fams[names.index("Np(K1,K4) Dp K1")]
    p0, p1 = fam.ends_at(F(1))
    assert p0 == [F(39, 20), F(663, 100), F(641, 100), F(197, 20), F(22, 5), F(11, 5)]
    assert p1 == [F(129, 20), F(753, 100), F(1091, 100), F(197, 20), F(22, 5), F(11, 5)]
    assert hurwitz_exact(p0) and hurwitz_exact(p1)
    assert not hurwitz_exact([x + F(61, 100) * (y - x) for x, y in zip(p0, p1)])
    assert not fam.stable_at(F(1))


def test_fast_segment_test_equals_segment_is_stable_exact(note_example):
    # stable_at works on integers with the interpolated Delta(k, l); the reference is the package's segment test.
    fams, _, _ = note_example
    for k in [F(0), F(1, 10), F(18, 100), F(19, 100), F(1, 2), F(1), F(102, 100), F(3), F(-1, 3)]:
        for fam in fams:
            assert fam.stable_at(k) == segment_is_stable_exact(*fam.ends_at(k))


def test_hurwitz_determinant_is_interpolated_exactly(note_example):
    # Delta_(m-1)(k, l) of the family against sympy determinants at rational points off the grid.
    import sympy as sp

    fams, _, _ = note_example
    fam = fams[1]
    k, l = F(7, 3), F(2, 9)
    p0, p1 = fam.ends_at(k)
    pl = [x + l * (y - x) for x, y in zip(p0, p1)]
    m = len(pl) - 1
    H = [[(pl[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(m - 1)]
         for i in range(m - 1)]
    direct = sp.Matrix(H).det()
    value = sum(F(c) * k**j * l**i for i, row in enumerate(fam._delta_full) for j, c in enumerate(row))
    ratio = value / F(int(sp.numer(direct)), int(sp.denom(direct))) if direct != 0 else None
    assert ratio is not None and ratio > 0
    # the same constant (the integer scaling den^(m-1)) at another point
    k2, l2 = F(-5, 2), F(5, 7)
    q0, q1 = fam.ends_at(k2)
    ql = [x + l2 * (y - x) for x, y in zip(q0, q1)]
    H2 = [[(ql[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(m - 1)]
          for i in range(m - 1)]
    direct2 = sp.Matrix(H2).det()
    value2 = sum(F(c) * k2**j * l2**i for i, row in enumerate(fam._delta_full) for j, c in enumerate(row))
    assert value2 == ratio * F(int(sp.numer(direct2)), int(sp.denom(direct2)))


# ----------------------------------------------------------------------------
# (2) random segment families against brute force
# ----------------------------------------------------------------------------

K_LO, K_HI = -3, 3


def brute_force_check(families, r):
    """Exact verdict vs numpy roots on a grid in k (away from the computed ends) and l.

    Where the exact set says stable, no grid member may have a root in the right half-plane;
    where it says unstable, some member of some segment must have one (found on the grid or
    by refining around the least stable grid points).  ``k`` near a degree drop is skipped
    (numpy roots are unreliable there).  Returns the number of ``k`` checked.
    """
    ends = [float(e) for iv in r.intervals for e in iv if e is not None]
    ks = np.linspace(K_LO + 0.01, K_HI - 0.01, 81)
    ks = ks[[all(abs(k - e) > 2e-3 * (1 + abs(e)) for e in ends) for k in ks]]
    ls = np.linspace(0.0, 1.0, 81)
    checked = 0
    for k in ks:
        members, skip = [], False
        for A, B in families:
            a = np.array([np.polyval(row[::-1], k) for row in A])
            b = np.array([np.polyval(row[::-1], k) for row in B])
            n = max(len(a), len(b))
            a, b = np.pad(a, (0, n - len(a))), np.pad(b, (0, n - len(b)))
            P = a[None, :] + ls[:, None] * b[None, :]
            lead = P[:, -1]
            if np.min(np.abs(lead)) < 1e-3 * np.max(np.abs(P)):
                skip = True
            members.append((a, b, P))
        if skip:
            continue
        worst = [max_real_parts(P) for _, _, P in members]
        top = max(w.max() for w in worst)
        scale = 1e-7 * max(1.0, max(float(np.max(np.abs(w))) for w in worst))
        if r.contains(k):
            assert top < scale, (k, top)
        elif top <= -scale:
            # not seen on the grid: refine around the least stable grid members of each segment
            best = -np.inf
            for (a, b, _), w in zip(members, worst):
                for i in np.argsort(w)[-3:]:
                    fine = np.linspace(ls[max(i - 1, 0)], ls[min(i + 1, len(ls) - 1)], 401)
                    best = max(best, max_real_parts(a[None, :] + fine[:, None] * b[None, :]).max())
            assert best > -scale, (k, best)
        checked += 1
    return checked


def family_strategy():
    small = st.integers(-2, 2)

    @st.composite
    def hurwitz(draw, m):
        # products of s + a and s^2 + b s + c (a, b, c > 0): Hurwitz, monic, degree m
        p = [F(1)]
        while len(p) - 1 < m:
            if m - (len(p) - 1) >= 2 and draw(st.booleans()):
                p = mul(p, [F(draw(st.integers(1, 9))), F(draw(st.integers(1, 3)), 2), F(1)])
            else:
                p = mul(p, [F(draw(st.integers(1, 4)), 2), F(1)])
        return p

    @st.composite
    def build(draw):
        # Segments between two Hurwitz polynomials (whose interior may well be unstable,
        # as in Bialas' example), moved by k: A = p0 + k E1 + k^2 E2, B = p1 - p0 + k G.
        m = draw(st.integers(3, 5))
        p0, p1 = draw(hurwitz(m)), draw(hurwitz(m))
        kdeg = draw(st.integers(1, 2))
        A = [[c] + [F(draw(small), draw(st.integers(1, 2))) for _ in range(kdeg)] for c in p0]
        A[m] = [F(1)] + [F(draw(st.integers(0, 1)), 4) for _ in range(kdeg)]  # lead 1 + small k terms
        B = [[y - x] + [F(draw(small), 2) for _ in range(draw(st.integers(0, 1)))] for x, y in zip(p0, p1)]
        B[m] = [F(0)]
        return A, B

    return build()


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@settings(max_examples=20, deadline=None)
@given(st.lists(family_strategy(), min_size=1, max_size=2))
def test_random_segment_families_against_brute_force(families):
    r = segment_parameter_range([segment_family(A, B) for A, B in families], lower=K_LO, upper=K_HI)
    fl = [([[float(x) for x in row] for row in A], [[float(x) for x in row] for row in B]) for A, B in families]
    assert brute_force_check(fl, r) > 20
    # and each gap's verdict agrees with the exact segment test of the package at its midpoint
    for lo, hi in r.intervals:
        lo = K_LO if lo is None else lo
        hi = K_HI if hi is None else hi
        mid = F((lo + hi) / 2)
        assert all(segment_is_stable_exact(*segment_family(A, B).ends_at(mid)) for A, B in families)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_families_whose_interior_matters_against_brute_force():
    # Seeded: segments between two random Hurwitz polynomials of degree 4-5 moved by k, kept
    # only when the segment set differs from the set of its two ends (the interior decides).
    rng = np.random.default_rng(20261215)

    def hurwitz(m):
        p = [F(1)]
        while len(p) - 1 < m:
            if m - (len(p) - 1) >= 2 and rng.random() < 0.5:
                p = mul(p, [F(int(rng.integers(1, 10))), F(int(rng.integers(1, 4)), 2), F(1)])
            else:
                p = mul(p, [F(int(rng.integers(1, 5)), 2), F(1)])
        return p

    kept = 0
    for _ in range(80):
        m = int(rng.integers(4, 6))
        p0, p1 = hurwitz(m), hurwitz(m)
        E = [F(int(rng.integers(-2, 3)), int(rng.integers(1, 3))) for _ in range(m)] + [F(0)]
        A = [[a, e] for a, e in zip(p0, E)]
        B = [[y - x] for x, y in zip(p0, p1)]
        r = segment_parameter_range([(A, B)], lower=K_LO, upper=K_HI)
        ends = segment_parameter_range([(A, [[0]]), ([[y, e] for y, e in zip(p1, E)], [[0]])], lower=K_LO, upper=K_HI)
        if r.intervals == ends.intervals:
            continue
        kept += 1
        fl = ([[float(x) for x in row] for row in A], [[float(x) for x in row] for row in B])
        assert brute_force_check([fl], r) > 20
        if kept == 8:
            break
    assert kept == 8


# ----------------------------------------------------------------------------
# (3) disconnected sets
# ----------------------------------------------------------------------------


def test_disconnected_by_an_interior_crossing():
    # A = 3 + k + (3 + k^2) s + (6 + k - k^2) s^2 + (5 - k^2) s^3 + s^4, B = 3 - 3 s^3.
    # Both ends are Hurwitz for every k in (-0.78178, 1.03221), but for k in (-0.21734, 0.33129)
    # Delta_3 has a root l inside (0, 1): the segment set has a hole the vertices miss.
    A = [[3, 1], [3, 0, 1], [6, 1, -1], [5, 0, -1], [1]]
    B = [[3], [0], [0], [-3], [0]]
    r = segment_parameter_range([(A, B)], lower=-8, upper=8)
    ends = segment_parameter_range([(A, [[0]]), ([[6, 1], [3, 0, 1], [6, 1, -1], [2, 0, -1], [1]], [[0]])],
                                   lower=-8, upper=8)
    assert len(r.intervals) == 2 and len(ends.intervals) == 1
    (a, b), (c, d) = r.intervals
    assert ends.intervals[0] == pytest.approx((a, d), abs=1e-12)
    assert (round(a, 5), round(b, 5), round(c, 5), round(d, 5)) == (-0.78178, -0.21734, 0.33129, 1.03221)
    # brute force in the hole and in both pieces: numpy roots along the segment
    ls = np.linspace(0, 1, 2001)
    for k, stable in [(-0.5, True), (0.0, False), (0.1, False), (0.6, True), (1.0, True)]:
        a_ = np.array([np.polyval(row[::-1], k) for row in A], dtype=float)
        b_ = np.array([np.polyval(row[::-1], k) for row in B], dtype=float)
        worst = max_real_parts(a_[None, :] + ls[:, None] * b_[None, :])
        assert (worst.max() < 0) == stable and r.contains(k) == stable
        assert max_real_parts(np.array([a_, a_ + b_])).max() < 0  # both ends Hurwitz


def test_disconnected_with_exact_ends_and_a_rational_hole():
    # s^3 + 2 s^2 + (1 + l) s + k^2 (k - 2)^2 ... simpler: c0 = k^2: Hurwitz for all l in [0, 1]
    # iff 0 < c0 < 2 c1_min = 2, i.e. k in (-sqrt 2, 0) U (0, sqrt 2); k = 0 (rational, c0 = 0) is out.
    A = [[0, 0, 1], [1], [2], [1]]
    B = [[0], [1], [0], [0]]
    r = segment_parameter_range([(A, B)], exact=True)
    assert r.intervals == ((pytest.approx(-2**0.5), 0.0), (0.0, pytest.approx(2**0.5)))
    assert [str(x) for iv in r.exact_intervals for x in iv] == ["-sqrt(2)", "0", "0", "sqrt(2)"]
    assert not r.contains(0.0)


def test_degree_drop_point_is_decided_exactly():
    # k s^3 + 2 s^2 + 3 s + 1 + l s: the degree drops at k = 0, where 2 s^2 + (3 + l) s + 1 is Hurwitz.
    # For k > 0: Hurwitz iff 2 (3 + l) > k for all l, i.e. k < 6.  For k < 0: never.
    A = [[1], [3], [2], [0, 1]]
    B = [[0], [1], [0], [0]]
    r = segment_parameter_range([(A, B)], lower=-1, upper=10)
    assert r.intervals == ((0.0, 6.0),) and r.closed == ((True, False),)


def test_segment_that_raises_the_degree():
    # 1 + 2 s + 3 s^2 + l k s^3: the end l = 0 has degree 2, every other member degree 3 (k != 0).
    # Hurwitz for all l iff k = 0 or (k > 0 and 2 * 3 > k l for l <= 1): k in [0, 6) (hand-derived).
    r = segment_parameter_range([([[1], [2], [3], [0]], [[0], [0], [0], [0, 1]])], lower=-5, upper=10)
    assert r.intervals == ((0.0, 6.0),) and r.closed == ((True, False),)
    # 1 + (2 + l k) s + 3 s^2 + l s^3: needs 3 (2 + l k) > l for l in (0, 1]: k > 1/3 - 2/l, binding
    # at l = 1: k > -5/3.
    r = segment_parameter_range([([[1], [2], [3], [0]], [[0], [0, 1], [0], [1]])], lower=-5, upper=10)
    assert r.intervals == ((pytest.approx(-5 / 3, rel=1e-15), 10.0),)


def test_square_in_l_is_made_square_free():
    # p = (1 + l) (1 + k s + s^2 + s^3): Delta_2 = (1 + l)^2 (k - 1) is a square in l, whose
    # resultant with its l-derivative vanishes identically; the square-free part is used.
    A = [[1], [0, 1], [1], [1]]
    B = A
    fam = segment_family(A, B)
    assert fam.delta is not None and len(fam.delta) == 2  # linear in l
    r = segment_parameter_range([fam], lower=-5, upper=5)
    assert r.intervals == ((1.0, 5.0),)


def test_several_segments_intersect_and_report_the_limiting_one():
    seg_a = ([[1, 1], [2], [1]], [[0], [0, 1]])  # Hurwitz for k > -1
    seg_b = ([[3, -1], [1], [1]], [[0], [1]])  # Hurwitz for k < 3
    r = segment_parameter_range([seg_a, seg_b])
    assert r.intervals == ((-1.0, 3.0),)
    assert r.sources == ((frozenset({0}), frozenset({1})),)


def tangent_family(alpha, l0, g):
    """s^3 + c2 s^2 + c1 s + c0 with c2 = c1 = alpha + l and c0 chosen so that
    Delta_2 = c2 c1 - c0 = (l - l0)^2 + g(k) (hand-derived): c0 = alpha^2 - l0^2 - g + (2 alpha + 2 l0) l."""
    c0 = [F(alpha) ** 2 - F(l0) ** 2 - g[0]] + [-c for c in g[1:]]
    return [c0, [F(alpha)], [F(alpha)], [F(1)]], [[2 * F(alpha) + 2 * F(l0)], [F(1)], [F(1)], [F(0)]]


G_SQRT2 = [F(4), F(0), F(-4), F(0), F(1)]  # g(k) = (k^2 - 2)^2, zero exactly at +-sqrt(2)


def test_tangency_inside_is_an_isolated_point_left_out():
    # Delta_2 = (l - 1/2)^2 + (k^2 - 2)^2 touches 0 at l = 1/2 only for k = +-sqrt(2): the segment is
    # unstable exactly there (an irrational double root of Delta in (0, 1), decided by the subresultant).
    # The ends need c0(l=0) = 3/4 - g > 0: 2 - sqrt(3)/2 < k^2 < 2 + sqrt(3)/2.
    A, B = tangent_family(1, F(1, 2), G_SQRT2)
    r = segment_parameter_range([(A, B)], exact=True)
    inner, outer = (2 - 3**0.5 / 2) ** 0.5, (2 + 3**0.5 / 2) ** 0.5
    expected = [(-outer, -2**0.5), (-2**0.5, -inner), (inner, 2**0.5), (2**0.5, outer)]
    assert len(r.intervals) == 4
    for (a, b), (x, y) in zip(r.intervals, expected):
        assert a == pytest.approx(x, rel=1e-12) and b == pytest.approx(y, rel=1e-12)
    ex = [[str(x) for x in iv] for iv in r.exact_intervals]
    assert ex[0][1] == ex[1][0] == "-sqrt(2)" and ex[2][1] == ex[3][0] == "sqrt(2)"
    # independent check: at k = sqrt(2) (to double precision) the member l = 1/2 has roots on the axis
    k = 2**0.5
    coeffs = [np.polyval([float(c) for c in row[::-1]], k) + 0.5 * np.polyval([float(c) for c in rb[::-1]], k)
              for row, rb in zip(A, B)]
    assert abs(max_real_parts(np.array([coeffs]))[0]) < 1e-6


def test_double_root_outside_the_segment_is_a_harmless_candidate():
    # Delta_2 = (l - 3/2)^2 + (k^2 - 2)^2: the double root at k = +-sqrt(2) is at l = 3/2, outside
    # [0, 1], so those points belong to the set: {k : g(k) < 7/4}, two intervals.
    A, B = tangent_family(2, F(3, 2), G_SQRT2)
    fam = segment_family(A, B)
    assert any(p == [-2, 0, 1] for p in fam.factors)  # k^2 - 2 is a candidate
    r = segment_parameter_range([fam])
    inner, outer = (2 - 7**0.5 / 2) ** 0.5, (2 + 7**0.5 / 2) ** 0.5
    assert len(r.intervals) == 2
    for (a, b), (x, y) in zip(r.intervals, [(-outer, -inner), (inner, outer)]):
        assert a == pytest.approx(x, rel=1e-12) and b == pytest.approx(y, rel=1e-12)
    assert r.contains(2**0.5) and r.contains(-(2**0.5))


def test_rational_tangency_is_tested_exactly():
    # g(k) = (k - 1)^2: the tangency at the rational k = 1 (a linear candidate factor) is tested exactly.
    A, B = tangent_family(1, F(1, 2), [F(1), F(-2), F(1)])
    r = segment_parameter_range([(A, B)], lower=0, upper=3)
    assert not r.contains(1.0)
    assert r.contains(0.9) and r.contains(1.1)
    assert any(b == 1.0 for _, b in r.intervals) and any(a == 1.0 for a, _ in r.intervals)


def test_delta_positive_everywhere_gives_the_whole_range():
    # c2 = 1 + l, c1 = 2 - l + k^2: Delta_2 = (1 + l)(2 - l + k^2) - 1 > 0 on [0, 1] for every k; the
    # resultant's roots are harmless candidates.
    A = [[1], [2, 0, 1], [1], [1]]
    B = [[0], [-1], [1], [0]]
    r = segment_parameter_range([(A, B)], lower=-3, upper=3)
    assert r.intervals == ((-3.0, 3.0),)


# ----------------------------------------------------------------------------
# the exact helpers against sympy and numpy
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_resultant_and_subresultant_against_sympy():
    import sympy as sp

    from kharitonov_ude.exact import _bivariate as bv

    k, l = sp.symbols("k l")
    rng = np.random.default_rng(4)

    def sym(P):
        return sum(int(c) * k**j * l**i for i, row in enumerate(P) for j, c in enumerate(row))

    for _ in range(12):
        n = int(rng.integers(2, 6))
        P = bv.trim([[int(c) for c in rng.integers(-3, 4, size=int(rng.integers(1, 4)))] for _ in range(n)] + [[1, 1]])
        Q = bv.derivative_l(P)
        res = sp.expand(sym([bv.resultant_l(P, Q)]))
        assert res == sp.expand(sp.resultant(sym(P), sym(Q), l)) or res == -sp.expand(sp.resultant(sym(P), sym(Q), l))
        s10, s11 = bv.subresultant_l(P, Q, 1)
        ours = sp.expand(sym([s10]) + l * sym([s11]))
        theirs = [e for e in sp.subresultants(sp.Poly(sym(P), l), sp.Poly(sym(Q), l)) if sp.Poly(e, l).degree() == 1]
        if theirs:
            assert sp.expand(ours - theirs[0].as_expr()) == 0


def test_squarefree_part_in_l():
    import sympy as sp

    from kharitonov_ude.exact import _bivariate as bv

    # (l - k)^2 (l + 2) (k^2 + 1): square-free part (l - k)(l + 2) = l^2 + (2 - k) l - 2 k (content dropped)
    k, l = sp.symbols("k l")
    poly = sp.Poly(sp.expand((l - k) ** 2 * (l + 2) * (k**2 + 1)), l, k)
    P = [[0] * 5 for _ in range(4)]
    for (i, j), c in poly.terms():
        P[i][j] = int(c)
    D, R = bv.squarefree_l(P)
    assert D == [[0, -2], [2, -1], [1]] and R


def test_modular_gcd_and_sign_at_root():
    import sympy as sp

    from kharitonov_ude.exact import _poly as kp
    from kharitonov_ude.exact import _realroots as rr

    x = sp.Symbol("x")
    rng = np.random.default_rng(9)
    for _ in range(25):
        g = [int(c) for c in rng.integers(-9, 10, size=int(rng.integers(2, 5)))] + [1]
        a = kp.poly_mul(g, [int(c) for c in rng.integers(-10**6, 10**6, size=int(rng.integers(2, 9)))])
        b = kp.poly_mul(g, [int(c) for c in rng.integers(-10**6, 10**6, size=int(rng.integers(2, 9)))])
        expected = sp.Poly(sp.gcd(sp.Poly(a[::-1], x), sp.Poly(b[::-1], x)), x).all_coeffs()[::-1]
        assert rr.gcd_int(a, b) == rr.int_primitive([int(c) for c in expected])
    # the sign of an integer polynomial at every real root of another, against floats and exact zeros
    p = [-2, 0, 0, 1]  # x^3 - 2: one real root 2^(1/3)
    (lo, hi), = rr.isolate_real_roots(p)
    for h, expected in (([0, -2, 0, 0, 1], 0), ([-4, 0, 0, 0, 0, 0, 1], 0), ([-3, 0, 0, 1], -1), ([-1, 0, 0, 1], 1)):
        assert rr.sign_at_root(h, rr.RealRoot(p, lo, hi)) == expected  # x^4 - 2x, x^6 - 4, x^3 - 3, x^3 - 1
    q = [-5, 0, 1]  # x^2 - 5
    for lo, hi in rr.isolate_real_roots(q):
        root = rr.RealRoot(q, lo, hi)
        value = float(root)
        for h in ([1, -2], [-5, 0, 1, 1], [3, 1, -1], [-25, 0, 0, 0, 1]):
            expected = 0 if h == [-25, 0, 0, 0, 1] else int(np.sign(np.polyval(h[::-1], value)))
            assert rr.sign_at_root(h, rr.RealRoot(q, lo, hi)) == expected


def test_may_have_roots_in_never_hides_a_root():
    from kharitonov_ude.exact import _realroots as rr

    rng = np.random.default_rng(2)
    for _ in range(200):
        p = [int(c) for c in rng.integers(-6, 7, size=int(rng.integers(2, 8)))]
        if p[-1] == 0:
            p[-1] = 1
        roots = np.roots(p[::-1])
        real = roots[np.abs(roots.imag) < 1e-9].real
        for lo, hi in [(0, None), (-1, 2), (None, 1), (F(1, 3), None)]:
            inside = [r for r in real if (lo is None or r > lo + 1e-9) and (hi is None or r < hi - 1e-9)]
            if inside:
                assert rr.may_have_roots_in(p, None if lo is None else F(lo), None if hi is None else F(hi))


# ----------------------------------------------------------------------------
# (4) bad input
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: segment_family([[1], ["x"]], [[0]]), "A[1][0]"),
        (lambda: segment_family([[1], [2]], [[0], [float("nan")]]), "B[1][0]"),
        (lambda: segment_family([], [[0]]), "A"),
        (lambda: segment_family([[1]], "12"), "B"),
        (lambda: segment_family([[0]], [[0, 0]]), "A"),
        (lambda: segment_family([[1], [True]], [[0]], "loop"), "loop.A[1][0]"),
        (lambda: segment_parameter_range([]), "segments"),
        (lambda: segment_parameter_range(5), "segments"),
        (lambda: segment_parameter_range([([[1], [1]],)]), "segments[0]"),
        (lambda: segment_parameter_range([([[1], [1]], [[0], [None]])]), "segments[0].B[1][0]"),
        (lambda: segment_parameter_range([([[1], [1]], [[0]])], lower=2, upper=1), "upper"),
        (lambda: segment_parameter_range([([[1], [1]], [[0]])], lower="a"), "lower"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(SpecError) as err:
        call()
    assert err.value.field == field


def test_public_names():
    fam = segment_family([[1], [1]], [[0], [1]], "x")
    assert isinstance(fam, SegmentFamily) and fam.to_dict()["name"] == "x"
    import kharitonov_ude

    for name in ("SegmentFamily", "segment_family", "segment_parameter_range"):
        assert name in kharitonov_ude.__all__
