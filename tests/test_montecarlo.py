"""Monte-Carlo sampling: reproducible, chunk-independent, roots on demand."""

import numpy as np

from kharitonov_ude import IntervalPolynomial, example, monte_carlo, sample_members, sample_roots
from kharitonov_ude.analysis import _montecarlo


def test_same_seed_same_answer_and_seed_matters():
    d = example("first-order").with_T(1.2)
    a, b = monte_carlo(d, 4000, seed=7), monte_carlo(d, 4000, seed=7)
    assert a == b
    assert monte_carlo(d, 4000, seed=8).unstable != a.unstable or monte_carlo(d, 4000, seed=8).unstable_sample != a.unstable_sample


def test_samples_do_not_depend_on_block_size(monkeypatch):
    d = example("servo")
    ref = sample_members(d, 3000, seed=3)
    # the same draws are the prefix of a longer run
    assert np.array_equal(sample_members(d, 5000, seed=3)[:3000], ref)
    lo, hi = np.array(d.plant.f_lower), np.array(d.plant.f_upper)
    assert np.all(ref >= lo) and np.all(ref <= hi)


def test_unstable_fraction_matches_geometry():
    # s + c0, c0 in [-1, 3]: unstable for c0 <= 0, a quarter of the box.
    fam = IntervalPolynomial((-1.0, 1.0), (3.0, 1.0))
    r = monte_carlo(fam, 40000, seed=0, include_corners=False)
    assert abs(r.unstable / r.samples - 0.25) < 0.01
    assert r.unstable_sample[0] <= 0


def test_corners_are_added_only_for_small_boxes():
    fam = IntervalPolynomial([0.5] * 14 + [1.0], [1.0] * 14 + [1.0])
    assert monte_carlo(fam, 10, seed=0).corners == 0  # 15 dimensions > 12
    assert monte_carlo(example("servo"), 0).corners == 4


def test_memory_stays_bounded_by_block(monkeypatch):
    seen = []
    real = _montecarlo.is_hurwitz_columns  # the Monte Carlo tests members held column-wise

    def spy(c):
        seen.append(c.shape[1])
        return real(c)

    monkeypatch.setattr(_montecarlo, "is_hurwitz_columns", spy)
    monte_carlo(example("servo"), 3 * _montecarlo.BLOCK + 5, seed=0)
    assert sum(seen) == 3 * _montecarlo.BLOCK + 5 + 4  # the draws and the 4 corners
    assert max(seen) <= _montecarlo.BLOCK


def test_sample_roots_shape_and_values():
    d = example("servo")
    roots = sample_roots(d, 50, seed=2)
    assert roots.shape == (50, 3)
    f = sample_members(d, 50, seed=2)
    expected = np.sort_complex(np.roots(d.pc(f[0])[::-1]))
    assert np.allclose(np.sort_complex(roots[0]), expected)


def test_bad_sample_counts_are_spec_errors():
    import pytest

    from kharitonov_ude import SpecError

    for bad in (-1, 2.5, True):
        with pytest.raises(SpecError, match="samples"):
            monte_carlo(example("servo"), bad)
