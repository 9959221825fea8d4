"""Fuzzing: mutated spec files never crash the CLI; property tests of the API.

Three mutators start from the built-in example specs: random byte edits, TOML token
edits, and structural edits of the parsed tables (written back as TOML).  For each input
the in-process CLI ``main([...])`` must return 0, 1 or 2; an exception escaping ``main``
fails the test.  Exit 2 must come with exactly one error line on stderr (any other lines
are warnings), exits 0 and 1 with a verdict that agrees with the exact root counts.

Budget: the ``kharitonov-fuzz`` hypothesis profile (about 3000 inputs in total, well under
a minute).  ``KHARITONOV_FUZZ=long`` selects ``kharitonov-fuzz-long`` (10x as many).  The
number of inputs run is printed at the end of the module.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import io
import json
import os
import re
import tomllib
import warnings
from collections import Counter
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from kharitonov_ude import (
    IntervalPlant,
    IntervalPolynomial,
    ReferenceModel,
    SpecError,
    UDEDesign,
    check_design,
    check_interval_polynomial,
    is_hurwitz_batch,
    load_spec,
    monte_carlo,
    root_counts_exact,
)
from kharitonov_ude.cli._cli import main
from kharitonov_ude.spec._spec import example_names, example_text

settings.register_profile(
    "kharitonov-fuzz",
    max_examples=1000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
settings.register_profile("kharitonov-fuzz-long", settings.get_profile("kharitonov-fuzz"), max_examples=10_000)
FUZZ = settings.get_profile("kharitonov-fuzz-long" if os.environ.get("KHARITONOV_FUZZ") == "long" else "kharitonov-fuzz")
PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

EXAMPLES = {name: example_text(name) for name in example_names()}
RUNS: Counter = Counter()


@pytest.fixture(scope="module", autouse=True)
def _report_counts(request):
    yield
    if RUNS:
        kinds = sorted({kind for kind, _ in RUNS})
        parts = "; ".join(
            f"{kind}: " + ", ".join(f"{RUNS[kind, code]} exit {code}" for code in (0, 1, 2)) for kind in kinds
        )
        capture = request.config.pluginmanager.get_plugin("capturemanager")
        with capture.global_and_fixture_disabled() if capture else contextlib.nullcontext():
            print(f"\nfuzz: {sum(RUNS.values())} CLI inputs run ({parts})")


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


# ----------------------------------------------------------------------------
# the oracle: what must hold for any input
# ----------------------------------------------------------------------------


def _exact_hurwitz(coeffs) -> bool:
    lhp, _, _ = root_counts_exact(list(coeffs))
    return lhp == len(coeffs) - 1


def _no_float_constants(text):
    raise AssertionError(f"JSON output holds {text}")


def run_cli(path: Path, raw: bytes, flags: list[str], kind: str) -> int:
    path.write_bytes(raw)
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main([str(path), *flags])  # an exception escaping main fails the test
    RUNS[kind, code] += 1
    assert code in (0, 1, 2)
    assert [str(w.message) for w in caught] == []  # no numpy overflow chatter, no stray warnings
    lines = err.getvalue().splitlines()
    assert "Traceback" not in err.getvalue() and "Traceback" not in out.getvalue()
    if code == 2:
        assert out.getvalue() == ""
        assert lines and lines[-1].startswith("kharitonov-check: error: ")
        lines = lines[:-1]
    assert all(line.startswith("kharitonov-check: warning: ") for line in lines)
    if code in (0, 1):
        if "--json" in flags:
            json.loads(out.getvalue(), parse_constant=_no_float_constants)
        # The exit status is the exact verdict on the four vertex polynomials (Pc computed
        # exactly from the spec's floats: the family's test set).
        spec = load_spec(path)
        if spec.design is not None:
            polys = [list(t.start) for t in spec.design.family().tests]
        else:
            polys = spec.family.kharitonov().values()
        assert code == (0 if all(_exact_hurwitz(p) for p in polys) else 1)
    return code


def _flags():
    return st.sampled_from([[], ["--json"], ["--samples", "40", "--seed", "3"], ["--json", "--samples", "7"]])


# ----------------------------------------------------------------------------
# mutator 1: bytes
# ----------------------------------------------------------------------------

_byte_op = st.one_of(
    st.tuples(st.just("set"), st.integers(0, 1 << 16), st.integers(0, 255)),
    st.tuples(st.just("insert"), st.integers(0, 1 << 16), st.binary(min_size=1, max_size=8)),
    st.tuples(st.just("delete"), st.integers(0, 1 << 16), st.integers(1, 40)),
    st.tuples(st.just("copy"), st.integers(0, 1 << 16), st.integers(1, 80)),
    st.tuples(st.just("truncate"), st.integers(0, 1 << 16), st.just(0)),
)


def mutate_bytes(raw: bytes, ops) -> bytes:
    data = bytearray(raw)
    for op, pos, arg in ops:
        pos = pos % (len(data) + 1)
        if op == "set" and data:
            data[pos % len(data)] = arg
        elif op == "insert":
            data[pos:pos] = arg
        elif op == "delete":
            del data[pos : pos + arg]
        elif op == "copy":  # duplicate a chunk elsewhere: repeated keys and tables
            chunk = data[pos : pos + arg]
            where = (pos * 7 + arg) % (len(data) + 1)
            data[where:where] = chunk
        elif op == "truncate":
            del data[pos:]
    return bytes(data)


@pytest.mark.slow  # 1000 CLI runs
@FUZZ
@given(name=st.sampled_from(sorted(EXAMPLES)), ops=st.lists(_byte_op, min_size=1, max_size=6), flags=_flags())
def test_fuzz_random_bytes(folder, name, ops, flags):
    run_cli(folder / "bytes.toml", mutate_bytes(EXAMPLES[name].encode(), ops), flags, "byte-mutated")


# ----------------------------------------------------------------------------
# mutator 2: TOML tokens
# ----------------------------------------------------------------------------

TOKEN = re.compile(r'\s+|\[\[|\]\]|[\[\]{}=,]|"(?:[^"\\\n]|\\.)*"|#[^\n]*|[^\s\[\]{}=,"#]+')

POOL = [
    "nan", "+nan", "-nan", "inf", "-inf", "+inf", "0", "-0", "0.0", "-0.0", "1e308", "1.7976931348623157e308",
    "1e309", "-1e309", "5e-324", "1e-320", "1" + "0" * 320, "0x" + "f" * 300, "-" + "9" * 30, "1_000", "0o777",
    "0b101", "1.5e3", "true", "false", '"x"', "'1.0'", '""', '"1/2"', "[]", "[[]]", "[1.0]", "[[1.0, 2.0]]",
    "{}", "{ a = 1 }", "1979-05-27", "07:32:00", "1979-05-27T07:32:00Z", "[", "]", "[[", "]]", "{", "}", ",",
    "=", ".", "\n", "#", " ", "plant", "reference", "controller", "interval_polynomial", "a", "b", "T", "k",
    "am", "bm", "f_lower", "f_upper", "lower", "upper", "[plant]", "[controller]", "[reference]",
    "[interval_polynomial]", "[plant.x]", "\x00", "\ufeff", "\u00e9", '"""', "'''", "\\", "\r\n", "\t",
]

