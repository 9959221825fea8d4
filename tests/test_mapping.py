"""The mapping theorem with subdivision, against worked examples and an independent method.

Worked examples (i) and (ii) are those of the math note ``families-math.md`` section 4
(verified exactly there); every counterexample is checked here with numpy's roots, and
random multilinear families are compared with a dense parameter grid plus a local search
for the worst member (numpy eigenvalues of companion matrices, nothing of the package).
"""

from __future__ import annotations

import itertools
import json
from fractions import Fraction as Fr

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kharitonov_ude import SpecError
from kharitonov_ude.analysis._mapping import MAX_MAPPING_DIMENSION, MappingResult, check_multilinear
from kharitonov_ude.families._parametric import ParametricPolynomial as PP
from kharitonov_ude.spec._expr import parse_polynomial
from kharitonov_ude.stability._routh import hurwitz_exact

UNIT = {"q1": (0, 1), "q2": (0, 1)}


def note_family(C):
    """``a_k(q) = C_k0 + C_k1 q1 + C_k2 q2 + C_k3 q1 q2`` (k = 0..3), ``a_4 = 1`` (the note's form)."""
    rows = [{(0, 0): Fr(str(c[0])), (1, 0): Fr(str(c[1])), (0, 1): Fr(str(c[2])), (1, 1): Fr(str(c[3]))} for c in C]
    return PP(("q1", "q2"), rows + [1])


EXAMPLE_I = note_family([[4.4, 1, -2.6, 3.2], [5.9, -0.1, -2, 5.8], [5.5, 0, -1.8, 3.6], [2.2, 0.7, 4.1, -0.6]])
EXAMPLE_II = note_family([[4.2, -1.9, -0.2, -1.4], [3, 2.1, 2.1, -1.6], [5.8, -1.4, 1, -0.1], [3.2, 4.6, 2.5, -1.2]])


def max_real(rows) -> np.ndarray:
    """Largest real part of the roots of each coefficient row (lowest power first), by
    numpy eigenvalues of the companion matrix."""
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    m = rows.shape[1] - 1
    comp = np.zeros((len(rows), m, m))
    comp[:, 1:, :-1] = np.eye(m - 1)
    comp[:, :, -1] = -rows[:, :-1] / rows[:, -1:]
    return np.linalg.eigvals(comp).real.max(axis=1)


def numpy_max_real(coeffs) -> float:
    return float(np.roots([float(c) for c in coeffs][::-1]).real.max())


def grid_worst(p: PP, box: dict, n: int = 25) -> tuple[float, np.ndarray]:
    """Worst member on an n^d grid, then a pattern search from the three worst grid points."""
    lo = np.array([float(box[k][0]) for k in p.names])
    hi = np.array([float(box[k][1]) for k in p.names])
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
    Q = np.array(list(itertools.product(*axes)))
    values = max_real(p.evaluate_batch(Q))
    best, best_q = -np.inf, None
    for start in np.argsort(values)[-3:]:
        q, v, step = Q[start].copy(), values[start], (hi - lo) / n
        while step.max() > 1e-6 * max(1.0, float((hi - lo).max())):
            moves = [np.clip(q + sgn * step * e, lo, hi) for e in np.eye(len(q)) for sgn in (-1, 1)]
            mv = max_real(p.evaluate_batch(np.array(moves)))
            k = int(np.argmax(mv))
            if mv[k] > v:
                q, v = moves[k], mv[k]
            else:
                step = step / 2
        if v > best:
            best, best_q = v, q
    return float(best), best_q


# ----------------------------------------------------------------------------
# the note's worked examples
# ----------------------------------------------------------------------------


def test_example_i_certified_after_one_bisection():
    # On the full box the vertices are Hurwitz but one of the 6 vertex-pair segments is not, so
    # the box is split once; both halves pass: 3 boxes.
    corners = [EXAMPLE_I.evaluate(v) for v in itertools.product((0, 1), repeat=2)]
    assert all(numpy_max_real(c) < 0 for c in corners)
    assert check_multilinear(EXAMPLE_I, UNIT, budget=1).robustly_stable is None  # the root box alone: not certified
    r = check_multilinear(EXAMPLE_I, UNIT)
    assert (r.robustly_stable, r.boxes, r.certified_fraction, r.counterexample) == (True, 3, 1.0, None)
    assert r.method == "mapping" and r.dependence == "multilinear" and r.dimension == 2
    worst, _ = grid_worst(EXAMPLE_I, UNIT)
    assert worst < 0  # the grid agrees


