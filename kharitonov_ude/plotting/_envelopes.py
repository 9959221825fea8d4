"""Frequency-response envelopes of a family, exact at every frequency: the robust Bode envelope and
the Nyquist band of a fixed controller around an interval plant, and the disturbance-response
envelope ``|Y/D(jw)|`` of a UDE loop.

The per-frequency extremes come from the worst-case engine
(:mod:`kharitonov_ude.analysis._worstcase`): ``loop_envelope`` (``min`` and ``max`` of ``|L(jw)|``,
``L = C G``), ``sensitivity_peak``, ``phase_margin`` and ``gain_margins`` for loops,
``disturbance_envelope`` and ``disturbance_peak`` for UDE loops.  What the pictures add:

* **Phase band of L.**  At ``jw`` the plant's numerator and denominator fill two axis-parallel
  rectangles ``RN``, ``RD`` (their Kharitonov polynomials at the corners), independently.  A
  rectangle that does not hold 0 lies in an open half plane through 0, so ``arg(n / n0)``
  (``n0`` its centre) ranges over an interval of length below ``pi`` whose ends are at corners.
  Hence ``arg L = arg C + arg n - arg d`` ranges exactly over
  ``arg L0 + [min arg(n/n0) - max arg(d/d0), max arg(n/n0) - min arg(d/d0)]``, unwrapped along
  the nominal (centre) plant's ``arg L0``.
* **Value set of L(jw)** (one slice of the Nyquist band).  ``V = C RN / RD`` is an *annular
  sector* in polar coordinates: its arguments form the interval above and along each ray from 0
  it is one interval of radii (if ``rho1 u d1 = n1`` and ``rho2 u d2 = n2`` with ``n_i`` in
  ``RN``, ``d_i`` in ``RD``, the segment between ``n1`` and ``n2`` is ``rho (mu d1 + (1 - mu) d2)``
  with ``rho`` running from ``rho1`` to ``rho2``).  The ends of that interval are where 0 is on
  the boundary of the convex ``RN - rho u RD``, so on a corner of one rectangle plus an edge of
  the other: a ray meets each of those 32 *segment plants* (the GKT segments) in closed form, a
  linear equation in the segment parameter.  The band is drawn as these sectors at a dense
  frequency grid.

Private to :mod:`kharitonov_ude.plotting`; numpy only (matplotlib inside the drawing functions).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError, SpecTypeError
from .._validate import real_vector, whole_number
from ..analysis import _worstcase as wc
from ..analysis._montecarlo import companion_roots
from ..families._family import kharitonov_choice
from ..families._interval import KHARITONOV_PATTERN
from ..families._loop import IntervalPlantLoop
from ..families._kinds import is_kind
from ._common import FAIL_COLOUR, array_dict, axes_or_current, describe_kind, fmt, legend_below
from ._geometry import polyval

#: Frequencies of the default grid of an envelope.
ENVELOPE_POINTS = 400
#: Rays per frequency that trace the value set of L(jw) in a Nyquist band.
NYQUIST_ANGLES = 48
#: The Kharitonov segments as pairs of indices into K1..K4 (sharing the even or the odd part).
_EDGES = ((0, 2), (0, 3), (1, 2), (1, 3))
_NOMINAL_COLOUR = "#2c3e50"
_BAND_COLOUR = "#a9c4e8"


# ----------------------------------------------------------------------------
# the models as the engine's raw data
# ----------------------------------------------------------------------------


def loop_target(target, picture: str) -> IntervalPlantLoop:
    """``target`` if it is a fixed controller around an interval plant, else one clear line."""
    if is_kind(target, "interval_plant"):
        return target
    from ..families._kinds import design_or_family

    try:
        kind = describe_kind(design_or_family("target", target))
    except (SpecError, TypeError):
        kind = f"a {type(target).__name__}"
    hint = " (draw its disturbance_envelope)" if is_kind(target, "ude") else ""
    raise SpecTypeError("target", f"{picture} is drawn for a fixed controller around an interval plant "
                        f"(IntervalPlantLoop); got {kind}{hint}")


def _kharitonov(lower, upper) -> np.ndarray:
    """The four Kharitonov polynomials K1..K4 of coefficient bounds, rows (4, len)."""
    return np.array([[hi if kharitonov_choice(p, i) else lo for i, (lo, hi) in enumerate(zip(lower, upper))]
                     for p in KHARITONOV_PATTERN.values()], dtype=float)


def _omegas(field_name: str, omegas, default) -> np.ndarray:
    if omegas is None:
        return default()
    w = np.asarray(real_vector(field_name, omegas), dtype=float)
    if w.size < 2:
        raise SpecError(field_name, f"expected at least 2 frequencies, got {w.size}")
    if np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise SpecError(field_name, "expected strictly increasing frequencies > 0 (rad/s)")
    return w


def _grid_around(polys, count: int) -> np.ndarray:
    """Log-spaced frequencies a decade beyond the root moduli of ``polys`` (at least 3 decades)."""
    r = np.concatenate([np.abs(companion_roots(np.asarray([p], dtype=float)).ravel()) for p in polys if len(p) > 1
                        and p[-1] != 0])  # fmt: skip
    r = r[r > 1e-9 * max(1.0, r.max(initial=0.0))]
    lo, hi = (r.min() / 10, r.max() * 10) if r.size else (0.01, 100.0)
    if hi / lo < 1e3:
        mid = math.sqrt(lo * hi)
        lo, hi = mid / 10**1.5, mid * 10**1.5
    return np.geomspace(lo, hi, count)


def _loop_grid(loop: IntervalPlantLoop, count: int) -> np.ndarray:
    polys = [loop.controller_num, loop.controller_den, *_kharitonov(loop.num_lower, loop.num_upper),
             *_kharitonov(loop.den_lower, loop.den_upper),
             *[[float(c) for c in t.start] for t in loop.family().tests]]
    return _grid_around([list(np.trim_zeros(np.asarray(p, dtype=float), "b")) for p in polys], count)


def _rectangle_args(K: np.ndarray, centre: np.ndarray):
    """``min`` and ``max`` of ``arg(k / centre)`` over the corners ``K`` (W, 4) of rectangles, and
    whether each rectangle holds 0 (then the arguments are undefined: NaN)."""
    rel = np.angle(K / centre[:, None])
    re, im = K.real, K.imag
    holds = (re.min(axis=1) <= 0) & (re.max(axis=1) >= 0) & (im.min(axis=1) <= 0) & (im.max(axis=1) >= 0)
    lo, hi = rel.min(axis=1), rel.max(axis=1)
    return np.where(holds, np.nan, lo), np.where(holds, np.nan, hi), holds


@dataclass(frozen=True)
class _LoopValues:
    c: np.ndarray  # C(jw), (W,)
    NK: np.ndarray  # Np's Kharitonov polynomials at jw, (W, 4)
    DK: np.ndarray
    L0: np.ndarray  # the centre plant's loop, (W,)
    lo: np.ndarray  # arg(L / L0) over the family, (W,)
    hi: np.ndarray
    defined: np.ndarray  # neither rectangle holds 0


def _loop_values(loop: IntervalPlantLoop, w: np.ndarray) -> _LoopValues:
    s = 1j * w
    c = polyval(loop.controller_num, s) / polyval(loop.controller_den, s)
    NK = np.stack([polyval(p, s) for p in _kharitonov(loop.num_lower, loop.num_upper)], axis=1)
    DK = np.stack([polyval(p, s) for p in _kharitonov(loop.den_lower, loop.den_upper)], axis=1)
    n0 = polyval([(a + b) / 2 for a, b in zip(loop.num_lower, loop.num_upper)], s)
    d0 = polyval([(a + b) / 2 for a, b in zip(loop.den_lower, loop.den_upper)], s)
    with np.errstate(divide="ignore", invalid="ignore"):
        L0 = c * n0 / d0
        n_lo, n_hi, n_zero = _rectangle_args(NK, n0)
        d_lo, d_hi, d_zero = _rectangle_args(DK, d0)
    return _LoopValues(c, NK, DK, L0, n_lo - d_hi, n_hi - d_lo, ~(n_zero | d_zero) & np.isfinite(L0))


# ----------------------------------------------------------------------------
# the robust Bode envelope
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BodeEnvelope:
    """Magnitude and phase bands of the open loop ``L = C G`` over an interval plant (exact per frequency).

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Frequencies (rad/s).
    magnitude_lower, magnitude_upper : ndarray, shape (W,)
        ``min`` and ``max`` of ``|L(jw)|`` over the family (``loop_envelope``; ``inf`` where some
        plant has a pole at ``jw``).
    phase_lower, phase_upper : ndarray, shape (W,)
        ``min`` and ``max`` of ``arg L(jw)`` in degrees, on the branch of the nominal plant's
        unwrapped phase (NaN where a plant has a pole or zero at ``jw``).
    nominal_magnitude, nominal_phase : ndarray, shape (W,)
        The centre plant (every coefficient at the middle of its interval).
    robustly_stable : bool
        The closed loop's verdict (the exact GKT test).
    phase_margin : float or None
        The smallest phase margin over the family, degrees (``phase_margin``: exact in the plant at
        every frequency examined); 0 when not robustly stable, None when no member crosses 0 dB.
    phase_margin_frequency : float or None
    gain_margin_lower, gain_margin_upper : float or None
        The factors ``k < 1`` and ``k > 1`` of the controller gain at which some member loses
        stability (``gain_margins``); None when no factor does.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])   # PI, interval plant
    >>> bode = ku.bode_envelope_data(loop, [0.1, 1.0, 10.0])
    >>> bode.magnitude_lower.round(4), bode.magnitude_upper.round(4)   # at w = 1: sqrt(5)/|0.5 + 3j|, sqrt(5)
    (array([1.31752e+01, 7.35200e-01, 9.90000e-03]), array([3.96534e+01, 2.23610e+00, 2.03000e-02]))
    >>> bode.phase_lower.round(1), bode.phase_upper.round(1)
    (array([-104. , -153.4, -179.9]), array([ -94.8, -139.4, -174.4]))
    >>> round(bode.phase_margin, 2), bode.gain_margin_upper      # no gain factor above 1 destabilises
    (13.94, None)
    """

    omega: np.ndarray
    magnitude_lower: np.ndarray
    magnitude_upper: np.ndarray
    phase_lower: np.ndarray
    phase_upper: np.ndarray
    nominal_magnitude: np.ndarray
    nominal_phase: np.ndarray
    robustly_stable: bool
    phase_margin: float | None
    phase_margin_frequency: float | None
    gain_margin_lower: float | None
    gain_margin_upper: float | None

    def to_dict(self) -> dict:
        out = array_dict(self, self.__dataclass_fields__)
        for key in ("phase_lower", "phase_upper", "nominal_phase"):
            out[key] = [None if v is None or not math.isfinite(v) else v for v in out[key]]
        return out


def bode_envelope_data(target, omegas=None, *, count: int = ENVELOPE_POINTS) -> BodeEnvelope:
    """The robust Bode envelope of a fixed controller around an interval plant.

    Parameters
    ----------
    target : IntervalPlantLoop
    omegas : sequence of float, optional
        Strictly increasing frequencies ``> 0`` (rad/s); default ``count`` log-spaced ones a decade
        beyond every root of the controller, the plant's Kharitonov polynomials and the closed
        loop's test vertices.
    count : int

    Returns
    -------
    BodeEnvelope

    Examples
    --------
    The PID loop of ``examples/pid-uncertain-gain.toml`` with the gain ``K`` in ``[2, 3]`` (its stable
    set is ``K > 1.42``): robustly stable, but the worst plant keeps only 3.4 degrees of phase margin,
    and lowering the controller gain by a factor 0.73 destabilises some member.

    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([4.5, 4.87, 2.23], [0, 1], [2.0], [3.0], [1.09, 1.88, 3.38, 1],
    ...                             [1.11, 1.92, 3.42, 1])
    >>> bode = ku.bode_envelope_data(loop)
    >>> bode.robustly_stable, round(bode.phase_margin, 2), round(bode.gain_margin_lower, 3)
    (True, 3.36, 0.732)
    """
    from ..analysis._robust import check

    loop = loop_target(target, "A robust Bode envelope")
    count = whole_number("count", count, minimum=2)
    w = _omegas("omegas", omegas, lambda: _loop_grid(loop, count))
    args = wc.loop_arrays(loop)
    env = wc.loop_envelope(*args, w)
    v = _loop_values(loop, w)
    nominal = np.unwrap(np.angle(np.where(v.defined, v.L0, 1.0)))  # one branch along the frequencies
    nominal = np.where(v.defined, nominal, np.nan)
    pm = wc.phase_margin(*args)
    gm = wc.gain_margins(*args)
    stable = check(loop).robustly_stable
    return BodeEnvelope(
        w, np.asarray(env.loop_gain_lower), np.asarray(env.loop_gain_upper), np.degrees(nominal + v.lo),
        np.degrees(nominal + v.hi), np.abs(v.L0), np.degrees(nominal), bool(stable),
        pm.phase_margin, pm.frequency, gm.lower, gm.upper,
    )  # fmt: skip


def _db(x: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20 * np.log10(x)


def plot_bode_envelope(target, omegas=None, *, count: int = ENVELOPE_POINTS, ax=None):
    """Draw the robust Bode envelope: magnitude (dB) and phase (degrees) bands over the frequency.

    Takes the arguments of :func:`bode_envelope_data`, or its result as the first argument.  The
    bands are shaded, the centre plant drawn as a line, 0 dB and -180 degrees marked, and the
    worst-case phase margin shown where it occurs.

    Parameters
    ----------
    ax : pair of matplotlib.axes.Axes, optional
        ``(magnitude Axes, phase Axes)``; default two stacked Axes sharing the frequency axis,
        added to the current figure.

    Returns
    -------
    tuple of matplotlib.axes.Axes
        ``(magnitude Axes, phase Axes)``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> fig = Figure(figsize=(7, 6), layout="constrained")
    >>> mag, phase = ku.plot_bode_envelope(loop, ax=fig.subplots(2, 1, sharex=True))
    >>> mag.get_ylabel(), phase.get_ylabel()
    ('|L(jω)| (dB)', 'arg L(jω) (degrees)')
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    data = target if isinstance(target, BodeEnvelope) else bode_envelope_data(target, omegas, count=count)
    if ax is None:
        from ._common import pyplot

        ax = pyplot().gcf().subplots(2, 1, sharex=True)
    try:
        mag, phase = ax
    except (TypeError, ValueError):
        raise SpecError("ax", "expected a pair of Axes (magnitude, phase)") from None
    w = data.omega
    upper = np.where(np.isfinite(data.magnitude_upper), data.magnitude_upper, np.nan)
    mag.fill_between(w, _db(data.magnitude_lower), _db(upper), color=_BAND_COLOUR, lw=0, zorder=1)
    mag.plot(w, _db(data.nominal_magnitude), color=_NOMINAL_COLOUR, lw=1.3, zorder=3)
    mag.axhline(0, color="black", lw=0.8, ls="--", zorder=2)
    phase.fill_between(w, data.phase_lower, data.phase_upper, color=_BAND_COLOUR, lw=0, zorder=1)
    phase.plot(w, data.nominal_phase, color=_NOMINAL_COLOUR, lw=1.3, zorder=3)
    finite = np.concatenate([data.phase_lower[np.isfinite(data.phase_lower)],
                             data.phase_upper[np.isfinite(data.phase_upper)]])  # fmt: skip
    for k in range(-3, 2):  # the -180 degree lines the phase band spans (every branch of -1)
        level = -180 + 360 * k
        if finite.size and finite.min() - 30 <= level <= finite.max() + 30:
            phase.axhline(level, color="black", lw=0.8, ls="--", zorder=2)
    handles = [Patch(color=_BAND_COLOUR, label="the family (exact at each ω)"),
               Line2D([], [], color=_NOMINAL_COLOUR, lw=1.3, label="centre plant"),
               Line2D([], [], color="black", lw=0.8, ls="--", label="0 dB and −180°")]
    if data.phase_margin is not None and data.phase_margin_frequency is not None and data.robustly_stable:
        for a in (mag, phase):
            a.axvline(data.phase_margin_frequency, color=FAIL_COLOUR, lw=1.0, ls=":", zorder=2)
        handles.append(Line2D([], [], color=FAIL_COLOUR, lw=1.0, ls=":",
                              label=f"worst-case crossover, ω = {fmt(data.phase_margin_frequency)} rad/s"))
    for a in (mag, phase):
        a.set_xscale("log")
        a.grid(True, which="major", color="#dddddd", lw=0.6)
        a.margins(x=0)
    mag.set_ylabel("|L(jω)| (dB)")
    phase.set_ylabel("arg L(jω) (degrees)")
    phase.set_xlabel("frequency ω (rad/s)")
    if data.robustly_stable:
        pm = "no 0 dB crossover" if data.phase_margin is None else f"smallest phase margin {fmt(data.phase_margin)}°"
        if data.phase_margin_frequency is not None and data.phase_margin is not None:
            pm += f" (ω = {fmt(data.phase_margin_frequency)} rad/s)"
        gains = [f"× {fmt(g)}" for g in (data.gain_margin_lower, data.gain_margin_upper) if g is not None]
        gm = f"a controller gain {' or '.join(gains)} destabilises a member" if gains else "no gain factor destabilises"
        verdict = f"robustly stable; {pm};\n{gm}"
    else:
        verdict = "NOT robustly stable: some member's closed loop is unstable (no margins)"
    mag.set_title("Robust Bode envelope of L = C G over the interval plant\n" + verdict,
                  fontsize=10, color="black" if data.robustly_stable else FAIL_COLOUR)
    legend_below(phase, handles, ncol=2)
    return mag, phase


