"""End-to-end synthesis: criterion → patterns → realisation → independent verification.

:func:`solve` is what ``synth solve`` runs, a short driver over named steps:

1. **Patterns** (:func:`find_candidates`). The generated criterion (``"paper"``: Sheu & Lee's
   rational-basis condition, for (3, 7) with the paper's five disregarded minors dropped, as
   the paper did; ``"exact"``: every f-fault-tolerant uniform chirotope) is enumerated by
   :func:`synth.search.enumerate_patterns`, one representative per class up to tendon
   renumbering and global sign. Sizes with too many minors to enumerate are optimised directly
   instead (step 2 without a fixed pattern) and the result says so.
2. **Realisation** (:func:`realise_direct`, or :func:`realise_classes` with its screening
   schedule). Each representative is realised by :func:`synth.realise` with the margin,
   radius limits and routing mask, maximising the fault-tolerant capacity; the best class wins.
3. **Verification** (:func:`verified_result`). The winning exact matrix is analysed exactly
   (:func:`synth.analysis.analyse`) and then checked by the independent verifier:
   :func:`synth.verify.verify_fault_tolerance` (one LP per failure set, exact certificates) and
   :func:`synth.verify.verify_signs` (exact integer determinants). ``verified`` is true only
   when both agree.

Tuning: :class:`synth.settings.SolveSettings` (screening schedule, search limits, and the
realiser's settings).
"""
from __future__ import annotations

import time
from itertools import combinations
from dataclasses import dataclass, field, replace
from math import comb
from typing import Callable

from synth.analysis.analyse import analyse
from synth.criteria.named import PAPER_DROPPED_3_7, pattern_name
from synth.errors import InputError
from synth.numfmt import fmt_down
from synth.problem.design import Design, Limits
from synth.problem.patterns import parse_pattern, pattern_arg
from synth.problem.spec import ProblemSpec, as_problem, check_choice, check_whole
from synth.realise import Realisation, feasible_starts, realise
from synth.report.solve import SHOWN_DIGITS, short_entry, solve_text
from synth.search.encoding import masked
from synth.search.enumerate import CRITERIA, enumerate_patterns
from synth.settings import SolveSettings
from synth.signs import exact as X
from synth.signs.combinatorics import label
from synth.status import FIGURES_PRESENT, Status
from synth.verify.checks import verify_fault_tolerance, verify_signs

__all__ = ["ClassTried", "SolveResult", "parse_pattern", "solve", "solve_text", "SHOWN_DIGITS", "short_entry"]


@dataclass(frozen=True)
class ClassTried:
    """One pattern class realised during :func:`solve`."""

    index: int                  # 1-based
    name: str                   # "(17)" when it is a printed pattern, else ""
    minors: int                 # number of minors the pattern fixes
    status: Status
    fault_tolerant_capacity: float | None
    minor_margin: float | None
    seconds: float
    screen_capacity: float | None = None   # from the short screening run (many classes)
    refined: bool = False                  # optimised in full after screening


