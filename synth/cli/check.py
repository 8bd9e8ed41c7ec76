"""``synth check``: analyse a design file, an inline matrix, or a MuJoCo model (at a posture or over its workspace)."""
from __future__ import annotations

from dataclasses import replace

from synth.analysis.analyse import analyse
from synth.cli.common import (
    add_design_args,
    add_topology_args,
    topology_of,
    design_from_args,
    finite_float,
    nonneg_int,
    print_json,
)
from synth.cli.check_forces import add_force_args, tension_value
from synth.errors import InputError
from synth.problem.design import Limits
from synth.report.text import check_text


def register(sub) -> None:
    p = sub.add_parser("check", help="analyse a structure matrix or a MuJoCo model: controllability, fault "
                                     "tolerance, margins",
                       description="Analyse a design file, an inline matrix, or a MuJoCo model (MODEL.xml, .mjcf, "
                                   ".mjb: B(q) from its tendon Jacobian at a posture, or over its workspace): rank, "
                                   "controllability with its certificate, fault tolerance and fatal failure sets, "
                                   "torque capacity. Past the exact test's size, an LP/MILP method with exact "
                                   "certificates.")
    add_design_args(p)
    p.add_argument("--faults", type=nonneg_int("--faults"), default=None,
                   help="failures for the paper criterion and fault-tolerant capacity (default: the file's, else 1)")
    p.add_argument("--tension-min", type=tension_value("--tension-min"), default=None,
                   help="smallest tendon tension for the capacity: one number, or one per tendon separated by "
                        "commas (default: the file's, else 0; a model's strengths with --site)")
    p.add_argument("--tension-max", type=tension_value("--tension-max"), default=None,
                   help="largest tendon tension for the capacity: one number, or one per tendon, e.g. 40,40,30 "
                        "(default: the file's, else 1; a model's strengths with --site)")
    p.add_argument("--all-fatal", action="store_true",
                   help="list every inclusion-minimal fatal failure set, not only the smallest")
    p.add_argument("--limit", type=nonneg_int("--limit"), default=1000,
                   help="list at most this many fatal sets (default 1000)")
    p.add_argument("--method", default="auto",
                   help="exact (hyperplane test) | lp (LP/MILP with exact certificates, for sizes past the exact "
                        "test) | auto (exact when it fits; default)")
    g = p.add_argument_group("MuJoCo models (give MODEL.xml, .mjcf or .mjb in place of the design file)")
    g.add_argument("--posture", help='joint values in MuJoCo units (radians, metres; or 30deg), e.g. "mcp=0.5,pip=30deg"; '
                                     "the rest from --keyframe or qpos0")
    g.add_argument("--keyframe", help="start from this keyframe's qpos (default qpos0)")
    g.add_argument("--joints", help="analyse a sub-chain: these joints (rows) and the tendons crossing them")
    g.add_argument("--fail-unit", metavar="UNIT", default=None,
                   help="what breaks: tendon (default; a broken tendon removes every actuator on it) or actuator "
                        "(each actuator may be lost alone)")
    g.add_argument("--precision", metavar="REL", type=finite_float("--precision"), default=None,
                   help="relative precision of a model's moment arms: a minor whose sign a change of each nonzero "
                        "moment arm by REL of its column's largest could flip is undecided (default 2^-42 ≈ 2.3e-13; "
                        "0 trusts MuJoCo's float64 to the last bit)")
    g.add_argument("--workspace", action="store_true", help="sample the joint ranges and analyse every posture")
    g.add_argument("--samples", type=nonneg_int("--samples"), default=None,
                   help="postures of the workspace (scrambled Sobol; default 1024)")
    g.add_argument("--grid", type=nonneg_int("--grid"), default=None, help="K points per joint instead of Sobol")
    g.add_argument("--seed", type=nonneg_int("--seed"), default=0, help="Sobol seed (default 0)")
    g.add_argument("--out", metavar="FILE.csv", help="workspace: write one row per posture")
    g.add_argument("--time-limit", type=finite_float("--time-limit"), default=None,
                   help="seconds; a workspace returns what was sampled, marked incomplete (default 600)")
    add_force_args(g)
    add_topology_args(p, routing=False)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


