"""The guards that decide a claim, tested on their failing side.

Each test builds the case in which one guard must say no (a failure set that is fatal only at
the end of the list, a residual ten times the tolerance, a null vector with one zero entry, a
task that did not finish …) and checks the answer against an independent computation or a
known answer by construction. ``tools/mutate_guards.py`` applies every one-line mutant of
these guard lines to a copy of the package and runs these tests (grouped by the word after
``test_``: checks, realise, tensions, capacity, fatal, bound, certificates, atlas, lp, mujoco,
split, tolerance, minors) to show that each mutant is caught.
"""
from __future__ import annotations

import dataclasses
import re
import time
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest

from synth.signs.chirotope import fatal_sets, fault_tolerance_from_signs
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance, verify_signs

FIG2 = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]        # the paper's Fig. 2: 1-fault tolerant


def level_by_signs(B) -> int:
    """The level from the exact minor signs (hyperplane counts): shares nothing with the LP verifier."""
    n = len(B)
    if len(B[0]) < n:
        return -1
    s = exact_minor_signs(B)
    return fault_tolerance_from_signs(np.array([s[S] for S in sorted(s)], dtype=np.int8), n, len(B[0]))


def spans_plane(cols) -> bool:
    """Do the 2-vectors ``cols`` positively span R²? Exact brute force: they do not iff some d ≠ 0
    has dᵀb ≤ 0 for all of them, and such a d can be taken normal to one of them."""
    cols = [(Fraction(a), Fraction(b)) for a, b in cols]
    if not any(a or b for a, b in cols):
        return False
    for a, b in cols:
        if a or b:
            for d in ((-b, a), (b, -a)):
                if all(d[0] * x + d[1] * y <= 0 for x, y in cols):
                    return False
    return True


def level_brute(B) -> int:
    """Fault-tolerance level of a 2 × m matrix from :func:`spans_plane` over every failure set."""
    m = len(B[0])
    cols = list(zip(*B))
    k = -1
    while k + 1 <= m and all(spans_plane([c for j, c in enumerate(cols) if j not in F])
                             for F in combinations(range(m), k + 1)):
        k += 1
    return k


def det(M) -> Fraction:
    """Exact determinant by cofactor expansion (small n): independent of synth's Bareiss."""
    if len(M) == 1:
        return Fraction(M[0][0])
    return sum(((-1) ** j * Fraction(M[0][j]) * det([r[:j] + r[j + 1:] for r in M[1:]])
                for j in range(len(M))), Fraction(0))


# ------------------------------------------------------------------ verify/checks.py
# Tendon c alone is critical: the others are ±e1-ish and ±e2-ish pairs, so breaking any one of
# them keeps the manipulator controllable, breaking c does not. The level is 0 wherever c sits.
CRITICAL_LAST = [[1, 1, 0, 0, -1], [0, 0, 1, 1, -1]]


@pytest.mark.parametrize("c", range(5))
def test_checks_one_critical_tendon_anywhere_refutes_level_1(c):
    order = [j for j in range(5) if j != 4]
    order.insert(c, 4)
    B = [[row[j] for j in order] for row in CRITICAL_LAST]
    assert level_by_signs(B) == 0
    assert verify_fault_tolerance(B, 0).ok
    v = verify_fault_tolerance(B, 1)
    assert not v.ok and any(f"after breaking [{c + 1}]" in p for p in v.problems)


def test_checks_the_only_fatal_pair_last_still_confirms_the_level():
    # 1-fault tolerant, and the only fatal pair is {6, 7}: the last set of size 2
    B = [[0, 2, 2, -3, -2, -1, 2], [2, 2, 3, -3, 0, -3, -1]]
    fatal = [F for F in combinations(range(7), 2)
             if level_by_signs([[r[j] for j in range(7) if j not in F] for r in B]) < 0]
    assert level_by_signs(B) == 1 and fatal == [(5, 6)]
    v = verify_fault_tolerance(B, 1)
    assert v.ok and "breaking [6, 7] is fatal" in " ".join(v.checked)
    assert not verify_fault_tolerance(B, 2).ok
    assert verify_fault_tolerance(B, 1, fatal=[(5, 6)]).ok


def test_checks_claims_against_brute_force_levels():
    rng = np.random.default_rng(7)
    for _ in range(12):
        B = rng.integers(-3, 4, size=(2, 5)).tolist()
        k = level_by_signs(B)
        for claim in range(-1, 4):
            assert verify_fault_tolerance(B, claim).ok == (claim == k), (B, claim, k)


def test_checks_a_claimed_fatal_set_that_is_not_fatal_is_refused():
    Bx = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    pairs = list(combinations(range(5), 2))
    fatal = [F for F in pairs if level_by_signs([[r[j] for j in range(5) if j not in F] for r in Bx]) < 0]
    assert fatal and len(fatal) < len(pairs)
    for F in pairs:
        v = verify_fault_tolerance(FIG2, 1, fatal=[F])
        assert v.ok == (F in fatal), F
        if F not in fatal:
            assert v.problems == (f"claimed fatal set {[i + 1 for i in F]} leaves the manipulator controllable",)
    assert not verify_fault_tolerance(FIG2, 1, fatal=[(0,)]).ok      # the wrong size
    assert not verify_fault_tolerance(FIG2, 1, fatal=[fatal[0] + (4,)]).ok


def test_checks_rank_deficient_with_a_positive_null_vector_is_not_controllable():
    from synth.verify.checks import controllable_exact
    B = [[1, -1, 2, -2], [0, 0, 0, 0]]           # ξ = (1, 1, 1, 1) > 0 with Bξ = 0, but rank 1
    for M in (B, [[1, -1, 2, -2], [2, -2, 4, -4]]):
        ok, cert = controllable_exact([[Fraction(x) for x in r] for r in M])
        assert not ok and any(cert) and all(sum(c * r[j] for c, r in zip(cert, M)) <= 0 for j in range(4))
        assert level_by_signs(M) == -1
        assert verify_fault_tolerance(M, -1).ok and not verify_fault_tolerance(M, 0).ok


def test_checks_one_joint_and_an_uncertified_case(monkeypatch):
    from synth.verify import checks
    assert verify_fault_tolerance([[1, -1, 2, -3]], 1).ok            # one joint: two each way
    assert not verify_fault_tolerance([[1, -1, 2, -3]], 0).ok
    assert verify_fault_tolerance([[1, 2, -3]], 0).ok and not verify_fault_tolerance([[1, 2, -3]], 1).ok
    # no positive null vector found and no witness either: a problem, never a verdict
    monkeypatch.setattr(checks, "positive_null_vector", lambda *a, **k: None)
    monkeypatch.setattr(checks, "exact_witness_by_lp", lambda *a, **k: None)
    v = verify_fault_tolerance(FIG2, 1)
    assert not v.ok and "neither a positive null vector nor a witness" in " ".join(v.problems)


def test_checks_signs_one_wrong_or_zero_minor_is_found():
    B = [[1, 1, 0, -1], [0, Fraction(1, 2), 1, -1]]
    pat = {S: (1 if det([[B[i][j] for j in S] for i in range(2)]) > 0 else -1) for S in combinations(range(4), 2)}
    assert verify_signs(B, pat).ok
    for S in pat:
        bad = dict(pat)
        bad[S] = -bad[S]
        assert not verify_signs(B, bad).ok
    flat = [[1, 1, 0, -1], [0, 0, 1, -1]]             # D12 = 0, every other sign as in B
    assert not verify_signs(flat, pat).ok
    assert exact_minor_signs(flat)[(0, 1)] == 0
    assert not verify_signs(flat, {**pat, (0, 1): -1}).ok          # a zero is neither sign
    assert verify_signs([[1, 0], [0, 1]], {(0, 1): 1}).ok          # a minor of exactly 1
    assert exact_minor_signs([[1, 0], [0, 1]]) == {(0, 1): 1}


