"""The exact classification split into prefix tasks, run in-process or on Dask, checkpointed, merged.

:func:`classify` is the driver: plan the prefixes (:mod:`synth.distributed.split`), skip the tasks a
checkpoint already holds, run the rest (:func:`synth.distributed.engine.run_tasks`), append each
finished task to the checkpoint, then merge and re-check. The merged result is a
:class:`synth.search.enumerate.PatternSearch` like the in-process one, with the classes in
*canonical order* (ascending key, see :func:`canonical_order`), so that a split run and an in-process
run are compared field by field.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from synth.distributed.engine import (
    Progress,
    RunSummary,
    check_where,
    forks_local_workers,
    run_tasks,
)
from synth.distributed.split import (
    BackgroundPlan,
    TaskResult,
    can_fork_planner,
    classify_prefix,
    parse_signs_many,
    plan,
    target_tasks,
    warm_up,
)
from synth.errors import InputError, SolverError

#: Seconds a prefix task runs before its new classes are checkpointed and it is continued (with ``resume``).
SLICE_SECONDS = 300.0

#: Patterns verified at once by :func:`verify_classes` (bounds the (patterns × hyperplanes × tendons) array).
VERIFY_CHUNK = 4096


@dataclass(frozen=True)
class SplitClassification:
    """A split classification: the merged ``result`` and how it was run.

    ``bits``: key bits fixed per task; ``tasks``: prefixes; ``resumed``: tasks taken from the
    checkpoint; ``run``: how the remaining tasks ran (:class:`synth.distributed.engine.RunSummary`);
    ``empty``: tasks that own no class; ``finished``: tasks complete, those from the checkpoint
    included (a task stopped by the time limit returns what it found but is not complete);
    ``startup``: seconds spent starting the local cluster
    (``workers``: importing Dask, building what the tasks share in this process when the workers
    are forked from it, starting the scheduler and the workers) or connecting to the scheduler.
    """

    result: object
    bits: int
    tasks: int
    resumed: int
    run: RunSummary
    empty: int
    checkpoint: str | None = None
    startup: float = 0.0
    finished: int = 0
    rechecked: int = 0
    unread: int = 0              # checkpoint tasks the time limit left un-re-checked (not counted)

    def resume_check(self) -> dict | None:
        """What a resumed run re-checked of the checkpoint and what it took from it (None: not resumed)."""
        if self.checkpoint is None:
            return None
        return {"classes_rechecked": self.rechecked,
                "rechecked": "each class read back: canonical, fault tolerant, distinct, in its task's "
                             "prefix; orbit sizes re-derived as |G|/|Stab|",
                "tasks_from_checkpoint": self.resumed,
                "tasks_not_reached": self.unread,
                "not_rechecked": "that each task the checkpoint marks complete found all its classes "
                                 "(its records' integrity digests are checked; the search is not rerun)"}

    def to_json(self, result_json: dict | None = None) -> dict:
        """The result's JSON (``result_json`` if the caller has it already) with a ``split`` entry."""
        j = self.result.to_json() if result_json is None else result_json
        j["split"] = {"bits": self.bits, "tasks": self.tasks, "resumed": self.resumed, "empty": self.empty,
                      "finished": self.finished, "where": self.run.where,
                      "workers": self.run.workers, "checkpoint": self.checkpoint,
                      "resume_check": self.resume_check()}
        return j


def check_split_request(criterion: str, method: str = "auto", limit=None, drop="") -> None:
    """The split classification's preconditions, as one-line errors (before any work)."""
    if criterion != "exact":
        raise InputError("--workers/--scheduler/--resume/--split-bits: the split classification needs the exact "
                         "criterion (add --criterion exact; the paper's criterion is not symmetric)")
    if method == "plain":
        raise InputError("--method plain: the split classification uses the orbit method (drop --method)")
    if limit is not None:
        raise InputError("--limit: not available with the split classification (use --time-limit)")
    if drop:
        raise InputError("--drop: only the paper criterion disregards minors")


def split_row(s: SplitClassification) -> tuple[str, str]:
    """The ``split`` line of ``synth patterns``' text output."""
    run = s.run
    text = (f"{s.tasks} prefix tasks of {s.bits} key bits ({s.empty} own no class), {s.finished} finished"
            + (f" ({s.resumed} from {s.checkpoint})" if s.resumed else "") + f", {run.where}")
    if s.resumed or s.rechecked:
        text += (f"; resumed: {s.rechecked} classes re-checked (canonical, fault tolerant, distinct, orbit "
                 f"sizes re-derived), not re-checked: that the {s.resumed} tasks marked complete in the "
                 f"checkpoint found all their classes")
    if s.unread:
        text += f"; {s.unread} checkpoint task(s) not re-checked before the time limit (not counted)"
    return "split", text


