"""Pictures of a design: stability regions, T_max maps, value sets, root clouds.

Every picture comes as a pair: a *data* function that returns the arrays
drawn (a frozen result with ``to_dict()``; numpy only, no matplotlib) and a
*drawing* function that takes ``ax=None`` (default: the current Axes), draws,
and returns the Axes; it never calls ``show()``.  A drawing function accepts
either the data function's arguments or its result, so one computation can be
drawn twice.  matplotlib is imported by the drawing functions only; this
module is itself imported lazily by ``kharitonov_ude.__getattr__``.

Coefficients are lowest power first throughout.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from .._errors import KharitonovWarning, SpecError
from ..families._interval import IntervalPolynomial
from ..families._model import UDEDesign
from ..analysis._montecarlo import companion_roots, sample_members
from ..stability._routh import is_hurwitz_batch
from .._validate import design_or_family, real_number, real_vector, ude_design

__all__ = [
    "StabilityRegion",
    "stability_region_data",
    "plot_stability_region",
    "TmaxMap",
    "tmax_map_data",
    "plot_tmax_map",
    "ValueSets",
    "value_set_data",
    "plot_value_sets",
    "RootCloud",
    "root_cloud_data",
    "plot_root_cloud",
    "check_figure",
    "check_plot_path",
    "save_figure",
]

#: Order of the vertices around the value-set rectangle for w > 0:
#: (min Re, min Im) -> (max Re, min Im) -> (max Re, max Im) -> (min Re, max Im).
RECTANGLE_ORDER = ("P11", "P21", "P22", "P12")
_KHARITONOV_OF = {"P11": "K1", "P12": "K3", "P21": "K4", "P22": "K2"}

_ROBUST_COLOUR = "#4c72b0"
_NOMINAL_COLOUR = "#f5c28b"
_UNSTABLE_COLOUR = "#f2f2f2"
_FAIL_COLOUR = "#c0392b"
_UNBOUNDED_COLOUR = "#f9d5e5"  # pale pink: outside viridis, so "unbounded" is not read as "large"
_VERTEX_MARKERS = {"P11": "o", "P12": "s", "P21": "^", "P22": "D", "K1": "o", "K2": "D", "K3": "s", "K4": "^"}


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------


def _pyplot():
    import matplotlib.pyplot as plt  # optional layer: only the drawing functions need it

    return plt


def _axes(ax):
    return _pyplot().gca() if ax is None else ax


def _values(field_name: str, values, positive: bool = False) -> np.ndarray:
    out = np.asarray(real_vector(field_name, values), dtype=float)
    if out.size < 2:
        raise SpecError(field_name, f"expected at least 2 grid values, got {out.size}")
    if np.any(np.diff(out) <= 0):
        raise SpecError(field_name, "expected strictly increasing grid values")
    if positive and out[0] <= 0:
        raise SpecError(field_name, f"filter time constants must be > 0, got {out[0]!r}")
    return out


def _parameter(field_name: str, name, n: int) -> str:
    names = [f"k{i}" for i in range(1, n + 1)] + ["T"]
    if name not in names:
        raise SpecError(field_name, f"unknown design parameter {name!r}; expected one of {', '.join(names)}")
    return name


def parameter_label(name: str, n: int) -> str:
    """Axis label with units: ``k_i`` multiplies ``s^(i-1)`` in a monic degree-n polynomial,
    so its unit is ``s^-(n+1-i)``; ``T`` is in seconds."""
    if name == "T":
        return "filter time constant $T$ (s)"
    i = int(name[1:])
    power = n + 1 - i
    unit = r"$\mathrm{s}^{-1}$" if power == 1 else rf"$\mathrm{{s}}^{{-{power}}}$"
    return rf"gain $k_{{{i}}}$ ({unit})"


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _fmt_time(T: float) -> str:
    return f"{T * 1e3:.4g} ms" if T < 1 else f"{T:.4g} s"


def _pc_grid(design: UDEDesign, K: np.ndarray, T: np.ndarray, F: np.ndarray) -> np.ndarray:
    """``Pc = (1 + T s)(Pm + Pk) + T s f`` for gains ``K`` (N, n), filter constants ``T`` (N,)
    and plant parameters ``F`` (V, n): coefficients (N, V, n + 2), lowest power first.

    The same floating-point operations, in the same order, as :meth:`UDEDesign.pc`."""
    n = design.n
    N, V = K.shape[0], F.shape[0]
    d = np.concatenate([np.asarray(design.reference.am)[None, :] + K, np.ones((N, 1))], axis=1)
    out = np.zeros((N, V, n + 2))
    out[:, :, : n + 1] = d[:, None, :]
    out[:, :, 1:] += T[:, None, None] * d[:, None, :]
    out[:, :, 1 : n + 1] += T[:, None, None] * F[None, :, :]
    return out


def _spectral_abscissa(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots of each row (N, m + 1) -> (N,), via batched eigenvalues."""
    return np.max(companion_roots(coeffs).real, axis=1)


