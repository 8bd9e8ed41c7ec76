"""Designs for routing masks with block structure, by composition, verified as a whole.

A hand or gripper routes each tendon over the joints of one finger (and the shared base
joints): its routing mask has **blocks**. Tendon j crosses the joints S_j (its nonzero rows);
the blocks are the maximal supports S_1, …, S_K, each with the tendons whose support lies in
it. The rule (proved in ``docs/hand-tutorial.md``, section "Why composition is sound"):

    if the supports cover every joint and each block's tendons, restricted to its own rows
    B[S_k, G_k], are f-fault tolerant in |S_k| dimensions, then B is f-fault tolerant;
    and its fault-tolerant capacity is at least the smallest block's.

(For y ≠ 0 pick a block with y_{S_k} ≠ 0 — one exists because the supports cover the joints;
after any f breaks that block still has a tendon with y·b_j > 0 among its survivors, so no
y ≠ 0 has yᵀb_j ≤ 0 for every survivor. For the capacity, the support function of the
zonotope is the sum of the blocks' support functions, h(y) = Σ_k h_k(y_{S_k}) ≥
Σ_k r_k |y_{S_k}| ≥ min_k r_k · |y| because the supports cover the joints.)

:func:`compose` runs it: find the blocks (:func:`find_blocks`, merging a block that has too
few tendons to be f-fault tolerant on its own into its neighbour), design each distinct block
with ``solve`` (a block that repeats — four equal fingers — is designed once), assemble, then

- verify the **whole** matrix independently: the exact hyperplane test and one exact LP per
  failure set where C(m, n−1)·m fits :data:`synth.analysis.capacity.MAX_HYPERPLANE_ENTRIES`,
  else the LP/MILP method of :mod:`synth.analysis.lp` (exact certificates for the level);
- optimise the whole with the sequential-LP / SQP realiser under the mask, started from the
  composition, where the exact capacity fits; the composition is kept when the polish does not
  beat it, so the result is never weaker than the composition;
- past that size, report the fault-tolerant capacity as the composition's certified lower
  bound (the smallest block's exact figure) with an upper estimate from directions that are
  block facet normals.

The caller (:func:`synth.pipeline.solve.solve`) passes its own ``solve`` for the blocks, so this
module does not import the solve driver.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from fractions import Fraction
from itertools import combinations
from math import comb
from typing import Callable

import numpy as np

from synth.problem.design import Limits
from synth.problem.spec import ProblemSpec, parse_routing
from synth.numfmt import fmt_down, fmt_up
from synth.status import Status

#: Seconds for a composed design when the caller gives no time limit: the blocks, the whole's
#: verification and the polish (a 23-joint hand needs about a minute of it on one core).
DEFAULT_COMPOSE_TIME = 180.0
#: At most this many seconds for one distinct block's design (its own solve) and for the whole's
#: polish, whatever the time limit: a longer search rarely improves a block of this size much.
BLOCK_TIME_CAP = 60.0
POLISH_TIME_CAP = 120.0
#: Polishes of the whole (the composition and variants, :func:`polish_starts`) within the polish time,
#: and the share of the time left kept for the whole's verification after them.
POLISH_STARTS = 6
#: Random box vertices under the mask screened for the polish starts (:func:`vertex_starts`).
VERTEX_POOL = 4096
#: ... at most this many hyperplane × tendon × candidate float terms (the gripper: 3,367 vertices;
#: seven joints and 18 tendons: 60).
VERTEX_ELEMENTS = 20_000_000
VERIFY_SHARE = 0.25
#: A polish is given the time left divided by this (the realiser may overrun its limit about 2x).
POLISH_OVERRUN = 2.5
#: Share of the budget the blocks get when a polish of the whole will follow (else 0.8).
BLOCK_SHARE = 0.45
#: Block entries below this fraction of radius_max are set to 0 when the block stays f-fault
#: tolerant: the realiser leaves round-off such as 3e-12 where an entry wanted to be 0, and the
#: float capacity of a hyperplane spanned by such columns loses all its digits.
SNAP_FRACTION = Fraction(1, 10 ** 9)
#: Block entries are rounded to this many significant digits (see :func:`_clean`) when that costs
#: at most CLEAN_LOSS of the block's fault-tolerant capacity.
CLEAN_DIGITS = 6
CLEAN_LOSS = 1e-4
#: The whole's failure sets of the asked size are each re-checked by an exact LP when at most
#: this many (46 tendons, f = 1: 46; f = 2: 1035).
MAX_EXACT_SETS = 5_000


@dataclass(frozen=True)
class Block:
    """A group of tendons and the joints they cross (0-based), with the mask restricted to them."""

    joints: tuple[int, ...]
    tendons: tuple[int, ...]
    mask: str                       # rows: ``joints``, columns: ``tendons``

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def m(self) -> int:
        return len(self.tendons)


def find_blocks(routing, n: int, m: int, faults: int) -> tuple[Block, ...] | None:
    """The blocks of a routing mask, or None when it has no block structure (one block).

    Each tendon's support is its nonzero rows. The maximal supports (not inside another) are
    the blocks' joints; a tendon joins the first block whose joints contain its support. A
    block with fewer than |S| + 2f + 1 tendons cannot be f-fault tolerant alone and is merged
    with the block sharing most joints with it. None also when a joint is crossed by no tendon
    (then no matrix with the mask is controllable, and the plain solve says so).

    >>> [(b.joints, b.tendons) for b in find_blocks("******;***000;000***", 3, 6, 0)]
    [((0, 1), (0, 1, 2)), ((0, 2), (3, 4, 5))]
    >>> find_blocks("******;******", 2, 6, 1) is None
    True
    """
    mask = parse_routing(routing, n, m)
    supp = [frozenset(i for i in range(n) if mask[i, j] != "0") for j in range(m)]
    if set().union(*supp) != set(range(n)):
        return None
    maximal: list[frozenset] = []
    for s in sorted(set(supp), key=lambda s: (-len(s), sorted(s))):
        if s and not any(s <= t for t in maximal):
            maximal.append(s)
    groups = [[set(s), []] for s in maximal]
    for j, s in enumerate(supp):
        k = next(k for k, g in enumerate(groups) if s <= g[0])
        groups[k][1].append(j)
    while len(groups) > 1:
        short = [k for k, (S, G) in enumerate(groups) if len(G) < len(S) + 2 * faults + 1]
        if not short:
            break
        k = short[0]
        others = [o for o in range(len(groups)) if o != k]
        o = max(others, key=lambda o: (len(groups[o][0] & groups[k][0]), -o))
        groups[o][0] |= groups[k][0]
        groups[o][1] += groups[k][1]
        del groups[k]
    if len(groups) < 2:
        return None
    out = []
    for S, G in groups:
        rows, cols = sorted(S), sorted(G)
        out.append(Block(tuple(rows), tuple(cols), ";".join("".join(mask[i, j] for j in cols) for i in rows)))
    return tuple(sorted(out, key=lambda b: b.tendons))


def has_block_structure(routing, n: int, m: int, faults: int) -> bool:
    """Whether :func:`find_blocks` finds two or more blocks."""
    return routing is not None and find_blocks(routing, n, m, faults) is not None


@dataclass(frozen=True)
class BlockDesign:
    """One block's design (user units, exact), its own figures, and whether it repeats an earlier one."""

    block: Block
    matrix: tuple[tuple[Fraction, ...], ...] | None
    fault_tolerance: int | None
    fault_tolerant_capacity: float | None
    seconds: float
    same_as: int | None = None      # index of the block whose design it reuses
    message: str = ""
    capacity_radius: float | None = None


