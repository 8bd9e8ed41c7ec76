"""What a MuJoCo model gives, trusted only as far as it goes: precision of moment arms, failure units,
joint names, keyframes, equality-coupled joints. Every model is built here as an MJCF string."""
from __future__ import annotations

import json
from fractions import Fraction
from itertools import combinations, product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

mujoco = pytest.importorskip("mujoco")

from synth.cli.main import main
from synth.errors import InputError
from synth.models import mujoco as M
from synth.models.check import check_model
from synth.models.precision import assess, level_bounds
from synth.models.report import model_text
from synth.signs.minors import compute_minors

TWO_HINGES = """<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 1 0"/><geom size=".1"/>
<body pos=".3 0 0"><joint name="b" type="hinge" axis="0 1 0"/><geom size=".1"/></body></body></worldbody>
<tendon>{tendons}</tendon><actuator>{actuators}</actuator></mujoco>"""


def _fixed(name, a, b):
    return f'<fixed name="{name}"><joint joint="a" coef="{a}"/><joint joint="b" coef="{b}"/></fixed>'


def _motor(name, tendon, gear=-1):
    return f'<motor name="{name}" tendon="{tendon}" gear="{gear}" ctrlrange="0 1"/>'


def _model(tmp_path, tendons, actuators, name="m.xml"):
    p = tmp_path / name
    p.write_text(TWO_HINGES.format(tendons="".join(tendons), actuators="".join(actuators)))
    return p


def _exact_det2(B, i, j):
    return B[0][i] * B[1][j] - B[0][j] * B[1][i]


def _null_positive(B):
    """2 × 3: the null space is spanned by (D23, −D13, D12); a positive null vector exists iff all
    three have one strict sign (rank 2 assumed). Independent of synth's hyperplane test."""
    v = (_exact_det2(B, 1, 2), -_exact_det2(B, 0, 2), _exact_det2(B, 0, 1))
    return all(x > 0 for x in v) or all(x < 0 for x in v)


# ---- 1. precision ------------------------------------------------------------------------------

ISSUE = [_fixed("t1", -1, -3), _fixed("t2", "1.0000000000051", "3.0000000000154"), _fixed("t3", -1, 1)]
ISSUE_ACT = [_motor("m1", "t1"), _motor("m2", "t2"), _motor("m3", "t3")]


def test_a_sign_rounding_can_decide_is_undecided_at_the_models_precision(tmp_path, capsys):
    p = _model(tmp_path, ISSUE, ISSUE_ACT)
    r = check_model(p)
    raw = [[Fraction(float(x)) for x in row] for row in r.model.read_matrix().raw]
    # MuJoCo's own float64 values, read exactly: the 2 x 2 minor is -113/2^50 < 0 (not controllable)
    assert _exact_det2(raw, 0, 1) == Fraction(-113, 2 ** 50)
    assert not _null_positive(raw)
    # a change of one moment arm well within the precision (2e-13 of 1) flips it: controllable
    tol = Fraction(M.MOMENT_PRECISION) * max(abs(x) for x in (raw[0][1], raw[1][1]))
    moved = [list(row) for row in raw]
    moved[0][1] -= tol / 2
    assert _exact_det2(moved, 0, 1) > 0 and _null_positive(moved)
    # so synth must not claim either verdict
    assert r.precision.status == "undecided" and not r.decided
    assert r.precision.level_range == (-1, 0)
    text = model_text(r)
    assert "UNDECIDED at the model's precision" in text and "[checked exactly]" not in text
    assert main(["check", str(p)]) == 1
    out = capsys.readouterr().out
    assert "UNDECIDED" in out
    assert main(["check", str(p), "--json"]) == 1
    js = json.loads(capsys.readouterr().out)
    assert js["status"] == "undecided" and js["precision"]["undecided_minors"] == [["m1", "m2"]]
    assert js["precision"]["level_range"] == [-1, 0]


