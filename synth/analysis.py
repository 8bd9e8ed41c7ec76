"""Analysis of a given structure matrix: controllability, fault tolerance, margins.

The decision procedure is the exact hyperplane test (oriented-matroid form):
B is k-fault tolerant iff rank B = n and every hyperplane spanned by n−1
columns has at least k+1 columns strictly on each side. It reads only the
exact signs of the n×n minors. The sets of columns strictly on one side of
such a hyperplane are exactly the failure sets that destroy controllability.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from itertools import combinations
from typing import Any

import numpy as np

from . import exact as X
from .capacity import CapacityReport, capacity_profile
from .certificates import check_positive_null_vector, check_witness, left_null_vector, positive_null_vector
from .combinatorics import label, minor_index
from .criteria import paper_structure
from .minors import Minors, compute_minors
from .paper import match_named
from .problem import Design, Limits, as_exact_matrix


@dataclass(frozen=True)
class PaperCase:
    """The paper's test for one failure set: rational-basis N and its columns."""

    broken: tuple[int, ...]
    pivots: tuple[int, ...]
    pivot_sign: int
    nonpivots: tuple[int, ...]
    N: tuple[tuple[float, ...], ...]       # n × (m−n−f), entries D_A/D_P (float; signs exact)
    positive_columns: tuple[int, ...]      # non-pivot tendons whose N column is all > 0
    passes: bool
    exact_ok: bool                          # controllable after this failure (exact test)


@dataclass(frozen=True)
class PaperCriterion:
    faults: int
    cases: tuple[PaperCase, ...]
    passes: bool


@dataclass(frozen=True)
class Analysis:
    """Everything ``synth check`` reports. Tendon numbers are 0-based here, 1-based in JSON/text."""

    dof: int
    tendons: int
    faults: int
    rank: int
    controllable: bool
    fault_tolerance: int
    fatal_failures: tuple[tuple[int, ...], ...]
    fatal_complete: bool
    positive_null_vector: tuple[Fraction, ...] | None
    witness: tuple[Fraction, ...] | None
    minors: Minors
    named_patterns: dict[str, str]
    paper_criterion: PaperCriterion
    capacity: CapacityReport
    limits: Limits
    design: Design | None = None
    extra: dict = field(default_factory=dict)

    @property
    def minor_signs(self) -> dict[str, int]:
        return self.minors.sign_dict()

    @property
    def capacity_radius(self) -> float:
        return self.capacity.capacity_radius

    @property
    def fault_tolerant_capacity(self) -> float:
        return self.capacity.fault_tolerant_capacity

    def to_json(self) -> dict[str, Any]:
        one = lambda S: [i + 1 for i in S]  # noqa: E731
        pc = self.paper_criterion
        return {
            "dof": self.dof,
            "tendons": self.tendons,
            "faults": self.faults,
            "rank": self.rank,
            "controllable": self.controllable,
            "fault_tolerance": self.fault_tolerance,
            "fatal_failures": [one(F) for F in self.fatal_failures],
            "fatal_failures_complete": self.fatal_complete,
            "positive_null_vector": None if self.positive_null_vector is None
            else [X.fmt(q) for q in self.positive_null_vector],
            "witness": None if self.witness is None else [X.fmt(q) for q in self.witness],
            "minor_signs": self.minor_signs,
            "exactly_recomputed_minors": self.minors.recomputed,
            "named_patterns": self.named_patterns,
            "paper_criterion": {
                "faults": pc.faults,
                "passes": pc.passes,
                "cases": [{
                    "broken": one(c.broken), "pivots": one(c.pivots),
                    "nonpivots": one(c.nonpivots), "N": [list(r) for r in c.N],
                    "positive_columns": one(c.positive_columns), "passes": c.passes,
                    "controllable_exact": c.exact_ok,
                } for c in pc.cases],
            },
            "tension_min": self.limits.tension_min,
            "tension_max": self.limits.tension_max,
            "capacity_radius": self.capacity_radius,
            "fault_tolerant_capacity": self.fault_tolerant_capacity,
            "capacity_worst_failure": one(self.capacity.worst_failure),
        }


