"""Gain synthesis (cvxpy + Clarabel, imported only here).

Private: only the names exported by :mod:`kharitonov_ude` are public."""
