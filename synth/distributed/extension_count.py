"""Count the labelled fault-tolerant patterns past the reach of a listing, by single-element extension.

Listing the classes of (4, 9, 1) is out of reach of one machine (172,123,907 classes;
docs/distributed.md), but their number of *labelled* patterns is not: every f-fault-tolerant
chirotope on m tendons is exactly one (f−1)-fault-tolerant parent on the first m−1 tendons plus
the signs of the minors holding the last tendon, and the number of such extensions depends only
on the parent's class (:mod:`synth.search.extend`). So

    count(n, m, f) = Σ over the classes c of (n, m−1, f−1)  |orbit(c)| · extensions(c)

is computed by (1) classifying the parents — the split classification of
:mod:`synth.distributed.classify`, in-process or on Dask — and (2) counting the extensions of the
parents in chunks, as independent tasks of :func:`synth.distributed.engine.run_tasks` (in-process,
``workers`` local processes or a ``scheduler``). Exact integer arithmetic throughout.

Every class has at most 2·m! labelled patterns (the tendon renumberings times the global sign),
so ``count / (2·m!)`` rounded up is a proved lower bound on the number of classes; it is the
number itself when no class has a symmetry (nearly all do not: the orbits found in a partial
classification of (4, 9, 1) average 725,654 of the 725,760 possible).

**A second split, by contraction** (``by="contraction"``): every f-fault-tolerant chirotope is
also exactly one f-fault-tolerant *contraction* of rank n−1 on the first m−1 tendons (the minors
holding tendon m) plus the signs of the minors without tendon m — a lifting
(:func:`synth.search.extend.count_liftings`) — so

    count(n, m, f) = Σ over the classes c of (n−1, m−1, f)  |orbit(c)| · liftings(c),

the same set cut along other lines (other parents, other signs searched). The two routes agreeing
is the "second, different split" check of a count; liftings also count f = 0 and reach sizes whose
deletion parents are too many to classify (e.g. (3, 10, 1) from the 18 classes of (2, 9, 1)).

With a time limit the run returns what it finished: the counts of the chunks done
(``complete`` False), never a total passed off as complete.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from math import factorial

import numpy as np

from synth.errors import InputError

#: Parents per task (about 15 s of work at (4, 9, 1) on one core; many more tasks than workers,
#: so that the load is balanced and a time limit loses little).
CHUNK = 400

#: Contractions per task of the count by contraction, at most: each has about 30 times the liftings
#: a deletion parent has extensions (about 1 s each at (4, 9, 1)), so chunks of 20 are about as
#: long; fewer contractions are spread over about :data:`LIFT_TASKS` tasks (one each at (3, 10, 2),
#: whose 9 contractions have 10⁷ liftings each), so that a time limit or a lost worker costs little.
LIFT_CHUNK = 20
LIFT_TASKS = 150


@dataclass(frozen=True)
class ExtensionCount:
    """Labelled count of the exact (n, m, f) patterns, by extension of the (n, m−1, f−1) classes
    (``by`` "deletion") or by lifting of the (n−1, m−1, f) classes (``by`` "contraction")."""

    dof: int
    tendons: int
    faults: int
    count: int                     # labelled patterns (of the parents done, when not complete)
    parent_classes: int            # classes of (n, m−1, f−1)
    parent_count: int              # their labelled patterns
    parents_done: int              # classes whose extensions were counted
    complete: bool
    stopped_by: str | None
    elapsed: float
    parent_seconds: float
    where: str = "in-process"
    tasks: tuple = field(default=(0, 0))      # (finished, total)
    fixed: tuple = ()                         # ((cycle type, sign, class size, Fix), ...) counted, g ≠ 1
    fixed_complete: bool = False              # every g ≠ 1 counted (those proved 0 at once included)
    parents_complete: bool = True             # the parents' classification finished
    by: str = "deletion"                      # "deletion": extensions; "contraction": liftings
    resumed: tuple = (0, 0)                   # (chunk counts, fixed-point counts) taken from a checkpoint

    def resume_check(self) -> dict | None:
        """What a resumed count took from its checkpoint without recounting it (None: nothing)."""
        chunks, fixed = self.resumed
        if not (chunks or fixed):
            return None
        return {"chunk_counts_from_checkpoint": chunks, "fixed_point_counts_from_checkpoint": fixed,
                "rechecked": "each record's integrity digest; each count a whole number within the "
                             "patterns its chunk (or symmetry) can have, a multiple of the gcd of the "
                             "chunk's orbit sizes; Burnside's sum divisible by the group order",
                "not_rechecked": "the counts themselves (not recounted)"}

    @property
    def parent_size(self) -> tuple[int, int, int]:
        """(dof, tendons, faults) of the parents: the deletion's or the contraction's."""
        if self.by == "contraction":
            return self.dof - 1, self.tendons - 1, self.faults
        return self.dof, self.tendons - 1, self.faults - 1

    @property
    def classes_lower_bound(self) -> int:
        """⌈count / (2·m!)⌉: every class has at most 2·m! labelled patterns (a proved bound)."""
        g = 2 * factorial(self.tendons)
        return -(-self.count // g)

    @property
    def classes(self) -> int | None:
        """The number of classes by Burnside's lemma (synth.search.burnside), or None if not complete."""
        if not (self.complete and self.fixed_complete):
            return None
        from synth.search.burnside import BurnsideCount
        return BurnsideCount(self.dof, self.tendons, self.faults, self.count,
                             tuple((ct, s, size, fix, True) for ct, s, size, fix in self.fixed), True).classes

    def to_json(self) -> dict:
        return {"criterion": "exact", "dof": self.dof, "tendons": self.tendons, "faults": self.faults,
                "method": "extension-count" if self.by == "deletion" else "lifting-count", "split": self.by,
                "count": self.count, "complete": self.complete,
                "stopped_by": self.stopped_by, "classes": self.classes,
                "classes_lower_bound": self.classes_lower_bound,
                "fixed_points": [{"cycle_type": list(ct), "sign": s, "class_size": size, "fixed": fix}
                                 for ct, s, size, fix in self.fixed if fix],
                "fixed_points_complete": self.fixed_complete,
                "parents": {**dict(zip(("dof", "tendons", "faults"), self.parent_size)),
                            "classes": self.parent_classes, "count": self.parent_count,
                            "done": self.parents_done, "complete": self.parents_complete,
                            "seconds": round(self.parent_seconds, 2)},
                "where": self.where, "tasks": list(self.tasks), "elapsed_s": round(self.elapsed, 2),
                "resume_check": self.resume_check()}


