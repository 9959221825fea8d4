"""The stability region in a plane of two design parameters (robust beside nominal).

Every picture is a *data* function (numpy only, a frozen result with ``to_dict()``) and a
*drawing* function taking that result or the data function's arguments and ``ax=None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import real_number
from ..families._model import UDEDesign
from ..stability._routh import hurwitz_exact, hurwitz_float_verdicts
from ..stability._segments import bialas_float, segment_is_stable_exact
from ._common import (
    GridPlan,
    NOMINAL_COLOUR,
    ROBUST_COLOUR,
    UNSTABLE_COLOUR,
    array_dict,
    axes_or_current,
    design_parameter,
    exact_grid_members,
    fmt,
    fmt_time,
    grid_plan,
    grid_polynomials,
    grid_values,
    legend_below,
    level_lines,
    nominal_f,
    parameter_label,
    spectral_abscissa,
    strips,
    ude_only,
)

#: How the refusal of a model without k and T names this picture.
PICTURE = "A stability-region map"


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
        The exact test set of the design at each point (:meth:`UDEDesign.family`,
        what :func:`check_design` decides): for the paper's filter and a known
        gain the four polynomials ``Pm + Pk + T s P_pq`` Hurwitz; segments for
        other filters or an uncertain gain.
    nominal : ndarray of bool, shape (ny, nx)
        Exact Hurwitz test of the nominal plant's ``Pc`` only (gain ``b0``).
    margin, nominal_margin : ndarray, shape (ny, nx)
        Signed margins: minus the largest real part of the roots of the test
        set's polynomials (points, segment ends and three points inside each
        segment; of the nominal ``Pc``), with the sign of the exact verdict:
        positive exactly where the point is stable.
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
    method : str
        What the test set holds: ``"vertices"`` or ``"segments"``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> region = ku.stability_region_data(ku.example("first-order"), "k1", "T", [0.0, 0.5, 2.0], [0.5, 1.5, 3.0])
    >>> region.robust.astype(int)             # rows: T; robust iff T < 1 / (1 - k1) or k1 >= 1
    array([[1, 1, 1],
           [0, 1, 1],
           [0, 0, 1]])
    >>> region.point, region.nominal_f        # the design (k1, T) and the box centre
    ((0.0, 0.01), (-1.25,))
    >>> sorted(region.to_dict())[:4]
    ['T', 'boundary', 'k', 'margin']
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
    method: str = "vertices"

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def stability_region_data(
    design: UDEDesign, x: str = "k1", y: str = "k2", x_values=None, y_values=None, *, T=None, nominal=None,
    dask=None,
) -> StabilityRegion:
    """Robust and nominal stability on a grid of two design parameters.

    Each grid point is decided exactly by the design's own test set (that of
    :func:`check_design`: any filter, a known or uncertain gain ``b``): the
    members' polynomials of all points are built at once from the model's
    ``Pc`` in ``s`` and ``T`` and decided by one batched float Routh call (and
    one batched Bialas call for segments); a point whose float answer is in
    doubt is decided exactly.  The boundary is traced as the zero level set
    of a signed margin (minus the largest real part of the members' roots).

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

    Examples
    --------
    The servo with a spring that may push, at ``T = 0.1 s``: robustly stable
    once ``k2 >= 10`` on this grid, while every grid point stabilises the
    nominal plant (the box centre).

    >>> import numpy as np
    >>> import kharitonov_ude as ku
    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),   # examples/soft-servo.toml
    ...                     ku.ReferenceModel([25, 10], bm=25), k=[0, 0], T=0.1)
    >>> region = ku.stability_region_data(soft, "k1", "k2", np.linspace(-20, 20, 5), np.linspace(-20, 20, 5))
    >>> region.robust.astype(int)             # rows: k2 = -20 .. 20, columns: k1 = -20 .. 20
    array([[0, 0, 0, 0, 0],
           [0, 0, 0, 0, 0],
           [0, 0, 0, 0, 0],
           [1, 1, 1, 1, 1],
           [1, 1, 1, 1, 1]])
    >>> bool(region.nominal.all()), region.T
    (True, 0.1)
    """
    design = ude_only("design", design, PICTURE)
    n = design.n
    x = design_parameter("x", x, n)
    y = design_parameter("y", y, n)
    if x == y:
        raise SpecError("y", f"the two axes must be different parameters, got {x!r} twice")
    if x_values is None or y_values is None:
        raise SpecError("x_values" if x_values is None else "y_values", "grid values are required")
    xs = grid_values("x_values", x_values, positive=x == "T")
    ys = grid_values("y_values", y_values, positive=y == "T")
    if "T" in (x, y):
        T_fixed = None
    else:
        T_fixed = design.require_T(None if T is None else real_number("T", T))
        if T_fixed <= 0:
            raise SpecError("T", f"the filter time constant must be > 0, got {T_fixed!r}")
    f_nom = nominal_f(design, nominal)

    X, Y = np.meshgrid(xs, ys)  # (ny, nx)
    N = X.size
    K = np.broadcast_to(np.asarray(design.k, dtype=float), (N, n)).copy()
    Tgrid = np.full(N, np.nan if T_fixed is None else T_fixed)
    for name, grid in ((x, X), (y, Y)):
        if name == "T":
            Tgrid = grid.ravel().copy()
        else:
            K[:, int(name[1:]) - 1] = grid.ravel()

    plan = grid_plan(design, tuple(f_nom), float(Tgrid[0]) if design.T is None else design.T)
    if dask is None:
        robust, nominal_ok, margin, nominal_margin = _region_points(K, Tgrid, plan)
    else:
        from .._parallel import map_chunks

        bounds = strips(N, X.shape[1])
        parts = map_chunks(_region_points, [(K[a:b], Tgrid[a:b], plan) for a, b in bounds], dask=dask)
        robust, nominal_ok, margin, nominal_margin = (np.concatenate(col) for col in zip(*parts))
    shape = X.shape
    robust, nominal_ok = robust.reshape(shape), nominal_ok.reshape(shape)
    margin, nominal_margin = margin.reshape(shape), nominal_margin.reshape(shape)

    values = {f"k{i + 1}": kv for i, kv in enumerate(design.k)}
    values["T"] = design.T if T_fixed is None else T_fixed
    point = None
    if values[x] is not None and values[y] is not None:
        point = (float(values[x]), float(values[y]))
    return StabilityRegion(
        x, y, xs, ys, robust, nominal_ok, margin, nominal_margin,
        level_lines(xs, ys, margin), level_lines(xs, ys, nominal_margin),
        T_fixed, tuple(design.k), f_nom, point, n, plan.method,
    )  # fmt: skip


def _region_points(K: np.ndarray, Tgrid: np.ndarray, plan: GridPlan):
    """Robust and nominal verdicts and signed margins (each (N,)) at N grid points.

    Every member's ``Pc`` is built for all points at once (:func:`grid_polynomials`) and decided by
    one batched float Routh call, the test set's segments by one batched float Bialas call; a point
    whose float answer is in doubt is decided exactly, on the same rationals as the members of
    ``design.with_k(k).family(T)`` that :func:`check_design` tests."""
    N = K.shape[0]
    polys, clean = grid_polynomials(plan, K, Tgrid)
    V, m1 = polys.shape[1:]
    rows = polys.reshape(-1, m1)
    finite = np.all(np.isfinite(rows), axis=1)
    with np.errstate(all="ignore"):
        verdict, confident = hurwitz_float_verdicts(np.where(finite[:, None], rows, 1.0))
    verdict = verdict.reshape(N, V)
    confident = confident.reshape(N, V) & clean & finite.reshape(N, V)
    tested = plan.tested
    sure_fail = (confident & ~verdict)[:, tested].any(axis=1)
    doubt = ~sure_fail & ~confident[:, tested].all(axis=1)
    robust = ~sure_fail & verdict[:, tested].all(axis=1)
    seg_polys = np.zeros((N, 0, m1))
    if len(plan.segments):
        P0, P1 = polys[:, plan.segments[:, 0]], polys[:, plan.segments[:, 1]]  # (N, S, m + 1)
        pending = np.flatnonzero(robust & ~doubt)  # every end Hurwitz: the segments decide
        if pending.size:
            S = plan.segments.shape[0]
            a, b = P0[pending].reshape(-1, m1), P1[pending].reshape(-1, m1)
            sign = np.sign(a[:, -1:])
            same = (a[:, -1] != 0) & (np.sign(b[:, -1:]) == sign)[:, 0]
            ok = np.zeros(a.shape[0], dtype=bool)
            sure = np.zeros(a.shape[0], dtype=bool)
            if m1 >= 3:  # degree >= 2 (lower degrees are left to the exact test)
                with np.errstate(all="ignore"):
                    ok, sure = bialas_float(np.where(same[:, None], a * sign, 1.0), np.where(same[:, None], b * sign, 1.0))
                sure = sure & same
            ok, sure = ok.reshape(-1, S), sure.reshape(-1, S)
            seg_fail = (sure & ~ok).any(axis=1)
            robust[pending] = ~seg_fail & ok.all(axis=1)
            doubt[pending] = ~seg_fail & ~sure.all(axis=1)
        lam = np.array([0.25, 0.5, 0.75])[None, None, :, None]  # members inside, for the margin only
        seg_polys = (P0[:, :, None] + lam * (P1 - P0)[:, :, None]).reshape(N, -1, m1)
    nominal_ok = verdict[:, plan.nominal].copy()
    nominal_doubt = ~confident[:, plan.nominal]
    for g in np.flatnonzero(doubt | nominal_doubt):
        exact = exact_grid_members(plan, K[g], Tgrid[g])
        if doubt[g]:
            robust[g] = _exact_robust(plan, exact)
        if nominal_doubt[g]:
            nominal_ok[g] = hurwitz_exact(exact[plan.nominal])
    abscissa = spectral_abscissa(rows).reshape(N, V)
    worst = abscissa[:, tested].max(axis=1)
    if seg_polys.shape[1]:
        worst = np.maximum(worst, spectral_abscissa(seg_polys.reshape(-1, m1)).reshape(N, -1).max(axis=1))
    return robust, nominal_ok, _agreeing(-worst, robust), _agreeing(-abscissa[:, plan.nominal], nominal_ok)


def _exact_robust(plan: GridPlan, exact: list) -> bool:
    """The exact verdict of the test set on a grid point's exact members (as :func:`check_family`)."""
    ok = {int(v): hurwitz_exact(exact[v]) for v in plan.tested}
    if not all(ok.values()):
        return False
    return all(segment_is_stable_exact(exact[a], exact[b]) for a, b in plan.segments)