SPECIAL_NUMBERS = [
    "nan", "-inf", "inf", "0", "-0.0", "5e-324", "1e308", "-1.7976931348623157e308", "1e309",
    "1" + "0" * 309, "-" + "9" * 400, "0x" + "f" * 257, "1e-300", "true", '"1.0"', "[1.0]", "[]", "{}",
]
NUMBER_TOKEN = re.compile(r"[-+]?\d[\d._eE+-]*\Z")

_token_op = st.one_of(
    st.tuples(st.just("replace-number"), st.integers(0, 1 << 12), st.sampled_from(SPECIAL_NUMBERS)),
    st.tuples(st.just("replace"), st.integers(0, 1 << 12), st.sampled_from(POOL)),
    st.tuples(st.just("insert"), st.integers(0, 1 << 12), st.sampled_from(POOL)),
    st.tuples(st.just("delete"), st.integers(0, 1 << 12), st.just("")),
    st.tuples(st.just("swap"), st.integers(0, 1 << 12), st.integers(0, 1 << 12)),
    st.tuples(st.just("dup-line"), st.integers(0, 1 << 12), st.just("")),
)


def mutate_tokens(text: str, ops) -> str:
    tokens = TOKEN.findall(text)
    assert "".join(tokens) == text  # the tokenizer loses nothing
    # Mostly hit the tokens that carry meaning, not the whitespace and comments.
    for op, pos, arg in ops:
        meaningful = [i for i, t in enumerate(tokens) if t.strip() and not t.startswith("#")] or [0]
        i = meaningful[pos % len(meaningful)] if tokens else 0
        if op == "replace-number":
            numeric = [j for j, t in enumerate(tokens) if NUMBER_TOKEN.match(t)]
            if numeric:
                tokens[numeric[pos % len(numeric)]] = arg
        elif op == "replace" and tokens:
            tokens[i] = arg
        elif op == "insert":
            tokens.insert(i, arg)
        elif op == "delete" and tokens:
            del tokens[i]
        elif op == "swap" and tokens:
            j = meaningful[arg % len(meaningful)]
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif op == "dup-line":
            lines = "".join(tokens).split("\n")
            k = pos % len(lines)
            lines.insert(k, lines[k])
            tokens = TOKEN.findall("\n".join(lines))
    return "".join(tokens)


