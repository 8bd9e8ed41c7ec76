"""Tolerance to manufacturing error: how far may each pulley radius deviate before fault tolerance is lost?

:func:`radius_tolerance` returns a certified ε: every matrix B' whose nonzero
entries each differ from B's by *less than* ε (zeros stay zero: a tendon that
does not cross a joint still does not) is still k-fault tolerant, k = B's
level; and, as the upper side, an explicit B' with every change at most
ε_up, checked exactly, whose level is below k. Both bounds are exact rationals.

The argument (exact, and tight up to the LP's convergence). B is k-fault
tolerant iff for every set F of k tendons the remaining columns positively
span Rⁿ, i.e. for every y ≠ 0 some remaining column has yᵀb_j > 0. Over the
box |b'_ij − b_ij| ≤ ε on the support s_j of column j, the smallest value of
yᵀb'_j is yᵀb_j − ε·Σ_{i∈s_j}|y_i|, and the columns move independently, so

    every B' in the box keeps F survivable  ⟺  for every y ≠ 0:
        max_{j∉F} ( yᵀb_j − ε·s_jᵀ|y| ) > 0.

Split y by its sign vector σ (orthant) and write y = σ∘z with z ≥ 0, Σz = 1:
the condition is that the matrix game with payoff A_ij = σ_i b_ij − ε s_ij
(z picks a row mixture, λ a column mixture) has positive value. By LP
duality, *any* column mixture λ ∈ Δ with min_i (Aλ)_i > 0 proves it, so for a
rational λ the number

    r(λ) = min_i  σ_i (Bλ)_i / (Sλ)_i

(exact, over the rows; S the 0/1 support matrix) is a certified tolerance for
(F, σ): every ε < r(λ) keeps F survivable in that orthant. synth finds good
λ by LPs at trial values of ε (HiGHS in floats; λ is rationalised and r(λ)
recomputed exactly — the float LP only proposes, the exact arithmetic
decides), bisecting between the certified lower bound and the upper bound
below, and takes the minimum over every F of size k and every σ. The LP's dual is the row mixture z: y = σ∘z gives
the upper side — the perturbation Δb_ij = −ε_up·σ_i on the support of every
column outside F, with ε_up = max_{j∉F} yᵀb_j / s_jᵀ|y|, makes yᵀb'_j ≤ 0
for all j ∉ F, so F becomes fatal; synth re-checks that B' exactly (exact
minor signs and the witness y).

Guaranteed capacity. For a unit u in the orthant σ the least uᵀb'_j over the
box is uᵀ(b_j − e·σ∘s_j), and the zonotope's support function is nondecreasing
in every uᵀb'_j, so the capacity of every B' with errors at most e is at least
min over σ of the capacity of B^σ = B − e·σ∘S — a matrix of the box itself, so
this worst case is attained (:func:`worst_capacity`; floats, from
:func:`synth.analysis.capacity.capacity_profile`). It is reported at e = ε/4,
ε/2, 3ε/4 and ε; at ε it is ~0, since ε is where some failure set stops being
survivable.

Why not interval bounds on the minors: the level depends on the signs of
the minors, but a minor that is zero by coincidence (common with catalogue
sizes: 1·1 − 1·1) changes sign under any perturbation, so "no minor changes
sign" certifies nothing for such designs, and where it does, the bound
|ΔD_S| ≤ Σ over the expansion's terms is loose by a factor growing like n!.
The positive-spanning condition above is exactly what fault tolerance needs.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations, product

import numpy as np

from synth.analysis.capacity import capacity_profile
from synth.errors import InputError
from synth.numfmt import fmt_down, fmt_up
from synth.signs import exact as X
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.minors import compute_minors

#: Largest number of (failure set, orthant) pairs, C(m, k)·2ⁿ, each a few small LPs.
MAX_CASES = 20_000
#: Refinement LPs per (F, σ) (bisection between the exact bounds, each step also a Dinkelbach
#: step); refinement stops once hi − lo <= REL_GAP·hi or lo reaches the best upper bound found.
ITERATIONS = 40
REL_GAP = Fraction(1, 10**6)
#: Recent mixtures of the same orthant tried on a new case before its LP.
REUSE = 8


@dataclass(frozen=True)
class ToleranceReport:
    """Certified tolerance ε of B's fault-tolerance level to entrywise errors of its nonzero entries."""

    level: int                                 # B's fault-tolerance level k (exact)
    epsilon: Fraction | None                   # every error < ε keeps level >= k (None: k < 0)
    epsilon_upper: Fraction | None             # an error of at most this lowers the level
    perturbation: tuple[tuple[Fraction, ...], ...] | None   # B' (exact) with a lower level
    perturbed_level: int | None                # its level, exact
    fatal_set: tuple[int, ...] | None          # 0-based tendons whose loss kills B'
    witness: tuple[Fraction, ...] | None       # y with yᵀb'_j <= 0 for the other tendons
    capacity: float | None                     # nominal fault-tolerant capacity
    capacity_guaranteed: tuple[tuple[float, float], ...] | None   # (e, worst fault-tolerant capacity
                                                                  # over every error <= e), e = ε/4 … ε
    cases: int                                 # (F, σ) pairs certified
    seconds: float

    def to_json(self) -> dict:
        f = (lambda q: None if q is None else float(q))
        return {"level": self.level, "epsilon": f(self.epsilon),
                "epsilon_exact": None if self.epsilon is None else X.fmt(self.epsilon),
                "strict": True, "epsilon_upper": f(self.epsilon_upper),
                "epsilon_upper_exact": None if self.epsilon_upper is None else X.fmt(self.epsilon_upper),
                "perturbed_matrix_exact": None if self.perturbation is None else
                [[X.fmt(q) for q in r] for r in self.perturbation],
                "perturbed_level": self.perturbed_level,
                "fatal_set": None if self.fatal_set is None else [j + 1 for j in self.fatal_set],
                "witness": None if self.witness is None else [X.fmt(q) for q in self.witness],
                "fault_tolerant_capacity": self.capacity,
                "capacity_guaranteed": None if self.capacity_guaranteed is None else
                [{"error": e, "fault_tolerant_capacity": c} for e, c in self.capacity_guaranteed],
                "cases": self.cases, "seconds": round(self.seconds, 3)}


