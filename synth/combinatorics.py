"""Index arithmetic for minors and hyperplanes (pure combinatorics).

Tendons are 0-based inside synth and 1-based for users, as in the paper:
the minor of columns ``(0, 1, 2)`` is printed ``D123``. All n-subsets are
kept in lexicographic order (``itertools.combinations``); a colex rank gives
vectorised lookups from any sorted index tuple to its position.
"""
from __future__ import annotations

from functools import lru_cache
from itertools import combinations
from math import comb

import numpy as np


def label(S, m: int) -> str:
    """User label of a minor or tendon set: ``"123"``; ``"1,10,12"`` when m ≥ 10."""
    sep = "," if m >= 10 else ""
    return sep.join(str(i + 1) for i in S)


def parse_label(text: str, m: int) -> tuple[int, ...]:
    """Inverse of :func:`label` (1-based digits, commas optional for m < 10)."""
    t = text.strip().upper().removeprefix("D")
    if "," in t or " " in t:
        parts = [p for p in t.replace(",", " ").split()]
        idx = tuple(int(p) - 1 for p in parts)
    else:
        if m >= 10:
            raise ValueError(f"minor label {text!r} is ambiguous for {m} tendons: separate tendon numbers by commas")
        idx = tuple(int(c) - 1 for c in t)
    if any(i < 0 or i >= m for i in idx):
        raise ValueError(f"minor label {text!r} names a tendon outside 1..{m}")
    if list(idx) != sorted(set(idx)):
        raise ValueError(f"minor label {text!r} must list distinct tendons in increasing order")
    return idx


@lru_cache(maxsize=64)
def _binom_table(m: int, n: int) -> np.ndarray:
    t = np.zeros((m + 1, n + 2), dtype=np.int64)
    for a in range(m + 1):
        for b in range(n + 2):
            t[a, b] = comb(a, b)
    return t


def colex_rank(S: np.ndarray, m: int) -> np.ndarray:
    """Colex rank of sorted rows ``S`` (shape (N, k)): Σ C(s_i, i+1)."""
    S = np.asarray(S, dtype=np.int64)
    k = S.shape[1]
    tab = _binom_table(m, k)
    r = np.zeros(S.shape[0], dtype=np.int64)
    for i in range(k):
        r += tab[S[:, i], i + 1]
    return r


class MinorIndex:
    """All n-subsets of m tendons, and the hyperplane incidence structure.

    Attributes
    ----------
    sets : (C(m,n), n) int array, lexicographic.
    hyper : (C(m,n-1), n-1) int array, the (n−1)-sets, lexicographic.
    ext_index : (C(m,n-1), m) int array — for hyperplane s and tendon e,
        the position in ``sets`` of ``sorted(S ∪ {e})`` (−1 when e ∈ S).
    ext_sign : same shape, ±1 — ``det[B_S, b_e] = ext_sign * D_{S∪e}``
        (0 when e ∈ S).
    """

    def __init__(self, n: int, m: int):
        if not (1 <= n <= m):
            raise ValueError("need 1 <= n <= m")
        self.n, self.m = n, m
        self.sets = np.array(list(combinations(range(m), n)), dtype=np.int64).reshape(-1, n)
        self.size = len(self.sets)
        self._lex_of_colex = np.empty(self.size, dtype=np.int64)
        self._lex_of_colex[colex_rank(self.sets, m)] = np.arange(self.size)
        self.hyper = np.array(list(combinations(range(m), n - 1)), dtype=np.int64).reshape(-1, n - 1)
        H = len(self.hyper)
        self.ext_index = np.full((H, m), -1, dtype=np.int64)
        self.ext_sign = np.zeros((H, m), dtype=np.int8)
        tab = _binom_table(m, n)
        for e in range(m):
            inS = (self.hyper == e).any(axis=1)
            pos = (self.hyper < e).sum(axis=1)  # where e is inserted
            r = np.zeros(H, dtype=np.int64)
            for i in range(n - 1):
                col = self.hyper[:, i]
                r += np.where(i < pos, tab[col, i + 1], tab[col, i + 2])
            r += tab[e, pos + 1]
            ok = ~inS
            self.ext_index[ok, e] = self._lex_of_colex[r[ok]]
            # moving e from the last place to position pos: (n-1-pos) swaps
            self.ext_sign[ok, e] = np.where((n - 1 - pos[ok]) % 2 == 0, 1, -1)
        self.labels = [label(S, m) for S in self.sets.tolist()]

    def position(self, S) -> int:
        """Position in ``sets`` of the sorted index tuple ``S``."""
        S = np.asarray(sorted(S), dtype=np.int64).reshape(1, -1)
        return int(self._lex_of_colex[colex_rank(S, self.m)[0]])

    def positions(self, S: np.ndarray) -> np.ndarray:
        return self._lex_of_colex[colex_rank(np.sort(np.asarray(S), axis=1), self.m)]


@lru_cache(maxsize=32)
def minor_index(n: int, m: int) -> MinorIndex:
    """Cached :class:`MinorIndex` for (n, m)."""
    return MinorIndex(n, m)
