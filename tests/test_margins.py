"""Robustness margins: decay rate (edge theorem + Bialas) and box scaling (issue 3)."""

from __future__ import annotations

import itertools
import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kharitonov_ude import (
    IntervalPlant,
    ReferenceModel,
    SpecError,
    UDEDesign,
    admissible_T,
    box_scaling,
    check_design,
    companion_roots,
    decay_rate,
    example,
    is_hurwitz,
    margins,
    segment_is_stable,
)
from kharitonov_ude.cli._cli import main

from test_trange import ROOT, designs


def design(am, f_lower, f_upper, k=None, T=None):
    n = len(am)
    return UDEDesign(IntervalPlant([0.0] * n, f_lower, f_upper), ReferenceModel(am), k, T)


# ----------------------------------------------------------------------------
# independent references
# ----------------------------------------------------------------------------


def max_real_part_on_edges(d, samples=401):
    """Largest real part of the roots over every edge of the box, by dense
    sampling plus a local golden-section refinement (numpy eigenvalues)."""
    lo, hi = np.array(d.plant.f_lower), np.array(d.plant.f_upper)
    free = [i for i in range(d.n) if lo[i] != hi[i]]
    lam = np.linspace(0.0, 1.0, samples)

    def worst(a, b, t):
        F = a + np.atleast_1d(t)[:, None] * (b - a)
        return companion_roots(d.pc_batch(F)).real.max(axis=1)

    best = -np.inf
    corners = []
    for bits in itertools.product((0, 1), repeat=len(free)):
        f = lo.copy()
        for bit, i in zip(bits, free):
            if bit:
                f[i] = hi[i]
        corners.append(f)
    if not free:
        return float(worst(lo, lo, [0.0])[0])
    for a in corners:
        for i in free:
            if a[i] != lo[i]:
                continue
            b = a.copy()
            b[i] = hi[i]
            values = worst(a, b, lam)
            k = int(values.argmax())
            left, right = lam[max(k - 1, 0)], lam[min(k + 1, samples - 1)]
            for _ in range(60):  # golden section on the bracketing cell
                m1 = right - (right - left) / 1.618033988749895
                m2 = left + (right - left) / 1.618033988749895
                if worst(a, b, [m1])[0] > worst(a, b, [m2])[0]:
                    right = m2
                else:
                    left = m1
            best = max(best, values.max(), worst(a, b, [0.5 * (left + right)])[0])
    return float(best)


def scaled(d, rho):
    c = [(a + b) / 2 for a, b in zip(d.plant.f_lower, d.plant.f_upper)]
    h = [(b - a) / 2 for a, b in zip(d.plant.f_lower, d.plant.f_upper)]
    plant = IntervalPlant(d.plant.a, [ci - rho * hi for ci, hi in zip(c, h)], [ci + rho * hi for ci, hi in zip(c, h)])
    return UDEDesign(plant, d.reference, d.k, d.T)


def box_scaling_by_bisection(d, top=1e6):
    stable = lambda rho: check_design(scaled(d, rho)).robustly_stable  # noqa: E731
    if not stable(0.0):
        return 0.0
    hi = 1.0
    while stable(hi):
        hi *= 2
        if hi > top:
            return None
    lo = 0.0 if hi == 1.0 else hi / 2
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return 0.5 * (lo + hi)


# ----------------------------------------------------------------------------
# hand-derived values
# ----------------------------------------------------------------------------


