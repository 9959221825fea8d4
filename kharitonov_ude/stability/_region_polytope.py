"""Exact root regions of a polytope of polynomials: float roots, the float-then-exact edge tests and witnesses.

See :mod:`kharitonov_ude.stability._regions` for the method.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from ..exact import _realroots as rr
from ._oneparam import affine_family, exact_coefficients
from ._segments import bialas_float, point_verdicts, segment_is_stable_exact
from ._region_kinds import (
    Region,
    as_region,
    disc_map,
    in_region,
    ray_ints,
    sector_crossing_ls,
    sector_edge_exact,
    sector_h_ints,
    sector_tables,
)
from ._region_shift import float_rows, int_shift, lcm_denominator, trim


_EPS = float(np.finfo(float).eps)

#: A float root ``u`` of ``W`` with ``|Im u| <= ROOT_REAL_TOL |u|`` may be real and is examined.
ROOT_REAL_TOL = 1e-3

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


ROOT_METRICS = {
    # name: (function of the roots, +1 to maximise / -1 to minimise)
    "damping_ratio": (_damping, -1),
    "spectral_radius": (lambda r: np.max(np.abs(r), axis=-1), 1),
    "spectral_abscissa": (lambda r: np.max(r.real, axis=-1), 1),
}


def root_metric(name: str, rows) -> np.ndarray:
    f, _ = ROOT_METRICS[name]
    r = _roots_batch(rows)
    with np.errstate(all="ignore"):
        v = f(r)
    return np.where(np.all(np.isfinite(r), axis=1), v, np.nan)


# ----------------------------------------------------------------------------
# polytopes
# ----------------------------------------------------------------------------


@dataclass
class Polytope:
    fracs: list[list[Fraction]]
    ints: list[list[int]]  # the corners times one common positive (or negative) integer, leads > 0
    floats: np.ndarray  # the corners as floats (for sampling and refinement only)
    edges: np.ndarray  # (E, 2) corner indices
    n: int


def make_polytope(corners, edges) -> Polytope:
    if isinstance(corners, (str, bytes)) or not hasattr(corners, "__len__") or len(corners) == 0:
        raise SpecError("corners", "expected a non-empty list of corner polynomials (coefficient lists)")
    fracs = [trim(exact_coefficients(f"corners[{i}]", c)) for i, c in enumerate(corners)]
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
    den = lcm_denominator(x for f in fracs for x in f)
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
    return Polytope(fracs, ints, floats, E.reshape(-1, 2), n)


class _Linear:
    """Region tests of a polytope's corners and edges for a region that maps
    polynomials linearly to Hurwitz problems (half-plane, disc)."""

    def __init__(self, poly: Polytope, region: Region):
        self.poly, self.region = poly, region
        if region.kind == "disc":
            self._map = lambda P: disc_map(P, region.value)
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
            F, ok = float_rows([self.rows(i) for i in missing])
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
            out[sel] = point_verdicts([self.rows(int(i)) for i in idx[sel]], floats=self._floats(idx[sel]))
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

    def __init__(self, poly: Polytope, region: Region):
        self.poly, self.region = poly, region
        self.T, _, self.rho, self.iota = sector_tables(poly.n, region.value)
        self._h: dict[int, list[int]] = {}
        self._ray: dict[int, tuple[list[int], list[int]]] = {}
        self._hflt: dict[int, tuple[np.ndarray, bool]] = {}
        self._rflt: dict[int, tuple[np.ndarray, bool]] = {}

    def h(self, i: int) -> list[int]:
        r = self._h.get(i)
        if r is None:
            r = self._h[i] = sector_h_ints(self.poly.ints[i], self.T)
        return r

    def ray(self, i: int):
        r = self._ray.get(i)
        if r is None:
            r = self._ray[i] = ray_ints(self.poly.ints[i], self.rho, self.iota)
        return r

    @staticmethod
    def _cached(cache, idx, make):
        missing = [int(i) for i in dict.fromkeys(idx.tolist()) if i not in cache]
        if missing:
            F, ok = float_rows([make(i) for i in missing])
            for j, i in enumerate(missing):
                cache[i] = (F[j], bool(ok[j]))
        F = np.array([cache[int(i)][0] for i in idx]).reshape(len(idx), -1)
        ok = np.array([cache[int(i)][1] for i in idx], dtype=bool)
        return F, ok

    def corners(self, idx: np.ndarray) -> np.ndarray:
        if len(idx) == 0:
            return np.zeros(0, dtype=bool)
        return point_verdicts([self.h(int(i)) for i in idx], floats=self._cached(self._hflt, idx, self.h))

    def edges_float(self, eidx: np.ndarray):
        E = self.poly.edges[eidx]
        n1 = self.poly.n + 1
        A, okA = self._cached(self._rflt, E[:, 0], lambda i: self.ray(i)[0] + self.ray(i)[1])
        B, okB = self._cached(self._rflt, E[:, 1], lambda i: self.ray(i)[0] + self.ray(i)[1])
        diffs = []
        for a, b in E.tolist():
            (Ra, Ia), (Rb, Ib) = self.ray(a), self.ray(b)
            diffs.append([y - x for x, y in zip(Ra, Rb)] + [y - x for x, y in zip(Ia, Ib)])
        Dd, okD = float_rows(diffs) if diffs else (np.zeros((0, 2 * n1)), np.zeros(0, bool))
        return _sector_edges_float(A[:, :n1], A[:, n1:], B[:, :n1], B[:, n1:], Dd[:, :n1], Dd[:, n1:], okA & okB & okD)

    def edge_exact(self, e: int) -> bool:
        a, b = (int(x) for x in self.poly.edges[e])
        return sector_edge_exact(*self.ray(a), *self.ray(b))

    def edge_candidates(self, e: int) -> list[float]:
        a, b = (int(x) for x in self.poly.edges[e])
        return sector_crossing_ls(*self.ray(a), *self.ray(b))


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


def edge_evaluator(poly: Polytope, region: Region):
    if region.kind == "sector" and region.value != 0:
        return _Sector(poly, region)
    return _Linear(poly, region)


def edge_step(ev, ac: np.ndarray, ae: np.ndarray):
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

    >>> from kharitonov_ude.stability._regions import half_plane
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


def _member(poly: Polytope, a: int, b: int, l: Fraction) -> list[Fraction]:
    return [(1 - l) * x + l * y for x, y in zip(poly.fracs[a], poly.fracs[b])]


def _edge_witness(poly: Polytope, ev, e: int, region: Region) -> RegionWitness:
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


def polytope_witness(poly: Polytope, region: Region) -> RegionWitness | None:
    ev = edge_evaluator(poly, region)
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

    >>> from kharitonov_ude.stability._regions import damping_sector
    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> family_in_region(C, E, damping_sector(Fraction(1, 4)))
    False
    >>> family_in_region(C, E, damping_sector(Fraction(1, 5)))
    True
    """
    region = as_region(region)
    return polytope_witness(make_polytope(corners, edges), region) is None


def region_witness(corners, edges, region: Region) -> RegionWitness | None:
    """A member of the polytope with a root outside ``region``, or ``None`` when
    every member lies in it (same arguments as :func:`family_in_region`).

    A failing corner is reported first; on a failing edge the member is at a
    rational ``l`` checked exactly.

    Examples
    --------
    >>> from kharitonov_ude.stability._regions import damping_sector
    >>> C = [[1, 4, 6, 1], [2, 4, 6, 1], [1, 4, 9, 1], [2, 4, 9, 1]]
    >>> E = [(0, 1), (2, 3), (0, 2), (1, 3)]
    >>> w = region_witness(C, E, damping_sector(Fraction(1, 4)))
    >>> w.kind, w.index, [int(c) for c in w.member]
    ('corner', 3, [2, 4, 9, 1])
    """
    region = as_region(region)
    return polytope_witness(make_polytope(corners, edges), region)
