"""The family model (issue 11): every family kind against worked examples and an independent method.

Sources: shared/notes/families-math.md (sections cited per test; its examples are exact and were
recomputed there), Chapellat & Bhattacharyya, IEEE TAC 34(3) 1989 (generalized Kharitonov theorem),
Bartlett, Hollot & Lin, MCSS 1 1988 (edge theorem).  The independent method is dense sampling of every
edge of the parameter box (and random interior points) with numpy roots.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import (
    AffinePolynomial,
    IntervalPlant,
    IntervalPlantLoop,
    IntervalPolynomial,
    ReferenceModel,
    SpecError,
    UDEDesign,
    check,
    is_special_multiplier,
)
from kharitonov_ude.families._kinds import family_of
from kharitonov_ude.stability._routh import hurwitz_exact


def _unstable(coeffs, tol=1e-9) -> bool:
    c = np.trim_zeros(np.asarray(coeffs, dtype=float), "b")
    roots = np.roots(c[::-1])
    scale = max(1.0, float(np.max(np.abs(roots)))) if roots.size else 1.0
    return bool(roots.size and np.max(roots.real) > tol * scale)


# ----------------------------------------------------------------------------
# the UDE loop with any filter and an uncertain gain
# ----------------------------------------------------------------------------


def test_pc_is_derived_from_the_control_law():
    # Issue 11: derive Pc from the law (11)/(15) in the Laplace domain.  Plant P Y = b U + D; the
    # controller (eq. (16) with the nominal gain b0): U = (Pm + Pk) / (b0 (1 - Gf)) (Gm C - Y) + Pa Y / b0,
    # Gm = bm / Pm, Gf = Nf / Df.  Eliminating U gives Y with denominator b Pm Pc (note 1.4).
    sp = pytest.importorskip("sympy")
    s, b, b0, bm, C, D = sp.symbols("s b b0 bm C D")
    T = sp.Rational(1, 7)
    pm = s**2 + 10 * s + 25
    pk = 3 * s + 2
    pa = s**2 - s + 4
    P = s**2 + 5 * s + 7  # a member: Pa + f with f = (3, 6)
    nf, df = 1 + 3 * T * s, (1 + T * s) ** 3  # a filter that needs the segment test
    Y, U = sp.symbols("Y U")
    law = sp.Eq(U, (pm + pk) / (b0 * (1 - nf / df)) * (bm / pm * C - Y) + pa * Y / b0)
    plant = sp.Eq(P * Y, b * U + D)
    sol = sp.solve([law, plant], [Y, U], dict=True)[0]
    den = sp.fraction(sp.factor(sp.together(sol[Y])))[1]
    r = b0 / b
    pc = sp.expand(df * (pm + pk) - (df - nf) * pa + r * (df - nf) * P)
    # the closed loop's denominator is Pc up to Pm and constant factors
    assert sp.simplify(sp.expand(den) / sp.expand(pm * pc * b)).is_constant()
    # and the package builds the same Pc
    design = UDEDesign(IntervalPlant([4, -1], [3, 6], [3, 6], b=2.0), ReferenceModel([25, 10], 25), k=[2, 3],
                       T=float(T), filter_num=[1, 3], filter_den=[1, 3, 3, 1], b_nominal=3.0)
    want = sp.Poly(pc.subs({b: 2, b0: 3}), s).all_coeffs()[::-1]
    got = design.pc([3, 6])
    assert got == pytest.approx([float(c.subs(T, float(T))) if hasattr(c, "subs") else float(c) for c in want],
                                rel=1e-12)


def test_paper_filter_gives_eq_19():
    # Gf = 1/(Ts+1), r = 1: Pc = (Pm + Pk) + T s (Pm + Pk + P - Pa) (the paper's eq. (19)), exactly.
    d = ku.example("servo")
    A, B, C = d.pc_parts()
    T = Fraction(d.T)
    beta = [Fraction(25), Fraction(10), Fraction(1)]
    for f in [(0, 0), (425, 25), (100, 3)]:
        pc = [a + sum(Fraction(fj) * c[i] for fj, c in zip(f, C)) for i, a in enumerate(A)]
        q = [b + Fraction(fi) for b, fi in zip(beta, list(f) + [0])]
        eq19 = [beta[0]] + [beta[i] + T * q[i - 1] for i in (1, 2)] + [T * q[2]]
        assert pc == eq19


@pytest.mark.parametrize(
    "num, den, special",
    [
        # shared/notes/families-math.md, 1.4 (the table): Df - Nf in x = T s
        ([1], [1, 1], True),  # T s
        ([1], [1, 2, 1], True),  # T s (T s + 2)
        ([1, 3], [1, 3, 3, 1], True),  # T^2 s^2 (T s + 3)
        ([1], [1, 0.8, 1], True),  # T s (T s + 2 zeta), any zeta
        ([1], [1, 3, 3, 1], False),  # T s (T^2 s^2 + 3 T s + 3): a Hurwitz complex pair
    ],
)
def test_filter_multiplier_special_form(num, den, special):
    d = UDEDesign(IntervalPlant([0, 0], [0, 0], [1, 1]), ReferenceModel([25, 10]), T=0.1, filter_num=num,
                  filter_den=den)
    assert d.multiplier_is_special() is special
    assert d.family().method == ("vertices" if special else "segments")


def test_special_multiplier_exact_cases():
    # s^t (a s + b) U(s) R(s): anti-Hurwitz U, even/odd R (Chapellat & Bhattacharyya 1989)
    assert is_special_multiplier([0, 0, 1])  # s^2
    assert is_special_multiplier([-1, 0, 1])  # s^2 - 1: even
    assert is_special_multiplier([2, -3, 1])  # (s - 1)(s - 2): anti-Hurwitz
    assert is_special_multiplier([-1, -1, 1, 1])  # (s + 1)^2 (s - 1) = (s^2 - 1)(s + 1)
    assert not is_special_multiplier([1, 2, 1])  # (s + 1)^2
    assert not is_special_multiplier([3, 3, 1])  # s^2 + 3 s + 3


def test_third_order_filter_vertices_pass_but_a_segment_fails():
    # shared/notes/families-math.md, 1.4: Gf = 1/(Ts+1)^3, T = 1, r = 41/2000, Pm + Pk = s^2 + 1.2488 s
    # + 0.0165, Pa = s^2, P = s^2 - (22153/410) s + p0, p0 in [-42583/2050, -78927/10250]: both vertex
    # Pc are Hurwitz, p0 = -19.6 is not.
    plant = IntervalPlant([0, 0], [-42583 / 2050, -22153 / 410], [-78927 / 10250, -22153 / 410], b=2000.0)
    d = UDEDesign(plant, ReferenceModel([1, 2], 1), k=[-0.9835, -0.7512], T=1.0, filter_num=[1],
                  filter_den=[1, 3, 3, 1], b_nominal=41.0)
    assert d.family().method == "segments"
    assert all(hurwitz_exact(list(t.start)) and hurwitz_exact(list(t.end)) for t in d.family().tests)
    v = check(d)
    assert not v.robustly_stable and v.method == "segments"
    p0 = v.counterexample[0]
    assert -42583 / 2050 < p0 < -78927 / 10250
    assert not hurwitz_exact(list(d.family().polynomial(v.counterexample)))
    assert _unstable(v.counterexample_coefficients)
    assert not hurwitz_exact(list(d.family().polynomial([-19.6, -22153 / 410])))


def test_uncertain_gain_with_a_hole_is_caught():
    # A vertex whose stable r = b0/b set has a hole: Pc(r) = (1 + T s) M - T s Pa + r T s P with
    # M = s^3 + 8.4 s^2 + 2.9 s + 9.3, Pa = s^3 - 1.2 s^2 - 7.6 s + 9.3, P = s^3 + 7.4 s^2 + 1.2 s + 0.9,
    # T = 0.03 is Hurwitz for r in (0, 7.3186) U (1991.24, inf) (exact one-parameter range, found by a
    # random search).  With b in [1/3000, 1] and b0 = 1 both extreme gains are stable, r = 100 is not.
    M, pa, P = [9.3, 2.9, 8.4], [9.3, -7.6, -1.2], [0.9, 1.2, 7.4]
    f = [p - a for p, a in zip(P, pa)]
    plant = IntervalPlant(pa, f, f, b=(1 / 3000, 1.0))
    d = UDEDesign(plant, ReferenceModel(M), k=[0, 0, 0], T=0.03, b_nominal=1.0)
    for b in (1 / 3000, 1.0):
        assert check(d.with_gain_fixed(b)).robustly_stable
    v = check(d)
    assert not v.robustly_stable
    b = v.counterexample_member["b"]
    assert 1 / 1991.24 < b < 1 / 7.3186
    assert _unstable(v.counterexample_coefficients)
    # the exact set in r, independently
    D = np.polynomial.polynomial.polyadd(M + [1], np.polynomial.polynomial.polymul([0, 0.03], np.subtract(M + [1], pa + [1])))
    r = ku.parameter_range(list(D), list(np.polynomial.polynomial.polymul([0, 0.03], P + [1])), positive=True)
    assert r.intervals[0][1] == pytest.approx(7.3186, rel=1e-4) and r.intervals[1][0] == pytest.approx(1991.24, rel=1e-5)
    assert v.to_dict()["counterexample"]["b"] == b


def test_uncertain_gain_json_has_b():
    d = UDEDesign(IntervalPlant([0, 0], [0, 0], [425, 25], b=(2000, 3000)), ReferenceModel([25, 10], 25), T=0.005)
    assert d.b_nominal == 2500
    v = check(d)
    assert v.robustly_stable and v.method == "segments"
    assert [t.name for t in d.family().tests][0].startswith("P11 (b from 2000 to 3000)")


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(filter_num=[1, 1], filter_den=[1, 1]), "controller.filter_num"),  # not strictly proper
        (dict(filter_num=[2], filter_den=[1, 1]), "controller.filter_num"),  # DC gain 2
        (dict(filter_num=[1], filter_den=[1, -1]), "controller.filter_den"),  # unstable
        (dict(filter_num=[1], filter_den=[1]), "controller.filter_den"),  # degree 0
        (dict(b_nominal=-1.0), "controller.b_nominal"),  # wrong sign
    ],
)
def test_bad_filters_and_gains_name_the_field(kwargs, field):
    with pytest.raises(SpecError) as info:
        UDEDesign(IntervalPlant([0], [0], [1]), ReferenceModel([1]), T=0.1, **kwargs)
    assert info.value.field == field


@pytest.mark.parametrize("b, problem", [((-1.0, 1.0), "holds 0"), ((2.0, 1.0), "reversed"), ((1.0,), "interval")])
def test_bad_gain_interval(b, problem):
    with pytest.raises(SpecError, match=problem) as info:
        IntervalPlant([0], [0], [1], b=b)
    assert info.value.field == "plant.b"


# ----------------------------------------------------------------------------
# a fixed controller around an interval plant
# ----------------------------------------------------------------------------

# shared/notes/families-math.md, 1.3 (exact): all 16 vertices Hurwitz, exactly one of 32 segments fails.
NOTE_LOOP = IntervalPlantLoop([3, 0.6, 3], [1.5, 1.1, 2.2], [0.5, 1.5], [2, 2.3], [0.3, 1, 1.4, 1], [0.9, 2.1, 1.5, 1])


def test_note_loop_one_segment_fails():
    v = check(NOTE_LOOP)
    assert not v.robustly_stable and v.method == "segments"
    assert len(v.vertices) == 16 and all(x.hurwitz for x in v.vertices)
    assert len(v.segments) == 32
    assert [s.name for s in v.segments if not s.hurwitz] == ["Np:K1-K4 Dp:K1"]
    bad = next(s for s in v.segments if not s.hurwitz)
    assert bad.start == pytest.approx([39 / 20, 663 / 100, 641 / 100, 197 / 20, 22 / 5, 11 / 5])
    assert bad.end == pytest.approx([129 / 20, 753 / 100, 1091 / 100, 197 / 20, 22 / 5, 11 / 5])
    # Delta_4 has its roots 0.607939 and 0.951529 in (0, 1): the unstable members have c0 = 1/2 + 3/2 l there
    c0 = v.counterexample_member["num"][0]
    assert 0.5 + 1.5 * 0.607939 < c0 < 0.5 + 1.5 * 0.951529
    assert v.counterexample_member["den"] == [0.3, 1.0, 1.5, 1.0]
    assert _unstable(v.counterexample_coefficients)
    # at l = 61/100 (plant numerator 283/200 + 3/2 s) the closed loop is exactly unstable
    fam = NOTE_LOOP.family()
    assert not hurwitz_exact(list(fam.polynomial([Fraction(283, 200), 1.5, 0.3, 1, 1.5, 1])))


def test_pid_around_an_uncertain_gain_passes_all_vertices_but_is_unstable():
    # PID (2.23 s^2 + 4.87 s + 4.5)/s around K / (s^3 + 3.4 s^2 + 1.9 s + 1.1): K s Dp + Nc ... has the
    # stable gain set K in (0, 0.3138) U (1.4226, inf) (exact one-parameter range); with K in [0.2, 2] and
    # a 1% denominator box all 16 vertex plants are stable, K = 0.8 is not.
    loop = IntervalPlantLoop([4.5, 4.87, 2.23], [0, 1], [0.2], [2.0], [1.09, 1.88, 3.38, 1], [1.11, 1.92, 3.42, 1])
    v = check(loop)
    # Np = K has two Kharitonov polynomials (K1 = K3 = lo, K2 = K4 = hi): 8 distinct vertex plants of 16
    assert all(x.hurwitz for x in v.vertices) and len(v.vertices) == 8
    assert not v.robustly_stable and v.method == "segments"
    assert 0.3 < v.counterexample_member["num"][0] < 1.43
    assert _unstable(v.counterexample_coefficients)
    r = ku.parameter_range([0, 1.1, 1.9, 3.4, 1], [4.5, 4.87, 2.23], positive=True)
    assert r.intervals[0][1] == pytest.approx(0.3138, rel=1e-3) and r.intervals[1][0] == pytest.approx(1.4226, rel=1e-4)


def test_pi_controller_needs_vertices_only():
    # (kp s + ki)/s: Nc = kp s + ki and Dc = s are special (Hollot & Yang 1990): 16 vertices decide.
    loop = IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    fam = loop.family()
    assert fam.method == "vertices" and len(fam.tests) == 8  # Np = [1, 2] has 2 distinct Kharitonov polynomials
    assert check(loop).robustly_stable


@pytest.mark.parametrize(
    "args, field",
    [
        (([1], [0, 0], [1], [2], [1, 1], [2, 2]), "fixed_controller.den"),  # zero denominator
        (([1], [1], [2], [1], [1, 1], [2, 2]), "interval_plant.num_lower[0]"),  # reversed
        (([1], [1], [1], [2, 3], [1, 1], [2, 2]), "interval_plant.num_upper"),  # lengths differ
        (([1], [0, 1], [1], [2], [1, 2, -1], [2, 3, 1]), "interval_plant"),  # leading interval holds 0
    ],
)
def test_bad_loops_name_the_field(args, field):
    with pytest.raises(SpecError) as info:
        IntervalPlantLoop(*args)
    assert info.value.field == field


# ----------------------------------------------------------------------------
# affine polytopes
# ----------------------------------------------------------------------------


def test_polyx_edgetest_pitfall():
    # shared/notes/families-math.md, 2.1 (exact): p0 = 0.9 + s + s^2 + s^3, p1 = 3s + 3s^2, p2 = 9 + 3s + 3s^2,
    # Q = [0, 1]^2: all 4 corners are Hurwitz, the edge q1 = 0 holds q = (0, 1/5), 2.7 + 1.6 s + 1.6 s^2 + s^3.
    fam = AffinePolynomial([0.9, 1, 1, 1], {"q1": ((0, 1), [0, 3, 3, 0]), "q2": ((0, 1), [9, 3, 3, 0])})
    poly = fam.family().polytope()
    assert all(hurwitz_exact(list(c)) for c in poly.corners)
    v = check(fam)
    assert not v.robustly_stable and v.method == "edges" and len(v.segments) == 4
    assert v.counterexample_member == {"q": {"q1": 0.0, "q2": 0.2}}
    assert v.counterexample_coefficients == pytest.approx([2.7, 1.6, 1.6, 1.0])


def test_polytope_edge_count():
    params = {f"q{j}": ((0, 1), [0.01 * (j + 1), 0, 0, 0]) for j in range(4)}
    fam = AffinePolynomial([1, 3, 3, 1], params).family()
    assert len(fam.tests) == 4 * 2**3  # d 2^(d-1)


def test_polytope_lead_holding_zero_is_refused():
    with pytest.raises(SpecError, match="leading coefficient"):
        AffinePolynomial([1, 1, 1], {"a": ((-2, 0), [0, 0, 1])})


# ----------------------------------------------------------------------------
# against an independent method: dense sampling of every edge of the box
# ----------------------------------------------------------------------------


def _box_edges_sampled(family, points: int = 41, interior: int = 300, seed: int = 0):
    """Members on every edge of the parameter box (and some inside), as polynomials."""
    lo, hi = np.asarray(family.lower, float), np.asarray(family.upper, float)
    free = [j for j in range(lo.size) if lo[j] != hi[j]]
    t = np.linspace(0, 1, points)
    rows = []
    for bits in itertools.product((0, 1), repeat=len(free)):
        base = lo.copy()
        for bit, j in zip(bits, free):
            if bit:
                base[j] = hi[j]
        for k, j in enumerate(free):
            if bits[k]:
                continue
            q = np.repeat(base[None], points, axis=0)
            q[:, j] = lo[j] + t * (hi[j] - lo[j])
            rows.append(q)
    rng = np.random.default_rng(seed)
    rows.append(lo + (hi - lo) * rng.random((interior, lo.size)))
    if not free:
        rows.append(lo[None])
    return family.polynomials(np.vstack(rows))


def _agrees_with_sampling(target):
    family = family_of(target)
    v = check(target)
    sampled_unstable = any(_unstable(p, 1e-7) for p in _box_edges_sampled(family))
    if sampled_unstable:
        assert not v.robustly_stable
    if not v.robustly_stable:
        assert _unstable(v.counterexample_coefficients, -1e-12) or not hurwitz_exact(list(v.counterexample_coefficients))
    return v.robustly_stable


coef = st.floats(-3, 6, allow_nan=False).map(lambda x: round(x, 2))


@st.composite
def ude_designs(draw):
    n = draw(st.integers(1, 3))
    am = [draw(st.floats(0.5, 8).map(lambda x: round(x, 1))) for _ in range(n)]
    a = [draw(coef) for _ in range(n)]
    lo = [draw(coef) for _ in range(n)]
    hi = [x + draw(st.floats(0, 3).map(lambda w: round(w, 2))) for x in lo]
    k = [draw(st.floats(-2, 4).map(lambda x: round(x, 1))) for _ in range(n)]
    T = draw(st.sampled_from([0.01, 0.05, 0.2, 0.5, 1.0]))
    num, den = draw(st.sampled_from([([1], [1, 1]), ([1], [1, 2, 1]), ([1, 3], [1, 3, 3, 1]), ([1], [1, 3, 3, 1])]))
    b = draw(st.sampled_from([1.0, (0.5, 2.0), (1.0, 4.0)]))
    return UDEDesign(IntervalPlant(a, lo, hi, b=b), ReferenceModel(am), k=k, T=T, filter_num=num, filter_den=den)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ude_designs())
def test_random_ude_families_agree_with_edge_sampling(design):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ku.KharitonovWarning)
        _agrees_with_sampling(design)


@st.composite
def loops(draw):
    nc = [draw(st.floats(0.1, 5).map(lambda x: round(x, 1))) for _ in range(draw(st.integers(1, 3)))]
    dc = [draw(st.floats(0, 3).map(lambda x: round(x, 1))) for _ in range(draw(st.integers(1, 3)))] + [1.0]
    kn, kd = draw(st.integers(1, 2)), draw(st.integers(2, 3))
    nlo = [draw(st.floats(0.1, 3).map(lambda x: round(x, 1))) for _ in range(kn)]
    nhi = [x + draw(st.floats(0, 1).map(lambda w: round(w, 1))) for x in nlo]
    dlo = [draw(st.floats(0, 5).map(lambda x: round(x, 1))) for _ in range(kd)] + [1.0]
    dhi = [x + draw(st.floats(0, 1).map(lambda w: round(w, 1))) for x in dlo[:-1]] + [1.0]
    return IntervalPlantLoop(nc, dc, nlo, nhi, dlo, dhi)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(loops())
def test_random_loops_agree_with_edge_sampling(loop):
    _agrees_with_sampling(loop)


@st.composite
def polytopes(draw):
    m = draw(st.integers(2, 4))
    p0 = np.poly(-np.array([draw(st.floats(0.3, 3)) for _ in range(m)]))[::-1].round(2).tolist()
    d = draw(st.integers(1, 3))
    params = {}
    for j in range(d):
        c = [draw(st.floats(-2, 2).map(lambda x: round(x, 2))) for _ in range(m)] + [0.0]
        params[f"q{j}"] = ((0.0, draw(st.floats(0.1, 1.5).map(lambda x: round(x, 2)))), c)
    return AffinePolynomial(p0, params)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polytopes())
def test_random_polytopes_agree_with_edge_sampling(poly):
    _agrees_with_sampling(poly)


def test_sampling_oracle_can_fail():
    # the oracle above is not vacuous: it finds the unstable edge member of the PolyX pitfall
    fam = AffinePolynomial([0.9, 1, 1, 1], {"q1": ((0, 1), [0, 3, 3, 0]), "q2": ((0, 1), [9, 3, 3, 0])}).family()
    assert any(_unstable(p, 1e-7) for p in _box_edges_sampled(fam))
    # and the note's loop: its failing segment (num0 from 1/2 to 2 at den = K1) is an edge of the box
    assert any(_unstable(p, 1e-7) for p in _box_edges_sampled(NOTE_LOOP.family()))


# ----------------------------------------------------------------------------
# discrete time (issue 12): Schur stability, where Kharitonov's vertices are not enough
# ----------------------------------------------------------------------------


def test_schur_family_whose_kharitonov_vertices_pass_is_caught():
    # shared/notes/families-math.md, 3.3 (a): c0 in [-1/10, 1/5], c1 in [-4/5, -2/5], c2 in [-3/10, 1/10],
    # c3 = 1: the four Kharitonov polynomials are Schur, the corner (-1/10, -4/5, -3/10, 1) has a root of
    # modulus 1.1055.
    fam = IntervalPolynomial([-0.1, -0.8, -0.3, 1], [0.2, -0.4, 0.1, 1], domain="discrete")
    for k in fam.kharitonov().values():
        assert max(abs(np.roots(list(k)[::-1]))) < 1
    v = check(fam)
    assert not v.robustly_stable and v.method == "edges"
    assert max(abs(np.roots(list(v.counterexample)[::-1]))) == pytest.approx(1.1055, abs=1e-4)
    assert ku.margins(fam).spectral_radius == pytest.approx(1.1054882, rel=1e-6)


def test_schur_family_whose_corners_pass_is_caught():
    # 3.3 (b), degree 5: all 4 corners are Schur, the edge a1 = -0.127 is not for a4 in (0.023682, 0.403009)
    fam = AffinePolynomial([-0.028, 0, -0.118, 0.868, 0, 1],
                           {"a1": ((-0.127, 0.309), [0, 1, 0, 0, 0, 0]), "a4": ((0.012, 0.404), [0, 0, 0, 0, 1, 0])},
                           domain="discrete")
    for corner in fam.family().polytope().corners:
        assert max(abs(np.roots([float(c) for c in corner][::-1]))) < 1
    v = check(fam)
    assert not v.robustly_stable
    q = v.counterexample_member["q"]
    assert q["a1"] == -0.127 and 0.023682 < q["a4"] < 0.403009
    assert max(abs(np.roots(list(v.counterexample_coefficients)[::-1]))) > 1


def test_robust_schur_family_agrees_with_sampling():
    fam = IntervalPolynomial([0.1, 0.2, 1], [0.2, 0.3, 1], domain="discrete")
    assert check(fam).robustly_stable
    assert ku.monte_carlo(fam, 5000, seed=3).unstable == 0
    # z^2 + c1 z + c0 is Schur iff |c0| < 1 and |c1| < 1 + c0 (Jury): the box scaled by rho about its
    # centre (0.15, 0.25) with half-widths (0.05, 0.05) first fails at c0 = 0.15 - 0.05 rho,
    # c1 = 0.25 + 0.05 rho: 0.25 + 0.05 rho = 1.15 - 0.05 rho, rho = 9
    assert ku.box_scaling(fam) == pytest.approx(9.0, rel=1e-9)


# ----------------------------------------------------------------------------
# admissible T for every filter and gain, against the verdict itself
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("num, den, b", [
    ([1], [1, 2, 1], 2500.0),  # special multiplier: vertex polynomials polynomial in T
    ([1], [1, 3, 3, 1], 2500.0),  # not special: the 4 Kharitonov segments, segment engine in T
    ([1], [1, 1], (1000.0, 4000.0)),  # uncertain gain: the vertices swept over r, segments in T
])
def test_admissible_T_of_other_filters_and_gains_agrees_with_the_verdict(num, den, b):
    import dataclasses

    soft = ku.load_spec(Path(__file__).resolve().parents[1] / "examples" / "soft-servo.toml").design
    d = dataclasses.replace(soft, plant=dataclasses.replace(soft.plant, b=b), filter_num=tuple(num),
                            filter_den=tuple(den), b_nominal=2500.0, T=None)
    r = ku.admissible_T(d)
    assert r.T_max is not None and 0 < r.T_max < 1
    for T in np.geomspace(1e-3, 1.0, 25):
        if abs(T / r.T_max - 1) > 1e-6:
            assert check(d.with_T(float(T))).robustly_stable == r.contains(T), T


def test_segment_counterexample_is_strictly_unstable_when_isolating_intervals_touch():
    # found by review: the stable pieces' isolating intervals touched, and the rounded boundary root was
    # returned (exactly Hurwitz) although members around l = 0.95 are unstable
    p0 = [18.056, 35.586, 26.044, 8.382, 1.0]
    p1 = [0.011, 0.037, 1.132, 0.503, 1.0]
    v = check(AffinePolynomial(p0, {"q": ((0, 1), [b - a for a, b in zip(p0, p1)])}))
    assert not v.robustly_stable
    assert not hurwitz_exact(list(v.counterexample_coefficients))
    assert _unstable(v.counterexample_coefficients)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_discrete_polytope_with_more_than_twelve_parameters_is_checked():
    params = {f"q{i}": ((0, 0.001), [1.0 if j == i % 4 else 0.0 for j in range(5)]) for i in range(13)}
    fam = AffinePolynomial([0.01, 0, 0, 0.1, 1], params, domain="discrete")
    assert check(fam).robustly_stable  # 13 parameters, 53 248 edges (the limit is 16, as in continuous time)
