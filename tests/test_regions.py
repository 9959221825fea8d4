"""Root regions (issue 12, part 1): shifted half-plane, damping sector, disc.

Exact examples from /work/shared/notes/families-math.md section 3 (each cites
its subsection); property tests against numpy roots on points, dense ``l``
grids on segments and dense sampling with local refinement of boxes.
"""

from __future__ import annotations

import itertools
from fractions import Fraction as F
from math import comb

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError
from kharitonov_ude.exact import _realroots as rr
from kharitonov_ude.stability._oneparam import polynomial_family, stable_pieces
from kharitonov_ude.stability._regions import (
    bilinear_matrix,
    damping_sector,
    disc,
    family_in_region,
    half_plane,
    in_half_plane,
    in_region,
    in_sector,
    int_shift,
    is_schur,
    largest_real_part,
    largest_root_modulus,
    region_witness,
    rows_to_float,
    schur_to_hurwitz,
    sector_crossings,
    sector_polynomial,
    segment_in_half_plane,
    segment_in_region,
    segment_in_sector,
    segment_is_schur,
    shift_polynomial,
    smallest_damping_ratio,
)

# ----------------------------------------------------------------------------
# independent float measures (numpy's polyroots, not the module's batch roots)
# ----------------------------------------------------------------------------


def roots(c) -> np.ndarray:
    return np.polynomial.polynomial.polyroots(np.asarray([float(x) for x in c]))


def damping(c) -> float:
    r = roots(c)
    mod = np.abs(r)
    return float(np.min(np.where(mod > 0, -r.real / np.where(mod > 0, mod, 1), 0.0)))  # a root at 0: 0


def radius(c) -> float:
    return float(np.max(np.abs(roots(c))))


def abscissa(c) -> float:
    return float(np.max(roots(c).real))


def margin(c, region) -> float:
    """Positive when every root is inside ``region``, by how much (float)."""
    if region.kind == "half-plane":
        return -float(region.value) - abscissa(c)
    if region.kind == "sector":
        return damping(c) - float(region.value) ** 0.5
    return float(region.value) - radius(c)


def box(bounds):
    """Corners (all combinations, lowest power first) and edges (corner pairs that
    differ in one uncertain coefficient) of an interval polynomial."""
    free = [i for i, (lo, hi) in enumerate(bounds) if lo != hi]
    corners, keys = [], []
    for bits in itertools.product((0, 1), repeat=len(free)):
        c = [lo for lo, _ in bounds]
        for b, i in zip(bits, free):
            if b:
                c[i] = bounds[i][1]
        corners.append(c)
        keys.append(bits)
    edges = [(i, j) for i in range(len(keys)) for j in range(i + 1, len(keys))
             if sum(a != b for a, b in zip(keys[i], keys[j])) == 1]
    return corners, edges


def kharitonov(bounds):
    """The four Kharitonov polynomials (patterns l l u u, u u l l, l u u l, u l l u by k mod 4)."""
    pats = ["lluu", "uull", "luul", "ullu"]
    return [[bounds[k][0] if p[k % 4] == "l" else bounds[k][1] for k in range(len(bounds))] for p in pats]


# ----------------------------------------------------------------------------
# 3.1 shifted half-plane
# ----------------------------------------------------------------------------


def test_shift_worked_example():
    # note 3.1: [1, 3, 3, 1] shifted by 1/2 is (s + 1/2)^3
    assert shift_polynomial([1, 3, 3, 1], F(1, 2)) == [F(1, 8), F(3, 4), F(3, 2), F(1)]


def test_int_shift_matches_the_fraction_shift():
    p = [3, -2, 5, 7, 2]
    for alpha in (F(1, 2), F(-3, 8), F(2, 3), F(5)):
        R = int_shift(p, alpha)
        q = shift_polynomial(p, alpha)
        d = alpha.denominator
        m = len(p) - 1
        # R(x) = d^m q(x / d)
        assert [F(r) for r in R] == [d**m * c / F(d) ** i for i, c in enumerate(q)]
    S, ok = rows_to_float([int_shift(p, F(3, 8))], 3)
    q = shift_polynomial(p, F(3, 8))
    assert ok[0] and np.allclose(S[0] / S[0, -1], [float(c / q[-1]) for c in q], rtol=1e-15)


