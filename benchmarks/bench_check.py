"""Benchmark: the exact hyperplane test against one LP per failure set.

For (n, m, k) = (3, 7, 1), (4, 9, 2), (6, 14, 2), (8, 20, 1) a random
structure matrix (normal entries rounded to 3 decimals, read exactly; the
first of 100 that is k-fault tolerant, else the most tolerant one — random
matrices at (4, 9) and (6, 14) are rarely 2-fault tolerant) is decided
"k-fault tolerant?" two ways, in one run:

* exact:  all n×n minors (float batched LU, exact re-decision near zero)
          + the hyperplane counts (``fault_tolerance_from_signs``). The index
          tables (which minor is S ∪ {e}) depend only on (n, m) and are built
          once per process; their one-off cost is the "index" column, and
          "exact cold" is the exact test with that build included;
* LP:     for each of the C(m, k) failure sets, rank check and one HiGHS LP
          {ξ ≥ 1, B_rest ξ = 0} (scipy.optimize.linprog); all C(m, k) LPs
          are solved (no early exit), as a "yes" answer requires;

and the full ``analyse()`` (certificate, fatal sets, paper criterion,
capacity over all failure sets of size ≤ k), from a cold start. Times are the
best of ``--repeat`` runs (the machine may be shared: best-of is the least
noisy). Run: ``python benchmarks/bench_check.py``.
"""
from __future__ import annotations

import argparse
import time
from fractions import Fraction
from itertools import combinations
from math import comb

import numpy as np
from scipy.optimize import linprog

from synth import analyse
from synth.signs.chirotope import fault_tolerance_from_signs, hyperplane_sides
from synth.signs.combinatorics import minor_index
from synth.signs.minors import compute_minors

CASES = [(3, 7, 1), (4, 9, 2), (6, 14, 2), (8, 20, 1)]


def lp_k_tolerant(B: np.ndarray, k: int) -> bool:
    """k-fault tolerant by one LP per failure set of size k (all of them are solved)."""
    n, m = B.shape
    ok = True
    for F in combinations(range(m), k):
        R = np.delete(B, list(F), axis=1)
        if np.linalg.matrix_rank(R) < n:
            ok = False
            continue
        res = linprog(np.zeros(R.shape[1]), A_eq=R, b_eq=np.zeros(n), bounds=[(1, None)] * R.shape[1],
                      method="highs")
        ok &= res.status == 0
    return ok


def cold() -> None:
    minor_index.cache_clear()
    hyperplane_sides.cache_clear() if hasattr(hyperplane_sides, "cache_clear") else None


def exact_level(Bx, Bf, n, m) -> int:
    mn = compute_minors(Bx, Bf)
    return fault_tolerance_from_signs(mn.signs, n, m)


def best(f, repeat: int, prepare=cold):
    times, out = [], None
    for _ in range(repeat):
        prepare()
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def matrix(n: int, m: int, k: int, seed: int, tries: int = 100):
    """The first random matrix that is k-fault tolerant, else the most tolerant of ``tries``."""
    rng = np.random.default_rng(seed)
    best_level, best_B = -2, None
    for _ in range(tries):
        B = np.round(rng.normal(size=(n, m)), 3)
        Bx = [[Fraction(repr(float(x))) for x in r] for r in B]
        level = exact_level(Bx, B, n, m)
        if level >= k:
            return B, Bx
        if level > best_level:
            best_level, best_B = level, (B, Bx)
    return best_B


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    head = (f"{'n':>2} {'m':>3} {'k':>2} {'minors':>7} {'LPs':>5} | {'exact':>9} {'LP test':>10} "
            f"{'speed-up':>9} | {'index':>8} {'exact cold':>10} | {'analyse()':>10} | agree")
    print(head)
    print("-" * len(head))
    ms = lambda t: f"{t * 1e3:.2f} ms" if t < 0.01 else f"{t * 1e3:.1f} ms"  # noqa: E731
    times = lambda r: f"{r:.1f}x" if r < 10 else f"{r:.0f}x"  # noqa: E731
    for n, m, k in CASES:
        B, Bx = matrix(n, m, k, args.seed)
        t_index, _ = best(lambda: minor_index(n, m), args.repeat)
        t_cold, _ = best(lambda: exact_level(Bx, B, n, m), args.repeat)
        t_exact, level = best(lambda: exact_level(Bx, B, n, m), args.repeat, prepare=lambda: None)
        t_lp, lp_ok = best(lambda: lp_k_tolerant(B, k), args.repeat, prepare=lambda: None)
        t_an, a = best(lambda: analyse(Bx, faults=k), args.repeat)
        agree = (level >= k) == lp_ok and a.fault_tolerance == level
        print(f"{n:>2} {m:>3} {k:>2} {comb(m, n):>7} {comb(m, k):>5} | {ms(t_exact):>9} {ms(t_lp):>10} "
              f"{times(t_lp / t_exact):>9} | {ms(t_index):>8} {ms(t_cold):>10} | {ms(t_an):>10} | "
              f"{'yes' if agree else 'NO'} (level {level})")

if __name__ == "__main__":
    main()
