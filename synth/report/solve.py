"""The report ``synth solve`` prints: verdict first, then the matrix and its figures."""
from __future__ import annotations

import re
from fractions import Fraction
from typing import TYPE_CHECKING

from synth.criteria.named import pattern_name
from synth.numfmt import fmt_down, fmt_up, to_exact
from synth.signs import exact as X
from synth.signs.combinatorics import label

if TYPE_CHECKING:
    from synth.pipeline.solve import SolveResult

def solve_text(r: "SolveResult", written: str | None = None) -> str:
    """The report ``synth solve`` prints: verdict first, then the matrix and figures."""
    n, m = r.dof, r.tendons
    L = []
    row = lambda k, v: L.append(f"  {k:<17} {v}")  # noqa: E731
    if r.matrix is None:
        L.append(f"synth solve: {n} joints, {m} tendons, {r.faults} fault(s): NO DESIGN")
        row("reason", r.message)
        row("patterns", r.search)
        if r.classes:
            _class_table(r, L)
        return "\n".join(L)
    head = (f"{n} joints, {m} tendons: survives any {r.fault_tolerance} broken tendon"
            f"{'s' if r.fault_tolerance != 1 else ''}")
    L.append(head + ("   [verified exactly]" if r.verified else "   [NOT VERIFIED]"))
    row("criterion", r.criterion + ("" if r.method != "direct" else " (not used: direct optimisation)"))
    row("patterns", r.search)
    if r.pattern:
        sg = {1: "+", -1: "-"}
        name = pattern_name(r.pattern, n, m)
        items = [f"D{label(S, m)}{sg[s]}" for S, s in sorted(r.pattern.items())]
        shown = " ".join(items[:12]) + (f" … ({len(items)} minors)" if len(items) > 12 else "")
        row("pattern", (name + "  " if name else "") + shown)
    named = [f"{k} {v}" for k, v in r.named_patterns.items()]
    if named:
        row("paper patterns", "   ".join(named))
    L.append("  structure matrix (rows: joints, columns: tendons)")
    cells = [[short_entry(q) for q in rw] for rw in r.matrix]
    w = max(len(c) for rw in cells for c in rw)
    for rw in cells:
        L.append("      [ " + "  ".join(c.rjust(w) for c in rw) + " ]")
    if any(c.endswith("…") for rw in cells for c in rw):
        L.append(f"      (… : shown to {SHOWN_DIGITS} digits; -o and --json give every entry exactly)")
    lim = r.limits
    if r.minor_margin is None:
        pass                        # a composed design: its blocks' minors, not the whole's, were optimised
    elif r.pattern:
        row("minor margin", f"{fmt_down(r.minor_margin)}  (smallest |D_S| over the pattern's minors; asked >= {r.margin:.4g})")
    else:
        row("minor margin", f"{fmt_down(r.minor_margin)}  (smallest |D_S| over all minors; reported, NOT imposed: "
                            f"direct optimisation fixes no signs, so --margin {r.margin:.4g} is not a constraint"
                            + ("; this design is below it" if r.minor_margin < r.margin else "") + ")")
    row("capacity", f"radius {'' if getattr(r, 'capacity_exact', True) else '>= '}{fmt_down(r.capacity_radius)} with tensions in [{lim.tension_min:g}, {lim.tension_max:g}]")
    wf = r.worst_failure
    row("", f"after any {r.faults} failure(s): {'' if getattr(r, 'capacity_exact', True) else '>= '}"
        f"{fmt_down(r.fault_tolerant_capacity)}"
        + (f"  (worst: tendon(s) {','.join(str(i + 1) for i in wf)} broken)" if wf else ""))
    if getattr(r, "capacity_bound", None) is not None:
        row("upper bound", f"{fmt_up(r.capacity_bound)}: no design within these limits has more "
                           f"(gap {fmt_up(_gap(r))}; a mean-width bound, see docs/solve-quality.md)")
    row("limits", f"|b_ij| <= {lim.radius_max:g}" + (f", nonzero |b_ij| >= {lim.radius_min:g}" if lim.radius_min else "")
        + (f", routing {r.routing}" if r.routing else ""))
    for k, c in enumerate(r.checks):
        row("verified" if k == 0 else "", short_check(c))
    if len(r.classes) > 1:
        _class_table(r, L)
    if written:
        row("written", f"{written}  (read it back with: synth check {written})")
    row("time", f"{r.seconds:.2f} s (seed {r.seed})")
    return "\n".join(L)


