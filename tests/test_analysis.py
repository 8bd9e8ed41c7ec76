"""Analysis edge cases, each with the mathematics that decides it."""
from __future__ import annotations

from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth import InputError, Limits, analyse, capacity_profile, compute_minors
from synth.signs.chirotope import (
    fatal_sets,
    fault_tolerance_from_signs,
    hyperplane_counts,
)
from synth.signs.combinatorics import MinorIndex, label, minor_index, parse_label
from synth.signs.minors import sign_threshold


def one(sets):
    return [[i + 1 for i in S] for S in sets]


# ----------------------------------------------------------------------------- n = 1

def test_one_joint_needs_both_directions():
    a = analyse([[1, -1, 2]])
    assert a.controllable and a.fault_tolerance == 0
    assert one(a.fatal_failures) == [[2]]            # the only negative moment arm
    b = analyse([[1, -1, 2, -3]])
    assert b.fault_tolerance == 1 and one(b.fatal_failures) == [[1, 3], [2, 4]]


def test_one_joint_one_direction_has_witness():
    a = analyse([[1, 1]])
    assert not a.controllable and a.fault_tolerance == -1
    assert a.witness == (Fraction(-1),)              # torque −1 is never produced
    z = analyse([[0, 0, 0]])
    assert z.rank == 0 and not z.controllable and z.witness is not None and z.witness != (0,)


def test_minor_index_for_one_joint():
    mi = MinorIndex(1, 3)
    assert mi.sets.tolist() == [[0], [1], [2]] and mi.hyper.shape == (1, 0)
    assert mi.ext_index.tolist() == [[0, 1, 2]] and mi.ext_sign.tolist() == [[1, 1, 1]]


# ----------------------------------------------------------------------------- degenerate columns

def test_zero_column_changes_nothing():
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    a = analyse(B)
    z = analyse([r[:2] + [0] + r[2:] for r in B])
    assert z.fault_tolerance == a.fault_tolerance == 1
    # tendon numbers after the zero column shift by one; the zero tendon is in no minimal fatal set
    shift = lambda S: tuple(i if i < 2 else i + 1 for i in S)  # noqa: E731
    assert set(z.fatal_failures) == {shift(S) for S in a.fatal_failures}
    assert all(2 not in S for S in z.fatal_failures)


def test_doubled_antagonistic_pairs_tolerate_one_failure():
    """±e1, ±e2 each routed twice: any single break leaves the copy; breaking both copies is fatal."""
    B = [[1, 1, -1, -1, 0, 0, 0, 0], [0, 0, 0, 0, 1, 1, -1, -1]]
    a = analyse(B)
    assert a.fault_tolerance == 1
    assert one(a.fatal_failures) == [[1, 2], [3, 4], [5, 6], [7, 8]]
    assert a.minors.recomputed > 0 and (a.minors.signs == 0).sum() == 2 * 6   # pairs within the 4 parallel columns


def test_single_antagonistic_pairs_are_not_fault_tolerant():
    a = analyse([[1, -1, 0, 0, 0, 0], [0, 0, 1, -1, 0, 0], [0, 0, 0, 0, 1, -1]])
    assert a.controllable and a.fault_tolerance == 0 and len(a.fatal_failures) == 6


def test_parallel_columns_scaled_and_exact_zero_minors():
    # column 3 = 2 × column 1, column 4 = −column 2: the minors D13 and D24 are exactly zero
    a = analyse([[1, 2, 2, -2, -1], [3, 1, 6, -1, -1]])
    s = a.minor_signs
    assert s["13"] == 0 and s["24"] == 0
    assert a.minors.values[a.minors.index.position((0, 2))] == 0.0


def test_rank_deficient_matrix():
    a = analyse([[1, -1, 2, -2], [2, -2, 4, -4]])
    assert a.rank == 1 and not a.controllable and a.fault_tolerance == -1
    d = a.witness
    # a left null vector: dᵀB = 0, so neither d nor −d is produced with positive tensions
    assert all(d[0] * x + d[1] * y == 0 for x, y in zip([1, -1, 2, -2], [2, -2, 4, -4]))
    assert a.fatal_failures == () and a.capacity_radius == 0.0


def test_exact_reading_decides_a_float_trap():
    """0.1 + 0.2 ≠ 0.3 in floats; read exactly, column 3 = column 1 + column 2 and D's vanish."""
    B = [[0.1, 0.2, 0.3], [1, 2, 3]]
    mn = compute_minors([[Fraction(str(x)) for x in r] for r in B])
    assert mn.sign_dict() == {"12": 0, "13": 0, "23": 0}
    assert analyse(B).rank == 1


# ----------------------------------------------------------------------------- labels

