"""End-to-end synthesis: criterion → patterns → realisation → independent verification.

:func:`solve` is what ``synth solve`` runs:

1. **Patterns.** The generated criterion (``"paper"``: Sheu & Lee's
   rational-basis condition, for (3, 7) with the paper's five disregarded
   minors dropped, as the paper did; ``"exact"``: every f-fault-tolerant
   uniform chirotope) is enumerated by :func:`synth.search.enumerate_patterns`,
   one representative per class up to tendon renumbering and global sign.
   Sizes with too many minors to enumerate are optimised directly instead
   (step 2 without a fixed pattern) and the result says so.
2. **Realisation.** Each representative is realised by
   :func:`synth.realise.realise` with the margin, radius limits and routing
   mask, maximising the fault-tolerant capacity; the best class wins.
3. **Verification.** The winning exact matrix is analysed exactly
   (:func:`synth.analysis.analyse`) and then checked by the independent
   verifier: :func:`synth.verify.verify_fault_tolerance` (one LP per failure
   set, exact certificates) and :func:`synth.verify.verify_signs` (exact
   integer determinants). ``verified`` is true only when both agree.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction
from math import comb
from pathlib import Path
from typing import Callable

from synth.errors import InputError
from synth.problem.design import Design, Limits
from synth.problem.spec import ProblemSpec, as_problem, check_choice, check_whole
from synth.realise.realise import Realisation, feasible_starts, realise
from synth.signs import exact as X
from synth.signs.combinatorics import label, parse_label

CRITERIA = ("paper", "exact")
#: Pattern enumeration is attempted only up to this many n×n minors (C(m, n)):
#: beyond it the SAT encodings grow past what finishes in seconds, and the
#: matrix is optimised directly from seeded starts instead.
SEARCH_MAX_MINORS = 56
#: At most this many classes are realised one by one; with more, direct optimisation.
MAX_CLASSES = 60
#: With more classes than this, each is first screened by SCREEN_STARTS short float run(s) (from
#: :func:`synth.realise.feasible_starts`, at most SCREEN_ITERS LPs per phase and SCREEN_SQP_ITERS
#: iterations of one SQP round; not rounded or checked: a ranking), the SCREEN_KEEP2 best get a
#: second short run, and only the SCREEN_KEEP best are optimised in full and checked exactly.
#: The ranking is a heuristic: a class ranked below its true place is not optimised in full.
SCREEN_ABOVE, SCREEN_ITERS, SCREEN_SQP_ITERS, SCREEN_KEEP, SCREEN_STARTS = 6, 25, 10, 3, 1
#: Starts for each class optimised in full after screening: the screening run's matrix (a warm
#: start, continued to convergence) and REFINE_STARTS − 1 new random ones.
REFINE_STARTS = 1
#: Classes given a second short screening run before the SCREEN_KEEP best are optimised in full.
SCREEN_KEEP2 = 8
#: The best class after refinement is optimised once more from this many new starts (a class can
#: have several local optima; the best of all its runs is kept).
WINNER_STARTS = 1
#: Seconds given to the pattern search (it returns what it has found by then).
SEARCH_TIME = 20.0


@dataclass(frozen=True)
class ClassTried:
    """One pattern class realised during :func:`solve`."""

    index: int                  # 1-based
    name: str                   # "(17)" when it is a printed pattern, else ""
    minors: int                 # number of minors the pattern fixes
    status: str
    fault_tolerant_capacity: float | None
    minor_margin: float | None
    seconds: float
    screen_capacity: float | None = None   # from the short screening run (many classes)
    refined: bool = False                  # optimised in full after screening


@dataclass(frozen=True)
class SolveResult:
    """What ``synth solve`` prints; ``to_json`` gives the stable JSON keys."""

    status: str                 # "solved" | "no_pattern" | "not_realised"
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

    @property
    def ok(self) -> bool:
        return self.status == "solved" and self.verified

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


# ----------------------------------------------------------------- input
def parse_pattern(text: str, n: int, m: int, where: str = "pattern") -> dict[tuple[int, ...], int]:
    """Minor signs from text: ``"123+,124-"`` or ``"D123>0 D124<0"`` (commas, spaces or lines).

    For m ≥ 10 separate tendon numbers inside a label by '.', e.g. ``1.2.10+``.
    '#' starts a comment.

    >>> parse_pattern("12+, 13-", 2, 3)
    {(0, 1): 1, (0, 2): -1}
    """
    lines = [ln.split("#", 1)[0] for ln in text.splitlines()]
    toks = [t for t in " ".join(lines).replace(",", " ").replace(";", " ").split() if t]
    if not toks:
        raise InputError(f"{where}: no minor signs given; write e.g. \"123+,124-\" (1-based tendon numbers)", params=("pattern",))
    out: dict[tuple[int, ...], int] = {}
    for tok in toks:
        t = tok.strip()
        if t.endswith(">0"):
            lab, s = t[:-2], 1
        elif t.endswith("<0"):
            lab, s = t[:-2], -1
        elif t[-1:] in "+-":
            lab, s = t[:-1], (1 if t[-1] == "+" else -1)
        else:
            raise InputError(f"{where}: {tok!r} has no sign; end each minor with + or - (e.g. 123+) or write D123>0", params=("pattern",))
        try:
            S = parse_label(lab.replace(".", ","), m) if lab else ()
        except ValueError as e:
            raise InputError(f"{where}: {e}", params=("pattern",)) from None
        if len(S) != n:
            raise InputError(f"{where}: {tok!r} names {len(S)} tendon(s); a minor of a {n}-joint matrix has {n}", params=("pattern",))
        if S in out and out[S] != s:
            raise InputError(f"{where}: D{label(S, m)} is given both signs", params=("pattern",))
        out[S] = s
    return out


def _pattern_arg(pattern, n: int, m: int):
    if pattern is None or isinstance(pattern, dict):
        return pattern
    if isinstance(pattern, Path) or (isinstance(pattern, str) and Path(pattern).is_file()):
        p = Path(pattern)
        try:
            return parse_pattern(p.read_text(), n, m, where=f"pattern {p}")
        except UnicodeDecodeError:
            raise InputError(f"pattern {p}: not a text file; give labels like 123+,124-", params=("pattern",)) from None
    if isinstance(pattern, str):
        return parse_pattern(pattern, n, m)
    raise InputError(f"pattern: expected labels like \"123+,124-\" or a file, got {type(pattern).__name__}", params=("pattern",))


def _named(pattern: dict, n: int, m: int) -> str:
    from synth.criteria.named import NAMED_PATTERNS

    for name, (pn, pm, pat) in NAMED_PATTERNS.items():
        if (pn, pm) == (n, m) and pat == pattern:
            return name
    return ""


def _normalise_sign(p: dict) -> dict:
    """Global sign so that the first minor is +: the same class (negate one row of B)."""
    first = min(p)
    return p if p[first] > 0 else {S: -s for S, s in p.items()}


# ------------------------------------------------------------------ solve
def solve(problem: ProblemSpec | int, m: int | None = None, *, criterion: str = "paper", pattern=None,
          starts: int | None = None, progress: Callable[[str], None] | None = None,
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
    starts : random starts per class (default: by size).

    Returns
    -------
    SolveResult : "no design" is a status, not an exception.

    Raises
    ------
    InputError : a parameter out of range (named in the message and in ``e.params``).

    Examples
    --------
    >>> r = solve(2, 5)
    >>> r.status, r.verified, r.fault_tolerance >= 1
    ('solved', True, True)
    """
    t0 = time.monotonic()
    say = progress or (lambda s: None)
    spec = as_problem(problem, m, faults=faults, margin=margin, radius_min=radius_min, radius_max=radius_max,
                      tension_min=tension_min, tension_max=tension_max, routing=routing, seed=seed,
                      time_limit=time_limit)
    n, m, faults, seed = spec.n, spec.m, spec.faults, spec.seed
    check_choice("criterion", criterion, CRITERIA)
    if starts is not None:
        starts = check_whole("starts", starts, 1)
    limits, mask, mask_text, delta = spec.limits, spec.mask, spec.routing, spec.delta
    pat_in = _pattern_arg(pattern, n, m)
    deadline = None if spec.time_limit is None else t0 + spec.time_limit
    if starts is None:
        starts = 4 if n * m <= 40 else (3 if n * m <= 80 else 2)

    def remaining():
        return None if deadline is None else max(0.05, deadline - time.monotonic())

    common = dict(margin=delta, radius_max=limits.radius_max, radius_min=limits.radius_min, routing=mask,
                  limits=limits, faults=faults, objective="capacity", seed=seed)

    # ---------------- 1. patterns
    candidates: list[dict] = []
    method = "patterns"
    search_note = ""
    if pat_in is not None:
        method = "given"
        candidates = [pat_in]
        search_note = f"pattern given: {len(pat_in)} minor sign(s)"
    elif comb(m, n) > SEARCH_MAX_MINORS:
        method = "direct"
        search_note = (f"{comb(m, n)} minors: too many to enumerate the classes, so the matrix was optimised "
                       f"directly from {starts} seeded start(s) (no fixed pattern; signs re-read at every step)")
    else:
        try:
            from synth.search.enumerate import enumerate_patterns
        except ImportError:      # pragma: no cover - the search module ships with synth
            enumerate_patterns = None
        drop = ()
        if criterion == "paper" and (n, m, faults) == (3, 7, 1):
            from synth.criteria.named import PAPER_DROPPED_3_7
            drop = PAPER_DROPPED_3_7
        if enumerate_patterns is None:
            method = "direct"
            search_note = "pattern search unavailable: optimised directly from seeded starts"
        else:
            say(f"searching sign patterns ({criterion} criterion)")
            budget = SEARCH_TIME if deadline is None else max(0.5, min(SEARCH_TIME, 0.3 * remaining()))
            ps = enumerate_patterns(n, m, faults, criterion=criterion, drop=drop, time_limit=budget, keep=0)
            dropped = (f", the paper's disregarded minors {' '.join('D' + d for d in drop)} dropped" if drop else "")
            search_note = (f"{criterion} criterion{dropped}: {ps.count} labelled pattern(s) in {ps.classes} class(es)"
                           + ("" if ps.complete else " found before the search stopped (incomplete)"))
            reps = [_normalise_sign(dict(p)) for p in ps.representatives]
            if not reps:
                if ps.complete:
                    if criterion == "paper":
                        msg = (f"the paper's criterion accepts no sign pattern for {n} joints, {m} tendons, "
                               f"{faults} fault(s) (it is only sufficient): try --criterion exact")
                    else:
                        msg = (f"no {n}×{m} structure matrix is {faults}-fault tolerant: the exhaustive search "
                               f"found no pattern (add tendons or lower --faults)")
                    return _empty("no_pattern", n, m, faults, criterion, "patterns", search_note, limits, delta,
                                  mask_text, seed, t0, msg)
                method = "direct"
                search_note += "; none found in time, so optimised directly from seeded starts"
            elif len(reps) > MAX_CLASSES:
                method = "direct"
                search_note += f"; more than {MAX_CLASSES} classes, so optimised directly from seeded starts"
            else:
                candidates = reps

    # ---------------- 2. realise
    tried: list[ClassTried] = []
    best: tuple[float, Realisation, dict] | None = None
    if method == "direct":
        say(f"optimising the fault-tolerant capacity directly ({starts} start(s))")
        t1 = time.monotonic()
        r = realise({}, n, m, starts=starts, time_limit=remaining(), progress=say, **common)
        tried.append(ClassTried(1, "", 0, r.status, r.fault_tolerant_capacity, r.minor_margin,
                                time.monotonic() - t1))
        if r.ok and r.fault_tolerant_capacity is not None and r.fault_tolerant_capacity > 0:
            best = (r.fault_tolerant_capacity, r, {})
        last_msg = r.message
    else:
        screen = len(candidates) > SCREEN_ABOVE
        last_msg = ""
        rows: dict[int, ClassTried] = {}
        results: dict[int, Realisation] = {}
        # every class's starts at once, already with the pattern's signs (batched Gauss-Newton, no LP)
        k0 = SCREEN_STARTS + max(REFINE_STARTS - 1, WINNER_STARTS) if screen else starts
        inits = feasible_starts(candidates, n, m, starts=k0, margin=delta, radius_max=limits.radius_max,
                                radius_min=limits.radius_min, routing=mask, seed=seed)
        for i, p in enumerate(candidates):
            if deadline is not None and time.monotonic() > deadline and results:
                break
            t1 = time.monotonic()
            left = remaining()
            tl = None if left is None else left / max(1, len(candidates) - i + (SCREEN_KEEP if screen else 0))
            if screen:      # successive halving: short runs for every class, then the best few in full
                r = realise(p, n, m, starts=SCREEN_STARTS, initial=inits[i][:SCREEN_STARTS] or None, max_iter=SCREEN_ITERS,
                            sqp_iters=SCREEN_SQP_ITERS, sqp_rounds=1, screen=True, time_limit=tl, **common)
            else:
                r = realise(p, n, m, starts=starts, initial=inits[i] or None, time_limit=tl, **common)
            name = _named(p, n, m)
            rows[i] = ClassTried(i + 1, name, len(p), r.status, None if screen else r.fault_tolerant_capacity,
                                 r.minor_margin, time.monotonic() - t1, r.fault_tolerant_capacity if screen else None)
            say(f"class {i + 1}/{len(candidates)}{' ' + name if name else ''}: {r.status}"
                + (f", fault-tolerant capacity {r.fault_tolerant_capacity:.4g}"
                   if r.fault_tolerant_capacity is not None else "")
                + (" (screening run)" if screen else ""))
            last_msg = r.message
            if r.status in ("realised", "screened") and r.fault_tolerant_capacity is not None:
                results[i] = r
        if screen and results:
            # second round: the SCREEN_KEEP2 best continue their short run from its matrix (a fresh
            # quasi-Newton model, so another SCREEN_SQP_ITERS iterations) before the final cut
            for i in sorted(results, key=lambda i: -results[i].fault_tolerant_capacity)[:SCREEN_KEEP2]:
                if deadline is not None and time.monotonic() > deadline:
                    break
                t1 = time.monotonic()
                r = realise(candidates[i], n, m, starts=1, initial=results[i].matrix_float(), max_iter=SCREEN_ITERS,
                            sqp_iters=SCREEN_SQP_ITERS, sqp_rounds=1, screen=True, time_limit=remaining(), **common)
                old = rows[i]
                if r.status == "screened" and r.fault_tolerant_capacity > results[i].fault_tolerant_capacity:
                    results[i] = r
                rows[i] = ClassTried(old.index, old.name, old.minors, old.status, None, old.minor_margin,
                                     old.seconds + time.monotonic() - t1, results[i].fault_tolerant_capacity)
            top = sorted(results, key=lambda i: -results[i].fault_tolerant_capacity)[:SCREEN_KEEP]
            for rank, i in enumerate(top):
                if deadline is not None and time.monotonic() > deadline and any(r.ok for r in results.values()):
                    break
                t1 = time.monotonic()
                left = remaining()
                tl = None if left is None else left / max(1, len(top) - rank)
                extra = [x for x in inits[i][SCREEN_STARTS:REFINE_STARTS - 1 + SCREEN_STARTS]]
                r = realise(candidates[i], n, m, starts=REFINE_STARTS, time_limit=tl,
                            initial=[results[i].matrix_float()] + extra, **common)
                old = rows[i]
                last_msg = r.message
                if r.ok:
                    results[i] = r
                else:
                    del results[i]
                rows[i] = ClassTried(old.index, old.name, old.minors, r.status, r.fault_tolerant_capacity,
                                     r.minor_margin, old.seconds + time.monotonic() - t1, old.screen_capacity,
                                     refined=True)
                say(f"class {i + 1} refined: {r.status}"
                    + (f", fault-tolerant capacity {r.fault_tolerant_capacity:.4g}" if r.ok else ""))
        done = [i for i, r in results.items() if r.ok]
        if screen and done and WINNER_STARTS and (deadline is None or time.monotonic() < deadline):
            # the best class again from new starts: a class can have more than one local optimum
            i = max(done, key=lambda j: results[j].fault_tolerant_capacity)
            new = inits[i][SCREEN_STARTS:SCREEN_STARTS + WINNER_STARTS]
            if new:
                t1 = time.monotonic()
                r = realise(candidates[i], n, m, starts=len(new), initial=new, time_limit=remaining(), **common)
                old = rows[i]
                if r.ok and r.fault_tolerant_capacity > results[i].fault_tolerant_capacity:
                    results[i] = r
                rr = results[i]
                rows[i] = ClassTried(old.index, old.name, old.minors, rr.status, rr.fault_tolerant_capacity,
                                     rr.minor_margin, old.seconds + time.monotonic() - t1, old.screen_capacity,
                                     refined=True)
                say(f"class {i + 1} from {len(new)} new start(s): fault-tolerant capacity "
                    f"{rr.fault_tolerant_capacity:.4g}")
        tried = [rows[i] for i in sorted(rows)]
        for i, r in results.items():
            if r.ok and (best is None or r.fault_tolerant_capacity > best[0]):
                best = (r.fault_tolerant_capacity, r, candidates[i])
        if screen:
            k = min(starts, REFINE_STARTS)
            search_note += (f"; every class screened by {SCREEN_STARTS} short float run(s) (the best {SCREEN_KEEP2} "
                            f"twice), the best {SCREEN_KEEP} optimised in full from their screening matrix"
                            + (f" and {k - 1} new start(s)" if k > 1 else "")
                            + (f", the best class again from {WINNER_STARTS} new start(s)" if WINNER_STARTS else ""))

    if best is None:
        msg = ("no matrix found: " + last_msg) if last_msg else "no matrix found"
        if method == "given" and tried and tried[0].status == "not_chirotope":
            msg = last_msg
        return _empty("not_realised", n, m, faults, criterion, method, search_note, limits, delta, mask_text,
                      seed, t0, msg, classes=tuple(tried), pattern=candidates[0] if method == "given" else {})

    # ---------------- 3. verify independently
    _, r, p = best
    return _verified_result(r, p, n, m, faults, criterion, method, search_note, limits, delta, mask_text, seed,
                            t0, tuple(tried), say)


