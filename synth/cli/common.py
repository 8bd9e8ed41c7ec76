"""Helpers shared by the CLI commands."""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
from fractions import Fraction

from synth.errors import InputError
from synth.problem.design import Design, load_design, parse_matrix


def add_design_args(p, required: bool = True) -> None:
    p.add_argument("design", nargs="?", help="design file (TOML), e.g. problems/fig2.toml")
    p.add_argument("--matrix", help='structure matrix inline, rows separated by ";", e.g. "1 1 -2; -1 1 0"')


def design_from_args(args) -> Design:
    if args.design and args.matrix:
        raise InputError("give either a design file or --matrix, not both")
    if args.matrix is not None:
        return Design(matrix=parse_matrix(args.matrix), source="--matrix")
    if not args.design:
        raise InputError("no design given: name a design file (e.g. problems/fig2.toml) or use --matrix \"...\"")
    return load_design(args.design)


def _default(o):
    if isinstance(o, Fraction):
        return str(o)
    if hasattr(o, "tolist"):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def _clean(o):
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def _has_dict(o) -> bool:
    return isinstance(o, dict) or (isinstance(o, (list, tuple)) and any(_has_dict(v) for v in o))


def _dumps(o, indent: int) -> str:
    """Objects one key a line; lists without objects inside on one line (short, greppable)."""
    pad = " " * (indent + 2)
    if hasattr(o, "tolist") and not isinstance(o, (int, float)):
        o = o.tolist()
    if isinstance(o, dict):
        if not o:
            return "{}"
        if all(type(v) is int for v in o.values()):       # e.g. 125 970 minor signs: one pass
            items = [f"{json.dumps(str(k))}: {v}" for k, v in o.items()]
        else:
            items = [f"{json.dumps(str(k))}: {_dumps(v, indent + 2)}" for k, v in o.items()]
        return "{\n" + pad + (",\n" + pad).join(items) + "\n" + " " * indent + "}"
    if isinstance(o, (list, tuple)) and _has_dict(o):
        return "[\n" + pad + (",\n" + pad).join(_dumps(v, indent + 2) for v in o) + "\n" + " " * indent + "]"
    return json.dumps(_clean(o), default=_default, separators=(", ", ": "), allow_nan=False)


def json_text(obj) -> str:
    """The JSON every ``--json`` prints: valid JSON (non-finite floats become null).

    >>> print(json_text({"a": [1, 2], "b": {"12": 1}, "c": float("nan")}))
    {
      "a": [1, 2],
      "b": {
        "12": 1
      },
      "c": null
    }
    """
    return _dumps(obj, 0)


def print_json(obj) -> None:
    sys.stdout.write(json_text(obj) + "\n")


class ArgumentError(argparse.ArgumentTypeError, InputError):
    """A bad option value: argparse prints its message on one line (exit 2)."""


def nonneg_int(name: str):
    def conv(s: str) -> int:
        try:
            v = int(s)
        except ValueError:
            raise ArgumentError(f"expected a whole number, got {s!r}") from None
        if v < 0:
            raise ArgumentError(f"expected a whole number >= 0, got {v}")
        return v
    return conv


def finite_float(name: str):
    def conv(s: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise ArgumentError(f"expected a number, got {s!r}") from None
        if not math.isfinite(v):
            raise ArgumentError(f"expected a finite number, got {s!r}")
        return v
    return conv


#: Library parameter → CLI flag, for the messages of errors that name parameters (``InputError.params``).
FLAGS = {
    "n": "--dof", "m": "--tendons", "faults": "--faults", "margin": "--margin",
    "radius_min": "--radius-min", "radius_max": "--radius-max",
    "tension_min": "--tension-min", "tension_max": "--tension-max",
    "routing": "--routing", "seed": "--seed", "time_limit": "--time-limit", "max_tendons": "--max-tendons",
    "starts": "--starts", "pattern": "--pattern", "criterion": "--criterion", "backend": "--backend",
    "limit": "--limit", "drop": "--drop", "method": "--method",
}


def flag_message(err: Exception) -> str:
    """An error's message with the parameters it names (``err.params``) shown as CLI flags.

    The leading ``name:`` of each named parameter becomes its flag, and so does every other
    mention of a name longer than one letter (``n`` and ``m`` only as the leading name).

    >>> from synth.errors import InputError
    >>> flag_message(InputError("m: needs at least 3 tendons, got 2", params=("m",)))
    '--tendons: needs at least 3 tendons, got 2'
    >>> flag_message(InputError("tension_max (0.5) must exceed tension_min (1.0)", params=("tension_max", "tension_min")))
    '--tension-max (0.5) must exceed --tension-min (1.0)'
    """
    msg = str(err)
    for name in getattr(err, "params", ()):
        flag = FLAGS.get(name)
        if flag is None:
            continue
        if msg.startswith(name + ":"):
            msg = flag + msg[len(name):]
        if len(name) > 1:
            msg = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flag, msg)
    return msg
