"""Torque capacity by hyperplane shifting.

With tensions in [t_min, t_max] the producible torques form the zonotope
Z = {Bξ}. Its facets are normal to the hyperplanes spanned by n−1
independent columns, so the radius of the largest origin-centred ball in Z
is min over those unit normals ±u of the support function
h(u) = Σ_j max(t_max uᵀb_j, t_min uᵀb_j) (negative when 0 ∉ Z). A broken
tendon carries no tension: its column is removed. The fault-tolerant
capacity is the smallest radius over all failure sets of size ≤ k.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from .combinatorics import MinorIndex, minor_index
from .minors import float_minors


@dataclass(frozen=True)
class CapacityReport:
    capacity_radius: float             # no failure
    fault_tolerant_capacity: float     # min over |F| <= k
    worst_failure: tuple[int, ...]     # attaining F (0-based)
    per_failure: dict[tuple[int, ...], float]


def _hyperplane_normals(Bf: np.ndarray, mi: MinorIndex) -> np.ndarray:
    """‖cofactor normal‖ of each (n−1)-set: sqrt det(B_Sᵀ B_S) (Cauchy–Binet)."""
    n = Bf.shape[0]
    if n == 1:
        return np.ones(len(mi.hyper))
    sub = np.transpose(Bf[:, mi.hyper], (1, 0, 2))  # (H, n, n-1)
    gram = np.einsum("hik,hil->hkl", sub, sub)
    return np.sqrt(np.clip(np.linalg.det(gram), 0.0, None))


def capacity_profile(Bf: np.ndarray, t_min: float, t_max: float, max_faults: int,
                     values: np.ndarray | None = None, signs: np.ndarray | None = None,
                     failure_sets=None) -> CapacityReport:
    """Capacity radius for every failure set of size ≤ ``max_faults``.

    ``values``/``signs`` are the minors (lexicographic) if already known; with
    exact ``signs`` the rank and independence decisions are exact.
    """
    n, m = Bf.shape
    mi = minor_index(n, m)
    if values is None:
        values = float_minors(Bf, mi.sets)
    if signs is None:
        had = np.prod(np.linalg.norm(Bf, axis=0)[mi.sets], axis=1)
        signs = np.where(np.abs(values) > 1e-12 * np.maximum(had, 1e-300), np.sign(values), 0).astype(np.int8)
    vals = np.where(signs == 0, 0.0, values)
    safe = np.where(mi.ext_index >= 0, mi.ext_index, 0)
    side = np.where(mi.ext_index >= 0, vals[safe] * mi.ext_sign, 0.0)      # (H, m) det[B_S, b_e]
    sside = np.where(mi.ext_index >= 0, signs[safe] * mi.ext_sign, 0)
    cof = _hyperplane_normals(Bf, mi)
    indep = (sside != 0).any(axis=1) & (cof > 0)
    v = np.zeros_like(side)
    v[indep] = side[indep] / cof[indep, None]
    Gp = t_max * np.maximum(v, 0) + t_min * np.minimum(v, 0)     # contributions to h(+u)
    Gn = t_max * np.maximum(-v, 0) + t_min * np.minimum(-v, 0)   # contributions to h(−u)
    hp_all, hn_all = Gp.sum(axis=1), Gn.sum(axis=1)
    if failure_sets is None:
        failure_sets = [F for k in range(max_faults + 1) for F in combinations(range(m), k)]
    member = np.zeros((len(mi.hyper), m), dtype=bool)
    if n > 1:
        member[np.repeat(np.arange(len(mi.hyper)), n - 1), mi.hyper.ravel()] = True
    minor_member = np.zeros((mi.size, m), dtype=bool)
    minor_member[np.repeat(np.arange(mi.size), n), mi.sets.ravel()] = True
    per = {}
    for F in failure_sets:
        F = tuple(F)
        Fl = list(F)
        if F:
            alive_minor = ~minor_member[:, Fl].any(axis=1)
        else:
            alive_minor = np.ones(mi.size, dtype=bool)
        if not (signs[alive_minor] != 0).any():
            per[F] = 0.0   # remaining tendons span less than Rⁿ: no ball of positive radius
            continue
        rows = indep & (~member[:, Fl].any(axis=1) if F else True)
        rows &= (sside[:, [e for e in range(m) if e not in F]] != 0).any(axis=1)
        hp = hp_all[rows] - (Gp[rows][:, Fl].sum(axis=1) if F else 0.0)
        hn = hn_all[rows] - (Gn[rows][:, Fl].sum(axis=1) if F else 0.0)
        per[F] = float(min(hp.min(), hn.min()))
    r0 = per.get((), None)
    if r0 is None:
        r0 = capacity_profile(Bf, t_min, t_max, 0, values, signs).capacity_radius
    worst = min(per, key=lambda F: (per[F], len(F), F))
    return CapacityReport(r0, per[worst], worst, per)
