"""Tension distribution: limits and torque hold, impossibility is proved, an LP agrees."""
import json
import re
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from synth import InputError, Limits, load_design
from synth.analysis.tensions import distribute, witness_gap_exact
from synth.cli.main import main

ROOT = Path(__file__).parent.parent
FIG2 = load_design(ROOT / "problems" / "fig2.toml")
P3 = load_design(ROOT / "problems" / "paper_3dof.toml")


def assert_valid(B, tau, r, broken, lo, hi, tol=1e-7):
    """The mathematics of a feasible answer, checked from scratch."""
    B = np.asarray(B, dtype=float)
    x = np.asarray(r.tensions)
    assert x.shape == (B.shape[1],)
    for j in range(B.shape[1]):
        if j in broken:
            assert x[j] == 0.0
        else:
            assert lo <= x[j] <= hi
    assert np.abs(B @ x - np.asarray(tau)).max() <= tol
    assert r.residual == pytest.approx(np.abs(B @ x - np.asarray(tau)).max(), abs=1e-15)


def independent_feasible(B, tau, broken, lo, hi) -> bool:
    """Plain feasibility LP (no objective), nothing shared with synth.tensions."""
    B = np.asarray(B, dtype=float)
    alive = [j for j in range(B.shape[1]) if j not in broken]
    res = linprog(np.zeros(len(alive)), A_eq=B[:, alive], b_eq=tau, bounds=[(lo, hi)] * len(alive),
                  method="highs-ipm")
    assert res.status in (0, 2), res.message
    return res.status == 0


def brute_distance(B, tau, broken, lo, hi):
    """min ‖B'ξ − τ‖₁ over the box, by an independent LP (for borderline cases)."""
    B = np.asarray(B, dtype=float)
    alive = [j for j in range(B.shape[1]) if j not in broken]
    n, k = B.shape[0], len(alive)
    # variables ξ (k), p (n), q (n): B'ξ + p − q = τ
    c = np.concatenate([np.zeros(k), np.ones(2 * n)])
    A = np.hstack([B[:, alive], np.eye(n), -np.eye(n)])
    res = linprog(c, A_eq=A, b_eq=tau, bounds=[(lo, hi)] * k + [(0, None)] * (2 * n), method="highs")
    return res.fun


@pytest.mark.parametrize("mode", ["norm", "peak"])
@pytest.mark.parametrize("broken", [(), (0,), (1,), (2,), (3,), (4,)])
def test_fig2_every_single_break_produces_small_torques(mode, broken):
    # Fig. 2 is 1-fault tolerant, so small torques in every direction survive any one break
    B = FIG2.as_array()
    for ang in np.linspace(0, 2 * np.pi, 12, endpoint=False):
        tau = 0.05 * np.array([np.cos(ang), np.sin(ang)])
        r = distribute(FIG2, tau, broken=broken, mode=mode)
        assert r.feasible, (broken, tau, r.message)
        assert_valid(B, tau, r, broken, 0.0, 1.0)


def test_peak_is_no_larger_than_norm_peak_and_norm_is_no_larger_than_peak_norm():
    B = P3.as_array()
    tau = np.array([0.1, -0.2, 0.15])
    rn = distribute(P3, tau, broken=[3], mode="norm")
    rp = distribute(P3, tau, broken=[3], mode="peak")
    assert rn.feasible and rp.feasible
    assert_valid(B, tau, rn, (3,), 0, 1)
    assert_valid(B, tau, rp, (3,), 0, 1)
    assert rp.peak <= rn.peak + 1e-7           # each is optimal for its own objective
    assert rn.norm <= rp.norm + 1e-7


def test_min_norm_matches_pseudo_inverse_when_limits_inactive():
    # with wide limits and a torque reachable by B⁺τ + positive null-space shift, the QP with
    # only the lower bound active somewhere cannot beat the unconstrained optimum B⁺τ in norm
    B = np.array([[1.0, -1.0, 0.5], [0.0, 1.0, -1.0]])
    tau = np.array([0.3, 0.1])
    lim = Limits(tension_min=0.0, tension_max=100.0)
    r = distribute(B, tau, limits=lim)
    x_pinv = np.linalg.pinv(B) @ tau
    assert r.feasible
    assert r.norm >= np.linalg.norm(x_pinv) - 1e-9
    if (x_pinv >= 0).all():
        assert np.allclose(r.tensions, x_pinv, atol=1e-6)


