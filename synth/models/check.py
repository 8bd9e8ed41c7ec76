"""``synth check MODEL.xml``: a MuJoCo model analysed at a posture or over its workspace.

The driver: read the model → choose rows (``--joints``) and the pulling
elements crossing them → B at the posture → exact hyperplane test or the LP
method (``--method exact|lp|auto``) → report with the model's names.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from math import comb
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.models.mujoco import TendonModel, parse_names, parse_posture, read_model
from synth.problem.design import Design, Limits, as_exact_matrix
from synth.signs.exact import fmt


@dataclass(frozen=True)
class ModelCheck:
    """The result of checking a model at one posture (and optionally over a workspace)."""

    model: TendonModel
    rows: tuple[int, ...]
    cols: tuple[int, ...]
    posture: dict[str, float]
    keyframe: str | None
    method: str                      # "exact" | "lp"
    analysis: Any                    # Analysis (exact) or LPAnalysis
    matrix: np.ndarray
    workspace: Any = None
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)
    units: tuple[tuple[int, ...], ...] = ()      # columns of B: pulling elements per failure unit
    failure_unit: str = "actuator"               # "tendon" | "actuator"
    precision: Any = None                        # Precision (exact method), None for the LP method

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.joints[i].name for i in self.rows)

    @property
    def tendon_names(self) -> tuple[str, ...]:
        """Names of B's columns: the failure units (a pulling element, or a tendon with several)."""
        return self.model.unit_names(self.units or tuple((j,) for j in self.cols))

    @property
    def status(self) -> str:
        """``exact``, ``short`` or ``undecided`` (:data:`synth.models.precision.STATUS_WORDS`);
        ``lp`` when the LP method decided MuJoCo's values read, without the precision assessment."""
        return "lp" if self.precision is None else self.precision.status

    @property
    def decided(self) -> bool:
        """False when the verdict is undecided at the model's precision (an inconclusive answer)."""
        return self.status != "undecided"

    @property
    def fault_tolerance(self) -> int:
        return self.analysis.fault_tolerance

    @property
    def controllable(self) -> bool:
        return self.analysis.controllable

    def fatal_named(self) -> list[list[str]]:
        a = self.analysis
        sets = a.fatal_failures if self.method == "exact" else ([a.smallest_fatal] if a.controllable else [])
        return [[self.tendon_names[j] for j in S] for S in sets]

    def witness_named(self) -> dict[str, str] | None:
        w = self.analysis.witness
        return None if w is None else {nm: fmt(q) for nm, q in zip(self.joint_names, w)}

    def to_json(self) -> dict[str, Any]:
        out = {"model": self.model.path, "method": self.method, "posture": self.posture,
               "keyframe": self.keyframe, "joint_names": list(self.joint_names),
               "tendon_names": list(self.tendon_names),
               "structure_matrix": [[float(x) for x in r] for r in self.matrix],
               "left_out": [{"kind": x.what, "name": x.name, "reason": x.reason} for x in self.model.left_out],
               "notes": list(self.notes), "failure_unit": self.failure_unit,
               "failure_units": [[self.model.elements[j].name for j in u] for u in self.units],
               "equality_constraints": self.extra.get("equality_constraints", [])}
        out.update(self.analysis.to_json())
        out["status"] = self.status
        out["precision"] = (self.precision.to_json(self.tendon_names) if self.precision is not None else
                            {"status": "lp", "words": "decided for MuJoCo's values as read by the LP method; "
                             "minor signs at the model's precision are assessed by the exact method only"})
        out["fatal_failures_named"] = self.fatal_named()
        out["witness_named"] = self.witness_named()
        if self.method == "lp":
            fw = self.analysis.fatal_witness
            out["fatal_witness_named"] = None if fw is None else {nm: fmt(q) for nm, q in zip(self.joint_names, fw)}
            out["joint_ranges_named"] = {nm: v for nm, v in zip(self.joint_names, out.pop("joint_ranges"))}
        if self.workspace is not None:
            out["workspace"] = self.workspace.to_json()
        return out


def choose_method(method: str, n: int, m: int) -> str:
    from synth.analysis.analyse import MAX_HYPERPLANE_ENTRIES
    if method not in ("exact", "lp", "auto"):
        raise InputError(f"method: expected exact, lp or auto, got {method!r}", params=("method",))
    big = comb(m, n - 1) * m > MAX_HYPERPLANE_ENTRIES
    if method == "exact" and big:
        raise InputError(f"method exact: {n} joints × {m} tendons has {comb(m, n - 1):,} hyperplanes, more than "
                         "the exact test handles; use method lp or auto", params=("method",))
    if method == "auto":
        return "lp" if big else "exact"
    return method


def select(tm: TendonModel, joints: list[str] | None, q: np.ndarray) -> tuple[list[int], list[int], list[str]]:
    """Rows (hinge/slide joints) and columns (pulling elements crossing them) at posture q."""
    notes = []
    if joints is None:
        rows = list(range(len(tm.joints)))
        bf = tm.ball_free_moments(q)
        acted = [k for k, v in bf.items() if v > 0]
        if acted:
            raise InputError(f"{tm.path}: pulling elements act on the ball/free joint(s) {', '.join(acted)}; synth's "
                             "rows are hinge and slide joints: pick a hinge/slide sub-chain with --joints")
        B = tm.structure_matrix(q, rows=rows)
        cols = list(range(len(tm.elements)))
        idle = [tm.elements[j].name for j in range(B.shape[1]) if not B[:, j].any()]
        if idle:
            notes.append(f"zero moment arm on every joint at this posture: {', '.join(idle)}")
    else:
        rows = [tm.joint_index(nm) for nm in joints]
        cols = tm.crossing(rows, q)
        if not cols:
            raise InputError(f"joints {','.join(joints)}: no pulling element has a moment arm on these joints at "
                             "this posture", params=("joints",))
    return rows, cols, notes


