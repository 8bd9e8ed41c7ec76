"""Text reports for people: short, aligned, the verdict first.

>>> from synth import analyse
>>> print(check_text(analyse([[1, 0, -1], [0, 1, 0]]), show_minors=False))
2 joints, 3 tendons
  verdict          NOT controllable
  rank             2 of 2
  witness          torque d = (0, -1) is never produced: dᵀb_j ≤ 0 for every tendon  [checked exactly]
  capacity         radius 0 with tensions in [0, 1]
  paper criterion  fails for 3 of 3 single failures (the matrix itself is not controllable)
>>> print(check_text(analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]), show_minors=False))
2 joints, 5 tendons
  verdict          controllable, 1-fault tolerant (survives any 1 broken tendon)
  rank             2 of 2
  certificate      ξ = (1, 31/10, 1, 1, 21/10) > 0 with Bξ = 0  [checked exactly]
  fatal failures   5 sets of 2 tendons: {1,3} {1,4} {2,3} {2,5} {4,5}
  capacity         radius 0.5547 with tensions in [0, 1]
                   after any 1 failure: 0.05547 (worst: {1} broken)
  paper patterns   (10) yes   (11) no
  paper criterion  passes for all 5 single failures (sufficient only)
"""
from __future__ import annotations

from synth.analysis.analyse import Analysis
from synth.numfmt import fmt_down
from synth.signs.combinatorics import label
from synth.signs.exact import fmt


def _set(S) -> str:
    return "{" + ",".join(str(i + 1) for i in S) + "}" if len(S) else "none"


def _named_set(S, names=()) -> str:
    """A tendon set by the design's tendon names when it has them, else by 1-based numbers."""
    return "{" + ",".join(names[i] for i in S) + "}" if names and len(S) else _set(S)


def _vec(v) -> str:
    return "(" + ", ".join(fmt(q) for q in v) + ")"


def _cert(v) -> tuple[str, str]:
    """An exact vector for the report: ("= (…)", "") or, when its rationals are long, ("≈ (…)", note)."""
    if max(len(fmt(q)) for q in v) <= 12:
        return f"= {_vec(v)}", "[checked exactly]"
    return "≈ (" + ", ".join(f"{float(q):.4g}" for q in v) + ")", "[exact rationals checked; in --json]"


def _plural(k: int, word: str) -> str:
    return f"{k} {word}" + ("" if k == 1 else "s")


def verdict(a: Analysis) -> str:
    """One line: controllable or not, and the fault-tolerance level."""
    if not a.controllable:
        return "NOT controllable"
    k = a.fault_tolerance
    if k == 0:
        return "controllable, not fault tolerant (some single broken tendon is fatal)"
    return f"controllable, {k}-fault tolerant (survives any {_plural(k, 'broken tendon')})"


def _failures(f: int) -> str:
    return {0: "no failure", 1: "single failures"}.get(f, f"failures of {f} tendons")


