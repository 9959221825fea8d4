"""Gain synthesis: error-feedback gains K and the largest admissible filter T.

For a fixed ``T`` every vertex polynomial ``Pc = (1 + T s)(Pm + Pk) + T s f``
is affine in ``K``.  Hurwitz stability is not convex in the coefficients, but
this inner approximation is (Henrion, Sebek & Kucera, "Positive polynomials
and robust stabilization with fixed-order controllers", IEEE TAC 48(7), 2003):
for a Hurwitz *central* polynomial ``d`` of the same degree ``m``,

    Re[p(jw) d(-jw)] > 0 for all real w   implies   p is Hurwitz

(the phase of ``p(jw)`` stays within 90 degrees of that of ``d(jw)``, so both
wind alike).  ``Re[p(jw) d(-jw)] = r(w^2)`` with ``r`` a polynomial of degree
``m`` in ``x = w^2``, linear in ``p``; ``r(x) > 0`` on ``x >= 0`` is the
sum-of-squares condition ``r = s0(x) + x s1(x)`` with Gram matrices
``Q0, Q1 >= eps I``: a small semidefinite program linear in ``K``.  We
maximise the common slack ``eps`` (a design with margin, not merely a
feasible one), update the central polynomials from the solution, and search
``T`` outside.  For a decay rate ``alpha`` the condition is applied to
``p(s - alpha)`` at all ``2^n`` corners of the box with one common central
polynomial; being linear in ``p`` it then holds on the whole box.

The approximation is conservative; the exact tests are not.  Near the
largest ``T`` the weakest mode of the family is lightly damped and its
frequency moves with ``K``; a central polynomial whose weak mode sits at
another frequency cannot certify it, so the continuation stalls short of the
optimum (measured on nine random n = 3 cases: 16-90 % of the T finally
found, median 72 %; on n = 2 cases 97-100 %).  The search therefore
also seeds from the corners of the gain box and polishes the gains by a
pattern search on the (float, exact-to-1e-9) supremum of the admissible
``T``, then runs the SOS continuation again from there.

A design is returned only after the exact vertex test (and, with ``alpha``,
the exact decay-rate test) has passed, and the reported ``T`` is the
supremum of the exact admissible set at the found ``K``
(:func:`kharitonov_ude.admissible_T`).  cvxpy is imported only here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz, is_hurwitz_batch, is_hurwitz_rows, max_real_part, root_counts_exact
from .._validate import real_number, real_vector, ude_design

__all__ = ["SynthesisResult", "synthesize"]

#: Search statuses; with the first three a verified design is returned.
STATUSES = ("converged", "unbounded", "iteration_limit", "infeasible", "solver_error", "inaccurate")


# ----------------------------------------------------------------------------
# result
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class SynthesisResult:
    """The outcome of :func:`synthesize`.

    Attributes
    ----------
    k : tuple of float or None
        The gains ``k_1..k_n`` found (None when no design was found).
    T : float or None
        Supremum of the exact admissible interval of ``T`` at ``k`` that
        contains ``T_design`` (with ``alpha``: of the interval where the exact
        decay rate is at least ``alpha``).  None when that interval is
        unbounded (every larger ``T`` works too) or when no design was found.
        ``T`` itself is on the stability boundary: use a ``T`` below it.
    status : str
        How the search ended.  With a design: ``"converged"`` (a relative
        step of ``rel_tol`` in ``T`` no longer succeeds), ``"unbounded"``
        (every larger ``T`` works at ``k``), ``"iteration_limit"``
        (``max_solves`` reached).  Without one: ``"infeasible"`` (no gains
        within the bounds found), ``"solver_error"`` or ``"inaccurate"`` (the
        solver failed or was inaccurate; ``message`` carries its messages).
        Solver trouble after a design was verified is noted in ``message``.
    robustly_stable : bool
        A design is returned: the exact vertex test passed at ``(k, T_design)``
        (and the exact decay rate there is at least ``alpha``).
    T_design : float or None
        The filter time constant at which the design was certified by the
        SOS program and verified exactly.
    certificate_min_eigenvalue : float or None
        Smallest eigenvalue of the Gram matrices of the last accepted
        certificate (scaled problem); positive means strictly feasible.
    solver_time : float
        Seconds spent in the solver (sum of Clarabel's solve times).
    solves : int
        Number of semidefinite programs solved.
    admissible_T : tuple of (float, float or None)
        The exact set of ``T > 0`` at ``k`` for which the family is robustly
        stable, as open intervals ``(lo, hi)`` (``hi`` None for infinity).
    decay_rate : float or None
        Exact decay rate of the family at ``(k, T_design)`` (only with ``alpha``).
    message : str
        What happened, in words.
    k_bound : tuple of float
        The bounds ``|k_i| <= k_bound[i]`` that were used.
    alpha : float or None
        The requested decay rate.
    design : UDEDesign or None
        The input design with ``k`` and ``T = T_design``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5)
    >>> r.status, r.k, r.T, r.admissible_T
    ('converged', (0.5,), 2.0, ((0.0, 2.0),))
    >>> r.T_design, r.design.T                  # T / 1.1, where the gains were verified
    (1.818181..., 1.818181...)
    >>> r.to_dict()
    {'k': [0.5], 'T': 2.0, 'robustly_stable': True, 'status': 'converged'}
    """

    k: tuple[float, ...] | None
    T: float | None
    status: str
    robustly_stable: bool
    T_design: float | None
    certificate_min_eigenvalue: float | None
    solver_time: float
    solves: int
    admissible_T: tuple[tuple[float, float | None], ...]
    decay_rate: float | None
    message: str
    k_bound: tuple[float, ...]
    alpha: float | None
    design: UDEDesign | None

    def to_dict(self, full: bool = False) -> dict:
        """JSON-ready dict with the keys ``k``, ``T``, ``robustly_stable``, ``status``.

        With ``full=True`` the other attributes are added (not the design).
        """
        out = {
            "k": None if self.k is None else list(self.k),
            "T": self.T,
            "robustly_stable": self.robustly_stable,
            "status": self.status,
        }
        if full:
            out.update(
                T_design=self.T_design,
                certificate_min_eigenvalue=self.certificate_min_eigenvalue,
                solver_time=self.solver_time,
                solves=self.solves,
                admissible_T=[[lo, hi] for lo, hi in self.admissible_T],
                decay_rate=self.decay_rate,
                message=self.message,
                k_bound=list(self.k_bound),
                alpha=self.alpha,
            )
        return out

    def report(self, symbolic: bool = True) -> str:
        """A text report of the final design and its ``Pc``.

        Parameters
        ----------
        symbolic : bool
            Include ``Pc(s)`` with the found gains and free ``T``, ``f``
            (needs sympy); numbers only otherwise.
        """
        lines = [f"status: {self.status}: {self.message}"]
        if not self.robustly_stable:
            return "\n".join(lines)
        d = self.design
        lines.append("k = [" + ", ".join(f"{v:.6g}" for v in self.k) + "]" + f"  (|k_i| <= {_fmt_vec(self.k_bound)})")
        which = "T sup" if self.alpha is None else f"T sup with decay rate >= {self.alpha:g}"
        lines.append(
            f"{which} = " + ("unbounded" if self.T is None else f"{self.T:.9g}") + f", certified at T = {self.T_design:.6g}"
        )
        lines.append("exact admissible T set at k (robust stability): " + _fmt_intervals(self.admissible_T))
        if self.alpha is not None:
            lines.append(f"decay rate at T = {self.T_design:.6g}: {self.decay_rate:.6g} (required {self.alpha:.6g})")
        if self.certificate_min_eigenvalue is not None:
            lines.append(f"certificate: smallest Gram eigenvalue {self.certificate_min_eigenvalue:.3g}; "
                         f"{self.solves} SDP solves, {self.solver_time:.3f} s in the solver")
        if symbolic:
            from ..symbolic._symbolic import symbolic_pc

            poly = symbolic_pc(d, keep=("T", "f"))
            lines.append(f"Pc(s) with these gains (T, f free): {poly.as_expr().evalf(6)}")
        lines.append(f"vertex polynomials Pm + Pk + T s P_pq at T = {self.T_design:.6g} (lowest power first):")
        polys = d.vertex_polynomials()  # the exact verdicts of check_design, without repeating its warnings
        for (name, coeffs), ok in zip(polys.items(), is_hurwitz_batch(np.array(list(polys.values())))):
            text = ", ".join(f"{c:.6g}" for c in coeffs)
            lines.append(f"  {name}: [{text}]  Hurwitz: {'yes' if ok else 'NO'}, "
                         f"max Re(root) = {max_real_part(coeffs):.6g}")
        return "\n".join(lines)


def _fmt_vec(v) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]" if len(set(v)) > 1 else f"{v[0]:.6g}"


def _fmt_intervals(intervals) -> str:
    if not intervals:
        return "empty"
    return " U ".join(f"({lo:.9g}, {'inf' if hi is None else format(hi, '.9g')})" for lo, hi in intervals)


# ----------------------------------------------------------------------------
# polynomial maps (all coefficients lowest power first)
# ----------------------------------------------------------------------------


def _shift_matrix(m: int, alpha: float) -> np.ndarray:
    """``S`` with ``S @ p`` the coefficients of ``p(s - alpha)`` (degree ``m``)."""
    S = np.zeros((m + 1, m + 1))
    for j in range(m + 1):
        for i in range(j + 1):
            S[i, j] = math.comb(j, i) * (-alpha) ** (j - i)
    return S


def _pairing_matrix(d: np.ndarray) -> np.ndarray:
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


def _shift_exact(coeffs, alpha: float) -> list[Fraction]:
    """``p(s - alpha)`` on the rationals the floats represent."""
    a = Fraction(alpha)
    p = [Fraction(c) for c in coeffs]
    m = len(p) - 1
    return [sum((math.comb(j, i) * (-a) ** (j - i) * p[j] for j in range(i, m + 1)), Fraction(0)) for i in range(m + 1)]


def _hurwitz_shifted(coeffs, alpha: float) -> bool:
    """Exact: every root of ``coeffs`` has real part < ``-alpha``."""
    if not alpha:
        return is_hurwitz(coeffs)
    lhp, _, _ = root_counts_exact(_shift_exact(coeffs, alpha))
    return lhp == len(coeffs) - 1


# ----------------------------------------------------------------------------
# the semidefinite program
# ----------------------------------------------------------------------------


class _SOSProgram:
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


def _normalised_map(A: np.ndarray, b: np.ndarray, d: np.ndarray, S: np.ndarray | None):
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
    R = _pairing_matrix(dh) * (W / scale)[None, :]
    if S is not None:
        R = R @ S
    return R @ A, R @ b


# ----------------------------------------------------------------------------
# fast float T sets: the search's guide (answers come from the exact layer)
# ----------------------------------------------------------------------------


def _crossing_T(D: np.ndarray, N: np.ndarray) -> list[float]:
    """``T > 0`` at which ``D + T N`` has a root ``jw``, ``w >= 0`` (floats)."""
    m = max(len(D), len(N))
    jp = 1j ** np.arange(m)
    Dw = np.zeros(m, complex)
    Nw = np.zeros(m, complex)
    Dw[: len(D)] = D * jp[: len(D)]
    Nw[: len(N)] = N * jp[: len(N)]
    P = np.polynomial.polynomial
    out = []
    if N[0] != 0 and -D[0] / N[0] > 0:  # a real root through 0 (shifted polynomials)
        out.append(float(-D[0] / N[0]))
    g = np.trim_zeros(P.polysub(P.polymul(Dw.imag, Nw.real), P.polymul(Dw.real, Nw.imag)), "b")
    if len(g) < 2:
        return out
    for w in np.roots(g[::-1]):
        if abs(w.imag) > 1e-7 * max(1.0, abs(w)) or w.real <= 0:
            continue
        z = 1j * w.real
        nz = P.polyval(z, N)
        if nz == 0:
            continue
        t = -P.polyval(z, D) / nz
        if t.real > 0 and abs(t.imag) <= 1e-6 * abs(t):
            out.append(float(t.real))
    return out


def _t_intervals(pairs) -> tuple[tuple[float, float | None], ...]:
    """Open intervals of ``T > 0`` on which every ``D_j + T N_j`` is Hurwitz.

    The leading coefficient is ``T``, so stability changes only where a root
    crosses the imaginary axis; testing one ``T`` between consecutive
    crossings decides each piece.
    """
    cands = sorted({t for D, N in pairs for t in _crossing_T(D, N)})
    tests = [cands[0] / 2] if cands else [1.0]
    tests += [math.sqrt(a * b) for a, b in zip(cands, cands[1:])]
    if cands:
        tests.append(cands[-1] * 2)
    rows = np.array([D + t * N for t in tests for D, N in pairs])
    ok = is_hurwitz_rows(rows).reshape(len(tests), len(pairs)).all(axis=1)
    edges = [0.0] + cands + [None]
    out = []
    for i, good in enumerate(ok):
        if not good:
            continue
        lo, hi = edges[i], edges[i + 1]
        if out and out[-1][1] == lo:
            out[-1] = (out[-1][0], hi)
        else:
            out.append((lo, hi))
    return tuple(out)


def _vertex_t_intervals(design: UDEDesign):
    """The admissible ``T`` set of a design (the four vertices), floats: a
    fast guide; :func:`kharitonov_ude.admissible_T` is the exact answer."""
    D = np.concatenate([np.array(design.pm_plus_pk), [0.0]])
    return _t_intervals([(D, np.concatenate([[0.0], D[:-1] + np.concatenate([f, [0.0]])]))
                         for f in design.vertex_f().values()])


def _interval_containing(intervals, T: float):
    for lo, hi in intervals:
        if lo < T and (hi is None or T < hi):
            return lo, hi
    return None


def _edges(n: int) -> np.ndarray:
    """Index pairs of the corners (``plant.corners()`` order) joined by an edge of the box."""
    out = []
    for c in range(2**n):
        for i in range(n):
            bit = 1 << (n - 1 - i)
            if not c & bit:
                out.append((c, c | bit))
    return np.array(out)


def _hurwitz_matrices(P: np.ndarray) -> np.ndarray:
    N, w = P.shape
    m = w - 1
    H = np.zeros((N, m, m))
    for i in range(m):
        for j in range(m):
            k = m - 2 * (j + 1) + (i + 1)
            if 0 <= k <= m:
                H[:, i, j] = P[:, k]
    return H


def _edges_ok_float(P: np.ndarray, edges: np.ndarray) -> bool:
    """Float Bialas test of the segments between Hurwitz corners ``P[e0], P[e1]``:
    a segment is stable iff ``H(p0)^-1 H(p1)`` has no real eigenvalue ``<= 0``."""
    H0 = _hurwitz_matrices(P[edges[:, 0]])
    H1 = _hurwitz_matrices(P[edges[:, 1]])
    with np.errstate(all="ignore"):
        lam = np.linalg.eigvals(np.linalg.solve(H0, H1))
    real = np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))
    return not np.any(real & (lam.real <= 0))


def _decay_ok_exact(design: UDEDesign, T: float, alpha: float) -> bool:
    """Exact: every member at ``T`` has its roots at real part < ``-alpha``.

    The edge theorem with Bialas' segment test, exact when the float test is
    in doubt: the predicate whose bisection in ``alpha`` is
    :func:`kharitonov_ude.decay_rate` (one evaluation instead of a bisection).
    """
    from ..analysis._margins import decays_faster_than

    return bool(decays_faster_than(design.with_T(T), alpha))


# ----------------------------------------------------------------------------
# the search
# ----------------------------------------------------------------------------


class _Search:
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
            self.S = _shift_matrix(n + 1, alpha)
            self.edges = _edges(n)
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
            self._program = _SOSProgram(self.n + 1, self.n, len(self.fs))
        A, bs = self.affine(T)
        maps = [_normalised_map(A, b, dc, self.S) for b, dc in zip(bs, centrals)]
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
        return self.alpha is None or _decay_ok_exact(d, T, self.alpha)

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
        iv = _interval_containing(_t_intervals(self.pairs(k)), T)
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
            return _edges_ok_float(P, self.edges)

        if not ok(T):
            return 0.0
        if hi is None:  # pragma: no cover - alpha > 0: a root tends to 0 as T grows
            return None
        grid = T * (hi / T) ** (np.arange(1, 9) / 8.0)
        grid[-1] = hi * (1 - 1e-9)
        last = T
        for t in grid:
            if not ok(t):
                return _bisect(ok, last, t)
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
        return _hurwitz_shifted(D, (self.alpha or 0.0) * 1.01)

    def first_T(self, k, exact: bool = True):
        """A small ``T`` that works at ``k``: from a scale guess down until the
        exact test passes, or (``exact=False``) half the end of the guide's
        first interval."""
        D = np.concatenate([np.array(self.design.reference.am) + k, [1.0]])
        rho = max(float(np.max(np.abs(np.roots(D[::-1])))), self.alpha or 0.0, 1e-12)
        if not exact:
            iv = _t_intervals(self.pairs(k))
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
        prog = _SOSProgram(n, n, 1)
        A = np.vstack([np.eye(n), np.zeros((1, n))])
        b = np.concatenate([am, [1.0]])
        S = _shift_matrix(n, alpha) if alpha else None
        scale = max(abs(am[0]) ** (1.0 / n), 1.0, alpha)
        for factor in (1.5, 3.0, 1.1, 6.0, 12.0, 0.5):
            d = np.polynomial.polynomial.polypow([scale * factor, 1.0], n)  # (s + c)^n after the shift
            for _ in range(4):
                got = self._record(*prog.solve([_normalised_map(A, b, d, S)], -self.kb, self.kb), -self.kb, self.kb)
                if got is None:
                    break
                k = got[0]
                coeffs = tuple(am + k) + (1.0,)
                if _hurwitz_shifted(coeffs, alpha * 1.01):
                    return k
                d = np.array(_shift_exact(coeffs, alpha), dtype=float) if alpha else np.array(coeffs)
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


def _bisect(ok, good: float, bad: float, rel: float = 1e-9) -> float:
    """Boundary between ``ok(good)`` and not ``ok(bad)``, returned on the good side."""
    while abs(bad - good) > rel * abs(bad):
        mid = 0.5 * (good + bad)
        if ok(mid):
            good = mid
        else:
            bad = mid
    return good


def _validate(design, k_bound, alpha):
    design = ude_design("design", design)
    n = design.n
    if k_bound is None:
        kb = (10.0 * max(1.0, max(abs(a) for a in design.reference.am)),) * n
    elif hasattr(k_bound, "__len__") and not isinstance(k_bound, (str, bytes)):
        kb = real_vector("k_bound", k_bound, n, "one bound per gain, n = len(plant.a)")
    else:
        kb = (real_number("k_bound", k_bound),) * n
    for v in kb:
        if not v > 0:
            raise SpecError("k_bound", f"expected a gain bound > 0, got {v!r}")
    if alpha is not None:
        alpha = real_number("alpha", alpha)
        if alpha < 0:
            raise SpecError("alpha", f"expected a decay rate >= 0, got {alpha!r}")
        if alpha == 0:
            alpha = None
    return tuple(kb), alpha


def synthesize(design: UDEDesign, k_bound=None, alpha: float | None = None, *, rel_tol: float = 1e-3,
               max_solves: int = 200, polish: bool = True, backoff: float = 0.1) -> SynthesisResult:
    """Gains ``K`` with ``|k_i| <= k_bound`` that maximise the admissible filter time constant ``T``.

    Parameters
    ----------
    design : UDEDesign
        Plant box and reference model; its ``k`` and ``T`` are ignored.
    k_bound : float or sequence of float, optional
        Bound on ``|k_i|`` (one for all gains, or one per gain).  Default
        ``10 * max(1, max |am_i|)``.
    alpha : float, optional
        Also require the decay rate ``alpha``: every root of every member of
        the family at real part ``< -alpha``.
    rel_tol : float
        The SOS continuation stops when a relative step in ``T`` of this size fails.
    max_solves : int
        Limit on the number of semidefinite programs.
    polish : bool
        Seed from the corners of the gain box and refine the gains by a
        pattern search on the supremum of the admissible ``T`` (default).
        With False only the SOS continuation from the start gains runs.
    backoff : float
        ``T_design = T / (1 + backoff)``: the design returned and certified
        lies this far inside the admissible interval.

    Returns
    -------
    SynthesisResult
        Never raises for an infeasible request or a failed solve: see ``status``.

    Raises
    ------
    SpecError
        Bad input: a bound that is not > 0, a negative ``alpha``, not a design.

    Notes
    -----
    1. Start: ``K = 0`` when ``Pm`` is Hurwitz (roots left of ``-alpha``),
       else an SOS program on ``Pm + Pk``; then a small ``T`` that passes the
       exact test.
    2. SOS continuation: from a verified ``(K, T_c)`` whose admissible
       interval ends at ``tau``, solve for max-slack gains at
       ``tau (1 + gamma)`` with the central polynomials of ``(K, tau / (1 + gamma))``;
       on an exactly verified success re-centre (central polynomials of the
       new design) and double ``gamma``, else halve it.
    3. Polish (optional): the best of the continuation and the gain-box
       corners is refined by a pattern search on ``tau(K)`` and the
       continuation is run again from it.
    4. The result is verified exactly; ``T`` is the supremum of the exact
       admissible interval at ``K`` and ``T_design = T / (1 + backoff)`` is
       certified (SOS with the gains fixed) and verified.

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``Pm = s + 1``: with ``Pk = k1`` the
    worst vertex is ``Pc = T s^2 + (1 + (k1 - 1) T) s + 1 + k1``, Hurwitz iff
    ``T < 1 / (1 - k1)`` for ``k1 < 1``; so ``|k1| <= 0.5`` gives ``k1 = 0.5``
    and ``T < 2``, and a larger bound makes every ``T`` admissible:

    >>> import kharitonov_ude as ku
    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5)
    >>> r.k, r.T, r.status, r.robustly_stable
    ((0.5,), 2.0, 'converged', True)
    >>> ku.synthesize(ku.example("first-order"), k_bound=10).status
    'unbounded'

    The servo with a spring that may push (the README's worked example):

    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),
    ...                     ku.ReferenceModel([25, 10], bm=25))
    >>> r = ku.synthesize(soft, k_bound=20)
    >>> r.k, round(r.T, 9)                      # T = (35 + sqrt(2215)) / 165
    ((20.0, 20.0), 0.497356282)
    >>> ku.synthesize(soft, k_bound=20, alpha=10).status   # roots left of -10 need k1 > 75
    'infeasible'
    """
    kb, alpha = _validate(design, k_bound, alpha)
    rel_tol = real_number("rel_tol", rel_tol)
    if not 0 < rel_tol < 1:
        raise SpecError("rel_tol", f"expected a number in (0, 1), got {rel_tol!r}")
    backoff = real_number("backoff", backoff)
    if not backoff > 0:
        raise SpecError("backoff", f"expected a number > 0, got {backoff!r}")
    if isinstance(max_solves, bool) or not isinstance(max_solves, int) or max_solves < 1:
        raise SpecError("max_solves", f"expected a whole number >= 1, got {max_solves!r}")
    search = _Search(design, np.array(kb, dtype=float), alpha, int(max_solves))
    started = search.start()
    if started is None:
        return _no_design(search, kb, alpha)
    k, Tc = started
    k, Tc, eig, status = search.continuation(k, Tc, rel_tol)
    if polish and status != "unbounded":
        k, Tc, eig, status = _polish(search, k, Tc, eig, status, rel_tol, backoff)
    return _finish(search, k, Tc, eig, status, kb, alpha, backoff)


def _polish(search: _Search, k, Tc, eig, status, rel_tol, backoff):
    """Best of the continuation and the gain-box corners, refined by a pattern
    search on the guide's ``tau(K)``, then the SOS continuation once more."""
    tau = search.tau(k, Tc)
    for seed in search.seeds():
        if tau is None:
            break
        T0 = search.first_T(seed, exact=False) if search.small_T_ok(seed) else None
        if T0 is None:
            continue
        t = search.tau(seed, T0)
        if (t is None or t > tau) and search.stable(seed, T0):  # the guide proposes, the exact test decides
            k, Tc, tau, eig = seed, T0, t, None
    k_p, tau_p = search.polish(k, Tc, tau)
    if tau_p is None:
        if search.stable(k_p, Tc):
            return k_p, Tc, None, "unbounded"
        return k, Tc, eig, status  # pragma: no cover - the guide erred; keep the verified design
    if tau_p <= tau:
        return k, Tc, eig, status
    T1 = max(Tc, tau_p / (1 + backoff))
    if not search.stable(k_p, T1):
        T1 = Tc
        if not search.stable(k_p, Tc):  # pragma: no cover - the guide erred; keep the verified design
            return k, Tc, eig, status
    k, tau, eig = k_p, tau_p, None
    k2, T2, eig2, status = search.continuation(k, T1, rel_tol)
    t2 = search.tau(k2, T2)
    if t2 is None or t2 >= tau:
        return k2, T2, eig2, status
    return k, T1, eig, status


