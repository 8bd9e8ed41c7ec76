"""The fewest tendons per routing topology, proved on both sides.

**Unrestricted routing** (:func:`unrestricted_bound`): m = n + 2f + 1, at once for any n and f.

- *Necessary.* n − 1 independent tendons span a hyperplane; the other m − n + 1 must keep
  f + 1 strictly on each side (else breaking the at most f on one side leaves every remaining
  tendon in a closed half-space), so m − n + 1 >= 2f + 2.
- *Sufficient.* Columns c_j = (−1)^j p(t_j), j = 0 … m−1, with t_0 < … < t_{m−1} and
  p(t) = (p_0(t), …, p_{n−1}(t)) a basis of the polynomials of degree < n (the moment curve
  (1, t, …, t^{n−1}), or any basis obtained from it by a triangular matrix with positive
  diagonal, which multiplies every n × n minor by the same positive number). A hyperplane
  through n − 1 columns is the zero set of a polynomial q of degree <= n − 1 vanishing at their
  n − 1 values of t and changing sign at each; along the other 2f + 2 columns, in order, either
  (−1)^j changes (no root between) or q changes (one root between, j jumps by 2): the sides
  alternate, so exactly f + 1 lie on each side.

The matrix printed uses the short integer basis p_k(t) = C(t + ⌊k/2⌋, k) (binomial
coefficients, degree k, leading coefficient 1/k!) at t_j = j − ⌊(m−1)/2⌋.

**A topology** (:func:`topology_bound`): joints on a tree, each tendon crossing one contiguous
path towards a leaf.

- *Lower bound by projection.* For a set S of joints, a torque direction supported on S sees
  only the tendons crossing S, restricted to the rows S; they must be f-fault tolerant in |S|
  dimensions, so at least |S| + 2f + 1 tendons cross S. A tendon's path meets the subtree
  T_v of joint v exactly when its lower end lies in T_v, so no tendon crosses two subtrees
  T_v, T_w of incomparable joints: for an antichain of joints the counts add. The best
  antichain is found by the recursion need(v) = max(|T_v| + 2f + 1, Σ_children need(c)); the
  result is the optimum of the whole family of projection constraints (every set S, not only
  subtrees: the tendons crossing S are those ending below its top joints, and the subtree
  constraints of those joints imply S's).
- *Upper bound by a verified design.* Split the tree into vertex-disjoint paths from a joint
  down to a leaf (one per leaf); give each path P its own |P| + 2f + 1 tendons crossing all of
  P with the alternating matrix above. The matrix is block diagonal after ordering, so a
  direction nonzero on some block's joints is seen by that block alone, which leaves f + 1
  tendons on each side: n + (leaves)·(2f + 1) tendons.
- *Exactness by search, where it fits.* Making a tendon's path longer (an entry that was 0
  becomes small) keeps fault tolerance (an open condition), so for existence every tendon may
  run from its root to a leaf; for each number m between the bounds, every split of m among
  the leaves that meets the subtree constraints is searched exhaustively (the exact criterion
  on the mask's generic patterns, :mod:`synth.signs.structural`); an UNSAT answer for every
  split proves m impossible, a pattern realised and verified exactly proves m possible.

**A fixed routing mask** (:func:`routing_bound`): whether an f-fault-tolerant matrix with that
mask exists: the projection test on every set of joints (all subsets up to
``MAX_SUBSET_JOINTS`` joints), then the exhaustive search where it fits.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from fractions import Fraction
from itertools import combinations
from math import comb
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.problem.spec import ProblemSpec, check_whole
from synth.problem.topology import Topology, parse_topology
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.exact import fmt
from synth.signs.minors import compute_minors
from synth.verify.checks import verify_fault_tolerance

#: The exact hyperplane test of a matrix (all C(m, n) minors exactly) is run up to this many minors
#: (about 1 s at 8 × 15).
HYPERPLANE_TEST_MAX_MINORS = 10_000
#: Otherwise the exact LP certificates of :func:`synth.verify.verify_fault_tolerance` (one per
#: failure set of size f, about 40 ms each at 8 × 15, 0.2 s at 23 × 38), up to this many sets
CERTIFICATE_MAX_SETS = 200
#: … and this many (sets × entries of the matrix): the 23 × 38 hand design is 33,212 (7 s).
CERTIFICATE_MAX_WORK = 400_000
#: The projection test on every subset of the joints (2^n sets) up to this many joints.
MAX_SUBSET_JOINTS = 16
#: The exhaustive search decides a size only up to this many minors (C(m, n)).
SEARCH_MAX_MINORS = 3_003
#: Splits of m among the leaves searched per size at most.
MAX_SPLITS = 200
#: Default seconds for the searches between the bounds.
DEFAULT_SEARCH_TIME = 60.0


# ------------------------------------------------------------------ the construction
#: The alternating matrix is built (and printed) up to this many entries (about 500 × 500); past it
#: the answer and both proofs stand without a matrix.
MAX_CONSTRUCTION_ENTRIES = 250_000


def _binom(x: int, k: int) -> int:
    """C(x, k) = x(x−1)…(x−k+1)/k! for any integer x (0 for 0 <= x < k, (−1)^k C(k−x−1, k) for x < 0)."""
    if x >= 0:
        return comb(x, k)
    return (-1) ** k * comb(k - x - 1, k)


def alternating_matrix(n: int, faults: int, basis: str = "short") -> list[list[int]]:
    """The n × (n + 2f + 1) integer matrix with every cocircuit alternating (module docstring).

    ``basis``: ``"short"`` (p_k(t) = C(t + ⌊k/2⌋, k), small entries) or ``"monomial"``
    (1, t, …, t^{n−1}); t_j = j − ⌊(m−1)/2⌋ either way.

    >>> alternating_matrix(3, 1)
    [[1, -1, 1, -1, 1, -1], [-2, 1, 0, -1, 2, -3], [1, 0, 0, -1, 3, -6]]
    >>> alternating_matrix(3, 1, basis="monomial")
    [[1, -1, 1, -1, 1, -1], [-2, 1, 0, -1, 2, -3], [4, -1, 0, -1, 4, -9]]
    """
    n = check_whole("n", n, 1)
    faults = check_whole("faults", faults)
    if basis not in ("short", "monomial"):
        raise InputError(f"basis: expected short or monomial, got {basis!r}", params=("basis",))
    m = n + 2 * faults + 1
    if n * m > MAX_CONSTRUCTION_ENTRIES:
        raise InputError(f"n: a {n} × {m} matrix is more than the {MAX_CONSTRUCTION_ENTRIES:,} entries synth builds",
                         params=("n",))
    off = (m - 1) // 2
    ts = [j - off for j in range(m)]
    if basis == "monomial":
        return [[(-1) ** j * t ** k for j, t in enumerate(ts)] for k in range(n)]
    return [[(-1) ** j * _binom(t + k // 2, k) for j, t in enumerate(ts)] for k in range(n)]


def alternating_fatal_set(n: int, faults: int) -> tuple[int, ...]:
    """A fatal set of f + 1 tendons of :func:`alternating_matrix`: one side of the hyperplane of its first n − 1."""
    m = n + 2 * faults + 1
    return tuple(range(n - 1, m, 2))


def verify_level(B, faults: int, fatal: tuple[int, ...] | None = None) -> tuple[bool | None, tuple[str, ...]]:
    """Check exactly that ``B`` tolerates ``faults`` failures: (verdict or None when no check fits, lines).

    The exact hyperplane test (every minor's exact sign) when C(m, n) <= HYPERPLANE_TEST_MAX_MINORS,
    else the exact LP certificates of :func:`synth.verify.verify_fault_tolerance` when
    C(m, f) <= CERTIFICATE_MAX_SETS (with ``fatal``, a set of f + 1 claimed fatal), else None.
    """
    n, m = len(B), len(B[0])
    if comb(m, n) <= HYPERPLANE_TEST_MAX_MINORS:
        mn = compute_minors([[Fraction(v) for v in r] for r in B])
        level = fault_tolerance_from_signs(np.asarray(mn.signs, dtype=np.int8), n, m)
        return level >= faults, (f"exact hyperplane test: all {comb(m, n):,} minors' signs computed exactly, "
                                 f"fault tolerance {level}",)
    if comb(m, faults) <= CERTIFICATE_MAX_SETS and comb(m, faults) * n * m <= CERTIFICATE_MAX_WORK:
        v = verify_fault_tolerance(B, faults, fatal=[fatal] if fatal else None)
        return v.ok, tuple(v.checked) + tuple(v.problems)
    return None, (f"not checked by computation: {comb(m, n):,} minors and {comb(m, faults):,} failure sets are "
                  "more than the exact checks take here (the proof above stands alone; 'synth check' on the "
                  "matrix runs the LP method)",)


# ------------------------------------------------------------------ results
@dataclass(frozen=True)
class BoundStep:
    """One size between the bounds: ``status`` "infeasible" (every split UNSAT), "realised",
    "not_realised" (patterns, none realised), "timeout" or "too_large"."""

    tendons: int
    status: str
    splits: int
    seconds: float


@dataclass(frozen=True)
class TopologyBound:
    """The fewest tendons for a topology (or unrestricted routing), with both proofs.

    ``lower``: proved necessary; ``upper``: a design with that many tendons, ``matrix`` (exact),
    routed by ``design_topology`` (None for unrestricted routing) and checked by
    ``verification``; ``exact``: lower == upper.
    """

    dof: int
    faults: int
    lower: int
    upper: int | None
    lower_proof: tuple[str, ...]
    upper_proof: tuple[str, ...]
    matrix: tuple | None
    verified: bool | None
    verification: tuple[str, ...]
    topology: Topology | None = None
    design_topology: Topology | None = None
    binding: tuple[tuple[str, ...], ...] = ()      # the joint sets of the lower proof (names)
    steps: tuple[BoundStep, ...] = ()
    elapsed: float = 0.0
    given: "RoutingBound | None" = None           # the topology's own tendons, decided

    @property
    def exact(self) -> bool:
        return self.upper is not None and self.lower == self.upper

    def to_json(self) -> dict[str, Any]:
        t = self.design_topology
        return {
            "dof": self.dof,
            "faults": self.faults,
            "min_tendons": self.upper if self.exact else None,
            "lower_bound": self.lower,
            "upper_bound": self.upper,
            "infeasible_below": self.lower - 1,
            "complete": self.exact and self.verified is not False,
            "lower_proof": list(self.lower_proof),
            "upper_proof": list(self.upper_proof),
            "binding_sets": [list(s) for s in self.binding],
            "matrix": None if self.matrix is None else [[fmt(Fraction(v)) for v in r] for r in self.matrix],
            "verified": self.verified,
            "verification": list(self.verification),
            "joints": None if self.topology is None else list(self.topology.joint_names),
            "routing": None if t is None else t.routing(),
            "tendon_names": None if t is None else list(t.tendon_names),
            "steps": [{"tendons": s.tendons, "status": s.status, "splits": s.splits,
                       "seconds": round(s.seconds, 3)} for s in self.steps],
            "given_routing": None if self.given is None else self.given.to_json(),
            "elapsed_s": round(self.elapsed, 3),
        }


def unrestricted_bound(n: int, faults: int = 1, basis: str = "short", verify: bool = True) -> TopologyBound:
    """m = n + 2f + 1 for unrestricted routing, both proofs, and the alternating matrix checked exactly.

    >>> r = unrestricted_bound(3, 1)
    >>> r.lower, r.upper, r.verified
    (6, 6, True)
    """
    t0 = time.monotonic()
    n = check_whole("n", n, 1)
    faults = check_whole("faults", faults)
    m = n + 2 * faults + 1
    B = alternating_matrix(n, faults, basis) if n * m <= MAX_CONSTRUCTION_ENTRIES else None
    lower = (f"at least n + 2f + 1 = {m}: n − 1 = {n - 1} independent tendons span a hyperplane and the other "
             f"m − n + 1 must keep f + 1 = {faults + 1} strictly on each side (breaking the at most {faults} on "
             f"one side would leave every tendon in a closed half-space), so m − n + 1 >= 2f + 2",)
    upper = (f"{m} suffice: columns (−1)^j p(t_j), p a basis of the polynomials of degree < {n} "
             f"(here p_k(t) = C(t + ⌊k/2⌋, k)), t_j = j − {(m - 1) // 2}: a hyperplane through {n - 1} columns "
             f"is a polynomial of degree <= {n - 1} vanishing at their t's and changing sign at each, so the "
             f"other {2 * faults + 2} columns alternate in side: exactly {faults + 1} on each side",)
    if basis == "monomial":
        upper = (upper[0].replace("(here p_k(t) = C(t + ⌊k/2⌋, k))", "(here 1, t, …, t^(n−1))"),)
    if B is None:
        ok, lines = None, (f"no matrix: {n} × {m} is more than the {MAX_CONSTRUCTION_ENTRIES:,} entries synth builds "
                           "(the proofs above stand alone)",)
    else:
        ok, lines = verify_level(B, faults, alternating_fatal_set(n, faults)) if verify else (None, ("not checked",))
    return TopologyBound(n, faults, m, m, lower, upper, None if B is None else tuple(map(tuple, B)), ok, lines,
                         elapsed=time.monotonic() - t0)


# ------------------------------------------------------------------ topologies
def subtree_needs(topology: Topology, faults: int) -> tuple[list[int], list[tuple[int, ...]]]:
    """Per joint v: need(v), the fewest tendons that must end in its subtree, and the antichain proving it."""
    t = topology
    ch = t.children
    need = [0] * t.n
    proof: list[tuple[int, ...]] = [()] * t.n
    sizes = [len(t.subtree(v)) for v in range(t.n)]
    for v in reversed(range(t.n)):               # children come after their parent
        own = sizes[v] + 2 * faults + 1
        below = sum(need[c] for c in ch[v])
        if ch[v] and below > own:
            need[v] = below
            proof[v] = tuple(x for c in ch[v] for x in proof[c])
        else:
            need[v] = own
            proof[v] = (v,)
    return need, proof


def path_decomposition(topology: Topology) -> list[tuple[int, ...]]:
    """Vertex-disjoint paths from a joint down to a leaf, one per leaf (each joint continues with its first child)."""
    t = topology
    ch = t.children
    heads = [v for v in range(t.n) if t.parent[v] < 0 or ch[t.parent[v]][0] != v]
    paths = []
    for h in heads:
        p = [h]
        while ch[p[-1]]:
            p.append(ch[p[-1]][0])
        paths.append(tuple(p))
    return paths


def composed_design(topology: Topology, faults: int) -> tuple[Topology, list[list[int]]]:
    """The block design of the upper bound: per path of :func:`path_decomposition`, its own alternating block."""
    t = topology
    paths = path_decomposition(t)
    B = [[0] * 0 for _ in range(t.n)]
    tpaths, names = [], []
    for P in paths:
        A = alternating_matrix(len(P), faults)
        k = len(A[0])
        for i in range(t.n):
            B[i].extend([0] * k)
        for r, joint in enumerate(P):
            B[joint][-k:] = A[r]
        seg = t.segment_of(P[-1])
        tpaths += [P] * k
        names += [f"{seg}.t{c + 1}" for c in range(k)]
    return t.with_tendons(tpaths, names), B


def _splits(topology: Topology, faults: int, m: int, limit: int):
    """Splits x (leaf → count) of m tendons among the leaves with every subtree getting its need."""
    t = topology
    need, _ = subtree_needs(t, faults)
    leaves = list(t.leaves)
    under = {v: [l for l in leaves if v in t.path_to_root(l)] for v in range(t.n)}
    out = []

    def rec(k, left, x):
        if len(out) >= limit:
            return
        if k == len(leaves):
            if left == 0 and all(sum(x.get(l, 0) for l in under[v]) >= need[v] for v in range(t.n)):
                out.append(dict(x))
            return
        lo = need[leaves[k]]
        rest = sum(need[l] for l in leaves[k + 1:])
        for c in range(lo, left - rest + 1):
            x[leaves[k]] = c
            rec(k + 1, left - c, x)
        x.pop(leaves[k], None)
    rec(0, m, {})
    return out


def _canonical_split(topology: Topology, x: dict) -> tuple:
    """Splits equal up to swapping sibling subtrees of the same shape are searched once."""
    t = topology
    ch = t.children

    def shape(v):
        return ("(", tuple(sorted(shape(c) for c in ch[v])), ")")

    def key(v):
        kids = sorted((shape(c), key(c)) for c in ch[v])
        return (x.get(v, 0), tuple(k for _, k in kids))
    return tuple(sorted(key(r) for r in t.roots))


def _decide_mask(spec: ProblemSpec, deadline: float | None, seed: int = 0):
    """("infeasible" | "realised" | "not_realised" | "timeout", matrix or None, pattern or None)."""
    from synth.realise import realise
    from synth.search.enumerate import enumerate_patterns
    left = None if deadline is None else max(0.05, deadline - time.monotonic())
    ps = enumerate_patterns(replace(spec, time_limit=left), criterion="exact", limit=3, keep=3)
    if not ps.patterns:
        return ("infeasible" if ps.complete else "timeout"), None, None
    for k, p in enumerate(ps.patterns):
        left = None if deadline is None else deadline - time.monotonic()
        if left is not None and left <= 0:
            return "timeout", None, None
        r = realise(p, replace(spec, seed=seed + k, time_limit=None if left is None else min(left, 30.0)),
                    objective="margin", starts=4)
        if r.ok:
            return "realised", [list(row) for row in r.matrix], p
    return "not_realised", None, None


def topology_bound(topology: Topology | str, faults: int = 1, search: bool = True,
                   time_limit: float | None = DEFAULT_SEARCH_TIME, progress=None) -> TopologyBound:
    """The fewest tendons for a tree of joints: the projection bound, the block design, the search between.

    Parameters
    ----------
    topology : a :class:`synth.problem.topology.Topology` or its text form; its tendons, if any,
        are decided too (``given``), the bound is over every routing on its joints.
    faults : tendon failures to tolerate.
    search : search the sizes between the bounds where the exhaustive search fits.
    time_limit : seconds for those searches (None: no limit).
    progress : called with a line of text per size searched.

    Examples
    --------
    >>> r = topology_bound("base:1 > (left:2, right:2)", 1, search=False)
    >>> r.lower, r.upper, r.binding
    (10, 11, (('left1', 'left2'), ('right1', 'right2')))
    """
    t0 = time.monotonic()
    t = parse_topology(topology) if isinstance(topology, str) else topology
    if not isinstance(t, Topology):
        raise InputError(f"topology: expected a topology text or a synth Topology, got {type(t).__name__}",
                         params=("topology",))
    faults = check_whole("faults", faults)
    say = progress or (lambda s: None)
    deadline = None if time_limit is None else t0 + time_limit
    need, proof = subtree_needs(t, faults)
    anti = [v for r in t.roots for v in proof[r]]
    lower = sum(need[r] for r in t.roots)
    names = lambda js: tuple(t.joint_names[j] for j in js)   # noqa: E731
    binding = tuple(names(t.subtree(v)) for v in anti)
    lp = [f"at least {lower}: the joint sets " + "; ".join(
        f"{{{', '.join(b)}}} ({len(b)} joints: >= {len(b) + 2 * faults + 1} tendons)" for b in binding)
        + (" are crossed by disjoint sets of tendons (a tendon's path ends in at most one of these subtrees), and "
           if len(binding) > 1 else " must be crossed by ")
        + f"the tendons crossing a set S, restricted to S, must be {faults}-fault tolerant in |S| dimensions, "
          f"so at least |S| + 2f + 1 of them"]
    design_t, B = composed_design(t, faults)
    paths = path_decomposition(t)
    up = [f"{design_t.m} suffice: the joints split into {len(paths)} path(s) towards a leaf ("
          + "; ".join(f"{t.joint_names[P[0]]}-{t.joint_names[P[-1]]}" if len(P) > 1 else t.joint_names[P[0]]
                      for P in paths)
          + f"), each with its own |P| + 2f + 1 tendons crossing all of P, routed by the alternating matrix "
            f"(every cocircuit alternates): block diagonal, so a direction nonzero on one block's joints keeps "
            f"f + 1 tendons of that block on each side"]
    ok, lines = verify_level(B, faults)
    if ok is None:                             # per block, exactly, then the block argument
        per = [verify_level(alternating_matrix(len(P), faults), faults, alternating_fatal_set(len(P), faults))
               for P in paths]
        if all(v for v, _ in per):
            ok = True
            lines = (f"each of the {len(paths)} blocks checked exactly ({per[0][1][0].split(':')[0]}); the "
                     "whole is block diagonal",)
    upper = design_t.m
    steps = []
    given = routing_bound(ProblemSpec(t.n, t.m, faults, routing=t.routing()), topology=t, search=search,
                          time_limit=None if deadline is None else max(0.05, deadline - time.monotonic())) \
        if t.m and t.m - faults >= t.n + 1 else None
    if search:
        for m in range(lower, upper):
            ts = time.monotonic()
            if comb(m, t.n) > SEARCH_MAX_MINORS:
                steps.append(BoundStep(m, "too_large", 0, 0.0))
                break
            if deadline is not None and time.monotonic() >= deadline:
                steps.append(BoundStep(m, "timeout", 0, 0.0))
                break
            say(f"bound: {m} tendons ...")
            splits, seen = [], set()
            for x in _splits(t, faults, m, MAX_SPLITS + 1):
                k = _canonical_split(t, x)
                if k not in seen:
                    seen.add(k)
                    splits.append(x)
            if len(splits) > MAX_SPLITS:
                steps.append(BoundStep(m, "too_large", len(splits), time.monotonic() - ts))
                break
            status, found = "infeasible", None
            for x in splits:
                tt = t.root_to_leaf(x)
                st, Bm, _ = _decide_mask(ProblemSpec(t.n, m, faults, routing=tt.routing()), deadline)
                if st == "realised":
                    okm, linesm = verify_level(Bm, faults)
                    if okm:
                        status, found = st, (tt, Bm, linesm)
                        break
                    st = "not_realised"
                if st != "infeasible":
                    status = st
            steps.append(BoundStep(m, status, len(splits), time.monotonic() - ts))
            if status == "infeasible":
                lower = m + 1
                lp.append(f"{m} impossible: every split of {m} root-to-leaf tendons among the leaves that meets the "
                          f"subtree counts ({len(splits)} up to symmetry) has no {faults}-fault-tolerant sign "
                          "pattern (exhaustive search; a longer path never hurts fault tolerance, so root-to-leaf "
                          "tendons suffice)")
                continue
            if found is not None:
                design_t, Bm, lines = found
                B, ok, upper = Bm, True, m
                up = [f"{m} suffice: a pattern found by the exhaustive search on the mask {design_t.routing()} "
                      "was realised and the matrix checked exactly"]
            break
    return TopologyBound(t.n, faults, lower, upper, tuple(lp), tuple(up), tuple(map(tuple, B)), ok, tuple(lines),
                         topology=t, design_topology=design_t, binding=binding, steps=tuple(steps),
                         elapsed=time.monotonic() - t0, given=given)


# ------------------------------------------------------------------ a fixed mask
@dataclass(frozen=True)
class RoutingBound:
    """Does an f-fault-tolerant matrix with this routing mask exist?

    ``status``: "infeasible" (``proof`` says why: a joint set crossed by too few tendons, or the
    exhaustive search), "feasible" (``matrix``, checked exactly), or "undecided".
    """

    dof: int
    tendons: int
    faults: int
    status: str
    proof: tuple[str, ...]
    matrix: tuple | None = None
    verification: tuple[str, ...] = ()
    subsets: str = ""                 # which joint sets the projection test covered
    short: tuple[str, ...] = ()       # a joint set crossed by too few tendons (names), if any

    def to_json(self) -> dict[str, Any]:
        return {"dof": self.dof, "tendons": self.tendons, "faults": self.faults, "status": self.status,
                "proof": list(self.proof), "subsets": self.subsets, "short_set": list(self.short),
                "matrix": None if self.matrix is None else [[fmt(Fraction(v)) for v in r] for r in self.matrix],
                "verification": list(self.verification)}


def _joint_sets(n: int, topology: Topology | None):
    """The joint sets the projection test covers, and a sentence saying which."""
    if n <= MAX_SUBSET_JOINTS:
        return (S for k in range(1, n + 1) for S in combinations(range(n), k)), f"all {2 ** n - 1} sets of joints"
    if topology is not None:
        sets = {tuple(topology.subtree(v)) for v in range(n)} | {js for _, js in topology.segments}
        return iter(sorted(sets)), f"every subtree and every chain ({len(sets)} sets; {n} joints)"
    return iter([(i,) for i in range(n)] + [tuple(range(n))]), f"each joint alone and all {n} together"


def routing_bound(spec: ProblemSpec, topology: Topology | None = None, search: bool = True,
                  time_limit: float | None = DEFAULT_SEARCH_TIME) -> RoutingBound:
    """Decide whether the routing mask of ``spec`` admits an f-fault-tolerant matrix (module docstring).

    >>> r = routing_bound(ProblemSpec(2, 5, 1, routing="*****;00***"))
    >>> r.status, r.short
    ('infeasible', ('2',))
    """
    t0 = time.monotonic()
    if spec.routing is None:
        raise InputError("routing: routing_bound needs a routing mask", params=("routing",))
    n, m, f = spec.n, spec.m, spec.faults
    from synth.signs.structural import allowed_of
    A = allowed_of(spec.mask)
    jn = topology.joint_names if topology is not None else tuple(str(i + 1) for i in range(n))
    sets, which = _joint_sets(n, topology)
    for S in sets:
        c = int(A[list(S)].any(axis=0).sum())
        if c < len(S) + 2 * f + 1:
            who = tuple(jn[i] for i in S)
            return RoutingBound(n, m, f, "infeasible", (
                f"the joints {{{', '.join(who)}}} are crossed by {c} tendon(s); restricted to them those must be "
                f"{f}-fault tolerant in {len(S)} dimension(s), which takes at least {len(S) + 2 * f + 1}",),
                subsets=which, short=who)
    proof = (f"projection test passed on {which}",)
    if not search:
        return RoutingBound(n, m, f, "undecided", proof, subsets=which)
    if comb(m, n) > SEARCH_MAX_MINORS:
        return RoutingBound(n, m, f, "undecided", proof + (f"the exhaustive search does not fit ({comb(m, n):,} "
                                                           f"minors; it handles up to {SEARCH_MAX_MINORS:,})",),
                            subsets=which)
    deadline = None if time_limit is None else t0 + time_limit
    st, B, _ = _decide_mask(spec, deadline, spec.seed)
    if st == "infeasible":
        return RoutingBound(n, m, f, "infeasible", proof + (
            "the exhaustive search over the mask's generic sign patterns found none (a matrix with the mask can be "
            "moved slightly to a generic one and stays fault tolerant, so none exists)",), subsets=which)
    if st == "realised":
        ok, lines = verify_level(B, f)
        if ok:
            return RoutingBound(n, m, f, "feasible", proof + ("a pattern found by the search was realised with the "
                                                              "mask",), tuple(map(tuple, B)), lines, which)
    why = {"timeout": "the search ran out of time", "not_realised": "patterns exist but none was realised",
           "realised": "a realised matrix failed the exact check"}[st]
    return RoutingBound(n, m, f, "undecided", proof + (why,), subsets=which)


# ------------------------------------------------------------------ free ends
def shorten_free_ends(B, topology: Topology, faults: int) -> tuple[Topology, list[list], tuple[str, ...]]:
    """Let synth choose the ends: end each free-end tendon as early as fault tolerance allows.

    For each tendon of ``topology.free_ends``, in order, the entry on the last joint of its path
    is set to 0 while the matrix stays ``faults``-fault tolerant by an exact check
    (:func:`verify_level`); a tendon keeps at least one joint. Returns the topology with the
    shortened paths, the matrix, and one line per tendon shortened.

    >>> t = parse_topology("f:2[6@?]")
    >>> t2, B2, lines = shorten_free_ends([[1, -1, 1, -1, 1, -1], [-3, 2, -1, 1, -2, 3]], t, 1)
    >>> t2.routing(), lines
    ('******;**00**', ('f.t3 now ends after f1', 'f.t4 now ends after f1'))
    """
    B = [list(r) for r in B]
    paths = [list(p) for p in topology.tendon_paths]
    lines = []
    for j, free in enumerate(topology.free_ends):
        if not free:
            continue
        while len(paths[j]) > 1:
            i = paths[j][-1]
            old, B[i][j] = B[i][j], 0
            ok, _ = verify_level(B, faults)
            if ok:
                lines.append(f"{topology.tendon_names[j]} now ends after {topology.joint_names[paths[j][-2]]}")
                paths[j].pop()
            else:
                B[i][j] = old
                break
    return topology.with_tendons(paths, topology.tendon_names, topology.free_ends), B, tuple(lines)


def projection_rows(topology: Topology, faults: int) -> list[tuple[str, int, int]]:
    """Per chain and per subtree below a branching: (name, tendons crossing it, the fewest it needs).

    >>> projection_rows(parse_topology("base:1 > (l:2[5@base-], r:2[4@base-])"), 1)
    [('base', 9, 4), ('l', 5, 5), ('r', 4, 5), ('base and below', 9, 8)]
    """
    t = topology
    rows = []
    for s, js in t.segments:
        rows.append((s, len(t.crossing(js)), len(js) + 2 * faults + 1))
    for s, js in t.segments:
        last = js[-1]
        if len(t.children[last]) > 1 or (t.parent[js[0]] < 0 and len(t.subtree(js[0])) > len(js)):
            sub = t.subtree(js[0])
            if len(sub) > len(js):
                rows.append((f"{s} and below", len(t.crossing(sub)), len(sub) + 2 * faults + 1))
    return rows