def _verified_result(r: Realisation, p: dict, n, m, faults, criterion, method, search_note, limits, delta,
                     mask_text, seed, t0, tried, say) -> SolveResult:
    from synth.analysis.analyse import analyse
    from synth.verify.checks import verify_fault_tolerance, verify_signs

    say("verifying exactly")
    B = [list(row) for row in r.matrix]
    a = analyse(Design(matrix=r.matrix, faults=faults, limits=limits), faults=faults)
    checks: list[str] = []
    problems: list[str] = []
    v = verify_fault_tolerance(B, a.fault_tolerance, list(a.fatal_failures[:1]) or None)
    checks += v.checked
    problems += v.problems
    if p:
        vs = verify_signs(B, p)
        checks += vs.checked
        problems += vs.problems
    if a.fault_tolerance < faults:
        problems.append(f"the design is only {a.fault_tolerance}-fault tolerant, {faults} asked")
    mask_ok = True
    if mask_text is not None:
        mk = [list(row) for row in mask_text.split(";")]
        for i in range(n):
            for j in range(m):
                q, ch = r.matrix[i][j], mk[i][j]
                if (ch == "0" and q != 0) or (ch == "+" and q <= 0) or (ch == "-" and q >= 0):
                    mask_ok = False
        (checks if mask_ok else problems).append("routing mask " + ("respected exactly" if mask_ok else "violated"))
    rmax = X.to_fraction(limits.radius_max)
    rmin = X.to_fraction(limits.radius_min)
    lim_ok = all(abs(q) <= rmax and (q == 0 or abs(q) >= rmin) for row in r.matrix for q in row)
    (checks if lim_ok else problems).append(
        f"radius limits {limits.radius_min:g} <= |b_ij| <= {limits.radius_max:g} " + ("hold exactly" if lim_ok else "violated"))
    verified = not problems
    if criterion == "paper" and method == "patterns" and not a.paper_criterion.passes:
        problems.append("the design does not pass the paper's criterion")
        verified = False
    msg = (f"{n} joints, {m} tendons: survives any {a.fault_tolerance} broken tendon(s); fault-tolerant capacity "
           f"{a.fault_tolerant_capacity:.4g} after any {faults}" if verified else "verification failed: "
           + "; ".join(problems))
    pos_margin = r.minor_margin
    return SolveResult(
        status="solved" if verified else "not_realised", dof=n, tendons=m, faults=faults, criterion=criterion,
        method=method, pattern=dict(p), matrix=r.matrix, minor_signs=a.minor_signs, minor_margin=pos_margin,
        fault_tolerance=a.fault_tolerance, capacity_radius=a.capacity_radius,
        fault_tolerant_capacity=a.fault_tolerant_capacity, worst_failure=tuple(a.capacity.worst_failure),
        verified=verified, checks=tuple(checks + [f"PROBLEM: {x}" for x in problems]),
        named_patterns=a.named_patterns, classes=tried, search=search_note, limits=limits, margin=delta,
        routing=mask_text, seed=seed, seconds=time.monotonic() - t0, message=msg,
        paper_criterion=a.paper_criterion.passes)


