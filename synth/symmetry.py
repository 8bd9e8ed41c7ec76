"""Symmetries of minor-sign patterns: tendon renumbering and global sign.

Renumbering the tendons by a permutation π (tendon j becomes π(j)) maps the
structure matrix B to B' with b'_{π(j)} = b_j, so for a sorted n-set T

    χ'(T) = sign(π⁻¹(t_1), …, π⁻¹(t_n)) · χ(sorted π⁻¹(T)),

a left action of the symmetric group S_m on sign vectors. Negating one row of
B (one joint axis) negates every minor: the global sign −χ. Both keep the
fault-tolerance level and the chirotope axioms, so the exact criterion is
invariant under the group G = S_m × {±1} of order 2·m!.

Patterns are compared by a *key*: the bits "minor is negative" in
lexicographic minor order, most significant first. The canonical form of a
pattern is the image with the smallest key (so it starts with D_{1…n} > 0).
Everything is vectorised over the whole group; tables are cached for m ≤ 9
(9! = 362 880 permutations).
"""
from __future__ import annotations

from functools import lru_cache
from itertools import combinations, permutations
from math import factorial

import numpy as np

from .combinatorics import minor_index

#: Largest m for which the whole group is tabulated (tables of 9!·C(9,4) entries, ~140 MB at worst).
MAX_TABULATED_TENDONS = 9


def perm_rank(P: np.ndarray) -> np.ndarray:
    """Lexicographic rank of each row of ``P`` (permutations of 0..m−1), the order of itertools.permutations."""
    P = np.asarray(P)
    K, m = P.shape
    r = np.zeros(K, dtype=np.int64)
    for i in range(m):
        smaller_after = (P[:, i + 1:] < P[:, i:i + 1]).sum(axis=1)
        r += smaller_after * factorial(m - 1 - i)
    return r


