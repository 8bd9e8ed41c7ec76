"""Issue 12: structured starts, the global search, its upper bound, and solve past the classification.

The figures are re-derived independently: the capacity of a design is recomputed in exact
rational arithmetic from its cofactor normals (squared, so no square root is needed), the
fault-tolerance level by the LP-certificate verifier, and the bound is checked against
every matrix the tests produce.
"""
from __future__ import annotations

import json
import time
from dataclasses import replace
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synth.analysis.capacity import capacity_profile
from synth.problem.design import Limits, load_design
from synth.realise import fault_tolerant_capacity_fast
from synth.realise import global_search as GS
from synth.realise import structured as ST
from synth.realise.global_search import GlobalSearchSettings, capacity_upper_bound, global_search
from synth.signs import exact as X
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.minors import compute_minors
from synth.verify.checks import verify_fault_tolerance

QUICK = GlobalSearchSettings(structured_keep=1, random_starts=0, pool=64, groups=0, frames=0)


# ------------------------------------------------------------------ independent exact capacity
def exact_capacity_squared(B, faults: int, t_min=Fraction(0), t_max=Fraction(1)) -> Fraction:
    """sign(ρ)·ρ² of the fault-tolerant capacity ρ, exactly: for every (n−1)-set S with exact cofactor
    normal u ≠ 0 and each side, h = Σ_j max(t_max·uᵀb_j, t_min·uᵀb_j) minus the f largest positive
    terms; ρ = min h/‖u‖. Only for matrices whose columns span after any f failures (f-fault tolerant)."""
    n, m = len(B), len(B[0])
    best = None
    for S in combinations(range(m), n - 1):
        u = X.cofactor_normal([[B[i][j] for i in range(n)] for j in S])
        nu2 = sum(x * x for x in u)
        if nu2 == 0:
            continue
        for s in (1, -1):
            x = [s * sum(u[i] * B[i][j] for i in range(n)) for j in range(m) if j not in S]
            c = [t_max * v if v > 0 else t_min * v for v in x]
            top = sorted((v for v in c if v > 0), reverse=True)[:faults]
            h = sum(c) - sum(top)
            val = (1 if h >= 0 else -1) * h * h / nu2
            best = val if best is None else min(best, val)
    return best


def exact(B) -> list[list[Fraction]]:
    return [[X.to_fraction(float(x)) for x in row] for row in B]


# ------------------------------------------------------------------ structured starts
def test_hadamard_rows_sum_to_zero_and_reach_capacity_one_at_4_8_1():
    H = ST.hadamard_starts(4, 8)[0]
    assert (H @ H.T == 8 * np.eye(4)).all() and (H.sum(axis=1) == 0).all()
    # capacity exactly 1 (squared exactly 1), by the independent exact computation
    assert exact_capacity_squared(exact(H), 1) == 1
    assert verify_fault_tolerance(exact(H), 1).ok


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 5), st.integers(1, 5), st.integers(0, 2 ** 31 - 1))
def test_alternating_starts_are_maximally_fault_tolerant(n, extra, seed):
    m = n + 1 + extra
    B = ST.alternating_starts(n, m, 1, np.random.default_rng(seed))[0]
    assert np.abs(B).max() == pytest.approx(1.0)
    Bx = exact(B)
    want = (m - n - 1) // 2
    # the level from the exact minor signs (hyperplane counts): the most any n x m matrix can have
    assert fault_tolerance_from_signs(compute_minors(Bx).signs, n, m) == want