def test_shift_kharitonov_vertices_are_not_enough():
    # note 3.1: c0 in [11,14], c1 in [11,13], c2 in [5,6], c3 = 1, alpha = 1
    bounds = [(11, 14), (11, 13), (5, 6), (1, 1)]
    assert all(in_half_plane(k, 1) for k in kharitonov(bounds))
    assert not in_half_plane([14, 11, 6, 1], 1)
    corners, edges = box(bounds)
    assert not family_in_region(corners, edges, half_plane(1))
    w = region_witness(corners, edges, half_plane(1))
    assert w.kind == "corner" and list(w.member) == [14, 11, 6, 1]
    e = largest_real_part(corners, edges)
    # the corner's roots -0.9168 +- 1.5874 j (numpy)
    assert e.kind == "corner" and list(e.member) == [14, 11, 6, 1]
    assert e.value >= abscissa([14, 11, 6, 1]) and e.value == pytest.approx(abscissa([14, 11, 6, 1]), rel=2e-9)
    assert e.value == pytest.approx(-0.9168, abs=1e-4)


def test_half_plane_segment():
    # note 2.2 (Bialas): both ends Hurwitz, the midpoint is not
    p0, p1 = [5, 5, 5, 3, 1], [1, 2, 3, 5, 1]
    assert in_half_plane(p0) and in_half_plane(p1)
    assert not segment_in_half_plane(p0, p1)
    assert not in_half_plane([3, F(7, 2), 4, 4, 1])
    # shifting left makes it worse, shifting right (alpha < 0) does not save it either way
    assert segment_in_half_plane([1, 2, 1], [4, 4, 1], F(99, 100))
    assert not segment_in_half_plane([1, 2, 1], [4, 4, 1], 1)
    # an end of lower degree (a root at infinity) fails
    assert not segment_in_half_plane([1, 1], [1, 2, 1])


# ----------------------------------------------------------------------------
# 3.2 damping sector
# ----------------------------------------------------------------------------


def test_sector_polynomial_worked_examples():
    # note 3.2, zeta = 1/2 (kappa^2 = 1/3)
    h = sector_polynomial([1, F(6, 5), 1], F(1, 4))
    assert h == [1, F(12, 5), F(244, 75), F(16, 5), F(16, 9)]
    assert in_sector([1, F(6, 5), 1], F(1, 4))
    h = sector_polynomial([1, F(4, 5), 1], F(1, 4))
    assert h == [1, F(8, 5), F(164, 75), F(32, 15), F(16, 9)]
    assert not in_sector([1, F(4, 5), 1], F(1, 4))
    # damping ratio exactly zeta: on the boundary, not inside
    assert not in_sector([1, 1, 1], F(1, 4)) and in_sector([1, 1, 1], F(1, 4) - F(1, 10**12))


def test_sector_segment_worked_example():
    # note 3.2: p0 = 1 + 3s + 2s^2 + s^3, p1 = 7 + 8s + 4s^2 + s^3, zeta = 1/2
    p0, p1 = [1, 3, 2, 1], [7, 8, 4, 1]
    assert in_sector(p0, F(1, 4)) and in_sector(p1, F(1, 4))
    assert not segment_in_sector(p0, p1, F(1, 4))
    ls = sector_crossings(p0, p1, F(1, 4))
    # the note's factor 52 l^4 + 43 l^3 - 17 l^2 - 15 l + 1 of Res_u, solved independently by numpy
    ref = sorted(r.real for r in np.roots([52, 43, -17, -15, 1]) if abs(r.imag) < 1e-12 and 0 < r.real < 1)
    assert ls == pytest.approx(ref, abs=1e-12)
    assert ls == pytest.approx([0.062946, 0.561523], abs=1e-6)
    member = lambda l: [(1 - l) * a + l * b for a, b in zip(p0, p1)]
    assert damping(member(0.3)) < 0.5 < min(damping(member(0.05)), damping(member(0.6)))
    w = region_witness([p0, p1], [(0, 1)], damping_sector(F(1, 4)))
    assert w.kind == "edge" and ls[0] < w.l < ls[1] and w.strict
    assert not in_sector(list(w.member), F(1, 4))


