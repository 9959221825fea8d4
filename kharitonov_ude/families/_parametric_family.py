"""Families ``p(s, q)``, ``q`` in a parameter box, and the exact test their dependence class allows.

A characteristic polynomial written in physical parameters (``J s^2 + bs s + ks``,
``(J s^2 + bs s + ks)(tau s + 1)``) is decided by the strongest exact result that
applies to the way its coefficients depend on the parameters (fixed parameters,
``lo == hi``, are substituted first and do not count):

``"box"``
    The family is ``F0 + sum_j F_j P_j(s, q)`` with fixed polynomials ``F_j`` and
    plant polynomials ``P_j`` whose coefficients are affine in parameters that
    appear in no other coefficient and no other ``P_j``: each ``P_j`` is an
    interval polynomial.  The generalized Kharitonov theorem (Chapellat &
    Bhattacharyya, IEEE TAC 34(3), 1989) gives the test set: the Kharitonov
    vertices when every multiplier ``F_j`` has the special form
    ``s^t (a s + b) U(s) R(s)``, else also the extremal segments (one ``P_l`` along
    a Kharitonov segment, the others at vertices).  Each vertex of an interval
    polynomial is a corner of the parameter box, so the test set is one of
    parameter points and segments.
``"affine"``
    Every coefficient affine in the parameters: a polytope of polynomials,
    decided by the edge theorem (Bartlett, Hollot & Lin 1988) on the
    ``d 2^(d-1)`` edges of the box.
``"multilinear"``, ``"polynomial"``
    Products of parameters (an actuator lag ``tau`` times ``J``): the mapping
    theorem with subdivision (:func:`kharitonov_ude.check_multilinear`).

The first two are :class:`PolynomialFamily` objects (kind ``"parametric"``), so
every analysis of the package reads them; the last is a
:class:`ParametricFamily`, which samples like one (``lower``, ``upper``,
``polynomials_columns``) and is decided by the mapping test.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from .._validate import describe, exact_number, quote, real_number
from ._family import (
    KHARITONOV_SEGMENTS,
    PolynomialFamily,
    TestElement,
    check_degree_invariance,
    clamp_member,
    is_special_multiplier,
    kharitonov_choice,
)
from ._interval import KHARITONOV_PATTERN
from ._kinds import FAMILY_KIND, named_member, register_kind
from ._parametric import ParametricPolynomial, check_names, from_terms
from ..exact._poly import box_corners  # the one corner enumerator (also imported from here by others)

__all__ = [
    "ParametricFamily",
    "parameter_box",
    "over_names",
    "substitute_fixed",
    "free_dependence",
    "classify_family",
    "GKTGroup",
    "MAX_GKT_GROUPS",
    "MAX_EDGE_PARAMETERS",
]

#: Most plant polynomials in a generalized Kharitonov test set (``m 4^m`` segments: 192 for m = 3).
MAX_GKT_GROUPS = 3

#: Most uncertain parameters of an affine family (``d 2^(d-1)`` edges: 524 288 for d = 16).
MAX_EDGE_PARAMETERS = 16


# ----------------------------------------------------------------------------
# parameter boxes
# ----------------------------------------------------------------------------


def parameter_box(field: str, ranges) -> tuple[tuple[str, ...], tuple[float, ...], tuple[float, ...]]:
    """Names and bounds of a box given as ``{name: (lo, hi)}`` (``lo == hi`` fixes a parameter).

    Examples
    --------
    >>> parameter_box("parameters", {"J": (3.6e-4, 4.4e-4), "bs": [0, 0.01]})
    (('J', 'bs'), (0.00036, 0.0), (0.00044, 0.01))
    >>> parameter_box("parameters", {"J": (2, 1)})
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: parameters.J: reversed range: lower bound 2.0 exceeds upper bound 1.0
    """
    if not isinstance(ranges, Mapping):
        raise SpecError(field, f"expected a table of parameter ranges NAME = [lo, hi], got {describe(ranges)}")
    names, lower, upper = [], [], []
    for name, r in ranges.items():
        if not isinstance(name, str):
            raise SpecError(field, f"expected parameter names as strings, got {describe(name)}")
        sub = f"{field}.{quote(name)}"
        check_names(sub, [name])
        if isinstance(r, (str, bytes, Mapping)) or not hasattr(r, "__len__") or len(r) != 2:
            raise SpecError(sub, f"expected a range [lo, hi], got {describe(r)}")
        lo, hi = real_number(f"{sub}[0]", r[0]), real_number(f"{sub}[1]", r[1])
        if exact_number(sub, lo) > exact_number(sub, hi):
            raise SpecError(sub, f"reversed range: lower bound {lo!r} exceeds upper bound {hi!r}")
        names.append(name)
        lower.append(lo)
        upper.append(hi)
    return tuple(names), tuple(lower), tuple(upper)


def over_names(field: str, poly: ParametricPolynomial, names: tuple[str, ...]) -> ParametricPolynomial:
    """``poly`` over the parameter names ``names`` (its own names must be among them).

    Examples
    --------
    >>> s, k = ParametricPolynomial.symbols(["k"])
    >>> over_names("p", s + k, ("J", "k")).names
    ('J', 'k')
    """
    if poly.names == names:
        return poly
    degrees = poly.parameter_degrees()
    unknown = [n for n, e in zip(poly.names, degrees) if e and n not in names]
    if unknown:
        raise SpecError(field, f"uses the parameter {unknown[0]!r}, which has no range (declared: "
                        f"{', '.join(names) or 'none'})")
    where = [names.index(n) if n in names else None for n in poly.names]
    terms = {}
    for (k, exps), c in poly.terms().items():
        e = [0] * len(names)
        for j, x in zip(where, exps):
            if x:
                e[j] = x
        terms[(k, tuple(e))] = c
    return from_terms(names, terms)


def substitute_fixed(poly: ParametricPolynomial, lower, upper) -> ParametricPolynomial:
    """``poly`` with every parameter whose range is one point replaced by its value (same names).

    Examples
    --------
    >>> s, J, k = ParametricPolynomial.symbols(["J", "k"])
    >>> substitute_fixed(J * s + k, (2.0, 0.0), (2.0, 1.0)).to_text()
    '2 s + k'
    """
    fixed = {j: Fraction(lo) for j, (lo, hi) in enumerate(zip(lower, upper)) if lo == hi}
    if not fixed:
        return poly
    terms: dict = {}
    for (k, exps), c in poly.terms().items():
        e = list(exps)
        for j, v in fixed.items():
            if e[j]:
                c = c * v ** e[j]
                e[j] = 0
        key = (k, tuple(e))
        terms[key] = terms.get(key, Fraction(0)) + c
    return from_terms(poly.names, terms)


def free_dependence(poly: ParametricPolynomial, lower, upper) -> str:
    """The dependence class of ``poly`` on its uncertain (``lo < hi``) parameters."""
    return substitute_fixed(poly, lower, upper).dependence


# ----------------------------------------------------------------------------
# the family model of the mapping test
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ParametricFamily:
    """A family ``p(s, q)``, ``q`` in a box, whose coefficients are multilinear or polynomial in ``q``.

    The family model of the dependence classes that no finite test set
    decides: :func:`kharitonov_ude.check` uses the mapping theorem on it; it
    samples like a :class:`PolynomialFamily` (``lower``, ``upper``,
    ``polynomials_columns``), so the Monte Carlo and the root clouds read it.

    Attributes
    ----------
    kind : str
        ``"parametric"``.
    names : tuple of str
    lower, upper : tuple of float
        The box; ``lo == hi`` fixes a parameter.
    characteristic : ParametricPolynomial
        ``p(s, q)``, exact, over ``names``.
    dependence : str
        ``"multilinear"`` or ``"polynomial"`` (on the uncertain parameters).
    method : str
        ``"mapping"``.
    reason : str
    tests : tuple
        Empty: no finite test set decides this class.
    domain : str
        ``"continuous"``.

    Examples
    --------
    >>> from kharitonov_ude import parse_polynomial
    >>> p = parse_polynomial("(s + a)(s + b)(s + 1) + 1/2", ("a", "b"))
    >>> fam = classify_family(p, ("a", "b"), (1.0, 1.0), (2.0, 2.0))
    >>> type(fam).__name__, fam.dependence, fam.method
    ('ParametricFamily', 'multilinear', 'mapping')
    >>> fam.polynomials([[1.0, 1.0]]).tolist()        # (s + 1)^3 + 1/2
    [[1.5, 3.0, 3.0, 1.0]]
    """

    kind: str
    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    characteristic: ParametricPolynomial
    dependence: str
    method: str = "mapping"
    reason: str = ""
    tests: tuple = ()
    domain: str = "continuous"

    @property
    def dimension(self) -> int:
        return len(self.names)

    @property
    def degree(self) -> int:
        return self.characteristic.degree

    gain_index = None
    #: Decided by the mapping theorem, not by a finite test set.
    is_mapping = True

    def polynomial(self, q) -> tuple[Fraction, ...]:
        """The member at ``q`` (floats taken exactly), lowest power first."""
        return self.characteristic.evaluate(list(q))

    def polynomials_columns(self, cols: np.ndarray) -> np.ndarray:
        """Members column-wise, ``(m + 1, N)``, from parameters column-wise ``(d, N)`` (floats)."""
        cols = np.asarray(cols, dtype=float)
        return np.ascontiguousarray(self.characteristic.evaluate_batch(cols.T).T)

    def polynomials(self, Q) -> np.ndarray:
        """Members of many parameter vectors at once: ``(N, d) -> (N, m + 1)`` (floats)."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if Q.shape[1] != self.dimension and Q.size == 0:
            Q = Q.reshape(0, self.dimension)
        return self.characteristic.evaluate_batch(Q)

    def describe_member(self, q) -> dict:
        """``{"parameters": {name: value}}``, as the JSON counterexample shows a member (in the closed box)."""
        return named_member(self, list(clamp_member(q, self.lower, self.upper)))

    def centre(self) -> tuple[float, ...]:
        return tuple((a + b) / 2 for a, b in zip(self.lower, self.upper))

    def free_parameters(self) -> list[int]:
        return [j for j, (a, b) in enumerate(zip(self.lower, self.upper)) if a != b]

    def box(self) -> list[tuple[Fraction, Fraction]]:
        """The box exactly (each float bound as the rational it is), in the order of ``names``."""
        return [(Fraction(a), Fraction(b)) for a, b in zip(self.lower, self.upper)]

    def to_dict(self) -> dict:
        return {
            "domain": self.domain,
            "kind": self.kind,
            "parameters": {n: [lo, hi] for n, lo, hi in zip(self.names, self.lower, self.upper)},
            "dependence": self.dependence,
            "method": self.method,
            "reason": self.reason,
            "tests": [],
        }


