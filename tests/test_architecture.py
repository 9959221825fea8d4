"""The shape of the package, checked on its source (ast, no imports): layers, import cycles, module size,
shared names.

The layer order is the one the package describes (``kharitonov_ude/__init__.py``, the subpackage
docstrings, DESIGN.md "Shape of the package"): errors and input checks at the bottom, then the stability
tests of single polynomials and segments, the family kinds built on them, the spec files that describe
families, the analyses and the simulation, the synthesis that uses the analyses, the pictures, and the
thin command line over the public API.  A module imports, at module level, only modules of its own layer
or of lower ones.  Imports inside functions keep optional dependencies and heavy modules out of start-up
(a plain ``kharitonov-check`` loads neither sympy, cvxpy, matplotlib nor the worst-case, region,
synthesis or plotting modules: tests/test_cli.py); one that goes up a layer or closes a cycle is a layer
inversion and is allowed only when it is listed, with its reason, in ``INVERSIONS`` below.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "kharitonov_ude"
MAX_LINES = 800

#: Low to high.  Names are the top-level modules and subpackages of kharitonov_ude ("__init__": the package
#: itself, which imports _errors and loads every public name on first use, PEP 562, so it sits at the bottom).
LAYERS = [
    ["__init__", "_errors"],
    ["_validate", "_io", "_parallel", "exact"],  # input checks, atomic files, the dask seam, exact arithmetic
    ["stability"],  # Routh-Hurwitz, segments, one-parameter ranges, root regions
    ["families"],  # the family kinds, their models and the expression reader
    ["spec"],  # spec files and the examples
    ["analysis", "symbolic", "simulation"],  # verdicts, T, margins, worst case; sympy; time domain
    ["synthesis"],  # uses the analyses, the symbolic layer and the simulation's law
    ["plotting"],  # pictures of families and analyses
    ["cli", "__main__"],  # the command lines
]

#: Function-level imports that go up a layer or close a cycle, ``(importer, imported)``; an imported name
#: ending in "." stands for every module of that subpackage.  Each says why it is not a module-level import.
#: None is needed today: the shared pieces sit in the lowest layer that uses them (cli/_common.py,
#: analysis/_margin_types.py, families/_expr.py, the model readers in families/_kinds.py).
INVERSIONS: dict[tuple[str, str], str] = {}

#: Third-party packages a module may import at module level (the others, optional, inside functions only).
MODULE_LEVEL_THIRD_PARTY = {"numpy": "everywhere", "sympy": "symbolic/"}


def _name(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts) or "__init__"


MODULES = {_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
TREES = {name: ast.parse(path.read_text(encoding="utf-8"), str(path)) for name, path in MODULES.items()}


def _layer(module: str) -> int:
    head = module.split(".")[0]
    for i, names in enumerate(LAYERS):
        if head in names:
            return i
    raise AssertionError(f"{module}: not in LAYERS (add its subpackage to the list in tests/test_architecture.py)")


def _package_of(module: str) -> list[str]:
    if module == "__init__":
        return []
    parts = module.split(".")
    return parts if MODULES[module].name == "__init__.py" else parts[:-1]


def _resolve(module: str, node: ast.ImportFrom) -> str | None:
    """The kharitonov_ude module (relative name) that ``from X import ...`` reads, or None for other packages."""
    if node.level == 0:
        if not (node.module or "").startswith("kharitonov_ude"):
            return None
        base = node.module.split(".")[1:]
    else:
        package = _package_of(module)
        base = package[: len(package) - (node.level - 1)] + (node.module.split(".") if node.module else [])
    return ".".join(base) or "__init__"


def _imports(module: str):
    """``(imported module, imported name or None, line, at module level)`` of every import of the package's
    own modules in ``module`` (``from pkg import submodule`` counts as importing the submodule)."""
    out = []

    def visit(nodes, top: bool):
        for node in nodes:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                visit(node.body, False)
                continue
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == "kharitonov_ude":
                        target = ".".join(alias.name.split(".")[1:]) or "__init__"
                        out.append((target, None, node.lineno, top))
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(module, node)
                if base is not None:
                    for alias in node.names:
                        sub = alias.name if base == "__init__" else f"{base}.{alias.name}"
                        if sub in MODULES:
                            out.append((sub, None, node.lineno, top))
                        else:
                            out.append((base, alias.name, node.lineno, top))
            for child in ("body", "orelse", "handlers", "finalbody"):
                inner = getattr(node, child, None)
                if isinstance(inner, list) and not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    visit(inner, top)

    visit(TREES[module].body, True)
    return [(target, name, line, top) for target, name, line, top in out if target != module]


IMPORTS = {m: _imports(m) for m in MODULES}


def _graph(include_function_level: bool, skip_documented: bool = False) -> dict[str, set[str]]:
    graph = {m: set() for m in MODULES}
    for m, imports in IMPORTS.items():
        for target, _, _, top in imports:
            if top or (include_function_level and not (skip_documented and _documented(m, target))):
                graph[m].add(target)
    return graph


def _documented(importer: str, imported: str) -> bool:
    return any(importer == a and (imported == b or (b.endswith(".") and imported.startswith(b))) for a, b in INVERSIONS)


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a path ``[a, b, ..., a]``, or None."""
    state, stack = {}, []

    def visit(v):
        state[v] = 1
        stack.append(v)
        for w in sorted(graph[v]):
            if state.get(w) == 1:
                return stack[stack.index(w):] + [w]
            if w not in state:
                found = visit(w)
                if found:
                    return found
        state[v] = 2
        stack.pop()
        return None

    for v in sorted(graph):
        if v not in state:
            found = visit(v)
            if found:
                return found
    return None


