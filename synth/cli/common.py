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

#: What argparse may take for a value although it starts with "-": a negative number, or an
#: inline matrix / number list ("-1 1; 1 -1", "-0.1,0.2"): only digits, signs, '.', 'e', '/',
#: separators and spaces. Flags never look like that.
NEGATIVE_VALUE = re.compile(r"^-[\d.]([\d.eE+\-/\s;,]*)$")


def add_design_args(p, required: bool = True) -> None:
    p.add_argument("design", nargs="?", help="design file (TOML), e.g. problems/fig2.toml")
    p.add_argument("--matrix", help='structure matrix inline, rows separated by ";", e.g. "1 1 -2; -1 1 0"')
    p._negative_number_matcher = NEGATIVE_VALUE      # --matrix "-1 1; 1 -1" is a value, not an option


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
            if all(type(k) is str for k in o):             # the C encoder, same text (10 000 patterns: 0.3 s)
                body = json.dumps(o, separators=(",\n" + pad, ": "))
                return "{\n" + pad + body[1:-1] + "\n" + " " * indent + "}"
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
    "text": "--matrix",          # synth.parse_matrix(text): the --matrix string
    "kind": "--kind", "scale": "--scale", "tendon_model": "--tendon-model", "damping": "--damping",
    "joint_range": "--joint-range", "link_length": "--link-length", "link_mass": "--link-mass",
    "joints": "--joints", "all_fatal": "--all-fatal", "failure_unit": "--fail-unit", "precision": "--precision",
    "topology": "--topology", "direction": "--direction", "site": "--site",
    "link_lengths": "--link-lengths", "postures": "--postures",
}

#: Parameters whose names are also plain words of the messages: only the leading ``name`` is
#: shown as the flag (``joints a,b: … on these joints`` keeps its second "joints").
LEADING_ONLY = {"text", "joints", "topology", "precision", "site", "direction"}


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
        if msg.startswith((name + ":", name + " ")):
            msg = flag + msg[len(name):]
        if len(name) > 1 and name not in LEADING_ONLY:
            msg = re.sub(rf"(?<![\w-]){re.escape(name)}(?![\w-])", flag, msg)
    return msg


# ---------------------------------------------------------------- hardening: one set of flag rules

def whole_number(name: str):
    """Any whole number (the range is the problem's rule, checked once by :class:`synth.ProblemSpec`).

    ``--dof 0`` and ``--dof -1`` therefore get the same message. Numbers of more than 18
    digits are refused here (no size synth can handle needs them).
    """
    def conv(s: str) -> int:
        t = s.strip()
        if not re.fullmatch(r"[-+]?\d{1,18}", t):
            if re.fullmatch(r"[-+]?\d+", t):
                raise ArgumentError(f"{t} is far too large")
            raise ArgumentError(f"expected a whole number, got {s!r}")
        return int(t)
    return conv


#: The longest time budget a flag accepts (about 116 days): beyond it timers overflow
#: (``--time-limit 1e308`` would crash a solver thread's timer) and no run needs more.
MAX_TIME_LIMIT = 1e7
#: Default time budget of the commands whose work can explode (patterns, bound, solve), in
#: seconds; ``--time-limit 0`` removes it.
DEFAULT_TIME_LIMIT = 600.0


def time_limit_arg(name: str = "--time-limit"):
    """Seconds: a positive finite number up to :data:`MAX_TIME_LIMIT`; 0 means no limit."""
    def conv(s: str) -> float:
        try:
            v = float(s)
        except ValueError:
            raise ArgumentError(f"expected a number of seconds, got {s!r}") from None
        if not math.isfinite(v) or v < 0:
            raise ArgumentError(f"expected a positive number of seconds (0: no limit), got {s!r}")
        if v > MAX_TIME_LIMIT:
            raise ArgumentError(f"at most {MAX_TIME_LIMIT:g} seconds (about 116 days), got {s!r}; "
                                "use 0 for no limit")
        return v
    return conv


def time_limit_of(value: float | None) -> float | None:
    """The budget a command runs with: the flag's value, 0 → none, absent → :data:`DEFAULT_TIME_LIMIT`."""
    if value is None:
        return DEFAULT_TIME_LIMIT
    return None if value == 0 else value


def command_time_limit(value: float | None) -> float | None:
    """:func:`time_limit_of` counted from the start of the process: the start-up (imports,
    argument checks; 1–2 s on a loaded machine) is part of ``--time-limit``, so the whole
    command ends within it. At least 5 % of the limit is left for the work itself."""
    import time

    from synth.cli import STARTED

    limit = time_limit_of(value)
    if limit is None:
        return None
    return max(limit - (time.monotonic() - STARTED), 0.05 * limit)


