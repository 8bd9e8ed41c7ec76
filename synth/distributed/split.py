"""Splitting the exact classification into independent tasks, each class owned by exactly one.

The in-process orbit search (:func:`synth.search.enumerate.enumerate_patterns`)
finds one pattern per class: lex-leader constraints keep the smallest image of
every orbit, and when the solver returns a pattern, every image of it that
satisfies those constraints is blocked. Classes are compared by their *key*,
the "negative" bits of the minors in colex order, and the canonical
representative of a class is its image with the smallest key
(:mod:`synth.signs.symmetry`).

**A task is a prefix.** Fix the first ``k`` key bits to a bit string P (unit
clauses). The first C(j, n) key bits are the minors inside tendons {1..j}, so P
speaks of the first j tendons only (j = the tendons its k bits touch). The
task P *owns* the classes whose canonical form starts with P, and counts only
those. The k-prefix of the canonical form is the smallest k-prefix of any
image of the pattern (the canonical form is the smallest image, and
lexicographic order compares prefixes first): call it P(x); it is the same for
the whole class.

*Each class is counted by exactly one task.* Its canonical form c has one
k-prefix P(c), so at most one task counts it. That task finds it: c satisfies
the lex-leader constraints and the units of P(c); the clauses a task adds
(blocking clauses, and the cuts below) exclude only patterns of classes the
task has already met, or patterns with an image whose prefix is below P —
never c, none of whose images goes below P(c). So c remains a solution of
task P(c) until its class is found there, exactly once (when it is found,
all its lex-leader images are blocked, as in-process). The union of the
tasks' classes is the in-process classification, without duplicates; each
merged class is checked to lie in the task owning its prefix.

*Foreign classes cost little.* Task P can also meet a pattern x of a class
owned by a smaller prefix (an image of x goes below P). It is not counted;
its lex-leader images are blocked and, lazily, cuts are added for every image
of x that goes below P: for the injection q of j tendons (the tendons π⁻¹
sends to {1..j}) and global sign s of that image, first below P at position i,
"the image agrees with P before i ⇒ its bit i is 1" (:func:`below_prefix_clauses`).
A cut removes every pattern whose same image goes below P in the same way, so
a task meets few foreign classes (about 5 % of its solver calls at (3, 8, 1)).
Adding all such cuts up front (for every injection) is the eager version of
the same constraint: hundreds of thousands of clauses at m = 9, seconds per
task, and slower solver calls.

**Which prefixes.** The k-prefix of a canonical form is the k-prefix of the
canonical form of a uniform chirotope on j elements (restriction to j tendons
keeps the chirotope axioms). :func:`candidate_prefixes` classifies the uniform
rank-n chirotopes on j elements (small: j ≤ 7) and keeps their distinct
k-prefixes; :func:`plan` drops the candidates no pattern satisfying the
criterion and the lex-leader constraints starts with (one SAT call each under
assumptions). Canonical forms start with long runs of zeros (most patterns
contain an "alternating" sub-configuration of many tendons), so k must reach
into the seventh tendon before the classes spread over many tasks:
:func:`choose_bits` takes the fewest bits giving :data:`TARGET_TASKS` candidates.

The task function :func:`classify_prefix` is a pure function of its inputs
(sizes, prefix, backend, deadline), so Dask may rerun it on another worker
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

#: Candidate prefixes the automatic split asks for (about a third of them own classes at (4, 8, 1) and
#: (3, 9, 2)): enough that the largest task holds about a fifth of the work, so two to a few dozen
#: workers stay busy; fewer bits leave one prefix (the alternating sub-configuration) most of it.
TARGET_TASKS = 60

#: Workers up to which the default split is kept: its largest task holds about a fifth of the work
#: (measured 21 % at (4, 8, 1), 17 % at (3, 9, 2)), so up to about 5 workers the tasks are balanced
#: (list scheduling in run order finishes them in 1.00 × total / workers at 2 workers) and more
#: tasks would only cost: each builds its own solver and meets foreign patterns again — at
#: (4, 8, 1) the 35-bit split's 110 tasks take a fifth more task time than the 22-bit split's 23
#: (largest task 8 % instead of 21 %; one run each on the loaded machine).
BALANCED_WORKERS = 5

#: Beyond :data:`BALANCED_WORKERS`, candidate prefixes asked for per worker (about a third of the
#: candidates become tasks: some ten tasks per worker; at most all the 7-tendon key bits).
TARGET_PER_WORKER = 32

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


def parse_signs_many(texts, size: int) -> np.ndarray:
    """:func:`parse_signs` of every text at once: a (len(texts), size) int8 array (same errors)."""
    texts = list(texts)
    if any(len(t) != size for t in texts):
        parse_signs(next(t for t in texts if len(t) != size), size)
    try:
        raw = np.frombuffer("".join(texts).encode("ascii"), dtype=np.uint8).reshape(len(texts), size)
    except UnicodeEncodeError:
        raw = None
    if raw is None or not np.isin(raw, (ord("+"), ord("-"))).all():
        for t in texts:
            parse_signs(t, size)      # raises for the first bad one
    return np.where(raw == ord("+"), 1, -1).astype(np.int8)


# ---------------------------------------------------------------------------
# Candidate prefixes
# ---------------------------------------------------------------------------

@lru_cache(maxsize=32)
def _chirotope_classes(n: int, j: int) -> tuple[np.ndarray, ...]:
    """Canonical forms of the uniform rank-n chirotopes on j elements (no fault condition)."""
    from synth.search import add_symmetry_breaking, encode_exact, make_backend
    from synth.signs.symmetry import symmetry_group
    if j == n:
        return (np.ones(1, dtype=np.int8),)
    enc = encode_exact(n, j, 0)
    enc.cards = []                        # chirotope axioms only: sub-configurations need not tolerate faults
    add_symmetry_breaking(enc, n, j)
    G = symmetry_group(n, j)
    be = make_backend(enc, "sat")
    out = []
    try:
        while True:
            x = be.solve(None)
            if x is None:                 # interrupted (Ctrl-C): no partial classification may be cached
                raise KeyboardInterrupt
            if x is False:
                break
            canon, _, members = G.analyse(x, compiled=False)
            for y in members:
                be.block(y)
            out.append(canon)
    finally:
        be.close()
    return tuple(out)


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


def target_tasks(workers: int | None) -> int:
    """Candidate prefixes the automatic split asks for on ``workers`` workers (None: in-process)."""
    if not workers or workers <= BALANCED_WORKERS:
        return TARGET_TASKS
    return max(TARGET_TASKS, TARGET_PER_WORKER * workers)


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


@lru_cache(maxsize=16)
def _cut_tables(n: int, m: int, k: int):
    """(literals, |literal| − 1, literal > 0) of the first k key bits of every injection's image (cached)."""
    L = np.ascontiguousarray(_image_literals(n, m, key_tendons(n, k))[:, :k])
    return L, np.ascontiguousarray((np.abs(L) - 1).astype(np.intp)), L > 0


