"""Monte Carlo at scale: the seed decides the answer, not the chunking, the workers or dask;
progress is reported for every draw; the gain-plane sweeps give the same pictures on dask;
a plain check with a Monte Carlo imports no optional layer.
"""

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kharitonov_ude import IntervalPolynomial, example, is_hurwitz_batch, monte_carlo
from kharitonov_ude import _parallel
from kharitonov_ude.analysis import _montecarlo
from kharitonov_ude.cli import _cli, _common

ROOT = Path(__file__).resolve().parents[1]


# ----------------------------------------------------------------------------
# Monte Carlo: the seed decides, not the chunking
# ----------------------------------------------------------------------------


def _reference_monte_carlo(target, samples, seed):
    """The plain row-wise computation: sample_members, pc_batch, is_hurwitz_batch."""
    from kharitonov_ude import sample_members

    params = sample_members(target, samples, seed)
    lo, hi = _montecarlo._box(_montecarlo.family_of(target))
    corners = _montecarlo._corners(lo, hi)
    allp = np.vstack([corners, params])
    stable = is_hurwitz_batch(_montecarlo.family_of(target).polynomials(allp))
    bad = np.flatnonzero(~stable)
    first = tuple(float(v) for v in allp[bad[0]]) if bad.size else None
    return allp.shape[0], int(bad.size), first


WIDE = IntervalPolynomial((0.5, 1, 1, 1, 0.1, 0.2), (4, 5, 6, 6, 3, 1))  # partly unstable


@pytest.mark.parametrize("target", [example("servo"), example("first-order").with_T(1.2), WIDE], ids=["servo", "first-order", "wide"])
def test_monte_carlo_equals_the_row_wise_computation(target):
    samples = 2 * _montecarlo.BLOCK + 321
    r = monte_carlo(target, samples, seed=11)
    assert (r.samples, r.unstable, r.unstable_sample) == _reference_monte_carlo(target, samples, 11)


def test_block_columns_are_the_rows_transposed():
    d = example("servo")
    lo, hi = _montecarlo._box(_montecarlo.family_of(d))
    rows = _montecarlo._block(lo, hi, 5, 2, 1000)
    cols = _montecarlo._block_columns(lo, hi, 5, 2, 1000)
    assert np.array_equal(cols, rows.T)
    assert np.array_equal(_montecarlo.family_of(d).polynomials_columns(cols), d.pc_batch(rows).T)


@pytest.mark.parametrize("blocks_per_task", [1, 2, 5])
def test_result_does_not_depend_on_the_chunking(blocks_per_task):
    samples = 4 * _montecarlo.BLOCK + 17
    ref = monte_carlo(WIDE, samples, seed=4)
    assert monte_carlo(WIDE, samples, seed=4, blocks_per_task=blocks_per_task) == ref
    assert ref.unstable > 0


def test_progress_callback_counts_every_draw():
    seen = []
    monte_carlo(example("servo"), 3 * _montecarlo.BLOCK + 9, seed=0, progress=seen.append)
    assert sum(seen) == 3 * _montecarlo.BLOCK + 9 and len(seen) == 4


def test_map_chunks_keeps_order_in_process():
    seen = []
    assert _parallel.map_chunks(pow, [(2, 3), (3, 2), (5, 1)], progress=seen.append, sizes=[1, 2, 3]) == [8, 9, 5]
    assert seen == [1, 2, 3]


# ----------------------------------------------------------------------------
# dask (a local cluster)
# ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(**_parallel.local_cluster_options(processes=False))
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.parametrize("blocks_per_task", [None, 1, 3])
def test_dask_gives_the_in_process_answer(client, blocks_per_task):
    samples = 5 * _montecarlo.BLOCK + 100
    ref = monte_carlo(WIDE, samples, seed=9)
    seen = []
    got = monte_carlo(WIDE, samples, seed=9, dask=client, blocks_per_task=blocks_per_task, progress=seen.append)
    assert got == ref and sum(seen) == samples
    assert client.status == "running"  # a Client passed in is left open


def test_map_chunks_on_dask_returns_results_in_order(client):
    chunks = [(k, 2) for k in range(20, 0, -1)]
    assert _parallel.map_chunks(pow, chunks, dask=client) == [k**2 for k in range(20, 0, -1)]


