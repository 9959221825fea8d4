"""Value sets (Kharitonov rectangles) of ``Q(jw)`` and ``Pc(jw)`` over a frequency sweep.

Every picture is a *data* function (numpy only, a frozen result with ``to_dict()``) and a
*drawing* function taking that result or the data function's arguments and ``ax=None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import real_vector
from ..analysis._montecarlo import companion_roots
from ..families._interval import IntervalPolynomial
from ..families._model import UDEDesign
from ._common import (
    FAIL_COLOUR,
    VERTEX_MARKERS,
    array_dict,
    axes_or_current,
    family_target,
    fmt,
    fmt_time,
    legend_below,
)

#: Order of the vertices around the value-set rectangle for w > 0:
#: (min Re, min Im) -> (max Re, min Im) -> (max Re, max Im) -> (min Re, max Im).
RECTANGLE_ORDER = ("P11", "P21", "P22", "P12")
_KHARITONOV_OF = {"P11": "K1", "P12": "K3", "P21": "K4", "P22": "K2"}


@dataclass(frozen=True, eq=False)
class ValueSets:
    """Value sets of the family at a frequency sweep.

    For a UDE design, ``Q = Pm + Pk + P - Pa`` ranges over the axis-parallel
    rectangle spanned by its four Kharitonov polynomials at each ``jw``, and
    ``Pc(jw) = D(jw) + jwT Q(jw)`` (``D = Pm + Pk``) over that rectangle
    rotated by 90 degrees, scaled by ``wT`` and shifted by ``D(jw)``.  The
    family (of fixed degree, with one stable member) is robustly stable iff
    0 lies in none of the ``Pc`` rectangles for ``w >= 0`` (zero exclusion).

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Frequencies (rad/s), non-negative.
    q_rectangle, pc_rectangle : ndarray of complex, shape (W, 4)
        The rectangles' corners in cyclic order (``RECTANGLE_ORDER`` for
        w > 0); ``pc_rectangle`` is None for an interval polynomial.
    q_vertices, pc_vertices : dict of str to ndarray of complex, shape (W,)
        Values of the four vertex polynomials (``P11`` .. ``P22`` for a
        design, ``K1`` .. ``K4`` for an interval polynomial).
    d : ndarray of complex or None
        ``D(jw) = (Pm + Pk)(jw)``.
    contains_origin : ndarray of bool, shape (W,)
        0 lies in the (closed) ``Pc`` rectangle, or the ``Q`` rectangle of an interval polynomial.
    q_scale, pc_scale : ndarray, shape (W,)
        Positive factors the values were divided by (``|value of the box
        centre|`` when normalised, else 1); a positive scale keeps the
        rectangle's orientation and whether it holds 0.
    T : float or None
    kind : str
        ``"ude"`` or ``"interval"``.
    n : int
        Degree of ``Q`` (the plant order for a design).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> v = ku.value_set_data(ku.example("servo"), [0.0, 1.0, 10.0])
    >>> v.kind, v.omega, v.contains_origin    # robustly stable: the origin is in no rectangle
    ('ude', array([ 0.,  1., 10.]), array([False, False, False]))
    >>> v.pc_rectangle.shape, list(v.pc_vertices)
    ((3, 4), ['P11', 'P21', 'P22', 'P12'])
    """

    omega: np.ndarray
    q_rectangle: np.ndarray
    q_vertices: dict
    pc_rectangle: np.ndarray | None
    pc_vertices: dict | None
    d: np.ndarray | None
    contains_origin: np.ndarray
    q_scale: np.ndarray
    pc_scale: np.ndarray | None
    T: float | None
    kind: str
    n: int
    origin_band: tuple[float, float] | None = None

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def _polyval_jw(coeffs, omega: np.ndarray) -> np.ndarray:
    return np.polynomial.polynomial.polyval(1j * omega, np.asarray(coeffs, dtype=float))


def _raw_value_sets(target, omega: np.ndarray, T):
    """Unscaled rectangles and vertex values, and whether 0 is in the decisive rectangle."""
    if isinstance(target, UDEDesign):
        T = target._require_T(T)
        family = target.q_family()
        names = RECTANGLE_ORDER
        kh = family.kharitonov()
        q_vertices = {name: _polyval_jw(kh[_KHARITONOV_OF[name]], omega) for name in names}
    else:
        family = target
        kh = family.kharitonov()
        names = ("K1", "K4", "K2", "K3")
        q_vertices = {name: _polyval_jw(kh[name], omega) for name in names}
    values = np.stack(list(q_vertices.values()), axis=1)  # (W, 4)
    re_lo, re_hi = values.real.min(axis=1), values.real.max(axis=1)
    im_lo, im_hi = values.imag.min(axis=1), values.imag.max(axis=1)
    q_rect = np.stack([re_lo + 1j * im_lo, re_hi + 1j * im_lo, re_hi + 1j * im_hi, re_lo + 1j * im_hi], axis=1)
    q_centre = _polyval_jw(family.center, omega)
    if isinstance(target, IntervalPolynomial):
        inside = (re_lo <= 0) & (0 <= re_hi) & (im_lo <= 0) & (0 <= im_hi)
        return q_rect, q_vertices, q_centre, None, None, None, None, inside, None
    d = _polyval_jw(target.pm_plus_pk, omega)
    rot = 1j * omega * T
    pc_rect = d[:, None] + rot[:, None] * q_rect
    pc_vertices = {name: d + rot * v for name, v in q_vertices.items()}
    pc_centre = d + rot * q_centre
    # 0 in D + jwT R  <=>  -D / (jwT) in R (a similarity for w > 0); at w = 0 the set is the point D(0).
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(omega > 0, -d / np.where(omega > 0, rot, 1.0), np.nan)
    inside = np.where(
        omega > 0,
        (re_lo <= z.real) & (z.real <= re_hi) & (im_lo <= z.imag) & (z.imag <= im_hi),
        d == 0,
    )
    return q_rect, q_vertices, q_centre, pc_rect, pc_vertices, pc_centre, d, inside, T


def _vertex_root_magnitudes(target, T) -> np.ndarray:
    if isinstance(target, UDEDesign):
        polys = list(target.vertex_polynomials(T).values())
    else:
        polys = list(target.kharitonov().values())
    r = np.abs(companion_roots(np.array(polys, dtype=float)).ravel())
    return r[r > 1e-12 * max(1.0, r.max(initial=0.0))]


#: Frequencies of the dense sweep that looks for the band where 0 enters the value sets.
DENSE_SWEEP = 4000


def _sweep_range(target, T) -> tuple[float, float]:
    """Two decades or more around the vertex polynomials' root magnitudes (rad/s)."""
    r = _vertex_root_magnitudes(target, T)
    lo, hi = (r.min() / 5, r.max() * 5) if r.size else (0.1, 10.0)
    if hi / lo < 100:
        mid = math.sqrt(lo * hi)
        lo, hi = mid / 10, mid * 10
    return float(lo), float(hi)