def test_tension_min_is_respected_and_broken_carry_zero():
    lim = Limits(tension_min=0.2, tension_max=2.0)
    r = distribute(FIG2, [0.3, 0.1], broken=[4], limits=lim)
    assert r.feasible
    assert_valid(FIG2.as_array(), [0.3, 0.1], r, (4,), 0.2, 2.0)
    assert r.tensions[4] == 0.0
    assert min(r.tensions[:4]) >= 0.2


@pytest.mark.parametrize("tau,broken", [([3.0, 0.0], (2, 4)), ([10.0, 10.0], ()), ([0.1, -0.2], (0,)),
                                        ([-5.0, 1.0], (1,))])
def test_impossible_torques_come_with_an_exactly_verified_witness(tau, broken):
    r = distribute(FIG2, tau, broken=broken, mode="norm")
    assert not r.feasible
    assert r.witness_verified and r.witness is not None and r.witness_gap > 0
    B = FIG2.as_array()
    alive = [j for j in range(5) if j not in broken]
    d = np.asarray(r.witness)
    assert np.linalg.norm(d) == pytest.approx(1.0)
    # the separating inequality, recomputed independently in floating point
    h = sum(max(0.0 * d @ B[:, j], 1.0 * d @ B[:, j]) for j in alive)
    assert d @ np.asarray(tau) - h == pytest.approx(r.witness_gap, rel=1e-6, abs=1e-9)
    assert d @ np.asarray(tau) > h
    # and no tensions exist: an independent LP agrees
    assert not independent_feasible(B, tau, broken, 0.0, 1.0)
    # the gap is a lower bound on the distance (ℓ2 ≥ ℓ1/√n... use ℓ1 ≥ ℓ2 ≥ gap)
    assert brute_distance(B, tau, broken, 0.0, 1.0) >= r.witness_gap - 1e-9


def test_witness_check_rejects_a_wrong_direction():
    # d pointing into the producible set must not verify
    B = FIG2.exact()
    d = [Fraction(1), Fraction(0)]
    assert witness_gap_exact(B, range(5), [0.5, 0.0], d, 0.0, 1.0) < 0
    assert witness_gap_exact(B, [1, 2], [3.0, 0.0], d, 0.0, 1.0) > 0   # only tendons 2, 3: x-reach 2.5


def test_torque_on_the_boundary_is_feasible():
    # with only tendons 2 and 3 of Fig. 2 at tension 1 the torque is exactly (2.5, 2)
    r = distribute(FIG2, [2.5, 2.0], broken=[0, 3, 4], mode="peak")
    assert r.feasible
    assert np.allclose(r.tensions, [0, 1, 1, 0, 0], atol=1e-7)


def test_random_cases_agree_with_an_independent_lp():
    rng = np.random.default_rng(1234)
    agree = n_feas = n_inf = 0
    for _ in range(120):
        n = int(rng.integers(1, 4))
        m = int(rng.integers(n + 1, n + 5))
        B = np.round(rng.normal(size=(n, m)), 2)
        lo = float(rng.choice([0.0, 0.1]))
        hi = float(rng.choice([1.0, 2.0]))
        k = int(rng.integers(0, 3))
        broken = tuple(sorted(rng.choice(m, size=min(k, m - 1), replace=False).tolist()))
        tau = np.round(rng.normal(scale=1.0, size=n), 3)
        mode = "norm" if rng.random() < 0.5 else "peak"
        r = distribute(B.tolist(), tau, broken=broken, limits=Limits(lo, hi), mode=mode)
        ref = independent_feasible(B, tau, broken, lo, hi)
        if r.feasible != ref:
            # only tolerable on the edge of the producible set
            assert brute_distance(B, tau, broken, lo, hi) < 1e-6, (B, tau, broken, lo, hi, r)
            continue
        agree += 1
        if r.feasible:
            n_feas += 1
            assert_valid(B, tau, r, broken, lo, hi)
        else:
            n_inf += 1
            assert r.witness_verified and r.witness_gap > 0
    assert agree >= 115
    assert n_feas >= 10 and n_inf >= 10          # both sides were really exercised


@pytest.mark.parametrize("kwargs,match", [
    (dict(tau=[0.1]), "expected 2 numbers"),
    (dict(tau=[0.1, float("nan")]), "finite"),
    (dict(tau=[0.1, 0.2], broken=[5]), "out of range"),
    (dict(tau=[0.1, 0.2], broken=[1, 1]), "twice"),
    (dict(tau=[0.1, 0.2], mode="max"), "mode"),
    (dict(tau=[0.1, 0.2], limits=Limits(1.0, 0.5)), "tension_max"),
])
def test_bad_input_is_an_input_error(kwargs, match):
    with pytest.raises(InputError, match=match):
        distribute(FIG2, **kwargs)


