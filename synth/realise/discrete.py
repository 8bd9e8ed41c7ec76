"""Buildable pulley sizes: the best fault-tolerant capacity with every entry from a catalogue.

A machinist offers a few pulley radii (``--radii 0.5,1``) or a grid (``--grid
0.25``: multiples of G up to r_max). Every entry of B must then be 0 or ± one
of those sizes, and the design must still survive any f broken tendons. The
objective is the fault-tolerant capacity (the smallest capacity radius over
all failure sets of size ≤ f; it is positive exactly when the design is
f-fault tolerant with t_min = 0, and a design that is not loses every
comparison).

Method — rounding plus an exact-checked local search:

1. **Starts** from the continuous optimum B* (what ``synth solve`` found): B*
   rounded to the nearest allowed value of the same sign (the sign pattern is
   kept: the pattern is what makes B* fault tolerant), B* scaled so its largest
   entry is the largest size and rounded the same way (capacity grows with the
   entries: the continuous optimum sits at the radius limit, the catalogue's
   largest size may be smaller), plain nearest rounding (zeros allowed), and
   the sign pattern with every nonzero entry at the largest size.
2. **Local search** from each start over the whole catalogue (signs and zeros
   may change): steepest ascent over every single-entry change, evaluated in
   one vectorised batch (:func:`batch_capacity`: all hyperplane normals of
   every candidate at once); when no single change helps, pairs of entries
   moved to neighbouring values; then random kicks of a few entries followed
   by an ascent over single changes (the full one when it finds a better design), while the
   time budget lasts.
3. **Exact check** of the winner: its entries are rationals from the
   catalogue, its fault-tolerance level is decided from exact minor signs and
   re-checked by the independent verifier (one exact certificate per failure
   set); its capacity is recomputed by :func:`synth.analysis.capacity.capacity_profile`
   with the exact signs.

Why this and not a MILP or SAT search: the capacity is a minimum over
C(m, n−1)·(#failure sets) support values, each a *nonlinear* (piecewise
bilinear / determinant) function of the entries, so an exact MILP over
magnitudes would need a big-M disjunction per hyperplane and per failure set
— thousands of binaries already at (4, 8) — while the sign pattern of the
continuous optimum already fixes the combinatorics. Local moves on a
vectorised evaluator cost microseconds each, and the exact check makes any
result trustworthy whatever the search did. :func:`exhaustive` (every
multiset of columns, the capacity being invariant under tendon renumbering)
is the oracle the tests and the benchmark compare with where it is small
enough.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations, combinations_with_replacement
from math import comb

import numpy as np

from synth.analysis.capacity import capacity_profile
from synth.errors import InputError
from synth.numfmt import fmt_down, fmt_up
from synth.signs import exact as X
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.minors import compute_minors
from synth.verify.checks import verify_fault_tolerance

#: At most this many sizes in a catalogue (2·K + 1 values per entry): the local search evaluates
#: every single-entry change, nm·2K candidates, in one batch.
MAX_SIZES = 40
#: Default seconds for the search (the rounding and one ascent always run).
DEFAULT_TIME = 10.0
#: Candidates evaluated per numpy batch, at most (memory: batch · C(m, n−1) · (n + m) floats) ...
BATCH = 4096
#: ... and at most this many floats in the batch's largest arrays (about 160 MB).
BATCH_FLOATS = 20_000_000
#: Size guard: C(m, n−1) · m · (failure sets) per candidate evaluation.
MAX_WORK = 5_000_000
#: |uᵀb_e| below this fraction of the column scale counts as "on the hyperplane": catalogue
#: entries are short rationals, so exact zeros come out of float determinants as ~1e-16.
ZERO = 1e-9
#: Random kicks (iterated local search) after the ascents from the starts: on the benchmark sizes
#: the ascents alone already reach the best value found with 30 kicks; a few guard against a poor start.
KICKS = 3
#: Largest exhaustive search (multisets of columns) :func:`exhaustive` accepts.
EXHAUSTIVE_MAX = 2_200_000


@dataclass(frozen=True)
class Catalogue:
    """The allowed magnitudes (exact, increasing) and how they were asked for."""

    sizes: tuple[Fraction, ...]
    label: str

    def values(self) -> tuple[Fraction, ...]:
        """Every allowed entry: −sizes (decreasing magnitude), 0, +sizes."""
        return tuple([-s for s in reversed(self.sizes)] + [Fraction(0)] + list(self.sizes))

    def allows(self, q: Fraction) -> bool:
        return q == 0 or abs(q) in self.sizes


def radii_catalogue(text, radius_min: float = 0.0, radius_max: float | None = None,
                    param: str = "--radii") -> Catalogue:
    """Parse ``"0.5,1"`` (or a sequence) into a catalogue; sizes exact (0.1 is 1/10)."""
    items = [s.strip() for s in text.split(",")] if isinstance(text, str) else list(text)
    if not items or any(s == "" for s in items):
        raise InputError(f"{param}: expected a comma-separated list of positive sizes, e.g. 0.5,1; got {text!r}")
    try:
        sizes = sorted({X.to_fraction(s) for s in items})
    except (ValueError, TypeError, ZeroDivisionError):
        raise InputError(f"{param}: expected numbers such as 0.5,1 or 1/3; got {text!r}") from None
    if sizes[0] <= 0:
        raise InputError(f"{param}: sizes must be positive (0 is always allowed), got {X.fmt(sizes[0])}")
    if len(sizes) > MAX_SIZES:
        raise InputError(f"{param}: {len(sizes)} sizes, at most {MAX_SIZES}")
    if radius_max is not None and sizes[-1] > X.to_fraction(radius_max):
        raise InputError(f"{param}: size {X.fmt(sizes[-1])} exceeds --radius-max {radius_max:g}; drop it or "
                         "raise --radius-max")
    if sizes[0] < X.to_fraction(radius_min):
        raise InputError(f"{param}: size {X.fmt(sizes[0])} is below --radius-min {radius_min:g}")
    return Catalogue(tuple(sizes), f"radii {','.join(X.fmt(s) for s in sizes)}")


def grid_catalogue(step, radius_max: float = 1.0, radius_min: float = 0.0, param: str = "--grid") -> Catalogue:
    """Multiples of ``step`` in [radius_min, radius_max] (step read exactly: 0.1 is 1/10)."""
    try:
        g = X.to_fraction(step)
    except (ValueError, TypeError, ZeroDivisionError):
        raise InputError(f"{param}: expected a positive number such as 0.25, got {step!r}") from None
    if g <= 0:
        raise InputError(f"{param}: expected a positive step, got {step!r}")
    rmax = X.to_fraction(radius_max)
    k = int(rmax / g)
    if k > MAX_SIZES:
        many = f"{k:.3g}" if k < 10 ** 300 else f"~1e{len(str(k)) - 1}"     # float(k) would overflow
        raise InputError(f"{param} {step!r}: {many} sizes up to radius-max {radius_max:g}, at most {MAX_SIZES}; "
                         "use a coarser grid")
    sizes = [g * i for i in range(1, k + 1) if g * i >= X.to_fraction(radius_min)]
    if not sizes:
        raise InputError(f"{param} {X.fmt(g)}: no multiple of the step lies in [radius-min, radius-max] = "
                         f"[{radius_min:g}, {radius_max:g}]")
    return Catalogue(tuple(sizes), f"grid {X.fmt(g)} (|b| <= {X.fmt(sizes[-1])})")


# ----------------------------------------------------------------- evaluation
class _Evaluator:
    """Fault-tolerant capacity of many n × m matrices at once (float; the winner is re-checked exactly)."""

    def __init__(self, n: int, m: int, faults: int, t_min: float, t_max: float):
        self.n, self.m, self.t_min, self.t_max = n, m, t_min, t_max
        hyper = list(combinations(range(m), n - 1))
        self.hyper = np.array(hyper, dtype=int).reshape(len(hyper), n - 1)
        H = len(self.hyper)
        member = np.zeros((H, m), dtype=bool)
        for h, S in enumerate(self.hyper):
            member[h, list(S)] = True
        self.member = member
        self.failures = [F for k in range(faults + 1) for F in combinations(range(m), k)]
        work = H * m * len(self.failures)
        if work > MAX_WORK:
            raise InputError(f"--radii/--grid: {n} joints, {m} tendons and {faults} fault(s) give {work} terms per "
                             f"candidate capacity, more than {MAX_WORK}; the discrete search is for smaller designs")
        self.batch = max(1, min(BATCH, BATCH_FLOATS // max(1, H * (n + m + 4))))
        self.count = 0

    def __call__(self, Bs: np.ndarray) -> np.ndarray:
        Bs = np.asarray(Bs, dtype=float)
        out = np.empty(len(Bs))
        for a in range(0, len(Bs), self.batch):
            out[a:a + self.batch] = self._batch(Bs[a:a + self.batch])
        self.count += len(Bs)
        return out

    def _normals(self, Bs: np.ndarray) -> np.ndarray:
        K, n = len(Bs), self.n
        if n == 1:
            return np.ones((K, len(self.hyper), 1))
        cols = np.moveaxis(Bs[:, :, self.hyper], 2, 1)          # (K, H, n, n−1)
        U = np.empty((K, len(self.hyper), n))
        for k in range(n):                                      # u_k = (−1)^(k+n−1) det(rows ≠ k)
            rows = [i for i in range(n) if i != k]
            U[:, :, k] = (-1) ** (k + n - 1) * _det(cols[:, :, rows, :])
        return U

    def _batch(self, Bs: np.ndarray) -> np.ndarray:
        U = self._normals(Bs)                                    # (K, H, n)
        Xs = np.einsum("khi,kim->khm", U, Bs)                   # uᵀb_e, 0 for e ∈ S
        cof = np.sqrt(np.einsum("khi,khi->kh", U, U))            # (K, H)
        scale = np.abs(Bs).max(axis=(1, 2), initial=0.0) ** self.n
        tiny = (ZERO * np.maximum(scale, 1e-300))[:, None, None]
        off = np.abs(Xs) > tiny                                  # strictly off the hyperplane
        Xs = np.where(off, Xs, 0.0)
        pos = np.maximum(Xs, 0.0)
        P_all, T_all, off_all = pos.sum(axis=2), Xs.sum(axis=2), off.sum(axis=2)
        good_cof = cof > tiny[:, :, 0] ** ((self.n - 1) / self.n) if self.n > 1 else np.ones(cof.shape, bool)
        inv = np.divide(1.0, cof, out=np.zeros_like(cof), where=good_cof)
        best = np.full(len(Bs), np.inf)
        tmin, tmax = self.t_min, self.t_max
        for F in self.failures:
            Fl = list(F)
            if F:
                P = P_all - pos[:, :, Fl].sum(axis=2)
                N = (T_all - Xs[:, :, Fl].sum(axis=2)) - P
                valid = good_cof & ((off_all - off[:, :, Fl].sum(axis=2)) > 0) & ~self.member[:, Fl].any(axis=1)
            else:
                P, N, valid = P_all, T_all - P_all, good_cof & (off_all > 0)
            h = np.minimum((tmax * P + tmin * N) * inv, -(tmin * P + tmax * N) * inv)
            r = np.where(valid, h, np.inf).min(axis=1)
            # no hyperplane of the remaining columns: they span less than Rⁿ; radius 0 if ξ = 0 is allowed
            r = np.where(np.isinf(r), 0.0 if tmin == 0 else -np.inf, r)
            best = np.minimum(best, r)
        return best


def _det(A: np.ndarray) -> np.ndarray:
    """Determinants of the trailing square matrices (explicit for sizes 1–3, LU otherwise)."""
    k = A.shape[-1]
    if k == 1:
        return A[..., 0, 0]
    if k == 2:
        return A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
    if k == 3:
        return (A[..., 0, 0] * (A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1])
                - A[..., 0, 1] * (A[..., 1, 0] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 0])
                + A[..., 0, 2] * (A[..., 1, 0] * A[..., 2, 1] - A[..., 1, 1] * A[..., 2, 0]))
    return np.linalg.det(A)


def batch_capacity(Bs, faults: int, t_min: float = 0.0, t_max: float = 1.0) -> np.ndarray:
    """Fault-tolerant capacity (float) of each matrix in ``Bs`` (K × n × m), vectorised.

    >>> B = np.array([[1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0]])
    >>> batch_capacity([B], 0).tolist(), batch_capacity([B], 1).tolist()
    ([1.0], [0.0])
    """
    Bs = np.asarray(Bs, dtype=float)
    return _Evaluator(Bs.shape[1], Bs.shape[2], faults, t_min, t_max)(Bs)


# ----------------------------------------------------------------- search
@dataclass(frozen=True)
class DiscreteResult:
    """A buildable design: every entry from the catalogue, verified exactly."""

    matrix: tuple[tuple[Fraction, ...], ...]
    catalogue: Catalogue
    faults: int
    fault_tolerance: int                 # exact
    capacity_radius: float
    fault_tolerant_capacity: float       # recomputed by capacity_profile with the exact signs
    continuous_capacity: float | None    # the unrestricted design's, if given
    verified: bool
    checks: tuple[str, ...]
    evaluations: int
    seconds: float
    stopped: str                         # "converged" | "time limit"

    @property
    def given_up(self) -> float | None:
        if self.continuous_capacity is None:
            return None
        return self.continuous_capacity - self.fault_tolerant_capacity

    @property
    def ok(self) -> bool:
        return self.verified and self.fault_tolerance >= self.faults

    def to_json(self) -> dict:
        return {"catalogue": self.catalogue.label, "sizes": [X.fmt(s) for s in self.catalogue.sizes],
                "matrix": [[float(q) for q in r] for r in self.matrix],
                "matrix_exact": [[X.fmt(q) for q in r] for r in self.matrix],
                "faults": self.faults, "fault_tolerance": self.fault_tolerance,
                "capacity_radius": self.capacity_radius, "fault_tolerant_capacity": self.fault_tolerant_capacity,
                "continuous_capacity": self.continuous_capacity, "capacity_given_up": self.given_up,
                "verified": self.verified, "checks": list(self.checks), "evaluations": self.evaluations,
                "seconds": round(self.seconds, 3), "stopped": self.stopped}


def _nearest_codes(B: np.ndarray, vals: np.ndarray, keep_sign: bool) -> np.ndarray:
    d = np.abs(B[..., None] - vals)                             # (n, m, V)
    if keep_sign:
        sign_v, sign_b = np.sign(vals), np.sign(B)[..., None]
        d = np.where(sign_v == sign_b, d, np.inf)
    return d.argmin(axis=-1)


def _starts(B0: np.ndarray, vals: np.ndarray) -> list[np.ndarray]:
    big = float(np.abs(B0).max()) if B0.size else 0.0
    starts = [_nearest_codes(B0, vals, True)]
    if big > 0:
        starts.append(_nearest_codes(B0 * (vals.max() / big), vals, True))
    starts.append(_nearest_codes(B0, vals, False))
    full = np.where(B0 > 0, len(vals) - 1, np.where(B0 < 0, 0, len(vals) // 2))
    starts.append(full)
    uniq = []
    for s in starts:
        if not any(np.array_equal(s, u) for u in uniq):
            uniq.append(s)
    return uniq


class _Search:
    def __init__(self, ev: _Evaluator, vals: np.ndarray, deadline: float, rng, fixed: np.ndarray | None = None):
        self.ev, self.vals, self.deadline, self.rng = ev, vals, deadline, rng
        self.V = len(vals)
        self.fixed = fixed          # (n, m) bool: entries the routing mask keeps at 0 (never moved)

    def free(self, i: int, j: int) -> bool:
        return self.fixed is None or not self.fixed[i, j]

    def value(self, codes):
        return float(self.ev(self.vals[codes][None])[0])

    def ascend(self, codes: np.ndarray, f: float, pairs: bool = True) -> tuple[np.ndarray, float, bool]:
        """Steepest ascent over single-entry changes, then neighbouring pair moves; True if converged."""
        n, m = codes.shape
        while True:
            if time.monotonic() > self.deadline:
                return codes, f, False
            cands = []
            for i in range(n):
                for j in range(m):
                    if not self.free(i, j):
                        continue
                    for v in range(self.V):
                        if v != codes[i, j]:
                            c = codes.copy()
                            c[i, j] = v
                            cands.append(c)
            vals = self.ev(self.vals[np.array(cands)])
            k = int(vals.argmax())
            if vals[k] > f * (1 + 1e-12) + 1e-15:
                codes, f = cands[k], float(vals[k])
                continue
            if not pairs:
                return codes, f, True
            # pairs: both entries moved by one step (or to zero / sign flip) at once
            cands = []
            flat = [(i, j) for i in range(n) for j in range(m) if self.free(i, j)]
            for (a, b) in combinations(flat, 2):
                for da in (-1, 1):
                    for db in (-1, 1):
                        va, vb = codes[a] + da, codes[b] + db
                        if 0 <= va < self.V and 0 <= vb < self.V:
                            c = codes.copy()
                            c[a], c[b] = va, vb
                            cands.append(c)
            if time.monotonic() > self.deadline:
                return codes, f, False
            vals = self.ev(self.vals[np.array(cands)]) if cands else np.array([-np.inf])
            k = int(vals.argmax())
            if vals[k] > f * (1 + 1e-12) + 1e-15:
                codes, f = cands[k], float(vals[k])
                continue
            return codes, f, True

    def kick(self, codes: np.ndarray, k: int) -> np.ndarray:
        c = codes.copy()
        n, m = c.shape
        free = [(i, j) for i in range(n) for j in range(m) if self.free(i, j)]
        for _ in range(k):
            i, j = free[self.rng.integers(len(free))]
            c[i, j] = self.rng.integers(self.V)
        return c


def discretise(B0, faults: int, catalogue: Catalogue, tension_min: float = 0.0, tension_max: float = 1.0,
               time_limit: float | None = None, seed: int = 0, continuous_capacity: float | None = None,
               kicks: int | None = None, progress=None, mask=None) -> DiscreteResult:
    """Best fault-tolerant capacity with every entry 0 or ± a catalogue size, starting from ``B0``.

    ``B0`` is the continuous design (n × m, exact or float). Returns the best matrix found within
    ``time_limit`` seconds (default :data:`DEFAULT_TIME`), checked exactly; ``kicks`` bounds the
    iterated-local-search restarts (default :data:`KICKS`, fewer if the time runs out). ``mask``:
    a routing mask (text or (n, m) array of + - 0 *); its zeros stay 0 (a tendon that does not
    cross a joint is not given a pulley there).
    """
    t0 = time.monotonic()
    B0f = np.array([[float(x) for x in r] for r in B0], dtype=float)
    n, m = B0f.shape
    if not 0 <= faults <= m - n:
        raise InputError(f"faults: expected 0..{m - n} for {n} joints and {m} tendons, got {faults}")
    budget = DEFAULT_TIME if time_limit is None else float(time_limit)
    if not budget > 0:
        raise InputError(f"--time-limit: expected a positive number of seconds, got {time_limit!r}")
    vals_exact = catalogue.values()
    vals = np.array([float(v) for v in vals_exact])
    ev = _Evaluator(n, m, faults, tension_min, tension_max)
    fixed = None
    if mask is not None:
        from synth.problem.spec import parse_routing

        fixed = parse_routing(mask, n, m) == "0"
        if np.any(B0f[fixed] != 0):
            raise InputError("mask: the continuous design has a nonzero entry where the routing mask has 0")
    search = _Search(ev, vals, t0 + budget, np.random.default_rng(seed), fixed)
    zero = int(np.flatnonzero(vals == 0)[0]) if np.any(vals == 0) else None
    best_codes, best_f, converged = None, -np.inf, True
    for s in _starts(B0f, vals):
        if fixed is not None and zero is not None:
            s = np.where(fixed, zero, s)
        c, f, conv = search.ascend(s, search.value(s))
        converged &= conv
        if f > best_f:
            best_codes, best_f = c, f
    max_kicks = KICKS if kicks is None else kicks
    for r in range(max_kicks):
        if time.monotonic() > search.deadline:
            converged = False
            break
        c0 = search.kick(best_codes, 2 + r % 3)
        c, f, conv = search.ascend(c0, search.value(c0), pairs=False)    # cheap ascent after a kick ...
        if f > best_f:
            c, f, conv = search.ascend(c, f)                              # ... the full one only if it helps
            best_codes, best_f = c, f
            if progress:
                progress(f"discrete search: fault-tolerant capacity {best_f:.6g} after {ev.count} evaluations")
    M = tuple(tuple(vals_exact[int(k)] for k in row) for row in best_codes)
    return _verified(M, catalogue, faults, tension_min, tension_max, continuous_capacity, ev.count,
                     time.monotonic() - t0, "converged" if converged else "time limit")


def _verified(M, catalogue, faults, t_min, t_max, continuous_capacity, evaluations, seconds, stopped):
    n, m = len(M), len(M[0])
    checks, ok = [], True
    if all(catalogue.allows(q) for r in M for q in r):
        checks.append(f"every entry is 0 or ± a size of the catalogue ({catalogue.label}), exactly")
    else:
        ok = False
        checks.append("an entry is outside the catalogue")
    mn = compute_minors([list(r) for r in M])
    level = fault_tolerance_from_signs(mn.signs, n, m)
    v = verify_fault_tolerance([list(r) for r in M], level)
    ok &= v.ok
    checks += list(v.checked) + list(v.problems)
    Bf = np.array([[float(q) for q in r] for r in M])
    cap = capacity_profile(Bf, t_min, t_max, faults, values=mn.values, signs=mn.signs)
    return DiscreteResult(M, catalogue, faults, level, cap.capacity_radius, cap.fault_tolerant_capacity,
                          continuous_capacity, ok, tuple(checks), evaluations, seconds, stopped)


# ----------------------------------------------------------------- oracle
def exhaustive_size(n: int, m: int, catalogue: Catalogue) -> int:
    """Number of multisets of m nonzero columns over the catalogue (what :func:`exhaustive` evaluates)."""
    cols = (2 * len(catalogue.sizes) + 1) ** n - 1
    return comb(cols + m - 1, m)


def exhaustive(n: int, m: int, faults: int, catalogue: Catalogue, tension_min: float = 0.0,
               tension_max: float = 1.0, time_limit: float | None = None) -> DiscreteResult | None:
    """The optimum over every matrix with entries from the catalogue (None if stopped by the time limit).

    The capacity does not depend on the order of the tendons, so every multiset of m nonzero
    columns is evaluated once (a zero column only lowers the level's chances and never the
    capacity radius of a fault-tolerant design — it is excluded).
    """
    t0 = time.monotonic()
    size = exhaustive_size(n, m, catalogue)
    if size > EXHAUSTIVE_MAX:
        raise InputError(f"exhaustive: {size} column multisets, more than {EXHAUSTIVE_MAX}")
    vals_exact = catalogue.values()
    vals = np.array([float(v) for v in vals_exact])
    V = len(vals)
    grid = np.array(np.meshgrid(*[np.arange(V)] * n, indexing="ij")).reshape(n, -1).T   # (V^n, n)
    grid = grid[~np.all(grid == V // 2, axis=1)]                                      # no zero column
    colvals = vals[grid]                                                               # (C, n)
    ev = _Evaluator(n, m, faults, tension_min, tension_max)
    best_f, best = -np.inf, None
    it = combinations_with_replacement(range(len(grid)), m)
    while True:
        chunk = [c for _, c in zip(range(BATCH * 4), it)]
        if not chunk:
            break
        idx = np.array(chunk)
        Bs = np.transpose(colvals[idx], (0, 2, 1))                                     # (K, n, m)
        f = ev(Bs)
        k = int(f.argmax())
        if f[k] > best_f:
            best_f, best = float(f[k]), idx[k]
        if time_limit is not None and time.monotonic() - t0 > time_limit:
            return None
    M = tuple(tuple(vals_exact[int(grid[c][i])] for c in best) for i in range(n))
    return _verified(M, catalogue, faults, tension_min, tension_max, None, ev.count, time.monotonic() - t0,
                     "exhaustive")


def discrete_text(d: DiscreteResult, width: int = 110) -> str:
    """Lines for ``synth solve --radii/--grid`` (at most ``width`` characters but the matrix rows)."""
    import textwrap

    pad = " " * 20
    cells = [[X.fmt(q) for q in r] for r in d.matrix]
    w = max(len(c) for r in cells for c in r)
    L = [f"  buildable sizes   {d.catalogue.label}: every entry 0 or ± a listed size"]
    L += ["      [ " + "  ".join(c.rjust(w) for c in r) + " ]" for r in cells]
    status = "verified exactly" if d.verified else "NOT verified"
    if d.fault_tolerance >= d.faults:
        body = [f"{d.fault_tolerance}-fault tolerant [{status}]; fault-tolerant capacity "
                f"{fmt_down(d.fault_tolerant_capacity)} (radius {fmt_down(d.capacity_radius)} with no failure)"]
    else:
        body = [f"no {d.faults}-fault-tolerant design found with these sizes (best level {d.fault_tolerance}) "
                f"[{status}]"]
    if d.continuous_capacity is not None:
        g = d.given_up
        word = "given up" if g >= 0 else "gained (a better optimum than the continuous one)"
        lost = fmt_up(g) if g >= 0 else fmt_down(-g)       # a loss rounded up, a gain down
        body.append(f"against the unrestricted design's {fmt_down(d.continuous_capacity)}: {lost} {word}")
    body.append(f"search: rounding + exact-checked local search, {d.evaluations} evaluations, {d.seconds:.2f} s "
                f"({d.stopped})")
    L += [textwrap.fill(x, width=width, initial_indent=pad, subsequent_indent=pad) for x in body]
    return "\n".join(L)


def exhaustive_signs_size(B0, catalogue: Catalogue) -> int:
    """Matrices :func:`exhaustive_signs` evaluates: |sizes| ** (nonzero entries of B0)."""
    nnz = sum(1 for r in B0 for x in r if x != 0)
    return len(catalogue.sizes) ** nnz


def exhaustive_signs(B0, faults: int, catalogue: Catalogue, tension_min: float = 0.0, tension_max: float = 1.0,
                     time_limit: float | None = None) -> DiscreteResult | None:
    """The optimum with B0's sign pattern kept (zeros stay zero, every other entry ± a size of its sign).

    The oracle for the restriction the rounding starts from (the local search may leave the
    pattern). None if stopped by the time limit.
    """
    t0 = time.monotonic()
    B0f = np.array([[float(x) for x in r] for r in B0], dtype=float)
    n, m = B0f.shape
    size = exhaustive_signs_size(B0f.tolist(), catalogue)
    if size > EXHAUSTIVE_MAX:
        raise InputError(f"exhaustive_signs: {size} matrices, more than {EXHAUSTIVE_MAX}")
    sizes = np.array([float(s) for s in catalogue.sizes])
    idx = np.argwhere(B0f != 0)
    signs = np.sign(B0f[B0f != 0])
    ev = _Evaluator(n, m, faults, tension_min, tension_max)
    K, nnz = len(sizes), len(idx)
    best_f, best = -np.inf, None
    step = BATCH * 4
    for a in range(0, size, step):
        codes = (np.arange(a, min(size, a + step))[:, None] // (K ** np.arange(nnz))[None, :]) % K   # base-K digits
        Bs = np.zeros((len(codes), n, m))
        Bs[:, idx[:, 0], idx[:, 1]] = signs * sizes[codes]
        f = ev(Bs)
        k = int(f.argmax())
        if f[k] > best_f:
            best_f, best = float(f[k]), codes[k]
        if time_limit is not None and time.monotonic() - t0 > time_limit:
            return None
    M = [[Fraction(0)] * m for _ in range(n)]
    for (i, j), c, s in zip(idx, best, signs):
        M[i][j] = catalogue.sizes[int(c)] * int(s)
    return _verified(tuple(tuple(r) for r in M), catalogue, faults, tension_min, tension_max, None, ev.count,
                     time.monotonic() - t0, "exhaustive")
