"""Safe output files: temporary file in the same directory, then a rename; no silent overwrite."""

from __future__ import annotations

import os
import stat

import pytest

import kharitonov_ude
from kharitonov_ude import OutputError, SpecError
from kharitonov_ude import _io
from kharitonov_ude._io import atomic_write_bytes, atomic_write_text


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_writes_new_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "report.txt"
    assert atomic_write_text(target, "line 1\nline 2\n") == target
    assert target.read_bytes() == b"line 1\nline 2\n"  # no newline translation
    assert _leftovers(tmp_path) == []
    # helpers of the package, importable from their module but not part of the top-level namespace
    assert "atomic_write_bytes" not in kharitonov_ude.__all__ and "atomic_write_text" not in kharitonov_ude.__all__


def test_new_file_gets_the_usual_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        atomic_write_bytes(tmp_path / "a.png", b"\x89PNG")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.png").stat().st_mode) == 0o644  # not mkstemp's 0600


def test_refuses_to_overwrite_without_force(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    with pytest.raises(SpecError) as info:
        atomic_write_bytes(target, b"new")
    assert info.value.field == str(target)
    assert str(info.value) == f"{target}: file exists; not overwritten without force=True"
    assert target.read_bytes() == b"old"
    assert _leftovers(tmp_path) == []


def test_force_overwrites_and_keeps_the_mode(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    target.chmod(0o640)
    atomic_write_bytes(target, b"new", force=True)
    assert target.read_bytes() == b"new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert _leftovers(tmp_path) == []


def test_a_crash_before_the_rename_leaves_the_old_file_whole(tmp_path, monkeypatch):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    seen = {}

    def crash(src, dst):
        # At the moment of the rename the complete data sits in a temporary file of the same
        # directory and the target is untouched.
        seen["tmp"] = (os.path.dirname(src), open(src, "rb").read())
        seen["target"] = open(dst, "rb").read()
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_io.os, "replace", crash)
    with pytest.raises(OutputError, match="cannot write: No space left on device"):
        atomic_write_bytes(target, b"new" * 1000, force=True)
    assert seen == {"tmp": (str(tmp_path), b"new" * 1000), "target": b"old"}
    assert target.read_bytes() == b"old"
    assert _leftovers(tmp_path) == []


def test_a_failed_write_removes_the_temporary(tmp_path, monkeypatch):
    def fail(fd):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(_io.os, "fsync", fail)
    with pytest.raises(OutputError, match="Input/output error"):
        atomic_write_bytes(tmp_path / "x.bin", b"data")
    assert not (tmp_path / "x.bin").exists()
    assert _leftovers(tmp_path) == []


def test_no_overwrite_race(tmp_path, monkeypatch):
    """A file that appears between the check and the rename is still not overwritten."""
    target = tmp_path / "fig.png"
    real_mkstemp = _io.tempfile.mkstemp

    def mkstemp_then_someone_writes(**kwargs):
        out = real_mkstemp(**kwargs)
        target.write_bytes(b"theirs")
        return out

    monkeypatch.setattr(_io.tempfile, "mkstemp", mkstemp_then_someone_writes)
    with pytest.raises(SpecError, match="file exists"):
        atomic_write_bytes(target, b"mine")
    assert target.read_bytes() == b"theirs"
    assert _leftovers(tmp_path) == []


def test_no_hard_links_falls_back_to_check_then_rename(tmp_path, monkeypatch):
    def no_links(src, dst):
        raise OSError(1, "Operation not permitted")

    monkeypatch.setattr(_io.os, "link", no_links)
    atomic_write_bytes(tmp_path / "a.txt", b"1")
    assert (tmp_path / "a.txt").read_bytes() == b"1"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    "make_target, words",
    [
        (lambda d: d / "missing-dir" / "x.png", "directory"),
        (lambda d: d, "is a directory"),
    ],
)
def test_bad_targets(tmp_path, make_target, words):
    with pytest.raises(SpecError, match=words):
        atomic_write_bytes(make_target(tmp_path), b"x")
    assert _leftovers(tmp_path) == []


def test_bad_data_and_encodings(tmp_path):
    with pytest.raises(SpecError, match="expected bytes"):
        atomic_write_bytes(tmp_path / "a", "text")
    with pytest.raises(SpecError, match="expected text"):
        atomic_write_text(tmp_path / "a", b"bytes")
    with pytest.raises(SpecError, match="cannot encode character 0"):
        atomic_write_text(tmp_path / "a", "\u00e9", encoding="ascii")
    with pytest.raises(SpecError, match="unknown text encoding"):
        atomic_write_text(tmp_path / "a", "x", encoding="no-such-codec")
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------
# kharitonov-paper writes through atomic_write_bytes
# ----------------------------------------------------------------------------


