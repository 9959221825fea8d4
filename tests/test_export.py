"""Export for implementation: the designed controller as a spec file, as python-control
objects, and the UDE filter in discrete time.

Checked against the outside world: ``control.c2d`` for the discretisations, the sampled
step response and the bilinear frequency warping for the closed forms, eq. (18) of the
paper (``design.closed_loop``) for the exported control law.
"""

from __future__ import annotations

import cmath
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import kharitonov_ude as ku
from kharitonov_ude import (
    IntervalPlant,
    IntervalPolynomial,
    ReferenceModel,
    SpecError,
    UDEDesign,
    controller_systems,
    discretize_filter,
    example,
    load_spec,
    parse_spec,
    spec_text,
    write_spec,
)
from kharitonov_ude.cli._cli import main

control = pytest.importorskip("control")

PAIRS = [(0.01, 0.001), (0.005, 1e-3), (1.0, 0.3), (2.0, 5.0), (1e-3, 1e-7)]


# ----------------------------------------------------------------------------
# the filter in discrete time
# ----------------------------------------------------------------------------


def _c2d_coefficients(T, Ts, method):
    G = control.c2d(control.tf([1.0], [T, 1.0]), Ts, method)
    num = np.trim_zeros(np.asarray(G.num[0][0], dtype=float), "f")
    den = np.asarray(G.den[0][0], dtype=float)
    lead = den[0]
    return (num / lead)[::-1], (den / lead)[::-1]  # lowest power first, monic


@pytest.mark.parametrize("method", ["zoh", "tustin"])
@pytest.mark.parametrize("T, Ts", PAIRS)
def test_filter_agrees_with_control_c2d(T, Ts, method):
    f = discretize_filter(T, Ts, method)
    num, den = _c2d_coefficients(T, Ts, method)
    np.testing.assert_allclose(f.num, num, rtol=1e-9, atol=0)
    np.testing.assert_allclose(f.den, den, rtol=1e-12, atol=1e-15)
    assert f.den[-1] == 1.0 and f(1.0) == pytest.approx(1.0, rel=1e-12)  # unity DC gain
    G = f.to_control()
    assert G.dt == Ts and G.isdtime()


