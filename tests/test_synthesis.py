"""Gain synthesis (issue 4): SOS inner approximation, exact verification, CLI.

Brute-force optima are computed here with the exact admissible T set
(``admissible_T``, exact root isolation) at every point of a grid over K.
"""

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import (
    IntervalPlant,
    ReferenceModel,
    SpecError,
    SynthesisResult,
    UDEDesign,
    admissible_T,
    check_design,
    decay_rate,
    example,
    synthesize,
)
from kharitonov_ude.synthesis import _result, _sos, _tsets
from kharitonov_ude.cli._cli import main

# The default decay rate is half the reference model's: most designs here are slower than the
# reference model, which synthesize reports as a KharitonovWarning (tests/test_synthesis_performance.py).
pytestmark = pytest.mark.filterwarnings("ignore:the family decays at rate:kharitonov_ude.KharitonovWarning")

# The paper's servo (section 4.2: J = 4e-4, b = 1/J, Pm = s^2 + 10 s + 25) with a
# softened spring box: ks/J in [-100, 425] (a spring that can also push, down to
# ks = -0.04 Nm/rad) and bs/J in [-15, 25].  K = 0 then limits T.
SOFT = UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -15.0], [425.0, 25.0], 2500.0), ReferenceModel([25.0, 10.0], 25.0))

SOFT_TOML = """
[plant]
a = [0.0, 0.0]
f_lower = [-100.0, -15.0]
f_upper = [425.0, 25.0]
b = 2500.0

[reference]
am = [25.0, 10.0]
bm = 25.0

[controller]
k = [7.0, 7.0]
T = 3.0
"""


#: The JSON keys --synthesize has always had, and the performance keys added beside them.
OLD_KEYS = ("k", "T", "robustly_stable", "status")
NEW_KEYS = {"decay_rate", "damping_ratio", "damping_ratio_certified", "alpha_required", "alpha_default",
            "zeta_required", "reference_decay_rate", "T_design", "T_exact", "method", "requirement_T",
            "requirement_T_exact"}


def old_keys(data: dict) -> dict:
    return {key: data[key] for key in OLD_KEYS}


def brute_force(design, kb, points):
    """max over a grid of K of the exact T_max (inf when some K admits every T)."""
    best = 0.0
    for k in itertools.product(np.linspace(-kb, kb, points), repeat=design.n):
        t = admissible_T(design.with_k(k)).T_max
        if t is None:
            return math.inf
        best = max(best, t)
    return best


def assert_exact_supremum(result):
    """T is where the exact admissible set at k ends, and the design passes the exact test."""
    assert result.robustly_stable and check_design(result.design).robustly_stable
    assert all(abs(k) <= b for k, b in zip(result.k, result.k_bound))
    exact = admissible_T(result.design)
    assert exact.intervals == result.admissible_T
    piece = next((lo, hi) for lo, hi in exact.intervals if lo < result.T_design and (hi is None or result.T_design < hi))
    if result.alpha is None:
        assert piece[1] == result.T
    if result.T is not None:
        below, above = result.design.with_T(result.T * (1 - 1e-6)), result.design.with_T(result.T * (1 + 1e-6))
        if result.alpha is None:
            assert check_design(below).robustly_stable and not check_design(above).robustly_stable
        else:
            assert decay_rate(below) >= result.alpha > decay_rate(above)


# ----------------------------------------------------------------------------
# optimality against brute force
# ----------------------------------------------------------------------------


@pytest.mark.slow  # a brute-force grid of exact T ranges
def test_softened_servo_n2_within_5_percent_of_brute_force():
    result = synthesize(SOFT, k_bound=20.0, alpha=0)
    assert result.status == "converged"
    assert_exact_supremum(result)
    best = brute_force(SOFT, 20.0, 21)
    assert 0.95 * best <= result.T <= 1.05 * best  # the optimum is a corner of the gain box, on the grid
    # At k = (20, 20) vertex P11 (f = (-100, -15)) is T s^3 + (1 + 15 T) s^2 + (30 - 55 T) s + 45:
    # Hurwitz iff (1 + 15 T)(30 - 55 T) > 45 T, i.e. 825 T^2 - 350 T - 30 < 0, T < (35 + sqrt(2215)) / 165.
    assert result.k == (20.0, 20.0)
    assert result.T == pytest.approx((35 + math.sqrt(2215)) / 165, rel=1e-12)


@pytest.mark.slow  # a brute-force grid of exact T ranges
def test_n2_interior_gain_within_5_percent_of_brute_force():
    # A bs/J box reaching -60: at the optimum k1 lies inside its bounds.
    design = UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -60.0], [425.0, 25.0], 2500.0), ReferenceModel([25.0, 10.0]))
    result = synthesize(design, k_bound=30.0, alpha=0)
    assert_exact_supremum(result)
    assert abs(result.k[0]) < 29.0
    assert result.T >= 0.95 * brute_force(design, 30.0, 21)


