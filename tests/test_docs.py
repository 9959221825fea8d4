"""The documentation is tested: every code block of README.md and docs/*.md runs and shows what it prints.

The conventions are written for authors in docs/README.md ("How the pages are tested"):

* ```` ```python ```` blocks are doctest sessions (``>>>`` / ``...``), each block on its own (with its own
  imports), run in a temporary folder that holds a copy of ``examples/``, with the package's doctest
  flags (NORMALIZE_WHITESPACE, ELLIPSIS, NUMBER).
* ```` ```console ```` blocks are terminal sessions: a line ``$ command`` is followed by what the
  command prints (stdout and stderr as they interleave; ``...`` matches anything); ``# exit N`` at the
  end of the command line is the expected exit status, 0 when absent.  A bare ```` ``` ```` or
  ```` ```sh ```` block without ``$`` holds one command per line, output not shown (the quick start).
  ``kharitonov-check`` runs in-process in the same temporary folder; the other programs a page may name
  are listed in ``NOT_RUN`` with the reason they are not run here.
* ```` ```toml ```` blocks are spec files: each one must parse as a spec (``parse_spec``) unless it
  is marked.  ```` ```text ```` blocks (usage synopses, formulas) are not run.
* ``<!-- not tested: REASON -->`` on the line before a fence marks a block that cannot run here; the
  test is skipped with that reason.

The package's own docstring examples run through ``--doctest-modules``; the last tests here check that
every public name has one.
"""

from __future__ import annotations

import contextlib
import inspect
import doctest
import io
import re
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest
from _pytest.doctest import _get_checker

import kharitonov_ude as ku

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# The flags of the package's doctests (pyproject.toml); NUMBER is pytest's: a float matches to the digits
# written.  pytest's checker implements it (and ALLOW_UNICODE/ALLOW_BYTES), so the pages use it too.
FLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS | doctest.register_optionflag("NUMBER")
CHECKER = _get_checker()

#: Programs a shell block may name that this test does not run, and why.
NOT_RUN = {
    "pip install": "installs the package; these tests run in the environment it made",
    "python -m pytest": "is this test run",
    "python benchmarks/": "benchmarks take minutes; docs/performance.md quotes their figures",
    "kharitonov-paper": "simulates the paper's section 4 for about 15 s; tests/test_paper.py runs it",
}

FENCE = re.compile(r"^```(\w*)\s*$")
MARK = re.compile(r"^<!-- not tested: (.+?) -->$")
EXIT = re.compile(r"\s+#\s*exit (\d+)\s*$")


@dataclass(frozen=True)
class Block:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    text: str
    skip: str | None  # the reason given in a "not tested" mark

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """The fenced code blocks of a Markdown page, with the "not tested" mark before each."""
    lines = page.read_text("utf-8").splitlines()
    found, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m is None:
            i += 1
            continue
        start = i
        j = i + 1
        while j < len(lines) and lines[j] != "```":
            j += 1
        if j == len(lines):
            raise AssertionError(f"{page.name}:{start + 1}: code block is not closed")
        before = next((lines[k] for k in range(start - 1, -1, -1) if lines[k].strip()), "")
        mark = MARK.match(before.strip())
        text = "\n".join(lines[start + 1 : j]) + "\n"
        found.append(Block(page, start + 1, m.group(1), text, mark.group(1) if mark else None))
        i = j + 1
    return found


ALL_BLOCKS = [b for page in PAGES for b in blocks(page)]
RUN_LANGS = {"python", "console", "sh", "", "toml"}


def _params(langs):
    out = []
    for b in ALL_BLOCKS:
        if b.lang in langs:
            marks = [pytest.mark.skip(reason=f"{b.id} marked not tested: {b.skip}")] if b.skip else []
            out.append(pytest.param(b, id=b.id, marks=marks))
    return out


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A temporary working folder with a copy of the repository's examples/."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


# ----------------------------------------------------------------------------
# the shape of the pages
# ----------------------------------------------------------------------------


def test_every_block_has_a_known_kind():
    for b in ALL_BLOCKS:
        assert b.lang in RUN_LANGS | {"text"}, f"{b.id}: unknown code block kind {b.lang!r}; see docs/README.md"
    for page in PAGES:
        text = page.read_text("utf-8")
        # An indented fence (inside a list) would not be found above, so it would not be tested.
        assert not re.search(r"^[ \t]+```", text, re.M), f"{page.name}: indented code fence"


def test_quick_start_is_the_two_commands():
    first = blocks(ROOT / "README.md")[0]
    assert first.text.splitlines() == [
        "pip install . && kharitonov-check --example servo",
        'pip install ".[test]" && python -m pytest',
    ]


def test_readme_is_a_short_guide():
    lines = (ROOT / "README.md").read_text("utf-8").splitlines()
    assert len(lines) <= 250, len(lines)
    assert "## Quick start" in lines


