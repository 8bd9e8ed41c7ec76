"""Tension distribution: which tendon tensions produce a joint torque.

For a structure matrix B (n × m), a torque τ and a set of broken tendons,
find tensions ξ with B'ξ = τ and t_min ≤ ξ_j ≤ t_max for every working
tendon (B' = B without the broken columns; a broken tendon carries 0):

* ``mode="norm"`` — the minimum-norm distribution, min ‖ξ‖² (a QP, cvxpy +
  Clarabel): the least total effort, tensions shared smoothly;
* ``mode="peak"`` — the minimum-peak distribution, min max_j ξ_j (an LP,
  HiGHS), then the smallest total tension at that peak: no tendon is loaded
  more than it must be.

When no such tensions exist the answer is a *status*, not an exception, and
it comes with a witness: a direction d with

    dᵀτ  >  h(d) = max_{ξ in the box} dᵀB'ξ = Σ_j max(t_min dᵀb_j, t_max dᵀb_j),

so every producible torque lies strictly on one side of a hyperplane that τ
is on the other side of. The witness is checked in exact rational arithmetic
(B exactly as written, τ and the limits as the doubles given); with d scaled
to unit length, ``witness_gap`` = dᵀτ − h(d) is a lower bound on the distance
from τ to the producible torques.

Solvers are never trusted: tensions are clipped into the limits and the
residual ‖B'ξ − τ‖∞ is recomputed here; a distribution is reported feasible
only when the exact residual (rational arithmetic on the doubles) is within
:data:`synth.tolerances.RESIDUAL_TOL` of the size of the terms summed,
max_i (|τ_i| + Σ_j |b_ij ξ_j|) — relative to the data, never to the limits.
Every solver sees the problem rescaled to unit tensions and moment arms.

Tendon numbers are 0-based in Python (``broken=(2, 4)``), 1-based in the CLI
and in JSON (``--broken 3,5``), as everywhere in synth.

Examples
--------
>>> r = distribute([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]], [0.1, -0.2], broken=[2])
>>> r.feasible, r.tensions[2], r.residual < 1e-7
(True, 0.0, True)
>>> r = distribute([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]], [10, 0])
>>> r.feasible, r.witness_verified
(False, True)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Sequence

import numpy as np

from synth.errors import InputError, SolverError
from synth.numfmt import fmt_down, fmt_up
from synth.problem.design import Design, Limits, as_exact_matrix
from synth.tolerances import LP_TOL, RESIDUAL_TOL

MODES = ("norm", "peak")

#: Tensions within this fraction of the tension range of a limit are put on
#: the limit (Clarabel stops about 1e-10 inside an active bound); the
#: residual is recomputed afterwards and the snap undone if it hurts.
SNAP_REL = 1e-8


def linprog(*a, **k):
    """scipy's linprog, imported on first use (``synth --help`` and the other commands do not load scipy)."""
    from scipy.optimize import linprog as lp

    return lp(*a, **k)


@dataclass(frozen=True)
class TensionResult:
    """A tension distribution, or a proof that none exists.

    ``tensions`` has one entry per tendon (0 for broken ones); when
    ``feasible`` is False they are the closest the limits allow (smallest
    ‖B'ξ − τ‖∞), for information only.
    """

    feasible: bool
    mode: str
    torque: tuple[float, ...]
    broken: tuple[int, ...]               # 0-based
    tensions: tuple[float, ...]
    produced: tuple[float, ...]           # B ξ (float), what the tensions actually give
    residual: float                       # ‖Bξ − τ‖∞, recomputed here
    tension_min: float
    tension_max: float
    witness: tuple[float, ...] | None     # unit d with dᵀτ > h(d) (when infeasible)
    witness_gap: float | None             # dᵀτ − h(d) > 0: distance bound
    witness_verified: bool                # the inequality checked exactly
    message: str

    @property
    def status(self) -> str:
        return "feasible" if self.feasible else "impossible"

    @property
    def peak(self) -> float:
        return max(self.tensions) if self.tensions else 0.0

    @property
    def norm(self) -> float:
        return float(np.linalg.norm(self.tensions))

    def to_json(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "feasible": self.feasible,
            "mode": self.mode,
            "torque": list(self.torque),
            "broken": [j + 1 for j in self.broken],
            "tensions": list(self.tensions),
            "produced_torque": list(self.produced),
            "residual": self.residual,
            "tension_min": self.tension_min,
            "tension_max": self.tension_max,
            "peak": self.peak,
            "norm": self.norm,
            "witness": None if self.witness is None else list(self.witness),
            "witness_gap": self.witness_gap,
            "witness_verified": self.witness_verified,
            "message": self.message,
        }