def test_sector_kharitonov_vertices_are_not_enough():
    # note 3.2: c0 in [1,2], c1 = 4, c2 in [6,9], c3 = 1, zeta = 1/2
    bounds = [(1, 2), (4, 4), (6, 9), (1, 1)]
    ks = kharitonov(bounds)
    assert sorted(map(tuple, ks)) == sorted([(1, 4, 9, 1), (1, 4, 9, 1), (2, 4, 6, 1), (2, 4, 6, 1)])
    assert all(in_sector(k, F(1, 4)) for k in ks)
    assert not in_sector([2, 4, 9, 1], F(1, 4))
    corners, edges = box(bounds)
    w = region_witness(corners, edges, damping_sector(F(1, 4)))
    assert w.kind == "corner" and list(w.member) == [2, 4, 9, 1]
    e = smallest_damping_ratio(corners, edges)
    assert e.kind == "corner" and list(e.member) == [2, 4, 9, 1]
    assert e.value <= damping([2, 4, 9, 1]) and e.value == pytest.approx(damping([2, 4, 9, 1]), rel=2e-9)
    assert e.value == pytest.approx(0.455, abs=5e-4)  # roots -0.22 +- 0.4304 j
    assert family_in_region(corners, edges, damping_sector(F(e.value) ** 2))
    assert not family_in_region(corners, edges, damping_sector(F(e.value * (1 + 1e-8)) ** 2))


def test_damping_ratio_inside_an_edge():
    # note 3.2's segment: the smallest damping ratio lies inside the edge
    p0, p1 = [1, 3, 2, 1], [7, 8, 4, 1]
    e = smallest_damping_ratio([p0, p1], [(0, 1)])
    a, b = np.array(p0, float), np.array(p1, float)
    sampled = _brute(lambda q: (1 - q[0]) * a + q[0] * b, [(0, 1)], damping, -1, grid=401)
    assert e.kind == "edge" and 0.2 < e.l < 0.35
    assert e.value <= sampled and e.value == pytest.approx(sampled, rel=1e-8)
    assert damping(e.member) == pytest.approx(e.value, rel=1e-8)


# ----------------------------------------------------------------------------
# 3.3 disc
# ----------------------------------------------------------------------------


def test_bilinear_matrix_and_degree_caveat():
    assert bilinear_matrix(2) == [[1, 1, 1], [-2, 0, 2], [1, -1, 1]]
    f = [F(1, 3), F(-1, 2), 1, F(1, 4)]
    g = schur_to_hurwitz(f)
    ev = lambda p, x: sum(c * x**i for i, c in enumerate(p))
    assert g[0] == ev(f, 1) and g[-1] == (-1) ** 3 * ev(f, -1)
    # a root at z = -1: g loses its degree and f is not Schur
    f = [F(-1, 2), F(1, 2), 1]  # (z + 1)(z - 1/2)
    assert schur_to_hurwitz(f)[-1] == 0 and not is_schur(f)
    # a segment whose ends have (-1)^n f(-1) of opposite signs passes z = -1
    assert not segment_is_schur([F(1, 2), 0, 1], [F(1, 2), F(3, 1), 1])
    assert is_schur([F(1, 4), 0, 1]) and not is_schur([1, 0, 1])
    assert is_schur([-4, 0, 1], F(5, 2)) and not is_schur([-4, 0, 1], 2)