def test_the_precision_is_a_parameter(tmp_path, capsys):
    p = _model(tmp_path, ISSUE, ISSUE_ACT)
    # 0 trusts MuJoCo's float64 to the last bit: the minor -113/2^50 decides (not controllable)
    r = check_model(p, precision=0)
    assert r.precision.status == "exact" and not r.controllable
    # 1e-11: within it the tendons are exactly antiparallel (1, 3): read so, and said so
    r = check_model(p, precision=1e-11)
    assert r.precision.status == "short" and not r.controllable
    assert [list(row) for row in r.analysis.design.exact()] == [[1, -1, 1], [3, -3, -1]]
    assert main(["check", str(p), "--precision", "0"]) == 0
    capsys.readouterr()
    for bad in ("0.01", "-1e-13"):
        assert main(["check", str(p), "--precision", bad]) == 2
        assert "--precision: expected a relative precision between 0 and 0.001" in capsys.readouterr().err
    assert main(["check", "--matrix", "1 -1", "--precision", "0"]) == 2
    assert "--precision needs a MuJoCo model" in capsys.readouterr().err


def test_a_robust_sign_is_decided_exactly_and_survives_any_rounding_within_the_precision(tmp_path):
    # the same routing with a change of 1e-9: far beyond the precision, decided (not controllable)
    p = _model(tmp_path, [_fixed("t1", -1, -3), _fixed("t2", "1.000000001", "3"), _fixed("t3", -1, 1)],
               ISSUE_ACT)
    r = check_model(p)
    assert r.precision.status == "exact" and r.decided and r.precision.undecided == ()
    raw = [[Fraction(float(x)) for x in row] for row in r.model.read_matrix().raw]
    want = _null_positive(raw)
    assert r.controllable == want
    rm = r.model.read_matrix()
    tol = [Fraction(float(t)) for t in rm.tol]
    for signs in product((-1, 1), repeat=6):          # every corner of the precision box: same verdict
        B = [[raw[i][j] + signs[3 * i + j] * tol[j] if raw[i][j] else raw[i][j] for j in range(3)]
             for i in range(2)]
        assert _null_positive(B) == want
    assert "checked exactly at the model's precision" in model_text(r)


@pytest.mark.parametrize("matrix", ["0.3 -0.2 -0.53; 0.3 -0.2 -0.97", "1 -1 2; 2 -2 4"])
def test_exported_degenerate_design_reads_back_as_written_and_says_so(tmp_path, capsys, matrix):
    xml = tmp_path / "d.xml"
    assert main(["export", "--matrix", matrix, "--mjcf", str(xml)]) == 0
    capsys.readouterr()
    r = check_model(xml)
    want = [[Fraction(x) for x in row.split()] for row in matrix.split(";")]
    assert [list(row) for row in r.analysis.design.exact()] == want       # the design's exact values
    assert not r.controllable and r.decided
    assert r.precision.status == "short"
    # MuJoCo's float64 itself is not exactly degenerate everywhere, which is why it is reported
    rm = r.model.read_matrix()
    raw = rm.raw
    nz = raw != 0
    assert r.precision.short_entries == int(nz.sum())            # every entry read as the design's decimal
    assert r.precision.moved == int((rm.values != raw).sum())
    assert r.precision.moved > 0 or np.array_equal(raw, np.array(want, dtype=float))
    moves = np.abs(rm.values - raw)[nz] / np.broadcast_to(rm.tol, raw.shape)[nz]
    assert r.precision.largest_move == pytest.approx(float(moves.max())) and r.precision.largest_move <= 1
    assert r.precision.undecided == () and len(r.precision.short_read) >= 1
    text = model_text(r)
    assert "read as short decimals" in text
    assert main(["check", str(xml), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["status"] == "short" and js["controllable"] is False


def _read(raw, tol, short=None, groups=None):
    raw = np.array(raw, dtype=float)
    short = np.zeros(raw.shape, bool) if short is None else np.asarray(short)
    ex = M.exact_reading(raw, short)
    return M.ReadMatrix(raw, tuple(map(tuple, ex)), raw.copy(), short, np.asarray(tol, dtype=float),
                        tuple(range(raw.shape[1])) if groups is None else tuple(groups))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-4, 4), min_size=6, max_size=6), st.integers(0, 5), st.integers(-3, 3),
       st.integers(0, 2 ** 16))
