"""Routh–Hurwitz test in floats, batched: verdicts decided only where the first column leaves no doubt.

The rows in doubt are decided exactly by :mod:`kharitonov_ude.stability._routh`.  Coefficients lowest power first.
"""

from __future__ import annotations

import threading

import numpy as np

from .._errors import SpecError


FLOAT_CONFIDENCE = 1e-9


# ----------------------------------------------------------------------------
# float, batched
# ----------------------------------------------------------------------------
#
# One implementation serves every caller: rows or columns, four polynomials or millions.
# Polynomials are processed column-wise (``ct[i, k]`` = coefficient of ``s**i`` of polynomial
# ``k``) a chunk at a time, in work arrays allocated once per call.  tests/test_routh_float.py
# holds a plain one-polynomial-at-a-time version of the same computation as its oracle.

_U = 1.01 * (np.finfo(float).eps / 2)  # unit roundoff, with room for the rounding of the bounds
#: Covers the absolute error of a product or quotient that underflows (at most 2^-1075): far
#: above it, but a normal number, because arithmetic on subnormal numbers is slow.
_TINY = 2.0**-900
_NORMAL = np.finfo(float).tiny

#: Rows whose coefficients all lie in ``[2**-TAME_EXPONENT, 2**TAME_EXPONENT]`` need no other
#: check: they are finite and positive, and their scaling cannot leave the normal range.
TAME_EXPONENT = 100
_TAME_LOW, _TAME_HIGH = 2.0**-TAME_EXPONENT, 2.0**TAME_EXPONENT
_TAME_DEGREE = 400

#: Doubles per chunk in the work arrays (4 MiB: the chunk stays in the 2 MiB L2 caches of a
#: 2-core Xeon in the parts each step touches, and numpy's per-call cost is spread thin).
CHUNK_DOUBLES = 1 << 19


