"""Symmetries of minor-sign patterns: tendon renumbering and global sign.

Renumbering the tendons by a permutation π (tendon j becomes π(j)) maps the
structure matrix B to B' with b'_{π(j)} = b_j, so for a sorted n-set T

    χ'(T) = sign(π⁻¹(t_1), …, π⁻¹(t_n)) · χ(sorted π⁻¹(T)),

a left action of the symmetric group S_m on sign vectors. Negating one row of
B (one joint axis) negates every minor: the global sign −χ. Both keep the
fault-tolerance level and the chirotope axioms, so the exact criterion is
invariant under the group G = S_m × {±1} of order 2·m!.

Patterns are compared by a *key*: the bits "minor is negative" in **colex**
minor order (D_{123}, D_{124}, D_{134}, D_{234}, D_{125}, … — ordered by the
largest tendon first), most significant first. The canonical form of a
pattern is the image with the smallest key (so it starts with D_{1…n} > 0).

Colex order is what makes a pruned search possible: the first C(k, n) key
bits of an image π·x are the minors inside tendons {1..k}, and they depend
only on π⁻¹ restricted to {1..k}. :meth:`SymmetryGroup.analyse` extends
partial renumberings one tendon at a time and drops a partial map as soon as
its known prefix already decides against it, so it visits a few thousand
partial maps instead of scanning all m! images (9! = 362 880). Sign vectors
themselves (and everything the search stores) stay in lexicographic minor
order; only keys read them in colex order.
"""
from __future__ import annotations

import time
from functools import cached_property, lru_cache
from itertools import combinations, islice, permutations
from math import comb, factorial

import numpy as np

from synth.signs.combinatorics import colex_rank, minor_index

#: Largest m for which the search classifies up to the whole group S_m × {±1} (the orbit method).
MAX_TABULATED_TENDONS = 9