def _as_design(design_or_matrix) -> Design:
    if isinstance(design_or_matrix, Design):
        return design_or_matrix
    return Design(matrix=as_exact_matrix(design_or_matrix))


def _check_torque(tau, n: int) -> np.ndarray:
    try:
        t = np.asarray(tau, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"torque: expected {n} numbers, one per joint, got {tau!r}") from None
    if t.ndim != 1 or t.shape[0] != n:
        got = t.shape[0] if t.ndim == 1 else f"shape {t.shape}"
        raise InputError(f"torque: expected {n} numbers (one per joint), got {got}")
    if not np.all(np.isfinite(t)):
        raise InputError(f"torque: every component must be a finite number, got {list(t)}")
    return t


def _check_broken(broken, m: int) -> tuple[int, ...]:
    if isinstance(broken, (int, np.integer)) and not isinstance(broken, bool):
        broken = (broken,)
    try:
        broken = list(broken)
    except TypeError:
        raise InputError(f"broken: expected a list of tendon indices, got {broken!r}") from None
    out = []
    for b in broken:
        if isinstance(b, bool) or not isinstance(b, (int, np.integer)):
            raise InputError(f"broken: tendon numbers must be integers, got {b!r}")
        b = int(b)
        if not 0 <= b < m:
            raise InputError(f"broken: tendon index {b} out of range; this design has tendons 0..{m - 1} "
                             f"(1..{m} on the command line)")
        if b in out:
            raise InputError(f"broken: tendon index {b} given twice")
        out.append(b)
    return tuple(sorted(out))


# ---------------------------------------------------------------- solvers

# cvxpy statuses → what synth does with the answer. Anything not listed is
# treated as "no candidate" and the LP fall-back decides (never trusted blind).
_CVX_STATUS = {"optimal": "candidate", "optimal_inaccurate": "candidate",
               "infeasible": "none", "infeasible_inaccurate": "none"}


def _min_norm(Bw: np.ndarray, tau: np.ndarray, lo: float, hi: float) -> np.ndarray | None:
    import cvxpy as cp

    k = Bw.shape[1]
    if k == 0:
        return np.zeros(0)
    x = cp.Variable(k)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(x)), [Bw @ x == tau, x >= lo, x <= hi])
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    if _CVX_STATUS.get(prob.status, "none") != "candidate" or x.value is None:
        return None
    return np.asarray(x.value, dtype=float)


def _min_peak(Bw: np.ndarray, tau: np.ndarray, lo: float, hi: float) -> np.ndarray | None:
    n, k = Bw.shape
    if k == 0:
        return np.zeros(0)
    # phase 1: variables (ξ, s): min s, B'ξ = τ, lo ≤ ξ ≤ s ≤ hi
    c = np.zeros(k + 1)
    c[-1] = 1.0
    A_ub = np.hstack([np.eye(k), -np.ones((k, 1))])
    A_eq = np.hstack([Bw, np.zeros((n, 1))])
    r1 = linprog(c, A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=tau,
                 bounds=[(lo, hi)] * k + [(lo, hi)], method="highs",
                 options={"primal_feasibility_tolerance": LP_TOL})
    if r1.status != 0:
        return None
    s = float(r1.x[-1])
    # phase 2: at that peak (plus the LP tolerance), the least total tension
    cap = min(hi, s + 10 * LP_TOL * max(1.0, abs(s)))
    r2 = linprog(np.ones(k), A_eq=Bw, b_eq=tau, bounds=[(lo, cap)] * k, method="highs",
                 options={"primal_feasibility_tolerance": LP_TOL})
    return np.asarray(r2.x if r2.status == 0 else r1.x[:-1], dtype=float)


