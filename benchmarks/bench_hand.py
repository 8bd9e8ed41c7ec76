"""Hands and grippers: synth's composed design against CMA-ES with the same routing mask.

For each topology (fingers on shared base joints, every tendon of a finger crossing the base and
the finger's joints), one run of each, side by side in one table:

- **synth** — ``synth.solve(n, m, faults=1, routing=mask, time_limit=T)``: the blocks designed
  alone, the whole verified independently and polished under the mask (pipeline/compose.py);
- **CMA-ES** — the ``cma`` package, restarts (population 8, 16, 32, 64, …) over the mask's free
  entries in [−1, 1], maximising the same figure synth reports, for 20× synth's time, capped at
  ``--cap`` seconds (default 45 s, so that the whole benchmark stays under ~10 minutes; the
  table says when the cap bit).

The figure is the fault-tolerant capacity after any 1 failure, tensions in [0, 1], |b_ij| ≤ 1:
exact (``synth.analysis.capacity.capacity_profile``) where the exact capacity fits, and for
the 23-joint hand the composition's certified lower bound (the smallest block's exact figure,
each block checked 1-fault tolerant exactly) — the one synth reports at that size — for both.
CMA-ES's best matrix is re-evaluated by the same exact code; one that is not 1-fault tolerant
scores "—".

Peak memory: tracemalloc's peak of Python allocations (numpy included) during each run, and
the process's peak resident set (ru_maxrss, which only grows: it is the peak so far).

Run: ``.venv/bin/python benchmarks/bench_hand.py`` (``--quick``: the small topologies only;
``--no-trace``: without tracemalloc, whose overhead slows synth's pure-Python exact arithmetic
several-fold, so the times are the commands' own).
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc
from math import comb

import numpy as np

from synth import solve
from synth.analysis.capacity import capacity_profile
from synth.pipeline.compose import block_capacity, exact_fits, find_blocks
from synth.pipeline.hand import hand_routing
from synth.problem.design import Limits
from synth.realise.structured import batched_capacity
from synth.signs import exact as X

#: (name, base joints, finger lengths, synth's time limit in s)
TOPOLOGIES = [
    ("gripper 1+2x2", 1, (2, 2), 90.0),
    ("wrist 1 + 2x3", 1, (3, 3), 90.0),
    ("base 1 + 3x2", 1, (2, 2, 2), 90.0),
    ("hand 2+4x4+5", 2, (4, 4, 4, 4, 5), 150.0),
]
QUICK = TOPOLOGIES[:2]
FAULTS = 1


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


TRACE = True


def measured(fn):
    """(result, seconds, tracemalloc peak MB (nan without tracing), ru_maxrss MB after)."""
    if TRACE:
        tracemalloc.start()
    t0 = time.perf_counter()
    out = fn()
    sec = time.perf_counter() - t0
    peak = float("nan")
    if TRACE:
        peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
        tracemalloc.stop()
    return out, sec, peak, peak_rss_mb()


def figure(B: np.ndarray, n: int, m: int, mask: str, blocks) -> float | None:
    """The reported figure of a float matrix read exactly: the exact fault-tolerant capacity where it
    fits, else the composition bound (None when a block or the whole is not 1-fault tolerant)."""
    lim = Limits()
    M = tuple(tuple(X.to_fraction(float(x)) for x in r) for r in B)
    if exact_fits(n, m, FAULTS):
        from synth.realise.global_search import exact_figures

        level, cap, _ = exact_figures(M, n, m, FAULTS, lim)
        return cap.fault_tolerant_capacity if level >= FAULTS else None
    caps = []
    for b in blocks:
        sub = tuple(tuple(M[i][j] for j in b.tendons) for i in b.joints)
        level, _, c = block_capacity(sub, FAULTS, lim)
        if level < FAULTS:
            return None
        caps.append(c)
    return min(caps)


def cma_masked(n, m, mask, blocks, budget, seed=1):
    """CMA-ES restarts over the free entries of the mask for ``budget`` seconds."""
    import cma

    free = np.array([[c != "0" for c in row] for row in mask.split(";")])
    idx = np.flatnonzero(free.ravel())
    fits = exact_fits(n, m, FAULTS)

    def full(X):
        Bs = np.zeros((len(X), n * m))
        Bs[:, idx] = X
        return Bs.reshape(-1, n, m)

    def obj(X):
        Bs = full(np.asarray(X, float))
        if fits:
            v = batched_capacity(Bs, FAULTS)
        else:                            # the composition bound, block by block
            v = np.full(len(Bs), np.inf)
            for b in blocks:
                v = np.minimum(v, batched_capacity(Bs[:, list(b.joints)][:, :, list(b.tendons)], FAULTS))
        return np.where(np.isfinite(v), v, -1e3)

    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    best, bestB, evals, k = -np.inf, None, 0, 0
    while time.perf_counter() - t0 < budget:
        pop = (8, 16, 32, 64)[k % 4]
        k += 1
        es = cma.CMAEvolutionStrategy(rng.uniform(-1, 1, len(idx)), 0.5,
                                      {"bounds": [-1, 1], "popsize": pop, "seed": int(rng.integers(1, 2 ** 31 - 1)),
                                       "verbose": -9})
        while not es.stop() and time.perf_counter() - t0 < budget:
            Xs = es.ask()
            v = obj(np.array(Xs))
            evals += len(Xs)
            es.tell(Xs, (-v).tolist())
            j = int(np.argmax(v))
            if v[j] > best:
                best, bestB = float(v[j]), full(np.array(Xs[j])[None])[0]
    return dict(B=bestB, float_best=best, evals=evals, restarts=k)


def fmt(x, d=4):
    return "—" if x is None else f"{x:.{d}f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the two small topologies only")
    ap.add_argument("--cap", type=float, default=45.0, help="CMA-ES seconds at most per topology (default 45)")
    ap.add_argument("--factor", type=float, default=20.0, help="CMA-ES time as a multiple of synth's (default 20)")
    ap.add_argument("--no-trace", action="store_true", help="no tracemalloc (times without its overhead)")
    args = ap.parse_args(argv)
    global TRACE
    TRACE = not args.no_trace
    rows = []
    for name, base, fingers, tl in (QUICK if args.quick else TOPOLOGIES):
        n, m, mask = hand_routing(base, fingers, faults=FAULTS)
        blocks = find_blocks(mask, n, m, FAULTS)
        r, ts, tm, rss = measured(lambda: solve(n, m, faults=FAULTS, routing=mask, time_limit=tl))
        sy = r.fault_tolerant_capacity if r.ok else None
        budget = min(args.factor * ts, args.cap)
        c, tc, cm, crss = measured(lambda: cma_masked(n, m, mask, blocks, budget))
        cf = None if c["B"] is None else figure(c["B"], n, m, mask, blocks)
        kind = "exact" if exact_fits(n, m, FAULTS) else "bound"
        rows.append((name, n, m, kind, sy, ts, tm, rss, r.verified, cf, tc, cm, crss, c["evals"],
                     budget < args.factor * ts))
        print(f"[{name}] synth {fmt(sy)} in {ts:.1f} s; CMA-ES {fmt(cf)} in {tc:.1f} s", file=sys.stderr)
    print(f"\nfault-tolerant capacity after any {FAULTS} failure (tensions [0, 1], |b_ij| <= 1); 'bound': the "
          "composition's certified lower bound, 'exact': the exact figure; CMA-ES gets "
          f"{args.factor:g}x synth's time, at most {args.cap:g} s (* = capped)")
    head = (f"{'topology':<16} {'n':>3} {'m':>3} {'figure':<6} | {'synth':>7} {'time s':>7} {'tracemalloc MB':>14} "
            f"{'maxrss MB':>9} {'verified':>8} | {'CMA-ES':>7} {'time s':>8} {'tracemalloc MB':>14} {'maxrss MB':>9} "
            f"{'evals':>7}")
    print(head)
    print("-" * len(head))
    for (name, n, m, kind, sy, ts, tm, rss, ver, cf, tc, cm, crss, ev, capped) in rows:
        print(f"{name:<16} {n:>3} {m:>3} {kind:<6} | {fmt(sy):>7} {ts:>7.1f} {tm:>14.1f} {rss:>9.0f} "
              f"{str(ver):>8} | {fmt(cf):>7} {tc:>7.1f}{'*' if capped else ' '} {cm:>14.1f} {crss:>9.0f} {ev:>7}")
    print(f"(hyperplanes of the 23-joint hand: C({46}, 22) = {comb(46, 22):.3g}; the exact capacity does not fit)")
    if TRACE:
        print("(times are measured under tracemalloc, which slows Python-level work such as synth's exact rational "
              "arithmetic several-fold; --no-trace times without it)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
