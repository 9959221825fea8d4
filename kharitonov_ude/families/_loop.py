"""A fixed controller ``C = Nc / Dc`` around an interval plant ``G = Np / Dp``.

Unity negative feedback: the characteristic polynomial is
``delta = Nc Np + Dc Dp`` with the coefficients of ``Np`` and ``Dp``
independent intervals.  By the generalized Kharitonov theorem (Chapellat &
Bhattacharyya, IEEE TAC 34(3), 1989) the family is robustly Hurwitz iff its
32 extremal segments are: ``Np`` along one of its four Kharitonov segments
with ``Dp`` at one of its four Kharitonov vertices, or the other way round.
The segments in which ``Np`` moves reduce to their ends when ``Nc`` has the
special form ``s^t (a s + b) U(s) R(s)`` (``U`` anti-Hurwitz, ``R`` even or odd),
likewise for ``Dp`` and ``Dc`` (the vertex lemma: the ends differ by
``Nc (K_a - K_b)``, an even or odd polynomial times ``Nc``); P, PI and
first-order lead/lag controllers are of that kind, PID and second-order
lead-lag controllers usually are not.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

from .._errors import SpecError
from .._validate import MAX_ORDER, real_vector
from ._family import (
    KHARITONOV_SEGMENTS,
    PolynomialFamily,
    check_degree_invariance,
    is_special_multiplier,
    kharitonov_choice,
    pad,
    poly_mul,
)
from ._interval import KHARITONOV_PATTERN
from ._kinds import COMMON, ModelKind, register_kind

__all__ = ["IntervalPlantLoop"]


def _bounds(table: str, lower_key: str, upper_key: str, lower, upper) -> tuple[tuple, tuple]:
    lo = real_vector(f"{table}.{lower_key}", lower)
    hi = real_vector(f"{table}.{upper_key}", upper, len(lo), f"the length of {table}.{lower_key}")
    if not lo:
        raise SpecError(f"{table}.{lower_key}", "expected at least one coefficient, got an empty list")
    if len(lo) > MAX_ORDER + 1:
        raise SpecError(f"{table}.{lower_key}", f"degree {len(lo) - 1} is above the limit {MAX_ORDER}")
    for i, (a, b) in enumerate(zip(lo, hi)):
        if a > b:
            raise SpecError(f"{table}.{lower_key}[{i}]", f"reversed interval: lower bound {a!r} exceeds "
                            f"{table}.{upper_key}[{i}] = {b!r}")
    return lo, hi


@dataclass(frozen=True)
class IntervalPlantLoop:
    """A fixed controller around an interval plant, unity negative feedback.

    Parameters
    ----------
    controller_num, controller_den : sequence of float
        ``Nc``, ``Dc`` (lowest power first); ``Dc`` must not be zero.
    num_lower, num_upper : sequence of float
        Bounds of the plant numerator ``Np`` coefficients.
    den_lower, den_upper : sequence of float
        Bounds of the plant denominator ``Dp`` coefficients.

    Raises
    ------
    SpecError
        Reversed intervals, lengths that differ, a zero controller
        denominator, or a closed loop whose degree is not the same for every
        member (its leading coefficient's range holds 0).

    Examples
    --------
    A PI controller ``(s + 2)/s`` around ``[1, 2] / (s^2 + [2, 3] s + [1, 1.5])``:

    >>> loop = IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> loop.family().method
    'vertices'
    """

    controller_num: tuple[float, ...]
    controller_den: tuple[float, ...]
    num_lower: tuple[float, ...]
    num_upper: tuple[float, ...]
    den_lower: tuple[float, ...]
    den_upper: tuple[float, ...]

    def __post_init__(self) -> None:
        nc = real_vector("fixed_controller.num", self.controller_num)
        dc = real_vector("fixed_controller.den", self.controller_den)
        if not any(nc):
            raise SpecError("fixed_controller.num", "the controller numerator is zero (no feedback)")
        if not any(dc):
            raise SpecError("fixed_controller.den", "the controller denominator is zero")
        for field_name, c in (("fixed_controller.num", nc), ("fixed_controller.den", dc)):
            if len(c) > MAX_ORDER + 1:
                raise SpecError(field_name, f"degree {len(c) - 1} is above the limit {MAX_ORDER}")
        nl, nu = _bounds("interval_plant", "num_lower", "num_upper", self.num_lower, self.num_upper)
        dl, du = _bounds("interval_plant", "den_lower", "den_upper", self.den_lower, self.den_upper)
        if not any(dl) and not any(du):
            raise SpecError("interval_plant.den_lower", "the plant denominator is zero")
        for name, value in (("controller_num", nc), ("controller_den", dc), ("num_lower", nl), ("num_upper", nu),
                            ("den_lower", dl), ("den_upper", du)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_family", None)
        object.__setattr__(self, "_family", self._build_family())  # degree invariance: refuse now

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f"num{i}" for i in range(len(self.num_lower))) + tuple(
            f"den{i}" for i in range(len(self.den_lower)))

    def closed_loop(self, num, den):
        """``delta = Nc Np + Dc Dp`` for one plant ``Np = num``, ``Dp = den`` (floats, lowest power first).

        Examples
        --------
        >>> loop = IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
        >>> loop.closed_loop([1], [1, 2, 1])
        (2.0, 2.0, 2.0, 1.0)
        """
        num = real_vector("num", num, len(self.num_lower), "the plant numerator's length")
        den = real_vector("den", den, len(self.den_lower), "the plant denominator's length")
        fam = self.family()
        return tuple(float(c) for c in fam.polynomial(tuple(num) + tuple(den)))

    def family(self) -> PolynomialFamily:
        """The family model: 16 GKT vertices, plus the extremal segments the multipliers need.

        Examples
        --------
        >>> loop = IntervalPlantLoop([3, 0.6, 3], [1.5, 1.1, 2.2], [0.5, 1.5], [2, 2.3], [0.3, 1, 1.4, 1],
        ...                          [0.9, 2.1, 1.5, 1])
        >>> fam = loop.family()
        >>> fam.method, len(fam.tests)
        ('segments', 48)
        """
        return self._family if self._family is not None else self._build_family()

    def _build_family(self) -> PolynomialFamily:
        nc = tuple(Fraction(c) for c in self.controller_num)
        dc = tuple(Fraction(c) for c in self.controller_den)
        kn, kd = len(self.num_lower), len(self.den_lower)
        length = max(len(nc) + kn, len(dc) + kd) - 1
        directions = []
        for i in range(kn):
            directions.append(pad(poly_mul(nc, (Fraction(0),) * i + (Fraction(1),)), length))
        for i in range(kd):
            directions.append(pad(poly_mul(dc, (Fraction(0),) * i + (Fraction(1),)), length))
        lower = tuple(self.num_lower) + tuple(self.den_lower)
        upper = tuple(self.num_upper) + tuple(self.den_upper)
        zero = (Fraction(0),) * length
        top = check_degree_invariance("interval_plant", zero, directions, lower, upper,
                                      "the closed loop Nc Np + Dc Dp")
        directions = [d[: top + 1] for d in directions]
        zero = zero[: top + 1]
        fam = PolynomialFamily("interval_plant", self.names, lower, upper, zero, zero, tuple(directions),
                               None, None, "vertices", "", ())

        def vertices(lo, hi):
            return {name: tuple(h if kharitonov_choice(pat, i) else l for i, (l, h) in enumerate(zip(lo, hi)))
                    for name, pat in KHARITONOV_PATTERN.items()}

        vn = vertices(self.num_lower, self.num_upper)
        vd = vertices(self.den_lower, self.den_upper)

        element = fam.element_builder()

        tests = [element(f"Np:{a} Dp:{b}", vn[a] + vd[b]) for a, b in itertools.product(vn, vd)]
        num_special = is_special_multiplier(nc)
        den_special = is_special_multiplier(dc)
        if not num_special:
            for (a, c), b in itertools.product(KHARITONOV_SEGMENTS, vd):
                tests.append(element(f"Np:{a}-{c} Dp:{b}", vn[a] + vd[b], vn[c] + vd[b]))
        if not den_special:
            for a, (b, c) in itertools.product(vn, KHARITONOV_SEGMENTS):
                tests.append(element(f"Np:{a} Dp:{b}-{c}", vn[a] + vd[b], vn[a] + vd[c]))
        if num_special and den_special:
            method = "vertices"
            reason = ("generalized Kharitonov theorem: both controller polynomials Nc and Dc have the special form "
                      "s^t (a s + b) U(s) R(s), so the 16 Kharitonov vertex plants decide")
        else:
            which = " and ".join(n for n, ok in (("Nc", num_special), ("Dc", den_special)) if not ok)
            verb = "lack" if " and " in which else "lacks"
            method = "segments"
            reason = (f"generalized Kharitonov theorem: {which} {verb} the special form s^t (a s + b) U(s) R(s), so "
                      "the extremal segments along which the plant polynomial it multiplies moves are tested "
                      "(with the vertices)")
        from dataclasses import replace

        # a plant polynomial with fewer than four coefficients has coinciding Kharitonov polynomials:
        # keep each point and each segment once, drop segments that are points
        unique, seen = [], set()
        for t in tests:
            key = (t.start,) if t.end is None else frozenset((t.start, t.end))
            if (t.end is not None and t.start == t.end) or key in seen:
                continue
            seen.add(key)
            unique.append(t)
        return replace(fam, method=method, reason=reason, tests=tuple(unique))

    def to_control(self, num, den):  # pragma: no cover - thin convenience
        """The open loop ``C G`` for one plant as a python-control ``TransferFunction``."""
        import control

        C = control.TransferFunction(list(self.controller_num[::-1]), list(self.controller_den[::-1]))
        G = control.TransferFunction(list(num[::-1]), list(den[::-1]))
        return C * G


def _plant_member(family, q) -> dict:
    k = sum(1 for nm in family.names if nm.startswith("num"))
    return {"num": list(q[:k]), "den": list(q[k:])}


register_kind(IntervalPlantLoop, ModelKind("interval_plant", "interval_plant", "a fixed-controller loop", "loop",
                                           ("fixed_controller", "interval_plant"), analyses=COMMON | {"worst_case"},
                                           member_json=_plant_member))
