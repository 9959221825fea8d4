"""Performance of kharitonov_ude against baselines measured in the same run.

    python benchmarks/bench_performance.py [--quick] [--repeats R]

Prints, for each target of issue 7, the figure, its baseline and the ratio: the median over
``--repeats`` runs (interleaved, so that load on a shared machine hits both sides alike) and the
spread (min..max of the per-run ratios).  Everything runs on one core: BLAS threads are pinned
to 1 before numpy is imported, so "per second" means per second per core.

1. Monte-Carlo verdicts, degree 3..11: ``is_hurwitz_batch`` on an (N, m+1) stack against batched
   companion-matrix ``np.linalg.eigvals`` on the (N, m, m) stack and a per-sample ``np.roots``
   loop; the verdicts are compared member by member.  Also the whole ``monte_carlo`` (draws,
   verdicts) in samples per second.
2. ``kharitonov-check --example servo --samples 20000000``: wall time and peak memory.
3. The same Monte Carlo on ``dask="local"`` (2 workers) against in-process: same answer.
4. Start-up: ``python -m kharitonov_ude --example servo`` against ``python -c "import numpy"``.
5. The vertex verdict of one design (``check_design``) and ``--t-range`` for n = 10 if the CLI
   has it.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kharitonov_ude import (  # noqa: E402
    IntervalPolynomial,
    check_design,
    check_interval_polynomial,
    example,
    is_hurwitz_batch,
    monte_carlo,
    root_counts_exact,
    sample_members,
)

ENV = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def median_spread(values):
    v = np.asarray(values, dtype=float)
    return float(np.median(v)), float(v.min()), float(v.max())


def fmt_ratio(ratios) -> str:
    med, lo, hi = median_spread(ratios)
    return f"{med:8.1f}x  (spread {lo:.1f}..{hi:.1f})"


def timed(func):
    t = time.perf_counter()
    out = func()
    return time.perf_counter() - t, out


# ---------------------------------------------------------------------------- baselines


def eig_verdicts(c: np.ndarray) -> np.ndarray:
    """What a numpy user writes: companion matrices (N, m, m), batched eigvals, all Re < 0."""
    m = c.shape[1] - 1
    comp = np.zeros((c.shape[0], m, m))
    comp[:, 1:, :-1] = np.eye(m - 1)
    comp[:, :, -1] = -c[:, :-1] / c[:, -1:]
    return np.all(np.linalg.eigvals(comp).real < 0, axis=1)


def roots_verdicts(c: np.ndarray) -> np.ndarray:
    """A per-sample np.roots loop."""
    return np.array([bool(np.all(np.roots(row[::-1]).real < 0)) for row in c])


# ---------------------------------------------------------------------------- 1. verdicts


def family(m: int, target_stable: float = 0.5) -> tuple[IntervalPolynomial, float]:
    """A box ``base * [1 - w, 1 + w]`` around a Hurwitz polynomial of degree m, with w chosen so
    that about ``target_stable`` of its members are Hurwitz (as far as w < 0.95 allows)."""
    rng = np.random.default_rng(m)
    k = m // 2
    roots = list(-rng.uniform(0.5, 2.0, m - 2 * k))
    for _ in range(k):
        re, im = -rng.uniform(0.3, 1.5), rng.uniform(0.5, 2.0)
        roots += [complex(re, im), complex(re, -im)]
    base = np.real(np.polynomial.polynomial.polyfromroots(roots))
    base = base / base[-1]

    def box(w):
        return IntervalPolynomial(tuple(base * (1 - w)), tuple(base * (1 + w)))

    def stable_fraction(w):
        return is_hurwitz_batch(sample_members(box(w), 4000, seed=1)).mean()

    lo, hi = 0.0, 0.95
    if stable_fraction(hi) < target_stable:
        for _ in range(20):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if stable_fraction(mid) > target_stable else (lo, mid)
    return box(hi), hi


def bench_verdicts(degrees, repeats: int, n_routh: int, n_eig: int, n_roots: int, n_mc: int) -> dict:
    print("1. Monte-Carlo verdicts: batched Routh vs batched companion eigvals vs np.roots loop")
    print(f"   (per-sample times; Routh on {n_routh} members, eigvals on {n_eig}, np.roots on {n_roots};"
          f" monte_carlo of {n_mc} draws; {repeats} runs each)")
    head = (f"   {'m':>2} {'width':>5} {'stable':>6} {'Routh ns':>9} {'eig ns':>8} {'roots ns':>9}"
            f"   {'eig / Routh':<28}{'roots / Routh':<28}{'MC Ms/s/core':>12}  same verdicts")
    print(head)
    summary = {}
    for m in degrees:
        fam, w = family(m)
        c = sample_members(fam, n_routh, seed=2)
        routh_v = is_hurwitz_batch(c)
        eig_v = eig_verdicts(c[:n_eig])
        roots_v = roots_verdicts(c[:n_roots])
        mismatch_eig = int(np.sum(routh_v[:n_eig] != eig_v))
        mismatch_roots = int(np.sum(routh_v[:n_roots] != roots_v))
        # a disagreement is settled by the exact test on the rationals the floats represent
        for i in np.flatnonzero(routh_v[:n_eig] != eig_v):
            assert routh_v[i] == (root_counts_exact(c[i].tolist())[0] == m)
        t_routh, t_eig, t_roots, t_mc = [], [], [], []
        for _ in range(repeats):
            t_routh.append(timed(lambda: is_hurwitz_batch(c))[0] / n_routh)
            t_eig.append(timed(lambda: eig_verdicts(c[:n_eig]))[0] / n_eig)
            t_roots.append(timed(lambda: roots_verdicts(c[:n_roots]))[0] / n_roots)
            t_mc.append(timed(lambda: monte_carlo(fam, n_mc, seed=3, include_corners=False))[0] / n_mc)
        r_eig = np.array(t_eig) / np.array(t_routh)
        r_roots = np.array(t_roots) / np.array(t_routh)
        mc_rate = 1e-6 / np.median(t_mc)
        same = "yes" if mismatch_eig == mismatch_roots == 0 else f"eig {mismatch_eig}, roots {mismatch_roots} differ"
        print(f"   {m:>2} {w:5.2f} {routh_v.mean():6.2f} {np.median(t_routh) * 1e9:9.1f} {np.median(t_eig) * 1e9:8.0f}"
              f" {np.median(t_roots) * 1e9:9.0f}   {fmt_ratio(r_eig):<28}{fmt_ratio(r_roots):<28}{mc_rate:12.1f}  {same}")
        summary[m] = (np.median(r_eig), np.median(r_roots), 1 / np.median(t_routh), mc_rate)
    worst_eig = min(v[0] for v in summary.values())
    worst_roots = min(v[1] for v in summary.values())
    print(f"   worst median ratio over degrees {degrees[0]}..{degrees[-1]}: {worst_eig:.1f}x vs eigvals"
          f" (target >= 20x), {worst_roots:.0f}x vs np.roots (target >= 100x)")
    rates = [v[2] for v in summary.values()]
    print(f"   Routh verdicts per second per core: {min(rates) / 1e6:.1f} M .. {max(rates) / 1e6:.1f} M")
    return summary


# ---------------------------------------------------------------------------- 2. memory


def run_cli(args, repeats=1):
    """Median wall time, the last run's peak RSS (MiB) and stdout of ``python -m kharitonov_ude ...``."""
    times, peak, out = [], 0.0, ""
    for _ in range(repeats):
        script = (
            "import resource, runpy, sys\n"
            f"sys.argv = ['kharitonov-check'] + {list(args)!r}\n"
            "try:\n"
            "    runpy.run_module('kharitonov_ude', run_name='__main__')\n"
            "except SystemExit:\n"
            "    pass\n"
            "print('PEAK_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n"
        )
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=ENV, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        out = proc.stdout
        kb = [int(line.split()[1]) for line in proc.stderr.splitlines() if line.startswith("PEAK_KB")]
        peak = kb[-1] / 1024 if kb else float("nan")
    return float(np.median(times)), min(times), max(times), peak, out


