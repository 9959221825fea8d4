"""Exact work: the modular coprimality certificate of ``gcd_poly`` agrees with Euclid's
algorithm on Fractions, never certifies a common factor away, and does not change results."""

from fractions import Fraction

import pytest
from hypothesis import given
from hypothesis import strategies as st

from kharitonov_ude import example


def _euclid_gcd(a, b):
    """gcd_poly without the modular certificate (the Fraction Euclid it falls back to)."""
    from kharitonov_ude.exact import _exactpoly as xp

    a, b = xp.trim(a), xp.trim(b)
    while b:
        a, b = b, xp.divmod_poly(a, b)[1]
    return xp.monic(a) if a else [Fraction(1)]


poly = st.lists(st.fractions(min_value=-100, max_value=100, max_denominator=50), min_size=1, max_size=9)


def _mul(a, b):
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


@pytest.mark.slow  # a long property or end-to-end run: CI's slow step
@given(poly, poly, poly)
def test_gcd_certificate_agrees_with_euclid(a, b, common):
    from kharitonov_ude.exact import _exactpoly as xp

    p, q = xp.trim(a), xp.trim(b)
    if xp.coprime_mod_p(p, q):
        assert _euclid_gcd(p, q) == [Fraction(1)]
    assert xp.gcd_poly(p, q) == _euclid_gcd(p, q)
    # a common factor of positive degree is never certified away
    common = xp.trim(common)
    if xp.degree(common) >= 1 and xp.trim(a) and xp.trim(b):
        ca, cb = xp.trim(_mul(common, a)), xp.trim(_mul(common, b))
        assert not xp.coprime_mod_p(ca, cb)
        g = xp.gcd_poly(ca, cb)
        assert xp.degree(g) >= xp.degree(common) and not xp.divmod_poly(g, xp.monic(common))[1]


def test_admissible_T_is_the_same_without_the_certificate(monkeypatch):
    from kharitonov_ude import admissible_T
    from kharitonov_ude.exact import _exactpoly

    design = example("servo")
    fast = admissible_T(design)
    monkeypatch.setattr(_exactpoly, "coprime_mod_p", lambda a, b: False)
    slow = admissible_T(design)
    assert (fast.T_max, fast.intervals) == (slow.T_max, slow.intervals)
