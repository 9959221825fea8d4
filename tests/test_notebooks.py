"""Every notebook in notebooks/ runs top to bottom (nbclient, Agg backend), is committed with its
pictures, and uses only the public API."""

from __future__ import annotations

import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: A guard against a hanging cell, not a timing test.
CELL_TIMEOUT = 120


def test_the_notebooks_are_there():
    names = {p.name for p in NOTEBOOKS}
    assert {"stability_regions.ipynb", "value_sets.ipynb", "gain_design.ipynb", "paper_examples.ipynb"} <= names, names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_pictures_and_uses_the_public_api(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and any(c.cell_type == "markdown" for c in nb.cells)
    images = sum("image/png" in o.get("data", {}) for c in code for o in c.get("outputs", []))
    assert images >= 1, "commit the notebook with its outputs"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    for cell in code:
        assert not re.search(r"kharitonov_ude\._|from \._|import _\w", cell.source), cell.source


@pytest.mark.slow  # seconds per notebook: run in CI (.ci/run), not by default
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_top_to_bottom(path, monkeypatch):
    # the kernel is a subprocess: it inherits the environment, so it imports this checkout's package
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