@pytest.fixture()
def cheap_paper(monkeypatch):
    # The writer is under test here, not the simulations (tests/test_paper.py runs those).
    from kharitonov_ude.simulation import _paper

    monkeypatch.setattr(_paper, "run_paper_scenarios", lambda: "results")
    monkeypatch.setattr(_paper, "paper_metrics", lambda results: {"run": results})


def test_paper_cli_does_not_overwrite_without_force(tmp_path, capsys, cheap_paper):
    from kharitonov_ude.cli import _paper_cli

    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet"]) == 0
    metrics = tmp_path / "metrics.json"
    metrics.write_text("edited by hand")
    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == f"kharitonov-paper: usage error: {metrics} exists; not overwritten without --force\n"
    assert metrics.read_text() == "edited by hand"
    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet", "--force"]) == 0
    assert metrics.read_text() == '{\n  "run": "results"\n}\n'
    assert _leftovers(tmp_path) == []


def test_paper_cli_write_failure_is_exit_74(tmp_path, capsys, cheap_paper, monkeypatch):
    # EX_IOERR, as kharitonov-check (issue 22: never 0 or 1; it was 1)
    from kharitonov_ude.cli import _paper_cli

    def full(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_io.os, "link", full)
    monkeypatch.setattr(_io.os, "replace", full)
    assert _paper_cli.main([str(tmp_path), "--no-figures", "--quiet"]) == 74
    err = capsys.readouterr().err
    assert err == f"kharitonov-paper: error: {tmp_path / 'metrics.json'}: cannot write: No space left on device\n"
    assert list(tmp_path.iterdir()) == []


def test_output_error_is_an_os_error(tmp_path, monkeypatch):
    from kharitonov_ude import OutputError

    def refuse(src, dst):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(_io.os, "replace", refuse)
    with pytest.raises(OSError) as info:
        atomic_write_bytes(tmp_path / "x", b"1", force=True)
    assert isinstance(info.value, OutputError) and info.value.errno == 13
    assert info.value.filename == str(tmp_path / "x")
    assert str(info.value) == f"{tmp_path / 'x'}: cannot write: Permission denied"


# ----------------------------------------------------------------------------
# only regular files are replaced; input files are read up to a limit (issue 22)
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("force", [False, True])
def test_an_empty_name_is_refused(tmp_path, monkeypatch, force):
    monkeypatch.chdir(tmp_path)  # Path("") is the current folder: nothing may be written there
    with pytest.raises(SpecError, match="expected a file name, got ''"):
        atomic_write_bytes("", b"x", force=force)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("force", [False, True])
def test_a_fifo_is_never_replaced(tmp_path, force):
    fifo = tmp_path / "out.png"
    os.mkfifo(fifo)
    with pytest.raises(SpecError, match="is a FIFO"):
        atomic_write_bytes(fifo, b"x", force=force)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and _leftovers(tmp_path) == []


def test_a_device_is_never_replaced_even_by_root():
    before = os.lstat("/dev/null")
    with pytest.raises(SpecError, match="is a character device"):
        atomic_write_bytes("/dev/null", b"x", force=True)
    assert os.lstat("/dev/null").st_ino == before.st_ino


def test_force_writes_through_a_symlink(tmp_path):
    (tmp_path / "data").mkdir()
    target = tmp_path / "data" / "real.txt"
    target.write_text("old")
    target.chmod(0o640)
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    atomic_write_text(link, "new", force=True)
    assert link.is_symlink() and target.read_text() == "new" and stat.S_IMODE(target.stat().st_mode) == 0o640
    assert _leftovers(tmp_path) == [] and _leftovers(tmp_path / "data") == []


def test_read_bounded_refuses_devices_and_huge_files_at_once(tmp_path):
    import time

    start = time.monotonic()
    with pytest.raises(SpecError, match="is a character device"):
        _io.read_bounded("/dev/zero")
    big = tmp_path / "big.toml"
    with open(big, "wb") as handle:  # sparse: the size is what matters, not the bytes
        handle.truncate(_io.MAX_INPUT_BYTES + 1)
    with pytest.raises(SpecError, match=f"larger than the limit of {_io.MAX_INPUT_BYTES} bytes"):
        _io.read_bounded(big)
    assert time.monotonic() - start < 5  # refused before reading, not after
    small = tmp_path / "small.toml"
    small.write_bytes(b"x" * 10)
    assert _io.read_bounded(small) == b"x" * 10
