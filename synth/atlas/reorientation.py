"""Reorientation classes of uniform chirotopes: the literature's unit of count, computed here.

A *reorientation* negates some tendons (columns): χ'(S) = (Π_{e∈S} r_e)·χ(S).
A matrix realising χ' gives one realising χ (negate those columns back), so
realisability is a property of the class under relabelling, global sign and
reorientation — the "isomorphism classes of uniform oriented matroids" of the
literature: rank 3 on 6, 7, 8, 9 elements: 4, 11, 135, 4382 classes (one,
Ringel's, not realisable, on 9); rank 4 on 8: 2628 (24 not realisable).

:func:`reorientation_classes` enumerates them with the SAT machinery of
:mod:`synth.search.enumerate`: every class contains *acyclic* members (no
circuit with all signs +: for each (n+1)-set T the signs (−1)^i χ(T∖t_i) are not
all one — a pair of clauses per T) and *totally cyclic* ones (controllable: the
exact criterion with 0 faults). The solver enumerates whichever kind a class
has fewer of (topes of the matroid or of its dual), with the lex-leader
constraints of the orbit method; for each pattern it returns, every
reorientation of that kind is mapped to the lex-leader members of its
relabelling class (:meth:`synth.signs.symmetry.SymmetryGroup.analyse`), and all
of them are blocked — so one solver call per reorientation class, and each
call costs one orbit analysis per member class.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations, product
from math import comb

import numpy as np

from synth.errors import InputError
from synth.signs.combinatorics import minor_index


@dataclass(frozen=True)
class ReorientationClasses:
    """Representatives (sign vectors), the number of relabelling classes each contains, and how found."""

    dof: int
    tendons: int
    kind: str                      # "acyclic" | "totally cyclic"
    representatives: list
    members: list                  # relabelling-and-sign classes of that kind in each reorientation class
    complete: bool
    elapsed: float
    solver_calls: int


def _tope_count(r: int, m: int) -> int:
    """Topes of a uniform oriented matroid of rank r on m elements: 2 Σ_{i<r} C(m−1, i)."""
    return 2 * sum(comb(m - 1, i) for i in range(r))


@lru_cache(maxsize=16)
def reorientation_signs(n: int, m: int) -> np.ndarray:
    """(2^(m−1), C(m,n)) int8: Π_{e∈S} r_e for every reorientation r with r_1 = +1 (the rest are ∓ these)."""
    mi = minor_index(n, m)
    R = np.array([(1,) + r for r in product((1, -1), repeat=m - 1)], dtype=np.int8)
    out = np.prod(R[:, mi.sets], axis=2).astype(np.int8)
    out.setflags(write=False)       # cached: shared by every caller
    return out


@lru_cache(maxsize=16)
def _circuit_index(n: int, m: int) -> np.ndarray:
    """(C(m, n+1), n+1): positions of the minors T∖t_i for every (n+1)-set T."""
    mi = minor_index(n, m)
    return np.array([[mi.position(T[:i] + T[i + 1:]) for i in range(n + 1)]
                     for T in combinations(range(m), n + 1)], dtype=np.int64)


def acyclic_mask(Y: np.ndarray, n: int, m: int) -> np.ndarray:
    """Rows of Y (uniform sign vectors) with no positive circuit: for no (n+1)-set T are the signs
    (−1)^i χ(T∖t_i) all equal."""
    idx = _circuit_index(n, m)
    alt = np.where(np.arange(n + 1) % 2 == 0, 1, -1).astype(np.int8)
    c = np.asarray(Y, dtype=np.int8)[:, idx] * alt            # (rows, C(m, n+1), n+1)
    return ~((c > 0).all(axis=2) | (c < 0).all(axis=2)).any(axis=1)


def totally_cyclic_mask(Y: np.ndarray, n: int, m: int) -> np.ndarray:
    """Rows of Y whose every hyperplane has tendons strictly on both sides (controllable)."""
    mi = minor_index(n, m)
    sides = Y[:, mi.ext_safe] * mi.ext_sign[None]
    return ((sides > 0).any(axis=2) & (sides < 0).any(axis=2)).all(axis=1)


def _encoding(n: int, m: int, kind: str):
    from synth.search import Encoding, encode_exact
    if kind == "totally cyclic":
        return encode_exact(n, m, 0)
    enc = encode_exact(n, m, 0)
    enc.cards = []                         # no hyperplane counts: acyclic instead
    mi = minor_index(n, m)
    for T in combinations(range(m), n + 1):
        lits = []
        for i in range(n + 1):
            v = enc.var(T[:i] + T[i + 1:])
            lits.append(v if i % 2 == 0 else -v)     # literal "circuit sign at t_i is +"
        enc.clauses.append([-l for l in lits])       # not all +
        enc.clauses.append(list(lits))               # not all −
    assert isinstance(enc, Encoding) and mi.size == len(enc.variables)
    return enc


def reorientation_classes(n: int, m: int, kind: str = "auto", time_limit: float | None = None,
                          progress=None) -> ReorientationClasses:
    """One representative per class of uniform chirotopes up to relabelling, global sign and reorientation.

    ``kind``: the members the solver enumerates, ``"acyclic"``, ``"totally cyclic"`` or ``"auto"``
    (whichever a class has fewer of). Needs the orbit tables (m ≤ 9).

    Examples
    --------
    >>> len(reorientation_classes(3, 6).representatives)     # simple arrangements of 6 pseudolines
    4
    """
    from synth.search import add_symmetry_breaking, make_backend
    from synth.signs.symmetry import MAX_TABULATED_TENDONS, symmetry_group
    t0 = time.monotonic()
    if not (2 <= n < m <= MAX_TABULATED_TENDONS):
        raise InputError(f"reorientation_classes: need 2 <= n < m <= {MAX_TABULATED_TENDONS}, got n={n}, m={m}")
    if kind == "auto":
        kind = "acyclic" if _tope_count(n, m) <= _tope_count(m - n, m) else "totally cyclic"
    if kind not in ("acyclic", "totally cyclic"):
        raise InputError(f"kind: expected 'acyclic', 'totally cyclic' or 'auto', got {kind!r}")
    mask = acyclic_mask if kind == "acyclic" else totally_cyclic_mask
    enc = _encoding(n, m, kind)
    add_symmetry_breaking(enc, n, m)
    be = make_backend(enc, "sat")
    G = symmetry_group(n, m)
    F = reorientation_signs(n, m)
    deadline = None if time_limit is None else t0 + time_limit
    reps, members, calls, complete = [], [], 0, False
    try:
        while True:
            calls += 1
            x = be.solve(deadline)
            if x is None:
                break
            if x is False:
                complete = True
                break
            Y = np.unique(F * x[None, :], axis=0)
            Y = Y[mask(Y, n, m)]
            seen = set()
            for y in Y:
                got = G.analyse(y, deadline=deadline)
                if got is None:
                    break
                canon, _, mem = got
                k = canon.tobytes()
                if k in seen:
                    continue
                seen.add(k)
                for z in mem:
                    be.block(z)
            else:
                reps.append(x)
                members.append(len(seen))
                if progress:
                    progress(len(reps), time.monotonic() - t0)
                continue
            break                                  # the deadline passed inside an orbit analysis
    finally:
        be.close()
    return ReorientationClasses(n, m, kind, reps, members, complete, time.monotonic() - t0, calls)


def reorientation_key(x, n: int, m: int, kind: str = "acyclic") -> bytes:
    """Canonical form of the class of ``x`` under relabelling, global sign and reorientation.

    The smallest relabelling-canonical form among the reorientations of x of the given kind (every
    class has members of both kinds): two uniform sign vectors are in one reorientation class iff
    their keys are equal.
    """
    from synth.signs.symmetry import symmetry_group
    mask = acyclic_mask if kind == "acyclic" else totally_cyclic_mask
    x = np.asarray(x, dtype=np.int8)
    Y = np.unique(reorientation_signs(n, m) * x[None, :], axis=0)
    Y = Y[mask(Y, n, m)]
    G = symmetry_group(n, m)
    return min(G.canonical(y).tobytes() for y in Y)