def _no_design(search: _Search, kb, alpha) -> SynthesisResult:
    failed = [s for s in search.failures if s not in ("optimal", "infeasible", "infeasible_inaccurate")]
    if not failed:
        status = "infeasible"
        what = f"has all its roots left of -{alpha:g}" if alpha else "is Hurwitz"
        message = (f"no gains with |k_i| <= {_fmt_vec(kb)} found for which Pm + Pk {what} "
                   "(small filter time constants need it)")
    else:
        status = "inaccurate" if all("inaccurate" in s for s in failed) else "solver_error"
        message = "; ".join(search.failures[s] for s in failed)
    return SynthesisResult(None, None, status, False, None, None, search.solver_time, search.solves, (), None,
                           message, kb, alpha, None)


def _finish(search: _Search, k, Tc, eig, status, kb, alpha, backoff) -> SynthesisResult:
    from ..analysis._trange import admissible_T

    d = search.gains(k)
    intervals = admissible_T(d).intervals
    iv = _interval_containing(intervals, Tc)
    if iv is None:  # pragma: no cover - Tc passed the exact vertex test
        raise ArithmeticError(f"the exact admissible set {intervals} misses the verified T = {Tc!r}")
    lo, T_sup = iv
    if alpha is not None:
        T_sup = _decay_sup(search, d, Tc, alpha, T_sup)
    T_design = Tc
    if T_sup is not None and lo < T_sup / (1 + backoff) and search.stable(k, T_sup / (1 + backoff)):
        T_design = T_sup / (1 + backoff)
    # The certificate of the returned design itself: gains fixed, central
    # polynomials its own vertices (or shifted centre member).
    got = search.sdp(T_design, search.centrals(k, T_design), lo=np.asarray(k), hi=np.asarray(k))
    eig = got[2] if got is not None else None
    rate = None
    if alpha is not None:
        from ..analysis._margins import decay_rate

        rate = decay_rate(d.with_T(T_design))
    if T_sup is not None:
        what = f"admissible up to T = {T_sup:.9g}"
    else:
        what = "every T > 0 is admissible" if lo == 0 else f"every T > {lo:.9g} is admissible"
    message = f"gains verified exactly at T = {T_design:.6g}; {what}"
    if eig is None:
        message += "; no SOS certificate with the gains fixed (the exact test decides)"
    for warning in d.with_T(T_design).warn():  # once, as check_design would (KharitonovWarning)
        message += f"; warning: {warning}"
    notes = [m for st, m in search.failures.items() if st != "optimal"]
    if notes:
        message += "; solver notes: " + "; ".join(sorted(set(notes)))
    return SynthesisResult(d.k, T_sup, status, True, T_design, eig, search.solver_time, search.solves, intervals,
                           rate, message, kb, alpha, d.with_T(T_design))


def _decay_sup(search: _Search, d: UDEDesign, Tc: float, alpha: float, cap: float | None) -> float:
    """Supremum of the ``T`` interval around ``Tc`` where the exact decay rate is at least ``alpha``.

    The float guide proposes it; the exact test must then hold just below and
    fail just above (1e-6 relative), else the exact test is bisected.
    """
    ok = lambda t: _decay_ok_exact(d, t, alpha)  # noqa: E731
    guess = search.tau(d.k, Tc)
    eps = 1e-6
    if guess and guess > Tc and (cap is None or guess <= cap):
        below = max(Tc, guess * (1 - eps))
        if ok(below) and not ok(guess * (1 + eps)):
            return guess
    # Fallback: step up from Tc on the exact test, then bisect.
    good, t = Tc, Tc
    while True:
        t *= 1.1
        if cap is not None and t >= cap:
            t = cap
        if not ok(t):
            return _bisect(ok, good, t, rel=eps)
        good = t
        if t == cap:  # pragma: no cover - a decay rate alpha > 0 fails before the stability limit
            return cap
