"""Guards of every claim, tested on their failing side (issue 15).

Each test here makes a check *reject* something it must reject: an over-claimed
fault-tolerance level, a tampered fatal list, a wrong sign, a wrong tension
distribution, a float sign that is noise. Answers are recomputed independently
(exact Fractions written out here, scipy LPs), never hard-coded from synth.
"""
from __future__ import annotations

import math
import os
import stat
from fractions import Fraction as F
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from synth.analysis.capacity import capacity_profile
from synth.analysis.tensions import (
    distribute,
    produces,
    residual_exact,
    witness_gap_exact,
)
from synth.errors import InputError
from synth.problem.design import (
    Design,
    Limits,
    atomic_write_text,
    check_label,
    check_output_path,
    load_design,
    parse_matrix,
    read_text_file,
)
from synth.signs.exact import to_fraction
from synth.signs.combinatorics import minor_index
from synth.signs.minors import compute_minors
from synth.verify.certificates import (
    check_positive_null_vector,
    check_witness,
    column_scales,
    positive_null_vector,
)
from synth.verify.checks import (
    exact_minor_signs,
    exact_witness,
    verify_fault_tolerance,
    verify_signs,
)

ROOT = Path(__file__).parent.parent
FIG2 = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
FAST = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ------------------------------------------------------------------ independent references

def det_frac(M) -> F:
    """Laplace expansion in Fractions (independent of synth.signs.exact)."""
    n = len(M)
    if n == 1:
        return F(M[0][0])
    return sum(((-1) ** j * F(M[0][j]) * det_frac([r[:j] + r[j + 1:] for r in M[1:]]) for j in range(n)), F(0))


def lp_controllable(B: np.ndarray) -> bool:
    """Columns positively span Rⁿ: rank n and some ξ ≥ 1 with Bξ = 0 (scipy, nothing from synth)."""
    n, m = B.shape
    if m == 0 or np.linalg.matrix_rank(B) < n:
        return False
    r = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m, method="highs")
    return r.status == 0


def lp_level(B: np.ndarray) -> int:
    """Fault-tolerance level by brute force over failure sets (LP per set)."""
    n, m = B.shape
    level = -1
    for k in range(m - n + 1):
        if all(lp_controllable(np.delete(B, list(Fs), axis=1)) for Fs in combinations(range(m), k)):
            level = k
        else:
            break
    return level


small_ints = st.integers(-3, 3)


@st.composite
def int_matrices(draw, max_n=3, max_extra=3):
    n = draw(st.integers(1, max_n))
    m = draw(st.integers(n + 1, n + max_extra))
    return [[draw(small_ints) for _ in range(m)] for _ in range(n)]


# ------------------------------------------------------------------ verify: over-claims rejected

def test_verifier_rejects_overclaim_when_only_the_last_failure_set_is_fatal():
    # n = 1: tendon 3 is the only one pulling the negative way; breaking it (the *last*
    # 1-set in combinations order) is fatal, every other single break is not
    B = [[1, 1, -1]]
    assert lp_level(np.array(B, float)) == 0
    assert not verify_fault_tolerance(B, 1).ok
    assert verify_fault_tolerance(B, 0).ok
    # the mirror image: only the *first* failure set is fatal
    assert not verify_fault_tolerance([[-1, 1, 1]], 1).ok


def test_verifier_rejects_underclaim_and_tampered_fatal_lists():
    assert verify_fault_tolerance(FIG2, 1).ok
    assert not verify_fault_tolerance(FIG2, 0).ok           # some 1-set is not fatal: level is higher
    assert not verify_fault_tolerance(FIG2, 2).ok
    # fatal sets of Fig. 2 (0-based) are {0,2},{0,3},{1,2},{1,4},{3,4}; {0,1} is not fatal
    assert verify_fault_tolerance(FIG2, 1, fatal=[(0, 2)]).ok
    bad = verify_fault_tolerance(FIG2, 1, fatal=[(0, 1)])
    assert not bad.ok and "leaves the manipulator controllable" in bad.problems[0]
    wrong_size = verify_fault_tolerance(FIG2, 1, fatal=[(0, 2, 3)])
    assert not wrong_size.ok and "fatal set [1, 3, 4] does not have size 2" in wrong_size.problems[0]


