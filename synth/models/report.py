"""Text reports of model checks: the model's names, the posture, what was left out, the verdict."""
from __future__ import annotations

from fractions import Fraction

from synth.numfmt import fmt_down, fmt_up
from synth.signs.exact import fmt


def _toward_zero(v: float) -> str:
    """A largest torque (either sign) as printed: rounded towards 0, so never more than can be produced."""
    return "+" + fmt_down(v + 0.0) if v >= 0 else fmt_up(v)


def _percent(k: int, total: int, bad: bool) -> str:
    """k of total postures as a percentage to 0.1: rounded up for a bad outcome, down for a good one."""
    return (fmt_up if bad else fmt_down)(Fraction(100 * k, total), decimals=1) + "%"


def _named_vec(names, v, k: int = 8) -> str:
    if max(len(fmt(q)) for q in v) <= 12:
        parts = [f"{nm} {fmt(q)}" for nm, q in zip(names, v)]
    else:
        parts = [f"{nm} {float(q):.4g}" for nm, q in zip(names, v)]
    nz = [p for p, q in zip(parts, v) if q != 0]
    if len(parts) > k:
        return ", ".join(nz[:k]) + (f", … ({len(nz)} nonzero; exact in --json)" if len(nz) > k else
                                    " (others 0)")
    return ", ".join(parts)


def _wrap(L, key, items, width=100):
    line, first = "", True
    for t in items:
        if line and len(line) + 2 + len(t) > width - 19:
            L.append(f"  {key if first else '':<16} {line}")
            line, first = t, False
        else:
            line = f"{line}  {t}" if line else t
    L.append(f"  {key if first else '':<16} {line}")


def lp_text(r, joint_names, tendon_names) -> list[str]:
    """Rows of the LP method's report."""
    from synth.report.text import _plural
    L = []
    row = lambda k, v: L.append(f"  {k:<16} {v}")
    n = r.dof
    if not r.controllable:
        row("verdict", "NOT controllable")
    elif r.fault_tolerance == 0:
        row("verdict", "controllable, not fault tolerant (some single broken tendon is fatal)")
    else:
        k = r.fault_tolerance
        row("verdict", f"controllable, {k}-fault tolerant (survives any {_plural(k, 'broken tendon')})")
    row("rank", f"{r.rank} of {n}")
    if r.positive_null_vector is not None:
        row("certificate", "ξ > 0 with Bξ = 0  [exact rationals checked; in --json]")
    if r.witness is not None:
        row("witness", f"torque d = ({_named_vec(joint_names, r.witness)}) is never produced: dᵀb_j ≤ 0 for "
                       "every tendon  [checked exactly]")
    if r.controllable:
        F = "{" + ",".join(tendon_names[j] for j in r.smallest_fatal) + "}"
        row("smallest fatal", f"{F}: {_plural(len(r.smallest_fatal), 'tendon')}")
        if r.fatal_witness is not None:
            row("", f"after it, d = ({_named_vec(joint_names, r.fatal_witness)}) is never produced  "
                    "[checked exactly]")
        how = {"trivial": "one tendon; the intact matrix is controllable (exact)",
               "exact": f"no fatal set of ≤ {len(r.smallest_fatal) - 1} tendons: one LP per failure set "
                        f"({r.lower_sets:,} sets), each made an exact certificate",
               "lp": f"no fatal set of ≤ {len(r.smallest_fatal) - 1} tendons: one LP per failure set "
                     f"({r.lower_sets:,} sets; {r.lower_unproved} of them by the float LP only)",
               "milp": "no smaller fatal set: rests on the MILP's optimality (too many sets for one LP each"
                       + ("" if r.complete else "; the time limit stopped the LPs") + ")"}[r.lower_bound]
        row("lower side", how)
    if r.joint_ranges:
        lim = r.limits
        row("joint torques", f"largest ± torque at each joint, others held at 0, tensions in "
                             f"{lim.describe()} (after the worst single failure)")
        w = max(len(s) for s in joint_names)
        for nm, jr in zip(joint_names, r.joint_ranges):
            def one(v, a, f):
                s = _toward_zero(v)
                if a is not None:
                    s += f" ({_toward_zero(a)} without {tendon_names[f]})" if f is not None else f" ({_toward_zero(a)})"
                return s
            L.append(f"    {nm:<{w}}  {one(jr.positive, jr.positive_after, jr.worst_positive)}   "
                     f"{one(jr.negative, jr.negative_after, jr.worst_negative)}")
    return L


