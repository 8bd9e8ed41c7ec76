"""``synth sweep``: ``solve`` over every combination of sizes and limits (in-process or on Dask), resumable."""
from __future__ import annotations

import argparse
import sys

from synth.cli.common import (
    command_time_limit,
    finite_float,
    flag_message,
    guard_solve,
    nonneg_int,
    print_json,
    search_size_problem,
    time_limit_arg,
    time_limit_of,
)
from synth.errors import InputError
from synth.numfmt import fmt_down


def register(sub) -> None:
    p = sub.add_parser(
        "sweep", help="run solve for every combination of sizes and limits; a CSV row per case, resumable",
        description="Run 'synth solve' for every combination of the lists and ranges given (e.g. --tendons 6:12 "
                    "--faults 1,2 --radius-max 0.5,1), one task per case, in-process or on Dask (--workers, "
                    "--scheduler). Each finished case is appended at once to --out; rerunning with the same "
                    "--out skips the cases it holds. Every solved row is re-checked exactly from its matrix. "
                    "Plot the table with 'synth plot TABLE.csv -o FIG.png'.")
    p.add_argument("--dof", required=True, help="joints: a value, list (2,3) or range (2:4)")
    p.add_argument("--tendons", required=True, help="tendons: a value, list or range (6:12)")
    p.add_argument("--faults", default="1", help="broken tendons to survive: value, list or range (default 1)")
    p.add_argument("--radius-max", default="1", help="largest pulley radius: a value or list (0.5,1; default 1)")
    p.add_argument("--criterion", default="paper", help="paper, exact or paper,exact (default paper)")
    p.add_argument("--radius-min", type=finite_float("--radius-min"), default=0.0, help="smallest nonzero radius")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=0.0)
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=1.0)
    p.add_argument("--margin", type=finite_float("--margin"), default=None, help="minor margin δ (default 1 %% of r^n)")
    p.add_argument("--seed", type=nonneg_int("--seed"), default=0)
    p.add_argument("--starts", type=nonneg_int("--starts"), default=None, help="random starts per class")
    p.add_argument("--time-limit", type=time_limit_arg(), default=None,
                   help="seconds for the whole sweep (total, not per case): no case starts after it and a "
                        "running case is given only the time left; cases not finished are left for a rerun "
                        "(default: none, each case is bounded by --case-time-limit; 0: none)")
    p.add_argument("--case-time-limit", type=time_limit_arg("--case-time-limit"), default=None,
                   help="seconds per case, solve's --time-limit (default 600; 0: none)")
    p.add_argument("--sweep-time-limit", type=time_limit_arg("--sweep-time-limit"), default=None,
                   help=argparse.SUPPRESS)        # the old name of the total limit (--time-limit)
    p.add_argument("--out", required=True, metavar="TABLE.csv", help="CSV table, one row per case (appended)")
    p.add_argument("--designs", default=None, metavar="DIR", help="write each verified design to DIR/*.toml")
    p.add_argument("--workers", type=nonneg_int("--workers"), default=None, metavar="N",
                   help="run the cases on a local Dask cluster of N worker processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run the cases on a running Dask cluster")
    p.add_argument("--progress", action="store_true", help="progress on stderr (default: when it is a terminal)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def guard_case(n: int, m: int, f: int, criterion: str) -> None:
    """The command line's size rules for one case (run in the task: a refused size is an ``impossible`` row)."""
    guard_solve(n, m, f)
    why = search_size_problem(n, m, f, criterion)
    if why:
        raise InputError(f"--dof {n} --tendons {m}: too large to search: {why}")


def run(args) -> int:
    from synth.distributed.sweep import SweepSpec, parse_values, run_sweep
    if args.starts == 0:
        raise InputError("--starts: expected a whole number >= 1, got 0")
    crit = [c.strip() for c in args.criterion.split(",") if c.strip()]
    spec = SweepSpec(dof=tuple(parse_values(args.dof, "--dof")), tendons=tuple(parse_values(args.tendons, "--tendons")),
                     faults=tuple(parse_values(args.faults, "--faults")),
                     radius_max=tuple(parse_values(args.radius_max, "--radius-max", float)),
                     criterion=tuple(dict.fromkeys(crit)), radius_min=args.radius_min, tension_min=args.tension_min,
                     tension_max=args.tension_max, margin=args.margin, seed=args.seed, starts=args.starts,
                     time_limit=time_limit_of(args.case_time_limit))
    progress = args.progress or (sys.stderr.isatty() and not args.json)
    # the total limit counts from the start of the command (imports and checks included)
    limits = [v for v in (args.time_limit, args.sweep_time_limit) if v]
    total = command_time_limit(min(limits)) if limits else None
    r = run_sweep(spec, args.out, designs=args.designs, workers=args.workers, scheduler=args.scheduler,
                  time_limit=total, progress=progress, guard=guard_case, describe=flag_message)
    bad = [row for row in r.rows if row["status"] == "solved" and row["rechecked"] not in ("true", "unchecked")]
    unchecked = sum(1 for row in r.rows if row["status"] == "solved" and row["rechecked"] == "unchecked")
    if args.json:
        print_json({"out": r.out, "cases": r.total, "finished": len(r.rows), "ran": r.ran, "skipped": r.skipped,
                    "complete": r.complete, "stopped_by": r.run.stopped_by or ("time" if r.cut else None), "where": r.run.where, "cut": r.cut,
                    "unchecked": unchecked, "rows": list(r.rows)})
    else:
        print(sweep_text(r))
        if unchecked:
            print(f"{unchecked} solved row(s) read back from {r.out} name no design file to re-verify "
                  "(checked: unchecked); rerun with --designs DIR to keep the designs")
    if bad:
        sys.stderr.write(f"synth sweep: {len(bad)} solved row(s) failed the exact re-check (column rechecked)\n")
        return 1
    return 0 if r.complete else 1


def _num(s: str, digits: int = 4, rounding=None) -> str:
    """A table cell for people; ``rounding`` (fmt_down for a capacity) when the number backs a claim."""
    if s in ("", None):
        return "–"
    try:
        x = float(s)
    except ValueError:
        return s
    return f"{x:.{digits}g}" if rounding is None else rounding(x, digits)


def sweep_text(r) -> str:
    """The table as text: a line per case, then how the run ended."""
    head = ("n", "m", "f", "criterion", "r_max", "status", "checked", "FT", "capacity", "FT capacity", "s", "note")
    lines = []
    for row in r.rows:
        checked = {"true": "yes", "false": "NO", "": "–"}.get(row["rechecked"], row["rechecked"])
        status = row["status"]
        note = row["reason"] if len(row["reason"]) <= 90 else row["reason"][:89] + "…"
        lines.append((row["dof"], row["tendons"], row["faults"], row["criterion"], _num(row["radius_max"]),
                      status, checked, row["fault_tolerance"] or "–", _num(row["capacity_radius"], rounding=fmt_down),
                      _num(row["fault_tolerant_capacity"], rounding=fmt_down), _num(row["seconds"], 3), note))
    w = [max(len(str(x[i])) for x in [head] + lines) for i in range(len(head) - 1)]
    out = ["  ".join(f"{x[i]!s:<{w[i]}}" for i in range(len(w))) + f"  {x[-1]}" for x in [head] + lines]
    state = "complete" if r.complete else f"INCOMPLETE ({r.run.stopped_by or ('time' if r.cut else 'stopped')}: rerun to continue)"
    cut = f", {r.cut} cut short by --time-limit" if r.cut else ""
    out.append(f"{len(r.rows)}/{r.total} cases in {r.out} ({r.ran} run now, {r.skipped} from before{cut}, "
               f"{r.run.where}) — {state}")
    return "\n".join(out)
