"""Analysis of a given structure matrix: controllability, fault tolerance, margins.

The decision procedure is the exact hyperplane test (oriented-matroid form):
B is k-fault tolerant iff rank B = n and every hyperplane spanned by n−1
columns has at least k+1 columns strictly on each side. It reads only the
exact signs of the n×n minors. A failure set destroys controllability iff
it contains every column strictly on one side of such a hyperplane, so the
minimal fatal failure sets are the minimal one-side sets.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from math import comb
from typing import Any

import numpy as np

from synth.analysis.capacity import (
    MAX_HYPERPLANE_ENTRIES,
    CapacityReport,
    capacity_profile,
    failure_sets_problem,
)
from synth.criteria.generate import paper_structure
from synth.criteria.named import NAMED_PATTERNS, match_named
from synth.errors import InputError
from synth.problem.design import Design, Limits, as_exact_matrix
from synth.signs import exact as X
from synth.signs.chirotope import (
    HyperplaneCounts,
    fatal_from_counts,
    hyperplane_counts,
    side_masks,
    tolerance_of,
)
from synth.signs.combinatorics import minor_index
from synth.signs.minors import Minors, compute_minors
from synth.verify.certificates import (
    check_positive_null_vector,
    check_witness,
    left_null_vector,
    positive_null_vector,
)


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
    """Everything ``synth check`` reports. Tendon numbers are 0-based here, 1-based in JSON/text.

    Attributes
    ----------
    dof, tendons, rank : n, m and the exact rank of B.
    faults : failures used for the paper criterion and the fault-tolerant capacity.
    controllable, fault_tolerance : the exact verdict (level −1 when not controllable).
    fatal_failures : the smallest fatal failure sets (every minimal one with ``all_fatal``);
        ``fatal_complete`` is False when ``fatal_limit`` cut the list.
    positive_null_vector, witness : the exactly verified certificate (one of them is None):
        ξ > 0 with Bξ = 0, or d ≠ 0 with dᵀb_j ≤ 0 for all j (the torque d is never produced).
    minors : all n×n minors (float values, exact signs); ``minor_signs`` maps "123" → ±1/0.
    named_patterns : for the paper's patterns of this shape, "yes", "negated" or "no".
    paper_criterion : the rational-basis test per failure set (:class:`PaperCriterion`).
    capacity : capacity radii (:class:`synth.capacity.CapacityReport`).
    extra : ``radius_violations``, entries outside the pulley-radius limits.
    """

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

    def __repr__(self) -> str:
        return (f"Analysis(dof={self.dof}, tendons={self.tendons}, rank={self.rank}, "
                f"controllable={self.controllable}, fault_tolerance={self.fault_tolerance}, "
                f"fatal_failures={len(self.fatal_failures)} sets, capacity_radius={self.capacity_radius:.4g})")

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
                    "nonpivots": one(c.nonpivots), "N": [[float(f"{x:.12g}") for x in r] for r in c.N],
                    "positive_columns": one(c.positive_columns), "passes": c.passes,
                    "controllable_exact": c.exact_ok,
                } for c in pc.cases],
            },
            "tension_min": self.limits.tension_min,
            "tension_max": self.limits.tension_max,
            "radius_min": self.limits.radius_min,
            "radius_max": self.limits.radius_max,
            "radius_violations": [[i + 1, j + 1, X.fmt(x)] for i, j, x in self.extra.get("radius_violations", [])],
            "capacity_radius": self.capacity_radius,
            "fault_tolerant_capacity": self.fault_tolerant_capacity,
            "capacity_worst_failure": one(self.capacity.worst_failure),
        }


def _witness(B: X.Matrix, hc: HyperplaneCounts, n: int, m: int) -> tuple[Fraction, ...] | None:
    """Exact d ≠ 0 with dᵀb_j ≤ 0 for all j, when B is not controllable."""
    if not hc.spans.any():
        return tuple(left_null_vector(B))
    mi = minor_index(n, m)
    bad = np.flatnonzero(hc.spans & ((hc.pos == 0) | (hc.neg == 0)))
    if len(bad) == 0:
        return None
    s = int(bad[0])
    cols = [[B[i][j] for i in range(n)] for j in mi.hyper[s].tolist()]
    u = X.cofactor_normal(cols)          # u·x = det[B_S, x]
    return tuple(u if hc.pos[s] == 0 else [-x for x in u])


def _survives(keys: np.ndarray, F: tuple[int, ...]) -> bool:
    """Controllable after breaking F: F contains no one-side set."""
    fm = sum(1 << i for i in F)
    if keys.dtype == object:
        return not any(int(k) & ~fm == 0 for k in keys)
    return not bool(((keys & ~np.int64(fm)) == 0).any())


def _paper_criterion(mn: Minors, n: int, m: int, faults: int, keys: np.ndarray | None) -> PaperCriterion:
    """The paper's rational-basis test for every failure set of size ``faults``, vectorised."""
    mi, signs, vals = mn.index, mn.signs, mn.values
    structure = paper_structure(n, m, faults)
    if not structure:
        return PaperCriterion(faults, (), True)
    w = m - n - faults                               # non-pivot columns per case
    piv = mi.positions(np.array([rb.pivots for rb in structure], dtype=np.int64).reshape(-1, n))
    if w:
        ent = np.array([[[e.minor for e in ents] for _, ents in rb.columns] for rb in structure],
                       dtype=np.int64).reshape(-1, n)
        coef = np.array([[[e.coef for e in ents] for _, ents in rb.columns] for rb in structure],
                        dtype=np.int64).reshape(len(structure), w, n)
        epos = mi.positions(ent).reshape(len(structure), w, n)
        sp = signs[piv].astype(np.int64)
        ok_col = ((coef * signs[epos] * sp[:, None, None]) > 0).all(axis=2) & (sp != 0)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            N = np.where((sp != 0)[:, None, None], coef * vals[epos] / vals[piv][:, None, None], np.nan)
    cases = []
    for c, rb in enumerate(structure):
        nonpiv = tuple(j for j, _ in rb.columns)
        if w:
            pos_cols = tuple(j for jj, j in enumerate(nonpiv) if ok_col[c, jj])
            Nrows = tuple(tuple(float(x) for x in N[c, :, r]) for r in range(n))
        else:
            pos_cols, Nrows = (), tuple(() for _ in range(n))
        ok = keys is not None and _survives(keys, rb.broken)
        cases.append(PaperCase(rb.broken, rb.pivots, int(signs[piv[c]]), nonpiv, Nrows, pos_cols,
                               bool(pos_cols), ok))
    return PaperCriterion(faults, tuple(cases), all(c.passes for c in cases))


