"""The family model: what every analysis reads.

A :class:`PolynomialFamily` is a set of characteristic polynomials indexed by a
parameter box, together with the finite *test set* (points and segments of
polynomials) that decides its robust stability exactly and the reason it
suffices.  Every family kind of the package builds one:

* an interval polynomial (Kharitonov: four vertices),
* the UDE loop with any filter and, optionally, an uncertain input gain
  (generalized Kharitonov theorem with one interval polynomial: vertices or
  the four Kharitonov segments; over a gain interval, each of them swept in
  the gain),
* a fixed controller around an interval plant (GKT with two interval
  polynomials: 16 vertices and, unless both multipliers have the special
  form, 32 extremal segments),
* an affine polytope of polynomials (edge theorem: every box edge).

Members are ``p(q) = A + (r(q) - 1) B + r(q) sum_j q_j C_j``; the gain ``r`` is
1 except for a UDE loop with an uncertain input gain, where ``r = b0 / b``
(then ``p`` is affine in ``(r, r q)``, and the family is a polytope there).  Along any
segment of the test set (and any edge of :meth:`PolynomialFamily.polytope`)
the polynomial is affine in the segment parameter, so the exact segment test
decides it.  Coefficients are lowest power first and exact (``Fraction``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from ..exact import _exactpoly as xp
# exact_poly, pad, poly_add, poly_mul, poly_scale: the kernel's, re-exported for the family modules
from ..exact._poly import (  # noqa: F401
    Poly, box_corners, denominator_lcm, exact_poly, pad, poly_add, poly_mul, poly_scale,
)
from ..stability._routh import root_counts_exact
from ._kinds import FAMILY_KIND, register_kind

__all__ = [
    "KHARITONOV_SEGMENTS",
    "TestElement",
    "PolynomialFamily",
    "Polytope",
    "exact_poly",
    "poly_add",
    "poly_mul",
    "poly_scale",
    "is_special_multiplier",
    "kharitonov_choice",
    "lead_coefficient_range",
    "check_degree_invariance",
    "MAX_EDGE_PARAMETERS",
    "pad",
    "clamp_member",
]

#: The four Kharitonov segments: pairs of Kharitonov polynomials sharing their
#: even part (K1, K3 and K2, K4 share ... see below) or their odd part.  With
#: K1 = lluu, K2 = uull, K3 = luul, K4 = ullu: K1/K3 share the even part (l, u
#: at s^0, s^2), K2/K4 too; K1/K4 share the odd part, K2/K3 too.  The diagonals
#: K1/K2 and K3/K4 are never needed (shared/notes/families-math.md, 1.1).
KHARITONOV_SEGMENTS = (("K1", "K3"), ("K1", "K4"), ("K2", "K3"), ("K2", "K4"))


#: Uncertain parameters above which the ``d 2^(d-1)`` edges of a box are too many to test one by one.
MAX_EDGE_PARAMETERS = 16


def clamp_member(q, lower, upper) -> tuple[float, ...]:
    """``q`` with each entry clamped into ``[lower_j, upper_j]`` (floats, compared exactly).

    A member computed by a division (``b = b0 / r``) or an interpolation in floats may
    land an ulp outside its interval; a reported member must lie in the closed box.

    Examples
    --------
    >>> clamp_member([1.5739999999999998, 0.5], [1.574, 0.0], [2.071, 1.0])
    (1.574, 0.5)
    """
    return tuple(min(max(float(x), float(lo)), float(hi)) for x, lo, hi in zip(q, lower, upper))


def is_special_multiplier(F) -> bool:
    """Whether ``F`` has the form ``s^t (a s + b) U(s) R(s)`` of the generalized Kharitonov theorem.

    ``U`` anti-Hurwitz, ``R`` even or odd (Chapellat & Bhattacharyya 1989;
    Bhattacharyya, Chapellat & Keel 1995, ch. 7).  For such multipliers the
    vertex polynomials decide the family; otherwise the extremal segments must
    be tested.  Exact test (shared/notes/families-math.md, 1.2): with
    ``R = gcd(F(s), F(-s))`` (even or odd, it absorbs ``s^t`` and every root on
    the imaginary axis), ``F`` is special iff ``F / R`` has at most one root
    with ``Re <= 0``.

    Examples
    --------
    >>> is_special_multiplier([0, 1])           # T s
    True
    >>> is_special_multiplier([0, 2, 1])        # s (s + 2), for Gf = 1/(Ts+1)^2
    True
    >>> is_special_multiplier([0, 3, 3, 1])     # s (s^2 + 3 s + 3), for Gf = 1/(Ts+1)^3
    False
    """
    from .._validate import coefficients

    F = xp.trim([Fraction(c) for c in coefficients("multiplier", F, exact=True)])  # no str, dict, set, inf
    if not F:
        raise SpecError("multiplier", "the zero polynomial")
    if len(F) == 1:
        return True
    R = xp.gcd_poly(F, xp.mirror(F))
    Q, rem = xp.divmod_poly(F, R)
    assert not xp.trim(rem)
    Q = xp.trim(Q)
    if len(Q) <= 2:
        return True
    lhp, imag, _rhp = root_counts_exact(Q)
    return lhp + imag <= 1


def kharitonov_choice(pattern: str, i: int, negative_lead: bool = False) -> bool:
    """Whether a Kharitonov polynomial with ``pattern`` (e.g. ``"lluu"``) takes the
    upper bound at ``s^i`` (the roles swap for a negative leading coefficient).

    Examples
    --------
    >>> [kharitonov_choice("lluu", i) for i in range(4)]
    [False, False, True, True]
    """
    return (pattern[i % 4] == "u") != negative_lead


def lead_coefficient_range(constant, directions, lower, upper, degree: int) -> tuple[Fraction, Fraction]:
    """Exact range of the ``s^degree`` coefficient of ``constant + sum q_j directions_j`` over the box.

    Examples
    --------
    >>> lead_coefficient_range((0, 1), [(0, 1)], [-2], [3], 1)
    (Fraction(-1, 1), Fraction(4, 1))
    """
    def coef(p):
        return Fraction(p[degree]) if degree < len(p) else Fraction(0)

    lo = hi = coef(constant)
    for d, a, b in zip(directions, lower, upper):
        w = coef(d)
        lo += min(w * Fraction(a), w * Fraction(b))
        hi += max(w * Fraction(a), w * Fraction(b))
    return lo, hi


# ----------------------------------------------------------------------------
# the types
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class TestElement:
    """A point or a segment of the exact test set.

    Attributes
    ----------
    name : str
        E.g. ``"P11"`` (a UDE vertex), ``"K1-K3"`` (a Kharitonov segment),
        ``"Np:K1 Dp:K2-K4"`` (a GKT extremal segment), ``"q2 (q1=lo)"`` (an edge).
    start, end : tuple of Fraction
        The polynomial at the start and (for a segment) at the end, exact,
        lowest power first; ``end`` is None for a point.
    start_member, end_member : tuple of float
        The family's parameters at both ends (``end_member`` None for a point).

    Examples
    --------
    >>> e = TestElement("v", exact_poly([1, 1]), None, (0.0,), None)
    >>> e.is_segment
    False
    """

    name: str
    start: Poly
    end: Poly | None
    start_member: tuple[float, ...]
    end_member: tuple[float, ...] | None = None

    @property
    def is_segment(self) -> bool:
        return self.end is not None

    def polynomial_at(self, lam) -> Poly:
        """The member polynomial at ``lam`` in ``[0, 1]`` along the segment (exact)."""
        if self.end is None:
            return self.start
        lam = Fraction(lam)
        n = max(len(self.start), len(self.end))
        a, b = pad(tuple(self.start), n), pad(tuple(self.end), n)
        return tuple(x + lam * (y - x) for x, y in zip(a, b))


@dataclass(frozen=True)
class Polytope:
    """The convex hull of the family in coefficient space: corners and edges.

    Every member lies in the polytope spanned by ``corners`` and, by the edge
    theorem (Bartlett, Hollot & Lin 1988), the family has all its roots in a
    simply connected region iff every edge does (for affine families the
    polytope *is* the family; for a UDE loop with an uncertain gain it is the
    frustum ``{(r, r f)}``, again exactly the family).

    Attributes
    ----------
    corners : tuple of tuple of Fraction
    members : tuple of tuple of float
        The parameters of each corner.
    edges : numpy.ndarray, shape (E, 2)
        Corner index pairs.

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial
    >>> IntervalPolynomial([1, 1, 1], [2, 2, 1]).family().polytope().edges.shape
    (4, 2)
    """

    corners: tuple
    members: tuple
    edges: np.ndarray = field(repr=False)


@dataclass(frozen=True, eq=False)
class PolynomialFamily:
    """A family of characteristic polynomials over a parameter box, with its exact test set.

    Members are ``p(q) = A + (r(q) - 1) B + r(q) sum_j q_j C_j`` with ``q`` in the box
    ``lower <= q <= upper``; ``r(q) = gain_nominal / q[gain_index]`` when the
    family has an uncertain input gain, else 1.

    Attributes
    ----------
    kind : str
        ``"ude"``, ``"interval"``, ``"interval_plant"``, ``"affine_polynomial"``
        or ``"parametric"`` (a polynomial in named physical parameters).
    names : tuple of str
        Parameter names (``f1..fn`` and ``b`` for a UDE loop, ``num0..``,
        ``den0..`` for an interval plant, the parameter names of a polytope
        or of a parametric family, ``c0..`` for an interval polynomial).
    lower, upper : tuple of float
        The box.
    A, B : tuple of Fraction
    C : tuple of tuple of Fraction
        One direction per parameter (zero for the gain).
    gain_index : int or None
    gain_nominal : Fraction or None
    method : str
        ``"vertices"``, ``"segments"`` or ``"edges"``: what the test set holds.
    reason : str
        Why the test set suffices.
    tests : tuple of TestElement
    domain : str
        ``"continuous"`` (stability: every root in ``Re s < 0``) or
        ``"discrete"`` (every root in ``|z| < 1``, Schur).

    Examples
    --------
    >>> from kharitonov_ude import IntervalPolynomial
    >>> fam = IntervalPolynomial([9.5, 14, 6, 1], [10.5, 18, 8, 1]).family()
    >>> fam.method, [t.name for t in fam.tests]
    ('vertices', ['K1', 'K2', 'K3', 'K4'])
    """

    kind: str
    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    A: Poly
    B: Poly
    C: tuple
    gain_index: int | None
    gain_nominal: Fraction | None
    method: str
    reason: str
    tests: tuple[TestElement, ...]
    domain: str = "continuous"

    #: Decided by its finite test set (a :class:`ParametricFamily` by the mapping theorem).
    is_mapping = False

    # -- members ---------------------------------------------------------------
    @property
    def dimension(self) -> int:
        return len(self.names)

    @property
    def degree(self) -> int:
        return len(self.A) - 1

    def _check_member(self, q, field_name: str = "q") -> tuple:
        from .._validate import real_vector

        return real_vector(field_name, q, self.dimension, "the family's parameters " + ", ".join(self.names))

    def polynomial(self, q) -> Poly:
        """The member at parameters ``q``, exactly (lowest power first).

        Examples
        --------
        >>> from kharitonov_ude import IntervalPolynomial
        >>> fam = IntervalPolynomial([1, 1], [2, 2]).family()
        >>> [float(c) for c in fam.polynomial([1.5, 2.0])]
        [1.5, 2.0]
        """
        q = exact_poly(q, "q")
        r = Fraction(1) if self.gain_index is None else self.gain_nominal / q[self.gain_index]
        # sum_j q_j C_j in integers over one common denominator (Fraction arithmetic per term is slow)
        den_c, ints = self._integer_directions()
        den_q = denominator_lcm(x for j, x in enumerate(q) if j != self.gain_index and x)
        acc = [0] * len(self.A)
        for j, (x, d) in enumerate(zip(q, ints)):
            if j == self.gain_index or not x or d is None:
                continue
            w = x.numerator * (den_q // x.denominator)
            for i, c in enumerate(d):
                if c:
                    acc[i] += w * c
        scale = den_c * den_q
        inner = [Fraction(v, scale) if v else Fraction(0) for v in acc]
        if r == 1:
            return tuple(a + x for a, x in zip(self.A, inner))
        return tuple(a + (r - 1) * b + r * x for a, b, x in zip(self.A, self.B, inner))

    def _integer_directions(self):
        cached = self.__dict__.get("_ints")
        if cached is None:
            den = denominator_lcm(c for d in self.C for c in d)
            ints = [None if not any(d) else [int(c * den) for c in d] for d in self.C]
            cached = (den, ints)
            object.__setattr__(self, "_ints", cached)
        return cached

    def gain_ratio(self, q) -> float:
        """``r = b0 / b`` at the member (1 without an uncertain gain)."""
        return 1.0 if self.gain_index is None else float(self.gain_nominal) / float(q[self.gain_index])

    def polynomials_columns(self, cols: np.ndarray) -> np.ndarray:
        """Members column-wise, ``(m + 1, N)``, from parameters column-wise ``(d, N)`` (floats).

        Examples
        --------
        >>> from kharitonov_ude import IntervalPolynomial
        >>> fam = IntervalPolynomial([1, 1], [2, 2]).family()
        >>> fam.polynomials_columns(np.array([[1.0, 2.0], [1.5, 1.5]])).tolist()
        [[1.0, 2.0], [1.5, 1.5]]
        """
        A = np.array([float(x) for x in self.A])
        N = cols.shape[1]
        inner = np.zeros((A.size, N))
        for j, d in enumerate(self.C):
            if j == self.gain_index:
                continue
            dv = np.array([float(x) for x in d])
            nz = np.flatnonzero(dv)
            if nz.size:
                inner[nz] += dv[nz, None] * cols[j][None, :]
        with np.errstate(over="ignore", invalid="ignore"):
            if self.gain_index is not None:
                B = np.array([float(x) for x in self.B])
                r = float(self.gain_nominal) / cols[self.gain_index]
                inner = inner * r[None, :] + B[:, None] * (r - 1.0)[None, :]
            return inner + A[:, None]

    def polynomials(self, Q) -> np.ndarray:
        """Members of many parameter vectors at once: ``(N, d) -> (N, m + 1)`` (floats)."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        return np.ascontiguousarray(self.polynomials_columns(np.ascontiguousarray(Q.T)).T)

    def member_at(self, element: TestElement, lam) -> tuple[float, ...]:
        """The parameters of the member at ``lam`` along a test element (or polytope edge).

        Along a segment ``(r, r f)`` is affine (the family is affine in them),
        so ``r`` and ``r f`` are interpolated and ``f = (r f) / r``.  The result lies in the
        closed box, exactly: the rounding of the division is clamped back.
        """
        a = element.start_member
        if element.end_member is None:
            return clamp_member(a, self.lower, self.upper)
        b = element.end_member
        lam = float(lam)
        if self.gain_index is None:
            out = [x + lam * (y - x) for x, y in zip(a, b)]
        else:
            g = self.gain_index
            ra, rb = self.gain_ratio(a), self.gain_ratio(b)
            r = ra + lam * (rb - ra)
            out = [float(self.gain_nominal) / r if j == g else ((1 - lam) * ra * x + lam * rb * y) / r
                   for j, (x, y) in enumerate(zip(a, b))]
        # Each entry is a convex combination of its ends (f with weights (1 - lam) ra / r and
        # lam rb / r, b = b0 / r with r between ra and rb): clamp the rounding back between them.
        lo = [min(x, y) for x, y in zip(a, b)]
        hi = [max(x, y) for x, y in zip(a, b)]
        return clamp_member(clamp_member(out, lo, hi), self.lower, self.upper)

    def describe_member(self, q) -> dict:
        """The member as the JSON counterexample shows it (besides ``coefficients``), in the closed box: each
        kind says how (:attr:`ModelKind.member_json <kharitonov_ude.families._kinds.ModelKind>`)."""
        from ._kinds import describe_member

        return describe_member(self, list(clamp_member(q, self.lower, self.upper)))

    # -- the polytope ------------------------------------------------------------
    def free_parameters(self) -> list[int]:
        """Indices of the parameters whose interval has positive width."""
        return [j for j, (a, b) in enumerate(zip(self.lower, self.upper)) if a != b]

    def polytope(self, max_dimension: int = 12) -> Polytope:
        """Corners and edges of the box (in the family's affine parametrisation).

        Raises
        ------
        SpecError
            More than ``max_dimension`` uncertain parameters (``d 2^(d-1)`` edges).
        """
        free = self.free_parameters()
        if len(free) > max_dimension:
            raise SpecError(
                "family", f"the edge theorem tests the d 2^(d-1) edges of the box; d = {len(free)} uncertain "
                f"parameters is above the limit {max_dimension}",
            )
        members = [tuple(q) for q in box_corners(list(zip(self.lower, self.upper)))]
        d = len(free)
        edges = [(a, a | (1 << (d - 1 - k))) for a in range(2**d) for k in range(d) if not a & (1 << (d - 1 - k))]
        corners = tuple(self.polynomial(q) for q in members)
        return Polytope(corners, tuple(members), np.array(edges, dtype=int).reshape(-1, 2))

    def element_builder(self):
        """A function ``(name, start_member, end_member=None) -> TestElement`` for this family, which
        computes each member polynomial once (segments share their ends with vertices)."""
        memo = {}

        def poly(q):
            if q not in memo:
                memo[q] = self.polynomial(q)
            return memo[q]

        def element(name, a, b=None):
            return TestElement(name, poly(a), None if b is None else poly(b), a, b)

        return element

    def edge_element(self, polytope: Polytope, index: int) -> TestElement:
        """Edge ``index`` of ``polytope`` as a test element."""
        a, b = (int(x) for x in polytope.edges[index])
        return TestElement(f"edge {index}", polytope.corners[a], polytope.corners[b],
                           polytope.members[a], polytope.members[b])

    def centre(self) -> tuple[float, ...]:
        return tuple((a + b) / 2 for a, b in zip(self.lower, self.upper))

    def with_edge_tests(self, reason: str) -> "PolynomialFamily":
        """The same family with every edge of its box as the test set (the edge theorem)."""
        from dataclasses import replace

        poly = self.polytope(MAX_EDGE_PARAMETERS)
        tests = [self.edge_element(poly, i) for i in range(len(poly.edges))]
        if not tests:
            tests = [TestElement("nominal", poly.corners[0], None, poly.members[0])]
        return replace(self, method="edges", reason=reason, tests=tuple(tests))

    def to_dict(self) -> dict:
        return {
            "domain": self.domain,
            "kind": self.kind,
            "parameters": {n: [lo, hi] for n, lo, hi in zip(self.names, self.lower, self.upper)},
            "method": self.method,
            "reason": self.reason,
            "tests": [t.name for t in self.tests],
        }


register_kind(PolynomialFamily, FAMILY_KIND)


def check_degree_invariance(field_name: str, constant, directions, lower, upper, what: str) -> int:
    """The fixed degree of ``constant + sum q_j directions_j`` over the box, or a SpecError.

    Degree invariance (the leading coefficient keeps a strict sign over the
    box) is an assumption of Kharitonov's, the generalized Kharitonov and the
    edge theorems.
    """
    top = max((i for p in [constant, *directions] for i, c in enumerate(p) if c != 0), default=-1)
    if top < 0:
        raise SpecError(field_name, f"{what} is the zero polynomial")
    lo, hi = lead_coefficient_range(constant, directions, lower, upper, top)
    if lo <= 0 <= hi:
        raise SpecError(
            field_name,
            f"the leading coefficient (of s^{top}) of {what} ranges over [{float(lo):.6g}, {float(hi):.6g}], "
            "which holds 0: the degree must be the same for every member",
        )
    return top
