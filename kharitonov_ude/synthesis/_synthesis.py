"""Gain synthesis: error-feedback gains K and the largest admissible filter T.

For a fixed ``T`` every test polynomial of the family (:meth:`UDEDesign.family`:
the vertices, or the ends of the Kharitonov segments and of the segments
over an uncertain gain) is affine in ``K``: ``Pc = A + (r - 1) B + r sum f_j C_j``
with ``A = Df (Pm + Pk)``.  Hurwitz stability is not convex in the
coefficients, but this inner approximation is (Henrion, Sebek & Kucera,
"Positive polynomials and robust stabilization with fixed-order
controllers", IEEE TAC 48(7), 2003): for a Hurwitz *central* polynomial ``d``
of the same degree ``m``,

    Re[p(jw) d(-jw)] > 0 for all real w   implies   p is Hurwitz

(the phase of ``p(jw)`` stays within 90 degrees of that of ``d(jw)``, so both
wind alike).  ``Re[p(jw) d(-jw)] = r(w^2)`` with ``r`` a polynomial of degree
``m`` in ``x = w^2``, linear in ``p``; ``r(x) > 0`` on ``x >= 0`` is the
sum-of-squares condition ``r = s0(x) + x s1(x)`` with Gram matrices
``Q0, Q1 >= eps I``: a small semidefinite program linear in ``K``.  Being
linear in ``p``, the condition at both ends of a segment with one central
polynomial holds along the whole segment.  We maximise the common slack
``eps`` (a design with margin, not merely a feasible one), update the
central polynomials from the solution, and search ``T`` outside.  For a
decay rate ``alpha`` the condition is applied to ``p(s - alpha)`` at all
corners of the family's polytope with one common central polynomial; it
then holds on the whole polytope.

Unless told otherwise the synthesis requires the decay rate ``alpha`` =
half the slowest decay rate of the reference model (``0.5 min(-Re(roots of
Pm))``, issue 12); ``alpha=0`` asks for robust stability only.

The approximation is conservative; the exact tests are not.  Near the
largest ``T`` the weakest mode of the family is lightly damped and its
frequency moves with ``K``; a central polynomial whose weak mode sits at
another frequency cannot certify it, so the continuation stalls short of the
optimum (measured on nine random n = 3 cases: 16-90 % of the T finally
found, median 72 %; on n = 2 cases 97-100 %).  The search therefore
also seeds from the corners of the gain box and polishes the gains by a
pattern search on the (float) supremum of the admissible ``T``, then runs
the SOS continuation again from there.

A design is returned only after the exact family verdict
(:func:`kharitonov_ude.check_design`) and, with ``alpha``, the exact
decay-rate test have passed (:mod:`._verify`), and the reported ``T`` is the
supremum of the exact admissible set at the found ``K``
(:func:`kharitonov_ude.admissible_T`) where that covers the family, else
found by bisection on the exact verdict.  cvxpy is imported only when a
program is built (:class:`._sos.SOSProgram`).

A loop written in physical parameters (:class:`kharitonov_ude.ParametricUDEDesign`,
``den(s, q) y = num(q) u + d``: an uncertain inertia in the leading
coefficient, an actuator lag) is synthesised on its own family, not on a
coefficient box around it: each member divided by ``num(q)`` (one strict sign)
is again affine in ``K`` with ``d Pc / d k_j = Df(T s) s^(j-1)``
(:mod:`._testset`); a box or affine family takes its exact test set, a
multilinear one the certificate at all vertices of the box with one common
central polynomial (the family lies in their convex hull), and every step is
decided by :func:`kharitonov_ude.check` (the mapping theorem for a
multilinear family, whose ``T`` is then found by bisection).
"""

from __future__ import annotations

import numpy as np

from .._errors import SpecError
from .._validate import real_number, real_vector
from ..families._kinds import is_kind, ude_loop
from ..families._model import UDEDesign
from ..families._parametric_models import ParametricUDEDesign
from ._result import STATUSES, SynthesisResult
from ._search import Search
from ._verify import Requirements, finish, no_design

__all__ = ["SynthesisResult", "synthesize", "STATUSES"]

#: ``alpha=DEFAULT`` (the default): half the reference model's decay rate.
DEFAULT = "default"