def _nominal_f(design: UDEDesign, nominal) -> tuple[float, ...]:
    if nominal is None:
        return tuple((lo + hi) / 2 for lo, hi in zip(design.plant.f_lower, design.plant.f_upper))
    f = real_vector("nominal", nominal, design.n, "the plant order n = len(plant.a)")
    for i, (fi, lo, hi) in enumerate(zip(f, design.plant.f_lower, design.plant.f_upper)):
        if not lo <= fi <= hi:
            raise SpecError(f"nominal[{i}]", f"{fi!r} is outside the plant box [{lo!r}, {hi!r}]")
    return f


def _lines(x: np.ndarray, y: np.ndarray, z: np.ndarray, level: float = 0.0) -> tuple[np.ndarray, ...]:
    """Level-set polylines of ``z`` (len(y), len(x)) by marching squares (contourpy)."""
    import contourpy  # a matplotlib dependency; pure computation, no drawing

    finite = np.where(np.isfinite(z), z, np.nan)
    gen = contourpy.contour_generator(x, y, finite, line_type=contourpy.LineType.Separate)
    return tuple(np.asarray(line) for line in gen.lines(level))


def _array_dict(obj, names) -> dict:
    out = {}
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, np.ndarray):
            if np.iscomplexobj(value):
                value = {"re": value.real.tolist(), "im": value.imag.tolist()}
            else:
                value = np.where(np.isinf(value), None, value).tolist() if value.dtype.kind == "f" else value.tolist()
        elif isinstance(value, tuple) and value and isinstance(value[0], np.ndarray):
            value = [v.tolist() for v in value]
        elif isinstance(value, dict):
            value = {
                k: ({"re": v.real.tolist(), "im": v.imag.tolist()} if np.iscomplexobj(v) else np.asarray(v).tolist())
                for k, v in value.items()
            }
        elif isinstance(value, tuple):
            value = list(value)
        elif isinstance(value, float) and not math.isfinite(value):
            value = None
        out[name] = value
    return out