def _named(signs: np.ndarray, mi, n: int, m: int) -> dict[str, str]:
    if not any((pn, pm) == (n, m) for pn, pm, _ in NAMED_PATTERNS.values()):
        return {}
    return match_named(dict(zip(map(tuple, mi.sets.tolist()), signs.tolist())), n, m)


def analyse(design_or_matrix, faults: int | None = None, limits: Limits | None = None,
            all_fatal: bool = False, fatal_limit: int = 1000) -> Analysis:
    """Analyse a structure matrix exactly.

    Parameters
    ----------
    design_or_matrix : Design, nested lists, or numpy array (n joints × m tendons).
        Entries are read exactly (``1.4`` is 7/5; strings such as ``"1/3"`` work).
    faults : failures to tolerate for the paper criterion and the fault-tolerant
        capacity (default: the design's ``faults``, else 1; capped at m−n).
    limits : tension limits for capacity (default: the design's, else [0, 1]).
    all_fatal : list every inclusion-minimal fatal failure set, not only the smallest.
    fatal_limit : at most this many fatal sets (``fatal_complete`` says whether all fit).

    Returns
    -------
    Analysis
        Tendon numbers in it are 0-based; :meth:`Analysis.to_json` is 1-based.

    Raises
    ------
    InputError
        The matrix is empty, ragged, has a NaN/infinity, or more joints than tendons.

    Examples
    --------
    >>> a = analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
    >>> a
    Analysis(dof=2, tendons=5, rank=2, controllable=True, fault_tolerance=1, fatal_failures=5 sets, capacity_radius=0.5547)
    >>> a.controllable, a.fault_tolerance, a.rank
    (True, 1, 2)
    >>> a.named_patterns["(10)"], a.paper_criterion.passes
    ('yes', True)
    >>> [[i + 1 for i in F] for F in a.fatal_failures]
    [[1, 3], [1, 4], [2, 3], [2, 5], [4, 5]]
    >>> round(a.capacity_radius, 4), a.minor_signs["12"]
    (0.5547, 1)

    A routing that is not controllable gets a witness d: no tensions produce the torque d.

    >>> b = analyse([[1, 0, -1], [0, 1, 0]])       # nothing pulls joint 2 the negative way
    >>> b.controllable, b.fault_tolerance, [str(q) for q in b.witness]
    (False, -1, ['0', '-1'])
    """
    if isinstance(design_or_matrix, Design):
        design = design_or_matrix
    else:
        design = Design(matrix=as_exact_matrix(design_or_matrix))
    B = design.exact()
    n, m = design.dof, design.tendons
    work = comb(m, n - 1) * m
    if work > MAX_HYPERPLANE_ENTRIES:
        raise InputError(f"{design.source or 'structure_matrix'}: {n} joints × {m} tendons has {comb(m, n):,} "
                         f"minors and {comb(m, n - 1):,} hyperplanes; the exact analysis handles up to "
                         f"{MAX_HYPERPLANE_ENTRIES:,} hyperplane-tendon pairs (e.g. 8 × 24); use fewer tendons")
    Bf = design.as_array()
    if faults is None:
        faults = design.faults
    faults = max(0, min(faults, m - n))
    why = failure_sets_problem(m, faults)      # the paper criterion and the capacity visit every set
    if why:
        raise InputError(why, params=("faults",))
    limits = (limits or design.limits).validate("limits")
    mn = compute_minors(B, Bf)
    signs = mn.signs
    hc = hyperplane_counts(signs, n, m)
    rank = n if hc.spans.any() else X.rank(B)
    ft = tolerance_of(hc)
    controllable = ft >= 0
    keys = side_masks(hc, m) if controllable else None
    if controllable:
        fatal, fatal_complete = fatal_from_counts(hc, m, all_fatal, fatal_limit, keys)
        xi = positive_null_vector(B, Bf)
        if xi is None or not check_positive_null_vector(B, xi):  # pragma: no cover - LP disagrees with exact test
            raise RuntimeError("internal: exact test says controllable but no positive null vector verified")
        wit = None
    else:
        fatal, fatal_complete, xi = [], True, None
        wit = _witness(B, hc, n, m)
        if wit is None or not check_witness(B, list(wit)):  # pragma: no cover
            raise RuntimeError("internal: exact test says not controllable but no witness verified")
    pc = _paper_criterion(mn, n, m, faults, keys)
    if limits.per_tendon:
        cap = per_tendon_capacity(Bf, limits, faults, signs, hc.sides)
    else:
        cap = capacity_profile(Bf, limits.tension_min, limits.tension_max, faults, mn.values, signs,
                               side_signs=hc.sides)
    return Analysis(n, m, faults, rank, controllable, ft, tuple(fatal), fatal_complete,
                    None if xi is None else tuple(xi), wit, mn, _named(signs, mn.index, n, m), pc, cap,
                    limits, design, {"radius_violations": radius_violations(B, limits)})


