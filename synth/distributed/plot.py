"""The sweep figure: best fault-tolerant capacity against the number of tendons, a line per (dof, faults).

Only rows that solve verified *and* the sweep re-checked exactly (``rechecked``
true) are drawn; "best" is the largest fault-tolerant capacity over the other
swept inputs (radius limit, criterion, …) at the same (dof, faults, tendons).
Sizes with no verified design are marked on the axis, so a gap is visible as
"no design" rather than hidden.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from synth.errors import InputError


@dataclass(frozen=True)
class SweepFigure:
    path: str
    lines: dict          # (dof, faults) → [(tendons, best capacity or None)]
    width: int
    height: int


def best_capacities(rows: list[dict]) -> dict:
    """(dof, faults) → sorted [(tendons, best verified fault-tolerant capacity, or None)]."""
    best: dict = {}
    for r in rows:
        try:
            key, m = (int(r["dof"]), int(r["faults"])), int(r["tendons"])
        except (KeyError, ValueError):
            raise InputError("sweep table: a row without whole-number dof/faults/tendons (edited?)") from None
        cur = best.setdefault(key, {}).setdefault(m, None)
        if r.get("status") == "solved" and r.get("rechecked") == "true" and r.get("fault_tolerant_capacity"):
            v = float(r["fault_tolerant_capacity"])
            best[key][m] = v if cur is None else max(cur, v)
    return {k: sorted(v.items()) for k, v in sorted(best.items())}


def plot_sweep(table: str, output: str, dpi: int = 130) -> SweepFigure:
    """Read a sweep table (CSV written by ``synth sweep``) and write the figure (PNG/PDF/SVG by suffix)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from synth.distributed.sweep import read_table
    from synth.problem.design import atomic_write_bytes, read_text_file
    text = read_text_file(table, what="sweep table")
    rows = read_table(text.splitlines(), table)
    if not rows:
        raise InputError(f"{table}: the sweep table has no rows yet; run synth sweep first")
    lines = best_capacities(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for (n, f), pts in lines.items():
        xs = [m for m, v in pts if v is not None]
        ys = [v for m, v in pts if v is not None]
        h = ax.plot(xs, ys, marker="o", label=f"{n} joints, {f} fault{'s' if f != 1 else ''}")[0]
        miss = [m for m, v in pts if v is None]
        if miss:
            ax.plot(miss, [0] * len(miss), linestyle="none", marker="x", color=h.get_color())
    ax.set_xlabel("tendons m")
    ax.set_ylabel("best fault-tolerant capacity (torque radius)")
    ax.set_title("What one more tendon buys (× on the axis: no verified design)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    import io
    suffix = Path(output).suffix.lower().lstrip(".") or "png"
    if suffix not in ("png", "pdf", "svg"):
        plt.close(fig)
        raise InputError(f"-o {output}: expected a .png, .pdf or .svg file name")
    buf = io.BytesIO()
    fig.savefig(buf, format=suffix, dpi=dpi)
    w, h = (int(fig.get_figwidth() * dpi), int(fig.get_figheight() * dpi))
    plt.close(fig)
    atomic_write_bytes(output, buf.getvalue(), what="figure")
    return SweepFigure(str(output), lines, w if suffix == "png" else 0, h if suffix == "png" else 0)