def model_text(mc) -> str:
    """The report of ``synth check MODEL.xml``."""
    from synth.report.text import check_text
    tm = mc.model
    units = mc.units or tuple((j,) for j in mc.cols)
    merged = any(len(u) > 1 for u in units)
    head = f"{len(units)} tendons ({len(mc.cols)} pulling elements)" if merged else f"{len(mc.cols)} pulling elements"
    L = [f"{tm.path}: {len(mc.rows)} joints, {head}"]
    row = lambda k, v: L.append(f"  {k:<16} {v}")
    _wrap(L, "joints", list(mc.joint_names))
    items = []
    for nm, u in zip(mc.tendon_names, units):
        es = [tm.elements[j] for j in u]
        if len(es) > 1:
            items.append(f"{nm} ({len(es)} actuators: {', '.join(e.name for e in es)})")
        else:
            e = es[0]
            items.append(f"{e.name}" + (f" ({e.kind} on {e.tendon_name})" if e.tendon_name != e.name else f" ({e.kind})"))
    _wrap(L, "tendons", items)
    if mc.failure_unit == "tendon":
        shared = sum(len(u) > 1 for u in units)
        row("failure unit", "tendon: a broken tendon removes every actuator on it"
            + (f" ({shared} tendon{'s' if shared != 1 else ''} with several)" if shared else ""))
    else:
        by = {}
        for j in mc.cols:
            by.setdefault(tm.elements[j].tendon, []).append(j)
        shared = sum(len(v) > 1 for v in by.values())
        row("failure unit", "actuator: each actuator may be lost alone")
        if shared:
            row("", f"({shared} tendon{'s' if shared != 1 else ''} carry several: a broken tendon there loses "
                    "them all; --fail-unit tendon counts that)")
    where = f"keyframe {mc.keyframe}" if mc.keyframe else "qpos0 unless set"
    held = [k for k in mc.posture if k not in mc.joint_names]
    shown = [f"{k}={v:.4g}" for k, v in mc.posture.items() if k in mc.joint_names or v != 0]
    hidden = len(mc.posture) - len(shown)
    if not held:
        tail = ")"
    elif len(held) <= 6:
        tail = f"; held: {', '.join(held)})"
    else:
        tail = f"; {len(held)} other joints held" + (", at 0 unless shown)" if hidden else ")")
    _wrap(L, "posture", shown + [f"({where}{tail}"])
    if tm.left_out:
        _wrap(L, "left out", [f"{x.what} {x.name}: {x.reason};" for x in tm.left_out])
    for note in mc.notes:
        row("note", note)
    row("method", "exact hyperplane test" if mc.method == "exact" else
        "LP/MILP (HiGHS), every verdict re-proved with exact rationals")
    if mc.method == "exact":
        body = check_text(mc.analysis, show_minors=False).splitlines()[1:]
        cut = next((k for k, s in enumerate(body) if s.startswith("  paper")), len(body))
        body = body[:cut]              # the paper's patterns and criterion are about designs, not models
        body = _precision_rows(mc, body)
    else:
        body = lp_text(mc.analysis, mc.joint_names, mc.tendon_names)
        body.append(f"  {'precision':<16} decided for MuJoCo's float64 values as read (short decimals within "
                    "the model's precision); minor signs at the precision are assessed by the exact method")
    if mc.failure_unit == "actuator":
        body = [_actuator_words(s) for s in body]
    L += body
    if mc.workspace is not None:
        L += workspace_text(mc.workspace)
    return "\n".join(L)


def _actuator_words(s: str) -> str:
    """A report line in the words of the actuator failure unit."""
    for a, b in (("broken tendons", "lost actuators"), ("broken tendon", "lost actuator"),
                 (" broken)", " lost)"), ("tendons:", "actuators:"), (" tendon:", " actuator:"),
                 ("for every tendon", "for every actuator")):
        s = s.replace(a, b)
    return s


