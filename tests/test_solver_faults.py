"""Solver faults in the gain synthesis: a status with the solver's message, never an
exception, and never a design that the exact test has not passed.

``tests/test_synthesis.py`` replaces the package's own ``SOSProgram.solve``; here the
fault is injected one level lower, in ``cvxpy.Problem.solve`` (what Clarabel answers
through cvxpy): exceptions, every failure status cvxpy knows, inaccurate solutions,
NaN values and a "lying" solver whose optimal gains are destabilising.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

from kharitonov_ude import IntervalPlant, ReferenceModel, UDEDesign, check_design, synthesize
from kharitonov_ude.synthesis._result import STATUSES
from kharitonov_ude.cli._cli import main
from kharitonov_ude.stability._routh import root_counts_exact

REAL_SOLVE = cp.Problem.solve
#: The JSON keys --synthesize has always had (new ones are added beside them).
OLD_KEYS = ("k", "T", "robustly_stable", "status")

# UNSTABLE_PM's reference model is not Hurwitz on purpose: its KharitonovWarning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")

# The paper's servo with a softened spring box (as in tests/test_synthesis.py): K = 0 limits T,
# so the search has to solve semidefinite programs to do better.
SOFT = UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -15.0], [425.0, 25.0], 2500.0), ReferenceModel([25.0, 10.0], 25.0))
# A reference model that is not Hurwitz: the start itself needs an SDP (for Pm + Pk).
UNSTABLE_PM = UDEDesign(IntervalPlant([0.0, 0.0], [0.0, 0.0], [4.0, 2.0]), ReferenceModel([-1.0, -1.0], 1.0))


def exactly_verified(result) -> bool:
    """The returned design passes the exact vertex test, recomputed here from scratch."""
    d = result.design
    polys = d.vertex_polynomials(result.T_design).values()
    return all(root_counts_exact(list(p))[0] == len(p) - 1 for p in polys)


def assert_honest(result, allowed_without_design):
    assert result.status in STATUSES
    if result.robustly_stable:
        assert result.design is not None and result.k == result.design.k
        assert exactly_verified(result)
        assert check_design(result.design).robustly_stable
    else:
        assert result.status in allowed_without_design
        assert result.k is None and result.T is None and result.design is None and result.T_design is None
        data = result.to_dict()
        assert {key: data[key] for key in OLD_KEYS} == {"k": None, "T": None, "robustly_stable": False,
                                                         "status": result.status}
        assert data["decay_rate"] is None and data["damping_ratio"] is None


def _variables(problem):
    return {v.name(): v for v in problem.variables()}


def patch_solve(monkeypatch, fault):
    """Replace cvxpy.Problem.solve by ``fault(problem, real_solve)``; count the calls."""
    calls = []

    def solve(self, *args, **kwargs):
        calls.append(kwargs.get("solver"))
        return fault(self, lambda: REAL_SOLVE(self, *args, **kwargs))

    monkeypatch.setattr(cp.Problem, "solve", solve)
    return calls


CLARABEL_MESSAGE = "Solver 'CLARABEL' failed. Try another solver, or solve with verbose=True for more information."


def raise_solver_error(problem, real):
    raise cp.error.SolverError(CLARABEL_MESSAGE)


def test_solver_exception_is_a_status_with_its_message(monkeypatch):
    calls = patch_solve(monkeypatch, raise_solver_error)
    # |k_i| <= 0.5 cannot make Pm + Pk = s^2 + (k2 - 1) s + (k1 - 1) Hurwitz: no design exists, and
    # with a failing solver the search cannot tell that from trouble: a solver_error, not "infeasible".
    result = synthesize(UNSTABLE_PM, k_bound=0.5)
    assert calls and set(calls) == {cp.CLARABEL}
    assert_honest(result, {"solver_error"})
    assert result.status == "solver_error" and CLARABEL_MESSAGE in result.message
    # K = 0 and the gain-box corners are verified exactly without any SDP: a design is still
    # returned where one of them works, with the solver failures reported beside it.
    for design in (SOFT, UNSTABLE_PM):
        result = synthesize(design, k_bound=20.0)
        assert_honest(result, {"solver_error"})
        assert result.robustly_stable and CLARABEL_MESSAGE in result.message


def test_the_same_request_with_a_working_solver_is_infeasible():
    assert synthesize(UNSTABLE_PM, k_bound=0.5).status == "infeasible"


@pytest.mark.parametrize(
    "status, expected",
    [
        (cp.SOLVER_ERROR, "solver_error"),
        (cp.USER_LIMIT, "solver_error"),
        (cp.UNBOUNDED, "solver_error"),
        (cp.UNBOUNDED_INACCURATE, "inaccurate"),
        (cp.INFEASIBLE_INACCURATE, "infeasible"),
        (cp.INFEASIBLE, "infeasible"),
    ],
)
def test_failure_statuses_without_values(monkeypatch, status, expected):
    def fail(problem, real):
        problem._status = status
        for v in problem.variables():
            v.value = None
        return None

    patch_solve(monkeypatch, fail)
    result = synthesize(UNSTABLE_PM, k_bound=0.5)
    assert_honest(result, {expected})
    assert result.status == expected
    if expected != "infeasible":
        assert f"Clarabel: {status}" in result.message


def test_inaccurate_solutions_are_only_used_after_the_exact_test(monkeypatch):
    def inaccurate(problem, real):
        value = real()
        problem._status = cp.OPTIMAL_INACCURATE
        return value

    patch_solve(monkeypatch, inaccurate)
    result = synthesize(UNSTABLE_PM, k_bound=20.0)
    assert_honest(result, {"inaccurate"})
    assert result.robustly_stable  # the inaccurate gains happened to be good: verified exactly
    assert "optimal_inaccurate" in result.message


def test_nan_values_from_the_solver_are_a_status(monkeypatch):
    def nan(problem, real):
        value = real()
        for v in problem.variables():
            if v.value is not None:  # as cvxpy stores a solver's answer (the setter refuses nan)
                v.save_value(np.full(v.shape, np.nan))
        return value

    patch_solve(monkeypatch, nan)
    for kb in (0.5, 20.0):
        result = synthesize(UNSTABLE_PM, k_bound=kb)  # must not raise on k = nan
        assert_honest(result, {"solver_error"})
        assert "Clarabel: optimal with non-finite values" in result.message
    assert not synthesize(UNSTABLE_PM, k_bound=0.5).robustly_stable


def test_a_lying_solver_never_yields_an_unverified_design(monkeypatch):
    """Status optimal, a large slack, and gains that make Pm + Pk unstable."""

    def lie(problem, real):
        value = real()
        variables = [v for v in problem.variables() if v.ndim == 1]  # the gain vector k
        for v in variables:
            v.value = np.full(v.shape, -5.0)  # Pm + Pk = s^2 - 6 s - 6: not Hurwitz
        problem._status = cp.OPTIMAL
        return value

    patch_solve(monkeypatch, lie)
    for design in (UNSTABLE_PM, SOFT):
        result = synthesize(design, k_bound=20.0)
        assert_honest(result, {"infeasible", "solver_error", "inaccurate"})
        if result.robustly_stable:
            assert result.k != (-5.0, -5.0)


def test_intermittent_failures_still_give_a_verified_design_or_a_status(monkeypatch):
    count = {"n": 0}

    def every_other(problem, real):
        count["n"] += 1
        if count["n"] % 2:
            raise cp.error.SolverError(CLARABEL_MESSAGE)
        return real()

    patch_solve(monkeypatch, every_other)
    result = synthesize(SOFT, k_bound=20.0)
    assert_honest(result, {"solver_error"})
    assert CLARABEL_MESSAGE in result.message


def test_cli_reports_the_solver_status_and_exits_1(monkeypatch, tmp_path, capsys):
    spec = tmp_path / "bad-pm.toml"
    spec.write_text(
        "[plant]\na = [0.0, 0.0]\nf_lower = [0.0, 0.0]\nf_upper = [4.0, 2.0]\n"
        "[reference]\nam = [-1.0, -1.0]\nbm = 1.0\n"
    )
    patch_solve(monkeypatch, raise_solver_error)
    assert main([str(spec), "--synthesize", "--k-bound", "0.5", "--json"]) == 1
    out, err = capsys.readouterr()
    assert '"status": "solver_error"' in out and '"robustly_stable": false' in out
    assert err.splitlines() == [f"kharitonov-check: solver_error: Clarabel: {CLARABEL_MESSAGE}"]
    # With room for the gains a design is verified exactly despite the solver; the design
    # warning (Pm is not Hurwitz) is one line, printed once, not in Python's warning format.
    assert main([str(spec), "--synthesize", "--k-bound", "20", "--json"]) == 0
    out, err = capsys.readouterr()
    assert '"robustly_stable": true' in out
    assert err.splitlines() == [
        "kharitonov-check: warning: reference.am: Pm(s) is not Hurwitz, so the reference model bm/Pm is "
        "unstable and Y/C of eq. (18) is unstable whatever the verdict on Pc"
    ]
