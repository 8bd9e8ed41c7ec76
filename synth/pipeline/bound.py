"""The fewest tendons that can survive k breaks: an exhaustive search that proves the bound.

For m = n+1, n+2, … the exact-criterion search (:mod:`synth.search.enumerate`)
either proves that no fault-tolerant uniform chirotope exists (an exhaustive
UNSAT answer, never a bound quoted from the literature) or finds one, which is
then realised (:mod:`synth.realise`) and verified exactly (:mod:`synth.verify`).
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.problem.spec import ProblemSpec, as_problem, check_choice
from synth.realise import realise
from synth.search import BACKENDS, encode_exact, make_backend
from synth.settings import BoundSettings
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.combinatorics import label, minor_index
from synth.signs.exact import fmt
from synth.status import Status
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance


@dataclass(frozen=True)
class BoundStep:
    """One size tried: ``status`` is INFEASIBLE (solver: no f-FT uniform chirotope),
    REALISED (pattern and verified matrix), NOT_REALISED (patterns exist, none realised),
    or TIMEOUT."""

    tendons: int
    status: Status
    seconds: float
    patterns_tried: int = 0


@dataclass(frozen=True)
class BoundResult:
    """Smallest m with an f-fault-tolerant n × m structure, proved on both sides.

    ``infeasible_below``: the m−1 for which the solver exhausted all uniform
    chirotopes (every smaller m too); ``matrix``: an exact witness for
    ``min_tendons`` checked by :func:`synth.verify.verify_fault_tolerance`;
    ``complete``: both sides are proved.
    """

    dof: int
    faults: int
    min_tendons: int | None
    matrix: tuple | None
    pattern: dict | None
    fault_tolerance: int | None
    infeasible_below: int | None
    complete: bool
    steps: tuple = ()
    verification: tuple = ()
    elapsed: float = 0.0

    def to_json(self) -> dict[str, Any]:
        m = self.min_tendons
        return {
            "dof": self.dof,
            "faults": self.faults,
            "min_tendons": m,
            "matrix": None if self.matrix is None else [[fmt(v) for v in r] for r in self.matrix],
            "infeasible_below": self.infeasible_below,
            "complete": self.complete,
            "fault_tolerance": self.fault_tolerance,
            "pattern": None if self.pattern is None else {label(S, m): int(s) for S, s in self.pattern.items()},
            "verification": list(self.verification),
            "steps": [{"tendons": s.tendons, "status": s.status, "seconds": round(s.seconds, 3),
                       "patterns_tried": s.patterns_tried} for s in self.steps],
            "elapsed_s": round(self.elapsed, 3),
        }


#: The exact criterion's encoding for m + 1 tendons is assumed to take at most this many times
#: the encoding for m (its GP relations and hyperplane counts grow by about that much).
ENCODING_GROWTH = 2.0


def _realise_and_verify(x: np.ndarray, n: int, m: int, faults: int, deadline: float | None, seed: int,
                        settings: BoundSettings):
    """(matrix, level, verification checked) for the sign vector x, or None."""
    mi = minor_index(n, m)
    pat = {tuple(S): int(s) for S, s in zip(mi.sets.tolist(), x.tolist())}
    st = settings
    for attempt in range(st.attempts):
        left = None if deadline is None else deadline - time.monotonic()
        if left is not None and left <= 0:
            return None
        r = realise(pat, n, m, faults=faults, objective="margin", starts=st.starts * (attempt + 1),
                    seed=seed + st.seed_stride * attempt, settings=st.realise,
                    time_limit=None if left is None else min(left, st.attempt_time))
        if r.ok:
            B = [list(row) for row in r.matrix]
            signs = exact_minor_signs(B)
            level = fault_tolerance_from_signs(np.array([signs[tuple(S)] for S in mi.sets.tolist()],
                                                        dtype=np.int8), n, m)
            v = verify_fault_tolerance(B, level)
            if v.ok and level >= faults:
                return r.matrix, level, v.checked
    return None


def minimum_tendons(problem: ProblemSpec | int, faults: int | None = None, max_tendons: int | None = None,
                    backend: str = "auto", time_limit: float | None = None, max_patterns: int = 5,
                    progress: bool = False, settings: BoundSettings | None = None) -> BoundResult:
    """The fewest tendons for which an n-joint structure tolerates any ``faults`` failures.

    Tries m = n+1, n+2, … . For each m the solver decides whether an
    f-fault-tolerant *uniform* chirotope exists (exact criterion). Uniform
    ones suffice: f-fault tolerance is an open condition on B (finitely many
    strict inequalities "some ξ > 0 with B_R ξ = 0 and rank B_R = n" for each
    surviving set R), so a small perturbation of any f-FT matrix is still
    f-FT and has every minor nonzero, i.e. a uniform f-FT chirotope exists
    whenever an f-FT matrix does. Unsatisfiability at m is therefore a proof
    that no f-FT n × m matrix exists (and then none with fewer tendons either:
    deleting a tendon never raises the tolerance, so feasibility is monotone
    in m — the search still proves every m it passes). At the first
    satisfiable m a pattern is realised by :func:`synth.realise.realise` and
    the matrix is verified by the independent checker; if realisation fails,
    that pattern's orbit is excluded and another is tried (up to
    ``max_patterns``).

    Parameters
    ----------
    problem : a :class:`synth.ProblemSpec` with ``m`` unset (its n, faults, max_tendons,
        time_limit and seed are used), or the number of joints n, with ``faults`` (default 1),
        ``max_tendons`` (default n + 2·faults + 6) and ``time_limit`` (seconds in all) given here.
    backend : ``"sat"``, ``"z3"`` or ``"auto"`` (= sat).
    max_patterns : patterns tried for realisation at the first satisfiable m.
    progress : a line on stderr per size tried.
    settings : :class:`synth.settings.BoundSettings` (realisation attempts per pattern).

    Returns
    -------
    BoundResult : ``complete`` when both sides are proved.

    Raises
    ------
    InputError : a parameter out of range (named in the message and in ``e.params``).

    Examples
    --------
    >>> r = minimum_tendons(2, faults=1)
    >>> r.min_tendons, r.infeasible_below, r.complete
    (5, 4, True)
    """
    t0 = time.monotonic()
    spec = as_problem(problem, None, faults=faults, max_tendons=max_tendons, time_limit=time_limit)
    if spec.m is not None:
        raise InputError(f"m: minimum_tendons searches over the number of tendons; leave m unset (got {spec.m})",
                         params=("m",))
    n, faults, max_tendons, time_limit = spec.n, spec.faults, spec.max_tendons, spec.time_limit
    check_choice("backend", backend, BACKENDS)
    deadline = None if time_limit is None else t0 + time_limit
    steps, infeasible = [], n          # m = n: n vectors never positively span Rⁿ
    last_encoding = 0.0            # seconds the previous size's encoding took
    for m in range(n + 1, max_tendons + 1):
        ts = time.monotonic()
        # the encoding cannot be interrupted and grows with m (about twice per tendon at (9, 13)):
        # a size whose encoding alone would likely outlast the limit is not started
        if deadline is not None and deadline - ts < ENCODING_GROWTH * last_encoding:
            steps.append(BoundStep(m, Status.TIMEOUT, 0.0, 0))
            return BoundResult(n, faults, None, None, None, None, infeasible, False, tuple(steps),
                               (), time.monotonic() - t0)
        if progress:
            sys.stderr.write(f"bound: trying {m} tendons ...\n")
        enc = encode_exact(n, m, faults)
        last_encoding = time.monotonic() - ts
        be = make_backend(enc, backend)
        tried = 0
        try:
            while True:
                x = be.solve(deadline)
                if x is None:
                    steps.append(BoundStep(m, Status.TIMEOUT, time.monotonic() - ts, tried))
                    return BoundResult(n, faults, None, None, None, None, infeasible, False, tuple(steps),
                                       (), time.monotonic() - t0)
                if x is False:
                    break
                tried += 1
                got = _realise_and_verify(x, n, m, faults, deadline, seed=spec.seed + tried,
                                          settings=settings or BoundSettings())
                if got is not None:
                    B, level, checked = got
                    steps.append(BoundStep(m, Status.REALISED, time.monotonic() - ts, tried))
                    pat = {tuple(S): int(s) for S, s in zip(enc.variables, x.tolist())}
                    return BoundResult(n, faults, m, B, pat, level, m - 1, infeasible == m - 1, tuple(steps),
                                       tuple(checked), time.monotonic() - t0)
                if tried >= max_patterns:
                    steps.append(BoundStep(m, Status.NOT_REALISED, time.monotonic() - ts, tried))
                    return BoundResult(n, faults, None, None, None, None, infeasible, False, tuple(steps),
                                       (), time.monotonic() - t0)
                if m <= 9:
                    from synth.signs.symmetry import symmetry_group
                    for y in symmetry_group(n, m).orbit(x):
                        be.block(y)
                else:
                    be.block(x)
        finally:
            be.close()
        if tried:        # patterns existed but the loop ended UNSAT after blocking: none realised
            steps.append(BoundStep(m, Status.NOT_REALISED, time.monotonic() - ts, tried))
            return BoundResult(n, faults, None, None, None, None, infeasible, False, tuple(steps), (),
                               time.monotonic() - t0)
        steps.append(BoundStep(m, Status.INFEASIBLE, time.monotonic() - ts))
        infeasible = m
    return BoundResult(n, faults, None, None, None, None, infeasible, False, tuple(steps), (), time.monotonic() - t0)
