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
from ._worstcase_certify import hurwitz_on_box, screen_margins, segment_polynomials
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
#: Segments whose screened margin is within this (relative) of the smallest get an exact range.
SCREEN_SAFETY = 1e-2
#: The same for vertices (their exact ranges are cheap).
VERTEX_SAFETY = 5e-2
#: ``gain_margins=`` of :func:`loop_worst_case` and ``mode=`` of :func:`gain_margins`.
GAIN_MARGIN_MODES = ("limiting", "exact")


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


def _gkt_segments(fam: LoopFamily) -> list:
    """The 32 GKT segments of ``Dc Dp + k Nc Np`` as ``(start, step)``: ``start[i]``, ``step[i]`` the
    coefficients of ``s^i`` as polynomials in ``k`` (exact), ``A(s, k) + l B(s, k)``."""
    e = fam.exact_parts()
    A, B = e["A"], e["B"]

    def at(p, i):
        return p[i] if i < len(p) else Fraction(0)

    segments = []
    for na, nb, da, db in LOOP_SEGMENTS:
        start = [[at(B[da], i), at(A[na], i)] for i in range(fam.degree + 1)]
        step = [[at(B[db], i) - at(B[da], i), at(A[nb], i) - at(A[na], i)] for i in range(fam.degree + 1)]
        segments.append((start, step))
    return segments


def _segment_gain_set(fam: LoopFamily) -> ParameterRange:
    """The exact set of ``k > 0`` for which every member of ``Dc Dp + k Nc Np`` is Hurwitz: the
    one-parameter range over the 32 GKT segments ``A(s, k) + l B(s, k)``, bilinear in ``(k, l)``
    (:func:`~kharitonov_ude.stability._segment_range.segment_parameter_range`).  A drop-in
    replacement for :func:`_stable_gain_set` (same result type); about 0.3 s at closed-loop degree 6."""
    from ..stability._segment_range import segment_parameter_range

    return segment_parameter_range(_gkt_segments(fam), positive=True)


def _piece_around_one(kset: ParameterRange):
    """``(lo, hi)`` of the interval of ``kset`` that contains ``k = 1`` (``None``: unbounded)."""
    for a, b in kset.intervals:
        if (a is None or a < 1) and (b is None or b > 1):
            return a, b
    return None


def _at_l(P: list, l: int) -> list:
    """The bivariate ``P[i][j]`` (of ``l^i k^j``) at ``l = 0`` or ``1``: a bivariate without ``l``."""
    if l == 0:
        return [list(P[0])]
    width = max(len(r) for r in P)
    return [[sum(r[j] for r in P if j < len(r)) for j in range(width)]]


