"""Chirotopes: the sign layer of a structure matrix.

Everything here reads only the signs of the n×n minors (lexicographic order,
see :mod:`synth.signs.combinatorics`): the sides of every hyperplane spanned by
n−1 tendons, the fault-tolerance level, the fatal failure sets, and the
three-term Grassmann–Plücker relations that a sign vector must satisfy to be a
chirotope at all. No matrix and no floating point.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations, islice
from math import comb
from typing import Iterator, Mapping

import numpy as np

from synth.signs.combinatorics import minor_index


def _sort_sign(seq) -> tuple[tuple[int, ...], int]:
    """(sorted tuple, sign of the sorting permutation); sign 0 on a repeat."""
    s = list(seq)
    inv = sum(1 for i in range(len(s)) for j in range(i + 1, len(s)) if s[i] > s[j])
    t = tuple(sorted(s))
    if len(set(t)) < len(t):
        return t, 0
    return t, (-1) ** inv


@dataclass(frozen=True)
class GPRelation:
    """Three-term Grassmann–Plücker relation for (n−2)-set A and a<b<c<d outside A.

    terms: three (coef, S, T) with sorted minors S, T; the relation says
    Σ coef·χ(S)·χ(T) = 0, so for a uniform chirotope the three products
    coef·χ(S)·χ(T) are not all of one sign.
    """

    A: tuple[int, ...]
    abcd: tuple[int, int, int, int]
    terms: tuple[tuple[int, tuple[int, ...], tuple[int, ...]], ...]


def iter_gp_relations(n: int, m: int) -> Iterator[GPRelation]:
    """The three-term GP relations of rank n on m elements, one at a time (none when n < 2).

    The one place they are written: :func:`gp_relations`, :func:`gp_arrays` (vectorised checks),
    the SAT encoding of :mod:`synth.search` and :func:`grassmann_plucker_violation` all read them
    from here, in this order (A, then a < b < c < d, lexicographic).
    """
    if n < 2:
        return
    for A in combinations(range(m), n - 2):
        rest = [e for e in range(m) if e not in A]
        for a, b, c, d in combinations(rest, 4):
            terms = []
            for coef, (x, y), (z, w) in ((1, (a, b), (c, d)), (-1, (a, c), (b, d)), (1, (a, d), (b, c))):
                S, s1 = _sort_sign(A + (x, y))
                T, s2 = _sort_sign(A + (z, w))
                terms.append((coef * s1 * s2, S, T))
            yield GPRelation(A, (a, b, c, d), tuple(terms))


def gp_relations(n: int, m: int) -> list[GPRelation]:
    """All three-term GP relations of rank n on m elements (none when n < 2)."""
    return list(iter_gp_relations(n, m))


@lru_cache(maxsize=32)
def gp_arrays(n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(idx (R, 3, 2) minor positions, coef (R, 3)) of :func:`gp_relations`, for vectorised checks."""
    mi = minor_index(n, m)
    rels = gp_relations(n, m)
    idx = np.array([[[mi.position(S), mi.position(T)] for _, S, T in r.terms] for r in rels],
                   dtype=np.int64).reshape(-1, 3, 2)
    coef = np.array([[c for c, _, _ in r.terms] for r in rels], dtype=np.int8).reshape(-1, 3)
    return idx, coef


def is_uniform_chirotope(signs: np.ndarray, n: int, m: int) -> bool:
    """True iff the lexicographic sign vector (all ±1) satisfies every three-term GP relation."""
    signs = np.asarray(signs)
    if (signs == 0).any():
        return False
    idx, coef = gp_arrays(n, m)
    if len(idx) == 0:
        return True
    t = coef * signs[idx[:, :, 0]] * signs[idx[:, :, 1]]
    return bool(((t > 0).any(axis=1) & (t < 0).any(axis=1)).all())


