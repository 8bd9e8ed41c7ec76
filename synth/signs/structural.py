"""Structural zeros: the minors a routing mask fixes at 0, and sign patterns under a mask.

A routing mask says which entries b_ij may be nonzero (tendon j crosses joint i). The minor
D_S of columns S is the sum over the perfect matchings of the bipartite graph joint × S
joined at allowed entries, each a product of distinct entries; so D_S is zero for *every*
matrix with the mask exactly when that graph has no perfect matching (König, Frobenius), and
it is a nonzero polynomial in the allowed entries otherwise. Almost every matrix with the mask
(every one off a finite union of hypersurfaces) has all the other minors nonzero at once: its
sign pattern is *generic for the mask*, a non-uniform chirotope whose zero set is known in
advance.

Fault tolerance is an open condition on the allowed entries, so an f-fault-tolerant matrix
with the mask can be moved slightly to a generic one that still is: the generic patterns are
the only ones a search for "does an f-fault-tolerant matrix with this mask exist?" needs. On
them:

- the cocircuits decide fault tolerance as for uniform patterns
  (:func:`synth.signs.chirotope.fault_tolerance_from_signs` reads the zeros): an (n−1)-set S
  spans a hyperplane when some D_{S∪e} is not a structural zero, and the columns off it are
  those e;
- every three-term Grassmann–Plücker relation still holds, with the structurally zero terms
  dropped: the two (or three) that are left cannot all have one strict sign. A relation never
  keeps exactly one term (a product of two nonzero polynomials is not the zero polynomial).

>>> import numpy as np
>>> allowed = np.array([[1, 1, 1, 1], [0, 0, 1, 1]], dtype=bool)   # tendons 1, 2 miss joint 2
>>> structural_zeros(allowed).tolist()                               # D12 is zero for every matrix
[True, False, False, False, False, False]
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import permutations

import numpy as np

from synth.signs.chirotope import gp_arrays, iter_gp_relations
from synth.signs.combinatorics import minor_index

#: Row permutations tried when looking for the symmetries of a mask (n! of them): above this many
#: joints only the column renumberings that keep the mask as it is are used.
MAX_ROW_PERMUTATION_JOINTS = 7


def allowed_of(mask) -> np.ndarray:
    """A routing mask (text rows of + - 0 *, or a bool array) as bool (n, m): the entry may be nonzero."""
    a = np.asarray(mask)
    if a.dtype == bool:
        return a.copy()
    if a.dtype.kind in "iuf":
        return a != 0
    return a != "0"


def _has_perfect_matching(adj: np.ndarray) -> bool:
    """Square bool matrix: does the bipartite graph rows × columns have a perfect matching?"""
    k = adj.shape[0]
    match_col = [-1] * k

    def augment(r, seen):
        for c in np.flatnonzero(adj[r]).tolist():
            if not seen[c]:
                seen[c] = True
                if match_col[c] < 0 or augment(match_col[c], seen):
                    match_col[c] = r
                    return True
        return False
    for r in range(k):
        if not augment(r, [False] * k):
            return False
    return True


def structural_zeros(allowed: np.ndarray) -> np.ndarray:
    """Bool per minor (lexicographic): zero for every matrix with the mask (no perfect matching).

    Matched on all n rows and the minor's columns (Kuhn's augmenting paths; an n × n bipartite
    graph per minor).
    """
    allowed = allowed_of(allowed)
    n, m = allowed.shape
    return _structural_zeros(allowed.tobytes(), n, m).copy()


@lru_cache(maxsize=32)
def _structural_zeros(key: bytes, n: int, m: int) -> np.ndarray:
    allowed = np.frombuffer(key, dtype=bool).reshape(n, m)
    mi = minor_index(n, m)
    out = np.zeros(mi.size, dtype=bool)
    for s, S in enumerate(mi.sets.tolist()):
        sub = allowed[:, S]
        if not sub.any(axis=0).all() or not sub.any(axis=1).all():
            out[s] = True
        else:
            out[s] = not _has_perfect_matching(sub)
    return out


def is_full(allowed: np.ndarray) -> bool:
    """The mask allows every entry (no structural zero can occur)."""
    return bool(allowed_of(allowed).all())


@dataclass(frozen=True)
class MaskedRelation:
    """A three-term Grassmann–Plücker relation with its structurally zero terms dropped.

    ``terms``: (coef, position of S, position of T) of the terms left (two or three); they
    cannot all have one strict sign.
    """

    terms: tuple[tuple[int, int, int], ...]


def masked_gp_relations(allowed: np.ndarray) -> list[MaskedRelation]:
    """The three-term GP relations that constrain generic patterns of the mask (two or three terms left)."""
    allowed = allowed_of(allowed)
    n, m = allowed.shape
    zero = structural_zeros(allowed)
    mi = minor_index(n, m)
    out = []
    for r in iter_gp_relations(n, m):
        left = []
        for c, S, T in r.terms:
            p, q = mi.position(S), mi.position(T)
            if not zero[p] and not zero[q]:
                left.append((c, p, q))
        if len(left) == 1:        # impossible: the identity would make a nonzero product vanish
            raise AssertionError("a Grassmann–Plücker relation with one generically nonzero term")
        if len(left) >= 2:
            out.append(MaskedRelation(tuple(left)))
    return out


def is_generic_pattern(signs: np.ndarray, allowed: np.ndarray) -> bool:
    """Zero exactly on the structural zeros, and every GP relation sign-consistent with its zero terms."""
    allowed = allowed_of(allowed)
    n, m = allowed.shape
    signs = np.asarray(signs)
    zero = structural_zeros(allowed)
    if ((signs == 0) != zero).any():
        return False
    idx, coef = gp_arrays(n, m)
    if not len(idx):
        return True
    t = coef * signs[idx[:, :, 0]] * signs[idx[:, :, 1]]
    bad = ((t >= 0).all(axis=1) & (t > 0).any(axis=1)) | ((t <= 0).all(axis=1) & (t < 0).any(axis=1))
    return not bool(bad.any())


# ----------------------------------------------------------------------- symmetry
def mask_symmetries(allowed: np.ndarray) -> list[tuple[int, ...]]:
    """Generators of the tendon renumberings that keep the mask (with some renumbering of the joints).

    A renumbering π of the tendons together with one σ of the joints that maps the mask to itself
    maps generic patterns of the mask to generic patterns (σ only multiplies every minor by its
    sign, which the global sign absorbs). Generators: the transpositions of equal columns, and
    for each σ that maps the set of columns to itself (up to ``MAX_ROW_PERMUTATION_JOINTS``
    joints), one matching π.
    """
    allowed = allowed_of(allowed)
    n, m = allowed.shape
    cols = [allowed[:, j].tobytes() for j in range(m)]
    gens = set()
    by = {}
    for j, c in enumerate(cols):
        by.setdefault(c, []).append(j)
    for js in by.values():
        for a, b in zip(js, js[1:]):
            p = list(range(m))
            p[a], p[b] = b, a
            gens.add(tuple(p))
    if n <= MAX_ROW_PERMUTATION_JOINTS:
        for sg in permutations(range(n)):
            if list(sg) == list(range(n)):
                continue
            moved = allowed[list(sg), :]        # row i of the image is row sg[i]
            mcols = [moved[:, j].tobytes() for j in range(m)]
            if sorted(mcols) != sorted(cols):
                continue
            # π maps column j to a column of the original with the moved column's pattern
            pool = {c: list(js) for c, js in by.items()}
            p = [pool[mcols[j]].pop(0) for j in range(m)]
            if p != list(range(m)):
                gens.add(tuple(p))
    return sorted(gens)


def act_tables(n: int, m: int, perms) -> tuple[np.ndarray, np.ndarray]:
    """For each π (tendon j → π[j]): (src, sign) with (π·x)[t] = sign[t] · x[src[t]]."""
    mi = minor_index(n, m)
    src = np.zeros((len(perms), mi.size), dtype=np.int64)
    sgn = np.zeros((len(perms), mi.size), dtype=np.int8)
    for k, perm in enumerate(perms):
        inv = [0] * m
        for j, p in enumerate(perm):
            inv[p] = j
        pre = np.array([[inv[i] for i in T] for T in mi.sets.tolist()], dtype=np.int64)
        inversions = np.zeros(mi.size, dtype=np.int64)
        for i in range(n):
            for j in range(i + 1, n):
                inversions += pre[:, i] > pre[:, j]
        src[k] = mi.positions(pre)
        sgn[k] = np.where(inversions % 2 == 0, 1, -1)
    return src, sgn


def classes_by_generators(patterns: np.ndarray, n: int, m: int, perms,
                          complete: bool = True) -> tuple[list[int], list[int]]:
    """Classes of a set of sign vectors closed under the group generated by ``perms`` and the global sign.

    Union–find over the generators' images (each image of a member is a member when the set is
    a complete enumeration; with ``complete`` False, images outside the set are skipped, so a
    class may come out split in parts). Returns (index of each class's lexicographically least member by
    negative bits, class sizes), classes in order of their first member.
    """
    X = np.asarray(patterns, dtype=np.int8)
    N = len(X)
    if N == 0:
        return [], []
    where = {x.tobytes(): i for i, x in enumerate(X)}
    par = list(range(N))

    def find(i):
        while par[i] != i:
            par[i] = par[par[i]]
            i = par[i]
        return i

    def union(i, j):
        a, b = find(i), find(j)
        if a != b:
            par[max(a, b)] = min(a, b)
    src, sgn = act_tables(n, m, perms) if len(perms) else (np.zeros((0, X.shape[1]), int), None)
    for i, x in enumerate(X):
        for y in [(-x).astype(np.int8)] + [(sgn[k] * x[src[k]]).astype(np.int8) for k in range(len(src))]:
            j = where.get(y.tobytes())
            if j is None:
                if not complete:
                    continue
                raise ValueError("the patterns are not closed under the mask's symmetries (an incomplete list)")
            union(i, j)
    roots: dict[int, list[int]] = {}
    for i in range(N):
        roots.setdefault(find(i), []).append(i)
    reps, sizes = [], []
    for r in sorted(roots):
        members = roots[r]
        best = min(members, key=lambda i: (X[i] < 0).tolist())
        reps.append(best)
        sizes.append(len(members))
    return reps, sizes


#: The masked enumeration lists each class's whole orbit (one solver call per class) when the
#: symmetry group has at most this many elements; above it, one call per labelled pattern.
MAX_ORBIT_GROUP = 50_000


def mask_group_order_bound(allowed: np.ndarray) -> int:
    """An upper bound on the order of the mask's symmetry group with the global sign: 2 · (joint
    renumberings that map the columns to themselves) · Π (equal columns)!."""
    from math import factorial
    allowed = allowed_of(allowed)
    n, m = allowed.shape
    cols = [allowed[:, j].tobytes() for j in range(m)]
    order = 2
    for c in set(cols):
        order *= factorial(cols.count(c))
    rows = 1
    if n <= MAX_ROW_PERMUTATION_JOINTS:
        rows = sum(1 for sg in permutations(range(n))
                   if sorted(allowed[list(sg), :][:, j].tobytes() for j in range(m)) == sorted(cols))
    return order * rows


def orbit_by_generators(x: np.ndarray, src: np.ndarray, sgn: np.ndarray) -> np.ndarray:
    """The orbit of the sign vector ``x`` under the generators (``act_tables``) and the global sign."""
    x = np.asarray(x, dtype=np.int8)
    seen = {x.tobytes(): x, (-x).astype(np.int8).tobytes(): (-x).astype(np.int8)}
    frontier = list(seen.values())
    while frontier:
        F = np.array(frontier, dtype=np.int8)
        frontier = []
        for k in range(len(src)):
            Y = (sgn[k][None, :] * F[:, src[k]]).astype(np.int8)
            for y in Y:
                b = y.tobytes()
                if b not in seen:
                    seen[b] = y
                    frontier.append(y)
    return np.array(list(seen.values()), dtype=np.int8)