#: Up to this many tendons :meth:`SymmetryGroup.analyse` scans the whole group through small tables
#: (7! = 5040 images of at most 35 minors, about 1 ms a pattern, no numba); above it the pruned search.
WHOLE_GROUP_SCAN_MAX = 7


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
    """S_m × {±1} acting on sign vectors of the n×n minors of n × m matrices.

    Nothing of size m! is stored: :meth:`analyse` and :meth:`canonical`
    search over partial renumberings level by level (see the module
    docstring), :meth:`images` and :meth:`orbit` compute images in chunks.
    """

    def __init__(self, n: int, m: int):
        self.n, self.m = n, m
        mi = minor_index(n, m)
        self.N = N = mi.size
        self.order = 2 * factorial(m)
        #: key position → lexicographic position of the minor (keys read minors in colex order)
        self.key_order = np.argsort(colex_rank(mi.sets, m), kind="stable")
        ksets = mi.sets[self.key_order]
        self._cum = [comb(k, n) for k in range(m + 1)]    # minors inside {0..k-1}: the first C(k, n) key bits
        # (n−1)-sets: colex rank → row of mi.hyper (ext tables are indexed by that row)
        self._hyper_of_colex = np.empty(len(mi.hyper), dtype=np.int64)
        self._hyper_of_colex[colex_rank(mi.hyper, m)] = np.arange(len(mi.hyper))
        self._ext_index = np.where(mi.ext_index >= 0, mi.ext_index, N)    # N: a padding zero
        self._ext_flip = mi.ext_sign < 0
        self._binom = np.array([[comb(a, b) for b in range(n + 1)] for a in range(m + 1)], dtype=np.int64)
        # new minors at level k (q(k) assigned): S ∪ {k} for the (n−1)-sets S ⊆ {0..k−1}, key order
        self._new_S = [ksets[self._cum[k]:self._cum[k + 1], :n - 1] for k in range(m)]
        # the group elements of the lex-leader constraints (lex_leader_elements), as signed
        # permutations of key positions: (g·y)[p] = (−1)^flip · y[pos]; g keeps "inside {0..k−1}"
        # once k exceeds every tendon it moves
        self.breakers = lex_leader_elements(m)
        if len(self.breakers):
            src, sgn = action_tables(n, m, self.breakers)
            inv_key = np.empty(N, dtype=np.int64)
            inv_key[self.key_order] = np.arange(N)
            self._tpos = inv_key[src[:, self.key_order]]
            self._tflip = (sgn[:, self.key_order] < 0).astype(np.uint8)
        else:
            self._tpos = np.zeros((0, N), dtype=np.int64)
            self._tflip = np.zeros((0, N), dtype=np.uint8)
        # level at which g enters the comparisons: every tendon it moves placed and some key bit known
        moved = self.breakers != np.arange(m)[None, :]
        top = np.where(moved.any(axis=1), m - 1 - np.argmax(moved[:, ::-1], axis=1), 0)
        self._tau_b = np.maximum(top, n - 1).astype(np.int64)
        # flat copies for the compiled search; elements by the level at which they enter
        self._act = np.argsort(self._tau_b, kind="stable").astype(np.int64)
        self._act_start = np.searchsorted(self._tau_b[self._act], np.arange(m + 1)).astype(np.int64)
        self._cum_arr = np.array(self._cum, dtype=np.int64)
        self._newS_flat = np.zeros((N, max(n - 1, 1)), dtype=np.int64)
        self._newS_flat[:, :n - 1] = ksets[:, :n - 1]
        self._tpos = np.ascontiguousarray(self._tpos)
        self._tflip = np.ascontiguousarray(self._tflip)

    # -- the whole group, on demand -----------------------------------------
    @cached_property
    def perms(self) -> np.ndarray:
        """(m!, m) int8: every renumbering (tendon j → perms[k, j]), itertools order."""
        return np.array(list(permutations(range(self.m))), dtype=np.int8).reshape(-1, self.m)

    def _image_chunks(self, x: np.ndarray, perms=None, chunk: int = 20160):
        x = np.asarray(x, dtype=np.int8)
        it = permutations(range(self.m)) if perms is None else iter(map(tuple, perms))
        while True:
            block = list(islice(it, chunk))
            if not block:
                return
            src, sgn = action_tables(self.n, self.m, np.array(block, dtype=np.int64))
            yield (sgn * x[src]).astype(np.int8)

    def images(self, x: np.ndarray) -> np.ndarray:
        """(m!, N) int8: π·x for every permutation ``perms[k]`` (identity first)."""
        return np.concatenate(list(self._image_chunks(x)))

    def orbit(self, x: np.ndarray, limit: int | None = None) -> np.ndarray:
        """Distinct images of x under the whole group (at most ``limit``), x first."""
        x = np.asarray(x, dtype=np.int8)
        seen: set = set()
        out = []
        for Y in self._image_chunks(x):
            for Z in (Y, -Y):
                u, first = np.unique(Z, axis=0, return_index=True)
                for row in u[np.argsort(first)]:
                    b = row.tobytes()
                    if b not in seen:
                        seen.add(b)
                        out.append(row)
                        if limit is not None and len(out) >= limit:
                            return np.array(out, dtype=np.int8)
        return np.array(out, dtype=np.int8).reshape(-1, self.N)

    def key(self, x: np.ndarray) -> tuple:
        """Key of x: its "negative" bits in colex minor order (compare tuples lexicographically)."""
        return tuple((np.asarray(x)[self.key_order] < 0).astype(int).tolist())

    def canonical(self, x: np.ndarray) -> np.ndarray:
        """The image of x with the smallest key (D_{1…n} > 0)."""
        return self.analyse(x, members=False)[0]

    # -- what the search needs -------------------------------------------
    def analyse(self, x: np.ndarray, members: bool = True, compiled: bool | None = None,
                deadline: float | None = None):
        """(canonical sign vector, stabiliser order, images that satisfy the lex-leader constraints).

        The lex-leader constraints used by the search are: x[0] = +1, and
        key(x) ≤ key(g·x), key(x) ≤ key(−g·x) for every g of :func:`lex_leader_elements`
        (keys in colex minor order). Images are returned without repeats,
        in lexicographic minor order like x.

        Compiled depth-first search (numba) when available, else the same
        search level by level in numpy (:meth:`analyse_numpy`); both are
        tested against the whole-group scan of :func:`act`. ``compiled``:
        None for the compiled search when numba is there (loading it costs
        about a second, compiling it the first time a few seconds: see
        :func:`kernel_ready`), False for numpy. ``deadline`` (``time.monotonic()``
        seconds): the numpy search gives up between levels once it has passed
        and returns None.
        """
        if self.m <= WHOLE_GROUP_SCAN_MAX:
            return self.analyse_table(x, members)
        kern = None if compiled is False else _kernel()
        if kern is None:
            return self.analyse_numpy(x, members, deadline)
        return self.analyse_compiled(x, kern)

    @cached_property
    def _scan_tables(self):
        """(index, compose, weights) for :meth:`analyse_table`: ``index[k, p]`` is where key bit p
        of perms[k]·x is read in the "negative" bits of [x, −x]; ``compose[e, k]`` is the row of
        g_e∘perms[k] for the lex-leader elements g_e (so g_e·(perms[k]·x) = perms[compose[e, k]]·x)."""
        if self.N > 63:
            raise ValueError("whole-group scan keys need at most 63 minors")
        P = self.perms.astype(np.int64)
        src, sgn = action_tables(self.n, self.m, P)
        index = (src + np.where(sgn < 0, self.N, 0))[:, self.key_order]
        radix = self.m ** np.arange(self.m - 1, -1, -1, dtype=np.int64)    # a permutation's base-m code
        rank_of = np.zeros(self.m ** self.m, dtype=np.int64)
        rank_of[P @ radix] = np.arange(len(P))
        code = np.zeros((len(self.breakers), len(P)), dtype=np.int64)
        for i in range(self.m):                 # code of g∘perms[k]: (g∘π)(i) = g[π[i]]
            code += self.breakers[:, P[:, i]] * radix[i]
        compose = rank_of[code]
        weights = np.uint64(1) << np.arange(self.N - 1, -1, -1, dtype=np.uint64)   # key bit 0 most significant
        return np.ascontiguousarray(index), compose, weights

    def analyse_table(self, x: np.ndarray, members: bool = True):
        """:meth:`analyse` by scanning all m! images (small m): keys as integers, one gather each.

        The key of the normalised image (the one of ±π·x with D_{1…n} > 0, i.e. top bit 0) is
        compared with the normalised key of g·(π·x) for every lex-leader element g; the smaller of
        ±g·y is its normalised form, so y ≤ g·y and y ≤ −g·y together read y ≤ norm(g·y).
        """
        index, compose, _ = self._scan_tables
        x = np.asarray(x, dtype=np.int8)
        # keys as integers: the images' "negative" bits packed 8 to a byte, read big-endian
        # (a third of the time of summing bit × weight)
        packed = np.packbits(np.concatenate([x < 0, x > 0])[index], axis=1)
        buf = np.zeros((len(packed), 8), dtype=np.uint8)
        buf[:, 8 - packed.shape[1]:] = packed
        keys = buf.view(">u8")[:, 0].astype(np.uint64) >> np.uint64(8 * packed.shape[1] - self.N)
        full = np.uint64((1 << self.N) - 1)
        top = np.uint64(1) << np.uint64(self.N - 1)
        flipped = (keys & top) != 0
        nk = np.where(flipped, keys ^ full, keys)
        best = nk.min()
        stab = int((nk == best).sum())
        k0 = int(np.argmax(nk == best))
        canon = self._image_of(x, k0, bool(flipped[k0]))
        if not members:
            return canon, stab, canon[None, :]
        alive = np.arange(len(nk))
        for i, c in enumerate(compose):        # a shrinking candidate set: most images fail early
            alive = alive[nk[alive] <= nk[c[alive]]]
            if len(alive) <= 64:               # the other elements at once (a step costs more than the check)
                alive = alive[(nk[alive][None, :] <= nk[compose[i + 1:, alive]]).all(axis=0)]
                break
        _, first = np.unique(nk[alive], return_index=True)
        rows = alive[np.sort(first)]
        Y = np.array([self._image_of(x, int(k), bool(flipped[k])) for k in rows], dtype=np.int8)
        return canon, stab, Y.reshape(-1, self.N)

    def _image_of(self, x: np.ndarray, k: int, negate: bool) -> np.ndarray:
        """±perms[k]·x in lexicographic minor order."""
        index = self._scan_tables[0]
        xx = np.concatenate([x, -x]).astype(np.int8)
        y = np.empty(self.N, dtype=np.int8)
        y[self.key_order] = xx[index[k]]
        return -y if negate else y

    def analyse_compiled(self, x: np.ndarray, kern=None):
        """:meth:`analyse` by the compiled depth-first search (needs numba)."""
        kern = kern or _kernel()
        if kern is None:
            raise RuntimeError("numba is not installed")
        tab = self._x_table(x)
        cap = 4096
        while True:
            out = np.empty((cap, self.N), dtype=np.uint8)
            cnt = kern(tab, self._newS_flat, self._binom, self._cum_arr, self._tpos, self._tflip,
                       self._act, self._act_start, self.m, self.n, self.N, out, _NO_PREFIX, 0)
            if cnt >= 0:
                break
            cap *= 8
        return self._result(out[:cnt], True)

    def analyse_prefix(self, x: np.ndarray, prefix: np.ndarray):
        """:meth:`analyse` restricted to the images whose key starts with ``prefix`` (0/1 key bits).

        Returns None when some image of x has a key prefix *below* ``prefix`` (so its canonical
        form does), else (canonical, stabiliser order, the lex-leader images with that prefix).
        x itself must have the prefix; then the canonical form has it too, is one of those images
        and all maps reaching it survive, so canonical form and stabiliser are those of
        :meth:`analyse`, and the images are the members :meth:`analyse` would list with that
        prefix. For the split classification (:mod:`synth.distributed.split`): a task only ever
        meets patterns with its prefix, and the pruned search visits far fewer partial maps.
        """
        pre = np.ascontiguousarray(prefix, dtype=np.uint8)
        if self.m <= WHOLE_GROUP_SCAN_MAX or _kernel() is None:
            canon, stab, members = self.analyse(x, compiled=False)
            k = len(pre)
            if k and (canon[self.key_order[:k]] < 0).astype(np.uint8).tobytes() < pre.tobytes():
                return None
            keep = ((members[:, self.key_order[:k]] < 0).astype(np.uint8) == pre[None, :]).all(axis=1)
            return canon, stab, members[keep]
        return self._prefix_members(x, pre, 1)

    def prefix_members(self, x: np.ndarray, prefix: np.ndarray) -> np.ndarray:
        """The lex-leader images of x whose key starts with ``prefix`` (even when x's class has a smaller prefix)."""
        pre = np.ascontiguousarray(prefix, dtype=np.uint8)
        if self.m <= WHOLE_GROUP_SCAN_MAX or _kernel() is None:
            members = self.analyse(x, compiled=False)[2]
            k = len(pre)
            return members[((members[:, self.key_order[:k]] < 0).astype(np.uint8) == pre[None, :]).all(axis=1)]
        return self._prefix_members(x, pre, 0)[2]

    @cached_property
    def _lit_table(self) -> np.ndarray:
        """L[S, c] = ±(variable of the minor sorted S ∪ {c}) with the sign of :meth:`_x_table` (0 when c ∈ S)."""
        lit = np.concatenate([np.arange(1, self.N + 1), np.zeros(1, dtype=np.int64)])[self._ext_index]
        return np.ascontiguousarray(np.where(self._ext_flip, -lit, lit)[self._hyper_of_colex].astype(np.int64))

    def below_prefix_cuts(self, x: np.ndarray, prefix: np.ndarray) -> list[tuple[int, ...]] | None:
        """Clauses "this image of the pattern agrees with ``prefix`` before i ⇒ its key bit i is 1", one for
        each partial renumbering whose image of x first goes below ``prefix`` at key position i
        (sorted literal tuples over the sign variables, without repeats). None without numba."""
        kern = _cut_kernel()
        if kern is None:
            return None
        pre = np.ascontiguousarray(prefix, dtype=np.uint8)
        tab = self._x_table(x)
        cap = 4096
        while True:
            out = np.empty(cap * 8, dtype=np.int64)
            ends = np.empty(cap, dtype=np.int64)
            cnt = kern(tab, self._lit_table, self._newS_flat, self._binom, self._cum_arr, self.m, self.n, pre,
                       out, ends)
            if cnt >= 0:
                break
            cap *= 8
        cuts = set()
        start = 0
        for e in ends[:cnt].tolist():
            cuts.add(tuple(sorted(out[start:e].tolist())))
            start = e
        return sorted(cuts)

    def _prefix_members(self, x: np.ndarray, pre: np.ndarray, mode: int):
        kern = _kernel()
        tab = self._x_table(x)
        cap = 256
        while True:
            out = np.empty((cap, self.N), dtype=np.uint8)
            cnt = kern(tab, self._newS_flat, self._binom, self._cum_arr, self._tpos, self._tflip,
                       self._act, self._act_start, self.m, self.n, self.N, out, pre, mode)
            if cnt == -2:
                return None
            if cnt >= 0:
                break
            cap *= 8
        if cnt == 0:
            if mode == 1:            # the canonical form would start with the prefix and be one
                raise ValueError("analyse_prefix: x does not start with the prefix")
            return None, 0, np.zeros((0, self.N), dtype=np.int8)
        return self._result(out[:cnt], True)

    def _x_table(self, x: np.ndarray) -> np.ndarray:
        """X[S, c] = χ(sorted S, c) for each (n−1)-set S (by colex rank) and tendon c (0 when c ∈ S)."""
        x = np.asarray(x, dtype=np.int8)
        xpad = np.concatenate([x, np.zeros(1, dtype=np.int8)])
        tab = xpad[self._ext_index]
        return np.ascontiguousarray(np.where(self._ext_flip, -tab, tab)[self._hyper_of_colex].astype(np.int8))

    def _result(self, bits: np.ndarray, members: bool):
        """(canonical, stabiliser order, members) from the key bits of the surviving full maps."""
        if len(bits) <= 64:                    # few rows (the usual case): a dict is faster than np.unique
            count: dict = {}
            for r in range(len(bits)):
                b = bits[r].tobytes()
                if b in count:
                    count[b][1] += 1
                else:
                    count[b] = [r, 1]
            low = min(count)
            rows = [v[0] for v in count.values()] if members else []
            U = bits[[count[low][0]] + rows]
            Y = np.empty((len(U), self.N), dtype=np.int8)
            Y[:, self.key_order] = 1 - 2 * U.astype(np.int8)
            return Y[0].copy(), int(count[low][1]), (Y[1:] if members else Y[:1])
        u, first, cnt = np.unique(bits, axis=0, return_index=True, return_counts=True)
        Y = np.empty((len(u), self.N), dtype=np.int8)
        Y[:, self.key_order] = 1 - 2 * u.astype(np.int8)
        return Y[0].copy(), int(cnt[0]), (Y[np.argsort(first)] if members else Y[:1])

    def analyse_numpy(self, x: np.ndarray, members: bool = True, deadline: float | None = None):
        """:meth:`analyse` level by level in numpy.

        The lex-leader constraints used by the search are: x[0] = +1, and
        key(x) ≤ key(g·x), key(x) ≤ key(−g·x) for every g of :func:`lex_leader_elements`
        (keys in colex minor order). Images are returned without repeats.
        With ``members=False`` only the canonical form and the stabiliser
        order are computed (pruning by the smallest key instead).

        Level-wise search over partial renumberings. An image y = π·x is
        y[T] = χ(q(t_1), …, q(t_n)) for q = π⁻¹, so the minors inside
        {0..k−1} — the first C(k, n) key bits, in colex order — depend only
        on q(0), …, q(k−1). Level k extends every surviving partial map by
        each unused q(k) and drops it when a constraint already fails on
        the known prefix: for members, an element g that moves only tendons
        ≤ k maps that prefix to itself, and key(y) > key(±g·y) there is final;
        for the canonical form, a prefix larger than the smallest one.
        The full maps left are exactly the renumberings whose (sign-
        normalised) image is a member; the canonical form is the smallest
        of them and the stabiliser order is how many maps reach it.
        """
        n, m, N = self.n, self.m, self.N
        tab = self._x_table(x)
        ntau = len(self.breakers)
        Q = np.zeros((1, 0), dtype=np.int64)          # partial maps q(0..k−1)
        used = np.zeros((1, m), dtype=bool)
        bits = np.zeros((1, 0), dtype=np.uint8)       # key bits of the normalised image, colex
        s = np.ones(1, dtype=np.int8)                 # normalising sign
        eq = np.ones((1, ntau), dtype=bool)           # y = ±τy so far on the prefix (members)
        nf = np.zeros((1, ntau), dtype=np.uint8)      # bit flip that normalises τy
        for k in range(m):
            # (rank, parity) of the ordered (n−1)-tuples q(S) for the new minors S ∪ {k}
            S = self._new_S[k]
            A = Q[:, S] if len(S) else np.zeros((len(Q), 0, n - 1), dtype=np.int64)
            gt = A[:, :, :, None] > A[:, :, None, :]              # a_i > a_j
            below = gt.sum(axis=3)                                 # #elements smaller than a_i
            par = np.triu(gt, 1).sum(axis=(2, 3)) % 2 if n > 2 else np.zeros(A.shape[:2], dtype=np.int64)
            rank = self._binom[A, below + 1].sum(axis=2) if n > 1 else np.zeros(A.shape[:2], dtype=np.int64)
            rows, cc = np.nonzero(~used)
            vals = tab[rank[rows], cc[:, None]]                    # (children, new minors)
            vals = np.where(par[rows] == 1, -vals, vals)
            if k == n - 1:                                         # D_{0..n−1} fixes the global sign
                s = vals[:, 0].copy()
            else:
                s = s[rows]
            Q = np.concatenate([Q[rows], cc[:, None]], axis=1)
            used = used[rows]
            used[np.arange(len(rows)), cc] = True
            bits = np.concatenate([bits[rows], (vals * s[:, None] < 0).astype(np.uint8)], axis=1)
            eq, nf = eq[rows], nf[rows]
            L = self._cum[k + 1]
            if L == 0:
                continue
            if not members:
                keep = self._min_prefix(bits, self._cum[k])
            else:
                keep = self._lex_leader_prefix(bits, eq, nf, k, L)
            Q, used, bits, s, eq, nf = Q[keep], used[keep], bits[keep], s[keep], eq[keep], nf[keep]
            if deadline is not None and time.monotonic() > deadline:
                return None
        return self._result(bits, members)

    @staticmethod
    def _min_prefix(bits: np.ndarray, start: int) -> np.ndarray:
        """Rows whose key prefix is the smallest (all rows agree before ``start``)."""
        keep = np.ones(len(bits), dtype=bool)
        for p in range(start, bits.shape[1]):
            col = bits[:, p]
            if (col[keep] == 0).any():
                keep &= col == 0
        return keep

    def _lex_leader_prefix(self, bits, eq, nf, k, L):
        """Rows whose prefix is not strictly larger than that of ±τ·y for any active τ; updates ``eq``/``nf``.

        Pairs (row, τ) still equal so far are compared in growing chunks of
        positions (most are decided within the first few bits), with flat
        gathers: ``bits`` row r, position p is ``flat[r·L + p]``.
        """
        num = len(bits)
        new = np.flatnonzero(self._tau_b == k)
        if len(new):
            nf[:, new] = bits[:, self._tpos[new, 0]] ^ self._tflip[new, 0]
        active = self._tau_b <= k
        pr, pt = np.nonzero(eq & active[None, :])
        pos = np.where(self._tau_b[pt] == k, 0, self._cum[k])
        bad = np.zeros(num, dtype=bool)
        flat = bits.ravel()
        tpos, tflip, N = self._tpos.ravel(), self._tflip.ravel(), self.N
        chunk = 8
        while len(pr):
            P = pos[:, None] + np.arange(chunk)[None, :]
            valid = (P < L).view(np.uint8)
            np.minimum(P, L - 1, out=P)
            rb = (pr * L)[:, None]
            tb = (pt * N)[:, None] + P
            own = flat[rb + P] & valid
            oth = (flat[rb + tpos[tb]] ^ tflip[tb] ^ nf[pr, pt][:, None]) & valid
            # a chunk of bits, most significant first, read as one big-endian integer
            dt = f">u{chunk // 8}"
            a = np.packbits(own, axis=1).view(dt)[:, 0]
            b = np.packbits(oth, axis=1).view(dt)[:, 0]
            bad[pr[a > b]] = True
            les = a < b
            eq[pr[les], pt[les]] = False
            go = (a == b) & (pos + chunk < L)
            go &= ~bad[pr]
            pr, pt, pos = pr[go], pt[go], pos[go] + chunk
            chunk = min(2 * chunk, 64)
        return ~bad


