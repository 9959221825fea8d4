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

**Gain margins.**  See :func:`gain_margins`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._errors import SpecError, SpecTypeError
from .._validate import real_number, real_vector
from ..stability._oneparam import ParameterRange, common_parameter_range
from ..stability._routh import hurwitz_exact, hurwitz_float_verdicts, max_real_part
from ..stability._segments import bialas_float, segment_is_stable_exact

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

#: Relative gap between a reported peak and its certified upper bound at which the search stops.
DEFAULT_RTOL = 1e-3

#: Kharitonov patterns by power mod 4 (K1 = lluu, K2 = uull, K3 = luul, K4 = ullu).
_PATTERNS = ("lluu", "uull", "luul", "ullu")
#: Kharitonov segments: the pairs sharing the even part (K1,K3), (K2,K4) or the odd part (K1,K4), (K2,K3).
_EDGES = ((0, 2), (0, 3), (1, 2), (1, 3))
_K = ("K1", "K2", "K3", "K4")

#: UDE polygon edges (t_start, K_start, t_end, K_end): a t end with a rectangle edge, or the t segment at a corner.
_UDE_EDGES = tuple((ti, a, ti, b) for ti in (0, 1) for a, b in _EDGES) + tuple((0, k, 1, k) for k in range(4))
#: Segment plants (np_start, np_end, dp_start, dp_end): an Np corner over a Dp edge, an Np edge over a Dp corner.
_LOOP_SEGMENTS = tuple((i, i, a, b) for i in range(4) for a, b in _EDGES) + tuple(
    (a, b, j, j) for a, b in _EDGES for j in range(4)
)

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_MAX_EVALUATIONS = 400_000  # frequencies evaluated per band before the search gives up (certificate then wider)


# ----------------------------------------------------------------------------
# input
# ----------------------------------------------------------------------------


def _fixed(field_name: str, values) -> np.ndarray:
    c = np.asarray(real_vector(field_name, values), dtype=float)
    if c.size == 0:
        raise SpecError(field_name, "expected at least one coefficient (lowest power first), got an empty list")
    nz = np.flatnonzero(c)
    if nz.size == 0:
        raise SpecError(field_name, "the zero polynomial; expected a nonzero polynomial")
    return c[: nz[-1] + 1]


def _interval(lo_name: str, lo, hi_name: str, hi) -> tuple[np.ndarray, np.ndarray]:
    lo_t = real_vector(lo_name, lo)
    if not lo_t:
        raise SpecError(lo_name, "expected at least one coefficient (lowest power first), got an empty list")
    hi_t = real_vector(hi_name, hi, len(lo_t), f"the length of {lo_name}")
    for i, (a, b) in enumerate(zip(lo_t, hi_t)):
        if a > b:
            raise SpecError(f"{lo_name}[{i}]", f"lower bound {a!r} exceeds upper bound {b!r}")
    d = len(lo_t) - 1
    if lo_t[d] <= 0 <= hi_t[d]:
        raise SpecError(
            f"{lo_name}[{d}]", f"leading interval [{lo_t[d]!r}, {hi_t[d]!r}] contains 0; the degree must be fixed"
        )
    return np.asarray(lo_t, dtype=float), np.asarray(hi_t, dtype=float)


def _choices(d: int) -> np.ndarray:
    """``(4, d + 1)`` booleans: True where Kharitonov polynomial k takes the upper bound at s^i."""
    return np.array([[p[i % 4] == "u" for i in range(d + 1)] for p in _PATTERNS])


def _kharitonov(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.where(_choices(len(lo) - 1), hi[None, :], lo[None, :])


def _fr(x) -> Fraction:
    return Fraction(float(x))


def _fmul(a: list, b: list) -> list:
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if x:
            for j, y in enumerate(b):
                out[i + j] += x * y
    return out


def _fadd(a: list, b: list) -> list:
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else 0) + (b[i] if i < len(b) else 0) for i in range(n)]


def _fscale(q: Fraction, a: list) -> list:
    return [q * x for x in a]


def _lead_signs(terms) -> set:
    """Signs of the leading coefficient at the corners of the parameters it is affine in."""
    return {int(math.copysign(1, t)) if t != 0 else 0 for t in (float(sum(v)) for v in itertools.product(*terms))}


def _rtol(value) -> float:
    rtol = real_number("rtol", value)
    if not 1e-12 <= rtol <= 0.5:
        raise SpecError("rtol", f"expected a relative tolerance in [1e-12, 0.5], got {rtol!r}")
    return rtol


