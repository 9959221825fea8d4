"""Export a design for implementation: python-control objects and the discretised filter.

After :func:`~kharitonov_ude.synthesize` (or any design with ``k`` and ``T``)
an engineer needs the controller in a form a control toolbox or a
microcontroller takes:

* :func:`controller_systems`: the controller as python-control objects: the
  transfer functions of eq. (16), the filter, the reference model and the
  whole law as one proper state-space system from ``(c, x)`` to ``u``.
  python-control is imported only here (``pip install kharitonov_ude[control]``).
* :func:`discretize_filter`: the filter ``Gf = 1/(T s + 1)`` for a sample
  time ``Ts``, by the exact closed forms of the first-order filter (no
  python-control needed):

  - zero-order hold: ``Gf(z) = (1 - a) / (z - a)``, ``a = exp(-Ts/T)``;
  - Tustin (bilinear, ``s = (2/Ts)(z - 1)/(z + 1)``):
    ``Gf(z) = g (z + 1) / (z - p)``, ``g = Ts/(2T + Ts)``, ``p = (2T - Ts)/(2T + Ts)``.

  ``1 - a`` is computed as ``-expm1(-Ts/T)``, so a short sample time keeps
  full relative accuracy.  Coefficients are lowest power first in ``z``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .._errors import SpecError
from .._validate import real_number
from ..families._kinds import ude_design

__all__ = ["DiscreteFilter", "discretize_filter", "ControllerSystems", "controller_systems"]

#: Discretisation methods (python-control's names; "bilinear" is Tustin's other name).
METHODS = ("zoh", "tustin")


def _control():
    try:
        import control  # optional extra
    except ImportError:
        raise ImportError(
            "python-control is needed for this (pip install 'kharitonov_ude[control]' or pip install control)"
        ) from None
    return control


def _tf(control, num, den, dt=None):
    """A python-control transfer function from our lowest-power-first coefficients."""
    args = (list(num[::-1]), list(den[::-1]))
    return control.tf(*args) if dt is None else control.tf(*args, dt)


# ----------------------------------------------------------------------------
# the filter in discrete time
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class DiscreteFilter:
    """The UDE filter ``Gf = 1/(T s + 1)`` discretised for the sample time ``Ts``.

    Attributes
    ----------
    num, den : tuple of float
        ``Gf(z) = num(z) / den(z)``, coefficients lowest power first in ``z``;
        ``den`` is monic (``den[-1] == 1``).
    Ts : float
        Sample time.
    T : float
        Filter time constant.
    method : str
        ``"zoh"`` or ``"tustin"``.

    Examples
    --------
    >>> f = discretize_filter(0.01, 0.001, "zoh")
    >>> f.method, f.Ts, [round(c, 6) for c in f.num]
    ('zoh', 0.001, [0.095163])
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    Ts: float
    T: float
    method: str

    def __call__(self, z):
        """``Gf(z)`` at a (complex) point or array of points."""
        pv = np.polynomial.polynomial.polyval
        return pv(z, self.num) / pv(z, self.den)

    def difference_equation(self) -> str:
        """The filter as a recurrence on the samples ``v[k]`` (input) and ``y[k]`` (output).

        Examples
        --------
        >>> print(discretize_filter(0.01, 0.001, "zoh").difference_equation())
        y[k] = 0.904837418036 y[k-1] + 0.095162581964 v[k-1]
        """
        pole = -self.den[0]
        if self.method == "zoh":
            return f"y[k] = {pole:.12g} y[k-1] + {self.num[0]:.12g} v[k-1]"
        return f"y[k] = {pole:.12g} y[k-1] + {self.num[0]:.12g} (v[k] + v[k-1])"

    def to_control(self):
        """The same as a discrete-time ``control.TransferFunction`` (``dt = Ts``; needs python-control).

        Examples
        --------
        >>> G = discretize_filter(0.01, 0.001, "tustin").to_control()
        >>> G.dt, round(float(G.dcgain()), 12)
        (0.001, 1.0)
        """
        return _tf(_control(), self.num, self.den, self.Ts)

    def to_dict(self) -> dict:
        return {"num": list(self.num), "den": list(self.den), "Ts": self.Ts, "T": self.T, "method": self.method}


def _filter_T(T) -> float:
    from ..families._kinds import is_kind

    if is_kind(T, "ude"):
        if T.T is None:
            raise SpecError("controller.T", "the design has no filter time constant T to discretise")
        if not T.default_filter:
            raise SpecError("controller.filter_den", "discretize_filter covers the first-order filter 1/(T s + 1); "
                            "for another filter use control.c2d on its transfer function")
        return T.T
    T = real_number("T", T)
    if not T > 0:
        raise SpecError("T", f"the filter time constant must be > 0, got {T!r}")
    return T


