"""Benchmark: the exact classification in-process against the prefix split on Dask.

For each case (default (3, 9, 2) and (4, 8, 1)) one table row per way of running it, each in a fresh
Python process (so every row pays its own imports, symmetry tables and compiled-kernel load):

- ``in-process``: the single orbit search (``synth patterns --criterion exact --method orbits``);
- ``split, in-process``: the prefix tasks one after the other in the calling process (no cluster;
  what ``synth patterns --criterion exact`` runs by default from 8 tendons);
- ``dask, 1 worker``: the prefix tasks on a LocalCluster of one worker process — its time over
  ``split, in-process`` is the overhead of the Dask path (goal < 10 %);
- ``dask, 2 workers``: goal a speed-up of at least 1.6 over the faster in-process row on 2 cores
  (column ``vs best in-process``).

Seconds are wall clock and include everything (imports, planning, starting the cluster); the
cluster start-up (importing Dask, building the tables and compiled searches the tasks share once in
the driver — the workers forked from it inherit them — starting the scheduler and
forking the workers) is also shown on its own; a child process forked by the driver lists the
prefixes meanwhile. After the table, a line per
case says how evenly the tasks split: the largest task's share of the task time and how long two
workers would take over the tasks in the order they are run (list scheduling of the split
in-process row's task times) against half the task time. CPU s: user + system time of
the driver and its worker processes. Every row's result (count, classes, representatives, orbit
sizes, complete) is compared with the in-process one; a difference is printed as DIFFERS and the
exit status is 1. Peak memory: the driver's and its worker processes' (``ru_maxrss`` of the
children) resident set. On a shared machine the wall-clock figures move with the load; the CPU
column does much less.

    python benchmarks/bench_distributed.py                       # (3,9,2) and (4,8,1), a few minutes
    python benchmarks/bench_distributed.py --cases "3,8,1" --time-limit 300
    python benchmarks/bench_distributed.py --repeat 3          # the fastest of 3 interleaved runs per row
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time, hashlib
n, m, f, mode, limit = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], float(sys.argv[5])
t = time.monotonic()
extra = {}
if mode == "in-process":
    from synth.search.enumerate import enumerate_patterns
    from synth.distributed.classify import canonical_order
    r = enumerate_patterns(n, m, f, criterion="exact", time_limit=limit, keep=0)
    elapsed = time.monotonic() - t
    r = canonical_order(r, keep=0)
else:
    from synth.distributed.classify import classify
    w = {"split": None, "dask1": 1, "dask2": 2}[mode]
    done = []
    s = classify(n, m, f, workers=w, time_limit=limit, keep=0, on_task=lambda t: done.append(t.elapsed))
    elapsed = time.monotonic() - t
    r = s.result
    extra = {"tasks": s.tasks, "bits": s.bits, "startup": s.startup, "task_seconds": done}
digest = hashlib.sha256(json.dumps([r.count, r.classes, r.complete, r.orbit_sizes,
    [sorted((str(k), v) for k, v in p.items()) for p in r.representatives]]).encode()).hexdigest()
me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"seconds": elapsed, "count": r.count, "classes": r.classes, "complete": r.complete,
                  "digest": digest, "driver_mb": me.ru_maxrss / 1024, "workers_mb": ch.ru_maxrss / 1024,
                  "cpu": me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime, **extra}))
"""

MODES = (("in-process", "in-process"), ("split", "split, in-process"), ("dask1", "dask, 1 worker"),
         ("dask2", "dask, 2 workers"))


