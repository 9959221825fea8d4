"""Affine polytopes of polynomials: ``p(s, q) = p0(s) + sum_j q_j p_j(s)``, ``q`` in a box.

Decided by the edge theorem (Bartlett, Hollot & Lin, MCSS 1, 1988): with a
fixed degree, every member is Hurwitz iff every one of the ``d 2^(d-1)``
edges of the parameter box maps to a Hurwitz segment; the vertices alone are
not enough (shared/notes/families-math.md, 2.1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

from .._errors import SpecError
from ..exact._poly import exact_poly
from .._validate import MAX_ORDER, quote, real_number, real_vector
from ._family import MAX_EDGE_PARAMETERS, PolynomialFamily, TestElement, check_degree_invariance
from ._kinds import ModelKind, counted, register_kind

__all__ = ["AffinePolynomial", "MAX_POLYTOPE_PARAMETERS"]

#: Uncertain parameters above which the ``d 2^(d-1)`` edges are too many to test.
MAX_POLYTOPE_PARAMETERS = MAX_EDGE_PARAMETERS


@dataclass(frozen=True)
class AffinePolynomial:
    """The polytope ``p0 + sum_j q_j p_j``, ``lower_j <= q_j <= upper_j``.

    Parameters
    ----------
    constant : sequence of float
        ``p0``, lowest power first.
    parameters : mapping of str to (range, coefficients)
        For each parameter name, its ``(lo, hi)`` range and its polynomial
        ``p_j`` (the same length as ``constant``).
    domain : str
        ``"continuous"`` (Hurwitz, default) or ``"discrete"`` (Schur; the
        edge theorem holds for the unit disc too).

    Examples
    --------
    The PolyX ``edgetest`` pitfall (shared/notes/families-math.md, 2.1): all
    four corners are Hurwitz, the edge ``q1 = 0`` is not.

    >>> fam = AffinePolynomial([0.9, 1, 1, 1], {"q1": ((0, 1), [0, 3, 3, 0]), "q2": ((0, 1), [9, 3, 3, 0])})
    >>> from kharitonov_ude import check
    >>> v = check(fam)
    >>> v.robustly_stable, v.method
    (False, 'edges')
    """

    constant: tuple[float, ...]
    parameters: dict
    domain: str = "continuous"

    def __post_init__(self) -> None:
        if self.domain not in ("continuous", "discrete"):
            raise SpecError("affine_polynomial.domain", f"expected \"continuous\" or \"discrete\", got "
                            f"{self.domain!r}")
        c = real_vector("affine_polynomial.constant", self.constant)
        if len(c) < 2:
            raise SpecError("affine_polynomial.constant", f"expected at least 2 coefficients (degree >= 1), "
                            f"got {len(c)}")
        if len(c) > MAX_ORDER + 2:
            raise SpecError("affine_polynomial.constant", f"degree {len(c) - 1} is above the limit {MAX_ORDER + 1}")
        if not isinstance(self.parameters, dict):
            raise SpecError("affine_polynomial.parameters", "expected a table of parameters, name -> "
                            "(range, coefficients)")
        params = {}
        for name, value in self.parameters.items():
            field_name = f"affine_polynomial.parameters.{quote(str(name))}"
            if not isinstance(name, str) or not name:
                raise SpecError(field_name, "a parameter name must be a non-empty string")
            if not isinstance(value, (tuple, list)) or len(value) != 2:
                raise SpecError(field_name, "expected (range, coefficients)")
            rng, coeffs = value
            if not isinstance(rng, (tuple, list)) or len(rng) != 2:
                raise SpecError(f"{field_name}.range", "expected [lo, hi]")
            lo = real_number(f"{field_name}.range[0]", rng[0])
            hi = real_number(f"{field_name}.range[1]", rng[1])
            if lo > hi:
                raise SpecError(f"{field_name}.range", f"reversed interval: lower bound {lo!r} exceeds upper "
                                f"bound {hi!r}")
            coeffs = real_vector(f"{field_name}.coefficients", coeffs, len(c),
                                 "the same length as affine_polynomial.constant")
            params[name] = ((lo, hi), coeffs)
        free = sum(1 for (lo, hi), _ in params.values() if lo != hi)
        if free > MAX_POLYTOPE_PARAMETERS:
            raise SpecError("affine_polynomial.parameters", f"{free} uncertain parameters: the edge theorem tests "
                            f"d 2^(d-1) edges, above the limit d = {MAX_POLYTOPE_PARAMETERS}")
        object.__setattr__(self, "constant", c)
        object.__setattr__(self, "parameters", params)
        object.__setattr__(self, "_family", None)
        object.__setattr__(self, "_family", self._build_family())  # degree invariance: refuse now

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.parameters)

    def polynomial(self, q) -> tuple[float, ...]:
        """The member at ``q`` (a mapping name -> value, or a sequence in parameter order).

        Examples
        --------
        >>> AffinePolynomial([1, 1], {"a": ((0, 1), [1, 0])}).polynomial({"a": 0.5})
        (1.5, 1.0)
        """
        if isinstance(q, dict):
            missing = [n for n in self.names if n not in q]
            if missing:
                raise SpecError("q", f"missing parameter {missing[0]!r}")
            q = [q[n] for n in self.names]
        q = real_vector("q", q, len(self.names), "one value per parameter")
        return tuple(float(x) for x in self.family().polynomial(q))

    def family(self) -> PolynomialFamily:
        """The family model: every edge of the parameter box (edge theorem).

        Examples
        --------
        >>> fam = AffinePolynomial([1, 1, 1], {"a": ((0, 1), [1, 0, 0]), "b": ((0, 2), [0, 1, 0])}).family()
        >>> fam.method, len(fam.tests)
        ('edges', 4)
        """
        return self._family if self._family is not None else self._build_family()

    def _build_family(self) -> PolynomialFamily:
        A = exact_poly(self.constant, "constant")
        names = self.names
        lower = tuple(r[0] for r, _ in self.parameters.values())
        upper = tuple(r[1] for r, _ in self.parameters.values())
        directions = tuple(exact_poly(cf, f"parameters.{n}") for n, (_, cf) in self.parameters.items())
        top = check_degree_invariance("affine_polynomial", A, directions, lower, upper, "the polytope's polynomial")
        A = A[: top + 1]
        directions = tuple(d[: top + 1] for d in directions)
        zero = (Fraction(0),) * len(A)
        fam = PolynomialFamily("affine_polynomial", names, lower, upper, A, zero, directions, None, None,
                               "edges", "", (), self.domain)
        poly = fam.polytope(MAX_POLYTOPE_PARAMETERS)
        free = fam.free_parameters()
        tests = []
        if not len(poly.edges):  # no uncertain parameter: one point
            tests.append(TestElement("nominal", poly.corners[0], None, poly.members[0]))
        for a, b in poly.edges:
            qa, qb = poly.members[a], poly.members[b]
            moving = next(j for j in free if qa[j] != qb[j])
            fixed = ", ".join(f"{names[j]}={'lo' if qa[j] == lower[j] else 'hi'}" for j in free if j != moving)
            name = f"{names[moving]}" + (f" ({fixed})" if fixed else "")
            tests.append(TestElement(name, poly.corners[a], poly.corners[b], qa, qb))
        region = "Schur stable (roots in |z| < 1)" if self.domain == "discrete" else "Hurwitz"
        return replace(fam, method="edges", reason=(
            "edge theorem (Bartlett, Hollot & Lin 1988): a polytope of polynomials of fixed degree is robustly "
            f"{region} iff its edges are; {_edges_tested(len(poly.edges))}"),
            tests=tuple(tests))


def _edges_tested(n: int) -> str:
    if n == 0:
        return "no parameter is uncertain: its one member is tested"
    return "its one edge is tested" if n == 1 else f"the {counted(n, 'edge')} of the parameter box are tested"


register_kind(AffinePolynomial, ModelKind("affine_polynomial", "affine_polynomial", "an affine polytope", "polytope",
                                          ("affine_polynomial",),
                                          member_json=lambda family, q: {"q": dict(zip(family.names, q))}))