def test_vertex_and_cyclic_pools_are_balanced_box_vertices_and_respect_a_mask():
    rng = np.random.default_rng(3)
    mask = np.array([list("+0*-*"), list("*****")])
    for X0 in (ST.vertex_pool(2, 5, 50, rng), ST.cyclic_pool(2, 5, 50, rng)):
        assert set(np.unique(X0)) <= {-1.0, 1.0}
        assert (np.abs(X0.sum(axis=2)) <= 1).all()          # rows balanced up to one entry
    V = ST.vertex_pool(2, 5, 20, rng, mask)
    assert (V[:, 0, 0] == 1).all() and (V[:, 0, 1] == 0).all() and (V[:, 0, 3] == -1).all()
    # cyclic designs: row i is row 0 shifted by i·step, up to sign
    C = ST.cyclic_pool(3, 7, 20, rng)
    for B in C:
        shifts = [k for k in range(7) if any((np.roll(B[0], -k) * s == B[1]).all() for s in (1, -1))]
        assert shifts


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 4), st.integers(1, 4), st.integers(0, 2), st.integers(0, 2 ** 31 - 1))
def test_batched_capacity_matches_the_realiser_and_capacity_profile(n, extra, f, seed):
    m = n + 1 + extra
    f = min(f, m - n - 1)
    rng = np.random.default_rng(seed)
    Bs = np.concatenate([rng.uniform(-1, 1, (3, n, m)), ST.alternating_starts(n, m, 2, rng)])
    vals = ST.batched_capacity(Bs, f, 0.1, 1.0)
    for B, v in zip(Bs, vals):
        assert v == pytest.approx(fault_tolerant_capacity_fast(B, f, 0.1, 1.0), abs=1e-12)
        if fault_tolerance_from_signs(compute_minors(exact(B)).signs, n, m) >= f:
            # the columns span after any f failures: with the origin inside every zonotope the facet
            # formula is the capacity itself; outside (possible with t_min > 0) the smallest signed
            # facet distance and capacity_profile's figure are both negative but need not agree
            ref = capacity_profile(B, 0.1, 1.0, f).fault_tolerant_capacity
            if v >= 0 or ref >= 0:
                assert v == pytest.approx(ref, abs=1e-10)
            else:
                assert ref < 0


def test_screen_keeps_distinct_values_best_first():
    rng = np.random.default_rng(0)
    Xs = np.concatenate([ST.hadamard_starts(4, 8), ST.hadamard_starts(4, 8), ST.vertex_pool(4, 8, 30, rng)])
    top = ST.screen(Xs, ["h"] * 4 + ["v"] * 30, 1, 0.0, 1.0, 5)
    vals = [c.score for c in top]
    assert vals == sorted(vals, reverse=True) and len(set(vals)) == len(vals)
    assert top[0].score == pytest.approx(1.0)


# ------------------------------------------------------------------ the bound
@settings(max_examples=20, deadline=None)
@given(st.integers(2, 4), st.integers(1, 4), st.integers(0, 2), st.integers(0, 2 ** 31 - 1))
def test_upper_bound_holds_for_every_matrix_tried(n, extra, f, seed):
    m = n + 1 + extra
    f = min(f, m - n - 1)
    rng = np.random.default_rng(seed)
    lim = Limits(tension_min=0.2, tension_max=1.5)
    b = capacity_upper_bound(n, m, f, lim, 0.5)
    Bs = np.concatenate([0.5 * ST.alternating_starts(n, m, 3, rng), 0.5 * np.sign(rng.uniform(-1, 1, (3, n, m))),
                         0.5 * ST.hadamard_starts(n, m)])
    for B in Bs:
        assert capacity_profile(B, 0.2, 1.5, f).fault_tolerant_capacity <= b


def test_upper_bound_is_a_mean_width_and_scales_with_the_limits():
    # one joint: columns ±r; the bound is (1 − f/m)·(t_max − t_min)·m·r/2 (the LP has one direction)
    assert capacity_upper_bound(1, 4, 1, Limits(0.0, 2.0), 3.0) == pytest.approx(0.75 * 2 * 4 * 3 / 2)
    b1 = capacity_upper_bound(4, 8, 1)
    assert capacity_upper_bound(4, 8, 1, Limits(0.0, 1.0), 0.5) == pytest.approx(b1 / 2)
    assert capacity_upper_bound(4, 8, 1, Limits(0.5, 1.0)) == pytest.approx(b1 / 2)
    # a routing mask with zeros can only lower it
    mask = np.array([list("********"), list("********"), list("********"), list("0000****")])
    assert capacity_upper_bound(4, 8, 1, mask=mask) < b1
    # the design at (4, 8, 1) has capacity 1, below the bound
    assert 1.0 <= b1