@dataclass(frozen=True)
class SolveResult:
    """What ``synth solve`` prints; ``to_json`` gives the stable JSON keys."""

    status: Status              # SOLVED | NO_PATTERN | NOT_REALISED
    dof: int
    tendons: int
    faults: int
    criterion: str
    method: str                 # "patterns" | "given" | "direct"
    pattern: dict               # the signs the design was asked to have (0-based tuple → ±1)
    matrix: tuple | None        # exact
    minor_signs: dict           # all minors, exact, label → sign
    minor_margin: float | None
    fault_tolerance: int | None
    capacity_radius: float | None
    fault_tolerant_capacity: float | None
    worst_failure: tuple
    verified: bool
    checks: tuple[str, ...]
    named_patterns: dict
    classes: tuple[ClassTried, ...]
    search: str                 # one line on how the patterns were obtained
    limits: Limits
    margin: float
    routing: str | None
    seed: int
    seconds: float
    message: str
    paper_criterion: bool | None = None
    capacity_bound: float | None = None     # no design within the limits has more (direct mode)
    capacity_exact: bool = True             # False: the capacities are certified lower bounds (composed)

    @property
    def ok(self) -> bool:
        return self.status == Status.SOLVED and self.verified

    def design(self, name: str = "") -> Design:
        if self.matrix is None:
            raise InputError("no design to write: solve did not find one")
        return Design(matrix=self.matrix, faults=self.faults, limits=self.limits,
                      name=name or f"synth solve: {self.dof} joints, {self.tendons} tendons, "
                                   f"{self.faults}-fault tolerant")

    def to_json(self) -> dict:
        m = self.tendons
        return {
            "status": self.status,
            "dof": self.dof,
            "tendons": self.tendons,
            "faults": self.faults,
            "criterion": self.criterion,
            "method": self.method,
            "pattern": {label(S, m): s for S, s in sorted(self.pattern.items())},
            "matrix": None if self.matrix is None else [[float(q) for q in r] for r in self.matrix],
            "matrix_exact": None if self.matrix is None else [[X.fmt(q) for q in r] for r in self.matrix],
            "minor_signs": self.minor_signs,
            "minor_margin": self.minor_margin,
            "fault_tolerance": self.fault_tolerance,
            "capacity_radius": self.capacity_radius,
            "fault_tolerant_capacity": self.fault_tolerant_capacity,
            "capacity_worst_failure": [i + 1 for i in self.worst_failure],
            "capacity_upper_bound": self.capacity_bound,
            "capacity_exact": self.capacity_exact,
            "capacity_gap": (None if self.capacity_bound is None or self.fault_tolerant_capacity is None
                             else self.capacity_bound - self.fault_tolerant_capacity),
            "verified": self.verified,
            "checks": list(self.checks),
            "named_patterns": self.named_patterns,
            "paper_criterion": self.paper_criterion,
            "classes": [{"index": c.index, "name": c.name, "minors": c.minors, "status": c.status,
                         "fault_tolerant_capacity": c.fault_tolerant_capacity, "minor_margin": c.minor_margin,
                         "screening_capacity": c.screen_capacity, "refined": c.refined,
                         "seconds": round(c.seconds, 3)} for c in self.classes],
            "search": self.search,
            "tension_min": self.limits.tension_min,
            "tension_max": self.limits.tension_max,
            "radius_min": self.limits.radius_min,
            "radius_max": self.limits.radius_max,
            "margin": self.margin,
            "margin_imposed": self.method != "direct",
            "routing": self.routing,
            "seed": self.seed,
            "seconds": round(self.seconds, 3),
            "message": self.message,
        }


def normalise_sign(p: dict) -> dict:
    """Global sign so that the first minor is +: the same class (negate one row of B)."""
    first = min(p)
    return p if p[first] > 0 else {S: -s for S, s in p.items()}


