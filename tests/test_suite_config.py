"""How the test suite is run: the default run leaves out the tests marked slow, CI runs them
too with a derandomised hypothesis profile, and the README's test command is what CI runs."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]
COMMAND = 'pip install ".[test]" && python -m pytest'


def _ci_lines() -> list[str]:
    return [ln.strip() for ln in (ROOT / ".ci" / "run").read_text().splitlines() if ln.strip() and not ln.startswith("#")]


def test_ci_runs_the_readme_command_as_written_then_the_slow_tests():
    assert COMMAND in (ROOT / "README.md").read_text()
    lines = _ci_lines()
    assert COMMAND in lines
    after = lines[lines.index(COMMAND) + 1 :]
    assert "python -m pytest -m slow" in after
    before = lines[: lines.index(COMMAND)]
    assert "export HYPOTHESIS_PROFILE=ci" in before


def test_slow_marker_is_registered_and_deselected_by_default():
    options = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert any(m.startswith("slow:") for m in options["markers"])
    assert "-m 'not slow'" in options["addopts"]


def test_ci_profile_is_derandomised():
    assert settings.get_profile("ci").derandomize
    assert not settings.get_profile("default").derandomize


def test_each_notebook_is_executed_by_one_test_only():
    runners = [p.name for p in (ROOT / "tests").glob("test_*.py") if re.search(r"NotebookClient\(", p.read_text())]
    assert runners == ["test_notebooks.py"], runners
