"""``synth check ... --site NAME`` (a MuJoCo site) and design files with a [forces] table: fingertip force sets."""
from __future__ import annotations

import math

from synth.cli.common import ArgumentError, print_json
from synth.errors import InputError


def tension_value(flag: str):
    """An argparse type: one number for every tendon, or a comma-separated list of one per tendon."""
    def conv(s: str):
        parts = [p.strip() for p in s.split(",")]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise ArgumentError(f"expected a number or numbers separated by commas (one per tendon), "
                                             f"got {s!r}") from None
        if not all(math.isfinite(v) for v in vals):
            raise ArgumentError(f"expected finite numbers, got {s!r}")
        return vals[0] if len(vals) == 1 else tuple(vals)
    return conv


def add_force_args(g) -> None:
    g.add_argument("--strengths", action="store_true",
                   help="tension limits from the model (muscle peak forces, motor gear x control and force "
                        "ranges): the capacity in the model's units (N·m); one posture, exact method")
    g.add_argument("--site", help="the force sets of this site (a fingertip): intact, after each loss of --faults "
                                  "tendons, robust; in the model's units with the model's strengths")
    g.add_argument("--direction", help="with --site or a design file's [forces]: the largest force along this "
                                       "direction, e.g. 0,0,-1 (certified by tensions and a dual bound)")


def _direction(args):
    from synth.forces.model import parse_vector
    return parse_vector(args.direction, "--direction")


def run_site(args) -> int:
    """``synth check MODEL.xml --site NAME``."""
    from synth.forces.model import model_forces
    from synth.report.forces import force_lines

    for flag, bad in (("--all-fatal", args.all_fatal), ("--method", args.method != "auto"),
                      ("--precision", getattr(args, "precision", None) is not None),
                      ("--fail-unit", getattr(args, "fail_unit", None) is not None),
                      ("--topology", getattr(args, "topology", None) is not None)):
        if bad:
            raise InputError(f"{flag} belongs to the structure-matrix analysis; the force sets of --site do not "
                             "use it (drop it, or drop --site)")
    if args.workspace:
        return run_site_workspace(args)
    for k in ("samples", "grid", "out"):
        if getattr(args, k) is not None:
            raise InputError("--samples/--grid/--out describe a workspace: add --workspace")
    faults = 1 if args.faults is None else args.faults
    mf = model_forces(args.design, args.site, posture=args.posture, keyframe=args.keyframe, joints=args.joints,
                      faults=faults, direction=_direction(args), tension_min=args.tension_min,
                      tension_max=args.tension_max)
    if args.json:
        print_json(mf.to_json())
    else:
        fa = mf.analysis
        head = [f"{mf.model.path}: site {mf.site}, {len(mf.rows)} joints, {len(mf.cols)} pulling elements",
                f"  {'joints':<16} {'  '.join(mf.joint_names)}",
                f"  {'posture':<16} " + "  ".join(f"{k}={v:.4g}" for k, v in mf.posture.items())
                + ("" if mf.keyframe is None else f"  (keyframe {mf.keyframe})")]
        head += [f"  {'note':<16} {n}" for n in mf.notes]
        print("\n".join(head + force_lines(fa, mf.axes, "N", mf.limit_sources)))
    return 0 if mf.analysis.verified else 1


def run_site_workspace(args) -> int:
    from synth.cli.common import refuse_input_as_output
    from synth.forces.workspace import force_workspace
    from synth.problem.design import atomic_write_text, check_output_path

    if args.samples is not None and args.grid is not None:
        raise InputError("--samples and --grid: give one of them")
    if args.out:
        refuse_input_as_output(args.out, args.design, "--out")
        check_output_path(args.out, "workspace table", "--out")
    faults = 1 if args.faults is None else args.faults
    ws = force_workspace(args.design, args.site, joints=args.joints, keyframe=args.keyframe, posture=args.posture,
                         samples=args.samples, grid=args.grid, seed=args.seed, faults=faults,
                         tension_min=args.tension_min, tension_max=args.tension_max, time_limit=args.time_limit)
    if args.out:
        atomic_write_text(args.out, ws.csv_text(), "workspace table")
    if args.json:
        print_json(ws.to_json())
    else:
        print(ws.text())
        if args.out:
            print(f"wrote {args.out}: {ws.count} postures")
    return 0 if ws.verified else 1


def run_design_forces(args, d, lim, fp) -> tuple[dict, list[str]]:
    """The force analysis of a design file's [forces] table: (JSON, text lines)."""
    from synth.forces import analyse_forces
    from synth.report.forces import force_lines

    lo, hi = lim.tension_arrays(d.tendons, "limits")
    u = _direction(args)
    if u is None and fp.direction is not None:
        u = fp.direction
    faults = d.faults if args.faults is None else args.faults
    fa = analyse_forces(fp.jacobian, d.as_array(), lo, hi, faults=faults, direction=u,
                        tendon_names=d.tendon_names, limits_source="the design file's" if lim is d.limits
                        else "given")
    axes = ("x", "y") if fp.jacobian.shape[0] == 2 else ("x", "y", "z")
    out = fa.to_json()
    if fp.link_lengths is not None:
        out.update(link_lengths=list(fp.link_lengths), posture=list(fp.posture))
    head = ["", "fingertip forces" + (f" (planar chain, links {', '.join(f'{x:g}' for x in fp.link_lengths)}, "
                                      f"posture {', '.join(f'{x:g}' for x in fp.posture)} rad)"
                                      if fp.link_lengths else " (the design's site Jacobian)")]
    return out, head + force_lines(fa, axes, "N")