@pytest.mark.slow  # a brute-force grid of exact T ranges
def test_n3_within_10_percent_of_brute_force():
    design = UDEDesign(
        IntervalPlant([0.0] * 3, [-16.15, -5.5, -8.74], [2.27, 18.38, 13.08]), ReferenceModel([4.09, 8.56, 5.32])
    )
    result = synthesize(design, k_bound=11.57, alpha=0)
    assert_exact_supremum(result)
    assert result.T >= 0.90 * brute_force(design, 11.57, 7)


def test_sos_continuation_alone_gives_a_verified_design():
    result = synthesize(SOFT, k_bound=20.0, alpha=0, polish=False)
    assert_exact_supremum(result)
    assert result.certificate_min_eigenvalue > 0 and result.solves > 0


def test_iteration_limit_still_returns_a_verified_design():
    result = synthesize(SOFT, k_bound=20.0, alpha=0, max_solves=1, polish=False)
    assert result.status == "iteration_limit"
    assert_exact_supremum(result)


def test_paper_servo_needs_no_gain():
    # K = 0 already admits every T > 0 on the paper's box (issue 3: no upper bound on T).
    result = synthesize(example("servo"), k_bound=5.0, alpha=0)
    assert result.status == "unbounded" and result.T is None and result.k == (0.0, 0.0)
    assert old_keys(result.to_dict()) == {"k": [0.0, 0.0], "T": None, "robustly_stable": True, "status": "unbounded"}
    assert admissible_T(result.design).T_max is None


def test_k_and_T_of_the_input_are_ignored():
    # the same problem twice (the input's k and T are replaced before anything is built): the solver
    # gets the same floats in the same order, so the answers are the same to the bit
    a = synthesize(SOFT, k_bound=5.0)
    b = synthesize(SOFT.with_k((3.0, -4.0)).with_T(0.7), k_bound=5.0)
    assert a.k == b.k and a.T == b.T


# ----------------------------------------------------------------------------
# decay rate
# ----------------------------------------------------------------------------


def test_first_order_decay_rate_matches_closed_form():
    # x' = f x + u (example "first-order"): Pc = T s^2 + (1 + T(b + f)) s + b, b = 1 + k,
    # f in [-2, -0.5].  Shifted by alpha = 10 it is T s^2 + (1 + T(b + f - 20)) s
    # + (b - 10 + T(100 - 10(b + f))); degree 2, so Hurwitz iff both are positive at both
    # ends of f: T < 1/(22 - b) and T < (b - 10)/(10 b - 105).  Equal at
    # b^2 - 22 b + 115 = 0, b = 11 + sqrt(6): T* = 1/(11 - sqrt(6)), k* = 10 + sqrt(6).
    result = synthesize(example("first-order"), k_bound=100.0, alpha=10.0)
    t_star = 1 / (11 - math.sqrt(6))
    assert result.status == "converged"
    assert 0.99 * t_star <= result.T <= t_star * (1 + 1e-9)
    assert abs(result.k[0] - (10 + math.sqrt(6))) < 0.1
    assert result.decay_rate >= 10.0 and decay_rate(result.design) >= 10.0
    assert_exact_supremum(result)


def test_softened_servo_decay_rate():
    result = synthesize(SOFT, k_bound=20.0, alpha=1.0)
    assert_exact_supremum(result)
    assert decay_rate(result.design) >= 1.0
    assert result.T < synthesize(SOFT, k_bound=20.0, alpha=0).T  # a decay rate costs filter bandwidth


def test_infeasible_decay_rate_is_a_status():
    # f = 0 lies in the box, where Pc = (1 + T s)(Pm + Pk): Pm + Pk = s^2 + (10 + k2) s + (25 + k1)
    # needs its roots left of -10 for every T, i.e. s^2 + (k2 - 10) s + (25 + k1 - 10 k2) Hurwitz:
    # k2 > 10 and k1 > 10 k2 - 25 > 75.  No |k_i| <= 20 does it.
    result = synthesize(SOFT, k_bound=20.0, alpha=10.0)
    assert result.status == "infeasible" and not result.robustly_stable
    assert result.k is None and result.T is None and result.design is None
    assert old_keys(result.to_dict()) == {"k": None, "T": None, "robustly_stable": False, "status": "infeasible"}
    assert "-10" in result.message