def prefix_units(n: int, m: int, prefix: str) -> list[list[int]]:
    """Unit clauses: the pattern's own key starts with ``prefix``."""
    from synth.signs.symmetry import symmetry_group
    G = symmetry_group(n, m)
    return [[-(int(G.key_order[p]) + 1) if c == "1" else int(G.key_order[p]) + 1] for p, c in enumerate(prefix)]


def below_prefix_clauses(n: int, m: int, prefix: str, x: np.ndarray) -> list[list[int]]:
    """Clauses "no image's key starts below ``prefix``" for the images of x that do (lazily added).

    For each injection q of j tendons and global sign s whose image of ``x`` has a k-prefix below P,
    first differing at position i (image bit 0, P_i = 1): the clause "the image agrees with P
    before i ⇒ its bit i is 1" over the literals of that image. Every pattern of a class owned by
    P satisfies all of them (no image of it goes below P); ``x`` violates each.

    The compiled depth-first search :meth:`synth.signs.symmetry.SymmetryGroup.below_prefix_cuts`
    (it visits only partial maps that agree with P so far); :func:`below_prefix_clauses_numpy`
    (every injection at once) without numba, and in the tests.
    """
    from synth.signs.symmetry import symmetry_group
    pre = np.array([c == "1" for c in prefix], dtype=np.uint8)
    cuts = symmetry_group(n, m).below_prefix_cuts(np.asarray(x, dtype=np.int8), pre)
    if cuts is None:
        return below_prefix_clauses_numpy(n, m, prefix, x)
    return [list(c) for c in cuts]