def _gap(r: "SolveResult"):
    """Upper bound minus the capacity found, exactly (both are the floats held, so the difference is too)."""
    return to_exact(r.capacity_bound) - to_exact(r.fault_tolerant_capacity)


def _class_table(r: "SolveResult", L: list) -> None:
    screened = any(c.screen_capacity is not None for c in r.classes)
    L.append(f"  classes tried      {'#':>3}  {'pattern':<8} {'minors':>6}  {'status':<13} "
             + (f"{'screening':>9}  " if screened else "") + f"{'FT capacity':>11}  {'margin':>8}  {'time':>6}")
    best = max((c.fault_tolerant_capacity for c in r.classes if c.fault_tolerant_capacity is not None), default=None)
    for c in r.classes:
        cap = "" if c.fault_tolerant_capacity is None else fmt_down(c.fault_tolerant_capacity)
        mg = "" if c.minor_margin is None else fmt_down(c.minor_margin, 3)
        mark = "  <- best" if best is not None and c.fault_tolerant_capacity == best else ""
        sc = "" if c.screen_capacity is None else fmt_down(c.screen_capacity)
        if screened and not c.refined:
            cap = ""       # only screened: its short-run figure is in the screening column
        L.append(f"                     {c.index:>3}  {c.name or '-':<8} {c.minors:>6}  {c.status:<13} "
                 + (f"{sc:>9}  " if screened else "") + f"{cap:>11}  {mg:>8}  {c.seconds:>5.2f}s{mark}")


#: A vector of exact numbers in a check is shown as written when every entry has at most this many
#: characters (``(2, 2, 0)``, ``(1, -7/5)``), else as short decimals (the exact one is in --json).
SHORT_EXACT = 12
_EXACT_VECTOR = re.compile(r"\((-?\d+(?:/\d+)?(?:, -?\d+(?:/\d+)?)*)\)")


def short_check(text: str) -> str:
    """A verification statement for people: a vector of long exact rationals becomes "≈ (short decimals)".

    The statement itself (with every rational) stays in ``SolveResult.checks`` and ``--json``.

    >>> short_check("breaking [1, 2] is fatal: exact witness (2, 2, 0)")
    'breaking [1, 2] is fatal: exact witness (2, 2, 0)'
    >>> short_check("breaking [1, 2] is fatal: exact witness (-1347/2000000000000, 3/5)")
    'breaking [1, 2] is fatal: exact witness ≈ (-6.735e-10, 0.6) (exact rationals in --json)'
    """
    def one(mt: re.Match) -> str:
        parts = mt.group(1).split(", ")
        if max(len(p) for p in parts) <= SHORT_EXACT:
            return mt.group(0)
        return "≈ (" + ", ".join(f"{float(Fraction(p)):.4g}" for p in parts) + ") (exact rationals in --json)"
    return _EXACT_VECTOR.sub(one, text)


#: Significant digits of a matrix entry in the printed report (the design file and --json keep all).
SHOWN_DIGITS = 8


def short_entry(q: Fraction) -> str:
    """An entry as printed: exact when short, else SHOWN_DIGITS significant digits and "…"."""
    f = float(q)
    if Fraction(repr(f)) == q:
        s = repr(f)
        s = s[:-2] if s.endswith(".0") else s
    else:
        s = X.fmt(q)
    if len(s.lstrip("-").replace(".", "").lstrip("0")) > SHOWN_DIGITS:
        return f"{f:.{SHOWN_DIGITS}g}…"
    return s
