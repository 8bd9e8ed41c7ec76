"""Numeric realisation of sign patterns, with margins (sequential LP, cvxpy + Clarabel).

Given signs for some or all n×n minors of an n × m structure matrix, find a
matrix B with exactly those signs, every constrained minor at least δ in
magnitude, entries within the pulley-radius limits and an optional routing
mask — and then, keeping all that, make B as strong as possible after
failures.

Method (sequential linear programming with a trust region):

1. *Feasibility / margin.* Around the current B each minor is linearised,
   D_S(B + Δ) ≈ D_S(B) + ⟨cof(B_S), Δ_S⟩ (the gradient of a determinant is
   its cofactor matrix). An LP maximises the worst signed margin t subject to
   σ_S·(D_S + ∇D_S·Δ) ≥ t, the entry bounds and ‖Δ‖∞ ≤ ρ. The trust radius ρ
   grows when the true improvement matches the predicted one and shrinks
   when it does not (steps are accepted only if the *true* worst margin
   improves). Several seeded random starts are tried.
2. *Design for margin.* With the pattern held (σ_S·D_S ≥ δ, linearised the
   same way), maximise the fault-tolerant capacity of DESIGN.md: the
   smallest, over hyperplanes S spanned by n−1 columns, sides ±, and failure
   sets F with |F| ≤ f, of the support value
   h = Σ_{j∉S∪F} c_j·σ_j·det[B_S, b_j] / ‖u_S‖ (c_j = t_max on the facing
   side, t_min behind; u_S the cofactor normal). The worst F for a facet
   removes its f largest contributions, so every facet term is a smooth
   ratio between kinks; each LP maximises the minimum of the linearised
   ratios over the nearly active facets (an SLP on the linearised ratio, a
   bundle-like active set). ``objective="torque_box"`` replaces the norm
   ‖u‖ by Σ_i τ_i |u_i|, which gives the largest scale s such that the box
   |τ_i| ≤ s·τ_box_i is produced after any f failures.

The LPs are cvxpy problems with Parameters (DPP): one compilation per
problem shape, re-solved with new data at every iteration by Clarabel.

The best float result is polished by SLSQP (:func:`_sqp_polish`), then rounded
to the fewest decimals that keep the pattern, the margin and the capacity
(no loss; else each float is kept as it is), clipped exactly into the limits and
the mask, and the pattern is then **re-checked exactly** with
:func:`synth.verify.verify_signs`; a matrix that fails is never reported.
A pattern that violates a three-term Grassmann–Plücker relation is not a
chirotope and is reported as impossible without any numerics.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations
from math import comb
from typing import Callable, Mapping, Sequence

import numpy as np

from synth.errors import InputError, SolverError
from synth.problem.design import Limits
from synth.signs.combinatorics import label, minor_index
from synth.signs.exact import to_fraction
from synth.verify.checks import Verification, verify_signs

# ---------------------------------------------------------------- tolerances
#: Internally the matrix is scaled so that r_max = 1 and t_max = 1. The
#: default minor margin δ (when none is asked) is this fraction of r_max^n:
#: far enough from zero that rounding to 2–3 decimals cannot flip a sign.
DEFAULT_MARGIN_FRACTION = 1e-2
#: Entries a routing mask fixes to + or − are kept at least this fraction of
#: r_max away from zero when no radius_min is given (a routed tendon has a
#: pulley of nonzero radius).
MASK_MIN_FRACTION = 1e-2
#: Trust-region radius (entries, in units of r_max): start, floor.
RHO_START, RHO_MIN = 0.3, 1e-5
#: Step acceptance: true / predicted improvement at least ETA_ACCEPT; grow
#: the region above ETA_GROW.
ETA_ACCEPT, ETA_GROW = 0.05, 0.6
#: Cap on the number of linearised rows per LP (the rows that could be
#: active within the trust region are taken first; all rows are checked
#: exactly at every trial point, so a capped row can only cause a rejection).
MAX_OBJ_ROWS, MAX_CON_ROWS = 120, 400
#: Gradients are computed for this many times the cap of lowest-valued rows.
PRESELECT = 4
#: While a matrix is not yet f-fault tolerant, the capacity is optimised with
#: t_min raised to this fraction of t_max (see :func:`realise`), until the
#: fault-tolerant capacity exceeds REACH_FT (internal units, r_max = t_max = 1).
SURROGATE_TMIN, REACH_FT = 0.1, 1e-3
#: The surrogate (a ratio in [-1, 1]) must exceed this before phase 2 starts.
REACH_RATIO = 1e-3
#: Rounding to short decimals may cost at most this fraction of the optimised objective: the
#: fewest decimals (of ROUND_DIGITS, else each float's own shortest decimal, which loses
#: nothing) within it are used, so the reported design is as strong as the optimised float
#: matrix up to double-precision noise. The exact matrix's figures are the ones reported.
ROUND_LOSS = 0.0
#: Snapping entries a few ulps inside ±r_max onto it (and nothing else) may cost this fraction:
#: the float evaluation error of the capacity itself, so that 1 − 10⁻¹⁶ can become 1.
SNAP_LOSS = 1e-14
ROUND_DIGITS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#: Second-order polish (:func:`_sqp_polish`, SLSQP): rounds (the frozen rows are re-read after
#: each) and iterations per round, for every start (realise's default ``sqp_iters``), and for
#: the final polish of the best start of a full run whose starts were given fewer iterations.
SQP_ROUNDS, SQP_ITERS = 2, 100
#: Without a pattern, the final polish fixes the signs of the minors below POLISH_NEAR·δ.
POLISH_NEAR = 4.0
POLISH_ROUNDS, POLISH_ITERS = 3, 200
#: Entries below SNAP_ZERO (units of r_max) are tried as exact zeros when rounding.
SNAP_ZERO = 2e-3
#: Entries within SNAP_BOUND (units of r_max) of ±r_max are tried at ±r_max exactly first (an
#: optimiser stops a few ulps inside an active bound: 0.9999999999999998 is meant to be 1).
SNAP_BOUND = 1e-9
#: A start whose signs cannot be reached is replaced by a new one, up to this many times ``starts``.
PHASE1_TRIES = 4
#: The feasibility phase gives up when its merit has gained less than 0.1 % of the cap (per minor)
#: over this many iterations.
FEAS_STALL = 12
#: Phase 2 stops when the relative improvement over the last few accepted
#: steps falls below this.
REL_STALL = 1e-4
#: In the SLP, facet rows are split by failure set over the f + SPLIT_EXTRA largest facing
#: contributions (see :meth:`_Facets.evaluate_split`); 0 keeps one row per facet.
SPLIT_EXTRA = 2
#: The second-order polish keeps at most this many of the lowest facet rows; with every minor's
#: sign fixed it takes every failure set of every facet when there are at most SQP_ALL_ROWS.
SQP_ROWS, SQP_ALL_ROWS = 600, 20_000
#: :func:`feasible_starts` (batched Gauss–Newton to the pattern's signs): target |D_S| (internal
#: units, r_max = 1; at least 4δ), largest change of an entry per step, steps.
GN_TARGET, GN_RHO, GN_ITERS = 0.2, 0.3, 40


@dataclass(frozen=True)
class Realisation:
    """Result of :func:`realise`.

    ``status`` is ``"realised"`` (``matrix`` holds, exactly, every sign of
    ``pattern`` — checked by :func:`synth.verify.verify_signs`),
    ``"not_realised"`` (no matrix found within the limits; says nothing about
    existence) or ``"not_chirotope"`` (the pattern violates a three-term
    Grassmann–Plücker relation: no real matrix can have it).
    """

    status: str
    dof: int
    tendons: int
    pattern: dict[tuple[int, ...], int]
    matrix: tuple[tuple[Fraction, ...], ...] | None
    minor_margin: float | None            # min |D_S| over the pattern's minors (all minors if none)
    capacity_radius: float | None         # tensions in [t_min, t_max], nothing broken
    fault_tolerant_capacity: float | None  # min over ≤ f failures
    torque_box_scale: float | None        # only for objective="torque_box"
    objective: str
    faults: int
    limits: Limits
    seed: int
    starts_tried: int
    iterations: int
    seconds: float
    message: str
    verification: Verification | None = None
    gp_violation: tuple | None = None     # (A, a, b, c, d) 0-based for "not_chirotope"
    float_matrix: np.ndarray | None = None   # "screened" (``screen=True``): the float matrix only

    @property
    def ok(self) -> bool:
        return self.status == "realised"

    def matrix_float(self) -> np.ndarray | None:
        if self.matrix is None:
            return None if self.float_matrix is None else np.array(self.float_matrix, float)
        return np.array([[float(x) for x in r] for r in self.matrix])


# ------------------------------------------------------------------ routing
def parse_routing(routing, n: int, m: int, where: str = "--routing") -> np.ndarray | None:
    """A routing mask as an (n, m) array of '+', '-', '0', '*'.

    Accepts ``"+0-;++0;..."`` (rows by ';', entries + - 0 *, spaces
    ignored) or a nested list of such characters.

    >>> parse_routing("+*;0-", 2, 2).tolist()
    [['+', '*'], ['0', '-']]
    """
    if routing is None:
        return None
    if isinstance(routing, np.ndarray):
        rows = [list(map(str, r)) for r in routing.tolist()]
    elif isinstance(routing, str):
        text = routing.strip()
        if not text:
            raise InputError(f"{where}: empty mask; give one row per joint separated by ';', e.g. \"+*-;0++\"")
        rows = [list(r.replace(" ", "").replace(",", "")) for r in text.replace("\n", ";").split(";") if r.strip()]
    else:
        rows = [[str(c) for c in r] for r in routing]
    if len(rows) != n:
        raise InputError(f"{where}: the mask has {len(rows)} row(s) but there are {n} joints; "
                         f"give one row per joint separated by ';'")
    for i, r in enumerate(rows):
        if len(r) != m:
            raise InputError(f"{where}: row {i + 1} has {len(r)} entries but there are {m} tendons; "
                             f"give one of + - 0 * per tendon")
        bad = [c for c in r if c not in "+-0*"]
        if bad:
            raise InputError(f"{where}: row {i + 1} has {bad[0]!r}; entries must be + (tendon on the positive "
                             f"side), - (negative side), 0 (does not cross the joint) or * (free)")
    return np.array(rows, dtype="<U1")


# ------------------------------------------------------- chirotope check
def _perm_sign(seq) -> int:
    s = 1
    a = list(seq)
    for i in range(len(a)):
        for j in range(i + 1, len(a)):
            if a[i] > a[j]:
                s = -s
            elif a[i] == a[j]:
                return 0
    return s


_GP_TABLES: dict[tuple[int, int], tuple] = {}


def _gp_tables(n: int, m: int):
    """Every three-term relation (A, a, b, c, d) as positions of its six minors and their
    permutation signs, in the order :func:`grassmann_plucker_violation` scans them (cached)."""
    key = (n, m)
    if key not in _GP_TABLES:
        pos = {S: k for k, S in enumerate(combinations(range(m), n))}
        rels, idx, sg = [], [], []
        for A in combinations(range(m), n - 2):
            rest = [e for e in range(m) if e not in A]
            for a, b, c, d in combinations(rest, 4):
                rels.append((A, a, b, c, d))
                row_i, row_s = [], []
                for x, y in ((a, b), (c, d), (a, c), (b, d), (a, d), (b, c)):
                    row_i.append(pos[tuple(sorted(A + (x, y)))])
                    row_s.append(_perm_sign(A + (x, y)))
                idx.append(row_i)
                sg.append(row_s)
        _GP_TABLES[key] = (rels, np.array(idx, dtype=np.int64).reshape(-1, 6),
                           np.array(sg, dtype=np.int64).reshape(-1, 6), pos)
    return _GP_TABLES[key]


def grassmann_plucker_violation(pattern: Mapping[tuple[int, ...], int], n: int, m: int):
    """A three-term Grassmann–Plücker relation the signs violate, or None.

    For an (n−2)-set A and a<b<c<d outside it,
    [Aab][Acd] − [Aac][Abd] + [Aad][Abc] = 0 for every real matrix, so its
    three terms cannot all be ≥ 0 with one > 0 (or all ≤ 0 with one < 0).
    Only relations whose six minors are all in ``pattern`` are checked.
    Returns ``(A, a, b, c, d)`` (0-based) for the first violation.
    """
    if n < 2 or m < n + 2:
        return None
    pat = dict(pattern)
    if comb(m, n) <= 5000:          # vectorised over every relation (same order, same answer)
        rels, idx, sg, pos = _gp_tables(n, m)
        if not len(rels):
            return None
        x = np.zeros(comb(m, n), dtype=np.int64)
        for S, s in pat.items():
            x[pos[S]] = s
        v = x[idx] * sg                                       # (R, 6); 0 where a minor is not given
        have = (x[idx] != 0).all(axis=1)
        t = np.stack([v[:, 0] * v[:, 1], -v[:, 2] * v[:, 3], v[:, 4] * v[:, 5]], axis=1)
        bad = have & (((t.min(axis=1) >= 0) & (t.max(axis=1) > 0)) | ((t.max(axis=1) <= 0) & (t.min(axis=1) < 0)))
        hit = np.flatnonzero(bad)
        return rels[int(hit[0])] if len(hit) else None

    def br(A, x, y):
        key = tuple(sorted(A + (x, y)))
        if key not in pat or len(set(key)) < n:
            return None
        return _perm_sign(A + (x, y)) * pat[key]

    for A in combinations(range(m), n - 2):
        rest = [e for e in range(m) if e not in A]
        for a, b, c, d in combinations(rest, 4):
            vals = (br(A, a, b), br(A, c, d), br(A, a, c), br(A, b, d), br(A, a, d), br(A, b, c))
            if None in vals:
                continue
            t = (vals[0] * vals[1], -vals[2] * vals[3], vals[4] * vals[5])
            if (min(t) >= 0 and max(t) > 0) or (max(t) <= 0 and min(t) < 0):
                return (A, a, b, c, d)
    return None


# --------------------------------------------------------- differentials
def _cofactors(M: np.ndarray) -> np.ndarray:
    """Batched cofactor matrices: C[k, i, j] = (−1)^(i+j) det(M_k without row i, column j).

    Well-conditioned matrices use C = det(M)·M⁻ᵀ; the rest (|det| tiny against
    the product of column norms) are expanded minor by minor.
    """
    K, n, _ = M.shape
    if n == 1:
        return np.ones_like(M)
    if K == 0:
        return np.zeros_like(M)
    if n == 2:          # polynomial formulas: exact for any conditioning, and no LAPACK call
        C = np.empty_like(M)
        C[:, 0, 0], C[:, 0, 1], C[:, 1, 0], C[:, 1, 1] = M[:, 1, 1], -M[:, 1, 0], -M[:, 0, 1], M[:, 0, 0]
        return C
    if n == 3:          # the columns of cof(M) are b×c, c×a, a×b for the columns a, b, c of M
        (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = M[:, 0].T, M[:, 1].T, M[:, 2].T
        C = np.empty_like(M)
        C[:, 0, 0], C[:, 1, 0], C[:, 2, 0] = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
        C[:, 0, 1], C[:, 1, 1], C[:, 2, 1] = c1 * a2 - c2 * a1, c2 * a0 - c0 * a2, c0 * a1 - c1 * a0
        C[:, 0, 2], C[:, 1, 2], C[:, 2, 2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        return C
    d = np.linalg.det(M)
    had = np.prod(np.linalg.norm(M, axis=1), axis=1)
    good = np.abs(d) > 1e-6 * had
    C = np.empty_like(M)
    if good.any():
        C[good] = d[good, None, None] * np.transpose(np.linalg.inv(M[good]), (0, 2, 1))
    bad = np.flatnonzero(~good)
    if len(bad):
        # near-singular: from the SVD M = U Σ Vᵀ, cof(M) = det U·det V·U adj(Σ) Vᵀ with
        # adj(Σ)_ii = Π_{j≠i} σ_j (no division by the small singular value)
        U, sv, Vt = np.linalg.svd(M[bad])
        lead = np.ones_like(sv)
        for i in range(n):
            lead[:, i] = np.prod(np.delete(sv, i, axis=1), axis=1)
        sgn = np.linalg.det(U) * np.linalg.det(Vt)
        C[bad] = sgn[:, None, None] * ((U * lead[:, None, :]) @ Vt)
    return C


def _minors_and_grads(B: np.ndarray, sets: np.ndarray, grads: bool = True):
    """Values of the minors ``sets`` (K, n) and their gradients wrt vec(B) (row-major)."""
    n, m = B.shape
    sub = np.transpose(B[:, sets], (1, 0, 2))       # (K, n, n)
    D = np.linalg.det(sub)
    if not grads:
        return D, None
    C = _cofactors(sub)
    K = len(sets)
    G = np.zeros((K, n * m))
    flat = np.arange(n)[None, :, None] * m + sets[:, None, :]   # (K, n, n): entry (i, S_j)
    G[np.arange(K)[:, None, None], flat] = C
    return D, G


class _Facets:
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
            phi = np.maximum(phi, 1e-9 * nu * self.box.max())
        p = u @ B                                           # (H, m): det[B_S, b_j]
        p[self.inS] = 0.0
        scale = np.abs(B).max() if B.size else 1.0
        ok = nu > 1e-12 * max(scale, 1e-300) ** (self.n - 1)   # S spans a hyperplane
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
        phi = nu if self.box is None else np.maximum(np.abs(u) @ self.box, 1e-9 * nu * self.box.max())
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
            dS = _cofactors(np.concatenate([BS, z[:, :, None]], axis=2))[:, :, :n - 1]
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

    Equals :func:`synth.capacity.capacity_profile`'s fault-tolerant capacity
    for matrices whose remaining columns span Rⁿ after any f failures (the
    tests compare the two); with ``box`` it is the torque-box scale.
    """
    B = np.asarray(B, dtype=float)
    n, m = B.shape
    fac = _Facets(n, m, faults, t_min, t_max, None if box is None else np.asarray(box, float))
    vals, _ = fac.evaluate(B)
    return float(vals.min())


