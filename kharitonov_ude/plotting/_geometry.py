"""Plane geometry of value sets: a family's values at one point ``z`` of the boundary (``jw`` or
``e^{jw}``), as convex polygons.

Every family of the package is affine in its parameters over a box, ``p(q) = A + sum_j q_j C_j``,
except a UDE loop with an uncertain gain, ``p = (A - B) + r (B + sum_j q_j C_j)`` with ``r = b0/b``
in an interval.  At a fixed ``z`` the values of an affine box family fill the *zonotope*
``p(centre)(z) + sum_j [-1, 1] h_j C_j(z)`` (``h_j`` the half-widths): the convex hull of the images
of the box corners, a polygon of at most ``2 d`` corners (the Kharitonov rectangle for an interval
polynomial, a rotated rectangle for the UDE loop, the sum of two rotated rectangles for a fixed
controller around an interval plant).  With the gain, the family is the frustum
``{(r, r f)}``, a convex polytope in coefficient space (``r lo <= r f <= r hi`` are linear
constraints), so its values again fill the convex hull of the images of its corners: the corners of
the zonotope at the two extreme gains.  Private to :mod:`kharitonov_ude.plotting`; numpy only.
"""

from __future__ import annotations

import numpy as np

from ..families._family import PolynomialFamily


def boundary_points(omega: np.ndarray, domain: str) -> np.ndarray:
    """``jw`` (continuous time) or ``e^{jw}`` (discrete time) for each frequency."""
    return np.exp(1j * omega) if domain == "discrete" else 1j * omega


def polyval(coeffs, z: np.ndarray) -> np.ndarray:
    """Values of one polynomial (lowest power first) at the points ``z``."""
    return np.polynomial.polynomial.polyval(z, np.asarray([float(c) for c in coeffs], dtype=float))


