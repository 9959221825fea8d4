"""The paper's examples (section 4) as ready-made scenarios, their metrics and figures.

Scenarios (all over ``t in [0, 2] s``, zero initial state, UDE estimate starting at 0):

* 4.1 ``xdot = f cos x + u + d``, ``d = 0.5 * 1(t - 0.5)``, ``c = 1(t)``, reference
  ``xm' = -xm + c``, ``k = 0``; UDE with ``T = 10 ms`` for ``f = 1`` (Fig. 2) and
  ``f = 2`` (Fig. 3), and ``f = 1`` with ``T = 100, 10, 1 ms`` (Fig. 4).  The known
  part of the model is ``A = 0``, ``B = 1``: all of ``f cos x`` is left to the estimator.
* 4.2 the servo (20) ``J theta'' = -ks theta - bs theta' - J ds sgn(theta') + tau``,
  ``J = 4e-4 kg m^2``, reference ``wn = 5 rad/s``, ``zeta = 1``, ``c = 1 rad``, the UDE law
  (22) and the TDC law of section 4.2; nominal ``ks = bs = ds = 0`` (Figs. 5, 6) and
  robust ``ks = 0.17 Nm/rad``, ``bs = 0.01 Nms/rad``, ``ds = 0.1 s^-2`` (printed
  ``s^-1`` in the paper; it multiplies ``sgn`` in an acceleration equation) with
  ``T = L = 5 ms`` (Fig. 7) and ``1 ms`` (Fig. 8).

matplotlib is imported only by the drawing functions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._errors import SpecError
from ..families._model import IntervalPlant, ReferenceModel, UDEDesign
from ._simulate import SimulationResult, TDCController, UDEController, simulate

__all__ = [
    "PAPER_SCENARIOS",
    "PAPER_FIGURES",
    "SERVO_INERTIA",
    "PaperScenario",
    "paper_scenario",
    "run_paper_scenarios",
    "paper_metrics",
    "paper_figure",
    "plot_signal",
]

#: Total inertia of the servo of section 4.2, kg m^2.
SERVO_INERTIA = 4.0e-4
#: Start of the window of the control signal's total variation, s.
TV_FROM = 0.1


@dataclass(frozen=True)
class PaperScenario:
    """One simulation of section 4.

    Attributes
    ----------
    name : the key in ``metrics.json``.
    section : ``"4.1"`` or ``"4.2"``.
    figures : the paper's figures it appears in.
    controller : ``"UDE"`` or ``"TDC"``.
    time_constant : ``T`` (UDE) or ``L`` (TDC), s.
    parameters : the plant's parameters, ``(("f", 1.0),)`` or ``(("ks", ..), ("bs", ..), ("ds", ..))``.
    t_final : end time, s.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> s = ku.paper_scenario("servo_robust_ude_5ms")
    >>> s.description
    'section 4.2 servo motor, ks = 0.17, bs = 0.01, ds = 0.1; UDE with T = 5 ms'
    >>> s.figures, s.params
    ((7,), {'ks': 0.17, 'bs': 0.01, 'ds': 0.1})
    >>> s.design().plant.b, s.make_controller().describe()   # b = 1/J
    (2500.0, 'UDE, Gf = 1/(0.005 s + 1)')
    """

    name: str
    section: str
    figures: tuple[int, ...]
    controller: str
    time_constant: float
    parameters: tuple[tuple[str, float], ...]
    t_final: float = 2.0

    @property
    def params(self) -> dict[str, float]:
        return dict(self.parameters)

    @property
    def description(self) -> str:
        what = ", ".join(f"{k} = {v:g}" for k, v in self.parameters)
        tc = "T" if self.controller == "UDE" else "L"
        plant = "first-order nonlinear system" if self.section == "4.1" else "servo motor"
        return f"section {self.section} {plant}, {what}; {self.controller} with {tc} = {self.time_constant * 1e3:g} ms"

    def design(self) -> UDEDesign:
        """The design the controller is built from (known ``a``, ``b``; reference; ``k = 0``)."""
        if self.section == "4.1":
            # x' = f cos x + u + d: known part a = 0, b = 1.  The controller uses only
            # a, b, am, bm, k and T; the box is the linear counterpart's (built-in
            # example "first-order", x' = f x + u, f in [0.5, 2]), for reference.
            plant = IntervalPlant(a=(0.0,), f_lower=(-2.0,), f_upper=(-0.5,), b=1.0)
            return UDEDesign(plant, ReferenceModel(am=(1.0,), bm=1.0), k=(0.0,), T=self.time_constant)
        J = SERVO_INERTIA
        plant = IntervalPlant(a=(0.0, 0.0), f_lower=(0.0, 0.0), f_upper=(0.17 / J, 0.01 / J), b=1.0 / J)
        return UDEDesign(plant, ReferenceModel(am=(25.0, 10.0), bm=25.0), k=(0.0, 0.0), T=self.time_constant)

    def make_controller(self) -> UDEController | TDCController:
        design = self.design()
        if self.controller == "UDE":
            return UDEController.canonical(design)
        return TDCController.canonical(design, L=self.time_constant)

    def plant(self) -> Callable:
        """``f(t, x, u)`` of the true (nonlinear) plant, disturbance excluded."""
        p = self.params
        if self.section == "4.1":
            f = p["f"]
            return lambda t, x, u: f * np.cos(x) + u
        J, ks, bs, ds = SERVO_INERTIA, p["ks"], p["bs"], p["ds"]

        def servo(t, x, u):  # eq. (20)
            return np.array([x[1], (-ks * x[0] - bs * x[1] + u[0]) / J - ds * np.sign(x[1])])

        return servo

    def disturbance(self) -> Callable | None:
        if self.section == "4.1":
            return lambda t: np.array([0.5 if t >= 0.5 else 0.0])  # d = 0.5 * 1(t - 0.5)
        return None

    def run(self, **options) -> SimulationResult:
        """Simulate (``options`` go to :func:`simulate`, e.g. ``dt``)."""
        options.setdefault("t_final", self.t_final)
        return simulate(self.plant(), self.make_controller(), 1.0, disturbance=self.disturbance(), **options)


def _first_order(name, figures, f, T):
    return PaperScenario(name, "4.1", figures, "UDE", T, (("f", f),))


def _servo(name, figures, controller, tc, robust):
    values = (0.17, 0.01, 0.1) if robust else (0.0, 0.0, 0.0)
    return PaperScenario(name, "4.2", figures, controller, tc, tuple(zip(("ks", "bs", "ds"), values)))


_SCENARIOS = (
    _first_order("first_order_f1_T10ms", (2, 4), 1.0, 0.01),
    _first_order("first_order_f2_T10ms", (3,), 2.0, 0.01),
    _first_order("first_order_f1_T100ms", (4,), 1.0, 0.1),
    _first_order("first_order_f1_T1ms", (4,), 1.0, 0.001),
    _servo("servo_nominal_ude_5ms", (5, 6), "UDE", 0.005, False),
    _servo("servo_nominal_tdc_5ms", (5, 6), "TDC", 0.005, False),
    _servo("servo_robust_ude_5ms", (7,), "UDE", 0.005, True),
    _servo("servo_robust_tdc_5ms", (7,), "TDC", 0.005, True),
    _servo("servo_robust_ude_1ms", (8,), "UDE", 0.001, True),
    _servo("servo_robust_tdc_1ms", (8,), "TDC", 0.001, True),
)
_BY_NAME = {s.name: s for s in _SCENARIOS}

#: The scenario keys of ``metrics.json``, in order.
PAPER_SCENARIOS: tuple[str, ...] = tuple(_BY_NAME)
#: Figure number -> the scenarios drawn in it.
PAPER_FIGURES: dict[int, tuple[str, ...]] = {
    2: ("first_order_f1_T10ms",),
    3: ("first_order_f2_T10ms",),
    4: ("first_order_f1_T100ms", "first_order_f1_T10ms", "first_order_f1_T1ms"),
    5: ("servo_nominal_ude_5ms", "servo_nominal_tdc_5ms"),
    6: ("servo_nominal_ude_5ms", "servo_nominal_tdc_5ms"),
    7: ("servo_robust_ude_5ms", "servo_robust_tdc_5ms"),
    8: ("servo_robust_ude_1ms", "servo_robust_tdc_1ms"),
}


def paper_scenario(name: str) -> PaperScenario:
    """The scenario called ``name`` (one of :data:`PAPER_SCENARIOS`).

    Examples
    --------
    Section 4.1, ``x' = f cos x + u + d`` with ``f = 1``, a step disturbance at
    ``t = 0.5 s`` and the UDE with ``T = 10 ms``:

    >>> import kharitonov_ude as ku
    >>> ku.PAPER_SCENARIOS[:2]
    ('first_order_f1_T10ms', 'first_order_f2_T10ms')
    >>> scenario = ku.paper_scenario("first_order_f1_T10ms")
    >>> scenario.section, scenario.controller, scenario.time_constant
    ('4.1', 'UDE', 0.01)
    >>> round(scenario.run().metrics()["e_max"], 4)
    0.0099
    """
    try:
        return _BY_NAME[name]
    except (KeyError, TypeError):
        raise SpecError("scenario", f"unknown scenario {name!r}; expected one of {', '.join(PAPER_SCENARIOS)}") from None


def run_paper_scenarios(names=None, progress: Callable[[str], None] | None = None) -> dict[str, SimulationResult]:
    """Run the named scenarios (default all of :data:`PAPER_SCENARIOS`), in that order.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> results = ku.run_paper_scenarios(["first_order_f1_T10ms", "first_order_f2_T10ms"], progress=print)
    first_order_f1_T10ms
    first_order_f2_T10ms
    >>> sorted(results), results["first_order_f2_T10ms"].controller
    (['first_order_f1_T10ms', 'first_order_f2_T10ms'], 'UDE')
    """
    names = PAPER_SCENARIOS if names is None else tuple(names)
    scenarios = [paper_scenario(name) for name in names]  # validate before the work
    out = {}
    for scenario in scenarios:
        if progress is not None:
            progress(scenario.name)
        out[scenario.name] = scenario.run()
    return out


def paper_metrics(results: dict[str, SimulationResult]) -> dict[str, dict[str, float]]:
    """``{scenario: {"e_max", "u_tv", "u_max"}}``: ``e_max = max |xm_1 - x_1|`` over the run,
    ``u_tv`` the total variation of ``u`` over ``t in [0.1, t_final]``, ``u_max = max |u|``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> metrics = ku.paper_metrics(ku.run_paper_scenarios(["first_order_f1_T10ms", "first_order_f2_T10ms"]))
    >>> {name: round(m["e_max"], 4) for name, m in metrics.items()}   # f = 2 doubles the error
    {'first_order_f1_T10ms': 0.0099, 'first_order_f2_T10ms': 0.0191}
    """
    return {name: result.metrics(tv_from=TV_FROM) for name, result in results.items()}


# ----------------------------------------------------------------------------
# drawing
# ----------------------------------------------------------------------------

_UNITS = {
    "4.1": {"x": "x (dimensionless)", "u": "u (dimensionless)", "e": "x_m - x (dimensionless)", "xu": "x, x_m, u (dimensionless)"},
    "4.2": {"x": "angle (rad)", "u": "torque tau (N m)", "e": "theta_m - theta (rad)"},
}


def plot_signal(result: SimulationResult, signal: str, ax=None, label: str | None = None, window=None, **style):
    """Draw one signal of a simulation on ``ax`` (a new figure's axes when None) and return ``ax``.

    Parameters
    ----------
    result : SimulationResult
    signal : {"output", "reference", "control", "error", "abs_error", "estimate", "lumped"}
        ``x_1``, ``xm_1``, ``u``, ``xm_1 - x_1``, ``|xm_1 - x_1|``, the estimate ``ud_hat``, the
        true lumped uncertainty ``ud``.
    window : (t0, t1), optional
        Draw only this time window.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> result = ku.paper_scenario("first_order_f1_T10ms").run()
    >>> ax = ku.plot_signal(result, "control", label="u")
    >>> ax = ku.plot_signal(result, "estimate", ax=ax, label="ud_hat", window=(0.5, 1.0))
    >>> [(line.get_label(), len(line.get_xdata())) for line in ax.lines]
    [('u', 2001), ('ud_hat', 501)]
    """
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure().subplots()
    t = result.t
    series = {
        "output": result.x[:, 0],
        "reference": result.xm[:, 0],
        "control": result.u[:, 0],
        "error": result.e[:, 0],
        "abs_error": np.abs(result.e[:, 0]),
        "estimate": result.ud_hat[:, 0],
        "lumped": result.ud[:, 0],
    }
    if signal not in series:
        raise SpecError("signal", f"unknown signal {signal!r}; expected one of {', '.join(series)}")
    y = series[signal]
    if window is not None:
        keep = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
        t, y = t[keep], y[keep]
    ax.plot(t, y, label=label, **style)
    return ax


def _finish(ax, xlabel="t (s)", ylabel=None, title=None, legend=True):
    ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(fontsize=8, loc="best")


def _ms(result_or_scenario) -> str:
    return f"{result_or_scenario.time_constant * 1e3:g} ms"


def _first_order_figure(fig, result, scenario):
    units = _UNITS["4.1"]
    ax_a, ax_b = fig.subplots(1, 2)
    plot_signal(result, "reference", ax_a, label="reference x_m", color="k", linestyle="--")
    plot_signal(result, "output", ax_a, label="output x", color="C0")
    plot_signal(result, "control", ax_a, label="control u", color="C3")
    _finish(ax_a, ylabel=units["xu"], title="(a) the output and the control signal")
    plot_signal(result, "error", ax_b, label=f"x_m - x (T = {_ms(scenario)})", color="C0")
    _finish(ax_b, ylabel=units["e"], title="(b) the tracking error")
    f = scenario.params["f"]
    fig.suptitle(f"UDE control of x' = f cos x + u + d, f = {f:g}, T = {_ms(scenario)}; d = 0.5 from t = 0.5 s")


def _time_constant_figure(fig, results, scenarios):
    units = _UNITS["4.1"]
    ax_a, ax_b = fig.subplots(1, 2)
    plot_signal(results[0], "reference", ax_a, label="reference x_m", color="k", linestyle="--")
    for i, (res, sc) in enumerate(zip(results, scenarios)):
        plot_signal(res, "output", ax_a, label=f"x, T = {_ms(sc)}", color=f"C{i}")
        plot_signal(res, "abs_error", ax_b, label=f"|x_m - x|, T = {_ms(sc)}", color=f"C{i}")
    _finish(ax_a, ylabel=units["x"], title="(a) the output")
    ax_b.set_yscale("log")
    ax_b.set_ylim(1e-7, 1.0)
    _finish(ax_b, ylabel="|x_m - x| (dimensionless, log scale)", title="(b) the tracking error")
    fig.suptitle("Effect of the filter time constant T (f = 1): the error shrinks in proportion to T")


#: Below this |error| (rad) a simulated tracking error is round-off: the output is the reference model's.
ROUND_OFF = 1e-12


def _zoom_window(scenarios) -> tuple[float, float]:
    """Ten periods of the TDC oscillation (period L) from t = 1 s, where the transient is over."""
    L = max(sc.time_constant for sc in scenarios)
    return (1.0, round(1.0 + 10 * L, 6))


def _servo_rows(fig, results, scenarios, rows, zoom=None):
    """One column per controller; rows "output", "control", "zoom" (the control over ``zoom``)
    and "error".  Each row shares its y axis across the columns, so UDE and TDC are compared
    on one scale (the UDE's round-off error is drawn as the zero it is)."""
    units = _UNITS["4.2"]
    axes = fig.subplots(len(rows), 2, squeeze=False, sharey="row")
    full = [axes[r, c] for r, what in enumerate(rows) if what != "zoom" for c in range(2)]
    for ax in full[1:]:
        ax.sharex(full[0])
    for col, (res, sc) in enumerate(zip(results, scenarios)):
        letter = "(a) UDE control" if sc.controller == "UDE" else "(b) time delay control"
        tc = ("T" if sc.controller == "UDE" else "L") + f" = {_ms(sc)}"
        for row, what in enumerate(rows):
            ax = axes[row, col]
            title = f"{letter}, {tc}" if row == 0 else None
            if what == "output":
                plot_signal(res, "reference", ax, label="reference theta_m", color="k", linestyle="--")
                plot_signal(res, "output", ax, label=f"theta, {sc.controller}", color="C0")
                ylabel = units["x"]
            elif what == "control":
                plot_signal(res, "control", ax, label=f"tau, {sc.controller}", color="C3", linewidth=0.8)
                ylabel = units["u"]
            elif what == "zoom":
                plot_signal(res, "control", ax, label=f"tau, {sc.controller}", color="C3", window=zoom, linewidth=0.9,
                            marker=".", markersize=2.5)  # fmt: skip
                keep = (res.t >= zoom[0] - 1e-12) & (res.t <= zoom[1] + 1e-12)
                swing = float(np.ptp(res.u[keep, 0]))
                ylabel = units["u"]
                title = (f"{title}\n" if title else "") + (
                    f"zoom into t in [{zoom[0]:g}, {zoom[1]:g}] s: tau varies by {swing:.2g} N m"
                )
            else:
                e_max = float(np.max(np.abs(res.e[:, 0])))
                label = f"theta_m - theta, {sc.controller}"
                if e_max < ROUND_OFF:
                    label += f" (max |.| = {e_max:.1g} rad: round-off, zero on this scale)"
                plot_signal(res, "error", ax, label=label, color="C2")
                ylabel = units["e"]
            last = row == len(rows) - 1
            _finish(ax, ylabel=ylabel, title=title, xlabel="t (s)" if last or what == "zoom" else None,
                    legend=False)  # fmt: skip
            ax.legend(fontsize=8, loc="lower right" if what == "output" else "upper right")
            if not last and what != "zoom" and rows[row + 1] != "zoom":
                ax.tick_params(labelbottom=False)
    for row, what in enumerate(rows):
        if what in ("control", "zoom"):  # headroom: the legend sits above the signal, not on it
            lo, hi = axes[row, 0].get_ylim()
            axes[row, 0].set_ylim(lo, hi + 0.3 * (hi - lo))
    return axes


def paper_figure(number: int, results: dict[str, SimulationResult] | None = None, figsize=None):
    """The paper's Figure ``number`` (2 to 8) as a ``matplotlib.figure.Figure``.

    ``results`` maps scenario names to simulations (missing ones are run).  The
    figure is built without pyplot, so it needs no GUI backend.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.PAPER_FIGURES[2]
    ('first_order_f1_T10ms',)
    >>> fig = ku.paper_figure(2)                # runs the scenario it needs
    >>> [ax.get_title() for ax in fig.axes]
    ['(a) the output and the control signal', '(b) the tracking error']
    """
    from matplotlib.figure import Figure

    if number not in PAPER_FIGURES:
        raise SpecError("figure", f"expected one of {sorted(PAPER_FIGURES)}, got {number!r}")
    names = PAPER_FIGURES[number]
    results = dict(results or {})
    for name in names:
        if name not in results:
            results[name] = paper_scenario(name).run()
    res = [results[name] for name in names]
    scs = [paper_scenario(name) for name in names]
    if number in (2, 3):
        fig = Figure(figsize=figsize or (11, 4.2), layout="constrained")
        _first_order_figure(fig, res[0], scs[0])
    elif number == 4:
        fig = Figure(figsize=figsize or (11, 4.2), layout="constrained")
        _time_constant_figure(fig, res, scs)
    elif number == 5:
        fig = Figure(figsize=figsize or (11, 6), layout="constrained")
        _servo_rows(fig, res, scs, ("output", "error"))
        fig.suptitle("Servo motor, nominal plant (ks = bs = ds = 0): responses under UDE and TDC, T = L = 5 ms")
    elif number == 6:
        fig = Figure(figsize=figsize or (11, 6), layout="constrained")
        _servo_rows(fig, res, scs, ("control", "zoom"), zoom=(1.0, 1.05))
        fig.suptitle("Servo motor, nominal plant: the control signals (TDC oscillates with period L)")
    else:
        fig = Figure(figsize=figsize or (11, 10.5), layout="constrained")
        _servo_rows(fig, res, scs, ("output", "control", "zoom", "error"), zoom=_zoom_window(scs))
        ms = _ms(scs[0])
        fig.suptitle(f"Servo motor, robust case (ks = 0.17 Nm/rad, bs = 0.01 Nms/rad, ds = 0.1): T = L = {ms}")
    return fig