#: Which group elements the lex-leader constraints use (see :func:`lex_leader_elements`).
#: Measured (one run each, 2 shared cores): with the double transpositions added, (3, 9, 2) has
#: 10.9 lex-leader images per class instead of 73 and classifies in 69 s instead of 424 s (the
#: solver's final UNSAT 2.5 s). At (3, 8, 1): 14 s with transpositions only, 11.5 s adding 3-cycles,
#: 7.3 s adding double transpositions, 16 s adding triple ones too (the CNF grows more than the
#: search shrinks).
LEX_LEADER = "transpositions+doubles"


def lex_leader_elements(m: int, kind: str | None = None) -> np.ndarray:
    """(k, m) int64 permutation rows g (tendon j → g[j]) with constraints key(x) ≤ key(±g·x).

    ``kind`` names the families joined by ``+``: ``transpositions`` (all (a b), always),
    ``doubles`` ((a b)(c d), disjoint: 3·C(m, 4)), ``cycles`` ((a b c), both directions),
    ``triples`` ((a b)(c d)(e f)). Every family is closed under inversion; any set of group
    elements is sound (the smallest image of an orbit satisfies all of them), more elements
    leave fewer images per class for the solver to find and the search to block.
    """
    kind = kind or LEX_LEADER
    els = []
    for a, b in combinations(range(m), 2):
        t = list(range(m))
        t[a], t[b] = b, a
        els.append(t)
    if "cycles" in kind:
        for a, b, c in combinations(range(m), 3):
            for cyc in ((a, b, c), (a, c, b)):
                t = list(range(m))
                t[cyc[0]], t[cyc[1]], t[cyc[2]] = cyc[1], cyc[2], cyc[0]
                els.append(t)
    if "doubles" in kind:
        for a, b, c, d in combinations(range(m), 4):
            for (p, q), (r, s) in (((a, b), (c, d)), ((a, c), (b, d)), ((a, d), (b, c))):
                t = list(range(m))
                t[p], t[q], t[r], t[s] = q, p, s, r
                els.append(t)
    if "triples" in kind:
        for six in combinations(range(m), 6):
            a = six[0]
            for b in six[1:]:
                rest = [v for v in six if v not in (a, b)]
                c = rest[0]
                for d in rest[1:]:
                    e, f = [v for v in rest if v not in (c, d)]
                    t = list(range(m))
                    t[a], t[b], t[c], t[d], t[e], t[f] = b, a, d, c, f, e
                    els.append(t)
    return np.array(els, dtype=np.int64).reshape(-1, m)