def _validate(design, k_bound, alpha, zeta):
    from ._performance import default_alpha, reference_decay_rate

    design = ude_loop("design", design)
    n = design.n
    if is_kind(design, "parametric_ude"):
        family = design.with_k((0.0,) * n).family_for_all_T()  # the class does not depend on k or T
        if family.is_mapping:
            free = [nm for nm, lo, hi in zip(family.names, family.lower, family.upper) if lo != hi]
            if family.dependence != "multilinear":
                raise SpecError("plant.den", f"the coefficients of Pc are {family.dependence} in the parameters "
                                f"({', '.join(free)}): the gain synthesis needs them affine or multilinear (a power "
                                "of a parameter leaves the convex hull of the box's vertex polynomials)")
    if k_bound is None:
        kb = (10.0 * max(1.0, max(abs(a) for a in design.reference.am)),) * n
    elif hasattr(k_bound, "__len__") and not isinstance(k_bound, (str, bytes)):
        kb = real_vector("k_bound", k_bound, n, "one bound per gain, n = len(plant.a)")
    else:
        kb = (real_number("k_bound", k_bound),) * n
    for v in kb:
        if not v > 0:
            raise SpecError("k_bound", f"expected a gain bound > 0, got {v!r}")
    reference = reference_decay_rate(design)
    is_default = alpha is None or (isinstance(alpha, str) and alpha == DEFAULT)
    if is_default:
        alpha = default_alpha(design)
    else:
        alpha = real_number("alpha", alpha)
        if alpha < 0:
            raise SpecError("alpha", f"expected a decay rate >= 0, got {alpha!r}")
    if zeta is not None:
        zeta = real_number("zeta", zeta)
        if not 0 <= zeta < 1:
            raise SpecError("zeta", f"expected a damping ratio in [0, 1), got {zeta!r}")
        if zeta == 0:
            zeta = None
    return tuple(kb), Requirements(alpha or None, is_default and alpha > 0, zeta, reference)


def synthesize(design: UDEDesign | ParametricUDEDesign, k_bound=None, alpha: float | str | None = DEFAULT, *, zeta: float | None = None,
               rel_tol: float = 1e-3, max_solves: int = 200, polish: bool = True,
               backoff: float = 0.1) -> SynthesisResult:
    """Gains ``K`` with ``|k_i| <= k_bound`` that maximise the admissible filter time constant ``T``.

    Parameters
    ----------
    design : UDEDesign or ParametricUDEDesign
        Plant box, reference model, filter and input gain (a number or an
        interval), or a loop around a plant in physical parameters (its
        coefficients affine or multilinear in them); its ``k`` and ``T`` are
        ignored (a ParametricUDEDesign needs no ``T``).
    k_bound : float or sequence of float, optional
        Bound on ``|k_i|`` (one for all gains, or one per gain).  Default
        ``10 * max(1, max |am_i|)``.
    alpha : float, optional
        Require the decay rate ``alpha``: every root of every member of the
        family at real part ``< -alpha``.  Default (``"default"`` or None):
        half the reference model's decay rate, ``0.5 min(-Re(roots of Pm))``
        (none when ``Pm`` is not Hurwitz); ``0``: robust stability only.
    zeta : float, optional
        Also require the damping ratio ``zeta`` (``0 <= zeta < 1``): every
        root of every member with ``-Re(s) / |s| >= zeta``.  Checked on each
        candidate with the damping-ratio estimate (sampled members of the
        polytope's edges; for a family multilinear in its parameters the
        certified bound of sub-box vertex polytopes), not in the semidefinite
        programs.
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
        Never raises for an infeasible request or a failed solve: see
        ``status``.  Always with the design's exact decay rate and its
        damping ratio.

    Raises
    ------
    SpecError
        Bad input: a bound that is not > 0, a negative ``alpha``, a ``zeta``
        outside ``[0, 1)``, not a UDE loop, a loop in parameters whose ``Pc``
        holds a power of one (``w^2``).

    Warns
    -----
    KharitonovWarning
        When the family decays more slowly than the reference model (and for
        a reference model or ``Pm + Pk`` that is not Hurwitz, as
        :func:`check_design` does).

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
    4. When the exact set of ``T`` meeting the decay rate at ``K`` has a
       hole, the pattern search runs once more on the interval holding a
       ``T`` inside its widest interval (kept when that ends higher).
    5. The result is verified exactly (:func:`check_design`, or :func:`check`
       for a loop in parameters, and the exact decay rate).  ``requirement_T``
       is the exact set of ``T`` at ``K`` meeting the requirement (it may be
       disconnected: :func:`admissible_T`, with ``alpha`` the stability set of
       the shifted edges in ``T``; for a multilinear family the certified
       interval, else a bisection on the exact verdict); ``T`` is the supremum
       of its widest interval and ``T_design = T / (1 + backoff)`` (the middle
       of an interval narrower than that, as ``message`` says) is certified
       (SOS with the gains fixed) and verified.

    Examples
    --------
    ``x' = f x + u``, ``0.5 <= f <= 2``, ``Pm = s + 1``: with ``Pk = k1`` the
    worst vertex is ``Pc = T s^2 + (1 + (k1 - 1) T) s + 1 + k1``, Hurwitz iff
    ``T < 1 / (1 - k1)`` for ``k1 < 1``; so ``|k1| <= 0.5`` gives ``k1 = 0.5``
    and ``T < 2`` (``alpha=0``: robust stability only), and a larger bound
    makes every ``T`` admissible:

    >>> import kharitonov_ude as ku
    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5, alpha=0)
    >>> r.k, r.T, r.status, r.robustly_stable
    ((0.5,), 2.0, 'converged', True)
    >>> ku.synthesize(ku.example("first-order"), k_bound=10, alpha=0).status
    'unbounded'

    By default the family must decay at least at half the reference model's
    rate (here 0.5):

    >>> r = ku.synthesize(ku.example("first-order"), k_bound=0.5)
    >>> r.alpha, r.alpha_default, r.decay_rate >= 0.5
    (0.5, True, True)

    The servo with a spring that may push (the README's worked example):

    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),
    ...                     ku.ReferenceModel([25, 10], bm=25))
    >>> r = ku.synthesize(soft, k_bound=20, alpha=0)
    >>> r.k, round(r.T, 9)                      # T = (35 + sqrt(2215)) / 165
    ((20.0, 20.0), 0.497356282)
    >>> ku.synthesize(soft, k_bound=20, alpha=10).status   # roots left of -10 need k1 > 75
    'infeasible'

    The same servo written in its physical parameters, with the inertia ``J``
    known to 10 % (it sits in the leading coefficient): the family itself
    admits a larger ``T`` than the coefficient box around it, and
    ``r.design`` is the loop in parameters with the gains found:

    >>> servo = ku.ParametricUDEDesign("J*s^2 + bs*s + ks", {"J": (3.6e-4, 4.4e-4), "bs": (-0.006, 0.01),
    ...     "ks": (-0.04, 0.17)}, ku.ReferenceModel([25, 10], 25), a=[0, 0], b_nominal=2500)
    >>> r = ku.synthesize(servo, k_bound=20, alpha=0)
    >>> r.k, round(r.T, 3), r.method, ku.check(r.design).robustly_stable
    ((20.0, 20.0), 0.493, 'vertices', True)
    >>> round(ku.synthesize(servo.coefficient_box(), k_bound=20, alpha=0).T, 3)
    0.344
    """
    kb, req = _validate(design, k_bound, alpha, zeta)
    rel_tol = real_number("rel_tol", rel_tol)
    if not 0 < rel_tol < 1:
        raise SpecError("rel_tol", f"expected a number in (0, 1), got {rel_tol!r}")
    backoff = real_number("backoff", backoff)
    if not backoff > 0:
        raise SpecError("backoff", f"expected a number > 0, got {backoff!r}")
    if isinstance(max_solves, bool) or not isinstance(max_solves, int) or max_solves < 1:
        raise SpecError("max_solves", f"expected a whole number >= 1, got {max_solves!r}")
    search = Search(design, np.array(kb, dtype=float), req.alpha, int(max_solves), req.zeta)
    started = search.start()
    if started is None:
        return no_design(search, kb, req)
    k, Tc = started
    k, Tc, eig, status = search.continuation(k, Tc, rel_tol)
    if polish and status != "unbounded":
        k, Tc, eig, status = _polish(search, k, Tc, eig, status, rel_tol, backoff)
        k, Tc, eig = _reconnect(search, k, Tc, eig, req, backoff)
    return finish(search, k, Tc, eig, status, kb, req, backoff)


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