def _at_j(C: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Values at ``s = j x`` of the rows of ``C`` (lowest power first): shape ``(len(x), rows)``."""
    C = np.atleast_2d(C)
    s = 1j * np.asarray(x, dtype=float)[:, None]
    out = np.zeros((s.shape[0], C.shape[0]), dtype=complex)
    for k in range(C.shape[1] - 1, -1, -1):
        out = out * s + C[:, k][None, :]
    return out


def _abs_conv(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.convolve(np.abs(a), np.abs(b))


def _pad(a: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([a, np.zeros(max(0, n - len(a)))])


def _second_deriv_bound(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``sum_k k (k-1) A_k b^(k-2)``: a bound on ``|d^2/dx^2 X(jx)|`` for ``0 <= x <= b`` when ``|X_k| <= A_k``."""
    out = np.zeros_like(b)
    for k in range(len(A) - 1, 1, -1):
        out = out * b + k * (k - 1) * A[k]
    return out


def _derivative(c: np.ndarray) -> np.ndarray:
    return c[1:] * np.arange(1, len(c)) if len(c) > 1 else np.zeros(1)


def _max_modulus(K: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The largest ``|p(jx)|`` over an interval polynomial given by its Kharitonov rows (a corner)."""
    return np.abs(_at_j(K, x)).max(axis=1)


def _band_coeffs(c: np.ndarray, w0: float, high: bool, target: int) -> np.ndarray:
    """Coefficients of ``X(w0 s)`` (low band) or of ``s^target X(w0 / s)`` (high band)."""
    scaled = c * w0 ** np.arange(len(c))
    if not high:
        return scaled
    out = np.zeros(target + 1)
    for k in range(target + 1):
        if 0 <= target - k < len(c):
            out[k] = scaled[target - k]
    return out


def _band_interval(lo, hi, w0: float, high: bool):
    d = len(lo) - 1
    blo, bhi = _band_coeffs(lo, w0, high, d), _band_coeffs(hi, w0, high, d)
    # The corner polynomials of the band's Kharitonov rows, in original coordinates (exact choices).
    ch = _choices(d)
    if high:
        ch = ch[:, ::-1]
    members = np.where(ch, hi[None, :], lo[None, :])
    dK = _kharitonov(_derivative(blo), _derivative(bhi))
    return _kharitonov(blo, bhi), members, np.maximum(np.abs(blo), np.abs(bhi)), dK


def _scale_of(coeffs: np.ndarray) -> float:
    """A power of two near the geometric mean of the root moduli (``|c0 / cn|^(1/n)``)."""
    nz = np.flatnonzero(coeffs)
    lo, hi = nz[0], nz[-1]
    if hi == lo:
        return 1.0
    g = (abs(coeffs[lo]) / abs(coeffs[hi])) ** (1.0 / (hi - lo))
    return float(2.0 ** round(math.log2(g))) if g > 0 and math.isfinite(g) else 1.0


def _scale(*zs: np.ndarray) -> np.ndarray:
    """A per-element positive scale of complex arrays (the largest |real| or |imag| part), so that
    squares of the scaled values neither overflow nor underflow."""
    m = np.zeros(np.broadcast(*zs).shape)
    for z in zs:
        m = np.maximum(m, np.maximum(np.abs(z.real), np.abs(z.imag)))
    return np.where(m > 0, m, 1.0)


def _seg_dist(P: np.ndarray, Q: np.ndarray):
    """Distance from 0 to the segments ``[P, Q]`` (elementwise) and the parameter of the nearest point."""
    k = _scale(P, Q)
    P, Q = P / k, Q / k
    D = Q - P
    den = _sq(D)
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.where(den > 0, np.clip(-_dot(P, D) / np.where(den > 0, den, 1), 0, 1), 0.0)
    return k * np.abs(P + lam * D), lam


def _sq(z: np.ndarray) -> np.ndarray:
    return z.real * z.real + z.imag * z.imag


def _dot(z: np.ndarray, y: np.ndarray) -> np.ndarray:
    return z.real * y.real + z.imag * y.imag


def _seg_dist_min(P: np.ndarray, D: np.ndarray) -> np.ndarray:
    """``min`` over the last axis of the distance from 0 to the segments ``P + l D``, ``l`` in [0, 1]."""
    k = _scale(P, D)
    P, D = P / k, D / k
    den = _sq(D)
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.clip(-_dot(P, D) / den, 0, 1)
    lam = np.where(den > 0, lam, 0.0)
    return (k * np.sqrt(_sq(P + lam * D))).min(axis=-1)


def _ratio_max(c, e, a, b):
    """Maximum over ``l`` in [0, 1] of ``|c + l e|^2 / |a + l b|^2`` (elementwise) and the maximiser.

    The derivative's numerator is a quadratic in ``l`` (the cubic terms cancel), so the maximum is
    at 0, 1 or one of its roots.  The candidates are compared on the expanded quadratics; the
    value at the chosen ``l`` is recomputed directly (no cancellation) by the caller.
    """
    k = _scale(c, e, a, b)  # the ratio does not change; the products below stay in range
    c, e, a, b = c / k, e / k, a / k, b / k
    p0, p1, p2 = _sq(c), 2 * _dot(c, e), _sq(e)
    q0, q1, q2 = _sq(a), 2 * _dot(a, b), _sq(b)
    A2 = p2 * q1 - p1 * q2
    A1 = 2 * (p2 * q0 - p0 * q2)
    A0 = p1 * q0 - p0 * q1
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        disc = A1 * A1 - 4 * A2 * A0
        sq = np.sqrt(np.maximum(disc, 0))
        qq = -0.5 * (A1 + np.copysign(sq, A1))
        r1 = np.where(A2 != 0, qq / A2, -A0 / A1)
        r2 = A0 / qq
        real = disc >= 0
        best_f = p0 / q0
        best_l = np.zeros(c.shape)
        for lam in (np.ones(c.shape), np.where(real & (r1 > 0) & (r1 < 1), r1, 0.0),
                    np.where(real & (r2 > 0) & (r2 < 1), r2, 0.0)):
            f = (p0 + lam * (p1 + lam * p2)) / (q0 + lam * (q1 + lam * q2))
            better = f > best_f
            best_f = np.where(better, f, best_f)
            best_l = np.where(better, lam, best_l)
    return best_f, best_l


# ----------------------------------------------------------------------------
# bands: the two halves of the frequency axis, each a compact x in [0, 1]
# ----------------------------------------------------------------------------


@dataclass
class _UDEBand:
    """``N/D = M / (t F0 + F2 p)`` in the band variable (``w = w0 x`` or ``w = w0 / x``)."""

    w0: float
    high: bool
    F0: np.ndarray
    F2: np.ndarray
    M: np.ndarray
    K: np.ndarray  # (4, d+1) Kharitonov rows of the band's interval polynomial
    K_members: np.ndarray  # the same polynomials in original coordinates
    dK: np.ndarray  # Kharitonov rows of the derivative p' (an interval polynomial too)
    t: np.ndarray  # (t1, t2)
    Nabs: np.ndarray  # bounds on the magnitudes of the coefficients of N and D over the family
    Dabs: np.ndarray

    def frequency(self, x):
        x = np.asarray(x, dtype=float)
        if not self.high:
            return self.w0 * x
        with np.errstate(divide="ignore"):
            return np.where(x > 0, self.w0 / np.where(x > 0, x, 1), np.inf)

    def evaluate(self, x):
        x = np.asarray(x, dtype=float)
        F0v = _at_j(self.F0, x)[:, 0]
        F2v = _at_j(self.F2, x)[:, 0]
        Mv = np.abs(_at_j(self.M, x)[:, 0])
        Kv = _at_j(self.K, x)
        e = np.array(_UDE_EDGES)
        P = self.t[e[:, 0]][None, :] * F0v[:, None] + F2v[:, None] * Kv[:, e[:, 1]]
        Q = self.t[e[:, 2]][None, :] * F0v[:, None] + F2v[:, None] * Kv[:, e[:, 3]]
        d, lam = _seg_dist(P, Q)
        i = np.argmin(d, axis=1)
        r = np.arange(len(x))
        dmin = d[r, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(dmin > 0, Mv / np.where(dmin > 0, dmin, 1), np.inf)
        return g, dmin, (i, lam[r, i])

    def slope(self, c, h, g, dmin):
        """``sup |H_m'|`` on ``[c - h, c + h]`` (:func:`_slope`): first derivatives bounded at ``c``
        by the triangle inequality over rectangle corners, plus ``h`` times a coefficient bound of
        the second derivative."""
        end = c + h
        N1 = np.abs(_at_j(_derivative(self.M), c)[:, 0]) + h * _second_deriv_bound(self.Nabs, end)
        D1 = (
            self.t[1] * np.abs(_at_j(_derivative(self.F0), c)[:, 0])
            + np.abs(_at_j(_derivative(self.F2), c)[:, 0]) * _max_modulus(self.K, c)
            + np.abs(_at_j(self.F2, c)[:, 0]) * _max_modulus(self.dK, c)
        ) + h * _second_deriv_bound(self.Dabs, end)
        return _slope(N1, g, D1, dmin, h)

    def member(self, info, k: int) -> dict:
        i, lam = int(info[0][k]), float(info[1][k])
        ta, ka, tb, kb = _UDE_EDGES[i]
        t = (1 - lam) * self.t[ta] + lam * self.t[tb]
        p = (1 - lam) * self.K_members[ka] + lam * self.K_members[kb]
        if ka == kb:
            where = f"p = {_K[ka]}, r on [r1, r2]"
        else:
            where = f"p on ({_K[ka]}, {_K[kb]}), r = r{2 - ta}"
        return {"r": float(1.0 / t), "p": [float(v) for v in p], "segment": where, "l": lam}


@dataclass
class _LoopBand:
    """``S = Dc Dp / delta`` or ``T = Nc Np / delta``, ``delta = Dc Dp + Nc Np``, in the band variable."""

    w0: float
    high: bool
    kind: str  # "S" or "T"
    Nc: np.ndarray
    Dc: np.ndarray
    NpK: np.ndarray
    DpK: np.ndarray
    Np_members: np.ndarray
    Dp_members: np.ndarray
    dNpK: np.ndarray
    dDpK: np.ndarray
    Aabs: np.ndarray  # bounds on the magnitudes of the coefficients of Nc Np and Dc Dp
    Babs: np.ndarray

    frequency = _UDEBand.frequency

    def _segments(self, x):
        Ncv = _at_j(self.Nc, x)[:, :1]
        Dcv = _at_j(self.Dc, x)[:, :1]
        Nv = _at_j(self.NpK, x)
        Dv = _at_j(self.DpK, x)
        s = np.array(_LOOP_SEGMENTS)
        n0, dn = Nv[:, s[:, 0]], Nv[:, s[:, 1]] - Nv[:, s[:, 0]]
        d0, dd = Dv[:, s[:, 2]], Dv[:, s[:, 3]] - Dv[:, s[:, 2]]
        return Ncv, Dcv, Nv, Dv, Ncv * n0, Ncv * dn, Dcv * d0, Dcv * dd

    def evaluate(self, x):
        x = np.asarray(x, dtype=float)
        *_, u0, u1, v0, v1 = self._segments(x)
        a, b = u0 + v0, u1 + v1  # delta along each segment plant
        c, e = (v0, v1) if self.kind == "S" else (u0, u1)
        f, lam = _ratio_max(c, e, a, b)
        f = np.where(np.isnan(f), np.inf, f)
        i = np.argmax(f, axis=1)
        r = np.arange(len(x))
        li = lam[r, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            den = np.abs(a[r, i] + li * b[r, i])
            g = np.where(den > 0, np.abs(c[r, i] + li * e[r, i]) / np.where(den > 0, den, 1), np.inf)
        return g, _seg_dist_min(a, b), (i, li)

    def slope(self, c, h, g, dmin):
        """``sup |S'| = sup |T'|`` on ``[c - h, c + h]`` (``S + T = 1``): the smaller of the bounds of
        :func:`_slope` through ``S = B/delta`` and through ``T = A/delta`` (``A = Nc Np``,
        ``B = Dc Dp``); the other quantity's ``max`` at ``c`` is bounded by ``max |A| / min |delta|``.
        Near ``|S| = 1`` (high frequencies) the bound through the small ``T`` is far tighter."""
        end = c + h
        Ncv, Dcv = np.abs(_at_j(self.Nc, c)[:, 0]), np.abs(_at_j(self.Dc, c)[:, 0])
        A1 = np.abs(_at_j(_derivative(self.Nc), c)[:, 0]) * _max_modulus(self.NpK, c) + Ncv * _max_modulus(self.dNpK, c)
        B1 = np.abs(_at_j(_derivative(self.Dc), c)[:, 0]) * _max_modulus(self.DpK, c) + Dcv * _max_modulus(self.dDpK, c)
        A1 = A1 + h * _second_deriv_bound(self.Aabs, end)
        B1 = B1 + h * _second_deriv_bound(self.Babs, end)
        D1 = A1 + B1
        with np.errstate(divide="ignore", invalid="ignore"):
            Amax = Ncv * _max_modulus(self.NpK, c) / dmin
            Bmax = Dcv * _max_modulus(self.DpK, c) / dmin
        gS, gT = (g, np.minimum(g + 1, Amax)) if self.kind == "S" else (np.minimum(g + 1, Bmax), g)
        return np.minimum(_slope(B1, gS, D1, dmin, h), _slope(A1, gT, D1, dmin, h))

    def member(self, info, k: int) -> dict:
        i, lam = int(info[0][k]), float(info[1][k])
        return _loop_member(self.Np_members, self.Dp_members, i, lam)


def _loop_member(Np_members, Dp_members, i: int, lam: float) -> dict:
    na, nb, da, db = _LOOP_SEGMENTS[i]
    Np = (1 - lam) * Np_members[na] + lam * Np_members[nb]
    Dp = (1 - lam) * Dp_members[da] + lam * Dp_members[db]
    if na == nb:
        where = f"Np = {_K[na]}, Dp on ({_K[da]}, {_K[db]})"
    else:
        where = f"Np on ({_K[na]}, {_K[nb]}), Dp = {_K[da]}"
    return {"np": [float(v) for v in Np], "dp": [float(v) for v in Dp], "segment": where, "l": lam}


# ----------------------------------------------------------------------------
# the certified search on one band
# ----------------------------------------------------------------------------


@dataclass
class _BandMax:
    value: float
    x: float
    member: dict
    upper: float
    evaluations: int


def _golden_max(f, a: np.ndarray, b: np.ndarray, iters: int = 64):
    """Vectorised golden-section search for a maximum of ``f`` on each ``[a_i, b_i]``."""
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    best_x = np.where(fc >= fd, c, d)
    best_f = np.maximum(fc, fd)
    for _ in range(iters):
        left = fc >= fd
        a, b = np.where(left, a, c), np.where(left, d, b)
        p = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
        fp = f(p)
        c, fc, d, fd = (
            np.where(left, p, d),
            np.where(left, fp, fd),
            np.where(left, c, p),
            np.where(left, fc, fp),
        )
        better = fp > best_f
        best_x, best_f = np.where(better, p, best_x), np.where(better, fp, best_f)
    return best_x, best_f


def _bound(band, c: np.ndarray, h: np.ndarray, g: np.ndarray, dmin: np.ndarray) -> np.ndarray:
    """An upper bound of ``g`` on each ``[c - h, c + h]``: ``g(c) + h L`` with ``L`` from ``band.slope``
    (``inf`` where the bound on ``|D|`` over the interval does not stay positive)."""
    L = band.slope(c, h, g, dmin)
    with np.errstate(invalid="ignore", over="ignore"):
        ub = (g + h * L) * (1 + 1e-12)
    return np.where(np.isnan(ub), np.inf, ub)


def _slope(num1: np.ndarray, gbar: np.ndarray, D1: np.ndarray, dmin: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``sup |H_m'|`` on an interval of half-width ``h``, for ``H = N/D`` over the family.

    ``num1 >= |N_m'|`` and ``D1 >= |D_m'|`` on the interval, ``gbar >= max |H_m(c)|``.  With
    ``Dlow = dmin(c) - h D1 <= |D_m|``: ``|H_m'| <= |N_m'|/|D_m| + |H_m| |D_m'|/|D_m|``, and
    ``|H_m| <= gbar + h L`` with ``L`` the supremum sought, so ``L <= (num1 + gbar D1)/(Dlow - h D1)``.
    """
    den = dmin - 2 * h * D1
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        L = (num1 + gbar * D1) / den
    return np.where(den > 0, L, np.inf)


_NODES = np.unique(np.concatenate([np.linspace(0, 1, 33), np.geomspace(1e-6, 1, 48)]))


def _maximize(band, rtol: float, floor: float = 0.0) -> _BandMax:
    """Branch and bound on ``x`` in ``[0, 1]`` with the derivative bound of :func:`_bound`.

    ``floor`` is a value already attained elsewhere (on the other band): intervals whose bound is
    below ``floor (1 + rtol)`` are discarded too.
    """
    nodes = _NODES
    g, _, info = band.evaluate(nodes)
    k = int(np.argmax(g))
    best, best_x, best_info = float(g[k]), float(nodes[k]), (info, k)
    a, b = nodes[:-1], nodes[1:]
    evaluations = len(nodes)
    upper = best
    survivors = []  # (c, h, g, ub) of intervals whose bound reached the final best: where to polish
    log = []
    while a.size:
        c, h = (a + b) / 2, (b - a) / 2
        g, dmin, info = band.evaluate(c)
        evaluations += len(c)
        k = int(np.argmax(g))
        if g[k] > best:
            best, best_x, best_info = float(g[k]), float(c[k]), (info, k)
        ub = _bound(band, c, h, g, dmin)
        keep = ub > max(best, floor) * (1 + rtol)
        log.append((c[~keep], h[~keep], g[~keep], ub[~keep]))  # the leaves
        if np.any(~keep):
            upper = max(upper, float(ub[~keep].max()))
        if evaluations > _MAX_EVALUATIONS:
            if np.any(keep):
                upper = max(upper, float(ub[keep].max()))
                log.append((c[keep], h[keep], g[keep], ub[keep]))
            break
        a, b = np.concatenate([a[keep], c[keep]]), np.concatenate([c[keep], b[keep]])
    # Polish: golden-section on the clusters of leaf intervals whose bound reaches the best value
    # (the only places where g can exceed it).
    for c, h, g, ub in log:
        sel = ub >= max(best, floor)
        if np.any(sel):
            survivors.append(np.stack([c[sel] - h[sel], c[sel] + h[sel], g[sel]], axis=1))
    if survivors:
        S = np.concatenate(survivors)
        S = S[np.argsort(S[:, 0])]
        clusters = []
        lo, hi, top = S[0]
        for row in S[1:]:
            if row[0] <= hi:
                hi, top = max(hi, row[1]), max(top, row[2])
            else:
                clusters.append((top, lo, hi))
                lo, hi, top = row
        clusters.append((top, lo, hi))
        clusters.sort(reverse=True)  # the most promising first
        clusters = np.array(clusters[:64])[:, 1:]
        xs, fs = _golden_max(lambda x: band.evaluate(x)[0], np.clip(clusters[:, 0], 0, 1), np.clip(clusters[:, 1], 0, 1))
        evaluations += 66 * len(clusters)
        k = int(np.argmax(fs))
        if fs[k] > best:
            g, _, info = band.evaluate(xs[k : k + 1])
            if g[0] >= best:
                best, best_x, best_info = float(g[0]), float(xs[k]), (info, 0)
    member = band.member(*best_info)
    return _BandMax(best, best_x, member, max(upper, best), evaluations)


def _peak_over_bands(bands, rtol):
    # The best value at the nodes of every band first: a shared floor, so that a peak near the
    # split frequency is certified once, not on both sides.
    floor = max(float(band.evaluate(_NODES)[0].max()) for band in bands)
    results = []
    for band in bands:
        res = _maximize(band, rtol, floor)
        floor = max(floor, res.value)
        results.append((res, band))
    (top, band) = max(results, key=lambda r: r[0].value)
    upper = max(r.upper for r, _ in results)
    frequency = float(band.frequency(np.array([top.x]))[0])
    return top.value, frequency, top.member, upper, sum(r.evaluations for r, _ in results)


# ----------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------


def _num(x):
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
            "disturbance_peak": _num(self.peak),
            "disturbance_frequency": _num(self.frequency),
            "disturbance_upper_bound": _num(self.upper_bound),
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
    >>> s = ku.sensitivity_peak(*ku.analysis._worstcase.loop_arrays(loop))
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
            f"{k}_peak": _num(self.peak),
            f"{k}_frequency": _num(self.frequency),
            f"{k}_upper_bound": _num(self.upper_bound),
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
    >>> round(ku.phase_margin(*ku.analysis._worstcase.loop_arrays(loop)).phase_margin, 1)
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
        The set of ``k > 0`` used (for now the exact set of the 16 vertex polynomials; see
        ``method``), open intervals, ``None`` for infinity.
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
    >>> g = ku.gain_margins(*ku.analysis._worstcase.loop_arrays(loop))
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
            "sensitivity_peak": _num(self.sensitivity.peak),
            "complementary_peak": _num(self.complementary.peak),
            "gain_margin_lower": self.gain.lower,
            "gain_margin_upper": self.gain.upper,
            "phase_margin": self.phase.phase_margin,
            "robustly_stable": self.robustly_stable,
        }
        for part in (self.sensitivity, self.complementary, self.gain, self.phase):
            for key, value in part.to_dict().items():
                out.setdefault(key, value)
        return out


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
        F0 = [_fr(v) for v in self.F0]
        F2 = [_fr(v) for v in self.F2]
        K = [[_fr(v) for v in row] for row in _kharitonov(self.lo, self.hi)]
        t = [1 / _fr(self.r2), 1 / _fr(self.r1)]
        out = []
        for ta, ka, tb, kb in _UDE_EDGES:
            if ta == tb and ka == kb:
                continue
            if ka == kb and t[0] == t[1]:
                continue
            p0 = _fadd(_fscale(t[ta], F0), _fmul(F2, K[ka]))
            p1 = _fadd(_fscale(t[tb], F0), _fmul(F2, K[kb]))
            name = f"p = {_K[ka]}, r on [r1, r2]" if ka == kb else f"p on ({_K[ka]}, {_K[kb]}), r = r{2 - ta}"
            out.append((name, 1 / t[ta], K[ka], 1 / t[tb], K[kb], p0, p1))
        return out

    def bands(self):
        w0 = _scale_of(_pad(self.t[0] * self.F0, self.degree + 1) + _pad(np.convolve(self.F2, (self.lo + self.hi) / 2), self.degree + 1))
        dP = len(self.lo) - 1
        out = []
        for high in (False, True):
            F0 = _band_coeffs(self.F0, w0, high, self.degree)
            F2 = _band_coeffs(self.F2, w0, high, self.degree - dP)
            M = _band_coeffs(self.F2, w0, high, self.degree)
            K, members, Pabs, dK = _band_interval(self.lo, self.hi, w0, high)
            n = max(len(F0), len(F2) + len(Pabs) - 1)
            Dabs = _pad(self.t[1] * np.abs(F0), n) + _pad(_abs_conv(F2, Pabs), n)
            out.append(_UDEBand(w0, high, F0, F2, M, K, members, dK, self.t, np.abs(M), Dabs))
        return out


def _ude_family(F0, F2, p_lower, p_upper, r1, r2) -> _UDEFamily:
    F0 = _fixed("F0", F0)
    F2 = _fixed("F2", F2)
    lo, hi = _interval("p_lower", p_lower, "p_upper", p_upper)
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
    if len(_lead_signs(terms)) != 1 or 0 in _lead_signs(terms):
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
    rtol = _rtol(rtol)
    fam = _ude_family(F0, F2, p_lower, p_upper, r1, r2)
    for name, ra, pa, rb, pb, p0, p1 in fam.exact_segments():
        if not segment_is_stable_exact(p0, p1):
            member = {"r": [float(ra), float(rb)], "p": [[float(v) for v in pa], [float(v) for v in pb]], "segment": name}
            return DisturbancePeak(math.inf, None, math.inf, member, False, 0)
    value, frequency, member, upper, evaluations = _peak_over_bands(fam.bands(), rtol)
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
        return {"w": list(self.w), "upper": [_num(v) for v in self.upper], "lower": list(self.lower)}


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
    F0v = _at_j(band.F0, x)[:, 0]
    F2v = _at_j(band.F2, x)[:, 0]
    Kv = _at_j(band.K, x)
    corners = np.abs(band.t[None, :, None] * F0v[:, None, None] + F2v[:, None, None] * Kv[:, None, :]).reshape(len(x), -1)
    Mv = np.abs(_at_j(band.M, x)[:, 0])
    lower = Mv / corners.max(axis=1)
    return DisturbanceEnvelope(tuple(w.tolist()), tuple(upper.tolist()), tuple(lower.tolist()))


# ----------------------------------------------------------------------------
# fixed controller around an interval plant
# ----------------------------------------------------------------------------


@dataclass
class _LoopFamily:
    Nc: np.ndarray
    Dc: np.ndarray
    np_lo: np.ndarray
    np_hi: np.ndarray
    dp_lo: np.ndarray
    dp_hi: np.ndarray
    degree: int
    _exact: dict = field(default_factory=dict)

    def exact_parts(self):
        if not self._exact:
            self._exact["Nc"] = [_fr(v) for v in self.Nc]
            self._exact["Dc"] = [_fr(v) for v in self.Dc]
            NK = [[_fr(v) for v in row] for row in _kharitonov(self.np_lo, self.np_hi)]
            DK = [[_fr(v) for v in row] for row in _kharitonov(self.dp_lo, self.dp_hi)]
            self._exact["A"] = [_fmul(self._exact["Nc"], n) for n in NK]  # Nc Np_i
            self._exact["B"] = [_fmul(self._exact["Dc"], d) for d in DK]  # Dc Dp_j
        return self._exact

    def exact_segments(self, k: Fraction):
        """The 32 GKT segments of ``Dc Dp + k Nc Np`` (exact): ``(index, p0, p1)``."""
        e = self.exact_parts()
        A, B = e["A"], e["B"]
        out = []
        for idx, (na, nb, da, db) in enumerate(_LOOP_SEGMENTS):
            p0 = _fadd(B[da], _fscale(k, A[na]))
            p1 = _fadd(B[db], _fscale(k, A[nb]))
            out.append((idx, p0, p1))
        return out

    def unstable_segment(self, k: Fraction = Fraction(1)):
        """The index of a GKT segment of ``Dc Dp + k Nc Np`` that is not Hurwitz, or None."""
        seen = set()
        for idx, p0, p1 in self.exact_segments(k):
            key = (tuple(p0), tuple(p1))
            if key in seen or (tuple(p1), tuple(p0)) in seen:
                continue
            seen.add(key)
            if not segment_is_stable_exact(p0, p1):
                return idx
        return None

    def unstable_segment_fast(self, k: float):
        """As :meth:`unstable_segment` (float Routh and Bialas tests where they are confident, the
        exact test elsewhere); used by the bisection of :func:`gain_margins`."""
        e = self.exact_parts()
        if "Af" not in e:
            n = self.degree + 1
            e["Af"] = np.array([_pad(np.array([float(v) for v in a]), n) for a in e["A"]])
            e["Bf"] = np.array([_pad(np.array([float(v) for v in b]), n) for b in e["B"]])
        s = np.array(_LOOP_SEGMENTS)
        P0 = e["Bf"][s[:, 2]] + k * e["Af"][s[:, 0]]
        P1 = e["Bf"][s[:, 3]] + k * e["Af"][s[:, 1]]
        lead = np.sign(P0[:, -1])
        if np.any(lead == 0) or np.any(np.sign(P1[:, -1]) != lead):
            return self.unstable_segment(_fr(k))
        P0, P1 = P0 * lead[:, None], P1 * lead[:, None]
        kk = _fr(k)
        segs = self.exact_segments(kk)
        verdict, sure = hurwitz_float_verdicts(np.concatenate([P0, P1]))
        for i in np.flatnonzero(~sure):
            _, p0, p1 = segs[i % 32]
            verdict[i] = hurwitz_exact(p0 if i < 32 else p1)
        ends = verdict[:32] & verdict[32:]
        if not ends.all():
            return int(np.flatnonzero(~ends)[0])
        stable, sure = bialas_float(P0, P1)
        for i in np.flatnonzero(~sure):
            stable[i] = segment_is_stable_exact(segs[i][1], segs[i][2])
        return None if stable.all() else int(np.flatnonzero(~stable)[0])

    def members(self):
        return _kharitonov(self.np_lo, self.np_hi), _kharitonov(self.dp_lo, self.dp_hi)

    def w0(self) -> float:
        mid = _pad(np.convolve(self.Dc, (self.dp_lo + self.dp_hi) / 2), self.degree + 1) + _pad(
            np.convolve(self.Nc, (self.np_lo + self.np_hi) / 2), self.degree + 1
        )
        return _scale_of(mid)

    def band(self, kind: str, w0: float, high: bool) -> _LoopBand:
        dNp, dDp = len(self.np_lo) - 1, len(self.dp_lo) - 1
        Nc = _band_coeffs(self.Nc, w0, high, self.degree - dNp)
        Dc = _band_coeffs(self.Dc, w0, high, self.degree - dDp)
        NpK, Np_members, Npabs, dNpK = _band_interval(self.np_lo, self.np_hi, w0, high)
        DpK, Dp_members, Dpabs, dDpK = _band_interval(self.dp_lo, self.dp_hi, w0, high)
        A, B = _abs_conv(Nc, Npabs), _abs_conv(Dc, Dpabs)
        return _LoopBand(w0, high, kind, Nc, Dc, NpK, DpK, Np_members, Dp_members, dNpK, dDpK, A, B)


def _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper) -> _LoopFamily:
    Nc = _fixed("Nc", Nc)
    Dc = _fixed("Dc", Dc)
    nlo, nhi = _interval("np_lower", np_lower, "np_upper", np_upper)
    dlo, dhi = _interval("dp_lower", dp_lower, "dp_upper", dp_upper)
    da, db = len(Dc) - 1 + len(dlo) - 1, len(Nc) - 1 + len(nlo) - 1
    N = max(da, db)
    terms = []
    if da == N:
        terms.append((Dc[-1] * dlo[-1], Dc[-1] * dhi[-1]))
    if db == N:
        terms.append((Nc[-1] * nlo[-1], Nc[-1] * nhi[-1]))
    signs = _lead_signs(terms)
    if len(signs) != 1 or 0 in signs:
        raise SpecError(
            "dp_lower",
            f"the leading coefficient of the closed loop Dc Dp + Nc Np (s^{N}) vanishes or changes sign over the "
            "family; the degree must be fixed",
        )
    return _LoopFamily(Nc, Dc, nlo, nhi, dlo, dhi, N)


