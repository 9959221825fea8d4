"""Worst case in frequency: input checking and the numeric helpers shared by its modules.

See :mod:`kharitonov_ude.analysis._worstcase` for the method.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from .._validate import exact_number, real_number, real_vector
from ..exact._poly import poly_add, poly_mul, poly_scale


#: Relative gap between a reported peak and its certified upper bound at which the search stops.
DEFAULT_RTOL = 1e-3

#: Kharitonov patterns by power mod 4 (K1 = lluu, K2 = uull, K3 = luul, K4 = ullu).
_PATTERNS = ("lluu", "uull", "luul", "ullu")
#: Kharitonov segments: the pairs sharing the even part (K1,K3), (K2,K4) or the odd part (K1,K4), (K2,K3).
_EDGES = ((0, 2), (0, 3), (1, 2), (1, 3))
K_NAMES = ("K1", "K2", "K3", "K4")

#: UDE polygon edges (t_start, K_start, t_end, K_end): a t end with a rectangle edge, or the t segment at a corner.
UDE_EDGES = tuple((ti, a, ti, b) for ti in (0, 1) for a, b in _EDGES) + tuple((0, k, 1, k) for k in range(4))
#: Segment plants (np_start, np_end, dp_start, dp_end): an Np corner over a Dp edge, an Np edge over a Dp corner.
LOOP_SEGMENTS = tuple((i, i, a, b) for i in range(4) for a, b in _EDGES) + tuple(
    (a, b, j, j) for a, b in _EDGES for j in range(4)
)

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
MAX_EVALUATIONS = 400_000  # frequencies evaluated per band before the search gives up (certificate then wider)


# ----------------------------------------------------------------------------
# input
# ----------------------------------------------------------------------------


def fixed_vector(field_name: str, values) -> np.ndarray:
    c = np.asarray(real_vector(field_name, values), dtype=float)
    if c.size == 0:
        raise SpecError(field_name, "expected at least one coefficient (lowest power first), got an empty list")
    nz = np.flatnonzero(c)
    if nz.size == 0:
        raise SpecError(field_name, "the zero polynomial; expected a nonzero polynomial")
    return c[: nz[-1] + 1]


def checked_interval(lo_name: str, lo, hi_name: str, hi) -> tuple[np.ndarray, np.ndarray]:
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


def kharitonov_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.where(_choices(len(lo) - 1), hi[None, :], lo[None, :])


def to_fraction(x) -> Fraction:
    return exact_number("value", x)  # the one number-to-Fraction conversion (a float as its binary value)


# The exact kernel's arithmetic under the names _worstcase_loop and _worstcase_ude import (tuples of
# Fractions; the inputs are never empty: every coefficient list has its constant).
fraction_multiply = poly_mul
fraction_add = poly_add
fraction_scale = poly_scale


def lead_signs(terms) -> set:
    """Signs of the leading coefficient at the corners of the parameters it is affine in."""
    return {int(math.copysign(1, t)) if t != 0 else 0 for t in (float(sum(v)) for v in itertools.product(*terms))}


def checked_rtol(value) -> float:
    rtol = real_number("rtol", value)
    if not 1e-12 <= rtol <= 0.5:
        raise SpecError("rtol", f"expected a relative tolerance in [1e-12, 0.5], got {rtol!r}")
    return rtol


def at_j(C: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Values at ``s = j x`` of the rows of ``C`` (lowest power first): shape ``(len(x), rows)``."""
    C = np.atleast_2d(C)
    s = 1j * np.asarray(x, dtype=float)[:, None]
    out = np.zeros((s.shape[0], C.shape[0]), dtype=complex)
    for k in range(C.shape[1] - 1, -1, -1):
        out = out * s + C[:, k][None, :]
    return out


def abs_convolve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.convolve(np.abs(a), np.abs(b))


