"""Worst case in frequency of a fixed controller around an interval plant: the family and the S and T peaks.

See :mod:`kharitonov_ude.analysis._worstcase` for the method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._errors import SpecError, SpecTypeError
from ..families._family import is_special_multiplier
from ..families._kinds import design_or_family, is_kind
from ..stability._routh import hurwitz_exact
from ..stability._segments import point_verdicts, segment_is_stable_exact, segment_verdicts
from ._worstcase_numeric import (
    DEFAULT_RTOL,
    LOOP_SEGMENTS,
    abs_convolve,
    band_coefficients,
    band_interval,
    checked_interval,
    checked_rtol,
    fixed_vector,
    fraction_add,
    fraction_multiply,
    fraction_scale,
    kharitonov_corners,
    lead_signs,
    pad_to,
    scale_of,
    to_fraction,
)
from ._worstcase_results import LoopPeak
from ._worstcase_search import LoopBand, loop_member, peak_over_bands


# ----------------------------------------------------------------------------
# fixed controller around an interval plant
# ----------------------------------------------------------------------------


@dataclass
class LoopFamily:
    Nc: np.ndarray
    Dc: np.ndarray
    np_lo: np.ndarray
    np_hi: np.ndarray
    dp_lo: np.ndarray
    dp_hi: np.ndarray
    degree: int
    _exact: dict = field(default_factory=dict)

    def exact_parts(self):
        if "A" not in self._exact:
            self._exact["Nc"] = [to_fraction(v) for v in self.Nc]
            self._exact["Dc"] = [to_fraction(v) for v in self.Dc]
            NK = [[to_fraction(v) for v in row] for row in kharitonov_corners(self.np_lo, self.np_hi)]
            DK = [[to_fraction(v) for v in row] for row in kharitonov_corners(self.dp_lo, self.dp_hi)]
            self._exact["A"] = [fraction_multiply(self._exact["Nc"], n) for n in NK]  # Nc Np_i
            self._exact["B"] = [fraction_multiply(self._exact["Dc"], d) for d in DK]  # Dc Dp_j
        return self._exact

    def exact_segments(self, k: Fraction):
        """The 32 GKT segments of ``Dc Dp + k Nc Np`` (exact): ``(index, p0, p1)``."""
        e = self.exact_parts()
        A, B = e["A"], e["B"]
        out = []
        for idx, (na, nb, da, db) in enumerate(LOOP_SEGMENTS):
            p0 = fraction_add(B[da], fraction_scale(k, A[na]))
            p1 = fraction_add(B[db], fraction_scale(k, A[nb]))
            out.append((idx, p0, p1))
        return out

    def special_segments(self) -> tuple:
        """For each of the 32 GKT segments, whether its ends decide it (the vertex lemma).

        Along a segment only ``Dp`` (then ``p1 - p0 = Dc (Dp_b - Dp_a)``) or only ``Np`` (``k Nc (Np_b -
        Np_a)``) moves, and a Kharitonov edge moves only the even or only the odd coefficients, so
        ``p1 - p0`` is the controller polynomial times an even or odd polynomial.  When that controller
        polynomial has the form ``s^t (a s + b) U(s) R(s)`` (:func:`is_special_multiplier`), so has
        ``p1 - p0``, and then a segment whose ends are Hurwitz of one degree with same-sign leading
        coefficients is Hurwitz (Bhattacharyya, Chapellat & Keel 1995, the vertex lemma)."""
        if "special" not in self._exact:
            dc_special, nc_special = is_special_multiplier(self.Dc), is_special_multiplier(self.Nc)
            self._exact["special"] = tuple(dc_special if na == nb else nc_special for na, nb, _, _ in LOOP_SEGMENTS)
        return self._exact["special"]

    def unstable_segment(self, k: Fraction = Fraction(1)):
        """The index of a GKT segment of ``Dc Dp + k Nc Np`` that is not Hurwitz, or None.

        Exact; a segment whose ends decide it (:meth:`special_segments`) is decided by its ends."""
        seen = set()
        special = self.special_segments()
        ends: dict = {}

        def hurwitz(p):
            key = tuple(p)
            if key not in ends:
                ends[key] = hurwitz_exact(p)
            return ends[key]

        for idx, p0, p1 in self.exact_segments(k):
            key = (tuple(p0), tuple(p1))
            if key in seen or (tuple(p1), tuple(p0)) in seen:
                continue
            seen.add(key)
            m = max(i for i, (a, b) in enumerate(zip(p0, p1)) if a != 0 or b != 0)
            if special[idx] and len(p0) == len(p1) and p0[m] != 0 and p1[m] != 0 and (p0[m] > 0) == (p1[m] > 0):
                stable = hurwitz(p0) and hurwitz(p1)
            else:
                stable = segment_is_stable_exact(p0, p1)
            if not stable:
                return idx
        return None

    def unstable_segment_fast(self, k: float):
        """As :meth:`unstable_segment` (float Routh and Bialas tests where they are confident, the
        exact test elsewhere); used by the bisection of :func:`gain_margins`."""
        e = self.exact_parts()
        if "Af" not in e:
            n = self.degree + 1
            e["Af"] = np.array([pad_to(np.array([float(v) for v in a]), n) for a in e["A"]])
            e["Bf"] = np.array([pad_to(np.array([float(v) for v in b]), n) for b in e["B"]])
        s = np.array(LOOP_SEGMENTS)
        P0 = e["Bf"][s[:, 2]] + k * e["Af"][s[:, 0]]
        P1 = e["Bf"][s[:, 3]] + k * e["Af"][s[:, 1]]
        lead = np.sign(P0[:, -1])
        if np.any(lead == 0) or np.any(np.sign(P1[:, -1]) != lead):
            return self.unstable_segment(to_fraction(k))
        P0, P1 = P0 * lead[:, None], P1 * lead[:, None]
        kk = to_fraction(k)
        segs = self.exact_segments(kk)
        faithful = np.ones(2 * len(segs), dtype=bool)  # rows that overflowed to inf go exact anyway
        verdict = point_verdicts([p0 for _, p0, _ in segs] + [p1 for _, _, p1 in segs],
                                 floats=(np.concatenate([P0, P1]), faithful))
        ends = verdict[:32] & verdict[32:]
        if not ends.all():
            return int(np.flatnonzero(~ends)[0])
        stable = segment_verdicts([(p0, p1) for _, p0, p1 in segs], floats=(P0, P1, faithful[:32]))
        return None if stable.all() else int(np.flatnonzero(~stable)[0])

    def members(self):
        return kharitonov_corners(self.np_lo, self.np_hi), kharitonov_corners(self.dp_lo, self.dp_hi)

    def w0(self) -> float:
        mid = pad_to(np.convolve(self.Dc, (self.dp_lo + self.dp_hi) / 2), self.degree + 1) + pad_to(
            np.convolve(self.Nc, (self.np_lo + self.np_hi) / 2), self.degree + 1
        )
        return scale_of(mid)

    def band(self, kind: str, w0: float, high: bool) -> LoopBand:
        dNp, dDp = len(self.np_lo) - 1, len(self.dp_lo) - 1
        Nc = band_coefficients(self.Nc, w0, high, self.degree - dNp)
        Dc = band_coefficients(self.Dc, w0, high, self.degree - dDp)
        NpK, Np_members, Npabs, dNpK = band_interval(self.np_lo, self.np_hi, w0, high)
        DpK, Dp_members, Dpabs, dDpK = band_interval(self.dp_lo, self.dp_hi, w0, high)
        A, B = abs_convolve(Nc, Npabs), abs_convolve(Dc, Dpabs)
        return LoopBand(w0, high, kind, Nc, Dc, NpK, DpK, Np_members, Dp_members, dNpK, dDpK, A, B)


def loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper) -> LoopFamily:
    Nc = fixed_vector("Nc", Nc)
    Dc = fixed_vector("Dc", Dc)
    nlo, nhi = checked_interval("np_lower", np_lower, "np_upper", np_upper)
    dlo, dhi = checked_interval("dp_lower", dp_lower, "dp_upper", dp_upper)
    da, db = len(Dc) - 1 + len(dlo) - 1, len(Nc) - 1 + len(nlo) - 1
    N = max(da, db)
    terms = []
    if da == N:
        terms.append((Dc[-1] * dlo[-1], Dc[-1] * dhi[-1]))
    if db == N:
        terms.append((Nc[-1] * nlo[-1], Nc[-1] * nhi[-1]))
    signs = lead_signs(terms)
    if len(signs) != 1 or 0 in signs:
        raise SpecError(
            "dp_lower",
            f"the leading coefficient of the closed loop Dc Dp + Nc Np (s^{N}) vanishes or changes sign over the "
            "family; the degree must be fixed",
        )
    return LoopFamily(Nc, Dc, nlo, nhi, dlo, dhi, N)


def unstable_member(fam: LoopFamily, idx: int) -> dict:
    NK, DK = fam.members()
    na, nb, da, db = LOOP_SEGMENTS[idx]
    m = loop_member(NK, DK, idx, 0.0)
    m.pop("l")
    m["np"] = [[float(v) for v in NK[na]], [float(v) for v in NK[nb]]]
    m["dp"] = [[float(v) for v in DK[da]], [float(v) for v in DK[db]]]
    m["segment"] += " (not Hurwitz somewhere on this GKT segment)"
    return m


def loop_peak(fam: LoopFamily, kind: str, rtol: float, unstable) -> LoopPeak:
    name = "sensitivity" if kind == "S" else "complementary"
    if unstable is not None:
        return LoopPeak(name, math.inf, None, math.inf, unstable_member(fam, unstable), False, 0)
    w0 = fam.w0()
    bands = [fam.band(kind, w0, high) for high in (False, True)]
    value, frequency, member, upper, evaluations = peak_over_bands(bands, rtol)
    return LoopPeak(name, value, frequency, upper, member, True, evaluations)


LOOP_ARRAYS_DOC = """
    Parameters
    ----------
    Nc, Dc : sequence of float
        The controller ``C = Nc/Dc``, lowest power first.
    np_lower, np_upper, dp_lower, dp_upper : sequence of float
        Coefficient bounds of the plant numerator ``Np`` and denominator ``Dp``, lowest power first;
        their leading intervals must not contain 0.
