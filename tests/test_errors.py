"""Bad input: one clear line naming field, value and expectation; exit 2; nothing evaluated.

The error table of docs/errors.md is the reference: every row is run through the CLI here,
so the table and the CLI cannot drift apart.
"""

from __future__ import annotations

import io
import subprocess
import sys
import tokenize
import warnings
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from kharitonov_ude import (
    IntervalPlant,
    IntervalPolynomial,
    KharitonovError,
    KharitonovWarning,
    ReferenceModel,
    SpecError,
    UDEDesign,
    check_design,
    example,
    load_spec,
    parse_spec,
)
from kharitonov_ude.cli._cli import main
from kharitonov_ude.spec._spec import example_text
from kharitonov_ude._validate import MAX_ORDER, real_number, real_vector

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _readme_errors import cli_arguments, edited_example, read_table  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ROWS = read_table()
ERROR_PREFIX = "kharitonov-check: error: "


# ----------------------------------------------------------------------------
# the error table of docs/errors.md
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("row", ROWS, ids=[r.bad_input for r in ROWS])
def test_readme_error_table_matches_the_cli(row, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = main(cli_arguments(row.example, tmp_path))
    out, err = capsys.readouterr()
    assert err == row.stderr + "\n"
    assert code == row.exit_code
    if code == 2:
        assert out == ""  # nothing half-done on stdout


def test_readme_error_table_covers_every_kind_of_bad_input():
    # The list; removing a row from docs/errors.md must fail here.
    required = {
        "Malformed TOML", "Duplicate key", "Not UTF-8", "Missing file", "Unknown table", "Unknown key",
        "Nested table", "Missing required key", "Missing table", "String for a number", "List of lists",
        "Table for a list", "Empty list", "NaN", "Infinity", "Integer beyond the float range", "lower > upper",
        "Length not n", "b = 0", "T = 0", "T < 0", "Leading interval holds 0", "Plant order above MAX_ORDER",
        "Non-Hurwitz reference model",
    }
    assert required <= {r.bad_input for r in ROWS}
    assert all(r.stderr.startswith("kharitonov-check: ") and "\n" not in r.stderr.split("<br>")[0] for r in ROWS)


def _spec_rows():
    return [r for r in ROWS if r.exit_code == 2 and r.stderr.startswith(ERROR_PREFIX) and not r.example.startswith("args:")
            and " ++ " not in r.example]  # a mode's refusal (file ++ --t-range) is no error of the spec itself


@pytest.mark.parametrize("row", _spec_rows(), ids=[r.bad_input for r in _spec_rows()])
def test_readme_error_rows_raise_spec_error_from_the_api(row, tmp_path, monkeypatch):
    """The API raises SpecError with the same text (the CLI adds only its prefix)."""
    monkeypatch.chdir(tmp_path)
    (path,) = cli_arguments(row.example, tmp_path)
    message = row.stderr[len(ERROR_PREFIX):]
    try:
        spec = load_spec(path)
    except SpecError as exc:
        assert str(exc) == message
        assert message.startswith(exc.field + ": ")
        assert isinstance(exc, (KharitonovError, ValueError))
        return
    # Parsing may succeed where only the check needs more (T) or where the check overflows.
    with pytest.raises(SpecError) as info:
        check_design(spec.design)
    assert info.value.field == message.split(":")[0]


def test_edited_examples_are_valid_apart_from_the_edit():
    # The table's examples must differ from a valid spec only by the named edit.
    assert parse_spec(edited_example("[controller] T = 0.005")).design == example("servo")
    fam = parse_spec(edited_example("[interval_polynomial] upper = [10.5, 18.0, 8.0, 1.0]")).family
    assert fam == example("bck-6.1")


# ----------------------------------------------------------------------------
# spec files: more bad inputs than the table shows
# ----------------------------------------------------------------------------

SERVO = example_text("servo")


def _servo_with(table: str, key: str, value: str) -> str:
    return edited_example(f"[{table}] {key} = {value}")


@pytest.mark.parametrize(
    "text, field, words",
    [
        (_servo_with("plant", "a", "[0.0, 'one']"), "plant.a[1]", "the string 'one'"),
        (_servo_with("plant", "a", '["1/2", 0.0]'), "plant.a[0]", "the string '1/2'"),  # not evaluated
        (_servo_with("plant", "b", "1979-05-27"), "plant.b", "expected a number"),
        (_servo_with("plant", "b", "[2500.0]"), "plant.b", "a list of 1 item"),
        (_servo_with("plant", "b", "{ x = 1 }"), "plant.b", "a table"),
        (_servo_with("plant", "f_upper", "[425.0, -inf]"), "plant.f_upper[1]", "-inf"),
        (_servo_with("plant", "f_upper", "[425.0, +nan]"), "plant.f_upper[1]", "nan"),
        (_servo_with("plant", "f_lower", "[[], []]"), "plant.f_lower[0]", "a list of 0 items"),
        (_servo_with("plant", "b", "-" + "9" * 400), "plant.b", "400 digits"),
        (_servo_with("plant", "b", "0x" + "f" * 300), "plant.b", "float range"),
        (_servo_with("reference", "bm", "true"), "reference.bm", "the boolean true"),
        (edited_example("[reference] am = [1.7e308, 0.0]; [plant] f_upper = [1e307, 1.0]"), "plant.f_upper", "float range"),
        (edited_example("[reference] am = [1.7e308, 10.0]; [controller] k = [1.7e308, 0.0]"), "controller.k", "float range"),
        (_servo_with("controller", "T", "-0.0"), "controller.T", "got -0.0"),
        (_servo_with("controller", "T", "5e-324"), None, None),  # subnormal but valid: a verdict
        ("[[plant]]\na = [0.0]\n", "plant", "a list of 1 item"),
        ("[plant]\na = [0.0]\n[plant]\nb = 1\n", "spec", "malformed TOML"),
        ("[interval_polynomial]\nlower = [1.0, 1.0]\nupper = [2.0, 2.0]\nlower = [1.0, 1.0]\n", "spec", "line 4"),
        ("[interval_polynomial]\nlower = [1, 2]\nupper = [3, 4]\nextra = 1\n", "interval_polynomial.extra", "unknown key"),
        ("[interval_polynomial]\nlower = [1, 2]\n", "interval_polynomial.upper", "missing required key"),
        ("[interval_polynomial]\nlower = []\nupper = []\n", "interval_polynomial.lower", "got 0"),
        ("[interval_polynomial]\nlower = [1, 0]\nupper = [2, 0]\n", "interval_polynomial.lower[1]", "contains 0"),
        ("[interval_polynomial]\nlower = [1, 2, 3]\nupper = [1, 2]\n", "interval_polynomial.upper", "got 2"),
        ("[interval_polynomial]\nlower = \"1, 2\"\nupper = [1, 2]\n", "interval_polynomial.lower", "the string"),
        ("[interval_polynomial]\nlower = [1, -3]\nupper = [2, -2]\n", None, None),  # negative lead is fine
        ("x.y.z = 1\n", "x", "unknown table"),
        ("\ufeff" + SERVO, None, None),  # a byte-order mark is accepted
    ],
    ids=lambda v: v[-60:].replace("\n", "/") if isinstance(v, str) and len(v) > 60 else None,
)
def test_bad_spec_text_names_the_field(text, field, words):
    """Each text is either refused with this field and these words, or (field None) accepted."""
    if field is None:
        parse_spec(text)
        return
    with pytest.raises(SpecError) as info:
        spec = parse_spec(text)
        if spec.design is not None:
            check_design(spec.design)
    assert info.value.field == field
    assert words in info.value.problem
    assert "\n" not in str(info.value)


def test_degree_limits_are_the_documented_ones():
    assert MAX_ORDER == 30
    zeros = [0.0] * MAX_ORDER
    IntervalPlant(zeros, zeros, zeros)  # the limit itself is accepted
    with pytest.raises(SpecError, match="plant order 31 is above the limit 30"):
        IntervalPlant(zeros + [0.0], zeros + [0.0], zeros + [0.0])
    ones = [1.0] * (MAX_ORDER + 2)
    IntervalPolynomial(ones, ones)
    with pytest.raises(SpecError, match="degree 32 is above the limit 31"):
        IntervalPolynomial(ones + [1.0], ones + [1.0])


def test_deeply_nested_toml_is_an_error_not_a_recursion_crash(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    assert main([str(path)]) == 2
    assert capsys.readouterr().err == "kharitonov-check: error: deep.toml: malformed TOML: arrays or inline tables nested too deeply\n"


def test_unreadable_file(tmp_path, monkeypatch, capsys):
    # Running as root defeats chmod 000, so make the read itself fail.
    path = tmp_path / "spec.toml"
    path.write_text(SERVO)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    from kharitonov_ude import _io  # the one reader of input files (read_bounded)

    monkeypatch.setattr(_io, "open", refuse, raising=False)
    assert main([str(path)]) == 2
    assert capsys.readouterr().err == f"kharitonov-check: error: {path}: cannot read file: Permission denied\n"


def test_control_characters_and_long_values_stay_on_one_short_line():
    bad_key = SERVO.replace("[plant]\n", '[plant]\n"x\\ny" = 1\n')
    with pytest.raises(SpecError) as info:
        parse_spec(bad_key)
    assert info.value.field == "plant.'x\\ny'"
    long_string = _servo_with("controller", "T", '"' + "a" * 10_000 + '"')
    with pytest.raises(SpecError) as info:
        parse_spec(long_string)
    assert len(str(info.value)) < 120 and "\n" not in str(info.value)


def test_odd_file_names_are_quoted(tmp_path, capsys):
    path = tmp_path / "a\nb.toml"
    assert main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such file" in err


def test_a_spec_is_never_evaluated(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    payload = "\"__import__('pathlib').Path('PWNED').touch() or 1\""
    for table, key in (("controller", "T"), ("plant", "b"), ("reference", "bm")):
        with pytest.raises(SpecError, match="expected a number, got the string"):
            parse_spec(_servo_with(table, key, payload))
    with pytest.raises(SpecError):
        parse_spec(_servo_with("plant", "a", f"[{payload}, 0.0]"))
    assert not (tmp_path / "PWNED").exists()


FORBIDDEN_CALLS = {"eval", "exec", "compile", "sympify", "parse_expr", "literal_eval", "__import__", "S"}


def test_no_eval_exec_or_sympify_in_the_package():
    """Grep (by tokens, so comments and docstrings do not count) for string evaluation."""
    offenders = []
    for path in sorted((ROOT / "kharitonov_ude").rglob("*.py")):
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(path.read_text("utf-8")).readline)
                  if t.type in (tokenize.NAME, tokenize.OP)]
        for prev, tok, nxt in zip([None] + tokens, tokens, tokens[1:] + [None]):
            if tok.type == tokenize.NAME and tok.string in FORBIDDEN_CALLS and nxt is not None and nxt.string == "(":
                if tok.string == "S" and (prev is None or prev.string != "."):
                    continue  # only sympy's S("...") parses strings
                offenders.append(f"{path.name}:{tok.start[0]}: {tok.string}(")
            if tok.type == tokenize.NAME and tok.string in {"pickle", "marshal", "shelve"}:
                offenders.append(f"{path.name}:{tok.start[0]}: {tok.string}")
    assert offenders == []


def test_spec_parsing_does_not_import_sympy():
    code = (
        "import sys; from kharitonov_ude import parse_spec, check_design; "
        "from kharitonov_ude.spec._spec import example_text; "
        "check_design(parse_spec(example_text('servo')).design); "
        "print(sorted(m for m in ('sympy', 'cvxpy', 'matplotlib', 'scipy', 'dask') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# ----------------------------------------------------------------------------
# the API: every constructor validates, with the spec's field names
# ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, words",
    [
        (True, "the boolean true"),
        ("1.0 m", "the string '1.0 m'"),  # a decimal string is read, any other text is refused
        ("1/2", "the string '1/2'"),
        ("nan", "the string 'nan'"),
        ("0x10", "the string '0x10'"),
        (Decimal("NaN"), "finite"),
        (Decimal("1e400"), "float range"),
        (None, "got None"),
        (1 + 0j, "complex"),
        (float("nan"), "finite"),
        (np.float64("inf"), "finite"),
        (10**400, "401 digits"),
        (Fraction(10**400, 3), "float range"),
        (np.array([1.0, 2.0]), "ndarray"),
        ([1.0], "a list of 1 item"),
        ({"a": 1}, "a table"),
    ],
)
def test_real_number_refuses(value, words):
    with pytest.raises(SpecError) as info:
        real_number("x", value)
    assert info.value.field == "x" and words in info.value.problem


@pytest.mark.parametrize(
    "value, words",
    [
        ("123", "the string"),
        (b"12", "expected a list of numbers"),
        ({1.0: 2.0}, "a table"),
        ({1.0, 2.0}, "expected a list of numbers"),  # a set has no order
        (np.float64(1.0), "expected a list of numbers"),
        (np.array(1.0), "expected a list of numbers"),  # 0-d array
        (iter([1.0]), "expected a list of numbers"),
        (np.ones((2, 2)), "x[0]: expected a number"),
        ([1.0, None], "x[1]"),
    ],
)
def test_real_vector_refuses(value, words):
    with pytest.raises(SpecError) as info:
        real_vector("x", value)
    assert words in str(info.value)


def test_real_vector_accepts_sequences_and_arrays():
    assert real_vector("x", (1, 2.5)) == (1.0, 2.5)
    assert real_vector("x", np.array([1, 2])) == (1.0, 2.0)
    assert real_vector("x", [Fraction(1, 3)]) == (1 / 3,)


def test_model_constructors_refuse_bad_arguments():
    plant = IntervalPlant([0.0], [-1.0], [1.0])
    ref = ReferenceModel([1.0])
    with pytest.raises(SpecError, match="^plant: expected an IntervalPlant"):
        UDEDesign("plant", ref)
    with pytest.raises(SpecError, match="^reference: expected a ReferenceModel"):
        UDEDesign(plant, [1.0])
    design = UDEDesign(plant, ref, T=0.1)
    with pytest.raises(SpecError, match="^controller.T: the filter time constant must be > 0, got -1.0"):
        design.pc((0.0,), T=-1.0)
    with pytest.raises(SpecError, match="^controller.T: expected a number"):
        design.vertex_polynomials(T="0.1 s")
    with pytest.raises(SpecError, match="^controller.k"):
        design.with_k(5.0)
    with pytest.raises(SpecError, match=r"^controller.T: missing required key \(a robustness check needs the filter"):
        check_design(UDEDesign(plant, ref))  # the message the command line gives too (docs/errors.md)
    with pytest.raises(SpecError, match="^plant.b: the input gain b must be non-zero"):
        IntervalPlant([0.0], [0.0], [1.0], b=-0.0)
    with pytest.raises(SpecError, match="^lower: expected a list of numbers"):
        IntervalPolynomial(None, [1.0, 2.0])


def test_overflowing_pc_is_refused_but_a_subnormal_T_is_decided():
    plant = IntervalPlant([0.0], [-1.0], [1.0])
    ref = ReferenceModel([1.0])
    with pytest.raises(SpecError, match="^controller.T: Pc"):
        check_design(UDEDesign(plant, ref, T=1e308))
    # s^2 T + (1 + T (1 + f)) s + 1 with T = 5e-324: Hurwitz for every f (exactly).
    verdict = check_design(UDEDesign(plant, ref, T=5e-324))
    assert verdict.robustly_stable
    assert all(v.max_real_part == pytest.approx(-1.0) for v in verdict.vertices)


def test_non_hurwitz_reference_warns_and_the_analysis_continues(capsys):
    design = UDEDesign(IntervalPlant([0.0, 0.0], [0.0, 0.0], [425.0, 25.0], 2500.0),
                       ReferenceModel([-25.0, 10.0], 25.0), k=[50.0, 0.0], T=0.005)
    with pytest.warns(KharitonovWarning, match="^reference.am: Pm") as caught:
        verdict = check_design(design)
    assert len(caught) == 1
    assert verdict.robustly_stable  # Pm + Pk = s^2 + 10 s + 25 as in the servo example
    assert len(verdict.warnings) == 1 and verdict.warnings[0].startswith("reference.am: Pm(s) is not Hurwitz")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        design.warn()
    assert [w.category for w in caught] == [KharitonovWarning]
    assert verdict.to_dict()["warnings"] == list(verdict.warnings)


def test_usage_errors_are_one_line(capsys):
    for argv in (["--bogus"], ["--samples", "x", "--example", "servo"], ["--seed", "-3", "--example", "servo"],
                 ["a.toml", "b.toml"]):
        assert main(argv) == 2
        out, err = capsys.readouterr()
        assert out == "" and err.startswith("kharitonov-check: usage error: ") and err.count("\n") == 1
