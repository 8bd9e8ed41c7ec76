"""What a MuJoCo model's precision decides: the minors whose sign no rounding of its moment arms can change.

MuJoCo computes each moment arm in float64 with some rounding; synth takes
each nonzero entry of a column to be known within ``tol`` (the model's
precision, :data:`synth.models.mujoco.MOMENT_PRECISION` times the column's
largest moment arm), zeros exactly. For a minor D_S (columns S) of MuJoCo's
float64 matrix, read exactly, every matrix within that precision has a minor
within

    Π_{j∈S} (‖b_j‖ + ‖e_j‖) − Π_{j∈S} ‖b_j‖

of it (multilinearity in the columns, and Hadamard's inequality for every term
with a perturbation column ``e_j``, ``‖e_j‖ ≤ tol_j·√(nonzeros of b_j)``). A
minor is **decided** when it is larger than that bound (its sign is the sign
of the float64 minor), when it has two columns of one MuJoCo tendon (they are
positive multiples of one tendon Jacobian: exactly 0 for every rounding), or
when its columns have no perfect matching of nonzero entries (exactly 0 for
every rounding that keeps the zeros). Otherwise it is decided **only by
reading short values** when every nonzero entry of its columns was read as a
short decimal within the precision (an exported design with exactly
antiparallel tendons: its minor is 0 as written), and **undecided** else.

The verdict's status: ``exact`` when the fault-tolerance level is the same for
every sign the undecided and short-read minors could take (bounds per
hyperplane: each such minor may go to either side or to 0); ``short`` when it
is the same once the short-read minors are taken as read; ``undecided`` when it
is not — the level is then only known to lie in ``level_range``.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from synth.signs.combinatorics import minor_index
from synth.signs.exact import det_int, integer_rows
from synth.signs.minors import float_minors, hadamard_bounds
from synth.tolerances import SIGN_TRUST

#: Statuses of a model's verdict at its precision, with the words the report uses.
STATUS_WORDS = {
    "exact": "checked exactly at the model's precision",
    "short": "checked exactly for the moment arms read as short decimals",
    "undecided": "undecided at the model's precision",
}

#: Safety factor on the float evaluation of the perturbation bound (sums and products of a few
#: floats: relative error below 1e-14; the factor keeps a minor at the bound undecided).
BOUND_SLACK = 1.0 + 1e-9


@dataclass(frozen=True)
class Precision:
    """How far the model's precision decides a model's minors and verdict.

    ``status`` is ``exact``, ``short`` or ``undecided`` (:data:`STATUS_WORDS`);
    ``level_range`` the fault-tolerance levels the minors allow (−1: not
    controllable); ``undecided`` and ``short_read`` the column sets (0-based) of the minors
    undecided at the precision and of those decided only by the short values read;
    ``short_entries`` the nonzero entries read as short decimals and ``moved`` how many of
    them differ from MuJoCo's float64, by at most ``largest_move`` (relative to the column's precision
    scale, ≤ 1).
    """

    status: str
    relative: float
    level_range: tuple[int, int]
    level_read: int
    undecided: tuple[tuple[int, ...], ...]
    short_read: tuple[tuple[int, ...], ...]
    short_entries: int
    moved: int
    largest_move: float
    near_zero: int

    @property
    def words(self) -> str:
        return STATUS_WORDS[self.status]

    def to_json(self, names: tuple[str, ...] | None = None) -> dict[str, Any]:
        nm = (lambda S: [names[j] for j in S]) if names else (lambda S: [j + 1 for j in S])
        return {"status": self.status, "words": self.words, "relative_precision": self.relative,
                "level_range": list(self.level_range), "level_as_read": self.level_read,
                "undecided_minors": [nm(S) for S in self.undecided[:100]],
                "undecided_count": len(self.undecided),
                "short_read_minors": [nm(S) for S in self.short_read[:100]],
                "short_read_count": len(self.short_read),
                "short_entries": self.short_entries, "moved_entries": self.moved,
                "near_zero_minors": self.near_zero}


def _has_matching(mask: np.ndarray) -> bool:
    """A perfect matching in the bipartite graph rows × columns of a square 0/1 mask (Kuhn)."""
    n = mask.shape[0]
    match = [-1] * n                       # column → row

    def aug(i, seen):
        for j in np.flatnonzero(mask[i]).tolist():
            if j not in seen:
                seen.add(j)
                if match[j] < 0 or aug(match[j], seen):
                    match[j] = i
                    return True
        return False

    return all(aug(i, set()) for i in range(n))


def level_bounds(signs: np.ndarray, unknown: np.ndarray, n: int, m: int) -> tuple[int, int]:
    """Lowest and highest fault-tolerance level over every sign (−, 0, +) of the ``unknown`` minors.

    Per hyperplane S (n−1 columns) with p, q known columns strictly on each side and u unknown:
    the level is at least min(p, q) − 1 over the hyperplanes that may span (p + q + u > 0) and at
    most min(p + u, q + u, ⌊(p + q + u)/2⌋) − 1 over those that surely span (p + q > 0). Both are
    bounds (the minors are not independent), so equal bounds decide the level.

    >>> s = np.array([1, -1, 1], dtype=np.int8)       # (1, 0), (-1, 1), (-1, -1): controllable
    >>> level_bounds(s, np.zeros(3, bool), 2, 3)
    (0, 0)
    >>> level_bounds(s, np.array([True, False, False]), 2, 3)      # D12 could be 0 or negative
    (-1, 0)
    >>> level_bounds(np.zeros(3, dtype=np.int8), np.zeros(3, bool), 2, 3)      # rank 1: not controllable
    (-1, -1)
    """
    mi = minor_index(n, m)
    sides = signs[mi.ext_safe] * mi.ext_sign
    unk = unknown[mi.ext_safe] & (mi.ext_sign != 0)
    known = np.where(unk, 0, sides)
    p, q, u = (known > 0).sum(axis=1), (known < 0).sum(axis=1), unk.sum(axis=1)
    may = (p + q + u) > 0
    lo = int(np.minimum(p, q)[may].min()) - 1 if may.any() else -1
    sure = (p + q) > 0
    best = np.minimum(np.minimum(p + u, q + u), (p + q + u) // 2)
    hi = int(best[sure].min()) - 1 if sure.any() else (m - n if may.any() else -1)
    return lo, min(max(hi, -1), m - n)


def assess(read, signs_read: np.ndarray) -> Precision:
    """The :class:`Precision` of a :class:`synth.models.mujoco.ReadMatrix` whose read values have
    the exact minor signs ``signs_read`` (lexicographic order, as :func:`synth.signs.minors.compute_minors`)."""
    raw = np.asarray(read.raw, dtype=float)
    n, m = raw.shape
    mi = minor_index(n, m)
    sets = mi.sets
    norms = np.linalg.norm(raw, axis=0)
    enorm = np.asarray(read.tol, dtype=float) * np.sqrt((raw != 0).sum(axis=0))
    had = hadamard_bounds(raw, sets)
    bound = (np.prod((norms + enorm)[sets], axis=1) - had) * BOUND_SLACK
    vals = float_minors(raw, sets)
    # far beyond both the perturbation bound and the float error of the LU: decided by the float value
    near = np.flatnonzero(~(np.abs(vals) > bound + 2 * SIGN_TRUST * had))
    groups = np.asarray(read.groups)
    undecided, short_read = [], []
    unknown_u = np.zeros(len(sets), dtype=bool)       # undecided
    unknown_s = np.zeros(len(sets), dtype=bool)       # decided only by the short values read
    if len(near):
        Bi, scales = integer_rows([[Fraction(float(x)) for x in r] for r in raw.tolist()])
        scale = 1
        for s_ in scales:
            scale *= s_
        for p in near.tolist():
            S = sets[p].tolist()
            g = groups[S]
            if len(set(g.tolist())) < len(S):
                continue                                   # two columns of one tendon: 0 always
            sub = raw[:, S]
            if not _has_matching(sub != 0):
                continue                                   # no perfect matching of nonzeros: 0 always
            d = det_int([[Bi[i][j] for j in S] for i in range(n)])
            if abs(Fraction(d, scale)) > Fraction(float(bound[p])):
                continue                                   # decided by the exact float64 minor
            if bool(np.asarray(read.short)[:, S][sub != 0].all()):
                unknown_s[p] = True
                short_read.append(tuple(S))
            else:
                unknown_u[p] = True
                undecided.append(tuple(S))
    level_read = level_bounds(signs_read, np.zeros(len(sets), dtype=bool), n, m)[0]
    lo_u, hi_u = level_bounds(signs_read, unknown_u, n, m)
    lo_a, hi_a = level_bounds(signs_read, unknown_u | unknown_s, n, m)
    status = "exact" if lo_a == hi_a else "short" if lo_u == hi_u else "undecided"
    rng = (lo_a, hi_a) if status == "exact" else (lo_u, hi_u)
    short = np.asarray(read.short) & (raw != 0)
    moved = short & (np.asarray(read.values) != raw)
    tolb = np.broadcast_to(np.asarray(read.tol, dtype=float)[None, :], raw.shape)
    move = float((np.abs(np.asarray(read.values) - raw)[moved] / tolb[moved]).max(initial=0.0))
    return Precision(status, float(read.relative), rng, level_read, tuple(undecided), tuple(short_read),
                     int(short.sum()), int(moved.sum()), move, len(near))


#: Status codes of :func:`assess_batch`, per posture.
EXACT, SHORT, UNDECIDED = 0, 1, 2


def assess_batch(raw: np.ndarray, values: np.ndarray, short: np.ndarray, tol: np.ndarray, groups) -> np.ndarray:
    """The precision status of every posture of a workspace (N, n, m): :data:`EXACT`, :data:`SHORT`
    or :data:`UNDECIDED`, by the rules of :func:`assess` (the same bound, the same exemptions).

    Minors far from their bound are decided in one batched pass; only the few near ones are
    examined one by one (their zero pattern's perfect matching is cached per pattern).
    """
    from synth.models.mujoco import exact_reading
    from synth.signs.minors import compute_minors
    raw = np.asarray(raw, dtype=float)
    N, n, m = raw.shape
    out = np.zeros(N, dtype=np.int8)
    if N == 0:
        return out
    mi = minor_index(n, m)
    sets = mi.sets
    g = np.asarray(groups)[sets]
    gs = np.sort(g, axis=1)
    dup = (gs[:, 1:] == gs[:, :-1]).any(axis=1) if n > 1 else np.zeros(len(sets), dtype=bool)
    sub = np.transpose(raw[:, :, sets], (0, 2, 1, 3))                  # (N, C, n, n)
    vals = np.linalg.det(sub)
    norms = np.linalg.norm(raw, axis=1)                               # (N, m)
    enorm = np.asarray(tol, dtype=float) * np.sqrt((raw != 0).sum(axis=1))
    had = np.prod(norms[:, sets], axis=2)
    bound = (np.prod((norms + enorm)[:, sets], axis=2) - had) * BOUND_SLACK
    near = ~(np.abs(vals) > bound + 2 * SIGN_TRUST * had) & ~dup[None, :]
    matching: dict[tuple[bytes, int], bool] = {}
    for p in np.flatnonzero(near.any(axis=1)).tolist():
        pat = raw[p] != 0
        key = pat.tobytes()
        cand = []
        for c in np.flatnonzero(near[p]).tolist():
            if (key, c) not in matching:
                matching[(key, c)] = _has_matching(pat[:, sets[c]])
            if matching[(key, c)]:
                cand.append(c)
        if not cand:
            continue
        Bi, scales = integer_rows([[Fraction(float(x)) for x in r] for r in raw[p].tolist()])
        scale = 1
        for s_ in scales:
            scale *= s_
        unk_u = np.zeros(len(sets), dtype=bool)
        unk_s = np.zeros(len(sets), dtype=bool)
        for c in cand:
            S = sets[c].tolist()
            d = det_int([[Bi[i][j] for j in S] for i in range(n)])
            if abs(Fraction(d, scale)) > Fraction(float(bound[p, c])):
                continue
            if bool(np.asarray(short[p])[:, S][pat[:, S]].all()):
                unk_s[c] = True
            else:
                unk_u[c] = True
        if not (unk_u.any() or unk_s.any()):
            continue
        signs = compute_minors(exact_reading(values[p], short[p])).signs.copy()
        signs[dup] = 0
        lo_u, hi_u = level_bounds(signs, unk_u, n, m)
        lo_a, hi_a = level_bounds(signs, unk_u | unk_s, n, m)
        out[p] = EXACT if lo_a == hi_a else SHORT if lo_u == hi_u else UNDECIDED
    return out
