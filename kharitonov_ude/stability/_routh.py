"""Routh–Hurwitz stability tests: float and batched, exact on rationals.

All coefficient arrays are lowest power first: ``c[..., i]`` multiplies ``s**i``.
A polynomial is *Hurwitz* when every root has a strictly negative real part;
a root on the imaginary axis makes it not Hurwitz.

The float test never computes roots.  It decides a verdict only when the Routh
first column leaves no doubt; every other row is decided exactly on the
rational numbers the floats represent, so the overall verdict is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..exact import _exactpoly as xp
from .._errors import SpecError
from .._validate import coefficients as _checked_coefficients
from .._validate import real_matrix

__all__ = [
    "RouthResult",
    "routh_array",
    "root_counts_exact",
    "is_hurwitz",
    "is_hurwitz_batch",
    "hurwitz_float_verdicts",
    "hurwitz_matrix",
    "max_real_part",
    "max_real_parts_agreeing",
    "is_hurwitz_rows",
]

#: Relative size below which a float Routh first-column entry is "in doubt".
FLOAT_CONFIDENCE = 1e-9


# ----------------------------------------------------------------------------
# exact
# ----------------------------------------------------------------------------


def _exact_coefficients(coeffs) -> list[Fraction]:
    p = xp.trim([xp.to_fraction(c) for c in _checked_coefficients("coefficients", coeffs, exact=True)])
    if not p:
        raise SpecError("coefficients", "the zero polynomial has no roots to count")
    return p


def _rhp_without_mirror_pairs(h: list[Fraction]) -> int:
    """Right half-plane roots of ``h``, which has no pair of roots ``s, -s``.

    Routh–Hurwitz through the Cauchy index (Gantmacher, *Theory of Matrices*
    II, ch. XV, Thm. 3): with ``h = c_n s^n + ...``, ``c_n > 0``,
    ``Ind(V/U) = n - 2 k`` where ``U = c_n w^n - c_(n-2) w^(n-2) + ...``,
    ``V = c_(n-1) w^(n-1) - c_(n-3) w^(n-3) + ...`` and ``k`` counts the
    right half-plane roots.  Sturm chains evaluate the index exactly, whatever
    zeros the Routh array would meet on the way.
    """
    n = xp.degree(h)
    if n <= 0:
        return 0
    if h[-1] < 0:
        h = [-c for c in h]
    u = [Fraction(0)] * (n + 1)
    v = [Fraction(0)] * (n + 1)
    for k in range(0, n + 1):
        sign = -1 if (k // 2) % 2 else 1
        if k % 2 == 0:
            u[n - k] = sign * h[n - k]
        else:
            v[n - k] = sign * h[n - k]
    index = xp.cauchy_index_real_line(xp.trim(v), xp.trim(u))
    return (n - index) // 2


def root_counts_exact(coeffs) -> tuple[int, int, int]:
    """Count roots in the open left half-plane, on the imaginary axis and in
    the open right half-plane, exactly.

    Parameters
    ----------
    coeffs : sequence of int, float or Fraction
        Coefficients, lowest power first.  Floats are taken as the rationals
        they represent.

    Returns
    -------
    (lhp, imaginary, rhp) : tuple of int
        Counts with multiplicity; they add up to the degree.

    Notes
    -----
    ``p`` is split as ``g h`` with ``g = gcd(p(s), p(-s))``.  The roots of ``g``
    come in pairs ``s, -s``: ``g`` is even (after removing roots at 0), so its
    imaginary-axis roots are the negative real roots of ``E(x)``,
    ``g(s) = E(s^2)``, counted with Sturm sequences, and the others split
    evenly between the half-planes.  ``h`` has no such pairs, hence no
    imaginary-axis roots, and its right half-plane roots follow from a Cauchy
    index (:func:`_rhp_without_mirror_pairs`).

    Examples
    --------
    ``s^6 + 2 s^5 + 8 s^4 + 12 s^3 + 20 s^2 + 16 s + 16 = (s^2 + 2 s + 2)(s^2 + 2)(s^2 + 4)``
    has two roots in the left half-plane and four on the imaginary axis;
    ``s^2 + 1e-300 s + 1`` is a hair inside:

    >>> import kharitonov_ude as ku
    >>> ku.root_counts_exact([16, 16, 20, 12, 8, 2, 1])
    (2, 4, 0)
    >>> ku.root_counts_exact([1, 1e-300, 1]), ku.root_counts_exact([0, -1, 1])   # s (s - 1)
    ((2, 0, 0), (0, 1, 1))
    """
    p = _exact_coefficients(coeffs)
    zeros = 0
    while p[0] == 0:
        p = p[1:]
        zeros += 1
    g = xp.gcd_poly(p, xp.mirror(p))
    h = xp.divmod_poly(p, g)[0]
    even = g[0::2]
    if any(g[1::2]):  # pragma: no cover - a gcd of p(s), p(-s) with g(0) != 0 is even
        raise ArithmeticError("gcd(p(s), p(-s)) is not even")
    imaginary_g = 2 * xp.count_real_roots_below_zero(even) if xp.degree(even) > 0 else 0
    rhp = _rhp_without_mirror_pairs(h) + (xp.degree(g) - imaginary_g) // 2
    imaginary = zeros + imaginary_g
    total = xp.degree(p) + zeros
    return total - imaginary - rhp, imaginary, rhp


@dataclass(frozen=True)
class RouthResult:
    """The exact Routh array of a polynomial and its root counts.

    Attributes
    ----------
    rows : tuple of tuple of Fraction
        Row ``i`` belongs to ``s^(m-i)``; the array is the textbook one,
        highest power first, left-justified and zero-padded.
    events : tuple of str
        Special cases met while building it: an all-zero row (replaced by the
        derivative of the auxiliary polynomial of the row above) or a zero
        first entry in a non-zero row (replaced by a small positive epsilon).
    lhp, imaginary, rhp : int
        Root counts from :func:`root_counts_exact`, which decide the verdict;
        the array is the evidence a textbook reader expects to see.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = ku.routh_array([6, 11, 6, 1])      # (s + 1)(s + 2)(s + 3)
    >>> r.hurwitz, r.sign_changes, [str(c) for c in r.first_column]
    (True, 0, ['1', '6', '10', '6'])
    """

    rows: tuple[tuple[Fraction, ...], ...]
    events: tuple[str, ...]
    lhp: int
    imaginary: int
    rhp: int

    @property
    def hurwitz(self) -> bool:
        """True when every root lies in the open left half-plane."""
        return self.rhp == 0 and self.imaginary == 0

    @property
    def first_column(self) -> tuple[Fraction, ...]:
        return tuple(row[0] for row in self.rows)

    @property
    def sign_changes(self) -> int:
        """Sign changes in the first column (equals ``rhp`` when no zero row occurs)."""
        return xp.sign_variations((c > 0) - (c < 0) for c in self.first_column)


def routh_array(coeffs) -> RouthResult:
    """Exact Routh array and root counts of a polynomial.

    Parameters
    ----------
    coeffs : sequence of int, float or Fraction
        Coefficients, lowest power first; the leading one must be non-zero.

    Returns
    -------
    RouthResult

    Examples
    --------
    ``s^4 + s^3 + 3 s^2 + 3 s + 3`` meets a zero first entry and has two roots
    in the right half-plane:

    >>> import kharitonov_ude as ku
    >>> r = ku.routh_array([3, 3, 3, 1, 1])
    >>> r.rhp, r.events[0].startswith("row s^2")
    (2, True)
    """
    values = _checked_coefficients("coefficients", coeffs, exact=True)
    if len(values) > 1 and values[-1] == 0:
        raise SpecError(
            f"coefficients[{len(values) - 1}]",
            "the leading coefficient is 0; drop it (coefficients are lowest power first)",
        )
    p = _exact_coefficients(values)
    lhp, imaginary, rhp = root_counts_exact(p)
    m = xp.degree(p)
    d = p[::-1]
    width = m // 2 + 1
    zero = Fraction(0)

    def pad(row):
        return list(row) + [zero] * (width - len(row))

    rows = [pad(d[0::2]), pad(d[1::2])]
    events = []
    magnitude = max(abs(c) for c in p)
    epsilon = magnitude / 2**64
    for k in range(2, m + 1):
        above, current = rows[-2], rows[-1]
        order = m - (k - 1)  # power of s that row `current` belongs to
        if all(c == 0 for c in current):
            aux_order = order + 1
            current = pad([above[j] * (aux_order - 2 * j) for j in range(width) if aux_order - 2 * j > 0])
            rows[-1] = current
            events.append(
                f"row s^{order}: all zero; replaced by the derivative of the auxiliary "
                f"polynomial of row s^{aux_order} (its roots are symmetric about the origin)"
            )
        if current[0] == 0:
            current[0] = epsilon
            events.append(f"row s^{order}: zero first entry replaced by epsilon = 2^-64 * max|c|")
        ratio = above[0] / current[0]
        rows.append(pad([above[j + 1] - ratio * current[j + 1] for j in range(width - 1)]))
    if m >= 1 and rows[-1][0] == 0:
        events.append("row s^0: zero (a root at s = 0)")
    return RouthResult(tuple(tuple(r) for r in rows), tuple(events), lhp, imaginary, rhp)


# ----------------------------------------------------------------------------
# float, batched
# ----------------------------------------------------------------------------


def _normalise(c: np.ndarray) -> np.ndarray:
    """Scale each row exactly (by powers of two, ``s -> 2^e s``) so that the
    largest coefficient is near 1 and the constant and leading ones are balanced.

    Such scalings keep the roots' half-plane and are exact in binary floating
    point, so 1e-150 or 1e150 coefficients give the same verdict as 1.
    """
    m = c.shape[1] - 1
    mant, expo = np.frexp(c)
    nonzero = mant != 0
    if m >= 1:
        lead_e = expo[:, -1]
        const_e = np.where(nonzero[:, 0], expo[:, 0], lead_e)
        shift = np.rint((const_e - lead_e) / m).astype(np.int64)
        expo = expo + shift[:, None] * np.arange(m + 1)[None, :]
    top = np.max(np.where(nonzero, expo, np.iinfo(np.int64).min // 4), axis=1)
    expo = expo - top[:, None]
    return np.ldexp(mant, np.clip(expo, -1100, 10).astype(np.int32))


def _float_verdicts_normalised(coeffs, tol: float = FLOAT_CONFIDENCE):
    """Float Routh test of a batch after exact power-of-two normalisation of each row.

    The careful path, for any input (zero, negative, non-finite or extreme
    coefficients); :func:`hurwitz_float_verdicts` sends here the rows its
    fast path does not take.  Parameters and results as there.

    Parameters
    ----------
    coeffs : array_like, shape (N, m+1) or (m+1,)
        Coefficients, lowest power first; the leading ones non-zero.
    tol : float
        A first-column entry within ``tol`` (relative to the magnitude of the
        terms it was computed from) of zero leaves the verdict in doubt.  So
        does an entry not larger than twice its running rounding-error bound
        (propagated through the whole array), so a confident verdict is the
        exact verdict on the rationals the floats represent.

    Returns
    -------
    verdict, confident : ndarray of bool, shape (N,)
        ``verdict[i]`` is the float answer; it is certain where
        ``confident[i]`` holds.  A coefficient that is zero or of the wrong
        sign makes ``verdict`` False with certainty (a necessary condition).
    """
    c = np.atleast_2d(np.asarray(coeffs, dtype=float))
    n_rows, width_all = c.shape
    m = width_all - 1
    finite = np.all(np.isfinite(c), axis=1)
    c = np.where(finite[:, None], c, 1.0)
    lead = c[:, -1]
    bad_lead = lead == 0
    c = np.where(bad_lead[:, None], 1.0, c) * np.where(lead < 0, -1.0, 1.0)[:, None]
    sign_fail = np.any(c <= 0, axis=1)  # exact, and decided before scaling can underflow
    c = _normalise(c)
    # Scaling by powers of two is exact unless a coefficient leaves the normal range.
    finite &= ~np.any((c != 0) & (np.abs(c) < np.finfo(float).tiny), axis=1)
    if m == 0:
        verdict = ~sign_fail
        confident = finite & ~bad_lead
        return verdict & confident, confident
    d = c[:, ::-1]
    width = m // 2 + 1
    prev = np.zeros((n_rows, width))
    cur = np.zeros((n_rows, width))
    prev[:, : (m + 2) // 2] = d[:, 0::2]
    cur[:, : (m + 1) // 2] = d[:, 1::2]
    # Running absolute error bounds of prev/cur (the first two rows are exact).  A local
    # cancellation test alone is not enough: errors made in other columns reach the first
    # column rows later (degree-20 products of near-axis quadratics fooled it).
    err_prev = np.zeros_like(prev)
    err_cur = np.zeros_like(cur)
    u = np.finfo(float).eps / 2
    tiny = 2.0**-1070  # covers underflow in a step (absolute error of subnormal results)
    clearly_positive = np.ones(n_rows, dtype=bool)
    decided_negative = np.zeros(n_rows, dtype=bool)
    in_doubt = np.zeros(n_rows, dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(m - 1):
            pivot = cur[:, 0]
            ratio = prev[:, 0] / pivot
            terms = ratio[:, None] * cur[:, 1:]
            nxt = prev[:, 1:] - terms
            # |ratio - exact| <= r |ratio|: pivots are decided with |x| > 2 err, so 1/(1 - err/|x|) <= 2;
            # |ratio * cur - exact| <= |ratio| (1 + r) err_cur + r |terms| (1 + 2u), plus roundings.
            r = 2.01 * (err_prev[:, 0] / prev[:, 0] + err_cur[:, 0] / pivot) + 1.01 * u
            abs_terms = np.abs(terms)
            err_nxt = (np.abs(ratio) * (1.0 + r))[:, None] * err_cur[:, 1:]
            err_nxt += err_prev[:, 1:]
            err_nxt += abs_terms * (r + 1.01 * u)[:, None]
            err_nxt += 1.01 * u * np.abs(nxt) + tiny
            scale = np.abs(prev[:, 1]) + abs_terms[:, 0]
            entry = nxt[:, 0]
            margin = np.maximum(tol * scale, 2.0 * err_nxt[:, 0])
            positive = entry > margin
            negative = entry < -margin
            undecided = clearly_positive & ~decided_negative
            decided_negative |= undecided & negative
            in_doubt |= undecided & ~positive & ~negative
            clearly_positive &= positive
            prev, err_prev = cur, err_cur
            cur = np.zeros_like(cur)
            cur[:, : width - 1] = nxt
            err_cur = np.zeros_like(err_prev)
            err_cur[:, : width - 1] = err_nxt
    verdict = clearly_positive & ~sign_fail
    confident = finite & ~bad_lead & (sign_fail | clearly_positive | (decided_negative & ~in_doubt))
    return verdict & confident, confident


#: Rows whose coefficients all lie in ``[2**-TAME_EXPONENT, 2**TAME_EXPONENT]`` take the fast path.
TAME_EXPONENT = 100
_TAME_LOW, _TAME_HIGH = 2.0**-TAME_EXPONENT, 2.0**TAME_EXPONENT

#: Doubles per chunk in the main work arrays of the fast path (4 MiB; of 2^16 .. 2^21 the fastest
#: on a 2-core Xeon with 2 MiB of L2 per core: larger chunks spend less time in numpy's calls).
CHUNK_DOUBLES = 1 << 19

# The constants of the rounding-error bounds of _float_verdicts_normalised (same values).
_U101 = 1.01 * (np.finfo(float).eps / 2)
_TINY = 2.0**-1070
#: The per-row bounds use a larger (normal) stand-in for _TINY: still upper bounds, and no
#: arithmetic on subnormal numbers, which is slow; far below any margin they are tested against.
_TINY_BOUND = 2.0**-900


def chunk_rows(m: int) -> int:
    """Rows per chunk of the fast float path for degree ``m``."""
    return max(256, CHUNK_DOUBLES // (8 * (m // 2 + 1) + 2 * (m + 1) + 8))


class _Workspace:
    """Work arrays of the fast path, allocated once per call and reused by every chunk."""

    def __init__(self, m: int, rows: int) -> None:
        width = m // 2 + 1
        self.coef = np.empty((m + 1, rows))
        self.scaled = np.empty((m + 1, rows))
        self.exponents = np.empty((m + 1, rows), dtype=np.int32)
        self.rows = [np.empty((width, rows)) for _ in range(3)]
        self.errs = [np.empty((width, rows)) for _ in range(3)]
        self.terms = np.empty((width, rows))
        self.abs_terms = np.empty((width, rows))
        self.vectors = np.empty((16, rows))
        self.flags = np.empty((7, rows), dtype=bool)
        self.bounds = np.empty((3, 4, rows))
        self.scalar = True  # try the per-row bounds first (see SCALAR_BOUNDS_GIVE_UP)


def _routh_columns(ct: np.ndarray, tol: float, ws: _Workspace, scalar: bool = True):
    """The float Routh test of :func:`_float_verdicts_normalised` on polynomials stored column-wise.

    ``ct[i]`` holds ``c_i`` of every polynomial (shape ``(m+1, b)``), all in
    the tame range.  The same operations in the same order as the reference
    (which works row-wise on a whole batch), on work arrays reused in place,
    so the same results bit for bit:

    * the normalisation (:func:`_normalise_tame`);
    * the Routh recursion with its running rounding-error bounds
      (:func:`_routh_steps`), or first with three bounds per row
      (:func:`_routh_values`, when ``scalar``), the full bounds then only for
      the rows where those do not settle every decision.

    Returns ``(verdict, doubt, unsettled)``: views into the workspace and
    the fraction of rows the per-row bounds left to the full ones.
    """
    m, b = ct.shape[0] - 1, ct.shape[1]
    ok, doubt = ws.flags[0, :b], ws.flags[1, :b]
    ok.fill(True)
    doubt.fill(False)
    if m < 2:  # no step: positive coefficients are necessary and sufficient
        return ok, doubt, 0.0
    with np.errstate(all="ignore"):  # rows already decided may divide by zero: harmless, as there
        _normalise_tame(ct, ws)
        if not scalar or m < SCALAR_BOUNDS_FROM:
            _routh_steps(m, b, tol, ws)
            return ok, doubt, 0.0
        sure = _routh_values(m, b, tol, ws)
        redo = np.flatnonzero(~sure)
        if redo.size:
            sub = ct[:, redo]
            ws2 = _Workspace(m, redo.size)
            ok2, doubt2 = ws2.flags[0], ws2.flags[1]
            ok2.fill(True)
            doubt2.fill(False)
            _normalise_tame(sub, ws2)
            _routh_steps(m, redo.size, tol, ws2)
            ok[redo], doubt[redo] = ok2, doubt2
    return ok, doubt, redo.size / b


def _normalise_tame(ct, ws) -> None:
    """The normalised ``s^m`` and ``s^(m-1)`` rows (highest power first, zero-padded) of tame
    polynomials into ``ws.rows[0]``, ``ws.rows[1]``; see :func:`_normalise`."""
    m, b = ct.shape[0] - 1, ct.shape[1]
    shift = np.rint((np.frexp(ct[0])[1] - np.frexp(ct[m])[1]) / m).astype(np.int32)
    expo = ws.exponents[:, :b]
    np.multiply(np.arange(m + 1, dtype=np.int32)[:, None], shift, out=expo)
    y = np.ldexp(ct, expo, out=ws.scaled[:, :b])
    top = np.frexp(np.maximum.reduce(y, axis=0, out=ws.vectors[0, :b]))[1]
    np.negative(top, out=top)
    prev, cur = ws.rows[0][:, :b], ws.rows[1][:, :b]
    np.ldexp(y[m::-2], top, out=prev[: (m + 2) // 2])
    prev[(m + 2) // 2 :] = 0.0
    np.ldexp(y[m - 1 :: -2], top, out=cur[: (m + 1) // 2])
    cur[(m + 1) // 2 :] = 0.0


#: From this degree on, the running error bounds are first replaced by three bounds per row
#: (:func:`_routh_values`); only rows where they do not settle a decision get the full bounds.
SCALAR_BOUNDS_FROM = 6
#: ... unless more than this fraction of a chunk's rows needed the full bounds: then the
#: rest of the batch gets them at once (near-boundary or high-degree batches).
SCALAR_BOUNDS_GIVE_UP = 0.2


def _routh_values(m: int, b: int, tol: float, ws: _Workspace, record=None) -> np.ndarray:
    """The reference's Routh decisions with its error bounds replaced by three per row.

    The entries are computed as there (only the real columns; the padding
    stays zero).  Instead of the bound of every entry, ``F`` bounds that of
    the first column, ``G`` of the second and ``H`` of all others: the
    reference's formulas (an entry's bound comes from those of the next
    column one and two rows up) fed with upper bounds of their inputs, which
    by the monotonicity of rounded addition and multiplication of non-negative
    numbers (and of division by a positive pivot) gives at least the bounds
    the reference computes.  Where ``2 F <= tol * scale`` the reference's
    margin ``max(tol * scale, 2 err)`` is ``tol * scale`` exactly, so its
    decision is the one made here.  Fills ``ws.flags[0]`` (verdict) and
    ``[1]`` (doubt); returns the rows (``ws.flags[5]``) for which every
    decision was so settled.  (The absolute term ``tiny`` is replaced by the
    larger ``_TINY_BOUND``.)  ``record`` (tests): a list that receives, each
    step, the rows still undecided and copies of their new ``(F, G, H)``.
    """
    width = m // 2 + 1
    ok, doubt, pos, neg, fail, sure, bnd = ws.flags[:, :b]
    sure.fill(True)
    vec = ws.vectors[:, :b]
    ratio, ar, r, a, s1, s2, sc = vec[:7]
    K = [vec[7], vec[8], vec[9]]  # largest |entry| from the fourth column on: prev, cur, next
    Z = vec[10:13]  # |terms_0|, |terms_1|, a bound of the other |terms|
    S = [buf[:, :b] for buf in ws.bounds]  # (F, G, H, H) of prev, cur, next
    A = ws.abs_terms[:, :b]
    rows = [buf[:, :b] for buf in ws.rows]
    S[0].fill(0.0)  # the first two rows are exact
    S[1].fill(0.0)
    if width > 3:
        np.maximum.reduce(rows[1][3:], axis=0, out=K[1])  # positive
    else:
        K[1].fill(0.0)
    for step in range(m - 1):
        (prev, cur, nxt), (sp, sc_, sn), (kp, kc, kn) = rows, S, K
        real = (m - 2 - step) // 2 + 1
        np.divide(prev[0], cur[0], out=ratio)
        t = ws.terms[:real, :b]
        np.multiply(cur[1 : real + 1], ratio, out=t)
        np.subtract(prev[1 : real + 1], t, out=nxt[:real])
        if real < width:
            nxt[real] = 0.0  # read by the next step
        # magnitudes: |next_0|, |next_1|, max_(j >= 2) |next_j| in A[:3]; max_(j >= 3) in kn
        np.abs(nxt[:real], out=A[:real])
        if real < 3:
            A[real:3] = 0.0
        if real > 3:
            np.maximum.reduce(A[3:real], axis=0, out=kn)
        else:
            kn.fill(0.0)
        np.maximum(A[2], kn, out=A[2])
        np.abs(ratio, out=ar)
        np.abs(t[: min(real, 2)], out=Z[: min(real, 2)])
        if real < 2:
            Z[1] = 0.0
        np.multiply(ar, kc, out=Z[2])  # >= |terms_j|, j >= 2
        # margin tol (|prev_1| + |terms_0|)
        np.abs(prev[1], out=sc)
        sc += Z[0]
        sc *= tol
        # r = 2.01 (F_prev / prev_0 + F_cur / cur_0) + 1.01 u, a = |ratio| (1 + r)
        np.divide(sp[0], prev[0], out=r)
        np.divide(sc_[0], cur[0], out=s1)
        r += s1
        r *= 2.01
        r += _U101
        np.add(r, 1.0, out=a)
        a *= ar
        np.add(r, _U101, out=s1)
        # (F, G, H) <- (((G, H, H)_cur a + (G, H, H)_prev) + Z (r + 1.01 u)) + (A 1.01 u + tiny)
        new = sn[:3]
        np.multiply(sc_[1:], a, out=new)
        new += sp[1:]
        Z *= s1
        new += Z
        A[:3] *= _U101
        A[:3] += _TINY_BOUND
        new += A[:3]
        sn[3] = sn[2]
        if record is not None:
            record.append((ok.copy(), sn[:3].copy()))
        # the margin is tol * scale where 2 F <= it
        np.multiply(sn[0], 2.0, out=s2)
        np.less_equal(s2, sc, out=bnd)  # NaN: not settled
        np.less(bnd, ok, out=bnd)
        np.greater(sure, bnd, out=sure)
        np.greater(nxt[0], sc, out=pos)
        rows, S, K = [cur, nxt, prev], [sc_, sn, sp], [kc, kn, kp]
        if pos.all():
            continue
        np.negative(sc, out=s1)
        np.less(nxt[0], s1, out=neg)
        np.greater(ok, pos, out=fail)
        np.greater(fail, neg, out=neg)
        doubt |= neg
        ok &= pos
        if not ok.any():
            break
    return sure


def _routh_steps(m: int, b: int, tol: float, ws: _Workspace):
    """The reference's Routh recursion with its running error bounds on the normalised rows
    in ``ws.rows[0:2]``, column-wise; fills and returns ``ws.flags[0]`` (verdict), ``[1]`` (doubt)."""
    width, last = m // 2 + 1, m // 2
    ok, doubt = ws.flags[0, :b], ws.flags[1, :b]
    ratio, r, a, s1, sc = ws.vectors[:5, :b]
    rows = [buf[:, :b] for buf in ws.rows]  # prev, cur, next (rotating)
    errs = [buf[:, :b] for buf in ws.errs]
    errs[0].fill(0.0)  # the first two rows are exact
    errs[1].fill(0.0)
    terms, abs_terms = ws.terms[:, :b], ws.abs_terms[:, :b]
    pos, neg, fail = ws.flags[2, :b], ws.flags[3, :b], ws.flags[4, :b]
    for step in range(m - 1):
        (prev, cur, nxt), (ep, ec, en) = rows, errs
        np.divide(prev[0], cur[0], out=ratio)
        # r = 2.01 (ep_0 / prev_0 + ec_0 / cur_0) + 1.01 u; ep = 0 in steps 0 and 1, ec = 0 in step 0
        if step == 0:
            r.fill(_U101)
        else:
            np.divide(ec[0], cur[0], out=r)
            if step > 1:
                np.divide(ep[0], prev[0], out=s1)
                np.add(s1, r, out=r)
            r *= 2.01
            r += _U101
        np.add(r, 1.0, out=a)
        np.abs(ratio, out=s1)
        np.multiply(s1, a, out=a)  # |ratio| (1 + r)
        # Columns past the end of the new row hold zeros; with a finite factor a their bound
        # is ec a + ep + tiny (the other terms vanish), as the reference computes it.  Column j
        # of row s^k only reaches the first column of rows s^(k-j) and below: columns from
        # k + 1 on would not change any decision and are left out.
        real = (m - 2 - step) // 2 + 1
        need = min(last, m - 1 - step)
        if real < need and not np.max(a, where=ok, initial=0.0) < np.inf:
            real = need
        t, at = terms[:real], abs_terms[:real]
        np.multiply(cur[1 : real + 1], ratio, out=t)
        np.subtract(prev[1 : real + 1], t, out=nxt[:real])
        np.abs(t, out=at)
        # en = |ratio| (1 + r) ec_(1:) + ep_(1:) + |terms| (r + 1.01 u) + (1.01 u |nxt| + tiny)
        e = en[:real]
        np.add(r, _U101, out=s1)
        if step == 0:
            np.multiply(at, s1, out=e)
        else:
            np.multiply(ec[1 : real + 1], a, out=e)
            if step > 1:
                e += ep[1 : real + 1]
            np.multiply(at, s1, out=t)
            e += t
        np.abs(nxt[:real], out=t)
        t *= _U101
        t += _TINY
        e += t
        if real < need:
            pad = en[real:need]
            np.multiply(ec[real + 1 : need + 1], a, out=pad)
            if step > 1:
                pad += ep[real + 1 : need + 1]
            pad += _TINY
            nxt[real:need] = 0.0
        nxt[last] = 0.0
        en[last] = 0.0
        # margin = max(tol (|prev_1| + |terms_0|), 2 en_0)
        np.abs(prev[1], out=sc)
        sc += at[0]
        sc *= tol
        np.multiply(en[0], 2.0, out=s1)
        np.maximum(sc, s1, out=sc)
        np.greater(nxt[0], sc, out=pos)
        rows, errs = [cur, nxt, prev], [ec, en, ep]
        if pos.all():
            continue
        np.negative(sc, out=s1)
        np.less(nxt[0], s1, out=neg)
        np.greater(ok, pos, out=fail)  # the first entry that is not clearly positive ...
        np.greater(fail, neg, out=neg)  # ... and not clearly negative either
        doubt |= neg
        ok &= pos
        if not ok.any():
            break
    return ok, doubt


def hurwitz_float_verdicts(coeffs, tol: float = FLOAT_CONFIDENCE):
    """Float Routh test of a batch, with a confidence flag per row.

    Parameters
    ----------
    coeffs : array_like, shape (N, m+1) or (m+1,)
        Coefficients, lowest power first; the leading ones non-zero.
    tol : float
        A first-column entry within ``tol`` (relative to the magnitude of the
        terms it was computed from) of zero leaves the verdict in doubt, and
        so does one not larger than twice its running rounding-error bound.

    Returns
    -------
    verdict, confident : ndarray of bool, shape (N,)
        ``verdict[i]`` is the float answer; it is certain where
        ``confident[i]`` holds.  A coefficient that is zero or of the wrong
        sign makes ``verdict`` False with certainty (a necessary condition).

    Notes
    -----
    The results are those of the reference implementation
    (``_float_verdicts_normalised``), computed faster: rows are copied a
    chunk of :func:`chunk_rows` at a time, column-wise, into work arrays
    allocated once per call; rows with all coefficients in
    ``[2**-100, 2**100]`` take the fast path (:func:`_routh_columns`); a
    positive leading coefficient with a zero or negative one, all moderate,
    is decided at once; every other row goes through the reference.  Batches
    of at most :data:`SMALL_BATCH` rows are done in Python floats.
    """
    c = np.atleast_2d(np.asarray(coeffs, dtype=float))
    if c.ndim != 2 or c.shape[1] < 2 or c.shape[0] == 0:
        return _float_verdicts_normalised(c, tol)
    if c.shape[0] <= SMALL_BATCH:
        small = _small_float_verdicts(c.tolist(), tol)
        if small is not None:
            return np.array(small[0], dtype=bool), np.array(small[1], dtype=bool)
    return _verdicts(c, tol, columns=False)


def float_verdicts_columns(columns: np.ndarray, tol: float = FLOAT_CONFIDENCE):
    """:func:`hurwitz_float_verdicts` of polynomials stored column-wise.

    ``columns[i, k]`` is the coefficient of ``s**i`` of polynomial ``k``
    (shape ``(m+1, N)``); the batched Monte Carlo builds its samples this way,
    and they are read in place, without a copy.
    """
    ct = np.asarray(columns, dtype=float)
    if ct.ndim != 2 or ct.shape[0] < 2 or ct.shape[1] == 0:
        return _float_verdicts_normalised(ct.T, tol)
    return _verdicts(ct, tol, columns=True)


def _verdicts(c: np.ndarray, tol: float, columns: bool):
    n_rows = c.shape[1] if columns else c.shape[0]
    m = (c.shape[0] if columns else c.shape[1]) - 1
    verdict = np.empty(n_rows, dtype=bool)
    confident = np.empty(n_rows, dtype=bool)
    step = chunk_rows(m)
    ws = _Workspace(m, min(step, n_rows))
    for start in range(0, n_rows, step):
        stop = min(start + step, n_rows)
        if columns:
            ct = c[:, start:stop]
        else:
            ct = ws.coef[:, : stop - start]
            np.copyto(ct, c[start:stop].T)
        _verdicts_chunk(ct, tol, ws, verdict[start:stop], confident[start:stop])
    return verdict, confident


def _fast(ct, tol, ws, verdict, confident) -> None:
    ok, doubt, unsettled = _routh_columns(ct, tol, ws, ws.scalar)
    if unsettled > SCALAR_BOUNDS_GIVE_UP:
        ws.scalar = False
    verdict[:] = ok
    np.logical_not(doubt, out=confident)


def _verdicts_chunk(ct: np.ndarray, tol: float, ws: _Workspace, verdict: np.ndarray, confident: np.ndarray) -> None:
    """Verdicts of the ``b`` polynomials held column-wise in ``ct`` (shape ``(m+1, b)``)."""
    m = ct.shape[0] - 1
    low = np.minimum.reduce(ct, axis=0)
    high = np.maximum.reduce(ct, axis=0)
    tame = (low >= _TAME_LOW) & (high <= _TAME_HIGH)  # NaN compares False
    if tame.all():
        _fast(ct, tol, ws, verdict, confident)
        return
    # A positive leading and a zero or negative coefficient, all moderate: the reference
    # finds the sign condition broken (with certainty: its scaling stays in the normal range).
    rest = np.flatnonzero(~tame)
    sub = ct[:, rest]
    size = np.abs(sub)
    moderate = np.all((size <= _TAME_HIGH) & ((size == 0) | (size >= _TAME_LOW)), axis=0)
    sign_fail = moderate & (sub[m] > 0) & (low[rest] <= 0)
    verdict[rest[sign_fail]] = False
    confident[rest[sign_fail]] = True
    careful = rest[~sign_fail]
    if careful.size:
        verdict[careful], confident[careful] = _float_verdicts_normalised(ct[:, careful].T, tol)
    fast = np.flatnonzero(tame)
    if fast.size:
        v, k = np.empty(fast.size, dtype=bool), np.empty(fast.size, dtype=bool)
        _fast(ct[:, fast], tol, ws, v, k)
        verdict[fast], confident[fast] = v, k


#: Batches of at most this many rows are tried in plain Python floats first (numpy's per-call
#: overhead dominates there: the four vertex polynomials of one design).
SMALL_BATCH = 16


def _maximum(x: float, y: float) -> float:
    """``np.maximum`` on two floats (NaN if either is NaN)."""
    if x != x or y != y:
        return math.nan
    return x if x >= y else y


def _small_float_verdicts(rows: list, tol: float):
    """:func:`_routh_columns` for a few rows, in Python floats: the same IEEE operations in
    the same order, so the same results.  Returns None (use the numpy path) unless every row
    is tame, or moderate with a positive leading and a zero or negative coefficient."""
    verdicts, confident = [], []
    for c in rows:
        if not all(map(math.isfinite, c)):
            return None
        m = len(c) - 1
        low, high = min(c), max(c)
        if not (low >= _TAME_LOW and high <= _TAME_HIGH):
            if c[-1] > 0 and low <= 0 and all(v == 0 or _TAME_LOW <= abs(v) <= _TAME_HIGH for v in c):
                verdicts.append(False)
                confident.append(True)
                continue
            return None
        verdict, sure = True, True
        if m >= 2:
            shift = round((math.frexp(c[0])[1] - math.frexp(c[m])[1]) / m)  # np.rint: half to even
            y = [math.ldexp(v, shift * i) for i, v in enumerate(c)]
            top = math.frexp(max(y))[1]
            z = [math.ldexp(v, -top) for v in y]
            width = m // 2 + 1
            prev = z[m::-2] + [0.0] * (width - (m + 2) // 2)
            cur = z[m - 1 :: -2] + [0.0] * (width - (m + 1) // 2)
            ep, ec = [0.0] * width, [0.0] * width
            for _ in range(m - 1):
                ratio = prev[0] / cur[0]
                terms = [x * ratio for x in cur[1:]]
                nxt = [p - t for p, t in zip(prev[1:], terms)] + [0.0]
                r = (ep[0] / prev[0] + ec[0] / cur[0]) * 2.01 + _U101
                abs_terms = [abs(t) for t in terms]
                a = abs(ratio) * (r + 1.0)
                b = r + _U101
                en = [
                    ((e * a + f) + t * b) + (abs(x) * _U101 + _TINY)
                    for e, f, t, x in zip(ec[1:], ep[1:], abs_terms, nxt)
                ] + [0.0]
                margin = _maximum((abs(prev[1]) + abs_terms[0]) * tol, en[0] * 2.0)
                entry = nxt[0]
                if not entry > margin:
                    verdict, sure = False, entry < -margin
                    break
                prev, ep, cur, ec = cur, ec, nxt, en
        verdicts.append(verdict)
        confident.append(sure)
    return verdicts, confident


def hurwitz_exact(c) -> bool:
    """Exact Hurwitz test of rational coefficients (lowest power first).

    Leading zeros are dropped; a non-zero constant is Hurwitz (no roots), the
    zero polynomial is not.  With ``c_m > 0`` the polynomial is Hurwitz iff
    every coefficient and the Hurwitz determinants ``Delta_1 .. Delta_(m-1)``
    are positive (Routh-Hurwitz, Lienard-Chipart); the determinants are the
    pivots of a fraction-free (Bareiss) elimination of the Hurwitz matrix, so
    everything stays in integers.
    """
    c = [x if isinstance(x, int) else Fraction(x) for x in c]
    while c and c[-1] == 0:
        c.pop()
    if not c:
        return False
    if not all(isinstance(x, int) for x in c):
        den = 1
        for x in c:
            den = den * x.denominator // math.gcd(den, x.denominator)
        c = [int(x * den) for x in c]
    if c[-1] < 0:
        c = [-x for x in c]
    if any(x <= 0 for x in c):
        return False
    m = len(c) - 1
    if m <= 2:
        return True
    n = m - 1
    a = [[(c[m - 2 * (j + 1) + (i + 1)] if 0 <= m - 2 * (j + 1) + (i + 1) <= m else 0) for j in range(n)]
         for i in range(n)]
    prev = 1
    for k in range(n):
        pivot = a[k][k]  # = Delta_(k+1) (Sylvester's identity)
        if pivot <= 0:
            return False
        row_k = a[k]
        for i in range(k + 1, n):
            row_i = a[i]
            aik = row_i[k]
            for j in range(k + 1, n):
                row_i[j] = (row_i[j] * pivot - aik * row_k[j]) // prev
        prev = pivot
    return True


def _exact_fallback(verdict: np.ndarray, confident: np.ndarray, row) -> np.ndarray:
    """Decide exactly the rows the float test leaves in doubt (``row(i)`` gives row ``i``)."""
    for i in np.flatnonzero(~confident):
        r = row(i)
        if not np.all(np.isfinite(r)) or r[-1] == 0:
            continue
        verdict[i] = hurwitz_exact(r.tolist())
    return verdict


def is_hurwitz_batch(coeffs, exact_fallback: bool = True) -> np.ndarray:
    """Hurwitz verdict for each polynomial of a batch, without root finding.

    Parameters
    ----------
    coeffs : array_like, shape (N, m+1)
        Coefficients, lowest power first.
    exact_fallback : bool
        Decide the rows the float test leaves in doubt exactly (default).
        With False those rows are reported as not Hurwitz.

    Returns
    -------
    ndarray of bool, shape (N,)

    Raises
    ------
    SpecError
        Not a 1-D or 2-D array of numbers.  (A row holding nan or inf is
        reported as not Hurwitz, so that one overflowed member does not stop
        a batch; :func:`is_hurwitz` refuses it.)

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.is_hurwitz_batch([[6, 11, 6, 1], [1, 1, 1, 1], [1, 0, 1, 0]])
    array([ True, False, False])
    >>> ku.is_hurwitz_batch([[1, 1, 1, 1]], exact_fallback=False)   # on the boundary: s^3 + s^2 + s + 1
    array([False])
    """
    if isinstance(coeffs, (list, tuple)) and coeffs and not isinstance(coeffs[0], (list, tuple, np.ndarray)):
        coeffs = [coeffs]  # one polynomial
    elif isinstance(coeffs, np.ndarray) and coeffs.ndim == 1:
        coeffs = coeffs[None, :]
    c = real_matrix("coefficients", coeffs, finite=False)
    if c.shape[1] == 0:
        raise SpecError("coefficients", f"expected an (N, m+1) array of coefficients, got shape {c.shape}")
    return is_hurwitz_rows(c, exact_fallback)


def is_hurwitz_rows(c: np.ndarray, exact_fallback: bool = True) -> np.ndarray:
    """:func:`is_hurwitz_batch` without input checks, for a float array ``(N, m+1)``
    built by the package (a row with a non-finite value is reported as not Hurwitz)."""
    verdict, confident = hurwitz_float_verdicts(c)
    if exact_fallback and not confident.all():
        _exact_fallback(verdict, confident, lambda i: c[i])
    return verdict


def is_hurwitz_columns(columns: np.ndarray, exact_fallback: bool = True) -> np.ndarray:
    """:func:`is_hurwitz_batch` of polynomials stored column-wise (shape ``(m+1, N)``)."""
    ct = np.asarray(columns, dtype=float)
    verdict, confident = float_verdicts_columns(ct)
    if exact_fallback and not confident.all():
        _exact_fallback(verdict, confident, lambda i: ct[:, i])
    return verdict


def is_hurwitz(coeffs) -> bool:
    """Exact Hurwitz verdict of one polynomial (coefficients lowest power first).

    Exact rationals (``Fraction``, ``int``) are decided exactly; floats are
    tried in floating point first and decided exactly when in doubt.  A zero
    leading coefficient counts as a lost degree: not Hurwitz.

    Examples
    --------
    >>> from fractions import Fraction
    >>> import kharitonov_ude as ku
    >>> ku.is_hurwitz([25, 12.25, 1.175, 0.005])   # a vertex polynomial of the servo
    True
    >>> ku.is_hurwitz([1, 0, 1]), ku.is_hurwitz([1, 1e-300, 1])   # on the axis; a hair inside
    (False, True)
    >>> ku.is_hurwitz([Fraction(1, 3), 1, 1])
    True
    """
    values = _checked_coefficients("coefficients", coeffs, exact=True)
    if any(isinstance(v, Fraction) for v in values) or not all(_fits_float(v) for v in values):
        return hurwitz_exact(values)
    return bool(is_hurwitz_batch(np.asarray(values, dtype=float)[None, :])[0])


def _fits_float(v) -> bool:
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def hurwitz_matrix(coeffs) -> np.ndarray:
    """Hurwitz matrix ``H`` (m x m) of ``c_0 + c_1 s + ... + c_m s^m``.

    ``H[i, j] = c_(m - 2 (j+1) + (i+1))`` (zero outside ``0..m``), the usual
    layout whose leading principal minors are the Hurwitz determinants.
    Works on floats, Fractions or sympy expressions (object arrays).

    Examples
    --------
    >>> import numpy as np
    >>> import kharitonov_ude as ku
    >>> H = ku.hurwitz_matrix([6, 11, 6, 1])     # s^3 + 6 s^2 + 11 s + 6
    >>> H
    array([[ 6.,  6.,  0.],
           [ 1., 11.,  0.],
           [ 0.,  6.,  6.]])
    >>> [round(float(np.linalg.det(H[:k, :k])), 9) for k in (1, 2, 3)]   # Hurwitz determinants
    [6.0, 60.0, 360.0]
    """
    values = _checked_coefficients("coefficients", coeffs, exact=True, symbolic=True)
    m = len(values) - 1
    dtype = float if all(isinstance(v, (int, float, np.floating, np.integer)) for v in values) else object
    H = np.zeros((m, m), dtype=dtype)
    for i in range(m):
        for j in range(m):
            k = m - 2 * (j + 1) + (i + 1)
            if 0 <= k <= m:
                H[i, j] = values[k]
    return H


def max_real_part(coeffs) -> float:
    """Largest real part among the roots (numpy companion eigenvalues).

    For reporting and plotting only: verdicts never depend on it.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.max_real_part([2, 3, 1])                # (s + 1)(s + 2)
    -1.0
    >>> round(ku.max_real_part([25, 12.25, 1.05, 0.005]), 5)
    -2.62331
    """
    coeffs = [float(v) for v in _checked_coefficients("coefficients", coeffs)]
    c = np.trim_zeros(np.asarray(coeffs, dtype=float), "b")
    if len(c) <= 1:
        return float("-inf")
    if not np.all(np.isfinite(c)):
        return float("nan")
    # Substitute s = 2^k z (exact) so that the constant and leading terms balance: with a
    # subnormal T the companion matrix of Pc would otherwise overflow.
    m = len(c) - 1
    nonzero = np.flatnonzero(c)
    low = nonzero[0]
    k = int(np.rint((np.frexp(c[low])[1] - np.frexp(c[-1])[1]) / max(m - low, 1)))
    with np.errstate(all="ignore"):
        z = np.ldexp(c, np.clip(k * np.arange(m + 1), -2000, 2000).astype(np.int32))
        z = z / np.max(np.abs(z))
        if not np.all(np.isfinite(z)):
            return float("nan")
        roots = np.roots(z[::-1])
        if not np.all(np.isfinite(roots)):
            return float("nan")
        return float(np.max(np.ldexp(roots.real, k)))


def max_real_parts(rows) -> np.ndarray:
    """:func:`max_real_part` of several polynomials (lowest power first) with one batched
    eigenvalue call.

    Rows with finite, non-zero constant and leading coefficients get the same
    operations as there, row by row (the balancing ``s = 2^k z``, the companion
    matrix ``np.roots`` builds), so the same values; the others go through
    :func:`max_real_part` one at a time.
    """
    c = np.atleast_2d(np.asarray(rows, dtype=float))
    out = np.empty(c.shape[0])
    m = c.shape[1] - 1
    plain = (c[:, 0] != 0) & (c[:, -1] != 0) & np.all(np.isfinite(c), axis=1) if m >= 1 else np.zeros(c.shape[0], bool)
    if plain.any():
        p = c[plain]
        k = np.rint((np.frexp(p[:, 0])[1] - np.frexp(p[:, -1])[1]) / m).astype(np.int64)
        with np.errstate(all="ignore"):
            z = np.ldexp(p, np.clip(k[:, None] * np.arange(m + 1), -2000, 2000).astype(np.int32))
            z = z / np.max(np.abs(z), axis=1, keepdims=True)
            ok = np.all(np.isfinite(z), axis=1)
            z = np.where(ok[:, None], z, 1.0)[:, ::-1]  # highest power first, as np.roots takes it
            comp = np.zeros((z.shape[0], m, m))
            if m > 1:
                comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
            comp[:, 0, :] = -z[:, 1:] / z[:, :1]
            roots = np.linalg.eigvals(comp)
            ok &= np.all(np.isfinite(roots), axis=1)
            value = np.max(np.ldexp(roots.real, k[:, None].astype(np.int32)), axis=1)
        out[plain] = np.where(ok, value, np.nan)
    for i in np.flatnonzero(~plain):
        out[i] = max_real_part(c[i])
    return out


def max_real_parts_agreeing(rows, hurwitz) -> np.ndarray:
    """:func:`max_real_parts`, made to agree with the exact verdicts ``hurwitz``.

    numpy places a root on the imaginary axis at ``+-1e-16`` or so, which
    reads as unstable (or stable) when it is neither.  Here the sign always
    tells the exact verdict: negative for a Hurwitz row, exactly ``0.0`` when
    the exact root counts put roots on the imaginary axis and none in the open
    right half-plane, positive when a root lies in the right half-plane.  A
    float value of the wrong sign (a root closer to the axis than float
    accuracy) is replaced by the smallest float of the right sign, ``-+5e-324``.

    Examples
    --------
    ``s^3 + s^2 + s + 1`` has the roots ``-1`` and ``+-j``:

    >>> max_real_parts_agreeing([[1, 1, 1, 1]], [False]).tolist()
    [0.0]
    """
    values = max_real_parts(rows)
    c = np.atleast_2d(np.asarray(rows, dtype=float))
    for i, ok in enumerate(np.asarray(hurwitz, dtype=bool)):
        if ok:
            if not values[i] < 0:
                values[i] = -math.ulp(0.0)
        elif not np.all(np.isfinite(c[i])) or c[i, -1] == 0:
            continue  # not a polynomial of full degree: leave numpy's value
        else:
            _, _, rhp = root_counts_exact(c[i].tolist())
            if rhp == 0:
                values[i] = 0.0
            elif not values[i] > 0:
                values[i] = math.ulp(0.0)
    return values