def _origin_band(target, T) -> tuple[float, float] | None:
    """The first band of a dense sweep where 0 is in the decisive value set, or None."""
    dense = np.geomspace(*_sweep_range(target, T), DENSE_SWEEP)
    inside = _raw_value_sets(target, dense, T)[7]
    if not inside.any():
        return None
    first = int(np.argmax(inside))
    last = first + (int(np.argmin(inside[first:])) - 1 if not inside[first:].all() else inside[first:].size - 1)
    return float(dense[first]), float(dense[last])


def frequency_sweep(target, count: int = 12, T=None) -> np.ndarray:
    """``count`` log-spaced frequencies (rad/s) covering the vertex polynomials' root magnitudes.

    When a dense sweep finds frequencies where 0 lies in the value set, the
    first such band is resolved: its ends, its middle and a frequency just
    before and just after it replace the nearby grid points, so a picture of a
    failing family shows the origin entering and leaving.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.frequency_sweep(ku.example("servo"), 4).round(3)   # the vertex roots span 2.6 .. 200 rad/s
    array([5.250000e-01, 6.777000e+00, 8.753800e+01, 1.130716e+03])
    """
    target = family_target(target)
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise SpecError("count", f"expected a whole number >= 2, got {count!r}")
    lo, hi = _sweep_range(target, T)
    omega = np.geomspace(lo, hi, count)
    band = _origin_band(target, T)
    if band is not None:
        band_lo, band_hi = band
        far = (omega < band_lo / 1.5) | (omega > band_hi * 1.5)
        omega = np.unique(np.concatenate([omega[far], [math.sqrt(band_lo * band_hi)]]))
    return omega