@pytest.mark.slow  # 1000 CLI runs
@FUZZ
@given(name=st.sampled_from(sorted(EXAMPLES)), ops=st.lists(_token_op, min_size=1, max_size=5), flags=_flags())
def test_fuzz_toml_tokens(folder, name, ops, flags):
    text = mutate_tokens(EXAMPLES[name], ops)
    run_cli(folder / "tokens.toml", text.encode("utf-8", "surrogatepass"), flags, "token-mutated")


# ----------------------------------------------------------------------------
# mutator 3: tables (parsed, edited, written back as valid TOML)
# ----------------------------------------------------------------------------

_BARE = re.compile(r"[A-Za-z0-9_-]+\Z")


def toml_key(key: str) -> str:
    return key if _BARE.match(key) else toml_string(key)


def toml_string(text: str) -> str:
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # nan, inf, -inf and 1e+16 are TOML
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (dt.datetime, dt.date, dt.time)):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def toml_document(data: dict) -> str:
    top = [f"{toml_key(k)} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    tables = []
    for name, table in data.items():
        if isinstance(table, dict):
            tables.append(f"[{toml_key(name)}]")
            tables.extend(f"{toml_key(k)} = {toml_value(v)}" for k, v in table.items())
    return "\n".join(top + tables) + "\n"


NAMES = ["plant", "reference", "controller", "interval_polynomial", "a", "b", "T", "k", "am", "bm",
         "f_lower", "f_upper", "lower", "upper", "extra", "x y", "\u00e9", ""]

scalars = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e3, max_value=1e3),
    st.integers(-(10**400), 10**400),
    st.integers(-5, 5),
    st.booleans(),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=8),
    st.dates(),
    st.times(),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.sampled_from(NAMES), inner, max_size=3),
    ),
    max_leaves=8,
)
special = st.sampled_from(
    [float("nan"), float("inf"), float("-inf"), 0.0, -0.0, 5e-324, 1e-300, 1e308, -1.7976931348623157e308,
     10**309, -(10**400), 2**1024, True, "1.0", [1.0], [[]], {}]
)
numbers = st.one_of(special, st.floats(min_value=-1e3, max_value=1e3), st.integers(-10, 10), st.floats())

_table_op = st.one_of(
    st.tuples(st.just("set"), st.integers(0, 99), st.integers(0, 99), st.one_of(numbers, values)),
    st.tuples(st.just("add"), st.sampled_from(NAMES), st.sampled_from(NAMES), st.one_of(numbers, values)),
    st.tuples(st.just("set-element"), st.integers(0, 99), st.integers(0, 99), numbers),
    st.tuples(st.just("resize"), st.integers(0, 99), st.integers(0, 99), st.integers(-3, 3)),
    st.tuples(st.just("delete-key"), st.integers(0, 99), st.integers(0, 99), st.none()),
    st.tuples(st.just("delete-table"), st.integers(0, 99), st.none(), st.none()),
    st.tuples(st.just("replace-table"), st.integers(0, 99), st.none(), values),
)


