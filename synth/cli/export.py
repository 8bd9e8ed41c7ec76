"""``synth export``: write a design as a MuJoCo model (MJCF); and the mechanism flags of ``synth solve``."""
from __future__ import annotations

import sys

from synth.cli.common import (
    add_design_args,
    check_output_arg,
    design_from_args,
    finite_float,
    print_json,
    refuse_input_as_output,
)
from synth.errors import InputError
from synth.numfmt import fmt_down, fmt_up
from synth.problem.design import Limits
from synth.report.mjcf import TENDON_MODELS, ChainGeometry, default_scale
from synth.report.mjcf_export import export_mjcf
from synth.tolerances import EXPORT_RTOL


def register(sub) -> None:
    p = sub.add_parser(
        "export", help="write a design as a MuJoCo model: planar chain, pulley-routed tendons, tension-limited "
                       "motors",
        description="Write an MJCF file: an n-link planar chain with hinge joints and one tendon per column of B. "
                    "Default (--tendon-model pulley): spatial tendons wrapping a pulley of radius S|b_ij| at "
                    "each joint they cross, on the side sign(b_ij), so MuJoCo computes the moment arms S*B "
                    "itself; --tendon-model fixed: fixed tendons with coef = -b_ij. One motor per tendon "
                    "(control = tension, limited to [tension-min, tension-max]; gear -1/S or -1), so that "
                    "MuJoCo's qfrc_actuator = B xi.")
    add_design_args(p)
    p.add_argument("--mjcf", required=True, metavar="FILE.xml", help="output file")
    p.add_argument("--link-length", type=finite_float("--link-length"), default=0.1, help="m (default 0.1)")
    p.add_argument("--link-mass", type=finite_float("--link-mass"), default=0.05, help="kg (default 0.05)")
    p.add_argument("--damping", type=finite_float("--damping"), default=0.0, help="joint damping (default 0)")
    p.add_argument("--tendon-model", choices=TENDON_MODELS, default="pulley",
                   help="pulley (default): MuJoCo routes spatial tendons over pulleys; fixed: linear fixed tendons")
    p.add_argument("--scale", type=finite_float("--scale"), default=None,
                   help="metres per unit of B: pulley radius = scale*|b_ij| (default: largest pulley a quarter "
                        "of --link-length)")
    p.add_argument("--joint-range", type=finite_float("--joint-range"), default=90.0,
                   help="joint range in degrees either side of straight, pulley model (default 90, at most 110)")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=None)
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=None)
    p.add_argument("--tree", action="store_true",
                   help="a branching model: each joint hangs from the last earlier joint whose tendons include "
                        "all of its own (fingers on a shared base, read from B's zeros); a design file with a "
                        "[topology] uses its tree without this flag")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _range_words(lim: Limits) -> str:
    """'in [0, 1]' for one range, 'per tendon: min …, max …' for per-tendon strengths."""
    return lim.describe() if lim.per_tendon else f"in {lim.describe()}"