@pytest.mark.slow  # starts a 2-process LocalCluster in a subprocess (~5 s)
def test_cli_dask_local_matches_in_process():
    # "--dask local" starts a LocalCluster of 2 worker processes.
    args = [sys.executable, "-m", "kharitonov_ude", "--example", "bck-6.1", "--samples", "300000", "--seed", "5", "--json"]
    plain = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=120)
    on_dask = subprocess.run(args + ["--dask", "local"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert plain.returncode == on_dask.returncode == 0
    assert json.loads(on_dask.stdout) == json.loads(plain.stdout)
    assert json.loads(plain.stdout)["monte_carlo"]["samples"] == 300000 + 16
    assert on_dask.stderr == ""


@pytest.mark.parametrize(
    "argv, text",
    [
        (["--example", "servo", "--dask", "local"], "--dask runs the Monte Carlo"),
        (["--example", "servo", "--samples", "10", "--dask", "nowhere"], "dask: expected 'local' or a scheduler address"),
    ],
)
def test_cli_bad_dask_is_one_line(capsys, argv, text):
    assert _cli.main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1


def test_api_bad_dask_value():
    with pytest.raises(ValueError, match="dask"):
        monte_carlo(example("servo"), 10, dask=3)


# ----------------------------------------------------------------------------
# progress bar and start-up
# ----------------------------------------------------------------------------


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_on_a_terminal_only(monkeypatch, capsys):
    monkeypatch.setattr(_common, "PROGRESS_MIN_SAMPLES", 1)
    monkeypatch.setattr(_common, "PROGRESS_DELAY", 0.0)
    argv = ["--example", "servo", "--samples", str(3 * _montecarlo.BLOCK)]
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert _cli.main(argv) == 0
    assert "monte carlo" in terminal.getvalue() and "samples" in terminal.getvalue()
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert _cli.main(argv + ["--json"]) == 0
    assert terminal.getvalue() == ""
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal
    assert _cli.main(argv) == 0
    assert sys.stderr.getvalue() == ""
    assert "monte carlo:" in capsys.readouterr().out


def test_plain_check_imports_no_optional_layer():
    code = (
        "import sys\n"
        "from kharitonov_ude.cli._cli import main\n"
        "code = main(['--example', 'servo', '--samples', '1000'])\n"
        "heavy = ('sympy', 'cvxpy', 'scipy', 'matplotlib', 'dask', 'distributed', 'tqdm', 'control')\n"
        "print(sorted(m for m in heavy if m in sys.modules), code)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[] 0"


# ----------------------------------------------------------------------------
# gain-plane sweeps on dask
# ----------------------------------------------------------------------------

def _soft():
    # The paper's servo with a spring that may soften (README, Pictures): finite T_max, a bounded region.
    from kharitonov_ude import IntervalPlant, ReferenceModel, UDEDesign

    return UDEDesign(IntervalPlant((0, 0), (-425, 0), (425, 25), 2500), ReferenceModel((25, 10), 25), (0, 0), 0.02)


def test_stability_region_on_dask_is_the_same(client):
    from kharitonov_ude import stability_region_data

    args = (_soft(), "k2", "T", np.linspace(-20, 80, 37), np.geomspace(1e-3, 1, 29))
    here = stability_region_data(*args)
    there = stability_region_data(*args, dask=client)
    assert 0 < here.robust.mean() < 1  # the grid crosses the boundary
    for name in ("robust", "nominal", "margin", "nominal_margin"):
        assert np.array_equal(getattr(here, name), getattr(there, name))
    assert len(here.boundary) == len(there.boundary)
    assert all(np.array_equal(a, b) for a, b in zip(here.boundary, there.boundary))


def test_tmax_map_on_dask_is_the_same(client):
    from kharitonov_ude import tmax_map_data

    args = (_soft(), "k1", "k2", np.linspace(0, 400, 5), np.linspace(-5, 40, 11))
    here = tmax_map_data(*args)
    there = tmax_map_data(*args, dask=client)
    assert np.isfinite(here.T_max).any()
    assert np.array_equal(here.T_max, there.T_max) and np.array_equal(here.disconnected, there.disconnected)


def test_strips_cover_the_grid_in_whole_rows():
    from kharitonov_ude.plotting._common import strips as _strips

    for size, row in [(37 * 29, 37), (11, 1), (5, 5), (1, 1)]:
        bounds = _strips(size, row)
        assert bounds[0][0] == 0 and bounds[-1][1] == size
        assert all(b == c for (_, b), (c, _) in zip(bounds, bounds[1:]))
        assert all((b - a) % row == 0 for a, b in bounds[:-1])