#: :func:`grassmann_plucker_violation` builds the relation tables (about C(m, n−2)·C(m−n+2, 4)
#: rows) only up to this many minors, and scans the relations one by one above it.
GP_TABLE_MAX_MINORS = 5000


def grassmann_plucker_violation(pattern: Mapping[tuple[int, ...], int], n: int, m: int,
                                vectorised: bool | None = None):
    """A three-term Grassmann–Plücker relation the signs violate, or None.

    For an (n−2)-set A and a<b<c<d outside it,
    [Aab][Acd] − [Aac][Abd] + [Aad][Abc] = 0 for every real matrix, so its
    three terms cannot all be ≥ 0 with one > 0 (or all ≤ 0 with one < 0).
    Only relations whose six minors are all in ``pattern`` (sorted 0-based
    tuple → ±1) are checked. Returns ``(A, a, b, c, d)`` (0-based) for the
    first violation in the order of :func:`iter_gp_relations`. ``vectorised``:
    check all relations at once through :func:`gp_arrays` (default: when
    C(m, n) <= GP_TABLE_MAX_MINORS), else scan them one by one (same answer).

    >>> grassmann_plucker_violation({(0, 1): 1, (2, 3): 1, (0, 2): -1, (1, 3): 1, (0, 3): 1, (1, 2): 1}, 2, 4)
    ((), 0, 1, 2, 3)
    """
    if n < 2 or m < n + 2:
        return None
    pat = dict(pattern)
    if vectorised is None:
        vectorised = comb(m, n) <= GP_TABLE_MAX_MINORS
    if vectorised:
        idx, coef = gp_arrays(n, m)
        if not len(idx):
            return None
        mi = minor_index(n, m)
        x = np.zeros(mi.size, dtype=np.int64)
        for S, s in pat.items():
            x[mi.position(S)] = s
        t = coef * x[idx[:, :, 0]] * x[idx[:, :, 1]]         # (R, 3); 0 where a minor is not given
        have = (x[idx] != 0).all(axis=(1, 2))
        bad = have & (((t > 0).all(axis=1)) | ((t < 0).all(axis=1)))
        hit = np.flatnonzero(bad)
        return _relation_tuple(gp_relation_at(n, m, int(hit[0]))) if len(hit) else None
    for r in iter_gp_relations(n, m):
        if any(S not in pat or T not in pat for _, S, T in r.terms):
            continue
        t = [c * pat[S] * pat[T] for c, S, T in r.terms]
        if all(v > 0 for v in t) or all(v < 0 for v in t):
            return _relation_tuple(r)
    return None


def _relation_tuple(r: GPRelation) -> tuple:
    return (r.A,) + tuple(r.abcd)


def gp_relation_at(n: int, m: int, k: int) -> GPRelation:
    """The k-th relation of :func:`iter_gp_relations` (the row k of :func:`gp_arrays`)."""
    return next(islice(iter_gp_relations(n, m), k, None))


def chirotope_mask(X: np.ndarray, n: int, m: int) -> np.ndarray:
    """Rows of ``X`` (N, C(m,n)) that are uniform chirotopes."""
    idx, coef = gp_arrays(n, m)
    ok = (X != 0).all(axis=1)
    for r in range(len(idx)):
        t = coef[r][None, :] * X[:, idx[r, :, 0]] * X[:, idx[r, :, 1]]
        ok &= (t > 0).any(axis=1) & (t < 0).any(axis=1)
    return ok


@dataclass(frozen=True)
class HyperplaneSides:
    """For each (n−1)-set S (lexicographic): the tendons e ∉ S with (minor position, sign factor).

    side of e w.r.t. S = factor · χ(S ∪ e), factor = (−1)^{#elements of S greater than e}.
    """

    hyper: tuple[tuple[int, ...], ...]
    sides: tuple[tuple[tuple[int, int, int], ...], ...]   # per S: (e, position, factor)


