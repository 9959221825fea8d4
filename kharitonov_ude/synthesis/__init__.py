"""Gain synthesis (cvxpy + Clarabel, imported only inside the functions that solve).

``_synthesis`` (:func:`synthesize`: validation and the phases), ``_testset`` (the
family's exact test set as polynomials affine in the gains), ``_search`` (the search
over gains and ``T``), ``_sos`` (the Henrion-Sebek-Kucera certificate as a Gram-matrix
program), ``_tsets`` (fast float guides), ``_checks`` (the exact predicates),
``_verify`` (the verified result: exact verdict, exact ``T`` range or its fallback,
performance figures), ``_performance`` (the reference rate, the default decay rate,
the damping-ratio estimate) and ``_result`` (:class:`SynthesisResult` and its report).

Private: only the names exported by :mod:`kharitonov_ude` are public."""
