"""Performance and scale: batched verdicts agree with independent answers (the float Routh test
itself is in test_routh_float.py), the Monte Carlo depends on the seed only (not on chunking,
workers or dask), bounded progress output, lazy imports.

Speed itself is measured by ``benchmarks/bench_performance.py``, not here.
"""

import io
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kharitonov_ude import IntervalPolynomial, example, is_hurwitz_batch, monte_carlo, root_counts_exact
from kharitonov_ude import _parallel
from kharitonov_ude.analysis import _montecarlo
from kharitonov_ude.cli import _cli
from kharitonov_ude.stability._routh import is_hurwitz_columns, max_real_part, max_real_parts

ROOT = Path(__file__).resolve().parents[1]


# ----------------------------------------------------------------------------
# verdicts against independent methods
# ----------------------------------------------------------------------------


@settings(max_examples=40)
@given(
    st.lists(st.lists(st.integers(-20, 60), min_size=4, max_size=10), min_size=1, max_size=30),
    st.integers(1, 8),
)
def test_batched_verdicts_equal_the_exact_test(rows, denominator):
    # Rationals k/denominator: exact counts on Fractions decide; rows on the boundary
    # (imaginary-axis roots) are included, the float test must then defer to the exact one.
    width = len(rows[0])
    rows = [r for r in rows if len(r) == width and r[-1] != 0]
    if not rows:
        return
    c = np.array(rows, dtype=float) / denominator
    exact = [root_counts_exact([Fraction(v, denominator) for v in r])[0] == width - 1 for r in rows]
    assert list(is_hurwitz_batch(c)) == exact
    assert list(is_hurwitz_columns(np.ascontiguousarray(c.T))) == exact


@settings(max_examples=40)
@given(
    st.lists(st.tuples(st.floats(0.05, 4.0), st.floats(0.0, 4.0), st.booleans()), min_size=1, max_size=5),
    st.lists(st.booleans(), min_size=5, max_size=5),
    st.integers(0, 2**32 - 1),
)
def test_batched_verdicts_equal_numpy_roots_away_from_the_axis(factors, flips, seed):
    # Polynomials with known roots, real parts at least 0.05 away from the imaginary axis.
    rng = np.random.default_rng(seed)
    polys = []
    for _ in range(20):
        roots = []
        for (re, im, pair), flip in zip(factors, flips):
            re = (re if flip and rng.random() < 0.3 else -re) * rng.uniform(0.9, 1.1)
            roots += [complex(re, im), complex(re, -im)] if pair and im > 0 else [complex(re, 0)]
        polys.append(np.real(np.polynomial.polynomial.polyfromroots(roots)))
    m = max(len(p) for p in polys)
    polys = np.array([p for p in polys if len(p) == m])
    expected = [bool(np.all(np.roots(p[::-1]).real < 0)) for p in polys]
    assert list(is_hurwitz_batch(polys)) == expected


def test_max_real_parts_equals_numpy_roots_row_by_row():
    rng = np.random.default_rng(3)
    for m in range(1, 10):
        c = rng.normal(size=(12, m + 1))
        c[2, 0] = 0.0  # a root at 0: the np.roots path
        assert np.array_equal(max_real_parts(c), [max_real_part(r) for r in c])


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
    monkeypatch.setattr(_cli, "PROGRESS_MIN_SAMPLES", 1)
    monkeypatch.setattr(_cli, "PROGRESS_DELAY", 0.0)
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
    from kharitonov_ude.plotting._plotting import _strips

    for size, row in [(37 * 29, 37), (11, 1), (5, 5), (1, 1)]:
        bounds = _strips(size, row)
        assert bounds[0][0] == 0 and bounds[-1][1] == size
        assert all(b == c for (_, b), (c, _) in zip(bounds, bounds[1:]))
        assert all((b - a) % row == 0 for a, b in bounds[:-1])


# ----------------------------------------------------------------------------
# exact work: the coprimality certificate of gcd_poly
# ----------------------------------------------------------------------------


def _euclid_gcd(a, b):
    """gcd_poly without the modular certificate (the Fraction Euclid it falls back to)."""
    from kharitonov_ude.exact import _exactpoly as xp

    a, b = xp.trim(a), xp.trim(b)
    while b:
        a, b = b, xp.divmod_poly(a, b)[1]
    return xp.monic(a) if a else [Fraction(1)]


poly = st.lists(st.fractions(min_value=-100, max_value=100, max_denominator=50), min_size=1, max_size=9)


def _mul(a, b):
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


@given(poly, poly, poly)
def test_gcd_certificate_agrees_with_euclid(a, b, common):
    from kharitonov_ude.exact import _exactpoly as xp

    p, q = xp.trim(a), xp.trim(b)
    if xp.coprime_mod_p(p, q):
        assert _euclid_gcd(p, q) == [Fraction(1)]
    assert xp.gcd_poly(p, q) == _euclid_gcd(p, q)
    # a common factor of positive degree is never certified away
    common = xp.trim(common)
    if xp.degree(common) >= 1 and xp.trim(a) and xp.trim(b):
        ca, cb = xp.trim(_mul(common, a)), xp.trim(_mul(common, b))
        assert not xp.coprime_mod_p(ca, cb)
        g = xp.gcd_poly(ca, cb)
        assert xp.degree(g) >= xp.degree(common) and not xp.divmod_poly(g, xp.monic(common))[1]


def test_admissible_T_is_the_same_without_the_certificate(monkeypatch):
    from kharitonov_ude import admissible_T
    from kharitonov_ude.exact import _exactpoly

    design = example("servo")
    fast = admissible_T(design)
    monkeypatch.setattr(_exactpoly, "coprime_mod_p", lambda a, b: False)
    slow = admissible_T(design)
    assert (fast.T_max, fast.intervals) == (slow.T_max, slow.intervals)
