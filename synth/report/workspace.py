"""Workspace figures: the fault-tolerance level and the fault-tolerant capacity over two joints."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WorkspacePlot:
    path: str
    width: int
    height: int
    panels: tuple[str, ...]


def plot_workspace(ws, path: str, dpi: int = 130, check=None) -> WorkspacePlot:
    """Two panels over the two sampled joints of a grid workspace: level, and capacity after any single failure.

    ``ws`` is a :class:`synth.models.workspace.Workspace` sampled on a K × K grid over two joints.
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.figure import (
        Figure,  # no pyplot: a notebook's inline backend is left alone
    )

    from synth.problem.design import atomic_write_bytes

    if len(ws.sampled_joints) != 2:
        raise ValueError("plot_workspace needs a workspace over exactly two joints")
    V, b = ws.values, ws.batch
    xs, ys = np.unique(V[:, 0]), np.unique(V[:, 1])
    ix, iy = np.searchsorted(xs, V[:, 0]), np.searchsorted(ys, V[:, 1])
    lev = np.full((len(ys), len(xs)), np.nan)
    cap = np.full((len(ys), len(xs)), np.nan)
    lev[iy, ix] = b.levels
    cap[iy, ix] = b.ft_capacity
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    lo, hi = int(np.nanmin(lev)), int(np.nanmax(lev))
    levels = list(range(lo, hi + 1))
    colours = {-1: "#b2182b", 0: "#f4a582", 1: "#92c5de", 2: "#2166ac", 3: "#053061"}
    cmap = ListedColormap([colours.get(k, "#053061") for k in levels])
    norm = BoundaryNorm([k - 0.5 for k in levels] + [hi + 0.5], cmap.N)
    ext = [xs[0], xs[-1], ys[0], ys[-1]]
    im = axs[0].imshow(lev, origin="lower", extent=ext, aspect="auto", cmap=cmap, norm=norm, interpolation="nearest")
    cb = fig.colorbar(im, ax=axs[0], ticks=levels)
    cb.set_ticklabels(["not controllable" if k < 0 else f"{k}-fault tolerant" for k in levels])
    axs[0].set_title("fault-tolerance level")
    im2 = axs[1].imshow(cap, origin="lower", extent=ext, aspect="auto", cmap="viridis", interpolation="nearest")
    fig.colorbar(im2, ax=axs[1], label="torque per unit tension")
    axs[1].set_title("capacity radius after any single failure")
    units = ws.extra.get("units", ("MuJoCo units", "MuJoCo units"))
    for ax in axs:
        ax.set_xlabel(f"{ws.sampled_joints[0]} ({units[0]})")
        ax.set_ylabel(f"{ws.sampled_joints[1]} ({units[1]})")
    fig.suptitle(f"{ws.model}: {ws.count} postures, other joints held")
    import io
    buf = io.BytesIO()
    fmt = path.rsplit(".", 1)[-1].lower() if "." in path else "png"
    fig.savefig(buf, dpi=dpi, format=fmt)
    w, h = (int(x) for x in fig.get_size_inches() * dpi)
    atomic_write_bytes(path, buf.getvalue(), "figure")
    return WorkspacePlot(path, w, h, ("level", "fault-tolerant capacity"))
