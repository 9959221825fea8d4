"""Helpers shared by the picture modules: argument checks, labels, number formats, colours, the
batched ``Pc`` of a grid, level-set tracing and JSON conversion.

Private to :mod:`kharitonov_ude.plotting`; numpy only (matplotlib is imported inside :func:`pyplot`).
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import real_vector
from ..analysis._montecarlo import companion_roots

ROBUST_COLOUR = "#4c72b0"
NOMINAL_COLOUR = "#f5c28b"
UNSTABLE_COLOUR = "#f2f2f2"
FAIL_COLOUR = "#c0392b"
UNBOUNDED_COLOUR = "#f9d5e5"  # pale pink: outside viridis, so "unbounded" is not read as "large"
VERTEX_MARKERS = {"P11": "o", "P12": "s", "P21": "^", "P22": "D", "K1": "o", "K2": "D", "K3": "s", "K4": "^"}


def pyplot():
    import matplotlib.pyplot as plt  # optional layer: only the drawing functions need it

    return plt


def axes_or_current(ax):
    return pyplot().gca() if ax is None else ax


def grid_values(field_name: str, values, positive: bool = False) -> np.ndarray:
    out = np.asarray(real_vector(field_name, values), dtype=float)
    if out.size < 2:
        raise SpecError(field_name, f"expected at least 2 grid values, got {out.size}")
    if np.any(np.diff(out) <= 0):
        raise SpecError(field_name, "expected strictly increasing grid values")
    if positive and out[0] <= 0:
        raise SpecError(field_name, f"filter time constants must be > 0, got {out[0]!r}")
    return out


def design_parameter(field_name: str, name, n: int) -> str:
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


def fmt(x: float) -> str:
    return f"{x:.4g}"


def fmt_time(T: float) -> str:
    return f"{T * 1e3:.4g} ms" if T < 1 else f"{T:.4g} s"


#: A grid polynomial's coefficients are trusted in floats when their rounding error bound (a few
#: ulps per term times the sum of the magnitudes of the terms) is below this fraction of their value,
#: far below the float Routh test's confidence margin (``FLOAT_CONFIDENCE = 1e-9``); heavier
#: cancellation sends the grid point to the exact test.
CANCELLATION_TOL = 1e-11


@dataclass(frozen=True, eq=False)
class GridPlan:
    """What a map over a UDE design's gains and filter constant needs at every grid point, read
    from the model: the design's exact test set (:meth:`UDEDesign.family`, whose points and
    segments do not depend on ``k`` or ``T``) as members, and ``Pc`` as a polynomial in ``s``,
    ``T`` and ``k`` (:meth:`UDEDesign.pc_parts_in_T`, any filter, any gain ratio ``r = b0/b``).

    ``Pc = A(k = 0) + sum_i k_i E_i + (r - 1) B + r sum_j f_j C_j``, with ``E_i = Df s^(i-1)``
    (the change of ``A = Df (Pm + Pk)`` with ``k_i``).

    Attributes
    ----------
    basis : ndarray, shape (2 n + 2, m + 1, P)
        ``A(k = 0), E_1 .. E_n, B, C_1 .. C_n``; ``basis[b, i, p]`` multiplies ``s^i T^p``.
    exact_basis, exact_weights : tuple
        The same (and :attr:`weights`) as Fractions, for the points decided exactly.
    members : tuple of tuple of float
        The family's parameters (``f``, and ``b`` when it is uncertain) of every member used.
    weights : ndarray, shape (V, n + 1)
        ``(r - 1, r f_1, .., r f_n)`` of each member (each rounded once from its exact value).
    points : ndarray of int
        Members that are points of the test set.
    segments : ndarray of int, shape (S, 2)
        Member pairs that are segments of the test set.
    nominal : int
        The nominal plant's member.
    method : str
        The test set's kind (``"vertices"`` or ``"segments"``).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plan = grid_plan(ku.example("servo"), (212.5, 12.5))
    >>> plan.method, plan.points.tolist(), plan.nominal, plan.tested.tolist()
    ('vertices', [0, 1, 2, 3], 4, [0, 1, 2, 3])
    """

    basis: np.ndarray
    members: tuple
    weights: np.ndarray
    points: np.ndarray
    segments: np.ndarray
    nominal: int
    method: str
    exact_basis: tuple
    exact_weights: tuple

    @property
    def tested(self) -> np.ndarray:
        """Every member the test set needs (points and segment ends)."""
        return np.unique(np.concatenate([self.points, self.segments.ravel()])).astype(int)


@functools.lru_cache(maxsize=16)  # designs are frozen (hashable); a notebook redraws the same design often
def grid_plan(design, nominal, T: float = 1.0) -> GridPlan:
    """The :class:`GridPlan` of a UDE design, its nominal plant ``f`` given (``T``: any filter
    constant of the grid, where the test set's structure is read).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plan = grid_plan(ku.example("first-order"), (-1.25,))
    >>> plan.method, plan.members, plan.basis.shape
    ('vertices', ((-2.0,), (-0.5,), (-1.25,)), (4, 3, 2))
    """
    from fractions import Fraction

    n = design.n
    A0, B, C = design.with_k((0.0,) * n).pc_parts_in_T()
    parts = [A0]
    for i in range(n):
        Ai = design.with_k(tuple(1.0 if j == i else 0.0 for j in range(n))).pc_parts_in_T()[0]
        parts.append(tuple(tuple(x - y for x, y in zip(ra, r0)) for ra, r0 in zip(Ai, A0)))
    parts += [B, *C]
    width = max(len(row) for part in parts for row in part)
    basis = np.zeros((len(parts), len(A0), width))
    for b, part in enumerate(parts):
        for i, row in enumerate(part):
            basis[b, i, : len(row)] = [float(x) for x in row]
    family = design.family(T)  # which points and segments: the same for every k and T
    index: dict = {}

    def member(q) -> int:
        return index.setdefault(tuple(q), len(index))

    points = [member(t.start_member) for t in family.tests if not t.is_segment]
    segments = [(member(t.start_member), member(t.end_member)) for t in family.tests if t.is_segment]
    uncertain = design.plant.b_uncertain
    nominal_index = member(tuple(nominal) + ((design.b_nominal,) if uncertain else ()))
    weights = []
    for q in index:
        r = design.gain_ratio(q[n] if uncertain else None)
        weights.append((r - 1,) + tuple(r * Fraction(f) for f in q[:n]))
    return GridPlan(basis, tuple(index), np.array([[float(w) for w in row] for row in weights]),
                    np.array(points, dtype=int), np.array(segments, dtype=int).reshape(-1, 2), nominal_index,
                    family.method, tuple(parts), tuple(weights))


def exact_grid_members(plan: GridPlan, k, T) -> list:
    """Every member's ``Pc`` at one grid point ``(k, T)``, exactly (lists of Fractions, lowest power
    first): the same rationals as the members of ``design.with_k(k).family(T)``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plan = grid_plan(ku.example("first-order"), (-1.25,))
    >>> [str(c) for c in exact_grid_members(plan, [0.0], 0.5)[0]]   # 1 + (1 + T (1 + k1 + f1)) s + T s^2, f1 = -2
    ['1', '1/2', '1/2']
    """
    from fractions import Fraction

    T = Fraction(T)
    gains = (Fraction(1),) + tuple(Fraction(v) for v in k)
    values = [[sum((x * T**p for p, x in enumerate(row) if x), Fraction(0)) for row in part]
              for part in plan.exact_basis]
    fixed = [sum((g * part[i] for g, part in zip(gains, values) if g), Fraction(0)) for i in range(len(values[0]))]
    rest = values[len(gains):]
    return [[c + sum((w * part[i] for w, part in zip(weights, rest) if w), Fraction(0)) for i, c in enumerate(fixed)]
            for weights in plan.exact_weights]


def grid_polynomials(plan: GridPlan, K: np.ndarray, T: np.ndarray):
    """Every member's ``Pc`` at N grid points (gains ``K`` (N, n), filter constants ``T`` (N,)):
    ``(polys, clean)``, coefficients (N, V, m + 1) lowest power first, and whether each member's
    floats are free of heavy cancellation (so a confident float verdict on them is the exact one).

    Examples
    --------
    The first-order example at ``k1 = 0``, ``T = 0.5``: ``Pc = 1 + (1 + T (1 + f1)) s + T s^2`` at
    ``f1 = -2, -0.5`` and the nominal ``-1.25``.

    >>> import kharitonov_ude as ku
    >>> plan = grid_plan(ku.example("first-order"), (-1.25,))
    >>> polys, clean = grid_polynomials(plan, np.array([[0.0]]), np.array([0.5]))
    >>> polys[0].tolist(), clean.tolist()
    ([[1.0, 0.5, 0.5], [1.0, 1.25, 0.5], [1.0, 0.875, 0.5]], [[True, True, True]])
    """
    N = K.shape[0]
    n1 = K.shape[1] + 1
    nb, m1, P = plan.basis.shape
    with np.errstate(over="ignore", invalid="ignore"):
        # grid points last (contiguous): every basis polynomial at every T, and the sums of its terms' sizes
        powers = T[None, :] ** np.arange(P)[:, None]  # (P, N)
        values = (plan.basis.reshape(-1, P) @ powers).reshape(nb, m1, N)
        sizes = (np.abs(plan.basis).reshape(-1, P) @ powers).reshape(nb, m1, N)
        fixed, fixed_size = values[0].copy(), sizes[0].copy()  # A(k) = A(0) + sum_i k_i E_i
        for i in range(n1 - 1):
            fixed += K[:, i] * values[1 + i]
            fixed_size += np.abs(K[:, i]) * sizes[1 + i]
        # the plant part of each member: (V, nb - n1) @ (nb - n1, (m + 1) N)
        polys = (plan.weights @ values[n1:].reshape(nb - n1, -1)).reshape(-1, m1, N) + fixed
        size = (np.abs(plan.weights) @ sizes[n1:].reshape(nb - n1, -1)).reshape(-1, m1, N) + fixed_size
        rounding = (nb + P + 4) * np.finfo(float).eps  # terms and powers
        clean = ((rounding * size <= CANCELLATION_TOL * np.abs(polys)) | (size == 0)) & np.isfinite(polys)
    return np.ascontiguousarray(polys.transpose(2, 0, 1)), np.ascontiguousarray(clean.all(axis=1).T)


def spectral_abscissa(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots of each row (N, m + 1) -> (N,), via batched eigenvalues."""
    return np.max(companion_roots(coeffs).real, axis=1)


