"""``synth plot DESIGN --kind topology``: the kinematic tree and the routing of a masked design.

Two panels. Left, the tree: each joint a node (a root on the left, each finger a chain to
the right), joined to its parent joint, coloured by the block of tendons that crosses it
(a shared joint is grey). Right, the structure matrix: one cell per entry, red for b_ij > 0,
blue for b_ij < 0 (darker = larger), white for a structural zero (the tendon does not cross
the joint), with each block's tendons marked by a coloured band above the columns.

The tree comes from the design's ``[topology]`` table when it has one, else from B's zeros
(:func:`synth.report.mjcf.tree_parent`: each joint hangs from the last earlier joint whose
tendons include all of its own). The blocks are the tendon groups of
:func:`synth.pipeline.compose`-style block structure, found here from the supports directly
(the largest supports and the tendons inside them), so the figure needs no solver.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from synth.errors import InputError
from synth.report.mjcf import tree_parent

#: Largest matrix drawn cell by cell (a 23 × 46 hand is 1,058 cells).
MAX_CELLS = 40_000
COLOURS = ("tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:red")


def supports_blocks(B: np.ndarray) -> list[tuple[set[int], list[int]]]:
    """(joints, tendons) of each block: the largest tendon supports and the tendons inside them."""
    n, m = B.shape
    supp = [frozenset(np.flatnonzero(B[:, j] != 0).tolist()) for j in range(m)]
    maximal: list[frozenset] = []
    for s in sorted(set(supp), key=lambda s: (-len(s), sorted(s))):
        if s and not any(s <= t for t in maximal):
            maximal.append(s)
    groups = [(set(s), []) for s in maximal]
    for j, s in enumerate(supp):
        for S, G in groups:
            if s <= S:
                G.append(j)
                break
    return groups


def _layout(parent) -> dict[int, tuple[float, float]]:
    """x = depth, y = order of the leaves below (children in index order)."""
    n = len(parent)
    kids = [[i for i in range(n) if parent[i] == p] for p in range(-1, n)]
    pos: dict[int, tuple[float, float]] = {}
    row = [0.0]

    def place(i: int, depth: int) -> float:
        ch = kids[i + 1]
        if not ch:
            y = row[0]
            row[0] += 1.0
        else:
            y = float(np.mean([place(c, depth + 1) for c in ch]))
        pos[i] = (float(depth), y)
        return y

    for r in kids[0]:
        place(r, 0)
    return pos


def topology_figure(design):
    """The matplotlib figure (see the module notes); ``design`` is a :class:`synth.Design`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    B = design.as_array()
    n, m = B.shape
    if n * m > MAX_CELLS:
        raise InputError(f"--kind topology: {n} × {m} entries, more than the {MAX_CELLS:,} drawn cell by cell")
    topo = getattr(design, "topology", None)
    parent = tuple(topo.parent) if topo is not None else tree_parent(design)
    names = list(topo.joint_names) if topo is not None else (list(design.joint_names) if design.joint_names
                                                             else [f"j{i + 1}" for i in range(n)])
    blocks = supports_blocks(B)
    colour = {}
    for k, (S, _) in enumerate(blocks):
        for i in S:
            colour[i] = "0.6" if i in colour else COLOURS[k % len(COLOURS)]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(4 + 0.18 * m, 1.2 + 0.3 * max(n, 6)),
                                 gridspec_kw={"width_ratios": [1, max(1.5, 0.12 * m)]})
    pos = _layout(parent)
    for i, p in enumerate(parent):
        if p >= 0:
            ax.plot([pos[p][0], pos[i][0]], [pos[p][1], pos[i][1]], color="0.3", lw=1.5, zorder=1)
        else:
            ax.plot([pos[i][0] - 0.6, pos[i][0]], [pos[i][1]] * 2, color="0.3", lw=3, zorder=1)
    for i, (x, y) in pos.items():
        ax.scatter([x], [y], s=160, color=colour.get(i, "0.6"), edgecolor="k", zorder=2)
        ax.annotate(names[i], (x, y), textcoords="offset points", xytext=(0, 9), ha="center", fontsize=7)
    ax.set_title("kinematic tree (grey: shared joints)", fontsize=9)
    ax.invert_yaxis()
    ax.axis("off")
    big = float(np.abs(B).max()) or 1.0
    bx.imshow(B / big, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto", interpolation="nearest")
    zero = np.argwhere(B == 0)
    if len(zero):
        bx.scatter(zero[:, 1], zero[:, 0], marker="s", s=20, color="white", edgecolor="0.85", lw=0.3)
    for k, (S, G) in enumerate(blocks):
        for j in G:
            bx.add_patch(plt.Rectangle((j - 0.5, -1.3), 1, 0.6, color=COLOURS[k % len(COLOURS)], clip_on=False))
    bx.set_xlim(-0.5, m - 0.5)
    bx.set_ylim(n - 0.5, -1.4)
    bx.set_yticks(range(n), names, fontsize=7)
    step = 1 if m <= 24 else 2 if m <= 48 else 5
    bx.set_xticks(range(0, m, step), [str(j + 1) for j in range(0, m, step)], fontsize=7)
    bx.set_xlabel("tendon (band: its block)", fontsize=8)
    bx.set_title(f"routing: B, {n} joints × {m} tendons (red +, blue −, white: does not cross)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_topology(design, path: str | Path, dpi: int = 130):
    """Write :func:`topology_figure` to ``path``; returns a :class:`synth.report.plot.PlotResult`."""
    import matplotlib.pyplot as plt

    from synth.report.plot import PlotResult, check_figure_format

    p = Path(path)
    if not p.suffix:
        raise InputError(f"-o: {p} has no suffix; give a file name such as topology.png")
    check_figure_format(p.suffix.lower().lstrip("."))
    fig = topology_figure(design)
    try:
        fig.savefig(p, dpi=dpi, bbox_inches="tight")
    except OSError as e:
        raise InputError(f"-o: cannot write {p} ({e.strerror})") from None
    finally:
        plt.close(fig)
    w = h = 0
    if p.suffix.lower() == ".png":
        import matplotlib.image as mpimg

        h, w = mpimg.imread(p).shape[:2]
    return PlotResult(str(p), "topology", w, h, ("kinematic tree", "routing"))
