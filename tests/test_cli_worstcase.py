"""``kharitonov-check --worst-case`` (issue 12): the JSON keys, the text report, and the refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import kharitonov_ude as ku
from kharitonov_ude.cli._cli import main

ROOT = Path(__file__).resolve().parents[1]

PI_LOOP = """[fixed_controller]
num = [2.0, 1.0]
den = [0.0, 1.0]
[interval_plant]
num_lower = [1.0]
num_upper = [2.0]
den_lower = [1.0, 2.0, 1.0]
den_upper = [1.5, 3.0, 1.0]
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_ude_json_keys_and_value(capsys):
    code, out, _ = run(capsys, "--example", "servo", "--worst-case", "--json")
    data = json.loads(out)
    assert code == 0 and {"disturbance_peak", "disturbance_frequency"} <= set(data)
    # the worst member is the corner f = 0: |Y/D(jw)| = |T jw| / |(1 + T jw)(jw + 5)^2|, largest near w = 5:
    # 5 T / (50 |1 + 5 T j|) with T = 0.005 (hand-derived, also an upper bound of every member)
    T = 0.005
    assert data["disturbance_peak"] == pytest.approx(5 * T / (50 * abs(1 + 5j * T)), rel=1e-3)
    assert data["disturbance_frequency"] == pytest.approx(5.0, rel=2e-3)


def test_loop_json_keys(capsys, tmp_path):
    spec = tmp_path / "pi.toml"
    spec.write_text(PI_LOOP)
    code, out, _ = run(capsys, str(spec), "--worst-case", "--json")
    data = json.loads(out)
    assert code == 0
    assert {"sensitivity_peak", "complementary_peak", "gain_margin_lower", "gain_margin_upper", "phase_margin"} <= set(data)
    assert data["robustly_stable"] is True
    # a PI controller around a second-order plant: every gain factor k > 0 keeps it stable (s^3 + ... : the
    # Hurwitz conditions of s Dp + k Nc Np hold for all k > 0 at every vertex), so no margin bounds it
    assert data["gain_margin_lower"] is None and data["gain_margin_upper"] is None
    assert data["sensitivity_peak"] > 1 and 0 < data["phase_margin"] < 90
    # the same numbers as the API
    assert data == json.loads(json.dumps(ku.worst_case(ku.load_spec(spec).loop).to_dict()))


def test_text_report(capsys, tmp_path):
    spec = tmp_path / "pi.toml"
    spec.write_text(PI_LOOP)
    code, out, _ = run(capsys, str(spec), "--worst-case")
    assert code == 0 and "sensitivity peak" in out and "phase margin" in out and "gain margins" in out


def test_unstable_loop_reports_infinite_peaks(capsys):
    code, out, _ = run(capsys, str(ROOT / "examples" / "gkt-loop.toml"), "--worst-case", "--json")
    data = json.loads(out)
    assert code == 0 and data["robustly_stable"] is False and data["sensitivity_peak"] is None


@pytest.mark.parametrize("argv, text", [
    (["--example", "bck-6.1", "--worst-case"], "--worst-case: needs a UDE design"),
    (["--example", "servo", "--worst-case", "--margins"], "--worst-case does not combine"),
    (["--example", "servo", "--worst-case", "--samples", "10"], "not to --worst-case"),
])
def test_refusals_are_one_line_exit_2(capsys, argv, text):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and text in err and len(err.strip().splitlines()) == 1


def test_api_refuses_other_kinds():
    with pytest.raises(ku.SpecError, match="worst case in frequency"):
        ku.worst_case(ku.example("bck-6.1"))
