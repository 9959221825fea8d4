"""Value sets of a family at a frequency sweep: its values at ``jw`` (continuous time) or ``e^{jw}``
(discrete time), convex polygons whose zero exclusion decides robust stability.

For every family kind the value set at one frequency is the convex hull of the images of the
box corners (:mod:`._geometry`): the Kharitonov rectangle of an interval polynomial, the rotated
rectangle of the UDE loop (``Q``'s rectangle turned by ``jwT``, scaled and shifted for the paper's
filter), the sum of two rotated rectangles for a fixed controller around an interval plant, a
zonotope for an affine polytope, and, for a UDE loop with an uncertain gain, the hull of the
rectangles at the two extreme gains.  A family of fixed degree with one stable member is robustly
stable iff 0 lies in none of them for ``w >= 0`` (``0 <= w <= pi`` on the unit circle).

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
from ..families._family import PolynomialFamily
from ..families._interval import IntervalPolynomial
from ..families._kinds import counted, is_kind
from ._common import (
    FAIL_COLOUR,
    VERTEX_MARKERS,
    array_dict,
    axes_or_current,
    describe_kind,
    fmt,
    fmt_time,
    legend_below,
    picture_family,
)
from ._geometry import boundary_points, origin_in_value_sets, polyval, value_polygons

#: Order of the vertices around the value-set rectangle for w > 0:
#: (min Re, min Im) -> (max Re, min Im) -> (max Re, max Im) -> (min Re, max Im).
RECTANGLE_ORDER = ("P11", "P21", "P22", "P12")
_KHARITONOV_OF = {"P11": "K1", "P12": "K3", "P21": "K4", "P22": "K2"}

#: Test segments drawn in a value-set picture at most (a polytope can have thousands of edges).
MAX_DRAWN_SEGMENTS = 64


@dataclass(frozen=True, eq=False)
class ValueSets:
    """Value sets of the family at a frequency sweep.

    For a UDE design with the paper's filter, ``Q = Pm + Pk + P - Pa``
    ranges over the axis-parallel rectangle spanned by its four Kharitonov
    polynomials at each ``jw``, and ``Pc(jw) = D(jw) + jwT Q(jw)``
    (``D = Pm + Pk``) over that rectangle rotated by 90 degrees, scaled by
    ``wT`` and shifted by ``D(jw)``.  For every family (of fixed degree,
    with one stable member) robust stability holds iff 0 lies in none of the
    decisive value sets (``polygon``) for ``w >= 0`` (zero exclusion); in
    discrete time the values are taken on the unit circle ``z = e^{jw}``,
    ``0 <= w <= pi``.

    Attributes
    ----------
    omega : ndarray, shape (W,)
        Frequencies, non-negative: rad/s, or rad/sample on the unit circle.
    polygon : ndarray of complex, shape (W, V)
        The decisive value sets (``Pc`` for a design, the family's own
        polynomial otherwise), corners counter-clockwise: the convex hull of
        the images of the box corners.
    points, segments : dict of str to ndarray of complex
        Values of the test set's points, shape (W,), and of both ends of its
        segments, shape (W, 2) (same scale as ``polygon``).
    scale : ndarray, shape (W,)
        Positive factors ``polygon`` was divided by (``|value of the box
        centre|`` when normalised, else 1).
    q_rectangle, pc_rectangle : ndarray of complex, shape (W, 4) or None
        For a UDE design: the rectangles' corners in cyclic order
        (``RECTANGLE_ORDER`` for w > 0) of ``Q`` and, with a known gain, of
        ``Pc``; ``q_rectangle`` is the Kharitonov rectangle of an interval
        polynomial; None for other kinds.
    q_vertices, pc_vertices : dict of str to ndarray of complex, shape (W,), or None
        Values of the four vertex polynomials (``P11`` .. ``P22`` for a
        design, ``K1`` .. ``K4`` for an interval polynomial).
    d : ndarray of complex or None
        ``D(jw) = (Pm + Pk)(jw)`` for the paper's filter and gain.
    contains_origin : ndarray of bool, shape (W,)
        0 lies in the (closed) decisive value set.
    q_scale, pc_scale : ndarray, shape (W,), or None
        The scales of the ``Q`` and ``Pc`` rectangles.
    T : float or None
    kind : str
        ``"ude"``, ``"interval"``, ``"interval_plant"`` or ``"affine_polynomial"``.
    n : int
        Degree of ``Q`` (the plant order for a design), else of the family's polynomial.
    origin_band : tuple of float or None
        The first band of a dense sweep where 0 is in the decisive value sets.
    domain : str
        ``"continuous"`` (values at ``jw``) or ``"discrete"`` (at ``e^{jw}``).
    gain : tuple of float or None
        The interval of an uncertain UDE input gain ``b``.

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
    q_rectangle: np.ndarray | None
    q_vertices: dict | None
    pc_rectangle: np.ndarray | None
    pc_vertices: dict | None
    d: np.ndarray | None
    contains_origin: np.ndarray
    q_scale: np.ndarray | None
    pc_scale: np.ndarray | None
    T: float | None
    kind: str
    n: int
    origin_band: tuple[float, float] | None = None
    polygon: np.ndarray | None = None
    points: dict | None = None
    segments: dict | None = None
    scale: np.ndarray | None = None
    domain: str = "continuous"
    gain: tuple[float, float] | None = None

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def _polyval_jw(coeffs, omega: np.ndarray) -> np.ndarray:
    return np.polynomial.polynomial.polyval(1j * omega, np.asarray(coeffs, dtype=float))


