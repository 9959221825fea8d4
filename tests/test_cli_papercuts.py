"""Small things a new user meets on the command line (issue 13): --version, counts written
as 1e6, a built-in example named as a file, --plot's own sample count and its message,
readable exact values, and a max_real_part whose sign agrees with the exact verdict."""

from __future__ import annotations

import json
import math
import re
from decimal import Decimal

import pytest

import kharitonov_ude as ku
from kharitonov_ude.cli import _cli
from kharitonov_ude.cli._cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_version(capsys):
    code, out, err = run(capsys, "--version")
    assert (code, out, err) == (0, f"kharitonov-check {ku.__version__}\n", "")


@pytest.mark.parametrize("text, count", [("2e3", 2000), ("2000", 2000), ("2.0E3", 2000), ("0", 0)])
def test_samples_accept_integer_valued_floats(capsys, text, count):
    code, out, _ = run(capsys, "--example", "servo", "--json", "--samples", text)
    data = json.loads(out)
    assert code == 0
    if count:
        assert data["monte_carlo"]["samples"] == count + 4  # + the 4 corners of the 2-D box
    else:
        assert "monte_carlo" not in data


@pytest.mark.parametrize("text", ["1.5", "1e-3", "inf", "nan", "-1000", "-2.0", "ten"])
def test_samples_refuse_other_numbers(capsys, text):
    code, out, err = run(capsys, "--example", "servo", "--samples", text)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "argument --samples" in err and ("whole number" in err or ">= 0" in err)


@pytest.mark.parametrize("name", ["servo", "servo.toml", "bck-6.1"])
def test_a_missing_file_named_like_an_example_suggests_it(capsys, tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, name)
    stem = name.removesuffix(".toml")
    assert code == 2 and out == ""
    assert err == f"kharitonov-check: error: {name}: no such file; did you mean --example {stem}?\n"


def test_an_existing_file_named_like_an_example_is_read(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "servo").write_text(ku.spec_text(ku.example("first-order")))
    code, out, _ = run(capsys, "servo")
    assert code == 0 and "plant order n = 1" in out


def test_unknown_example_names_the_flag_in_the_cli_only(capsys):
    code, _, err = run(capsys, "--example", "nope")
    assert code == 2 and err.startswith("kharitonov-check: error: --example: unknown example 'nope'")
    with pytest.raises(ku.SpecError) as info:
        ku.example("nope")
    assert info.value.field == "name" and "--" not in str(info.value)


def test_plot_draws_samples_members_unless_plot_samples_and_says_what_it_wrote(capsys, tmp_path, monkeypatch):
    """docs/cli.md: the root cloud of --plot has ``--samples N`` members (default 1000); ``--plot-samples N``
    overrides it (issue 18, item 6: --samples was ignored)."""
    drawn = []
    from matplotlib.figure import Figure

    from kharitonov_ude.plotting import _figure as _plotting

    def spy(target, samples, seed):
        drawn.append(samples)
        return Figure(figsize=(1, 1))  # an empty figure: this test is about the counts and the message

    monkeypatch.setattr(_plotting, "check_figure", spy)
    out = tmp_path / "fig.png"
    code, text, err = run(capsys, "--example", "servo", "--plot", str(out), "--samples", "300")
    assert code == 0 and err == "" and out.exists()
    assert drawn == [300]  # the documented --samples N
    assert text.splitlines()[-1] == f"figure written to {out} (value sets and a root cloud of 300 sampled members)"
    code, text, _ = run(capsys, "--example", "servo", "--plot", str(out), "--force")
    assert code == 0 and drawn[-1] == _cli.PLOT_SAMPLES == 1000  # no --samples: the documented default
    assert text.splitlines()[-1].endswith("a root cloud of 1000 sampled members)")
    code, text, _ = run(capsys, "--example", "servo", "--plot", str(out), "--force", "--plot-samples", "40",
                        "--json", "--samples", "100")
    data = json.loads(text)
    assert code == 0 and drawn[-1] == 40  # --plot-samples overrides --samples for the cloud alone
    assert data["plot"] == {"file": str(out), "samples": 40} and data["monte_carlo"]["samples"] == 104


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--plot-samples", "10"], "--plot-samples only applies together with --plot"),
        (["--force"], "--force only applies together with --plot FILE or --write-spec FILE"),
        (["--margins", "--plot-samples", "10"], "--plot applies to the robustness check"),
        (["--synthesize", "--plot-samples", "10"], "--plot does not combine with --synthesize"),
    ],
)
def test_plot_usage_errors(capsys, argv, words):
    code, out, err = run(capsys, "--example", "servo", *argv)
    assert code == 2 and out == "" and words in err and err.count("\n") == 1


def test_plot_refusal_says_force_in_the_cli_and_force_true_in_the_library(capsys, tmp_path):
    from kharitonov_ude.plotting._figure import check_plot_path

    out = tmp_path / "fig.png"
    out.write_bytes(b"keep")
    with pytest.raises(ku.SpecError) as info:
        check_plot_path(out)
    assert info.value.field == "path" and "force=True" in info.value.problem and "--" not in str(info.value)
    code, _, err = run(capsys, "--example", "servo", "--plot", str(out))
    assert code == 2 and err == f"kharitonov-check: error: --plot: {out} already exists; pass --force to overwrite it\n"


def _long_digit_runs(text: str) -> list[str]:
    return re.findall(r"\d{19,}", text)


