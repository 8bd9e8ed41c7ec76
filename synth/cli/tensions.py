"""``synth tensions``: tendon tensions that produce a joint torque, after failures."""
from __future__ import annotations

import math
import re

from synth.analysis.tensions import distribute, tensions_text
from synth.cli.common import add_design_args, design_from_args, finite_float, print_json
from synth.errors import InputError
from synth.numfmt import fmt_down, fmt_up
from synth.problem.design import Limits

_NUM = r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NEGATIVE_LIST = re.compile(rf"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:\s*,\s*{_NUM})*$")


def parse_torque(text: str) -> list[float]:
    """``"0.1,-0.2"`` or ``"0.1 -0.2"`` → [0.1, -0.2]; non-numbers and NaN are input errors."""
    toks = text.replace(",", " ").split()
    if not toks:
        raise InputError("--torque: empty; give one number per joint, e.g. --torque=0.1,-0.2")
    out = []
    for t in toks:
        try:
            v = float(t)
        except ValueError:
            raise InputError(f"--torque: {t!r} is not a number; give one number per joint, e.g. --torque=0.1,-0.2") \
                from None
        if not math.isfinite(v):
            raise InputError(f"--torque: {t!r} is not finite; every component must be a finite number")
        out.append(v)
    return out


def parse_broken(text: str | None, m: int) -> list[int]:
    """``"3,5"`` (1-based, as printed) → [2, 4]; range and repeats are checked."""
    if text is None or not text.strip():
        return []
    out = []
    for t in text.replace(",", " ").split():
        try:
            v = int(t)
        except ValueError:
            raise InputError(f"--broken: {t!r} is not a tendon number; give 1-based numbers, e.g. --broken 3,5") \
                from None
        if not 1 <= v <= m:
            raise InputError(f"--broken: tendon {v} out of range; this design has tendons 1..{m}")
        if v - 1 in out:
            raise InputError(f"--broken: tendon {v} given twice")
        out.append(v - 1)
    return out


def register(sub) -> None:
    p = sub.add_parser(
        "tensions", help="tendon tensions within limits that produce a joint torque (after failures)",
        description="Minimum-norm (default) or minimum-peak tendon tensions within [tension-min, tension-max] "
                    "producing a joint torque, with some tendons broken; or 'impossible' with an exactly "
                    "checked witness direction.")
    add_design_args(p)
    p.add_argument("--torque", required=True, help="joint torques, one per joint, e.g. --torque=0.1,-0.2")
    p.add_argument("--broken", help="broken tendons, 1-based, e.g. --broken 3,5")
    p.add_argument("--peak", action="store_true", help="minimise the largest tension instead of the norm")
    p.add_argument("--each-break", action="store_true",
                   help="one line per single broken tendon (plus none broken): can the torque still be produced?")
    p.add_argument("--tension-min", type=finite_float("--tension-min"), default=None,
                   help="smallest tension of a working tendon (default: the file's, else 0)")
    p.add_argument("--tension-max", type=finite_float("--tension-max"), default=None,
                   help="largest tension (default: the file's, else 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    # let "--torque -0.1,0.2" through: argparse takes "-0.1,0.2" for an option unless it looks like a number
    p._negative_number_matcher = _NEGATIVE_LIST
    p.set_defaults(func=run)


def run(args) -> int:
    d = design_from_args(args)
    tau = parse_torque(args.torque)
    if len(tau) != d.dof:
        raise InputError(f"--torque: {len(tau)} value(s) given but the design has {d.dof} joints; "
                         f"give one torque per joint")
    broken = parse_broken(args.broken, d.tendons)
    L = d.limits
    limits = Limits(tension_min=L.tension_min if args.tension_min is None else args.tension_min,
                    tension_max=L.tension_max if args.tension_max is None else args.tension_max,
                    radius_min=L.radius_min, radius_max=L.radius_max).validate("--tension-min/--tension-max").scalar(
                     "synth tensions")
    mode = "peak" if args.peak else "norm"
    if args.each_break:
        if broken:
            raise InputError("--each-break tries every single broken tendon itself; drop --broken")
        results = [distribute(d, tau, broken=b, limits=limits, mode=mode) for b in [()] + [(j,) for j in range(d.tendons)]]
        if args.json:
            print_json({"torque": tau, "mode": mode, "results": [r.to_json() for r in results]})
        else:
            print(each_break_text(d, tau, results))
        return 0
    r = distribute(d, tau, broken=broken, limits=limits, mode=mode)
    if args.json:
        print_json(r.to_json())
    else:
        print(tensions_text(r, d))
    return 0


def each_break_text(d, tau, results) -> str:
    """A table: for no break and each single break, feasible or not, peak tension or witness gap."""
    L = []
    if d.name:
        L.append(d.name)
    lo, hi = results[0].tension_min, results[0].tension_max
    L.append(f"  torque ({', '.join(f'{x:g}' for x in tau)}), tensions in [{lo:g}, {hi:g}], "
             f"{'minimum-peak' if results[0].mode == 'peak' else 'minimum-norm'}")
    L.append(f"    {'broken':<8} {'status':<11} {'peak':>9} {'residual':>10}   witness (impossible)")
    for r in results:
        who = ",".join(str(j + 1) for j in r.broken) or "none"
        if r.feasible:
            L.append(f"    {who:<8} {'feasible':<11} {fmt_up(r.peak):>9} {fmt_up(r.residual, 3):>10}")
        else:
            w = "" if r.witness is None else (f"d = ({', '.join(f'{x:.3f}' for x in r.witness)}), "
                                              f"gap {fmt_down(r.witness_gap, 3)}, checked exactly")
            L.append(f"    {who:<8} {'IMPOSSIBLE':<11} {'':>9} {'':>10}   {w}")
    ok = sum(r.feasible for r in results[1:])
    L.append(f"  produced after {ok} of {len(results) - 1} single breaks")
    return "\n".join(L)
