""":func:`realise`: a short driver over the realiser's stages.

parse (:mod:`~synth.realise.setup`) → chirotope check → starts and improvement, per start
(:mod:`~synth.realise.starts`, :mod:`~synth.realise.slp`, :mod:`~synth.realise.sqp`) → final
polish → rounding (:mod:`~synth.realise.rounding`) → exact verification and figures.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial
from typing import Callable

import numpy as np

from synth.analysis.capacity import capacity_profile
from synth.numfmt import fmt_down
from synth.problem.spec import ProblemSpec, as_problem
from synth.realise.differentials import minors_and_grads
from synth.realise.facets import fault_tolerant_capacity_fast
from synth.realise.objective import capacity_rows, reach_rows, sign_rows, worst_minor
from synth.realise.result import Realisation
from synth.realise.rounding import round_design
from synth.realise.setup import Setup, parse
from synth.realise.slp import feasibility, slp
from synth.realise.sqp import polisher
from synth.realise.starts import start_points
from synth.settings import RealiseSettings
from synth.signs.chirotope import grassmann_plucker_violation
from synth.signs.combinatorics import minor_index
from synth.signs.minors import compute_minors
from synth.status import Status
from synth.tolerances import FEAS_SLACK, MARGIN_KEEP, MARGIN_REACHED
from synth.verify.checks import Verification, verify_signs


def realise(pattern, problem: ProblemSpec | int, m: int | None = None, *, objective: str = "capacity",
            torque_box=None, starts: int = 8, initial=None, screen: bool = False,
            settings: RealiseSettings | None = None, progress: Callable[[str], None] | None = None,
            **problem_fields) -> Realisation:
    """Find a structure matrix with the given minor signs, margins and limits.

    Parameters
    ----------
    pattern : dict mapping sorted 0-based column tuples to ±1 (some or all
        n×n minors), or None/{} for no sign constraint (then the matrix is
        optimised for ``objective`` alone, with its sign pattern re-read at
        every step).
    problem : a :class:`synth.ProblemSpec` — its margin δ (smallest |D_S| on the
        pattern's minors, default 1 % of r_max^n), radius limits (|b_ij| ≤ r_max,
        nonzero entries |b_ij| ≥ r_min), tension limits (for the capacity),
        faults (failures for the fault-tolerant capacity), routing mask, seed and
        time limit (the best verified result so far is returned) — or the number
        of joints n, with ``m`` and those fields given as keywords
        (``problem_fields``: ``margin``, ``radius_max``, ``radius_min``, ``limits``,
        ``tension_min``, ``tension_max``, ``faults``, ``routing``, ``seed``, ``time_limit``).
    objective : ``"capacity"`` (maximise the fault-tolerant capacity keeping
        the pattern with margin δ), ``"margin"`` (maximise the minor margin),
        ``"torque_box"`` (maximise the scale of the box |τ_i| ≤ s·torque_box_i).
    starts : starts that must reach the pattern's signs (reproducible for a seed).
    initial : optional float matrix (or several, shape (k, n, m)) to start from, tried first.
    screen : a screening run: stop after the starts, without the final polish, rounding or exact
        check; status ``"screened"`` with the best float matrix in ``float_matrix`` and its float
        figures (a ranking, not a design).
    settings : :class:`synth.settings.RealiseSettings` (iterations, trust region, polish,
        rounding, start strategies, LP backend).

    Returns
    -------
    Realisation : never raises for an unrealisable pattern: that is a status.

    Raises
    ------
    InputError : a parameter out of range (named in the message and in ``e.params``).

    Examples
    --------
    >>> from synth.criteria.named import NAMED_PATTERNS
    >>> r = realise(NAMED_PATTERNS["(10)"][2], 2, 5, starts=2)
    >>> print(r.status, r.verification.ok)
    realised True
    """
    t0 = time.monotonic()
    spec = as_problem(problem, m, **problem_fields)
    setup = parse(pattern, spec, objective=objective, box=torque_box, starts=starts, initial=initial,
                  settings=settings or RealiseSettings(), progress=progress, t0=t0)
    impossible = chirotope_check(setup)
    if impossible is not None:
        return impossible
    found = run_starts(setup)
    if found.x is None:
        return not_found(setup, found)
    if screen:
        return screened(setup, found)
    final_polish(setup, found)
    chosen = round_design(setup, found.x, found.score)
    if chosen is None:
        return result(setup, Status.NOT_REALISED, found,
                      message="the optimised matrix could not be rounded without losing the pattern or the margin")
    return verified(setup, chosen, found)


# ------------------------------------------------------------------ stages
@dataclass
class Found:
    """What the starts found: the best (score, x) so far, and the work done."""

    score: float = -np.inf
    x: np.ndarray | None = None
    tried: int = 0
    iterations: int = 0
    phase1_best: float = -np.inf

    def offer(self, score: float, x: np.ndarray) -> None:
        if self.x is None or score > self.score:
            self.score, self.x = score, x


def result(setup: Setup, status: Status, found: Found | None = None, **kw) -> Realisation:
    """A :class:`Realisation` of ``setup`` (figures None unless given)."""
    spec = setup.spec
    base = dict(status=status, dof=spec.n, tendons=spec.m, pattern=setup.pattern, matrix=None,
                minor_margin=None, capacity_radius=None, fault_tolerant_capacity=None, torque_box_scale=None,
                objective=setup.objective, faults=spec.faults, limits=spec.limits, seed=spec.seed,
                starts_tried=0 if found is None else found.tried,
                iterations=0 if found is None else found.iterations,
                seconds=time.monotonic() - setup.t0, message="")
    base.update(kw)
    return Realisation(**base)


def chirotope_check(setup: Setup) -> Realisation | None:
    """A ``not_chirotope`` result when the pattern violates a Grassmann–Plücker relation, else None."""
    gp = grassmann_plucker_violation(setup.pattern, setup.n, setup.m) if setup.pattern else None
    if gp is None:
        return None
    A, a, b, c, d = gp
    Al = [i + 1 for i in A]
    return result(setup, Status.NOT_CHIROTOPE, gp_violation=gp,
                  message=f"not a chirotope: the Grassmann–Plücker relation for A={Al}, "
                          f"(a,b,c,d)=({a + 1},{b + 1},{c + 1},{d + 1}) has three terms of one sign, "
                          "so no real matrix has this sign pattern")


def run_starts(setup: Setup) -> Found:
    """Draw starts until ``setup.starts`` of them reach the pattern's signs (at most
    ``StartSettings.tries`` times as many), improve each, keep the best."""
    found = Found()
    successes = 0
    points = start_points(setup)
    for k in range(setup.settings.starts.tries * setup.starts):
        if successes >= setup.starts:
            break
        if setup.out_of_time() and (found.x is not None or k > 0):
            break
        found.tried += 1
        x = next(points)
        if len(setup.sets):
            x, t, it = reach_signs(setup, x, found)
            found.phase1_best = max(found.phase1_best, t)
            setup.say(f"start {k + 1}: minor margin {t * setup.R ** setup.n:.4g} after {it} LP(s)")
            if t < setup.delta * (1 + MARGIN_REACHED):
                continue
        successes += 1
        if setup.objective == "margin":
            score = sign_rows(setup, x, False)[0].min() if len(setup.sets) else 0.0
        else:
            x, score = improve(setup, x, found, k)
        found.offer(score, x)
        if not len(setup.sets) and setup.objective == "margin":
            break
    return found


def reach_signs(setup: Setup, x: np.ndarray, found: Found):
    """Phase 1: the pattern's signs with margin (the exact-penalty SLP, then max-min when short).

    Returns (x, worst signed minor, LPs of the last step)."""
    s, delta = setup.settings, setup.delta
    target = delta * s.feasibility_target + FEAS_SLACK
    stop = None if setup.objective == "margin" else target
    rows = partial(sign_rows, setup)
    x, t, it = feasibility(x, rows, setup.bounds, target, lp=setup.lp, tr=s.trust, max_iter=s.max_iter,
                           deadline=setup.deadline)
    found.iterations += it
    if t < delta * s.feasibility_target or setup.objective == "margin":
        x, t, it = slp(x, rows, None, setup.bounds, lp=setup.lp, tr=s.trust, max_iter=s.max_iter, stop_at=stop,
                       deadline=setup.deadline)
        found.iterations += it
    return x, t, it


def improve(setup: Setup, x: np.ndarray, found: Found, k: int):
    """Phase 2, keeping the signs: reach f-fault tolerance (surrogate), maximise the fault-tolerant
    capacity (SLP; with every sign fixed straight to the SQP), polish the start (SQP).

    Returns (x, score)."""
    s, delta, n, m = setup.settings, setup.delta, setup.n, setup.m
    kw = dict(lp=setup.lp, tr=s.trust, max_iter=s.max_iter, deadline=setup.deadline)
    con = None
    if len(setup.sets):
        con = partial(sign_rows, setup, shift=delta * s.keep_shift)
        if (con(x, False)[0] < 0).any():
            # step back inside the strict margin region is not needed; tolerate the phase-1 point
            con = partial(sign_rows, setup, shift=delta)
    if setup.fac.evaluate(x.reshape(n, m))[0].min() <= s.reach_ft:
        # not yet f-fault tolerant: with t_min = 0 a facet with no tendon left on its far
        # side has value 0 and no gradient; a positive t_min makes the far-side tendons
        # count (value < 0, slope towards crossing) and only lowers every value.
        x, _, it = slp(x, partial(reach_rows, setup), con, setup.bounds, stop_at=s.reach_ratio, **kw)
        found.iterations += it
    if setup.full_pattern:
        # every minor's sign is fixed, so every tendon's side of every facet is too and the
        # facet rows are smooth on the whole feasible set: go straight to the SQP
        score, it = float(setup.fac.evaluate(x.reshape(n, m))[0].min()), 0
    else:
        x, score, it = slp(x, partial(capacity_rows, setup), con, setup.bounds, stop_at=None, **kw)
        found.iterations += it
    if setup.full_pattern and s.polish.iters and not setup.out_of_time():
        xq, sq, nq = polisher(s.polish.method)(
            x, setup.fac, setup.sets, setup.sig, delta * s.keep_shift, delta * s.accept_shift, setup.bounds, n, m,
            rounds=s.polish.rounds, max_iter=s.polish.iters, settings=s.polish, split_extra=s.trust.split_extra,
            all_rows=setup.full_pattern, **_deadline_kw(s.polish.method, setup.deadline))
        found.iterations += nq
        it += nq
        if sq > score:
            x, score = xq, sq
    setup.say(f"start {k + 1}: {'fault-tolerant capacity' if setup.box is None else 'torque-box scale'} "
              f"{score * setup.R * setup.limits.tension_max:.4g} after {it} LP(s)")
    return x, score


def not_found(setup: Setup, found: Found) -> Realisation:
    """No start reached the pattern's signs with margin δ."""
    msg = (f"no matrix found with the pattern's {len(setup.pattern)} minor signs at margin δ = {setup.spec.delta:.4g} "
           f"within |b_ij| <= {setup.R:g}" + (" and the routing mask" if setup.mask is not None else "")
           + f" from {found.tried} start(s); best worst signed minor {found.phase1_best * setup.R ** setup.n:.4g}")
    if setup.out_of_time():
        msg += " (time limit reached)"
    return result(setup, Status.NOT_REALISED, found, message=msg)