def test_a_decided_minor_keeps_its_sign_at_every_corner_of_the_precision_box(ints, k, nudge, seed):
    """Near-degenerate 2 x 3 matrices: every minor assess() calls decided keeps its exact sign for
    every matrix at a corner of the box (the extreme points of a multilinear function's range)."""
    B = np.array(ints, dtype=float).reshape(2, 3)
    B[k // 3, k % 3] += nudge * 1e-13          # a perturbation near the precision
    if np.linalg.matrix_rank(B) == 0:
        return
    col = np.abs(B).max(axis=0)
    tol = 2.0 ** -42 * np.where(col > 0, col, 1.0)
    rm = _read(B, tol)
    mn = compute_minors([list(r) for r in rm.exact])
    p = assess(rm, mn.signs)
    und = set(p.undecided)
    ex = [[Fraction(float(x)) for x in r] for r in B]
    T = [Fraction(float(t)) for t in tol]
    rng = np.random.default_rng(seed)
    for S in combinations(range(3), 2):
        if S in und:
            continue
        s0 = np.sign(_exact_det2(ex, *S))
        for corner in list(product((-1, 1), repeat=4))[:: 1 + int(rng.integers(0, 2))]:
            Bc = [[ex[i][j] + (corner[2 * i + S.index(j)] * T[j] if ex[i][j] and j in S else 0)
                   for j in range(3)] for i in range(2)]
            assert np.sign(_exact_det2(Bc, *S)) == s0, (B, S)


@pytest.mark.parametrize("n, m", [(2, 4), (3, 5), (2, 5)])
def test_level_bounds_cover_every_sign_of_the_unknown_minors(n, m):
    """Brute force over every sign (−, 0, +) of up to two unknown minors, for random sign vectors:
    the true level always lies in the bounds, and with nothing unknown both are the level."""
    from math import comb

    from synth.signs.chirotope import fault_tolerance_from_signs
    rng = np.random.default_rng(n * 10 + m)
    C = comb(m, n)
    for trial in range(25):
        base = rng.choice(np.array([-1, 0, 1], dtype=np.int8), size=C, p=[0.45, 0.1, 0.45])
        level = fault_tolerance_from_signs(base, n, m)
        assert level_bounds(base, np.zeros(C, bool), n, m) == (level, level)
        unk = tuple(sorted(rng.choice(C, size=1 + trial % 2, replace=False).tolist()))
        mask = np.zeros(C, bool)
        mask[list(unk)] = True
        lo, hi = level_bounds(base, mask, n, m)
        seen = set()
        for vals in product((-1, 0, 1), repeat=len(unk)):
            s = base.copy()
            s[list(unk)] = vals
            lv = fault_tolerance_from_signs(s, n, m)
            seen.add(lv)
            assert lo <= lv <= hi
        assert lo == min(seen)          # the lower bound is attained here (a change of one side count)


def test_two_actuators_on_one_spatial_tendon_are_not_undecided(tmp_path):
    """Their columns are positive multiples of one tendon Jacobian: the minor is 0 for every rounding,
    although fl(0.7 x) and fl(x) are not exactly proportional."""
    xml = """<mujoco><worldbody><site name="s0" pos="-.1 0 .013"/><site name="s1" pos="-.1 0 -.017"/>
<body><joint name="a" type="hinge" axis="0 1 0"/><geom size=".05"/>
<site name="p0" pos=".1 0 .011"/><site name="p1" pos=".1 0 -.019"/><site name="p2" pos=".1 0 .031"/></body>
</worldbody><tendon><spatial name="up"><site site="s0"/><site site="p0"/></spatial>
<spatial name="dn"><site site="s1"/><site site="p1"/></spatial></tendon>
<actuator><motor name="u1" tendon="up" gear="-1" ctrlrange="0 1"/><motor name="u2" tendon="up" gear="-0.7" ctrlrange="0 1"/>
<motor name="d1" tendon="dn" gear="-1" ctrlrange="0 1"/></actuator></mujoco>"""
    p = tmp_path / "one.xml"
    p.write_text(xml)
    r = check_model(p, failure_unit="actuator")
    assert r.precision.status == "exact" and r.controllable and r.fault_tolerance == 0
    B = r.analysis.design.exact()
    assert B[0][1] == B[0][0] * Fraction(0.7)           # exactly proportional as read


# ---- 2. failure units ---------------------------------------------------------------------------

FIG2 = [(1, -1), (1, 1), (1.5, 1), (-1.4, -1), (-2, -1)]     # Sheu & Lee Fig. 2: 1-fault tolerant


def _positively_spans(B: np.ndarray) -> bool:
    """Rank n and some ξ ≥ 1 with Bξ = 0 (an LP, not synth's hyperplane test)."""
    n, m = B.shape
    if m == 0 or np.linalg.matrix_rank(B) < n:
        return False
    res = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m, method="highs")
    return res.status == 0


