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

import math
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from synth.errors import InputError
from synth.signs.combinatorics import MinorIndex, minor_index
from synth.signs.minors import float_minors, hadamard_bounds, sign_threshold

#: Largest C(m, n−1)·m (hyperplane × tendon table) analysed exactly, here and by
#: :func:`synth.analysis.analyse.analyse`: the tables take ~20 bytes per entry, so this keeps
#: memory near 250 MB; (8, 20) needs 1.6 million, (8, 24) 8.1 million.
MAX_HYPERPLANE_ENTRIES = 12_000_000

#: A radius within this fraction of t_max·Σ‖b_j‖ (the largest a support value can be) is
#: reported as exactly 0: the sums of about m float terms carry errors of a few ulps of
#: that scale, and an origin exactly on a facet (which happens with round numbers, e.g.
#: the paper's Fig. 2 with t_min = 0.1 after tendon 1 breaks) would otherwise print 2e-16.
RADIUS_ZERO = 1e-12

#: Most failure sets (every set of at most ``faults`` broken tendons) whose capacity, or paper
#: criterion in :func:`synth.analysis.analyse.analyse`, is evaluated: about 0.2 ms (capacity)
#: and 0.6 ms (criterion) a set, so at most ~20 s; 20 tendons with 5 faults are 21,700 sets,
#: while 1 joint × 40 tendons with 19 faults would be 3e11 (hours without this guard).
MAX_FAILURE_SETS = 25_000


def failure_sets_problem(m: int, faults: int) -> str | None:
    """Why the failure sets of at most ``faults`` of ``m`` tendons are too many to evaluate, or None.

    The message starts with ``faults`` (``InputError.params``: the CLI shows ``--faults``).

    >>> failure_sets_problem(20, 5) is None
    True
    >>> failure_sets_problem(40, 19)
    'faults: 19 broken of 40 tendons is more than 25,000 failure sets to evaluate (20 tendons with 5 broken are 21,700); give a smaller number'
    """
    total = 0
    for k in range(max(0, min(faults, m)) + 1):
        total += math.comb(m, k)
        if total > MAX_FAILURE_SETS:
            return (f"faults: {faults} broken of {m} tendons is more than {MAX_FAILURE_SETS:,} failure sets to "
                    "evaluate (20 tendons with 5 broken are 21,700); give a smaller number")
    return None


@dataclass(frozen=True)
class CapacityReport:
    """Capacity radii (float margins): no failure, worst over failures, and per failure set."""

    capacity_radius: float             # no failure
    fault_tolerant_capacity: float     # min over |F| <= k
    worst_failure: tuple[int, ...]     # attaining F (0-based)
    per_failure: dict[tuple[int, ...], float]


def _scaled_report(rep: CapacityReport, t_max: float) -> CapacityReport:
    """Radii of a unit-tension report times ``t_max``; an overflow is an input error, not inf."""
    def mul(r: float) -> float:
        v = r * t_max
        if not math.isfinite(v):
            raise InputError(f"capacity: tension_max {t_max:g} times the moment arms exceeds the float range "
                             f"(radius {r:g} per unit tension); use smaller units")
        return v
    per = {F: mul(r) for F, r in rep.per_failure.items()}
    return CapacityReport(mul(rep.capacity_radius), mul(rep.fault_tolerant_capacity), rep.worst_failure, per)