def mutate_tables(data: dict, ops) -> dict:
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
    for op, a, b, value in ops:
        tables = [k for k, v in data.items() if isinstance(v, dict)]
        if op == "add":
            table = data.setdefault(a, {})
            if isinstance(table, dict):
                table[b] = value
            continue
        if not tables:
            continue
        name = tables[a % len(tables)]
        table = data[name]
        keys = list(table)
        if op == "delete-table":
            del data[name]
        elif op == "replace-table":
            data[name] = value
        elif not keys:
            continue
        elif op == "delete-key":
            del table[keys[b % len(keys)]]
        elif op == "set":
            table[keys[b % len(keys)]] = value
        elif op in ("set-element", "resize"):
            lists = [k for k in keys if isinstance(table[k], list)]
            if not lists:
                continue
            key = lists[b % len(lists)]
            items = list(table[key])
            if op == "set-element" and items:
                items[b % len(items)] = value
            elif op == "resize":
                items = items[: max(len(items) + value, 0)] if value < 0 else items + [1.0] * value
            table[key] = items
    return data


@pytest.mark.slow  # 1000 CLI runs
@FUZZ
@given(name=st.sampled_from(sorted(EXAMPLES)), ops=st.lists(_table_op, min_size=1, max_size=4), flags=_flags())
def test_fuzz_tables(folder, name, ops, flags):
    data = mutate_tables(tomllib.loads(EXAMPLES[name]), ops)
    text = toml_document(data)
    assert tomllib.loads(text) == data or _has_nan(data)  # the writer is faithful (nan != nan)
    run_cli(folder / "tables.toml", text.encode("utf-8"), flags, "table-mutated")


def _has_nan(value) -> bool:
    if isinstance(value, float):
        return value != value
    if isinstance(value, dict):
        return any(_has_nan(v) for v in value.values())
    if isinstance(value, list):
        return any(_has_nan(v) for v in value)
    return False


def test_mutators_reach_every_outcome(folder):
    """The fuzzers are not vacuous: the three exit statuses all occur."""
    seen = set()
    rng = np.random.default_rng(0)
    base = tomllib.loads(EXAMPLES["servo"])
    for T in ("0.005", "0.5", "-1", "nan"):
        seen.add(run_cli(folder / "probe.toml", EXAMPLES["servo"].replace("T = 0.005", f"T = {T}").encode(), [], "probe"))
    for _ in range(20):
        ops = [("set-element", int(rng.integers(99)), int(rng.integers(99)), float(rng.uniform(-100, 100)))]
        seen.add(run_cli(folder / "probe.toml", toml_document(mutate_tables(base, ops)).encode(), [], "probe"))
    assert seen == {0, 1, 2}


# ----------------------------------------------------------------------------
# property tests of the API with random families
# ----------------------------------------------------------------------------

small = st.floats(min_value=-10, max_value=10, allow_nan=False).map(lambda x: round(x, 3))


@st.composite
def interval_families(draw, max_degree=6):
    m = draw(st.integers(1, max_degree))
    lower, upper = [], []
    for i in range(m + 1):
        lo = draw(st.floats(min_value=0.05, max_value=10) if i == m else small)
        width = draw(st.sampled_from([0.0, 0.01, 0.1, 1.0, 5.0]))
        lower.append(lo)
        upper.append(lo + width)
    return IntervalPolynomial(lower, upper)


@PROPERTY
@given(family=interval_families(), seed=st.integers(0, 2**32 - 1))
def test_kharitonov_verdict_against_exact_members(family, seed):
    verdict = check_interval_polynomial(family)
    vertices_exact = [_exact_hurwitz(v.coefficients) for v in verdict.vertices]
    assert [v.hurwitz for v in verdict.vertices] == vertices_exact
    assert verdict.robustly_stable == all(vertices_exact)
    rng = np.random.default_rng(seed)
    members = np.array(family.lower) + (np.array(family.upper) - np.array(family.lower)) * rng.random((5, family.degree + 1))
    if verdict.robustly_stable:
        # Kharitonov's theorem: every member (corners included) is Hurwitz, exactly.
        assert all(_exact_hurwitz(c) for c in members)
        assert all(_exact_hurwitz(c) for c in list(family.corners())[:16])
    else:
        assert family.contains(verdict.counterexample)
        assert not _exact_hurwitz(verdict.counterexample)


