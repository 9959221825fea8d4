"""Cheap limits, checked before any work starts (issue 22, item 2 of "Why": runs that did not end).

Each refusal is one line naming the limit.  Each case runs in a subprocess under a generous timeout: the
old behaviour was to run until killed, so the test fails by timing out, not by a tight timing assertion.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
TIMEOUT = 60  # seconds; each refusal takes well under one (most of it is importing numpy)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "kharitonov_ude", *args], cwd=ROOT, env=ENV, capture_output=True,
                          text=True, timeout=TIMEOUT)


def _python(code):
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=ROOT, env=ENV, capture_output=True,
                          text=True, timeout=TIMEOUT)


def _product_spec(tmp_path, d):
    names = [f"p{i}" for i in range(d)]
    path = tmp_path / f"product{d}.toml"
    path.write_text("[parameters]\n" + "".join(f"{n} = [1, 2]\n" for n in names)
                    + f'[polynomial]\np = "s^2 + ({"*".join(names)})*s + 1"\n')
    return path


@pytest.mark.parametrize("value, words", [("1e99", "about 10^99 members is above the limit of 1000000000000"),
                                          ("10000000000001", "is above the limit of 1000000000000")])
def test_samples_beyond_the_limit_are_refused(value, words):
    done = _cli("--example", "servo", "--samples", value)
    assert done.returncode == 2 and done.stdout == "" and done.stderr.count("\n") == 1
    assert done.stderr.startswith("kharitonov-check: usage error: argument --samples: ") and words in done.stderr


def test_plot_samples_beyond_the_limit_are_refused():
    done = _cli("--example", "servo", "--plot", "x.png", "--plot-samples", "1e9")
    assert done.returncode == 2 and "above the limit of 10000000" in done.stderr and done.stderr.count("\n") == 1
    assert not (ROOT / "x.png").exists()


@pytest.mark.parametrize("path, words", [("/dev/zero", "/dev/zero: is a character device, expected a file"),
                                         ("/dev/urandom", "is a character device")])
def test_a_device_as_the_spec_file_is_refused(path, words):
    done = _cli(path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and words in done.stderr


def test_a_huge_spec_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "huge.toml"
    with open(path, "wb") as handle:
        handle.truncate(10**12)  # sparse: a terabyte that takes no disk
    done = _cli(str(path))
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "larger than the limit of 1048576 bytes for an input file" in done.stderr


@pytest.mark.parametrize("mode", [[], ["--margins"], ["--json"]])
def test_a_product_of_30_parameters_is_refused_before_its_expansion(tmp_path, mode):
    # analysis/_mapping.py expanded the 2^30 terms of (p0 + w0 u0) ... (p29 + w29 u29) before its check
    done = _cli(str(_product_spec(tmp_path, 30)), *mode)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "30 uncertain parameters" in done.stderr and "the mapping test handles at most 8" in done.stderr


def test_the_api_limits():
    done = _python("""
        import kharitonov_ude as ku
        from kharitonov_ude.analysis._parametric_check import mapping_damping
        calls = [lambda: ku.monte_carlo(ku.example("servo"), 10**400),
                 lambda: ku.sample_members(ku.example("servo"), 10**9),
                 lambda: ku.symbolic_pc(n=10**400),
                 lambda: ku.check(ku.UncertainPolynomial(p, names)),
                 lambda: mapping_damping(ku.UncertainPolynomial(p, names).family())]
        names = {f"p{i}": (1, 2) for i in range(30)}
        p = "s^2 + (" + "*".join(names) + ")*s + 1"
        for call in calls:
            try:
                call()
            except ku.SpecError as exc:
                print(exc)
    """)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.splitlines() == [
        "samples: about 10^400 members is above the limit of 1000000000000",
        "count: 1000000000 members is above the limit of 10000000",
        "n: the plant order about 10^400 is above the limit 30",
    ] + ["parameters: 30 uncertain parameters with powers [" + ", ".join(["1"] * 30) + "] make a 30-dimensional "
         "box; the mapping test handles at most 8 (2^D vertices and their pairs per box)"] * 2