def test_labels_with_ten_or_more_tendons():
    B = np.vstack([np.cos(np.arange(11) * 2 * np.pi / 11), np.sin(np.arange(11) * 2 * np.pi / 11)])
    a = analyse(np.round(B, 6))
    assert "1,10" in a.minor_signs and "10,11" in a.minor_signs and len(a.minor_signs) == 55
    assert a.fault_tolerance == 4          # 11 directions evenly spread: each open half-plane holds 5
    for lab in a.minor_signs:
        assert label(parse_label(lab, 11), 11) == lab
    with pytest.raises(ValueError):
        parse_label("110", 11)


def test_positions_are_lexicographic():
    mi = minor_index(3, 6)
    assert [mi.position(S) for S in combinations(range(6), 3)] == list(range(20))
    assert mi.labels[0] == "123" and mi.labels[-1] == "456"


# ----------------------------------------------------------------------------- fatal sets

def test_all_fatal_and_limit():
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    small, complete = fatal_sets(compute_minors([[Fraction(str(x)) for x in r] for r in B]).signs, 2, 5)
    assert complete and small and all(len(F) == 2 for F in small)      # Fig. 2 is 1-fault tolerant
    a = analyse(B, all_fatal=True)
    assert set(small) <= set(a.fatal_failures)
    for F in a.fatal_failures:   # inclusion-minimal
        assert not any(set(G) < set(F) for G in a.fatal_failures)
    lim = analyse(B, fatal_limit=2)
    assert len(lim.fatal_failures) == 2 and not lim.fatal_complete


def test_fatal_sets_of_non_controllable_matrix_are_empty():
    mn = compute_minors([[Fraction(1), Fraction(1)], [Fraction(0), Fraction(1)]])
    assert fatal_sets(mn.signs, 2, 2) == ([], True)
    assert fault_tolerance_from_signs(mn.signs, 2, 2) == -1


def test_hyperplane_counts_on_a_triangle():
    # b1 = (1,0), b2 = (0,1), b3 = (−1,−1): each line through one column has one column on each side
    mn = compute_minors([[Fraction(1), Fraction(0), Fraction(-1)], [Fraction(0), Fraction(1), Fraction(-1)]])
    hc = hyperplane_counts(mn.signs, 2, 3)
    assert hc.pos.tolist() == [1, 1, 1] and hc.neg.tolist() == [1, 1, 1]
    assert fault_tolerance_from_signs(mn.signs, 2, 3) == 0


# ----------------------------------------------------------------------------- paper criterion

@settings(max_examples=25, deadline=None)
@given(st.integers(2, 3).flatmap(lambda n: st.tuples(st.just(n), st.integers(n + 2, n + 4))), st.data())
def test_paper_criterion_is_sufficient_and_its_N_is_a_null_basis(nm, data):
    n, m = nm
    B = [[data.draw(st.integers(-20, 20)) / 10 for _ in range(m)] for _ in range(n)]
    a = analyse(B, faults=1)
    A = np.array(B)
    for c in a.paper_criterion.cases:
        if c.passes:        # the paper's test passing for a failure set implies controllable after it
            assert c.exact_ok
        if c.pivot_sign != 0:
            N = np.array(c.N)
            for col, j in enumerate(c.nonpivots):
                # H = [N; I]: B_P N_j + b_j = 0
                assert np.allclose(A[:, list(c.pivots)] @ N[:, col] + A[:, j], 0, atol=1e-9)
                assert (j in c.positive_columns) == bool((N[:, col] > 0).all())
    if a.paper_criterion.passes:
        assert a.fault_tolerance >= 1


def test_paper_criterion_cases_follow_faults():
    a = analyse([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]], faults=2)
    assert len(a.paper_criterion.cases) == 10 and not a.paper_criterion.passes   # 2 failures kill it
    assert analyse([[1, -1, 2]], faults=5).faults == 2                          # capped at m − n


# ----------------------------------------------------------------------------- capacity

def test_capacity_of_unit_pairs():
    rep = capacity_profile(np.array([[1.0, -1.0, 0, 0], [0, 0, 1.0, -1.0]]), 0.0, 1.0, 1)
    assert rep.capacity_radius == pytest.approx(1.0) and rep.fault_tolerant_capacity == 0.0


def test_capacity_with_pretension_removes_the_broken_column():
    """t in [0.5, 1] on b = (1, −1, 5): Z = [2, 5.5] misses 0 (radius −2); without tendon 3,
    Z = [−0.5, 0.5] (radius 0.5). Removing a tendon raised the radius: not monotone."""
    rep = capacity_profile(np.array([[1.0, -1.0, 5.0]]), 0.5, 1.0, 1)
    assert rep.capacity_radius == pytest.approx(-2.0)
    assert rep.per_failure[(2,)] == pytest.approx(0.5)
    assert rep.per_failure[(0,)] == pytest.approx(-1.5)     # (−1, 5) left: Z = [1.5, 4.5]
    assert rep.fault_tolerant_capacity == min(rep.per_failure.values())


