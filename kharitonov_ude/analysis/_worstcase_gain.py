"""Worst case in frequency: gain margins, all loop figures at once and the loop envelope."""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from .._validate import real_vector
from ..stability._oneparam import ParameterRange, common_parameter_range
from ..stability._routh import max_real_part
from ._worstcase_loop import (
    LOOP_ARRAYS_DOC,
    LOOP_PARAMETERS_DOC,
    LoopFamily,
    loop_family,
    loop_inputs,
    loop_peak,
    unstable_member,
)
from ._worstcase_numeric import DEFAULT_RTOL, K_NAMES, LOOP_SEGMENTS, at_j, checked_rtol, pad_to, to_fraction
from ._worstcase_phase import family_phase_margin, phase_margin_branches, rect_min
from ._worstcase_results import GainMargins, LoopWorstCase


# ----------------------------------------------------------------------------
# gain margins
# ----------------------------------------------------------------------------

#: How far inside a margin (relative) the exact segment check is made.
_GAIN_CHECK_OFFSET = 1e-6
#: Relative accuracy of the segment bisection when the check fails.
_GAIN_BISECTION_RTOL = 1e-9


def _stable_gain_set(fam: LoopFamily) -> ParameterRange:
    """The set of ``k > 0`` for which ``Dc Dp + k Nc Np`` is Hurwitz, as used by :func:`gain_margins`.

    This is the one step the exact segment engine replaces.  For now: the exact one-parameter
    set common to the 16 vertex polynomials ``Dc Dp_j + k Nc Np_i`` (candidate points from
    ``c_0``, ``c_m``, ``Delta_(m-1)`` in ``k``, exact root isolation).  It contains the true set
    (the vertices are members) and equals it when ``Nc`` and ``Dc`` are special (GKT (ii), note
    5.3); in general the 32 GKT segments can remove more, which the checks in
    :func:`gain_margins` detect near the margins.
    """
    e = fam.exact_parts()
    families, seen = [], set()
    for A in e["A"]:
        for B in e["B"]:
            key = (tuple(B), tuple(A))
            if key not in seen:
                seen.add(key)
                families.append((B, A))
    return common_parameter_range(families, positive=True)


def _segment_gain_set(fam: LoopFamily) -> ParameterRange:
    """The exact set of ``k > 0`` for which every member of ``Dc Dp + k Nc Np`` is Hurwitz: the
    one-parameter range over the 32 GKT segments ``A(s, k) + l B(s, k)``, bilinear in ``(k, l)``
    (:func:`~kharitonov_ude.stability._segment_range.segment_parameter_range`).  A drop-in
    replacement for :func:`_stable_gain_set` (same result type); about 0.3 s at closed-loop degree 6."""
    from ..stability._segment_range import segment_parameter_range

    e = fam.exact_parts()
    A, B = e["A"], e["B"]

    def at(p, i):
        return p[i] if i < len(p) else Fraction(0)

    segments = []
    for na, nb, da, db in LOOP_SEGMENTS:
        start = [[at(B[da], i), at(A[na], i)] for i in range(fam.degree + 1)]
        step = [[at(B[db], i) - at(B[da], i), at(A[nb], i) - at(A[na], i)] for i in range(fam.degree + 1)]
        segments.append((start, step))
    return segment_parameter_range(segments, positive=True)


def _limiting_vertex(fam: LoopFamily, k: float) -> dict:
    NK, DK = fam.members()
    best = None
    for i in range(4):
        for j in range(4):
            p = np.convolve(fam.Dc, DK[j])
            q = k * np.convolve(fam.Nc, NK[i])
            n = max(len(p), len(q))
            re = max_real_part(pad_to(p, n) + pad_to(q, n))
            if best is None or re > best[0]:
                best = (re, i, j)
    _, i, j = best
    return {"np": [float(v) for v in NK[i]], "dp": [float(v) for v in DK[j]], "segment": f"Np = {K_NAMES[i]}, Dp = {K_NAMES[j]} (vertex)"}