def test_example_ii_refuted_with_an_exact_counterexample():
    # Vertices and centre Hurwitz; after the first split the vertex (1/2, 0) of [0, 1/2] x [0, 1] is not.
    for q in [*itertools.product((0, 1), repeat=2), (Fr(1, 2), Fr(1, 2))]:
        assert numpy_max_real(EXAMPLE_II.evaluate(q)) < 0
    r = check_multilinear(EXAMPLE_II, UNIT)
    assert r.robustly_stable is False and r.boxes == 2
    assert r.counterexample == {"q1": Fr(1, 2), "q2": Fr(0)}
    assert r.counterexample_coefficients == EXAMPLE_II.evaluate([Fr(1, 2), 0])
    assert numpy_max_real(r.counterexample_coefficients) > 0  # numpy: roots 0.0028 +- 0.86j
    assert not hurwitz_exact(EXAMPLE_II.evaluate([Fr(7, 20), 0]))  # the note's other failing point


def test_vertices_and_centre_pass_but_an_edge_point_deep_down_fails():
    # Found by a random search of the note's form: the four vertices and the centre are Hurwitz
    # (numpy), the first unstable member found is (1, 1/8), after 12 boxes.
    p = note_family([[3.5, 3.7, 1.1, -1.5], [5.1, -2.3, 0.1, 4.8], [5, 2.6, 3.3, 0.3], [3.4, -0.9, 3.1, 3.9]])
    for q in [*itertools.product((0, 1), repeat=2), (0.5, 0.5)]:
        assert numpy_max_real(p.evaluate(q)) < 0
    r = check_multilinear(p, UNIT)
    assert r.robustly_stable is False and r.boxes > 5
    assert r.counterexample == {"q1": Fr(1), "q2": Fr(1, 8)}
    assert numpy_max_real(r.counterexample_coefficients) > 0 and not hurwitz_exact(r.counterexample_coefficients)
    worst, _ = grid_worst(p, UNIT)
    assert worst > 0  # the grid agrees that the family is not robustly stable


def test_edge_theorem_pitfall_family():
    # Note 2.1: p0 = 0.9 + s + s^2 + s^3, p1 = 3s + 3s^2, p2 = 9 + 3s + 3s^2 over [0, 1]^2: all corners
    # Hurwitz, but the edge q1 = 0 holds unstable members (q2 = 1/5 exactly on the axis).
    p = parse_polynomial("0.9 + s + s^2 + s^3 + q1 (3 s + 3 s^2) + q2 (9 + 3 s + 3 s^2)", ("q1", "q2"))
    assert p.dependence == "affine"
    r = check_multilinear(p, UNIT)
    assert r.robustly_stable is False and r.counterexample["q1"] == 0
    assert numpy_max_real(r.counterexample_coefficients) > 0
    assert 0 < r.certified_fraction < 1


# ----------------------------------------------------------------------------
# polynomial dependence (duplicated parameters), degree invariance, budget
# ----------------------------------------------------------------------------


def test_polynomial_dependence_certified_through_duplication():
    # s^3 + 2 s^2 + 2 s + c is Hurwitz iff 0 < c < 4; c = 1 + 8 J (1 - J) lies in [1, 3] on [0, 1].
    # The surrogate 1 + 8 J1 - 8 J1 J2 reaches 9 on the duplicated box: subdivision is needed.
    p = parse_polynomial("s^3 + 2 s^2 + 2 s + 1 + 8 J (1 - J)", ("J",))
    r = check_multilinear(p, {"J": (0, 1)})
    assert (r.robustly_stable, r.dependence, r.dimension) == (True, "polynomial", 2) and r.boxes > 1


def test_polynomial_dependence_counterexample_is_a_member():
    # c = 1 + 16 J (1 - J) = 5 > 4 at J = 1/2 (the centre); roots of s^3 + 2s^2 + 2s + 5 by numpy.
    p = parse_polynomial("s^3 + 2 s^2 + 2 s + 1 + 16 J (1 - J)", ("J",))
    r = check_multilinear(p, {"J": (0, 1)})
    assert r.robustly_stable is False and r.counterexample == {"J": Fr(1, 2)}
    assert r.counterexample_coefficients == (5, 2, 2, 1) and numpy_max_real([5, 2, 2, 1]) > 0


def test_cubic_of_a_parameter():
    r = check_multilinear(parse_polynomial("(s + J)^3", ("J",)), {"J": (1, 2)})
    assert r.robustly_stable is True and r.dimension == 3


