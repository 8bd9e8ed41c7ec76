"""Figures (matplotlib, headless Agg): what a design looks like and what it keeps after a break.

* ``vectors`` (2 joints): the columns of B as plane vectors, the paper's view
  of section IV, each with its *admissible cone*: the directions the vector
  may be turned to, the others fixed, while the design keeps its fault
  tolerance (computed on a fine grid of angles from exact-sign minors).
* ``capacity``: the torques the tendons can produce with tensions in
  [t_min, t_max] (the zonotope Z = {Bξ}) before and after each failure, with
  the largest origin-centred ball that stays inside after any failure (the
  fault-tolerant capacity). A polygon for 2 joints, polytopes for 3, a bar
  chart of capacity radii for any number of joints.
* ``routing``: a schematic in the spirit of the paper's Fig. 2, 4 and 6 —
  the joints as pulleys along the chain, each tendon running from its
  actuator at the base over the joints it crosses, above a joint when
  b_ij > 0 and below when b_ij < 0, at the height |b_ij| (its moment arm),
  through the joint centre when b_ij = 0, and anchored on the link after the
  last joint it crosses.
* the geometric method of section IV (:func:`draw_geometric_method`): the
  admissible regions for the vectors still to place, given those placed and
  the minor signs a pattern requires (Fig. 3 and 5).

Examples
--------
>>> import numpy as np
>>> arc = admissible_arc({0: (1, 0), 1: (1, 1), 2: (2, 0.5)}, {(0, 3): -1, (1, 3): 1, (2, 3): -1}, 3)
>>> [round(float(np.degrees(a)), 1) for a in arc]
[194.0, 225.0]
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Sequence

import matplotlib

if "ipykernel" not in sys.modules:   # headless everywhere except a notebook, whose inline backend draws
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle, Wedge  # noqa: E402
from scipy.spatial import ConvexHull, QhullError  # noqa: E402

from synth.analysis.capacity import capacity_profile  # noqa: E402
from synth.errors import InputError  # noqa: E402
from synth.numfmt import fmt_down  # noqa: E402
from synth.problem.design import Design, Limits, as_exact_matrix  # noqa: E402
from synth.signs.chirotope import fault_tolerance_from_signs  # noqa: E402

KINDS = ("vectors", "capacity", "routing", "all")
DPI = 130


@dataclass(frozen=True)
class PlotResult:
    """A written figure: where, what, and how big (pixels)."""

    path: str
    kind: str
    width: int
    height: int
    panels: tuple[str, ...]


def _design(d) -> Design:
    return d if isinstance(d, Design) else Design(matrix=as_exact_matrix(d))


def tendon_colors(m: int) -> list:
    cmap = plt.get_cmap("tab10" if m <= 10 else "tab20")
    return [cmap(j % cmap.N) for j in range(m)]


# ---------------------------------------------------------------- geometry

def zonotope_points(Bw: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Vertices (a superset on degenerate input) of Z = {B'ξ : lo ≤ ξ ≤ hi}.

    Minkowski sum of the segments [lo b_j, hi b_j], pruned to hull vertices
    after each step, so any number of tendons is cheap.
    """
    n, k = Bw.shape
    pts = np.array([lo * Bw.sum(axis=1)]) if k else np.zeros((1, n))
    for j in range(k):
        pts = np.vstack([pts, pts + (hi - lo) * Bw[:, j]])
        if len(pts) > 4 * n + 8:
            try:
                pts = pts[ConvexHull(pts).vertices]
            except (QhullError, ValueError):
                pts = np.unique(np.round(pts, 12), axis=0)
    return pts