def _limiting_gain_piece(fam: LoopFamily):
    """The exact piece ``(lo, hi)`` around ``k = 1`` of the stable gain set over the 32 GKT segments
    (``None`` ends unbounded), with exact ranges only for the vertices and segments that may limit it.

    Requires robust stability at ``k = 1``.  The elements are the distinct vertex polynomials
    ``Dc Dp_j + k Nc Np_i`` (one-parameter families: exact ranges are cheap) and the distinct
    segments that their ends do not decide (a segment whose controller multiplier is special is
    Hurwitz wherever its ends are, for every ``k``: the vertex lemma, ``LoopFamily.special_segments``).
    (1) Float screening (:func:`~._worstcase_certify.screen_margins`) estimates where each element
    fails below and above 1; the vertices within ``VERTEX_SAFETY`` and the segments within
    ``SCREEN_SAFETY`` of the nearest estimate (a segment only where it is estimated to fail before
    both its ends) get exact one-parameter ranges; their intersection's piece is ``(lo, hi)``.  (2)
    Every other element must be proven Hurwitz on ``[1, r_hi]`` and ``[r_lo, 1]`` (times ``l`` in
    ``[0, 1]``) with rationals ``r_hi > hi``, ``r_lo < lo`` (the float ends are within 1e-9 relative of
    the exact ones, the rationals 2e-9 to 1e-8 beyond; :func:`~._worstcase_certify.hurwitz_on_box`).  A
    segment may use that its two ends are Hurwitz up to the margin, which the vertices' exact ranges
    and certificates have shown by then.  (3) An element that fails its certificate joins the exact
    ones and the piece is recomputed.  So the piece returned is the whole family's: every element is
    decided exactly or proven Hurwitz beyond the piece.  The screening cannot skip the true limiter:
    an element it leaves out fails its certificate (its own piece ends before ``r``) and is added; at
    worst every element is exact.  Returns the piece and the numbers of vertices and of segments
    decided by exact ranges."""
    from ..exact._realroots import simplest_between
    from ..stability._segment_range import segment_parameter_range

    segments, seen, vertex_index, vertices, seg_ends = [], set(), {}, [], []
    for (start, step), special in zip(_gkt_segments(fam), fam.special_segments()):
        ends = (tuple(map(tuple, start)), tuple(tuple(a + b for a, b in zip(r, d)) for r, d in zip(start, step)))
        idx = []
        for v in ends:  # every vertex is an element, also the ends of the segments they decide
            if v not in vertex_index:
                vertex_index[v] = len(vertices)
                vertices.append(([list(r) for r in v], [[Fraction(0)] * len(r) for r in v]))
            idx.append(vertex_index[v])
        key = frozenset(ends)
        # a segment and its reverse are the same set, a degenerate one is a vertex, and one whose ends
        # decide it (vertex lemma, LoopFamily.special_segments) needs nothing beyond its ends
        if key not in seen and not special and any(x for r in step for x in r):
            seen.add(key)
            segments.append((start, step))
            seg_ends.append(idx)
    polys = [segment_polynomials(a, b) for a, b in segments]
    vertex_polys: list = [None] * len(vertices)
    for (a, b), P in zip(seg_ends, polys):  # a segment's polynomials at l = 0 and 1 are its ends'
        for v, l in ((a, 0), (b, 1)):
            if vertex_polys[v] is None:
                vertex_polys[v] = [_at_l(q, l) for q in P]
    for v, (a, b) in enumerate(vertices):
        if vertex_polys[v] is None:
            vertex_polys[v] = segment_polynomials(a, b)
    nv = len(vertices)
    elements = vertices + segments
    element_polys = vertex_polys + polys
    est = screen_margins(element_polys)
    chosen: set = set()
    for side in (0, 1):
        v = est[:, side]
        best = v.max() if side == 0 else v.min()
        if (side == 0 and best <= 0) or (side == 1 and math.isinf(best)):
            continue  # nothing seen to fail on this side
        for e in range(len(elements)):
            if e < nv:
                near = v[e] >= best * (1 - VERTEX_SAFETY) if side == 0 else v[e] <= best * (1 + VERTEX_SAFETY)
            else:
                a, b = seg_ends[e - nv]
                inner = (v[e] > max(v[a], v[b]) * (1 + 1e-6)) if side == 0 else (v[e] < min(v[a], v[b]) * (1 - 1e-6))
                near = inner and (v[e] >= best * (1 - SCREEN_SAFETY) if side == 0 else v[e] <= best * (1 + SCREEN_SAFETY))
            if near:
                chosen.add(e)
    certified: dict = {}
    while True:
        piece = (None, None)  # nothing chosen: try to certify every element on (0, inf)
        if chosen:
            piece = _piece_around_one(segment_parameter_range([elements[e] for e in sorted(chosen)], positive=True))
        if piece is None:  # pragma: no cover - the family is robustly stable at k = 1
            raise ArithmeticError("the gain set of the limiting elements does not contain k = 1")
        lo, hi = piece
        lo = None if lo is None or lo <= 0 else lo
        hi = None if hi is None or math.isinf(hi) else hi
        r_lo = Fraction(0) if lo is None else simplest_between(Fraction(lo * (1 - 1e-8)), Fraction(lo * (1 - 2e-9)))
        # (near the top of the float range, prove the others Hurwitz on [1, inf) instead: more than needed)
        r_hi = None if hi is None or not math.isfinite(hi * (1 + 1e-8)) else simplest_between(
            Fraction(hi * (1 + 2e-9)), Fraction(hi * (1 + 1e-8)))

        def proven(e):
            key = (e, r_lo, r_hi)
            if key not in certified:
                ends = e >= nv  # a segment's ends (vertices) are proven before it is looked at
                certified[key] = (hurwitz_on_box(element_polys[e], Fraction(1), r_hi, ends_hurwitz=ends)
                                  and hurwitz_on_box(element_polys[e], r_lo, Fraction(1), ends_hurwitz=ends))
            return certified[key]

        failed = {e for e in range(nv) if e not in chosen and not proven(e)}
        if not failed:
            failed = {e for e in range(nv, len(elements)) if e not in chosen and not proven(e)}
            if failed:  # the nearest estimated failures first (ties within the safety factor)
                f = sorted(failed)
                lows, highs = est[f, 0], est[f, 1]
                pick = set()
                if lows.max() > 0:
                    pick |= {f[i] for i in np.flatnonzero(lows >= lows.max() * (1 - SCREEN_SAFETY))}
                if math.isfinite(highs.min()):
                    pick |= {f[i] for i in np.flatnonzero(highs <= highs.min() * (1 + SCREEN_SAFETY))}
                failed = pick or failed
        if not failed:
            return (lo, hi), (sum(1 for e in chosen if e < nv), sum(1 for e in chosen if e >= nv))
        chosen |= failed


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


