"""Exact real-root isolation and refinement for polynomials with integer coefficients.

Polynomials are lists of ``int`` (or :class:`fractions.Fraction` where noted),
lowest power first (``p[i]`` multiplies ``x**i``).  Isolation is the
Collins–Akritas bisection with Descartes' rule of signs: integer arithmetic
only, no floating point, so every interval it returns holds exactly one root.
The module is the exact engine behind the one-parameter stability sets of
:mod:`kharitonov_ude._trange`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from . import _exactpoly as xp
from . import _poly as kp

__all__ = [
    "RealRoot",
    "interpolate_range_scaled",
    "int_primitive",
    "squarefree_int",
    "lcm_int",
    "isolate_real_roots",
    "sign_at",
    "bareiss_det",
    "interpolate_int",
    "simplest_between",
    "compare",
    "sign_at_root",
    "may_have_roots_in",
    "has_root_in_unit",
]

#: A refined root's interval is at most this wide relative to its distance from 0
#: (2^-60 ~ 9e-19), so its float is correct to well under the promised 1e-9.
REFINE_RELATIVE = Fraction(1, 2**60)


# ----------------------------------------------------------------------------
# integer polynomials
# ----------------------------------------------------------------------------


def int_primitive(p) -> list[int]:
    """Integer polynomial with the same roots: denominators cleared, content
    removed, leading coefficient positive.  ``p`` may hold ints or Fractions."""
    if all(type(c) is int for c in p):  # the common case: no Fractions needed
        ints = kp.trim(list(p))
        if not ints:
            return []
    else:
        p = kp.trim([Fraction(c) for c in p])
        if not p:
            return []
        ints = list(kp.scaled_integers(p)[0])
    g = kp.integer_content(ints)
    ints = [c // g for c in ints]
    return [-c for c in ints] if ints[-1] < 0 else ints


def _coprime(a: list[int], b: list[int]) -> bool:
    """True only if ``a`` and ``b`` are certainly coprime (the modular
    certificate :func:`kharitonov_ude._exactpoly.coprime_mod_p`); False means
    "not proved", and the exact gcd decides."""
    return xp.coprime_mod_p(a, b)


def _content(p: list[int]) -> int:
    return kp.integer_content(p)


def gcd_int(a, b) -> list[int]:
    """Greatest common divisor of two integer polynomials (primitive, lead > 0),
    by the primitive pseudo-remainder sequence (integers only)."""
    a, b = int_primitive(a), int_primitive(b)
    if not a:
        return b
    if not b:
        return a
    if len(a) < len(b):
        a, b = b, a
    if _coprime(a, b):
        return [1]
    if len(b) > 1:
        g = _gcd_modular(a, b)
        if g is not None:
            return g
    while b and len(b) > 1:
        # pseudo-remainder of a by b
        r = list(a)
        db = len(b) - 1
        lead = b[-1]
        while len(r) - 1 >= db and r:
            coef = r[-1]
            shift = len(r) - 1 - db
            r = [c * lead for c in r]
            for i, bi in enumerate(b):
                r[shift + i] -= coef * bi
            r = kp.trim(r)
        if not r:
            return int_primitive(b)
        g = _content(r)
        a, b = b, [c // g for c in r]
    return [1] if b else int_primitive(a)


def _is_prime(n: int) -> bool:
    """Deterministic Miller-Rabin for ``n < 3.3e24`` (these bases suffice)."""
    if n < 2:
        return False
    bases = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41)
    for q in bases:
        if n % q == 0:
            return n == q
    d, r = n - 1, 0
    while d % 2 == 0:
        d //= 2
        r += 1
    for a in bases:
        x = pow(a, d, n)
        if x in (1, n - 1):
            continue
        for _ in range(r - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True


_PRIMES: list[int] = []


def _primes():
    """Primes below 2^61, largest first (computed once, as needed)."""
    i = 0
    while True:
        if i == len(_PRIMES):
            n = (_PRIMES[-1] if _PRIMES else 2**61 + 1) - 2
            while not _is_prime(n):
                n -= 2
            _PRIMES.append(n)
        yield _PRIMES[i]
        i += 1


def _gcd_mod(x: list[int], y: list[int], p: int) -> list[int]:
    """Monic gcd of two polynomials modulo the prime ``p`` (``y`` non-zero mod ``p``)."""
    x = kp.trim([c % p for c in x])
    y = kp.trim([c % p for c in y])
    while y:
        inv = pow(y[-1], -1, p)
        dy = len(y) - 1
        while len(x) - 1 >= dy and x:
            q = x[-1] * inv % p
            shift = len(x) - 1 - dy
            for i, c in enumerate(y):
                x[shift + i] = (x[shift + i] - q * c) % p
            x = kp.trim(x)
        x, y = y, x
    inv = pow(x[-1], -1, p)
    return [c * inv % p for c in x]


def _divides(b: list[int], a: list[int]) -> bool:
    """Whether the primitive integer polynomial ``b`` divides ``a`` (exact integer division)."""
    r = list(a)
    db = len(b) - 1
    lead = b[-1]
    while len(r) - 1 >= db:
        coef, rem = divmod(r[-1], lead)
        if rem:
            return False
        shift = len(r) - 1 - db
        for i, c in enumerate(b):
            r[shift + i] -= coef * c
        r = kp.trim(r)
        if not r:
            return True
    return not r


def _gcd_modular(a: list[int], b: list[int], max_primes: int = 200) -> list[int] | None:
    """gcd of primitive integer polynomials by gcds modulo large primes and the
    Chinese remainder theorem (Brown/Collins), verified by exact division.

    A modular gcd (for a prime dividing neither leading coefficient) has at
    least the degree of the true one; a candidate of the least degree seen
    that divides both inputs exactly is therefore the gcd.  ``None`` if
    ``max_primes`` primes did not settle it (the caller falls back to the PRS).
    """
    lc = math.gcd(a[-1], b[-1])
    best, M, G, previous = None, 1, None, None
    for count, p in enumerate(_primes()):
        if count >= max_primes:
            return None
        if a[-1] % p == 0 or b[-1] % p == 0:
            continue
        g = _gcd_mod(a, b, p)
        d = len(g) - 1
        if d == 0:
            return [1]
        g = [c * lc % p for c in g]  # the gcd times lc / lc(gcd) has leading coefficient lc
        if best is None or d < best:
            best, M, G, previous = d, p, g, None
        elif d > best:
            continue  # an unlucky prime
        else:
            # CRT: G (mod M) and g (mod p) -> mod M p
            inv = pow(M, -1, p)
            G = [x + M * ((y - x) * inv % p) for x, y in zip(G, g)]
            M *= p
        half = M // 2
        cand = int_primitive([x - M if x > half else x for x in G])
        if cand == previous and _divides(cand, a) and _divides(cand, b):
            return cand
        previous = cand
    return None  # pragma: no cover


def divexact_int(a: list[int], b: list[int]) -> list[int]:
    """``a / b`` for integer polynomials where ``b`` divides ``a`` over the rationals
    (the quotient is computed over the rationals and made primitive)."""
    if all(type(c) is int for c in a) and all(type(c) is int for c in b) and b and b[-1]:
        # integers first: exact when b is primitive (Gauss's lemma), the usual case
        r, db, lead = list(a), len(b) - 1, b[-1]
        q = [0] * max(len(a) - db, 0)
        while len(r) - 1 >= db:
            coef, rem = divmod(r[-1], lead)
            if rem:
                break
            shift = len(r) - 1 - db
            q[shift] = coef
            for i, c in enumerate(b):
                r[shift + i] -= coef * c
            r = kp.trim(r)
            if not r:
                return int_primitive(q)
        # a remainder (b not primitive, or not a divisor): the rational path decides
    fa, fb = [Fraction(c) for c in a], [Fraction(c) for c in b]
    q, r = xp.divmod_poly(fa, fb)
    if r:  # pragma: no cover - callers pass divisors
        raise ArithmeticError("inexact polynomial division")
    return int_primitive(q)


def squarefree_int(p) -> list[int]:
    """Square-free part ``p / gcd(p, p')`` as a primitive integer polynomial."""
    p = int_primitive(p)
    if len(p) <= 2:
        return p
    dp = [i * c for i, c in enumerate(p)][1:]
    if _coprime(p, dp):
        return p
    g = gcd_int(p, dp)
    if len(g) <= 1:
        return p
    return divexact_int(p, g)


def lcm_int(a, b) -> list[int]:
    """Least common multiple of two non-zero integer polynomials (primitive)."""
    a, b = int_primitive(a), int_primitive(b)
    if len(a) <= 1:
        return b
    if len(b) <= 1:
        return a
    if _coprime(a, b):
        return int_primitive(kp.poly_mul(a, b))
    g = gcd_int(a, b)
    return int_primitive(kp.poly_mul(a, divexact_int(b, g)))


def sign_at(p, x: Fraction) -> int:
    """Exact sign of the integer polynomial ``p`` at the rational ``x``."""
    x = Fraction(x)
    u, v = x.numerator, x.denominator
    d = len(p) - 1
    if d < 0:
        return 0
    # v^d p(u/v) = sum p_i u^i v^(d-i), an integer with the sign of p(x) (v > 0).
    total = 0
    upow = 1
    vpow = v**d
    for i, c in enumerate(p):
        if c:
            total += c * upow * vpow
        upow *= u
        if i < d:
            vpow //= v
    return (total > 0) - (total < 0)


def _taylor_shift1(p: list[int]) -> list[int]:
    """Coefficients of ``p(x + 1)``."""
    p = list(p)
    n = len(p)
    for i in range(n - 1):
        for j in range(n - 2, i - 1, -1):
            p[j] += p[j + 1]
    return p


def _descartes_01(p: list[int]) -> int:
    """Descartes' bound on the roots of ``p`` in ``(0, 1)``: sign variations of
    ``(x + 1)^d p(1 / (x + 1))``; exact when it is 0 or 1."""
    return xp.sign_variations(_taylor_shift1(p[::-1]))


def _roots_in_unit(p: list[int], max_depth: int = 4000):
    """Roots of a square-free ``p`` in ``(0, 1)`` as ``(c, k, exact)``: the root is
    ``c / 2^k`` when ``exact``, else the only one in ``(c / 2^k, (c + 1) / 2^k)``."""
    out = []
    stack = [(p, 0, 0)]
    while stack:
        q, c, k = stack.pop()
        if k > max_depth:  # pragma: no cover - square-free input always separates
            raise ArithmeticError("root isolation did not separate the roots (input not square-free?)")
        v = _descartes_01(q)
        if v == 0:
            continue
        if v == 1:
            out.append((c, k, False))
            continue
        d = len(q) - 1
        left = [coef << (d - i) for i, coef in enumerate(q)]  # 2^d q(x / 2)
        right = _taylor_shift1(left)  # 2^d q((x + 1) / 2)
        if right[0] == 0:  # the midpoint is a root
            out.append((2 * c + 1, k + 1, True))
            right = right[1:]
        g = kp.integer_content(left)
        if g > 1:
            left = [coef // g for coef in left]
            right = [coef // g for coef in right]
        stack.append((right, 2 * c + 1, k + 1))
        stack.append((left, 2 * c, k + 1))
    return out


def _positive_roots(p: list[int]) -> list[tuple[Fraction, Fraction]]:
    """Isolating intervals of the positive roots of a square-free ``p`` with ``p(0) != 0``."""
    d = len(p) - 1
    if d <= 0:
        return []
    lead = abs(p[-1])
    bound_num = max(abs(c) for c in p[:-1]) + lead  # Cauchy: roots are below 1 + max|p_i / p_d|
    K = max(0, (bound_num // lead).bit_length() + 1)
    scaled = [c << (K * i) for i, c in enumerate(p)]  # p(2^K y)
    out = []
    for c, k, exact in _roots_in_unit(scaled):
        if exact:
            r = Fraction(c * 2**K, 2**k)
            out.append((r, r))
        else:
            out.append((Fraction(c * 2**K, 2**k), Fraction((c + 1) * 2**K, 2**k)))
    return sorted(out)


def _sign_right_of(p, x: Fraction) -> int:
    """Sign of a square-free ``p`` just to the right of ``x`` (``p'`` decides at a root)."""
    s = sign_at(p, x)
    if s == 0:
        s = sign_at([i * c for i, c in enumerate(p)][1:], x)
    return s


def _clear_endpoints(p, lo: Fraction, hi: Fraction) -> tuple[Fraction, Fraction]:
    """Shrink an isolating interval until neither end is a root of ``p`` (an end
    may be a root found exactly at a bisection midpoint)."""
    root = RealRoot(p, lo, hi)
    while root.lo != root.hi and (sign_at(p, root.lo) == 0 or sign_at(p, root.hi) == 0):
        root.bisect()
    return root.lo, root.hi


def isolate_real_roots(p, positive_only: bool = False) -> list[tuple[Fraction, Fraction]]:
    """Isolate the real roots of a square-free integer polynomial.

    Returns
    -------
    list of (lo, hi)
        Sorted; ``lo == hi`` is an exact rational root, otherwise ``(lo, hi)`` is
        an open interval holding exactly one root, with ``p(lo), p(hi) != 0``.
        The closed intervals are pairwise disjoint except that two open ones may
        share an end (which is then not a root).  With ``positive_only`` the
        negative roots are left out (0 is still reported when it is a root).
    """
    p = int_primitive(p)
    if len(p) <= 1:
        return []
    original = p
    out = []
    if p[0] == 0:
        out.append((Fraction(0), Fraction(0)))
        p = p[1:]
    out += _positive_roots(p)
    if not positive_only:
        neg = [c if i % 2 == 0 else -c for i, c in enumerate(p)]
        out += [(-hi, -lo) for lo, hi in _positive_roots(neg)]
    return sorted(_clear_endpoints(original, lo, hi) if lo != hi else (lo, hi) for lo, hi in out)


@dataclass
class RealRoot:
    """A real algebraic number: the only root of ``poly`` in ``[lo, hi]`` (open
    when ``lo < hi``; ``lo == hi`` is an exact rational).  Mutable only by
    :meth:`refine`, which narrows the interval."""

    poly: list[int]
    lo: Fraction
    hi: Fraction

    @property
    def is_rational(self) -> bool:
        return self.lo == self.hi

    def bisect(self) -> None:
        """Halve the interval (or land on the root exactly)."""
        if self.lo == self.hi:
            return
        mid = (self.lo + self.hi) / 2
        self.split_at(mid)

    def split_at(self, x: Fraction) -> None:
        """Keep the side of ``x`` that holds the root (``x`` inside ``(lo, hi)``)."""
        sx = sign_at(self.poly, x)
        if sx == 0:
            self.lo = self.hi = Fraction(x)
        elif sx == _sign_right_of(self.poly, self.lo):
            self.lo = Fraction(x)
        else:
            self.hi = Fraction(x)

    def refine(self, relative: Fraction = REFINE_RELATIVE) -> None:
        """Narrow until ``hi - lo <= relative * min(|lo|, |hi|)`` (the root is not 0)."""
        while self.lo != self.hi:
            if self.lo < 0 < self.hi:
                self.split_at(Fraction(0))
                continue
            if self.hi - self.lo <= relative * min(abs(self.lo), abs(self.hi)):
                return
            self.bisect()

    def __float__(self) -> float:
        """The nearest float (about; within 2^-60 relative), ``+-inf`` beyond the float range."""
        if self.lo != self.hi:
            if max(abs(self.lo), abs(self.hi)) > 2**1030:  # no float: do not refine for nothing
                return math.inf if self.lo > 0 else -math.inf
            self.refine()
        return kp.to_float(self.lo if self.lo == self.hi else (self.lo + self.hi) / 2)


def compare(root: RealRoot, x) -> int:
    """Exact sign of ``root - x`` for a rational ``x`` (refines the root as needed)."""
    x = Fraction(x)
    while True:
        if root.lo == root.hi:
            return (root.lo > x) - (root.lo < x)
        if x <= root.lo:
            return 1
        if x >= root.hi:
            return -1
        root.split_at(x)


def _affine_image(p: list[int], a: Fraction, w: Fraction) -> list[int]:
    """Integer coefficients of ``c p(a + w x)`` for some ``c > 0`` (same signs, same roots)."""
    a, w = Fraction(a), Fraction(w)
    den = kp.denominator_lcm((a, w))
    P, W = int(a * den), int(w * den)
    # Horner in integers: den^d p((P + W x) / den) = R_0, R_i = R_(i+1) (P + W x) + p_i den^(d-i)
    d = len(p) - 1
    out = [p[d]]
    dpow = 1
    for i in range(d - 1, -1, -1):
        dpow *= den
        nxt = [P * c for c in out] + [0]
        for j, c in enumerate(out):
            nxt[j + 1] += W * c
        nxt[0] += p[i] * dpow
        out = nxt
    return out


def sign_at_root(p, root: RealRoot) -> int:
    """Exact sign of the integer polynomial ``p`` at the algebraic number ``root``.

    Zero exactly when ``gcd(p, root.poly)`` vanishes at the root (a divisor of
    the square-free ``root.poly`` changes sign across its isolating interval
    iff the root is its root); otherwise the interval is narrowed until
    Descartes' rule shows ``p`` has no root in it, and the sign at an interior
    point is the answer.  Narrows ``root`` (it stays a valid isolation).

    Examples
    --------
    >>> r = RealRoot([-2, 0, 1], Fraction(1), Fraction(2))  # sqrt(2)
    >>> sign_at_root([-141, 100], r), sign_at_root([-142, 100], r), sign_at_root([-4, 0, 2], r)
    (1, -1, 0)
    """
    p = kp.trim([int(c) for c in p])
    if not p:
        return 0
    if len(p) == 1:
        return (p[0] > 0) - (p[0] < 0)
    if root.is_rational:
        return sign_at(p, root.lo)
    # The ends of an isolating interval are no roots of root.poly, so of no divisor of it.
    g = gcd_int(p, root.poly)
    if len(g) > 1 and sign_at(g, root.lo) != sign_at(g, root.hi):
        return 0
    while True:
        if root.is_rational:
            return sign_at(p, root.lo)
        if _descartes_01(_affine_image(p, root.lo, root.hi - root.lo)) == 0:
            return sign_at(p, (root.lo + root.hi) / 2)
        root.bisect()


def may_have_roots_in(p, lower: Fraction | None, upper: Fraction | None) -> bool:
    """False only if the integer polynomial ``p`` certainly has no root in the open
    range ``(lower, upper)`` (``None``: infinite): Descartes' rule after mapping
    the range onto ``(0, inf)`` or ``(0, 1)`` shows no sign variation.

    Examples
    --------
    >>> may_have_roots_in([-2, 0, 1], Fraction(0), None), may_have_roots_in([2, 3, 1], Fraction(0), None)
    (True, False)
    >>> may_have_roots_in([-2, 0, 1], Fraction(-1), Fraction(1))
    False
    """
    p = kp.trim([int(c) for c in p])
    if len(p) <= 1:
        return False
    if lower is None and upper is None:
        return True
    if lower is not None and upper is not None:
        return _descartes_01(_affine_image(p, Fraction(lower), Fraction(upper) - Fraction(lower))) > 0
    q = _affine_image(p, Fraction(lower), Fraction(1)) if lower is not None else _affine_image(p, Fraction(upper), Fraction(-1))
    return xp.sign_variations(q) > 0


def has_root_in_unit(p) -> bool:
    """Whether the integer polynomial ``p`` has a root in the open interval ``(0, 1)``.

    Descartes' rule answers most cases at once (no sign variation: no root; an
    odd number: at least one); otherwise the square-free part is isolated.
    """
    p = int_primitive(p)
    if len(p) <= 1:
        return False
    v = _descartes_01(p)
    if v == 0:
        return False
    if v % 2 == 1:
        return True
    p = squarefree_int(p)
    while p and p[0] == 0:
        p = p[1:]
    return bool(_roots_in_unit(p)) if len(p) > 1 else False


# ----------------------------------------------------------------------------
# determinants and interpolation (for Hurwitz determinants as polynomials)
# ----------------------------------------------------------------------------


def bareiss_det(rows: list[list[int]]) -> int:
    """Determinant of a square integer matrix (fraction-free Bareiss elimination)."""
    a = [list(r) for r in rows]
    n = len(a)
    if n == 0:
        return 1
    sign = 1
    prev = 1
    for k in range(n - 1):
        if a[k][k] == 0:
            for i in range(k + 1, n):
                if a[i][k] != 0:
                    a[k], a[i] = a[i], a[k]
                    sign = -sign
                    break
            else:
                return 0
        akk = a[k][k]
        for i in range(k + 1, n):
            aik = a[i][k]
            row_i, row_k = a[i], a[k]
            for j in range(k + 1, n):
                row_i[j] = (row_i[j] * akk - aik * row_k[j]) // prev
            row_i[k] = 0
        prev = akk
    return sign * a[n - 1][n - 1]


def interpolate_int(xs: list[int], ys: list[int]) -> list[Fraction]:
    """The polynomial of degree < len(xs) through ``(xs[i], ys[i])`` (Newton form,
    exact), lowest power first."""
    if list(xs) == list(range(len(xs))):
        total, fact = interpolate_range_scaled(list(ys))
        return [Fraction(c, fact) for c in total]
    n = len(xs)
    coef = [Fraction(y) for y in ys]
    for j in range(1, n):
        for i in range(n - 1, j - 1, -1):
            coef[i] = (coef[i] - coef[i - 1]) / (xs[i] - xs[i - j])
    poly = [Fraction(0)] * n
    for i in range(n - 1, -1, -1):
        # poly = poly * (x - xs[i]) + coef[i]
        new = [Fraction(0)] * n
        for k in range(n - 1):
            new[k + 1] += poly[k]
        for k in range(n):
            new[k] -= xs[i] * poly[k]
        new[0] += coef[i]
        poly = new
    return poly


def interpolate_range_scaled(ys: list[int]) -> tuple[list[int], int]:
    """``(c, f)``: ``f`` times the polynomial of degree ``< len(ys)`` through ``(x, ys[x])`` at
    ``x = 0, 1, ..., n-1`` has the integer coefficients ``c`` (Newton's forward differences over
    falling factorials, ``f = (n-1)!``), lowest power first.

    Examples
    --------
    >>> interpolate_range_scaled([1, 2, 5, 10])   # 6 (1 + x^2)
    ([6, 0, 6, 0], 6)
    """
    n = len(ys)
    diffs = []
    row = list(ys)
    for _ in range(n):
        diffs.append(row[0])
        row = [b - a for a, b in zip(row, row[1:])]
    total = [0] * n
    falling = [1]  # x (x - 1) ... (x - j + 1), lowest power first
    fact = math.factorial(n - 1) if n else 1
    jfact = 1
    for j in range(n):
        weight = diffs[j] * (fact // jfact)
        for i, c in enumerate(falling):
            total[i] += weight * c
        # next falling factorial: times (x - j)
        falling = [-j * falling[0]] + [falling[i - 1] - j * falling[i] for i in range(1, len(falling))] + [falling[-1]]
        jfact *= j + 1
    return total, fact


def simplest_between(a: Fraction, b: Fraction) -> Fraction:
    """The rational with the smallest denominator in the open interval ``(a, b)``
    (``a < b``), so that test points keep the exact arithmetic cheap."""
    a, b = Fraction(a), Fraction(b)
    if not a < b:
        raise ValueError("simplest_between needs a < b")
    if a < 0 < b:
        return Fraction(0)
    if b <= 0:
        return -simplest_between(-b, -a)
    fl = math.floor(a) + 1
    if fl < b:
        return Fraction(fl)
    # a and b share the integer part n: recurse on the reciprocals of the fractional parts.
    n = math.floor(a)
    fa, fb = a - n, b - n
    if fa == 0:
        # (n, b): the simplest is n + 1/(m) with 1/m < fb.
        m = math.floor(1 / fb) + 1
        return n + Fraction(1, m)
    inner = simplest_between(1 / fb, 1 / fa)
    return n + 1 / inner
