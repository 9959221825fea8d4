"""Gain margins with exact ranges only for the limiting elements (the default) against the full exact
set over all 32 GKT segments (``mode="exact"``), and the certificates they rest on."""

from __future__ import annotations

import functools
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude._errors import SpecError
from kharitonov_ude.analysis import _worstcase_certify as cert
from kharitonov_ude.analysis import _worstcase_gain as wc_gain
from kharitonov_ude.analysis import _worstcase_loop as wc_loop
from kharitonov_ude.analysis._worstcase import gain_margins, loop_worst_case, worst_case
from kharitonov_ude.spec._spec import load_spec

ROOT = Path(__file__).resolve().parents[1]

# shared/notes/families-math.md 5.3 / 5.4: C = 0.12 (3 + 0.6 s + 3 s^2)/(1.5 + 1.1 s + 2.2 s^2) around the
# note's interval plant; its upper margin 0.18315 / 0.12 is set inside a GKT segment (the vertices say more)
NOTE_012 = ([0.36, 0.072, 0.36], [1.5, 1.1, 2.2], [0.5, 1.5], [2, 2.3], [0.3, 1, 1.4, 1], [0.9, 2.1, 1.5, 1])


def piece_around_one(gain_set):
    return [(a, b) for a, b in gain_set if a < 1 and (b is None or b > 1)]


def assert_same_margins(fam, fast=None, full=None):
    fast = gain_margins(*fam) if fast is None else fast
    full = gain_margins(*fam, mode="exact") if full is None else full
    assert (fast.lower, fast.upper) == (full.lower, full.upper)
    if (full.lower, full.upper) == (1.0, 1.0):  # not robustly stable: both give the whole exact set
        assert fast.gain_set == full.gain_set
    else:
        assert list(fast.gain_set) == piece_around_one(full.gain_set)
        assert fast.checked and "limiting" in fast.method
    assert (fast.checked, fast.limiting) == (full.checked, full.limiting)
    return fast, full


@functools.lru_cache(maxsize=None)
def exact_margins(fam):
    return gain_margins(*(list(v) for v in fam), mode="exact")


def draw_loop(seed: int, max_degree: int):
    """A seeded random loop, robustly stable, closed-loop degree <= max_degree: PI/PID (Dc = s, special),
    lead-lag and second-order controllers (Dc not special: the segments can limit)."""
    rng = np.random.default_rng(seed)
    for _ in range(200):
        kind = int(rng.integers(4))
        if kind == 0:
            Nc, Dc = [rng.uniform(0.1, 2), 1.0], [0.0, 1.0]
        elif kind == 1:
            Nc, Dc = list(rng.uniform(0.2, 4, 3)), [0.0, 1.0]
        elif kind == 2:
            Nc, Dc = list(rng.uniform(0.2, 3, 2)), list(rng.uniform(0.2, 2, 2))
        else:
            Nc, Dc = list(rng.uniform(0.1, 3, 3)), list(rng.uniform(0.5, 2.5, 3))
        dd = int(rng.integers(1, max(2, max_degree - len(Dc) + 2)))
        if len(Dc) - 1 + dd > max_degree:
            continue
        dn = int(rng.integers(0, dd))
        Dp = np.real(np.poly(-rng.uniform(0.2, 3, dd)))[::-1] if rng.random() < 0.6 else rng.uniform(0.3, 3, dd + 1)
        Dp[-1] = 1.0
        Np = rng.uniform(0.3, 2, dn + 1)
        wd = rng.uniform(0, 0.4, dd + 1) * np.abs(Dp)
        wd[-1] = 0.0
        wn = rng.uniform(0, 0.4, dn + 1) * Np
        fam = (Nc, Dc, list(Np - wn), list(Np + wn), list(Dp - wd), list(Dp + wd))
        try:
            f = wc_loop.loop_family(*fam)
        except SpecError:
            continue
        if f.unstable_segment() is None:
            return fam
    raise AssertionError("no robustly stable random loop")


@settings(max_examples=8, deadline=None, derandomize=True)
@given(st.integers(0, 10**6))
def test_fast_margins_equal_the_full_exact_ones(seed):
    assert_same_margins(draw_loop(seed, 4))