register_kind(ParametricFamily, FAMILY_KIND)


# ----------------------------------------------------------------------------
# classification and test sets
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class GKTGroup:
    """One term ``F P(s, q)`` of ``F0 + sum_j F_j P_j``: a fixed multiplier and a plant polynomial.

    Attributes
    ----------
    label : str
        Names the polynomial in test names (``"den"``, ``"Np"``).
    multiplier : tuple of Fraction
        ``F``, lowest power first.
    polynomial : ParametricPolynomial
        ``P(s, q)`` over the family's names.
    """

    label: str
    multiplier: tuple
    polynomial: ParametricPolynomial
    special: bool | None = None  # None: test the multiplier; False: treat it as not special


def _placement(poly: ParametricPolynomial, free: set[int]) -> dict[int, tuple[int, Fraction]] | None:
    """For an interval polynomial in its free parameters: ``{parameter: (power of s, weight)}``;
    None when some free parameter is not affine or appears in two coefficients."""
    out: dict[int, tuple[int, Fraction]] = {}
    for k, coeff in enumerate(poly.coefficients):
        for exps, c in coeff:
            used = [j for j, e in enumerate(exps) if e]
            if not used:
                continue
            if len(used) > 1 or exps[used[0]] > 1 or used[0] not in free:
                return None
            j = used[0]
            if j in out:
                return None  # twice (two coefficients): not a box
            out[j] = (k, c)
    return out