def _reaches(graph, start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        v = todo.pop()
        if v == goal:
            return True
        if v not in seen:
            seen.add(v)
            todo.extend(graph[v])
    return False


# ----------------------------------------------------------------------------
# the checks
# ----------------------------------------------------------------------------


def test_no_module_is_over_800_lines():
    long = {m: n for m, p in MODULES.items() if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines (split them along their sections): {long}"


def test_every_module_has_a_layer():
    for m in MODULES:
        _layer(m)


def test_module_level_imports_have_no_cycle():
    assert _cycle(_graph(False)) is None, " -> ".join(_cycle(_graph(False)))


def test_module_level_imports_go_down_the_layers():
    upward = [f"{m}:{line} imports {t} ({LAYERS[_layer(t)][0]} layer above {LAYERS[_layer(m)][0]})"
              for m, imports in IMPORTS.items() for t, _, line, top in imports if top and _layer(t) > _layer(m)]
    assert not upward, "\n".join(upward)


def test_function_level_imports_that_invert_the_layers_are_documented():
    # a function-level import that goes up a layer, or that closes a cycle once the documented
    # inversions are set aside, must be listed in INVERSIONS with its reason
    graph = _graph(True, skip_documented=True)
    undocumented = []
    for m, imports in IMPORTS.items():
        for t, _, line, top in imports:
            if top or _documented(m, t):
                continue
            if _layer(t) > _layer(m):
                undocumented.append(f"{m}:{line} imports {t}, a layer above")
    assert not undocumented, "\n".join(undocumented)
    cycle = _cycle(graph)
    assert cycle is None, "import cycle through function-level imports: " + " -> ".join(cycle)


def test_every_documented_inversion_is_still_needed():
    # an entry whose import is gone, or that now goes down without closing a cycle, is removed from the list
    full = _graph(True)
    for a, b in INVERSIONS:
        edges = [t for t, _, _, top in IMPORTS[a] if not top and _documented(a, t) and t.startswith(b.rstrip("."))]
        assert edges, f"INVERSIONS lists {a} -> {b}, which is no longer imported"
        assert any(_layer(t) > _layer(a) or _reaches(full, t, a) for t in edges), \
            f"INVERSIONS lists {a} -> {b}, which neither goes up a layer nor closes a cycle any more"


def test_no_private_name_is_imported_from_another_module():
    # modules share code through public names; `from .x import _y` of a function or constant is a reach into
    # another module (private submodules, `from ..exact import _realroots`, are modules, not names)
    found = [f"{m}:{line} imports {name} from {t}" for m, imports in IMPORTS.items()
             for t, name, line, _ in imports if name and name.startswith("_") and not name.startswith("__")]
    assert not found, "\n".join(found)


def _attributes_defined(tree) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                targets = item.targets if isinstance(item, ast.Assign) else \
                    [item.target] if isinstance(item, ast.AnnAssign) else []
                names.update(t.id for t in targets if isinstance(t, ast.Name))
        if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        if isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "__setattr__" and len(node.args) > 1 \
                and isinstance(node.args[1], ast.Constant):
            names.add(node.args[1].value)  # object.__setattr__(self, "_x", ...) in frozen dataclasses
    return names


def test_no_private_attribute_is_reached_across_modules():
    # obj._x where _x is not defined in this module (a method or attribute of another module's class, or a
    # private name of another module reached through the module object)
    defined = {m: _attributes_defined(tree) for m, tree in TREES.items()}
    found = []
    for m, tree in TREES.items():
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Load) and node.attr.startswith("_") \
                    and not node.attr.startswith("__") and node.attr not in defined[m]:
                if any(node.attr in d for other, d in defined.items() if other != m):
                    found.append(f"{m}:{node.lineno} reads {ast.unparse(node)}")
    assert not found, "\n".join(found)


def test_optional_dependencies_are_imported_inside_functions():
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    found = []
    for m, tree in TREES.items():
        for node in tree.body:
            if isinstance(node, ast.Import):
                heads = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                heads = [node.module.split(".")[0]]
            else:
                continue
            for head in heads:
                if head in stdlib or head == "kharitonov_ude":
                    continue
                where = MODULE_LEVEL_THIRD_PARTY.get(head)
                if where != "everywhere" and not (where and MODULES[m].relative_to(PACKAGE).as_posix().startswith(where)):
                    found.append(f"{m}:{node.lineno} imports {head} at module level")
    assert not found, "\n".join(found)


@pytest.mark.parametrize("module", ["stability._regions", "analysis._worstcase", "stability._routh",
                                    "simulation._simulate"])
def test_the_split_modules_still_export_their_public_names(module):
    # the fronts of the split modules keep every name importable from where it was
    import importlib

    front = importlib.import_module(f"kharitonov_ude.{module}")
    assert front.__all__ and all(hasattr(front, name) for name in front.__all__)


def test_the_checker_sees_a_cycle_and_an_upward_import(monkeypatch):
    # the checks above can fail: a made-up graph with a cycle, and a layer lookup of an upper module
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
    assert _layer("cli._cli") > _layer("families._model") > _layer("_validate")
    monkeypatch.setitem(INVERSIONS, ("_validate", "families."), "a made-up entry: the prefix covers the subpackage")
    assert _documented("_validate", "families._model") and not _documented("families._model", "_validate")


@pytest.mark.parametrize("old, new, name", [
    ("analysis._margins", "analysis._margin_types", "Margins"),
    ("spec._expr", "families._expr", "parse_polynomial"),
    ("spec._expr", "families._expr", "MAX_DEGREE"),
    ("spec._spec", "_io", "example_names"),
    ("cli._cli", "cli._common", "run_monte_carlo"),
    ("cli._cli", "cli._common", "PLOT_SAMPLES"),
])
def test_a_moved_name_is_still_importable_from_where_it_was(old, new, name):
    # the pieces moved down to break the layer inversions keep their old import paths, and the package's
    # public name (PEP 562 map) is the same object
    import importlib

    import kharitonov_ude

    moved = getattr(importlib.import_module(f"kharitonov_ude.{new}"), name)
    assert getattr(importlib.import_module(f"kharitonov_ude.{old}"), name) is moved
    if name in kharitonov_ude.__all__:
        assert getattr(kharitonov_ude, name) is moved
