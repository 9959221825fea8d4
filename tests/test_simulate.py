"""Time-domain UDE and TDC controllers and the fixed-step simulator."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import (
    IntervalPlant,
    LowPassFilter,
    ReferenceModel,
    SpecError,
    StructuralConstraintError,
    TDCController,
    UDEController,
    UDEDesign,
    canonical_matrices,
    check_structural_constraint,
    linear_plant,
    simulate,
    total_variation,
)

J = 4.0e-4  # servo inertia of section 4.2, kg m^2


def servo_design(T=0.005):
    # Section 4.2: theta'' = tau / J nominally, reference wn = 5, zeta = 1.
    plant = IntervalPlant(a=(0.0, 0.0), f_lower=(0.0, 0.0), f_upper=(425.0, 25.0), b=1.0 / J)
    return UDEDesign(plant, ReferenceModel(am=(25.0, 10.0), bm=25.0), T=T)


def member(design, f):
    """The linear plant of the interval family for one ``f`` (canonical form (13))."""
    m = canonical_matrices(design)
    A = m["A"].copy()
    A[-1] -= np.asarray(f)
    return linear_plant(A, m["B"])


# ----------------------------------------------------------------------------
# structural constraint (7)
# ----------------------------------------------------------------------------


def test_structural_constraint_names_the_violated_row():
    A = [[0.0, 1.0], [0.0, 0.0]]
    B = [[0.0], [1.0]]
    Am = [[0.0, 2.0], [-25.0, -10.0]]  # row 1 differs from A's: x1' = 2 x2 cannot be enforced
    with pytest.raises(StructuralConstraintError) as info:
        UDEController(A, B, Am, [[0.0], [25.0]], filter=0.01)
    err = info.value
    assert err.rows == (0,)
    assert "row(s) 1 (x_1)" in str(err) and "Am - A" in str(err)
    assert isinstance(err, SpecError) and isinstance(err, ValueError)
    with pytest.raises(StructuralConstraintError):
        TDCController(A, B, Am, [[0.0], [25.0]], L=0.005)


def test_structural_constraint_reports_every_violated_matrix():
    A = np.zeros((3, 3))
    A[0, 1] = A[1, 2] = 1.0
    B = [[0.0], [0.0], [2.0]]
    Bm = [[0.0], [1.0], [1.0]]  # the command enters row 2: not in the range of B
    K = np.zeros((3, 3))
    K[0, 0] = 3.0  # error feedback in row 1
    with pytest.raises(StructuralConstraintError) as info:
        check_structural_constraint(A, B, A, Bm, K)
    assert info.value.rows == (0, 1)
    assert info.value.field == "Bm, K"


def test_structural_constraint_with_a_general_input_matrix():
    # B of rank 2 in R^3, not aligned with the axes: (7) holds iff Am - A, Bm, K lie in range(B).
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    B = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    Am = A + B @ rng.normal(size=(2, 3))
    check_structural_constraint(A, B, Am, B @ [[1.0], [2.0]], B @ rng.normal(size=(2, 3)))
    with pytest.raises(StructuralConstraintError) as info:
        check_structural_constraint(A, B, Am + np.outer([1.0, 1.0, -1.0], [0.0, 1.0, 0.0]), B[:, :1])
    # the projector onto (1, 1, -1) touches every row
    assert info.value.rows == (0, 1, 2)


def test_input_matrix_must_have_full_column_rank():
    with pytest.raises(SpecError, match="full column rank"):
        UDEController(np.zeros((2, 2)), [[1.0, 2.0], [2.0, 4.0]], -np.eye(2), np.eye(2), filter=0.01)


# ----------------------------------------------------------------------------
# filters
# ----------------------------------------------------------------------------


def test_filter_validation_names_the_field():
    with pytest.raises(SpecError, match="filter.num.*strictly proper"):
        LowPassFilter((1.0, 1.0), (1.0, 1.0))
    with pytest.raises(SpecError, match="filter.num.*unity steady-state gain"):
        LowPassFilter((2.0,), (1.0, 0.1))
    with pytest.raises(SpecError, match="filter.den.*stable"):
        LowPassFilter((1.0,), (1.0, -0.1))
    with pytest.raises(SpecError, match="T: "):
        LowPassFilter.first_order(0.0)


def test_filter_state_space_realises_the_transfer_function():
    gf = LowPassFilter((1.0, 0.3), (1.0, 0.5, 0.04, 0.001))
    Af, bf, cf = gf.state_space()
    for s in (0.0, 1j, 3.0 + 40j):
        via_ss = cf @ np.linalg.solve(s * np.eye(3) - Af, bf)
        assert via_ss == pytest.approx(gf.transfer_function()(s), rel=1e-12)


# ----------------------------------------------------------------------------
# UDE: the linear loop matches eq. (18) (independent: python-control / scipy)
# ----------------------------------------------------------------------------


def test_nominal_servo_matches_python_control_step_response():
    control = pytest.importorskip("control")
    design = servo_design()
    result = simulate(member(design, (0.0, 0.0)), UDEController.canonical(design), 1.0)
    loop = design.closed_loop((0.0, 0.0)).to_control()
    response = control.step_response(loop, T=result.t)
    assert np.max(np.abs(np.squeeze(response.outputs) - result.y)) < 1e-8


def test_robust_linear_servo_matches_eq18_and_the_controller_of_eq16():
    control = pytest.importorskip("control")
    design = servo_design()
    f = (0.17 / J, 0.01 / J)  # ks = 0.17 Nm/rad, bs = 0.01 Nms/rad, no dry friction
    result = simulate(member(design, f), UDEController.canonical(design), 1.0)
    assert np.max(np.abs(result.e[:, 0])) > 0.05  # a real deviation from the reference, not a trivial match
    eq18 = control.step_response(design.closed_loop(f).to_control(), T=result.t)
    assert np.max(np.abs(np.squeeze(eq18.outputs) - result.y)) < 1e-8
    # U = Cc C + Cy Y around G = b / P: Y/C = G Cc / (1 - G Cy)
    cc, cy = design.controller()
    G = control.tf([1.0 / J], [1.0, f[1], f[0]])
    loop = control.minreal(control.feedback(G, cy.to_control(), sign=1) * cc.to_control(), verbose=False)
    via_controller = control.step_response(loop, T=result.t)
    assert np.max(np.abs(np.squeeze(via_controller.outputs) - result.y)) < 1e-7


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(1, 3),
    poles=st.lists(st.floats(0.5, 5.0), min_size=3, max_size=3),
    fs=st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
    a=st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
    b=st.floats(0.2, 5.0),
    T=st.floats(0.01, 0.1),
)
def test_linear_loop_matches_eq18_for_random_members(n, poles, fs, a, b, T):
    signal = pytest.importorskip("scipy.signal")
    am = tuple(np.polynomial.polynomial.polyfromroots([-p for p in poles[:n]])[:-1].tolist())
    f = tuple(fs[:n])
    plant = IntervalPlant(a=tuple(a[:n]), f_lower=f, f_upper=f, b=b)
    design = UDEDesign(plant, ReferenceModel(am=am, bm=am[0]), T=T)
    assume(ku.max_real_part(design.pc(f)) < -0.2)
    result = simulate(member(design, f), UDEController.canonical(design), 1.0, t_final=1.0)
    tf = design.closed_loop(f)
    _, y = signal.step((list(tf.num[::-1]), list(tf.den[::-1])), T=result.t)
    assert np.max(np.abs(y - result.y)) < 1e-6 * max(1.0, np.max(np.abs(y)))


def test_general_filter_matches_eq18_with_that_filter():
    # Eq. (18) holds for any Gf: Y/C = Gm (Pm + Pk) / (Pm + Pk + (1 - Gf)(P - Pa)).
    control = pytest.importorskip("control")
    design = servo_design()
    T = 0.003
    gf = LowPassFilter((1.0,), (1.0, 2 * T, T * T))  # 1 / (T s + 1)^2
    f = (0.17 / J, 0.01 / J)
    result = simulate(member(design, f), UDEController.canonical(design, filter=gf), 1.0)
    P = np.polynomial.polynomial
    d = np.asarray(design.pm_plus_pk)
    num_f, den_f = np.asarray(gf.num), np.asarray(gf.den)
    delta = np.asarray(f)  # P - Pa
    den = P.polyadd(P.polymul(d, den_f), P.polymul(P.polysub(den_f, num_f), delta))
    num = P.polymul(d, den_f)
    gm = control.tf([design.reference.bm], list(design.reference.pm[::-1]))
    loop = gm * control.tf(list(num[::-1]), list(den[::-1]))
    response = control.step_response(loop, T=result.t)
    assert np.max(np.abs(np.squeeze(response.outputs) - result.y)) < 1e-7


# ----------------------------------------------------------------------------
# multi-input general law (11)
# ----------------------------------------------------------------------------


def test_multi_input_law_is_gf_applied_to_the_lumped_uncertainty():
    """Against the paper's definition, integrated independently with a matrix exponential.

    Plant x' = (A + F) x + B u + d with F = B N, d = B delta (matched), 3 states, 2
    inputs.  The law (8)-(10) is u = B^+[(Am - A) x + Bm c - K e] + w with the estimate
    w' = (ud - w)/T of ud = -B^+(F x + d) = -(N x + delta), w(0) = 0: a linear ODE in
    (x, xm, w) whose exact solution the derivative-free realisation must reproduce.
    """
    linalg = pytest.importorskip("scipy.linalg")
    rng = np.random.default_rng(7)
    n, r, T = 3, 2, 0.02
    B = np.array([[1.0, 0.0], [0.5, 1.0], [1.0, -1.0]])
    Bp = np.linalg.pinv(B)
    Am = -np.diag([1.0, 2.0, 3.0]) + 0.2 * rng.normal(size=(n, n))
    A = Am - B @ rng.normal(size=(r, n))  # Am - A in range(B): constraint (7) holds
    Bm = B @ np.array([[1.0], [0.5]])
    K = B @ (0.3 * rng.normal(size=(r, n)))
    N = 0.5 * rng.normal(size=(r, n))
    delta = np.array([0.2, -0.1])
    x0 = np.array([0.1, -0.2, 0.05])
    c = 1.0

    controller = UDEController(A, B, Am, Bm, K, filter=T)
    plant = linear_plant(A + B @ N, B)
    result = simulate(plant, controller, c, disturbance=lambda t: B @ delta, t_final=1.0, x0=x0)

    # z = (x, xm, w, 1): the affine ODE as one matrix exponential
    M = np.zeros((2 * n + r + 1, 2 * n + r + 1))
    gain_x = Bp @ (Am - A + K)  # u = gain_x x - Bp K xm + Bp Bm c + w
    M[:n, :n] = A + B @ N + B @ gain_x
    M[:n, n : 2 * n] = -B @ Bp @ K
    M[:n, 2 * n : 2 * n + r] = B
    M[:n, -1] = (B @ Bp @ Bm)[:, 0] * c + B @ delta
    M[n : 2 * n, n : 2 * n] = Am
    M[n : 2 * n, -1] = Bm[:, 0] * c
    M[2 * n : 2 * n + r, :n] = -N / T
    M[2 * n : 2 * n + r, 2 * n : 2 * n + r] = -np.eye(r) / T
    M[2 * n : 2 * n + r, -1] = -delta / T
    z0 = np.concatenate([x0, x0, np.zeros(r), [1.0]])
    for k in (50, 200, len(result.t) - 1):
        z = linalg.expm(M * result.t[k]) @ z0
        assert np.allclose(result.x[k], z[:n], atol=1e-8, rtol=1e-7)
        assert np.allclose(result.ud_hat[k], z[2 * n : 2 * n + r], atol=1e-7, rtol=1e-6)
    assert result.unmatched < 1e-9  # F and d were chosen in the range of B
    # the true lumped uncertainty, from the plant's derivative, is -(N x + delta)
    assert np.allclose(result.ud, -(result.x @ N.T + delta), atol=1e-9)


def test_unmatched_uncertainty_is_reported():
    design = servo_design()
    m = canonical_matrices(design)
    plant = linear_plant(m["A"] + [[0.0, 0.3], [0.0, 0.0]], m["B"])  # perturbs x1' = x2: outside range(B)
    result = simulate(plant, UDEController.canonical(design), 1.0, t_final=0.2)
    assert result.unmatched > 0.01


# ----------------------------------------------------------------------------
# TDC
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("ks, bs, ds", [(0.0, 0.0, 0.0), (0.17, 0.01, 0.1)])
def test_tdc_follows_the_law_of_section_42(ks, bs, ds):
    """tau(t) = tau(t - L) + J [-25 theta - 10 theta' + 25 c - (theta'(t) - theta'(t - L)) / L]."""
    L = 0.005

    def plant(t, x, u):
        return np.array([x[1], (-ks * x[0] - bs * x[1] + u[0]) / J - ds * np.sign(x[1])])

    result = simulate(plant, TDCController.canonical(servo_design(), L=L), 1.0, t_final=0.3)
    N = int(round(L / result.dt))
    th, om, tau = result.x[:, 0], result.x[:, 1], result.u[:, 0]
    law = tau[:-N] + J * (-25 * th[N:] - 10 * om[N:] + 25.0 - (om[N:] - om[:-N]) / L)
    assert np.max(np.abs(tau[N:] - law)) < 1e-12
    # before t = L the history is x = x0, u = 0
    first = J * (-25 * th[:N] - 10 * om[:N] + 25.0 - om[:N] / L)
    assert np.max(np.abs(tau[:N] - first)) < 1e-12


def test_tdc_step_must_divide_the_delay():
    with pytest.raises(SpecError, match="dt: the delay L = 0.001 must be a whole number of steps"):
        simulate(member(servo_design(), (0, 0)), TDCController.canonical(servo_design(), L=0.001), 1.0, dt=0.0003)


def test_default_step_is_fine_enough_for_the_filter_and_the_delay():
    design = servo_design()
    ude = simulate(member(design, (0, 0)), UDEController.canonical(design, T=0.002), 1.0, t_final=0.05)
    tdc = simulate(member(design, (0, 0)), TDCController.canonical(design, L=0.003), 1.0, t_final=0.05)
    assert ude.dt <= 0.002 / 10 + 1e-15
    assert tdc.dt <= 0.003 / 10 + 1e-15 and abs(0.003 / tdc.dt - round(0.003 / tdc.dt)) < 1e-9


# ----------------------------------------------------------------------------
# simulator plumbing
# ----------------------------------------------------------------------------


def test_simulation_is_deterministic_and_results_are_read_only():
    design = servo_design()
    run = lambda: simulate(member(design, (100.0, 5.0)), TDCController.canonical(design, L=0.005), 1.0, t_final=0.2)
    one, two = run(), run()
    for name in ("t", "x", "xm", "u", "ud_hat", "ud"):
        assert np.array_equal(getattr(one, name), getattr(two, name))
    with pytest.raises(ValueError):
        one.x[0, 0] = 1.0
    d = one.to_dict()
    assert d["controller"] == "TDC" and len(d["t"]) == len(one.t)


def test_bad_plant_and_signals_are_spec_errors():
    design = servo_design()
    c = UDEController.canonical(design)
    with pytest.raises(SpecError, match="plant: expected plant"):
        simulate(lambda t, x, u: np.zeros(3), c, 1.0)
    with pytest.raises(SpecError, match="disturbance"):
        simulate(member(design, (0, 0)), c, 1.0, disturbance=lambda t: np.zeros(5))
    with pytest.raises(SpecError, match="t_final"):
        simulate(member(design, (0, 0)), c, 1.0, t_final=-1.0)
    with pytest.raises(SpecError, match="x0"):
        simulate(member(design, (0, 0)), c, 1.0, x0=[1.0])


def test_total_variation():
    t = np.linspace(0.0, 1.0, 11)
    u = np.array([0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0], dtype=float)
    assert total_variation(t, u) == 10.0
    assert total_variation(t, u, t_from=0.5) == 5.0
    fine = np.linspace(0.0, 1.0, 10001)
    assert total_variation(fine, np.sin(2 * np.pi * fine)) == pytest.approx(4.0, rel=1e-6)
    with pytest.raises(SpecError, match="u: expected 11 samples"):
        total_variation(t, fine)


def test_a_design_passed_as_the_controller_gets_the_hint():
    # the hint asks the registry for the model's kind (issue 18: no isinstance on model classes)
    from kharitonov_ude.simulation._simulate import law_state_space

    plant = ku.linear_plant([[0, 1], [-2, -3]], [[0], [1]])
    for call in (lambda: ku.simulate(plant, ku.example("servo"), command=1.0, t_final=0.01),
                 lambda: law_state_space(ku.example("servo"))):
        with pytest.raises(ku.SpecTypeError, match=r"did you mean UDEController\.canonical\(design\)\?"):
            call()