# ---------------------------------------------------------------- size guards (before any work)

#: The exact criterion's SAT encoding has about 14 clauses per three-term Grassmann–Plücker
#: relation (C(m, n−2)·C(m−n+2, 4) of them) and takes about 250 bytes and 30 µs a clause to
#: build: 125 000 relations are 1.7 M clauses, ~450 MB and ~1 min before the solver starts
#: ((5, 14) and (4, 16) fit; (6, 14), (4, 17) do not).
MAX_GP_RELATIONS = 125_000
#: The paper criterion is generated per failure set: C(m, f)·C(m−f, n) is its work (about
#: 0.3 ms a unit; (6, 14, 1) is 24 024 units, 6.5 s).
MAX_PAPER_WORK = 100_000
#: Minors the solver's variables stand for (one Boolean each).
MAX_MINORS = 20_000


def _c(a: int, b: int) -> int:
    """C(a, b), or 10**30 (above every limit) when it is astronomically large: math.comb of
    C(10**13, 10**12) would run for hours before the guard could refuse it."""
    if not 0 <= b <= a:
        return 0
    k = min(b, a - b)
    if k > 64 and a > 200:
        return 10 ** 30
    return math.comb(a, b)


def search_size_problem(n: int, m: int, f: int, criterion: str) -> str | None:
    """Why (n, m, f) is too big for the sign search (exact or paper criterion), or None."""
    minors = _c(m, n)
    if minors > MAX_MINORS:
        return (f"{'more than 1e30' if minors >= 10 ** 30 else f'{minors:,}'} minors (the search handles up to "
                f"{MAX_MINORS:,})")
    if criterion == "exact":
        gp = _c(m, n - 2) * _c(m - n + 2, 4)
        if gp > MAX_GP_RELATIONS:
            return (f"{gp:,} Grassmann–Plücker relations to encode (the exact search handles up to "
                    f"{MAX_GP_RELATIONS:,}, e.g. 5 × 14 or 4 × 16)")
    else:
        work = _c(m, f) * _c(m - f, n)
        if work > MAX_PAPER_WORK:
            return (f"{work:,} failure-set × minor terms in the paper criterion (it handles up to "
                    f"{MAX_PAPER_WORK:,}, e.g. 6 × 14 with 1 fault)")
    return None


def guard_patterns(n: int, m: int, f: int, criterion: str) -> None:
    """Refuse, before any work, a classification that cannot finish in memory."""
    why = search_size_problem(n, m, f, criterion)
    if why:
        raise InputError(f"--dof {n} --tendons {m}: too large to enumerate: {why}; use fewer tendons or joints")


#: Seconds per hyperplane-tendon pair of the exact analysis after a solve, and per failure set
#: of the independent verifier (one LP and an exact certificate each); measured on the shared
#: machine: 8 × 20 (77,520 hyperplanes × 20) analysed in 1.5 s and 8 × 24 in 10.7 s, 2,048
#: failure sets of 8 × 24 verified in 48 s. See benchmarks/bench_limits.py.
ANALYSIS_S_PER_PAIR = 1.4e-6
VERIFY_S_PER_SET = 0.025

#: At most this share of ``--time-limit`` is held back from the search for the verification.
MAX_RESERVE_SHARE = 0.5


def verification_reserve(n: int, m: int, f: int, time_limit: float | None) -> float:
    """Seconds of ``time_limit`` kept for the exact analysis and verification after a solve's search.

    The search gets ``time_limit`` minus this, so that the whole command ends within its
    limit: ``C(m, n−1)·m`` hyperplane-tendon pairs to analyse and ``C(m, f) + C(m, f + 1)``
    failure sets (at most) to verify, at the measured rates, capped at
    :data:`MAX_RESERVE_SHARE` of the limit. A design more tolerant than asked has more sets
    to verify, so the command may then run over by that part (docs/limits.md).
    """
    if time_limit is None:
        return 0.0
    pairs = math.comb(m, n - 1) * m
    sets = min(math.comb(m, f) + math.comb(m, min(f + 1, m)), 10 ** 9)
    need = ANALYSIS_S_PER_PAIR * pairs + VERIFY_S_PER_SET * sets
    return min(need, MAX_RESERVE_SHARE * time_limit)