# ----------------------------------------------------------------------------
# solver trouble, input errors, the result
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("status", ["solver_error", "optimal_inaccurate"])
def test_failed_solves_are_statuses_with_the_message(monkeypatch, status):
    def fail(self, maps, lo, hi):
        return status, None, None, None, 0.0, f"Clarabel: injected {status}"

    monkeypatch.setattr(_sos.SOSProgram, "solve", fail)
    result = synthesize(SOFT, k_bound=20.0, alpha=10.0)
    assert result.status == ("solver_error" if status == "solver_error" else "inaccurate")
    assert f"injected {status}" in result.message and not result.robustly_stable
    # Solver failures after a design exists are noted, the design is still verified exactly.
    found = synthesize(SOFT, k_bound=20.0)
    assert found.robustly_stable and f"injected {status}" in found.message
    assert check_design(found.design).robustly_stable


def test_the_program_really_calls_clarabel():
    prog = _sos.SOSProgram(3, 2, 1)
    d = np.array([25.0, 10.0 + 25 * 0.1, 1.0 + 1.0, 0.1])  # (1 + 0.1 s)(s^2 + 10 s + 25)
    A = np.array([[1.0, 0.0], [0.1, 1.0], [0.0, 0.1], [0.0, 0.0]])
    b = d - A @ np.zeros(2)
    status, k, eps, eig, seconds, message = prog.solve([_sos.normalised_map(A, b, d, None)], [-1, -1], [1, 1])
    assert status == "optimal" and eps > 0 and eig > 0 and message == "Clarabel: optimal"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"k_bound": 0.0}, "k_bound"),
        ({"k_bound": -1.0}, "k_bound"),
        ({"k_bound": [1.0, 2.0, 3.0]}, "k_bound"),
        ({"k_bound": "big"}, "k_bound"),
        ({"k_bound": 1.0, "alpha": -0.5}, "alpha"),
        ({"k_bound": 1.0, "alpha": float("nan")}, "alpha"),
        ({"k_bound": 1.0, "rel_tol": 2.0}, "rel_tol"),
        ({"k_bound": 1.0, "backoff": 0.0}, "backoff"),
        ({"k_bound": 1.0, "max_solves": 0}, "max_solves"),
        ({"k_bound": 1.0, "zeta": 1.0}, "zeta"),
        ({"k_bound": 1.0, "zeta": -0.1}, "zeta"),
        ({"k_bound": 1.0, "zeta": "damped"}, "zeta"),
        ({"k_bound": 1.0, "alpha": "fast"}, "alpha"),
    ],
)
def test_bad_arguments_raise_spec_error(kwargs, field):
    with pytest.raises(SpecError) as info:
        synthesize(SOFT, **kwargs)
    assert info.value.field == field


def test_not_a_design():
    with pytest.raises(SpecError, match="UDEDesign"):
        synthesize(example("bck-6.1"), k_bound=1.0)


def test_result_is_frozen_and_reports():
    result = synthesize(SOFT, k_bound=[5.0, 8.0])
    assert isinstance(result, SynthesisResult) and result.k_bound == (5.0, 8.0)
    with pytest.raises(AttributeError):
        result.T = 1.0
    full = result.to_dict(full=True)
    assert set(result.to_dict()) == set(OLD_KEYS) | NEW_KEYS
    assert full["admissible_T"] == [list(p) for p in result.admissible_T] and full["solves"] == result.solves
    json.dumps(full)
    text = result.report()
    assert "Pc(s) with these gains" in text and "T*s**3" in text and "P22" in text
    assert "Pc(s)" not in result.report(symbolic=False)


# ----------------------------------------------------------------------------
# the pieces, against independent computations
# ----------------------------------------------------------------------------


@settings(max_examples=30)
@given(st.lists(st.floats(-3, 3), min_size=2, max_size=6), st.lists(st.floats(-3, 3), min_size=2, max_size=6),
       st.floats(0, 2))
def test_pairing_and_shift_matrices(p, d, alpha):
    m = min(len(p), len(d)) - 1
    p, d = np.array(p[: m + 1]), np.array(d[: m + 1])
    w = np.linspace(-2, 2, 7)
    pv = np.polynomial.polynomial.polyval
    r = _sos.pairing_matrix(d) @ p
    assert np.allclose(pv(w**2, r), np.real(pv(1j * w, p) * pv(-1j * w, d)), atol=1e-8 * (1 + np.abs(r).sum() * 100))
    shifted = _sos.shift_matrix(m, alpha) @ p
    assert np.allclose(pv(w, shifted), pv(w - alpha, p), atol=1e-9 * (1 + np.abs(shifted).sum() * 100))


designs = st.builds(
    lambda n, roots, lo, width, k: UDEDesign(
        IntervalPlant([0.0] * n, lo[:n], [a + b for a, b in zip(lo[:n], width[:n])]),
        ReferenceModel(list(np.poly([-r for r in roots[:n]])[::-1][:-1])),
        k[:n],
    ),
    st.integers(1, 3),
    st.lists(st.floats(0.3, 4), min_size=3, max_size=3),
    st.lists(st.floats(-40, 5), min_size=3, max_size=3),
    st.lists(st.floats(0, 30), min_size=3, max_size=3),
    st.lists(st.floats(-5, 5), min_size=3, max_size=3),
)