_KERNEL = None

#: The empty key prefix (:func:`_lex_leader_dfs` without a prefix restriction).
_NO_PREFIX = np.zeros(0, dtype=np.uint8)


def kernel_ready() -> bool:
    """Whether the compiled search is loaded already (so :meth:`SymmetryGroup.analyse` starts at once)."""
    return bool(_KERNEL)


_CUT_KERNEL = None


def _tuple_ranks(q, newS, binom, n, seq, rank, odd, lo, hi, pm):
    """For the minors p in lo..hi−1 (S ∪ {k}, S = newS[p]): the colex rank of the set q(S) and the
    parity of the ordered tuple q(S) — ``odd[p]`` 1/0, or −1/+1 with ``pm`` (compiled with the
    searches that call it)."""
    for p in range(lo, hi):
        r = 0
        par = 0
        for i in range(n - 1):
            seq[i] = q[newS[p, i]]
        for i in range(n - 1):
            below = 0
            for j in range(n - 1):
                if seq[j] < seq[i]:
                    below += 1
                if j > i and seq[i] > seq[j]:
                    par += 1
            r += binom[seq[i], below + 1]
        rank[p] = r
        if pm:
            odd[p] = -1 if par & 1 else 1
        else:
            odd[p] = par & 1


def _compare_image(bits, tpos, tflip, flip, t, lo, hi):
    """Compare the key bits lo..hi−1 with those of their image under element t (normalised by the
    global flip ``flip``): 1 if the image is smaller, −1 if larger, 0 if equal there."""
    for p in range(lo, hi):
        o = bits[p]
        w = bits[tpos[t, p]] ^ tflip[t, p] ^ flip
        if o != w:
            return 1 if o > w else -1
    return 0