def cyclic_start(n: int, m: int, r_min: float = 0.0) -> np.ndarray:
    """A maximally fault-tolerant start: the reoriented alternating matroid.

    Columns (−1)^j·(1, cos θ_j, cos 2θ_j, …, cos (n−1)θ_j) with θ_j decreasing
    in (0, π): the Chebyshev basis of points on the moment curve (a triangular
    change of basis with positive diagonal from Vandermonde columns, so the
    minor signs are those of the alternating Vandermonde matrix, every minor
    nonzero). With every other column negated, each hyperplane has at least
    ⌊(m−n−1)/2⌋+1 columns strictly on each side — the most any n × m matrix can
    have — so the start is already as fault tolerant as possible; the tests
    check this exactly. Scaled to max |b_ij| = 1 (entries below r_min are
    pushed out to ±r_min).
    """
    theta = np.pi * (m - np.arange(m) - 0.5) / m
    B = np.cos(np.outer(np.arange(n), theta)) * ((-1.0) ** np.arange(m))[None, :]
    B /= np.abs(B).max()
    B[np.abs(B) < 1e-12] = 0.0      # cos(kθ) that are exactly 0 in exact arithmetic
    if r_min > 0:
        small = np.abs(B) < r_min
        B[small] = np.where(B[small] >= 0, r_min, -r_min)
    return B


