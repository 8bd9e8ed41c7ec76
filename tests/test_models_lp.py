"""The LP/MILP method agrees with the exact hyperplane test wherever both run.

Random integer matrices (many degenerate: zero columns, repeated and opposite
columns, rank deficiency) and structured ones (antagonistic pairs, the
paper's designs); every certificate the LP method prints is re-checked
exactly here, independently of the method's own checks.
"""
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth import load_design
from synth.analysis.analyse import analyse
from synth.analysis.capacity import capacity_profile
from synth.analysis.lp import analyse_lp, joint_ranges, lp_per_failure_set
from synth.problem.design import as_exact_matrix
from synth.verify.certificates import check_positive_null_vector, check_witness

ROOT = Path(__file__).parent.parent


@st.composite
def matrices(draw):
    n = draw(st.integers(1, 4))
    m = draw(st.integers(n + 1, n + 5))
    vals = draw(st.lists(st.integers(-3, 3), min_size=n * m, max_size=n * m))
    return np.array(vals, dtype=float).reshape(n, m)


def _agree(B, climb=None):
    a = analyse(B)
    r = analyse_lp(B, ranges=False) if climb is None else analyse_lp(B, ranges=False, climb=climb)
    Bx = [list(row) for row in as_exact_matrix(B)]
    assert (r.controllable, r.fault_tolerance, r.rank) == (a.controllable, a.fault_tolerance, a.rank)
    if r.controllable:
        assert check_positive_null_vector(Bx, list(r.positive_null_vector))
        F = r.smallest_fatal
        assert len(F) == min(len(S) for S in a.fatal_failures)
        keep = [j for j in range(B.shape[1]) if j not in F]
        assert check_witness([[row[j] for j in keep] for row in Bx], list(r.fatal_witness))
        # the set really is one of the exact test's minimal fatal sets (every smallest one is minimal)
        exact_all = analyse(B, all_fatal=True, fatal_limit=10**6).fatal_failures
        assert tuple(F) in {tuple(S) for S in exact_all}
    else:
        assert check_witness(Bx, list(r.witness))
    return r


@settings(max_examples=60, deadline=None)
@given(matrices())
def test_lp_and_exact_agree_on_random_matrices(B):
    _agree(B)
    _agree(B, climb=0)          # the MILP alone (no sets tried first)


@pytest.mark.parametrize("name", ["fig2", "fig4", "fig6", "paper_3dof", "nplus1_3dof", "antagonistic_3dof",
                                  "compass_2dof", "rank_deficient", "unidirectional"])
def test_lp_and_exact_agree_on_the_problem_files(name):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    _agree(d.as_array())
    _agree(d.as_array(), climb=0)


def test_antagonistic_pairs_are_level_0_and_a_pair_member_is_fatal():
    B = np.hstack([np.eye(4), -np.eye(4)])
    r = _agree(B)
    assert r.fault_tolerance == 0 and len(r.smallest_fatal) == 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lp_level_matches_one_lp_per_failure_set_beyond_the_exact_sizes(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(9, 16))
    B = np.round(A - A.mean(axis=1, keepdims=True), 3)
    level, _, _ = lp_per_failure_set(B)
    for climb in (0, 1000):
        r = analyse_lp(B, ranges=False, climb=climb)
        assert r.fault_tolerance == level
        assert r.lower_bound in ("exact", "trivial")


def _brute_range(B, i, sgn, t_min, t_max, broken=()):
    from scipy.optimize import linprog
    n, m = B.shape
    alive = [j for j in range(m) if j not in broken]
    A = np.hstack([B[:, alive], -np.eye(n)[:, [i]]])
    c = np.zeros(len(alive) + 1)
    c[-1] = -sgn
    res = linprog(c, A_eq=A, b_eq=np.zeros(n), bounds=[(t_min, t_max)] * len(alive) + [(None, None)])
    return res.x[-1] if res.status == 0 else float("nan")


@pytest.mark.parametrize("t_min", [0.0, 0.1])
def test_joint_ranges_against_one_lp_per_failure(t_min):
    B = load_design(ROOT / "problems" / "paper_3dof.toml").as_array()
    jr = joint_ranges(B, t_min, 1.0)
    for i, r in enumerate(jr):
        assert r.positive == pytest.approx(_brute_range(B, i, 1, t_min, 1.0), abs=1e-7)
        assert r.negative == pytest.approx(_brute_range(B, i, -1, t_min, 1.0), abs=1e-7)
        pa = [_brute_range(B, i, 1, t_min, 1.0, (f,)) for f in range(7)]
        na = [_brute_range(B, i, -1, t_min, 1.0, (f,)) for f in range(7)]
        # a failure after which zero torque cannot be held (t_min > 0) is the worst: NaN
        pos_after = float("nan") if np.isnan(pa).any() else min(pa)
        neg_after = float("nan") if np.isnan(na).any() else max(na)
        assert r.positive_after == pytest.approx(pos_after, abs=1e-7, nan_ok=True)
        assert r.negative_after == pytest.approx(neg_after, abs=1e-7, nan_ok=True)
    # a ball of the capacity radius fits in every joint's range (radius ≤ |range| along each axis)
    rad = capacity_profile(B, t_min, 1.0, 1).capacity_radius
    assert all(r.positive >= rad - 1e-9 and -r.negative >= rad - 1e-9 for r in jr if rad > 0)
    _ = combinations


def test_lower_side_beyond_the_limit_rests_on_the_milp_and_the_time_limit_is_honoured():
    B = load_design(ROOT / "problems" / "paper_3dof.toml").as_array()      # level 1: lower side = 7 LPs
    r = analyse_lp(B, ranges=False)               # the climb: 7 single failures survive, a pair is fatal
    assert (r.fault_tolerance, r.lower_bound, r.complete) == (1, "exact", True) and r.lower_sets >= 8
    r = analyse_lp(B, ranges=False, climb=0)      # the MILP, then the 7 single failures
    assert (r.fault_tolerance, r.lower_bound, r.lower_sets, r.complete) == (1, "exact", 7, True)
    r = analyse_lp(B, ranges=False, climb=0, lower_limit=6)
    assert (r.fault_tolerance, r.lower_bound) == (1, "milp")
    r = analyse_lp(B, ranges=False, climb=0, time_limit=1e-9)
    assert r.lower_bound == "milp" and not r.complete and r.fault_tolerance == 1


def test_cli_method_lp_on_a_design_file(capsys):
    import json

    from synth.cli.main import main
    path = str(ROOT / "problems" / "paper_3dof.toml")
    assert main(["check", path, "--method", "lp", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    a = analyse(load_design(path))
    assert out["method"] == "lp" and out["fault_tolerance"] == a.fault_tolerance == 1
    assert out["fatal_failures"][0] in [[j + 1 for j in S] for S in a.fatal_failures]
    assert len(out["joint_ranges"]) == 3
    assert main(["check", path, "--method", "lp"]) == 0
    text = capsys.readouterr().out
    assert "LP/MILP" in text and "smallest fatal" in text and "joint torques" in text


def test_lp_method_size_guard():
    from synth.errors import InputError
    with pytest.raises(InputError, match="more than the LP method takes"):
        analyse_lp(np.ones((101, 200)))
