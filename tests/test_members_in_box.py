"""Every reported member lies in the closed box, exactly (issue 22, item 1 of "Why" and of "What to build").

A counterexample found on a segment of the test set is ``member_at(element, lam)``; with an uncertain
gain its ``b = b0 / r`` comes from a division and could land one ulp outside ``[b_lo, b_hi]`` (issue 22:
``b = 1.5739999999999998`` for ``b`` in ``[1.574, 2.071]``), and an interpolated parameter of an affine
family one ulp above its upper end.  Each property below draws random families of one kind, checks
them, and compares every reported member with its box as Fractions (no tolerance).
"""

from __future__ import annotations

import math
import warnings
from fractions import Fraction

import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude.analysis._montecarlo import family_of
from kharitonov_ude.families._family import TestElement as Element
from kharitonov_ude.families._family import exact_poly

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

# Short decimals (as a user types them) make the rounding of b0 / r visible.
number = st.decimals(min_value=-3, max_value=3, places=3).map(float)
positive = st.decimals(min_value="0.1", max_value=3, places=3).map(float)


def interval(values=number):
    return st.tuples(values, values).map(sorted).filter(lambda ab: ab[0] < ab[1]).map(tuple)


def _valid(build, *args):
    """The model, or the draw is discarded (a random box may hold the zero of a leading coefficient)."""
    try:
        return build(*args)
    except ku.SpecError:
        assume(False)


def _in_box(values, box, what):
    for name, x in values.items() if isinstance(values, dict) else enumerate(values):
        lo, hi = box[name]
        assert Fraction(lo) <= Fraction(x) <= Fraction(hi), f"{what} {name} = {x!r} outside [{lo!r}, {hi!r}]"


def _box(family):
    return {j: (lo, hi) for j, (lo, hi) in enumerate(zip(family.lower, family.upper))}


def _check_members(target):
    family = family_of(target)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        verdict = ku.check(target)
    if verdict.counterexample is not None and verdict.kind != "interval":
        _in_box(verdict.counterexample, _box(family), "counterexample")
    member = verdict.counterexample_member or {}
    names = dict(zip(family.names, zip(family.lower, family.upper)))
    for key, values in member.items():
        if key in ("q", "parameters"):
            _in_box(values, names, key)
        elif key in ("f", "num", "den"):
            prefix = {"f": "f", "num": "num", "den": "den"}[key]
            start = 1 if key == "f" else 0
            _in_box({f"{prefix}{i + start}": v for i, v in enumerate(values)},
                    {n: b for n, b in names.items() if n.startswith(prefix)}, key)
        elif key == "b":
            _in_box({"b": values}, {"b": names["b"]}, "b")
    return verdict


@st.composite
def ude_with_interval_b(draw):
    n = draw(st.integers(1, 3))
    a = [draw(number) for _ in range(n)]
    f = [draw(interval()) for _ in range(n)]
    b = draw(interval(positive))
    am = [draw(positive) for _ in range(n)]
    plant = _valid(ku.IntervalPlant, a, [lo for lo, _ in f], [hi for _, hi in f], b)
    T = draw(st.decimals(min_value="0.01", max_value=2, places=3).map(float))
    k = [draw(number) for _ in range(n)]
    return _valid(ku.UDEDesign, plant, ku.ReferenceModel(am), k, T)


@given(ude_with_interval_b())
@SETTINGS
def test_ude_with_an_interval_gain(design):
    _check_members(design)


@st.composite
def interval_polynomials(draw):
    m = draw(st.integers(1, 5))
    bounds = [draw(interval()) for _ in range(m)] + [draw(interval(positive))]
    return _valid(ku.IntervalPolynomial, [lo for lo, _ in bounds], [hi for _, hi in bounds])


@given(interval_polynomials())
@SETTINGS
def test_interval_polynomials(poly):
    verdict = _check_members(poly)
    if verdict.counterexample is not None:  # its counterexample is the coefficient vector
        _in_box(verdict.counterexample, dict(enumerate(zip(poly.lower, poly.upper))), "coefficient")


@st.composite
def interval_plant_loops(draw):
    num = [draw(interval(positive)) for _ in range(draw(st.integers(1, 2)))]
    den = [draw(interval()) for _ in range(draw(st.integers(2, 3)))]
    den[-1] = draw(interval(positive))
    controller_num = [draw(positive), draw(number)]
    controller_den = [draw(number), draw(positive)]
    return _valid(ku.IntervalPlantLoop, controller_num, controller_den, [lo for lo, _ in num],
                  [hi for _, hi in num], [lo for lo, _ in den], [hi for _, hi in den])


@given(interval_plant_loops())
@SETTINGS
def test_interval_plant_loops(loop):
    _check_members(loop)


