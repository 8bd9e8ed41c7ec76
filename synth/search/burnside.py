"""The number of classes from the labelled count, by Burnside's lemma: no class is listed.

The classes of :func:`synth.search.enumerate.enumerate_patterns` are the orbits of the group G of
tendon renumberings π and global signs s (|G| = 2·m!) acting on sign patterns by
(π, s)·χ (π(S)) = s · ε(π, S) · χ(S), ε the sign of the sort of π(S). Burnside's lemma counts them
from fixed points:

    classes = (1 / |G|) · Σ_{g ∈ G} Fix(g),    Fix(g) = #{χ : g·χ = χ},

and Fix is constant on conjugacy classes, which for S_m × {±1} are (cycle type of π, s). The
identity fixes every pattern: Fix(1) is the labelled count (:mod:`synth.distributed.extension_count`
gets it where listing is out of reach). For every other (cycle type, s),
:func:`synth.search.extend.count_symmetric` counts the fault-tolerant chirotopes with that symmetry
by the compiled search over the orbits of g on the minors (χ(π(S)) = s·ε·χ(S) along each); most
types fix none — proved at once when an orbit returns to its start with the opposite sign — and the
others fix few (patterns with a symmetry are rare). :func:`fixed_count_sat` counts the same by a SAT
enumeration (the exact encoding plus those equalities), for the tests. The lemma's sum must be divisible by |G|: a check on the
labelled count and on every fixed-point count together.
"""
from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from math import factorial

from synth.errors import InputError


def cycle_types(m: int):
    """The partitions of m (cycle types of S_m), largest parts first."""
    def parts(k, top):
        if k == 0:
            yield ()
            return
        for p in range(min(k, top), 0, -1):
            for rest in parts(k - p, p):
                yield (p,) + rest
    return list(parts(m, m))


def class_size(cycle_type: tuple[int, ...]) -> int:
    """Number of permutations of S_m with this cycle type: m! / Π_p p^{k_p} k_p!."""
    m = sum(cycle_type)
    d = 1
    for p, k in Counter(cycle_type).items():
        d *= p ** k * factorial(k)
    return factorial(m) // d


def permutation_of(cycle_type: tuple[int, ...]) -> list[int]:
    """A permutation of 0..m−1 with this cycle type (consecutive cycles)."""
    pi, e = list(range(sum(cycle_type))), 0
    for c in cycle_type:
        for i in range(c):
            pi[e + i] = e + (i + 1) % c
        e += c
    return pi


def fixed_count_sat(n: int, m: int, faults: int, perm: list[int], sign: int,
                    deadline: float | None = None) -> tuple[int, bool]:
    """(Number of f-fault-tolerant uniform chirotopes χ with (perm, sign)·χ = χ, complete).

    ``complete`` is False when ``deadline`` (time.monotonic) passed first: the count is then a
    lower bound."""
    from synth.search.backends import SatBackend
    from synth.search.encoding import encode_exact
    from synth.signs.chirotope import _sort_sign
    from synth.signs.combinatorics import minor_index
    mi = minor_index(n, m)
    enc = encode_exact(n, m, faults)
    image = {}
    for S in map(tuple, mi.sets.tolist()):
        T, eps = _sort_sign([perm[e] for e in S])
        image[S] = T
        a, b = enc.var(S), enc.var(T)
        if a == b:
            if sign * eps < 0:          # χ(S) = −χ(S): no uniform pattern has this symmetry
                return 0, True
            continue
        enc.clauses += [[-a, b], [a, -b]] if sign * eps > 0 else [[a, b], [-a, -b]]
    reps, seen = [], set()              # one minor per orbit of the symmetry: the model is fixed by them
    for S in image:
        if S in seen:
            continue
        T = S
        while T not in seen:
            seen.add(T)
            T = image[T]
        reps.append(enc.var(S))
    be = SatBackend(enc)
    k = 0
    try:
        while True:
            r = be.solve(deadline)
            if r is None:
                return k, False
            if r is False:
                return k, True
            k += 1
            be.block_on(r, reps)
    finally:
        be.close()


@dataclass(frozen=True)
class BurnsideCount:
    """Classes of the exact (n, m, f) patterns from their labelled count and the fixed points."""

    dof: int
    tendons: int
    faults: int
    labelled: int
    fixed: tuple                    # ((cycle type, sign, class size, Fix, complete), ...) for g ≠ 1
    complete: bool

    @property
    def group_order(self) -> int:
        return 2 * factorial(self.tendons)

    @property
    def total(self) -> int:
        return self.labelled + sum(size * fix for _, _, size, fix, _ in self.fixed)

    @property
    def classes(self) -> int | None:
        """The number of classes (None when a fixed-point count is incomplete)."""
        if not self.complete:
            return None
        q, r = divmod(self.total, self.group_order)
        if r:
            from synth.errors import SolverError
            raise SolverError(f"internal: Burnside's sum {self.total} is not divisible by |G| = "
                              f"{self.group_order}; the labelled count or a fixed-point count is wrong")
        return q


def burnside_classes(n: int, m: int, faults: int, labelled: int, time_limit: float | None = None,
                     progress=None) -> BurnsideCount:
    """The number of classes from the ``labelled`` count (module docstring). ``time_limit``: the
    fixed-point counts stop at it (``complete`` False, ``classes`` None).

    Examples
    --------
    >>> burnside_classes(3, 7, 1, 241920).classes        # the orbit classification lists 30
    30
    """
    if not (isinstance(labelled, int) and labelled >= 0):
        raise InputError(f"labelled: expected a count >= 0, got {labelled!r}")
    from synth.search.extend import count_symmetric
    deadline = None if time_limit is None else time.monotonic() + time_limit
    fixed, complete = [], True
    for ct in cycle_types(m):
        for s in (1, -1):
            if ct == (1,) * m and s == 1:
                continue                   # the identity: the labelled count
            fix, done = count_symmetric(n, m, faults, permutation_of(ct), s,
                                        deadline=float("inf") if deadline is None else deadline)
            complete = complete and done
            fixed.append((ct, s, class_size(ct), fix, done))
            if progress:
                progress(len(fixed), 2 * len(cycle_types(m)) - 1)
    return BurnsideCount(n, m, faults, int(labelled), tuple(fixed), complete)
