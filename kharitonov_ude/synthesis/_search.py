"""The search over gains and ``T``: start, certified SOS continuation, polish.

The float guides of :mod:`._tsets` propose; the exact tests here decide each
step (the paper's vertex test, and with ``alpha`` the exact decay-rate test).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz, is_hurwitz_batch, root_counts_exact
from ._sos import SOSProgram, normalised_map, shift_matrix
from ._tsets import bisect, box_edges, edges_ok_float, interval_containing, t_intervals

__all__ = ["Search", "shift_exact", "hurwitz_shifted", "decay_ok_exact"]


def shift_exact(coeffs, alpha: float) -> list[Fraction]:
    """``p(s - alpha)`` on the rationals the floats represent."""
    a = Fraction(alpha)
    p = [Fraction(c) for c in coeffs]
    m = len(p) - 1
    return [sum((math.comb(j, i) * (-a) ** (j - i) * p[j] for j in range(i, m + 1)), Fraction(0)) for i in range(m + 1)]


def hurwitz_shifted(coeffs, alpha: float) -> bool:
    """Exact: every root of ``coeffs`` has real part < ``-alpha``."""
    if not alpha:
        return is_hurwitz(coeffs)
    lhp, _, _ = root_counts_exact(shift_exact(coeffs, alpha))
    return lhp == len(coeffs) - 1



def decay_ok_exact(design: UDEDesign, T: float, alpha: float) -> bool:
    """Exact: every member at ``T`` has its roots at real part < ``-alpha``.

    The edge theorem with Bialas' segment test, exact when the float test is
    in doubt: the predicate whose bisection in ``alpha`` is
    :func:`kharitonov_ude.decay_rate` (one evaluation instead of a bisection).
    """
    from ..analysis._margins import decays_faster_than

    return bool(decays_faster_than(design.with_T(T), alpha))



class Search:
    """State of one synthesis: the programs, the counters, the guides."""

    def __init__(self, design: UDEDesign, kb: np.ndarray, alpha: float | None, max_solves: int):
        self.design = design
        self.n = n = design.n
        self.kb = kb
        self.alpha = alpha
        self.max_solves = max_solves
        self.solves = 0
        self.solver_time = 0.0
        self.failures: dict[str, str] = {}
        self.zero = design.with_k((0.0,) * n)
        if alpha is None:
            # the theorem's four vertices (n = 1 repeats two of them)
            fs = list(dict.fromkeys(design.vertex_f().values()))
            self.S = None
        else:
            # decay rate: all corners, one common central polynomial
            fs = list(design.plant.corners())
            self.S = shift_matrix(n + 1, alpha)
            self.edges = box_edges(n)
        self.fs = [np.array(f) for f in fs]
        self.centre = (np.array(design.plant.f_lower) + np.array(design.plant.f_upper)) / 2
        self._program = None

    # -- polynomials ---------------------------------------------------------
    def gains(self, k) -> UDEDesign:
        return self.design.with_k(tuple(float(x) for x in k))

    def affine(self, T: float):
        """``A, [b_j]``: polynomial ``j`` at this ``T`` is ``A k + b_j``."""
        n = self.n
        A = np.zeros((n + 2, n))
        for i in range(n):
            A[i, i] += 1.0  # k_i enters D_i ...
            A[i + 1, i] += T  # ... and T s D
        return A, [np.array(self.zero.pc(f, T)) for f in self.fs]

    def centrals(self, k, T: float):
        """Central polynomials from the design ``(k, T)``: its own vertex
        polynomials, or with ``alpha`` the shifted centre member for all corners."""
        d = self.gains(k)
        if self.alpha is None:
            return [np.array(d.pc(f, T)) for f in self.fs]
        return [self.S @ np.array(d.pc(self.centre, T))] * len(self.fs)

    # -- SDP -------------------------------------------------------------------
    def sdp(self, T: float, centrals, lo=None, hi=None):
        """Max-slack gains at ``T``; ``(k, eps, min_eig)`` or None (infeasible or failed)."""
        if self._program is None:
            self._program = SOSProgram(self.n + 1, self.n, len(self.fs))
        A, bs = self.affine(T)
        maps = [normalised_map(A, b, dc, self.S) for b, dc in zip(bs, centrals)]
        lo = -self.kb if lo is None else lo
        hi = self.kb if hi is None else hi
        status, k, eps, eig, seconds, message = self._program.solve(maps, lo, hi)
        return self._record(status, k, eps, eig, seconds, message, lo, hi)

    def _record(self, status, k, eps, eig, seconds, message, lo, hi):
        self.solves += 1
        self.solver_time += seconds
        if status != "optimal":
            self.failures[status] = message
        if k is None or eps <= 1e-10:
            return None
        return np.clip(k, lo, hi), eps, eig

    # -- exact test and guides ---------------------------------------------------
    def stable(self, k, T: float) -> bool:
        """Exact verdict for ``(k, T)`` (with ``alpha``: also the decay rate)."""
        d = self.gains(k)
        # the paper's theorem, as in check_design (without its warnings, once per step)
        if not is_hurwitz_batch(np.array(list(d.vertex_polynomials(T).values()))).all():
            return False
        return self.alpha is None or decay_ok_exact(d, T, self.alpha)

    def pairs(self, k):
        """``(D_j, N_j)``: polynomial ``j`` is ``D_j + T N_j`` (shifted with ``alpha``)."""
        D = np.concatenate([np.array(self.gains(k).pm_plus_pk), [0.0]])
        out = []
        for f in self.fs:
            N = np.concatenate([[0.0], D[:-1] + np.concatenate([f, [0.0]])])
            out.append((D, N) if self.S is None else (self.S @ D, self.S @ N))
        return out

    def tau(self, k, T: float) -> float | None:
        """Supremum of the admissible interval at ``k`` containing ``T`` (float
        guide; 0 when ``T`` is not admissible, None when unbounded)."""
        iv = interval_containing(t_intervals(self.pairs(k)), T)
        if iv is None:
            return 0.0
        hi = iv[1]
        if self.alpha is None:
            return hi
        # corners are fine on (lo, hi); edges must be checked too
        d = self.gains(k)
        corners = np.array([tuple(f) for f in self.fs])
        S = self.S

        def ok(t):
            P = d.pc_batch(corners, t) @ S.T
            return edges_ok_float(P, self.edges)

        if not ok(T):
            return 0.0
        if hi is None:  # pragma: no cover - alpha > 0: a root tends to 0 as T grows
            return None
        grid = T * (hi / T) ** (np.arange(1, 9) / 8.0)
        grid[-1] = hi * (1 - 1e-9)
        last = T
        for t in grid:
            if not ok(t):
                return bisect(ok, last, t)
            last = t
        return hi

    # -- phase 1 -----------------------------------------------------------------
    def start(self):
        """Gains with ``Pm + Pk`` Hurwitz (roots left of ``-alpha``) and a ``T`` that works.

        For small ``T`` the roots of ``Pc`` tend to those of ``Pm + Pk`` and one
        near ``-1/T``, so a small enough ``T`` then works.  Tried in turn:
        ``K = 0``, an SOS program on ``Pm + Pk``, the corners of the gain box.
        """
        am = np.array(self.design.reference.am)
        if self.small_T_ok(np.zeros(self.n)):
            candidates = [np.zeros(self.n)]
        else:
            k0 = self._start_sdp(am, self.alpha or 0.0)
            candidates = ([] if k0 is None else [k0]) + [k for k in self.seeds() if self.small_T_ok(k)]
        for k in candidates:
            T = self.first_T(k)
            if T is not None:
                return k, T
        return None

    def small_T_ok(self, k) -> bool:
        """``Pm + Pk`` has its roots left of ``-alpha`` (with 1% to spare), exactly."""
        D = tuple(np.array(self.design.reference.am) + k) + (1.0,)
        return hurwitz_shifted(D, (self.alpha or 0.0) * 1.01)

    def first_T(self, k, exact: bool = True):
        """A small ``T`` that works at ``k``: from a scale guess down until the
        exact test passes, or (``exact=False``) half the end of the guide's
        first interval."""
        D = np.concatenate([np.array(self.design.reference.am) + k, [1.0]])
        rho = max(float(np.max(np.abs(np.roots(D[::-1])))), self.alpha or 0.0, 1e-12)
        if not exact:
            iv = t_intervals(self.pairs(k))
            if not iv or iv[0][0] != 0:
                return None
            return 1.0 / rho if iv[0][1] is None else iv[0][1] / 2
        T = 1.0 / rho
        for _ in range(60):
            if self.stable(k, T):
                return T
            T /= 2
        return None

    def _start_sdp(self, am, alpha):
        """Gains making ``Pm + Pk`` have its roots left of ``-alpha``: SOS on
        ``D(s - alpha)`` with central polynomials ``(s + c)^n``."""
        n = self.n
        prog = SOSProgram(n, n, 1)
        A = np.vstack([np.eye(n), np.zeros((1, n))])
        b = np.concatenate([am, [1.0]])
        S = shift_matrix(n, alpha) if alpha else None
        scale = max(abs(am[0]) ** (1.0 / n), 1.0, alpha)
        for factor in (1.5, 3.0, 1.1, 6.0, 12.0, 0.5):
            d = np.polynomial.polynomial.polypow([scale * factor, 1.0], n)  # (s + c)^n after the shift
            for _ in range(4):
                got = self._record(*prog.solve([normalised_map(A, b, d, S)], -self.kb, self.kb), -self.kb, self.kb)
                if got is None:
                    break
                k = got[0]
                coeffs = tuple(am + k) + (1.0,)
                if hurwitz_shifted(coeffs, alpha * 1.01):
                    return k
                d = np.array(shift_exact(coeffs, alpha), dtype=float) if alpha else np.array(coeffs)
        return None

    # -- phase 2: certified continuation in T ------------------------------------
    def continuation(self, k, Tc, rel_tol):
        """From a verified ``(k, Tc)``: SOS steps to ``tau (1 + gamma)``; returns ``(k, Tc, eig, status)``."""
        eig = None
        tau = self.tau(k, Tc)
        gamma = 1.0
        while True:
            if tau is None:
                return k, Tc, eig, "unbounded"
            if gamma < rel_tol or tau <= Tc:  # tau < Tc: the float guide disagrees at a boundary
                return k, Tc, eig, "converged"
            if self.solves >= self.max_solves:
                return k, Tc, eig, "iteration_limit"
            T_t = tau * (1 + gamma)
            got = self.sdp(T_t, self.centrals(k, max(tau / (1 + gamma), Tc)))
            if got is not None and self.stable(got[0], T_t):
                k, Tc, eig = got[0], T_t, got[2]
                again = self.sdp(Tc, self.centrals(k, Tc))  # re-centre at the new T
                if again is not None and self.stable(again[0], Tc):
                    k, eig = again[0], again[2]
                tau = self.tau(k, Tc)
                gamma = min(2 * gamma, 1.0)
            else:
                gamma /= 2

    # -- phase 3: polish on the exact T supremum -----------------------------------
    def polish(self, k, Tc, tau, max_evals=2000):
        """Pattern search of ``tau(k)`` in the gain box (the SOS approximation
        is conservative near the boundary; the guide is not)."""
        step = self.kb / 4
        evals = 0
        while tau is not None and np.max(step / self.kb) > 1e-4 and evals < max_evals:
            improved = False
            for i in range(self.n):
                for sign in (1.0, -1.0):
                    trial = k.copy()
                    trial[i] = np.clip(trial[i] + sign * step[i], -self.kb[i], self.kb[i])
                    if trial[i] == k[i]:
                        continue
                    evals += 1
                    t = self.tau(trial, Tc)
                    if t is None or t > tau * (1 + 1e-12):
                        k, tau, improved = trial, t, True
                        break
                if tau is None:
                    break
            if not improved:
                step = step / 2
        return k, tau

    def seeds(self, limit=64):
        """Candidate gains: the corners of the gain box (all up to n = 6)."""
        n = self.n
        if 2**n <= limit:
            signs = np.array([[1.0 if c >> i & 1 else -1.0 for i in range(n)] for c in range(2**n)])
        else:
            signs = np.random.default_rng(0).choice([-1.0, 1.0], size=(limit, n))
        return [s * self.kb for s in signs]