def value_set_data(target, omegas=None, *, T=None, normalize: bool = True, count: int = 12) -> ValueSets:
    """Value sets (Kharitonov rectangles) of ``Q(jw)`` and ``Pc(jw)`` at a frequency sweep.

    Parameters
    ----------
    target : UDEDesign or IntervalPolynomial
        For an interval polynomial only its own Kharitonov rectangles are computed.
    omegas : sequence of float, optional
        Frequencies ``w >= 0`` in rad/s; default :func:`frequency_sweep` (``count`` values).
    T : float, optional
        Filter time constant; default ``design.T``.
    normalize : bool
        Divide the values at each frequency by the modulus of the box centre's
        value there (a positive scale, so shapes, orientation and zero
        exclusion are kept), which brings all frequencies into one picture.
    count : int
        Number of automatic frequencies.

    Returns
    -------
    ValueSets

    Examples
    --------
    The soft servo at ``T = 0.1`` fails: the origin enters the ``Pc`` value
    sets from about 5.0 to 7.1 rad/s (``origin_band``); the picture shows the
    middle of that band.

    >>> import kharitonov_ude as ku
    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),   # examples/soft-servo.toml
    ...                     ku.ReferenceModel([25, 10], bm=25), k=[0, 0], T=0.1)
    >>> v = ku.value_set_data(soft)
    >>> [round(w, 2) for w in v.origin_band], v.omega[v.contains_origin].round(2)
    ([5.01, 7.07], array([5.95]))
    >>> bool(ku.value_set_data(soft.with_k([20, 20])).contains_origin.any())
    False
    """
    target = family_target(target)
    if omegas is None:
        omega = frequency_sweep(target, count, T)
    else:
        omega = np.asarray(real_vector("omegas", omegas), dtype=float)
        if omega.size == 0:
            raise SpecError("omegas", "expected at least one frequency")
        if np.any(omega < 0):
            raise SpecError("omegas", f"frequencies must be >= 0 (zero exclusion is over w >= 0), got {omega.min()!r}")
    q_rect, q_vertices, q_centre, pc_rect, pc_vertices, pc_centre, d, inside, T = _raw_value_sets(target, omega, T)

    def scale_of(centre):
        if not normalize:
            return np.ones(omega.size)
        s = np.abs(centre)
        return np.where(s > 0, s, 1.0)

    q_scale = scale_of(q_centre)
    q_rect = q_rect / q_scale[:, None]
    q_vertices = {k: v / q_scale for k, v in q_vertices.items()}
    pc_scale = None
    if pc_rect is not None:
        pc_scale = scale_of(pc_centre)
        pc_rect = pc_rect / pc_scale[:, None]
        pc_vertices = {k: v / pc_scale for k, v in pc_vertices.items()}
        d = d / pc_scale
    kind = "ude" if isinstance(target, UDEDesign) else "interval"
    n = target.n if kind == "ude" else target.degree
    band = _origin_band(target, T)
    return ValueSets(omega, q_rect, q_vertices, pc_rect, pc_vertices, d, inside, q_scale, pc_scale, T, kind, n, band)