def _gkt_structure(groups, lower, upper):
    """The groups' parameter placements, when the family is ``F0 + sum F_j P_j`` with
    independent interval polynomials ``P_j``; else None."""
    free = {j for j, (a, b) in enumerate(zip(lower, upper)) if a != b}
    seen: set[int] = set()
    out = []
    for g in groups:
        p = substitute_fixed(g.polynomial, lower, upper)
        place = _placement(p, free)
        if place is None or seen & set(place):
            return None
        seen |= set(place)
        out.append((g, place))
    return out


def _vertex(place: dict, pattern: str, lower, upper) -> dict[int, float]:
    """The parameters of the Kharitonov vertex ``pattern`` of one interval polynomial."""
    out = {}
    for j, (k, w) in place.items():
        up = kharitonov_choice(pattern, k)
        out[j] = upper[j] if (w > 0) == up else lower[j]
    return out


def classify_family(characteristic: ParametricPolynomial, names, lower, upper, groups=None, *,
                    field: str = "polynomial", what: str = "the characteristic polynomial", labels=None,
                    reasons=None):
    """The family model of ``characteristic`` over the box: a :class:`PolynomialFamily` (kind
    ``"parametric"``) with the exact test set of its class, or a :class:`ParametricFamily`.

    Parameters
    ----------
    characteristic : ParametricPolynomial
        ``p(s, q)`` over ``names``.
    names, lower, upper
        The box (floats; ``lo == hi`` fixes a parameter).
    groups : sequence of GKTGroup, optional
        The structure ``p = F0 + sum_j F_j P_j`` when the caller knows it (a
        UDE loop: ``F = b0 (Df - Nf)``, ``P = den``; a fixed controller around
        a plant: ``Nc Np + Dc Dp``).  Default: one group, ``F = 1``, ``P = p``.
    field, what : str
        For the error messages (degree invariance).
    labels : dict, optional
        Names of the four vertices when there is one group (default ``K1..K4``;
        the UDE uses the paper's ``P11, P12, P21, P22``).
    reasons : dict, optional
        ``{"vertices": text, "segments": text}``: why the GKT test set suffices,
        in the caller's words.

    Returns
    -------
    PolynomialFamily or ParametricFamily

    Raises
    ------
    SpecError
        The degree is not the same for every member (field ``field``), or more
        than :data:`MAX_EDGE_PARAMETERS` uncertain parameters of an affine family.

    Examples
    --------
    >>> from kharitonov_ude import parse_polynomial
    >>> p = parse_polynomial("J s^2 + bs s + ks", ("J", "bs", "ks"))
    >>> fam = classify_family(p, ("J", "bs", "ks"), (1.0, 0.0, 1.0), (2.0, 1.0, 3.0))
    >>> fam.kind, fam.method, [t.name for t in fam.tests]
    ('parametric', 'vertices', ['K1', 'K2', 'K3', 'K4'])
    >>> q = parse_polynomial("s^2 + a s + a + b", ("a", "b"))
    >>> classify_family(q, ("a", "b"), (1.0, 0.0), (2.0, 1.0)).method     # a in two coefficients
    'edges'
    """
    names = tuple(names)
    lower = tuple(real_number("lower", x) for x in lower)  # floats that keep an exact bound exact
    upper = tuple(real_number("upper", x) for x in upper)
    if groups is None:
        groups = [GKTGroup("p", (Fraction(1),), characteristic)]
    dependence = free_dependence(characteristic, lower, upper)
    structure = _gkt_structure(groups, lower, upper) if dependence in ("box", "affine") else None
    if dependence not in ("box", "affine"):
        _lead_sign(field, characteristic, lower, upper, what)
        free = [names[j] for j, (a, b) in enumerate(zip(lower, upper)) if a != b]
        return ParametricFamily(
            "parametric", names, lower, upper, characteristic, dependence, "mapping",
            f"the coefficients are {dependence} in the parameters ({', '.join(free)}): the mapping theorem (the "
            "value set lies in the convex hull of the vertex images; de Gaston & Safonov 1988) on sub-boxes, "
            "refined until every sub-box is certified or an unstable member is found and checked exactly")
    # affine in the uncertain parameters: p = A + sum_j q_j C_j, exactly, the fixed ones inside A
    A, C = substitute_fixed(characteristic, lower, upper).affine_parts()
    top = check_degree_invariance(field, A, C, lower, upper, what)
    A = A[: top + 1] + (Fraction(0),) * max(0, top + 1 - len(A))
    C = tuple(tuple(c[: top + 1]) + (Fraction(0),) * max(0, top + 1 - len(c)) for c in C)
    zero = (Fraction(0),) * len(A)
    fam = PolynomialFamily("parametric", names, lower, upper, A, zero, C, None, None, "vertices", "", ())
    if structure is not None and len([g for g, place in structure if place]) <= MAX_GKT_GROUPS:
        return _gkt(fam, structure, labels, reasons)
    return _edges(fam)