def count_chunk(n: int, m: int, faults: int, X: np.ndarray, orbits: np.ndarray,
                deadline_epoch: float | None = None, by: str = "deletion") -> tuple[int, int]:
    """Σ orbit · extensions (or liftings, ``by`` "contraction") over the parents X (rows of ±1), and
    how many were done before the deadline."""
    from synth.search.extend import count_until
    # one contraction's liftings can take minutes (at 10 tendons): the search itself stops at the
    # deadline, and a parent it did not finish is not counted
    until = None if deadline_epoch is None else time.monotonic() + (deadline_epoch - time.time())
    total, done = 0, 0
    for x, o in zip(X, orbits):
        if deadline_epoch is not None and time.time() > deadline_epoch:
            break
        c = count_until(x, n, m, faults, by == "contraction", until)
        if c is None:
            break
        total += int(o) * c
        done += 1
    return total, done


def fixed_points(n: int, m: int, faults: int, cycle_type: tuple, sign: int,
                 deadline_epoch: float | None = None) -> int | None:
    """A Burnside task: the patterns fixed by (a permutation of this cycle type, sign); None when
    the deadline (``time.time()``) passed first."""
    from synth.search.burnside import permutation_of
    from synth.search.extend import count_symmetric
    left = float("inf") if deadline_epoch is None else deadline_epoch - time.time()
    c, done = count_symmetric(n, m, faults, permutation_of(tuple(cycle_type)), sign,
                              deadline=time.monotonic() + left)
    return c if done else None


