"""Symbolic Hurwitz conditions of the four vertex polynomials in ``T`` (and
optionally in the gains ``k``), and their solution in ``T`` as sympy sets.

Imported only when used (needs sympy).  The conditions are Liénard–Chipart /
Routh–Hurwitz: leading coefficient ``T > 0``, the Hurwitz determinants
``Delta_1 .. Delta_(m-1) > 0`` and the constant coefficient ``> 0``
(:func:`kharitonov_ude._symbolic.hurwitz_conditions`).  Solving each in ``T``
with sympy's polynomial inequality solver and intersecting gives the
same set as :func:`kharitonov_ude.admissible_T`, found independently.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .._errors import SpecError
from ..families._model import UDEDesign
from ._symbolic import T, hurwitz_conditions, symbolic_vertex_polynomials

__all__ = ["vertex_conditions", "solve_T_conditions", "SymbolicTRange"]


def vertex_conditions(design: UDEDesign, keep=("T",)) -> dict[str, list]:
    """Hurwitz conditions of each vertex polynomial ``Pm + Pk + T s K_j``.

    Parameters
    ----------
    design : UDEDesign
        ``design.T`` is ignored when ``"T"`` is kept symbolic.
    keep : iterable of {"T", "k"}
        Which parameters stay symbols (``T``, ``k1..kn``).

    Returns
    -------
    dict of str to list of sympy relationals
        ``{"P11": [expr > 0, ...], ...}``; conditions that hold identically
        (given ``T > 0``) are dropped, one that never holds is ``False``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.vertex_conditions(ku.example("first-order"))["P11"]
    [1 - T > 0]
    >>> ku.vertex_conditions(ku.example("first-order"), keep=("T", "k"))["P11"]
    [T*k1 - T + 1 > 0, k1 + 1 > 0]
    """
    from ..families._kinds import ude_design

    design = ude_design("design", design)
    keep = tuple(keep)
    unknown = set(keep) - {"T", "k"}
    if unknown:
        raise SpecError("keep", f"unknown parameter(s) {sorted(unknown)}; expected T and/or k")
    polys = symbolic_vertex_polynomials(design, keep=keep)
    return {name: hurwitz_conditions(poly) for name, poly in polys.items()}


@dataclass(frozen=True)
class SymbolicTRange:
    """The admissible ``T`` found symbolically.

    Attributes
    ----------
    conditions : dict of str to list
        The Hurwitz conditions of each vertex in ``T``.
    per_vertex : dict of str to sympy.Set
        Each vertex's solution set within ``T > 0``.
    solution : sympy.Set
        Their intersection.
    intervals : tuple of (float, float or None)
        ``solution`` as float intervals (``None`` for infinity).

    Examples
    --------
    ``examples/disconnected-T.toml``: ``P11`` is Hurwitz iff ``T^2 - 4 T + 2 > 0``.

    >>> import kharitonov_ude as ku
    >>> design = ku.parse_spec('''
    ... [plant]
    ... a = [0.0, 0.0]
    ... f_lower = [-6.0, -1.0]
    ... f_upper = [-5.0, 0.0]
    ... [reference]
    ... am = [7.0, 2.0]
    ... ''').design
    >>> r = ku.solve_T_conditions(design)
    >>> r.conditions["P11"], r.solution
    ([T**2 - 4*T + 2 > 0], Union(Interval.open(0, 2 - sqrt(2)), Interval.open(sqrt(2) + 2, oo)))
    >>> r.intervals
    ((0.0, 0.585786437626905), (3.414213562373095, None))
    >>> r.exact_intervals
    ((0, 2 - sqrt(2)), (sqrt(2) + 2, None))
    """

    conditions: dict
    per_vertex: dict
    solution: object
    intervals: tuple

    @property
    def exact_intervals(self) -> tuple:
        return tuple((a, None if b is sp.oo else b) for a, b in _pieces(self.solution))


def _pieces(s):
    if s is sp.EmptySet:
        return []
    if isinstance(s, sp.Interval):
        return [(s.start, s.end)]
    if isinstance(s, sp.Union):
        out = []
        for a in s.args:
            out += _pieces(a)
        return sorted(out, key=lambda ab: float(ab[0]))
    if isinstance(s, sp.FiniteSet):  # isolated points cannot occur for T > 0 (open set)
        raise ArithmeticError(f"unexpected isolated points {s}")  # pragma: no cover
    raise ArithmeticError(f"cannot read the solution set {s}")  # pragma: no cover


def _solve(cond, domain):
    """Solution set of ``expr > 0`` in ``T``: sympy's real-root isolation on the
    polynomial (``solve_poly_inequality``), which also handles ends that are
    ``CRootOf`` (where ``solve_univariate_inequality`` gives up on cubics)."""
    from sympy.solvers.inequalities import solve_poly_inequality

    expr = cond.lhs - cond.rhs
    poly = sp.Poly(expr, T)
    return sp.Intersection(domain, sp.Union(*solve_poly_inequality(poly, ">")))


def solve_T_conditions(design: UDEDesign) -> SymbolicTRange:
    """Solve each vertex's Hurwitz conditions for ``T > 0`` and intersect.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.solve_T_conditions(ku.example("first-order")).solution
    Interval.open(0, 1)
    """
    from ..families._kinds import ude_design

    conditions = vertex_conditions(ude_design("design", design), keep=("T",))
    positive = sp.Interval.open(0, sp.oo)
    per_vertex = {}
    for name, conds in conditions.items():
        s = positive
        for cond in conds:
            if cond is sp.false:
                s = sp.EmptySet
                break
            s = sp.Intersection(s, _solve(cond, positive))
        per_vertex[name] = s
    solution = sp.Intersection(*per_vertex.values())
    intervals = tuple((float(a), None if b is sp.oo else float(b)) for a, b in _pieces(solution))
    return SymbolicTRange(conditions, per_vertex, solution, intervals)