def _level(B: np.ndarray, groups) -> int:
    """Brute force: the largest k such that losing any k groups (all their columns) leaves B positively
    spanning; −1 if B itself does not."""
    labels = sorted(set(groups))
    if not _positively_spans(B):
        return -1
    k = 0
    while k < len(labels):
        for lost in combinations(labels, k + 1):
            keep = [j for j, g in enumerate(groups) if g not in lost]
            if not _positively_spans(B[:, keep]):
                return k
        k += 1
    return k


def test_two_motors_on_each_cable_survive_one_broken_cable_not_three(tmp_path, capsys):
    tendons = [_fixed(f"c{k + 1}", a, b) for k, (a, b) in enumerate(FIG2)]
    acts = [_motor(f"m{k + 1}{s}", f"c{k + 1}", g) for k in range(5) for s, g in (("a", -1), ("b", -2))]
    p = _model(tmp_path, tendons, acts)
    # both units, against brute force over the columns MuJoCo gives per actuator
    rt = check_model(p)                                   # default: tendon
    ra = check_model(p, failure_unit="actuator")
    Ba = np.array(ra.matrix, dtype=float)
    groups = [ra.model.elements[j].tendon for j in ra.cols]
    assert rt.failure_unit == "tendon" and rt.fault_tolerance == _level(Ba, groups) == 1
    assert ra.fault_tolerance == _level(Ba, list(range(10))) == 3
    assert rt.tendon_names == ("c1", "c2", "c3", "c4", "c5") and len(ra.tendon_names) == 10
    assert {tuple(F) for F in rt.fatal_named()} == {("c1", "c3"), ("c1", "c4"), ("c2", "c3"), ("c2", "c5"),
                                                   ("c4", "c5")}
    tt, ta = model_text(rt), model_text(ra)
    assert "survives any 1 broken tendon" in tt and "failure unit     tendon" in tt
    assert "survives any 3 lost actuators" in ta and "broken tendon" not in ta.split("  posture")[1]
    assert "failure unit     actuator" in ta
    # capacity: the tendon's column is the sum of its actuators' (the same zonotope)
    assert rt.analysis.capacity_radius == pytest.approx(ra.analysis.capacity_radius, rel=1e-12)
    # CLI and JSON
    assert main(["check", str(p), "--fail-unit", "actuator", "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["failure_unit"] == "actuator" and js["fault_tolerance"] == 3
    assert main(["check", str(p), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["failure_unit"] == "tendon" and js["fault_tolerance"] == 1
    assert js["failure_units"][0] == ["m1a", "m1b"]
    assert main(["check", str(p), "--fail-unit", "cable"]) == 2
    assert "--fail-unit: expected tendon or actuator" in capsys.readouterr().err
    with pytest.raises(InputError, match="failure_unit"):
        check_model(p, failure_unit="cable")


def test_failure_unit_over_the_workspace(tmp_path):
    tendons = [_fixed(f"c{k + 1}", a, b) for k, (a, b) in enumerate(FIG2)]
    acts = [_motor(f"m{k + 1}{s}", f"c{k + 1}", g) for k in range(5) for s, g in (("a", -1), ("b", "-0.3"))]
    p = _model(tmp_path, tendons, acts)
    rt = check_model(p, workspace=True, samples=16, progress=False)
    ra = check_model(p, workspace=True, samples=16, progress=False, failure_unit="actuator")
    assert set(rt.workspace.batch.levels.tolist()) == {1}        # fixed tendons: B is constant
    assert set(ra.workspace.batch.levels.tolist()) == {3}
    assert rt.workspace.tendon_names == rt.tendon_names


# ---- 3. joint names, keyframes, equality constraints ----------------------------------------------

NAMES = """<mujoco><compiler angle="radian"/><worldbody>
<body><joint name="joint1" type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
<site name="u0" pos=".2 0 .02"/><site name="d0" pos=".2 0 -.03"/>
<body pos=".3 0 0"><joint type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
<site name="u1" pos=".1 0 .02"/><site name="d1" pos=".1 0 -.03"/>
<body pos=".3 0 0"><joint name="index,mcp" type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
<body pos=".3 0 0"><joint name='a="b"' type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
</body></body></body></body></worldbody>
<tendon>{tendons}</tendon><actuator>{actuators}</actuator>
<keyframe><key name="home" qpos="0.5 -0.25 0.75 0.1"/><key name="wild" qpos="0.5 3 0 0"/></keyframe></mujoco>"""


def _names_model(tmp_path):
    """Joints "joint1", an unnamed one (id 1: synth calls it joint1~unnamed, not joint1), "index,mcp"
    and 'a="b"'; an antagonistic pair of tendons on each (spatial on the unnamed one)."""
    ten, act = [], []
    for i, jn in enumerate(["joint1", None, "index,mcp", "a=&quot;b&quot;"]):
        for s in (1, -1):
            nm = f"t{i}{'p' if s > 0 else 'n'}"
            if jn is None:
                site = "u" if s > 0 else "d"
                ten.append(f'<spatial name="{nm}"><site site="{site}0"/><site site="{site}1"/></spatial>')
            else:
                ten.append(f'<fixed name="{nm}"><joint joint="{jn}" coef="{s * (i + 1)}"/></fixed>')
            act.append(_motor(f"m{nm}", nm))
    p = tmp_path / "names.xml"
    p.write_text(NAMES.format(tendons="".join(ten), actuators="".join(act)))
    return p, ["joint1", "joint1~unnamed", "index,mcp", 'a="b"']


def test_generated_joint_names_never_equal_real_ones_and_postures_land_on_the_right_joint(tmp_path):
    p, joints = _names_model(tmp_path)
    tm = M.read_model(p)
    assert tm.joint_names == tuple(joints)
    assert len(set(tm.joint_names)) == 4
    q = tm.posture({"joint1": 0.5, "joint1~unnamed": -0.25})
    assert q[tm.joints[0].qpos] == 0.5 and q[tm.joints[1].qpos] == -0.25
    assert tm.posture_dict(q) == {"joint1": 0.5, "joint1~unnamed": -0.25, "index,mcp": 0.0, 'a="b"': 0.0}
    r = check_model(p, joints=["joint1~unnamed"])
    # the unnamed joint's own (spatial) tendons are the columns, not joint1's
    assert r.tendon_names == ("mt1p", "mt1n")
    d = mujoco.MjData(tm.model)
    mujoco.mj_forward(tm.model, d)
    J = M.tendon_jacobian(tm.model, d)
    assert np.allclose(r.matrix[0], -J[[2, 3], tm.model.jnt_dofadr[1]], rtol=1e-12, atol=0)


def test_names_with_commas_quotes_and_equals_are_addressable(tmp_path, capsys):
    p, _ = _names_model(tmp_path)
    r = check_model(p, joints='"index,mcp", "a=""b"""', posture='"index,mcp"=0.3, "a=""b"""=-0.2')
    assert r.joint_names == ("index,mcp", 'a="b"')
    assert r.posture["index,mcp"] == 0.3 and r.posture['a="b"'] == -0.2
    assert sorted(float(x) for x in r.matrix[0] if x) == [-3.0, 3.0]
    assert main(["check", str(p), "--joints", "index,mcp"]) == 2
    err = capsys.readouterr().err
    assert "no hinge or slide joint named 'index'" in err and "double quotes" in err and err.count("\n") == 1
    assert main(["check", str(p), "--joints", '"index,mcp']) == 2
    assert "unclosed double quote" in capsys.readouterr().err
    assert main(["check", str(p), "--posture", '"index,mcp" 0.3']) == 2
    assert "has no =value" in capsys.readouterr().err
    assert M.parse_names('x, "y,z"', "--joints") == ["x", "y,z"]
    assert M.parse_posture('"y,z"=30deg') == {"y,z": pytest.approx(np.pi / 6)}


def test_a_keyframe_outside_the_joint_ranges_is_an_error(tmp_path, capsys):
    p, _ = _names_model(tmp_path)
    assert check_model(p, keyframe="home").posture["index,mcp"] == 0.75
    with pytest.raises(InputError, match=r"keyframe 'wild' puts joint1~unnamed at 3 rad, outside its range"):
        check_model(p, keyframe="wild")
    # the joint set by --posture is not taken from the keyframe
    assert check_model(p, keyframe="wild", posture='"joint1~unnamed"=0.1').posture["joint1~unnamed"] == 0.1
    assert main(["check", str(p), "--keyframe", "wild"]) == 2
    assert "outside its range" in capsys.readouterr().err


EQ = [_fixed(f"c{k + 1}", a, b) for k, (a, b) in enumerate(FIG2)]
EQ_ACT = [_motor(f"m{k + 1}", f"c{k + 1}") for k in range(5)]


@pytest.mark.parametrize("equality, msg", [
    ('<joint joint1="b" joint2="a" polycoef="0 0.5 0 0 0"/>', "joints b and a are coupled"),
    ('<joint joint1="a"/>', "joint a is locked"),
])
def test_equality_coupled_joints_are_refused_with_advice(tmp_path, capsys, equality, msg):
    p = _model(tmp_path, EQ, EQ_ACT)
    p.write_text(p.read_text().replace("</tendon>", f"</tendon><equality>{equality}</equality>"))
    with pytest.raises(InputError, match=msg + ".*pick independent ones with --joints"):
        check_model(p)
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1
    if "joint2" in equality:
        r = check_model(p, joints="a")           # b held at the posture, and the report says so
        assert any("coupled to a" in n for n in r.notes)
        assert r.to_json()["equality_constraints"][0]["handling"] == "partner held at the posture"
        assert "coupled to a by an equality constraint" in model_text(r)


def test_inactive_and_other_equalities_are_listed(tmp_path):
    p = _model(tmp_path, EQ, EQ_ACT)
    p.write_text(p.read_text().replace("</tendon>", '</tendon><equality><joint joint1="b" joint2="a" active="false"/>'
                                                     '<tendon tendon1="c1" tendon2="c2"/></equality>'))
    r = check_model(p)
    eqs = r.to_json()["equality_constraints"]
    assert [e["handling"] for e in eqs] == ["inactive", "not modelled"]
    assert any("tendon equality on c1, c2: not modelled" in n for n in r.notes)


@pytest.mark.parametrize("which", ["issue", "export", "finger"])
def test_workspace_precision_per_posture_agrees_with_the_single_posture_check(tmp_path, capsys, which):
    if which == "issue":
        p, want = _model(tmp_path, ISSUE, ISSUE_ACT), "undecided"
    elif which == "export":
        p, want = tmp_path / "d.xml", "short"
        assert main(["export", "--matrix", "1 -1 2; 2 -2 4", "--mjcf", str(p)]) == 0
        capsys.readouterr()
    else:
        from pathlib import Path
        p, want = Path(__file__).parent.parent / "problems" / "finger_3joint.xml", "exact"
    r = check_model(p, workspace=True, samples=8, progress=False)
    ws = r.workspace
    codes = ("exact", "short", "undecided")
    tm, rows = r.model, list(r.rows)
    from synth.models.workspace import sample_postures
    Q, _, _ = sample_postures(tm, rows, tm.posture(), samples=8, seed=0)
    for k in range(ws.count):
        one = check_model(tm, posture={tm.joints[i].name: float(Q[k, tm.joints[i].qpos]) for i in rows})
        assert codes[int(ws.precision[k])] == one.precision.status == want
    assert ws.to_json()["precision"][want] == 8
    assert ws.csv_text().splitlines()[0].endswith(",precision")
    assert all(line.endswith("," + want) for line in ws.csv_text().splitlines()[1:])


@pytest.mark.parametrize("n, m", [(1, 3), (2, 4), (3, 5)])
def test_batch_precision_equals_the_single_reading_on_near_degenerate_matrices(n, m):
    """assess_batch against assess, posture by posture: integer matrices with exact zeros, repeated
    groups, columns nudged by about the precision, some entries read as short decimals."""
    from synth.models.precision import assess_batch
    rng = np.random.default_rng(7 * n + m)
    N = 40
    raw = rng.integers(-3, 4, size=(N, n, m)).astype(float)
    raw[:, :, 1] = -raw[:, :, 0] * rng.choice([1.0, 2.0], size=(N, 1))          # antiparallel pairs
    if m > 3:
        raw[:, :, 3] = raw[:, :, 0] + raw[:, :, 2]                                 # a dependent column
    nudge = rng.choice([0.0, 1e-14, 1e-13, 1e-12, 1e-9], size=(N, n, m)) * rng.choice([-1, 1], size=(N, n, m))
    raw = raw + np.where(raw != 0, nudge, 0.0)
    col = np.abs(raw).max(axis=1, keepdims=True)
    tol = (2.0 ** -42 * np.where(col > 0, col, 1.0))[:, 0, :]
    groups = [0, 1] + list(range(2, m)) if rng.random() < 0.5 else [0, 0] + list(range(2, m))
    vals, short = M.snap_short(raw, tol[:, None, :])
    got = assess_batch(raw, vals, short, tol, groups)
    codes = {"exact": 0, "short": 1, "undecided": 2}
    seen = set()
    for p in range(N):
        ex = M.exact_reading(vals[p], short[p])
        rm = M.ReadMatrix(raw[p], tuple(map(tuple, ex)), vals[p], short[p], tol[p], tuple(groups))
        signs = compute_minors(ex).signs.copy()
        if len(set(groups)) < m:                  # same-group minors are 0 as read (proportional columns)
            from synth.signs.combinatorics import minor_index
            dup = np.array([len({groups[j] for j in S}) < n for S in minor_index(n, m).sets.tolist()])
            signs[dup] = 0
        want = codes[assess(rm, signs).status]
        assert got[p] == want, (p, raw[p])
        seen.add(want)
    assert n == 1 or len(seen) >= 2               # the cases exercise more than one status


@pytest.mark.parametrize("factor, decided", [(1.05, True), (0.95, False)])
def test_the_perturbation_bound_is_where_a_minor_becomes_undecided(factor, decided):
    """A minor 5% above the bound Π(‖b_j‖ + ‖e_j‖) − Π‖b_j‖ (computed here) is decided, 5% below it is
    not, by the single reading and by the workspace's batch alike."""
    from synth.models.precision import assess_batch
    tol = np.array([3.0, 3.0, 1.0]) * 2.0 ** -42
    b1, b2 = np.array([1.0, 3.0]), np.array([-1.0, -3.0])
    e = tol * np.sqrt(2)
    bound = (np.linalg.norm(b1) + e[0]) * (np.linalg.norm(b2) + e[1]) - np.linalg.norm(b1) * np.linalg.norm(b2)
    raw = np.array([[1.0, -1.0, -1.0], [3.0, -3.0 + factor * bound, 1.0]])
    assert abs(_exact_det2([[Fraction(x) for x in r] for r in raw], 0, 1) - Fraction(factor * bound)) < 1e-15
    rm = _read(raw, tol)
    p = assess(rm, compute_minors([list(r) for r in rm.exact]).signs)
    assert ((0, 1) not in p.undecided) == decided
    assert p.status == ("exact" if decided else "undecided")
    got = assess_batch(raw[None], raw[None], np.zeros((1, 2, 3), bool), tol[None], (0, 1, 2))
    assert got.tolist() == [0 if decided else 2]
