"""A probe of plausible API mistakes: each one gets a clear one-line error, never a value.

Every case is something a new user is likely to type (a Spec where a design is meant, a
float where a list is meant, one value too many, nan, a path where text is meant ...).
Each must raise SpecError (bad value) or TypeError (wrong kind of object; our
SpecTypeError is both) whose message starts with the argument's name, says what was
expected, fits on one line and names no command-line flag; none may return a value or
fail deep inside with an AttributeError.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import kharitonov_ude as ku
from kharitonov_ude import SpecError

EXAMPLES = Path(ku.__file__).parent / "_examples"
NAN = math.nan


def servo():
    return ku.example("servo")


def servo_spec():
    return ku.load_spec(EXAMPLES / "servo.toml")


def family():
    return ku.example("bck-6.1")


# (id, call, the argument the message must name, words the message must contain)
CASES = [
    # the closed loop of one member: lengths, types and finiteness of f
    ("pc one value too many", lambda: servo().pc((1, 2, 3)), "f", "expected a list of 2 numbers"),
    ("pc one value too few", lambda: servo().pc((1,)), "f", "got 1"),
    ("pc a float for a list", lambda: servo().pc(425.0), "f", "expected a list of numbers"),
    ("pc nan", lambda: servo().pc((NAN, 1)), "f[0]", "finite"),
    ("pc a string", lambda: servo().pc("ab"), "f", "the string"),
    ("pc a negative T", lambda: servo().pc((1, 2), T=-1), "controller.T", "> 0"),
    ("pc_batch wrong width", lambda: servo().pc_batch(np.zeros((3, 3))), "f", "shape (N, 2)"),
    ("pc_batch one row as 1-D", lambda: servo().pc_batch(np.zeros(2)), "f", "shape (N, 2)"),
    ("pc_batch nan", lambda: servo().pc_batch(np.array([[NAN, 1.0]])), "f[0, 0]", "finite"),
    ("closed_loop one value too many", lambda: servo().closed_loop((1, 2, 3)), "f", "expected a list of 2"),
    ("controller T as a string", lambda: servo().controller("0.1 s"), "controller.T", "the string '0.1 s'"),
    # the verdicts: a spec, a file name or the other kind of family where a design is meant
    ("check_design a file name", lambda: ku.check_design("x.toml"), "design", "load_spec('x.toml').design"),
    ("check_design a spec", lambda: ku.check_design(servo_spec()), "design", "did you mean spec.design?"),
    ("check_design an example name", lambda: ku.check_design("servo"), "design", "example('servo')"),
    ("check_design an interval polynomial", lambda: ku.check_design(family()), "design",
     "check_interval_polynomial"),
    ("check_interval_polynomial a design", lambda: ku.check_interval_polynomial(servo()), "family", "check_design"),
    ("check_interval_polynomial two lists", lambda: ku.check_interval_polynomial(((1, 2), (2, 3))), "family",
     "IntervalPolynomial(lower, upper)"),
    # sampling
    ("monte_carlo a spec", lambda: ku.monte_carlo(servo_spec(), 10), "target", "spec.design"),
    ("monte_carlo 10.0 samples", lambda: ku.monte_carlo(servo(), 10.0), "samples", "whole number"),
    ("monte_carlo a negative seed", lambda: ku.monte_carlo(servo(), 10, seed=-1), "seed", ">= 0"),
    ("monte_carlo a float seed", lambda: ku.monte_carlo(servo(), 10, seed=1.5), "seed", "whole number"),
    ("monte_carlo without T", lambda: ku.monte_carlo(servo().with_T(None), 10), "controller.T", "required"),
    ("sample_members a negative count", lambda: ku.sample_members(servo(), -1), "count", ">= 0"),
    ("sample_roots a spec", lambda: ku.sample_roots(servo_spec(), 2), "target", "spec.design"),
    # margins and ranges
    ("admissible_T a spec", lambda: ku.admissible_T(servo_spec()), "design", "spec.design"),
    ("margins a spec", lambda: ku.margins(servo_spec()), "design", "spec.design"),
    ("decay_rate a name", lambda: ku.decay_rate("servo"), "design", "example('servo')"),
    ("box_scaling a spec", lambda: ku.box_scaling(servo_spec()), "design", "spec.design"),
    ("decays_faster_than a spec", lambda: ku.decays_faster_than(servo_spec(), 1.0), "design", "spec.design"),
    ("parameter_range a string", lambda: ku.parameter_range("1 2", [1]), "D", "list of numbers"),
    ("synthesize a spec", lambda: ku.synthesize(servo_spec()), "design", "spec.design"),
    ("synthesize k_bound as a string", lambda: ku.synthesize(servo(), k_bound="ten"), "k_bound", "the string"),
    # simulation
    ("simulate a design for the controller",
     lambda: ku.simulate(ku.linear_plant([[0.0]], [[1.0]]), servo()), "controller",
     "UDEController.canonical(design)"),
    ("UDEController.canonical a spec", lambda: ku.UDEController.canonical(servo_spec()), "design", "spec.design"),
    # constructors
    ("IntervalPolynomial scalars", lambda: ku.IntervalPolynomial(1.0, 2.0), "lower", "list of numbers"),
    ("IntervalPlant None", lambda: ku.IntervalPlant(None, None, None), "plant.a", "got None"),
    ("ReferenceModel a string", lambda: ku.ReferenceModel("1 2"), "reference.am", "the string"),
    ("UDEDesign tuples for the plant", lambda: ku.UDEDesign((1,), (1,)), "plant", "IntervalPlant"),
    ("UDEDesign T as a string", lambda: ku.UDEDesign(servo().plant, servo().reference, T="fast"), "controller.T",
     "the string"),
    ("with_k one gain too many", lambda: servo().with_k((1, 2, 3)), "controller.k", "2 numbers"),
    # stability tests on coefficient lists
    ("routh_array a string", lambda: ku.routh_array("123"), "coefficients", "the string"),
    ("routh_array nan", lambda: ku.routh_array([1, NAN, 1]), "coefficients[1]", "finite"),
    ("routh_array zero leading coefficient", lambda: ku.routh_array([1, 2, 0]), "coefficients[2]",
     "leading coefficient is 0"),
    ("is_hurwitz a string", lambda: ku.is_hurwitz("121"), "coefficients", "the string"),
    ("is_hurwitz nan", lambda: ku.is_hurwitz([1, NAN, 1]), "coefficients[1]", "finite"),
    ("is_hurwitz a number", lambda: ku.is_hurwitz(3.0), "coefficients", "list of coefficients"),
    ("is_hurwitz_batch ragged rows", lambda: ku.is_hurwitz_batch([[1, 2], [1, 2, 3]]), "coefficients",
     "rows of equal length"),
    ("is_hurwitz_batch strings", lambda: ku.is_hurwitz_batch([["1", "2"]]), "coefficients", "strings"),
    ("is_hurwitz_batch nan", lambda: ku.is_hurwitz_batch([[1, 2, 1], [1, NAN, 1]]), "coefficients[1, 1]", "row 1"),
    ("root_counts_exact nan", lambda: ku.root_counts_exact([1, NAN]), "coefficients[1]", "finite"),
    ("max_real_part a string", lambda: ku.max_real_part("12"), "coefficients", "the string"),
    ("hurwitz_matrix a string", lambda: ku.hurwitz_matrix("12"), "coefficients", "the string"),
    ("companion_roots nan", lambda: ku.companion_roots([[1, NAN, 1]]), "coefficients[0, 1]", "finite"),
    ("companion_roots a constant", lambda: ku.companion_roots([[1.0]]), "coefficients", "degree >= 1"),
    # the symbolic layer and the picture data
    ("symbolic_pc a spec", lambda: ku.symbolic_pc(servo_spec()), "design", "spec.design"),
    ("vertex_conditions a name", lambda: ku.vertex_conditions("servo"), "design", "example('servo')"),
    ("hurwitz_conditions a string", lambda: ku.hurwitz_conditions("123"), "poly", "the string"),
    ("stability_region_data a spec",
     lambda: ku.stability_region_data(servo_spec(), "k1", "k2", [0, 1], [0, 1]), "design", "spec.design"),
    ("root_cloud_data a spec", lambda: ku.root_cloud_data(servo_spec(), 5), "target", "spec.design"),
    # matrices and flags
    ("linear_plant a string", lambda: ku.linear_plant("a", 1), "A", "matrix of numbers"),
    ("linear_plant B of the wrong height", lambda: ku.linear_plant([[1, 2], [3, 4]], [[1], [2], [3]]), "B",
     "shape (2, any)"),
    ("check_structural_constraint a string", lambda: ku.check_structural_constraint("a", 1, 1, 1), "A", "matrix"),
    ("common_parameter_range a string", lambda: ku.common_parameter_range("ab"), "families", "(D, N) pairs"),
    ("admissible_T exact='yes'", lambda: ku.admissible_T(servo(), exact="yes"), "exact", "True or False"),
    # specs and examples
    ("example unknown", lambda: ku.example("x"), "name", "unknown example 'x'"),
    ("example a number", lambda: ku.example(3), "name", "example name"),
    ("load_spec None", lambda: ku.load_spec(None), "path", "file name"),
    ("load_spec an example name", lambda: ku.load_spec("servo"), "servo", "example('servo')"),
    ("parse_spec a path", lambda: ku.parse_spec(Path("x.toml")), "text", "load_spec(path)"),
    ("parse_spec bytes", lambda: ku.parse_spec(b"[plant]"), "text", "decode"),
    ("contains a string", lambda: family().contains("abc"), "coeffs", "the string"),
]


@pytest.mark.parametrize("call, field, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_api_mistake_gets_a_clear_error(call, field, words):
    with pytest.raises((SpecError, TypeError)) as info:
        result = call()
        pytest.fail(f"returned {result!r} instead of raising")  # pragma: no cover
    error = info.value
    message = str(error)
    assert isinstance(error, (SpecError, TypeError)) and not isinstance(error, AttributeError)
    assert message.startswith(f"{field}: "), message
    assert words in message, message
    assert "\n" not in message and len(message) < 200, message
    assert "--" not in message, message  # library errors name arguments, not CLI flags


def test_the_probe_is_large_enough():
    assert len(CASES) >= 20
    assert len({c[0] for c in CASES}) == len(CASES)


def test_a_spec_where_a_design_is_meant_is_a_type_error_and_a_spec_error():
    with pytest.raises(TypeError, match=r"^design: expected a UDEDesign, got a Spec; did you mean spec.design\?$"):
        ku.check_design(servo_spec())
    with pytest.raises(ku.SpecError):
        ku.admissible_T(servo_spec())
    # and the other way round: the spec holds an interval polynomial
    spec = ku.parse_spec((EXAMPLES / "bck-6.1.toml").read_text())
    with pytest.raises(TypeError, match="spec.family"):
        ku.check_design(spec)
    with pytest.raises(TypeError, match=r"did you mean spec.family\?"):
        ku.check_interval_polynomial(spec)


def test_valid_calls_still_work():
    d = servo()
    assert len(d.pc((1.0, 2.0))) == 4
    assert d.pc_batch([[1.0, 2.0], [3.0, 4.0]]).shape == (2, 4)
    assert ku.is_hurwitz_batch([2, 3, 1]).tolist() == [True]  # one polynomial as a flat list
    from fractions import Fraction

    assert ku.routh_array([Fraction(1, 3), 10**400, 1]).hurwitz  # exact input of any size
    assert ku.is_hurwitz([10**400, 10**400, 1])
