"""The pulley-routed export: MuJoCo's own moment arms equal B over the joint range.

Every moment arm here is read from MuJoCo (``ten_J``, ``actuator_moment`` after
``mj_forward``, and finite differences of ``ten_length``), never from B; B only
appears on the other side of the comparison. A purpose-broken export (a pulley
on the wrong side, a wrong radius, a zero entry not through the axis) must be
caught by the same comparison.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

mujoco = pytest.importorskip("mujoco")

from synth import load_design  # noqa: E402
from synth.cli.main import main  # noqa: E402
from synth.errors import InputError  # noqa: E402
from synth.pipeline.solve import solve  # noqa: E402
from synth.problem.design import write_design  # noqa: E402
from synth.report.mjcf import (  # noqa: E402
    MAX_JOINT_RANGE_DEG,
    WRAP_HALF_ANGLE_DEG,
    ChainGeometry,
    default_scale,
    exported_names,
    model_scale,
    moment_arms,
    to_mjcf,
)

ROOT = Path(__file__).parent.parent
PROBLEMS = sorted(p.stem for p in (ROOT / "problems").glob("*.toml"))
#: MuJoCo evaluates the wrap in double precision: arms agree to ~1e-15 relative; 1e-9 of the
#: largest entry is far above that noise and far below any geometric error (a wrong side is 2|b|).
REL = 1e-9


def postures(n, k, rng, limit_deg):
    """k postures over the joint range: the corners ±limit on every joint plus uniform samples."""
    lim = math.radians(limit_deg)
    corners = [np.full(n, s * lim) for s in (-1, 1)] + [np.where(np.arange(n) % 2, lim, -lim)]
    return np.vstack(corners + [rng.uniform(-lim, lim, size=(k, n))])


def worst_arm_error(xml, B, qs, scale=None):
    """max over postures of |MuJoCo arm − B| for the geometric arm (÷ scale) and the actuator moment."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    S = model_scale(model) if scale is None else scale
    worst = 0.0
    for q in qs:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        geo = moment_arms(model, data) / S
        act = moment_arms(model, data, per_actuator=True)
        worst = max(worst, float(np.abs(geo - B).max()), float(np.abs(act - B).max()))
    return worst


def fd_arms(xml, q, h=1e-6):
    """−∂L/∂q by central differences of MuJoCo's tendon lengths (independent of ten_J)."""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    cols = []
    for i in range(model.nq):
        Ls = []
        for s in (1, -1):
            data.qpos[:] = q
            data.qpos[i] += s * h
            mujoco.mj_forward(model, data)
            Ls.append(data.ten_length.copy())
        cols.append(-(Ls[0] - Ls[1]) / (2 * h))
    return np.array(cols), model_scale(model)


@pytest.mark.parametrize("name", PROBLEMS)
def test_mujoco_moment_arms_equal_B_over_the_joint_range(name):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    B = d.as_array()
    xml = to_mjcf(d)
    model = mujoco.MjModel.from_xml_string(xml)
    assert (model.nq, model.ntendon, model.nu) == (d.dof, d.tendons, d.tendons)
    # the exported range is at least ±60° and it is what we sample
    assert np.all(model.jnt_range[:, 1] >= math.radians(60)) and np.all(model.jnt_range[:, 0] <= -math.radians(60))
    qs = postures(d.dof, 40, np.random.default_rng(1), 90.0)
    assert worst_arm_error(xml, B, qs) <= REL * max(1.0, np.abs(B).max())
    # lengths, not the Jacobian: finite differences at a bent posture agree too
    fd, S = fd_arms(xml, qs[-1])
    assert np.allclose(fd / S, B, atol=1e-6 * max(1.0, np.abs(B).max()))


@pytest.mark.parametrize("dof,tendons", [(2, 5), (3, 7)])
def test_solve_outputs_are_routed_exactly(dof, tendons):
    r = solve(dof, tendons, seed=1)
    assert r.ok
    d = r.design()
    qs = postures(dof, 30, np.random.default_rng(dof), 90.0)
    assert worst_arm_error(to_mjcf(d), d.as_array(), qs) <= REL


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 4).flatmap(lambda n: st.tuples(
    st.just(n), st.integers(n + 1, 7), st.integers(0, 2**32 - 1))))
def test_random_matrices_with_zeros_route_exactly(nms):
    # random signs, magnitudes over two decades and zero entries anywhere (whole zero columns too)
    n, m, seed = nms
    rng = np.random.default_rng(seed)
    B = rng.choice([-1, 1], size=(n, m)) * 10 ** rng.uniform(-1, 1, size=(n, m))
    B = np.round(np.where(rng.random((n, m)) < 0.3, 0.0, B), 6)
    qs = postures(n, 8, rng, 90.0)
    assert worst_arm_error(to_mjcf(B.tolist()), B, qs) <= REL * max(1.0, np.abs(B).max())