def nominal_f(design, nominal) -> tuple[float, ...]:
    if nominal is None:
        return tuple((lo + hi) / 2 for lo, hi in zip(design.plant.f_lower, design.plant.f_upper))
    f = real_vector("nominal", nominal, design.n, "the plant order n = len(plant.a)")
    for i, (fi, lo, hi) in enumerate(zip(f, design.plant.f_lower, design.plant.f_upper)):
        if not lo <= fi <= hi:
            raise SpecError(f"nominal[{i}]", f"{fi!r} is outside the plant box [{lo!r}, {hi!r}]")
    return f


def level_lines(x: np.ndarray, y: np.ndarray, z: np.ndarray, level: float = 0.0) -> tuple[np.ndarray, ...]:
    """Level-set polylines of ``z`` (len(y), len(x)) by marching squares (contourpy)."""
    import contourpy  # a matplotlib dependency; pure computation, no drawing

    finite = np.where(np.isfinite(z), z, np.nan)
    gen = contourpy.contour_generator(x, y, finite, line_type=contourpy.LineType.Separate)
    return tuple(np.asarray(line) for line in gen.lines(level))


def array_dict(obj, names) -> dict:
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


def picture_family(target, T=None):
    """``(model, family)`` of anything the pictures draw: a UDE design (with its ``T``, or ``T``
    given here), an interval polynomial, an interval-plant loop, an affine polytope, a model in named
    parameters, or a :class:`PolynomialFamily` or :class:`ParametricFamily` itself."""
    from .._validate import real_number
    from ..families._kinds import design_or_family

    target = design_or_family("target", target)
    if T is not None:
        if not callable(getattr(target, "with_T", None)):
            raise SpecError("T", f"a filter time constant applies to UDE designs only, not to {describe_kind(target)}")
        target = target.with_T(real_number("T", T))
    if not callable(getattr(target, "family", None)):  # a family model itself
        return target, target
    return target, target.family()  # refuses a design without T (controller.T)


