"""The CLI's figure of a check, and validated atomic saving of figures.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from .._errors import KharitonovWarning, SpecError
from ..families._model import UDEDesign
from ._common import FAIL_COLOUR, family_target
from ._rootcloud import plot_root_cloud
from ._valuesets import plot_value_sets


def check_figure(target, samples: int = 1000, seed: int = 0, omegas=None, verdict=None):
    """The figure of a check: value sets (left) and root cloud (right).

    Built on a bare :class:`matplotlib.figure.Figure` (no pyplot, no GUI
    backend), so it can be saved from any process.  For a family other than a
    UDE design or an interval polynomial: the values of sampled members at a
    few frequencies (left) and the root cloud, titled by ``verdict`` (default:
    :func:`kharitonov_ude.check` of ``target``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from ..analysis._robust import check_design, check_interval_polynomial
    from ..families._interval import IntervalPolynomial

    if not isinstance(target, (UDEDesign, IntervalPolynomial)):
        return _family_figure(target, samples, seed, verdict)
    target = family_target(target)
    with warnings.catch_warnings():  # the verdict only titles the figure; callers report warnings themselves
        warnings.simplefilter("ignore", KharitonovWarning)
        verdict = check_design(target) if isinstance(target, UDEDesign) else check_interval_polynomial(target)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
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
        color="#1e8449" if verdict.robustly_stable else FAIL_COLOUR,
    )
    return fig


#: Frequencies and sampled members of the sampled value sets in the figure of a general family.
CLOUD_FREQUENCIES = 6
CLOUD_MEMBERS = 400


def _family_figure(target, samples: int, seed: int, verdict=None):
    """The check's figure for any family model: sampled value sets (left) and the root cloud (right);
    ``verdict`` (default: computed) titles it."""
    from matplotlib.figure import Figure

    from ..analysis._robust import check

    if verdict is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", KharitonovWarning)
            verdict = check(target)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_sampled_value_sets(target, min(samples, CLOUD_MEMBERS), seed, ax=left)
    plot_root_cloud(target, samples, seed, ax=right)
    if verdict.robustly_stable:
        title, colour = f"ROBUSTLY STABLE ({verdict.method})", "#1e8449"
    elif verdict.robustly_stable is None:
        share = 100 * verdict.mapping["certified_fraction"]
        title, colour = f"UNDECIDED: {share:.4g} % of the box certified (mapping)", "#b9770e"
    else:
        member = verdict.counterexample_member or {}
        q = member.get("parameters") or member.get("q") or {}
        where = ", ".join(f"{k} = {v:.4g}" for k, v in q.items())
        title, colour = f"NOT ROBUSTLY STABLE ({verdict.method})" + (f": unstable member {where}" if where else ""), FAIL_COLOUR
    fig.suptitle(title, fontsize=12, color=colour)
    return fig


def plot_sampled_value_sets(target, samples: int = 400, seed: int = 0, ax=None):
    """Draw the values ``p(jw, q)`` of sampled members at a few frequencies (any family), each
    divided by ``|p(jw, q_c)|`` of the box centre, with the test-set points and the origin.

    A picture of the zero-exclusion principle for families whose value sets are no rectangles
    (a polytope, a multilinear family): the family of fixed degree is robustly stable iff no value
    set holds 0.  Samples show, they do not prove.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from ..analysis._montecarlo import family_of, sample_members
    from ._common import axes_or_current

    family = family_of(target)
    ax = axes_or_current(ax)
    members = sample_members(family, samples, seed)
    polys = family.polynomials(members) if samples else np.empty((0, family.degree + 1))
    points = [t for t in family.tests if not t.is_segment]
    tested = np.array([[float(c) for c in t.start] for t in points]) if points else np.empty((0, family.degree + 1))
    centre = family.polynomials([family.centre()])[0]
    roots = np.abs(np.roots(centre[::-1]))
    roots = roots[roots > 1e-12 * max(1.0, roots.max(initial=0.0))]
    lo, hi = (roots.min() / 3, roots.max() * 3) if roots.size else (0.1, 10.0)
    omegas = np.geomspace(lo, hi, CLOUD_FREQUENCIES)
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf"]
    pv = np.polynomial.polynomial.polyval
    for w, colour in zip(omegas, colours):
        scale = abs(pv(1j * w, centre)) or 1.0
        v = pv(1j * w, polys.T) / scale if samples else np.empty(0, dtype=complex)
        ax.scatter(v.real, v.imag, s=5, color=colour, alpha=0.45, lw=0, label=f"w = {w:.3g} rad/s")
        if tested.size:
            t = pv(1j * w, tested.T) / scale
            ax.plot(t.real, t.imag, ls="none", marker="o", ms=4, mfc="none", mec="black", mew=0.8)
    ax.plot([0], [0], marker="+", ms=14, mew=2, color=FAIL_COLOUR, ls="none", label="origin")
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.set_xlabel("Re p(jw, q) / |p(jw, centre)|")
    ax.set_ylabel("Im p(jw, q) / |p(jw, centre)|")
    circles = " (circles: the test set)" if tested.size else ""
    ax.set_title(f"Values of {samples} sampled members at {len(omegas)} frequencies{circles}\n"
                 "robustly stable iff no value set holds the origin", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    return ax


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
