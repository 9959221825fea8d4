"""Monte-Carlo root clouds of a family, with its test set's roots, the decay-rate line and the damping
rays (continuous time) or the unit circle and the spectral radius (discrete time).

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
from ..families._kinds import counted, is_kind
from ..stability._regions import bilinear_matrix
from ..stability._routh import is_hurwitz_rows  # the package's own arrays: an overflowed row is not Hurwitz
from ._common import (
    FAIL_COLOUR,
    ROBUST_COLOUR,
    VERTEX_MARKERS,
    array_dict,
    axes_or_current,
    describe_kind,
    fmt,
    legend_below,
    nice_ceil,
    picture_family,
)


@dataclass(frozen=True, eq=False)
class RootCloud:
    """Roots of randomly sampled members of the family, and of its test set.

    Attributes
    ----------
    roots : ndarray of complex, shape (N, m)
        Roots of the sampled members (:func:`sample_roots`'s draws).
    stable : ndarray of bool, shape (N,)
        Exact Hurwitz (Schur, in discrete time) verdict of each sampled
        member (not from its roots).
    vertex_roots : dict of str to ndarray of complex
        Roots of ``P11`` .. ``P22`` for a design, ``K1`` .. ``K4`` for an
        interval polynomial, the test set's points for the other kinds.
    alpha : float or None
        Where the decay-rate line ``Re s = -alpha`` is drawn (None in discrete time).
    alpha_source : str
        ``"exact"`` (the family's decay rate from :func:`decay_rate`, edge
        theorem: no member has a root right of the line), ``"given"``, or
        ``"sampled"`` (minus the largest real part among the sampled and
        vertex roots: what the samples show, not a bound); ``""`` in discrete time.
    samples, seed : int
    kind : str
        ``"ude"``, ``"interval"``, ``"interval_plant"`` or ``"affine_polynomial"``.
    segment_roots : dict of str to ndarray of complex, shape (L, m)
        Roots along each segment of the test set (``L`` evenly spaced members, both ends included).
    segment_stable : dict of str to ndarray of bool, shape (L,)
        Exact verdict of each of those members.
    zeta : float or None
        The damping ratio of the rays ``zeta = -Re s / |s|`` drawn (continuous time).
    zeta_source : str
        ``"exact"`` (the family's smallest damping ratio, :func:`damping_ratio`,
        edge theorem on the sector), ``"given"`` or ``"sampled"``.
    radius : float or None
        Discrete time: the family's spectral radius (exact, :func:`spectral_radius`).
    domain : str
        ``"continuous"`` or ``"discrete"``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> cloud = ku.root_cloud_data(ku.example("servo"), 100)
    >>> cloud.roots.shape, bool(cloud.stable.all()), cloud.alpha_source
    ((100, 3), True, 'exact')
    >>> bool(cloud.roots.real.max() <= -cloud.alpha)   # no member right of the exact decay-rate line
    True
    >>> damping = -cloud.roots.real / abs(cloud.roots)
    >>> round(cloud.zeta, 4), bool(damping.min() >= cloud.zeta)   # nor outside the exact damping sector
    (0.9418, True)
    """

    roots: np.ndarray
    stable: np.ndarray
    vertex_roots: dict
    alpha: float | None
    alpha_source: str
    samples: int
    seed: int
    kind: str
    segment_roots: dict | None = None
    zeta: float | None = None
    zeta_source: str = ""
    radius: float | None = None
    domain: str = "continuous"
    segment_stable: dict | None = None

    def to_dict(self) -> dict:
        return array_dict(self, self.__dataclass_fields__)


#: Members sampled along each test segment for its root locus (fewer when there are many segments).
LOCUS_POINTS = 41
#: Polynomials in all the segments' root loci together, at most.
LOCUS_BUDGET = 20_000


def stable_members(family, polys: np.ndarray) -> np.ndarray:
    """Hurwitz (continuous time) or Schur (discrete time, through the bilinear map) verdict of each row."""
    if family.domain == "discrete":
        M = np.asarray(bilinear_matrix(polys.shape[1] - 1), dtype=float)
        polys = polys @ M.T
    return is_hurwitz_rows(polys)


def _floats(p) -> tuple[float, ...]:
    return tuple(float(c) for c in p)


def _test_polynomials(model, family):
    """The points drawn with markers and the segments drawn as root loci."""
    if is_kind(model, "ude"):
        points = model.vertex_polynomials()  # P11 .. P22 (at b0 when the gain is uncertain)
    else:  # the test set's points (Kharitonov's K1..K4 for a continuous interval polynomial)
        points = {t.name: _floats(t.start) for t in family.tests if not t.is_segment}
    segments = {t.name: (_floats(t.start), _floats(t.end)) for t in family.tests if t.is_segment}
    return points, segments


def _loci(family, segments: dict) -> tuple[dict, dict]:
    """Roots along each test segment, and the verdict of each member drawn."""
    if not segments:
        return {}, {}
    count = max(3, min(LOCUS_POINTS, LOCUS_BUDGET // len(segments)))
    lam = np.linspace(0.0, 1.0, count)[:, None]
    roots, stable = {}, {}
    for name, (a, b) in segments.items():
        a, b = np.asarray(a), np.asarray(b)
        polys = a[None, :] + lam * (b - a)[None, :]
        roots[name] = companion_roots(polys)
        stable[name] = stable_members(family, polys)
    return roots, stable


def root_cloud_data(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None, zeta=None) -> RootCloud:
    """Monte-Carlo roots of the family, with the roots of its test set.

    Parameters
    ----------
    target : UDEDesign, IntervalPolynomial, IntervalPlantLoop, AffinePolynomial, a model in named parameters, or a family
        For a multilinear family (decided by the mapping theorem, no finite
        test set) ``alpha`` and ``zeta`` default to the sampled values.
    samples : int
        Random members (the draws of :func:`sample_members` for this seed).
    seed : int
    alpha : float or "exact" or "sampled", optional
        Decay rate to draw as the line ``Re s = -alpha``.  Default the exact
        decay rate of the whole family (:func:`decay_rate`); ``"sampled"``:
        ``-max Re`` over all roots computed.  Continuous time only.
    T : float, optional
        Filter time constant for a design; default ``design.T``.
    zeta : float or "exact" or "sampled", optional
        Damping ratio of the two rays ``-Re s / |s| = zeta`` drawn.  Default
        the exact smallest damping ratio of the family
        (:func:`damping_ratio`).  Continuous time only; a discrete-time
        family gets the unit circle and its exact spectral radius instead.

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
    >>> ku.root_cloud_data(ku.example("bck-6.1"), 100, alpha="sampled").alpha_source
    'sampled'

    A Schur interval family: no sampled root outside the exact spectral radius.

    >>> schur = ku.IntervalPolynomial([0.1, 0.2, 1], [0.2, 0.3, 1], domain="discrete")
    >>> cloud = ku.root_cloud_data(schur, 300)
    >>> round(cloud.radius, 6), bool(abs(cloud.roots).max() <= cloud.radius), list(cloud.segment_roots)[:2]
    (0.447214, True, ['edge 0', 'edge 1'])
    """
    model, family = picture_family(target, T)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise SpecError("samples", f"expected a whole number >= 0, got {samples!r}")
    discrete = family.domain == "discrete"
    points, segments = _test_polynomials(model, family)
    members = sample_members(family, samples, seed)
    polys = family.polynomials(members)
    m = family.degree
    roots = companion_roots(polys) if samples else np.empty((0, m), dtype=complex)
    stable = stable_members(family, polys) if samples else np.empty(0, dtype=bool)
    vertex_roots = dict(zip(points, companion_roots(np.array(list(points.values()), dtype=float)))) if points else {}
    segment_roots, segment_stable = _loci(family, segments)
    everything = np.concatenate([roots.ravel(), *vertex_roots.values(), *(r.ravel() for r in segment_roots.values())])
    if discrete:
        for name, value in (("alpha", alpha), ("zeta", zeta)):
            if value is not None:
                raise SpecError(name, "a discrete-time family has no decay rate or damping ratio; its root cloud "
                                "shows the unit circle and the spectral radius")
        from ..analysis._margins import spectral_radius

        return RootCloud(roots, stable, vertex_roots, None, "", samples, seed, family.kind, segment_roots, None, "",
                         float(spectral_radius(family)), "discrete", segment_stable)
    from ..analysis._margins import damping_ratio, decay_rate

    # the edge theorem's exact margins need a family affine in its parameters; a multilinear one
    # (the mapping theorem's) shows what its samples show
    exact = not family.is_mapping
    for name, value in (("alpha", alpha), ("zeta", zeta)):
        if isinstance(value, str) and value == "exact" and not exact:
            raise SpecError(name, f"the exact value needs a family affine in its parameters (edge theorem), not "
                            f"{describe_kind(family)}; use 'sampled' or a number")
    if alpha is None and not exact:
        alpha = "sampled"
    if zeta is None and not exact:
        zeta = "sampled"
    if alpha is None or (isinstance(alpha, str) and alpha == "exact"):
        alpha, source = float(decay_rate(family)), "exact"
    elif isinstance(alpha, str) and alpha == "sampled":
        alpha, source = (float(-everything.real.max()) if everything.size else math.nan), "sampled"
    else:
        alpha, source = real_number("alpha", alpha), "given"
    if zeta is None or (isinstance(zeta, str) and zeta == "exact"):
        zeta, zeta_source = float(damping_ratio(family)), "exact"
    elif isinstance(zeta, str) and zeta == "sampled":
        with np.errstate(invalid="ignore", divide="ignore"):
            d = -everything.real / np.abs(everything)
        zeta, zeta_source = float(np.nanmin(d)) if d.size else math.nan, "sampled"
    else:
        zeta, zeta_source = real_number("zeta", zeta), "given"
        if not -1 <= zeta <= 1:
            raise SpecError("zeta", f"a damping ratio is in [-1, 1], got {zeta!r}")
    return RootCloud(roots, stable, vertex_roots, alpha, source, samples, seed, family.kind, segment_roots, zeta,
                     zeta_source, None, "continuous", segment_stable)


def _what(data: RootCloud) -> tuple[str, str]:
    """(the test set, the polynomial) in the title."""
    n_points, n_segments = len(data.vertex_roots), len(data.segment_roots or {})
    if data.kind == "ude":
        tests = "the 4 vertex polynomials"
        if n_segments:
            tests += f" and {n_segments} test segments"
        return tests, r"$P_c$ (the closed loop)"
    if data.kind == "interval" and not n_segments:
        return "the 4 Kharitonov polynomials", "the interval polynomial"
    parts = []
    if n_points:
        parts.append(counted(n_points, "test vertex", "test vertices"))
    if n_segments:
        parts.append(counted(n_segments, "box edge" if data.kind in ("interval", "affine_polynomial") else "test segment"))
    tests = "the " + " and ".join(parts) if parts else "the test set"
    return tests, {"interval": "the interval polynomial", "interval_plant": r"$\delta = N_c N_p + D_c D_p$",
                   "affine_polynomial": "the polytope", "parametric": "the family in named parameters"}.get(
        data.kind, "the family")


def plot_root_cloud(target, samples: int = 2000, seed: int = 0, *, alpha=None, T=None, zeta=None, xscale="auto",
                    ax=None):
    """Draw a Monte-Carlo root cloud with the test set's roots and the stability boundary.

    Takes the arguments of :func:`root_cloud_data`, or its result as the first
    argument.  Roots of unstable members are red.  In continuous time the
    imaginary axis, the decay-rate line and the two rays of the smallest
    damping ratio are drawn; in discrete time the unit circle and the circle
    of the spectral radius.

    Parameters
    ----------
    xscale : {"auto", "linear", "symlog"}
        ``"auto"`` uses a symmetric-log real axis (linear near the imaginary
        axis) when the real parts spread over more than a factor of 30, as
        they do with a fast filter pole near ``-1/T``.  Discrete time: linear.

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

    data = target if isinstance(target, RootCloud) else root_cloud_data(target, samples, seed, alpha=alpha, T=T,
                                                                        zeta=zeta)
    if xscale not in ("auto", "linear", "symlog"):
        raise SpecError("xscale", f"expected 'auto', 'linear' or 'symlog', got {xscale!r}")
    discrete = data.domain == "discrete"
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
    loci = data.segment_roots or {}
    if loci:
        verdicts = data.segment_stable or {name: np.ones(len(r), dtype=bool) for name, r in loci.items()}
        good = np.concatenate([r[verdicts[name]].ravel() for name, r in loci.items()])
        bad = np.concatenate([r[~verdicts[name]].ravel() for name, r in loci.items()])
        ax.scatter(good.real, good.imag, s=3, color=LOCUS_COLOUR, alpha=0.6, lw=0, rasterized=True, zorder=2.4)
        what = "box edges" if data.kind in ("interval", "affine_polynomial") else "test segments"
        handles.append(Line2D([], [], ls="none", marker=".", color=LOCUS_COLOUR,
                              label=f"roots along the {len(loci)} {what}"))  # fmt: skip
        if bad.size:  # the exact test's news: members of the test set that are unstable
            ax.scatter(bad.real, bad.imag, s=14, marker="x", color=FAIL_COLOUR, lw=0.9, zorder=3.2)
            count = sum(int((~v).any()) for v in verdicts.values())
            handles.append(Line2D([], [], ls="none", marker="x", ms=5, color=FAIL_COLOUR,
                                  label=f"roots of unstable members on {count} of the {what}"))  # fmt: skip
    named = all(name in VERTEX_MARKERS for name in data.vertex_roots) and len(data.vertex_roots) <= 4
    for name, r in data.vertex_roots.items():
        marker, size = (VERTEX_MARKERS[name], 7) if named else ("o", 5)
        ax.plot(r.real, r.imag, ls="none", marker=marker, ms=size, mfc="none", mec="black", mew=1.2 if named else 0.9)
        if named:
            handles.append(Line2D([], [], ls="none", marker=marker, mfc="none", mec="black", label=f"roots of {name}"))
    if data.vertex_roots and not named:
        handles.append(Line2D([], [], ls="none", marker="o", ms=5, mfc="none", mec="black",
                              label=f"roots of the {len(data.vertex_roots)} test vertices"))  # fmt: skip
    if discrete:
        _discrete_boundary(ax, data, handles)
    else:
        ax.axvline(0, color="black", lw=1.2)
        handles.append(Line2D([], [], color="black", lw=1.2, label="imaginary axis"))
        if data.alpha is not None:
            ax.axvline(-data.alpha, color=DECAY_COLOUR, lw=1.2, ls="--")
            what = {"sampled": "sampled decay rate", "given": "decay rate", "exact": "decay rate of the family"}[
                data.alpha_source
            ]
            sign = " (< 0: unstable)" if data.alpha < 0 else ""
            handles.append(Line2D([], [], color=DECAY_COLOUR, lw=1.2, ls="--",
                                  label=rf"Re $s = -\alpha$, $\alpha$ = {fmt(data.alpha)} 1/s:" f"\n{what}{sign}"))  # fmt: skip
    every = np.concatenate([data.roots.ravel(), *data.vertex_roots.values(), *(r.ravel() for r in loci.values())])
    threshold = None
    if not discrete and xscale != "linear":
        threshold = symlog_threshold(every.real, forced=xscale == "symlog")
    ax.margins(x=0.06, y=0.08)
    if threshold is not None:
        _symlog_axis(ax, threshold)
        scale_note = f"; linear for |Re s| ≤ {fmt(threshold)}, logarithmic beyond (shaded)"
    else:
        scale_note = ""
    if not discrete:
        _damping_rays(ax, data, handles)
        ax.set_xlabel(rf"Re $s$ (1/s{scale_note})")
        ax.set_ylabel(r"Im $s$ (rad/s)")
    else:
        ax.set_xlabel(r"Re $z$ (dimensionless)")
        ax.set_ylabel(r"Im $z$ (dimensionless)")
    unstable = int((~data.stable).sum())
    tests, what = _what(data)
    if not data.segment_roots and tests.endswith("polynomials"):  # the paper's words
        title = (f"Roots of {data.samples} random members (seed {data.seed}) and {tests}\n"
                 f"of {what}: {unstable} of {data.samples} sampled members unstable")
    elif tests == "the test set":  # none: a family the mapping theorem decides
        title = (f"Roots of {data.samples} random members of {what}\n"
                 f"(seed {data.seed}; no finite test set): {unstable} of {data.samples} sampled members unstable")
    else:
        title = (f"Roots of {data.samples} random members of {what}\n"
                 f"and of its {tests[4:]}\n(seed {data.seed}): {unstable} of {data.samples} sampled members unstable")
    ax.set_title(title, fontsize=10)
    legend_below(ax, handles, ncol=2)
    return ax


DECAY_COLOUR = "#8e44ad"
DAMPING_COLOUR = "#16a085"
LOCUS_COLOUR = "#34495e"


def _damping_rays(ax, data: RootCloud, handles: list) -> None:
    """The rays ``s = t (-zeta +- j sqrt(1 - zeta^2))``, ``t >= 0``, to the edge of the Axes.

    Drawn as dense polylines, so they are the true images on a symlog axis (bent in its
    logarithmic part).  Only for ``0 < zeta < 1``: a family with ``zeta <= 0`` is not robustly
    stable, and ``zeta = 1`` is the negative real axis."""
    from matplotlib.lines import Line2D

    z = data.zeta
    if z is None or not math.isfinite(z) or not 0 < z < 1:
        return
    lo, hi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    c, s = -z, math.sqrt(1 - z * z)
    reach = min(abs(lo) / z if lo < 0 else math.inf, max(abs(ylo), abs(yhi)) / s)
    if not math.isfinite(reach) or reach <= 0:
        return
    t = np.unique(np.concatenate([np.linspace(0, reach, 200), np.geomspace(reach * 1e-4, reach, 400)]))
    for sign in (1, -1):
        ax.plot(c * t, sign * s * t, color=DAMPING_COLOUR, lw=1.2, ls="-.", zorder=2.6)
    ax.set_xlim(lo, hi)
    ax.set_ylim(ylo, yhi)
    what = {"exact": "smallest damping ratio of the family", "sampled": "smallest sampled damping ratio",
            "given": "damping ratio"}[data.zeta_source]
    handles.append(Line2D([], [], color=DAMPING_COLOUR, lw=1.2, ls="-.",
                          label=rf"rays $\zeta = -$Re $s/|s|$ = {fmt(z)}:" f"\n{what}"))  # fmt: skip


def _discrete_boundary(ax, data: RootCloud, handles: list) -> None:
    from matplotlib.lines import Line2D

    t = np.linspace(0, 2 * math.pi, 721)
    ax.plot(np.cos(t), np.sin(t), color="black", lw=1.2)
    handles.append(Line2D([], [], color="black", lw=1.2, label="unit circle |z| = 1"))
    if data.radius is not None and data.radius > 0:
        ax.plot(data.radius * np.cos(t), data.radius * np.sin(t), color=DECAY_COLOUR, lw=1.2, ls="--")
        sign = " (> 1: not Schur)" if data.radius >= 1 else ""
        handles.append(Line2D([], [], color=DECAY_COLOUR, lw=1.2, ls="--",
                              label=f"|z| = {fmt(data.radius)}: spectral radius\nof the family{sign}"))  # fmt: skip
    ax.set_aspect("equal", adjustable="datalim")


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
    inner = np.round(np.arange(-threshold, threshold + step / 2, step) / step) * step  # exactly 0, not 1e-17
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