def _lp(A: np.ndarray):
    """max ν s.t. (Aλ)_i ≥ ν, Σλ = 1, λ ≥ 0: (λ, z) — z the row mixture (dual), or None."""
    from scipy.optimize import linprog  # first use only: keeps `synth` quick to start

    n, m = A.shape
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_ub = np.hstack([-A, np.ones((n, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(n), A_eq=np.r_[np.ones(m), 0.0][None, :], b_eq=[1.0],
                  bounds=[(0, None)] * m + [(None, None)], method="highs")
    if res.status != 0:
        return None
    z = -np.asarray(res.ineqlin.marginals, dtype=float)
    return res.x[:m], z


def _rational_simplex(v: np.ndarray) -> list[Fraction] | None:
    w = [Fraction(float(x)).limit_denominator(10**12) if x > 0 else Fraction(0) for x in v]
    s = sum(w)
    return None if s == 0 else [x / s for x in w]


def _ratio(Bq, supp, rows, cols, sigma, lam) -> Fraction:
    """r(λ) = min_i σ_i(Bλ)_i / (Sλ)_i exactly (0 if some row cannot be certified)."""
    best = None
    for i in rows:
        num = sigma[i] * sum(Bq[i][j] * lam[a] for a, j in enumerate(cols) if lam[a])
        den = sum(lam[a] for a, j in enumerate(cols) if lam[a] and supp[i][j])
        if num <= 0 or den == 0:
            return Fraction(0)
        r = num / den
        best = r if best is None or r < best else best
    return best if best is not None else Fraction(0)


def _level(Bq) -> int:
    n, m = len(Bq), len(Bq[0])
    return fault_tolerance_from_signs(compute_minors([list(r) for r in Bq]).signs, n, m)


def radius_tolerance(B, tension_min: float = 0.0, tension_max: float = 1.0, level: int | None = None,
                     time_limit: float | None = None, max_cases: int | None = None) -> ToleranceReport:
    """Certified tolerance of B's fault-tolerance level to errors of its nonzero entries.

    ``level``: the level to keep (default: B's own, computed exactly). Raises InputError when
    C(m, k)·2ⁿ exceeds ``max_cases`` (default :data:`MAX_CASES`).

    >>> rep = radius_tolerance([[1, 1, -1, -1]])     # one joint, two tendons each way: 1-fault tolerant
    >>> rep.level, rep.epsilon, rep.epsilon_upper, rep.perturbed_level
    (1, Fraction(1, 1), Fraction(1, 1), 0)
    """
    t0 = time.monotonic()
    Bq = [[X.to_fraction(x) for x in r] for r in B]
    n, m = len(Bq), len(Bq[0])
    k = _level(Bq) if level is None else level
    Bf = np.array([[float(q) for q in r] for r in Bq])
    if k < 0:
        return ToleranceReport(k, None, None, None, None, None, None, None, None, 0, time.monotonic() - t0)
    cap = MAX_CASES if max_cases is None else max_cases
    cases = math.comb(m, k) * 2 ** n
    if cases > cap:
        raise InputError(f"radius_tolerance: C({m}, {k})·2^{n} = {cases} failure-set/orthant cases, more than "
                         f"max_cases = {cap}", params=("max_cases",))
    supp = [[q != 0 for q in r] for r in Bq]
    S = np.array(supp, dtype=float)
    deadline = None if time_limit is None else t0 + time_limit
    # every (F, σ): a certified lower bound lo (exact r(λ)) and an upper bound hi with its witness
    # mixtures λ found so far, per orthant: one often certifies another failure set's case at once
    # (exactly, by r(λ)), so its LP is skipped when that already reaches the best upper bound
    state, found, best_hi = [], {}, None
    for F in combinations(range(m), k):
        cols = [j for j in range(m) if j not in F]
        rows = [i for i in range(n) if any(supp[i][j] for j in cols)]
        for sigma in product((1, -1), repeat=n):
            _check_time(deadline, time_limit)
            c = _Case(Bq, Bf, S, supp, F, cols, rows, sigma, found.setdefault(sigma, []))
            if not (best_hi is not None and best_hi.hi is not None and c.reuse() >= best_hi.hi):
                c.step(Fraction(0))
            state.append(c)
            if best_hi is None or c.hi_key() < best_hi.hi_key():
                best_hi = c
    for c in sorted(state, key=lambda c: c.lo):
        for _ in range(ITERATIONS):
            if c.hi is not None and c.hi - c.lo <= REL_GAP * c.hi:
                break
            if best_hi.hi is not None and c.lo >= best_hi.hi:
                break
            _check_time(deadline, time_limit)
            top = c.hi if c.hi is not None else max(2 * c.lo, Fraction(1, 10**9))
            if not c.step((c.lo + top) / 2):
                break
            if c.hi_key() < best_hi.hi_key():
                best_hi = c
    best_lo = min(c.lo for c in state)
    F, sigma = best_hi.F, best_hi.sigma
    up, Bp, lvl, y = (best_hi.hi, best_hi.perturbed, _level(best_hi.perturbed), best_hi.y) \
        if best_hi.hi is not None else (None, None, None, None)
    cap = capacity_profile(Bf, tension_min, tension_max, k).fault_tolerant_capacity
    guaranteed = tuple((float(best_lo) * q, worst_capacity(Bf, float(best_lo) * q, k, tension_min, tension_max))
                       for q in GUARANTEE_AT)
    return ToleranceReport(k, best_lo, up, Bp, lvl, F if Bp is not None else None, y, cap, guaranteed,
                           cases, time.monotonic() - t0)


def _check_time(deadline, time_limit):
    if deadline is not None and time.monotonic() > deadline:
        raise InputError(f"radius_tolerance: time limit {time_limit:g} s reached")


class _Case:
    """One failure set F and orthant σ: bounds lo ≤ ε*(F, σ) ≤ hi, both exact."""

    def __init__(self, Bq, Bf, S, supp, F, cols, rows, sigma, found):
        self.Bq, self.Bf, self.S, self.supp = Bq, Bf, S, supp
        self.F, self.cols, self.rows, self.sigma = F, cols, rows, sigma
        self.sg = np.array(sigma, dtype=float)[:, None]
        self.lo, self.hi, self.y, self.perturbed = Fraction(0), None, None, None
        self.found = found                           # shared per orthant: {column: weight} mixtures

    def reuse(self) -> Fraction:
        """Raise lo by the exact r(λ) of recent mixtures of this orthant that avoid F."""
        keep = set(self.cols)
        for lam in self.found[-REUSE:]:
            if set(lam) <= keep:
                r = _ratio(self.Bq, self.supp, self.rows, self.cols, self.sigma,
                           [lam.get(j, Fraction(0)) for j in self.cols])
                self.lo = max(self.lo, r)
        return self.lo

    def hi_key(self):
        return (self.hi is None, self.hi if self.hi is not None else 0)

    def step(self, eps: Fraction) -> bool:
        """LP at ε: raise lo by the exact r(λ), lower hi by the exact need of the dual y. Progress?"""
        sol = _lp(self.sg * self.Bf[:, self.cols] - float(eps) * self.S[:, self.cols])
        if sol is None:
            return False
        moved = False
        lam = _rational_simplex(sol[0])
        if lam is not None:
            r = _ratio(self.Bq, self.supp, self.rows, self.cols, self.sigma, lam)
            if r > self.lo:
                self.lo, moved = r, True
                self.found.append({j: w for j, w in zip(self.cols, lam) if w})
        up = _upper(self.Bq, self.supp, self.F, self.sigma, sol[1])
        if up[0] is not None and (self.hi is None or up[0] < self.hi):
            self.hi, self.perturbed, self.y = up[0], up[1], up[2]
            moved = True
        return moved


def _upper(Bq, supp, F, sigma, z):
    """The explicit perturbation from a row mixture z: (ε_up, B', y) — F fatal for B' — or Nones.

    Checked exactly: yᵀb'_j <= 0 for every tendon j outside F (so F is fatal for B').
    """
    if z is None:
        return None, None, None
    n, m = len(Bq), len(Bq[0])
    zq = _rational_simplex(np.maximum(z, 0.0))
    if zq is None:
        return None, None, None
    y = [sigma[i] * zq[i] for i in range(n)]
    cols = [j for j in range(m) if j not in F]
    need = Fraction(0)
    for j in cols:
        dot = sum(y[i] * Bq[i][j] for i in range(n))
        wt = sum(abs(y[i]) for i in range(n) if supp[i][j])
        if wt > 0:
            need = max(need, dot / wt)
        elif dot > 0:                                  # cannot happen: y vanishes on the support
            return None, None, None
    Bp = [list(r) for r in Bq]
    for j in cols:
        for i in range(n):
            if supp[i][j] and y[i] != 0:
                Bp[i][j] = Bq[i][j] - need * sigma[i]
    if any(sum(y[i] * Bp[i][j] for i in range(n)) > 0 for j in cols):
        return None, None, None
    return need, tuple(tuple(r) for r in Bp), tuple(y)


#: Errors, as fractions of ε, at which the worst-case capacity is reported.
GUARANTEE_AT = (0.25, 0.5, 0.75, 1.0)


def worst_capacity(Bf: np.ndarray, e: float, faults: int, t_min: float = 0.0, t_max: float = 1.0) -> float:
    """The smallest fault-tolerant capacity over every B' whose nonzero entries each differ by at most e.

    For a unit u in the orthant σ, the least uᵀb'_j is uᵀ(b_j − e·σ∘s_j) and the support function is
    nondecreasing in each uᵀb'_j, so every B' has h_{B'}(u) >= h_{B^σ}(u) with B^σ = B − e·σ∘S (S the
    support); B^σ is itself in the box. Hence the worst capacity is min over σ of the capacity of
    B^σ — exact whenever it is positive (0 inside every Z_σ: the minimum of the support function
    is then at a facet normal); 0 is returned otherwise.
    """
    Bf = np.asarray(Bf, dtype=float)
    n, m = Bf.shape
    S = (Bf != 0).astype(float)
    worst = np.inf
    for sigma in product((1.0, -1.0), repeat=n):
        Bs = Bf - e * np.array(sigma)[:, None] * S
        worst = min(worst, capacity_profile(Bs, t_min, t_max, faults).fault_tolerant_capacity)
    return max(float(worst), 0.0)


def tolerance_text(t: ToleranceReport, width: int = 110, column: int = 19) -> str:
    """Lines for ``synth check`` (values from ``column``, at most ``width`` characters)."""
    import textwrap

    pad = " " * column
    if t.epsilon is None:
        return "  radius tolerance".ljust(column) + "— (not controllable: no level to keep)"
    parts = [("  radius tolerance".ljust(column), f"ε = {fmt_down(t.epsilon, 6)} [certified exactly, {t.cases} cases]: every "
              f"nonzero b_ij may be off by less than ε (zeros stay zero) and the design stays {t.level}-fault "
              "tolerant")]
    if t.epsilon_upper is not None and t.perturbation is not None:
        fs = ", ".join(str(j + 1) for j in t.fatal_set)
        what = f"tendon(s) {fs} then fatal" if t.fatal_set else "not controllable even intact"
        parts.append((pad, f"upper side: errors of at most {fmt_up(t.epsilon_upper, 6)} lower it to "
                           f"{t.perturbed_level} ({what}; checked exactly)"))
    if t.capacity_guaranteed is not None:
        g = ", ".join(f"e = {fmt_down(e, 3)} → {fmt_down(max(c, 0.0))}" for e, c in t.capacity_guaranteed)
        parts.append((pad, f"worst fault-tolerant capacity over every error up to e (nominal {fmt_down(t.capacity)}): "
                           f"{g}"))
    return "\n".join(textwrap.fill(body, width=width, initial_indent=first, subsequent_indent=pad)
                     for first, body in parts)


#: ``synth solve --tolerance``: solves tried (the first, then larger minor margins ×4, ×16, … and new seeds).
TOLERANCE_ATTEMPTS = 4
#: Seconds ``synth check`` gives the tolerance before reporting it as not computed.
CHECK_TIME = 30.0


def tolerance_for_check(matrix, limits) -> tuple[dict, str]:
    """(JSON value, text lines) of ``radius_tolerance`` for ``synth check``; a note when too large or slow."""
    try:
        t = radius_tolerance(matrix, limits.tension_min, limits.tension_max, time_limit=CHECK_TIME)
    except InputError as e:
        return {"computed": False, "reason": str(e)}, f"  radius tolerance  not computed: {e}"
    return {"computed": True, **t.to_json()}, tolerance_text(t)
