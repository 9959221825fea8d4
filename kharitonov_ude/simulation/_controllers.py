"""Time-domain UDE and TDC controllers, their filter, and the checks of the paper's structural constraint.

See :mod:`kharitonov_ude.simulation._simulate` for the control laws and the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .._errors import SpecError
from ..exact._poly import trim
from ..families._model import TransferFunction, UDEDesign
from ..stability._routh import is_hurwitz
from .._validate import real_number, real_vector
from ..families._kinds import ude_design


class StructuralConstraintError(SpecError):
    """The structural constraint (7) of the paper fails for the given A, B, Am, Bm, K.

    Attributes
    ----------
    rows : tuple of int
        The violated rows, 0-based (row ``i`` is the equation of ``x_(i+1)``).

    Examples
    --------
    A double integrator may only get a reference model that differs from it
    in the row the input drives:

    >>> import kharitonov_ude as ku
    >>> A, B = [[0, 1], [0, 0]], [[0], [1]]
    >>> try:
    ...     ku.UDEController(A, B, Am=[[-1, 1], [-1, -2]], Bm=[[0], [1]], filter=0.01)
    ... except ku.StructuralConstraintError as exc:
    ...     print(exc.field, exc.rows, isinstance(exc, ku.SpecError))
    Am (0,) True
    """

    def __init__(self, field: str, problem: str, rows: tuple[int, ...]) -> None:
        self.rows = rows
        super().__init__(field, problem)


# ----------------------------------------------------------------------------
# input checking
# ----------------------------------------------------------------------------


def _matrix(name: str, value, shape: tuple[int | None, int | None]) -> np.ndarray:
    try:
        m = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SpecError(name, f"expected a matrix of numbers, got {type(value).__name__}") from None
    if m.ndim == 1 and shape[1] == 1:  # a column given as a flat list
        m = m.reshape(-1, 1)
    if m.ndim != 2:
        raise SpecError(name, f"expected a 2-D matrix, got an array of shape {m.shape}")
    for axis, want in enumerate(shape):
        if want is not None and m.shape[axis] != want:
            raise SpecError(name, f"expected shape {_shape_text(shape)}, got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise SpecError(name, "expected finite numbers, got inf or nan")
    m.setflags(write=False)
    return m


def _shape_text(shape) -> str:
    return "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"


def _square(name: str, value) -> np.ndarray:
    m = _matrix(name, value, (None, None))
    if m.shape[1] != m.shape[0]:
        raise SpecError(name, f"expected a square matrix, got shape {m.shape}")
    return m


def _columns(name: str, value, n: int) -> np.ndarray:
    """An (n, r) matrix; a flat list of n numbers is one column."""
    return _matrix(name, value, (n, 1) if np.ndim(value) == 1 else (n, None))


def _law_matrices(A, B, Am, Bm, K):
    A = _square("A", A)
    n = A.shape[0]
    B = _matrix("B", B, (n, None))
    r = B.shape[1]
    if r > n or np.linalg.matrix_rank(B) < r:
        raise SpecError("B", f"expected full column rank (rank {r}), got rank {np.linalg.matrix_rank(B)} of shape {B.shape}")
    Am = _matrix("Am", Am, (n, n))
    Bm = _matrix("Bm", Bm, (n, None))
    K = np.zeros((n, n)) if K is None else _matrix("K", K, (n, n))
    K.setflags(write=False)
    check_structural_constraint(A, B, Am, Bm, K)
    Bp = np.linalg.pinv(B)  # (B^T B)^-1 B^T for full column rank
    Bp.setflags(write=False)
    return A, B, Am, Bm, K, Bp


def check_structural_constraint(A, B, Am, Bm, K=None, tol: float = 1e-9) -> None:
    """Check the structural constraint (7): ``(I - B B^+)[Am x + Bm c - A x - K e] = 0``.

    The constraint must hold for every ``x``, ``xm`` and ``c``, so each of
    ``(I - B B^+)(Am - A)``, ``(I - B B^+) Bm`` and ``(I - B B^+) K`` must vanish.
    (The unknown ``F`` and ``d`` must also lie in the range of ``B``, the matching
    condition; they cannot be checked here.  :func:`simulate` reports how far
    the plant is from it in ``SimulationResult.unmatched``.)

    Parameters
    ----------
    A, B, Am, Bm, K : array_like
        Known state matrix (n, n), input matrix (n, r) of full column rank,
        reference model (n, n) and (n, p), error-feedback gain (n, n) (default 0).
    tol : float
        Entries below ``tol`` times the largest entry involved count as zero.

    Raises
    ------
    StructuralConstraintError
        Naming the violated rows (1-based in the message, as ``x_1 .. x_n`` in
        the paper; 0-based in ``.rows``).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> A, B = [[0, 1], [0, 0]], [[0], [1]]
    >>> ku.check_structural_constraint(A, B, [[0, 1], [-1, -2]], [[0], [1]])   # canonical form: holds
    >>> ku.check_structural_constraint(A, B, [[-1, 1], [-1, -2]], [[0], [1]])
    Traceback (most recent call last):
    ...
    kharitonov_ude.simulation._controllers.StructuralConstraintError: Am: structural constraint (7) violated in row(s) 1 (x_1): ...
    """
    A = _square("A", A)
    n = A.shape[0]
    B, Am, Bm = _columns("B", B, n), _matrix("Am", Am, (n, n)), _columns("Bm", Bm, n)
    K = np.zeros_like(A) if K is None else _matrix("K", K, (n, n))
    P = np.eye(A.shape[0]) - B @ np.linalg.pinv(B)
    parts = {"Am - A": Am - A, "Bm": Bm, "K": K}
    scale = max(1.0, *(float(np.max(np.abs(m), initial=0.0)) for m in parts.values()))
    bad_rows: set[int] = set()
    details, fields = [], []
    for label, m in parts.items():
        residual = P @ m
        rows = [i for i in range(residual.shape[0]) if np.max(np.abs(residual[i]), initial=0.0) > tol * scale]
        if rows:
            bad_rows.update(rows)
            fields.append(label.split()[0])
            shown = "; ".join(f"row {i + 1} = {np.round(residual[i], 12).tolist()}" for i in rows)
            details.append(f"(I - B B^+)({label}) is non-zero in {shown}")
    if bad_rows:
        rows = tuple(sorted(bad_rows))
        names = ", ".join(f"{i + 1} (x_{i + 1})" for i in rows)
        raise StructuralConstraintError(
            ", ".join(dict.fromkeys(fields)),
            f"structural constraint (7) violated in row(s) {names}: " + "; ".join(details)
            + "; rows outside the range of B must have Am equal to A and Bm, K zero "
            "(e.g. the canonical form (13)-(14))",
            rows,
        )


# ----------------------------------------------------------------------------
# filter and controllers
# ----------------------------------------------------------------------------


@dataclass(frozen=True)
class LowPassFilter:
    """A strictly proper, stable low-pass filter ``Gf = num / den`` with ``Gf(0) = 1``.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients lowest power first; ``deg num < deg den``, ``den`` Hurwitz,
        ``num[0] == den[0]`` (unity steady-state gain).  ``den`` is made monic.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.LowPassFilter.first_order(0.01)     # the paper's 1 / (0.01 s + 1)
    LowPassFilter(num=(100.0,), den=(100.0, 1.0))
    >>> f = ku.LowPassFilter((1.0,), (1.0, 0.02, 0.0001))   # 1 / (0.01 s + 1)^2
    >>> f.order, round(f.time_scale, 12)
    (2, 0.01)
    >>> ku.LowPassFilter((1.0, 1.0), (1.0, 1.0))
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: filter.num: the filter must be strictly proper (deg num < deg den), got num (1.0, 1.0), den (1.0, 1.0)
    """

    num: tuple[float, ...]
    den: tuple[float, ...]

    def __post_init__(self) -> None:
        num = trim(list(real_vector("filter.num", self.num)))
        den = trim(list(real_vector("filter.den", self.den)))
        if len(den) < 2:
            raise SpecError("filter.den", f"expected degree >= 1, got {self.den!r}")
        if len(num) >= len(den):
            raise SpecError("filter.num", f"the filter must be strictly proper (deg num < deg den), got num {self.num!r}, den {self.den!r}")
        if not is_hurwitz(den):
            raise SpecError("filter.den", f"the filter must be stable (den Hurwitz), got {self.den!r}")
        if not num or abs(num[0] - den[0]) > 1e-12 * abs(den[0]):
            raise SpecError("filter.num", f"the filter needs unity steady-state gain num[0] == den[0], got {num[0] if num else 0!r} and {den[0]!r}")
        lead = den[-1]
        object.__setattr__(self, "num", tuple(c / lead for c in num))
        object.__setattr__(self, "den", tuple(c / lead for c in den))

    @classmethod
    def first_order(cls, T: float) -> "LowPassFilter":
        """The paper's filter (12), ``Gf = 1 / (T s + 1)``."""
        T = real_number("T", T)
        if T <= 0:
            raise SpecError("T", f"the filter time constant must be > 0, got {T!r}")
        return cls((1.0,), (1.0, T))

    @property
    def order(self) -> int:
        return len(self.den) - 1

    @property
    def time_scale(self) -> float:
        """Fastest time constant ``1 / max |pole|`` (sets the default step)."""
        poles = np.roots(self.den[::-1])
        return float(1.0 / np.max(np.abs(poles)))

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Controllable canonical form ``(Af, bf, cf)``: ``zeta' = Af zeta + bf v``, ``y = cf zeta``."""
        m = self.order
        Af = np.zeros((m, m))
        Af[:-1, 1:] = np.eye(m - 1)
        Af[-1, :] = -np.asarray(self.den[:-1])
        bf = np.zeros(m)
        bf[-1] = 1.0
        cf = np.zeros(m)
        cf[: len(self.num)] = self.num
        return Af, bf, cf

    def transfer_function(self) -> TransferFunction:
        return TransferFunction(self.num, self.den)


