"""Worst case in frequency over uncertain loops: exact at every frequency, certified over all frequencies.

Two kinds of family reach this module as raw data (coefficients lowest power first, as everywhere
in the package; frequencies in rad per time unit of the coefficients):

* **UDE loops.** ``Pc = F0 + r F2 P`` with ``P`` an interval polynomial, ``F0``, ``F2`` fixed and
  ``r`` in ``[r1, r2]`` (``r > 0``; ``r1 = r2`` allowed).  The disturbance response is
  ``Y/D = r F2 / Pc``.
* **A fixed controller** ``C = Nc/Dc`` around an interval plant ``G = Np/Dp`` (independent
  interval numerator and denominator): closed loop ``delta = Dc Dp + Nc Np``, sensitivity
  ``S = Dc Dp / delta``, complementary sensitivity ``T = Nc Np / delta``, loop ``L = C G``.

**Value sets (exact per frequency).**  For ``w >= 0`` the values ``p(jw)`` of an interval polynomial
fill the axis-parallel rectangle whose corners are the four Kharitonov polynomials ``K1..K4`` at
``jw`` (even and odd coefficients vary independently); its edges are the four Kharitonov segments
(pairs sharing the even or the odd part: (K1,K3), (K1,K4), (K2,K3), (K2,K4)).

* UDE: ``|Y/D| = |F2| / |t F0 + F2 p|`` with ``t = 1/r`` in ``[1/r2, 1/r1]``.  The values of
  ``t F0 + F2 p`` fill the Minkowski sum of the segment ``[t1, t2] F0(jw)`` and the rotated,
  scaled rectangle ``F2(jw) R(w)``: a convex polygon whose boundary lies on 12 segments (an end of
  the ``t`` segment plus a rectangle edge, or the ``t`` segment plus a rectangle corner), the
  images of the 12 GKT extremal segments of the family.  So
  ``max |Y/D(jw)| = |F2(jw)| / dist(0, polygon)``, a point-to-segment distance on 12 segments.
* Loop: the boundary of the value set ``V(w) = {n/d}`` of ``G(jw)`` lies on the 32 segment plants
  (an ``Np`` corner over a ``Dp`` edge, or an ``Np`` edge over a ``Dp`` corner).  Proof: ``g`` is
  in ``V`` iff ``0`` is in the convex polygon ``RN - g RD``; if ``g`` is on the boundary of ``V``,
  ``0`` is on the boundary of that Minkowski sum (an interior ``0`` survives small changes of
  ``g``), and every boundary point of a Minkowski sum of two convex polygons is a corner of one
  plus a point on an edge of the other (for two parallel edges slide along them until one end is
  a corner).  ``max |S| = 1 / min |1 + C G|`` is attained at the point of ``V`` nearest to
  ``-1/C``, on the boundary when that point is outside ``V``, i.e. on a segment plant; likewise
  ``max |T|`` at the point of ``1/V`` (boundary: the inverted segment plants) nearest to ``-C``.
  Along a segment plant ``|S|^2`` and ``|T|^2`` are ratios of two quadratics in the segment
  parameter ``l``, whose maximum on ``[0, 1]`` is at ``l = 0``, ``l = 1`` or a root of a quadratic
  (the cubic terms of the derivative cancel): closed form, no ``l`` grid.  The value set of
  ``delta(jw)`` is a polygon too (corners of one parallelogram plus edges of the other), so
  ``min |delta(jw)|`` is a point-to-segment distance on the same 32 segments (note 5.1).

Robust stability is decided first and exactly: the GKT extremal segments of ``Pc`` (12) or of
``delta`` (32) by the exact segment test.  A family that is not robustly stable has a member with
a root on or right of the axis: its peaks are reported as infinite (``robustly_stable`` false)
rather than as numbers.  For a robustly stable family (of fixed degree) 0 is outside every value
set at every ``w`` (zero exclusion), so the per-frequency values above are finite and exact.

**Frequency search (certified, branch and bound).**  Let ``g(w) = max_m |N_m(jw)/D_m(jw)|`` over
the members ``m`` (``N/D`` is ``F2/(t F0 + F2 p)``, ``S`` or ``T``).  The frequency axis is split at
``w0`` (a power of two near the geometric mean of the closed-loop root moduli) into
``w = w0 x`` and ``w = w0 / x``, ``x`` in ``[0, 1]``; on the second band every polynomial is
reversed (``X(s) = s^deg X~(1/s)``), which turns ``w -> inf`` into ``x = 0`` and keeps the same
kind of family, so both bands are compact and treated alike.  For an interval ``I = [c - h, c + h]``
let ``N1 >= |N_m'|`` and ``D1 >= |D_m'|`` for every member ``m`` on ``I``: the derivatives' largest
moduli at ``c`` (triangle inequality over rectangle corners: ``|(F P)'| <= |F'| max|P| + |F| max|P'|``,
``P'`` being an interval polynomial too) plus ``h`` times a coefficient bound of the second
derivative, ``sum_k k (k-1) A_k (c + h)^(k-2)`` with ``A_k`` the largest ``|coefficient|`` over the
box.  Then ``|D_m| >= Dlow = dmin(c) - h D1`` on ``I``, with ``dmin(c)`` the exact polygon distance,
and from ``|H_m'| <= |N_m'|/|D_m| + |H_m| |D_m'|/|D_m|`` and ``|H_m| <= g(c) + h L``:

    sup_I |H_m'| <= L = (N1 + g(c) D1) / (Dlow - h D1),        sup_I g <= g(c) + h L.

For loops ``S + T = 1``, so ``|S'| = |T'|`` and ``L`` is the smaller of the bounds through ``S`` and
through ``T`` (the other's maximum at ``c`` bounded by ``max |Nc Np| / min |delta|``); near
``|S| = 1`` at high frequencies the route through the small ``T`` is far tighter.  Starting from a
coarse grid, every interval whose bound exceeds ``(1 + rtol)`` times the best value found so far
(on either band) is halved; the others are discarded, soundly, since the best value only grows.
The search ends when nothing is left: then ``peak <= sup g <= upper_bound <= peak (1 + rtol)``.  A
narrow resonance cannot be missed: an interval is only discarded when its bound, which holds for
every frequency in it, is below the best value.  (It terminates because the value sets stay a
positive distance from 0 on the compact bands.)  No candidate frequencies "where the nearest-point
structure changes" are needed: the bound holds across such changes.  Finally every cluster of
discarded intervals whose bound reaches the best value (the only places where ``g`` can exceed it)
is searched by golden section on the exact ``g``, so ``peak`` is a value attained by a reported
member at a reported frequency and in practice equals ``sup g`` to ~1e-15 (the brute-force tests
agree to that); ``upper_bound`` is the certificate.  The cost grows like ``1/sqrt(rtol)`` (a
first-order bound around a smooth maximum) and hardly with the sharpness of a resonance (a sharper
peak is narrower).  Floating-point rounding (relative ~1e-13 at the evaluated points) is not
controlled by directed rounding.

**Phase margin (per frequency exact, over frequencies an estimate).**  The phase margin of the
family is the smallest angle ``|arg L(jw_c) - 180 deg|`` over all members and all their crossovers
``|L(jw_c)| = 1``: the smallest phase lag or lead ``e^(-+j theta)`` that puts some member's Nyquist
plot through ``-1``.  At a fixed ``w`` the crossing points of the value set of ``L(jw)`` nearest to
``-1`` (in angle) are on its boundary, hence on the 32 segment plants, and on each segment plant
``|L| = 1`` is a quadratic in ``l``: closed form, exact in ``l``.  Over ``w`` the worst case is
either a crossover of a vertex plant (``l = 0, 1``; found exactly as positive roots of the
polynomial ``|Nc Np|^2 - |Dc Dp|^2`` in ``w^2``) or a local minimum of a smooth branch ``l(w)``;
those are bracketed on a fine logarithmic grid spanning all crossovers and refined by
golden-section search.  The last step is not certified (note 5.4: no exact finite algorithm is
verified), so ``phase_margin`` is an estimate from above of the true worst case, exact in the
plant parameters at every frequency it looks at.

**Gain margins.**  See :func:`gain_margins`: the exact piece around ``k = 1`` of the stable gain set
over the 32 GKT segments, with exact one-parameter ranges only for the vertices and segments that
may limit it and exact proofs (no resultants) that every other segment stays Hurwitz beyond it
(``_worstcase_certify``); ``gain_margins="exact"`` computes the whole exact set.

**Modules.**  This module is the front (the models, :func:`worst_case`, and every public name); the
work is in its siblings, one job each: ``_worstcase_numeric`` (input checking, exact and float
polynomial helpers), ``_worstcase_search`` (the two bands and the certified search on one),
``_worstcase_results`` (the frozen result types), ``_worstcase_ude`` (the disturbance peak and
envelope), ``_worstcase_loop`` (the loop family, the S and T peaks), ``_worstcase_phase`` (the phase
margin), ``_worstcase_certify`` (the float screening and the exact certificates of the gain margins)
and ``_worstcase_gain`` (gain margins, :func:`loop_worst_case`, the loop envelope).
"""

