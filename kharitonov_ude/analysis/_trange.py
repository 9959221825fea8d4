"""Exact one-parameter stability sets: ``{q : D(s) + q N(s) is Hurwitz}`` and
the admissible filter time constants ``T`` of a UDE design.

Conventions (``../shared/DESIGN.md``): coefficients lowest power first.

Why a finite computation is exact: the roots of ``p_q = D + q N`` move
continuously with ``q`` while the degree is fixed, so ``p_q`` can gain or lose
stability only where a root crosses the imaginary axis or passes through
infinity: at ``s = 0`` (the constant coefficient ``c_0(q)`` vanishes), at
``s = +-j w`` (the Hurwitz determinant ``Delta_(m-1)(q)`` vanishes, by
Orlando's formula ``Delta_(m-1) = +- c_m^(m-1) prod_(i<k) (s_i + s_k)``) or at
infinity (the leading coefficient ``c_m(q)`` vanishes).  These are
polynomials in ``q``; ``Delta_(m-1)`` is computed exactly by evaluating it at
``m`` integers (Bareiss determinants) and interpolating.  Their real roots,
isolated exactly (:mod:`kharitonov_ude._realroots`), split the line into open
pieces of constant verdict; one exact Routh test per piece decides it.  At a
root of ``c_0`` or ``Delta_(m-1)`` (full degree) the polynomial is never
Hurwitz; at a root of ``c_m`` the degree drops and the (rational) point is
tested on its own.  No grid and no assumption that the set is one interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from .._errors import SpecError
from ..families._kinds import is_ude_loop, ude_design
from ..families._model import VERTEX_NAMES, UDEDesign
from ..stability._oneparam import polynomial_family, stable_pieces, to_range

__all__ = ["AdmissibleT", "admissible_T", "vertex_families"]


# ----------------------------------------------------------------------------
# admissible filter time constants
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class AdmissibleT:
    """The exact set of filter time constants ``T > 0`` for which a UDE design
    with fixed gains is robustly stable.

    Attributes
    ----------
    intervals : tuple of (lo, hi)
        Open intervals, sorted and disjoint; ``hi`` is ``None`` for infinity.
    T_max : float or None
        Supremum of the interval that starts at 0 (every ``0 < T < T_max`` is
        admissible); ``None`` when that interval is unbounded, ``0.0`` when no
        small ``T`` works (for example ``Pm + Pk`` not Hurwitz).
    per_vertex : dict of str to ParameterRange
        The set of ``T > 0`` of each vertex polynomial ``P11, P12, P21, P22``.
    limiting : tuple of str
        The vertices that are unstable at ``T_max`` (they set it); empty when
        ``T_max`` is ``None`` or 0.
    exact_intervals, T_max_exact
        With ``exact=True``: the same as sympy algebraic numbers.
    k : tuple of float
        The gains the set is for.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = ku.admissible_T(ku.example("first-order"))   # robustly stable iff T < 1
    >>> r.intervals, r.T_max, r.limiting, r.contains(0.5), r.contains(1.0)
    (((0.0, 1.0),), 1.0, ('P11', 'P12'), True, False)
    >>> r.to_dict()
    {'admissible_T': [[0.0, 1.0]], 'T_max': 1.0}
    """

    intervals: tuple[tuple[float, float | None], ...]
    T_max: float | None
    per_vertex: dict
    limiting: tuple[str, ...] = ()
    exact_intervals: tuple | None = None
    T_max_exact: object = None
    k: tuple[float, ...] = ()

    def contains(self, T) -> bool:
        """Whether the float ``T`` is admissible."""
        T = float(T)
        return any(T > lo and (hi is None or T < hi) for lo, hi in self.intervals)

    def to_dict(self, detail: bool = False) -> dict:
        """JSON form: ``admissible_T`` (list of ``[lo, hi]``, ``hi`` null for
        infinity) and ``T_max`` (number or null); with ``detail`` also the
        per-vertex sets, the limiting vertices and, in exact mode, the exact ends."""
        def num(x):  # an end beyond the float range is unbounded for JSON
            return None if x is None or math.isinf(x) else x

        out = {"admissible_T": [[lo, num(hi)] for lo, hi in self.intervals], "T_max": num(self.T_max)}
        if detail:
            out["per_vertex"] = {name: [[lo, hi] for lo, hi in r.intervals] for name, r in self.per_vertex.items()}
            out["limiting"] = list(self.limiting)
            if self.exact_intervals is not None:
                out["admissible_T_exact"] = [[str(a), None if b is None else str(b)] for a, b in self.exact_intervals]
                out["T_max_exact"] = None if self.T_max_exact is None else str(self.T_max_exact)
        return out


def element_polynomials_in_T(design: UDEDesign) -> list[tuple[str, tuple, tuple | None]]:
    """Each element of the design's test set as polynomials in ``s`` and ``T``, exactly
    (:meth:`UDEDesign.element_polynomials_in_T`, as every UDE loop kind has it)."""
    return design.element_polynomials_in_T()


def vertex_families(design: UDEDesign) -> dict[str, list[list[Fraction]]]:
    """Each vertex polynomial as a polynomial in ``s`` and ``T`` (``X[i][k]`` multiplies ``s^i T^k``).

    Only for designs whose test set holds points (the paper's filter, a known gain).
    """
    return {name: [list(r) for r in start] for name, start, end in element_polynomials_in_T(design) if end is None}


def admissible_T(design: UDEDesign, exact: bool = False, *, budget=None, tolerance=None, dask=None):
    """The exact set of ``T > 0`` for which the design (gains fixed) is robustly stable.

    By the paper's theorem the loop is robustly stable iff the four vertex
    polynomials ``Pm + Pk + T s K_j`` are Hurwitz; each is ``D + T N``, so the
    set is the intersection of four one-parameter stability sets
    (:func:`common_parameter_range` with ``T > 0``).  For any other filter
    whose multiplier ``Df - Nf`` is special, the vertex polynomials are
    polynomials in ``T`` (degree ``deg Df``): the candidates are the roots of
    ``c_0(T)``, ``c_m(T)`` and the Hurwitz determinant ``Delta_(m-1)(T)``.
    Test sets with segments (a non-special filter, an uncertain gain) use
    the exact stability set of segment families in ``T``.  ``design.T`` is
    ignored.

    A :class:`~kharitonov_ude.ParametricUDEDesign` whose family is multilinear
    or polynomial in its parameters has no finite test set and no exact method:
    the answer is then a pair of certified bounds on ``T_max``
    (:func:`~kharitonov_ude.analysis._trange_bounds.admissible_T_bounds`).

    Parameters
    ----------
    design : UDEDesign or ParametricUDEDesign
    exact : bool
        Also give the ends as sympy algebraic numbers (not for a bounds result).
    budget, tolerance, dask
        Only for a bounds result (see ``admissible_T_bounds``): the most
        sub-boxes of the mapping test, the relative gap aimed for, dask.

    Returns
    -------
    AdmissibleT, or AdmissibleTBounds for a multilinear or polynomial family

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``am = 1``, ``k = 0``: ``T_max = 1``.

    >>> from kharitonov_ude import example
    >>> r = admissible_T(example("first-order"), exact=True)
    >>> r.T_max, r.T_max_exact
    (1.0, 1)
    """
    if not isinstance(exact, bool):
        raise SpecError("exact", f"expected True or False, got {exact!r}")
    if not is_ude_loop(design):  # the kinds without a filter time constant: one line saying what was meant
        ude_design("design", design)
    if not design.has_finite_T_test_set():
        from ._mapping import MAPPING_BUDGET
        from ._trange_bounds import T_BOUNDS_TOLERANCE, admissible_T_bounds

        if exact:
            raise SpecError("exact", "the admissible T of a family multilinear or polynomial in its parameters is a "
                            "pair of certified bounds (mapping theorem), not an exact set: leave out exact")
        return admissible_T_bounds(design, budget=MAPPING_BUDGET if budget is None else budget,
                                   tolerance=T_BOUNDS_TOLERANCE if tolerance is None else tolerance, dask=dask)
    for name, value in (("budget", budget), ("tolerance", tolerance), ("dask", dask)):
        if value is not None:  # a finite test set: the exact set, no mapping test to tune
            raise SpecError(name, "applies to the certified bounds of a loop in physical parameters with no finite "
                            "test set (multilinear); this design's admissible T set is exact")
    elements = design.element_polynomials_in_T()  # canonical or in physical parameters: the loop's own test set
    if any(end is not None for _, _, end in elements):
        return _admissible_T_segments(design, elements, exact)
    names = [name for name, _, _ in elements]
    pairs = [polynomial_family([list(r) for r in start], name) for name, start, _ in elements]
    zero = Fraction(0)
    common = to_range(stable_pieces(pairs, zero, None), exact, zero, None)
    per_vertex = {name: to_range(stable_pieces([p], zero, None), False, zero, None) for name, p in zip(names, pairs)}
    return _admissible(design, common, per_vertex, names, exact)


def _admissible(design: UDEDesign, common, per_vertex: dict, names: list, exact: bool) -> AdmissibleT:
    T_max, T_max_exact, limiting = 0.0, None, ()
    if common.intervals and common.intervals[0][0] == 0.0:
        T_max = common.intervals[0][1]
        if exact:
            T_max_exact = common.exact_intervals[0][1]
        if T_max is not None:
            limiting = tuple(names[i] for i in sorted(common.sources[0][1]))
    elif exact:
        import sympy as sp

        T_max_exact = sp.Integer(0)
    intervals = tuple((0.0 if lo is None else lo, hi) for lo, hi in common.intervals)
    return AdmissibleT(intervals, T_max, per_vertex, limiting, common.exact_intervals, T_max_exact, tuple(design.k))


def _admissible_T_segments(design: UDEDesign, elements, exact: bool) -> AdmissibleT:
    """The T set when the test set has segments: the exact stability set of segment families in T."""
    from ..stability._segment_range import segment_parameter_range

    names, segments = [], []
    for name, start, end in elements:
        end = start if end is None else end
        width = max(len(r) for r in list(start) + list(end))
        A = [list(r) + [Fraction(0)] * (width - len(r)) for r in start]
        B = [[y - x for x, y in zip(ra, list(rb) + [Fraction(0)] * (width - len(rb)))] for ra, rb in zip(A, end)]
        names.append(name)
        segments.append((A, B))
    zero = Fraction(0)
    common = segment_parameter_range(segments, lower=zero, exact=exact)
    per_vertex = {name: segment_parameter_range([seg], lower=zero) for name, seg in zip(names, segments)}
    return _admissible(design, common, per_vertex, names, exact)


assert set(VERTEX_NAMES) == {"P11", "P12", "P21", "P22"}