def _empty(status, n, m, faults, criterion, method, search_note, limits, delta, mask_text, seed, t0, msg,
           classes=(), pattern=None) -> SolveResult:
    return SolveResult(status=status, dof=n, tendons=m, faults=faults, criterion=criterion, method=method,
                       pattern=dict(pattern or {}), matrix=None, minor_signs={}, minor_margin=None,
                       fault_tolerance=None, capacity_radius=None, fault_tolerant_capacity=None, worst_failure=(),
                       verified=False, checks=(), named_patterns={}, classes=tuple(classes), search=search_note,
                       limits=limits, margin=delta, routing=mask_text, seed=seed, seconds=time.monotonic() - t0,
                       message=msg)


# ------------------------------------------------------------------ text
def solve_text(r: SolveResult, written: str | None = None) -> str:
    """The report ``synth solve`` prints: verdict first, then the matrix and figures."""
    n, m = r.dof, r.tendons
    L = []
    row = lambda k, v: L.append(f"  {k:<17} {v}")  # noqa: E731
    if r.matrix is None:
        L.append(f"synth solve: {n} joints, {m} tendons, {r.faults} fault(s): NO DESIGN")
        row("reason", r.message)
        row("patterns", r.search)
        if r.classes:
            _class_table(r, L)
        return "\n".join(L)
    head = (f"{n} joints, {m} tendons: survives any {r.fault_tolerance} broken tendon"
            f"{'s' if r.fault_tolerance != 1 else ''}")
    L.append(head + ("   [verified exactly]" if r.verified else "   [NOT VERIFIED]"))
    row("criterion", r.criterion + ("" if r.method != "direct" else " (not used: direct optimisation)"))
    row("patterns", r.search)
    if r.pattern:
        sg = {1: "+", -1: "-"}
        name = _named(r.pattern, n, m)
        items = [f"D{label(S, m)}{sg[s]}" for S, s in sorted(r.pattern.items())]
        shown = " ".join(items[:12]) + (f" … ({len(items)} minors)" if len(items) > 12 else "")
        row("pattern", (name + "  " if name else "") + shown)
    named = [f"{k} {v}" for k, v in r.named_patterns.items()]
    if named:
        row("paper patterns", "   ".join(named))
    L.append("  structure matrix (rows: joints, columns: tendons)")
    cells = [[_short(q) for q in rw] for rw in r.matrix]
    w = max(len(c) for rw in cells for c in rw)
    for rw in cells:
        L.append("      [ " + "  ".join(c.rjust(w) for c in rw) + " ]")
    if any(c.endswith("…") for rw in cells for c in rw):
        L.append(f"      (… : shown to {SHOWN_DIGITS} digits; -o and --json give every entry exactly)")
    lim = r.limits
    if r.pattern:
        row("minor margin", f"{r.minor_margin:.4g}  (smallest |D_S| over the pattern's minors; asked >= {r.margin:.4g})")
    else:
        row("minor margin", f"{r.minor_margin:.4g}  (smallest |D_S| over all minors; reported, NOT imposed: "
                            f"direct optimisation fixes no signs, so --margin {r.margin:.4g} is not a constraint"
                            + ("; this design is below it" if r.minor_margin < r.margin else "") + ")")
    row("capacity", f"radius {r.capacity_radius:.4g} with tensions in [{lim.tension_min:g}, {lim.tension_max:g}]")
    wf = r.worst_failure
    row("", f"after any {r.faults} failure(s): {r.fault_tolerant_capacity:.4g}"
        + (f"  (worst: tendon(s) {','.join(str(i + 1) for i in wf)} broken)" if wf else ""))
    row("limits", f"|b_ij| <= {lim.radius_max:g}" + (f", nonzero |b_ij| >= {lim.radius_min:g}" if lim.radius_min else "")
        + (f", routing {r.routing}" if r.routing else ""))
    row("verified", "; ".join(c for c in r.checks))
    if len(r.classes) > 1:
        _class_table(r, L)
    if written:
        row("written", f"{written}  (read it back with: synth check {written})")
    row("time", f"{r.seconds:.2f} s (seed {r.seed})")
    return "\n".join(L)


