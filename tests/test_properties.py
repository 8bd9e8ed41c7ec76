"""Property tests on random matrices: the exact test against independent computations.

Every property here compares synth's exact hyperplane test with something
computed another way: one LP per failure set (written here, not taken from
synth), brute force over all failure sets, exact Bareiss determinants, the
geometry of the transformed matrix. Matrices include small integers with
zeros and repeated or parallel columns, where floating point is least
trustworthy.
"""
from __future__ import annotations

from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from synth import Limits, analyse, compute_minors
from synth.signs.chirotope import fatal_sets, fault_tolerance_from_signs
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ----------------------------------------------------------------------------- strategies

@st.composite
def int_matrices(draw, max_n=3, max_m=7, lo=-2, hi=2, min_n=1):
    """Small-integer matrices; some columns repeated, scaled or negated copies of others, some zero."""
    n = draw(st.integers(min_n, max_n))
    m = draw(st.integers(n, max_m))
    cols = []
    for _ in range(m):
        kind = draw(st.sampled_from(["fresh", "fresh", "fresh", "copy", "zero"])) if cols else "fresh"
        if kind == "fresh":
            cols.append([draw(st.integers(lo, hi)) for _ in range(n)])
        elif kind == "copy":
            src = draw(st.sampled_from(cols))
            f = draw(st.sampled_from([1, 1, 2, -1]))
            cols.append([f * x for x in src])
        else:
            cols.append([0] * n)
    return [[cols[j][i] for j in range(m)] for i in range(n)]


@st.composite
def decimal_matrices(draw, max_n=3, max_m=7):
    """Entries with one decimal (read exactly: 1.4 is 7/5), as the paper writes them."""
    n = draw(st.integers(1, max_n))
    m = draw(st.integers(n + 1, max_m))
    return [[draw(st.integers(-30, 30)) / 10 for _ in range(m)] for _ in range(n)]


matrices = st.one_of(int_matrices(), decimal_matrices())


# ----------------------------------------------------------------------------- independent oracles

def lp_controllable(B: np.ndarray) -> bool:
    """Direct test, independent of synth: rank n and an LP finds ξ ≥ 1 with Bξ = 0."""
    n, m = B.shape
    if m == 0 or np.linalg.matrix_rank(B) < n:
        return False
    res = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m, method="highs")
    return res.status == 0


def killing_table(B: np.ndarray) -> dict[tuple[int, ...], bool]:
    """For every failure set F (all subsets): does breaking F destroy controllability? One LP each."""
    m = B.shape[1]
    return {F: not lp_controllable(np.delete(B, list(F), axis=1))
            for k in range(m + 1) for F in combinations(range(m), k)}


def brute_tolerance(kills: dict, n: int, m: int) -> int:
    k = -1
    while k + 1 <= m and not any(kills[F] for F in combinations(range(m), k + 1)):
        k += 1
    return k


def fr(B) -> list[list[Fraction]]:
    return [[Fraction(x).limit_denominator(1000) if isinstance(x, float) else Fraction(x) for x in r] for r in B]


# ----------------------------------------------------------------------------- properties

@SETTINGS
@given(matrices)
def test_exact_test_fatal_sets_and_lp_agree(B):
    """Fault tolerance, all minimal fatal sets and the paper cases' exact verdicts equal brute-force LPs."""
    A = np.array(B, dtype=float)
    n, m = A.shape
    a = analyse(B, faults=1 if m - n >= 1 else 0, all_fatal=True, fatal_limit=10**6)
    kills = killing_table(A)
    assert a.fault_tolerance == brute_tolerance(kills, n, m)
    assert a.controllable == (not kills[()])
    if a.controllable:
        fatal = {F for F, k in kills.items() if k}
        minimal = {F for F in fatal if not any(set(G) < set(F) for G in fatal)}
        assert set(a.fatal_failures) == minimal
        assert a.fatal_complete
        assert all(len(F) >= a.fault_tolerance + 1 for F in a.fatal_failures)
        small, complete = fatal_sets(a.minors.signs, n, m)
        assert complete and set(small) == {F for F in minimal if len(F) == a.fault_tolerance + 1}
    for case in a.paper_criterion.cases:
        assert case.exact_ok == (not kills[case.broken])