def _gkt(fam: PolynomialFamily, structure, labels, reasons) -> PolynomialFamily:
    lower, upper = fam.lower, fam.upper
    moving = [(g, place) for g, place in structure if place]
    special = [is_special_multiplier(g.multiplier) if g.special is None else g.special for g, _ in moving]
    base = list(lower)

    def member(choice: dict) -> tuple[float, ...]:
        q = list(base)
        for j, v in choice.items():
            q[j] = v
        return tuple(q)

    vertices = [{k: _vertex(place, pat, lower, upper) for k, pat in KHARITONOV_PATTERN.items()}
                for _, place in moving]
    single = len(moving) == 1
    labels = labels or {k: k for k in KHARITONOV_PATTERN}
    tests: list[TestElement] = []
    seen: set = set()

    def add(name, a, b=None):
        if b is not None and a == b:
            b = None
        key = (a, b) if b is None else tuple(sorted((a, b)))
        if key in seen:
            return
        seen.add(key)
        tests.append(TestElement(name, fam.polynomial(a), None if b is None else fam.polynomial(b), a, b))

    if not moving:
        add("nominal", member({}))
    elif single and not special[0]:
        for a, c in KHARITONOV_SEGMENTS:
            add(f"{a}-{c}", member(vertices[0][a]), member(vertices[0][c]))
    else:
        keys = list(labels) if single else list(KHARITONOV_PATTERN)
        for combo in itertools.product(keys, repeat=len(moving)):
            choice = {}
            for v, k in zip(vertices, combo):
                choice.update(v[k])
            name = labels[combo[0]] if single else " ".join(f"{g.label}:{k}" for (g, _), k in zip(moving, combo))
            add(name, member(choice))
        for l, ((gl, _), ok) in enumerate(zip(moving, special)):
            if ok:
                continue
            others = [i for i in range(len(moving)) if i != l]
            for (a, c), combo in itertools.product(KHARITONOV_SEGMENTS, itertools.product(keys, repeat=len(others))):
                start, end = dict(vertices[l][a]), dict(vertices[l][c])
                for i, k in zip(others, combo):
                    start.update(vertices[i][k])
                    end.update(vertices[i][k])
                parts = {l: f"{gl.label}:{a}-{c}"}
                parts.update({i: f"{moving[i][0].label}:{k}" for i, k in zip(others, combo)})
                add(" ".join(parts[i] for i in range(len(moving))), member(start), member(end))
    segs = any(t.is_segment for t in tests)
    method = "segments" if segs else "vertices"
    reasons = reasons or {}
    if method in reasons:
        reason = reasons[method]
    elif single and method == "vertices":
        reason = ("each coefficient is affine in parameters that appear in no other coefficient: an interval "
                  "polynomial, so Kharitonov's theorem (generalized Kharitonov theorem for its multiplier) "
                  "decides on its four vertices")
    elif single:
        reason = ("an interval polynomial in its parameters times a multiplier without the special form "
                  "s^t (a s + b) U(s) R(s): the generalized Kharitonov theorem tests its four Kharitonov segments")
    elif method == "vertices":
        reason = ("generalized Kharitonov theorem: independent interval polynomials whose multipliers all have "
                  f"the special form s^t (a s + b) U(s) R(s), so the {len(tests)} Kharitonov vertex combinations "
                  "decide")
    else:
        which = ", ".join(g.label for (g, _), ok in zip(moving, special) if not ok)
        reason = ("generalized Kharitonov theorem: independent interval polynomials; the multiplier of "
                  f"{which} lacks the special form s^t (a s + b) U(s) R(s), so the extremal segments along "
                  "which it moves are tested with the vertices")
    return replace(fam, method=method, reason=reason, tests=tuple(tests))