# ------------------------------------------------------------------ realise/api.py
def test_realise_a_rounded_matrix_that_fails_the_exact_sign_check_is_not_realised(monkeypatch):
    from synth.criteria.named import NAMED_PATTERNS
    from synth.realise import api, realise
    pat = NAMED_PATTERNS["(10)"][2]
    good = realise(pat, 2, 5, starts=2)
    assert good.status == "realised" and verify_signs([list(r) for r in good.matrix], pat).ok

    real = api.round_design

    def flipped(setup, x, score):        # column 1 negated: every minor with tendon 1 changes sign
        M = real(setup, x, score)
        return tuple(tuple(-v if j == 0 else v for j, v in enumerate(r)) for r in M)

    monkeypatch.setattr(api, "round_design", flipped)
    r = realise(pat, 2, 5, starts=2)
    assert r.status == "not_realised" and not r.ok
    assert r.verification is not None and not r.verification.ok
    assert "exact sign check" in r.message


def test_realise_nothing_rounded_is_not_realised(monkeypatch):
    from synth.criteria.named import NAMED_PATTERNS
    from synth.realise import api, realise
    monkeypatch.setattr(api, "round_design", lambda *a: None)
    r = realise(NAMED_PATTERNS["(10)"][2], 2, 5, starts=2)
    assert r.status == "not_realised" and r.matrix is None and "rounded" in r.message


def test_realise_margin_is_over_the_asked_minors_only():
    from synth.realise import realise
    asked = {(0, 1): 1, (1, 2): 1, (0, 2): 1}              # three of the six minors of 2 x 4
    r = realise(asked, 2, 4, starts=2, routing="***0;***0")     # tendon 4 crosses no joint
    assert r.status == "realised" and r.verification.ok
    B = [list(row) for row in r.matrix]
    D = {S: det([[B[i][j] for j in S] for i in range(2)]) for S in combinations(range(4), 2)}
    assert all(D[S] * s > 0 for S, s in asked.items()) and D[(2, 3)] == 0
    assert r.minor_margin == pytest.approx(float(min(abs(D[S]) for S in asked)), rel=1e-12)
    free = realise({}, 2, 4, starts=2)                     # no signs asked: margin over every minor
    assert free.status == "realised" and free.verification.ok
    Bf = [list(row) for row in free.matrix]
    Df = [abs(det([[Bf[i][j] for j in S] for i in range(2)])) for S in combinations(range(4), 2)]
    assert free.minor_margin == pytest.approx(float(min(Df)), rel=1e-12)


# ------------------------------------------------------------------ analysis/tensions.py
def test_tensions_residual_ten_times_the_tolerance_is_refused():
    from synth.analysis.tensions import produces
    RESIDUAL_TOL = 1e-9          # the documented tolerance (synth.tolerances), not read from the code
    B = [[Fraction(1), Fraction(1)], [Fraction(2), Fraction(-1)]]
    x = [0.25, 0.5]
    exact = [sum(b * Fraction(v) for b, v in zip(row, x)) for row in B]        # (3/4, 0)
    size = [sum(abs(b * Fraction(v)) for b, v in zip(row, x)) for row in B]    # (3/4, 1)
    for rel, want in ((10.0, False), (1e3, False), (0.1, True)):
        for i in range(2):
            tau = [float(e) for e in exact]
            # an error of rel × the tolerance on joint i (measured against |τ_i| + Σ|b ξ|)
            tau[i] = float(exact[i] + Fraction(rel * RESIDUAL_TOL) * 2 * size[i])
            r = abs(Fraction(tau[i]) - exact[i])
            g = abs(Fraction(tau[i])) + size[i]
            assert (r <= Fraction(RESIDUAL_TOL) * g) == want      # the independent arithmetic
            ok, res = produces(B, tau, x, (), 0.0, 1.0)
            assert ok == want, (rel, i)
            assert res == pytest.approx(float(r), rel=1e-9)
    assert not produces(B, [float(e) for e in exact], x, (1,), 0.0, 1.0)[0]   # a broken tendon pulls
    neg = [0.25, -0.5]                       # a broken tendon with a negative "tension"
    tau_neg = [float(sum(b * Fraction(v) for b, v in zip(row, neg))) for row in B]
    assert not produces(B, tau_neg, neg, (1,), -1.0, 1.0)[0]
    zero = [0.25, 0.0]                       # a broken tendon at exactly 0: fine
    tau_zero = [float(sum(b * Fraction(v) for b, v in zip(row, zero))) for row in B]
    assert produces(B, tau_zero, zero, (1,), 0.1, 1.0)[0]
    assert produces(B, [0.0, 0.0], [0.0, 0.0], (), 0.0, 1.0) == (True, 0.0)   # nothing asked, nothing pulled
    assert not produces(B, [float(e) for e in exact], x, (), 0.3, 1.0)[0]     # below tension_min
    assert produces(B, [float(e) for e in exact], x, (), 0.25, 0.5)[0]        # on both limits


def test_tensions_distribute_never_reports_a_torque_it_cannot_make():
    from synth.analysis.tensions import distribute
    B = [[1, -1, 0], [0, 0, 1]]           # joint 2 can only be pulled one way
    r = distribute(B, [0.1, -0.2])
    assert not r.feasible
    ok = distribute(B, [0.1, 0.2])
    assert ok.feasible and max(abs(p - t) for p, t in zip(ok.produced, (0.1, 0.2))) <= 1e-9


# ------------------------------------------------------------------ analysis/capacity.py
def test_capacity_a_broken_tendon_is_gone_in_the_flat_case():
    from synth.analysis.capacity import capacity_profile
    B = np.array([[1.0, 2.0, -1.0], [0.0, 0.0, 1.0]])
    rep = capacity_profile(B, 0.1, 1.0, 1)
    # without tendon 3 the torques are {(ξ1 + 2ξ2, 0)}: ξ1 + 2ξ2 >= 0.3, so the origin lies 0.3
    # outside the segment (measured inside its span); keeping tendon 3 would put it inside
    assert rep.per_failure[(2,)] == pytest.approx(-0.3)
    # without tendon 1 (or 2) the two left span the plane: a full zonotope, origin outside
    # (no tensions in [0.1, 1] balance) -> negative too
    assert rep.per_failure[(0,)] < 0 and rep.per_failure[(1,)] < 0
    assert rep.fault_tolerant_capacity == pytest.approx(min(rep.per_failure.values()))
    zero = capacity_profile(B, 0.0, 1.0, 1)
    assert zero.per_failure[(2,)] == 0.0         # with t_min = 0 the origin is in every Z


def radius_plane(cols, t_min, t_max) -> float:
    """Capacity radius of columns spanning the plane: the least support value over the unit
    normals of the zonotope's edges (each normal to a column), by brute force."""
    best = np.inf
    for a, b in cols:
        if a or b:
            for u in (np.array([-b, a]), np.array([b, -a])):
                u = u / np.hypot(a, b)
                best = min(best, sum(max(t_max * (u @ c), t_min * (u @ c)) for c in np.array(cols, dtype=float)))
    return float(best)


def test_capacity_every_failure_set_against_brute_force():
    from synth.analysis.capacity import capacity_profile
    rng = np.random.default_rng(8)
    mats = [rng.integers(-3, 4, size=(2, 4)).astype(float) for _ in range(8)] + [np.array(FIG2, dtype=float)]
    for B in mats:
        m = B.shape[1]
        for t_min in (0.0, 0.1):
            rep = capacity_profile(B, t_min, 1.0, 1)
            assert set(rep.per_failure) == {(), *((j,) for j in range(m))}
            for F, r in rep.per_failure.items():
                cols = [tuple(B[:, j]) for j in range(m) if j not in F]
                if np.linalg.matrix_rank(np.array(cols).T) == 2:
                    assert r == pytest.approx(radius_plane(cols, t_min, 1.0), abs=1e-9), (B, F, t_min)
                elif t_min == 0:
                    assert r == 0.0
            assert rep.fault_tolerant_capacity == min(rep.per_failure.values())
            assert rep.capacity_radius == rep.per_failure[()]
    # only the sets asked (the intact radius still reported), and remaining columns all zero
    Z = np.array([[1.0, -1.0, 0.0], [1.0, 1.0, 0.0]])
    rep = capacity_profile(Z, 0.1, 1.0, 2, failure_sets=[(0, 1)])
    assert set(rep.per_failure) == {(0, 1)} and rep.per_failure[(0, 1)] == 0.0      # Z = {0}: the origin
    assert rep.capacity_radius == pytest.approx(radius_plane([(1, 1), (-1, 1), (0, 0)], 0.1, 1.0))