def _gain_margins(fam: LoopFamily, unstable, mode: str = "limiting") -> GainMargins:
    if mode == "limiting" and unstable is None:
        (lower, upper), (n_vertices, n_segments) = _limiting_gain_piece(fam)
        limiting = {side: _limiting_vertex(fam, m) for side, m in (("lower", lower), ("upper", upper)) if m is not None}
        method = (f"exact piece around k = 1 of the one-parameter range in k over the 32 GKT extremal segments: "
                  f"exact ranges for the {n_vertices} limiting vertex polynomial(s) and {n_segments} segment(s), every "
                  f"other one proven Hurwitz beyond both margins (Bernstein bounds on c_0, c_m and Delta_(m-1))")
        return GainMargins(lower, upper, ((0.0 if lower is None else lower, upper),), method, True, limiting)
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


def checked_gain_mode(mode) -> str:
    """``mode`` if it is one of ``GAIN_MARGIN_MODES``, else a SpecError naming ``gain_margins``."""
    if mode not in GAIN_MARGIN_MODES:
        raise SpecError("gain_margins", f"expected 'limiting' (exact ranges for the limiting segments only) or "
                        f"'exact' (the whole exact gain set), got {mode!r}")
    return mode


def gain_margins(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None, *,
                 mode: str = "limiting") -> GainMargins:
    """Factors ``k < 1`` and ``k > 1`` by which the controller gain can move before some member of
    ``Dc Dp + k Nc Np`` loses stability.

    The margins are the ends of the piece around ``k = 1`` of the exact set of ``k > 0`` for which
    all 32 GKT extremal segments ``Dc Dp + k Nc Np`` are Hurwitz (the 16 vertex polynomials alone can
    be wrong on both sides, note 5.3).  ``mode="limiting"`` (default) computes that piece with exact
    one-parameter ranges only for the vertices and segments that may limit it (picked by a float
    screening) and proves every other segment Hurwitz a little beyond both ends, exactly and without
    resultants (Bernstein bounds on ``c_0``, ``c_m`` and ``Delta_(m-1)`` over ``k`` times the segment
    parameter; ``_worstcase_certify``); an element the screening left out that fails its proof is
    decided exactly too, so the margins are the exact ones.  ``mode="exact"`` computes the exact set
    over all 32 segments (the segment engine of ``stability/_segment_range.py``, several times
    slower) and then checks the segments exactly just inside each margin (relative ``1e-6``).  The
    margins agree; only ``gain_set`` differs: the piece around 1 in ``"limiting"`` mode, every
    interval in ``"exact"`` mode.  A family that is not robustly stable at ``k = 1`` always gets the
    whole exact set.

    ``lower``/``upper`` are ``None`` when no factor on that side destabilises, and both ``1.0``
    when the family is not robustly stable at ``k = 1``.
    {params}
    mode : {"limiting", "exact"}
        How the stable gain set is computed (above).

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

    A PI controller around ``1/((s + 1)(s + 2)(s + 3))`` +- 10 %: the fast and the full exact
    computation give the same margin.

    >>> pi = ([0.5, 1], [0, 1], [1], [1.2], [5.4, 9.9, 5.4, 1], [6.6, 12.1, 6.6, 1])
    >>> fast, full = gain_margins(*pi), gain_margins(*pi, mode="exact")
    >>> fast.upper == full.upper, round(fast.upper, 6), fast.gain_set == full.gain_set
    (True, 28.845661, True)
    """
    mode = checked_gain_mode(mode)
    fam = loop_family(*loop_inputs("the gain margins", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper)))
    return _gain_margins(fam, fam.unstable_segment(), mode)


gain_margins.__doc__ = gain_margins.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)


def loop_worst_case(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None, *,
                    rtol: float = DEFAULT_RTOL, gain_margins: str = "limiting") -> LoopWorstCase:
    """Sensitivity and complementary peaks, gain margins and phase margin of a fixed controller
    around an interval plant, with robust stability decided once.

    See :func:`sensitivity_peak`, :func:`complementary_peak`, :func:`gain_margins` and
    :func:`phase_margin`.
    {params}
    rtol : float
        Relative gap at which the certified peak searches stop.
    gain_margins : {"limiting", "exact"}
        ``mode`` of :func:`gain_margins` (same margins; ``"exact"`` also gives every interval of
        ``gain_set``, several times slower).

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
    mode = checked_gain_mode(gain_margins)
    fam = loop_family(*arrays)
    unstable = fam.unstable_segment()
    return LoopWorstCase(
        loop_peak(fam, "S", rtol, unstable),
        loop_peak(fam, "T", rtol, unstable),
        _gain_margins(fam, unstable, mode),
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