def polygon_2d(Bw: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The 2-joint capacity polygon, vertices in counter-clockwise order (a segment if flat)."""
    pts = zonotope_points(Bw, lo, hi)
    try:
        h = ConvexHull(pts)
        return pts[h.vertices]
    except (QhullError, ValueError):
        c = pts.mean(axis=0)
        u = np.linalg.svd(pts - c)[2][0] if len(pts) > 1 else np.array([1.0, 0.0])
        s = (pts - c) @ u
        return np.array([pts[s.argmin()], pts[s.argmax()]])


def polytope_3d(Bw: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(points, triangles) of the 3-joint capacity polytope, None if it is flat."""
    pts = zonotope_points(Bw, lo, hi)
    try:
        h = ConvexHull(pts)
    except (QhullError, ValueError):
        return None
    return pts, h.simplices


def section_polygon(poly: tuple[np.ndarray, np.ndarray] | None, axis: int, value: float = 0.0) -> np.ndarray | None:
    """The section {τ in the polytope : τ_axis = value} as a 2-D polygon (other two coordinates), or None."""
    if poly is None:
        return None
    pts, tri = poly
    other = [k for k in range(3) if k != axis]
    cut = []
    for t in tri:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            pa, pb = pts[a, axis] - value, pts[b, axis] - value
            if pa == 0:
                cut.append(pts[a, other])
            if (pa < 0 < pb) or (pb < 0 < pa):
                lam = pa / (pa - pb)
                cut.append((pts[a] + lam * (pts[b] - pts[a]))[other])
    if len(cut) < 3:
        return None
    cut = np.unique(np.round(np.array(cut), 12), axis=0)
    try:
        h = ConvexHull(cut)
    except (QhullError, ValueError):
        return None
    return cut[h.vertices]


def _arc_from_constraints(constraints: list[tuple[np.ndarray, int]]) -> tuple[float, float] | None:
    """Directions u with s·(w × u) > 0 for every (w, s): one open arc (start, end) ccw, or None."""
    if not constraints:
        return (0.0, 2 * math.pi)
    bounds = sorted({(math.atan2(w[1], w[0]) + k * math.pi) % (2 * math.pi) for w, _ in constraints for k in (0, 1)})
    bounds.append(bounds[0] + 2 * math.pi)
    good = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        t = 0.5 * (a + b)
        u = (math.cos(t), math.sin(t))
        if all(s * (w[0] * u[1] - w[1] * u[0]) > 0 for w, s in constraints):
            good.append((a, b))
    if not good:
        return None
    # half-planes through the origin intersect in one convex cone: merge neighbouring pieces
    start, end = good[0]
    for a, b in good[1:]:
        if abs(a - end) < 1e-12:
            end = b
    return (start, end)


def admissible_arc(placed: dict[int, Sequence[float]], signs: dict[tuple[int, int], int],
                   k: int) -> tuple[float, float] | None:
    """Angles (radians, ccw from +x) where vector k may point, given placed vectors and minor signs.

    ``signs[(i, j)]`` (0-based, i < j) is the required sign of D_ij = v_i × v_j.
    Only the signs linking k to a placed vector constrain it. Returns an
    open arc (start, end) with start < end ≤ start + 2π, or None if empty.
    """
    cons = []
    for i, v in placed.items():
        if i == k:
            continue
        key, flip = ((i, k), 1) if i < k else ((k, i), -1)
        if key in signs and signs[key] != 0:
            cons.append((np.asarray(v, dtype=float), flip * int(signs[key])))
    return _arc_from_constraints(cons)


def _minor_signs_2d(Bf: np.ndarray) -> np.ndarray:
    m = Bf.shape[1]
    pairs = np.array(list(combinations(range(m), 2)))
    d = Bf[0, pairs[:, 0]] * Bf[1, pairs[:, 1]] - Bf[1, pairs[:, 0]] * Bf[0, pairs[:, 1]]
    scale = np.linalg.norm(Bf[:, pairs[:, 0]], axis=0) * np.linalg.norm(Bf[:, pairs[:, 1]], axis=0)
    return np.where(np.abs(d) > 1e-12 * np.maximum(scale, 1e-300), np.sign(d), 0).astype(np.int8)


def tolerance_arcs(Bf: np.ndarray, j: int, level: int | None = None, samples: int = 1440) -> list[tuple[float, float]]:
    """Arcs of directions for column j (others fixed) keeping fault tolerance ≥ ``level``.

    ``level`` defaults to the design's own fault tolerance (0 when that is −1,
    i.e. the arcs where it would at least be controllable). Sampled on a grid
    of ``samples`` angles; each sample is decided from minor signs.
    """
    n, m = Bf.shape
    if n != 2:
        raise InputError(f"admissible cones are drawn for 2 joints; this design has {n}")
    if level is None:
        level = max(0, fault_tolerance_from_signs(_minor_signs_2d(Bf), 2, m))
    r = float(np.linalg.norm(Bf[:, j])) or 1.0
    th = (np.arange(samples) + 0.5) * 2 * math.pi / samples
    ok = np.zeros(samples, dtype=bool)
    B = Bf.copy()
    for s, t in enumerate(th):
        B[:, j] = r * math.cos(t), r * math.sin(t)
        ok[s] = fault_tolerance_from_signs(_minor_signs_2d(B), 2, m) >= level
    arcs = []
    step = 2 * math.pi / samples
    s = 0
    while s < samples:
        if ok[s]:
            e = s
            while e + 1 < samples and ok[e + 1]:
                e += 1
            arcs.append((th[s] - step / 2, th[e] + step / 2))
            s = e + 1
        else:
            s += 1
    if len(arcs) > 1 and ok[0] and ok[-1]:   # wrap around 0
        a0, a1 = arcs.pop(0)
        b0, b1 = arcs.pop()
        arcs.append((b0, a1 + 2 * math.pi))
    return arcs


# ---------------------------------------------------------------- panels

def _arrow(ax, v, color, label, lw=2.2, alpha=1.0, z=5, R=None, ls="-"):
    ax.annotate("", xy=v, xytext=(0, 0), zorder=z,
                arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, alpha=alpha, shrinkA=0, shrinkB=0,
                                mutation_scale=14, linestyle=ls))
    if label:
        r = float(np.linalg.norm(v)) or 1.0
        off = 0.09 * (R if R else 1.4 * r)
        p = np.asarray(v, dtype=float) * (1 + off / r)
        ax.text(p[0], p[1], label, color=color, fontsize=10, fontweight="bold", ha="center", va="center",
                zorder=z + 1, bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))