@settings(max_examples=8, deadline=None)
@given(int_matrices(min_n=4, max_n=4, max_m=8))
def test_exact_test_agrees_with_lp_for_four_joints(B):
    A = np.array(B, dtype=float)
    n, m = A.shape
    a = analyse(B, all_fatal=True, fatal_limit=10**6)
    kills = killing_table(A)
    assert a.fault_tolerance == brute_tolerance(kills, n, m)
    if a.controllable:
        fatal = {F for F, k in kills.items() if k}
        assert set(a.fatal_failures) == {F for F in fatal if not any(set(G) < set(F) for G in fatal)}


@SETTINGS
@given(matrices)
def test_exact_minor_signs_match_bareiss(B):
    """Signs from the float+exact pipeline equal exact integer determinants; zero minors are 0."""
    Bx = fr(B)
    mn = compute_minors(Bx)
    exact = exact_minor_signs(Bx)
    assert [exact[tuple(S)] for S in mn.index.sets.tolist()] == mn.signs.tolist()
    assert all((v == 0) == (s == 0) for v, s in zip(mn.values.tolist(), mn.signs.tolist()))


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 4), st.data())
def test_near_singular_minors_are_decided_exactly(n, data):
    """A column that is an exact rational combination of others: float says ~1e-17, exact says 0."""
    m = n + 2
    B = [[Fraction(data.draw(st.integers(-9, 9)), 10) for _ in range(n + 1)] for _ in range(n)]
    c = [Fraction(data.draw(st.integers(1, 9)), 10) for _ in range(n - 1)]
    for r in B:   # last column: 0.1-ish combination of the first n−1 (a zero minor in floats' worst case)
        r.append(sum((ci * r[i] for i, ci in enumerate(c)), Fraction(0)))
    mn = compute_minors(B)
    exact = exact_minor_signs(B)
    assert [exact[tuple(S)] for S in mn.index.sets.tolist()] == mn.signs.tolist()
    dep = tuple(range(n - 1)) + (m - 1,)
    assert mn.signs[mn.index.position(dep)] == 0


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 5), st.integers(9, 14), st.data())
def test_tiny_nonzero_minors_get_their_exact_sign(n, k, data):
    """A singular integer matrix with one entry moved by ±10^-k: |D| ~ 1e-12, float noise ~ 1e-15."""
    cols = [[Fraction(data.draw(st.integers(-5, 5))) for _ in range(n)] for _ in range(n - 1)]
    comb_ = [Fraction(data.draw(st.integers(-3, 3))) for _ in range(n - 1)]
    last = [sum((c * col[i] for c, col in zip(comb_, cols)), Fraction(0)) for i in range(n)]
    i = data.draw(st.integers(0, n - 1))
    last[i] += Fraction(data.draw(st.sampled_from([-1, 1])), 10 ** k)
    B = [[col[r] for col in cols] + [last[r]] for r in range(n)]
    mn = compute_minors(B)
    assert mn.signs.tolist() == [exact_minor_signs(B)[tuple(range(n))]]


@SETTINGS
@given(matrices)
def test_certificates_verify_exactly(B):
    """The printed certificate, checked here with plain Fractions: ξ > 0 and Bξ = 0, or dᵀb_j ≤ 0, d ≠ 0."""
    a = analyse(B)
    Bx = a.design.exact()
    n, m = len(Bx), len(Bx[0])
    if a.controllable:
        xi = a.positive_null_vector
        assert a.witness is None and all(x > 0 for x in xi)
        assert all(sum(Bx[i][j] * xi[j] for j in range(m)) == 0 for i in range(n))
    else:
        d = a.witness
        assert a.positive_null_vector is None and any(x != 0 for x in d)
        assert all(sum(d[i] * Bx[i][j] for i in range(n)) <= 0 for j in range(m))
        # the torque d is really out of reach: the LP min ‖Bξ − d‖ stays positive
        A = np.array(Bx, dtype=float)
        res = linprog(np.zeros(m), A_eq=A, b_eq=np.array(d, dtype=float), bounds=[(0, None)] * m, method="highs")
        assert res.status == 2