@dataclass(frozen=True)
class Composition:
    """What :func:`compose` found: the whole matrix, how it was verified, its figures."""

    status: Status                  # SOLVED | NOT_REALISED
    blocks: tuple[BlockDesign, ...]
    matrix: tuple[tuple[Fraction, ...], ...] | None
    fault_tolerance: int | None
    capacity_radius: float | None
    fault_tolerant_capacity: float | None        # exact figure, or the composition's lower bound
    capacity_exact: bool                         # False: fault_tolerant_capacity is the certified lower bound
    capacity_upper: float | None                 # an upper estimate when not exact
    composed_capacity: float | None              # the composition's own figure (before the polish)
    worst_failure: tuple[int, ...]
    verified: bool
    checks: tuple[str, ...]
    method: str                                  # "exact" | "lp": how the whole was verified
    polished: bool                               # the polish of the whole beat the composition
    seconds: float
    message: str


# ------------------------------------------------------------------ figures
def exact_fits(n: int, m: int, faults: int) -> bool:
    """Whether the exact hyperplane test and the exact capacity fit the size limits."""
    from synth.analysis.capacity import MAX_HYPERPLANE_ENTRIES, failure_sets_problem

    return comb(m, n - 1) * m <= MAX_HYPERPLANE_ENTRIES and failure_sets_problem(m, faults) is None


