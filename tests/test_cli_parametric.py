"""`kharitonov-check` on specs in named parameters: spec tables, every mode, exit 3, hostile expressions.

Hostile and broken expressions must be refused in well under a second each, with one line and exit 2,
and must never run: an expression that would create a file if it were executed leaves none.
"""

from __future__ import annotations

import json
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import kharitonov_ude as ku
from kharitonov_ude import SpecError, parse_spec
from kharitonov_ude.cli._cli import main

ROOT = Path(__file__).resolve().parents[1]

UDE = """[parameters]
J = [3.6e-4, 4.4e-4]
bs = [0.0, 0.01]
ks = [0.0, 0.17]
[plant]
den = "{den}"
[reference]
pm = "(s + 5)^2"
[controller]
k = [0.0, 0.0]
T = {T}
a = [0.0, 0.0]
b_nominal = 2500.0
"""


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path, text, name="spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# ----------------------------------------------------------------------------
# the check, its JSON, the exit codes
# ----------------------------------------------------------------------------


def test_box_class_text_and_json(capsys):
    code, out, err = run(capsys, ROOT / "examples/servo-physical.toml")
    assert code == 0 and err == ""
    assert "method: vertices (dependence: box)" in out and "0.0055 s^3 + 1.05 s^2 + 10.125 s + 25" in out
    code, out, _ = run(capsys, ROOT / "examples/servo-physical.toml", "--json")
    data = json.loads(out)
    assert (data["kind"], data["model"], data["method"], data["dependence"]) == ("parametric", "ude", "vertices", "box")
    assert data["vertices"][0]["parameters"] == {"J": 0.00044, "bs": 0.0, "ks": 0.0}
    # full precision, lowest first; 12.5 J with J the decimal 0.00044 (not 12.5 * 0.00044 in binary)
    assert data["vertices"][0]["coefficients"] == [25.0, 10.125, 1.05, float(Fraction(25, 2) * Fraction("0.00044"))]
    assert data["parameters"] == {"J": [0.00036, 0.00044], "bs": [0.0, 0.01], "ks": [0.0, 0.17]}


def test_multilinear_refutation_names_the_parameters(capsys, tmp_path):
    spec = write(tmp_path, (ROOT / "examples/servo-lag.toml").read_text().replace("T = 0.05", "T = 0.09"))
    code, out, _ = run(capsys, spec, "--json", "--samples", "2000")
    data = json.loads(out)
    assert code == 1 and data["method"] == "mapping" and data["dependence"] == "multilinear"
    q = data["counterexample"]["parameters"]
    assert set(q) == {"J", "bs", "ks", "tau"}
    # the member, by numpy: den = (J s^2 + bs s + ks)(tau s + 1), Pc = (T s + 1) Pm - T s^3 + 2500 T s den
    T = 0.09
    den = np.polymul([q["J"], q["bs"], q["ks"]], [q["tau"], 1.0])
    pc = np.polyadd(np.polymul([T, 1.0], [1.0, 10.0, 25.0]), np.polyadd([-T, 0, 0, 0], 2500 * T * np.polymul(den, [1, 0])))
    assert np.allclose(pc[::-1][: len(data["counterexample"]["coefficients"])], data["counterexample"]["coefficients"])
    assert np.roots(pc).real.max() > 0
    assert data["monte_carlo"]["unstable"] > 0 and data["certified_fraction"] < 1


def test_undecided_exits_3_with_the_certified_share(capsys):
    code, out, err = run(capsys, ROOT / "examples/marginal-polynomial.toml", "--budget", "150", "--json")
    data = json.loads(out)
    assert code == 3 and err == ""
    assert data["robustly_stable"] is None and data["counterexample"] is None
    assert data["boxes"] == data["budget"] == 150 and 0.5 < data["certified_fraction"] < 1 and data["open_boxes"] > 0
    code, out, _ = run(capsys, ROOT / "examples/marginal-polynomial.toml", "--budget", "150")
    assert code == 3 and "UNDECIDED" in out and "--budget N" in out


