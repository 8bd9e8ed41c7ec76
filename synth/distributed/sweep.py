"""Design sweeps: ``solve`` for every combination of sizes and limits, one task per case, resumable.

A sweep is the Cartesian product of its lists (``dof``, ``tendons``, ``faults``,
``radius_max``, ``criterion``) with the other solve options fixed. Each case is
one task (:func:`solve_case`, a pure function of the case) run in-process or on
Dask (:mod:`synth.distributed.engine`); each finished case is appended at once
to the CSV table (one line, ``os.write`` + ``fsync``: see
:mod:`synth.distributed.checkpoint`), so a rerun with the same table skips the
cases it already holds.

Every row is re-checked in the driver from the design's exact matrix, without
trusting the solver's report (:func:`recheck_row`): the fault tolerance
by :func:`synth.verify.checks.verify_fault_tolerance` (exact positive null
vectors for every failure set of the claimed size and an exact witness for a
fatal one larger), the pulley-radius limits in rational arithmetic, and the
capacities recomputed from the matrix by :func:`synth.analysis.analyse.analyse`
(relative tolerance :data:`CAPACITY_RTOL`). A case whose sizes are impossible
(too few tendons for the joints and faults) is a row with status
``impossible`` and the reason, not an error.
"""
from __future__ import annotations

import csv
import io
import itertools
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from synth.errors import InputError

#: Relative tolerance between the capacity solve reports and the one recomputed from the exact
#: matrix: both are float LP/facet values of the same matrix, equal up to rounding (about 1e-15);
#: 1e-9 leaves room for a different float summation order, nothing more.
CAPACITY_RTOL = 1e-9

#: Cases a sweep may have (each is a full solve run).
MAX_CASES = 10_000

#: How far solve may run past its time limit (docs/limits.md: within 1.1 × limit + 1 s): a case
#: started with R seconds of the sweep's budget left is given (R − 1) / 1.1 seconds.
SOLVE_OVERRUN = (1.1, 1.0)

#: A case is not started with less of the sweep's budget left than this (seconds of solve time).
MIN_CASE_SECONDS = 1.0

#: A case the sweep's budget shortened, ending before this fraction of the time it was given, was
#: not cut by it (:func:`kept_when_shortened`).
NOT_BINDING = 0.25

#: Table columns: the case's inputs first (they identify it), then the outcome.
INPUTS = ("dof", "tendons", "faults", "criterion", "radius_min", "radius_max", "tension_min", "tension_max",
          "margin", "seed", "starts", "time_limit")
OUTCOME = ("status", "verified", "rechecked", "fault_tolerance", "capacity_radius", "fault_tolerant_capacity",
           "minor_margin", "seconds", "design", "reason")
COLUMNS = INPUTS + OUTCOME


#: Values one range of a sweep flag may have (each is a case or a factor of the cases).
MAX_RANGE_VALUES = 10_000


def parse_values(text: str, flag: str, kind=int) -> list:
    """``"6:12"`` (inclusive), ``"6:12:2"``, ``"1,2"`` or ``"0.5,1"`` → a list of values (sorted, no repeats)."""
    text = str(text).strip()
    if not text:
        raise InputError(f"{flag}: empty; give a value, a list (1,2) or a range (6:12)")
    out = []
    for part in text.split(","):
        part = part.strip()
        try:
            if ":" in part:
                if kind is not int:
                    raise ValueError
                bits = [int(b) for b in part.split(":")]
                if len(bits) not in (2, 3) or (len(bits) == 3 and bits[2] < 1) or bits[1] < bits[0]:
                    raise ValueError
                r = range(bits[0], bits[1] + 1, bits[2] if len(bits) == 3 else 1)
                if len(r) > MAX_RANGE_VALUES:     # 2:99999999 built a 100-million-case list
                    raise InputError(f"{flag}: the range {part} has {len(r):,} values; at most "
                                     f"{MAX_RANGE_VALUES:,} per range")
                out.extend(r)
            else:
                v = kind(part)
                if kind is float and not math.isfinite(v):
                    raise ValueError
                out.append(v)
        except InputError:
            raise
        except ValueError:
            what = "whole numbers, lists (1,2) or ranges (6:12, 6:12:2)" if kind is int else "numbers or lists (0.5,1)"
            raise InputError(f"{flag}: expected {what}, got {part!r}") from None
    return sorted(set(out))