def test_verifier_level_minus_one_needs_a_witness_of_the_whole_matrix():
    assert verify_fault_tolerance([[1, 1, 1]], -1).ok        # nothing pulls the negative way
    assert not verify_fault_tolerance([[1, -1, 1]], -1).ok   # controllable: −1 is an under-claim
    assert not verify_fault_tolerance([[1, 1, 1]], 0).ok


@FAST
@given(int_matrices())
def test_verifier_accepts_exactly_the_lp_level(B):
    level = lp_level(np.array(B, float))
    assert verify_fault_tolerance(B, level).ok
    n, m = len(B), len(B[0])
    for wrong in (level - 1, level + 1):
        if -1 <= wrong <= m - n:
            assert not verify_fault_tolerance(B, wrong).ok, (B, level, wrong)


def test_verify_signs_names_a_flipped_minor():
    signs = exact_minor_signs(FIG2)
    assert verify_signs(FIG2, signs).ok
    for S in list(signs)[:: 3]:
        tampered = dict(signs)
        tampered[S] = -tampered[S] if tampered[S] else 1
        v = verify_signs(FIG2, tampered)
        assert not v.ok and "D" + "".join(str(i + 1) for i in S) in v.problems[0]


@FAST
@given(int_matrices(max_n=3, max_extra=2))
def test_exact_minor_signs_match_laplace(B):
    got = exact_minor_signs(B)
    for S, s in got.items():
        d = det_frac([[B[i][j] for j in S] for i in range(len(B))])
        assert s == (d > 0) - (d < 0)


# ------------------------------------------------------------------ certificates

def test_certificate_checks_reject_every_defect():
    B = [[F(1), F(-1), F(0)], [F(0), F(1), F(-1)]]
    assert check_positive_null_vector(B, [F(1)] * 3)
    assert not check_positive_null_vector(B, [F(1), F(1), F(0)])        # not strictly positive
    assert not check_positive_null_vector(B, [F(2), F(1), F(1)])        # Bξ ≠ 0
    assert not check_positive_null_vector(B, [F(1)] * 2)                # wrong length
    assert not check_positive_null_vector(B, [F(-1)] * 3)
    W = [[F(1), F(0)], [F(0), F(1)]]
    assert check_witness(W, [F(-1), F(0)])
    assert not check_witness(W, [F(0), F(0)])                            # zero is no witness
    assert not check_witness(W, [F(1), F(0)])                            # dᵀb₁ > 0
    assert not check_witness(W, [F(-1)])                                 # wrong length
    assert not check_witness(W, [F(-1), F(1, 10**9)])                    # dᵀb₂ > 0 by a hair


@FAST
@given(int_matrices())
def test_certificates_agree_with_lp_and_check_exactly(B):
    Bq = [[F(x) for x in r] for r in B]
    ok = lp_controllable(np.array(B, float))
    xi = positive_null_vector(Bq) if np.linalg.matrix_rank(np.array(B, float)) == len(B) else None
    if ok:
        assert xi is not None and check_positive_null_vector(Bq, xi)
    else:
        assert xi is None
        w = exact_witness(Bq)
        assert w is not None and check_witness(Bq, w)


@pytest.mark.parametrize("B", ["1 -1e15 1e15", "1e-15 -1e15 1e15", "1 1e-15 -1e15; 1e15 -1 1e-15",
                               "1e15 -3e14 -7e14; 1e-15 2e-15 -3e-15"])
def test_certificates_at_the_extremes_of_the_entry_range(B):
    Bq = [list(r) for r in parse_matrix(B)]
    Bf = np.array([[float(x) for x in r] for r in Bq])
    D = np.array([float(d) for d in column_scales(Bq)])
    scaled = np.abs(Bf * D).max(axis=0)
    assert ((scaled > 0.5) & (scaled < 2)).all()
    xi = positive_null_vector(Bq)
    if xi is not None:
        assert check_positive_null_vector(Bq, xi)
    else:
        w = exact_witness(Bq)
        assert w is not None and check_witness(Bq, w)