def _unstable_member(fam: _LoopFamily, idx: int) -> dict:
    NK, DK = fam.members()
    na, nb, da, db = _LOOP_SEGMENTS[idx]
    m = _loop_member(NK, DK, idx, 0.0)
    m.pop("l")
    m["np"] = [[float(v) for v in NK[na]], [float(v) for v in NK[nb]]]
    m["dp"] = [[float(v) for v in DK[da]], [float(v) for v in DK[db]]]
    m["segment"] += " (not Hurwitz somewhere on this GKT segment)"
    return m


def _loop_peak(fam: _LoopFamily, kind: str, rtol: float, unstable) -> LoopPeak:
    name = "sensitivity" if kind == "S" else "complementary"
    if unstable is not None:
        return LoopPeak(name, math.inf, None, math.inf, _unstable_member(fam, unstable), False, 0)
    w0 = fam.w0()
    bands = [fam.band(kind, w0, high) for high in (False, True)]
    value, frequency, member, upper, evaluations = _peak_over_bands(bands, rtol)
    return LoopPeak(name, value, frequency, upper, member, True, evaluations)


_LOOP_PARAMETERS = """
    Parameters
    ----------
    Nc, Dc : sequence of float
        The controller ``C = Nc/Dc``, lowest power first.
    np_lower, np_upper, dp_lower, dp_upper : sequence of float
        Coefficient bounds of the plant numerator ``Np`` and denominator ``Dp``, lowest power first;
        their leading intervals must not contain 0.
"""


