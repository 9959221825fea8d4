"""The CLI's figure of a check, and validated atomic saving of figures.
"""

from __future__ import annotations

import os
import warnings

from .._errors import KharitonovWarning, SpecError
from ..families._model import UDEDesign
from ._common import FAIL_COLOUR, family_target
from ._rootcloud import plot_root_cloud
from ._valuesets import plot_value_sets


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
