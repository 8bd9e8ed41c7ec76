"""Test configurations for the atlas: the Pappus configuration and its perturbations.

Pappus: points A₁, A₂, A₃ on one line, B₁, B₂, B₃ on another, and
C_ij = A_iB_j ∩ A_jB_i; the theorem says C₁₂, C₁₃, C₂₃ are collinear. The nine
points (tendons 1–9 = A₁ A₂ A₃ B₁ B₂ B₃ C₁₂ C₁₃ C₂₃) have nine collinear
triples, so nine zero minors. Giving each of them a sign ±1 ("perturbing"
the nine lines) yields 512 candidate uniform sign patterns. Realisable
perturbations are plentiful; Ringel's non-realisable uniform oriented matroid
on 9 elements arises as one whose signs contradict the theorem — the atlas
finds which by its own computation (tests and benchmarks/bench_atlas.py).
"""
from __future__ import annotations

from fractions import Fraction
from itertools import product

import numpy as np

from synth.signs.combinatorics import minor_index
from synth.verify.checks import exact_minor_signs


def _line(p, q):
    p, q = (p[0], p[1], 1), (q[0], q[1], 1)
    return (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])


def _meet(l, k):
    x = (l[1] * k[2] - l[2] * k[1], l[2] * k[0] - l[0] * k[2], l[0] * k[1] - l[1] * k[0])
    return (Fraction(x[0], x[2]), Fraction(x[1], x[2]))


def pappus_matrix(a=(0, 1, 3), b=(0, 2, 5)) -> list[list[Fraction]]:
    """3 × 9 exact matrix of homogeneous coordinates: A_i = (a_i, 0, 1), B_i = (b_i, 1, 1), then C₁₂, C₁₃, C₂₃."""
    A = [(Fraction(x), Fraction(0)) for x in a]
    B = [(Fraction(x), Fraction(1)) for x in b]
    C = [_meet(_line(A[i], B[j]), _line(A[j], B[i])) for i, j in ((0, 1), (0, 2), (1, 2))]
    pts = A + B + C
    return [[p[0] for p in pts], [p[1] for p in pts], [Fraction(1)] * 9]


def pappus_perturbations(a=(0, 1, 3), b=(0, 2, 5)):
    """(zero minors as 0-based triples, iterator over the 512 sign vectors with every zero set to ±1)."""
    mi = minor_index(3, 9)
    signs = exact_minor_signs(pappus_matrix(a, b))
    chi = np.array([signs[tuple(S)] for S in mi.sets.tolist()], dtype=np.int8)
    zeros = np.flatnonzero(chi == 0)

    def gen():
        for sg in product((1, -1), repeat=len(zeros)):
            x = chi.copy()
            x[zeros] = sg
            yield x
    return [tuple(mi.sets[z].tolist()) for z in zeros], gen()