def test_capacity_flat_matches_a_one_dimensional_brute_force():
    from synth.analysis.capacity import capacity_profile
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = rng.uniform(-2, 2, size=3)
        B = np.array([[0.0] + a.tolist(), [1.0, 0.0, 0.0, 0.0]])      # breaking tendon 1 leaves a segment
        t_min = 0.2
        rep = capacity_profile(B, t_min, 1.0, 1)
        lo = sum(min(t_min * v, v) for v in a)
        hi = sum(max(t_min * v, v) for v in a)
        want = min(hi, -lo) if lo <= 0 <= hi else -min(abs(lo), abs(hi))
        want = min(0.0, want)                     # flat: at most 0
        assert rep.per_failure[(0,)] == pytest.approx(want, abs=1e-12)


def test_capacity_zero_only_within_rounding():
    from synth.analysis.capacity import capacity_profile
    # the origin exactly on a facet (Fig. 2, t_min = 0.1, tendon 1 broken): 0, not float noise
    assert capacity_profile(np.array(FIG2, dtype=float), 0.1, 1.0, 1).per_failure[(0,)] == 0.0
    # one joint, tensions in [0.5, 1]: torques [0.5 - c, 1 - c/2], c = 2 - 2e-10 — a real radius of 1e-10
    c = 2 - 2e-10
    r = capacity_profile(np.array([[1.0, -c]]), 0.5, 1.0, 0).capacity_radius
    assert r == pytest.approx(min(1 - c / 2, c - 0.5), rel=1e-5) and r > 0


# ------------------------------------------------------------------ signs/chirotope.py: fatal-set limit
AXES = np.array([1, 0, -1, 1, 0, 1], dtype=np.int8)          # ±e1, ±e2: four fatal single tendons


def test_fatal_level_and_sets_from_signs_against_brute_force():
    rng = np.random.default_rng(2)
    cases = [rng.integers(-3, 4, size=(2, m)).tolist() for m in (3, 4, 5, 6) for _ in range(8)]
    cases += [FIG2, CRITICAL_LAST, [[1, -1, 2, -2], [0, 0, 0, 0]], [[1, 0, -1, 0], [0, 1, 0, -1]]]
    for B in cases:
        Bx = [[Fraction(str(x)) for x in r] for r in B]
        m = len(B[0])
        s = exact_minor_signs(Bx)
        x = np.array([s[S] for S in sorted(s)], dtype=np.int8)
        k = level_brute(Bx)
        assert fault_tolerance_from_signs(x, 2, m) == k, B
        got, done = fatal_sets(x, 2, m, all_minimal=True)
        cols = list(zip(*Bx))
        dead = [F for r in range(1, m + 1) for F in combinations(range(m), r)
                if not spans_plane([c for j, c in enumerate(cols) if j not in F])]
        minimal = [F for F in dead if not any(set(G) < set(F) for G in dead)]
        if k < 0:
            assert got == [] and done
        else:
            assert sorted(got) == sorted(minimal) and done, B
            smallest, _ = fatal_sets(x, 2, m)
            assert sorted(smallest) == sorted(F for F in minimal if len(F) == k + 1)


def test_fatal_level_of_three_joints_against_the_lp_verifier():
    """3 × m: the level from the signs (hyperplane counts) confirmed by synth.verify (one LP per failure
    set, exact certificates, no hyperplane counts) at that level and refuted one above."""
    rng = np.random.default_rng(12)
    cases = [rng.integers(-3, 4, size=(3, m)).tolist() for m in (5, 6, 6, 7, 7, 7)]
    # hyperplanes with a single column off them (dependent columns): they count too
    cases += [[[1, 0, -2, -1], [1, -2, -2, -1], [0, 1, 0, 1]],
              [[-1, 1, -2, 0, 0, -2], [0, 0, 0, 0, 0, -1], [-1, 2, 2, -2, 2, -1]]]
    for B in cases:
        m = len(B[0])
        s = exact_minor_signs(B)
        k = fault_tolerance_from_signs(np.array([s[S] for S in sorted(s)], dtype=np.int8), 3, m)
        assert verify_fault_tolerance(B, k).ok and not verify_fault_tolerance(B, k + 1).ok, (B, k)


def test_fatal_sets_past_62_tendons_agree_with_the_vectorised_path():
    """m >= 63 takes the Python-integer path: a 2 × 62 matrix plus two zero columns (on every
    hyperplane, in no one-side set) has the same fatal sets as the 2 × 62 one (vectorised path)."""
    rng = np.random.default_rng(6)
    B = rng.integers(-4, 5, size=(2, 62))
    B[:, :4] = [[1, -1, 0, 0], [0, 0, 1, -1]]
    wide = np.hstack([B, np.zeros((2, 2), dtype=int)])
    def signs(M):
        s = exact_minor_signs(M.tolist())
        return np.array([s[S] for S in sorted(s)], dtype=np.int8)
    for all_minimal in (False, True):
        a, da = fatal_sets(signs(B), 2, 62, all_minimal=all_minimal, limit=10 ** 6)
        b, db = fatal_sets(signs(wide), 2, 64, all_minimal=all_minimal, limit=10 ** 6)
        assert sorted(a) == sorted(b) and da and db and a


@pytest.mark.parametrize("all_minimal", [False, True])
def test_fatal_limit_cuts_exactly_at_the_limit(all_minimal):
    full, complete = fatal_sets(AXES, 2, 4, all_minimal=all_minimal, limit=1000)
    assert full == [(0,), (1,), (2,), (3,)] and complete
    for limit in range(0, 6):
        got, done = fatal_sets(AXES, 2, 4, all_minimal=all_minimal, limit=limit)
        assert got == full[:limit]
        assert done == (limit >= 4), limit


def test_fatal_limit_in_analyse_and_minimal_sets_of_two_sizes():
    from synth.analysis.analyse import analyse
    for limit in (3, 4, 5):
        a = analyse(np.array([[1.0, 0, -1, 0], [0, 1.0, 0, -1]]), faults=0, fatal_limit=limit)
        assert len(a.fatal_failures) == min(limit, 4) and a.fatal_complete == (limit >= 4)
    # minimal fatal sets of two sizes, found by brute force (every failure set, exact spanning test)
    B = [[-1, 0, 3, 1, 1, -3], [-3, 1, 1, -1, 0, 0]]
    cols = list(zip(*B))
    fatal = [F for k in range(1, 7) for F in combinations(range(6), k)
             if not spans_plane([c for j, c in enumerate(cols) if j not in F])]
    minimal = sorted((F for F in fatal if not any(set(G) < set(F) for G in fatal)), key=lambda F: (len(F), F))
    assert minimal == [(0, 3), (0, 5), (1, 2), (1, 5), (2, 3, 4)]
    s = exact_minor_signs(B)
    x = np.array([s[S] for S in sorted(s)], dtype=np.int8)
    for limit in range(len(minimal) + 2):
        got, done = fatal_sets(x, 2, 6, all_minimal=True, limit=limit)
        assert got == minimal[:limit] and done == (limit >= len(minimal)), limit


def test_analyse_witness_and_level_against_brute_force():
    from synth.analysis.analyse import analyse
    rng = np.random.default_rng(11)
    cases = [[[1, 2, 3], [1, -1, 0]], [[1, 1, 0, -1], [0, 1, 1, 1]], [[-1, -2, 0, 1], [0, 1, 1, -3]]]
    cases += [rng.integers(-2, 3, size=(2, 4)).tolist() for _ in range(10)]
    cases += [[[1, -1, 2, -2], [0, 0, 0, 0]], FIG2, [[2, 1], [1, 1]]]
    for B in cases:
        Bx = [[Fraction(str(x)) for x in r] for r in B]        # as synth reads floats: 1.4 is 7/5
        k = level_brute(Bx)
        a = analyse(np.array(B, dtype=float), faults=0)
        assert a.fault_tolerance == k and a.controllable == (k >= 0), B
        if k < 0:
            d = a.witness
            assert d is not None and any(d) and a.positive_null_vector is None
            assert all(sum(d[i] * Bx[i][j] for i in range(2)) <= 0 for j in range(len(B[0]))), B
        else:
            xi = a.positive_null_vector
            assert all(v > 0 for v in xi) and all(sum(r[j] * xi[j] for j in range(len(xi))) == 0 for r in Bx)
            assert a.witness is None


