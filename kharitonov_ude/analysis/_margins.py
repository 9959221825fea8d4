"""Robustness margins of a UDE design with fixed gains ``k`` and filter ``T``.

* ``decay_rate``: the largest ``alpha`` such that every root of every member
  ``Pc(f)``, ``f`` in the box, has real part ``<= -alpha``.  Vertices are not
  enough for this (a shifted interval family is no longer an interval
  family).  ``Pc`` is affine in ``f`` and the shift ``s -> s - alpha`` is
  linear in the coefficients, so the shifted family is a polytope of
  polynomials of fixed degree whose edges are the images of the box's
  ``n 2^(n-1)`` edges; by the edge theorem (Bartlett, Hollot & Lin 1988) it is
  Hurwitz iff every edge is.  Each edge is a segment, decided by Bialas'
  criterion (1985): ``p0 + l (p1 - p0)`` is Hurwitz for all ``l`` in ``[0, 1]``
  iff ``p0, p1`` are and ``H(p0)^-1 H(p1)`` has no real eigenvalue in
  ``(-inf, 0]``, equivalently ``det H(p_l) = c_0(l) Delta_(m-1)(l)`` has no
  root in ``(0, 1)``.  Robust stability after the shift is monotone in
  ``alpha``, so ``alpha`` is found by bisection to 1e-8 relative.
* ``box_scaling``: the largest ``rho`` such that the box scaled by ``rho``
  about its centre stays robustly stable (boxes are nested, so the stable
  ``rho`` form one interval ``[0, rho*)``).  The vertex polynomials of the
  scaled box are ``Pc(centre) + rho T s (f_vertex - centre)``: the
  one-parameter method of :mod:`kharitonov_ude._trange` gives ``rho*`` exactly.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..exact import _realroots as rr
from .._errors import SpecError
from ..families._model import UDEDesign
from ..stability._routh import hurwitz_float_verdicts
from ..stability._routh import hurwitz_exact
from ._trange import _make_pair, _stable_pieces, _to_range

__all__ = [
    "Margins",
    "margins",
    "decay_rate",
    "decays_faster_than",
    "box_scaling",
    "segment_is_stable",
    "MAX_EDGE_DIMENSION",
]

#: Uncertain coefficients (free box dimensions) above which the edge count
#: ``d 2^(d-1)`` makes the decay rate impractical.
MAX_EDGE_DIMENSION = 12

#: Relative accuracy of the decay rate (the issue asks for 1e-6).
DECAY_RTOL = 1e-8

#: Margin by which the float Bialas test must be clear to be trusted.
BIALAS_TOL = 1e-7


# ----------------------------------------------------------------------------
# segments
# ----------------------------------------------------------------------------


def _pad(a: list, b: list) -> tuple[list, list]:
    n = max(len(a), len(b))
    return a + [Fraction(0)] * (n - len(a)), b + [Fraction(0)] * (n - len(b))


def _segment_exact(p0: list[Fraction], p1: list[Fraction]) -> bool:
    """Exact segment test on rational coefficients (lowest power first)."""
    p0, p1 = _pad(list(p0), list(p1))
    if not (hurwitz_exact(p0) and hurwitz_exact(p1)):
        return False
    m = max(i for i, (a, b) in enumerate(zip(p0, p1)) if a != 0 or b != 0)
    if p0[m] != 0 and p1[m] != 0:
        if (p0[m] > 0) != (p1[m] > 0):
            return False  # the leading coefficient vanishes inside: a root escapes through infinity
        # Both ends Hurwitz of degree m: the segment is iff no candidate point
        # (c_0, c_m or Delta_(m-1) vanishing) lies strictly inside.
        pair = _make_pair(p0, [b - a for a, b in zip(p0, p1)])
        return not any(rr.has_root_in_unit(f) for f in pair.raw_factors)
    # A lower-degree end: fall back to the general one-parameter set.
    pieces = _stable_pieces([_make_pair(p0, [b - a for a, b in zip(p0, p1)])], None, None)
    for piece in pieces:
        lo_ok = piece.lo is None or rr.compare(piece.lo.root, 0) < 0 or (
            piece.lo_closed and rr.compare(piece.lo.root, 0) == 0)
        hi_ok = piece.hi is None or rr.compare(piece.hi.root, 1) > 0 or (
            piece.hi_closed and rr.compare(piece.hi.root, 1) == 0)
        if lo_ok and hi_ok:
            return True
    return False


def segment_is_stable(p0, p1) -> bool:
    """Whether every polynomial on the segment ``(1 - l) p0 + l p1``, ``0 <= l <= 1``, is Hurwitz.

    Exact (floats are taken as the rationals they represent): Bialas'
    criterion in the form ``det H(p_l) != 0`` on ``(0, 1)``, with ``p0, p1``
    Hurwitz, decided by exact root isolation.  When the two ends have
    different degrees the members are tested as in :func:`parameter_range`.

    Parameters
    ----------
    p0, p1 : sequence of number
        Coefficients, lowest power first (lengths may differ).

    Examples
    --------
    Both ends are Hurwitz but the midpoint ``s^2 + 1`` is not:

    >>> segment_is_stable([1, 2, 1], [1, -2, 1])
    False
    >>> segment_is_stable([1, 2, 1], [2, 3, 1])
    True
    """
    from ._trange import _coefficients

    return _segment_exact(_coefficients("p0", p0), _coefficients("p1", p1))


def _hurwitz_batch_matrices(C: np.ndarray) -> np.ndarray:
    """Hurwitz matrices of a batch of coefficient rows (lowest power first)."""
    m = C.shape[1] - 1
    i = np.arange(m)[:, None]
    j = np.arange(m)[None, :]
    idx = m - 2 * (j + 1) + (i + 1)
    valid = (idx >= 0) & (idx <= m)
    return np.where(valid[None], C[:, np.clip(idx, 0, m)], 0.0)


def _bialas_float(P0: np.ndarray, P1: np.ndarray):
    """Float Bialas test on rows whose ends are Hurwitz with positive leads.

    Returns ``(stable, confident)``; a verdict is trusted only when the
    Hurwitz matrix is reasonably conditioned and no eigenvalue of
    ``H0^-1 H1`` is within ``max(BIALAS_TOL, 1e4 eps cond(H0))`` (relative)
    of the ray ``(-inf, 0]``, or a clearly negative, well separated real
    eigenvalue exists.  Everything else goes to the exact test.
    """
    m = P0.shape[1] - 1
    # Balance both ends with the same exact scaling s -> 2^e s (roots scale, the
    # segment's verdict does not).
    with np.errstate(divide="ignore"):
        e0 = np.frexp(P0[:, 0])[1].astype(float)
        em = np.frexp(P0[:, -1])[1].astype(float)
    shift = np.rint((e0 - em) / m)
    powers = np.ldexp(1.0, (shift[:, None] * np.arange(m + 1)[None, :]).astype(int))
    Q0, Q1 = P0 * powers, P1 * powers
    Q0 /= np.max(np.abs(Q0), axis=1, keepdims=True)
    Q1 /= np.max(np.abs(Q1), axis=1, keepdims=True)
    H0 = _hurwitz_batch_matrices(Q0)
    H1 = _hurwitz_batch_matrices(Q1)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(H0)
        singular = ~np.isfinite(cond) | (cond > 1e15)
        H0 = np.where(singular[:, None, None], np.eye(m)[None], H0)  # decided exactly below
        M = np.linalg.solve(H0, H1)
        mu = np.linalg.eigvals(M)
    finite = np.all(np.isfinite(mu), axis=1) & ~singular
    mu = np.where(finite[:, None], mu, 0.0)
    # Relative to the spectral radius (at least 1: M = I + H0^-1 (H1 - H0) has
    # eigenvalues near 1), not to ||M||, which non-normality inflates.
    scale = np.maximum(np.abs(mu).max(axis=1), 1.0)[:, None]
    # The error of the computed M grows with cond(H0): ask for a margin well above it.
    tol = np.maximum(BIALAS_TOL, 1e4 * np.finfo(float).eps * np.where(finite, cond, 1.0))[:, None] * scale
    dist = np.where(mu.real <= 0, np.abs(mu.imag), np.abs(mu))
    near = dist <= tol
    gaps = np.abs(mu[:, :, None] - mu[:, None, :]) + np.where(np.eye(m, dtype=bool), np.inf, 0.0)[None]
    simple = gaps.min(axis=2) > 1e3 * tol
    clearly_negative = (mu.imag == 0) & (mu.real < -tol) & simple
    well = finite & (cond < 1e11)
    stable = well & ~near.any(axis=1)
    unstable = well & clearly_negative.any(axis=1)
    return stable, stable | unstable


# ----------------------------------------------------------------------------
# the box
# ----------------------------------------------------------------------------


def _exact_pc(design: UDEDesign, f) -> list[Fraction]:
    """``Pc = (1 + T s)(Pm + Pk) + T s f`` exactly (lowest power first)."""
    T = Fraction(design.T)
    beta = [Fraction(a) + Fraction(k) for a, k in zip(design.reference.am, design.k)] + [Fraction(1)]
    out = [Fraction(0)] * (len(beta) + 1)
    for i, b in enumerate(beta):
        out[i] += b
        out[i + 1] += T * b
    for i, fi in enumerate(f):
        out[i + 1] += T * Fraction(fi)
    return out


def _int_shift(P: list[int], alpha: Fraction) -> list[int]:
    """Integer coefficients of ``c p(s - alpha)`` in the variable ``x = 2^k s``
    (``alpha = a / 2^k``, ``c > 0``), exactly: ``R(x) = P'(x - a)`` with
    ``P'_i = P_i 2^(k (m - i))``.  ``R`` is Hurwitz iff ``p(s - alpha)`` is, and
    the map is linear, so segments stay segments."""
    a, den = alpha.numerator, alpha.denominator
    k = den.bit_length() - 1  # den is a power of two (see _dyadic)
    m = len(P) - 1
    R = [c << (k * (m - i)) for i, c in enumerate(P)]
    shift = -a
    for i in range(m):
        for j in range(m - 1, i - 1, -1):
            R[j] += shift * R[j + 1]
    return R


def _rows_to_float(rows: list[list[int]], k: int):
    """Correctly rounded floats of the coefficients of ``p(s - alpha)`` (up to
    a positive factor), ``R_i / 2^(k (m - i))`` (int true division rounds
    once), and whether each row converted without underflow."""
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


def _dyadic(x: float, resolution: float) -> Fraction:
    """A dyadic rational within ``resolution`` of ``x`` with few bits, so that
    the exact shifts stay small."""
    k = max(0, 1 - math.floor(math.log2(resolution)))
    return Fraction(round(Fraction(x) * 2**k), 2**k)


@dataclass
class _Box:
    corners_f: list[tuple[float, ...]]
    corners: list[list[int]]  # exact Pc of each corner, times one common positive integer
    edges: np.ndarray  # (E, 2) corner indices


def _box(design: UDEDesign) -> _Box:
    lo, hi = design.plant.f_lower, design.plant.f_upper
    free = [i for i in range(design.n) if lo[i] != hi[i]]
    if len(free) > MAX_EDGE_DIMENSION:
        raise SpecError(
            "plant.f_lower",
            f"the decay rate tests the d 2^(d-1) edges of the box; d = {len(free)} uncertain coefficients "
            f"is above the limit {MAX_EDGE_DIMENSION}",
        )
    corners_f = []
    for bits in itertools.product((0, 1), repeat=len(free)):
        f = list(lo)
        for b, i in zip(bits, free):
            if b:
                f[i] = hi[i]
        corners_f.append(tuple(f))
    d = len(free)
    edges = []
    for a in range(2**d):
        for k in range(d):
            bit = 1 << (d - 1 - k)
            if not a & bit:
                edges.append((a, a | bit))
    exact = [_exact_pc(design, f) for f in corners_f]
    den = 1
    for p in exact:
        for c in p:
            den = den * c.denominator // math.gcd(den, c.denominator)
    ints = [[int(c * den) for c in p] for p in exact]
    return _Box(corners_f, ints, np.array(edges, dtype=int).reshape(-1, 2))


def _family_test(box: _Box, *args):
    """Whether every member shifted by ``alpha`` (a dyadic rational, or a
    float taken exactly) is Hurwitz; with the failing corners (indices) or,
    if all corners pass, the failing edges.

    Called as ``_family_test(box, alpha)``; the older form
    ``_family_test(box, corners, alpha)`` is still accepted (the float
    corners are not needed any more).

    The shifted corners are computed exactly and rounded once, so every float
    coefficient has its exact sign and a relative error below 2^-53; the
    float Routh and Bialas tests decide only when clear by a margin, the rest
    is decided exactly on the integers.
    """
    alpha = Fraction(args[-1])
    k = alpha.denominator.bit_length() - 1
    R = [_int_shift(P, alpha) for P in box.corners]
    S, lossless = _rows_to_float(R, k)
    verdict, confident = hurwitz_float_verdicts(S)
    confident &= lossless
    for i in np.flatnonzero(~confident):
        verdict[i] = hurwitz_exact(R[i])
    bad = np.flatnonzero(~verdict)
    if bad.size:
        return False, ("vertex", bad.tolist())
    if box.edges.size == 0:
        return True, None
    failing = []
    for start in range(0, len(box.edges), 4096):
        block = box.edges[start : start + 4096]
        stable, sure = _bialas_float(S[block[:, 0]], S[block[:, 1]])
        sure &= lossless[block[:, 0]] & lossless[block[:, 1]]
        for j in np.flatnonzero(~sure):
            a, b = block[j]
            stable[j] = _segment_exact([Fraction(c) for c in R[a]], [Fraction(c) for c in R[b]])
        failing += (start + np.flatnonzero(~stable)).tolist()
    if failing:
        return False, ("edge", failing)
    return True, None


@dataclass(frozen=True)
class DecayRate:
    """The decay rate and what limits it (see :func:`decay_rate`)."""

    value: float
    kind: str  # "vertex" or "edge"
    limits: tuple  # f of the limiting corners, or (f_start, f_end) of the limiting edges


def _decay(design: UDEDesign) -> DecayRate:
    if design.T is None:
        raise SpecError("controller.T", "missing required key (the margins need the filter time constant)")
    box = _box(design)
    Cf = _rows_to_float(box.corners, 0)[0]  # the corners, scaled
    # An upper bound: no member decays faster than its own slowest root.
    try:
        with np.errstate(all="ignore"):
            roots = [np.roots(row[::-1]) for row in Cf]
        if not all(np.all(np.isfinite(r)) for r in roots):
            raise np.linalg.LinAlgError("non-finite roots")
    except np.linalg.LinAlgError:
        raise SpecError(
            "controller.T",
            f"T = {design.T!r}: the coefficients of Pc span more than the float range, "
            "so the decay-rate search cannot start",
        ) from None
    slowest = max(float(np.max(r.real)) for r in roots)
    scale = max(max(float(np.max(np.abs(r))) for r in roots), abs(slowest), 1e-300)
    floor = 1e-13 * scale  # absolute resolution, for a decay rate at 0
    # A robustly stable family decays at a rate >= 0 however stiff it is (a slow root far below
    # the fast ones' rounding level): bracket from 0 and resolve relatively, not to `floor`.
    robust = _family_test(box, Fraction(0))[0]
    finest = 1e-300 if robust else floor * 1e-3

    def test(x: float, resolution: float):
        a = _dyadic(x, max(resolution, finest))
        ok, limit = _family_test(box, a)
        return ok, limit, float(a)

    hi, step = -slowest, 1e-9 * scale
    while True:
        ok, limit, hi = test(hi, step * 1e-3)
        if not ok:
            break
        hi += step
        step *= 4
    width = max(1e-3 * scale, abs(hi) * 1e-3)
    while True:
        ok, _, lo = test(hi - width, width * 1e-3)
        if ok:
            break
        width *= 4
    if robust and lo < 0:
        lo = 0.0
    absolute = 1e-300 if robust else floor
    while hi - lo > DECAY_RTOL * max(abs(lo), abs(hi)) and hi - lo > absolute:
        # from lo = 0, shrink geometrically: the rate may lie many decades below hi
        target, resolution = (hi / 16, hi / 128) if lo == 0.0 else (0.5 * (lo + hi), (hi - lo) / 8)
        ok, failing, mid = test(target, resolution)
        if ok:
            lo = mid
        else:
            hi, limit = mid, failing
    kind, idx = limit
    if kind == "vertex":
        limits = tuple(box.corners_f[i] for i in idx)
    else:
        limits = tuple((box.corners_f[box.edges[i][0]], box.corners_f[box.edges[i][1]]) for i in idx)
    return DecayRate(float(lo), kind, limits)


def decays_faster_than(design: UDEDesign, alpha) -> bool:
    """Whether every root of every member has real part ``< -alpha`` (exact).

    The predicate whose bisection gives :func:`decay_rate`: the edge theorem
    on the box with the Bialas segment test on each edge shifted by
    ``alpha`` (a float is taken as the rational it is).

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> d = example("first-order").with_T(0.5)
    >>> decays_faster_than(d, 0.49), decays_faster_than(d, 0.5)
    (True, False)
    """
    from .._validate import real_number, ude_design

    design = ude_design("design", design)
    if design.T is None:
        raise SpecError("controller.T", "missing required key (the margins need the filter time constant)")

    alpha = Fraction(real_number("alpha", alpha)) if not isinstance(alpha, Fraction) else alpha
    return _family_test(_box(design), alpha)[0]


def decay_rate(design: UDEDesign) -> float:
    """The largest ``alpha`` such that every root of every member has ``Re <= -alpha``.

    Edge theorem on the box in ``f`` with an exact-when-in-doubt Bialas test
    on each shifted edge, bisection on ``alpha`` to 1e-8 relative.  The value
    returned is on the safe side: every member's roots satisfy
    ``Re < -decay_rate``.  Negative when the family is not robustly stable.

    Examples
    --------
    ``x' = f x + u`` with ``0.5 <= f <= 2``, ``am = 1``, ``k = 0``, ``T = 0.5``:
    the slowest member is ``f = 2`` (``0.5 s^2 + 0.5 s + 1``, roots ``-1/2 +- j sqrt(7)/2``).

    >>> from kharitonov_ude import example
    >>> round(decay_rate(example("first-order").with_T(0.5)), 6)
    0.5
    """
    from .._validate import ude_design

    design = ude_design("design", design)
    return _decay(design).value


# ----------------------------------------------------------------------------
# box scaling
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class BoxScaling:
    value: float | None
    limiting: tuple[str, ...]
    exact: object = None


def _box_scaling(design: UDEDesign, exact: bool = False) -> BoxScaling:
    if design.T is None:
        raise SpecError("controller.T", "missing required key (the margins need the filter time constant)")
    lo, hi = design.plant.f_lower, design.plant.f_upper
    centre = [(Fraction(a) + Fraction(b)) / 2 for a, b in zip(lo, hi)]
    T = Fraction(design.T)
    D = _exact_pc(design, centre)
    names, pairs = [], []
    for name, fv in design.vertex_f().items():
        N = [Fraction(0)] + [T * (Fraction(v) - c) for v, c in zip(fv, centre)] + [Fraction(0)]
        names.append(name)
        pairs.append(_make_pair(D, N, name))
    zero = None
    if not hurwitz_exact(D):
        if exact:
            import sympy as sp

            zero = sp.Integer(0)
        return BoxScaling(0.0, (), zero)
    for piece in _stable_pieces(pairs, None, None):
        below = piece.lo is None or rr.compare(piece.lo.root, 0) < 0
        above = piece.hi is None or rr.compare(piece.hi.root, 0) > 0
        if below and above:
            if piece.hi is None:
                return BoxScaling(None, (), None)
            limiting = tuple(names[i] for i in sorted(piece.hi.sources))
            return BoxScaling(float(piece.hi), limiting, piece.hi.sympy() if exact else None)
    raise ArithmeticError("the centre is stable but no piece contains rho = 0")  # pragma: no cover


def box_scaling(design: UDEDesign) -> float | None:
    """The largest ``rho`` such that the box scaled by ``rho`` about its centre is robustly stable.

    ``1`` is the given box; ``None`` when every scaling is stable; ``0.0`` when
    even the centre is not.  Exact (the one-parameter method on the four
    vertex polynomials ``Pc(centre) + rho T s (f_vertex - centre)``).

    Examples
    --------
    For ``x' = f x + u`` (``f1 = -f`` in ``[-2, -0.5]``) at ``T = 0.5``,
    ``Pc = T s^2 + (1 + T (1 + f1)) s + 1``; the vertex
    ``f1 = -1.25 - 0.75 rho`` loses stability where ``1 + T (1 + f1) = 0``,
    i.e. ``rho = 7/3``:

    >>> from kharitonov_ude import example
    >>> round(box_scaling(example("first-order").with_T(0.5)), 12)
    2.333333333333
    """
    from .._validate import ude_design

    design = ude_design("design", design)
    return _box_scaling(design).value


# ----------------------------------------------------------------------------
# both
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Margins:
    """Robustness margins of a design with fixed ``k`` and ``T``.

    Attributes
    ----------
    decay_rate : float
        Largest ``alpha`` with every root of every member at ``Re <= -alpha``
        (to 1e-8 relative, on the safe side); negative if not robustly stable.
    box_scaling : float or None
        Largest ``rho`` for which the box scaled about its centre stays
        robustly stable; ``None`` when unbounded.
    decay_limit_kind : str
        ``"vertex"`` when a corner of the box sets the decay rate, ``"edge"``
        when the slowest member lies inside an edge.
    decay_limits : tuple
        The limiting corners ``f`` or edges ``(f_start, f_end)``.
    box_limiting : tuple of str
        The vertex polynomials (``P11`` ...) that become unstable at ``box_scaling``.
    box_scaling_exact : sympy number or None
        With ``exact=True``.
    T, k : the design's filter constant and gains.
    """

    decay_rate: float
    box_scaling: float | None
    decay_limit_kind: str
    decay_limits: tuple
    box_limiting: tuple[str, ...]
    box_scaling_exact: object = None
    T: float | None = None
    k: tuple[float, ...] = ()

    def to_dict(self, detail: bool = False) -> dict:
        """JSON form: ``decay_rate`` and ``box_scaling`` (number or null); with
        ``detail`` also what limits each."""
        bs = None if self.box_scaling is None or math.isinf(self.box_scaling) else self.box_scaling
        out = {"decay_rate": self.decay_rate, "box_scaling": bs}
        if detail:
            if self.decay_limit_kind == "vertex":
                limits = [list(f) for f in self.decay_limits]
            else:
                limits = [[list(a), list(b)] for a, b in self.decay_limits]
            out["decay_limit"] = {"kind": self.decay_limit_kind, "f": limits}
            out["box_limiting"] = list(self.box_limiting)
            if self.box_scaling_exact is not None:
                out["box_scaling_exact"] = str(self.box_scaling_exact)
        return out


def margins(design: UDEDesign, exact: bool = False) -> Margins:
    """Decay rate and box scaling of a design (``design.T`` is required).

    Parameters
    ----------
    design : UDEDesign
    exact : bool
        Also give ``box_scaling`` as a sympy algebraic number.

    Returns
    -------
    Margins
    """
    from .._validate import ude_design

    design = ude_design("design", design)
    if not isinstance(exact, bool):
        raise SpecError("exact", f"expected True or False, got {exact!r}")
    dr = _decay(design)
    bs = _box_scaling(design, exact)
    return Margins(dr.value, bs.value, dr.kind, dr.limits, bs.limiting, bs.exact, design.T, tuple(design.k))