@dataclass(frozen=True)
class HyperplaneCounts:
    """Per (n−1)-set: columns strictly on the + and − side (exact)."""

    sides: np.ndarray   # (H, m) int8: sign of det[B_S, b_e]
    spans: np.ndarray   # (H,) bool: S spans a hyperplane
    pos: np.ndarray
    neg: np.ndarray


def hyperplane_counts(signs: np.ndarray, n: int, m: int) -> HyperplaneCounts:
    mi = minor_index(n, m)
    safe = np.where(mi.ext_index >= 0, mi.ext_index, 0)
    sides = np.where(mi.ext_index >= 0, signs[safe] * mi.ext_sign, 0).astype(np.int8)
    pos = (sides > 0).sum(axis=1)
    neg = (sides < 0).sum(axis=1)
    return HyperplaneCounts(sides, (pos + neg) > 0, pos, neg)


def fault_tolerance_from_signs(signs: np.ndarray, n: int, m: int) -> int:
    """Fault-tolerance level from the exact minor signs (−1 if not controllable)."""
    if not (signs != 0).any():
        return -1
    hc = hyperplane_counts(signs, n, m)
    if n == 1:
        return int(min(hc.pos[0], hc.neg[0])) - 1
    c = np.minimum(hc.pos, hc.neg)[hc.spans]
    return int(c.min()) - 1


def fatal_sets(signs: np.ndarray, n: int, m: int, all_minimal: bool = False,
               limit: int = 1000) -> tuple[list[tuple[int, ...]], bool]:
    """Failure sets that destroy controllability.

    By default all failure sets of the smallest size (each is minimal). With
    ``all_minimal`` every inclusion-minimal one, at most ``limit`` of them.
    Returns (sets, complete).
    """
    if not (signs != 0).any():
        return [], True
    hc = hyperplane_counts(signs, n, m)
    rows = np.flatnonzero(hc.spans)
    masks = np.concatenate([(hc.sides[rows] > 0), (hc.sides[rows] < 0)])
    sizes = masks.sum(axis=1)
    if not all_minimal:
        smallest = sizes.min()
        masks = masks[sizes == smallest]
    weights = (1 << np.arange(m, dtype=np.int64)) if m < 63 else None
    if weights is not None:
        keys = np.unique(masks.astype(np.int64) @ weights)
        sets = sorted({tuple(i for i in range(m) if (int(k) >> i) & 1) for k in keys.tolist()},
                      key=lambda s: (len(s), s))
    else:
        sets = sorted({tuple(np.flatnonzero(r).tolist()) for r in masks}, key=lambda s: (len(s), s))
    if all_minimal:
        minimal: list[tuple[int, ...]] = []
        for s in sets:   # sorted by size: a set is minimal iff no kept set is inside it
            ss = set(s)
            if not any(set(t) <= ss for t in minimal):
                minimal.append(s)
        sets = minimal
    complete = len(sets) <= limit
    return sets[:limit], complete


def _witness(B: X.Matrix, signs: np.ndarray, n: int, m: int) -> tuple[Fraction, ...] | None:
    """Exact d ≠ 0 with dᵀb_j ≤ 0 for all j, when B is not controllable."""
    if not (signs != 0).any():
        y = left_null_vector(B)
        return tuple(y)
    hc = hyperplane_counts(signs, n, m)
    mi = minor_index(n, m)
    bad = np.flatnonzero(hc.spans & ((hc.pos == 0) | (hc.neg == 0)))
    if len(bad) == 0:
        return None
    s = int(bad[0])
    S = mi.hyper[s].tolist()
    cols = [[B[i][j] for i in range(n)] for j in S]
    u = X.cofactor_normal(cols)          # u·x = det[B_S, x]
    d = u if hc.pos[s] == 0 else [-x for x in u]
    return tuple(d)