@SETTINGS
@given(matrices)
def test_independent_verifier_confirms(B):
    """synth.verify (one exact-certified LP per failure set) agrees with the exact test."""
    a = analyse(B, all_fatal=False)
    v = verify_fault_tolerance(B, a.fault_tolerance, list(a.fatal_failures[:1]) or None)
    assert v.ok, v.problems


def _perm_parity(seq) -> int:
    s, seq = 1, list(seq)
    for i in range(len(seq)):
        for j in range(i + 1, len(seq)):
            if seq[i] > seq[j]:
                s = -s
    return s


@SETTINGS
@given(matrices, st.randoms(use_true_random=False))
def test_invariant_under_renumbering_tendons(B, rnd):
    m = len(B[0])
    perm = list(range(m))
    rnd.shuffle(perm)                       # new tendon q is old tendon perm[q]
    a = analyse(B, all_fatal=True, fatal_limit=10**6)
    b = analyse([[r[p] for p in perm] for r in B], all_fatal=True, fatal_limit=10**6)
    assert (a.fault_tolerance, a.controllable, a.rank) == (b.fault_tolerance, b.controllable, b.rank)
    assert {tuple(sorted(perm[q] for q in F)) for F in b.fatal_failures} == set(a.fatal_failures)
    # D'_S = det[b_perm(s1) … b_perm(sn)] = parity(sorting perm(S)) · D_sorted
    sa = dict(zip(map(tuple, a.minors.index.sets.tolist()), a.minors.signs.tolist()))
    for S, s in zip(b.minors.index.sets.tolist(), b.minors.signs.tolist()):
        img = [perm[q] for q in S]
        assert s == _perm_parity(img) * sa[tuple(sorted(img))]
    assert b.capacity_radius == pytest.approx(a.capacity_radius, abs=1e-9)
    assert b.fault_tolerant_capacity == pytest.approx(a.fault_tolerant_capacity, abs=1e-9)


@SETTINGS
@given(matrices, st.data())
def test_invariant_under_positive_tendon_scaling(B, data):
    m = len(B[0])
    f = [Fraction(data.draw(st.integers(1, 40)), data.draw(st.integers(1, 7))) for _ in range(m)]
    C = [[Fraction(x).limit_denominator(1000) * f[j] if isinstance(x, float) else Fraction(x) * f[j]
          for j, x in enumerate(r)] for r in B]
    a, b = analyse(fr(B), all_fatal=True, fatal_limit=10**6), analyse(C, all_fatal=True, fatal_limit=10**6)
    assert a.minors.signs.tolist() == b.minors.signs.tolist()
    assert (a.fault_tolerance, a.fatal_failures, a.rank) == (b.fault_tolerance, b.fatal_failures, b.rank)
    assert [c.passes for c in a.paper_criterion.cases] == [c.passes for c in b.paper_criterion.cases]


