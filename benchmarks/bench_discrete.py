"""Buildable pulley sizes: synth's rounding + local search vs exhaustive search vs differential evolution.

For (n, m, f) = (2, 5, 1), (3, 7, 1), (4, 8, 1), tensions in [0, 1], |b_ij| <= 1, with the
catalogue ``--radii 0.5,1`` and the grid ``--grid 0.25``, one table side by side:

* synth: :func:`synth.realise.discrete.discretise` from the continuous optimum of ``synth solve``
  (its time is the discrete search alone; the continuous solve is shown apart);
* exhaustive: every multiset of m nonzero columns (:func:`synth.realise.discrete.exhaustive`),
  where there are at most EXHAUSTIVE_CAP of them;
* exhaustive, signs fixed: every matrix with the continuous optimum's sign pattern and catalogue
  magnitudes (:func:`synth.realise.discrete.exhaustive_signs`), where there are at most
  EXHAUSTIVE_SIGNS_CAP — the restriction synth's rounding starts from (its search may leave it);
* DE: scipy's differential evolution over the same discrete set, integer-coded (one variable
  per entry, value index into −sizes, 0, +sizes), vectorised with the same evaluator, with a
  generous budget (popsize DE_POP per variable, DE_ITERS generations).

Every reported capacity is the exact-checked one (``capacity_profile`` with exact signs of the
winner); "ok" means the winner is verified exactly to be f-fault tolerant.

Run: ``.venv/bin/python benchmarks/bench_discrete.py`` (5-10 minutes on a loaded 2-core machine;
``--full`` adds the sign-fixed exhaustive search at (3, 7) with radii, about 3 minutes more;
``--quick`` for a short smoke run with a small DE budget).
"""
from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc

import numpy as np
from scipy.optimize import differential_evolution

from synth.pipeline.solve import solve
from synth.realise.discrete import (
    _Evaluator,
    _verified,
    discretise,
    exhaustive,
    exhaustive_signs,
    exhaustive_signs_size,
    exhaustive_size,
    grid_catalogue,
    radii_catalogue,
)

CASES = [(2, 5, 1), (3, 7, 1), (4, 8, 1)]
EXHAUSTIVE_CAP = 200_000
EXHAUSTIVE_SIGNS_CAP = 1_100_000      # --full: 2 100 000, adds (3, 7) radii (2^21 matrices, ~3 min)
DE_POP, DE_ITERS = 15, 300


def run_de(n, m, f, cat, seed, pop, iters):
    vals_exact = cat.values()
    vals = np.array([float(v) for v in vals_exact])
    ev = _Evaluator(n, m, f, 0.0, 1.0)
    V = len(vals)

    def obj(x):                               # x: (n·m, S) with vectorized=True
        codes = np.clip(np.rint(x.T).astype(int), 0, V - 1)
        return -ev(vals[codes].reshape(-1, n, m))

    t0 = time.perf_counter()
    res = differential_evolution(obj, [(0, V - 1)] * (n * m), integrality=[True] * (n * m), popsize=pop,
                                 maxiter=iters, seed=seed, polish=False, vectorized=True, updating="deferred",
                                 tol=0)
    dt = time.perf_counter() - t0
    codes = np.clip(np.rint(res.x).astype(int), 0, V - 1).reshape(n, m)
    M = tuple(tuple(vals_exact[int(k)] for k in row) for row in codes)
    return _verified(M, cat, f, 0.0, 1.0, None, ev.count, dt, "de"), dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small DE budget (smoke run)")
    ap.add_argument("--full", action="store_true", help="sign-fixed exhaustive search up to 2.1M matrices")
    args = ap.parse_args(argv)
    signs_cap = 2_100_000 if args.full else EXHAUSTIVE_SIGNS_CAP
    t_start = time.perf_counter()
    pop, iters = (8, 40) if args.quick else (DE_POP, DE_ITERS)
    tracemalloc.start()
    rows = []
    print(f"DE: popsize {pop} per variable, {iters} generations, integer-coded, vectorised; tensions [0, 1], "
          "|b| <= 1", flush=True)
    hdr = (f"{'(n,m,f)':9} {'catalogue':22} {'continuous':>10} {'synth':>8} {'t synth':>8} {'exhaustive':>10} "
           f"{'t exh':>7} {'exh signs':>9} {'t exh s':>8} {'DE':>8} {'t DE':>7} {'DE evals':>9} {'synth/DE t':>10} "
           f"{'given up':>8}  ok")
    print(hdr)
    print("-" * len(hdr))
    for n, m, f in CASES:
        t0 = time.perf_counter()
        r = solve(n, m, faults=f, seed=0)
        t_solve = time.perf_counter() - t0
        assert r.ok, r.message
        for cat in (radii_catalogue("0.5,1"), grid_catalogue("0.25", 1.0)):
            d = discretise(r.matrix, f, cat, continuous_capacity=r.fault_tolerant_capacity, seed=0)
            ex, t_ex = None, None
            if exhaustive_size(n, m, cat) <= EXHAUSTIVE_CAP:
                t1 = time.perf_counter()
                ex = exhaustive(n, m, f, cat)
                t_ex = time.perf_counter() - t1
            exs, t_exs = None, None
            if exhaustive_signs_size(r.matrix, cat) <= signs_cap:
                t1 = time.perf_counter()
                exs = exhaustive_signs(r.matrix, f, cat)
                t_exs = time.perf_counter() - t1
            de, t_de = run_de(n, m, f, cat, 0, pop, iters)
            ok = d.ok and (de.ok or de.fault_tolerance < f) and (ex is None or ex.ok) and (exs is None or exs.ok
                                                                                       or exs.fault_tolerance < f)
            row = (f"({n},{m},{f})".ljust(9) + f" {cat.label:22} {r.fault_tolerant_capacity:10.4f} "
                   f"{d.fault_tolerant_capacity:8.4f} {d.seconds:7.2f}s "
                   f"{(f'{ex.fault_tolerant_capacity:10.4f}' if ex else '         —')} "
                   f"{(f'{t_ex:6.2f}s' if ex else '      —')} "
                   f"{(f'{exs.fault_tolerant_capacity:9.4f}' if exs else '        —')} "
                   f"{(f'{t_exs:7.2f}s' if exs else '       —')} {de.fault_tolerant_capacity:8.4f} {t_de:6.1f}s "
                   f"{de.evaluations:9d} {d.seconds / t_de:10.3f} {d.given_up:8.4f}  {'yes' if ok else 'NO'}")
            print(row, flush=True)
            rows.append((d, ex, de, t_de, exs))
        print(f"{'':9} (continuous solve {t_solve:.1f} s, not counted in t synth)", flush=True)
    _, peak = tracemalloc.get_traced_memory()
    print(f"\nwhole run {time.perf_counter() - t_start:.0f} s; peak traced memory {peak / 2**20:.1f} MiB; max RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    wins = sum(d.fault_tolerant_capacity >= max(de.fault_tolerant_capacity,
                                                ex.fault_tolerant_capacity if ex else -np.inf,
                                                exs.fault_tolerant_capacity if exs else -np.inf) - 1e-12
               for d, ex, de, _, exs in rows)
    fast = sum(d.seconds <= t_de / 20 for d, _, de, t_de, _ in rows)
    print(f"synth >= the best of exhaustive/exhaustive with signs fixed/DE in {wins}/{len(rows)} rows; within "
          f"1/20 of DE's time in {fast}/{len(rows)} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
