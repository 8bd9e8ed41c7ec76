"""The exact rational LPs that back every certificate when the float LP fails.

* ``signs.exact.maximize`` against scipy's HiGHS on random integer LPs (values agree, the
  vertex is exactly feasible and attains the value exactly; unbounded LPs are reported);
* ``exact_positive_null`` / ``exact_witness_by_lp`` as *decisions*: on random and degenerate
  integer matrices (zeros, repeated and opposite columns, rank deficiency) exactly one of them
  certifies a full-rank matrix, the certificate checks exactly, and the answer agrees with the
  independent hyperplane-count test on the exact minor signs;
* the case that had no certificate (a thin positive cone: the float LP fails), and the verifier
  with its float LPs switched off still certifies every failure set.
"""
from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.signs import exact as X
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.verify import certificates as C
from synth.verify import checks as K


def _signs(B):
    n, m = len(B), len(B[0])
    out = []
    for S in itertools.combinations(range(m), n):
        d = X.det([[B[i][j] for j in S] for i in range(n)])
        out.append((d > 0) - (d < 0))
    return np.array(out, dtype=np.int8)


def _controllable_by_minors(B) -> bool:
    """Independent: rank n and every hyperplane through n−1 columns has columns strictly on both sides."""
    n, m = len(B), len(B[0])
    return X.rank(B) == n and fault_tolerance_from_signs(_signs(B), n, m) >= 0


small_ints = st.integers(-3, 3)


@st.composite
def lps(draw):
    rows, nv = draw(st.integers(1, 5)), draw(st.integers(1, 4))
    A = [[draw(small_ints) for _ in range(nv)] for _ in range(rows)]
    b = [draw(st.integers(0, 4)) for _ in range(rows)]
    c = [draw(small_ints) for _ in range(nv)]
    return c, A, b


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(lps())
def test_maximize_agrees_with_highs(lp):
    from scipy.optimize import linprog

    c, A, b = lp
    got = X.maximize(c, A, b)
    ref = linprog([-v for v in c], A_ub=A, b_ub=b, bounds=[(None, None)] * len(c), method="highs")
    if ref.status == 3:                        # unbounded
        assert got is None
        return
    assert ref.status == 0 and got is not None
    val, x = got
    assert all(sum((Fraction(a) * v for a, v in zip(row, x)), Fraction(0)) <= bi for row, bi in zip(A, b))
    assert sum((Fraction(ci) * v for ci, v in zip(c, x)), Fraction(0)) == val
    assert abs(float(val) - (-ref.fun)) <= 1e-7 * max(1.0, abs(ref.fun))


def test_maximize_refuses_infeasible_start():
    with pytest.raises(ValueError):
        X.maximize([1], [[1]], [-1])


@st.composite
def matrices(draw):
    n = draw(st.integers(1, 3))
    m = draw(st.integers(n, n + 4))
    cols = []
    for _ in range(m):                      # degenerate on purpose: repeats, opposites, zeros
        kind = draw(st.sampled_from(["new", "new", "copy", "opposite", "zero"]))
        if kind == "new" or not cols:
            cols.append([draw(small_ints) for _ in range(n)])
        elif kind == "copy":
            cols.append(list(draw(st.sampled_from(cols))))
        elif kind == "opposite":
            cols.append([-v for v in draw(st.sampled_from(cols))])
        else:
            cols.append([0] * n)
    return [[Fraction(cols[j][i]) for j in range(m)] for i in range(n)]


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(matrices())
def test_exact_certificates_decide(B):
    n = len(B)
    xi = C.exact_positive_null(B)
    d = C.exact_witness_by_lp(B)
    if xi is not None:
        assert C.check_positive_null_vector(B, xi)
    if d is not None:
        assert C.check_witness(B, d)
    if X.rank(B) == n:
        assert (xi is not None) != (d is not None)          # exactly one: a decision
        assert (xi is not None) == _controllable_by_minors(B)
    else:                                                   # rank deficient: never controllable
        assert not _controllable_by_minors(B)
    ok, cert = K.controllable_exact(B)                      # the verifier's entry point: always certified
    assert ok == _controllable_by_minors(B)
    assert (C.check_positive_null_vector if ok else C.check_witness)(B, cert)


def _thin_cone(eps: Fraction) -> list[list[Fraction]]:
    """3 × 5, controllable only through a cone of width ~eps around (1, eps, 1, 1, 1)·…: the
    null space is spanned by v1, v2 whose positive combinations need b/a in a window of size eps."""
    v1 = [Fraction(-1), Fraction(1), Fraction(1), Fraction(1), Fraction(1)]
    v2 = [1 + eps, -1, -(1 - eps), Fraction(1, 2), Fraction(1)]
    # the rows: a basis of the orthogonal complement of span(v1, v2)
    return [list(r) for r in X.nullspace([v1, v2])]