@pytest.mark.slow  # the full exact path takes up to a second a loop at degree 6: run in CI (.ci/run)
@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 10**6))
def test_fast_margins_equal_the_full_exact_ones_up_to_degree_6(seed):
    assert_same_margins(draw_loop(seed, 6))


#: The package's loops: the examples with a fixed controller around an interval plant, and the benchmark's.
LOOP_SPECS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").glob("*.toml")
                    if "[fixed_controller]" in p.read_text(encoding="utf-8")) + ["benchmarks/pid-degree6.toml"]


def test_the_example_loops_are_found():
    assert len(LOOP_SPECS) >= 4 and all(load_spec(ROOT / p).loop is not None for p in LOOP_SPECS)


@pytest.mark.parametrize("path", LOOP_SPECS)
def test_example_loops(path):
    spec = load_spec(ROOT / path)
    fast, full = worst_case(spec.loop), worst_case(spec.loop, gain_margins="exact")
    assert_same_margins(wc_loop.loop_arrays(spec.loop), fast.gain, full.gain)
    a, b = fast.to_dict(), full.to_dict()
    for key in ("sensitivity_peak", "complementary_peak", "phase_margin", "gain_margin_lower", "gain_margin_upper"):
        assert a[key] == b[key]


def test_pid_degree6_hand_checked():
    # benchmarks/pid-degree6.toml: no factor below 1 destabilises (the closed loop s Dp + k Nc Np keeps
    # its roots in the left half plane as k -> 0: s Dp is Hurwitz but for the root 0, which moves to
    # -k Nc(0) Np(0) / Dp(0)); above, the vertex plant Np = K2 (both numerator coefficients high) over
    # its Dp vertex reaches the axis at k = 11.72197 (np.roots on it: a pair crosses there)
    loop = load_spec(ROOT / "benchmarks" / "pid-degree6.toml").loop
    gm = gain_margins(loop)
    assert gm.lower is None and gm.upper == pytest.approx(11.72197, abs=1e-5)
    Nc, Dc = np.array(loop.controller_num), np.array(loop.controller_den)
    Np, Dp = np.array(gm.limiting["upper"]["np"]), np.array(gm.limiting["upper"]["dp"])

    def max_re(k):
        p = np.polyadd(np.convolve(Dc, Dp)[::-1], k * np.convolve(Nc, Np)[::-1])
        return np.roots(p).real.max()

    assert max_re(gm.upper * (1 - 1e-6)) < 0 < max_re(gm.upper * (1 + 1e-6))


def test_segment_limited_margin_note_5_4():
    # the upper margin 0.18315 / 0.12 (note 5.3: the true set ends at 0.18315 for C, inside a segment)
    fast, full = assert_same_margins(NOTE_012)
    assert fast.upper == pytest.approx(0.18315 / 0.12, abs=1e-4)
    assert "and 1 segment(s)" in fast.method  # one segment decided by its exact range


@pytest.mark.parametrize("lie", ["nothing fails", "everything far", "the wrong side"])
def test_a_misleading_screening_cannot_change_the_margins(monkeypatch, lie):
    # The screening only picks what gets exact ranges: with estimates that point nowhere (or to the wrong
    # elements) the certificates fail for the true limiters, which are then added, and the margins stay.
    fams = (NOTE_012, wc_loop.loop_arrays(load_spec(ROOT / "benchmarks" / "pid-degree6.toml").loop))
    expected = [(fam, exact_margins(tuple(tuple(v) for v in fam))) for fam in fams]

    def lying(polys_list):
        n = len(polys_list)
        if lie == "nothing fails":
            return np.tile([0.0, math.inf], (n, 1))
        if lie == "everything far":
            return np.tile([1e-9, 1e9], (n, 1))
        return np.tile([0.999, 1.001], (n, 1))[::-1] * np.linspace(1, 1.5, n)[:, None]

    monkeypatch.setattr(wc_gain, "screen_margins", lying)
    for fam, full in expected:
        fast = gain_margins(*fam)
        assert (fast.lower, fast.upper) == (full.lower, full.upper)
        assert list(fast.gain_set) == piece_around_one(full.gain_set)


def test_bad_mode():
    loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])
    for call in (lambda: gain_margins(loop, mode="fast"), lambda: worst_case(loop, gain_margins="fast"),
                 lambda: loop_worst_case(loop, gain_margins=None)):
        with pytest.raises(SpecError) as err:
            call()
        assert err.value.field == "gain_margins" and "'limiting'" in str(err.value)