def sort_key(G, x: np.ndarray) -> bytes:
    """Sort key of a sign vector: its key bits (colex "negative" bits) as bytes."""
    return (np.asarray(x)[G.key_order] < 0).astype(np.uint8).tobytes()


def key_sort(G, X: np.ndarray) -> np.ndarray:
    """The row order of ascending :func:`sort_key` (stable): ``sorted(range(len(X)), key=sort_key)`` at once."""
    X = np.asarray(X).reshape(-1, G.N)
    if not len(X):
        return np.zeros(0, dtype=np.intp)
    B = X[:, G.key_order] < 0
    return np.lexsort(B.T[::-1])                 # np.lexsort: the last key is the primary one


def _as_dicts(variables, X) -> list[dict]:
    """Sign vectors as {minor: sign} dicts (the :class:`PatternSearch` form)."""
    return [dict(zip(variables, x)) for x in np.asarray(X).tolist()]


def canonical_order(r, keep: int | None = None):
    """``r`` (an exact orbit-method :class:`PatternSearch`) with its classes sorted by ascending key.

    The in-process search lists classes in the order the solver found them; a split run finds them
    in another order. Sorted, both list the same representatives in the same order. ``patterns`` is
    re-listed from the sorted representatives (their orbits, in order, up to ``keep`` or the old length).
    """
    from synth.signs.symmetry import symmetry_group
    G = symmetry_group(r.dof, r.tendons)
    V = r.variables
    X = [np.array([p[S] for S in V], dtype=np.int8) for p in r.representatives]
    order = key_sort(G, np.array(X, dtype=np.int8).reshape(-1, G.N)).tolist()
    reps = [r.representatives[i] for i in order]
    sizes = [r.orbit_sizes[i] for i in order]
    cap = len(r.patterns) if keep is None else keep
    listed: list = []
    for i in order:
        if len(listed) >= cap:
            break
        listed.extend(G.orbit(X[i], cap - len(listed)))
    return replace(r, representatives=reps, orbit_sizes=sizes,
                   patterns=_as_dicts(V, np.array(listed[:cap], dtype=np.int8).reshape(-1, G.N)))


def verify_classes(n: int, m: int, faults: int, X: np.ndarray) -> None:
    """Re-check merged classes without the solver: distinct, canonical, uniform chirotopes, f-fault tolerant.

    Raises :class:`SolverError` (an internal error) when a check fails.
    """
    from synth.signs.chirotope import chirotope_mask
    from synth.signs.combinatorics import minor_index
    from synth.signs.symmetry import symmetry_group
    if not len(X):
        return
    if len({x.tobytes() for x in X}) != len(X):
        raise SolverError("internal: the split found a class twice (two tasks own the same canonical form)")
    mi = minor_index(n, m)
    for a in range(0, len(X), VERIFY_CHUNK):
        Y = X[a:a + VERIFY_CHUNK]
        if not chirotope_mask(Y, n, m).all():
            raise SolverError("internal: a representative violates a Grassmann–Plücker relation")
        sides = Y[:, mi.ext_safe] * mi.ext_sign[None]
        low = np.minimum((sides > 0).sum(axis=2), (sides < 0).sum(axis=2)).min(axis=1)
        if (low < faults + 1).any():
            raise SolverError(f"internal: a representative does not tolerate {faults} fault(s)")
    G = symmetry_group(n, m)
    if not (X[:, G.key_order[0]] > 0).all():
        raise SolverError("internal: a representative is not normalised (D_{1…n} < 0)")