# ---------------------------------------------------------------- the LP
class _LP:
    """max t  s.t.  A Δ + c ≥ t,  E Δ + e ≥ 0,  L ≤ Δ ≤ U  (cvxpy Parameters, DPP)."""

    def __init__(self, N: int, K: int, K1: int):
        import cvxpy as cp

        self.cp = cp
        self.N, self.K, self.K1 = N, K, K1
        self.d = cp.Variable(N)
        self.t = cp.Variable()
        self.A = cp.Parameter((K, N))
        self.c = cp.Parameter(K)
        self.L = cp.Parameter(N)
        self.U = cp.Parameter(N)
        cons = [self.A @ self.d + self.c >= self.t, self.d >= self.L, self.d <= self.U]
        if K1:
            self.E = cp.Parameter((K1, N))
            self.e = cp.Parameter(K1)
            cons.append(self.E @ self.d + self.e >= 0)
        self.prob = cp.Problem(cp.Maximize(self.t), cons)

    def solve(self, A, c, L, U, E=None, e=None):
        cp = self.cp
        K, K1 = self.K, self.K1
        # pad with copies of the first row (harmless duplicates) to the compiled shape
        if len(A) < K:
            reps = K - len(A)
            A = np.vstack([A, np.repeat(A[:1], reps, axis=0)])
            c = np.concatenate([c, np.repeat(c[:1], reps)])
        self.A.value, self.c.value = A, c
        self.L.value, self.U.value = L, U
        if K1:
            if E is None or len(E) == 0:
                E, e = np.zeros((K1, self.N)), np.ones(K1)
            elif len(E) < K1:
                reps = K1 - len(E)
                E = np.vstack([E, np.repeat(E[:1], reps, axis=0)])
                e = np.concatenate([e, np.repeat(e[:1], reps)])
            self.E.value, self.e.value = E, e
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")   # "inaccurate" is handled by the step test
                self.prob.solve(solver=cp.CLARABEL, ignore_dpp=False)
        except cp.error.SolverError:
            return None
        st = self.prob.status
        if st in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and self.d.value is not None:
            return np.asarray(self.d.value, float), float(self.t.value)
        if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            return None
        raise SolverError(f"Clarabel returned status {st!r} for a trust-region LP")


class _LPSum:
    """max Σ s  s.t.  s ≤ A Δ + c,  s ≤ cap,  L ≤ Δ ≤ U  (the exact-penalty feasibility LP)."""

    def __init__(self, N: int, K: int):
        import cvxpy as cp

        self.cp = cp
        self.d = cp.Variable(N)
        self.s = cp.Variable(K)
        self.A = cp.Parameter((K, N))
        self.c = cp.Parameter(K)
        self.cap = cp.Parameter(K)
        self.L = cp.Parameter(N)
        self.U = cp.Parameter(N)
        self.prob = cp.Problem(cp.Maximize(cp.sum(self.s)),
                               [self.s <= self.A @ self.d + self.c, self.s <= self.cap,
                                self.d >= self.L, self.d <= self.U])

    def solve(self, A, c, cap, L, U):
        cp = self.cp
        self.A.value, self.c.value, self.cap.value = A, c, cap
        self.L.value, self.U.value = L, U
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                self.prob.solve(solver=cp.CLARABEL, ignore_dpp=False)
        except cp.error.SolverError:
            return None
        if self.prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and self.d.value is not None:
            return np.asarray(self.d.value, float), float(self.prob.value)
        if self.prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            return None
        raise SolverError(f"Clarabel returned status {self.prob.status!r} for a feasibility LP")


def _feasibility(x: np.ndarray, rows: Callable, bounds: "_Bounds", cap: float, *, max_iter: int,
                 deadline: float | None, rho: float = RHO_START):
    """Trust-region SLP on the exact penalty Σ_k min(σ_k D_k, cap): every wrong sign counts.

    Better than max-min from a random start, where half the signs are wrong
    and only the worst one would move. Stops when every σD ≥ cap.
    """
    def merit(v):
        return float(np.minimum(v, cap).sum())

    v, grad = rows(x)
    f = merit(v)
    it = 0
    hist = [f]
    while it < max_iter and rho > RHO_MIN and v.min() < cap:
        if deadline is not None and time.monotonic() > deadline:
            break
        if len(hist) > FEAS_STALL and hist[-1] - hist[-1 - FEAS_STALL] < 1e-3 * cap * len(v):
            break      # stuck at a point where the wrong signs cannot be moved: a new start is cheaper
        it += 1
        hist.append(f)
        L, U = bounds.box(x, rho)
        G = grad(None)
        sol = _solve_sum(G, v, np.full(len(v), cap), L, U)
        if sol is None:
            rho *= 0.25
            continue
        d, val = sol
        pred = val - f
        if pred <= 1e-12 * max(1.0, abs(f)):
            break
        xn = np.clip(x + d, bounds.lo, bounds.hi)
        vn, gn = rows(xn)
        fn = merit(vn)
        ratio = (fn - f) / pred
        if ratio >= ETA_ACCEPT:
            x, v, grad, f = xn, vn, gn, fn
            if ratio >= ETA_GROW and np.abs(d).max() >= 0.9 * rho:
                rho = min(2 * rho, 1.0)
            elif ratio < 0.25:
                rho *= 0.5
        else:
            rho *= 0.35
    return x, float(v.min()), it


