"""The exact largest admissible filter time constant ``T_max`` over a plane of two gains.

Every picture is a *data* function (numpy only, a frozen result with ``to_dict()``) and a
*drawing* function taking that result or the data function's arguments and ``ax=None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import ude_design
from .._errors import SpecError
from ..families._model import UDEDesign
from ._common import (
    UNBOUNDED_COLOUR,
    array_dict,
    axes_or_current,
    design_parameter,
    fmt,
    fmt_time,
    grid_values,
    legend_below,
    parameter_label,
    round_levels,
    strips,
)


@dataclass(frozen=True, eq=False)
class TmaxMap:
    """The exact largest admissible filter time constant over a plane of two gains.

    Attributes
    ----------
    x_name, y_name : str
        Gains ``"k1"`` .. ``"kn"``.
    x, y : ndarray
        Grid values, shapes (nx,) and (ny,).
    T_max : ndarray, shape (ny, nx)
        Supremum of the admissible interval that starts at 0 (from
        :func:`admissible_T`); ``inf`` where every small-to-large T works up
        to infinity, ``0`` where no small T works.
    disconnected : ndarray of bool, shape (ny, nx)
        The admissible set has more than one interval (some T above T_max work again).
    k : tuple of float
        The gains held fixed.
    point : tuple of float
        The design's own gains on the two axes.
    T : float or None
        The design's filter time constant (drawn as a contour when finite).
    n : int

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> m = ku.tmax_map_data(ku.example("servo"), "k1", "k2", [0.0, 10.0], [0.0, 10.0])
    >>> m.T_max                               # the servo admits every T > 0 at these gains
    array([[inf, inf],
           [inf, inf]])
    >>> m.point, m.T, bool(m.disconnected.any())
    ((0.0, 0.0), 0.005, False)
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    T_max: np.ndarray
    disconnected: np.ndarray
    k: tuple[float, ...]
    point: tuple[float, float]
    T: float | None
    n: int

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def tmax_map_data(
    design: UDEDesign, x: str = "k1", y: str = "k2", x_values=None, y_values=None, *, dask=None
) -> TmaxMap:
    """``T_max`` at every point of a grid of two gains (exact, one :func:`admissible_T` per point).

    Parameters
    ----------
    design : UDEDesign
        Supplies the plant box, reference model and the gains not on an axis.
    x, y : str
        Two different gains ``"k1"`` .. ``"kn"``.
    x_values, y_values : sequence of float
        Strictly increasing grid values.
    dask : None, str or distributed.Client, optional
        Compute strips of grid rows on dask (``"local"``, ``"tcp://host:port"``
        or a Client); every point is computed alone, so the map is the same.

    Returns
    -------
    TmaxMap

    Examples
    --------
    The soft servo: ``T_max`` grows with ``k2`` (compare the stability region at
    ``T = 0.1`` in :func:`stability_region_data`); ``(20, 20)`` is what
    :func:`synthesize` finds with ``k_bound=20``.

    >>> import kharitonov_ude as ku
    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),   # examples/soft-servo.toml
    ...                     ku.ReferenceModel([25, 10], bm=25), k=[0, 0], T=0.1)
    >>> m = ku.tmax_map_data(soft, "k1", "k2", [0, 10, 20], [0, 10, 20])
    >>> m.T_max.round(4)                      # rows: k2 = 0, 10, 20; columns: k1
    array([[0.0845, 0.0808, 0.0777],
           [0.2309, 0.2481, 0.2697],
           [0.3811, 0.4305, 0.4974]])
    >>> ku.tmax_map_data(soft, "k1", "k1", [0.0], [0.0])
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: y: the two axes must be different gains, got 'k1' twice
    """

    design = ude_design("design", design)
    n = design.n
    x = design_parameter("x", x, n)
    y = design_parameter("y", y, n)
    for field_name, name in (("x", x), ("y", y)):
        if name == "T":
            raise SpecError(field_name, "a T_max map is drawn over two gains; T is its value, not an axis")
    if x == y:
        raise SpecError("y", f"the two axes must be different gains, got {x!r} twice")
    if x_values is None or y_values is None:
        raise SpecError("x_values" if x_values is None else "y_values", "grid values are required")
    xs = grid_values("x_values", x_values)
    ys = grid_values("y_values", y_values)
    ix, iy = int(x[1:]) - 1, int(y[1:]) - 1
    if dask is None:
        T_max, disconnected = _tmax_rows(design, ix, iy, xs, ys)
    else:
        from .._parallel import map_chunks

        bounds = strips(ys.size, 1)
        parts = map_chunks(_tmax_rows, [(design, ix, iy, xs, ys[a:b]) for a, b in bounds], dask=dask)
        T_max = np.concatenate([t for t, _ in parts])
        disconnected = np.concatenate([d for _, d in parts])
    return TmaxMap(x, y, xs, ys, T_max, disconnected, tuple(design.k), (design.k[ix], design.k[iy]), design.T, n)


def _tmax_rows(design: UDEDesign, ix: int, iy: int, xs: np.ndarray, ys: np.ndarray):
    """``T_max`` and the disconnected flag on the grid rows ``ys`` (one :func:`admissible_T` per point)."""
    from ..analysis._trange import admissible_T

    T_max = np.empty((ys.size, xs.size))
    disconnected = np.zeros((ys.size, xs.size), dtype=bool)
    k = list(design.k)
    for row, yv in enumerate(ys):
        for col, xv in enumerate(xs):
            k[ix], k[iy] = float(xv), float(yv)
            result = admissible_T(design.with_k(k))
            T_max[row, col] = math.inf if result.T_max is None else result.T_max
            disconnected[row, col] = len(result.intervals) > 1
    return T_max, disconnected