def _hyperplane_normals(Bf: np.ndarray, mi: MinorIndex, side: np.ndarray | None = None) -> np.ndarray:
    """‖cofactor normal u_S‖ of each (n−1)-set S.

    sqrt det(B_Sᵀ B_S) (Cauchy–Binet), per S. For many hyperplanes with B of
    full row rank and well conditioned, u_S is instead recovered from the
    minors already known, Bᵀu_S = (det[B_S, b_e])_e, as u_S = U Σ⁻¹ Vᵀ side_S
    (one matrix product, ten times faster; agrees to ~1e-12 relative).
    """
    n = Bf.shape[0]
    if n == 1:
        return np.ones(len(mi.hyper))
    if side is not None and len(mi.hyper) > 20_000:
        U, sv, Vt = np.linalg.svd(Bf, full_matrices=False)
        if sv[-1] > sv[0] * 1e-6:          # κ(B) < 1e6: the product loses at most ~1e-10 relative
            return np.linalg.norm((side @ Vt.T) / sv, axis=1)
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
                     failure_sets=None, *, side_signs: np.ndarray | None = None) -> CapacityReport:
    """Capacity radius for every failure set of size ≤ ``max_faults`` (or for ``failure_sets``).

    The capacity radius is the radius of the largest origin-centred ball of torques the
    tendons still produce with tensions in [t_min, t_max] (negative when the origin is
    outside); the fault-tolerant capacity is its minimum over the failure sets.

    Parameters
    ----------
    Bf : the structure matrix (n × m floats).
    t_min, t_max : tension limits.
    max_faults : failure sets of size 0 … max_faults are evaluated.
    values, signs : the minors (lexicographic) if already known; with exact ``signs`` (from
        :func:`synth.signs.minors.compute_minors`) the rank and independence decisions are
        exact, otherwise they are made in floating point with
        :func:`synth.signs.minors.sign_threshold`.
    failure_sets : evaluate these (0-based tuples) instead.
    side_signs : the exact hyperplane sides if known (:attr:`synth.signs.chirotope.HyperplaneCounts.sides`).

    Returns
    -------
    CapacityReport : ``capacity_radius`` (nothing broken), ``fault_tolerant_capacity`` and
        ``worst_failure``.

    Raises
    ------
    InputError : limits that overflow the capacity (a radius beyond what a float holds), or a size
        past :data:`MAX_HYPERPLANE_ENTRIES`.

    Examples
    --------
    >>> import numpy as np
    >>> r = capacity_profile(np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]]), 0.0, 1.0, 0)
    >>> r.capacity_radius
    1.0
    """
    Bf = np.asarray(Bf, dtype=float)
    if not (math.isfinite(t_min) and math.isfinite(t_max) and 0 <= t_min < t_max):
        raise InputError(f"capacity: tensions need 0 <= tension_min < tension_max (finite), got "
                         f"[{t_min!r}, {t_max!r}]")
    if t_max != 1.0:
        # The radius is homogeneous in the tensions: r(t_min, t_max) = t_max·r(t_min/t_max, 1).
        # Computing at unit scale keeps t_max = 1e308 from overflowing the support sums.
        rep = capacity_profile(Bf, t_min / t_max, 1.0, max_faults, values, signs, failure_sets,
                               side_signs=side_signs)
        return _scaled_report(rep, t_max)
    n, m = Bf.shape
    hyp = math.comb(m, n - 1) if n >= 1 else 0
    if hyp * m > MAX_HYPERPLANE_ENTRIES:
        raise InputError(f"capacity: {n} joints × {m} tendons have "
                         f"{'more than 1e30' if hyp >= 10 ** 30 else f'{hyp:,}'} hyperplanes, more than the "
                         f"capacity computation handles ({MAX_HYPERPLANE_ENTRIES:,} hyperplane × tendon pairs, "
                         f"e.g. 8 × 24); 'synth check --method lp' gives each joint's torque range at any size")
    mi = minor_index(n, m)
    if values is None:
        values = float_minors(Bf, mi.sets)
    if signs is None:
        had = hadamard_bounds(Bf, mi.sets)
        signs = np.where(np.abs(values) > sign_threshold(n) * had, np.sign(values), 0).astype(np.int8)
    vals = np.where(signs == 0, 0.0, values)
    side = vals[mi.ext_safe] * mi.ext_sign              # (H, m) det[B_S, b_e] = |u_S|·uᵀb_e  (0 for e ∈ S)
    if side_signs is None:
        side_signs = signs[mi.ext_safe] * mi.ext_sign
    nz = side_signs != 0                                 # b_e strictly off span B_S (exact)
    nz_all = nz.sum(axis=1)
    cof = _hyperplane_normals(Bf, mi, side if signs.any() else None)
    indep = (nz_all > 0) & (cof > 0)                       # S spans a hyperplane
    inv = np.divide(1.0, cof, out=np.zeros_like(cof), where=indep)
    # h(±u) = Σ_e max(t_max·x_e, t_min·x_e) with x_e = ±uᵀb_e; since 0 ≤ t_min < t_max this is
    # h(+u) = t_max·P + t_min·N and h(−u) = −(t_min·P + t_max·N), P/N the sums of the
    # positive/negative x_e. Only the row sums are kept; a failure subtracts its k columns.
    pos_all = np.maximum(side, 0.0).sum(axis=1)
    tot_all = side.sum(axis=1)

    def support(P: np.ndarray, T: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        N = T - P
        return (t_max * P + t_min * N) * c, -(t_min * P + t_max * N) * c

    if failure_sets is None:
        why = failure_sets_problem(m, max_faults)
        if why:
            raise InputError(why, params=("faults",))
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
        if F:
            sF = side[:, Fl]
            P = (pos_all - np.maximum(sF, 0.0).sum(axis=1))[rows]
            T = (tot_all - sF.sum(axis=1))[rows]
        else:
            P, T = pos_all[rows], tot_all[rows]
        hp, hn = support(P, T, inv[rows])
        per[F] = float(min(hp.min(), hn.min()))
    scale = max(abs(t_max), abs(t_min)) * float(np.linalg.norm(Bf, axis=0).sum())
    per = {F: (0.0 if abs(r) <= RADIUS_ZERO * scale else r) for F, r in per.items()}
    r0 = per[()]
    per = {F: r for F, r in per.items() if F in asked}
    worst = min(per, key=lambda F: (per[F], len(F), F))
    return CapacityReport(r0, per[worst], worst, per)