def guard_solve(n: int, m: int, f: int) -> None:
    """Refuse, before any work, a design whose exact verification cannot run.

    Every design is verified by the exact analysis (C(m, n−1) hyperplanes × m tendons,
    :data:`synth.analysis.analyse.MAX_HYPERPLANE_ENTRIES`), so that is the largest size.
    """
    from synth.analysis.analyse import MAX_HYPERPLANE_ENTRIES
    from synth.analysis.capacity import failure_sets_problem

    why = failure_sets_problem(m, min(f, m - n)) if 0 < n <= m else None   # the capacity visits every set
    if why:
        raise InputError(why, params=("faults",))
    work = _c(m, n - 1) * m
    if work > MAX_HYPERPLANE_ENTRIES:
        hyp = _c(m, n - 1)
        raise InputError(f"--dof {n} --tendons {m}: too large: the exact verification of a design would check "
                         f"{'more than 1e30' if hyp >= 10 ** 30 else f'{hyp:,}'} hyperplanes × {m} tendons (up to {MAX_HYPERPLANE_ENTRIES:,} pairs, "
                         f"e.g. 8 × 24 or 10 × 22); use fewer tendons or joints")


def guard_bound(n: int, f: int, max_tendons: int | None) -> int:
    """The largest number of tendons ``bound`` may try (the search grows with m); refuse if none.

    At least n + f + 1 tendons are needed (after f breaks, n + 1 must remain), so that size
    must be searchable. Returns ``max_tendons`` (given or default n + 2f + 6) lowered to the
    largest searchable m when it was not given; a given one above it is refused.
    """
    if n < 1 or f < 0:
        return max_tendons if max_tendons is not None else n + 2 * max(f, 0) + 6   # the spec says why
    from synth.analysis.capacity import MAX_FAILURE_SETS, failure_sets_problem

    def problem(m: int) -> str | None:     # the search, then the capacity of a design at m tendons
        why = search_size_problem(n, m, f, "exact")
        if why is None and failure_sets_problem(m, f):
            why = (f"more than {MAX_FAILURE_SETS:,} sets of at most {f} broken tendons to evaluate (the capacity "
                   "of a design)")
        return why

    low = n + f + 1
    why = problem(low)
    if why:
        raise InputError(f"--dof {n} --faults {f}: too large: the smallest candidate, {low} tendons, has {why}")
    top = low
    while top < low + 200 and problem(top + 1) is None:
        top += 1
    if max_tendons is None:
        return min(n + 2 * f + 6, top)
    if max_tendons > top:
        raise InputError(f"--max-tendons {max_tendons}: the search handles up to {top} tendons for {n} joints "
                         f"and {f} fault(s) ({problem(top + 1)} at {top + 1})")
    return max_tendons


def refuse_input_as_output(out: str | None, source: str | None, flag: str) -> None:
    """Refuse an output path that is the input file itself (``check model.xml --out model.xml``
    replaced the model with the workspace table)."""
    if not out or not source:
        return
    import os
    try:
        same = os.path.exists(out) and os.path.exists(source) and os.path.samefile(out, source)
    except OSError:
        return              # the output check says what is wrong with the path
    if same:
        raise InputError(f"{flag} {out}: this is the input file {source}; writing there would replace it; "
                         "give another file name")


def check_output_arg(path: str | None, flag: str, what: str):
    """The output path checked before the work starts (see :func:`synth.problem.design.check_output_path`)."""
    if path is None:
        return None
    from synth.problem.design import check_output_path

    return check_output_path(path, what, flag)


def check_pattern_arg(pattern: str, n: int, m: int, faults: int) -> None:
    """Refuse, before any work, a ``--pattern`` that cannot be a design for ``faults``.

    A complete pattern (every n×n minor signed) is a candidate only if it is a chirotope
    (no three-term Grassmann–Plücker relation has three terms of one sign) and its
    exact hyperplane counts give at least ``faults``; otherwise solve would only find that
    no matrix has the level asked for. A partial pattern is checked for the relations
    whose six minors it gives.
    """
    from synth.problem.patterns import pattern_arg
    from synth.signs.chirotope import (
        fault_tolerance_from_signs,
        grassmann_plucker_violation,
    )
    from synth.signs.combinatorics import label, minor_index

    pat = pattern_arg(pattern, n, m)
    bad = grassmann_plucker_violation(pat, n, m)
    if bad is not None:
        A, a, b, c, d = bad
        sets = [tuple(sorted(A + (x, y))) for x, y in ((a, b), (c, d), (a, c), (b, d), (a, d), (b, c))]
        raise InputError("--pattern: not a chirotope, so no matrix has these signs: the Grassmann–Plücker "
                         "relation of " + ", ".join("D" + label(S, m) for S in sets) + " has three terms of one sign")
    mi = minor_index(n, m)
    if len(pat) == mi.size:
        import numpy as np

        x = np.array([pat[tuple(S)] for S in mi.sets.tolist()], dtype=np.int8)
        level = fault_tolerance_from_signs(x, n, m)
        if level < faults:
            what = ("not controllable (the columns would not positively span the joint torques)" if level < 0
                    else f"only {level}-fault tolerant")
            raise InputError(f"--pattern: a matrix with these signs is {what}; --faults {faults} asks for "
                             f"{faults} (exact hyperplane counts of the pattern)")