def _square(ax, R):
    ax.set_xlim(-R, R)
    ax.set_ylim(-R, R)
    ax.set_aspect("equal")
    ax.axhline(0, color="0.75", lw=0.8, zorder=0)
    ax.axvline(0, color="0.75", lw=0.8, zorder=0)


def draw_vectors(ax, design, level: int | None = None, cones: bool = True) -> None:
    """Column vectors of a 2-joint design with their fault-tolerance-preserving cones."""
    d = _design(design)
    Bf = d.as_array()
    if Bf.shape[0] != 2:
        raise InputError(f"kind vectors needs a 2-joint design; this one has {Bf.shape[0]} joints "
                         "(use kind capacity or routing)", params=("kind",))
    m = Bf.shape[1]
    col = tendon_colors(m)
    R = 1.45 * float(np.linalg.norm(Bf, axis=0).max())
    _square(ax, R)
    ft = fault_tolerance_from_signs(_minor_signs_2d(Bf), 2, m)
    lev = max(1, ft) if level is None else level      # a design that is not 1-FT: where would it become so?
    found = False
    if cones:
        for j in range(m):
            rj = R * (0.80 + 0.035 * j)
            for a, b in tolerance_arcs(Bf, j, lev, samples=720):
                found = True
                ax.add_patch(Wedge((0, 0), rj, math.degrees(a), math.degrees(b), width=0.025 * R,
                                   color=col[j], alpha=0.85, lw=0, zorder=2))
                ax.add_patch(Wedge((0, 0), rj, math.degrees(a), math.degrees(b), color=col[j], alpha=0.06, lw=0,
                                   zorder=1))
    for j in range(m):
        _arrow(ax, Bf[:, j], col[j], f"v{j + 1}", R=R)
    what = {-1: "not controllable", 0: "controllable, not fault tolerant"}.get(ft, f"{ft}-fault tolerant")
    goal = "controllable" if lev == 0 else f"{lev}-fault tolerant"
    verb = "keep it" if ft >= lev else "make it"
    note = "" if found or not cones else f"\n(no single vector can be turned to {verb.split()[0]} it {goal})"
    ax.set_title(f"columns of B ({what})\narcs: where each v$_j$ may point, the others fixed,\n"
                 f"to {verb} {goal}{note}", fontsize=9)
    ax.set_xlabel("joint 1 torque")
    ax.set_ylabel("joint 2 torque")


def _breaks(f: int) -> str:
    return "break" if f == 1 else f"{f} breaks"


def _set_color(F, sets, col):
    """A single broken tendon in its own colour; larger failure sets in distinct colours by position."""
    if len(F) == 1:
        return col[F[0]]
    return plt.get_cmap("Dark2")(list(sets).index(F) % 8)


def _failure_sets(m: int, faults: int, limit: int = 12) -> list[tuple[int, ...]]:
    f = max(1, faults)
    sets = list(combinations(range(m), f))
    return sets if len(sets) <= limit else []


