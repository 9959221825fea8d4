"""Symbolic layer (sympy): ``Pc(s)`` with free symbols and Hurwitz conditions.

Imported only when one of its functions is used; the numeric core never
needs it.  Floats become the exact rationals they represent.
"""

from __future__ import annotations

import math

import sympy as sp

from .._errors import SpecError
from ..exact._poly import to_fraction
from ..families._model import UDEDesign
from ..stability._routh import hurwitz_matrix
from .._validate import MAX_ORDER, coefficients, whole_number
from ..families._kinds import ude_design

__all__ = ["symbolic_pc", "symbolic_vertex_polynomials", "hurwitz_conditions", "exact"]

s = sp.Symbol("s")
T = sp.Symbol("T", positive=True)


def exact(value):
    """A number as an exact sympy Rational (a float as the binary rational it is), via the kernel's
    :func:`~kharitonov_ude.exact._poly.to_fraction`.

    Examples
    --------
    >>> exact(0.5), exact("0.1"), exact(3)
    (1/2, 1/10, 3)
    """
    if isinstance(value, sp.Basic):
        return value
    f = to_fraction(value)
    return sp.Rational(f.numerator, f.denominator)


def _symbols(prefix: str, n: int):
    return sp.symbols(f"{prefix}1:{n + 1}", real=True)


def symbolic_pc(design: UDEDesign | None = None, n: int | None = None, keep=("T", "k", "f"), f=None) -> sp.Poly:
    """``Pc(s) = (Pm + Pk) + T s (Pm + Pk + P - Pa)`` as a polynomial in ``s``.

    For a design with another filter ``Gf = Nf(T s)/Df(T s)`` or a known gain
    ``b != b0`` it is ``Df (Pm + Pk) + (Df - Nf)((r - 1) Pa + r (P - Pa))``,
    ``r = b0/b`` (a design whose gain is uncertain is refused: ``Pc`` then
    depends on ``b`` as well).

    Parameters
    ----------
    design : UDEDesign, optional
        Supplies the numbers of everything not kept symbolic.  Without a
        design, every parameter is a symbol (``am1..amn`` too) and ``n`` is required.
    n : int, optional
        Plant order when no design is given.
    keep : iterable of {"T", "k", "f"}
        Which parameters stay symbols ``T``, ``k1..kn``, ``f1..fn``.
    f : sequence of float, optional
        The plant parameters when ``"f"`` is not kept (required then).

    Returns
    -------
    sympy.Poly
        In ``s``, with the kept symbols in its coefficients.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.symbolic_pc(ku.example("first-order"), keep=("T", "f")).as_expr()
    T*s**2 + s*(T*f1 + T + 1) + 1
    >>> ku.symbolic_pc(n=1)                     # everything symbolic
    Poly(T*s**2 + (T*am1 + T*f1 + T*k1 + 1)*s + am1 + k1, s, domain='ZZ[f1,k1,T,am1]')
    """
    keep = set(keep)
    unknown = keep - {"T", "k", "f"}
    if unknown:
        raise SpecError("keep", f"unknown parameter(s) {sorted(unknown)}; expected T, k, f")
    if design is None:
        if n is None:
            raise SpecError("n", "the plant order is required without a design")
        n = whole_number("n", n, minimum=1)  # nan, 2.5, "3" are refused, and so is 10**400 (below)
        if n > MAX_ORDER:
            shown = n if n < 10**15 else f"about 10^{round(math.log10(n))}"
            raise SpecError("n", f"the plant order {shown} is above the limit {MAX_ORDER}")
        am = _symbols("am", n)
        keep = {"T", "k", "f"}
    else:
        design = ude_design("design", design)
        n = design.n
        am = [exact(v) for v in design.reference.am]
    t = T if "T" in keep or design is None or design.T is None else exact(design.T)
    k = _symbols("k", n) if "k" in keep else [exact(v) for v in design.k]
    if "f" in keep:
        f = _symbols("f", n)
    elif f is None:
        raise SpecError("f", "give the plant parameters f when 'f' is not kept symbolic")
    else:
        f = [exact(v) for v in coefficients("f", f, exact=True, symbolic=True)]
        if len(f) != n:
            raise SpecError("f", f"expected {n} numbers (the plant order n), got {len(f)}")
    return _pc_from(am, k, f, t, *_loop_data(design))