def _paper_case(model) -> bool:
    """A UDE design with the paper's filter ``1/(Ts + 1)`` and ``b = b0`` known: ``Pc = D + jwT Q``."""
    return (is_kind(model, "ude") and model.default_filter and not model.plant.b_uncertain
            and model.gain_ratio() == 1)


@dataclass(frozen=True)
class _Raw:
    """Unscaled value sets at a sweep (see :class:`ValueSets`)."""

    polygon: np.ndarray
    points: dict
    segments: dict
    centre: np.ndarray
    inside: np.ndarray
    q_rect: np.ndarray | None = None
    q_vertices: dict | None = None
    q_centre: np.ndarray | None = None
    pc_rect: np.ndarray | None = None
    pc_vertices: dict | None = None
    d: np.ndarray | None = None


def _q_rectangles(q_family: IntervalPolynomial, omega: np.ndarray, names):
    """Kharitonov rectangles of an interval polynomial at ``jw``: corners, vertex values, centre value."""
    kh = q_family.kharitonov()
    q_vertices = {name: _polyval_jw(kh[_KHARITONOV_OF.get(name, name)], omega) for name in names}
    values = np.stack(list(q_vertices.values()), axis=1)  # (W, 4)
    re_lo, re_hi = values.real.min(axis=1), values.real.max(axis=1)
    im_lo, im_hi = values.imag.min(axis=1), values.imag.max(axis=1)
    q_rect = np.stack([re_lo + 1j * im_lo, re_hi + 1j * im_lo, re_hi + 1j * im_hi, re_lo + 1j * im_hi], axis=1)
    return q_rect, q_vertices, _polyval_jw(q_family.center, omega)


def _test_images(family: PolynomialFamily, z: np.ndarray) -> tuple[dict, dict]:
    points = {t.name: polyval(t.start, z) for t in family.tests if not t.is_segment}
    segments = {t.name: np.stack([polyval(t.start, z), polyval(t.end, z)], axis=1)
                for t in family.tests if t.is_segment}
    return points, segments