def recheck_resumed(n: int, m: int, faults: int, ck, path, deadline: float | None = None) -> dict[str, tuple]:
    """Re-check the classes a checkpoint holds before they are counted; prefix → re-derived orbit sizes.

    ``deadline`` (``time.monotonic()``): tasks not reached by then are left out of the result (the
    caller counts them as not done: about 1–2 ms a class at 8–9 tendons).

    Every class read back is parsed, checked distinct, a uniform chirotope, ``faults``-fault
    tolerant, canonical (its own smallest image) and owned by its task's prefix, and its orbit
    size is re-derived as |G| / |Stab| from its stabiliser and compared with the file's. Any
    failure is a one-line :class:`InputError` naming the line. Not re-derived: that a task marked
    complete found all its classes (that needs the task's search again).
    """
    from synth.signs.symmetry import symmetry_group
    G = symmetry_group(n, m)
    out: dict[str, tuple] = {}
    allx = []
    for pre, rec in ck.records.items():
        if deadline is not None and time.monotonic() > deadline:
            break
        lines = ck.lines.get(pre, [])
        texts = rec["representatives"]
        try:
            X = parse_signs_many(texts, G.N)
        except ValueError as e:
            raise InputError(f"--resume {path}: line {lines[0] if lines else '?'}: a malformed pattern "
                             f"({str(e)[:80]}); give a new file name") from None
        sizes = []
        for j, x in enumerate(X):
            canon, stab = G.analyse(x, members=False)[:2]
            where = f"--resume {path}: line {lines[j] if j < len(lines) else '?'}"
            if not np.array_equal(canon, x):
                raise InputError(f"{where}: representative {j + 1} of task {pre} is not the canonical form of "
                                 f"its class (the file was edited); give a new file name")
            if "".join("1" if v < 0 else "0" for v in x[G.key_order[:len(pre)]].tolist()) != pre:
                raise InputError(f"{where}: representative {j + 1} does not start with its task's prefix "
                                 f"{pre} (the file was edited); give a new file name")
            size = G.order // int(stab)
            if rec["orbit_sizes"][j] != size:
                raise InputError(f"{where}: orbit size {rec['orbit_sizes'][j]} of task {pre}, but its "
                                 f"representative's stabiliser gives |G|/|Stab| = {G.order}/{int(stab)} = "
                                 f"{size} (the file was edited); give a new file name")
            sizes.append(size)
        out[pre] = tuple(sizes)
        allx.append(X)
    if allx:
        try:
            verify_classes(n, m, faults, np.concatenate(allx))
        except SolverError as e:
            raise InputError(f"--resume {path}: {str(e).removeprefix('internal: ')} — the checkpoint's "
                             f"classes fail the re-check (the file was edited); give a new file name") from None
    return out


