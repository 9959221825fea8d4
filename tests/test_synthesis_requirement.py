"""The set of ``T`` where the synthesis's requirement holds may have holes (issue 18, item 4).

The servo in physical parameters of issue 18 (``J`` in ``[0.8e-3, 1.2e-3]``,
``b`` in ``[0, 0.02]``, a spring ``k`` in ``[-0.1, 0.1]`` that may push,
``Pm = (s + 10)^2``, default decay rate 5): at the high-gain design
``k = (1000, -6.2168)`` the decay rate 5 holds for small ``T`` and again in a
thin band near ``T = 0.18``, not in between.  The synthesis used to report
"T sup = 0.1819, certified at T = 0.1818" with nothing said about the hole
(the back-off ``T / 1.1`` fell into it and was skipped without a word).

Checked here independently of the package's exact set: the exact decay test
:func:`kharitonov_ude.decays_faster_than` (Bialas on the shifted edges, a
different code path from the segment sets in ``T``) at interior points of
every reported interval and in every gap, and numpy roots on a dense grid of
the parameter box.  The assertions are properties (every reported interval
meets the requirement, the holes fail, the design sits in the widest interval
with the back-off), so they hold whatever gains the solver returns and
whether ``k = [-0.1, 0.1]`` is read as binary floats or exact decimals.
"""

from __future__ import annotations

import itertools
import json
import warnings
from fractions import Fraction

import numpy as np
import pytest

import kharitonov_ude as ku
from kharitonov_ude.cli._cli import main
from kharitonov_ude.synthesis._requirement import decay_T_set, widest_interval
from kharitonov_ude.synthesis._search import Search
from kharitonov_ude.synthesis._verify import Requirements, finish

pytest.importorskip("cvxpy")

ALPHA = 5.0  # the default: half the decay rate 10 of Pm = (s + 10)^2
#: Gains the SOS continuation found for the spec below (cvxpy 1.9.4, clarabel 0.11.1): their decay-rate
#: set has a hole, (0, 0.0122) U (0.1768, 0.1819), found by the exact set and confirmed below.
HOLE_GAINS = (1000.0, -6.216773707540101)

SPEC = """
[parameters]
J = [0.8e-3, 1.2e-3]
b = [0, 0.02]
k = [-0.1, 0.1]

[plant]
den = "J*s^2 + b*s + k"

[reference]
pm = "(s + 10)^2"

[controller]
a = [0.0, 0.0]
b_nominal = 1000.0
"""


def loop():
    return ku.ParametricUDEDesign("J*s^2 + b*s + k", {"J": (0.8e-3, 1.2e-3), "b": (0, 0.02), "k": (-0.1, 0.1)},
                                  ku.ReferenceModel([100, 20], 100), a=[0, 0], b_nominal=1000)


def quiet(f, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ku.KharitonovWarning)
        return f(*args, **kwargs)


def grid_worst_real_part(model, T, points=5):
    """Largest real part of a root of Pc on a points^d grid of the parameter box (corners included), numpy."""
    fam = model.with_T(T).family()
    axes = [np.linspace(lo, hi, points) for lo, hi in zip(fam.lower, fam.upper)]
    P = fam.polynomials(np.array(list(itertools.product(*axes))))
    return max(np.roots(p[::-1]).real.max() for p in P)


def interior(lo, hi, count=5):
    hi = 4 * lo + 1 if hi is None else hi
    return np.linspace(lo, hi, count + 2)[1:-1]


def assert_set_is_the_requirement(design, intervals, alpha=ALPHA):
    """Every interval meets the requirement inside (exact test and numpy roots), every gap fails."""
    assert intervals
    for lo, hi in intervals:
        for t in interior(lo, hi):
            assert ku.decays_faster_than(design.with_T(t), alpha), (lo, hi, t)
            assert grid_worst_real_part(design, t) < -alpha
    gaps = [(a[1], b[0]) for a, b in zip(intervals, intervals[1:])]
    if intervals[0][0] > 0:
        gaps.insert(0, (0.0, intervals[0][0]))
    for a, b in gaps:
        for t in interior(a, b, 3):
            assert not ku.decays_faster_than(design.with_T(t), alpha), (a, b, t)
    if intervals[-1][1] is not None:
        assert not ku.decays_faster_than(design.with_T(intervals[-1][1] * 1.01), alpha)


