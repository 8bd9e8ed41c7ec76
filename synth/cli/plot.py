"""``synth plot``: figures of a design (column vectors, capacity before/after failures, routing)."""
from __future__ import annotations

from synth.cli.common import (
    add_design_args,
    check_output_arg,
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
    p.add_argument("--kind", default="all", help="vectors | capacity | routing | all (default all); topology: the kinematic tree and the "
                        "routing of a masked design; forces: a [forces] table")
    p.add_argument("--faults", type=nonneg_int("--faults"), default=None,
                   help="failure-set size drawn for capacity (default: the file's, else 1)")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=None)
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=None)
    p.add_argument("--dpi", type=nonneg_int("--dpi"), default=None, help="resolution (default 130)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    g = p.add_argument_group("MuJoCo models (MODEL.xml in place of the design file)")
    g.add_argument("--workspace", action="store_true", help="draw the level and fault-tolerant capacity over two joints")
    g.add_argument("--axes", help="the two joints, e.g. --axes mcp,pip (the others stay at the posture)")
    g.add_argument("--grid", type=nonneg_int("--grid"), default=41, help="points per axis (default 41)")
    g.add_argument("--posture", help='the other joints, e.g. "dip=0.3" (default qpos0)')
    g.add_argument("--keyframe", help="start from this keyframe")
    g.add_argument("--joints", help="rows analysed (default all hinge/slide joints)")
    g.add_argument("--site", help="draw this site's force sets (intact and robust to --faults losses); with "
                                  "--workspace the robust fraction and worst loss over --axes")
    p.set_defaults(func=run)


def run_model(args) -> int:
    from synth.models.check import select
    from synth.models.mujoco import parse_names, parse_posture, read_model
    from synth.models.workspace import map_workspace
    from synth.report.workspace import plot_workspace

    if getattr(args, "site", None) is not None:
        return run_site(args)
    if not args.workspace:
        raise InputError("plotting a MuJoCo model needs --workspace --axes j1,j2, or --site NAME")
    axes = parse_names(args.axes, "--axes") if args.axes else None
    if not axes or len(axes) != 2:
        raise InputError("--axes: name exactly two joints, e.g. --axes mcp,pip")
    if not 2 <= args.grid <= 400:
        raise InputError(f"--grid: expected 2 to 400 points per axis, got {args.grid}")
    from synth.report.plot import check_figure_format      # before the workspace is mapped
    check_figure_format(args.output.rsplit(".", 1)[-1].lower() if "." in args.output else "png")
    tm = read_model(args.design)
    q = tm.posture(parse_posture(args.posture), args.keyframe)
    rows, cols, _ = select(tm, parse_names(args.joints, "--joints") if args.joints else None, q)
    tm.coupling_notes(rows)                        # coupled rows are refused as by check
    cols = tm.failure_units(cols, "tendon")        # a broken tendon removes every actuator on it, as check
    ax = [tm.joint_index(a, "--axes") for a in axes]
    lo = Limits()
    if args.tension_min is not None or args.tension_max is not None:
        lo = Limits(tension_min=lo.tension_min if args.tension_min is None else args.tension_min,
                    tension_max=lo.tension_max if args.tension_max is None else args.tension_max)
    lo = lo.validate("--tension-min/--tension-max")
    ws = map_workspace(tm, rows, cols, q, grid=args.grid, sample_rows=ax, t_min=lo.tension_min,
                       t_max=lo.tension_max, faults=1 if args.faults is None else args.faults, analyse_worst=False)
    r = plot_workspace(ws, args.output, dpi=args.dpi or 130)
    if args.json:
        print_json({"path": r.path, "kind": "workspace", "width": r.width, "height": r.height,
                    "panels": list(r.panels), "postures": ws.count})
    else:
        print(f"wrote {r.path} ({r.width}×{r.height} px): {', '.join(r.panels)} over {', '.join(axes)}, "
              f"{ws.count} postures")
    return 0


def _dpi(args) -> int:
    if args.dpi is not None and not 20 <= args.dpi <= 1200:
        raise InputError(f"--dpi: expected a value between 20 and 1200, got {args.dpi}")
    return args.dpi or 130


def run_site(args) -> int:
    """``synth plot MODEL.xml --site NAME``: the force sets at the posture, or over --axes with --workspace."""
    from synth.report.force_plot import plot_force_workspace, plot_forces
    from synth.report.plot import check_figure_format

    dpi = _dpi(args)
    check_figure_format(args.output.rsplit(".", 1)[-1].lower() if "." in args.output else "png")
    check_output_arg(args.output, "-o", "figure")
    faults = 1 if args.faults is None else args.faults
    if args.workspace:
        from synth.forces.workspace import force_workspace
        from synth.models.mujoco import parse_names, read_model
        axes = parse_names(args.axes, "--axes") if args.axes else None
        if not axes or len(axes) != 2:
            raise InputError("--axes: name exactly two joints, e.g. --axes mcp,pip")
        if not 2 <= args.grid <= 400:
            raise InputError(f"--grid: expected 2 to 400 points per axis, got {args.grid}")
        tm = read_model(args.design)
        ax = [tm.joint_index(a, "--axes") for a in axes]
        ws = force_workspace(tm, args.site, joints=args.joints, keyframe=args.keyframe, posture=args.posture,
                             grid=args.grid, faults=faults, tension_min=args.tension_min,
                             tension_max=args.tension_max, sample_rows=ax)
        r = plot_force_workspace(ws, args.output, dpi=dpi)
        extra = {"postures": ws.count}
        text = f"robust fraction and worst loss over {', '.join(axes)}, {ws.count} postures"
    else:
        from synth.forces.model import model_forces
        mf = model_forces(args.design, args.site, posture=args.posture, keyframe=args.keyframe, joints=args.joints,
                          faults=faults, tension_min=args.tension_min, tension_max=args.tension_max, verify=False)
        r = plot_forces(mf.analysis, args.output, mf.axes, "N", f"{mf.model.path}: site {mf.site}", dpi=dpi)
        extra = {"robust_fraction": mf.analysis.robust_fraction}
        text = f"{', '.join(r.panels)} (intact and robust to {faults} loss{'es' if faults != 1 else ''})"
    if args.json:
        print_json({"path": r.path, "kind": "forces", "width": r.width, "height": r.height,
                    "panels": list(r.panels), **extra})
    else:
        print(f"wrote {r.path} ({r.width}×{r.height} px): {text}")
    return 0


def run_design_forces(args) -> int:
    """``synth plot design.toml --kind forces``: the [forces] table's force sets."""
    from synth.forces import analyse_forces
    from synth.forces.design import load_force_problem
    from synth.report.force_plot import plot_forces
    from synth.report.plot import check_figure_format

    dpi = _dpi(args)
    check_figure_format(args.output.rsplit(".", 1)[-1].lower() if "." in args.output else "png")
    check_output_arg(args.output, "-o", "figure")
    if not args.design or args.matrix:
        raise InputError("--kind forces needs a design file with a [forces] table (link lengths or a site Jacobian)")
    fp = load_force_problem(args.design)
    if fp is None:
        raise InputError(f"{args.design}: no [forces] table; give link_lengths (a planar chain) or jacobian")
    d = fp.design
    L = d.limits
    if args.tension_min is not None or args.tension_max is not None:
        L = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                   tension_max=L.tension_max if args.tension_max is None else args.tension_max).validate(
                       "--tension-min/--tension-max")
    lo, hi = L.tension_arrays(d.tendons)
    faults = d.faults if args.faults is None else args.faults
    fa = analyse_forces(fp.jacobian, d.as_array(), lo, hi, faults=faults, tendon_names=d.tendon_names, verify=False)
    axes = ("x", "y") if fp.jacobian.shape[0] == 2 else ("x", "y", "z")
    r = plot_forces(fa, args.output, axes, "N", d.name or str(args.design), dpi=dpi)
    if args.json:
        print_json({"path": r.path, "kind": "forces", "width": r.width, "height": r.height,
                    "panels": list(r.panels), "robust_fraction": fa.robust_fraction})
    else:
        print(f"wrote {r.path} ({r.width}×{r.height} px): {', '.join(r.panels)}")
    return 0