@dataclass(frozen=True)
class SweepSpec:
    """The lists a sweep runs over and the options every case shares."""

    dof: tuple
    tendons: tuple
    faults: tuple = (1,)
    radius_max: tuple = (1.0,)
    criterion: tuple = ("paper",)
    radius_min: float = 0.0
    tension_min: float = 0.0
    tension_max: float = 1.0
    margin: float | None = None
    seed: int = 0
    starts: int | None = None
    time_limit: float | None = 600.0

    def cases(self) -> list[dict]:
        for c in self.criterion:
            if c not in ("paper", "exact"):
                raise InputError(f"--criterion: expected paper and/or exact, got {c!r}")
        total = len(self.dof) * len(self.tendons) * len(self.faults) * len(self.radius_max) * len(self.criterion)
        if total > MAX_CASES:
            raise InputError(f"the sweep has {total:,} cases (at most {MAX_CASES:,}); use shorter lists")
        out = []
        for n, m, f, r, c in itertools.product(self.dof, self.tendons, self.faults, self.radius_max, self.criterion):
            out.append({"dof": n, "tendons": m, "faults": f, "criterion": c, "radius_min": self.radius_min,
                        "radius_max": r, "tension_min": self.tension_min, "tension_max": self.tension_max,
                        "margin": self.margin, "seed": self.seed, "starts": self.starts,
                        "time_limit": self.time_limit})
        return out


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return " ".join(str(v).split())      # one line per row: no newlines inside a cell


def case_key(case: dict) -> tuple:
    """What identifies a case in the table: its input cells as text."""
    return tuple(_cell(case[k]) for k in INPUTS)


def design_name(case: dict) -> str:
    return (f"d{case['dof']}_m{case['tendons']}_f{case['faults']}_r{_cell(case['radius_max'])}_"
            f"{case['criterion']}.toml")


def case_budget(case: dict, deadline_epoch: float | None) -> tuple[float | None, bool]:
    """(solve time limit, shortened): the case's own limit, cut to what the sweep's deadline leaves.

    With R seconds left, solve gets at most (R − 1) / 1.1 (:data:`SOLVE_OVERRUN`) so that it ends
    by the deadline; ``shortened`` says the sweep's budget, not the case's limit, set it.
    """
    own = case["time_limit"]
    if deadline_epoch is None:
        return own, False
    a, b = SOLVE_OVERRUN
    left = max(0.0, (deadline_epoch - time.time() - b) / a)
    if own is not None and own <= left:
        return own, False
    return left, True


def time_not_binding(res: dict) -> bool:
    """The case ended within :data:`NOT_BINDING` of the (shortened) limit it was given."""
    return res["row"]["seconds"] < NOT_BINDING * res["shortened"]


def reason_with_budget(case: dict, res: dict) -> str:
    """The row's ``reason``, with a note when the sweep's budget shortened a solved case's limit and it may have mattered."""
    reason = res["row"].get("reason") or ""
    if res.get("shortened") is None or res["row"]["status"] != "solved" or time_not_binding(res):
        return reason
    note = (f"ran with {res['shortened']:g} s of its {_cell(case['time_limit']) or 'unlimited'} s "
            f"case limit (the sweep's --time-limit)")
    return f"{reason}; {note}" if reason else note


def kept_when_shortened(res: dict) -> bool:
    """Whether a case's row goes into the table although the sweep's budget shortened its limit.

    Kept: cases not shortened; solved ones (a verified design, with a note when the time may have
    mattered); impossible ones (decided before any search); and any case that ended before
    :data:`NOT_BINDING` of the time it was given (solve sizes its stages from the limit, the
    first, the screening, stops at a quarter of it: a case ending before that was not cut).
    Dropped, to be rerun with its own limit: ``no_pattern``/``not_realised``/``error`` rows that
    may owe their outcome to the shortened limit.
    """
    if res.get("shortened") is None:
        return True
    return res["row"]["status"] in ("solved", "impossible") or time_not_binding(res)


