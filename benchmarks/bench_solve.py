"""Benchmark: synth solve against trial and error and differential evolution.

For (n, m, f) = (2, 5, 1), (3, 6, 1), (3, 7, 1), entries |b_ij| ≤ 1 and
tensions in [0, 1], every method maximises the same number — the
fault-tolerant capacity (the smallest capacity radius after any f broken
tendons) — and every reported figure is recomputed by
:func:`synth.capacity.capacity_profile` on the method's final matrix:

* **synth**: ``solve(n, m, faults=f, criterion=...)`` (pattern search →
  sequential-LP realisation → independent exact verification), timed end to
  end;
* **trial and error**, as the paper did it: uniform random matrices; the
  number of samples until the first one satisfies the paper's printed
  pattern ((10)/(11), (17)/(18) or a negation), until the first one is
  f-fault tolerant, and the best fault-tolerant capacity among N samples;
* **differential evolution** (scipy.optimize.differential_evolution, the
  population evaluated in one vectorised call) maximising the same capacity
  over the box [−1, 1]^{n×m} with a generous budget.

Then (6, 13, 1) and (7, 16, 2): synth's verified designs and their times.

Then, side by side in one run, at (4, 8, 1), (4, 9, 1), (4, 9, 2), (5, 10, 1), (6, 13, 1),
(7, 16, 2) — the sizes past the pattern classification, where ``solve`` runs its global search
(:mod:`synth.realise.global_search`) — synth against **CMA-ES restarts** (the ``cma``
package, the ``bench`` extra: bounds [−1, 1], population 8 doubling to 64, restarted from a
new random point until the budget is spent) and **differential evolution** (scipy, the same
vectorised objective), each given ``--budget`` seconds of wall time per size, each final
matrix's capacity recomputed by :func:`synth.analysis.capacity.capacity_profile`, with the
upper bound :func:`synth.realise.global_search.capacity_upper_bound` and the peak memory of
the process after each row.

Run: ``python benchmarks/bench_solve.py`` (``--quick`` for a smaller budget; ``--budget 30``
for a short comparison; ``--only global`` or ``--only small`` for one part).
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from math import comb

import numpy as np
from scipy.optimize import differential_evolution

from synth.analysis.capacity import capacity_profile
from synth.numfmt import fmt_down, fmt_up
from synth.criteria.named import NAMED_PATTERNS
from synth.pipeline.solve import solve
from synth.signs.combinatorics import minor_index


#: Floats held at once by a batched evaluation (about 8 bytes each, a few arrays): the chunk of
#: matrices is sized from it, so the peak memory stays near a few hundred MB at every size.
CHUNK_FLOATS = 4_000_000


def _chunk(per_matrix: int) -> int:
    """Matrices per batch when each needs ``per_matrix`` floats."""
    return max(1, min(20_000, CHUNK_FLOATS // max(1, per_matrix)))


def peak_mb() -> float:
    """Peak resident memory of this process so far (MB; ru_maxrss is in kB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# ------------------------------------------------------------------ batched figures
def batched_ftc(Bs: np.ndarray, f: int, t_min: float = 0.0, t_max: float = 1.0) -> np.ndarray:
    """Fault-tolerant capacity of many matrices at once (P, n, m) — same formula as synth.capacity,
    in memory-bounded chunks."""
    P, n, m = Bs.shape
    k = _chunk(comb(m, n - 1) * (n * n + 4 * m))
    if P > k:
        return np.concatenate([batched_ftc(Bs[a:a + k], f, t_min, t_max) for a in range(0, P, k)])
    mi = minor_index(n, m)
    hyper = mi.hyper
    H = len(hyper)
    sub = Bs[:, :, hyper]                                   # (P, n, H, n-1)
    sub = np.transpose(sub, (0, 2, 1, 3))                   # (P, H, n, n-1)
    u = np.empty((P, H, n))
    idx = np.arange(n)
    for i in range(n):
        u[:, :, i] = ((-1) ** (i + n - 1)) * (np.linalg.det(sub[:, :, idx != i, :]) if n > 1 else 1.0)
    nu = np.linalg.norm(u, axis=2)
    p = np.einsum("phi,pim->phm", u, Bs)                    # det[B_S, b_j]
    inS = np.zeros((H, m), dtype=bool)
    inS[np.repeat(np.arange(H), n - 1), hyper.ravel()] = True
    ok = nu > 1e-12
    q = np.where(ok[:, :, None], p / np.where(ok, nu, 1.0)[:, :, None], 0.0)
    q[:, inS] = 0.0
    best = np.full(P, np.inf)
    for s in (1.0, -1.0):
        v = s * q
        contrib = np.where(v > 0, t_max * v, t_min * v)
        contrib[:, inS] = 0.0
        h = contrib.sum(axis=2)
        if f:
            pos = np.where((v > 0) & ~inS[None], t_max * v, 0.0)
            top = -np.sort(-pos, axis=2)[:, :, :f].sum(axis=2)
            h = h - top
        h = np.where(ok, h, np.inf)
        best = np.minimum(best, h.min(axis=1))
    return best


def batched_ft_level(Bs: np.ndarray) -> np.ndarray:
    """Fault-tolerance level of many matrices from float minor signs (−1: not controllable)."""
    P, n, m = Bs.shape
    mi = minor_index(n, m)
    D = np.linalg.det(np.transpose(Bs[:, :, mi.sets], (0, 2, 1, 3)))      # (P, C)
    sg = np.sign(D).astype(np.int8)
    safe = np.where(mi.ext_index >= 0, mi.ext_index, 0)
    sides = np.where(mi.ext_index[None] >= 0, sg[:, safe] * mi.ext_sign[None], 0)   # (P, H, m)
    pos, neg = (sides > 0).sum(axis=2), (sides < 0).sum(axis=2)
    return np.minimum(pos, neg).min(axis=1) - 1, sg


def exact_ftc(B: np.ndarray, f: int) -> float:
    return capacity_profile(np.asarray(B, float), 0.0, 1.0, f).fault_tolerant_capacity


# ------------------------------------------------------------------ methods
def samples_until_pattern(n, m, pattern, N, seed):
    """Uniform random matrices until ``pattern`` (or its negation) holds; None if not within N."""
    rng = np.random.default_rng(seed)
    mi = minor_index(n, m)
    pos = {S: k for k, S in enumerate(map(tuple, mi.sets.tolist()))}
    cols = [pos[S] for S in pattern]
    want = np.array([pattern[S] for S in pattern])
    done, chunk = 0, _chunk(len(cols) * n * n)
    while done < N:
        k = min(chunk, N - done)
        Bs = rng.uniform(-1, 1, (k, n, m))
        sg = np.sign(np.linalg.det(np.transpose(Bs[:, :, mi.sets[cols]], (0, 2, 1, 3))))
        hit = (sg == want).all(axis=1) | (sg == -want).all(axis=1)
        if hit.any():
            return done + int(np.argmax(hit)) + 1
        done += k
    return None


def trial_and_error(n, m, f, N, seed):
    """Random matrices: samples to the first paper-pattern hit, to the first f-FT one, best FT capacity."""
    rng = np.random.default_rng(seed)
    mi = minor_index(n, m)
    pats = [(nm, pat) for nm, (pn, pm, pat) in NAMED_PATTERNS.items() if (pn, pm) == (n, m)]
    pos = {S: k for k, S in enumerate(map(tuple, mi.sets.tolist()))}
    first_pat = first_ft = None
    best, bestB = -np.inf, None
    done, chunk = 0, _chunk(comb(m, n) * n * n + comb(m, n - 1) * m * (n + 8))
    t0 = time.perf_counter()
    while done < N:
        k = min(chunk, N - done)
        Bs = rng.uniform(-1, 1, (k, n, m))
        lev, sg = batched_ft_level(Bs)
        if pats and first_pat is None:
            hit = np.zeros(k, dtype=bool)
            for _, pat in pats:
                cols = [pos[S] for S in pat]
                want = np.array([pat[S] for S in pat])
                hit |= (sg[:, cols] == want).all(axis=1) | (sg[:, cols] == -want).all(axis=1)
            if hit.any():
                first_pat = done + int(np.argmax(hit)) + 1
        ft = lev >= f
        if first_ft is None and ft.any():
            first_ft = done + int(np.argmax(ft)) + 1
        if ft.any():
            c = batched_ftc(Bs[ft], f)
            j = int(np.argmax(c))
            if c[j] > best:
                best, bestB = float(c[j]), Bs[ft][j]
        done += k
    secs = time.perf_counter() - t0
    return dict(first_pattern=first_pat, has_pattern=bool(pats), first_ft=first_ft,
                best=exact_ftc(bestB, f) if bestB is not None else None, seconds=secs, N=N)


def diff_evolution(n, m, f, maxiter, seed):
    count = [0]

    def obj(X):                       # X: (n*m, S) for vectorized=True
        Bs = np.transpose(X).reshape(-1, n, m)
        count[0] += len(Bs)
        return -batched_ftc(Bs, f)
    trace = []                        # (seconds, evaluations, best so far)

    def cb(intermediate_result):
        trace.append((time.perf_counter() - t0, count[0], -float(intermediate_result.fun)))

    t0 = time.perf_counter()
    res = differential_evolution(obj, [(-1.0, 1.0)] * (n * m), maxiter=maxiter, popsize=20, tol=0.0, atol=0.0,
                                 seed=seed, polish=False, vectorized=True, updating="deferred",
                                 mutation=(0.5, 1.0), recombination=0.9, callback=cb)
    secs = time.perf_counter() - t0
    B = res.x.reshape(n, m)
    return dict(best=exact_ftc(B, f), seconds=secs, evals=count[0], trace=trace)


def de_time_to(de, target):
    """Seconds DE needed to first reach ``target`` (None: never within its budget)."""
    for t, _, v in de["trace"]:
        if v >= target - 1e-12:
            return t
    return None


def synth_solve(n, m, f, criterion):
    t0 = time.perf_counter()
    r = solve(n, m, faults=f, criterion=criterion, seed=0)
    secs = time.perf_counter() - t0
    if r.status == "no_pattern":
        return None
    full = {tuple(int(c) - 1 for c in lab): s for lab, s in r.minor_signs.items()} if m < 10 else {}
    assert r.verified, r.message
    B = np.array([[float(q) for q in row] for row in r.matrix])
    cap = exact_ftc(B, f)
    assert abs(cap - r.fault_tolerant_capacity) < 1e-12
    return dict(best=cap, seconds=secs, ft=r.fault_tolerance, method=r.method, criterion=criterion,
                pattern=r.pattern, full_pattern=full)


# ------------------------------------------------------------------ global search vs CMA-ES and DE
GLOBAL_SIZES = [(4, 8, 1), (4, 9, 1), (4, 9, 2), (5, 10, 1), (6, 13, 1), (7, 16, 2)]


def _objective(n, m, f):
    def obj(X):
        v = batched_ftc(np.asarray(X, float).reshape(-1, n, m), f)
        return np.where(np.isfinite(v), v, -1e3)
    return obj


def cma_restarts(n, m, f, budget, seed):
    """CMA-ES restarts within ``budget`` seconds: bounds [−1, 1], σ0 = 0.5, population 8, 16, 32,
    64, 8, … (one per restart), each from a new uniform random point; the best matrix seen."""
    import cma

    obj = _objective(n, m, f)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    best, bestB, runs, evals, k = -np.inf, None, 0, 0, 0
    while time.perf_counter() - t0 < budget:
        pop = (8, 16, 32, 64)[k % 4]
        k += 1
        es = cma.CMAEvolutionStrategy(rng.uniform(-1, 1, n * m), 0.5,
                                      {"bounds": [-1, 1], "popsize": pop, "seed": int(rng.integers(1, 2 ** 31 - 1)),
                                       "verbose": -9})
        while not es.stop() and time.perf_counter() - t0 < budget:
            X = es.ask()
            v = obj(np.array(X))
            evals += len(X)
            es.tell(X, (-v).tolist())
            j = int(np.argmax(v))
            if v[j] > best:
                best, bestB = float(v[j]), np.array(X[j]).reshape(n, m)
        runs += 1
    return dict(best=exact_ftc(bestB, f), seconds=time.perf_counter() - t0, evals=evals, runs=runs)


def de_budget(n, m, f, budget, seed):
    """scipy differential evolution within ``budget`` seconds (vectorised population, popsize 20)."""
    obj = _objective(n, m, f)
    t0 = time.perf_counter()
    count = [0]
    best = [-np.inf, None]

    def fun(X):                           # X: (n*m, S) for vectorized=True
        Bs = np.transpose(X)
        if time.perf_counter() - t0 > budget:
            # out of time: the callback stops DE after this generation; a generation at (7, 16)
            # costs minutes, so it is not evaluated (the best seen so far is kept)
            return np.zeros(len(Bs))
        v = obj(Bs)
        count[0] += len(Bs)
        j = int(np.argmax(v))
        if v[j] > best[0]:
            best[0], best[1] = float(v[j]), Bs[j].reshape(n, m)
        return -v

    differential_evolution(fun, [(-1.0, 1.0)] * (n * m), maxiter=10 ** 7, popsize=20, tol=0.0, atol=0.0,
                           seed=seed, polish=False, vectorized=True, updating="deferred", mutation=(0.5, 1.0),
                           recombination=0.9, callback=lambda intermediate_result: time.perf_counter() - t0 > budget)
    return dict(best=exact_ftc(best[1], f), seconds=time.perf_counter() - t0, evals=count[0])


def _baseline(args):
    name, n, m, f, budget, seed = args
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return name, (cma_restarts if name == "cma" else de_budget)(n, m, f, budget, seed)


def global_rows(budget, parallel, sizes=GLOBAL_SIZES) -> None:
    from synth.realise.global_search import capacity_upper_bound

    print(f"\nglobal search (solve, default settings, seed 0) against CMA-ES restarts and differential evolution, "
          f"{budget:g} s each per size{' (the two baselines run at the same time, one process each)' if parallel else ''};"
          f" every capacity recomputed by capacity_profile on the final matrix")
    hdr = (f"{'n,m,f':<8} | {'synth':>7} {'time':>7} {'verified':>8} | {'CMA-ES':>7} {'time':>6} {'runs':>5} "
           f"{'evals':>9} | {'DE':>7} {'time':>6} {'evals':>9} | {'bound':>6} {'gap':>6} | {'synth-best':>10} "
           f"{'synth/CMA time':>14} | {'peak MB':>7}")
    print(hdr)
    print("-" * len(hdr), flush=True)
    for n, m, f in sizes:
        t0 = time.perf_counter()
        r = solve(n, m, faults=f, seed=0)
        st = time.perf_counter() - t0
        cap = exact_ftc(np.array([[float(q) for q in row] for row in r.matrix]), f) if r.matrix is not None else None
        jobs = [("cma", n, m, f, budget, 1), ("de", n, m, f, budget, 1)]
        if parallel:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(2) as ex:
                res = dict(ex.map(_baseline, jobs))
        else:
            res = dict(map(_baseline, jobs))
        c, d = res["cma"], res["de"]
        bound = capacity_upper_bound(n, m, f)
        bestb = max(c["best"], d["best"])
        # capacities reached rounded down, the upper bound and the gap up (a printed figure never flatters)
        gap = "" if cap is None else fmt_up(bound - cap, decimals=3)
        sc = "-" if cap is None else fmt_down(cap, decimals=4)
        print(f"{n},{m},{f:<4} | {sc:>7} {st:6.1f}s {str(r.verified):>8} | {fmt_down(c['best'], decimals=4):>7} "
              f"{c['seconds']:5.0f}s {c['runs']:5d} {c['evals']:9,} | {fmt_down(d['best'], decimals=4):>7} "
              f"{d['seconds']:5.0f}s {d['evals']:9,} | {fmt_up(bound, decimals=3):>6} {gap:>6} | {(cap if cap is not None else -np.inf) - bestb:+10.1e} "
              f"{'1/' + format(c['seconds'] / st, '.1f'):>14} | {peak_mb():7.0f}", flush=True)


# ------------------------------------------------------------------ table
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller budgets (a smoke run)")
    ap.add_argument("--samples", type=int, default=200_000, help="trial-and-error samples N")
    ap.add_argument("--de-iter", type=int, default=3000, help="differential-evolution generations")
    ap.add_argument("--budget", type=float, default=600.0,
                    help="seconds of CMA-ES and of differential evolution per size in the global comparison")
    ap.add_argument("--only", choices=("small", "global"), help="run only the small-size rows or only the "
                    "global comparison")
    ap.add_argument("--parallel", action="store_true", help="run CMA-ES and DE at the same time (two processes)")
    ap.add_argument("--sizes", default=None, help="sizes of the global comparison, e.g. \"4,8,1;4,9,2\" "
                    "(default: " + ";".join(",".join(map(str, s)) for s in GLOBAL_SIZES) + ")")
    args = ap.parse_args(argv)
    if args.budget <= 0:
        ap.error("--budget: expected a positive number of seconds")
    sizes = GLOBAL_SIZES
    if args.sizes:
        try:
            sizes = [tuple(int(x) for x in part.split(",")) for part in args.sizes.split(";") if part.strip()]
        except ValueError:
            ap.error(f"--sizes: expected n,m,f triples separated by ';', got {args.sizes!r}")
        if not sizes or any(len(t) != 3 for t in sizes):
            ap.error(f"--sizes: expected n,m,f triples separated by ';', got {args.sizes!r}")
    if args.only == "global":
        global_rows(args.budget, args.parallel, sizes)
        print(f"peak memory {peak_mb():.0f} MB")
        return 0
    N = 20_000 if args.quick else args.samples
    G = 100 if args.quick else args.de_iter
    print(f"fault-tolerant capacity, |b_ij| <= 1, tensions in [0, 1]; trial and error N = {N:,}; "
          f"DE {G} generations x popsize 20·nm (vectorised)", flush=True)
    hdr = (f"{'n,m,f':<8} {'synth (crit.)':<15} {'cap':>7} {'time':>7} | {'T&E: 1st pattern':>16} {'1st FT':>7} "
           f"{'best cap':>8} {'time':>6} | {'DE cap':>7} {'time':>7} {'evals':>9} {'to synth cap':>12} | "
           f"{'synth/DE':>8}")
    print(hdr)
    print("-" * len(hdr))
    for n, m, f in [(2, 5, 1), (3, 6, 1), (3, 7, 1)]:
        te = trial_and_error(n, m, f, N, seed=1)
        de = diff_evolution(n, m, f, G, seed=1)
        for crit in ("paper", "exact"):
            s = synth_solve(n, m, f, crit)
            if s is None:
                print(f"{n},{m},{f:<4} {crit:<15} {'-':>7} {'':>7} | (the paper's criterion accepts no pattern "
                      f"for this size)")
                continue
            fp = (f"{te['first_pattern']:,}" if te["first_pattern"] else f"> {N:,}") if te["has_pattern"] else "n/a"
            ff = f"{te['first_ft']:,}" if te["first_ft"] else f"> {N:,}"
            bc = fmt_down(te["best"], decimals=4) if te["best"] is not None else "-"
            ratio = s["seconds"] / de["seconds"]
            tt = de_time_to(de, s["best"])
            tts = "never" if tt is None else f"{tt:.1f}s"
            print(f"{n},{m},{f:<4} {crit:<15} {fmt_down(s['best'], decimals=4):>7} {s['seconds']:6.2f}s | {fp:>16} "
                  f"{ff:>7} {bc:>8} {te['seconds']:5.1f}s | {fmt_down(de['best'], decimals=4):>7} {de['seconds']:6.1f}s {de['evals']:9,} {tts:>12} | "
                  f"{'1/' + format(1 / ratio, ',.0f'):>8}"
                  + f"  synth-DE {s['best'] - de['best']:+.1e}"
                  + ("  (equal within float evaluation error)" if abs(s['best'] - de['best']) <= 1e-14 * abs(de['best'])
                     else ""),
                  flush=True)
    print()
    print("trial and error against the patterns synth realised (random matrices until every sign holds, "
          "up to global sign):")
    for n, m, f in [(3, 7, 1), (3, 6, 1)]:
        s = synth_solve(n, m, f, "exact")
        k = samples_until_pattern(n, m, s["full_pattern"], N, seed=2)
        print(f"  {n},{m},{f}: all {len(s['full_pattern'])} minor signs of synth's exact-criterion design: "
              + (f"first hit after {k:,} samples" if k else f"no hit in {N:,} samples"), flush=True)
    print()
    print(f"{'n,m,f':<8} {'synth':<8} {'verified FT':>11} {'FT capacity':>11} {'time':>8} | "
          f"{'T&E samples':>11} {'f-FT found':>10} {'best cap':>8} {'time':>6}")
    for n, m, f, NT in [(6, 13, 1, 5_000 if args.quick else 20_000), (7, 16, 2, 1_000 if args.quick else 5_000)]:
        s = synth_solve(n, m, f, "paper")
        te = trial_and_error(n, m, f, NT, seed=1)
        found = "none" if te["first_ft"] is None else f"#{te['first_ft']:,}"
        bc = "-" if te["best"] is None else fmt_down(te["best"], decimals=4)
        print(f"{n},{m},{f:<4} {s['method']:<8} {s['ft']:>11} {fmt_down(s['best'], decimals=4):>11} {s['seconds']:7.1f}s | "
              f"{NT:>11,} {found:>10} {bc:>8} {te['seconds']:5.1f}s", flush=True)
    if args.only != "small":
        global_rows(args.budget, args.parallel, sizes)
    print(f"peak memory {peak_mb():.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
