"""Robust-stability verdicts: the paper's theorem and Kharitonov's theorem."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from .._validate import describe
from ..exact import _realroots as rr
from ..families._family import MAX_EDGE_PARAMETERS, PolynomialFamily
from ..families._interval import IntervalPolynomial
from ..families._kinds import FAMILY_KIND, family_of, interval_polynomial, kind_of, ude_design
from ..families._model import UDEDesign
from ..stability._oneparam import affine_family, stable_pieces
from ..stability._routh import hurwitz_exact, max_real_parts_agreeing
from ..stability._segments import point_verdicts as hurwitz_point_verdicts
from ..stability._segments import segment_verdicts as hurwitz_segment_verdicts

__all__ = [
    "VertexVerdict",
    "SegmentVerdict",
    "RobustVerdict",
    "check",
    "check_family",
    "check_design",
    "check_interval_polynomial",
    "decide_test_set",
    "mapping_family_verdict",
    "family_dependence",
    "unstable_point_on_segment",
    "point_verdicts",
    "segment_verdicts",
]


@dataclass(frozen=True)
class VertexVerdict:
    """One vertex polynomial and its verdict.

    Attributes
    ----------
    name : str
        ``P11, P12, P21, P22`` for a UDE design, ``K1..K4`` for an interval polynomial.
    coefficients : tuple of float
        Lowest power first.
    hurwitz : bool
        Exact verdict.
    max_real_part : float
        Largest real part of its roots (numpy, for information), made to agree
        with the exact verdict: negative only when Hurwitz, exactly ``0.0`` when
        the exact root counts put roots on the imaginary axis and none to the
        right of it, positive when a root lies in the right half-plane.
    f : tuple of float or None
        The plant parameters of this vertex (UDE designs only).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> v = ku.check_design(ku.example("servo")).vertices[2]
    >>> v.name, v.coefficients, v.hurwitz, v.f
    ('P21', (25.0, 12.25, 1.05, 0.005), True, (425.0, 0.0))
    """

    name: str
    coefficients: tuple[float, ...]
    hurwitz: bool
    max_real_part: float
    f: tuple[float, ...] | None = None

    def to_dict(self) -> dict:
        out = {
            "name": self.name,
            "coefficients": list(self.coefficients),
            "hurwitz": self.hurwitz,
            # JSON has no inf or nan (max_real_part is nan when numpy cannot place the roots)
            "max_real_part": self.max_real_part if math.isfinite(self.max_real_part) else None,
        }
        if self.f is not None:
            out["f"] = list(self.f)
        return out


@dataclass(frozen=True)
class SegmentVerdict:
    """One segment of the test set and its exact verdict.

    Attributes
    ----------
    name : str
    start, end : tuple of float
        The end polynomials (lowest power first).
    hurwitz : bool
        Whether every polynomial on the segment is Hurwitz (exact).
    start_member, end_member : tuple of float
        The family's parameters at the ends.

    Examples
    --------
    >>> SegmentVerdict("s", (1.0, 2.0, 1.0), (1.0, -2.0, 1.0), False, (0.0,), (1.0,)).to_dict()["hurwitz"]
    False
    """

    name: str
    start: tuple[float, ...]
    end: tuple[float, ...]
    hurwitz: bool
    start_member: tuple[float, ...] = ()
    end_member: tuple[float, ...] = ()

    def to_dict(self) -> dict:
        return {"name": self.name, "start": list(self.start), "end": list(self.end), "hurwitz": self.hurwitz}


@dataclass(frozen=True)
class RobustVerdict:
    """The verdict on a family, with its evidence.

    Attributes
    ----------
    robustly_stable : bool or None
        Every member of the family is Hurwitz (Schur, for a family with
        ``domain = "discrete"``); None only when the mapping test ran out of
        its budget before deciding.
    vertices : tuple of VertexVerdict
        The points of the test set (the four vertex polynomials of the
        paper's theorem, Kharitonov's four, the 16 GKT vertices...).
    counterexample : tuple of float or None
        For a family that is not robustly stable, an unstable member: its
        parameters ``f`` for a UDE design (``f`` and ``b`` when ``b`` is
        uncertain), the coefficients for an interval polynomial, the plant
        coefficients ``num + den`` for an interval-plant loop, ``q`` for a
        polytope.
    kind : str
        The registered name of the model's kind (:mod:`kharitonov_ude.families._kinds`): ``"ude"``,
        ``"interval"``, ``"interval_plant"``, ``"affine_polynomial"`` or ``"parametric"``.
    warnings : tuple of str
        Design warnings (a reference model or ``Pm + Pk`` that is not Hurwitz).
    method : str
        The exact test that decided: ``"vertices"``, ``"segments"`` or ``"edges"``.
    reason : str
        Why that test set suffices.
    segments : tuple of SegmentVerdict
        The segments of the test set, with their verdicts.
    counterexample_coefficients : tuple of float or None
        The unstable member's characteristic polynomial.
    counterexample_member : dict or None
        The member as the JSON shows it (``f``/``b``, ``num``/``den``, ``q``,
        or ``parameters`` for a family in named parameters).
    dependence : str or None
        For a family in named parameters: how its coefficients depend on them
        (``"box"``, ``"affine"``, ``"multilinear"``, ``"polynomial"``), which chose
        the method.
    mapping : dict or None
        For the mapping theorem (``method = "mapping"``): ``certified_fraction``
        (share of the box certified), ``boxes`` (examined), ``budget``,
        ``open_boxes``; ``robustly_stable`` is then None when the budget ran out.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial, check_interval_polynomial
    >>> v = check_interval_polynomial(IntervalPolynomial([1, 1, 1], [2, 2, 1]))
    >>> v.robustly_stable, v.method
    (True, 'vertices')
    >>> import kharitonov_ude as ku
    >>> verdict = ku.check_design(ku.example("first-order").with_T(2.0))   # needs T < 1
    >>> verdict.robustly_stable, verdict.counterexample, verdict.kind
    (False, (-2.0,), 'ude')
    >>> [v.name for v in verdict.vertices if not v.hurwitz]
    ['P11', 'P12']
    """

    robustly_stable: bool
    vertices: tuple[VertexVerdict, ...]
    counterexample: tuple[float, ...] | None
    kind: str
    warnings: tuple[str, ...] = ()
    method: str = "vertices"
    reason: str = ""
    segments: tuple[SegmentVerdict, ...] = ()
    counterexample_coefficients: tuple[float, ...] | None = None
    counterexample_member: dict | None = None
    dependence: str | None = None
    mapping: dict | None = None

    def to_dict(self) -> dict:
        out = {
            "kind": self.kind,
            "robustly_stable": self.robustly_stable,
            "method": self.method,
        }
        if self.dependence is not None:
            out["dependence"] = self.dependence
        if self.mapping is not None:
            out.update(self.mapping)
        out["vertices"] = [v.to_dict() for v in self.vertices]
        if self.segments:
            out["segments"] = [s.to_dict() for s in self.segments]
        if self.counterexample is None:
            out["counterexample"] = None
        else:
            coeffs = self.counterexample_coefficients
            if coeffs is None:  # an interval polynomial: the member is its coefficients
                coeffs = self.counterexample
            out["counterexample"] = {"coefficients": list(coeffs), **(self.counterexample_member or {})}
        out["warnings"] = list(self.warnings)
        return out


#: Segments per dask task in :func:`check_family`.
SEGMENT_CHUNK = 256


def _floats(p) -> np.ndarray:
    return np.array([float(c) for c in p])


def point_verdicts(polys: list) -> np.ndarray:
    """Exact Hurwitz verdicts of exact polynomials: float Routh first, exact where in doubt (the
    stability layer's one decision, :func:`~kharitonov_ude.stability._segments.point_verdicts`)."""
    return hurwitz_point_verdicts(polys)


def segment_verdicts(pairs: list) -> np.ndarray:
    """Exact verdicts of segments ``(p0, p1)`` whose ends are both Hurwitz (a module-level function:
    dask workers receive it by name)."""
    return hurwitz_segment_verdicts(pairs, ends_stable=True)


def _separated(a, b, steps: int = 400):
    """``(x, y)`` with ``x < y`` between the ends ``a < b`` (rationals or isolated roots), refining
    touching isolating intervals; None when they do not separate (the same point)."""
    for _ in range(steps):
        x = a.hi if isinstance(a, rr.RealRoot) else a
        y = b.lo if isinstance(b, rr.RealRoot) else b
        if x < y:
            return x, y
        roots = [r for r in (a, b) if isinstance(r, rr.RealRoot) and not r.is_rational]
        if not roots:
            return None
        max(roots, key=lambda r: r.hi - r.lo).bisect()
    return None


def unstable_point_on_segment(p0, p1) -> Fraction:
    """A rational ``l`` in ``[0, 1]`` where ``(1 - l) p0 + l p1`` is not Hurwitz (exact), for a failing segment.

    Strictly inside an unstable piece when there is one; otherwise (the
    segment only touches the boundary) the touching point, rounded.

    Examples
    --------
    Both ends are Hurwitz, the members for ``0.2438 < l < 0.9731`` are not
    (shared/notes/families-math.md, 2.2):

    >>> unstable_point_on_segment([5, 5, 5, 3, 1], [1, 2, 3, 5, 1])
    Fraction(1, 2)
    """
    p0 = [Fraction(c) for c in p0]
    p1 = [Fraction(c) for c in p1]
    n = max(len(p0), len(p1))
    p0 += [Fraction(0)] * (n - len(p0))
    p1 += [Fraction(0)] * (n - len(p1))
    for lam in (Fraction(0), Fraction(1)):
        if not hurwitz_exact([a + lam * (b - a) for a, b in zip(p0, p1)]):
            return lam
    pieces = stable_pieces([affine_family(p0, [b - a for a, b in zip(p0, p1)])], Fraction(0), Fraction(1))
    # the complement of the pieces in (0, 1): between consecutive pieces
    ends = [(Fraction(0), True)]
    for piece in pieces:
        lo = Fraction(0) if piece.lo is None else piece.lo.root
        hi = Fraction(1) if piece.hi is None else piece.hi.root
        ends.append((lo, False))
        ends.append((hi, True))
    ends.append((Fraction(1), False))
    def member(lam):
        return [u + lam * (v - u) for u, v in zip(p0, p1)]

    candidates = []
    for (a, _), (b, _) in zip(ends[::2], ends[1::2]):
        gap = _separated(a, b)
        if gap is not None:
            lam = rr.simplest_between(*gap)
            if not hurwitz_exact(member(lam)):
                return lam
        candidates.append(a)
    for k in range(1, 1024):  # an unstable stretch the isolating intervals did not separate: scan exactly
        lam = Fraction(k, 1024)
        if not hurwitz_exact(member(lam)):
            return lam
    for root in candidates:  # a boundary point: the member there has a root on the axis
        if isinstance(root, rr.RealRoot):
            return root.lo if root.is_rational else Fraction(float(root))
    return Fraction(1, 2)  # pragma: no cover - a failing segment always has a failing point


def decide_test_set(family: PolynomialFamily, dask=None) -> RobustVerdict:
    """The verdict of a family's exact finite test set (the engine behind :func:`check`).

    Points are decided by the float Routh test where it leaves no doubt and
    exactly otherwise; segments by a float Bialas test where it leaves no
    doubt and by the exact segment test otherwise.  With ``dask``
    (``"local"``, an address or a Client) the segments are decided in chunks
    on dask workers: the same exact verdicts.  A discrete family: the edge
    theorem on the unit disc.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial
    >>> decide_test_set(IntervalPolynomial([9.5, 14, 6, 1], [10.5, 18, 8, 1]).family()).robustly_stable
    True
    """
    if family.domain == "discrete":
        return _check_schur(family)
    tests = family.tests
    points = [t for t in tests if not t.is_segment]
    segs = [t for t in tests if t.is_segment]
    # every segment end is a point to test too; hashing a tuple of Fractions is slow (decimal denominators
    # more so), so each end object is hashed once: segments share their end objects
    ends: dict = {}
    slot: dict[int, int] = {}
    for t in segs:
        for p in (t.start, t.end):
            if id(p) not in slot:
                slot[id(p)] = ends.setdefault(p, len(ends))
    polys = [t.start for t in points] + list(ends)
    verdict = point_verdicts(polys)
    point_ok = verdict[: len(points)]
    end_ok = verdict[len(points):]
    pending = [i for i, t in enumerate(segs) if end_ok[slot[id(t.start)]] and end_ok[slot[id(t.end)]]]
    seg_ok = np.zeros(len(segs), dtype=bool)
    pairs = [(segs[i].start, segs[i].end) for i in pending]
    if dask is None or not pairs:
        seg_ok[pending] = segment_verdicts(pairs)
    else:  # a long edge sweep: chunks of segments on dask workers (each verdict is exact: same answer)
        from .._parallel import map_chunks

        chunks = [(pairs[i : i + SEGMENT_CHUNK],) for i in range(0, len(pairs), SEGMENT_CHUNK)]
        seg_ok[pending] = np.concatenate(map_chunks(segment_verdicts, chunks, dask=dask))
    floats = [tuple(_floats(t.start).tolist()) for t in points]
    real_parts = max_real_parts_agreeing(floats, point_ok) if floats else []
    vertices = tuple(
        VertexVerdict(t.name, c, bool(h), float(r), tuple(t.start_member) if family.kind == "ude" else None)
        for t, c, h, r in zip(points, floats, point_ok, real_parts)
    )
    segments = tuple(
        SegmentVerdict(t.name, tuple(_floats(t.start).tolist()), tuple(_floats(t.end).tolist()), bool(ok),
                       tuple(t.start_member), tuple(t.end_member))
        for t, ok in zip(segs, seg_ok)
    )
    stable = bool(point_ok.all() and seg_ok.all())
    counterexample = coeffs = member = None
    if not stable:
        bad_point = next((t for t, ok in zip(points, point_ok) if not ok), None)
        if bad_point is not None:
            q, poly = bad_point.start_member, bad_point.start
        else:
            t = next(t for t, ok in zip(segs, seg_ok) if not ok)
            lam = unstable_point_on_segment(t.start, t.end)
            q, poly = family.member_at(t, lam), t.polynomial_at(lam)
            if family.gain_index is not None:  # the member's own polynomial (b rounded to a float)
                poly = family.polynomial(q)
        counterexample = tuple(float(x) for x in q)
        coeffs = tuple(float(c) for c in poly)
        member = family.describe_member(q)
    return RobustVerdict(stable, vertices, counterexample, family.kind, (), family.method, family.reason,
                         segments, coeffs, member)


def _check_schur(family: PolynomialFamily) -> RobustVerdict:
    """Robust Schur stability: the edge theorem on the unit disc (exact segment tests after the bilinear map)."""
    from ..stability._regions import disc, region_witness

    poly = family.polytope(MAX_EDGE_PARAMETERS)
    corners = [list(c) for c in poly.corners]
    edges = [tuple(int(x) for x in e) for e in poly.edges]
    witness = region_witness(corners, edges, disc()) if edges else None
    if not edges:
        from ..stability._regions import is_schur

        if not is_schur(corners[0]):
            witness = "nominal"
    segments: tuple = ()
    counterexample = coeffs = member = None
    if witness is not None:
        if witness == "nominal":
            q, poly_c = poly.members[0], poly.corners[0]
        elif witness.kind == "corner":
            q, poly_c = poly.members[witness.index], poly.corners[witness.index]
        else:
            element = family.edge_element(poly, witness.index)
            q, poly_c = family.member_at(element, witness.l), witness.member
            segments = (SegmentVerdict(element.name, tuple(_floats(element.start).tolist()),
                                       tuple(_floats(element.end).tolist()), False,
                                       tuple(element.start_member), tuple(element.end_member)),)
        counterexample = tuple(float(x) for x in q)
        coeffs = tuple(float(c) for c in poly_c)
        member = family.describe_member(q)
    return RobustVerdict(witness is None, (), counterexample, family.kind, (), family.method, family.reason,
                         segments, coeffs, member)


def family_dependence(family) -> str:
    """``"box"`` (generalized Kharitonov test set), ``"affine"`` (edges), ``"multilinear"`` or ``"polynomial"``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> family_dependence(ku.UncertainPolynomial("s^2 + a s + b", {"a": (1, 2), "b": (1, 3)}).family())
    'box'
    """
    if family.is_mapping:
        return family.dependence
    return "affine" if family.method == "edges" else "box"


def mapping_family_verdict(family, budget: int | None = None, dask=None) -> RobustVerdict:
    """The verdict of a family multilinear or polynomial in its parameters: the mapping theorem
    (:func:`kharitonov_ude.check_multilinear`), None when ``budget`` runs out first.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> fam = ku.UncertainPolynomial("(s + a)(s + b)(s + 1) + 1/2", {"a": (1, 2), "b": (1, 2)}).family()
    >>> v = mapping_family_verdict(fam)
    >>> v.robustly_stable, v.method, v.mapping["certified_fraction"]
    (True, 'mapping', 1.0)
    """
    from ._mapping import MAPPING_BUDGET, check_multilinear

    result = check_multilinear(family.characteristic, family.box(), MAPPING_BUDGET if budget is None else budget,
                               dask=dask)
    counterexample = coeffs = member = None
    if result.counterexample is not None:
        q = [result.counterexample[n] for n in family.names]
        counterexample = tuple(float(x) for x in q)
        coeffs = tuple(float(c) for c in result.counterexample_coefficients)
        member = {"parameters": dict(zip(family.names, counterexample)),
                  "parameters_exact": {n: str(x) for n, x in zip(family.names, q)}}
    mapping = {"certified_fraction": result.certified_fraction, "boxes": result.boxes, "budget": result.budget,
               "open_boxes": result.open_boxes}
    return RobustVerdict(result.robustly_stable, (), counterexample, family.kind, (), "mapping", family.reason,
                         (), coeffs, member, family.dependence, mapping)


def check(target, *, T: float | None = None, budget: int | None = None, dask=None) -> RobustVerdict:
    """Robust stability of any model: the one front door for verdicts.

    A UDE design (canonical or in physical parameters), an interval
    polynomial, a fixed-controller loop, an affine polytope, a polynomial or
    a loop in named parameters, or a family model (``model.family()``): the
    same verdict, with the same fields, whichever is passed.  The family's
    exact finite test set decides it, or, for a family multilinear or
    polynomial in its parameters, the mapping theorem.

    Parameters
    ----------
    target
        Any model of a registered kind (:mod:`kharitonov_ude.families._kinds`) or its family model.
    T : float, optional
        The filter time constant, overriding the design's own (UDE designs only; refused for the
        kinds without one).
    budget : int, optional
        Most sub-boxes the mapping test examines (families multilinear or
        polynomial in their parameters; default
        :data:`kharitonov_ude.analysis._mapping.MAPPING_BUDGET`).  When it runs
        out the verdict's ``robustly_stable`` is None.  A finite test set needs no budget.
    dask : None, str or distributed.Client
        Run the mapping test's sub-boxes, or a long list of segments (edges),
        on dask (``"local"`` or a scheduler address); same answer.

    Returns
    -------
    RobustVerdict
        ``robustly_stable`` True, False or None (budget); ``method``; an
        unstable member as ``counterexample`` (its parameters),
        ``counterexample_coefficients`` (its polynomial) and
        ``counterexample_member`` (as the JSON shows it); the design warnings
        of a UDE design; ``dependence`` for a family in named parameters.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial, example
    >>> check(example("servo")).method
    'vertices'
    >>> check(example("first-order"), T=2.0).robustly_stable        # the example's own T = 0.01; T < 1 is needed
    False
    >>> p = IntervalPolynomial([1, -1, 1], [2, 2, 1])
    >>> check(p).counterexample_coefficients == check(p.family()).counterexample_coefficients == (1.0, -1.0, 1.0)
    True
    """
    family = family_of(target, T, "a robustness check needs")  # a model of a registered kind, T only where it has one
    if family.is_mapping:
        verdict = mapping_family_verdict(family, budget, dask)
    else:
        verdict = decide_test_set(family, dask)
        if family.kind == "parametric":
            verdict = replace(verdict, dependence=family_dependence(family))
    if kind_of(target).has_T:
        verdict = replace(verdict, warnings=target.warn())
    return verdict


def check_family(family: PolynomialFamily, dask=None) -> RobustVerdict:
    """Robust stability of a family model: :func:`check` (kept as the documented name).

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial
    >>> check_family(IntervalPolynomial([9.5, 14, 6, 1], [10.5, 18, 8, 1]).family()).robustly_stable
    True
    """
    if kind_of(family) is not FAMILY_KIND:
        raise SpecError("family", f"expected a PolynomialFamily, got {describe(family)}")
    return check(family, dask=dask)


def check_design(design: UDEDesign, T: float | None = None) -> RobustVerdict:
    """Robust stability of a UDE design over its whole plant box (the paper's theorem, generalised).

    For the paper's filter ``1/(T s + 1)`` and a known gain the loop is
    robustly stable iff the four polynomials ``Pm + Pk + T s P_pq`` are
    Hurwitz; other filters and an uncertain gain use the exact test set of
    :meth:`UDEDesign.family` (segments where vertices are not enough).

    Parameters
    ----------
    design : UDEDesign
    T : float, optional
        Filter time constant; default ``design.T``.

    Returns
    -------
    RobustVerdict
        With ``counterexample`` the ``f`` (and ``b``) of an unstable member.

    Warns
    -----
    KharitonovWarning
        When the reference model or ``Pm + Pk`` is not Hurwitz (the messages
        are also in ``RobustVerdict.warnings``).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> check_design(example("servo")).robustly_stable
    True
    """
    return check(ude_design("design", design), T=T)


def check_interval_polynomial(family: IntervalPolynomial) -> RobustVerdict:
    """Robust stability of an interval polynomial (Kharitonov's theorem).

    Every member is Hurwitz iff ``K1..K4`` are.

    Examples
    --------
    ``s^3 + [6,8]s^2 + [14,18]s + [9.5,10.5]`` is robustly stable
    (Bhattacharyya, Chapellat & Keel, *Robust Control*, Ex. 6.1):

    >>> fam = IntervalPolynomial((9.5, 14, 6, 1), (10.5, 18, 8, 1))
    >>> check_interval_polynomial(fam).robustly_stable
    True
    """
    return check(interval_polynomial("family", family))
