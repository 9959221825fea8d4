"""Interval polynomials and their four Kharitonov polynomials."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from ..exact._poly import exact_poly
from .._validate import MAX_ORDER, real_number, real_vector
from ._kinds import ModelKind, register_kind

__all__ = ["IntervalPolynomial", "KHARITONOV_PATTERN"]

#: Which bound each Kharitonov polynomial takes at s^i, for i mod 4 (l = lower, u = upper).
KHARITONOV_PATTERN = {
    "K1": "lluu",
    "K2": "uull",
    "K3": "luul",
    "K4": "ullu",
}


@dataclass(frozen=True)
class IntervalPolynomial:
    """The family ``{c_0 + c_1 s + ... + c_m s^m : lower[i] <= c_i <= upper[i]}``.

    Parameters
    ----------
    lower, upper : sequence of float
        Coefficient bounds, lowest power first, of equal length ``m + 1``.
        The leading interval must not contain 0, so every member has degree
        ``m`` (Kharitonov's theorem needs a fixed degree).
    domain : str
        ``"continuous"`` (default: Hurwitz stability, Kharitonov's four
        polynomials decide) or ``"discrete"`` (Schur stability, every root in
        ``|z| < 1``: Kharitonov's four polynomials are not enough from degree
        3 on, even all corners fail at degree 5, so every edge of the box is
        tested).

    Raises
    ------
    SpecError
        Lengths differ, a bound is not finite, ``lower > upper``, the degree is
        below 1 or above the documented limit, or the leading interval holds 0.

    Examples
    --------
    Bhattacharyya, Chapellat & Keel (1995), example 6.1:
    ``s^3 + [6, 8] s^2 + [14, 18] s + [9.5, 10.5]``.

    >>> import kharitonov_ude as ku
    >>> fam = ku.IntervalPolynomial(lower=[9.5, 14, 6, 1], upper=[10.5, 18, 8, 1])
    >>> fam.degree, fam.center
    (3, (10.0, 16.0, 7.0, 1.0))
    >>> fam.kharitonov()
    {'K1': (9.5, 14.0, 8.0, 1.0), 'K2': (10.5, 18.0, 6.0, 1.0), 'K3': (9.5, 18.0, 8.0, 1.0), 'K4': (10.5, 14.0, 6.0, 1.0)}
    >>> fam.contains([10, 15, 7, 1]), len(list(fam.corners()))
    (True, 16)
    >>> ku.check_interval_polynomial(fam).robustly_stable
    True
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    domain: str = "continuous"

    def __post_init__(self) -> None:
        if self.domain not in ("continuous", "discrete"):
            raise SpecError("domain", f"expected \"continuous\" or \"discrete\", got {self.domain!r}")
        lower = real_vector("lower", self.lower)
        upper = real_vector("upper", self.upper, len(lower), "the length of lower")
        if len(lower) < 2:
            raise SpecError("lower", f"expected at least 2 coefficients (degree >= 1), got {len(lower)}")
        if len(lower) - 1 > MAX_ORDER + 1:
            raise SpecError("lower", f"degree {len(lower) - 1} is above the limit {MAX_ORDER + 1}")
        for i, (lo, hi) in enumerate(zip(lower, upper)):
            if lo > hi:
                raise SpecError(f"lower[{i}]", f"lower bound {lo!r} exceeds upper bound {hi!r}")
        if lower[-1] <= 0 <= upper[-1]:
            raise SpecError(
                f"lower[{len(lower) - 1}]",
                f"leading interval [{lower[-1]!r}, {upper[-1]!r}] contains 0; the degree must be fixed",
            )
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    def __repr__(self) -> str:
        extra = "" if self.domain == "continuous" else f", domain={self.domain!r}"
        return f"IntervalPolynomial(lower={self.lower!r}, upper={self.upper!r}{extra})"

    @property
    def degree(self) -> int:
        return len(self.lower) - 1

    @property
    def center(self) -> tuple[float, ...]:
        return tuple((lo + hi) / 2 for lo, hi in zip(self.lower, self.upper))

    def kharitonov(self) -> dict[str, tuple[float, ...]]:
        """The four Kharitonov polynomials ``K1..K4`` (coefficients lowest power first).

        Pattern by ``i mod 4``: K1 = l l u u, K2 = u u l l, K3 = l u u l,
        K4 = u l l u.  With a negative leading interval the roles of the
        bounds swap (the family is the negative of one with positive lead).
        """
        flip = self.lower[-1] < 0
        result = {}
        for name, pattern in KHARITONOV_PATTERN.items():
            coeffs = []
            for i, (lo, hi) in enumerate(zip(self.lower, self.upper)):
                take_lower = (pattern[i % 4] == "l") != flip
                coeffs.append(lo if take_lower else hi)
            result[name] = tuple(coeffs)
        return result

    def even_odd_parts(self) -> dict[str, tuple[float, ...]]:
        """The paper's P1, P2 (even parts) and Q1, Q2 (odd parts).

        ``P1 = l0 + u2 s^2 + l4 s^4 + ...``, ``P2 = u0 + l2 s^2 + u4 s^4 + ...``,
        ``Q1 = l1 s + u3 s^3 + ...``, ``Q2 = u1 s + l3 s^3 + ...`` (zeros at the
        other powers, lowest power first).  Then ``P11 = P1 + Q1 = K1``,
        ``P22 = P2 + Q2 = K2``, ``P12 = P1 + Q2 = K3``, ``P21 = P2 + Q1 = K4``.
        """
        k = self.kharitonov()
        parts = {}
        for name, source, parity in (("P1", "K1", 0), ("P2", "K2", 0), ("Q1", "K1", 1), ("Q2", "K2", 1)):
            parts[name] = tuple(c if i % 2 == parity else 0.0 for i, c in enumerate(k[source]))
        return parts

    def contains(self, coeffs, atol: float = 0.0) -> bool:
        """True when ``coeffs`` (lowest power first) is a member of the family.

        Examples
        --------
        >>> IntervalPolynomial((1, 2, 1), (2, 3, 1)).contains((1.5, 2, 1))
        True
        """
        c = np.asarray(real_vector("coeffs", coeffs), dtype=float)
        atol = real_number("atol", atol)
        if c.shape != (self.degree + 1,):
            return False
        return bool(np.all(c >= np.asarray(self.lower) - atol) and np.all(c <= np.asarray(self.upper) + atol))

    def corners(self):
        """Iterate over the ``2^(m+1)`` corner polynomials of the box."""
        for choice in itertools.product((0, 1), repeat=self.degree + 1):
            yield tuple(hi if pick else lo for pick, lo, hi in zip(choice, self.lower, self.upper))

    def to_dict(self) -> dict:
        out = {"lower": list(self.lower), "upper": list(self.upper)}
        if self.domain != "continuous":
            out["domain"] = self.domain
        return out

    def family(self):
        """The family model: coefficients ``c_i`` as parameters, Kharitonov's four vertices as the test set.

        Examples
        --------
        >>> IntervalPolynomial([1, 2, 1], [2, 3, 1]).family().method
        'vertices'
        """
        from ._family import PolynomialFamily, TestElement

        m = self.degree
        zero = (Fraction(0),) * (m + 1)
        directions = tuple(tuple(Fraction(int(i == j)) for i in range(m + 1)) for j in range(m + 1))
        tests = tuple(
            TestElement(name, exact_poly(coeffs), None, tuple(coeffs)) for name, coeffs in self.kharitonov().items()
        )
        fam = PolynomialFamily(
            "interval", tuple(f"c{i}" for i in range(m + 1)), self.lower, self.upper, zero, zero, directions,
            None, None, "vertices",
            "Kharitonov's theorem: an interval polynomial of fixed degree is robustly Hurwitz iff its four "
            "Kharitonov polynomials are", tests, self.domain,
        )
        if self.domain == "discrete":
            fam = fam.with_edge_tests(
                "unit disc: Kharitonov's four polynomials do not decide Schur stability (they fail from degree 3 "
                "on, even all corners from degree 5), so by the edge theorem every edge of the coefficient box "
                "is tested")
        return fam


register_kind(IntervalPolynomial, ModelKind("interval", "interval", "an interval polynomial", "family",
                                            ("interval_polynomial",), checker="check_interval_polynomial"))
