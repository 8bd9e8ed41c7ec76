"""Figures of fingertip force sets: the intact and robust sets drawn on top of each other.

3-D forces: the two polytopes (intact translucent, robust solid) and their sections through the
origin by the three coordinate planes; 2-D forces: the two polygons and every single-loss
polygon's outline. A force workspace over two joints: the robust fraction and the worst loss.
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from synth.forces.analyse import ForceAnalysis
from synth.forces.polytope import ForceSet, polytope_from_halfspaces
from synth.numfmt import fmt_down

INTACT, ROBUST, LOSS = "#4a90d9", "#d62728", "#7f7f7f"


@dataclass(frozen=True)
class ForcePlot:
    path: str
    width: int
    height: int
    panels: tuple[str, ...]


def section(s: ForceSet, axis: int) -> np.ndarray | None:
    """Vertices (in order) of the section of a 3-D set by the plane f[axis] = 0, or None (empty or flat)."""
    keep = [i for i in range(3) if i != axis]
    sec = polytope_from_halfspaces(s.A[:, keep], s.b, s.scale)
    if sec.flat or len(sec.vertices) < 3:
        return None
    V = sec.vertices
    c = V.mean(axis=0)
    return V[np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))]


def _ordered(V: np.ndarray) -> np.ndarray:
    c = V.mean(axis=0)
    return V[np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))]


def _poly3d(ax, s: ForceSet, colour: str, alpha: float, label: str) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from scipy.spatial import ConvexHull

    if s.flat or len(s.vertices) < 4:
        return
    h = ConvexHull(s.vertices)
    pc = Poly3DCollection([s.vertices[f] for f in h.simplices], facecolor=colour, edgecolor=colour,
                          linewidths=0.2, alpha=alpha)
    ax.add_collection3d(pc)
    ax.plot([], [], color=colour, lw=6, alpha=max(alpha, 0.5), label=label)


def force_figure(fa: ForceAnalysis, axes=("x", "y", "z"), unit: str = "N", title: str = ""):
    """A matplotlib Figure (no pyplot) of the force sets of ``fa``; returns (figure, panel names)."""
    from matplotlib.figure import Figure

    d = fa.dim
    frac = fmt_down(100 * Fraction(float(fa.robust_fraction)), 3)
    lab_r = f"robust to {fa.faults} loss{'es' if fa.faults != 1 else ''} ({frac} % of the volume)"
    if d == 2:
        fig = Figure(figsize=(6.4, 5.6), layout="constrained")
        ax = fig.add_subplot(1, 1, 1)
        i = fa.intact
        if not i.flat:
            V = _ordered(i.vertices)
            ax.fill(V[:, 0], V[:, 1], color=INTACT, alpha=0.35, label="intact")
        for k, (L, s) in enumerate(fa.after.items()):
            if not s.flat:
                V = _ordered(s.vertices)
                ax.plot(*np.vstack([V, V[:1]]).T, color=LOSS, lw=0.8, ls="--",
                        label="after each loss" if k == 0 else None)
        if not fa.robust.flat:
            V = _ordered(fa.robust.vertices)
            ax.fill(V[:, 0], V[:, 1], color=ROBUST, alpha=0.8, label=lab_r)
        r = max(fa.robust.radius, 0.0)
        if r > 0:
            t = np.linspace(0, 2 * np.pi, 200)
            ax.plot(r * np.cos(t), r * np.sin(t), color="k", lw=1, label=f"sure in every direction: {fmt_down(r, 3)} {unit}")
        ax.plot([0], [0], "k+")
        ax.set_aspect("equal")
        ax.set_xlabel(f"f_{axes[0]} ({unit})")
        ax.set_ylabel(f"f_{axes[1]} ({unit})")
        ax.legend(loc="best", fontsize=8)
        ax.set_title(title or "fingertip force sets", fontsize=10)
        return fig, ("polygons",)
    fig = Figure(figsize=(12, 9), layout="constrained")
    gs = fig.add_gridspec(3, 3)
    ax3 = fig.add_subplot(gs[:, :2], projection="3d")
    _poly3d(ax3, fa.intact, INTACT, 0.18, "intact")
    _poly3d(ax3, fa.robust, ROBUST, 0.9, lab_r)
    V = fa.intact.vertices if len(fa.intact.vertices) else np.zeros((1, 3))
    lo, hi = V.min(axis=0), V.max(axis=0)
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], hi[2])
    ax3.set_xlabel(f"f_{axes[0]} ({unit})")
    ax3.set_ylabel(f"f_{axes[1]} ({unit})")
    ax3.set_zlabel(f"f_{axes[2]} ({unit})")
    ax3.legend(loc="upper left", fontsize=8)
    ax3.set_title(title or "fingertip force sets", fontsize=10)
    panels = ["3-D"]
    for k, axis in enumerate((2, 1, 0)):
        ax = fig.add_subplot(gs[k, 2])
        keep = [i for i in range(3) if i != axis]
        for s, col, al, lab in ((fa.intact, INTACT, 0.35, "intact"), (fa.robust, ROBUST, 0.85, "robust")):
            P = section(s, axis) if not s.flat else None
            if P is not None:
                ax.fill(P[:, 0], P[:, 1], color=col, alpha=al, label=lab)
        ax.plot([0], [0], "k+")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"f_{axes[keep[0]]} ({unit})")
        ax.set_ylabel(f"f_{axes[keep[1]]} ({unit})")
        ax.set_title(f"section f_{axes[axis]} = 0", fontsize=9)
        ax.legend(loc="best", fontsize=7)
        panels.append(f"section {axes[axis]}=0")
    return fig, tuple(panels)


def _write(fig, path: str, dpi: int) -> ForcePlot:
    from synth.problem.design import atomic_write_bytes
    from synth.report.plot import check_figure_format

    fmt = check_figure_format(path.rsplit(".", 1)[-1].lower() if "." in path else "png")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(path, buf.getvalue(), "figure")
    w, h = (int(round(x * dpi)) for x in fig.get_size_inches())
    return w, h


def plot_forces(fa: ForceAnalysis, path: str, axes=("x", "y", "z"), unit: str = "N", title: str = "",
                dpi: int = 130) -> ForcePlot:
    """Write the figure of :func:`force_figure` (format by the suffix; written atomically)."""
    fig, panels = force_figure(fa, axes, unit, title)
    w, h = _write(fig, str(path), dpi)
    return ForcePlot(str(path), w, h, panels)


def plot_force_workspace(ws, path: str, dpi: int = 130) -> ForcePlot:
    """Robust fraction and worst loss over the two sampled joints of a grid force workspace."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    if len(ws.sampled_joints) != 2:
        raise ValueError("plot_force_workspace needs a workspace over exactly two joints")
    V = ws.values
    xs, ys = np.unique(V[:, 0]), np.unique(V[:, 1])
    ix, iy = np.searchsorted(xs, V[:, 0]), np.searchsorted(ys, V[:, 1])
    fr = np.full((len(ys), len(xs)), np.nan)
    fr[iy, ix] = 100 * ws.fractions()
    names = sorted({r.worst_loss for r in ws.rows if r.worst_loss})
    code = {L: k for k, L in enumerate(names)}
    wl = np.full((len(ys), len(xs)), np.nan)
    wl[iy, ix] = [code.get(r.worst_loss, np.nan) for r in ws.rows]
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    ext = [xs[0], xs[-1], ys[0], ys[-1]]
    im = axs[0].imshow(fr, origin="lower", extent=ext, aspect="auto", cmap="viridis", interpolation="nearest")
    fig.colorbar(im, ax=axs[0], label="% of the intact volume")
    axs[0].set_title(f"force set robust to {ws.faults} loss{'es' if ws.faults != 1 else ''}")
    import matplotlib
    base = matplotlib.colormaps["tab10"]
    cmap = ListedColormap([base(k % 10) for k in range(max(1, len(names)))])
    im2 = axs[1].imshow(wl, origin="lower", extent=ext, aspect="auto", cmap=cmap, vmin=-0.5,
                        vmax=max(1, len(names)) - 0.5, interpolation="nearest")
    cb = fig.colorbar(im2, ax=axs[1], ticks=list(range(len(names))))
    cb.set_ticklabels(["+".join(ws.tendon_names[j] for j in L) for L in names])
    axs[1].set_title("the loss that leaves the smallest set")
    for ax in axs:
        ax.set_xlabel(ws.sampled_joints[0])
        ax.set_ylabel(ws.sampled_joints[1])
    fig.suptitle(f"{ws.model}: site {ws.site}, {ws.count} postures, other joints held")
    w, h = _write(fig, str(path), dpi)
    return ForcePlot(str(path), w, h, ("robust fraction", "worst loss"))
