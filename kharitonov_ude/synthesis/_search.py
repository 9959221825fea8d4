"""The search over gains and ``T``: start, certified SOS continuation, polish.

The search reads the family's exact test set (:mod:`._testset`): every test
polynomial is affine in the gains, so the Henrion-Sebek-Kucera condition,
linear in the polynomial, is imposed at every test point and at both ends of
every test segment (with one central polynomial per segment, so that it holds
along the whole segment); with a decay rate ``alpha`` it is imposed on the
shifted corners of the family's polytope with one common central polynomial
(so it holds on the whole polytope).  The float guides of :mod:`._tsets`
propose; the exact family verdict (and the exact decay-rate test) decides
each step.  A damping requirement ``zeta`` is not in the programs: it is
checked on each candidate with :func:`._performance.damping_ratio`.

A loop in physical parameters (:class:`kharitonov_ude.ParametricUDEDesign`)
is searched the same way on its own test set; a multilinear one (no finite
test set) takes the certificate at every vertex of its box with one common
central polynomial (``alpha = 0``: the identity shift), and its exact verdict
is the mapping theorem's.
"""

from __future__ import annotations

import numpy as np

from ..stability._routh import is_hurwitz_rows  # the package's own arrays: an overflowed row is not Hurwitz
from ._checks import damping_ok, decay_ok_exact, family_stable, filter_loop_ok, hurwitz_shifted, shift_exact
from ._sos import SOSProgram, normalised_map, shift_matrix
from ._testset import test_set
from ._tsets import bisect, edges_ok_float, interval_containing, scan_sup, segments_ok, t_intervals

__all__ = ["Search", "FIRST_T_EXACT_TRIES"]

#: Exact tests of the start: the largest halvings of the scale guess that the float guide passes.
FIRST_T_EXACT_TRIES = 8