def test_robust_stability_by_the_vertex_lemma_agrees_with_every_segment_tested():
    # unstable_segment decides a segment whose controller multiplier is special (PI, PID: Dc = s) by its
    # ends; the plain exact segment test on every segment must give the same first failing segment
    from kharitonov_ude.analysis._worstcase_numeric import to_fraction
    from kharitonov_ude.stability._segments import segment_is_stable_exact

    def reference(f, k):
        seen = set()
        for idx, p0, p1 in f.exact_segments(k):
            key = (tuple(p0), tuple(p1))
            if key in seen or (tuple(p1), tuple(p0)) in seen:
                continue
            seen.add(key)
            if not segment_is_stable_exact(p0, p1):
                return idx
        return None

    checked = 0
    for seed in range(12):
        f = wc_loop.loop_family(*draw_loop(seed, 5))
        for k in (0.3, 1.0, 4.0, 25.0):
            kk = to_fraction(k)
            assert f.unstable_segment(kk) == reference(f, kk)
            checked += any(f.special_segments())
    assert checked  # some loops had special segments


# ----------------------------------------------------------------------------
# the certificates
# ----------------------------------------------------------------------------


def values_on_grid(G, n=41):
    t = np.linspace(0, 1, n)[:, None]
    l = np.linspace(0, 1, n)[None, :]
    return sum(float(c) * t**p * l**q for p, row in enumerate(G) for q, c in enumerate(row))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.lists(st.lists(st.integers(-20, 20), min_size=1, max_size=4), min_size=1, max_size=4), st.integers(0, 40))
def test_no_zero_proof_is_sound(G, shift):
    G = [list(r) for r in G]
    G[0][0] += shift  # often positive enough to be provable
    if cert.no_zero_on_unit_square(G):
        v = values_on_grid(G)
        assert (v > 0).all() or (v < 0).all()


def test_no_zero_proof_refuses_a_zero_inside():
    # (t - 1/2)^2 + (l - 1/3)^2 - 1e-4: a small circle of zeros inside the square, corners positive
    G = [[Fraction(1, 4) + Fraction(1, 9) - Fraction(1, 10**4), Fraction(-2, 3), 1], [-1], [1]]
    den = 36 * 10**4
    G = [[int(c * den) for c in r] for r in G]
    assert not cert.no_zero_on_unit_square(G, max_boxes=10**4)
    assert cert.no_zero_on_unit_square([[r + [0] * (3 - len(r)) for r in G][0][:1]])  # a positive constant


def test_hurwitz_on_box_against_sampled_roots():
    # every GKT segment of two loops over a gain box: where the certificate says Hurwitz, sampled members are
    rng = np.random.default_rng(3)
    for fam in (NOTE_012, wc_loop.loop_arrays(load_spec(ROOT / "benchmarks" / "pid-degree6.toml").loop)):
        f = wc_loop.loop_family(*fam)
        for start, step in wc_gain._gkt_segments(f)[::3]:
            polys = cert.segment_polynomials(start, step)
            for lo, hi in ((Fraction(1), Fraction(3, 2)), (Fraction(1, 2), Fraction(1)), (Fraction(1), Fraction(40))):
                if not cert.hurwitz_on_box(polys, lo, hi):
                    continue
                for k, l in zip(rng.uniform(float(lo), float(hi), 30), rng.uniform(0, 1, 30)):
                    c = [float(a[0] + k * a[1] + l * (b[0] + k * b[1])) for a, b in zip(start, step)]
                    assert np.roots(c[::-1]).real.max() < 0


def test_hurwitz_on_box_refuses_a_box_with_an_unstable_member():
    # 1 + (3 - k) s + s^2 + l s^2: Hurwitz exactly for k < 3
    F = Fraction
    polys = cert.segment_polynomials([[F(1), F(0)], [F(3), F(-1)], [F(1), F(0)]],
                                     [[F(0), F(0)], [F(0), F(0)], [F(1), F(0)]])
    assert cert.hurwitz_on_box(polys, F(1), F(299, 100))
    assert not cert.hurwitz_on_box(polys, F(1), F(301, 100))
    assert not cert.hurwitz_on_box(polys, F(1), None)
    assert cert.hurwitz_on_box(polys, F(0), F(1))