def assert_designed_in_the_widest(r, backoff=0.1):
    lo, hi = widest_interval(r.requirement_T)
    assert r.requirement_T_exact and r.T == hi
    assert lo < r.T_design < hi
    assert r.T_design == pytest.approx(hi / (1 + backoff), rel=1e-12)
    assert ku.decays_faster_than(r.design, ALPHA) and r.decay_rate >= ALPHA
    # every T from the start of the widest interval up to T meets the requirement
    for t in interior(lo, r.T, 8):
        assert ku.decays_faster_than(r.design.with_T(t), ALPHA), t


def test_decay_set_of_the_first_order_example_by_hand():
    # members T s^2 + (1 + T (1 - f)) s + 1, f in [1/2, 2]; shifted by 1/4 the member f = 2 is
    # T s^2 + (1 - 3T/2) s + 3/4 + 5T/16 (Hurwitz iff T < 2/3), f = 1/2 gives 3/4 - T/16 (T < 12)
    got = decay_T_set(ku.example("first-order"), 0.25)
    assert len(got) == 1 and got[0][0] == 0.0 and got[0][1] == pytest.approx(float(Fraction(2, 3)), rel=1e-12)
    d = ku.example("first-order")
    assert ku.decays_faster_than(d.with_T(0.6666), 0.25) and not ku.decays_faster_than(d.with_T(0.6667), 0.25)


def test_decay_set_with_a_hole_at_the_issue_gains():
    design = loop().with_k(HOLE_GAINS)
    got = decay_T_set(design, ALPHA)
    assert len(got) >= 2  # the hole
    assert_set_is_the_requirement(design, got)
    # the hole seen by numpy roots alone: a member at T = 0.1 has a root right of -5
    assert grid_worst_real_part(design, 0.1) > -ALPHA


def test_finish_designs_in_the_widest_interval_not_in_the_thin_band():
    # the search's last verified point Tc lies in the thin band near 0.18: the design moves to the widest
    # interval (0, 0.0122) with the back-off, and says so
    model = loop()
    search = Search(model, np.array([1000.0, 1000.0]), ALPHA, 10)
    band = decay_T_set(model.with_k(HOLE_GAINS), ALPHA)[-1]
    Tc = (band[0] + band[1]) / 2
    r = quiet(finish, search, np.array(HOLE_GAINS), Tc, None, "converged", (1000.0, 1000.0),
              Requirements(ALPHA, True, None, 10.0), 0.1)
    assert r.robustly_stable and r.k == HOLE_GAINS and len(r.requirement_T) >= 2
    assert_set_is_the_requirement(r.design, r.requirement_T)
    assert_designed_in_the_widest(r)
    assert "not between" in r.message and "widest interval" in r.message
    assert r.to_dict()["requirement_T"] == [[lo, hi] for lo, hi in r.requirement_T]


