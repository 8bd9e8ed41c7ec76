"""``synth check``: analyse a design file or an inline matrix exactly."""
from __future__ import annotations

from dataclasses import replace

from synth.analysis.analyse import analyse
from synth.cli.common import (
    add_design_args,
    design_from_args,
    finite_float,
    nonneg_int,
    print_json,
)
from synth.errors import InputError
from synth.report.text import check_text


def register(sub) -> None:
    p = sub.add_parser("check", help="analyse a structure matrix: controllability, fault tolerance, margins",
                       description="Analyse a design file or an inline matrix exactly: rank, controllability "
                                   "with its certificate, fault tolerance and fatal failure sets, minor "
                                   "signs, the paper's criterion, torque capacity.")
    add_design_args(p)
    p.add_argument("--faults", type=nonneg_int("--faults"), default=None,
                   help="failures for the paper criterion and fault-tolerant capacity (default: the file's, else 1)")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=None,
                   help="smallest tendon tension for the capacity (default: the file's, else 0)")
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=None,
                   help="largest tendon tension for the capacity (default: the file's, else 1)")
    p.add_argument("--all-fatal", action="store_true",
                   help="list every inclusion-minimal fatal failure set, not only the smallest")
    p.add_argument("--limit", type=nonneg_int("--limit"), default=1000,
                   help="list at most this many fatal sets (default 1000)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    d = design_from_args(args)
    if args.faults is not None and args.faults > d.tendons - d.dof:
        raise InputError(f"--faults {args.faults}: with {d.tendons} tendons and {d.dof} joints at most "
                         f"m - n = {d.tendons - d.dof} tendons can be lost")
    lim = d.limits
    if args.tension_min is not None:
        lim = replace(lim, tension_min=args.tension_min)
    if args.tension_max is not None:
        lim = replace(lim, tension_max=args.tension_max)
    lim = lim.validate("--tension-min/--tension-max" if lim is not d.limits else "limits")
    a = analyse(d, faults=args.faults, limits=lim, all_fatal=args.all_fatal, fatal_limit=args.limit)
    if args.json:
        print_json(a.to_json())
    else:
        print(check_text(a))
    return 0
