"""Incremental realisation: place the columns one at a time, each inside an open cone.

With the columns of a set P already fixed (exact integers), the minors that
involve one new column p and n−1 columns S ⊆ P are *linear* in p:
det[p_S, p] = u_S · p with u_S the cofactor normal of p_S. The new column
must therefore lie in the open polyhedral cone

    { p : χ(S ∪ e) · ε(S, e) · u_S · p > 0  for every (n−1)-set S ⊆ P }

(ε the sign of moving e from the last place to its sorted place). The cone
is found by one small LP (maximise the smallest normalised slack, entries in
[−1, 1]); its centre is scaled and rounded to the smallest integer vector
that satisfies every one of these inequalities **exactly** (integer
determinants), so the next column sees exact previous columns. When every
column has been placed, every minor sign has been checked exactly once.

The greedy choice (the centre of each cone) can make a later cone empty even
for a realisable pattern; random element orders and random integer bases
give different attempts. An empty cone proves nothing about the pattern.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.optimize import linprog

from synth.signs.combinatorics import minor_index
from synth.signs.exact import det_int

#: A cone whose centre has a normalised slack below this (entries in [−1, 1]) counts as empty:
#: below it the float LP cannot tell an open cone from a flat one.
CONE_MIN_SLACK = 1e-9
#: Largest integer scale tried when rounding a cone's centre (entries up to this in absolute value).
ROUND_MAX_SCALE = 4096
#: Rank 3 cones with at most this many pairs of rows are found from their extreme rays (numpy,
#: about 20 times cheaper than an LP); larger ones, and every other rank, by the LP.
RAY_MAX_COMBOS = 1000


def _sort_sign(S: tuple[int, ...], e: int) -> int:
    """(−1)^{#elements of S greater than e}: det[p_S, p_e] = this · D_{sorted(S ∪ e)}."""
    return -1 if sum(1 for s in S if s > e) % 2 else 1


def _cofactor(cols: list[list[int]], n: int) -> list[int]:
    """Integer normal u with u·x = det[cols, x] (cols: n−1 integer columns of length n)."""
    if n == 3:          # det[a, b, x] = (a × b)·x
        (a0, a1, a2), (b0, b1, b2) = cols
        return [a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0]
    if n == 2:          # det[a, x] = a0 x1 − a1 x0
        (a0, a1), = cols
        return [-a1, a0]
    u = []
    for i in range(n):
        sub = [[cols[j][r] for j in range(n - 1)] for r in range(n) if r != i]
        u.append((-1) ** (i + n - 1) * det_int(sub))
    return u


def _round_into_cone(c: np.ndarray, rows_int: list[list[int]]) -> list[int] | None:
    """Smallest-scale integer vector q ≈ s·c with every row·q > 0 exactly (None if none up to the cap)."""
    c = c / np.max(np.abs(c))
    A = np.array(rows_int, dtype=float) if rows_int else np.zeros((0, len(c)))
    norms = np.linalg.norm(A, axis=1) if len(A) else np.zeros(0)
    s = 1
    while s <= ROUND_MAX_SCALE:
        q = np.rint(s * c)
        if q.any():
            f = A @ q
            # float screen with a relative safety factor, then the exact test in integers
            if (f > 1e-9 * norms * np.abs(q).max()).all():
                qi = [int(v) for v in q]
                if all(sum(a * b for a, b in zip(r, qi)) > 0 for r in rows_int):
                    return qi
        s = s + 1 if s < 16 else int(s * 1.25) + 1
    return None


def _cone_point(An: np.ndarray, n: int):
    """A well-inside point c of the open cone {p : An p > 0} (rows of An unit), and its smallest slack.

    Few rows (at most RAY_MAX_COMBOS sets of n−1 rows): the cone's extreme rays are among the
    normals of n−1 rows; the normalised sum of the feasible ones lies inside. Otherwise (or when that
    point is too close to a face), one LP: maximise t with An p ≥ t, −1 ≤ p ≤ 1. None: empty cone.
    """
    k = len(An)
    if n == 3 and k * (k - 1) // 2 <= RAY_MAX_COMBOS:
        i, j = np.triu_indices(k, 1)
        R = np.cross(An[i], An[j])
        R = R[np.linalg.norm(R, axis=1) > 1e-12]
        R = R / np.linalg.norm(R, axis=1)[:, None]
        R = np.concatenate([R, -R])
        ok = (R @ An.T > -1e-12).all(axis=1)
        if ok.any():
            c = R[ok].sum(axis=0)
            nc = np.abs(c).max()
            if nc > 0:
                c = c / nc
                slack = float((An @ c).min())
                if slack > 1e-6:
                    return c, slack
    res = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.c_[-An, np.ones(k)], b_ub=np.zeros(k),
                  bounds=[(-1, 1)] * n + [(None, 1)], method="highs")
    if res.status != 0 or -res.fun < CONE_MIN_SLACK:
        return None
    return res.x[:n], float(-res.fun)


def realise_sequential(signs: np.ndarray, n: int, m: int, order: list[int] | None = None,
                       basis: list[list[int]] | None = None, rng: np.random.Generator | None = None):
    """Try to realise the uniform sign vector ``signs`` (lexicographic minors) column by column.

    ``order``: the insertion order of the tendons (default 0..m−1); ``basis``: the integer n × n
    matrix for the first n tendons of the order (default: the identity with its first column's sign
    set by the pattern). ``rng``: when given, each cone's centre is moved a random part of the way
    towards a random point of the cone (different attempts see different geometry).

    Returns an integer n × m matrix (list of rows) whose every minor has the pattern's sign, checked
    exactly while it was built, or None when some cone came out empty (proves nothing).
    """
    mi = minor_index(n, m)
    pos = {tuple(S): i for i, S in enumerate(mi.sets.tolist())}
    order = list(range(m)) if order is None else list(order)
    cols: dict[int, list[int]] = {}
    first = sorted(order[:n])
    if basis is None:
        basis = [[1 if i == j else 0 for j in range(n)] for i in range(n)]
    Bm = [list(map(int, r)) for r in basis]
    d = det_int(Bm)
    if d == 0:
        return None
    if (d > 0) != (signs[pos[tuple(first)]] > 0):
        for i in range(n):               # negate the first column
            Bm[i][0] = -Bm[i][0]
    for j, e in enumerate(first):
        cols[e] = [Bm[i][j] for i in range(n)]
    placed = list(first)
    for e in order[n:]:
        rows = []
        for S in combinations(sorted(placed), n - 1):
            T = tuple(sorted(S + (e,)))
            u = _cofactor([cols[s] for s in S], n)
            sg = int(signs[pos[T]]) * _sort_sign(S, e)
            rows.append([sg * v for v in u])
        A = np.array(rows, dtype=float)
        norms = np.linalg.norm(A, axis=1)
        An = A / norms[:, None]
        got = _cone_point(An, n)
        if got is None:
            return None
        c, slack = got
        if rng is not None:
            # a random point of the cone: a random direction, clipped back into the slack region
            r = rng.uniform(-1, 1, size=n)
            lam = rng.uniform(0.0, 0.6)
            cand = (1 - lam) * c + lam * r
            if (An @ cand > 0.25 * slack).all():
                c = cand
        q = _round_into_cone(c, rows)
        if q is None:
            return None
        cols[e] = q
        placed.append(e)
    return [[cols[j][i] for j in range(m)] for i in range(n)]