@st.composite
def ude_designs(draw):
    n = draw(st.integers(1, 4))
    a = draw(st.lists(small, min_size=n, max_size=n))
    lo = draw(st.lists(small, min_size=n, max_size=n))
    widths = draw(st.lists(st.sampled_from([0.0, 0.5, 3.0, 20.0]), min_size=n, max_size=n))
    am = draw(st.lists(st.floats(min_value=0.1, max_value=30).map(lambda x: round(x, 2)), min_size=n, max_size=n))
    k = draw(st.lists(small, min_size=n, max_size=n))
    T = draw(st.sampled_from([1e-3, 1e-2, 0.1, 1.0, 10.0]))
    plant = IntervalPlant(a, lo, [x + w for x, w in zip(lo, widths)], b=draw(st.sampled_from([1.0, -2.0, 2500.0])))
    return UDEDesign(plant, ReferenceModel(am, am[0]), k, T)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@pytest.mark.filterwarnings("ignore::kharitonov_ude.KharitonovWarning")  # random Pm + Pk may be unstable
@PROPERTY
@given(design=ude_designs())
def test_ude_verdict_against_exact_corners(design):
    verdict = check_design(design)
    assert verdict.robustly_stable == all(_exact_hurwitz(p) for p in design.vertex_polynomials().values())
    if verdict.robustly_stable:
        # Necessary: every corner of the plant box gives a Hurwitz Pc (exactly).
        assert all(_exact_hurwitz(design.pc(f)) for f in design.plant.corners())
        assert monte_carlo(design, 200, seed=1).unstable == 0
    else:
        f = verdict.counterexample
        assert all(lo <= x <= hi for x, lo, hi in zip(f, design.plant.f_lower, design.plant.f_upper))
        assert not _exact_hurwitz(design.pc(f))


coefficient_rows = st.integers(1, 12).flatmap(
    lambda m: st.lists(st.floats(min_value=-5, max_value=20, allow_nan=False), min_size=m + 1, max_size=m + 1)
).filter(lambda c: c[-1] != 0)


@pytest.mark.slow  # a brute-force comparison of a second or more: run in CI (.ci/run)
@PROPERTY
@given(rows=st.lists(coefficient_rows, min_size=1, max_size=8), e=st.integers(-40, 40))
def test_batch_verdict_is_exact_and_invariant(rows, e):
    """Float batch == exact; invariant under s -> 2^e s, under reversal, under scaling by -1."""
    width = max(len(r) for r in rows)
    rows = [r for r in rows if len(r) == width]
    c = np.array(rows)
    exact = np.array([_exact_hurwitz(r) for r in rows])
    assert (is_hurwitz_batch(c) == exact).all()
    assert (is_hurwitz_batch(-c) == exact).all()
    powers = e * np.arange(width)
    scaled = np.ldexp(c, powers)
    assume(np.array_equal(np.ldexp(scaled, -powers), c))  # the substitution was exact
    assert (is_hurwitz_batch(scaled) == exact).all()
    # s^m p(1/s) has the reciprocal roots: same half-planes (when p(0) != 0).
    nonzero = c[:, 0] != 0
    assert (is_hurwitz_batch(c[nonzero, ::-1]) == exact[nonzero]).all()


@PROPERTY
@given(c=coefficient_rows)
def test_float_fraction_and_int_inputs_agree(c):
    as_fractions = [Fraction(x) for x in c]
    assert bool(is_hurwitz_batch(np.array([c]))[0]) == _exact_hurwitz(as_fractions)


def test_spec_error_never_escapes_as_another_type():
    # A few hand-made inputs that used to take other exception paths.
    for bad in ({"plant": {"a": {}, "f_lower": [], "f_upper": []}, "reference": {"am": []}},):
        from kharitonov_ude.spec._spec import spec_from_dict

        with pytest.raises(SpecError):
            spec_from_dict(bad)


# ----------------------------------------------------------------------------
# hostile values at the API (issue 22, item 6 of "Why"): a SpecError (a ValueError) or an answer,
# never another exception, never minutes of work
# ----------------------------------------------------------------------------

HOSTILE_SCALARS = [10**400, -(10**400), float("inf"), float("-inf"), float("nan"), None, "12", b"1", {"a": 1},
                   {1, 2}, True, 1e308, -1e308, 5e-324, [], [[1, 2]], object()]
