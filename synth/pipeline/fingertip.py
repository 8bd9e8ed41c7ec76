"""Design for the fingertip: the worst-case force a planar chain's tip is sure to exert after f failures.

The driver: :func:`synth.pipeline.solve.solve` finds a verified f-fault-tolerant structure matrix
(best torque capacity) → a local search (Nelder–Mead on the nonzero entries, within the pulley
radius limits) raises the objective while every n × n minor keeps its sign, so the fault
tolerance, a property of the signs, is kept → the result is rounded to 6 significant digits,
re-verified exactly (:func:`synth.analysis.analyse.analyse`) and its force sets verified at every
posture (:func:`synth.forces.analyse.analyse_forces`).

The objective is min over the postures of the radius of the ball inside the force set robust to
any f losses: the force the fingertip is sure to exert in every direction, whichever f tendons
break, at every posture of the set.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from synth.errors import InputError
from synth.forces.analyse import ForceAnalysis, analyse_forces
from synth.forces.analyse import robust_halfspace_set
from synth.forces.planar import check_links, planar_jacobians
from synth.problem.design import Design, as_exact_matrix, design_to_toml

#: A minor keeps its sign during the local search only with |D_S| ≥ MINOR_KEEP × its starting size:
#: well away from 0, so that the rounding to 6 digits cannot flip it (the exact re-check decides).
MINOR_KEEP = 0.05

#: Default seconds for the local search (the fault-tolerant start comes first).
POLISH_TIME = 20.0


@dataclass(frozen=True)
class FingertipResult:
    """A design for the fingertip, verified: its matrix, the objective, the force analysis per posture."""

    design: Design | None
    objective: float                  # verified: min over postures of the robust ball's radius (lower bound)
    start_objective: float            # the same for solve's design, before the local search
    postures: tuple[tuple[float, ...], ...]
    link_lengths: tuple[float, ...]
    analyses: tuple[ForceAnalysis, ...] = ()
    fault_tolerance: int = -1
    evaluations: int = 0
    seconds: float = 0.0
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.design is not None and self.fault_tolerance >= self.design.faults and \
            all(a.verified for a in self.analyses)

    @property
    def worst_posture(self) -> int:
        r = [min(a.robust.radius, a.checks["robust"].radius_lower) for a in self.analyses]
        return int(np.argmin(r)) if r else 0

    def to_json(self) -> dict:
        return {"ok": self.ok, "objective": self.objective, "start_objective": self.start_objective,
                "structure_matrix": None if self.design is None else [[float(x) for x in r] for r in self.design.matrix],
                "fault_tolerance": self.fault_tolerance, "link_lengths": list(self.link_lengths),
                "postures": [list(q) for q in self.postures], "worst_posture": self.worst_posture,
                "robust_radius_per_posture": [a.checks["robust"].radius_lower for a in self.analyses],
                "robust_fraction_per_posture": [a.robust_fraction for a in self.analyses],
                "evaluations": self.evaluations, "seconds": round(self.seconds, 3), "notes": list(self.notes)}

    def forces_toml(self) -> str:
        """A [forces] table for the design file (the worst posture; every posture in a comment)."""
        q = self.postures[self.worst_posture]
        lines = ["", "[forces]", "# designed for the postures " + "; ".join(", ".join(f"{x:g}" for x in p)
                                                                          for p in self.postures),
                 "link_lengths = [" + ", ".join(repr(float(x)) for x in self.link_lengths) + "]",
                 "posture = [" + ", ".join(repr(float(x)) for x in q) + "]"]
        return "\n".join(lines) + "\n"


def fingertip_objective(B, Js, lo, hi, faults: int) -> float:
    """min over the Jacobians of the radius of the ball inside the set robust to ``faults`` losses."""
    r = math.inf
    for J in Js:
        s = robust_halfspace_set(J, B, lo, hi, faults)
        r = min(r, s.radius if not s.empty else -math.inf)
    return r


def _minors(B: np.ndarray, sets) -> np.ndarray:
    return np.linalg.det(B.T[np.array(sets)])


def parse_postures(text: str, n: int) -> list[list[float]]:
    """``"0.4,0.7,0.5; 0.2,0.3,0.1"`` → postures (radians), each with n angles."""
    out = []
    for part in [p for p in text.split(";") if p.strip()]:
        try:
            q = [float(x) for x in part.split(",") if x.strip()]
        except ValueError:
            raise InputError(f"postures: {part.strip()!r} is not a list of angles (radians) separated by commas",
                             params=("postures",)) from None
        if len(q) != n or not all(math.isfinite(x) for x in q):
            raise InputError(f"postures: each posture needs {n} finite joint angles (radians), got {part.strip()!r}",
                             params=("postures",))
        out.append(q)
    if not out:
        raise InputError("postures: give at least one posture, e.g. \"0.4,0.7,0.5\"", params=("postures",))
    return out


def design_fingertip(spec, link_lengths, postures, solve_kwargs=None, polish_time: float | None = None,
                     progress=None, start=None) -> FingertipResult:
    """A verified f-fault-tolerant design whose fingertip force robust to f losses is largest at the worst posture.

    Parameters
    ----------
    spec : :class:`synth.problem.spec.ProblemSpec` (n, m, faults, limits; scalar tension limits).
    link_lengths : n link lengths of the planar chain (joint 1 at the origin).
    postures : joint angles (radians), one list of n per posture.
    start : a structure matrix to start from instead of running :func:`synth.pipeline.solve.solve`.
    """
    t0 = time.monotonic()
    L = check_links(link_lengths)
    n, m, f = spec.n, spec.m, spec.faults
    if L.size != n:
        raise InputError(f"link_lengths: {L.size} links for {n} joints", params=("link_lengths",))
    Q = np.array(postures, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != n:
        raise InputError(f"postures: each posture needs {n} joint angles", params=("postures",))
    Js = planar_jacobians(L, Q)
    for k, J in enumerate(Js):
        if np.linalg.svd(J, compute_uv=False)[-1] <= 1e-9 * np.abs(J).max():
            raise InputError(f"postures: posture {k + 1} is singular (the chain is straight or folded onto "
                             "itself); give another", params=("postures",))
    lim = spec.limits.scalar("solve for the fingertip")
    lo, hi = np.full(m, float(lim.tension_min)), np.full(m, float(lim.tension_max))
    notes = []
    if start is None:
        from synth.pipeline.solve import solve
        r = solve(spec, progress=progress, **(solve_kwargs or {}))
        if not r.ok:
            return FingertipResult(None, -math.inf, -math.inf, tuple(map(tuple, Q.tolist())), tuple(L.tolist()),
                                   notes=(f"solve found no {f}-fault-tolerant design: {r.status}",),
                                   seconds=time.monotonic() - t0)
        B0 = np.array([[float(x) for x in row] for row in r.matrix])
    else:
        B0 = np.asarray(start, dtype=float)
    sets = list(combinations(range(m), n))
    D0 = _minors(B0, sets)
    s0 = np.sign(D0)
    keep_abs = MINOR_KEEP * np.abs(D0)
    rmax = 1.0 if lim.radius_max is None else float(lim.radius_max)
    rmin = float(lim.radius_min)
    nz = B0 != 0
    x0 = B0[nz]
    evals = [0]

    def unpack(x):
        B = np.zeros_like(B0)
        s = np.sign(B0[nz])
        B[nz] = s * np.clip(np.abs(x) * (np.sign(x) == s) + 0.0, max(rmin, 1e-12), rmax)
        return B

    class _Stop(Exception):
        pass

    deadline = math.inf

    def cost(x):
        if time.monotonic() > deadline:
            raise _Stop
        evals[0] += 1
        B = unpack(x)
        D = _minors(B, sets)
        if np.any(np.sign(D) != s0) or np.any(np.abs(D) < keep_abs):
            return 1e9
        return -fingertip_objective(B, Js, lo, hi, f)

    start_obj = -cost(x0)
    budget = POLISH_TIME if polish_time is None else polish_time
    if spec.time_limit is not None:          # the whole run honours the time limit: solve's share came first
        budget = min(budget, max(0.0, spec.time_limit - (time.monotonic() - t0)))
    best = (start_obj, x0)
    if budget > 0 and len(x0):
        from scipy.optimize import minimize
        deadline = time.monotonic() + budget
        x = x0.copy()
        rng = np.random.default_rng(spec.seed)
        trace = {"best": best}

        def tracked(x):
            c = cost(x)
            if -c > trace["best"][0]:
                trace["best"] = (-c, np.array(x))
            return c
        while time.monotonic() < deadline:
            try:
                res = minimize(tracked, x, method="Nelder-Mead",
                               options={"maxfev": 400 * len(x0), "xatol": 1e-6 * rmax, "fatol": 1e-9})
            except _Stop:
                break
            if -res.fun > best[0] + 1e-12 * max(1.0, abs(best[0])):
                x = res.x
            else:        # a restart around the best point
                x = trace["best"][1] * (1 + 0.05 * rng.standard_normal(len(x0)))
            best = trace["best"]
            if progress is not None:
                progress(f"fingertip: best worst-case force {best[0]:.4g} after {evals[0]} evaluations")
        best = trace["best"]
    B = unpack(best[1])
    B = np.vectorize(lambda v: float(f"{v:.6g}"))(B)
    d = Design(matrix=as_exact_matrix(B), faults=f, limits=lim, name=f"fingertip design, {n} joints, {m} tendons")
    from synth.analysis.analyse import analyse
    a = analyse(d, faults=f, limits=lim)
    analyses = tuple(analyse_forces(J, B, lo, hi, faults=f) for J in Js)
    obj = min(min(x.robust.radius, x.checks["robust"].radius_lower) for x in analyses)
    if a.fault_tolerance < f:        # the rounding flipped a sign: fall back to the start, verified
        notes.append("the polished matrix lost its fault tolerance when rounded; the start is returned")
        B = np.vectorize(lambda v: float(f"{v:.6g}"))(B0)
        d = Design(matrix=as_exact_matrix(B), faults=f, limits=lim, name=d.name)
        a = analyse(d, faults=f, limits=lim)
        analyses = tuple(analyse_forces(J, B, lo, hi, faults=f) for J in Js)
        obj = min(min(x.robust.radius, x.checks["robust"].radius_lower) for x in analyses)
    return FingertipResult(d, obj, start_obj, tuple(map(tuple, Q.tolist())), tuple(L.tolist()), analyses,
                           a.fault_tolerance, evals[0], time.monotonic() - t0, tuple(notes),
                           {"torque_capacity": a.capacity.fault_tolerant_capacity})


def fingertip_toml(r: FingertipResult, comment: str = "") -> str:
    """The design file: the matrix and limits (as :func:`synth.problem.design.write_design`) and a [forces] table."""
    return design_to_toml(r.design, comment) + r.forces_toml()
