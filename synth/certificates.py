"""Certificates of controllability and their exact verification.

*Controllable* — the columns of B positively span Rⁿ — is certified by a
strictly positive null vector ξ > 0, Bξ = 0, together with rank B = n.
*Not controllable* is certified by a witness direction d ≠ 0 with dᵀb_j ≤ 0
for every column: then dᵀ(Bξ) ≤ 0 < dᵀd for all ξ ≥ 0, so the torque d is
never produced. Both are rational vectors checked here in exact arithmetic;
the floating-point LP that proposes a null vector is only a guess.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np
from scipy.optimize import linprog

from . import exact as X
from .tolerances import LP_TOL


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
    n, m = Bf.shape
    res = linprog(np.ones(m), A_eq=Bf, b_eq=np.zeros(n), bounds=[(1.0, None)] * m, method="highs",
                  options={"primal_feasibility_tolerance": LP_TOL})
    return res.x if res.status == 0 else None


def positive_null_vector(B: X.Matrix, Bf: np.ndarray | None = None) -> list[Fraction] | None:
    """An exactly verified ξ > 0 with Bξ = 0, or None if the LP finds none.

    The LP's float answer is projected exactly onto the null space of B
    (ξ − Bᵀ(BBᵀ)⁻¹Bξ in rationals) and checked; requires rank B = n.
    """
    if Bf is None:
        Bf = np.array([[float(x) for x in r] for r in B])
    guess = lp_positive_null(Bf)
    if guess is None:
        return None
    xi = [Fraction(float(x)).limit_denominator(10**12) for x in guess]
    Bt = X.transpose(B)
    BBt = [[sum((a * b for a, b in zip(r1, r2)), Fraction(0)) for r2 in B] for r1 in B]
    try:
        lam = X.solve(BBt, X.matvec(B, xi))
    except ZeroDivisionError:
        return None
    corr = X.matvec(Bt, lam)
    xi = [a - b for a, b in zip(xi, corr)]
    if not check_positive_null_vector(B, xi):
        return None
    # make it readable: scale so that the smallest entry is 1
    s = min(xi)
    return [x / s for x in xi]


def left_null_vector(B: X.Matrix) -> list[Fraction] | None:
    """A nonzero y with yᵀB = 0 when rank B < n (exact), else None."""
    ns = X.nullspace(X.transpose(B))
    return ns[0] if ns else None
