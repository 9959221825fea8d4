"""kharitonov_ude: robust stability of UDE control loops for interval plants.

Implements Zhong, "Comments on 'A Time Delay Controller for Systems with
Uncertain Dynamics'": the uncertainty and disturbance estimator (UDE) and its
robust-stability theorem for LTI-SISO interval plants.  Coefficients are
always lowest power first (``c[i]`` multiplies ``s**i``).

Only the names in ``__all__`` are public.  Helpers that the package uses
itself stay in their modules: the atomic file writers in ``kharitonov_ude._io``,
the CLI's figure in ``kharitonov_ude.plotting._plotting`` (``check_figure``,
``save_figure``), and the small rational function that ``UDEDesign.closed_loop``
and ``UDEDesign.controller`` return (``kharitonov_ude.families._model.TransferFunction``;
call its ``to_control()`` for a python-control object).  The numeric core imports numpy
only; sympy, cvxpy and matplotlib are imported by the functions that need them.

Layers, low to high (a module imports only its own layer or lower ones at module level; the list and its
documented exceptions are checked by tests/test_architecture.py): ``_errors``; ``_validate``, ``_io``,
``_parallel``, ``exact``; ``stability``; ``families``; ``spec``; ``analysis``, ``symbolic``, ``simulation``;
``synthesis``; ``plotting``; ``cli``.
"""

import importlib

from ._errors import KharitonovError, KharitonovWarning, OutputError, SpecError, SpecTypeError

#: The pictures (matplotlib is imported by the drawing functions only).
_PLOTTING = (
    "StabilityRegion",
    "stability_region_data",
    "plot_stability_region",
    "TmaxMap",
    "tmax_map_data",
    "plot_tmax_map",
    "ValueSets",
    "value_set_data",
    "frequency_sweep",
    "plot_value_sets",
    "RootCloud",
    "root_cloud_data",
    "plot_root_cloud",
    "BodeEnvelope",
    "bode_envelope_data",
    "plot_bode_envelope",
    "NyquistBand",
    "nyquist_band_data",
    "plot_nyquist_band",
    "DisturbanceBand",
    "disturbance_envelope_data",
    "plot_disturbance_envelope",
)

#: The module (under this package) of each public name, loaded on first use.
_MODULES = {
    "families._affine": ("AffinePolynomial",),
    "families._family": ("PolynomialFamily", "TestElement", "is_special_multiplier",),
    "families._interval": ("IntervalPolynomial",),
    "families._loop": ("IntervalPlantLoop",),
    "analysis._margin_types": ("Margins",),
    "analysis._margins": (
        "box_scaling", "damping_ratio", "decay_rate", "decays_faster_than", "margins", "spectral_radius"
    ),
    "stability._segments": ("segment_is_stable",),
    "families._model": ("IntervalPlant", "ReferenceModel", "UDEDesign",),
    "families._parametric": ("ParametricPolynomial", "format_polynomial",),
    "families._parametric_family": ("ParametricFamily",),
    "families._parametric_models": ("ParametricPlantLoop", "ParametricUDEDesign", "UncertainPolynomial",),
    "analysis._mapping": ("MappingResult", "check_multilinear",),
    "families._expr": ("parse_polynomial",),
    "simulation._paper": (
        "PAPER_FIGURES", "PAPER_SCENARIOS", "PaperScenario", "paper_figure", "paper_metrics", "paper_scenario",
        "plot_signal", "run_paper_scenarios"
    ),
    "analysis._montecarlo": ("MonteCarloResult", "companion_roots", "monte_carlo", "sample_members", "sample_roots",),
    "analysis._robust": (
        "RobustVerdict", "SegmentVerdict", "VertexVerdict", "check", "check_design", "check_family",
        "check_interval_polynomial"
    ),
    "stability._routh": (
        "RouthResult", "hurwitz_matrix", "is_hurwitz", "is_hurwitz_batch", "max_real_part", "root_counts_exact",
        "routh_array"
    ),
    "simulation._simulate": (
        "LowPassFilter", "SimulationResult", "StructuralConstraintError", "TDCController", "UDEController",
        "canonical_matrices", "check_structural_constraint", "linear_plant", "simulate", "total_variation"
    ),
    "_io": ("example_names",),
    "spec._spec": ("Spec", "example", "load_spec", "parse_spec", "spec_text", "write_spec",),
    "synthesis._synthesis": ("SynthesisResult", "synthesize",),
    "synthesis._export": ("ControllerSystems", "DiscreteFilter", "controller_systems", "discretize_filter",),
    "analysis._trange": ("AdmissibleT", "admissible_T",),
    "analysis._trange_bounds": ("AdmissibleTBounds", "admissible_T_bounds",),
    "analysis._worstcase": (
        "DisturbancePeak", "GainMargins", "LoopPeak", "LoopWorstCase", "PhaseMargin", "complementary_peak",
        "disturbance_peak", "gain_margins", "loop_worst_case", "phase_margin", "sensitivity_peak", "worst_case"
    ),
    "stability._oneparam": ("ParameterRange", "common_parameter_range", "parameter_range",),
    "stability._segment_range": ("SegmentFamily", "segment_family", "segment_parameter_range",),
    "symbolic._symbolic": ("hurwitz_conditions", "symbolic_pc", "symbolic_vertex_polynomials"),  # sympy
    "symbolic._symbolic_trange": ("vertex_conditions", "solve_T_conditions", "SymbolicTRange"),
    "plotting": _PLOTTING,  # matplotlib, imported by the drawing functions
}
_LAZY = {name: module for module, names in _MODULES.items() for name in names}

