"""A multilinear UDE loop whose T is limited by a member that is neither a corner nor the centre of its box.

The family: a lightly damped mechanism with a slow actuator, ``den = (s^2 + 2 s + k)(tau s + 1)``, spring
``k`` in [3, 5], lag ``tau`` in [0.4, 3] (``k tau`` is a product: multilinear), under the UDE controller with
``Pm = (s + 1)^2``, ``b0 = 1`` and a model ``Pa = s^2 + 10 s`` that assumes much more damping than there is.
By hand, ``Pc = Pm + T s (Pm - Pa + den)``:

    Pc = tau T s^4 + (2 tau + 1) T s^3 + (1 + (k tau - 6) T) s^2 + (2 + (k + 1) T) s + 1.

Why a corner does not limit T here (and did in the earlier families): at fixed T, moving one parameter moves
``Pc`` along ``T s d(s)`` with ``d = d den / d q``.  Along ``k`` that is ``T s (tau s + 1)``, along ``b`` (were
the damping uncertain) ``T s^2 (tau s + 1)``: of the special form ``s^t (a s + b)``, so a segment is Hurwitz
iff its ends are (the vertex lemma; families-math.md 1.2) and T_max is smallest at an end.  Along ``tau`` it is
``T s^2 (s^2 + 2 s + k)``, which is not a convex direction (Rantzer: the phase of the Hurwitz quadratic rises
through pi/2 at ``w = sqrt(k)``), so an edge of the box in ``tau`` can hold unstable members between stable
ends.  In the families of tests/test_trange_multilinear.py and examples/servo-lag.toml the quadratic factor of
the limiting members has negative damping (anti-Hurwitz: a convex direction again), so their corners limit T.

The independent method throughout is the hand-derived Routh-Hurwitz (Lienard-Chipart) test of the quartic:
with every coefficient positive, ``Pc`` is Hurwitz iff ``D3 = a1 a2 a3 - a0 a3^2 - a1^2 a4 > 0``; ``a3`` and
``a4`` are ``T`` times a constant, so ``D3 / T`` is a quadratic in ``T`` and each member's admissible ``T`` ends
at the smallest positive root of it or of ``a2``.  Numpy eigenvalues of densely sampled members check the
verdicts at given ``T``.
"""

from __future__ import annotations

import itertools
import time
import warnings
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude.stability._routh import hurwitz_exact

REF = ku.ReferenceModel([1, 2])  # Pm = (s + 1)^2
BOX = {"k": (3, 5), "tau": (0.4, 3)}
T0 = 0.065  # every corner and the centre are Hurwitz here, the family is not


def lag_loop(box=BOX, damping=2, a1=10):
    return ku.ParametricUDEDesign(f"(s^2 + {damping}*s + k)*(tau*s + 1)", box, REF, a=[0, a1], b_nominal=1)


def by_hand(k, tau, damping=2, a1=10, gains=(0.0, 0.0)):
    """``Pc = A + T B`` (rows lowest power first) from ``M = Pm + Pk``, ``Pc = M + T s (M - Pa + den)``."""
    k, tau = np.broadcast_arrays(np.atleast_1d(np.asarray(k, float)), np.atleast_1d(np.asarray(tau, float)))
    zero, one = np.zeros_like(k), np.ones_like(k)
    m0, m1 = 1 + gains[0], 2 + gains[1]
    A = np.stack([m0 * one, m1 * one, one, zero, zero], -1)
    # M - Pa + den = (m0 + k) + (m1 - a1 + damping + k tau) s + (1 + damping tau) s^2 + tau s^3, times s
    B = np.stack([zero, m0 + k, m1 - a1 + damping + k * tau, 1 + damping * tau, tau], -1)
    return A, B


