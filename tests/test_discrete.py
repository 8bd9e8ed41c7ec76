"""Buildable pulley sizes: the vectorised evaluator against capacity_profile, the exhaustive oracle
against brute force, the local search against the oracle, exact verification, and the CLI."""
import json
from fractions import Fraction
from itertools import product
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth import load_design
from synth.analysis.capacity import capacity_profile
from synth.cli.main import main
from synth.errors import InputError
from synth.pipeline.solve import solve
from synth.realise import discrete as D
from synth.verify.checks import verify_fault_tolerance


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_batch_capacity_agrees_with_capacity_profile(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 4))
    m = int(rng.integers(n + 1, n + 5))
    f = int(rng.integers(0, min(2, m - n) + 1))
    tmin = float(rng.choice([0.0, 0.1]))
    Bs = rng.choice([-1, -0.5, 0, 0.5, 1], size=(30, n, m))
    got = D.batch_capacity(Bs, f, tmin, 1.0)
    want = np.array([capacity_profile(B, tmin, 1.0, f).fault_tolerant_capacity for B in Bs])
    # equal where it matters (positive: f-fault tolerant); never positive where the reference is not
    pos = want > 0
    assert np.allclose(got[pos], want[pos], rtol=1e-9, atol=1e-12)
    assert np.all(got[~pos] <= 1e-12)


def test_exhaustive_multisets_equal_brute_force_over_every_matrix():
    # (2, 4, 0) with sizes {1}: all 3^8 matrices by capacity_profile vs the multiset oracle
    cat = D.radii_catalogue("1")
    vals = [-1.0, 0.0, 1.0]
    best = -np.inf
    for e in product(vals, repeat=8):
        B = np.array(e).reshape(2, 4)
        best = max(best, capacity_profile(B, 0.0, 1.0, 0).fault_tolerant_capacity)
    ex = D.exhaustive(2, 4, 0, cat)
    assert ex.fault_tolerant_capacity == pytest.approx(best, rel=1e-12)
    assert D.exhaustive_size(2, 4, cat) == 330          # C(8 + 4 − 1, 4) multisets of 8 nonzero columns


def test_no_design_with_unit_sizes_is_a_status_not_a_crash():
    # every 2 × 5 matrix over {−1, 0, 1} loses controllability after some break (the oracle agrees)
    r = solve(2, 5, faults=1)
    cat = D.radii_catalogue("1")
    d = D.discretise(r.matrix, 1, cat)
    ex = D.exhaustive(2, 5, 1, cat)
    assert ex.fault_tolerant_capacity <= 0 and ex.fault_tolerance < 1
    assert not d.ok and d.fault_tolerance < 1 and d.verified
    assert "no 1-fault-tolerant design found" in D.discrete_text(d)


@pytest.mark.parametrize("radii", ["0.5,1", "1/3,1"])
def test_local_search_reaches_the_exhaustive_optimum_at_2_5_1(radii):
    r = solve(2, 5, faults=1)
    cat = D.radii_catalogue(radii)
    d = D.discretise(r.matrix, 1, cat, continuous_capacity=r.fault_tolerant_capacity)
    ex = D.exhaustive(2, 5, 1, cat)
    assert d.ok and ex.ok
    assert d.fault_tolerant_capacity == pytest.approx(ex.fault_tolerant_capacity, rel=1e-12)
    assert d.given_up == pytest.approx(r.fault_tolerant_capacity - d.fault_tolerant_capacity)


def test_result_is_verified_exactly_and_inside_the_catalogue():
    r = solve(3, 7, faults=1)
    cat = D.grid_catalogue("0.25", 1.0)
    d = D.discretise(r.matrix, 1, cat, continuous_capacity=r.fault_tolerant_capacity)
    assert d.ok and d.fault_tolerance >= 1
    assert all(q == 0 or (abs(q) % Fraction(1, 4) == 0 and abs(q) <= 1) for row in d.matrix for q in row)
    assert verify_fault_tolerance([list(x) for x in d.matrix], d.fault_tolerance).ok      # independent
    Bf = np.array(d.matrix, dtype=float)
    assert capacity_profile(Bf, 0.0, 1.0, 1).fault_tolerant_capacity == pytest.approx(d.fault_tolerant_capacity)
    # the rounded start is never better than the searched result
    start = D._starts(np.array(r.matrix, dtype=float), np.array([float(v) for v in cat.values()]))[0]
    rounded = np.array([float(v) for v in cat.values()])[start]
    assert D.batch_capacity([rounded], 1)[0] <= d.fault_tolerant_capacity + 1e-12


def test_the_exact_check_catches_a_wrong_result():
    cat = D.radii_catalogue("0.5,1")
    good = D._verified(((1, -1, Fraction(1, 2)),), cat, 0, 0.0, 1.0, None, 0, 0.0, "x")
    assert good.verified and good.fault_tolerance == 0
    outside = D._verified(((1, -1, Fraction(3, 4)),), cat, 0, 0.0, 1.0, None, 0, 0.0, "x")
    assert not outside.verified                         # 3/4 is not a catalogue size
    weak = D._verified(((1, 1, 1),), cat, 0, 0.0, 1.0, None, 0, 0.0, "x")
    assert not weak.ok                                  # not controllable: level −1 < 0