# ------------------------------------------------------------------ the global search
def test_global_search_finds_capacity_one_at_4_8_1_and_it_verifies_exactly():
    g = global_search(4, 8, faults=1, settings=QUICK)
    r = g.best
    assert r is not None and g.completed == g.planned == 2
    assert r.fault_tolerant_capacity == pytest.approx(1.0, abs=1e-12)
    assert exact_capacity_squared([list(row) for row in r.matrix], 1) >= Fraction(1) - Fraction(1, 10 ** 12)
    assert verify_fault_tolerance([list(row) for row in r.matrix], 1).ok
    assert r.fault_tolerant_capacity <= g.bound
    # a design with zero minors: the search crossed onto a non-uniform pattern
    mn = compute_minors([list(row) for row in r.matrix])
    assert (mn.signs == 0).any()


def test_more_steps_never_give_a_worse_design_and_the_steps_are_a_prefix():
    base = GlobalSearchSettings(structured_keep=2, random_starts=1, pool=32)
    runs = [global_search(3, 8, faults=1, seed=5, settings=replace(base, max_steps=k))
            for k in (1, 2, 3, 5)]
    caps = [g.best.fault_tolerant_capacity for g in runs]
    assert caps == sorted(caps)
    for a, b in zip(runs, runs[1:]):
        fa = [(s.kind, s.source, s.fault_tolerant_capacity) for s in a.steps]
        fb = [(s.kind, s.source, s.fault_tolerant_capacity) for s in b.steps]
        assert fb[:len(fa)] == fa


def test_longer_time_limit_never_returns_less(tmp_path):
    s = GlobalSearchSettings(structured_keep=1, random_starts=1, pool=32)
    short = global_search(3, 8, faults=1, seed=2, time_limit=0.5, settings=s)
    long = global_search(3, 8, faults=1, seed=2, time_limit=120, settings=s)
    assert long.complete
    if short.best is not None:
        assert long.best.fault_tolerant_capacity >= short.best.fault_tolerant_capacity
    done = [(x.kind, x.fault_tolerant_capacity) for x in short.steps if x.completed]
    assert [(x.kind, x.fault_tolerant_capacity) for x in long.steps][:len(done)] == done


def test_a_step_cut_by_the_deadline_is_discarded(monkeypatch):
    """Guard: a polish that returns after the deadline is not used, however good it looks."""
    real = GS._polish

    def slow(spec, X0, rs=None):
        t = time.monotonic()
        r = real(replace(spec, time_limit=None), X0, rs)
        time.sleep(max(0.0, spec.time_limit - (time.monotonic() - t)) + 0.05)      # returns after the deadline
        return r
    quick = GlobalSearchSettings(structured_keep=1, random_starts=0, pool=16, groups=0, frames=0)
    full = global_search(4, 9, faults=1, settings=quick)     # the polish improves on the screened start
    assert full.steps[1].improved
    monkeypatch.setattr(GS, "_polish", slow)
    g = global_search(4, 9, faults=1, time_limit=6, settings=quick)
    assert g.steps[-1].completed is False and g.completed == 1 < g.planned
    assert g.best.starts_tried == 1                          # the design is the screening step's
    assert g.best.fault_tolerant_capacity < full.best.fault_tolerant_capacity


def test_a_candidate_below_the_asked_level_or_outside_the_limits_is_not_a_design():
    """Guard: the exact check (level >= f, limits) decides, not the float screening figure."""
    M = tuple(tuple(Fraction(x) for x in row) for row in [[1, 1, -1, -1], [1, -1, 1, -1]])   # 0-fault tolerant
    level, cap, _ = GS.exact_figures(M, 2, 4, 1, Limits())
    assert level == 0 and verify_fault_tolerance([list(r) for r in M], 0).ok
    assert not GS._in_limits(M, Fraction(1, 2), Fraction(0), None)
    assert not GS._in_limits(M, Fraction(1), Fraction(0), np.array([list("0***"), list("****")]))
    assert GS._in_limits(M, Fraction(1), Fraction(0), np.array([list("+**-"), list("****")]))
    # with f = 2 at (2, 4) nothing can be 2-fault tolerant (m − f < n + 1): the search returns no design
    g = global_search(2, 5, faults=2, settings=QUICK)
    assert g.best is None or verify_fault_tolerance([list(r) for r in g.best.matrix], 2).ok