def discretize_filter(T, Ts, method: str = "tustin") -> DiscreteFilter:
    """The filter ``Gf = 1/(T s + 1)`` in discrete time, by exact closed forms.

    Parameters
    ----------
    T : float or UDEDesign
        The filter time constant ``T > 0``, or a design (its ``T``).
    Ts : float
        Sample time ``> 0``.  Both methods give a stable filter with
        ``Gf(1) = 1`` (unity gain at DC) for every ``Ts``; the discrete loop
        behaves like the continuous one only for ``Ts`` well below ``T``.
    method : {"tustin", "zoh"}
        Tustin (bilinear; ``"bilinear"`` is accepted) or zero-order hold.

    Returns
    -------
    DiscreteFilter

    Notes
    -----
    Zero-order hold: ``Gf(z) = (1 - a)/(z - a)``, ``a = exp(-Ts/T)``, exact for a
    piecewise-constant input.  Tustin: ``Gf(z) = g (z + 1)/(z - p)`` with
    ``g = Ts/(2T + Ts)``, ``p = (2T - Ts)/(2T + Ts)``.  These are the results
    ``control.c2d`` gives (the tests compare them).

    Examples
    --------
    The paper's servo filter, ``T = 5 ms``, sampled at 1 kHz:

    >>> from kharitonov_ude import example
    >>> f = discretize_filter(example("servo"), 1e-3, "zoh")
    >>> [round(c, 12) for c in f.num], [round(c, 12) for c in f.den]
    ([0.181269246922], [-0.818730753078, 1.0])
    >>> g = discretize_filter(0.005, 1e-3, "tustin")
    >>> [round(c, 12) for c in g.num], [round(c, 12) for c in g.den]
    ([0.090909090909, 0.090909090909], [-0.818181818182, 1.0])
    """
    T = _filter_T(T)
    Ts = real_number("Ts", Ts)
    if not Ts > 0:
        raise SpecError("Ts", f"the sample time must be > 0, got {Ts!r}")
    if not isinstance(method, str):
        raise SpecError("method", f"expected one of {', '.join(METHODS)}, got {type(method).__name__}")
    name = "tustin" if method.lower() == "bilinear" else method.lower()
    if name not in METHODS:
        raise SpecError("method", f"unknown method {method!r}; expected one of {', '.join(METHODS)} (or 'bilinear')")
    x = Ts / T
    if name == "zoh":
        gain = -math.expm1(-x)  # 1 - exp(-Ts/T) without cancellation
        pole = math.exp(-x)
        return DiscreteFilter((gain,), (-pole, 1.0), Ts, T, name)
    gain = x / (2.0 + x)  # Ts / (2T + Ts)
    pole = (2.0 - x) / (2.0 + x)
    return DiscreteFilter((gain, gain), (-pole, 1.0), Ts, T, name)


# ----------------------------------------------------------------------------
# the controller as python-control objects
# ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ControllerSystems:
    """A UDE design's controller as python-control objects.

    Attributes
    ----------
    C_c, C_y : control.TransferFunction
        Eq. (16), ``U = C_c(s) C + C_y(s) Y``: ``C_c = bm (Pm + Pk)(T s + 1)/(b T s Pm)``,
        ``C_y = [T s Pa - (Pm + Pk)(T s + 1)]/(b T s)``.  ``C_y`` is improper (the
        law feeds back the state ``x = (y, y', ...)``); implement :attr:`law`.
    filter : control.TransferFunction
        ``Gf = 1/(T s + 1)``.
    reference : control.TransferFunction
        ``Gm = bm / Pm``.
    law : control.StateSpace
        The law as one proper system, inputs ``c, x[0], ..., x[n-1]``, output
        ``u``, states ``xm[0..n-1]`` (the reference model) and ``eta`` (the
        filter, shifted so that no derivative of ``x`` is needed): the realisation
        :func:`simulate` integrates, with ``u`` substituted into the filter's rate.
        ``control.c2d(law, Ts, "tustin")`` gives a sampled controller.
    initial_state : callable
        ``initial_state(x0)``: the law's state at ``t = 0`` for the plant state
        ``x0`` (``xm(0) = x0``, the estimate starts at 0, as in :func:`simulate`).
    T : float

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> systems = ku.controller_systems(ku.example("first-order"))
    >>> systems.law.ninputs, systems.law.noutputs
    (2, 1)
    """

    C_c: object
    C_y: object
    filter: object
    reference: object
    law: object
    initial_state: Callable = field(repr=False)
    T: float = 0.0


def controller_systems(design, T: float | None = None) -> ControllerSystems:
    """The controller of a design as python-control objects (needs python-control).

    Parameters
    ----------
    design : UDEDesign
        With its gains ``k``.
    T : float, optional
        Filter time constant; default ``design.T``.

    Returns
    -------
    ControllerSystems

    Raises
    ------
    ImportError
        python-control is not installed.

    Examples
    --------
    >>> from kharitonov_ude import example
    >>> sys = controller_systems(example("servo"))
    >>> sys.law.ninputs, sys.law.noutputs, sys.law.nstates
    (3, 1, 3)
    >>> sys.law.input_labels
    ['c', 'x[0]', 'x[1]']
    """
    from ..simulation._simulate import UDEController, law_state_space

    design = ude_design("design", design)
    if not design.default_filter:
        raise SpecError("controller.filter_den", "controller_systems builds the law for the filter 1/(T s + 1); "
                        "design.controller() gives the transfer functions of eq. (16) for any filter")
    T = design.require_T(T)
    control = _control()
    n = design.n
    cc, cy = design.controller(T)
    m = law_state_space(UDEController.canonical(design, T))
    law = control.ss(
        m["A"], m["B"], m["C"], m["D"],
        inputs=["c"] + [f"x[{i}]" for i in range(n)], outputs=["u"],
        states=[f"xm[{i}]" for i in range(n)] + ["eta"],
    )
    out = ControllerSystems(
        C_c=_tf(control, cc.num, cc.den),
        C_y=_tf(control, cy.num, cy.den),
        filter=_tf(control, (1.0,), (1.0, T)),
        reference=_tf(control, (design.reference.bm,), design.reference.pm),
        law=law,
        initial_state=m["w0"],
        T=T,
    )
    return out