def test_marginal_family_exhausts_the_budget():
    # a2 a1 - a0 = (3 J - 1)^2: the member J = 1/3 has roots +-j; no dyadic point ever lands on it.
    p = parse_polynomial("s^3 + s^2 + (1 + (3 J - 1)^2) s + 1", ("J",))
    r = check_multilinear(p, {"J": (0, 1)}, budget=150)
    assert r.robustly_stable is None and r.counterexample is None
    assert r.boxes == r.budget == 150 and r.open_boxes > 0
    assert 0.5 < r.certified_fraction < 1


@pytest.mark.parametrize(
    "text, box, match",
    [
        ("J s^3 + s^2 + s + 1", {"J": (-1, 1)}, "changes sign"),
        ("J s^3 + s^2 + s + 1", {"J": (0, 1)}, "leading coefficient vanishes at J = 0,"),
        ("J tau s^2 + s + 1", {"J": (1, 2), "tau": (0, 1)}, "vanishes"),
        ("(J - 1/2) s^2 + s + 1", {"J": (0, 1)}, "changes sign"),
        ("(J - 1/2)^2 s^2 + s + 1", {"J": (0, 1)}, "vanishes at J = 0.5"),  # interior, polynomial
    ],
)
def test_degree_must_be_invariant(text, box, match):
    with pytest.raises(SpecError, match=match):
        check_multilinear(parse_polynomial(text, ("J", "tau")), box)


def test_leading_coefficient_positive_but_not_at_the_duplicated_vertices():
    # (J - 1/2)^2 + 1/1000 > 0, while its surrogate J1 J2 - J1/2 - J2/2 + 1/4 + 1/1000 < 0 at (0, 1).
    p = parse_polynomial("((J - 1/2)^2 + 0.001) s^2 + s + 1", ("J",))
    assert check_multilinear(p, {"J": (0, 1)}).robustly_stable is True


def test_negative_leading_coefficient_is_fine():
    assert check_multilinear(parse_polynomial("-(s + J)(s + 2)(s + 3)", ("J",)), {"J": (1, 2)}).robustly_stable


# ----------------------------------------------------------------------------
# boxes, degenerate ranges, exact bounds, results
# ----------------------------------------------------------------------------


def test_fixed_and_unused_parameters():
    p = parse_polynomial("(s + J)(s + tau) + k", ("J", "tau", "k", "unused"))
    r = check_multilinear(p, {"J": (1, 2), "tau": (3, 3), "k": (0, 1)})
    assert r.robustly_stable is True and r.dimension == 2  # J and k: s^2 + (J+3) s + 3J + k
    r = check_multilinear(p, {"J": (1, 2), "tau": (-5, -5), "k": (0, 1)})
    assert r.robustly_stable is False and set(r.counterexample) == {"J", "tau", "k"}
    assert not hurwitz_exact(r.counterexample_coefficients)


def test_no_free_parameter_is_one_polynomial():
    p = parse_polynomial("s^3 + s^2 + 2 s + J", ("J",))
    assert check_multilinear(p, {"J": (1, 1)}).robustly_stable is True  # 1 * 2 > 1
    r = check_multilinear(p, {"J": (3, 3)})
    assert r.robustly_stable is False and r.boxes == 1 and r.counterexample == {"J": 3}


def test_float_bounds_are_taken_exactly():
    p = parse_polynomial("s^2 + (J - 0.3) s + 1", ("J",))
    r = check_multilinear(p, {"J": (0.1, 0.5)})
    assert r.robustly_stable is False and r.counterexample == {"J": Fr(0.1)}  # the float 0.1, exactly


def test_sequence_box_and_to_dict():
    r = check_multilinear(EXAMPLE_II, [(0, 1), (0, 1)])
    d = json.loads(json.dumps(r.to_dict()))
    assert d["robustly_stable"] is False and d["method"] == "mapping"
    assert d["counterexample"]["parameters"] == {"q1": 0.5, "q2": 0.0}
    assert d["counterexample"]["parameters_exact"] == {"q1": "1/2", "q2": "0"}
    assert d["counterexample"]["coefficients"] == [float(c) for c in EXAMPLE_II.evaluate([0.5, 0])]
    assert isinstance(r, MappingResult)
    with pytest.raises(AttributeError):
        r.boxes = 0  # frozen


