"""Start matrices of the realiser: start strategies, the cyclic start, and batched feasible starts.

A *start strategy* is a function ``(setup, offset) -> iterable of flat start matrices``
(internal units, r_max = 1; ``offset``: starts produced by the strategies before it). The
realiser draws starts from ``RealiseSettings.starts.strategies`` in order, until enough of them
have reached the pattern's signs (:func:`start_points`). To add one, write such a function and
name it in :data:`STRATEGIES` (or put the function itself in the settings).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np

from synth.errors import InputError
from synth.problem.spec import as_problem
from synth.realise.bounds import impose_mask, make_bounds
from synth.realise.differentials import cofactors
from synth.settings import RealiseSettings
from synth.signs.combinatorics import minor_index
from synth.tolerances import CYCLIC_ZERO, FREE_TOL, GN_RIDGE, TINY

if TYPE_CHECKING:
    from synth.realise.setup import Setup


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

    >>> cyclic_start(2, 4).round(3).tolist()
    [[1.0, -1.0, 1.0, -1.0], [-0.924, 0.383, 0.383, -0.924]]
    """
    theta = np.pi * (m - np.arange(m) - 0.5) / m
    B = np.cos(np.outer(np.arange(n), theta)) * ((-1.0) ** np.arange(m))[None, :]
    B /= np.abs(B).max()
    B[np.abs(B) < CYCLIC_ZERO] = 0.0      # cos(kθ) that are exactly 0 in exact arithmetic
    if r_min > 0:
        small = np.abs(B) < r_min
        B[small] = np.where(B[small] >= 0, r_min, -r_min)
    return B


def random_matrices(rng: np.random.Generator, shape, r_min: float, magnitude_min: float) -> np.ndarray:
    """Random entries: magnitudes uniform in [max(r_min, magnitude_min), 1], signs ±1 at random."""
    mag = rng.uniform(max(r_min, magnitude_min), 1.0, shape)
    sgn = np.where(rng.random(shape) < 0.5, -1.0, 1.0)
    return mag * sgn


# ------------------------------------------------------------------ strategies
def given_starts(setup: "Setup", offset: int) -> Iterator[np.ndarray]:
    """The ``initial`` matrices of :func:`synth.realise`, clipped into the limits."""
    for x in setup.inits:
        yield x.copy()


def cyclic_starts(setup: "Setup", offset: int) -> Iterator[np.ndarray]:
    """:func:`cyclic_start`, when it applies (no pattern, free routing, a capacity objective)."""
    if setup.use_cyclic:
        yield cyclic_start(setup.n, setup.m, max(setup.rmin, 0.0)).ravel()


def random_starts(setup: "Setup", offset: int) -> Iterator[np.ndarray]:
    """Seeded random matrices (the mask's zeros and sides imposed), without end.

    The k-th start overall (k >= ``offset``) draws from child k of the seed's
    :class:`numpy.random.SeedSequence`, spawned in turn, so a seed reproduces every start.
    """
    master = np.random.SeedSequence(setup.spec.seed)
    N = setup.n * setup.m
    k = offset
    while True:
        rng = np.random.default_rng(master.spawn(k + 1)[k])
        x = random_matrices(rng, N, setup.rmin, setup.settings.starts.magnitude_min)
        if setup.n == 1 and setup.rmin > 0 and len(setup.sig):
            # one joint: the minors are the entries, and with |b| >= r_min no step moves an entry
            # across 0, so a start on the wrong side of a minor could never reach the pattern
            x[setup.sets[:, 0]] = np.abs(x[setup.sets[:, 0]]) * setup.sig
        yield impose_mask(x, setup.mask, setup.fixed_min)
        k += 1


#: Start strategies by name (``StartSettings.strategies``).
STRATEGIES: dict[str, Callable[["Setup", int], Iterable[np.ndarray]]] = {
    "given": given_starts, "cyclic": cyclic_starts, "random": random_starts}


def strategy(s) -> Callable[["Setup", int], Iterable[np.ndarray]]:
    """A start strategy from its name or the function itself (an unknown name is an InputError)."""
    if callable(s):
        return s
    if s not in STRATEGIES:
        raise InputError(f"strategies: unknown start strategy {s!r}; expected one of {', '.join(STRATEGIES)} "
                         "or a function (setup, offset) -> start matrices", params=("strategies",))
    return STRATEGIES[s]