def test_analyse_refuses_a_certificate_that_does_not_check(monkeypatch):
    import importlib
    A = importlib.import_module("synth.analysis.analyse")
    monkeypatch.setattr(A, "positive_null_vector", lambda B, Bf=None: [Fraction(1)] * len(B[0]))
    with pytest.raises(RuntimeError, match="no positive null vector verified"):
        A.analyse(np.array(FIG2), faults=0)
    monkeypatch.setattr(A, "_witness", lambda *a: (Fraction(0), Fraction(1)))     # yᵀb_1 = 2 > 0
    with pytest.raises(RuntimeError, match="no witness verified"):
        A.analyse(np.array([[1.0, 2.0, -1.0], [1.0, 2.0, 0.0]]), faults=0)
    monkeypatch.setattr(A, "_witness", lambda *a: None)
    with pytest.raises(RuntimeError, match="no witness verified"):
        A.analyse(np.array([[1.0, 2.0, -1.0], [1.0, 2.0, 0.0]]), faults=0)


# ------------------------------------------------------------------ pipeline/bound.py
class _OnePattern:
    """A backend with one pattern: returned until it is blocked (then UNSAT)."""

    def __init__(self, x):
        self.x, self.blocked = np.asarray(x, dtype=np.int8), []

    def solve(self, deadline):
        return False if any((b == self.x).all() for b in self.blocked) else self.x.copy()

    def block(self, y):
        self.blocked.append(np.asarray(y, dtype=np.int8).copy())

    def close(self):
        pass


@pytest.mark.parametrize("n, m", [(2, 5), (1, 10)])
def test_bound_a_pattern_that_failed_to_realise_is_blocked_itself(monkeypatch, n, m):
    from synth.pipeline import bound
    from synth.signs.combinatorics import minor_index
    rng = np.random.default_rng(1)
    B = rng.integers(1, 9, size=(n, m)) * np.where(rng.random((n, m)) < 0.5, 1, -1)
    sig = exact_minor_signs(B.tolist())
    x = np.array([sig[tuple(S)] for S in minor_index(n, m).sets.tolist()], dtype=np.int8)
    made = {}

    class Enc:
        def __init__(self, n_, m_, f_):
            self.m, self.variables = m_, [tuple(S) for S in minor_index(n_, m_).sets.tolist()]

    def backend(enc, name):
        made[enc.m] = be = _OnePattern(x) if enc.m == m else _OnePattern(np.zeros(0, np.int8))
        if enc.m != m:
            be.solve = lambda deadline: False       # smaller sizes: UNSAT at once
        return be

    monkeypatch.setattr(bound, "encode_exact", Enc)
    monkeypatch.setattr(bound, "make_backend", backend)
    monkeypatch.setattr(bound, "_realise_and_verify", lambda *a, **k: None)
    r = bound.minimum_tendons(n, faults=1, max_tendons=m, max_patterns=3)
    assert r.min_tendons is None and not r.complete
    last = r.steps[-1]
    assert last.tendons == m and last.status == "not_realised"
    assert last.patterns_tried == 1                  # the retry did not get the same pattern again
    assert any((b == x).all() for b in made[m].blocked)


class _Fake:
    """What bound needs of a Realisation: ``ok`` and ``matrix``."""

    def __init__(self, matrix):
        self.ok, self.matrix = matrix is not None, matrix


def test_bound_a_matrix_below_the_level_or_no_matrix_is_not_accepted(monkeypatch):
    from synth.pipeline import bound
    calls = []

    def weak(pat, n, m, **k):             # every pattern "realised" by a matrix that is only 0-fault tolerant
        calls.append(m)
        return _Fake(tuple(tuple(Fraction(v) for v in r) for r in CRITICAL_LAST))

    monkeypatch.setattr(bound, "realise", weak)
    r = bound.minimum_tendons(2, faults=1, max_tendons=5, max_patterns=2)
    assert r.min_tendons is None and r.matrix is None and not r.complete
    # (2, 5, 1) has one class up to symmetry: blocked after its realisations failed, then UNSAT
    assert r.steps[-1].status == "not_realised" and r.steps[-1].patterns_tried == 1 and calls
    monkeypatch.setattr(bound, "realise", lambda *a, **k: _Fake(None))
    r = bound.minimum_tendons(2, faults=1, max_tendons=5, max_patterns=2)
    assert r.min_tendons is None and r.steps[-1].status == "not_realised"


def test_bound_patterns_tried_stop_at_the_limit_and_a_timeout_is_reported(monkeypatch):
    from synth.pipeline import bound
    from synth.signs.combinatorics import minor_index
    sig = exact_minor_signs(FIG2)
    x = np.array([sig[tuple(S)] for S in minor_index(2, 5).sets.tolist()], dtype=np.int8)

    class Always(_OnePattern):            # ignores blocks: SAT for ever
        def solve(self, deadline):
            return self.x.copy()

    class Enc:
        def __init__(self, n_, m_, f_):
            self.m, self.variables = m_, [tuple(S) for S in minor_index(n_, m_).sets.tolist()]

    monkeypatch.setattr(bound, "encode_exact", Enc)
    monkeypatch.setattr(bound, "_realise_and_verify", lambda *a, **k: None)
    made = []

    def backend(enc, name):
        be = Always(x) if enc.m == 5 else _OnePattern(np.zeros(0, np.int8))
        if enc.m != 5:
            be.solve = lambda deadline: False
        made.append(be)
        return be

    monkeypatch.setattr(bound, "make_backend", backend)
    for limit in (1, 2, 4):
        r = bound.minimum_tendons(2, faults=1, max_tendons=5, max_patterns=limit)
        assert r.steps[-1].status == "not_realised" and r.steps[-1].patterns_tried == limit
    timing_out = _OnePattern(x)
    timing_out.solve = lambda deadline: None
    monkeypatch.setattr(bound, "make_backend", lambda enc, name: timing_out)
    r = bound.minimum_tendons(2, faults=1, max_tendons=5)
    assert r.steps[-1].status == "timeout" and r.min_tendons is None and not r.complete


def test_bound_small_case_is_proved_on_both_sides():
    from synth.pipeline.bound import minimum_tendons
    r = minimum_tendons(2, faults=1)
    assert (r.min_tendons, r.infeasible_below, r.complete) == (5, 4, True)
    assert level_by_signs([list(row) for row in r.matrix]) >= 1


# ------------------------------------------------------------------ verify/certificates.py
def test_certificates_a_null_vector_with_a_zero_entry_is_not_positive():
    from synth.verify.certificates import check_positive_null_vector
    F = Fraction
    B = [[F(1), F(-1), F(1), F(-1)], [F(0), F(0), F(1), F(-1)]]
    assert check_positive_null_vector(B, [F(1), F(1), F(1), F(1)])
    assert check_positive_null_vector(B, [F(2), F(2), F(1), F(1)])
    assert not check_positive_null_vector(B, [F(1), F(1), F(0), F(0)])      # B ξ = 0, but ξ_3 = 0
    assert not check_positive_null_vector(B, [F(1), F(1), F(-1), F(-1)])
    assert not check_positive_null_vector(B, [F(1), F(1), F(1), F(2)])      # B ξ ≠ 0
    assert not check_positive_null_vector(B, [F(1), F(1), F(2), F(1)])      # B ξ = (1, 1) ≠ 0
    assert not check_positive_null_vector(B, [F(1), F(1), F(1)])            # wrong length
    assert not check_positive_null_vector(B, [F(1), F(1)])                  # B's first two columns balance
    assert not check_positive_null_vector(B, [F(1)] * 4 + [F(5)])           # one entry too many
    assert check_positive_null_vector([[F(2), F(-1), F(-1)]], [F(1), F(1), F(1)])       # one joint
    assert not check_positive_null_vector([[F(2), F(-1), F(-1)]], [F(1), F(1)])


def test_certificates_a_zero_witness_proves_nothing():
    from synth.verify.certificates import check_witness
    F = Fraction
    B = [[F(1), F(1)], [F(0), F(1)]]
    assert check_witness(B, [F(-1), F(0)])
    assert not check_witness(B, [F(0), F(0)])
    assert not check_witness(B, [F(1), F(0)])
    assert not check_witness(B, [F(0), F(1), F(0)])
    assert not check_witness(B, [F(-1), F(0), F(5)])      # a witness and one entry too many
    assert not check_witness(B, [F(-1)])                  # one entry short
    assert check_witness([[F(1), F(2)]], [F(-1)]) and not check_witness([[F(1), F(-2)]], [F(-1)])
    assert check_witness(B, [F(-1), F(1)])              # dᵀb = (-1, 0): a witness with a zero product
    # the brute force: d is a witness iff d ≠ 0 and every dᵀb_j <= 0
    rng = np.random.default_rng(5)
    for _ in range(50):
        M = [[F(int(v)) for v in r] for r in rng.integers(-2, 3, size=(2, 3))]
        d = [F(int(v)) for v in rng.integers(-1, 2, size=2)]
        want = any(d) and all(sum(d[i] * M[i][j] for i in range(2)) <= 0 for j in range(3))
        assert check_witness(M, d) == want


