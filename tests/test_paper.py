"""The paper's examples (section 4), their metrics, figures, the kharitonov-paper CLI and the notebook."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import kharitonov_ude as ku
import kharitonov_ude.simulation._paper  # noqa: F401  (patched below)
from kharitonov_ude.cli import _paper_cli

ROOT = Path(__file__).resolve().parents[1]
J = 4.0e-4  # servo inertia of section 4.2, kg m^2

# The scenario keys of metrics.json, exactly as in issue 5.
KEYS = [
    "first_order_f1_T10ms",
    "first_order_f2_T10ms",
    "first_order_f1_T100ms",
    "first_order_f1_T1ms",
    "servo_nominal_ude_5ms",
    "servo_nominal_tdc_5ms",
    "servo_robust_ude_5ms",
    "servo_robust_tdc_5ms",
    "servo_robust_ude_1ms",
    "servo_robust_tdc_1ms",
]
SERVO_PAIRS = [("servo_nominal_ude_5ms", "servo_nominal_tdc_5ms"),
               ("servo_robust_ude_5ms", "servo_robust_tdc_5ms"),
               ("servo_robust_ude_1ms", "servo_robust_tdc_1ms")]


@pytest.fixture(scope="module")
def results():
    return ku.run_paper_scenarios()


@pytest.fixture(scope="module")
def metrics(results):
    return ku.paper_metrics(results)


def test_scenario_keys_are_exactly_the_issues(results, metrics):
    assert list(ku.PAPER_SCENARIOS) == KEYS
    assert list(metrics) == KEYS
    for values in metrics.values():
        assert set(values) == {"e_max", "u_tv", "u_max"}
    for name, res in results.items():
        assert res.t[0] == 0.0 and res.t[-1] == pytest.approx(2.0, abs=1e-12), name


def test_unknown_scenario_is_a_spec_error():
    with pytest.raises(ku.SpecError, match="scenario: unknown scenario 'servo'"):
        ku.paper_scenario("servo")


def test_nominal_servo_under_ude_tracks_the_reference_model(results):
    # Nominal plant: nothing to estimate, so x = xm up to round-off (section 4.2.1).
    res = results["servo_nominal_ude_5ms"]
    assert np.max(np.abs(res.e)) < 1e-6
    assert np.max(np.abs(res.ud_hat)) < 1e-9


@pytest.mark.parametrize("ude, tdc", SERVO_PAIRS)
def test_tdc_control_signal_oscillates(metrics, ude, tdc):
    # "oscillations in the control signal" of TDC, none under UDE (sections 4.2.1, 4.2.2)
    assert metrics[tdc]["u_tv"] >= 10 * metrics[ude]["u_tv"]


@pytest.mark.parametrize("controller", ["ude", "tdc"])
def test_robust_tracking_improves_from_5ms_to_1ms(metrics, controller):
    # Fig. 8 vs Fig. 7
    e5 = metrics[f"servo_robust_{controller}_5ms"]["e_max"]
    e1 = metrics[f"servo_robust_{controller}_1ms"]["e_max"]
    assert e1 < e5
    assert e1 < 0.5 * e5


def test_first_order_error_shrinks_in_proportion_to_T(metrics):
    # Fig. 4: "the smaller the time constant ... the better the performances"
    e = {T: metrics[f"first_order_f1_T{ms}ms"]["e_max"] for T, ms in ((0.1, 100), (0.01, 10), (0.001, 1))}
    assert 5 < e[0.1] / e[0.01] < 20
    assert 5 < e[0.01] / e[0.001] < 20
    for T, value in e.items():
        assert 0.5 < value / T < 2.0  # ~ |ud(0)| T with ud(0) = -f cos 0 = -1


def test_f2_degrades_but_not_much(metrics):
    # Fig. 3: "the performance is not degraded too much"
    ratio = metrics["first_order_f2_T10ms"]["e_max"] / metrics["first_order_f1_T10ms"]["e_max"]
    assert 1.0 < ratio < 3.0


@pytest.mark.parametrize("name", ["first_order_f1_T100ms", "first_order_f1_T10ms", "first_order_f1_T1ms", "first_order_f2_T10ms"])
def test_ude_estimate_follows_the_true_lumped_disturbance(results, name):
    # Independent of the simulator: ud = -(f cos x + d) from the stored states.
    res = results[name]
    sc = ku.paper_scenario(name)
    d = np.where(res.t >= 0.5, 0.5, 0.0)
    truth = -(sc.params["f"] * np.cos(res.x[:, 0]) + d)
    assert np.allclose(res.ud[:, 0], truth, atol=1e-9)
    gap = np.abs(res.ud_hat[:, 0] - truth)
    assert gap[0] == pytest.approx(sc.params["f"])  # the estimate starts at 0
    # after the transients a first-order filter lags a slowly varying ud by T |ud'|
    slope = np.gradient(truth, res.t)[-1]
    assert gap[-1] == pytest.approx(sc.time_constant * abs(slope), rel=0.2)


def test_ude_estimate_converges_on_a_longer_run():
    res = ku.paper_scenario("first_order_f1_T10ms").run(t_final=6.0)
    truth = -(np.cos(res.x[:, 0]) + 0.5)
    after_step = res.at(0.5)
    assert abs(res.ud_hat[after_step, 0] - truth[after_step]) > 0.4  # the new disturbance is not yet seen
    assert abs(res.ud_hat[-1, 0] - truth[-1]) < 1e-4


@pytest.mark.parametrize("name", ["servo_robust_ude_5ms", "servo_robust_ude_1ms"])
def test_servo_estimate_matches_spring_and_friction(results, name):
    res = results[name]
    th, om = res.x[:, 0], res.x[:, 1]
    truth = 0.17 * th + 0.01 * om + J * 0.1 * np.sign(om)  # B^+ (-F x - d) for eq. (20): the torque that cancels them
    assert np.allclose(res.ud[:, 0], truth, atol=1e-9)
    assert abs(res.ud_hat[-1, 0] - truth[-1]) < 1e-3 * np.max(np.abs(truth))


def test_scenarios_do_not_import_matplotlib():
    code = (
        "import sys, kharitonov_ude as ku\n"
        "ku.paper_scenario('first_order_f1_T100ms').run()\n"
        "import kharitonov_ude.cli._paper_cli\n"
        "print(sorted(m for m in ('matplotlib', 'scipy', 'sympy', 'cvxpy', 'control') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# ----------------------------------------------------------------------------
# figures and the console script
# ----------------------------------------------------------------------------


def test_figures_have_labels_legends_and_the_reference(results):
    for number in sorted(ku.PAPER_FIGURES):
        fig = ku.paper_figure(number, results)
        axes = fig.get_axes()
        assert axes, number
        for ax in axes:
            assert ax.get_ylabel() and "(" in ax.get_ylabel(), (number, ax.get_title())
            assert ax.get_legend() is not None, (number, ax.get_title())
        assert any(ax.get_xlabel() == "t (s)" for ax in axes)
        if number != 6:  # Fig. 6 shows control signals only
            labels = [line.get_label() for ax in axes for line in ax.get_lines()]
            assert any(label.startswith("reference") for label in labels), number


def test_figure_5_draws_the_ude_round_off_as_zero(results):
    """Under UDE the nominal servo follows the reference model exactly: its error is round-off
    (~1e-16 rad).  It shares the error axis with TDC's (~1e-3 rad), so it is drawn as the zero it is,
    and the legend states its size instead of an autoscaled staircase."""
    e_ude = np.abs(results["servo_nominal_ude_5ms"].e[:, 0]).max()
    e_tdc = np.abs(results["servo_nominal_tdc_5ms"].e[:, 0]).max()
    assert e_ude < 1e-12 < 1e-4 < e_tdc
    fig = ku.paper_figure(5, results)
    ude, tdc = (ax for ax in fig.get_axes() if "theta_m - theta" in ax.get_ylabel())
    assert ude.get_ylim() == tdc.get_ylim()
    lo, hi = ude.get_ylim()
    assert hi - lo > 1e6 * e_ude
    label = ude.get_legend().get_texts()[0].get_text()
    assert "round-off" in label and f"{e_ude:.1g}" in label


@pytest.mark.parametrize("number", [7, 8])
def test_figures_7_and_8_zoom_into_the_tdc_oscillation(results, number):
    """A row zooms into ten periods of L from t = 1 s, on one torque scale for both controllers: TDC's
    torque swings by far more than UDE's there (the oscillation of period L), and the titles say by how much."""
    ude_name, tdc_name = ku.PAPER_FIGURES[number]
    L = ku.paper_scenario(tdc_name).time_constant
    fig = ku.paper_figure(number, results)
    zooms = [ax for ax in fig.get_axes() if ax.get_title().lstrip().startswith("zoom")]
    assert len(zooms) == 2
    swings = []
    for ax, name in zip(zooms, (ude_name, tdc_name)):
        t0, t1 = ax.get_xlim()
        assert t0 <= 1.0 and 1.0 + 10 * L <= t1 < 1.0 + 12 * L
        res = results[name]
        keep = (res.t >= 1.0 - 1e-12) & (res.t <= 1.0 + 10 * L + 1e-12)
        swings.append(np.ptp(res.u[keep, 0]))
        assert f"varies by {swings[-1]:.2g} N m" in ax.get_title()
    assert zooms[0].get_ylim() == zooms[1].get_ylim()
    assert swings[1] > 5 * swings[0]
    lo, hi = zooms[1].get_ylim()
    assert swings[1] > 0.5 * (hi - lo)  # the oscillation fills the panel


