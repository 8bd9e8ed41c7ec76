"""``synth bound``: the fewest tendons for a fault-tolerant structure, proved on both sides."""
from __future__ import annotations

import sys
from fractions import Fraction

from synth.cli.common import (
    DEFAULT_TIME_LIMIT,
    add_topology_args,
    check_output_arg,
    sizes_from_topology,
    topology_of,
    command_time_limit,
    guard_bound,
    print_json,
    time_limit_arg,
    whole_number,
)
from synth.errors import InputError
from synth.pipeline.bound import minimum_tendons
from synth.pipeline.topology import routing_bound, topology_bound, unrestricted_bound
from synth.problem.spec import ProblemSpec
from synth.signs.exact import fmt
from synth.status import Status


def register(sub) -> None:
    p = sub.add_parser("bound", help="smallest number of tendons that can tolerate F failures (proved)",
                       description="The fewest tendons, proved on both sides. Unrestricted routing: m = n + 2f + 1 "
                                   "at once (the hyperplane argument, and an alternating matrix checked exactly); "
                                   "--search also proves it by exhaustive search. --topology: a projection lower "
                                   "bound per subtree, a block design as the upper bound, the exhaustive search on "
                                   "the sizes between where it fits. --routing: whether that mask admits a design.")
    p.add_argument("--dof", type=whole_number("--dof"), default=None,
                   help="joints n (unrestricted routing; with --topology or --routing taken from them)")
    p.add_argument("--faults", type=whole_number("--faults"), default=1, help="tendon failures to tolerate (default 1)")
    p.add_argument("--max-tendons", type=whole_number("--max-tendons"), default=None,
                   help="--search: give up above this many tendons (default dof + 2·faults + 6)")
    p.add_argument("--search", action="store_true",
                   help="unrestricted routing: also run the exhaustive search m = n+1, n+2, ... (the solver proves "
                        "every smaller m impossible, a realised matrix proves m); without it the closed form "
                        "m = n + 2f + 1 answers at once, with both proofs and a matrix checked exactly")
    p.add_argument("--no-search", action="store_true",
                   help="--topology: the projection bound and the block design only, no search between them")
    p.add_argument("-o", "--output", default=None,
                   help="write the upper bound's design (exact matrix, its [topology] table) as a design file")
    add_topology_args(p)
    p.add_argument("--backend", choices=["auto", "z3", "sat"], default="auto", help="solver (auto = sat)")
    p.add_argument("--time-limit", type=time_limit_arg(), default=None,
                   help=f"seconds in all (default {DEFAULT_TIME_LIMIT:g}; 0: no limit)")
    p.add_argument("--progress", action="store_true", help="progress on stderr (default: when stderr is a terminal)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    progress = args.progress or (sys.stderr.isatty() and not args.json)
    topology = topology_of(args.topology)
    if topology is not None or args.routing is not None:
        return run_topology(args, topology, progress)
    if args.dof is None:
        raise InputError("--dof: required (or give --topology or --routing)")
    if args.no_search:
        raise InputError("--no-search: is for --topology; unrestricted routing answers without a search "
                         "unless --search is given")
    if not args.search:
        spec = ProblemSpec(args.dof, faults=args.faults, max_tendons=args.max_tendons)
        check_output_arg(args.output, "-o", "design file")
        r = unrestricted_bound(spec.n, spec.faults)
        written = write_bound_design(r, args.output)
        if args.json:
            out = r.to_json()
            out["written"] = written
            print_json(out)
        else:
            print(bound_text(r))
            if written:
                print(f"  written   {written}  (read it back with: synth check {written})")
        return 0 if r.verified is not False else 1
    if args.output is not None:
        raise InputError("-o: writes the closed form's or a topology's design; drop --search or -o")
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
        print("witness matrix (verified independently):")
        print(matrix_text(r.matrix))
        for c in r.verification:
            print(f"  {c}")
    return 0 if r.min_tendons is not None else 1


def run_topology(args, topology, progress) -> int:
    """``--topology`` (the fewest tendons on its joints, and its own tendons decided) or ``--routing``."""
    if args.search or args.max_tendons is not None:
        raise InputError(f"{'--search' if args.search else '--max-tendons'}: is for unrestricted routing; "
                         "with --topology or --routing the search runs between the bounds (--no-search: none)")
    tl = command_time_limit(args.time_limit)
    say = (lambda s: (sys.stderr.write(s + "\n"), sys.stderr.flush())) if progress else None
    if topology is None:
        n, m = sizes_from_topology(args, None)
        spec = ProblemSpec(n, m, faults=args.faults, routing=args.routing, time_limit=tl)
        r = routing_bound(spec, search=not args.no_search, time_limit=tl)
        if args.json:
            print_json(r.to_json())
        else:
            print(routing_text(r, None))
        return {"feasible": 0, "infeasible": 0}.get(r.status, 1)
    sizes_from_topology(args, topology, need_tendons=False)
    check_output_arg(args.output, "-o", "design file")
    r = topology_bound(topology, args.faults, search=not args.no_search, time_limit=tl, progress=say)
    written = write_bound_design(r, args.output)
    if args.json:
        out = r.to_json()
        out["written"] = written
        print_json(out)
    else:
        print(bound_text(r))
        if written:
            print(f"  written   {written}  (read it back with: synth check {written})")
    return 0 if r.verified is not False and r.upper is not None else 1


def write_bound_design(r, path) -> str | None:
    """Write the upper bound's design, when it was checked exactly, with its topology; the path or None."""
    if path is None:
        return None
    if r.matrix is None or r.verified is not True:
        sys.stderr.write(f"synth bound: no design checked exactly, so {path} was not written\n")
        return None
    from synth.problem.design import Design, write_design
    t = r.design_topology
    d = Design(matrix=r.matrix, faults=r.faults, topology=t,
               joint_names=() if t is None else t.joint_names, tendon_names=() if t is None else t.tendon_names,
               name=f"synth bound: {r.dof} joints, {len(r.matrix[0])} tendons, {r.faults}-fault tolerant")
    write_design(d, path, comment="written by synth bound; checked exactly: " + "; ".join(r.verification))
    return str(path)


def matrix_text(B, row_names=()) -> str:
    """Rows of exact numbers, right-aligned, each led by its joint's name when given."""
    cells = [[fmt(Fraction(v)) for v in row] for row in B]
    cw = max(len(c) for row in cells for c in row)
    nw = max((len(s) for s in row_names), default=0)
    return "\n".join("  " + (f"{row_names[i]:<{nw}}  " if row_names else "") + "[" + "  ".join(
        c.rjust(cw) for c in row) + "]" for i, row in enumerate(cells))


def routing_text(r, topology) -> str:
    head = {"feasible": f"{r.tendons} tendons on this routing: a {r.faults}-fault-tolerant design exists",
            "infeasible": f"{r.tendons} tendons on this routing: no {r.faults}-fault-tolerant design exists",
            "undecided": f"{r.tendons} tendons on this routing: undecided"}[r.status]
    lines = [head] + [f"  {p}" for p in r.proof]
    if r.matrix is not None:
        lines.append("  matrix (checked exactly):")
        lines.append(matrix_text(r.matrix, topology.joint_names if topology is not None else ()))
        lines += [f"  {c}" for c in r.verification]
    return "\n".join(lines)


def bound_text(r) -> str:
    """What ``synth bound`` prints: the answer, both proofs, the matrix and how it was checked."""
    n, f = r.dof, r.faults
    what = "unrestricted routing" if r.topology is None else "this topology"
    if r.exact:
        head = f"{r.upper} tendons: the fewest for {n} joints to tolerate {f} failure(s) on {what}"
    elif r.upper is not None:
        head = f"between {r.lower} and {r.upper} tendons for {n} joints to tolerate {f} failure(s) on {what}"
    else:
        head = f"at least {r.lower} tendons for {n} joints to tolerate {f} failure(s) on {what}"
    lines = [head]
    if r.topology is not None:
        lines.append("  topology: " + r.topology.skeleton().describe().split(": ", 1)[1])
    lines.append("  lower bound (proof):")
    lines += [f"    {p}" for p in r.lower_proof]
    lines.append("  upper bound (proof):")
    lines += [f"    {p}" for p in r.upper_proof]
    for s in r.steps:
        word = {"infeasible": "impossible (exhaustive search)", "realised": "possible (realised, checked exactly)",
                "not_realised": "patterns exist, none realised", "timeout": "time limit reached",
                "too_large": "too large for the exhaustive search"}[s.status]
        lines.append(f"  m = {s.tendons}: {word}  [{s.splits} split(s), {s.seconds:.2f} s]")
    if r.matrix is not None:
        names = () if r.topology is None else r.topology.joint_names
        lines.append("  matrix (rows: joints" + ("" if r.design_topology is None else
                                                 f"; routing {r.design_topology.routing()}") + "):")
        lines.append(matrix_text(r.matrix, names))
        lines += [f"  {c}" for c in r.verification]
    if r.given is not None:
        lines.append("given routing: " + routing_text(r.given, r.topology).replace("\n", "\n  "))
    return "\n".join(lines)
