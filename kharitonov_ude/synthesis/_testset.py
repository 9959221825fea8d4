"""The family's exact test set as float polynomials affine in the gains ``k`` and polynomial in ``T``.

A member of the UDE family is ``Pc = A + (r - 1) B + r sum_j f_j C_j`` with
``A = Df (Pm + Pk)``, ``B = (Df - Nf) Pa``, ``C_j = (Df - Nf) s^(j-1)``
(:meth:`kharitonov_ude.UDEDesign.pc_parts_in_T`), so the gains enter through
``Df(T s) Pk`` alone: ``d Pc / d k_j = Df(T s) s^(j-1)`` for every member,
whatever the filter and the gain ``r = b0 / b``.  The test set itself (which
members are points, which are joined by segments) is the one
:meth:`kharitonov_ude.UDEDesign.family` chooses; it does not depend on ``k``
or ``T``.  Coefficients lowest power first; ``X[j, i]`` multiplies
``T^j s^i``.

A loop in physical parameters (:class:`kharitonov_ude.ParametricUDEDesign`,
``den(s, q) y = num(q) u + d``) has the members
``Pc = Df (Pm + Pk) - (Df - Nf) Pa + (b0 / num(q)) (Df - Nf) den(s, q)``, each
divided by ``num(q)`` when that is uncertain (one strict sign over the box:
the roots stay, segments map onto segments and conic hulls onto conic hulls),
so again ``d Pc / d k_j = Df(T s) s^(j-1)`` for every member.  A box or
affine family takes the test set of its exact test (generalized Kharitonov
vertices or segments, edges).  A multilinear one (an actuator lag ``tau``
times ``J``) has no finite test set, but every coefficient is multilinear in
``q``, so each member is a convex combination (product weights, not
depending on ``k`` or ``T``) of the ``2^d`` vertex polynomials of the box:
the certificate with ONE common central polynomial at all vertices holds on
their convex hull, which contains the family (``hull``).  Powers of a
parameter (``"polynomial"`` dependence) leave the vertex hull: refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from ..families._kinds import is_kind
from ..families._parametric_family import box_corners
from ..families._parametric_models import ParametricUDEDesign, free_T_name, member_rows_in_T

__all__ = ["TestSet", "test_set"]


@dataclass(frozen=True)
class TestSet:
    """The test polynomials of a design, affine in ``k`` (floats).

    Attributes
    ----------
    names : tuple of str
        One per test element of ``design.family(T).tests``.
    ends : numpy.ndarray, shape (E, J, m + 1)
        The distinct end polynomials at ``k = 0`` (a point is one end, a
        segment two), ``ends[e, j, i]`` the coefficient of ``T^j s^i``.
    groups : tuple of tuple of int
        The ends of each element: ``(e,)`` for a point, ``(a, b)`` for a segment.
    corners : numpy.ndarray, shape (C, J, m + 1)
        The corners of the family's polytope (:meth:`PolynomialFamily.polytope`)
        at ``k = 0``: the decay-rate condition is imposed there.
    corner_members : tuple of tuple of float
    edges : numpy.ndarray, shape (Ed, 2)
        The polytope's edges (corner indices).
    gain : numpy.ndarray, shape (J, m + 1, n)
        ``gain[j, :, l]``: the ``T^j`` part of ``Df(T s) s^l``, the same for every member.
    method : str
        ``"vertices"`` or ``"segments"``, as the family's.
    constraints : tuple of (int, tuple of int)
        One certificate each: an end and the ends of its element (an end
        shared by two segments is certified once per segment, against each
        one's central polynomial; repeated points once).
    hull : bool
        The family lies in the convex hull of ``corners`` and no finite test
        set decides it (multilinear dependence): the certificate is imposed at
        every corner with one common central polynomial, even without a
        decay-rate requirement.
    """

    names: tuple[str, ...]
    ends: np.ndarray
    groups: tuple[tuple[int, ...], ...]
    corners: np.ndarray
    corner_members: tuple
    edges: np.ndarray
    gain: np.ndarray
    method: str
    constraints: tuple[tuple[int, tuple[int, ...]], ...]
    hull: bool = False

    @property
    def degree(self) -> int:
        return self.ends.shape[2] - 1

    @property
    def has_segments(self) -> bool:
        return any(len(g) == 2 for g in self.groups)

    @property
    def affine_in_T(self) -> bool:
        """``Pc = D + T N`` (a first-order filter): the float T sets of :mod:`._tsets` apply."""
        return self.ends.shape[1] <= 2

    def powers(self, T: float) -> np.ndarray:
        return float(T) ** np.arange(self.ends.shape[1])

    def gain_matrix(self, T: float) -> np.ndarray:
        """``M`` with ``M @ k`` the gain part of every member at ``T``, shape ``(m + 1, n)``."""
        return np.tensordot(self.powers(T), self.gain, axes=(0, 0))

    def at(self, k, T: float, which: str = "ends") -> np.ndarray:
        """The end (or corner) polynomials at ``(k, T)``, shape ``(E, m + 1)``."""
        X = self.ends if which == "ends" else self.corners
        return np.tensordot(self.powers(T), X, axes=(0, 1)) + self.gain_matrix(T) @ np.asarray(k, dtype=float)

    def in_T(self, k, which: str = "ends") -> np.ndarray:
        """The end (or corner) polynomials at ``k`` as polynomials in ``T``: shape ``(E, J, m + 1)``."""
        X = self.ends if which == "ends" else self.corners
        return X + np.einsum("jil,l->ji", self.gain, np.asarray(k, dtype=float))[None]

    def centrals(self, k, T: float) -> list[np.ndarray]:
        """A central polynomial per constraint: the end itself for a point, the
        segment's midpoint for both ends of a segment (one common central
        polynomial makes the linear condition hold along the whole segment)."""
        P = self.at(k, T)
        return [P[list(group)].mean(axis=0) for _e, group in self.constraints]


def _floats(X) -> np.ndarray:
    return np.array([[float(c) for c in row] for row in X])


def _same_shape(arrays: list[np.ndarray]) -> list[np.ndarray]:
    J = max(a.shape[0] for a in arrays)
    return [np.vstack([a, np.zeros((J - a.shape[0], a.shape[1]))]) for a in arrays]


def _gain(filter_den, J: int, w: int, n: int) -> np.ndarray:
    """``Df(T s) s^l`` by powers of ``T`` (rows) and ``s``: the gain part of every member."""
    gain = np.zeros((J, w, n))
    for j, dj in enumerate(filter_den):
        for l in range(n):
            gain[j, j + l, l] = float(dj)
    return gain


class _Ends:
    """The distinct end polynomials of a test set, each member's computed once, in order of first use."""

    def __init__(self, member):
        self.member = member
        self.rows: list[np.ndarray] = []
        self.keys: dict[tuple, int] = {}

    def index(self, q) -> int:
        key = tuple(float(x) for x in q)
        if key not in self.keys:
            self.keys[key] = len(self.rows)
            self.rows.append(self.member(q))
        return self.keys[key]

    def array(self) -> np.ndarray:
        return np.array(self.rows)


