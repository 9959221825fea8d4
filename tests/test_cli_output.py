"""Every answer is written or its loss reported (issue 22, item 4 of "Why", item 3 of "What to build").

Each case runs the command line in a subprocess (``python -m kharitonov_ude`` from the worktree), since
what is under test is the process: its exit status, its stderr and what the interpreter does at exit.
Exit statuses: 74 (EX_IOERR) when stdout or a file cannot be written, 141 (128 + SIGPIPE) when stdout is
a pipe closed early, 130 (128 + SIGINT) on Ctrl-C; docs/cli.md documents them.
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from kharitonov_ude.cli._exit import EXIT_BROKEN_PIPE, EXIT_INTERRUPTED, EXIT_IO_ERROR

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
CHECK = [sys.executable, "-m", "kharitonov_ude"]
TIMEOUT = 120  # generous: the machine may be busy; the runs themselves take about a second


def _run(args, **kwargs):
    kwargs.setdefault("capture_output", True)
    return subprocess.run(CHECK + list(args), cwd=ROOT, env=ENV, text=True, timeout=TIMEOUT, **kwargs)


def _one_line(err: str) -> bool:
    return err.count("\n") == 1 and "Traceback" not in err


def test_the_exit_statuses_are_the_conventional_ones():
    # sysexits.h EX_IOERR; a shell's 128 + signal number
    assert (EXIT_IO_ERROR, EXIT_INTERRUPTED, EXIT_BROKEN_PIPE) == (74, 128 + signal.SIGINT, 128 + signal.SIGPIPE)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
@pytest.mark.parametrize("args", [["--json"], []])
def test_stdout_full_is_exit_74_with_one_line(args):
    with open("/dev/full", "w") as full:
        done = _run(["--example", "servo", *args], stdout=full, stderr=subprocess.PIPE, capture_output=False)
    assert done.returncode == 74, done.stderr
    assert done.stderr == "kharitonov-check: error: cannot write the output: No space left on device\n"


def test_stdout_closed_is_exit_74_before_any_work():
    done = _run(["--example", "servo", "--json"], stdout=None, capture_output=False, stderr=subprocess.PIPE,
                preexec_fn=lambda: os.close(1))
    assert done.returncode == 74
    assert done.stderr == "kharitonov-check: error: cannot write the output: standard output is closed\n"


def test_a_pipe_closed_before_the_output_ends_quietly():
    proc = subprocess.Popen(CHECK + ["--example", "servo", "--json", "--samples", "100"], cwd=ROOT, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # the reader is gone before the child writes anything
    err = proc.stderr.read()
    assert proc.wait(TIMEOUT) == EXIT_BROKEN_PIPE
    assert err == ""  # no BrokenPipeError traceback, no "Exception ignored" at exit


def test_piped_into_head_ends_quietly():
    # The shell's case of issue 18 ("Why" 8): the exit status is 141 or, if head was slower than the
    # writer, 0; stderr is empty either way.
    command = f"{' '.join(CHECK)} --example bck-6.1 --json --samples 10 | head -c 1 > /dev/null"
    done = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=ROOT, env=ENV, capture_output=True,
                          text=True, timeout=TIMEOUT)
    assert done.returncode in (0, EXIT_BROKEN_PIPE) and done.stderr == ""


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # as in a terminal, whatever the test runner ignores


def _wait_for_cpu(proc, seconds: float) -> None:
    """Until ``proc`` has used ``seconds`` of CPU (Linux /proc), or 4 s of wall time elsewhere."""
    stat_file = Path(f"/proc/{proc.pid}/stat")
    if not stat_file.exists():
        time.sleep(4.0)
        return
    tick = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline and proc.poll() is None:
        fields = stat_file.read_text().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:  # utime + stime
            return
        time.sleep(0.1)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_ctrl_c_is_one_line_and_exit_130():
    # A Monte Carlo of 10^9 members runs for a minute or more; interrupt it after it has started.
    proc = subprocess.Popen(CHECK + ["--example", "servo", "--samples", "1000000000"], cwd=ROOT, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)
    _wait_for_cpu(proc, 3.0)  # the imports take about 1 s of CPU; by 3 s the Monte Carlo runs, however busy the machine
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 130, err
    assert err == "kharitonov-check: interrupted\n"


@pytest.mark.parametrize("flag", ["--plot", "--write-spec"])
def test_an_empty_output_path_is_refused(flag):
    extra = ["--synthesize"] if flag == "--write-spec" else []
    done = _run(["--example", "servo", *extra, flag, ""])
    assert done.returncode == 2 and done.stdout == "" and _one_line(done.stderr)
    assert done.stderr == f"kharitonov-check: usage error: argument {flag}: expected a file name, got ''\n"


def _special(tmp_path, kind):
    if kind == "fifo":
        path = tmp_path / "fig.png"
        os.mkfifo(path)
        return path, "is a FIFO (named pipe), not a regular file"
    if kind == "directory":
        path = tmp_path / "fig.png"
        path.mkdir()
        return path, "is a directory"
    if kind == "device":  # as root the old code replaced the node itself
        return Path("/dev/null"), "is a character device, not a regular file"
    if kind == "link to a fifo":
        os.mkfifo(tmp_path / "pipe")
        (tmp_path / "fig.png").symlink_to(tmp_path / "pipe")
        return tmp_path / "fig.png", "is a FIFO (named pipe), not a regular file"
    raise AssertionError(kind)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@pytest.mark.parametrize("kind", ["fifo", "directory", "device", "link to a fifo"])
def test_force_refuses_what_is_not_a_regular_file(tmp_path, kind):
    path, words = _special(tmp_path, kind)
    before = os.lstat(path)
    done = _run(["--example", "servo", "--plot", str(path), "--force", "--plot-samples", "10"])
    assert done.returncode == 2 and done.stdout == "" and _one_line(done.stderr), done.stderr
    assert words in done.stderr
    after = os.lstat(path)
    assert (after.st_ino, stat.S_IFMT(after.st_mode)) == (before.st_ino, stat.S_IFMT(before.st_mode))


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_force_writes_through_a_symlink_to_its_target(tmp_path):
    target = tmp_path / "real.png"
    target.write_bytes(b"old")
    link = tmp_path / "fig.png"
    link.symlink_to(target)
    done = _run(["--example", "servo", "--plot", str(link), "--force", "--plot-samples", "10"])
    assert done.returncode == 0, done.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)  # the link is still the link
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # and the file it points to is the figure
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png", "real.png"]  # no temporary left


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_without_force_a_symlink_is_an_existing_file(tmp_path):
    (tmp_path / "fig.png").symlink_to(tmp_path / "nowhere.png")
    done = _run(["--example", "servo", "--plot", str(tmp_path / "fig.png")])
    assert done.returncode == 2 and "already exists" in done.stderr and _one_line(done.stderr)
    assert not (tmp_path / "nowhere.png").exists()


# ----------------------------------------------------------------------------
# a file that cannot be written: exit 74 (in-process, the file system failure is simulated)
# ----------------------------------------------------------------------------


def _disk_full(monkeypatch):
    from kharitonov_ude import _io

    def full(*args):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(_io.os, "link", full)
    monkeypatch.setattr(_io.os, "replace", full)


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
def test_a_plot_that_cannot_be_written_is_exit_74(tmp_path, capsys, monkeypatch):
    from kharitonov_ude.cli._cli import main

    _disk_full(monkeypatch)
    target = tmp_path / "fig.png"
    assert main(["--example", "servo", "--plot", str(target), "--plot-samples", "10"]) == 74
    out, err = capsys.readouterr()
    assert out == "" and err == f"kharitonov-check: error: {target}: cannot write: No space left on device\n"
    assert list(tmp_path.iterdir()) == []


def test_a_spec_that_cannot_be_written_is_exit_74(tmp_path, capsys, monkeypatch):
    from kharitonov_ude.cli import _cli
    from kharitonov_ude.spec._spec import example_spec

    class Designed:  # the synthesis is tested elsewhere; here only what happens to its file
        robustly_stable, status, T, T_design = True, "converged", 0.01, 0.009
        design = example_spec("servo").design

    _disk_full(monkeypatch)
    args = _cli.build_parser().parse_args(["--example", "servo", "--synthesize", "--write-spec",
                                           str(tmp_path / "out.toml")])
    with pytest.raises(OSError) as info:
        _cli._write_spec(example_spec("servo"), Designed, args)
    assert info.value.errno == errno.ENOSPC and list(tmp_path.iterdir()) == []
    from kharitonov_ude.cli._exit import run_guarded

    def body():
        _cli._write_spec(example_spec("servo"), Designed, args)
        return 0

    assert run_guarded("kharitonov-check", body) == 74
    assert capsys.readouterr().err == (f"kharitonov-check: error: {tmp_path / 'out.toml'}: cannot write: "
                                       "No space left on device\n")


def test_paper_cli_with_stdout_closed_needs_quiet(tmp_path, capsys, monkeypatch):
    from kharitonov_ude.cli import _paper_cli
    from kharitonov_ude.simulation import _paper

    monkeypatch.setattr(_paper, "run_paper_scenarios", lambda: "results")
    monkeypatch.setattr(_paper, "paper_metrics", lambda results: {"run": results})
    monkeypatch.setattr(sys, "stdout", None)
    assert _paper_cli.main([str(tmp_path), "--no-figures"]) == 74
    assert "standard output is closed" in capsys.readouterr().err and list(tmp_path.iterdir()) == []
    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet"]) == 0
    assert (tmp_path / "metrics.json").exists()