# ------------------------------------------------------------------ solve
def solve(problem: ProblemSpec | int, m: int | None = None, *, criterion: str = "paper", pattern=None,
          starts: int | None = None, settings: SolveSettings | None = None,
          progress: Callable[[str], None] | None = None,
          faults: int | None = None, margin: float | None = None, radius_min: float | None = None,
          radius_max: float | None = None, tension_min: float | None = None, tension_max: float | None = None,
          routing=None, seed: int | None = None, time_limit: float | None = None) -> SolveResult:
    """Design an n-joint, m-tendon manipulator that survives any ``faults`` broken tendons.

    Parameters
    ----------
    problem : a :class:`synth.ProblemSpec`, or the number of joints n (then ``m`` and the
        problem's other fields are given here: ``faults`` (default 1), ``margin`` (δ, smallest
        |D_S| on the pattern's minors, default 1 % of radius_max^n), ``radius_min``,
        ``radius_max`` (pulley-radius limits, default 0 and 1), ``tension_min``, ``tension_max``
        (tension limits for the capacity, default 0 and 1), ``routing`` (mask ``"+0-;++0;..."``),
        ``seed`` (random starts are reproducible for a seed) and ``time_limit`` (seconds for the
        whole run: the best design so far is returned)).
    criterion : ``"paper"`` (default: the paper's generated criterion) or ``"exact"``
        (every fault-tolerant class, best by fault-tolerant capacity).
    pattern : minor signs to realise instead of searching (dict, ``"123+,124-"``, or a file).
    starts : random starts per class (default: by size, ``SolveSettings.default_starts``).
    settings : :class:`synth.settings.SolveSettings` (screening schedule, search limits, the
        realiser's settings).
    progress : called with a line of text at each step.

    Returns
    -------
    SolveResult : "no design" is a status, not an exception.

    Raises
    ------
    InputError : a parameter out of range (named in the message and in ``e.params``).

    Examples
    --------
    >>> r = solve(2, 5)
    >>> print(r.status, r.verified, r.fault_tolerance >= 1)
    solved True True
    """
    t0 = time.monotonic()
    spec = as_problem(problem, m, faults=faults, margin=margin, radius_min=radius_min, radius_max=radius_max,
                      tension_min=tension_min, tension_max=tension_max, routing=routing, seed=seed,
                      time_limit=time_limit)
    settings = settings or SolveSettings()
    check_choice("criterion", criterion, CRITERIA)
    given_starts = starts is not None
    starts = settings.default_starts(spec.n, spec.m) if starts is None else check_whole("starts", starts, 1)
    run = Run(spec, settings, criterion, starts, t0, progress or (lambda s: None), given_starts)
    if pattern is None and spec.routing is not None and spec.m >= spec.n + 2 * spec.faults + 1:
        from synth.pipeline.compose import find_blocks

        blocks = find_blocks(spec.routing, spec.n, spec.m, spec.faults)
        if blocks is not None:          # a hand or gripper: blocks designed alone, the whole verified
            return solve_composed(run, blocks)
    plan = find_candidates(run, pattern_arg(pattern, spec.n, spec.m))
    if plan.status is not None:
        return run.empty(plan, plan.status, plan.message)
    if not masked(spec) and (plan.method == "given" or (criterion == "exact" and plan.method == "patterns")):
        from synth.atlas.hook import apply_to_plan      # (uniform classes; a mask's structural zeros are not)      # realisability atlas: skip refuted classes
        plan = apply_to_plan(plan, spec, run.deadline)
        if plan.status is not None:
            return run.empty(plan, plan.status, plan.message)
    outcome = realise_direct(run) if plan.method == "direct" else realise_classes(run, plan)
    if outcome.best is None:
        return run.empty(plan, Status.NOT_REALISED, outcome.failure(plan), classes=outcome.tried)
    return verified_result(run, plan, outcome)


@dataclass(frozen=True)
class Run:
    """One solve: the problem, its settings and its clock (plain data for the steps)."""

    spec: ProblemSpec
    settings: SolveSettings
    criterion: str
    starts: int
    t0: float
    say: Callable[[str], None]
    starts_given: bool = False         # --starts was asked (direct mode: the global search's random starts)

    @property
    def deadline(self) -> float | None:
        return None if self.spec.time_limit is None else self.t0 + self.spec.time_limit

    def out_of_time(self) -> bool:
        return self.deadline is not None and time.monotonic() > self.deadline

    def remaining(self) -> float | None:
        """Seconds left (at least ``SolveSettings.min_stage_time``), or None without a time limit."""
        return None if self.deadline is None else max(self.settings.min_stage_time, self.deadline - time.monotonic())

    def share(self, parts: int) -> float | None:
        """The time left divided among ``parts`` stages (None without a time limit)."""
        left = self.remaining()
        return None if left is None else left / max(1, parts)

    def within(self, time_limit: float | None) -> ProblemSpec:
        """The problem with its own time limit (a stage's share)."""
        return replace(self.spec, time_limit=time_limit)

    def empty(self, plan: "Plan", status: Status, message: str, classes=()) -> SolveResult:
        """A result without a design."""
        spec = self.spec
        return SolveResult(status=status, dof=spec.n, tendons=spec.m, faults=spec.faults, criterion=self.criterion,
                           method=plan.method, pattern=dict(plan.candidates[0] if plan.method == "given" else {}),
                           matrix=None, minor_signs={}, minor_margin=None, fault_tolerance=None,
                           capacity_radius=None, fault_tolerant_capacity=None, worst_failure=(), verified=False,
                           checks=(), named_patterns={}, classes=tuple(classes), search=plan.note,
                           limits=spec.limits, margin=spec.delta, routing=spec.routing, seed=spec.seed,
                           seconds=time.monotonic() - self.t0, message=message)


