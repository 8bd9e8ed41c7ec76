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
* :func:`frame_pool` — balanced tight frames pushed onto the box (orthogonal rows of equal
  norm summing to zero, about 0.6 of the entries on the radius limit): the kind of matrix the
  long searches end at past (6, 13);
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


def batched_capacity(Bs: np.ndarray, faults: int, t_min: float = 0.0, t_max: float = 1.0,
                     soft: float | None = None):
    """Fault-tolerant capacity (float) of many matrices at once, ``Bs`` of shape (P, n, m).

    For every (n−1)-set S with cofactor normal u_S ≠ 0 and side s = ±1 the support value
    after the worst ≤ f failures is Σ_j max(t_max·x_j, t_min·x_j) minus the f largest
    t_max·x_j > 0, x_j = s·u_S·b_j/‖u_S‖ (a broken tendon on the far side would only raise
    it); the capacity is the smallest such value. Same formula as
    :func:`synth.realise.fault_tolerant_capacity_fast` (the tests compare them); a
    ranking only — reported figures come from :func:`synth.analysis.capacity.capacity_profile`.

    With ``soft`` (a fraction in (0, 1]) it returns ``(capacity, low_mean)``, ``low_mean`` the
    mean of the lowest ``soft`` share of the support values (degenerate hyperplanes left out,
    inf when every one is degenerate): a tie-break between candidates of equal capacity — box
    vertices often tie — that prefers fewer and less tight facets.
    """
    Bs = np.asarray(Bs, dtype=float)
    P, n, m = Bs.shape
    if P == 0:
        return np.zeros(0) if soft is None else (np.zeros(0), np.zeros(0))
    mi = minor_index(n, m)
    hyper = mi.hyper
    H = len(hyper)
    inS = np.zeros((H, m), dtype=bool)
    if n > 1:
        inS[np.repeat(np.arange(H), n - 1), hyper.ravel()] = True
    step = max(1, CHUNK_ELEMENTS // max(1, H * m))
    out = np.empty(P)
    low = np.empty(P)
    K = 1 if soft is None else max(1, min(2 * H, int(np.ceil(soft * 2 * H))))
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
        both = []
        for s in (1.0, -1.0):
            v = s * q
            h = np.where(v > 0, t_max * v, t_min * v).sum(axis=2)
            if faults:
                pos = np.where(v > 0, t_max * v, 0.0)
                f = min(faults, m)
                h = h - (-np.partition(-pos, f - 1, axis=2)[:, :, :f]).sum(axis=2)
            h = np.where(ok, h, np.inf)
            best = np.minimum(best, h.min(axis=1))
            if soft is not None:
                both.append(h)
        out[a:a + step] = best
        if soft is not None:
            hh = np.concatenate(both, axis=1)
            lowest = np.partition(hh, K - 1, axis=1)[:, :K]
            fin = np.isfinite(lowest)
            with np.errstate(invalid="ignore"):
                low[a:a + step] = np.where(fin.any(axis=1), np.where(fin, lowest, 0.0).sum(axis=1)
                                           / np.maximum(1, fin.sum(axis=1)), np.inf)
    return out if soft is None else (out, low)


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


def frame_pool(n: int, m: int, count: int, rng: np.random.Generator, mask: np.ndarray | None = None,
               saturate: float = 0.6, iters: int = 30) -> np.ndarray:
    """``count`` balanced tight frames pushed onto the faces of the box, (count, n, m).

    The strongest designs found at (6, 13, 1) (CMA-ES restarts, then polished) have rows that sum
    to about zero, are nearly orthogonal and of nearly equal norm (B·Bᵀ ≈ c·I: the columns form a
    tight frame whose sum is zero), columns of similar norm, and about half their entries on the
    radius limit; the Sylvester–Hadamard rows of (4, 8, 1) are the exact case (±1 entries, B·Bᵀ =
    8·I, B·1 = 0). These starts are found by alternating projections from a random Gaussian
    matrix: subtract each row's mean (ξ = 1 a null vector), scale the columns to equal norm,
    replace B by the nearest matrix with orthonormal rows (U·Vᵀ of its SVD), scale so that a
    ``saturate`` share of the entries reaches |b| ≥ 1 and clip to the box — ``iters`` times. A
    routing mask's zeros and sides are imposed at every round."""
    X = rng.normal(size=(count, n, m))
    if mask is not None:
        zero, pos, neg = (mask == "0"), (mask == "+"), (mask == "-")
    for _ in range(max(1, iters)):
        X = X - X.mean(axis=2, keepdims=True)
        X = X / np.maximum(np.linalg.norm(X, axis=1, keepdims=True), 1e-300)
        U, _, Vt = np.linalg.svd(X, full_matrices=False)
        X = U @ Vt
        q = np.quantile(np.abs(X).reshape(count, -1), 1.0 - saturate, axis=1)
        X = np.clip(X / np.maximum(q, 1e-300)[:, None, None], -1.0, 1.0)
        if mask is not None:
            X[:, zero] = 0.0
            X[:, pos] = np.abs(X[:, pos])
            X[:, neg] = -np.abs(X[:, neg])
    return X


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
           keep: int, deadline: float | None = None, stats: dict | None = None) -> list[Candidate]:
    """The ``keep`` best candidates by :func:`batched_capacity`, distinct values only (two
    candidates with the same figure to 1e-9 are most often the same design renumbered), best
    first; ties keep the earlier candidate (deterministic).

    With a ``deadline`` (a :func:`time.monotonic` value) the candidates are screened in order, a
    chunk at a time, and the screening stops at the first chunk boundary past it (the first
    chunk is always screened): at (8, 24) one candidate costs seconds. The candidates left
    unscreened are not kept. ``stats``, if given, receives ``screened`` (candidates evaluated)
    and ``seconds``."""
    import time

    if not len(candidates):
        return []
    t0 = time.monotonic()
    if deadline is None:
        vals = batched_capacity(candidates, faults, t_min, t_max)
        done = len(candidates)
    else:
        n, m = candidates.shape[1:]
        step = max(1, CHUNK_ELEMENTS // max(1, len(minor_index(n, m).hyper) * m))
        vals = np.full(len(candidates), -np.inf)
        done = 0
        for a in range(0, len(candidates), step):
            if a and time.monotonic() >= deadline:
                break
            vals[a:a + step] = batched_capacity(candidates[a:a + step], faults, t_min, t_max)
            done = min(len(candidates), a + step)
    if stats is not None:
        stats.update(screened=done, seconds=time.monotonic() - t0)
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


# ------------------------------------------------------------------ group-invariant designs
# A signed tendon-and-joint symmetry g acts on an n × m matrix by (g·B)[i, c(j)] = s_i·B[p(i), j]:
# a signed permutation (p, s) of the joints together with a renumbering c of the tendons. The
# fault-tolerant capacity and the box |b_ij| ≤ r_max are invariant under every such g, so for a
# finite group G of them the G-invariant matrices (g·B = B for all g) form a subspace with few
# free parameters — one per orbit of G on the entries, entries of an orbit equal up to sign, an
# orbit that meets itself with both signs forced to zero — and the optimum is often there
# ((5, 10, 1): a Klein four-group of order 4 with 13 parameters holds a design above what
# CMA-ES restarts reach in 200 s). Groups are represented by their action on entry indices.
@dataclass(frozen=True)
class EntryGroup:
    """A finite group acting on n × m matrices by signed entry permutations.

    ``src`` (|G|, n·m): entry k of g·B is ``sign[g, k]·B.flat[src[g, k]]``. ``orbit`` (n·m): the
    parameter of each entry in the invariant subspace (−1: forced zero), ``orbit_sign`` its sign,
    ``params`` the dimension of the subspace."""

    n: int
    m: int
    src: np.ndarray
    sign: np.ndarray
    orbit: np.ndarray
    orbit_sign: np.ndarray
    params: int
    label: str = ""

    @property
    def order(self) -> int:
        return len(self.src)

    def apply(self, B: np.ndarray) -> np.ndarray:
        """All g·B for g in G, shape (|G|, n, m)."""
        flat = np.asarray(B, float).reshape(-1)
        return (self.sign * flat[self.src]).reshape(-1, self.n, self.m)

    def matrices(self, C: np.ndarray) -> np.ndarray:
        """Invariant matrices from parameters C (k, params): entry = orbit_sign · C[orbit]."""
        C = np.atleast_2d(np.asarray(C, float))
        X = np.zeros((len(C), self.n * self.m))
        ok = self.orbit >= 0
        X[:, ok] = C[:, self.orbit[ok]] * self.orbit_sign[ok]
        return X.reshape(-1, self.n, self.m)


def generator(n: int, m: int, rows: np.ndarray, signs: np.ndarray, cols: np.ndarray):
    """(src, sign) arrays of the symmetry (g·B)[i, cols[j]] = signs[i]·B[rows[i], j]."""
    src = np.empty((n, m), dtype=np.int64)
    sg = np.empty((n, m))
    j = np.arange(m)
    for i in range(n):
        src[i, cols] = rows[i] * m + j
        sg[i, :] = signs[i]
    return src.reshape(-1), sg.reshape(-1)


def entry_group(n: int, m: int, gens, label: str = "", max_order: int = 64) -> EntryGroup | None:
    """The group generated by ``gens`` (a list of (src, sign) pairs from :func:`generator`) and its
    entry orbits; None if it has more than ``max_order`` elements."""
    N = n * m
    ident = (np.arange(N), np.ones(N))
    elems = {tuple(ident[0].tolist()) + tuple(ident[1].tolist()): ident}
    frontier = [ident]
    while frontier:
        new = []
        for a_src, a_sg in frontier:
            for g_src, g_sg in gens:
                # (g·(a·B))[k] = g_sg[k]·(a·B)[g_src[k]] = g_sg[k]·a_sg[g_src[k]]·B[a_src[g_src[k]]]
                c_src, c_sg = a_src[g_src], g_sg * a_sg[g_src]
                key = tuple(c_src.tolist()) + tuple(c_sg.tolist())
                if key not in elems:
                    elems[key] = (c_src, c_sg)
                    new.append((c_src, c_sg))
                    if len(elems) > max_order:
                        return None
        frontier = new
    src = np.array([e[0] for e in elems.values()])
    sign = np.array([e[1] for e in elems.values()])
    # invariant B: B[k] = sign[g, k]·B[src[g, k]] for every g, so the orbit of entry e is
    # {src[g, e]} with B[src[g, e]] = sign[g, e]·B[e]; both signs on one entry force the orbit to 0
    orbit = np.full(N, -2, dtype=np.int64)
    osign = np.zeros(N)
    k = 0
    for e in range(N):
        if orbit[e] != -2:
            continue
        members: dict[int, float] = {}
        zero = False
        for g in range(len(src)):
            q, s = int(src[g, e]), float(sign[g, e])
            if members.get(q, s) != s:
                zero = True
            members[q] = s
        for q, s in members.items():
            orbit[q] = -1 if zero else k
            osign[q] = 0.0 if zero else s
        k += 0 if zero else 1
    return EntryGroup(n, m, src, sign, orbit, osign, k, label)


def _klein_action(size: int, rng: np.random.Generator, signed: bool, regular: bool = False):
    """A random action of the Klein four-group V = {1, a, b, ab} on ``size`` points, as the
    (perm, sign) of a and of b: points fall into regular orbits of 4, orbits of 2 (stabilised by
    a, b or ab, on which the stabiliser acts by one sign ε when ``signed``) and fixed points (on
    which a and b act by independent signs when ``signed``). Every signed action of V by signed
    permutations is conjugate to one of these. ``regular``: as many regular orbits as fit, then
    pairs, then at most one fixed point (the tendons of the (5, 10, 1) design above)."""
    pa, pb = np.arange(size), np.arange(size)
    sa, sb = np.ones(size), np.ones(size)
    pts = rng.permutation(size)
    kinds = np.zeros(size, dtype=np.int64) if regular else rng.integers(0, 3, size)   # 0 regular, 1 pair, 2 fixed
    i = 0
    while i < size:
        left = size - i
        want = kinds[i]
        if want == 0 and left >= 4:
            x, y, z, w = pts[i:i + 4]          # x, ax, bx, abx
            pa[[x, y, z, w]] = [y, x, w, z]
            pb[[x, y, z, w]] = [z, w, x, y]
            i += 4
        elif want <= 1 and left >= 2:
            x, y = pts[i:i + 2]
            stab = int(rng.integers(0, 3))     # 0: a fixes, b swaps; 1: b fixes, a swaps; 2: ab fixes
            eps = float(rng.choice((-1.0, 1.0))) if signed else 1.0
            if stab == 0:
                pb[[x, y]] = [y, x]
                sa[[x, y]] = eps
            elif stab == 1:
                pa[[x, y]] = [y, x]
                sb[[x, y]] = eps
            else:
                pa[[x, y]] = [y, x]
                pb[[x, y]] = [y, x]
                sb[[x, y]] = eps
            i += 2
        else:
            x = pts[i]
            if signed:
                sa[x] = float(rng.choice((-1.0, 1.0)))
                sb[x] = float(rng.choice((-1.0, 1.0)))
            i += 1
    return (pa, sa), (pb, sb)


def _involution_action(size: int, rng: np.random.Generator, signed: bool):
    """A random signed involution on ``size`` points: random disjoint swaps (most points paired)
    and, when ``signed``, random signs on the fixed points (a swap's signs are conjugate to +)."""
    p, s = np.arange(size), np.ones(size)
    pts = rng.permutation(size)
    pairs = int(rng.integers(max(0, size // 2 - 1), size // 2 + 1)) if not signed else int(rng.integers(0, size // 2 + 1))
    for t in range(pairs):
        x, y = pts[2 * t], pts[2 * t + 1]
        p[[x, y]] = [y, x]
    if signed:
        fixed = pts[2 * pairs:]
        s[fixed] = np.where(rng.random(len(fixed)) < 0.5, -1.0, 1.0)
    return p, s


def _inverse(p: np.ndarray) -> np.ndarray:
    q = np.empty_like(p)
    q[p] = np.arange(len(p))
    return q


def random_groups(n: int, m: int, count: int, rng: np.random.Generator, max_params: int | None = None) -> list[EntryGroup]:
    """``count`` random groups of signed joint-and-tendon symmetries: Klein four-groups (a random
    signed action on the joints, a random action on the tendons, :func:`_klein_action`) and,
    for every fourth, a single involution; groups whose invariant matrices have a zero row, a
    zero column or more than ``max_params`` parameters are skipped (at most 20·count draws)."""
    out: list[EntryGroup] = []
    for t in range(20 * count):
        if len(out) >= count:
            break
        if t % 4 == 3:
            (pr, sr), pc = _involution_action(n, rng, True), _involution_action(m, rng, False)[0]
            gens = [generator(n, m, _inverse(pr), sr, pc)]
            label = "involution"
        else:
            (ra, sa), (rb, sb) = _klein_action(n, rng, True)
            (ca, _), (cb, _) = _klein_action(m, rng, False, regular=t % 2 == 0)
            gens = [generator(n, m, _inverse(ra), sa, ca), generator(n, m, _inverse(rb), sb, cb)]
            label = "klein"
        G = entry_group(n, m, gens, label)
        if G is None or G.order < 2 or G.params == 0:
            continue
        zero = (G.orbit < 0).reshape(n, m)
        if zero.all(axis=1).any() or zero.all(axis=0).any():
            continue
        if max_params is not None and G.params > max_params:
            continue
        out.append(G)
    return out


def invariant_pool(n: int, m: int, groups: list[EntryGroup], per_group: int, rng: np.random.Generator,
                   mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Box vertices of each group's invariant subspace (every free entry ±1, forced zeros 0):
    all 2^k when that is at most ``per_group``, else ``per_group`` random ones. Returns the
    matrices (K, n, m) and the index of each one's group (K,)."""
    mats, which = [], []
    for gi, G in enumerate(groups):
        k = G.params
        if 2 ** k <= per_group:
            C = ((np.arange(2 ** k)[:, None] >> np.arange(k)[None, :]) & 1) * 2.0 - 1.0
        else:
            C = np.where(rng.random((per_group, k)) < 0.5, -1.0, 1.0)
        mats.append(_apply_mask(G.matrices(C), mask))
        which.append(np.full(len(C), gi))
    if not mats:
        return np.zeros((0, n, m)), np.zeros(0, dtype=np.int64)
    return np.concatenate(mats), np.concatenate(which)


# Klein four-group types, up to conjugacy: V = {1, a, b, ab} acting on the joints by signed
# permutations and on the tendons by permutations. The three non-identity elements are written
# 0 = a, 1 = b, 2 = ab. Joint orbits: a fixed joint with a character (χ_a, χ_b, χ_ab = χ_a·χ_b),
# a pair stabilised by one element e (which acts on it by a sign ε, the other two swap it), or a
# regular orbit of four; tendon orbits: regular (four), a pair stabilised by e, or a fixed tendon.
# Renumbering tendons and signed renumbering of joints preserve the capacity and the box, so one
# concrete action per type is enough, and automorphisms of V (permutations of a, b, ab) identify
# types further.
_CHARS = ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))
_JOINT_KINDS = ([("fix", c) for c in _CHARS] + [("pair", (e, eps)) for e in range(3) for eps in (1, -1)]
                + [("reg", ())])
_KIND_SIZE = {"fix": 1, "pair": 2, "reg": 4}


def _multisets(kinds, total):
    """Multisets of ``kinds`` (name, data) whose sizes add up to ``total`` (sorted tuples)."""
    from itertools import combinations_with_replacement

    out = []
    sizes = [_KIND_SIZE[k[0]] for k in kinds]
    for r in range(total // 4, total + 1):
        for combo in combinations_with_replacement(range(len(kinds)), r):
            if sum(sizes[i] for i in combo) == total:
                out.append(tuple(kinds[i] for i in combo))
    return out


def _tendon_types(m: int):
    """Tendon actions: as many regular orbits as fit (and one fewer), the rest pairs (each
    stabilised by a, b or ab) and at most one fixed tendon."""
    out = []
    for r in (m // 4, m // 4 - 1):
        if r < 0:
            continue
        rest = m - 4 * r
        pairs, fixed = rest // 2, rest % 2
        from itertools import combinations_with_replacement

        for stabs in combinations_with_replacement(range(3), pairs):
            out.append(tuple([("reg", ())] * r + [("pair", (e,)) for e in stabs] + [("fix", ())] * fixed))
    return out


def _permute_type(kinds, perm):
    """A type with the non-identity elements renamed by ``perm`` (an automorphism of V)."""
    out = []
    for name, data in kinds:
        if name == "fix" and len(data) == 3:
            c = [0, 0, 0]
            for e in range(3):
                c[perm[e]] = data[e]
            out.append((name, tuple(c)))
        elif name == "pair":
            out.append((name, (perm[data[0]],) + tuple(data[1:])))
        else:
            out.append((name, data))
    return tuple(sorted(out))


def klein_types(n: int, m: int, limit: int | None = None) -> list[tuple]:
    """The (joint type, tendon type) pairs of Klein four-group actions (module comment above), one
    per orbit of Aut(V), in a fixed order (the most regular tendon actions first); the first
    ``limit`` of them (all when None). Joint types without a regular orbit or pair are products
    of sign changes (no joint is moved)."""
    from itertools import permutations

    seen, out = set(), []
    joint = _multisets(_JOINT_KINDS, n)
    for tt in _tendon_types(m):
        for jt in joint:
            if limit is not None and len(out) >= limit:
                return out
            key = min((_permute_type(jt, p), _permute_type(tt, p)) for p in permutations(range(3)))
            if key not in seen:
                seen.add(key)
                out.append(key)
    return out


def klein_group(n: int, m: int, joint_type, tendon_type) -> EntryGroup | None:
    """The Klein four-group of a type from :func:`klein_types`, acting on consecutive joints and
    tendons in the order of the type's orbits."""
    def action(kinds, size, signed):
        perm = [np.arange(size), np.arange(size)]          # a, b
        sign = [np.ones(size), np.ones(size)]
        i = 0
        for name, data in kinds:
            if name == "reg":
                x, y, z, w = range(i, i + 4)                # x, ax, bx, abx
                perm[0][[x, y, z, w]] = [y, x, w, z]
                perm[1][[x, y, z, w]] = [z, w, x, y]
            elif name == "pair":
                x, y = i, i + 1
                e = data[0]
                eps = data[1] if signed else 1
                # e fixes the pair (sign ε), the other two elements swap it
                for g in range(2):                          # g = 0: a, g = 1: b
                    if g == e:
                        sign[g][[x, y]] = eps
                    else:
                        perm[g][[x, y]] = [y, x]
                        if e == 2:                          # ab fixes: a and b both swap, ab = ε
                            sign[g][[x, y]] = eps if g == 1 else 1
            elif name == "fix" and signed:
                sign[0][i], sign[1][i] = data[0], data[1]
            i += _KIND_SIZE[name]
        return perm, sign

    (pa, pb), (sa, sb) = action(joint_type, n, True)
    (ca, cb), _ = action(tendon_type, m, False)
    G = entry_group(n, m, [generator(n, m, _inverse(pa), sa, ca), generator(n, m, _inverse(pb), sb, cb)], "klein")
    if G is None or G.order != 4 or G.params == 0:
        return None
    zero = (G.orbit < 0).reshape(n, m)
    if zero.all(axis=1).any() or zero.all(axis=0).any():
        return None
    return G
