"""Performance figures of a design: the reference model's rate, the default
decay-rate requirement, and the family's smallest damping ratio.

The damping ratio here is an ESTIMATE (the exact engine,
``stability/_regions.smallest_damping_ratio``, is being written elsewhere; it
takes the same polytope corners and edges and can replace
:func:`polytope_damping_estimate` behind :func:`damping_ratio`).  By the edge
theorem (Bartlett, Hollot & Lin 1988) the damping sector holds the roots of
every member of a polytope of polynomials iff it holds those of every edge,
so the smallest damping ratio over the family is the smallest over its
edges: we sample each edge densely, take the roots (batched companion
eigenvalues) and refine around the worst samples on a zooming grid.  Sampling can only miss a
minimum, so the estimate is never below the true value by more than the
refinement leaves (it errs on the optimistic side).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..families._model import UDEDesign

__all__ = [
    "DampingRatio",
    "damping_ratio",
    "polytope_damping_estimate",
    "damping_of_rows",
    "reference_decay_rate",
    "default_alpha",
    "DEFAULT_ALPHA_FRACTION",
]

#: The default decay-rate requirement as a fraction of the reference model's (issue 12, item 4).
DEFAULT_ALPHA_FRACTION = 0.5

#: Total sampled members over all edges (the per-edge count adapts to it), and the per-edge bounds.
SAMPLE_BUDGET = 20000
EDGE_SAMPLES = (9, 129)


def reference_decay_rate(design: UDEDesign) -> float:
    """``min(-Re(roots of Pm))``: the decay rate of the reference model ``bm / Pm``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> reference_decay_rate(ku.example("servo"))      # Pm = (s + 5)^2
    5.0
    """
    pm = np.array(design.reference.pm, dtype=float)
    roots = np.roots(pm[::-1])
    return float(np.min(-roots.real)) + 0.0


def default_alpha(design: UDEDesign) -> float:
    """Half the reference model's decay rate (0 when ``Pm`` is not Hurwitz).

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> default_alpha(ku.example("servo")), default_alpha(ku.example("first-order"))
    (2.5, 0.5)
    """
    return max(0.0, DEFAULT_ALPHA_FRACTION * reference_decay_rate(design))


@dataclass(frozen=True)
class DampingRatio:
    """The smallest damping ratio ``-Re(s) / |s|`` of any root of any member.

    Attributes
    ----------
    value : float
        Negative or 0 when some member has a root in ``Re s >= 0``.
    certified : bool
        False: an estimate from sampled members (see the module notes).
    member : tuple of float
        The coefficients (lowest power first) of the worst member found.
    method : str
        How it was obtained.

    Examples
    --------
    >>> DampingRatio(0.5, False, (1.0, 1.0, 1.0), "estimate").to_dict()
    {'damping_ratio': 0.5, 'certified': False}
    """

    value: float
    certified: bool
    member: tuple
    method: str

    def to_dict(self) -> dict:
        return {"damping_ratio": self.value, "certified": self.certified}


def damping_of_rows(rows: np.ndarray) -> np.ndarray:
    """Smallest damping ratio of the roots of each row (lowest power first)."""
    from ..analysis._montecarlo import companion_roots

    with np.errstate(all="ignore"):
        lead = rows[:, -1:]
        rows = rows / np.where(lead != 0, lead, 1.0)
        roots = companion_roots(rows)
        mod = np.abs(roots)
        d = np.where(mod > 0, -roots.real / np.where(mod > 0, mod, 1.0), 0.0)
    out = np.min(d, axis=1)
    return np.where(np.all(np.isfinite(roots), axis=1), out, -np.inf)


def polytope_damping_estimate(corners, edges) -> tuple[float, np.ndarray]:
    """Estimated smallest damping ratio over the polytope with these corners
    (float rows, lowest power first) and edges (corner index pairs), and the
    worst member found.

    Examples
    --------
    ``s^2 + 2 z s + 1`` for ``z`` from 0.3 to 0.8: the corner ``z = 0.3`` limits it.

    >>> v, member = polytope_damping_estimate([[1, 0.6, 1], [1, 1.6, 1]], [(0, 1)])
    >>> round(v, 9), member.tolist()
    (0.3, [1.0, 0.6, 1.0])
    """
    C = np.asarray(corners, dtype=float)
    E = np.asarray(edges, dtype=int).reshape(-1, 2)
    values = damping_of_rows(C)
    best = int(np.argmin(values))
    worst, member = float(values[best]), C[best]
    if E.size == 0:
        return worst, member
    count = int(np.clip(SAMPLE_BUDGET // len(E), *EDGE_SAMPLES))
    lam = np.linspace(0.0, 1.0, count)[1:-1]
    P0, P1 = C[E[:, 0]], C[E[:, 1]]
    rows = P0[:, None, :] + lam[None, :, None] * (P1 - P0)[:, None, :]
    vals = damping_of_rows(rows.reshape(-1, C.shape[1])).reshape(len(E), -1)
    # refine on the few edges with the worst samples: zoom a 33-point grid around each one's worst
    # sample, all of them in one batch per round (the spacing shrinks 16-fold a round)
    h = 1.0 / (count - 1)
    top = np.argsort(vals.min(axis=1))[:4]
    centre = lam[np.argmin(vals[top], axis=1)]
    p0, d = P0[top], P1[top] - P0[top]
    offsets = np.linspace(-1.0, 1.0, 33)
    for _ in range(6):
        x = np.clip(centre[:, None] + h * offsets[None, :], 0.0, 1.0)
        rows = p0[:, None, :] + x[:, :, None] * d[:, None, :]
        v = damping_of_rows(rows.reshape(-1, C.shape[1])).reshape(len(top), -1)
        j = np.argmin(v, axis=1)
        centre = x[np.arange(len(top)), j]
        best_edge = int(np.argmin(v[np.arange(len(top)), j]))
        if v[best_edge, j[best_edge]] < worst:
            worst = float(v[best_edge, j[best_edge]])
            member = p0[best_edge] + centre[best_edge] * d[best_edge]
        h /= 16.0
    return worst, member


def damping_ratio(target) -> DampingRatio:
    """The smallest damping ratio over the family of ``target`` (a design needs its ``T``): an estimate.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> r = damping_ratio(ku.example("first-order").with_T(0.5))
    >>> round(r.value, 4), r.certified       # the member f = 2: 0.5 s^2 + 0.5 s + 1
    (0.3536, False)
    """
    from ..analysis._montecarlo import family_of

    family = family_of(target)
    poly = family.polytope()
    corners = np.array([[float(c) for c in p] for p in poly.corners])
    value, member = polytope_damping_estimate(corners, poly.edges)
    return DampingRatio(value + 0.0, False, tuple(float(c) for c in member),
                        "estimate: roots of the polytope's corners and of dense samples of its edges, refined")
