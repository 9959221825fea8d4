"""Uncertain families: interval polynomials, the UDE loop and the other family kinds.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
