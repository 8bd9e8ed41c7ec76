"""Benchmark: real models, side by side against one LP per failure set.

(i)  ``problems/hand_23joint.xml`` at qpos0: 23 joints × 39 muscles, past the exact
     test (C(39, 22) hyperplanes). synth's LP method (exact rank and positive
     null vector, MILP for the smallest fatal set re-proved exactly, one
     warm-started LP per smaller failure set, per-joint torque ranges intact and
     after the worst single failure) against the baseline: one fresh HiGHS LP
     (scipy.optimize.linprog) per failure set by increasing size until one is
     fatal, and one fresh LP per (joint, sign, failure) for the ranges. Goal < 10 s.
(ii) the index finger of the same hand (``--joints index_abd,index_mcp,index_pip,
     index_dip``: 4 joints, the 7 muscles crossing them) over 10,000 Sobol
     postures: synth's vectorised workspace (MuJoCo position stage per posture,
     exact level, single fatal tendons and capacities of all postures at once)
     against, per posture, one LP per failure set — run on the first
     ``--baseline-postures`` postures and scaled to 10,000 (stated as such).
     Goal < 60 s.

Peak memory is the process's maximum resident set size (``ru_maxrss``).
Run: ``python benchmarks/bench_models.py`` (``--quick`` for a short run).
"""
from __future__ import annotations

import argparse
import resource
import time
from itertools import combinations
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from synth.analysis.lp import analyse_lp
from synth.models.mujoco import read_model
from synth.models.workspace import map_workspace

ROOT = Path(__file__).parent.parent
HAND = ROOT / "problems" / "hand_23joint.xml"
INDEX = ["index_abd", "index_mcp", "index_pip", "index_dip"]


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def lp_controllable(B, keep) -> bool:
    S = B[:, keep]
    n = S.shape[0]
    if len(keep) <= n or np.linalg.matrix_rank(S) < n:
        return False
    res = linprog(np.zeros(len(keep)), A_eq=S, b_eq=np.zeros(n), bounds=[(1.0, None)] * len(keep), method="highs")
    return res.status == 0


def baseline_level(B):
    n, m = B.shape
    if not lp_controllable(B, list(range(m))):
        return -1, (), 1
    count = 1
    for k in range(1, m - n + 1):
        for G in combinations(range(m), k):
            count += 1
            if not lp_controllable(B, [j for j in range(m) if j not in G]):
                return k - 1, G, count
    return m - n - 1, (), count


