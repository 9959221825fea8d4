"""Models in named parameters, against independent methods.

* the UDE characteristic polynomial of a plant ``den(s, q) y = num u + d`` against the canonical
  ``UDEDesign`` formula (exact, any filter, any gain);
* the paper's servo written in ``J, bs, ks`` against the equivalent coefficient spec (``J`` fixed:
  ``b = 1/J``, ``f = (ks/J, bs/J)``): the same verdicts, test polynomials and admissible ``T``;
* random affine (box and shared-parameter) and multilinear families against a dense parameter grid
  plus a local search for the worst member (numpy eigenvalues, nothing of the package);
* a multilinear family whose vertices all pass but which is not robustly stable;
* a fixed controller around a plant in named parameters against the interval-plant loop it equals.
"""

from __future__ import annotations

import itertools
from fractions import Fraction as Fr

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import SpecError
from kharitonov_ude.families._parametric_family import ParametricFamily, classify_family
from kharitonov_ude.families._parametric import ParametricPolynomial as PP
from kharitonov_ude.spec._expr import parse_polynomial
from kharitonov_ude.stability._routh import hurwitz_exact

SERVO = ku.ReferenceModel([25.0, 10.0], 25.0)
FILTERS = [((1.0,), (1.0, 1.0)), ((1.0,), (1.0, 2.0, 1.0)), ((1.0, 3.0), (1.0, 3.0, 3.0, 1.0))]


def max_real(rows) -> np.ndarray:
    """Largest real part of the roots of each row (lowest power first): numpy companion eigenvalues."""
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    m = rows.shape[1] - 1
    comp = np.zeros((len(rows), m, m))
    comp[:, 1:, :-1] = np.eye(m - 1)
    comp[:, :, -1] = -rows[:, :-1] / rows[:, -1:]
    return np.linalg.eigvals(comp).real.max(axis=1)


