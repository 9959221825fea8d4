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

Then the degree-6 PID loop of ``benchmarks/pid-degree6.toml`` (``--pid``, the ``--worst-case`` of the
command line): ``worst_case`` as it runs by default (gain margins with exact ranges only for the
limiting vertices and segments, ``gain_margins="limiting"``) and with the full exact gain set
(``gain_margins="exact"``, the computation before the fast path), beside a fixed numpy workload (20
calls of ``np.linalg.eigvals`` on one seeded batch of 200 6x6 matrices) timed in the same run, all
interleaved.  Printed: the medians, the ratio to the workload (comparable across machines and loads)
and new vs old.  Checked (exit 1 otherwise): every figure of the fast run equals the exact run's
(peaks, phase margin, both gain margins, bit for bit; the fast ``gain_set`` is the exact set's piece
around ``k = 1``), the peaks are not below the sampled members' ``max |S|``, ``max |T|``, and the upper
gain margin is not above a brute force: the smallest ``k > 1`` at which one of the sampled members
(every vertex, 65 points on each of the 32 GKT segments, random interior points) has a root on the
imaginary axis, found from the real roots ``w`` of ``Im(Dc Dp(jw) conj(Nc Np(jw)))``, and likewise
for the lower margin; the brute force can only be larger (it samples members).  ``--target`` (default
0.2 s) is the median the fast run must stay under (exit 1 otherwise; ``--no-target`` to skip).
"""

from __future__ import annotations

import argparse
import math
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
    loop_arrays,
    loop_worst_case,
    sensitivity_peak,
    worst_case,
)
from kharitonov_ude.analysis._worstcase_numeric import LOOP_SEGMENTS, kharitonov_corners
from kharitonov_ude.spec._spec import load_spec

PID_SPEC = ROOT / "benchmarks" / "pid-degree6.toml"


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


def numpy_workload() -> None:
    """A fixed amount of numpy work: the unit the timings are divided by."""
    batch = np.random.default_rng(0).standard_normal((200, 6, 6))
    for _ in range(20):
        np.linalg.eigvals(batch)


def gain_members(fam, rng, interior: int = 200):
    """``(A, B)`` coefficient rows (``Nc Np`` and ``Dc Dp``, padded) of sampled members: the vertices,
    65 points on each GKT segment, random interior points of the box."""
    Nc, Dc, npl, npu, dpl, dpu = (np.asarray(v, float) for v in fam)
    NK, DK = kharitonov_corners(npl, npu), kharitonov_corners(dpl, dpu)
    pairs = [(n, d) for n in NK for d in DK]
    for na, nb, da, db in LOOP_SEGMENTS:
        for l in np.linspace(0, 1, 65):
            pairs.append((NK[na] + l * (NK[nb] - NK[na]), DK[da] + l * (DK[db] - DK[da])))
    for _ in range(interior):
        pairs.append((rng.uniform(npl, npu), rng.uniform(dpl, dpu)))
    m = len(np.convolve(Dc, dpl))
    A = np.array([np.pad(np.convolve(Nc, n), (0, m - len(Nc) - len(n) + 1)) for n, _ in pairs])
    B = np.array([np.convolve(Dc, d) for _, d in pairs])
    return A, B


def brute_gain_margins(fam, rng):
    """The largest ``k < 1`` and smallest ``k > 1`` at which a sampled member ``B + k A`` has a root on
    the imaginary axis (``None`` when none is seen): ``c_0``, ``c_m`` or ``B(jw) + k A(jw) = 0``."""
    A, B = gain_members(fam, rng)
    lower, upper = 0.0, math.inf
    for a, b in zip(A, B):
        ks = []
        for i in (0, len(a) - 1):
            if a[i] != 0:
                ks.append(-b[i] / a[i])
        # Im(B(jw) conj A(jw)) as a polynomial in w (lowest first); B + k A = 0 at w needs k = -B/A real
        jw = np.array([1j**i for i in range(len(a))])
        im = np.imag(np.polynomial.polynomial.polymul(b * jw, np.conj(a * jw)))
        if np.any(im):
            for w in np.polynomial.polynomial.polyroots(np.trim_zeros(im, "b")):
                if abs(w.imag) < 1e-9 * max(1.0, abs(w)) and w.real > 0:
                    x = 1j * w.real
                    den = np.polyval(a[::-1], x)
                    if abs(den) > 0:
                        ks.append(float(np.real(-np.polyval(b[::-1], x) / den)))
        for k in ks:
            if 1 < k < upper:
                upper = k
            if lower < k < 1:
                lower = k
    return (None if lower == 0 else lower), (None if math.isinf(upper) else upper)


def pid_section(repeats: int, members: int, grid: int, target: float | None) -> bool:
    """Time the degree-6 PID loop's worst_case (fast and exact gain margins) beside the numpy workload;
    check the figures.  Returns True when something failed."""
    loop = load_spec(PID_SPEC).loop
    fam = loop_arrays(loop)
    tw, tf, te = [], [], []
    worst_case(loop)  # warm the imports
    for _ in range(repeats):
        t, _ = timed(numpy_workload)
        tw.append(t)
        t, fast = timed(lambda: worst_case(loop))
        tf.append(t)
        t, full = timed(lambda: worst_case(loop, gain_margins="exact"))
        te.append(t)
    mw, mf, me = (statistics.median(v) for v in (tw, tf, te))
    print(f"\ndegree-6 PID loop ({PID_SPEC.relative_to(ROOT)}), medians of {repeats} runs, interleaved:")
    print(f"  numpy workload (20 x eigvals of 200 6x6)   {mw * 1e3:8.1f} ms   = 1.00 workload")
    print(f"  worst_case, gain_margins='limiting' (new) {mf * 1e3:8.1f} ms   = {mf / mw:5.2f} workload")
    print(f"  worst_case, gain_margins='exact'    (old) {me * 1e3:8.1f} ms   = {me / mw:5.2f} workload")
    print(f"  old / new: {me / mf:.1f}x")
    bad = False
    a, b = fast.to_dict(), full.to_dict()
    for key in ("sensitivity_peak", "complementary_peak", "phase_margin", "gain_margin_lower", "gain_margin_upper"):
        same = a[key] == b[key]
        bad |= not same
        print(f"  {key:20} new {a[key]!r:24} old {b[key]!r:24} {'equal' if same else 'DIFFERENT'}")
    piece = [iv for iv in full.gain.gain_set if iv[0] < 1 and (iv[1] is None or iv[1] > 1)]
    same_piece = list(fast.gain.gain_set) == piece
    bad |= not same_piece
    print(f"  gain_set (new) {list(fast.gain.gain_set)} = the piece around k = 1 of the exact set {list(full.gain.gain_set)}: "
          f"{'yes' if same_piece else 'NO'}")
    S, T = loop_baseline(fam, members, grid)
    lo, hi = brute_gain_margins(fam, np.random.default_rng(1))
    checks = [
        ("sensitivity peak >= sampled max |S|", fast.sensitivity.peak >= S * (1 - 1e-9), f"{fast.sensitivity.peak:.9g} vs {S:.9g}"),
        ("complementary peak >= sampled max |T|", fast.complementary.peak >= T * (1 - 1e-9), f"{fast.complementary.peak:.9g} vs {T:.9g}"),
    ]
    up, low = fast.gain.upper, fast.gain.lower
    checks.append(("upper gain margin <= brute force", (hi is None) if up is None else (hi is not None and up <= hi * (1 + 1e-9)),
                   f"{up!r} vs {hi!r}"))
    checks.append(("lower gain margin >= brute force", (lo is None) if low is None else (lo is not None and low >= lo * (1 - 1e-9)),
                   f"{low!r} vs {lo!r}"))
    for name, ok, detail in checks:
        bad |= not ok
        print(f"  {name:40} {'ok' if ok else 'FAIL'} ({detail})")
    if target is not None:
        ok = mf <= target
        bad |= not ok
        print(f"  target: new median {mf * 1e3:.1f} ms <= {target * 1e3:.0f} ms: {'ok' if ok else 'FAIL'}")
    return bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--members", type=int, default=2000)
    ap.add_argument("--grid", type=int, default=5000)
    ap.add_argument("--nmax", type=int, default=6)
    ap.add_argument("--pid-only", action="store_true", help="only the degree-6 PID section")
    ap.add_argument("--target", type=float, default=0.2, help="median (s) the fast PID worst case must stay under")
    ap.add_argument("--no-target", action="store_true", help="do not check --target (a slow or loaded machine)")
    args = ap.parse_args()
    bad = False
    if args.pid_only:
        bad = pid_section(args.repeats, args.members, args.grid, None if args.no_target else args.target)
        print("FAIL" if bad else "all checks passed")
        return 1 if bad else 0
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
    bad |= pid_section(args.repeats, args.members, args.grid, None if args.no_target else args.target)
    print("FAIL" if bad else "all checks passed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
