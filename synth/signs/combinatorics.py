"""Index arithmetic for minors and hyperplanes (pure combinatorics).

Tendons are 0-based inside synth and 1-based for users, as in the paper:
the minor of columns ``(0, 1, 2)`` is printed ``D123``. All n-subsets are
kept in lexicographic order (``itertools.combinations``); a colex rank gives
vectorised lookups from any sorted index tuple to its position.

>>> mi = minor_index(2, 4)
>>> mi.labels
['12', '13', '14', '23', '24', '34']
>>> int(mi.position((1, 3))), mi.hyper.tolist()
(4, [[0], [1], [2], [3]])
>>> label((0, 9, 11), 12)
'1,10,12'
"""
from __future__ import annotations

from functools import cached_property, lru_cache
from itertools import chain, combinations
from math import comb

import numpy as np


def label(S, m: int) -> str:
    """User label of a minor or tendon set: ``"123"``; ``"1,10,12"`` when m ≥ 10."""
    sep = "," if m >= 10 else ""
    return sep.join(str(i + 1) for i in S)


def parse_label(text: str, m: int) -> tuple[int, ...]:
    """Inverse of :func:`label` (1-based digits, commas optional for m < 10).

    >>> parse_label("D135", 7), parse_label("1,10,12", 12)
    ((0, 2, 4), (0, 9, 11))
    """
    t = text.strip().upper().removeprefix("D")
    parts = t.replace(",", " ").split() if ("," in t or " " in t) else list(t)
    if not parts or not all(p.isascii() and p.isdigit() and len(p) <= 6 for p in parts):
        raise ValueError(f"minor label {text!r} is not a list of tendon numbers (e.g. 123 or D123; "
                         "1,10,12 from 10 tendons)")
    if "," not in t and " " not in t and m >= 10:
        raise ValueError(f"minor label {text!r} is ambiguous for {m} tendons: separate tendon numbers by commas")
    idx = tuple(int(p) - 1 for p in parts)
    if any(i < 0 or i >= m for i in idx):
        raise ValueError(f"minor label {text!r} names a tendon outside 1..{m}")
    if list(idx) != sorted(set(idx)):
        raise ValueError(f"minor label {text!r} must list distinct tendons in increasing order")
    return idx


def subsets(m: int, k: int) -> np.ndarray:
    """All k-subsets of ``range(m)`` as a (C(m,k), k) int array, lexicographic."""
    N = comb(m, k)
    if k == 0:
        return np.zeros((N, 0), dtype=np.int64)
    flat = np.fromiter(chain.from_iterable(combinations(range(m), k)), dtype=np.int64, count=N * k)
    return flat.reshape(N, k)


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
    hyper : (C(m,n-1), n-1) int array, the (n−1)-sets, lexicographic
        (for n = 1 a single empty set: the hyperplane {0} of R¹).
    ext_index : (C(m,n-1), m) int array — for hyperplane s and tendon e,
        the position in ``sets`` of ``sorted(S ∪ {e})`` (−1 when e ∈ S).
    ext_sign : same shape, ±1 — ``det[B_S, b_e] = ext_sign * D_{S∪e}``
        (0 when e ∈ S).
    labels : the user labels of ``sets`` ("123", or "1,10,12" when m ≥ 10),
        built on first use.
    """

    def __init__(self, n: int, m: int):
        if not (1 <= n <= m):
            raise ValueError(f"need 1 <= n <= m, got n = {n}, m = {m}")
        self.n, self.m = n, m
        self.sets = subsets(m, n)
        self.size = len(self.sets)
        self._lex_of_colex = np.empty(self.size, dtype=np.int64)
        self._lex_of_colex[colex_rank(self.sets, m)] = np.arange(self.size)
        self.hyper = subsets(m, n - 1)
        H, k = self.hyper.shape
        # Colex rank of sorted(S ∪ {e}) for every (n−1)-set S and tendon e, at once:
        # with p = #{s ∈ S : s < e}, the elements below e keep their place i
        # (C(s_i, i+1)), those above move one up (C(s_i, i+2)), and e sits at p.
        tab = _binom_table(m, n)
        low = np.zeros((H, k + 1), dtype=np.int64)     # Σ_{i<p} C(s_i, i+1)
        high = np.zeros((H, k + 1), dtype=np.int64)    # Σ_{i≥p} C(s_i, i+2)
        for i in range(k):
            low[:, i + 1] = low[:, i] + tab[self.hyper[:, i], i + 1]
        for i in range(k - 1, -1, -1):
            high[:, i] = high[:, i + 1] + tab[self.hyper[:, i], i + 2]
        lh = low + high
        # pos[s, e] = #{i : s_i < e}: a 1 at column s_i + 1 for each element, then a running sum
        rows = np.repeat(np.arange(H), k)
        cnt = np.zeros((H, m + 1), dtype=np.int8)
        cnt[rows, self.hyper.ravel() + 1] = 1
        pos = np.cumsum(cnt[:, :m], axis=1, dtype=np.int8).astype(np.intp)
        inS = np.zeros((H, m), dtype=bool)
        inS[rows, self.hyper.ravel()] = True
        r = np.take_along_axis(lh, pos, axis=1) + tab[np.arange(m)[None, :], pos + 1]
        r[inS] = 0
        self.ext_index = self._lex_of_colex[r]
        self.ext_index[inS] = -1
        # det[B_S, b_e] = D_{S∪e} after moving b_e from the last place to place p: (n−1−p) swaps
        self.ext_sign = np.where((k - pos) % 2 == 0, 1, -1).astype(np.int8)
        self.ext_sign[inS] = 0

    @cached_property
    def labels(self) -> list[str]:
        sep = "," if self.m >= 10 else ""
        return [sep.join(c) for c in combinations([str(i + 1) for i in range(self.m)], self.n)]

    @cached_property
    def ext_safe(self) -> np.ndarray:
        """``ext_index`` with −1 replaced by 0 (for gathers; ``ext_sign`` is 0 there)."""
        return np.where(self.ext_index >= 0, self.ext_index, 0)

    @cached_property
    def member(self) -> np.ndarray:
        """(C(m,n), m) bool: tendon e is a column of minor s."""
        out = np.zeros((self.size, self.m), dtype=bool)
        out[np.repeat(np.arange(self.size), self.n), self.sets.ravel()] = True
        return out

    @cached_property
    def hyper_member(self) -> np.ndarray:
        """(C(m,n−1), m) bool: tendon e is one of the n−1 columns spanning hyperplane s."""
        out = np.zeros((len(self.hyper), self.m), dtype=bool)
        if self.n > 1:
            out[np.repeat(np.arange(len(self.hyper)), self.n - 1), self.hyper.ravel()] = True
        return out

    def position(self, S) -> int:
        """Position in ``sets`` of the sorted index tuple ``S``."""
        S = np.asarray(sorted(S), dtype=np.int64).reshape(1, -1)
        return int(self._lex_of_colex[colex_rank(S, self.m)[0]])

    def positions(self, S: np.ndarray) -> np.ndarray:
        """Positions in ``sets`` of the rows of ``S`` (each an n-set, any order)."""
        return self._lex_of_colex[colex_rank(np.sort(np.asarray(S), axis=1), self.m)]


@lru_cache(maxsize=32)
def minor_index(n: int, m: int) -> MinorIndex:
    """Cached :class:`MinorIndex` for (n, m)."""
    return MinorIndex(n, m)