_LP_CACHE: dict[tuple, object] = {}

#: Which LP path the SLP uses: ``"clarabel"`` (default) hands the small dense LPs straight to
#: Clarabel; ``"cvxpy"`` goes through the DPP-compiled cvxpy problems above (same LPs, same
#: solver — the tests check that both agree). cvxpy's per-solve canonicalisation costs more
#: than the ~1 ms interior-point solve of these LPs, so the direct path is several times faster.
LP_BACKEND = "clarabel"

_CLARABEL_STATUS = {   # explicit table; anything else is an error, never a silent guess
    "Solved": "optimal", "AlmostSolved": "optimal",
    "PrimalInfeasible": "infeasible", "AlmostPrimalInfeasible": "infeasible",
    "DualInfeasible": "unbounded", "AlmostDualInfeasible": "unbounded",
    "MaxIterations": "stalled", "MaxTime": "stalled", "InsufficientProgress": "stalled",
    "NumericalError": "stalled",
}


def _dense_csc(G: np.ndarray):
    """scipy CSC of a dense matrix without the COO round trip (nonzeros column by column)."""
    import scipy.sparse as sps

    r, c = G.shape
    nzm = G.T != 0                                           # (c, r): column-major order
    indices = np.nonzero(nzm)[1].astype(np.int32)
    indptr = np.zeros(c + 1, dtype=np.int32)
    np.cumsum(nzm.sum(axis=1), out=indptr[1:])
    M = sps.csc_matrix((r, c))
    M.data, M.indices, M.indptr = G.T[nzm], indices, indptr
    return M


_ZERO_P: dict[int, object] = {}


def _clarabel_min(q: np.ndarray, G: np.ndarray, h: np.ndarray):
    """min qᵀz s.t. G z ≤ h with Clarabel; (z, value) or None when not solved."""
    import clarabel
    import scipy.sparse as sps

    st = clarabel.DefaultSettings()
    st.verbose = False
    st.max_iter = 100
    nz = len(q)
    if nz not in _ZERO_P:
        _ZERO_P[nz] = sps.csc_matrix((nz, nz))
    solver = clarabel.DefaultSolver(_ZERO_P[nz], q, _dense_csc(G), h, [clarabel.NonnegativeConeT(len(h))], st)
    sol = solver.solve()
    status = _CLARABEL_STATUS.get(str(sol.status).split(".")[-1])
    if status is None:
        raise SolverError(f"Clarabel returned status {sol.status} for a trust-region LP")
    if status != "optimal":
        return None
    z = np.asarray(sol.x, float)
    return z, float(q @ z)


def _free(L, U):
    return np.flatnonzero(U - L > 1e-15)


def _solve_maxmin(A, c, L, U, E=None, e=None):
    """max t s.t. A Δ + c ≥ t, E Δ + e ≥ 0, L ≤ Δ ≤ U → (Δ, t) or None."""
    if LP_BACKEND == "cvxpy":
        K = _bucket(len(A))
        K1 = 0 if E is None else _bucket(len(E))
        return _lp(len(L), K, K1).solve(A, c, L, U, E, e)
    fr = _free(L, U)
    base = L.copy()
    base[fr] = 0.0
    nf = len(fr)
    cA = c + A @ base
    rows = [np.hstack([-A[:, fr], np.ones((len(A), 1))])]
    rhs = [cA]
    if E is not None and len(E):
        rows.append(np.hstack([-E[:, fr], np.zeros((len(E), 1))]))
        rhs.append(e + E @ base)
    I = np.eye(nf)
    rows += [np.hstack([I, np.zeros((nf, 1))]), np.hstack([-I, np.zeros((nf, 1))])]
    rhs += [U[fr], -L[fr]]
    q = np.zeros(nf + 1)
    q[-1] = -1.0
    out = _clarabel_min(q, np.vstack(rows), np.concatenate(rhs))
    if out is None:
        return None
    z, _ = out
    d = base.copy()
    d[fr] = np.clip(z[:nf], L[fr], U[fr])
    return d, float(z[-1])


def _solve_sum(A, c, cap, L, U):
    """max Σ s s.t. s ≤ A Δ + c, s ≤ cap, L ≤ Δ ≤ U → (Δ, Σ s) or None."""
    if LP_BACKEND == "cvxpy":
        key = ("sum", len(L), len(A))
        if key not in _LP_CACHE:
            _LP_CACHE[key] = _LPSum(len(L), len(A))
        return _LP_CACHE[key].solve(A, c, cap, L, U)
    fr = _free(L, U)
    base = L.copy()
    base[fr] = 0.0
    nf, K = len(fr), len(A)
    IK = np.eye(K)
    I = np.eye(nf)
    G = np.vstack([np.hstack([-A[:, fr], IK]), np.hstack([np.zeros((K, nf)), IK]),
                   np.hstack([I, np.zeros((nf, K))]), np.hstack([-I, np.zeros((nf, K))])])
    h = np.concatenate([c + A @ base, cap, U[fr], -L[fr]])
    q = np.concatenate([np.zeros(nf), -np.ones(K)])
    out = _clarabel_min(q, G, h)
    if out is None:
        return None
    z, val = out
    d = base.copy()
    d[fr] = np.clip(z[:nf], L[fr], U[fr])
    return d, -val


def _lp(N: int, K: int, K1: int) -> _LP:
    key = (N, K, K1)
    if key not in _LP_CACHE:
        if len(_LP_CACHE) > 24:
            _LP_CACHE.pop(next(iter(_LP_CACHE)))
        _LP_CACHE[key] = _LP(N, K, K1)
    return _LP_CACHE[key]


def _bucket(k: int) -> int:
    """Round a row count up so that few problem shapes get compiled."""
    if k <= 8:
        return 8
    b = 8
    while b < k:
        b = int(b * 1.5) + 1
    return b


# -------------------------------------------------------------- SLP core
@dataclass
class _Bounds:
    lo: np.ndarray   # per entry (flat), in internal units
    hi: np.ndarray
    side_free: np.ndarray   # free entries that must keep |b| ≥ r_min (side fixed by the current sign)
    r_min: float

    def box(self, x: np.ndarray, rho: float):
        lo, hi = self.lo.copy(), self.hi.copy()
        if self.side_free.any():
            sf = self.side_free
            pos = x >= 0
            lo[sf & pos] = np.maximum(lo[sf & pos], self.r_min)
            hi[sf & ~pos] = np.minimum(hi[sf & ~pos], -self.r_min)
        L = np.maximum(lo - x, -rho)
        U = np.minimum(hi - x, rho)
        U = np.maximum(U, L)
        return L, U


def _make_bounds(n: int, m: int, rmin: float, mask: np.ndarray | None) -> tuple[_Bounds, float]:
    """Entry bounds in internal units (r_max = 1) for radius floor ``rmin`` and a routing mask."""
    fixed_min = max(rmin, MASK_MIN_FRACTION)
    N = n * m
    lo = -np.ones(N)
    hi = np.ones(N)
    side_free = np.zeros(N, dtype=bool)
    if mask is not None:
        fl = mask.ravel()
        lo[fl == "0"] = hi[fl == "0"] = 0.0
        lo[fl == "+"] = fixed_min
        hi[fl == "-"] = -fixed_min
        side_free = (fl == "*") & (rmin > 0)
    else:
        side_free[:] = rmin > 0
    return _Bounds(lo, hi, side_free, rmin), fixed_min


def _random_starts(rng: np.random.Generator, k: int, n: int, m: int, rmin: float, mask, fixed_min: float):
    """k random start matrices (flat, internal units): magnitudes in [max(r_min, 0.2), 1], random signs,
    the mask's fixed entries and sides imposed."""
    N = n * m
    mag = rng.uniform(max(rmin, 0.2), 1.0, (k, N))
    sgn = np.where(rng.random((k, N)) < 0.5, -1.0, 1.0)
    x = mag * sgn
    if mask is not None:
        fl = mask.ravel()
        x[:, fl == "0"] = 0.0
        x[:, fl == "+"] = np.maximum(np.abs(x[:, fl == "+"]), fixed_min)
        x[:, fl == "-"] = -np.maximum(np.abs(x[:, fl == "-"]), fixed_min)
    return x


