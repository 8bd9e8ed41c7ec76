"""``synth plot``: figures of a design (column vectors, capacity before/after failures, routing)."""
from __future__ import annotations

from synth.cli.common import (
    add_design_args,
    design_from_args,
    finite_float,
    nonneg_int,
    print_json,
)
from synth.errors import InputError
from synth.problem.design import Limits


def register(sub) -> None:
    p = sub.add_parser(
        "plot", help="draw a design: column vectors, torque capacity before/after failures, routing",
        description="Write a figure (PNG, or PDF/SVG by the suffix). Kinds: vectors (2 joints: columns of B with "
                    "the cones each may turn in), capacity (2 joints: polygons; 3 joints: sections and "
                    "polytopes; more: radii per failure), routing (schematic of tendons over pulleys), all.")
    add_design_args(p)
    p.add_argument("-o", "--output", required=True, metavar="FILE.png", help="output file")
    p.add_argument("--kind", default="all", help="vectors | capacity | routing | all (default all)")
    p.add_argument("--faults", type=nonneg_int("--faults"), default=None,
                   help="failure-set size drawn for capacity (default: the file's, else 1)")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=None)
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=None)
    p.add_argument("--dpi", type=nonneg_int("--dpi"), default=None, help="resolution (default 130)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from synth.report.plot import DPI, KINDS, plot

    d = design_from_args(args)
    if args.kind not in KINDS:
        raise InputError(f"--kind: expected one of {', '.join(KINDS)}, got {args.kind!r}")
    if args.dpi is not None and not 20 <= args.dpi <= 1200:
        raise InputError(f"--dpi: expected a value between 20 and 1200, got {args.dpi}")
    L = d.limits
    lim = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                 tension_max=L.tension_max if args.tension_max is None else args.tension_max,
                 radius_min=L.radius_min, radius_max=L.radius_max).validate("--tension-min/--tension-max")
    r = plot(d, args.output, kind=args.kind, limits=lim, faults=args.faults, dpi=args.dpi or DPI)
    if args.json:
        print_json({"path": r.path, "kind": r.kind, "width": r.width, "height": r.height, "panels": list(r.panels)})
    else:
        size = f" ({r.width}×{r.height} px)" if r.width else ""
        print(f"wrote {r.path}{size}: {', '.join(r.panels)}")
    return 0