# ------------------------------------------------------------------ 1. patterns
@dataclass
class Plan:
    """How the patterns were obtained: the method, the classes to realise, a note; or a final status."""

    method: str                        # "patterns" | "given" | "direct"
    candidates: list = field(default_factory=list)
    note: str = ""
    status: Status | None = None       # NO_PATTERN: solve ends here
    message: str = ""
    starts: dict = field(default_factory=dict)   # class index → the atlas's realising matrix (a first start)


def find_candidates(run: Run, given: dict | None) -> Plan:
    """The pattern classes to realise: the given pattern, the search's representatives, or none
    (direct optimisation) when there are too many minors or classes."""
    spec, st = run.spec, run.settings
    n, m, faults, criterion = spec.n, spec.m, spec.faults, run.criterion
    if m < n + 2 * faults + 1:
        # n−1 independent tendons span a hyperplane; if either open side held at most f of the
        # other m−n+1, breaking those f would leave a closed half-space: each side needs f+1
        return Plan("patterns", note=f"{m} tendons: fewer than n + 2f + 1 = {n + 2 * faults + 1}",
                    status=Status.NO_PATTERN,
                    message=f"no {n}×{m} structure matrix is {faults}-fault tolerant: at least n + 2f + 1 = "
                            f"{n + 2 * faults + 1} tendons are needed (the n−1 tendons spanning a hyperplane leave "
                            f"m−n+1 others, and each side of it must keep f+1 of them); add tendons or lower --faults")
    if given is not None:
        return Plan("given", [given], f"pattern given: {len(given)} minor sign(s)")
    if comb(m, n) > st.search_max_minors:
        return Plan("direct", note=f"{comb(m, n)} minors: too many to enumerate the classes, so the matrix was "
                                   f"optimised directly by the global search (structured and random starts; no "
                                   f"fixed pattern, signs re-read at every step)")
    if criterion == "paper" and masked(spec):
        criterion = "exact"       # the paper's criterion assumes every minor nonzero; the mask has structural zeros
    drop = PAPER_DROPPED_3_7 if criterion == "paper" and (n, m, faults) == (3, 7, 1) else ()
    run.say(f"searching sign patterns ({criterion} criterion)")
    left = run.remaining()
    budget = st.search_time if left is None else max(st.search_min, min(st.search_time, st.search_share * left))
    ps = enumerate_patterns(run.within(budget), criterion=criterion, drop=drop, keep=0, settings=st.search)
    dropped = f", the paper's disregarded minors {' '.join('D' + d for d in drop)} dropped" if drop else ""
    note = (f"{criterion} criterion{dropped}: {ps.count} labelled pattern(s) in {ps.classes} class(es)"
            + ("" if ps.complete else " found before the search stopped (incomplete)"))
    reps = [normalise_sign(dict(p)) for p in ps.representatives]
    if not reps and ps.complete:
        if criterion == "paper":
            msg = (f"the paper's criterion accepts no sign pattern for {n} joints, {m} tendons, "
                   f"{faults} fault(s) (it is only sufficient): try --criterion exact")
        else:
            msg = (f"no {n}×{m} structure matrix is {faults}-fault tolerant: the exhaustive search "
                   f"found no pattern (add tendons or lower --faults)")
        return Plan("patterns", note=note, status=Status.NO_PATTERN, message=msg)
    if not reps:
        return Plan("direct", note=note + "; none found in time, so optimised directly from seeded starts")
    if len(reps) > st.max_classes:
        return Plan("direct", note=note + f"; more than {st.max_classes} classes, so optimised directly from "
                                          f"seeded starts")
    return Plan("patterns", reps, note)


# ------------------------------------------------------------------ 2. realise
@dataclass
class Outcome:
    """The realisations: the best (capacity, realisation, pattern), the classes tried, the last message."""

    best: tuple[float, Realisation, dict] | None = None
    tried: tuple = ()
    last_msg: str = ""
    bound: float | None = None          # an upper bound on the fault-tolerant capacity, when known

    def failure(self, plan: Plan) -> str:
        msg = ("no matrix found: " + self.last_msg) if self.last_msg else "no matrix found"
        if plan.method == "given" and self.tried and self.tried[0].status == Status.NOT_CHIROTOPE:
            msg = self.last_msg
        return msg