def grid_worst(p: PP, lo, hi, n: int = 9) -> float:
    """The largest real part over an n^d grid, refined by a pattern search from the three worst points."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    Q = np.array(list(itertools.product(*[np.linspace(a, b, n) for a, b in zip(lo, hi)])))
    values = max_real(p.evaluate_batch(Q))
    best = float(values.max())
    for start in np.argsort(values)[-3:]:
        q, v, step = Q[start].copy(), values[start], (hi - lo) / n
        while step.max() > 1e-5 * max(1.0, float((hi - lo).max())):
            moves = np.array([np.clip(q + sg * step * e, lo, hi) for e in np.eye(len(q)) for sg in (-1, 1)])
            mv = max_real(p.evaluate_batch(moves))
            k = int(np.argmax(mv))
            if mv[k] > v:
                q, v = moves[k], mv[k]
            else:
                step = step / 2
        best = max(best, float(v))
    return best


# ----------------------------------------------------------------------------
# the UDE formula against the canonical design
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("filt", FILTERS, ids=["1/(1+x)", "1/(1+x)^2", "(1+3x)/(1+x)^3"])
@pytest.mark.parametrize("b, b0", [(1.0, 1.0), (2500.0, 2500.0), (2.0, 3.0)])
def test_pc_is_the_canonical_formula(filt, b, b0):
    # den = Pa + f monic and num = b: the canonical plant P y = b u + d, so Pc must be UDEDesign's.
    a, k, T = (3.0, -1.0), (2.0, 0.5), 0.02
    lo, hi = (-1.0, -2.0), (4.0, 5.0)
    canonical = ku.UDEDesign(ku.IntervalPlant(a, lo, hi, b), SERVO, k, T, *filt, b_nominal=b0)
    physical = ku.ParametricUDEDesign("s^2 + (-1 + f2) s + (3 + f1)", {"f1": (lo[0], hi[0]), "f2": (lo[1], hi[1])},
                                      SERVO, num=b, k=k, T=T, filter_num=filt[0], filter_den=filt[1],
                                      a=a, b_nominal=b0)
    pc = physical.characteristic()
    A, B, C = canonical.pc_parts()
    r = Fr(b0) / Fr(b)
    for f in [(0.0, 0.0), (4.0, -2.0), (-1.0, 5.0), (1.5, 0.25)]:
        expected = [x + (r - 1) * y + r * (Fr(f[0]) * c0 + Fr(f[1]) * c1) for x, y, c0, c1 in zip(A, B, *C)]
        got = list(pc.evaluate(list(f)))
        assert got + [Fr(0)] * (len(expected) - len(got)) == expected
    # the same family model: the same verdict and, for the vertex/segment test set, the same polynomials
    fc, fp = canonical.family(), physical.family()
    assert fc.method == fp.method
    assert sorted(t.start for t in fc.tests) == sorted(t.start for t in fp.tests)
    assert ku.check(canonical).robustly_stable == ku.check(physical).robustly_stable


def test_default_controller_model_is_the_midpoint_plant():
    d = ku.ParametricUDEDesign("J*s^2 + bs*s + ks", {"J": (3e-4, 5e-4), "bs": (0, 0.01), "ks": (0.1, 0.3)},
                               SERVO, T=0.005)
    # J_mid = 4e-4, bs_mid = 0.005, ks_mid = 0.2: Pa = s^2 + (0.005/4e-4) s + 0.2/4e-4, b0 = 1/J_mid
    assert d.b_nominal == pytest.approx(2500.0, rel=1e-15)
    assert d.a == pytest.approx((500.0, 12.5), rel=1e-15)
    # a gain in the parameters: b0 = num(q_mid) / lead(q_mid)
    d2 = ku.ParametricUDEDesign("2*s + c", {"g": (1, 3), "c": (0, 1)}, ku.ReferenceModel([1.0]), num="g", T=0.1)
    assert (d2.b_nominal, d2.a) == (1.0, (0.25,))


def test_plant_of_higher_degree_needs_the_controllers_model():
    with pytest.raises(SpecError, match="controller.b_nominal"):
        ku.ParametricUDEDesign("(J s^2 + s)(0.01 s + 1)", {"J": (1, 2)}, SERVO, T=0.01)
    d = ku.ParametricUDEDesign("(J s^2 + s)(0.01 s + 1)", {"J": (1, 2)}, SERVO, T=0.01, a=[0, 0], b_nominal=0.7)
    assert d.characteristic().degree == 4
    assert d.family().method == "edges"  # J multiplies s^3 and s^2: a polytope, not an interval polynomial


# ----------------------------------------------------------------------------
# the paper's servo in J, bs, ks against the coefficient spec
# ----------------------------------------------------------------------------


def _servo_pair(f_lower, f_upper, T):
    J = 4e-4
    canonical = ku.UDEDesign(ku.IntervalPlant((0.0, 0.0), f_lower, f_upper, 1 / J), SERVO, (0.0, 0.0), T)
    physical = ku.ParametricUDEDesign(
        "4e-4*s^2 + bs*s + ks", {"bs": (f_lower[1] * J, f_upper[1] * J), "ks": (f_lower[0] * J, f_upper[0] * J)},
        SERVO, T=T, a=[0.0, 0.0], b_nominal=1 / J)
    return canonical, physical


@pytest.mark.parametrize("box", [((0.0, 0.0), (425.0, 25.0)), ((-100.0, -15.0), (425.0, 25.0))])
@pytest.mark.parametrize("T", [0.005, 0.05, 0.0845, 0.0846, 0.1, 0.5])
def test_physical_servo_equals_the_coefficient_spec(box, T):
    canonical, physical = _servo_pair(*box, T)
    vc, vp = ku.check(canonical), ku.check(physical)
    assert vc.robustly_stable == vp.robustly_stable
    assert vc.method == vp.method == "vertices" and vp.dependence == "box"
    for a, b in zip(vc.vertices, vp.vertices):
        assert a.name == b.name and a.hurwitz == b.hurwitz
        assert np.allclose(a.coefficients, b.coefficients, rtol=1e-12, atol=0)
    if not vp.robustly_stable:  # the counterexample is the same plant, in its own parameters
        q = vp.counterexample_member["parameters"]
        assert np.allclose(vc.counterexample, (q["ks"] / 4e-4, q["bs"] / 4e-4), rtol=1e-12)


def test_physical_servo_admissible_T_and_monte_carlo_equal_the_coefficient_spec():
    canonical, physical = _servo_pair((-100.0, -15.0), (425.0, 25.0), 0.1)
    tc, tp = ku.admissible_T(canonical), ku.admissible_T(physical)
    assert tp.T_max == pytest.approx(tc.T_max, rel=1e-12)  # (3 - sqrt 3)/15 for the coefficient spec
    assert tc.T_max == pytest.approx((3 - 3**0.5) / 15, rel=1e-12) and tp.limiting == tc.limiting == ("P11",)
    mc, mp = ku.monte_carlo(canonical, 4000, seed=3), ku.monte_carlo(physical, 4000, seed=3)
    assert mc.unstable == mp.unstable > 0
    assert ku.margins(physical.with_T(0.05)).decay_rate == pytest.approx(ku.margins(canonical.with_T(0.05)).decay_rate,
                                                                         rel=1e-6)


def test_the_coefficient_box_is_conservative():
    # J known to 10 %: the physical family admits more T than the box of (f, b) that encloses it.
    soft = ku.ParametricUDEDesign("J*s^2 + bs*s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (-0.006, 0.01),
                                  "ks": (-0.04, 0.17)}, SERVO, T=0.05, a=[0, 0], b_nominal=2500)
    box = soft.coefficient_box()
    assert not soft.coefficient_box_is_exact and box.plant.b_uncertain
    t_phys, t_box = ku.admissible_T(soft).T_max, ku.admissible_T(box).T_max
    assert t_box < t_phys < (3 - 3**0.5) / 15
    # both ends are checked by the exact verdict on either side, and by sampling (corners included)
    for design, t in ((soft, t_phys), (box, t_box)):
        assert ku.check(design.with_T(t * (1 - 1e-6))).robustly_stable
        assert not ku.check(design.with_T(t * (1 + 1e-6))).robustly_stable
    # every member of the physical family is a member of the box: its members' (f, b) lie inside
    Q = ku.sample_members(soft, 500, seed=2)
    J, bs, ks = Q.T
    f1, f2, b = ks / J, bs / J, 1 / J
    lo, hi = box.plant.f_lower, box.plant.f_upper
    blo, bhi = box.plant.b_interval
    eps = 1e-9
    assert np.all((f1 >= lo[0] - eps) & (f1 <= hi[0] + eps) & (f2 >= lo[1] - eps) & (f2 <= hi[1] + eps))
    assert np.all((b >= blo * (1 - eps)) & (b <= bhi * (1 + eps)))


# ----------------------------------------------------------------------------
# random families against a dense grid with local search
# ----------------------------------------------------------------------------


@st.composite
def hurwitz_roots(draw, m):
    """A monic Hurwitz polynomial of degree m from random stable roots (lowest power first)."""
    out = np.array([1.0])
    k = 0
    while k < m:
        if m - k >= 2 and draw(st.booleans()):
            re = draw(st.floats(0.2, 3.0))
            im = draw(st.floats(0.1, 3.0))
            out = np.polynomial.polynomial.polymul(out, [re * re + im * im, 2 * re, 1.0])
            k += 2
        else:
            out = np.polynomial.polynomial.polymul(out, [draw(st.floats(0.2, 3.0)), 1.0])
            k += 1
    return [round(float(c), 3) for c in out]


@st.composite
def affine_families(draw):
    """p0 + sum_j q_j p_j, q in [0, 1]^d, with a Hurwitz p0 and perturbations in the lower
    coefficients: each parameter in one coefficient (box) or in several (affine)."""
    m = draw(st.sampled_from([3, 4]))
    p0 = draw(hurwitz_roots(m))
    d = draw(st.integers(2, 3))
    names = tuple(f"q{j}" for j in range(d))
    syms = PP.symbols(names)
    p = PP.from_coefficients(p0, names)
    shared = draw(st.booleans())
    scale = draw(st.sampled_from([0.3, 1.0, 3.0]))
    s = syms[0]
    for j in range(d):
        powers = draw(st.lists(st.integers(0, m - 1), min_size=2 if shared else 1, max_size=2 if shared else 1,
                               unique=True))
        for k in powers:
            w = draw(st.floats(-1.0, 1.0).filter(lambda x: abs(x) > 0.05)) * scale * max(1.0, p0[k])
            p = p + round(w, 3) * syms[j + 1] * s**k
    return p, names


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(affine_families())
def test_affine_families_against_a_dense_grid(family):
    p, names = family
    model = ku.UncertainPolynomial(p, {n: (0.0, 1.0) for n in names})
    v = ku.check(model)
    assert v.method in ("vertices", "edges")
    assert (v.dependence == "box") == (v.method == "vertices")
    worst = grid_worst(p, [0.0] * len(names), [1.0] * len(names))
    if v.robustly_stable:
        assert worst < 1e-9
    else:
        q = v.counterexample_member["parameters"]
        assert all(0 <= q[n] <= 1 for n in names)
        assert max_real(p.evaluate_batch([[q[n] for n in names]]))[0] > -1e-7
    if worst > 1e-6:
        assert not v.robustly_stable


@st.composite
def lightly_damped(draw, m):
    """A Hurwitz polynomial of degree m with lightly damped root pairs (re 1/8..3/4, im up to 4)."""
    out = [Fr(draw(st.integers(1, 3)))]
    k = 0
    while k < m:
        if m - k >= 2 and draw(st.booleans()):
            re, im = Fr(draw(st.integers(1, 6)), 8), Fr(draw(st.integers(0, 16)), 4)
            factor = [re * re + im * im, 2 * re, Fr(1)]
        else:
            factor = [Fr(draw(st.integers(1, 8)), 4), Fr(1)]
        k += len(factor) - 1
        out = [sum(out[i] * factor[j - i] for i in range(len(out)) if 0 <= j - i < len(factor))
               for j in range(len(out) + len(factor) - 1)]
    return out


@st.composite
def multilinear_models(draw):
    """Bilinear interpolation of four Hurwitz polynomials over (a, b), times an uncertain first-order
    factor (s + c) half the time: every vertex of (a, b) passes, the inside may not."""
    with_c = draw(st.booleans())
    names = ("a", "b", "c") if with_c else ("a", "b")
    s, a, b, *rest = PP.symbols(names)
    m = draw(st.sampled_from([3, 4]))
    V = [PP.from_coefficients(draw(lightly_damped(m)), names) for _ in range(4)]
    p = V[0] * (1 - a) * (1 - b) + V[1] * a * (1 - b) + V[2] * (1 - a) * b + V[3] * a * b
    box = {"a": (0.0, 1.0), "b": (0.0, 1.0)}
    if with_c:
        p = p * (s + rest[0])
        lo = draw(st.integers(1, 8)) / 4
        box["c"] = (lo, lo + draw(st.integers(1, 8)) / 4)
    assume(all(p.parameter_degrees()))
    return p, box


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(multilinear_models())
def test_multilinear_families_against_a_dense_grid(model_box):
    p, box = model_box
    model = ku.UncertainPolynomial(p, box)
    v = ku.check(model, budget=400)
    assert v.method == "mapping" and v.dependence == "multilinear"
    lo, hi = zip(*[box[n] for n in p.names])
    worst = grid_worst(p, lo, hi)
    if v.robustly_stable:
        assert worst < 1e-9
    elif v.robustly_stable is False:
        q = [Fr(x) for x in v.counterexample_member["parameters_exact"].values()]
        assert all(Fr(a) <= x <= Fr(b) for x, a, b in zip(q, lo, hi))
        assert not hurwitz_exact(list(p.evaluate(q)))
    if worst > 1e-6:
        assert v.robustly_stable is not True


def test_multilinear_family_whose_vertices_pass_is_caught():
    # The note's example (ii) (families-math.md 4): a_k = C_k0 + C_k1 q1 + C_k2 q2 + C_k3 q1 q2, a4 = 1.
    C = [[4.2, -1.9, -0.2, -1.4], [3, 2.1, 2.1, -1.6], [5.8, -1.4, 1, -0.1], [3.2, 4.6, 2.5, -1.2]]
    text = " + ".join(f"({c[0]} + {c[1]} q1 + {c[2]} q2 + {c[3]} q1 q2) s^{k}" for k, c in enumerate(C)) + " + s^4"
    model = ku.UncertainPolynomial(text, {"q1": (0, 1), "q2": (0, 1)})
    corners = [model.polynomial.evaluate(list(v)) for v in itertools.product((0, 1), repeat=2)]
    assert all(hurwitz_exact(list(c)) for c in corners)  # every vertex passes
    v = ku.check(model)
    assert v.robustly_stable is False and v.method == "mapping"
    assert v.counterexample_member["parameters"] == {"q1": 0.5, "q2": 0.0}
    assert max_real([v.counterexample_coefficients])[0] > 0  # numpy: roots 0.0028 +- 0.86j


def test_multilinear_ude_against_a_grid():
    d = ku.ParametricUDEDesign("(J*s^2 + bs*s + ks)*(tau*s + 1)",
                               {"J": (3.6e-4, 4.4e-4), "bs": (-0.006, 0.01), "ks": (-0.04, 0.17), "tau": (0.001, 0.02)},
                               SERVO, T=0.05, a=[0, 0], b_nominal=2500)
    for T, stable in ((0.05, True), (0.0674, True), (0.0676, False)):
        v = ku.check(d.with_T(T))
        assert v.robustly_stable is stable
        fam = d.with_T(T).family()
        assert isinstance(fam, ParametricFamily)
        worst = grid_worst(fam.characteristic, fam.lower, fam.upper, n=5)
        assert (worst < 0) is stable


# ----------------------------------------------------------------------------
# a fixed controller around a plant in named parameters
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("nc, dc, special", [([2, 1], [0, 1], True), ([3, 0.6, 3], [1.5, 1.1, 2.2], False)])
def test_loop_equals_the_interval_plant_loop(nc, dc, special):
    # Np = n0 + n1 s, Dp = d0 + d1 s + d2 s^2 + s^3 with each coefficient a parameter of its own.
    nl, nu = [0.5, 1.5], [2.0, 2.3]
    dl, du = [0.3, 1.0, 1.4, 1.0], [0.9, 2.1, 1.5, 1.0]
    ranges = {"n0": (nl[0], nu[0]), "n1": (nl[1], nu[1]), "d0": (dl[0], du[0]), "d1": (dl[1], du[1]),
              "d2": (dl[2], du[2])}
    loop = ku.ParametricPlantLoop(nc, dc, "n0 + n1 s", "d0 + d1 s + d2 s^2 + s^3", ranges)
    ref = ku.IntervalPlantLoop(nc, dc, nl, nu, dl, du)
    vl, vr = ku.check(loop), ku.check(ref)
    assert vl.robustly_stable == vr.robustly_stable
    assert vl.method == vr.method == ("vertices" if special else "segments")
    assert sorted(v.coefficients for v in vl.vertices) == sorted(v.coefficients for v in vr.vertices)
    assert len(vl.segments) == len(vr.segments)


def test_shared_parameter_makes_a_polytope():
    # K in the numerator and in the denominator: not two independent interval polynomials.
    loop = ku.ParametricPlantLoop([1, 1], [0, 1], "K", "s^2 + K s + 1", {"K": (0.5, 2)})
    assert ku.check(loop).method == "edges" and ku.check(loop).dependence == "affine"


# ----------------------------------------------------------------------------
# classification details, from_sympy, bad input
# ----------------------------------------------------------------------------


def test_fixed_parameters_do_not_count():
    p = parse_polynomial("J s^2 + J k s + 1", ("J", "k"))
    fam = classify_family(p, ("J", "k"), (2.0, 0.5), (2.0, 1.5))  # J fixed: box in k
    assert fam.method == "vertices" and fam.polynomial((2.0, 1.0)) == (1, 2, 2)
    assert isinstance(classify_family(p, ("J", "k"), (1.0, 0.5), (2.0, 1.5)), ParametricFamily)


def test_from_sympy_models():
    sp = pytest.importorskip("sympy")
    s, J, bs, ks, tau = sp.symbols("s J bs ks tau")
    ranges = {J: (3.6e-4, 4.4e-4), bs: (0, 0.01), ks: (0, 0.17), tau: (1e-3, 2e-2)}
    d = ku.ParametricUDEDesign.from_sympy((J * s**2 + bs * s + ks) * (tau * s + 1), s, ranges, SERVO, T=0.05,
                                          a=[0, 0], b_nominal=2500)
    text = ku.ParametricUDEDesign("(J*s^2 + bs*s + ks)*(tau*s + 1)", {k.name: v for k, v in ranges.items()}, SERVO,
                                  T=0.05, a=[0, 0], b_nominal=2500)
    assert d.characteristic() == text.characteristic()
    with pytest.raises(SpecError, match="plant.den"):
        ku.ParametricUDEDesign.from_sympy(J * s**2 + 1 / J, s, {J: (1, 2)}, SERVO, T=0.1)
    with pytest.raises(SpecError, match="from_sympy"):
        ku.ParametricUDEDesign(J * s**2 + 1, {"J": (1, 2)}, SERVO, T=0.1)


@pytest.mark.parametrize(
    "den, ranges, match",
    [
        ("J*s^2 + c*s", {"J": (1, 2)}, r"plant.den: unknown name 'c'"),
        ("J*s^2 + s", {"J": (1, 2), "tau": (0, 1)}, r"parameters.tau: declared but used in no polynomial"),
        ("J*s^2 + s", {"J": (2, 1)}, r"parameters.J: reversed range"),
        ("J*s^2 + s", {"J": (-1, 1)}, r"plant.den: the leading coefficient \(of s\^2\) J ranges over \[-1, 1\]"),
        ("J*s + 1", {"J": (1, 2)}, r"plant.den: degree 1 in s is below the controller order n = 2"),
        ("J*s^2 + s/J", {"J": (1, 2)}, r"plant.den: division by an expression"),
        ("J^2*s^2 + s", {"J": (1, 2)}, r"plant.den: the leading coefficient .* must be affine or multilinear"),
    ],
)
def test_bad_models(den, ranges, match):
    with pytest.raises(SpecError, match=match):
        ku.ParametricUDEDesign(den, ranges, SERVO, T=0.01)


def test_bad_gains():
    with pytest.raises(SpecError, match="plant.num: the UDE needs a plant without zeros"):
        ku.ParametricUDEDesign("s^2 + 1", {}, SERVO, num="s + 1", T=0.01)
    with pytest.raises(SpecError, match="plant.num: the input gain num g ranges over"):
        ku.ParametricUDEDesign("s^2 + s + 1", {"g": (-1, 1)}, SERVO, num="g", T=0.01)
    with pytest.raises(SpecError, match="controller.b_nominal: expected a non-zero gain of the same sign"):
        ku.ParametricUDEDesign("s^2 + s + c", {"c": (0, 1)}, SERVO, T=0.01, b_nominal=-1)
    with pytest.raises(SpecError, match=r"controller.a: expected the monic known part"):
        ku.ParametricUDEDesign("s^2 + s + c", {"c": (0, 1)}, SERVO, T=0.01, a="2 s^2")


def test_t_range_of_multilinear_families_is_a_pair_of_bounds_and_margins_bisect():
    d = ku.ParametricUDEDesign("(s^2 + b*s + 1)*(tau*s + 1)", {"b": (1, 2), "tau": (0.01, 0.02)}, SERVO, T=0.01,
                               a=[1, 1.5], b_nominal=1)
    with pytest.raises(SpecError, match="admissible T needs a family affine"):
        d.element_polynomials_in_T()  # no finite test set: admissible_T bounds T_max instead
    assert isinstance(ku.admissible_T(d), ku.AdmissibleTBounds)
    with pytest.raises(SpecError, match="^exact: "):
        ku.admissible_T(d, exact=True)
    assert ku.monte_carlo(d, 500).samples == 504  # sampling works for every class
    assert ku.sample_roots(d, 10).shape == (10, 4)
    m = ku.margins(d)
    fam = d.family()
    worst = grid_worst(fam.characteristic, fam.lower, fam.upper, n=9)
    # certified on the safe side, and within the bisection's resolution of the grid's slowest member
    assert m.decay_rate <= -worst + 1e-9
    assert m.decay_rate >= -worst - 1e-5 * abs(worst)
    assert m.decay_limit_kind == "member" and m.T == 0.01
    # the damping ratio: a certified lower bound (branch and bound), below the grid's least damped member
    roots = [np.roots(fam.polynomial(q)[::-1]) for q in itertools.product(*(np.linspace(lo, hi, 9)
             for lo, hi in zip(fam.lower, fam.upper)))]
    sampled = min(float(np.min(-r.real / np.abs(r))) for r in roots)
    assert m.damping_ratio <= sampled + 1e-12 and m.damping_ratio >= sampled * (1 - 2e-3)


def test_mapping_box_scaling_by_hand():
    # (s + a)(s + b)(s + 1) with a in [1, 2], b in [3, 4]: the box about (1.5, 3.5) scaled by rho reaches a = 0
    # (a root at s = 0) at rho = 3.
    m = ku.margins(ku.UncertainPolynomial("(s + a)(s + b)(s + 1)", {"a": (1, 2), "b": (3, 4)}))
    assert m.box_scaling == pytest.approx(3.0, rel=2e-6) and m.box_scaling <= 3.0
    assert m.decay_rate == pytest.approx(1.0, rel=2e-6) and m.decay_rate <= 1.0


# ----------------------------------------------------------------------------
# dask: the same verdicts
# ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    from kharitonov_ude import _parallel

    cluster = distributed.LocalCluster(**_parallel.local_cluster_options(processes=False))
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.slow
def test_dask_gives_the_same_verdicts(client):
    # an edge sweep (8 parameters sharing coefficients: 1024 edges) and a mapping subdivision
    names = tuple(f"q{j}" for j in range(8))
    text = "s^4 + 3 s^3 + 5 s^2 + 4 s + 2 + " + " + ".join(f"0.05 {n} (s^{j % 4} + s^{(j + 1) % 4})"
                                                           for j, n in enumerate(names))
    edges = ku.UncertainPolynomial(text, {n: (0.0, 1.0) for n in names})
    C = [[4.2, -1.9, -0.2, -1.4], [3, 2.1, 2.1, -1.6], [5.8, -1.4, 1, -0.1], [3.2, 4.6, 2.5, -1.2]]
    mapping = ku.UncertainPolynomial(
        " + ".join(f"({c[0]} + {c[1]} q1 + {c[2]} q2 + {c[3]} q1 q2) s^{k}" for k, c in enumerate(C)) + " + s^4",
        {"q1": (0, 1), "q2": (0, 1)})
    for model in (edges, mapping):
        here, there = ku.check(model), ku.check(model, dask=client)
        assert here.to_dict() == there.to_dict()
    assert ku.check(edges).method == "edges" and len(ku.check(edges).segments) == 1024
