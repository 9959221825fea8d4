"""Robust-stability verdicts: the paper's theorem and Kharitonov's theorem."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..families._interval import IntervalPolynomial
from ..families._model import VERTEX_NAMES, UDEDesign
from ..stability._routh import is_hurwitz_batch, max_real_parts_agreeing
from .._validate import interval_polynomial, ude_design

__all__ = ["VertexVerdict", "RobustVerdict", "check_design", "check_interval_polynomial"]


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
class RobustVerdict:
    """The verdict on a family, with its evidence.

    Attributes
    ----------
    robustly_stable : bool
        Every member of the family is Hurwitz.
    vertices : tuple of VertexVerdict
        The four polynomials the theorem tests.
    counterexample : tuple of float or None
        For a UDE design that is not robustly stable, a parameter vector
        ``f`` inside the box whose closed loop is unstable (a failing vertex).
        For an interval polynomial, the coefficients of a failing vertex.
    kind : str
        ``"ude"`` or ``"interval"``.
    warnings : tuple of str
        Design warnings (a reference model or ``Pm + Pk`` that is not Hurwitz).
    """

    robustly_stable: bool
    vertices: tuple[VertexVerdict, ...]
    counterexample: tuple[float, ...] | None
    kind: str
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        out = {
            "kind": self.kind,
            "robustly_stable": self.robustly_stable,
            "vertices": [v.to_dict() for v in self.vertices],
        }
        if self.kind == "ude":
            out["counterexample"] = None if self.counterexample is None else {"f": list(self.counterexample)}
        else:
            out["counterexample"] = None if self.counterexample is None else {"coefficients": list(self.counterexample)}
        out["warnings"] = list(self.warnings)
        return out


def _verdicts(polys: dict[str, tuple[float, ...]]) -> np.ndarray:
    return is_hurwitz_batch(np.array(list(polys.values()), dtype=float))


def check_design(design: UDEDesign, T: float | None = None) -> RobustVerdict:
    """Robust stability of a UDE design over its whole plant box (the paper's theorem).

    The loop is robustly stable iff the four polynomials
    ``Pm + Pk + T s P_pq`` (``p, q = 1, 2``) are Hurwitz.

    Parameters
    ----------
    design : UDEDesign
    T : float, optional
        Filter time constant; default ``design.T``.

    Returns
    -------
    RobustVerdict
        With ``counterexample`` the ``f`` of the first failing vertex.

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
    design = ude_design("design", design)
    polys = design.vertex_polynomials(T)
    fs = design.vertex_f()
    hurwitz = _verdicts(polys)
    real_parts = max_real_parts_agreeing(list(polys.values()), hurwitz)
    vertices = tuple(
        VertexVerdict(name, coeffs, bool(h), float(r), fs[name])
        for (name, coeffs), h, r in zip(polys.items(), hurwitz, real_parts)
    )
    failing = next((v.f for v in vertices if not v.hurwitz), None)
    return RobustVerdict(bool(hurwitz.all()), vertices, failing, "ude", design.warn())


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
    family = interval_polynomial("family", family)
    polys = family.kharitonov()
    hurwitz = _verdicts(polys)
    real_parts = max_real_parts_agreeing(list(polys.values()), hurwitz)
    vertices = tuple(
        VertexVerdict(name, coeffs, bool(h), float(r))
        for (name, coeffs), h, r in zip(polys.items(), hurwitz, real_parts)
    )
    failing = next((v.coefficients for v in vertices if not v.hurwitz), None)
    return RobustVerdict(bool(hurwitz.all()), vertices, failing, "interval")
