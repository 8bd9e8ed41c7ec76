"""Count the labelled fault-tolerant patterns past the reach of a listing, by single-element extension.

Listing the classes of (4, 9, 1) is out of reach of one machine (of the order of 10⁸ classes;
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


@dataclass(frozen=True)
class ExtensionCount:
    """Labelled count of the exact (n, m, f) patterns, by extension of the (n, m−1, f−1) classes."""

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

    @property
    def classes_lower_bound(self) -> int:
        """⌈count / (2·m!)⌉: every class has at most 2·m! labelled patterns (a proved bound)."""
        g = 2 * factorial(self.tendons)
        return -(-self.count // g)

    def to_json(self) -> dict:
        return {"criterion": "exact", "dof": self.dof, "tendons": self.tendons, "faults": self.faults,
                "method": "extension-count", "count": self.count, "complete": self.complete,
                "stopped_by": self.stopped_by, "classes": None,
                "classes_lower_bound": self.classes_lower_bound,
                "parents": {"dof": self.dof, "tendons": self.tendons - 1, "faults": self.faults - 1,
                            "classes": self.parent_classes, "count": self.parent_count,
                            "done": self.parents_done, "seconds": round(self.parent_seconds, 2)},
                "where": self.where, "tasks": list(self.tasks), "elapsed_s": round(self.elapsed, 2)}


def count_chunk(n: int, m: int, faults: int, X: np.ndarray, orbits: np.ndarray,
                deadline_epoch: float | None = None) -> tuple[int, int]:
    """Σ orbit · extensions over the parents X (rows of ±1), and how many were done before the deadline."""
    from synth.search.extend import count_extensions
    total, done = 0, 0
    for x, o in zip(X, orbits):
        if deadline_epoch is not None and time.time() > deadline_epoch:
            break
        total += int(o) * count_extensions(x, n, m, faults)
        done += 1
    return total, done


def count_by_extension(n: int, m: int, faults: int = 1, *, workers: int | None = None,
                       scheduler: str | None = None, time_limit: float | None = None,
                       progress: bool = False, chunk: int = CHUNK) -> ExtensionCount:
    """Labelled count of the exact (n, m, faults) patterns (module docstring), ``faults`` ≥ 1.

    Examples
    --------
    >>> r = count_by_extension(3, 7, 1)
    >>> r.count, r.parent_classes, r.complete
    (241920, 16, True)
    """
    from synth.distributed.classify import classify
    from synth.distributed.engine import Progress, check_where, run_tasks
    from synth.problem.spec import ProblemSpec
    from synth.signs.combinatorics import minor_index
    t0 = time.monotonic()
    ProblemSpec(n, m, faults=faults, time_limit=time_limit)          # the size rules, one wording
    check_where(workers, scheduler)
    if faults < 1:
        raise InputError(f"--count-only: counts by extension of the (faults − 1)-tolerant patterns, so "
                         f"needs --faults >= 1, got {faults}; list the patterns instead", params=("faults",))
    from synth.signs.symmetry import MAX_TABULATED_TENDONS
    if m - 1 > MAX_TABULATED_TENDONS:
        raise InputError(f"--count-only: classifies the parents on m − 1 tendons by the orbit method, tabulated "
                         f"for at most {MAX_TABULATED_TENDONS}, so --tendons at most "
                         f"{MAX_TABULATED_TENDONS + 1}, got {m}", params=("m",))
    if not (isinstance(chunk, int) and chunk >= 1):
        raise InputError(f"chunk: expected a whole number >= 1, got {chunk!r}")
    deadline = None if time_limit is None else time.time() + time_limit
    parents = classify(n, m - 1, faults - 1, workers=workers, scheduler=scheduler, time_limit=time_limit,
                       progress=progress, keep=0)
    pr = parents.result
    t_par = time.monotonic() - t0
    labels = [tuple(S) for S in minor_index(n, m - 1).sets.tolist()]
    X = np.array([[r[S] for S in labels] for r in pr.representatives], dtype=np.int8).reshape(-1, len(labels))
    O = np.array(pr.orbit_sizes, dtype=np.int64)
    if not pr.complete:
        return ExtensionCount(n, m, faults, 0, len(X), int(pr.count), 0, False, pr.stopped_by or "time",
                              time.monotonic() - t0, t_par)
    starts = list(range(0, len(X), chunk))
    tasks = [(f"parents {s}-{min(s + chunk, len(X)) - 1}", count_chunk, (n, m, faults, X[s:s + chunk],
              O[s:s + chunk], deadline)) for s in starts]
    totals = {"count": 0, "done": 0}
    prog = Progress(progress, f"exact ({n},{m},{faults}) extension count")

    def on_result(name, r):
        totals["count"] += r[0]
        totals["done"] += r[1]
        return []

    def show(done, total):
        prog(done, total, f"{totals['done']}/{len(X)} parents")

    try:
        run = run_tasks(tasks, on_result, workers=workers, scheduler=scheduler, deadline_epoch=deadline,
                        progress=show if progress else None)
    finally:
        prog.done()
    complete = totals["done"] == len(X)
    return ExtensionCount(n, m, faults, totals["count"], len(X), int(pr.count), totals["done"], complete,
                          None if complete else (run.stopped_by or "time"), time.monotonic() - t0, t_par,
                          run.where, (run.finished, run.total))