def t_max_by_hand(A, B):
    """The end of each member's admissible T interval from 0 (inf: none; 0: unstable for small T).

    ``a0 = A0``, ``a1 = A1 + T B1``, ``a2 = A2 + T B2``, ``a3 = T B3``, ``a4 = T B4`` (``B3, B4 > 0``):
    ``D3 / T = c0 + c1 T + c2 T^2``."""
    A0, A1, A2 = A[..., 0], A[..., 1], A[..., 2]
    B1, B2, B3, B4 = B[..., 1], B[..., 2], B[..., 3], B[..., 4]
    assert (A0 > 0).all() and (A1 > 0).all() and (A2 > 0).all() and (B3 > 0).all() and (B4 > 0).all()
    c0 = B3 * A1 * A2 - B4 * A1**2
    c1 = B3 * (A1 * B2 + B1 * A2) - A0 * B3**2 - 2 * B4 * A1 * B1
    c2 = B3 * B1 * B2 - B4 * B1**2
    with np.errstate(all="ignore"):  # the roots without cancellation (c2 may vanish): q / c2 and c0 / q
        sq = np.sqrt(np.where(c1**2 >= 4 * c0 * c2, c1**2 - 4 * c0 * c2, np.nan))
        q = -(c1 + np.where(c1 >= 0, sq, -sq)) / 2
        candidates = [q / c2, c0 / q, -A1 / B1, -A2 / B2]
    R = np.stack(candidates)
    R = np.where(np.isnan(R) | (R <= 0), np.inf, R)
    return np.where(c0 > 0, R.min(axis=0), 0.0)


def max_real_part(A, B, T):
    """Largest real part of the roots of ``A + T B`` per member: numpy eigenvalues of the companion matrix."""
    C = np.atleast_2d(A + T * B)
    m = C.shape[1] - 1
    comp = np.zeros((len(C), m, m))
    comp[:, 1:, :-1] = np.eye(m - 1)
    comp[:, :, -1] = -C[:, :-1] / C[:, -1:]
    return np.linalg.eigvals(comp).real.max(axis=1)


def corners_and_centre(box):
    (k1, k2), (t1, t2) = box["k"], box["tau"]
    return np.array([[k1, t1], [k1, t2], [k2, t1], [k2, t2], [(k1 + k2) / 2, (t1 + t2) / 2]])


def grid(box, nk=41, nt=131):
    return np.array(list(itertools.product(np.linspace(*box["k"], nk), np.linspace(*box["tau"], nt))))


def is_corner(member: dict, box) -> bool:
    return all(float(member[n]) in map(float, box[n]) for n in box)


def hurwitz_at(model, member: dict, T) -> bool:
    """The exact Routh verdict of one member at a rational T."""
    pc = model.characteristic_in_T()
    return hurwitz_exact(list(pc.evaluate([Fraction(member[n]) for n in model.names] + [Fraction(T)])))


def edge_minimum(k=3.0, lo=0.4, hi=3.0):
    """The smallest T_max on the edge ``k = 3`` (golden-section refinement of a grid; T_max is smooth there)."""
    taus = np.linspace(lo, hi, 2601)
    values = t_max_by_hand(*by_hand(k, taus))
    j = int(np.argmin(values))
    a, b = taus[max(j - 1, 0)], taus[min(j + 1, len(taus) - 1)]
    g = (np.sqrt(5) - 1) / 2
    for _ in range(80):
        x1, x2 = b - g * (b - a), a + g * (b - a)
        if t_max_by_hand(*by_hand(k, x1))[0] < t_max_by_hand(*by_hand(k, x2))[0]:
            b = x2
        else:
            a = x1
    tau = (a + b) / 2
    return float(tau), float(t_max_by_hand(*by_hand(k, tau))[0])


# ----------------------------------------------------------------------------
# the construction
# ----------------------------------------------------------------------------


def test_pc_is_the_hand_formula_and_multilinear():
    model = lag_loop()
    assert model.with_T(T0).family().dependence == "multilinear"
    rng = np.random.default_rng(0)
    Q = np.column_stack([rng.uniform(3, 5, 50), rng.uniform(0.4, 3, 50), rng.uniform(0, 0.2, 50)])
    A, B = by_hand(Q[:, 0], Q[:, 1])
    expected = A + Q[:, 2:] * B
    assert model.characteristic_in_T().evaluate_batch(Q) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    # the hand test against numpy's eigenvalues: each member stable just below its T_max, unstable just above
    t_max = t_max_by_hand(A, B)
    finite = np.isfinite(t_max)
    assert 10 < finite.sum() < 50 and (t_max > 0).all()
    assert (max_real_part(A[finite], B[finite], t_max[finite, None] * (1 - 1e-4)) < 0).all()
    assert (max_real_part(A[finite], B[finite], t_max[finite, None] * (1 + 1e-4)) > 0).all()
    assert (max_real_part(A[~finite], B[~finite], 10.0) < 0).all()