def plot_value_sets(target, omegas=None, *, which: str = "pc", T=None, normalize: bool = True, count: int = 12, ax=None):
    """Draw the value-set rectangles with their four vertex images and the origin.

    Takes the arguments of :func:`value_set_data`, or its result as the first
    argument.  Rectangles are coloured by frequency (colour bar); a rectangle
    that holds the origin is drawn thick and red.

    Parameters
    ----------
    which : {"pc", "q"}
        ``"pc"``: the rotated, scaled, shifted rectangles of ``Pc(jw)`` whose
        zero exclusion decides robust stability; ``"q"``: the Kharitonov
        rectangles of ``Q(jw)`` (the only choice for an interval polynomial).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> fig = Figure(figsize=(10, 4))
    >>> left, right = fig.subplots(1, 2)
    >>> ax = ku.plot_value_sets(ku.example("servo"), ax=left)              # Pc(jw), decisive
    >>> ax = ku.plot_value_sets(ku.example("bck-6.1"), ax=right)           # Kharitonov rectangles
    >>> ax is right
    True
    """
    from matplotlib import cm
    from matplotlib.colors import LogNorm, Normalize, to_rgb
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon
    from matplotlib.ticker import FuncFormatter, NullFormatter

    data = target if isinstance(target, ValueSets) else value_set_data(
        target, omegas, T=T, normalize=normalize, count=count
    )
    if which not in ("pc", "q"):
        raise SpecError("which", f"expected 'pc' or 'q', got {which!r}")
    if data.kind == "interval":
        which = "q"
    ax = axes_or_current(ax)
    if which == "pc":
        rect, vertices, decisive = data.pc_rectangle, data.pc_vertices, True
        scaled = data.pc_scale is not None and not np.all(data.pc_scale == 1)
        symbol = r"P_c"
    else:
        rect, vertices = data.q_rectangle, data.q_vertices
        decisive = data.kind == "interval"
        scaled = not np.all(data.q_scale == 1)
        symbol = "Q" if data.kind == "ude" else "p"
    omega = data.omega
    positive = omega[omega > 0]
    norm = LogNorm(positive.min(), positive.max()) if positive.size > 1 and positive.max() > positive.min() else Normalize(
        omega.min(), omega.max() + 1e-300
    )
    cmap = cm.viridis
    fails = data.contains_origin if decisive else np.zeros(omega.size, dtype=bool)
    colours = [cmap(norm(w)) if w > 0 or not isinstance(norm, LogNorm) else cmap(0.0) for w in omega]
    # Outlines only, coloured by frequency: overlapping rectangles stay distinguishable.  The ones
    # holding 0 are filled red and drawn last, on top, with their frequency written beside them.
    order = sorted(range(omega.size), key=lambda i: (bool(fails[i]), i))
    for i in order:
        corners = np.column_stack([rect[i].real, rect[i].imag])
        if fails[i]:
            ax.add_patch(Polygon(corners, closed=True, facecolor=FAIL_COLOUR, alpha=0.16, edgecolor="none", zorder=2))
        ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor=FAIL_COLOUR if fails[i] else colours[i],
                             lw=2.2 if fails[i] else 1.3, zorder=2.5 if fails[i] else 2))  # fmt: skip
    handles = []
    for name, values in vertices.items():
        ax.scatter(values.real, values.imag, c=colours, marker=VERTEX_MARKERS[name], s=16,
                   edgecolors="black", linewidths=0.4, zorder=3)  # fmt: skip
        label = f"vertex {name}" + (f" = {_KHARITONOV_OF[name]}" if which == "q" and name in _KHARITONOV_OF else "")
        handles.append(
            Line2D([], [], ls="none", marker=VERTEX_MARKERS[name], mfc="#bbbbbb", mec="black", label=label)
        )
    _label_failing(ax, rect, omega, fails)
    ax.plot([0], [0], marker="+", ms=14, mew=2.2, color="black", ls="none", zorder=4)
    handles.append(Line2D([], [], ls="none", marker="+", ms=11, mew=2.2, color="black", label="origin"))
    if which == "pc" and omega.size <= 3:  # few frequencies: show the shift D(jw) as well
        ax.plot(data.d.real, data.d.imag, ls="none", marker="x", ms=8, mew=1.8, color="#555555", zorder=4)
        handles.append(Line2D([], [], ls="none", marker="x", ms=8, mew=1.8, color="#555555",
                              label=r"shift $D(j\omega) = (P_m + P_k)(j\omega)$"))  # fmt: skip
    single = omega.size == 1
    label = f"value set at ω = {fmt(omega[0])} rad/s" if single else "value set at one ω"
    handles.insert(0, Patch(fill=False, edgecolor=cmap(0.5), lw=1.3, label=label))
    if fails.any():
        handles.insert(1, Patch(facecolor=(*to_rgb(FAIL_COLOUR), 0.16), edgecolor=FAIL_COLOUR, lw=2.2,
                                label="value set holding 0"))  # fmt: skip
    if not single:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        cbar = ax.figure.colorbar(sm, ax=ax, label=r"frequency $\omega$ (rad/s)")
        plain = FuncFormatter(lambda v, _: f"{v:g}")  # 0.6, not 6 x 10^-1
        cbar.ax.yaxis.set_major_formatter(plain)
        cbar.ax.yaxis.set_minor_formatter(plain if norm.vmax / max(norm.vmin, 1e-300) < 10 else NullFormatter())
    ax.margins(x=0.05, y=0.12 if fails.any() else 0.05)  # room for the red labels above the rectangles
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0, color="#999999", lw=0.6, zorder=0)
    ax.axvline(0, color="#999999", lw=0.6, zorder=0)
    if scaled:
        unit = "normalised by |centre value|, dimensionless"
    elif data.kind == "ude":
        unit = rf"$\mathrm{{s}}^{{-{data.n}}}$"  # monic of degree n in s (1/s): unit s^-n
    else:
        unit = "units of the coefficients"
    ax.set_xlabel(rf"Re ${symbol}(j\omega)$ ({unit})")
    ax.set_ylabel(rf"Im ${symbol}(j\omega)$ ({unit})")
    if which == "pc":
        what = rf"Value sets of $P_c(j\omega) = D(j\omega) + j\omega T\,Q(j\omega)$, T = {fmt_time(data.T)}"
    elif data.kind == "ude":
        what = r"Kharitonov rectangles of $Q(j\omega) = (P_m + P_k + P - P_a)(j\omega)$"
    else:
        what = r"Kharitonov rectangles of the interval polynomial $p(j\omega)$"
    shown = f"ω = {fmt(omega[0])} rad/s" if single else f"{omega.size} frequencies"
    band = data.origin_band if decisive else None
    dense = f"ω in [{fmt(band[0])}, {fmt(band[1])}] rad/s" if band is not None else ""
    if not decisive:
        verdict = f"{shown} (Q itself need not exclude 0)"
    elif fails.any():
        hits = omega[fails]
        where = f"ω = {fmt(hits[0])}" if hits.size == 1 else f"ω in [{fmt(hits.min())}, {fmt(hits.max())}]"
        verdict = f"0 lies in the value set at {fails.sum()} of {shown}, {where} rad/s (red)"
        if band is not None:
            verdict += f";\n0 enters at ω = {fmt(band[0])} and leaves at {fmt(band[1])} rad/s (dense sweep)"
    elif band is not None:
        verdict = f"0 excluded at the {shown} shown, but it lies in the value sets for {dense} (dense sweep)"
    else:
        verdict = f"0 excluded at {shown}" if single else f"0 excluded at all {shown} shown"
    ax.set_title(f"{what}\n{verdict}", fontsize=10)
    legend_below(ax, handles, ncol=3, reserve=0 if single else 90)
    return ax


def _label_failing(ax, rect: np.ndarray, omega: np.ndarray, fails: np.ndarray) -> None:
    """Write ``w = ...`` above each rectangle that holds 0 (stacked when there are several)."""
    for k, i in enumerate(np.flatnonzero(fails)):
        re, im = rect[i].real, rect[i].imag
        ax.annotate(f"ω = {fmt(omega[i])} rad/s", ((re.min() + re.max()) / 2, im.max()), xytext=(0, 3 + 10 * k),
                    textcoords="offset points", ha="center", va="bottom", fontsize=7.5, color=FAIL_COLOUR,
                    zorder=5)  # fmt: skip
