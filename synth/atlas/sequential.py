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


def _sort_sign(S: tuple[int, ...], e: int) -> int:
    """(−1)^{#elements of S greater than e}: det[p_S, p_e] = this · D_{sorted(S ∪ e)}."""
    return -1 if sum(1 for s in S if s > e) % 2 else 1


def _cofactor(cols: list[list[int]], n: int) -> list[int]:
    """Integer normal u with u·x = det[cols, x] (cols: n−1 integer columns of length n)."""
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
        # maximise t: An p ≥ t, −1 ≤ p ≤ 1   (variables p, t; minimise −t)
        k = len(rows)
        res = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.c_[-An, np.ones(k)], b_ub=np.zeros(k),
                      bounds=[(-1, 1)] * n + [(None, 1)], method="highs")
        if res.status != 0 or -res.fun < CONE_MIN_SLACK:
            return None
        c = res.x[:n]
        if rng is not None:
            # a random point of the cone: a random direction, clipped back into the slack region
            r = rng.uniform(-1, 1, size=n)
            lam = rng.uniform(0.0, 0.6)
            cand = (1 - lam) * c + lam * r
            if (An @ cand > 0.25 * (-res.fun)).all():
                c = cand
        q = _round_into_cone(c, rows)
        if q is None:
            return None
        cols[e] = q
        placed.append(e)
    return [[cols[j][i] for j in range(m)] for i in range(n)]