def test_two_faults_at_4_9_2_verified():
    g = global_search(4, 9, faults=2, settings=GlobalSearchSettings(structured_keep=0, random_starts=1, pool=32,
                                                                    groups=0))
    r = g.best
    assert r is not None
    B = [list(row) for row in r.matrix]
    assert verify_fault_tolerance(B, 2).ok
    ref = capacity_profile(np.array([[float(q) for q in row] for row in B]), 0.0, 1.0, 2).fault_tolerant_capacity
    assert r.fault_tolerant_capacity == pytest.approx(ref, rel=1e-12) and 0 < ref <= g.bound


# ------------------------------------------------------------------ solve, as a user runs it
def test_solve_past_the_classification_with_new_limits_agrees_with_check(tmp_path, capsys):
    """(4, 8, 1) with --radius-max 0.5 --tension-min 0.1 (limits no other test uses): the design file
    read back by ``synth check`` gives the same level and capacity, and the limits hold exactly."""
    from synth.cli.main import main

    out = tmp_path / "d.toml"
    assert main(["solve", "--dof", "4", "--tendons", "8", "--radius-max", "0.5", "--tension-min", "0.1",
                 "--time-limit", "8", "--json", "--quiet", "-o", str(out)]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["verified"] is True and js["method"] == "direct" and js["fault_tolerance"] >= 1
    d = load_design(out)
    assert all(abs(q) <= Fraction(1, 2) for row in d.matrix for q in row)
    assert main(["check", str(out), "--json"]) == 0
    ck = json.loads(capsys.readouterr().out)
    assert ck["fault_tolerance"] == js["fault_tolerance"]
    assert ck["fault_tolerant_capacity"] == pytest.approx(js["fault_tolerant_capacity"], rel=1e-12)
    # the bound is reported with its gap, and holds
    assert js["capacity_upper_bound"] == pytest.approx(capacity_upper_bound(4, 8, 1, Limits(0.1, 1.0), 0.5))
    assert js["capacity_gap"] == pytest.approx(js["capacity_upper_bound"] - js["fault_tolerant_capacity"])
    assert 0 < js["fault_tolerant_capacity"] <= js["capacity_upper_bound"]
    # an independent exact re-derivation of the capacity with t_min = 0.1
    sq = exact_capacity_squared([list(r) for r in d.matrix], 1, Fraction(1, 10), Fraction(1))
    assert float(sq) == pytest.approx(js["fault_tolerant_capacity"] ** 2, rel=1e-10)


def test_upper_bound_for_many_joints_uses_the_coordinate_directions(monkeypatch):
    # the closed form past BOUND_MAX_JOINTS equals the LP bound restricted to ±e_i (checked where both run)
    n, m, f = 3, 7, 1
    monkeypatch.setattr(GS, "BOUND_MAX_JOINTS", 2)
    b = capacity_upper_bound(n, m, f)
    assert b == pytest.approx((1 - f / m) * m / 2)
    monkeypatch.undo()
    assert capacity_upper_bound(n, m, f) <= b          # the LP's weights can only do better
    rng = np.random.default_rng(0)
    for B in ST.alternating_starts(n, m, 5, rng):
        assert capacity_profile(B, 0.0, 1.0, f).fault_tolerant_capacity <= capacity_upper_bound(n, m, f)


def test_a_step_that_would_be_cut_is_not_started(monkeypatch):
    """Guard: with less time left than the slowest polish took, the search stops (instead of
    starting a step that the deadline would cut and discard). A fake clock makes it exact."""
    class Clock:
        t = 0.0

        def monotonic(self):
            return self.t
    clock = Clock()
    calls = []

    def polish(spec, X0, rs=None):
        calls.append(spec.time_limit)
        clock.t += 10.0                     # every polish "takes" 10 s
        return None
    monkeypatch.setattr(GS, "time", clock)
    monkeypatch.setattr(GS, "_polish", polish)
    g = global_search(3, 8, faults=1, time_limit=25, settings=GlobalSearchSettings(structured_keep=3, random_starts=2,
                                                                                    pool=16))
    assert len(calls) == 2 and g.completed == 3 and all(s.completed for s in g.steps)
    assert g.planned > g.completed


# ------------------------------------------------------------------ group-invariant subspaces
def _fixed_space_dimension(G) -> int:
    """dim of the invariant subspace by the character formula: (1/|G|)·Σ_g trace of g's signed
    permutation matrix (an entry contributes its sign when g maps it to itself)."""
    N = G.src.shape[1]
    tr = sum(float(G.sign[g][G.src[g] == np.arange(N)].sum()) for g in range(G.order))
    assert tr % G.order == 0
    return int(tr // G.order)


@pytest.mark.parametrize("n,m", [(3, 7), (4, 9), (5, 10)])
def test_klein_types_give_klein_groups_whose_subspaces_have_the_character_dimension(n, m):
    rng = np.random.default_rng(n * m)
    types = ST.klein_types(n, m)
    assert len(types) == len(set(types))
    pick = rng.choice(len(types), min(25, len(types)), replace=False)
    N = n * m
    for t in pick:
        G = ST.klein_group(n, m, *types[t])
        if G is None:
            continue
        assert G.order == 4
        for g in range(4):              # every element is an involution: applying it twice is the identity
            src2, sg2 = G.src[g][G.src[g]], G.sign[g] * G.sign[g][G.src[g]]
            assert (src2 == np.arange(N)).all() and (sg2 == 1).all()
        assert G.params == _fixed_space_dimension(G)
        X = G.matrices(rng.uniform(-1, 1, (3, G.params)))
        for B in X:                     # invariant under every element
            assert np.array_equal(G.apply(B), np.repeat(B[None], 4, axis=0))
        # the Reynolds average of any matrix is invariant and has the parameters it is read back with
        R = G.apply(rng.uniform(-1, 1, (n, m))).mean(axis=0)
        assert np.allclose(G.matrices(GS._params_of(G, R))[0], R, atol=1e-12)


def test_random_groups_are_groups_with_the_character_dimension():
    rng = np.random.default_rng(3)
    for G in ST.random_groups(4, 9, 12, rng):
        assert G.params == _fixed_space_dimension(G)
        B = G.matrices(rng.uniform(-1, 1, G.params))[0]
        assert np.allclose(G.apply(B), B[None])


def _support_values(B, faults):
    """All support values (each (n−1)-set spanning a hyperplane, each side) after the worst f
    failures, by a plain loop over the sets (t_min = 0, t_max = 1)."""
    n, m = B.shape
    vals = []
    for S in combinations(range(m), n - 1):
        A = B[:, list(S)]
        u = np.array([(-1) ** (i + n - 1) * np.linalg.det(np.delete(A, i, axis=0)) for i in range(n)])
        if np.linalg.norm(u) <= 1e-12:
            continue
        u /= np.linalg.norm(u)
        for s in (1, -1):
            x = [s * u @ B[:, j] for j in range(m) if j not in S]
            pos = sorted((v for v in x if v > 0), reverse=True)
            vals.append(sum(pos) - sum(pos[:faults]))
    return np.array(vals)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10 ** 6), st.sampled_from([(3, 6, 1), (4, 8, 1), (4, 9, 2)]), st.booleans())