def sensitivity_peak(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper, *, rtol: float = DEFAULT_RTOL) -> LoopPeak:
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
    """
    rtol = _rtol(rtol)
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    return _loop_peak(fam, "S", rtol, fam.unstable_segment())


def complementary_peak(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper, *, rtol: float = DEFAULT_RTOL) -> LoopPeak:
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
    """
    rtol = _rtol(rtol)
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    return _loop_peak(fam, "T", rtol, fam.unstable_segment())


sensitivity_peak.__doc__ = sensitivity_peak.__doc__.replace("{params}", _LOOP_PARAMETERS)
complementary_peak.__doc__ = complementary_peak.__doc__.replace("{params}", _LOOP_PARAMETERS)


# ----------------------------------------------------------------------------
# phase margin
# ----------------------------------------------------------------------------


def _pm_branches(band: _LoopBand, x: np.ndarray):
    """Per segment plant and root of ``|L| = 1`` in ``l``: the angle to -1 (radians; inf: no crossing)."""
    *_, u0, u1, v0, v1 = band._segments(x)
    k = _scale(u0, u1, v0, v1)  # |L| = 1 and arg L do not change
    u0, u1, v0, v1 = u0 / k, u1 / k, v0 / k, v1 / k
    al = np.abs(u1) ** 2 - np.abs(v1) ** 2
    be = 2 * ((u0 * np.conj(u1)).real - (v0 * np.conj(v1)).real)
    ga = np.abs(u0) ** 2 - np.abs(v0) ** 2
    scale = np.abs(u1) ** 2 + np.abs(v1) ** 2
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        disc = be * be - 4 * al * ga
        sq = np.sqrt(np.maximum(disc, 0))
        q = -0.5 * (be + np.where(be >= 0, sq, -sq))
        quadratic = np.abs(al) > 1e-13 * scale
        r1 = np.where(quadratic, q / al, np.where(be != 0, -ga / be, np.nan))
        r2 = np.where(quadratic & (q != 0), ga / q, np.nan)
        lam = np.stack([np.fmin(r1, r2), np.fmax(r1, r2)], axis=-1)
        lam = np.where((disc >= 0)[..., None], lam, np.nan)
        ok = np.isfinite(lam) & (lam >= -1e-12) & (lam <= 1 + 1e-12)
        lam = np.clip(np.where(ok, lam, 0.0), 0, 1)
        u = u0[..., None] + lam * u1[..., None]
        v = v0[..., None] + lam * v1[..., None]
        angle = np.pi - np.abs(np.angle(u * np.conj(v)))
    return np.where(ok, angle, np.inf), lam