def test_certificates_a_wrong_exact_lp_answer_is_not_returned(monkeypatch):
    """The exact LPs' answers are re-checked: a wrong optimum (injected) gives no certificate."""
    from synth.signs import exact as X
    from synth.verify import certificates as C
    B = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    sub = [[r[j] for j in (1, 3, 4)] for r in B]
    # an "optimum" whose null vector −N₁ has −1 at N₁'s free coordinate: not positive
    monkeypatch.setattr(X, "maximize", lambda c, A, b: (Fraction(1), [Fraction(-1)] + [Fraction(0)] * (len(c) - 1)))
    assert C.exact_positive_null(B) is None
    monkeypatch.setattr(X, "maximize", lambda c, A, b: (Fraction(1), [Fraction(1)] * len(c)))
    assert C.exact_witness_by_lp(B) is None                          # B spans: no d can be a witness
    monkeypatch.setattr(C, "_positive_null_vector", lambda *a, **k: None)
    monkeypatch.setattr(C, "_one_dimensional_null", lambda *a, **k: None)
    monkeypatch.setattr(C, "exact_positive_null", lambda *a, **k: [Fraction(1)] * 3)
    assert C.positive_null_vector(sub) is None                        # (1, 1, 1) is not a null vector


def test_certificates_found_ones_are_checked_by_hand():
    from synth.verify.certificates import exact_positive_null, exact_witness_by_lp, positive_null_vector
    from synth.verify.checks import controllable_exact
    B = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    for xi in (positive_null_vector(B), exact_positive_null(B)):
        assert xi is not None and all(v > 0 for v in xi)
        assert all(sum(r[j] * xi[j] for j in range(5)) == 0 for r in B)
    sub = [[r[j] for j in (1, 3, 4)] for r in B]          # breaking 1 and 3 is fatal
    for d in (controllable_exact(sub)[1], exact_witness_by_lp(sub)):
        assert d is not None and any(d)
        assert all(sum(d[i] * sub[i][j] for i in range(2)) <= 0 for j in range(3))
    assert controllable_exact(sub)[0] is False and controllable_exact(B)[0] is True
    assert exact_witness_by_lp(B) is None and exact_positive_null(sub) is None


# ------------------------------------------------------------------ atlas/check.py, atlas/decide.py
ATLAS_B = [[1, 1, 0, -1], [0, Fraction(1, 2), 1, -1]]       # uniform
ATLAS_FLAT = [[1, 1, 0, -1], [0, 0, 1, -1]]                  # the same signs, but D12 = 0


def _atlas_pattern():
    return {S: (1 if det([[ATLAS_B[i][j] for j in S] for i in range(2)]) > 0 else -1)
            for S in combinations(range(4), 2)}


def test_atlas_checker_refuses_a_matrix_with_a_zero_minor(monkeypatch):
    import importlib

    from synth.atlas.check import check_matrix
    D = importlib.import_module("synth.atlas.decide")
    pat = _atlas_pattern()
    assert check_matrix(pat, ATLAS_B).ok
    assert all(det([[ATLAS_FLAT[i][j] for j in S] for i in range(2)]) * pat[S] > 0 for S in pat if S != (0, 1))
    assert not check_matrix(pat, ATLAS_FLAT).ok
    assert D.decide(pat, 2, 4).status == "matrix"
    monkeypatch.setattr(D, "realise_sequential", lambda *a, **k: [list(r) for r in ATLAS_FLAT])
    with pytest.raises(Exception, match="fails the exact check"):
        D.decide(pat, 2, 4)


def test_atlas_checker_refuses_zero_and_negative_weights():
    from synth.atlas.bfp import BFPRow, FinalPolynomial
    from synth.atlas.check import check_final_polynomial, gp_term_signs
    pat = _atlas_pattern()
    t = gp_term_signs(pat, (), (0, 1, 2, 3))
    big = next(k for k in range(3) if all(t[j] == -t[k] for j in range(3) if j != k))
    small = next(k for k in range(3) if k != big)
    row = BFPRow((), (0, 1, 2, 3), big, small)
    # the row is a valid inequality of this (realisable) pattern; weight 0 makes the sum cancel
    # trivially, which would "prove" the pattern unrealisable
    for w in (0, -1, 1.0, True):
        assert not check_final_polynomial(pat, 2, FinalPolynomial(((row, w),))).ok, w
    assert not check_final_polynomial(pat, 2, FinalPolynomial(((row, 1),))).ok      # does not cancel
    assert not check_final_polynomial(pat, 2, FinalPolynomial(())).ok
    wrong = BFPRow((), (0, 1, 2, 3), small, big)                                       # big term swapped
    assert not check_final_polynomial(pat, 2, FinalPolynomial(((row, 1), (wrong, 1)))).ok


#: A uniform 4 × 8 chirotope (1-fault tolerant) that no real matrix has (lexicographic minor signs).
REFUTED_4_8 = "+++--++--++-+++++--++-+-+--+-------++--++-++++--+++----++-++++++++++++"


def _refuted():
    from synth.signs.combinatorics import minor_index
    x = np.array([1 if c == "+" else -1 for c in REFUTED_4_8], dtype=np.int8)
    return x, {tuple(S): int(v) for S, v in zip(minor_index(4, 8).sets.tolist(), x.tolist())}


def _row_sum(fp):
    """Σ w·(x_Sbig + x_Tbig − x_Ssmall − x_Tsmall) by hand (each term's pair of minors, sorted)."""
    tot = {}
    for row, w in fp.rows:
        a, b, c, d = row.abcd
        pairs = (((a, b), (c, d)), ((a, c), (b, d)), ((a, d), (b, c)))
        for k, sign in ((row.big, 1), (row.small, -1)):
            for q in pairs[k]:
                S = tuple(sorted(row.A + q))
                tot[S] = tot.get(S, 0) + sign * w
    return {S: v for S, v in tot.items() if v}


def test_atlas_a_valid_final_polynomial_and_every_tampering(monkeypatch):
    import importlib

    from synth.atlas.bfp import BFPRow, FinalPolynomial, find_final_polynomial
    from synth.atlas.check import check_final_polynomial, gp_term_signs
    D = importlib.import_module("synth.atlas.decide")
    x, pat = _refuted()
    fp = find_final_polynomial(x, 4, 8)
    assert fp is not None and _row_sum(fp) == {} and all(w > 0 for _, w in fp.rows)
    for row, _ in fp.rows:            # each row: the big term has the sign opposite to the other two
        t = gp_term_signs(pat, row.A, row.abcd)
        assert all(t[j] == -t[row.big] for j in range(3) if j != row.big)
    assert check_final_polynomial(pat, 4, fp).ok
    (r0, w0), rest = fp.rows[0], fp.rows[1:]

    def with_row(r, w=w0):
        return FinalPolynomial(((r, w),) + rest)
    a, b, c, d = r0.abcd
    bad = [with_row(r0, 0), with_row(r0, -w0), with_row(r0, float(w0)), with_row(r0, w0 + 1),
           FinalPolynomial(rest), FinalPolynomial(()),
           with_row(BFPRow(r0.A, r0.abcd, r0.small, r0.big)),                 # big and small swapped
           with_row(BFPRow(r0.A, (b, a, c, d), r0.big, r0.small)),            # abcd not sorted
           with_row(BFPRow(r0.A, (a, a, c, d), r0.big, r0.small)),            # a tendon twice
           with_row(BFPRow(r0.A[:1], r0.abcd, r0.big, r0.small)),             # |A| != n - 2
           with_row(BFPRow(r0.A, r0.abcd[:3], r0.big, r0.small)),             # three indices
           with_row(BFPRow((r0.A[0], a), r0.abcd, r0.big, r0.small)),         # A meets abcd
           with_row(BFPRow(r0.A, r0.abcd, r0.big, 3)),                        # no such term
           FinalPolynomial(((BFPRow(r0.A, r0.abcd, r0.big, r0.big), 1),)),   # a row that is 0 > 0 by itself
           FinalPolynomial(tuple((r, -w) for r, w in fp.rows))]               # every weight negated: cancels too
    for i, f in enumerate(bad):
        assert not check_final_polynomial(pat, 4, f).ok, i
    short = {S: v for S, v in pat.items() if S != tuple(sorted(r0.A + r0.abcd[:2]))}
    assert not check_final_polynomial(short, 4, fp).ok                                # a sign missing
    for A, abcd in (((0, 1), (0, 2, 4, 5)), ((0, 1), (2, 3, 4, 1))):                  # a tendon twice in a term
        with pytest.raises(ValueError, match="repeats a tendon"):
            gp_term_signs(pat, A, abcd)
    # decide returns the certificate only after the exact check
    assert D.decide(x, 4, 8).status == "certificate"
    from synth.verify.checks import Verification
    monkeypatch.setattr(D, "check_final_polynomial", lambda *a: Verification(False, (), ("tampered",)))
    with pytest.raises(Exception, match="final polynomial failed the exact check"):
        D.decide(x, 4, 8)