def _as_filter(filter) -> LowPassFilter:
    if isinstance(filter, LowPassFilter):
        return filter
    return LowPassFilter.first_order(filter)


def canonical_matrices(design: UDEDesign) -> dict[str, np.ndarray]:
    """The canonical-form matrices (13)-(14) of a SISO design.

    Returns ``A`` (companion, last row ``-a``), ``B = (0, .., 0, b0)^T`` (``b0`` the
    controller's gain, ``b`` when it is known),
    ``Am`` (last row ``-am``), ``Bm = (0, .., 0, bm)^T`` and ``K`` (last row
    ``-k``), so that the general law (11) becomes (15).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> m = ku.canonical_matrices(ku.example("servo"))   # a = (0, 0), b = 2500, Pm = s^2 + 10 s + 25
    >>> m["A"].tolist(), m["B"].tolist()
    ([[0.0, 1.0], [-0.0, -0.0]], [[0.0], [2500.0]])
    >>> m["Am"].tolist(), m["Bm"].tolist()
    ([[0.0, 1.0], [-25.0, -10.0]], [[0.0], [25.0]])
    """
    design = ude_design("design", design)
    n = design.n
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    Am = A.copy()
    K = np.zeros((n, n))
    A[-1, :] = -np.asarray(design.plant.a)
    Am[-1, :] = -np.asarray(design.reference.am)
    K[-1, :] = -np.asarray(design.k)
    B = np.zeros((n, 1))
    B[-1, 0] = design.b_nominal  # the controller's model of the input gain (b itself when it is known)
    Bm = np.zeros((n, 1))
    Bm[-1, 0] = design.reference.bm
    return {"A": A, "B": B, "Am": Am, "Bm": Bm, "K": K}


