"""``synth solve --link-lengths ... --postures ...``: design a planar chain for its fingertip force after failures."""
from __future__ import annotations

import math

from synth.cli.common import print_json
from synth.errors import InputError


def add_fingertip_args(p) -> None:
    g = p.add_argument_group("design for the fingertip (a planar chain)")
    g.add_argument("--link-lengths", metavar="L1,L2,...",
                   help="the chain's link lengths (one per joint): the objective becomes the force its tip is sure "
                        "to exert in every direction after any --faults broken tendons, at the worst of --postures")
    g.add_argument("--postures", metavar="Q;Q;...",
                   help='joint angles in radians, postures separated by ";", e.g. "0.4,0.7,0.5;0.2,0.3,0.2" '
                        "(default: all joints at 0.3)")
    g.add_argument("--polish-time", type=float, default=None,
                   help="seconds of the local search after solve's design (default 20)")


def run_fingertip(args, spec, say) -> int:
    from synth.forces.analyse import round_down
    from synth.pipeline.fingertip import design_fingertip, fingertip_toml, parse_postures
    from synth.problem.design import atomic_write_text, check_output_path

    try:
        L = [float(x) for x in args.link_lengths.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--link-lengths: expected lengths separated by commas, got {args.link_lengths!r}") from None
    Q = parse_postures(args.postures, spec.n) if args.postures else [[0.3] * spec.n]
    if args.polish_time is not None and not (math.isfinite(args.polish_time) and args.polish_time >= 0):
        raise InputError(f"--polish-time: expected seconds >= 0, got {args.polish_time}")
    if args.output:
        check_output_path(args.output, "design file", "-o")
    r = design_fingertip(spec, L, Q, solve_kwargs={"criterion": args.criterion, "pattern": args.pattern,
                                                   "starts": args.starts},
                         polish_time=args.polish_time, progress=say)
    written = None
    if args.output and r.ok:
        atomic_write_text(args.output, fingertip_toml(
            r, comment=f"written by synth solve --dof {spec.n} --tendons {spec.m} --faults {spec.faults} "
                       f"--link-lengths {args.link_lengths}\nverified: {r.fault_tolerance}-fault tolerant (exact); "
                       f"fingertip force sure in every direction after any {spec.faults} broken: "
                       f"{round_down(r.objective):.4g}"), "design file")
        written = args.output
    if args.json:
        print_json({**r.to_json(), "written": written})
        return 0 if r.ok else 1
    if r.design is None:
        print("no design: " + "; ".join(r.notes))
        return 1
    k = spec.faults
    lines = [f"fingertip design: {spec.n} joints, {spec.m} tendons, links "
             + ", ".join(f"{x:g}" for x in r.link_lengths) + f", {len(r.postures)} posture(s)",
             f"  {'verdict':<16} {'verified' if r.ok else 'NOT verified'}: {r.fault_tolerance}-fault tolerant "
             "(exact test)",
             f"  {'objective':<16} the tip is sure to exert {round_down(r.objective):.4g} N in every direction after "
             f"any {k} broken tendon{'s' if k != 1 else ''}, at every posture (solve's design: "
             f"{round_down(r.start_objective):.4g} N)",
             f"  {'worst posture':<16} " + ", ".join(f"{x:g}" for x in r.postures[r.worst_posture]) + " rad",
             "  matrix           " + "\n                   ".join(
                 "  ".join(f"{float(x):>10.6g}" for x in row) for row in r.design.matrix),
             f"  {'search':<16} {r.evaluations} evaluations, {r.seconds:.1f} s"]
    lines += [f"  {'note':<16} {n}" for n in r.notes]
    if written:
        lines.append(f"wrote {written} (check it: synth check {written})")
    print("\n".join(lines))
    return 0 if r.ok else 1