def per_tendon_capacity(Bf, limits: Limits, faults: int, signs=None, side_signs=None):
    """The capacity profile with one tension range per tendon, [r·hi_j, hi_j]: that of B·diag(hi) with
    tensions in [r, 1] (a positive column scaling keeps every sign). Other per-tendon ranges are refused."""
    m = Bf.shape[1]
    pr = limits.proportional(m)
    if pr is None:
        raise InputError("limits: the torque capacity with per-tendon limits needs tension_min = 0, or each "
                         "tendon's tension_min the same fraction of its tension_max; the force sets "
                         "(synth check --site) take any limits", params=("tension_min", "tension_max"))
    hi, r = pr
    return capacity_profile(Bf * hi, r, 1.0, faults, None, signs, side_signs=side_signs)


def radius_violations(B: X.Matrix, limits: Limits) -> list[tuple[int, int, Fraction]]:
    """Entries (joint, tendon, b_ij), 0-based, whose moment arm breaks the pulley-radius limits.

    A nonzero entry needs radius_min ≤ |b_ij| ≤ radius_max; a zero entry means the
    tendon does not cross the joint and is always allowed.

    >>> B = [[Fraction(1), Fraction(-4)], [Fraction(0), Fraction(1, 10)]]
    >>> radius_violations(B, Limits(radius_min=0.5, radius_max=3))
    [(0, 1, Fraction(-4, 1)), (1, 1, Fraction(1, 10))]
    """
    lo = X.to_fraction(limits.radius_min)
    hi = None if limits.radius_max is None else X.to_fraction(limits.radius_max)
    return [(i, j, x) for i, row in enumerate(B) for j, x in enumerate(row)
            if x != 0 and (abs(x) < lo or (hi is not None and abs(x) > hi))]