#: Random starts per pattern class a solve may be asked for (each is an LP sequence).
MAX_STARTS = 10_000


def guard_solve_values(spec, starts: int | None) -> None:
    """Refuse, before any work, radii and margins no design can meet, and absurd start counts.

    Moment arms are limited to 1e-15 … 1e15 (:data:`synth.problem.design.MAX_ENTRY`), so is
    ``--radius-max``; no n×n minor of entries |b_ij| ≤ r exceeds (√n·r)ⁿ (Hadamard), so a
    larger ``--margin`` is impossible.
    """
    from synth.problem.design import MAX_ENTRY, MIN_ENTRY

    lim, n = spec.limits, spec.n
    if not MIN_ENTRY <= lim.radius_max <= MAX_ENTRY:
        raise InputError(f"--radius-max {lim.radius_max:g}: moment arms must lie between {MIN_ENTRY:g} and "
                         f"{MAX_ENTRY:g} (change the length unit)")
    if lim.radius_min and lim.radius_min < MIN_ENTRY:
        raise InputError(f"--radius-min {lim.radius_min:g}: a nonzero moment arm is at least {MIN_ENTRY:g} "
                         "(use 0 for no lower limit)")
    if spec.margin is not None:
        top = math.exp(n * (0.5 * math.log(n) + math.log(lim.radius_max)))
        if spec.margin > top:
            raise InputError(f"--margin {spec.margin:g}: no {n}×{n} minor of entries |b_ij| <= {lim.radius_max:g} "
                             f"exceeds (√n·radius-max)^n = {top:.4g} (Hadamard's bound)")
    if starts is not None and starts > MAX_STARTS:
        raise InputError(f"--starts {starts}: at most {MAX_STARTS:,} random starts per pattern class")


#: "--routing -+0;..." is a value, not an option: argparse takes any "-..." for an option unless it
#: looks like a negative number, so masks (only + - 0 * ; , and spaces) are treated like one.
NEGATIVE_OR_MASK = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-[-+0*;,\s]+$")


def add_topology_args(p, routing: bool = True) -> None:
    """``--topology TEXT|MODEL.xml`` (and ``--routing MASK``) of a command."""
    p.add_argument("--topology", default=None, metavar="TEXT|MODEL.xml",
                   help='routing topology: chains joined by ">" and grouped by "(...)", tendons per chain in '
                        '[...], e.g. "wrist:2 > (index:4[7], thumb:5[8])"; or a MuJoCo model whose body tree is the '
                        "skeleton (docs/topologies.md)")
    if routing:
        p.add_argument("--routing", default=None,
                       help='routing mask, rows (joints) by ";", one of + - 0 * per tendon, e.g. "+++*;0+-*;00+-"')
        p._negative_number_matcher = NEGATIVE_OR_MASK


def topology_of(text: str | None):
    """The ``--topology`` value: a text form, or a MuJoCo model's skeleton (None: not given)."""
    if text is None:
        return None
    from synth.models.mujoco import is_model_path
    if is_model_path(text):
        from synth.models.skeleton import topology_from_mujoco
        return topology_from_mujoco(text)
    from synth.problem.topology import parse_topology
    return parse_topology(text)


def sizes_from_topology(args, topology, need_tendons: bool = True) -> tuple[int, int | None]:
    """(--dof, --tendons) given or taken from ``--topology`` / ``--routing``; one-line errors when they disagree."""
    n, m = getattr(args, "dof", None), getattr(args, "tendons", None)
    routing = getattr(args, "routing", None)
    if topology is not None and routing is not None:
        raise InputError("--topology and --routing: give one of them (the topology sets the mask)")
    if topology is not None:
        if n is not None and n != topology.n:
            raise InputError(f"--dof {n}: the topology has {topology.n} joints; drop --dof or make them agree")
        if need_tendons and not topology.m:
            raise InputError("--topology: the topology has no tendons; give tendon counts per chain, e.g. "
                             "\"finger:3[7]\" (docs/topologies.md)")
        if m is not None and topology.m and m != topology.m:
            raise InputError(f"--tendons {m}: the topology has {topology.m} tendons; drop --tendons or make them agree")
        return topology.n, (topology.m or None)
    if routing is not None and (n is None or m is None):
        rows = [r for r in routing.replace("\n", ";").split(";") if r.strip()]
        n = len(rows) if n is None else n
        m = len(rows[0].replace(" ", "").replace(",", "")) if m is None and rows else m
    if n is None:
        raise InputError("--dof: required (or give --topology or --routing)")
    if need_tendons and m is None:
        raise InputError("--tendons: required (or give --topology or --routing)")
    return n, m
