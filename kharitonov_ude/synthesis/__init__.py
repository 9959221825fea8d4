"""Gain synthesis (cvxpy + Clarabel, imported only inside the functions that solve).

``_synthesis`` (:func:`synthesize`: validation, the phases, the verified result),
``_search`` (the search over gains and ``T``), ``_sos`` (the Henrion-Sebek-Kucera
certificate as a Gram-matrix program), ``_tsets`` (fast float guides) and
``_result`` (:class:`SynthesisResult` and its report).

Private: only the names exported by :mod:`kharitonov_ude` are public."""