def test_narrower_than_the_back_off_designs_in_the_middle_and_says_why():
    from kharitonov_ude.synthesis._verify import design_T

    model = loop()
    search = Search(model, np.array([1000.0, 1000.0]), ALPHA, 10)
    k = np.array(HOLE_GAINS)
    band = decay_T_set(model.with_k(HOLE_GAINS), ALPHA)[-1]  # about (0.1768, 0.1819): 3 % wide
    lo, T_sup, T_design, note = design_T(search, k, (band[0] + band[1]) / 2, (band,), True, 0.1)
    assert (lo, T_sup) == band and T_design == pytest.approx((band[0] + band[1]) / 2)
    assert "narrower than the back-off" in note
    assert ku.decays_faster_than(model.with_k(HOLE_GAINS).with_T(T_design), ALPHA)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_the_issue_spec_synthesises_a_set_it_meets(tmp_path, capsys):
    r = quiet(ku.synthesize, loop())
    assert r.robustly_stable and r.alpha == ALPHA and r.alpha_default
    assert_set_is_the_requirement(r.design, r.requirement_T)
    assert_designed_in_the_widest(r)
    # a baseline: the gains (1000, 3.45537) of the issue meet the rate on one interval (0, 0.1811); the
    # search, which re-polishes when its gains leave a hole, gets at least 90 % of that
    baseline = widest_interval(decay_T_set(loop().with_k((1000.0, 3.45537)), ALPHA))
    assert baseline[0] == 0 and r.T >= 0.9 * baseline[1]
    # the CLI says the set in its text and in its JSON (new keys beside the old)
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    code = main([str(spec), "--synthesize", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["requirement_T_exact"] is True and {"k", "T", "status", "T_design"} <= set(out)
    cli_design = r.design.with_k(tuple(out["k"]))
    intervals = tuple((lo, hi) for lo, hi in out["requirement_T"])
    assert_set_is_the_requirement(cli_design, intervals)
    lo, hi = widest_interval(intervals)
    assert out["T"] == hi and lo < out["T_design"] < hi
    code = main([str(spec), "--synthesize"])
    text = capsys.readouterr().out
    assert code == 0 and "exact T set at k with decay rate >= 5: (" in text


@pytest.mark.parametrize("Tc", [0.3, 5.0])
def test_robust_stability_set_with_two_intervals_designs_in_the_unbounded_one(Tc):
    # examples/disconnected-T.toml at k = 0: robustly stable exactly for 0 < T < 2 - sqrt(2) and for
    # T > 2 + sqrt(2) (the vertex P11 is Hurwitz iff T^2 - 4 T + 2 > 0, the spec's comment); the unbounded
    # interval is the widest, so the design goes there whichever interval the search ended in
    design = ku.load_spec("examples/disconnected-T.toml").design
    search = Search(design, np.array([1.0, 1.0]), None, 10)
    r = quiet(finish, search, np.zeros(2), Tc, None, "converged", (1.0, 1.0), Requirements(None, False, None, None),
              0.1)
    (a, b), (c, d) = r.requirement_T
    assert a == 0 and b == pytest.approx(2 - 2**0.5, rel=1e-12) and c == pytest.approx(2 + 2**0.5, rel=1e-12)
    assert d is None and r.T is None and r.requirement_T_exact and r.requirement_T == r.admissible_T
    assert r.T_design > c and ku.check_design(r.design).robustly_stable
    assert not ku.check_design(design.with_T(2.0)).robustly_stable  # the hole
    assert "not between" in r.message


def test_without_the_exact_set_the_back_off_is_checked_and_a_failure_said(monkeypatch):
    # Above MAX_EXACT_EDGES edges the decay-rate set is not computed: T sup by bisection on the exact
    # decay test from the verified Tc, and the back-off T sup / 1.1 (in the hole here) is tried with the
    # exact test; it fails, so the design stays at Tc and the message says why
    from kharitonov_ude.synthesis import _requirement

    model = loop()
    band = decay_T_set(model.with_k(HOLE_GAINS), ALPHA)[-1]  # the thin band, before the limit is lowered
    monkeypatch.setattr(_requirement, "MAX_EXACT_EDGES", 0)
    assert decay_T_set(model.with_k(HOLE_GAINS), ALPHA) is None
    search = Search(model, np.array([1000.0, 1000.0]), ALPHA, 10)
    Tc = (band[0] + band[1]) / 2
    r = quiet(finish, search, np.array(HOLE_GAINS), Tc, None, "converged", (1000.0, 1000.0),
              Requirements(ALPHA, True, None, 10.0), 0.1)
    assert not r.requirement_T_exact and r.requirement_T == ((Tc, r.T),)
    assert r.T == pytest.approx(band[1], rel=1e-5) and r.T_design == Tc
    assert "fails the exact test" in r.message and "bisection on the exact decay test" in r.verification
    assert not ku.decays_faster_than(r.design.with_T(r.T / 1.1), ALPHA)  # the back-off point is in the hole
    assert ku.decays_faster_than(r.design, ALPHA)
