"""Interval polynomials and their four Kharitonov polynomials."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import MAX_ORDER, real_number, real_vector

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

    Raises
    ------
    SpecError
        Lengths differ, a bound is not finite, ``lower > upper``, the degree is
        below 1 or above the documented limit, or the leading interval holds 0.
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def __post_init__(self) -> None:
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
        return {"lower": list(self.lower), "upper": list(self.upper)}
