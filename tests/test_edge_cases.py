"""Numerical edge cases: the boundary of stability, extreme scales, degree 20.

Every verdict here is compared with the exact root counts on the rationals the floats
represent (``root_counts_exact``), and where the construction fixes the answer (integer
or dyadic coefficients, the Routh/Wall continued fraction) with that answer as well.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from kharitonov_ude import (
    IntervalPlant,
    IntervalPolynomial,
    ReferenceModel,
    UDEDesign,
    check_design,
    check_interval_polynomial,
    example,
    is_hurwitz,
    is_hurwitz_batch,
    root_counts_exact,
    routh_array,
)
from kharitonov_ude.stability._routh import hurwitz_float_verdicts

P = np.polynomial.polynomial


def exact_hurwitz(coeffs) -> bool:
    lhp, _, _ = root_counts_exact(list(coeffs))
    return lhp == len(coeffs) - 1


def poly(*factors) -> list[Fraction]:
    """Exact product of factors given lowest power first."""
    out = [Fraction(1)]
    for f in factors:
        f = [Fraction(c) for c in f]
        prod = [Fraction(0)] * (len(out) + len(f) - 1)
        for i, a in enumerate(out):
            for j, b in enumerate(f):
                prod[i + j] += a * b
        out = prod
    return out


def as_exact_floats(coeffs) -> np.ndarray:
    """The coefficients as floats, asserting that no rounding happened."""
    floats = np.array([float(c) for c in coeffs])
    assert [Fraction(x) for x in floats.tolist()] == list(coeffs), "construction is not exact in binary64"
    return floats


def wall_polynomial(c) -> list[Fraction]:
    """The polynomial whose Routh continued fraction has the quotients ``c``.

    ``P_(m+1) = 0, P_m = 1, P_(k-1) = c_k s P_k + P_(k+1)``, ``p = P_0 + P_1`` (lowest power
    first).  ``p`` is Hurwitz iff every ``c_k > 0`` (H. S. Wall, "Polynomials whose zeros have
    negative real parts", Amer. Math. Monthly 52 (1945) 308-322): the Routh first column
    is made of the ``c_k``'s partial products, so a tiny ``c_k`` is a tiny Routh entry.
    """
    m = len(c)
    nxt, cur = [Fraction(0)], [Fraction(1)]
    for k in range(m, 0, -1):
        shifted = [Fraction(0)] + [Fraction(c[k - 1]) * x for x in cur]
        prev = [a + b for a, b in zip(shifted, nxt + [Fraction(0)] * (len(shifted) - len(nxt)))]
        nxt, cur = cur, prev
    p0, p1 = cur, nxt
    return [a + b for a, b in zip(p0, p1 + [Fraction(0)] * (len(p0) - len(p1)))]


def assert_float_matches_exact(rows):
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    exact = np.array([exact_hurwitz(r) for r in rows.tolist()])
    verdict, confident = hurwitz_float_verdicts(rows)
    assert (verdict[confident] == exact[confident]).all(), "a confident float verdict is wrong"
    assert (is_hurwitz_batch(rows) == exact).all()
    return exact


# ----------------------------------------------------------------------------
# roots exactly on the imaginary axis
# ----------------------------------------------------------------------------

ON_AXIS = [
    (poly([1, 1], [1, 0, 1]), (1, 2, 0)),  # (s + 1)(s^2 + 1)
    (poly([0, 1], [1, 1]), (1, 1, 0)),  # s (s + 1): a root at the origin
    (poly([1, 0, 1], [1, 0, 1], [2, 1]), (1, 4, 0)),  # (s^2 + 1)^2 (s + 2): a double pair
    (poly([2, 0, 1], *[[1, 1]] * 18), (18, 2, 0)),  # (s^2 + 2)(s + 1)^18: irrational roots, degree 20
    (poly([1, 0, 1], [1, 0, 1], *[[1, 1]] * 16), (16, 4, 0)),  # degree 20, repeated on the axis
    (poly([1, 0, 1], [4, 0, 1], [9, 0, 1], *[[3, 1]] * 14), (14, 6, 0)),  # three pairs, degree 20
    (poly([1, 0, 1], [-1, 1], *[[1, 1]] * 17), (17, 2, 1)),
]


@pytest.mark.parametrize("coeffs, counts", ON_AXIS, ids=[f"deg{len(c) - 1}-{k}" for c, k in ON_AXIS])
def test_roots_on_the_imaginary_axis_are_not_hurwitz(coeffs, counts):
    floats = as_exact_floats(coeffs)
    assert root_counts_exact(coeffs) == counts
    assert root_counts_exact(floats.tolist()) == counts
    assert not is_hurwitz(floats) and not is_hurwitz(coeffs)
    assert not is_hurwitz_batch(floats[None, :])[0]
    assert not routh_array(coeffs).hurwitz
    assert_float_matches_exact([floats, floats * 1e150, floats * 1e-150])


def test_kharitonov_vertex_on_the_boundary():
    # s^3 + [1,2] s^2 + [1,2] s + [0.5,1]: the worst vertex K4 = u0 + l1 s + l2 s^2 + s^3
    # = 1 + s + s^2 + s^3 = (s + 1)(s^2 + 1) has roots +-j: not robustly stable.
    family = IntervalPolynomial([0.5, 1, 1, 1], [1, 2, 2, 1])
    verdict = check_interval_polynomial(family)
    assert not verdict.robustly_stable
    k4 = {v.name: v for v in verdict.vertices}["K4"]
    assert k4.coefficients == (1.0, 1.0, 1.0, 1.0) and not k4.hurwitz
    assert root_counts_exact(k4.coefficients) == (1, 2, 0)
    assert [v.name for v in verdict.vertices if not v.hurwitz] == ["K4"]
    # Shrinking the box by 1e-12 at s^0 makes it robustly stable (K4's Routh entry becomes +1e-12).
    assert check_interval_polynomial(IntervalPolynomial([0.5, 1, 1, 1], [1 - 1e-12, 2, 2, 1])).robustly_stable
    assert not check_interval_polynomial(IntervalPolynomial([0.5, 1, 1, 1], [1 + 1e-12, 2, 2, 1])).robustly_stable
    # The same family with the boundary vertex scaled by 1e150 and 1e-150.
    for scale in (1e150, 1e-150):
        scaled = IntervalPolynomial([0.5 * scale, scale, scale, scale], [scale, 2 * scale, 2 * scale, scale])
        assert not check_interval_polynomial(scaled).robustly_stable


@pytest.mark.parametrize("T, stable", [(1.0, False), (1 - 1e-12, True), (1 + 1e-12, False), (0.5, True), (2.0, False)])
def test_first_order_example_at_its_exact_bound(T, stable):
    # The first-order example: Pc = T s^2 + (1 + T (1 + f1)) s + 1, f1 in [-2, -0.5]; robustly
    # stable exactly for T < 1 (at T = 1 the vertex f1 = -2 has roots +-j).
    design = example("first-order").with_T(T)
    verdict = check_design(design)
    assert verdict.robustly_stable is stable
    assert verdict.robustly_stable == all(exact_hurwitz(p) for p in design.vertex_polynomials().values())
    if T == 1.0:
        assert root_counts_exact(design.pc((-2.0,))) == (0, 2, 0)


# ----------------------------------------------------------------------------
# margins of 1e-12 either side
# ----------------------------------------------------------------------------

EPS = 2.0**-40  # 9.1e-13, dyadic: the products below are exact in binary64


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("eps", [EPS, 1e-12])
def test_routh_entries_of_plus_minus_1e_12(sign, eps):
    # Cubic s^3 + s^2 + s + a0: the Routh entry is 1 - a0 (exact comparison of floats).
    a0 = 1 - sign * eps
    assert_float_matches_exact([[a0, 1, 1, 1]])
    assert is_hurwitz([a0, 1.0, 1.0, 1.0]) is (sign > 0)
    # Quartic s^4 + s^3 + 3 s^2 + s + a0: Hurwitz iff a3 a2 a1 > a1^2 a4 + a3^2 a0, i.e. a0 < 2.
    a0 = 2 - sign * 2 * eps
    assert is_hurwitz([a0, 1.0, 3.0, 1.0, 1.0]) is (sign > 0)
    assert_float_matches_exact([[a0, 1, 3, 1, 1]])


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("tail", [8, 18])
def test_near_axis_quadratic_factor(sign, tail):
    # (s^2 + eps s + 1)(s + 1)^tail: Hurwitz iff eps > 0; exact in floats for these eps.
    eps = sign * (EPS if tail == 8 else 2.0**-30)
    coeffs = poly([1, eps, 1], *[[1, 1]] * tail)
    floats = as_exact_floats(coeffs)
    assert exact_hurwitz(coeffs) is (sign > 0)
    assert_float_matches_exact([floats])
    assert is_hurwitz(floats) is (sign > 0)


@pytest.mark.parametrize("m", [4, 9, 14, 20])
@pytest.mark.parametrize("position", [0, 1, "middle", "last"])
@pytest.mark.parametrize("sign", [1, -1])
def test_wall_polynomials_with_a_routh_quotient_of_1e_12(m, position, sign):
    k = {"middle": m // 2, "last": m - 1}.get(position, position)
    c = [Fraction(1)] * m
    c[k] = Fraction(sign * 1e-12)
    coeffs = wall_polynomial(c)
    assert exact_hurwitz(coeffs) is (sign > 0)  # Wall's theorem, checked exactly
    floats = np.array([float(x) for x in coeffs])
    exact = assert_float_matches_exact([floats])
    if [Fraction(x) for x in floats.tolist()] == coeffs:
        assert exact[0] is np.bool_(sign > 0)


def test_wall_construction_against_its_theorem():
    rng = np.random.default_rng(7)
    for _ in range(30):
        m = int(rng.integers(2, 12))
        c = [Fraction(int(x), 8) for x in rng.integers(1, 40, m)]
        assert exact_hurwitz(wall_polynomial(c))
        c[int(rng.integers(m))] *= -1
        assert not exact_hurwitz(wall_polynomial(c))


# ----------------------------------------------------------------------------
# float verdicts that used to disagree with the exact ones (regressions)
# ----------------------------------------------------------------------------

# Products of near-axis quadratics found by a random search against root_counts_exact: the
# old float test (a local cancellation check only) answered these confidently and wrongly.
REGRESSIONS = [
    (False, (12, 0, 2), [  # float said Hurwitz
        "0x1.c02c7133d06d0p+17", "0x1.bfbde5471d54bp+16", "0x1.da88fb179f32cp+20", "0x1.d147d88ff18edp+19",
        "0x1.2350acdb6f2b6p+21", "0x1.fd5d5aa66df6bp+19", "0x1.8659b513fa58bp+19", "0x1.d9d1c53852b1ep+17",
        "0x1.987d567cf88bap+16", "0x1.4deec4c2e9224p+14", "0x1.77b2eb194fc40p+12", "0x1.7cbc15ccb9734p+9",
        "0x1.200381d5222f3p+7", "0x1.0b1291ccf7506p+3", "0x1.0000000000000p+0"]),
    (False, (15, 0, 2), [  # float said Hurwitz
        "0x1.0a5d4614c8de6p+32", "0x1.939026cf969b8p+34", "0x1.50e0292a1b3e1p+34", "0x1.3d11e1e0ed060p+34",
        "0x1.3c0b1dfd44358p+33", "0x1.51ddca93e17d1p+32", "0x1.c55d1d94b3c1bp+30", "0x1.4bb76baef8214p+29",
        "0x1.3524fd99fe61ap+27", "0x1.4f9fbb4729b3ap+25", "0x1.b41ba77b47994p+22", "0x1.70aba21db5e7bp+20",
        "0x1.4304c0224f933p+17", "0x1.b862fe05a1570p+14", "0x1.d77cfece6a8dcp+10", "0x1.0aeb0cd208431p+8",
        "0x1.0a0337eacf9bap+3", "0x1.0000000000000p+0"]),
    (True, (12, 0, 0), [  # float said not Hurwitz; numpy's roots even put one at Re = +2.8e-14
        "0x1.e92a9f656374bp+27", "0x1.ab1156043d2b5p+25", "0x1.4cfd7f2783e8ep+26", "0x1.cd8d850748f7bp+23",
        "0x1.51c14d2763d20p+23", "0x1.54eeae99c44bfp+20", "0x1.3e6695a1e103bp+19", "0x1.9f794aac6e21ap+15",
        "0x1.1e2ea6c8c50cbp+14", "0x1.8f53258dfe6b9p+9", "0x1.c72a58df8c06ep+7", "0x1.012c93f0e89fep+2",
        "0x1.0000000000000p+0"]),
    (True, (18, 0, 0), [  # float said not Hurwitz
        "0x1.1f67eba5fb756p+30", "0x1.8db7d9960e464p+33", "0x1.8b6cf2f20195ep+35", "0x1.c2610f73695f4p+38",
        "0x1.47c448c986dd5p+38", "0x1.fc9371e55d8e1p+36", "0x1.0f0c184342ad2p+36", "0x1.9bcfb049a97f3p+33",
        "0x1.58a2c856313f2p+32", "0x1.357091015e9bcp+29", "0x1.b335331e783b2p+27", "0x1.eccba1a56b1b3p+23",
        "0x1.2df6f1f19f3d7p+22", "0x1.aed4d54e586a8p+17", "0x1.d5646222864fap+15", "0x1.86ea9d4ba955cp+10",
        "0x1.7f5c4c93e2ef7p+8", "0x1.1f61de03b85a0p+2", "0x1.0000000000000p+0"]),
]


@pytest.mark.parametrize("hurwitz, counts, hexes", REGRESSIONS, ids=[f"deg{len(h) - 1}" for _, _, h in REGRESSIONS])
def test_float_verdicts_that_used_to_be_wrong(hurwitz, counts, hexes):
    c = np.array([float.fromhex(h) for h in hexes])
    assert root_counts_exact(c.tolist()) == counts
    verdict, confident = hurwitz_float_verdicts(c)
    assert not (confident[0] and verdict[0] != hurwitz)
    assert is_hurwitz_batch(c[None, :])[0] == hurwitz
    assert is_hurwitz_batch(np.stack([c, c * 2.0**-600, c * 1e150]))[0] == hurwitz


def test_random_near_axis_products_never_get_a_wrong_confident_verdict():
    """The search that found the regressions, smaller: degree 12..20 near-axis products."""
    rng = np.random.default_rng(2024)
    rows = []
    for _ in range(120):
        c = np.array([1.0])
        while len(c) < 19:
            w = rng.uniform(0.1, 10)
            a = rng.choice([1, -1]) * 10 ** rng.uniform(-14, -6) if rng.random() < 0.3 else rng.uniform(0.01, 3)
            c = P.polymul(c, [w * w, a, 1.0])
        rows.append(P.polymul(c, [rng.uniform(0.1, 5), 1.0])[:21] if len(c) == 19 else c)
    rows = [r for r in rows if len(r) == 20]
    assert len(rows) > 50
    assert_float_matches_exact(rows)


def test_underflow_in_the_scaling_is_not_a_verdict():
    # s^2 + 5e-324 s + 1e300 is Hurwitz (all coefficients positive, degree 2); balancing the
    # scales pushes the middle coefficient below the float range.  The old code said "not Hurwitz".
    c = [1e300, 5e-324, 1.0]
    assert exact_hurwitz(c)
    assert is_hurwitz(c)
    assert_float_matches_exact([c, [1.0, 5e-324, 1e300], [1e-300, 5e-324, 1e300]])


# ----------------------------------------------------------------------------
# scales: 1e-150 and 1e150
# ----------------------------------------------------------------------------

SCALES = [1e-150, 1e150, 2.0**-498, 2.0**498, 1e-300, 1e300]


@pytest.mark.parametrize("sign", [1, -1])
def test_scaled_coefficients_keep_their_verdict(sign):
    base = [
        [1 - sign * 1e-12, 1.0, 1.0, 1.0],
        [2 - sign * 1e-12, 1.0, 3.0, 1.0, 1.0],
        [float(x) for x in wall_polynomial([1] * 5 + [sign * 1e-12] + [1] * 4)],
    ]
    for c in base:
        c = np.array(c)
        want = exact_hurwitz(c.tolist())
        assert want is (sign > 0)
        scaled = np.stack([c * s for s in SCALES])
        # Multiplying by 10^k rounds each coefficient by 1e-16 relative: far below the 1e-12 margin.
        assert (assert_float_matches_exact(scaled) == want).all()
        assert (is_hurwitz_batch(scaled) == want).all()


@pytest.mark.parametrize("k", [-50, -10, 10, 50])
def test_time_scaling_keeps_the_verdict(k):
    # p(s) -> p(10^k s): coefficient i times 10^(k i), roots divided by 10^k.
    for c in ([1 - 1e-12, 1.0, 1.0, 1.0], [1 + 1e-12, 1.0, 1.0, 1.0], [10.0, 14.0, 6.0, 1.0]):
        scaled = [ci * 10.0 ** (k * i) for i, ci in enumerate(c)]
        assert is_hurwitz(scaled) == exact_hurwitz(c)


@pytest.mark.parametrize("scale", [1e-150, 1e150])
def test_scaled_interval_families_and_designs(scale):
    fam = example("bck-6.1")
    scaled = IntervalPolynomial([x * scale for x in fam.lower], [x * scale for x in fam.upper])
    assert check_interval_polynomial(scaled).robustly_stable
    boundary = IntervalPolynomial([0.5 * scale, scale, scale, scale], [scale, 2 * scale, 2 * scale, scale])
    assert not check_interval_polynomial(boundary).robustly_stable  # K4 = scale (s + 1)(s^2 + 1)
    inside = IntervalPolynomial([0.5 * scale, scale, scale, scale], [(1 - 1e-12) * scale, 2 * scale, 2 * scale, scale])
    assert check_interval_polynomial(inside).robustly_stable
    # A UDE design with b scaled: b does not enter Pc, the verdict cannot move.
    servo = example("servo")
    plant = IntervalPlant(servo.plant.a, servo.plant.f_lower, servo.plant.f_upper, servo.plant.b * scale)
    assert check_design(UDEDesign(plant, servo.reference, servo.k, servo.T)).robustly_stable


# ----------------------------------------------------------------------------
# degree 20 close to instability
# ----------------------------------------------------------------------------


def _family(nominal: np.ndarray, delta: float) -> IntervalPolynomial:
    lo, hi = nominal * (1 - delta), nominal * (1 + delta)
    lo[-1] = hi[-1] = nominal[-1]
    return IntervalPolynomial(lo, hi)


def _exact_family_verdict(family: IntervalPolynomial) -> bool:
    return all(exact_hurwitz(k) for k in family.kharitonov().values())


def test_degree_20_interval_family_at_its_exact_threshold():
    # Nominal: (s + 1)^20 has all binomial coefficients exact; find by exact bisection the
    # relative box width delta* where it stops being robustly stable.
    nominal = as_exact_floats(poly(*[[1, 1]] * 20))
    lo, hi = 0.0, 0.5
    assert _exact_family_verdict(_family(nominal, lo)) and not _exact_family_verdict(_family(nominal, hi))
    for _ in range(44):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _exact_family_verdict(_family(nominal, mid)) else (lo, mid)
    assert 1e-4 < lo < 0.5
    for delta, want in [(lo, True), (hi, False), (lo * (1 - 1e-9), True), (hi * (1 + 1e-9), False)]:
        family = _family(nominal, delta)
        verdict = check_interval_polynomial(family)
        assert verdict.robustly_stable is want
        assert [v.hurwitz for v in verdict.vertices] == [exact_hurwitz(k) for k in family.kharitonov().values()]


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
def test_degree_20_ude_design_near_its_largest_T():
    # n = 19 (Pc of degree 20): Pm = (s + 1)^19, k = 0, f_i in [-0.9 am_i, 0]: stable as T -> 0
    # (Pc -> Pm), unstable for large T (Pc / T -> s Q, Q's box is not robustly stable).
    n = 19
    pm = poly(*[[1, 1]] * n)
    am = [float(x) for x in pm[:-1]]
    plant = IntervalPlant([0.0] * n, [-0.9 * x for x in am], [0.0] * n)
    design = UDEDesign(plant, ReferenceModel(am, am[0]))

    # The verdict is on Pc computed exactly from the float inputs (issue 11: one exact
    # representation, no float rounding of Pc before the exact test).
    def exact(T):
        return all(exact_hurwitz(list(t.start)) for t in design.family(T).tests)

    lo, hi = 1e-6, 10.0
    assert exact(lo) and not exact(hi)
    for _ in range(50):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if exact(mid) else (lo, mid)
    for T in (lo, hi, lo * (1 - 1e-12), hi * (1 + 1e-12), (lo + hi) / 2):
        verdict = check_design(design, T)
        assert verdict.robustly_stable == exact(T)
        assert [v.hurwitz for v in verdict.vertices] == [exact_hurwitz(list(t.start)) for t in design.family(T).tests]


def test_degree_20_random_families_agree_with_exact():
    rng = np.random.default_rng(11)
    for _ in range(25):
        roots = -10 ** rng.uniform(-2, 1, 10) + 1j * 10 ** rng.uniform(-1, 1, 10)
        nominal = np.real(P.polyfromroots(np.concatenate([roots, roots.conj()])))
        nominal = nominal / nominal[-1]
        family = _family(nominal, float(10 ** rng.uniform(-9, -3)))
        verdict = check_interval_polynomial(family)
        assert verdict.robustly_stable == _exact_family_verdict(family)