def draw_capacity_2d(ax, design, limits: Limits | None = None, faults: int | None = None) -> None:
    """Capacity polygon before (grey) and after each failure (outlines), fault-tolerant ball dashed."""
    d = _design(design)
    Bf = d.as_array()
    lim = limits or d.limits
    lo, hi = lim.tension_min, lim.tension_max
    m = Bf.shape[1]
    f = d.faults if faults is None else faults
    f = max(1, min(f, m - 2))
    col = tendon_colors(m)
    cap = capacity_profile(Bf, lo, hi, f)
    P0 = polygon_2d(Bf, lo, hi)
    ax.add_patch(Polygon(P0, closed=True, facecolor="0.88", edgecolor="0.3", lw=1.2, zorder=1,
                         label=f"intact (radius {fmt_down(cap.capacity_radius, 3)})"))
    sets = _failure_sets(m, f)
    if not sets:   # too many to draw: the five worst
        sets = sorted((F for F in cap.per_failure if len(F) == f), key=lambda F: cap.per_failure[F])[:5]
    for F in sets:
        keep = [j for j in range(m) if j not in F]
        P = polygon_2d(Bf[:, keep], lo, hi)
        c = _set_color(F, sets, col)
        name = ",".join(str(i + 1) for i in F)
        ax.add_patch(Polygon(P, closed=True, fill=False, edgecolor=c, lw=1.6, zorder=3,
                             label=f"tendon {name} broken ({fmt_down(cap.per_failure[F], 3)})"))
    r = cap.fault_tolerant_capacity
    if r > 0:
        ax.add_patch(Circle((0, 0), r, fill=True, fc="crimson", alpha=0.25, ec="crimson", ls="--", lw=1.6,
                            zorder=4, label=f"ball kept after any {_breaks(f)}: radius {fmt_down(r, 3)}"))
    ax.plot([0], [0], "k+", ms=8, zorder=5)
    R = 1.1 * float(np.abs(P0).max())
    _square(ax, R)
    total = math.comb(m, f)
    which = "each failure" if len(sets) == total else f"the {len(sets)} worst of {total} failure sets of {f}"
    ax.set_title(f"torque capacity, tensions in [{lo:g}, {hi:g}]\nbefore and after {which}", fontsize=9)
    ax.set_xlabel("τ$_1$")
    ax.set_ylabel("τ$_2$")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, framealpha=0.9)
    if 0 < r < 0.15 * R:   # the ball is small at this scale: zoom in around the origin
        z = 4.0 * r
        ins = ax.inset_axes([0.64, 0.03, 0.34, 0.34])
        ins.add_patch(Polygon(P0, closed=True, facecolor="0.88", edgecolor="0.3", lw=1.0))
        for F in sets:
            keep = [j for j in range(m) if j not in F]
            ins.add_patch(Polygon(polygon_2d(Bf[:, keep], lo, hi), closed=True, fill=False,
                                  edgecolor=_set_color(F, sets, col), lw=1.4))
        ins.add_patch(Circle((0, 0), r, fc="crimson", alpha=0.25, ec="crimson", ls="--", lw=1.2))
        ins.plot([0], [0], "k+", ms=6)
        ins.set_xlim(-z, z)
        ins.set_ylim(-z, z)
        ins.set_aspect("equal")
        ins.tick_params(labelsize=6)
        ins.set_title(f"zoom ×{R / z:.0f}", fontsize=7, pad=2)
        ax.indicate_inset_zoom(ins, edgecolor="0.4")


def draw_capacity_bars(ax, design, limits: Limits | None = None, faults: int | None = None) -> None:
    """Capacity radius intact and after each failure set of the design's size (any n)."""
    d = _design(design)
    Bf = d.as_array()
    lim = limits or d.limits
    m = Bf.shape[1]
    f = d.faults if faults is None else faults
    f = max(1, min(f, m - d.dof))
    cap = capacity_profile(Bf, lim.tension_min, lim.tension_max, f)
    sets = [F for F in cap.per_failure if len(F) == f]
    if len(sets) > 24:
        sets = sorted(sets, key=lambda F: cap.per_failure[F])[:24]
    labels = ["none"] + [",".join(str(i + 1) for i in F) for F in sets]
    vals = [cap.capacity_radius] + [cap.per_failure[F] for F in sets]
    col = tendon_colors(m)
    colors = ["0.55"] + [col[F[0]] if len(F) == 1 else "tab:blue" for F in sets]
    ax.bar(range(len(vals)), vals, color=colors)
    top = max(vals) if max(vals) > 0 else 1.0
    for x, v in enumerate(vals):
        ax.text(x, max(v, 0) + 0.015 * top, fmt_down(v, 3), ha="center", va="bottom", fontsize=7)
    ax.set_ylim(min(0.0, min(vals) * 1.1), 1.12 * top)
    ax.axhline(0, color="k", lw=0.8)
    r = cap.fault_tolerant_capacity
    ax.axhline(r, color="crimson", ls="--", lw=1.2)
    ax.set_xticks(range(len(vals)), labels, fontsize=8, rotation=0 if len(vals) <= 12 else 90)
    ax.set_xlabel("broken tendon(s)")
    ax.set_ylabel("capacity radius")
    ax.set_title("capacity radius (largest torque sure in every direction), intact and after each failure;\n"
                 f"dashed: the fault-tolerant capacity {fmt_down(r, 3)}", fontsize=9)
    ax.set_xlim(-0.5, len(vals) - 0.5)


