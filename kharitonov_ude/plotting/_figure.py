"""The CLI's figure of a check, and validated atomic saving of figures.
"""

from __future__ import annotations

import os
import warnings

from .._errors import KharitonovWarning, SpecError
from ._common import FAIL_COLOUR, picture_family
from ._rootcloud import plot_root_cloud
from ._valuesets import plot_value_sets


def check_figure(target, samples: int = 1000, seed: int = 0, omegas=None):
    """The figure of a check: value sets (left) and root cloud (right), titled with the verdict.

    Any model the check takes: a UDE design (with ``T``), an interval
    polynomial, an interval-plant loop, an affine polytope (continuous or
    discrete time).  Built on a bare :class:`matplotlib.figure.Figure` (no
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
    parts = ([f"{points} test vertices"] if points else []) + (
        [f"{segments} {'box edges' if edges else 'test segments'}"] if segments else [])
    if verdict.robustly_stable:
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