def run(args) -> int:
    d = design_from_args(args)
    topo = getattr(d, "topology", None)
    parent = tuple(topo.parent) if topo is not None else ("auto" if args.tree else None)
    if not args.mjcf.strip():
        raise InputError("--mjcf: empty file name; give the output path, e.g. --mjcf chain.xml")
    L = d.limits
    lim = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                 tension_max=L.tension_max if args.tension_max is None else args.tension_max,
                 radius_min=L.radius_min, radius_max=L.radius_max).validate("--tension-min/--tension-max")
    lim.tension_arrays(len(d.matrix[0]), "--tension-min/--tension-max")   # per-tendon lists: one per tendon
    geo = ChainGeometry(link_length=args.link_length, link_mass=args.link_mass, damping=args.damping,
                        joint_range=args.joint_range).validate()
    pulley = args.tendon_model == "pulley"
    if args.scale is not None and not pulley:
        raise InputError("--scale: only the pulley model has pulleys; drop --scale or use --tendon-model pulley")
    scale = (default_scale(d, geo) if args.scale is None else args.scale) if pulley else None
    refuse_input_as_output(args.mjcf, args.design, "--mjcf")
    check_output_arg(args.mjcf, "--mjcf", "MJCF file")
    ex = export_mjcf(d, args.mjcf, limits=lim, geometry=geo, tendon_model=args.tendon_model, scale=scale,
                     parent=parent)
    path, rb = ex.path, ex.read_back
    loaded = None if rb is None else f"MuJoCo {ex.mujoco_version} loads it: nq={ex.nq}, ntendon={ex.ntendon}, nu={ex.nu}"
    checked = None if rb is None else (
        f"read back: moment arms within {EXPORT_RTOL:g} of B (relative; largest {fmt_up(rb.largest_error, 2)}) at "
        f"{rb.postures} posture{'s' if rb.postures != 1 else ''}, "
        + ("minor signs and level" if rb.precision is not None else "level (LP/MILP method, exact certificates)")
        + f" ({'not controllable' if rb.level < 0 else f'{rb.level}-fault tolerant'}) exactly as designed")
    info = {"mjcf": str(path), "joints": d.dof, "tendons": d.tendons, "tension_min": lim.tension_min,
            "tension_max": lim.tension_max, "link_length": geo.link_length, "link_mass": geo.link_mass,
            "tendon_model": args.tendon_model, "scale": scale,
            "joint_range_deg": geo.joint_range if pulley else None, "mujoco_check": loaded,
            "tree": None if ex.parent is None else [p + 1 for p in ex.parent],
            "read_back": None if rb is None else rb.to_json()}
    if args.json:
        print_json(info)
    else:
        if pulley:
            print(f"wrote {path}: {d.dof} hinge joints (range ±{geo.joint_range:g}°), {d.tendons} spatial tendons "
                  f"on pulleys of radius {scale:.6g}·|b_ij| m, {d.tendons} tendon motors (gear -1/{scale:.6g}, "
                  f"tension {_range_words(lim)} in B's units)")
        else:
            print(f"wrote {path}: {d.dof} hinge joints, {d.tendons} fixed tendons (coef = -b_ij), "
                  f"{d.tendons} tendon motors (gear -1, tension {_range_words(lim)})")
        if ex.parent is not None:
            roots = sum(1 for p in ex.parent if p < 0)
            branch = sum(1 for i in range(-1, d.dof) if sum(1 for p in ex.parent if p == i) > 1)
            print(f"  tree: parent joint of each joint {' '.join(str(p + 1) for p in ex.parent)} (0: the base); "
                  f"{roots} root(s), {branch} branching joint(s)")
        if loaded:
            print(f"  {loaded}")
            print(f"  {checked}")
        else:
            print("  not read back: MuJoCo is not installed (pip install mujoco), so the moment arms were not checked")
    return 0