def run(args) -> int:
    from synth.models.mujoco import is_model_path
    from synth.report.plot import DPI, KINDS, plot

    if is_model_path(args.design):
        return run_model(args)
    if args.design and str(args.design).lower().endswith(".csv"):     # a sweep table (synth sweep)
        from synth.distributed.plot import plot_sweep
        if args.dpi is not None and not 20 <= args.dpi <= 1200:
            raise InputError(f"--dpi: expected a value between 20 and 1200, got {args.dpi}")
        fig = plot_sweep(args.design, args.output, dpi=args.dpi or 130)
        if args.json:
            print_json({"path": fig.path, "kind": "sweep", "width": fig.width, "height": fig.height,
                        "lines": {f"{n},{f}": pts for (n, f), pts in fig.lines.items()}})
        else:
            print(f"wrote {fig.path}: best fault-tolerant capacity vs tendons, {len(fig.lines)} line(s)")
        return 0
    if args.workspace:
        raise InputError("--workspace needs a MuJoCo model (.xml, .mjcf or .mjb)")
    if getattr(args, "site", None) is not None:
        raise InputError("--site needs a MuJoCo model (.xml, .mjcf or .mjb); for a design file with a [forces] "
                         "table use --kind forces")
    if args.kind == "forces":
        return run_design_forces(args)
    d = design_from_args(args)
    if args.kind == "topology":        # the kinematic tree and the routing (report/topology_plot.py)
        from synth.report.topology_plot import plot_topology

        if args.dpi is not None and not 20 <= args.dpi <= 1200:
            raise InputError(f"--dpi: expected a value between 20 and 1200, got {args.dpi}")
        check_output_arg(args.output, "-o", "figure")
        r = plot_topology(d, args.output, dpi=args.dpi or DPI)
        if args.json:
            print_json({"path": r.path, "kind": r.kind, "width": r.width, "height": r.height, "panels": list(r.panels)})
        else:
            print(f"wrote {r.path} ({r.width}×{r.height} px): {', '.join(r.panels)}")
        return 0
    if args.kind not in KINDS:
        raise InputError(f"--kind: expected one of {', '.join(KINDS)}, got {args.kind!r}")
    if args.dpi is not None and not 20 <= args.dpi <= 1200:
        raise InputError(f"--dpi: expected a value between 20 and 1200, got {args.dpi}")
    L = d.limits
    lim = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                 tension_max=L.tension_max if args.tension_max is None else args.tension_max,
                 radius_min=L.radius_min, radius_max=L.radius_max).validate("--tension-min/--tension-max").scalar(
                     "synth plot (except --kind forces)")
    if args.faults is not None and args.faults > d.tendons - d.dof:
        raise InputError(f"--faults {args.faults}: with {d.tendons} tendons and {d.dof} joints at most m - n = "
                         f"{d.tendons - d.dof} tendons can be lost")
    big = lim.tension_max * float(abs(d.as_array()).sum())
    if not 1e-100 < big < 1e100:
        raise InputError(f"--tension-max {lim.tension_max:g}: torques of about {big:.3g} cannot be drawn (a figure "
                         "needs magnitudes within 1e-100 .. 1e100); use other units")
    check_output_arg(args.output, "-o", "figure")
    r = plot(d, args.output, kind=args.kind, limits=lim, faults=args.faults, dpi=args.dpi or DPI)
    if args.json:
        print_json({"path": r.path, "kind": r.kind, "width": r.width, "height": r.height, "panels": list(r.panels)})
    else:
        size = f" ({r.width}×{r.height} px)" if r.width else ""
        print(f"wrote {r.path}{size}: {', '.join(r.panels)}")
    return 0
