"""Euclidean algorithms on exact polynomials over the rationals: division, gcd, Sturm chains.

Polynomials are those of the kernel (:mod:`kharitonov_ude.exact._poly`),
lowest power first (``p[i]`` multiplies ``s**i``), held here as lists because
the algorithms below work in place, trimmed so that the last entry is
non-zero; the zero polynomial is ``[]``.
"""

from __future__ import annotations

from fractions import Fraction

from . import _poly as kp
from ._poly import Poly


def trim(p: Poly) -> list:
    """Drop trailing (highest-power) zeros, as a new list."""
    return kp.trim(list(p))


def degree(p: Poly) -> int:
    """Degree of a trimmed polynomial; -1 for the zero polynomial."""
    return len(p) - 1


def monic(p: Poly) -> Poly:
    lead = p[-1]
    return [c / lead for c in p]


def derivative(p: Poly) -> Poly:
    return trim([i * p[i] for i in range(1, len(p))])


def mirror(p: Poly) -> Poly:
    """Coefficients of ``p(-s)``."""
    return [c if i % 2 == 0 else -c for i, c in enumerate(p)]


def divmod_poly(a: Poly, b: Poly) -> tuple[Poly, Poly]:
    """Quotient and remainder of ``a / b`` (``b`` non-zero, both trimmed)."""
    a = list(a)
    db = degree(b)
    if degree(a) < db:
        return [], a
    quotient = [Fraction(0)] * (degree(a) - db + 1)
    lead = b[-1]
    for shift in range(degree(a) - db, -1, -1):
        coef = a[shift + db] / lead
        quotient[shift] = coef
        if coef:
            for i, bi in enumerate(b):
                a[shift + i] -= coef * bi
    return trim(quotient), trim(a[:db])


#: Primes for the coprimality certificate of :func:`gcd_poly` (tried in turn).
_GCD_PRIMES = (2**61 - 1, 2**31 - 1, 1_000_000_007)


def _integer_multiple(p: Poly) -> list[int]:
    return list(kp.scaled_integers(p)[0])


def coprime_mod_p(a: Poly, b: Poly) -> bool:
    """True when a gcd modulo a prime proves ``gcd(a, b) = 1`` (False: not proved).

    With ``a``, ``b`` scaled to integer polynomials and ``g`` their gcd
    (primitive, Gauss's lemma), ``g mod p`` divides ``a mod p`` and ``b mod p``,
    and its degree is that of ``g`` when ``p`` does not divide the leading
    coefficient of ``a`` (a multiple of that of ``g``).  So a constant gcd
    modulo such a ``p`` proves ``g`` constant.  Costs O(deg^2) operations on
    machine-sized numbers, where the Euclidean algorithm on Fractions suffers
    coefficient growth.
    """
    if len(a) < 2 or len(b) < 2:
        return False
    ia, ib = _integer_multiple(a), _integer_multiple(b)
    for p in _GCD_PRIMES:
        if ia[-1] % p == 0:
            continue
        x, y = [c % p for c in ia], [c % p for c in ib]
        while y and y[-1] == 0:
            y.pop()
        if not y:
            continue  # b vanishes modulo p: no information
        while y:
            inv = pow(y[-1], -1, p)
            dy = len(y) - 1
            while len(x) - 1 >= dy:  # x <- x mod y
                q = x[-1] * inv % p
                shift = len(x) - 1 - dy
                for i, c in enumerate(y):
                    x[shift + i] = (x[shift + i] - q * c) % p
                while x and x[-1] == 0:
                    x.pop()
                if not x:
                    break
            x, y = y, x
        return len(x) == 1
    return False


def gcd_poly(a: Poly, b: Poly) -> Poly:
    """Monic greatest common divisor (``[1]`` for coprime inputs)."""
    a, b = trim(a), trim(b)
    if coprime_mod_p(a, b):  # the usual case, decided without coefficient growth
        return [Fraction(1)]
    while b:
        a, b = b, divmod_poly(a, b)[1]
    return monic(a) if a else [Fraction(1)]


def sign_at_infinity(p: Poly, positive: bool) -> int:
    """Sign of ``p(w)`` as ``w -> +inf`` (``positive``) or ``-inf``."""
    if not p:
        return 0
    s = 1 if p[-1] > 0 else -1
    return s if positive or degree(p) % 2 == 0 else -s


def sign_variations(values) -> int:
    """Number of sign changes in a sequence of signs or numbers, zeros ignored (Descartes' count).

    Examples
    --------
    >>> sign_variations([1, 0, -2, 3, 5]), sign_variations([-1, -1, 0, 1])
    (2, 1)
    """
    last, count = 0, 0
    for c in values:
        if c:
            s = 1 if c > 0 else -1
            if last and s != last:
                count += 1
            last = s
    return count


def sturm_chain(p: Poly, q: Poly) -> list[Poly]:
    """Generalized Sturm chain ``p, q, -rem(p, q), ...``."""
    chain = [trim(p), trim(q)]
    while chain[-1]:
        chain.append([-c for c in divmod_poly(chain[-2], chain[-1])[1]])
    return chain[:-1]


def cauchy_index_real_line(numerator: Poly, denominator: Poly) -> int:
    """Cauchy index of ``numerator/denominator`` over the whole real line.

    Counts the poles where the ratio jumps from -inf to +inf minus those where
    it jumps from +inf to -inf (Sturm's theorem applied to the chain
    ``denominator, numerator, ...``).
    """
    chain = sturm_chain(denominator, numerator)
    at_minus = sign_variations(sign_at_infinity(c, False) for c in chain)
    at_plus = sign_variations(sign_at_infinity(c, True) for c in chain)
    return at_minus - at_plus


def squarefree_factors(p: Poly) -> list[tuple[Poly, int]]:
    """Yun's square-free decomposition: ``p = c * prod f_i**i``, as ``(f_i, i)``."""
    p = trim(p)
    if degree(p) <= 0:
        return []
    factors = []
    dp = derivative(p)
    a = gcd_poly(p, dp)
    b = divmod_poly(p, a)[0]
    c = divmod_poly(dp, a)[0]
    d = trim([ci - bi for ci, bi in zip_longest0(c, derivative(b))])
    i = 1
    while degree(b) > 0:
        a = gcd_poly(b, d)
        if degree(a) > 0:
            factors.append((a, i))
        b = divmod_poly(b, a)[0]
        c = divmod_poly(d, a)[0]
        d = trim([ci - bi for ci, bi in zip_longest0(c, derivative(b))])
        i += 1
    return factors


def zip_longest0(a: Poly, b: Poly):
    n = max(len(a), len(b))
    return zip(kp.pad(list(a), n), kp.pad(list(b), n))


def count_real_roots_below_zero(p: Poly) -> int:
    """Number of real roots of ``p`` in ``(-inf, 0)``, counted with multiplicity."""
    total = 0
    for factor, multiplicity in squarefree_factors(p):
        chain = sturm_chain(factor, derivative(factor))
        at_minus = sign_variations(sign_at_infinity(c, False) for c in chain)
        at_zero = sign_variations((c[0] > 0) - (c[0] < 0) if c else 0 for c in chain)
        if factor[0] == 0:  # a root at 0 itself is not below zero
            raise ValueError("count_real_roots_below_zero: p(0) must be non-zero")
        total += multiplicity * (at_minus - at_zero)
    return total