# ------------------------------------------------------------------ minors: float signs trusted only when sure

def _inject_float_noise(monkeypatch, rel_noise):
    """Make every float minor off by ``rel_noise`` times its Hadamard bound (alternating sign).

    Whether a platform's LAPACK returns exactly 0.0 for a singular matrix depends on its BLAS
    kernel (OpenBLAS core type), so tests that need float noise make it themselves."""
    import synth.signs.minors as minors_mod

    true_minors = minors_mod.float_minors

    def noisy(Bf, sets):
        vals = np.array(true_minors(Bf, sets), dtype=float)
        had = minors_mod.hadamard_bounds(Bf, sets)
        flip = np.where(np.arange(len(vals)) % 2 == 0, 1.0, -1.0)
        return vals + flip * rel_noise * had

    monkeypatch.setattr(minors_mod, "float_minors", noisy)
    return noisy


@pytest.mark.parametrize("rel_noise", [1e-16, 1e-12])
def test_float_noise_is_not_taken_for_a_sign(monkeypatch, rel_noise):
    # the decimals 0.1 … 0.9 (as their exact binary values) make an exactly singular matrix
    B = [[to_fraction(x) for x in r] for r in ([0.1, 0.2, 0.3, 1], [0.4, 0.5, 0.6, 0], [0.7, 0.8, 0.9, -1])]
    assert det_frac([r[:3] for r in B]) == 0
    noisy = _inject_float_noise(monkeypatch, rel_noise)
    assert noisy(np.array([[float(x) for x in r] for r in B]), minor_index(3, 4).sets)[0] != 0
    mn = compute_minors(B)
    assert mn.sign_dict()["123"] == 0 and mn.values[0] == 0.0
    for S, s in exact_minor_signs(B).items():
        assert mn.signs[mn.index.position(S)] == s


@FAST
@given(int_matrices(max_n=3, max_extra=3), st.sampled_from([1e-15, 1e-7, 1.0, 1e7, 1e15]),
       st.integers(0, 3))
def test_minor_signs_exact_at_extreme_scales(B, scale, dup):
    # scaled entries, and a repeated (scaled) column that makes minors exactly zero
    Bq = [[F(x) * to_fraction(scale) for x in r] for r in B]
    if dup < len(Bq[0]) - 1:
        for r in Bq:
            r[dup + 1] = r[dup] * 3
    mn = compute_minors(Bq)
    for S, s in exact_minor_signs(Bq).items():
        assert int(mn.signs[mn.index.position(S)]) == s


# ------------------------------------------------------------------ capacity

def ball_radius_2d(B: np.ndarray, lo: float, hi: float, k: int = 20000) -> float:
    """Min over many unit directions of the support function (independent; ≥ the true radius)."""
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)
    U = np.stack([np.cos(a), np.sin(a)], axis=1)
    x = U @ B
    return float(np.maximum(hi * x, lo * x).sum(axis=1).min())


@pytest.mark.parametrize("lo,hi", [(0.0, 1.0), (0.1, 1.0), (0.0, 1e-300), (0.0, 1e300), (1e300, 1e308)])
def test_capacity_against_sampled_support_function(lo, hi):
    B = np.array(FIG2, float)
    r = capacity_profile(B, lo, hi, 0).capacity_radius
    ref = ball_radius_2d(B, lo / hi, 1.0) * hi
    assert math.isfinite(r) and r > 0
    assert ref >= r * (1 - 1e-12)            # sampled minimum never below the true one
    assert ref <= r * (1 + 1e-3)             # and close to it with 20 000 directions
    # exactly: in 2-D the facet normals are the columns turned by 90 degrees
    U = np.stack([-B[1], B[0]], axis=1) / np.linalg.norm(B, axis=0)[:, None]
    U = np.vstack([U, -U])
    x = U @ B
    facets = float(np.maximum(x, (lo / hi) * x).sum(axis=1).min()) * hi
    assert r == pytest.approx(facets, rel=1e-12)