def pad_to(a: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([a, np.zeros(max(0, n - len(a)))])


def second_derivative_bound(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``sum_k k (k-1) A_k b^(k-2)``: a bound on ``|d^2/dx^2 X(jx)|`` for ``0 <= x <= b`` when ``|X_k| <= A_k``."""
    out = np.zeros_like(b)
    for k in range(len(A) - 1, 1, -1):
        out = out * b + k * (k - 1) * A[k]
    return out


def poly_derivative(c: np.ndarray) -> np.ndarray:
    return c[1:] * np.arange(1, len(c)) if len(c) > 1 else np.zeros(1)


def max_modulus(K: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The largest ``|p(jx)|`` over an interval polynomial given by its Kharitonov rows (a corner)."""
    return np.abs(at_j(K, x)).max(axis=1)


def band_coefficients(c: np.ndarray, w0: float, high: bool, target: int) -> np.ndarray:
    """Coefficients of ``X(w0 s)`` (low band) or of ``s^target X(w0 / s)`` (high band)."""
    scaled = c * w0 ** np.arange(len(c))
    if not high:
        return scaled
    out = np.zeros(target + 1)
    for k in range(target + 1):
        if 0 <= target - k < len(c):
            out[k] = scaled[target - k]
    return out


def band_interval(lo, hi, w0: float, high: bool):
    d = len(lo) - 1
    blo, bhi = band_coefficients(lo, w0, high, d), band_coefficients(hi, w0, high, d)
    # The corner polynomials of the band's Kharitonov rows, in original coordinates (exact choices).
    ch = _choices(d)
    if high:
        ch = ch[:, ::-1]
    members = np.where(ch, hi[None, :], lo[None, :])
    dK = kharitonov_corners(poly_derivative(blo), poly_derivative(bhi))
    return kharitonov_corners(blo, bhi), members, np.maximum(np.abs(blo), np.abs(bhi)), dK


def scale_of(coeffs: np.ndarray) -> float:
    """A power of two near the geometric mean of the root moduli (``|c0 / cn|^(1/n)``)."""
    nz = np.flatnonzero(coeffs)
    lo, hi = nz[0], nz[-1]
    if hi == lo:
        return 1.0
    g = (abs(coeffs[lo]) / abs(coeffs[hi])) ** (1.0 / (hi - lo))
    return float(2.0 ** round(math.log2(g))) if g > 0 and math.isfinite(g) else 1.0


def common_scale(*zs: np.ndarray) -> np.ndarray:
    """A per-element positive scale of complex arrays (the largest |real| or |imag| part), so that
    squares of the scaled values neither overflow nor underflow."""
    m = np.zeros(np.broadcast(*zs).shape)
    for z in zs:
        m = np.maximum(m, np.maximum(np.abs(z.real), np.abs(z.imag)))
    return np.where(m > 0, m, 1.0)


def segment_distance(P: np.ndarray, Q: np.ndarray):
    """Distance from 0 to the segments ``[P, Q]`` (elementwise) and the parameter of the nearest point."""
    k = common_scale(P, Q)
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


def min_segment_distance(P: np.ndarray, D: np.ndarray) -> np.ndarray:
    """``min`` over the last axis of the distance from 0 to the segments ``P + l D``, ``l`` in [0, 1]."""
    k = common_scale(P, D)
    P, D = P / k, D / k
    den = _sq(D)
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.clip(-_dot(P, D) / den, 0, 1)
    lam = np.where(den > 0, lam, 0.0)
    return (k * np.sqrt(_sq(P + lam * D))).min(axis=-1)


def ratio_max(c, e, a, b):
    """Maximum over ``l`` in [0, 1] of ``|c + l e|^2 / |a + l b|^2`` (elementwise) and the maximiser.

    The derivative's numerator is a quadratic in ``l`` (the cubic terms cancel), so the maximum is
    at 0, 1 or one of its roots.  The candidates are compared on the expanded quadratics; the
    value at the chosen ``l`` is recomputed directly (no cancellation) by the caller.
    """
    k = common_scale(c, e, a, b)  # the ratio does not change; the products below stay in range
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
