"""Analyses of a family: robust verdict, Monte Carlo, admissible T, margins.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
