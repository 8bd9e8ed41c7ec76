"""Text of a force analysis (``synth check ... --site``, or a design file with a [forces] table).

Every number that backs a guarantee (a volume, a fraction that remains, a ball radius, a force
along a direction) is rounded down to 4 significant digits.
"""
from __future__ import annotations

from fractions import Fraction

from synth.forces.analyse import ForceAnalysis
from synth.numfmt import fmt_down


def _g(x: float) -> str:
    return fmt_down(x)


def _pct(x: float) -> str:
    return fmt_down(100 * Fraction(x)) + " %"      # 100·x exactly: a float product may round up


def force_lines(fa: ForceAnalysis, axes=("x", "y", "z"), unit: str = "N", limit_sources=()) -> list[str]:
    """The report's lines for one posture (without the model/posture header)."""
    d = fa.dim
    ax = tuple(axes)[:d]
    vu = f"{unit}^{d}" if d > 1 else unit
    rows: list[str] = []

    def row(label: str, text: str) -> None:
        rows.append(f"  {label:<16} {text}")

    names = fa.tendon_names or tuple(str(j + 1) for j in range(fa.B.shape[1]))
    row("force", f"{d}-D ({', '.join(ax)}), in the model's units ({unit} for SI lengths and forces)")
    if limit_sources:
        srcs = list(limit_sources)
        row("limits", f"{fa.limits_source or 'tension limits'}, per element:")
        for nm, lo, hi, s in zip(names, fa.tension_min, fa.tension_max, srcs):
            rows.append(f"  {'':<16}   {nm:<10} [{lo:g}, {hi:g}]  {s}")
    else:
        lo, hi = fa.tension_min, fa.tension_max
        same = (lo == lo[0]).all() and (hi == hi[0]).all()
        row("limits", f"tensions in [{lo[0]:g}, {hi[0]:g}]" if same else
            "per tendon: " + ", ".join(f"{nm} [{a:g}, {b:g}]" for nm, a, b in zip(names, lo, hi)))

    def radius_text(s, key) -> str:
        c = fa.checks.get(key)
        r = s.radius if c is None else min(s.radius, c.radius_lower)
        if s.empty:
            return "no force at all"
        if r > 0:
            return f"ball inside radius {_g(r)} {unit}"
        if r == 0:
            return "ball inside radius 0 (the origin is on the boundary: some direction gets no force)"
        return f"origin outside by {_g(-r)} {unit} (no force in some directions)"

    i = fa.intact
    row("intact", f"volume {_g(i.volume)} {vu}; {radius_text(i, 'intact')}")
    if fa.after:
        k = fa.faults
        row(f"after {k} loss" + ("es" if k > 1 else ""), "volume that remains (% of intact), ball inside:")
        for L, s in fa.after.items():
            flat = " (flat: no volume)" if s.flat and not s.empty else ""
            rows.append(f"  {'':<16}   {fa.name(L):<14} {_pct(fa.fraction(s)):>10}{flat}  "
                        f"{radius_text(s, L)}")
        w = fa.worst_loss
        row("worst loss", f"{fa.name(w)}: {_pct(fa.fraction(fa.after[w]))} of the intact volume remains")
        wr = fa.worst_loss_radius
        if wr != w:
            row("", f"smallest ball after losing {fa.name(wr)}: {radius_text(fa.after[wr], wr)}")
    r = fa.robust
    flat = " (flat or empty: no volume)" if r.flat else ""
    row(f"robust to {fa.faults}", f"volume {_g(r.volume)} {vu}{flat} = {_pct(fa.robust_fraction)} of intact "
        f"(sure after any loss of at most {fa.faults}); {radius_text(r, 'robust')}")
    if fa.direction is not None:
        dv = fa.direction
        u = ", ".join(f"{x:.4g}" for x in dv.direction)
        if dv.value is None:
            row("direction", f"({u}): no force along it at all")
        else:
            worst = min(fa.direction_robust, key=lambda p: (-1 if p[1].lower is None else p[1].lower))
            wl = worst[1].lower
            row("direction", f"({u}): up to {_g(dv.lower)} {unit} intact; "
                + (f"{_g(wl)} {unit} sure after any loss (worst: {fa.name(worst[0])})" if wl is not None
                   else f"none after losing {fa.name(worst[0])}"))
    nl = sum(c.lps for c in fa.checks.values())
    if fa.checks:
        row("verified" if fa.verified else "NOT verified",
            "every set: its vertices balanced by tensions within limits (LP, residual ≤ 1e-8 of the torques), "
            f"every facet of their hull valid for the set (a parallel halfspace's certificate, else an LP; {nl} LPs)"
            + ("; the directional maxima by tensions and a dual bound" if fa.direction is not None else ""))
    else:
        row("verified", "not checked (verify=False)")
    return rows