def test_budget_is_validated(capsys):
    code, out, err = run(capsys, ROOT / "examples/marginal-polynomial.toml", "--budget", "0")
    assert code == 2 and out == "" and err.count("\n") == 1 and "--budget" in err


def test_loop_and_polynomial_specs(capsys, tmp_path):
    loop = write(tmp_path, """[parameters]
K = [1.0, 2.0]
J = [0.5, 1.0]
c = [2.0, 3.0]
[interval_plant]
num = "K"
den = "J*s^2 + c*s + 1"
[fixed_controller]
num = "s + 2"
den = "s"
""")
    code, out, _ = run(capsys, loop, "--json")
    data = json.loads(out)
    assert code == 0 and data["model"] == "interval_plant" and data["method"] == "vertices"
    assert len(data["vertices"]) == 8  # K takes 2 values, Dp has 4 Kharitonov vertices
    poly = write(tmp_path, "[parameters]\na = [0, 2]\nb = [0, 2]\n[polynomial]\np = \"(s + a)(s + b)(s + 1) + 1/2\"\n",
                 "poly.toml")
    code, out, _ = run(capsys, poly)
    assert code == 1 and "unstable member: a = 0, b = 0" in out and "s^3 + s^2 + 0.5" in out


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_every_other_mode(capsys, tmp_path):
    soft = write(tmp_path, UDE.format(den="4e-4*s^2 + bs*s + ks", T=0.1).replace("J = [3.6e-4, 4.4e-4]\n", "")
                 .replace("bs = [0.0, 0.01]", "bs = [-0.006, 0.01]").replace("ks = [0.0, 0.17]", "ks = [-0.04, 0.17]"))
    code, out, _ = run(capsys, soft, "--t-range", "--json")
    assert code == 0 and json.loads(out)["T_max"] == pytest.approx((3 - 3**0.5) / 15, rel=1e-12)
    code, out, _ = run(capsys, soft, "--margins", "--json")
    assert code == 0 and json.loads(out)["decay_rate"] < 0  # not robustly stable at T = 0.1
    code, out, _ = run(capsys, soft, "--samples", "3000", "--seed", "2")
    assert code == 1 and "unstable, e.g. bs = " in out
    # exactly the canonical soft servo (examples/soft-servo.toml): the same synthesis result
    code, out, _ = run(capsys, soft, "--synthesize", "--k-bound", "20", "--alpha", "0", "--json")
    code_c, out_c, _ = run(capsys, ROOT / "examples/soft-servo.toml", "--synthesize", "--k-bound", "20", "--alpha", "0",
                           "--json")
    assert code == code_c == 0 and json.loads(out)["k"] == json.loads(out_c)["k"] == [20.0, 20.0]
    assert json.loads(out)["T"] == pytest.approx(json.loads(out_c)["T"], rel=1e-9)
    pytest.importorskip("matplotlib")
    code, out, _ = run(capsys, ROOT / "examples/servo-lag.toml", "--plot", tmp_path / "lag.png")
    assert code == 0 and (tmp_path / "lag.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "args, field",
    [
        (["examples/servo-lag.toml", "--t-range", "--exact"], "--exact"),
        (["examples/marginal-polynomial.toml", "--synthesize"], "--synthesize"),
        (["examples/servo-physical.toml", "--synthesize", "--write-spec", "x.toml"], "--write-spec"),
        (["examples/marginal-polynomial.toml", "--t-range"], "--t-range"),
    ],
)
def test_modes_that_do_not_apply_refuse_in_one_line(capsys, args, field):
    code, out, err = run(capsys, ROOT / args[0], *args[1:])
    assert code == 2 and out == "" and err.startswith(f"kharitonov-check: error: {field}: ") and err.count("\n") == 1


def test_dask_needs_no_samples_for_a_parametric_spec(capsys):
    code, _, err = run(capsys, "--example", "servo", "--dask", "local")
    assert code == 2 and "--samples" in err


# ----------------------------------------------------------------------------
# spec tables
# ----------------------------------------------------------------------------