def test_disc_kharitonov_vertices_are_not_enough():
    # note 3.3 (a): c0 in [-1/10, 1/5], c1 in [-4/5, -2/5], c2 in [-3/10, 1/10], c3 = 1
    bounds = [(F(-1, 10), F(1, 5)), (F(-4, 5), F(-2, 5)), (F(-3, 10), F(1, 10)), (F(1), F(1))]
    assert all(is_schur(k) for k in kharitonov(bounds))
    bad = [F(-1, 10), F(-4, 5), F(-3, 10), F(1)]
    assert not is_schur(bad) and radius(bad) == pytest.approx(1.1055, abs=1e-4)
    corners, edges = box(bounds)
    assert not family_in_region(corners, edges, disc())
    e = largest_root_modulus(corners, edges)
    assert e.kind == "corner" and list(e.member) == [float(c) for c in bad]
    assert e.value >= radius(bad) and e.value == pytest.approx(radius(bad), rel=2e-9)


def test_disc_all_corners_are_not_enough():
    # note 3.3 (b): f = -0.028 + a1 z - 0.118 z^2 + 0.868 z^3 + a4 z^4 + z^5
    f = lambda a1, a4: [F(-28, 1000), a1, F(-118, 1000), F(868, 1000), a4, F(1)]
    a1s, a4s = (F(-127, 1000), F(309, 1000)), (F(12, 1000), F(404, 1000))
    corners = [f(x, y) for x in a1s for y in a4s]
    edges = [(0, 1), (2, 3), (0, 2), (1, 3)]
    assert all(is_schur(c) for c in corners)
    assert not segment_is_schur(corners[0], corners[1])  # the edge a1 = -0.127
    assert all(segment_is_schur(corners[a], corners[b]) for a, b in edges[1:])
    assert radius(f(F(-127, 1000), F(208, 1000))) == pytest.approx(1.00136, abs=1e-5)
    # the non-Schur interval a4 in (0.023682, 0.403009): its ends bracket it
    assert is_schur(f(F(-127, 1000), F(23, 1000))) and not is_schur(f(F(-127, 1000), F(24, 1000)))
    assert not is_schur(f(F(-127, 1000), F(403, 1000))) and is_schur(f(F(-127, 1000), F(4031, 10000)))
    w = region_witness(corners, edges, disc())
    assert w.kind == "edge" and w.corners == (0, 1) and w.strict and radius(w.member) > 1
    e = largest_root_modulus(corners, edges)
    assert e.kind == "edge" and e.corners == (0, 1) and e.value > 1
    sampled = _brute(lambda q: np.array(f(-0.127, q[0]), float), [(0.012, 0.404)], radius, 1, grid=401)
    assert e.value >= sampled and e.value == pytest.approx(sampled, rel=1e-8)


def test_disc_radius_scaling():
    # roots 0.5 and -0.8: inside |z| < 0.81, not |z| < 0.8
    f = [F(-2, 5), F(3, 10), 1]
    assert in_region(f, disc(F(81, 100))) and not in_region(f, disc(F(4, 5)))
    assert segment_in_region(f, [F(-1, 5), F(1, 10), 1], disc(F(81, 100)))


# ----------------------------------------------------------------------------
# input errors
# ----------------------------------------------------------------------------


def test_input_errors():
    with pytest.raises(SpecError, match="zeta2"):
        damping_sector(1)
    with pytest.raises(SpecError, match="radius"):
        disc(0)
    with pytest.raises(SpecError, match="corners"):
        family_in_region([], [], disc())
    with pytest.raises(SpecError, match=r"corners\[1\]"):
        family_in_region([[1, 1], [1, 2, 1]], [(0, 1)], disc())
    with pytest.raises(SpecError, match=r"corners\[1\]"):
        family_in_region([[1, 1], [1, -1]], [(0, 1)], disc())
    with pytest.raises(SpecError, match="edges"):
        family_in_region([[1, 1], [2, 1]], [(0, 2)], disc())
    with pytest.raises(SpecError, match="edges"):
        family_in_region([[1, 1], [2, 1]], [(0, 0.5)], disc())
    with pytest.raises(SpecError, match="region"):
        family_in_region([[1, 1], [2, 1]], [(0, 1)], "disc")
    with pytest.raises(SpecError, match="p"):
        in_sector([0, 0], F(1, 4))
    with pytest.raises(SpecError, match=r"p\[1\]"):
        in_half_plane([1, float("nan")])