@pytest.mark.parametrize("k", [3, 8, 12])
def test_thin_cone_gets_an_exact_positive_null_vector(k):
    B = _thin_cone(Fraction(1, 10 ** k))
    assert _controllable_by_minors(B)
    xi = C.positive_null_vector(B)
    assert xi is not None and C.check_positive_null_vector(B, xi)
    xe = C.exact_positive_null(B)                   # the exact fallback alone finds it too
    assert xe is not None and C.check_positive_null_vector(B, xe)


def test_verifier_certifies_without_its_float_lps(monkeypatch):
    """Every failure set gets an exact certificate even when each float LP fails."""
    monkeypatch.setattr(C, "lp_positive_null", lambda Bf: None)
    import scipy.optimize

    class _Failed:
        status = 2
    monkeypatch.setattr(scipy.optimize, "linprog", lambda *a, **k: _Failed())
    B = [[1, 1, "3/2", "-7/5", -2], [-1, 1, 1, -1, -1]]          # the paper's Fig. 2: 1-fault tolerant
    v = K.verify_fault_tolerance(B, 1)
    assert v.ok, v.problems
    assert not K.verify_fault_tolerance(B, 2).ok
    assert not K.verify_fault_tolerance(B, 0).ok                   # over-claims and under-claims fail


def test_alternating_start_that_had_no_witness():
    ST = pytest.importorskip("synth.realise.structured")
    B = np.asarray(ST.alternating_starts(5, 9, 1, np.random.default_rng(10000001))[0]).tolist()
    Bx = [[X.to_fraction(v) for v in r] for r in B]
    level = fault_tolerance_from_signs(_signs(Bx), 5, 9)            # exact, independent of the verifier
    v = K.verify_fault_tolerance(B, level)
    assert v.ok, v.problems


# ------------------------------------------------------------------ what the verifier says (mutation survivors)

FIG2 = [[1, 1, "3/2", "-7/5", -2], [-1, 1, 1, -1, -1]]        # 1-fault tolerant; fatal pairs {1,3},{1,4},{2,3},{2,5},{4,5}


def test_over_claim_names_the_size_with_no_fatal_set():
    v = K.verify_fault_tolerance(FIG2, 0)          # under-claim: no single failure is fatal
    assert not v.ok
    assert v.problems == ("no failure set of size 1 is fatal: tolerance is higher than claimed",)


def test_failed_claim_names_the_failure_set_one_based():
    v = K.verify_fault_tolerance(FIG2, 2)          # over-claim: breaking tendons 1 and 3 (1-based) is fatal
    assert not v.ok and len(v.problems) == 1
    assert v.problems[0].startswith("after breaking [1, 3] not controllable (witness (")
    w = v.problems[0].split("witness (")[1].rstrip(")").split(", ")
    B = [[X.to_fraction(x) for x in r] for r in FIG2]
    keep = [1, 3, 4]                               # tendons 2, 4, 5 survive
    assert C.check_witness([[r[j] for j in keep] for r in B], [Fraction(t) for t in w])


def test_fatal_set_message_names_the_set_and_an_exact_witness():
    v = K.verify_fault_tolerance(FIG2, 1, [(0, 2)])
    assert v.ok
    assert v.checked[0] == "all 5 failure sets of size 1 keep an exact positive null vector"
    assert v.checked[1].startswith("breaking [1, 3] is fatal: exact witness (")


def test_a_claim_of_m_minus_n_is_refused_and_nothing_else_is_shown():
    # n columns never positively span Rⁿ, so the level is at most m − n − 1: a claim of m − n
    # fails on its first failure set, and no fatal set of size m − n + 1 is looked for
    tri = [[1, -1, 0], [0, 1, -1]]                 # columns (1,0), (−1,1), (0,−1): 0-fault tolerant
    v = K.verify_fault_tolerance(tri, 0)
    assert v.ok and len(v.checked) == 2 and v.checked[1].startswith("breaking [")
    over = K.verify_fault_tolerance(tri, 1)
    assert not over.ok and over.checked == ()
    assert over.problems[0].startswith("after breaking [1] not controllable")
    line = [[1, -1, 1, -1]]                        # n = 1: level min(#+, #−) − 1 = 1, m − n = 3
    assert K.verify_fault_tolerance(line, 1).ok
    assert not K.verify_fault_tolerance(line, 3).ok and K.verify_fault_tolerance(line, 3).checked == ()


def test_exact_lps_refuse_beyond_their_column_cap():
    cap = C.MAX_EXACT_LP_COLUMNS
    row = [Fraction(1)] * (cap - 1) + [Fraction(-1)]            # controllable (n = 1, both signs)
    assert C.exact_positive_null([row]) is not None
    assert C.exact_witness_by_lp([[Fraction(1)] * cap]) is not None         # all +: witness −1
    assert C.exact_positive_null([row + [Fraction(1)]]) is None              # cap + 1 columns: not attempted
    assert C.exact_witness_by_lp([[Fraction(1)] * (cap + 1)]) is None
