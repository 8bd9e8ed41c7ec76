"""Valid inputs no other test lists, each re-checked independently of synth's analysis code."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog

from synth.cli.main import main


def _positively_spans(B: np.ndarray) -> bool:
    """Rank n and some ξ ≥ 1 with Bξ = 0 (an LP, not synth's hyperplane test)."""
    n, m = B.shape
    if np.linalg.matrix_rank(B) < n:
        return False
    res = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m, method="highs")
    return res.status == 0


@pytest.mark.parametrize("matrix", ["0.3 -0.2 -0.53; 0.3 -0.2 -0.97",
                                    "0.1 -0.066667 -0.13; 0.1 -0.066667 -0.59",
                                    "1 -1 2; 2 -2 4"])
def test_exported_degenerate_design_reads_back_with_the_same_verdict(tmp_path, capsys, matrix):
    """Columns 1 and 2 are exactly antiparallel: not controllable (a half-plane), and MuJoCo's
    ~1e-16 rounding of the exported pulleys must not make the model 'controllable'."""
    pytest.importorskip("mujoco")
    B = np.array([[float(x) for x in r.split()] for r in matrix.split(";")])
    assert not _positively_spans(B)
    xml = tmp_path / "d.xml"
    assert main(["export", "--matrix", matrix, "--mjcf", str(xml)]) == 0
    capsys.readouterr()
    assert main(["check", "--matrix", matrix, "--json"]) == 0
    from_matrix = json.loads(capsys.readouterr().out)
    assert main(["check", str(xml), "--json"]) == 0
    from_model = json.loads(capsys.readouterr().out)
    assert np.allclose(from_model["structure_matrix"], B, rtol=1e-12, atol=0)
    for key in ("controllable", "fault_tolerance", "rank"):
        assert from_model[key] == from_matrix[key], key
    assert from_model["controllable"] is False


def test_sub_chain_at_a_bent_posture_leaves_out_tendons_with_only_rounding_on_it(capsys):
    """--joints mcp at pip=1: tendon t3 does not cross mcp, but MuJoCo's ten_J gives it ~1e-19 there;
    that is rounding (its real moment arms, on pip and dip, are 1e-3), not a 1e-19 moment arm."""
    mujoco = pytest.importorskip("mujoco")
    from pathlib import Path
    xml = str(Path(__file__).resolve().parent.parent / "problems" / "finger_3joint.xml")
    assert main(["check", xml, "--joints", "mcp", "--posture", "pip=1", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    # independently: -dL/dq_mcp by central differences of MuJoCo's tendon lengths
    m = mujoco.MjModel.from_xml_path(xml)
    d = mujoco.MjData(m)
    q = m.qpos0.copy()
    q[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "pip")]] = 1.0
    a = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "mcp")]
    h = 1e-6
    lengths = []
    for s in (h, -h):
        qq = q.copy()
        qq[a] += s
        d.qpos[:] = qq
        mujoco.mj_forward(m, d)
        lengths.append(d.ten_length.copy())
    arm = -(lengths[0] - lengths[1]) / (2 * h)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, t) for t in range(m.ntendon)]
    crossing = [nm for nm, b in zip(names, arm) if abs(b) > 1e-8]
    assert got["tendon_names"] == crossing
    assert np.allclose(got["structure_matrix"][0], [arm[names.index(nm)] for nm in crossing], rtol=1e-6)


@pytest.mark.parametrize("radius_min", ["0.3", "0.9"])
def test_one_joint_with_a_radius_floor_is_designed(tmp_path, capsys, radius_min):
    """1 joint, 4 tendons, 1 fault, every pulley in [radius_min, 1]: (1, 1, -1, -1) does it, but the
    realiser kept each entry on the side of its random start (|b| >= r_min cannot cross 0), and
    with one joint the entries are the pattern's minors: 'no matrix found'."""
    import tomllib
    out = tmp_path / "d.toml"
    assert main(["solve", "--dof", "1", "--tendons", "4", "--faults", "1", "--radius-min", radius_min,
                 "--time-limit", "30", "--quiet", "-o", str(out)]) == 0
    capsys.readouterr()
    B = np.array(tomllib.loads(out.read_text())["structure_matrix"], dtype=float)
    assert B.shape == (1, 4)
    assert (np.abs(B) >= float(radius_min) - 1e-12).all() and (np.abs(B) <= 1 + 1e-12).all()
    for k in range(4):       # still positively spanning after any one tendon breaks
        assert _positively_spans(np.delete(B, k, axis=1))