def _raw_value_sets(model, family: PolynomialFamily, omega: np.ndarray, polygons: bool = True) -> _Raw:
    """Unscaled value sets at ``omega``; ``polygons=False``: only ``inside`` (for the dense sweep)."""
    z = boundary_points(omega, family.domain)
    if is_kind(model, "ude"):
        q_rect, q_vertices, q_centre = _q_rectangles(model.q_family(), omega, RECTANGLE_ORDER)
        centre = polyval(family.polynomial(family.centre()), z)
        if _paper_case(model):
            d = _polyval_jw(model.pm_plus_pk, omega)
            rot = 1j * omega * model.T
            pc_rect = d[:, None] + rot[:, None] * q_rect
            pc_vertices = {name: d + rot * v for name, v in q_vertices.items()}
            # 0 in D + jwT R  <=>  -D / (jwT) in R (a similarity for w > 0); at w = 0 the set is the point D(0).
            with np.errstate(divide="ignore", invalid="ignore"):
                zq = np.where(omega > 0, -d / np.where(omega > 0, rot, 1.0), np.nan)
            re_lo, re_hi = q_rect[:, 0].real, q_rect[:, 2].real
            im_lo, im_hi = q_rect[:, 0].imag, q_rect[:, 2].imag
            inside = np.where(omega > 0, (re_lo <= zq.real) & (zq.real <= re_hi) & (im_lo <= zq.imag)
                              & (zq.imag <= im_hi), d == 0)  # fmt: skip
            return _Raw(pc_rect, dict(pc_vertices), {}, d + rot * q_centre, inside, q_rect, q_vertices, q_centre,
                        pc_rect, pc_vertices, d)
        inside = origin_in_value_sets(family, z)
        if model.plant.b_uncertain:  # no rectangle: the hull of the rectangles at both extreme gains
            points, segments = _test_images(family, z)
            polygon = value_polygons(family, z) if polygons else None
            return _Raw(polygon, points, segments, centre, inside, q_rect, q_vertices, q_centre)
        # a known gain, any filter: Pc(jw) = S(jw) + r (Df - Nf)(jw) P(jw), a similar image of the rectangle
        vertex = model.vertex_polynomials()
        pc_vertices = {name: polyval(vertex[name], z) for name in RECTANGLE_ORDER}
        pc_rect = np.stack(list(pc_vertices.values()), axis=1)
        # the Kharitonov segments (a filter whose multiplier is not special) are the rectangle's edges
        return _Raw(pc_rect, dict(pc_vertices), {}, centre, inside, q_rect, q_vertices, q_centre, pc_rect,
                    pc_vertices)
    if is_kind(model, "interval") and family.domain == "continuous":
        q_rect, q_vertices, q_centre = _q_rectangles(model, omega, ("K1", "K4", "K2", "K3"))
        re_lo, re_hi = q_rect[:, 0].real, q_rect[:, 2].real
        im_lo, im_hi = q_rect[:, 0].imag, q_rect[:, 2].imag
        inside = (re_lo <= 0) & (0 <= re_hi) & (im_lo <= 0) & (0 <= im_hi)
        return _Raw(q_rect, dict(q_vertices), {}, q_centre, inside, q_rect, q_vertices, q_centre)
    points, segments = _test_images(family, z)
    polygon = value_polygons(family, z) if polygons else None
    centre = polyval(family.polynomial(family.centre()), z)
    return _Raw(polygon, points, segments, centre, origin_in_value_sets(family, z))


def _test_root_magnitudes(family: PolynomialFamily) -> np.ndarray:
    polys = {tuple(float(c) for c in p) for t in family.tests for p in (t.start, t.end) if p is not None}
    polys = [p for p in polys if p[-1] != 0]
    if not polys:
        return np.empty(0)
    r = np.abs(companion_roots(np.array(sorted(polys), dtype=float)).ravel())
    return r[r > 1e-12 * max(1.0, r.max(initial=0.0))]


#: Frequencies of the dense sweep that looks for the band where 0 enters the value sets.
DENSE_SWEEP = 4000


def _sweep_range(family: PolynomialFamily) -> tuple[float, float]:
    """Two decades or more around the test polynomials' root magnitudes (rad/s); ``[0, pi]`` on the unit circle."""
    if family.domain == "discrete":
        return 0.0, math.pi
    r = _test_root_magnitudes(family)
    lo, hi = (r.min() / 5, r.max() * 5) if r.size else (0.1, 10.0)
    if hi / lo < 100:
        mid = math.sqrt(lo * hi)
        lo, hi = mid / 10, mid * 10
    return float(lo), float(hi)


def _grid(family: PolynomialFamily, count: int) -> np.ndarray:
    lo, hi = _sweep_range(family)
    return np.linspace(lo, hi, count) if family.domain == "discrete" else np.geomspace(lo, hi, count)


def _origin_band(model, family: PolynomialFamily) -> tuple[float, float] | None:
    """The first band of a dense sweep where 0 is in the decisive value set, or None."""
    dense = _grid(family, DENSE_SWEEP)
    inside = _raw_value_sets(model, family, dense, polygons=False).inside
    if not inside.any():
        return None
    first = int(np.argmax(inside))
    last = first + (int(np.argmin(inside[first:])) - 1 if not inside[first:].all() else inside[first:].size - 1)
    return float(dense[first]), float(dense[last])


#: Most frequencies of one sweep.
MAX_SWEEP_FREQUENCIES = 10_000


