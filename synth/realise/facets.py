"""Facets of the torque zonotopes after failures: the fault-tolerant capacity, row by row.

The producible torques with tensions in [t_min, t_max] form a zonotope; its facet normals are
the normals u_S of the hyperplanes spanned by n−1 tendons (hyperplane shifting). Each facet and
side gives one support value, and the fault-tolerant capacity is their minimum after the worst
failure set of each facet. :class:`Facets` evaluates these rows, splits them by failure set,
freezes their coefficients (for SLSQP) and differentiates them.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np

from synth.realise.differentials import cofactors
from synth.signs.combinatorics import minor_index
from synth.tolerances import BOX_PHI_FLOOR, SPAN_TOL, TINY


class Facets:
    """Facet support terms of the fault-tolerant zonotopes, value and gradient.

    For every (n−1)-set S, with u_S the cofactor normal (u·x = det[B_S, x]),
    side s = ±1 and φ(u) = ‖u‖ (capacity) or Σ τ_i|u_i| (torque box):
    g = s·Σ_j a_j (u·b_j) / φ(u), a_j = t_max for tendons on the facing
    side, t_min behind, 0 for the f largest facing contributions (the worst
    failure set for this facet) and for j ∈ S.
    """

    def __init__(self, n: int, m: int, faults: int, t_min: float, t_max: float, box: np.ndarray | None):
        self.n, self.m, self.f = n, m, faults
        self.t_min, self.t_max = t_min, t_max
        self.box = box
        mi = minor_index(n, m)
        self.hyper = mi.hyper                               # (H, n−1)
        H = len(self.hyper)
        self.inS = np.zeros((H, m), dtype=bool)
        if n > 1:
            self.inS[np.repeat(np.arange(H), n - 1), self.hyper.ravel()] = True

    def normals(self, B: np.ndarray) -> np.ndarray:
        n = self.n
        H = len(self.hyper)
        if n == 1:
            return np.ones((H, 1))
        sub = np.transpose(B[:, self.hyper], (1, 0, 2))     # (H, n, n−1)
        u = np.empty((H, n))
        idx = np.arange(n)
        for i in range(n):
            u[:, i] = ((-1) ** (i + n - 1)) * np.linalg.det(sub[:, idx != i, :])
        return u

    def evaluate(self, B: np.ndarray, _keep_all: bool = False):
        """Per-row values (2H,) and what is needed for gradients."""
        u = self.normals(B)
        if self.box is None:
            phi = np.linalg.norm(u, axis=1)
        else:
            phi = np.abs(u) @ self.box
        nu = np.linalg.norm(u, axis=1)
        if self.box is not None:
            phi = np.maximum(phi, BOX_PHI_FLOOR * nu * self.box.max())
        p = u @ B                                           # (H, m): det[B_S, b_j]
        p[self.inS] = 0.0
        scale = np.abs(B).max() if B.size else 1.0
        ok = nu > SPAN_TOL * max(scale, TINY) ** (self.n - 1)   # S spans a hyperplane
        q = np.zeros_like(p)
        q[ok] = p[ok] / phi[ok, None]
        vals, coefs, contribs = [], [], []
        for s in (1.0, -1.0):
            v = s * q
            a = np.where(v > 0, self.t_max, self.t_min)
            a[self.inS] = 0.0
            if self.f > 0:
                contrib = np.where(v > 0, v, -np.inf)
                contrib[self.inS] = -np.inf
                if _keep_all:       # nothing removed; evaluate_split removes each F itself
                    contribs.append(self.t_max * contrib)
                else:
                    k = min(self.f, self.m)
                    top = np.argpartition(-contrib, k - 1, axis=1)[:, :k]
                    rows = np.arange(len(v))[:, None]
                    sel = np.isfinite(contrib[rows, top])
                    a[rows, top] = np.where(sel, 0.0, a[rows, top])
            vals.append((a * v).sum(axis=1))
            coefs.append(s * a)
        vals = np.concatenate(vals)
        coefs = np.concatenate(coefs)                       # (2H, m): g = Σ coef_j (u·b_j)/φ
        okk = np.concatenate([ok, ok])
        vals[~okk] = np.inf          # S does not span a hyperplane: no facet
        aux = (u, np.where(ok, phi, 1.0), coefs)
        if _keep_all and self.f > 0:
            return vals, aux, np.concatenate(contribs)
        return vals, aux

    def evaluate_split(self, B: np.ndarray, extra: int = 2):
        """The facet rows of :meth:`evaluate` split by failure set: one row per facet and per
        f-subset F of its f + ``extra`` largest facing contributions (value with F removed).

        The minimum over these rows is the same fault-tolerant capacity (the worst F of a facet
        removes its f largest facing contributions, and each row is the support value of a
        facet after a real failure set of size ≤ f), but each row is smooth where the ranking of
        contributions changes, so the linearised model is right on both sides of a tie — the
        ties the optimum balances. Returns (values, aux) for :meth:`gradients`.
        """
        f, m = self.f, self.m
        if f == 0:
            return self.evaluate(B)
        base, (u, phi, coefs0), contrib = self.evaluate(B, _keep_all=True)
        vals0 = base
        H2 = len(vals0)
        kk = min(f + extra, m)
        top = np.argsort(-contrib, axis=1, kind="stable")[:, :kk]          # (2H, kk)
        valid = np.isfinite(np.take_along_axis(contrib, top, axis=1))      # facing
        combos = np.array(list(combinations(range(kk), f)), dtype=np.int64).reshape(-1, f)
        C = len(combos)
        members = top[:, combos]                                           # (2H, C, f)
        mval = valid[:, combos]                                            # (2H, C, f)
        cval = np.where(mval, np.take_along_axis(contrib, members.reshape(H2, -1), axis=1).reshape(H2, C, f), 0.0)
        rowsv = base[:, None] - cval.sum(axis=2)                           # (2H, C)
        nvalid = valid.sum(axis=1)
        keep = mval.all(axis=2) | ((np.arange(C) == 0)[None, :] & (nvalid < f)[:, None])
        rowsv = np.where(keep, rowsv, np.inf)
        rowsv[~np.isfinite(vals0)] = np.inf
        fidx = np.repeat(np.arange(H2), C)
        mem = np.where(mval, members, -1).reshape(-1, f)
        vals = rowsv.ravel()
        H = len(self.hyper)

        def coefs(rows):
            c = coefs0[fidx[rows]].copy()
            mm = mem[rows]
            r = np.repeat(np.arange(len(rows)), f)
            cm = mm.ravel()
            ok = cm >= 0
            c[r[ok], cm[ok]] = 0.0
            return c
        return vals, (u, phi, coefs, fidx % H)

    def fixed_rows(self, B: np.ndarray, coefs: np.ndarray, hidx: np.ndarray):
        """Rows with frozen coefficients: g_r = Σ_j coefs[r, j]·(u_h·b_j)/φ(u_h), h = hidx[r].

        Smooth in B (while S_h spans a hyperplane); equal to the rows of :meth:`evaluate_split`
        they were taken from as long as no tendon changes side and the ranking of the
        contributions keeps the same failure set worst. Returns (values, aux) for :meth:`gradients`.
        """
        u = self.normals(B)
        nu = np.linalg.norm(u, axis=1)
        phi = nu if self.box is None else np.maximum(np.abs(u) @ self.box, BOX_PHI_FLOOR * nu * self.box.max())
        phi = np.where(nu > 0, phi, 1.0)
        p = u @ B
        vals = (coefs * p[hidx]).sum(axis=1) / phi[hidx]
        return vals, (u, phi, lambda rows: coefs[rows], hidx)

    def gradients(self, B: np.ndarray, rows: np.ndarray, vals: np.ndarray, aux, coefs=None) -> np.ndarray:
        u, phi, coefs0 = aux[:3]
        coefs = coefs0 if coefs is None else coefs
        n, m = self.n, self.m
        H = len(self.hyper)
        h = rows % H if len(aux) < 4 else aux[3][rows]
        c = coefs(rows) if callable(coefs) else coefs[rows]   # (K, m)
        ph = phi[h]
        fin = np.isfinite(vals[rows])
        g = np.where(fin, vals[rows], 0.0)
        K = len(rows)
        G = np.zeros((K, n, m))
        # columns outside S: coef_j · u / φ
        G += (c[:, None, :] * u[h][:, :, None]) / ph[:, None, None]
        if n > 1:
            w = c @ B.T                                     # (K, n): Σ coef_j b_j
            if self.box is None:
                y = u[h] / ph[:, None]
            else:
                y = np.sign(u[h]) * self.box[None, :]
            BS = np.transpose(B[:, self.hyper[h]], (1, 0, 2))   # (K, n, n−1)
            # d/dB_S of (u·w − g·φ(u))/φ: the cofactors of [B_S, (w − g·y)/φ] (linear in the last
            # column, so one batch instead of one for w and one for y)
            z = (w - g[:, None] * y) / ph[:, None]
            dS = cofactors(np.concatenate([BS, z[:, :, None]], axis=2))[:, :, :n - 1]
            cols = self.hyper[h]                            # (K, n−1)
            kk = np.arange(K)[:, None, None]
            ii = np.arange(n)[None, :, None]
            G[kk, ii, cols[:, None, :]] += dS      # the columns of one S are distinct: no repeats
        G = G.reshape(K, n * m)
        G[~fin] = 0.0
        return G


def fault_tolerant_capacity_fast(B: np.ndarray, faults: int, t_min: float = 0.0, t_max: float = 1.0,
                                 box=None) -> float:
    """min over facets and failure sets |F| ≤ f of the support value (float).

    Equals :func:`synth.analysis.capacity.capacity_profile`'s fault-tolerant capacity
    for matrices whose remaining columns span Rⁿ after any f failures (the
    tests compare the two); with ``box`` it is the torque-box scale.
    """
    B = np.asarray(B, dtype=float)
    n, m = B.shape
    fac = Facets(n, m, faults, t_min, t_max, None if box is None else np.asarray(box, float))
    vals, _ = fac.evaluate(B)
    return float(vals.min())
