"""Time-budgeted global search for the strongest design when no sign pattern is fixed.

:func:`global_search` is what :func:`synth.pipeline.solve.solve` runs at sizes whose
pattern classes cannot be listed in seconds ("direct" mode). It is a multi-start over a
**fixed candidate sequence**, each candidate polished by the sequential-LP / SQP realiser
(:func:`synth.realise.realise` with no pattern, so the polish may cross onto
non-uniform sign patterns: zero minors are allowed, and every result is then checked by the
exact analysis below):

0. *screen* — structured candidates (:mod:`synth.realise.structured`: Sylvester–Hadamard
   rows, the moment-curve start and its projection onto the faces of the radius box, random
   balanced ±1 vertices of the box, cyclic designs) are ranked by the float fault-tolerant
   capacity; the best of them is checked exactly as it is (a ±1 matrix is exact), so that a
   verified design exists after the first second. Box vertices of **Klein-group-invariant
   subspaces** (:func:`_group_candidates`: every type of action of Z2 × Z2 on joints by signed
   permutations and on tendons, up to conjugacy) are screened too, ranked with a tie-break;
   balanced tight frames pushed onto the box (:func:`synth.realise.structured.frame_pool`) are
   screened separately (those of positive capacity are starts);
1. *polish* — in this order: the best group vertex, the best structured candidate, the first
   alternating start (the chirotope of points on the moment curve: maximally fault tolerant,
   the only kind that reaches f ≥ 2 reliably), a second vertex of the best group, a uniform
   random start (f = 1 only), the other structured candidates, the next group, and the
   remaining alternating / uniform starts; each polished by the realiser;
2. at large sizes (``quick_above``) those polishes are brief and the schedule starts with the
   tight frames: three brief polishes, a *refine* (the full realiser) of the best brief result,
   three more, two refines of the best brief results no refine has used; then the kinds above and
   a refine of the best of all at the end (skipped when it is a refine's result). At smaller
   sizes the tight frames come after every other step.

**Determinism and "more time never gives a worse design".** The sequence depends only on
(n, m, f, limits, mask, seed). A step either completes — then its result is a deterministic
function of the seed — or is cut by the deadline, and then its result is discarded; a step
that would likely be cut (less time left than the slowest polish so far took) is not started. The
best design is the best exact result over the completed steps, ties kept by the earlier
step, so a longer budget runs a superset (a longer prefix) of the same steps and can only
return the same design or a better one.

**Exact check of every candidate.** A candidate counts only if its exact minor signs give
fault-tolerance level ≥ f (:func:`synth.signs.chirotope.fault_tolerance_from_signs` on the
signs of :func:`synth.signs.minors.compute_minors`) and its figures are those of
:func:`synth.analysis.capacity.capacity_profile` with those exact signs. The caller
(``solve``) re-verifies the winner independently.

:func:`capacity_upper_bound` gives a bound no design within the limits can beat (see its
docstring), so ``solve`` can report the gap.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from fractions import Fraction
from itertools import product
from math import comb
from typing import Callable

import numpy as np

from synth.problem.design import Limits
from synth.problem.spec import ProblemSpec, as_problem
from synth.realise import structured as ST
from synth.status import Status


@dataclass(frozen=True)
class GlobalSearchSettings:
    """The candidate schedule of :func:`global_search` (defaults in one place)."""

    #: Structured candidates polished after the screening (best screening figure first).
    structured_keep: int = 2
    #: Random balanced ±1 vertices and cyclic designs screened (each kind).
    pool: int = 256
    #: Alternating + uniform random starts polished after the structured ones; None: by size
    #: (:meth:`random_starts_for`).
    random_starts: int | None = None
    #: Seconds for the whole search when the caller gives no time limit: the schedule ends before
    #: it at the sizes of the benchmark on an idle machine; on a loaded one it cuts the schedule
    #: from its end (the most productive steps come first).
    default_budget: float = 25.0
    #: Klein-group-invariant subspaces (:func:`synth.realise.structured.klein_types`, most regular
    #: tendon actions first): at most ``groups`` types (0: none), float elements screened at most
    #: (the count shrinks at large sizes), random interior points per type, types refined by
    #: sign-flip sweeps over their box vertices, sweeps, groups polished, and distinct vertices of
    #: the best group polished (see :func:`_group_candidates`).
    groups: int = 400
    group_elements: int = 8_000_000
    group_vertices_first: int = 8
    group_refine: int = 24
    group_sweeps: int = 3
    group_keep: int = 2
    group_top_starts: int = 2
    #: Run at most this many steps of the schedule (None: all); a deterministic cut, like a time
    #: limit that falls between two steps.
    max_steps: int | None = None
    #: Settings of the realiser for every polish (None: its defaults).
    realise: object | None = None
    #: Above this many facet-row × tendon pairs (C(m, n−1)·m; (5, 10) has 2100, (6, 13) 16 731) a
    #: polish of the full realiser costs tens of seconds, so the starts are polished briefly
    #: (``quick_iters`` LPs per phase, one final SLSQP round of ``quick_polish_iters``) and the
    #: best result is then polished in full as the last step of the schedule ("refine").
    quick_above: int = 3_000
    quick_iters: int = 60
    quick_polish_iters: int = 100
    #: With a time limit, the refine is started only if at least this many times the slowest brief
    #: polish is left (measured: about 4x at (6, 13, 1)); any other step needs once that.
    refine_factor: float = 4.0
    #: SLSQP rounds at the end of the refine (the realiser's default is 3).
    refine_final_rounds: int = 0

    #: Balanced tight frames on the box (:func:`synth.realise.structured.frame_pool`): at most
    #: ``frames`` screened (fewer past ``frame_elements`` float elements: (6, 13) 128, (7, 16) 10),
    #: the best ``frame_keep`` distinct ones polished, and at large sizes (``quick_above``) the best
    #: ``frame_refines`` brief results refined in full. At (6, 13, 1) they are the starts that reach
    #: past 1.93 (what CMA-ES restarts reach in 300 s); at smaller sizes they come last.
    frames: int = 128
    #: Random starts (each kind) at small sizes when t_min > 0 (:meth:`random_starts_for`).
    random_starts_tmin: int = 10
    frame_elements: int = 2_700_000
    frame_keep: int = 6
    frame_refines: int = 3

    #: Float elements (matrices × hyperplanes × tendons) screened at most: the pool shrinks at
    #: large sizes so that the screening takes seconds ((7, 16): 8008 hyperplanes × 16 tendons).
    screen_elements: int = 3_000_000
    #: Share of the time limit the screening of structured candidates may take (it stops between
    #: two chunks past it; at (8, 24) one candidate costs about 4 s).
    screen_share: float = 0.25
    #: A step is started only if the time left is at least its expected cost: the slowest polish so
    #: far, or before the first, this many float capacity evaluations (timed in the screening).
    first_polish_evals: float = 3.0

    def random_starts_for(self, n: int, m: int, tension_ratio: float = 0.0) -> int:
        """Polished random starts (alternating and uniform, interleaved) for an n × m problem;
        ``tension_ratio`` = t_min/t_max: with t_min > 0 the polishes end at many distinct local
        optima (at (4, 8, 1), t_min = 0.1, r_max = 0.5: 24 random starts gave 0.3656 once, 0.3624
        three times, 0.35 or less otherwise), so more starts are polished at small sizes — after
        the steps a t_min = 0 schedule has, which stay its prefix."""
        if self.random_starts is not None:
            return self.random_starts
        work = comb(m, n - 1) * m          # facet rows x tendons: the cost of one evaluation
        if work <= 3_000:
            return self.random_starts_tmin if tension_ratio > 0 else 2
        return 1

    def frames_for(self, n: int, m: int) -> int:
        """Balanced tight frames screened for an n × m problem (0: none)."""
        if self.frames <= 0 or self.frame_keep <= 0:
            return 0
        per = comb(m, n - 1) * m
        return max(min(self.frames, 4), min(self.frames, self.frame_elements // max(1, 2 * per)))

    def pool_for(self, n: int, m: int) -> int:
        """Random vertices (and cyclic designs) screened for an n × m problem."""
        per = comb(m, n - 1) * m
        # at least one of each kind; past (7, 16) one evaluation alone is over a million elements
        # ((8, 20): 77,520 hyperplanes x 20 tendons, about 0.5 s per matrix), so the pool is not
        # padded up to a fixed count (8 of each took 10 s of a 10 s limit at (8, 20))
        return max(1, min(self.pool, self.screen_elements // max(1, 2 * per)))


DEFAULT_SETTINGS = GlobalSearchSettings()
#: Above this many joints the bound uses the coordinate directions only (the LP over all
#: directions enumerates the 2^n vertices of a column's box).
BOUND_MAX_JOINTS = 10


@dataclass(frozen=True)
class StepRecord:
    """One step of the schedule: what it started from and what it gave (exact figures)."""

    index: int                      # 0-based position in the schedule
    kind: str                       # "screen" | "structured" | "group" | "alternating" | "random" | "refine"
    source: str                     # where the start came from
    start_capacity: float | None    # float screening figure of the start (user units)
    fault_tolerance: int | None     # exact level of the result
    fault_tolerant_capacity: float | None
    seconds: float
    completed: bool
    improved: bool = False
    #: False: the float capacity (then in ``fault_tolerant_capacity``) was clearly below the best so
    #: far, so the candidate could not improve it and was not checked exactly (level None)
    checked: bool = True


@dataclass(frozen=True)
class GlobalSearchResult:
    """Best design over the completed steps (``best`` is a realisation with an exact matrix)."""

    best: object | None             # synth.realise.Realisation
    steps: tuple[StepRecord, ...]
    planned: int                    # steps in the full schedule
    completed: int                  # steps completed (a prefix of the schedule)
    bound: float | None             # capacity_upper_bound for these limits
    seconds: float

    @property
    def complete(self) -> bool:
        return self.completed == self.planned


# ------------------------------------------------------------------ exact figures
def exact_figures(M, n: int, m: int, faults: int, limits: Limits):
    """(fault-tolerance level, capacity report, minor margin) of an exact matrix, all decided exactly."""
    from synth.analysis.capacity import capacity_profile
    from synth.signs.chirotope import fault_tolerance_from_signs
    from synth.signs.minors import compute_minors

    Bx = [list(r) for r in M]
    Bf = np.array([[float(q) for q in r] for r in M])
    mn = compute_minors(Bx, Bf)
    level = fault_tolerance_from_signs(mn.signs, n, m)
    cap = capacity_profile(Bf, limits.tension_min, limits.tension_max, faults, mn.values, mn.signs)
    return level, cap, float(np.abs(mn.values).min())


def _exact_matrix(Bf: np.ndarray, R: Fraction) -> tuple[tuple[Fraction, ...], ...]:
    """A screened candidate (units of r_max, entries in [−1, 1]) as an exact matrix in user units;
    ±1 and 0 stay exact, other entries are read by their shortest decimal and clipped to ±R."""
    from synth.signs.exact import to_fraction

    rows = []
    for r in Bf:
        row = []
        for x in r:
            q = Fraction(int(x)) if float(x) in (-1.0, 0.0, 1.0) else to_fraction(float(x))
            row.append(max(-Fraction(1), min(Fraction(1), q)) * R)
        rows.append(tuple(row))
    return tuple(rows)


# ------------------------------------------------------------------ upper bound
def capacity_upper_bound(n: int, m: int, faults: int, limits: Limits = Limits(), radius_max: float = 1.0,
                         mask: np.ndarray | None = None) -> float:
    """An upper bound on the fault-tolerant capacity of every n × m matrix with |b_ij| ≤ r_max
    (and the routing mask's zeros), tensions in [t_min, t_max].

    Derivation (a mean-width relaxation). If the ball of radius ρ lies in the zonotope Z_F of
    the tendons left after the failures F, then ρ ≤ h_F(u) for every unit u, where
    h_F(u) = Σ_{j∉F} c_j(u) and c_j(u) = max(t_max·uᵀb_j, t_min·uᵀb_j). The worst F for u
    removes the f largest positive c_j(u), which is at least f/m of Σ_j c_j(u) when that is
    positive, so min_F h_F(u) ≤ (1 − f/m)·h(u) for every u (also when h(u) ≤ 0). Average over
    any symmetric set of directions ±u_k with weights w_k/2 (Σ w_k = 1):
    c_j(u) + c_j(−u) = (t_max − t_min)|uᵀb_j|, so

        ρ_f ≤ (1 − f/m)(t_max − t_min) Σ_j Σ_k (w_k/2)|u_kᵀb_j|
            ≤ (1 − f/m)(t_max − t_min) Σ_j max_{v ∈ vertices of column j's box} Σ_k (w_k/2)|u_kᵀv|

    (a convex function of b_j is largest at a vertex of its box). The weights over the
    directions with entries in {−1, 0, 1} (at most three nonzero for n > 7) are chosen by an
    LP; the bound is then recomputed from those weights directly, so it holds whatever the LP
    solver's accuracy. It is loose (a mean width, not a minimum), but correct.
    """
    from scipy.optimize import linprog

    R = float(radius_max)
    dt = float(limits.tension_max) - float(limits.tension_min)
    if faults >= m:
        return 0.0
    if n > BOUND_MAX_JOINTS:
        # the coordinate directions ±e_i with equal weights: max over a column's box vertices of
        # Σ_i |v_i|/(2n) is R/(2n) per entry the mask leaves nonzero (no vertex enumeration)
        free = m * n if mask is None else int((mask != "0").sum())
        return (1.0 - faults / m) * dt * free * R / (2.0 * n) * (1.0 + 1e-12)
    dirs = [d for d in product((-1, 0, 1), repeat=n) if any(d)]
    dirs = [d for d in dirs if next(x for x in d if x) > 0]                 # one of ±u
    if n > 7:
        dirs = [d for d in dirs if sum(map(abs, d)) <= 3]
    U = np.array(dirs, float)
    U /= np.linalg.norm(U, axis=1)[:, None]
    # column boxes: free entries in [−R, R], masked zeros 0, masked sides [0, R] / [−R, 0]
    boxes: dict[tuple, int] = {}
    for j in range(m):
        key = tuple("*" if mask is None else str(mask[i, j]) for i in range(n))
        boxes[key] = boxes.get(key, 0) + 1
    verts = {}
    for key in boxes:
        opts = [{"*": (-R, R), "0": (0.0,), "+": (0.0, R), "-": (-R, 0.0)}[c] for c in key]
        verts[key] = np.array(list(product(*opts)), float)
    keys = list(boxes)
    K = len(U)
    nb = len(keys)
    # LP: min Σ_b count_b·t_b  s.t.  Σ_k w_k |u_k·v|/2 − t_b ≤ 0 (v vertex of box b), Σ w = 1, w ≥ 0
    A, rhs = [], []
    for b, key in enumerate(keys):
        Vb = np.abs(verts[key] @ U.T) / 2.0                                 # (V, K)
        row = np.zeros((len(Vb), K + nb))
        row[:, :K] = Vb
        row[:, K + b] = -1.0
        A.append(row)
        rhs.append(np.zeros(len(Vb)))
    c = np.concatenate([np.zeros(K), np.array([boxes[k] for k in keys], float)])
    res = linprog(c, A_ub=np.vstack(A), b_ub=np.concatenate(rhs), A_eq=np.concatenate([np.ones(K), np.zeros(nb)])[None],
                  b_eq=[1.0], bounds=[(0, None)] * (K + nb), method="highs")
    w = np.full(K, 1.0 / K) if res.status != 0 else np.clip(res.x[:K], 0.0, None)
    w = w / w.sum()
    total = sum(boxes[key] * float((np.abs(verts[key] @ U.T) / 2.0 @ w).max()) for key in keys)
    return (1.0 - faults / m) * dt * total * (1.0 + 1e-12)


# ------------------------------------------------------------------ the search
def _streams(seed: int, count: int = 6) -> list[np.random.Generator]:
    """Independent random streams, one per start strategy (vertex pool, cyclic pool, groups,
    alternating starts, uniform starts, tight frames): adding or resizing one strategy leaves the
    others' draws unchanged (child k of a SeedSequence does not depend on how many are spawned)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence([int(seed), 0x9E12]).spawn(count)]


def _params_of(G, X: np.ndarray) -> np.ndarray:
    """The parameters of an invariant matrix (its entry at each orbit's first member, signed)."""
    flat = np.asarray(X, float).reshape(-1)
    C = np.zeros(G.params)
    for e in range(len(flat) - 1, -1, -1):
        k = G.orbit[e]
        if k >= 0:
            C[k] = flat[e] * G.orbit_sign[e]
    return C


def _group_candidates(n, m, faults, tr, mask, rng, settings: GlobalSearchSettings) -> list:
    """Box vertices of Klein-group-invariant subspaces (:func:`structured.klein_types`), best first.

    Every candidate is ranked by its float capacity, ties broken by the mean of the lowest tenth
    of its support values (vertices of one subspace often tie). Stage 1: ``group_vertices_first``
    random interior points of each of the first types (as many as ``group_elements`` allows, at
    most ``groups``; box vertices of a subspace are mostly not fault tolerant, interior points
    rank the subspaces better). Stage 2: for the best ``group_refine`` types, the box vertex with
    the signs of their best point, then up to ``group_sweeps`` sweeps that flip one parameter's
    sign at a time and move to the best flip while it improves. Returned: ``group_top_starts``
    distinct vertices of the best group, then the best vertex of each next group, from
    ``group_keep`` groups. Deterministic for ``rng``'s state."""
    per = 2 * comb(m, n - 1) * m
    budget = settings.group_elements // max(1, per)          # matrices screened at most
    reserve = settings.group_refine * (1 + settings.group_sweeps * n * m // 4)    # stage 2 at most
    count = min(settings.groups, max(0, budget - reserve) // max(1, settings.group_vertices_first))
    if count < 1:
        return []
    types = ST.klein_types(n, m, limit=count)
    groups = [G for G in (ST.klein_group(n, m, *t) for t in types[:count]) if G is not None]
    if not groups:
        return []

    def order_of(cap, low):
        return np.lexsort((np.arange(len(cap)), -low, -np.round(cap, 9)))

    def rank(X, which):
        cap, low = ST.batched_capacity(X, faults, tr, 1.0, soft=0.1)
        cap = np.where(np.isfinite(cap), cap, -np.inf)
        low = np.where(np.isfinite(low), low, -np.inf)
        return cap, low, order_of(cap, low)

    # stage 1: random interior points of every subspace (entries of random sign, |c| in [0.3, 1]);
    # box vertices of one subspace are mostly not fault tolerant, interior points rank better
    k1 = settings.group_vertices_first
    Xs, ws = [], []
    for gi, G in enumerate(groups):
        C = rng.uniform(0.3, 1.0, (k1, G.params)) * np.where(rng.random((k1, G.params)) < 0.5, -1.0, 1.0)
        Xs.append(ST._apply_mask(np.sign(G.matrices(C)), mask) * np.abs(G.matrices(C)) if mask is not None
                  else G.matrices(C))
        ws.append(np.full(k1, gi))
    X, which = np.concatenate(Xs), np.concatenate(ws)
    cap, low, order = rank(X, which)
    used = len(X)
    keep_groups = []
    for i in order.tolist():
        if int(which[i]) not in keep_groups:
            keep_groups.append(int(which[i]))
        if len(keep_groups) >= settings.group_refine:
            break
    first = {}
    for i in order.tolist():
        first.setdefault(int(which[i]), i)
    V = np.array([np.where(X[first[g]] > 0, 1.0, np.where(X[first[g]] < 0, -1.0, 0.0)) for g in keep_groups])
    vc, vl, _ = rank(V, np.array(keep_groups))
    used += len(V)
    pool = [(X, which, cap, low), (V, np.array(keep_groups), vc, vl)]
    # stage 2: from each group's best vertex, flip one parameter's sign at a time, all groups at
    # once, moving to the best flip while it improves (capacity, then the low mean)
    state = {g: (float(vc[r]), float(vl[r]), V[r]) for r, g in enumerate(keep_groups)}
    params = {g: _params_of(groups[g], state[g][2]) for g in state}
    for _ in range(settings.group_sweeps):
        live = [g for g in keep_groups if groups[g].params and used + groups[g].params <= budget]
        if not live:
            break
        flips, owner = [], []
        for g in live:
            C = np.repeat(params[g][None], groups[g].params, axis=0)
            C[np.arange(len(C)), np.arange(len(C))] *= -1.0
            flips.append(ST._apply_mask(groups[g].matrices(C), mask))
            owner.append(np.full(len(C), g))
            used += len(C)
        F, W = np.concatenate(flips), np.concatenate(owner)
        fc, fl, _ = rank(F, W)
        pool.append((F, W, fc, fl))
        moved = False
        for g in live:
            idx = np.flatnonzero(W == g)
            j = idx[np.lexsort((idx, -fl[idx], -np.round(fc[idx], 9)))[0]]
            if (round(fc[j], 9), fl[j]) > (round(state[g][0], 9), state[g][1]):
                state[g] = (float(fc[j]), float(fl[j]), F[j])
                params[g] = _params_of(groups[g], F[j])
                moved = True
        if not moved:
            break
    X, which, cap, low = (np.concatenate([p[c] for p in pool]) for c in range(4))
    order = order_of(cap, low)
    picked, per_group = [], {}
    for i in order.tolist():
        if not np.isfinite(cap[i]) or cap[i] <= 0:
            break
        g = int(which[i])
        if g not in per_group and len(per_group) >= settings.group_keep:
            continue
        want = settings.group_top_starts if not per_group or g == next(iter(per_group)) else 1
        have = per_group.setdefault(g, [])
        if len(have) >= want or any(np.array_equal(X[i], X[j]) for j in have):
            continue
        have.append(i)
        G = groups[g]
        picked.append(ST.Candidate(np.array(X[i]), float(cap[i]), f"{G.label} group of order {G.order}, "
                                                                  f"{G.params} parameters"))
    return picked


def _schedule(n, m, faults, limits, mask, seed, settings: GlobalSearchSettings, rmin: float,
              random_starts: int | None = None, screen_deadline: float | None = None):
    """Screened structured candidates and the list of polish starts, deterministic for a seed
    (past ``screen_deadline`` the screening stops between two chunks of candidates: only at
    sizes where one chunk costs seconds, (8, 20) and up, is the schedule then cut by the clock)."""
    r_vertex, r_cyclic, r_group, r_alt, r_uni, r_frame = _streams(seed)
    parts, sources = [], []

    def clip(X):
        X = np.asarray(X, float)
        if rmin > 0:        # nonzero entries at least r_min (units of r_max); zeros only where masked
            small = (np.abs(X) < rmin) & ((mask != "0")[None] if mask is not None else True)
            X = np.where(small, np.where(X >= 0, rmin, -rmin), X)
        return X

    def add(X, src):
        X = clip(X)
        parts.append(X)
        sources.extend([src] * len(X))

    add(ST.hadamard_starts(n, m, mask), "hadamard")
    cheb = ST.chebyshev_starts(n, m, rmin)
    add(ST._apply_mask(cheb[1:], mask) if mask is not None else cheb, "chebyshev" if mask is None else "faces")
    pool = settings.pool_for(n, m)
    add(ST.vertex_pool(n, m, pool, r_vertex, mask), "vertex")
    add(ST.cyclic_pool(n, m, pool, r_cyclic, mask), "cyclic")
    X = np.concatenate(parts)
    tr = limits.tension_min / limits.tension_max
    stats: dict = {}
    top = ST.screen(X, sources, faults, tr, 1.0, settings.structured_keep, deadline=screen_deadline, stats=stats)
    nf = settings.frames_for(n, m)
    ftop = []
    if nf:
        F = clip(ST.frame_pool(n, m, nf, r_frame, mask))
        ftop = ST.screen(F, ["frame"] * len(F), faults, tr, 1.0, settings.frame_keep, deadline=screen_deadline)
    # a frame whose screened capacity is not positive is not f-fault tolerant: its polish (14.7 s at
    # (5, 11, 2) under load) seldom gives a design, so it is not a start
    frames = [("frame", "balanced tight frame", c.matrix, c.score) for c in ftop if c.score > 0]
    grp = [replace(c, matrix=clip(c.matrix[None])[0]) for c in _group_candidates(n, m, faults, tr, mask, r_group,
                                                                                 settings)]
    k = settings.random_starts_for(n, m, tr) if random_starts is None else random_starts
    alt = ST.alternating_starts(n, m, k, r_alt)
    if mask is not None:
        alt = np.where(mask[None] == "0", 0.0, alt)
    low = max(rmin, 0.2)
    uni = r_uni.uniform(low, 1.0, (k, n, m)) * np.where(r_uni.random((k, n, m)) < 0.5, -1.0, 1.0)
    if mask is not None:
        uni = ST._apply_mask(np.sign(uni), mask) * np.abs(uni)
    # the order of the polishes: the kinds that most often hold the best design first (the
    # schedule is cut by the time limit from its end)
    structured = [("structured", c.source, c.matrix, c.score) for c in top]
    groups = [("group", c.source, c.matrix, c.score) for c in grp]
    randoms = []
    for i in range(k):
        randoms.append(("alternating", "alternating", alt[i], None))
        if faults < 2:          # uniform random matrices seldom reach f >= 2; alternating ones always start there
            randoms.append(("random", "uniform", uni[i], None))
    starts = groups[:1] + structured[:1] + randoms[:1] + groups[1:2] + randoms[1:2] + structured[1:] \
        + groups[2:] + randoms[2:]
    per_candidate = stats.get("seconds", 0.0) / max(1, stats.get("screened", 0))
    return top, starts, frames, len(X) + nf, per_candidate


def global_search(problem: ProblemSpec | int, m: int | None = None, *, settings: GlobalSearchSettings = DEFAULT_SETTINGS,
                  progress: Callable[[str], None] | None = None, random_starts: int | None = None,
                  **problem_fields) -> GlobalSearchResult:
    """The strongest f-fault-tolerant design found by the fixed schedule within the time limit.

    ``problem`` is a :class:`synth.problem.spec.ProblemSpec` (or n, with m and its fields as
    keywords, as for :func:`synth.realise.realise`); no pattern is fixed. Its ``time_limit``
    (default ``settings.default_budget``) bounds the whole search; the best design over the
    completed steps is returned (see the module docstring for why a longer limit never gives
    a worse one). ``best`` is None only if no step produced an f-fault-tolerant matrix.
    ``random_starts`` (e.g. ``solve --starts``) overrides the settings' alternating/uniform
    starts.

    Examples
    --------
    >>> g = global_search(2, 5, faults=1, settings=GlobalSearchSettings(structured_keep=1, random_starts=0, pool=16))
    >>> g.best.fault_tolerant_capacity <= g.bound, g.completed == g.planned
    (True, True)
    """
    from synth.realise import Realisation

    t0 = time.monotonic()
    spec = as_problem(problem, m, **problem_fields)
    say = progress or (lambda s: None)
    n, m, faults, limits = spec.n, spec.m, spec.faults, spec.limits
    budget = settings.default_budget if spec.time_limit is None else float(spec.time_limit)
    deadline = t0 + budget
    mask = spec.mask
    R = float(limits.radius_max)
    Rq = Fraction(repr(R))
    rmin = float(limits.radius_min) / R
    scale = R * float(limits.tension_max)
    bound = capacity_upper_bound(n, m, faults, limits, R, mask)
    steps: list[StepRecord] = []
    best = None                 # (capacity, Realisation, index of the step that gave it)

    def consider(M, kind, source, start_cap, t1, iters=0, msg=""):
        nonlocal best
        M = _snap_tiny(M, Rq, limits.radius_min, mask)
        if best is not None:
            # float pre-check: a candidate whose float capacity is clearly below the incumbent cannot
            # improve it (a hyperplane the float test leaves out as degenerate only lowers the
            # exact figure), so the exact minors — seconds at (7, 16) — are not computed
            Bf = np.array([[float(q) for q in row] for row in M]) / R
            est = float(ST.batched_capacity(Bf[None], faults, limits.tension_min / limits.tension_max, 1.0)[0]) * scale
            if np.isfinite(est) and est < best[0] - 1e-9 * max(1.0, abs(best[0])):
                steps.append(StepRecord(len(steps), kind, source, start_cap, None, est, time.monotonic() - t1, True,
                                        False, checked=False))
                return est
        level, cap, mg = exact_figures(M, n, m, faults, limits)
        ok = level >= faults and _in_limits(M, Rq, Fraction(repr(float(limits.radius_min))), mask)
        ftc = cap.fault_tolerant_capacity if ok else None
        improved = ok and (best is None or ftc > best[0])
        if improved:
            best = (ftc, Realisation(status=Status.REALISED, dof=n, tendons=m, pattern={}, matrix=M,
                                     minor_margin=mg, capacity_radius=cap.capacity_radius,
                                     fault_tolerant_capacity=ftc, torque_box_scale=None, objective="capacity",
                                     faults=faults, limits=limits, seed=spec.seed, starts_tried=len(steps) + 1,
                                     iterations=iters, seconds=time.monotonic() - t0,
                                     message=msg or f"global search, {kind} start"), len(steps))
        steps.append(StepRecord(len(steps), kind, source, start_cap, level, ftc, time.monotonic() - t1, True,
                                improved))
        return ftc

    t1 = time.monotonic()
    top, starts, frames, screened, per_eval = _schedule(n, m, faults, limits, mask, spec.seed, settings, rmin, random_starts,
                                      screen_deadline=t0 + settings.screen_share * budget)
    if top:
        c = top[0]
        consider(_exact_matrix(c.matrix, Rq), "screen", c.source, c.score * scale, t1)
        say(f"screened {screened} structured candidates: best {c.source}, "
            f"fault-tolerant capacity {c.score * scale:.4g}")
    else:
        steps.append(StepRecord(0, "screen", "", None, None, None, time.monotonic() - t1, True))
    full_rs = settings.realise
    quick = comb(m, n - 1) * m > settings.quick_above
    if quick:
        from synth.settings import RealiseSettings

        base = full_rs or RealiseSettings()
        step_rs = base.with_(max_iter=settings.quick_iters,
                             polish=base.polish.with_(final_rounds=1, final_iters=settings.quick_polish_iters))
        # the refine: the full sequential LP; its final SLSQP rounds are left out (at (6, 13, 1) they
        # took 40 of its 50 s and changed nothing: 1.7976 with and without)
        refine_rs = base.with_(polish=base.polish.with_(final_rounds=settings.refine_final_rounds))
        # the tight frames first (brief), the best unrefined brief result refined after the third
        # and twice after the last of them (on a loaded machine the schedule may not reach its end),
        # then the other kinds, and the best of all refined at the end
        ranked = [("refine", "best unrefined", None, None)]
        k = settings.frame_refines
        head = frames[:3] + ranked[:min(1, k)] + frames[3:] + ranked * max(0, k - 1) if frames else []
        if not frames:
            starts = starts[:1] + [("refine", "best so far", None, None)] + starts[1:]
        starts = head + starts + [("refine", "best so far", None, None)]
    else:
        step_rs = refine_rs = full_rs
        starts = starts + frames
    planned = 1 + len(starts)
    refined = None                  # the realisation the last refine started from or produced
    done_from: set[int] = set()     # steps whose result a refine started from (or that are refines)
    results: dict[int, object] = {}  # step index → its exact-checked realisation (f-fault tolerant)
    for kind, source, X0, sc in starts:
        if time.monotonic() >= deadline or (settings.max_steps is not None and len(steps) >= settings.max_steps):
            break
        # a step that would likely be cut is not started (it would be discarded, and the realiser
        # can overrun its limit): the slowest polish so far, times refine_factor for the refine
        brief = [x.seconds for x in steps[1:] if x.completed and x.kind != "refine"]
        full = [x.seconds for x in steps if x.completed and x.kind == "refine"
                and (x.source == "best so far" or x.source.startswith("best unrefined"))]
        # before any polish has been timed: a polish costs at least first_polish_evals float
        # evaluations of the capacity (measured in the screening; at (8, 24) about 4 s each, so a
        # 20 s limit is not overrun by a first polish that cannot finish)
        first = settings.first_polish_evals * per_eval
        if kind == "refine":
            need = max(full) if full else settings.refine_factor * max(brief, default=first)
        else:
            need = max(brief, default=first)
        if need and deadline - time.monotonic() < need:
            break
        t1 = time.monotonic()
        if kind == "refine":
            if best is None:
                break
            if source == "best unrefined":
                # the best exact result of a completed brief polish no refine has started from (ties:
                # the earlier step) — deterministic, like every step
                pool = [(-steps[i].fault_tolerant_capacity, i) for i in results if i not in done_from]
                if not pool:
                    steps.append(StepRecord(len(steps), kind, "nothing left to refine", None, None, None, 0.0, True))
                    continue
                src = min(pool)[1]
                done_from.add(src)
                source = f"best unrefined (step {src})"
                X0 = results[src].matrix_float() / R
            else:
                if best[1] is refined or best[2] in done_from:      # nothing new since the last refine
                    steps.append(StepRecord(len(steps), kind, "unchanged since the last refine", None, None, None,
                                            0.0, True))
                    continue
                refined = best[1]
                done_from.add(best[2])
                X0 = best[1].matrix_float() / R
        try:
            r = _polish(replace(spec, time_limit=max(1e-3, deadline - time.monotonic())), np.asarray(X0) * R,
                        refine_rs if kind == "refine" else step_rs)
        except ValueError:      # the realiser cannot start from a degenerate matrix: this step gives nothing
            r = None
        sc_user = None if sc is None else sc * scale
        if time.monotonic() >= deadline:          # cut by the deadline: not a deterministic result
            steps.append(StepRecord(len(steps), kind, source, sc_user, None, None, time.monotonic() - t1, False))
            break
        if r is not None and r.matrix is not None and r.status == Status.REALISED:
            v = consider(r.matrix, kind, source, sc_user, t1, r.iterations, r.message)
            if kind == "refine":
                done_from.add(len(steps) - 1)
                if steps[-1].improved:
                    refined = best[1]
            elif v is not None and v > 0:
                results[len(steps) - 1] = r        # a start for a later refine (exact or float figure)
        else:
            steps.append(StepRecord(len(steps), kind, source, sc_user, None, None, time.monotonic() - t1, True))
            v = None
        say(f"start {len(steps) - 1}/{planned - 1} ({kind}): "
            + ("no f-fault-tolerant matrix" if v is None else f"fault-tolerant capacity {v:.4g}"
               + ("" if steps[-1].checked else " (float; below the best, not checked exactly)"))
            + (f"; best {best[0]:.4g}" if best else ""))
    done = sum(1 for s in steps if s.completed)
    return GlobalSearchResult(None if best is None else best[1], tuple(steps), planned, done, bound,
                              time.monotonic() - t0)


def _polish(spec: ProblemSpec, X0: np.ndarray, realise_settings=None):
    """One step's polish: the realiser from ``X0`` (user units), no pattern, one start."""
    from synth.realise import realise

    return realise({}, spec, starts=1, initial=[X0], settings=realise_settings)


#: Entries below this fraction of r_max in size are set to exactly 0 (when the limits allow a zero):
#: the polish leaves round-off such as −1.9e−16 where an entry crossed zero, which no pulley can
#: realise and which ``synth check`` rejects as a moment arm.
TINY_ENTRY = Fraction(1, 10 ** 12)


def _snap_tiny(M, R: Fraction, radius_min: float, mask):
    """``M`` with entries |q| < TINY_ENTRY·R set to 0 (not when radius_min > 0 or the mask fixes a
    side: then such an entry is outside the limits and the candidate is refused)."""
    if float(radius_min) > 0:
        return M
    cut = TINY_ENTRY * R
    rows = []
    for i, row in enumerate(M):
        rows.append(tuple(Fraction(0) if (q != 0 and abs(q) < cut and (mask is None or mask[i, j] in "*0")) else q
                          for j, q in enumerate(row)))
    return tuple(rows)


def _in_limits(M, R: Fraction, rmin: Fraction, mask) -> bool:
    """Exact: |b_ij| ≤ r_max, nonzero |b_ij| ≥ r_min, and the mask's zeros and sides."""
    for i, row in enumerate(M):
        for j, q in enumerate(row):
            if abs(q) > R or (q != 0 and abs(q) < rmin):
                return False
            if mask is not None:
                ch = mask[i, j]
                if (ch == "0" and q != 0) or (ch == "+" and q <= 0) or (ch == "-" and q >= 0):
                    return False
    return True