def realise_direct(run: Run) -> Outcome:
    """No pattern: the global search (:func:`synth.realise.global_search.global_search`) — structured
    and random starts on a fixed schedule, each polished with the signs re-read at every step and
    checked exactly; the best over the completed steps, with an upper bound."""
    from synth.realise.global_search import GlobalSearchSettings, global_search

    run.say("optimising the fault-tolerant capacity directly (global search: structured and random starts)")
    t1 = time.monotonic()
    g = global_search(run.within(run.remaining()), settings=GlobalSearchSettings(realise=run.settings.realise),
                      progress=run.say, random_starts=run.starts if run.starts_given else None)
    r = g.best
    row = ClassTried(1, "", 0, Status.REALISED if r else Status.NOT_REALISED, r and r.fault_tolerant_capacity,
                     r and r.minor_margin, time.monotonic() - t1)
    ok = r is not None and r.fault_tolerant_capacity > 0
    msg = "" if r else (f"no {run.spec.faults}-fault-tolerant matrix in {g.completed} of the global search's "
                        f"{g.planned} step(s)")
    return Outcome((r.fault_tolerant_capacity, r, {}) if ok else None, (row,), msg, g.bound)


@dataclass
class Board:
    """The classes while they are realised: a row and (when it has figures) a realisation per class."""

    candidates: list
    inits: list
    rows: dict = field(default_factory=dict)       # class index → ClassTried
    results: dict = field(default_factory=dict)    # class index → Realisation with figures
    last_msg: str = ""

    def ranked(self) -> list[int]:
        """Classes with figures, best fault-tolerant capacity first."""
        return sorted(self.results, key=lambda i: -self.results[i].fault_tolerant_capacity)

    def update(self, i: int, t1: float, **changes) -> None:
        """Class i's row, with the time since ``t1`` added and ``changes``."""
        old = self.rows[i]
        self.rows[i] = replace(old, seconds=old.seconds + time.monotonic() - t1, **changes)


def realise_classes(run: Run, plan: Plan) -> Outcome:
    """Realise every class; with many, the screening schedule of ``SolveSettings.screening``:
    short float runs for all, a second for the best, full runs for the few best, and the winner
    once more from new starts."""
    sc, cands = run.settings.screening, plan.candidates
    screen = len(cands) > sc.above
    # every class's starts at once, already with the pattern's signs (batched Gauss-Newton, no LP)
    k0 = sc.starts + max(sc.refine_starts - 1, sc.winner_starts) if screen else run.starts
    board = Board(cands, feasible_starts(cands, run.spec, starts=k0, settings=run.settings.realise))
    for i, B in plan.starts.items():                  # the atlas's exact realisation goes first
        if i < len(board.inits):
            board.inits[i] = [B] + list(board.inits[i])
    first_round(run, board, screen)
    if screen and board.results:
        second_round(run, board)
        refine_round(run, board)
    if screen:
        winner_round(run, board)
    best = None
    for i, r in board.results.items():
        if r.ok and (best is None or r.fault_tolerant_capacity > best[0]):
            best = (r.fault_tolerant_capacity, r, cands[i])
    if screen:
        k = min(run.starts, sc.refine_starts)
        plan.note += (f"; every class screened by {sc.starts} short float run(s) (the best {sc.keep2} "
                      f"twice), the best {sc.keep} optimised in full from their screening matrix"
                      + (f" and {k - 1} new start(s)" if k > 1 else "")
                      + (f", the best class again from {sc.winner_starts} new start(s)" if sc.winner_starts else ""))
    return Outcome(best, tuple(board.rows[i] for i in sorted(board.rows)), board.last_msg)


def _screen_settings(run: Run):
    """The realiser's settings for a short screening run."""
    rs, sc = run.settings.realise, run.settings.screening
    return rs.with_(max_iter=sc.iters, polish=rs.polish.with_(iters=sc.sqp_iters, rounds=1))