def draw_capacity_sections(axes, design, limits: Limits | None = None, faults: int | None = None) -> None:
    """Three sections through the origin (τ3 = 0, τ2 = 0, τ1 = 0) of the 3-joint capacity polytopes.

    Intact filled grey, each failure an outline in the broken tendon's colour;
    the fault-tolerant ball cuts every section in the red disc.
    """
    d = _design(design)
    Bf = d.as_array()
    lim = limits or d.limits
    lo, hi = lim.tension_min, lim.tension_max
    m = Bf.shape[1]
    f = max(1, min(d.faults if faults is None else faults, m - 3))
    cap = capacity_profile(Bf, lo, hi, f)
    sets = _failure_sets(m, f) or sorted((F for F in cap.per_failure if len(F) == f),
                                         key=lambda F: cap.per_failure[F])[:5]
    col = tendon_colors(m)
    P0 = polytope_3d(Bf, lo, hi)
    polys = {F: polytope_3d(Bf[:, [j for j in range(m) if j not in F]], lo, hi) for F in sets}
    r = cap.fault_tolerant_capacity
    for ax, axis in zip(axes, (2, 1, 0)):
        other = [k for k in range(3) if k != axis]
        S0 = section_polygon(P0, axis)
        R = 1.0
        if S0 is not None:
            ax.add_patch(Polygon(S0, closed=True, facecolor="0.88", edgecolor="0.3", lw=1.1, label="intact"))
            R = 1.1 * float(np.abs(S0).max())
        if cap.capacity_radius > 0:      # the region that matters: near the origin
            R = min(R, 2.5 * cap.capacity_radius)
        for F in sets:
            S = section_polygon(polys[F], axis)
            if S is not None:
                ax.add_patch(Polygon(S, closed=True, fill=False, lw=1.4,
                                     edgecolor=_set_color(F, sets, col),
                                     label="tendon " + ",".join(str(i + 1) for i in F) + " broken"))
        if r > 0:
            ax.add_patch(Circle((0, 0), r, fc="crimson", alpha=0.3, ec="crimson", ls="--", lw=1.2,
                                label=f"ball after any {_breaks(f)} ({fmt_down(r, 3)})"))
        ax.plot([0], [0], "k+", ms=6)
        _square(ax, R)
        ax.set_xlabel(f"τ$_{other[0] + 1}$", fontsize=8)
        ax.set_ylabel(f"τ$_{other[1] + 1}$", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"section τ$_{axis + 1}$ = 0, near the origin", fontsize=9)
    axes[-1].legend(fontsize=6.5, loc="center left", bbox_to_anchor=(1.02, 0.5))


def _sphere(ax, r, color="crimson"):
    u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
    ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v), color=color,
                    alpha=0.9, lw=0, shade=True)


