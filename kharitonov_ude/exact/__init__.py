"""Exact arithmetic: the one polynomial kernel (:mod:`._poly`), Euclidean algorithms, real-root isolation.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