def hyperplane_sides(n: int, m: int) -> HyperplaneSides:
    mi = minor_index(n, m)
    sides = []
    for s in range(len(mi.hyper)):
        row = tuple((e, int(mi.ext_index[s, e]), int(mi.ext_sign[s, e])) for e in range(m) if mi.ext_index[s, e] >= 0)
        sides.append(row)
    return HyperplaneSides(tuple(map(tuple, mi.hyper.tolist())), tuple(sides))


@dataclass(frozen=True)
class HyperplaneCounts:
    """Per (n−1)-set S: the side of every column, and how many lie strictly on each side (exact).

    ``sides[s, e]`` is the sign of det[B_S, b_e] (0 when e ∈ S or b_e lies in
    span B_S); ``spans[s]`` says whether S spans a hyperplane (some column is
    off it, which needs rank B_S = n−1); ``pos``/``neg`` count the columns on
    the + and − side.
    """

    sides: np.ndarray   # (H, m) int8
    spans: np.ndarray   # (H,) bool
    pos: np.ndarray
    neg: np.ndarray


def hyperplane_counts(signs: np.ndarray, n: int, m: int) -> HyperplaneCounts:
    """Exact side counts of every hyperplane spanned by n−1 columns, from the minor signs.

    >>> import numpy as np
    >>> hc = hyperplane_counts(np.array([1, -1, -1], dtype=np.int8), 2, 3)  # D12+, D13-, D23-
    >>> hc.pos.tolist(), hc.neg.tolist()        # tendon 2 alone on the − side of span{b1}, …
    ([1, 0, 2], [1, 2, 0])
    """
    mi = minor_index(n, m)
    signs = np.asarray(signs, dtype=np.int8)
    sides = signs[mi.ext_safe] * mi.ext_sign   # int8; ext_sign is 0 where e ∈ S
    pos = (sides > 0).sum(axis=1)
    neg = (sides < 0).sum(axis=1)
    return HyperplaneCounts(sides, (pos + neg) > 0, pos, neg)


def tolerance_of(hc: HyperplaneCounts) -> int:
    if not hc.spans.any():
        return -1          # rank B < n: every minor is zero
    return int(np.minimum(hc.pos, hc.neg)[hc.spans].min()) - 1


def fault_tolerance_from_signs(signs: np.ndarray, n: int, m: int) -> int:
    """Fault-tolerance level from the exact minor signs (−1 if not controllable).

    B is k-fault tolerant iff rank B = n and every hyperplane spanned by n−1
    columns has at least k+1 columns strictly on each side.

    Parameters
    ----------
    signs : the exact minor signs (lexicographic order, entries −1, 0, 1).
    n, m : joints and tendons.

    Returns
    -------
    int : the largest k such that B survives any k broken tendons; −1 when B is not controllable.

    Raises
    ------
    Nothing on purpose: the signs are trusted (compute them with :func:`synth.compute_minors`).

    Examples
    --------
    >>> import numpy as np
    >>> fault_tolerance_from_signs(np.array([1, 0, -1, 1, 0, 1], dtype=np.int8), 2, 4)  # ±e1, ±e2
    0
    """
    return tolerance_of(hyperplane_counts(signs, n, m))


def side_masks(hc: HyperplaneCounts, m: int) -> np.ndarray:
    """Bit masks (int64, or Python ints in an object array when m ≥ 63) of the one-side sets."""
    rows = np.flatnonzero(hc.spans)
    plus, minus = hc.sides[rows] > 0, hc.sides[rows] < 0
    both = np.concatenate([plus, minus])
    if m < 63:
        return np.unique(both.astype(np.int64) @ (np.int64(1) << np.arange(m, dtype=np.int64)))
    keys = {sum(1 << int(i) for i in np.flatnonzero(r)) for r in both}
    return np.array(sorted(keys), dtype=object)


def _set_of(key: int, m: int) -> tuple[int, ...]:
    return tuple(i for i in range(m) if (key >> i) & 1)


