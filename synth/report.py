"""Text reports for people: short, aligned, the verdict first."""
from __future__ import annotations

from .analysis import Analysis
from .combinatorics import label
from .exact import fmt


def _set(S) -> str:
    return "{" + ",".join(str(i + 1) for i in S) + "}"


def _vec(v) -> str:
    return "(" + ", ".join(fmt(q) for q in v) + ")"


def verdict(a: Analysis) -> str:
    if not a.controllable:
        return "NOT controllable"
    k = a.fault_tolerance
    if k == 0:
        return "controllable, not fault tolerant (some single broken tendon is fatal)"
    return f"controllable, {k}-fault tolerant (survives any {k} broken tendon{'s' if k > 1 else ''})"


def check_text(a: Analysis, show_minors: bool = True, max_fatal: int = 12) -> str:
    n, m = a.dof, a.tendons
    L = []
    title = a.design.name if a.design is not None and a.design.name else f"{n} joints, {m} tendons"
    L.append(f"{title}")
    row = lambda k, v: L.append(f"  {k:<18} {v}")  # noqa: E731
    row("verdict", verdict(a))
    row("rank", f"{a.rank} of {n}")
    if a.positive_null_vector is not None:
        row("certificate", f"Bξ = 0 with ξ > 0: ξ = {_vec(a.positive_null_vector)}  [checked exactly]")
    elif a.witness is not None:
        row("certificate", f"torque d = {_vec(a.witness)} is never produced: dᵀb_j ≤ 0 for every tendon  "
                           "[checked exactly]")
    if a.controllable:
        fs = a.fatal_failures
        size = len(fs[0]) if fs else 0
        shown = " ".join(_set(S) for S in fs[:max_fatal]) + (" …" if len(fs) > max_fatal else "")
        what = "minimal fatal sets" if fs and len({len(S) for S in fs}) > 1 else f"{len(fs)} fatal set(s) of size {size}"
        row("fatal failures", f"{what}: {shown}" + ("" if a.fatal_complete else " (bounded by --limit)"))
    lim = a.limits
    row("capacity", f"radius {a.capacity_radius:.4g} with tensions in [{lim.tension_min:g}, {lim.tension_max:g}]")
    wf = a.capacity.worst_failure
    row("", f"after any {a.faults} failure(s): {a.fault_tolerant_capacity:.4g}"
            + (f" (worst: tendon(s) {_set(wf)} broken)" if wf else ""))
    if a.named_patterns:
        row("paper patterns", "   ".join(f"{k} {v}" for k, v in a.named_patterns.items()))
    pc = a.paper_criterion
    row("paper criterion", ("passes" if pc.passes else "fails") + f" ({pc.faults} failure(s); sufficient only)")
    L.append(f"    {'broken':<8} {'pivots':<10} {'positive N columns':<20} exact test")
    for c in pc.cases:
        pos = ",".join(str(j + 1) for j in c.positive_columns) or ("pivots singular" if c.pivot_sign == 0 else "none")
        ex = "controllable" if c.exact_ok else "NOT controllable"
        flag = "   <- paper more conservative" if (c.exact_ok and not c.passes) else ""
        L.append(f"    {_set(c.broken):<8} {_set(c.pivots):<10} {pos:<20} {ex}{flag}")
    if show_minors:
        sg = {1: "+", -1: "-", 0: "0"}
        items = [f"D{lab}{sg[s]}" for lab, s in a.minor_signs.items()]
        if len(items) <= 60:
            L.append("  minor signs")
            for i in range(0, len(items), 10):
                L.append("    " + " ".join(f"{t:<7}" for t in items[i:i + 10]).rstrip())
        else:
            vals = list(a.minor_signs.values())
            L.append(f"  minor signs        {len(items)} minors: {vals.count(1)} +, {vals.count(-1)} -, "
                     f"{vals.count(0)} zero (all of them with --json)")
    if a.minors.recomputed:
        L.append(f"  ({a.minors.recomputed} minor(s) near zero decided again in exact arithmetic)")
    return "\n".join(L)