def solve_case(case: dict, deadline_epoch: float | None = None, guard=None, describe=None) -> dict:
    """Run ``solve`` for one case (a pure task): the row's outcome cells and the design file text, if any.

    ``deadline_epoch`` (``time.time()`` seconds): the sweep's deadline; solve is given at most the
    time left (:func:`case_budget`); ``shortened`` in the result then holds the limit it ran with
    (None when the case's own limit applied), and with less than :data:`MIN_CASE_SECONDS` left the
    case is not run (``row`` None).

    ``guard(n, m, faults, criterion)``: raises :class:`synth.errors.InputError` for a size that
    must not be run (the row is then ``impossible`` with that reason), before any work;
    ``describe(error)``: the ``reason`` text of an error (default ``str``). The command line
    passes its size rules and its flag wording (:mod:`synth.cli.sweep`); both must be module-level
    functions, so that a task can be sent to a Dask worker.
    """
    from synth.errors import InputError as _InputError
    from synth.errors import SynthError
    from synth.pipeline.solve import solve
    from synth.problem.design import Limits, design_to_toml
    from synth.problem.spec import ProblemSpec
    t0 = time.monotonic()
    limit, shortened = case_budget(case, deadline_epoch)
    if shortened and limit < MIN_CASE_SECONDS:
        return {"row": None, "design": None, "matrix": None, "shortened": limit}
    short = round(limit, 3) if shortened else None
    row = {k: case[k] for k in INPUTS}
    try:
        spec = ProblemSpec(case["dof"], case["tendons"], faults=case["faults"],
                           limits=Limits(tension_min=case["tension_min"], tension_max=case["tension_max"],
                                         radius_min=case["radius_min"], radius_max=case["radius_max"]),
                           margin=case["margin"], seed=case["seed"], time_limit=limit)
        if guard is not None:
            guard(spec.n, spec.m, spec.faults, case["criterion"])
        r = solve(spec, criterion=case["criterion"], starts=case["starts"])
    except SynthError as e:       # impossible sizes are rows with their reason, not errors
        row.update(status="impossible" if isinstance(e, _InputError) else "error", verified=False,
                   reason=(describe or str)(e), seconds=round(time.monotonic() - t0, 3))
        return {"row": row, "design": None, "matrix": None, "shortened": short}
    row.update(status=str(r.status), verified=bool(r.verified), fault_tolerance=r.fault_tolerance,
               capacity_radius=r.capacity_radius, fault_tolerant_capacity=r.fault_tolerant_capacity,
               minor_margin=r.minor_margin, seconds=round(time.monotonic() - t0, 3),
               reason="" if r.ok else r.message)
    text = None
    matrix = None
    if r.ok:
        text = design_to_toml(r.design(), comment=f"written by synth sweep: {design_name(case)[:-5]}")
        from synth.signs import exact as X
        matrix = [[X.fmt(q) for q in row_] for row_ in r.matrix]
    return {"row": row, "design": text, "matrix": matrix, "shortened": short}


def recheck_row(case: dict, out: dict) -> bool:
    """Re-check a solved row from its exact matrix (see the module docstring); False on any mismatch."""
    row = out["row"]
    if row["status"] != "solved" or out.get("matrix") is None:
        return False
    from fractions import Fraction

    from synth.analysis.analyse import analyse
    from synth.problem.design import Design, Limits
    from synth.verify.checks import verify_fault_tolerance
    B = [[Fraction(q) for q in r] for r in out["matrix"]]
    if len(B) != case["dof"] or any(len(r) != case["tendons"] for r in B):
        return False
    ft = row["fault_tolerance"]
    if ft is None or ft < case["faults"] or not verify_fault_tolerance(B, ft).ok:
        return False
    lo, hi = Fraction(str(case["radius_min"])), Fraction(str(case["radius_max"]))
    if any(q != 0 and not (lo <= abs(q) <= hi) for r in B for q in r):
        return False
    lim = Limits(tension_min=case["tension_min"], tension_max=case["tension_max"],
                 radius_min=case["radius_min"], radius_max=case["radius_max"])
    a = analyse(Design(matrix=tuple(tuple(r) for r in B), faults=case["faults"], limits=lim), faults=case["faults"])
    if a.fault_tolerance != ft:
        return False
    for got, said in ((a.capacity.capacity_radius, row["capacity_radius"]),
                      (a.capacity.fault_tolerant_capacity, row["fault_tolerant_capacity"])):
        scale = float(hi) ** case["dof"] * case["tension_max"]     # torques are tension × moment arm
        if said is None or not math.isclose(got, said, rel_tol=CAPACITY_RTOL, abs_tol=CAPACITY_RTOL * scale):
            return False
    return True


# ---------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------

def row_line(row: dict) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow([_cell(row.get(k)) for k in COLUMNS])
    return buf.getvalue()


