"""The `kharitonov-check` command line: exit codes, JSON keys, one-line errors."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from kharitonov_ude.cli._cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_servo_example_text(capsys):
    code, out, err = run(capsys, "--example", "servo")
    assert code == 0
    assert "ROBUSTLY STABLE" in out and "P22" in out
    assert err == ""


def test_servo_example_json_keys(capsys):
    code, out, _ = run(capsys, "--example", "servo", "--json", "--samples", "2000", "--seed", "5")
    data = json.loads(out)
    assert code == 0 and data["robustly_stable"] is True
    assert [v["name"] for v in data["vertices"]] == ["P11", "P12", "P21", "P22"]
    for v in data["vertices"]:
        assert set(v) >= {"name", "coefficients", "hurwitz", "max_real_part"}
        assert len(v["coefficients"]) == 4  # lowest power first, degree n + 1 = 3
    assert data["counterexample"] is None
    assert data["monte_carlo"]["samples"] == 2004 and data["monte_carlo"]["unstable"] == 0
    assert "unstable_sample" in data["monte_carlo"]


def test_not_robustly_stable_exits_1_with_counterexample(capsys, tmp_path):
    text = (ROOT / "kharitonov_ude/_examples/first-order.toml").read_text().replace("T = 0.01", "T = 2.0")
    spec = tmp_path / "slow.toml"
    spec.write_text(text)
    code, out, _ = run(capsys, str(spec), "--json")
    data = json.loads(out)
    assert code == 1 and data["robustly_stable"] is False
    # the member f, and (issue 11) its characteristic polynomial: Pc = 1 + (1 + T (1 + f)) s + T s^2 at T = 2
    assert data["counterexample"] == {"f": [-2.0], "coefficients": [1.0, -1.0, 2.0]}
    assert data["method"] == "vertices"


def test_first_order_and_interval_examples(capsys):
    assert run(capsys, "--example", "first-order")[0] == 0
    code, out, _ = run(capsys, "--example", "bck-6.1", "--json")
    assert code == 0 and [v["name"] for v in json.loads(out)["vertices"]] == ["K1", "K2", "K3", "K4"]


def test_list_examples(capsys):
    code, out, _ = run(capsys, "--list-examples")
    assert code == 0 and "servo" in out and "first-order" in out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--example", "nope"], "--example: unknown example"),
        ([], "missing SPEC"),
        (["--bogus"], "unrecognized arguments"),
        (["--example", "servo", "--samples", "-3"], "--samples"),
        (["--example", "servo", "--samples", "many"], "--samples"),
        (["/nonexistent/spec.toml"], "no such file"),
        (["x.toml", "--example", "servo"], "not both"),
    ],
)
def test_bad_usage_is_one_line_exit_2(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert words in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_bad_spec_is_one_line_exit_2(capsys, tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text("[plant]\na = [0.0]\nf_lower = [1.0]\nf_upper = [0.0]\n[reference]\nam = [1.0]\n[controller]\nT = 0.1\n")
    code, _, err = run(capsys, str(spec))
    assert code == 2 and err.strip() == "kharitonov-check: error: plant.f_lower[0]: lower bound 1.0 exceeds plant.f_upper[0] = 0.0"


def test_check_needs_T(capsys, tmp_path):
    spec = tmp_path / "noT.toml"
    spec.write_text("[plant]\na = [0.0]\nf_lower = [0.0]\nf_upper = [1.0]\n[reference]\nam = [1.0]\n")
    code, _, err = run(capsys, str(spec))
    assert code == 2 and "controller.T" in err


def test_warning_for_unstable_reference(capsys, tmp_path):
    spec = tmp_path / "w.toml"
    spec.write_text("[plant]\na = [0.0]\nf_lower = [0.0]\nf_upper = [1.0]\n[reference]\nam = [-1.0]\n[controller]\nk = [3.0]\nT = 0.1\n")
    code, out, err = run(capsys, str(spec))
    assert "warning: reference.am: Pm(s) is not Hurwitz" in err
    assert code in (0, 1)


def test_plain_check_imports_no_optional_layer():
    code = (
        "import sys; from kharitonov_ude.cli._cli import main; rc = main(['--example', 'servo']); "
        "heavy = [m for m in ('sympy', 'cvxpy', 'matplotlib', 'scipy', 'dask') if m in sys.modules]; "
        "print(rc, heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "0 []"


def test_the_package_loads_its_modules_on_first_use():
    # the command line and a script that needs one function do not load the synthesis, the worst case,
    # the pictures or the simulation (issue 7's start-up target); every public name still resolves
    code = (
        "import sys, kharitonov_ude as ku; from kharitonov_ude.cli._cli import main; rc = main(['--example', 'servo']); "
        "heavy = ('kharitonov_ude.synthesis._synthesis', 'kharitonov_ude.analysis._worstcase', 'kharitonov_ude.plotting', "
        "'kharitonov_ude.simulation._simulate', 'kharitonov_ude.simulation._controllers', 'kharitonov_ude.stability._region'); "
        "loaded = sorted(m for m in sys.modules if m.startswith(heavy)); "  # the split modules' siblings too
        "print(rc, loaded, all(hasattr(ku, n) for n in ku.__all__))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "0 [] True"
    import kharitonov_ude as ku

    assert set(ku._LAZY) | {"KharitonovError", "KharitonovWarning", "SpecError", "SpecTypeError", "OutputError"} \
        == set(ku.__all__)
    import kharitonov_ude.plotting as plotting

    # the pictures are listed twice (the package cannot import plotting to learn them): the lists agree
    assert set(plotting.__all__) - {"RECTANGLE_ORDER", "check_figure", "check_plot_path", "save_figure"} \
        == set(ku._PLOTTING)
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        ku.not_a_name  # noqa: B018


def test_console_script_or_module_runs():
    exe = shutil.which("kharitonov-check")
    cmd = [exe] if exe else [sys.executable, "-m", "kharitonov_ude"]
    env = dict(os.environ)
    result = subprocess.run(cmd + ["--example", "servo", "--json"], cwd=ROOT, capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["robustly_stable"] is True