def test_first_order_margins_by_hand():
    # x' = f x + u, f1 = -f in [-2, -0.5], am = 1, k = 0, T = 0.5:
    # Pc = 0.5 s^2 + (1 + 0.5 (1 + f1)) s + 1.  Complex roots for every f1 in the box, with
    # Re = -(1 + 0.5 (1 + f1)) = -(1.5 + 0.5 f1)/1, slowest at f1 = -2: decay rate 0.5.
    # Scaled box f1 = -1.25 +- 0.75 rho loses stability at 1 + 0.5(1 + f1) = 0: rho = 7/3.
    d = example("first-order").with_T(0.5)
    m = margins(d, exact=True)
    assert m.decay_rate == pytest.approx(0.5, rel=1e-8) and m.decay_rate <= 0.5
    assert m.decay_limit_kind == "vertex" and m.decay_limits == ((-2.0,),)
    assert m.box_scaling == pytest.approx(7 / 3, rel=1e-14)
    assert set(m.box_limiting) == {"P11", "P12"}
    # Damping (issue 12): at f1 = -2, Pc / 0.5 = s^2 + s + 2, wn = sqrt 2, 2 zeta wn = 1: zeta = 1/(2 sqrt 2),
    # the least damped member (2 zeta wn = 3 + f1 grows with f1, wn is fixed).
    assert m.damping_ratio == pytest.approx(1 / (2 * 2**0.5), rel=1e-8) and m.damping_ratio <= 1 / (2 * 2**0.5)
    assert m.to_dict() == {"decay_rate": m.decay_rate, "box_scaling": m.box_scaling, "damping_ratio": m.damping_ratio}


def test_box_scaling_exact_radical():
    # examples/disconnected-T.toml at T = 1/2: vertex P11 of the box scaled by rho about its centre
    # (-5.5, -0.5) is Pc = s^3/2 + (7 - rho)/4 s^2 + (11 - rho)/4 s + 7, Hurwitz iff
    # (7 - rho)(11 - rho) > 56, i.e. rho^2 - 18 rho + 21 > 0: rho < 9 - 2 sqrt(15).
    import sympy as sp

    from kharitonov_ude import load_spec

    d = load_spec(ROOT / "examples" / "disconnected-T.toml").design
    m = margins(d, exact=True)
    assert sp.simplify(m.box_scaling_exact - (9 - 2 * sp.sqrt(15))) == 0
    assert m.box_scaling == pytest.approx(9 - 2 * np.sqrt(15), rel=1e-14) and m.box_limiting == ("P11",)


def test_servo_margins_against_sampling_and_bisection():
    d = example("servo")
    m = margins(d)
    assert m.decay_rate == pytest.approx(-max_real_part_on_edges(d), rel=1e-6)
    assert m.box_scaling == pytest.approx(box_scaling_by_bisection(d), rel=1e-9)
    assert m.box_scaling > 1  # the paper's box is robustly stable at T = 5 ms


def test_decay_rate_can_be_set_inside_an_edge():
    # Found by a random search: the slowest member lies inside the f3-edge at f = (-2, -2, .),
    # not at a corner, so a vertex-only computation would be wrong (here the family is not
    # robustly stable at T = 1, so the decay rate is negative).
    d = design([0.3, 1.6, 2.3], [-2.0, -2.0, 0.0], [1.0, 6.0, 7.0], T=1.0)
    m = margins(d)
    assert m.decay_limit_kind == "edge" and m.decay_limits == (((-2.0, -2.0, 0.0), (-2.0, -2.0, 7.0)),)
    reference = -max_real_part_on_edges(d, samples=801)
    assert m.decay_rate == pytest.approx(reference, rel=1e-6)
    corners = [d.pc(f) for f in d.plant.corners()]
    vertex_only = -max(companion_roots(np.array(corners)).real.max(axis=1))
    assert vertex_only > m.decay_rate + 1e-3


def test_unbounded_and_zero_box_scaling():
    # No uncertainty at all: every scaling is the centre, stable.
    d = design([2.0, 3.0], [1.0, 1.0], [1.0, 1.0], T=0.1)
    assert box_scaling(d) is None
    assert margins(d).to_dict()["box_scaling"] is None
    # A centre that is not stable: 0.
    d = design([1.0], [-5.0], [-3.0], T=1.0)  # Pc = s^2 + (1 + (1 + f1)) s + 1, f1 = -4 at the centre
    assert not check_design(d).robustly_stable
    assert box_scaling(d) == 0.0


