"""MuJoCo models in: pulling elements, B(q) and its sign, postures, sub-chains, workspaces, bad input.

Moment arms are checked against MuJoCo's own ``actuator_moment`` and
``qfrc_actuator`` and against finite differences of ``ten_length``; verdicts
against the exact analysis of the same matrix and against the design files.
"""
from itertools import combinations
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from synth import load_design
from synth.analysis.analyse import analyse
from synth.analysis.capacity import capacity_profile
from synth.analysis.lp import lp_per_failure_set
from synth.cli.main import main
from synth.errors import InputError
from synth.models import mujoco as M
from synth.models.check import check_model
from synth.models.workspace import analyse_batch, map_workspace
from synth.verify.certificates import check_witness

ROOT = Path(__file__).parent.parent
FINGER = ROOT / "problems" / "finger_3joint.xml"
HAND = ROOT / "problems" / "hand_23joint.xml"
PAPER = ROOT / "problems" / "paper_3dof.xml"

MIXED = """<mujoco><compiler angle="radian"/><worldbody>
<body><joint name="a" type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/><site name="s0" pos=".1 0 .02"/>
<body pos=".3 0 0"><joint name="b" type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
<site name="s1" pos=".1 0 .03"/><site name="s2" pos=".05 0 -.02"/>
<body pos=".3 0 0"><joint name="c" type="slide" axis="1 0 0" range="-.05 .05"/><geom size=".05"/>
<site name="s3" pos=".1 0 .01"/></body></body></body></worldbody>
<tendon><spatial name="t"><site site="s0"/><site site="s1"/></spatial>
<spatial name="u"><site site="s0"/><site site="s2"/><site site="s3"/></spatial>
<fixed name="f"><joint joint="a" coef="2"/><joint joint="b" coef="-0.5"/></fixed>
<fixed name="p"><joint joint="b" coef="1"/></fixed><fixed name="w"><joint joint="c" coef="1"/></fixed></tendon>
<actuator>
<motor name="pull_t" tendon="t" gear="-2" ctrlrange="0 1"/>
<motor name="pull_u" tendon="u" gear="1.5" ctrlrange="-1 0"/>
<muscle name="mus_f" tendon="f" lengthrange="-3 3"/>
<general name="pull_w" tendon="w" gear="-1" forcelimited="true" forcerange="0 5"/>
<motor name="bi" tendon="t" ctrlrange="-1 1"/>
<motor name="push" tendon="t" ctrlrange="0 1"/>
<motor name="on_joint" joint="a"/>
<position name="servo" tendon="u" kp="10"/>
</actuator></mujoco>"""


@pytest.fixture
def mixed(tmp_path):
    p = tmp_path / "mixed.xml"
    p.write_text(MIXED)
    return M.read_model(p)


def test_pulling_elements_and_what_is_left_out(mixed):
    assert mixed.tendon_names == ("pull_t", "pull_u", "mus_f", "pull_w")
    assert [e.force_sign for e in mixed.elements] == [1, -1, -1, 1]
    why = {x.name: x.reason for x in mixed.left_out}
    assert set(why) == {"bi", "push", "on_joint", "servo", "p"}
    assert why["bi"].startswith("bidirectional") and why["push"].startswith("pushes")
    assert "joint transmission" in why["on_joint"] and why["servo"].startswith("bidirectional")
    assert why["p"].startswith("passive")
    assert mixed.joint_names == ("a", "b", "c")


def _fd_lengths(tm, q, h=1e-6):
    """−∂L/∂q by central differences of MuJoCo's ten_length (rows: hinge/slide joints)."""
    m, d = tm.model, tm.data
    out = np.zeros((len(tm.joints), m.ntendon))
    for i, j in enumerate(tm.joints):
        Ls = []
        for s in (1, -1):
            d.qpos[:] = q
            d.qpos[j.qpos] += s * h
            mujoco.mj_forward(m, d)
            Ls.append(d.ten_length.copy())
        out[i] = (Ls[0] - Ls[1]) / (2 * h)
    return out