def test_soft_tie_break_is_the_mean_of_the_lowest_support_values(seed, size, vertex):
    n, m, f = size
    rng = np.random.default_rng(seed)
    B = rng.uniform(-1, 1, (n, m))
    if vertex:
        B = np.sign(B)
    cap, low = ST.batched_capacity(B[None], f, soft=0.1)
    vals = np.sort(_support_values(B, f))
    K = max(1, int(np.ceil(0.1 * 2 * len(list(combinations(range(m), n - 1))))))
    assert cap[0] == pytest.approx(vals[0], abs=1e-9)
    if len(vals) == 2 * len(list(combinations(range(m), n - 1))):       # no degenerate hyperplane
        assert low[0] == pytest.approx(vals[:K].mean(), abs=1e-9)
    assert low[0] >= cap[0] - 1e-12


def test_group_candidates_are_exact_invariant_vertices_of_their_group():
    """The group starts of the schedule are box vertices (entries ±1 or forced 0) invariant under
    a Klein four-group: re-derived by searching the types for one that fixes the matrix."""
    n, m = 4, 9
    cands = GS._group_candidates(n, m, 1, 0.0, None, GS._streams(0)[2], GlobalSearchSettings())
    assert cands and all(c.source.startswith("klein group of order 4") for c in cands)
    groups = [G for G in (ST.klein_group(n, m, *t) for t in ST.klein_types(n, m)) if G is not None]
    for c in cands:
        assert set(np.unique(c.matrix)) <= {-1.0, 0.0, 1.0}
        assert any(np.array_equal(G.apply(c.matrix), np.repeat(c.matrix[None], 4, axis=0)) for G in groups)
        ref = capacity_profile(c.matrix, 0.0, 1.0, 1).fault_tolerant_capacity
        assert c.score == pytest.approx(ref, abs=1e-9)