def plot_tmax_map(design, x="k1", y="k2", x_values=None, y_values=None, *, levels=None, ax=None):
    """Draw ``T_max`` over a gain plane: a log colour map with labelled contours.

    Takes the arguments of :func:`tmax_map_data`, or its result as the first
    argument.  Unbounded ``T_max`` and ``T_max = 0`` get their own colours;
    the design's own ``T`` is drawn as a contour (gains left of it admit that T).

    Parameters
    ----------
    levels : sequence of float, optional
        Contour levels in seconds; default about six log-spaced values.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> m = ku.tmax_map_data(ku.example("servo").with_T(0.05), "k1", "k2", [-20, 0, 20], [-5, 0, 5])
    >>> ax = ku.plot_tmax_map(m, ax=Figure().subplots())   # a computed map is drawn as it is
    >>> ax.get_xlabel().startswith("gain")
    True
    """
    from matplotlib.colors import ListedColormap, LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    data = design if isinstance(design, TmaxMap) else tmax_map_data(design, x, y, x_values, y_values)
    ax = axes_or_current(ax)
    tm = data.T_max
    finite = np.isfinite(tm) & (tm > 0)
    handles = []
    if finite.any():
        lo, hi = float(tm[finite].min()), float(tm[finite].max())
        if hi <= lo:
            lo, hi = lo / 2, hi * 2
        norm = LogNorm(lo, hi)
        mesh = ax.pcolormesh(
            data.x, data.y, np.where(finite, tm, np.nan), norm=norm, cmap="viridis", shading="nearest", rasterized=True
        )
        cbar = ax.figure.colorbar(mesh, ax=ax, label=r"$T_{\max}$")
        if levels is None:
            levels = round_levels(lo, hi)
        levels = [float(v) for v in levels if lo < v < hi]
        if data.T is not None:  # the design's T gets its own (red) contour below
            levels = [v for v in levels if abs(math.log(v / data.T)) > math.log(1.05)]
        if levels:
            z = np.where(finite, tm, np.nan)
            cs = ax.contour(data.x, data.y, z, levels=levels, colors="white", linewidths=1.0)
            # inline=False keeps each line whole; a translucent box keeps its label readable on it
            for text in ax.clabel(cs, inline=False, fmt=fmt_time, fontsize=7.5, colors="black"):
                text.set_bbox(dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none", alpha=0.75))
            handles.append(Line2D([], [], color="0.55", lw=1.0, label=r"contours of $T_{\max}$ (white, labelled)"))
            cbar.add_lines(cs)
        design_T = [data.T] if data.T is not None and lo < data.T < hi else []
        ticks = sorted({*levels, *design_T}) or [lo, hi]
        if design_T:
            cbar.ax.axhline(data.T, color="#e74c3c", lw=1.8)
        cbar.set_ticks(ticks, labels=[fmt_time(v) for v in ticks])
        cbar.minorticks_off()
    special = np.where(np.isinf(tm), 1.0, np.where(tm == 0, 0.0, np.nan))
    if np.isfinite(special).any():
        ax.pcolormesh(data.x, data.y, special, cmap=ListedColormap(["#7f7f7f", UNBOUNDED_COLOUR]), vmin=0, vmax=1,
                      shading="nearest", rasterized=True)  # fmt: skip
    if np.isinf(tm).any():
        handles.append(Patch(color=UNBOUNDED_COLOUR, label=r"$T_{\max} = \infty$ (every T > 0 works)"))
    if (tm == 0).any():
        handles.append(Patch(color="#7f7f7f", label="no T > 0 works"))
    if data.disconnected.any():
        yy, xx = np.nonzero(data.disconnected)
        ax.plot(data.x[xx], data.y[yy], ls="none", marker=".", ms=2, color="#e67e22")
        handles.append(Line2D([], [], ls="none", marker=".", color="#e67e22", label="admissible T set disconnected"))
    if data.T is not None and finite.any() and tm[finite].min() < data.T < tm[finite].max():
        ax.contour(data.x, data.y, np.where(np.isinf(tm), 1e300, tm), levels=[data.T], colors="#e74c3c",
                   linewidths=1.8)  # fmt: skip
        handles.append(Line2D([], [], color="#e74c3c", lw=1.8, label=rf"$T_{{\max}}$ = design T = {fmt_time(data.T)}"))
    px, py = data.point
    if data.x[0] <= px <= data.x[-1] and data.y[0] <= py <= data.y[-1]:
        ax.plot([px], [py], marker="*", ms=13, color="#e74c3c", mec="black", ls="none")
        handles.append(Line2D([], [], marker="*", ms=11, color="#e74c3c", mec="black", ls="none", label="the design"))
    ax.set_xlabel(parameter_label(data.x_name, data.n))
    ax.set_ylabel(parameter_label(data.y_name, data.n))
    others = [f"k{i + 1} = {fmt(v)}" for i, v in enumerate(data.k) if f"k{i + 1}" not in (data.x_name, data.y_name)]
    ax.set_title(
        r"Exact $T_{\max}$ (largest T of the admissible interval from 0) over "
        f"({data.x_name}, {data.y_name})" + (f", {', '.join(others)}" if others else "") + f"\n{tm.size} grid points",
        fontsize=10,
    )
    if handles:
        legend_below(ax, handles, ncol=3, reserve=90)
    return ax