@SETTINGS
@given(matrices, st.data())
def test_joint_coordinate_change(B, data):
    """T with det T > 0 keeps every minor sign; negating one row flips all and keeps the tolerance."""
    Bx = fr(B)
    n = len(Bx)
    T = [[Fraction(data.draw(st.integers(-3, 3))) for _ in range(n)] for _ in range(n)]
    from synth.signs.exact import det
    d = det(T)
    assume(d != 0)
    if d < 0:
        T[0] = [-x for x in T[0]]
    TB = [[sum((T[i][k] * Bx[k][j] for k in range(n)), Fraction(0)) for j in range(len(Bx[0]))] for i in range(n)]
    a, b = analyse(Bx, all_fatal=True, fatal_limit=10**6), analyse(TB, all_fatal=True, fatal_limit=10**6)
    assert a.minors.signs.tolist() == b.minors.signs.tolist()
    assert (a.fault_tolerance, a.fatal_failures, a.controllable) == (b.fault_tolerance, b.fatal_failures,
                                                                     b.controllable)
    row = data.draw(st.integers(0, n - 1))
    NB = [[-x for x in r] if i == row else list(r) for i, r in enumerate(Bx)]
    c = analyse(NB, all_fatal=True, fatal_limit=10**6)
    assert (-a.minors.signs).tolist() == c.minors.signs.tolist()
    assert (a.fault_tolerance, a.fatal_failures) == (c.fault_tolerance, c.fatal_failures)
    assert fault_tolerance_from_signs(-a.minors.signs, n, len(Bx[0])) == a.fault_tolerance



# ----------------------------------------------------------------------------- capacity

def hull_radius(A: np.ndarray, t_min: float, t_max: float) -> float:
    """Independent: vertices B·ξ, ξ ∈ {t_min, t_max}^m, convex hull, min distance to facet planes."""
    from scipy.spatial import ConvexHull
    m = A.shape[1]
    xi = np.array(np.meshgrid(*[[t_min, t_max]] * m)).reshape(m, -1)
    hull = ConvexHull((A @ xi).T)
    return float((-hull.equations[:, -1]).min())   # equations: unit normal · x + offset ≤ 0


def ray_distance(A: np.ndarray, u: np.ndarray, t_min: float, t_max: float) -> float:
    """Independent LP: the largest t with t·u ∈ Z (how far the boundary is in direction u)."""
    n, m = A.shape
    c = np.zeros(m + 1)
    c[-1] = -1.0
    res = linprog(c, A_eq=np.hstack([A, -u[:, None]]), b_eq=np.zeros(n),
                  bounds=[(t_min, t_max)] * m + [(None, None)], method="highs")
    assert res.status == 0
    return float(res.x[-1])


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 3), st.data(), st.sampled_from([0.0, 0.1, 0.3]))
def test_capacity_radius_against_hull_and_lp(n, data, t_min):
    m = data.draw(st.integers(n + 1, 6))
    B = [[data.draw(st.integers(-20, 20)) / 10 for _ in range(m)] for _ in range(n)]
    A = np.array(B)
    assume(np.linalg.matrix_rank(A) == n)
    a = analyse(B, faults=1, limits=Limits(t_min, 1.0))
    assert a.capacity_radius == pytest.approx(hull_radius(A, t_min, 1.0), abs=1e-7)
    for F, r in a.capacity.per_failure.items():
        rest = np.delete(A, list(F), axis=1)
        if np.linalg.matrix_rank(rest) == n:
            assert r == pytest.approx(hull_radius(rest, t_min, 1.0), abs=1e-7), F
        else:
            assert r <= 1e-12          # flat: no ball of positive radius
    assert a.fault_tolerant_capacity == pytest.approx(min(a.capacity.per_failure.values()))
    if a.capacity_radius > 1e-6:      # origin inside: the ball fits under every ray, and touches one
        rng = np.random.default_rng(0)
        for u in rng.normal(size=(8, n)):
            u /= np.linalg.norm(u)
            assert ray_distance(A, u, t_min, 1.0) >= a.capacity_radius - 1e-7
        from scipy.spatial import ConvexHull
        xi = np.array(np.meshgrid(*[[t_min, 1.0]] * m)).reshape(m, -1)
        eq = ConvexHull((A @ xi).T).equations
        u = eq[np.argmin(-eq[:, -1]), :-1]
        assert ray_distance(A, u, t_min, 1.0) == pytest.approx(a.capacity_radius, abs=1e-7)
