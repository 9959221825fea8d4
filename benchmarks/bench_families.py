"""The family kinds of issue 11 against dense edge sampling, measured in the same run.

    python benchmarks/bench_families.py [--repeats R] [--points P]

Two families, each decided ``--repeats`` times, interleaved with the baseline so that load on a
shared machine hits both alike:

* a fixed controller around an interval plant whose closed loop has degree 6 (a second-order
  lead-lag controller, not special, so the 16 vertices and all 32 GKT extremal segments are tested),
  decided in-process by ``kharitonov-check SPEC.toml --json`` (spec parsing, JSON; no interpreter
  start-up) -- the issue asks for under 20 ms;
* a degree-6 affine polytope with 10 parameters: 5 120 edges, each by the exact segment test (float
  Bialas first, exact where in doubt), via ``kharitonov-check SPEC.toml --json`` -- under 2 s.

The baseline is dense sampling: ``--points`` members on every edge of the parameter box (numpy
roots, batched companion eigenvalues), which checks but cannot prove.  Printed: medians, the median
ratio sampling / exact, and whether the two agree (the script exits 1 if sampling finds an unstable
member in a family the exact test calls robustly stable).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kharitonov_ude import companion_roots, load_spec  # noqa: E402
from kharitonov_ude.cli._cli import main as cli_main  # noqa: E402

LOOP = """# degree-6 closed loop: a second-order controller (neither Nc nor Dc special) around a
# fourth-order interval plant (+-5 % on every denominator coefficient, +-10 % gain, an uncertain zero)
[fixed_controller]
num = [2.0, 1.0, 0.3]
den = [0.5, 2.5, 1.0]
[interval_plant]
num_lower = [0.9, 0.2]
num_upper = [1.1, 0.3]
den_lower = [23.018, 41.98, 28.5, 8.531, 1.0]
den_upper = [25.442, 46.399, 31.5, 9.429, 1.0]
"""


def polytope_spec(seed: int = 3) -> str:
    """A degree-6 polytope p0 + sum q_j p_j, 10 parameters, robustly stable with some margin."""
    rng = np.random.default_rng(seed)
    p0 = np.real(np.poly(-np.array([1.0, 1.5, 2.0, 2.5, 3.0, 3.5])))[::-1]
    lines = ["[affine_polynomial]", f"constant = [{', '.join(f'{c:.6g}' for c in p0)}]"]
    for j in range(10):
        c = np.zeros(7)
        i = rng.integers(0, 6)
        c[i] = float(rng.uniform(0.002, 0.01)) * p0[i]
        c[rng.integers(0, 6)] += float(rng.uniform(-0.004, 0.004)) * p0[3]
        lines += [f"[affine_polynomial.parameters.q{j}]", "range = [-1.0, 1.0]",
                  f"coefficients = [{', '.join(f'{x:.6g}' for x in c)}]"]
    return "\n".join(lines) + "\n"


def cli_json(path: Path):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = cli_main([str(path), "--json"])
    return code, json.loads(out.getvalue())


def edge_sampling(family, points: int) -> tuple[int, int]:
    """(members sampled, unstable ones) over every edge of the parameter box."""
    lo, hi = np.asarray(family.lower, float), np.asarray(family.upper, float)
    free = [j for j in range(lo.size) if lo[j] != hi[j]]
    t = np.linspace(0, 1, points)
    total = bad = 0
    for bits in itertools.product((0, 1), repeat=len(free)):
        base = np.where([bool(bits[free.index(j)]) if j in free else False for j in range(lo.size)], hi, lo)
        blocks = []
        for k, j in enumerate(free):
            if not bits[k]:
                q = np.repeat(base[None], points, axis=0)
                q[:, j] = lo[j] + t * (hi[j] - lo[j])
                blocks.append(q)
        if not blocks:
            continue
        polys = family.polynomials(np.vstack(blocks))
        roots = companion_roots(polys)
        total += polys.shape[0]
        bad += int(np.sum(roots.real.max(axis=1) > 1e-9))
    return total, bad


def run(name: str, text: str, repeats: int, points: int, limit: float) -> bool:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.toml"
        path.write_text(text)
        family = load_spec(path).target.family()
        exact_t, sample_t = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            code, out = cli_json(path)
            exact_t.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            sampled, unstable = edge_sampling(family, points)
            sample_t.append(time.perf_counter() - t0)
    ratios = [s / e for s, e in zip(sample_t, exact_t)]
    agree = out["robustly_stable"] == (unstable == 0) or not out["robustly_stable"]
    print(f"{name}: degree {family.degree}, {len(family.names)} parameters, method {out['method']}, "
          f"{len(family.tests)} tests; robustly stable: {out['robustly_stable']} (exit {code})")
    print(f"  kharitonov-check --json (in-process)  median {np.median(exact_t) * 1e3:9.2f} ms   "
          f"(limit {limit * 1e3:.0f} ms: {'ok' if np.median(exact_t) < limit else 'OVER'})")
    print(f"  dense edge sampling ({sampled} members) median {np.median(sample_t) * 1e3:9.2f} ms, "
          f"{unstable} unstable")
    print(f"  ratio sampling / exact: median {np.median(ratios):.1f} (min {min(ratios):.1f}, max {max(ratios):.1f})"
          f"; agree: {agree}")
    return agree


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--points", type=int, default=50)
    args = ap.parse_args()
    ok = run("loop-degree-6", LOOP, args.repeats, args.points, 0.020)
    ok &= run("polytope-degree-6-d10", polytope_spec(), max(3, args.repeats // 2), max(10, args.points // 5), 2.0)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
