"""Exact root regions: the three regions (shifted half-plane, damping sector, disc) and their point and segment tests.

See :mod:`kharitonov_ude.stability._regions` for the method.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction
from math import comb

import numpy as np

from .._errors import SpecError
from ..exact import _realroots as rr
from ._oneparam import exact_coefficients, exact_number
from ._routh import hurwitz_exact
from ._segments import segment_is_stable_exact
from ._region_shift import (
    eval_int,
    exact_polynomial,
    int_multiply,
    int_shift,
    integer_coefficients,
    pair_ints,
    sign_at_root,
    trim,
)


# ----------------------------------------------------------------------------
# regions
# ----------------------------------------------------------------------------

_KINDS = ("half-plane", "sector", "disc")


@dataclass(frozen=True)
class Region:
    """An open region of the complex plane (build it with :func:`half_plane`,
    :func:`damping_sector` or :func:`disc`).

    Attributes
    ----------
    kind : str
        ``"half-plane"`` (``Re s < -value``), ``"sector"`` (damping ratio
        ``> sqrt(value)``, ``value = zeta^2``) or ``"disc"`` (``|z| < value``).
    value : Fraction
        ``alpha``, ``zeta^2`` or the radius, exactly.

    Examples
    --------
    >>> damping_sector(Fraction(1, 4)).to_dict()
    {'kind': 'sector', 'zeta2': 0.25, 'zeta': 0.5}
    """

    kind: str
    value: Fraction

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise SpecError("region.kind", f"expected one of {', '.join(_KINDS)}, got {self.kind!r}")
        if not isinstance(self.value, Fraction):
            object.__setattr__(self, "value", exact_number("region.value", self.value))
        if self.kind == "sector" and not 0 <= self.value < 1:
            raise SpecError("zeta2", f"expected 0 <= zeta^2 < 1, got {float(self.value)!r}")
        if self.kind == "disc" and not self.value > 0:
            raise SpecError("radius", f"expected a radius > 0, got {float(self.value)!r}")

    def to_dict(self) -> dict:
        """JSON form: the kind and its parameter (floats)."""
        if self.kind == "half-plane":
            return {"kind": self.kind, "alpha": float(self.value)}
        if self.kind == "sector":
            return {"kind": self.kind, "zeta2": float(self.value), "zeta": math.sqrt(self.value)}
        return {"kind": self.kind, "radius": float(self.value)}


def half_plane(alpha=0) -> Region:
    """The open half-plane ``Re s < -alpha`` (``alpha = 0``: Hurwitz stability).

    Examples
    --------
    >>> half_plane(0.5)
    Region(kind='half-plane', value=Fraction(1, 2))
    """
    return Region("half-plane", exact_number("alpha", alpha))


def damping_sector(zeta2) -> Region:
    """The open sector ``|arg(-s)| < arccos(zeta)``: every root has damping
    ratio ``-Re s / |s| > zeta``.  Given by ``zeta2 = zeta^2`` (exact for a
    rational ``zeta^2``), ``0 <= zeta2 < 1``; ``0`` is the left half-plane.

    Examples
    --------
    >>> damping_sector(Fraction(1, 4)).value
    Fraction(1, 4)
    """
    return Region("sector", exact_number("zeta2", zeta2))


def disc(radius=1) -> Region:
    """The open disc ``|z| < radius`` (``radius = 1``: Schur stability).

    Examples
    --------
    >>> disc()
    Region(kind='disc', value=Fraction(1, 1))
    """
    return Region("disc", exact_number("radius", radius))


def as_region(region) -> Region:
    if not isinstance(region, Region):
        raise SpecError("region", f"expected a Region (half_plane, damping_sector, disc), got {type(region).__name__}")
    return region


# ----------------------------------------------------------------------------
# half-plane
# ----------------------------------------------------------------------------


def in_half_plane(p, alpha=0) -> bool:
    """Whether every root of ``p`` has ``Re s < -alpha`` (exact).

    Examples
    --------
    ``(s + 1)^2`` has its roots at ``-1``:

    >>> in_half_plane([1, 2, 1], 0.999), in_half_plane([1, 2, 1], 1)
    (True, False)
    """
    return hurwitz_exact(int_shift(integer_coefficients(exact_polynomial("p", p)), exact_number("alpha", alpha)))


def segment_in_half_plane(p0, p1, alpha=0) -> bool:
    """Whether every member of ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, has all
    roots in ``Re s < -alpha`` (exact: the Bialas test after the Taylor shift).

    The nominal degree is the larger end's; an end of lower degree or with a
    leading coefficient of the other sign puts a root at infinity: ``False``.

    Examples
    --------
    >>> segment_in_half_plane([1, 2, 1], [1, -2, 1])
    False
    >>> segment_in_half_plane([4, 4, 1], [1, 2, 1], Fraction(9, 10))
    True
    """
    alpha = exact_number("alpha", alpha)
    pair = pair_ints(p0, p1)
    if pair is None:
        return False
    a, b = (int_shift(x, alpha) for x in pair)
    return segment_is_stable_exact([Fraction(c) for c in a], [Fraction(c) for c in b])


# ----------------------------------------------------------------------------
# damping sector
# ----------------------------------------------------------------------------


@functools.lru_cache(maxsize=128)
def sector_tables(n: int, zeta2: Fraction):
    """Integer tables for degree ``n`` and ``zeta^2 = a / D``, ``E = D - a``
    (``kappa^2 = a / E``, ``B = 1 / kappa^2 = E / a``).

    ``T[i][l] = E^n Re[(1 + j kappa)^i (1 - j kappa)^l]`` so that
    ``E^n h_k = sum_(i + l = k) c_i c_l T[i][l]``; ``rho[i] = a^n Re(w^i)`` and
    ``iota[i] = a^n Im(w^i) / beta`` for ``w = -1 + j beta``, ``beta^2 = B``."""
    a, D = zeta2.numerator, zeta2.denominator
    E = D - a
    T = []
    for i in range(n + 1):
        row = []
        for l in range(n + 1):
            m, d = min(i, l), abs(i - l)
            row.append(D**m * sum(comb(d, 2 * s) * (-1) ** s * a**s * E ** (n - m - s) for s in range(d // 2 + 1)))
        T.append(row)
    rho, iota = [], []
    if a:
        for i in range(n + 1):
            rho.append(sum(comb(i, 2 * s) * (-1) ** (i + s) * E**s * a ** (n - s) for s in range(i // 2 + 1)))
            iota.append(sum(comb(i, 2 * s + 1) * (-1) ** (i - 1 + s) * E**s * a ** (n - s) for s in range((i + 1) // 2)))
    return T, E, rho, iota


def sector_h_ints(P: list[int], T) -> list[int]:
    n = len(P) - 1
    h = [0] * (2 * n + 1)
    for i, ci in enumerate(P):
        if ci:
            Ti = T[i]
            for l, cl in enumerate(P):
                if cl:
                    h[i + l] += ci * cl * Ti[l]
    return h


def ray_ints(P: list[int], rho, iota) -> tuple[list[int], list[int]]:
    return [c * r for c, r in zip(P, rho)], [c * t for c, t in zip(P, iota)]


def _zeta2(zeta2) -> Fraction:
    z = exact_number("zeta2", zeta2)
    if not 0 <= z < 1:
        raise SpecError("zeta2", f"expected 0 <= zeta^2 < 1, got {float(z)!r}")
    return z


def sector_polynomial(p, zeta2) -> list[Fraction]:
    """``h(s) = p((1 + j kappa) s) p((1 - j kappa) s)``, ``kappa^2 = zeta^2 / (1 - zeta^2)``, exactly.

    ``p`` has every root's damping ratio above ``zeta`` iff ``h`` is Hurwitz.

    Examples
    --------
    Math note, section 3.2 (``zeta = 1/2``):

    >>> [str(c) for c in sector_polynomial([1, Fraction(6, 5), 1], Fraction(1, 4))]
    ['1', '12/5', '244/75', '16/5', '16/9']
    """
    q = exact_polynomial("p", p)
    z = _zeta2(zeta2)
    n = len(q) - 1
    T, E, _, _ = sector_tables(n, z)
    h = [Fraction(0)] * (2 * n + 1)
    for i, ci in enumerate(q):
        for l, cl in enumerate(q):
            h[i + l] += ci * cl * T[i][l]
    return [x / Fraction(E) ** n for x in h]


def in_sector(p, zeta2) -> bool:
    """Whether every root ``s`` of ``p`` has damping ratio ``-Re s / |s| > zeta``
    (``zeta2 = zeta^2``; exact: the Hurwitz test of :func:`sector_polynomial`).

    Examples
    --------
    ``s^2 + 2 zeta_r s + 1`` has damping ratio ``zeta_r``:

    >>> in_sector([1, 1.2, 1], 0.25), in_sector([1, 0.8, 1], 0.25)
    (True, False)
    """
    z = _zeta2(zeta2)
    P = integer_coefficients(exact_polynomial("p", p))
    return hurwitz_exact(sector_h_ints(P, sector_tables(len(P) - 1, z)[0]))


def _sector_edge_roots(Ra, Ia, Rb, Ib):
    """The positive roots of ``W = I_a R_b - I_b R_a`` (as RealRoot) and ``V``;
    ``None`` when ``W`` vanishes identically."""
    W = trim([x - y for x, y in zip(int_multiply(Ia, Rb), int_multiply(Ib, Ra))])
    while W and W[0] == 0:
        W = W[1:]
    if not W:
        return None, None
    V = [x + y for x, y in zip(int_multiply(Ra, Rb), int_multiply(Ia, Ib))]
    if len(W) == 1:
        return [], V
    Wsq = rr.squarefree_int(W)
    roots = [rr.RealRoot(Wsq, lo, hi) for lo, hi in rr.isolate_real_roots(Wsq, positive_only=True) if hi > 0]
    return roots, V


def sector_edge_exact(Ra, Ia, Rb, Ib) -> bool:
    """Both ends in the sector: whether no member touches the boundary ray."""
    roots, V = _sector_edge_roots(Ra, Ia, Rb, Ib)
    if roots is None:
        # P_a, P_b parallel on the whole ray and never 0: V keeps the sign of V(0) = c0_a c0_b > 0.
        return True
    return all(sign_at_root(V, r) > 0 for r in roots)


def sector_crossing_ls(Ra, Ia, Rb, Ib) -> list[float]:
    """The ``l`` in ``(0, 1)`` where a member has a root on the boundary ray (floats)."""
    roots, V = _sector_edge_roots(Ra, Ia, Rb, Ib)
    out = []
    for r in roots or []:
        if sign_at_root(V, r) < 0:
            r.refine()
            x = r.lo if r.lo == r.hi else (r.lo + r.hi) / 2
            ra, rb = eval_int(Ra, x), eval_int(Rb, x)
            ia, ib = eval_int(Ia, x), eval_int(Ib, x)
            if abs(ra - rb) >= abs(ia - ib):
                out.append(float(ra / (ra - rb)))
            else:
                out.append(float(ia / (ia - ib)))
    return sorted(out)


def segment_in_sector(p0, p1, zeta2) -> bool:
    """Whether every member of ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, has every
    root's damping ratio above ``zeta`` (``zeta2 = zeta^2``), exactly.

    Both ends by :func:`in_sector`; then no member may have a root on the
    boundary ray: the positive roots of ``W = I_0 R_1 - I_1 R_0`` are isolated
    exactly and the sign of ``V = R_0 R_1 + I_0 I_1`` is decided at each.

    Examples
    --------
    Math note, section 3.2: both ends are in the ``zeta = 1/2`` sector, the
    members for ``l`` in ``(0.062946, 0.561523)`` are not:

    >>> segment_in_sector([1, 3, 2, 1], [7, 8, 4, 1], Fraction(1, 4))
    False
    >>> segment_in_sector([1, 3, 2, 1], [7, 8, 4, 1], Fraction(1, 100))
    True
    """
    z = _zeta2(zeta2)
    pair = pair_ints(p0, p1)
    if pair is None:
        return False
    if z == 0:
        return segment_is_stable_exact([Fraction(c) for c in pair[0]], [Fraction(c) for c in pair[1]])
    T, _, rho, iota = sector_tables(len(pair[0]) - 1, z)
    if not all(hurwitz_exact(sector_h_ints(P, T)) for P in pair):
        return False
    return sector_edge_exact(*ray_ints(pair[0], rho, iota), *ray_ints(pair[1], rho, iota))


def sector_crossings(p0, p1, zeta2) -> list[float]:
    """The parameters ``l`` in ``(0, 1)`` at which the member ``(1 - l) p0 + l p1``
    has a root on the boundary of the ``zeta`` sector (``zeta2 = zeta^2 > 0``),
    away from the origin; sorted floats from exactly isolated crossings.

    Examples
    --------
    Math note, section 3.2:

    >>> [round(l, 6) for l in sector_crossings([1, 3, 2, 1], [7, 8, 4, 1], Fraction(1, 4))]
    [0.062946, 0.561523]
    """
    z = _zeta2(zeta2)
    if z == 0:
        raise SpecError("zeta2", "the crossings are defined for zeta^2 > 0 (use a half-plane test for 0)")
    pair = pair_ints(p0, p1)
    if pair is None:
        raise SpecError("p1", "the ends must have the same degree and leading coefficients of one sign")
    _, _, rho, iota = sector_tables(len(pair[0]) - 1, z)
    return sector_crossing_ls(*ray_ints(pair[0], rho, iota), *ray_ints(pair[1], rho, iota))


# ----------------------------------------------------------------------------
# disc
# ----------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _bilinear(n: int) -> tuple[tuple[int, ...], ...]:
    cols = []
    for k in range(n + 1):
        col = [1]
        for _ in range(k):
            col = int_multiply(col, [1, 1])
        for _ in range(n - k):
            col = int_multiply(col, [1, -1])
        cols.append(col)
    return tuple(tuple(cols[k][j] for k in range(n + 1)) for j in range(n + 1))


def bilinear_matrix(n: int) -> list[list[int]]:
    """``M[j][k] = [s^j] (1 + s)^k (1 - s)^(n - k)``: ``g = M a`` is
    ``(1 - s)^n f((1 + s) / (1 - s))`` for ``f = sum a_k z^k``.

    Examples
    --------
    >>> bilinear_matrix(2)
    [[1, 1, 1], [-2, 0, 2], [1, -1, 1]]
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise SpecError("n", f"expected a degree >= 0, got {n!r}")
    return [list(r) for r in _bilinear(int(n))]