def _even_square(p: np.ndarray) -> np.ndarray:
    """Coefficients in ``y = w^2`` of ``|p(jw)|^2`` (``p`` real, lowest power first)."""
    m = np.convolve(p, p * (-1.0) ** np.arange(len(p)))  # p(s) p(-s), even in s
    even = m[0::2]
    return even * (-1.0) ** np.arange(len(even))


def _vertex_crossovers(band: _LoopBand):
    """Exact crossovers of the 16 vertex plants: ``(pm radians, x, i, j)`` rows."""
    out = []
    for i in range(4):
        A = np.convolve(band.Nc, band.NpK[i])
        for j in range(4):
            B = np.convolve(band.Dc, band.DpK[j])
            ea, eb = _even_square(A), _even_square(B)
            n = max(len(ea), len(eb))
            h = np.trim_zeros(_pad(ea, n) - _pad(eb, n), "b")
            if len(h) < 2:
                continue
            for y in np.roots(h[::-1]):
                if abs(y.imag) > 1e-6 * max(1.0, abs(y)) or y.real <= 0:
                    continue
                y = y.real
                dh = np.polyder(h[::-1])
                for _ in range(3):  # Newton polish in y
                    d = np.polyval(dh, y)
                    if d == 0:
                        break
                    y = max(y - np.polyval(h[::-1], y) / d, y / 2)
                x = math.sqrt(y)
                a = _at_j(A, np.array([x]))[0, 0]
                b = _at_j(B, np.array([x]))[0, 0]
                if b == 0 or abs(math.log(abs(a / b))) > 1e-6:
                    continue
                out.append((math.pi - abs(np.angle(a / b)), x, i, j))
    return out


