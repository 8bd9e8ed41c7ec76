"""The two LPs of the trust-region SLP, and the backends that solve them.

Both LPs are small and dense (Δ: the n·m entry changes, one row per linearised minor or facet):

- ``maxmin``: max t  s.t.  A Δ + c ≥ t,  E Δ + e ≥ 0,  L ≤ Δ ≤ U  (margin and capacity steps);
- ``penalty``: max Σ s  s.t.  s ≤ A Δ + c,  s ≤ cap,  L ≤ Δ ≤ U  (the exact-penalty
  feasibility step: every wrong sign counts).

Each returns ``(Δ, value)`` or None when the LP has no solution (infeasible or unbounded: the
caller shrinks its trust region). Backends (``RealiseSettings.lp_backend``):

``"clarabel"`` (default)
    the LP handed straight to Clarabel (fixed entries eliminated, dense CSC built directly);
``"cvxpy"``
    the same LPs as DPP-compiled cvxpy problems, re-solved with new Parameters (one compilation
    per shape; the row count is bucketed so that few shapes get compiled). Same solver, so the
    tests check that both agree; cvxpy's per-solve canonicalisation costs more than the ~1 ms
    solve, so the direct path is several times faster.

A new backend is a class with ``maxmin`` and ``penalty`` methods of these signatures, added to
:data:`LP_BACKENDS`. Solver statuses come back through an explicit table; anything not in it is a
:class:`synth.errors.SolverError`, never a silent guess.
"""
from __future__ import annotations

import warnings

import numpy as np

from synth.errors import InputError, SolverError
from synth.tolerances import FREE_TOL

#: Clarabel's iteration cap for one LP (they converge in 10–30 interior-point iterations).
CLARABEL_MAX_ITER = 100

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


