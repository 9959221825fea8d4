"""The UDE-controlled LTI-SISO loop of section 3 of the paper, with any filter and an uncertain gain.

Conventions (``../shared/DESIGN.md``): coefficients lowest power first; the
plant is ``P(s) Y = b U + D`` with ``P(s) = s^n + sum (a_i + f_i) s^(i-1)``,
known ``a`` and uncertain ``f_i`` in ``[f_lower_i, f_upper_i]``, and ``b`` a
number or an interval of known sign; the reference model is ``Gm = bm / Pm``,
``Pm = s^n + sum am_i s^(i-1)``; ``Pk = sum k_i s^(i-1)``; the controller uses
the nominal gain ``b0`` and the filter ``Gf = Nf / Df``, strictly proper,
stable, ``Gf(0) = 1``, given as a prototype in ``x = T s``.  With
``r = b0 / b`` the characteristic polynomial is

    Pc = Df (Pm + Pk) - (Df - Nf) Pa + r (Df - Nf) P

(derived from the control law (11)/(15) in tests/test_families.py); for
``Gf = 1/(T s + 1)`` and ``r = 1`` it is the paper's eq. (19),
``Pc = (Pm + Pk) + T s (Pm + Pk + P - Pa)``.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, replace

import numpy as np

from fractions import Fraction

from .._errors import KharitonovWarning, SpecError
from ..exact._poly import (
    bivariate_at,
    bivariate_mul,
    bivariate_pad,
    bivariate_sub,
    poly_add,
    poly_mul,
    to_float,
    trim,
)
from .._validate import MAX_ORDER, describe, finite_coefficients, real_matrix, real_number, real_vector
from ..stability._routh import is_hurwitz
from ._family import (
    KHARITONOV_SEGMENTS,
    PolynomialFamily,
    is_special_multiplier,
    kharitonov_choice,
)
from ._interval import KHARITONOV_PATTERN, IntervalPolynomial
from ._kinds import COMMON, ModelKind, register_kind

__all__ = ["IntervalPlant", "ReferenceModel", "UDEDesign", "TransferFunction", "VERTEX_NAMES"]

#: How long a plant-parameter vector ``f`` is, for error messages.
_F_HINT = "one value per uncertain coefficient, n = len(plant.a)"

#: The paper's vertex names and the Kharitonov polynomial each one is.
VERTEX_NAMES = {"P11": "K1", "P12": "K3", "P21": "K4", "P22": "K2"}


def _float_poly(p) -> tuple[float, ...]:
    """Float coefficients without trailing zeros (one zero kept for the zero polynomial), as numpy's
    ``polymul``/``polyadd`` give them; overflow gives inf (reported as a SpecError by the caller)."""
    return tuple(float(c) for c in trim(p)) or (0.0,)


def _pmul(a, b) -> tuple[float, ...]:
    return _float_poly(poly_mul(a, b))


def _padd(a, b) -> tuple[float, ...]:
    return _float_poly(poly_add(a, b))


def _check_filter(num, den) -> tuple[tuple[float, ...], tuple[float, ...]]:
    num = list(real_vector("controller.filter_num", num))
    den = list(real_vector("controller.filter_den", den))
    num, den = trim(num) or num[:1], trim(den) or den[:1]  # the zero polynomial keeps one zero
    if not num or (len(num) == 1 and num[0] == 0):
        raise SpecError("controller.filter_num", "the filter numerator is zero")
    if len(den) < 2:
        raise SpecError("controller.filter_den", "expected a denominator of degree >= 1 (the filter must be "
                        "strictly proper)")
    if len(den) > MAX_ORDER:
        raise SpecError("controller.filter_den", f"filter order {len(den) - 1} is above the limit {MAX_ORDER}")
    if len(num) >= len(den):
        raise SpecError("controller.filter_num", f"the filter must be strictly proper: numerator degree "
                        f"{len(num) - 1} >= denominator degree {len(den) - 1}")
    if Fraction(num[0]) != Fraction(den[0]) or den[0] == 0:  # exactly: decimals that one float holds differ
        raise SpecError("controller.filter_num", f"the filter must have unity DC gain: filter_num[0] = {num[0]!r} "
                        f"differs from filter_den[0] = {den[0]!r}")
    if not is_hurwitz(den):
        raise SpecError("controller.filter_den", "the filter is unstable: filter_den is not Hurwitz")
    return tuple(num), tuple(den)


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
    b : float or (float, float)
        Input gain: a non-zero number, or an interval ``[b_lo, b_hi]`` of
        known sign (not holding 0).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plant = ku.IntervalPlant(a=[0.0, 0.0], f_lower=[0.0, 0.0], f_upper=[425.0, 25.0], b=2500.0)
    >>> plant.n, plant.characteristic((425.0, 25.0)), len(list(plant.corners()))
    (2, (425.0, 25.0, 1.0), 4)
    """

    a: tuple[float, ...]
    f_lower: tuple[float, ...]
    f_upper: tuple[float, ...]
    b: float | tuple[float, float] = 1.0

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
        if isinstance(self.b, (list, tuple)):
            if len(self.b) != 2:
                raise SpecError("plant.b", f"expected a number or an interval [lo, hi], got {describe(self.b)}")
            lo, hi = (real_number(f"plant.b[{i}]", v) for i, v in enumerate(self.b))
            if lo > hi:
                raise SpecError("plant.b", f"reversed interval: lower bound {lo!r} exceeds upper bound {hi!r}")
            if lo <= 0 <= hi:
                raise SpecError("plant.b", f"the interval [{lo!r}, {hi!r}] holds 0; the sign of the input gain "
                                "must be known")
            b = (lo, hi)
        else:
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

    @property
    def b_interval(self) -> tuple[float, float]:
        """``(b_lo, b_hi)``; equal ends for a known gain."""
        return tuple(self.b) if isinstance(self.b, tuple) else (self.b, self.b)

    @property
    def b_uncertain(self) -> bool:
        lo, hi = self.b_interval
        return lo != hi

    def corners(self):
        """Iterate over the ``2^n`` corners ``f`` of the box."""
        for choice in itertools.product((0, 1), repeat=self.n):
            yield tuple(hi if pick else lo for pick, lo, hi in zip(choice, self.f_lower, self.f_upper))

    def characteristic(self, f) -> tuple[float, ...]:
        """``P(s)`` for a given ``f`` (lowest power first, monic)."""
        return tuple(ai + fi for ai, fi in zip(self.a, f)) + (1.0,)


