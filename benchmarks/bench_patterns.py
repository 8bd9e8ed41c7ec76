"""Benchmark: classify fault-tolerant chirotopes exactly.

Prints one table: (3, 7, 1) with synth's engine (SAT + lex-leader symmetry
breaking + orbit blocking, one solver call per class; the lex-leader images
of each class come from the pruned orbit search of synth.symmetry) beside a plain z3
blocking-clause enumeration of the same labelled patterns, then what the
engine completes for (3, 8, 1), (4, 8, 1), (3, 9, 2) and (4, 9, 1) within a
time limit per row.

    python benchmarks/bench_patterns.py                 # 600 s per row
    python benchmarks/bench_patterns.py --time-limit 60 # shorter
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from synth.search.enumerate import enumerate_patterns
from synth.signs.symmetry import kernel_ready, symmetry_group


def row(label, r, seconds, note=""):
    done = "yes" if r.complete else "no"
    rate = r.count / seconds if seconds > 0 else 0.0
    return (label, r.method + "/" + r.backend, done, f"{r.count:,}", f"{r.classes:,}" if r.classes is not None and r.method == "orbits" else "-",
            f"{r.solver_calls:,}", f"{seconds:.2f}", f"{rate:,.0f}", note)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=600.0, help="seconds per row (default 600)")
    ap.add_argument("--baseline-limit", type=float, default=None,
                    help="seconds for the plain z3 baseline (default: --time-limit)")
    ap.add_argument("--cases", default="3,8,1;4,8,1;3,9,2;4,9,1", help="n,m,f;... after (3,7,1)")
    a = ap.parse_args(argv)
    base_limit = a.baseline_limit or a.time_limit
    rows = []

    # (3, 7, 1): engine, including the one-off symmetry tables (whole-group scan up to 7 tendons), vs plain z3
    tk = time.monotonic(); kernel_ready() or symmetry_group(3, 7).analyse(np.ones(35, dtype=np.int8))
    tk = time.monotonic() - tk
    t = time.monotonic(); r = enumerate_patterns(3, 7, 1, criterion="exact", backend="sat", method="orbits")
    rows.append(row("(3,7,1)", r, time.monotonic() - t + tk, f"incl. {tk:.2f} s symmetry tables"))
    engine_count = r.count
    t = time.monotonic()
    b = enumerate_patterns(3, 7, 1, criterion="exact", backend="z3", method="plain", time_limit=base_limit)
    tb = time.monotonic() - t
    note = "same labelled count" if b.complete and b.count == engine_count else \
        (f"{b.count / engine_count:.1%} of {engine_count:,} found; at this rate ~{tb * engine_count / max(b.count, 1):,.0f} s"
         if not b.complete else f"COUNT DIFFERS from engine ({engine_count})")
    rows.append(row("(3,7,1)", b, tb, "plain z3 blocking clauses: " + note))
    t = time.monotonic()
    z = enumerate_patterns(3, 7, 1, criterion="exact", backend="z3", method="orbits")
    rows.append(row("(3,7,1)", z, time.monotonic() - t, "engine with z3 instead of SAT"))

    for case in a.cases.split(";"):
        n, m, f = (int(v) for v in case.split(","))
        t = time.monotonic()          # everything inside the limit: symmetry tables, encoding, search
        r = enumerate_patterns(n, m, f, criterion="exact", backend="sat", time_limit=a.time_limit)
        el = time.monotonic() - t
        note = f"{1000 * el / max(r.solver_calls, 1):.1f} ms per class"
        if not r.complete:
            note += f"; stopped by {r.stopped_by}: {r.classes:,} classes so far"
        rows.append(row(f"({n},{m},{f})", r, el, note))

    head = ("case", "method", "complete", "labelled", "classes", "calls", "seconds", "patterns/s", "note")
    w = [max(len(str(x[i])) for x in rows + [head]) for i in range(len(head))]
    fmt = lambda x: "  ".join(str(v).rjust(w[i]) if 2 < i < 8 else str(v).ljust(w[i]) for i, v in enumerate(x))  # noqa: E731
    print(fmt(head))
    print("  ".join("-" * k for k in w))
    for x in rows:
        print(fmt(x))


if __name__ == "__main__":
    main()
