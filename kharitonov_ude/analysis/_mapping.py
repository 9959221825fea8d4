"""Robust Hurwitz stability of a multilinear (or polynomial) family over a parameter box.

The mapping theorem (Zadeh & Desoer 1963; de Gaston & Safonov, IEEE TAC
33(2):156-171, 1988): when every coefficient of ``p(s, q)`` is affine in each
``q_j`` separately, ``p(s0, Q)`` lies in the convex hull of the vertex images
``p(s0, v)`` for every ``s0``.  So if the polytope ``conv{p(., v)}`` is
Hurwitz (its vertex leading coefficients of one strict sign, and every
segment between two vertex polynomials Hurwitz: the pairs contain its edges,
edge theorem) the family is.  The hull overestimates the value set less and
less as the box shrinks, so the box is bisected until every sub-box is
certified or a member is found unstable: per box (the note
``families-math.md`` section 4)

1. the exact Hurwitz test on the ``2^d`` vertices (a failure is a counterexample);
2. the exact segment test on all vertex pairs (all pass: certified);
3. the exact test at the centre (a failure is a counterexample);
4. otherwise bisect the widest coordinate (relative to the given box).

Float tests decide first (:func:`hurwitz_float_verdicts`, :func:`bialas_float`
on coefficients computed exactly and rounded once); whatever they are not
confident about is decided exactly on integers.

Polynomial dependence (``J^2``) is reduced to multilinear by giving a
parameter of power ``k`` ``k`` copies over the same interval
(``J^2 -> J_1 J_2``): the value set only grows, so a certificate stays valid.
Boxes are always boxes of the original parameters; their counterexamples are
vertices or centres, i.e. members of the original family, and each is checked
again exactly on the original polynomial before it is reported.

Degree invariance is required: the leading coefficient must keep a strict
sign over the box (for multilinear dependence its extremes are at the
vertices; for polynomial dependence the duplicated box is subdivided).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._errors import SpecError
from .._validate import describe
from ..exact._poly import denominator_lcm
from ..families._parametric import ParametricPolynomial, multiply_terms, parametric_polynomial
from ..stability._oneparam import exact_number
from ..stability._routh import hurwitz_exact
from ..stability._segments import bialas_float, point_verdicts, segment_is_stable_exact

__all__ = [
    "MappingResult",
    "check_multilinear",
    "MAPPING_BUDGET",
    "MAX_MAPPING_DIMENSION",
    "check_mapping_dimension",
    "LEAD_BUDGET",
    "CHUNK_BOXES",
]

#: Default number of boxes examined before giving up (``robustly_stable = None``).
MAPPING_BUDGET = 20_000

#: Most box dimensions after duplication (each box tests ``2^D`` vertices and
#: ``2^(D-1) (2^D - 1)`` vertex pairs: 32 640 for D = 8).
MAX_MAPPING_DIMENSION = 8

#: Boxes spent on showing that the leading coefficient of a polynomial
#: (non-multilinear) family keeps its sign.
LEAD_BUDGET = 4096

#: Boxes per task when one subdivision level is spread over dask workers.
CHUNK_BOXES = 64


@dataclass(frozen=True)
class MappingResult:
    """Verdict of :func:`check_multilinear`.

    Attributes
    ----------
    robustly_stable : bool or None
        True: every member is Hurwitz (certified); False: ``counterexample``
        is an unstable member; None: the budget ran out first.
    counterexample : dict or None
        ``{name: value}`` of an unstable member, exact rationals.
    counterexample_coefficients : tuple of Fraction or None
        Its coefficients, lowest power first.
    certified_fraction : float
        Share of the box's volume certified (1.0 when robustly stable).
    boxes : int
        Boxes examined (up to and including the one that gave the counterexample).
    budget : int
        The most boxes that could have been examined.
    open_boxes : int
        Boxes neither certified nor examined when the budget ran out.
    dependence : str
        ``"box"``, ``"affine"``, ``"multilinear"`` or ``"polynomial"``.
    dimension : int
        Box dimensions after fixing degenerate ranges and duplicating powers.
    method : str
        ``"mapping"``.

    Examples
    --------
    >>> import kharitonov_ude as ku
    >>> p = ku.parse_polynomial("(s + q1)(s + q2)(s + 1) + 1/2", ("q1", "q2"))
    >>> r = ku.check_multilinear(p, {"q1": (1, 2), "q2": (1, 2)})
    >>> r.method, r.dependence, r.robustly_stable
    ('mapping', 'multilinear', True)
    """

    robustly_stable: bool | None
    counterexample: dict | None
    counterexample_coefficients: tuple | None
    certified_fraction: float
    boxes: int
    budget: int
    open_boxes: int = 0
    dependence: str = "multilinear"
    dimension: int = 0
    method: str = "mapping"

    def to_dict(self) -> dict:
        """JSON form; the counterexample as floats, with its exact values as strings."""
        cex = None
        if self.counterexample is not None:
            cex = {
                "parameters": {k: float(v) for k, v in self.counterexample.items()},
                "parameters_exact": {k: str(v) for k, v in self.counterexample.items()},
                "coefficients": [float(c) for c in self.counterexample_coefficients],
            }
        return {
            "robustly_stable": self.robustly_stable,
            "method": self.method,
            "dependence": self.dependence,
            "counterexample": cex,
            "certified_fraction": self.certified_fraction,
            "boxes": self.boxes,
            "budget": self.budget,
            "open_boxes": self.open_boxes,
            "dimension": self.dimension,
        }


# ----------------------------------------------------------------------------
# preparation: the integer tensor of the multilinear surrogate on [0, 1]^D
# ----------------------------------------------------------------------------


@dataclass
class _Family:
    """``p`` in normalised coordinates ``u`` (``q_j = lo_j + w_j u_j``, ``u_j`` in [0, 1]),
    duplicated to multilinear, with integer coefficients.  Picklable (dask)."""

    tensor: np.ndarray  # object ints, shape (2,)*D + (m+1,); axis a is copy a
    owner: tuple[int, ...]  # free variable of each copy axis
    d: int  # free variables
    diag: list[int] = field(default_factory=list)  # flat vertex indices of the original vertices

    @property
    def D(self) -> int:
        return len(self.owner)


def _binomial_terms(lo: Fraction, w: Fraction, e: int) -> dict[int, Fraction]:
    """``(lo + w u)^e`` as ``{power of u: coefficient}``."""
    terms = {i: math.comb(e, i) * lo ** (e - i) * w**i for i in range(e + 1)}
    return {i: v for i, v in terms.items() if v}


def _normalised_terms(poly: ParametricPolynomial, lo, hi, free: list[int]) -> dict:
    """Terms ``{(k, exps over free): value}`` of ``p`` with ``q_j = lo_j + (hi_j - lo_j) u_j``
    for the free ``j`` and ``q_j = lo_j`` for the others."""
    where = {j: i for i, j in enumerate(free)}
    out: dict = {}
    zero = (0,) * len(free)
    for (k, exps), c in poly.terms().items():
        acc = {(k, zero): c}
        for j, e in enumerate(exps):
            if not e:
                continue
            if j not in where:
                acc = {key: v * lo[j] ** e for key, v in acc.items()}
                continue
            factor = {}
            for i, v in _binomial_terms(lo[j], hi[j] - lo[j], e).items():
                ex = [0] * len(free)
                ex[where[j]] = i
                factor[(0, tuple(ex))] = v
            acc = multiply_terms(acc, factor)
        for key, v in acc.items():
            out[key] = out.get(key, Fraction(0)) + v
    return {key: v for key, v in out.items() if v}


def check_mapping_dimension(polynomial: ParametricPolynomial, free) -> None:
    """Refuse, before any expansion or corner enumeration, a polynomial whose free parameters
    ``free`` (indices into its names) make a box above :data:`MAX_MAPPING_DIMENSION` dimensions.

    Examples
    --------
    >>> from kharitonov_ude.spec._expr import parse_polynomial
    >>> names = tuple(f"p{i}" for i in range(30))
    >>> check_mapping_dimension(parse_polynomial("s^2 + " + "*".join(names) + "*s + 1", names), range(30))
    Traceback (most recent call last):
    ...
    kharitonov_ude._errors.SpecError: parameters: 30 uncertain parameters with powers [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1] make a 30-dimensional box; the mapping test handles at most 8 (2^D vertices and their pairs per box)
    """
    terms = polynomial.terms()
    _check_dimension([max([1] + [exps[j] for (_, exps) in terms]) for j in free])


def _check_dimension(powers: list[int]) -> None:
    """Refuse a surrogate box of more than MAX_MAPPING_DIMENSION dimensions (``sum powers``)."""
    D = sum(powers)
    if D > MAX_MAPPING_DIMENSION:
        raise SpecError(
            "parameters",
            f"{len(powers)} uncertain parameters with powers {powers} make a {D}-dimensional box; the mapping test "
            f"handles at most {MAX_MAPPING_DIMENSION} (2^D vertices and their pairs per box)",
        )


def _family(terms: dict, d: int, m: int, rows: tuple[int, ...] | None = None) -> _Family:
    """The multilinear surrogate: variable ``j`` of power ``k_j`` gets ``k_j`` copies,
    ``u_j^e -> u_(j,1) ... u_(j,e)``; coefficients scaled to integers."""
    powers = [1] * d
    for (_, exps) in terms:
        for j, e in enumerate(exps):
            powers[j] = max(powers[j], e)
    owner = tuple(j for j in range(d) for _ in range(powers[j]))
    first = [sum(powers[:j]) for j in range(d)]
    D = len(owner)
    _check_dimension(powers)
    keep = list(range(m + 1)) if rows is None else list(rows)
    den = denominator_lcm(terms.values())
    tensor = np.zeros((2,) * D + (len(keep),), dtype=object)  # Python ints: exact
    col = {k: i for i, k in enumerate(keep)}
    for (k, exps), v in terms.items():
        if k not in col:
            continue
        bits = [0] * D
        for j, e in enumerate(exps):
            for r in range(e):
                bits[first[j] + r] = 1
        tensor[tuple(bits) + (col[k],)] += int(v * den)
    diag = []
    for vbits in itertools.product((0, 1), repeat=d):
        flat = 0
        for a in range(D):
            flat = 2 * flat + vbits[owner[a]]
        diag.append(flat)
    return _Family(tensor, owner, d, diag)


def _vertices(fam: _Family, box) -> list[list[int]]:
    """Integer coefficient rows at the ``2^D`` vertices of the duplicated box (C order),
    all scaled by one positive integer."""
    V = fam.tensor
    for a, j in enumerate(fam.owner):
        num, level = box[j]
        den = 1 << level
        A = np.take(V, 0, axis=a)
        B = np.take(V, 1, axis=a)
        V = np.stack([den * A + num * B, den * A + (num + 1) * B], axis=a)
    return V.reshape(-1, V.shape[-1]).tolist()


def _centre(fam: _Family, box) -> list[int]:
    V = fam.tensor
    for j in reversed(fam.owner):  # contract the last copy axis first: axes keep their numbers
        num, level = box[j]
        V = (1 << (level + 1)) * np.take(V, 0, axis=len(V.shape) - 2) + (2 * num + 1) * np.take(V, 1, axis=len(V.shape) - 2)
    return list(V.reshape(-1))


def _floats(rows: list[list[int]]) -> tuple[np.ndarray, np.ndarray]:
    """Correctly rounded floats of integer rows (each scaled by a power of two when
    huge), and whether each row converted without underflow."""
    out = np.empty((len(rows), len(rows[0])))
    lossless = np.ones(len(rows), dtype=bool)
    for r, row in enumerate(rows):
        top = max(abs(c).bit_length() for c in row)
        shift = max(0, top - 1000)
        for i, c in enumerate(row):
            x = c / (1 << shift) if shift else float(c)
            if x == 0 and c != 0:
                lossless[r] = False
            out[r, i] = x
    return out, lossless


def _hurwitz_rows(rows: list[list[int]], F: np.ndarray, lossless: np.ndarray) -> np.ndarray:
    """Exact Hurwitz verdicts: float where confident, integers otherwise."""
    return point_verdicts(rows, floats=(F, lossless))


# ----------------------------------------------------------------------------
# one box
# ----------------------------------------------------------------------------


def _examine(fam: _Family, box) -> tuple:
    """``("certified",)``, ``("refuted", u)`` with ``u`` exact normalised coordinates, or ``("split",)``."""
    rows = _vertices(fam, box)
    F, lossless = _floats(rows)
    diag = fam.diag
    dv = _hurwitz_rows([rows[i] for i in diag], F[diag], lossless[diag])
    if not dv.all():
        k = int(np.flatnonzero(~dv)[0])
        bits = list(itertools.product((0, 1), repeat=fam.d))[k]
        return ("refuted", tuple(Fraction(box[j][0] + b, 1 << box[j][1]) for j, b in enumerate(bits)))
    certified = False
    hull_ok = True
    if fam.D > fam.d:  # off-diagonal vertices of the duplicated box: members of the hull only
        if any(r[-1] <= 0 for r in rows):
            hull_ok = False
        else:
            hull_ok = bool(_hurwitz_rows(rows, F, lossless).all())
    if hull_ok:
        m = len(rows[0]) - 1
        n = len(rows)
        if m <= 2 or n == 1:
            certified = True  # positive coefficients stay positive along segments
        else:
            i, j = np.triu_indices(n, 1)
            stable, sure = bialas_float(F[i], F[j])
            sure &= lossless[i] & lossless[j]
            if not (sure & ~stable).any():
                certified = True
                for t in np.flatnonzero(~sure):
                    if not segment_is_stable_exact([Fraction(c) for c in rows[i[t]]], [Fraction(c) for c in rows[j[t]]]):
                        certified = False
                        break
    if certified:
        return ("certified",)
    c = _centre(fam, box)
    Fc, lc = _floats([c])
    if not _hurwitz_rows([c], Fc, lc)[0]:
        return ("refuted", tuple(Fraction(2 * box[j][0] + 1, 1 << (box[j][1] + 1)) for j in range(fam.d)))
    return ("split",)


def _examine_chunk(fam: _Family, boxes: list) -> list:
    """Module level, so that dask workers can run it."""
    return [_examine(fam, box) for box in boxes]


def _split(box) -> tuple:
    j = min(range(len(box)), key=lambda i: (box[i][1], i))  # widest relative to the given box
    num, level = box[j]
    left = list(box)
    right = list(box)
    left[j] = (2 * num, level + 1)
    right[j] = (2 * num + 1, level + 1)
    return tuple(left), tuple(right)


# ----------------------------------------------------------------------------
# validation and degree invariance
# ----------------------------------------------------------------------------


def _bounds(poly: ParametricPolynomial, box) -> tuple[list[Fraction], list[Fraction], list[str]]:
    """Exact bounds in the order of ``poly.names``, and the names a counterexample shows."""
    names = poly.names
    if isinstance(box, Mapping):
        extra = [k for k in box if k not in names]
        if extra:
            raise SpecError("box", f"a range for {extra[0]!r}, which is not a parameter of the polynomial ({', '.join(names) or 'none'})")
        used = poly.parameter_degrees()
        missing = [n for n, e in zip(names, used) if n not in box and e]
        if missing:
            raise SpecError("box", f"missing a range [lo, hi] for {missing[0]!r}")
        pairs = [(n, box.get(n, (0, 0))) for n in names]  # a parameter that does not appear needs none
        shown = [n for n, e in zip(names, used) if e or n in box]
    elif isinstance(box, (str, bytes)) or not hasattr(box, "__len__"):
        raise SpecError("box", f"expected a mapping name -> [lo, hi], got {describe(box)}")
    else:
        if len(box) != len(names):
            raise SpecError("box", f"expected {len(names)} ranges ({', '.join(names)}), got {len(box)}")
        pairs = list(zip(names, box))
        shown = list(names)
    lo, hi = [], []
    for name, r in pairs:
        if isinstance(r, (str, bytes, Mapping)) or not hasattr(r, "__len__") or len(r) != 2:
            raise SpecError(f"box.{name}", f"expected a range [lo, hi], got {describe(r)}")
        a, b = exact_number(f"box.{name}[0]", r[0]), exact_number(f"box.{name}[1]", r[1])
        if a > b:
            raise SpecError(f"box.{name}", f"lower bound {float(a)!r} exceeds upper bound {float(b)!r}")
        lo.append(a)
        hi.append(b)
    return lo, hi, shown


def _lead_sign(lead: _Family, d: int, names: list[str], lo, hi, free) -> int:
    """The strict sign of the leading coefficient over the box, or SpecError."""

    def point(u) -> str:
        q = list(lo)
        for i, j in enumerate(free):
            q[j] = lo[j] + (hi[j] - lo[j]) * u[i]
        return ", ".join(f"{n} = {float(v):.6g}" for n, v in zip(names, q))

    root = tuple((0, 0) for _ in range(d))
    first = _vertices(lead, root)[lead.diag[0]][0]
    if first == 0:
        raise SpecError("polynomial", f"the leading coefficient vanishes at {point([Fraction(0)] * d)}: the degree must be the same for every member")
    sign = 1 if first > 0 else -1
    queue, spent = [root], 0
    while queue:
        box = queue.pop()
        spent += 1
        values = [r[0] for r in _vertices(lead, box)]
        if all(sign * v > 0 for v in values):
            continue
        samples = [(values[i], bits) for i, bits in zip(lead.diag, itertools.product((0, 1), repeat=d))]
        for v, bits in samples:
            if sign * v <= 0:
                u = [Fraction(box[j][0] + b, 1 << box[j][1]) for j, b in enumerate(bits)]
                raise SpecError(
                    "polynomial",
                    f"the leading coefficient {'vanishes' if v == 0 else 'changes sign'} at {point(u)}: "
                    "the degree must be the same for every member",
                )
        c = _centre(lead, box)[0]
        if sign * c <= 0:
            u = [Fraction(2 * box[j][0] + 1, 1 << (box[j][1] + 1)) for j in range(d)]
            raise SpecError(
                "polynomial",
                f"the leading coefficient {'vanishes' if c == 0 else 'changes sign'} at {point(u)}: "
                "the degree must be the same for every member",
            )
        if spent >= LEAD_BUDGET:
            raise SpecError(
                "polynomial",
                f"could not show in {LEAD_BUDGET} boxes that the leading coefficient keeps its sign over the box "
                "(the degree must be the same for every member)",
            )
        queue.extend(_split(box))
    return sign


# ----------------------------------------------------------------------------
# the test
# ----------------------------------------------------------------------------


def check_multilinear(polynomial: ParametricPolynomial, box, budget: int = MAPPING_BUDGET, dask=None) -> MappingResult:
    """Decide whether every member of ``polynomial`` over ``box`` is Hurwitz (mapping theorem).

    Parameters
    ----------
    polynomial : ParametricPolynomial
        Any dependence on the parameters (box, affine and multilinear are
        handled as multilinear; polynomial through duplicated parameters).
        The leading coefficient must keep a strict sign over the box.
    box : mapping name -> (lo, hi), or sequence of (lo, hi) in the order of ``polynomial.names``
        Exact: floats are taken as the rationals they represent.  ``lo == hi``
        fixes a parameter.
    budget : int
        Most boxes examined (default :data:`MAPPING_BUDGET`); when it runs
        out the verdict is ``None`` with the certified share of the box.
    dask : None, str or distributed.Client
        Examine the boxes of one subdivision level on dask (``"local"``, an
        address or a Client, see :func:`kharitonov_ude._parallel.map_chunks`);
        the answer is the same.

    Returns
    -------
    MappingResult

    Raises
    ------
    SpecError
        Not a ParametricPolynomial, a bad box, the zero polynomial, a
        leading coefficient that vanishes or changes sign on the box, more
        than :data:`MAX_MAPPING_DIMENSION` dimensions, a bad budget.

    Examples
    --------
    ``(s + q1)(s + q2)(s + 1) + 1/2`` (the note's value-set example): for ``q``
    in ``[1, 2]^2``, ``a2 a1 >= 9 > a0`` everywhere, and the test certifies it:

    >>> from kharitonov_ude.spec._expr import parse_polynomial
    >>> p = parse_polynomial("(s + q1)(s + q2)(s + 1) + 1/2", ("q1", "q2"))
    >>> r = check_multilinear(p, {"q1": (1, 2), "q2": (1, 2)})
    >>> r.robustly_stable, r.certified_fraction, r.boxes
    (True, 1.0, 1)

    On ``[0, 2]^2`` the corner ``q = (0, 0)``, ``s^3 + s^2 + 1/2``, is not Hurwitz:

    >>> r = check_multilinear(p, {"q1": (0, 2), "q2": (0, 2)})
    >>> r.robustly_stable, r.to_dict()["counterexample"]["parameters"]
    (False, {'q1': 0.0, 'q2': 0.0})
    """
    polynomial = parametric_polynomial("polynomial", polynomial)
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise SpecError("budget", f"expected a positive whole number of boxes, got {describe(budget)}")
    if polynomial.is_zero:
        raise SpecError("polynomial", "the zero polynomial has no roots to decide")
    names = list(polynomial.names)
    lo, hi, shown = _bounds(polynomial, box)
    used = polynomial.parameter_degrees()
    free = [j for j in range(len(names)) if lo[j] < hi[j] and used[j] > 0]
    d = len(free)
    m = polynomial.degree
    check_mapping_dimension(polynomial, free)  # before the expansion: a product of d parameters has 2^d terms
    terms = _normalised_terms(polynomial, lo, hi, free)
    dependence = polynomial.dependence
    lead = _family({key: v for key, v in terms.items() if key[0] == m}, d, m, rows=(m,))
    sign = _lead_sign(lead, d, names, lo, hi, free)
    if sign < 0:
        terms = {key: -v for key, v in terms.items()}
    fam = _family(terms, d, m)

    def member(u) -> tuple[dict, tuple]:
        q = list(lo)
        for i, j in enumerate(free):
            q[j] = lo[j] + (hi[j] - lo[j]) * u[i]
        return {n: v for n, v in zip(names, q) if n in shown}, polynomial.evaluate(q)

    level = [tuple((0, 0) for _ in range(d))]
    examined = 0
    certified = Fraction(0)
    from .._parallel import map_chunks

    while level:
        todo = level[: budget - examined]
        rest = len(level) - len(todo)
        if dask is None:
            outcomes = (_examine(fam, box) for box in todo)  # lazily: stop at the first refutation
        else:
            chunks = [(fam, todo[i : i + CHUNK_BOXES]) for i in range(0, len(todo), CHUNK_BOXES)]
            outcomes = [o for part in map_chunks(_examine_chunk, chunks, dask=dask) for o in part]
        nxt = []
        for box, outcome in zip(todo, outcomes):
            examined += 1
            if outcome[0] == "certified":
                certified += Fraction(1, 1 << sum(level_ for _, level_ in box))
            elif outcome[0] == "refuted":
                q, coeffs = member(outcome[1])
                if not hurwitz_exact(list(coeffs)):  # checked again on the original polynomial
                    return MappingResult(False, q, coeffs, float(certified), examined, budget, 0, dependence, fam.D)
                nxt.extend(_split(box))  # pragma: no cover - exact evaluation: cannot happen
            else:
                nxt.extend(_split(box))
        if rest or (nxt and examined >= budget):
            return MappingResult(None, None, None, float(certified), examined, budget, rest + len(nxt), dependence, fam.D)
        level = nxt
    return MappingResult(True, None, None, 1.0, examined, budget, 0, dependence, fam.D)
