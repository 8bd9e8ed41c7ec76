"""MuJoCo confirms the physics: exported tendons produce B ξ, tensions hold a loaded chain after a break.

Every check here runs on both tendon models (``pulley``, the default, where
MuJoCo wraps the tendons on pulleys itself, and ``fixed``) and fails if the
export's sign convention, its limits, or the tension distribution is wrong
(``test_a_wrong_export_or_distribution_is_caught`` shows it on purpose). The
pulley geometry itself is tested over the joint range in ``test_pulley.py``.
"""
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from synth import load_design  # noqa: E402
from synth.analysis.capacity import capacity_profile  # noqa: E402
from synth.analysis.tensions import distribute  # noqa: E402
from synth.cli.main import main  # noqa: E402
from synth.report.mjcf import ChainGeometry, break_tendons, model_scale, to_mjcf  # noqa: E402

ROOT = Path(__file__).parent.parent
CASES = {"fig2": [0.4, -0.3], "paper_3dof": [0.3, -0.4, 0.5]}   # 1-fault-tolerant designs and a pose
MODELS = ("pulley", "fixed")


def load(xml):
    model = mujoco.MjModel.from_xml_string(xml)
    return model, mujoco.MjData(model)


def ft_capacity(d):
    L = d.limits
    return capacity_profile(d.as_array(), L.tension_min, L.tension_max, 1).fault_tolerant_capacity


def joint_forces(model, data, tensions):
    data.ctrl[:] = tensions
    mujoco.mj_forward(model, data)
    return data.qfrc_actuator.copy()


def check_torques_after_each_break(d, xml, torques_per_break):
    """Largest |qfrc_actuator − τ| over every single break and requested torque."""
    worst = 0.0
    for j in range(d.tendons):
        model, data = load(xml)
        break_tendons(model, [j])
        for tau in torques_per_break:
            r = distribute(d, tau, broken=[j])
            assert r.feasible, (j, tau, r.message)
            worst = max(worst, float(np.abs(joint_forces(model, data, r.tensions) - tau).max()))
    return worst


def directions(n, k, rng):
    v = rng.normal(size=(k, n))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("kind", MODELS)
@pytest.mark.parametrize("name", CASES)
def test_exported_tendons_have_moment_arms_B_and_pull(name, kind):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    B = d.as_array()
    model, data = load(to_mjcf(d, tendon_model=kind))
    S = model_scale(model) if kind == "pulley" else 1.0   # metres per unit of B (pulley radii S|b_ij|)
    assert (model.nq, model.ntendon, model.nu) == (d.dof, d.tendons, d.tendons)
    # unit tension on tendon j gives joint torques b_j (column j of B)
    for j in range(d.tendons):
        e = np.zeros(d.tendons)
        e[j] = 1.0
        assert np.allclose(joint_forces(model, data, e), B[:, j], atol=1e-12)
        assert data.actuator_force[j] == pytest.approx(1.0)
    # MuJoCo's tendon length is the physical one: turning the joints along τ = b_j shortens tendon j
    q = np.array(CASES[name])
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    L0 = data.ten_length.copy()
    for i in range(d.dof):
        data.qpos[:] = q
        data.qpos[i] += 1e-3
        mujoco.mj_forward(model, data)
        assert np.allclose((data.ten_length - L0) / 1e-3, -S * B[i, :], atol=1e-9)
    # tendons only pull and never exceed the limit: MuJoCo clamps the control to [t_min, t_max]
    lo, hi = d.limits.tension_min, d.limits.tension_max
    joint_forces(model, data, np.full(d.tendons, -1.0))
    assert np.allclose(data.actuator_force, lo)
    joint_forces(model, data, np.full(d.tendons, 3.0 * hi))
    assert np.allclose(data.actuator_force, hi)


@pytest.mark.parametrize("kind", MODELS)
@pytest.mark.parametrize("name", CASES)
def test_after_each_break_mujoco_produces_the_requested_torques(name, kind):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    rng = np.random.default_rng(7)
    # torques inside the fault-tolerant capacity ball: producible after any one break
    torques = 0.9 * ft_capacity(d) * directions(d.dof, 6, rng)
    assert check_torques_after_each_break(d, to_mjcf(d, tendon_model=kind), torques) < 1e-9


@pytest.mark.parametrize("kind", MODELS)
def test_a_broken_tendon_really_carries_nothing(kind):
    # with tendon 1 of Fig. 2 cut, a control on it changes nothing; unbroken, it does
    d = load_design(ROOT / "problems" / "fig2.toml")
    model, data = load(to_mjcf(d, tendon_model=kind))
    x = np.array([0.5, 0.1, 0.1, 0.1, 0.1])
    before = joint_forces(model, data, x)
    break_tendons(model, [0])
    after = joint_forces(model, data, x)
    assert np.allclose(before - after, 0.5 * d.as_array()[:, 0])


def _hold(d, xml, q0, j, tensions, seconds=1.0):
    model, data = load(xml)
    break_tendons(model, [j])
    data.qpos[:] = q0
    data.ctrl[:] = tensions
    dev = 0.0
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
        dev = max(dev, float(np.abs(data.qpos - q0).max()))
    return dev