def draw_capacity_3d(fig, design, limits: Limits | None = None, faults: int | None = None,
                     max_panels: int = 12) -> list:
    """Small multiples: the capacity polytope intact and after each failure, inscribed ball in red."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    d = _design(design)
    Bf = d.as_array()
    if Bf.shape[0] != 3:
        raise InputError(f"3-D capacity polytopes need a 3-joint design; this one has {Bf.shape[0]}")
    lim = limits or d.limits
    lo, hi = lim.tension_min, lim.tension_max
    m = Bf.shape[1]
    f = max(1, min(d.faults if faults is None else faults, m - 3))
    cap = capacity_profile(Bf, lo, hi, f)
    sets = [()] + [F for F in cap.per_failure if len(F) == f]
    if len(sets) > max_panels:
        sets = [()] + sorted(sets[1:], key=lambda F: cap.per_failure[F])[:max_panels - 1]
    col = tendon_colors(m)
    cols = min(4, len(sets))
    rows = math.ceil(len(sets) / cols)
    P0 = zonotope_points(Bf, lo, hi)
    R = 1.02 * float(np.abs(P0).max())
    axes = []
    for k, F in enumerate(sets):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        keep = [j for j in range(m) if j not in F]
        poly = polytope_3d(Bf[:, keep], lo, hi)
        color = "0.6" if not F else (col[F[0]] if len(F) == 1 else "tab:blue")
        if poly is not None:
            pts, tri = poly
            rgba = matplotlib.colors.to_rgba(color, 0.3)
            pc = Poly3DCollection(pts[tri], facecolors=[rgba] * len(tri), edgecolors=[rgba] * len(tri),
                                  linewidths=0.2, shade=True)
            ax.add_collection3d(pc)
        rad = cap.per_failure.get(tuple(F), cap.capacity_radius)
        if rad > 0:
            _sphere(ax, rad)
        for lim3 in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
            lim3(-R, R)
        ax.set_box_aspect((1, 1, 1))
        for a in (ax.xaxis, ax.yaxis, ax.zaxis):
            a.set_major_locator(matplotlib.ticker.MaxNLocator(3))
        ax.tick_params(labelsize=6, pad=-2)
        ax.set_xlabel("τ$_1$", fontsize=7, labelpad=-8)
        ax.set_ylabel("τ$_2$", fontsize=7, labelpad=-8)
        ax.set_zlabel("τ$_3$", fontsize=7, labelpad=-8)
        name = "intact" if not F else "tendon " + ",".join(str(i + 1) for i in F) + " broken"
        ax.set_title(f"{name}\nradius {fmt_down(rad, 3)}", fontsize=8, pad=0)
        ax.view_init(elev=22, azim=-58)
        axes.append(ax)
    fig.suptitle(f"torque capacity polytopes, tensions in [{lo:g}, {hi:g}]; red: the largest ball inside "
                 f"(after any {_breaks(f)}: radius {fmt_down(cap.fault_tolerant_capacity, 3)})", fontsize=9)
    return axes


def draw_routing(ax, design, table: bool = True) -> None:
    """Routing schematic: pulleys along the chain, tendons above (b > 0) or below (b < 0) each joint.

    Tendon j runs at height b_ij·s over joint i (s scales the largest arm to
    0.36 of the joint spacing); tendons with the same arm at the same joint
    are drawn a hair apart so that each stays visible. ``table`` prints B.
    """
    d = _design(design)
    Bf = d.as_array()
    n, m = Bf.shape
    col = tendon_colors(m)
    bmax = float(np.abs(Bf).max()) or 1.0
    s = 0.36 / bmax                       # height per unit moment arm; joint spacing is 1
    X = np.arange(1, n + 1, dtype=float)  # joint centres
    tip = n + 0.7
    sep = 0.018                           # visual separation of coincident tendons
    ax.plot([0.25, tip], [0, 0], color="0.6", lw=7, solid_capstyle="round", zorder=1)
    ax.add_patch(Rectangle((-0.05, -0.55), 0.3, 1.1, facecolor="0.88", edgecolor="0.4", zorder=0))
    ax.text(0.1, -0.6, "base", ha="center", va="top", fontsize=8, color="0.3")
    for i in range(n):
        for rad in sorted({round(abs(b), 9) for b in Bf[i] if b != 0}):
            ax.add_patch(Circle((X[i], 0), rad * s, fill=False, color="0.5", lw=0.9, zorder=2))
        ax.add_patch(Circle((X[i], 0), 0.035, color="k", zorder=6))
        name = d.joint_names[i] if d.joint_names else f"joint {i + 1}"
        ax.text(X[i], -0.47, name, ha="center", va="top", fontsize=8)
    lanes = np.linspace(0.42, -0.42, m) if m > 1 else np.zeros(1)
    for j in range(m):
        nz = np.flatnonzero(Bf[:, j])
        last = int(nz.max()) if len(nz) else -1
        xs, ys = [0.1, 0.42], [lanes[j], lanes[j]]
        for i in range(last + 1):
            b = Bf[i, j]
            if b == 0:                                 # through the joint centre: no moment arm
                xs.append(X[i])
                ys.append(0.0)
                continue
            same = [k for k in range(m) if Bf[i, k] == b]
            h = s * b + np.sign(b) * sep * same.index(j)
            w = 2 * abs(s * b) * 0.35 + 0.05
            xs += [X[i] - 0.5 * w, X[i] + 0.5 * w]
            ys += [h, h]
        end = (X[last] + 0.45) if last >= 0 else 0.6
        xs.append(end)
        ys.append(ys[-1] * 0.3)
        ax.plot(xs, ys, color=col[j], lw=1.8, zorder=4, solid_joinstyle="round", solid_capstyle="round")
        ax.plot([end], [ys[-1]], "o", color=col[j], ms=5, zorder=5)          # anchored on this link
        ax.add_patch(Rectangle((-0.02, lanes[j] - 0.028), 0.12, 0.056, color=col[j], zorder=5))
        ax.text(-0.07, lanes[j], f"{j + 1}", ha="right", va="center", fontsize=8, color=col[j], fontweight="bold")
    right = tip + 0.15
    if table:
        cells = [[f"{Bf[i, j]:g}" for j in range(m)] for i in range(n)]
        x0 = tip + 0.35
        wcol = 0.34
        ax.text(x0 - 0.1, 0.5, "B", fontsize=9, fontweight="bold", ha="right", va="center")
        for j in range(m):
            ax.text(x0 + wcol * (j + 0.5), 0.5, str(j + 1), color=col[j], fontsize=8, fontweight="bold",
                    ha="center", va="center")
        for i in range(n):
            y = 0.5 - 0.16 * (i + 1)
            ax.text(x0 - 0.1, y, f"j{i + 1}", fontsize=7, ha="right", va="center", color="0.3")
            for j in range(m):
                ax.text(x0 + wcol * (j + 0.5), y, cells[i][j], color=col[j], fontsize=7.5, ha="center",
                        va="center")
        right = x0 + wcol * m + 0.05
    ax.set_xlim(-0.35, right)
    ax.set_ylim(-0.72, 0.62)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("routing: tendon j passes above joint i when b$_{ij}$ > 0, below when < 0, "
                 "at height |b$_{ij}$| (pulley radius);\nboxes: actuators at the base, dots: where each "
                 "tendon is anchored", fontsize=9)


def draw_geometric_method(ax, placed: dict[int, Sequence[float]], signs: dict[tuple[int, int], int],
                          free: Sequence[int], chosen: dict[int, Sequence[float]] | None = None,
                          title: str = "") -> dict[int, tuple[float, float] | None]:
    """Section IV's construction: placed vectors, and the admissible cone of each free one.

    ``signs`` maps 0-based pairs (i, j), i < j, to the required sign of D_ij.
    The first free vector's cone is cross-hatched, the second shaded (as in
    Fig. 3 and 5). ``chosen`` draws the vectors finally picked, dashed.
    Returns the arcs.
    """
    vecs = list(placed.values()) + list((chosen or {}).values())
    R = 1.35 * max(float(np.linalg.norm(v)) for v in vecs)
    _square(ax, R)
    m = 1 + max(list(placed) + list(free) + list(chosen or {}))
    col = tendon_colors(max(m, 5))
    arcs = {}
    for idx, k in enumerate(free):
        arc = admissible_arc(placed, signs, k)
        arcs[k] = arc
        if arc is None:
            continue
        a, b = (math.degrees(x) for x in arc)
        hatch = "////" if idx == 0 else None
        ax.add_patch(Wedge((0, 0), R * (0.95 - 0.08 * idx), a, b, facecolor=col[k] if idx else "none",
                           alpha=0.22 if idx else 0.9, edgecolor=col[k], hatch=hatch, lw=1.0, zorder=1,
                           label=f"admissible region of v{k + 1}"))
    for i, v in placed.items():
        # the line through v_i: each D_ik sign picks one side of it
        u = np.asarray(v, dtype=float) / np.linalg.norm(v)
        ax.plot([-R * u[0], R * u[0]], [-R * u[1], R * u[1]], color=col[i], lw=0.6, ls=":", zorder=0)
        _arrow(ax, v, col[i], f"v{i + 1}", R=R)
    for k, v in (chosen or {}).items():
        _arrow(ax, v, col[k], f"v{k + 1}", lw=1.6, alpha=0.9, R=R, ls="--")
    ax.set_title(title, fontsize=9)
    if any(a is not None for a in arcs.values()):
        ax.legend(fontsize=8, loc="upper left")
    return arcs


# ---------------------------------------------------------------- figures

def _n_panels(m: int, n: int, faults: int, cap: int = 12) -> int:
    f = max(1, min(faults, m - n))
    return min(cap, 1 + math.comb(m, f))


#: Most tendons of a 2-joint design whose arcs (:func:`tolerance_arcs`, m × 720 sign tests of
#: C(m, 2) minors: ~m³/10⁴ s) the vectors panel draws: 60 tendons take ~18 s, 500 hours.
MAX_CONE_TENDONS = 60


def figure(design, kind: str = "all", limits: Limits | None = None, faults: int | None = None):
    """A matplotlib Figure of the requested kind (see the module notes)."""
    if kind not in KINDS:
        raise InputError(f"kind: expected one of {', '.join(KINDS)}, got {kind!r}", params=("kind",))
    d = _design(design)
    n, m = d.dof, d.tendons
    if n == 2 and kind in ("vectors", "all") and m > MAX_CONE_TENDONS:
        raise InputError(f"kind {kind}: the arcs of the vectors panel take {m} × 720 fault-tolerance tests of "
                         f"{math.comb(m, 2):,} minors each, too slow past {MAX_CONE_TENDONS} tendons (this design "
                         f"has {m}); use kind capacity or routing", params=("kind",))
    panels: list[str] = []
    if kind == "vectors":
        if n != 2:
            raise InputError(f"kind vectors needs a 2-joint design; this one has {n} joints "
                             "(use kind capacity or routing)", params=("kind",))
        fig, ax = plt.subplots(figsize=(5.6, 5.6))
        draw_vectors(ax, d)
        panels.append("vectors")
    elif kind == "routing":
        fig, ax = plt.subplots(figsize=(3.0 + 1.9 * n + 0.4 * m, 4.0))
        draw_routing(ax, d)
        panels.append("routing")
    elif kind == "capacity":
        if n == 2:
            fig, ax = plt.subplots(figsize=(5.6, 5.6))
            draw_capacity_2d(ax, d, limits, faults)
            panels.append("capacity-2d")
        elif n == 3:
            k = _n_panels(m, 3, d.faults if faults is None else faults)
            cols = min(4, k)
            rows = math.ceil(k / cols)
            fig = plt.figure(figsize=(12, 3.6 + 3.1 * rows))
            sf = fig.subfigures(2, 1, height_ratios=[3.6, 3.1 * rows])
            draw_capacity_sections(sf[0].subplots(1, 3), d, limits, faults)
            draw_capacity_3d(sf[1], d, limits, faults)
            panels += ["capacity-sections", "capacity-3d"]
        else:
            fig, ax = plt.subplots(figsize=(max(5.0, 0.45 * (m + 2)), 4.0))
            draw_capacity_bars(ax, d, limits, faults)
            panels.append("capacity-bars")
    else:  # all
        if n == 2:
            fig = plt.figure(figsize=(12, 7.2 + 2.4 + 2.9))
            sf = fig.subfigures(3, 1, height_ratios=[7.2, 2.4, 2.9])
            a1, a2 = sf[0].subplots(1, 2)
            sf[0].subplots_adjust(bottom=0.2, top=0.88)
            draw_vectors(a1, d)
            draw_capacity_2d(a2, d, limits, faults)
            draw_routing(sf[1].subplots(), d)
            draw_capacity_bars(sf[2].subplots(), d, limits, faults)
            panels += ["vectors", "capacity-2d", "routing", "capacity-bars"]
        else:
            if n == 3:
                k = _n_panels(m, 3, d.faults if faults is None else faults)
                rows = math.ceil(k / min(4, k))
                fig = plt.figure(figsize=(12, 2.4 + 3.0 + 3.6 + 3.1 * rows))
                sf = fig.subfigures(4, 1, height_ratios=[2.4, 3.0, 3.6, 3.1 * rows])
            else:
                fig = plt.figure(figsize=(12, 1.6 + 0.25 * n + 3.4))
                sf = fig.subfigures(2, 1, height_ratios=[1.6 + 0.25 * n, 3.4])
            draw_routing(sf[0].subplots(), d)
            draw_capacity_bars(sf[1].subplots(), d, limits, faults)
            panels += ["routing", "capacity-bars"]
            if n == 3:
                draw_capacity_sections(sf[2].subplots(1, 3), d, limits, faults)
                draw_capacity_3d(sf[3], d, limits, faults)
                panels += ["capacity-sections", "capacity-3d"]
    title = d.name or f"{n} joints, {m} tendons"
    if kind == "all":
        fig.suptitle(title, fontsize=12, fontweight="bold", y=1.035 if n >= 3 else 1.0)
    fig._synth_panels = tuple(panels)  # noqa: SLF001 - read back by plot()
    return fig


#: Largest raster figure drawn (pixels): the renderer takes about 32 bytes a pixel, so 100 million
#: is ~3 GB; a 3-joint design's full figure at --dpi 1200 would be 263 million (8 GB, minutes).
MAX_FIGURE_PIXELS = 100_000_000
#: Suffixes of vector formats, whose size in bytes does not grow with the dpi.
VECTOR_SUFFIXES = (".pdf", ".svg", ".svgz", ".eps", ".ps", ".pgf")


def check_figure_format(fmt: str) -> str:
    """Refuse, before any drawing, a figure format matplotlib cannot write here (``fmt``: the suffix).

    A .pgf figure needs the LaTeX program of ``pgf.texsystem`` (xelatex): without it
    matplotlib fails only when it writes the file.
    """
    import shutil

    from matplotlib.backend_bases import FigureCanvasBase

    types = FigureCanvasBase.get_supported_filetypes()
    if fmt not in types:
        raise InputError(f"-o: Format {fmt!r} is not supported (supported formats: {', '.join(sorted(types))})")
    tex = matplotlib.rcParams["pgf.texsystem"]
    if fmt == "pgf" and shutil.which(tex) is None:
        raise InputError(f"-o: a .pgf figure needs {tex} (LaTeX), which is not installed; use .pdf, .svg or .png")
    return fmt


def plot(design, path: str | Path, kind: str = "all", limits: Limits | None = None,
         faults: int | None = None, dpi: int = DPI) -> PlotResult:
    """Draw and write a PNG (or any format matplotlib knows from the suffix)."""
    p = Path(path)
    if not p.suffix:
        such = p.with_name("figure.png") if p.name.startswith(".") else f"{p}.png"   # ".png" is a name, no suffix
        raise InputError(f"-o: {p} has no suffix; give a file name such as {such}")
    check_figure_format(p.suffix.lower().lstrip("."))
    fig = figure(design, kind, limits, faults)
    w_in, h_in = fig.get_size_inches()
    px = w_in * dpi * h_in * dpi
    if p.suffix.lower() not in VECTOR_SUFFIXES and px > MAX_FIGURE_PIXELS:
        plt.close(fig)
        raise InputError(f"--dpi {dpi}: this figure would be about {w_in * dpi:,.0f}×{h_in * dpi:,.0f} px, more "
                         f"than {MAX_FIGURE_PIXELS / 1e6:.0f} million (about {32 * px / 2 ** 30:.0f} GB to draw); "
                         f"use a lower --dpi (at most {int((MAX_FIGURE_PIXELS / (w_in * h_in)) ** 0.5)} here) "
                         "or a .pdf/.svg file")
    try:
        fig.savefig(p, dpi=dpi, bbox_inches="tight")
    except OSError as e:
        raise InputError(f"-o: cannot write {p} ({e.strerror})") from None
    except ValueError as e:
        raise InputError(f"-o: {e}") from None
    finally:
        plt.close(fig)
    w = h = 0
    if p.suffix.lower() == ".png":
        import matplotlib.image as mpimg

        img = mpimg.imread(p)
        h, w = img.shape[:2]
    return PlotResult(str(p), kind, int(w), int(h), getattr(fig, "_synth_panels", ()))
