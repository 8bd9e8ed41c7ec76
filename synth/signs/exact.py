"""Exact rational linear algebra (fractions.Fraction, Python integers).

Small and dependable: used to decide signs that floating point cannot, and
to verify every certificate synth prints. Nothing here rounds.

>>> to_fraction(1.4), to_fraction("1/3"), to_fraction(0.1) + to_fraction(0.2) == to_fraction(0.3)
(Fraction(7, 5), Fraction(1, 3), True)
>>> det_int([[2, 1], [4, 2]]), fmt(det([[Fraction(1, 2), 1], [1, 3]]))
(0, '1/2')
>>> cofactor_normal([[Fraction(1), Fraction(0)]])      # u·x = det[(1, 0), x] = x₂
[Fraction(0, 1), Fraction(1, 1)]
"""
from __future__ import annotations

from fractions import Fraction
from math import lcm
from typing import Sequence

Matrix = list[list[Fraction]]


#: Longest number text and largest decimal exponent read exactly: far beyond any
#: double (1e±308), small enough that the exact integer stays a few kB.
MAX_NUMBER_CHARS, MAX_EXPONENT = 1000, 1000


def to_fraction(x) -> Fraction:
    """Read a number exactly.

    Floats are read by their shortest decimal representation, so ``0.7``
    becomes ``7/10`` (the number the user wrote), not the binary double.
    Strings such as ``"1/3"`` or ``"-2.5"`` and integers are read exactly.
    """
    if isinstance(x, Fraction):
        return x
    if isinstance(x, bool):
        raise TypeError("a boolean is not a number")
    if isinstance(x, int):
        return Fraction(x)
    if isinstance(x, float):
        return Fraction(repr(float(x)))  # float(): numpy 2 scalars repr as np.float64(...)
    if isinstance(x, str):
        x = x.strip()
        if len(x) > MAX_NUMBER_CHARS:
            raise ValueError(f"a number of {len(x)} characters (at most {MAX_NUMBER_CHARS})")
        _, e, exp = x.lower().partition("e")
        if e and exp.lstrip("+-").isdigit() and int(exp) > MAX_EXPONENT or e and exp.lstrip("+-").isdigit() \
                and int(exp) < -MAX_EXPONENT:
            # Fraction("1e999999999") would build a billion-digit integer
            raise ValueError(f"exponent {exp} out of range (at most ±{MAX_EXPONENT})")
        return Fraction(x)
    # numpy scalars and the like
    try:
        import numpy as np

        if isinstance(x, np.integer):
            return Fraction(int(x))
        if isinstance(x, np.floating):
            return Fraction(repr(float(x)))
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"cannot read {x!r} as an exact number")


def integer_rows(B: Matrix) -> tuple[list[list[int]], list[int]]:
    """Scale each row by the positive LCM of its denominators.

    Returns ``(B_int, scales)`` with ``B_int[i] = scales[i] * B[i]`` all
    integers. Scaling a row by a positive number multiplies every n×n minor by
    that number, so the minor *signs* of ``B_int`` are those of ``B``.
    """
    out, scales = [], []
    for row in B:
        d = lcm(*[q.denominator for q in row]) if row else 1
        out.append([int(q * d) for q in row])
        scales.append(d)
    return out, scales


def det_int(M: Sequence[Sequence[int]]) -> int:
    """Determinant of a square integer matrix, fraction-free (Bareiss)."""
    n = len(M)
    if n == 0:
        return 1
    A = [list(r) for r in M]
    sign = 1
    prev = 1
    for k in range(n - 1):
        if A[k][k] == 0:
            for i in range(k + 1, n):
                if A[i][k] != 0:
                    A[k], A[i] = A[i], A[k]
                    sign = -sign
                    break
            else:
                return 0
        akk = A[k][k]
        for i in range(k + 1, n):
            aik = A[i][k]
            Ai, Ak = A[i], A[k]
            for j in range(k + 1, n):
                Ai[j] = (Ai[j] * akk - aik * Ak[j]) // prev
        prev = akk
    return sign * A[n - 1][n - 1]


def det(M: Sequence[Sequence[Fraction]]) -> Fraction:
    """Exact determinant of a square rational matrix."""
    n = len(M)
    if n == 0:
        return Fraction(1)
    A = [list(map(Fraction, r)) for r in M]
    d = Fraction(1)
    for k in range(n):
        p = next((i for i in range(k, n) if A[i][k] != 0), None)
        if p is None:
            return Fraction(0)
        if p != k:
            A[k], A[p] = A[p], A[k]
            d = -d
        d *= A[k][k]
        for i in range(k + 1, n):
            f = A[i][k] / A[k][k]
            if f:
                for j in range(k, n):
                    A[i][j] -= f * A[k][j]
    return d