def _gravity_setup(d, q0, kind="pulley"):
    """Link mass such that gravity at q0 needs half the fault-tolerant capacity; the model and τ_g."""
    model, data = load(to_mjcf(d, geometry=ChainGeometry(link_mass=1.0), tendon_model=kind))
    data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    mass = 0.5 * ft_capacity(d) / np.linalg.norm(data.qfrc_bias)
    xml = to_mjcf(d, geometry=ChainGeometry(link_mass=mass), tendon_model=kind)
    model, data = load(xml)
    data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    return xml, data.qfrc_bias.copy()


@pytest.mark.parametrize("kind", MODELS)
@pytest.mark.parametrize("name", CASES)
def test_gravity_loaded_chain_is_held_after_each_break(name, kind):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    q0 = np.array(CASES[name])
    xml, tau_g = _gravity_setup(d, q0, kind)
    for j in range(d.tendons):
        r = distribute(d, tau_g, broken=[j])     # gravity compensation without tendon j
        assert r.feasible and r.tensions[j] == 0.0
        held = _hold(d, xml, q0, j, r.tensions)
        assert held < 1e-6, (j, held)            # open loop, 1 s, unstable equilibrium: stays put
        # the same chain with no tension at all falls: the test is not vacuous
        assert _hold(d, xml, q0, j, np.zeros(d.tendons), seconds=0.3) > 0.05


def test_a_wrong_export_or_distribution_is_caught():
    d = load_design(ROOT / "problems" / "fig2.toml")
    rng = np.random.default_rng(3)
    torques = 0.9 * ft_capacity(d) * directions(2, 4, rng)
    good = to_mjcf(d, tendon_model="fixed")
    assert check_torques_after_each_break(d, good, torques) < 1e-9
    # (a) the sign convention flipped: coef = +b_ij with gear −1 makes every torque −τ
    flipped = good.replace('coef="-', 'coef="@').replace('coef="', 'coef="-').replace('coef="-@', 'coef="')
    assert flipped != good
    assert check_torques_after_each_break(d, flipped, torques) > 1e-3
    # (b) tendons allowed to push is caught by the clamp test above; here: limits too tight
    tight = good.replace('ctrlrange="0 1"', 'ctrlrange="0 0.05"')
    assert check_torques_after_each_break(d, tight, torques) > 1e-3
    # (c) a distribution that ignores the break (tensions for the intact design)
    q0 = np.array(CASES["fig2"])
    xml, tau_g = _gravity_setup(d, q0)
    intact = distribute(d, tau_g)
    relied = [j for j in range(d.tendons) if intact.tensions[j] > 1e-6]
    assert relied                                # the intact distribution uses some tendons...
    for j in relied:                             # ...and when one of them breaks, the chain moves
        assert _hold(d, xml, q0, j, intact.tensions, seconds=0.5) > 1e-3


def test_cli_export_writes_a_loadable_model(tmp_path, capsys):
    out = tmp_path / "chain.xml"
    assert main(["export", str(ROOT / "problems" / "paper_3dof.toml"), "--mjcf", str(out),
                 "--link-mass", "0.02"]) == 0
    text = capsys.readouterr().out
    assert "wrote" in text and "MuJoCo" in text
    model = mujoco.MjModel.from_xml_path(str(out))
    assert (model.nq, model.ntendon, model.nu) == (3, 7, 7)
    assert np.allclose(model.body_mass[1:], 0.02)
    assert main(["export", str(ROOT / "problems" / "fig2.toml"), "--mjcf", str(out),
                 "--link-mass", "-1"]) == 2
    assert "link-mass" in capsys.readouterr().err


def full_inertia(model, data, M):
    try:                                   # MuJoCo ≥ 3.3: mj_fullM(m, d, dst)
        mujoco.mj_fullM(model, data, M)
    except TypeError:                      # older: mj_fullM(m, dst, qM)
        mujoco.mj_fullM(model, M, data.qM)


def test_chain_moves_to_a_new_pose_under_tension_control_after_a_break():
    # computed-torque control through the tendons, with the worst tendon of the 3-joint design cut:
    # every 5 ms τ = M(q)(Kp e − Kd q̇) + bias is distributed into tensions within [0, 1]
    d = load_design(ROOT / "problems" / "paper_3dof.toml")
    q0 = np.array(CASES["paper_3dof"])
    q1 = q0 + np.array([0.15, -0.1, 0.2])
    xml, _ = _gravity_setup(d, q0)
    model, data = load(xml)
    j = 1                                        # tendon 2: the smallest capacity after its break
    break_tendons(model, [j])
    data.qpos[:] = q0
    kp, kd = 60.0, 2 * np.sqrt(60.0)
    M = np.zeros((model.nv, model.nv))
    steps_per_update = int(0.005 / model.opt.timestep)
    for step in range(int(1.5 / model.opt.timestep)):
        if step % steps_per_update == 0:
            mujoco.mj_forward(model, data)
            full_inertia(model, data, M)
            tau = M @ (kp * (q1 - data.qpos) - kd * data.qvel) + data.qfrc_bias
            r = distribute(d, tau, broken=[j], mode="peak")
            assert r.feasible, (step, tau, r.message)
            assert r.tensions[j] == 0.0
            data.ctrl[:] = r.tensions
        mujoco.mj_step(model, data)
    assert np.abs(data.qpos - q1).max() < 1e-3
    assert np.abs(data.qvel).max() < 1e-2
