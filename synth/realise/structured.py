"""Structured starts for the global search: designs with few free parameters and entries on the box.

The strongest designs found by long global searches are not generic points of the box
|b_ij| ≤ r_max. At (4, 8, 1) the optimum (fault-tolerant capacity 1 with |b_ij| ≤ 1,
tensions in [0, 1]) is a ±1 matrix — four non-constant rows of the Sylvester–Hadamard
matrix of order 8 — whose rows sum to zero (ξ = (1, …, 1) is a positive null vector) and
some of whose minors are zero; at (3, 7, 1) the best design (0.9116) is mapped to itself by
a cyclic permutation of the joints with sign changes combined with a renumbering of the
tendons of order 3, (1 4 2)(3 7 5)(6). This module generates candidates of such kinds, as
float matrices in units of r_max (entries in [−1, 1]):

* :func:`hadamard_starts` — rows of a Sylvester–Hadamard matrix other than the constant
  one, the first m columns;
* :func:`vertex_pool` — random vertices of the box (every entry ±1) whose rows are
  balanced (as many + as − entries, up to one), so that ξ = 1 is nearly or exactly a null
  vector; a routing mask's zeros and sides are imposed;
* :func:`cyclic_pool` — cyclic designs: row i is the ±1 sequence a shifted by i·step
  positions and multiplied by s_i = ±1, i.e. matrices invariant under the tendon
  renumbering j ↦ j + step combined with a permutation and sign changes of the joints;
* :func:`chebyshev_starts` — the reoriented alternating (moment-curve) start of
  :func:`synth.realise.cyclic_start`, and its projection onto the faces of the box.

:func:`batched_capacity` ranks many candidates at once (vectorised numpy, memory-bounded
chunks) by the same fault-tolerant capacity the realiser optimises; :func:`screen` keeps the
best distinct ones. Everything is deterministic for a seed. None of this decides anything
a user is told: the global search polishes these matrices and the exact analysis checks
the result.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synth.signs.combinatorics import minor_index

#: Float elements (matrices × hyperplanes × tendons) per chunk of :func:`batched_capacity`:
#: about 8 bytes each for a handful of arrays, i.e. some tens of MB at most.
CHUNK_ELEMENTS = 1_500_000


@dataclass(frozen=True)
class Candidate:
    """One start matrix (units of r_max) with its screening figure and where it came from."""

    matrix: np.ndarray          # (n, m) float, entries in [−1, 1]
    score: float                # float fault-tolerant capacity (units r_max = t_max = 1)
    source: str                 # "hadamard", "vertex", "cyclic", "chebyshev", "random"


def batched_capacity(Bs: np.ndarray, faults: int, t_min: float = 0.0, t_max: float = 1.0) -> np.ndarray:
    """Fault-tolerant capacity (float) of many matrices at once, ``Bs`` of shape (P, n, m).

    For every (n−1)-set S with cofactor normal u_S ≠ 0 and side s = ±1 the support value
    after the worst ≤ f failures is Σ_j max(t_max·x_j, t_min·x_j) minus the f largest
    t_max·x_j > 0, x_j = s·u_S·b_j/‖u_S‖ (a broken tendon on the far side would only raise
    it); the capacity is the smallest such value. Same formula as
    :func:`synth.realise.fault_tolerant_capacity_fast` (the tests compare them); a
    ranking only — reported figures come from :func:`synth.analysis.capacity.capacity_profile`.
    """
    Bs = np.asarray(Bs, dtype=float)
    P, n, m = Bs.shape
    if P == 0:
        return np.zeros(0)
    mi = minor_index(n, m)
    hyper = mi.hyper
    H = len(hyper)
    inS = np.zeros((H, m), dtype=bool)
    if n > 1:
        inS[np.repeat(np.arange(H), n - 1), hyper.ravel()] = True
    step = max(1, CHUNK_ELEMENTS // max(1, H * m))
    out = np.empty(P)
    idx = np.arange(n)
    for a in range(0, P, step):
        B = Bs[a:a + step]
        k = len(B)
        if n > 1:
            sub = np.transpose(B[:, :, hyper], (0, 2, 1, 3))          # (k, H, n, n−1)
            u = np.empty((k, H, n))
            for i in range(n):
                u[:, :, i] = ((-1) ** (i + n - 1)) * np.linalg.det(sub[:, :, idx != i, :])
        else:
            u = np.ones((k, H, 1))
        nu = np.linalg.norm(u, axis=2)
        scale = np.abs(B).reshape(k, -1).max(axis=1)
        ok = nu > 1e-12 * np.maximum(scale, 1e-300)[:, None] ** (n - 1)
        q = np.einsum("phi,pim->phm", u, B) / np.where(ok, nu, 1.0)[:, :, None]
        q[:, inS] = 0.0
        best = np.full(k, np.inf)
        for s in (1.0, -1.0):
            v = s * q
            h = np.where(v > 0, t_max * v, t_min * v).sum(axis=2)
            if faults:
                pos = np.where(v > 0, t_max * v, 0.0)
                f = min(faults, m)
                h = h - (-np.partition(-pos, f - 1, axis=2)[:, :, :f]).sum(axis=2)
            h = np.where(ok, h, np.inf)
            best = np.minimum(best, h.min(axis=1))
        out[a:a + step] = best
    return out


# ------------------------------------------------------------------ generators
def _apply_mask(X: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """Impose a routing mask on ±1 matrices (k, n, m): '0' entries 0, '+'/'−' entries +1/−1."""
    if mask is None:
        return X
    X = X.copy()
    X[:, mask == "0"] = 0.0
    X[:, mask == "+"] = 1.0
    X[:, mask == "-"] = -1.0
    return X


def sylvester(order: int) -> np.ndarray:
    """The Sylvester–Hadamard matrix of ``order`` (a power of two), entries ±1.

    >>> H = sylvester(4); bool((H @ H.T == 4 * np.eye(4)).all())
    True
    """
    if order < 1 or order & (order - 1):
        raise ValueError(f"sylvester: order must be a power of two, got {order}")
    H = np.ones((1, 1))
    while len(H) < order:
        H = np.block([[H, H], [H, -H]])
    return H


def hadamard_starts(n: int, m: int, mask: np.ndarray | None = None) -> np.ndarray:
    """Rows 1..n (not the constant row 0) of the Sylvester–Hadamard matrix of the least order
    2^k ≥ m, first m columns; for m = 2^k the rows sum to zero (ξ = 1 is a null vector) and
    are orthogonal. A second variant takes rows 2^k − n … 2^k − 1. Shape (k, n, m)."""
    order = 1
    while order < max(m, n + 1):
        order *= 2
    H = sylvester(order)
    out = [H[1:n + 1, :m]]
    if order - n > 1:
        out.append(H[order - n:, :m])
    return _apply_mask(np.array(out), mask)


def vertex_pool(n: int, m: int, count: int, rng: np.random.Generator,
                mask: np.ndarray | None = None) -> np.ndarray:
    """``count`` random ±1 matrices with balanced rows (⌊m/2⌋ or ⌈m/2⌉ entries +1), (count, n, m)."""
    base = np.where(np.arange(m) < m // 2, 1.0, -1.0)
    X = np.empty((count, n, m))
    for i in range(n):
        keys = rng.random((count, m))
        X[:, i, :] = base[np.argsort(keys, axis=1)]
    if m % 2:
        flip = rng.random((count, n, 1)) < 0.5
        X = np.where(flip, -X, X)
    return _apply_mask(X, mask)


def cyclic_pool(n: int, m: int, count: int, rng: np.random.Generator,
                mask: np.ndarray | None = None) -> np.ndarray:
    """``count`` cyclic designs (count, n, m): B[i, j] = s_i·a[(j + i·step) mod m] with a a
    balanced ±1 sequence, step in 1..m−1 and row signs s_i = ±1, all drawn at random."""
    base = np.where(np.arange(m) < m // 2, 1.0, -1.0)
    A = base[np.argsort(rng.random((count, m)), axis=1)]
    if m % 2:
        A = np.where(rng.random((count, 1)) < 0.5, -A, A)
    steps = rng.integers(1, m, size=count)
    signs = np.where(rng.random((count, n)) < 0.5, -1.0, 1.0)
    signs[:, 0] = 1.0
    j = np.arange(m)
    X = np.empty((count, n, m))
    for i in range(n):
        cols = (j[None, :] + i * steps[:, None]) % m
        X[:, i, :] = signs[:, i:i + 1] * np.take_along_axis(A, cols, axis=1)
    return _apply_mask(X, mask)


def chebyshev_starts(n: int, m: int, r_min: float = 0.0) -> np.ndarray:
    """The moment-curve start (maximally fault tolerant, every minor nonzero) and its
    projection onto the faces of the box (each entry replaced by its sign), (2, n, m)."""
    from synth.realise import cyclic_start

    C = cyclic_start(n, m, r_min)
    F = np.where(C >= 0, 1.0, -1.0)
    return np.array([C, F])


def alternating_starts(n: int, m: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` random matrices with the alternating chirotope (maximally fault tolerant), (count, n, m).

    Column j is (−1)^j·c_j·T·(1, cos θ_j, …, cos (n−1)θ_j) with random decreasing θ_j in
    (0, π), random positive column scales c_j and a random T with det T > 0: points in
    order on the moment curve keep the alternating minor signs whatever their spacing, a
    positive column scale keeps every sign, and so does T. So every start already has at
    least ⌊(m−n−1)/2⌋ + 1 tendons strictly on each side of each hyperplane (the most
    possible); scaled to max |b_ij| = 1.
    """
    out = np.empty((count, n, m))
    k = np.arange(n)
    for c in range(count):
        theta = np.sort(rng.uniform(0.0, np.pi, m))[::-1]
        C = np.cos(np.outer(k, theta)) * ((-1.0) ** np.arange(m))[None, :]
        T = np.eye(n) + 0.6 * rng.normal(size=(n, n))
        if np.linalg.det(T) < 0:
            T[0] = -T[0]
        B = (T @ C) * rng.uniform(0.5, 1.0, m)[None, :]
        out[c] = B / np.abs(B).max()
    return out


# ------------------------------------------------------------------ screening
def screen(candidates: np.ndarray, sources: list[str], faults: int, t_min: float, t_max: float,
           keep: int) -> list[Candidate]:
    """The ``keep`` best candidates by :func:`batched_capacity`, distinct values only (two
    candidates with the same figure to 1e-9 are most often the same design renumbered), best
    first; ties keep the earlier candidate (deterministic)."""
    if not len(candidates):
        return []
    vals = batched_capacity(candidates, faults, t_min, t_max)
    vals = np.where(np.isfinite(vals), vals, -np.inf)
    order = np.argsort(-vals, kind="stable")
    out: list[Candidate] = []
    seen: list[float] = []
    for k in order.tolist():
        v = float(vals[k])
        if not np.isfinite(v):          # no (n−1) columns span a hyperplane: rank-deficient, not a start
            break
        if any(abs(v - w) <= 1e-9 * max(1.0, abs(w)) for w in seen):
            continue
        seen.append(v)
        out.append(Candidate(np.array(candidates[k]), v, sources[k]))
        if len(out) >= keep:
            break
    return out
