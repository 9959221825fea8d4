"""Certified T bounds of multilinear UDE loops against a scan of exact verdicts, measured in the same run.

    python benchmarks/bench_trange_bounds.py [--repeats R]

For the actuator-lag servo (examples/servo-lag.toml) and seeded lag families
``(s^2 + b s + k)(tau s + 1)`` (three parameters, ``b tau`` and ``k tau`` products), each analysed
two ways, interleaved ``--repeats`` times so that load on a shared machine hits both alike:

* ``admissible_T(model)``: certified bounds on T_max (outer: exact T sets of tested members;
  inner: the mapping theorem on slabs of T), to 1e-3 relative;
* the baseline, what a user without it would do (and the physical_servo notebook does as a check):
  exact mapping verdicts ``check(model.with_T(T))`` on a grid of 100 T up to twice the upper bound,
  then bisection between the last pass and the first failure to the same relative width; it
  certifies only the grid points and the bisection's, not the T between them.

Printed: the medians, the median of the per-run ratios baseline / bounds (min..max), the bounds and
whether the scan's T_max lies inside them.  The script exits 1 if it does not.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import kharitonov_ude as ku  # noqa: E402


def lag_family(seed: int):
    rng = np.random.default_rng(seed)
    b_lo, k_lo, t_lo = rng.uniform(-20, -5), rng.uniform(100, 400), rng.uniform(0.001, 0.01)
    box = {"b": (round(b_lo, 3), round(b_lo + rng.uniform(5, 30), 3)),
           "k": (round(k_lo, 3), round(k_lo + rng.uniform(50, 300), 3)),
           "tau": (round(t_lo, 5), round(t_lo + rng.uniform(0.005, 0.03), 5))}
    return ku.ParametricUDEDesign("(s^2 + b*s + k)*(tau*s + 1)", box, ku.ReferenceModel([25, 10]), a=[0, 0],
                                  b_nominal=1)


def scan(model, top: float, rel: float = 1e-3) -> float:
    """T_max by exact verdicts on a grid of 100 T in (0, top], then bisection to ``rel``."""
    def ok(T):
        return ku.check(model.with_T(T)).robustly_stable is True

    grid = np.linspace(top / 100, top, 100)
    last = 0.0
    for T in grid:
        if not ok(T):
            lo, hi = last, T
            while hi - lo > rel * hi:
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if ok(mid) else (lo, mid)
            return lo
        last = T
    return last


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    cases = [("servo-lag.toml", ku.load_spec(ROOT / "examples/servo-lag.toml").parametric)]
    cases += [(f"lag family {seed}", lag_family(seed)) for seed in (1, 2, 3)]
    print(f"{'case':16s} {'bounds':>9s} {'scan':>9s} {'scan/bounds':>18s}   T_max in [lower, upper]        scan   inside")
    failed = False
    for name, model in cases:
        t_b, t_s = [], []
        for _ in range(args.repeats):
            start = time.perf_counter()
            b = ku.admissible_T(model)
            t_b.append(time.perf_counter() - start)
            start = time.perf_counter()
            s = scan(model, 2 * b.T_max_upper)
            t_s.append(time.perf_counter() - start)
        ratios = np.array(t_s) / np.array(t_b)
        inside = b.T_max_lower * (1 - 1e-3) <= s <= b.T_max_upper
        failed |= not inside
        print(f"{name:16s} {1e3 * np.median(t_b):7.1f}ms {1e3 * np.median(t_s):7.0f}ms "
              f"{np.median(ratios):7.1f}x ({ratios.min():.1f}..{ratios.max():.1f})   "
              f"[{b.T_max_lower:.6g}, {b.T_max_upper:.6g}]  {s:.6g}   {'yes' if inside else 'NO'}")
    print(f"medians of {args.repeats} interleaved runs; bounds to 1e-3 relative, scan bisected to 1e-3")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