def test_spec_tables_and_defaults():
    spec = parse_spec(UDE.format(den="J*s^2 + bs*s + ks", T=0.005).replace("a = [0.0, 0.0]\nb_nominal = 2500.0\n", ""))
    d = spec.parametric
    assert spec.kind == "parametric" and spec.target is d
    assert d.reference.am == (25.0, 10.0) and d.reference.bm == 25.0  # pm = (s + 5)^2, bm = Pm(0)
    assert d.b_nominal == pytest.approx(2500.0) and d.a == pytest.approx((212.5, 12.5))  # the midpoint plant
    fixed = parse_spec(UDE.format(den="J*s^2 + bs*s + ks", T=0.005).replace("J = [3.6e-4, 4.4e-4]", "J = 4e-4"))
    assert fixed.parametric.parameters["J"] == (4e-4, 4e-4) and fixed.parametric.coefficient_box_is_exact
    txt = UDE.format(den="J*s^2 + bs*s + ks", T=0.005).replace("[controller]\n", "[controller]\nfilter_num = \"1\"\n"
                                                                  "filter_den = \"(1 + x)^2\"\n")
    d2 = parse_spec(txt).parametric
    assert d2.filter_den == (1.0, 2.0, 1.0) and d2.family().method == "vertices"  # s (s + 2) is special


def test_expressions_replace_coefficient_lists():
    aff = parse_spec("[affine_polynomial]\nconstant = \"s^3 + s^2 + s + 0.9\"\n[affine_polynomial.parameters.q1]\n"
                     "range = [0, 1]\ncoefficients = \"3 s^2 + 3 s\"\n[affine_polynomial.parameters.q2]\n"
                     "range = [0, 1]\ncoefficients = \"3 s^2 + 3 s + 9\"\n")
    assert aff.polytope.constant == (0.9, 1.0, 1.0, 1.0) and aff.polytope.parameters["q1"][1] == (0.0, 3.0, 3.0, 0.0)
    loop = parse_spec("[interval_plant]\nnum_lower = [1.0]\nnum_upper = [2.0]\nden_lower = [1.0, 2.0, 1.0]\n"
                      "den_upper = [1.5, 3.0, 1.0]\n[fixed_controller]\nnum = \"s + 2\"\nden = \"s\"\n")
    assert loop.loop.controller_num == (2.0, 1.0) and loop.loop.controller_den == (0.0, 1.0)
    canon = parse_spec("[plant]\na = [0.0, 0.0]\nf_lower = [0.0, 0.0]\nf_upper = [425.0, 25.0]\nb = 2500.0\n"
                       "[reference]\npm = \"s^2 + 10 s + 25\"\n[controller]\nT = 0.005\n")
    assert canon.design == ku.example("servo").with_k((0.0, 0.0))


@pytest.mark.parametrize(
    "text, field, words",
    [
        (UDE.format(den="J*s^2 + bs*s + ks", T=0.005) + "tau = 1\n", "controller.tau", "unknown key"),
        (UDE.format(den="J*s^2 + bs*s + ks", T=0.005).replace("[parameters]", "[parameters]\ntau = [0, 1]"),
         "parameters.tau", "declared but used in no polynomial"),
        (UDE.format(den="J*s^2 + bs*s + ks", T=0.005).replace('pm = "(s + 5)^2"', 'pm = "(s + 5)^2"\nam = [1.0]'),
         "reference.am", "not both"),
        ("[parameters]\nq = [0, 1]\n[plant]\na = [0.0]\nf_lower = [0.0]\nf_upper = [1.0]\n[reference]\nam = [1.0]\n",
         "parameters.q", "declared but used in no polynomial"),
        ("[plant]\na = [0.0]\nf_lower = [0.0]\nf_upper = [1.0]\n[reference]\nam = [1.0]\n[controller]\na = [0.0]\n",
         "controller.a", "goes with a plant in named parameters"),
        ("[parameters]\nK = [1, 2]\n[interval_plant]\nnum = \"K\"\n[fixed_controller]\nnum = [1.0]\nden = [1.0]\n",
         "interval_plant.den", "missing required key"),
        ("[parameters]\nJ = [1, 2]\n[plant]\nden = \"J*s + 1\"\n", "reference", "missing table"),
        ("[parameters]\nq = [1, 2]\n[polynomial]\np = \"s + q\"\n[plant]\nden = \"s\"\n", "polynomial", "one model"),
        ("[controller]\nfilter_den = \"s + 1\"\n[plant]\na = [0.0]\nf_lower = [0.0]\nf_upper = [1.0]\n[reference]\n"
         "am = [1.0]\n", "controller.filter_den", "prototype in x = T s"),
        ("[parameters]\nJ = true\n[polynomial]\np = \"s + J\"\n", "parameters.J", "expected a range"),
        ("[parameters]\n\"J K\" = [0, 1]\n[polynomial]\np = \"s + 1\"\n", "parameters.'J K'", "parameter names"),
    ],
)
def test_spec_errors_name_the_field(text, field, words):
    with pytest.raises(SpecError) as info:
        parse_spec(text)
    assert info.value.field == field and words in info.value.problem


