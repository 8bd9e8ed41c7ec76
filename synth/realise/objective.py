"""What the realiser optimises, as rows: signed minors, facet support values, the reaching surrogate.

Each function takes the :class:`synth.realise.setup.Setup` and a flat matrix ``x`` (internal
units) and returns ``(values, grad)``, ``grad(indices)`` giving the gradient rows (``None``: all);
the optimisers maximise the smallest value (:mod:`synth.realise.slp`, :mod:`synth.realise.sqp`).
Bind the setup with :func:`functools.partial` to get the ``rows(x, want_grad=True)`` they call.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from synth.realise.differentials import minors_and_grads
from synth.tolerances import SPAN_TOL, TINY

if TYPE_CHECKING:
    from synth.realise.setup import Setup


def sign_rows(setup: "Setup", x: np.ndarray, want_grad: bool = True, shift: float = 0.0):
    """σ_S·D_S − shift for the pattern's minors (>= 0: the sign holds with margin ``shift``)."""
    n, m, sets, sig = setup.n, setup.m, setup.sets, setup.sig
    B = x.reshape(n, m)
    D = minors_and_grads(B, sets, grads=False)[0]
    vals = sig * D - shift
    if not want_grad:
        return vals, None

    def grad(rows):
        rows = np.arange(len(sets)) if rows is None else np.asarray(rows)
        return sig[rows, None] * minors_and_grads(B, sets[rows])[1]
    return vals, grad


def capacity_rows(setup: "Setup", x: np.ndarray, want_grad: bool = True):
    """The facet rows of the fault-tolerant capacity (split by failure set, see ``TrustRegion.split_extra``)."""
    fac, extra = setup.fac, setup.settings.trust.split_extra
    B = x.reshape(setup.n, setup.m)
    vals, aux = fac.evaluate_split(B, extra) if extra else fac.evaluate(B)
    cache = {}

    def grad(rows):
        if rows is None:
            if "all" not in cache:
                cache["all"] = fac.gradients(B, np.arange(len(vals)), vals, aux)
            return cache["all"]
        return fac.gradients(B, np.asarray(rows), vals, aux)
    return vals, grad


def reach_rows(setup: "Setup", x: np.ndarray, want_grad: bool = True):
    """Surrogate while B is not yet f-fault tolerant, a ratio in [−1, 1] per facet and side.

    For a facet (hyperplane S, side s) let v_j be the signed distances of the other tendons
    (facing side > 0), sorted v_(1) ≥ v_(2) ≥ …, and P the number facing. The value
    Σ_{i = f+1}^{max(P, f+1)} v_(i) is the facing distance left after the worst f failures, or
    (minus) the distance the nearest tendons behind must still travel to cross; it is
    continuous, > 0 exactly when this facet survives every f failures, and never flat where it
    is negative. Divided by Σ_j |v_j| it is unchanged by scaling B or flattening its columns,
    which would otherwise pull negative values towards 0.
    """
    n, m, faults, fac_reach = setup.n, setup.m, setup.faults, setup.fac_reach
    B = x.reshape(n, m)
    u = fac_reach.normals(B)
    nu = np.linalg.norm(u, axis=1)
    Hn = len(u)
    ok = nu > SPAN_TOL * max(float(np.abs(B).max()), TINY) ** (n - 1)
    ph = np.where(ok, nu, 1.0)
    q = (u @ B) / ph[:, None]
    q[fac_reach.inS] = 0.0
    A1 = np.abs(q).sum(axis=1)
    vals, coefs = [], []
    for sd in (1.0, -1.0):
        v = sd * q
        vv = np.where(fac_reach.inS, -np.inf, v)
        order = np.argsort(-vv, axis=1)
        P = (vv > 0).sum(axis=1)
        hi_rank = np.maximum(P, faults + 1)
        ranks = np.empty_like(order)
        np.put_along_axis(ranks, order, np.arange(m)[None, :].repeat(Hn, 0), axis=1)
        a = ((ranks >= faults) & (ranks < hi_rank[:, None]) & ~fac_reach.inS).astype(float)
        vals.append((a * v).sum(axis=1))
        coefs.append(sd * a)
    g = np.concatenate(vals)
    co = np.concatenate(coefs)
    A = np.concatenate([A1, A1])
    fin = np.concatenate([ok, ok]) & (A > TINY)
    r = np.where(fin, g / np.where(fin, A, 1.0), np.inf)
    aux = (u, ph, co)
    sgc = np.concatenate([np.sign(q), np.sign(q)])

    def grad(rows):
        rows = np.arange(len(r)) if rows is None else np.asarray(rows)
        gv = np.where(fin, g, np.inf)
        Gg = fac_reach.gradients(B, rows, gv, aux)
        GA = fac_reach.gradients(B, rows, np.where(fin, A, np.inf), aux, coefs=sgc)
        okr = fin[rows]
        rr = np.where(okr, r[rows], 0.0)
        Aa = np.where(okr, A[rows], 1.0)
        G = (Gg - rr[:, None] * GA) / Aa[:, None]
        G[~okr] = 0.0
        return G
    return r, grad


def worst_minor(setup: "Setup", x: np.ndarray, sets: np.ndarray | None = None) -> float:
    """min |D_S| over ``sets`` (default: the pattern's minors) at x."""
    sets = setup.sets if sets is None else sets
    return float(np.abs(minors_and_grads(x.reshape(setup.n, setup.m), sets, grads=False)[0]).min())