def first_round(run: Run, board: Board, screen: bool) -> None:
    """Every class once: in full, or (screening) a short float run."""
    sc, cands, n, m = run.settings.screening, board.candidates, run.spec.n, run.spec.m
    for i, p in enumerate(cands):
        if run.out_of_time() and board.results:
            break
        t1 = time.monotonic()
        tl = run.share(len(cands) - i + (sc.keep if screen else 0))
        if screen:      # successive halving: short runs for every class, then the best few in full
            r = realise(p, run.within(tl), starts=sc.starts, initial=board.inits[i][:sc.starts] or None,
                        settings=_screen_settings(run), screen=True)
        else:
            r = realise(p, run.within(tl), starts=run.starts, initial=board.inits[i] or None,
                        settings=run.settings.realise)
        name = pattern_name(p, n, m)
        board.rows[i] = ClassTried(i + 1, name, len(p), r.status, None if screen else r.fault_tolerant_capacity,
                                   r.minor_margin, time.monotonic() - t1,
                                   r.fault_tolerant_capacity if screen else None)
        run.say(f"class {i + 1}/{len(cands)}{' ' + name if name else ''}: {r.status}"
                + (f", fault-tolerant capacity {fmt_down(r.fault_tolerant_capacity)}"
                   if r.fault_tolerant_capacity is not None else "")
                + (" (screening run)" if screen else ""))
        board.last_msg = r.message
        if r.status in FIGURES_PRESENT and r.fault_tolerant_capacity is not None:
            board.results[i] = r


def second_round(run: Run, board: Board) -> None:
    """The ``keep2`` best continue their short run from its matrix (a fresh quasi-Newton model,
    so another ``sqp_iters`` iterations) before the final cut."""
    for i in board.ranked()[:run.settings.screening.keep2]:
        if run.out_of_time():
            break
        t1 = time.monotonic()
        r = realise(board.candidates[i], run.within(run.remaining()), starts=1,
                    initial=board.results[i].matrix_float(), settings=_screen_settings(run), screen=True)
        if r.status == Status.SCREENED and r.fault_tolerant_capacity > board.results[i].fault_tolerant_capacity:
            board.results[i] = r
        board.update(i, t1, fault_tolerant_capacity=None,
                     screen_capacity=board.results[i].fault_tolerant_capacity)


def refine_round(run: Run, board: Board) -> None:
    """The ``keep`` best optimised in full and checked exactly, from their screening matrix and
    ``refine_starts`` − 1 new starts."""
    sc = run.settings.screening
    top = board.ranked()[:sc.keep]
    for rank, i in enumerate(top):
        if run.out_of_time() and any(r.ok for r in board.results.values()):
            break
        t1 = time.monotonic()
        extra = list(board.inits[i][sc.starts:sc.refine_starts - 1 + sc.starts])
        r = realise(board.candidates[i], run.within(run.share(len(top) - rank)), starts=sc.refine_starts,
                    initial=[board.results[i].matrix_float()] + extra, settings=run.settings.realise)
        board.last_msg = r.message
        if r.ok:
            board.results[i] = r
        else:
            del board.results[i]
        board.update(i, t1, status=r.status, fault_tolerant_capacity=r.fault_tolerant_capacity,
                     minor_margin=r.minor_margin, refined=True)
        run.say(f"class {i + 1} refined: {r.status}"
                + (f", fault-tolerant capacity {fmt_down(r.fault_tolerant_capacity)}" if r.ok else ""))


def winner_round(run: Run, board: Board) -> None:
    """The best class again from ``winner_starts`` new starts: a class can have more than one local optimum."""
    sc = run.settings.screening
    done = [i for i, r in board.results.items() if r.ok]
    if not (done and sc.winner_starts) or run.out_of_time():
        return
    i = max(done, key=lambda j: board.results[j].fault_tolerant_capacity)
    new = board.inits[i][sc.starts:sc.starts + sc.winner_starts]
    if not new:
        return
    t1 = time.monotonic()
    r = realise(board.candidates[i], run.within(run.remaining()), starts=len(new), initial=new,
                settings=run.settings.realise)
    if r.ok and r.fault_tolerant_capacity > board.results[i].fault_tolerant_capacity:
        board.results[i] = r
    rr = board.results[i]
    board.update(i, t1, status=rr.status, fault_tolerant_capacity=rr.fault_tolerant_capacity,
                 minor_margin=rr.minor_margin, refined=True)
    run.say(f"class {i + 1} from {len(new)} new start(s): fault-tolerant capacity {fmt_down(rr.fault_tolerant_capacity)}")


