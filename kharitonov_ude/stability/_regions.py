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

**Modules.**  This module is the front (every public name); the work is in its siblings:
``_region_shift`` (integer polynomial helpers, the Taylor shift, exact input), ``_region_kinds``
(the three regions and their point and segment tests), ``_region_polytope`` (float roots, the
float-then-exact polytope tests and witnesses) and ``_region_extremes`` (the extreme values).
"""

from __future__ import annotations

from ._region_extremes import Extreme, largest_real_part, largest_root_modulus, smallest_damping_ratio
from ._region_kinds import (
    Region,
    bilinear_matrix,
    damping_sector,
    disc,
    half_plane,
    in_half_plane,
    in_region,
    in_sector,
    is_schur,
    schur_to_hurwitz,
    sector_crossings,
    sector_polynomial,
    segment_in_half_plane,
    segment_in_region,
    segment_in_sector,
    segment_is_schur,
)
from ._region_polytope import RegionWitness, family_in_region, region_witness
from ._region_shift import int_shift, rows_to_float, shift_polynomial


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