@st.composite
def affine_polynomials(draw):
    m = draw(st.integers(2, 4))
    constant = [draw(positive) for _ in range(m)] + [1.0]
    parameters = {}
    for j in range(draw(st.integers(1, 3))):
        direction = [draw(number) for _ in range(m)] + [0.0]
        parameters[f"q{j + 1}"] = (draw(interval()), direction)
    return _valid(ku.AffinePolynomial, constant, parameters)


@given(affine_polynomials())
@SETTINGS
def test_affine_polynomials(poly):
    _check_members(poly)


@st.composite
def parametric_polynomials(draw):
    ranges = {"a": draw(interval()), "c": draw(interval())}
    e = draw(st.sampled_from(["1", "a", "c", "a*c"]))
    text = f"s^3 + ({draw(positive)} + a) s^2 + ({draw(number)} + c + {e}) s + ({draw(positive)} + a*c)"
    return _valid(ku.UncertainPolynomial, text, ranges)


@given(parametric_polynomials())
@SETTINGS
def test_parametric_polynomials(poly):
    _check_members(poly)


# ----------------------------------------------------------------------------
# the exact cases of the issue and the one place members are made
# ----------------------------------------------------------------------------


def test_member_at_never_leaves_the_segment_between_its_ends():
    # b = b0 / r rounds below b_lo = 1.574 for some lam (issue 22: 1.5739999999999998); scan lam densely.
    design = ku.UDEDesign(ku.IntervalPlant([0.0], [-1.0], [1.0], b=(1.574, 2.071)), ku.ReferenceModel([1.0]),
                          k=[0.0], T=0.5, b_nominal=1.59)  # b0 / (b0 / 1.574) = 1.5739999999999998
    family = design.family()
    g = family.gain_index
    a, b = (family.lower[0], family.lower[g]), (family.upper[0], family.upper[g])
    element = Element("seg", exact_poly([1, 1]), exact_poly([1, 1]), a, b)
    for i in range(2001):
        q = family.member_at(element, i / 2000)
        for x, lo, hi in zip(q, a, b):
            assert Fraction(lo) <= Fraction(x) <= Fraction(hi), (i, q)


def test_describe_member_reports_a_member_of_the_box():
    family = ku.AffinePolynomial([1.0, 1.0, 1.0], {"q1": ((0.1, 0.7), [0.0, 1.0, 0.0])}).family()
    just_above = math.nextafter(0.7, 1.0)
    assert family.describe_member([just_above]) == {"q": {"q1": 0.7}}


# ----------------------------------------------------------------------------
# the worst member in frequency (analysis/_worstcase): interpolated along a segment
# ----------------------------------------------------------------------------


# r = 1 / t rounded one ulp above b0 / b_lo = 1.548 / 0.459 (found by this test with more examples)
@example(ku.UDEDesign(ku.IntervalPlant([0.0], [0.0], [0.001], b=(0.459, 2.637)), ku.ReferenceModel([0.1]), k=[0.0],
                      T=0.01, b_nominal=1.548))
@given(ude_with_interval_b())
@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_the_worst_member_in_frequency_lies_in_the_box(design):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assume(ku.check(design).robustly_stable)
        member = ku.worst_case(design).member
    plant = design.plant
    n = len(plant.a)
    p = member["p"]
    for i in range(n):  # P = s^n + sum (a_i + f_i) s^i over the box of f
        lo, hi = Fraction(plant.a[i]) + Fraction(plant.f_lower[i]), Fraction(plant.a[i]) + Fraction(plant.f_upper[i])
        assert float(lo) <= p[i] <= float(hi), (i, p[i], lo, hi)
    b_lo, b_hi = plant.b_interval
    b0 = Fraction(design.b_nominal)
    r_lo, r_hi = float(b0 / Fraction(b_hi)), float(b0 / Fraction(b_lo))  # the ends of r = b0 / b, rounded once
    assert r_lo <= member["r"] <= r_hi, (member["r"], r_lo, r_hi)


# found by this test with more examples: an interpolated plant coefficient one ulp outside its interval
@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@example(ku.IntervalPlantLoop([0.1, 0.0], [0.532, 2.437], [0.1], [0.102], [0.022, 0.1], [0.023, 0.101]))
@given(interval_plant_loops())
@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_the_worst_loop_member_lies_in_the_box(loop):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assume(ku.check(loop).robustly_stable)
        members = [ku.sensitivity_peak(loop).member, ku.complementary_peak(loop).member]
    for member in members:
        for key, lower, upper in (("np", loop.num_lower, loop.num_upper), ("dp", loop.den_lower, loop.den_upper)):
            for i, x in enumerate(member[key]):
                assert lower[i] <= x <= upper[i], (key, i, x, lower[i], upper[i])