def test_cli_text_json_and_errors(capsys):
    path = str(ROOT / "problems" / "fig2.toml")
    assert main(["tensions", path, "--torque", "0.1,-0.2", "--broken", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] and out["broken"] == [3] and out["tensions"][2] == 0.0
    x = np.array(out["tensions"])
    assert np.abs(FIG2.as_array() @ x - [0.1, -0.2]).max() == pytest.approx(out["residual"], abs=1e-15)
    assert out["residual"] < 1e-7

    assert main(["tensions", path, "--torque", "-0.1,0.2", "--json"]) == 0     # negative first component
    assert json.loads(capsys.readouterr().out)["torque"] == [-0.1, 0.2]

    assert main(["tensions", path, "--torque=3,0", "--broken", "3,5", "--peak"]) == 0
    text = capsys.readouterr().out
    assert "IMPOSSIBLE" in text and "witness" in text and "checked exactly" in text

    for argv, msg in [(["--torque", "0.1"], "2 joints"), (["--torque", "0.1,nan"], "finite"),
                      (["--torque", "0.1,0.2", "--broken", "6"], "out of range"),
                      (["--torque", "0.1,x"], "not a number"),
                      (["--torque", "0.1,0.2", "--tension-min", "2"], "tension_max")]:
        assert main(["tensions", path] + argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and msg in err, err

    assert main(["tensions", "--matrix", "1 -1 0; 0 1 -1", "--torque", "1,1"]) == 0
    assert "IMPOSSIBLE" in capsys.readouterr().out   # (1,1) needs ξ1 = 2 + ξ3 > 1 = tension max


def test_cli_matrix_not_controllable_witness(capsys):
    # columns (1,0), (-1,1), (0,-1) positively span R², so (1,1) is feasible with big enough limits
    assert main(["tensions", "--matrix", "1 -1 0; 0 1 -1", "--torque", "1,1", "--tension-max", "10",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"]
    # the unidirectional design cannot produce (-1, -1) at any tension
    path = str(ROOT / "problems" / "unidirectional.toml")
    assert main(["tensions", path, "--torque=-1,-1", "--tension-max", "1000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert not out["feasible"] and out["witness_verified"]
    d = np.array(out["witness"])
    assert (d @ np.array([[1, 1, 0], [0, 1, 1]]) <= 1e-12).all()   # dᵀb_j ≤ 0: a cone witness


def test_cli_each_break_table_agrees_with_single_calls(capsys):
    path = str(ROOT / "problems" / "fig2.toml")
    assert main(["tensions", path, "--torque", "0.3,0", "--each-break", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    res = out["results"]
    assert [r["broken"] for r in res] == [[]] + [[j] for j in range(1, 6)]
    for r in res:
        single = distribute(FIG2, [0.3, 0.0], broken=[j - 1 for j in r["broken"]])
        assert r["feasible"] == single.feasible
    assert [r["feasible"] for r in res] == [True, False, True, True, True, True]
    assert main(["tensions", path, "--torque", "0.3,0", "--each-break"]) == 0
    assert "produced after 4 of 5 single breaks" in capsys.readouterr().out
    assert main(["tensions", path, "--torque", "0.3,0", "--each-break", "--broken", "1"]) == 2


def test_text_report_numbers_broken_tendons_from_one():
    """The report says which tendons are cut in the CLI's 1-based numbering (the library's are 0-based)."""
    from synth.analysis.tensions import tensions_text

    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    r = distribute(B, [0.1, -0.2], broken=[2, 4])
    line = next(s for s in tensions_text(r).splitlines() if s.strip().startswith("broken"))
    assert line.split()[1:] == ["3,", "5"]
    assert r.tensions[2] == 0 and r.tensions[4] == 0              # and those tensions are zero
    line0 = next(s for s in tensions_text(distribute(B, [0.1, -0.2])).splitlines() if s.strip().startswith("broken"))
    assert line0.split()[1:] == ["none"]


@pytest.mark.parametrize("tau,got", [([0.1, 0.2, 0.3], "got 3"), ([[0.1, 0.2]], "got shape (1, 2)"),
                                     ([0.1], "got 1")])
def test_torque_of_the_wrong_size_says_what_it_got(tau, got):
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    with pytest.raises(InputError, match=r"torque: expected 2 numbers \(one per joint\), " + re.escape(got) + "$"):
        distribute(B, tau)