def rref(M: Matrix) -> tuple[Matrix, list[int]]:
    """Reduced row echelon form and pivot columns, exactly."""
    A = [list(r) for r in M]
    rows = len(A)
    cols = len(A[0]) if rows else 0
    piv: list[int] = []
    r = 0
    for c in range(cols):
        p = next((i for i in range(r, rows) if A[i][c] != 0), None)
        if p is None:
            continue
        A[r], A[p] = A[p], A[r]
        inv = 1 / A[r][c]
        A[r] = [x * inv for x in A[r]]
        for i in range(rows):
            if i != r and A[i][c] != 0:
                f = A[i][c]
                A[i] = [a - f * b for a, b in zip(A[i], A[r])]
        piv.append(c)
        r += 1
        if r == rows:
            break
    return A, piv


def rank(M: Matrix) -> int:
    return len(rref(M)[1]) if M and M[0] else 0


def transpose(M: Matrix) -> Matrix:
    return [list(c) for c in zip(*M)] if M else []


def matvec(M: Matrix, x: Sequence[Fraction]) -> list[Fraction]:
    return [sum((a * b for a, b in zip(row, x)), Fraction(0)) for row in M]


def nullspace(M: Matrix) -> list[list[Fraction]]:
    """A basis of the right null space of ``M``, exactly."""
    if not M:
        return []
    cols = len(M[0])
    R, piv = rref(M)
    free = [c for c in range(cols) if c not in piv]
    basis = []
    for f in free:
        v = [Fraction(0)] * cols
        v[f] = Fraction(1)
        for i, p in enumerate(piv):
            v[p] = -R[i][f]
        basis.append(v)
    return basis


def solve(A: Matrix, b: Sequence[Fraction]) -> list[Fraction]:
    """Solve the square nonsingular system ``A x = b`` exactly."""
    n = len(A)
    aug = [list(A[i]) + [Fraction(b[i])] for i in range(n)]
    R, piv = rref(aug)
    if piv != list(range(n)):
        raise ZeroDivisionError("singular system")
    return [R[i][n] for i in range(n)]


def cofactor_normal(cols: Sequence[Sequence[Fraction]]) -> list[Fraction]:
    """Normal ``u`` of the span of n−1 vectors in Rⁿ with ``u·x = det[cols, x]``.

    ``cols`` is a list of n−1 column vectors of length n.
    """
    n = len(cols[0]) if cols else 1
    if n == 1:
        return [Fraction(1)]
    u = []
    for i in range(n):
        sub = [[cols[j][r] for j in range(n - 1)] for r in range(n) if r != i]
        u.append((-1) ** (i + n - 1) * det(sub))
    return u


def fmt(q: Fraction) -> str:
    """A rational as a short string: ``3``, ``-7/10``."""
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def maximize(c: Sequence[Fraction], A: Matrix, b: Sequence[Fraction]) -> tuple[Fraction, list[Fraction]] | None:
    """Exact LP: max cᵀx subject to A x ≤ b, x free, where b ≥ 0 (so x = 0 is feasible).

    A dense simplex in rationals with Bland's rule (it cannot cycle), started from the slack
    basis. Returns (optimal value, an optimal vertex x), or None when the LP is unbounded.
    Meant for the small certificate LPs (tens of rows) that floating point cannot settle.

    >>> maximize([1, 1], [[1, 2], [3, 1]], [4, 6])        # the vertex (8/5, 6/5)
    (Fraction(14, 5), [Fraction(8, 5), Fraction(6, 5)])
    """
    rows, nv = len(A), len(c)
    b = [to_fraction(v) for v in b]
    if any(v < 0 for v in b):
        raise ValueError("maximize: needs b >= 0 (x = 0 feasible)")
    q = 2 * nv + rows                          # x⁺, x⁻, slacks
    T = []
    for i in range(rows):
        a = [to_fraction(v) for v in A[i]]
        T.append(a + [-v for v in a] + [Fraction(int(k == i)) for k in range(rows)] + [b[i]])
    cc = [to_fraction(v) for v in c]
    z = [-v for v in cc] + cc + [Fraction(0)] * rows + [Fraction(0)]   # z_j = −(reduced cost)
    basis = list(range(2 * nv, q))
    while True:
        e = next((j for j in range(q) if z[j] < 0), None)          # Bland: the first improving column
        if e is None:
            break
        best = None
        for i in range(rows):
            if T[i][e] > 0:
                ratio = T[i][q] / T[i][e]
                if best is None or ratio < best[0] or (ratio == best[0] and basis[i] < basis[best[1]]):
                    best = (ratio, i)
        if best is None:
            return None                                             # unbounded along column e
        r = best[1]
        inv = 1 / T[r][e]
        T[r] = [v * inv for v in T[r]]
        for i in range(rows):
            if i != r and T[i][e] != 0:
                f = T[i][e]
                T[i] = [u - f * v for u, v in zip(T[i], T[r])]
        if z[e] != 0:
            f = z[e]
            z = [u - f * v for u, v in zip(z, T[r])]
        basis[r] = e
    val = [Fraction(0)] * q
    for i, j in enumerate(basis):
        val[j] = T[i][q]
    x = [val[j] - val[nv + j] for j in range(nv)]
    return z[q], x
