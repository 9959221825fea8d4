"""The exact box scaling of a Schur family (issue 18, item 3): ``--margins --exact`` on a discrete family
printed ``box scaling 0.6363636364 = oo`` and the JSON had no ``box_scaling_exact``.

The box scaling ``rho*`` is the largest ``rho`` for which the box scaled about its centre by ``rho`` is
robustly Schur.  With the bilinear map ``z = (1 + s)/(1 - s)`` segments stay segments, so the exact
one-parameter segment machinery gives ``rho*`` as an algebraic number.
"""

from __future__ import annotations

import json
from fractions import Fraction

import pytest

import kharitonov_ude as ku
from kharitonov_ude.cli._cli import main

sp = pytest.importorskip("sympy")


def _scaled(lower, upper, rho):
    """The interval polynomial scaled about its centre by ``rho`` (exact rationals, then floats)."""
    lo, hi = [], []
    for a, b in zip(lower, upper):
        c, w = (Fraction(a) + Fraction(b)) / 2, (Fraction(b) - Fraction(a)) / 2
        lo.append(float(c - rho * w))
        hi.append(float(c + rho * w))
    return ku.IntervalPolynomial(lo, hi, domain="discrete")


# z^2 + a1 z + a0 with a0 in [0, 1/2], a1 in [-1/2, 1/2] (all exact in binary).  Jury: z^2 + a1 z + a0 is
# Schur iff |a0| < 1 and |a1| < 1 + a0 (the stability triangle, convex: the box is inside iff its corners
# are).  Scaled by rho about the centre (1/4, 0): a0 in [1/4 - rho/4, 1/4 + rho/4], a1 in [-rho/2, rho/2].
# a0 < 1 needs rho < 3, a0 > -1 needs rho < 5, and |a1| < 1 + a0 at the corner (1/4 - rho/4, +-rho/2)
# needs rho/2 < 5/4 - rho/4, i.e. rho < 5/3: rho* = 5/3.
SECOND = ([0, -0.5, 1], [0.5, 0.5, 1], sp.Rational(5, 3))
# z + c0 with c0 in [1/4, 3/4]: Schur iff |c0| < 1; scaled: 1/2 + rho/4 < 1, rho* = 2.
FIRST = ([0.25, 1], [0.75, 1], sp.Integer(2))


@pytest.mark.parametrize("lower, upper, rho", [SECOND, FIRST], ids=["second-order", "first-order"])
def test_exact_box_scaling_of_a_schur_interval_polynomial_by_jury(lower, upper, rho):
    m = ku.margins(ku.IntervalPolynomial(lower, upper, domain="discrete"), exact=True)
    assert m.box_scaling_exact is not None and sp.simplify(m.box_scaling_exact - rho) == 0
    assert m.box_scaling == pytest.approx(float(rho), rel=1e-15)
    # independently: the scaled boxes just inside and just outside, decided by the Schur edge test
    r = Fraction(int(rho.p), int(rho.q))
    assert ku.check(_scaled(lower, upper, r * (1 - Fraction(1, 10**6)))).robustly_stable
    assert not ku.check(_scaled(lower, upper, r * (1 + Fraction(1, 10**6)))).robustly_stable


def test_exact_box_scaling_of_the_schur_example_sits_between_opposite_verdicts():
    """examples/schur-interval.toml: Kharitonov's vertices are Schur but a corner is not.  Its exact
    box scaling (the spec's decimals are binary floats, so it is a rational near 7/11) lies between a
    robustly Schur and a not robustly Schur scaled box."""
    lower, upper = [-0.1, -0.8, -0.3, 1.0], [0.2, -0.4, 0.1, 1.0]
    m = ku.margins(ku.IntervalPolynomial(lower, upper, domain="discrete"), exact=True)
    exact = Fraction(str(m.box_scaling_exact))
    assert abs(exact - Fraction(7, 11)) < Fraction(1, 10**12)
    assert ku.check(_scaled(lower, upper, exact * (1 - Fraction(1, 10**9)))).robustly_stable
    assert not ku.check(_scaled(lower, upper, exact * (1 + Fraction(1, 10**9)))).robustly_stable


def _spec(tmp_path):
    path = tmp_path / "schur-box.toml"
    path.write_text('[interval_polynomial]\nlower = [0, -0.5, 1]\nupper = [0.5, 0.5, 1]\ndomain = "discrete"\n')
    return str(path)


def test_cli_margins_exact_prints_the_exact_discrete_box_scaling(tmp_path, capsys):
    assert main([_spec(tmp_path), "--margins", "--exact"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if "box scaling" in ln)
    assert "box scaling  1.666666667 = 5/3:" in line and "oo" not in line


def test_cli_margins_exact_json_has_the_exact_discrete_box_scaling(tmp_path, capsys):
    assert main([_spec(tmp_path), "--margins", "--exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["box_scaling_exact"] == "5/3"
    assert out["box_scaling"] == pytest.approx(5 / 3, rel=1e-15)