"""

#: The parameters of the functions that take the loop as a model or as its six arrays.
LOOP_PARAMETERS_DOC = """
    Parameters
    ----------
    Nc : IntervalPlantLoop or sequence of float
        The loop as one model, a fixed controller around an interval plant (then nothing else is
        passed), or the controller numerator: ``C = Nc/Dc``, lowest power first.
    Dc : sequence of float
        The controller denominator (array form only).
    np_lower, np_upper, dp_lower, dp_upper : sequence of float
        Array form only: coefficient bounds of the plant numerator ``Np`` and denominator ``Dp``,
        lowest power first; their leading intervals must not contain 0.
"""


def loop_arrays(loop) -> tuple:
    """``(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)`` of an :class:`IntervalPlantLoop`, as the
    worst-case engine takes them."""
    return (list(loop.controller_num), list(loop.controller_den), list(loop.num_lower), list(loop.num_upper),
            list(loop.den_lower), list(loop.den_upper))


def loop_inputs(what: str, Nc, rest: tuple) -> tuple:
    """The six arrays of a loop given as one model (``Nc`` a model, ``rest`` all ``None``) or as the arrays.

    The first argument decides: a list, tuple or array is the array form and needs all six; anything
    else is a model, which must be a fixed controller around an interval plant."""
    if not isinstance(Nc, (list, tuple, np.ndarray)):
        if any(r is not None for r in rest):
            raise SpecTypeError("Nc", f"{what}: pass a model alone or the six coefficient arrays, got "
                                f"{type(Nc).__name__} followed by arrays")
        model = design_or_family("model", Nc)
        if not is_kind(model, "interval_plant"):
            raise SpecTypeError("model", f"{what} is computed for a fixed controller around an interval plant "
                                f"(IntervalPlantLoop); got {type(model).__name__} (worst_case gives a UDE design's "
                                f"disturbance peak)")
        return loop_arrays(model)
    missing = [name for name, r in zip(LOOP_ARRAY_NAMES[1:], rest) if r is None]
    if missing:
        raise SpecError(missing[0], f"missing: {what} takes one IntervalPlantLoop or the six arrays "
                        f"({', '.join(LOOP_ARRAY_NAMES)})")
    return (Nc, *rest)


#: The array form's parameter names, in order.
LOOP_ARRAY_NAMES = ("Nc", "Dc", "np_lower", "np_upper", "dp_lower", "dp_upper")


def sensitivity_peak(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None, *,
                        rtol: float = DEFAULT_RTOL) -> LoopPeak:
    """The largest ``|S(jw)| = |1/(1 + C G)|`` over the interval plant and all ``w >= 0``.

    Exact at every frequency (the 32 segment plants, closed form along each) and certified over
    frequencies (branch and bound; module docstring).  Infinite when the closed loop
    ``Dc Dp + Nc Np`` is not robustly Hurwitz (decided exactly on its 32 GKT segments).
    {params}
    rtol : float
        Relative gap at which the certified search stops.

    Returns
    -------
    LoopPeak

    Raises
    ------
    SpecError
        Invalid coefficients, crossed bounds, or a closed-loop degree that is not fixed.

    Examples
    --------
    A proportional controller ``C = 1`` around ``G = 1/(s + a)``, ``a`` in ``[1, 2]``:
    ``S = (s + a)/(s + a + 1)``, largest (1) as ``w -> inf``:

    >>> res = sensitivity_peak([1], [1], [1], [1], [1, 1], [2, 1])
    >>> round(res.peak, 9), res.frequency
    (1.0, inf)

    The same loop as one model:

    >>> import kharitonov_ude as ku
    >>> sensitivity_peak(ku.IntervalPlantLoop([1], [1], [1], [1], [1, 1], [2, 1])) == res
    True
    """
    arrays = loop_inputs("the sensitivity peak", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper))
    rtol = checked_rtol(rtol)
    fam = loop_family(*arrays)
    return loop_peak(fam, "S", rtol, fam.unstable_segment())


def complementary_peak(Nc, Dc=None, np_lower=None, np_upper=None, dp_lower=None, dp_upper=None, *,
                          rtol: float = DEFAULT_RTOL) -> LoopPeak:
    """The largest ``|T(jw)| = |C G/(1 + C G)|`` over the interval plant and all ``w >= 0``.

    As :func:`sensitivity_peak` (the same 32 segment plants bound the value set of ``1/G``).
    {params}
    rtol : float
        Relative gap at which the certified search stops.

    Returns
    -------
    LoopPeak

    Examples
    --------
    ``C = 1``, ``G = 1/(s + a)``, ``a`` in ``[1, 2]``: ``T = 1/(s + a + 1)``, largest (1/2) at
    ``w = 0`` for ``a = 1``:

    >>> res = complementary_peak([1], [1], [1], [1], [1, 1], [2, 1])
    >>> round(res.peak, 12), res.frequency, res.member["dp"]
    (0.5, 0.0, [1.0, 1.0])
    >>> import kharitonov_ude as ku
    >>> complementary_peak(ku.IntervalPlantLoop([1], [1], [1], [1], [1, 1], [2, 1])) == res   # one model
    True
    """
    arrays = loop_inputs("the complementary peak", Nc, (Dc, np_lower, np_upper, dp_lower, dp_upper))
    rtol = checked_rtol(rtol)
    fam = loop_family(*arrays)
    return loop_peak(fam, "T", rtol, fam.unstable_segment())


sensitivity_peak.__doc__ = sensitivity_peak.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)
complementary_peak.__doc__ = complementary_peak.__doc__.replace("{params}", LOOP_PARAMETERS_DOC)