def _reconnect(search: Search, k, Tc, eig, req, backoff):
    """Gains whose decay-rate requirement holds on one wide interval, when the found ones leave a hole.

    The continuation and the polish push the end of the interval of ``T``
    that holds ``Tc``; with a decay rate that interval can come loose from
    the small ``T`` (the requirement fails in between), and the design then
    goes into the widest interval of the exact set (:func:`._verify.design_T`),
    which ends lower.  The pattern search is run again on the interval that
    holds a ``T`` inside that widest one, and its gains are taken when the
    widest interval of their exact set ends higher (every answer exact).
    """
    from ._requirement import decay_T_set, widest_interval
    from ._tsets import interval_containing

    if req.alpha is None or req.zeta is not None:
        return k, Tc, eig
    found = decay_T_set(search.gains(k), req.alpha)
    if not found or interval_containing(found, Tc) is None:
        return k, Tc, eig
    lo, hi = widest_interval(found)
    if interval_containing(((lo, hi),), Tc) or hi is None:
        return k, Tc, eig
    T0 = hi / (1 + backoff) if hi / (1 + backoff) > lo else (lo + hi) / 2
    tau0 = search.tau(k, T0)
    if not tau0:  # the float guide disagrees with the exact set at T0: keep the verified design
        return k, Tc, eig
    k2, _ = search.polish(np.asarray(k, dtype=float), T0, tau0)
    again = decay_T_set(search.gains(k2), req.alpha)
    if not again:
        return k, Tc, eig
    lo2, hi2 = widest_interval(again)
    if hi2 is not None and hi2 <= hi:
        return k, Tc, eig
    T2 = (2 * lo2 if lo2 else T0) if hi2 is None else (hi2 / (1 + backoff) if hi2 / (1 + backoff) > lo2
                                                        else (lo2 + hi2) / 2)
    if not search.stable(k2, T2):  # pragma: no cover - an interior point of the exact set
        return k, Tc, eig
    return k2, T2, None