# ----------------------------------------------------------------------------
# stability region in a plane of two design parameters
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StabilityRegion:
    """The robustly stable and the nominally stable set on a grid of two design parameters.

    Attributes
    ----------
    x_name, y_name : str
        ``"k1"`` .. ``"kn"`` or ``"T"``.
    x, y : ndarray
        Grid values, shapes (nx,) and (ny,).
    robust : ndarray of bool, shape (ny, nx)
        Exact vertex test: all four polynomials ``Pm + Pk + T s P_pq`` Hurwitz.
    nominal : ndarray of bool, shape (ny, nx)
        Exact Hurwitz test of the nominal plant's ``Pc`` only.
    margin, nominal_margin : ndarray, shape (ny, nx)
        Signed margins: minus the largest real part of the roots of the four
        vertex polynomials (of the nominal ``Pc``); positive exactly where the
        point is stable (up to rounding right at the boundary).
    boundary, nominal_boundary : tuple of ndarray
        Polylines, each of shape (p, 2) in (x, y), where the margin is zero.
    T : float or None
        The fixed filter time constant (None when T is an axis).
    k : tuple of float
        The gains held fixed (the axes' entries are replaced by the grid).
    nominal_f : tuple of float
        The plant parameters of the nominal plant.
    point : tuple of float or None
        The design's own (x, y), when it has both values.
    n : int
        Plant order (for the units of the gains).
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    robust: np.ndarray
    nominal: np.ndarray
    margin: np.ndarray
    nominal_margin: np.ndarray
    boundary: tuple
    nominal_boundary: tuple
    T: float | None
    k: tuple[float, ...]
    nominal_f: tuple[float, ...]
    point: tuple[float, float] | None
    n: int

    def to_dict(self) -> dict:
        return _array_dict(self, self.__dataclass_fields__)


def stability_region_data(
    design: UDEDesign, x: str = "k1", y: str = "k2", x_values=None, y_values=None, *, T=None, nominal=None,
    dask=None,
) -> StabilityRegion:
    """Robust and nominal stability on a grid of two design parameters.

    Each grid point is decided exactly by the paper's vertex test: the four
    vertex polynomials of all points are built at once and decided by one
    call of :func:`is_hurwitz_batch`.  The boundary is traced as the zero
    level set of a signed margin (minus the largest real part of the vertex
    polynomials' roots).

    Parameters
    ----------
    design : UDEDesign
        Supplies the plant box, the reference model and the gains not on an axis.
    x, y : str
        Parameters on the axes: ``"k1"`` .. ``"kn"`` (the gains ``k_i``) or
        ``"T"``; ``(k1, k2)`` for fixed T, or ``(k_i, T)``.
    x_values, y_values : sequence of float
        Strictly increasing grid values (T values > 0; log-spaced works well).
    T : float, optional
        Filter time constant when neither axis is ``"T"``; default ``design.T``.
    nominal : sequence of float, optional
        Nominal plant parameters ``f`` inside the box; default its centre.
    dask : None, str or distributed.Client, optional
        Decide the grid in strips on dask: ``"local"`` (a local cluster of
        2 workers), a scheduler address ``"tcp://host:port"`` or a Client.
        Each point's answer does not depend on the strip it is in, so the
        result is the same as without.

    Returns
    -------
    StabilityRegion
    """
    design = ude_design("design", design)
    n = design.n
    x = _parameter("x", x, n)
    y = _parameter("y", y, n)
    if x == y:
        raise SpecError("y", f"the two axes must be different parameters, got {x!r} twice")
    if x_values is None or y_values is None:
        raise SpecError("x_values" if x_values is None else "y_values", "grid values are required")
    xs = _values("x_values", x_values, positive=x == "T")
    ys = _values("y_values", y_values, positive=y == "T")
    if "T" in (x, y):
        T_fixed = None
    else:
        T_fixed = design._require_T(None if T is None else real_number("T", T))
        if T_fixed <= 0:
            raise SpecError("T", f"the filter time constant must be > 0, got {T_fixed!r}")
    f_nom = _nominal_f(design, nominal)

    X, Y = np.meshgrid(xs, ys)  # (ny, nx)
    N = X.size
    K = np.broadcast_to(np.asarray(design.k, dtype=float), (N, n)).copy()
    Tgrid = np.full(N, np.nan if T_fixed is None else T_fixed)
    for name, grid in ((x, X), (y, Y)):
        if name == "T":
            Tgrid = grid.ravel().copy()
        else:
            K[:, int(name[1:]) - 1] = grid.ravel()

    vertex_f = np.array(list(design.vertex_f().values()), dtype=float)  # P11, P12, P21, P22
    F = np.vstack([vertex_f, np.asarray(f_nom)[None, :]])
    if dask is None:
        verdicts, abscissa = _region_points(design, K, Tgrid, F)
    else:
        from .._parallel import map_chunks

        bounds = _strips(N, X.shape[1])
        parts = map_chunks(_region_points, [(design, K[a:b], Tgrid[a:b], F) for a, b in bounds], dask=dask)
        verdicts = np.concatenate([v for v, _ in parts])
        abscissa = np.concatenate([r for _, r in parts])
    shape = X.shape
    robust = verdicts[:, :4].all(axis=1).reshape(shape)
    nominal_ok = verdicts[:, 4].reshape(shape)
    margin = (-abscissa[:, :4].max(axis=1)).reshape(shape)
    nominal_margin = (-abscissa[:, 4]).reshape(shape)

    values = {f"k{i + 1}": kv for i, kv in enumerate(design.k)}
    values["T"] = design.T if T_fixed is None else T_fixed
    point = None
    if values[x] is not None and values[y] is not None:
        point = (float(values[x]), float(values[y]))
    return StabilityRegion(
        x, y, xs, ys, robust, nominal_ok, margin, nominal_margin,
        _lines(xs, ys, margin), _lines(xs, ys, nominal_margin),
        T_fixed, tuple(design.k), f_nom, point, n,
    )  # fmt: skip


def _region_points(design: UDEDesign, K: np.ndarray, Tgrid: np.ndarray, F: np.ndarray):
    """Verdicts and spectral abscissae (N, 5) of the four vertex polynomials and the nominal ``Pc``
    at N grid points: one batched Routh call (and one batched eigenvalue call)."""
    n = design.n
    N = K.shape[0]
    polys = _pc_grid(design, K, Tgrid, F)  # (N, 5, n + 2)
    verdicts = is_hurwitz_batch(polys.reshape(-1, n + 2)).reshape(N, 5)
    abscissa = _spectral_abscissa(polys.reshape(-1, n + 2)).reshape(N, 5)
    return verdicts, abscissa


#: Strips of a grid sent to dask: about this many, each whole grid rows.
DASK_STRIPS = 8


def _strips(size: int, row: int) -> list[tuple[int, int]]:
    """Bounds ``[a, b)`` cutting ``size`` grid points (rows of ``row`` points) into strips."""
    rows = max(1, size // max(row, 1))
    step = max(1, -(-rows // DASK_STRIPS)) * max(row, 1)
    return [(a, min(a + step, size)) for a in range(0, size, step)]


def _log_axis(values: np.ndarray) -> bool:
    return values[0] > 0 and values[-1] / values[0] > 20


def plot_stability_region(design, x="k1", y="k2", x_values=None, y_values=None, *, T=None, nominal=None, ax=None):
    """Draw the robustly stable region beside the nominal-only one.

    Takes the arguments of :func:`stability_region_data`, or its result as
    the first argument.  Robustly stable points are filled dark, points where
    only the nominal plant is stable light (the price of robustness); the
    boundaries are the margins' zero level sets.  A ``T`` axis spanning more
    than a factor of 20 is drawn on a log scale.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    region = design if isinstance(design, StabilityRegion) else stability_region_data(
        design, x, y, x_values, y_values, T=T, nominal=nominal
    )
    ax = _axes(ax)
    category = np.where(region.robust, 2, np.where(region.nominal, 1, 0))
    cmap = ListedColormap([_UNSTABLE_COLOUR, _NOMINAL_COLOUR, _ROBUST_COLOUR])
    ax.pcolormesh(region.x, region.y, category, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest", rasterized=True)
    for line in region.nominal_boundary:
        ax.plot(line[:, 0], line[:, 1], color="#b9770e", lw=1.5, ls="--")
    for line in region.boundary:
        ax.plot(line[:, 0], line[:, 1], color="#1b2a49", lw=1.8)
    handles = [
        Patch(color=_ROBUST_COLOUR, label="robustly stable (4 vertex polynomials Hurwitz)"),
        Patch(color=_NOMINAL_COLOUR, label="stable for the nominal plant only"),
        Patch(facecolor=_UNSTABLE_COLOUR, edgecolor="#999999", label="unstable for the nominal plant"),
        Line2D([], [], color="#1b2a49", lw=1.8, label="robust boundary"),
        Line2D([], [], color="#b9770e", lw=1.5, ls="--", label="nominal boundary"),
    ]
    if region.point is not None:
        px, py = region.point
        if region.x[0] <= px <= region.x[-1] and region.y[0] <= py <= region.y[-1]:
            ax.plot([px], [py], marker="*", ms=13, color="#e74c3c", mec="black", ls="none")
            handles.append(
                Line2D([], [], marker="*", ms=11, color="#e74c3c", mec="black", ls="none", label="the design")
            )
    for name, setter in ((region.x_name, ax.set_xscale), (region.y_name, ax.set_yscale)):
        values = region.x if name == region.x_name else region.y
        if name == "T" and _log_axis(values):
            setter("log")
    ax.set_xlabel(parameter_label(region.x_name, region.n))
    ax.set_ylabel(parameter_label(region.y_name, region.n))
    fixed = f"T = {_fmt_time(region.T)}" if region.T is not None else "T on the axis"
    others = [f"k{i + 1} = {_fmt(v)}" for i, v in enumerate(region.k) if f"k{i + 1}" not in (region.x_name, region.y_name)]
    ax.set_title(
        f"Robust vs nominal stability in ({region.x_name}, {region.y_name}), {', '.join([fixed, *others])}\n"
        f"exact vertex test at {region.robust.size} grid points; nominal f = "
        f"[{', '.join(_fmt(v) for v in region.nominal_f)}]",
        fontsize=10,
    )
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    return ax


# ----------------------------------------------------------------------------
# T_max over a gain plane
# ----------------------------------------------------------------------------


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
        return _array_dict(self, self.__dataclass_fields__)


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
    """

    design = ude_design("design", design)
    n = design.n
    x = _parameter("x", x, n)
    y = _parameter("y", y, n)
    for field_name, name in (("x", x), ("y", y)):
        if name == "T":
            raise SpecError(field_name, "a T_max map is drawn over two gains; T is its value, not an axis")
    if x == y:
        raise SpecError("y", f"the two axes must be different gains, got {x!r} twice")
    if x_values is None or y_values is None:
        raise SpecError("x_values" if x_values is None else "y_values", "grid values are required")
    xs = _values("x_values", x_values)
    ys = _values("y_values", y_values)
    ix, iy = int(x[1:]) - 1, int(y[1:]) - 1
    if dask is None:
        T_max, disconnected = _tmax_rows(design, ix, iy, xs, ys)
    else:
        from .._parallel import map_chunks

        bounds = _strips(ys.size, 1)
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
    """
    from matplotlib.colors import ListedColormap, LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    data = design if isinstance(design, TmaxMap) else tmax_map_data(design, x, y, x_values, y_values)
    ax = _axes(ax)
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
        ax.figure.colorbar(mesh, ax=ax, label=r"$T_{\max}$ (s)")
        if levels is None:
            levels = np.geomspace(lo, hi, 8)[1:-1] if hi / lo > 1.01 else []
        levels = [v for v in levels if lo < v < hi]
        if levels:
            cs = ax.contour(data.x, data.y, np.where(finite, tm, np.nan), levels=levels, colors="white", linewidths=0.9)
            ax.clabel(cs, fmt=lambda v: _fmt_time(v), fontsize=7)
            handles.append(Line2D([], [], color="0.55", lw=0.9, label=r"contours of $T_{\max}$ (white)"))
    special = np.where(np.isinf(tm), 1.0, np.where(tm == 0, 0.0, np.nan))
    if np.isfinite(special).any():
        ax.pcolormesh(data.x, data.y, special, cmap=ListedColormap(["#7f7f7f", _UNBOUNDED_COLOUR]), vmin=0, vmax=1,
                      shading="nearest", rasterized=True)  # fmt: skip
    if np.isinf(tm).any():
        handles.append(Patch(color=_UNBOUNDED_COLOUR, label=r"$T_{\max} = \infty$ (every T > 0 works)"))
    if (tm == 0).any():
        handles.append(Patch(color="#7f7f7f", label="no T > 0 works"))
    if data.disconnected.any():
        yy, xx = np.nonzero(data.disconnected)
        ax.plot(data.x[xx], data.y[yy], ls="none", marker=".", ms=2, color="#e67e22")
        handles.append(Line2D([], [], ls="none", marker=".", color="#e67e22", label="admissible T set disconnected"))
    if data.T is not None and finite.any() and tm[finite].min() < data.T < tm[finite].max():
        ax.contour(data.x, data.y, np.where(np.isinf(tm), 1e300, tm), levels=[data.T], colors="#e74c3c",
                   linewidths=1.8)  # fmt: skip
        handles.append(Line2D([], [], color="#e74c3c", lw=1.8, label=rf"$T_{{\max}}$ = design T = {_fmt_time(data.T)}"))
    px, py = data.point
    if data.x[0] <= px <= data.x[-1] and data.y[0] <= py <= data.y[-1]:
        ax.plot([px], [py], marker="*", ms=13, color="#e74c3c", mec="black", ls="none")
        handles.append(Line2D([], [], marker="*", ms=11, color="#e74c3c", mec="black", ls="none", label="the design"))
    ax.set_xlabel(parameter_label(data.x_name, data.n))
    ax.set_ylabel(parameter_label(data.y_name, data.n))
    others = [f"k{i + 1} = {_fmt(v)}" for i, v in enumerate(data.k) if f"k{i + 1}" not in (data.x_name, data.y_name)]
    ax.set_title(
        r"Exact $T_{\max}$ (largest T of the admissible interval from 0) over "
        f"({data.x_name}, {data.y_name})" + (f", {', '.join(others)}" if others else "") + f"\n{tm.size} grid points",
        fontsize=10,
    )
    if handles:
        ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    return ax


# ----------------------------------------------------------------------------
# value sets
# ----------------------------------------------------------------------------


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

    def to_dict(self) -> dict:
        return _array_dict(self, self.__dataclass_fields__)


def _target(target):
    return design_or_family("target", target)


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


def frequency_sweep(target, count: int = 12, T=None) -> np.ndarray:
    """``count`` log-spaced frequencies (rad/s) covering the vertex polynomials' root magnitudes.

    When a dense sweep finds frequencies where 0 lies in the value set, the
    first such band is resolved: its ends, its middle and a frequency just
    before and just after it replace the nearby grid points, so a picture of a
    failing family shows the origin entering and leaving.
    """
    target = _target(target)
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise SpecError("count", f"expected a whole number >= 2, got {count!r}")
    r = _vertex_root_magnitudes(target, T)
    lo, hi = (r.min() / 5, r.max() * 5) if r.size else (0.1, 10.0)
    if hi / lo < 100:
        mid = math.sqrt(lo * hi)
        lo, hi = mid / 10, mid * 10
    omega = np.geomspace(lo, hi, count)
    dense = np.geomspace(lo, hi, 4000)
    inside = _raw_value_sets(target, dense, T)[7]
    if inside.any():
        first = int(np.argmax(inside))
        last = first + (int(np.argmin(inside[first:])) - 1 if not inside[first:].all() else inside[first:].size - 1)
        band_lo, band_hi = dense[first], dense[last]
        picks = np.array([band_lo / 1.25, band_lo, math.sqrt(band_lo * band_hi), band_hi, band_hi * 1.25])
        far = np.min(np.abs(np.log(omega)[:, None] - np.log(picks)[None, :]), axis=1) > math.log(1.5)
        omega = np.unique(np.concatenate([omega[far], picks]))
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
    """
    target = _target(target)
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
    return ValueSets(omega, q_rect, q_vertices, pc_rect, pc_vertices, d, inside, q_scale, pc_scale, T, kind, n)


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
    """
    from matplotlib import cm
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon

    data = target if isinstance(target, ValueSets) else value_set_data(
        target, omegas, T=T, normalize=normalize, count=count
    )
    if which not in ("pc", "q"):
        raise SpecError("which", f"expected 'pc' or 'q', got {which!r}")
    if data.kind == "interval":
        which = "q"
    ax = _axes(ax)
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
    for i, w in enumerate(omega):
        colour = cmap(norm(w)) if w > 0 or not isinstance(norm, LogNorm) else cmap(0.0)
        corners = np.column_stack([rect[i].real, rect[i].imag])
        bad = fails[i]
        ax.add_patch(Polygon(corners, closed=True, facecolor=colour, alpha=0.12 if not bad else 0.35, edgecolor="none"))
        ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor=_FAIL_COLOUR if bad else colour,
                             lw=2.4 if bad else 1.2))  # fmt: skip
    handles = []
    for name, values in vertices.items():
        ax.scatter(values.real, values.imag, c=[cmap(norm(w)) if w > 0 else cmap(0.0) for w in omega],
                   marker=_VERTEX_MARKERS[name], s=22, edgecolors="black", linewidths=0.5, zorder=3)  # fmt: skip
        label = f"vertex {name}" + (f" = {_KHARITONOV_OF[name]}" if which == "q" and name in _KHARITONOV_OF else "")
        handles.append(
            Line2D([], [], ls="none", marker=_VERTEX_MARKERS[name], mfc="#bbbbbb", mec="black", label=label)
        )
    ax.plot([0], [0], marker="+", ms=14, mew=2.2, color="black", ls="none", zorder=4)
    handles.append(Line2D([], [], ls="none", marker="+", ms=11, mew=2.2, color="black", label="origin"))
    if which == "pc" and omega.size <= 3:  # few frequencies: show the shift D(jw) as well
        ax.plot(data.d.real, data.d.imag, ls="none", marker="x", ms=8, mew=1.8, color="#555555", zorder=4)
        handles.append(Line2D([], [], ls="none", marker="x", ms=8, mew=1.8, color="#555555",
                              label=r"shift $D(j\omega) = (P_m + P_k)(j\omega)$"))  # fmt: skip
    single = omega.size == 1
    label = f"value set at ω = {_fmt(omega[0])} rad/s" if single else "value set at one ω"
    handles.insert(0, Patch(facecolor=cmap(0.5), alpha=0.4, edgecolor=cmap(0.5), label=label))
    if fails.any():
        handles.insert(1, Patch(facecolor=_FAIL_COLOUR, alpha=0.35, edgecolor=_FAIL_COLOUR, label="value set holding 0"))
    if not single:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        ax.figure.colorbar(sm, ax=ax, label=r"frequency $\omega$ (rad/s)")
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
        what = rf"Value sets of $P_c(j\omega) = D(j\omega) + j\omega T\,Q(j\omega)$, T = {_fmt_time(data.T)}"
    elif data.kind == "ude":
        what = r"Kharitonov rectangles of $Q(j\omega) = (P_m + P_k + P - P_a)(j\omega)$"
    else:
        what = r"Kharitonov rectangles of the interval polynomial $p(j\omega)$"
    shown = f"ω = {_fmt(omega[0])} rad/s" if single else f"{omega.size} frequencies"
    if not decisive:
        verdict = f"{shown} (Q itself need not exclude 0)"
    elif fails.any():
        hits = omega[fails]
        where = f"ω = {_fmt(hits[0])}" if hits.size == 1 else f"ω in [{_fmt(hits.min())}, {_fmt(hits.max())}]"
        verdict = f"0 lies in the value set at {fails.sum()} of {shown}, {where} rad/s"
    else:
        verdict = f"0 excluded at {shown}" if single else f"0 excluded at all {shown} shown"
    ax.set_title(f"{what}\n{verdict}", fontsize=10)
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    return ax


