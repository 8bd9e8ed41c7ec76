"""Benchmark: the realisability atlas, and the literature's counts of non-realisable classes.

Two tables, in one run:

1. *Atlases* — ``synth patterns --criterion exact --realise`` for each case:
   classes, realised, refuted, undecided (each class decided or reported as
   such), labelled patterns, seconds (classification and decisions, each
   inside the row's time limit), CPU seconds, peak memory of the process so far.
2. *Reorientation classes* (uniform oriented matroids up to relabelling,
   global sign and reorientation, by single-element extension,
   :func:`synth.atlas.extension.extension_classes`; ``--method sat`` for the SAT
   enumeration :func:`synth.atlas.reorientation_classes`), each decided: the literature's counts are rank 3 on 8 elements 135 (all
   realisable), rank 4 on 8: 2628 (24 not realisable), rank 3 on 9: 4382 (1
   not realisable, Ringel's). Computed here, not quoted: the table prints
   what was found. Between them, the 512 sign perturbations of the nine lines
   of the Pappus configuration (:mod:`synth.atlas.examples`), each decided.

    python benchmarks/bench_atlas.py                         # everything, 600 s per row
    (atlases of (3,9,1) and (4,9,1) are cut by the row's limit: what the table shows for them is
    the classes reached, each decided as it streamed out of the classification)
    python benchmarks/bench_atlas.py --cases "3,8,1" --orientations "3,8"   # shorter
    python benchmarks/bench_atlas.py --cases "4,8,1,1500;3,9,2,0"             # a limit per case (0: none)

"CPU s" is the process's CPU time: on a shared machine it is what the row would take alone
(the work is single-threaded), "seconds" what it took here.
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

#: (rank, elements) whose atlas classes are matched against the reorientation classes found by extension.
CROSS = {(3, 9), (4, 8)}


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def table(head, rows):
    w = [max(len(str(x[i])) for x in rows + [head]) for i in range(len(head))]
    print("  ".join(str(v).ljust(w[i]) if i in (0, len(head) - 1) else str(v).rjust(w[i]) for i, v in enumerate(head)))
    print("  ".join("-" * k for k in w))
    for x in rows:
        print("  ".join(str(v).ljust(w[i]) if i in (0, len(head) - 1) else str(v).rjust(w[i]) for i, v in enumerate(x)))


def main(argv=None):
    from synth.atlas import build_atlas, decide
    from synth.atlas.extension import canonical_forms, extension_classes
    from synth.atlas.reorientation import reorientation_classes
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=600.0, help="seconds per row (default 600)")
    ap.add_argument("--cases", default="3,8,1;4,8,1;3,9,2;3,9,1;4,9,1", help="n,m,f;... atlases")
    ap.add_argument("--orientations", default="3,8;4,8;3,9", help="n,m;... reorientation classes ('' for none)")
    ap.add_argument("--method", choices=("extension", "sat"), default="extension",
                    help="reorientation classes by single-element extension (default) or the SAT enumeration")
    ap.add_argument("--no-pappus", dest="pappus", action="store_false",
                    help="skip deciding the 512 perturbations of the Pappus configuration")
    a = ap.parse_args(argv)

    rows, summary, forms, nonreal = [], [], {}, {}
    for case in [c for c in a.cases.split(";") if c]:
        n, m, f, *lim = (float(v) if i == 3 else int(v) for i, v in enumerate(case.split(",")))
        t, c0 = time.monotonic(), time.process_time()
        tl = lim[0] if lim else a.time_limit
        at = build_atlas(n, m, f, time_limit=tl if tl > 0 else None)
        el, cpu = time.monotonic() - t, time.process_time() - c0
        from synth.atlas.decide import as_sign_vector
        from synth.atlas.reorientation import reorientation_key
        keys = {reorientation_key(as_sign_vector(e.pattern, n, m), n, m)
                for e in at.entries if e.realisation == "certificate"}
        if (n, m) in CROSS:       # reorientation classes of the atlas's decided classes, for the cross-check
            for status in ("matrix", "certificate"):
                X = [as_sign_vector(e.pattern, n, m) for e in at.entries if e.realisation == status]
                if X:
                    forms[(n, m, f, status)] = {c.tobytes() for c in canonical_forms(np.array(X), n, m)}
        cut = at.cut_by_time
        note = "complete" if at.complete else \
            (f"classification stopped by time at {at.classes:,} classes" if not at.classification_complete
             else f"stopped by {at.stopped_by or 'limits'}")
        if at.undecided_classes:
            note += f"; undecided: {cut} cut short by the time limit, {at.undecided_classes - cut} within the limits"
        rows.append((f"({n},{m},{f})", f"{at.classes:,}", f"{at.realisable_classes:,}", f"{at.nonrealisable_classes:,}",
                     f"{at.undecided_classes:,}", f"{len(keys)}", f"{at.labelled:,}", f"{at.nonrealisable_count:,}",
                     f"{el:.1f}", f"{cpu:.1f}", f"{peak_mb():.0f}", note))
        print(f"# {rows[-1]}", flush=True)
        summary.append((f"atlas ({n},{m},{f})", "classes of f-fault-tolerant chirotopes", rows[-1][1], rows[-1][2],
                        rows[-1][3], rows[-1][4], "yes" if at.classification_complete else "no", rows[-1][8],
                        rows[-1][9], rows[-1][10], note))
    if rows:
        table(("case", "classes", "realised", "refuted", "undecided", "refuted reorient. classes", "labelled",
               "labelled refuted", "seconds", "CPU s", "peak MB", "note"), rows)
        print()

    if a.pappus:
        from synth.atlas.examples import pappus_perturbations
        from synth.atlas.reorientation import reorientation_key
        from synth.signs.chirotope import is_uniform_chirotope
        t, c0 = time.monotonic(), time.process_time()
        _, gen = pappus_perturbations()
        got = {"matrix": 0, "certificate": 0, "undecided": 0}
        keys, chis = set(), 0
        for x in gen:
            chis += is_uniform_chirotope(x, 3, 9)
            d = decide(x, 3, 9, time_limit=60.0)
            got[d.status] += 1
            if d.status == "certificate":
                keys.add(reorientation_key(x, 3, 9))
        table(("Pappus line perturbations", "chirotopes", "realised", "refuted", "undecided",
               "refuted reorient. classes", "seconds", "CPU s", "peak MB"),
              [("512 (3 x 9)", chis, got["matrix"], got["certificate"], got["undecided"], len(keys),
                f"{time.monotonic() - t:.1f}", f"{time.process_time() - c0:.1f}", f"{peak_mb():.0f}")])
        print()

    rows = []
    for case in [c for c in a.orientations.split(";") if c]:
        n, m, *lim = (float(v) if i == 2 else int(v) for i, v in enumerate(case.split(",")))
        tl = lim[0] if lim else a.time_limit
        t, c0 = time.monotonic(), time.process_time()
        deadline = t + tl if tl > 0 else None
        if a.method == "extension":
            rc = extension_classes(n, m, time_limit=tl if tl > 0 else None)
            reps, how = rc.representatives, f"extension ({rc.levels[-1][2]:,} extensions)"
        else:
            rc = reorientation_classes(n, m, time_limit=tl if tl > 0 else None)
            reps, how = rc.representatives, f"SAT, {rc.kind} ({sum(rc.members):,} members)"
        te = time.monotonic() - t
        real = cert = und = 0
        if a.method == "extension" and rc.complete:
            nonreal[(n, m)] = set()
        for x in reps:
            d = decide(x, n, m, time_limit=60.0, deadline=deadline)
            real += d.status == "matrix"
            cert += d.status == "certificate"
            und += d.status == "undecided"
            if d.status == "certificate" and (n, m) in nonreal:
                nonreal[(n, m)].add(np.asarray(x, dtype=np.int8).tobytes())
        el = time.monotonic() - t
        rows.append((f"rank {n}, {m} elements", how, f"{len(reps):,}", f"{real:,}", f"{cert:,}", f"{und:,}",
                     "yes" if rc.complete else "no", f"{te:.1f}", f"{el:.1f}",
                     f"{time.process_time() - c0:.1f}", f"{peak_mb():.0f}", LITERATURE.get((n, m), "")))
        print(f"# {rows[-1]}", flush=True)
        summary.append((f"rank {n} on {m} elements", "reorientation classes (uniform OMs)", rows[-1][2],
                        rows[-1][3], rows[-1][4], rows[-1][5], rows[-1][6], rows[-1][8], rows[-1][9],
                        rows[-1][10], "literature: " + LITERATURE.get((n, m), "?")))
    if rows:
        table(("oriented matroids", "method", "reorientation classes", "realised", "not realisable",
               "undecided", "complete", "enum s", "total s", "CPU s", "peak MB", "literature"), rows)
    cross = []
    for (n, m, f, status), F in sorted(forms.items()):
        if (n, m) not in nonreal:
            continue
        inside = len(F & nonreal[(n, m)])
        cross.append((f"({n},{m},{f}) {'realised' if status == 'matrix' else 'refuted'}",
                      f"{len(F):,}", f"{inside:,}", f"{len(nonreal[(n, m)]):,}",
                      "yes" if (inside == len(F) if status == "certificate" else inside == 0) else "NO"))
    if cross:
        print()
        print("Cross-check: reorientation classes (canonical forms) of the atlas's classes against the")
        print("non-realisable reorientation classes found by extension (refuted: all inside; realised: none)")
        table(("atlas classes", "their reorientation classes", "of them non-realisable", "non-realisable found",
               "consistent"), cross)
    if summary:
        print()
        print("Summary (one table): classes found, each realised by an exact matrix, refuted by a checked")
        print("certificate, or undecided; 'complete': the enumeration finished (else: classes reached)")
        table(("case", "what", "classes", "realised", "refuted", "undecided", "complete", "seconds", "CPU s",
               "peak MB", "note"), summary)


#: Published counts (Bokowski–Richter-Gebert; Finschi's catalogue), printed beside what was computed.
LITERATURE = {(3, 6): "4, all realisable", (3, 7): "11, all realisable", (3, 8): "135, all realisable",
              (4, 7): "11, all realisable", (4, 8): "2628, 24 not realisable",
              (3, 9): "4382, 1 not realisable (Ringel)"}


if __name__ == "__main__":
    main()