def test_capacity_of_flat_remaining_set():
    # rank 1: Z is a segment. With t_min = 0 it contains 0 (radius 0); with pretension it may miss 0.
    A = np.array([[1.0, -1.0, 2.0], [0.0, 0.0, 0.0]])
    assert capacity_profile(A, 0.0, 1.0, 0).capacity_radius == 0.0
    # t in [0.5, 1]: the segment is [0.5 − 1 + 1, 1 − 0.5 + 2] = [0.5, 2.5]: 0.5 beyond its end
    assert capacity_profile(A, 0.5, 1.0, 0).capacity_radius == pytest.approx(-0.5)


def test_capacity_with_failure_sets_given():
    rep = capacity_profile(np.array([[1.0, -1.0, 1.0, -1.0]]), 0.0, 1.0, 0, failure_sets=[(0,), (0, 2)])
    assert set(rep.per_failure) == {(0,), (0, 2)}
    assert rep.capacity_radius == pytest.approx(2.0) and rep.fault_tolerant_capacity == 0.0
    assert rep.worst_failure == (0, 2)


# ----------------------------------------------------------------------------- minors

def test_sign_threshold_is_a_valid_bound():
    """The float sign is trusted only above the threshold; it grows with n as the error bound does."""
    assert all(sign_threshold(n) <= sign_threshold(n + 1) for n in range(1, 20))
    assert sign_threshold(20) < 1.0


def test_integer_matrix_with_repeated_columns_all_exact():
    rng = np.random.default_rng(3)
    base = rng.integers(-1, 2, size=(4, 5))
    B = np.hstack([base, base[:, :3], -base[:, 3:]])
    mn = compute_minors([[Fraction(int(x)) for x in r] for r in B])
    from synth.verify.checks import exact_minor_signs
    ex = exact_minor_signs(B.tolist())
    assert [ex[tuple(S)] for S in mn.index.sets.tolist()] == mn.signs.tolist()
    assert (mn.signs == 0).sum() > 0


def test_bad_matrices_raise_input_error():
    for bad in ([], [[]], [[1, 2], [3]], [[1], [2]], [[float("nan"), 1]], [[1, float("inf")]]):
        with pytest.raises(InputError):
            analyse(bad)


def test_limits_are_used():
    a = analyse([[1, -1]], limits=Limits(0.0, 2.0), faults=0)
    assert a.capacity_radius == pytest.approx(2.0)


def test_radius_limits_are_checked_entry_by_entry():
    from synth.problem.design import design_from_dict
    d = design_from_dict({"structure_matrix": [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]],
                          "limits": {"radius_min": 1.0, "radius_max": 1.5}})
    a = analyse(d)
    assert [(i + 1, j + 1, x) for i, j, x in a.extra["radius_violations"]] == [(1, 5, Fraction(-2))]
    assert a.to_json()["radius_violations"] == [[1, 5, "-2"]]
    zero_ok = analyse(design_from_dict({"structure_matrix": [[1, 0, -1]], "limits": {"radius_min": 0.5}}))
    assert zero_ok.extra["radius_violations"] == []        # 0 = the tendon does not cross the joint


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.lists(st.lists(st.integers(-9, 9), min_size=n, max_size=n),
                                                     min_size=n, max_size=n)))
def test_bareiss_equals_fraction_elimination(M):
    from synth.signs.exact import det, det_int
    assert det_int(M) == det([[Fraction(x) for x in r] for r in M])


def test_too_large_is_an_input_error_not_a_memory_error():
    with pytest.raises(InputError, match="hyperplane"):
        analyse(np.ones((12, 30)))


def test_contradictory_limits_in_the_api():
    with pytest.raises(InputError, match="tension_max"):
        analyse([[1, -1]], limits=Limits(1.0, 0.5))


@pytest.mark.parametrize("n, m", [(1, 4), (2, 5), (3, 7), (4, 9), (5, 8)])
def test_minor_index_side_convention(n, m):
    """ext_sign · D[ext_index] is det[B_S, b_e] (columns of S in order, b_e last), for every S and e."""
    B = np.random.default_rng(n * m).normal(size=(n, m))
    mi = minor_index(n, m)
    D = np.linalg.det(np.transpose(B[:, mi.sets], (1, 0, 2)))
    for s, S in enumerate(mi.hyper.tolist()):
        for e in range(m):
            if e in S:
                assert mi.ext_index[s, e] == -1 and mi.ext_sign[s, e] == 0
            else:
                direct = np.linalg.det(B[:, S + [e]])
                assert direct == pytest.approx(mi.ext_sign[s, e] * D[mi.ext_index[s, e]], abs=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 62).flatmap(lambda m: st.tuples(st.just(m), st.integers(1, min(m, 5)))), st.data())
def test_fatal_set_order_is_lexicographic(msz, data):
    from synth.signs.chirotope import _lex_sorted, _set_of
    m, sz = msz
    sets = data.draw(st.lists(st.sets(st.integers(0, m - 1), min_size=sz, max_size=sz), min_size=1, max_size=30))
    keys = list({sum(1 << i for i in S) for S in sets})
    assert [_set_of(k, m) for k in _lex_sorted(keys, m)] == sorted(_set_of(k, m) for k in keys)
