"""Pictures of a design: stability regions, T_max maps, value sets, root clouds, the CLI's figure.

Every picture comes as a pair: a *data* function that returns the arrays drawn (a frozen result
with ``to_dict()``; numpy only, no matplotlib) and a *drawing* function that takes ``ax=None``
(default: the current Axes), draws, and returns the Axes; it never calls ``show()``.  A drawing
function accepts either the data function's arguments or its result, so one computation can be
drawn twice.  matplotlib is imported by the drawing functions only; this package is itself
imported lazily by ``kharitonov_ude.__getattr__``.  Coefficients are lowest power first.

Modules: ``_common`` (shared checks, labels, colours), ``_geometry`` (value sets as polygons),
``_regions`` (stability region), ``_tmax`` (T_max map), ``_valuesets`` (value sets),
``_rootcloud`` (root cloud), ``_envelopes`` (robust Bode envelope, Nyquist band, disturbance
envelope), ``_figure`` (the CLI's figure, validated atomic saving).  Private: only the names exported by
:mod:`kharitonov_ude` are public.
"""

from ._envelopes import (
    BodeEnvelope,
    DisturbanceBand,
    NyquistBand,
    bode_envelope_data,
    disturbance_envelope_data,
    nyquist_band_data,
    plot_bode_envelope,
    plot_disturbance_envelope,
    plot_nyquist_band,
)
from ._figure import check_figure, check_plot_path, save_figure
from ._regions import StabilityRegion, plot_stability_region, stability_region_data
from ._rootcloud import RootCloud, plot_root_cloud, root_cloud_data
from ._tmax import TmaxMap, plot_tmax_map, tmax_map_data
from ._valuesets import (
    RECTANGLE_ORDER,
    ValueSets,
    frequency_sweep,
    plot_value_sets,
    value_set_data,
)

__all__ = [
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
    "RECTANGLE_ORDER",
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
    "check_figure",
    "check_plot_path",
    "save_figure",
]
