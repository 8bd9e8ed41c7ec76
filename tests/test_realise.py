"""Realisation of sign patterns: exact signs, margins, limits, masks, seeds, impossibility."""
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from scipy.optimize import linprog

from synth import Limits, analyse
from synth.analysis.capacity import capacity_profile
from synth.criteria.named import NAMED_PATTERNS
from synth.errors import InputError
from synth.problem.spec import parse_routing
from synth.realise import Facets, cyclic_start, fault_tolerant_capacity_fast, realise
from synth.realise.differentials import cofactors
from synth.settings import RealiseSettings
from synth.signs.chirotope import grassmann_plucker_violation
from synth.signs.minors import exact_minor
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance


def exact_B(r):
    return [list(row) for row in r.matrix]


def assert_pattern_exact(r, pattern, delta):
    """Every sign of the pattern holds exactly, with |D_S| >= δ (exact rationals)."""
    B = exact_B(r)
    signs = exact_minor_signs(B)
    for S, s in pattern.items():
        assert signs[S] == s, S
        assert abs(exact_minor(B, S)) >= Fraction(repr(delta)) * Fraction(1 - 10 ** -9), S


@pytest.mark.parametrize("name", ["(10)", "(11)", "(17)", "(18)"])
def test_paper_patterns_realised_exactly(name):
    n, m, pat = NAMED_PATTERNS[name]
    r = realise(pat, n, m, starts=3, seed=1)
    assert r.status == "realised" and r.verification.ok
    assert_pattern_exact(r, pat, 1e-2)
    # the paper's criterion is sufficient, so the design survives any single failure
    a = analyse(exact_B(r), faults=1)
    assert a.fault_tolerance >= 1
    assert a.named_patterns[name] == "yes"
    assert verify_fault_tolerance(exact_B(r), a.fault_tolerance, list(a.fatal_failures[:1])).ok
    # reported figures are those of the exact matrix
    assert r.fault_tolerant_capacity == pytest.approx(a.fault_tolerant_capacity, rel=1e-12)
    assert r.fault_tolerant_capacity > 0


def test_radius_limits_and_margin_hold_exactly():
    n, m, pat = NAMED_PATTERNS["(17)"]
    r = realise(pat, n, m, radius_max=0.5, radius_min=0.1, margin=2e-3, starts=2, seed=3)
    assert r.ok
    for row in r.matrix:
        for q in row:
            assert abs(q) <= Fraction(1, 2)
            assert q == 0 or abs(q) >= Fraction(1, 10)
    assert_pattern_exact(r, pat, 2e-3)


def test_routing_mask_respected_exactly():
    # the sign layout of the paper's own (17) matrix: zeros where its tendons skip a joint
    mask = "-+0-+0+;-++-+++;-++00--"
    n, m, pat = NAMED_PATTERNS["(17)"]
    r = realise(pat, n, m, routing=mask, starts=3, seed=0)
    assert r.ok, r.message
    M = parse_routing(mask, n, m)
    for i in range(n):
        for j in range(m):
            q = r.matrix[i][j]
            assert {"0": q == 0, "+": q > 0, "-": q < 0, "*": True}[M[i, j]]
    assert_pattern_exact(r, pat, 1e-2)


def test_mask_that_forces_a_pattern_minor_to_zero_is_not_realised():
    n, m, pat = NAMED_PATTERNS["(10)"]
    # tendons 1 and 2 only cross joint 1: D12 = 0 for every matrix with this mask, but (10) asks D12 > 0
    r = realise(pat, n, m, routing="++***;00***", starts=2)
    assert r.status == "not_realised" and r.matrix is None


def test_seed_reproduces():
    n, m, pat = NAMED_PATTERNS["(18)"]
    a = realise(pat, n, m, starts=2, seed=7)
    b = realise(pat, n, m, starts=2, seed=7)
    assert a.matrix == b.matrix


def test_margin_beyond_hadamard_bound_is_not_realised():
    # |D| <= prod of column norms <= (sqrt(2) r_max)^2 = 2 for 2x2 minors with |b_ij| <= 1
    n, m, pat = NAMED_PATTERNS["(10)"]
    r = realise(pat, n, m, margin=2.5, starts=2)
    assert r.status == "not_realised" and r.matrix is None


def gp_terms(pattern, A, a, b, c, d):
    def br(x, y):
        seq = A + (x, y)
        key = tuple(sorted(seq))
        inv = sum(1 for i in range(len(seq)) for j in range(i + 1, len(seq)) if seq[i] > seq[j])
        return (-1) ** inv * pattern[key]
    return br(a, b) * br(c, d), -br(a, c) * br(b, d), br(a, d) * br(b, c)


