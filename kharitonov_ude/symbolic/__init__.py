"""The symbolic layer (sympy, imported only here).

Private: only the names exported by :mod:`kharitonov_ude` are public."""