class Search:
    """State of one synthesis: the programs, the counters, the guides."""

    def __init__(self, design, kb: np.ndarray, alpha: float | None, max_solves: int,
                 zeta: float | None = None):
        self.design = design
        self.n = design.n
        self.kb = kb
        self.alpha = alpha
        self.zeta = zeta
        self.max_solves = max_solves
        self.solves = 0
        self.solver_time = 0.0
        self.failures: dict[str, str] = {}
        self.tests = ts = test_set(design)
        self.m = ts.degree
        if alpha is None and not ts.hull:
            # every test point and both ends of every test segment, one central polynomial per element
            self.constraints = ts.constraints
            self.S = None
        else:
            # decay rate, or a family known only to lie in the hull of its corners: every corner,
            # one common central polynomial (alpha = 0: the identity shift)
            self.constraints = tuple((c, ()) for c in range(len(ts.corners)))
            self.S = shift_matrix(self.m, alpha or 0.0)
        # the crossing-point T sets apply when Pc = D + T N and the guide tests points only (the
        # corners of a hull do not decide it)
        self.crossings = ts.affine_in_T and not ts.hull and (alpha is not None or not ts.has_segments)
        self._program = None
        self.no_small_T = False  # start gains were found, but no T that the exact test passes

    # -- polynomials ---------------------------------------------------------
    def gains(self, k):
        return self.design.with_k(tuple(float(x) for x in k))

    def affine(self, T: float):
        """``A, [b_j]``: the polynomial of constraint ``j`` at this ``T`` is ``A k + b_j``."""
        A = self.tests.gain_matrix(T)
        zero = np.zeros(self.n)
        P = self.tests.at(zero, T, "corners" if self.S is not None else "ends")
        return A, [P[e] for e, _ in self.constraints]

    def centrals(self, k, T: float):
        """Central polynomials from the design ``(k, T)``: each test point
        itself, each segment's midpoint, or with ``alpha`` the shifted centre
        of the polytope for all corners."""
        if self.S is None:
            return self.tests.centrals(k, T)
        centre = self.tests.at(k, T, "corners").mean(axis=0)
        return [self.S @ centre] * len(self.constraints)

    # -- SDP -------------------------------------------------------------------
    def sdp(self, T: float, centrals, lo=None, hi=None):
        """Max-slack gains at ``T``; ``(k, eps, min_eig)`` or None (infeasible or failed)."""
        if self._program is None:
            self._program = SOSProgram(self.m, self.n, len(self.constraints))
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
        """The exact family verdict at ``(k, T)`` (with ``alpha``: also the
        exact decay rate; with ``zeta``: also the damping ratio)."""
        d = self.gains(k)
        # the exact verdict, as check_design (check) does it, without its warnings (once per step)
        if not family_stable(d, T):
            return False
        if self.alpha is not None and not decay_ok_exact(d, T, self.alpha):
            return False
        return self.zeta is None or damping_ok(d, T, self.zeta)

    def pairs(self, k):
        """``(D_j, N_j)``: polynomial ``j`` is ``D_j + T N_j`` (shifted with ``alpha``)."""
        X = self.tests.in_T(k, "corners" if self.S is not None else "ends")
        if X.shape[1] == 1:
            X = np.concatenate([X, np.zeros_like(X)], axis=1)
        rows = sorted({e for e, _ in self.constraints})
        if self.S is None:
            return [(X[e, 0], X[e, 1]) for e in rows]
        return [(self.S @ X[e, 0], self.S @ X[e, 1]) for e in rows]

    def float_ok(self, k, Ts) -> np.ndarray:
        """Float verdicts at ``(k, t)`` for each ``t`` in ``Ts`` (the guide of :func:`scan_sup`):
        the test points and segments, or with ``alpha`` the shifted polytope."""
        Ts = np.atleast_1d(np.asarray(Ts, dtype=float))
        ts = self.tests
        which = "corners" if self.S is not None else "ends"
        X = ts.in_T(k, which)  # (E, J, m + 1)
        powers = Ts[:, None] ** np.arange(X.shape[1])[None, :]
        P = np.einsum("tj,eji->tei", powers, X)
        if self.S is not None:
            P = P @ self.S.T
        E = P.shape[1]
        ok = is_hurwitz_rows(P.reshape(-1, P.shape[2])).reshape(len(Ts), E)
        out = ok.all(axis=1)
        pairs = ts.edges if self.S is not None else np.array([g for g in ts.groups if len(g) == 2]).reshape(-1, 2)
        idx = np.flatnonzero(out)
        if pairs.size and idx.size:  # every segment at every t still in question, in one batch
            w = P.shape[2]
            seg = segments_ok(P[idx][:, pairs[:, 0]].reshape(-1, w), P[idx][:, pairs[:, 1]].reshape(-1, w))
            out[idx] = seg.reshape(len(idx), -1).all(axis=1)
        return out

    def tau(self, k, T: float) -> float | None:
        """Supremum of the admissible interval at ``k`` containing ``T`` (float
        guide; 0 when ``T`` is not admissible, None when unbounded)."""
        base = self.base_tau(k, T)
        if self.zeta is None or not base:
            return base
        cap = base if base is not None else T * 2.0**20
        got = scan_sup(lambda ts: self.damping_float(k, ts) >= self.zeta, T, rel=1e-6, cap=cap)
        return base if got is None else got

    def damping_float(self, k, Ts, samples: int = 17) -> np.ndarray:
        """A quick float estimate of the family's smallest damping ratio at each
        ``t`` in ``Ts``: the roots of the polytope's corners and of ``samples``
        points along each edge (the guide of ``zeta``; the checks use
        :func:`._performance.damping_ratio`)."""
        from ..analysis._montecarlo import damping_of_rows

        Ts = np.atleast_1d(np.asarray(Ts, dtype=float))
        X = self.tests.in_T(k, "corners")
        powers = Ts[:, None] ** np.arange(X.shape[1])[None, :]
        P = np.einsum("tj,cji->tci", powers, X)
        E = self.tests.edges
        if E.size:
            lam = np.linspace(0.0, 1.0, samples)[1:-1]
            P0, P1 = P[:, E[:, 0]], P[:, E[:, 1]]
            S = P0[:, :, None, :] + lam[None, None, :, None] * (P1 - P0)[:, :, None, :]
            P = np.concatenate([P, S.reshape(len(Ts), -1, P.shape[2])], axis=1)
        return damping_of_rows(P.reshape(-1, P.shape[2])).reshape(len(Ts), -1).min(axis=1)

    def base_tau(self, k, T: float) -> float | None:
        """:meth:`tau` for robust stability alone (with ``alpha``: the decay rate), without ``zeta``."""
        if not self.crossings:
            return scan_sup(lambda ts: self.float_ok(k, ts), T)
        iv = interval_containing(t_intervals(self.pairs(k)), T)
        if iv is None:
            return 0.0
        hi = iv[1]
        if self.alpha is None:
            return hi
        # corners are fine on (lo, hi); edges must be checked too
        S = self.S
        edges = self.tests.edges

        def ok(t):
            P = self.tests.at(k, t, "corners") @ S.T
            return edges.size == 0 or edges_ok_float(P, edges)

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

        For small ``T`` the roots of ``Pc`` tend to those of ``Pm + Pk`` and
        fast ones near the roots of ``Nf + r (Df - Nf)`` over ``T``, so a small
        enough ``T`` then works.  Tried in turn: ``K = 0``, an SOS program on
        ``Pm + Pk``, the corners of the gain box.
        """
        if not filter_loop_ok(self.design):
            return None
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
        """``Pm + Pk`` has its roots left of ``-alpha`` (with 1% to spare), exactly
        (and, with ``zeta``, a damping ratio above ``zeta``, in floats)."""
        D = tuple(np.array(self.design.reference.am) + k) + (1.0,)
        if not hurwitz_shifted(D, (self.alpha or 0.0) * 1.01):
            return False
        if self.zeta is None:
            return True
        roots = np.roots(np.array(D)[::-1])
        return bool(np.all(-roots.real >= self.zeta * np.abs(roots)))

    def first_T(self, k, exact: bool = True):
        """A small ``T`` that works at ``k``: of the halvings of a scale guess,
        the largest that the float guide and then the exact test pass (at most
        :data:`FIRST_T_EXACT_TRIES` exact tests), or (``exact=False``) half the
        end of the guide's first interval."""
        D = np.concatenate([np.array(self.design.reference.am) + k, [1.0]])
        rho = max(float(np.max(np.abs(np.roots(D[::-1])))), self.alpha or 0.0, 1e-12)
        if not exact:
            if self.crossings:
                iv = t_intervals(self.pairs(k))
                if not iv or iv[0][0] != 0:
                    return None
                return 1.0 / rho if iv[0][1] is None else iv[0][1] / 2
            T = 1.0 / rho
            for _ in range(60):
                if self.float_ok(k, [T])[0]:
                    t = self.tau(k, T)
                    return 1.0 / rho if t is None else max(T, t / 2)
                T /= 2
            return None
        # the float guide screens the halvings; the exact test (costly with the mapping theorem or a
        # damping requirement) decides the few it passes, largest first
        grid = (1.0 / rho) * 0.5 ** np.arange(60)
        for T in grid[self.float_ok(k, grid)][:FIRST_T_EXACT_TRIES]:
            if self.stable(k, float(T)):
                return float(T)
        self.no_small_T = True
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