# ------------------------------------------------ synth solve --radii/--grid/--tolerance
def add_buildable_args(p) -> None:
    """The mechanism flags of ``synth solve``: buildable pulley sizes and tolerance to manufacturing error."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--radii", default=None, metavar="R1,R2,...",
                   help="buildable pulley sizes: every entry 0 or ± one of these (exact: 0.1 is 1/10); the best "
                        "fault-tolerant capacity under that restriction, verified exactly")
    g.add_argument("--grid", default=None, metavar="G",
                   help="buildable pulley sizes: every entry a multiple of G with |b| <= --radius-max")
    p.add_argument("--tolerance", type=finite_float("--tolerance"), default=None, metavar="EPS",
                   help="require a design that keeps its fault tolerance for every error < EPS of each nonzero "
                        "entry (certified by radius_tolerance; re-solved with larger margins/other seeds if not)")


def buildable_requested(args) -> bool:
    return any(getattr(args, k, None) is not None for k in ("radii", "grid", "tolerance"))


def _catalogue(args, spec):
    from synth.realise.discrete import grid_catalogue, radii_catalogue

    L = spec.limits
    if args.radii is not None:
        return radii_catalogue(args.radii, L.radius_min, L.radius_max)
    if args.grid is not None:
        return grid_catalogue(args.grid, L.radius_max, L.radius_min)
    return None


def run_buildable(args, r, spec, rerun, say) -> int:
    """After ``solve``: tolerance re-solves, discrete sizes, report and -o. ``rerun(spec)`` solves again."""
    import dataclasses
    import time as _time

    from synth.pipeline.solve import solve_text
    from synth.problem.design import Design, write_design
    from synth.realise.discrete import discrete_text, discretise
    from synth.verify.tolerance import (
        TOLERANCE_ATTEMPTS,
        radius_tolerance,
        tolerance_text,
    )

    t0 = _time.monotonic()
    cat = _catalogue(args, spec)        # validated before any long work would be wasted
    eps = args.tolerance
    if eps is not None and not eps > 0:
        raise InputError(f"--tolerance: expected a positive error bound, got {eps:g}")
    L = spec.limits
    lines, out, ok = [], {}, r.ok
    tol = None
    if r.method == "composed" and r.matrix is not None:
        from synth.pipeline.compose import exact_fits
        if not exact_fits(r.dof, r.tendons, r.faults):
            return _buildable_composed(args, r, spec, cat, eps, say)
    if ok and eps is not None and cat is None:
        tol = radius_tolerance(r.matrix, L.tension_min, L.tension_max)
        tries = [(4 ** a, spec.seed + a) for a in range(1, TOLERANCE_ATTEMPTS)]
        for factor, seed in tries:
            if tol.epsilon is not None and tol.epsilon > eps:
                break
            if spec.time_limit is not None and _time.monotonic() - t0 > spec.time_limit:
                break
            if say:
                say(f"tolerance {fmt_down(tol.epsilon or 0)} <= {eps:g}: solving again with margin x{factor}, "
                    f"seed {seed}")
            r2 = rerun(dataclasses.replace(spec, margin=spec.delta * factor, seed=seed))
            if r2.ok:
                t2 = radius_tolerance(r2.matrix, L.tension_min, L.tension_max)
                if (t2.epsilon or 0) > (tol.epsilon or 0):
                    r, tol = r2, t2
    final = r.design() if r.ok else None
    disc = None
    if ok and cat is not None:
        disc = discretise(r.matrix, r.faults, cat, L.tension_min, L.tension_max, time_limit=spec.time_limit,
                          seed=spec.seed, continuous_capacity=r.fault_tolerant_capacity, progress=say,
                          mask=spec.routing)
        out["discrete"] = disc.to_json()
        lines.append(discrete_text(disc))
        ok = disc.ok
        final = Design(matrix=disc.matrix, faults=r.faults, limits=r.limits,
                       name=f"synth solve: {r.dof} joints, {r.tendons} tendons, {r.faults}-fault tolerant, "
                            f"{cat.label}") if ok else None
        if ok and eps is not None:
            tol = radius_tolerance(disc.matrix, L.tension_min, L.tension_max)
    if final is not None and tol is None:
        tol = radius_tolerance(final.matrix, L.tension_min, L.tension_max)
    if tol is not None:
        out["radius_tolerance"] = tol.to_json()
        lines.append(tolerance_text(tol, column=20))
        if eps is not None and not (tol.epsilon is not None and tol.epsilon > eps):
            ok = False
            lines.append(f"  not met: --tolerance {eps:g} asked, the best certified tolerance found is "
                         f"{fmt_down(tol.epsilon or 0, 6)}")
    written = None
    if args.output and ok and final is not None:
        note = f"buildable sizes {cat.label}; " if cat is not None else ""
        write_design(final, args.output,
                     comment=f"written by synth solve --dof {r.dof} --tendons {r.tendons} --faults {r.faults} "
                             f"--seed {r.seed}\n{note}verified exactly: "
                             f"{disc.fault_tolerance if disc else r.fault_tolerance}-fault tolerant, "
                             f"fault-tolerant capacity "
                             f"{fmt_down(disc.fault_tolerant_capacity if disc else r.fault_tolerant_capacity, 6)}"
                             + (f"; radius tolerance {fmt_down(tol.epsilon, 6)}" if tol and tol.epsilon else ""))
        written = args.output
    if args.json:
        js = r.to_json()
        js.update(out)
        js["written"] = written
        js["ok"] = ok
        print_json(js)
    else:
        print(solve_text(r, None if disc else written))
        print("\n".join(lines))
        if written and disc:
            print(f"  written           {written}  (the buildable design; read it back with: synth check {written})")
    if args.output and not ok:
        sys.stderr.write(f"synth solve: no design meets the request, so {args.output} was not written\n")
    return 0 if ok else 1


def _buildable_composed(args, r, spec, cat, eps, say) -> int:
    """--radii/--grid/--tolerance for a composed design past the exact limits: block by block
    (synth.pipeline.compose.discretise_composed, composed_tolerance), the whole verified again."""
    from synth.pipeline.compose import composed_tolerance, discretise_composed
    from synth.pipeline.solve import solve_text
    from synth.problem.design import Design, write_design
    from synth.realise.discrete import discrete_text

    L = spec.limits
    B, ok, disc, out = r.matrix, r.ok, None, {}
    lines = []
    if ok and cat is not None:
        disc = discretise_composed(r.matrix, spec.routing, r.faults, cat, L, time_limit=spec.time_limit,
                                   seed=spec.seed, continuous_capacity=r.fault_tolerant_capacity, progress=say)
        out["discrete"] = disc.to_json()
        lines.append(discrete_text(disc))
        ok, B = disc.ok, disc.matrix
    if ok:
        e, k = composed_tolerance(B, spec.routing, r.faults, L)
        out["radius_tolerance"] = {"epsilon": e, "certified": "by the composition rule from each block's exact "
                                              "certificate", "weakest_block": k + 1}
        lines.append(f"  radius tolerance  ε = {fmt_down(e, 6)} [certified: each block's exact certificate, the whole "
                     f"by the composition rule; weakest block {k + 1}]: every nonzero b_ij may be off by less than ε "
                     "(zeros stay zero) and the design stays "
                     f"{r.faults}-fault tolerant; no upper side is claimed for the whole")
        if eps is not None and not e > eps:
            ok = False
            lines.append(f"  not met: --tolerance {eps:g} asked, the certified tolerance is {fmt_down(e, 6)}")
    written = None
    if args.output and ok:
        write_design(Design(matrix=B, faults=r.faults, limits=r.limits, name=f"synth solve: {r.dof} joints, "
                            f"{r.tendons} tendons, composed"), args.output,
                     comment=f"written by synth solve --dof {r.dof} --tendons {r.tendons} --faults {r.faults} "
                             f"--seed {r.seed}\nverified: {r.faults}-fault tolerant (LP/MILP method)")
        written = args.output
    if args.json:
        js = r.to_json()
        js.update(out)
        js["written"], js["ok"] = written, ok
        print_json(js)
    else:
        print(solve_text(r, None))
        print("\n".join(lines))
        if written:
            print(f"  written           {written}  (read it back with: synth check {written} --method lp)")
    return 0 if ok else 1


def check_buildable_args(args, spec) -> None:
    """Validate --radii/--grid/--tolerance before the long work (one-line errors, exit 2)."""
    _catalogue(args, spec)
    if args.tolerance is not None and not args.tolerance > 0:
        raise InputError(f"--tolerance: expected a positive error bound, got {args.tolerance:g}")
