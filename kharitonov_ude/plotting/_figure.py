"""The CLI's figure of a check, and validated atomic saving of figures.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from .._errors import KharitonovWarning, SpecError
from ..families._kinds import counted
from ._common import FAIL_COLOUR, legend_below, picture_family
from ._rootcloud import plot_root_cloud
from ._valuesets import plot_value_sets


def check_figure(target, samples: int = 1000, seed: int = 0, omegas=None, verdict=None):
    """The figure of a check: value sets (left) and root cloud (right), titled with the verdict.

    Any model the check takes: a UDE design (with ``T``), an interval
    polynomial, an interval-plant loop, an affine polytope (continuous or
    discrete time), a model in named parameters.  The value sets are exact
    for every family affine in its parameters; a multilinear family (decided
    by the mapping theorem) gets the values of sampled members instead.
    ``verdict`` (default: :func:`kharitonov_ude.check` of ``target``) titles
    the figure.  Built on a bare :class:`matplotlib.figure.Figure` (no
    pyplot, no GUI backend), so it can be saved from any process.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    >>> fig = check_figure(loop, 200)   # Np = [1, 2] has two Kharitonov polynomials: 2 x 4 vertex plants
    >>> fig.texts[0].get_text()
    'ROBUSTLY STABLE: all 8 test vertices are Hurwitz'
    """
    from matplotlib.figure import Figure

    from ..analysis._robust import check

    model, family = picture_family(target)
    if family.is_mapping:
        return _family_figure(model, samples, seed, verdict)
    if verdict is None:
        with warnings.catch_warnings():  # the verdict only titles the figure; callers report warnings themselves
            warnings.simplefilter("ignore", KharitonovWarning)
            verdict = check(model)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    plot_value_sets(model, omegas, ax=left)
    plot_root_cloud(model, samples, seed, ax=right)
    fig.suptitle(verdict_title(model, family, verdict), fontsize=12,
                 color="#1e8449" if verdict.robustly_stable else FAIL_COLOUR)
    return fig


def _listing(names: list[str], most: int = 3) -> str:
    return ", ".join(names[:most]) + (f" and {len(names) - most} more" if len(names) > most else "")


def _vector(values) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in values or ()) + "]"


def verdict_title(model, family, verdict) -> str:
    """One line: the verdict and the test that decided it (the paper's words for the paper's four vertices)."""
    kind = {"ude": "vertex", "interval": "Kharitonov"}.get(family.kind)
    stable = "Schur" if family.domain == "discrete" else "Hurwitz"
    if family.method == "vertices" and kind is not None and len(family.tests) == 4:
        if verdict.robustly_stable:
            return f"ROBUSTLY STABLE: all four {kind} polynomials are {stable}"
        failing = [v.name for v in verdict.vertices if not v.hurwitz]
        return f"NOT ROBUSTLY STABLE: {kind} polynomial {', '.join(failing)} not {stable}"
    points = sum(1 for t in family.tests if not t.is_segment)
    segments = len(family.tests) - points
    edges = family.method == "edges"
    parts = ([counted(points, "test vertex", "test vertices")] if points else []) + (
        [counted(segments, "box edge" if edges else "test segment")] if segments else [])
    if verdict.robustly_stable:
        if points + segments == 1:  # "its one box edge is", not "all 1 box edges are"
            return f"ROBUSTLY STABLE: its one {parts[0].split(' ', 1)[1]} is {stable}"
        return f"ROBUSTLY STABLE: all {' and '.join(parts)} are {stable}"
    bad_points = [v.name for v in verdict.vertices if not v.hurwitz]
    bad_segments = [s.name for s in verdict.segments if not s.hurwitz]
    if bad_points:
        where = f"test vertex {_listing(bad_points, 2)} not {stable}"
    elif bad_segments:
        what = "box edge" if edges else "test segment"
        where = f"{what} {_listing(bad_segments, 2)} not {stable} inside"
    else:  # the discrete-time witness is a corner of the box
        member = verdict.counterexample_coefficients or verdict.counterexample  # an interval polynomial's: itself
        where = f"the member {_vector(member)} is not {stable}"
    return f"NOT ROBUSTLY STABLE: {where}"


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
        ax.scatter(v.real, v.imag, s=5, color=colour, alpha=0.45, lw=0, label=f"ω = {w:.3g} rad/s")
        if tested.size:
            t = pv(1j * w, tested.T) / scale
            ax.plot(t.real, t.imag, ls="none", marker="o", ms=4, mfc="none", mec="black", mew=0.8)
    ax.plot([0], [0], marker="+", ms=14, mew=2, color=FAIL_COLOUR, ls="none", label="origin")
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.set_xlabel("Re p(jω, q) / |p(jω, centre)| (dimensionless)")
    ax.set_ylabel("Im p(jω, q) / |p(jω, centre)| (dimensionless)")
    circles = " (circles: the test set)" if tested.size else ""
    ax.set_title(f"Values of {samples} sampled members at {len(omegas)} frequencies{circles}\n"
                 "robustly stable iff no value set holds the origin", fontsize=10)
    legend_below(ax, ax.get_legend_handles_labels()[0], ncol=4)  # clear of the data
    return ax


def check_plot_path(path, force: bool = False) -> str:
    """Validate a figure file name before any work is done; return its image type.

    Raises
    ------
    SpecError
        ``path`` is empty, a directory, a FIFO, a device or a socket, exists
        and ``force`` is false, its folder does not exist, or its extension is
        not an image type matplotlib writes.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    from .._io import output_path_problem

    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise SpecError("path", f"{path} is a directory, expected an image file name")
    problem = output_path_problem(path)  # empty, a FIFO, a device: refused even with force
    if problem is not None:
        raise SpecError("path", f"{path} {problem}" if path.strip() else problem)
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