def disc_map(P: list[int], radius: Fraction) -> list[int]:
    n = len(P) - 1
    num, den = radius.numerator, radius.denominator
    if num != 1 or den != 1:
        P = [c * num**k * den ** (n - k) for k, c in enumerate(P)]
    M = _bilinear(n)
    return [sum(m * c for m, c in zip(row, P) if c) for row in M]


def schur_to_hurwitz(a) -> list[Fraction]:
    """``g = M a`` (:func:`bilinear_matrix`), with the nominal degree ``n = len(a) - 1``.

    ``f`` is Schur iff ``g`` is Hurwitz of degree ``n``; ``g(0) = f(1)`` and
    ``g_n = (-1)^n f(-1)`` (zero when ``f`` has a root at ``-1``).

    Examples
    --------
    >>> [int(c) for c in schur_to_hurwitz([0, 0, 1])]  # z^2 -> (1 + s)^2
    [1, 2, 1]
    """
    q = exact_coefficients("a", a)
    M = _bilinear(len(q) - 1)
    return [sum(m * c for m, c in zip(row, q)) for row in M]


def is_schur(a, radius=1) -> bool:
    """Whether every root of ``f(z) = sum a_k z^k`` has ``|z| < radius`` (exact).

    The bilinear map of ``f(radius z)`` must be Hurwitz of full degree.

    Examples
    --------
    >>> is_schur([0.25, 0, 1]), is_schur([1, 0, 1]), is_schur([-4, 0, 1], 2.5)
    (True, False, True)
    """
    r = exact_number("radius", radius)
    if not r > 0:
        raise SpecError("radius", f"expected a radius > 0, got {float(r)!r}")
    g = disc_map(integer_coefficients(exact_polynomial("a", a)), r)
    return g[-1] != 0 and hurwitz_exact(g)