# ----------------------------------------------------------------------------
# property tests against numpy
# ----------------------------------------------------------------------------

REGIONS = [half_plane(0), half_plane(F(1, 2)), half_plane(-1), damping_sector(F(1, 4)), damping_sector(F(1, 10)),
           damping_sector(F(7, 10)), disc(), disc(F(1, 2)), disc(2)]

coeff_lists = st.integers(1, 5).flatmap(
    lambda n: st.tuples(st.lists(st.integers(-9, 9), min_size=n, max_size=n), st.integers(1, 3))
).map(lambda t: t[0] + [t[1]])


@settings(max_examples=150, deadline=None)
@given(coeff_lists, st.sampled_from(REGIONS))
def test_point_tests_agree_with_numpy(c, region):
    m = margin(c, region)
    if m > 1e-3:
        assert in_region(c, region)
    elif m < -1e-3:
        assert not in_region(c, region)


def _inside_poly(draw, region, n, near=False):
    """A polynomial of degree n with roots drawn inside ``region`` (rounded
    coefficients); with ``near``, the roots lie close to the region's boundary."""
    rs = []
    while len(rs) < n:
        pair = n - len(rs) >= 2 and draw(st.booleans())
        if region.kind == "disc":
            rad = float(region.value) * (draw(st.floats(0.8, 1.01)) if near else draw(st.floats(0.05, 1.02)))
            ang = draw(st.floats(0, np.pi)) if pair else draw(st.sampled_from([0.0, np.pi]))
            z = rad * np.exp(1j * ang)
        else:
            w = draw(st.floats(0.2, 3.0))
            if near and region.kind == "sector":
                zeta = float(region.value) ** 0.5
                zr = min(1.0, zeta + draw(st.floats(0.0, 0.12)))
            else:
                zr = draw(st.floats(0.02, 1.0)) if pair else 1.0
            z = complex(-zr * w, w * np.sqrt(1 - zr * zr))
            if region.kind == "half-plane":
                z = complex(-float(region.value) - draw(st.floats(0.005, 0.4)), z.imag) if near else \
                    z - float(region.value) * draw(st.floats(0.9, 1.1))
        rs += [z, z.conjugate()] if pair else [complex(z.real, 0)]
    c = np.real(np.poly(rs))[::-1]
    return [F(round(x * 256), 256) for x in c[:-1]] + [F(1)]


@st.composite
def segments(draw):
    region = draw(st.sampled_from(REGIONS))
    n = draw(st.integers(2, 5))
    near = draw(st.booleans())
    return region, _inside_poly(draw, region, n, near), _inside_poly(draw, region, n, near)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(segments())
def test_segment_tests_agree_with_a_dense_grid(seg):
    region, p0, p1 = seg
    assume(in_region(p0, region) and in_region(p1, region))
    exact = segment_in_region(p0, p1, region)
    ls = np.linspace(0, 1, 501)
    worst = min(margin([(1 - l) * float(a) + l * float(b) for a, b in zip(p0, p1)], region) for l in ls)
    if exact:
        assert worst > -1e-6  # no sample clearly outside
    else:
        w = region_witness([p0, p1], [(0, 1)], region)
        assert w is not None and w.kind == "edge"
        if w.strict:
            assert not in_region(list(w.member), region)
            assert margin(w.member, region) < 1e-6  # numpy agrees the member is not inside