def test_margins_need_T():
    with pytest.raises(SpecError, match="controller.T"):
        margins(design([1.0], [0.0], [1.0]))
    with pytest.raises(SpecError, match="design"):
        margins("servo")


# ----------------------------------------------------------------------------
# property tests
# ----------------------------------------------------------------------------


@st.composite
def designs_with_T(draw):
    d = draw(designs(max_n=3))
    r = admissible_T(d)
    choice = draw(st.integers(0, 2))
    if choice == 0 and r.intervals:  # inside the admissible set
        lo, hi = r.intervals[draw(st.integers(0, len(r.intervals) - 1))]
        T = 0.5 * (lo + hi) if hi is not None else max(2 * lo, 0.5)
    else:
        T = draw(st.sampled_from([0.05, 0.3, 1.0, 3.0]))
    return d.with_T(T)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")  # random gains may make Pm + Pk unstable
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs_with_T())
def test_decay_rate_agrees_with_dense_edge_sampling(d):
    alpha = decay_rate(d)
    reference = -max_real_part_on_edges(d)
    scale = max(1.0, abs(reference))
    assert alpha <= reference + 1e-9 * scale  # on the safe side of every sampled member
    assert alpha == pytest.approx(reference, abs=1e-6 * scale)
    # Random interior members decay at least as fast.
    rng = np.random.default_rng(0)
    lo, hi = np.array(d.plant.f_lower), np.array(d.plant.f_upper)
    F = lo + (hi - lo) * rng.random((200, d.n))
    assert companion_roots(d.pc_batch(F)).real.max() <= -alpha + 1e-6 * scale
    # Robust stability is the sign of the decay rate.
    if abs(alpha) > 1e-6 * scale:
        assert check_design(d).robustly_stable == (alpha > 0)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")  # random gains may make Pm + Pk unstable
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(designs_with_T())
def test_box_scaling_agrees_with_bisection_on_the_vertex_test(d):
    rho = box_scaling(d)
    reference = box_scaling_by_bisection(d)
    if reference is None:
        assert rho is None or rho > 5e5
    else:
        assert rho is not None and rho == pytest.approx(reference, rel=1e-9, abs=1e-12)
        if rho > 0:
            assert check_design(scaled(d, rho * (1 - 1e-6))).robustly_stable
            assert not check_design(scaled(d, rho * (1 + 1e-6))).robustly_stable


def _bialas_numpy(p0, p1):
    """Bialas' criterion in floats: both ends Hurwitz and no real eigenvalue of
    H(p0)^-1 H(p1) in (-inf, 0]; None when an eigenvalue is too close to call."""
    from kharitonov_ude import hurwitz_matrix

    if not (is_hurwitz(p0) and is_hurwitz(p1)):
        return False
    mu = np.linalg.eigvals(np.linalg.solve(hurwitz_matrix(p0), hurwitz_matrix(p1)))
    dist = np.where(mu.real <= 0, np.abs(mu.imag), np.abs(mu))
    if dist.min() < 1e-6:
        return None
    return bool(not np.any((np.abs(mu.imag) < 1e-12) & (mu.real <= 0)))


@settings(max_examples=150, deadline=None)
@given(st.integers(2, 5).flatmap(lambda m: st.tuples(
    st.lists(st.integers(1, 30), min_size=m, max_size=m),
    st.lists(st.integers(1, 30), min_size=m, max_size=m),
)))
def test_segment_test_against_numpy_bialas_and_sampling(pq):
    p0, p1 = [list(x) + [1] for x in pq]
    verdict = segment_is_stable(p0, p1)
    reference = _bialas_numpy(p0, p1)
    if reference is not None:
        assert verdict == reference
    # Sampling is a necessary condition: a stable segment has only stable samples.
    if verdict:
        for lam in np.linspace(0, 1, 41):
            q = [(1 - Fraction(lam)) * a + Fraction(lam) * b for a, b in zip(p0, p1)]
            assert is_hurwitz(q)