def test_atlas_two_rows_that_cancel_are_refused_unless_each_is_valid():
    """(big b, small j) and (big j, small b) of one relation always cancel; at most one of them is a
    valid inequality (only one term has the sign opposite to the other two)."""
    from synth.atlas.bfp import BFPRow, FinalPolynomial
    from synth.atlas.check import check_final_polynomial
    from itertools import permutations
    for perm in permutations(range(4)):          # the odd term in every position, of either sign
        B = [[row[j] for j in perm] for row in ATLAS_B]
        pat = {S: (1 if det([[B[i][j] for j in S] for i in range(2)]) > 0 else -1) for S in combinations(range(4), 2)}
        for b in range(3):
            for j in range(3):
                if b != j:
                    fp = FinalPolynomial(((BFPRow((), (0, 1, 2, 3), b, j), 1), (BFPRow((), (0, 1, 2, 3), j, b), 1)))
                    assert _row_sum(fp) == {}
                    assert not check_final_polynomial(pat, 2, fp).ok, (perm, b, j)


def test_atlas_gp_violation_needs_three_terms_of_one_sign():
    from synth.atlas.check import check_gp_violation, gp_term_signs
    pat = _atlas_pattern()
    assert not check_gp_violation(pat, (), (0, 1, 2, 3)).ok
    t = gp_term_signs(pat, (), (0, 1, 2, 3))
    flip = dict(pat)
    # change the one minor that occurs in the big term only: all three terms get one sign
    big = next(k for k in range(3) if all(t[j] == -t[k] for j in range(3) if j != k))
    S = ((0, 1), (0, 2), (0, 3))[big]
    flip[S] = -flip[S]
    assert check_gp_violation(flip, (), (0, 1, 2, 3)).ok
    neg = dict(flip)
    for T in ((0, 1), (0, 2), (0, 3)):          # one minor of each term: every term changes sign
        neg[T] = -neg[T]
    assert set(gp_term_signs(neg, (), (0, 1, 2, 3))) == {-gp_term_signs(flip, (), (0, 1, 2, 3))[0]}
    assert check_gp_violation(neg, (), (0, 1, 2, 3)).ok
    import importlib
    D = importlib.import_module("synth.atlas.decide")
    d = D.decide(flip, 2, 4)
    assert d.status == "certificate" and d.gp_violation == ((), (0, 1, 2, 3))


def test_atlas_a_gp_violation_the_check_does_not_confirm_is_an_error(monkeypatch):
    import importlib

    from synth.verify.checks import Verification
    D = importlib.import_module("synth.atlas.decide")
    from synth.atlas.check import gp_term_signs
    pat = _atlas_pattern()
    t = gp_term_signs(pat, (), (0, 1, 2, 3))
    big = next(k for k in range(3) if all(t[j] == -t[k] for j in range(3) if j != k))
    flip = dict(pat)
    S = ((0, 1), (0, 2), (0, 3))[big]
    flip[S] = -flip[S]
    assert D.decide(flip, 2, 4).gp_violation is not None
    monkeypatch.setattr(D, "check_gp_violation", lambda *a: Verification(False, (), ("no",)))
    with pytest.raises(Exception, match="not confirmed by the exact check"):
        D.decide(flip, 2, 4)


# ------------------------------------------------------------------ analysis/lp.py
def test_lp_a_survival_decided_only_by_the_float_lp_is_not_exact(monkeypatch):
    from synth.analysis import lp
    a = lp.analyse_lp(FIG2, ranges=False)
    assert (a.fault_tolerance, a.lower_bound, a.lower_unproved) == (1, "exact", 0)
    monkeypatch.setattr(lp._ExactSurvivors, "certify", lambda self, G, guess: False)
    b = lp.analyse_lp(FIG2, ranges=False)
    assert b.fault_tolerance == 1 and b.lower_sets == a.lower_sets
    assert b.lower_bound == "lp" and b.lower_unproved == b.lower_sets - 1    # every survivor, not the fatal one
    assert b.to_json()["lower_bound_float_only"] == b.lower_unproved


def test_lp_exact_survival_needs_full_rank_and_positive_entries():
    from synth.analysis.lp import _ExactSurvivors       # the guard itself, driven with chosen LP points
    F = Fraction
    B = [[F(1), F(-1), F(0), F(0)], [F(0), F(0), F(1), F(-1)]]          # ±e1, ±e2
    ex = _ExactSurvivors(B)
    assert ex.certify((), np.array([1.0, 1.0, 1.0, 1.0]))
    assert ex.certify((), np.array([3.0, 3.0, 1.0, 1.0]))
    assert not ex.certify((), np.array([1.0, 1.0, 0.0, 0.0]))          # ξ_3 = ξ_4 = 0: not positive
    assert not ex.certify((), np.array([1.0, 1.0, -1.0, -1.0]))
    # breaking 3 and 4 leaves ±e1: ξ = (1, 1) balances, but the rank is 1 (not controllable)
    assert not ex.certify((2, 3), np.array([1.0, 1.0, 0.0, 0.0]))
    assert not ex.certify((0,), np.array([0.0, 1.0, 1.0, 1.0]))         # -e1 alone cannot be balanced


def test_lp_counts_and_one_set_without_an_exact_witness(monkeypatch):
    from synth.analysis import lp
    Bx = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    pairs = list(combinations(range(5), 2))
    fatal = [F for F in pairs if level_by_signs([[r[j] for j in range(5) if j not in F] for r in Bx]) < 0]
    a = lp.analyse_lp(FIG2, ranges=False)
    assert a.complete and a.smallest_fatal == fatal[0]
    assert a.lower_sets == 5 + pairs.index(fatal[0]) + 1          # the climb: 5 singles, pairs up to the first fatal
    # the first fatal pair cannot be proved exactly: counted as float-only, the next one is reported
    real = lp._exact_fatal
    monkeypatch.setattr(lp, "_exact_fatal", lambda B, Bf, F, guess=None:
                        None if tuple(sorted(F)) == fatal[0] else real(B, Bf, F, guess))
    b = lp.analyse_lp(FIG2, ranges=False)
    assert b.fault_tolerance == 1 and b.smallest_fatal == fatal[1]
    assert b.lower_bound == "lp" and b.lower_unproved == 1


TWO_SIZES = [[-1, 0, 3, 1, 1, -3], [-3, 1, 1, -1, 0, 0]]     # minimal fatal sets (0,3) (0,5) (1,2) (1,5) (2,3,4)


