"""Regenerate the README's figures in this folder: ``python docs/images/make_images.py``.

* ``regions.png``: the robust and nominal stability region in (k2, T) and the exact T_max map over
  (k1, k2), for the paper's servo with a spring that may soften (k = 0, T = 20 ms);
* ``check_soft_servo.png``: what ``kharitonov-check soft50.toml --plot FILE`` writes for the same servo
  at T = 50 ms (not robustly stable);
* ``check_gkt_loop.png``, ``check_schur_interval.png``, ``check_servo_gain_filter.png``: ``--plot`` on
  ``examples/gkt-loop.toml``, ``schur-interval.toml`` and ``servo-gain-filter.toml`` (docs/families.md);
* ``loop_envelopes.png``: the robust Bode envelope and the Nyquist band of a PI loop around an interval
  plant; ``disturbance_envelope.png``: the disturbance-response envelope of ``servo-gain-filter.toml``.

``python docs/images/make_images.py NAME ...`` writes only the named figures (file names without
``.png``).

Look at both pictures before committing them.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))  # this checkout, not an installed copy

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import kharitonov_ude as ku  # noqa: E402
from kharitonov_ude.cli._cli import main  # noqa: E402

SOFT50 = """\
# The servo of the paper (section 4.2) with a spring that may soften, and a filter ten times slower.
[plant]
a = [0.0, 0.0]
f_lower = [-425.0, 0.0]
f_upper = [425.0, 25.0]
b = 2500.0

[reference]
am = [25.0, 10.0]
bm = 25.0

[controller]
k = [0.0, 0.0]
T = 0.05
"""


def regions(path: Path) -> None:
    soft = ku.UDEDesign(
        ku.IntervalPlant((0, 0), (-425, 0), (425, 25), 2500), ku.ReferenceModel((25, 10), 25), (0, 0), 0.02
    )
    fig = Figure(figsize=(14, 6), layout="constrained")
    left, right = fig.subplots(1, 2)
    ku.plot_stability_region(soft, "k2", "T", np.linspace(-20, 80, 141), np.geomspace(1e-3, 1, 141), ax=left)
    ku.plot_tmax_map(soft, "k1", "k2", np.linspace(-40, 300, 30), np.linspace(-10, 60, 30), ax=right)
    fig.savefig(path, dpi=80)


def check_soft_servo(path: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "soft50.toml"
        spec.write_text(SOFT50)
        status = main([str(spec), "--plot", str(path), "--force"])
    assert status == 1, status  # not robustly stable


EXAMPLES = HERE.parents[1] / "examples"


def check_example(name: str, status: int):
    def write(path: Path) -> None:
        assert main([str(EXAMPLES / f"{name}.toml"), "--plot", str(path), "--force"]) == status

    return write


def loop_envelopes(path: Path) -> None:
    loop = ku.IntervalPlantLoop([2, 1], [0, 1], [1], [2], [1, 2, 1], [1.5, 3, 1])  # as in docs/families.md
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1.1, 1])
    ku.plot_bode_envelope(loop, ax=left.subplots(2, 1, sharex=True))
    ku.plot_nyquist_band(loop, ax=right.subplots())
    fig.savefig(path, dpi=90)


def disturbance_envelope(path: Path) -> None:
    design = ku.load_spec(EXAMPLES / "servo-gain-filter.toml").design
    fig = Figure(figsize=(7, 5), layout="constrained")
    ku.plot_disturbance_envelope(design, ax=fig.subplots())
    fig.savefig(path, dpi=90)


FIGURES = {
    "regions": regions,
    "check_soft_servo": check_soft_servo,
    "check_gkt_loop": check_example("gkt-loop", 1),
    "check_schur_interval": check_example("schur-interval", 1),
    "check_servo_gain_filter": check_example("servo-gain-filter", 0),
    "loop_envelopes": loop_envelopes,
    "disturbance_envelope": disturbance_envelope,
}


if __name__ == "__main__":
    for name in sys.argv[1:] or FIGURES:
        FIGURES[name](HERE / f"{name}.png")
        print("wrote", HERE / f"{name}.png")