def test_catalogue_parsing_and_guards():
    assert D.radii_catalogue("1, 0.5,0.5").sizes == (Fraction(1, 2), Fraction(1))
    assert D.grid_catalogue("0.25", 1.0).sizes == tuple(Fraction(k, 4) for k in range(1, 5))
    assert D.grid_catalogue("0.1", 0.35).sizes == tuple(Fraction(k, 10) for k in range(1, 4))
    for bad in ("0,1", "a", "", "1,,2", "-1"):
        with pytest.raises(InputError, match="--radii"):
            D.radii_catalogue(bad)
    with pytest.raises(InputError, match="--radius-max"):
        D.radii_catalogue("2", radius_max=1.0)
    with pytest.raises(InputError, match="--grid"):
        D.grid_catalogue("0", 1.0)
    with pytest.raises(InputError, match="coarser"):
        D.grid_catalogue("0.001", 1.0)
    with pytest.raises(InputError, match="exhaustive"):
        D.exhaustive(4, 8, 1, D.grid_catalogue("0.25", 1.0))
    with pytest.raises(InputError, match="smaller designs"):
        D.discretise(np.ones((6, 20)), 2, D.radii_catalogue("1"))
    ev = D._Evaluator(5, 14, 1, 0.0, 1.0)                   # the batch shrinks with the hyperplane count
    assert 1 <= ev.batch < D.BATCH and ev.batch * len(ev.hyper) * (5 + 14 + 4) <= D.BATCH_FLOATS


def test_time_limit_returns_a_verified_result():
    r = solve(3, 7, faults=1)
    d = D.discretise(r.matrix, 1, D.grid_catalogue("0.25", 1.0), time_limit=1e-4)
    assert d.stopped == "time limit" and d.verified      # what was found by then, checked exactly


def test_cli_solve_grid_writes_a_buildable_design(tmp_path, capsys):
    out = tmp_path / "d.toml"
    assert main(["solve", "--dof", "2", "--tendons", "5", "--grid", "0.25", "-o", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "buildable sizes" in text and "given up" in text and "radius tolerance" in text
    d = load_design(out)
    assert all(q % Fraction(1, 4) == 0 for row in d.matrix for q in row)
    assert main(["check", str(out), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["fault_tolerance"] >= 1
    assert main(["solve", "--dof", "2", "--tendons", "5", "--radii", "0.5,1", "--json", "--quiet"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["discrete"]["verified"] and js["discrete"]["capacity_given_up"] >= -1e-12
    assert set(js["discrete"]["sizes"]) == {"1/2", "1"}


def test_cli_solve_tolerance_and_bad_flags(tmp_path, capsys):
    assert main(["solve", "--dof", "2", "--tendons", "5", "--tolerance", "0.01", "--json", "--quiet"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert Fraction(js["radius_tolerance"]["epsilon_exact"]) > Fraction(1, 100) and js["ok"]
    out = tmp_path / "x.toml"
    # an unreachable tolerance: exit 1, said so, nothing written
    assert main(["solve", "--dof", "2", "--tendons", "5", "--tolerance", "5", "-o", str(out), "--quiet",
                 "--time-limit", "60"]) == 1
    cap = capsys.readouterr()
    assert "not met" in cap.out and not out.exists()
    for argv, word in ((["--radii", "2"], "--radius-max"), (["--grid", "0"], "--grid"),
                       (["--tolerance", "-1"], "--tolerance")):
        assert main(["solve", "--dof", "2", "--tendons", "5", "-o", str(out), "--quiet", *argv]) == 2
        err = capsys.readouterr().err
        assert word in err and "Traceback" not in err and not out.exists()
    with pytest.raises(SystemExit) as e:                 # argparse: the two catalogues exclude each other
        main(["solve", "--dof", "2", "--tendons", "5", "--radii", "1", "--grid", "1"])
    assert e.value.code == 2 and "not allowed with" in capsys.readouterr().err


def test_exhaustive_with_signs_fixed_equals_brute_force():
    B0 = [[1, -0.3, 0, -2], [-1, 0.7, 1, 0]]
    cat = D.radii_catalogue("0.5,1")
    best = -np.inf
    for mags in product([0.5, 1.0], repeat=6):
        B = np.zeros((2, 4))
        it = iter(mags)
        for i in range(2):
            for j in range(4):
                if B0[i][j]:
                    B[i, j] = np.sign(B0[i][j]) * next(it)
        best = max(best, capacity_profile(B, 0.0, 1.0, 0).fault_tolerant_capacity)
    r = D.exhaustive_signs(B0, 0, cat)
    assert D.exhaustive_signs_size(B0, cat) == 64
    assert r.fault_tolerant_capacity == pytest.approx(best, rel=1e-12)
    assert all((q == 0) == (x == 0) and (q > 0) == (x > 0) for rq, rx in zip(r.matrix, B0) for q, x in zip(rq, rx))
    # the full oracle can only do better (it may leave the pattern)
    assert D.exhaustive(2, 4, 0, cat).fault_tolerant_capacity >= r.fault_tolerant_capacity - 1e-12
