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
"""

from ._errors import KharitonovError, KharitonovWarning, OutputError, SpecError, SpecTypeError
from .families._affine import AffinePolynomial
from .families._family import PolynomialFamily, TestElement, is_special_multiplier
from .families._interval import IntervalPolynomial
from .families._loop import IntervalPlantLoop
from .analysis._margins import Margins, box_scaling, damping_ratio, decay_rate, decays_faster_than, margins, spectral_radius
from .stability._segments import segment_is_stable
from .families._model import IntervalPlant, ReferenceModel, UDEDesign
from .families._parametric import ParametricPolynomial, format_polynomial
from .families._parametric_family import ParametricFamily
from .families._parametric_models import ParametricPlantLoop, ParametricUDEDesign, UncertainPolynomial
from .analysis._mapping import MappingResult, check_multilinear
from .spec._expr import parse_polynomial
from .simulation._paper import (
    PAPER_FIGURES,
    PAPER_SCENARIOS,
    PaperScenario,
    paper_figure,
    paper_metrics,
    paper_scenario,
    plot_signal,
    run_paper_scenarios,
)
from .analysis._montecarlo import MonteCarloResult, companion_roots, monte_carlo, sample_members, sample_roots
from .analysis._robust import RobustVerdict, SegmentVerdict, VertexVerdict, check, check_design, check_family, check_interval_polynomial
from .stability._routh import (
    RouthResult,
    hurwitz_matrix,
    is_hurwitz,
    is_hurwitz_batch,
    max_real_part,
    root_counts_exact,
    routh_array,
)
from .simulation._simulate import (
    LowPassFilter,
    SimulationResult,
    StructuralConstraintError,
    TDCController,
    UDEController,
    canonical_matrices,
    check_structural_constraint,
    linear_plant,
    simulate,
    total_variation,
)
from .spec._spec import Spec, example, example_names, load_spec, parse_spec, spec_text, write_spec
from .synthesis._synthesis import SynthesisResult, synthesize
from .synthesis._export import ControllerSystems, DiscreteFilter, controller_systems, discretize_filter
from .analysis._trange import AdmissibleT, admissible_T
from .analysis._trange_bounds import AdmissibleTBounds, admissible_T_bounds
from .analysis._worstcase import (
    DisturbancePeak,
    GainMargins,
    LoopPeak,
    LoopWorstCase,
    PhaseMargin,
    complementary_peak,
    disturbance_peak,
    gain_margins,
    loop_worst_case,
    phase_margin,
    sensitivity_peak,
    worst_case,
)
from .stability._oneparam import ParameterRange, common_parameter_range, parameter_range
from .stability._segment_range import SegmentFamily, segment_family, segment_parameter_range

__version__ = "0.1.0"


def __getattr__(name):
    # The symbolic layer needs sympy: load it only when asked for.
    if name in _SYMBOLIC:
        from .symbolic import _symbolic

        return getattr(_symbolic, name)
    if name in _SYMBOLIC_TRANGE:
        from .symbolic import _symbolic_trange

        return getattr(_symbolic_trange, name)
    # The pictures need matplotlib (the drawing functions import it): load them only when asked for.
    if name in _PLOTTING:
        from . import plotting

        return getattr(plotting, name)
    raise AttributeError(f"module 'kharitonov_ude' has no attribute {name!r}")


_SYMBOLIC = ("hurwitz_conditions", "symbolic_pc", "symbolic_vertex_polynomials")
_SYMBOLIC_TRANGE = ("vertex_conditions", "solve_T_conditions", "SymbolicTRange")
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
    *_SYMBOLIC,
    *_SYMBOLIC_TRANGE,
    *_PLOTTING,
]