def test_segment_with_stable_ends_and_unstable_middle():
    # Two Hurwitz quartics (found by a search) whose midpoint 15/2 + 6s + 17/2 s^2 + 9 s^3 + s^4
    # is not Hurwitz: vertices do not decide a segment.
    p0, p1 = [3, 6, 9, 16, 1], [12, 6, 8, 2, 1]
    assert is_hurwitz(p0) and is_hurwitz(p1)
    assert not is_hurwitz([Fraction(a + b, 2) for a, b in zip(p0, p1)])
    assert not segment_is_stable(p0, p1)
    assert not segment_is_stable([1, 2, 1], [1, -2, 1])
    assert segment_is_stable([1, 2, 1], [2, 3, 1])
    # Different degrees: 1 + s (degree 1) to 1 + s + s^2 is stable throughout; to 1 + s - s^2 not.
    assert segment_is_stable([1, 1], [1, 1, 1])
    assert not segment_is_stable([1, 1], [1, 1, -1])


# ----------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------


def test_cli_margins_json(capsys):
    assert main(["--example", "servo", "--margins", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"decay_rate", "box_scaling", "damping_ratio"}  # damping_ratio: issue 12
    assert out["decay_rate"] == pytest.approx(decay_rate(example("servo")))
    assert out["box_scaling"] == pytest.approx(box_scaling(example("servo")))


def test_cli_margins_text(capsys):
    assert main(["--example", "first-order", "--margins"]) == 0
    text = capsys.readouterr().out
    assert "decay rate" in text and "box scaling" in text and "corner f = [-0.5]" in text


def test_cli_margins_without_T_is_bad_input(capsys, tmp_path):
    spec = tmp_path / "no_T.toml"
    spec.write_text("[plant]\na = [0.0]\nf_lower = [-2.0]\nf_upper = [-0.5]\n[reference]\nam = [1.0]\n")
    assert main([str(spec), "--margins"]) == 2
    err = capsys.readouterr().err
    assert "controller.T" in err and len(err.strip().splitlines()) == 1
    assert main([str(spec), "--t-range", "--json"]) == 0


@pytest.mark.parametrize("X", [1e20, 1e40])
def test_decay_rate_of_a_stiff_family_is_resolved_relatively(X):
    # The servo with ks/J up to X: a slow root near -25/(T X), some 1e-20..1e-40 below the fast
    # ones, under any absolute float resolution.  The decay rate is positive (the family is robustly
    # stable) and equals the slowest corner root, computed here with 60-digit mpmath roots.
    import mpmath

    plant = IntervalPlant([0.0, 0.0], [0.0, 0.0], [X, 25.0], 2500.0)
    d = UDEDesign(plant, ReferenceModel([25.0, 10.0], 25.0), T=1e-3)
    assert check_design(d).robustly_stable
    mpmath.mp.dps = 60
    slowest = min(
        -max(mpmath.re(r) for r in mpmath.polyroots([mpmath.mpf(c) for c in d.pc(f)[::-1]], maxsteps=200, extraprec=400))
        for f in d.plant.corners()
    )
    rate = decay_rate(d)
    assert rate > 0
    assert abs(rate - float(slowest)) <= 1e-6 * float(slowest)


def test_margins_with_a_subnormal_T_is_one_line_exit_2(capsys, tmp_path):
    from kharitonov_ude.cli._cli import main

    spec = tmp_path / "tiny.toml"
    spec.write_text(
        "[plant]\na = [0.0, 0.0]\nf_lower = [0.0, 0.0]\nf_upper = [425.0, 25.0]\nb = 2500.0\n"
        "[reference]\nam = [25.0, 10.0]\n[controller]\nT = 1e-320\n"
    )
    assert main([str(spec), "--margins"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "controller.T" in err