def _gain_margins(fam: LoopFamily, unstable) -> GainMargins:
    kset = _segment_gain_set(fam)  # exact: the one-parameter range over the 32 GKT segments
    gain_set = tuple((0.0 if lo is None else lo, hi) for lo, hi in kset.intervals)
    method = "exact one-parameter range in k over the 32 GKT extremal segments (checked just inside each margin)"
    if unstable is not None or not kset.contains(1.0):
        limiting = {"k = 1": unstable_member(fam, unstable)} if unstable is not None else {}
        return GainMargins(1.0, 1.0, gain_set, method, True, limiting)
    lo = hi = None
    for (a, b) in kset.intervals:
        if (a is None or a < 1) and (b is None or b > 1):
            lo, hi = a, b
    lower = None if lo is None or lo <= 0 else float(lo)
    upper = None if hi is None or math.isinf(hi) else float(hi)
    checked = True
    limiting = {}
    margins = {}
    for side, m in (("lower", lower), ("upper", upper)):
        if m is None:
            margins[side] = None
            continue
        inside = m * (1 + _GAIN_CHECK_OFFSET) if side == "lower" else m * (1 - _GAIN_CHECK_OFFSET)
        bad = fam.unstable_segment(to_fraction(inside))
        if bad is None:
            margins[side] = m
            limiting[side] = _limiting_vertex(fam, m)
            continue
        # The segments lose stability before the vertices do: bisect (in log k, exact segment tests)
        # between 1 (stable) and the failing point.
        checked = False
        good, fail = 1.0, inside
        while abs(math.log(fail / good)) > _GAIN_BISECTION_RTOL:
            mid = math.sqrt(good * fail)
            idx = fam.unstable_segment_fast(mid)
            if idx is None:
                good = mid
            else:
                fail, bad = mid, idx
        margins[side] = fail
        limiting[side] = unstable_member(fam, bad)
    if not checked:
        method = "vertex one-parameter set; a GKT segment fails inside it: margin by exact segment bisection"
    return GainMargins(margins["lower"], margins["upper"], gain_set, method, checked, limiting)


def gain_margins(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None) -> GainMargins:
    """Factors ``k < 1`` and ``k > 1`` by which the controller gain can move before some member of
    ``Dc Dp + k Nc Np`` loses stability.

    Two steps.  (1) The stable set of ``k > 0``: the exact one-parameter range over the 32 GKT
    extremal segments ``Dc Dp + k Nc Np`` (bilinear in ``k`` and the segment parameter; the
    segment engine of ``stability/_segment_range.py``); the piece that contains ``k = 1`` gives
    the margins.  The 16 vertex polynomials alone can be wrong on both sides (note 5.3).  (2)
    Exact checks with the segment test on the 32 GKT segments at ``k = 1`` (robust stability)
    and just inside each finite margin (relative ``1e-6``); a failure there (which the exact set
    rules out) would fall back to a bisection in ``k`` with exact segment tests, and
    ``checked`` would say so.

    ``lower``/``upper`` are ``None`` when no factor on that side destabilises, and both ``1.0``
    when the family is not robustly stable at ``k = 1``.
    {params}

    Returns
    -------
    GainMargins

    Examples
    --------
    ``C = 1``, ``G = 1/(s^2 + a s + 1)``, ``a`` in ``[0.5, 1]``, times ``k``: ``s^2 + a s + 1 + k``
    is stable for every ``k > -1``: no factor destabilises.

    >>> gm = gain_margins([1], [1], [1], [1], [1, 0.5, 1], [1, 1, 1])
    >>> gm.lower, gm.upper
    (None, None)
    >>> import kharitonov_ude as ku
    >>> gain_margins(ku.IntervalPlantLoop([1], [1], [1], [1], [1, 0.5, 1], [1, 1, 1])) == gm   # one model
    True
    """
    fam = loop_family(*loop_inputs("the gain margins", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper)))
    return _gain_margins(fam, fam.unstable_segment())


gain_margins.__doc__ = gain_margins.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)