# ----------------------------------------------------------------------------
# hostile and broken expressions
# ----------------------------------------------------------------------------

HOSTILE = [
    "__import__('pathlib').Path('PWNED').touch()",
    "exec(\"open('PWNED', 'w')\")",
    "J.__class__.__bases__[0].__subclasses__()",
    "lambda: J",
    "(lambda: open('PWNED', 'w'))()",
    "import os",
    "J = 1",
    "J if J else s",
    "[s for s in range(10)]",
    "{'a': 1}",
    "s^100000",
    "s**(10**10)",
    "(s + 1)^(1/2)",
    "s^-1",
    "1" + "0" * 400 + " s",
    "1e400 s",
    "1/0",
    "J/(s + 1)",
    "s @ s",
    "(" * 10000 + "s" + ")" * 10000,
    "s" + " + s" * 5000,
    "(s + J + bs + ks)^31 * (s + 1)^31",
    "\x00",
    "J\u00b2 s",
    "",
]


@pytest.mark.parametrize("expr", HOSTILE, ids=range(len(HOSTILE)))
def test_hostile_expressions_are_refused_fast_and_never_run(expr, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = UDE.format(den="DEN", T=0.005).replace('"DEN"', _toml_string(expr))
    (tmp_path / "spec.toml").write_text(text)
    start = time.perf_counter()
    code = main(["spec.toml"])
    elapsed = time.perf_counter() - start
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("kharitonov-check: error: plant.den: ")
    assert elapsed < 0.5, elapsed
    assert not (tmp_path / "PWNED").exists()


def _toml_string(text: str) -> str:
    """A TOML basic string (escapes for quotes, backslashes and control characters)."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 32:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def test_an_expression_is_data_even_in_the_other_keys(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    bad = "__import__('pathlib').Path('PWNED').touch()"
    for key, table in (("pm", "reference"), ("a", "controller"), ("num", "plant")):
        text = UDE.format(den="J*s^2 + bs*s + ks", T=0.005)
        if key == "pm":
            text = text.replace('pm = "(s + 5)^2"', f"pm = {_toml_string(bad)}")
        elif key == "a":
            text = text.replace("a = [0.0, 0.0]", f"a = {_toml_string(bad)}")
        else:
            text = text.replace('den = "J*s^2 + bs*s + ks"', f'den = "J*s^2 + bs*s + ks"\nnum = {_toml_string(bad)}')
        (tmp_path / "spec.toml").write_text(text)
        assert main(["spec.toml"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"kharitonov-check: error: {table}.{key}: ") and err.count("\n") == 1
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.slow
def test_dask_gives_the_same_verdict(capsys):
    pytest.importorskip("distributed")
    args = [ROOT / "examples/marginal-polynomial.toml", "--budget", "150", "--json"]
    _, here, _ = run(capsys, *args)
    _, there, _ = run(capsys, *args, "--dask", "local")
    assert json.loads(here) == json.loads(there)