#: How messages name a family model's ``kind`` (the others: "a <kind> family").
KIND_NAMES = {
    "ude": "a UDE design",
    "interval": "an interval polynomial",
    "interval_plant": "an interval-plant loop (fixed controller)",
    "affine_polynomial": "an affine polytope",
}


def describe_kind(target) -> str:
    """``"a UDE design"``, ``"an interval polynomial"``, ... (for messages and titles): what the
    model's own family model says it is.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> describe_kind(ku.example("servo").with_T(None)), describe_kind(ku.example("bck-6.1"))
    ('a UDE design', 'an interval polynomial')
    >>> describe_kind(ku.example("servo").family())
    'a ude family'
    """
    make_family = getattr(target, "family", None)
    if not callable(make_family):  # a family model
        if hasattr(target, "tests"):
            return f"a {target.kind} family"
        if hasattr(target, "dependence"):
            return f"a {target.dependence} family in named parameters"
        return type(target).__name__
    if callable(getattr(target, "pc_parts_in_T", None)):  # a UDE design, with or without its T
        return KIND_NAMES["ude"]
    try:
        kind = getattr(make_family(), "kind", None)
    except (SpecError, TypeError, ValueError):  # a model whose family needs more (a T)
        kind = None
    if kind in KIND_NAMES:
        return KIND_NAMES[kind]
    return f"a model in named parameters ({type(target).__name__})"


