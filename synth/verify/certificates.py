"""Certificates of controllability and their exact verification.

*Controllable* — the columns of B positively span Rⁿ — is certified by a
strictly positive null vector ξ > 0, Bξ = 0, together with rank B = n.
*Not controllable* is certified by a witness direction d ≠ 0 with dᵀb_j ≤ 0
for every column: then dᵀ(Bξ) ≤ 0 < dᵀd for all ξ ≥ 0, so the torque d is
never produced. Both are rational vectors checked here in exact arithmetic;
the floating-point LP that proposes a null vector is only a guess.

>>> from fractions import Fraction as F
>>> B = [[F(1), F(-1), F(0)], [F(0), F(1), F(-1)]]       # b1 + b2 + b3 = 0
>>> positive_null_vector(B)
[Fraction(1, 1), Fraction(1, 1), Fraction(1, 1)]
>>> check_witness([[F(1), F(1)], [F(0), F(1)]], [F(-1), F(0)])   # nothing pulls joint 1 backwards
True
"""
from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np

from synth.signs import exact as X
from synth.tolerances import LP_TOL


def check_positive_null_vector(B: X.Matrix, xi: Sequence[Fraction]) -> bool:
    """Exact: every ξ_j > 0 and Bξ = 0."""
    return len(xi) == len(B[0]) and all(x > 0 for x in xi) and all(v == 0 for v in X.matvec(B, xi))


def check_witness(B: X.Matrix, d: Sequence[Fraction]) -> bool:
    """Exact: d ≠ 0 and dᵀb_j ≤ 0 for every column j (torque d is never produced)."""
    if len(d) != len(B) or all(x == 0 for x in d):
        return False
    return all(v <= 0 for v in X.matvec(X.transpose(B), d))


def lp_positive_null(Bf: np.ndarray) -> np.ndarray | None:
    """Float guess: ξ ≥ 1 with Bξ = 0 minimising Σξ (HiGHS), or None."""
    from scipy.optimize import (
        linprog,  # imported on first use: keeps `synth` quick to start
    )

    n, m = Bf.shape
    for method in ("highs", "highs-ds", "highs-ipm"):     # a second and third opinion before giving up
        res = linprog(np.ones(m), A_eq=Bf, b_eq=np.zeros(n), bounds=[(1.0, None)] * m, method=method,
                      options={"primal_feasibility_tolerance": LP_TOL})
        if res.status == 0:
            return res.x
    return None


def _pivot_columns(B: X.Matrix, order: list[int]) -> list[int] | None:
    """The first n independent columns of B taken in ``order`` (exact), sorted."""
    n = len(B)
    _, piv = X.rref([[B[i][j] for j in order] for i in range(n)])
    return sorted(order[p] for p in piv) if len(piv) == n else None


def column_scales(B: X.Matrix) -> list[Fraction]:
    """Exact powers of two ``D_j`` with ``max_i |b_ij|·D_j`` in (1/2, 2) (1 for a zero column).

    Scaling a column by a positive number changes neither which ξ > 0 are null
    vectors (up to the same scaling) nor which d are witnesses, so the float
    LPs are run on B·D, whose columns are all of order one: entries from 1e-15
    to 1e15 in one matrix would otherwise defeat HiGHS.
    """
    out = []
    for j in range(len(B[0])):
        big = max(abs(B[i][j]) for i in range(len(B)))
        if big == 0:
            out.append(Fraction(1))
            continue
        e = big.numerator.bit_length() - big.denominator.bit_length()    # 2^(e-1) < big < 2^(e+1)
        out.append(Fraction(1, 2 ** e) if e >= 0 else Fraction(2 ** -e))
    return out


def positive_null_vector(B: X.Matrix, Bf: np.ndarray | None = None) -> list[Fraction] | None:
    """An exactly verified ξ > 0 with Bξ = 0, or None if none is found.

    Works on the column-scaled B·D (:func:`column_scales`) and maps back,
    ξ = D·y; see :func:`_positive_null_vector` for the construction.
    """
    D = column_scales(B)
    y = None
    if any(d != 1 for d in D):
        BD = [[b * d for b, d in zip(row, D)] for row in B]
        y = _positive_null_vector(BD, None)
        if y is not None:
            y = [d * v for d, v in zip(D, y)]
    else:
        y = _positive_null_vector(B, Bf)
    if y is None:
        y = _one_dimensional_null(B)
    if y is None:
        y = exact_positive_null(B)       # the float LP failed: decide exactly
    if y is None:
        return None
    s = min(y)
    xi = [x / s for x in y]
    return xi if check_positive_null_vector(B, xi) else None


def _one_dimensional_null(B: X.Matrix) -> list[Fraction] | None:
    """Exact fallback when the LP fails (entries spanning 30 orders of magnitude): a one-
    dimensional null space (rank n, m = n + 1, the usual case at such scales) is spanned
    by one exact vector, positive up to its sign or not at all."""
    ns = X.nullspace(B)
    if len(ns) != 1:
        return None
    v = ns[0]
    for c in (v, [-x for x in v]):
        if all(x > 0 for x in c):
            return c
    return None