def _jit_helpers(numba) -> None:
    """Compile the helpers the searches call (numba resolves them as globals when it compiles a search)."""
    g = globals()
    for name in ("_tuple_ranks", "_compare_image"):
        if not hasattr(g[name], "py_func"):
            g[name] = numba.njit(cache=True, nogil=True)(g[name])


def _cut_kernel():
    """:func:`_below_prefix_dfs` compiled (numba, cached on disk), or None without numba."""
    global _CUT_KERNEL
    if _CUT_KERNEL is None:
        try:
            import numba
        except ImportError:          # pragma: no cover - numba is a dependency
            _CUT_KERNEL = False
        else:
            _jit_helpers(numba)
            _CUT_KERNEL = numba.njit(cache=True, nogil=True)(_below_prefix_dfs)
    return _CUT_KERNEL or None


def _kernel():
    """The compiled search (numba, compiled on first use and cached on disk), or None without numba."""
    global _KERNEL
    if _KERNEL is None:
        try:
            import numba
        except ImportError:          # pragma: no cover - numba is a dependency; numpy fallback
            _KERNEL = False
        else:
            _jit_helpers(numba)
            _KERNEL = numba.njit(cache=True, nogil=True)(_lex_leader_dfs)
    return _KERNEL or None


def _lex_leader_dfs(tab, newS, binom, cum, tpos, tflip, act, act_start, m, n, N, out, pre, mode):
    """Depth-first search over partial maps q(0..k−1) (compiled by numba; see SymmetryGroup.analyse).

    Writes the key bits of every full map whose normalised image meets all lex-leader constraints
    into ``out`` and returns how many (−1 when ``out`` is too small). ``act[act_start[k]:
    act_start[k+1]]`` are the elements that enter the comparisons at level k; ``eql[k]`` lists the
    elements whose image still equals y on the known prefix (the others are settled: smaller).

    ``pre`` (key bits, possibly empty): only images whose key starts with ``pre`` are kept (a partial
    map is dropped as soon as a known bit differs from it); with ``mode`` 1 the search returns −2 as
    soon as some partial map's known bits go *below* ``pre`` (an image of x, hence its canonical
    form, has a smaller prefix).
    """
    kp = pre.shape[0]
    ntau = tpos.shape[0]
    q = np.zeros(m, np.int64)
    used = np.zeros(m, np.bool_)
    cnext = np.zeros(m + 1, np.int64)
    bits = np.zeros(N, np.uint8)
    eql = np.zeros((m + 1, max(ntau, 1)), np.int64)
    eqn = np.zeros(m + 1, np.int64)
    nf = np.zeros(max(ntau, 1), np.uint8)
    seq = np.zeros(max(n - 1, 1), np.int64)
    rank = np.zeros(N, np.int64)
    odd = np.zeros(N, np.uint8)
    s = 1
    count = 0
    k = 0
    while k >= 0:
        if k == m:
            if count >= out.shape[0]:
                return -1
            for p in range(N):
                out[count, p] = bits[p]
            count += 1
            k -= 1
            used[q[k]] = False
            continue
        c = cnext[k]
        while c < m and used[c]:
            c += 1
        if c >= m:
            k -= 1
            if k >= 0:
                used[q[k]] = False
            continue
        if cnext[k] == 0:
            # first child of this parent: colex rank and parity of the ordered tuples q(S) for the
            # minors S ∪ {k}, S ⊆ {0..k−1} (the same for every choice of q(k))
            _tuple_ranks(q, newS, binom, n, seq, rank, odd, cum[k], cum[k + 1], False)
        cnext[k] = c + 1
        q[k] = c
        # key bits of the new minors: χ(q(S), c) = ±tab[rank, c], normalised by the sign s
        for p in range(cum[k], cum[k + 1]):
            v = tab[rank[p], c]
            if odd[p]:
                v = -v
            if p == 0:
                s = v
            bits[p] = 1 if v * s < 0 else 0
        L = cum[k + 1]
        ok = True
        for p in range(cum[k], min(L, kp)):
            if bits[p] != pre[p]:
                if mode == 1 and bits[p] < pre[p]:
                    return -2
                ok = False
                break
        if not ok:
            continue
        cnt = 0
        # elements still equal on the old prefix: compare the new bits (they map new bits to new bits)
        for i in range(eqn[k]):
            t = eql[k, i]
            res = _compare_image(bits, tpos, tflip, nf[t], t, cum[k], L)
            if res > 0:
                ok = False
                break
            if res == 0:
                eql[k + 1, cnt] = t
                cnt += 1
        if ok:
            for i in range(act_start[k], act_start[k + 1]):
                t = act[i]
                nf[t] = bits[tpos[t, 0]] ^ tflip[t, 0]
                res = _compare_image(bits, tpos, tflip, nf[t], t, 0, L)
                if res > 0:
                    ok = False
                    break
                if res == 0:
                    eql[k + 1, cnt] = t
                    cnt += 1
        if ok:
            eqn[k + 1] = cnt
            used[c] = True
            k += 1
            cnext[k] = 0
    return count

