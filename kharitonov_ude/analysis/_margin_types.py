"""The result of :func:`kharitonov_ude.margins`, in a module of its own below both the margins of the box
kinds (``_margins``) and those of a family in named parameters (``_parametric_check``), so that each builds it
without importing the other."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Margins"]


@dataclass(frozen=True)
class Margins:
    """Robustness margins of a design with fixed ``k`` and ``T``.

    Attributes
    ----------
    decay_rate : float
        Largest ``alpha`` with every root of every member at ``Re <= -alpha``
        (to 1e-8 relative, on the safe side); negative if not robustly stable.
    box_scaling : float or None
        Largest ``rho`` for which the box scaled about its centre stays
        robustly stable; ``None`` when unbounded.
    decay_limit_kind : str
        ``"vertex"`` when a corner of the box sets the decay rate, ``"edge"``
        when the slowest member lies inside an edge.
    decay_limits : tuple
        The limiting corners ``f`` or edges ``(f_start, f_end)``.
    box_limiting : tuple of str
        The vertex polynomials (``P11`` ...) that become unstable at ``box_scaling``.
    box_scaling_exact : sympy number or None
        With ``exact=True``.
    T, k : the design's filter constant and gains.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> ku.margins(ku.example("first-order").with_T(0.5)).to_dict()
    {'decay_rate': 0.49999999..., 'box_scaling': 2.33333333...}
    """

    decay_rate: float
    box_scaling: float | None
    decay_limit_kind: str
    decay_limits: tuple
    box_limiting: tuple[str, ...]
    box_scaling_exact: object = None
    T: float | None = None
    k: tuple[float, ...] = ()
    damping_ratio: float | None = None
    damping_limit: dict | None = None
    spectral_radius: float | None = None
    spectral_limit: dict | None = None

    def to_dict(self, detail: bool = False) -> dict:
        """JSON form: ``decay_rate``, ``box_scaling`` (number or null) and
        ``damping_ratio`` (continuous time) or ``spectral_radius`` (discrete
        time); with ``detail`` also what limits each."""
        bs = None if self.box_scaling is None or math.isinf(self.box_scaling) else self.box_scaling
        out = {"decay_rate": self.decay_rate, "box_scaling": bs}
        if self.spectral_radius is not None:
            out["spectral_radius"] = self.spectral_radius
        else:
            out["damping_ratio"] = self.damping_ratio
        if detail:
            if self.damping_limit is not None:
                out["damping_limit"] = self.damping_limit
            if self.spectral_limit is not None:
                out["spectral_limit"] = self.spectral_limit
        if detail and self.decay_rate is not None:
            if self.decay_limit_kind == "vertex":
                limits = [list(f) for f in self.decay_limits]
            else:
                limits = [[list(a), list(b)] for a, b in self.decay_limits]
            out["decay_limit"] = {"kind": self.decay_limit_kind, "f": limits}
            out["box_limiting"] = list(self.box_limiting)
            if self.box_scaling_exact is not None:
                out["box_scaling_exact"] = str(self.box_scaling_exact)
        return out