def _reference_list(page: Path) -> set[str]:
    text = page.read_text("utf-8")
    m = re.search(r"^## Reference pages\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert m, f"{page.name} has no '## Reference pages' section"
    return {Path(p).name for p in re.findall(r"\]\(((?:docs/)?[\w.-]+\.md)\)", m.group(1))}


def test_reference_pages_are_listed():
    pages = {p.name for p in (ROOT / "docs").glob("*.md")} - {"README.md"}
    assert _reference_list(ROOT / "README.md") - {"README.md"} == pages
    assert _reference_list(ROOT / "docs" / "README.md") - {"README.md"} == pages


def _anchors(page: Path) -> set[str]:
    """GitHub's anchors of a page's headings: lower case, punctuation dropped, spaces to hyphens."""
    out = set()
    for heading in re.findall(r"^#+ (.+)$", page.read_text("utf-8"), re.M):
        out.add(re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-"))
    return out


def test_relative_links_resolve():
    for page in PAGES:
        for target, anchor in re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]*))?\)", page.read_text("utf-8")):
            if re.match(r"\w+://", target):
                continue
            path = page.parent / target if target else page
            assert path.exists(), f"{page.relative_to(ROOT)}: broken link {target}"
            if anchor:
                assert anchor in _anchors(path), f"{page.relative_to(ROOT)}: no heading #{anchor} in {target or page.name}"


# ----------------------------------------------------------------------------
# python blocks: doctest sessions
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("block", _params({"python"}))
def test_python_block(block, folder):
    assert ">>> " in block.text, f"{block.id}: a python block is a >>> session (or marked not tested)"
    test = doctest.DocTestParser().get_doctest(
        block.text, {"__name__": "docs"}, block.id, str(block.page), block.line
    )
    out = io.StringIO()
    runner = doctest.DocTestRunner(checker=CHECKER, optionflags=FLAGS)
    runner.run(test, out=out.write)
    assert runner.failures == 0, f"{block.id}:\n{out.getvalue()}"


# ----------------------------------------------------------------------------
# shell blocks
# ----------------------------------------------------------------------------


def _session(block: Block) -> list[tuple[str, int, str | None]]:
    """(command, expected exit status, expected output or None) for each command of a shell block."""
    lines = block.text.splitlines()
    if not any(ln.startswith("$ ") for ln in lines):
        return [(ln, 0, None) for ln in lines if ln.strip()]
    steps = []
    for ln in lines:
        if ln.startswith("$ "):
            steps.append([ln[2:], []])
        else:
            assert steps, f"{block.id}: output before the first '$ ' command"
            steps[-1][1].append(ln)
    out = []
    for command, shown in steps:
        m = EXIT.search(command)
        code = int(m.group(1)) if m else 0
        out.append((command, code, "\n".join(shown) + "\n" if shown else None))
    return out


def _run_kharitonov_check(argv: list[str]) -> tuple[int, str]:
    from kharitonov_ude.cli._cli import main

    buffer = io.StringIO()  # one buffer: stdout and stderr in the order they are written
    with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own exits
            code = exc.code
    return int(code or 0), buffer.getvalue()


@pytest.mark.parametrize("block", _params({"console", "sh", ""}))
def test_shell_block(block, folder):
    ran = 0
    for command, code, shown in _session(block):
        for part in command.split("&&"):
            part = part.strip()
            if any(part.startswith(prefix) for prefix in NOT_RUN):
                continue
            words = shlex.split(part, comments=True)
            assert words and words[0] == "kharitonov-check", (
                f"{block.id}: cannot run {part!r}: add the program to NOT_RUN with a reason, or mark the block"
            )
            status, output = _run_kharitonov_check(words[1:])
            ran += 1
            assert status == code, f"{block.id}: {part!r} exited {status}, the page says {code}\n{output}"
            if shown is not None:
                assert CHECKER.check_output(shown, output, FLAGS), (
                    f"{block.id}: {part!r} printed\n{output}\nthe page shows\n{shown}"
                )
    assert ran or all(any(c.strip().startswith(p) for p in NOT_RUN) for c, _, _ in _session(block))


# ----------------------------------------------------------------------------
# toml blocks: specs that parse
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("block", _params({"toml"}))
def test_toml_block_is_a_spec(block):
    spec = ku.parse_spec(block.text, name=block.id)
    assert spec.kind in ("ude", "interval", "interval_plant", "affine_polynomial", "parametric")


# ----------------------------------------------------------------------------
# the package's public names have runnable examples
# ----------------------------------------------------------------------------

PUBLIC_CALLABLES = sorted(name for name in ku.__all__ if callable(getattr(ku, name)))


def _examples(obj) -> list[doctest.Example]:
    doc = inspect.getdoc(obj) or ""
    if not re.search(r"^Examples\n--------$", doc, re.M):
        return []
    return doctest.DocTestParser().get_examples(doc)


def test_public_callables_have_examples():
    missing = [name for name in PUBLIC_CALLABLES if not _examples(getattr(ku, name))]
    assert not missing, f"public names without an 'Examples' section with >>> lines: {missing}"


def test_helpers_are_not_top_level_names():
    # Helpers the package uses itself stay in their modules and are not part of the public namespace.
    from kharitonov_ude._io import atomic_write_bytes, atomic_write_text  # noqa: F401
    from kharitonov_ude.families._model import TransferFunction  # noqa: F401
    from kharitonov_ude.plotting._figure import check_figure, save_figure  # noqa: F401

    for name in ("atomic_write_bytes", "atomic_write_text", "check_figure", "save_figure", "TransferFunction"):
        assert name not in ku.__all__
    assert len(set(ku.__all__)) == len(ku.__all__)
    for name in ku.__all__:
        getattr(ku, name)


def test_readme_spec_is_the_example_file():
    # The worked example shows examples/soft-servo.toml with comments of its own: the same spec.
    shown = next(b for b in blocks(ROOT / "README.md") if b.lang == "toml")
    assert ku.parse_spec(shown.text).design == ku.load_spec(ROOT / "examples" / "soft-servo.toml").design