def solve_composed(run: Run, blocks) -> SolveResult:
    """A routing mask with block structure (:mod:`synth.pipeline.compose`): each distinct block
    designed by :func:`solve` (exact criterion), the whole assembled, verified independently and
    polished under the mask where its exact capacity fits."""
    from synth.pipeline.compose import compose

    spec = run.spec
    say = run.say

    def block(sub: ProblemSpec) -> SolveResult:
        return solve(sub, criterion="exact", settings=run.settings, progress=lambda s: say("  " + s))

    c = compose(spec, block, blocks=blocks, progress=say, realise_settings=run.settings.realise)
    rows = tuple(ClassTried(k + 1, "block" if d.same_as is None else f"= {d.same_as + 1}", 0,
                            Status.REALISED if d.matrix is not None else Status.NOT_REALISED,
                            d.fault_tolerant_capacity, None, d.seconds) for k, d in enumerate(c.blocks))
    note = (f"composed from {len(blocks)} blocks ("
            + "; ".join(f"joints {','.join(str(i + 1) for i in d.block.joints)} × tendons "
                        f"{d.block.tendons[0] + 1}-{d.block.tendons[-1] + 1}"
                        + ("" if d.same_as is None else f", the design of block {d.same_as + 1}")
                        for d in c.blocks)
            + "), each f-fault tolerant in its own joints, so the whole is (docs/hand-tutorial.md); "
            + ("the whole then optimised under the mask: " + ("better than the composition" if c.polished
                                                              else "the composition kept")
               if c.method == "exact" else "too large for the exact capacity: the composition bound is reported"))
    if c.matrix is None:
        return SolveResult(status=c.status, dof=spec.n, tendons=spec.m, faults=spec.faults, criterion="exact",
                           method="composed", pattern={}, matrix=None, minor_signs={}, minor_margin=None,
                           fault_tolerance=None, capacity_radius=None, fault_tolerant_capacity=None,
                           worst_failure=(), verified=False, checks=(), named_patterns={}, classes=rows, search=note,
                           limits=spec.limits, margin=spec.delta, routing=spec.routing, seed=spec.seed,
                           seconds=time.monotonic() - run.t0, message=c.message)
    return SolveResult(
        status=c.status, dof=spec.n, tendons=spec.m, faults=spec.faults, criterion="exact", method="composed",
        pattern={}, matrix=c.matrix, minor_signs={}, minor_margin=None, fault_tolerance=c.fault_tolerance,
        capacity_radius=c.capacity_radius, fault_tolerant_capacity=c.fault_tolerant_capacity,
        worst_failure=c.worst_failure, verified=c.verified, checks=c.checks, named_patterns={}, classes=rows,
        search=note, limits=spec.limits, margin=spec.delta, routing=spec.routing, seed=spec.seed,
        seconds=time.monotonic() - run.t0, message=c.message, capacity_exact=c.capacity_exact)


# ------------------------------------------------------------------ 3. verify
def _verify_within(run: Run, B, level: int, faults: int, fatal):
    """The independent fault-tolerance check of a design of exact ``level`` (from its exact minor
    signs) when ``faults`` were asked, kept within the time limit.

    Without a limit, or when it fits, :func:`synth.verify.verify_fault_tolerance` at ``level``: all
    C(m, level) failure sets (one exact LP each: 1820 of them, about 10 s, for a 4-fault-tolerant
    7 × 16 design). Under a limit with ``level`` > ``faults``, the C(m, faults) sets of the asked
    level are checked first (which times one exact LP); if the C(m, level) sets would not fit in the
    time left, the independent check stops there: it confirms every asked failure set and the
    fatal set of size level + 1, and says that the level itself rests on the exact minor signs
    (``synth check`` re-verifies it in full). Every statement made is checked exactly."""
    from math import comb

    from synth.verify.checks import Verification, _columns, controllable_exact

    m = len(B[0])
    if run.deadline is None or level <= faults or faults < 0:
        return verify_fault_tolerance(B, level, fatal)
    Bq = [[X.to_fraction(x) for x in r] for r in B]
    t1 = time.monotonic()
    sets = list(combinations(range(m), faults))
    for F in sets:
        keep = [j for j in range(m) if j not in F]
        ok, _ = controllable_exact(_columns(Bq, keep))
        if not ok:
            return Verification(False, (), (f"after breaking {[i + 1 for i in F]} not controllable",))
    per = (time.monotonic() - t1) / max(1, len(sets))
    if run.remaining() is not None and comb(m, level) * per * 1.2 <= run.remaining():
        return verify_fault_tolerance(B, level, fatal)
    checked = [f"all {len(sets)} failure sets of size {faults} (the level asked) keep an exact positive null vector; "
               f"the {comb(m, level)} sets of size {level} were not re-checked by LP to keep the time limit (the level "
               f"{level} is decided by the exact minor signs; synth check re-verifies it)"]
    problems = []
    if fatal and level + 1 <= m - len(B):
        F = tuple(fatal[0])
        keep = [j for j in range(m) if j not in F]
        ok, cert = controllable_exact(_columns(Bq, keep))
        if ok:
            problems.append(f"claimed fatal set {[i + 1 for i in F]} leaves the manipulator controllable")
        else:
            checked.append(f"breaking {[i + 1 for i in F]} is fatal (exact witness)")
    return Verification(not problems, tuple(checked), tuple(problems))


