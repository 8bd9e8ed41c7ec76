"""Fault-tolerant single-element extensions of a sign pattern, counted by a compiled search.

Deleting one tendon from an f-fault-tolerant uniform chirotope on m tendons leaves an
(f−1)-fault-tolerant one on m−1 (every hyperplane loses at most one tendon from each side). So
every f-fault-tolerant chirotope on m tendons is, in exactly one way, a *parent* χ' on the first
m−1 tendons — (f−1)-fault-tolerant — together with the C(m−1, n−1) signs χ(A ∪ {m}) of the minors
that contain the last tendon. :func:`count_extensions` counts those sign vectors for a given
parent: a depth-first search over the new signs (numba-compiled), each assignment checked against

* the three-term Grassmann–Plücker relations on m tendons that involve the new tendon (for ±1
  sign vectors these characterise uniform chirotopes, as in :mod:`synth.search.encoding`), and
* the exact fault-tolerance criterion: every hyperplane spanned by n−1 tendons has at least f+1
  of the others strictly on each side (checked on partial assignments too, to prune).

Summing over the parents gives the number of labelled f-fault-tolerant chirotopes on m tendons:

    N(n, m, f) = Σ over classes c of (n, m−1, f−1)  |orbit(c)| · extensions(c),

since the number of extensions is the same for every relabelling and for the negation of a parent.
This is a second, independent way to the labelled count that the orbit classification prints
(:func:`synth.search.enumerate.enumerate_patterns`): different code (no SAT solver, no symmetry
breaking), a different decomposition of the same set. The tests compare the two at several
sizes; :mod:`synth.distributed.extension_count` runs the sum as Dask tasks.

**Liftings: the same count by contraction.** The minors that hold the last tendon are, as a
sign vector of rank n−1 on the other m−1 tendons, the *contraction* χ/m: χ/m(A) = χ(A ∪ {m}).
It is again a uniform chirotope, and it tolerates the same f faults: its hyperplanes are those
of χ through tendon m, with the same tendons on the same sides. So every f-fault-tolerant χ is,
in exactly one way, an f-fault-tolerant contraction of rank n−1 on m−1 tendons together with the
C(m−1, n) signs of the minors without tendon m (a single-element *lifting* of the contraction,
the dual of an extension), and

    N(n, m, f) = Σ over classes c of (n−1, m−1, f)  |orbit(c)| · liftings(c).

:func:`count_liftings` counts them by the same search with the roles of the two sets of minors
exchanged. The two sums split the same set along different lines — at (4, 9, 1) 160,020
parents of (4, 8, 0) with about 10⁴ extensions each against 2,958 contractions of (3, 8, 1)
with about 10⁵·⁵ liftings each — so their agreement checks both. Liftings also count f = 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations

import numpy as np

from synth.errors import InputError
from synth.signs.chirotope import gp_relations, hyperplane_sides
from synth.signs.combinatorics import minor_index


@dataclass(frozen=True)
class SearchTables:
    """The constraints of a sign search over groups of minors, rank n on m tendons.

    A decision sets a group: every minor of group k gets ``grp_sign`` times the decision's sign
    (one minor per group for an extension; an orbit of a symmetry for :func:`symmetric_tables`).
    Minors in no group are given (the parent's)."""

    n: int
    m: int
    faults: int
    old_pos: np.ndarray      # positions of the given minors (for an extension: the parent's, in its order)
    grp_start: np.ndarray    # (K+1,) group k is grp_pos[grp_start[k]:grp_start[k+1]], in search order
    grp_pos: np.ndarray
    grp_sign: np.ndarray
    gp_pos: np.ndarray       # (R, 3, 2) minor positions of the relations that involve a group
    gp_coef: np.ndarray      # (R, 3)
    gp_start: np.ndarray     # (K+1,) relations whose last group is k: gp_list[gp_start[k]:gp_start[k+1]]
    gp_list: np.ndarray
    card_pos: np.ndarray     # (H, L) minor positions of the tendons off each hyperplane
    card_fac: np.ndarray     # (H, L) side factors
    card_start: np.ndarray   # (K+1,) hyperplanes touched by group k (CSR, as for gp)
    card_list: np.ndarray


def _csr(lists, K):
    start = np.zeros(K + 1, dtype=np.int64)
    for vs in lists:
        for v in vs:
            start[v + 1] += 1
    start = np.cumsum(start)
    out = np.empty(start[-1], dtype=np.int64)
    fill = start[:-1].copy()
    for i, vs in enumerate(lists):
        for v in vs:
            out[fill[v]] = i
            fill[v] += 1
    return start, out


def _tables(n: int, m: int, faults: int, old_pos: np.ndarray, groups: list) -> SearchTables:
    mi = minor_index(n, m)
    K = len(groups)
    order = np.full(mi.size, -1, dtype=np.int64)            # minor position -> group
    for k, g in enumerate(groups):
        for p, _ in g:
            order[p] = k
    rels = []
    for r in gp_relations(n, m):
        pos = [[mi.position(S), mi.position(T)] for _, S, T in r.terms]
        vs = {int(order[p]) for t in pos for p in t if order[p] >= 0}
        if vs:                          # (a relation of the given minors alone holds already)
            rels.append((pos, [c for c, _, _ in r.terms], vs))
    hs = hyperplane_sides(n, m)
    cards = [([p for _, p, _ in row], [f for _, _, f in row], {int(order[p]) for _, p, _ in row if order[p] >= 0})
             for row in hs.sides]
    # search order: greedily the group that completes the most relations (they prune only when
    # complete), then the one in most hyperplanes already begun
    rank = np.full(K, -1, dtype=np.int64)
    left = [len(vs) for _, _, vs in rels]
    of_var = [[] for _ in range(K)]
    for i, (_, _, vs) in enumerate(rels):
        for v in vs:
            of_var[v].append(i)
    begun = np.zeros(len(cards), dtype=np.int64)
    card_of = [[] for _ in range(K)]
    for h, (_, _, vs) in enumerate(cards):
        for v in vs:
            card_of[v].append(h)
    for step in range(K):
        free = np.flatnonzero(rank < 0)
        score = [(sum(1 for i in of_var[v] if left[i] == 1), sum(int(begun[h]) for h in card_of[v]), -v) for v in free]
        v = int(free[max(range(len(free)), key=lambda j: score[j])])
        rank[v] = step
        for i in of_var[v]:
            left[i] -= 1
        for h in card_of[v]:
            begun[h] += 1
    ordered = [groups[k] for k in np.argsort(rank)]
    grp_start = np.cumsum([0] + [len(g) for g in ordered]).astype(np.int64)
    grp_pos = np.array([p for g in ordered for p, _ in g], dtype=np.int64)
    grp_sign = np.array([s for g in ordered for _, s in g], dtype=np.int8)
    gp_last = [[max(int(rank[v]) for v in vs)] for _, _, vs in rels]     # checked when its last group is set
    touch = [sorted(int(rank[v]) for v in vs) for _, _, vs in cards]
    gp_start, gp_list = _csr(gp_last, K)
    card_start, card_list = _csr(touch, K)
    return SearchTables(
        n, m, faults, np.asarray(old_pos, dtype=np.int64), grp_start, grp_pos, grp_sign,
        np.array([pos for pos, _, _ in rels], dtype=np.int64).reshape(-1, 3, 2),
        np.array([c for _, c, _ in rels], dtype=np.int64).reshape(-1, 3), gp_start, gp_list,
        np.array([ps for ps, _, _ in cards], dtype=np.int64), np.array([fs for _, fs, _ in cards], dtype=np.int64),
        card_start, card_list)


@lru_cache(maxsize=16)
def extension_tables(n: int, m: int, faults: int) -> SearchTables:
    """The extension search: the parent's minors given, one group per minor holding tendon m."""
    mi, mp = minor_index(n, m), minor_index(n, m - 1)
    old_pos = np.array([mi.position(S) for S in mp.sets.tolist()], dtype=np.int64)
    new = [mi.position(tuple(A) + (m - 1,)) for A in combinations(range(m - 1), n - 1)]
    return _tables(n, m, faults, old_pos, [[(p, 1)] for p in new])


@lru_cache(maxsize=16)
def lifting_tables(n: int, m: int, faults: int) -> SearchTables:
    """The lifting search: the contraction's minors (those holding tendon m, in the order of the
    rank-(n−1) minors of the first m−1 tendons) given, one group per minor without tendon m."""
    mi, mc = minor_index(n, m), minor_index(n - 1, m - 1)
    old_pos = np.array([mi.position(tuple(A) + (m - 1,)) for A in mc.sets.tolist()], dtype=np.int64)
    new = [mi.position(tuple(S)) for S in mi.sets.tolist() if m - 1 not in S]
    return _tables(n, m, faults, old_pos, [[(p, 1)] for p in new])


def symmetric_tables(n: int, m: int, faults: int, perm: tuple, sign: int) -> SearchTables | None:
    """The search for the patterns g·χ = χ, g = (perm, sign) (:mod:`synth.search.burnside`): one group
    per orbit of g on the minors, χ(π(S)) = sign·ε(π, S)·χ(S) along it; None when an orbit comes
    back to its start with the opposite sign (then no pattern has this symmetry)."""
    from synth.signs.chirotope import _sort_sign
    mi = minor_index(n, m)
    seen = np.zeros(mi.size, dtype=bool)
    groups = []
    for S in map(tuple, mi.sets.tolist()):
        p = mi.position(S)
        if seen[p]:
            continue
        g, T, s = [], S, 1
        while True:
            q = mi.position(T)
            if seen[q]:
                if q != p or s != 1:        # back at the start: the signs must agree
                    return None
                break
            seen[q] = True
            g.append((q, s))
            U, eps = _sort_sign([perm[e] for e in T])
            T, s = U, s * sign * eps
        groups.append(g)
    return _tables(n, m, faults, np.zeros(0, dtype=np.int64), groups)


def _search(z, grp_start, grp_pos, grp_sign, gp_pos, gp_coef, gp_start, gp_list, card_pos, card_fac,
            card_start, card_list, lo, hi, cap, out, val, state, budget):
    """Depth-first search over the groups' signs (z holds the given minors, 0 at the groups').

    A relation is checked when its last sign (in search order) is set; a hyperplane's side counts
    whenever one of its signs is set (a side already too full prunes at once). Counts every
    completion; the first ``cap`` are written to ``out`` (rows of full sign vectors).

    Resumable: ``val`` (0: not tried, 1: trying +1, 2: trying −1 per group), ``z`` and
    ``state`` = [depth, count, finished] carry the search between calls; a call visits at most
    ``budget`` nodes (so that the caller can watch a clock) and returns the count so far.

    (Unit propagation was tried: it visits fewer nodes, but each costs more, and the search took
    twice as long at (4, 9, 1).)"""
    K = grp_start.shape[0] - 1
    L = card_pos.shape[1]
    if K == 0:                               # (callers always have a group to set)
        state[2] = 1
        return 0
    k = state[0]
    count = state[1]
    nodes = 0
    while k >= 0:
        if nodes >= budget:
            state[0] = k
            state[1] = count
            return count
        nodes += 1
        if val[k] == 2:
            val[k] = 0
            for i in range(grp_start[k], grp_start[k + 1]):
                z[grp_pos[i]] = 0
            k -= 1
            continue
        val[k] += 1
        v = 1 if val[k] == 1 else -1
        for i in range(grp_start[k], grp_start[k + 1]):
            z[grp_pos[i]] = v * grp_sign[i]
        ok = True
        for q in range(gp_start[k], gp_start[k + 1]):
            r = gp_list[q]
            npos = 0
            for t in range(3):
                if gp_coef[r, t] * z[gp_pos[r, t, 0]] * z[gp_pos[r, t, 1]] > 0:
                    npos += 1
            if npos == 3 or npos == 0:
                ok = False
                break
        if ok:
            for q in range(card_start[k], card_start[k + 1]):
                h = card_list[q]
                npos = 0
                nneg = 0
                for j in range(L):
                    s = card_fac[h, j] * z[card_pos[h, j]]
                    if s > 0:
                        npos += 1
                    elif s < 0:
                        nneg += 1
                if npos > hi or nneg > L - lo:
                    ok = False
                    break
        if not ok:
            continue
        if k == K - 1:
            if count < cap:
                for i in range(z.shape[0]):
                    out[count, i] = z[i]
            count += 1
            continue
        k += 1
    state[0] = k
    state[1] = count
    state[2] = 1
    return count


#: Nodes the compiled search visits between two looks at the clock (a few milliseconds).
NODES_PER_CALL = 200_000


@lru_cache(maxsize=1)
def _kernel():
    try:
        import numba
    except ImportError:          # pragma: no cover - numba is a dependency; plain Python is slow but right
        return _search
    return numba.njit(cache=True, nogil=True)(_search)


def _check(x, n: int, m: int, faults: int, lifting: bool = False) -> np.ndarray:
    what, low = ("liftings", 2) if lifting else ("extensions", 1)
    if not all(isinstance(v, (int, np.integer)) for v in (n, m, faults)) or not (low <= n < m) or faults < 0:
        raise InputError(f"{what}: need whole numbers {low} <= n < m and faults >= 0, got n={n}, m={m}, "
                         f"faults={faults}")
    x = np.asarray(x)
    r = n - 1 if lifting else n
    size = minor_index(r, m - 1).size
    if x.shape != (size,) or not np.isin(x, (-1, 1)).all():
        raise InputError(f"{what}: the {'contraction' if lifting else 'parent'} must be {size} signs ±1 "
                         f"(rank {r} on {m - 1} tendons), got shape {x.shape}")
    return x.astype(np.int8)


def _count(t: SearchTables, z: np.ndarray, cap: int, deadline: float | None = None):
    """(count, the first ``cap`` completions, finished): ``finished`` False when ``deadline``
    (time.monotonic) passed first, the count then being of the completions found so far."""
    import time
    L = t.card_pos.shape[1]
    out = np.zeros((cap, z.size), dtype=np.int8)
    val = np.zeros(max(len(t.grp_start) - 1, 1), dtype=np.int8)
    state = np.zeros(3, dtype=np.int64)
    kern = _kernel()
    while True:
        c = kern(z, t.grp_start, t.grp_pos, t.grp_sign, t.gp_pos, t.gp_coef, t.gp_start, t.gp_list,
                 t.card_pos, t.card_fac, t.card_start, t.card_list, t.faults + 1, L - t.faults - 1, cap, out,
                 val, state, NODES_PER_CALL)
        if state[2]:
            return int(c), out[:min(c, cap)], True
        if deadline is not None and time.monotonic() > deadline:
            return int(c), out[:min(c, cap)], False


def _run(x, n, m, faults, cap, lifting=False, deadline=None):
    x = _check(x, n, m, faults, lifting)
    t = (lifting_tables if lifting else extension_tables)(n, m, faults)
    z = np.zeros(minor_index(n, m).size, dtype=np.int8)
    z[t.old_pos] = x
    return _count(t, z, cap, deadline)


def count_until(x, n: int, m: int, faults: int, lifting: bool, deadline: float | None) -> int | None:
    """:func:`count_extensions` (or :func:`count_liftings`, ``lifting``) that stops at ``deadline``
    (time.monotonic): None when it passed first (a partial count is no count)."""
    c, _, done = _run(x, n, m, faults, 0, lifting, deadline)
    return c if done else None


def count_symmetric(n: int, m: int, faults: int, perm, sign: int, deadline: float | None = None):
    """Number of f-fault-tolerant uniform chirotopes χ on m tendons with (perm, sign)·χ = χ, i.e.
    χ(π(S)) = sign·ε(π, S)·χ(S) for every minor S (ε: the sign of sorting π(S)).

    With ``deadline`` (time.monotonic) returns (count, finished): the count found so far and False
    when the deadline passed first.

    >>> count_symmetric(3, 7, 1, (1, 2, 0, 4, 5, 3, 6), 1)     # a (3, 3, 1) rotation
    72
    """
    perm = tuple(int(e) for e in perm)
    if sorted(perm) != list(range(m)) or sign not in (1, -1):
        raise InputError(f"count_symmetric: need a permutation of 0..{m - 1} and a sign ±1, got {perm}, {sign}")
    if not (1 <= n <= m) or faults < 0:
        raise InputError(f"count_symmetric: need 1 <= n <= m and faults >= 0, got n={n}, m={m}, faults={faults}")
    t = symmetric_tables(n, m, faults, perm, sign)
    if t is None:
        c, done = 0, True
    else:
        c, _, done = _count(t, np.zeros(minor_index(n, m).size, dtype=np.int8), 0, deadline)
    return c if deadline is None else (c, done)


def count_extensions(x, n: int, m: int, faults: int) -> int:
    """Number of f-fault-tolerant uniform chirotopes on m tendons whose deletion of the last tendon
    is the parent ``x`` (±1 signs of rank n on m−1 tendons, lexicographic minor order).

    Examples
    --------
    Three vectors positively span the plane only if the third lies in the cone opposite the
    first two, so a basis of the plane has one such extension:

    >>> count_extensions([1], 2, 3, 0)
    1
    """
    return _run(x, n, m, faults, 0)[0]


def list_extensions(x, n: int, m: int, faults: int, limit: int = 100_000) -> np.ndarray:
    """The extensions :func:`count_extensions` counts, as full sign vectors on m tendons (at most
    ``limit``; an :class:`InputError` when there are more)."""
    c, out, _ = _run(x, n, m, faults, int(limit))
    if c > limit:
        raise InputError(f"extensions: {c} extensions, more than limit={limit}; raise the limit")
    return out


def count_liftings(x, n: int, m: int, faults: int) -> int:
    """Number of f-fault-tolerant uniform chirotopes χ of rank n on m tendons whose contraction by
    the last tendon is ``x``: χ(A ∪ {m}) = x(A) for the (n−1)-subsets A of the first m−1 tendons
    (±1 signs in lexicographic minor order). Zero unless ``x`` itself tolerates f faults.

    Examples
    --------
    On the line, a tendon pulling each way is the contraction of a planar pattern with three
    tendons; exactly one of its two liftings positively spans the plane:

    >>> count_liftings([1, -1], 2, 3, 0)
    1
    """
    return _run(x, n, m, faults, 0, lifting=True)[0]


def list_liftings(x, n: int, m: int, faults: int, limit: int = 100_000) -> np.ndarray:
    """The liftings :func:`count_liftings` counts, as full sign vectors on m tendons (at most
    ``limit``; an :class:`InputError` when there are more)."""
    c, out, _ = _run(x, n, m, faults, int(limit), lifting=True)
    if c > limit:
        raise InputError(f"liftings: {c} liftings, more than limit={limit}; raise the limit")
    return out
