"""Gain synthesis: error-feedback gains K and the largest admissible filter T.

For a fixed ``T`` every vertex polynomial ``Pc = (1 + T s)(Pm + Pk) + T s f``
is affine in ``K``.  Hurwitz stability is not convex in the coefficients, but
this inner approximation is (Henrion, Sebek & Kucera, "Positive polynomials
and robust stabilization with fixed-order controllers", IEEE TAC 48(7), 2003):
for a Hurwitz *central* polynomial ``d`` of the same degree ``m``,

    Re[p(jw) d(-jw)] > 0 for all real w   implies   p is Hurwitz

(the phase of ``p(jw)`` stays within 90 degrees of that of ``d(jw)``, so both
wind alike).  ``Re[p(jw) d(-jw)] = r(w^2)`` with ``r`` a polynomial of degree
``m`` in ``x = w^2``, linear in ``p``; ``r(x) > 0`` on ``x >= 0`` is the
sum-of-squares condition ``r = s0(x) + x s1(x)`` with Gram matrices
``Q0, Q1 >= eps I``: a small semidefinite program linear in ``K``.  We
maximise the common slack ``eps`` (a design with margin, not merely a
feasible one), update the central polynomials from the solution, and search
``T`` outside.  For a decay rate ``alpha`` the condition is applied to
``p(s - alpha)`` at all ``2^n`` corners of the box with one common central
polynomial; being linear in ``p`` it then holds on the whole box.

The approximation is conservative; the exact tests are not.  Near the
largest ``T`` the weakest mode of the family is lightly damped and its
frequency moves with ``K``; a central polynomial whose weak mode sits at
another frequency cannot certify it, so the continuation stalls short of the
optimum (measured on nine random n = 3 cases: 16-90 % of the T finally
found, median 72 %; on n = 2 cases 97-100 %).  The search therefore
also seeds from the corners of the gain box and polishes the gains by a
pattern search on the (float, exact-to-1e-9) supremum of the admissible
``T``, then runs the SOS continuation again from there.

A design is returned only after the exact vertex test (and, with ``alpha``,
the exact decay-rate test) has passed, and the reported ``T`` is the
supremum of the exact admissible set at the found ``K``
(:func:`kharitonov_ude.admissible_T`).  cvxpy is imported only when a
program is built (:class:`._sos.SOSProgram`).
"""

from __future__ import annotations

import numpy as np

from .._errors import SpecError
from .._validate import real_number, real_vector
from ..families._model import UDEDesign
from ._result import STATUSES, SynthesisResult, fmt_vec
from ._search import Search, decay_ok_exact
from ._tsets import bisect, interval_containing

__all__ = ["SynthesisResult", "synthesize", "STATUSES"]


def _validate(design, k_bound, alpha):
    if not isinstance(design, UDEDesign):
        raise SpecError("design", f"expected a UDEDesign, got {type(design).__name__}")
    n = design.n
    if k_bound is None:
        kb = (10.0 * max(1.0, max(abs(a) for a in design.reference.am)),) * n
    elif hasattr(k_bound, "__len__") and not isinstance(k_bound, (str, bytes)):
        kb = real_vector("k_bound", k_bound, n, "one bound per gain, n = len(plant.a)")
    else:
        kb = (real_number("k_bound", k_bound),) * n
    for v in kb:
        if not v > 0:
            raise SpecError("k_bound", f"expected a gain bound > 0, got {v!r}")
    if alpha is not None:
        alpha = real_number("alpha", alpha)
        if alpha < 0:
            raise SpecError("alpha", f"expected a decay rate >= 0, got {alpha!r}")
        if alpha == 0:
            alpha = None
    return tuple(kb), alpha