def _positive_null_vector(B: X.Matrix, Bf: np.ndarray | None = None) -> list[Fraction] | None:
    """An exactly verified ξ > 0 with Bξ = 0, or None if the LP finds none.

    The LP proposes a float vertex ξ ≥ 1. A null vector is fixed by its
    entries off n independent pivot columns P: ξ_P = −B_P⁻¹ B_N ξ_N. P is taken
    among the largest entries (the LP's basic columns, so the others sit at
    their bound 1); the off-pivot entries are rounded to integers (after
    scaling the guess by 1, 10, 100, … if needed) and the pivot entries solved
    for exactly. The first ξ that is positive is returned, scaled so that its
    smallest entry is 1: the LP's vertex in exact rationals, with the shortest
    numbers it allows. Requires rank B = n.
    """
    if Bf is None:
        Bf = np.array([[float(x) for x in r] for r in B])
    n, m = Bf.shape
    guess = lp_positive_null(Bf)
    if guess is None:
        return None
    P = _pivot_columns(B, sorted(range(m), key=lambda j: -float(guess[j])))
    if P is None:
        return None
    Nc = [j for j in range(m) if j not in P]
    BP = [[B[i][j] for j in P] for i in range(n)]
    for e in range(13):
        xN = [Fraction(round(float(guess[j]) * 10 ** e)) for j in Nc]
        rhs = [-sum((B[i][j] * x for j, x in zip(Nc, xN)), Fraction(0)) for i in range(n)]
        xP = X.solve(BP, rhs)
        xi = [Fraction(0)] * m
        for j, x in zip(P, xP):
            xi[j] = x
        for j, x in zip(Nc, xN):
            xi[j] = x
        if check_positive_null_vector(B, xi):
            s = min(xi)
            return [x / s for x in xi]
    return None


def left_null_vector(B: X.Matrix) -> list[Fraction] | None:
    """A nonzero y with yᵀB = 0 when rank B < n (exact), else None."""
    ns = X.nullspace(X.transpose(B))
    return ns[0] if ns else None


#: The exact LPs below are dense rational simplex runs: they decide for up to this many
#: tendons (columns); larger matrices get None (no certificate) as before.
MAX_EXACT_LP_COLUMNS = 64


def exact_positive_null(B: X.Matrix) -> list[Fraction] | None:
    """ξ > 0 with Bξ = 0 by an exact rational LP, or None when there is none (a decision).

    With N an exact basis of the null space (m × d), maximise t subject to N y ≥ t·1 and
    1ᵀN y ≤ 1 (bounded: t ≤ 1/m; y = 0, t = 0 is feasible). A positive null vector exists
    iff the optimum t is positive, and then ξ = N y at the optimal vertex is one. Used when
    the float LP cannot find the cone (a thin cone of a nearly rank-deficient matrix).
    """
    if not B or not B[0] or len(B[0]) > MAX_EXACT_LP_COLUMNS:
        return None
    N = X.nullspace(B)
    if not N:
        return None
    m, d = len(B[0]), len(N)
    A = [[-N[k][j] for k in range(d)] + [Fraction(1)] for j in range(m)]
    A.append([sum(N[k], Fraction(0)) for k in range(d)] + [Fraction(0)])
    got = X.maximize([Fraction(0)] * d + [Fraction(1)], A, [Fraction(0)] * m + [Fraction(1)])
    if got is None or got[0] <= 0:
        return None
    y = got[1][:d]
    xi = [sum((N[k][j] * y[k] for k in range(d)), Fraction(0)) for j in range(m)]
    return xi if check_positive_null_vector(B, xi) else None


def exact_witness_by_lp(B: X.Matrix) -> list[Fraction] | None:
    """d ≠ 0 with dᵀb_j ≤ 0 for every column, by an exact rational LP, or None when there is
    none with some dᵀb_j < 0 (a decision for rank n: then B positively spans).

    Maximise −Σ_j dᵀb_j subject to Bᵀd ≤ 0 and −Σ_j dᵀb_j ≤ 1 (d = 0 is feasible). With rank
    n, B is not controllable iff the optimum is positive (a d with Bᵀd ≤ 0 and Σ dᵀb_j = 0 has
    Bᵀd = 0, so d = 0); the optimal vertex is then a witness.
    """
    if not B or not B[0] or len(B[0]) > MAX_EXACT_LP_COLUMNS:
        return None
    n, m = len(B), len(B[0])
    s = [sum(B[i], Fraction(0)) for i in range(n)]          # B·1
    A = [[B[i][j] for i in range(n)] for j in range(m)] + [[-v for v in s]]
    got = X.maximize([-v for v in s], A, [Fraction(0)] * m + [Fraction(1)])
    if got is None or got[0] <= 0:
        return None
    d = got[1]
    return d if check_witness(B, d) else None