def linear_plant(A, B) -> Callable:
    """The callable ``f(t, x, u) = A x + B u`` (e.g. ``A + F`` for a member of an interval plant).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plant = ku.linear_plant([[0, 1], [-2, -3]], [[0], [1]])
    >>> plant(0.0, [1.0, 0.0], [0.5]).tolist()
    [0.0, -1.5]
    """
    A = _square("A", A)
    B = _columns("B", B, A.shape[0])
    return lambda t, x, u: A @ x + B @ u


@dataclass(frozen=True, eq=False)
class UDEController:
    """The UDE control law (11), realised with filtered signals as states.

    ``u = B^+ [(Am - A) x + Bm c - K e] + ud_hat``, ``ud_hat = Gf(s) B^+ [A x + B u - xdot]``
    computed without ``xdot`` (see the module docstring).

    Parameters
    ----------
    A, B, Am, Bm, K : array_like
        Known state matrix (n, n), input matrix (n, r) of full column rank, reference
        model (n, n), (n, p) and error-feedback gain (n, n) (default zero).  The
        structural constraint (7) is checked (:class:`StructuralConstraintError`).
    filter : LowPassFilter or float
        The filter ``Gf`` (one copy per input channel) or the time constant ``T``
        of ``1 / (T s + 1)``.

    Examples
    --------
    The first-order example ``x' = f x + u`` (``Pm = s + 1``, ``T = 10 ms``) on
    its unstable member ``x' = x + u``: the output follows the reference model
    ``xm(t) = 1 - exp(-t)`` to within 0.4 %.

    >>> import kharitonov_ude as ku
    >>> design = ku.example("first-order")
    >>> ude = ku.UDEController.canonical(design)   # or UDEController(A, B, Am, Bm, K, filter=0.01)
    >>> ude.describe()
    'UDE, Gf = 1/(0.01 s + 1)'
    >>> m = ku.canonical_matrices(design)
    >>> r = ku.simulate(ku.linear_plant(m["A"] + [[1.0]], m["B"]), ude, command=1.0, t_final=1.0)
    >>> round(float(r.xm[-1, 0]), 6), round(r.metrics()["e_max"], 4)   # 1 - exp(-1)
    (0.632121, 0.0037)
    """

    A: np.ndarray
    B: np.ndarray
    Am: np.ndarray
    Bm: np.ndarray
    K: np.ndarray | None = None
    filter: LowPassFilter | float = 0.01
    Bp: np.ndarray = field(init=False, repr=False)

    name = "UDE"

    def __post_init__(self) -> None:
        A, B, Am, Bm, K, Bp = _law_matrices(self.A, self.B, self.Am, self.Bm, self.K)
        for key, value in dict(A=A, B=B, Am=Am, Bm=Bm, K=K, Bp=Bp, filter=_as_filter(self.filter)).items():
            object.__setattr__(self, key, value)

    @classmethod
    def canonical(cls, design: UDEDesign, T: float | None = None, filter: LowPassFilter | None = None) -> "UDEController":
        """The SISO law (15) for a :class:`UDEDesign` (its ``a``, ``b``, ``am``, ``bm``, ``k``, ``T``)."""
        design = ude_design("design", design)
        if filter is None:
            T = design.require_T(T)
            if design.default_filter:
                filter = LowPassFilter.first_order(T)
            else:  # the design's own filter Nf(T s) / Df(T s)
                num, den = (tuple(float(c) for c in p) for p in design.filter_polynomials(T))
                filter = LowPassFilter(num, den)
        return cls(filter=filter, **canonical_matrices(design))

    @property
    def time_scale(self) -> float:
        return self.filter.time_scale

    @property
    def delay(self) -> None:
        return None

    def describe(self) -> str:
        return f"UDE, Gf = {_tf_text(self.filter)}"