from __future__ import annotations

from .._errors import SpecTypeError
from ..families._kinds import design_or_family, filter_constant, is_kind
from ._worstcase_gain import LoopEnvelope, checked_gain_mode, gain_margins, loop_envelope, loop_worst_case
from ._worstcase_loop import complementary_peak, loop_arrays, sensitivity_peak
from ._worstcase_numeric import DEFAULT_RTOL
from ._worstcase_phase import phase_margin
from ._worstcase_results import DisturbancePeak, GainMargins, LoopPeak, LoopWorstCase, PhaseMargin
from ._worstcase_ude import DisturbanceEnvelope, disturbance_envelope, disturbance_peak


__all__ = [
    "worst_case",
    "ude_arrays",
    "loop_arrays",
    "DisturbancePeak",
    "disturbance_peak",
    "DisturbanceEnvelope",
    "disturbance_envelope",
    "LoopPeak",
    "sensitivity_peak",
    "complementary_peak",
    "PhaseMargin",
    "phase_margin",
    "GainMargins",
    "gain_margins",
    "LoopWorstCase",
    "loop_worst_case",
    "LoopEnvelope",
    "loop_envelope",
    "DEFAULT_RTOL",
]

# ----------------------------------------------------------------------------
# the models
# ----------------------------------------------------------------------------