def _envelope_crossing_possible(band: _LoopBand, x: np.ndarray) -> np.ndarray:
    """Whether some member has ``|L(jx)| = 1``: ``min |L| <= 1 <= max |L|`` (the value set is connected)."""
    Ncv = np.abs(_at_j(band.Nc, x)[:, 0])
    Dcv = np.abs(_at_j(band.Dc, x)[:, 0])
    Nv, Dv = _at_j(band.NpK, x), _at_j(band.DpK, x)
    nmin, _ = _rect_min(Nv)
    dmin, _ = _rect_min(Dv)
    with np.errstate(divide="ignore", invalid="ignore"):
        hi = Ncv * np.abs(Nv).max(axis=1) / (Dcv * dmin)
        lo = Ncv * nmin / (Dcv * np.abs(Dv).max(axis=1))
    return (lo <= 1) & (hi >= 1)


def _rect_min(V: np.ndarray):
    """Distance from 0 to the rectangle with Kharitonov corners ``V[:, 0..3]`` (K1 = (Emin, Omin), K2 = (Emax, Omax))."""
    x1, x2 = V[:, 0].real, V[:, 1].real
    y1, y2 = V[:, 0].imag, V[:, 1].imag
    dx = np.maximum(np.maximum(x1, -x2), 0)
    dy = np.maximum(np.maximum(y1, -y2), 0)
    return np.hypot(dx, dy), None


