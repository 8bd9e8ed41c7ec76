"""``synth solve``: design a fault-tolerant manipulator end to end."""
from __future__ import annotations

import dataclasses
import re
import sys

from synth.cli.common import (
    add_topology_args,
    sizes_from_topology,
    topology_of,
    DEFAULT_TIME_LIMIT,
    check_output_arg,
    check_pattern_arg,
    command_time_limit,
    finite_float,
    guard_solve,
    guard_solve_values,
    nonneg_int,
    print_json,
    time_limit_arg,
    verification_reserve,
    whole_number,
)
from synth.cli.export import (
    add_buildable_args,
    buildable_requested,
    check_buildable_args,
    run_buildable,
)
from synth.cli.solve_forces import add_fingertip_args
from synth.errors import InputError
from synth.numfmt import fmt_down
from synth.pipeline.solve import solve, solve_text
from synth.problem.design import Limits, write_design
from synth.problem.spec import ProblemSpec

_NEGATIVE_OR_MASK = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-[-+0*;,\s]+$")


def register(sub) -> None:
    p = sub.add_parser(
        "solve", help="design a structure matrix that survives any f broken tendons (criterion -> patterns -> "
                      "realisation -> exact verification)",
        description="Design an n-joint, m-tendon manipulator that stays controllable after any f tendon breaks: "
                    "generated sign criterion, pattern search, numeric realisation with margins by sequential "
                    "LP (cvxpy + Clarabel), and an independent exact check of the result.")
    p.add_argument("--dof", type=whole_number("--dof"), default=None, help="joints n (or from --topology/--routing)")
    p.add_argument("--tendons", type=whole_number("--tendons"), default=None,
                   help="tendons m (or from --topology/--routing)")
    p.add_argument("--faults", type=whole_number("--faults"), default=1, help="broken tendons to survive (default 1)")
    p.add_argument("--criterion", choices=["paper", "exact"], default="paper",
                   help="paper (default): Sheu & Lee's generated criterion; exact: every fault-tolerant class, "
                        "best by fault-tolerant capacity")
    p.add_argument("--pattern", default=None,
                   help='minor signs to realise instead of searching: "123+,124-,..." (1-based) or a file of them')
    p.add_argument("--margin", type=finite_float("--margin"), default=None,
                   help="δ: smallest |D_S| on the pattern's minors (default 1%% of radius-max^n); imposed when "
                        "patterns are enumerated or given, only reported in direct mode (sizes too large to "
                        "enumerate), where no sign is fixed")
    p.add_argument("--radius-min", type=finite_float("--radius-min"), default=0.0,
                   help="smallest |b_ij| of a nonzero entry (pulley radius, default 0)")
    p.add_argument("--radius-max", type=finite_float("--radius-max"), default=1.0,
                   help="largest |b_ij| (pulley radius, default 1)")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=0.0,
                   help="smallest tendon tension for the capacity (default 0)")
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=1.0,
                   help="largest tendon tension for the capacity (default 1)")
    p.add_argument("--routing", default=None,
                   help='routing mask, rows (joints) by ";", one of + - 0 * per tendon, e.g. "+++*;0+-*;00+-"')
    add_topology_args(p, routing=False)
    p.add_argument("--seed", type=nonneg_int("--seed"), default=0, help="seed of the random starts (default 0)")
    p.add_argument("--starts", type=nonneg_int("--starts"), default=None,
                   help="random starts per pattern class (default: by size)")
    p.add_argument("--time-limit", type=time_limit_arg(), default=None,
                   help=f"seconds for the whole run (default {DEFAULT_TIME_LIMIT:g}; 0: no limit); the best verified design "
                        "so far is returned")
    p.add_argument("-o", "--output", default=None, help="write the design file (TOML) that synth check reads")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    # let "--routing -+0;..." through: argparse takes any "-..." for an option unless it looks like a
    # negative number, so masks (only + - 0 * ; , and spaces) are treated like one
    p._negative_number_matcher = _NEGATIVE_OR_MASK
    add_buildable_args(p)             # --radii/--grid/--tolerance
    add_fingertip_args(p)             # --link-lengths/--postures: the fingertip objective
    p.set_defaults(func=run)


