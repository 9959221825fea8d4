"""Monte-Carlo root clouds of a family, with the vertex polynomials' roots and the decay-rate line.

Every picture is a *data* function (numpy only, a frozen result with ``to_dict()``) and a
*drawing* function taking that result or the data function's arguments and ``ax=None``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._errors import SpecError
from .._validate import real_number
from ..analysis._montecarlo import companion_roots, sample_members
from ..families._family import PolynomialFamily
from ..families._interval import IntervalPolynomial
from ..families._model import UDEDesign
from ..stability._routh import is_hurwitz_batch
from ._common import (
    FAIL_COLOUR,
    ROBUST_COLOUR,
    VERTEX_MARKERS,
    array_dict,
    axes_or_current,
    family_target,
    fmt,
    legend_below,
    nice_ceil,
)


@dataclass(frozen=True, eq=False)
class RootCloud:
    """Roots of randomly sampled members of the family, and of its vertex polynomials.

    Attributes
    ----------
    roots : ndarray of complex, shape (N, m)
        Roots of the sampled members (:func:`sample_roots`'s draws).
    stable : ndarray of bool, shape (N,)
        Exact Hurwitz verdict of each sampled member (not from its roots).
    vertex_roots : dict of str to ndarray of complex
        Roots of ``P11`` .. ``P22`` (or ``K1`` .. ``K4``).
    alpha : float or None
        Where the decay-rate line ``Re s = -alpha`` is drawn.
    alpha_source : str
        ``"exact"`` (the family's decay rate from :func:`decay_rate`, edge
        theorem: no member has a root right of the line), ``"given"``, or
        ``"sampled"`` (minus the largest real part among the sampled and
        vertex roots: what the samples show, not a bound).
    samples, seed : int
    kind : str

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> cloud = ku.root_cloud_data(ku.example("servo"), 100)
    >>> cloud.roots.shape, bool(cloud.stable.all()), cloud.alpha_source
    ((100, 3), True, 'exact')
    >>> bool(cloud.roots.real.max() <= -cloud.alpha)   # no member right of the exact decay-rate line
    True
    """

    roots: np.ndarray
    stable: np.ndarray
    vertex_roots: dict
    alpha: float | None
    alpha_source: str
    samples: int
    seed: int
    kind: str

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


def root_cloud_data(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None) -> RootCloud:
    """Monte-Carlo roots of the family, with the vertex polynomials' roots.

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, or any model with a family (a model in named parameters, a loop...)
        For a family other than a UDE design or an interval polynomial the
        marked polynomials are the points of its test set (at most 16; none
        for the mapping test), the members are sampled uniformly in its
        parameter box, and the default ``alpha`` is its exact decay rate when
        it is affine in its parameters, else the sampled one.
    samples : int
        Random members (the draws of :func:`sample_members` for this seed).
    seed : int
    alpha : float or "exact" or "sampled", optional
        Decay rate to draw as the line ``Re s = -alpha``.  Default: for a UDE
        design the exact decay rate of the whole family (:func:`decay_rate`),
        for an interval polynomial the sampled one, ``-max Re`` over all roots
        computed.
    T : float, optional
        Filter time constant for a design; default ``design.T``.

    Returns
    -------
    RootCloud

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> soft = ku.UDEDesign(ku.IntervalPlant([0, 0], [-100, -15], [425, 25], b=2500),   # examples/soft-servo.toml
    ...                     ku.ReferenceModel([25, 10], bm=25), k=[0, 0], T=0.1)
    >>> cloud = ku.root_cloud_data(soft, 200, seed=1)
    >>> int((~cloud.stable).sum()), round(cloud.alpha, 4)   # a negative decay rate: not robustly stable
    (1, -0.883)
    >>> ku.root_cloud_data(ku.example("bck-6.1"), 100).alpha_source   # sampled, for an interval polynomial
    'sampled'
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise SpecError("samples", f"expected a whole number >= 0, got {samples!r}")
    if not isinstance(target, (UDEDesign, IntervalPolynomial)):
        return _family_cloud(target, samples, seed, alpha, T)
    target = family_target(target)
    if isinstance(target, UDEDesign):
        if T is not None:
            target = target.with_T(real_number("T", T))
        target._require_T(None)
        vertices = target.vertex_polynomials()
        kind = "ude"
    else:
        vertices = target.kharitonov()
        kind = "interval"
    members = sample_members(target, samples, seed)
    # members of the family model (for a UDE loop with an uncertain gain: f and b)
    polys = target.family().polynomials(members) if kind == "ude" else members
    m = len(next(iter(vertices.values()))) - 1
    roots = companion_roots(polys) if samples else np.empty((0, m), dtype=complex)
    stable = is_hurwitz_batch(polys) if samples else np.empty(0, dtype=bool)
    vertex_roots = dict(zip(vertices, companion_roots(np.array(list(vertices.values()), dtype=float))))
    if alpha is None:
        alpha = "exact" if kind == "ude" else "sampled"
    if alpha == "exact":
        if kind != "ude":
            raise SpecError("alpha", "the exact decay rate is computed for UDE designs; use 'sampled' or a number")
        from ..analysis._margins import decay_rate

        alpha, source = float(decay_rate(target)), "exact"
    elif alpha == "sampled":
        everything = np.concatenate([roots.ravel(), *vertex_roots.values()])
        alpha, source = float(-everything.real.max()), "sampled"
    else:
        alpha, source = real_number("alpha", alpha), "given"
    return RootCloud(roots, stable, vertex_roots, alpha, source, samples, seed, kind)


#: Test-set points drawn in the root cloud of a family other than a UDE design or an interval polynomial.
MAX_CLOUD_VERTICES = 16
_MARKER_CYCLE = ("o", "s", "^", "D", "v", "<", ">", "p", "h", "*", "P", "X", "d", "8", "H", "+")


def _family_cloud(target, samples: int, seed: int, alpha, T) -> RootCloud:
    """The root cloud of any family model (a model in named parameters, a loop, a polytope...):
    sampled members, and the points of its test set (at most :data:`MAX_CLOUD_VERTICES`)."""
    from ..analysis._montecarlo import family_of

    if T is not None:
        if not hasattr(target, "with_T"):
            raise SpecError("T", "only a UDE design has a filter time constant")
        target = target.with_T(real_number("T", T))
    family = family_of(target)
    points = [t for t in family.tests if not t.is_segment][:MAX_CLOUD_VERTICES]
    vertices = {t.name: np.array([float(c) for c in t.start]) for t in points}
    members = sample_members(family, samples, seed)
    polys = family.polynomials(members) if samples else np.empty((0, family.degree + 1))
    m = family.degree
    roots = companion_roots(polys) if samples else np.empty((0, m), dtype=complex)
    stable = is_hurwitz_batch(polys) if samples else np.empty(0, dtype=bool)
    vertex_roots = dict(zip(vertices, companion_roots(np.array(list(vertices.values()), dtype=float)))) if vertices else {}
    exact_possible = isinstance(family, PolynomialFamily) and family.domain == "continuous"
    if alpha is None:
        alpha = "exact" if exact_possible else "sampled"
    if alpha == "exact":
        if not exact_possible:
            raise SpecError("alpha", "the exact decay rate needs a family affine in its parameters (edge theorem); "
                            "use 'sampled' or a number")
        from ..analysis._margins import decay_rate

        alpha, source = float(decay_rate(family)), "exact"
    elif alpha == "sampled":
        everything = np.concatenate([roots.ravel(), *vertex_roots.values()]) if (samples or vertex_roots) else np.zeros(1)
        alpha, source = float(-everything.real.max()), "sampled"
    else:
        alpha, source = real_number("alpha", alpha), "given"
    return RootCloud(roots, stable, vertex_roots, alpha, source, samples, seed, family.kind)


def plot_root_cloud(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None, xscale="auto", ax=None):
    """Draw a Monte-Carlo root cloud with the vertex roots, the imaginary axis and the decay-rate line.

    Takes the arguments of :func:`root_cloud_data`, or its result as the first
    argument.  Roots of unstable members are red.

    Parameters
    ----------
    xscale : {"auto", "linear", "symlog"}
        ``"auto"`` uses a symmetric-log real axis (linear near the imaginary
        axis) when the real parts spread over more than a factor of 30, as
        they do with a fast filter pole near ``-1/T``.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import kharitonov_ude as ku
    >>> cloud = ku.root_cloud_data(ku.example("bck-6.1"), 500, seed=2)
    >>> ax = ku.plot_root_cloud(cloud, ax=Figure().subplots())   # draw a computed cloud
    >>> ax = ku.plot_root_cloud(ku.example("servo"), 300, xscale="linear", ax=Figure().subplots())
    >>> ax.get_xscale()
    'linear'
    """
    from matplotlib.lines import Line2D

    data = target if isinstance(target, RootCloud) else root_cloud_data(target, samples, seed, alpha=alpha, T=T)
    ax = axes_or_current(ax)
    handles = []
    if data.samples:
        good = data.roots[data.stable].ravel()
        bad = data.roots[~data.stable].ravel()
        ax.scatter(good.real, good.imag, s=4, color=ROBUST_COLOUR, alpha=0.35, lw=0, rasterized=True)
        handles.append(Line2D([], [], ls="none", marker=".", color=ROBUST_COLOUR,
                              label=f"roots of {int(data.stable.sum())} stable members"))  # fmt: skip
        if bad.size:
            # on top of the vertex markers: the unstable members' roots are the news
            ax.scatter(bad.real, bad.imag, s=9, color=FAIL_COLOUR, alpha=0.7, lw=0, rasterized=True, zorder=3)
            handles.append(Line2D([], [], ls="none", marker=".", color=FAIL_COLOUR,
                                  label=f"roots of {int((~data.stable).sum())} unstable members"))  # fmt: skip
    for i, (name, r) in enumerate(data.vertex_roots.items()):
        marker = VERTEX_MARKERS.get(name, _MARKER_CYCLE[i % len(_MARKER_CYCLE)])
        ax.plot(r.real, r.imag, ls="none", marker=marker, ms=7, mfc="none", mec="black", mew=1.2)
        handles.append(Line2D([], [], ls="none", marker=marker, mfc="none", mec="black",
                              label=f"roots of {name}"))  # fmt: skip
    ax.axvline(0, color="black", lw=1.2)
    handles.append(Line2D([], [], color="black", lw=1.2, label="imaginary axis"))
    if data.alpha is not None:
        ax.axvline(-data.alpha, color="#8e44ad", lw=1.2, ls="--")
        what = {"sampled": "sampled decay rate", "given": "decay rate", "exact": "decay rate of the family"}[
            data.alpha_source
        ]
        sign = " (< 0: unstable)" if data.alpha < 0 else ""
        handles.append(Line2D([], [], color="#8e44ad", lw=1.2, ls="--",
                              label=rf"Re $s = -\alpha$, $\alpha$ = {fmt(data.alpha)} 1/s:" f"\n{what}{sign}"))  # fmt: skip
    if xscale not in ("auto", "linear", "symlog"):
        raise SpecError("xscale", f"expected 'auto', 'linear' or 'symlog', got {xscale!r}")
    every = np.concatenate([data.roots.ravel(), *data.vertex_roots.values()])
    threshold = symlog_threshold(every.real, forced=xscale == "symlog") if xscale != "linear" else None
    ax.margins(x=0.06, y=0.08)
    if threshold is not None:
        _symlog_axis(ax, threshold)
        scale_note = f"; linear for |Re s| ≤ {fmt(threshold)}, logarithmic beyond (shaded)"
    else:
        scale_note = ""
    ax.set_xlabel(rf"Re $s$ (1/s{scale_note})")
    ax.set_ylabel(r"Im $s$ (rad/s)")
    unstable = int((~data.stable).sum())
    what = {"ude": r"$P_c$ (the closed loop)", "interval": "the interval polynomial"}.get(data.kind, "the family")
    vertices = {"ude": "vertex", "interval": "Kharitonov"}.get(data.kind, "test-set")
    count = len(data.vertex_roots)
    marked = f" and the {count} {vertices} polynomials" if count else ""
    ax.set_title(
        f"Roots of {data.samples} random members (seed {data.seed}){marked}\n"
        f"of {what}: {unstable} of {data.samples} sampled members unstable",
        fontsize=10,
    )
    legend_below(ax, handles, ncol=2)
    return ax


#: A gap of at least this factor between the slow and the fast real parts earns a symlog axis.
SYMLOG_GAP = 5.0


def symlog_threshold(re: np.ndarray, forced: bool = False) -> float | None:
    """Where the linear part of a symmetric-log real axis should end, or None for a linear axis.

    The roots of a UDE loop come in two groups: the slow ones near the imaginary axis (the ones
    that decide stability and decay) and fast ones near ``-1/T`` (the filter).  A linear axis
    squeezes the slow group into a stripe, so the largest gap (a factor of at least
    ``SYMLOG_GAP``) in the sorted ``|Re s|`` separates them, and the threshold is the round
    (1-2-5) number at or above 1.5 times the slow group's largest ``|Re s|``: the slow group fills
    the linear part.  ``forced``: a threshold even without a gap (twice the median, rounded)."""
    a = np.sort(np.abs(np.asarray(re, dtype=float)))
    a = a[a > 1e-9 * a[-1]] if a.size and a[-1] > 0 else a[:0]
    if a.size < 2:
        return 1.0 if forced else None
    logs = np.log10(a)
    gaps = np.diff(logs)
    gaps[: max(1, a.size // 10) - 1] = 0.0  # the slow group holds at least a tenth of the roots
    i = int(np.argmax(gaps))
    if gaps[i] >= math.log10(SYMLOG_GAP):
        threshold = nice_ceil(1.5 * a[i])
        if a[-1] >= 3 * threshold:
            return threshold
    return nice_ceil(2 * float(np.median(a))) if forced else None


def _symlog_axis(ax, threshold: float) -> None:
    """A symlog x axis: the linear part twice as wide as a decade, ticks at round numbers in both
    parts (a step of about a quarter of the threshold inside, 1-2-5 per decade outside), and the
    logarithmic part shaded, so a reader does not take distances there at face value."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_xscale("symlog", linthresh=threshold, linscale=2.0)
    ax.autoscale_view()
    lo, hi = ax.get_xlim()
    step = nice_ceil(threshold / 5)
    inner = np.arange(-threshold, threshold + step / 2, step)
    outer = [
        sign * m * 10.0**e
        for e in range(math.floor(math.log10(threshold)), math.ceil(math.log10(max(abs(lo), abs(hi), threshold))) + 1)
        for m in (1.0, 2.0, 5.0)
        for sign in (-1.0, 1.0)
        if m * 10.0**e > threshold * (1 + 1e-9)
    ]
    ticks = sorted(t for t in [*inner, *outer] if lo <= t <= hi)
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}".replace("-", "\u2212")))
    for a, b in ((lo, -threshold), (threshold, hi)):
        if a < b:
            ax.axvspan(a, b, color="#000000", alpha=0.05, lw=0, zorder=0)
    ax.set_xlim(lo, hi)