def run_one(n, m, f, mode, limit):
    p = subprocess.run([sys.executable, "-c", CHILD, str(n), str(m), str(f), mode, str(limit)], check=False,
                       capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    if p.returncode != 0:
        raise SystemExit(f"{mode} ({n},{m},{f}) failed:\n{p.stderr[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="3,9,2;4,8,1", help="n,m,f;... (default 3,9,2;4,8,1)")
    ap.add_argument("--time-limit", type=float, default=1200.0, help="seconds per row (default 1200)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per row, interleaved (row 1..4, row 1..4, …); the table shows the fastest run of "
                         "each row (the least disturbed on a shared machine; every run's result is compared)")
    a = ap.parse_args(argv)
    if a.repeat < 1:
        raise SystemExit("--repeat: expected a whole number >= 1")
    head = ("case", "run", "tasks", "seconds", "of which cluster start", "CPU s", "speed-up", "vs best in-process",
            "overhead",
            "classes", "count", "result", "driver MB", "workers MB")
    rows, ok, notes = [], True, []
    load0 = os.getloadavg()[0]
    for case in a.cases.split(";"):
        n, m, f = (int(v) for v in case.split(","))
        runs = {mode: [] for mode, _ in MODES}
        for _ in range(a.repeat):          # interleaved, so that a change of load hits every row alike
            for mode, _ in MODES:
                runs[mode].append(run_one(n, m, f, mode, a.time_limit))
        res = {mode: min(rs, key=lambda r: r["seconds"]) for mode, rs in runs.items()}
        base = res["in-process"]
        ok &= all(r["digest"] == base["digest"] and r["complete"] for rs in runs.values() for r in rs)
        if a.repeat > 1:
            notes.append(f"({n},{m},{f}) seconds of every run: " + "; ".join(
                f"{name} " + ", ".join(f"{r['seconds']:.1f}" for r in runs[mode]) for mode, name in MODES))
        best = min(base["seconds"], res["split"]["seconds"])       # the fastest way to run it in one process
        for mode, name in MODES:
            r = res[mode]
            same = r["digest"] == base["digest"] and r["complete"] and base["complete"]
            ok &= same
            rows.append((f"({n},{m},{f})", name, f"{r['tasks']} × {r['bits']} bits" if "tasks" in r else "-",
                         f"{r['seconds']:.1f}", f"{r['startup']:.1f}" if mode.startswith("dask") else "-", f"{r['cpu']:.1f}",
                         f"{base['seconds'] / r['seconds']:.2f}x",
                         f"{best / r['seconds']:.2f}x" if mode.startswith("dask") else "-",
                         f"{r['seconds'] / res['split']['seconds'] - 1:+.0%}" if mode == "dask1" else "-",
                         f"{r['classes']:,}", f"{r['count']:,}",
                         "reference" if mode == "in-process" else ("same" if same else "DIFFERS"),
                         f"{r['driver_mb']:.0f}", f"{r['workers_mb']:.0f}" if mode.startswith("dask") else "-"))
        notes.append(balance_note(f"({n},{m},{f})", res["split"]["task_seconds"]))
    w = [max(len(str(x[i])) for x in [head] + rows) for i in range(len(head))]
    print("  ".join(f"{h:<{w[i]}}" for i, h in enumerate(head)))
    for r in rows:
        print("  ".join(f"{v!s:<{w[i]}}" for i, v in enumerate(r)))
    print("speed-up: in-process (single search) seconds / this row's; vs best in-process: the faster of the two "
          "in-process rows / this row's (goal >= 1.6 for 2 workers); overhead: 1 worker over "
          "the split in-process (goal < 10 %). Each row in a fresh process, seconds include imports, planning and "
          f"the cluster start; {os.cpu_count()} CPUs, load average (1 min) {load0:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end.")
    print("notes (balance: from the split in-process row's task times, in run order):")
    for line in notes:
        print("  " + line)
    return 0 if ok else 1


def list_schedule(seconds, workers):
    """Makespan of running tasks of these durations, in this order, each on the first free worker."""
    import heapq
    free = [0.0] * workers
    for d in seconds:
        heapq.heappush(free, heapq.heappop(free) + d)
    return max(free)


def balance_note(case, seconds):
    """How evenly the tasks split: the largest task's share and the 2-worker list schedule against half the total."""
    total = sum(seconds)
    if not seconds or total <= 0:
        return f"{case}: no task times"
    two = list_schedule(seconds, 2)
    return (f"{case}: {len(seconds)} tasks, {total:.1f} s of task time, the largest {max(seconds) / total:.0%} of it; "
            f"2 workers in this order would finish the tasks in {two:.2f} s = {two / (total / 2):.2f} x half the "
            f"task time (1.00 = perfectly balanced; the rest of a 2-worker row is the serial part)")


if __name__ == "__main__":
    sys.exit(main())
