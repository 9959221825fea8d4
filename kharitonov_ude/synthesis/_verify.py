"""The returned design: exact verdict, exact ``T`` range (or its fallback), performance figures, the result.

Every design returned has passed :func:`kharitonov_ude.check_design` (the exact
verdict on the family's exact test set) at ``T_design``, and with a decay-rate
requirement the exact decay-rate test.  The set of ``T`` where the requirement
holds at the gains found is exact where it can be (:func:`kharitonov_ude.admissible_T`;
with a decay rate :func:`._requirement.decay_T_set`) and may be disconnected:
the design goes into its widest interval, at its supremum ``T`` over
``1 + backoff``, or at its middle when the interval is narrower than the
back-off, and the message says so.  Where no exact set applies (a multilinear
family: the certified bounds of ``admissible_T_bounds``; a damping estimate;
else a bisection on the exact verdict), only the interval from the verified
``T`` up is known, and the report says so.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._errors import KharitonovWarning, SpecError
from ._requirement import MAX_EXACT_EDGES, widest_interval
from ._result import SynthesisResult, fmt_intervals, fmt_vec
from ._checks import damping_ok, decay_ok_exact, family_stable, filter_loop_ok, is_parametric
from ._search import Search
from ._tsets import bisect, interval_containing

__all__ = ["Requirements", "paper_family", "exact_T_range", "certified_T_bounds", "supremum", "requirement_T_set", "design_T", "finish",
           "no_design",
           "ADMISSIBLE_T_READS_THE_FAMILY"]

#: Relative distance of the checks just below and above a supremum found by bisection.
SUP_RTOL = 1e-6
#: A supremum search that passes ``T_c`` times this reports the interval unbounded.
SUP_SPAN = 2.0**40

#: Whether :func:`kharitonov_ude.admissible_T` decides every UDE family (any filter, an uncertain
#: gain): it reads ``design.family``; its answers for other families are still cross-checked
#: against the exact verdict.
ADMISSIBLE_T_READS_THE_FAMILY = True


class Requirements:
    """What the design must meet: ``alpha`` (None: no decay rate), whether it is the default, ``zeta``."""

    def __init__(self, alpha, alpha_default: bool, zeta, reference_rate: float | None):
        self.alpha = alpha
        self.alpha_default = alpha_default
        self.zeta = zeta
        self.reference_rate = reference_rate


def paper_family(design) -> bool:
    """The paper's family: filter ``1 / (T s + 1)`` and a known gain ``b = b0`` (``Pc`` of eq. (19)),
    a canonical design (a loop in physical parameters is cross-checked instead)."""
    if is_parametric(design):
        return False
    return design.default_filter and not design.plant.b_uncertain and design.gain_ratio() == 1


def exact_T_range(design, T: float):
    """``(intervals, note)``: the exact admissible ``T`` set at the design's gains, or None and why not.

    :func:`kharitonov_ude.admissible_T` decides the paper's family exactly.
    Other families are asked only when :data:`ADMISSIBLE_T_READS_THE_FAMILY`
    is set, and its answer is then used only if it agrees with the exact
    verdict on every piece (a point inside each interval and each gap, and
    both sides of every finite end).  A refusal (``SpecError``) is a None.
    """
    from ..analysis._trange import admissible_T

    why = ("the exact admissible T set (admissible_T) covers the paper's filter 1/(Ts + 1) with a known gain "
           "b = b0 only")
    if not (paper_family(design) or ADMISSIBLE_T_READS_THE_FAMILY):
        return None, why
    if is_parametric(design) and not design.has_finite_T_test_set():
        return None, ("the family is multilinear in its parameters: admissible_T gives certified bounds on T "
                      "(mapping theorem), not an exact set")
    try:
        intervals = admissible_T(design).intervals
    except SpecError as exc:
        return None, f"admissible_T refuses this design ({exc})"
    if paper_family(design):
        return intervals, None
    if interval_containing(intervals, T) is None:
        return None, why
    ends = sorted({x for iv in intervals for x in iv if x})
    for lo, hi in intervals:
        inside = (2 * lo if lo > 0 else 2 * T) if hi is None else (lo + hi) / 2
        if not family_stable(design, inside):
            return None, why
    gaps = [(0.0, intervals[0][0])] if intervals[0][0] > 0 else []
    gaps += [(a[1], b[0]) for a, b in zip(intervals, intervals[1:])]
    for a, b in gaps:
        if family_stable(design, (a + b) / 2):
            return None, why
    for x in ends:
        if family_stable(design, x * (1 + SUP_RTOL)) == family_stable(design, x * (1 - SUP_RTOL)):
            return None, why
    return intervals, None


def certified_T_bounds(design, Tc: float, alpha):
    """For a loop in physical parameters with no finite test set (multilinear): the certified bounds of
    :func:`kharitonov_ude.admissible_T_bounds` on the interval of ``T`` that holds ``Tc`` where every root
    of every member lies left of ``-alpha`` (robust stability when ``alpha`` is None), certified upwards
    from ``Tc``, when the search for them converged (to their tolerance, 1e-3); an interval that the tested
    members leave unbounded is certified up to ``Tc`` times :data:`SUP_SPAN` (``T_max_upper`` None).  Else
    None (the bisection on the exact verdict decides).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> lag = ku.ParametricUDEDesign("(s^2 + b*s + 400)*(tau*s + 1)", {"b": (-16, 25), "tau": (0.001, 0.02)},
    ...                              ku.ReferenceModel([25, 10]), a=[0, 0], b_nominal=1)
    >>> b = certified_T_bounds(lag, 0.01, None)    # robust stability, certified upwards from T = 0.01
    >>> b.certified[0][0], round(b.T_max_lower, 5), round(b.T_max_upper, 5)
    (0.01, 0.06437, 0.06444)
    >>> certified_T_bounds(ku.example("servo"), 0.01, None) is None     # an exact T set applies
    True
    """
    from ..analysis._trange_bounds import admissible_T_bounds

    if not is_parametric(design) or design.has_finite_T_test_set():
        return None
    bounds = admissible_T_bounds(design, alpha=alpha or 0, from_T=Tc)
    if bounds.T_max_upper is None:  # every tested member stable above Tc: certify up to the span instead
        bounds = admissible_T_bounds(design, alpha=alpha or 0, from_T=Tc, T_cap=Tc * SUP_SPAN)
    if not bounds.converged or not bounds.certified:
        return None
    return bounds


def supremum(ok, Tc: float, guess, cap=None):
    """Supremum of the ``T`` interval around ``Tc`` (``ok(Tc)`` holds) where ``ok`` holds.

    The float guide's ``guess`` is accepted when ``ok`` holds just below it and
    fails just above (``SUP_RTOL`` relative); otherwise ``T`` steps up from
    ``Tc`` by 10 % on ``ok`` itself and the first failing step is bisected.
    None when ``ok`` still holds at ``Tc * SUP_SPAN`` (without a ``cap``).
    """
    if guess and guess > Tc and (cap is None or guess <= cap):
        if ok(max(Tc, guess * (1 - SUP_RTOL))) and not ok(guess * (1 + SUP_RTOL)):
            return guess
    good, t = Tc, Tc
    while True:
        t *= 1.1
        if cap is not None and t >= cap:
            t = cap
        if cap is None and t > Tc * SUP_SPAN:
            return None
        if not ok(t):
            return bisect(ok, good, t, rel=SUP_RTOL)
        good = t
        if t == cap:  # pragma: no cover - a requirement beyond stability fails before the stability limit
            return cap


def requirement_T_set(search: Search, d, Tc, req: Requirements):
    """The set of ``T`` at the gains of ``d`` where the requirement holds, found around the verified ``Tc``.

    Returns ``(intervals, exact, T_sup, how, extras)``: ``intervals`` the open
    intervals where the requirement holds; ``exact`` whether that is the exact
    set of all ``T > 0`` (robust stability: :func:`kharitonov_ude.admissible_T`;
    a decay rate: :func:`._requirement.decay_T_set`) or only the interval
    holding ``Tc`` as far as it is known (``(Tc, T_sup)``: bisection, the
    certified bounds of a multilinear family, a damping estimate);
    ``extras`` carries the robust-stability set and the certified bounds.
    """
    from ._requirement import decay_T_set

    stable_set, note = exact_T_range(d, Tc)
    bounds = certified_T_bounds(d, Tc, req.alpha) if stable_set is None else None
    exact, alpha_done = stable_set is not None, False
    if exact:
        T_sup = interval_containing(stable_set, Tc)[1]
        how = "T range by admissible_T (exact)"
        required = stable_set
    elif bounds is not None:
        alpha_done = True
        what = f"every root of every member left of -{req.alpha:g}" if req.alpha else "robustly stable"
        if bounds.T_max_upper is None:  # certified up to the span: reported as unbounded, as the bisection does
            T_sup = None
            how = (f"no T fails: {what} for every T in [{Tc:.6g}, {bounds.T_max_lower:.6g}], certified by "
                   "admissible_T_bounds (mapping theorem on slabs of T)")
        else:
            T_sup = bounds.T_max_lower
            how = (f"T sup certified by admissible_T_bounds: {what} for every T in [{Tc:.6g}, T] (mapping "
                   f"theorem on slabs of T), and some member not just above {bounds.T_max_upper:.9g}")
    else:
        T_sup = supremum(lambda t: family_stable(d, t), Tc, search.base_tau(d.k, Tc))
        how = (f"T sup by bisection on the exact verdict (stable at T (1 - {SUP_RTOL:g}), not at T (1 + "
               f"{SUP_RTOL:g})); {note}")
    if req.alpha is not None and not alpha_done:
        decay = decay_T_set(d, req.alpha)  # the exact set where the decay rate holds (inside the stable set)
        if decay is not None and interval_containing(decay, Tc) is not None:
            required, exact = decay, True
            T_sup = interval_containing(decay, Tc)[1]
            how += f"; the T set with decay rate >= {req.alpha:g} exact (shifted edges as segments in T)"
        else:  # a multilinear family whose bounds did not converge, or too many edges: bisect the exact test
            exact = False
            how += (f"; T sup with decay rate >= {req.alpha:g} by bisection on the exact decay test (its exact T set "
                    f"is computed for families with a polytope of at most {MAX_EXACT_EDGES} edges)")
            T_sup = supremum(lambda t: decay_ok_exact(d, t, req.alpha), Tc, search.tau(d.k, Tc), T_sup)
    if req.zeta is not None:  # a damping estimate: the interval holding Tc, by bisection
        exact = False
        T_sup = supremum(lambda t: (req.alpha is None or alpha_done or decay_ok_exact(d, t, req.alpha))
                         and damping_ok(d, t, req.zeta), Tc, search.tau(d.k, Tc), T_sup)
    if not exact:
        required = ((Tc, T_sup),)
    return required, exact, T_sup, how, (stable_set, bounds)


def design_T(search: Search, k, Tc, required, exact: bool, backoff):
    """``(lo, T_sup, T_design, note)``: the interval designed in and the ``T`` chosen in it.

    With the exact set: its widest interval, at ``T_sup / (1 + backoff)``
    (the documented back-off), or at its middle when the interval is
    narrower than that; an unbounded one at ``Tc`` (or twice its start).
    Otherwise the known interval ``(Tc, T_sup)``, at ``T_sup / (1 + backoff)``
    if the exact test passes there, else at ``Tc``.  ``note`` says in words
    whatever departs from the plain back-off.
    """
    lo, T_sup = widest_interval(required) if exact else (None, required[0][1])
    note = ""
    if exact and len(required) > 1:
        note = ("the requirement holds at these gains for T in " + fmt_intervals(required) + " (exactly; not "
                "between), so the design is placed in the widest interval " + fmt_intervals(((lo, T_sup),)))
    if T_sup is None:
        T_design = Tc if interval_containing(((lo or 0.0, None),), Tc) else 2 * lo
    elif lo is None or lo < T_sup / (1 + backoff):
        T_design = T_sup / (1 + backoff)
    else:
        T_design = (lo + T_sup) / 2
        note = (note + "; " if note else "") + (
            f"that interval is narrower than the back-off {backoff:g} (T_sup / (1 + backoff) = "
            f"{T_sup / (1 + backoff):.6g} is below its start {lo:.9g}), so the design is at its middle")
    if not search.stable(k, T_design):
        if T_design == Tc or not search.stable(k, Tc):  # pragma: no cover - Tc passed the same exact test
            raise ArithmeticError(f"the design verified during the search fails the exact test at T = {Tc!r}")
        if exact:  # pragma: no cover - every interior point of the exact set passes the exact test
            raise ArithmeticError(f"the exact T set {required!r} and the exact test at T = {T_design!r} disagree")
        note = (note + "; " if note else "") + (
            f"the back-off T_sup / (1 + backoff) = {T_design:.6g} fails the exact test (the set below T = "
            f"{Tc:.6g} is not known for this family), so the design is at T = {Tc:.6g}, where it was verified")
        T_design = Tc
    return lo, T_sup, T_design, note


def finish(search: Search, k, Tc, eig, status, kb, req: Requirements, backoff) -> SynthesisResult:
    """The verified result for the gains ``k``, verified at ``Tc``."""
    from ..analysis._margins import decay_rate
    from ..analysis._robust import check, check_design
    from ._performance import damping_ratio

    d = search.gains(k)
    required, exact, _, how_T, (intervals, bounds) = requirement_T_set(search, d, Tc, req)
    lo, T_sup, T_design, placed = design_T(search, k, Tc, required, exact, backoff)
    intervals = intervals or ()
    final = d.with_T(T_design)
    # The certificate of the returned design itself: gains fixed, central
    # polynomials its own test polynomials (or the shifted centre of the polytope).
    got = search.sdp(T_design, search.centrals(k, T_design), lo=np.asarray(k), hi=np.asarray(k))
    eig = got[2] if got is not None else None
    # the exact family verdict; warns once about a non-Hurwitz Pm or Pm + Pk
    verdict = check(final) if is_parametric(final) else check_design(final)
    if verdict.robustly_stable is not True:  # pragma: no cover - every step was verified with the same test
        raise ArithmeticError(f"the design verified during the search fails the exact check at T = {T_design!r}")
    rate = decay_rate(final)
    damping = damping_ratio(final)
    damping_value, damping_certified = damping.value, damping.certified
    if math.isnan(damping_value):  # a multilinear family the damping branch and bound could not bound
        damping_value = None
    perf = []
    if req.reference_rate is not None and req.reference_rate > 0 and rate < req.reference_rate:
        perf.append(f"the family decays at rate {rate:.6g} at T = {T_design:.6g}, slower than the reference model "
                    f"(rate {req.reference_rate:.6g})")
    for message in perf:
        warnings.warn(message, KharitonovWarning, stacklevel=3)
    if T_sup is not None:
        what = f"admissible up to T = {T_sup:.9g}"
    elif lo is None:
        what = f"no T from {Tc:.6g} to {Tc * SUP_SPAN:.6g} fails"
    elif lo == 0:
        what = "every T > 0 is admissible"
    else:
        what = f"every T > {lo:.9g} is admissible"
    if exact and lo is not None and lo > 0 and T_sup is not None:
        what = f"admissible for T in ({lo:.9g}, {T_sup:.9g})"
    message = f"gains verified exactly at T = {T_design:.6g}; {what}"
    if placed:
        message += f" ({placed})"
    if bounds is not None and req.zeta is None and bounds.T_max_upper is None:
        message += f" (certified by admissible_T_bounds for every T in [{Tc:.6g}, {bounds.T_max_lower:.6g}])"
    elif bounds is not None and req.zeta is None:
        message += (f" (certified for every T in [{Tc:.6g}, T]; the exact T set is not available for this "
                    f"family, its supremum is below {bounds.T_max_upper:.9g})")
    elif not intervals:
        message += " (T found by bisection on the exact verdict: the exact T set is not available for this family)"
    if eig is None:
        message += "; no SOS certificate with the gains fixed (the exact test decides)"
    for warning in verdict.warnings:
        message += f"; warning: {warning}"
    notes = [m for st, m in search.failures.items() if st != "optimal"]
    if notes:
        message += "; solver notes: " + "; ".join(sorted(set(notes)))
    checks = [f"{'check' if is_parametric(final) else 'check_design'} ({verdict.method}) at T = {T_design:.6g}"]
    if req.alpha is not None:
        checks.append(f"exact decay rate >= {req.alpha:.6g}")
    if req.zeta is not None:
        checks.append(f"damping ratio estimate >= {req.zeta:.6g}")
    verification = ", ".join(checks) + "; " + how_T
    return SynthesisResult(d.k, T_sup, status, True, T_design, eig, search.solver_time, search.solves, intervals,
                           rate, message, kb, req.alpha, final, damping_value, damping_certified, req.alpha_default,
                           req.zeta, req.reference_rate, bool(intervals), verification,
                           tuple(verdict.warnings) + tuple(perf), verdict.method, verdict, tuple(required), exact)


def no_design(search: Search, kb, req: Requirements) -> SynthesisResult:
    """The result without a design: infeasible, or the solver's trouble."""
    failed = [s for s in search.failures if s not in ("optimal", "infeasible", "infeasible_inaccurate")]
    alpha, zeta = req.alpha, req.zeta
    if not failed:
        status = "infeasible"
        if not filter_loop_ok(search.design):
            message = ("no small filter time constant works: Nf + r (Df - Nf) is not Hurwitz for some gain ratio "
                       "r = b0/b in the gain range (the fast roots of Pc follow it as T -> 0)")
        elif search.no_small_T:
            what = f" with decay rate >= {alpha:g}" if alpha else ""
            if zeta is not None:
                what += f" and damping ratio >= {zeta:g}"
            message = (f"Pm + Pk meets the requirements at the start gains, but the family{what} fails the exact "
                       "test at every small filter time constant tried (a plant of higher degree than the "
                       "controller, such as one with an actuator lag, need not be stable as T -> 0)")
        else:
            what = f"has all its roots left of -{alpha:g}" if alpha else "is Hurwitz"
            if zeta is not None:
                what += f" with damping ratio >= {zeta:g}"
            message = (f"no gains with |k_i| <= {fmt_vec(kb)} found for which Pm + Pk {what} "
                       "(small filter time constants need it)")
    else:
        status = "inaccurate" if all("inaccurate" in s for s in failed) else "solver_error"
        message = "; ".join(search.failures[s] for s in failed)
    return SynthesisResult(None, None, status, False, None, None, search.solver_time, search.solves, (), None,
                           message, kb, alpha, None, None, False, req.alpha_default, zeta, req.reference_rate,
                           True, "", (), None, None)