def check_text(a: Analysis, show_minors: bool = True, max_fatal: int = 12, max_cases: int = 8) -> str:
    """The ``synth check`` report: verdict, certificate, fatal sets, capacity, paper criterion, minors."""
    n, m = a.dof, a.tendons
    L = []
    tn = a.design.tendon_names if a.design is not None else ()
    title = a.design.name if a.design is not None and a.design.name else \
        f"{_plural(n, 'joint')}, {_plural(m, 'tendon')}"
    L.append(title)
    row = lambda k, v: L.append(f"  {k:<16} {v}")  # noqa: E731
    row("verdict", verdict(a))
    row("rank", f"{a.rank} of {n}")
    if a.positive_null_vector is not None:
        val, note = _cert(a.positive_null_vector)
        row("certificate", f"ξ {val} > 0 with Bξ = 0  {note}")
    elif a.witness is not None:
        val, note = _cert(a.witness)
        row("witness", f"torque d {val} is never produced: dᵀb_j ≤ 0 for every tendon  {note}")
        jn = a.design.joint_names if a.design is not None else ()
        if jn:
            row("", "d by joint: " + ", ".join(f"{nm} {fmt(q) if len(fmt(q)) <= 12 else f'{float(q):.4g}'}"
                                               for nm, q in zip(jn, a.witness)))
    if a.controllable:
        fs = a.fatal_failures
        if fs:
            sizes = sorted({len(S) for S in fs})
            shown = [_named_set(S, tn) for S in fs[:max_fatal]]
            if len(fs) > max_fatal:
                shown.append(f"… ({len(fs)} in all; --json lists them)")
            if not a.fatal_complete:
                shown.append("(stopped at --limit)")
            if len(sizes) > 1:
                what = f"{len(fs)} minimal sets of {sizes[0]}–{sizes[-1]} tendons:"
            else:
                what = f"{len(fs)} set{'s' if len(fs) != 1 else ''} of {_plural(sizes[0], 'tendon')}:"
            line, first = what, True
            for t in shown:
                if len(line) + 1 + len(t) > 80:
                    row("fatal failures" if first else "", line)
                    line, first = " " * 2 + t, False
                else:
                    line += " " + t
            row("fatal failures" if first else "", line)
    lim = a.limits
    row("capacity", f"radius {fmt_down(a.capacity_radius)} with tensions in {lim.describe()}")
    if a.faults and a.controllable:
        wf = a.capacity.worst_failure
        row("", f"after any {_plural(a.faults, 'failure')}: {fmt_down(a.fault_tolerant_capacity)}"
                + (f" (worst: {_named_set(wf, tn)} broken)" if wf else ""))
    if lim.radius_min > 0 or lim.radius_max is not None:
        bad = a.extra.get("radius_violations", [])
        rng = f"[{lim.radius_min:g}, {'∞' if lim.radius_max is None else f'{lim.radius_max:g}'}]"
        if not bad:
            row("moment arms", f"every nonzero |b_ij| within {rng}")
        else:
            shown = " ".join(f"b{i + 1},{j + 1} = {fmt(x)}" for i, j, x in bad[:6]) + (" …" if len(bad) > 6 else "")
            row("moment arms", f"{_plural(len(bad), 'entry')} outside {rng}: {shown}".replace("entrys", "entries"))
    if a.named_patterns:
        row("paper patterns", "   ".join(f"{k} {v}" for k, v in a.named_patterns.items()))
    pc = a.paper_criterion
    bad = [c for c in pc.cases if not c.passes]
    what = _failures(pc.faults)
    scope = "the intact matrix" if pc.faults == 0 else f"all {len(pc.cases)} {what}"
    if pc.passes:
        row("paper criterion", f"passes for {scope} (sufficient only)")
    elif not a.controllable:
        row("paper criterion", f"fails for {len(bad)} of {len(pc.cases)} {what} (the matrix itself is "
                               "not controllable)" if pc.faults else "fails (the matrix is not controllable)")
    elif pc.faults == 0:
        row("paper criterion", "fails for the intact matrix (the paper's test is sufficient only)")
    else:
        row("paper criterion", f"fails for {len(bad)} of {len(pc.cases)} {what} "
                               "(the paper's test is sufficient only)")
    if bad and a.controllable:
        w = max(len("broken"), *(len(_set(c.broken)) for c in bad[:max_cases]))
        wp = max(len("pivots"), *(len(_set(c.pivots)) for c in bad[:max_cases]))
        L.append(f"    {'broken':<{w}}  {'pivots':<{wp}}  {'why it fails':<30}  exact test")
        for c in bad[:max_cases]:
            why = (f"pivot minor D{label(c.pivots, m)} is zero" if c.pivot_sign == 0
                   else "no column of N is all positive")
            ex = "controllable  <- paper more conservative" if c.exact_ok else "NOT controllable"
            L.append(f"    {_set(c.broken):<{w}}  {_set(c.pivots):<{wp}}  {why:<30}  {ex}")
        if len(bad) > max_cases:
            L.append(f"    … {len(bad) - max_cases} more (all cases with N in --json)")
    if show_minors:
        sg = {1: ">0", -1: "<0", 0: "=0"}
        items = [f"D{lab}{sg[s]}" for lab, s in a.minor_signs.items()]
        if len(items) <= 60:
            width = max(len(t) for t in items) + 1
            per = max(1, (100 - 19) // width)
            for i in range(0, len(items), per):
                row("minor signs" if i == 0 else "", " ".join(f"{t:<{width}}" for t in items[i:i + per]).rstrip())
        else:
            vals = a.minors.signs
            row("minor signs", f"{len(items)} minors: {int((vals > 0).sum())} +, {int((vals < 0).sum())} -, "
                               f"{int((vals == 0).sum())} zero (each one with --json)")
        if a.minors.recomputed:
            row("", f"({a.minors.recomputed} near or at zero, decided again in exact arithmetic)")
    return "\n".join(L)