def feasible_starts(patterns: Sequence[Mapping[tuple[int, ...], int]], n: int, m: int, *, starts: int = 2,
                    margin: float | None = None, radius_max: float = 1.0, radius_min: float = 0.0, routing=None,
                    seed: int = 0, iters: int | None = None) -> list[list[np.ndarray]]:
    """Start matrices for many patterns at once: for each pattern, up to ``starts`` float matrices
    (user units) that already have every sign of the pattern with |D_S| ≥ 2δ, within the radius
    limits and the routing mask.

    All patterns × starts are moved together by damped Gauss–Newton steps (batched numpy, no LP):
    from random matrices, each step is the least-norm change that lifts every minor below the
    target GN_TARGET (internal units, r_max = 1) to it, linearised, capped at GN_RHO per entry and
    projected back into the limits. A start still wrong after ``iters`` steps is dropped (the
    caller's own random starts, with the LP feasibility phase, take over). Reproducible for a seed.
    """
    if not patterns:
        return []
    iters = GN_ITERS if iters is None else int(iters)
    mask = parse_routing(routing, n, m)
    R = float(radius_max)
    rmin = float(radius_min) / R
    delta = (float(margin) if margin is not None else DEFAULT_MARGIN_FRACTION * R ** n) / R ** n
    bounds, fixed_min = _make_bounds(n, m, rmin, mask)
    mi = minor_index(n, m)
    sets = mi.sets
    K, N = len(sets), n * m
    pos = {S: k for k, S in enumerate(map(tuple, sets.tolist()))}
    sig = np.zeros((len(patterns), K))
    for i, p in enumerate(patterns):
        for S, v in p.items():
            sig[i, pos[tuple(S)]] = v
    sig = np.repeat(sig, starts, axis=0)                     # (P, K), 0: minor not constrained
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x6E]))
    X = _random_starts(rng, len(sig), n, m, rmin, mask, fixed_min)
    free = bounds.hi - bounds.lo > 1e-15
    need, target = 2.0 * delta, max(GN_TARGET, 4.0 * delta)
    flat = np.arange(n)[None, :, None] * m + sets[:, None, :]          # (K, n, n): entry (i, S_j)
    done = np.zeros(len(sig), dtype=bool)
    act = np.arange(len(sig))
    for _ in range(iters + 1):
        B = X[act].reshape(-1, n, m)
        sub = np.transpose(B[:, :, sets], (0, 2, 1, 3))               # (P, K, n, n)
        v = sig[act] * np.linalg.det(sub)
        ok = ((v >= need) | (sig[act] == 0)).all(axis=1)
        done[act[ok]] = True
        keep = ~ok
        act, v, sub = act[keep], v[keep], sub[keep]
        if not len(act) or _ == iters:
            break
        P = len(act)
        C = _cofactors(sub.reshape(-1, n, n)).reshape(P, K, n, n)
        J = np.zeros((P, K, N))
        J[:, np.arange(K)[:, None, None], flat] = C
        low = (sig[act] != 0) & (v < target)
        J *= (sig[act] * low)[:, :, None]
        J[:, :, ~free] = 0.0
        r = np.where(low, target - v, 0.0)
        M = J @ np.transpose(J, (0, 2, 1))
        M[:, np.arange(K), np.arange(K)] += 1e-9 + (~low)
        y = np.linalg.solve(M, r[:, :, None])[:, :, 0]
        d = np.einsum("pk,pkn->pn", y, J)
        step = np.abs(d).max(axis=1)
        d *= np.minimum(1.0, GN_RHO / np.maximum(step, 1e-300))[:, None]
        x = np.clip(X[act] + d, bounds.lo, bounds.hi)
        if bounds.side_free.any():
            sf = bounds.side_free[None, :] & (np.abs(x) < rmin)
            x = np.where(sf, np.where(X[act] >= 0, rmin, -rmin), x)
        X[act] = x
    out: list[list[np.ndarray]] = []
    for i in range(len(patterns)):
        rows = [X[i * starts + k].reshape(n, m) * R for k in range(starts) if done[i * starts + k]]
        out.append(rows)
    return out


def _lowest(vals: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k smallest finite values (all when fewer)."""
    idx = np.flatnonzero(np.isfinite(vals))
    if len(idx) <= k:
        return idx
    return idx[np.argpartition(vals[idx], k - 1)[:k]]


def _select(vals: np.ndarray, G: np.ndarray, width: np.ndarray, cap: int, mode: str) -> np.ndarray:
    """Rows that can matter inside the box (width = per-entry max |Δ|)."""
    spread = np.abs(G) @ width
    if mode == "obj":
        lower, upper = vals - spread, vals + spread
        cand = np.flatnonzero(lower <= upper.min())
        order = cand[np.argsort(lower[cand])]
    else:
        lower = vals - spread
        cand = np.flatnonzero(lower < 0)
        order = cand[np.argsort(lower[cand])]
    if len(order) == 0:
        order = np.array([int(np.argmin(vals))])
    return order[:cap]


def _slp(x: np.ndarray, obj: Callable, con: Callable | None, bounds: _Bounds, *, max_iter: int,
         stop_at: float | None, deadline: float | None, rho: float = RHO_START, stall_iters: int = 6,
         rel_stall: float = None):
    """Maximise min_k obj_k(x) s.t. con_k(x) ≥ 0 by trust-region SLP.

    ``obj(x, grads)`` / ``con(x, grads)`` return (values, grad_fn) where
    grad_fn(rows) gives the gradient rows. Returns (x, value, iterations).
    """
    fv, fgrad = obj(x)
    f = float(fv.min())
    hist = [f]
    it = 0
    while it < max_iter and rho > RHO_MIN:
        if stop_at is not None and f >= stop_at:
            break
        if deadline is not None and time.monotonic() > deadline:
            break
        it += 1
        L, U = bounds.box(x, rho)
        width = np.maximum(np.abs(L), np.abs(U))
        # objective rows: gradients only for the lowest values, then keep those that can matter
        pre = _lowest(fv, PRESELECT * MAX_OBJ_ROWS)
        Gp = fgrad(pre)
        sel = _select(fv[pre], Gp, width, MAX_OBJ_ROWS, "obj")
        A, c = Gp[sel], fv[pre][sel]
        E = e = None
        if con is not None:
            cv, cgrad = con(x)
            cpre = _lowest(cv, PRESELECT * MAX_CON_ROWS)
            Cp = cgrad(cpre)
            csel = _select(cv[cpre], Cp, width, MAX_CON_ROWS, "con")
            csel = csel[(cv[cpre][csel] - np.abs(Cp[csel]) @ width) < 0]
            if len(csel):
                E, e = Cp[csel], cv[cpre][csel]
        sol = _solve_maxmin(A, c, L, U, E, e)
        if sol is None:
            rho *= 0.25
            continue
        d, t = sol
        pred = t - f
        if pred <= 1e-12 * max(1.0, abs(f)):
            rho *= 0.25
            if np.abs(d).max() < 0.5 * rho:   # interior optimum of the model: converged
                break
            continue
        xn = x + d
        # keep exactly inside the bounds (the LP solution may overshoot by ~1e-9)
        xn = np.clip(xn, bounds.lo, bounds.hi)
        fvn, fgradn = obj(xn)
        fn = float(fvn.min())
        feas = True
        if con is not None:
            cvn, _ = con(xn, want_grad=False)
            feas = bool((cvn >= 0).all())
        ratio = (fn - f) / pred
        if feas and ratio >= ETA_ACCEPT:
            x, fv, fgrad, f = xn, fvn, fgradn, fn
            hist.append(f)
            if ratio >= ETA_GROW and np.abs(d).max() >= 0.9 * rho:
                rho = min(rho * 2.0, 1.0)
            elif ratio < 0.25:
                rho *= 0.5
            if len(hist) > stall_iters:
                old = hist[-stall_iters - 1]
                if f - old <= (REL_STALL if rel_stall is None else rel_stall) * max(abs(f), 1e-9) \
                        and stop_at is None:
                    break
        else:
            rho *= 0.25 if not feas else 0.35
    return x, f, it


def _sqp_polish(x0: np.ndarray, fac: "_Facets", sets: np.ndarray, sig: np.ndarray, shift: float,
                need: float, bounds: _Bounds, n: int, m: int, *, rounds: int = 3, max_iter: int = 200,
                all_rows: bool = False):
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
    fault-tolerant capacity exactly, not a local model. Returns (x, value, SLSQP iterations).
    """
    from scipy.optimize import minimize

    def true_val(x):
        return float(fac.evaluate(x.reshape(n, m))[0].min())

    def feasible(x):
        if not len(sets):
            return True
        D = _minors_and_grads(x.reshape(n, m), sets, grads=False)[0]
        return bool((sig * D >= need).all())

    x_best, f_best = x0.copy(), true_val(x0)
    extra, cap = SPLIT_EXTRA, SQP_ROWS
    if all_rows and fac.f and 2 * len(fac.hyper) * comb(m, fac.f) <= SQP_ALL_ROWS:
        extra, cap = m, SQP_ALL_ROWS
    iters = 0
    for _ in range(rounds):
        B0 = x_best.reshape(n, m)
        vals, aux = fac.evaluate_split(B0, extra) if fac.f else fac.evaluate(B0)
        fin = np.flatnonzero(np.isfinite(vals))
        order = fin[np.argsort(vals[fin], kind="stable")][:cap]
        s_sets, s_sig = sets, sig
        co = aux[2](order) if callable(aux[2]) else aux[2][order]
        hid = aux[3][order] if len(aux) > 3 else order % len(fac.hyper)
        L, U = bounds.box(x_best, 2.0)
        fr = np.flatnonzero(U - L > 1e-15)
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
            key = z.tobytes()
            if key not in vcache:
                B = full(z).reshape(n, m)
                g, ax = fac.fixed_rows(B, co, hid)
                cv = [g - z[-1]]
                if len(s_sets):
                    cv.append(s_sig * _minors_and_grads(B, s_sets, grads=False)[0] - shift)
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
                    GD = _minors_and_grads(B, s_sets)[1]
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
                               options={"maxiter": max_iter, "ftol": 1e-16})
        except (ValueError, np.linalg.LinAlgError):      # pragma: no cover - defensive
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
        if gain <= 1e-15 * max(1.0, abs(fx)):
            break
    return x_best, f_best, iters