def test_set(design) -> TestSet:
    """The exact test set of ``design.family()`` as polynomials affine in ``k`` (see :class:`TestSet`).

    ``design`` is a :class:`UDEDesign` or a :class:`ParametricUDEDesign`.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ts = test_set(ku.example("first-order"))
    >>> ts.names, ts.groups, ts.ends.shape       # n = 1: two distinct vertices
    (('P11', 'P12', 'P21', 'P22'), ((0,), (0,), (1,), (1,)), (2, 2, 3))
    >>> ts.at([0.5], 0.5)[0].tolist()            # 0.5 s^2 + (1 + 0.5 (1.5 - 2)) s + 1.5
    [1.5, 0.75, 0.5]

    The same plant written ``s - f`` in a parameter (``a = 0``, ``b0 = 1``):

    >>> d = ku.ParametricUDEDesign("s - f", {"f": (0.5, 2)}, ku.ReferenceModel([1]), a=[0], b_nominal=1)
    >>> sorted(test_set(d).at([0.5], 0.5)[:, 1].tolist())      # the s coefficients of both members
    [0.75, 1.5]
    """
    if is_kind(design, "parametric_ude"):
        return _parametric_test_set(design)
    zero = design.with_k((0.0,) * design.n)
    fam = zero.family(1.0)  # the members of the test set do not depend on T
    A, B, C = zero.pc_parts_in_T()  # rows i (powers of s), columns j (powers of T)
    A, B, *C = _same_shape([_floats(A).T, _floats(B).T, *(_floats(c).T for c in C)])
    J, w = A.shape
    n = design.n
    g = fam.gain_index
    r_fixed = float(design.gain_ratio())

    def member(q) -> np.ndarray:
        q = [float(x) for x in q]
        r = float(fam.gain_nominal) / q[g] if g is not None else r_fixed
        out = A + (r - 1.0) * B
        for fj, c in zip(q[:n], C):
            out = out + r * fj * c
        return out

    ends = _Ends(member)
    end = ends.index

    groups = []
    for t in fam.tests:
        groups.append((end(t.start_member),) if t.end_member is None else (end(t.start_member), end(t.end_member)))
    poly = fam.polytope()
    corners = np.array([member(q) for q in poly.members])
    gain = _gain(design.filter_den, J, w, n)
    constraints = tuple(dict.fromkeys((e, group) for group in groups for e in group))
    return TestSet(tuple(t.name for t in fam.tests), ends.array(), tuple(groups), corners, tuple(poly.members),
                   poly.edges, gain, fam.method, constraints)