def screened(setup: Setup, found: Found) -> Realisation:
    """A screening run's result: the best float matrix and its float figures (a ranking)."""
    xb = found.x.reshape(setup.n, setup.m)
    msets = setup.sets if len(setup.sets) else minor_index(setup.n, setup.m).sets
    mg = worst_minor(setup, xb, msets)
    return result(setup, Status.SCREENED, found, float_matrix=xb * setup.R, minor_margin=mg * setup.R ** setup.n,
                  fault_tolerant_capacity=(float(found.score) * setup.R * setup.limits.tension_max
                                           if setup.objective == "capacity" else None),
                  message=f"screening run: float matrix, not rounded or checked exactly, after {found.iterations} "
                          f"iteration(s)")


def _deadline_kw(method, deadline) -> dict:
    """``deadline=`` for the built-in SLSQP polish (it stops between and inside its runs past it; a
    user's polish function keeps its own signature)."""
    from synth.realise.sqp import sqp_polish

    return {"deadline": deadline} if deadline is not None and polisher(method) is sqp_polish else {}


def final_polish(setup: Setup, found: Found) -> None:
    """Polish the winner to convergence (so that rounding, not the optimiser, sets the last digits),
    unless its start was polished to convergence already. Updates ``found``."""
    s, delta, n, m = setup.settings, setup.delta, setup.n, setup.m
    p = s.polish
    if not (setup.objective != "margin" and s.max_iter >= p.final_after_iter
            and (not setup.full_pattern or 0 < p.iters < p.converged_iters) and not setup.out_of_time()):
        return
    p_sets, p_sig, floor_margin = setup.sets, setup.sig, None
    if not len(setup.sets):
        # no pattern (direct mode): the polish keeps the winner's signs on the minors near the
        # margin (all 11 440 at (7,16) would swamp SLSQP), and is refused if any other minor
        # falls below the margin the winner had
        all_sets = minor_index(n, m).sets
        D0 = minors_and_grads(found.x.reshape(n, m), all_sets, grads=False)[0]
        near = np.flatnonzero(np.abs(D0) < p.near * delta)
        p_sets, p_sig = all_sets[near], np.sign(D0[near])
        floor_margin = min(float(np.abs(D0).min()), delta)
    xq, sq, nq = polisher(p.method)(
        found.x, setup.fac, p_sets, p_sig, delta * s.keep_shift, delta * s.accept_shift, setup.bounds, n, m,
        rounds=p.final_rounds, max_iter=p.final_iters, settings=p, split_extra=s.trust.split_extra,
        all_rows=setup.full_pattern, **_deadline_kw(p.method, setup.deadline))
    found.iterations += nq
    if floor_margin is not None and sq > found.score:
        if worst_minor(setup, np.asarray(xq), all_sets) < floor_margin * (1 - MARGIN_KEEP):
            sq = -np.inf          # it bought capacity by letting a minor collapse: keep the winner
    if sq > found.score:
        found.score, found.x = sq, xq


