"""Minors of a structure matrix: float values, exact signs.

Every n×n minor is computed in floating point in one batched LU. Its sign is
trusted only when the value is provably far from zero (:func:`sign_threshold`
times the Hadamard bound, the product of the column norms); every other
minor — in particular every minor that is exactly zero, e.g. from a zero or a
repeated column — is decided again exactly, so a zero minor is a zero, not a
tiny number. The exact decision is an integer determinant of the row-scaled
integer matrix: by rounding a float determinant when its error bound is
below 1/2, else by fraction-free Bareiss elimination.

>>> from fractions import Fraction as F
>>> mn = compute_minors([[F(1), F(2), F(1)], [F(1), F(2), F(-1)]])
>>> mn.sign_dict()
{'12': 0, '13': -1, '23': -1}
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from synth.signs.combinatorics import MinorIndex, minor_index
from synth.signs.exact import det_int, integer_rows
from synth.tolerances import SIGN_TRUST

_EPS = float(np.finfo(float).eps)


def sign_threshold(n: int) -> float:
    """Relative size above which the sign of a float n×n determinant is certain.

    Gaussian elimination with partial pivoting (LAPACK ``getrf``, what
    ``numpy.linalg.det`` calls) computes the exact determinant of ``A + E``
    with each column ``‖e_j‖ ≤ δ‖a_j‖``, δ = γ_n·n^1.5·2^(n−1) (γ_n = n·eps/(1−n·eps);
    2^(n−1) is the worst-case growth of a column; Higham, *Accuracy and
    Stability*, Thm 9.3), plus ``eps`` for rounding the entries to floats. By
    multilinearity and Hadamard's inequality ``|det(A+E) − det A| ≤ H·((1+δ)^n − 1)``
    with ``H = Π‖a_j‖``. Twice that bound (for the final product and
    ``exp(log|det|)``) is still far below :data:`~synth.tolerances.SIGN_TRUST`
    for n ≤ 10; for larger n the bound itself is used.

    >>> sign_threshold(3) == SIGN_TRUST
    True
    >>> sign_threshold(14) > SIGN_TRUST
    True
    """
    g = n * _EPS / (1 - n * _EPS)
    delta = g * n ** 1.5 * 2.0 ** (n - 1) + _EPS
    return max(SIGN_TRUST, 2.0 * math.expm1(n * math.log1p(delta)))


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
        """Label ("123") → exact sign (1, −1 or 0)."""
        return dict(zip(self.index.labels, self.signs.tolist()))


def float_minors(Bf: np.ndarray, idx: np.ndarray, chunk: int = 100_000) -> np.ndarray:
    """Batched determinants of the column subsets ``idx`` of ``Bf``."""
    out = np.empty(len(idx))
    for a in range(0, len(idx), chunk):
        sub = np.transpose(Bf[:, idx[a:a + chunk]], (1, 0, 2))
        out[a:a + chunk] = np.linalg.det(sub)
    return out


def hadamard_bounds(Bf: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Π_{j∈S} ‖b_j‖ for every row S of ``idx`` (an upper bound on |D_S|)."""
    return np.prod(np.linalg.norm(Bf, axis=0)[idx], axis=1)


def _exact_integer_dets(B: list[list[Fraction]], sets: np.ndarray, n: int) -> tuple[list[int], int]:
    """Exact determinants of the row-scaled integer matrix on column sets ``sets``.

    Returns the integer determinants and the product of the row scales (the
    minors of B are these divided by it). When ``H·sign_threshold(n) < 1/4``
    for the integer columns, the float determinant is within 1/4 of the
    integer one and rounding it is exact; the rest go to Bareiss.
    """
    Bi, scales = integer_rows(B)
    scale = math.prod(scales)
    out: list[int] = [0] * len(sets)
    big = max((abs(x) for r in Bi for x in r), default=0)
    todo = np.arange(len(sets))
    if len(sets) and big < 2 ** 52:
        Bif = np.array(Bi, dtype=float)
        had = hadamard_bounds(Bif, sets)
        fast = np.flatnonzero(had * sign_threshold(n) < 0.25)
        if len(fast):
            d = np.rint(float_minors(Bif, sets[fast]))
            for p, v in zip(fast.tolist(), d.tolist()):
                out[p] = int(v)
        todo = np.flatnonzero(~(had * sign_threshold(n) < 0.25))
    if len(todo):
        cols = list(zip(*Bi))
        for p in todo.tolist():
            S = sets[p]
            out[p] = det_int([[cols[j][i] for j in S] for i in range(n)])
    return out, scale


def _float(q: Fraction) -> float:
    try:
        return float(q)
    except OverflowError:
        return math.copysign(math.inf, q)


def compute_minors(B: list[list[Fraction]], Bf: np.ndarray | None = None) -> Minors:
    """All n×n minors of the exact matrix ``B`` (n rows, m columns), signs exact.

    Parameters
    ----------
    B : the exact matrix (rows of Fractions).
    Bf : its float copy, if already at hand.

    Returns
    -------
    Minors : ``values`` (floats, lexicographic order of the column sets) and ``signs`` (exact:
        a float determinant is trusted only far from zero, see :data:`synth.tolerances.SIGN_TRUST`;
        the rest are recomputed exactly).

    Raises
    ------
    Nothing on purpose: ``B`` is trusted to be exact and rectangular (read it with
    :func:`synth.parse_matrix` or :func:`synth.load_design`).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> compute_minors([[F(1), F(0), F(-1)], [F(0), F(1), F(-1)]]).signs.tolist()
    [1, -1, 1]
    """
    n, m = len(B), len(B[0])
    if Bf is None:
        Bf = np.array([[float(x) for x in row] for row in B])
    mi = minor_index(n, m)
    vals = float_minors(Bf, mi.sets)
    had = hadamard_bounds(Bf, mi.sets)
    # trusted only with a usable bound: an under- or overflowed Hadamard bound (entries
    # near 1e±300) says nothing, and those minors are decided exactly too
    sure = (np.abs(vals) > sign_threshold(n) * had) & (had > 1e-290) & np.isfinite(had)
    unsure = np.flatnonzero(~sure)
    signs = np.sign(vals).astype(np.int8)
    if len(unsure):
        dets, scale = _exact_integer_dets(B, mi.sets[unsure], n)
        d = np.array([(x > 0) - (x < 0) for x in dets], dtype=np.int8)
        signs[unsure] = d
        vals[unsure] = [_float(Fraction(x, scale)) for x in dets]
    return Minors(mi, vals, signs, len(unsure))


def exact_minor(B: list[list[Fraction]], S) -> Fraction:
    """One minor exactly (columns ``S``, 0-based)."""
    Bi, scales = integer_rows(B)
    n = len(B)
    d = det_int([[Bi[i][j] for j in S] for i in range(n)])
    return Fraction(d, math.prod(scales))