def segment_is_schur(a0, a1, radius=1) -> bool:
    """Whether every member of ``(1 - l) a0 + l a1``, ``0 <= l <= 1``, has all roots
    in ``|z| < radius`` (exact).

    Both ends are mapped by :func:`schur_to_hurwitz` (after ``z -> radius z``);
    ``(-1)^n f_l(-1)`` is affine in ``l``, so its sign is checked at both ends
    (a sign change puts a root at ``z = -1``), then the exact Hurwitz segment
    test decides.

    Examples
    --------
    Math note, section 3.3 (b): the corners are Schur, the edge ``a1 = -0.127`` is not:

    >>> f = lambda a4: [-0.028, -0.127, -0.118, 0.868, a4, 1]
    >>> is_schur(f(0.012)), is_schur(f(0.404)), segment_is_schur(f(0.012), f(0.404))
    (True, True, False)
    """
    r = exact_number("radius", radius)
    if not r > 0:
        raise SpecError("radius", f"expected a radius > 0, got {float(r)!r}")
    pair = pair_ints(a0, a1)
    if pair is None:
        return False
    g0, g1 = (disc_map(x, r) for x in pair)
    if g0[-1] == 0 or g1[-1] == 0 or (g0[-1] > 0) != (g1[-1] > 0):
        return False
    return segment_is_stable_exact([Fraction(c) for c in g0], [Fraction(c) for c in g1])


# ----------------------------------------------------------------------------
# dispatch
# ----------------------------------------------------------------------------


def in_region(p, region: Region) -> bool:
    """Whether every root of ``p`` lies in the open ``region`` (exact).

    Examples
    --------
    >>> in_region([1, 0.8, 1], damping_sector(0.25)), in_region([0.25, 0, 1], disc())
    (False, True)
    """
    region = as_region(region)
    if region.kind == "half-plane":
        return in_half_plane(p, region.value)
    if region.kind == "sector":
        return in_sector(p, region.value)
    return is_schur(p, region.value)


def segment_in_region(p0, p1, region: Region) -> bool:
    """Whether every member of ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, lies in ``region`` (exact).

    Examples
    --------
    >>> segment_in_region([1, 3, 2, 1], [7, 8, 4, 1], damping_sector(Fraction(1, 4)))
    False
    """
    region = as_region(region)
    if region.kind == "half-plane":
        return segment_in_half_plane(p0, p1, region.value)
    if region.kind == "sector":
        return segment_in_sector(p0, p1, region.value)
    return segment_is_schur(p0, p1, region.value)