def baseline_ranges(B, t_min=0.0, t_max=1.0):
    n, m = B.shape
    out = []
    for i in range(n):
        row = []
        for sgn in (1, -1):
            vals = []
            for broken in [None] + list(range(m)):
                alive = [j for j in range(m) if j != broken]
                A = np.hstack([B[:, alive], -np.eye(n)[:, [i]]])
                c = np.zeros(len(alive) + 1)
                c[-1] = -sgn
                r = linprog(c, A_eq=A, b_eq=np.zeros(n), bounds=[(t_min, t_max)] * len(alive) + [(None, None)],
                            method="highs")
                vals.append(r.x[-1] if r.status == 0 else np.nan)
            row.append((vals[0], (min if sgn > 0 else max)(vals[1:])))
        out.append(row)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--baseline-postures", type=int, default=200)
    ap.add_argument("--quick", action="store_true", help="1,000 postures, 50 baseline postures")
    a = ap.parse_args(argv)
    if a.quick:
        a.samples, a.baseline_postures = 1000, 50
    tm = read_model(HAND)
    q0 = tm.posture()
    B = tm.structure_matrix(q0)
    print(f"(i) {HAND.name} at qpos0: {B.shape[0]} joints x {B.shape[1]} muscles")
    t = time.perf_counter()
    r = analyse_lp(B)
    t_lp = time.perf_counter() - t
    names = tm.tendon_names
    t = time.perf_counter()
    lev, G, count = baseline_level(B)
    t_bl = time.perf_counter() - t
    t = time.perf_counter()
    br = baseline_ranges(B)
    t_br = time.perf_counter() - t
    agree = all(abs(x.positive - y[0][0]) < 1e-7 and abs(x.negative - y[1][0]) < 1e-7 and
                abs(x.positive_after - y[0][1]) < 1e-7 and abs(x.negative_after - y[1][1]) < 1e-7
                for x, y in zip(r.joint_ranges, br))
    print(f"  {'method':<34} {'level':>5}  {'smallest fatal set':<22} {'ranges':>8} {'time s':>8}")
    fs = "{" + ",".join(names[j] for j in r.smallest_fatal) + "}"
    print(f"  {'synth LP/MILP (exact certificates)':<34} {r.fault_tolerance:>5}  {fs:<22} {'yes':>8} {t_lp:>8.2f}")
    print("    parts: " + ", ".join(f"{k} {v:.2f}" for k, v in r.seconds.items() if k != "total")
          + f"; lower side: {r.lower_bound}")
    fb = "{" + ",".join(names[j] for j in G) + "}"
    print(f"  {'one LP per failure set':<34} {lev:>5}  {fb:<22} {'':>8} {t_bl:>8.2f}  ({count} LPs)")
    print(f"  {'one LP per (joint, sign, failure)':<34} {'':>5}  {'':<22} {'agree' if agree else 'DIFFER':>8} "
          f"{t_br:>8.2f}  ({2 * B.shape[0] * (B.shape[1] + 1)} LPs)")
    # a harder matrix of the same size: level 2, so the MILP and the lower side have work to do
    rng = np.random.default_rng(2)
    A = rng.normal(size=(23, 39))
    R = np.round(A - A.mean(axis=1, keepdims=True), 3)          # R·1 = 0 up to rounding: controllable
    t = time.perf_counter()
    rr = analyse_lp(R)
    t_r = time.perf_counter() - t
    t = time.perf_counter()
    lev2, G2, count2 = baseline_level(R)
    t_r2 = time.perf_counter() - t
    print("  random 23 x 39 (normal, rounded to 3 decimals, rows centred):")
    fs = "{" + ",".join(str(j + 1) for j in rr.smallest_fatal) + "}"
    print(f"  {'synth LP/MILP (exact certificates)':<34} {rr.fault_tolerance:>5}  {fs:<22} {'yes':>8} {t_r:>8.2f}")
    print("    parts: " + ", ".join(f"{k} {v:.2f}" for k, v in rr.seconds.items() if k != "total")
          + f"; lower side: {rr.lower_bound} ({rr.lower_sets} LPs)")
    fb = "{" + ",".join(str(j + 1) for j in G2) + "}"
    print(f"  {'one LP per failure set':<34} {lev2:>5}  {fb:<22} {'':>8} {t_r2:>8.2f}  ({count2} LPs)")
    print(f"  peak memory so far {rss_mb():.0f} MB")

    rows = [tm.joint_index(j) for j in INDEX]
    cols = tm.crossing(rows, q0)
    print(f"\n(ii) workspace of the index finger: {len(rows)} joints x {len(cols)} muscles "
          f"({', '.join(names[j] for j in cols)}), {a.samples} Sobol postures")
    t = time.perf_counter()
    ws = map_workspace(tm, rows, cols, q0, samples=a.samples, progress=False)
    t_ws = time.perf_counter() - t
    Q = np.repeat(q0[None], a.baseline_postures, axis=0)
    for k, i in enumerate(rows):
        Q[:, tm.joints[i].qpos] = ws.values[:a.baseline_postures, k]
    t = time.perf_counter()
    Bs = tm.structure_matrices(Q, rows=rows, cols=cols)
    base = [baseline_level(Bs[k])[0] for k in range(len(Bs))]
    t_b = time.perf_counter() - t
    same = int(np.sum(np.array(base) == ws.batch.levels[:len(base)]))
    fr = "  ".join(f"{k}: {100 * v:.1f}%" for k, v in ws.level_fractions().items())
    print(f"  {'method':<34} {'postures':>8} {'time s':>8} {'per 10,000 s':>13}")
    print(f"  {'synth vectorised exact workspace':<34} {ws.count:>8} {t_ws:>8.2f} {t_ws * 10_000 / ws.count:>13.2f}")
    print(f"  {'one LP per failure set':<34} {len(base):>8} {t_b:>8.2f} {t_b * 10_000 / len(base):>13.1f}"
          f"  (scaled; levels agree on {same}/{len(base)})")
    print(f"  levels: {fr}")
    print(f"  peak memory {rss_mb():.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