def bench_memory(samples: int, repeats: int) -> None:
    print(f"\n2. kharitonov-check --example NAME --samples {samples} (in-process, one core)")
    for name in ("servo", "bck-6.1"):
        med, lo, hi, peak, out = run_cli(["--example", name, "--samples", str(samples)], repeats)
        line = next((ln for ln in out.splitlines() if ln.startswith("monte carlo")), "?")
        print(f"   {name:<8} wall {med:6.2f} s (spread {lo:.2f}..{hi:.2f}), {samples / med / 1e6:5.1f} M samples/s,"
              f" peak RSS {peak:6.1f} MiB (target < 1024)")
        print(f"            {line}")


# ---------------------------------------------------------------------------- 3. dask


def bench_dask(samples: int) -> None:
    print(f"\n3. monte_carlo(..., dask='local') (LocalCluster, 2 worker processes) vs in-process, {samples} samples")
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("   dask.distributed not installed: skipped")
        return
    target = example("bck-6.1")
    t_here, here = timed(lambda: monte_carlo(target, samples, seed=7))
    t_dask, there = timed(lambda: monte_carlo(target, samples, seed=7, dask="local"))
    print(f"   in-process {t_here:6.2f} s; dask 'local' {t_dask:6.2f} s including cluster start-up;"
          f" identical result: {'yes' if here == there else 'NO'} ({here.samples} tested, {here.unstable} unstable)")


