"""Read the error table of docs/errors.md and turn each row's example into CLI arguments.

The table is the one whose header is ``| Bad input | Example | What the CLI prints on stderr | Exit |``
(other tables on the page are left alone).

The Example column is one of:

* ``args: ...`` -- command-line arguments (split on spaces);
* ``path: NAME`` -- a spec path that is given as it is (e.g. a file that does not exist);
* ``file: TEXT`` -- the whole spec file; ``\\n`` is a newline and ``\\xNN`` a raw byte;
* ``file: TEXT ++ ARGS`` (or an edit followed by `` ++ ARGS``) -- the spec, then more arguments
  (``--t-range``...), split on spaces;
* edits of a built-in example, separated by ``; ``: ``[table] key = value`` sets a key
  (replacing it if present), ``[table] -key`` deletes it, ``-[table]`` deletes a table,
  ``[table.sub] key = value`` adds a new table, ``key = value`` adds a top-level key.
  The example edited is ``bck-6.1`` when an edit names ``[interval_polynomial]``, else ``servo``.

Nothing here is evaluated: values are copied into the TOML text verbatim.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from kharitonov_ude.spec._spec import example_text

ERRORS_PAGE = Path(__file__).resolve().parent.parent / "docs" / "errors.md"
HEADER = ["Bad input", "Example", "What the CLI prints on stderr", "Exit"]


@dataclass(frozen=True)
class Row:
    bad_input: str
    example: str
    stderr: str
    exit_code: int


def _cells(line: str) -> list[str]:
    # Split on unescaped pipes; "\|" stands for a literal pipe inside a cell.
    parts = re.split(r"(?<!\\)\|", line.strip())[1:-1]
    return [p.strip().replace("\\|", "|") for p in parts]


def _code(cell: str) -> str:
    spans = re.findall(r"`([^`]*)`", cell)
    if len(spans) != 1:
        raise AssertionError(f"expected one code span in table cell {cell!r}")
    return spans[0]


def read_table(page: Path = ERRORS_PAGE) -> list[Row]:
    """The rows of the CLI error table of ``docs/errors.md``."""
    lines = page.read_text("utf-8").splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("|") and _cells(ln) == HEADER]
    if len(starts) != 1:
        raise AssertionError(f"{page.name}: expected one table with the header {HEADER}, found {len(starts)}")
    end = next((i for i in range(starts[0], len(lines)) if not lines[i].startswith("|")), len(lines))
    header, rule, *body = lines[starts[0] : end]
    rows = []
    for line in body:
        bad, example, stderr, code = _cells(line)
        messages = [_code(part) for part in stderr.split("<br>")]
        rows.append(Row(bad, _code(example), "\n".join(messages), int(code)))
    return rows


def _set_key(lines: list[str], table: str, key: str, value: str | None) -> list[str]:
    header = f"[{table}]"
    if header not in lines:
        if value is None:
            raise AssertionError(f"no table {header} to delete {key} from")
        return lines + ["", header, f"{key} = {value}"]
    start = lines.index(header) + 1
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("[")), len(lines))
    for i in range(start, end):
        if re.match(rf"{re.escape(key)}\s*=", lines[i]):
            return lines[:i] + ([] if value is None else [f"{key} = {value}"]) + lines[i + 1 :]
    if value is None:
        raise AssertionError(f"no key {key} in {header}")
    return lines[:end] + [f"{key} = {value}"] + lines[end:]


def _delete_table(lines: list[str], table: str) -> list[str]:
    start = lines.index(f"[{table}]")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    return lines[:start] + lines[end:]


def edited_example(example: str) -> str:
    """The TOML text an edit-style example describes."""
    edits = example.split("; ")
    base = "bck-6.1" if any("[interval_polynomial]" in e for e in edits) else "servo"
    lines = example_text(base).splitlines()
    for edit in edits:
        if m := re.fullmatch(r"-\[([\w.]+)\]", edit):
            lines = _delete_table(lines, m.group(1))
        elif m := re.fullmatch(r"\[([\w.]+)\] -(\w+)", edit):
            lines = _set_key(lines, m.group(1), m.group(2), None)
        elif m := re.fullmatch(r"\[([\w.]+)\] (\w+) = (.*)", edit):
            lines = _set_key(lines, m.group(1), m.group(2), m.group(3))
        elif m := re.fullmatch(r"(\w+) = (.*)", edit):
            lines = [edit] + lines
        else:
            raise AssertionError(f"cannot read the example edit {edit!r}")
    return "\n".join(lines) + "\n"


def cli_arguments(example: str, folder: Path) -> list[str]:
    """CLI arguments for a row's example; spec files are written into ``folder`` as spec.toml."""
    if example.startswith("args: "):
        return example[len("args: ") :].split(" ")
    if example.startswith("path: "):
        return [example[len("path: ") :]]
    if " ++ " in example:
        spec, more = example.split(" ++ ", 1)
        return cli_arguments(spec, folder) + more.split(" ")
    if example.startswith("file: "):
        raw = example[len("file: ") :].encode("ascii").decode("unicode_escape").encode("latin-1")
    else:
        raw = edited_example(example).encode("utf-8")
    (folder / "spec.toml").write_bytes(raw)
    return ["spec.toml"]