@pytest.mark.parametrize(
    "poly, box, budget, match",
    [
        ("s + 1", UNIT, 10, "expected a ParametricPolynomial"),
        (EXAMPLE_II, {"q1": (0, 1)}, 10, "missing a range"),
        (EXAMPLE_II, {"q1": (0, 1), "q2": (0, 1), "x": (0, 1)}, 10, "'x', which is not a parameter"),
        (EXAMPLE_II, {"q1": (1, 0), "q2": (0, 1)}, 10, "exceeds upper bound"),
        (EXAMPLE_II, {"q1": (0, "a"), "q2": (0, 1)}, 10, r"box.q1\[1\]"),
        (EXAMPLE_II, {"q1": 1, "q2": (0, 1)}, 10, "expected a range"),
        (EXAMPLE_II, [(0, 1)], 10, "expected 2 ranges"),
        (EXAMPLE_II, "q1", 10, "mapping"),
        (EXAMPLE_II, UNIT, 0, "budget"),
        (EXAMPLE_II, UNIT, 2.5, "budget"),
        (PP(("q1", "q2"), [0]), UNIT, 10, "zero polynomial"),
    ],
)
def test_bad_input(poly, box, budget, match):
    with pytest.raises(SpecError, match=match):
        check_multilinear(poly, box, budget=budget)


def test_too_many_dimensions():
    names = tuple(f"q{i}" for i in range(MAX_MAPPING_DIMENSION + 1))
    p = parse_polynomial(" * ".join(f"(s + 1 + {n})" for n in names), names)
    with pytest.raises(SpecError, match=f"at most {MAX_MAPPING_DIMENSION}"):
        check_multilinear(p, {n: (0, 1) for n in names})
    with pytest.raises(SpecError, match="at most"):  # powers count: J^9 gives 9 copies
        check_multilinear(parse_polynomial("s + 1 + J^9", ("J",)), {"J": (0, 1)})


# ----------------------------------------------------------------------------
# against a dense grid plus local search, on random multilinear families
# ----------------------------------------------------------------------------


@st.composite
def hurwitz_vertex(draw, m):
    """A Hurwitz polynomial of degree m from its roots (real, or lightly damped pairs), times a lead in 1..3."""
    c = [Fr(draw(st.integers(1, 3)))]
    k = 0
    while k < m:
        if m - k >= 2 and draw(st.booleans()):
            re, im = Fr(draw(st.integers(1, 6)), 8), Fr(draw(st.integers(0, 16)), 4)
            factor = [re * re + im * im, 2 * re, Fr(1)]
        else:
            factor = [Fr(draw(st.integers(1, 8)), 4), Fr(1)]
        k += len(factor) - 1
        out = [Fr(0)] * (len(c) + len(factor) - 1)
        for i, x in enumerate(c):
            for j, y in enumerate(factor):
                out[i + j] += x * y
        c = out
    return c


@st.composite
def multilinear_families(draw):
    """Bilinear interpolation of four Hurwitz vertex polynomials: every vertex passes, the inside
    may not (about a fifth of the draws need subdivision, a sixth are not robustly stable)."""
    m = draw(st.sampled_from([3, 4]))
    _, q1, q2 = PP.symbols(("q1", "q2"))
    V = [PP.from_coefficients(draw(hurwitz_vertex(m)), ("q1", "q2")) for _ in range(4)]
    return V[0] * (1 - q1) * (1 - q2) + V[1] * q1 * (1 - q2) + V[2] * (1 - q1) * q2 + V[3] * q1 * q2


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(multilinear_families())
def test_agrees_with_a_dense_grid(p):
    r = check_multilinear(p, UNIT, budget=300)
    worst, _ = grid_worst(p, UNIT, n=21)
    if r.robustly_stable:
        assert worst < 1e-9  # certified: no grid or searched point is unstable
    elif r.robustly_stable is False:
        q = r.counterexample
        assert all(0 <= q[k] <= 1 for k in ("q1", "q2"))
        assert r.counterexample_coefficients == p.evaluate(q)
        assert not hurwitz_exact(r.counterexample_coefficients)
        assert numpy_max_real(r.counterexample_coefficients) > -1e-9  # really unstable (or on the axis)
    if worst > 1e-6:
        assert r.robustly_stable is not True


# ----------------------------------------------------------------------------
# dask: the same answer
# ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    from kharitonov_ude import _parallel

    cluster = distributed.LocalCluster(**_parallel.local_cluster_options(processes=False))
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_gives_the_same_answer(client):
    marginal = parse_polynomial("s^3 + s^2 + (1 + (3 J - 1)^2) s + 1", ("J",))
    for p, box, budget in [(EXAMPLE_I, UNIT, 100), (EXAMPLE_II, UNIT, 100), (marginal, {"J": (0, 1)}, 150)]:
        assert check_multilinear(p, box, budget=budget, dask=client) == check_multilinear(p, box, budget=budget)


def test_bad_dask_value():
    with pytest.raises(SpecError, match="dask"):
        check_multilinear(EXAMPLE_II, UNIT, dask="nowhere")
