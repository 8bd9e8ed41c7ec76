"""The force analysis of one posture: intact, after every loss of k tendons, robust, each verified.

>>> import numpy as np
>>> B = np.array([[1.0, -1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, -1.0, 1.0]])
>>> fa = analyse_forces(np.eye(2), B, 0.0, 1.0, faults=1)
>>> fa.worst_loss, round(fa.robust_fraction, 6), fa.verified
((4,), 0.125, True)
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from synth.analysis.capacity import failure_sets_problem
from synth.errors import InputError
from synth.forces.polytope import (
    MAX_HALFSPACES,
    ForceSet,
    check_inputs,
    force_halfspaces,
    force_scale,
    losses,
    polytope_from_halfspaces,
    robust_halfspaces,
)
from synth.forces.verify import DirectionalForce, SetCheck, max_force_along, verify_force_set


def round_down(x: float, digits: int = 4) -> float:
    """x rounded down (towards −∞) to ``digits`` significant digits: a guarantee printed is never larger.

    >>> round_down(0.123456), round_down(-0.123456)
    (0.1234, -0.1235)
    """
    if x == 0 or not math.isfinite(x):
        return x
    e = math.floor(math.log10(abs(x))) - digits + 1
    q = 10.0 ** e
    v = math.floor(x / q) * q
    if v > x:              # pragma: no cover - float of the division rounding up
        v -= q
    return float(f"{v:.{digits}g}") if float(f"{v:.{digits}g}") <= x else v


@dataclass(frozen=True)
class ForceAnalysis:
    """Force sets of a site at one posture: intact, after each loss of ``faults`` tendons, robust."""

    J: np.ndarray
    B: np.ndarray
    tension_min: np.ndarray
    tension_max: np.ndarray
    faults: int
    intact: ForceSet
    after: dict                      # loss (tuple) -> ForceSet, every loss of exactly ``faults`` tendons
    robust: ForceSet                 # robust to every loss of at most ``faults``
    direction: DirectionalForce | None = None
    direction_robust: tuple = ()     # (loss, DirectionalForce) the worst over the losses
    checks: dict = field(default_factory=dict)   # "intact" | "robust" | loss -> SetCheck
    tendon_names: tuple[str, ...] = ()
    limits_source: str = ""
    seconds: float = 0.0

    @property
    def dim(self) -> int:
        return self.J.shape[0]

    def fraction(self, s: ForceSet) -> float:
        v0 = self.intact.volume
        return s.volume / v0 if v0 > 0 else 0.0

    @property
    def robust_fraction(self) -> float:
        return self.fraction(self.robust)

    @property
    def worst_loss(self) -> tuple[int, ...] | None:
        """The loss that leaves the smallest volume (ties: the smaller ball radius, then the first)."""
        if not self.after:
            return None
        return min(self.after, key=lambda L: (self.after[L].volume, self.after[L].radius, L))

    @property
    def worst_loss_radius(self) -> tuple[int, ...] | None:
        """The loss that leaves the smallest ball inside."""
        if not self.after:
            return None
        return min(self.after, key=lambda L: (self.after[L].radius, self.after[L].volume, L))

    @property
    def verified(self) -> bool:
        ok = all(c.ok for c in self.checks.values()) and len(self.checks) == 2 + len(self.after)
        if self.direction is not None:
            ok = ok and self.direction.verified and all(d.verified for _, d in self.direction_robust)
        return ok

    def name(self, L) -> str:
        nm = self.tendon_names or tuple(str(j + 1) for j in range(self.B.shape[1]))
        return "+".join(nm[j] for j in L) if L else "none"

    def to_json(self) -> dict:
        def one(s: ForceSet, key) -> dict:
            c = self.checks.get(key)
            return {"lost": list(s.lost), "lost_names": [self.name((j,)) for j in s.lost],
                    "volume": s.volume, "fraction": self.fraction(s), "radius": s.radius,
                    "radius_verified_lower": None if c is None else c.radius_lower,
                    "flat": s.flat, "empty": s.empty, "vertices": s.vertices.tolist(),
                    "check": None if c is None else c.to_json()}
        out = {"dimension": self.dim, "jacobian": self.J.tolist(), "structure_matrix": self.B.tolist(),
               "tension_min": self.tension_min.tolist(), "tension_max": self.tension_max.tolist(),
               "limits_source": self.limits_source, "tendon_names": list(self.tendon_names),
               "faults": self.faults, "intact": one(self.intact, "intact"),
               "after_loss": [one(s, L) for L, s in self.after.items()],
               "robust": {**one(self.robust, "robust"), "robust_to": self.faults},
               "robust_fraction": self.robust_fraction,
               "worst_loss": None if self.worst_loss is None else list(self.worst_loss),
               "worst_loss_names": None if self.worst_loss is None else [self.name((j,)) for j in self.worst_loss],
               "worst_loss_by_radius": None if self.worst_loss_radius is None else list(self.worst_loss_radius),
               "verified": self.verified, "seconds": self.seconds}
        if self.direction is not None:
            out["direction"] = self.direction.to_json()
            out["direction_after_loss"] = [{"lost": list(L), **d.to_json()} for L, d in self.direction_robust]
            vals = [d.lower for _, d in self.direction_robust]
            out["direction_robust_max_force"] = (None if any(v is None for v in vals) or not vals
                                                 else min(vals))
        return out


def analyse_forces(J, B, tension_min=0.0, tension_max=1.0, faults: int = 1, direction=None,
                   verify: bool = True, tendon_names=(), limits_source: str = "") -> ForceAnalysis:
    """The force sets of a site: intact, after every loss of ``faults`` tendons, and the robust set.

    Parameters
    ----------
    J : translational Jacobian of the site, d × n (2 or 3 force components, n joints).
    B : structure matrix, n × m.
    tension_min, tension_max : tension limits, scalars or one per tendon.
    faults : k; the sets after every loss of exactly k tendons, and the set robust to at most k.
    direction : a force direction (d components): the largest force along it, intact and after the
        worst loss, each an LP with tensions and a dual bound.
    verify : check every set independently (:func:`synth.forces.verify.verify_force_set`).

    Returns
    -------
    ForceAnalysis

    Raises
    ------
    InputError : shapes, limits, a rank-deficient Jacobian, too many losses.
    """
    t0 = time.monotonic()
    J, B, lo, hi = check_inputs(J, B, tension_min, tension_max)
    n, m = B.shape
    if isinstance(faults, bool) or not isinstance(faults, int) or faults < 0:
        raise InputError(f"faults: expected a non-negative integer, got {faults!r}", params=("faults",))
    if faults > m:
        raise InputError(f"faults: {faults} losses of {m} tendons is impossible; give at most {m}",
                         params=("faults",))
    why = failure_sets_problem(m, faults)
    if why:
        raise InputError(why, params=("faults",))
    if tendon_names and len(tendon_names) != m:
        raise InputError(f"tendon_names: {len(tendon_names)} names for {m} tendons", params=("tendon_names",))
    total = sum(2 * math.comb(m - len(L), n - 1) for L in losses(m, faults))
    if total > MAX_HALFSPACES:
        raise InputError(f"faults: {n} joints and {m} tendons with {faults} loss(es) give about {total:,} halfspaces, "
                         f"more than {MAX_HALFSPACES:,}; give fewer faults, or fewer joints (--joints)",
                         params=("faults",))
    scale = force_scale(J, B, hi, lo)
    parts = {L: force_halfspaces(J, B, lo, hi, L) for L in losses(m, faults)}
    intact = polytope_from_halfspaces(*parts[()], scale)
    hint = intact.vertices
    after = {L: polytope_from_halfspaces(*parts[L], scale, lost=L, hint=hint)
             for L in losses(m, faults, exactly=True)} if faults else {}
    A = np.vstack([p[0] for p in parts.values()])
    b = np.concatenate([p[1] for p in parts.values()])
    robust = polytope_from_halfspaces(A, b, scale, robust_to=faults, hint=hint)
    dirf, dir_after = None, ()
    if direction is not None:
        dirf = max_force_along(J, B, lo, hi, direction)
        dir_after = (((), dirf),) + tuple((L, max_force_along(J, B, lo, hi, direction, L))
                                          for L in losses(m, faults) if L)
    checks: dict = {}
    if verify:
        checks["intact"] = verify_force_set(J, B, lo, hi, intact)
        for L, s in after.items():
            checks[L] = verify_force_set(J, B, lo, hi, s)
        alive_sets = [[j for j in range(m) if j not in L] for L in parts]
        checks["robust"] = verify_force_set(J, B, lo, hi, robust, alive_sets)
    return ForceAnalysis(J, B, lo, hi, faults, intact, after, robust, dirf, dir_after, checks,
                         tuple(tendon_names), limits_source, time.monotonic() - t0)


def robust_halfspace_set(J, B, lo, hi, k: int) -> ForceSet:
    """The robust set alone (no per-loss sets): for design objectives and workspaces."""
    J, B, lo, hi = check_inputs(J, B, lo, hi)
    A, b = robust_halfspaces(J, B, lo, hi, k)
    return polytope_from_halfspaces(A, b, force_scale(J, B, hi, lo), robust_to=k)