def _is_sweep_header(first: str) -> bool:
    """Whether a file's first line is a sweep table's header (the check of :func:`read_table`)."""
    row = next(csv.reader([first]), [])
    return tuple(row) == COLUMNS


def read_table(lines: list[str], path) -> list[dict]:
    """Rows (dicts of text cells) of a sweep table; its header must be :data:`COLUMNS`."""
    rows = list(csv.reader(lines))
    if not rows or tuple(rows[0]) != COLUMNS:
        raise InputError(f"--out {path}: not a synth sweep table (its header is not {','.join(COLUMNS[:4])},…); "
                         f"give a new file name")
    out = []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(COLUMNS):
            raise InputError(f"--out {path}: line {i} has {len(r)} cells, expected {len(COLUMNS)} (edited?)")
        out.append(dict(zip(COLUMNS, r)))
    return out


def _outcome_problem(row: dict) -> str | None:
    """Why a row read back from a table has an outcome cell of the wrong type (None: all well-formed)."""
    from synth.status import Status
    if row["status"] not in {str(v) for v in Status} | {"impossible", "error"}:
        return f"status {row['status'][:30]!r} is not one of synth's"
    for k, allowed in (("verified", ("true", "false")), ("rechecked", ("true", "false", ""))):
        if row[k] not in allowed:
            return f"{k} {row[k][:30]!r} is not {' or '.join(repr(a) for a in allowed)}"
    ft = row["fault_tolerance"]
    if ft and not (ft.isascii() and ft.isdigit() and len(ft) <= 6):
        return f"fault_tolerance {ft[:30]!r} is not a whole number"
    for k in ("capacity_radius", "fault_tolerant_capacity", "minor_margin", "seconds"):
        v = row[k]
        if not v:
            continue
        try:
            x = float(v) if len(v) <= 40 else math.nan
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or (k == "seconds" and x < 0):
            return f"{k} {v[:30]!r} is not a finite number"
    if row["status"] == "solved" and not ft:
        return "a solved row without fault_tolerance"
    return None


def recheck_read_row(case: dict, row: dict) -> str:
    """The ``rechecked`` cell of a solved row read back from an existing table, re-derived now:
    ``"true"`` when its design file re-verifies (:func:`recheck_row`: the fault tolerance exactly,
    the radius limits, the capacities it states), ``"false"`` when the design file is unreadable,
    another size or fails, ``"unchecked"`` when the row names no design file or it is gone (the table
    alone holds no matrix; the sweep also marks unchecked the rows its time limit left no time for)."""
    from synth.problem.design import load_design
    where = row["design"]
    if not where or not Path(where).exists():
        return "unchecked"
    try:
        d = load_design(where)
    except InputError:
        return "false"
    said = {"status": row["status"], "fault_tolerance": int(row["fault_tolerance"]),
            "capacity_radius": float(row["capacity_radius"]) if row["capacity_radius"] else None,
            "fault_tolerant_capacity": (float(row["fault_tolerant_capacity"]) if row["fault_tolerant_capacity"]
                                        else None)}
    return "true" if recheck_row(case, {"row": said, "matrix": d.matrix}) else "false"


@dataclass(frozen=True)
class SweepResult:
    """The table's rows (text cells, in case order), how many ran now, were skipped, and how the run ended."""

    rows: tuple
    ran: int
    skipped: int
    total: int
    run: object
    out: str
    designs: str | None = None
    notes: tuple = field(default_factory=tuple)
    cut: int = 0               # cases the time limit cut short, left for a rerun

    @property
    def complete(self) -> bool:
        return len(self.rows) == self.total


