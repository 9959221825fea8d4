"""Monte-Carlo validation of a verdict: sample the box, test each member.

Sampling checks a verdict, it never proves one.  Verdicts come from the
batched Routh test (no eigenvalues); roots are computed only for the few
samples that are drawn in a picture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from ..families._family import PolynomialFamily
from ..stability._routh import is_hurwitz_columns
from .._validate import real_matrix, whole_number
from ..families._kinds import family_of  # the one way to a model's family (kept here as a name)

__all__ = ["MonteCarloResult", "monte_carlo", "sample_members", "sample_roots", "companion_roots", "damping_of_rows",
           "family_of", "MAX_SAMPLES", "MAX_RETURNED_SAMPLES", "count_text"]

#: Most members one Monte Carlo tests: a day or so at 15 million a second; 1e99 is refused at once.
MAX_SAMPLES = 10**12
#: Most members whose parameters or roots are returned as an array (``sample_members``,
#: ``sample_roots``): about 1 GiB of floats for a few parameters.
MAX_RETURNED_SAMPLES = 10**7

#: Samples drawn from one generator; generator ``i`` is ``SeedSequence(seed, spawn_key=(i,))``,
#: so the samples depend on the seed only, never on how the work is chunked.
BLOCK = 1 << 16

#: Corners of the box are added to the samples while the box has at most this many dimensions.
MAX_CORNER_DIMENSION = 12


@dataclass(frozen=True)
class MonteCarloResult:
    """Outcome of a Monte-Carlo check.

    Attributes
    ----------
    samples : int
        Members tested (random draws plus box corners).
    unstable : int
        How many of them are not Hurwitz.
    unstable_sample : tuple of float or None
        One unstable member's parameters (``f`` for a UDE design, the
        coefficients for an interval polynomial), the first one found.
    corners : int
        How many of ``samples`` are box corners.
    seed : int

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.monte_carlo(ku.example("first-order").with_T(2.0), 1000).to_dict()
    {'samples': 1002, 'unstable': 330, 'unstable_sample': [-2.0], 'corners': 2, 'seed': 0}
    """

    samples: int
    unstable: int
    unstable_sample: tuple[float, ...] | None
    corners: int
    seed: int

    def to_dict(self) -> dict:
        return {
            "samples": self.samples,
            "unstable": self.unstable,
            "unstable_sample": None if self.unstable_sample is None else list(self.unstable_sample),
            "corners": self.corners,
            "seed": self.seed,
        }


def _box(family: PolynomialFamily):
    return np.asarray(family.lower, dtype=float), np.asarray(family.upper, dtype=float)


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    d = lo.size
    bits = (np.arange(1 << d)[:, None] >> np.arange(d)[None, :]) & 1
    return np.where(bits == 1, hi, lo)


def _draws(seed: int, index: int, count: int, d: int) -> np.ndarray:
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    return rng.random((count, d))


def _block(lo, hi, seed: int, index: int, count: int) -> np.ndarray:
    return lo + (hi - lo) * _draws(seed, index, count, lo.size)


def _block_columns(lo, hi, seed: int, index: int, count: int) -> np.ndarray:
    """``_block(...).T`` (the same numbers), built column by column: numpy is slow on an
    inner dimension of a handful of parameters."""
    out = np.ascontiguousarray(_draws(seed, index, count, lo.size).T)
    out *= (hi - lo)[:, None]
    out += lo[:, None]
    return out


def _block_count(samples: int) -> int:
    return -(-samples // BLOCK)


def _block_size(samples: int, index: int) -> int:
    return min(BLOCK, samples - index * BLOCK)


def count_text(count: int) -> str:
    """A count for a one-line message (``10**400`` is not written out in full).

    Examples
    --------
    >>> count_text(1000), count_text(10**400)
    ('1000', 'about 10^400')
    """
    import math

    return str(count) if count < 10**15 else f"about 10^{round(math.log10(count))}"


def _checked(target, count, seed, count_name: str, limit: int = MAX_SAMPLES):
    """The arguments every sampling function takes, checked (before any work)."""
    count = whole_number(count_name, count)
    if count > limit:
        raise SpecError(count_name, f"{count_text(count)} members is above the limit of {count_text(limit)}")
    seed = whole_number("seed", seed)
    return family_of(target), count, seed  # a UDE design without T is refused here


def sample_members(target, count: int, seed: int = 0) -> np.ndarray:
    """The first ``count`` random parameter vectors that :func:`monte_carlo` draws.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> f = ku.sample_members(ku.example("servo"), 1000, seed=1)   # uniform in the box [0, 425] x [0, 25]
    >>> f.shape, bool((f >= 0).all() and (f[:, 0] <= 425).all() and (f[:, 1] <= 25).all())
    ((1000, 2), True)
    """
    target, count, seed = _checked(target, count, seed, "count", MAX_RETURNED_SAMPLES)
    lo, hi = _box(target)
    blocks = [_block(lo, hi, seed, i, _block_size(count, i)) for i in range(_block_count(count))]
    return np.concatenate(blocks) if blocks else np.empty((0, lo.size))


def _test(target, cols: np.ndarray):
    """(tested, unstable, first unstable parameters or None) for parameters held column-wise."""
    polys = target.polynomials_columns(cols)
    if target.domain == "discrete":  # Schur iff the bilinear image (1 - s)^n f((1 + s)/(1 - s)) is Hurwitz
        from ..stability._regions import bilinear_matrix

        polys = np.asarray(bilinear_matrix(polys.shape[0] - 1), dtype=float) @ polys
    stable = is_hurwitz_columns(polys)
    bad = np.flatnonzero(~stable)
    first = tuple(float(v) for v in cols[:, bad[0]]) if bad.size else None
    return cols.shape[1], int(bad.size), first


def _test_blocks(target, samples: int, seed: int, start: int, stop: int):
    """Test the random blocks ``start .. stop - 1`` of a run of ``samples`` draws.

    One unit of work, here or on a dask worker: the result depends only on its arguments.
    """
    lo, hi = _box(target)
    tested = unstable = 0
    first = None
    for index in range(start, stop):
        n, bad, example = _test(target, _block_columns(lo, hi, seed, index, _block_size(samples, index)))
        tested += n
        unstable += bad
        if first is None:
            first = example
    return tested, unstable, first


def monte_carlo(
    target,
    samples: int,
    seed: int = 0,
    include_corners: bool = True,
    progress=None,
    dask=None,
    blocks_per_task: int | None = None,
) -> MonteCarloResult:
    """Test ``samples`` random members of the family (plus the box corners).

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, IntervalPlantLoop, AffinePolynomial, a model in named parameters, PolynomialFamily or ParametricFamily
        Sampled uniformly in its parameter box: a UDE design (with ``T``
        set) in ``f`` (and ``b`` when uncertain), an interval polynomial in
        its coefficient box, an interval-plant loop in the plant's
        coefficients, a polytope or a model in named parameters
        (``ParametricUDEDesign``...) in its parameters.
    samples : int
        Random draws, uniform in the box; memory stays bounded (one block of
        ``BLOCK`` draws at a time per worker) for any count.
    seed : int
        Block ``i`` of the draws comes from ``SeedSequence(seed, spawn_key=(i,))``:
        the result depends on the seed only, not on how the blocks are shared
        out (``blocks_per_task``, ``dask``, the number of workers).
    include_corners : bool
        Add all ``2^d`` corners while ``d <= MAX_CORNER_DIMENSION``.
    progress : callable, optional
        Called with the number of random draws tested after each block (each
        task on dask).
    dask : None, str or distributed.Client
        None runs here.  ``"local"`` starts a local dask cluster (2 worker
        processes), ``"tcp://host:port"`` uses an existing scheduler, a
        ``distributed.Client`` is used as it is.  Needs ``dask[distributed]``,
        imported only then.
    blocks_per_task : int, optional
        Blocks per unit of work (default 1 here; on dask about 8 tasks of at
        most 16 blocks each).  Has no effect on the result.

    Returns
    -------
    MonteCarloResult
        ``unstable_sample`` is the first unstable member in the order corners,
        then the draws, whoever tested them.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.monte_carlo(ku.example("servo"), 100_000, seed=1)
    MonteCarloResult(samples=100004, unstable=0, unstable_sample=None, corners=4, seed=1)
    """
    from .._parallel import map_chunks

    target, samples, seed = _checked(target, samples, seed, "samples")  # before any work is sent out
    if blocks_per_task is not None:
        blocks_per_task = whole_number("blocks_per_task", blocks_per_task, minimum=1)
    if not isinstance(include_corners, (bool, np.bool_)):
        raise SpecError("include_corners", f"expected True or False, got {include_corners!r}")
    if progress is not None and not callable(progress):
        raise SpecError("progress", f"expected a callable or None, got {type(progress).__name__}")
    lo, hi = _box(target)
    tested = unstable = corners = 0
    first = None
    if include_corners and lo.size <= MAX_CORNER_DIMENSION:
        corner_params = _corners(lo, hi)
        corners = corner_params.shape[0]
        tested, unstable, first = _test(target, np.ascontiguousarray(corner_params.T))
    blocks = _block_count(samples)
    if blocks_per_task is None:
        blocks_per_task = 1 if dask is None else max(1, min(16, -(-blocks // 8)))
    step = blocks_per_task
    chunks = [(target, samples, seed, start, min(start + step, blocks)) for start in range(0, blocks, step)]
    sizes = [min(samples, stop * BLOCK) - start * BLOCK for (_, _, _, start, stop) in chunks]
    for n, bad, example in map_chunks(_test_blocks, chunks, dask=dask, progress=progress, sizes=sizes):
        tested += n
        unstable += bad
        if first is None:
            first = example
    return MonteCarloResult(tested, unstable, first, corners, seed)


def damping_of_rows(rows: np.ndarray) -> np.ndarray:
    """Smallest damping ratio ``-Re s / |s|`` of the roots of each row (lowest power first); ``-inf`` for a
    row whose roots are not finite.

    Examples
    --------
    >>> damping_of_rows(np.array([[1.0, 1.0, 1.0], [2.0, 3.0, 1.0]])).round(6).tolist()   # s^2 + s + 1: 1/2
    [0.5, 1.0]
    """
    with np.errstate(all="ignore"):
        lead = rows[:, -1:]
        rows = rows / np.where(lead != 0, lead, 1.0)
        roots = companion_roots(rows)
        mod = np.abs(roots)
        d = np.where(mod > 0, -roots.real / np.where(mod > 0, mod, 1.0), 0.0)
    out = np.min(d, axis=1)
    return np.where(np.all(np.isfinite(roots), axis=1), out, -np.inf)


def companion_roots(coeffs: np.ndarray) -> np.ndarray:
    """Roots of many polynomials at once: (N, m+1) lowest power first -> (N, m) complex.

    Examples
    --------
    >>> import numpy as np
    >>> import kharitonov_ude as ku
    >>> np.sort_complex(ku.companion_roots([[2, 3, 1], [6, 5, 1]]))   # (s + 1)(s + 2), (s + 2)(s + 3)
    array([[-2.+0.j, -1.+0.j],
           [-3.+0.j, -2.+0.j]])
    """
    coeffs = np.asarray(coeffs, dtype=float) if isinstance(coeffs, np.ndarray) else coeffs
    if isinstance(coeffs, np.ndarray) and coeffs.ndim == 1:
        coeffs = coeffs[None, :]
    elif isinstance(coeffs, (list, tuple)) and coeffs and not hasattr(coeffs[0], "__len__"):
        coeffs = [coeffs]
    c = real_matrix("coefficients", coeffs)
    if c.shape[1] < 2:
        raise SpecError("coefficients", f"expected polynomials of degree >= 1 (m+1 >= 2 columns), got shape {c.shape}")
    zero_lead = np.flatnonzero(c[:, -1] == 0)
    if zero_lead.size:
        raise SpecError(f"coefficients[{zero_lead[0]}, {c.shape[1] - 1}]", "the leading coefficient is 0")
    m = c.shape[1] - 1
    comp = np.zeros((c.shape[0], m, m))
    comp[:, 1:, :-1] = np.eye(m - 1)
    comp[:, :, -1] = -c[:, :-1] / c[:, -1:]
    return np.linalg.eigvals(comp)


def sample_roots(target, count: int, seed: int = 0) -> np.ndarray:
    """Roots of ``count`` sampled members (for root-cloud pictures): shape (count, degree).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> roots = ku.sample_roots(ku.example("servo"), 500, seed=1)
    >>> roots.shape, bool(roots.real.max() < -2.62)   # the exact decay rate is 2.6233
    ((500, 3), True)
    """
    family, count, seed = _checked(target, count, seed, "count", MAX_RETURNED_SAMPLES)
    return companion_roots(family.polynomials(sample_members(family, count, seed)))