def count_by_extension(n: int, m: int, faults: int = 1, *, workers: int | None = None,
                       scheduler: str | None = None, time_limit: float | None = None,
                       progress: bool = False, chunk: int | None = None, resume: str | None = None,
                       by: str = "deletion") -> ExtensionCount:
    """Labelled count of the exact (n, m, faults) patterns (module docstring): ``by`` "deletion"
    (the default; ``faults`` ≥ 1) sums the extensions of the (n, m−1, faults−1) classes,
    "contraction" (``dof`` ≥ 3) the liftings of the (n−1, m−1, faults) classes.

    The classes are then counted exactly by Burnside's lemma (:mod:`synth.search.burnside`): one
    more task per conjugacy class of the symmetry group that can fix a pattern, run with the
    chunks (each stops at the time limit; an unfinished one leaves the classes uncounted).

    ``resume``: checkpoint file (JSON lines): each finished chunk of parents and fixed-point count
    is appended to it, and a rerun skips what it holds; the parents' classification is
    checkpointed to ``FILE.parents`` (:func:`synth.distributed.classify.classify`'s ``resume``).

    Examples
    --------
    >>> r = count_by_extension(3, 7, 1)
    >>> r.count, r.parent_classes, r.complete, r.classes
    (241920, 16, True, 30)
    >>> r = count_by_extension(3, 7, 1, by="contraction")       # the second split: 2 contractions
    >>> r.count, r.parent_classes, r.classes
    (241920, 2, 30)
    """
    from synth.distributed.classify import classify
    from synth.distributed.engine import Progress, check_where, run_tasks
    from synth.problem.spec import ProblemSpec
    from synth.signs.combinatorics import minor_index
    t0 = time.monotonic()
    ProblemSpec(n, m, faults=faults, time_limit=time_limit)          # the size rules, one wording
    check_where(workers, scheduler)
    if by not in ("deletion", "contraction"):
        raise InputError(f"--count-by: expected deletion or contraction, got {by!r}")
    if by == "deletion" and faults < 1:
        raise InputError(f"--count-only: counts by extension of the (faults − 1)-tolerant patterns, so "
                         f"needs --faults >= 1, got {faults}; count by contraction (--count-by contraction) "
                         f"or list the patterns instead", params=("faults",))
    if by == "contraction" and n < 3:
        raise InputError(f"--count-by contraction: the contractions have dof − 1 joints, so needs --dof >= 3, "
                         f"got {n}; count by deletion or list the patterns instead", params=("n",))
    from synth.signs.symmetry import MAX_TABULATED_TENDONS
    if m - 1 > MAX_TABULATED_TENDONS:
        raise InputError(f"--count-only: classifies the parents on m − 1 tendons by the orbit method, tabulated "
                         f"for at most {MAX_TABULATED_TENDONS}, so --tendons at most "
                         f"{MAX_TABULATED_TENDONS + 1}, got {m}", params=("m",))
    if chunk is not None and not (isinstance(chunk, int) and chunk >= 1):
        raise InputError(f"chunk: expected a whole number >= 1, got {chunk!r}")
    deadline = None if time_limit is None else time.time() + time_limit
    ck = _Checkpoint(resume, n, m, faults, chunk, by) if resume else None
    pn, pf = (n - 1, faults) if by == "contraction" else (n, faults - 1)
    try:
        parents = classify(pn, m - 1, pf, workers=workers, scheduler=scheduler, time_limit=time_limit,
                           progress=progress, keep=0, resume=None if resume is None else f"{resume}.parents")
    except BaseException:
        if ck is not None:
            ck.close()
        raise
    pr = parents.result
    t_par = time.monotonic() - t0
    labels = [tuple(S) for S in minor_index(pn, m - 1).sets.tolist()]
    X = np.array([[r[S] for S in labels] for r in pr.representatives], dtype=np.int8).reshape(-1, len(labels))
    O = np.array(pr.orbit_sizes, dtype=np.int64)
    if chunk is None:
        chunk = min(LIFT_CHUNK, max(1, -(-len(X) // LIFT_TASKS))) if by == "contraction" else CHUNK
    if ck is not None:
        ck.key["chunk"] = chunk
    if not pr.complete:
        if ck is not None:
            ck.close()
        return ExtensionCount(n, m, faults, 0, len(X), int(pr.count), 0, False, pr.stopped_by or "time",
                              time.monotonic() - t0, t_par, parents_complete=False, by=by)
    from synth.search.burnside import class_size, cycle_types, permutation_of
    from synth.search.extend import symmetric_tables
    totals = {"count": 0, "done": 0}
    held, fixed = {}, {}
    if ck is not None:
        try:
            held, fixed = ck.open(X, O, by)
        except BaseException:
            ck.close()
            raise
        totals["count"] = sum(c for c, _ in held.values())
        totals["done"] = sum(d for _, d in held.values())
    resumed = (len(held), len(fixed))
    # the symmetries g ≠ 1 to count: one per (cycle type, sign); those whose orbits on the minors
    # close with the wrong sign fix nothing (decided here, at once)
    todo_fixed = []
    for ct in cycle_types(m):
        for sg in (1, -1):
            if (ct == (1,) * m and sg == 1) or (ct, sg) in fixed:
                continue
            if symmetric_tables(n, m, faults, tuple(permutation_of(ct)), sg) is None:
                fixed[(ct, sg)] = 0
            else:
                todo_fixed.append((ct, sg))
    n_fixed = 2 * len(cycle_types(m)) - 1
    starts = [s for s in range(0, len(X), chunk) if s not in held]
    # the fixed-point tasks first: few, and the longest of them should not be the last to start
    tasks = [(f"fixed {','.join(map(str, ct))} {sg}", fixed_points, (n, m, faults, ct, sg, deadline))
             for ct, sg in todo_fixed]
    tasks += [(str(s), count_chunk, (n, m, faults, X[s:s + chunk], O[s:s + chunk], deadline, by)) for s in starts]
    prog = Progress(progress, f"exact ({n},{m},{faults}) {'extension' if by == 'deletion' else 'lifting'} count")

    finished = [0]              # tasks complete (a task cut by the time limit returns, unfinished)

    def on_result(name, r):
        if name.startswith("fixed "):
            _, ct, sg = name.split(" ")
            key = (tuple(int(c) for c in ct.split(",")), int(sg))
            if r is None:                  # stopped by the time limit: not counted
                return []
            fixed[key] = int(r)
            finished[0] += 1
            if ck is not None:
                ck.add_fixed(key, int(r))
            return []
        totals["count"] += r[0]
        totals["done"] += r[1]
        s = int(name)
        if r[1] == len(X[s:s + chunk]):
            finished[0] += 1
            if ck is not None:             # only whole chunks are kept
                ck.add(s, r[0], r[1])
        return []

    def show(done, total):
        prog(done, total, f"{totals['done']}/{len(X)} parents")

    try:
        run = run_tasks(tasks, on_result, workers=workers, scheduler=scheduler, deadline_epoch=deadline,
                        progress=show if progress else None)
    finally:
        prog.done()
        if ck is not None:
            ck.close()
    complete = totals["done"] == len(X)
    done_before = len(held) + n_fixed - len(todo_fixed)
    table = tuple((ct, sg, class_size(ct), fix) for (ct, sg), fix in sorted(fixed.items(), reverse=True))
    out = ExtensionCount(n, m, faults, totals["count"], len(X), int(pr.count), totals["done"], complete,
                         None if complete and len(fixed) == n_fixed else (run.stopped_by or "time"),
                         time.monotonic() - t0, t_par, run.where,
                         (finished[0] + done_before, run.total + done_before), table, len(fixed) == n_fixed,
                         by=by, resumed=resumed)
    if any(resumed):
        # counts read back: a fixed-point count above the whole count, or a Burnside sum that does not
        # divide, is the checkpoint's fault (an input error), not the program's
        from synth.errors import SolverError
        big = [fix for _, _, _, fix in table if complete and fix > out.count]
        if big:
            raise InputError(f"--resume {resume}: a fixed-point count {big[0]} exceeds the total count "
                             f"{out.count} (the checkpoint was edited); give a new file name")
        try:
            out.classes
        except SolverError as e:
            raise InputError(f"--resume {resume}: {str(e).removeprefix('internal: ')} (the checkpoint's "
                             f"counts were edited); give a new file name") from None
    return out


class _DigestMismatch(Exception):
    """A checkpoint record whose integrity digest does not match (raised and caught in _Checkpoint.open)."""


class _Checkpoint:
    """``--resume FILE`` of the extension count: a header naming the problem and the parents (their
    SHA-256), then one line per finished chunk {"first", "count", "done"}."""

    KIND = "synth-extension-count-checkpoint"

    def __init__(self, path: str, n: int, m: int, faults: int, chunk: int, by: str = "deletion"):
        from pathlib import Path

        from synth.distributed.checkpoint import AppendFile, _is_kind
        where = Path(path)
        if where.is_dir():           # checked before any work (the file itself is opened later)
            raise InputError(f"--resume {path}: is a directory; give a file name")
        if not where.parent.exists():
            raise InputError(f"--resume {path}: the folder {where.parent} does not exist")
        self.path, self.key = path, {"kind": self.KIND, "version": 2, "dof": n, "tendons": m, "faults": faults,
                                     "chunk": chunk}
        if by != "deletion":          # (a deletion checkpoint names no split)
            self.key["split"] = by
        if where.is_file() and where.stat().st_size > 0:
            self._check_header(where)
        self.file = None
        self._open = lambda header: AppendFile(path, header, "--resume", recognise=_is_kind(self.KIND),
                                               what="an extension-count checkpoint")

    def _check_header(self, where) -> None:
        """Refuse, before the parents are classified (and ``FILE.parents`` written), a file that is not
        an extension-count checkpoint, or one of another count (the parents' hash is checked later)."""
        import json
        with open(where, "rb") as fh:
            first = fh.readline()
        try:
            head = json.loads(first) if first.endswith(b"\n") else None
        except ValueError:
            head = None
        if not (isinstance(head, dict) and head.get("kind") == self.KIND):
            raise InputError(f"--resume {self.path}: not an extension-count checkpoint written by synth (its first "
                             f"line is not the header); give a new file name")
        # the chunk is known here only when given (an automatic one is compared in open())
        if (any(head.get(k) != v or type(head.get(k)) is not type(v)
                for k, v in self.key.items() if not (k == "chunk" and v is None))
                or ("split" in head) != ("split" in self.key)):
            raise InputError(f"--resume {self.path}: not the checkpoint of this count (its header differs: "
                             f"another size, split, chunk or version); give a new file")

    def open(self, X: np.ndarray, O: np.ndarray, by: str = "deletion") -> tuple[dict, dict]:
        """Create the file, or read its records: (first parent → (count, done), (cycle type, sign) →
        fixed patterns). Every record's digest, field types and bounds are checked (one-line
        :class:`InputError`): a chunk count is at most Σ orbit · 2^E over its parents (E: the signs an
        extension or lifting chooses) and a multiple of the gcd of their orbit sizes; a fixed-point
        count at most 2^C(m, n)."""
        import hashlib
        import json
        from math import comb, gcd

        from synth.distributed.checkpoint import new_run_key, record_digest, valid_run_key, whole_number
        h = hashlib.sha256(X.tobytes() + O.tobytes()).hexdigest()
        header = dict(self.key, parents=len(X), parents_sha256=h)
        self.file = self._open(json.dumps(dict(header, run_key=new_run_key())))
        try:
            first = json.loads(self.file.lines[0])
        except ValueError:
            first = None
        key = first.get("run_key") if isinstance(first, dict) else None
        if not valid_run_key(key) or json.dumps(first, sort_keys=True) != json.dumps(dict(header, run_key=key),
                                                                                      sort_keys=True):
            raise InputError(f"--resume {self.path}: not the checkpoint of this count (its header differs: "
                             f"another size, split, chunk, parents or version); give a new file")
        self.run_key, self._digest = key, record_digest
        held, fixed = {}, {}
        n, m = self.key["dof"], self.key["tendons"]
        chunk = self.key["chunk"]
        free = comb(m - 1, n) if by == "contraction" else comb(m - 1, n - 1)   # signs an extension chooses
        most_fixed = 1 << comb(m, n)
        for i, line in enumerate(self.file.lines[1:], 2):
            where = f"--resume {self.path}: line {i}"
            try:
                rec = json.loads(line)
                if not isinstance(rec, dict):
                    raise ValueError("not an object")
                if not (isinstance(rec.get("digest"), str) and rec["digest"] == record_digest(key, rec)):
                    raise _DigestMismatch
                if "fixed" in rec:
                    if not isinstance(rec["fixed"], list):
                        raise ValueError("'fixed' is not a list")
                    ct = tuple(whole_number(v, 1, m) for v in rec["fixed"])
                    sg = rec["sign"]
                    if type(sg) is not int or sg not in (1, -1):
                        raise ValueError("'sign' is not 1 or -1")
                    if sum(ct) != m or list(ct) != sorted(ct, reverse=True) or (ct, sg) in fixed:
                        raise ValueError("not a cycle type of this count, or given twice")
                    fixed[(ct, sg)] = whole_number(rec["count"], 0, most_fixed)
                    continue
                s = whole_number(rec["first"], 0, max(len(X) - 1, 0))
                d = whole_number(rec["done"], 0, chunk)
                c = whole_number(rec["count"], 0)
            except _DigestMismatch:
                raise InputError(f"{where}: its integrity digest does not match its fields (the file was "
                                 f"edited, truncated or belongs to another run); give a new file") from None
            except (ValueError, KeyError, TypeError) as e:
                raise InputError(f"{where}: not a chunk or fixed-point record ({str(e)[:80]}); "
                                 f"give a new file") from None
            if s % chunk or d != len(X[s:s + chunk]) or s in held:
                raise InputError(f"{where}: names a chunk this count does not have (or twice); give a new file")
            orbits = [int(o) for o in O[s:s + chunk].tolist()]
            g = 0
            for o in orbits:
                g = gcd(g, o)
            if c > sum(orbits) << free or (g and c % g):
                raise InputError(f"{where}: count {c} is not a possible count of its chunk (at most "
                                 f"Σ orbit · 2^{free} = {sum(orbits) << free}, a multiple of {g}); the file "
                                 f"was edited; give a new file")
            held[s] = (c, d)
        return held, fixed

    def add(self, first: int, count: int, done: int) -> None:
        import json
        rec = {"first": first, "count": count, "done": done}
        rec["digest"] = self._digest(self.run_key, rec)
        self.file.append(json.dumps(rec))

    def add_fixed(self, key: tuple, count: int) -> None:
        import json
        rec = {"fixed": list(key[0]), "sign": key[1], "count": count}
        rec["digest"] = self._digest(self.run_key, rec)
        self.file.append(json.dumps(rec))

    def close(self) -> None:
        if self.file is not None:
            self.file.close()