def test_corners_and_centre_by_hand_and_by_the_exact_engine():
    # The corner (3, 3): D3 / T = 2 - 27 T + 36 T^2, roots 1/12 and 2/3; the corner (5, 3): 2 + 47 T + 270 T^2 > 0
    # for all T > 0 (and a2 = 1 + 9 T): stable for every T.
    members = corners_and_centre(BOX)
    by_formula = t_max_by_hand(*by_hand(members[:, 0], members[:, 1]))
    assert by_formula[1] == pytest.approx(1 / 12, rel=1e-14) and by_formula[3] == np.inf
    for (k, tau), expected in zip(members, by_formula):
        one = lag_loop({"k": (k, k), "tau": (tau, tau)})  # a box of one member: the exact T set
        exact = ku.admissible_T(one)
        assert isinstance(exact, ku.AdmissibleT)
        assert (exact.T_max is None) if expected == np.inf else exact.T_max == pytest.approx(expected, rel=1e-12)
    assert np.argmin(by_formula) == 4 and by_formula[4] == pytest.approx(0.0762795, rel=1e-6)  # the centre


# ----------------------------------------------------------------------------
# the fixed-T verdict (mapping theorem)
# ----------------------------------------------------------------------------


def test_check_finds_an_interior_member_where_corners_and_centre_pass():
    model = lag_loop().with_T(T0)
    members = corners_and_centre(BOX)
    A, B = by_hand(members[:, 0], members[:, 1])
    assert (max_real_part(A, B, T0) < 0).all()
    for k, tau in members:
        assert hurwitz_at(model, {"k": k, "tau": tau}, T0)
    v = ku.check(model)
    assert v.robustly_stable is False and v.method == "mapping" and v.dependence == "multilinear"
    member = {n: Fraction(x) for n, x in v.counterexample_member["parameters_exact"].items()}
    assert not is_corner(member, BOX) and [float(member["k"]), float(member["tau"])] != list(members[4])
    assert not hurwitz_at(model, member, T0)
    A1, B1 = by_hand(float(member["k"]), float(member["tau"]))
    assert max_real_part(A1, B1, T0)[0] > 0 and t_max_by_hand(A1, B1)[0] < T0
    assert np.array(v.counterexample_coefficients) == pytest.approx((A1 + T0 * B1)[0], rel=1e-12)
    # dense sampling agrees: a fifth of the box is unstable at T0, none of it at a corner or the centre
    Q = grid(BOX)
    bad = max_real_part(*by_hand(Q[:, 0], Q[:, 1]), T0) > 0
    assert 0.1 < bad.mean() < 0.3
    # and below the true T_max (about 0.0511) the family is certified, as sampling says
    assert ku.check(model.with_T(0.05)).robustly_stable is True
    assert (max_real_part(*by_hand(Q[:, 0], Q[:, 1]), 0.05) < 0).all()


# ----------------------------------------------------------------------------
# the certified T bounds
# ----------------------------------------------------------------------------


def test_admissible_T_bounds_are_set_by_an_edge_member_below_the_corners():
    model = lag_loop()
    r = ku.admissible_T(model)
    assert isinstance(r, ku.AdmissibleTBounds) and r.converged and r.gap <= 1e-3
    members = corners_and_centre(BOX)
    naive = t_max_by_hand(*by_hand(members[:, 0], members[:, 1])).min()  # what the corners and the centre allow
    assert r.T_max_upper < 0.7 * naive  # 0.0511 against 0.0763
    assert r.members_tested > 5  # the corners, the centre and counterexamples of the mapping test
    # the true T_max, by hand: the minimum over the edge k = 3 (the grid finds nothing lower elsewhere)
    tau_star, t_star = edge_minimum()
    Q = grid(BOX, 81, 261)
    assert t_max_by_hand(*by_hand(Q[:, 0], Q[:, 1])).min() >= t_star * (1 - 1e-12)
    assert 1.7 < tau_star < 1.85 and t_star == pytest.approx(0.05111, abs=1e-5)
    assert r.T_max_lower <= t_star <= r.T_max_upper
    # the limiting member: on that edge, inside it, and its own T_max is T_max_upper
    assert len(r.limiting) == 1
    limiter = r.limiting[0]
    assert not is_corner(limiter, BOX) and limiter["k"] == 3 and abs(float(limiter["tau"]) - tau_star) < 0.05
    A1, B1 = by_hand(float(limiter["k"]), float(limiter["tau"]))
    assert t_max_by_hand(A1, B1)[0] == pytest.approx(r.T_max_upper, rel=1e-9)
    assert hurwitz_at(model, limiter, r.T_max_upper * (1 - 1e-6))
    assert not hurwitz_at(model, limiter, r.T_max_upper * (1 + 1e-6))
    assert max_real_part(A1, B1, r.T_max_upper * (1 + 1e-6))[0] > 0
    # every sampled member is stable on the certified interval
    A, B = by_hand(Q[:, 0], Q[:, 1])
    for T in np.geomspace(r.t0, r.T_max_lower, 6):
        assert (max_real_part(A, B, T) < 0).all(), T