def _lex_sorted(keys: list[int], m: int) -> list[int]:
    """Bit masks of equal-size sets in the lexicographic order of their sorted tuples.

    For sets of one size, A comes first iff the smallest element of A △ B is in A, i.e.
    iff A's mask is larger with the bit order reversed.
    """
    if m >= 63 or len(keys) < 2:
        return sorted(keys, key=lambda k: _set_of(k, m))
    K = np.array(keys, dtype=np.int64)
    rev = np.zeros_like(K)
    for i in range(m):
        rev |= ((K >> i) & 1) << (m - 1 - i)
    return K[np.argsort(-rev, kind="stable")].tolist()


def fatal_from_counts(hc: HyperplaneCounts, m: int, all_minimal: bool, limit: int, masks=None):
    if not hc.spans.any():
        return [], True
    keys = [int(k) for k in (side_masks(hc, m) if masks is None else masks).tolist()]
    sizes = [k.bit_count() for k in keys]
    if not all_minimal:
        smallest = min(sizes)
        sets = _lex_sorted([k for k, s in zip(keys, sizes) if s == smallest], m)
        return [_set_of(k, m) for k in sets[:limit]], len(sets) <= limit
    # Size by size: two distinct sets of one size are never nested, so a set is minimal iff
    # no minimal set found among the smaller sizes lies inside it (tested in numpy blocks).
    by_size: dict[int, list[int]] = {}
    for k, sz in zip(keys, sizes):
        by_size.setdefault(sz, []).append(k)
    kept: list[int] = []
    for sz in sorted(by_size):
        group = _lex_sorted(by_size[sz], m)
        if kept and m < 63:
            K = np.array(kept, dtype=np.int64)
            G = np.array(group, dtype=np.int64)
            covered = np.zeros(len(G), dtype=bool)
            step = max(1, 2_000_000 // len(K))
            for a in range(0, len(G), step):
                g = G[a:a + step, None]
                covered[a:a + step] = ((g & K[None, :]) == K[None, :]).any(axis=1)
            new = [k for k, c in zip(group, covered.tolist()) if not c]
        else:
            new = [k for k in group if not any(t & k == t for t in kept)]
        kept.extend(new)
        if len(kept) > limit:
            break
    return [_set_of(k, m) for k in kept[:limit]], len(kept) <= limit


def fatal_sets(signs: np.ndarray, n: int, m: int, all_minimal: bool = False,
               limit: int = 1000) -> tuple[list[tuple[int, ...]], bool]:
    """Failure sets that destroy controllability (0-based tendon tuples).

    A failure set kills controllability iff it contains all columns strictly
    on one side of some hyperplane spanned by n−1 columns; so the minimal
    fatal sets are the minimal such one-side sets. By default all fatal sets
    of the smallest size (each is minimal; the size is the fault tolerance
    plus one). With ``all_minimal`` every inclusion-minimal one, in order of
    size, at most ``limit`` of them.

    Parameters
    ----------
    signs : the exact minor signs (lexicographic order, entries −1, 0, 1).
    n, m : joints and tendons.
    all_minimal : every inclusion-minimal fatal set instead of the smallest ones.
    limit : at most this many sets.

    Returns
    -------
    (sets, complete) : the fatal sets, and whether all of them are listed; no set when B
        itself is not controllable (the empty set is fatal).

    Raises
    ------
    Nothing on purpose: the signs are trusted (compute them with :func:`synth.compute_minors`).

    Examples
    --------
    >>> import numpy as np
    >>> fatal_sets(np.array([1, 0, -1, 1, 0, 1], dtype=np.int8), 2, 4)  # ±e1, ±e2
    ([(0,), (1,), (2,), (3,)], True)
    """
    hc = hyperplane_counts(signs, n, m)
    if tolerance_of(hc) < 0:
        return [], True
    return fatal_from_counts(hc, m, all_minimal, limit)
