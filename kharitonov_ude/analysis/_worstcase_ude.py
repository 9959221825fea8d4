"""Worst case in frequency of UDE loops: the disturbance peak and envelope.

See :mod:`kharitonov_ude.analysis._worstcase` for the method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import real_number, real_vector
from ..stability._segments import segment_is_stable_exact
from ._worstcase_numeric import (
    DEFAULT_RTOL,
    K_NAMES,
    UDE_EDGES,
    abs_convolve,
    at_j,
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
from ._worstcase_results import DisturbancePeak, json_number
from ._worstcase_search import UDEBand, peak_over_bands


# ----------------------------------------------------------------------------
# UDE loops
# ----------------------------------------------------------------------------


@dataclass
class _UDEFamily:
    F0: np.ndarray
    F2: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    r1: float
    r2: float
    degree: int

    @property
    def t(self):
        return np.array([1.0 / self.r2, 1.0 / self.r1])

    def exact_segments(self):
        """The 12 GKT segments of ``t F0 + F2 p`` (``t = 1/r``), exactly: ``(name, p0, p1)``."""
        F0 = [to_fraction(v) for v in self.F0]
        F2 = [to_fraction(v) for v in self.F2]
        K = [[to_fraction(v) for v in row] for row in kharitonov_corners(self.lo, self.hi)]
        t = [1 / to_fraction(self.r2), 1 / to_fraction(self.r1)]
        out = []
        for ta, ka, tb, kb in UDE_EDGES:
            if ta == tb and ka == kb:
                continue
            if ka == kb and t[0] == t[1]:
                continue
            p0 = fraction_add(fraction_scale(t[ta], F0), fraction_multiply(F2, K[ka]))
            p1 = fraction_add(fraction_scale(t[tb], F0), fraction_multiply(F2, K[kb]))
            name = f"p = {K_NAMES[ka]}, r on [r1, r2]" if ka == kb else f"p on ({K_NAMES[ka]}, {K_NAMES[kb]}), r = r{2 - ta}"
            out.append((name, 1 / t[ta], K[ka], 1 / t[tb], K[kb], p0, p1))
        return out

    def bands(self):
        w0 = scale_of(pad_to(self.t[0] * self.F0, self.degree + 1) + pad_to(np.convolve(self.F2, (self.lo + self.hi) / 2), self.degree + 1))
        dP = len(self.lo) - 1
        out = []
        for high in (False, True):
            F0 = band_coefficients(self.F0, w0, high, self.degree)
            F2 = band_coefficients(self.F2, w0, high, self.degree - dP)
            M = band_coefficients(self.F2, w0, high, self.degree)
            K, members, Pabs, dK = band_interval(self.lo, self.hi, w0, high)
            n = max(len(F0), len(F2) + len(Pabs) - 1)
            Dabs = pad_to(self.t[1] * np.abs(F0), n) + pad_to(abs_convolve(F2, Pabs), n)
            out.append(UDEBand(w0, high, F0, F2, M, K, members, dK, self.t, np.abs(M), Dabs, (self.r2, self.r1)))
        return out


def _ude_family(F0, F2, p_lower, p_upper, r1, r2) -> _UDEFamily:
    F0 = fixed_vector("F0", F0)
    F2 = fixed_vector("F2", F2)
    lo, hi = checked_interval("p_lower", p_lower, "p_upper", p_upper)
    r1 = real_number("r1", r1)
    r2 = r1 if r2 is None else real_number("r2", r2)
    if r1 <= 0:
        raise SpecError("r1", f"expected r1 > 0 (r = b0/b), got {r1!r}")
    if r2 < r1:
        raise SpecError("r2", f"expected r2 >= r1 = {r1!r}, got {r2!r}")
    dP = len(lo) - 1
    N = max(len(F0) - 1, len(F2) - 1 + dP)
    terms = []
    if len(F0) - 1 == N:
        terms.append((F0[N] / r1, F0[N] / r2))
    if len(F2) - 1 + dP == N:
        terms.append((F2[-1] * lo[-1], F2[-1] * hi[-1]))
    if len(lead_signs(terms)) != 1 or 0 in lead_signs(terms):
        raise SpecError(
            "p_lower", f"the leading coefficient of Pc (s^{N}) vanishes or changes sign over the family; the degree must be fixed"
        )
    return _UDEFamily(F0, F2, lo, hi, r1, r2, N)


def disturbance_peak(F0, F2, p_lower, p_upper, r1=1.0, r2=None, *, rtol: float = DEFAULT_RTOL) -> DisturbancePeak:
    """The largest ``|Y/D(jw)|`` over a UDE family and all ``w >= 0``, with where and for which member.

    ``Pc = F0 + r F2 P``, ``Y/D = r F2 / Pc``, ``P`` in the interval polynomial
    ``[p_lower, p_upper]``, ``r`` in ``[r1, r2]``.  Exact at every frequency (a point-to-polygon
    distance) and certified over frequencies by branch and bound (module docstring).

    Parameters
    ----------
    F0, F2 : sequence of float
        Fixed polynomials, lowest power first: ``F0 = Df (Pm + Pk) - (Df - Nf) Pa``, ``F2 = Df - Nf``.
    p_lower, p_upper : sequence of float
        Coefficient bounds of ``P``, lowest power first; the leading interval must not contain 0.
    r1, r2 : float
        ``r = b0/b`` in ``[r1, r2]``, ``0 < r1 <= r2`` (``r2`` defaults to ``r1``).
    rtol : float
        Relative gap at which the certified search stops.

    Returns
    -------
    DisturbancePeak

    Raises
    ------
    SpecError
        A coefficient is not a finite number, bounds are crossed, ``r1 <= 0`` or ``r2 < r1``, or
        the degree of ``Pc`` is not fixed over the family.

    Examples
    --------
    ``P = s + p0``, ``p0`` in ``[1, 2]``, ``F0 = 1``, ``F2 = 1``: ``Y/D = 1/(s + 1 + p0)``, largest at
    ``w = 0`` for ``p0 = 1``:

    >>> res = disturbance_peak([1], [1], [1, 1], [2, 1])
    >>> round(res.peak, 12), res.frequency, res.member["p"]
    (0.5, 0.0, [1.0, 1.0])
    """
    rtol = checked_rtol(rtol)
    fam = _ude_family(F0, F2, p_lower, p_upper, r1, r2)
    for name, ra, pa, rb, pb, p0, p1 in fam.exact_segments():
        if not segment_is_stable_exact(p0, p1):
            member = {"r": [float(ra), float(rb)], "p": [[float(v) for v in pa], [float(v) for v in pb]], "segment": name}
            return DisturbancePeak(math.inf, None, math.inf, member, False, 0)
    value, frequency, member, upper, evaluations = peak_over_bands(fam.bands(), rtol)
    return DisturbancePeak(value, frequency, upper, member, True, evaluations)


@dataclass(frozen=True)
class DisturbanceEnvelope:
    """Per-frequency band of ``|Y/D(jw)|`` over a UDE family (exact at each frequency).

    Attributes
    ----------
    w : tuple of float
    upper, lower : tuple of float
        ``max`` and ``min`` of ``|Y/D(jw)|`` over the family (``inf`` where the value set of ``Pc``
        contains 0).
    """

    w: tuple
    upper: tuple
    lower: tuple

    def to_dict(self) -> dict:
        return {"w": list(self.w), "upper": [json_number(v) for v in self.upper], "lower": list(self.lower)}


def disturbance_envelope(F0, F2, p_lower, p_upper, w, r1=1.0, r2=None) -> DisturbanceEnvelope:
    """``max`` and ``min`` of ``|Y/D(jw)|`` over a UDE family at the given frequencies.

    The maximum is ``|F2| / dist(0, polygon)`` (see the module docstring); the minimum is
    ``|F2| / max |t F0 + F2 p|``, the largest modulus being at one of the 8 polygon corners.  No
    stability check: a value set containing 0 gives ``inf``.

    Examples
    --------
    >>> env = disturbance_envelope([1], [1], [1, 1], [2, 1], [0.0])
    >>> env.upper, env.lower
    ((0.5,), (0.3333333333333333,))
    """
    fam = _ude_family(F0, F2, p_lower, p_upper, r1, r2)
    w = np.asarray(real_vector("w", w), dtype=float)
    if np.any(w < 0):
        raise SpecError("w", "expected frequencies >= 0")
    band = fam.bands()[0]
    x = w / band.w0
    upper = band.evaluate(x)[0]
    F0v = at_j(band.F0, x)[:, 0]
    F2v = at_j(band.F2, x)[:, 0]
    Kv = at_j(band.K, x)
    corners = np.abs(band.t[None, :, None] * F0v[:, None, None] + F2v[:, None, None] * Kv[:, None, :]).reshape(len(x), -1)
    Mv = np.abs(at_j(band.M, x)[:, 0])
    lower = Mv / corners.max(axis=1)
    return DisturbanceEnvelope(tuple(w.tolist()), tuple(upper.tolist()), tuple(lower.tolist()))