# ----------------------------------------------------------------------------
# the Nyquist band
# ----------------------------------------------------------------------------


def _radial_range(cNK: np.ndarray, DK: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``min`` and ``max`` of ``|L|`` over the members with ``L = c n / d`` on the ray of direction ``u``.

    ``cNK`` (W, 4): ``C(jw)`` times the corners of ``RN``; ``DK`` (W, 4); ``u`` (W, K) unit
    directions.  The ends of the interval are on the 32 segment plants (module docstring); NaN
    where the ray misses the value set."""
    candidates = []
    for a in range(4):  # an Np corner over a Dp edge: d(l) = d_b + l (d_c - d_b), d(l) w > 0 real
        wv = np.conj(cNK[:, a])[:, None] * u
        for b, c in _EDGES:
            db, dd = DK[:, b][:, None], (DK[:, c] - DK[:, b])[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                lam = -(db * wv).imag / (dd * wv).imag
                d = db + lam * dd
                rho = np.abs(cNK[:, a])[:, None] / np.abs(d)
            ok = (lam >= 0) & (lam <= 1) & ((d * wv).real > 0)
            candidates.append(np.where(ok, rho, np.nan))
    for k in range(4):  # an Np edge over a Dp corner: c n(l) conj(u d_k) > 0 real
        v = np.conj(u * DK[:, k][:, None])
        for a, b in _EDGES:
            na, dn = cNK[:, a][:, None], (cNK[:, b] - cNK[:, a])[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                lam = -(na * v).imag / (dn * v).imag
                n = na + lam * dn
                rho = np.abs(n) / np.abs(DK[:, k])[:, None]
            ok = (lam >= 0) & (lam <= 1) & ((n * v).real > 0)
            candidates.append(np.where(ok, rho, np.nan))
    for a in range(4):  # the corner plants themselves (rays through a corner of the value set)
        for k in range(4):
            L = cNK[:, a] / DK[:, k]
            on = np.abs(np.angle(L[:, None] / (np.abs(L)[:, None] * u))) < 1e-12
            candidates.append(np.where(on, np.abs(L)[:, None], np.nan))
    stack = np.stack(candidates, axis=-1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rays: outside the sector
        return np.nanmin(stack, axis=-1), np.nanmax(stack, axis=-1)


@dataclass(frozen=True, eq=False)
class NyquistBand:
    """The Nyquist band of a fixed controller around an interval plant: the value set of ``L(jw)``
    at each frequency of a dense grid, in polar form.

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Frequencies (rad/s).
    angle : ndarray, shape (W, K)
        Directions ``arg L`` (radians) spanning the value set at each frequency (NaN rows where a
        plant has a pole or zero at ``jw``).
    inner, outer : ndarray, shape (W, K)
        The smallest and largest ``|L|`` over the members with that argument: the value set is
        ``{rho e^(j angle) : inner <= rho <= outer}``.
    nominal : ndarray of complex, shape (W,)
        ``L(jw)`` of the centre plant.
    robustly_stable : bool
    sensitivity_peak : float
        ``max |S| = max 1/|1 + L|`` over the family and all frequencies (``sensitivity_peak``,
        certified); ``inf`` when not robustly stable.  No member comes nearer than
        ``1 / sensitivity_peak`` to ``-1``.
    sensitivity_frequency : float or None

    Examples
    --------
    >>> import numpy as np
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> band = ku.nyquist_band_data(loop, [0.5, 1.5, 5.0], angles=9)
    >>> band.inner.shape, bool(np.all(band.inner <= band.outer))
    ((3, 9), True)
    >>> round(band.sensitivity_peak, 3), round(1 / band.sensitivity_peak, 3)   # closest approach to -1
    (4.343, 0.23)
    """

    omega: np.ndarray
    angle: np.ndarray
    inner: np.ndarray
    outer: np.ndarray
    nominal: np.ndarray
    robustly_stable: bool
    sensitivity_peak: float
    sensitivity_frequency: float | None

    def to_dict(self) -> dict:
        out = array_dict(self, self.__dataclass_fields__)
        for key in ("angle", "inner", "outer"):
            out[key] = [[None if not math.isfinite(x) else x for x in row] for row in getattr(self, key).tolist()]
        return out


def nyquist_band_data(target, omegas=None, *, count: int = ENVELOPE_POINTS, angles: int = NYQUIST_ANGLES) -> NyquistBand:
    """The Nyquist band of a fixed controller around an interval plant.

    Parameters
    ----------
    target : IntervalPlantLoop
    omegas : sequence of float, optional
        Strictly increasing frequencies ``> 0`` (rad/s); default as :func:`bode_envelope_data`.
    count : int
        Automatic frequencies.
    angles : int
        Rays per frequency tracing the value set (its ends included).

    Returns
    -------
    NyquistBand

    Examples
    --------
    The PID loop of ``examples/pid-uncertain-gain.toml``, gain ``K`` in ``[2, 3]``: robustly stable,
    yet some member passes within 0.058 of the critical point (``max |S|`` = 17).

    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([4.5, 4.87, 2.23], [0, 1], [2.0], [3.0], [1.09, 1.88, 3.38, 1],
    ...                             [1.11, 1.92, 3.42, 1])
    >>> band = ku.nyquist_band_data(loop, count=100)
    >>> band.robustly_stable, round(1 / band.sensitivity_peak, 3)
    (True, 0.058)
    """
    loop = loop_target(target, "A Nyquist band")
    count = whole_number("count", count, minimum=2)
    angles = whole_number("angles", angles, minimum=2)
    w = _omegas("omegas", omegas, lambda: _loop_grid(loop, count))
    v = _loop_values(loop, w)
    base = np.angle(np.where(v.defined, v.L0, 1.0))
    inset = 1e-9 * np.maximum(v.hi - v.lo, 1e-300)  # the sector's end rays touch it in one point or edge
    t = np.linspace(0.0, 1.0, angles)[None, :]
    lo = np.where(v.defined, v.lo + inset, np.nan)[:, None]
    hi = np.where(v.defined, v.hi - inset, np.nan)[:, None]
    theta = base[:, None] + lo + t * (hi - lo)
    u = np.exp(1j * np.where(np.isfinite(theta), theta, 0.0))
    inner, outer = _radial_range(v.c[:, None] * v.NK, v.DK, u)
    bad = ~np.isfinite(theta)
    inner, outer = np.where(bad, np.nan, inner), np.where(bad, np.nan, outer)
    peak = wc.sensitivity_peak(*wc.loop_arrays(loop))
    return NyquistBand(w, np.where(bad, np.nan, theta), inner, outer, v.L0, bool(peak.robustly_stable),
                       float(peak.peak), peak.frequency)


def plot_nyquist_band(target, omegas=None, *, count: int = ENVELOPE_POINTS, angles: int = NYQUIST_ANGLES,
                      radius: float = 2.5, ax=None):
    """Draw the Nyquist band: the value sets of ``L(jw)`` over the frequencies, the centre plant's
    Nyquist curve, the critical point ``-1`` and the family's closest approach to it.

    Takes the arguments of :func:`nyquist_band_data`, or its result as the first argument.  Positive
    frequencies are shaded, their mirror image (negative frequencies) lighter; between two
    frequencies of the grid each radial slice of the value set is joined to the same slice at the next
    frequency (a linear interpolation, so the band has no gaps).  The circle about
    ``-1`` of radius ``1 / max|S|`` touches the band: no member's Nyquist curve enters it.

    Parameters
    ----------
    radius : float
        The view: a square framing the part of the band within this distance of the origin, and at
        least ``[-1.5, 0.5] x [-1, 1]`` (set the Axes' limits afterwards to see more).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> ax = ku.plot_nyquist_band(loop, count=150, ax=Figure().subplots())
    >>> ax.get_xlabel()
    'Re L(jω) (dimensionless)'
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch

    from .._validate import real_number

    data = target if isinstance(target, NyquistBand) else nyquist_band_data(target, omegas, count=count, angles=angles)
    radius = real_number("radius", radius)
    if not radius > 0:
        raise SpecError("radius", f"expected a view radius > 0, got {radius!r}")
    ax = axes_or_current(ax)
    polys = []
    for i in range(data.omega.size):
        ok = np.isfinite(data.inner[i]) & np.isfinite(data.outer[i])
        if ok.sum() < 2:
            continue
        th, r_in, r_out = data.angle[i][ok], data.inner[i][ok], data.outer[i][ok]
        ring = np.concatenate([r_out * np.exp(1j * th), (r_in * np.exp(1j * th))[::-1]])
        polys.append(np.column_stack([ring.real, ring.imag]))
    # join consecutive frequencies slice by slice (the radial segment at the same place in each
    # sector), so the band drawn has no gaps where a value set moves farther than its own size
    slices = np.unique(np.r_[0:data.angle.shape[1]:6, data.angle.shape[1] - 1])  # a few slices suffice
    z_in = data.inner[:, slices] * np.exp(1j * data.angle[:, slices])  # (W, k)
    z_out = data.outer[:, slices] * np.exp(1j * data.angle[:, slices])
    quads = np.stack([z_in[:-1], z_out[:-1], z_out[1:], z_in[1:]], axis=-1)  # (W - 1, K, 4)
    quads = quads[np.all(np.isfinite(quads), axis=-1)]
    polys.extend(np.stack([quads.real, quads.imag], axis=-1))
    mirror = [p * np.array([1.0, -1.0]) for p in polys]
    ax.add_collection(PolyCollection(mirror, facecolors="#dbe6f4", edgecolors="#dbe6f4", linewidths=0.3, zorder=1,
                                     rasterized=True))  # fmt: skip
    ax.add_collection(PolyCollection(polys, facecolors=_BAND_COLOUR, edgecolors=_BAND_COLOUR, linewidths=0.3,
                                     zorder=1.5, rasterized=True))  # fmt: skip
    L0 = data.nominal
    ax.plot(L0.real, L0.imag, color=_NOMINAL_COLOUR, lw=1.3, zorder=3)
    ax.plot(L0.real, -L0.imag, color=_NOMINAL_COLOUR, lw=0.9, ls="--", zorder=3)
    k = int(np.argmin(np.abs(L0 - (-1)))) if L0.size > 1 else 0  # an arrow: the direction of increasing w
    if 0 < k < L0.size - 1:
        ax.annotate("", xy=(L0[k + 1].real, L0[k + 1].imag), xytext=(L0[k].real, L0[k].imag),
                    arrowprops={"arrowstyle": "-|>", "color": _NOMINAL_COLOUR, "lw": 1.2}, zorder=3)
    ax.plot([-1], [0], marker="+", ms=14, mew=2.2, color=FAIL_COLOUR, ls="none", zorder=5)
    handles = [Patch(color=_BAND_COLOUR, label="value sets of L(jω), ω > 0 (exact)"),
               Patch(color="#dbe6f4", label="their mirror image, ω < 0"),
               Line2D([], [], color=_NOMINAL_COLOUR, lw=1.3, label="centre plant (dashed: ω < 0)"),
               Line2D([], [], ls="none", marker="+", ms=11, mew=2.2, color=FAIL_COLOUR, label="critical point −1")]
    if data.robustly_stable and math.isfinite(data.sensitivity_peak):
        rs = 1 / data.sensitivity_peak
        ax.add_patch(Circle((-1, 0), rs, fill=False, ec=FAIL_COLOUR, lw=1.2, ls="--", zorder=4))
        where = "" if data.sensitivity_frequency is None else f" at ω = {fmt(data.sensitivity_frequency)} rad/s"
        handles.append(Line2D([], [], color=FAIL_COLOUR, lw=1.2, ls="--",
                              label=f"closest approach to −1:\n1/max|S| = {fmt(rs)}{where}"))  # fmt: skip
        verdict = f"robustly stable: the band stays {fmt(rs)} away from −1 (max |S| = {fmt(data.sensitivity_peak)})"
    else:
        verdict = "NOT robustly stable: the band reaches −1 (a member with a closed-loop root on jω)"
    # frame the part of the band near the critical point: a square holding it, -1 and 0
    pts = np.concatenate([np.concatenate(polys) if polys else np.empty((0, 2)),
                          np.column_stack([L0.real, L0.imag])])  # fmt: skip
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    near = pts[np.hypot(pts[:, 0], pts[:, 1]) <= radius]
    near = np.concatenate([near, near * np.array([1.0, -1.0]), [[-1.5, -1.0], [0.5, 1.0]]])
    (x0, y0), (x1, y1) = near.min(axis=0), near.max(axis=0)
    half = 0.53 * max(x1 - x0, y1 - y0)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal", adjustable="box")
    ax.axhline(0, color="#999999", lw=0.6, zorder=0)
    ax.axvline(0, color="#999999", lw=0.6, zorder=0)
    ax.set_xlabel("Re L(jω) (dimensionless)")
    ax.set_ylabel("Im L(jω) (dimensionless)")
    ax.set_title(f"Nyquist band of L = C G over the interval plant (|L| ≤ {fmt(radius)} framed)\n{verdict}",
                 fontsize=10, color="black" if data.robustly_stable else FAIL_COLOUR)
    legend_below(ax, handles, ncol=2)
    return ax


# ----------------------------------------------------------------------------
# the disturbance-response envelope of a UDE loop
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DisturbanceBand:
    """The band of ``|Y/D(jw)|`` over a UDE family (``P Y = b U + D``; exact per frequency).

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Frequencies (rad/s).
    lower, upper : ndarray, shape (W,)
        ``min`` and ``max`` of ``|Y/D(jw)| = r |Df - Nf| / |Pc|`` over the family
        (``disturbance_envelope``); ``inf`` where the value set of ``Pc`` holds 0.
    nominal : ndarray, shape (W,)
        The box centre's response (``f`` and ``b`` at the middle of their intervals).
    peak, peak_frequency : float, float or None
        The largest ``|Y/D|`` over the family and all frequencies (``disturbance_peak``, certified
        to ``rtol``), and where; ``inf``, None when not robustly stable.
    peak_member : dict or None
        The member attaining it (``r = b0/b`` and the plant polynomial ``p``).
    robustly_stable : bool
    n : int
        The plant order (``|Y/D|`` has the unit ``s^n``).

    Examples
    --------
    The paper's servo (T = 5 ms): the worst member is the corner ``f = 0``, where
    ``Y/D = T s / ((1 + T s)(s + 5)^2)`` peaks near ``w = 5`` at ``5 T / 50``:

    >>> import kharitonov_ude as ku
    >>> env = ku.disturbance_envelope_data(ku.example("servo"), [1.0, 10.0, 100.0])
    >>> (env.upper / env.lower).round(3)                  # the spread of the family at each frequency
    array([1.039, 1.195, 1.112])
    >>> round(env.peak, 7), round(env.peak_frequency, 3), env.peak_member["p"]   # the worst case, certified
    (0.0004998, 4.997, [0.0, 0.0, 1.0])
    """

    omega: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    nominal: np.ndarray
    peak: float
    peak_frequency: float | None
    peak_member: dict | None
    robustly_stable: bool
    n: int

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def disturbance_envelope_data(target, omegas=None, *, T=None, count: int = ENVELOPE_POINTS) -> DisturbanceBand:
    """The disturbance-response envelope ``|Y/D(jw)|`` of a UDE loop over its plant box (and gain).

    Parameters
    ----------
    target : UDEDesign
        With its ``T`` (or ``T`` given here); any filter, a known or uncertain gain.
    omegas : sequence of float, optional
        Strictly increasing frequencies ``> 0`` (rad/s); default ``count`` log-spaced ones a decade
        beyond the roots of the vertex polynomials.
    T : float, optional
    count : int

    Returns
    -------
    DisturbanceBand

    Examples
    --------
    The servo with a second-order filter and ``b`` in ``[2000, 3000]`` (examples/servo-gain-filter.toml):
    the worst case is the softest plant at the smallest gain (``r = b0/b = 1.25``).

    >>> import kharitonov_ude as ku
    >>> plant = ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=[2000, 3000])
    >>> design = ku.UDEDesign(plant, ku.ReferenceModel([25, 10], 25), [0, 0], 0.02, filter_num=[1],
    ...                       filter_den=[1, 2, 1], b_nominal=2500)
    >>> env = ku.disturbance_envelope_data(design)
    >>> env.robustly_stable, f"{env.peak:.4g} s^2 at {env.peak_frequency:.3g} rad/s"
    (True, '0.01549 s^2 at 9.01 rad/s')
    >>> env.peak_member["r"], env.peak_member["p"]
    (1.25, [-100.0, -15.0, 1.0])
    """
    if not is_kind(target, "ude"):
        from ..families._kinds import design_or_family

        try:
            kind = describe_kind(design_or_family("target", target))
        except (SpecError, TypeError):
            kind = f"a {type(target).__name__}"
        raise SpecTypeError("target", f"the disturbance-response envelope is drawn for a UDE design (the "
                            f"disturbance D of P Y = b U + D); got {kind}")
    design = target if T is None else target.with_T(T)
    family = design.family()  # refuses a design without T
    count = whole_number("count", count, minimum=2)
    w = _omegas("omegas", omegas, lambda: _grid_around(
        [[float(c) for c in p] for t in family.tests for p in (t.start, t.end) if p is not None], count))
    F0, F2, p_lower, p_upper, r1, r2 = wc.ude_arrays(design)
    env = wc.disturbance_envelope(F0, F2, p_lower, p_upper, w, r1, r2)
    peak = wc.disturbance_peak(F0, F2, p_lower, p_upper, r1, r2)
    q = family.centre()
    s = 1j * w
    nominal = family.gain_ratio(q) * np.abs(polyval(F2, s)) / np.abs(polyval(family.polynomial(q), s))
    return DisturbanceBand(w, np.asarray(env.lower), np.asarray(env.upper), nominal, float(peak.peak),
                               peak.frequency, peak.member, bool(peak.robustly_stable), design.n)


def plot_disturbance_envelope(target, omegas=None, *, T=None, count: int = ENVELOPE_POINTS, ax=None):
    """Draw the disturbance-response envelope: the band of ``|Y/D(jw)|`` (log-log), the box centre's
    response and the certified worst case.

    Takes the arguments of :func:`disturbance_envelope_data`, or its result as the first argument.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> ax = ku.plot_disturbance_envelope(ku.example("servo"), count=100, ax=Figure().subplots())
    >>> ax.get_ylabel()
    '|Y/D(jω)| (s²: y per unit of d)'
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    data = target if isinstance(target, DisturbanceBand) else disturbance_envelope_data(
        target, omegas, T=T, count=count)
    ax = axes_or_current(ax)
    w = data.omega
    upper = np.where(np.isfinite(data.upper), data.upper, np.nan)
    ax.fill_between(w, data.lower, upper, color=_BAND_COLOUR, lw=0, zorder=1)
    ax.plot(w, data.nominal, color=_NOMINAL_COLOUR, lw=1.3, zorder=3)
    handles = [Patch(color=_BAND_COLOUR, label="the family (exact at each ω)"),
               Line2D([], [], color=_NOMINAL_COLOUR, lw=1.3, label="box centre")]
    unit = {1: "s", 2: "s²", 3: "s³"}.get(data.n, f"s^{data.n}")
    if data.robustly_stable and math.isfinite(data.peak):
        at = data.peak_frequency
        label = f"worst case {fmt(data.peak)} {unit}" + ("" if at is None else f" at ω = {fmt(at)} rad/s")
        if at is not None and at > 0:
            ax.plot([at], [data.peak], ls="none", marker="o", ms=7, mfc="none", mec=FAIL_COLOUR, mew=1.6, zorder=4)
        ax.axhline(data.peak, color=FAIL_COLOUR, lw=1.0, ls=":", zorder=2)
        handles.append(Line2D([], [], color=FAIL_COLOUR, lw=1.0, ls=":", marker="o", mfc="none", mec=FAIL_COLOUR,
                              label=label + " (certified, over all ω)"))  # fmt: skip
        verdict = f"largest |Y/D| over the family and all frequencies: {fmt(data.peak)} {unit}"
        if at is not None:
            verdict += f" at ω = {fmt(at)} rad/s"
    else:
        verdict = "NOT robustly stable: some member's |Y/D| is unbounded"
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.margins(x=0)
    ax.grid(True, which="major", color="#dddddd", lw=0.6)
    ax.set_xlabel("frequency ω (rad/s)")
    ax.set_ylabel(f"|Y/D(jω)| ({unit}: y per unit of d)")
    ax.set_title(f"Disturbance response of the UDE loop (P Y = b U + D) over the plant box\n{verdict}", fontsize=10,
                 color="black" if data.robustly_stable else FAIL_COLOUR)
    legend_below(ax, handles, ncol=3)
    return ax
