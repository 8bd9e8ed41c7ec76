"""Minors of a structure matrix: float values, exact signs.

Every n×n minor is computed in floating point in one batched LU; a sign is
trusted only when the value is far from zero relative to the Hadamard bound
(:data:`synth.tolerances.SIGN_TRUST`). All other minors are recomputed
exactly (fraction-free Bareiss on the row-scaled integer matrix), so a zero
minor is a zero, not a tiny number.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .combinatorics import MinorIndex, minor_index
from .exact import det_int, integer_rows
from .tolerances import SIGN_TRUST


@dataclass(frozen=True)
class Minors:
    """All n×n minors of B (lexicographic order of ``index.sets``).

    ``values`` are floats (exactly 0.0 where the exact minor is zero),
    ``signs`` exact (int8: −1, 0, 1), ``recomputed`` how many were decided
    again exactly.
    """

    index: MinorIndex
    values: np.ndarray
    signs: np.ndarray
    recomputed: int

    def sign_dict(self) -> dict[str, int]:
        return dict(zip(self.index.labels, self.signs.tolist()))


def float_minors(Bf: np.ndarray, idx: np.ndarray, chunk: int = 200_000) -> np.ndarray:
    """Batched determinants of the column subsets ``idx`` of ``Bf``."""
    out = np.empty(len(idx))
    for a in range(0, len(idx), chunk):
        sub = np.transpose(Bf[:, idx[a:a + chunk]], (1, 0, 2))
        out[a:a + chunk] = np.linalg.det(sub)
    return out


def compute_minors(B: list[list[Fraction]], Bf: np.ndarray | None = None) -> Minors:
    """All n×n minors of the exact matrix ``B`` (n rows, m columns)."""
    n, m = len(B), len(B[0])
    if Bf is None:
        Bf = np.array([[float(x) for x in row] for row in B])
    mi = minor_index(n, m)
    vals = float_minors(Bf, mi.sets)
    had = np.prod(np.linalg.norm(Bf, axis=0)[mi.sets], axis=1)
    unsure = np.flatnonzero(~(np.abs(vals) > SIGN_TRUST * had))
    signs = np.sign(vals).astype(np.int8)
    if len(unsure):
        Bi, scales = integer_rows(B)
        cols = list(zip(*Bi))  # integer columns
        scale = float(np.prod([float(s) for s in scales]))
        for p in unsure.tolist():
            S = mi.sets[p]
            d = det_int([[cols[j][i] for j in S] for i in range(n)])
            signs[p] = (d > 0) - (d < 0)
            vals[p] = 0.0 if d == 0 else d / scale
    return Minors(mi, vals, signs, len(unsure))


def exact_minor(B: list[list[Fraction]], S) -> Fraction:
    """One minor exactly (columns ``S``, 0-based)."""
    Bi, scales = integer_rows(B)
    n = len(B)
    d = det_int([[Bi[i][j] for j in S] for i in range(n)])
    s = 1
    for x in scales:
        s *= x
    return Fraction(d, s)