@pytest.mark.parametrize("q", [[0.0, 0.0, 0.0], [0.4, -0.7, 0.02], [-0.9, 0.8, -0.04]])
def test_columns_are_torque_per_unit_pull(mixed, q):
    q = np.array(q)
    B = mixed.structure_matrix(q)
    m, d = mixed.model, mixed.data
    # 1. MuJoCo's own moment: b_j = force sign · actuator_moment row
    mom = M.actuator_moment(m, d)
    for k, e in enumerate(mixed.elements):
        assert np.allclose(B[:, k], e.force_sign * mom[e.actuator, [j.dof for j in mixed.joints]], atol=1e-12)
    # 2. a pull shortens the tendon: b_j = −|gear| ∂L/∂q (finite differences of ten_length)
    dL = _fd_lengths(mixed, q)
    for k, e in enumerate(mixed.elements):
        assert np.allclose(B[:, k], -abs(e.gear) * dL[:, e.tendon], atol=1e-6)
    # 3. the physics: motor forces of the allowed sign add B |f| to qfrc_actuator (the servo and
    #    the muscle's passive force are there either way: compare with all controls at 0)
    d.qpos[:] = q
    d.ctrl[:] = 0
    mujoco.mj_forward(m, d)
    base = d.qfrc_actuator.copy()
    mags = np.array([0.3, 0.7])
    for k, e in enumerate(mixed.elements[:2]):
        d.ctrl[e.actuator] = e.force_sign * mags[k]
    mujoco.mj_forward(m, d)
    assert np.allclose(d.qfrc_actuator - base, B[:, :2] @ mags, atol=1e-12)


def test_muscle_force_is_a_pull(mixed):
    """A muscle's force is ≤ 0 and its joint force is −|f|·(its column's direction) = B·|f|."""
    m, d = mixed.model, mixed.data
    k = mixed.tendon_names.index("mus_f")
    d.qpos[:] = 0
    d.ctrl[:] = 0
    d.act[:] = 0
    a = mixed.elements[k].actuator
    mujoco.mj_forward(m, d)
    f0, base = d.actuator_force[a], d.qfrc_actuator.copy()      # passive muscle force, the servo
    d.act[m.actuator_actadr[a]] = 1.0
    mujoco.mj_forward(m, d)
    f1 = d.actuator_force[a]
    assert f1 < f0 <= 0                                          # activation pulls harder: more negative
    B = mixed.structure_matrix(np.zeros(m.nq))
    assert np.allclose(d.qfrc_actuator - base, B[:, k] * abs(f1 - f0), atol=1e-9)


