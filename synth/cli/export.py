"""``synth export``: write a design as a MuJoCo model (MJCF)."""
from __future__ import annotations

from synth.cli.common import add_design_args, design_from_args, finite_float, print_json
from synth.errors import InputError
from synth.problem.design import Limits
from synth.report.mjcf import TENDON_MODELS, ChainGeometry, default_scale, write_mjcf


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
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    d = design_from_args(args)
    if not args.mjcf.strip():
        raise InputError("--mjcf: empty file name; give the output path, e.g. --mjcf chain.xml")
    L = d.limits
    lim = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                 tension_max=L.tension_max if args.tension_max is None else args.tension_max,
                 radius_min=L.radius_min, radius_max=L.radius_max).validate("--tension-min/--tension-max")
    geo = ChainGeometry(link_length=args.link_length, link_mass=args.link_mass, damping=args.damping,
                        joint_range=args.joint_range).validate()
    pulley = args.tendon_model == "pulley"
    if args.scale is not None and not pulley:
        raise InputError("--scale: only the pulley model has pulleys; drop --scale or use --tendon-model pulley")
    scale = (default_scale(d, geo) if args.scale is None else args.scale) if pulley else None
    path = write_mjcf(d, args.mjcf, limits=lim, geometry=geo, tendon_model=args.tendon_model, scale=scale)
    loaded = None
    try:  # mujoco is optional (a test extra): check the file loads when it is there
        import mujoco
    except ImportError:
        mujoco = None
    if mujoco is not None:
        try:
            model = mujoco.MjModel.from_xml_path(str(path))
        except ValueError as e:  # pragma: no cover - would be a bug in to_mjcf
            raise InputError(f"{path}: MuJoCo rejects the exported model ({e})") from None
        loaded = f"MuJoCo {mujoco.__version__} loads it: nq={model.nq}, ntendon={model.ntendon}, nu={model.nu}"
    info = {"mjcf": str(path), "joints": d.dof, "tendons": d.tendons, "tension_min": lim.tension_min,
            "tension_max": lim.tension_max, "link_length": geo.link_length, "link_mass": geo.link_mass,
            "tendon_model": args.tendon_model, "scale": scale,
            "joint_range_deg": geo.joint_range if pulley else None, "mujoco_check": loaded}
    if args.json:
        print_json(info)
    else:
        if pulley:
            print(f"wrote {path}: {d.dof} hinge joints (range ±{geo.joint_range:g}°), {d.tendons} spatial tendons "
                  f"on pulleys of radius {scale:.6g}·|b_ij| m, {d.tendons} tendon motors (gear -1/{scale:.6g}, "
                  f"tension in [{lim.tension_min:g}, {lim.tension_max:g}] in B's units)")
        else:
            print(f"wrote {path}: {d.dof} hinge joints, {d.tendons} fixed tendons (coef = -b_ij), "
                  f"{d.tendons} tendon motors (gear -1, tension in [{lim.tension_min:g}, {lim.tension_max:g}])")
        if loaded:
            print(f"  {loaded}")
    return 0
