"""Time-domain UDE and TDC controllers and a fixed-step simulator.

The plant is ``xdot = f(t, x, u) + d(t)`` (any Python callable ``f``, nonlinear
allowed); the designer knows ``A`` and ``B`` of the model
``xdot = (A + F) x + B u + d`` (eq. (1) of the paper), the reference model
``xm' = Am xm + Bm c`` (2) and the error-feedback gain ``K`` (4).  Both
controllers are ``u = B^+ [(Am - A) x + Bm c - K e] + ud_hat`` with
``e = xm - x``; they differ in how they estimate the lumped uncertainty

    ud = B^+ [-F x - d] = B^+ [A x + B u - xdot]                  (eq. (9))

* UDE (eq. (10)-(11)): ``ud_hat = Gf(s) ud``.  With a strictly proper filter
  ``Gf`` the derivative in ``ud`` is never formed: for the filter state
  ``zeta`` (``zeta' = Af zeta + bf ud``, ``ud_hat = cf zeta``) the shifted state
  ``eta = zeta + bf B^+ x`` obeys ``eta' = Af eta - Af bf B^+ x + bf (B^+ A x + u)``
  and ``ud_hat = cf eta - (cf bf) B^+ x``: states, command and filtered signals
  only.  For ``Gf = 1/(T s + 1)`` this is the paper's (11), and for the
  canonical form (13)-(14) it is (15).
* TDC (Youcef-Toumi & Ito, as written in section 4.2 of the paper):
  ``ud_hat(t) = u(t - L) + B^+ [A x(t - L) - (x(t) - x(t - L)) / L]``, i.e.
  ``u(t) = u(t - L) + B^+ [...]`` with the state derivative estimated from
  delayed states.

Integrator: classical fixed-step RK4 on the joint state (plant, reference model
and, for the UDE, the filter states).  Fixed step because the TDC needs a
history buffer on a grid with ``L / dt`` an integer, and because the same grid
makes runs deterministic and directly comparable between controllers.  RK4
because the loops are stiff only mildly (fastest pole about ``1/T`` or ``1/L``;
the default step is a tenth of it, ``|h lambda| ~ 0.1``, well inside RK4's
stability region with a local error ~1e-7 relative).  The TDC control signal
jumps at multiples of ``L`` (it is a neutral delay system); each step stores the
state and the control at its start, middle (RK4's dense output) and end (left
limit), and stage ``j`` of step ``k`` reads stage ``j`` of step ``k - L/dt``, so
jumps on the grid are carried exactly.  Signals are evaluated at the end of a
step as left limits (``t + dt (1 - 1e-6)``), so a step in ``c`` or ``d`` at a
grid point is integrated without smearing.

The controllers, their filter and the structural-constraint check are in ``_controllers``; this
module holds the results and the simulator, and re-exports every public name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .._errors import SpecError, SpecTypeError
from ..families._kinds import is_kind
from .._validate import real_number, real_vector
from ._controllers import (
    LowPassFilter,
    StructuralConstraintError,
    TDCController,
    UDEController,
    canonical_matrices,
    check_structural_constraint,
    linear_plant,
)


__all__ = [
    "LowPassFilter",
    "UDEController",
    "TDCController",
    "SimulationResult",
    "StructuralConstraintError",
    "check_structural_constraint",
    "canonical_matrices",
    "linear_plant",
    "law_state_space",
    "simulate",
    "total_variation",
]

#: Fraction of a step by which the end-of-step stage is moved inside the step
#: (signals and plant see the left limit there).
_END_NUDGE = 1e-6
#: Default number of steps per fastest controller time constant (T or L).
STEPS_PER_TIME_CONSTANT = 10
# ----------------------------------------------------------------------------
# results
# ----------------------------------------------------------------------------


def total_variation(t, u, t_from: float | None = None, t_to: float | None = None) -> float:
    """``sum |u[k+1] - u[k]|`` over the samples with ``t_from <= t <= t_to`` (all channels summed).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.total_variation([0, 1, 2, 3], [0, 1, 0, 1]), ku.total_variation([0, 1, 2, 3], [0, 1, 0, 1], t_from=1)
    (3.0, 2.0)
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    u = np.asarray(u, dtype=float)
    if u.shape[:1] != t.shape:
        raise SpecError("u", f"expected {t.size} samples (one per time in t), got shape {u.shape}")
    u = u.reshape(t.size, -1)
    mask = np.ones(t.size, dtype=bool)
    if t_from is not None:
        mask &= t >= t_from - 1e-12
    if t_to is not None:
        mask &= t <= t_to + 1e-12
    seg = u[mask]
    return float(np.sum(np.abs(np.diff(seg, axis=0)))) if seg.shape[0] > 1 else 0.0


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Trajectories on the fixed grid ``t`` (K + 1 samples).

    Attributes
    ----------
    t : (K+1,) times in s.
    x, xm : (K+1, n) plant and reference-model states.
    e : (K+1, n) tracking error ``xm - x`` (eq. (3)).
    u : (K+1, r) control (right limit at each grid point).
    ud_hat : (K+1, r) the controller's estimate of the lumped uncertainty.
    ud : (K+1, r) the true lumped uncertainty ``B^+ [A x + B u - xdot]`` (eq. (9)),
        from the plant's own derivative.
    controller : ``"UDE"`` or ``"TDC"``; ``description`` says which filter or delay.
    dt : the step; ``integrator`` names the method.
    unmatched : max over the run of ``|(I - B B^+)(xdot - A x - B u)|``: the part of
        the uncertainty outside the range of ``B`` (zero when the matching
        condition holds; the controller cannot cancel it).
    diverged : True when the state left the floating-point range (an unstable loop);
        the samples from there on are nan.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> design = ku.example("first-order")
    >>> m = ku.canonical_matrices(design)
    >>> r = ku.simulate(ku.linear_plant(m["A"] + [[1.0]], m["B"]), ku.UDEController.canonical(design), t_final=1.0)
    >>> r.t.shape, r.x.shape, r.u.shape, r.dt, r.controller, r.diverged
    ((1001,), (1001, 1), (1001, 1), 0.001, 'UDE', False)
    >>> r.at(0.5), round(float(r.y[r.at(0.5)]), 3), r.unmatched
    (500, 0.396, 0.0)
    >>> sorted(r.metrics())
    ['e_max', 'u_max', 'u_tv']
    """

    t: np.ndarray
    x: np.ndarray
    xm: np.ndarray
    u: np.ndarray
    ud_hat: np.ndarray
    ud: np.ndarray
    controller: str
    description: str
    dt: float
    unmatched: float
    diverged: bool = False
    integrator: str = "fixed-step RK4"

    @property
    def e(self) -> np.ndarray:
        return self.xm - self.x

    @property
    def y(self) -> np.ndarray:
        """The output ``y = x_1``."""
        return self.x[:, 0]

    def metrics(self, tv_from: float = 0.1, tv_to: float | None = None, component: int = 0) -> dict[str, float]:
        """``e_max = max |xm_i - x_i|`` (``i = component``, default the output ``x_1``),
        ``u_tv`` = total variation of ``u`` over ``[tv_from, tv_to]``, ``u_max = max |u|``."""
        return {
            "e_max": float(np.max(np.abs(self.e[:, component]))),
            "u_tv": total_variation(self.t, self.u, tv_from, tv_to),
            "u_max": float(np.max(np.abs(self.u))),
        }

    def at(self, time: float) -> int:
        """Index of the grid point nearest ``time``."""
        return int(np.argmin(np.abs(self.t - time)))

    def to_dict(self) -> dict:
        return {
            "controller": self.controller,
            "description": self.description,
            "integrator": self.integrator,
            "dt": self.dt,
            "unmatched": self.unmatched,
            "diverged": self.diverged,
            "t": self.t.tolist(),
            "x": self.x.tolist(),
            "xm": self.xm.tolist(),
            "u": self.u.tolist(),
            "ud_hat": self.ud_hat.tolist(),
            "ud": self.ud.tolist(),
        }


# ----------------------------------------------------------------------------
# simulator
# ----------------------------------------------------------------------------


def _signal(name: str, signal, size: int, t_probe: float = 0.0) -> Callable[[float], np.ndarray]:
    """A callable ``t -> array (size,)``; constants and scalars accepted."""
    if signal is None:
        zero = np.zeros(size)
        return lambda t: zero
    if not callable(signal):
        raw = np.asarray(signal, dtype=object)
        if any(isinstance(v, (str, bytes, bool)) or v is None for v in raw.reshape(-1)):  # "1" is not a signal
            raise SpecError(name, f"expected a number, an array of numbers or a callable of t, got {signal!r}")
        try:
            value = np.array(signal, dtype=float).reshape(-1)
        except (TypeError, ValueError, OverflowError):
            raise SpecError(name, "expected a number, an array of numbers or a callable of t") from None
        if not np.isfinite(value).all():
            raise SpecError(name, f"expected finite values, got {value.tolist()}")
        if value.size == 1:
            value = np.full(size, value[0])
        if value.size != size:
            raise SpecError(name, f"expected {size} value(s), got {value.size}")
        return lambda t: value
    probe = np.asarray(signal(t_probe), dtype=float)
    if not np.isfinite(probe).all():
        raise SpecError(name, f"the callable returned {probe.tolist()} at t = {t_probe}: expected finite values")
    if probe.size == 1 and size == 1:
        return lambda t: np.asarray(signal(t), dtype=float).reshape(1)
    if probe.shape != (size,):
        raise SpecError(name, f"expected the callable to return an array of shape ({size},), got shape {probe.shape}")
    return lambda t: np.asarray(signal(t), dtype=float)


def _step_size(controller, t_final: float, dt, steps: int) -> tuple[float, int]:
    L = controller.delay
    if dt is None:
        dt = min(controller.time_scale / steps, t_final / 100)
        if L is not None:
            dt = L / math.ceil(L / dt - 1e-9)
    else:
        dt = real_number("dt", dt)
        if dt <= 0:
            raise SpecError("dt", f"expected a step > 0, got {dt!r}")
        if L is not None and abs(L / dt - round(L / dt)) > 1e-9 * (L / dt):
            raise SpecError("dt", f"the delay L = {L!r} must be a whole number of steps, got dt = {dt!r}")
    count = max(1, math.ceil(t_final / dt - 1e-9))
    return dt, count


def _probe(fn, sizes: tuple[int, ...]) -> list[np.ndarray]:
    """The matrices of a linear map ``fn(*vectors) -> vector``, one per argument."""
    zeros = [np.zeros(k) for k in sizes]
    out = []
    for a, k in enumerate(sizes):
        cols = []
        for i in range(k):
            args = list(zeros)
            args[a] = np.eye(k)[i]
            cols.append(np.asarray(fn(*args), dtype=float))
        out.append(np.column_stack(cols) if cols else np.zeros((np.asarray(fn(*zeros)).size, 0)))
    return out


def _linear_law(controller) -> dict:
    """Everything but the plant is linear: compile the control law to matrices.

    Joint state ``s = (x, xm, z)``, ``z`` the UDE filter states (row-major, one
    filter per input channel) and ``hist = (x(t - L), u(t - L))`` for the TDC:

        u = Gs s + Gc c + Gd hist,   (xm, z)' = Hs s + Hu u + Hc c,   ud_hat = Ws s + Wd hist.

    The formulas below are the readable statement of the laws; probing them with
    unit vectors turns each evaluation into a few matrix products.
    """
    A, B, Am, Bm, K, Bp = controller.A, controller.B, controller.Am, controller.Bm, controller.K, controller.Bp
    n, r = B.shape
    p = Bm.shape[1]
    BpA = Bp @ A
    if controller.delay is None:
        Af, bf, cf = controller.filter.state_space()
        m = Af.shape[0]
        nz = r * m

        def estimate(x, xm, z, hist):  # ud_hat = cf eta - (cf bf) B^+ x
            return z.reshape(r, m) @ cf - (cf @ bf) * (Bp @ x)

        def filter_rate(x, z, u):  # eta' = Af eta - Af bf B^+ x + bf (B^+ A x + u)
            return (z.reshape(r, m) @ Af.T - np.outer(Bp @ x, Af @ bf) + np.outer(BpA @ x + u, bf)).reshape(nz)

        def z0(x0):  # zeta(0) = 0, so the estimate starts at 0
            return np.outer(Bp @ x0, bf).reshape(nz)

        nh = 0
    else:
        L = controller.L
        nz, nh = 0, n + r

        def estimate(x, xm, z, hist):  # u(t - L) + B^+ [A x(t - L) - (x(t) - x(t - L)) / L]
            xd, ud = hist[:n], hist[n:]
            return ud + BpA @ xd - (Bp @ (x - xd)) / L

        def filter_rate(x, z, u):
            return np.zeros(0)

        def z0(x0):
            return np.zeros(0)

    def control(s, c, hist):  # u = B^+ [(Am - A) x + Bm c - K (xm - x)] + ud_hat
        x, xm, z = s[:n], s[n : 2 * n], s[2 * n :]
        return Bp @ ((Am - A) @ x + Bm @ c - K @ (xm - x)) + estimate(x, xm, z, hist)

    def rest_rate(s, u, c):
        x, xm, z = s[:n], s[n : 2 * n], s[2 * n :]
        return np.concatenate([Am @ xm + Bm @ c, filter_rate(x, z, u)])

    size = 2 * n + nz
    Gs, Gc, Gd = _probe(control, (size, p, nh))
    Hs, Hu, Hc = _probe(rest_rate, (size, r, p))
    Ws, Wd = _probe(lambda s, hist: estimate(s[:n], s[n : 2 * n], s[2 * n :], hist), (size, nh))
    return dict(Gs=Gs, Gc=Gc, Gd=Gd, Hs=Hs, Hu=Hu, Hc=Hc, Ws=Ws, Wd=Wd, z0=z0)


def law_state_space(controller: UDEController) -> dict[str, np.ndarray]:
    """The UDE law as one proper LTI system from ``(c, x)`` to ``u``: what a controller implements.

    States ``w = (xm, eta)`` (reference model, shifted filter states, see the
    module docstring), inputs ``(c, x)`` (command first, then the measured
    state), output ``u``:

        w' = A w + B (c, x),   u = C w + D (c, x).

    Obtained from the law's matrices by substituting ``u`` into the filter's
    rate (``u`` enters ``eta'``).  ``w0(x0)`` is the initial state that makes the
    estimate start at 0 with ``xm(0) = x0`` (as :func:`simulate` does).

    Returns
    -------
    dict
        ``A, B, C, D`` and ``w0`` (a function of ``x0``).

    Examples
    --------
    >>> from kharitonov_ude import UDEController, example
    >>> m = law_state_space(UDEController.canonical(example("first-order")))
    >>> m["A"].shape, m["B"].shape, m["D"].shape
    ((2, 2), (2, 2), (1, 2))
    """
    if not isinstance(controller, UDEController):
        raise SpecTypeError("controller", f"expected a UDEController, got {type(controller).__name__}"
                            + ("; did you mean UDEController.canonical(design)?" if is_kind(controller, "ude") else ""))
    law = _linear_law(controller)
    n = controller.A.shape[0]
    Gs, Gc, Hs, Hu, Hc = (law[key] for key in ("Gs", "Gc", "Hs", "Hu", "Hc"))
    Gx, Gw = Gs[:, :n], Gs[:, n:]
    Hx, Hw = Hs[:, :n], Hs[:, n:]
    A = Hw + Hu @ Gw
    B = np.hstack([Hc + Hu @ Gc, Hx + Hu @ Gx])
    C = Gw
    D = np.hstack([Gc, Gx])

    def w0(x0):
        x0 = np.asarray(x0, dtype=float).reshape(n)
        return np.concatenate([x0, law["z0"](x0)])

    return {"A": A, "B": B, "C": C, "D": D, "w0": w0}


def simulate(
    plant: Callable,
    controller: UDEController | TDCController,
    command=1.0,
    *,
    disturbance=None,
    t_final: float = 2.0,
    x0=None,
    dt: float | None = None,
    steps_per_time_constant: int = STEPS_PER_TIME_CONSTANT,
) -> SimulationResult:
    """Simulate ``xdot = plant(t, x, u) + disturbance(t)`` under a UDE or TDC controller.

    Parameters
    ----------
    plant : callable
        ``plant(t, x, u) -> xdot`` with ``x`` of shape (n,), ``u`` of shape (r,).
    controller : UDEController or TDCController
    command : callable or float or array_like
        ``c(t)``, shape (p,) (a scalar when p = 1); a constant is ``c(t) = value`` for
        ``t >= 0``.  Default the unit step ``1(t)``.
    disturbance : callable or None
        ``d(t)`` of shape (n,) (a scalar when n = 1), added to the plant derivative.
    t_final : float
        End time; the grid runs to ``ceil(t_final / dt) * dt``.
    x0 : array_like, optional
        Initial plant state (default 0); the reference model starts at the same
        state, the UDE estimate at 0 (the paper's zero initial filter value).
    dt : float, optional
        Step; default ``min(T or L) / steps_per_time_constant`` (also at most
        ``t_final / 100``), for TDC rounded down so that ``L / dt`` is a whole number.

    Returns
    -------
    SimulationResult

    Examples
    --------
    The paper's servo (section 4.2) with its true friction, under the UDE law (15):

    >>> import numpy as np
    >>> import kharitonov_ude as ku
    >>> J = 4e-4
    >>> def servo(t, x, u):                     # any callable xdot = f(t, x, u)
    ...     return np.array([x[1], (-0.17 * x[0] - 0.01 * x[1] + u[0]) / J - 0.1 * np.sign(x[1])])
    >>> r = ku.simulate(servo, ku.UDEController.canonical(ku.example("servo")), command=1.0, t_final=0.5)
    >>> r.dt, float(r.t[-1]), round(r.metrics()["e_max"], 3)
    (0.0005, 0.5, 0.085)
    """
    if not isinstance(controller, (UDEController, TDCController)):
        hint = "; did you mean UDEController.canonical(design)?" if is_kind(controller, "ude") else ""
        raise SpecTypeError(
            "controller", f"expected a UDEController or TDCController, got {type(controller).__name__}{hint}"
        )
    if not callable(plant):
        raise SpecError("plant", f"expected a callable f(t, x, u), got {type(plant).__name__}")
    t_final = real_number("t_final", t_final)
    if t_final <= 0:
        raise SpecError("t_final", f"expected a positive end time, got {t_final!r}")
    if isinstance(steps_per_time_constant, bool) or not isinstance(steps_per_time_constant, int) or steps_per_time_constant < 1:
        raise SpecError("steps_per_time_constant", f"expected a whole number >= 1, got {steps_per_time_constant!r}")
    h, count = _step_size(controller, t_final, dt, steps_per_time_constant)
    A, B, Bp = controller.A, controller.B, controller.Bp
    n, r = B.shape
    P = np.eye(n) - B @ Bp
    x0 = np.zeros(n) if x0 is None else np.array(real_vector("x0", np.atleast_1d(x0).tolist(), n, "the state dimension"))
    c_of = _signal("command", command, controller.Bm.shape[1])
    d_of = _signal("disturbance", disturbance, n)

    probe = np.asarray(plant(0.0, x0.copy(), np.zeros(r)), dtype=float)
    if probe.size != n:
        raise SpecError("plant", f"expected plant(t, x, u) to return {n} value(s), got shape {probe.shape}")
    has_d = disturbance is not None

    law = _linear_law(controller)
    Gs, Gc, Gd, Hs, Hu, Hc, Ws, Wd = (law[key] for key in ("Gs", "Gc", "Gd", "Hs", "Hu", "Hc", "Ws", "Wd"))
    nz = Gs.shape[1] - 2 * n
    z0 = law["z0"](x0)
    is_ude = controller.delay is None
    if not is_ude:
        N = int(round(controller.L / h))
        hist = np.full((count + 1, 3, n + r), np.nan)  # per step: (x, u) at start, middle, end
        pre_start = np.concatenate([x0, np.zeros(r)])  # history before t = 0

    def evaluate(k, j, t, s):
        """Joint-state derivative, control and plant derivative at stage j of step k."""
        c = c_of(t)
        u = Gs @ s + Gc @ c
        if not is_ude:
            u += Gd @ (hist[k - N, j] if k >= N else pre_start)
        xdot = np.asarray(plant(t, s[:n], u), dtype=float).reshape(n)
        if has_d:
            xdot = xdot + d_of(t)
        return np.concatenate((xdot, Hs @ s + Hu @ u + Hc @ c)), u, xdot

    size = 2 * n + nz
    S = np.empty((count + 1, size))
    U = np.empty((count + 1, r))
    XD = np.empty((count + 1, n))
    s = np.concatenate([x0, x0, z0])
    S[0] = s
    half, end_nudge = 0.5 * h, h * (1.0 - _END_NUDGE)
    diverged = False
    for k in range(count):
        t = k * h
        k1, U[k], XD[k] = evaluate(k, 0, t, s)
        k2 = evaluate(k, 1, t + half, s + half * k1)[0]
        k3 = evaluate(k, 1, t + half, s + half * k2)[0]
        k4 = evaluate(k, 2, t + end_nudge, s + h * k3)[0]
        s_next = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not is_ude:
            # RK4's dense output at the midpoint (order 3), then the controls the
            # step actually saw at its start, middle and end (left limit).
            s_mid = s + (h / 24.0) * (5.0 * k1 + 4.0 * k2 + 4.0 * k3 - k4)
            row = hist[k]
            row[0, :n], row[0, n:] = s[:n], U[k]
            row[1, :n], row[1, n:] = s_mid[:n], evaluate(k, 1, t + half, s_mid)[1]
            row[2, :n], row[2, n:] = s_next[:n], evaluate(k, 2, t + end_nudge, s_next)[1]
        s = s_next
        S[k + 1] = s
        if not np.all(np.isfinite(s)):  # an unstable loop: a status, not an exception
            diverged = True
            S[k + 2 :] = np.nan
            U[k + 1 :] = XD[k + 1 :] = np.nan
            break
    else:
        _, U[count], XD[count] = evaluate(count, 0, count * h, s)

    W = S @ Ws.T
    if not is_ude:
        past = np.empty((count + 1, n + r))
        past[: min(N, count + 1)] = pre_start
        past[N:] = hist[: max(0, count + 1 - N), 0]
        W += past @ Wd.T
    x, xm = S[:, :n], S[:, n : 2 * n]
    residual = x @ A.T + U @ B.T - XD  # = -(F x + d)
    ud = residual @ Bp.T
    unmatched = float(np.nanmax(np.abs(residual @ P.T), initial=0.0))
    return SimulationResult(
        t=_frozen(np.arange(count + 1) * h),
        x=_frozen(x),
        xm=_frozen(xm),
        u=_frozen(U),
        ud_hat=_frozen(W),
        ud=_frozen(ud),
        controller=controller.name,
        description=controller.describe(),
        dt=h,
        unmatched=unmatched,
        diverged=diverged,
    )