_MODEL_ONLY = ("posture", "keyframe", "joints", "fail_unit", "precision", "workspace", "samples", "grid", "out")


def run_model(args, lim) -> int:
    from synth.models.check import check_model
    from synth.models.report import model_text
    from synth.problem.design import atomic_write_text

    if args.matrix:
        raise InputError("give either a model file or --matrix, not both")
    if args.samples is not None and args.grid is not None:
        raise InputError("--samples and --grid: give one of them")
    if not args.workspace and any(getattr(args, k) is not None for k in ("samples", "grid", "out")):
        raise InputError("--samples/--grid/--out describe a workspace: add --workspace")
    if args.time_limit is not None and args.time_limit <= 0:
        raise InputError(f"--time-limit: expected a positive number of seconds, got {args.time_limit:g}")
    if args.out:
        from synth.cli.common import refuse_input_as_output
        refuse_input_as_output(args.out, args.design, "--out")
        try:
            from synth.problem.design import check_output_path
            check_output_path(args.out, "workspace table", "--out")
        except ImportError:  # pragma: no cover - older design module
            pass
    mc = check_model(args.design, posture=args.posture, keyframe=args.keyframe, joints=args.joints,
                     method=args.method, faults=args.faults, limits=lim, all_fatal=args.all_fatal,
                     fatal_limit=args.limit, workspace=args.workspace, samples=args.samples, grid=args.grid,
                     seed=args.seed, time_limit=args.time_limit,
                     failure_unit="tendon" if args.fail_unit is None else args.fail_unit, precision=args.precision)
    if args.out and mc.workspace is not None:
        atomic_write_text(args.out, mc.workspace.csv_text(), "workspace table")
    if args.json:
        print_json(mc.to_json())
    else:
        print(model_text(mc))
        if args.out:
            print(f"wrote {args.out}: {mc.workspace.count} postures")
    return 0 if mc.decided else 1          # undecided at the model's precision: no verified answer


def with_topology(d, topology):
    """The design with ``--topology``: sizes and zeros checked against it, its joint and tendon names."""
    from synth.problem.design import design_topology
    t = design_topology(topology.to_table(), d.matrix, "--topology")
    return replace(d, topology=t, joint_names=t.joint_names, tendon_names=t.tendon_names)