def ude_only(field_name: str, target, picture: str):
    """The UDE design of a picture that sweeps ``k`` and ``T``; other kinds are refused in one line.

    The picture asks the model for ``Pc`` in ``s`` and ``T`` (:meth:`UDEDesign.pc_parts_in_T`) and
    for the same design at other gains (``with_k``)."""
    from .._errors import SpecTypeError
    from ..families._kinds import design_or_family

    if callable(getattr(target, "pc_parts_in_T", None)) and callable(getattr(target, "with_k", None)):
        return target
    try:
        kind = describe_kind(design_or_family(field_name, target))
    except (SpecError, TypeError):
        from ..families._kinds import ude_design

        return ude_design(field_name, target)  # its own message for a wrong type
    raise SpecTypeError(field_name, f"{picture} sweeps the gains k and the filter time constant T of a UDE design; "
                        f"{kind} has neither (draw its value sets or root cloud)")


#: Strips of a grid sent to dask: about this many, each whole grid rows.
DASK_STRIPS = 8


def strips(size: int, row: int) -> list[tuple[int, int]]:
    """Bounds ``[a, b)`` cutting ``size`` grid points (rows of ``row`` points) into strips."""
    rows = max(1, size // max(row, 1))
    step = max(1, -(-rows // DASK_STRIPS)) * max(row, 1)
    return [(a, min(a + step, size)) for a in range(0, size, step)]


def legend_below(ax, handles, ncol: int = 2, fontsize: float = 8, reserve: float = 0.0):
    """The legend under the Axes (below its x label), so it never covers data.

    Anchored a fixed distance in points below the Axes (room for the tick labels and the x
    label), which holds for any Axes size; constrained layout then makes room for it.  Uses at
    most ``ncol`` columns, fewer when the labels would not fit the width of the Axes' grid slot
    less ``reserve`` points (a colour bar beside it)."""
    from matplotlib.transforms import ScaledTranslation

    fig = ax.figure
    root = fig if hasattr(fig, "get_figwidth") else fig.figure  # a SubFigure: its Figure's size
    width = ax.get_position().width * root.get_figwidth() * 72  # points; before layout, a pessimistic guess
    spec = ax.get_subplotspec()
    if spec is not None:  # the Axes' share of the figure, as constrained layout will give it
        ncols = spec.get_gridspec().get_geometry()[1]
        share = fig.bbox.width / root.bbox.width if fig is not root else 1.0
        width = max(width, 0.85 * share * root.get_figwidth() * 72 * len(spec.colspan) / ncols - 40 - reserve)
    ncol = max(1, min(ncol, len(handles)))
    while ncol > 1 and _legend_width(handles, ncol, fontsize) > width:
        ncol -= 1
    drop = ScaledTranslation(0, -(2.4 * ax.xaxis.label.get_size() + 6) / 72, root.dpi_scale_trans)
    return ax.legend(
        handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=ax.transAxes + drop,
        ncol=ncol, fontsize=fontsize, frameon=False, handlelength=1.6, columnspacing=1.5,
    )  # fmt: skip


def _legend_width(handles, ncol: int, fontsize: float) -> float:
    """Rough width in points of a legend (0.55 em a character, mathtext commands as one)."""

    def text(h):
        lines = re.sub(r"\\[a-zA-Z]+|[${}^_]", lambda m: "x" if len(m[0]) > 1 else "", h.get_label()).split("\n")
        return 0.55 * fontsize * max(len(line) for line in lines)

    rows = -(-len(handles) // ncol)
    columns = [handles[i : i + rows] for i in range(0, len(handles), rows)]  # filled column by column
    return sum(max(text(h) for h in col) + 2.4 * fontsize for col in columns) + 1.5 * fontsize * (len(columns) - 1)


def nice_ceil(x: float) -> float:
    """The smallest 1-2-5 number (1, 2, 5, 10, 20, ...) >= ``x > 0``."""
    e = math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**e >= x * (1 - 1e-12):
            return m * 10.0**e
    return 10.0 ** (e + 1)  # pragma: no cover (rounding)


def round_levels(lo: float, hi: float, count: int = 7) -> list[float]:
    """Round contour levels (1-2-5 per decade, thinned to about ``count``) strictly inside ``(lo, hi)``."""
    if not (0 < lo < hi and math.isfinite(hi)):
        return []
    for steps in ((1.0, 2.0, 5.0), (1.0, 3.0), (1.0,)):
        levels = [
            m * 10.0**e
            for e in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1)
            for m in steps
            if lo < m * 10.0**e < hi
        ]
        if len(levels) <= count:
            break
    if len(levels) > count:  # many decades: every k-th decade
        k = -(-len(levels) // count)
        levels = levels[::k]
    return levels