def _class_table(r: SolveResult, L: list) -> None:
    screened = any(c.screen_capacity is not None for c in r.classes)
    L.append(f"  classes tried      {'#':>3}  {'pattern':<8} {'minors':>6}  {'status':<13} "
             + (f"{'screening':>9}  " if screened else "") + f"{'FT capacity':>11}  {'margin':>8}  {'time':>6}")
    best = max((c.fault_tolerant_capacity for c in r.classes if c.fault_tolerant_capacity is not None), default=None)
    for c in r.classes:
        cap = "" if c.fault_tolerant_capacity is None else f"{c.fault_tolerant_capacity:.4g}"
        mg = "" if c.minor_margin is None else f"{c.minor_margin:.3g}"
        mark = "  <- best" if best is not None and c.fault_tolerant_capacity == best else ""
        sc = "" if c.screen_capacity is None else f"{c.screen_capacity:.4g}"
        if screened and not c.refined:
            cap = ""       # only screened: its short-run figure is in the screening column
        L.append(f"                     {c.index:>3}  {c.name or '-':<8} {c.minors:>6}  {c.status:<13} "
                 + (f"{sc:>9}  " if screened else "") + f"{cap:>11}  {mg:>8}  {c.seconds:>5.2f}s{mark}")


#: Significant digits of a matrix entry in the printed report (the design file and --json keep all).
SHOWN_DIGITS = 8


def _short(q: Fraction) -> str:
    """An entry as printed: exact when short, else SHOWN_DIGITS significant digits and "…"."""
    f = float(q)
    if Fraction(repr(f)) == q:
        s = repr(f)
        s = s[:-2] if s.endswith(".0") else s
    else:
        s = X.fmt(q)
    if len(s.lstrip("-").replace(".", "").lstrip("0")) > SHOWN_DIGITS:
        return f"{f:.{SHOWN_DIGITS}g}…"
    return s