@pytest.mark.parametrize("route", ["milp-too-big", "no-milp"])
def test_lp_the_lower_side_finds_the_smaller_fatal_set(monkeypatch, route):
    """climb = 0: the MILP's answer (mocked) is the minimal but not smallest set (3, 4, 5); the lower
    side must find a fatal pair. Without a MILP answer the LPs climb from size 1."""
    from synth.analysis import lp
    B = np.array(TWO_SIZES, dtype=float)
    y = np.array([1.0, -0.02])                  # yᵀb_j > 0 exactly for tendons 3, 4, 5
    assert [j for j in range(6) if y @ B[:, j] > 0] == [2, 3, 4]
    prop = None if route == "no-milp" else ([2, 3, 4], y)
    monkeypatch.setattr(lp, "_greedy_fatal", lambda *a, **k: prop)
    monkeypatch.setattr(lp, "_milp_fatal", lambda *a, **k: prop)
    monkeypatch.setattr(lp, "_hyperplane_sets", lambda *a, **k: [])
    a = lp.analyse_lp(TWO_SIZES, ranges=False, climb=0)
    assert a.fault_tolerance == level_brute(TWO_SIZES) == 1
    assert a.smallest_fatal in [(0, 3), (0, 5), (1, 2), (1, 5)] and a.lower_bound == "exact"
    cols = list(zip(*TWO_SIZES))
    assert not spans_plane([c for j, c in enumerate(cols) if j not in a.smallest_fatal])


def test_lp_level_zero_is_trivial_below():
    from synth.analysis.lp import analyse_lp
    a = analyse_lp(CRITICAL_LAST, ranges=False)
    assert (a.fault_tolerance, a.smallest_fatal, a.lower_bound) == (0, (4,), "trivial")


def test_lp_not_controllable_needs_an_exact_witness(monkeypatch):
    from synth.analysis import lp
    from synth.errors import SolverError
    B = [[1, 2, -1], [1, 1, 0]]           # every column has y·b >= 0 for y = (0, 1): not controllable
    a = lp.analyse_lp(B, ranges=False)
    d = a.witness
    assert not a.controllable and a.fault_tolerance == -1 and any(d)
    assert all(d[0] * B[0][j] + d[1] * B[1][j] <= 0 for j in range(3))
    real = lp.exact_witness_lp
    monkeypatch.setattr(lp, "exact_witness_lp", lambda *a, **k: [-v for v in real(*a, **k)])
    with pytest.raises(SolverError):
        lp.analyse_lp(B, ranges=False)
    monkeypatch.setattr(lp, "exact_witness_lp", lambda *a, **k: None)
    with pytest.raises(SolverError):
        lp.analyse_lp(B, ranges=False)


def test_lp_the_fatal_set_comes_with_its_exact_witness():
    from synth.analysis.lp import analyse_lp
    Bx = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    for climb in (0, 100):
        a = analyse_lp(FIG2, ranges=False, climb=climb)
        F, y = a.smallest_fatal, a.fatal_witness
        assert len(F) == 2 and y is not None and any(y)
        vals = [sum(y[i] * Bx[i][j] for i in range(2)) for j in range(5)]
        assert all(vals[j] <= 0 for j in range(5) if j not in F)          # witness for the rest
        assert level_by_signs([[r[j] for j in range(5) if j not in F] for r in Bx]) < 0


def test_lp_without_an_exact_witness_no_fatal_set_is_reported(monkeypatch):
    from synth.analysis import lp
    from synth.errors import SolverError
    monkeypatch.setattr(lp, "exact_witness_lp", lambda *a, **k: None)
    monkeypatch.setattr(lp, "_hyperplane_sets", lambda *a, **k: [])
    with pytest.raises(SolverError):
        lp.analyse_lp(FIG2, ranges=False, time_limit=20)


def test_lp_a_wrong_witness_from_the_lp_is_not_taken(monkeypatch):
    from synth.analysis import lp
    real = lp.exact_witness_lp

    def bent(B, Bf, keep=None, guess=None):
        y = real(B, Bf, keep, guess)
        return None if y is None else [-v for v in y]      # the opposite direction: not a witness

    monkeypatch.setattr(lp, "exact_witness_lp", bent)
    try:
        a = lp.analyse_lp(FIG2, ranges=False, time_limit=20)
    except lp.SolverError:
        return
    Bx = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    y = a.fatal_witness
    assert all(sum(y[i] * Bx[i][j] for i in range(2)) <= 0 for j in range(5) if j not in a.smallest_fatal)


# ------------------------------------------------------------------ models/mujoco.py
SMALL_ARMS = """<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 1 0"/><geom size=".1"/>
<body pos=".3 0 0"><joint name="b" type="hinge" axis="0 1 0"/><geom size=".1"/></body></body></worldbody>
<tendon><fixed name="t1"><joint joint="a" coef="1"/><joint joint="b" coef="{small}"/></fixed>
<fixed name="t2"><joint joint="a" coef="-1"/><joint joint="b" coef="{noise}"/></fixed>
<fixed name="t3"><joint joint="a" coef="1"/><joint joint="b" coef="-1"/></fixed></tendon>
<actuator><motor tendon="t1" ctrlrange="-1 0"/><motor tendon="t2" ctrlrange="-1 0"/>
<motor tendon="t3" ctrlrange="-1 0"/></actuator></mujoco>"""


def test_mujoco_small_real_moment_arms_are_kept_noise_is_zero(tmp_path):
    pytest.importorskip("mujoco")
    from synth.models.mujoco import read_model
    p = tmp_path / "arms.xml"
    # 1e-9 of the column's largest arm is geometry (ten times above the noise threshold);
    # 1e-13 is below it (MuJoCo's own rounding is ~1e-16 of the largest)
    for small in ("1e-9", "-3e-9"):
        p.write_text(SMALL_ARMS.format(small=small, noise="1e-13"))
        B = read_model(p).structure_matrix()
        assert B[1, 0] == pytest.approx(-float(small), rel=1e-9)        # a pull shortens the tendon
        assert B[1, 1] == 0.0
        assert B[0].tolist() == [-1.0, 1.0, -1.0] and B[1, 2] == 1.0


# ------------------------------------------------------------------ distributed/split.py, classify.py
def test_split_a_task_stopped_by_its_deadline_is_not_complete():
    from synth.distributed.split import classify_prefix, plan
    p = plan(3, 6, 1)
    r = classify_prefix(3, 6, 1, p.prefixes[-1], deadline_epoch=time.time() - 1.0)
    assert not r.complete and r.stopped_by == "time"
    total = 0
    for pre in p.prefixes:
        r = classify_prefix(3, 6, 1, pre)
        assert r.complete and r.stopped_by is None
        total += sum(r.orbit_sizes)
    assert total == 120            # every exact (3, 6, 1) pattern: one class of 120


def test_split_a_slice_that_ends_is_a_slice_not_a_time_out():
    from synth.distributed.split import classify_prefix, plan
    pre = plan(3, 6, 1).prefixes[0]
    for deadline in (None, time.time() + 600):
        r = classify_prefix(3, 6, 1, pre, deadline_epoch=deadline, slice_seconds=0.0)
        # a slice stops after its first new class (every slice makes progress), or at the end
        assert (r.stopped_by, r.complete) in (("slice", False), (None, True)), (deadline, r)
        if not r.complete:
            assert len(r.representatives) == 1


@pytest.mark.parametrize("which", [0, -1])
def test_split_a_classification_with_one_task_unfinished_is_not_complete(monkeypatch, which):
    from synth.distributed import classify as C
    from synth.distributed.split import plan
    target = plan(3, 6, 1).prefixes[which]
    real = C.classify_prefix

    def one_short(n, m, f, pre, *a, **k):
        r = real(n, m, f, pre, *a, **k)
        return dataclasses.replace(r, complete=False, stopped_by="time") if pre == target else r

    monkeypatch.setattr(C, "classify_prefix", one_short)
    s = C.classify(3, 6, 1)
    assert not s.result.complete and s.result.stopped_by is not None
    monkeypatch.setattr(C, "classify_prefix", real)
    full = C.classify(3, 6, 1)
    assert full.result.complete and full.result.count == 120


# ------------------------------------------------------------------ verify/tolerance.py
def _printed_eps(text: str) -> tuple[Fraction, Fraction | None]:
    eps = Fraction(re.search(r"ε = ([0-9.e+-]+)", text).group(1))
    up = re.search(r"errors of at most ([0-9.e+-]+)", text)
    return eps, (Fraction(up.group(1)) if up else None)


@pytest.mark.parametrize("eps, up", [(Fraction(1, 8), Fraction(1, 4)), (Fraction(1, 3), Fraction(1, 2)),
                                     (Fraction(2, 3), Fraction(5, 7))])
