"""``kharitonov-check --worst-case``: the worst case in frequency over the family, as text or JSON.

Kept apart from :mod:`kharitonov_ude.cli._cli` so the plain check imports none of it.
"""

from __future__ import annotations

import json
import math

from ..families._kinds import require_analysis


def _num(x) -> str:
    if x is None:
        return "none"
    return "inf" if math.isinf(x) else f"{x:.6g}"


def report(spec):
    """``(dict for JSON, text)`` of the worst case of a spec's UDE design or interval-plant loop."""
    from ..analysis._worstcase import worst_case

    require_analysis("--worst-case", spec.target, "worst_case")  # names what the spec holds instead
    result = worst_case(spec.target)
    out = result.to_dict()
    if spec.kind == "ude":
        d = spec.design
        lines = [f"{spec.name}: worst case in frequency over the family, T = {d.T:g}, k = {list(d.k)}"]
        if not out["robustly_stable"]:
            lines.append("  disturbance peak  inf: the family is not robustly stable")
        else:
            member = out["disturbance_member"] or {}
            lines.append(f"  disturbance peak  max |Y/D(jw)| = {_num(out['disturbance_peak'])} at w = "
                         f"{_num(out['disturbance_frequency'])} rad/s (certified within "
                         f"{_num(out['disturbance_upper_bound'])}); Y/D = r (Df - Nf) / Pc for P Y = b U + D")
            if member:
                lines.append(f"                    worst member: P = {member.get('p')}, r = b0/b = {_num(member.get('r'))}")
        return out, "\n".join(lines)
    lines = [f"{spec.name}: worst case in frequency over the family (fixed controller, interval plant)"]
    if not out["robustly_stable"]:
        lines.append("  not robustly stable: the peaks are infinite, no gain or phase margin")
        return out, "\n".join(lines)
    lines.append(f"  sensitivity peak       max |1/(1 + C G)| = {_num(out['sensitivity_peak'])} at w = "
                 f"{_num(out.get('sensitivity_frequency'))} rad/s")
    lines.append(f"  complementary peak     max |C G/(1 + C G)| = {_num(out['complementary_peak'])} at w = "
                 f"{_num(out.get('complementary_frequency'))} rad/s")
    lo, hi = out["gain_margin_lower"], out["gain_margin_upper"]
    lines.append(f"  gain margins           the controller gain may be scaled by k in "
                 f"({_num(lo) if lo is not None else '0'}, {_num(hi) if hi is not None else 'inf'}) "
                 "for every member (exact, 32 GKT segments)")
    pm = out["phase_margin"]
    lines.append(f"  phase margin           {_num(pm)} degrees, the smallest over the family (an estimate: exact "
                 "per frequency, refined over frequency)" if pm is not None else
                 "  phase margin           none: no member's |C G| crosses 1")
    return out, "\n".join(lines)


def run(spec, args, prog: str) -> int:
    """Print the worst case; 0 when computed (robustly stable or not: the figures say)."""
    out, text = report(spec)
    print(json.dumps(out, indent=2) if args.json else text)
    return 0