def test_not_a_chirotope_is_reported_impossible():
    # D12 D34 - D13 D24 + D14 D23 = 0 for every real 2x4 matrix; these signs make all three terms +
    pat = {(0, 1): 1, (2, 3): 1, (0, 2): -1, (1, 3): 1, (0, 3): 1, (1, 2): 1}
    r = realise(pat, 2, 4)
    assert r.status == "not_chirotope" and r.matrix is None
    A, a, b, c, d = r.gp_violation
    t = gp_terms(pat, A, a, b, c, d)
    assert len(set(t)) == 1 and t[0] != 0
    # and random matrices never show it (the identity holds for all of them)
    rng = np.random.default_rng(0)
    for _ in range(200):
        B = rng.normal(size=(2, 4))
        s = {S: int(np.sign(np.linalg.det(B[:, list(S)]))) for S in combinations(range(4), 2)}
        assert s != pat


def test_gp_check_accepts_realisable_patterns():
    rng = np.random.default_rng(1)
    for n, m in [(2, 5), (3, 6), (3, 7)]:
        for _ in range(5):
            B = rng.normal(size=(n, m))
            pat = {S: int(np.sign(np.linalg.det(B[:, list(S)]))) for S in combinations(range(m), n)}
            assert grassmann_plucker_violation(pat, n, m) is None