def _precision_rows(mc, body: list[str]) -> list[str]:
    """The verdict's lines with the model's precision: a ``precision`` row after the verdict, and for
    an undecided verdict the level range instead of the verdict and no "checked exactly" claim."""
    p = mc.precision
    if p is None:
        return body
    rel = f"{p.relative:.2g}"
    if p.status == "exact":
        text = (f"{p.words} (each minor's sign holds for every moment arm within {rel} of its column's "
                "largest)")
        if p.moved:
            text += f"; {p.moved} moment arm{'s' if p.moved != 1 else ''} read as short decimals within it"
    elif p.status == "short":
        k = len(p.short_read)
        text = (f"{p.words} ({p.moved} of {p.short_entries} moved, each by at most {rel} of its column's "
                f"largest): {k} minor{'s' if k != 1 else ''} zero or signed only so; MuJoCo's float64 alone "
                f"leaves {'them' if k != 1 else 'it'} undecided")
    else:
        lo, hi = p.level_range
        k = len(p.undecided)
        text = (f"{p.words}: {k} minor{'s' if k != 1 else ''} may take either sign within {rel} of "
                f"{'their columns’' if k != 1 else 'its columns’'} largest moment arms; the fault-tolerance "
                f"level is between {lo} and {hi} (-1: not controllable)")
    import textwrap
    prows = [f"  {'precision' if k == 0 else '':<16} {t}" for k, t in enumerate(textwrap.wrap(text, 80))]
    out = []
    for s in body:
        if s.startswith("  verdict") and p.status == "undecided":
            s = f"  {'verdict':<16} UNDECIDED at the model's precision (MuJoCo's values as read: {s[19:]})"
            out.append(s)
            out += prows
            continue
        if p.status == "undecided":
            s = s.replace("[checked exactly]", "[checked exactly for the values read only]")
            s = s.replace("[exact rationals checked; in --json]", "[exact for the values read only; in --json]")
        out.append(s)
        if s.startswith("  verdict") and p.status != "undecided":
            out += prows
    if p.status == "undecided" and p.undecided:
        names = mc.tendon_names
        shown = " ".join("D{" + ",".join(names[j] for j in S) + "}" for S in p.undecided[:6])
        out.append(f"  {'undecided':<16} {shown}" + (" …" if len(p.undecided) > 6 else ""))
    return out


def workspace_text(ws) -> list[str]:
    from synth.report.text import check_text
    L = [""]
    done = "" if ws.complete else f"  INCOMPLETE: stopped at the time limit after {ws.count} of {ws.requested}"
    L.append(f"workspace: {ws.count} postures over {', '.join(ws.sampled_joints)} ({ws.sampler}){done}")
    row = lambda k, v: L.append(f"  {k:<16} {v}")
    if not ws.count:
        row("", "no posture analysed")
        return L
    lv = {-1: "not controllable", 0: "level 0"}
    b = ws.batch
    counts = {int(k): int((b.levels == k).sum()) for k in sorted(set(b.levels.tolist()))}
    row("levels", "   ".join(f"{lv.get(k, f'level {k}')}: {_percent(c, ws.count, bad=k <= 0)}"
                             for k, c in counts.items()))
    pc = ws.precision_counts()
    if pc and (pc["undecided"] or pc["short"]):
        row("precision", f"{pc['undecided']} of {ws.count} postures undecided at the model's precision,")
        row("", f"{pc['short']} decided only by moment arms read as short decimals (levels above as read)")
    elif pc:
        row("precision", "every posture's level decided at the model's precision")
    lp = ws.extra.get("method") == "lp"
    if lp:
        row("capacity", "not computed per posture by the LP method (see the joint torques of the worst posture)")
    else:
        row("capacity", f"radius min {fmt_down(b.capacity.min())}, median "
                        f"{fmt_down(float(__import__('numpy').median(b.capacity)))};"
                        f" after any single failure min {fmt_down(b.ft_capacity.min())}")
    fatal = dict(zip(ws.tendon_names, (int(x) for x in b.single_fatal.sum(axis=0))))
    fr = sorted(fatal.items(), key=lambda kv: -kv[1])
    _wrap(L, "fatal alone", [f"{t} {_percent(c, ws.count, bad=True)}" for t, c in fr if c > 0]
          or ["no single loss is fatal anywhere"])
    row("worst posture", ", ".join(f"{k}={v:.4g}" for k, v in ws.worst_posture.items())
        + (f"  (level {int(b.levels[ws.worst])})" if lp else
           f"  (level {int(b.levels[ws.worst])}, fault-tolerant capacity {fmt_down(b.ft_capacity[ws.worst])})"))
    if ws.worst_analysis is not None and lp:
        L += ["    " + s for s in lp_text(ws.worst_analysis, ws.joint_names, ws.tendon_names)]
    elif ws.worst_analysis is not None:
        body = check_text(ws.worst_analysis, show_minors=False).splitlines()[1:]
        cut = next((k for k, s in enumerate(body) if s.startswith("  paper")), len(body))
        L += ["    " + s for s in body[:cut]]
    return L