def run(args) -> int:
    if args.starts == 0:
        raise InputError("--starts: expected a whole number >= 1, got 0")
    if args.output is not None and not args.output.strip():
        raise InputError("-o: empty file name; give a path such as design.toml")
    say = None if args.quiet else (lambda s: (sys.stderr.write(f"synth solve: {s}\n"), sys.stderr.flush()))
    topology = topology_of(args.topology)
    args.dof, args.tendons = sizes_from_topology(args, topology)
    spec = ProblemSpec(args.dof, args.tendons, faults=args.faults, topology=topology,
                       limits=Limits(tension_min=args.tension_min, tension_max=args.tension_max,
                                     radius_min=args.radius_min, radius_max=args.radius_max),
                       margin=args.margin, routing=args.routing, seed=args.seed,
                       time_limit=command_time_limit(args.time_limit))
    blocks = None
    if spec.routing is not None and args.pattern is None and spec.m >= spec.n + 2 * spec.faults + 1:
        from synth.pipeline.compose import find_blocks

        blocks = find_blocks(spec.routing, spec.n, spec.m, spec.faults)
    if blocks is None:
        guard_solve(spec.n, spec.m, spec.faults)
    else:                   # composed: each block is solved and checked exactly, the whole by the LP method
        for b in blocks:
            guard_solve(b.n, b.m, spec.faults)
    guard_solve_values(spec, args.starts)
    check_output_arg(args.output, "-o", "design file")
    if args.pattern is not None:
        check_pattern_arg(args.pattern, spec.n, spec.m, spec.faults)
    if buildable_requested(args):
        check_buildable_args(args, spec)
    if args.link_lengths is not None:
        from synth.cli.solve_forces import run_fingertip
        return run_fingertip(args, spec, say)
    if args.postures is not None or args.polish_time is not None:
        raise InputError("--postures/--polish-time describe the fingertip objective: add --link-lengths")
    # the search gets the limit less a reserve for the exact verification after it
    search = spec if spec.time_limit is None else dataclasses.replace(
        spec, time_limit=spec.time_limit - verification_reserve(spec.n, spec.m, spec.faults, spec.time_limit))
    r = solve(search, criterion=args.criterion, pattern=args.pattern, starts=args.starts, progress=say)
    if buildable_requested(args):
        return run_buildable(args, r, spec, lambda s: solve(s, criterion=args.criterion, pattern=args.pattern,
                                                             starts=args.starts, progress=say), say)
    written = None
    if args.output and r.ok:
        design = r.design() if topology is None else dataclasses.replace(
            r.design(), topology=topology, joint_names=topology.joint_names, tendon_names=topology.tendon_names)
        write_design(design, args.output,
                     comment=f"written by synth solve --dof {r.dof} --tendons {r.tendons} --faults {r.faults} "
                             f"--criterion {r.criterion} --seed {r.seed}\n"
                             f"verified exactly: {r.fault_tolerance}-fault tolerant, fault-tolerant capacity "
                             f"{fmt_down(r.fault_tolerant_capacity, 6)}")
        written = args.output
    if args.json:
        out = r.to_json()
        out["written"] = written
        if topology is not None:
            out["topology"] = topology.to_table()
        print_json(out)
    else:
        print(solve_text(r, written))
        if topology is not None:
            print("  topology   " + topology.describe().replace("\n", "\n             "))
            if r.matrix is not None:
                print("  rows       " + ", ".join(topology.joint_names))
    if args.output and not r.ok:
        sys.stderr.write(f"synth solve: no verified design, so {args.output} was not written\n")
    return 0 if r.ok else 1