def _loop_data(design):
    """``(filter_num, filter_den, a, r)`` of a design (the paper's filter and r = 1 without one)."""
    if design is None:
        return (1,), (1, 1), None, 1
    if design.plant.b_uncertain:
        raise SpecError("plant.b", "the symbolic layer takes a known gain b; with b uncertain Pc depends on b too")
    r = design.gain_ratio()
    return (tuple(exact(c) for c in design.filter_num), tuple(exact(c) for c in design.filter_den),
            [exact(v) for v in design.plant.a], sp.Rational(r.numerator, r.denominator))


def _pc_from(am, k, f, t, num=(1,), den=(1, 1), a=None, r=1) -> sp.Poly:
    n = len(am)
    dk = s**n + sum((am[i] + k[i]) * s**i for i in range(n))
    pf = sum(f[i] * s**i for i in range(n))
    Df = sum(c * (t * s) ** i for i, c in enumerate(den))
    Nf = sum(c * (t * s) ** i for i, c in enumerate(num))
    extra = 0 if r == 1 else (r - 1) * (s**n + sum(a[i] * s**i for i in range(n)))
    return sp.Poly(sp.expand(Df * dk + (Df - Nf) * (extra + r * pf)), s)


def symbolic_vertex_polynomials(design: UDEDesign, keep=("T",)) -> dict[str, sp.Poly]:
    """The four vertex polynomials with ``T`` and/or ``k`` symbolic (``f`` at the vertex values).

    Examples
    --------
    The servo's vertex ``P21`` (``f = (425, 0)``); at ``T = 0.005`` it is
    ``(25, 12.25, 1.05, 0.005)``:

    >>> import kharitonov_ude as ku
    >>> ku.symbolic_vertex_polynomials(ku.example("servo"))["P21"].as_expr()
    T*s**3 + s**2*(10*T + 1) + s*(450*T + 10) + 25
    """
    design = ude_design("design", design)
    keep = set(keep)
    n = design.n
    data = _loop_data(design)
    if not design.multiplier_is_special():
        raise SpecError("controller.filter_den", "this filter needs the segment test (Df - Nf is not special): "
                        "the four vertex polynomials do not decide the family")
    am = [exact(v) for v in design.reference.am]
    k = _symbols("k", n) if "k" in keep else [exact(v) for v in design.k]
    t = T if "T" in keep or design.T is None else exact(design.T)
    return {name: _pc_from(am, k, [exact(v) for v in f], t, *data) for name, f in design.vertex_f().items()}


def hurwitz_conditions(poly, simplify: bool = True) -> list:
    """Necessary and sufficient conditions for a polynomial to be Hurwitz.

    ``c_m > 0``, the Hurwitz determinants ``Delta_1 .. Delta_(m-1) > 0`` and
    ``c_0 > 0`` (``Delta_m = c_0 Delta_(m-1)``); conditions that hold
    identically are dropped, a condition that fails identically is ``False``.
    This is for a leading coefficient that is positive where the polynomial
    is meant to be stable (e.g. ``T`` with ``T > 0``); multiply by -1 otherwise.

    Parameters
    ----------
    poly : sympy.Poly or sequence
        Polynomial in ``s``, or coefficients lowest power first (numbers or
        sympy expressions).

    Returns
    -------
    list of sympy relationals ``expr > 0``.

    Examples
    --------
    ``s^3 + 3 s^2 + 2 s + a`` is Hurwitz iff ``0 < a < 6``:

    >>> import sympy as sp
    >>> import kharitonov_ude as ku
    >>> a = sp.Symbol("a", real=True)
    >>> ku.hurwitz_conditions([a, 2, 3, 1])
    [6 - a > 0, a > 0]
    >>> ku.hurwitz_conditions(ku.symbolic_pc(ku.example("first-order"), keep=("T", "f")))
    [T*f1 + T + 1 > 0]
    """
    if isinstance(poly, sp.Poly):
        coeffs = list(reversed(poly.all_coeffs()))
    else:
        coeffs = [exact(c) for c in coefficients("poly", poly, exact=True, symbolic=True)]
    m = len(coeffs) - 1
    if m > MAX_ORDER + 1:  # symbolic determinants of every leading minor: bounded by the package's degree limit
        raise SpecError("poly", f"degree {m} is above the limit {MAX_ORDER + 1}")
    H = sp.Matrix(hurwitz_matrix(coeffs))
    exprs = [coeffs[m]]
    exprs += [H[:i, :i].det() for i in range(1, m)]
    exprs.append(coeffs[0])
    out = []
    for e in exprs:
        e = sp.factor(sp.expand(e)) if simplify else sp.expand(e)
        cond = sp.StrictGreaterThan(e, 0)
        if cond is sp.true:
            continue
        if cond is sp.false:
            return [sp.false]
        out.append(cond)
    return out