def synthesize(design: UDEDesign, k_bound=None, alpha: float | None = None, *, rel_tol: float = 1e-3,
               max_solves: int = 200, polish: bool = True, backoff: float = 0.1) -> SynthesisResult:
    """Gains ``K`` with ``|k_i| <= k_bound`` that maximise the admissible filter time constant ``T``.

    Parameters
    ----------
    design : UDEDesign
        Plant box and reference model; its ``k`` and ``T`` are ignored.
    k_bound : float or sequence of float, optional
        Bound on ``|k_i|`` (one for all gains, or one per gain).  Default
        ``10 * max(1, max |am_i|)``.
    alpha : float, optional
        Also require the decay rate ``alpha``: every root of every member of
        the family at real part ``< -alpha``.
    rel_tol : float
        The SOS continuation stops when a relative step in ``T`` of this size fails.
    max_solves : int
        Limit on the number of semidefinite programs.
    polish : bool
        Seed from the corners of the gain box and refine the gains by a
        pattern search on the supremum of the admissible ``T`` (default).
        With False only the SOS continuation from the start gains runs.
    backoff : float
        ``T_design = T / (1 + backoff)``: the design returned and certified
        lies this far inside the admissible interval.

    Returns
    -------
    SynthesisResult
        Never raises for an infeasible request or a failed solve: see ``status``.

    Raises
    ------
    SpecError
        Bad input: a bound that is not > 0, a negative ``alpha``, not a design.

    Notes
    -----
    1. Start: ``K = 0`` when ``Pm`` is Hurwitz (roots left of ``-alpha``),
       else an SOS program on ``Pm + Pk``; then a small ``T`` that passes the
       exact test.
    2. SOS continuation: from a verified ``(K, T_c)`` whose admissible
       interval ends at ``tau``, solve for max-slack gains at
       ``tau (1 + gamma)`` with the central polynomials of ``(K, tau / (1 + gamma))``;
       on an exactly verified success re-centre (central polynomials of the
       new design) and double ``gamma``, else halve it.
    3. Polish (optional): the best of the continuation and the gain-box
       corners is refined by a pattern search on ``tau(K)`` and the
       continuation is run again from it.
    4. The result is verified exactly; ``T`` is the supremum of the exact
       admissible interval at ``K`` and ``T_design = T / (1 + backoff)`` is
       certified (SOS with the gains fixed) and verified.

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``Pm = s + 1``: with ``Pk = k1`` the
    worst vertex is ``Pc = T s^2 + (1 + (k1 - 1) T) s + 1 + k1``, Hurwitz iff
    ``T < 1 / (1 - k1)`` for ``k1 < 1``; so ``|k1| <= 0.5`` gives ``k1 = 0.5``
    and ``T < 2``, and a larger bound makes every ``T`` admissible:

    >>> import kharitonov_ude as ku
    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5)
    >>> r.k, r.T, r.status, r.robustly_stable
    ((0.5,), 2.0, 'converged', True)
    >>> ku.synthesize(ku.example("first-order"), k_bound=10).status
    'unbounded'

    The servo with a spring that may push (the README's worked example):

    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),
    ...                     ku.ReferenceModel([25, 10], bm=25))
    >>> r = ku.synthesize(soft, k_bound=20)
    >>> r.k, round(r.T, 9)                      # T = (35 + sqrt(2215)) / 165
    ((20.0, 20.0), 0.497356282)
    >>> ku.synthesize(soft, k_bound=20, alpha=10).status   # roots left of -10 need k1 > 75
    'infeasible'
    """
    kb, alpha = _validate(design, k_bound, alpha)
    rel_tol = real_number("rel_tol", rel_tol)
    if not 0 < rel_tol < 1:
        raise SpecError("rel_tol", f"expected a number in (0, 1), got {rel_tol!r}")
    backoff = real_number("backoff", backoff)
    if not backoff > 0:
        raise SpecError("backoff", f"expected a number > 0, got {backoff!r}")
    if isinstance(max_solves, bool) or not isinstance(max_solves, int) or max_solves < 1:
        raise SpecError("max_solves", f"expected a whole number >= 1, got {max_solves!r}")
    search = Search(design, np.array(kb, dtype=float), alpha, int(max_solves))
    started = search.start()
    if started is None:
        return _no_design(search, kb, alpha)
    k, Tc = started
    k, Tc, eig, status = search.continuation(k, Tc, rel_tol)
    if polish and status != "unbounded":
        k, Tc, eig, status = _polish(search, k, Tc, eig, status, rel_tol, backoff)
    return _finish(search, k, Tc, eig, status, kb, alpha, backoff)


def _polish(search: Search, k, Tc, eig, status, rel_tol, backoff):
    """Best of the continuation and the gain-box corners, refined by a pattern
    search on the guide's ``tau(K)``, then the SOS continuation once more."""
    tau = search.tau(k, Tc)
    for seed in search.seeds():
        if tau is None:
            break
        T0 = search.first_T(seed, exact=False) if search.small_T_ok(seed) else None
        if T0 is None:
            continue
        t = search.tau(seed, T0)
        if (t is None or t > tau) and search.stable(seed, T0):  # the guide proposes, the exact test decides
            k, Tc, tau, eig = seed, T0, t, None
    k_p, tau_p = search.polish(k, Tc, tau)
    if tau_p is None:
        if search.stable(k_p, Tc):
            return k_p, Tc, None, "unbounded"
        return k, Tc, eig, status  # pragma: no cover - the guide erred; keep the verified design
    if tau_p <= tau:
        return k, Tc, eig, status
    T1 = max(Tc, tau_p / (1 + backoff))
    if not search.stable(k_p, T1):
        T1 = Tc
        if not search.stable(k_p, Tc):  # pragma: no cover - the guide erred; keep the verified design
            return k, Tc, eig, status
    k, tau, eig = k_p, tau_p, None
    k2, T2, eig2, status = search.continuation(k, T1, rel_tol)
    t2 = search.tau(k2, T2)
    if t2 is None or t2 >= tau:
        return k2, T2, eig2, status
    return k, T1, eig, status