def classify(n: int, m: int, faults: int = 1, *, workers: int | None = None, scheduler: str | None = None,
             bits: int | None = None, backend: str = "auto", time_limit: float | None = None,
             progress: bool = False, resume: str | None = None, keep: int | None = None,
             on_task=None, slice_seconds: float | None = None) -> SplitClassification:
    """Classify the exact (n, m, faults) patterns by prefix tasks (in-process, ``workers`` local, or ``scheduler``).

    Parameters
    ----------
    n, m, faults : joints, tendons (at most 9: the orbit method), failures to tolerate.
    workers : start a :class:`distributed.LocalCluster` of this many worker processes.
    scheduler : address of a running Dask scheduler (``tcp://host:8786``).
    bits : key bits fixed per task (default: :func:`synth.distributed.split.choose_bits`, asking for
        more prefixes on more workers: :func:`synth.distributed.split.target_tasks`).
    backend : ``"sat"``/``"auto"`` or ``"z3"``.
    time_limit : seconds; unfinished tasks are cancelled, ``complete`` False.
    resume : checkpoint file (JSON lines): created if missing, else its finished tasks are skipped.
    keep : labelled patterns listed (default ``SearchSettings.pattern_list_cap``).
    on_task : called as ``on_task(task_result)`` in the driver after each finished task (or slice
        of one) is checkpointed (a hook for callers and tests; a KeyboardInterrupt raised there
        stops the run like Ctrl-C).
    slice_seconds : a task stops after this long, its new classes are checkpointed and it is
        continued (the classes found so far blocked first), so that an interrupted run loses at
        most a slice per worker; default :data:`SLICE_SECONDS` with ``resume``, else no slices.

    Examples
    --------
    >>> s = classify(3, 6, 1)
    >>> s.result.classes, s.result.count, s.result.complete
    (1, 120, True)
    """
    from synth.problem.spec import ProblemSpec
    from synth.search.enumerate import BACKENDS, PatternSearch
    from synth.settings import SearchSettings
    from synth.signs.symmetry import MAX_TABULATED_TENDONS, symmetry_group
    t0 = time.monotonic()
    ProblemSpec(n, m, faults=faults, time_limit=time_limit)      # the size rules, one wording
    check_where(workers, scheduler)
    if m > MAX_TABULATED_TENDONS:
        raise InputError(f"m: the split classification uses the orbit method, tabulated for at most "
                         f"{MAX_TABULATED_TENDONS} tendons, got {m}", params=("m",))
    if backend not in BACKENDS:
        raise InputError(f"--backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if keep is not None and keep < 0:
        raise InputError(f"keep: expected a count >= 0, got {keep}")
    ck = None
    if resume:
        from synth.distributed.checkpoint import ClassificationCheckpoint
        ck = ClassificationCheckpoint(resume, n, m, faults, "exact", bits)
        bits = ck.bits if bits is None else bits
    session = None
    startup = 0.0
    background = None
    warm = (warm_up, (n, m, faults))
    ts = time.monotonic()
    if workers is not None and can_fork_planner():
        # a local cluster: a child forked now lists the prefixes while this process starts the
        # cluster (the workers are forked from this one, so the child is forked first)
        background = BackgroundPlan(n, m, faults, bits, target_tasks(workers))
        if forks_local_workers():
            # the workers will be forked from this process: build what the tasks share (tables,
            # encoding, the compiled searches numba loads) here, once, while the child plans, and
            # the workers inherit it. Dask is imported first: a core the child has left idle then
            # does the cluster's start, not half the warm-up. Measured at (4, 8, 1) on 2 cores: the
            # two workers' own warm-ups (half a CPU-second each, with the child planning on the
            # same cores) made the run about 0.2 s (5 %) longer.
            try:
                import distributed  # noqa: F401 - imported now, used by open_session below
                warm_up(n, m, faults)
            except BaseException:           # Ctrl-C here: the child is killed, nothing left open
                background.close()
                if ck is not None:
                    ck.close()
                raise
            warm = None
    if workers is not None or scheduler:
        # connect first (a local cluster's worker processes are forked from this one, with its
        # imports), and have every worker build the tables, encoding and compiled searches the
        # tasks share (workers not forked from a warm driver by a pinned call, or as they start)
        # while the prefixes are listed (by the child above, or here after connecting): planning
        # and warming up overlap
        from synth.distributed.engine import open_session
        try:
            session = open_session(workers, scheduler, warm=warm,
                                   deadline_epoch=None if time_limit is None
                                   else time.time() + time_limit - (time.monotonic() - t0))
        except BaseException:
            if background is not None:
                background.close()
            if ck is not None:
                ck.close()
            raise
        startup = time.monotonic() - ts
    try:
        # more workers, more (smaller) tasks (counted now); a resumed run keeps the checkpoint's bits
        target = target_tasks(None if session is None else len(session.client.scheduler_info().get("workers", {})))
        p = plan(n, m, faults, bits, target) if background is None else background.result(target)
    except BaseException:
        if background is not None:
            background.close()
        if session is not None:
            session.close()
        if ck is not None:
            ck.close()
        raise
    G = symmetry_group(n, m)
    N = G.N
    found: dict[str, tuple] = {}         # prefix → (reps text, sizes, complete, calls)
    resumed = 0
    rechecked = 0
    unread: set = set()                  # checkpoint tasks the time limit left un-re-checked
    if ck is not None:
        try:
            ck.open(p.bits, G.order)
            unknown = [pre for pre in ck.records if pre not in set(p.prefixes)]
            if unknown:
                raise InputError(f"--resume {resume}: records for prefixes this split does not have "
                                 f"(e.g. {unknown[0]}); the file belongs to another version")
            # re-checked within the time limit (less the reserve for the merge below); a task not
            # reached is neither counted nor rerun (the file marks it complete): the result is incomplete
            budget = None if time_limit is None else t0 + time_limit - min(0.5 * time_limit, 0.1 * time_limit + 1.0)
            sizes_of = recheck_resumed(n, m, faults, ck, resume, budget)
        except BaseException:
            ck.close()
            if session is not None:
                session.close()
            raise
        for pre, rec in ck.records.items():
            if pre not in sizes_of:
                unread.add(pre)
                continue
            found[pre] = (tuple(rec["representatives"]), sizes_of[pre], rec["complete"],
                          rec.get("solver_calls", 0))
            rechecked += len(rec["representatives"])
        resumed = sum(1 for v in found.values() if v[2])
    todo = [pre for pre in p.prefixes if not (pre in found and found[pre][2]) and pre not in unread]
    # the limit counts from the call (planning and cluster start-up included); a tenth of it and a
    # second (at most half of it) are kept for merging, re-checking and listing the classes after
    # the tasks stop (listing 10,000 labelled patterns alone takes about a second)
    reserve = None if time_limit is None else min(0.5 * time_limit, 0.1 * time_limit + 1.0)
    deadline = (None if time_limit is None
                else time.time() + max(0.0, time_limit - reserve - (time.monotonic() - t0)))
    be = "sat" if backend == "auto" else backend
    prog = Progress(progress, f"exact ({n},{m},{faults}) split")
    classes = [sum(len(v[0]) for v in found.values())]
    if slice_seconds is None and ck is not None:
        slice_seconds = SLICE_SECONDS
    from synth.search.backends import _STOP

    def task(pre: str):
        known = found[pre][0] if pre in found else ()
        return (pre, classify_prefix, (n, m, faults, pre, be, deadline, known, slice_seconds))

    def on_result(pre: str, r: TaskResult):
        old = found.get(pre, ((), (), False, 0))
        found[pre] = (old[0] + r.representatives, old[1] + r.orbit_sizes, r.complete, old[3] + r.solver_calls)
        classes[0] += len(r.representatives)
        if ck is not None and (r.complete or r.representatives):
            ck.add(r.to_json())          # a slice's new classes (complete: the task's last record)
        if on_task is not None:
            on_task(r)
        if r.stopped_by == "slice" and not _STOP.is_set():
            return [task(pre)]           # continue where it stopped (its classes so far are blocked first)
        return []

    def show(done, total):
        prog(sum(1 for v in found.values() if v[2]), len(p.prefixes), f"{classes[0]} classes")

    tasks = [task(pre) for pre in todo]
    if session is not None:
        session.close_later = True       # run_tasks starts closing it: the workers shut down during the merge
    try:
        prog(resumed, len(p.prefixes), f"{classes[0]} classes", force=True)
        run = run_tasks(tasks, on_result, workers=workers, scheduler=scheduler, deadline_epoch=deadline,
                        progress=show if progress else None, session=session)
        prog(len([v for v in found.values() if v[2]]), len(p.prefixes), f"{classes[0]} classes", force=True)
    finally:
        prog.done()
        if ck is not None:
            ck.close()

    def merge() -> SplitClassification:
        # merge: every task's classes, re-checked, in canonical order
        texts, sizes, owner = [], [], []
        for pre in p.prefixes:
            if pre in found:
                texts.extend(found[pre][0])
                sizes.extend(found[pre][1])
                owner.extend([pre] * len(found[pre][0]))
        try:
            X = parse_signs_many(texts, N)
        except ValueError as e:
            raise InputError(f"--resume {resume}: a record holds a malformed pattern ({e})") from None
        verify_classes(n, m, faults, X)
        # each class lies in the task that owns its prefix (a checkpoint record cannot move a class)
        if len(X):
            own = np.frombuffer("".join(owner).encode("ascii"), dtype=np.uint8).reshape(len(X), p.bits) == ord("1")
            if (own != (X[:, G.key_order[:p.bits]] < 0)).any():
                raise SolverError("internal: a task holds a class whose canonical form has another prefix "
                                  "(was the checkpoint edited?)")
        order = key_sort(G, X)
        X = X[order]
        sizes = [int(sizes[i]) for i in order.tolist()]
        complete = len(p.prefixes) == sum(1 for v in found.values() if v[2])
        stopped = None if complete else (run.stopped_by or "time")
        from synth.signs.combinatorics import minor_index
        variables = [tuple(S) for S in minor_index(n, m).sets.tolist()]
        cap = keep if keep is not None else SearchSettings().pattern_list_cap
        listed: list = []
        for x in X:
            if len(listed) >= cap:
                break
            listed.extend(G.orbit(x, cap - len(listed)))
        result = PatternSearch(
            criterion="exact", dof=n, tendons=m, faults=faults, variables=variables,
            patterns=_as_dicts(variables, np.array(listed[:cap], dtype=np.int8).reshape(-1, N)),
            count=int(sum(sizes)), classes=len(X), representatives=_as_dicts(variables, X), complete=complete,
            backend=be, method="orbits",
            symmetry="tendon renumbering and global sign", orbit_sizes=sizes, elapsed=time.monotonic() - t0,
            solver_calls=sum(v[3] for v in found.values()), stopped_by=stopped)
        empty = sum(1 for v in found.values() if v[2] and not v[0])
        return SplitClassification(result, p.bits, len(p.prefixes), resumed, run, empty,
                                   None if resume is None else str(resume), startup,
                                   sum(1 for v in found.values() if v[2]), rechecked, len(unread))

    try:
        return merge()
    finally:
        if session is not None:
            session.join()