def frequency_sweep(target, count: int = 12, T=None) -> np.ndarray:
    """``count`` frequencies covering the test polynomials' root magnitudes (log-spaced, rad/s).

    In discrete time ``count`` evenly spaced frequencies in ``[0, pi]`` (rad/sample: the upper half
    of the unit circle).  When a dense sweep finds frequencies where 0 lies in the value set, the
    grid points near the first such band are replaced by its middle, so a picture of a failing
    family shows the origin inside one value set and clearly outside its neighbours.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.frequency_sweep(ku.example("servo"), 4).round(3)   # the vertex roots span 2.6 .. 200 rad/s
    array([5.250000e-01, 6.777000e+00, 8.753800e+01, 1.130716e+03])
    >>> schur = ku.IntervalPolynomial([0.1, 0.2, 1], [0.2, 0.3, 1], domain="discrete")
    >>> ku.frequency_sweep(schur, 3).round(4)                 # on the unit circle
    array([0.    , 1.5708, 3.1416])
    """
    model, family = picture_family(target, T)
    if family.is_mapping:
        raise SpecError("target", f"frequency sweeps of value sets are for families affine in their parameters; got "
                        f"{describe_kind(family)}")
    if isinstance(count, bool) or not isinstance(count, int) or count < 2:
        raise SpecError("count", f"expected a whole number >= 2, got {count!r}")
    if count > MAX_SWEEP_FREQUENCIES:  # 10**400 overflowed numpy; a million value sets are no picture either
        raise SpecError("count", f"{count if count < 10**15 else 'a number'} frequencies is above the limit "
                        f"{MAX_SWEEP_FREQUENCIES}")
    omega = _grid(family, count)
    band = _origin_band(model, family)
    if band is not None:
        band_lo, band_hi = band
        if family.domain == "discrete":
            gap = (omega[1] - omega[0]) / 3
            far = (omega < band_lo - gap) | (omega > band_hi + gap)
        else:
            far = (omega < band_lo / 1.5) | (omega > band_hi * 1.5)
        omega = np.unique(np.concatenate([omega[far], [(band_lo + band_hi) / 2 if family.domain == "discrete"
                                                       else math.sqrt(band_lo * band_hi)]]))
    return omega


def value_set_data(target, omegas=None, *, T=None, normalize: bool = True, count: int = 12) -> ValueSets:
    """Value sets of the family at a frequency sweep (rectangles, zonotopes, hulls).

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, IntervalPlantLoop, AffinePolynomial or PolynomialFamily
        For a UDE design both ``Q``'s Kharitonov rectangles and the decisive
        value sets of ``Pc`` are computed; for the other kinds the value sets
        of the family's own polynomial.
    omegas : sequence of float, optional
        Frequencies ``w >= 0`` in rad/s (rad/sample for a discrete-time
        family, values at ``e^{jw}``); default :func:`frequency_sweep`
        (``count`` values).
    T : float, optional
        Filter time constant of a design; default ``design.T``.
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

    A PI controller around an interval plant: at each frequency the closed
    loop's values fill the sum of two rotated rectangles (8 corners), and 0
    stays outside (``Np = [1, 2]`` has two Kharitonov polynomials: 8 vertex plants).

    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> v = ku.value_set_data(loop, [0.5, 1.0, 2.0])
    >>> v.polygon.shape, bool(v.contains_origin.any()), len(v.points)
    ((3, 8), False, 8)
    """
    model, family = picture_family(target, T)
    if family.is_mapping:
        raise SpecError("target", f"exact value sets are drawn for families affine in their parameters; {describe_kind(family)} "
                        "is decided by the mapping theorem (its check figure samples the values)")
    if not isinstance(normalize, (bool, np.bool_)):
        raise SpecError("normalize", f"expected True or False, got {normalize!r}")
    if omegas is None:
        omega = frequency_sweep(model, count)
    else:
        omega = np.asarray(real_vector("omegas", omegas), dtype=float)
        if omega.size == 0:
            raise SpecError("omegas", "expected at least one frequency")
        if np.any(omega < 0):
            raise SpecError("omegas", f"frequencies must be >= 0 (zero exclusion is over w >= 0), got {omega.min()!r}")
        if family.domain == "discrete" and np.any(omega > math.pi):
            raise SpecError("omegas", f"a discrete-time family's value sets are on the upper half of the unit circle, "
                            f"0 <= w <= pi; got {omega.max()!r}")
    raw = _raw_value_sets(model, family, omega)

    def scale_of(centre):
        if not normalize:
            return np.ones(omega.size)
        s = np.abs(centre)
        return np.where(s > 0, s, 1.0)

    scale = scale_of(raw.centre)
    q_scale = q_rect = q_vertices = None
    if raw.q_rect is not None:
        q_scale = scale_of(raw.q_centre)
        q_rect = raw.q_rect / q_scale[:, None]
        q_vertices = {k: v / q_scale for k, v in raw.q_vertices.items()}
    pc_scale = pc_rect = pc_vertices = d = None
    if is_kind(model, "ude"):
        pc_scale = scale
        if raw.pc_rect is not None:
            pc_rect = raw.pc_rect / scale[:, None]
            pc_vertices = {k: v / scale for k, v in raw.pc_vertices.items()}
        if raw.d is not None:
            d = raw.d / scale
    polygon = raw.polygon / scale[:, None]
    points = {k: v / scale for k, v in raw.points.items()}
    segments = {k: v / scale[:, None] for k, v in raw.segments.items()}
    n = model.n if is_kind(model, "ude") else family.degree
    gain = model.plant.b_interval if is_kind(model, "ude") and model.plant.b_uncertain else None
    return ValueSets(omega, q_rect, q_vertices, pc_rect, pc_vertices, d, raw.inside, q_scale, pc_scale,
                     model.T if is_kind(model, "ude") else None, family.kind, n, _origin_band(model, family),
                     polygon, points, segments, scale, family.domain, gain)