# ----------------------------------------------------------------------------
# root clouds
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RootCloud:
    """Roots of randomly sampled members of the family, and of its vertex polynomials.

    Attributes
    ----------
    roots : ndarray of complex, shape (N, m)
        Roots of the sampled members (:func:`sample_roots`'s draws).
    stable : ndarray of bool, shape (N,)
        Exact Hurwitz verdict of each sampled member (not from its roots).
    vertex_roots : dict of str to ndarray of complex
        Roots of ``P11`` .. ``P22`` (or ``K1`` .. ``K4``).
    alpha : float or None
        Where the decay-rate line ``Re s = -alpha`` is drawn.
    alpha_source : str
        ``"exact"`` (the family's decay rate from :func:`decay_rate`, edge
        theorem: no member has a root right of the line), ``"given"``, or
        ``"sampled"`` (minus the largest real part among the sampled and
        vertex roots: what the samples show, not a bound).
    samples, seed : int
    kind : str
    """

    roots: np.ndarray
    stable: np.ndarray
    vertex_roots: dict
    alpha: float | None
    alpha_source: str
    samples: int
    seed: int
    kind: str

    def to_dict(self) -> dict:
        return _array_dict(self, self.__dataclass_fields__)


def root_cloud_data(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None) -> RootCloud:
    """Monte-Carlo roots of the family, with the vertex polynomials' roots.

    Parameters
    ----------
    target : UDEDesign or IntervalPolynomial
    samples : int
        Random members (the draws of :func:`sample_members` for this seed).
    seed : int
    alpha : float or "exact" or "sampled", optional
        Decay rate to draw as the line ``Re s = -alpha``.  Default: for a UDE
        design the exact decay rate of the whole family (:func:`decay_rate`),
        for an interval polynomial the sampled one, ``-max Re`` over all roots
        computed.
    T : float, optional
        Filter time constant for a design; default ``design.T``.

    Returns
    -------
    RootCloud
    """
    target = _target(target)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise SpecError("samples", f"expected a whole number >= 0, got {samples!r}")
    if isinstance(target, UDEDesign):
        if T is not None:
            target = target.with_T(real_number("T", T))
        target._require_T(None)
        vertices = target.vertex_polynomials()
        kind = "ude"
    else:
        vertices = target.kharitonov()
        kind = "interval"
    members = sample_members(target, samples, seed)
    polys = target.pc_batch(members) if kind == "ude" else members
    m = len(next(iter(vertices.values()))) - 1
    roots = companion_roots(polys) if samples else np.empty((0, m), dtype=complex)
    stable = is_hurwitz_batch(polys) if samples else np.empty(0, dtype=bool)
    vertex_roots = dict(zip(vertices, companion_roots(np.array(list(vertices.values()), dtype=float))))
    if alpha is None:
        alpha = "exact" if kind == "ude" else "sampled"
    if alpha == "exact":
        if kind != "ude":
            raise SpecError("alpha", "the exact decay rate is computed for UDE designs; use 'sampled' or a number")
        from ..analysis._margins import decay_rate

        alpha, source = float(decay_rate(target)), "exact"
    elif alpha == "sampled":
        everything = np.concatenate([roots.ravel(), *vertex_roots.values()])
        alpha, source = float(-everything.real.max()), "sampled"
    else:
        alpha, source = real_number("alpha", alpha), "given"
    return RootCloud(roots, stable, vertex_roots, alpha, source, samples, seed, kind)