def run(args) -> int:
    from synth.models.mujoco import is_model_path

    if args.time_limit is not None and args.time_limit <= 0:     # the LP method's budget too, not only a workspace's
        raise InputError(f"--time-limit: expected a positive number of seconds, got {args.time_limit:g}")
    if is_model_path(args.design) and args.site is not None:
        from synth.cli.check_forces import run_site
        if args.matrix:
            raise InputError("give either a model file or --matrix, not both")
        return run_site(args)
    if args.site is not None:
        raise InputError("--site needs a MuJoCo model (.xml, .mjcf or .mjb); a design file gives its fingertip "
                         "in a [forces] table")
    if is_model_path(args.design):
        if args.topology is not None:
            raise InputError("--topology: a MuJoCo model has its own body tree; give --topology with a design file "
                             "or --matrix")
        lim = Limits()
        if args.tension_min is not None or args.tension_max is not None:
            lim = replace(lim, tension_min=lim.tension_min if args.tension_min is None else args.tension_min,
                          tension_max=lim.tension_max if args.tension_max is None else args.tension_max)
        if args.strengths:
            if args.tension_min is not None or args.tension_max is not None:
                raise InputError("--strengths reads the tension limits from the model; drop --tension-min/--tension-max")
            return run_model(args, "model")
        return run_model(args, lim.validate("--tension-min/--tension-max"))
    if args.strengths:
        raise InputError("--strengths needs a MuJoCo model (.xml, .mjcf or .mjb); a design file gives its limits "
                         "in [limits]")
    used = [k for k in _MODEL_ONLY if getattr(args, k) is not None and getattr(args, k) is not False]   # 0 is a value
    if used:
        raise InputError(f"--{used[0].replace('_', '-')} needs a MuJoCo model (.xml, .mjcf or .mjb), not a design "
                         "file or --matrix")
    d = design_from_args(args)
    if args.topology is not None:
        d = with_topology(d, topology_of(args.topology))
    if args.faults is not None and args.faults > d.tendons - d.dof:
        raise InputError(f"--faults {args.faults}: with {d.tendons} tendons and {d.dof} joints at most "
                         f"m - n = {d.tendons - d.dof} tendons can be lost")
    lim = d.limits
    if args.tension_min is not None:
        lim = replace(lim, tension_min=args.tension_min)
    if args.tension_max is not None:
        lim = replace(lim, tension_max=args.tension_max)
    lim = lim.validate("--tension-min/--tension-max" if lim is not d.limits else "limits")
    lim.tension_arrays(d.tendons, "--tension-min/--tension-max" if lim is not d.limits else "limits")
    fp = None
    if args.design and not args.matrix:
        from synth.forces.design import load_force_problem
        fp = load_force_problem(args.design)
    if fp is None and args.direction is not None:
        raise InputError("--direction needs a fingertip: --site with a MuJoCo model, or a [forces] table in the "
                         "design file")
    from synth.models.check import choose_method

    if choose_method(args.method, d.dof, d.tendons) == "lp":
        if args.all_fatal:
            raise InputError("--all-fatal needs the exact method; the LP method finds one smallest fatal set")
        from synth.analysis.lp import analyse_lp
        from synth.models.report import lp_text

        r = analyse_lp(d, limits=lim, time_limit=args.time_limit)
        jn = d.joint_names or tuple(f"joint{i + 1}" for i in range(d.dof))
        tn = d.tendon_names or tuple(str(j + 1) for j in range(d.tendons))
        out = r.to_json()
        if d.joint_names or d.tendon_names:
            out.update(joint_names=list(jn), tendon_names=list(tn))
        if args.json:
            print_json(out)
        else:
            print("\n".join([d.name or f"{d.dof} joints, {d.tendons} tendons",
                             f"  {'method':<16} LP/MILP (HiGHS), every verdict re-proved with exact rationals"]
                            + lp_text(r, jn, tn)))
        return 0
    a = analyse(d, faults=args.faults, limits=lim, all_fatal=args.all_fatal, fatal_limit=args.limit)
    from synth.verify.tolerance import tolerance_for_check   # the design's radius_tolerance
    if lim.per_tendon:
        why = "per-tendon tension limits: the radius tolerance takes one range for every tendon"
        tol_json, tol_text = {"computed": False, "reason": why}, f"  radius tolerance  not computed: {why}"
    else:
        tol_json, tol_text = tolerance_for_check(d.matrix, lim)
    forces = None
    if fp is not None:
        from synth.cli.check_forces import run_design_forces
        forces = run_design_forces(args, d, lim, fp)
    if args.json:
        out = a.to_json()
        if d.joint_names or d.tendon_names:
            out = {"joint_names": list(d.joint_names), "tendon_names": list(d.tendon_names), **out}
        out["radius_tolerance"] = tol_json
        if forces is not None:
            out["forces"] = forces[0]
        if d.topology is not None:
            out["topology"] = {**d.topology.to_table(), "projection": topology_projection(d)}
        print_json(out)
    else:
        print(check_text(a))
        print(tol_text)
        if d.topology is not None:
            print(topology_text(d, a.faults if getattr(a, "faults", None) is not None else d.faults))
        if forces is not None:
            print("\n".join(forces[1]))
    return 0 if forces is None or forces[0]["verified"] else 1


def topology_projection(d, faults: int | None = None) -> list[dict]:
    from synth.pipeline.topology import projection_rows
    f = d.faults if faults is None else faults
    return [{"set": s, "crossing": c, "needed": k} for s, c, k in projection_rows(d.topology, f)]


def topology_text(d, faults: int) -> str:
    """The topology and, per chain and subtree, the tendons crossing it against the projection bound."""
    from synth.pipeline.topology import projection_rows
    t = d.topology
    lines = ["  topology         " + t.describe().replace("\n", "\n                 ")]
    for s, c, k in projection_rows(t, faults):
        lines.append(f"    {s:<20} {c} tendon(s) cross it; {faults} fault(s) need at least {k}"
                     + ("" if c >= k else "  <- too few: not fault tolerant (projection)"))
    return "\n".join(lines)
