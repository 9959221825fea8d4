"""Messages name the kind a spec or a model holds, with counts of one in the singular (issue 18, "Why" item 7).

Each message comes from the registry's display name (kharitonov_ude/families/_kinds.py); each test below
failed before issue 18 with the wrong kind or the wrong grammar quoted in its comment.
"""

from __future__ import annotations

import pytest

import kharitonov_ude as ku
from kharitonov_ude.cli._cli import main
from kharitonov_ude.families._kinds import kind_of, registered_kinds

PI_LOOP = """[fixed_controller]
num = [2.0, 1.0]
den = [0.0, 1.0]
[interval_plant]
num_lower = [1.0]
num_upper = [2.0]
den_lower = [1.0, 2.0, 1.0]
den_upper = [1.5, 3.0, 1.0]
"""

# s^2 + (2 + q) s + 1 with q in [0, 1]: every member is Hurwitz (positive coefficients, degree 2)
ONE_PARAMETER_POLYTOPE = """[affine_polynomial]
constant = [1.0, 2.0, 1.0]
[affine_polynomial.parameters.q]
range = [0.0, 1.0]
coefficients = [0.0, 1.0, 0.0]
"""

# z^2 + c1 z + c0 with c0 in [0.1, 0.2], c1 in [-0.3, 0.3]: every root has |z| < 1 (Jury: |c0| < 1 and
# |c1| < 1 + c0 at every corner; the edge theorem on the unit disc decides it)
SCHUR_STABLE = """[interval_polynomial]
lower = [0.1, -0.3, 1.0]
upper = [0.2, 0.3, 1.0]
domain = "discrete"
"""

PARAMETRIC_UDE = """[parameters]
f = [0.5, 2.0]
[plant]
den = "s + f"
[reference]
am = [1.0]
[controller]
k = [0.0]
T = 0.1
a = [0.0]
b_nominal = 1.0
"""


def run(capsys, tmp_path, text, *options):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    code = main([str(path), *options])
    out, err = capsys.readouterr()
    return code, out, err


def test_t_range_on_a_fixed_controller_spec_names_the_loop(capsys, tmp_path):
    # before: "--t-range: needs a UDE design (...); this spec holds an interval polynomial"
    code, _, err = run(capsys, tmp_path, PI_LOOP, "--t-range")
    assert code == 2 and err.count("\n") == 1
    assert "this spec holds a fixed-controller loop, which has no filter time constant T" in err
    assert "interval polynomial" not in err


def test_worst_case_on_a_polytope_says_an_affine_polytope(capsys, tmp_path):
    # before: "this spec holds a affine polynomial"
    code, _, err = run(capsys, tmp_path, ONE_PARAMETER_POLYTOPE, "--worst-case")
    assert code == 2 and "this spec holds an affine polytope" in err and "a affine" not in err


def test_worst_case_on_a_parametric_spec_names_the_model(capsys, tmp_path):
    # before: "this spec holds a parametric"
    code, _, err = run(capsys, tmp_path, PARAMETRIC_UDE, "--worst-case")
    assert code == 2 and "this spec holds a UDE design in physical parameters" in err
    assert "holds a parametric" not in err


def test_a_schur_verdict_says_schur_stable(capsys, tmp_path):
    # before: "verdict: ROBUSTLY STABLE (every edge is Hurwitz)" for a family in |z| < 1
    code, out, _ = run(capsys, tmp_path, SCHUR_STABLE)
    assert code == 0
    assert "verdict: ROBUSTLY STABLE (every edge is Schur stable)" in out and "Hurwitz)" not in out


def test_one_edge_and_one_parameter_are_singular(capsys, tmp_path):
    # before: "the 1 edges of the parameter box are tested" and "affine polytope of degree 2 in 1 parameters"
    code, out, _ = run(capsys, tmp_path, ONE_PARAMETER_POLYTOPE)
    assert code == 0
    assert "in 1 parameter (q)" in out and "1 parameters" not in out
    assert "its one edge is tested" in out and "1 edges" not in out


def test_a_multilinear_family_with_one_edge_is_singular_too():
    fam = ku.UncertainPolynomial("s^2 + (2 + q) s + 1 + q", {"q": (0, 1)}).family()
    assert fam.method == "edges" and "its one box edge decides" in fam.reason


def test_spec_text_of_a_model_it_does_not_write_names_the_model():
    # before: "target: expected a model, got ParametricUDEDesign" (it is a model)
    design = ku.parse_spec(PARAMETRIC_UDE).parametric
    with pytest.raises(TypeError) as err:
        ku.spec_text(design)
    message = str(err.value)
    assert message.startswith("target: spec_text writes a UDE design, an interval polynomial")
    assert "a UDE design in physical parameters is not written" in message and "expected a model" not in message


def test_every_kind_has_an_article_and_a_distinct_display_name():
    names = [k.display for k in registered_kinds()]
    assert len(set(names)) == len(names)
    for name in names:  # "a"/"an" as spoken: "an interval", "an affine", "a UDE", "a fixed", "a polynomial"
        article, word = name.split(" ", 2)[:2]
        assert article == ("an" if word[0] in "aeiou" else "a"), name
    assert kind_of(ku.example("bck-6.1")).display == "an interval polynomial"


def test_a_figure_title_with_one_edge_is_singular():
    # before: "ROBUSTLY STABLE: all 1 box edges are Hurwitz"
    from kharitonov_ude.plotting._figure import verdict_title

    polytope = ku.parse_spec(ONE_PARAMETER_POLYTOPE).polytope
    assert verdict_title(polytope, polytope.family(), ku.check(polytope)) == "ROBUSTLY STABLE: its one box edge is Hurwitz"


def test_synthesize_on_a_fixed_controller_spec_names_the_loop(capsys, tmp_path):
    # before: "--synthesize: needs a UDE design ([plant] and [reference]), not an [interval_polynomial]"
    code, _, err = run(capsys, tmp_path, PI_LOOP, "--synthesize")
    assert code == 2 and "this spec holds a fixed-controller loop" in err and "interval_polynomial" not in err
