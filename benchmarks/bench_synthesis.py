"""Benchmark of ``synthesize``: time for n = 2..6 and the T found against baselines.

Run from the repository root:

    python benchmarks/bench_synthesis.py            # full (a few minutes)
    python benchmarks/bench_synthesis.py --quick    # coarser grids, 1 repeat
    python benchmarks/bench_synthesis.py --defaults # only the default-requirement table (seconds)

Baselines, measured in the same run:

* n = 2, 3: brute force, the exact ``T_max`` (``admissible_T``, exact root
  isolation) at every point of a grid over the gain box; the ratio
  ``T_found / T_brute`` should be >= 0.95 (n = 2) and >= 0.90 (n = 3).
* n >= 4: the best exact ``T_max`` over ``K = 0`` and the ``2^n`` corners of
  the gain box (a grid is out of reach there).
* ``sos only``: ``synthesize(..., polish=False)``, the SOS continuation alone.
* the default requirement (half the reference model's decay rate) on the soft
  servo, with the paper's filter, ``1/(Ts+1)^2`` and an uncertain gain
  ``b`` in ``[2000, 3000]``: the decay rate and damping ratio reached, each
  design checked with ``check_design`` and 20 000 Monte-Carlo members.

Every returned design is re-checked with the exact vertex test (and the exact
decay rate when ``alpha`` is given).  Times are medians of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import itertools
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kharitonov_ude import (  # noqa: E402
    IntervalPlant,
    ReferenceModel,
    UDEDesign,
    admissible_T,
    check_design,
    decay_rate,
    monte_carlo,
    synthesize,
)


def case(n: int) -> tuple[UDEDesign, float]:
    """Reference roots -1..-3, a box reaching -1.5 am below and 0.5 am above, |k| <= 0.3 max am."""
    am = np.poly(-np.linspace(1.0, 3.0, n))[::-1][:-1]
    plant = IntervalPlant([0.0] * n, np.round(-1.5 * am, 3), np.round(0.5 * am, 3))
    return UDEDesign(plant, ReferenceModel(np.round(am, 3))), float(np.round(0.3 * am.max(), 2))


# bs/J reaching -60 on the softened servo: the optimal k1 is inside its bounds.
INTERIOR_2 = (UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -60.0], [425.0, 25.0], 2500.0),
                        ReferenceModel([25.0, 10.0], 25.0)), 30.0)
# A random third-order case (rounded) whose optimal k3 is inside its bounds.
MIXED_3 = (UDEDesign(IntervalPlant([0.0] * 3, [-16.15, -5.5, -8.74], [2.27, 18.38, 13.08]),
                     ReferenceModel([4.09, 8.56, 5.32])), 11.57)

SOFT = UDEDesign(IntervalPlant([0.0, 0.0], [-100.0, -15.0], [425.0, 25.0], 2500.0), ReferenceModel([25.0, 10.0], 25.0))


def t_max(design) -> float:
    t = admissible_T(design).T_max
    return math.inf if t is None else t


def brute_force(design, kb, points):
    start = time.perf_counter()
    best = max(t_max(design.with_k(k)) for k in itertools.product(np.linspace(-kb, kb, points), repeat=design.n))
    return best, time.perf_counter() - start


def corners(design, kb):
    start = time.perf_counter()
    ks = [(0.0,) * design.n] + [tuple(s * kb for s in signs) for signs in itertools.product((-1.0, 1.0), repeat=design.n)]
    best = max(t_max(design.with_k(k)) for k in ks)
    return best, time.perf_counter() - start


def timed(repeats, fn):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return result, statistics.median(times)


def verified(result) -> bool:
    if not result.robustly_stable:
        return False
    ok = check_design(result.design).robustly_stable
    if result.alpha is not None:
        ok = ok and decay_rate(result.design) >= result.alpha
    return ok


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse grids and one repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--max-n", type=int, default=6)
    parser.add_argument("--defaults", action="store_true", help="only the default-requirement table")
    args = parser.parse_args(argv)
    if args.defaults:
        return defaults_table()
    repeats = 1 if args.quick else args.repeats
    grid = {2: 21, 3: 9} if args.quick else {2: 41, 3: 15}

    print(f"synthesize: median of {repeats} runs; baselines measured in this run")
    header = (f"{'case':<14}{'alpha':>6}{'time s':>9}{'solves':>7}{'solver s':>9}{'T found':>12}"
              f"{'sos only':>10}{'baseline':>11}{'T base':>12}{'base s':>8}{'T/base':>8}  {'exact':<6}")
    print(header)
    print("-" * len(header))
    worst = 0.0
    cases = [(f"n={n}", *case(n)) for n in range(2, args.max_n + 1)]
    cases[2:2] = [("n=2 interior", *INTERIOR_2), ("n=3 mixed", *MIXED_3)]
    for label, design, kb in cases:
        n = design.n
        for alpha in (0.0, 0.2):
            result, seconds = timed(repeats, lambda: synthesize(design, k_bound=kb, alpha=alpha))
            worst = max(worst, seconds)
            sos = synthesize(design, k_bound=kb, alpha=alpha, polish=False)
            if not alpha and n in grid:
                base, base_s = brute_force(design, kb, grid[n])
                what = f"grid {grid[n]}^{n}"
            elif not alpha:
                base, base_s = corners(design, kb)
                what = "corners"
            else:
                base, base_s, what = None, None, ""
            T = result.T if result.T is not None else math.inf
            T_sos = sos.T if sos.T is not None else (math.inf if sos.robustly_stable else 0.0)
            ratio = "" if base is None else f"{T / base:8.4f}"
            print(f"{label:<14}{'-' if not alpha else alpha:>6}{seconds:9.2f}{result.solves:7d}"
                  f"{result.solver_time:9.2f}{T:12.6g}{T_sos / T:10.3f}{what:>11}"
                  f"{'' if base is None else format(base, '12.6g'):>12}{'' if base_s is None else format(base_s, '8.1f'):>8}"
                  f"{ratio:>8}  {'yes' if verified(result) else 'NO':<6}")
    print(f"slowest synthesize: {worst:.2f} s (n up to {args.max_n})")
    print("('sos only' is T found by the SOS continuation alone, as a fraction of T found)")

    print()
    print("trade-off on the paper's servo with a softened spring box (ks/J in [-100, 425], bs/J in [-15, 25]), "
          "alpha = 0:")
    print(f"{'k_bound':>8}{'T found':>12}{'k':>24}{'time s':>8}")
    for kb in (1.0, 5.0, 10.0, 20.0, 40.0, 60.0, 80.0):
        result, seconds = timed(1, lambda: synthesize(SOFT, k_bound=kb, alpha=0))
        T = "unbounded" if result.T is None else f"{result.T:.4g}"
        k = "[" + ", ".join(f"{v:.3g}" for v in result.k) + "]"
        print(f"{kb:8g}{T:>12}{k:>24}{seconds:8.2f}")
    print()
    return defaults_table()


def defaults_table() -> int:
    """The default requirement (alpha = half the reference model's rate) on the soft servo."""
    import dataclasses
    import warnings

    from kharitonov_ude import KharitonovWarning

    second = dataclasses.replace(SOFT, filter_num=(1.0,), filter_den=(1.0, 2.0, 1.0))
    gain = dataclasses.replace(SOFT, plant=IntervalPlant([0.0, 0.0], [-100.0, -15.0], [425.0, 25.0], (2000.0, 3000.0)))
    print("the default requirement on the soft servo (reference model rate 5, so decay rate >= 2.5):")
    print(f"{'case':<22}{'k_bound':>8}{'time s':>8}{'k':>22}{'T':>10}{'T_design':>10}{'decay':>8}{'damping':>9}"
          f"{'method':>10}{'T exact':>8}  {'verified':<8}")
    for label, design in (("1/(Ts+1)", SOFT), ("1/(Ts+1)^2", second), ("b in [2000, 3000]", gain)):
        for kb in (None, 20.0):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", KharitonovWarning)
                result, seconds = timed(1, lambda: synthesize(design, k_bound=kb))
            ok = (result.robustly_stable and check_design(result.design).robustly_stable
                  and monte_carlo(result.design, 20_000, seed=1).unstable == 0
                  and decay_rate(result.design) >= result.alpha)
            k = "[" + ", ".join(f"{v:.4g}" for v in result.k) + "]"
            T = "unbounded" if result.T is None else f"{result.T:.4g}"
            bound = "default" if kb is None else f"{kb:g}"
            print(f"{label:<22}{bound:>8}{seconds:8.2f}{k:>22}{T:>10}{result.T_design:10.4g}{result.decay_rate:8.4g}"
                  f"{result.damping_ratio:9.3g}{result.method:>10}{'yes' if result.T_exact else 'no':>8}  "
                  f"{'yes' if ok else 'NO':<8}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