def free_entries(L: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Indices of the entries whose step interval [L, U] is not a point."""
    return np.flatnonzero(U - L > FREE_TOL)


class ClarabelLP:
    """The LPs handed straight to Clarabel: min qᵀz s.t. G z ≤ h, fixed entries eliminated."""

    name = "clarabel"

    def __init__(self):
        self._zero_p: dict[int, object] = {}

    def _min(self, q: np.ndarray, G: np.ndarray, h: np.ndarray):
        """min qᵀz s.t. G z ≤ h; (z, value) or None when not solved."""
        import clarabel
        import scipy.sparse as sps

        st = clarabel.DefaultSettings()
        st.verbose = False
        st.max_iter = CLARABEL_MAX_ITER
        nz = len(q)
        if nz not in self._zero_p:
            self._zero_p[nz] = sps.csc_matrix((nz, nz))
        solver = clarabel.DefaultSolver(self._zero_p[nz], q, _dense_csc(G), h,
                                        [clarabel.NonnegativeConeT(len(h))], st)
        sol = solver.solve()
        status = _CLARABEL_STATUS.get(str(sol.status).split(".")[-1])
        if status is None:
            raise SolverError(f"Clarabel returned status {sol.status} for a trust-region LP")
        if status != "optimal":
            return None
        z = np.asarray(sol.x, float)
        return z, float(q @ z)

    def maxmin(self, A, c, L, U, E=None, e=None):
        """max t s.t. A Δ + c ≥ t, E Δ + e ≥ 0, L ≤ Δ ≤ U → (Δ, t) or None."""
        fr = free_entries(L, U)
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
        out = self._min(q, np.vstack(rows), np.concatenate(rhs))
        if out is None:
            return None
        z, _ = out
        d = base.copy()
        d[fr] = np.clip(z[:nf], L[fr], U[fr])
        return d, float(z[-1])

    def penalty(self, A, c, cap, L, U):
        """max Σ s s.t. s ≤ A Δ + c, s ≤ cap, L ≤ Δ ≤ U → (Δ, Σ s) or None."""
        fr = free_entries(L, U)
        base = L.copy()
        base[fr] = 0.0
        nf, K = len(fr), len(A)
        IK = np.eye(K)
        I = np.eye(nf)
        G = np.vstack([np.hstack([-A[:, fr], IK]), np.hstack([np.zeros((K, nf)), IK]),
                       np.hstack([I, np.zeros((nf, K))]), np.hstack([-I, np.zeros((nf, K))])])
        h = np.concatenate([c + A @ base, cap, U[fr], -L[fr]])
        q = np.concatenate([np.zeros(nf), -np.ones(K)])
        out = self._min(q, G, h)
        if out is None:
            return None
        z, val = out
        d = base.copy()
        d[fr] = np.clip(z[:nf], L[fr], U[fr])
        return d, -val


def _solve_cvxpy(prob, what: str) -> bool:
    """Solve a compiled cvxpy problem with Clarabel; True if solved, False if it has no solution."""
    import cvxpy as cp

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")   # "inaccurate" is handled by the step test
            prob.solve(solver=cp.CLARABEL, ignore_dpp=False)
    except cp.error.SolverError:
        return False
    if prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return True
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
        return False
    raise SolverError(f"Clarabel returned status {prob.status!r} for a {what}")


class _MaxMinProblem:
    """max t  s.t.  A Δ + c ≥ t,  E Δ + e ≥ 0,  L ≤ Δ ≤ U  (cvxpy Parameters, DPP)."""

    def __init__(self, N: int, K: int, K1: int):
        import cvxpy as cp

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
        if not _solve_cvxpy(self.prob, "trust-region LP") or self.d.value is None:
            return None
        return np.asarray(self.d.value, float), float(self.t.value)


class _PenaltyProblem:
    """max Σ s  s.t.  s ≤ A Δ + c,  s ≤ cap,  L ≤ Δ ≤ U  (the exact-penalty feasibility LP)."""

    def __init__(self, N: int, K: int):
        import cvxpy as cp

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
        self.A.value, self.c.value, self.cap.value = A, c, cap
        self.L.value, self.U.value = L, U
        if not _solve_cvxpy(self.prob, "feasibility LP") or self.d.value is None:
            return None
        return np.asarray(self.d.value, float), float(self.prob.value)


def _bucket(k: int) -> int:
    """Round a row count up so that few problem shapes get compiled."""
    if k <= 8:
        return 8
    b = 8
    while b < k:
        b = int(b * 1.5) + 1
    return b


class CvxpyLP:
    """The LPs as DPP-compiled cvxpy problems (a cache of compiled shapes, the oldest dropped)."""

    name = "cvxpy"
    #: Compiled problem shapes kept.
    cache_size = 24

    def __init__(self):
        self._cache: dict[tuple, object] = {}

    def _get(self, key: tuple, make):
        if key not in self._cache:
            if len(self._cache) > self.cache_size:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = make()
        return self._cache[key]

    def maxmin(self, A, c, L, U, E=None, e=None):
        K = _bucket(len(A))
        K1 = 0 if E is None else _bucket(len(E))
        N = len(L)
        return self._get(("maxmin", N, K, K1), lambda: _MaxMinProblem(N, K, K1)).solve(A, c, L, U, E, e)

    def penalty(self, A, c, cap, L, U):
        N, K = len(L), len(A)
        return self._get(("sum", N, K), lambda: _PenaltyProblem(N, K)).solve(A, c, cap, L, U)


#: The LP backends by name (``RealiseSettings.lp_backend``).
LP_BACKENDS = {"clarabel": ClarabelLP(), "cvxpy": CvxpyLP()}


def lp_backend(name: str):
    """The backend called ``name`` (an unknown name is an :class:`InputError`).

    >>> lp_backend("clarabel").name
    'clarabel'
    """
    if name not in LP_BACKENDS:
        raise InputError(f"lp_backend: expected one of {', '.join(LP_BACKENDS)}, got {name!r}",
                         params=("lp_backend",))
    return LP_BACKENDS[name]
