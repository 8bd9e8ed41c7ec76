"""Workspaces: the fault-tolerance level and capacity of a model at many postures.

Postures are drawn over the joints' ranges (scrambled Sobol points from
``scipy.stats.qmc``, seeded, or a K-per-joint grid); the joints not sampled
stay at the reference posture. At every posture B(q) comes from MuJoCo's
tendon Jacobian (:meth:`TendonModel.structure_matrices`), and the exact
hyperplane test runs on all postures at once:

* every n×n minor of every posture in one batched LU; a sign is trusted only
  beyond the proven float error bound (:func:`synth.signs.minors.sign_threshold`
  times the Hadamard bound), every other minor is recomputed exactly in
  integers (:func:`synth.signs.minors._exact_integer_dets`), so each level is
  exact for the floating-point matrix MuJoCo produced;
* the side counts of every hyperplane give the level; tendon j alone is fatal
  where some spanned hyperplane has j alone strictly on one side;
* capacity radii by hyperplane shifting, vectorised over postures, intact
  and after every single failure (the same formula as
  :func:`synth.analysis.capacity.capacity_profile`, which the tests compare).

The worst posture (lowest level, then lowest fault-tolerant capacity) is then
analysed again on its own by :func:`synth.analysis.analyse.analyse`, which
re-verifies its verdict with exact certificates.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import product
from math import comb
from typing import Any

import numpy as np

from synth.analysis.capacity import RADIUS_ZERO, capacity_profile
from synth.errors import InputError
from synth.problem.design import as_exact_matrix
from synth.signs.combinatorics import minor_index
from synth.progress import Progress  # noqa: F401  (the workspace scan's progress bar)
from synth.signs.minors import _exact_integer_dets, _float, sign_threshold

#: Largest number of postures a workspace may have (samples or K^d grid points).
MAX_POSTURES = 1_000_000

#: Default time budget of a workspace run (s); --time-limit overrides it.
DEFAULT_TIME = 600.0

#: Largest C(m, n−1)·m·N handled in one vectorised batch (memory ~ 40 bytes each).
BATCH_ENTRIES = 4_000_000


def sample_postures(tm, rows: list[int], base_q: np.ndarray, samples: int | None = None,
                    grid: int | None = None, seed: int = 0) -> tuple[np.ndarray, np.ndarray, str]:
    """(full qpos per posture, values of the sampled joints, sampler name)."""
    js = [tm.joints[i] for i in rows]
    for j in js:
        if not all(map(math.isfinite, j.range)):
            raise InputError(f"--workspace: slide joint {j.name} has no range; give it range=\"lo hi\" in the model")
    lo = np.array([j.range[0] for j in js])
    hi = np.array([j.range[1] for j in js])
    d = len(js)
    if grid is not None:
        if grid < 1:
            raise InputError(f"--grid: expected at least 1 point per joint, got {grid}")
        total = grid ** d
        if total > MAX_POSTURES:
            raise InputError(f"--grid {grid}: {grid}^{d} = {total:,} postures is more than {MAX_POSTURES:,}; "
                             "use fewer points per joint, --samples, or --joints")
        axes = [np.linspace(a, b, grid) if grid > 1 else np.array([(a + b) / 2]) for a, b in zip(lo, hi)]
        V = np.array(list(product(*axes)), dtype=float).reshape(-1, d)
        how = f"grid {grid}^{d}"
    else:
        n = 1024 if samples is None else samples
        if not 1 <= n <= MAX_POSTURES:
            raise InputError(f"--samples: expected 1 to {MAX_POSTURES:,} postures, got {n}")
        from scipy.stats import qmc
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # balance properties want 2^k points; any N is fine here
            U = qmc.Sobol(d, scramble=True, seed=seed).random(n)
        V = lo + U * (hi - lo)
        how = f"Sobol (scrambled, seed {seed}), {n} samples"
    Q = np.repeat(base_q[None, :], len(V), axis=0)
    for k, j in enumerate(js):
        Q[:, j.qpos] = V[:, k]
    return Q, V, how


@dataclass(frozen=True)
class BatchResult:
    levels: np.ndarray            # (N,) int: −1 not controllable
    single_fatal: np.ndarray      # (N, m) bool: controllable, and tendon j alone breaks it
    capacity: np.ndarray          # (N,) capacity radius
    ft_capacity: np.ndarray       # (N,) after any single failure (= capacity when faults = 0)
    recomputed: int               # minors decided exactly


def _exact_signs(Bs: np.ndarray, vals: np.ndarray, sets: np.ndarray) -> tuple[np.ndarray, int]:
    n = Bs.shape[1]
    had = np.prod(np.linalg.norm(Bs, axis=1)[:, sets], axis=2)
    sure = (np.abs(vals) > sign_threshold(n) * had) & (had > 1e-290) & np.isfinite(had)
    signs = np.sign(vals).astype(np.int8)
    bad = np.argwhere(~sure)
    count = len(bad)
    for p in np.unique(bad[:, 0]).tolist() if count else []:
        idx = bad[bad[:, 0] == p, 1]
        Bx = [list(r) for r in as_exact_matrix(Bs[p])]
        dets, scale = _exact_integer_dets(Bx, sets[idx], n)
        signs[p, idx] = [(x > 0) - (x < 0) for x in dets]
        vals[p, idx] = [_float(Fraction(x, scale)) for x in dets]
    return signs, count


def analyse_batch(Bs: np.ndarray, t_min: float = 0.0, t_max: float = 1.0, faults: int = 1,
                  groups=None) -> BatchResult:
    """Exact level, single fatal tendons and capacities of every matrix in ``Bs`` (N, n, m).

    ``groups`` (one label per column, e.g. the MuJoCo tendon of each actuator): a minor with two
    columns of one group is exactly 0 (they are positive multiples of one tendon Jacobian, which
    the floats show only up to rounding)."""
    Bs = np.asarray(Bs, dtype=float)
    N, n, m = Bs.shape
    mi = minor_index(n, m)
    H = len(mi.hyper)
    step = max(1, BATCH_ENTRIES // max(1, H * m))
    if N > step:
        parts = [analyse_batch(Bs[a:a + step], t_min, t_max, faults, groups) for a in range(0, N, step)]
        return BatchResult(*(np.concatenate([getattr(p, f) for p in parts])
                             for f in ("levels", "single_fatal", "capacity", "ft_capacity")),
                           sum(p.recomputed for p in parts))
    vals = np.linalg.det(np.transpose(Bs[:, :, mi.sets], (0, 2, 1, 3)))    # (N, C): every minor
    signs, rec = _exact_signs(Bs, vals, mi.sets)
    if groups is not None and len(set(groups)) < m:
        g = np.asarray(groups)[mi.sets]
        dup = (np.sort(g, axis=1)[:, 1:] == np.sort(g, axis=1)[:, :-1]).any(axis=1)
        signs[:, dup] = 0
    vals = np.where(signs == 0, 0.0, vals)
    sides = signs[:, mi.ext_safe] * mi.ext_sign                  # (N, H, m) exact
    pos = (sides > 0).sum(axis=2)
    neg = (sides < 0).sum(axis=2)
    spans = (pos + neg) > 0
    lowest = np.where(spans, np.minimum(pos, neg), np.iinfo(np.int64).max).min(axis=1)
    levels = np.where(spans.any(axis=1), lowest - 1, -1).astype(np.int64)
    ctl = levels >= 0
    one = ((pos == 1)[:, :, None] & (sides > 0)) | ((neg == 1)[:, :, None] & (sides < 0))
    single = (one & spans[:, :, None]).any(axis=1) & ctl[:, None]
    cap, ftc = _capacities(Bs, vals, signs, sides, mi, t_min, t_max, faults)
    return BatchResult(levels, single, cap, ftc, rec)


def _capacities(Bs, vals, signs, sides, mi, t_min, t_max, faults):
    """Capacity radius and fault-tolerant capacity (|F| ≤ 1) per posture, vectorised."""
    N, n, m = Bs.shape
    side = vals[:, mi.ext_safe] * mi.ext_sign                    # det[B_S, b_e]
    nz = sides != 0
    nz_all = nz.sum(axis=2)
    if n == 1:
        cof = np.ones((N, 1))
    else:
        sub = np.transpose(Bs[:, :, mi.hyper], (0, 2, 3, 1))      # (N, H, n−1, n)
        gram = sub @ np.transpose(sub, (0, 1, 3, 2))
        cof = np.sqrt(np.clip(np.linalg.det(gram), 0.0, None))
    indep = (nz_all > 0) & (cof > 0)
    inv = np.divide(1.0, cof, out=np.zeros_like(cof), where=indep)
    pos_all = np.maximum(side, 0.0).sum(axis=2)
    tot_all = side.sum(axis=2)

    def radius(P, T, rows):
        Nn = T - P
        hp = (t_max * P + t_min * Nn) * inv
        hn = -(t_min * P + t_max * Nn) * inv
        r = np.where(rows, np.minimum(hp, hn), np.inf).min(axis=1)
        return r, rows.any(axis=1)

    r0, ok0 = radius(pos_all, tot_all, indep)
    per = [r0]
    oks = [ok0]
    if faults >= 1:
        member = mi.hyper_member
        for f in range(m):
            rows = indep & ~member[None, :, f] & ((nz_all - nz[:, :, f]) > 0)
            sf = side[:, :, f]
            r, ok = radius(pos_all - np.maximum(sf, 0.0), tot_all - sf, rows)
            per.append(r)
            oks.append(ok)
    R = np.stack(per, axis=1)
    OK = np.stack(oks, axis=1)
    scale = max(abs(t_max), abs(t_min)) * np.linalg.norm(Bs, axis=1).sum(axis=1)
    R = np.where(np.abs(R) <= RADIUS_ZERO * scale[:, None], 0.0, R)
    bad = np.flatnonzero(~OK.all(axis=1))
    for p in bad.tolist():                  # flat cases (a failure leaves < n dimensions): the reference code
        rep = capacity_profile(Bs[p], t_min, t_max, min(faults, 1), vals[p], signs[p], side_signs=sides[p])
        R[p, 0] = rep.capacity_radius
        if faults >= 1:
            R[p, 1:] = [rep.per_failure[(f,)] for f in range(m)]
    return R[:, 0], R.min(axis=1)


@dataclass(frozen=True)
class Workspace:
    """A workspace map: one row per posture, and the summary figures."""

    model: str
    sampler: str
    sampled_joints: tuple[str, ...]
    values: np.ndarray                   # (N, d) values of the sampled joints
    joint_names: tuple[str, ...]         # rows of B
    tendon_names: tuple[str, ...]        # columns of B
    batch: BatchResult
    requested: int
    complete: bool
    seconds: float
    worst: int                           # index of the worst posture
    worst_posture: dict[str, float]
    worst_analysis: Any = None           # exact Analysis at the worst posture
    extra: dict = field(default_factory=dict)
    precision: Any = None                # (N,) int8 per posture: 0 exact, 1 short, 2 undecided (exact method)

    def precision_counts(self) -> dict[str, int]:
        """Postures whose level is decided at the model's precision, only by short decimals, or not."""
        if self.precision is None:
            return {}
        pr = np.asarray(self.precision)
        return {"exact": int((pr == 0).sum()), "short": int((pr == 1).sum()), "undecided": int((pr == 2).sum())}

    @property
    def count(self) -> int:
        return len(self.batch.levels)

    def level_fractions(self) -> dict[int, float]:
        lv = self.batch.levels
        return {int(k): float((lv == k).mean()) for k in sorted(set(lv.tolist()))}

    def single_fatal_fractions(self) -> dict[str, float]:
        f = self.batch.single_fatal.mean(axis=0) if self.count else np.zeros(len(self.tendon_names))
        return {t: float(x) for t, x in zip(self.tendon_names, f)}

    def to_json(self) -> dict[str, Any]:
        b = self.batch
        return {
            "postures": self.count, "requested": self.requested, "complete": self.complete,
            "sampler": self.sampler, "sampled_joints": list(self.sampled_joints),
            "level_fractions": {str(k): v for k, v in self.level_fractions().items()},
            "lowest_level": int(b.levels.min()) if self.count else None,
            "single_fatal_fractions": self.single_fatal_fractions(),
            "capacity_min": float(b.capacity.min()) if self.count else None,
            "fault_tolerant_capacity_min": float(b.ft_capacity.min()) if self.count else None,
            "worst_posture": self.worst_posture,
            "worst_level": int(b.levels[self.worst]) if self.count else None,
            "worst_fault_tolerant_capacity": float(b.ft_capacity[self.worst]) if self.count else None,
            "minors_decided_exactly": int(b.recomputed),
            "precision": self.precision_counts() or None,
            "method": self.extra.get("method", "exact"),
            "seconds": round(self.seconds, 3),
        }

    def csv_text(self) -> str:
        head = list(self.sampled_joints) + ["level", "capacity_radius", "fault_tolerant_capacity"] + \
            [f"fatal_alone:{t}" for t in self.tendon_names] + (["precision"] if self.precision is not None else [])
        lines = [",".join(_csv(h) for h in head)]
        b = self.batch
        for k in range(self.count):
            row = [repr(float(x)) for x in self.values[k]] + [str(int(b.levels[k])), repr(float(b.capacity[k])),
                                                             repr(float(b.ft_capacity[k]))]
            row += ["1" if x else "0" for x in b.single_fatal[k]]
            if self.precision is not None:
                row.append(("exact", "short", "undecided")[int(self.precision[k])])
            lines.append(",".join(row))
        return "\n".join(lines) + "\n"


