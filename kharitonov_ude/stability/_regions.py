"""Exact root-region tests: shifted half-plane, damping sector and disc.

A polynomial is *in* a region when all its roots lie in that open region.
Three regions, all simply connected, so the edge theorem (Bartlett, Hollot &
Lin 1988) applies: a polytope of polynomials of constant degree (given by its
corners and edges) has all roots in the region iff every edge does.

* **Shifted half-plane** ``Re s < -alpha``: ``p`` is in it iff ``p(s - alpha)``
  is Hurwitz; the Taylor shift is linear in the coefficients, so segments map
  to segments and the Hurwitz segment test (Bialas 1985) applies.
* **Damping sector** ``|arg(-s)| < theta``, i.e. every root has damping ratio
  ``-Re s / |s| > zeta`` with ``zeta = cos theta``.  Point test: with
  ``kappa^2 = zeta^2 / (1 - zeta^2)``, ``p`` is in the sector iff
  ``h(s) = p((1 + j kappa) s) p((1 - j kappa) s)`` is Hurwitz; ``h`` is real
  and rational in ``zeta^2``.  Segment test: ``h`` is quadratic in the
  coefficients, so segments do not stay segments; instead a member of
  ``(1 - l) p_a + l p_b`` leaves the sector only through the boundary ray
  ``s = u (-1 + j / kappa)``, ``u >= 0`` (or its mirror image).  Writing
  ``p(u (-1 + j / kappa)) = R(u) + j I(u) / kappa`` (``R``, ``I`` polynomials
  in ``u`` with coefficients rational in ``zeta^2``), a member vanishes there
  iff the vectors ``(R_a, I_a)`` and ``(R_b, I_b)`` are antiparallel at ``u``:
  ``W = I_a R_b - I_b R_a = 0`` and ``V = R_a R_b + I_a I_b < 0``.  With both
  ends in the sector, the segment is iff no positive root of ``W`` has
  ``V < 0``: exact root isolation of ``W`` and the exact sign of ``V`` there.
  This is the resultant ``Res_u(R_a + l (R_b - R_a), I_a + l (I_b - I_a))`` of
  the math note, parametrised by ``u`` instead of ``l``.
* **Disc** ``|z| < r``: ``f(r z)`` is Schur iff ``g = M a`` is Hurwitz of the
  nominal degree ``n``, ``M[j][k] = [s^j] (1 + s)^k (1 - s)^(n - k)``, the
  bilinear map ``z = (1 + s) / (1 - s)``; ``g_n = (-1)^n f(-1)``.  Linear, so
  segments map to segments.

The polytope functions try floats first (Routh, Bialas, float roots of
``W``, each with a confidence margin, on coefficients computed exactly and
rounded once) and decide exactly whatever is in doubt.  The extreme values
(:func:`smallest_damping_ratio`, :func:`largest_root_modulus`,
:func:`largest_real_part`) bisect on the region's parameter with these exact
tests; an item that passes at a parameter where the family fails passes at
every later (easier) parameter, so after the first failing test only the
failing corners and edges are tested again.

Coefficients are lowest power first; exact inputs (``int``, ``Fraction``)
stay exact and floats are taken as the rationals they represent.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from math import comb

import numpy as np

from .._errors import SpecError
from ..exact import _realroots as rr
from ._oneparam import affine_family, exact_coefficients, exact_number
from ._routh import hurwitz_exact, hurwitz_float_verdicts
from ._segments import bialas_float, segment_is_stable_exact

__all__ = [
    "int_shift",
    "rows_to_float",
    "shift_polynomial",
    "Region",
    "half_plane",
    "damping_sector",
    "disc",
    "in_half_plane",
    "segment_in_half_plane",
    "sector_polynomial",
    "in_sector",
    "segment_in_sector",
    "sector_crossings",
    "bilinear_matrix",
    "schur_to_hurwitz",
    "is_schur",
    "segment_is_schur",
    "in_region",
    "segment_in_region",
    "RegionWitness",
    "family_in_region",
    "region_witness",
    "Extreme",
    "smallest_damping_ratio",
    "largest_root_modulus",
    "largest_real_part",
]

_EPS = float(np.finfo(float).eps)

#: A float root ``u`` of ``W`` with ``|Im u| <= ROOT_REAL_TOL |u|`` may be real and is examined.
ROOT_REAL_TOL = 1e-3

#: Relative accuracy of the bisections of the extreme values.
EXTREME_RTOL = 1e-9


# ----------------------------------------------------------------------------
# integer helpers
# ----------------------------------------------------------------------------


def _lcm_den(values) -> int:
    den = 1
    for x in values:
        d = x.denominator
        den = den * d // math.gcd(den, d)
    return den


def _trim(p: list) -> list:
    p = list(p)
    while p and p[-1] == 0:
        p.pop()
    return p


def _conv(a: list[int], b: list[int]) -> list[int]:
    out = [0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        if x:
            for j, y in enumerate(b):
                if y:
                    out[i + j] += x * y
    return out


def _eval_int(p: list[int], x: Fraction) -> Fraction:
    v = Fraction(0)
    for c in reversed(p):
        v = v * x + c
    return v


def _variations(p) -> int:
    last, count = 0, 0
    for c in p:
        if c:
            s = 1 if c > 0 else -1
            if last and s != last:
                count += 1
            last = s
    return count


def _no_root_in(q: list[int], lo: Fraction, hi: Fraction) -> bool:
    """True only if ``q`` certainly has no root in ``[lo, hi]`` (``lo < hi``):
    no sign variation in ``(1 + t)^d q((lo + hi t) / (1 + t))`` (Descartes)."""
    if rr.sign_at(q, lo) == 0 or rr.sign_at(q, hi) == 0:
        return False
    den = lo.denominator * hi.denominator // math.gcd(lo.denominator, hi.denominator)
    A, B = int(lo * den), int(hi * den)
    d = len(q) - 1
    total = [0] * (d + 1)
    lin = [1]  # (A + B t)^i
    ones = [[1]]  # (1 + t)^j for j = 0..d
    for _ in range(d):
        ones.append(_conv(ones[-1], [1, 1]))
    for i, c in enumerate(q):
        if c:
            term = _conv(lin, ones[d - i])
            w = c * den ** (d - i)
            for k, t in enumerate(term):
                total[k] += w * t
        lin = _conv(lin, [A, B])
    return _variations(total) == 0


def _sign_at_root(q: list[int], root: rr.RealRoot) -> int:
    """Exact sign of the integer polynomial ``q`` at the real algebraic number ``root``
    (refines the root's interval)."""
    if root.lo == root.hi:
        return rr.sign_at(q, root.lo)
    g = rr.gcd_int(root.poly, q)
    if len(g) > 1 and rr.sign_at(g, root.lo) * rr.sign_at(g, root.hi) < 0:
        return 0  # g divides the square-free poly: its root in (lo, hi) is ours
    while True:
        if root.lo == root.hi:
            return rr.sign_at(q, root.lo)
        if _no_root_in(q, root.lo, root.hi):
            return rr.sign_at(q, root.lo)
        root.bisect()


def _dyadic(x, resolution: float) -> Fraction:
    """A dyadic rational within ``resolution`` of ``x``, with few bits (the exact
    arithmetic of the tests stays small)."""
    k = max(0, 1 - math.floor(math.log2(resolution)))
    return Fraction(round(Fraction(x) * 2**k), 2**k)


def _float_rows(rows: list[list[int]]):
    """Each integer row divided by a power of two so that its largest entry is
    about 1, correctly rounded (a positive factor per row changes no region
    verdict); and whether every non-zero entry stayed a normal float."""
    m = len(rows[0]) if rows else 0
    out = np.empty((len(rows), m))
    lossless = np.ones(len(rows), dtype=bool)
    tiny = 2.0**-1000
    for r, row in enumerate(rows):
        d = 1 << max(abs(c) for c in row).bit_length()
        vals = [c / d for c in row]
        out[r] = vals
        if any(c and abs(v) < tiny for c, v in zip(row, vals)):
            lossless[r] = False
    return out, lossless


# ----------------------------------------------------------------------------
# the Taylor shift (shared with the decay rate of analysis/_margins.py)
# ----------------------------------------------------------------------------


def int_shift(P: list[int], alpha: Fraction) -> list[int]:
    """Integer coefficients of ``c p(s - alpha)`` in the variable ``x = d s``.

    ``alpha = a / d`` (lowest terms), ``c = d^m > 0``: ``R(x) = P'(x - a)`` with
    ``P'_i = P_i d^(m - i)``.  ``R`` is Hurwitz iff ``p(s - alpha)`` is (the roots
    only scale by ``d``), and the map is linear, so segments stay segments.
    For a dyadic ``alpha = a / 2^k`` the ``P'_i`` are shifts ``P_i << k (m - i)``.

    Examples
    --------
    ``(s + 1)^2`` shifted by ``alpha = 1/2`` is ``(s + 1/2)^2``; in ``x = 2 s``
    that is ``(x + 1)^2``:

    >>> int_shift([1, 2, 1], Fraction(1, 2))
    [1, 2, 1]
    """
    a, den = alpha.numerator, alpha.denominator
    m = len(P) - 1
    if den & (den - 1) == 0:
        k = den.bit_length() - 1
        R = [c << (k * (m - i)) for i, c in enumerate(P)]
    else:
        R = [c * den ** (m - i) for i, c in enumerate(P)]
    shift = -a
    for i in range(m):
        for j in range(m - 1, i - 1, -1):
            R[j] += shift * R[j + 1]
    return R


def rows_to_float(rows: list[list[int]], k: int):
    """Correctly rounded floats of the coefficients of ``p(s - alpha)`` (up to
    a positive factor) from the rows of :func:`int_shift` with
    ``alpha = a / 2^k``: ``R_i / 2^(k (m - i))`` (int true division rounds
    once), all rows scaled by one common power of two; and whether each row
    converted without underflow.

    Examples
    --------
    >>> S, ok = rows_to_float([int_shift([1, 2, 1], Fraction(1, 2))], 1)
    >>> (S[0] / S[0, -1]).tolist(), ok.tolist()
    ([0.25, 1.0, 1.0], [True])
    """
    m = len(rows[0]) - 1
    top = max(max(abs(c).bit_length() - k * (m - i) for i, c in enumerate(r)) for r in rows)
    out = np.empty((len(rows), m + 1))
    for r, row in enumerate(rows):
        for i, c in enumerate(row):
            e = k * (m - i) + top  # scale the largest to about 1: no overflow
            out[r, i] = c / (1 << e) if e >= 0 else float(c << -e)
    exact_zero = np.array([[c == 0 for c in row] for row in rows])
    lossless = ~np.any((out == 0) & ~exact_zero, axis=1)
    return out, lossless


def shift_polynomial(p, alpha) -> list[Fraction]:
    """The exact coefficients of ``q(s) = p(s - alpha)`` (lowest power first).

    ``p`` has all roots in ``Re s < -alpha`` iff ``q`` is Hurwitz;
    ``q_k = sum_(i >= k) C(i, k) (-alpha)^(i - k) p_i``.

    Examples
    --------
    ``(s + 1)^3`` shifted by ``1/2`` is ``(s + 1/2)^3`` (math note, section 3.1):

    >>> [str(c) for c in shift_polynomial([1, 3, 3, 1], Fraction(1, 2))]
    ['1/8', '3/4', '3/2', '1']
    """
    q = exact_coefficients("p", p)
    t = -exact_number("alpha", alpha)
    m = len(q) - 1
    for i in range(m):
        for j in range(m - 1, i - 1, -1):
            q[j] += t * q[j + 1]
    return q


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


def _region(region) -> Region:
    if not isinstance(region, Region):
        raise SpecError("region", f"expected a Region (half_plane, damping_sector, disc), got {type(region).__name__}")
    return region


# ----------------------------------------------------------------------------
# exact polynomials from user input
# ----------------------------------------------------------------------------


def _one(field: str, p) -> list[Fraction]:
    q = _trim(exact_coefficients(field, p))
    if not q:
        raise SpecError(field, "the zero polynomial has no roots to locate")
    return q


def _pair_ints(p0, p1):
    """Both ends as integers with one common positive factor (so ``l`` keeps its
    meaning), padded to the nominal degree; ``None`` when a member has a root at
    infinity (an end's leading coefficient zero, or of the other sign)."""
    a, b = _one("p0", p0), _one("p1", p1)
    n = max(len(a), len(b)) - 1
    a += [Fraction(0)] * (n + 1 - len(a))
    b += [Fraction(0)] * (n + 1 - len(b))
    if a[n] == 0 or b[n] == 0 or (a[n] > 0) != (b[n] > 0):
        return None
    den = _lcm_den(a + b)
    sign = 1 if a[n] > 0 else -1
    return [int(x * den) * sign for x in a], [int(x * den) * sign for x in b]


def _ints(p: list[Fraction]) -> list[int]:
    den = _lcm_den(p)
    sign = 1 if p[-1] > 0 else -1
    return [int(x * den) * sign for x in p]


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
    return hurwitz_exact(int_shift(_ints(_one("p", p)), exact_number("alpha", alpha)))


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
    pair = _pair_ints(p0, p1)
    if pair is None:
        return False
    a, b = (int_shift(x, alpha) for x in pair)
    return segment_is_stable_exact([Fraction(c) for c in a], [Fraction(c) for c in b])


# ----------------------------------------------------------------------------
# damping sector
# ----------------------------------------------------------------------------


@functools.lru_cache(maxsize=128)
def _sector_tables(n: int, zeta2: Fraction):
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


def _h_ints(P: list[int], T) -> list[int]:
    n = len(P) - 1
    h = [0] * (2 * n + 1)
    for i, ci in enumerate(P):
        if ci:
            Ti = T[i]
            for l, cl in enumerate(P):
                if cl:
                    h[i + l] += ci * cl * Ti[l]
    return h


def _ray_ints(P: list[int], rho, iota) -> tuple[list[int], list[int]]:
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
    q = _one("p", p)
    z = _zeta2(zeta2)
    n = len(q) - 1
    T, E, _, _ = _sector_tables(n, z)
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
    P = _ints(_one("p", p))
    return hurwitz_exact(_h_ints(P, _sector_tables(len(P) - 1, z)[0]))


def _sector_edge_roots(Ra, Ia, Rb, Ib):
    """The positive roots of ``W = I_a R_b - I_b R_a`` (as RealRoot) and ``V``;
    ``None`` when ``W`` vanishes identically."""
    W = _trim([x - y for x, y in zip(_conv(Ia, Rb), _conv(Ib, Ra))])
    while W and W[0] == 0:
        W = W[1:]
    if not W:
        return None, None
    V = [x + y for x, y in zip(_conv(Ra, Rb), _conv(Ia, Ib))]
    if len(W) == 1:
        return [], V
    Wsq = rr.squarefree_int(W)
    roots = [rr.RealRoot(Wsq, lo, hi) for lo, hi in rr.isolate_real_roots(Wsq, positive_only=True) if hi > 0]
    return roots, V


def _sector_edge_exact(Ra, Ia, Rb, Ib) -> bool:
    """Both ends in the sector: whether no member touches the boundary ray."""
    roots, V = _sector_edge_roots(Ra, Ia, Rb, Ib)
    if roots is None:
        # P_a, P_b parallel on the whole ray and never 0: V keeps the sign of V(0) = c0_a c0_b > 0.
        return True
    return all(_sign_at_root(V, r) > 0 for r in roots)


def _crossing_ls(Ra, Ia, Rb, Ib) -> list[float]:
    """The ``l`` in ``(0, 1)`` where a member has a root on the boundary ray (floats)."""
    roots, V = _sector_edge_roots(Ra, Ia, Rb, Ib)
    out = []
    for r in roots or []:
        if _sign_at_root(V, r) < 0:
            r.refine()
            x = r.lo if r.lo == r.hi else (r.lo + r.hi) / 2
            ra, rb = _eval_int(Ra, x), _eval_int(Rb, x)
            ia, ib = _eval_int(Ia, x), _eval_int(Ib, x)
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
    pair = _pair_ints(p0, p1)
    if pair is None:
        return False
    if z == 0:
        return segment_is_stable_exact([Fraction(c) for c in pair[0]], [Fraction(c) for c in pair[1]])
    T, _, rho, iota = _sector_tables(len(pair[0]) - 1, z)
    if not all(hurwitz_exact(_h_ints(P, T)) for P in pair):
        return False
    return _sector_edge_exact(*_ray_ints(pair[0], rho, iota), *_ray_ints(pair[1], rho, iota))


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
    pair = _pair_ints(p0, p1)
    if pair is None:
        raise SpecError("p1", "the ends must have the same degree and leading coefficients of one sign")
    _, _, rho, iota = _sector_tables(len(pair[0]) - 1, z)
    return _crossing_ls(*_ray_ints(pair[0], rho, iota), *_ray_ints(pair[1], rho, iota))


# ----------------------------------------------------------------------------
# disc
# ----------------------------------------------------------------------------


@functools.lru_cache(maxsize=32)
def _bilinear(n: int) -> tuple[tuple[int, ...], ...]:
    cols = []
    for k in range(n + 1):
        col = [1]
        for _ in range(k):
            col = _conv(col, [1, 1])
        for _ in range(n - k):
            col = _conv(col, [1, -1])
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


def _disc_map(P: list[int], radius: Fraction) -> list[int]:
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
    g = _disc_map(_ints(_one("a", a)), r)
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
    pair = _pair_ints(a0, a1)
    if pair is None:
        return False
    g0, g1 = (_disc_map(x, r) for x in pair)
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
    region = _region(region)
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
    region = _region(region)
    if region.kind == "half-plane":
        return segment_in_half_plane(p0, p1, region.value)
    if region.kind == "sector":
        return segment_in_sector(p0, p1, region.value)
    return segment_is_schur(p0, p1, region.value)


# ----------------------------------------------------------------------------
# float roots
# ----------------------------------------------------------------------------


def _roots_batch(C) -> np.ndarray:
    """Roots of each row (lowest power first, leading coefficient non-zero),
    shape ``(N, m)``; NaN rows where the float computation fails.  Each row is
    balanced by an exact ``s = 2^k x`` first."""
    C = np.atleast_2d(np.asarray(C, dtype=float))
    N, m = C.shape[0], C.shape[1] - 1
    out = np.full((N, max(m, 0)), np.nan + 0j)
    if m <= 0 or N == 0:
        return out
    with np.errstate(all="ignore"):
        lead, c0 = C[:, -1], C[:, 0]
        ok = np.all(np.isfinite(C), axis=1) & (lead != 0)
        safe_lead = np.where(ok, lead, 1.0)
        low = np.where(c0 != 0, c0, safe_lead)
        k = np.rint((np.frexp(low)[1] - np.frexp(safe_lead)[1]) / m).astype(np.int64)
        k = np.clip(k, -1000, 1000)
        z = np.ldexp(np.where(ok[:, None], C, 1.0), np.clip(k[:, None] * np.arange(m + 1), -2000, 2000).astype(np.int32))
        z /= np.max(np.abs(z), axis=1, keepdims=True)
        ok &= np.all(np.isfinite(z), axis=1) & (z[:, -1] != 0)
        if not ok.any():
            return out
        zr = z[ok][:, ::-1]
        comp = np.zeros((zr.shape[0], m, m))
        if m > 1:
            comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        comp[:, 0, :] = -zr[:, 1:] / zr[:, :1]
        roots = np.linalg.eigvals(comp)
        out[ok] = roots * np.ldexp(1.0, k[ok].astype(np.int32))[:, None]
    return out


def _damping(roots: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        mod = np.abs(roots)
        d = np.where(mod > 0, -roots.real / np.where(mod > 0, mod, 1.0), 0.0)
    return np.min(d, axis=-1)


_METRICS = {
    # name: (function of the roots, +1 to maximise / -1 to minimise)
    "damping_ratio": (_damping, -1),
    "spectral_radius": (lambda r: np.max(np.abs(r), axis=-1), 1),
    "spectral_abscissa": (lambda r: np.max(r.real, axis=-1), 1),
}


def _metric(name: str, rows) -> np.ndarray:
    f, _ = _METRICS[name]
    r = _roots_batch(rows)
    with np.errstate(all="ignore"):
        v = f(r)
    return np.where(np.all(np.isfinite(r), axis=1), v, np.nan)


# ----------------------------------------------------------------------------
# polytopes
# ----------------------------------------------------------------------------


@dataclass
class _Polytope:
    fracs: list[list[Fraction]]
    ints: list[list[int]]  # the corners times one common positive (or negative) integer, leads > 0
    floats: np.ndarray  # the corners as floats (for sampling and refinement only)
    edges: np.ndarray  # (E, 2) corner indices
    n: int


def _polytope(corners, edges) -> _Polytope:
    if isinstance(corners, (str, bytes)) or not hasattr(corners, "__len__") or len(corners) == 0:
        raise SpecError("corners", "expected a non-empty list of corner polynomials (coefficient lists)")
    fracs = [_trim(exact_coefficients(f"corners[{i}]", c)) for i, c in enumerate(corners)]
    n = len(fracs[0]) - 1
    for i, f in enumerate(fracs):
        if len(f) - 1 != n:
            raise SpecError(f"corners[{i}]", f"degree {len(f) - 1}, but corners[0] has degree {n}: all corners need one degree")
    if n < 1:
        raise SpecError("corners", "degree 0: the polynomials have no roots")
    sign = 1 if fracs[0][n] > 0 else -1
    for i, f in enumerate(fracs):
        if (f[n] > 0) != (sign > 0):
            raise SpecError(
                f"corners[{i}]", "leading coefficient of the other sign than corners[0]'s: the degree is not constant")
    den = _lcm_den(x for f in fracs for x in f)
    ints = [[int(x * den) * sign for x in f] for f in fracs]
    if edges is None:
        edges = []
    try:
        E = np.asarray(edges, dtype=object)
        if E.size == 0:
            E = np.zeros((0, 2), dtype=np.int64)
        if E.ndim != 2 or E.shape[1] != 2:
            raise ValueError
        if any(isinstance(x, bool) or not isinstance(x, (int, np.integer)) for x in E.ravel()):
            raise ValueError
        E = E.astype(np.int64)
    except (ValueError, TypeError):
        raise SpecError("edges", "expected a list of pairs of corner indices (integers)") from None
    if E.size and (E.min() < 0 or E.max() >= len(fracs)):
        raise SpecError("edges", f"corner index out of range 0..{len(fracs) - 1}")
    if E.size and np.any(E[:, 0] == E[:, 1]):
        j = int(np.flatnonzero(E[:, 0] == E[:, 1])[0])
        raise SpecError(f"edges[{j}]", "an edge joins two different corners")
    with np.errstate(all="ignore"):
        floats = np.array([[float(x) for x in f] for f in fracs])
    return _Polytope(fracs, ints, floats, E.reshape(-1, 2), n)


class _Linear:
    """Region tests of a polytope's corners and edges for a region that maps
    polynomials linearly to Hurwitz problems (half-plane, disc)."""

    def __init__(self, poly: _Polytope, region: Region):
        self.poly, self.region = poly, region
        if region.kind == "disc":
            self._map = lambda P: _disc_map(P, region.value)
        else:
            alpha = region.value if region.kind == "half-plane" else Fraction(0)
            self._map = lambda P: int_shift(P, alpha)
        self._rows: dict[int, list[int]] = {}
        self._flt: dict[int, tuple[np.ndarray, bool]] = {}

    def rows(self, i: int) -> list[int]:
        r = self._rows.get(i)
        if r is None:
            r = self._rows[i] = self._map(self.poly.ints[i])
        return r

    def _floats(self, idx) -> tuple[np.ndarray, np.ndarray]:
        missing = [int(i) for i in dict.fromkeys(idx.tolist()) if i not in self._flt]
        if missing:
            F, ok = _float_rows([self.rows(i) for i in missing])
            for j, i in enumerate(missing):
                self._flt[i] = (F[j], bool(ok[j]))
        F = np.array([self._flt[int(i)][0] for i in idx]).reshape(len(idx), -1)
        ok = np.array([self._flt[int(i)][1] for i in idx], dtype=bool)
        return F, ok

    def corners(self, idx: np.ndarray) -> np.ndarray:
        out = np.zeros(len(idx), dtype=bool)
        lead = np.array([self.rows(int(i))[-1] > 0 for i in idx], dtype=bool)
        sel = np.flatnonzero(lead)
        if sel.size:
            F, ok = self._floats(idx[sel])
            v, conf = hurwitz_float_verdicts(F)
            conf &= ok
            for j in np.flatnonzero(~conf):
                v[j] = hurwitz_exact(self.rows(int(idx[sel[j]])))
            out[sel] = v
        return out

    def edges_float(self, eidx: np.ndarray):
        E = self.poly.edges[eidx]
        F0, ok0 = self._floats(E[:, 0])
        F1, ok1 = self._floats(E[:, 1])
        stable, sure = bialas_float(F0, F1)
        return stable, sure & ok0 & ok1

    def edge_exact(self, e: int) -> bool:
        a, b = self.poly.edges[e]
        return segment_is_stable_exact([Fraction(c) for c in self.rows(int(a))], [Fraction(c) for c in self.rows(int(b))])

    def edge_candidates(self, e: int) -> list[float]:
        a, b = (int(x) for x in self.poly.edges[e])
        G0, G1 = self.rows(a), self.rows(b)
        fam = affine_family(G0, [y - x for x, y in zip(G0, G1)])
        out = []
        for f in fam.factors:
            for lo, hi in rr.isolate_real_roots(f):
                if hi > 0 and lo < 1:
                    out.append(float(rr.RealRoot(f, lo, hi)))
        return sorted(x for x in out if 0 < x < 1)


class _Sector:
    """Region tests of a polytope's corners and edges for the damping sector ``zeta2 > 0``."""

    def __init__(self, poly: _Polytope, region: Region):
        self.poly, self.region = poly, region
        self.T, _, self.rho, self.iota = _sector_tables(poly.n, region.value)
        self._h: dict[int, list[int]] = {}
        self._ray: dict[int, tuple[list[int], list[int]]] = {}
        self._hflt: dict[int, tuple[np.ndarray, bool]] = {}
        self._rflt: dict[int, tuple[np.ndarray, bool]] = {}

    def h(self, i: int) -> list[int]:
        r = self._h.get(i)
        if r is None:
            r = self._h[i] = _h_ints(self.poly.ints[i], self.T)
        return r

    def ray(self, i: int):
        r = self._ray.get(i)
        if r is None:
            r = self._ray[i] = _ray_ints(self.poly.ints[i], self.rho, self.iota)
        return r

    @staticmethod
    def _cached(cache, idx, make):
        missing = [int(i) for i in dict.fromkeys(idx.tolist()) if i not in cache]
        if missing:
            F, ok = _float_rows([make(i) for i in missing])
            for j, i in enumerate(missing):
                cache[i] = (F[j], bool(ok[j]))
        F = np.array([cache[int(i)][0] for i in idx]).reshape(len(idx), -1)
        ok = np.array([cache[int(i)][1] for i in idx], dtype=bool)
        return F, ok

    def corners(self, idx: np.ndarray) -> np.ndarray:
        if len(idx) == 0:
            return np.zeros(0, dtype=bool)
        F, ok = self._cached(self._hflt, idx, self.h)
        v, conf = hurwitz_float_verdicts(F)
        conf &= ok
        for j in np.flatnonzero(~conf):
            v[j] = hurwitz_exact(self.h(int(idx[j])))
        return v

    def edges_float(self, eidx: np.ndarray):
        E = self.poly.edges[eidx]
        n1 = self.poly.n + 1
        A, okA = self._cached(self._rflt, E[:, 0], lambda i: self.ray(i)[0] + self.ray(i)[1])
        B, okB = self._cached(self._rflt, E[:, 1], lambda i: self.ray(i)[0] + self.ray(i)[1])
        diffs = []
        for a, b in E.tolist():
            (Ra, Ia), (Rb, Ib) = self.ray(a), self.ray(b)
            diffs.append([y - x for x, y in zip(Ra, Rb)] + [y - x for x, y in zip(Ia, Ib)])
        Dd, okD = _float_rows(diffs) if diffs else (np.zeros((0, 2 * n1)), np.zeros(0, bool))
        return _sector_edges_float(A[:, :n1], A[:, n1:], B[:, :n1], B[:, n1:], Dd[:, :n1], Dd[:, n1:], okA & okB & okD)

    def edge_exact(self, e: int) -> bool:
        a, b = (int(x) for x in self.poly.edges[e])
        return _sector_edge_exact(*self.ray(a), *self.ray(b))

    def edge_candidates(self, e: int) -> list[float]:
        a, b = (int(x) for x in self.poly.edges[e])
        return _crossing_ls(*self.ray(a), *self.ray(b))


def _horner_scaled(C: np.ndarray, x: np.ndarray):
    """``C(x)`` for ``x <= 1`` and ``C(x) / x^n`` for ``x > 1`` (a positive factor,
    no overflow), with the matching sum of absolute terms."""
    rev = x > 1
    y = np.where(rev, 1.0 / np.where(rev, x, 1.0), x)
    coef = np.where(rev[:, None], C[:, ::-1], C)
    val = np.zeros(len(x))
    mag = np.zeros(len(x))
    for j in range(C.shape[1] - 1, -1, -1):
        val = val * y + coef[:, j]
        mag = mag * y + np.abs(coef[:, j])
    return val, mag


def _sector_edges_float(Ra, Ia, Rb, Ib, Rd, Id, lossless):
    """Float sector tests of edges whose ends are in the sector.

    ``(Ra, Ia)``, ``(Rb, Ib)`` are the ends' ray polynomials and ``(Rd, Id)``
    their difference (each pair scaled by its own positive factor, computed
    exactly and rounded once).  The float roots of ``W = I_a R_d - I_d R_a``
    (``= I_a R_b - I_b R_a``) that may be real and positive are examined: the
    vectors ``(R_a, I_a)``, ``(R_b, I_b)`` there are clearly parallel (no
    crossing) or clearly antiparallel at a clearly real, isolated root (a
    crossing); anything else leaves the edge in doubt.

    Returns ``(verdict, confident)``.
    """
    E, n1 = Ra.shape
    n = n1 - 1
    verdict = np.ones(E, dtype=bool)
    confident = lossless.copy()
    if E == 0 or n == 0:
        return verdict, confident
    W = np.zeros((E, 2 * n + 1))
    Wabs = np.zeros((E, 2 * n + 1))
    with np.errstate(all="ignore"):
        for i in range(n1):
            t1 = Ia[:, i : i + 1] * Rd
            t2 = Id[:, i : i + 1] * Ra
            W[:, i : i + n1] += t1 - t2
            Wabs[:, i : i + n1] += np.abs(t1) + np.abs(t2)
    # W_0 = 0 (I has no constant term) and W_2n = 0 (the leads cancel): drop them, and one factor u.
    W, Wabs = W[:, 1 : 2 * n], Wabs[:, 1 : 2 * n]
    has = np.abs(W) > 4 * (n1 + 2) * _EPS * Wabs
    nonzero = has.any(axis=1)
    confident &= nonzero  # W numerically zero: decide exactly
    K = W.shape[1]
    top = K - 1 - np.argmax(has[:, ::-1], axis=1)
    low = np.argmax(has, axis=1)  # negligible low terms only add roots near u = 0, where V > 0
    deg = np.where(nonzero, top - low, 0)
    work = confident & (deg > 0)
    for d in np.unique(deg[work]):
        rows = np.flatnonzero(work & (deg == d))
        coeffs = W[rows[:, None], low[rows][:, None] + np.arange(d + 1)[None, :]]
        u = _roots_batch(coeffs)
        finite = np.all(np.isfinite(u), axis=1)
        confident[rows[~finite]] = False
        rows, u = rows[finite], u[finite]
        if rows.size == 0:
            continue
        mod = np.abs(u)
        cand = (u.real > 0) & (np.abs(u.imag) <= ROOT_REAL_TOL * mod)
        if d > 1:
            gap = np.abs(u[:, :, None] - u[:, None, :]) + np.where(np.eye(d, dtype=bool), np.inf, 0.0)[None]
            isolated = gap.min(axis=2) > 1e-3 * mod
        else:
            isolated = np.ones_like(cand)
        surely_real = (u.imag == 0) & isolated
        gi, ri = np.nonzero(cand)
        if gi.size == 0:
            continue
        e = rows[gi]
        x = u.real[gi, ri]
        with np.errstate(all="ignore"):
            ra, ma = _horner_scaled(Ra[e], x)
            ia, na = _horner_scaled(Ia[e], x)
            rb, mb = _horner_scaled(Rb[e], x)
            ib, nb = _horner_scaled(Ib[e], x)
            pa, pb = np.hypot(ra, ia), np.hypot(rb, ib)
            tol = 4 * (n1 + 2) * _EPS
            good = (pa > 1e3 * tol * (ma + na)) & (pb > 1e3 * tol * (mb + nb)) & np.isfinite(pa * pb) & (pa * pb > 0)
            c = np.where(good, (ra * rb + ia * ib) / np.where(good, pa * pb, 1.0), 0.0)
        fine = good & (c > 0.5)
        cross = good & (c < -0.5) & surely_real[gi, ri]
        doubt = ~fine & ~cross
        confident[np.unique(e[doubt])] = False
        crossing = np.unique(e[cross])
        verdict[crossing] = False
        confident[crossing] = True
    return verdict, confident


def _evaluator(poly: _Polytope, region: Region):
    if region.kind == "sector" and region.value != 0:
        return _Sector(poly, region)
    return _Linear(poly, region)


def _step(ev, ac: np.ndarray, ae: np.ndarray):
    """Test the active corners and edges at one region.

    Returns ``(ok, corners_still_active, edges_still_active, failing)``: when
    the family fails, only the items that failed or were left undecided stay
    active (the others pass at every easier region); ``failing`` lists
    ``("corner", i)`` / ``("edge", e)``.
    """
    E = ev.poly.edges
    cv = ev.corners(ac)
    failing_c = ac[~cv]
    if failing_c.size:
        bad_end = np.isin(E[ae, 0], failing_c) | np.isin(E[ae, 1], failing_c)
    else:
        bad_end = np.zeros(len(ae), dtype=bool)
    test = ae[~bad_end]
    if test.size:
        v, conf = ev.edges_float(test)
    else:
        v = conf = np.zeros(0, dtype=bool)
    fail_e = test[conf & ~v]
    doubt = test[~conf]
    undecided = doubt
    if not failing_c.size and not fail_e.size:
        found = []
        for j, e in enumerate(doubt.tolist()):
            if not ev.edge_exact(e):
                found.append(e)
                undecided = doubt[j + 1 :]
                break
        else:
            return True, ac, ae, []
        fail_e = np.array(found, dtype=np.int64)
    failing = [("corner", int(i)) for i in failing_c] + [("edge", int(e)) for e in fail_e]
    new_ae = np.unique(np.concatenate([ae[bad_end], fail_e, undecided]).astype(np.int64))
    return False, failing_c, new_ae, failing


@dataclass(frozen=True)
class RegionWitness:
    """A member of a polytope with a root outside the region (see :func:`region_witness`).

    Attributes
    ----------
    kind : str
        ``"corner"`` or ``"edge"``.
    index : int
        The corner's index, or the edge's index in ``edges``.
    corners : tuple of int
        ``(i,)`` for a corner, ``(a, b)`` for an edge.
    l : Fraction or None
        The member is ``(1 - l) corners[a] + l corners[b]`` (``None`` for a corner).
    member : tuple of Fraction
        Its coefficients, lowest power first.
    strict : bool
        True when the member has a root strictly outside the closed region (exactly
        verified); False when the edge only touches the boundary (``l`` then
        approximates the touching point).

    Examples
    --------
    Math note, section 2.2: both ends are Hurwitz, the midpoint is not.

    >>> w = region_witness([[5, 5, 5, 3, 1], [1, 2, 3, 5, 1]], [(0, 1)], half_plane(0))
    >>> w.kind, w.l, w.strict
    ('edge', Fraction(1, 2), True)
    """

    kind: str
    index: int
    corners: tuple
    l: Fraction | None
    member: tuple
    strict: bool = True

    def to_dict(self) -> dict:
        """JSON form (floats)."""
        return {
            "kind": self.kind,
            "index": self.index,
            "corners": list(self.corners),
            "l": None if self.l is None else float(self.l),
            "member": [float(c) for c in self.member],
            "strict": self.strict,
        }


def _member(poly: _Polytope, a: int, b: int, l: Fraction) -> list[Fraction]:
    return [(1 - l) * x + l * y for x, y in zip(poly.fracs[a], poly.fracs[b])]


def _edge_witness(poly: _Polytope, ev, e: int, region: Region) -> RegionWitness:
    a, b = (int(x) for x in poly.edges[e])
    cands = ev.edge_candidates(e)
    pts = [0.0] + cands + [1.0]
    tried = []
    for lo, hi in itertools.pairwise(pts):
        lo_f, hi_f = Fraction(lo), Fraction(hi)
        margin = (hi_f - lo_f) / 1000
        if hi_f - lo_f > Fraction(1, 10**12):
            tried.append(rr.simplest_between(lo_f + margin, hi_f - margin))
    for c in cands:
        f = Fraction(c).limit_denominator(10**6)
        tried.append(f)
    for l in tried + [Fraction(k, 64) for k in range(1, 64)]:
        if 0 < l < 1:
            m = _member(poly, a, b, l)
            if not in_region(m, region):
                return RegionWitness("edge", e, (a, b), l, tuple(m), True)
    l = Fraction(cands[0]) if cands else Fraction(1, 2)
    return RegionWitness("edge", e, (a, b), l, tuple(_member(poly, a, b, l)), False)


def _witness(poly: _Polytope, region: Region) -> RegionWitness | None:
    ev = _evaluator(poly, region)
    allc = np.arange(len(poly.ints))
    cv = ev.corners(allc)
    if not cv.all():
        i = int(np.flatnonzero(~cv)[0])
        return RegionWitness("corner", i, (i,), None, tuple(poly.fracs[i]))
    ae = np.arange(len(poly.edges))
    if ae.size == 0:
        return None
    v, conf = ev.edges_float(ae)
    bad = np.flatnonzero(conf & ~v)
    if bad.size:
        return _edge_witness(poly, ev, int(bad[0]), region)
    for e in np.flatnonzero(~conf).tolist():
        if not ev.edge_exact(e):
            return _edge_witness(poly, ev, e, region)
    return None


def family_in_region(corners, edges, region: Region) -> bool:
    """Whether every member of the polytope lies in ``region`` (exact; edge theorem).

    Parameters
    ----------
    corners : sequence of sequence of number
        The corner polynomials, lowest power first, all of one degree ``n >= 1``
        with leading coefficients of one strict sign.
    edges : sequence of (int, int)
        The polytope's edges as pairs of corner indices (at least the exposed
        ones; extra segments inside the polytope do no harm).
    region : Region
        :func:`half_plane`, :func:`damping_sector` or :func:`disc`.

    Examples
    --------
    Math note, section 3.2: ``c0`` in ``[1, 2]``, ``c2`` in ``[6, 9]``,
    ``c1 = 4``, ``c3 = 1``; the corner ``2 + 4 s + 9 s^2 + s^3`` is below ``zeta = 1/2``:

    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> family_in_region(C, E, damping_sector(Fraction(1, 4)))
    False
    >>> family_in_region(C, E, damping_sector(Fraction(1, 5)))
    True
    """
    region = _region(region)
    return _witness(_polytope(corners, edges), region) is None


def region_witness(corners, edges, region: Region) -> RegionWitness | None:
    """A member of the polytope with a root outside ``region``, or ``None`` when
    every member lies in it (same arguments as :func:`family_in_region`).

    A failing corner is reported first; on a failing edge the member is at a
    rational ``l`` checked exactly.

    Examples
    --------
    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> w = region_witness(C, E, damping_sector(Fraction(1, 4)))
    >>> w.kind, w.index, [int(c) for c in w.member]
    ('corner', 3, [2, 4, 9, 1])
    """
    region = _region(region)
    return _witness(_polytope(corners, edges), region)


# ----------------------------------------------------------------------------
# extreme values
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Extreme:
    """An extreme root measure over a polytope of polynomials, and where it occurs.

    Attributes
    ----------
    quantity : str
        ``"damping_ratio"`` (smallest ``-Re s / |s|``), ``"spectral_radius"``
        (largest ``|z|``) or ``"spectral_abscissa"`` (largest ``Re s``).
    value : float
        The certified bound, within ``1e-9`` relative of the exact value and on
        the safe side: every root of every member has a damping ratio above it
        (resp. a modulus or real part below it).
    kind : str
        ``"corner"`` or ``"edge"``: where the extreme occurs.
    index : int
        The corner's index, or the edge's index in ``edges``.
    corners : tuple of int
        ``(i,)`` or the edge's ``(a, b)``.
    l : float or None
        On an edge, the member ``(1 - l) corners[a] + l corners[b]`` where the
        extreme occurs (located by float refinement on that edge).
    member : tuple of float
        That member's coefficients.
    certified : bool
        False only for :func:`smallest_damping_ratio` of a family that is not
        robustly Hurwitz: ``value`` is then the damping ratio (``<= 0``) of a
        member with a root in the closed right half-plane, an upper bound.

    Examples
    --------
    >>> e = largest_root_modulus([[0.25, 0, 1], [0.5, 0, 1]], [(0, 1)])
    >>> round(e.value, 7), e.kind, e.corners
    (0.7071068, 'corner', (1,))
    """

    quantity: str
    value: float
    kind: str
    index: int
    corners: tuple
    l: float | None
    member: tuple
    certified: bool = True

    def to_dict(self) -> dict:
        """JSON form: ``{quantity: value, "where": {...}, "certified": bool}``."""
        where = {"kind": self.kind, "index": self.index, "corners": list(self.corners),
                 "l": self.l, "member": list(self.member)}
        return {self.quantity: self.value, "where": where, "certified": self.certified}


class _Search:
    """The region test at a parameter ``t``, keeping only the items that may
    still fail (every later test must be easier than the last failing one)."""

    def __init__(self, poly: _Polytope, make):
        self.poly, self.make = poly, make
        self.ac = np.arange(len(poly.ints))
        self.ae = np.arange(len(poly.edges))
        self.failing: list = []

    def __call__(self, t: Fraction) -> bool:
        ok, ac, ae, failing = _step(_evaluator(self.poly, self.make(t)), self.ac, self.ae)
        if not ok:
            self.ac, self.ae, self.failing = ac, ae, failing
        return ok


def _bisect(test, ok: Fraction, fail: Fraction, rtol: float, atol: float):
    """Shrink ``(ok, fail)`` (``test(ok)`` true, ``test(fail)`` false) to ``rtol`` relative."""
    while True:
        width = abs(fail - ok)
        if width <= rtol * max(abs(ok), abs(fail)) or width <= atol:
            return ok, fail
        if ok == 0 or fail == 0:
            # the value may lie many decades below the other end: shrink geometrically
            other = fail if ok == 0 else ok
            target, res = other / 16, abs(other) / 128
        else:
            target, res = (ok + fail) / 2, width / 8
        t = _dyadic(target, float(res))
        if not min(ok, fail) < t < max(ok, fail):
            t = (ok + fail) / 2
        if test(t):
            ok = t
        else:
            fail = t


def _refine_edge(poly: _Polytope, e: int, quantity: str):
    """Float location of the extreme of ``quantity`` on an edge: a grid, then
    golden-section search around the best grid point."""
    _, sense = _METRICS[quantity]
    a, b = (int(x) for x in poly.edges[e])
    Fa, Fb = poly.floats[a], poly.floats[b]
    ls = np.linspace(0.0, 1.0, 129)
    vals = _metric(quantity, (1 - ls)[:, None] * Fa + ls[:, None] * Fb) * sense
    if not np.any(np.isfinite(vals)):
        return 0.5, math.nan
    j = int(np.nanargmax(vals))
    lo, hi = ls[max(j - 1, 0)], ls[min(j + 1, len(ls) - 1)]
    g = (math.sqrt(5) - 1) / 2

    def f(l):
        v = _metric(quantity, ((1 - l) * Fa + l * Fb)[None])[0] * sense
        return -math.inf if not math.isfinite(v) else v

    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(40):
        if f1 >= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
    best_l, best_v = (x1, f1) if f1 >= f2 else (x2, f2)
    if vals[j] > best_v:
        best_l, best_v = float(ls[j]), float(vals[j])
    return float(best_l), best_v * sense


def _where(poly: _Polytope, failing: list, quantity: str, value: float, certified: bool = True) -> Extreme:
    _, sense = _METRICS[quantity]
    corners = [i for k, i in failing if k == "corner"]
    if corners:
        v = _metric(quantity, poly.floats[corners]) * sense
        i = corners[int(np.nanargmax(v))] if np.any(np.isfinite(v)) else corners[0]
        return Extreme(quantity, value, "corner", i, (i,), None, tuple(poly.floats[i].tolist()), certified)
    edges = [i for k, i in failing if k == "edge"][:16]
    if not edges:  # pragma: no cover - a failing test always names an item
        raise ArithmeticError("no limiting corner or edge recorded")
    best = None
    for e in edges:
        l, v = _refine_edge(poly, e, quantity)
        if best is None or (math.isfinite(v) and not v * sense <= best[2] * sense):
            best = (e, l, v)
    e, l, _ = best
    a, b = (int(x) for x in poly.edges[e])
    member = tuple(((1 - l) * poly.floats[a] + l * poly.floats[b]).tolist())
    return Extreme(quantity, value, "edge", e, (a, b), l, member, certified)


def _sqrt_down(x: Fraction) -> float:
    """The largest float whose square is at most ``x`` (about)."""
    f = math.sqrt(float(x))
    while f > 0 and Fraction(f) ** 2 > x:
        f = math.nextafter(f, 0.0)
    return f


def _float_up(x: Fraction) -> float:
    f = float(x)
    return math.nextafter(f, math.inf) if Fraction(f) < x else f


def smallest_damping_ratio(corners, edges) -> Extreme:
    """The smallest damping ratio ``-Re s / |s|`` of any root of any member of the polytope.

    Bisection on ``zeta^2`` with the exact sector test of every edge
    (:func:`family_in_region`), started from the float roots of the corners
    (an upper bound); ``value`` is within ``1e-9`` relative and on the safe
    side (every root's damping ratio is above it).  For a family that is not
    robustly Hurwitz the sector test does not apply: ``certified`` is then
    False and ``value`` is the damping ratio of a member with a root in
    ``Re s >= 0`` (``<= 0``).

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    Math note, section 3.2: the corner ``2 + 4 s + 9 s^2 + s^3`` limits the box
    (its complex pair ``-0.22 +- 0.4304 j`` has damping ratio 0.455):

    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> e = smallest_damping_ratio(C, E)
    >>> round(e.value, 3), e.kind, e.index
    (0.455, 'corner', 3)
    """
    poly = _polytope(corners, edges)
    w = _witness(poly, half_plane(0))
    if w is not None:
        # Not robustly Hurwitz: report the worst float damping ratio seen on the witness.
        if w.kind == "corner":
            v = float(_metric("damping_ratio", poly.floats[[w.index]])[0]) + 0.0  # no -0.0
            return Extreme("damping_ratio", v, "corner", w.index, w.corners, None,
                           tuple(poly.floats[w.index].tolist()), False)
        out = _where(poly, [("edge", w.index)], "damping_ratio", 0.0, False)
        seen = _metric("damping_ratio", np.array([out.member, [float(c) for c in w.member]]))
        v = float(np.nanmin(seen)) + 0.0 if np.any(np.isfinite(seen)) else 0.0
        return Extreme("damping_ratio", min(v, 0.0) if w.strict else v, "edge", w.index, w.corners,
                       out.l, out.member, False)
    damp = _metric("damping_ratio", poly.floats)
    z0 = float(np.nanmin(damp)) if np.any(np.isfinite(damp)) else 1.0
    z0 = min(max(z0, 0.0), 1.0)
    search = _Search(poly, damping_sector)
    # the failing end: just above the corners' smallest damping ratio (squared)
    fail = None
    delta = 1e-9
    while fail is None:
        t2 = z0 * z0 * (1 + delta) + delta * 1e-12
        if t2 >= 1 - 1e-15:
            fail = Fraction(1)  # the empty sector
            break
        t = _dyadic(t2, t2 * delta / 8)
        if 0 < t < 1 and not search(t):
            fail = t
        delta *= 16
    width = fail * Fraction(1, 10**6)
    ok = None
    while ok is None:
        t = fail - width
        if t <= 0:
            ok = Fraction(0)  # the half-plane, tested above
            break
        t = _dyadic(t, float(width) / 8)
        if 0 < t < fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, 1e-30)
    value = _sqrt_down(ok)
    if not search.failing:  # the corners' bracket never failed: the empty sector (zeta = 1)
        i = int(np.nanargmin(damp)) if np.any(np.isfinite(damp)) else 0
        return Extreme("damping_ratio", value, "corner", i, (i,), None, tuple(poly.floats[i].tolist()))
    return _where(poly, search.failing, "damping_ratio", value)


def largest_root_modulus(corners, edges) -> Extreme:
    """The spectral radius of the polytope: the largest ``|z|`` of any root of any member.

    Bisection on ``r`` with the exact disc test of every edge, started from the
    float roots of the corners (a lower bound); ``value`` is within ``1e-9``
    relative and on the safe side (every root has ``|z| < value``).  The family
    is robustly Schur iff ``value <= 1`` and the unit disc test passes
    (:func:`family_in_region` with :func:`disc`).

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    Math note, section 3.3 (a): ``c0`` in ``[-1/10, 1/5]``, ``c1`` in ``[-4/5, -2/5]``,
    ``c2`` in ``[-3/10, 1/10]``, ``c3 = 1``; the corner ``(-1/10, -4/5, -3/10, 1)``
    has a root of modulus 1.1055:

    >>> import itertools
    >>> box = [(-0.1, 0.2), (-0.8, -0.4), (-0.3, 0.1)]
    >>> C = [list(v) + [1] for v in itertools.product(*box)]
    >>> E = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]
    >>> e = largest_root_modulus(C, E)
    >>> round(e.value, 4), e.kind, e.index
    (1.1055, 'corner', 0)
    """
    poly = _polytope(corners, edges)
    mod = _metric("spectral_radius", poly.floats)
    r0 = float(np.nanmax(mod)) if np.any(np.isfinite(mod)) else 1.0
    if all(all(c == 0 for c in P[:-1]) for P in poly.ints):  # every member is c z^n
        return Extreme("spectral_radius", 0.0, "corner", 0, (0,), None, tuple(poly.floats[0].tolist()))
    if not r0 > 0:
        r0 = 1e-300
    search = _Search(poly, disc)
    fail = None
    delta = 1e-9
    while fail is None:
        if delta >= 1:
            fail = Fraction(0)  # the empty disc
            break
        t = _dyadic(r0 * (1 - delta), r0 * delta / 8)
        if t > 0 and not search(t):
            fail = t
        delta *= 16
    width = max(r0, float(fail)) * 1e-6
    ok = None
    while ok is None:
        t = _dyadic(float(fail) + width, width / 8)
        if t > fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, 0.0)
    return _where(poly, search.failing, "spectral_radius", _float_up(ok))


