"""Reorientation classes by single-element extension, with an exact canonical form.

Every uniform oriented matroid of rank n on m+1 elements is a single-element extension of its
deletion of the last element, a uniform one of rank n on m elements. So the classes up to
relabelling, global sign and reorientation are found level by level, from the single class on n
elements (one basis):

1. for each class representative χ on m elements, a SAT solver enumerates every sign vector of
   the C(m, n−1) new minors χ(A ∪ {m+1}) that, together with χ, satisfies the three-term
   Grassmann–Plücker relations on m+1 elements (for ±1 sign vectors these characterise uniform
   chirotopes); the new element's orientation is fixed (χ(1…n−1, m+1) = +1: the other one is a
   reorientation);
2. each extension is reduced to its **canonical form** (:func:`canonical_forms`): for every one of
   the (m+1)! relabellings π, the image π·χ is put into *reorientation normal form* — the unique
   reorientation r and sign s with s·Π_{e∈S} r_e·(π·χ)(S) = +1 for the basis B = {1…n} and for the
   spanning tree B−n+k (k > n), B−i+(n+1) (i < n) of basis exchanges (they fix every r_e up to
   the global flip r ↦ −r, which acts as a global sign or trivially) — and the smallest
   normal form over all π is kept. Two sign vectors are in one class iff their canonical forms are
   equal (the normal form is constant on reorientation-and-sign orbits, and relabelling maps
   those orbits to orbits). The scan over (m+1)! relabellings stops comparing a candidate at its
   first entry above the best so far (compiled with numba; a numpy version re-computes the same
   minimum for the tests);
3. distinct canonical forms are the classes on m+1 elements.

Literature (Bokowski–Richter-Gebert; Finschi's catalogue): rank 3 on 6, 7, 8, 9 elements: 4, 11,
135, 4382 classes; rank 4 on 7, 8: 11, 2628 (24 of them not realisable).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations, permutations
from math import factorial

import numpy as np

from synth.errors import InputError
from synth.signs.combinatorics import minor_index

#: Largest ground set canonical_forms handles ((m)! relabellings scanned per sign vector).
MAX_ELEMENTS = 9


@dataclass(frozen=True)
class ExtensionClasses:
    """Representatives (canonical sign vectors) of the reorientation classes of rank ``dof`` on
    ``tendons`` elements, and the work done at each level."""

    dof: int
    tendons: int
    representatives: list          # canonical forms, int8 sign vectors in colex minor order
    complete: bool
    elapsed: float
    levels: list                   # (elements, classes, extensions enumerated, seconds) per level


@lru_cache(maxsize=8)
def _tables(n: int, m: int):
    """Permutation action tables and normal-form positions for rank n on m elements."""
    from synth.signs.symmetry import action_tables
    mi = minor_index(n, m)
    perms = np.array(list(permutations(range(m))), dtype=np.int8)
    src, sgn = action_tables(n, m, perms)
    src = src.astype(np.int16 if mi.size > 127 else np.int8)
    B = tuple(range(n))
    pB = mi.position(B)
    # spanning tree of basis exchanges: (i, k, position of B − i + k)
    tree = [(n - 1, k, mi.position(tuple(sorted(B[:n - 1] + (k,))))) for k in range(n, m)]
    if m > n:
        tree += [(i, n, mi.position(tuple(sorted(B[:i] + B[i + 1:] + (n,))))) for i in range(n - 1)]
    tree = np.array(tree, dtype=np.int64).reshape(-1, 3)
    sets = mi.sets.astype(np.int64)
    for a in (src, sgn):
        a.setflags(write=False)
    return src, sgn, pB, tree, sets


def _normal_form_numpy(Y: np.ndarray, n: int, m: int, pB: int, tree: np.ndarray, sets: np.ndarray) -> np.ndarray:
    """Rows of Y (sign vectors) in reorientation normal form."""
    Y = np.asarray(Y, dtype=np.int8)
    r = np.ones((len(Y), m), dtype=np.int8)
    yB = Y[:, pB]
    for i, k, p in tree:                 # r_{n-1} = 1 first, then the k > n-1, then i < n-1 via r_n
        if i == n - 1:
            r[:, k] = yB * Y[:, p]
    for i, k, p in tree:
        if i != n - 1:
            r[:, i] = r[:, n] * yB * Y[:, p]
    s = yB * np.prod(r[:, :n], axis=1)
    return (s[:, None] * np.prod(r[:, sets], axis=2) * Y).astype(np.int8)


def canonical_form_numpy(x: np.ndarray, n: int, m: int) -> np.ndarray:
    """The canonical form, by brute force in numpy: every relabelling, normal form, smallest row
    (lexicographic with −1 < +1). Independent of the compiled kernel; for checks and small m."""
    src, sgn, pB, tree, sets = _tables(n, m)
    x = np.asarray(x, dtype=np.int8)
    best = None
    for a in range(0, len(src), 20160):
        Y = sgn[a:a + 20160] * x[src[a:a + 20160].astype(np.int64)]
        Z = _normal_form_numpy(Y, n, m, pB, tree, sets)
        Z = Z[np.lexsort(Z.T[::-1])][0]
        if best is None or tuple(Z.tolist()) < tuple(best.tolist()):
            best = Z
    return best


def _canon_scan(x, src, sgn, rows, pB, tree, sets, n, m, best, r, y):
    """Smallest normal form over the relabellings ``rows`` (of src/sgn), written into ``best``."""
    N = src.shape[1]
    T = tree.shape[0]
    for j in range(N):
        best[j] = 2                      # above every sign
    for kr in range(rows.shape[0]):
        k = rows[kr]
        yB = sgn[k, pB] * x[src[k, pB]]
        for e in range(m):
            r[e] = 1
        for t in range(T):
            i, kk, p = tree[t, 0], tree[t, 1], tree[t, 2]
            if i == n - 1:
                r[kk] = yB * sgn[k, p] * x[src[k, p]]
        for t in range(T):
            i, kk, p = tree[t, 0], tree[t, 1], tree[t, 2]
            if i != n - 1:
                r[i] = r[n] * yB * sgn[k, p] * x[src[k, p]]
        s = yB
        for e in range(n):
            s *= r[e]
        state = 0                        # 0: equal so far, -1: smaller (copy the rest)
        for j in range(N):
            v = s * sgn[k, j] * x[src[k, j]]
            for q in range(sets.shape[1]):
                v *= r[sets[j, q]]
            if state == 0:
                if v > best[j]:
                    break
                if v < best[j]:
                    state = -1
            y[j] = v
        else:
            if state == -1:
                for j in range(N):
                    best[j] = y[j]


_KERNEL = None


def _kernel():
    global _KERNEL
    if _KERNEL is None:
        try:
            import numba
        except ImportError:          # pragma: no cover - numba is a dependency
            _KERNEL = False
        else:
            _KERNEL = numba.njit(cache=True, nogil=True)(_canon_scan)
    return _KERNEL or None


@lru_cache(maxsize=8)
def _matchings(n: int, m: int):
    """For each three-term GP relation (A, abcd) and each of its terms, the two pairs of abcd the
    term joins: (R, 3, 2, 2) elements."""
    from synth.signs.chirotope import gp_relations
    out = []
    for rel in gp_relations(n, m):
        A = set(rel.A)
        out.append([[sorted(set(S) - A), sorted(set(T) - A)] for _, S, T in rel.terms])
    return np.array(out, dtype=np.int64).reshape(-1, 3, 2, 2)


def element_colours(x, n: int, m: int) -> np.ndarray:
    """Colour of each element, invariant under reorientation and global sign and carried along by
    relabelling: colour refinement of the weighted graph M[e, f] = number of GP relations whose odd
    term (the product of the sign opposite to the other two) pairs e with f.

    Reorientation multiplies all three terms of a relation (A, abcd) by r_a r_b r_c r_d, so which
    term is odd does not change. Returns ranks 0… (equal colours, equal ranks)."""
    from synth.signs.chirotope import gp_arrays
    x = np.asarray(x, dtype=np.int8)
    idx, coef = gp_arrays(n, m)
    M = np.zeros((m, m), dtype=np.int64)
    if len(idx):
        t = coef * x[idx[:, :, 0]] * x[idx[:, :, 1]]                       # (R, 3)
        odd = np.where((t > 0).sum(axis=1) == 1, np.argmax(t > 0, axis=1), np.argmax(t < 0, axis=1))
        pairs = _matchings(n, m)[np.arange(len(t)), odd]                    # (R, 2, 2)
        pe = pairs.reshape(-1, 2)
        np.add.at(M, (pe[:, 0], pe[:, 1]), 1)
        M = M + M.T
    col = np.zeros(m, dtype=np.int64)
    for _ in range(m):
        sig = [(int(col[e]),) + tuple(sorted(zip(M[e].tolist(), col.tolist()))) for e in range(m)]
        keys = sorted(set(sig))
        new = np.array([keys.index(v) for v in sig], dtype=np.int64)
        if len(keys) == len(set(col.tolist())):
            return new
        col = new
    return col


def _allowed_rows(col: np.ndarray, m: int) -> np.ndarray:
    """Ranks (itertools.permutations order) of the relabellings π that send every element of colour
    c to the positions of colour c, colours in increasing order: π[e] = new position of e."""
    from synth.signs.symmetry import perm_rank
    order = np.argsort(col, kind="stable")
    blocks, start = [], 0
    for c in np.unique(col):
        els = order[col[order] == c]
        blocks.append((els, np.arange(start, start + len(els))))
        start += len(els)
    P = np.zeros((1, m), dtype=np.int64)
    for els, pos in blocks:
        perms = np.array(list(permutations(pos.tolist())), dtype=np.int64)
        Q = np.repeat(P, len(perms), axis=0)
        Q[:, els] = np.tile(perms, (len(P), 1))
        P = Q
    return perm_rank(P).astype(np.int64)


def canonical_forms(X, n: int, m: int, deadline: float | None = None, refine: bool = True) -> np.ndarray | None:
    """Canonical form (under relabelling, global sign, reorientation) of each row of X; None if
    ``deadline`` (time.monotonic) passes first.

    ``refine``: scan only the relabellings that sort the elements by :func:`element_colours`
    (an invariant carried along by relabelling, so the minimum is still a class invariant) instead
    of all m!; both give the same classes (not the same representative)."""
    if not (1 <= n <= m <= MAX_ELEMENTS):
        raise InputError(f"canonical_forms: need 1 <= n <= m <= {MAX_ELEMENTS}, got n={n}, m={m}")
    X = np.atleast_2d(np.asarray(X, dtype=np.int8))
    src, sgn, pB, tree, sets = _tables(n, m)
    kern = _kernel()
    if kern is None:                 # pragma: no cover
        return np.array([canonical_form_numpy(x, n, m) for x in X], dtype=np.int8)
    out = np.empty_like(X)
    r = np.ones(m, dtype=np.int8)
    y = np.empty(X.shape[1], dtype=np.int8)
    every = np.arange(len(src), dtype=np.int64)
    for i, x in enumerate(X):
        if deadline is not None and time.monotonic() > deadline:
            return None
        rows = _allowed_rows(element_colours(x, n, m), m) if refine else every
        kern(x, src, sgn, rows, pB, tree, sets, n, m, out[i], r, y)
    return out


def extensions(x, n: int, m: int, deadline: float | None = None):
    """Every uniform single-element extension of the uniform chirotope x (rank n, m elements) by a
    new last element, its orientation fixed (χ(1…n−1, m+1) = +1): sign vectors on m+1 elements,
    colex minor order, or None if ``deadline`` passed (with what was found: (list, complete))."""
    from synth.search.backends import SatBackend
    from synth.search.encoding import encode_exact
    mi0, mi1 = minor_index(n, m), minor_index(n, m + 1)
    enc = encode_exact(n, m + 1, 0)
    enc.cards = []                        # only the Grassmann–Plücker relations
    x = np.asarray(x, dtype=np.int8)
    for S, s in zip(mi0.sets.tolist(), x.tolist()):
        v = enc.var(tuple(S))
        enc.clauses.append([v if s > 0 else -v])
    new = [enc.var(tuple(A) + (m,)) for A in combinations(range(m), n - 1)]
    enc.clauses.append([enc.var(tuple(range(n - 1)) + (m,))])
    nv = len(enc.variables)
    be = SatBackend(enc)
    out, complete = [], False
    try:
        while True:
            if deadline is not None and time.monotonic() > deadline:
                break
            if not be.s.solve():         # each call is short (milliseconds): the deadline is checked between
                complete = True
                break
            model = be.s.get_model()
            val = np.ones(nv + 1, dtype=np.int8) * -1
            for lit in model:
                if 0 < lit <= nv:
                    val[lit] = 1
            z = val[1:].copy()
            out.append(z)
            be.s.add_clause([-v if z[v - 1] > 0 else v for v in new])
    finally:
        be.close()
    assert mi1.size == len(enc.variables)
    return out, complete


def extension_classes(n: int, m: int, time_limit: float | None = None, progress=None) -> ExtensionClasses:
    """Representatives of the uniform oriented matroids of rank n on m elements up to relabelling,
    global sign and reorientation, by single-element extension level by level (module docstring).

    Examples
    --------
    >>> [len(extension_classes(3, k).representatives) for k in (5, 6, 7)]
    [1, 4, 11]
    """
    t0 = time.monotonic()
    if not (isinstance(n, int) and isinstance(m, int)) or not (2 <= n <= m <= MAX_ELEMENTS):
        raise InputError(f"extension_classes: need whole numbers 2 <= n <= m <= {MAX_ELEMENTS}, got n={n}, m={m}")
    deadline = None if time_limit is None else t0 + time_limit
    reps = [np.ones(1, dtype=np.int8)]                 # the single basis on n elements
    levels = [(n, 1, 0, 0.0)]
    for k in range(n, m):
        tk = time.monotonic()
        seen, ext_count = {}, 0
        for x in reps:
            zs, done = extensions(x, n, k, deadline)
            ext_count += len(zs)
            if not done:
                return ExtensionClasses(n, m, [], False, time.monotonic() - t0, levels)
            if not zs:
                continue
            C = canonical_forms(np.array(zs, dtype=np.int8), n, k + 1, deadline)
            if C is None:
                return ExtensionClasses(n, m, [], False, time.monotonic() - t0, levels)
            for c in C:
                seen.setdefault(c.tobytes(), c)
            if progress:
                progress(k + 1, len(seen), time.monotonic() - t0)
        reps = [seen[key] for key in sorted(seen)]
        levels.append((k + 1, len(reps), ext_count, time.monotonic() - tk))
    return ExtensionClasses(n, m, reps, True, time.monotonic() - t0, levels)