def analyse(design_or_matrix, faults: int | None = None, limits: Limits | None = None,
            all_fatal: bool = False, fatal_limit: int = 1000) -> Analysis:
    """Analyse a structure matrix exactly.

    Parameters
    ----------
    design_or_matrix : Design, nested lists, or numpy array (n joints × m tendons).
    faults : failures to tolerate for the paper criterion and the fault-tolerant
        capacity (default: the design's ``faults``, else 1, capped at m−n).
    limits : tension limits for capacity (default: the design's, else [0, 1]).

    Examples
    --------
    >>> a = analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
    >>> a.controllable, a.fault_tolerance
    (True, 1)
    >>> a.named_patterns["(10)"]
    'yes'
    """
    if isinstance(design_or_matrix, Design):
        design = design_or_matrix
    else:
        design = Design(matrix=as_exact_matrix(design_or_matrix))
    B = design.exact()
    n, m = design.dof, design.tendons
    Bf = design.as_array()
    if faults is None:
        faults = design.faults
    faults = max(0, min(faults, m - n))
    limits = limits or design.limits
    mn = compute_minors(B, Bf)
    signs = mn.signs
    rank_full = bool((signs != 0).any())
    rank = n if rank_full else X.rank(B)
    ft = fault_tolerance_from_signs(signs, n, m)
    controllable = ft >= 0
    fatal, fatal_complete = fatal_sets(signs, n, m, all_fatal, fatal_limit) if controllable else ([], True)
    xi = positive_null_vector(B, Bf) if controllable else None
    if controllable and xi is None:  # pragma: no cover - would mean the LP disagrees with the exact test
        raise RuntimeError("internal: exact test says controllable but no positive null vector verified")
    wit = None if controllable else _witness(B, signs, n, m)
    assert xi is None or check_positive_null_vector(B, xi)
    assert wit is None or check_witness(B, list(wit))

    by_set = dict(zip(map(tuple, mn.index.sets.tolist()), signs.tolist()))
    cases = []
    for rb in paper_structure(n, m, faults):
        sp = by_set[rb.pivots]
        Ncols, pos_cols = [], []
        Dp = mn.values[mn.index.position(rb.pivots)]
        for j, ents in rb.columns:
            col = [e.coef * mn.values[mn.index.position(e.minor)] / Dp if sp else float("nan") for e in ents]
            Ncols.append(col)
            if sp != 0 and all(e.coef * by_set[e.minor] * sp > 0 for e in ents):
                pos_cols.append(j)
        Nrows = tuple(tuple(float(Ncols[c][r]) for c in range(len(Ncols))) for r in range(n))
        alive = [t for t in range(m) if t not in rb.broken]
        sub_signs = _sub_signs(signs, n, m, alive)
        ok = fault_tolerance_from_signs(sub_signs, n, len(alive)) >= 0
        cases.append(PaperCase(rb.broken, rb.pivots, sp, tuple(j for j, _ in rb.columns), Nrows,
                               tuple(pos_cols), bool(pos_cols), ok))
    pc = PaperCriterion(faults, tuple(cases), all(c.passes for c in cases))
    cap = capacity_profile(Bf, limits.tension_min, limits.tension_max, faults, mn.values, signs)
    return Analysis(n, m, faults, rank, controllable, ft, tuple(fatal), fatal_complete,
                    None if xi is None else tuple(xi), wit, mn, match_named(by_set, n, m), pc, cap,
                    limits, design)


def _sub_signs(signs: np.ndarray, n: int, m: int, alive: list[int]) -> np.ndarray:
    """Minor signs of the column subset ``alive`` (lexicographic over it)."""
    mi = minor_index(n, m)
    sub = np.array(list(combinations(alive, n)), dtype=np.int64).reshape(-1, n)
    return signs[mi.positions(sub)] if len(sub) else np.zeros(0, dtype=np.int8)