def _float(M) -> np.ndarray:
    return np.array([[float(q) for q in r] for r in M])


def block_capacity(M, faults: int, limits: Limits) -> tuple[int, float, float]:
    """(exact fault-tolerance level, capacity radius, fault-tolerant capacity) of a block matrix,
    the level and every sign decided exactly."""
    from synth.realise.global_search import exact_figures

    level, cap, _ = exact_figures(M, len(M), len(M[0]), faults, limits)
    return level, cap.capacity_radius, cap.fault_tolerant_capacity


def _support(Bf: np.ndarray, y: np.ndarray, alive: np.ndarray, t_min: float, t_max: float) -> float:
    x = y @ Bf[:, alive]
    return float(np.maximum(t_max * x, t_min * x).sum())


def capacity_upper_estimate(Bf: np.ndarray, blocks, faults: int, limits: Limits) -> float:
    """An upper estimate of the whole's fault-tolerant capacity: h(y)/|y| of the whole after a
    failure set inside one block, over the directions y that are the block's own hyperplane
    normals (zero outside its joints). Any y gives h(y)/|y| ≥ the capacity after that set."""
    n, m = Bf.shape
    best = np.inf
    t0, t1 = limits.tension_min, limits.tension_max
    for b in blocks:
        sub = Bf[np.ix_(b.joints, b.tendons)]
        k = b.n
        for f in range(faults + 1):
            for F in combinations(range(b.m), f):
                alive_b = [j for j in range(b.m) if j not in F]
                alive = np.ones(m, dtype=bool)
                alive[[b.tendons[j] for j in F]] = False
                for S in combinations(alive_b, k - 1):
                    A = sub[:, list(S)]
                    if k == 1:
                        u = np.ones(1)
                    else:
                        _, sv, vt = np.linalg.svd(A.T)
                        if sv.size < k - 1 or sv[-1] <= 1e-9 * max(1.0, sv[0]):
                            continue
                        u = vt[-1]
                    for s in (1.0, -1.0):
                        y = np.zeros(n)
                        y[list(b.joints)] = s * u
                        best = min(best, _support(Bf, y, alive, t0, t1) / float(np.linalg.norm(y)))
    return float(best)


# ------------------------------------------------------------------ compose
def _clean(M, faults: int, limits: Limits, mask_rows) -> tuple:
    """``M`` with entries below SNAP_FRACTION·radius_max set to 0 where the mask allows and the rest
    rounded to CLEAN_DIGITS significant digits (within the radius limits), if it stays f-fault
    tolerant (decided exactly) and keeps its fault-tolerant capacity to CLEAN_LOSS; else ``M``.

    Why: a block used twice (two equal fingers) whose entries agree only to 1e-14 gives the whole
    hyperplanes that are exactly spanned but conditioned like 1e-15, whose float normals lose every
    digit; with short decimals the copies agree exactly and such a set is exactly degenerate."""
    rmax = Fraction(repr(float(limits.radius_max)))
    rmin = Fraction(repr(float(limits.radius_min)))
    cut = SNAP_FRACTION * rmax

    def one(q, ch):
        if q == 0:
            return q
        if abs(q) < cut and ch == "*" and rmin == 0:
            return Fraction(0)
        r = Fraction(f"{float(q):.{CLEAN_DIGITS}g}")
        r = max(-rmax, min(rmax, r))
        return r if abs(r) >= rmin and (r > 0) == (q > 0) else q

    S = tuple(tuple(one(q, mask_rows[i][j]) for j, q in enumerate(r)) for i, r in enumerate(M))
    if S == tuple(map(tuple, M)):
        return M
    level, _, cap = block_capacity(S, faults, limits)
    _, _, cap0 = block_capacity(M, faults, limits)
    return S if level >= faults and cap >= cap0 * (1 - CLEAN_LOSS) else M