def test_capacity_is_homogeneous_in_the_tension_scale():
    B = np.array(FIG2, float)
    base = capacity_profile(B, 0.0, 1.0, 1)
    for c in (1e-300, 1e-8, 1e8, 1e300):
        rep = capacity_profile(B, 0.0, c, 1)
        assert rep.capacity_radius == pytest.approx(c * base.capacity_radius, rel=1e-12)
        for Fs, v in base.per_failure.items():
            assert rep.per_failure[Fs] == pytest.approx(c * v, rel=1e-12, abs=1e-300 * c)


def test_capacity_overflow_is_an_input_error_not_inf():
    with pytest.raises(InputError):
        capacity_profile(np.array([[1e15, -1e15, 1e15]]), 0.0, 1e308, 0)


# ------------------------------------------------------------------ tensions: the exact acceptance test

def test_produces_rejects_a_relative_residual_above_the_tolerance():
    B = [[to_fraction(x) for x in r] for r in FIG2]
    tau = [0.1, -0.2]
    xi = distribute(FIG2, tau).tensions
    ok, r = produces(B, tau, xi, (), 0.0, 1.0)
    assert ok and r <= 1e-15
    # a relative error of 1e-7 (100 times the tolerance, a thousandth of a 1000x looser one)
    bad = list(xi)
    bad[0] *= 1 + 1e-7
    ok, r = produces(B, tau, bad, (), 0.0, 1.0)
    assert not ok and r > 0
    # ... and 1e-12 relative is accepted
    near = list(xi)
    near[0] *= 1 + 1e-12
    assert produces(B, tau, near, (), 0.0, 1.0)[0]


def test_produces_rejects_limits_and_broken_tendons():
    B = [[to_fraction(x) for x in r] for r in FIG2]
    tau = [0.1, -0.2]
    xi = list(distribute(FIG2, tau, broken=[2]).tensions)
    assert produces(B, tau, xi, (2,), 0.0, 1.0)[0]
    assert not produces(B, tau, xi, (2,), 0.0, 0.01)[0]            # above tension_max
    assert not produces(B, tau, xi, (2,), 0.2, 1.0)[0]             # below tension_min
    y = list(xi)
    y[2] = 1e-300
    assert not produces(B, tau, y, (2,), 0.0, 1.0)[0]              # a broken tendon carries tension


def test_residual_is_exact():
    B = [[F(1, 3), F(-1)], [F(1), F(1, 7)]]
    x = [0.1, 0.2]
    r, scale = residual_exact(B, [0.0, 0.0], x)
    e = [F(1, 3) * F(0.1) - F(0.2), F(0.1) + F(1, 7) * F(0.2)]
    assert r == max(abs(v) for v in e)
    assert scale == max(F(1, 3) * F(0.1) + F(0.2), F(0.1) + F(1, 7) * F(0.2))


@pytest.mark.parametrize("hi", [1.0, 5e6, 1e8, 1e20, 1e308])
@pytest.mark.parametrize("mode", ["norm", "peak"])
def test_huge_tension_limits_still_produce_the_torque(hi, mode):
    # issue 15: at tension_max 5e6 the old check passed tensions producing (0.15, -0.15)
    tau = np.array([0.1, -0.2])
    r = distribute(FIG2, tau, limits=Limits(0.0, hi), mode=mode)
    assert r.feasible
    x = [F(v) for v in r.tensions]
    for i, row in enumerate(FIG2):
        got = sum((to_fraction(b) * v for b, v in zip(row, x)), F(0))
        assert abs(got - F(float(tau[i]))) <= F(1, 10**9) * F(0.2)