def _symbol(data: ValueSets, which: str) -> str:
    if which == "q":
        return "Q"
    return {"ude": "P_c", "interval_plant": r"\delta"}.get(data.kind, "p")


def _title(data: ValueSets, which: str) -> str:
    at = r"e^{j\omega}" if data.domain == "discrete" else r"j\omega"
    if which == "q":
        return r"Kharitonov rectangles of $Q(j\omega) = (P_m + P_k + P - P_a)(j\omega)$"
    if data.kind == "ude":
        if data.d is not None:
            return rf"Value sets of $P_c(j\omega) = D(j\omega) + j\omega T\,Q(j\omega)$, T = {fmt_time(data.T)}"
        if data.gain is not None:
            return (rf"Value sets of $P_c(j\omega)$, T = {fmt_time(data.T)}, b in [{fmt(data.gain[0])}, "
                    f"{fmt(data.gain[1])}]\n(hull of the rectangles at both extreme gains)")
        return rf"Value sets of $P_c(j\omega)$ (rotated Kharitonov rectangles), T = {fmt_time(data.T)}"
    if data.kind == "interval" and data.domain == "continuous":
        return r"Kharitonov rectangles of the interval polynomial $p(j\omega)$"
    if data.kind == "interval":
        return rf"Value sets of the interval polynomial on the unit circle, $p({at})$"
    if data.kind == "interval_plant":
        return rf"Value sets of the closed loop $\delta({at}) = (N_c N_p + D_c D_p)({at})$"
    where = " on the unit circle" if data.domain == "discrete" else ""
    if data.kind == "parametric":
        return rf"Value sets of $p({at}, q)$ in named parameters{where} (hulls of the corner images)"
    return rf"Value sets of the polytope $p({at}, q)${where} (zonotopes)"