def test_tolerance_printed_eps_is_the_certified_lower_bound(eps, up):
    from synth.verify.tolerance import ToleranceReport, tolerance_text
    t = ToleranceReport(1, eps, up, ((Fraction(1),),), 0, (0,), (Fraction(1),), 1.0, None, 3, 0.0)
    got, got_up = _printed_eps(tolerance_text(t))
    assert got <= eps and got > eps * (1 - Fraction(1, 10**5))        # at most ε, and ε to 5 digits
    assert got_up is not None and got_up >= up * (1 - Fraction(1, 10**5))


def test_tolerance_printed_for_fig2_is_rounded_towards_safety():
    from synth.verify.tolerance import radius_tolerance, tolerance_text
    eps, up = _printed_eps(tolerance_text(radius_tolerance(FIG2)))
    assert eps <= Fraction(1, 49) <= up                 # ε down, the fatal error up (1/49 = 0.020408163…)
    assert Fraction(1, 49) - eps < Fraction(1, 10**6)


def test_tolerance_of_fig2_is_below_its_fatal_perturbation():
    from synth.verify.tolerance import radius_tolerance
    t = radius_tolerance(FIG2)
    assert t.level == 1 and t.epsilon == t.epsilon_upper == Fraction(1, 49)     # tight for Fig. 2
    one = radius_tolerance([[1, 1, -1, -1]])       # ±1 twice: moving every entry by 1 zeroes a side
    assert (one.level, one.epsilon, one.epsilon_upper, one.perturbed_level) == (1, 1, 1, 0)
    P = [list(r) for r in t.perturbation]
    Bx = [[Fraction(x) for x in r] for r in [[1, 1, "1.5", "-1.4", -2], [-1, 1, 1, -1, -1]]]
    assert max(abs(P[i][j] - Bx[i][j]) for i in range(2) for j in range(5)) <= t.epsilon_upper
    assert level_by_signs(P) < 1 == level_by_signs(Bx)
    # every matrix with errors below ε keeps the level: sample the corners of the box at 0.999 ε
    rng = np.random.default_rng(0)
    e = t.epsilon * Fraction(999, 1000)
    for _ in range(40):
        s = rng.choice([-1, 1], size=(2, 5))
        Q = [[Bx[i][j] + int(s[i, j]) * e for j in range(5)] for i in range(2)]
        assert level_by_signs(Q) >= 1


def _corners(Bx, e):
    """The 4 corners B − e·σ∘S of the error box (zeros stay zero): the worst matrices of the box."""
    from itertools import product
    for sig in product((1, -1), repeat=2):
        yield [[b - e * sig[i] if b != 0 else b for b in row] for i, row in enumerate(Bx)]


@pytest.mark.parametrize("B", [FIG2, [[1, 1, -1, -1, 2], [1, -1, 1, -1, 0]], [[2, -1, 0, 1, -2], [1, 1, -1, -2, 1]],
                               [[2, 1, -3, -2, 0], [0, -3, -2, 1, 3]], [[-3, 3, -1, -3, 3], [0, 1, -2, 3, -1]],
                               [[3, 0, -1, -2, -3], [3, -1, 1, -1, 2]], [[1, -1, -2, -3, 2, -1], [0, 2, 1, 2, -2, 0]]])
def test_tolerance_eps_against_the_corners_of_the_error_box(B):
    """For y in the orthant σ the corner B − e·σ∘S is the worst matrix of the box, so the level is
    kept for every error below e iff it is kept at the four corners (exact brute force)."""
    from synth.verify.tolerance import radius_tolerance, tolerance_text
    Bx = [[Fraction(str(x)) for x in r] for r in B]
    k = level_brute(Bx)
    t = radius_tolerance(B)
    assert t.level == k >= 0 and 0 < t.epsilon <= t.epsilon_upper
    below = t.epsilon * (1 - Fraction(1, 10**9))
    assert all(level_brute(C) >= k for C in _corners(Bx, below))
    assert any(level_brute(C) < k for C in _corners(Bx, t.epsilon_upper))
    assert t.epsilon_upper - t.epsilon <= Fraction(2, 10**6) * t.epsilon_upper      # tight, as documented
    P = [list(r) for r in t.perturbation]
    assert level_brute(P) == t.perturbed_level < k
    F = t.fatal_set                       # k tendons whose loss kills B' (exact)
    assert F is not None and len(F) == k
    assert not spans_plane([c for j, c in enumerate(zip(*P)) if j not in F])
    assert (f"tendon(s) {', '.join(str(j + 1) for j in F)} then fatal" in tolerance_text(t)) == (k > 0)
    assert all(abs(P[i][j] - Bx[i][j]) <= t.epsilon_upper and (Bx[i][j] != 0 or P[i][j] == 0)
               for i in range(2) for j in range(len(B[0])))


def test_tolerance_not_controllable_has_no_eps():
    from synth.verify.tolerance import radius_tolerance, tolerance_text
    t = radius_tolerance([[1, 2, -1], [1, 1, 0]])
    assert t.level == -1 and t.epsilon is None and t.epsilon_upper is None
    assert "not controllable" in tolerance_text(t)


# ------------------------------------------------------------------ signs/minors.py
def test_minors_float_errors_up_to_the_trusted_bound_never_decide_a_sign(monkeypatch):
    """float_minors replaced by the exact minors moved 0.9 × the bound the sign test assumes
    (sign_threshold(n) × the Hadamard bound) towards the other sign: every sign stays exact, and
    every zero minor is exactly 0."""
    from synth.signs import minors as Mn
    thr = {2: 1e-9, 3: 1e-9}                    # sign_threshold(n) for n <= 10 (documented), not read

    def exact_dets(Bf, idx):
        n = Bf.shape[0]
        return [det([[Fraction(float(Bf[i, j])) for j in S] for i in range(n)]) for S in idx.tolist()]

    def adversarial(Bf, idx, chunk=100_000):
        had = np.prod(np.linalg.norm(Bf, axis=0)[idx], axis=1)
        out = []
        for d, h in zip(exact_dets(Bf, idx), had.tolist()):
            push = -1.0 if d > 0 else 1.0                 # towards (and past) the other sign; zeros go up
            out.append(float(d) + push * 0.9 * thr[Bf.shape[0]] * h)
        return np.array(out)

    monkeypatch.setattr(Mn, "float_minors", adversarial)
    cases = [
        [[3, 3, 1, -2], [2, 2, -1, 5]],                       # D12 = 0
        [[10 ** 6, 10 ** 6 + 1, 1], [10 ** 6 - 1, 10 ** 6, 1]],  # D12 = 1 among entries of 1e6
        [[100000, 100001, 3], [99999, 100000, -2]],         # D12 = 1 with a Hadamard bound of 2e10
        [[100001, 100000, 3], [100000, 99999, -2]],         # D12 = -1
        [[1, 2, 3, 4], [2, 4, 6, 8], [1, 0, 1, 0]],           # rank 2
        [[7, 0, -7, 1], [0, 5, 5, 2], [1, 1, 0, 9]],
        [[-1, 2, 0], [3, -7, 1]],                             # D12 = 1, D13 = -1, D23 = 2
    ]
    for B in cases:
        Bx = [[Fraction(v) for v in r] for r in B]
        got = Mn.compute_minors(Bx)
        n, m = len(B), len(B[0])
        exact = [det([[Bx[i][j] for j in S] for i in range(n)]) for S in combinations(range(m), n)]
        assert got.signs.tolist() == [(d > 0) - (d < 0) for d in exact], B
        for v, d in zip(got.values.tolist(), exact):
            if d == 0:
                assert v == 0.0, (B, v)             # a zero minor is 0, never float noise


def test_minors_underflowed_bounds_are_not_trusted(monkeypatch):
    """Entries near 1e-170: the Hadamard bound underflows to 0, so no float value can be trusted,
    whatever it is (here: garbage of the wrong sign)."""
    from synth.signs import minors as Mn
    real = Mn.float_minors
    monkeypatch.setattr(Mn, "float_minors", lambda Bf, idx, chunk=100_000: np.full(len(idx), -1e-300)
                        if np.abs(Bf).max() < 1e-100 else real(Bf, idx, chunk))
    t = Fraction(1, 10 ** 170)
    Bx = [[t, 2 * t, -t], [t, -t, t]]            # minors 3t², 0, −t²... computed below
    got = Mn.compute_minors(Bx)
    exact = [det([[Bx[i][j] for j in S] for i in range(2)]) for S in combinations(range(3), 2)]
    assert got.signs.tolist() == [(d > 0) - (d < 0) for d in exact]