def run_sweep(spec: SweepSpec, out: str, *, designs: str | None = None, workers: int | None = None,
              scheduler: str | None = None, time_limit: float | None = None, progress: bool = False,
              guard=None, describe=None) -> SweepResult:
    """Run (or resume) a sweep into the CSV table ``out``; returns its rows in case order.

    ``guard``, ``describe``: the size rules and the wording of a case's error (see :func:`solve_case`;
    ``synth sweep`` passes the command line's).

    ``time_limit``: seconds for the whole sweep, counted from this call (cluster start included).
    No case starts after it; a case running then was given only the time left
    (:func:`case_budget`), so the sweep ends within the limit plus the re-checks of the last rows.
    A case whose own limit (``spec.time_limit``) the budget shortened is written to the table only
    if it was solved (with a note in ``reason``) or is impossible; otherwise it is left for a rerun
    (``cut`` counts them), like the cases not started.
    """
    t_start = time.time()
    from synth.distributed.checkpoint import AppendFile
    from synth.distributed.engine import Progress, check_where, run_tasks
    check_where(workers, scheduler)
    if time_limit is not None and not time_limit > 0:
        raise InputError(f"--time-limit: expected a positive number of seconds, got {time_limit!r}")
    cases = spec.cases()
    ddir = None
    if designs is not None and not designs.strip():
        raise InputError("--designs: empty folder name; give the folder for the design files, e.g. --designs designs")
    if designs:
        ddir = Path(designs)
        if ddir.exists() and not ddir.is_dir():
            raise InputError(f"--designs {designs}: exists and is not a folder")
        if not ddir.parent.exists():
            raise InputError(f"--designs {designs}: the folder {ddir.parent} does not exist")
        if ddir.absolute() == Path(out).absolute():
            raise InputError(f"--designs {designs}: the same path as --out; give the designs their own folder")
        where = ddir if ddir.is_dir() else (ddir.parent if str(ddir.parent) else Path("."))
        if not os.access(where, os.W_OK | os.X_OK):     # else found at the first solved case
            raise InputError(f"--designs {designs}: the folder {'is' if where == ddir else f'{where} is'} not "
                             "writable; name one you can write to")
    created = not Path(out).exists()
    table = AppendFile(out, ",".join(COLUMNS), "--out", recognise=_is_sweep_header, what="a sweep table")
    made_dir = ddir is not None and not ddir.exists()
    if ddir is not None:
        ddir.mkdir(exist_ok=True)        # after the table is accepted: a refused --out leaves no folder behind
    try:
        have = {}
        by_key = {case_key(c): c for c in cases}
        for i, r in enumerate(read_table(table.lines, out), start=2):
            # a row read back is not trusted: its cells are parsed strictly and a solved row's design
            # re-verified from its design file now (or marked unchecked), whatever its rechecked cell says
            why = _outcome_problem(r)
            if why:
                raise InputError(f"--out {out}: line {i}: {why} (the table was edited); give a new file name "
                                 f"or remove the line")
            k = case_key(r)
            if k in by_key and r["status"] == "solved":
                # within the sweep's time limit; rows not reached are marked unchecked, not trusted
                late = time_limit is not None and time.time() > t_start + time_limit
                r = dict(r, rechecked="unchecked" if late else recheck_read_row(by_key[k], r))
            have[k] = r
        todo = [c for c in cases if case_key(c) not in have]
        skipped = len(cases) - len(todo)
        prog = Progress(progress, "sweep")

        cut = [0]
        ran = [0]

        def on_result(name, res):
            case = by_key[name]
            if res["row"] is None or not kept_when_shortened(res):
                cut[0] += 1               # cut short by the sweep's budget: left for a rerun
                return
            row = dict(res["row"])
            row["reason"] = reason_with_budget(case, res)
            path = ""
            if res.get("design") and ddir is not None:
                from synth.problem.design import atomic_write_text
                p = ddir / design_name(case)
                atomic_write_text(p, res["design"])
                path = str(p)
            row["design"] = path
            row["rechecked"] = recheck_row(case, res) if row["status"] == "solved" else ""
            line = row_line(row)
            table.append(line)
            have[name] = dict(zip(COLUMNS, next(csv.reader([line]))))
            ran[0] += 1

        deadline = None if time_limit is None else t_start + time_limit
        tasks = [(case_key(c), solve_case, (c, deadline, guard, describe)) for c in todo]
        prog(0, len(todo), f"{skipped} done before", force=True)
        try:
            run = run_tasks(tasks, on_result, workers=workers, scheduler=scheduler, deadline_epoch=deadline,
                            progress=(lambda d, t: prog(d, t, f"{skipped} done before")) if progress else None)
        finally:
            prog.done()
    except BaseException:
        # a run that fails before its first row (a --scheduler that does not answer) leaves no
        # header-only table or empty designs folder of its own making behind
        table.close()
        if created and len(table.lines) <= 1:
            Path(out).unlink(missing_ok=True)
            if made_dir:
                try:
                    ddir.rmdir()
                except OSError:
                    pass
        raise
    finally:
        table.close()
    rows = tuple(have[case_key(c)] for c in cases if case_key(c) in have)
    return SweepResult(rows, ran[0], skipped, len(cases), run, str(out), designs, cut=cut[0])
