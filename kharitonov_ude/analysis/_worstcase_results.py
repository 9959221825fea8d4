"""Worst case in frequency: the frozen result types and their JSON forms."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


# ----------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------


def json_number(x):
    """JSON number: infinity (an unbounded peak, a peak at w -> inf) is null."""
    return None if x is None or (isinstance(x, float) and math.isinf(x)) else x


@dataclass(frozen=True)
class DisturbancePeak:
    """The largest ``|Y/D(jw)|``, ``Y/D = r F2 / Pc``, over a UDE family and all ``w >= 0``.

    Attributes
    ----------
    peak : float
        Attained by ``member`` at ``frequency``; ``inf`` when the family is not robustly stable.
    frequency : float or None
        Where (rad per time unit); ``inf`` when the supremum is the limit ``w -> inf``; ``None``
        when the family is not robustly stable.
    upper_bound : float
        Certified: the true supremum lies in ``[peak, upper_bound]``, ``upper_bound <= peak (1 + rtol)``.
    member : dict or None
        ``{"r", "p", "segment", "l"}``: the gain ratio, the coefficients of ``P`` (lowest power
        first), the GKT segment and its parameter.  When not robustly stable: the unstable segment.
    robustly_stable : bool
        Every member ``Pc`` is Hurwitz (decided exactly on the 12 GKT segments).
    evaluations : int
        Frequencies evaluated (each an exact value-set computation).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> p = ku.worst_case(ku.example("servo"))
    >>> p.robustly_stable, p.peak <= p.upper_bound <= p.peak * (1 + 1e-3)
    (True, True)
    """

    peak: float
    frequency: float | None
    upper_bound: float
    member: dict | None
    robustly_stable: bool
    evaluations: int = 0

    def to_dict(self) -> dict:
        """JSON form: ``disturbance_peak``, ``disturbance_frequency`` (null: unbounded peak, or the
        limit ``w -> inf``), and detail keys."""
        return {
            "disturbance_peak": json_number(self.peak),
            "disturbance_frequency": json_number(self.frequency),
            "disturbance_upper_bound": json_number(self.upper_bound),
            "disturbance_member": self.member,
            "robustly_stable": self.robustly_stable,
        }


@dataclass(frozen=True)
class LoopPeak:
    """The largest ``|S(jw)|`` or ``|T(jw)|`` over an interval plant with a fixed controller.

    Attributes are those of :class:`DisturbancePeak` (``member`` is ``{"np", "dp", "segment", "l"}``),
    plus ``kind``: ``"sensitivity"`` or ``"complementary"``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI, interval plant
    >>> s = ku.sensitivity_peak(loop)
    >>> round(s.peak, 2), s.peak <= s.upper_bound
    (4.34, True)
    """

    kind: str
    peak: float
    frequency: float | None
    upper_bound: float
    member: dict | None
    robustly_stable: bool
    evaluations: int = 0

    def to_dict(self) -> dict:
        """JSON form: ``{kind}_peak``, ``{kind}_frequency``, ``{kind}_upper_bound``, ``{kind}_member``."""
        k = self.kind
        return {
            f"{k}_peak": json_number(self.peak),
            f"{k}_frequency": json_number(self.frequency),
            f"{k}_upper_bound": json_number(self.upper_bound),
            f"{k}_member": self.member,
        }


@dataclass(frozen=True)
class PhaseMargin:
    """The smallest phase margin over an interval plant with a fixed controller (an estimate).

    Attributes
    ----------
    phase_margin : float or None
        Degrees in ``[0, 180]``: the smallest ``|arg L(jw_c) - 180|`` over all members and
        crossovers ``|L(jw_c)| = 1``.  ``None`` when no member has a crossover; ``0.0`` when the
        family is not robustly stable.  Exact in the plant at every frequency examined; over
        frequencies a refined-grid estimate (an upper bound on the true worst case up to the
        refinement).
    frequency : float or None
        The crossover frequency of the worst member.
    member : dict or None
        ``{"np", "dp", "segment", "l"}``.
    vertex_phase_margin : float or None
        The same over the 16 vertex plants only (exact crossovers): shows what vertices miss.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI, interval plant
    >>> round(ku.phase_margin(loop).phase_margin, 1)
    13.9
    """

    phase_margin: float | None
    frequency: float | None
    member: dict | None
    vertex_phase_margin: float | None
    robustly_stable: bool

    def to_dict(self) -> dict:
        return {
            "phase_margin": self.phase_margin,
            "phase_margin_frequency": self.frequency,
            "phase_margin_member": self.member,
            "phase_margin_vertices": self.vertex_phase_margin,
        }


@dataclass(frozen=True)
class GainMargins:
    """Factors by which the controller gain can move over the whole family (see :func:`gain_margins`).

    Attributes
    ----------
    lower, upper : float or None
        ``k < 1`` and ``k > 1``: for every ``k`` strictly between them every member of
        ``Dc Dp + k Nc Np`` is Hurwitz, and at each some member is not.  ``None``: no factor on
        that side destabilises.  Both ``1.0`` when the family is not robustly stable at ``k = 1``.
    gain_set : tuple of (float, float or None)
        The exact set of ``k > 0`` for which every member is Hurwitz, open intervals, ``None`` for
        infinity: with the default ``mode="limiting"`` of a robustly stable family only its piece
        around ``k = 1`` (``(lower or 0, upper)``), with ``mode="exact"`` (or a family not robustly
        stable at ``k = 1``) every interval.
    method : str
        How the margins were obtained and checked.
    checked : bool
        The exact segment test passed just inside each finite margin (and at ``k = 1``).
    limiting : dict
        For each finite margin, the vertex or segment that limits it.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI, interval plant
    >>> g = ku.gain_margins(loop)
    >>> g.lower, g.upper          # no gain factor k > 0 destabilises this PI loop
    (None, None)
    """

    lower: float | None
    upper: float | None
    gain_set: tuple
    method: str
    checked: bool
    limiting: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "gain_margin_lower": self.lower,
            "gain_margin_upper": self.upper,
            "gain_set": [[lo, hi] for lo, hi in self.gain_set],
            "gain_margin_method": self.method,
            "gain_margin_checked": self.checked,
            "gain_margin_limiting": self.limiting,
        }


@dataclass(frozen=True)
class LoopWorstCase:
    """All worst-case figures of a fixed controller around an interval plant.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI, interval plant
    >>> w = ku.worst_case(loop)
    >>> w.robustly_stable, sorted(w.to_dict())[:3]
    (True, ['complementary_frequency', 'complementary_member', 'complementary_peak'])
    """

    sensitivity: LoopPeak
    complementary: LoopPeak
    gain: GainMargins
    phase: PhaseMargin
    robustly_stable: bool

    def to_dict(self) -> dict:
        """JSON form with the keys ``sensitivity_peak``, ``complementary_peak``,
        ``gain_margin_lower``, ``gain_margin_upper``, ``phase_margin`` (and detail keys)."""
        out = {
            "sensitivity_peak": json_number(self.sensitivity.peak),
            "complementary_peak": json_number(self.complementary.peak),
            "gain_margin_lower": self.gain.lower,
            "gain_margin_upper": self.gain.upper,
            "phase_margin": self.phase.phase_margin,
            "robustly_stable": self.robustly_stable,
        }
        for part in (self.sensitivity, self.complementary, self.gain, self.phase):
            for key, value in part.to_dict().items():
                out.setdefault(key, value)
        return out