def _edges(fam: PolynomialFamily) -> PolynomialFamily:
    free = fam.free_parameters()
    if len(free) > MAX_EDGE_PARAMETERS:
        raise SpecError("parameters", f"{len(free)} uncertain parameters: the edge theorem tests d 2^(d-1) edges, "
                        f"above the limit d = {MAX_EDGE_PARAMETERS}")
    poly = fam.polytope(MAX_EDGE_PARAMETERS)
    names = fam.names
    tests = []
    if not len(poly.edges):
        tests.append(TestElement("nominal", poly.corners[0], None, poly.members[0]))
    for a, b in poly.edges:
        qa, qb = poly.members[a], poly.members[b]
        moving = next(j for j in free if qa[j] != qb[j])
        fixed = ", ".join(f"{names[j]}={'lo' if qa[j] == fam.lower[j] else 'hi'}" for j in free if j != moving)
        tests.append(TestElement(names[moving] + (f" ({fixed})" if fixed else ""), poly.corners[a],
                                 poly.corners[b], qa, qb))
    return replace(fam, method="edges", tests=tuple(tests), reason=(
        "the coefficients are affine in the parameters, some of which enter several coefficients: a polytope of "
        "polynomials, so by the edge theorem (Bartlett, Hollot & Lin 1988) its "
        + ("one box edge decides" if len(poly.edges) == 1 else f"{len(poly.edges)} box edges decide")))


def _lead_sign(field: str, poly: ParametricPolynomial, lower, upper, what: str) -> None:
    """Refuse a leading coefficient that vanishes or changes sign over the box (degree invariance).

    Exact when it is multilinear in the parameters (its extremes are at vertices of the box);
    a polynomial one is left to the mapping test, which subdivides to decide it."""
    m = poly.degree
    lead = substitute_fixed(from_terms(poly.names, {(0, e): c for (k, e), c in poly.terms().items() if k == m}),
                            lower, upper)
    if lead.dependence == "polynomial":
        return
    used = [j for j, e in enumerate(lead.parameter_degrees()) if e]
    box = [(Fraction(lo), Fraction(hi if j in used else lo)) for j, (lo, hi) in enumerate(zip(lower, upper))]
    values = [lead.evaluate(q)[0] for q in box_corners(box)]
    lo, hi = min(values), max(values)
    if lo <= 0 <= hi:
        raise SpecError(field, f"the leading coefficient (of s^{m}) of {what} ranges over [{float(lo):.6g}, "
                        f"{float(hi):.6g}], which holds 0: the degree must be the same for every member")
