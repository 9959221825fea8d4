"""Stability tests of single polynomials and segments: Routh-Hurwitz (float batched, exact).

Private: only the names exported by :mod:`kharitonov_ude` are public."""