def _csv(s: str) -> str:
    return '"' + s.replace('"', '""') + '"' if any(c in s for c in ',"\n') else s


#: Share of ``map_workspace``'s time limit kept for the full analysis of the worst posture.
WORST_SHARE = 0.3


def map_workspace(tm, rows: list[int], cols: list[int], base_q: np.ndarray, samples: int | None = None,
                  grid: int | None = None, seed: int = 0, t_min: float = 0.0, t_max: float = 1.0,
                  faults: int = 1, time_limit: float | None = None, sample_rows: list[int] | None = None,
                  analyse_worst: bool = True, progress: bool = True, precision: float | None = None) -> Workspace:
    """Sample the workspace over ``sample_rows`` (default: the analysed rows) and analyse every posture.

    With the exact method every posture also gets its status at the model's ``precision`` (default
    :data:`synth.models.mujoco.MOMENT_PRECISION`; :func:`synth.models.precision.assess_batch`)."""
    from synth.models.mujoco import MOMENT_PRECISION
    from synth.models.precision import assess_batch
    rel = MOMENT_PRECISION if precision is None else precision
    t0 = time.monotonic()
    limit = DEFAULT_TIME if time_limit is None else time_limit
    # the worst posture's full analysis comes after the sampling (about 1.5 s on the 23-joint hand
    # by the LP method): WORST_SHARE of the limit is kept for it
    deadline = t0 + limit * ((1.0 - WORST_SHARE) if analyse_worst else 1.0)
    sample_rows = rows if sample_rows is None else sample_rows
    Q, V, how = sample_postures(tm, sample_rows, base_q, samples, grid, seed)
    units = tm.as_units(cols)
    groups = tuple(tm.elements[u[0]].tendon for u in units)
    n, m = len(rows), len(cols)
    if n > m:
        raise InputError(f"--workspace: {n} joints but only {m} pulling elements cross them")
    from synth.analysis.analyse import MAX_HYPERPLANE_ENTRIES
    method = "lp" if comb(m, n - 1) * m > MAX_HYPERPLANE_ENTRIES else "exact"
    bar = Progress(len(Q), "workspace") if progress else None
    if method == "lp":
        return _lp_workspace(tm, rows, cols, Q, V, how, sample_rows, t_min, t_max, deadline, bar, t0,
                             analyse_worst)
    chunk = max(64, min(4096, BATCH_ENTRIES // max(1, comb(m, n - 1) * m)))
    parts, done, prec = [], 0, []
    for a in range(0, len(Q), chunk):
        if time.monotonic() > deadline:
            break
        Bs, raw, short, tol = tm.structure_matrices(Q[a:a + chunk], rows=rows, cols=cols, deadline=deadline,
                                                    relative=rel)
        if len(Bs):
            parts.append(analyse_batch(Bs, t_min, t_max, faults, groups))
            prec.append(assess_batch(raw, Bs, short, tol, groups))
        done += len(Bs)
        if bar:
            bar(done)
        if len(Bs) < len(Q[a:a + chunk]):
            break
    if bar:
        bar.done()
    if parts:
        batch = BatchResult(*(np.concatenate([getattr(p, f) for p in parts])
                              for f in ("levels", "single_fatal", "capacity", "ft_capacity")),
                            sum(p.recomputed for p in parts))
    else:
        batch = BatchResult(np.zeros(0, int), np.zeros((0, m), bool), np.zeros(0), np.zeros(0), 0)
    N = len(batch.levels)
    worst = int(np.lexsort((batch.ft_capacity, batch.levels))[0]) if N else 0
    names = tuple(tm.joints[i].name for i in sample_rows)
    wpost = {nm: float(V[worst, k]) for k, nm in enumerate(names)} if N else {}
    wa = None
    if N and analyse_worst:
        from synth.analysis.analyse import analyse
        from synth.problem.design import Design, Limits
        B = tm.read_matrix(Q[worst], rows=rows, units=units, relative=rel).exact   # as the single-posture check
        d = Design(matrix=as_exact_matrix(B), faults=min(faults, m - n),
                   limits=Limits(tension_min=t_min, tension_max=t_max),
                   joint_names=tuple(tm.joints[i].name for i in rows),
                   tendon_names=tm.unit_names(units), source=tm.path)
        wa = analyse(d)
    return Workspace(tm.path, how, names, V[:N], tuple(tm.joints[i].name for i in rows),
                     tm.unit_names(units), batch, len(Q), N == len(Q),
                     time.monotonic() - t0, worst, wpost, wa,
                     {"method": "exact", "units": tuple(tm.joints[i].unit for i in sample_rows)},
                     np.concatenate(prec) if prec else np.zeros(0, dtype=np.int8))


def lp_posture(B: np.ndarray, t_min: float, t_max: float) -> tuple[int, np.ndarray]:
    """Level and single fatal tendons of one matrix by the LP method, every flag proved exactly."""
    from synth.analysis.lp import _exact_fatal, _ExactSurvivors, _Survivors, analyse_lp
    from synth.problem.design import Design, Limits
    m = B.shape[1]
    d = Design(matrix=as_exact_matrix(B), limits=Limits(tension_min=t_min, tension_max=t_max))
    r = analyse_lp(d, ranges=False)
    single = np.zeros(m, dtype=bool)
    if r.controllable and r.fault_tolerance == 0:
        Bx, Bf = d.exact(), d.as_array()
        surv, ex = _Survivors(Bf), _ExactSurvivors(Bx)
        for j in range(m):
            x = surv.point((j,))
            if x is not None and ex.certify((j,), x):
                continue
            proof = _exact_fatal(Bx, Bf, [j])
            single[j] = proof is not None and proof[0] == (j,)
    return r.fault_tolerance, single


def _lp_workspace(tm, rows, cols, Q, V, how, sample_rows, t_min, t_max, deadline, bar, t0, analyse_worst):
    """Workspace of a model past the exact test: the LP method at each posture (about 1 s each at 23 × 39).

    Capacity radii need the zonotope's facets and are not computed (NaN); the
    worst posture is the lowest level (first such posture).
    """
    from synth.analysis.lp import analyse_lp
    from synth.problem.design import Design, Limits
    m = len(cols)
    levels, singles = [], []
    for k in range(len(Q)):
        if time.monotonic() > deadline:
            break
        B = tm.structure_matrices(Q[k:k + 1], rows=rows, cols=cols)[0]
        lv, sf = lp_posture(B, t_min, t_max)
        levels.append(lv)
        singles.append(sf)
        if bar:
            bar(k + 1)
    if bar:
        bar.done()
    N = len(levels)
    nan = np.full(N, np.nan)
    batch = BatchResult(np.array(levels, dtype=np.int64), np.array(singles, dtype=bool).reshape(N, m), nan, nan.copy(),
                        0)
    worst = int(np.argmin(batch.levels)) if N else 0
    names = tuple(tm.joints[i].name for i in sample_rows)
    wpost = {nm: float(V[worst, k]) for k, nm in enumerate(names)} if N else {}
    wa = None
    if N and analyse_worst:
        B = tm.read_matrix(Q[worst], rows=rows, units=tm.as_units(cols)).exact
        d = Design(matrix=as_exact_matrix(B), limits=Limits(tension_min=t_min, tension_max=t_max),
                   joint_names=tuple(tm.joints[i].name for i in rows),
                   tendon_names=tm.unit_names(tm.as_units(cols)), source=tm.path)
        wa = analyse_lp(d)
    return Workspace(tm.path, how + ", LP method per posture", names, V[:N], tuple(tm.joints[i].name for i in rows),
                     tm.unit_names(tm.as_units(cols)), batch, len(Q), N == len(Q),
                     time.monotonic() - t0, worst, wpost, wa,
                     {"method": "lp", "units": tuple(tm.joints[i].unit for i in sample_rows)})