def chunk_rows(m: int) -> int:
    """Polynomials per chunk of the float test for degree ``m``."""
    return max(256, CHUNK_DOUBLES // (10 * (m // 2 + 1) + 2 * (m + 1) + 16))


class _Workspace:
    """Work arrays of the float test, allocated once per call and reused by every chunk."""

    def __init__(self, m: int, rows: int) -> None:
        width = m // 2 + 1
        self.coef = np.empty((m + 1, rows))  # a chunk of rows, transposed
        self.power = np.empty((m + 1, rows))  # the scaling factors 2^(i shift - e_0)
        self.table = np.empty((10, width, rows))  # Routh rows, twice their error bounds, magnitudes; scratch
        self.vec = np.empty((16, rows))
        self.expo = np.empty((2, rows), dtype=np.intc)
        self.flags = np.empty((6, rows), dtype=bool)
        self._views: dict = {}
        self._plans: dict = {}

    def views(self, b: int):
        """The work arrays cut to the first ``b`` polynomials (made once per ``b``)."""
        if b not in self._views:
            t = [self.table[i, :, :b] for i in range(10)]
            self._views[b] = (t[0:3], t[3:6], t[6:9], t[9], list(self.vec[:, :b]), list(self.flags[:, :b]))
        return self._views[b]

    def plans(self, m: int, b: int) -> list:
        """:func:`_plan` for the first ``b`` polynomials (made once per ``b``)."""
        if b not in self._plans:
            self._plans[b] = _plan(m, b, self)
        return self._plans[b]


#: Calls with at most this many polynomials (the vertices of one design, say) reuse a small
#: workspace kept per thread and degree: numpy's fixed costs dominate there.
SMALL_BATCH = 64
_small = threading.local()


def _workspace(m: int, rows: int) -> _Workspace:
    if rows > SMALL_BATCH or m > 64:
        return _Workspace(m, rows)
    kept = _small.__dict__.setdefault("workspaces", {})
    if m not in kept:
        kept[m] = _Workspace(m, SMALL_BATCH)
    return kept[m]


def _scale(ct: np.ndarray, ws: _Workspace) -> None:
    """``z_i = c_i 2^(i shift - e_0)`` into the first two Routh rows (``z_m, z_(m-2), ...``
    and ``z_(m-1), z_(m-3), ...``, zero-padded).

    ``s -> 2^shift s`` with ``shift`` the nearest integer to ``(e_0 - e_m) / m`` balances the
    constant and leading coefficients (``e_i`` is the binary exponent of ``c_i``); dividing
    by ``2^e_0`` brings ``z_0`` to ``[1/2, 1)``.  Both keep the roots' half-plane and are exact
    while the factors and products stay in the normal range (always for tame rows), so
    ``c``, ``2^j c`` and, up to the rounding of the inputs, ``10^j c`` give the same
    verdict.  The factors are built by repeated multiplication (exact for powers of two).
    """
    m, b = ct.shape[0] - 1, ct.shape[1]
    X, _, _, _, vec, _ = ws.views(b)
    g, e0, shift = vec[15], ws.expo[0, :b], ws.expo[1, :b]
    np.frexp(ct[0], out=(g, e0))
    np.frexp(ct[m], out=(g, shift))
    np.subtract(e0, shift, out=shift)
    shift += m // 2
    np.floor_divide(shift, m, out=shift)
    np.negative(e0, out=e0)
    p = ws.power[:, :b]
    np.ldexp(1.0, e0, out=p[0])
    np.ldexp(1.0, shift, out=g)
    for i in range(1, m + 1):
        np.multiply(p[i - 1], g, out=p[i])
    k0, k1 = (m + 2) // 2, (m + 1) // 2
    np.multiply(ct[m::-2], p[m::-2], out=X[0][:k0])
    X[0][k0:] = 0.0
    np.multiply(ct[m - 1 :: -2], p[m - 1 :: -2], out=X[1][:k1])
    X[1][k1:] = 0.0


def _plan(m: int, b: int, ws: _Workspace) -> list:
    """The views each step of :func:`_recursion` works on, for the first ``b`` polynomials.

    Rows ``k`` of the Routh array (``k = 0`` for ``s^m``) rotate through three buffers for the
    entries (``X``), twice their error bounds (``E``) and their magnitudes (``A``; rows 0 and 1
    are positive, their own magnitudes); ``tau`` and ``rho`` (per polynomial) likewise.
    """
    X, E, A, tmp, vec, _ = ws.views(b)
    mag = [X[0], X[1]] + A
    last, steps = m - 3, []
    for step in range(m - 2):
        ip, ic, i_n = step % 3, (step + 1) % 3, (step + 2) % 3
        ap, ac, an = (mag[k if k < 2 else 2 + (k - 2) % 3] for k in (step, step + 1, step + 2))
        real = (m - step) // 2  # entries of the new row
        s1 = slice(1, real + 1)
        padding = (X[i_n][real], E[i_n][real], an[real]) if step < last else ()  # read by the next step
        steps.append((
            step, X[ip][0], X[ic][0], X[ip][s1], X[ic][s1], X[i_n][:real], X[i_n][0], E[ip][s1], E[ic][s1],
            E[i_n][:real], E[i_n][0], ap[1], ac[1], ac[s1], an[:real], tmp[:real], vec[ip], vec[ic], vec[i_n],
            vec[3 + ip], vec[3 + ic], vec[3 + i_n], padding, step < last,
        ))
    return steps


def _recursion(m: int, b: int, tol: float, ws: _Workspace) -> None:
    """The Routh recursion with running rounding-error bounds on the two scaled rows of :func:`_scale`.

    Updates flag 0 (still clearly positive: the verdict) and flag 1 (in doubt) of ``ws``
    for the ``b`` polynomials of the chunk.  Row ``k + 1`` comes from rows ``k - 1`` and ``k``:
    ``n_j = p_(j+1) - t_j``, ``t_j = ratio c_(j+1)``, ``ratio = p_0 / c_0``.  With ``E`` the
    error bound of an entry (0 for the first two rows, which are exact):

    * ``|ratio - exact| <= r ratio``, ``r = 2.01 (E(p_0) / p_0 + E(c_0) / c_0) + 1.01 u``,
      valid because every pivot was decided with ``x > 2 E(x)`` (in the bounds ``ratio`` is at
      least ``tiny``, which covers a quotient that underflows);
    * ``E(n_j) = ratio (1 + r) E(c_(j+1)) + E(p_(j+1)) + (r + 1.01 u) |t_j| + 1.01 u |n_j|
      + tiny``.

    A first-column entry is clearly positive (negative) when it exceeds ``max(tol (|p_1| +
    |t_0|), 2 E)`` (is below minus that); anything else leaves the polynomial in doubt, so a
    confident verdict is the exact verdict on the rationals the floats represent.  Twice the
    bounds are carried (so the margin needs no doubling); their ``tiny`` parts are the same in
    every column of a row and are carried per polynomial (``tau``).  Only rows still clearly
    positive matter, and their ratios are positive, so ``|ratio| = ratio``.  The last row,
    ``s^0``, is ``z_0`` exactly (its chain of entries subtracts ``ratio * 0``), positive by
    the sign condition: it is not computed.  Padding entries are exact zeros.
    """
    *_, vec, flags = ws.views(b)
    ok, doubt, pos, neg, fail = flags[:5]
    ratio, q, a, k, sc, et, ratio_b = vec[6:13]
    one_u, four_u, u2, tiny2 = 1.0 + _U, 4.0 * _U, 2.0 * _U, 2.0 * _TINY
    for plan in ws.plans(m, b):
        (step, p0, c0, p_s, c_s, n_r, n0, ep_s, ec_s, e, e0, ap1, ac1, ac_s, an_r, t,
         tau_p, tau_c, tau_n, rho_p, rho_c, rho_n, padding, more) = plan
        np.divide(p0, c0, out=ratio)
        np.multiply(c_s, ratio, out=t)
        np.subtract(p_s, t, out=n_r)
        np.abs(n_r, out=an_r)
        # with q = 2E(p_0) / p_0 + 2E(c_0) / c_0 (0 for the exact first two rows):
        # a = ratio (1 + r) = ratio (1.005 q + 1 + 1.01 u), k = 2 ratio (r + 1.01 u) = ratio (2.01 q + 4.04 u)
        # ratio_b = max(ratio, 2^-900): a quotient that underflows is off by up to 2^-1075
        np.maximum(ratio, _TINY, out=ratio_b)
        if step == 0:
            np.multiply(ratio_b, one_u, out=a)
            np.multiply(ratio_b, four_u, out=k)
        else:
            if step > 1:
                np.add(rho_p, rho_c, out=q)
            np.multiply(rho_c if step == 1 else q, 1.005, out=a)
            a += one_u
            a *= ratio_b
            np.multiply(rho_c if step == 1 else q, 2.01, out=k)
            k += four_u
            k *= ratio_b
        # 2 E(n) = ((a 2E(c) + 2E(p)) + k |c|) + 2.02 u |n|, plus 2 tau(n) = (a 2 tau(c) + 2 tau(p)) + 2 tiny
        if step == 0:
            np.multiply(ac_s, k, out=e)
            tau_n.fill(tiny2)
        else:
            np.multiply(ec_s, a, out=e)
            if step > 1:
                e += ep_s
            np.multiply(ac_s, k, out=t)
            e += t
            np.multiply(tau_c, a, out=tau_n)
            if step > 1:
                tau_n += tau_p
            tau_n += tiny2
        np.multiply(an_r, u2, out=t)
        e += t
        for v in padding:
            v.fill(0.0)
        # margin = max(tol (|p_1| + |t_0|), 2 E(n_0))
        np.add(e0, tau_n, out=et)
        np.multiply(ac1, ratio, out=sc)
        sc += ap1
        sc *= tol
        np.maximum(sc, et, out=sc)  # NaN if either is: in doubt
        if more:
            np.divide(et, n0, out=rho_n)
        np.greater(n0, sc, out=pos)
        if pos.all():
            continue
        np.negative(sc, out=sc)
        np.less(n0, sc, out=neg)
        np.greater(ok, pos, out=fail)  # the first entry that is not clearly positive ...
        np.greater(fail, neg, out=fail)  # ... and not clearly negative either
        doubt |= fail
        ok &= pos
        if not ok.any():
            break


def _chunk(ct: np.ndarray, tol: float, ws: _Workspace, verdict: np.ndarray, confident: np.ndarray) -> None:
    """Verdicts of the ``b`` polynomials held column-wise in ``ct`` (shape ``(m+1, b)``, ``m >= 3``)."""
    m, b = ct.shape[0] - 1, ct.shape[1]
    X, _, _, _, vec, flags = ws.views(b)
    ok, doubt, tame = flags[0], flags[1], flags[5]
    low = np.minimum.reduce(ct, axis=0, out=vec[13])  # NaN propagates
    high = np.maximum.reduce(ct, axis=0, out=vec[14])
    np.greater_equal(low, _TAME_LOW, out=tame)
    tame &= high <= _TAME_HIGH
    if m > _TAME_DEGREE:
        tame.fill(False)  # the scaling of tame rows could leave the normal range
    np.copyto(ok, tame)
    doubt.fill(False)
    bad = cand = None
    if not tame.all():
        # Non-finite rows and zero leading coefficients are left to the caller (in doubt);
        # a positive leading coefficient with a zero or negative one (or the mirror image)
        # breaks the sign condition: not Hurwitz, certainly.  The rest are scaled like tame rows.
        rest = np.flatnonzero(~tame)
        sub = ct[:, rest]
        finite = np.isfinite(sub).all(axis=0)
        lead, lo, hi = sub[m], low[rest], high[rest]
        bad = rest[~finite | (lead == 0)]
        cand = rest[finite & (((lead > 0) & (lo > 0)) | ((lead < 0) & (hi < 0)))]
    with np.errstate(all="ignore"):  # rows already decided may divide by zero: harmless
        _scale(ct, ws)
        if cand is not None and cand.size:
            flip = cand[ct[m, cand] < 0]
            X[0][:, flip] *= -1.0
            X[1][:, flip] *= -1.0
            z = np.concatenate([X[0][: (m + 2) // 2, cand], X[1][: (m + 1) // 2, cand]])
            exact = (z.min(axis=0) >= _NORMAL) & (z.max(axis=0) < np.inf)
            ok[cand[exact]] = True
            bad = np.concatenate([bad, cand[~exact]])
        _recursion(m, b, tol, ws)
    verdict[:] = ok
    np.logical_not(doubt, out=confident)
    if bad is not None:
        confident[bad] = False


def _low_degree(c: np.ndarray, axis: int):
    """Degree 0, 1, 2 (no Routh step): Hurwitz iff the coefficients are finite, non-zero and of
    one sign; a non-finite coefficient or a zero leading one leaves the row in doubt."""
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(c).all(axis=axis)
        verdict = finite & ((c > 0).all(axis=axis) | (c < 0).all(axis=axis))
        return verdict, finite & (c.take(-1, axis=axis) != 0)


def _verdicts(c: np.ndarray, tol: float, columns: bool):
    """Verdicts of polynomials stored as rows (``c``, shape ``(N, m+1)``) or column-wise."""
    if c.ndim != 2:
        raise SpecError("coefficients", f"expected a 2-d array of coefficients, got shape {c.shape}")
    n_rows, m = (c.shape[1], c.shape[0] - 1) if columns else (c.shape[0], c.shape[1] - 1)
    verdict = np.zeros(n_rows, dtype=bool)
    confident = np.zeros(n_rows, dtype=bool)
    if n_rows == 0 or m < 0:  # no coefficients: the zero polynomial, left to the caller
        return verdict, confident
    if m < 3:
        verdict[:], confident[:] = _low_degree(c, axis=0 if columns else 1)
        return verdict, confident
    step = chunk_rows(m)
    ws = _workspace(m, min(step, n_rows))
    for start in range(0, n_rows, step):
        stop = min(start + step, n_rows)
        if columns:
            ct = c[:, start:stop]
        else:
            ct = ws.coef[:, : stop - start]
            np.copyto(ct, c[start:stop].T)
        _chunk(ct, tol, ws, verdict[start:stop], confident[start:stop])
    return verdict, confident


def hurwitz_float_verdicts(coeffs, tol: float = FLOAT_CONFIDENCE):
    """Float Routh test of a batch, with a confidence flag per polynomial.

    Parameters
    ----------
    coeffs : array_like, shape (N, m+1) or (m+1,)
        Coefficients, lowest power first.
    tol : float
        A first-column entry within ``tol`` (relative to the magnitude of the
        terms it was computed from) of zero leaves the verdict in doubt, and
        so does one not larger than twice its running rounding-error bound.

    Returns
    -------
    verdict, confident : ndarray of bool, shape (N,)
        ``verdict[i]`` is the float answer; where ``confident[i]`` holds it is
        the exact answer for the rationals the floats represent.  A zero or
        wrong-signed coefficient makes ``verdict`` False with certainty (a
        necessary condition); non-finite coefficients or a zero leading one
        leave the row in doubt.

    Notes
    -----
    Each polynomial is scaled exactly by powers of two (``s -> 2^k s`` and an
    overall factor), so ``c`` and ``2^j c`` get the same verdict; then the
    Routh first column is computed with a running rounding-error bound for
    every entry (:func:`_recursion`).

    Examples
    --------
    >>> from kharitonov_ude.stability._routh import hurwitz_float_verdicts
    >>> hurwitz_float_verdicts([[6, 11, 6, 1], [1, 1, 1, 1], [1, -1, 1, 1]])   # (s+1)(s+2)(s+3); (s+1)(s^2+1)
    (array([ True, False, False]), array([ True, False,  True]))
    """
    return _verdicts(np.atleast_2d(np.asarray(coeffs, dtype=float)), tol, columns=False)


def float_verdicts_columns(columns: np.ndarray, tol: float = FLOAT_CONFIDENCE):
    """:func:`hurwitz_float_verdicts` of polynomials stored column-wise.

    ``columns[i, k]`` is the coefficient of ``s**i`` of polynomial ``k``
    (shape ``(m+1, N)``); the batched Monte Carlo builds its samples this way,
    and they are read in place, without a copy.

    Examples
    --------
    >>> import numpy as np
    >>> from kharitonov_ude.stability._routh import float_verdicts_columns
    >>> float_verdicts_columns(np.array([[6, 11, 6, 1], [1, 1, 1, 1]]).T)
    (array([ True, False]), array([ True, False]))
    """
    return _verdicts(np.asarray(columns, dtype=float), tol, columns=True)
