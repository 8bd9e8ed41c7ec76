"""Minors of a float matrix and their derivatives: batched cofactors, values and gradients.

The gradient of a determinant is its cofactor matrix: D_S(B + Δ) ≈ D_S(B) + ⟨cof(B_S), Δ_S⟩,
which is how every minor (and every facet normal) is linearised in the SLP and the polish.
"""
from __future__ import annotations

import numpy as np

from synth.tolerances import COFACTOR_INVERSE_TRUST


def cofactors(M: np.ndarray) -> np.ndarray:
    """Batched cofactor matrices: C[k, i, j] = (−1)^(i+j) det(M_k without row i, column j).

    Well-conditioned matrices use C = det(M)·M⁻ᵀ; the rest (|det| tiny against
    the product of column norms) are expanded minor by minor.
    """
    K, n, _ = M.shape
    if n == 1:
        return np.ones_like(M)
    if K == 0:
        return np.zeros_like(M)
    if n == 2:          # polynomial formulas: exact for any conditioning, and no LAPACK call
        C = np.empty_like(M)
        C[:, 0, 0], C[:, 0, 1], C[:, 1, 0], C[:, 1, 1] = M[:, 1, 1], -M[:, 1, 0], -M[:, 0, 1], M[:, 0, 0]
        return C
    if n == 3:          # the columns of cof(M) are b×c, c×a, a×b for the columns a, b, c of M
        (a0, b0, c0), (a1, b1, c1), (a2, b2, c2) = M[:, 0].T, M[:, 1].T, M[:, 2].T
        C = np.empty_like(M)
        C[:, 0, 0], C[:, 1, 0], C[:, 2, 0] = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
        C[:, 0, 1], C[:, 1, 1], C[:, 2, 1] = c1 * a2 - c2 * a1, c2 * a0 - c0 * a2, c0 * a1 - c1 * a0
        C[:, 0, 2], C[:, 1, 2], C[:, 2, 2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        return C
    d = np.linalg.det(M)
    had = np.prod(np.linalg.norm(M, axis=1), axis=1)
    good = np.abs(d) > COFACTOR_INVERSE_TRUST * had
    C = np.empty_like(M)
    if good.any():
        C[good] = d[good, None, None] * np.transpose(np.linalg.inv(M[good]), (0, 2, 1))
    bad = np.flatnonzero(~good)
    if len(bad):
        # near-singular: from the SVD M = U Σ Vᵀ, cof(M) = det U·det V·U adj(Σ) Vᵀ with
        # adj(Σ)_ii = Π_{j≠i} σ_j (no division by the small singular value)
        U, sv, Vt = np.linalg.svd(M[bad])
        lead = np.ones_like(sv)
        for i in range(n):
            lead[:, i] = np.prod(np.delete(sv, i, axis=1), axis=1)
        sgn = np.linalg.det(U) * np.linalg.det(Vt)
        C[bad] = sgn[:, None, None] * ((U * lead[:, None, :]) @ Vt)
    return C


def minors_and_grads(B: np.ndarray, sets: np.ndarray, grads: bool = True):
    """Values of the minors ``sets`` (K, n) and their gradients wrt vec(B) (row-major)."""
    n, m = B.shape
    sub = np.transpose(B[:, sets], (1, 0, 2))       # (K, n, n)
    D = np.linalg.det(sub)
    if not grads:
        return D, None
    C = cofactors(sub)
    K = len(sets)
    G = np.zeros((K, n * m))
    flat = np.arange(n)[None, :, None] * m + sets[:, None, :]   # (K, n, n): entry (i, S_j)
    G[np.arange(K)[:, None, None], flat] = C
    return D, G