def plot_root_cloud(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None, xscale="auto", ax=None):
    """Draw a Monte-Carlo root cloud with the vertex roots, the imaginary axis and the decay-rate line.

    Takes the arguments of :func:`root_cloud_data`, or its result as the first
    argument.  Roots of unstable members are red.

    Parameters
    ----------
    xscale : {"auto", "linear", "symlog"}
        ``"auto"`` uses a symmetric-log real axis (linear near the imaginary
        axis) when the real parts spread over more than a factor of 30, as
        they do with a fast filter pole near ``-1/T``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from matplotlib.lines import Line2D

    data = target if isinstance(target, RootCloud) else root_cloud_data(target, samples, seed, alpha=alpha, T=T)
    ax = _axes(ax)
    handles = []
    if data.samples:
        good = data.roots[data.stable].ravel()
        bad = data.roots[~data.stable].ravel()
        ax.scatter(good.real, good.imag, s=4, color=_ROBUST_COLOUR, alpha=0.35, lw=0, rasterized=True)
        handles.append(Line2D([], [], ls="none", marker=".", color=_ROBUST_COLOUR,
                              label=f"roots of {int(data.stable.sum())} stable sampled members"))  # fmt: skip
        if bad.size:
            ax.scatter(bad.real, bad.imag, s=6, color=_FAIL_COLOUR, alpha=0.6, lw=0, rasterized=True)
            handles.append(Line2D([], [], ls="none", marker=".", color=_FAIL_COLOUR,
                                  label=f"roots of {int((~data.stable).sum())} unstable sampled members"))  # fmt: skip
    for name, r in data.vertex_roots.items():
        ax.plot(r.real, r.imag, ls="none", marker=_VERTEX_MARKERS[name], ms=7, mfc="none", mec="black", mew=1.2)
        handles.append(Line2D([], [], ls="none", marker=_VERTEX_MARKERS[name], mfc="none", mec="black",
                              label=f"roots of vertex {name}"))  # fmt: skip
    ax.axvline(0, color="black", lw=1.2)
    handles.append(Line2D([], [], color="black", lw=1.2, label="imaginary axis"))
    if data.alpha is not None:
        ax.axvline(-data.alpha, color="#8e44ad", lw=1.2, ls="--")
        what = {"sampled": "sampled decay rate", "given": "decay rate", "exact": "decay rate of the family"}[
            data.alpha_source
        ]
        sign = " (< 0: unstable)" if data.alpha < 0 else ""
        handles.append(Line2D([], [], color="#8e44ad", lw=1.2, ls="--",
                              label=rf"Re $s = -\alpha$, {what} $\alpha$ = {_fmt(data.alpha)} 1/s{sign}"))  # fmt: skip
    if xscale not in ("auto", "linear", "symlog"):
        raise SpecError("xscale", f"expected 'auto', 'linear' or 'symlog', got {xscale!r}")
    re = np.abs(np.concatenate([data.roots.ravel(), *data.vertex_roots.values()]).real)
    re = re[re > 0]
    threshold = None
    if re.size and xscale != "linear":
        threshold = 10.0 ** math.ceil(math.log10(2 * float(np.median(re))))
        if xscale == "auto" and re.max() <= 30 * np.median(re):
            threshold = None
    if threshold is not None:
        ax.set_xscale("symlog", linthresh=threshold, linscale=1.5)
    ax.margins(x=0.06, y=0.08)
    scale_note = f", symmetric-log beyond |Re s| = {_fmt(threshold)}" if threshold is not None else ""
    ax.set_xlabel(rf"Re $s$ (1/s{scale_note})")
    ax.set_ylabel(r"Im $s$ (rad/s)")
    unstable = int((~data.stable).sum())
    what = r"$P_c$ (the closed loop)" if data.kind == "ude" else "the interval polynomial"
    vertices = "vertex" if data.kind == "ude" else "Kharitonov"
    ax.set_title(
        f"Roots of {data.samples} random members (seed {data.seed}) and the 4 {vertices} polynomials\n"
        f"of {what}: {unstable} of {data.samples} sampled members unstable",
        fontsize=10,
    )
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    return ax


# ----------------------------------------------------------------------------
# the CLI's figure
# ----------------------------------------------------------------------------


def check_figure(target, samples: int = 1000, seed: int = 0, omegas=None):
    """The figure of a check: value sets (left) and root cloud (right).

    Built on a bare :class:`matplotlib.figure.Figure` (no pyplot, no GUI
    backend), so it can be saved from any process.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from ..analysis._robust import check_design, check_interval_polynomial

    target = _target(target)
    with warnings.catch_warnings():  # the verdict only titles the figure; callers report warnings themselves
        warnings.simplefilter("ignore", KharitonovWarning)
        verdict = check_design(target) if isinstance(target, UDEDesign) else check_interval_polynomial(target)
    fig = Figure(figsize=(13, 5.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_value_sets(target, omegas, ax=left)
    plot_root_cloud(target, samples, seed, ax=right)
    failing = [v.name for v in verdict.vertices if not v.hurwitz]
    kind = "vertex" if isinstance(target, UDEDesign) else "Kharitonov"
    fig.suptitle(
        f"ROBUSTLY STABLE: all four {kind} polynomials are Hurwitz"
        if verdict.robustly_stable
        else f"NOT ROBUSTLY STABLE: {kind} polynomial {', '.join(failing)} not Hurwitz",
        fontsize=12,
        color="#1e8449" if verdict.robustly_stable else _FAIL_COLOUR,
    )
    return fig


def check_plot_path(path, force: bool = False) -> str:
    """Validate a figure file name before any work is done; return its image type.

    Raises
    ------
    SpecError
        ``path`` is a directory, exists and ``force`` is false, its folder does
        not exist, or its extension is not an image type matplotlib writes.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise SpecError("path", f"{path} is a directory, expected an image file name")
    if os.path.lexists(path) and not force:
        raise SpecError("path", f"{path} already exists; pass force=True to overwrite it")
    if not os.path.isdir(folder):
        raise SpecError("path", f"folder {folder} does not exist")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    supported = FigureCanvasBase.get_supported_filetypes()
    if ext not in supported:
        raise SpecError(
            "path", f"unknown image type {ext or '(none)'!r} of {path}; expected one of {', '.join(sorted(supported))}"
        )
    return ext


def save_figure(fig, path, force: bool = False, dpi: int = 110) -> None:
    """Save ``fig`` as ``path`` atomically (rendered in memory, then
    :func:`kharitonov_ude._io.atomic_write_bytes`: a temporary file in the same
    folder, renamed into place).

    A reader never sees a half-written file, and a failed save leaves an
    existing file untouched.

    Raises
    ------
    SpecError
        As :func:`check_plot_path`.
    OutputError
        The file system refused the write.
    """
    import io

    from .._io import atomic_write_bytes

    ext = check_plot_path(path, force)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=ext, dpi=dpi)
    atomic_write_bytes(path, buffer.getvalue(), force=force)