@settings(max_examples=40)
@given(designs)
def test_float_guide_agrees_with_exact_admissible_T(design):
    guide = _tsets.vertex_t_intervals(design)
    exact = admissible_T(design).intervals
    assert len(guide) == len(exact)
    for (a, b), (c, d) in zip(guide, exact):
        assert math.isclose(a, c, rel_tol=1e-6, abs_tol=1e-12)
        assert (b is None) == (d is None) and (b is None or math.isclose(b, d, rel_tol=1e-6))


@pytest.mark.slow  # a synthesis per example
@settings(max_examples=12)
@given(designs, st.floats(0.5, 5))
def test_returned_designs_always_pass_the_exact_test(design, kb):
    result = synthesize(design, k_bound=kb)
    assert result.status in _result.STATUSES
    if result.robustly_stable:
        assert_exact_supremum(result)
    else:
        assert result.k is None and result.status in ("infeasible", "solver_error", "inaccurate")


# ----------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_synthesize_json(capsys, tmp_path):
    spec = tmp_path / "soft.toml"
    spec.write_text(SOFT_TOML)
    code, out, err = run(capsys, str(spec), "--synthesize", "--k-bound", "20", "--json")
    data = json.loads(out)
    # the default decay rate (2.5) is met, but the family is slower than the reference model (5): a warning
    assert code == 0 and err.count("\n") == 1 and "warning: the family decays at rate" in err
    assert "slower than the reference model (rate 5)" in err
    assert set(data) == set(OLD_KEYS) | NEW_KEYS
    assert data["alpha_required"] == 2.5 and data["alpha_default"] is True and data["decay_rate"] >= 2.5
    assert data["robustly_stable"] is True and data["status"] == "converged"
    # what the synthesis guarantees for the gains the CLI returned (another solver release may return
    # other gains): the exact verdict and decay rate at T_design = T / 1.1, T the end of the exact set
    # where the decay rate holds, and the same T as the API to the continuation's tolerance 1e-3
    from kharitonov_ude.synthesis._requirement import decay_T_set, widest_interval

    designed = SOFT.with_k(tuple(data["k"]))
    assert check_design(designed.with_T(data["T_design"])).robustly_stable
    assert decay_rate(designed.with_T(data["T_design"])) >= 2.5
    assert data["requirement_T"] == [list(iv) for iv in decay_T_set(designed, 2.5)] and data["requirement_T_exact"]
    assert widest_interval(decay_T_set(designed, 2.5))[1] == data["T"] == pytest.approx(data["T_design"] * 1.1)
    assert data["T"] == pytest.approx(synthesize(SOFT, k_bound=20.0).T, rel=1e-3)


def test_cli_synthesize_text_and_unbounded(capsys):
    code, out, _ = run(capsys, "--example", "servo", "--synthesize", "--k-bound", "5", "--alpha", "0")
    assert code == 0 and "T sup = unbounded" in out and "every T > 0 is admissible" in out
    code, out, _ = run(capsys, "--example", "servo", "--synthesize", "--json", "--alpha", "0")
    assert code == 0 and json.loads(out)["T"] is None


def test_cli_infeasible_exits_1(capsys, tmp_path):
    spec = tmp_path / "soft.toml"
    spec.write_text(SOFT_TOML)
    code, out, err = run(capsys, str(spec), "--synthesize", "--k-bound", "20", "--alpha", "10", "--json")
    assert code == 1
    assert old_keys(json.loads(out)) == {"k": None, "T": None, "robustly_stable": False, "status": "infeasible"}
    assert err.count("\n") == 1 and "infeasible" in err
    code, out, _ = run(capsys, str(spec), "--synthesize", "--k-bound", "20", "--alpha", "10")
    assert code == 1 and "status: infeasible" in out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--example", "servo", "--synthesize", "--k-bound", "0"], "--k-bound: expected a gain bound > 0"),
        (["--example", "servo", "--synthesize", "--k-bound", "lots"], "--k-bound"),
        (["--example", "servo", "--synthesize", "--k-bound", "inf"], "finite"),
        (["--example", "servo", "--synthesize", "--alpha", "-1"], "--alpha: expected a decay rate >= 0"),
        (["--example", "servo", "--synthesize", "--zeta", "1.5"], "--zeta: expected a damping ratio in [0, 1)"),
        (["--example", "servo", "--zeta", "0.5"], "need --synthesize"),
        (["--example", "servo", "--k-bound", "3"], "need --synthesize"),
        (["--example", "servo", "--synthesize", "--samples", "10"], "--samples"),
        (["--example", "bck-6.1", "--synthesize"], "needs a UDE design"),
    ],
)
def test_cli_bad_input_exit_2(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert words in err and err.count("\n") == 1 and "Traceback" not in err