# ---------------------------------------------------------------------------- 4. start-up


def bench_startup(repeats: int) -> None:
    print(f"\n4. start-up: python -m kharitonov_ude --example servo vs python -c 'import numpy' ({repeats} runs)")
    base, ours = [], []
    for _ in range(repeats):
        for cmd, store in (([sys.executable, "-c", "import numpy"], base),
                           ([sys.executable, "-m", "kharitonov_ude", "--example", "servo"], ours)):
            t = time.perf_counter()
            subprocess.run(cmd, cwd=ROOT, env=ENV, capture_output=True, check=False)
            store.append(time.perf_counter() - t)
    ratios = np.array(ours) / np.array(base)
    print(f"   import numpy {np.median(base) * 1e3:6.1f} ms, kharitonov-check {np.median(ours) * 1e3:6.1f} ms:"
          f" {fmt_ratio(ratios)} (target <= 3x)")


# ---------------------------------------------------------------------------- 5. exact work


def per_call(func, number: int, repeats: int):
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(number):
            func()
        runs.append((time.perf_counter() - t) / number)
    return median_spread(runs)


def bench_exact(repeats: int, baseline_gcd: bool) -> None:
    print(f"\n5. exact work ({repeats} runs)")
    servo = example("servo")
    polys = np.array(list(servo.vertex_polynomials().values()))
    fam = example("bck-6.1")
    for label, func in (
        ("check_design(example('servo'))", lambda: check_design(servo)),
        ("check_interval_polynomial(bck-6.1)", lambda: check_interval_polynomial(fam)),
        ("is_hurwitz_batch(4 vertex polynomials)", lambda: is_hurwitz_batch(polys)),
        ("np.roots of the 4 vertex polynomials (baseline)", lambda: [np.roots(p[::-1]) for p in polys]),
    ):
        med, lo, hi = per_call(func, 500, repeats)
        print(f"   {label:<48} {med * 1e6:8.1f} us  (spread {lo * 1e6:.1f}..{hi * 1e6:.1f})")
    n10 = design_n10()
    help_text = subprocess.run([sys.executable, "-m", "kharitonov_ude", "--help"], cwd=ROOT, env=ENV,
                               capture_output=True, text=True).stdout
    if "--t-range" in help_text:
        spec = ROOT / "benchmarks" / "_n10.toml"
        spec.write_text(n10_toml())
        try:
            med, lo, hi, _, _ = run_cli([str(spec), "--t-range"], repeats)
            print(f"   kharitonov-check n10.toml --t-range (with start-up)  {med:8.3f} s   (spread {lo:.3f}..{hi:.3f})")
        finally:
            spec.unlink()
    else:
        print("   --t-range: not in this CLI yet (branch issue-3 has the API only); the API call it will make:")
    try:
        from kharitonov_ude import admissible_T
    except ImportError:
        print("   admissible_T: not available")
        return
    from kharitonov_ude.exact import _exactpoly

    med, lo, hi = per_call(lambda: admissible_T(n10), 1, repeats)
    result = admissible_T(n10)
    print(f"   admissible_T(n = 10 design)                      {med * 1e3:8.1f} ms  (spread {lo * 1e3:.1f}..{hi * 1e3:.1f});"
          f" T_max = {result.T_max:.6g}")
    if baseline_gcd:
        # Baseline: the exact gcd by Euclid on Fractions only (before the modular coprimality certificate).
        certificate = _exactpoly.coprime_mod_p
        _exactpoly.coprime_mod_p = lambda a, b: False
        try:
            t, slow = timed(lambda: admissible_T(n10))
        finally:
            _exactpoly.coprime_mod_p = certificate
        same = "same" if (slow.T_max, slow.intervals) == (result.T_max, result.intervals) else "DIFFERENT"
        print(f"   ... with the Fraction-only gcd (baseline, 1 run)   {t * 1e3:8.1f} ms: {t / med:.0f}x slower, {same} answer")