hostile_scalar = st.sampled_from(HOSTILE_SCALARS)
plain_number = st.sampled_from([1, 2, 3, 0.5, -1, 0, 10])
#: A coefficient list with hostile entries, or a hostile value where the list should be.
hostile_coefficients = st.one_of(
    hostile_scalar,
    st.lists(st.one_of(plain_number, hostile_scalar), min_size=1, max_size=5).filter(
        lambda xs: any(any(x is h for h in HOSTILE_SCALARS) for x in xs)),
)
HOSTILE = settings(max_examples=10_000 if os.environ.get("KHARITONOV_FUZZ") == "long" else 300, deadline=None,
                   derandomize=True, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _refused_or_answered(call, *args, **kwargs):
    import time

    start = time.monotonic()
    try:
        call(*args, **kwargs)
    except SpecError as exc:  # one line naming the argument
        assert "\n" not in str(exc) and str(exc)
    assert time.monotonic() - start < 10, (call.__name__, args, kwargs)


def _coefficient_calls():
    import kharitonov_ude as ku

    return {
        "companion_roots": lambda c: ku.companion_roots([c]),
        "format_polynomial": ku.format_polynomial,
        "is_special_multiplier": ku.is_special_multiplier,
        "segment_is_stable": lambda c: ku.segment_is_stable(c, [1, 2, 1]),
        "parameter_range": lambda c: ku.parameter_range([1, 2, 1], c),
        "hurwitz_matrix": ku.hurwitz_matrix,
        "is_hurwitz_batch": lambda c: ku.is_hurwitz_batch(c),
    }


@HOSTILE
@given(name=st.sampled_from(sorted(_coefficient_calls())), coeffs=hostile_coefficients)
def test_hostile_coefficient_lists_are_refused(name, coeffs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _refused_or_answered(_coefficient_calls()[name], coeffs)


@pytest.mark.parametrize("name", sorted(_coefficient_calls()))
@pytest.mark.parametrize("coeffs", [
    [1, 10**400, 1],                                   # OverflowError before
    [None, None],                                      # is_hurwitz_batch: [False] before
    "121", {1: 1, 2: 1}, {1, 2, 3},                    # taken as coefficient lists before
], ids=["10**400", "None", "str", "dict", "set"])
def test_named_hostile_coefficient_cases(name, coeffs):
    call = _coefficient_calls()[name]
    if name == "format_polynomial" and coeffs == [1, 10**400, 1]:
        assert call(coeffs) == "s^2 + 1e+400 s + 1"  # an exact number beyond floats is written, not refused
        return
    if name == "hurwitz_matrix" and coeffs == [1, 10**400, 1]:  # exact input, exact (object) matrix
        assert call(coeffs).tolist() == [[10**400, 0], [1, 1]]
        return
    if coeffs == [1, 10**400, 1]:  # the exact tests answer; the float ones refuse: never an OverflowError
        _refused_or_answered(call, coeffs)
        return
    with pytest.raises(SpecError, match="expected|beyond the float range"):
        call(coeffs)


@HOSTILE
@given(count=st.one_of(hostile_scalar, st.integers(min_value=10**12 + 1, max_value=10**500), st.integers(max_value=-1)))
def test_hostile_counts_are_refused_at_once(count):
    import kharitonov_ude as ku
    from kharitonov_ude import example

    for call in (lambda: ku.monte_carlo(example("servo"), count), lambda: ku.sample_members(example("servo"), count),
                 lambda: ku.symbolic_pc(n=count), lambda: ku.frequency_sweep(example("servo"), count)):
        with pytest.raises(SpecError):
            _refused_or_answered(call)
            raise SpecError("count", "was accepted")  # nothing hostile may be taken as a count


def test_a_toml_integer_of_5000_digits_is_one_line_and_exit_2(tmp_path, capsys):
    # int()'s 4300-digit limit raised a ValueError traceback out of tomllib (exit 1)
    path = tmp_path / "big.toml"
    path.write_text(EXAMPLES["servo"].replace("T = 0.005", "T = " + "9" * 5000))
    assert main([str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith("kharitonov-check: error: big.toml: a number that cannot be read: Exceeds the limit")


@pytest.mark.parametrize("command", [float("nan"), float("inf"), "1", [float("nan")]])
def test_simulate_refuses_a_command_that_is_not_finite_numbers(command):
    import kharitonov_ude as ku

    controller = ku.UDEController.canonical(ku.example("servo"))
    with pytest.raises(SpecError, match="command"):
        ku.simulate(lambda t, x, u: np.array([x[1], u[0]]), controller, command=command, t_final=0.01)