@pytest.mark.parametrize("n,m,f,tmin", [(2, 5, 1, 0.0), (3, 7, 1, 0.2), (3, 7, 2, 0.0), (4, 9, 1, 0.1)])
def test_fast_capacity_equals_capacity_profile(n, m, f, tmin):
    rng = np.random.default_rng(n * 100 + m)
    for _ in range(5):
        B = rng.uniform(-1, 1, (n, m))
        fast = fault_tolerant_capacity_fast(B, f, tmin, 1.0)
        ref = capacity_profile(B, tmin, 1.0, f).fault_tolerant_capacity
        assert fast == pytest.approx(ref, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("box", [None, np.array([1.0, 0.5, 0.25])])
def test_facet_gradients_match_finite_differences(box):
    rng = np.random.default_rng(5)
    n, m, f = 3, 7, 1
    B = rng.uniform(-1, 1, (n, m))
    fac = Facets(n, m, f, 0.1, 1.0, box)
    v, aux = fac.evaluate(B)
    G = fac.gradients(B, np.arange(len(v)), v, aux)
    eps = 1e-6
    x = B.ravel()
    for k in range(n * m):
        xp, xm = x.copy(), x.copy()
        xp[k] += eps
        xm[k] -= eps
        num = (fac.evaluate(xp.reshape(n, m))[0] - fac.evaluate(xm.reshape(n, m))[0]) / (2 * eps)
        assert np.allclose(num, G[:, k], atol=1e-6)


@pytest.mark.parametrize("n,m", [(2, 5), (3, 6), (3, 7), (4, 9), (5, 12)])
def test_cyclic_start_is_maximally_fault_tolerant(n, m):
    # every hyperplane spanned by n-1 columns leaves m-n+1 columns, so one side has at most
    # floor((m-n+1)/2): no n x m matrix is more than floor((m-n-1)/2)-fault tolerant
    bound = (m - n - 1) // 2
    B = cyclic_start(n, m)
    a = analyse(B.tolist(), faults=1)
    assert a.fault_tolerance == bound
    assert verify_fault_tolerance(a.design.exact(), bound, list(a.fatal_failures[:1])).ok


def test_direct_optimisation_without_pattern_is_fault_tolerant():
    r = realise({}, 3, 6, faults=1, starts=3, seed=0)
    assert r.ok
    a = analyse(exact_B(r), faults=1)
    assert a.fault_tolerance >= 1 and a.fault_tolerant_capacity > 0
    assert verify_fault_tolerance(exact_B(r), a.fault_tolerance, list(a.fatal_failures[:1])).ok


def test_torque_box_scale_is_producible_after_any_failure():
    n, m, pat = NAMED_PATTERNS["(17)"]
    box = np.array([0.5, 1.0, 0.25])
    r = realise(pat, n, m, objective="torque_box", torque_box=box, starts=2, seed=0)
    assert r.ok and r.torque_box_scale > 0
    B = r.matrix_float()
    s = r.torque_box_scale * (1 - 1e-6)
    corners = [np.array(c) * box * s for c in np.ndindex(*(2,) * n)]
    corners = [np.where(np.array(c) == 1, 1, -1) * box * s for c in np.ndindex(*(2,) * n)]
    for F in [()] + [(j,) for j in range(m)]:
        alive = [j for j in range(m) if j not in F]
        for tau in corners:  # an independent feasibility LP for each corner of the box
            res = linprog(np.zeros(len(alive)), A_eq=B[:, alive], b_eq=tau, bounds=[(0, 1)] * len(alive),
                          method="highs")
            assert res.status == 0, (F, tau)
    # and a slightly larger box is not producible after some failure (the scale is tight)
    s2 = r.torque_box_scale * 1.02
    bad = False
    for F in [()] + [(j,) for j in range(m)]:
        alive = [j for j in range(m) if j not in F]
        for c in np.ndindex(*(2,) * n):
            tau = np.where(np.array(c) == 1, 1, -1) * box * s2
            res = linprog(np.zeros(len(alive)), A_eq=B[:, alive], b_eq=tau, bounds=[(0, 1)] * len(alive),
                          method="highs")
            bad |= res.status != 0
    assert bad


def test_bad_input_names_the_parameter():
    n, m, pat = NAMED_PATTERNS["(10)"]
    with pytest.raises(InputError, match="^routing:"):
        realise(pat, n, m, routing="+x;++")
    with pytest.raises(InputError, match="radius_min") as e:
        realise(pat, n, m, radius_min=2.0, radius_max=1.0)
    assert "radius_min" in e.value.params
    with pytest.raises(InputError, match="^faults:"):
        realise(pat, n, m, faults=4)
    with pytest.raises(InputError, match="^lp_backend:"):
        realise(pat, n, m, settings=RealiseSettings(lp_backend="nope"))
    with pytest.raises(InputError, match="pattern"):
        realise({(0, 0): 1}, n, m)
    with pytest.raises(InputError):
        realise(pat, n, m, limits=Limits(tension_min=1.0, tension_max=0.5))


def test_lp_backends_agree():
    """The direct Clarabel LPs and the DPP-compiled cvxpy LPs have the same optimum."""
    from synth.realise.lp import lp_backend

    rng = np.random.default_rng(3)
    N, K = 12, 30
    A, c = rng.normal(size=(K, N)), rng.normal(size=K)
    E, e = rng.normal(size=(5, N)), np.abs(rng.normal(size=5))
    L, U = -0.3 * np.ones(N), 0.3 * np.ones(N)
    L[0] = U[0] = 0.1                      # a fixed entry
    out = {}
    for b in ("clarabel", "cvxpy"):
        lp = lp_backend(b)
        out[b] = (lp.maxmin(A, c, L, U, E, e), lp.penalty(A, c, np.full(K, 0.2), L, U))
    for k in range(2):
        (d1, v1), (d2, v2) = out["clarabel"][k], out["cvxpy"][k]
        assert v1 == pytest.approx(v2, abs=1e-6)
        assert d1[0] == pytest.approx(0.1) and (d1 >= L - 1e-9).all() and (d1 <= U + 1e-9).all()
    d, t = out["clarabel"][0]
    assert (A @ d + c).min() == pytest.approx(t, abs=1e-6) and (E @ d + e).min() >= -1e-7


@pytest.mark.parametrize("n,m,f,tmin", [(2, 5, 1, 0.0), (3, 7, 1, 0.1), (3, 7, 2, 0.0), (4, 9, 2, 0.1)])
def test_split_rows_give_the_same_capacity_and_their_gradients(n, m, f, tmin):
    rng = np.random.default_rng(n * 10 + m + f)
    fac = Facets(n, m, f, tmin, 1.0, None)
    for extra in (1, 2, m):
        B = rng.uniform(-1, 1, (n, m))
        v, _ = fac.evaluate(B)
        vs, aux = fac.evaluate_split(B, extra)
        assert vs.min() == pytest.approx(v.min(), rel=1e-13, abs=1e-14)
        rows = np.flatnonzero(np.isfinite(vs))
        G = fac.gradients(B, rows, vs, aux)
        eps, x = 1e-6, B.ravel()
        for k in range(n * m):
            xp, xm = x.copy(), x.copy()
            xp[k] += eps
            xm[k] -= eps
            num = (fac.evaluate_split(xp.reshape(n, m), extra)[0][rows]
                   - fac.evaluate_split(xm.reshape(n, m), extra)[0][rows]) / (2 * eps)
            ok = np.isfinite(num)       # a row whose failure set changes within ±eps is skipped
            assert np.allclose(num[ok], G[ok, k], atol=1e-6)


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_cofactors_match_minor_expansion(n):
    rng = np.random.default_rng(n)
    M = rng.normal(size=(40, n, n))
    M[:10, :, -1] = M[:10, :, :-1] @ rng.normal(size=n - 1)     # singular ones too
    idx = np.arange(n)
    ref = np.empty_like(M)
    for i in range(n):
        for j in range(n):
            sub = M[:, idx != i][:, :, idx != j]
            ref[:, i, j] = (-1) ** (i + j) * (np.linalg.det(sub) if n > 2 else sub[:, 0, 0])
    assert np.allclose(cofactors(M), ref, atol=1e-12)


def test_vectorised_grassmann_plucker_check_agrees_with_the_scan():
    rng = np.random.default_rng(3)
    for n, m in [(2, 5), (3, 6), (3, 7)]:
        sets = list(combinations(range(m), n))
        for _ in range(100):
            p = {S: int(rng.choice([-1, 1])) for S in sets if rng.random() < 0.9}
            fast = grassmann_plucker_violation(p, n, m, vectorised=True)
            slow = grassmann_plucker_violation(p, n, m, vectorised=False)     # the plain scan
            assert fast == slow


def test_feasible_starts_have_the_signs_within_limits_and_mask():
    import numpy as np

    from synth.realise import feasible_starts
    from synth.search.enumerate import enumerate_patterns

    reps = enumerate_patterns(3, 7, 1, criterion="exact").representatives[:6]
    mask = "*******;*******;*******"
    for kw in (dict(), dict(radius_max=0.8, radius_min=0.1, margin=0.005, routing=mask)):
        out = feasible_starts(reps, 3, 7, starts=2, seed=1, **kw)
        assert out == [] or len(out) == len(reps)
        again = feasible_starts(reps, 3, 7, starts=2, seed=1, **kw)
        delta = kw.get("margin", 0.01)
        for p, xs, ys in zip(reps, out, again):
            assert len(xs) <= 2 and all(np.array_equal(x, y) for x, y in zip(xs, ys))     # seeds reproduce
            for x in xs:
                assert np.abs(x).max() <= kw.get("radius_max", 1.0) + 1e-15
                assert (np.abs(x) >= kw.get("radius_min", 0.0) - 1e-15).all()
                for S, s in p.items():
                    assert s * np.linalg.det(x[:, list(S)]) >= 2 * delta * (1 - 1e-9)
    assert sum(len(x) for x in feasible_starts(reps, 3, 7, starts=2)) >= len(reps)


def test_screening_run_is_a_float_ranking_and_refines_to_a_checked_design():
    from synth.search.enumerate import enumerate_patterns

    p = enumerate_patterns(3, 7, 1, criterion="exact").representatives[0]
    short = RealiseSettings(max_iter=25).with_(polish=RealiseSettings().polish.with_(iters=10, rounds=1))
    s = realise(p, 3, 7, starts=1, settings=short, screen=True, seed=0)
    assert s.status == "screened" and s.matrix is None and s.float_matrix is not None and not s.ok
    assert s.fault_tolerant_capacity > 0 and s.minor_margin >= 0.01 * (1 - 1e-9)
    r = realise(p, 3, 7, starts=1, initial=s.matrix_float(), seed=0)
    assert r.ok and r.verification.ok and r.fault_tolerant_capacity >= s.fault_tolerant_capacity - 1e-12


def test_start_strategies_are_settings():
    """A start strategy is a function in StartSettings.strategies; the realiser draws its starts first,
    and the result is still checked exactly. An unknown name is an InputError naming the setting."""
    n, m, pat = NAMED_PATTERNS["(10)"]
    seen = []

    def mine(setup, offset):
        seen.append(offset)
        yield cyclic_start(setup.n, setup.m).ravel()

    rs = RealiseSettings()
    r = realise(pat, n, m, starts=1, settings=rs.with_(starts=rs.starts.with_(strategies=(mine, "random"))))
    assert seen == [0] and r.ok and r.verification.ok
    assert_pattern_exact(r, pat, 1e-2)
    with pytest.raises(InputError, match="^strategies:"):
        realise(pat, n, m, settings=rs.with_(starts=rs.starts.with_(strategies=("nope",))))