def test_streams_are_independent_per_strategy():
    """Adding a draw to one strategy's stream leaves the others' draws unchanged."""
    a = GS._streams(7)
    b = GS._streams(7)
    b[0].random(1000)                    # one strategy draws more
    assert all(np.array_equal(x.random(5), y.random(5)) for x, y in zip(a[1:], b[1:]))


@pytest.mark.slow
def test_global_search_beats_cma_es_at_5_10_1():
    """(5, 10, 1): CMA-ES restarts reached 1.3562 in 300 s and 1.3619 in 200 s (benchmark); the
    Klein-group starts reach 1.3638 (covered by benchmarks/bench_solve.py)."""
    g = global_search(5, 10, faults=1, seed=0, time_limit=120)
    B = [list(row) for row in g.best.matrix]
    assert verify_fault_tolerance(B, 1).ok
    assert g.best.fault_tolerant_capacity >= 1.3619


def test_a_candidate_below_the_best_is_not_checked_exactly_and_never_counts(monkeypatch):
    """Guard: the float pre-check skips the exact minors only for a candidate clearly below the
    incumbent; every checked step's figure is the exact one, and the best is a checked step's."""
    calls = []
    real = GS.exact_figures

    def counting(M, *a):
        calls.append(M)
        return real(M, *a)
    monkeypatch.setattr(GS, "exact_figures", counting)
    g = global_search(4, 8, faults=1, settings=GlobalSearchSettings(structured_keep=2, random_starts=2, pool=16,
                                                                    groups=0))
    unchecked = [s for s in g.steps if not s.checked]
    assert unchecked and len(calls) == sum(1 for s in g.steps if s.checked and s.fault_tolerance is not None)
    for s in unchecked:        # below the best (1 at (4, 8, 1), found by the screening step)
        assert s.fault_tolerant_capacity < g.best.fault_tolerant_capacity and not s.improved
    assert g.best.fault_tolerant_capacity == pytest.approx(1.0, abs=1e-12)


def test_round_off_entries_are_snapped_to_zero_and_the_design_is_checked_as_snapped():
    """Guard: a polish result with an entry like −1.9e−16 (which ``synth check`` rejects as a moment
    arm) becomes an exact 0, and the exact figures are those of the snapped matrix."""
    R = Fraction(1)
    M = ((Fraction(1), Fraction(-1.9e-16)), (Fraction(1, 2), Fraction(3)))
    S = GS._snap_tiny(M, R, 0.0, None)
    assert S[0][1] == 0 and S[0][0] == 1 and S[1] == M[1]
    assert GS._snap_tiny(M, R, 0.1, None) == M                     # with r_min > 0 it stays (and is refused)
    assert not GS._in_limits(M, R, Fraction(1, 10), None)
    assert GS._snap_tiny(M, R, 0.0, np.array([list("*-"), list("**")])) == M   # a side fixed by the mask