def test_a_purpose_broken_export_is_caught():
    d = load_design(ROOT / "problems" / "paper_3dof.toml")
    B = d.as_array()
    good = to_mjcf(d)
    qs = postures(3, 20, np.random.default_rng(5), 90.0)
    assert worst_arm_error(good, B, qs) <= REL
    # (a) pulley 2 of tendon 1 (b = -2) on the wrong side: its side site mirrored to +z
    site = re.search(r'<site name="t1_side2" pos="([^ ]+) ([^ ]+) ([^"]+)"/>', good)
    assert site and float(site.group(3)) < 0
    wrong_side = good.replace(site.group(0), site.group(0).replace(f" {site.group(3)}\"", f" {-float(site.group(3))!r}\""))
    assert wrong_side != good
    assert worst_arm_error(wrong_side, B, qs) > 1.0          # the entry −2 reads +2
    # (b) pulley 1 of tendon 2 (b = 1) with a radius 20 % too small
    S = default_scale(d)
    geom = re.search(r'<geom name="pulley1_2" type="cylinder" size="([^ ]+) ', good)
    assert geom and float(geom.group(1)) == pytest.approx(S * 1.0)
    wrong_radius = good.replace(geom.group(0), geom.group(0).replace(geom.group(1), repr(0.8 * S)))
    assert worst_arm_error(wrong_radius, B, qs) == pytest.approx(0.2, rel=1e-6)
    # (c) a zero entry (b_13 = 0) routed off the axis: the pass-through site moved up by one radius
    ax = re.search(r'<site name="t3_axis1" pos="0 ([^ ]+) 0"/>', good)
    assert ax
    off_axis = good.replace(ax.group(0), f'<site name="t3_axis1" pos="0 {ax.group(1)} {S!r}"/>')
    assert worst_arm_error(off_axis, B, qs) > 0.05


def test_contact_is_lost_only_beyond_the_exported_range():
    # the geometry claims contact to 180 − 2β degrees: just inside it the arms are exact, well
    # beyond it (tendon lifted off its pulley) they are not — so the sampled range is what matters
    B = np.array([[1.0, -1.0, 0.5], [0.5, 1.0, -1.0]])
    xml = to_mjcf(B.tolist())
    edge = 180 - 2 * WRAP_HALF_ANGLE_DEG
    assert MAX_JOINT_RANGE_DEG < edge
    inside = [np.radians([s * (edge - 1), 0.0]) for s in (-1, 1)]
    assert worst_arm_error(xml, B, inside) <= REL
    beyond = [np.radians([s * (edge + 25), 0.0]) for s in (-1, 1)]
    assert worst_arm_error(xml, B, beyond) > 1e-3


def test_routing_holds_at_the_largest_joint_range():
    # every corner of the largest allowed range (both signs, every joint): the wrap side stays right
    B = np.array([[1.0, -1.0, 0.5, -2.0], [0.5, 1.0, -1.0, 0.0], [-1.0, 0.0, 1.0, 2.0]])
    xml = to_mjcf(B.tolist(), geometry=ChainGeometry(joint_range=MAX_JOINT_RANGE_DEG))
    lim = math.radians(MAX_JOINT_RANGE_DEG)
    corners = np.array([[a, b, c] for a in (-lim, lim) for b in (-lim, lim) for c in (-lim, lim)])
    assert worst_arm_error(xml, B, corners) <= REL * 2


def test_scale_and_geometry_options():
    B = [[1, -2, 0.5], [0, 1, -1]]
    xml = to_mjcf(B, scale=0.01, geometry=ChainGeometry(joint_range=70))
    model = mujoco.MjModel.from_xml_string(xml)
    assert model_scale(model) == 0.01
    assert np.allclose(model.jnt_range, np.radians([[-70, 70]] * 2))
    assert worst_arm_error(xml, np.array(B, float), postures(2, 10, np.random.default_rng(0), 70)) <= REL
    # the default scale makes the largest pulley a quarter of the link
    assert default_scale(B, ChainGeometry(link_length=0.2)) == pytest.approx(0.25 * 0.2 / 2)
    with pytest.raises(InputError, match="scale"):
        to_mjcf(B, scale=0.1)                                # a 0.2 m pulley on a 0.1 m link
    with pytest.raises(InputError, match="scale"):
        to_mjcf(B, scale=-1.0)
    with pytest.raises(InputError, match="joint_range"):
        to_mjcf(B, geometry=ChainGeometry(joint_range=MAX_JOINT_RANGE_DEG + 1))
    with pytest.raises(InputError, match="tendon_model"):
        to_mjcf(B, tendon_model="ropes")