def test_margins_exact_is_readable(capsys, tmp_path):
    # The servo at the binary float nearest 0.005, written out in full (a spec's 0.005 is 1/200 exactly, whose
    # box scaling 1204/85 - sqrt(109081)/85 is short): its exact box scaling carries 50-digit integers.
    spec = tmp_path / "servo.toml"
    spec.write_text(ku.spec_text(ku.example("servo")).replace("T = 0.005", f"T = {Decimal(0.005)}"))
    code, out, _ = run(capsys, str(spec), "--margins", "--exact")
    assert code == 0 and "CRootOf" not in out and "sqrt(" not in out
    assert not _long_digit_runs(out), out
    line = next(ln for ln in out.splitlines() if "box scaling" in ln)
    # 15 significant digits of the exact value and its (rounded) minimal polynomial
    match = re.search(r"= (\d+\.\d+) \(root of (x\^2 [^,]*), coefficients rounded\)", line)
    assert match, line
    exact = ku.margins(ku.example("servo").with_T(0.005), exact=True).box_scaling_exact
    assert float(match.group(1)) == pytest.approx(float(exact), rel=1e-14)
    # the rounded polynomial has the value as a root (to its rounding)
    import sympy as sp

    x = sp.Symbol("x")
    poly = sp.sympify(re.sub(r"(\d) x", r"\1*x", match.group(2)).replace("^", "**"), locals={"x": x})
    assert abs(float(poly.subs(x, float(exact)))) < 1e-3 * float(exact) ** 2
    # the JSON keeps the exact value, which sympy reads back
    code, out, _ = run(capsys, str(spec), "--margins", "--exact", "--json")
    assert sp.simplify(sp.sympify(json.loads(out)["box_scaling_exact"]) - exact) == 0


def test_short_exact_values_are_shown_as_they_are(capsys):
    from kharitonov_ude.cli._cli_margins import readable_exact
    import sympy as sp

    assert readable_exact(sp.Integer(1)) == "1"
    assert readable_exact(-sp.Rational(17, 2) + sp.sqrt(33) / 2) == "-17/2 + sqrt(33)/2"
    assert readable_exact(None) == "oo"
    long_rational = sp.Rational(10**30 + 1, 3 * 10**29)
    assert readable_exact(long_rational) == "3.33333333333333 (a rational with a 30-digit denominator)"
    code, out, _ = run(capsys, "--example", "first-order", "--t-range", "--exact")
    assert code == 0 and "T_max = 1 " in out and "exact   (0, 1)" in out


# ----------------------------------------------------------------------------
# max_real_part agrees with the exact verdict
# ----------------------------------------------------------------------------

# (coefficients lowest power first, expected sign of max_real_part, hurwitz)
AXIS_CASES = [
    ([2, 1, 2, 1], 0, False),  # (s + 2)(s^2 + 1): numpy says +4e-16
    ([1, 1, 1, 1], 0, False),  # (s + 1)(s^2 + 1): numpy says -8e-16, which reads as stable
    ([4, 0, 5, 0, 1], 0, False),  # (s^2 + 1)(s^2 + 4)
    ([1, 1, 2, 1, 1], 0, False),  # (s^2 + 1)(s^2 + s + 1)
    ([1, 3, 3, 1], -1, True),  # (s + 1)^3
    ([-1, 1, 1, 1], 1, False),  # a root at s = 0.5437
    ([0, 1, 1], 0, False),  # a root at s = 0
]


def _family(coeffs):
    return ku.IntervalPolynomial(coeffs, coeffs)


@pytest.mark.parametrize("coeffs, sign, hurwitz", AXIS_CASES, ids=[str(c[0]) for c in AXIS_CASES])
def test_max_real_part_has_the_sign_of_the_exact_verdict(coeffs, sign, hurwitz):
    verdict = ku.check_interval_polynomial(_family(coeffs))
    for v in verdict.vertices:
        assert v.hurwitz == hurwitz
        value = v.max_real_part
        assert (value > 0) - (value < 0) == sign, (coeffs, value)
        if sign == 0:
            assert value == 0.0  # exactly, not 1e-16
    lhp, imaginary, rhp = ku.root_counts_exact(coeffs)
    assert (sign == 0) == (imaginary > 0 and rhp == 0)


def test_json_max_real_part_of_a_vertex_on_the_imaginary_axis(capsys, tmp_path):
    spec = tmp_path / "axis.toml"
    spec.write_text("[interval_polynomial]\nlower = [2, 1, 2, 1]\nupper = [2, 1, 2, 1]\n")
    code, out, _ = run(capsys, str(spec), "--json")
    data = json.loads(out)
    assert code == 1 and {v["max_real_part"] for v in data["vertices"]} == {0.0}
    code, out, _ = run(capsys, str(spec))
    assert "NO                    0" in out


def test_a_ude_vertex_on_the_axis_reads_zero(capsys):
    # first-order example at T = T_max = 1: P11 = P12 = s^2 + 1 exactly
    verdict = ku.check_design(ku.example("first-order").with_T(1.0))
    values = {v.name: v.max_real_part for v in verdict.vertices}
    assert values["P11"] == 0.0 and values["P12"] == 0.0 and values["P21"] < 0


def test_near_axis_sign_agrees_with_the_exact_counts():
    # (s + 1)(s^2 + eps s + 1) for tiny eps of both signs: numpy barely sees eps, the exact counts do
    from kharitonov_ude.stability._routh import max_real_parts_agreeing

    for eps in (2.0**-50, -(2.0**-50), 2.0**-52, -(2.0**-52)):
        coeffs = [1.0, 1.0 + eps, 1.0 + eps, 1.0]
        hurwitz = ku.is_hurwitz(coeffs)
        assert hurwitz == (eps > 0)
        (value,) = max_real_parts_agreeing([coeffs], [hurwitz])
        assert (value < 0) == hurwitz and value != 0.0 and math.isfinite(value)