def test_starts_is_honoured_in_direct_mode(monkeypatch):
    """``solve --starts k`` past the classification sets the global search's random starts: the
    schedule has k alternating and k uniform polishes (f = 1) after the structured ones."""
    s = GlobalSearchSettings(structured_keep=1, pool=16, groups=0, max_steps=1)
    plans = {k: global_search(4, 8, faults=1, random_starts=k, settings=s).planned for k in (1, 3)}
    assert plans[3] - plans[1] == 2 * 2
    seen = {}
    real = GS.global_search

    def spy(*a, **kw):
        seen["random_starts"] = kw.get("random_starts")
        return real(*a, **{**kw, "settings": replace(kw["settings"], max_steps=1, groups=0, pool=16)})
    monkeypatch.setattr(GS, "global_search", spy)
    from synth.pipeline.solve import solve
    r = solve(4, 8, faults=1, starts=2)
    assert seen["random_starts"] == 2 and r.method == "direct" and r.verified
    solve(4, 8, faults=1)
    assert seen["random_starts"] is None


# ------------------------------------------------------------------ balanced tight frames
@settings(max_examples=25, deadline=None)
@given(n=st.integers(2, 6), extra=st.integers(1, 7), seed=st.integers(0, 10 ** 6), masked=st.booleans())
def test_frame_pool_is_on_the_box_saturated_and_respects_a_mask(n, extra, seed, masked):
    m = n + extra
    rng = np.random.default_rng(seed)
    mask = None
    if masked:
        mask = rng.choice(np.array(list("*0+-")), size=(n, m), p=[0.7, 0.1, 0.1, 0.1])
    X = ST.frame_pool(n, m, 8, rng, mask)
    assert X.shape == (8, n, m) and np.isfinite(X).all()
    assert (np.abs(X) <= 1.0).all()
    if mask is None:
        # the last round scales so that the 1 − saturate quantile of |b| reaches 1, then clips
        share = (np.abs(X) >= 1.0).reshape(8, -1).mean(axis=1)
        assert (share >= 0.6 - 1.0 / (n * m) - 1e-12).all()
    else:
        assert (X[:, mask == "0"] == 0).all()
        assert (X[:, mask == "+"] >= 0).all() and (X[:, mask == "-"] <= 0).all()


def test_frames_are_nearly_tight_zero_sum_frames_and_approach_hadamard_at_4_8_1():
    """At (4, 8) the family holds the Hadamard optimum's kind: rows orthogonal, summing to zero,
    ±1 entries; the best of a few frames reaches capacity 1 to 1e−3 (recomputed by capacity_profile)."""
    X = ST.frame_pool(4, 8, 64, np.random.default_rng(0))
    G = X @ X.transpose(0, 2, 1)
    d = np.diagonal(G, axis1=1, axis2=2)
    off = np.abs(G - d[:, :, None] * np.eye(4)).max(axis=(1, 2)) / d.mean(axis=1)
    assert np.median(off) < 0.05 and np.median(np.abs(X.sum(axis=2)).max(axis=1)) < 0.1
    caps = ST.batched_capacity(X, 1, 0.0, 1.0)
    B = X[int(np.argmax(caps))]
    assert capacity_profile(B, 0.0, 1.0, 1).fault_tolerant_capacity >= 1.0 - 1e-3


def test_refines_start_from_the_best_unrefined_brief_result(monkeypatch):
    """In quick mode each 'best unrefined' refine starts from the completed brief polish of highest
    capacity that no earlier refine used (ties: the earlier step), and never from a refine."""
    s = GlobalSearchSettings(structured_keep=1, random_starts=0, pool=16, groups=0, frames=16, frame_keep=4,
                             frame_refines=2, quick_above=0, quick_iters=5, quick_polish_iters=10)
    g = global_search(4, 8, faults=1, seed=3, settings=s)
    kinds = [x.kind for x in g.steps]
    assert kinds[:7] == ["screen", "frame", "frame", "frame", "refine", "frame", "refine"]
    used = set()
    for x in g.steps:
        if x.kind == "refine" and x.source.startswith("best unrefined ("):
            src = int(x.source.split("step ")[1].rstrip(")"))
            assert g.steps[src].kind not in ("refine", "screen") and src < x.index
            cands = [y for y in g.steps[:x.index] if y.kind not in ("refine", "screen") and y.index not in used
                     and y.fault_tolerant_capacity is not None and y.fault_tolerant_capacity > 0]
            top = max(y.fault_tolerant_capacity for y in cands)
            assert g.steps[src].fault_tolerant_capacity == top
            assert src == min(y.index for y in cands if y.fault_tolerant_capacity == top)
            used.add(src)
    assert len(used) >= 1


