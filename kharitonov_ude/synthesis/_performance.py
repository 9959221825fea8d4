"""Performance figures of a design: the reference model's rate, the default
decay-rate requirement, and the family's smallest damping ratio.

The damping ratio is exact (certified on the safe side): by the edge theorem
(Bartlett, Hollot & Lin 1988) the damping sector holds the roots of every
member of a polytope of polynomials iff it holds those of every edge, and
``stability/_regions.smallest_damping_ratio`` decides each edge exactly on
the sector's boundary ray.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from ..families._model import UDEDesign

__all__ = [
    "DampingRatio",
    "damping_ratio",
    "reference_decay_rate",
    "default_alpha",
    "DEFAULT_ALPHA_FRACTION",
]

#: The default decay-rate requirement as a fraction of the reference model's (issue 12, item 4).
DEFAULT_ALPHA_FRACTION = 0.5


def reference_decay_rate(design: UDEDesign) -> float:
    """``min(-Re(roots of Pm))``: the decay rate of the reference model ``bm / Pm``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> reference_decay_rate(ku.example("servo"))      # Pm = (s + 5)^2
    5.0
    """
    pm = np.array(design.reference.pm, dtype=float)
    roots = np.roots(pm[::-1])
    return float(np.min(-roots.real)) + 0.0


def default_alpha(design: UDEDesign) -> float:
    """Half the reference model's decay rate (0 when ``Pm`` is not Hurwitz).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> default_alpha(ku.example("servo")), default_alpha(ku.example("first-order"))
    (2.5, 0.5)
    """
    return max(0.0, DEFAULT_ALPHA_FRACTION * reference_decay_rate(design))


@dataclass(frozen=True)
class DampingRatio:
    """The smallest damping ratio ``-Re(s) / |s|`` of any root of any member.

    Attributes
    ----------
    value : float
        Negative or 0 when some member has a root in ``Re s >= 0``.
    certified : bool
        False only for a family that is not robustly Hurwitz (the value is then an upper bound).
    member : tuple of float
        The coefficients (lowest power first) of the worst member found.
    method : str
        How it was obtained.

    Examples
    --------
    >>> DampingRatio(0.5, False, (1.0, 1.0, 1.0), "estimate").to_dict()
    {'damping_ratio': 0.5, 'certified': False}
    """

    value: float
    certified: bool
    member: tuple
    method: str

    def to_dict(self) -> dict:
        return {"damping_ratio": self.value, "certified": self.certified}


def damping_ratio(target) -> DampingRatio:
    """The smallest damping ratio over the family of ``target`` (a design needs its ``T``), certified.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = damping_ratio(ku.example("first-order").with_T(0.5))
    >>> round(r.value, 4), r.certified       # the member f = 2: 0.5 s^2 + 0.5 s + 1
    (0.3536, True)
    """
    from ..analysis._montecarlo import family_of

    from ..stability._regions import smallest_damping_ratio

    family = family_of(target)
    if family.is_mapping:  # multilinear: branch and bound on sub-box vertex polytopes
        from ..analysis._parametric_check import mapping_damping

        got = mapping_damping(family)
        if got is None:  # pragma: no cover - the synthesis refuses polynomial dependence first
            raise SpecError("plant.den", "no damping ratio for a family polynomial in its parameters")
        if np.isnan(got.value):  # no bound within the budget: fails any requirement, reported as none
            return DampingRatio(float("nan"), False, (), "undecided: the branch and bound ran out of sub-boxes")
        return DampingRatio(got.value, got.certified, got.coefficients,
                            "certified lower bound: exact damping-sector tests of sub-box vertex polytopes "
                            "(multilinear dependence), within 1e-3 of a member's damping ratio")
    poly = family.polytope()
    extreme = smallest_damping_ratio([list(c) for c in poly.corners], [tuple(int(x) for x in e) for e in poly.edges])
    return DampingRatio(float(extreme.value) + 0.0, bool(extreme.certified), tuple(float(c) for c in extreme.member),
                        "exact: the edge theorem on the damping sector, each edge decided on its boundary ray")