def loop_worst_case(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None, *,
                    rtol: float = DEFAULT_RTOL) -> LoopWorstCase:
    """Sensitivity and complementary peaks, gain margins and phase margin of a fixed controller
    around an interval plant, with robust stability decided once.

    See :func:`sensitivity_peak`, :func:`complementary_peak`, :func:`gain_margins` and
    :func:`phase_margin`.
    {params}
    rtol : float
        Relative gap at which the certified peak searches stop.

    Returns
    -------
    LoopWorstCase

    Examples
    --------
    >>> res = loop_worst_case([1], [1], [1], [1], [1, 1], [2, 1])
    >>> d = res.to_dict()
    >>> round(d["sensitivity_peak"], 9), round(d["complementary_peak"], 9), d["gain_margin_upper"]
    (1.0, 0.5, None)
    >>> import kharitonov_ude as ku
    >>> loop_worst_case(ku.IntervalPlantLoop([1], [1], [1], [1], [1, 1], [2, 1])) == res   # one model
    True
    """
    arrays = loop_inputs("the loop worst case", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper))
    rtol = checked_rtol(rtol)
    fam = loop_family(*arrays)
    unstable = fam.unstable_segment()
    return LoopWorstCase(
        loop_peak(fam, "S", rtol, unstable),
        loop_peak(fam, "T", rtol, unstable),
        _gain_margins(fam, unstable),
        family_phase_margin(fam, unstable),
        unstable is None,
    )


loop_worst_case.__doc__ = loop_worst_case.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)


@dataclass(frozen=True)
class LoopEnvelope:
    """Per-frequency worst cases of a fixed loop (exact at each frequency; no stability check).

    Attributes
    ----------
    w : tuple of float
    sensitivity, complementary : tuple of float
        ``max |S(jw)|`` and ``max |T(jw)|`` over the family.
    min_closed_loop : tuple of float
        ``min |Dc Dp + Nc Np|(jw)``: the distance from 0 to the closed loop's value set (note 5.1).
    loop_gain_lower, loop_gain_upper : tuple of float
        ``min`` and ``max`` of ``|L(jw)|`` (note 5.2: rectangle corners and distances).
    phase_margin : tuple of float
        The worst ``|arg L - 180|`` (degrees) over the members crossing over at that ``w``
        (``nan`` where none does).
    """

    w: tuple
    sensitivity: tuple
    complementary: tuple
    min_closed_loop: tuple
    loop_gain_lower: tuple
    loop_gain_upper: tuple
    phase_margin: tuple

    def to_dict(self) -> dict:
        def clean(v):
            return [None if not math.isfinite(x) else x for x in v]

        return {k: clean(getattr(self, k)) for k in (
            "w", "sensitivity", "complementary", "min_closed_loop", "loop_gain_lower", "loop_gain_upper", "phase_margin")}


def loop_envelope(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper, w) -> LoopEnvelope:
    """Per-frequency worst cases of a fixed controller around an interval plant (see :class:`LoopEnvelope`).
    {params}
    w : sequence of float
        Frequencies ``>= 0``.

    Examples
    --------
    The closed loop of note 1.3 (not robustly stable) nearly reaches 0 at ``w = 0.95``: the
    distance from 0 to its value set, the hull of the 16 vertex values, is small.

    >>> env = loop_envelope([3, 0.6, 3], [1.5, 1.1, 2.2], [0.5, 1.5], [2, 2.3],
    ...                     [0.3, 1, 1.4, 1], [0.9, 2.1, 1.5, 1], [0.95])
    >>> round(env.min_closed_loop[0], 5)
    0.02063
    """
    fam = loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    w = np.asarray(real_vector("w", w), dtype=float)
    if np.any(w < 0):
        raise SpecError("w", "expected frequencies >= 0")
    w0 = fam.w0()
    S, T = fam.band("S", w0, False), fam.band("T", w0, False)
    x = w / w0
    s_val, dmin, _ = S.evaluate(x)
    t_val = T.evaluate(x)[0]
    Ncv = np.abs(at_j(S.Nc, x)[:, 0])
    Dcv = np.abs(at_j(S.Dc, x)[:, 0])
    Nv, Dv = at_j(S.NpK, x), at_j(S.DpK, x)
    with np.errstate(divide="ignore", invalid="ignore"):
        upper = Ncv * np.abs(Nv).max(axis=1) / (Dcv * rect_min(Dv)[0])
        lower = Ncv * rect_min(Nv)[0] / (Dcv * np.abs(Dv).max(axis=1))
    pm = phase_margin_branches(T, x)[0].reshape(len(x), -1).min(axis=1)
    pm = np.where(np.isfinite(pm), np.degrees(pm), np.nan)
    return LoopEnvelope(*(tuple(np.asarray(v, dtype=float).tolist()) for v in (w, s_val, t_val, dmin, lower, upper, pm)))


loop_envelope.__doc__ = loop_envelope.__doc__.replace("{params}", LOOP_ARRAYS_DOC)