# ------------------------------------------------------------------ API
OBJECTIVES = ("capacity", "margin", "torque_box")


def _norm_pattern(pattern, n: int, m: int) -> dict[tuple[int, ...], int]:
    if pattern is None:
        return {}
    out = {}
    for S, s in dict(pattern).items():
        S = tuple(int(i) for i in S)
        if len(S) != n or list(S) != sorted(set(S)) or S[0] < 0 or S[-1] >= m:
            raise InputError(f"pattern: minor {S!r} must be {n} distinct increasing tendon indices in 0..{m - 1}")
        if s not in (1, -1):
            raise InputError(f"pattern: sign of D{label(S, m)} must be +1 or -1, got {s!r}")
        out[S] = int(s)
    return out


def _round_float(Bf: np.ndarray, digits: int | None, r_max: float, r_min: float, mask: np.ndarray | None,
                 fixed_min: float) -> np.ndarray:
    """:func:`_round_matrix` in floating point (to pre-screen precisions cheaply)."""
    if digits is None:
        q = Bf.copy()
    else:
        unit = r_max / 10 ** digits
        q = np.round(Bf / unit) * unit
    q = np.clip(q, -r_max, r_max)
    ch = np.full(Bf.shape, "*") if mask is None else mask
    lo = max(r_min, fixed_min)
    q = np.where(ch == "0", 0.0, q)
    q = np.where((ch == "+") & (q < lo), lo, q)
    q = np.where((ch == "-") & (q > -lo), -lo, q)
    small = (ch == "*") & (r_min > 0) & (np.abs(q) < r_min)
    return np.where(small, np.where(Bf >= 0, r_min, -r_min), q)


def _round_matrix(Bf: np.ndarray, digits: int | None, r_max: Fraction, r_min: Fraction, mask: np.ndarray | None,
                  fixed_min: Fraction) -> tuple[tuple[Fraction, ...], ...]:
    """Round entries to ``digits`` decimals of r_max (None: each float's shortest decimal, i.e.
    the float itself), then clip exactly into limits and mask."""
    n, m = Bf.shape
    unit = None if digits is None else r_max / 10 ** digits
    rows = []
    for i in range(n):
        row = []
        for j in range(m):
            ch = "*" if mask is None else mask[i, j]
            x = Bf[i, j]
            if ch == "0":
                row.append(Fraction(0))
                continue
            q = to_fraction(float(x)) if unit is None else Fraction(round(x / float(unit))) * unit
            if q > r_max:
                q = r_max
            if q < -r_max:
                q = -r_max
            lo = max(r_min, fixed_min) if ch in "+-" else r_min
            if ch == "+" and q < lo:
                q = lo
            elif ch == "-" and q > -lo:
                q = -lo
            elif ch == "*" and r_min > 0 and abs(q) < r_min:
                q = r_min if x >= 0 else -r_min
            row.append(q)
        rows.append(tuple(row))
    return tuple(rows)


