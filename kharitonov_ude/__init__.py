"""kharitonov_ude: robust stability of UDE control loops for interval plants.

Implements Zhong, "Comments on 'A Time Delay Controller for Systems with
Uncertain Dynamics'": the uncertainty and disturbance estimator (UDE) and its
robust-stability theorem for LTI-SISO interval plants.  Coefficients are
always lowest power first (``c[i]`` multiplies ``s**i``).

Only the names in ``__all__`` are public.  The numeric core imports numpy
only; sympy, cvxpy and matplotlib are imported by the functions that need them.
"""

from ._errors import KharitonovError, KharitonovWarning, OutputError, SpecError, SpecTypeError
from .families._interval import IntervalPolynomial
from ._io import atomic_write_bytes, atomic_write_text
from .analysis._margins import Margins, box_scaling, decay_rate, decays_faster_than, margins, segment_is_stable
from .families._model import IntervalPlant, ReferenceModel, TransferFunction, UDEDesign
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
from .analysis._robust import RobustVerdict, VertexVerdict, check_design, check_interval_polynomial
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
from .analysis._trange import AdmissibleT, ParameterRange, admissible_T, common_parameter_range, parameter_range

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
        from .plotting import _plotting

        return getattr(_plotting, name)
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
    "check_figure",
    "save_figure",
)

__all__ = [
    "KharitonovError",
    "KharitonovWarning",
    "SpecError",
    "SpecTypeError",
    "OutputError",
    "IntervalPolynomial",
    "IntervalPlant",
    "ReferenceModel",
    "TransferFunction",
    "UDEDesign",
    "MonteCarloResult",
    "monte_carlo",
    "sample_members",
    "sample_roots",
    "companion_roots",
    "RobustVerdict",
    "VertexVerdict",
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
    "AdmissibleT",
    "admissible_T",
    "Margins",
    "margins",
    "decay_rate",
    "decays_faster_than",
    "box_scaling",
    "segment_is_stable",
    "atomic_write_bytes",
    "atomic_write_text",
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
