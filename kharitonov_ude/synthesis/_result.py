"""The result of a gain synthesis and its text report."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz_batch, max_real_part

__all__ = ["STATUSES", "SynthesisResult", "fmt_vec", "fmt_intervals"]

#: Search statuses; with the first three a verified design is returned.
STATUSES = ("converged", "unbounded", "iteration_limit", "infeasible", "solver_error", "inaccurate")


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
        lines.append("k = [" + ", ".join(f"{v:.6g}" for v in self.k) + "]" + f"  (|k_i| <= {fmt_vec(self.k_bound)})")
        which = "T sup" if self.alpha is None else f"T sup with decay rate >= {self.alpha:g}"
        lines.append(
            f"{which} = " + ("unbounded" if self.T is None else f"{self.T:.9g}") + f", certified at T = {self.T_design:.6g}"
        )
        lines.append("exact admissible T set at k (robust stability): " + fmt_intervals(self.admissible_T))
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


def fmt_vec(v) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]" if len(set(v)) > 1 else f"{v[0]:.6g}"


def fmt_intervals(intervals) -> str:
    if not intervals:
        return "empty"
    return " U ".join(f"({lo:.9g}, {'inf' if hi is None else format(hi, '.9g')})" for lo, hi in intervals)