def realise(pattern, n: int, m: int, *, margin: float | None = None, radius_max: float = 1.0,
            radius_min: float = 0.0, routing=None, limits: Limits = Limits(), faults: int = 1,
            objective: str = "capacity", torque_box=None, seed: int = 0, starts: int = 8,
            time_limit: float | None = None, max_iter: int = 200, initial=None,
            sqp_iters: int = SQP_ITERS, sqp_rounds: int = SQP_ROUNDS, screen: bool = False,
            progress: Callable[[str], None] | None = None) -> Realisation:
    """Find a structure matrix with the given minor signs, margins and limits.

    Parameters
    ----------
    pattern : dict mapping sorted 0-based column tuples to ±1 (some or all
        n×n minors), or None/{} for no sign constraint (then the matrix is
        optimised for ``objective`` alone, with its sign pattern re-read at
        every step).
    n, m : joints and tendons.
    margin : δ, the smallest |D_S| required on the pattern's minors
        (default 1 % of r_max^n).
    radius_max, radius_min : |b_ij| ≤ r_max; nonzero entries |b_ij| ≥ r_min.
    routing : mask, ``"+0-;++0;..."`` or an (n, m) array of + - 0 *.
    limits : tension limits for the capacity figures.
    faults : failures f for the fault-tolerant capacity.
    objective : ``"capacity"`` (maximise the fault-tolerant capacity keeping
        the pattern with margin δ), ``"margin"`` (maximise the minor margin),
        ``"torque_box"`` (maximise the scale of the box |τ_i| ≤ s·torque_box_i).
    seed, starts : random starts are reproducible for a seed.
    time_limit : seconds; the best verified result so far is returned.
    initial : optional float matrix (or several, shape (k, n, m)) to start from, tried first.
    screen : a screening run: stop after the starts, without the final polish, rounding or exact
        check; status ``"screened"`` with the best float matrix in ``float_matrix`` and its float
        figures (a ranking, not a design).
    sqp_iters, sqp_rounds : with every minor's sign given, SLSQP iterations per round, and
        rounds, of each start's second-order polish (0 iterations: none). Otherwise (and when
        a full run, ``max_iter`` >= 100, gives its starts fewer than SQP_ITERS) only the best
        start is polished, to convergence.

    Returns
    -------
    Realisation (never raises for an unrealisable pattern: that is a status).

    Examples
    --------
    >>> from synth.criteria.named import NAMED_PATTERNS
    >>> r = realise(NAMED_PATTERNS["(10)"][2], 2, 5, starts=2)
    >>> r.status, r.verification.ok
    ('realised', True)
    """
    t0 = time.monotonic()
    deadline = None if time_limit is None else t0 + float(time_limit)
    say = progress or (lambda s: None)
    if not (isinstance(n, int) and isinstance(m, int)) or n < 1 or m < n:
        raise InputError(f"realise: need whole numbers 1 <= n <= m, got n={n!r}, m={m!r}")
    if objective not in OBJECTIVES:
        raise InputError(f"realise: objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if not (isinstance(radius_max, (int, float)) and math.isfinite(radius_max) and radius_max > 0):
        raise InputError(f"--radius-max: must be a positive number, got {radius_max!r}")
    if not (isinstance(radius_min, (int, float)) and math.isfinite(radius_min) and 0 <= radius_min <= radius_max):
        raise InputError(f"--radius-min: must be between 0 and --radius-max ({radius_max}), got {radius_min!r}")
    if margin is not None and not (isinstance(margin, (int, float)) and math.isfinite(margin) and margin >= 0):
        raise InputError(f"--margin: must be a number >= 0, got {margin!r}")
    if not isinstance(faults, int) or faults < 0 or faults > m - n:
        raise InputError(f"--faults: must be a whole number in 0..{m - n} (m - n) for {n} joints and {m} tendons, "
                         f"got {faults!r}")
    limits = limits.validate("limits")
    box = None
    if objective == "torque_box":
        if torque_box is None:
            raise InputError("torque_box: objective 'torque_box' needs the required torque per joint, e.g. [1, 0.5, 0.2]")
        box = np.asarray(torque_box, dtype=float).ravel()
        if box.shape != (n,) or not np.all(np.isfinite(box)) or (box < 0).any() or not (box > 0).any():
            raise InputError(f"torque_box: give {n} finite non-negative torques, not all zero; got {torque_box!r}")
    pat = _norm_pattern(pattern, n, m)
    mask = parse_routing(routing, n, m)
    starts = max(1, int(starts))

    def result(status, **kw):
        base = dict(status=status, dof=n, tendons=m, pattern=pat, matrix=None, minor_margin=None,
                    capacity_radius=None, fault_tolerant_capacity=None, torque_box_scale=None,
                    objective=objective, faults=faults, limits=limits, seed=seed, starts_tried=0,
                    iterations=0, seconds=time.monotonic() - t0, message="")
        base.update(kw)
        return Realisation(**base)

    gp = grassmann_plucker_violation(pat, n, m) if pat else None
    if gp is not None:
        A, a, b, c, d = gp
        Al = [i + 1 for i in A]
        return result("not_chirotope", gp_violation=gp,
                      message=f"not a chirotope: the Grassmann–Plücker relation for A={Al}, "
                              f"(a,b,c,d)=({a + 1},{b + 1},{c + 1},{d + 1}) has three terms of one sign, "
                              "so no real matrix has this sign pattern")

    # ---------------- internal units: r_max = 1, t_max = 1
    R = float(radius_max)
    rmin = float(radius_min) / R
    tmin, tmax = limits.tension_min / limits.tension_max, 1.0
    delta_user = float(margin) if margin is not None else DEFAULT_MARGIN_FRACTION * R ** n
    delta = delta_user / R ** n
    N = n * m
    bounds, fixed_min = _make_bounds(n, m, rmin, mask)
    lo, hi = bounds.lo, bounds.hi

    sets = np.array(list(pat.keys()), dtype=np.int64).reshape(-1, n)
    sig = np.array(list(pat.values()), dtype=float)
    fac = _Facets(n, m, faults, tmin, tmax, box)

    def sign_rows(x, want_grad=True, shift=0.0):
        B = x.reshape(n, m)
        D = _minors_and_grads(B, sets, grads=False)[0]
        vals = sig * D - shift
        if not want_grad:
            return vals, None

        def grad(rows):
            rows = np.arange(len(sets)) if rows is None else np.asarray(rows)
            return sig[rows, None] * _minors_and_grads(B, sets[rows])[1]
        return vals, grad

    fac_reach = _Facets(n, m, faults, max(tmin, SURROGATE_TMIN), tmax, box)

    def cap_rows(x, want_grad=True, fac=fac):
        B = x.reshape(n, m)
        vals, aux = fac.evaluate_split(B, SPLIT_EXTRA) if SPLIT_EXTRA else fac.evaluate(B)
        cache = {}

        def grad(rows):
            if rows is None:
                if "all" not in cache:
                    cache["all"] = fac.gradients(B, np.arange(len(vals)), vals, aux)
                return cache["all"]
            return fac.gradients(B, np.asarray(rows), vals, aux)
        return vals, grad

    def reach_rows(x, want_grad=True):
        # Surrogate while B is not yet f-fault tolerant. For a facet (hyperplane S, side s) let
        # v_j be the signed distances of the other tendons (facing side > 0), sorted v_(1) ≥ v_(2)
        # ≥ …, and P the number facing. The value Σ_{i = f+1}^{max(P, f+1)} v_(i) is the facing
        # distance left after the worst f failures, or (minus) the distance the nearest tendons
        # behind must still travel to cross; it is continuous, > 0 exactly when this facet
        # survives every f failures, and never flat where it is negative. Divided by Σ_j |v_j|
        # it is unchanged by scaling B or flattening its columns, which would otherwise pull
        # negative values towards 0.
        B = x.reshape(n, m)
        u = fac_reach.normals(B)
        nu = np.linalg.norm(u, axis=1)
        Hn = len(u)
        ok = nu > 1e-12 * max(float(np.abs(B).max()), 1e-300) ** (n - 1)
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
        fin = np.concatenate([ok, ok]) & (A > 1e-300)
        r = np.where(fin, g / np.where(fin, A, 1.0), np.inf)
        aux = (u, ph, co)
        sgc = np.concatenate([np.sign(q), np.sign(q)])

        def g2(rows):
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
        return r, g2

    rng_master = np.random.SeedSequence(seed)
    full_pattern = len(sets) == comb(m, n)

    free_layout = mask is None or bool((mask == "*").all())
    use_cyclic = not pat and free_layout and objective != "margin"

    inits = [] if initial is None else list(np.asarray(initial, float).reshape(-1, N))
    inits = [np.clip(x0 / R, lo, hi) for x0 in inits]

    def start_point(k):
        if k < len(inits):
            return inits[k].copy()
        if use_cyclic and k == len(inits):
            return cyclic_start(n, m, max(rmin, 0.0)).ravel()
        rng = np.random.default_rng(rng_master.spawn(k + 1)[k])
        mag = rng.uniform(max(rmin, 0.2), 1.0, N)
        sgn = np.where(rng.random(N) < 0.5, -1.0, 1.0)
        x = mag * sgn
        if mask is not None:
            fl = mask.ravel()
            x[fl == "0"] = 0.0
            x[fl == "+"] = np.maximum(np.abs(x[fl == "+"]), fixed_min)
            x[fl == "-"] = -np.maximum(np.abs(x[fl == "-"]), fixed_min)
        return x

    best = None        # (score, x)
    total_it = 0
    tried = 0
    phase1_best = -np.inf
    successes = 0
    for k in range(PHASE1_TRIES * starts):
        if successes >= starts:
            break
        if deadline is not None and time.monotonic() > deadline and (best is not None or k > 0):
            break
        tried += 1
        x = start_point(k)
        if len(sets):
            stop = None if objective == "margin" else delta * 1.5 + 1e-9
            x, t, it = _feasibility(x, lambda z: sign_rows(z), bounds, delta * 1.5 + 1e-9, max_iter=max_iter,
                                    deadline=deadline)
            total_it += it
            if t < delta * 1.5 or objective == "margin":
                x, t, it = _slp(x, lambda z, want_grad=True: sign_rows(z, want_grad), None, bounds,
                                max_iter=max_iter, stop_at=stop, deadline=deadline)
                total_it += it
            phase1_best = max(phase1_best, t)
            say(f"start {k + 1}: minor margin {t * R ** n:.4g} after {it} LP(s)")
            if t < delta * (1 + 1e-6):
                continue
        successes += 1
        if objective == "margin":
            score = sign_rows(x, False)[0].min() if len(sets) else 0.0
        else:
            con = (lambda z, want_grad=True: sign_rows(z, want_grad, shift=delta * 1.02)) if len(sets) else None
            if con is not None and (con(x, False)[0] < 0).any():
                # step back inside the strict margin region is not needed; tolerate the phase-1 point
                con = (lambda z, want_grad=True: sign_rows(z, want_grad, shift=delta))
            if fac.evaluate(x.reshape(n, m))[0].min() <= REACH_FT:
                # not yet f-fault tolerant: with t_min = 0 a facet with no tendon left on its far
                # side has value 0 and no gradient; a positive t_min makes the far-side tendons
                # count (value < 0, slope towards crossing) and only lowers every value.
                x, _, it = _slp(x, reach_rows, con, bounds, max_iter=max_iter, stop_at=REACH_RATIO,
                                deadline=deadline)
                total_it += it
            if full_pattern:
                # every minor's sign is fixed, so every tendon's side of every facet is too and the
                # facet rows are smooth on the whole feasible set: go straight to the SQP
                score, it = float(fac.evaluate(x.reshape(n, m))[0].min()), 0
            else:
                x, score, it = _slp(x, cap_rows, con, bounds, max_iter=max_iter, stop_at=None, deadline=deadline)
                total_it += it
            if full_pattern and sqp_iters and (deadline is None or time.monotonic() < deadline):
                xq, sq, nq = _sqp_polish(x, fac, sets, sig, delta * 1.02, delta * 1.01, bounds, n, m,
                                         rounds=sqp_rounds, max_iter=sqp_iters, all_rows=full_pattern)
                total_it += nq
                it += nq
                if sq > score:
                    x, score = xq, sq
            say(f"start {k + 1}: {'fault-tolerant capacity' if box is None else 'torque-box scale'} "
                f"{score * R * limits.tension_max:.4g} after {it} LP(s)")
        if best is None or score > best[0]:
            best = (score, x)
        if not len(sets) and objective == "margin":
            break

    if best is None:
        msg = (f"no matrix found with the pattern's {len(pat)} minor signs at margin δ = {delta_user:.4g} "
               f"within |b_ij| <= {R:g}" + (" and the routing mask" if mask is not None else "")
               + f" from {tried} start(s); best worst signed minor {phase1_best * R ** n:.4g}")
        if deadline is not None and time.monotonic() > deadline:
            msg += " (time limit reached)"
        return result("not_realised", starts_tried=tried, iterations=total_it, message=msg)

    if screen:
        xb = best[1].reshape(n, m)
        msets = sets if len(sets) else minor_index(n, m).sets
        mg = float(np.abs(_minors_and_grads(xb, msets, grads=False)[0]).min())
        return result("screened", float_matrix=xb * R, minor_margin=mg * R ** n,
                      fault_tolerant_capacity=(float(best[0]) * R * limits.tension_max
                                               if objective == "capacity" else None),
                      starts_tried=tried, iterations=total_it,
                      message=f"screening run: float matrix, not rounded or checked exactly, after {total_it} "
                              f"iteration(s)")

    # ---------------- round to short decimals and re-check exactly
    if (objective != "margin" and max_iter >= 100 and (not full_pattern or 0 < sqp_iters < SQP_ITERS)
            and (deadline is None or time.monotonic() < deadline)):
        # polish the winner to convergence, so that rounding, not the optimiser, sets the last digits
        p_sets, p_sig, floor_margin = sets, sig, None
        if not len(sets):
            # no pattern (direct mode): the polish keeps the winner's signs on the minors near the
            # margin (all 11 440 at (7,16) would swamp SLSQP), and is refused if any other minor
            # falls below the margin the winner had
            all_sets = minor_index(n, m).sets
            D0 = _minors_and_grads(best[1].reshape(n, m), all_sets, grads=False)[0]
            near = np.flatnonzero(np.abs(D0) < POLISH_NEAR * delta)
            p_sets, p_sig = all_sets[near], np.sign(D0[near])
            floor_margin = min(float(np.abs(D0).min()), delta)
        xq, sq, nq = _sqp_polish(best[1], fac, p_sets, p_sig, delta * 1.02, delta * 1.01, bounds, n, m,
                                 rounds=POLISH_ROUNDS, max_iter=POLISH_ITERS, all_rows=full_pattern)
        total_it += nq
        if floor_margin is not None and sq > best[0]:
            Dq = _minors_and_grads(np.asarray(xq).reshape(n, m), all_sets, grads=False)[0]
            if np.abs(Dq).min() < floor_margin * (1 - 1e-9):
                sq = -np.inf          # it bought capacity by letting a minor collapse: keep the winner
        if sq > best[0]:
            best = (sq, xq)
    xf = best[1].reshape(n, m)
    target = best[0]
    # entries that are nearly 0 are tried as exact zeros first (a tendon that skips the joint)
    snap = np.abs(xf) < SNAP_ZERO
    if mask is not None:
        snap &= (mask == "*")
    snap &= rmin == 0
    variants = [np.where(snap, 0.0, xf), xf] if snap.any() else [xf]
    at_bound = (np.abs(np.abs(xf) - 1.0) < SNAP_BOUND) & (np.abs(xf) != 1.0)
    if at_bound.any():
        variants = [np.where(at_bound, np.sign(v), v) for v in variants] + variants
    Rf = to_fraction(float(radius_max))
    rminf = to_fraction(float(radius_min))
    fminf = max(rminf, Rf * to_fraction(MASK_MIN_FRACTION))
    chosen = None
    floor = target - ROUND_LOSS * max(abs(target), 1e-6)
    snap_floor = target - SNAP_LOSS * max(abs(target), 1e-6)

    def acceptable(Mf, fl):
        if len(sets):
            D = _minors_and_grads(Mf, sets, grads=False)[0]
            if (sig * D < delta * (1 - 1e-9) + 1e-15).any():
                return False
        return objective == "margin" or fac.evaluate(Mf)[0].min() >= fl

    # the fewest decimals that keep the pattern, the margin and the objective (to ROUND_LOSS);
    # the last level (None) keeps each float's own shortest decimal: the optimised matrix itself,
    # where entries just inside ±r_max may snap onto it within SNAP_LOSS
    snapped = {id(v) for v in variants[:len(variants) // 2]} if at_bound.any() else set()
    for digits, xv in ((d, v) for d in ROUND_DIGITS + (None,) for v in variants):
        fl = snap_floor if (digits is None and id(xv) in snapped) else floor
        if not acceptable(_round_float(xv * R, digits, R, float(radius_min), mask, float(fminf)) / R, fl):
            continue        # cheap float pre-check; the exact rationals are built only for a candidate
        M = _round_matrix(xv * R, digits, Rf, rminf, mask, fminf)
        if acceptable(np.array([[float(q) for q in r] for r in M]) / R, fl):
            chosen = M
            break
    if chosen is None:
        return result("not_realised", starts_tried=tried, iterations=total_it,
                      message="the optimised matrix could not be rounded without losing the pattern or the margin")
    ver = verify_signs([list(r) for r in chosen], pat) if pat else Verification(True, ("no signs asked",))
    if not ver.ok:
        return result("not_realised", starts_tried=tried, iterations=total_it, verification=ver,
                      message="rounded matrix failed the exact sign check: " + "; ".join(ver.problems))
    from synth.analysis.capacity import capacity_profile
    from synth.signs.minors import compute_minors

    Bx = [list(r) for r in chosen]
    Bf = np.array([[float(q) for q in r] for r in chosen])
    mn = compute_minors(Bx, Bf)
    if pat:
        pos = [mn.index.position(S) for S in pat]
        margin_val = float(np.abs(mn.values[pos]).min())
    else:
        margin_val = float(np.abs(mn.values).min())
    cap = capacity_profile(Bf, limits.tension_min, limits.tension_max, faults, mn.values, mn.signs)
    boxscale = None
    if box is not None:
        boxscale = fault_tolerant_capacity_fast(Bf, faults, limits.tension_min, limits.tension_max, box)
    msg = (f"realised with minor margin {margin_val:.4g} (asked {delta_user:.4g}); "
           f"fault-tolerant capacity {cap.fault_tolerant_capacity:.4g} after {total_it} LP(s), {tried} start(s)")
    return result("realised", matrix=chosen, minor_margin=margin_val, capacity_radius=cap.capacity_radius,
                  fault_tolerant_capacity=cap.fault_tolerant_capacity, torque_box_scale=boxscale,
                  starts_tried=tried, iterations=total_it, verification=ver, message=msg)
