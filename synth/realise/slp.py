"""Trust-region sequential linear programming: the realiser's first-order steps.

Around the current matrix each row (a signed minor, a facet support value) is linearised by its
gradient; an LP (:mod:`synth.realise.lp`) picks the step within a box of radius ρ; the step is
accepted only if the *true* objective improves by a fair share of the predicted gain, and ρ
grows or shrinks with that ratio (:func:`next_radius`, settings :class:`synth.settings.TrustRegion`).

- :func:`feasibility`: the exact penalty Σ_k min(σ_k D_k, cap) — every wrong sign counts;
- :func:`slp`: max min_k obj_k(x) subject to con_k(x) >= 0.

Row functions have the shape ``rows(x, want_grad=True) -> (values, grad)`` where
``grad(indices)`` gives the gradient rows (``None``: all of them).
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from synth.realise.bounds import Bounds
from synth.settings import TrustRegion
from synth.tolerances import PRED_TOL, STALL_FLOOR


def next_radius(tr: TrustRegion, rho: float, ratio: float, step: float, accepted: bool,
                feasible: bool = True) -> float:
    """The trust radius after a step of largest entry change ``step`` and true/predicted ``ratio``."""
    if not accepted:
        return rho * (tr.shrink_reject if feasible else tr.shrink_fail)
    if ratio >= tr.eta_grow and step >= tr.edge * rho:
        return min(rho * tr.grow, tr.rho_max)
    if ratio < tr.eta_poor:
        return rho * tr.shrink_poor
    return rho


def feasibility(x: np.ndarray, rows: Callable, bounds: Bounds, cap: float, *, lp, tr: TrustRegion,
                max_iter: int, deadline: float | None):
    """Trust-region SLP on the exact penalty Σ_k min(σ_k D_k, cap): every wrong sign counts.

    Better than max-min from a random start, where half the signs are wrong and only the worst
    one would move. Stops when every σD ≥ cap, or when the merit stalls (a new start is then
    cheaper). Returns (x, worst σD, iterations).
    """
    def merit(v):
        return float(np.minimum(v, cap).sum())

    rho = tr.rho_start
    v, grad = rows(x)
    f = merit(v)
    it = 0
    hist = [f]
    while it < max_iter and rho > tr.rho_min and v.min() < cap:
        if deadline is not None and time.monotonic() > deadline:
            break
        if len(hist) > tr.feas_stall and hist[-1] - hist[-1 - tr.feas_stall] < tr.feas_stall_gain * cap * len(v):
            break      # stuck at a point where the wrong signs cannot be moved: a new start is cheaper
        it += 1
        hist.append(f)
        L, U = bounds.box(x, rho)
        G = grad(None)
        sol = lp.penalty(G, v, np.full(len(v), cap), L, U)
        if sol is None:
            rho *= tr.shrink_fail
            continue
        d, pred, real = _gain(sol, f)
        if not real:
            break
        xn = np.clip(x + d, bounds.lo, bounds.hi)
        vn, gn = rows(xn)
        fn = merit(vn)
        ratio = (fn - f) / pred
        accepted = ratio >= tr.eta_accept
        if accepted:
            x, v, grad, f = xn, vn, gn, fn
        rho = next_radius(tr, rho, ratio, np.abs(d).max(), accepted)
    return x, float(v.min()), it


def _gain(sol, f: float):
    """(Δ, predicted gain, whether the gain is more than noise) of an LP answer ``sol`` = (Δ, value)."""
    d, val = sol
    pred = val - f
    return d, pred, pred > PRED_TOL * max(1.0, abs(f))


def lowest(vals: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k smallest finite values (all when fewer)."""
    idx = np.flatnonzero(np.isfinite(vals))
    if len(idx) <= k:
        return idx
    return idx[np.argpartition(vals[idx], k - 1)[:k]]


def select_rows(vals: np.ndarray, G: np.ndarray, width: np.ndarray, cap: int, mode: str) -> np.ndarray:
    """Rows that can matter inside the box (width = per-entry max |Δ|), lowest first, at most ``cap``.

    ``mode="obj"``: rows whose lower estimate can reach the smallest upper estimate (they may
    be the minimum somewhere in the box); ``"con"``: constraint rows that may turn negative.
    """
    spread = np.abs(G) @ width
    if mode == "obj":
        lower, upper = vals - spread, vals + spread
        cand = np.flatnonzero(lower <= upper.min())
    else:
        lower = vals - spread
        cand = np.flatnonzero(lower < 0)
    order = cand[np.argsort(lower[cand])]
    if len(order) == 0:
        order = np.array([int(np.argmin(vals))])
    return order[:cap]


def slp(x: np.ndarray, obj: Callable, con: Callable | None, bounds: Bounds, *, lp, tr: TrustRegion,
        max_iter: int, stop_at: float | None, deadline: float | None):
    """Maximise min_k obj_k(x) s.t. con_k(x) ≥ 0 by trust-region SLP.

    Stops at ``stop_at`` (when given), at ``max_iter`` LPs, when the radius falls below
    ``tr.rho_min``, at the deadline, or (without ``stop_at``) when the last ``tr.stall_iters``
    accepted steps gained less than ``tr.rel_stall`` relative. Returns (x, value, iterations).
    """
    rho = tr.rho_start
    fv, fgrad = obj(x)
    f = float(fv.min())
    hist = [f]
    it = 0
    while it < max_iter and rho > tr.rho_min:
        if stop_at is not None and f >= stop_at:
            break
        if deadline is not None and time.monotonic() > deadline:
            break
        it += 1
        L, U = bounds.box(x, rho)
        width = np.maximum(np.abs(L), np.abs(U))
        # objective rows: gradients only for the lowest values, then keep those that can matter
        pre = lowest(fv, tr.preselect * tr.max_obj_rows)
        Gp = fgrad(pre)
        sel = select_rows(fv[pre], Gp, width, tr.max_obj_rows, "obj")
        A, c = Gp[sel], fv[pre][sel]
        E = e = None
        if con is not None:
            cv, cgrad = con(x)
            cpre = lowest(cv, tr.preselect * tr.max_con_rows)
            Cp = cgrad(cpre)
            csel = select_rows(cv[cpre], Cp, width, tr.max_con_rows, "con")
            csel = csel[(cv[cpre][csel] - np.abs(Cp[csel]) @ width) < 0]
            if len(csel):
                E, e = Cp[csel], cv[cpre][csel]
        sol = lp.maxmin(A, c, L, U, E, e)
        if sol is None:
            rho *= tr.shrink_fail
            continue
        d, pred, real = _gain(sol, f)
        if not real:
            rho *= tr.shrink_fail
            if np.abs(d).max() < tr.interior * rho:   # interior optimum of the model: converged
                break
            continue
        # keep exactly inside the bounds (the LP solution may overshoot by ~1e-9)
        xn = np.clip(x + d, bounds.lo, bounds.hi)
        fvn, fgradn = obj(xn)
        fn = float(fvn.min())
        feas = True
        if con is not None:
            cvn, _ = con(xn, want_grad=False)
            feas = bool((cvn >= 0).all())
        ratio = (fn - f) / pred
        accepted = feas and ratio >= tr.eta_accept
        rho = next_radius(tr, rho, ratio, np.abs(d).max(), accepted, feas)
        if accepted:
            x, fv, fgrad, f = xn, fvn, fgradn, fn
            hist.append(f)
            if len(hist) > tr.stall_iters and stop_at is None:
                if f - hist[-tr.stall_iters - 1] <= tr.rel_stall * max(abs(f), STALL_FLOOR):
                    break
    return x, f, it
