"""Benchmark: fingertip force polytopes, synth against pycapacity, and what survives a loss.

One table, one run. For each case the same J, B and limits go to
``pycapacity.human.force_polytope(J, B, t_min, t_max, tol)`` (iterative convex hull, the intact
set only) and to synth (:func:`synth.forces.analyse_forces`: the intact set, the set after every
single loss and the set robust to any single loss). Columns:

* ``pyc intact`` — pycapacity's CPU seconds for the intact set (best of 3);
* ``synth intact`` — synth's for the intact set alone; ``synth all`` — intact + every single loss +
  robust together (best of 3); ``verify`` — synth's independent checks of all of them (vertex
  tensions by LP, hull facets against the halfspaces), once;
* ``vertices`` — synth's / pycapacity's (extreme points of its hull); ``match`` — the largest
  distance from a vertex of either set to the nearest of the other, relative to the set's size
  (the sets agree when this is ~1e-6 or less: pycapacity stops at its tolerance);
* ``vol rel`` — |volume difference| / volume;  ``robust %`` — the robust set's share of the intact
  volume (pycapacity has no after-loss sets); ``worst loss`` — the loss that leaves least.

Then a workspace of 1,000 postures of the MuJoCo finger (problems/index_finger.xml: 4 joints, 7
muscles): ``synth check problems/index_finger.xml --site tip --workspace --samples 1000``, CPU
and wall seconds. Peak memory of the process at the end. CPU seconds are what a case takes
alone (single-threaded work); on a shared machine the wall time is larger.

    python benchmarks/bench_forces.py              # everything (about a minute of CPU)
    python benchmarks/bench_forces.py --postures 200
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

#: pycapacity's tolerance (force units, N): the iterative hull stops when inner and outer
#: approximations are this close.
PYC_TOL = 1e-6


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def cpu(f, k: int = 3) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(k):
        t = time.process_time()
        out = f()
        best = min(best, time.process_time() - t)
    return best, out


def table(head, rows):
    w = [max(len(str(x[i])) for x in rows + [head]) for i in range(len(head))]
    line = lambda x: "  ".join(str(v).ljust(w[i]) if i == 0 else str(v).rjust(w[i]) for i, v in enumerate(x))
    print(line(head))
    print("  ".join("-" * k for k in w))
    for x in rows:
        print(line(x))


def cases():
    from synth.forces.model import model_forces
    mf = model_forces("problems/index_finger.xml", "tip", keyframe="pinch", verify=False)
    a = mf.analysis
    yield "index finger (MuJoCo) 4x7", a.J, a.B, a.tension_min, a.tension_max, a.tendon_names
    for seed in (1, 2):
        rng = np.random.default_rng(seed)
        yield (f"random 4x7 #{seed}", rng.normal(size=(3, 4)) * 0.05, rng.normal(size=(4, 7)) * 0.01,
               np.zeros(7), rng.uniform(20, 100, 7), ())
    rng = np.random.default_rng(3)
    yield "random 3x6 (J square)", rng.normal(size=(3, 3)) * 0.05, rng.normal(size=(3, 6)) * 0.01, \
        np.zeros(6), rng.uniform(20, 100, 6), ()
    rng = np.random.default_rng(4)
    yield "random 5x10", rng.normal(size=(3, 5)) * 0.05, rng.normal(size=(5, 10)) * 0.01, \
        rng.uniform(0, 2, 10), rng.uniform(20, 100, 10), ()
    from synth.forces.design import load_force_problem
    fp = load_force_problem("problems/planar_finger.toml")
    lo, hi = fp.design.limits.tension_arrays(fp.design.tendons)
    yield "planar finger 3x6 (2-D)", fp.jacobian, fp.design.as_array(), lo, hi, fp.design.tendon_names


def match(V1: np.ndarray, V2: np.ndarray) -> float:
    size = max(float(np.abs(V1).max()), float(np.abs(V2).max()), 1e-300)
    D = np.linalg.norm(V1[:, None, :] - V2[None, :, :], axis=2)
    return max(float(D.min(axis=1).max()), float(D.min(axis=0).max())) / size


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--postures", type=int, default=1000, help="workspace postures (default 1000)")
    args = ap.parse_args(argv)
    from pycapacity.human import force_polytope
    from scipy.spatial import ConvexHull

    from synth.forces import analyse_forces, force_set
    from synth.forces.verify import verify_force_set

    rows = []
    for name, J, B, lo, hi, names in cases():
        t_pyc, P = cpu(lambda: force_polytope(J, B, lo, hi, PYC_TOL))
        Vp = P.vertices.T
        hp = ConvexHull(Vp)
        Vp = Vp[hp.vertices]
        t_one, s = cpu(lambda: force_set(J, B, lo, hi))
        t_all, fa = cpu(lambda: analyse_forces(J, B, lo, hi, faults=1, verify=False, tendon_names=names))
        t0 = time.process_time()
        ok = all(verify_force_set(J, B, lo, hi, x).ok for x in [fa.intact, *fa.after.values()])
        m = B.shape[1]
        ok = ok and verify_force_set(J, B, lo, hi, fa.robust,
                                     [[j for j in range(m) if j not in L] for L in [()] + [(k,) for k in range(m)]]).ok
        t_ver = time.process_time() - t0
        w = fa.worst_loss
        rows.append([name, f"{t_pyc * 1e3:.1f} ms", f"{t_one * 1e3:.1f} ms", f"{t_all * 1e3:.1f} ms",
                     f"{t_ver * 1e3:.0f} ms" + ("" if ok else " FAILED"),
                     f"{len(s.vertices)}/{len(Vp)}", f"{match(s.vertices, Vp):.1e}",
                     f"{abs(s.volume - hp.volume) / s.volume:.1e}", f"{100 * fa.robust_fraction:.4g}",
                     fa.name(w) if w else "-",
                     "yes" if t_all < t_pyc else "no"])
    print("force polytopes: synth vs pycapacity.human.force_polytope (CPU seconds, best of 3)")
    table(["case", "pyc intact", "synth intact", "synth all", "verify", "vertices", "match", "vol rel",
           "robust %", "worst loss", "all < pyc"], rows)
    from synth.forces.workspace import force_workspace
    t0, w0 = time.process_time(), time.monotonic()
    ws = force_workspace("problems/index_finger.xml", "tip", samples=args.postures, progress=False)
    cpu_s, wall = time.process_time() - t0, time.monotonic() - w0
    fr = ws.fractions()
    print()
    print(f"workspace: problems/index_finger.xml site tip, {ws.count} postures (Sobol), intact + 7 losses + robust "
          f"at each, robust vertices checked by LP at each, worst posture verified in full")
    print(f"  CPU {cpu_s:.1f} s, wall {wall:.1f} s; verified {ws.verified}; robust fraction min {100 * fr.min():.3g} %, "
          f"median {100 * np.median(fr):.3g} %, max {100 * fr.max():.3g} %; worst loss "
          + ", ".join(f"{k} {v}" for k, v in ws.worst_loss_counts().items()))
    print(f"peak memory {peak_mb():.0f} MB")


if __name__ == "__main__":
    main()