def test_unreachable_torque_has_an_exact_witness_at_any_scale():
    for hi, tau in ((1.0, [10.0, 0.0]), (1.0, [1e300, 0.0]), (1e-300, [1e-290, 0.0])):
        r = distribute(FIG2, tau, limits=Limits(0.0, hi))
        assert not r.feasible and r.witness_verified
        B = [[to_fraction(x) for x in row] for row in FIG2]
        d = [F(v) for v in r.witness]
        assert witness_gap_exact(B, range(5), tau, d, 0.0, hi) > 0


# ------------------------------------------------------------------ realiser: the final exact sign check

def test_realiser_refuses_a_rounded_matrix_with_a_wrong_sign(monkeypatch):
    import importlib

    from synth.realise import realise
    from synth.status import Status

    api = importlib.import_module("synth.realise.api")   # synth.realise is also the function's name

    pattern = exact_minor_signs(FIG2)
    good = realise(pattern, 2, 5, starts=2, seed=0)
    assert good.status == Status.REALISED
    assert verify_signs([[x for x in r] for r in good.matrix], pattern).ok
    real_round = api.round_design

    def flipped(*a, **k):
        M = [list(r) for r in real_round(*a, **k)]
        M[0] = [-x for x in M[0]]               # negating a row flips every minor's sign
        return tuple(tuple(r) for r in M)

    monkeypatch.setattr(api, "round_design", flipped)
    bad = realise(pattern, 2, 5, starts=2, seed=0)
    assert bad.status != Status.REALISED and not bad.ok


# ------------------------------------------------------------------ files

def test_read_text_file_refuses_devices_directories_and_big_files(tmp_path):
    with pytest.raises(InputError, match="character device"):
        read_text_file("/dev/zero")
    with pytest.raises(InputError, match="directory"):
        read_text_file(tmp_path)
    with pytest.raises(InputError, match="no such file"):
        read_text_file(tmp_path / "missing.toml")
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 2000)
    with pytest.raises(InputError, match="at most 1,000 bytes"):
        read_text_file(big, max_bytes=1000)
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbfstructure_matrix = [[1, -1]]\n")
    assert load_design(bom).matrix == ((F(1), F(-1)),)
    one = tmp_path / "one.toml"
    one.write_text("structure_matrix = [[1]]\n")
    assert load_design(one).faults == 0                    # m = n: no tendon can be lost, so 0 by default


def test_one_joint_file_without_faults_works_like_the_matrix_flag(tmp_path):
    p = tmp_path / "one.toml"
    p.write_text("structure_matrix = [[1, -1]]\n")
    from synth.cli.main import main

    assert main(["check", str(p), "--faults", "0"]) == 0


def test_control_characters_in_names_are_refused(tmp_path):
    with pytest.raises(InputError):
        check_label("red\x1b[31m", "name")
    with pytest.raises(InputError):
        check_label("a\u202eb", "name")
    p = tmp_path / "c.toml"
    p.write_text('name = "x\\u0007y"\nstructure_matrix = [[1, -1]]\n')
    with pytest.raises(InputError, match="control character"):
        load_design(p)


def test_atomic_write_keeps_mode_writes_through_symlinks_and_refuses_devices(tmp_path):
    target = tmp_path / "real.toml"
    target.write_text("old\n")
    os.chmod(target, 0o640)
    link = tmp_path / "link.toml"
    link.symlink_to(target)
    atomic_write_text(link, "new\n", "design file")
    assert link.is_symlink() and target.read_text() == "new\n"
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640
    with pytest.raises(InputError, match="character device"):
        check_output_path("/dev/null", "design file")
    with pytest.raises(InputError, match="does not exist"):
        check_output_path(tmp_path / "nodir" / "x.toml", "design file")
    dangling = tmp_path / "dangling.toml"
    dangling.symlink_to(tmp_path / "nowhere.toml")
    with pytest.raises(InputError, match="does not exist"):
        check_output_path(dangling, "design file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling.toml", "link.toml", "real.toml"]