def _sector_segment_by_h_family(p0, p1, zeta2) -> bool:
    """Independent exact test: the members' h_l are quadratic in l; the exact
    one-parameter stability set of h_l must contain [0, 1]."""
    n = len(p0) - 1
    d = [b - a for a, b in zip(p0, p1)]
    C = [[F(0)] * 3 for _ in range(2 * n + 1)]
    k2 = zeta2 / (1 - zeta2)
    # Re[(1 + j kappa)^i (1 - j kappa)^k] from complex binomials in sqrt(k2)
    def re(i, k):
        total = F(0)
        for a in range(i + 1):
            for b in range(k + 1):
                if (a + b) % 2 == 0:
                    # (j kappa)^a (-j kappa)^b = j^(a+b) (-1)^b kappa^(a+b)
                    total += comb(i, a) * comb(k, b) * (-1) ** b * (-1) ** ((a + b) // 2) * k2 ** ((a + b) // 2)
        return total
    for i in range(n + 1):
        for k in range(n + 1):
            t = re(i, k)
            C[i + k][0] += p0[i] * p0[k] * t
            C[i + k][1] += (p0[i] * d[k] + d[i] * p0[k]) * t
            C[i + k][2] += d[i] * d[k] * t
    for piece in stable_pieces([polynomial_family(C)], None, None):
        if (piece.lo is None or rr.compare(piece.lo.root, 0) < 0) and (piece.hi is None or rr.compare(piece.hi.root, 1) > 0):
            return True
    return False


@st.composite
def sector_segments(draw):
    zeta2 = draw(st.sampled_from([F(1, 4), F(1, 10), F(1, 2), F(4, 5)]))
    n = draw(st.integers(2, 4))
    region = damping_sector(zeta2)
    near = draw(st.booleans())
    return zeta2, _inside_poly(draw, region, n, near), _inside_poly(draw, region, n, near)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(sector_segments())
def test_sector_segment_agrees_with_the_h_family(seg):
    zeta2, p0, p1 = seg
    assume(in_sector(p0, zeta2) and in_sector(p1, zeta2))
    assert segment_in_sector(p0, p1, zeta2) == _sector_segment_by_h_family(p0, p1, zeta2)


# ----------------------------------------------------------------------------
# extreme values against dense sampling with local refinement
# ----------------------------------------------------------------------------


def _brute(fam, bounds_q, measure, sense, grid=25):
    """Best ``sense * measure`` over the box ``bounds_q`` of ``fam(q)``: a grid, then a
    compass search from the best few grid points (clipped to the box)."""
    d = len(bounds_q)
    axes = [np.linspace(lo, hi, grid) for lo, hi in bounds_q]
    pts = np.array(list(itertools.product(*axes)))
    vals = np.array([sense * measure(fam(q)) for q in pts])
    best = vals.max()
    lo = np.array([b[0] for b in bounds_q])
    hi = np.array([b[1] for b in bounds_q])
    for j in np.argsort(-vals)[:3]:
        q, v = pts[j].copy(), vals[j]
        step = (hi - lo) / grid
        while step.max() > 1e-10 * max(1.0, np.abs(hi - lo).max()):
            moved = False
            for k in range(d):
                for sgn in (1, -1):
                    trial = q.copy()
                    trial[k] = np.clip(trial[k] + sgn * step[k], lo[k], hi[k])
                    tv = sense * measure(fam(trial))
                    if tv > v:
                        q, v, moved = trial, tv, True
            if not moved:
                step /= 2
        best = max(best, v)
    return sense * best


@st.composite
def affine_families(draw, kind):
    """``p(q) = p0 + q1 p1 + q2 p2``, ``q`` in ``[0, 1]^2``: p0 with roots inside the
    region's natural domain, p1, p2 small perturbations (the leading coefficient fixed)."""
    n = draw(st.integers(2, 4))
    region = disc() if kind == "disc" else half_plane(0)
    p0 = _inside_poly(draw, region, n)
    scale = F(draw(st.integers(1, 10)), 16) if kind == "disc" else F(draw(st.integers(1, 16)), 8)
    dirs = [[draw(st.integers(-8, 8)) * scale / 8 for _ in range(n)] + [F(0)] for _ in range(2)]
    corners = [[c + a * x + b * y for c, x, y in zip(p0, *dirs)] for a in (0, 1) for b in (0, 1)]
    edges = [(0, 1), (2, 3), (0, 2), (1, 3)]
    fl = np.array([[float(c) for c in p] for p in corners])

    def fam(q):
        # bilinear interpolation of the corners = the affine family (corners are p0 + a p1 + b p2)
        return fl[0] + q[0] * (fl[2] - fl[0]) + q[1] * (fl[1] - fl[0])

    return corners, edges, fam


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(affine_families("continuous"))
def test_damping_ratio_against_sampling(case):
    corners, edges, fam = case
    e = smallest_damping_ratio(corners, edges)
    sampled = _brute(fam, [(0, 1), (0, 1)], damping, -1)
    if not e.certified:  # not robustly Hurwitz: a member with a root in Re s >= 0
        assert e.value <= 1e-9 and damping(e.member) <= 1e-6
        return
    assert e.value <= sampled + 1e-12  # never beyond the brute force
    assert e.value == pytest.approx(sampled, rel=1e-6, abs=1e-9)
    assert damping(e.member) == pytest.approx(e.value, rel=1e-5, abs=1e-8)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(affine_families("disc"))
def test_spectral_radius_against_sampling(case):
    corners, edges, fam = case
    e = largest_root_modulus(corners, edges)
    sampled = _brute(fam, [(0, 1), (0, 1)], radius, 1)
    assert e.value >= sampled - 1e-12
    assert e.value == pytest.approx(sampled, rel=1e-6)
    assert radius(e.member) == pytest.approx(e.value, rel=1e-5)
    assert family_in_region(corners, edges, disc(F(e.value)))
    if e.value < 1:
        assert family_in_region(corners, edges, disc())
    elif e.value > 1 + 1e-8:
        assert not family_in_region(corners, edges, disc())


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(affine_families("continuous"))
def test_spectral_abscissa_against_sampling(case):
    corners, edges, fam = case
    e = largest_real_part(corners, edges)
    sampled = _brute(fam, [(0, 1), (0, 1)], abscissa, 1)
    assert e.value >= sampled - 1e-12
    assert e.value == pytest.approx(sampled, rel=1e-6, abs=1e-9)


QUANTITIES = {
    "damping_ratio": (smallest_damping_ratio, damping, -1, damping_sector(F(9, 100))),
    "spectral_radius": (largest_root_modulus, radius, 1, disc()),
    "spectral_abscissa": (largest_real_part, abscissa, 1, half_plane(F(1, 2))),
}


@st.composite
def segment_families(draw):
    """One edge between two polynomials with roots near a region's boundary: the
    extreme often lies inside the edge."""
    name = draw(st.sampled_from(sorted(QUANTITIES)))
    region = QUANTITIES[name][3]
    n = draw(st.integers(2, 5))
    return name, _inside_poly(draw, region, n, True), _inside_poly(draw, region, n, True)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(segment_families())
def test_extremes_on_a_segment_against_sampling(case):
    name, p0, p1 = case
    fn, measure, sense, _ = QUANTITIES[name]
    e = fn([p0, p1], [(0, 1)])
    a, b = np.array([float(c) for c in p0]), np.array([float(c) for c in p1])
    sampled = _brute(lambda q: (1 - q[0]) * a + q[0] * b, [(0, 1)], measure, sense, grid=401)
    if not e.certified:
        assert name == "damping_ratio" and e.value <= 1e-9 and damping(e.member) <= 1e-6
        return
    assert sense * e.value >= sense * sampled - 1e-12  # never beyond the brute force
    assert e.value == pytest.approx(sampled, rel=1e-6, abs=1e-9)
    assert measure(e.member) == pytest.approx(e.value, rel=1e-5, abs=1e-8)