def _phase_margin(fam: _LoopFamily, unstable) -> PhaseMargin:
    if unstable is not None:
        return PhaseMargin(0.0, None, _unstable_member(fam, unstable), None, False)
    w0 = fam.w0()
    band = fam.band("T", w0, False)
    NK, DK = band.Np_members, band.Dp_members
    vertex = _vertex_crossovers(band)
    # The span of the grid: every vertex crossover and every root modulus, widened until no
    # member can cross over beyond its ends.
    moduli = [1.0] + [x for _, x, _, _ in vertex]
    for p in [band.Nc, band.Dc, *band.NpK, *band.DpK]:
        r = np.abs(np.roots(np.trim_zeros(p, "b")[::-1])) if len(np.trim_zeros(p, "b")) > 1 else []
        moduli += [v for v in r if v > 0 and np.isfinite(v)]
    lo, hi = min(moduli) / 30, max(moduli) * 30
    for _ in range(8):
        if not _envelope_crossing_possible(band, np.array([hi]))[0]:
            break
        hi *= 10
    for _ in range(8):
        if not _envelope_crossing_possible(band, np.array([lo]))[0]:
            break
        lo /= 10
    n = int(min(4000, max(400, 80 * math.log10(hi / lo))))
    x = np.geomspace(lo, hi, n)
    V = _pm_branches(band, x)[0].reshape(n, -1)
    best = (math.inf, None, None)  # (angle, x, (segment, l) or ("vertex", i, j))
    for angle, xv, i, j in vertex:
        if angle < best[0]:
            best = (angle, xv, ("vertex", i, j))
    vertex_pm = best[0]
    if np.isfinite(V).any():
        # Local minima of every branch along the grid (a branch's ends count), refined by golden section.
        pad = np.full((1, V.shape[1]), np.inf)
        Vp = np.concatenate([pad, V, pad])
        mid = Vp[1:-1]
        is_min = np.isfinite(mid) & (mid <= Vp[:-2]) & (mid <= Vp[2:])
        rows, cols = np.nonzero(is_min)
        if rows.size:
            a = x[np.maximum(rows - 1, 0)]
            b = x[np.minimum(rows + 1, n - 1)]

            def f(xx, cols=cols):
                return -_pm_branches(band, xx)[0].reshape(len(xx), -1)[np.arange(len(xx)), cols]

            xs, fs = _golden_max(f, a, b)
            for xv, fv, col, row in zip(xs, fs, cols, rows):
                for cand_x, cand in ((xv, -fv), (x[row], V[row, col])):
                    if cand < best[0]:
                        best = (float(cand), float(cand_x), ("segment", int(col)))
    if not math.isfinite(best[0]):
        return PhaseMargin(None, None, None, None, True)
    angle, xv, where = best
    if where[0] == "vertex":
        _, i, j = where
        member = {"np": [float(v) for v in NK[i]], "dp": [float(v) for v in DK[j]],
                  "segment": f"Np = {_K[i]}, Dp = {_K[j]} (vertex plant)", "l": 0.0}
    else:
        col = where[1]
        seg = col // 2  # columns are (segment, root of the quadratic)
        _, lam_v = _pm_branches(band, np.array([xv]))
        member = _loop_member(NK, DK, seg, float(lam_v.reshape(1, -1)[0, col]))
    return PhaseMargin(
        math.degrees(angle), xv * w0, member, math.degrees(vertex_pm) if math.isfinite(vertex_pm) else None, True
    )


def phase_margin(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper) -> PhaseMargin:
    """The smallest phase margin over the interval plant (degrees; an estimate, see below).

    The margin of one member is ``min |arg L(jw_c) - 180 deg|`` over its crossovers
    ``|L(jw_c)| = 1``, ``L = C G``: the smallest phase lag or lead that puts its Nyquist plot
    through ``-1``.  At each frequency the worst member is found exactly (the crossings of the 32
    segment plants with the unit circle, a quadratic in the segment parameter, and the vertex
    plants' crossovers as exact polynomial roots); over frequencies the local minima of every
    branch on a logarithmic grid spanning all crossovers (60-80 points per decade) are refined by
    golden-section search.  That last step is not certified (note 5.4: no exact finite algorithm
    is verified), so this is an estimate from above of the true worst case.  ``0.0`` when the
    closed loop is not robustly stable; ``None`` when no member crosses over.
    {params}

    Returns
    -------
    PhaseMargin

    Examples
    --------
    ``C = 2``, ``G = 1/(s + a)``, ``a`` in ``[0.5, 1]``: ``|L| = 1`` at ``w = sqrt(4 - a^2)``, phase
    margin ``180 - atan(w/a)``, smallest for ``a = 0.5``:

    >>> res = phase_margin([2], [1], [1], [1], [0.5, 1], [1, 1])
    >>> round(res.phase_margin, 6), round(180 - math.degrees(math.atan(math.sqrt(3.75) / 0.5)), 6)
    (104.477512, 104.477512)
    """
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    return _phase_margin(fam, fam.unstable_segment())


