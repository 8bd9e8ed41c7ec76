"""The second method, for structure matrices too big for the exact hyperplane test.

The hyperplane test costs C(m, n−1)·(m−n+1); a 23-joint, 39-tendon hand has
10¹¹ hyperplanes. This method scales with m and n instead:

* **Controllability** — rank B = n (exact) and an LP for ξ ≥ 1 with Bξ = 0;
  the float vertex is turned into an exact positive null vector
  (:func:`synth.verify.certificates.positive_null_vector`). Otherwise a witness
  y ≠ 0 with yᵀb_j ≤ 0 for every j: the LP vertex of {Bᵀy ≤ 0, −1ᵀBᵀy = 1}
  has n−1 tight independent columns, and their exact normal (rational null
  space) is the witness, re-checked exactly.
* **Fault-tolerance level** — the surviving tendons fail to positively span
  exactly when some y ≠ 0 has yᵀb_j ≤ 0 for all of them, so the smallest fatal
  failure set is min over y ≠ 0 of #{j : yᵀb_j > 0}. As a MILP (HiGHS through
  :func:`scipy.optimize.milp`), with columns scaled to unit length (a positive
  scaling changes no side), y in the box [−1, 1]ⁿ, binaries z_j::

      min Σ z_j   s.t.  c_jᵀy ≤ M_j z_j             (z_j = 0: tendon j on the closed − side)
                        p_j ≤ c_jᵀy + M_j (1 − z_j)  (p_j ≤ c_jᵀy for the tendons in F)
                        0 ≤ p_j ≤ M_j z_j,  Σ p_j ≥ η

  Before it, every failure set of size 1, 2, … is tried by LP while there are
  at most :data:`CLIMB_SETS` of them (each proved exactly), and an
  elastic-LP heuristic (Chinneck's, for maximum feasible subsystems) proposes
  a small fatal set; when that set is one larger than the sizes the climb
  cleared, it is the answer and the MILP does not run, otherwise the MILP is
  bounded by both (k+1 ≤ Σz ≤ |heuristic set| − 1).
  The last row excludes y = 0 (it needs Σ_{j∈F} c_jᵀy ≥ η > 0), so no strict
  inequality is needed: the rest lie on the closed side, which is all that
  fatality asks. The float answer is only a proposal: the set F it names is
  re-proved by an exact witness for the columns outside F (as for
  controllability), and the set reported is {j : yᵀb_j > 0} of that exact y
  (a subset of F). The lower side — no fatal set with fewer tendons — is
  proved by one LP per failure set of size |F| − 1 (fatality is monotone: a
  superset of a fatal set is fatal, so sets of size |F| − 1 cover all smaller
  ones) when there are at most :data:`MAX_LOWER_LPS` of them, each LP point
  made an exact positive null vector of the remaining columns, with their
  exact rank, in integer arithmetic (:class:`_ExactSurvivors`); beyond that
  the level rests on the MILP's optimality and the report says so. Should an LP find a
  smaller fatal set, it is proved exactly and the search continues below it.
* **Capacity per joint** — with tensions in [t_min, t_max], the largest
  positive and negative torque at joint i with the other joints' torques 0
  (max ±t s.t. Bξ = t·e_i), intact and after the worst single failure.
  Only failures of tendons that carry tension at the intact optimum can
  lower it when t_min = 0 (removing an idle tendon keeps the optimum
  feasible); with t_min > 0 every failure is tried.

The exact and LP methods agree on every matrix both can analyse (property
tests in ``tests/test_models_lp.py``).

>>> r = analyse_lp([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
>>> r.controllable, r.fault_tolerance, [j + 1 for j in r.smallest_fatal]
(True, 1, [1, 3])
>>> r.lower_bound
'exact'
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations
from math import comb
from typing import Any

import numpy as np

from synth.errors import InputError, SolverError
from synth.problem.design import Design, Limits, as_exact_matrix
from synth.signs import exact as X
from synth.tolerances import LP_TOL
from synth.verify.certificates import (
    check_positive_null_vector,
    check_witness,
    positive_null_vector,
)

#: Lower side proved by LPs when at most this many failure sets of size |F| − 1 exist
#: (about 1–2 ms each with HiGHS on these sizes: 10⁵ is a couple of minutes at worst).
MAX_LOWER_LPS = 100_000

#: The MILP's normalisation Σ p_j ≥ η with y in [−1, 1]ⁿ and unit columns. η must be small
#: next to what a box-bounded y reaches on a smallest fatal set's side (≥ 1 for a unit column
#: along an axis) and large next to the slack the big-M rows allow at HiGHS's feasibility
#: tolerance (M·tol ≤ √n·1e-7 ≈ 5e-7 for n = 23): 1e-2 is four orders above it. Measured on
#: random 23 × 39 matrices: η = 1e-4 with HiGHS's default 1e-6 named a set that was not fatal.
MILP_ETA = 1e-2

#: HiGHS's MIP feasibility tolerance (default 1e-6), see MILP_ETA.
MILP_FEAS_TOL = 1e-7

#: Failure sets tried one LP each before the MILP runs (all sets of size 1, 2, … while the
#: total stays within it): for 39 tendons, the 780 sets of size ≤ 2 (about 1 s with their
#: exact certificates). A fatal set found this way needs no MILP and no further lower side.
CLIMB_SETS = 1000

#: Normalisations tried by the elastic-LP heuristic before the MILP (about 30 ms each at
#: 23 × 39). On random 23 × 39 matrices of level 2 one in four to eight finds a fatal triple.
GREEDY_TRIES = 24

#: Largest n·m the LP method takes: its exact steps (rank, null space) are rational
#: eliminations, about a second at 23 × 39 and growing as n²m with the digits of the entries.
MAX_LP_ENTRIES = 20_000

#: Default time budget of :func:`analyse_lp` (s): past it the MILP and the lower-side LPs stop
#: and the report says the lower side rests on the MILP (``complete`` False).
DEFAULT_LP_TIME = 600.0

#: Default time budget of the MILP (s); its answer is re-proved either way.
MILP_TIME = 60.0


_BANNER_DONE = False


def _highs():
    """A silent ``highspy.Highs`` (the first one of a process prints a banner on fd 1: muted)."""
    global _BANNER_DONE
    import os
    import sys

    import highspy
    if not _BANNER_DONE:
        sys.stdout.flush()
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        _BANNER_DONE = True
    else:
        h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    return h


class _LP:
    """A HiGHS model kept between solves: min cᵀx, row_lo ≤ Ax ≤ row_hi, lo ≤ x ≤ hi.

    Changing bounds or costs and solving again starts from the last basis (a
    tendon failure is one column fixed at 0: a few simplex steps).
    """

    def __init__(self, A, c, lo, hi, row_lo, row_hi, integrality=None, options=None):
        import highspy
        import scipy.sparse as sp

        self.hs = highspy
        self.h = _highs()
        for k, v in (options or {}).items():
            self.h.setOptionValue(k, v)
        inf = highspy.kHighsInf
        fix = lambda v: np.clip(v, -inf, inf).astype(float)
        A = sp.csc_matrix(np.asarray(A, dtype=float))
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = A.shape[1], A.shape[0]
        lp.col_cost_ = np.asarray(c, dtype=float)
        lp.col_lower_, lp.col_upper_ = fix(np.asarray(lo, dtype=float)), fix(np.asarray(hi, dtype=float))
        lp.row_lower_, lp.row_upper_ = fix(np.asarray(row_lo, dtype=float)), fix(np.asarray(row_hi, dtype=float))
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = A.indptr, A.indices, A.data
        if integrality is not None:
            lp.integrality_ = [highspy.HighsVarType.kInteger if v else highspy.HighsVarType.kContinuous
                               for v in integrality]
        self.h.passModel(lp)
        self.inf = inf

    def bounds(self, j: int, lo: float, hi: float) -> None:
        self.h.changeColBounds(int(j), float(lo), self.inf if hi == np.inf else float(hi))

    def cost(self, c) -> None:
        self.h.changeColsCost(len(c), np.arange(len(c), dtype=np.int32), np.asarray(c, dtype=float))

    def row_bounds(self, i: int, lo: float, hi: float) -> None:
        self.h.changeRowBounds(int(i), -self.inf if lo == -np.inf else float(lo),
                               self.inf if hi == np.inf else float(hi))

    def solve(self) -> tuple[str, np.ndarray | None]:
        self.h.run()
        st = self.h.getModelStatus()
        S = self.hs.HighsModelStatus
        if st == S.kOptimal:
            return "optimal", np.array(self.h.getSolution().col_value)
        if st == S.kInfeasible:
            return "infeasible", None
        if st in (S.kUnbounded, S.kUnboundedOrInfeasible):
            return "unbounded", None
        if st in (S.kTimeLimit, S.kIterationLimit, S.kSolutionLimit, S.kInterrupt):
            sol = self.h.getSolution()
            ok = self.h.getInfo().primal_solution_status == 2      # a feasible point was found
            return "stopped", np.array(sol.col_value) if ok else None
        raise SolverError(f"HiGHS returned {self.h.modelStatusToString(st)}")


def _cols(B: X.Matrix, keep) -> X.Matrix:
    return [[row[j] for j in keep] for row in B]


def _linprog(*a, **k):
    from scipy.optimize import linprog
    return linprog(*a, **k)


def _independent_columns(M: np.ndarray, order, k: int) -> list[int] | None:
    """The first ``k`` columns of ``M`` in ``order`` that are linearly independent (greedy), or None."""
    chosen: list[int] = []
    for j in np.asarray(order).tolist():
        trial = chosen + [j]
        if np.linalg.matrix_rank(M[:, trial]) == len(trial):
            chosen = trial
        if len(chosen) == k:
            return chosen
    return None


def exact_witness_lp(B: X.Matrix, Bf: np.ndarray, keep: list[int] | None = None,
                     guess: np.ndarray | None = None) -> list[Fraction] | None:
    """An exact y ≠ 0 with yᵀb_j ≤ 0 for every kept column j, or None if none is found.

    Rank-deficient kept columns: an exact left null vector. Otherwise the LP
    vertex (or ``guess``) gives the most nearly tight columns; n−1 of them
    independent in floating point are made exact by the rational null space
    of their transposes, and the candidate (either sign) is checked exactly.
    """
    n, m = Bf.shape
    keep = list(range(m)) if keep is None else list(keep)
    sub = _cols(B, keep)
    Sf = Bf[:, keep]
    if not keep or np.linalg.matrix_rank(Sf) < n:
        if not keep:
            return [Fraction(1)] + [Fraction(0)] * (n - 1)
        ns = X.nullspace(X.transpose(sub))
        if ns:
            return ns[0]
    if n == 1:
        for c in ([Fraction(1)], [Fraction(-1)]):
            if check_witness(sub, c):
                return c
        return None
    cand_ys = []
    if guess is not None:
        cand_ys.append(np.asarray(guess, dtype=float))
    obj = np.random.default_rng(12345).normal(size=n)
    res = _linprog(obj, A_ub=Sf.T, b_ub=np.zeros(len(keep)), A_eq=-(Sf @ np.ones(len(keep)))[None, :],
                   b_eq=[1.0], bounds=[(None, None)] * n, method="highs-ds", options={"presolve": False})
    if res.status == 0:
        cand_ys.append(res.x)
    norms = np.maximum(np.linalg.norm(Sf, axis=0), 1e-300)
    for y in cand_ys:
        chosen = _independent_columns(Sf, np.argsort(np.abs(Sf.T @ y) / norms), n - 1)
        if chosen is None:
            continue
        ns = X.nullspace([[sub[i][j] for i in range(n)] for j in chosen])
        if len(ns) != 1:
            continue
        u = ns[0]
        for c in (u, [-x for x in u]):
            if check_witness(sub, c):
                return c
    from synth.verify.certificates import exact_witness_by_lp

    return exact_witness_by_lp(sub)      # the float vertex misled: an exact rational LP decides


@dataclass(frozen=True)
class JointRange:
    """Largest torque at one joint (others held at 0), intact and after the worst single failure."""

    positive: float
    negative: float                 # the most negative torque (≤ 0), as a signed number
    positive_after: float | None    # worst over single failures (None: no failure considered)
    negative_after: float | None
    worst_positive: int | None      # the failure attaining it (0-based)
    worst_negative: int | None


@dataclass(frozen=True)
class LPAnalysis:
    """What the LP method proves. Tendon numbers 0-based; ``to_json`` is 1-based.

    ``smallest_fatal`` is one smallest fatal failure set with its exact witness
    ``fatal_witness`` (y ≠ 0, yᵀb_j ≤ 0 for every j outside it); ``lower_bound``
    says how "no smaller set is fatal" rests: ``"exact"`` (one LP per failure set
    of size |F| − 1, ``lower_sets`` of them, each LP point turned into an exact
    positive null vector of the remaining columns with their exact rank),
    ``"lp"`` (the same, but ``lower_unproved`` sets were decided by the float LP
    alone), ``"trivial"`` (|F| = 1: the intact matrix is controllable, exactly),
    or ``"milp"`` (too many sets: the MILP's optimality).
    """

    dof: int
    tendons: int
    rank: int
    controllable: bool
    fault_tolerance: int
    positive_null_vector: tuple[Fraction, ...] | None
    witness: tuple[Fraction, ...] | None
    smallest_fatal: tuple[int, ...]
    fatal_witness: tuple[Fraction, ...] | None
    lower_bound: str
    lower_sets: int
    joint_ranges: tuple[JointRange, ...]
    limits: Limits
    seconds: dict[str, float]
    complete: bool = True
    design: Design | None = None
    method: str = "lp"
    lower_unproved: int = 0          # sets of size |F| − 1 decided by the float LP only

    def to_json(self) -> dict[str, Any]:
        one = lambda S: [i + 1 for i in S]
        fx = lambda v: None if v is None else [X.fmt(q) for q in v]
        return {
            "method": "lp",
            "dof": self.dof, "tendons": self.tendons, "rank": self.rank,
            "controllable": self.controllable, "fault_tolerance": self.fault_tolerance,
            "positive_null_vector": fx(self.positive_null_vector), "witness": fx(self.witness),
            "fatal_failures": [one(self.smallest_fatal)] if self.controllable else [],
            "fatal_witness": fx(self.fatal_witness),
            "lower_bound": self.lower_bound, "lower_bound_sets": self.lower_sets,
            "lower_bound_float_only": self.lower_unproved,
            "complete": self.complete,
            "tension_min": self.limits.tension_min, "tension_max": self.limits.tension_max,
            "joint_ranges": [{
                "positive": r.positive, "negative": r.negative,
                "positive_after_failure": r.positive_after, "negative_after_failure": r.negative_after,
                "worst_failure_positive": None if r.worst_positive is None else r.worst_positive + 1,
                "worst_failure_negative": None if r.worst_negative is None else r.worst_negative + 1,
            } for r in self.joint_ranges],
            "seconds": {k: round(v, 4) for k, v in self.seconds.items()},
        }


def _unit_columns(Bf: np.ndarray) -> np.ndarray:
    nrm = np.linalg.norm(Bf, axis=0)
    return np.divide(Bf, nrm, out=np.zeros_like(Bf), where=nrm > 0)


def _greedy_fatal(Bf: np.ndarray, target: int = 1, tries: int = GREEDY_TRIES,
                  seed: int = 0) -> tuple[list[int], np.ndarray] | None:
    """The smallest of :func:`_greedy_fatal_once` over ``tries`` normalisations (the first uniform,
    the others with random positive weights: each leads the elastic LPs to another vertex);
    stops at a set of ``target`` tendons (no smaller one is fatal)."""
    rng = np.random.default_rng(seed)
    best = None
    for t in range(tries):
        w = np.ones(Bf.shape[1]) if t == 0 else rng.uniform(0.2, 1.0, Bf.shape[1])
        got = _greedy_fatal_once(Bf, w)
        if got is not None and (best is None or len(got[0]) < len(best[0])):
            best = got
            if len(best[0]) <= target:
                break
    return best


def _greedy_fatal_once(Bf: np.ndarray, w: np.ndarray) -> tuple[list[int], np.ndarray] | None:
    """A small fatal set by elastic LPs (Chinneck's heuristic for maximum feasible subsystems).

    min Σ e_j s.t. c_jᵀy ≤ e_j (j ∉ F), e ≥ 0, Σ_j w_j c_jᵀy = −1: the tendon with the largest
    violation e_j joins F and its row is dropped, until every remaining tendon is on the
    closed − side (Σ e = 0). y ≠ 0 by the normalisation. Only a proposal (an upper bound
    for the MILP); it is proved exactly like the MILP's.
    """
    n, m = Bf.shape
    C = _unit_columns(Bf)
    # variables [y (n), e (m)]
    A = np.vstack([np.hstack([C.T, -np.eye(m)]), np.hstack([(C @ w)[None, :], np.zeros((1, m))])])
    lp = _LP(A, np.concatenate([np.zeros(n), np.ones(m)]), np.concatenate([np.full(n, -np.inf), np.zeros(m)]),
             np.full(n + m, np.inf), np.concatenate([np.full(m, -np.inf), [-1.0]]),
             np.concatenate([np.zeros(m), [-1.0]]))
    F: list[int] = []
    for _ in range(m):
        status, x = lp.solve()
        if status != "optimal":
            return None
        e = x[n:]
        e[F] = 0.0
        if e.max() <= 1e-9:
            return F, x[:n]
        j = int(np.argmax(e))
        F.append(j)
        lp.row_bounds(j, -np.inf, np.inf)
    return None


def _milp_fatal(Bf: np.ndarray, time_limit: float, at_least: int = 1,
                at_most: int | None = None) -> tuple[list[int], np.ndarray] | None:
    """Float proposal of a smallest fatal set and its y (see the module docstring)."""
    n, m = Bf.shape
    C = _unit_columns(Bf)                          # a zero column is on no side: C_j = 0, M_j = 0
    M = np.abs(C).sum(axis=0)                      # |c_jᵀy| ≤ ‖c_j‖₁ on the box
    # variables [y (n), z (m), p (m)]
    I, Z = np.eye(m), np.zeros((m, m))
    rows = [
        (np.hstack([C.T, -np.diag(M), Z]), -np.inf, 0.0),              # c_jᵀy − M_j z_j ≤ 0
        (np.hstack([-C.T, np.diag(M), I]), -np.inf, M),                # p_j − c_jᵀy + M_j z_j ≤ M_j
        (np.hstack([np.zeros((m, n)), -np.diag(M), I]), -np.inf, 0.0),  # p_j ≤ M_j z_j
        (np.hstack([np.zeros((1, n + m)), np.ones((1, m))]), MILP_ETA, np.inf),
        (np.hstack([np.zeros((1, n)), np.ones((1, m)), np.zeros((1, m))]), float(at_least),
         np.inf if at_most is None else float(at_most)),                # k+1 ≤ Σz (≤ a known set − 1)
    ]
    A = np.vstack([r[0] for r in rows])
    lo = np.concatenate([np.broadcast_to(r[1], r[0].shape[0]) for r in rows])
    hi = np.concatenate([np.broadcast_to(r[2], r[0].shape[0]) for r in rows])
    c = np.concatenate([np.zeros(n), np.ones(m), np.zeros(m)])
    integ = np.concatenate([np.zeros(n), np.ones(m), np.zeros(m)])
    lp = _LP(A, c, np.concatenate([-np.ones(n), np.zeros(m), np.zeros(m)]),
             np.concatenate([np.ones(n), np.ones(m), M]), lo, hi, integ,
             {"time_limit": float(time_limit), "mip_rel_gap": 0.0,
              "mip_feasibility_tolerance": MILP_FEAS_TOL})
    _, x = lp.solve()
    if x is None:
        return None
    return [j for j in range(m) if x[n + j] > 0.5], x[:n]


class _Survivors:
    """Float LP test, one warm-started HiGHS model: do the tendons outside G still positively span?"""

    def __init__(self, Bf: np.ndarray):
        self.Bf = Bf
        n, m = Bf.shape
        self.lp = _LP(Bf, np.zeros(m), np.ones(m), np.full(m, np.inf), np.zeros(n), np.zeros(n),
                      options={"primal_feasibility_tolerance": LP_TOL})
        self.count = 0

    def controllable(self, G) -> bool:
        return self.point(G) is not None

    def point(self, G) -> np.ndarray | None:
        """The LP's ξ (≥ 1 outside G, 0 on G, Bξ = 0), or None when infeasible or rank-deficient."""
        n, m = self.Bf.shape
        keep = [j for j in range(m) if j not in set(G)]
        if len(keep) <= n or np.linalg.matrix_rank(self.Bf[:, keep]) < n:
            return None
        for j in G:
            self.lp.bounds(j, 0.0, 0.0)
        status, x = self.lp.solve()
        for j in G:
            self.lp.bounds(j, 1.0, np.inf)
        self.count += 1
        return x if status == "optimal" else None


class _ExactSurvivors:
    """Exact proof that the tendons outside G still positively span, from the LP's float point.

    A null vector of B is fixed by its free coordinates in B's reduced row echelon
    form: ξ_P = −R ξ_F (pivot columns P). Each row of −R scaled by a positive
    integer gives an integer linear form with the sign of ξ_p, so every column's
    value is an integer form in ξ_F. For G: rank B_{−G} = n exactly iff the forms
    of the columns in G are independent (dim null B_{−G} = m − n − rank of those
    forms); then the LP point's free coordinates are rounded (× 1, 10, 100, …),
    the ones the G-constraints pin are solved for exactly, and ξ_j > 0 is checked
    in integers for every j ∉ G. A success is an exact positive null vector of
    B_{−G} together with its rank: B_{−G} is controllable.
    """

    def __init__(self, B: X.Matrix):
        from synth.signs.exact import integer_rows
        n, m = len(B), len(B[0])
        R, piv = X.rref(B)
        self.ok = len(piv) == n
        self.free = [j for j in range(m) if j not in piv]
        A, _ = integer_rows([[-R[i][f] for f in self.free] for i in range(n)]) if self.free else ([], [])
        d = len(self.free)
        self.forms: list[list[int]] = [[0] * d for _ in range(m)]
        for t, f in enumerate(self.free):
            self.forms[f][t] = 1
        for i, p in enumerate(piv):
            self.forms[p] = A[i]
        self.m = m

    def certify(self, G, guess: np.ndarray) -> bool:
        from math import lcm
        if not self.ok or not self.free:
            return False
        G = sorted(G)
        d = len(self.free)
        C = [[Fraction(x) for x in self.forms[g]] for g in G]
        if G:
            Rc, pc = X.rref(C)
            if len(pc) < len(G):
                return False                       # rank B_{−G} < n
        else:
            Rc, pc = [], []
        other = [t for t in range(d) if t not in pc]
        rest = [j for j in range(self.m) if j not in set(G)]
        for e in range(13):
            x = [Fraction(0)] * d
            for t in other:
                x[t] = Fraction(round(float(guess[self.free[t]]) * 10 ** e))
            for r, p in enumerate(pc):
                x[p] = -sum((Rc[r][t] * x[t] for t in other), Fraction(0))
            L = lcm(*[v.denominator for v in x])
            xi = [int(v * L) for v in x]
            if all(sum(a * b for a, b in zip(self.forms[j], xi)) > 0 for j in rest):
                return True
        return False


def _lp_controllable(Bf: np.ndarray, keep: list[int]) -> bool:
    """Float LP: the kept columns have ξ ≥ 1 with Σ ξ_j b_j = 0 (and float rank n)."""
    m = Bf.shape[1]
    return _Survivors(Bf).controllable([j for j in range(m) if j not in set(keep)])


def _hyperplane_sets(B: X.Matrix, Bf: np.ndarray, y: np.ndarray):
    """Both one-side sets of the hyperplane through the n−1 columns most nearly on yᵀx = 0 (exact)."""
    n, m = Bf.shape
    if n == 1:
        return []
    C = _unit_columns(Bf)
    order = np.argsort(np.abs(C.T @ y))
    chosen = _independent_columns(Bf, [j for j in order.tolist() if np.any(C[:, j])], n - 1)
    if chosen is None:
        return []
    ns = X.nullspace([[B[i][j] for i in range(n)] for j in chosen])
    if len(ns) != 1:
        return []
    u = ns[0]
    vals = X.matvec(X.transpose(B), u)
    out = []
    for sgn in (1, -1):
        F = tuple(j for j in range(m) if sgn * vals[j] > 0)
        w = tuple(sgn * x for x in u)
        if F and check_witness(_cols(B, [j for j in range(m) if j not in F]), list(w)):
            out.append((F, w))
    return out


def _exact_fatal(B: X.Matrix, Bf: np.ndarray, F: list[int], guess=None):
    """(set, exact y) if removing F is fatal, proved exactly; the set is {j : yᵀb_j > 0} ⊆ F.

    With a float ``guess`` y, the one-side sets of the hyperplane through the
    n−1 columns nearest to yᵀx = 0 are tried too (the smallest proved set wins):
    a MILP's y sits next to such a hyperplane, and its exact sides are immune
    to the MILP's tolerances.
    """
    m = Bf.shape[1]
    cands = []
    keep = [j for j in range(m) if j not in set(F)]
    y = exact_witness_lp(B, Bf, keep, guess)
    if y is not None:
        vals = X.matvec(X.transpose(B), y)
        cands.append((tuple(j for j in range(m) if vals[j] > 0), tuple(y)))
    if guess is not None:
        cands += _hyperplane_sets(B, Bf, np.asarray(guess, dtype=float))
    cands = [c for c in cands if c[0]]
    return min(cands, key=lambda c: (len(c[0]), c[0])) if cands else None


def joint_ranges(Bf: np.ndarray, t_min: float, t_max: float, failures: bool = True) -> tuple[JointRange, ...]:
    """Largest ±torque at each joint with the others at 0, intact and after the worst single failure.

    NaN where even zero torque cannot be held (t_min > 0 and no tensions balance).
    One warm-started HiGHS model per joint: a failure fixes one tension at 0.
    """
    n, m = Bf.shape
    out = []
    for i in range(n):
        # variables [ξ (m), t]: max ±t  s.t.  B ξ − t e_i = 0
        A = np.hstack([Bf, -np.eye(n)[:, [i]]])
        lp = _LP(A, np.zeros(m + 1), np.concatenate([np.full(m, t_min), [-np.inf]]),
                 np.concatenate([np.full(m, t_max), [np.inf]]), np.zeros(n), np.zeros(n))
        vals, after, worst = {}, {}, {}
        for sgn in (1, -1):
            c = np.zeros(m + 1)
            c[-1] = -sgn
            lp.cost(c)

            def run(lp=lp):
                status, x = lp.solve()
                if status == "optimal":
                    return float(x[-1]), x[:m]
                if status == "infeasible":
                    return float("nan"), None
                raise SolverError(f"joint torque LP: HiGHS status {status}")

            t, xi = run()
            vals[sgn] = t
            if not failures:
                after[sgn], worst[sgn] = None, None
                continue
            if xi is None:
                cand = list(range(m)) if t_min > 0 else []
            elif t_min == 0:
                cand = [j for j in range(m) if xi[j] > 1e-12 * t_max]   # idle tendons cannot matter
            else:
                cand = list(range(m))
            best, arg = t, None
            for f in cand:
                lp.bounds(f, 0.0, 0.0)
                tf, _ = run()
                lp.bounds(f, t_min, t_max)
                worse = (np.isnan(tf) and not np.isnan(best)) or (not np.isnan(tf) and sgn * tf < sgn * best)
                if worse:
                    best, arg = tf, f
            after[sgn], worst[sgn] = best, arg
        out.append(JointRange(vals[1], vals[-1], after[1], after[-1], worst[1], worst[-1]))
    return tuple(out)


def analyse_lp(design_or_matrix, limits: Limits | None = None, ranges: bool = True,
               time_limit: float | None = None, lower_limit: int = MAX_LOWER_LPS,
               climb: int = CLIMB_SETS) -> LPAnalysis:
    """Controllability, fault-tolerance level and per-joint torque ranges by LP/MILP.

    Every verdict is proved by an exact rational certificate. First every
    failure set of size 1, 2, … is tried while their number stays within
    ``climb`` (one warm-started LP each, made exact); the MILP is then told
    that no smaller set is fatal (Σz ≥ k + 1), and only the sizes between are
    left for the lower side: one LP per failure set of size |F| − 1 (up to
    ``lower_limit`` of them), else stated as resting on the MILP
    (``lower_bound == "milp"``). ``climb=0`` leaves everything to the MILP.
    """
    t0 = time.perf_counter()
    design = design_or_matrix if isinstance(design_or_matrix, Design) else \
        Design(matrix=as_exact_matrix(design_or_matrix))
    limits = (limits or design.limits).validate("limits")
    B, Bf = design.exact(), design.as_array()
    n, m = Bf.shape
    if n * m > MAX_LP_ENTRIES:
        raise InputError(f"{design.source or 'structure_matrix'}: {n} joints × {m} tendons is more than the LP "
                         f"method takes ({MAX_LP_ENTRIES:,} entries, e.g. 100 × 200); analyse a sub-chain")
    deadline = time.monotonic() + (DEFAULT_LP_TIME if time_limit is None else time_limit)
    sec: dict[str, float] = {}
    rank = X.rank(B)
    xi, wit = None, None
    if rank == n:
        xi = positive_null_vector(B, Bf)
    controllable = xi is not None
    if not controllable:
        wit = exact_witness_lp(B, Bf)
        if wit is None or not check_witness(B, wit):
            raise SolverError("LP method: neither a positive null vector nor a witness could be verified exactly")
    else:
        assert check_positive_null_vector(B, xi)
    sec["controllability"] = time.perf_counter() - t0
    fatal: tuple[int, ...] = ()
    fy = None
    lower, nlower, complete, float_only = "exact", 0, True, 0
    if controllable:
        surv, ex = _Survivors(Bf), _ExactSurvivors(B)

        def survives(G) -> tuple[bool, tuple | None]:
            """(survives, proved fatal set) for one failure set; counts what only the float LP decided."""
            nonlocal float_only
            x = surv.point(G)
            if x is not None:
                if not ex.certify(G, x):
                    float_only += 1
                return True, None
            found = _exact_fatal(B, Bf, list(G))
            if found is None:
                float_only += 1                # the LP calls it fatal, no exact witness: not proved
                return True, None
            return False, found

        # 1. climb: every failure set of size 1, 2, … while they are few (each proved exactly)
        t1 = time.perf_counter()
        proved, lower_k, budget = None, 0, climb
        for k in range(1, m - n + 1):
            if comb(m, k) > budget or time.monotonic() > deadline:
                break
            budget -= comb(m, k)
            for G in combinations(range(m), k):
                nlower += 1
                ok, found = survives(G)
                if not ok:
                    proved = found
                    break
            if proved is not None:
                break
            lower_k = k
        sec["climb"] = time.perf_counter() - t1
        # 2. the MILP, told that no set of size ≤ lower_k is fatal
        t1 = time.perf_counter()
        if proved is None:
            def prove(prop):
                if prop is None:
                    return None
                got = _exact_fatal(B, Bf, prop[0], prop[1])
                if got is None:                       # a tolerance slip: take every tendon not clearly below
                    sv = _unit_columns(Bf).T @ prop[1]
                    got = _exact_fatal(B, Bf, [j for j in range(m) if sv[j] > -1e-7], prop[1])
                return got

            heur = prove(_greedy_fatal(Bf, lower_k + 1))     # an upper bound, often the answer
            sec["heuristic"] = time.perf_counter() - t1
            if heur is not None and len(heur[0]) == lower_k + 1:
                proved = heur                         # as small as the climb allows: no MILP needed
            else:
                left = min(MILP_TIME, max(1.0, deadline - time.monotonic()))
                at_most = None if heur is None else len(heur[0]) - 1
                proved = prove(_milp_fatal(Bf, left, lower_k + 1, at_most))
                if proved is None or (heur is not None and len(heur[0]) <= len(proved[0])):
                    proved = heur if heur is not None else proved
            if proved is None:
                # no usable MILP answer: climb on by LPs (m − n removed tendons are always fatal)
                for k in range(lower_k + 1, m - n + 1):
                    for G in combinations(range(m), k):
                        if time.monotonic() > deadline:
                            raise SolverError("LP method: the time limit passed before the MILP or the LPs "
                                              "found a fatal failure set; give more --time-limit")
                        ok, found = survives(G)
                        if not ok:
                            proved = found
                            break
                    if proved is not None:
                        break
                if proved is None:
                    raise SolverError("LP method: no fatal failure set could be proved exactly")
            sec["milp"] = time.perf_counter() - t1 - sec["heuristic"]
        fatal, fy = proved
        t2 = time.perf_counter()
        # 3. lower side: every set of size |F| − 1 leaves a controllable matrix (monotone: enough)
        while len(fatal) - 1 > lower_k:
            k = len(fatal) - 1
            if comb(m, k) > lower_limit:
                lower = "milp"
                break
            found = None
            from synth.progress import Progress
            bar = Progress(comb(m, k), f"lower side, sets of {k}") if comb(m, k) > 2000 else None
            for c, G in enumerate(combinations(range(m), k)):
                if time.monotonic() > deadline:
                    lower, complete = "milp", False
                    break
                if bar and c % 200 == 0:
                    bar(c)
                nlower += 1
                ok, found = survives(G)
                if not ok:
                    break
            if bar:
                bar.done()
            if found is None:
                lower_k = k if lower != "milp" else lower_k
                break
            fatal, fy = found                  # a smaller fatal set: the MILP was not optimal
        if lower != "milp":
            lower = "trivial" if len(fatal) == 1 else ("lp" if float_only else "exact")
        sec["lower_bound"] = time.perf_counter() - t2
    level = len(fatal) - 1 if controllable else -1
    t3 = time.perf_counter()
    jr = joint_ranges(Bf, limits.tension_min, limits.tension_max) if ranges else ()
    sec["joint_ranges"] = time.perf_counter() - t3
    sec["total"] = time.perf_counter() - t0
    return LPAnalysis(n, m, rank, controllable, level, None if xi is None else tuple(xi),
                      None if wit is None else tuple(wit), tuple(sorted(fatal)), fy, lower, nlower, jr,
                      limits, sec, complete, design, "lp", float_only)


def lp_per_failure_set(Bf: np.ndarray, max_level: int | None = None) -> tuple[int, tuple[int, ...], int]:
    """Baseline: one float LP per failure set, by increasing size, until one is fatal.

    Returns (level, first fatal set, LPs solved). Used by the benchmark and the tests.
    """
    n, m = Bf.shape
    if not _lp_controllable(Bf, list(range(m))):
        return -1, (), 1
    count = 1
    for k in range(1, m - n + 2):
        if max_level is not None and k > max_level + 1:
            break
        for G in combinations(range(m), k):
            count += 1
            if not _lp_controllable(Bf, [j for j in range(m) if j not in G]):   # a fresh LP each
                return k - 1, G, count
    return m - n, (), count


def check_method(method: str) -> str:
    if method not in ("exact", "lp", "auto"):
        raise InputError(f"--method: expected exact, lp or auto, got {method!r}")
    return method