def _assemble(n: int, m: int, designs) -> tuple[tuple[Fraction, ...], ...]:
    B = [[Fraction(0)] * m for _ in range(n)]
    for d in designs:
        for a, i in enumerate(d.block.joints):
            for c, j in enumerate(d.block.tendons):
                B[i][j] = d.matrix[a][c]
    return tuple(map(tuple, B))


def compose(spec: ProblemSpec, solve_block: Callable[[ProblemSpec], object], *,
            blocks: tuple[Block, ...] | None = None, polish: bool = True,
            progress: Callable[[str], None] | None = None, realise_settings=None) -> Composition:
    """Design a block-structured routing by composition, verify the whole, polish it.

    Parameters
    ----------
    spec : the whole problem (its ``routing`` must have block structure, see :func:`find_blocks`).
    solve_block : designs one block: called with the block's :class:`ProblemSpec` (its rows of
        the mask, the same faults, limits and seed, a share of the time), returns an object with
        ``ok``, ``matrix`` and ``message`` (a :class:`synth.pipeline.solve.SolveResult`).
    blocks : the blocks (default: :func:`find_blocks`).
    polish : optimise the whole under the mask from the composition where its exact capacity fits.
    progress : called with a line of text at each step.

    Returns
    -------
    Composition : "no design" is a status (a block without a design), not an exception.
    """
    t0 = time.monotonic()
    say = progress or (lambda s: None)
    n, m, f, limits = spec.n, spec.m, spec.faults, spec.limits
    blocks = blocks or find_blocks(spec.routing, n, m, f)
    if blocks is None:
        raise ValueError("compose: the routing mask has no block structure")
    budget = DEFAULT_COMPOSE_TIME if spec.time_limit is None else spec.time_limit
    deadline = t0 + budget
    left = lambda: max(0.05, deadline - time.monotonic())           # noqa: E731
    fits = exact_fits(n, m, f)
    share = BLOCK_SHARE if (polish and fits) else 0.8
    distinct: dict[tuple, int] = {}
    for k, b in enumerate(blocks):
        distinct.setdefault((b.n, b.m, b.mask), k)
    say(f"{len(blocks)} blocks ({', '.join(f'{b.n} joints × {b.m} tendons' for b in blocks)}): "
        f"{len(distinct)} distinct block design(s), the whole verified "
        + ("exactly" if fits else "by the LP/MILP method"))
    designs: list[BlockDesign] = []
    done = 0
    for k, b in enumerate(blocks):
        first = distinct[(b.n, b.m, b.mask)]
        if first != k:
            d = designs[first]
            designs.append(replace(d, block=b, seconds=0.0, same_as=first))
            continue
        t1 = time.monotonic()
        tl = min(BLOCK_TIME_CAP, share * left() / max(1, len(distinct) - done))
        free = set(b.mask) <= {"*", ";"}
        sub = ProblemSpec(b.n, b.m, faults=f, limits=limits, routing=None if free else b.mask, seed=spec.seed,
                          time_limit=tl)
        say(f"block {k + 1}/{len(blocks)}: joints {','.join(str(i + 1) for i in b.joints)}, tendons "
            f"{b.tendons[0] + 1}-{b.tendons[-1] + 1}: designing {b.n} × {b.m} ({tl:.0f} s)")
        r = solve_block(sub)
        done += 1
        if not getattr(r, "ok", False) or r.matrix is None:
            designs.append(BlockDesign(b, None, None, None, time.monotonic() - t1, message=r.message))
            return _failed(spec, designs, t0, f"block {k + 1} (joints {','.join(str(i + 1) for i in b.joints)}): "
                                              f"no {f}-fault-tolerant design: {r.message}")
        rows = b.mask.split(";")
        M = _clean(tuple(map(tuple, r.matrix)), f, limits, rows)
        level, r0, cap = block_capacity(M, f, limits)
        designs.append(BlockDesign(b, M, level, cap, time.monotonic() - t1, capacity_radius=r0))
        say(f"block {k + 1}: {level}-fault tolerant, fault-tolerant capacity {fmt_down(cap)}")
    B = _assemble(n, m, designs)
    composed_lower = min(d.fault_tolerant_capacity for d in designs)
    best, polished = B, False
    if fits:
        from synth.realise.global_search import exact_figures

        level, cap, _ = exact_figures(B, n, m, f, limits)
        composed = cap.fault_tolerant_capacity
        say(f"composition: {level}-fault tolerant, fault-tolerant capacity {fmt_down(composed)} (exact)")
        if polish and left() > 1.0:
            tl = min(POLISH_TIME_CAP, (1 - VERIFY_SHARE) * left())
            say(f"optimising the whole under the mask from the composition, box vertices and variants "
                f"({POLISH_STARTS} polishes at most, {tl:.0f} s)")
            stop = time.monotonic() + tl
            best_cap, slowest = composed, 0.0
            rng = np.random.default_rng(spec.seed)
            vx = vertex_starts(n, m, blocks, f, limits, POLISH_STARTS // 2, rng)
            for k, X0 in enumerate(polish_starts(B, blocks, spec.seed, POLISH_STARTS, limits.radius_max, vx)):
                now = time.monotonic()
                if now + max(1.0, slowest) > stop:
                    break                           # a polish that would be cut is not started
                # the realiser can run past its own limit (measured: 18 s for 10 s at 7 × 18), so
                # each polish is asked for a fraction of what is left
                got = polish_whole(spec, X0, (stop - now) / POLISH_OVERRUN, realise_settings)
                slowest = max(slowest, time.monotonic() - now)
                if got is not None and got[1] > best_cap:
                    best, best_cap, polished = got[0], got[1], True
                say(f"polish {k + 1}/{POLISH_STARTS}: "
                    + (f"no {f}-fault-tolerant result" if got is None else f"fault-tolerant capacity {fmt_down(got[1])}")
                    + f"; best {best_cap:.4g}")
            if not polished:
                say("polish: no improvement on the composition; keeping it")
    else:
        composed = composed_lower
    return _verify(spec, designs, best, composed, polished, fits, t0, left())


def vertex_starts(n: int, m: int, blocks, faults: int, limits: Limits, count: int, rng, pool: int = VERTEX_POOL):
    """The ``count`` best of ``pool`` random box vertices under the mask (each block's rows balanced
    ±1 over its tendons, the mask's zeros and signs kept), ranked by their float fault-tolerant
    capacity (a ranking only; every polished result is figured exactly); those with capacity > 0."""
    from synth.realise.structured import batched_capacity, vertex_pool

    pool = max(8, min(pool, VERTEX_ELEMENTS // (comb(m, n - 1) * m)))
    X = np.zeros((pool, n, m))
    for b in blocks:
        sub = np.array([list(r) for r in b.mask.split(";")])
        X[np.ix_(np.arange(pool), b.joints, b.tendons)] = vertex_pool(b.n, b.m, pool, rng, sub)
    v = batched_capacity(X, faults, limits.tension_min / limits.tension_max, 1.0)
    order = [int(k) for k in np.argsort(-v) if np.isfinite(v[k]) and v[k] > 0]
    return [X[k] * limits.radius_max for k in order[:count]]


def polish_starts(B, blocks, seed: int, count: int, radius_max: float = 1.0, vertices=()):
    """The composition, then (deterministic for a seed) the best box vertices under the mask
    (``vertices``) alternating with variants of the composition: the own rows of some blocks negated
    (each block stays f-fault tolerant: a row sign is a change of joint coordinates, so the
    composition is still sound) and a small perturbation of the nonzero entries — the shared rows
    couple the blocks, and the polish finds different optima from different starts."""
    rng = np.random.default_rng(seed)
    Bf = _float(B)
    yield Bf
    vertices = list(vertices)
    shared = {i for i in range(Bf.shape[0]) if sum(i in b.joints for b in blocks) > 1}
    for k in range(count - 1):
        if k % 2 == 0 and vertices:
            yield vertices.pop(0)
            continue
        X = Bf.copy()
        for b in blocks[1:]:
            own = [i for i in b.joints if i not in shared]
            flip = [i for i in own if rng.random() < 0.5]
            for i in flip:
                X[i, list(b.tendons)] *= -1
        nz = X != 0
        X[nz] = np.clip(X[nz] * (1 + 0.1 * rng.standard_normal(int(nz.sum()))), -radius_max, radius_max)
        yield X


def polish_whole(spec: ProblemSpec, B, time_limit: float, realise_settings=None):
    """(matrix, exact fault-tolerant capacity) of the realiser's polish of the whole from ``B``
    under the mask, when it is f-fault tolerant within the limits and the mask; else None."""
    from synth.realise import realise
    from synth.realise.global_search import exact_figures

    from synth.realise.global_search import GlobalSearchSettings
    from synth.settings import RealiseSettings

    n, m, f = spec.n, spec.m, spec.faults
    gs = GlobalSearchSettings()
    rs = realise_settings or RealiseSettings()
    if comb(m, n - 1) * m > gs.quick_above:
        # the global search's brief polish at this size: a full one runs for minutes past its limit
        rs = rs.with_(max_iter=gs.quick_iters,
                      polish=rs.polish.with_(final_rounds=1, final_iters=gs.quick_polish_iters))
    try:
        r = realise({}, replace(spec, time_limit=time_limit), starts=1, initial=[_float(B)], settings=rs)
    except ValueError:
        return None
    if r.matrix is None or r.status != Status.REALISED or not mask_respected(r.matrix, spec):
        return None
    level, cap, _ = exact_figures(r.matrix, n, m, f, spec.limits)
    if level < f:
        return None
    return tuple(map(tuple, r.matrix)), cap.fault_tolerant_capacity


def mask_respected(M, spec: ProblemSpec) -> bool:
    """Exactly: the mask's zeros are 0, its + and - entries have their sign."""
    mk = spec.mask
    if mk is None:
        return True
    return not any((ch == "0" and q != 0) or (ch == "+" and q <= 0) or (ch == "-" and q >= 0)
                   for i, row in enumerate(M) for j, q in enumerate(row) for ch in [mk[i, j]])


def limits_respected(M, limits: Limits) -> bool:
    rmax, rmin = Fraction(repr(float(limits.radius_max))), Fraction(repr(float(limits.radius_min)))
    return all(abs(q) <= rmax and (q == 0 or abs(q) >= rmin) for row in M for q in row)


def _failed(spec, designs, t0, msg) -> Composition:
    return Composition(Status.NOT_REALISED, tuple(designs), None, None, None, None, False, None, None, (), False, (),
                       "", False, time.monotonic() - t0, msg)


def verify_whole(B, faults: int, limits: Limits, time_limit: float | None = None):
    """Independent check of the whole matrix: (level, checked statements, problems, method).

    Exact where the hyperplane test fits: the exact analysis's level, then one exact LP per
    failure set of size ``faults`` (:func:`synth.verify.verify_fault_tolerance`). Else the
    LP/MILP method (:func:`synth.analysis.lp.analyse_lp`: the level with exact certificates)
    and the same exact LPs per failure set of size ``faults`` where they are few."""
    n, m = len(B), len(B[0])
    checked, problems = [], []
    if exact_fits(n, m, faults):
        from synth.analysis.analyse import analyse

        a = analyse([list(r) for r in B], faults=faults, limits=limits)
        level, method = a.fault_tolerance, "exact"
        checked.append(f"exact hyperplane test: {level}-fault tolerant")
    else:
        from synth.analysis.lp import analyse_lp

        a = analyse_lp([list(r) for r in B], limits=limits, ranges=False, time_limit=time_limit)
        level, method = a.fault_tolerance, "lp"
        fatal = ",".join(str(j + 1) for j in a.smallest_fatal)
        checked.append(f"LP/MILP method: {level}-fault tolerant (smallest fatal set {{{fatal}}} with an exact "
                       f"witness; no smaller set fatal: {a.lower_bound})")
    if level < faults:
        problems.append(f"the whole is only {level}-fault tolerant, {faults} asked")
    elif comb(m, faults) <= MAX_EXACT_SETS:
        ok, why = _sets_survive(B, faults)
        checked += list(ok)
        problems += list(why)
    return level, checked, problems, method


def _sets_survive(B, faults: int):
    """Every failure set of size ``faults`` keeps an exact positive null vector (one exact LP each)."""
    from synth.verify.checks import controllable_exact

    m = len(B[0])
    Bq = [list(r) for r in B]
    for F in combinations(range(m), faults):
        keep = [j for j in range(m) if j not in F]
        ok, _ = controllable_exact([[r[j] for j in keep] for r in Bq])
        if not ok:
            return (), (f"after breaking {[i + 1 for i in F]} not controllable",)
    return (f"all {comb(m, faults)} failure sets of size {faults} keep an exact positive null vector",), ()


def _verify(spec, designs, B, composed, polished, fits, t0, time_left) -> Composition:
    n, m, f, limits = spec.n, spec.m, spec.faults, spec.limits
    level, checked, problems, method = verify_whole(B, f, limits, time_limit=max(10.0, time_left))
    (checked if mask_respected(B, spec) else problems).append(
        "routing mask " + ("respected exactly" if mask_respected(B, spec) else "violated"))
    ok_lim = limits_respected(B, limits)
    (checked if ok_lim else problems).append(
        f"radius limits {limits.radius_min:g} <= |b_ij| <= {limits.radius_max:g} " + ("hold exactly" if ok_lim
                                                                                     else "violated"))
    Bf = _float(B)
    if fits:
        from synth.analysis.capacity import capacity_profile

        cap = capacity_profile(Bf, limits.tension_min, limits.tension_max, f,
                               *_exact_minors(B))
        r0, ftc, worst, upper, exact = cap.capacity_radius, cap.fault_tolerant_capacity, cap.worst_failure, None, True
    else:
        lows = [d.fault_tolerant_capacity for d in designs]
        k = int(np.argmin(lows))
        ftc, worst, exact = lows[k], (), False
        upper = capacity_upper_estimate(Bf, [d.block for d in designs], f, limits)
        r0 = min(d.capacity_radius for d in designs)
        checked.append(f"fault-tolerant capacity >= {fmt_down(ftc, 6)} by the composition bound (the smallest block's exact "
                       f"figure, block {k + 1}); at most {fmt_up(upper, 6)} (a block facet direction)")
    verified = not problems
    msg = (f"{n} joints, {m} tendons in {len(designs)} blocks: survives any {level} broken tendon(s); fault-tolerant "
           f"capacity {'' if exact else '>= '}{fmt_down(ftc)} after any {f}" if verified
           else "verification failed: " + "; ".join(problems))
    return Composition(Status.SOLVED if verified else Status.NOT_REALISED, tuple(designs), B, level, r0, ftc, exact,
                       upper, composed, tuple(worst), verified, tuple(checked + [f"PROBLEM: {x}" for x in problems]),
                       method, polished, time.monotonic() - t0, msg)


def _exact_minors(B):
    from synth.signs.minors import compute_minors

    mn = compute_minors([list(r) for r in B], _float(B))
    return mn.values, mn.signs


# ------------------------------------------------------------------ buildable sizes, tolerance
def blocks_of(B, routing, n: int, m: int, faults: int):
    """The blocks of a routing mask with each block's rows and columns of ``B`` (exact)."""
    blocks = find_blocks(routing, n, m, faults)
    if blocks is None:
        raise ValueError("the routing mask has no block structure")
    return [(b, tuple(tuple(B[i][j] for j in b.tendons) for i in b.joints)) for b in blocks]


def discretise_composed(B, routing, faults: int, catalogue, limits: Limits, time_limit: float | None = None,
                        seed: int = 0, continuous_capacity: float | None = None, progress=None):
    """Buildable sizes for a composed design past the exact limits: each distinct block rounded to
    the catalogue by :func:`synth.realise.discrete.discretise` (its own mask's zeros kept, checked
    exactly), the whole assembled and verified by :func:`verify_whole`; the fault-tolerant capacity
    is the composition's certified lower bound (the smallest block's exact figure).
    Returns a :class:`synth.realise.discrete.DiscreteResult`."""
    from synth.realise.discrete import DiscreteResult, discretise

    t0 = time.monotonic()
    n, m = len(B), len(B[0])
    parts = blocks_of(B, routing, n, m, faults)
    done: dict[tuple, object] = {}
    per = None if time_limit is None else time_limit / max(1, len({(b.mask, M) for b, M in parts}))
    out = [[Fraction(0)] * m for _ in range(n)]
    caps, radii, evals, stopped = [], [], 0, "converged"
    for b, M in parts:
        key = (b.mask, M)
        if key not in done:
            done[key] = discretise(M, faults, catalogue, limits.tension_min, limits.tension_max, time_limit=per,
                                   seed=seed, progress=progress, mask=b.mask)
        d = done[key]
        evals += d.evaluations
        stopped = "time limit" if d.stopped == "time limit" else stopped
        if not d.ok:
            return DiscreteResult(tuple(map(tuple, out)), catalogue, faults, -1, float("nan"), float("nan"),
                                  continuous_capacity, False, (f"block {b.joints}: no buildable {faults}-fault-"
                                                               "tolerant design",), evals,
                                  time.monotonic() - t0, stopped)
        caps.append(d.fault_tolerant_capacity)
        radii.append(d.capacity_radius)
        for a, i in enumerate(b.joints):
            for c, j in enumerate(b.tendons):
                out[i][j] = d.matrix[a][c]
    W = tuple(map(tuple, out))
    level, checked, problems, _ = verify_whole(W, faults, limits)
    ok = not problems and all(catalogue.allows(q) for r in W for q in r)
    checked.append(f"fault-tolerant capacity >= {min(caps):.6g} by the composition bound (the smallest block's "
                   "exact figure)")
    return DiscreteResult(W, catalogue, faults, level, min(radii), min(caps), continuous_capacity, ok,
                          tuple(checked + [f"PROBLEM: {p}" for p in problems]), evals, time.monotonic() - t0, stopped)


def composed_tolerance(B, routing, faults: int, limits: Limits) -> tuple[float, int]:
    """(ε, block) certified for the whole past the exact limits: the smallest of the blocks' exact
    radius tolerances (:func:`synth.verify.tolerance.radius_tolerance`, each certified exactly). If
    every nonzero entry moves by less than ε (zeros stay zero), every block stays f-fault tolerant
    in its own joints, so the whole does by the composition rule. Only this lower side is claimed:
    a perturbation that breaks one block need not break the whole."""
    from synth.verify.tolerance import radius_tolerance

    n, m = len(B), len(B[0])
    best, arg = None, -1
    seen: dict[tuple, float] = {}
    for k, (b, M) in enumerate(blocks_of(B, routing, n, m, faults)):
        if M not in seen:
            t = radius_tolerance(M, limits.tension_min, limits.tension_max, level=faults)
            seen[M] = t.epsilon or 0.0
        if best is None or seen[M] < best:
            best, arg = seen[M], k
    return float(best), arg