def _min_residual(Bw: np.ndarray, tau: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Tensions in the box with the smallest ‖B'ξ − τ‖∞ (always exists)."""
    n, k = Bw.shape
    if k == 0:
        return np.zeros(0)
    c = np.zeros(k + 1)
    c[-1] = 1.0
    e = np.ones((n, 1))
    A_ub = np.vstack([np.hstack([Bw, -e]), np.hstack([-Bw, -e])])
    b_ub = np.concatenate([tau, -tau])
    r = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=[(lo, hi)] * k + [(0, None)], method="highs",
                options={"primal_feasibility_tolerance": LP_TOL})
    if r.status != 0:  # pragma: no cover - feasible and bounded by construction
        raise SolverError(f"tension distribution: HiGHS returned status {r.status} ({r.message}) "
                          "on an always-feasible LP")
    return np.asarray(r.x[:-1], dtype=float)


def _separating_direction(Bw: np.ndarray, tau: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """d maximising dᵀτ − Σ_j max(lo dᵀb_j, hi dᵀb_j) over ‖d‖∞ ≤ 1.

    Its optimal value is the ℓ1 distance from τ to the producible torques
    (LP duality), positive exactly when τ is out of reach.
    """
    n, k = Bw.shape
    # variables (d, u): min −τᵀd + Σu  s.t.  hi·Bᵀd − u ≤ 0,  lo·Bᵀd − u ≤ 0,  −1 ≤ d ≤ 1
    c = np.concatenate([-tau, np.ones(k)])
    A_ub = np.vstack([np.hstack([hi * Bw.T, -np.eye(k)]), np.hstack([lo * Bw.T, -np.eye(k)])])
    r = linprog(c, A_ub=A_ub, b_ub=np.zeros(2 * k), bounds=[(-1, 1)] * n + [(None, None)] * k,
                method="highs", options={"primal_feasibility_tolerance": LP_TOL})
    if r.status != 0:  # pragma: no cover - d = 0 is feasible and d is boxed
        raise SolverError(f"tension witness: HiGHS returned status {r.status} ({r.message})")
    return np.asarray(r.x[:n], dtype=float)


def witness_gap_exact(B_exact, alive: Sequence[int], tau: Sequence[float], d: Sequence[Fraction],
                      lo: float, hi: float) -> Fraction:
    """Exact dᵀτ − Σ_{j alive} max(lo dᵀb_j, hi dᵀb_j) (τ, lo, hi read as the doubles given).

    Positive means: no tensions in [lo, hi] on the tendons ``alive`` produce τ.
    """
    L, H = Fraction(lo), Fraction(hi)
    dt = sum((di * Fraction(float(ti)) for di, ti in zip(d, tau)), Fraction(0))
    h = Fraction(0)
    for j in alive:
        db = sum((d[i] * B_exact[i][j] for i in range(len(d))), Fraction(0))
        h += max(L * db, H * db)
    return dt - h


def _polish(Bf: np.ndarray, tau: np.ndarray, x: np.ndarray, alive: Sequence[int], lo: float, hi: float,
            resid) -> np.ndarray:
    """Remove the solver's residual (≈1e-9) by a least-norm correction of the tendons not at a limit.

    Interior-point solutions satisfy B'ξ = τ only to the solver tolerance; a
    simulator amplifies that error (an unstable equilibrium held open loop).
    Solve B_F δ = τ − Bξ for the free tendons F in least squares and keep the
    correction only if the tensions stay within the limits and the residual
    drops. The caller re-checks everything anyway.
    """
    span = hi - lo
    free = [j for j in alive if lo + SNAP_REL * span < x[j] < hi - SNAP_REL * span]
    if not free:
        return x
    best = x
    for _ in range(2):
        r = tau - Bf @ best
        delta, *_ = np.linalg.lstsq(Bf[:, free], r, rcond=None)
        y = best.copy()
        y[free] = y[free] + delta
        if (y[free] < lo).any() or (y[free] > hi).any() or resid(y) >= resid(best):
            break
        best = y
    return best


def residual_rows(B_exact, tau: Sequence[float], x: Sequence[float]) -> list[tuple[Fraction, Fraction]]:
    """Per joint i, exactly: (|(Bξ)_i − τ_i|, |τ_i| + Σ_j |b_ij ξ_j|), the residual and the size of
    the terms summed. B exactly as written, τ and ξ as the doubles given: nothing is rounded."""
    out = []
    xs = [Fraction(float(v)) for v in x]
    for i, row in enumerate(B_exact):
        ti = Fraction(float(tau[i]))
        acc, mag = -ti, abs(ti)
        for b, v in zip(row, xs):
            if b and v:
                p = b * v
                acc += p
                mag += abs(p)
        out.append((abs(acc), mag))
    return out


def residual_exact(B_exact, tau: Sequence[float], x: Sequence[float]) -> tuple[Fraction, Fraction]:
    """Exact ‖Bξ − τ‖∞ and the size of the terms summed, max_i (|τ_i| + Σ_j |b_ij ξ_j|)."""
    rows = residual_rows(B_exact, tau, x)
    return max((r for r, _ in rows), default=Fraction(0)), max((g for _, g in rows), default=Fraction(0))


def produces(B_exact, tau: Sequence[float], x: Sequence[float], broken: Sequence[int], lo: float,
             hi: float) -> tuple[bool, float]:
    """Exact acceptance test of a tension distribution: (accepted, residual).

    Accepted iff every working tension lies in [lo, hi], every broken one is 0
    and, for every joint i, the exact residual |(Bξ)_i − τ_i| is at most
    :data:`~synth.tolerances.RESIDUAL_TOL` times the size of the terms summed,
    |τ_i| + Σ_j |b_ij ξ_j|: relative to the data of that joint, never to the
    limits, so a huge ``tension_max`` cannot loosen it, nor a large torque on
    one joint hide a wrong small one on another.
    """
    for j, v in enumerate(x):
        v = float(v)
        if j in broken:
            if v != 0.0:
                return False, math.inf
        elif not (lo <= v <= hi):
            return False, math.inf
    rows = residual_rows(B_exact, tau, x)
    tol = Fraction(RESIDUAL_TOL)
    ok = all(r <= tol * g for r, g in rows)          # joint by joint: each torque in its own scale
    return ok, _fl(max((r for r, _ in rows), default=Fraction(0)))


def _fl(q: Fraction) -> float:
    try:
        return float(q)
    except OverflowError:
        return math.inf


def _scaled(solver, Bw: np.ndarray, tau: np.ndarray, lo: float, cap: float, beta: float):
    """Run ``solver`` on the problem rescaled to unit tensions and unit moment arms.

    The problem is homogeneous: ξ solves (B, τ, [lo, cap]) iff ξ/cap solves
    (B/β, τ/(β·cap), [lo/cap, 1]); solvers see numbers of order one whatever the
    units (tension limits up to 1e308, moment arms 1e-15 … 1e15).
    """
    with np.errstate(over="ignore", under="ignore"):
        t1 = tau / beta / cap
        t2 = tau / cap / beta
    ts = t1 if np.all(np.isfinite(t1)) else t2
    if not np.all(np.isfinite(ts)):
        return None                  # the torque is beyond any double at unit scale: hopeless, no solve
    with np.errstate(over="ignore", under="ignore"):
        y = solver(Bw / beta, ts, lo / cap, 1.0)
    if y is None:
        return None
    with np.errstate(over="ignore"):
        x = np.asarray(y, dtype=float) * cap
    return x if np.all(np.isfinite(x)) else None


#: The tension box is first capped near the tensions the torque needs and widened
#: by this factor while a tension sits on the cap (or the capped problem is
#: infeasible): a solution strictly inside the cap is optimal for the full box
#: (convexity), and the solvers never see limits many orders above the answer.
CAP_STEP = 1e4


def distribute(design_or_matrix, tau, broken: Sequence[int] = (), limits: Limits | None = None,
               mode: str = "norm") -> TensionResult:
    """Tensions within the limits producing joint torque ``tau`` with ``broken`` tendons cut.

    Parameters
    ----------
    design_or_matrix : Design, nested lists or numpy array (n joints × m tendons).
    tau : n joint torques.
    broken : 0-based indices of broken tendons (they carry zero tension).
    limits : tension limits (default: the design's, else [0, 1]).
    mode : ``"norm"`` (minimum ‖ξ‖², QP) or ``"peak"`` (minimum max ξ, LP).

    Returns
    -------
    TensionResult — ``feasible`` with tensions (accepted by the exact test
    :func:`produces`), or not, with an exactly verified witness direction
    whenever one can be verified.

    Raises
    ------
    InputError : wrong torque length, non-finite torque, a tendon index out
        of range or repeated, an unknown mode, inconsistent limits.

    Examples
    --------
    >>> r = distribute([[1, -1, 0, 0], [0, 0, 1, -1]], [0.5, -0.25])
    >>> r.feasible
    True
    """
    if mode not in MODES:
        raise InputError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
    design = _as_design(design_or_matrix)
    n, m = design.dof, design.tendons
    t = _check_torque(tau, n)
    br = _check_broken(broken, m)
    lim = (limits or design.limits).validate("limits")
    lo, hi = float(lim.tension_min), float(lim.tension_max)
    Bf = design.as_array()
    B = design.exact()
    alive = [j for j in range(m) if j not in br]
    Bw = Bf[:, alive]
    beta = float(np.abs(Bf).max()) or 1.0

    def full(xw: np.ndarray, cap: float) -> np.ndarray:
        x = np.zeros(m)
        x[alive] = np.clip(xw, lo, cap)       # limits hold exactly, whatever the solver said
        # interior-point answers sit a hair off an active limit (1e-10): put them on it,
        # unless that spoils the residual
        snap = (cap - lo) * SNAP_REL
        y = x.copy()
        y[alive] = np.where(np.abs(y[alive] - lo) <= snap, lo, np.where(np.abs(y[alive] - cap) <= snap, cap,
                                                                        y[alive]))
        return y if resid(y) <= resid(x) else x

    def resid(x: np.ndarray) -> float:
        with np.errstate(over="ignore", invalid="ignore"):
            v = float(np.abs(Bf @ x - t).max())
        return v if math.isfinite(v) else math.inf

    def accept(x):
        return produces(B, t, x, br, lo, hi)

    def result(ok, x, r, msg, wit=None, gap=None, verified=False):
        with np.errstate(over="ignore", invalid="ignore"):
            prod = tuple((Bf @ x).tolist())
        return TensionResult(ok, mode, tuple(t.tolist()), br, tuple(x.tolist()), prod, r, lo, hi, wit, gap,
                             verified, msg)

    solver = _min_norm if mode == "norm" else _min_peak
    how = "minimum-norm (QP, Clarabel)" if mode == "norm" else "minimum-peak (LP, HiGHS)"
    need = float(np.abs(t).max()) / beta if t.size else 0.0
    cap = min(hi, max(2 * lo, 10 * need if need > 0 else 1.0))
    if cap <= lo:
        cap = hi
    while True:
        cand = _scaled(solver, Bw, t, lo, cap, beta)
        x = None if cand is None else _polish(Bf, t, full(cand, cap), alive, lo, cap, resid)
        on_cap = x is not None and cap < hi and bool(np.any(x[alive] >= cap * (1 - 1e-6)))
        if cap >= hi or (x is not None and not on_cap):
            break
        cap = min(hi, cap * CAP_STEP)
    if x is not None:
        ok, r = accept(x)
        if ok:
            return result(True, x, r, f"{how}: tensions within [{lo:g}, {hi:g}] produce the torque "
                                      f"(residual {fmt_up(r, 3)}, checked exactly)")

    # Not produced by the objective solve: decide with the separating direction.
    try:
        closest = _scaled(_min_residual, Bw, t, lo, hi, beta)
    except SolverError:             # e.g. a torque 1e300 times what the limits allow: HiGHS refuses
        closest = None
    closest = np.full(m, lo) if closest is None else _polish(Bf, t, full(closest, hi), alive, lo, hi, resid)
    closest[list(br)] = 0.0
    okc, rc = accept(closest)
    dirs = []
    try:
        with np.errstate(over="ignore", under="ignore"):
            ts = t / beta / hi
            if not np.all(np.isfinite(ts)):
                ts = t / hi / beta
        if np.all(np.isfinite(ts)):
            dirs.append(_separating_direction(Bw / beta, ts, lo / hi, 1.0))
    except SolverError:
        pass
    for i in np.argsort(-np.abs(t)).tolist():      # a joint asked for more than every tendon can give
        if t[i] != 0:
            e = np.zeros(n)
            e[i] = math.copysign(1.0, t[i])
            dirs.append(e)
    verified, wit, gap = False, None, None
    for d in dirs:
        if not np.all(np.isfinite(d)) or not np.any(d != 0):
            continue
        dq = [Fraction(float(v)).limit_denominator(10**9) for v in d]
        g = witness_gap_exact(B, alive, t, dq, lo, hi)
        if g > 0:
            nd = math.sqrt(sum(float(v) ** 2 for v in dq))
            verified, wit, gap = True, tuple(float(v) / nd for v in dq), _fl(g) / nd
            break
    if verified:
        return result(False, closest, rc,
                      f"impossible: no tensions in [{lo:g}, {hi:g}] produce this torque; "
                      f"witness d·τ exceeds every producible d·(Bξ) by {fmt_down(gap, 3)} (checked exactly)",
                      wit, gap, True)
    if okc:  # on the boundary of what is producible: the objective solve struggled, the LP did not
        return result(True, closest, rc, f"torque on the edge of what the limits allow; {how} did not "
                                         f"converge, closest-fit LP tensions used (residual {fmt_up(rc, 3)}, "
                                         "checked exactly)")
    return result(False, closest, rc, f"undecided: best residual {fmt_down(rc, 3)} is above the tolerance "
                                      f"({RESIDUAL_TOL:g} of the torques summed), but the torque is too "
                                      "close to the edge for an exact witness")


def tensions_text(r: TensionResult, design: Design | None = None) -> str:
    """Report for people: the verdict first, then one line per tendon."""
    L = []
    title = design.name if design is not None and design.name else ""
    if title:
        L.append(title)
    fmtv = lambda v: "(" + ", ".join(f"{x:.6g}" for x in v) + ")"  # noqa: E731
    row = lambda k, v: L.append(f"  {k:<14} {v}")  # noqa: E731
    row("torque", fmtv(r.torque))
    row("broken", ", ".join(str(j + 1) for j in r.broken) or "none")
    row("limits", f"tensions in [{r.tension_min:g}, {r.tension_max:g}]")
    row("status", ("FEASIBLE — " if r.feasible else "IMPOSSIBLE — ") + r.message)
    L.append("  tensions:" if r.feasible else "  closest tensions (they do not produce the torque):")
    for j, x in enumerate(r.tensions):
        tag = "  broken" if j in r.broken else ""
        if j not in r.broken:
            if abs(x - r.tension_max) <= 1e-9 * max(1, r.tension_max):
                tag = "  at max"
            elif abs(x - r.tension_min) <= 1e-9 * max(1, r.tension_max):
                tag = "  at min"
        L.append(f"    tendon {j + 1:<3} {x:12.6g}{tag}")
    row("produced", fmtv(r.produced))
    row("residual", f"‖Bξ − τ‖∞ = {fmt_up(r.residual)}")
    if r.feasible:
        row("peak / norm", f"{fmt_up(r.peak, 6)} / {fmt_up(r.norm, 6)}")
    if r.witness is not None:
        row("witness", f"d = {fmtv(r.witness)}: d·τ − max d·(Bξ) = {fmt_down(r.witness_gap, 6)} > 0 "
                       f"[checked exactly]")
    return "\n".join(L)
