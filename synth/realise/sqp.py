"""Second-order polish: SLSQP on the lowest facet rows with their coefficients frozen.

At an optimum of the fault-tolerant capacity the active facet rows are usually fewer than the
free entries (the optimum lies on a curved ridge, not at a vertex), where a trust-region SLP
only creeps (each linear step overshoots the curvature); the quasi-Newton model of SLSQP
converges there superlinearly. Settings: :class:`synth.settings.PolishSettings`.
"""
from __future__ import annotations

import warnings
from math import comb

import numpy as np

from synth.errors import InputError
from synth.realise.bounds import Bounds
from synth.realise.differentials import minors_and_grads
from synth.realise.facets import Facets
from synth.realise.lp import free_entries
from synth.settings import PolishSettings
from synth.tolerances import POLISH_GAIN_TOL, SLSQP_FTOL


def sqp_polish(x0: np.ndarray, fac: Facets, sets: np.ndarray, sig: np.ndarray, shift: float,
               need: float, bounds: Bounds, n: int, m: int, *, rounds: int, max_iter: int,
               settings: PolishSettings, split_extra: int, all_rows: bool = False, deadline: float | None = None):
    """Second-order polish of a (local) optimum of the fault-tolerant capacity: SLSQP on
    max t s.t. g_r(B) ≥ t (the lowest facet rows, coefficients frozen at the start), σ_S·D_S ≥ shift,
    the entry bounds.

    At the optimum the active facet rows are usually fewer than the free entries (the optimum
    lies on a curved ridge, not at a vertex), where a trust-region SLP only creeps (each
    linear step overshoots the curvature); the quasi-Newton model of SLSQP converges there
    superlinearly. Every result is re-evaluated with the true (unfrozen) capacity and the
    pattern's signs (σ_S·D_S ≥ ``need``; SLSQP is asked for ``shift`` > need, since it meets
    constraints only to its tolerance), and kept only when it is better and feasible.
    With ``all_rows`` (every minor's sign fixed, so no tendon changes side of any facet on the
    feasible set) the rows are every f-subset of each facet's facing tendons: then they are the
    fault-tolerant capacity exactly, not a local model. ``rounds`` and ``max_iter``: SLSQP runs
    (the frozen rows are re-read before each) and iterations per run. Returns (x, value, SLSQP
    iterations). ``deadline`` (a :func:`time.monotonic` value): no run starts past it, and a run
    past it stops at its next constraint evaluation (the best of the completed runs is returned).
    """
    import time
    from scipy.optimize import minimize

    def true_val(x):
        return float(fac.evaluate(x.reshape(n, m))[0].min())

    def feasible(x):
        if not len(sets):
            return True
        D = minors_and_grads(x.reshape(n, m), sets, grads=False)[0]
        return bool((sig * D >= need).all())

    x_best, f_best = x0.copy(), true_val(x0)
    extra, cap = split_extra, settings.rows
    if all_rows and fac.f and 2 * len(fac.hyper) * comb(m, fac.f) <= settings.all_rows:
        extra, cap = m, settings.all_rows
    iters = 0
    for _ in range(rounds):
        if deadline is not None and time.monotonic() > deadline:
            break
        B0 = x_best.reshape(n, m)
        vals, aux = fac.evaluate_split(B0, extra) if fac.f else fac.evaluate(B0)
        fin = np.flatnonzero(np.isfinite(vals))
        order = fin[np.argsort(vals[fin], kind="stable")][:cap]
        s_sets, s_sig = sets, sig
        co = aux[2](order) if callable(aux[2]) else aux[2][order]
        hid = aux[3][order] if len(aux) > 3 else order % len(fac.hyper)
        L, U = bounds.box(x_best, settings.box)
        fr = free_entries(L, U)
        if not len(fr) or not len(order):
            break
        lo_abs, hi_abs = x_best[fr] + L[fr], x_best[fr] + U[fr]
        rows_all = np.arange(len(order))
        vcache, jcache = {}, {}
        exact_rows = extra == m and len(order) == len(fin)
        seen = [f_best, None]

        def full(z):
            x = x_best.copy()
            x[fr] = z[:-1]
            return x

        def cons(z):          # constraint values (line searches need only these)
            if deadline is not None and time.monotonic() > deadline:
                raise _OutOfTime
            key = z.tobytes()
            if key not in vcache:
                B = full(z).reshape(n, m)
                g, ax = fac.fixed_rows(B, co, hid)
                cv = [g - z[-1]]
                if len(s_sets):
                    cv.append(s_sig * minors_and_grads(B, s_sets, grads=False)[0] - shift)
                if exact_rows:
                    # the rows are the capacity itself: remember the best point SLSQP visits that
                    # keeps the signs, so that a run cut short still returns its best feasible iterate
                    gm = float(g.min())
                    if gm > seen[0] and np.all((z[:-1] >= lo_abs) & (z[:-1] <= hi_abs)) and feasible(full(z)):
                        seen[0], seen[1] = gm, z.copy()
                vcache.clear()
                vcache[key] = (np.concatenate(cv), g, ax)
            return vcache[key][0]

        def cjac(z):
            key = z.tobytes()
            if key not in jcache:
                cons(z)
                _, g, ax = vcache[key]
                B = full(z).reshape(n, m)
                cj = [np.hstack([fac.gradients(B, rows_all, g, ax)[:, fr], -np.ones((len(g), 1))])]
                if len(s_sets):
                    GD = minors_and_grads(B, s_sets)[1]
                    cj.append(np.hstack([s_sig[:, None] * GD[:, fr], np.zeros((len(s_sets), 1))]))
                jcache.clear()
                jcache[key] = np.vstack(cj)
            return jcache[key]

        z0 = np.concatenate([x_best[fr], [f_best]])
        q = np.zeros(len(z0))
        q[-1] = -1.0
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(lambda z: -z[-1], z0, jac=lambda z: q, method="SLSQP",
                               bounds=list(zip(lo_abs, hi_abs)) + [(None, None)],
                               constraints=[{"type": "ineq", "fun": cons, "jac": cjac}],
                               options={"maxiter": max_iter, "ftol": SLSQP_FTOL})
        except (ValueError, np.linalg.LinAlgError):      # pragma: no cover - defensive
            break
        except _OutOfTime:
            break
        iters += int(getattr(res, "nit", 0) or 0)
        x = np.clip(full(np.asarray(res.x, float)), bounds.lo, bounds.hi)
        fx = true_val(x)
        if seen[1] is not None and (seen[0] > fx or not feasible(x)):
            xs = np.clip(full(seen[1]), bounds.lo, bounds.hi)
            fs = true_val(xs)
            if np.isfinite(fs) and feasible(xs) and (fs > fx or not feasible(x)):
                x, fx = xs, fs
        if not (np.isfinite(fx) and fx > f_best and feasible(x)):
            break
        gain = fx - f_best
        x_best, f_best = x, fx
        if gain <= POLISH_GAIN_TOL * max(1.0, abs(fx)):
            break
    return x_best, f_best, iters


class _OutOfTime(Exception):
    """Raised inside an SLSQP run past the polish's deadline (caught by :func:`sqp_polish`)."""


#: Polish methods by name (``PolishSettings.method``).
POLISHERS = {"slsqp": sqp_polish}


def polisher(method):
    """The polish function for a name of :data:`POLISHERS` or the function itself."""
    if callable(method):
        return method
    if method not in POLISHERS:
        raise InputError(f"method: unknown polish {method!r}; expected one of {', '.join(POLISHERS)} or a function",
                         params=("method",))
    return POLISHERS[method]