@dataclass(frozen=True)
class ReferenceModel:
    """Reference model ``Gm = bm / Pm``, ``Pm = s^n + am[n-1] s^(n-1) + ... + am[0]``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.ReferenceModel(am=[25.0, 10.0], bm=25.0).pm   # s^2 + 10 s + 25
    (25.0, 10.0, 1.0)
    """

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
        Filter time constant ``T > 0``; None for a design whose T is still to
        be chosen.
    filter_num, filter_den : sequence of float
        The filter ``Gf(s) = Nf(T s) / Df(T s)`` as a prototype in ``x = T s``,
        lowest power first: strictly proper, stable, unity DC gain
        (``filter_num[0] == filter_den[0]``).  Default ``1 / (1 + x)``, the
        paper's ``1 / (T s + 1)``.
    b_nominal : float, optional
        The gain ``b0`` the controller uses.  Default: the plant's ``b`` when
        it is a number, else the midpoint of its interval.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> plant = ku.IntervalPlant(a=[0.0, 0.0], f_lower=[0.0, 0.0], f_upper=[425.0, 25.0], b=2500.0)
    >>> design = ku.UDEDesign(plant, ku.ReferenceModel(am=[25.0, 10.0], bm=25.0), k=[0.0, 0.0], T=0.005)
    >>> design == ku.example("servo"), design.n
    (True, 2)
    >>> design.pc((425.0, 25.0))              # Pc at one corner of the box, eq. (19)
    (25.0, 12.25, 1.175, 0.005)
    >>> design.vertex_polynomials()["P11"]
    (25.0, 10.125, 1.05, 0.005)
    """

    plant: IntervalPlant
    reference: ReferenceModel
    k: tuple[float, ...] | None = None
    T: float | None = None
    filter_num: tuple[float, ...] = (1.0,)
    filter_den: tuple[float, ...] = (1.0, 1.0)
    b_nominal: float | None = None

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
        num, den = _check_filter(self.filter_num, self.filter_den)
        object.__setattr__(self, "filter_num", num)
        object.__setattr__(self, "filter_den", den)
        lo, hi = self.plant.b_interval
        if self.b_nominal is None:
            b0 = lo if lo == hi else real_number("controller.b_nominal", (Fraction(lo) + Fraction(hi)) / 2)  # exact
        else:
            b0 = real_number("controller.b_nominal", self.b_nominal)
            if b0 == 0 or (b0 > 0) != (lo > 0):
                raise SpecError("controller.b_nominal", f"expected a non-zero gain of the same sign as plant.b, "
                                f"got {b0!r}")
        object.__setattr__(self, "b_nominal", b0)

    # -- polynomials -------------------------------------------------------
    @property
    def n(self) -> int:
        return self.plant.n

    @property
    def default_filter(self) -> bool:
        """Whether the filter is the paper's ``1 / (T s + 1)``."""
        return self.filter_num == (1.0,) and self.filter_den == (1.0, 1.0)

    def with_T(self, T: float) -> "UDEDesign":
        return replace(self, T=T)

    def with_k(self, k) -> "UDEDesign":
        return replace(self, k=k)

    def require_T(self, T=None):
        """The filter time constant to use: ``T`` when given (checked), else the design's own.

        Raises ``SpecError("controller.T", ...)`` when neither is set.  The other modules that take an
        optional ``T`` (simulation, export, pictures) ask the design through this method.

        Examples
        --------
        >>> import kharitonov_ude as ku
        >>> d = ku.example("servo")
        >>> d.require_T(None) == d.T, d.require_T(0.5)
        (True, 0.5)
        """
        if T is not None:
            return _filter_constant(T)
        if self.T is None:
            raise SpecError("controller.T", "a filter time constant is required for this computation")
        return self.T

    _require_T = require_T  # the old private name, kept for callers outside the package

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

    def gain_ratio(self, b=None) -> Fraction:
        """``r = b0 / b`` exactly (``b`` default: the plant's gain, or ``b0`` when it is uncertain)."""
        lo, hi = self.plant.b_interval
        if b is None:
            b = lo if lo == hi else self.b_nominal
        return Fraction(self.b_nominal) / Fraction(real_number("b", b))

    def filter_polynomials(self, T: float | None = None) -> tuple[tuple[Fraction, ...], tuple[Fraction, ...]]:
        """``(Nf(s), Df(s))`` at ``T``, exactly (lowest power first)."""
        T = Fraction(self._require_T(T))
        return (tuple(Fraction(c) * T**i for i, c in enumerate(self.filter_num)),
                tuple(Fraction(c) * T**i for i, c in enumerate(self.filter_den)))

    def pc_parts(self, T: float | None = None):
        """``(A, B, C)`` with ``Pc = A + (r - 1) B + r sum_j f_j C_j`` at ``T``, exactly.

        ``A = Df (Pm + Pk)``, ``B = (Df - Nf) Pa``, ``C_j = (Df - Nf) s^j``.
        """
        parts = self.pc_parts_in_T()
        T = Fraction(self._require_T(T))
        return tuple(bivariate_at(p, T) for p in parts[:2]) + (tuple(bivariate_at(c, T) for c in parts[2]),)

    def pc_parts_in_T(self):
        """``(A, B, C)`` of :meth:`pc_parts` as polynomials in ``s`` and ``T``: ``X[i][k]`` multiplies ``s^i T^k``."""
        Df = [[Fraction(0)] * i + [Fraction(c)] for i, c in enumerate(self.filter_den)]
        Nf = [[Fraction(0)] * i + [Fraction(c)] for i, c in enumerate(self.filter_num)]
        D = bivariate_sub(Df, Nf)
        pmpk = [[Fraction(a) + Fraction(k)] for a, k in zip(self.reference.am, self.k)] + [[Fraction(1)]]
        pa = [[Fraction(a)] for a in self.plant.a] + [[Fraction(1)]]
        A = bivariate_mul(Df, pmpk)
        B = bivariate_mul(D, pa)
        C = tuple(bivariate_mul(D, [[Fraction(0)]] * j + [[Fraction(1)]]) for j in range(self.n))
        m = len(A)
        return bivariate_pad(A, m), bivariate_pad(B, m), tuple(bivariate_pad(c, m) for c in C)

    def has_finite_T_test_set(self) -> bool:
        """True: the canonical box has one finite test set valid for every ``T > 0`` (the UDE loop protocol)."""
        return True

    def element_polynomials_in_T(self) -> list[tuple[str, tuple, tuple | None]]:
        """Each element of the test set as polynomials in ``s`` and ``T``, exactly: ``(name, start, end)``
        with ``start[i][k]`` the coefficient of ``s^i T^k`` (``end`` None for a point).

        The test set's structure (which vertices or segments) does not depend on ``T``; only the
        polynomials do.

        Examples
        --------
        >>> from kharitonov_ude import example
        >>> name, start, end = example("first-order").element_polynomials_in_T()[0]
        >>> name, [[float(c) for c in row] for row in start], end       # 1 + (1 - T) s + T s^2: T < 1
        ('P11', [[1.0, 0.0], [1.0, -1.0], [0.0, 1.0]], None)
        """
        A, B, C = self.pc_parts_in_T()
        fam = self.family(1.0)
        g = fam.gain_index

        def at(member):
            r = self.gain_ratio(member[g] if g is not None else None)
            out = [[a + (r - 1) * b for a, b in zip(ra, rb)] for ra, rb in zip(A, B)]
            for j, c in enumerate(C):
                fj = Fraction(member[j])
                if fj:
                    out = [[x + r * fj * y for x, y in zip(ro, rc)] for ro, rc in zip(out, c)]
            return tuple(tuple(row) for row in out)

        return [(t.name, at(t.start_member), None if t.end_member is None else at(t.end_member)) for t in fam.tests]

    def multiplier_is_special(self) -> bool:
        """Whether ``Df - Nf`` has the generalized Kharitonov theorem's special form (vertices suffice)."""
        n = len(self.filter_den)
        D = [(self.filter_den[i] if i < n else 0.0) - (self.filter_num[i] if i < len(self.filter_num) else 0.0)
             for i in range(n)]
        return is_special_multiplier(D)

    def family(self, T: float | None = None) -> PolynomialFamily:
        """The family model of the loop at ``T``: members ``Pc(f, b)``, and the exact test set.

        For a fixed ``r = b0/b`` this is ``F0 + r (Df - Nf) P`` with ``P`` an
        interval polynomial (generalized Kharitonov theorem, one interval
        polynomial): its four Kharitonov vertices decide when ``Df - Nf`` has the
        special form (``T s`` for the paper's filter), else its four Kharitonov
        segments.  With ``b`` uncertain, ``{(r, r f)}`` is a polytope; each
        vertex (or segment) of the fixed-``r`` family is swept over the gain
        interval (segments in ``r``), and segments are also tested at both
        extreme gains (the edges of each face ``{r} x segment``).

        Examples
        --------
        >>> from kharitonov_ude import example
        >>> fam = example("servo").family()
        >>> fam.method, [t.name for t in fam.tests]
        ('vertices', ['P11', 'P12', 'P21', 'P22'])
        """
        T = self._require_T(T)
        key = Fraction(T)  # the exact value: the float 0.1 and the decimal 0.1 are equal floats, not equal T
        cache = self.__dict__.setdefault("_family_cache", {})  # frozen: the family of a T is built once
        if key not in cache:
            cache[key] = self._build_family(T)
        return cache[key]

    def _build_family(self, T: float) -> PolynomialFamily:
        A, B, C = self.pc_parts(T)
        n = self.n
        lo_b, hi_b = self.plant.b_interval
        uncertain = self.plant.b_uncertain
        names = tuple(f"f{i + 1}" for i in range(n)) + (("b",) if uncertain else ())
        lower = tuple(self.plant.f_lower) + ((lo_b,) if uncertain else ())
        upper = tuple(self.plant.f_upper) + ((hi_b,) if uncertain else ())
        if not uncertain and lo_b != self.b_nominal:
            # a known gain other than b0: a fixed r != 1 folds into A
            r = self.gain_ratio()
            A = tuple(a + (r - 1) * b for a, b in zip(A, B))
            C = tuple(tuple(r * x for x in c) for c in C)
        zero = (Fraction(0),) * len(A)
        Cs = C + ((zero,) if uncertain else ())
        fam = PolynomialFamily("ude", names, lower, upper, A, B if uncertain else zero, Cs,
                               n if uncertain else None, Fraction(self.b_nominal) if uncertain else None,
                               "vertices", "", ())
        vf = self.vertex_f()
        kname = {v: k for k, v in VERTEX_NAMES.items()}  # K1 -> P11 ...
        special = self.multiplier_is_special()
        tests = []
        bs = (lo_b, hi_b) if uncertain else ()

        def member(f, b=None):
            return tuple(f) + ((b,) if uncertain else ())

        element = fam.element_builder()

        if not uncertain:
            if special:
                tests = [element(name, member(f)) for name, f in vf.items()]
            else:
                tests = [element(f"{kname[a]}-{kname[b]}", member(vf[kname[a]]), member(vf[kname[b]]))
                         for a, b in KHARITONOV_SEGMENTS]
        else:
            for name, f in vf.items():
                tests.append(element(f"{name} (b from {lo_b:g} to {hi_b:g})", member(f, lo_b), member(f, hi_b)))
            if not special:
                for b in bs:
                    for a, c in KHARITONOV_SEGMENTS:
                        tests.append(element(f"{kname[a]}-{kname[c]} (b = {b:g})", member(vf[kname[a]], b),
                                             member(vf[kname[c]], b)))
        if special and not uncertain:
            method, reason = "vertices", (
                "the UDE multiplier Df - Nf has the special form s^t (a s + b) U(s) R(s) of the generalized "
                "Kharitonov theorem, so the four Kharitonov vertices of the plant decide")
        elif special:
            method, reason = "segments", (
                "the multiplier Df - Nf is special (vertices decide for each gain), and each vertex polynomial "
                "is affine in r = b0/b: each is tested over the whole gain interval")
        elif not uncertain:
            method, reason = "segments", (
                "the UDE multiplier Df - Nf does not have the special form of the generalized Kharitonov "
                "theorem, so the four Kharitonov segments of the plant are tested")
        else:
            method, reason = "segments", (
                "the multiplier Df - Nf is not special: the four Kharitonov segments at both extreme gains and "
                "the four vertices over the gain interval (the edges of the faces {(r, r f)}) are tested")
        T = self._require_T(T)
        for t in tests:  # sums of finite floats can still overflow: refuse here, not as inf in a verdict
            for p in (t.start, t.end or ()):
                finite_coefficients("controller.T", f"Pc(s) with T = {T!r}", [to_float(c) for c in p])
        return replace(fam, method=method, reason=reason, tests=tuple(tests))

    def pc(self, f, T: float | None = None, b=None) -> tuple[float, ...]:
        """``Pc(s)`` for one ``f`` (and gain ``b``; default the plant's, or ``b0``), degree ``n + deg Df``.

        Computed exactly from the given floats, then rounded once.

        Examples
        --------
        >>> from kharitonov_ude import example
        >>> example("first-order").pc([0.5])
        (1.0, 1.015, 0.01)
        """
        f = real_vector("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        A, B, C = self.pc_parts(T)
        r = self.gain_ratio(b)
        out = [a + (r - 1) * bb for a, bb in zip(A, B)]
        for fj, c in zip(f, C):
            if fj:
                q = r * Fraction(fj)
                out = [x + q * y for x, y in zip(out, c)]
        pc = tuple(to_float(c) for c in out)
        return finite_coefficients("controller.T", f"Pc(s) with T = {T!r}", pc)

    def pc_batch(self, f: np.ndarray, T: float | None = None) -> np.ndarray:
        """``Pc`` for many ``f`` at once (the plant's gain, or ``b0``): ``f`` of shape (N, n) -> (N, m + 1)."""
        f = real_matrix("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        fam = self.with_gain_fixed().family(T)
        return fam.polynomials(f)

    def with_gain_fixed(self, b=None) -> "UDEDesign":
        """The same design with the plant gain fixed at ``b`` (default ``b0``)."""
        if not self.plant.b_uncertain and b is None:
            return self
        b = self.b_nominal if b is None else b
        return replace(self, plant=replace(self.plant, b=b), b_nominal=self.b_nominal)

    def vertex_f(self) -> dict[str, tuple[float, ...]]:
        """The ``f`` of each vertex ``P11, P12, P21, P22`` (the Kharitonov choice of bounds)."""
        out = {}
        for name, kname in VERTEX_NAMES.items():
            pattern = KHARITONOV_PATTERN[kname]
            out[name] = tuple(
                hi if kharitonov_choice(pattern, i) else lo
                for i, (lo, hi) in enumerate(zip(self.plant.f_lower, self.plant.f_upper))
            )
        return out

    def vertex_polynomials(self, T: float | None = None) -> dict[str, tuple[float, ...]]:
        """The four vertex polynomials ``Pc`` at the Kharitonov choices of ``f`` (lowest power first)."""
        T = self._require_T(T)
        return {name: self.pc(f, T) for name, f in self.vertex_f().items()}

    # -- transfer functions ---------------------------------------------------
    def closed_loop(self, f, T: float | None = None, b=None) -> TransferFunction:
        """``Y/C`` of eq. (18) for one ``f``: ``bm (Pm + Pk) Df / (Pm Pc)`` (``Df = T s + 1`` by default)."""
        f = real_vector("f", f, self.n, _F_HINT)
        T = self._require_T(T)
        den = _pmul(self.reference.pm, self.pc(f, T, b))
        Df = tuple(float(c) for c in self.filter_polynomials(T)[1])
        num = _pmul((self.reference.bm * 1.0,), _pmul(self.pm_plus_pk, Df))
        return TransferFunction(num, den)

    def controller(self, T: float | None = None) -> tuple[TransferFunction, TransferFunction]:
        """The controller of eq. (16) as ``U = C_c(s) C + C_y(s) Y`` (gain ``b0``).

        ``C_c = bm (Pm + Pk) Df / (b0 (Df - Nf) Pm)`` and
        ``C_y = [(Df - Nf) Pa - (Pm + Pk) Df] / (b0 (Df - Nf))``; for the
        paper's filter ``Df - Nf = T s``, ``Df = T s + 1``.
        """
        T = self._require_T(T)
        b = self.b_nominal
        Nf, Df = (tuple(float(c) for c in p) for p in self.filter_polynomials(T))
        D = _padd(Df, tuple(-c for c in Nf))
        dk1 = _pmul(self.pm_plus_pk, Df)
        cc = TransferFunction(_pmul((self.reference.bm,), dk1), _pmul(tuple(b * c for c in D), self.reference.pm))
        pa = tuple(self.plant.a) + (1.0,)
        cy_num = _padd(_pmul(D, pa), tuple(-c for c in dk1))
        cy = TransferFunction(cy_num, tuple(b * c for c in D))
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


def ude_member(family, q) -> dict:
    """A member of a UDE loop's family in the JSON: its ``f`` (and ``b`` when the gain is uncertain)."""
    n = family.dimension - (family.gain_index is not None)
    out = {"f": list(q[:n])}
    if family.gain_index is not None:
        out["b"] = q[family.gain_index]
    return out


register_kind(UDEDesign, ModelKind(
    "ude", "ude", "a UDE design", "design", ("plant", "reference", "controller"), has_T=True, has_gains=True,
    analyses=COMMON | {"t_range", "synthesis", "worst_case"}, checker="check_design", member_json=ude_member))