@dataclass(frozen=True, eq=False)
class TDCController:
    """Time delay control as in section 4.2 of the paper (Youcef-Toumi & Ito).

    ``u(t) = u(t - L) + B^+ [(Am - A) x + Bm c - K e + A x(t - L) - (x(t) - x(t - L)) / L]``;
    before ``t = 0`` the history is ``x = x0``, ``u = 0``.

    Parameters
    ----------
    A, B, Am, Bm, K : array_like
        As for :class:`UDEController`.
    L : float
        The delay, > 0.

    Examples
    --------
    The same loop as for :class:`UDEController`, under TDC with ``L = 10 ms``:
    it tracks as well, with a control signal that oscillates.

    >>> import kharitonov_ude as ku
    >>> design = ku.example("first-order")
    >>> tdc = ku.TDCController.canonical(design, L=0.01)
    >>> tdc.describe()
    'TDC, L = 0.01 s'
    >>> m = ku.canonical_matrices(design)
    >>> r = ku.simulate(ku.linear_plant(m["A"] + [[1.0]], m["B"]), tdc, command=1.0, t_final=1.0)
    >>> metrics = r.metrics()
    >>> round(metrics["e_max"], 4), metrics["u_tv"] > 100   # the UDE's u_tv is 1.09
    (0.0052, True)
    """

    A: np.ndarray
    B: np.ndarray
    Am: np.ndarray
    Bm: np.ndarray
    K: np.ndarray | None = None
    L: float = 0.005
    Bp: np.ndarray = field(init=False, repr=False)

    name = "TDC"

    def __post_init__(self) -> None:
        A, B, Am, Bm, K, Bp = _law_matrices(self.A, self.B, self.Am, self.Bm, self.K)
        L = real_number("L", self.L)
        if L <= 0:
            raise SpecError("L", f"the delay must be > 0, got {L!r}")
        for key, value in dict(A=A, B=B, Am=Am, Bm=Bm, K=K, Bp=Bp, L=L).items():
            object.__setattr__(self, key, value)

    @classmethod
    def canonical(cls, design: UDEDesign, L: float) -> "TDCController":
        """TDC for the canonical form of a SISO design (its ``a``, ``b``, ``am``, ``bm``, ``k``)."""
        return cls(L=L, **canonical_matrices(design))

    @property
    def time_scale(self) -> float:
        return self.L

    @property
    def delay(self) -> float:
        return self.L

    def describe(self) -> str:
        return f"TDC, L = {self.L:g} s"


def _tf_text(f: LowPassFilter) -> str:
    if f.order == 1 and len(f.num) == 1:
        return f"1/({f.den[1] / f.den[0]:g} s + 1)"
    return f"num {list(f.num)} / den {list(f.den)} (lowest power first)"