def test_dense_and_sparse_storage_agree(mixed):
    m, d = mixed.model, mixed.data
    q = np.array([0.3, -0.2, 0.01])
    B = mixed.structure_matrix(q)
    J = M.tendon_jacobian(m, d)
    # the dense branch: an old-style data object with ten_J as ntendon × nv and no sparsity arrays
    fake_m = SimpleNamespace(ntendon=m.ntendon, nv=m.nv)
    assert np.array_equal(M.tendon_jacobian(fake_m, SimpleNamespace(ten_J=J.copy())), J)
    # the sparse branch against MuJoCo's own converter, for the same storage
    if hasattr(m, "ten_J_rownnz"):
        dense = np.zeros((m.ntendon, m.nv))
        mujoco.mju_sparse2dense(dense, np.asarray(d.ten_J), m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
        assert np.array_equal(dense, J)
    # the batch path (position stage only, stored entries scattered) equals mj_forward, and so does
    # its per-posture decoding (dense storage, or MuJoCo 3's sparsity on the data)
    assert np.allclose(mixed.structure_matrices(q[None])[0], B, atol=0)
    orig = M.TendonModel._sparsity
    try:
        M.TendonModel._sparsity = lambda self: None
        assert np.allclose(mixed.structure_matrices(q[None])[0], B, atol=0)
    finally:
        M.TendonModel._sparsity = orig
    # the Jacobian type setting does not change the answer
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
    assert np.allclose(mixed.structure_matrix(q), B, atol=1e-14)
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    assert np.allclose(mixed.structure_matrix(q), B, atol=1e-14)


def test_finger_at_qpos0_is_the_paper_design():
    d = load_design(ROOT / "problems" / "paper_3dof.toml")
    tm = M.read_model(FINGER)
    B = tm.structure_matrix()
    assert np.allclose(B, 0.004 * d.as_array(), atol=1e-12)
    r = check_model(FINGER)
    assert (r.method, r.fault_tolerance) == ("exact", analyse(d).fault_tolerance) == ("exact", 1)
    assert r.joint_names == ("mcp", "pip", "dip") and len(r.tendon_names) == 7


@pytest.mark.parametrize("q", [[0.3, 0.5, 0.2], [0.9, 1.1, 0.9], [-0.2, 0.05, 0.6]])
def test_finger_moment_arms_change_with_posture_and_match_finite_differences(q):
    tm = M.read_model(FINGER)
    q = np.array(q)
    B = tm.structure_matrix(q)
    assert np.allclose(B, -_fd_lengths(tm, q), atol=1e-7)          # gear −1: b = −∂L/∂q
    assert not np.allclose(B, tm.structure_matrix())


def test_finger_level_changes_over_the_workspace_and_batch_equals_exact():
    tm = M.read_model(FINGER)
    ws = map_workspace(tm, [0, 1, 2], list(range(7)), tm.posture(), samples=256, progress=False)
    lv = set(ws.batch.levels.tolist())
    assert {0, 1} <= lv                                              # the level changes somewhere
    Q = np.repeat(tm.posture()[None], 40, axis=0)
    Q[:, :3] = ws.values[:40]
    Bs = tm.structure_matrices(Q)
    b = analyse_batch(Bs, 0.0, 1.0, 1)
    for k in range(40):
        a = analyse(Bs[k])
        assert b.levels[k] == a.fault_tolerance
        single = {F[0] for F in a.fatal_failures if len(F) == 1} if a.controllable else set()
        assert set(np.flatnonzero(b.single_fatal[k]).tolist()) == single
        ref = capacity_profile(Bs[k], 0.0, 1.0, 1)
        assert b.capacity[k] == pytest.approx(ref.capacity_radius, rel=1e-9, abs=1e-15)
        assert b.ft_capacity[k] == pytest.approx(ref.fault_tolerant_capacity, rel=1e-9, abs=1e-15)
    # the worst posture is the lowest level, then the lowest fault-tolerant capacity, and re-analysed
    w = ws.worst
    assert ws.batch.levels[w] == ws.batch.levels.min()
    same = ws.batch.levels == ws.batch.levels[w]
    assert ws.batch.ft_capacity[w] == ws.batch.ft_capacity[same].min()
    assert ws.worst_analysis.fault_tolerance == ws.batch.levels[w]
    fr = ws.level_fractions()
    assert sum(fr.values()) == pytest.approx(1.0)


def test_sub_chain_rows_and_crossing_tendons():
    r = check_model(FINGER, joints="pip,dip", posture="mcp=0.5")
    assert r.joint_names == ("pip", "dip")
    full = M.read_model(FINGER).structure_matrix(r.model.posture({"mcp": 0.5}))
    crossing = [j for j in range(7) if np.any(full[1:, j] != 0)]
    assert list(r.cols) == crossing
    assert np.array_equal(r.matrix, full[1:][:, crossing])
    r2 = check_model(FINGER, joints="dip")
    assert list(r2.cols) == [j for j in range(7) if full[2, j] != 0]
    assert r.posture["mcp"] == 0.5


def test_paper_export_gives_the_designs_verdict():
    d = load_design(ROOT / "problems" / "paper_3dof.toml")
    r = check_model(PAPER)
    assert np.allclose(r.matrix, d.as_array(), rtol=1e-9, atol=1e-12)
    a = analyse(d)
    assert (r.controllable, r.fault_tolerance) == (a.controllable, a.fault_tolerance)
    assert [tuple(F) for F in r.analysis.fatal_failures] == [tuple(F) for F in a.fatal_failures]
    # pulleys coaxial with the joints keep the moment arms constant: the design's level everywhere
    ws = map_workspace(r.model, list(r.rows), list(r.cols), r.model.posture(), samples=64, progress=False)
    assert set(ws.batch.levels.tolist()) == {a.fault_tolerance}


def test_hand_model_lp_method_and_its_certificates():
    tm = M.read_model(HAND)
    assert len(tm.joints) == 23 and len(tm.elements) == 39
    assert all(e.kind == "muscle" for e in tm.elements)
    r = check_model(HAND)
    assert r.method == "lp"
    a = r.analysis
    B = r.model.structure_matrix(None)
    Bx = [list(row) for row in r.analysis.design.matrix]
    assert a.controllable
    keep = [j for j in range(39) if j not in a.smallest_fatal]
    assert check_witness([[row[j] for j in keep] for row in Bx], list(a.fatal_witness))
    level, _, _ = lp_per_failure_set(B, max_level=a.fault_tolerance + 1)
    assert level == a.fault_tolerance
    # moment arms of the hand against finite differences at a bent posture
    q = tm.posture({"index_mcp": 0.6, "index_pip": 0.8, "thumb_cmc_flex": 0.3, "wrist_flex": -0.4})
    Bq = tm.structure_matrix(q)
    fd = _fd_lengths(tm, q)
    for k, e in enumerate(tm.elements):
        assert np.allclose(Bq[:, k], -abs(e.gear) * fd[:, e.tendon], atol=1e-7)


def test_cli_names_everywhere(capsys, tmp_path):
    import json
    assert main(["check", str(FINGER), "--posture", "mcp=0.2,pip=0.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["joint_names"] == ["mcp", "pip", "dip"] and out["tendon_names"][0] == "t1"
    assert out["posture"]["pip"] == 0.4 and out["method"] == "exact"
    assert all(set(F) <= set(out["tendon_names"]) for F in out["fatal_failures_named"])
    csv = tmp_path / "ws.csv"
    assert main(["check", str(FINGER), "--workspace", "--samples", "64", "--out", str(csv), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ws = out["workspace"]
    assert ws["postures"] == 64 and ws["complete"] and set(ws["single_fatal_fractions"]) == set(out["tendon_names"])
    lines = csv.read_text().splitlines()
    assert len(lines) == 65 and lines[0].startswith("mcp,pip,dip,level")
    assert main(["check", str(FINGER), "--joints", "pip,dip"]) == 0
    text = capsys.readouterr().out
    assert "pip  dip" in text and "held: mcp" in text


def test_time_limit_returns_what_was_sampled():
    tm = M.read_model(FINGER)
    ws = map_workspace(tm, [0, 1, 2], list(range(7)), tm.posture(), samples=5000, time_limit=1e-9, progress=False)
    assert not ws.complete and ws.count < 5000 and ws.requested == 5000


BAD = [
    (["--posture", "knuckle=0.1"], "no hinge or slide joint named 'knuckle'"),
    (["--posture", "mcp=3"], "outside its range"),
    (["--posture", "mcp"], "not name=value"),
    (["--keyframe", "home"], "no keyframe named 'home'"),
    (["--joints", "wrist"], "no hinge or slide joint named 'wrist'"),
    (["--samples", "10"], "add --workspace"),
    (["--workspace", "--grid", "2000"], "postures is more than"),
    (["--method", "fast"], "expected exact, lp or auto"),
]


@pytest.mark.parametrize("args,msg", BAD)
def test_bad_flags_one_line_exit_2(args, msg, capsys):
    assert main(["check", str(FINGER), *args]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_model_files(tmp_path, capsys):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body><joint type='hinge'/></worldbody></mujoco>")
    none = tmp_path / "none.xml"
    none.write_text(MIXED.replace('<actuator>', '<actuator><!--').replace('</actuator>', '--></actuator>'))
    wrong = tmp_path / "model.txt"
    wrong.write_text("x")
    cases = [(broken, "MuJoCo cannot load this model"), (none, "no pulling elements"),
             (wrong, "not a design file"), (tmp_path / "missing.xml", "no such file")]
    for path, msg in cases:
        code = main(["check", str(path)])
        err = capsys.readouterr().err
        if path is wrong:       # a .txt goes to the design reader, which refuses it in its own words
            assert code == 2
            continue
        assert code == 2 and msg in err and err.count("\n") == 1, (path, err)
    big = tmp_path / "big.xml"                 # one byte over the real cap, sparse (no disk used)
    with open(big, "wb") as f:
        f.truncate(M.MAX_MODEL_BYTES + 1)
    assert main(["check", str(big)]) == 2
    assert "MB a model file may have" in capsys.readouterr().err


def test_ball_joint_with_tendons_needs_joints(tmp_path):
    xml = MIXED.replace('<joint name="b" type="hinge" axis="0 1 0" range="-1 1"/>', '<joint name="b" type="ball"/>')
    xml = xml.replace('<joint joint="b" coef="-0.5"/>', "").replace('<fixed name="p"><joint joint="b" coef="1"/>'
                                                                    '</fixed>', "")
    p = tmp_path / "ball.xml"
    p.write_text(xml)
    with pytest.raises(InputError, match="ball/free joint"):
        check_model(p)
    r = check_model(p, joints="a,c")
    assert r.joint_names == ("a", "c")


def test_sparse_decoder_on_out_of_order_rows():
    vals = np.array([5.0, 1.0, 2.0])
    dense = M.sparse_to_dense(vals, np.array([2, 1]), np.array([1, 0]), np.array([3, 0, 2]), (2, 4))
    assert dense.tolist() == [[1, 0, 2, 0], [0, 0, 0, 5]]
    r, c = M.ten_J_indices(np.array([1, 2]), np.array([0, 1]), np.array([3, 0, 2]))
    assert list(zip(r.tolist(), c.tolist())) == [(0, 3), (1, 0), (1, 2)]
    _ = combinations


def test_plot_workspace_over_two_joints(tmp_path, capsys):
    out = tmp_path / "ws.png"
    assert main(["plot", str(FINGER), "--workspace", "--axes", "mcp,pip", "--grid", "9", "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "81 postures" in capsys.readouterr().out
    assert main(["plot", str(FINGER), "--workspace", "--axes", "mcp", "-o", str(out)]) == 2
    assert "exactly two joints" in capsys.readouterr().err


def test_design_files_take_joints_and_tendons_names(tmp_path, capsys):
    import json

    from synth.problem.design import load_design as ld
    p = tmp_path / "named.toml"
    p.write_text('structure_matrix = [[1, 1, -2], [-1, 1, 0]]\njoints = ["base", "tip"]\ntendons = ["a", "b", "c"]\n')
    d = ld(p)
    assert d.joint_names == ("base", "tip") and d.tendon_names == ("a", "b", "c")
    assert main(["check", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["joint_names"] == ["base", "tip"] and out["tendon_names"] == ["a", "b", "c"]
    assert main(["check", str(p)]) == 0
    assert "{a} {b} {c}" in capsys.readouterr().out
    # tendons as an integer is still the count; both spellings of the names at once are refused
    p.write_text('structure_matrix = [[1, 1, -2], [-1, 1, 0]]\ntendons = 3\ntendon_names = ["a", "b", "c"]\n')
    assert ld(p).tendon_names == ("a", "b", "c")
    p.write_text('structure_matrix = [[1, 1, -2], [-1, 1, 0]]\ntendons = ["a", "b", "c"]\ntendon_names = ["a", "b", "c"]\n')
    with pytest.raises(InputError, match="give the names once"):
        ld(p)
    p.write_text('structure_matrix = [[1, 1, -2], [-1, 1, 0]]\njoints = 2\n')
    with pytest.raises(InputError, match="joints must be a list of names"):
        ld(p)
    p.write_text('structure_matrix = [[1, 1, -2], [-1, 1, 0]]\ntendons = ["a", "b"]\n')
    with pytest.raises(InputError, match="2 names but there are 3"):
        ld(p)


TWO_JOINTS_ONE_PULL = """<mujoco><compiler angle="radian"/><worldbody><body><joint name="a" type="hinge" axis="0 1 0" range="-1 1"/>
<geom size=".1"/><body pos=".3 0 0"><joint name="s" type="slide" axis="1 0 0"/><geom size=".05"/></body></body>
</worldbody><tendon><fixed name="f"><joint joint="a" coef="1"/><joint joint="s" coef="1"/></fixed>
<fixed name="g"><joint joint="a" coef="-1"/></fixed></tendon>
<actuator><motor name="m" tendon="f" gear="-1" ctrlrange="0 1"/><motor name="n" tendon="g" gear="-1" ctrlrange="0 1"/>
</actuator><keyframe><key name="bent" qpos="0.5 0.01"/></keyframe></mujoco>"""


def test_more_guards(tmp_path, capsys):
    p = tmp_path / "two.xml"
    p.write_text(TWO_JOINTS_ONE_PULL)
    # a keyframe is a posture; an unlimited slide is fine at a posture but not for a workspace
    r = check_model(p, keyframe="bent")
    assert r.posture == {"a": 0.5, "s": 0.01} and r.keyframe == "bent"
    with pytest.raises(InputError, match="slide joint s has no range"):
        check_model(p, workspace=True, samples=8)
    # fewer pulling elements than joints in the sub-chain
    q = tmp_path / "one.xml"
    q.write_text(TWO_JOINTS_ONE_PULL.replace('<motor name="n" tendon="g" gear="-1" ctrlrange="0 1"/>', ""))
    with pytest.raises(InputError, match="2 joints but only 1 pulling elements"):
        check_model(q)
    # --joints naming a joint nothing crosses
    z = tmp_path / "zero.xml"
    z.write_text(TWO_JOINTS_ONE_PULL.replace('<joint joint="s" coef="1"/>', ""))
    with pytest.raises(InputError, match="no pulling element has a moment arm"):
        check_model(z, joints="s")
    with pytest.raises(InputError, match="give a finite number"):
        check_model(p, posture="a=nan")
    with pytest.raises(InputError, match="unknown model type"):
        M.load_model_file(tmp_path / "x.txt") if (tmp_path / "x.txt").write_text("x") else None
    nojoint = tmp_path / "nojoint.xml"
    nojoint.write_text("<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>")
    with pytest.raises(InputError, match="no hinge or slide joint"):
        M.read_model(nojoint)


@pytest.mark.parametrize("args,msg", [
    (["--workspace", "--samples", "2000000"], "expected 1 to 1,000,000 postures"),
    (["--workspace", "--samples", "10", "--grid", "3"], "give one of them"),
    (["--workspace", "--time-limit", "0"], "positive number of seconds"),
])
def test_workspace_flag_guards(args, msg, capsys):
    assert main(["check", str(FINGER), *args]) == 2
    assert msg in capsys.readouterr().err


def test_model_flags_need_a_model_and_big_models_need_lp(capsys):
    assert main(["check", str(ROOT / "problems" / "fig2.toml"), "--posture", "a=1"]) == 2
    assert "needs a MuJoCo model" in capsys.readouterr().err
    assert main(["check", str(HAND), "--method", "exact"]) == 2
    assert "use --method lp or auto" in capsys.readouterr().err
    assert main(["check", str(HAND), "--all-fatal"]) == 2
    assert "drop --all-fatal" in capsys.readouterr().err
    # a workspace past the exact test runs the LP method per posture (capacities not computed)
    assert main(["check", str(HAND), "--workspace", "--samples", "2", "--json"]) == 0
    import json
    ws = json.loads(capsys.readouterr().out)["workspace"]
    assert ws["method"] == "lp" and ws["postures"] == 2 and ws["capacity_min"] is None


def test_rounding_noise_in_ten_J_is_zero(mixed):
    """pull_t runs from body a to body b: its length does not depend on joint a (MuJoCo gives ~1e-17)."""
    B = mixed.structure_matrix(np.array([0.3, 0.2, 0.0]))
    raw = M.actuator_moment(mixed.model, mixed.data)[mixed.elements[0].actuator, 0]
    assert abs(raw) < 1e-15
    assert B[0, 0] == 0.0


def test_progress_bar_only_on_a_terminal():
    import io

    from synth.models.workspace import Progress

    class TTY(io.StringIO):
        def isatty(self):
            return True
    s = TTY()
    bar = Progress(100, "workspace", s)
    bar(100)
    bar.done()
    assert "100/100" in s.getvalue()
    quiet = io.StringIO()
    Progress(100, "workspace", quiet)(100)
    assert quiet.getvalue() == ""


def test_lp_method_prints_nothing_to_stdout():
    """HiGHS prints a banner on fd 1 when its first model is made; --json output must stay clean."""
    import subprocess
    import sys
    code = "from synth.analysis.lp import analyse_lp; r = analyse_lp([[1, -1, 2], [0, 1, -1]])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == ""


def test_lp_workspace_postures_agree_with_one_lp_per_failure_set():
    from synth.analysis.lp import _lp_controllable
    from synth.models.workspace import lp_posture
    tm = M.read_model(HAND)
    rows = list(range(23))
    from synth.models.workspace import sample_postures
    Q, _, _ = sample_postures(tm, rows, tm.posture(), samples=3)
    Bs = tm.structure_matrices(np.vstack([tm.posture()[None], Q]))
    for B in Bs:
        level, single = lp_posture(B, 0.0, 1.0)
        ref, _, _ = lp_per_failure_set(B, max_level=1)
        assert level == min(ref, 1) or (level >= 1 and ref >= 1)
        if level == 0:
            alone = [not _lp_controllable(B, [k for k in range(39) if k != j]) for j in range(39)]
            assert single.tolist() == alone
        else:
            assert not single.any()


def test_compiled_mjb_and_a_floating_base(tmp_path):
    # .mjb: the compiled model gives the same matrix
    tm = M.read_model(FINGER)
    mjb = tmp_path / "finger.mjb"
    mujoco.mj_saveModel(tm.model, str(mjb), None)
    assert np.array_equal(check_model(mjb).matrix, check_model(FINGER).matrix)
    # a free joint above the finger: its tendons lie inside the floating body, zero moment arms there
    xml = FINGER.read_text()
    xml = xml.replace('<body name="proximal"', '<body name="base" pos="0 0 0.1"><freejoint name="float"/>'
                      '<geom size="0.005"/><body name="proximal"', 1)
    xml = xml.replace("  </worldbody>", "  </body>\n  </worldbody>", 1)
    # sites on the world move onto the floating base so that every tendon lies inside it
    xml = xml.replace('<geom type="box" pos="-0.02 0 0" size="0.02 0.01 0.01"/>', "")
    lines = xml.splitlines()
    world_sites = [ln for ln in lines if ln.startswith("    <site")]
    xml = "\n".join(ln for ln in lines if not ln.startswith("    <site"))
    xml = xml.replace('<geom size="0.005"/>', '<geom size="0.005"/>' + "".join(s.strip() for s in world_sites), 1)
    p = tmp_path / "floating.xml"
    p.write_text(xml)
    r = check_model(p)
    assert any(x.name == "float" and x.what == "joint" for x in r.model.left_out)
    assert np.allclose(r.matrix, check_model(FINGER).matrix, atol=1e-12)
    assert r.fault_tolerance == 1


def test_missing_mujoco_is_one_line(monkeypatch, capsys):
    import builtins
    real = builtins.__import__

    def no_mujoco(name, *a, **k):
        if name == "mujoco":
            raise ImportError("No module named 'mujoco'")
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", no_mujoco)
    assert main(["check", str(FINGER)]) == 2
    err = capsys.readouterr().err
    assert "needs the mujoco package: pip install mujoco" in err and err.count("\n") == 1


ONE_TENDON = """<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 1 0" range="-1 1"/><geom size=".1"/>
</body></worldbody><tendon><fixed name="t"><joint joint="a" coef="1"/></fixed></tendon>
<actuator>{}</actuator></mujoco>"""


@pytest.mark.parametrize("act,expect", [
    ('<general name="x" tendon="t" gear="-1" dyntype="filter" dynprm="0.1" ctrlrange="0 1"/>', +1),
    ('<general name="x" tendon="t" gear="1" dyntype="filter" dynprm="0.1" ctrlrange="-1 0"/>', -1),
    ('<general name="x" tendon="t" gear="-1" dyntype="integrator" actlimited="true" actrange="0 2"/>', +1),
    ('<general name="x" tendon="t" gear="-1" dyntype="integrator"/>', "bidirectional"),
    ('<general name="x" tendon="t" gear="-1" gainprm="-2" ctrlrange="-1 0"/>', +1),
    ('<general name="x" tendon="t" gear="-1" gainprm="0" ctrlrange="0 1"/>', "force is always 0"),
    ('<motor name="x" tendon="t" gear="0" ctrlrange="0 1"/>', "gear is 0"),
    ('<position name="x" tendon="t" kp="5" gear="-1" forcelimited="true" forcerange="0 3"/>', +1),
    ('<motor name="x" tendon="t" gear="-1" ctrlrange="-1 1" forcelimited="true" forcerange="-2 0"/>', "pushes"),
])
def test_force_sign_rules(act, expect, tmp_path):
    """Each rule of force_signs, checked against MuJoCo's own actuator force at an allowed control."""
    p = tmp_path / "one.xml"
    p.write_text(ONE_TENDON.format(act))
    if isinstance(expect, str):          # left out, and the reason says why
        with pytest.raises(InputError, match="no pulling elements.*" + expect):
            M.read_model(p)
        return
    tm = M.read_model(p)
    e = tm.elements[0]
    assert e.force_sign == expect
    # MuJoCo agrees: drive the actuator as hard as its ranges allow and look at the force's sign
    m, d = tm.model, tm.data
    lo, hi = m.actuator_ctrlrange[0] if m.actuator_ctrllimited[0] else (-1.0, 1.0)
    for c in (lo, hi):
        d.ctrl[:] = c
        if m.na:
            d.act[:] = m.actuator_actrange[0][1] if m.actuator_actlimited[0] else c
        d.qpos[:] = 0.3
        mujoco.mj_forward(m, d)
        f = d.actuator_force[0]
        assert f * expect >= -1e-12


def test_posture_in_degrees(tmp_path):
    r = check_model(FINGER, posture="mcp=30deg,pip=0.2")
    assert r.posture["mcp"] == pytest.approx(np.pi / 6) and r.posture["pip"] == 0.2
    assert np.array_equal(r.matrix, check_model(FINGER, posture=f"mcp={np.pi / 6!r},pip=0.2").matrix)
    p = tmp_path / "two.xml"
    p.write_text(TWO_JOINTS_ONE_PULL)
    with pytest.raises(InputError, match="slide joint; give its value in metres"):
        check_model(p, posture="s=3deg")


def test_faults_past_what_the_model_can_lose_are_refused_not_capped(capsys):
    """7 pulling elements on 3 joints can lose at most 4; --faults 5 was quietly analysed as 1."""
    with pytest.raises(InputError, match="at most 4"):
        check_model(FINGER, faults=5)
    assert check_model(FINGER, faults=4).analysis.fault_tolerance <= 4
    assert main(["check", str(FINGER), "--faults", "5"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("synth: error: --faults: 5 is impossible") and len(err.splitlines()) == 1
