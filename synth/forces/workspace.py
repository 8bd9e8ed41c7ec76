"""Force sets over a workspace: the robust fraction and the worst loss at every posture.

Postures are sampled as by :func:`synth.models.workspace.sample_postures` (scrambled Sobol or a
grid over the joints' ranges). At each posture B(q) (MuJoCo's tendon Jacobian) and the site's
J(q) give the intact set, the set after every loss of ``faults`` tendons and the robust set
(:mod:`synth.forces.polytope`). Per posture one LP checks that the robust set's vertices are
balanced after every loss, so the robust volume is a proved lower bound and, the intact set's
halfspaces being valid for it by construction, the robust fraction printed is one too. The
worst posture (smallest robust fraction) is analysed again in full
(:func:`synth.forces.analyse.analyse_forces`, every set verified).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.forces.analyse import ForceAnalysis, analyse_forces
from synth.forces.polytope import (
    MAX_HALFSPACES,
    RANK_TOL,
    check_inputs,
    force_halfspaces,
    force_scale,
    losses,
    polytope_from_halfspaces,
)
from synth.forces.verify import RESIDUAL_TOL, balanced_after_losses
from synth.numfmt import fmt_down
from synth.progress import Progress

#: Default time budget of a force workspace (s); --time-limit overrides it.
DEFAULT_TIME = 600.0

#: Most postures of a force workspace (each a few milliseconds).
MAX_POSTURES = 200_000


@dataclass(frozen=True)
class PostureForces:
    """The figures of one posture."""

    intact_volume: float
    robust_volume: float
    robust_radius: float
    worst_loss: tuple[int, ...] | None
    worst_loss_fraction: float
    checked: bool                   # the robust set's vertices are balanced after every loss (LP)
    singular: bool = False          # the site cannot move along some force direction here (no figures)

    @property
    def robust_fraction(self) -> float:
        if self.singular:
            return float("nan")
        return self.robust_volume / self.intact_volume if self.intact_volume > 0 else 0.0


def posture_forces(J, B, lo, hi, faults: int = 1, check: bool = True) -> PostureForces:
    """Intact and robust volumes, the ball inside the robust set, the loss that leaves least (one posture)."""
    J, B, lo, hi = check_inputs(J, B, lo, hi)
    n, m = B.shape
    total = sum(2 * math.comb(m - len(L), n - 1) for L in losses(m, faults))
    if total > MAX_HALFSPACES:
        raise InputError(f"faults: {n} joints and {m} tendons with {faults} loss(es) give about {total:,} "
                         f"halfspaces per posture, more than {MAX_HALFSPACES:,}; give fewer faults or joints",
                         params=("faults",))
    scale = force_scale(J, B, hi, lo)
    parts = {L: force_halfspaces(J, B, lo, hi, L) for L in losses(m, faults)}
    intact = polytope_from_halfspaces(*parts[()], scale)
    worst, wv = None, np.inf
    for L in losses(m, faults, exactly=True) if faults else []:
        s = polytope_from_halfspaces(*parts[L], scale, lost=L, hint=intact.vertices)
        if s.volume < wv:
            worst, wv = L, s.volume
    A = np.vstack([p[0] for p in parts.values()])
    b = np.concatenate([p[1] for p in parts.values()])
    robust = polytope_from_halfspaces(A, b, scale, robust_to=faults, hint=intact.vertices)
    ok = True
    if check and len(robust.vertices):
        ok = balanced_after_losses(J, B, lo, hi, robust.vertices,
                                   [[j for j in range(m) if j not in L] for L in parts]) <= RESIDUAL_TOL
    frac = wv / intact.volume if intact.volume > 0 and worst is not None else 1.0
    return PostureForces(intact.volume, robust.volume, robust.radius, worst, frac, ok)


@dataclass(frozen=True)
class ForceWorkspace:
    """A force workspace map: one row per posture, the summary, the worst posture analysed in full."""

    model: str
    site: str
    sampler: str
    sampled_joints: tuple[str, ...]
    values: np.ndarray
    tendon_names: tuple[str, ...]
    rows: tuple[PostureForces, ...]
    requested: int
    complete: bool
    seconds: float
    faults: int
    worst: int | None
    worst_posture: dict
    worst_analysis: ForceAnalysis | None = None
    extra: dict = field(default_factory=dict)

    @property
    def count(self) -> int:
        return len(self.rows)

    @property
    def verified(self) -> bool:
        return all(r.checked for r in self.rows) and (self.worst_analysis is None or self.worst_analysis.verified)

    def fractions(self) -> np.ndarray:
        """Robust fraction per posture (NaN at a singular posture)."""
        return np.array([r.robust_fraction for r in self.rows])

    @property
    def singular(self) -> int:
        return sum(r.singular for r in self.rows)

    def worst_loss_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for r in self.rows:
            if r.singular:
                continue
            k = "+".join(self.tendon_names[j] for j in r.worst_loss) if r.worst_loss else "none"
            out[k] = out.get(k, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: -kv[1]))

    def to_json(self) -> dict[str, Any]:
        fr = self.fractions()
        fr = fr[np.isfinite(fr)]
        return {"singular_postures": self.singular, "model": self.model, "site": self.site, "postures": self.count, "requested": self.requested,
                "complete": self.complete, "sampler": self.sampler, "sampled_joints": list(self.sampled_joints),
                "faults": self.faults,
                "robust_fraction_min": float(fr.min()) if len(fr) else None,
                "robust_fraction_median": float(np.median(fr)) if len(fr) else None,
                "robust_fraction_max": float(fr.max()) if len(fr) else None,
                "robust_empty_or_flat": int((fr == 0).sum()),
                "worst_loss_counts": self.worst_loss_counts(),
                "worst_posture": self.worst_posture,
                "worst_analysis": None if self.worst_analysis is None else self.worst_analysis.to_json(),
                "checked_postures": int(sum(r.checked for r in self.rows)),
                "verified": self.verified, "seconds": round(self.seconds, 3)}

    def csv_text(self) -> str:
        head = list(self.sampled_joints) + ["intact_volume", "robust_volume", "robust_fraction", "robust_radius",
                                            "worst_loss", "worst_loss_fraction", "checked", "singular"]
        lines = [",".join(_q(h) for h in head)]
        for v, r in zip(self.values, self.rows):
            wl = "+".join(self.tendon_names[j] for j in r.worst_loss) if r.worst_loss else ""
            lines.append(",".join([repr(float(x)) for x in v] + [
                repr(float(r.intact_volume)), repr(float(r.robust_volume)), repr(float(r.robust_fraction)),
                repr(float(r.robust_radius)), _q(wl), repr(float(r.worst_loss_fraction)), "1" if r.checked else "0",
                "1" if r.singular else "0"]))
        return "\n".join(lines) + "\n"

    def text(self) -> str:
        fr = self.fractions()
        fr = fr[np.isfinite(fr)]
        lines = [f"{self.model}: site {self.site}, force sets over {self.count} postures"
                 + ("" if self.complete else f" of {self.requested} (stopped by the time limit)"),
                 f"  {'sampler':<16} {self.sampler} over {', '.join(self.sampled_joints)}"]
        if self.singular:
            lines.append(f"  {'singular':<16} {self.singular} postures where the site cannot move along some "
                         "direction (the force there is held by the structure, unbounded): left out")
        if len(fr):
            pct = lambda x: fmt_down(100 * Fraction(float(x))) + " %"     # noqa: E731
            lines.append(f"  {'robust fraction':<16} min {pct(fr.min())}, median {pct(float(np.median(fr)))}, "
                         f"max {pct(fr.max())} of the intact volume (robust to {self.faults} loss"
                         f"{'es' if self.faults != 1 else ''}); {int((fr == 0).sum())} postures with none")
            wl = ", ".join(f"{k} at {v}" for k, v in list(self.worst_loss_counts().items())[:8])
            lines.append(f"  {'worst loss':<16} {wl} postures")
            wp = "  ".join(f"{k}={v:.4g}" for k, v in self.worst_posture.items())
            lines.append(f"  {'worst posture':<16} {wp}: robust fraction {pct(self.rows[self.worst].robust_fraction)}")
            nck = sum(r.checked for r in self.rows)
            lines.append(f"  {'verified' if self.verified else 'NOT verified':<16} robust-set vertices balanced "
                         f"after every loss at {nck} of {self.count} postures (one LP each); the worst posture "
                         + ("in full" if self.worst_analysis is not None and self.worst_analysis.verified
                            else "NOT verified"))
        lines.append(f"  {'time':<16} {self.seconds:.1f} s")
        return "\n".join(lines)


def _q(s: str) -> str:
    return '"' + s.replace('"', '""') + '"' if any(c in s for c in ',"\n') else s


def force_workspace(path, site: str, joints=None, keyframe=None, posture=None, samples=None, grid=None,
                    seed: int = 0, faults: int = 1, tension_min=None, tension_max=None,
                    time_limit: float | None = None, sample_rows=None, progress: bool = True,
                    check: bool = True) -> ForceWorkspace:
    """Map the robust fraction and the worst loss over sampled postures of a MuJoCo site."""
    from synth.forces.model import force_axes, site_jacobian, tension_arrays
    from synth.models.check import select
    from synth.models.limits import model_tension_limits
    from synth.models.mujoco import TendonModel, parse_names, parse_posture, read_model
    from synth.models.workspace import sample_postures

    t0 = time.monotonic()
    limit = DEFAULT_TIME if time_limit is None else time_limit
    if limit <= 0:
        raise InputError(f"time_limit: expected a positive number of seconds, got {limit:g}", params=("time_limit",))
    tm = path if isinstance(path, TendonModel) else read_model(path)
    vals = parse_posture(posture) if isinstance(posture, str) else (posture or {})
    q0 = tm.posture(vals, keyframe)
    jn = parse_names(joints, "--joints") if isinstance(joints, str) else joints
    rows, cols, _ = select(tm, jn, q0)
    if isinstance(faults, bool) or not isinstance(faults, int) or not 0 <= faults <= len(cols):
        raise InputError(f"faults: expected 0 to {len(cols)} losses of the {len(cols)} pulling elements, got {faults!r}",
                         params=("faults",))
    lo, hi, _src = model_tension_limits(tm, cols)
    lo, hi, _src = tension_arrays(lo, hi, len(cols), tension_min, tension_max, _src)
    srows = rows if sample_rows is None else sample_rows
    if samples is not None and samples > MAX_POSTURES:
        raise InputError(f"samples: at most {MAX_POSTURES:,} postures, got {samples:,}", params=("samples",))
    Q, V, how = sample_postures(tm, srows, q0, samples, grid, seed)
    if len(Q) > MAX_POSTURES:
        raise InputError(f"grid: {len(Q):,} postures is more than {MAX_POSTURES:,}; use fewer points per joint",
                         params=("grid",))
    deadline = t0 + 0.8 * limit
    Bs = tm.structure_matrices(Q, rows=rows, cols=cols, deadline=deadline)
    Js = np.stack([site_jacobian(tm, site, q, rows) for q in Q[:len(Bs)]])
    # the force components the site moves along somewhere (a planar chain never leaves its plane)
    keep = list(force_axes(np.abs(Js).max(axis=0) + 0.0 * Js[0]))
    out: list[PostureForces] = []
    bar = Progress(len(Bs), "force workspace") if progress else None
    nan = float("nan")
    for k in range(len(Bs)):
        if time.monotonic() > deadline:
            break
        J = Js[k][keep]
        sv = np.linalg.svd(J, compute_uv=False)
        if sv[-1] <= RANK_TOL * max(float(sv[0]), 1e-300):
            out.append(PostureForces(nan, nan, nan, None, nan, True, True))
        else:
            out.append(posture_forces(J, Bs[k], lo, hi, faults, check))
        if bar is not None:
            bar(k + 1)
    if bar is not None:
        bar.done()
    names = tuple(tm.elements[j].name for j in cols)
    fr = np.array([r.robust_fraction for r in out])
    fin = np.isfinite(fr)
    worst = int(np.flatnonzero(fin)[np.argmin(fr[fin])]) if fin.any() else None
    wp = {} if worst is None else {tm.joints[i].name: float(V[worst, c]) for c, i in enumerate(srows)}
    wa = None
    if worst is not None:
        wa = analyse_forces(Js[worst][keep], Bs[worst], lo, hi, faults=faults, tendon_names=names)
    return ForceWorkspace(tm.path, site, how, tuple(tm.joints[i].name for i in srows), V[:len(out)], names,
                          tuple(out), len(Q), len(out) == len(Q), time.monotonic() - t0, faults, worst, wp, wa)