def check_model(path, posture: str | dict | None = None, keyframe: str | None = None,
                joints: str | list[str] | None = None, method: str = "auto", faults: int | None = None,
                limits: Limits | None = None, all_fatal: bool = False, fatal_limit: int = 1000,
                workspace: bool = False, samples: int | None = None, grid: int | None = None, seed: int = 0,
                time_limit: float | None = None, progress: bool = True,
                failure_unit: str = "tendon", precision: float | None = None) -> ModelCheck:
    """Check a MuJoCo model: B at a posture with the model's names, optionally over the workspace.

    ``failure_unit`` says what breaks: ``tendon`` (default; a broken tendon removes every actuator
    on it, and B has one column per tendon) or ``actuator`` (each actuator may be lost alone).
    With the exact method, ``precision`` of the result says whether the verdict holds at the
    model's precision (:mod:`synth.models.precision`); ``decided`` is False when it does not.
    ``precision`` (the parameter) is the relative precision of a moment arm (default
    :data:`synth.models.mujoco.MOMENT_PRECISION`; 0 trusts MuJoCo's float64 to the last bit).

    >>> r = check_model("problems/finger_3joint.xml")
    >>> r.method, r.joint_names
    ('exact', ('mcp', 'pip', 'dip'))
    """
    tm = path if isinstance(path, TendonModel) else read_model(path)
    vals = parse_posture(posture) if isinstance(posture, str) else (posture or {})
    q = tm.posture(vals, keyframe)
    jn = parse_names(joints, "--joints") if isinstance(joints, str) else joints
    rows, cols, notes = select(tm, jn, q)
    eq_notes, eq_json = tm.coupling_notes(rows)
    notes = notes + eq_notes
    units = tm.failure_units(cols, failure_unit)
    from synth.models.mujoco import MOMENT_PRECISION
    rm = tm.read_matrix(q, rows=rows, units=units, relative=MOMENT_PRECISION if precision is None else precision)
    B = rm.values
    n, m = B.shape
    what = "pulling elements" if all(len(u) == 1 for u in units) else "tendons (failure units)"
    if n > m:
        raise InputError(f"{tm.path}: {n} joints but only {m} {what} cross them; a controllable "
                         f"chain needs at least {n + 1} (pick fewer joints with --joints)")
    if isinstance(limits, str) and limits == "model":      # the model's strengths: capacities in N·m, N
        if any(len(u) > 1 for u in units):
            raise InputError("limits: the model's strengths are per actuator; a tendon pulled by several is one "
                             "failure unit here: give failure_unit actuator", params=("failure_unit",))
        from synth.models.limits import model_tension_limits
        lo_s, hi_s, srcs = model_tension_limits(tm, [u[0] for u in units])
        limits = Limits(tension_min=tuple(lo_s.tolist()), tension_max=tuple(hi_s.tolist()))
        notes = notes + [f"tension limits: the model's strengths ({'; '.join(f'{nm} {s}' for nm, s in zip(tm.unit_names(units), srcs))})"]
    lim = (limits or Limits()).validate("limits")
    if lim.per_tendon and (workspace or choose_method(method, n, m) == "lp"):
        raise InputError("limits: per-tendon tension limits (the model's strengths) are used at one posture by the "
                         "exact method; the workspace map and the LP method take one range for every tendon",
                         params=("tension_max",))
    if faults is not None and faults > m - n:
        raise InputError(f"faults: {faults} is impossible with {m} {what} on {n} joints (after more "
                         f"than {m - n} break fewer than {n + 1} remain); give at most {m - n}", params=("faults",))
    f = max(0, min(1 if faults is None else faults, m - n))
    d = Design(matrix=as_exact_matrix(rm.exact, where=f"{tm.path}: structure matrix"), faults=f, limits=lim,
               name=f"{tm.path}", joint_names=tuple(tm.joints[i].name for i in rows),
               tendon_names=tm.unit_names(units), source=tm.path)
    meth = choose_method(method, n, m)
    if all_fatal and meth == "lp":
        raise InputError(f"all_fatal: {n} joints × {m} tendons is past the exact test, and the LP method finds "
                         "one smallest fatal set; drop all_fatal, or pick a sub-chain (joints)",
                         params=("all_fatal", "joints"))
    prec = None
    if meth == "exact":
        from synth.analysis.analyse import analyse
        from synth.models.precision import assess
        a = analyse(d, faults=f, limits=lim, all_fatal=all_fatal, fatal_limit=fatal_limit)
        prec = assess(rm, a.minors.signs)
    else:
        from synth.analysis.lp import analyse_lp
        a = analyse_lp(d, limits=lim, time_limit=time_limit)
    ws = None
    if workspace:
        from synth.models.workspace import map_workspace
        ws = map_workspace(tm, rows, units, q, samples=samples, grid=grid, seed=seed, t_min=lim.tension_min,
                           t_max=lim.tension_max, faults=f, time_limit=time_limit, progress=progress,
                           precision=precision)
    return ModelCheck(tm, tuple(rows), tuple(cols), tm.posture_dict(q), keyframe, meth, a, B, ws, tuple(notes),
                      {"equality_constraints": eq_json}, units=units, failure_unit=failure_unit, precision=prec)