# ----------------------------------------------------------------------------
# synthesis
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_synthesis_design_is_robustly_stable_by_sampling():
    pytest.importorskip("cvxpy")
    model = lag_loop()
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ku.KharitonovWarning)  # it decays slowly: alpha = 0 asks for stability only
        r = ku.synthesize(model, k_bound=1, alpha=0)
    assert time.perf_counter() - start < 10  # about 1 s
    assert r.robustly_stable and r.design is not None and r.T > r.T_design
    gains = r.k
    assert all(abs(g) <= 1 for g in gains)
    Q = grid(BOX)
    A, B = by_hand(Q[:, 0], Q[:, 1], gains=gains)
    assert (max_real_part(A, B, r.T_design) < 0).all()
    assert (max_real_part(A, B, r.T * (1 + 2e-3)) > 0).any()  # T really is the boundary (within its 1e-3)
    # the supremum is the sampled one, and a member inside the box limits it (by 0.26 %: the corners and the
    # centre alone would allow more)
    members = corners_and_centre(BOX)
    naive = t_max_by_hand(*by_hand(members[:, 0], members[:, 1], gains=gains)).min()
    sampled = t_max_by_hand(A, B).min()
    # r.T is the certified lower bound of admissible_T_bounds (within 1e-3 of the supremum)
    assert sampled < 0.998 * naive and sampled * (1 - 1.001e-3) <= r.T <= sampled * (1 + 1e-9)


# ----------------------------------------------------------------------------
# drawn families near the construction
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(damping=st.sampled_from([2, 2.25, 2.5, 2.75, 3]), a1=st.integers(6, 14), k_lo=st.sampled_from([2, 2.5, 3, 3.5, 4]),
       k_w=st.sampled_from([0.5, 1, 2]), t_lo=st.integers(2, 10), t_w=st.sampled_from([0.5, 1, 2, 3]))
def test_bounds_agree_with_the_hand_test_on_drawn_families(damping, a1, k_lo, k_w, t_lo, t_w):
    # damping >= 2: D3 / T = 2 + 2 tau (damping - 2) > 0 at T = 0, every member is stable for small T
    box = {"k": (k_lo, k_lo + k_w), "tau": (t_lo / 10, t_lo / 10 + t_w)}
    model = lag_loop(box, damping, a1)
    r = ku.admissible_T(model, budget=2000)
    assert r.converged
    Q = grid(box, 31, 91)
    sampled = t_max_by_hand(*by_hand(Q[:, 0], Q[:, 1], damping, a1))
    members = corners_and_centre(box)
    naive = t_max_by_hand(*by_hand(members[:, 0], members[:, 1], damping, a1)).min()
    if r.T_max_upper is None:
        assert np.isinf(sampled).all()
        return
    best = sampled.min()  # the true T_max is at most this
    assert r.T_max_lower <= best and r.T_max_upper <= best / (1 - r.tolerance) and r.T_max_upper <= naive * (1 + 1e-12)
    limiter = r.limiting[0]
    assert not hurwitz_at(model, limiter, r.T_max_upper * (1 + 1e-6))
    if best < 0.99 * naive:  # an interior member limits T: the bounds say so (about a third of the draws)
        assert r.T_max_upper < naive and not is_corner(limiter, box)
