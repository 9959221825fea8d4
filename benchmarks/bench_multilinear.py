"""A 4-parameter multilinear UDE family of plant order 3, decided by the mapping theorem, against a dense grid.

    python benchmarks/bench_multilinear.py [--repeats R] [--grid G]

The plant is the paper's servo (section 4.2, ``J theta'' + bs theta' + ks theta = torque``) behind an
uncertain first-order actuator lag: ``den(s, q) = (J s^2 + bs s + ks)(tau s + 1)``, ``q = (J, bs, ks, tau)``.
The UDE with ``Gf = 1/(T s + 1)`` (``Df = T s + 1``, ``Nf = 1``), the controller's model at the midpoint of
the box (``b0 = 1/(J tau)``, ``Pa = den(s, q_mid) / (J tau)_mid``, monic) and gains ``k = 0`` gives

    Pc = Df Pm - (Df - Nf) Pa + (Df - Nf) b0 den(s, q)

of degree 4, multilinear in q (the products J tau, bs tau, ks tau), leading coefficient
``T b0 J tau > 0``.  Pc is built with ParametricPolynomial arithmetic, then decided by
``check_multilinear`` (exact: float Routh/Bialas where confident, integers otherwise).

Cases (T in seconds):

* ``paper box``: J = 4e-4 +- 30 %, bs in [0, 0.01], ks in [0, 0.17] (the paper's box), tau in
  [1 ms, 100 ms], Pm = (s + 5)^3; T = 0.01 (certified; the limit, about 0.0145, is set by a vertex).
* ``near the edge``: bs in [0.005, 0.01], ks in [0.15, 0.17], Pm = (s^2 + 12 s + 400)(s + 5), where
  the worst member is inside the box: T = 0.09 and 0.092 (certified after subdivision) and T = 0.1
  (refuted by an exact member).

Baseline: ``--grid`` points per parameter (G^4 members), their coefficients by ``evaluate_batch``
and their roots as eigenvalues of batched companion matrices (numpy), the largest real part
over the grid.  A grid cannot certify anything and can miss a small unstable set; it is the
brute-force check, measured in the same run.  Each case is run ``--repeats`` times, the mapping
test and the grid interleaved; printed: medians, the ratio grid / mapping, the verdicts.  The
script exits 1 if a case takes 10 s or more, is undecided, or disagrees with the grid.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from fractions import Fraction as F
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from kharitonov_ude.analysis._mapping import check_multilinear  # noqa: E402
from kharitonov_ude.families._parametric import ParametricPolynomial  # noqa: E402
from kharitonov_ude.spec._expr import parse_polynomial  # noqa: E402

NAMES = ("J", "bs", "ks", "tau")
J0 = F("4e-4")  # the paper's total inertia, kg m^2
PAPER_BOX = {"J": (J0 * F("0.7"), J0 * F("1.3")), "bs": (F(0), F("0.01")), "ks": (F(0), F("0.17")),
             "tau": (F("1e-3"), F("0.1"))}
EDGE_BOX = {**PAPER_BOX, "bs": (F("0.005"), F("0.01")), "ks": (F("0.15"), F("0.17"))}
CASES = [
    ("paper box", PAPER_BOX, "(s + 5)^3", F("0.01")),
    ("near the edge", EDGE_BOX, "(s^2 + 12 s + 400)(s + 5)", F("0.09")),
    ("near the edge", EDGE_BOX, "(s^2 + 12 s + 400)(s + 5)", F("0.092")),
    ("near the edge", EDGE_BOX, "(s^2 + 12 s + 400)(s + 5)", F("0.1")),
]
LIMIT_SECONDS = 10.0


def closed_loop(box: dict, reference: str, T: F) -> ParametricPolynomial:
    den = parse_polynomial("(J s^2 + bs s + ks)(tau s + 1)", NAMES, "plant.den")
    mid = {n: (lo + hi) / 2 for n, (lo, hi) in box.items()}
    at_mid = den.evaluate(mid)
    b0 = 1 / at_mid[-1]
    Pa = ParametricPolynomial.from_coefficients([c * b0 for c in at_mid])
    Pm = parse_polynomial(reference, (), "reference.pm")
    s = ParametricPolynomial.symbols(())[0]
    Df, Nf = T * s + 1, 1
    return Df * Pm - (Df - Nf) * Pa + (Df - Nf) * b0 * den


def grid_max_real(p: ParametricPolynomial, box: dict, g: int) -> float:
    axes = [np.linspace(float(box[n][0]), float(box[n][1]), g) for n in p.names]
    Q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
    worst = -np.inf
    for start in range(0, len(Q), 50_000):
        C = p.evaluate_batch(Q[start : start + 50_000])
        m = C.shape[1] - 1
        comp = np.zeros((len(C), m, m))
        comp[:, 1:, :-1] = np.eye(m - 1)
        comp[:, :, -1] = -C[:, :-1] / C[:, -1:]
        worst = max(worst, float(np.linalg.eigvals(comp).real.max()))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--grid", type=int, default=20, help="grid points per parameter (G^4 members)")
    args = ap.parse_args(argv)
    failed = False
    print(f"{'case':14} {'T':>6} {'verdict':>8} {'boxes':>5} {'mapping':>10} {'grid':>9} {'grid/map':>9}  grid max Re")
    for label, box, reference, T in CASES:
        p = closed_loop(box, reference, T)
        assert p.dependence == "multilinear" and p.degree == 4
        t_map, t_grid = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            r = check_multilinear(p, box)
            t_map.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            worst = grid_max_real(p, box, args.grid)
            t_grid.append(time.perf_counter() - t0)
        ratios = [g / m for g, m in zip(t_grid, t_map)]
        verdict = {True: "stable", False: "UNSTABLE", None: "undecided"}[r.robustly_stable]
        print(
            f"{label:14} {float(T):6.3g} {verdict:>8} {r.boxes:5d} {statistics.median(t_map) * 1e3:8.1f}ms "
            f"{statistics.median(t_grid):8.2f}s {statistics.median(ratios):9.0f}  {worst:+.3e}"
        )
        if r.counterexample is not None:
            q = ", ".join(f"{k} = {float(v):.6g}" for k, v in r.counterexample.items())
            roots = np.roots([float(c) for c in r.counterexample_coefficients][::-1])
            print(f"{'':14} counterexample {q}; numpy roots max Re = {roots.real.max():+.3e}")
            failed |= not roots.real.max() > -1e-9
        failed |= r.robustly_stable is None or max(t_map) >= LIMIT_SECONDS
        failed |= r.robustly_stable is True and worst >= 0  # a certified family with an unstable grid point
    print(f"median of {args.repeats} runs; grid {args.grid}^4 = {args.grid ** 4} members; limit {LIMIT_SECONDS:g} s per decision")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