def verified_result(run: Run, plan: Plan, outcome: Outcome) -> SolveResult:
    """The winner, analysed exactly and re-checked by the independent verifier."""
    spec = run.spec
    n, m, faults, limits = spec.n, spec.m, spec.faults, spec.limits
    _, r, p = outcome.best
    run.say("verifying exactly")
    B = [list(row) for row in r.matrix]
    a = analyse(Design(matrix=r.matrix, faults=faults, limits=limits), faults=faults)
    checks: list[str] = []
    problems: list[str] = []
    v = _verify_within(run, B, a.fault_tolerance, faults, list(a.fatal_failures[:1]) or None)
    checks += v.checked
    problems += v.problems
    if p:
        vs = verify_signs(B, p)
        checks += vs.checked
        problems += vs.problems
    if a.fault_tolerance < faults:
        problems.append(f"the design is only {a.fault_tolerance}-fault tolerant, {faults} asked")
    if spec.routing is not None:
        mk = spec.mask
        mask_ok = not any((ch == "0" and q != 0) or (ch == "+" and q <= 0) or (ch == "-" and q >= 0)
                          for i in range(n) for j in range(m) for q, ch in [(r.matrix[i][j], mk[i, j])])
        (checks if mask_ok else problems).append("routing mask " + ("respected exactly" if mask_ok else "violated"))
    rmax = X.to_fraction(limits.radius_max)
    rmin = X.to_fraction(limits.radius_min)
    lim_ok = all(abs(q) <= rmax and (q == 0 or abs(q) >= rmin) for row in r.matrix for q in row)
    (checks if lim_ok else problems).append(
        f"radius limits {limits.radius_min:g} <= |b_ij| <= {limits.radius_max:g} " + ("hold exactly" if lim_ok else "violated"))
    verified = not problems
    if run.criterion == "paper" and plan.method == "patterns" and not a.paper_criterion.passes:
        problems.append("the design does not pass the paper's criterion")
        verified = False
    msg = (f"{n} joints, {m} tendons: survives any {a.fault_tolerance} broken tendon(s); fault-tolerant capacity "
           f"{fmt_down(a.fault_tolerant_capacity)} after any {faults}" if verified else "verification failed: "
           + "; ".join(problems))
    return SolveResult(
        status=Status.SOLVED if verified else Status.NOT_REALISED, dof=n, tendons=m, faults=faults,
        criterion=run.criterion, method=plan.method, pattern=dict(p), matrix=r.matrix, minor_signs=a.minor_signs,
        minor_margin=r.minor_margin, fault_tolerance=a.fault_tolerance, capacity_radius=a.capacity_radius,
        fault_tolerant_capacity=a.fault_tolerant_capacity, worst_failure=tuple(a.capacity.worst_failure),
        verified=verified, checks=tuple(checks + [f"PROBLEM: {x}" for x in problems]),
        named_patterns=a.named_patterns, classes=outcome.tried, search=plan.note, limits=limits, margin=spec.delta,
        routing=spec.routing, seed=spec.seed, seconds=time.monotonic() - run.t0, message=msg,
        paper_criterion=a.paper_criterion.passes, capacity_bound=outcome.bound)