__version__ = "0.1.0"


def __getattr__(name):
    # Every public name is loaded from its module on first use (PEP 562), so that the command line and a
    # script that needs one function do not pay for the whole package; sympy (the symbolic layer) and
    # matplotlib (the pictures) are imported by those modules only.
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'kharitonov_ude' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # the next lookup is a plain attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "KharitonovError",
    "KharitonovWarning",
    "SpecError",
    "SpecTypeError",
    "OutputError",
    "IntervalPolynomial",
    "IntervalPlantLoop",
    "AffinePolynomial",
    "PolynomialFamily",
    "TestElement",
    "is_special_multiplier",
    "IntervalPlant",
    "ReferenceModel",
    "UDEDesign",
    "ParametricPolynomial",
    "parse_polynomial",
    "format_polynomial",
    "UncertainPolynomial",
    "ParametricPlantLoop",
    "ParametricUDEDesign",
    "ParametricFamily",
    "MappingResult",
    "check_multilinear",
    "MonteCarloResult",
    "monte_carlo",
    "sample_members",
    "sample_roots",
    "companion_roots",
    "RobustVerdict",
    "VertexVerdict",
    "SegmentVerdict",
    "check",
    "check_family",
    "check_design",
    "check_interval_polynomial",
    "RouthResult",
    "routh_array",
    "root_counts_exact",
    "is_hurwitz",
    "is_hurwitz_batch",
    "hurwitz_matrix",
    "max_real_part",
    "Spec",
    "example",
    "example_names",
    "load_spec",
    "parse_spec",
    "spec_text",
    "write_spec",
    "ParameterRange",
    "parameter_range",
    "common_parameter_range",
    "SegmentFamily",
    "segment_family",
    "segment_parameter_range",
    "AdmissibleT",
    "admissible_T",
    "AdmissibleTBounds",
    "admissible_T_bounds",
    "Margins",
    "worst_case",
    "DisturbancePeak",
    "disturbance_peak",
    "LoopWorstCase",
    "loop_worst_case",
    "LoopPeak",
    "sensitivity_peak",
    "complementary_peak",
    "GainMargins",
    "gain_margins",
    "PhaseMargin",
    "phase_margin",
    "margins",
    "decay_rate",
    "damping_ratio",
    "spectral_radius",
    "decays_faster_than",
    "box_scaling",
    "segment_is_stable",
    "LowPassFilter",
    "UDEController",
    "TDCController",
    "SimulationResult",
    "StructuralConstraintError",
    "check_structural_constraint",
    "canonical_matrices",
    "linear_plant",
    "simulate",
    "total_variation",
    "PAPER_SCENARIOS",
    "PAPER_FIGURES",
    "PaperScenario",
    "paper_scenario",
    "run_paper_scenarios",
    "paper_metrics",
    "paper_figure",
    "plot_signal",
    "SynthesisResult",
    "synthesize",
    "ControllerSystems",
    "controller_systems",
    "DiscreteFilter",
    "discretize_filter",
    *_MODULES["symbolic._symbolic"],
    *_MODULES["symbolic._symbolic_trange"],
    *_PLOTTING,
]
