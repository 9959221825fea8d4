"""Worst case in frequency (exact value sets, certified search) against a brute force, in the same run.

    python benchmarks/bench_worstcase.py [--repeats R] [--members M] [--grid G] [--nmax N]

For each closed-loop degree N = 2..--nmax two seeded random families, robustly stable, are analysed:

* a fixed loop: a PI controller ``(kp + ki/s)`` around an interval plant ``Np/Dp`` (Dp of degree
  N - 1, coefficients +-5..20 %): row ``loop`` times ``loop_worst_case`` (sensitivity and
  complementary peaks, gain margins, phase margin, robust stability, all at once), row ``peaks``
  ``sensitivity_peak`` plus ``complementary_peak``; both against the baseline ``max |S|, max |T|``
  over ``--members`` sampled members (all box corners of ``Np`` and ``Dp`` paired, then random
  interior points) on ``--grid`` log-spaced frequencies;
* a UDE loop with ``Gf = 1/(Ts + 1)`` (``Pc`` of degree N, ``r`` in an interval):
  ``disturbance_peak`` against the same kind of baseline for ``|Y/D|``.

Each is timed ``--repeats`` times, exact and baseline interleaved (load on a shared machine hits
both alike); printed are the medians, the ratio baseline / exact, and how far below the exact
peak the baseline lands (it samples members, so it can only be below).  The script exits 1 if a
baseline value exceeds the exact one (beyond 1e-9 relative).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kharitonov_ude.analysis._worstcase import (
    complementary_peak,
    disturbance_peak,
    loop_worst_case,
    sensitivity_peak,
)


def loop_family(N: int):
    for seed in range(200):
        rng = np.random.default_rng([N, seed])
        Dp = np.real(np.poly(-rng.uniform(0.3, 3.0, N - 1)))[::-1]
        Np = np.array([1.0, rng.uniform(0, 0.3)]) if N >= 3 else np.array([1.0])
        w = rng.uniform(0.05, 0.2)
        spread = w * np.r_[np.ones(N - 1), 0.0]
        fam = ([rng.uniform(0.2, 2.0), 1.0], [0.0, 1.0], Np * (1 - w), Np * (1 + w), Dp * (1 - spread), Dp * (1 + spread))
        if loop_worst_case(*fam).robustly_stable:
            return fam
    raise RuntimeError(f"no robustly stable loop of degree {N}")


def ude_family(N: int):
    n = N - 1
    for seed in range(200):
        rng = np.random.default_rng([N, seed, 1])
        pmk = np.real(np.poly(-rng.uniform(0.5, 3.0, n)))[::-1]
        T = rng.uniform(0.02, 0.3)
        F2 = np.array([0.0, T])  # Df - Nf for Gf = 1/(Ts + 1)
        F0 = np.convolve([1.0, T], pmk)  # Df (Pm + Pk) - (Df - Nf) Pa with Pa = 0
        centre = np.r_[rng.uniform(-0.5, 0.5, n) * pmk[:n], 1.0]
        width = np.r_[rng.uniform(0.05, 0.3, n) * np.abs(pmk[:n]), 0.0]
        r1 = rng.uniform(0.7, 1.0)
        fam = (F0, F2, centre - width, centre + width, r1, r1 * 1.3)
        if disturbance_peak(*fam).robustly_stable:
            return fam
    raise RuntimeError(f"no robustly stable UDE family of degree {N}")


def samples(lo, hi, rng, count):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = len(lo)
    corners = np.array([[hi[i] if (m >> i) & 1 else lo[i] for i in range(d)] for m in range(2**d)])
    return np.concatenate([corners, rng.uniform(lo, hi, (max(0, count - len(corners)), d))])


def pv(c, s):
    return np.polyval(np.asarray(c, float)[::-1], s)


def loop_baseline(fam, members: int, grid: int):
    Nc, Dc, npl, npu, dpl, dpu = fam
    rng = np.random.default_rng(0)
    k = max(2, int(np.sqrt(members)))
    N, D = samples(npl, npu, rng, k), samples(dpl, dpu, rng, k)
    s = 1j * np.geomspace(1e-3, 1e3, grid)
    A = pv(Nc, s) * np.array([pv(n, s) for n in N])
    B = pv(Dc, s) * np.array([pv(d, s) for d in D])
    S = T = 0.0
    for a in A:  # every Np sample with every Dp sample
        den = a[None, :] + B
        S = max(S, float(np.abs(B / den).max()))
        T = max(T, float(np.abs(a[None, :] / den).max()))
    return S, T


def ude_baseline(fam, members: int, grid: int):
    F0, F2, pl, pu, r1, r2 = fam
    rng = np.random.default_rng(0)
    P = samples(pl, pu, rng, max(2, members // 4))
    s = 1j * np.geomspace(1e-3, 1e3, grid)
    F0v, F2v = pv(F0, s), pv(F2, s)
    Pv = np.array([pv(p, s) for p in P])
    best = 0.0
    for r in np.linspace(r1, r2, 4):
        best = max(best, float(np.abs(r * F2v / (F0v + r * F2v * Pv)).max()))
    return best


def timed(fn, *args):
    t = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t, out


def both_peaks(*fam):
    return sensitivity_peak(*fam), complementary_peak(*fam)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--members", type=int, default=2000)
    ap.add_argument("--grid", type=int, default=5000)
    ap.add_argument("--nmax", type=int, default=6)
    args = ap.parse_args()
    bad = False
    print(f"medians of {args.repeats} runs; baseline: ~{args.members} members x {args.grid} frequencies")
    print(f"{'kind':6} {'N':>2} {'exact [s]':>10} {'baseline [s]':>13} {'ratio':>7}  {'peak (exact)':>14} {'baseline/exact':>15}")
    for N in range(2, args.nmax + 1):
        for kind in ("loop", "peaks", "ude"):
            fam = ude_family(N) if kind == "ude" else loop_family(N)
            te, tb = [], []
            for _ in range(args.repeats):
                if kind == "loop":
                    t1, res = timed(loop_worst_case, *fam)
                    t2, base = timed(loop_baseline, fam, args.members, args.grid)
                    exact = (res.sensitivity.peak, res.complementary.peak)
                elif kind == "peaks":
                    t1, res = timed(both_peaks, *fam)
                    t2, base = timed(loop_baseline, fam, args.members, args.grid)
                    exact = (res[0].peak, res[1].peak)
                else:
                    t1, res = timed(disturbance_peak, *fam)
                    t2, b = timed(ude_baseline, fam, args.members, args.grid)
                    exact, base = (res.peak,), (b,)
                te.append(t1)
                tb.append(t2)
            me, mb = statistics.median(te), statistics.median(tb)
            rel = [b / e for b, e in zip(base, exact)]
            bad |= any(r > 1 + 1e-9 for r in rel)
            label = {"loop": "all figures: S, T, gain and phase margins", "peaks": "S and T only", "ude": "Y/D"}[kind]
            print(
                f"{kind:6} {N:2d} {me:10.4f} {mb:13.4f} {mb / me:7.1f}  "
                f"{', '.join(f'{e:.6g}' for e in exact):>14} {', '.join(f'{r:.6f}' for r in rel):>15}  ({label})"
            )
    if bad:
        print("FAIL: a sampled member exceeds the exact peak")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