def test_no_frames_when_switched_off():
    """Guard: frames=0 schedules no frame step (and frame_keep=0 as well)."""
    for s in (replace(QUICK, frames=0), replace(QUICK, frames=16, frame_keep=0)):
        g = global_search(3, 7, faults=1, settings=s)
        assert all(x.kind != "frame" for x in g.steps)
    g = global_search(3, 7, faults=1, settings=replace(QUICK, frames=16))
    assert any(x.kind == "frame" for x in g.steps)


# ------------------------------------------------------------------ verification within a time limit
class _Clock:
    def __init__(self, left):
        self.deadline = 0.0 if left is not None else None
        self.left = left

    def remaining(self):
        return self.left


def test_verification_under_a_limit_checks_the_asked_level_and_the_fatal_set():
    from synth.analysis.analyse import analyse
    from synth.pipeline.solve import _verify_within
    from synth.problem.design import Design

    B = [[int(x) for x in row] for row in ST.hadamard_starts(4, 8)[0]]
    a = analyse(Design(matrix=tuple(tuple(Fraction(x) for x in r) for r in B), faults=1), faults=1)
    level, fatal = a.fault_tolerance, list(a.fatal_failures[:1])
    assert level == 1
    full = verify_fault_tolerance(B, level, fatal)
    # no limit, or time enough: the full independent check
    assert _verify_within(_Clock(None), B, level, 0, fatal) == full
    assert _verify_within(_Clock(1e9), B, level, 0, fatal) == full
    # no time left: the asked level (0: the whole matrix) and the fatal set are still checked exactly
    v = _verify_within(_Clock(0.0), B, level, 0, fatal)
    assert v.ok and "size 0 (the level asked)" in v.checked[0] and "is fatal" in v.checked[1]
    # guards: a set claimed fatal that is not, and a matrix that is not controllable at all
    assert not _verify_within(_Clock(0.0), B, level, 0, [(0,)]).ok
    C = [row[:] for row in B]
    C[0] = [abs(x) for x in C[0]]                   # row 0 all ≥ 0: no positive null vector
    assert not _verify_within(_Clock(0.0), C, level, 0, fatal).ok


def test_frames_that_are_not_fault_tolerant_are_not_polished():
    """Guard: at (4, 9, 2) the tight frames are not 2-fault tolerant (screened capacity 0, which
    the screening would keep as a candidate); none becomes a step. At one fault they are, and
    every frame step starts from a positive screened capacity."""
    s = replace(QUICK, frames=32, max_steps=12)
    X = ST.frame_pool(4, 9, 32, GS._streams(0)[5])
    assert ST.screen(X, ["frame"] * 32, 2, 0.0, 1.0, 6)[0].score == 0.0
    g = global_search(4, 9, faults=2, settings=s)
    assert not [x for x in g.steps if x.kind == "frame"]
    g = global_search(4, 9, faults=1, settings=s)
    fr = [x for x in g.steps if x.kind == "frame"]
    assert fr and all(x.start_capacity is not None and x.start_capacity > 0 for x in fr)


def test_the_slsqp_polish_gets_the_realisers_deadline_and_runs_nothing_past_it(monkeypatch):
    """The final SLSQP rounds watched no clock (a polish started in time could end far past the
    limit). Now the realiser passes its deadline, and past it sqp_polish returns its start unchanged
    with no iteration."""
    from synth.realise import realise, sqp

    real = sqp.sqp_polish
    seen = []

    def spy(x0, *a, deadline=None, **k):
        seen.append(deadline)
        x, v, it = real(x0, *a, deadline=time.monotonic() - 1.0, **k)
        assert it == 0 and np.array_equal(x, x0)
        return x, v, it

    monkeypatch.setattr(sqp, "sqp_polish", spy)
    monkeypatch.setitem(sqp.POLISHERS, "slsqp", spy)
    r = realise({}, 4, 8, faults=1, seed=0, time_limit=120, starts=1)
    assert seen and all(d is not None for d in seen) and r.status.value == "realised"
    seen.clear()
    realise({}, 4, 8, faults=1, seed=0, starts=1)             # no limit: no deadline is passed
    assert all(d is None for d in seen)
