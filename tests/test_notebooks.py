"""Every notebook in notebooks/ runs top to bottom (nbclient), is committed with its pictures, uses
only the public API, and its committed outputs are what a fresh run prints.

Each notebook is executed once per test session (the run is cached and shared by the tests below);
no other test file executes a notebook.  After a change that alters what a notebook prints, refresh
the committed outputs with

    KHARITONOV_UPDATE_NOTEBOOKS=1 python -m pytest tests/test_notebooks.py -m slow

which writes the fresh runs back into notebooks/ (then look at the pictures before committing).
"""

from __future__ import annotations

import copy
import functools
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
#: Significant digits kept when outputs are compared (solver and BLAS round-off stays below it).
DIGITS = 3
#: Magnitudes below this are printed round-off (1e-16 errors): compared as 0.
ROUND_OFF = 1e-9


def test_the_notebooks_are_there():
    names = {p.name for p in NOTEBOOKS}
    expected = {"stability_regions.ipynb", "value_sets.ipynb", "gain_design.ipynb", "paper_examples.ipynb",
                "third_order_plant.ipynb", "physical_servo.ipynb"}  # fmt: skip
    assert expected <= names, names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_pictures_and_uses_the_public_api(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and any(c.cell_type == "markdown" for c in nb.cells)
    images = sum("image/png" in o.get("data", {}) for c in code for o in c.get("outputs", []))
    assert images >= 1, "commit the notebook with its outputs"
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1)), "run it top to bottom before committing"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    for cell in code:
        assert not re.search(r"kharitonov_ude\._|\bku\._|from \._|import _\w", cell.source), cell.source


# ----------------------------------------------------------------------------
# one fresh run per notebook
# ----------------------------------------------------------------------------


@functools.cache
def _fresh_run(path: Path):
    """The notebook executed top to bottom in a kernel that imports this checkout (a subprocess: it
    inherits the environment), with the inline backend a Jupyter session uses."""
    saved = {k: os.environ.get(k) for k in ("PYTHONPATH", "MPLBACKEND")}
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [saved["PYTHONPATH"]])])
    os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
    try:
        nb = nbformat.read(path, as_version=4)
        client = NotebookClient(
            nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
        )
        client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
        return nb
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_top_to_bottom(path):
    nb = _fresh_run(path)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors


# ----------------------------------------------------------------------------
# committed outputs == a fresh run, up to numbers' last digits, timings, addresses and images
# ----------------------------------------------------------------------------

_VOLATILE = [
    # timings and solver diagnostics: they change from run to run and machine to machine
    (re.compile(r"[-+\d.e]+ s in the solver"), "<time> s in the solver"),
    (re.compile(r"smallest Gram eigenvalue [-+\d.e]+"), "smallest Gram eigenvalue <x>"),
    (re.compile(r"\b(took|in|elapsed:?) [-+\d.e]+ ?(s|ms|seconds)\b"), r"\1 <time> \2"),
    (re.compile(r" at 0x[0-9a-fA-F]+"), " at 0x<address>"),  # object reprs
]
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")
_WARNING = re.compile(r"(\w+Warning): (.*)")


def _number(match: re.Match) -> str:
    text = match.group(0)
    if re.fullmatch(r"[-+]?\d+", text):
        return text  # integers (counts, seeds, sizes) exactly
    x = float(text)
    return "0" if abs(x) < ROUND_OFF else f"{x:.{DIGITS}g}"


def normalise(text: str) -> str:
    for pattern, replacement in _VOLATILE:
        text = pattern.sub(replacement, text)
    text = _NUMBER.sub(_number, text)
    return "\n".join(" ".join(line.split()) for line in text.strip().splitlines())