def test_a_failing_check_leaves_the_old_file_untouched(tmp_path):
    p = tmp_path / "model.xml"
    p.write_text("<old/>\n")

    def reject(tmp):
        assert tmp.read_text() == "<new/>\n"          # the check sees the complete new file
        raise InputError("MuJoCo rejects it")

    with pytest.raises(InputError, match="rejects"):
        atomic_write_text(p, "<new/>\n", "MJCF file", check=reject)
    assert p.read_text() == "<old/>\n"
    assert [q.name for q in tmp_path.iterdir()] == ["model.xml"]    # no temp file left


def test_entry_range_is_exact_and_huge_numbers_are_refused_quickly():
    assert parse_matrix("1e-15 -1e15 1")[0][0] == F(1, 10**15)
    for bad in ("1 1e-16 -1", "1 -1e309 1", "1 1e999999999 -1", "1 " + "9" * 5000 + " -1"):
        with pytest.raises(InputError):
            parse_matrix(bad)


def test_residual_tolerance_is_relative_at_tiny_scales():
    # the same relative error of 1e-7 must be refused when everything is a millionth as large
    # (a tolerance with an absolute floor would accept it)
    B = [[to_fraction(x) for x in r] for r in FIG2]
    tau = [1e-7, -2e-7]
    xi = distribute(FIG2, tau, limits=Limits(0.0, 1e-6)).tensions
    assert produces(B, tau, xi, (), 0.0, 1e-6)[0]
    bad = list(xi)
    bad[0] *= 1 + 1e-7
    assert not produces(B, tau, bad, (), 0.0, 1e-6)[0]


def test_impossible_answers_keep_broken_tendons_at_zero():
    r = distribute(FIG2, [10.0, 0.0], broken=[1, 3])
    assert not r.feasible and r.tensions[1] == 0.0 and r.tensions[3] == 0.0
    assert all(0.0 <= x <= 1.0 for x in r.tensions)


@pytest.mark.parametrize("n", [11, 14, 20])
def test_sign_threshold_is_highams_bound_for_large_n(n):
    from synth.signs.minors import sign_threshold

    eps = np.finfo(float).eps
    gamma = n * eps / (1 - n * eps)
    delta = gamma * n ** 1.5 * 2.0 ** (n - 1) + eps
    assert sign_threshold(n) == pytest.approx(2 * ((1 + delta) ** n - 1), rel=1e-9)


@pytest.mark.parametrize("rel_noise", [1e-16, 1e-13, 1e-11])
def test_float_noise_of_large_entries_is_not_taken_for_a_sign(monkeypatch, rel_noise):
    # an integer matrix with exact determinant 0 and a Hadamard bound near 1e22: the trust
    # threshold must scale *with* the Hadamard bound and send the noisy minors to exact
    rows = [[3, 6, 9, 1], [12, 15, 18, 0], [21, 24, 27, -1]]
    B = [[F(x) * 10**6 for x in r] for r in rows]
    assert det_frac([r[:3] for r in B]) == 0
    noisy = _inject_float_noise(monkeypatch, rel_noise)
    noisy_vals = noisy(np.array([[float(x) for x in r] for r in B]), minor_index(3, 4).sets)
    assert noisy_vals[0] != 0                  # the precondition: the singular minor looks nonzero
    mn = compute_minors(B)
    for S, s in exact_minor_signs(B).items():
        assert mn.signs[mn.index.position(S)] == s
    assert mn.signs[mn.index.position((0, 1, 2))] == 0


def test_exact_null_space_fallback():
    from synth.verify.certificates import _one_dimensional_null

    v = _one_dimensional_null([[F(2), F(-1), F(0)], [F(0), F(1), F(-3)]])    # null space spanned by (1, 2, 2/3)
    assert v is not None and all(x > 0 for x in v) and check_positive_null_vector(
        [[F(2), F(-1), F(0)], [F(0), F(1), F(-3)]], v)
    assert _one_dimensional_null([[F(1), F(1), F(0)], [F(0), F(1), F(1)]]) is None     # (1, -1, 1): mixed signs
    assert _one_dimensional_null([[F(1), F(-1), F(0), F(0)], [F(0), F(0), F(1), F(-1)]]) is None  # 2-dimensional