def _no_design(search: Search, kb, alpha) -> SynthesisResult:
    failed = [s for s in search.failures if s not in ("optimal", "infeasible", "infeasible_inaccurate")]
    if not failed:
        status = "infeasible"
        what = f"has all its roots left of -{alpha:g}" if alpha else "is Hurwitz"
        message = (f"no gains with |k_i| <= {fmt_vec(kb)} found for which Pm + Pk {what} "
                   "(small filter time constants need it)")
    else:
        status = "inaccurate" if all("inaccurate" in s for s in failed) else "solver_error"
        message = "; ".join(search.failures[s] for s in failed)
    return SynthesisResult(None, None, status, False, None, None, search.solver_time, search.solves, (), None,
                           message, kb, alpha, None)


def _finish(search: Search, k, Tc, eig, status, kb, alpha, backoff) -> SynthesisResult:
    from ..analysis._trange import admissible_T

    d = search.gains(k)
    intervals = admissible_T(d).intervals
    iv = interval_containing(intervals, Tc)
    if iv is None:  # pragma: no cover - Tc passed the exact vertex test
        raise ArithmeticError(f"the exact admissible set {intervals} misses the verified T = {Tc!r}")
    lo, T_sup = iv
    if alpha is not None:
        T_sup = _decay_sup(search, d, Tc, alpha, T_sup)
    T_design = Tc
    if T_sup is not None and lo < T_sup / (1 + backoff) and search.stable(k, T_sup / (1 + backoff)):
        T_design = T_sup / (1 + backoff)
    # The certificate of the returned design itself: gains fixed, central
    # polynomials its own vertices (or shifted centre member).
    got = search.sdp(T_design, search.centrals(k, T_design), lo=np.asarray(k), hi=np.asarray(k))
    eig = got[2] if got is not None else None
    rate = None
    if alpha is not None:
        from ..analysis._margins import decay_rate

        rate = decay_rate(d.with_T(T_design))
    if T_sup is not None:
        what = f"admissible up to T = {T_sup:.9g}"
    else:
        what = "every T > 0 is admissible" if lo == 0 else f"every T > {lo:.9g} is admissible"
    message = f"gains verified exactly at T = {T_design:.6g}; {what}"
    if eig is None:
        message += "; no SOS certificate with the gains fixed (the exact test decides)"
    for warning in d.with_T(T_design).warn():  # once, as check_design would (KharitonovWarning)
        message += f"; warning: {warning}"
    notes = [m for st, m in search.failures.items() if st != "optimal"]
    if notes:
        message += "; solver notes: " + "; ".join(sorted(set(notes)))
    return SynthesisResult(d.k, T_sup, status, True, T_design, eig, search.solver_time, search.solves, intervals,
                           rate, message, kb, alpha, d.with_T(T_design))


def _decay_sup(search: Search, d: UDEDesign, Tc: float, alpha: float, cap: float | None) -> float:
    """Supremum of the ``T`` interval around ``Tc`` where the exact decay rate is at least ``alpha``.

    The float guide proposes it; the exact test must then hold just below and
    fail just above (1e-6 relative), else the exact test is bisected.
    """
    ok = lambda t: decay_ok_exact(d, t, alpha)  # noqa: E731
    guess = search.tau(d.k, Tc)
    eps = 1e-6
    if guess and guess > Tc and (cap is None or guess <= cap):
        below = max(Tc, guess * (1 - eps))
        if ok(below) and not ok(guess * (1 + eps)):
            return guess
    # Fallback: step up from Tc on the exact test, then bisect.
    good, t = Tc, Tc
    while True:
        t *= 1.1
        if cap is not None and t >= cap:
            t = cap
        if not ok(t):
            return bisect(ok, good, t, rel=eps)
        good = t
        if t == cap:  # pragma: no cover - a decay rate alpha > 0 fails before the stability limit
            return cap