def plot_value_sets(target, omegas=None, *, which: str = "pc", T=None, normalize: bool = True, count: int = 12, ax=None):
    """Draw the value sets with the images of the test set and the origin.

    Takes the arguments of :func:`value_set_data`, or its result as the first
    argument.  Value sets are coloured by frequency (colour bar); one that
    holds the origin is drawn thick and red.  The test set's points are
    marked (named markers for the four vertex polynomials of a design or an
    interval polynomial), its segments drawn as thin dashed lines.

    Parameters
    ----------
    which : {"pc", "q"}
        ``"pc"``: the decisive value sets (for a design, of ``Pc(jw)``: the
        rotated, scaled, shifted rectangles for the paper's filter); ``"q"``:
        for a design, the Kharitonov rectangles of ``Q(jw)`` (other kinds
        have only their decisive value sets).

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
    from matplotlib.collections import LineCollection
    from matplotlib.colors import LogNorm, Normalize, to_rgb
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon
    from matplotlib.ticker import FuncFormatter, NullFormatter

    data = target if isinstance(target, ValueSets) else value_set_data(
        target, omegas, T=T, normalize=normalize, count=count
    )
    if which not in ("pc", "q"):
        raise SpecError("which", f"expected 'pc' or 'q', got {which!r}")
    if data.kind != "ude":
        which = "pc"  # the family's own polynomial: its value sets decide
    ax = axes_or_current(ax)
    segments = {}
    if which == "pc":
        rect, vertices, decisive, segments = data.polygon, data.points, True, data.segments
        scaled = data.scale is not None and not np.all(data.scale == 1)
    else:
        rect, vertices = data.q_rectangle, data.q_vertices
        decisive = False
        scaled = not np.all(data.q_scale == 1)
    symbol = _symbol(data, which)
    discrete = data.domain == "discrete"
    unit_w = "rad/sample" if discrete else "rad/s"
    omega = data.omega
    positive = omega[omega > 0]
    if not discrete and positive.size > 1 and positive.max() > positive.min():
        norm = LogNorm(positive.min(), positive.max())
    else:
        norm = Normalize(omega.min(), omega.max() + 1e-300)
    cmap = cm.viridis
    fails = data.contains_origin if decisive else np.zeros(omega.size, dtype=bool)
    colours = [cmap(norm(w)) if w > 0 or not isinstance(norm, LogNorm) else cmap(0.0) for w in omega]
    # Outlines only, coloured by frequency: overlapping value sets stay distinguishable.  The ones
    # holding 0 are filled red and drawn last, on top, with their frequency written beside them.
    order = sorted(range(omega.size), key=lambda i: (bool(fails[i]), i))
    for i in order:
        corners = np.column_stack([rect[i].real, rect[i].imag])
        if fails[i]:
            ax.add_patch(Polygon(corners, closed=True, facecolor=FAIL_COLOUR, alpha=0.16, edgecolor="none", zorder=2))
        ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor=FAIL_COLOUR if fails[i] else colours[i],
                             lw=2.2 if fails[i] else 1.3, zorder=2.5 if fails[i] else 2))  # fmt: skip
    handles = []
    # The test segments' images at the frequencies that matter: where 0 enters (which segment it
    # crosses), or at every frequency when there are few; elsewhere they only clutter the polygons.
    shown = np.flatnonzero(fails) if fails.any() or omega.size > 3 else np.arange(omega.size)
    if segments and len(segments) <= MAX_DRAWN_SEGMENTS and shown.size:
        lines, line_colours = [], []
        for ends in segments.values():
            for i in shown:
                lines.append([(ends[i, 0].real, ends[i, 0].imag), (ends[i, 1].real, ends[i, 1].imag)])
                line_colours.append(FAIL_COLOUR if fails[i] else colours[i])
        ax.add_collection(LineCollection(lines, colors=line_colours, linewidths=0.7, linestyles=(0, (3, 2)),
                                         zorder=2.2))  # fmt: skip
        what = "box edge" if data.kind in ("interval", "affine_polynomial") else "test segment"
        at = "at each ω" if shown.size == omega.size else "in the red value set" + ("s" if shown.size > 1 else "")
        handles.append(Line2D([], [], color="#555555", lw=0.7, ls=(0, (3, 2)),
                              label=f"the {counted(len(segments), what)} {at}"))  # fmt: skip
    named = 0 < len(vertices) <= 4 and all(name in VERTEX_MARKERS for name in vertices)
    for name, values in vertices.items():
        marker, size = (VERTEX_MARKERS[name], 16) if named else ("o", 9)
        ax.scatter(values.real, values.imag, c=colours, marker=marker, s=size, edgecolors="black", linewidths=0.4,
                   zorder=3)  # fmt: skip
        if named:
            label = f"vertex {name}" + (f" = {_KHARITONOV_OF[name]}" if which == "q" and name in _KHARITONOV_OF
                                        else "")
            handles.append(Line2D([], [], ls="none", marker=marker, mfc="#bbbbbb", mec="black", label=label))
    if vertices and not named:
        handles.append(Line2D([], [], ls="none", marker="o", ms=4, mfc="#bbbbbb", mec="black",
                              label=f"the {len(vertices)} test vertices at each ω"))  # fmt: skip
    _label_failing(ax, rect, omega, fails, unit_w)
    ax.plot([0], [0], marker="+", ms=14, mew=2.2, color="black", ls="none", zorder=4)
    handles.append(Line2D([], [], ls="none", marker="+", ms=11, mew=2.2, color="black", label="origin"))
    if which == "pc" and data.d is not None and omega.size <= 3:  # few frequencies: show the shift D(jw) as well
        ax.plot(data.d.real, data.d.imag, ls="none", marker="x", ms=8, mew=1.8, color="#555555", zorder=4)
        handles.append(Line2D([], [], ls="none", marker="x", ms=8, mew=1.8, color="#555555",
                              label=r"shift $D(j\omega) = (P_m + P_k)(j\omega)$"))  # fmt: skip
    single = omega.size == 1
    label = f"value set at ω = {fmt(omega[0])} {unit_w}" if single else "value set at one ω"
    handles.insert(0, Patch(fill=False, edgecolor=cmap(0.5), lw=1.3, label=label))
    if fails.any():
        handles.insert(1, Patch(facecolor=(*to_rgb(FAIL_COLOUR), 0.16), edgecolor=FAIL_COLOUR, lw=2.2,
                                label="value set holding 0"))  # fmt: skip
    if not single:
        sm = cm.ScalarMappable(norm=norm, cmap=cmap)
        cbar = ax.figure.colorbar(sm, ax=ax, label=rf"frequency $\omega$ ({unit_w})")
        plain = FuncFormatter(lambda v, _: f"{v:g}")  # 0.6, not 6 x 10^-1
        cbar.ax.yaxis.set_major_formatter(plain)
        cbar.ax.yaxis.set_minor_formatter(plain if norm.vmax / max(norm.vmin, 1e-300) < 10 else NullFormatter())
    ax.margins(x=0.05, y=0.12 if fails.any() else 0.05)  # room for the red labels above the value sets
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.axhline(0, color="#999999", lw=0.6, zorder=0)
    ax.axvline(0, color="#999999", lw=0.6, zorder=0)
    if scaled:
        unit = "normalised by |centre value|, dimensionless"
    elif data.kind == "ude":
        unit = rf"$\mathrm{{s}}^{{-{data.n}}}$"  # monic of degree n in s (1/s) times a prototype in Ts: s^-n
    else:
        unit = "units of the coefficients"
    at = r"e^{j\omega}" if discrete else r"j\omega"
    ax.set_xlabel(rf"Re ${symbol}({at})$ ({unit})")
    ax.set_ylabel(rf"Im ${symbol}({at})$ ({unit})")
    what = _title(data, which)
    shown = f"ω = {fmt(omega[0])} {unit_w}" if single else f"{omega.size} frequencies"
    band = data.origin_band if decisive else None
    dense = f"ω in [{fmt(band[0])}, {fmt(band[1])}] {unit_w}" if band is not None else ""
    if not decisive:
        verdict = f"{shown} (Q itself need not exclude 0)"
    elif fails.any():
        hits = omega[fails]
        where = f"ω = {fmt(hits[0])}" if hits.size == 1 else f"ω in [{fmt(hits.min())}, {fmt(hits.max())}]"
        verdict = f"0 lies in the value set at {fails.sum()} of {shown}, {where} {unit_w} (red)"
        if band is not None and band[0] == band[1]:
            verdict += f";\nthe first frequency of a dense sweep with 0 inside, ω = {fmt(band[0])} {unit_w}, is isolated"
        elif band is not None:
            verdict += f";\n0 enters at ω = {fmt(band[0])} and leaves at {fmt(band[1])} {unit_w} (dense sweep)"
    elif band is not None:
        verdict = f"0 excluded at the {shown} shown, but it lies in the value sets for {dense} (dense sweep)"
    else:
        verdict = f"0 excluded at {shown}" if single else f"0 excluded at all {shown} shown"
    ax.set_title(f"{what}\n{verdict}", fontsize=10)
    legend_below(ax, handles, ncol=3, reserve=0 if single else 90)
    return ax


def _label_failing(ax, rect: np.ndarray, omega: np.ndarray, fails: np.ndarray, unit: str = "rad/s") -> None:
    """Write ``w = ...`` above each value set that holds 0 (stacked when there are several)."""
    for k, i in enumerate(np.flatnonzero(fails)):
        re, im = rect[i].real, rect[i].imag
        ax.annotate(f"ω = {fmt(omega[i])} {unit}", ((re.min() + re.max()) / 2, im.max()), xytext=(0, 3 + 10 * k),
                    textcoords="offset points", ha="center", va="bottom", fontsize=7.5, color=FAIL_COLOUR,
                    zorder=5)  # fmt: skip