def test_certify_refuses_a_device_without_reading_it():
    """`synth certify /dev/zero` used to read until memory ran out; now one line, exit 2."""
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "synth.cli", "certify", "/dev/zero"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "not a regular file" in r.stderr


def test_a_tiny_grid_step_is_refused_in_one_short_line():
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "synth.cli", "solve", "--dof", "3", "--tendons", "7", "--grid", "1e-300"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and len(r.stderr) < 300


def test_certify_deeply_nested_json_is_one_line(tmp_path):
    """Found by the fuzz harness: '[[[[…' raised RecursionError (exit 3)."""
    import subprocess
    import sys
    p = tmp_path / "class-00001.json"
    p.write_text("[" * 100_000 + "]" * 100_000)
    r = subprocess.run([sys.executable, "-m", "synth.cli", "certify", str(p)], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "nested too deeply" in r.stderr


def test_sweep_range_too_long_is_refused_before_it_is_built():
    """Found by the fuzz harness: --tendons 2:99999999 built a 100-million-case list."""
    from synth.distributed.sweep import MAX_RANGE_VALUES, parse_values

    assert parse_values(f"1:{MAX_RANGE_VALUES}", "--tendons") == list(range(1, MAX_RANGE_VALUES + 1))
    with pytest.raises(InputError, match="at most"):
        parse_values(f"1:{MAX_RANGE_VALUES + 1}", "--tendons")
    with pytest.raises(InputError, match="--tendons"):
        parse_values("2:99999999", "--tendons")


def test_design_given_floats_is_read_exactly():
    """Design(matrix=floats) used to keep the floats: the 'exact' analysis then judged a witness
    with float round-off (2.8e-17 > 0) and raised. Floats are read as the decimals they print as."""
    d = Design(matrix=[[0.1, 0.2], [0.3, -0.7]])
    assert all(type(x) is F for r in d.matrix for x in r)
    assert d.matrix[0][0] == F(1, 10) and d.matrix[1][1] == F(-7, 10)
    with pytest.raises(InputError):
        Design(matrix=[[float("nan"), 1.0]])


def test_exact_det_of_small_and_empty_matrices():
    from synth.signs.exact import det

    assert det([]) == 1                               # the empty product
    assert det([[F(5)]]) == 5 and det([[F(-1, 3)]]) == F(-1, 3)
    assert det([[F(0), F(1)], [F(1), F(0)]]) == -1    # a row swap flips the sign
    assert det([[F(2), F(4)], [F(1), F(2)]]) == 0


def test_not_chirotope_message_names_a_violated_relation():
    """realise refuses a non-chirotope pattern before any numerics; the relation it names must
    really have three terms of one sign (recomputed here from the pattern)."""
    import re

    from synth import realise

    # n = 2: D12·D34 − D13·D24 + D14·D23 = 0; with these signs all three terms are +
    pat = {(0, 1): 1, (2, 3): 1, (0, 2): -1, (1, 3): 1, (0, 3): 1, (1, 2): 1}
    r = realise(pat, 2, 4)
    assert r.status == "not_chirotope" and r.matrix is None
    mm = re.search(r"\(a,b,c,d\)=\((\d+),(\d+),(\d+),(\d+)\)", r.message)
    assert mm, r.message
    a, b, c, d = (int(x) - 1 for x in mm.groups())
    s = lambda i, j: pat[tuple(sorted((i, j)))] * (1 if i < j else -1)  # noqa: E731
    terms = [s(a, b) * s(c, d), -s(a, c) * s(b, d), s(a, d) * s(b, c)]
    assert len(set(terms)) == 1, (r.message, terms)


@pytest.mark.parametrize("backend", ["sat", "z3"])
@pytest.mark.parametrize("lo,hi", [(0, 5), (2, 5), (0, 2), (2, 3), (3, 3), (4, 2), (6, 9)])
def test_backends_enumerate_exactly_the_cardinality_solutions(backend, lo, hi):
    """Each backend, blocking every model it returns, lists exactly the sign vectors with
    lo ≤ #true ≤ hi (and one clause), counted here by brute force: a cardinality bound the
    backend dropped, or a block that did not exclude its model, changes the count."""
    import itertools

    from synth.search.backends import make_backend
    from synth.search.encoding import Encoding

    k = 5
    enc = Encoding(variables=[(i,) for i in range(k)])
    enc.clauses.append([1, -2])                       # x1 or not x2
    enc.cards.append(([1, 2, 3, 4, 5], lo, hi))
    want = {x for x in itertools.product((1, -1), repeat=k)
            if (x[0] > 0 or x[1] < 0) and lo <= sum(v > 0 for v in x) <= hi}
    be = make_backend(enc, backend)
    got = []
    try:
        while (x := be.solve(None)) is not False:
            assert x is not None
            got.append(tuple(int(v) for v in x))
            be.block(x)
            assert len(got) <= 2 ** k
    finally:
        be.close()
    assert len(got) == len(set(got)) and set(got) == want


@pytest.mark.parametrize("content", [b"garbage\x00\xff", b"my notes\nlast line without a newline",
                                     b"\n", b'{"kind": "something else"}\n'])
@pytest.mark.parametrize("argv", [
    ["sweep", "--dof", "2", "--tendons", "4", "--out", "{f}"],
    ["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--resume", "{f}"],
    ["patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact", "--count-only", "--resume", "{f}"],
])
def test_an_existing_file_not_written_by_synth_is_refused_untouched(tmp_path, capsys, argv, content):
    """--out of a sweep and --resume of a classification or a count append to an existing file of
    theirs; any other file (binary, someone's notes whose last line has no newline — which the torn-line
    repair would have cut — a blank line, another JSON header) is a one-line error, byte for byte unchanged."""
    from synth.cli.main import main
    f = tmp_path / "theirs.txt"
    f.write_bytes(content)
    rc = main([a.replace("{f}", str(f)) for a in argv])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "give a new file name" in err and "Traceback" not in err
    assert f.read_bytes() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["theirs.txt"]     # nothing else written (FILE.parents)


def test_a_broken_mjb_is_one_line_and_writes_no_mujoco_log(tmp_path, monkeypatch, capsys):
    """MuJoCo's own warning handler prints a second line and appends to MUJOCO_LOG.TXT in the working
    directory; synth collects the warning into its one-line error instead."""
    pytest.importorskip("mujoco")
    from synth.cli.main import main
    monkeypatch.chdir(tmp_path)
    (tmp_path / "broken.mjb").write_bytes(b"not a compiled model")
    rc = main(["check", "broken.mjb"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "MuJoCo warned: Model" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.mjb"]


def test_capacity_past_its_size_is_an_input_error_and_plot_writes_nothing(tmp_path, capsys):
    """C(200, 59) hyperplanes: refused at once with a one-line error (it was an OverflowError from
    listing the minors), and ``synth plot`` of such a design leaves no figure behind."""
    from synth.analysis.capacity import MAX_HYPERPLANE_ENTRIES
    from synth.cli.main import main
    rng = np.random.default_rng(0)
    B = rng.integers(-2, 3, size=(60, 200)).astype(float)
    with pytest.raises(InputError, match="hyperplanes"):
        capacity_profile(B, 0.0, 1.0, 1)
    n, m = 4, 30                         # C(30, 3)·30 = 121,800: within the limit, computed
    assert math.comb(m, n - 1) * m <= MAX_HYPERPLANE_ENTRIES
    assert capacity_profile(rng.standard_normal((n, m)), 0.0, 1.0, 1).capacity_radius > 0
    design = tmp_path / "big.toml"
    design.write_text(f"dof = 60\ntendons = 200\nstructure_matrix = {B.astype(int).tolist()}\n")
    rc = main(["plot", str(design), "--kind", "capacity", "--out", str(tmp_path / "cap.png")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "hyperplanes" in err
    assert not (tmp_path / "cap.png").exists()
