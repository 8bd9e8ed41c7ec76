"""``synth bound``: the fewest tendons for a fault-tolerant structure, proved on both sides."""
from __future__ import annotations

import sys

from synth.cli.common import (
    DEFAULT_TIME_LIMIT,
    command_time_limit,
    guard_bound,
    print_json,
    time_limit_arg,
    whole_number,
)
from synth.pipeline.bound import minimum_tendons
from synth.problem.spec import ProblemSpec
from synth.signs.exact import fmt
from synth.status import Status


def register(sub) -> None:
    p = sub.add_parser("bound", help="smallest number of tendons that can tolerate F failures (proved)",
                       description="Search m = n+1, n+2, ...: the solver proves every smaller m impossible "
                                   "(exhaustive over uniform chirotopes) and a verified matrix proves m.")
    p.add_argument("--dof", type=whole_number("--dof"), required=True, help="joints n")
    p.add_argument("--faults", type=whole_number("--faults"), default=1, help="tendon failures to tolerate (default 1)")
    p.add_argument("--max-tendons", type=whole_number("--max-tendons"), default=None,
                   help="give up above this many tendons (default dof + 2·faults + 6)")
    p.add_argument("--backend", choices=["auto", "z3", "sat"], default="auto", help="solver (auto = sat)")
    p.add_argument("--time-limit", type=time_limit_arg(), default=None,
                   help=f"seconds in all (default {DEFAULT_TIME_LIMIT:g}; 0: no limit)")
    p.add_argument("--progress", action="store_true", help="progress on stderr (default: when stderr is a terminal)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    progress = args.progress or (sys.stderr.isatty() and not args.json)
    mt = guard_bound(args.dof, args.faults, args.max_tendons)
    spec = ProblemSpec(args.dof, faults=args.faults, max_tendons=mt, time_limit=command_time_limit(args.time_limit))
    r = minimum_tendons(spec, backend=args.backend, progress=progress)
    if args.json:
        print_json(r.to_json())
        return 0 if r.min_tendons is not None else 1
    n, f = r.dof, r.faults
    if r.min_tendons is not None:
        head = f"{r.min_tendons} tendons: the fewest for {n} joints to tolerate {f} failure(s)"
        head += "" if r.complete else " (lower side not proved)"
    else:
        head = f"no answer: {n} joints, {f} failure(s) impossible up to {r.infeasible_below} tendons, " \
               f"next size {r.steps[-1].status if r.steps else 'not tried'}"
    print(head)
    rows = []
    for s in r.steps:
        what = {Status.INFEASIBLE: "impossible (solver: no uniform chirotope, exhaustive)",
                Status.REALISED: f"possible (pattern + exact matrix, tolerance {r.fault_tolerance})",
                Status.NOT_REALISED: f"patterns exist, {s.patterns_tried} tried, none realised",
                Status.TIMEOUT: "time limit reached"}[s.status]
        rows.append((f"m = {s.tendons}", f"{what}  [{s.seconds:.2f} s]"))
    w = max((len(k) for k, _ in rows), default=0)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}")
    if r.matrix is not None:
        cells = [[fmt(v) for v in row] for row in r.matrix]
        cw = max(len(c) for row in cells for c in row)
        print("witness matrix (verified independently):")
        for row in cells:
            print("  [" + "  ".join(c.rjust(cw) for c in row) + "]")
        for c in r.verification:
            print(f"  {c}")
    return 0 if r.min_tendons is not None else 1
