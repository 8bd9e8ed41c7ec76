"""Biquadratic final polynomials (Bokowski–Richter): certificates that no matrix has a sign pattern.

For a real matrix with uniform chirotope χ, every three-term Grassmann–Plücker
relation  D_Aab·D_Acd − D_Aac·D_Abd + D_Aad·D_Abc = 0  has three nonzero terms
t₁ + t₂ + t₃ = 0 whose signs χ fixes: two of one sign and one ("the big
term", index b) of the other. Then |t_b| = |t_j| + |t_k| > |t_j| for both other
terms j, and in the variables x_S = log|D_S|:

    x_{S_b} + x_{T_b} − x_{S_j} − x_{T_j} > 0        (one row a · x > 0 per (relation, j)).

If nonnegative multipliers λ, not all zero, make Σ λ_r a_r = 0, adding the
rows gives 0 > 0: no matrix has the signs χ. (Multiplying the corresponding
relations |t_b| > |t_j| gives a product identity that cannot hold — the final
polynomial.) The multipliers are found by one LP (Gordan's alternative to
the infeasible system of strict inequalities) and made exact: the support of
a vertex of {λ ≥ 0, Σλ = 1, Aᵀλ = 0} has, generically, a one-dimensional
exact kernel, whose positive integer generator is the certificate.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import gcd, lcm

import numpy as np
from scipy.optimize import linprog

from synth.signs.chirotope import gp_relations
from synth.signs.combinatorics import minor_index
from synth.signs.exact import nullspace


@dataclass(frozen=True)
class BFPRow:
    """One inequality |t_big| > |t_small| of a GP relation: A, (a, b, c, d), the two term indices."""

    A: tuple[int, ...]
    abcd: tuple[int, int, int, int]
    big: int        # 0, 1, 2: the term ab|cd, ac|bd, ad|bc
    small: int


@dataclass(frozen=True)
class FinalPolynomial:
    """A biquadratic final polynomial: rows with positive integer weights summing to zero."""

    rows: tuple[tuple[BFPRow, int], ...]

    def __len__(self) -> int:
        return len(self.rows)


def _rows(signs: np.ndarray, n: int, m: int):
    """The BFP inequalities of a uniform sign vector: (row, a-vector as {position: coef})."""
    mi = minor_index(n, m)
    pos = {tuple(S): i for i, S in enumerate(mi.sets.tolist())}
    out = []
    for r in gp_relations(n, m):
        t = [c * int(signs[pos[S]]) * int(signs[pos[T]]) for c, S, T in r.terms]
        plus = [i for i in range(3) if t[i] > 0]
        if len(plus) in (0, 3):
            raise ValueError("not a chirotope: a three-term Grassmann–Plücker relation has terms of one sign")
        big = plus[0] if len(plus) == 1 else next(i for i in range(3) if t[i] < 0)
        for j in range(3):
            if j == big:
                continue
            _, Sb, Tb = r.terms[big]
            _, Sj, Tj = r.terms[j]
            vec: dict[int, int] = {}
            for S, c in ((Sb, 1), (Tb, 1), (Sj, -1), (Tj, -1)):
                vec[pos[S]] = vec.get(pos[S], 0) + c
            out.append((BFPRow(r.A, r.abcd, big, j), vec))
    return out


def find_final_polynomial(signs: np.ndarray, n: int, m: int) -> FinalPolynomial | None:
    """A biquadratic final polynomial for the uniform chirotope ``signs``, or None if the LP finds none.

    None means only that this certificate does not exist (the pattern may still be non-realisable).
    """
    signs = np.asarray(signs)
    rows = _rows(signs, n, m)
    if not rows:
        return None
    N = minor_index(n, m).size
    R = len(rows)
    A = np.zeros((R, N))
    for i, (_, vec) in enumerate(rows):
        for p, c in vec.items():
            A[i, p] = c
    # λ ≥ 0, Σλ = 1, Aᵀλ = 0; a sparse vertex is wanted: minimise Σ λ weighted by random costs
    Aeq = np.vstack([A.T, np.ones((1, R))])
    beq = np.r_[np.zeros(N), 1.0]
    res = linprog(np.ones(R), A_eq=Aeq, b_eq=beq, bounds=[(0, None)] * R, method="highs-ds")
    if res.status != 0:
        return None
    lam = res.x
    supp = [i for i in range(R) if lam[i] > 1e-9 * lam.max()]
    exact = _exact_weights([rows[i][1] for i in supp], lam[supp], N)
    if exact is None:
        return None
    return FinalPolynomial(tuple((rows[i][0], w) for i, w in zip(supp, exact) if w > 0))


def _exact_weights(vecs: list[dict[int, int]], lam: np.ndarray, N: int) -> list[int] | None:
    """Positive integers w with Σ w_i vecs_i = 0 exactly, near the float λ (None if not found)."""
    used = sorted({p for v in vecs for p in v})
    where = {p: i for i, p in enumerate(used)}
    M = [[Fraction(0)] * len(vecs) for _ in used]
    for j, v in enumerate(vecs):
        for p, c in v.items():
            M[where[p]][j] = Fraction(c)
    K = nullspace(M)
    if not K:
        return None
    if len(K) == 1:
        w = K[0]
        if all(x < 0 for x in w):
            w = [-x for x in w]
        if not all(x > 0 for x in w):
            return None
        return _to_int(w)
    # several kernel directions: express the float λ in the basis, round the coefficients
    Kf = np.array([[float(x) for x in k] for k in K])
    coef, *_ = np.linalg.lstsq(Kf.T, lam / lam.max(), rcond=None)
    for den in (1, 2, 4, 8, 16, 64, 256, 1024, 10**4, 10**6):
        c = [Fraction(round(x * den), den) for x in coef]
        w = [sum((ci * k[j] for ci, k in zip(c, K)), Fraction(0)) for j in range(len(vecs))]
        if all(x >= 0 for x in w) and any(x > 0 for x in w):
            return _to_int(w)
    return None


def _to_int(w: list[Fraction]) -> list[int]:
    d = lcm(*[x.denominator for x in w])
    iw = [int(x * d) for x in w]
    g = 0
    for x in iw:
        g = gcd(g, x)
    return [x // g for x in iw] if g else iw
