"""The result of a gain synthesis and its text report."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..families._model import UDEDesign

__all__ = ["STATUSES", "SynthesisResult", "fmt_vec", "fmt_intervals", "symbolic_pc_text"]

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
        Supremum of the admissible interval of ``T`` at ``k`` that contains
        ``T_design``: of robust stability, or with a decay-rate (or damping)
        requirement of the interval where it holds.  None when that interval
        is unbounded (every larger ``T`` works too) or when no design was
        found.  ``T`` itself is on the boundary: use a ``T`` below it.
    status : str
        How the search ended.  With a design: ``"converged"`` (a relative
        step of ``rel_tol`` in ``T`` no longer succeeds), ``"unbounded"``
        (every larger ``T`` works at ``k``), ``"iteration_limit"``
        (``max_solves`` reached).  Without one: ``"infeasible"`` (no gains
        within the bounds found), ``"solver_error"`` or ``"inaccurate"`` (the
        solver failed or was inaccurate; ``message`` carries its messages).
        Solver trouble after a design was verified is noted in ``message``.
    robustly_stable : bool
        A design is returned: the exact family verdict (:func:`check_design`)
        passed at ``(k, T_design)``, and the exact decay rate there is at
        least ``alpha`` (and the damping ratio at least ``zeta``).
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
        stable, as open intervals ``(lo, hi)`` (``hi`` None for infinity),
        from :func:`kharitonov_ude.admissible_T`; empty when that is not
        available for the design's filter or gain (``T_exact`` False).
    decay_rate : float or None
        Exact decay rate of the family at ``(k, T_design)``.
    message : str
        What happened, in words.
    k_bound : tuple of float
        The bounds ``|k_i| <= k_bound[i]`` that were used.
    alpha : float or None
        The decay rate required (None for none).
    design : UDEDesign, ParametricUDEDesign or None
        The input design with ``k`` and ``T = T_design`` (``ku.check(design)``
        is the exact verdict).
    damping_ratio : float or None
        Smallest damping ratio ``-Re(s)/|s|`` of any root of any member at
        ``(k, T_design)``; an estimate unless ``damping_certified``.
    damping_certified : bool
    alpha_default : bool
        ``alpha`` is the default requirement: half the reference model's decay rate.
    zeta : float or None
        The damping ratio required (None for none).
    reference_decay_rate : float or None
        The reference model's decay rate ``min(-Re(roots of Pm))``.
    T_exact : bool
        ``admissible_T`` is the exact set of ``T`` of robust stability (and
        without a further requirement ``T`` comes from it); False: it is not
        available for this family (a multilinear one: certified bounds; else
        a bisection on the exact verdict).  Whether ``T`` ends an exact set
        of the requirement: ``requirement_T_exact``.
    verification : str
        How the design was verified, in words.
    warnings : tuple of str
        Design warnings and performance warnings (a family slower than the
        reference model).
    method : str or None
        The exact test of the family: ``"vertices"`` or ``"segments"`` (a
        loop in physical parameters also ``"edges"``, or ``"mapping"`` for a
        multilinear family).
    verdict : RobustVerdict or None
        :func:`check_design` (a loop in physical parameters: :func:`check`) at ``(k, T_design)``.
    requirement_T : tuple of (float, float or None)
        The set of ``T`` at ``k`` where the requirement holds (robust
        stability, with ``alpha`` every root of every member left of
        ``-alpha``), as open intervals; it may be disconnected.  The design
        lies in its widest interval, at ``T / (1 + backoff)`` (``T`` that
        interval's supremum), or at its middle when it is narrower than the
        back-off (``message`` says so).  Empty without a design.
    requirement_T_exact : bool
        ``requirement_T`` is the exact set of all ``T > 0``
        (:func:`kharitonov_ude.admissible_T`, or with ``alpha`` the stability
        set of the family's shifted edges in ``T``); False: only the interval
        ``(T_c, T)`` from the ``T`` where the search verified the gains is known
        (certified bounds of a multilinear family, bisection on the exact
        test, a damping estimate).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5, alpha=0)   # no decay-rate requirement
    >>> r.status, r.k, r.T, r.admissible_T
    ('converged', (0.5,), 2.0, ((0.0, 2.0),))
    >>> r.T_design, r.design.T                  # T / 1.1, where the gains were verified
    (1.818181..., 1.818181...)
    >>> sorted(r.to_dict())
    ['T', 'T_design', 'T_exact', 'alpha_default', 'alpha_required', 'damping_ratio', 'damping_ratio_certified', 'decay_rate', 'k', 'method', 'reference_decay_rate', 'requirement_T', 'requirement_T_exact', 'robustly_stable', 'status', 'zeta_required']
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
    damping_ratio: float | None = None
    damping_certified: bool = False
    alpha_default: bool = False
    zeta: float | None = None
    reference_decay_rate: float | None = None
    T_exact: bool = True
    verification: str = ""
    warnings: tuple[str, ...] = ()
    method: str | None = None
    verdict: object = field(default=None, repr=False, compare=False)
    requirement_T: tuple[tuple[float, float | None], ...] = ()
    requirement_T_exact: bool = False

    def to_dict(self, full: bool = False) -> dict:
        """JSON-ready dict: ``k``, ``T``, ``robustly_stable``, ``status`` (as
        always), and the performance figures ``decay_rate``, ``damping_ratio``,
        ``damping_ratio_certified``, ``alpha_required`` (0 for none),
        ``alpha_default``, ``zeta_required``, ``reference_decay_rate``,
        ``T_design``, ``T_exact``, ``method``, and the set of ``T`` meeting the
        requirement, ``requirement_T`` (a list of ``[lo, hi]``, ``hi`` null for
        infinity) with ``requirement_T_exact``.

        With ``full=True`` the other attributes are added (not the design).
        """
        out = {
            "k": None if self.k is None else list(self.k),
            "T": self.T,
            "robustly_stable": self.robustly_stable,
            "status": self.status,
            "decay_rate": self.decay_rate,
            "damping_ratio": self.damping_ratio,
            "damping_ratio_certified": self.damping_certified if self.damping_ratio is not None else None,
            "alpha_required": self.alpha or 0.0,
            "alpha_default": self.alpha_default,
            "zeta_required": self.zeta,
            "reference_decay_rate": self.reference_decay_rate,
            "T_design": self.T_design,
            "T_exact": self.T_exact if self.robustly_stable else None,
            "method": self.method,
            "requirement_T": [[lo, hi] for lo, hi in self.requirement_T] if self.robustly_stable else None,
            "requirement_T_exact": self.requirement_T_exact if self.robustly_stable else None,
        }
        if full:
            out.update(
                certificate_min_eigenvalue=self.certificate_min_eigenvalue,
                solver_time=self.solver_time,
                solves=self.solves,
                admissible_T=[[lo, hi] for lo, hi in self.admissible_T],
                message=self.message,
                k_bound=list(self.k_bound),
                alpha=self.alpha,
                verification=self.verification,
                warnings=list(self.warnings),
            )
        return out

    def report(self, symbolic: bool = True) -> str:
        """A text report of the final design, its performance and its ``Pc``.

        Parameters
        ----------
        symbolic : bool
            Include ``Pc(s)`` with the found gains and free ``T``, ``f``
            (needs sympy); numbers only otherwise.
        """
        from ._checks import is_parametric

        lines = [f"status: {self.status}: {self.message}"]
        if not self.robustly_stable:
            return "\n".join(lines)
        d = self.design
        lines.append("k = [" + ", ".join(f"{v:.6g}" for v in self.k) + "]" + f"  (|k_i| <= {fmt_vec(self.k_bound)})")
        needs = []
        if self.alpha is not None:
            needs.append(f"decay rate >= {self.alpha:g}")
        if self.zeta is not None:
            needs.append(f"damping ratio >= {self.zeta:g}")
        which = "T sup" if not needs else "T sup with " + " and ".join(needs)
        lines.append(
            f"{which} = " + ("unbounded" if self.T is None else f"{self.T:.9g}") + f", certified at T = {self.T_design:.6g}"
        )
        if self.T_exact:
            lines.append("exact admissible T set at k (robust stability): " + fmt_intervals(self.admissible_T))
        if needs and self.requirement_T_exact:
            lines.append(f"exact T set at k with {' and '.join(needs)}: " + fmt_intervals(self.requirement_T))
        elif needs or not self.T_exact:
            lines.append(f"T with {' and '.join(needs) or 'robust stability'} known at k (not the exact set): "
                         + fmt_intervals(self.requirement_T, closed=True))
        lines.append(f"verified: {self.verification}")
        lines.append("requirement: " + self.requirement_text())
        rate = f"decay rate at T = {self.T_design:.6g}: {self.decay_rate:.6g}"
        if self.reference_decay_rate is not None:
            rate += f" (reference model: {self.reference_decay_rate:.6g})"
        lines.append(rate)
        if self.damping_ratio is not None:
            how = ("an upper bound: the family is not robustly stable" if not self.damping_certified else
                   "a certified lower bound, within 1e-3" if self.method == "mapping" else "exact")
            lines.append(f"damping ratio at T = {self.T_design:.6g}: {self.damping_ratio:.6g} ({how})")
        for warning in self.warnings:
            lines.append(f"warning: {warning}")
        if self.certificate_min_eigenvalue is not None:
            lines.append(f"certificate: smallest Gram eigenvalue {self.certificate_min_eigenvalue:.3g}; "
                         f"{self.solves} SDP solves, {self.solver_time:.3f} s in the solver")
        if is_parametric(d):
            lines.append(f"Pc(s) at T = {self.T_design:.6g} with these gains: {d.characteristic().to_text(6)}")
        elif symbolic:
            lines.append(f"Pc(s) with these gains (T, f free): {symbolic_pc_text(d)}")
        lines += self._test_lines()
        return "\n".join(lines)

    def requirement_text(self) -> str:
        """The performance requirement in words."""
        parts = []
        if self.alpha is None:
            parts.append("no decay rate (alpha = 0)")
        elif self.alpha_default:
            ref = self.reference_decay_rate
            parts.append(f"decay rate >= {self.alpha:.6g}, the default: half the reference model's "
                         f"{ref:.6g} (alpha = 0 for none)")
        else:
            parts.append(f"decay rate >= {self.alpha:.6g}")
        if self.zeta is not None:
            parts.append(f"damping ratio >= {self.zeta:.6g} (checked on the damping-ratio estimate)")
        return "; ".join(parts)

    def _test_lines(self) -> list[str]:
        from ._checks import is_parametric

        v = self.verdict
        if v is None:  # pragma: no cover - every design comes with its verdict
            return []
        if v.method == "mapping":
            mapping = v.mapping or {}
            return [f"the family's exact test (mapping theorem on sub-boxes of the parameter box) at T = "
                    f"{self.T_design:.6g}: robustly stable, {mapping.get('boxes', '?')} sub-box(es) examined"]
        if not is_parametric(self.design) and self.design.default_filter and not self.design.plant.b_uncertain:
            head = f"vertex polynomials Pm + Pk + T s P_pq at T = {self.T_design:.6g} (lowest power first):"
        else:
            head = f"the family's exact test set ({v.method}) at T = {self.T_design:.6g} (lowest power first):"
        lines = [head]
        for x in v.vertices:
            text = ", ".join(f"{c:.6g}" for c in x.coefficients)
            lines.append(f"  {x.name}: [{text}]  Hurwitz: {'yes' if x.hurwitz else 'NO'}, "
                         f"max Re(root) = {x.max_real_part:.6g}")
        for x in v.segments:
            a = ", ".join(f"{c:.6g}" for c in x.start)
            b = ", ".join(f"{c:.6g}" for c in x.end)
            lines.append(f"  {x.name}: from [{a}] to [{b}]  Hurwitz throughout: {'yes' if x.hurwitz else 'NO'}")
        return lines


def symbolic_pc_text(design: UDEDesign) -> str:
    """``Pc(s)`` of the design with its gains, ``T`` and ``f`` (and ``b``) free, as text (sympy)."""
    if design.default_filter and not design.plant.b_uncertain and design.gain_ratio() == 1:
        from ..symbolic._symbolic import symbolic_pc

        return str(symbolic_pc(design, keep=("T", "f")).as_expr().evalf(6))
    import sympy as sp

    s, T = sp.symbols("s T")
    f = sp.symbols(f"f1:{design.n + 1}")
    A, B, C = design.pc_parts_in_T()

    def expr(X):
        return sum(sp.Rational(c.numerator, c.denominator) * s**i * T**j
                   for i, row in enumerate(X) for j, c in enumerate(row) if c)

    if design.plant.b_uncertain:
        r = sp.Rational(design.b_nominal) / sp.Symbol("b")
    else:
        g = design.gain_ratio()
        r = sp.Rational(g.numerator, g.denominator)
    pc = expr(A) + (r - 1) * expr(B) + r * sum(fj * expr(c) for fj, c in zip(f, C))
    return str(sp.collect(sp.expand(pc), s).evalf(6))


def fmt_vec(v) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]" if len(set(v)) > 1 else f"{v[0]:.6g}"


def fmt_intervals(intervals, closed: bool = False) -> str:
    """``(lo, hi) U ...`` (``closed``: ``[lo, hi]``, the ends checked), ``inf`` for an unbounded end."""
    if not intervals:
        return "empty"
    left, right = ("[", "]") if closed else ("(", ")")
    return " U ".join(f"{left}{lo:.9g}, {'inf' if hi is None else format(hi, '.9g')}"
                      f"{')' if hi is None else right}" for lo, hi in intervals)

