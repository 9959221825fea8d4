"""The Henrion-Sebek-Kucera certificate: a sum-of-squares (Gram matrix) program linear in the gains.

For a Hurwitz *central* polynomial ``d`` of degree ``m``,
``Re[p(jw) d(-jw)] > 0`` for all real ``w`` implies that ``p`` is Hurwitz
(Henrion, Sebek & Kucera, IEEE TAC 48(7), 2003).  ``Re[p(jw) d(-jw)] = r(w^2)``
with ``r`` of degree ``m`` in ``x = w^2``, linear in ``p``; ``r > 0`` on
``x >= 0`` is ``r = s0(x) + x s1(x)`` with Gram matrices ``Q0, Q1 >= eps I``.
All coefficients lowest power first.  cvxpy is imported only when a program
is built.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["shift_matrix", "pairing_matrix", "normalised_map", "SOSProgram"]


def shift_matrix(m: int, alpha: float) -> np.ndarray:
    """``S`` with ``S @ p`` the coefficients of ``p(s - alpha)`` (degree ``m``)."""
    S = np.zeros((m + 1, m + 1))
    for j in range(m + 1):
        for i in range(j + 1):
            S[i, j] = math.comb(j, i) * (-alpha) ** (j - i)
    return S


def pairing_matrix(d: np.ndarray) -> np.ndarray:
    """``R`` with ``R @ p`` the coefficients in ``x = w^2`` of ``Re[p(jw) d(-jw)]``.

    ``Re[(jw)^i (-jw)^k] = (-1)^((i-k)/2) w^(i+k)`` for even ``i - k``, else 0.
    """
    m = len(d) - 1
    R = np.zeros((m + 1, m + 1))
    for t in range(m + 1):
        for i in range(m + 1):
            k = 2 * t - i
            if 0 <= k <= m:
                R[t, i] = (-1) ** ((i - k) // 2) * d[k]
    return R



class SOSProgram:
    """``max eps`` s.t. ``lo <= k <= hi`` and, for each polynomial ``j``,
    ``M_j k + c_j = r_j = s0_j + x s1_j`` with Gram matrices ``>= eps I``.

    ``M_j, c_j, lo, hi`` are cvxpy parameters, so the program is compiled
    once and re-solved with new central polynomials, a new ``T`` or fixed gains.
    """

    def __init__(self, m: int, nk: int, count: int):
        import cvxpy as cp

        self.cp = cp
        a, b = m // 2, (m - 1) // 2
        self.k = cp.Variable(nk)
        self.eps = cp.Variable()
        self.lo = cp.Parameter(nk)
        self.hi = cp.Parameter(nk)
        self.M = [cp.Parameter((m + 1, nk)) for _ in range(count)]
        self.c = [cp.Parameter(m + 1) for _ in range(count)]
        C0 = np.zeros((m + 1, (a + 1) ** 2))
        for i in range(a + 1):
            for j in range(a + 1):
                C0[i + j, i + (a + 1) * j] = 1.0  # column-major vec
        C1 = np.zeros((m + 1, (b + 1) ** 2))
        for i in range(b + 1):
            for j in range(b + 1):
                C1[i + j + 1, i + (b + 1) * j] = 1.0
        cons = [self.k <= self.hi, self.k >= self.lo]
        self.grams = []
        for M, c in zip(self.M, self.c):
            Q0 = cp.Variable((a + 1, a + 1), symmetric=True)
            Q1 = cp.Variable((b + 1, b + 1), symmetric=True)
            self.grams += [Q0, Q1]
            cons += [
                Q0 - self.eps * np.eye(a + 1) >> 0,
                Q1 - self.eps * np.eye(b + 1) >> 0,
                C0 @ cp.vec(Q0, order="F") + C1 @ cp.vec(Q1, order="F") == M @ self.k + c,
            ]
        self.problem = cp.Problem(cp.Maximize(self.eps), cons)

    def solve(self, maps, lo, hi):
        """Solve for ``[(M_j, c_j)]`` and gain bounds; returns ``(status, k, eps, min_eig, seconds, message)``."""
        cp = self.cp
        for (M, c), PM, Pc in zip(maps, self.M, self.c):
            PM.value = M
            Pc.value = c
        self.lo.value = np.asarray(lo, dtype=float)
        self.hi.value = np.asarray(hi, dtype=float)
        try:
            self.problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            return "solver_error", None, None, None, 0.0, f"Clarabel: {exc}"
        stats = self.problem.solver_stats
        seconds = float(stats.solve_time or 0.0) if stats is not None else 0.0
        status = self.problem.status
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.k.value is None or self.eps.value is None:
            return status, None, None, None, seconds, f"Clarabel: {status}"
        grams = [Q.value for Q in self.grams]
        values = [self.k.value, self.eps.value, *grams]
        if not all(v is not None and np.all(np.isfinite(v)) for v in values):
            # A nan answer must not reach the next program's parameters (cvxpy would raise).
            return "solver_error", None, None, None, seconds, f"Clarabel: {status} with non-finite values"
        eigs = [float(np.linalg.eigvalsh(Q).min()) for Q in grams]
        message = f"Clarabel: {status}"
        return status, np.asarray(self.k.value, dtype=float), float(self.eps.value), min(eigs), seconds, message


def normalised_map(A: np.ndarray, b: np.ndarray, d: np.ndarray, S: np.ndarray | None):
    """``(M, c)`` with ``M k + c = R(d^) W S (A k + b) / scale``.

    The frequency scaling ``s -> w0 s`` (``w0`` the geometric mean of the
    root moduli of ``d``) and a common scale balance the Gram problem; neither
    changes the half-plane of a root.
    """
    m = len(d) - 1
    w0 = (abs(d[0]) / abs(d[-1])) ** (1.0 / m) if d[0] != 0 else 1.0
    W = w0 ** np.arange(m + 1)
    dh = W * d
    scale = np.linalg.norm(dh)
    dh = dh / scale
    R = pairing_matrix(dh) * (W / scale)[None, :]
    if S is not None:
        R = R @ S
    return R @ A, R @ b

