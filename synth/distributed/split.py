"""Splitting the exact classification into independent tasks, each class owned by exactly one.

The in-process orbit search (:func:`synth.search.enumerate.enumerate_patterns`)
finds one pattern per class: lex-leader constraints keep the smallest image of
every orbit, and when the solver returns a pattern, every image of it that
satisfies those constraints is blocked. Classes are compared by their *key*,
the "negative" bits of the minors in colex order, and the canonical
representative of a class is its image with the smallest key
(:mod:`synth.signs.symmetry`).

**A task is a prefix.** Fix the first ``k`` key bits to a bit string P. The
first C(j, n) key bits are the minors inside tendons {1..j}, so P speaks of the
first j tendons only (j = the tendons its k bits touch). A task searches

    lex-leader constraints  ∧  key(x)[:k] = P  ∧  key(±π·x)[:k] ≥ P for every renumbering π

and owns the classes whose canonical representative starts with P.

*Why each class is counted by exactly one task.* The k-prefix of the canonical
form is the smallest k-prefix of any image (the canonical form is the smallest
image, and lexicographic order compares prefixes first): call it P(x); it is
the same for the whole class. (a) A pattern x in task P has prefix P and no
image with a smaller prefix, so P(x) = P: a task only ever meets classes it
owns, and it checks this (the canonical form it computes must start with P, or
it raises). (b) The canonical form c of a class with P(c) = P satisfies every
constraint of task P (it is the smallest image, so it satisfies the lex-leader
constraints and has no image with a smaller prefix). Blocking clauses only
remove images of classes already found in the task, so c stays a solution until
its class is found: the task finds every class it owns, once (all its
lex-leader images are blocked when it is found, as in-process). Hence the
union of the tasks' classes is the in-process classification, without
duplicates, and no task wastes solver calls on another task's classes.

The third constraint depends on π only through the tendons π⁻¹ sends to
{1..j}: it is one clause set per injection q of j tendons into m and per
global sign, "image prefix ≥ P", i.e. for every position i with P_i = 1,
"the image agrees with P before i ⇒ its bit i is 1". Clauses are deduplicated
by the tendons they involve; the all-zero prefix needs none.

**Which prefixes.** The k-prefix of a canonical form is the k-prefix of the
canonical form of a uniform chirotope on j elements (restriction to j tendons
keeps the chirotope axioms). :func:`candidate_prefixes` classifies the uniform
rank-n chirotopes on j elements (small: j ≤ 7) and keeps their distinct
k-prefixes, so prefixes that no chirotope has are never tried. Some candidates
still extend to no f-fault-tolerant pattern: their task ends with one
unsatisfiable solver call.

The task function :func:`classify_prefix` is a pure function of its inputs
(sizes, prefix, backend, time budget), so Dask may rerun it on another worker
when one dies.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import permutations
from math import comb

import numpy as np

from synth.errors import InputError, SolverError
from synth.signs.combinatorics import minor_index

#: Tasks the automatic split aims for at least: enough that two to a few dozen workers stay busy while
#: the largest tasks (the prefixes of the most common smallest sub-configurations) finish.
TARGET_TASKS = 24

#: Largest number of tendons whose sub-configurations are classified to list the candidate prefixes
#: (rank-n uniform chirotopes on j ≤ 7 elements: at most a few thousand classes, seconds).
MAX_PREFIX_TENDONS = 7


def key_tendons(n: int, k: int) -> int:
    """j: the tendons the first k key bits (colex order) involve: the smallest j with C(j, n) ≥ k."""
    j = n
    while comb(j, n) < k:
        j += 1
    return j


def bits_text(bits) -> str:
    """A prefix as a string of 0/1 ("negative" bits)."""
    return "".join("1" if b else "0" for b in bits)


def signs_text(x: np.ndarray) -> str:
    """A sign vector (lexicographic minor order) as '+'/'-' characters."""
    return "".join("+" if v > 0 else "-" for v in np.asarray(x).tolist())


def parse_signs(text: str, size: int) -> np.ndarray:
    if len(text) != size or set(text) - {"+", "-"}:
        raise ValueError(f"expected {size} signs '+'/'-', got {text[:20]!r}…")
    return np.array([1 if c == "+" else -1 for c in text], dtype=np.int8)


# ---------------------------------------------------------------------------
# Candidate prefixes
# ---------------------------------------------------------------------------

def _chirotope_classes(n: int, j: int) -> list[np.ndarray]:
    """Canonical forms of the uniform rank-n chirotopes on j elements (no fault condition)."""
    from synth.search.enumerate import add_symmetry_breaking, encode_exact, make_backend
    from synth.signs.symmetry import symmetry_group
    if j == n:
        return [np.ones(1, dtype=np.int8)]
    enc = encode_exact(n, j, 0)
    enc.cards = []                        # chirotope axioms only: sub-configurations need not tolerate faults
    add_symmetry_breaking(enc, n, j)
    G = symmetry_group(n, j)
    be = make_backend(enc, "sat")
    out = []
    try:
        while True:
            x = be.solve(None)
            if x is False or x is None:
                break
            canon, _, members = G.analyse(x, compiled=False)
            for y in members:
                be.block(y)
            out.append(canon)
    finally:
        be.close()
    return out


@lru_cache(maxsize=32)
def candidate_prefixes(n: int, m: int, k: int) -> tuple[str, ...]:
    """Every k-bit key prefix a canonical form of (n, m) patterns can have, ascending (as 0/1 strings)."""
    if not 1 <= k <= comb(m, n):
        raise InputError(f"--split-bits: expected 1..{comb(m, n)} key bits for {n} joints and {m} tendons, got {k}")
    j = key_tendons(n, k)
    if j > MAX_PREFIX_TENDONS:
        raise InputError(f"--split-bits {k}: the first {k} key bits involve {j} tendons; at most "
                         f"{MAX_PREFIX_TENDONS} are supported (use --split-bits <= {comb(MAX_PREFIX_TENDONS, n)})")
    from synth.signs.symmetry import symmetry_group
    G = symmetry_group(n, j)
    pre = {bits_text(c[G.key_order[:k]] < 0) for c in _chirotope_classes(n, j)}
    return tuple(sorted(pre))


def choose_bits(n: int, m: int, target: int = TARGET_TASKS) -> int:
    """The automatic split: the fewest key bits with at least ``target`` candidate prefixes (capped)."""
    best = 1
    for k in range(1, min(comb(m, n), comb(min(m, MAX_PREFIX_TENDONS), n)) + 1):
        if key_tendons(n, k) >= m:        # a prefix may not fix the whole pattern's tendons
            break
        best = k
        if len(candidate_prefixes(n, m, k)) >= target:
            break
    return best


# ---------------------------------------------------------------------------
# The task's constraints
# ---------------------------------------------------------------------------

@lru_cache(maxsize=16)
def _image_literals(n: int, m: int, t: int) -> np.ndarray:
    """lits[q, p]: the solver literal "key bit p of the image is 1", p < C(t, n), for each injection q.

    Injections q of t tendons into m (q[i] = the tendon that tendon i of the image reads, i.e.
    π⁻¹ restricted to {0..t−1}; every renumbering restricts to one of them); key bit p of π·x is
    the minor T_p (colex) of the image, (π·x)[T_p] = sign(q on T_p) · x[sorted q(T_p)], and
    "negative" is the literal −(pos+1) for a positive sign. Cached per worker process.
    """
    from synth.signs.symmetry import symmetry_group
    mi = minor_index(n, m)
    G = symmetry_group(n, m)
    T = mi.sets[G.key_order[:comb(t, n)]]                 # the minors inside {0..t−1}, colex
    Q = np.array(list(permutations(range(m), t)), dtype=np.int64).reshape(-1, t)
    img = Q[:, T]                                         # (inj, C(t, n), n)
    inv = np.zeros(img.shape[:2], dtype=np.int64)
    for a in range(n):
        for b in range(a + 1, n):
            inv += img[:, :, a] > img[:, :, b]
    sgn = np.where(inv % 2 == 0, 1, -1)
    pos = mi.positions(np.sort(img.reshape(-1, n), axis=1)).reshape(img.shape[:2])
    return -(pos + 1) * sgn


def prefix_clauses(n: int, m: int, prefix: str) -> list[list[int]]:
    """Clauses of task ``prefix``: the pattern's own key starts with it, and no image's key starts lower.

    Simplified by the prefix's own unit clauses (satisfied clauses dropped, false literals removed);
    ``[[]]`` (unsatisfiable) when an image of every such pattern has a smaller prefix.
    """
    from synth.signs.symmetry import symmetry_group
    k = len(prefix)
    P = np.array([c == "1" for c in prefix], dtype=bool)
    G = symmetry_group(n, m)
    own = [-(int(G.key_order[p]) + 1) if P[p] else int(G.key_order[p]) + 1 for p in range(k)]
    clauses: list[list[int]] = [[lit] for lit in own]
    own_arr = np.array(own, dtype=np.int64)
    for i in np.flatnonzero(P).tolist():
        t = key_tendons(n, i + 1)          # tendons key positions 0..i involve
        base = _image_literals(n, m, t)[:, :i + 1]
        for s in (1, -1):
            L = base * s
            # "image bit u differs from P_u" for u < i (the bit literal where P_u = 0, else its
            # negation), then "image bit i is 1": the image does not go below P at position i
            R = np.concatenate([np.where(P[None, :i], -L[:, :i], L[:, :i]), L[:, i:i + 1]], axis=1)
            R = np.where(np.isin(R, -own_arr), 0, R)     # literals the prefix makes false
            R = np.sort(R, axis=1)
            A = np.abs(R)
            same = (A[:, 1:] == A[:, :-1]) & (A[:, 1:] > 0)   # a minor twice: repeat or tautology
            taut = (same & (R[:, 1:] != R[:, :-1])).any(axis=1)
            sat = np.isin(R, own_arr).any(axis=1)
            R = R[~taut & ~sat]
            if not len(R):
                continue
            if not (R != 0).any(axis=1).all():
                return [[]]          # the prefix has an image with a smaller prefix: no class owns it
            R = np.where(np.concatenate([np.zeros((len(R), 1), bool), R[:, 1:] == R[:, :-1]], axis=1), 0, R)
            BIG = np.iinfo(np.int32).max                  # zeros (removed literals) sorted to the end
            R = np.unique(np.sort(np.where(R == 0, BIG, R), axis=1).astype(np.int32), axis=0)
            width = (R != BIG).sum(axis=1)
            clauses.extend(r[:w] for r, w in zip(R.tolist(), width.tolist()))
    return clauses


# ---------------------------------------------------------------------------
# The task
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class TaskResult:
    """What one prefix task found: its classes (canonical forms as '+'/'-' text) and orbit sizes."""

    dof: int
    tendons: int
    faults: int
    prefix: str
    representatives: tuple = ()
    orbit_sizes: tuple = ()
    complete: bool = False
    solver_calls: int = 0
    elapsed: float = 0.0
    stopped_by: str | None = None
    worker: str = ""

    def to_json(self) -> dict:
        return {"prefix": self.prefix, "complete": self.complete, "representatives": list(self.representatives),
                "orbit_sizes": list(self.orbit_sizes), "solver_calls": self.solver_calls,
                "elapsed_s": round(self.elapsed, 3), "stopped_by": self.stopped_by}


def classify_prefix(n: int, m: int, faults: int, prefix: str, backend: str = "sat",
                    deadline_epoch: float | None = None) -> TaskResult:
    """Classify the exact (n, m, faults) patterns whose canonical key starts with ``prefix`` (a pure task).

    ``deadline_epoch``: wall-clock seconds (``time.time()``) after which the task stops and returns
    what it found with ``complete`` False (wall clock, so that a deadline set by the client means
    the same on another machine).
    """
    import socket

    from synth.search.enumerate import (
        KERNEL_LOAD_MARGIN,
        KERNEL_SWITCH_AFTER,
        add_symmetry_breaking,
        encode_exact,
        make_backend,
    )
    from synth.signs.symmetry import kernel_ready, symmetry_group
    t0 = time.monotonic()
    deadline = None if deadline_epoch is None else t0 + (deadline_epoch - time.time())
    enc = encode_exact(n, m, faults)
    add_symmetry_breaking(enc, n, m)
    enc.clauses.extend(prefix_clauses(n, m, prefix))
    G = symmetry_group(n, m)
    k = len(prefix)
    be = make_backend(enc, backend)
    reps, sizes, seen = [], [], set()
    calls, complete, stopped = 0, False, None
    numpy_spent, compiled = 0.0, None
    try:
        while True:
            calls += 1
            x = be.solve(deadline)
            if x is None:
                stopped = "time"
                break
            if x is False:
                complete = True
                break
            if compiled is None and not kernel_ready() and deadline is not None \
                    and deadline - time.monotonic() < KERNEL_LOAD_MARGIN:
                compiled = False
            use = compiled
            if use is None and not kernel_ready() and numpy_spent < KERNEL_SWITCH_AFTER:
                use = False
            ta = time.monotonic()
            got = G.analyse(x, compiled=use, deadline=deadline)
            if use is False:
                numpy_spent += time.monotonic() - ta
            if got is None:
                stopped = "time"
                break
            canon, stab, members = got
            if bits_text(canon[G.key_order[:k]] < 0) != prefix:
                raise SolverError(f"internal: task {prefix} met a class whose canonical form starts with "
                                  f"{bits_text(canon[G.key_order[:k]] < 0)} (the prefix constraints are wrong)")
            for y in members:
                be.block(y)
            key = canon.tobytes()
            if key in seen:
                raise SolverError("internal: a class was found twice in one task")
            seen.add(key)
            reps.append(signs_text(canon))
            sizes.append(G.order // stab)
    finally:
        be.close()
    return TaskResult(n, m, faults, prefix, tuple(reps), tuple(sizes), complete, calls,
                      time.monotonic() - t0, stopped, socket.gethostname())


@dataclass(frozen=True)
class SplitPlan:
    """The tasks of one classification: sizes and the prefixes (ascending)."""

    dof: int
    tendons: int
    faults: int
    bits: int
    prefixes: tuple = field(default_factory=tuple)


def plan(n: int, m: int, faults: int, bits: int | None = None) -> SplitPlan:
    """The prefix tasks for (n, m, faults): ``bits`` key bits (default :func:`choose_bits`)."""
    k = choose_bits(n, m) if bits is None else bits
    return SplitPlan(n, m, faults, k, candidate_prefixes(n, m, k))