phase_margin.__doc__ = phase_margin.__doc__.replace("{params}", _LOOP_PARAMETERS)


# ----------------------------------------------------------------------------
# gain margins
# ----------------------------------------------------------------------------

#: How far inside a margin (relative) the exact segment check is made.
_GAIN_CHECK_OFFSET = 1e-6
#: Relative accuracy of the segment bisection when the check fails.
_GAIN_BISECTION_RTOL = 1e-9


def _stable_gain_set(fam: _LoopFamily) -> ParameterRange:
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


def _segment_gain_set(fam: _LoopFamily) -> ParameterRange:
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
    for na, nb, da, db in _LOOP_SEGMENTS:
        start = [[at(B[da], i), at(A[na], i)] for i in range(fam.degree + 1)]
        step = [[at(B[db], i) - at(B[da], i), at(A[nb], i) - at(A[na], i)] for i in range(fam.degree + 1)]
        segments.append((start, step))
    return segment_parameter_range(segments, positive=True)


def _limiting_vertex(fam: _LoopFamily, k: float) -> dict:
    NK, DK = fam.members()
    best = None
    for i in range(4):
        for j in range(4):
            p = np.convolve(fam.Dc, DK[j])
            q = k * np.convolve(fam.Nc, NK[i])
            n = max(len(p), len(q))
            re = max_real_part(_pad(p, n) + _pad(q, n))
            if best is None or re > best[0]:
                best = (re, i, j)
    _, i, j = best
    return {"np": [float(v) for v in NK[i]], "dp": [float(v) for v in DK[j]], "segment": f"Np = {_K[i]}, Dp = {_K[j]} (vertex)"}


def _gain_margins(fam: _LoopFamily, unstable) -> GainMargins:
    kset = _segment_gain_set(fam)  # exact: the one-parameter range over the 32 GKT segments
    gain_set = tuple((0.0 if lo is None else lo, hi) for lo, hi in kset.intervals)
    method = "exact one-parameter range in k over the 32 GKT extremal segments (checked just inside each margin)"
    if unstable is not None or not kset.contains(1.0):
        limiting = {"k = 1": _unstable_member(fam, unstable)} if unstable is not None else {}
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
        bad = fam.unstable_segment(_fr(inside))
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
        limiting[side] = _unstable_member(fam, bad)
    if not checked:
        method = "vertex one-parameter set; a GKT segment fails inside it: margin by exact segment bisection"
    return GainMargins(margins["lower"], margins["upper"], gain_set, method, checked, limiting)


def gain_margins(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper) -> GainMargins:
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
    """
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    return _gain_margins(fam, fam.unstable_segment())


gain_margins.__doc__ = gain_margins.__doc__.replace("{params}", _LOOP_PARAMETERS)


def loop_worst_case(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper, *, rtol: float = DEFAULT_RTOL) -> LoopWorstCase:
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
    """
    rtol = _rtol(rtol)
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    unstable = fam.unstable_segment()
    return LoopWorstCase(
        _loop_peak(fam, "S", rtol, unstable),
        _loop_peak(fam, "T", rtol, unstable),
        _gain_margins(fam, unstable),
        _phase_margin(fam, unstable),
        unstable is None,
    )


loop_worst_case.__doc__ = loop_worst_case.__doc__.replace("{params}", _LOOP_PARAMETERS)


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
    fam = _loop_family(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)
    w = np.asarray(real_vector("w", w), dtype=float)
    if np.any(w < 0):
        raise SpecError("w", "expected frequencies >= 0")
    w0 = fam.w0()
    S, T = fam.band("S", w0, False), fam.band("T", w0, False)
    x = w / w0
    s_val, dmin, _ = S.evaluate(x)
    t_val = T.evaluate(x)[0]
    Ncv = np.abs(_at_j(S.Nc, x)[:, 0])
    Dcv = np.abs(_at_j(S.Dc, x)[:, 0])
    Nv, Dv = _at_j(S.NpK, x), _at_j(S.DpK, x)
    with np.errstate(divide="ignore", invalid="ignore"):
        upper = Ncv * np.abs(Nv).max(axis=1) / (Dcv * _rect_min(Dv)[0])
        lower = Ncv * _rect_min(Nv)[0] / (Dcv * np.abs(Dv).max(axis=1))
    pm = _pm_branches(T, x)[0].reshape(len(x), -1).min(axis=1)
    pm = np.where(np.isfinite(pm), np.degrees(pm), np.nan)
    return LoopEnvelope(*(tuple(np.asarray(v, dtype=float).tolist()) for v in (w, s_val, t_val, dmin, lower, upper, pm)))


loop_envelope.__doc__ = loop_envelope.__doc__.replace("{params}", _LOOP_PARAMETERS)


# ----------------------------------------------------------------------------
# the models
# ----------------------------------------------------------------------------


def loop_arrays(loop) -> tuple:
    """``(Nc, Dc, np_lower, np_upper, dp_lower, dp_upper)`` as the worst-case engine takes them."""
    return (list(loop.controller_num), list(loop.controller_den), list(loop.num_lower), list(loop.num_upper),
            list(loop.den_lower), list(loop.den_upper))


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
    r = sorted((design.b_nominal / lo, design.b_nominal / hi))
    return F0, F2, p_lower, p_upper, r[0], r[1]



def worst_case(model, *, rtol: float = DEFAULT_RTOL):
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
    from ..families._loop import IntervalPlantLoop
    from ..families._model import UDEDesign
    from .._validate import design_or_family

    model = design_or_family("model", model)
    if isinstance(model, UDEDesign):
        if model.T is None:
            raise SpecError("controller.T", "missing required key (the worst case needs the filter time constant)")
        return disturbance_peak(*ude_arrays(model), rtol=rtol)
    if isinstance(model, IntervalPlantLoop):
        return loop_worst_case(*loop_arrays(model), rtol=rtol)
    raise SpecTypeError("model", f"the worst case in frequency is computed for a UDE design (disturbance peak) or "
                        f"a fixed controller around an interval plant (sensitivity, margins); got "
                        f"{type(model).__name__}")
