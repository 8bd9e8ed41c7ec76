"""``synth check``: analyse a design."""
from __future__ import annotations

from ..analysis import analyse
from ..report import check_text
from .common import add_design_args, design_from_args, nonneg_int, print_json


def register(sub) -> None:
    p = sub.add_parser("check", help="analyse a structure matrix: controllability, fault tolerance, margins",
                       description="Analyse a design file or an inline matrix exactly.")
    add_design_args(p)
    p.add_argument("--faults", type=nonneg_int("--faults"), default=None,
                   help="failures for the paper criterion and fault-tolerant capacity (default: the file's, else 1)")
    p.add_argument("--all-fatal", action="store_true",
                   help="list every inclusion-minimal fatal failure set, not only the smallest")
    p.add_argument("--limit", type=nonneg_int("--limit"), default=1000, help="at most this many fatal sets")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    d = design_from_args(args)
    a = analyse(d, faults=args.faults, all_fatal=args.all_fatal, fatal_limit=args.limit)
    if args.json:
        print_json(a.to_json())
    else:
        print(check_text(a))
    return 0