def _agreeing(margin: np.ndarray, stable: np.ndarray) -> np.ndarray:
    """The margin with the sign of the exact verdict (positive exactly where stable), so its zero level
    set runs between opposite verdicts even where sampling missed the worst member or rounding the axis."""
    size = np.maximum(np.abs(margin), math.ulp(0.0))
    return np.where(np.isnan(margin), margin, np.where(stable, size, -size))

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

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> ax = Figure().subplots()              # or plt.gca(); the function never calls show()
    >>> ax = ku.plot_stability_region(ku.example("first-order"), "k1", "T",
    ...                               np.linspace(-1, 2, 31), np.geomspace(1e-2, 10, 31), ax=ax)
    >>> ax.get_yscale()                       # T spans a factor of 1000
    'log'
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    region = design if isinstance(design, StabilityRegion) else stability_region_data(
        design, x, y, x_values, y_values, T=T, nominal=nominal
    )
    ax = axes_or_current(ax)
    category = np.where(region.robust, 2, np.where(region.nominal, 1, 0))
    cmap = ListedColormap([UNSTABLE_COLOUR, NOMINAL_COLOUR, ROBUST_COLOUR])
    ax.pcolormesh(region.x, region.y, category, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest", rasterized=True)
    for line in region.nominal_boundary:
        ax.plot(line[:, 0], line[:, 1], color="#b9770e", lw=1.5, ls="--")
    for line in region.boundary:
        ax.plot(line[:, 0], line[:, 1], color="#1b2a49", lw=1.8)
    handles = [
        Patch(color=ROBUST_COLOUR, label="robustly stable (4 vertex polynomials Hurwitz)" if region.method == "vertices"
              else "robustly stable (exact test set: segments)"),
        Patch(color=NOMINAL_COLOUR, label="stable for the nominal plant only"),
        Patch(facecolor=UNSTABLE_COLOUR, edgecolor="#999999", label="unstable for the nominal plant"),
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
    fixed = f"T = {fmt_time(region.T)}" if region.T is not None else "T on the axis"
    others = [f"k{i + 1} = {fmt(v)}" for i, v in enumerate(region.k) if f"k{i + 1}" not in (region.x_name, region.y_name)]
    ax.set_title(
        f"Robust vs nominal stability in ({region.x_name}, {region.y_name}), {', '.join([fixed, *others])}\n"
        f"exact {'vertex' if region.method == 'vertices' else 'segment'} test at {region.robust.size} grid points; "
        f"nominal f = "
        f"[{', '.join(fmt(v) for v in region.nominal_f)}]",
        fontsize=10,
    )
    legend_below(ax, handles, ncol=2)
    return ax