def _below_prefix_dfs(tab, ltab, newS, binom, cum, m, n, pre, out, ends):
    """Partial maps whose (normalised) image's key goes below ``pre`` (compiled by numba).

    Depth-first over q(0..k−1) as :func:`_lex_leader_dfs`, without lex-leader constraints: a
    partial map is dropped when a known bit is above ``pre``; when one is below (first at key
    position i) the clause "the image agrees with ``pre`` before i ⇒ its bit i is 1" is written,
    over the sign variables (``ltab[rank, c]`` = ±(variable) of the minor read by ``tab[rank, c]``),
    and the map is not extended (every extension gives the same clause). Clauses go to ``out``
    (literals) ending at ``ends[c]``; returns how many (−1 when a buffer is too small).
    """
    kp = pre.shape[0]
    q = np.zeros(m, np.int64)
    used = np.zeros(m, np.bool_)
    cnext = np.zeros(m + 1, np.int64)
    bits = np.zeros(max(kp, 1), np.uint8)
    lits = np.zeros(max(kp, 1), np.int64)
    seq = np.zeros(max(n - 1, 1), np.int64)
    rank = np.zeros(max(kp, 1), np.int64)
    odd = np.zeros(max(kp, 1), np.int64)
    s = 1
    count = 0
    fill = 0
    k = 0
    while k >= 0:
        if cum[k] >= kp:                 # the whole prefix is known and equal: no cut below this map
            k -= 1
            used[q[k]] = False
            continue
        c = cnext[k]
        while c < m and used[c]:
            c += 1
        if c >= m:
            k -= 1
            if k >= 0:
                used[q[k]] = False
            continue
        hi = min(cum[k + 1], kp)
        if cnext[k] == 0:
            _tuple_ranks(q, newS, binom, n, seq, rank, odd, cum[k], hi, True)
        cnext[k] = c + 1
        q[k] = c
        go = True
        for p in range(cum[k], hi):
            v = tab[rank[p], c] * odd[p]
            if p == 0:
                s = v
            bits[p] = 1 if v * s < 0 else 0
            lits[p] = -odd[p] * s * ltab[rank[p], c]          # literal "image bit p is 1"
            if bits[p] != pre[p]:
                go = False
                if bits[p] < pre[p]:
                    if count >= ends.shape[0] or fill + p + 1 > out.shape[0]:
                        return -1
                    for u in range(p):
                        out[fill] = -lits[u] if pre[u] else lits[u]
                        fill += 1
                    out[fill] = lits[p]
                    fill += 1
                    ends[count] = fill
                    count += 1
                break
        if go:
            used[c] = True
            k += 1
            cnext[k] = 0
    return count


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
        raise ValueError(f"the symmetry group is supported for at most {MAX_TABULATED_TENDONS} tendons")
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