def verified(setup: Setup, chosen, found: Found) -> Realisation:
    """Check the rounded matrix's signs exactly and report its exact figures."""
    pat, lim = setup.pattern, setup.limits
    ver = verify_signs([list(r) for r in chosen], pat) if pat else Verification(True, ("no signs asked",))
    if not ver.ok:
        return result(setup, Status.NOT_REALISED, found, verification=ver,
                      message="rounded matrix failed the exact sign check: " + "; ".join(ver.problems))
    Bx = [list(r) for r in chosen]
    Bf = np.array([[float(q) for q in r] for r in chosen])
    mn = compute_minors(Bx, Bf)
    if pat:
        pos = [mn.index.position(S) for S in pat]
        margin_val = float(np.abs(mn.values[pos]).min())
    else:
        margin_val = float(np.abs(mn.values).min())
    cap = capacity_profile(Bf, lim.tension_min, lim.tension_max, setup.faults, mn.values, mn.signs)
    boxscale = None
    if setup.box is not None:
        boxscale = fault_tolerant_capacity_fast(Bf, setup.faults, lim.tension_min, lim.tension_max, setup.box)
    msg = (f"realised with minor margin {fmt_down(margin_val)} (asked {setup.spec.delta:.4g}); "
           f"fault-tolerant capacity {fmt_down(cap.fault_tolerant_capacity)} after {found.iterations} LP(s), "
           f"{found.tried} start(s)")
    return result(setup, Status.REALISED, found, matrix=chosen, minor_margin=margin_val,
                  capacity_radius=cap.capacity_radius, fault_tolerant_capacity=cap.fault_tolerant_capacity,
                  torque_box_scale=boxscale, verification=ver, message=msg)