def _parametric_test_set(design: ParametricUDEDesign) -> TestSet:
    """:func:`test_set` of a loop in physical parameters (see the module docstring)."""
    from fractions import Fraction

    zero = design.with_k((0.0,) * design.n)
    fam = zero.family_for_all_T()  # the members of the test set and the class do not depend on T
    if fam.is_mapping and fam.dependence != "multilinear":
        free = [nm for nm, lo, hi in zip(fam.names, fam.lower, fam.upper) if lo != hi]
        raise SpecError("plant.den", f"the coefficients of Pc are {fam.dependence} in the parameters "
                        f"({', '.join(free)}): the gain synthesis needs them affine or multilinear (a power of a "
                        "parameter leaves the convex hull of the box's vertex polynomials)")
    pc = zero.characteristic_in_T(free_T_name(design.names))
    constant = design.num_is_constant
    m = pc.degree
    J = 1 + max(exps[-1] for _, exps in pc.terms())  # the powers of T

    def member(q) -> np.ndarray:
        """Pc at ``q`` over num(q) (one strict sign: the roots stay), ``out[j, i]`` multiplying ``T^j s^i``."""
        rows = member_rows_in_T(pc, q)
        scale = Fraction(1) if constant else design.num.evaluate([Fraction(x) for x in q])[0]
        return np.array([[float(c / scale) for c in row] for row in rows]).T

    ends = _Ends(member)
    end = ends.index

    vertices = tuple(tuple(q) for q in box_corners(list(zip(fam.lower, fam.upper))))
    hull = fam.is_mapping
    if hull:
        names = tuple(f"vertex {i}" for i in range(len(vertices)))
        groups = tuple((end(q),) for q in vertices)
    else:
        names = tuple(t.name for t in fam.tests)
        groups = tuple((end(t.start_member),) if t.end_member is None else (end(t.start_member), end(t.end_member))
                       for t in fam.tests)
    d = len(fam.free_parameters())
    edges = [(a, a | (1 << (d - 1 - i))) for a in range(2**d) for i in range(d) if not a & (1 << (d - 1 - i))]
    corners = np.array([member(q) for q in vertices])
    constraints = tuple(dict.fromkeys((e, group) for group in groups for e in group))
    return TestSet(names, ends.array(), groups, corners, vertices, np.array(edges, dtype=int).reshape(-1, 2),
                   _gain(design.filter_den, J, m + 1, design.n), fam.method, constraints, hull)
