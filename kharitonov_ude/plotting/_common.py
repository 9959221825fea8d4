"""Helpers shared by the picture modules: argument checks, labels, number formats, colours, the
batched ``Pc`` of a grid, level-set tracing and JSON conversion.

Private to :mod:`kharitonov_ude.plotting`; numpy only (matplotlib is imported inside :func:`pyplot`).
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import SpecError
from .._validate import real_vector
from ..analysis._montecarlo import companion_roots
from ..families._interval import IntervalPolynomial
from ..families._model import UDEDesign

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


def pc_grid(design: UDEDesign, K: np.ndarray, T: np.ndarray, F: np.ndarray) -> np.ndarray:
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


def spectral_abscissa(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots of each row (N, m + 1) -> (N,), via batched eigenvalues."""
    return np.max(companion_roots(coeffs).real, axis=1)


def nominal_f(design: UDEDesign, nominal) -> tuple[float, ...]:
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


def family_target(target):
    if isinstance(target, (UDEDesign, IntervalPolynomial)):
        return target
    raise SpecError("target", f"expected a UDEDesign or IntervalPolynomial, got {type(target).__name__}")


#: Strips of a grid sent to dask: about this many, each whole grid rows.
DASK_STRIPS = 8


def strips(size: int, row: int) -> list[tuple[int, int]]:
    """Bounds ``[a, b)`` cutting ``size`` grid points (rows of ``row`` points) into strips."""
    rows = max(1, size // max(row, 1))
    step = max(1, -(-rows // DASK_STRIPS)) * max(row, 1)
    return [(a, min(a + step, size)) for a in range(0, size, step)]