def below_prefix_clauses_numpy(n: int, m: int, prefix: str, x: np.ndarray) -> list[list[int]]:
    """:func:`below_prefix_clauses` by evaluating the images of all injections of j tendons at once."""
    k = len(prefix)
    L, A, pos = _cut_tables(n, m, k)
    P = np.array([c == "1" for c in prefix], dtype=bool)
    t = (np.asarray(x)[A] > 0) == pos                    # image bit ("negative") for s = +1
    s = np.where(t[:, 0], -1, 1)                          # P starts with 0: only the image with bit 0 = 0 can go below
    t ^= t[:, :1]
    if k <= 64:                                           # keys as big-endian integers (always, here)
        buf = np.zeros((len(t), 8), dtype=np.uint8)
        buf[:, :-(-k // 8)] = np.packbits(t, axis=1)
        pbuf = np.zeros(8, dtype=np.uint8)
        pbuf[:-(-k // 8)] = np.packbits(P)
        rows = np.flatnonzero(buf.view(">u8")[:, 0] < pbuf.view(">u8")[0])
    else:
        diff = t != P[None, :]
        first = diff.argmax(axis=1)
        rows = np.flatnonzero(diff.any(axis=1) & P[first])
    out: set = set()
    if not len(rows):
        return []
    first = (t[rows] != P[None, :]).argmax(axis=1)       # first difference: image 0 where P has 1
    Ls = L[rows] * s[rows, None]
    D = np.where(P[None, :], -Ls, Ls)                     # "image bit u differs from P_u"
    for i in np.unique(first).tolist():                   # clauses of i + 1 literals, all at once
        sel = first == i
        C = np.sort(np.concatenate([D[sel, :i], Ls[sel, i:i + 1]], axis=1), axis=1)
        out.update(map(tuple, np.unique(C, axis=0).tolist()))
    return [list(c) for c in sorted(out)]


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
    foreign: int = 0


    def to_json(self) -> dict:
        """The checkpoint record (a slice of a task: its new classes; ``complete`` on the task's last one)."""
        return {"prefix": self.prefix, "complete": self.complete, "representatives": list(self.representatives),
                "orbit_sizes": list(self.orbit_sizes), "solver_calls": self.solver_calls,
                "elapsed_s": round(self.elapsed, 3), "stopped_by": self.stopped_by,
                "foreign": self.foreign}


def classify_prefix(n: int, m: int, faults: int, prefix: str, backend: str = "sat",
                    deadline_epoch: float | None = None, known: tuple = (),
                    slice_seconds: float | None = None) -> TaskResult:
    """Classify the exact (n, m, faults) patterns whose canonical key starts with ``prefix`` (a pure task).

    ``deadline_epoch``: wall-clock seconds (``time.time()``) after which the task stops and returns
    what it found with ``complete`` False (wall clock, so that a deadline set by the client means
    the same on another machine).

    ``known``: classes of this prefix found by earlier slices of the task (canonical forms as text);
    their images with the prefix are blocked first and they are not reported again, so a task can
    be continued where it stopped. ``slice_seconds``: stop after this long (``stopped_by``
    "slice") so that the caller can checkpoint and continue it; the result holds the new classes.
    """
    import socket

    from synth.search import make_backend
    from synth.signs.symmetry import symmetry_group
    t0 = time.monotonic()
    deadline = None if deadline_epoch is None else t0 + (deadline_epoch - time.time())
    G = symmetry_group(n, m)
    k = len(prefix)
    be = make_backend(_task_encoding(n, m, faults), backend)
    for u in prefix_units(n, m, prefix):
        _add_clause(be, u)
    reps, sizes, seen = [], [], set()
    calls, complete, stopped, foreign = 0, False, None, 0
    pre = np.array([c == "1" for c in prefix], dtype=np.uint8)
    try:
        for text in known:
            y = parse_signs(text, G.N)
            if y[G.key_order[0]] < 0 or bits_text(y[G.key_order[:k]] < 0) != prefix:
                raise SolverError(f"internal: task {prefix} was given a known class of another prefix")
            for z in G.prefix_members(y, pre):
                be.block(z)
            seen.add(y.tobytes())
        stop = deadline
        if slice_seconds is not None:
            t1 = time.monotonic()        # the slice starts after the known classes are blocked
            stop = t1 + slice_seconds if deadline is None else min(deadline, t1 + slice_seconds)
        while True:
            calls += 1
            # the slice ends only after a new class (so every slice makes progress: the foreign
            # patterns met and their cuts are not carried over to the next slice)
            x = be.solve(stop if reps else deadline)
            if x is None:
                stopped = "time" if stop == deadline else "slice"
                break
            if x is False:
                complete = True
                break
            got = G.analyse_prefix(x, pre)
            if got is None:
                # another task's class (an image of x goes below the prefix): block its images with
                # this prefix, and exclude every pattern with an image below the prefix like this one
                for y in G.prefix_members(x, pre):
                    be.block(y)
                cuts = below_prefix_clauses(n, m, prefix, x)
                if not cuts:
                    raise SolverError(f"internal: task {prefix}: the orbit search put a pattern below the "
                                      "prefix, the cut search found no image there")
                for c in cuts:
                    _add_clause(be, c)
                foreign += 1
                continue
            canon, stab, members = got
            if not (members == x).all(axis=1).any():
                raise SolverError("internal: the solver's pattern violates the lex-leader constraints or the prefix "
                                  "it was given (encoding and symmetry tables disagree)")
            own = bits_text(canon[G.key_order[:k]] < 0)
            if own != prefix:
                raise SolverError(f"internal: task {prefix} met a class whose canonical form starts with "
                                  f"{own}, not the task's prefix (the symmetry tables are wrong)")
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
                      time.monotonic() - t0, stopped, socket.gethostname(), foreign)


def warm_up(n: int, m: int, faults: int) -> None:
    """Build what the tasks of (n, m, faults) share — symmetry tables, encoding, compiled searches
    (loaded from numba's cache) — in this process, so that worker processes forked from it start warm."""
    from synth.signs.symmetry import WHOLE_GROUP_SCAN_MAX, symmetry_group
    G = symmetry_group(n, m)
    _task_encoding(n, m, faults)
    if m > WHOLE_GROUP_SCAN_MAX:
        x = np.ones(G.N, dtype=np.int8)
        G.prefix_members(x, np.zeros(0, dtype=np.uint8))
        G.below_prefix_cuts(x, np.zeros(1, dtype=np.uint8))


@lru_cache(maxsize=4)
def _task_encoding(n: int, m: int, faults: int):
    """The exact criterion with the lex-leader constraints, built once per worker process (not modified:
    a task adds its prefix and blocking clauses to its own solver)."""
    from synth.search import add_symmetry_breaking, encode_exact
    enc = encode_exact(n, m, faults)
    add_symmetry_breaking(enc, n, m)
    return enc


def _add_clause(be, clause: list[int]) -> None:
    """Add one clause (DIMACS literals over the sign variables) to a backend of :func:`make_backend`."""
    if be.name == "sat":
        be.s.add_clause(clause)
    else:
        z3 = be.z3
        be.s.add(z3.Or([be.v[v] if v > 0 else z3.Not(be.v[-v]) for v in clause]))


def can_fork_planner() -> bool:
    """Whether :class:`BackgroundPlan` may fork: Linux, and no thread but synth's own (``synth-*``: the
    Ctrl-C watcher, the SAT deadline watchdog), so that no lock the planner needs can be held by a
    thread that does not exist in the child."""
    import os
    import sys
    import threading
    if not (sys.platform.startswith("linux") and hasattr(os, "fork")):
        return False
    me = threading.current_thread()
    return all(t is me or t.name.startswith("synth-") for t in threading.enumerate())


class BackgroundPlan:
    """:func:`plan` computed in a forked child process while the caller does something else.

    The driver of a Dask run starts its cluster (importing Dask, starting the scheduler, forking
    the workers: about half a second) while a child forked just before lists the prefixes (the
    sub-configuration classification and one SAT call per candidate: about as long), so that the
    two overlap on a machine with two or more cores. The child only computes; it sends the plan
    back through a pipe (pickled) and exits. The result is exactly :func:`plan`'s: if the child
    fails in any way (an error, killed, a plan for another target), :meth:`result` runs
    :func:`plan` in this process — which gives the same plan or raises the same error.

    Fork before any thread that is not synth's own exists (:func:`can_fork_planner`): the caller
    checks, and plans in-process otherwise.
    """

    def __init__(self, n: int, m: int, faults: int, bits: int | None, target: int):
        import os
        import signal
        self.args = (n, m, faults, bits, target)
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:                                   # the child: compute, send, exit (no cleanup)
            code = 1
            try:
                os.close(r)
                signal.signal(signal.SIGINT, signal.SIG_IGN)       # the parent decides; it kills this one
                import pickle
                data = pickle.dumps(plan(*self.args), protocol=pickle.HIGHEST_PROTOCOL)
                view = memoryview(data)
                while view:
                    view = view[os.write(w, view):]
                code = 0
            except BaseException:                      # noqa: BLE001 - exit 1, "no plan": the parent plans itself
                code = 1
            finally:
                os._exit(code)
        os.close(w)
        self.pid, self.fd = pid, r
        #: whether :meth:`result` returned the child's plan (False: computed in this process)
        self.from_child = False

    def result(self, target: int | None = None) -> SplitPlan:
        """The plan (waits for the child); ``target``: the candidate prefixes now wanted (another
        value than the child was given: the plan is computed here)."""
        import os
        import pickle
        import select
        data, eof = bytearray(), False
        try:
            # a first (soft) Ctrl-C does not stop the child (it ignores SIGINT and plans to the end,
            # as an in-process plan would); a KeyboardInterrupt here kills it. Short waits, so that
            # this thread runs the signal handlers soon whichever thread the signal reached.
            while target is None or target == self.args[4]:
                if not select.select([self.fd], [], [], 0.05)[0]:
                    continue
                chunk = os.read(self.fd, 1 << 16)
                if not chunk:
                    eof = True
                    break
                data += chunk
        finally:
            status = self.close(wait=eof)
        if eof and status == 0 and data:
            self.from_child = True
            return pickle.loads(bytes(data))
        n, m, faults, bits, old = self.args
        return plan(n, m, faults, bits, old if target is None else target)

    def close(self, wait: bool = False) -> int | None:
        """Collect the child (``wait``: it has sent everything and is exiting; else it is killed
        first); its exit status, or None."""
        import os
        import signal
        if self.pid is None:
            return None
        status = None
        try:
            if not wait:
                os.kill(self.pid, signal.SIGKILL)
            status = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        except (ChildProcessError, ProcessLookupError):
            pass
        finally:
            self.pid = None
            os.close(self.fd)
        return status


@dataclass(frozen=True)
class SplitPlan:
    """The tasks of one classification: sizes, key bits, the candidate prefixes and the tasks (ascending).

    ``prefixes``: candidates that some pattern satisfying the lex-leader constraints and the
    criterion starts with (the others own no class and are not run); ``candidates``: how many
    prefixes the sub-configurations allowed.
    """

    dof: int
    tendons: int
    faults: int
    bits: int
    prefixes: tuple = field(default_factory=tuple)
    candidates: int = 0


def plan(n: int, m: int, faults: int, bits: int | None = None, target: int = TARGET_TASKS) -> SplitPlan:
    """The prefix tasks for (n, m, faults): ``bits`` key bits (default :func:`choose_bits` for ``target``).

    A candidate prefix is kept when the criterion with the lex-leader constraints has a pattern
    starting with it (one SAT call under assumptions each): the canonical form of a class owned by
    the prefix would be such a pattern, so a dropped prefix owns nothing.
    """
    from synth.search import make_backend
    k = choose_bits(n, m, target) if bits is None else bits
    cands = candidate_prefixes(n, m, k)
    be = make_backend(_task_encoding(n, m, faults), "sat")     # the tasks' encoding (built once, shared)
    try:
        keep = tuple(p for p in cands if be.s.solve(assumptions=[u[0] for u in prefix_units(n, m, p)]))
    finally:
        be.close()
    return SplitPlan(n, m, faults, k, keep, len(cands))
