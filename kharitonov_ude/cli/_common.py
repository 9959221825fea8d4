"""What the check's reports share: the Monte-Carlo run with its progress bar, the ``--plot`` cloud's default
size and the library's error words in the command line's spelling (``_cli`` and ``_cli_parametric`` both
import them, so neither reaches into the other)."""

from __future__ import annotations

import sys

from .._errors import SpecError

#: Sampled members in the root cloud of ``--plot`` when neither ``--samples N`` nor
#: ``--plot-samples N`` is given (``--plot-samples`` sets the cloud alone, e.g. beside a Monte Carlo
#: of a million members: a million verdicts are quick, a million roots in a picture are neither
#: quick nor readable).
PLOT_SAMPLES = 1000

#: A progress bar is considered from this many Monte-Carlo draws on (tqdm is imported only then) ...
PROGRESS_MIN_SAMPLES = 1 << 21
#: ... and shown once the run has taken this many seconds.
PROGRESS_DELAY = 0.5


def progress_bar(args):
    """A tqdm bar on stderr for a long Monte Carlo, or None: never under --json or when
    stderr is not a terminal.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> progress_bar(SimpleNamespace(json=True, samples=10**9)) is None
    True
    """
    if args.json or args.samples < PROGRESS_MIN_SAMPLES or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=args.samples, desc="monte carlo", unit=" samples", unit_scale=True,
                file=sys.stderr, delay=PROGRESS_DELAY, leave=False)


def run_monte_carlo(target, args):
    """The Monte Carlo of ``--samples N`` (``--seed``, ``--dask``), with a progress bar when it is long.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from kharitonov_ude import example
    >>> args = SimpleNamespace(json=True, samples=200, seed=1, dask=None)
    >>> run_monte_carlo(example("servo").family(), args).unstable
    0
    """
    from ..analysis._montecarlo import monte_carlo

    bar = progress_bar(args)
    try:
        return monte_carlo(target, args.samples, args.seed, progress=None if bar is None else bar.update,
                           dask=args.dask)
    finally:
        if bar is not None:
            bar.close()


def cli_spelling(exc: SpecError, flag: str) -> SpecError:
    """A library error about an output path, in the CLI's words (its flag, ``--force``).

    Examples
    --------
    >>> cli_spelling(SpecError("path", "exists; pass force=True"), "--plot").problem
    'exists; pass --force'
    """
    return SpecError(flag, exc.problem.replace("force=True", "--force"))