def largest_real_part(corners, edges) -> Extreme:
    """The spectral abscissa of the polytope: the largest ``Re s`` of any root of
    any member (minus the decay rate).

    Bisection on ``sigma`` with the exact shifted-half-plane test of every edge,
    started from the float roots of the corners (a lower bound); ``value`` is
    within ``1e-9`` relative (absolute ``1e-13`` of the roots' scale when the
    family is not robustly Hurwitz) and on the safe side: every root has
    ``Re s < value``.

    Parameters
    ----------
    corners, edges
        As in :func:`family_in_region`.

    Returns
    -------
    Extreme

    Examples
    --------
    ``s + c0`` with ``c0`` in ``[1, 2]``:

    >>> e = largest_real_part([[1, 1], [2, 1]], [(0, 1)])
    >>> round(e.value, 7), e.kind, e.index
    (-1.0, 'corner', 0)
    """
    poly = _polytope(corners, edges)
    re = _metric("spectral_abscissa", poly.floats)
    mod = _metric("spectral_radius", poly.floats)
    s0 = float(np.nanmax(re)) if np.any(np.isfinite(re)) else 0.0
    scale = max(float(np.nanmax(mod)) if np.any(np.isfinite(mod)) else 1.0, abs(s0), 1e-300)
    robust = _witness(poly, half_plane(0)) is None
    atol = 0.0 if robust else 1e-13 * scale
    search = _Search(poly, lambda t: half_plane(-t))
    fail = None
    delta = 1e-9
    while fail is None:
        target = s0 - delta * scale
        if robust and target >= 0:
            target = -2 * scale  # below every corner root: fails
        t = _dyadic(target, delta * scale / 8)
        if not search(t):
            fail = t
        delta *= 16
    width = scale * 1e-6
    ok = None
    while ok is None:
        target = float(fail) + width
        if robust and target >= 0:
            ok = Fraction(0)  # tested above
            break
        t = _dyadic(target, width / 8)
        if t > fail and search(t):
            ok = t
        width *= 16
    ok, fail = _bisect(search, ok, fail, EXTREME_RTOL, atol)
    return _where(poly, search.failing, "spectral_abscissa", _float_up(ok))
