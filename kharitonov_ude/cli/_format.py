"""Number and polynomial formatting shared by the text reports of ``kharitonov-check``.

Six significant digits throughout; the JSON output keeps full precision.
"""

from __future__ import annotations

import math

from ..families._kinds import counted

__all__ = ["format_number", "format_real_part", "format_vector", "format_poly", "segment_lines", "STABLE_BECAUSE",
           "stable_because", "stability_word"]


def format_number(x) -> str:
    """``x`` to six significant digits.

    Examples
    --------
    >>> format_number(0.1234567), format_number(2500)
    ('0.123457', '2500')
    """
    return f"{float(x):.6g}"


def format_real_part(x: float) -> str:
    """A largest real part as the verdict table shows it: six digits, and the float next to 0 made readable.

    ``max_real_part`` agrees with the exact verdict, so a root closer to the axis than float accuracy is
    reported as the smallest float on the correct side (``+-5e-324``); that is shown as ``-0 (tiny)`` or
    ``+0 (tiny)``.

    Examples
    --------
    >>> format_real_part(-4.764623235), format_real_part(-5e-324), format_real_part(5e-324)
    ('-4.76462', '-0 (tiny)', '+0 (tiny)')
    """
    if abs(x) == math.ulp(0.0):
        return "-0 (tiny)" if x < 0 else "+0 (tiny)"
    return f"{x:.6g}"


def format_vector(values) -> str:
    """``[a, b, ...]`` with six significant digits each.

    Examples
    --------
    >>> format_vector([1, 0.5, 1 / 3])
    '[1, 0.5, 0.333333]'
    """
    return "[" + ", ".join(format_number(c) for c in values) + "]"


def format_poly(coeffs) -> str:
    """A polynomial (coefficients lowest power first) in textbook notation, six significant digits.

    Examples
    --------
    >>> format_poly([25, 10.125, 1.05, 0.0055])
    '0.0055 s^3 + 1.05 s^2 + 10.125 s + 25'
    """
    from ..families._parametric import format_polynomial

    return format_polynomial([float(c) for c in coeffs], digits=6)


#: Why a family is robustly stable, by the method of its exact test set (the verdict line's reason).
STABLE_BECAUSE = {"vertices": "all vertex polynomials are Hurwitz", "segments": "every segment is Hurwitz",
                  "edges": "every edge is Hurwitz"}


def stability_word(domain: str) -> str:
    """``"Hurwitz"`` for a continuous family, ``"Schur stable"`` for a discrete one (roots in ``|z| < 1``).

    Examples
    --------
    >>> stability_word("continuous"), stability_word("discrete")
    ('Hurwitz', 'Schur stable')
    """
    return "Schur stable" if domain == "discrete" else "Hurwitz"


def stable_because(method: str, domain: str = "continuous") -> str | None:
    """Why a family is robustly stable, by the method of its test set, in the words of its domain.

    Examples
    --------
    >>> stable_because("edges"), stable_because("edges", "discrete")
    ('every edge is Hurwitz', 'every edge is Schur stable')
    """
    what = STABLE_BECAUSE.get(method)
    return None if what is None else what.replace("Hurwitz", stability_word(domain))


def segment_lines(segments, ends, domain: str = "continuous") -> list[str]:
    """The verdict table's lines on the segments tested: how many failed, and the first ten failing ones,
    each shown by ``ends(segment)`` (its end polynomials, or its end members).

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> segs = [S(name="a", hurwitz=True), S(name="b", hurwitz=False, start=(1, 1), end=(2, 1))]
    >>> segment_lines(segs, lambda sg: f"{format_poly(sg.start)} -- {format_poly(sg.end)}")
    ['2 segments tested exactly, 1 not Hurwitz:', '  b: s + 1 -- s + 2']
    >>> segment_lines(segs[1:], lambda sg: "", "discrete")[0]
    '1 segment tested exactly, 1 not Schur stable:'
    """
    failing = [sg for sg in segments if not sg.hurwitz]
    lines = [f"{counted(len(segments), 'segment')} tested exactly, {len(failing)} not {stability_word(domain)}"
             + (":" if failing else "")]
    lines += [f"  {sg.name}: {ends(sg)}" for sg in failing[:10]]
    if len(failing) > 10:
        lines.append(f"  ... and {len(failing) - 10} more")
    return lines