def design_n10():
    """n = 10: reference model with poles -1.0 .. -1.9, plant box f in [-am/2, am/2], k = 0."""
    from kharitonov_ude import IntervalPlant, ReferenceModel, UDEDesign

    am = np.real(np.polynomial.polynomial.polyfromroots([-1.0 - 0.1 * i for i in range(10)]))[:-1]
    plant = IntervalPlant([0.0] * 10, tuple(-0.5 * am), tuple(0.5 * am), 1.0)
    return UDEDesign(plant, ReferenceModel(tuple(am), 1.0), None, 0.01)


def n10_toml() -> str:
    d = design_n10()
    return (f"[plant]\na = {list(d.plant.a)}\nf_lower = {list(d.plant.f_lower)}\nf_upper = {list(d.plant.f_upper)}\n"
            f"b = 1.0\n[reference]\nam = {list(d.reference.am)}\nbm = 1.0\n[controller]\nT = 0.01\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per measurement (default 5)")
    parser.add_argument("--quick", action="store_true", help="smaller sizes and 3 degrees, for a smoke run")
    args = parser.parse_args(argv)
    print(f"kharitonov_ude benchmark: numpy {np.__version__}, python {sys.version.split()[0]}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}; medians of {args.repeats} runs")
    if args.quick:
        bench_verdicts([3, 7, 11], args.repeats, 1 << 14, 2000, 300, 1 << 17)
        bench_memory(2_000_000, 1)
        bench_dask(500_000)
        bench_startup(args.repeats)
        bench_exact(args.repeats, baseline_gcd=False)
    else:
        bench_verdicts(list(range(3, 12)), args.repeats, 1 << 16, 8192, 1000, 1 << 20)
        bench_memory(20_000_000, 3)
        bench_dask(5_000_000)
        bench_startup(max(args.repeats, 7))
        bench_exact(args.repeats, baseline_gcd=True)
    usage = resource.getrusage(resource.RUSAGE_SELF)
    print(f"\n(benchmark process peak RSS {usage.ru_maxrss / 1024:.0f} MiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