def action_tables(n: int, m: int, perms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(src, sgn) with (π·x)[T] = sgn[k, T] · x[src[k, T]] for each permutation row π = perms[k]."""
    mi = minor_index(n, m)
    Q = np.argsort(perms, axis=1)                # inverse permutations
    K, N = len(perms), mi.size
    src = np.empty((K, N), dtype=np.int32)
    sgn = np.empty((K, N), dtype=np.int8)
    step = max(1, 2_000_000 // max(N * n, 1))
    for a in range(0, K, step):
        q = Q[a:a + step]
        img = q[:, mi.sets]                       # (k, N, n): π⁻¹(t_i)
        inv = np.zeros(img.shape[:2], dtype=np.int64)
        for i in range(n):
            for j in range(i + 1, n):
                inv += img[:, :, i] > img[:, :, j]
        sgn[a:a + step] = np.where(inv % 2 == 0, 1, -1)
        flat = np.sort(img.reshape(-1, n), axis=1)
        src[a:a + step] = mi.positions(flat).reshape(len(q), N)
    return src, sgn


class SymmetryGroup:
    """S_m × {±1} acting on sign vectors of the n×n minors of n × m matrices."""

    def __init__(self, n: int, m: int):
        self.n, self.m = n, m
        self.N = minor_index(n, m).size
        self.perms = np.array(list(permutations(range(m))), dtype=np.int8)
        self.order = 2 * len(self.perms)
        src, sgn = action_tables(n, m, self.perms.astype(np.int64))
        # one gather per image: index into [x, −x] (int64 indices take the fast path of np.take)
        self.table = src.astype(np.int64) + np.where(sgn < 0, self.N, 0)
        del src, sgn
        self.words = (self.N + 63) // 64
        self._mask = self._pack(np.full((1, self.N), -1, dtype=np.int8))[0]
        # transposition generators and the composition map k -> index of τ∘perms[k]
        self.transpositions = list(combinations(range(m), 2))
        comp = []
        P = self.perms.astype(np.int64)
        for a, b in self.transpositions:
            tau = np.arange(m)
            tau[a], tau[b] = b, a
            comp.append(perm_rank(tau[P]).astype(np.int32))
        self.compose = np.array(comp, dtype=np.int32).reshape(len(comp), len(P))

    # -- keys -------------------------------------------------------------
    def _pack(self, Y: np.ndarray) -> np.ndarray:
        bits = np.packbits((Y < 0).astype(np.uint8), axis=1)
        pad = self.words * 8 - bits.shape[1]
        if pad:
            bits = np.concatenate([bits, np.zeros((len(bits), pad), dtype=np.uint8)], axis=1)
        return bits.view(">u8").astype(np.uint64)

    def images(self, x: np.ndarray) -> np.ndarray:
        """(m!, N) int8: π·x for every permutation (identity first)."""
        x = np.asarray(x, dtype=np.int8)
        return np.take(np.concatenate([x, -x]), self.table)

    def keys(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keys of π·x and of −π·x for every π: two (m!, words) uint64 arrays."""
        k = self._pack(self.images(x))
        return k, k ^ self._mask

    # -- what the search needs -------------------------------------------
    def image_keys(self, x: np.ndarray) -> np.ndarray:
        """Keys of π·x for every π, straight from the bits of x (one gather, one packbits)."""
        x = np.asarray(x)
        bits = np.concatenate([x < 0, x > 0]).astype(np.uint8)   # bit of D<0 for x and for −x
        B = np.take(bits, self.table)
        packed = np.packbits(B, axis=1)
        pad = self.words * 8 - packed.shape[1]
        if pad:
            packed = np.concatenate([packed, np.zeros((len(packed), pad), dtype=np.uint8)], axis=1)
        return packed.view(">u8").astype(np.uint64)

    def _keys_rows(self, xx_bits: np.ndarray, rows: np.ndarray, cols=None) -> np.ndarray:
        """Packed keys of the images ``rows`` (all minors, or the first ``cols``)."""
        T = self.table[rows] if cols is None else self.table[rows, :cols]
        packed = np.packbits(np.take(xx_bits, T), axis=1)
        words = self.words if cols is None else 1
        pad = words * 8 - packed.shape[1]
        if pad:
            packed = np.concatenate([packed, np.zeros((len(packed), pad), dtype=np.uint8)], axis=1)
        return packed.view(">u8").astype(np.uint64)

    def analyse(self, x: np.ndarray):
        """(canonical sign vector, stabiliser order, images that satisfy the lex-leader constraints).

        The lex-leader constraints used by the search are: x[0] = +1, and
        key(x) ≤ key(τ·x), key(x) ≤ key(−τ·x) for every transposition τ.
        Images are returned without repeats.

        Two passes: keys of the first ≤ 24 minors for the whole group decide
        almost every comparison (a strictly larger prefix fails, whatever
        follows); full keys are computed only for the few survivors and
        their transposition neighbours.
        """
        x = np.asarray(x, dtype=np.int8)
        xx = np.concatenate([x, -x])
        bits = (xx < 0).astype(np.uint8)
        K = len(self.table)
        L = min(self.N, 24)                                   # ≤ 24 bits: three bytes
        top = np.uint64(1) << np.uint64(63)
        lmask = self._prefix_mask(L)
        pp = self._prefix_keys(bits, L)                        # prefix keys of +g·x
        pos_first = (pp & top) == 0
        cp = np.where(pos_first, pp, pp ^ lmask)              # prefix of the normalised image s·g·x
        # pass 1: the normalised image of τg is the smaller of ±(τg)·x, so y ≤ τy and y ≤ −τy
        # read cp[g] ≤ cp[τg] on prefixes; a strictly larger prefix fails for good
        alive_idx = np.arange(K)
        for c in self.compose:             # shrinking candidate set: most images fail early
            alive_idx = alive_idx[cp[alive_idx] <= cp[c[alive_idx]]]
        # canonical: among the smallest prefixes (always alive: the minimum is lex-leader)
        mn = cp.min()
        cand = np.flatnonzero(cp == mn)
        ck = self._keys_rows(bits, cand)
        ck = np.where(pos_first[cand][:, None], ck, ck ^ self._mask)
        best = cand[0]
        bk = ck[0]
        for i in range(1, len(cand)):
            if tuple(ck[i]) < tuple(bk):
                best, bk = cand[i], ck[i]
        canon_sign = 1 if pos_first[best] else -1
        # stabiliser: images equal to x (as + or −)
        x_full = self._keys_rows(bits, np.array([0]))[0]
        eq = np.flatnonzero((pp == pp[0]) | ((pp ^ lmask) == pp[0]))
        ek = self._keys_rows(bits, eq)
        stab = int((ek == x_full).all(axis=1).sum() + ((ek ^ self._mask) == x_full).all(axis=1).sum())
        # pass 2: exact lex-leader check for the survivors
        idx = alive_idx
        if len(idx):
            need = np.unique(np.concatenate([idx] + [c[idx] for c in self.compose]))
            full = self._keys_rows(bits, need)
            full = np.where(pos_first[need][:, None], full, full ^ self._mask)
            loc = lambda rows: np.searchsorted(need, rows)  # noqa: E731  (need is sorted)
            own = full[loc(idx)]
            keep = np.ones(len(idx), dtype=bool)
            for c in self.compose:
                keep &= lex_le(own, full[loc(c[idx])])
            idx, own = idx[keep], own[keep]
            _, first = np.unique(own, axis=0, return_index=True)
            idx = idx[np.sort(first)]
        Y = np.take(xx, self.table[idx]) if len(idx) else np.zeros((0, self.N), dtype=np.int8)
        members = np.where(pos_first[idx][:, None], Y, -Y).astype(np.int8)
        canon = (canon_sign * np.take(xx, self.table[best])).astype(np.int8)
        return canon, stab, members

    def _prefix_keys(self, bits: np.ndarray, L: int) -> np.ndarray:
        """uint64 keys (top L bits) of the first L minors of every image."""
        if getattr(self, "_pre", None) is None or self._pre.shape[1] != L:
            self._pre = np.ascontiguousarray(self.table[:, :L])
        P = np.packbits(np.take(bits, self._pre), axis=1)       # (K, ceil(L/8)) bytes, MSB first
        out = np.zeros(len(P), dtype=np.uint64)
        for i in range(P.shape[1]):
            out |= P[:, i].astype(np.uint64) << np.uint64(56 - 8 * i)
        return out

    def _prefix_mask(self, L: int) -> np.uint64:
        return np.uint64(((1 << L) - 1) << (64 - L))

    def orbit(self, x: np.ndarray, limit: int | None = None) -> np.ndarray:
        """Distinct images of x under the whole group (at most ``limit``)."""
        Y = self.images(x)
        Y = np.concatenate([Y, -Y])
        kp, kn = self.keys(x)
        _, first = np.unique(np.concatenate([kp, kn]), axis=0, return_index=True)
        first = np.sort(first)
        if limit is not None:
            first = first[:limit]
        return Y[first]

    def canonical(self, x: np.ndarray) -> np.ndarray:
        kp, kn = self.keys(x)
        allk = np.concatenate([kp, kn])
        i = int(np.lexsort(allk.T[::-1])[0])
        Y = self.images(x)
        return Y[i] if i < len(Y) else -Y[i - len(Y)]


def lex_le(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Row-wise A ≤ B in lexicographic order of uint64 words (most significant first)."""
    res = np.ones(len(A), dtype=bool)
    undecided = np.ones(len(A), dtype=bool)
    for w in range(A.shape[1]):
        a, b = A[:, w], B[:, w]
        res = np.where(undecided & (a != b), a < b, res)
        undecided &= a == b
    return res


@lru_cache(maxsize=4)
def symmetry_group(n: int, m: int) -> SymmetryGroup:
    """Cached :class:`SymmetryGroup` (m ≤ MAX_TABULATED_TENDONS)."""
    if m > MAX_TABULATED_TENDONS:
        raise ValueError(f"the symmetry group is tabulated for at most {MAX_TABULATED_TENDONS} tendons")
    return SymmetryGroup(n, m)


def act(n: int, m: int, perm, x: np.ndarray, sign: int = 1) -> np.ndarray:
    """sign · (π·x) for one permutation π (tendon j → perm[j]); reference implementation."""
    mi = minor_index(n, m)
    inv = [0] * m
    for j, p in enumerate(perm):
        inv[p] = j
    out = np.empty(mi.size, dtype=np.int8)
    for t, T in enumerate(mi.sets.tolist()):
        pre = [inv[i] for i in T]
        s = 1
        for i in range(n):
            for j in range(i + 1, n):
                if pre[i] > pre[j]:
                    s = -s
        out[t] = sign * s * x[mi.position(pre)]
    return out


def subgroup_preserving(n: int, m: int, variables: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """Permutations π with π(V) = V for the set V of minors (as sets of tendons)."""
    V = {tuple(v) for v in variables}
    out = []
    for p in permutations(range(m)):
        if all(tuple(sorted(p[i] for i in v)) in V for v in V):
            out.append(p)
    return out
