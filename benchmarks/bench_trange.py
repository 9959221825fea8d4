"""Exact admissible filter time constants against a fine T-grid scan, measured in the same run.

    python benchmarks/bench_trange.py [--repeats R] [--grid G] [--nmax N]

For each plant order n = 2..N a seeded random design (stable reference model, k = 0, a box that
pulls some coefficients of Q = Pm + Pk + P - Pa down, so that T_max is finite) is analysed three
ways, interleaved ``--repeats`` times so that load on a shared machine hits all of them alike:

* ``admissible_T(design)``: the exact set (candidate points from c_0, c_m and Delta_(m-1), exact
  root isolation, one exact Routh test per piece);
* ``kharitonov-check SPEC.toml --t-range --json`` in-process (spec parsing, JSON; no interpreter
  start-up);
* the baseline: the vertex test (batched float Routh with exact fallback, ``is_hurwitz_batch``)
  on ``--grid`` log-spaced T from 1e-4 to 1e4, 4 vertex polynomials per T.

Printed: the medians, the median of the per-run ratios grid / exact (with min..max), the grid's
own estimate of T_max and its relative error (what the grid cannot resolve), and whether the two
agree at every grid point (points within 1e-9 relative of an exact end are skipped).  The script
exits 1 if they disagree anywhere.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kharitonov_ude import IntervalPlant, ReferenceModel, UDEDesign, admissible_T, is_hurwitz_batch  # noqa: E402
from kharitonov_ude.cli._cli import main as cli_main  # noqa: E402


def make_design(n: int, tries: int = 50) -> tuple[UDEDesign, int]:
    """The first seeded random design of order n whose T_max is finite and positive."""
    for seed in range(tries):
        rng = np.random.default_rng([n, seed])
        roots = -rng.uniform(0.5, 2.0, n)
        am = [float(x) for x in np.round(np.real(np.poly(roots))[::-1][:-1], 3)]
        lo = [float(x) for x in np.round(-np.array(am) * rng.uniform(0.2, 1.3, n), 3)]
        w = [float(x) for x in np.round(np.abs(np.array(am)) * rng.uniform(0.05, 0.4, n), 3)]
        d = UDEDesign(IntervalPlant([0.0] * n, lo, [a + b for a, b in zip(lo, w)]), ReferenceModel(am))
        T_max = admissible_T(d).T_max
        if T_max not in (None, 0.0):
            return d, seed
    raise RuntimeError(f"no design with a finite T_max for n = {n}")


def spec_text(d: UDEDesign) -> str:
    def vec(v):
        return "[" + ", ".join(repr(float(x)) for x in v) + "]"

    return (
        f"[plant]\na = {vec(d.plant.a)}\nf_lower = {vec(d.plant.f_lower)}\nf_upper = {vec(d.plant.f_upper)}\n"
        f"[reference]\nam = {vec(d.reference.am)}\n[controller]\nk = {vec(d.k)}\n"
    )


def grid_scan(d: UDEDesign, Ts: np.ndarray) -> np.ndarray:
    """Robust verdict at every T of the grid: the four vertex polynomials, batched."""
    n = d.n
    D = np.zeros(n + 2)
    D[: n + 1] = d.pm_plus_pk
    fams = []
    for f in d.vertex_f().values():
        N = np.zeros(n + 2)
        N[1:] = [b + fi for b, fi in zip(d.pm_plus_pk[:-1], f)] + [1.0]
        fams.append(N)
    polys = D[None, None, :] + Ts[None, :, None] * np.array(fams)[:, None, :]
    ok = is_hurwitz_batch(polys.reshape(-1, n + 2)).reshape(4, -1)
    return ok.all(axis=0)


def timed(func):
    t = time.perf_counter()
    out = func()
    return time.perf_counter() - t, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--grid", type=int, default=20001)
    parser.add_argument("--nmax", type=int, default=10)
    args = parser.parse_args()

    print(f"grid: {args.grid} log-spaced T in [1e-4, 1e4], 4 vertices each; "
          f"medians of {args.repeats} interleaved runs")
    print(f"{'n':>3} {'seed':>4} {'T_max (exact)':>16} {'#int':>4} {'exact ms':>9} {'CLI ms':>8} {'grid ms':>8}"
          f"   {'grid/exact (min..max)':<24}{'grid T_max rel err':>19}  agree")
    all_agree = True
    with tempfile.TemporaryDirectory() as tmp:
        for n in range(2, args.nmax + 1):
            d, seed = make_design(n)
            spec = Path(tmp) / f"n{n}.toml"
            spec.write_text(spec_text(d))
            exact = admissible_T(d)
            Ts = np.geomspace(1e-4, 1e4, args.grid)  # fixed: the scan does not know T_max
            t_exact, t_cli, t_grid = [], [], []
            for _ in range(args.repeats):
                dt, result = timed(lambda: admissible_T(d))
                t_exact.append(dt)
                with contextlib.redirect_stdout(io.StringIO()):
                    dt, code = timed(lambda: cli_main([str(spec), "--t-range", "--json"]))
                assert code == 0
                t_cli.append(dt)
                dt, verdicts = timed(lambda: grid_scan(d, Ts))
                t_grid.append(dt)
            predicted = np.array([result.contains(T) for T in Ts])
            ends = np.array([e for iv in result.intervals for e in iv if e not in (None, 0.0)])
            near = np.zeros(Ts.size, dtype=bool)
            for e in ends:
                near |= np.abs(Ts - e) <= 1e-9 * e
            agree = bool(np.all((verdicts == predicted) | near))
            all_agree &= agree
            first_bad = int(np.argmax(~verdicts)) if not verdicts.all() else None
            grid_T_max = Ts[first_bad - 1] if first_bad else float("nan")
            rel = abs(grid_T_max - exact.T_max) / exact.T_max
            ratios = np.array(t_grid) / np.array(t_exact)
            print(f"{n:>3} {seed:>4} {exact.T_max:>16.10g} {len(exact.intervals):>4} "
                  f"{np.median(t_exact) * 1e3:>9.2f} {np.median(t_cli) * 1e3:>8.2f} {np.median(t_grid) * 1e3:>8.2f}"
                  f"   {np.median(ratios):6.2f}x ({ratios.min():.2f}..{ratios.max():.2f}){'':<4}"
                  f"{rel:>14.2e}      {'yes' if agree else 'NO'}")
    print("the grid resolves T_max only to its spacing (ratio of neighbours "
          f"{(1e8) ** (1 / (args.grid - 1)) - 1:.2e}) and sees nothing outside [1e-4, 1e4]; "
          "the exact ends are within 1e-9 relative")
    return 0 if all_agree else 1


if __name__ == "__main__":
    sys.exit(main())