@pytest.mark.parametrize("T, Ts", PAIRS)
def test_zoh_is_exact_on_the_sampled_step_response(T, Ts):
    # A step held between samples: the output at t = k Ts is exactly 1 - exp(-k Ts / T).
    f = discretize_filter(T, Ts, "zoh")
    y = 0.0
    for k in range(1, 30):
        y = -f.den[0] * y + f.num[0] * 1.0
        assert y == pytest.approx(-math.expm1(-k * Ts / T), rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("T, Ts", PAIRS)
def test_tustin_is_the_bilinear_map_with_its_frequency_warping(T, Ts):
    # Tustin: Gd(e^{j w Ts}) = Gc(j (2/Ts) tan(w Ts / 2)) for every w below Nyquist.
    f = discretize_filter(T, Ts, "tustin")
    for frac in (0.01, 0.2, 0.7, 0.95):
        w = frac * math.pi / Ts
        warped = 2.0 / Ts * math.tan(w * Ts / 2)
        assert f(cmath.exp(1j * w * Ts)) == pytest.approx(1.0 / (1.0 + 1j * warped * T), rel=1e-10)


def test_short_sample_times_keep_their_relative_accuracy():
    f = discretize_filter(1.0, 1e-13, "zoh")
    assert f.num[0] == pytest.approx(1e-13, rel=1e-12)  # 1 - exp(-1e-13) would have lost 3 digits
    assert discretize_filter(1.0, 1e-13, "tustin").num[0] == pytest.approx(1e-13 / (2 + 1e-13), rel=1e-15)


def test_filter_from_a_design_and_its_difference_equation():
    f = discretize_filter(example("servo"), 1e-3, "bilinear")
    assert f.method == "tustin" and f.T == 0.005
    assert f.difference_equation() == "y[k] = 0.818181818182 y[k-1] + 0.0909090909091 (v[k] + v[k-1])"
    assert json.loads(json.dumps(f.to_dict()))["method"] == "tustin"


@pytest.mark.parametrize(
    "args, field",
    [
        ((0.01, 0.0), "Ts"),
        ((0.01, -1e-3), "Ts"),
        ((-0.01, 1e-3), "T"),
        ((0.01, math.nan), "Ts"),
        ((0.01, 1e-3, "euler"), "method"),
        ((0.01, "1e-3 s"), "Ts"),  # a decimal string is a number; other text is refused
    ],
)
def test_filter_bad_input(args, field):
    with pytest.raises(SpecError) as info:
        discretize_filter(*args)
    assert info.value.field == field


def test_filter_of_a_design_without_T():
    with pytest.raises(SpecError, match="controller.T"):
        discretize_filter(example("servo").with_T(None), 1e-3)


# ----------------------------------------------------------------------------
# the controller as python-control objects
# ----------------------------------------------------------------------------

N3 = UDEDesign(
    IntervalPlant([1.0, 2.0, 0.5], [-1.0, -0.5, -0.2], [1.0, 0.5, 0.3], 3.0),
    ReferenceModel([6.0, 11.0, 6.0], 6.0),
    k=(2.0, 1.0, 0.5),
    T=0.02,
)


def _closed_loop_from_the_law(design, f, systems):
    """c -> y of the plant member f under the exported law, as a python-control system."""
    n = design.n
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -(np.asarray(design.plant.a) + np.asarray(f))
    B = np.zeros((n, 1))
    B[-1, 0] = design.plant.b
    law = systems.law
    Aw, Bw, Cw, Dw = (np.asarray(m) for m in (law.A, law.B, law.C, law.D))
    Dc, Dx = Dw[:, :1], Dw[:, 1:]
    Bc, Bx = Bw[:, :1], Bw[:, 1:]
    top = np.hstack([A + B @ Dx, B @ Cw])
    bottom = np.hstack([Bx, Aw])
    Acl = np.vstack([top, bottom])
    Bcl = np.vstack([B @ Dc, Bc])
    Ccl = np.zeros((1, Acl.shape[0]))
    Ccl[0, 0] = 1.0
    return control.ss(Acl, Bcl, Ccl, np.zeros((1, 1)))


@pytest.mark.parametrize("design", [example("servo"), example("first-order"), N3], ids=["servo", "first-order", "n3"])
def test_exported_law_gives_the_closed_loop_of_eq_18(design):
    systems = controller_systems(design)
    for f in [design.plant.f_lower, design.plant.f_upper, tuple((a + b) / 2 for a, b in zip(design.plant.f_lower, design.plant.f_upper))]:
        loop = _closed_loop_from_the_law(design, f, systems)
        reference = design.closed_loop(f)
        for w in (0.1, 1.0, 7.0, 60.0):
            s = 1j * w
            assert complex(loop(s)[0, 0] if np.ndim(loop(s)) else loop(s)) == pytest.approx(reference(s), rel=1e-8)


@pytest.mark.parametrize("design", [example("servo"), N3], ids=["servo", "n3"])
def test_exported_transfer_functions_are_eq_16(design):
    systems = controller_systems(design)
    cc, cy = design.controller()
    for w in (0.3, 2.0, 50.0):
        s = 1j * w
        assert complex(systems.C_c(s)) == pytest.approx(cc(s), rel=1e-12)
        assert complex(systems.C_y(s)) == pytest.approx(cy(s), rel=1e-12)
        assert complex(systems.filter(s)) == pytest.approx(1 / (design.T * s + 1), rel=1e-12)
    Gm = systems.reference
    assert float(Gm.dcgain()) == pytest.approx(design.reference.bm / design.reference.am[0])


def test_initial_state_starts_the_estimate_at_zero():
    design = N3
    systems = controller_systems(design)
    x0 = np.array([0.3, -0.2, 0.1])
    w0 = systems.initial_state(x0)
    assert np.allclose(w0[:3], x0)
    # u(0) with c = 0 is the law without an estimate: (a - am).x + k.(xm - x) over b, here (a - am).x / b
    u0 = (np.asarray(systems.law.C) @ w0 + np.asarray(systems.law.D) @ np.concatenate([[0.0], x0]))[0]
    expected = (np.asarray(design.plant.a) - np.asarray(design.reference.am)) @ x0 / design.plant.b
    assert u0 == pytest.approx(expected, rel=1e-12)


def test_sampled_law_with_c2d():
    law = controller_systems(example("servo")).law
    sampled = control.c2d(law, 1e-3, "tustin")
    assert sampled.dt == 1e-3 and sampled.nstates == law.nstates


def test_controller_systems_bad_input():
    with pytest.raises(TypeError, match="spec.design"):
        controller_systems(ku.load_spec(ku.__file__.replace("__init__.py", "_examples/servo.toml")))
    with pytest.raises(SpecError, match="controller.T"):
        controller_systems(example("servo").with_T(None))


def test_a_clear_error_without_python_control(monkeypatch):
    monkeypatch.setitem(sys.modules, "control", None)  # import control -> ImportError
    with pytest.raises(ImportError, match=r"python-control is needed.*pip install"):
        controller_systems(example("servo"))
    with pytest.raises(ImportError, match="python-control"):
        discretize_filter(0.01, 1e-3).to_control()
    assert discretize_filter(0.01, 1e-3).num  # the closed forms need no python-control


# ----------------------------------------------------------------------------
# the design as a spec file
# ----------------------------------------------------------------------------

finite = st.floats(-1e6, 1e6, allow_nan=False).filter(lambda x: x == 0 or abs(x) > 1e-300)


@given(st.integers(1, 4).flatmap(lambda n: st.tuples(*[st.lists(finite, min_size=n, max_size=n) for _ in range(5)])),
       st.floats(1e-9, 1e3), st.floats(0.1, 1e4))
def test_spec_text_round_trips(lists, T, b):
    a, lo, width, am, k = lists
    hi = [x + abs(w) for x, w in zip(lo, width)]
    d = UDEDesign(IntervalPlant(a, lo, hi, b), ReferenceModel(am, 2.5), k, T)
    assert parse_spec(spec_text(d)).design == d
    fam = IntervalPolynomial(tuple(lo) + (1.0,), tuple(hi) + (2.0,))
    assert parse_spec(spec_text(fam)).family == fam


def test_write_spec_refuses_to_overwrite(tmp_path):
    path = tmp_path / "d.toml"
    write_spec(path, example("servo"))
    with pytest.raises(SpecError, match="force=True"):
        write_spec(path, example("first-order"))
    write_spec(path, example("first-order"), force=True, comment="two\nlines")
    assert path.read_text().startswith("# two\n# lines\n\n[plant]")
    assert load_spec(path).design == example("first-order")


def test_cli_write_spec_round_trips_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "designed.toml"
    assert main(["--example", "first-order", "--synthesize", "--write-spec", str(out)]) == 0
    text, err = capsys.readouterr()
    # the only stderr line is the default requirement's note that the family is slower than Pm
    assert f"spec written to {out}" in text and all("slower than the reference model" in ln for ln in err.splitlines())
    spec = load_spec(out)
    assert spec.design.k != (0.0,) and spec.design.T is not None
    assert ku.check_design(spec.design).robustly_stable
    result = ku.synthesize(example("first-order"))
    assert spec.design == result.design  # the same design, to the last bit
    before = out.read_bytes()
    assert main(["--example", "first-order", "--synthesize", "--write-spec", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "already exists; pass --force" in captured.err  # refused before the work
    assert out.read_bytes() == before
    assert main(["--example", "first-order", "--synthesize", "--json", "--write-spec", str(out), "--force"]) == 0
    assert json.loads(capsys.readouterr().out)["spec_file"] == str(out)


def test_cli_write_spec_not_written_without_a_design(tmp_path, capsys):
    spec = tmp_path / "soft.toml"
    spec.write_text(
        "[plant]\na = [0.0, 0.0]\nf_lower = [-100.0, -15.0]\nf_upper = [425.0, 25.0]\nb = 2500.0\n"
        "[reference]\nam = [25.0, 10.0]\nbm = 25.0\n"
    )
    out = tmp_path / "designed.toml"
    code = main([str(spec), "--synthesize", "--k-bound", "20", "--alpha", "10", "--write-spec", str(out)])
    assert code == 1 and not out.exists()
    assert "was not written" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--example", "servo", "--write-spec", "x.toml"], "--write-spec writes the result of --synthesize"),
        (["--example", "servo", "--synthesize", "--force"], "--force only applies"),
        (["--example", "servo", "--synthesize", "--write-spec", "{tmp}"], "is a directory"),
        (["--example", "servo", "--synthesize", "--write-spec", "{tmp}/no/x.toml"], "does not exist"),
    ],
)
def test_cli_write_spec_usage(argv, words, tmp_path, capsys):
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err


# ----------------------------------------------------------------------------
# docs/export.md: its examples run and print what the page says
# ----------------------------------------------------------------------------

DOCS = Path(__file__).resolve().parent.parent / "docs" / "export.md"


def test_docs_page_python_examples():
    import doctest
    import re

    text = DOCS.read_text("utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, re.S | re.M)
    assert len(blocks) >= 3
    parser = doctest.DocTestParser()
    test = parser.get_doctest("\n".join(blocks), {}, "docs/export.md", str(DOCS), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0 and runner.tries >= 10


def test_docs_page_cli_example(tmp_path, monkeypatch, capsys):
    text = DOCS.read_text("utf-8")
    monkeypatch.chdir(tmp_path)
    assert main(["--example", "first-order", "--synthesize", "--write-spec", "first-order-designed.toml"]) == 0
    line = capsys.readouterr().out.splitlines()[-1]
    assert line.startswith("spec written to first-order-designed.toml (k and T = T_design")
    assert "The first prints the synthesis report, then `spec written to first-order-designed.toml" in text
    assert main(["first-order-designed.toml"]) == 0
    assert main(["first-order-designed.toml", "--margins"]) == 0
