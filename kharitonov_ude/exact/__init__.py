"""Exact arithmetic: rational and integer polynomials, real-root isolation.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