@pytest.fixture()
def quick_cli(monkeypatch, results):
    # The CLI's own simulation is the same deterministic code as the fixture's.
    monkeypatch.setattr(ku.simulation._paper, "run_paper_scenarios", lambda: results)


@pytest.mark.slow  # draws and writes every figure of the paper
def test_cli_writes_figures_and_metrics(tmp_path, capsys, quick_cli, metrics):
    out = tmp_path / "new" / "out"
    assert _paper_cli.main([str(out), "--dpi", "40"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([f"fig{i}.png" for i in range(2, 9)] + ["metrics.json"])  # no temp files left
    for i in range(2, 9):
        assert (out / f"fig{i}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    written = json.loads((out / "metrics.json").read_text())
    assert list(written) == KEYS
    assert written == metrics
    assert len(capsys.readouterr().out.splitlines()) == 8


def test_cli_metrics_only(tmp_path, quick_cli):
    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.json"]


@pytest.mark.parametrize("argv, message", [
    ([], "usage error: the following arguments are required: OUTDIR"),
    (["out", "--dpi", "zero"], "usage error: argument --dpi: expected a whole number, got 'zero'"),
    (["out", "--bogus"], "usage error: unrecognized arguments: --bogus"),
])
def test_cli_bad_usage_is_one_line_and_exit_2(capsys, argv, message):
    assert _paper_cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_cli_refuses_a_file_as_outdir(tmp_path, capsys):
    target = tmp_path / "afile"
    target.write_text("keep me")
    assert _paper_cli.main([str(target)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert target.read_text() == "keep me"


def test_cli_refuses_names_outside_outdir(tmp_path):
    with pytest.raises(_paper_cli._UsageError, match="outside OUTDIR"):
        _paper_cli._target(str(tmp_path), "../escape.png")


def test_console_script_is_declared():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["kharitonov-paper"] == "kharitonov_ude.cli._paper_cli:main"


# ----------------------------------------------------------------------------
# the notebook
# ----------------------------------------------------------------------------

NOTEBOOK = ROOT / "notebooks" / "paper_examples.ipynb"


def test_notebook_is_committed_with_outputs_and_uses_the_public_api():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert code and all(cell.outputs for cell in code)
    counts = [cell.execution_count for cell in code]
    assert counts == list(range(1, len(code) + 1))  # executed top to bottom
    assert not any("kharitonov_ude._" in cell.source or "ku._" in cell.source for cell in code)
    images = sum("image/png" in out.get("data", {}) for cell in code for out in cell.outputs)
    assert images >= 7


# The notebook is executed once, by tests/test_notebooks.py (with the others).