def start_points(setup: "Setup") -> Iterator[np.ndarray]:
    """Every start of the settings' strategies, in order (each strategy begins when the last ends)."""
    k = 0
    for s in setup.settings.starts.strategies:
        for x in strategy(s)(setup, k):
            yield x
            k += 1


# ------------------------------------------------------------------ batched
def feasible_starts(patterns: Sequence[Mapping[tuple[int, ...], int]], problem, m: int | None = None, *,
                    starts: int = 2, settings: RealiseSettings | None = None, **fields) -> list[list[np.ndarray]]:
    """Start matrices for many patterns at once: for each pattern, up to ``starts`` float matrices
    (user units) that already have every sign of the pattern with |D_S| ≥ 2δ, within the radius
    limits and the routing mask.

    ``problem``: a :class:`synth.ProblemSpec` (its margin, radius limits, routing and seed are
    used) or the number of joints, with ``m`` and those fields given here.

    All patterns × starts are moved together by damped Gauss–Newton steps (batched numpy, no LP):
    from random matrices, each step is the least-norm change that lifts every minor below the
    target (``StartSettings.gn_target``, internal units, r_max = 1) to it, linearised, capped at
    ``gn_rho`` per entry and projected back into the limits. A start still wrong after
    ``gn_iters`` steps is dropped (the realiser's own random starts, with the LP feasibility
    phase, take over). Reproducible for a seed.
    """
    spec = as_problem(problem, m, **fields)
    if not patterns:
        return []
    st = (settings or RealiseSettings()).starts
    n, m = spec.n, spec.m
    iters = int(st.gn_iters)
    mask = spec.mask
    R = spec.limits.radius_max
    rmin = spec.limits.radius_min / R
    delta = spec.delta / R ** n
    bounds, fixed_min = make_bounds(n, m, rmin, mask, (settings or RealiseSettings()).mask_min_fraction)
    mi = minor_index(n, m)
    sets = mi.sets
    K, N = len(sets), n * m
    pos = {S: k for k, S in enumerate(map(tuple, sets.tolist()))}
    sig = np.zeros((len(patterns), K))
    for i, p in enumerate(patterns):
        for S, v in p.items():
            sig[i, pos[tuple(S)]] = v
    sig = np.repeat(sig, starts, axis=0)                     # (P, K), 0: minor not constrained
    rng = np.random.default_rng(np.random.SeedSequence([spec.seed, 0x6E]))
    X = random_matrices(rng, (len(sig), N), rmin, st.magnitude_min)
    if n == 1 and rmin > 0:        # one joint: the entries are the minors (see random_starts)
        X = np.where(sig != 0, np.abs(X) * sig, X)
    X = impose_mask(X, mask, fixed_min)
    free = bounds.hi - bounds.lo > FREE_TOL
    need, target = st.gn_keep_margins * delta, max(st.gn_target, st.gn_target_margins * delta)
    flat = np.arange(n)[None, :, None] * m + sets[:, None, :]          # (K, n, n): entry (i, S_j)
    done = np.zeros(len(sig), dtype=bool)
    act = np.arange(len(sig))
    for step_no in range(iters + 1):
        B = X[act].reshape(-1, n, m)
        sub = np.transpose(B[:, :, sets], (0, 2, 1, 3))               # (P, K, n, n)
        v = sig[act] * np.linalg.det(sub)
        ok = ((v >= need) | (sig[act] == 0)).all(axis=1)
        done[act[ok]] = True
        keep = ~ok
        act, v, sub = act[keep], v[keep], sub[keep]
        if not len(act) or step_no == iters:
            break
        P = len(act)
        C = cofactors(sub.reshape(-1, n, n)).reshape(P, K, n, n)
        J = np.zeros((P, K, N))
        J[:, np.arange(K)[:, None, None], flat] = C
        low = (sig[act] != 0) & (v < target)
        J *= (sig[act] * low)[:, :, None]
        J[:, :, ~free] = 0.0
        r = np.where(low, target - v, 0.0)
        M = J @ np.transpose(J, (0, 2, 1))
        M[:, np.arange(K), np.arange(K)] += GN_RIDGE + (~low)
        y = np.linalg.solve(M, r[:, :, None])[:, :, 0]
        d = np.einsum("pk,pkn->pn", y, J)
        step = np.abs(d).max(axis=1)
        d *= np.minimum(1.0, st.gn_rho / np.maximum(step, TINY))[:, None]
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