def comparable(cell) -> dict:
    """What a reader sees of a code cell's outputs, as text: stdout, the warnings on stderr (other
    stderr, such as progress bars, is ignored), each result's text/plain, and whether it is a picture."""
    stdout = "".join(o.text for o in cell.outputs if o.output_type == "stream" and o.name == "stdout")
    stderr = "".join(o.text for o in cell.outputs if o.output_type == "stream" and o.name == "stderr")
    results = [
        (o.output_type, "image/png" in o.data, normalise(o.data.get("text/plain", "")))
        for o in cell.outputs
        if o.output_type in ("execute_result", "display_data")
    ]
    warnings = sorted({f"{k}: {normalise(m)}" for k, m in _WARNING.findall(stderr)})
    return {"stdout": normalise(stdout), "warnings": warnings, "results": results}


def test_normalise_keeps_results_and_drops_noise():
    assert normalise("T_max = 23.80 ms, e = 6.661e-16 rad") == normalise("T_max = 23.8012 ms, e = -1.1e-16 rad")
    assert normalise("T_max = 23.80 ms") != normalise("T_max = 24.10 ms")
    assert normalise("0 of 20004 sampled plants") != normalise("1 of 20004 sampled plants")
    assert normalise("16 SDP solves, 0.008 s in the solver") == normalise("16 SDP solves, 0.011 s in the solver")
    assert normalise("<Axes at 0x7f3a2c>  [1,  2]") == normalise("<Axes at 0x55e1d0> [1, 2]")
    assert normalise("P11: [45, 3.67593]") == normalise("P11: [45, 3.676]")


def test_a_stale_output_is_caught():
    from nbformat.v4 import new_code_cell, new_output

    def cell(*outputs):
        c = new_code_cell("print(result.report())")
        c.outputs = list(outputs)
        return c

    # gain_design.ipynb's cell 3 as once committed, and as the report prints it now
    old = cell(new_output("stream", name="stdout", text="exact admissible T set at k: (0, 0.0762012548)\n"))
    new = cell(new_output("stream", name="stdout", text="exact admissible T set at k (robust stability): (0, 0.0762)\n"))
    assert comparable(old) != comparable(new)
    # split differently into stream chunks, a progress bar on stderr, another picture: the same to a reader
    a = cell(new_output("stream", name="stdout", text="rho = 0.25\nrho = 0.5\n"),
             new_output("display_data", data={"image/png": "AAAA", "text/plain": "<Figure size 800x600 with 1 Axes>"}))
    b = cell(new_output("stream", name="stdout", text="rho = 0.25\n"),
             new_output("stream", name="stderr", text="100%|##########| 16/16 [00:01<00:00]\n"),
             new_output("stream", name="stdout", text="rho = 0.5\n"),
             new_output("display_data", data={"image/png": "BBBB", "text/plain": "<Figure size 800x600 with 1 Axes>"}))
    assert comparable(a) == comparable(b)
    # a picture that disappeared, or a new warning, is a change
    c = cell(new_output("stream", name="stdout", text="rho = 0.25\nrho = 0.5\n"))
    assert comparable(a) != comparable(c)
    d = cell(*a.outputs, new_output("stream", name="stderr", text="x.py:3: KharitonovWarning: T is near T_max\n"))
    assert comparable(a) != comparable(d)


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_outputs_match_a_fresh_run(path):
    fresh = _fresh_run(path)
    if os.environ.get("KHARITONOV_UPDATE_NOTEBOOKS"):
        clean = copy.deepcopy(fresh)
        for cell in clean.cells:
            cell.metadata.pop("execution", None)  # nbclient's timestamps: noise in a diff
        nbformat.write(clean, path)
        pytest.skip(f"wrote the fresh outputs into {path.name}")
    committed = nbformat.read(path, as_version=4)
    old = [c for c in committed.cells if c.cell_type == "code"]
    new = [c for c in fresh.cells if c.cell_type == "code"]
    assert [c.source for c in old] == [c.source for c in new]
    for i, (a, b) in enumerate(zip(old, new), 1):
        assert comparable(a) == comparable(b), (
            f"{path.name}, code cell {i}: the committed output is stale (refresh it, see this module's docstring)\n"
            f"{a.source}"
        )
