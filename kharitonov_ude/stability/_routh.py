"""Routh–Hurwitz stability tests: float and batched, exact on rationals.

All coefficient arrays are lowest power first: ``c[..., i]`` multiplies ``s**i``.
A polynomial is *Hurwitz* when every root has a strictly negative real part;
a root on the imaginary axis makes it not Hurwitz.

The float test never computes roots.  It decides a verdict only when the Routh
first column leaves no doubt; every other row is decided exactly on the
rational numbers the floats represent, so the overall verdict is exact.

The batched float recursion is in ``_routh_float``; this module holds the exact tests and the
float-then-exact entry points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..exact import _exactpoly as xp
from ..exact._poly import scaled_integers, to_fraction, trim
from .._errors import SpecError
from .._validate import coefficients as _checked_coefficients
from .._validate import real_matrix
from ._routh_float import float_verdicts_columns, hurwitz_float_verdicts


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
# ----------------------------------------------------------------------------
# exact
# ----------------------------------------------------------------------------


def _exact_coefficients(coeffs) -> list[Fraction]:
    p = xp.trim([to_fraction(c) for c in _checked_coefficients("coefficients", coeffs, exact=True)])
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


def hurwitz_exact(c) -> bool:
    """Exact Hurwitz test of rational coefficients (lowest power first).

    Leading zeros are dropped; a non-zero constant is Hurwitz (no roots), the
    zero polynomial is not.  With ``c_m > 0`` the polynomial is Hurwitz iff
    every coefficient and the Hurwitz determinants ``Delta_1 .. Delta_(m-1)``
    are positive (Routh-Hurwitz, Lienard-Chipart); the determinants are the
    pivots of a fraction-free (Bareiss) elimination of the Hurwitz matrix, so
    everything stays in integers.
    """
    c = trim([x if isinstance(x, int) else Fraction(x) for x in c])
    if not c:
        return False
    if not all(isinstance(x, int) for x in c):
        c = list(scaled_integers(c)[0])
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
        Not a 1-D or 2-D array of numbers, or a row holding nan or inf (refused
        as :func:`is_hurwitz` refuses it: the field names the row and the entry).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.is_hurwitz_batch([[6, 11, 6, 1], [1, 1, 1, 1], [1, 0, 1, 0]])
    array([ True, False, False])
    >>> ku.is_hurwitz_batch([[1, 1, 1, 1]], exact_fallback=False)   # on the boundary: s^3 + s^2 + s + 1
    array([False])
    >>> ku.is_hurwitz_batch([[1, 2, 1], [1, float("nan"), 1]])
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: coefficients[1, 1]: expected a finite number, got nan (row 1)
    """
    if isinstance(coeffs, (list, tuple)) and coeffs and not isinstance(coeffs[0], (list, tuple, np.ndarray)):
        coeffs = [coeffs]  # one polynomial
    elif isinstance(coeffs, np.ndarray) and coeffs.ndim == 1:
        coeffs = coeffs[None, :]
    c = real_matrix("coefficients", coeffs, finite=False)
    if c.shape[1] == 0:
        raise SpecError("coefficients", f"expected an (N, m+1) array of coefficients, got shape {c.shape}")
    if not np.isfinite(c).all():  # a nan is no verdict: refused, as by is_hurwitz (one test of the whole array)
        i, j = (int(x) for x in np.argwhere(~np.isfinite(c))[0])
        raise SpecError(f"coefficients[{i}, {j}]", f"expected a finite number, got {float(c[i, j])!r} (row {i})")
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
    return bool(is_hurwitz_rows(np.asarray(values, dtype=float)[None, :])[0])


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
    # Floats when every value is one (an int beyond the float range, 10**400, keeps the exact object matrix).
    dtype = float if all(isinstance(v, (int, float, np.floating, np.integer)) and _fits_float(v) for v in values) \
        else object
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