def test_exported_names_are_the_model_names():
    d = load_design(ROOT / "problems" / "fig2.toml")
    for kind in ("pulley", "fixed"):
        model = mujoco.MjModel.from_xml_string(to_mjcf(d, tendon_model=kind))
        names = exported_names(d.dof, d.tendons)
        assert [model.joint(i).name for i in range(model.njnt)] == names["joints"]
        assert [model.tendon(j).name for j in range(model.ntendon)] == names["tendons"]
        assert [model.actuator(j).name for j in range(model.nu)] == names["actuators"]
        # actuator j drives tendon j
        assert list(model.actuator_trnid[:, 0]) == list(range(d.tendons))


def test_cli_export_pulley_default_fixed_option_and_errors(tmp_path, capsys):
    out = tmp_path / "chain.xml"
    assert main(["export", str(ROOT / "problems" / "fig2.toml"), "--mjcf", str(out)]) == 0
    assert "spatial tendons on pulleys" in capsys.readouterr().out
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.ntendon == 5 and model_scale(model) == pytest.approx(default_scale(load_design(
        ROOT / "problems" / "fig2.toml")))
    assert main(["export", str(ROOT / "problems" / "fig2.toml"), "--mjcf", str(out), "--tendon-model", "fixed",
                 "--json"]) == 0
    assert '"tendon_model": "fixed"' in capsys.readouterr().out
    assert "<fixed " in out.read_text()
    # bad scale: one-line error, exit 2, the file is not written
    bad = tmp_path / "bad.xml"
    assert main(["export", str(ROOT / "problems" / "fig2.toml"), "--mjcf", str(bad), "--scale", "5"]) == 2
    err = capsys.readouterr().err
    assert "--scale" in err and err.count("\n") == 1 and not bad.exists()
    assert main(["export", str(ROOT / "problems" / "fig2.toml"), "--mjcf", str(bad), "--tendon-model", "fixed",
                 "--scale", "0.01"]) == 2
    assert "--scale" in capsys.readouterr().err and not bad.exists()


def _check_json(argv, capsys):
    import json
    assert main(["check", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("source", ["fig2", "paper_3dof", "solve"])
def test_round_trip_check_of_the_exported_model(source, tmp_path, capsys):
    # synth check reads the exported pulley model back through MuJoCo (issue 10's reader) and must find
    # the design's level and capacity — at the straight posture and at every sampled posture
    from synth.analysis.capacity import capacity_profile
    from synth.signs.chirotope import fault_tolerance_from_signs
    from synth.signs.minors import compute_minors

    if source == "solve":
        r = solve(2, 5, seed=2)
        assert r.ok
        d = r.design()
    else:
        d = load_design(ROOT / "problems" / f"{source}.toml")
    B = d.as_array()
    level = fault_tolerance_from_signs(compute_minors([list(x) for x in d.matrix]).signs, d.dof, d.tendons)
    cap = capacity_profile(B, d.limits.tension_min, d.limits.tension_max, level).fault_tolerant_capacity
    xml, toml = tmp_path / "exported.xml", tmp_path / "design.toml"
    write_design(d, toml)
    assert main(["export", str(toml), "--mjcf", str(xml)]) == 0
    capsys.readouterr()
    js = _check_json([str(xml), "--faults", str(level), "--tension-min", str(d.limits.tension_min),
                      "--tension-max", str(d.limits.tension_max)], capsys)
    assert js["tendon_names"] == exported_names(d.dof, d.tendons)["tendons"]
    assert np.allclose(js["structure_matrix"], B, rtol=0, atol=1e-12 * max(1.0, np.abs(B).max()))
    assert js["fault_tolerance"] == level
    assert js["fault_tolerant_capacity"] == pytest.approx(cap, rel=1e-9)
    w = _check_json([str(xml), "--workspace", "--samples", "32", "--faults", str(level), "--tension-min",
                     str(d.limits.tension_min), "--tension-max", str(d.limits.tension_max)], capsys)["workspace"]
    assert w["complete"] and w["postures"] == 32
    assert w["lowest_level"] == level and w["level_fractions"] == {str(level): 1.0}
    assert w["fault_tolerant_capacity_min"] == pytest.approx(cap, rel=1e-9)


def test_per_tendon_strengths_become_each_motors_range(tmp_path):
    """A design file with one tension_max per tendon exports each motor with its own ctrl/force range,
    read back from the compiled model (not from the XML text)."""
    import mujoco

    out = tmp_path / "pf.xml"
    assert main(["export", str(ROOT / "problems" / "planar_finger.toml"), "--mjcf", str(out)]) == 0
    d = load_design(ROOT / "problems" / "planar_finger.toml")
    hi = np.array(d.limits.tension_max, dtype=float)
    lo = np.broadcast_to(np.asarray(d.limits.tension_min, dtype=float), hi.shape)
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == len(hi)
    assert np.array_equal(model.actuator_ctrlrange[:, 1], hi) and np.array_equal(model.actuator_ctrlrange[:, 0], lo)
    assert np.array_equal(model.actuator_forcerange[:, 1], hi)
    assert len(set(hi.tolist())) > 1          # the precondition: the strengths differ between tendons