def ude_arrays(design) -> tuple:
    """``(F0, F2, p_lower, p_upper, r1, r2)`` with ``Pc = F0 + r F2 P`` (the engine's UDE family).

    ``F2 = Df - Nf``, ``F0 = Df (Pm + Pk) - F2 Pa`` at the design's ``T``; ``P`` the plant's interval
    polynomial ``s^n + sum (a_i + f_i) s^(i-1)``; ``r = b0/b`` over the gain interval (one value for a
    known gain).  Exact coefficients rounded once."""
    A, B, _ = design.pc_parts()
    Nf, Df = design.filter_polynomials()
    m = max(len(Nf), len(Df))
    F2 = [float((Df[i] if i < len(Df) else 0) - (Nf[i] if i < len(Nf) else 0)) for i in range(m)]
    F0 = [float(a - b) for a, b in zip(A, B)]
    a = design.plant.a
    p_lower = [x + f for x, f in zip(a, design.plant.f_lower)] + [1.0]
    p_upper = [x + f for x, f in zip(a, design.plant.f_upper)] + [1.0]
    lo, hi = design.plant.b_interval
    r = sorted(float(design.gain_ratio(b)) for b in (lo, hi))  # b0 / b exactly, rounded once: ends in the box
    return F0, F2, p_lower, p_upper, r[0], r[1]


def worst_case(model, *, rtol: float = DEFAULT_RTOL, gain_margins: str = "limiting"):
    """The worst case in frequency over a whole family, exact per frequency, certified over frequency.

    Parameters
    ----------
    model : UDEDesign or IntervalPlantLoop
        A UDE loop (any filter, a known or uncertain gain; ``T`` required): the
        largest ``|Y/D(jw)|`` of the disturbance response ``Y/D = r (Df - Nf) / Pc``.
        A fixed controller around an interval plant: the sensitivity and
        complementary peaks, the gain margins (exact, over the 32 GKT segments)
        and the smallest phase margin (an estimate, see :func:`phase_margin`).
    rtol : float
        Relative gap at which the certified peak searches stop.
    gain_margins : {"limiting", "exact"}
        Loops only.  ``"limiting"`` (default): exact one-parameter ranges only for
        the vertices and segments that may limit the margins, every other segment
        proven Hurwitz beyond them (:func:`loop_worst_case`); ``"exact"``: the
        exact range over all 32 segments, whose ``gain_set`` also lists the
        intervals of stable ``k`` away from ``k = 1``.  The margins are the same.

    Returns
    -------
    DisturbancePeak or LoopWorstCase
        ``to_dict()`` has ``disturbance_peak``, ``disturbance_frequency`` (UDE),
        or ``sensitivity_peak``, ``complementary_peak``, ``gain_margin_lower``,
        ``gain_margin_upper``, ``phase_margin`` (loops).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> d = ku.worst_case(ku.example("servo")).to_dict()
    >>> round(d["disturbance_peak"], 7), round(d["disturbance_frequency"], 2)   # the member f = 0: 5 T / 50 near w = 5
    (0.0004998, 5.0)
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI around [1, 2]/(s^2 + ...)
    >>> w = ku.worst_case(loop).to_dict()
    >>> w["gain_margin_upper"] is None, round(w["sensitivity_peak"], 2), round(w["phase_margin"], 1)
    (True, 4.34, 13.9)
    """
    model = design_or_family("model", model)
    checked_gain_mode(gain_margins)
    if is_kind(model, "ude"):
        filter_constant(model, "the worst case needs")
        return disturbance_peak(*ude_arrays(model), rtol=rtol)
    if is_kind(model, "interval_plant"):
        return loop_worst_case(model, rtol=rtol, gain_margins=gain_margins)
    raise SpecTypeError("model", f"the worst case in frequency is computed for a UDE design (disturbance peak) or "
                        f"a fixed controller around an interval plant (sensitivity, margins); got "
                        f"{type(model).__name__}")
