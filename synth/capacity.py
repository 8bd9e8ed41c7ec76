"""Torque capacity by hyperplane shifting.

With tensions in [t_min, t_max] the producible torques form the zonotope
Z = {Bξ : t_min ≤ ξ_j ≤ t_max}. Its facets are normal to the hyperplanes
spanned by n−1 independent columns, so the radius of the largest
origin-centred ball in Z is the minimum over those unit normals ±u of the
support function h(u) = Σ_j max(t_max uᵀb_j, t_min uᵀb_j). When the origin is
outside Z the same minimum is negative: minus the largest distance by which
the origin lies beyond a facet plane.

A broken tendon carries no tension at all, so its column is removed (with
t_min > 0 this is not the same as setting its tension to t_min, and removing
a tendon can even *raise* the radius; that is why the fault-tolerant capacity
is the minimum over all failure sets of size ≤ k, not only of size k). When
the remaining columns span less than Rⁿ, Z is flat: the radius is 0 if the
origin lies in Z and negative otherwise (the same measure taken inside the
span of the remaining columns).

>>> import numpy as np
>>> rep = capacity_profile(np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]]), 0.0, 1.0, 1)
>>> rep.capacity_radius, rep.fault_tolerant_capacity, rep.worst_failure
(1.0, 0.0, (0,))
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .combinatorics import MinorIndex, minor_index
from .minors import float_minors, hadamard_bounds, sign_threshold


#: A radius within this fraction of t_max·Σ‖b_j‖ (the largest a support value can be) is
#: reported as exactly 0: the sums of about m float terms carry errors of a few ulps of
#: that scale, and an origin exactly on a facet (which happens with round numbers, e.g.
#: the paper's Fig. 2 with t_min = 0.1 after tendon 1 breaks) would otherwise print 2e-16.
RADIUS_ZERO = 1e-12


@dataclass(frozen=True)
class CapacityReport:
    """Capacity radii (float margins): no failure, worst over failures, and per failure set."""

    capacity_radius: float             # no failure
    fault_tolerant_capacity: float     # min over |F| <= k
    worst_failure: tuple[int, ...]     # attaining F (0-based)
    per_failure: dict[tuple[int, ...], float]


def _hyperplane_normals(Bf: np.ndarray, mi: MinorIndex) -> np.ndarray:
    """‖cofactor normal‖ of each (n−1)-set: sqrt det(B_Sᵀ B_S) (Cauchy–Binet)."""
    n = Bf.shape[0]
    if n == 1:
        return np.ones(len(mi.hyper))
    sub = Bf.T[mi.hyper]                              # (H, n−1, n): the columns of each S
    gram = sub @ sub.transpose(0, 2, 1)
    return np.sqrt(np.clip(np.linalg.det(gram), 0.0, None))


def _flat_radius(Bf: np.ndarray, alive: list[int], t_min: float, t_max: float) -> float:
    """Radius for remaining columns that span less than Rⁿ: 0 if 0 ∈ Z, else negative."""
    if t_min == 0 or not alive:
        return 0.0                       # ξ = 0 is allowed (or Z = {0}): the origin is in Z
    Ba = Bf[:, alive]
    U, s, _ = np.linalg.svd(Ba, full_matrices=False)
    d = int((s > s.max(initial=0.0) * max(Ba.shape) * np.finfo(float).eps).sum()) if s.size else 0
    if d == 0:
        return 0.0
    inner = capacity_profile(U[:, :d].T @ Ba, t_min, t_max, 0).capacity_radius
    return min(0.0, inner)


def capacity_profile(Bf: np.ndarray, t_min: float, t_max: float, max_faults: int,
                     values: np.ndarray | None = None, signs: np.ndarray | None = None,
                     failure_sets=None) -> CapacityReport:
    """Capacity radius for every failure set of size ≤ ``max_faults`` (or for ``failure_sets``).

    ``values``/``signs`` are the minors (lexicographic) if already known; with
    exact ``signs`` (from :func:`synth.minors.compute_minors`) the rank and
    independence decisions are exact, otherwise they are made in floating
    point with :func:`synth.minors.sign_threshold`.
    """
    Bf = np.asarray(Bf, dtype=float)
    n, m = Bf.shape
    mi = minor_index(n, m)
    if values is None:
        values = float_minors(Bf, mi.sets)
    if signs is None:
        had = hadamard_bounds(Bf, mi.sets)
        signs = np.where(np.abs(values) > sign_threshold(n) * had, np.sign(values), 0).astype(np.int8)
    vals = np.where(signs == 0, 0.0, values)
    safe = np.where(mi.ext_index >= 0, mi.ext_index, 0)
    side = vals[safe] * mi.ext_sign                       # (H, m) det[B_S, b_e]  (0 for e ∈ S)
    nz = (signs[safe] * mi.ext_sign) != 0                  # b_e strictly off span B_S (exact)
    cof = _hyperplane_normals(Bf, mi)
    indep = nz.any(axis=1) & (cof > 0)                     # S spans a hyperplane
    v = np.zeros_like(side)
    v[indep] = side[indep] / cof[indep, None]              # uᵀb_e for the unit normal u of S
    Gp = t_max * np.maximum(v, 0) + t_min * np.minimum(v, 0)     # contributions to h(+u)
    Gn = t_max * np.maximum(-v, 0) + t_min * np.minimum(-v, 0)   # contributions to h(−u)
    hp_all, hn_all, nz_all = Gp.sum(axis=1), Gn.sum(axis=1), nz.sum(axis=1)
    if failure_sets is None:
        failure_sets = [F for k in range(max_faults + 1) for F in combinations(range(m), k)]
    failure_sets = [tuple(sorted(F)) for F in failure_sets]
    asked = set(failure_sets)
    if () not in asked:
        failure_sets = [()] + failure_sets
    member = mi.hyper_member
    per: dict[tuple[int, ...], float] = {}
    for F in failure_sets:
        Fl = list(F)
        if F:
            rows = indep & ~member[:, Fl].any(axis=1)
            # S ∩ F = ∅ spans a hyperplane of the remaining columns iff one of them is off it
            rows &= (nz_all - nz[:, Fl].sum(axis=1)) > 0
        else:
            rows = indep
        if not rows.any():
            per[F] = _flat_radius(Bf, [e for e in range(m) if e not in F], t_min, t_max)
            continue
        if F:   # h after removing the broken columns: subtract their terms (only k columns are touched)
            hp = (hp_all - Gp[:, Fl].sum(axis=1))[rows]
            hn = (hn_all - Gn[:, Fl].sum(axis=1))[rows]
        else:
            hp, hn = hp_all[rows], hn_all[rows]
        per[F] = float(min(hp.min(), hn.min()))
    scale = max(abs(t_max), abs(t_min)) * float(np.linalg.norm(Bf, axis=0).sum())
    per = {F: (0.0 if abs(r) <= RADIUS_ZERO * scale else r) for F, r in per.items()}
    r0 = per[()]
    per = {F: r for F, r in per.items() if F in asked}
    worst = min(per, key=lambda F: (per[F], len(F), F))
    return CapacityReport(r0, per[worst], worst, per)
