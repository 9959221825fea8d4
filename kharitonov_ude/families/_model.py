"""The UDE-controlled LTI-SISO loop of section 3 of the paper.

Conventions (``../shared/DESIGN.md``): coefficients lowest power first; the
plant is ``P(s) = s^n + sum (a_i + f_i) s^(i-1)`` with known ``a`` and
uncertain ``f_i`` in ``[f_lower_i, f_upper_i]``; the reference model is
``Gm = bm / Pm``, ``Pm = s^n + sum am_i s^(i-1)``; ``Pk = sum k_i s^(i-1)``;
the filter is ``Gf = 1 / (T s + 1)``.  Then (eq. (19))

    Pc(s) = (Pm + Pk) + T s (Pm + Pk + P - Pa).
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, replace

import numpy as np

from .._errors import KharitonovWarning, SpecError
from ._interval import IntervalPolynomial
from ..stability._routh import is_hurwitz
from .._validate import MAX_ORDER, describe, finite_coefficients, real_matrix, real_number, real_vector

__all__ = ["IntervalPlant", "ReferenceModel", "UDEDesign", "TransferFunction", "VERTEX_NAMES"]

#: How long a plant-parameter vector ``f`` is, for error messages.
_F_HINT = "one value per uncertain coefficient, n = len(plant.a)"

#: The paper's vertex names and the Kharitonov polynomial each one is.
VERTEX_NAMES = {"P11": "K1", "P12": "K3", "P21": "K4", "P22": "K2"}


def _pmul(a, b) -> tuple[float, ...]:
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported as a SpecError
        return tuple(np.polynomial.polynomial.polymul(a, b).tolist())


def _padd(a, b) -> tuple[float, ...]:
    with np.errstate(over="ignore", invalid="ignore"):
        return tuple(np.polynomial.polynomial.polyadd(a, b).tolist())


def _filter_constant(T) -> float:
    T = real_number("controller.T", T)
    if T <= 0:
        raise SpecError("controller.T", f"the filter time constant must be > 0, got {T!r}")
    return T


@dataclass(frozen=True)
class TransferFunction:
    """A rational transfer function ``num(s) / den(s)``, coefficients lowest power first."""

    num: tuple[float, ...]
    den: tuple[float, ...]

    def __call__(self, s):
        pv = np.polynomial.polynomial.polyval
        return pv(s, self.num) / pv(s, self.den)

    def to_control(self):
        """The same as a ``control.TransferFunction`` (needs python-control)."""
        import control  # optional extra

        return control.TransferFunction(list(self.num[::-1]), list(self.den[::-1]))

    def to_dict(self) -> dict:
        return {"num": list(self.num), "den": list(self.den)}


@dataclass(frozen=True)
class IntervalPlant:
    """Plant ``b / P(s)`` in canonical form with interval uncertainty.

    Parameters
    ----------
    a : sequence of float
        Known part ``a_1..a_n`` of ``Pa(s) = s^n + a_n s^(n-1) + ... + a_1``
        (``a[0]`` is the constant term).
    f_lower, f_upper : sequence of float
        Bounds of the uncertain ``f_i``; ``P - Pa = sum f_i s^(i-1)``.
    b : float
        Input gain, non-zero.
    """

    a: tuple[float, ...]
    f_lower: tuple[float, ...]
    f_upper: tuple[float, ...]
    b: float = 1.0

    def __post_init__(self) -> None:
        a = real_vector("plant.a", self.a)
        n = len(a)
        if n < 1:
            raise SpecError("plant.a", "expected at least one coefficient (plant order n >= 1), got 0")
        if n > MAX_ORDER:
            raise SpecError("plant.a", f"plant order {n} is above the limit {MAX_ORDER}")
        hint = "the plant order n = len(plant.a)"
        lower = real_vector("plant.f_lower", self.f_lower, n, hint)
        upper = real_vector("plant.f_upper", self.f_upper, n, hint)
        for i, (lo, hi) in enumerate(zip(lower, upper)):
            if lo > hi:
                raise SpecError(f"plant.f_lower[{i}]", f"lower bound {lo!r} exceeds plant.f_upper[{i}] = {hi!r}")
        b = real_number("plant.b", self.b)
        if b == 0:
            raise SpecError("plant.b", f"the input gain b must be non-zero, got {b!r}")
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "f_lower", lower)
        object.__setattr__(self, "f_upper", upper)
        object.__setattr__(self, "b", b)

    @property
    def n(self) -> int:
        return len(self.a)

    def corners(self):
        """Iterate over the ``2^n`` corners ``f`` of the box."""
        for choice in itertools.product((0, 1), repeat=self.n):
            yield tuple(hi if pick else lo for pick, lo, hi in zip(choice, self.f_lower, self.f_upper))

    def characteristic(self, f) -> tuple[float, ...]:
        """``P(s)`` for a given ``f`` (lowest power first, monic)."""
        return tuple(ai + fi for ai, fi in zip(self.a, f)) + (1.0,)


@dataclass(frozen=True)
class ReferenceModel:
    """Reference model ``Gm = bm / Pm``, ``Pm = s^n + am[n-1] s^(n-1) + ... + am[0]``."""

    am: tuple[float, ...]
    bm: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "am", real_vector("reference.am", self.am))
        object.__setattr__(self, "bm", real_number("reference.bm", self.bm))

    @property
    def pm(self) -> tuple[float, ...]:
        return tuple(self.am) + (1.0,)


@dataclass(frozen=True)
class UDEDesign:
    """An interval plant under UDE control: reference model, gains, filter.

    Parameters
    ----------
    plant : IntervalPlant
    reference : ReferenceModel
        Of the same order n as the plant.
    k : sequence of float, optional
        Error-feedback gains ``k_1..k_n``; ``Pk = k[n-1] s^(n-1) + ... + k[0]``.
        Default zeros.
    T : float or None
        Filter time constant ``T > 0`` of ``Gf = 1/(T s + 1)``; None for a
        design whose T is still to be chosen.
    """

    plant: IntervalPlant
    reference: ReferenceModel
    k: tuple[float, ...] | None = None
    T: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.plant, IntervalPlant):
            raise SpecError("plant", f"expected an IntervalPlant, got {describe(self.plant)}")
        if not isinstance(self.reference, ReferenceModel):
            raise SpecError("reference", f"expected a ReferenceModel, got {describe(self.reference)}")
        n = self.plant.n
        if len(self.reference.am) != n:
            raise SpecError(
                "reference.am",
                f"expected a list of {n} numbers (the plant order n = len(plant.a)), got {len(self.reference.am)}",
            )
        k = (0.0,) * n if self.k is None else real_vector("controller.k", self.k, n, "the plant order n = len(plant.a)")
        object.__setattr__(self, "k", k)
        # Sums of finite floats can still overflow; refuse them here, not as inf in a verdict.
        finite_coefficients("controller.k", "Pm(s) + Pk(s)", self.pm_plus_pk)
        for bound, f in (("f_lower", self.plant.f_lower), ("f_upper", self.plant.f_upper)):
            finite_coefficients(f"plant.{bound}", "Pm(s) + Pk(s) + P(s) - Pa(s)", _padd(self.pm_plus_pk, f))
        if self.T is not None:
            object.__setattr__(self, "T", _filter_constant(self.T))

    # -- polynomials -------------------------------------------------------
    @property
    def n(self) -> int:
        return self.plant.n

    def with_T(self, T: float) -> "UDEDesign":
        return replace(self, T=T)

    def with_k(self, k) -> "UDEDesign":
        return replace(self, k=k)

    def _require_T(self, T):
        if T is not None:
            return _filter_constant(T)
        if self.T is None:
            raise SpecError("controller.T", "a filter time constant is required for this computation")
        return self.T

    @property
    def pm_plus_pk(self) -> tuple[float, ...]:
        """``Pm + Pk`` (monic, degree n)."""
        return tuple(am + k for am, k in zip(self.reference.am, self.k)) + (1.0,)

    def q_family(self) -> IntervalPolynomial:
        """The interval polynomial ``Q = Pm + Pk + P - Pa = s^n + sum (beta_i + f_i) s^(i-1)``."""
        beta = self.pm_plus_pk
        lower = tuple(b + f for b, f in zip(beta, self.plant.f_lower)) + (1.0,)
        upper = tuple(b + f for b, f in zip(beta, self.plant.f_upper)) + (1.0,)
        return IntervalPolynomial(lower, upper)

    def pc(self, f, T: float | None = None) -> tuple[float, ...]:
        """``Pc(s) = (1 + T s)(Pm + Pk) + T s (P - Pa)`` for one ``f`` (degree n + 1)."""
        f = real_vector("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        d = self.pm_plus_pk
        base = _pmul((1.0, T), d)
        pc = _padd(base, (0.0,) + tuple(T * fi for fi in f))
        return finite_coefficients("controller.T", f"Pc(s) with T = {T!r}", pc)

    def pc_batch(self, f: np.ndarray, T: float | None = None) -> np.ndarray:
        """``Pc`` for many ``f`` at once: ``f`` of shape (N, n) -> (N, n + 2)."""
        f = real_matrix("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        base = np.asarray(_pmul((1.0, T), self.pm_plus_pk))
        out = np.broadcast_to(base, (f.shape[0], base.size)).copy()
        out[:, 1 : self.n + 1] += T * f
        return out

    def vertex_f(self) -> dict[str, tuple[float, ...]]:
        """The ``f`` of each vertex ``P11, P12, P21, P22`` (the Kharitonov choice of bounds)."""
        from ._interval import KHARITONOV_PATTERN

        out = {}
        for name, kname in VERTEX_NAMES.items():
            pattern = KHARITONOV_PATTERN[kname]
            out[name] = tuple(
                lo if pattern[i % 4] == "l" else hi
                for i, (lo, hi) in enumerate(zip(self.plant.f_lower, self.plant.f_upper))
            )
        return out

    def vertex_polynomials(self, T: float | None = None) -> dict[str, tuple[float, ...]]:
        """The theorem's four polynomials ``Pm + Pk + T s P_pq`` (lowest power first)."""
        T = self._require_T(T)
        return {name: self.pc(f, T) for name, f in self.vertex_f().items()}

    # -- transfer functions ---------------------------------------------------
    def closed_loop(self, f, T: float | None = None) -> TransferFunction:
        """``Y/C`` of eq. (18) for one ``f``: ``bm (Pm + Pk)(T s + 1) / (Pm Pc)``."""
        f = real_vector("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        num = _pmul((self.reference.bm * 1.0,), _pmul(self.pm_plus_pk, (1.0, T)))
        den = _pmul(self.reference.pm, self.pc(f, T))
        return TransferFunction(num, den)

    def controller(self, T: float | None = None) -> tuple[TransferFunction, TransferFunction]:
        """The controller of eq. (16) as ``U = C_c(s) C + C_y(s) Y``.

        ``C_c = bm (Pm + Pk)(T s + 1) / (b T s Pm)`` and
        ``C_y = [T s Pa - (Pm + Pk)(T s + 1)] / (b T s)``.
        """
        T = self._require_T(T)
        b = self.plant.b
        dk1 = _pmul(self.pm_plus_pk, (1.0, T))
        cc = TransferFunction(_pmul((self.reference.bm,), dk1), _pmul((0.0, b * T), self.reference.pm))
        pa = tuple(self.plant.a) + (1.0,)
        cy_num = _padd(_pmul((0.0, T), pa), tuple(-c for c in dk1))
        cy = TransferFunction(cy_num, (0.0, b * T))
        return cc, cy

    # -- sanity ---------------------------------------------------------------
    def design_warnings(self) -> tuple[str, ...]:
        """Warnings about the design that do not stop an analysis."""
        out = []
        if not is_hurwitz(self.reference.pm):
            out.append(
                "reference.am: Pm(s) is not Hurwitz, so the reference model bm/Pm is unstable "
                "and Y/C of eq. (18) is unstable whatever the verdict on Pc"
            )
        if not is_hurwitz(self.pm_plus_pk):
            out.append(
                "controller.k: Pm(s) + Pk(s) is not Hurwitz, so Pc -> Pm + Pk as T -> 0 is unstable: "
                "no small filter time constant gives a stable loop"
            )
        return tuple(out)

    def warn(self) -> tuple[str, ...]:
        """Issue :class:`KharitonovWarning` for each design warning and return them."""
        messages = self.design_warnings()
        for message in messages:
            warnings.warn(message, KharitonovWarning, stacklevel=3)
        return messages