def polyvals(coeffs: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Values of many polynomials (P, m + 1) at the points ``z`` (W,): shape (W, P)."""
    coeffs = np.asarray(coeffs, dtype=float)
    powers = z[:, None] ** np.arange(coeffs.shape[1])[None, :]
    return powers @ coeffs.T


def zonotope(centre: np.ndarray, generators: np.ndarray) -> np.ndarray:
    """Corners of the zonotopes ``centre + sum_j [-1, 1] g_j``, counter-clockwise.

    ``centre`` (W,), ``generators`` (W, G) complex -> (W, 2 G) complex.  Each generator is turned
    into the upper half plane, sorted by angle; starting from the lowest corner the boundary adds
    ``2 g_j`` in that order, then subtracts them in the same order.  Zero or parallel generators give
    repeated or collinear corners (harmless for drawing and for :func:`origin_inside`).
    """
    g = np.asarray(generators, dtype=complex)
    W, G = g.shape
    if G == 0:
        return np.repeat(np.asarray(centre, dtype=complex)[:, None], 2, axis=1)
    flip = (g.imag < 0) | ((g.imag == 0) & (g.real < 0))
    g = np.where(flip, -g, g)  # imag >= 0 now, so the angle of the vector itself is in [0, pi)
    order = np.argsort(np.arctan2(g.imag, g.real), axis=1, kind="stable")
    g = np.take_along_axis(g, order, axis=1)
    start = centre - g.sum(axis=1)  # the corner where every generator is at its "-1" end
    steps = np.concatenate([2 * g, -2 * g], axis=1)
    return start[:, None] + np.concatenate([np.zeros((W, 1)), np.cumsum(steps, axis=1)[:, :-1]], axis=1)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Corners of the convex hull of complex ``points`` (1-D), counter-clockwise (monotone chain)."""
    pts = sorted(set(zip(np.asarray(points).real.tolist(), np.asarray(points).imag.tolist())))
    if len(pts) <= 2:
        return np.array([complex(x, y) for x, y in pts])

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array([complex(x, y) for x, y in lower[:-1] + upper[:-1]])


def origin_inside(polygons: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    """Whether 0 lies in each closed convex polygon (rows of counter-clockwise corners, (W, V)).

    A polygon flattened to a segment (all values real, at ``w = 0``) holds 0 when 0 is on it."""
    V = np.asarray(polygons, dtype=complex)
    nxt = np.roll(V, -1, axis=1)
    edge = nxt - V
    scale = np.abs(V).max(axis=1)
    scale = np.where(scale > 0, scale, 1.0)
    cross = edge.real * (-V.imag) - edge.imag * (-V.real)  # edge x (0 - corner)
    area = 0.5 * np.sum(V.real * nxt.imag - nxt.real * V.imag, axis=1)
    flat = np.abs(area) <= rtol * scale**2
    inside = np.all(cross >= -rtol * scale[:, None] ** 2, axis=1) & ~flat
    # the distance from 0 to the boundary (for flat polygons, and for 0 on an edge)
    length2 = np.abs(edge) ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.where(length2 > 0, -(V.real * edge.real + V.imag * edge.imag) / length2, 0.0), 0.0, 1.0)
    dist = np.abs(V + t * edge).min(axis=1)
    return inside | (dist <= rtol * scale)


def _float_poly(p, length: int) -> np.ndarray:
    out = np.zeros(length)
    vals = [float(c) for c in p]
    out[: len(vals)] = vals
    return out


def gain_range(family: PolynomialFamily) -> tuple[float, float] | None:
    """``(r_min, r_max)`` of ``r = b0/b`` over the gain interval, or None without an uncertain gain."""
    if family.gain_index is None:
        return None
    g = family.gain_index
    b0 = float(family.gain_nominal)
    r = sorted((b0 / family.lower[g], b0 / family.upper[g]))
    return r[0], r[1]


def value_polygons(family: PolynomialFamily, z: np.ndarray) -> np.ndarray:
    """Corners of the value set of ``family`` at each point of ``z`` (W,), counter-clockwise: (W, V).

    Every row has the same number of corners (hull rows are padded by repeating their last corner).
    """
    m1 = len(family.A)
    lo = np.asarray(family.lower, dtype=float)
    hi = np.asarray(family.upper, dtype=float)
    free = [j for j in range(family.dimension) if j != family.gain_index]
    C = np.array([_float_poly(family.C[j], m1) for j in free]).reshape(len(free), m1)
    Cz = polyvals(C, z)  # (W, d)
    A = polyvals(_float_poly(family.A, m1)[None, :], z)[:, 0]
    mid = (lo[free] + hi[free]) / 2
    half = (hi[free] - lo[free]) / 2
    gains = gain_range(family)
    if gains is None:
        return zonotope(A + Cz @ mid, Cz * half[None, :])
    B = polyvals(_float_poly(family.B, m1)[None, :], z)[:, 0]
    inner = zonotope(B + Cz @ mid, Cz * half[None, :])  # B + sum q_j C_j, q in the box
    rows = [convex_hull(np.concatenate([(A[i] - B[i]) + r * inner[i] for r in gains])) for i in range(z.size)]
    width = max(len(r) for r in rows)
    return np.array([np.concatenate([r, np.repeat(r[-1:], width - len(r))]) if len(r) else np.zeros(width)
                     for r in rows])


def origin_in_value_sets(family: PolynomialFamily, z: np.ndarray) -> np.ndarray:
    """Whether 0 lies in the value set at each point of ``z`` (vectorised, also with a gain).

    With the gain, ``0 = (A - B) + r w`` (``w`` in the zonotope ``Z``) iff ``0`` is in the
    zonotope ``Z + [1/r_max, 1/r_min] (A - B)``, one more generator (dividing by ``r > 0``)."""
    gains = gain_range(family)
    if gains is None:
        return origin_inside(value_polygons(family, z))
    m1 = len(family.A)
    lo = np.asarray(family.lower, dtype=float)
    hi = np.asarray(family.upper, dtype=float)
    free = [j for j in range(family.dimension) if j != family.gain_index]
    C = np.array([_float_poly(family.C[j], m1) for j in free]).reshape(len(free), m1)
    Cz = polyvals(C, z)
    A = polyvals(_float_poly(family.A, m1)[None, :], z)[:, 0]
    B = polyvals(_float_poly(family.B, m1)[None, :], z)[:, 0]
    t1, t2 = 1 / gains[1], 1 / gains[0]
    centre = B + Cz @ ((lo[free] + hi[free]) / 2) + (t1 + t2) / 2 * (A - B)
    gens = np.concatenate([Cz * ((hi[free] - lo[free]) / 2)[None, :], ((t2 - t1) / 2 * (A - B))[:, None]], axis=1)
    return origin_inside(zonotope(centre, gens))
