"""Fingertip force sets against independent computations.

Volumes: the exact zonotope volume Σ_S |det B_S| Π (hi − lo)_S / |det J| when Jᵀ is square, and the
LP-membership count of sampled forces otherwise; membership of the halfspace description against
an LP (tensions that balance the force); the ball inside against directional LPs; the robust set
against the intersection of the per-loss sets; pycapacity's force polytope (intact) vertex by vertex.
"""
from itertools import combinations
from math import comb, prod

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from synth.errors import InputError
from synth.forces import analyse_forces, force_set, max_force_along, planar_jacobian, robust_force_set
from synth.forces.verify import verify_force_set


def lp_member(J, B, lo, hi, f, alive=None) -> bool:
    """f ∈ F by an LP over the tensions (independent of the halfspaces)."""
    m = B.shape[1]
    alive = list(range(m)) if alive is None else alive
    if not alive:
        return bool(np.allclose(J.T @ f, 0))
    r = linprog(np.zeros(len(alive)), A_eq=B[:, alive], b_eq=J.T @ f,
                bounds=list(zip(np.broadcast_to(lo, (m,))[alive], np.broadcast_to(hi, (m,))[alive])),
                method="highs", options={"presolve": False})   # HiGHS's presolve misjudges some points near 0
    return r.status == 0


def zonotope_volume(B, lo, hi, alive) -> float:
    n = B.shape[0]
    w = (np.broadcast_to(hi, B.shape[1:]) - np.broadcast_to(lo, B.shape[1:]))
    return sum(abs(np.linalg.det(B[:, list(S)])) * prod(w[list(S)]) for S in combinations(alive, n))


def finger(seed=0, n=4, m=7, d=3):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(n, m)) * 0.01
    J = rng.normal(size=(d, n)) * 0.05
    return J, B, np.zeros(m), rng.uniform(20, 100, m)


# ------------------------------------------------------------------------------------- exact volumes
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 3), st.integers(0, 3), st.integers(0, 10 ** 6), st.booleans())
def test_square_jacobian_volume_is_the_zonotope_volume(n, extra, seed, offset):
    """Jᵀ square: F = J^{-T} Z, vol F = vol Z / |det J| (Σ over n-subsets), intact and after each loss."""
    rng = np.random.default_rng(seed)
    m = n + 1 + extra
    B = rng.normal(size=(n, m))
    J = rng.normal(size=(n, n)) + 2 * np.eye(n)
    lo = rng.uniform(0, 0.5, m) if offset else np.zeros(m)
    hi = lo + rng.uniform(0.5, 2, m)
    for L in [()] + [(j,) for j in range(m)]:
        alive = [j for j in range(m) if j not in L]
        s = force_set(J, B, lo, hi, lost=L)
        exact = zonotope_volume(B, lo, hi, alive) / abs(np.linalg.det(J))
        assert s.volume == pytest.approx(exact, rel=1e-8, abs=1e-10 * (exact + 1))
        chk = verify_force_set(J, B, lo, hi, s)
        assert chk.ok


def test_section_volume_against_lp_membership_of_samples():
    """n = 4 joints, 3-D force (a section of the zonotope): volume ≈ box × fraction of sampled forces
    an LP finds tensions for (1,500 samples: 4 standard errors)."""
    J, B, lo, hi = finger(3)
    s = force_set(J, B, lo, hi)
    rng = np.random.default_rng(7)
    lo_b, hi_b = s.vertices.min(axis=0), s.vertices.max(axis=0)
    P = rng.uniform(lo_b, hi_b, size=(1500, 3))
    inside = np.array([lp_member(J, B, lo, hi, f) for f in P])
    box = float(np.prod(hi_b - lo_b))
    p = inside.mean()
    se = box * np.sqrt(p * (1 - p) / len(P))
    assert abs(box * p - s.volume) <= 4 * se
    # the halfspace description says the same for every sample away from the boundary
    A, b = s.A, s.b
    margin = (b[None, :] - P @ A.T) / np.linalg.norm(A, axis=1)
    clear = np.abs(margin).min(axis=1) > 1e-6 * s.scale
    assert np.array_equal((margin.min(axis=1) >= 0)[clear], inside[clear])


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10 ** 6), st.sampled_from([(2, 2, 4), (3, 2, 5), (4, 3, 7), (3, 3, 6)]))
def test_vertices_are_balanced_and_samples_agree(seed, shape):
    """Every vertex has tensions (LP); sampled forces: halfspaces and the LP agree off the boundary."""
    n, d, m = shape
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(n, m))
    J = rng.normal(size=(d, n))
    lo, hi = np.zeros(m), rng.uniform(0.5, 2, m)
    fa = analyse_forces(J, B, lo, hi, faults=1)
    assert fa.verified
    for key, s in [("intact", fa.intact), ("robust", fa.robust)] + list(fa.after.items()):
        if s.flat:
            continue
        alives = ([[j for j in range(m) if j not in L] for L in [()] + [(k,) for k in range(m)]]
                  if key == "robust" else [[j for j in range(m) if j not in s.lost]])
        for v in s.vertices[:4]:
            # pulled 1e-7 towards the interior point: the LP decides a strictly inside point
            c = s.interior if s.interior is not None else np.zeros(d)
            w = v + 1e-7 * (c - v)
            assert all(lp_member(J, B, lo, hi, w, a) for a in alives)
        P = rng.uniform(s.vertices.min(axis=0), s.vertices.max(axis=0), size=(15, d))
        margin = (s.b[None, :] - P @ s.A.T) / np.linalg.norm(s.A, axis=1)
        for f, mg in zip(P, margin.min(axis=1)):
            if abs(mg) > 1e-6 * s.scale:
                assert (mg > 0) == all(lp_member(J, B, lo, hi, f, a) for a in alives)


def test_robust_set_is_the_intersection_of_the_losses():
    """robust volume by sampling: a sample is in it iff an LP balances it after every single loss."""
    J, B, lo, hi = finger(5, n=3, m=6, d=3)
    fa = analyse_forces(J, B, lo, hi, faults=1)
    r = fa.robust
    assert not r.flat and fa.verified
    rng = np.random.default_rng(2)
    box_lo, box_hi = r.vertices.min(axis=0), r.vertices.max(axis=0)
    P = rng.uniform(box_lo, box_hi, size=(300, 3))
    ins = np.array([all(lp_member(J, B, lo, hi, f, [j for j in range(6) if j != k]) for k in range(6)) for f in P])
    box = float(np.prod(box_hi - box_lo))
    p = ins.mean()
    assert abs(box * p - r.volume) <= 4 * box * np.sqrt(p * (1 - p) / len(P)) + 1e-12
    # no larger than any single-loss set, and the fractions are volume ratios
    assert all(r.volume <= s.volume * (1 + 1e-9) for s in fa.after.values())
    assert fa.robust_fraction == pytest.approx(r.volume / fa.intact.volume)
    assert fa.worst_loss == min(fa.after, key=lambda L: fa.after[L].volume)


# ------------------------------------------------------------------------------------ ball and direction
@settings(max_examples=8, deadline=None)
@given(st.integers(0, 10 ** 6))
def test_ball_radius_against_directional_lps(seed):
    """Along every direction the site exerts at least the radius; along the nearest facet exactly it."""
    J, B, lo, hi = finger(seed, n=3, m=6, d=3)
    s = force_set(J, B, lo, hi)
    rng = np.random.default_rng(seed)
    for u in rng.normal(size=(8, 3)):
        df = max_force_along(J, B, lo, hi, u)
        assert df.verified
        assert df.lower >= s.radius * (1 - 1e-9) - 1e-12
        # the H-representation's own answer along u
        Au = s.A @ (u / np.linalg.norm(u))
        assert df.lower == pytest.approx(min(s.b[Au > 0] / Au[Au > 0]), rel=1e-7)
    nrm = np.linalg.norm(s.A, axis=1)
    i = int(np.argmin(s.b / nrm))
    df = max_force_along(J, B, lo, hi, s.A[i])
    assert df.lower == pytest.approx(s.radius, rel=1e-7)
    chk = verify_force_set(J, B, lo, hi, s)
    assert chk.radius_lower == pytest.approx(chk.radius_upper, rel=1e-7)


def test_directional_certificate_brackets_the_value():
    J, B, lo, hi = finger(11)
    df = max_force_along(J, B, lo, hi, [0, 0, -1])
    assert df.lower <= df.upper and df.verified
    # the tensions balance the force they claim
    t = np.array(df.tensions)
    assert np.all(t >= lo) and np.all(t <= hi)
    np.testing.assert_allclose(J.T @ (df.lower * np.array([0, 0, -1.0])), B @ t, atol=1e-9 * np.abs(B).sum() * hi.max())


def test_origin_outside_gives_negative_radius_and_no_force_along_a_missed_line():
    """t_min > 0 with one joint: F is an interval away from 0."""
    J = np.array([[1.0]])
    B = np.array([[1.0, 1.0]])
    s = force_set(J, B, [1.0, 1.0], [2.0, 2.0])
    assert s.radius == pytest.approx(-2.0)
    assert s.volume == pytest.approx(2.0)         # [2, 4]
    assert max_force_along(J, B, [1.0, 1.0], [2.0, 2.0], [-1.0]).value is None
    assert max_force_along(J, B, [1.0, 1.0], [2.0, 2.0], [1.0]).lower == pytest.approx(4.0)


# ------------------------------------------------------------------------------------ degenerate sets
def test_loss_that_leaves_a_plane_is_flat():
    """2 joints, 2-D force, tendons (1,0),(−1,0),(0,1): losing the third leaves a segment (no area)."""
    J = np.eye(2)
    B = np.array([[1.0, -1.0, 0.0, 0.5], [0.0, 0.0, 1.0, -1.0]])
    fa = analyse_forces(J, B, 0.0, 1.0, faults=1)
    assert fa.intact.volume > 0
    # losing tendon 3 or 4 leaves torques only on one side along joint 2 at the origin: still area
    for L, s in fa.after.items():
        alive = [j for j in range(4) if j not in L]
        assert s.volume == pytest.approx(zonotope_volume(B, 0.0, 1.0, alive) if len(alive) >= 2 else 0.0,
                                         abs=1e-12)
    assert fa.verified
    three = np.array([[1.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    s = force_set(J, three, 0.0, 1.0, lost=(2,))
    assert s.flat and not s.empty and s.volume == 0.0 and s.radius == 0.0


def test_rank_deficient_after_losses_keeps_the_equalities():
    """3 joints, losing two of four generators leaves a 2-D span: the 3-D set is flat."""
    J = np.eye(3)
    B = np.array([[1.0, 0, 0, -1], [0, 1.0, 0, -1], [0, 0, 1.0, -1]])
    s = force_set(J, B, 0.0, 1.0, lost=(0, 1))
    assert s.flat and s.volume == 0.0
    # the equalities are there: a force off the span is refused
    assert not s.contains([0.1, 0.0, 0.0])
    assert s.contains([0.0, 0.0, 0.0])


# ------------------------------------------------------------------------------------ planar chains
def test_planar_jacobian_against_finite_differences():
    L = [0.05, 0.03, 0.02]
    q = np.array([0.3, 0.6, 0.4])

    def tip(q):
        phi = np.cumsum(q)
        return np.array([np.sum(L * np.cos(phi)), np.sum(L * np.sin(phi))])
    h = 1e-7
    fd = np.column_stack([(tip(q + h * e) - tip(q - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(planar_jacobian(L, q), fd, atol=1e-8)


# ------------------------------------------------------------------------------------ pycapacity
def test_same_vertices_as_pycapacity():
    """The intact set: pycapacity's force polytope (iterative convex hull) has the same vertices."""
    pytest.importorskip("pycapacity")
    from pycapacity.human import force_polytope
    for seed in range(3):
        J, B, lo, hi = finger(seed)
        s = force_set(J, B, lo, hi)
        P = force_polytope(J, B, lo, hi, 1e-9)
        V = P.vertices.T
        from scipy.spatial import ConvexHull
        Vp = V[ConvexHull(V).vertices]
        D = np.linalg.norm(s.vertices[:, None, :] - Vp[None, :, :], axis=2)
        size = np.abs(s.vertices).max()
        assert D.min(axis=1).max() <= 1e-6 * size and D.min(axis=0).max() <= 1e-6 * size
        assert ConvexHull(V).volume == pytest.approx(s.volume, rel=1e-6)


# ------------------------------------------------------------------------------------ input errors
@pytest.mark.parametrize("kw, msg", [
    (dict(J=np.ones((2, 3))), "joint rows"),
    (dict(lo=[0.0, 0.0]), "one per tendon"),
    (dict(hi=[1.0, 1.0, 0.0]), "tendon 3"),
    (dict(J=np.array([[1.0, 0.0], [2.0, 0.0]])), "rank below 2"),
])
def test_bad_inputs_are_named(kw, msg):
    args = dict(J=np.eye(2), B=np.array([[1.0, -1.0, 0.0], [0.0, 1.0, -1.0]]), lo=0.0, hi=1.0)
    args.update(kw)
    with pytest.raises(InputError, match=msg):
        force_set(args["J"], args["B"], args["lo"], args["hi"])


def test_robust_faults_checked():
    with pytest.raises(InputError, match="faults"):
        robust_force_set(np.eye(2), np.array([[1.0, -1.0, 0.0], [0.0, 1.0, -1.0]]), 0.0, 1.0, k=4)
    assert comb(3, 1) == 3


# ------------------------------------------------------------------------------------ MuJoCo strengths
ROOT = __import__("pathlib").Path(__file__).parent.parent
FINGER = str(ROOT / "problems" / "index_finger.xml")
PLANAR = str(ROOT / "problems" / "planar_finger.toml")

LIMITS_XML = """<mujoco>
  <worldbody><body><joint name="j" type="hinge" axis="0 1 0" range="-1 1"/>
    <geom type="capsule" fromto="0 0 0 0.05 0 0" size="0.01"/><site name="s" pos="0.05 0 0"/></body></worldbody>
  <tendon><fixed name="a"><joint joint="j" coef="0.01"/></fixed><fixed name="b"><joint joint="j" coef="-0.01"/></fixed>
    <fixed name="c"><joint joint="j" coef="0.02"/></fixed><fixed name="e"><joint joint="j" coef="-0.02"/></fixed></tendon>
  <actuator><muscle name="ma" tendon="a" force="50"/><muscle name="mb" tendon="b" scale="300"/>
    <motor name="mo" tendon="c" gear="-2" ctrlrange="0 3" forcerange="-5 2.5"/>
    <motor name="mf" tendon="e" gear="1" ctrlrange="-4 0"/></actuator>
</mujoco>"""


@pytest.fixture()
def limits_model(tmp_path):
    p = tmp_path / "lim.xml"
    p.write_text(LIMITS_XML)
    return str(p)


def test_model_strengths_against_mujoco(limits_model):
    """Muscle peak force (given, and automatic scale/acc0 = MuJoCo's own mju_muscleGain at the optimal
    length); a motor's |gain × control| cut by its force range."""
    import mujoco

    from synth.models.limits import element_limits
    from synth.models.mujoco import read_model
    tm = read_model(limits_model)
    lims = {x.name: x for x in element_limits(tm)}
    assert lims["ma"].upper == 50.0
    m = tm.model
    a = [e.name for e in tm.elements].index("mb")
    act = tm.elements[a].actuator
    lr, prm = m.actuator_lengthrange[act], m.actuator_gainprm[act]
    L0 = (lr[1] - lr[0]) / (prm[1] - prm[0])
    gain = mujoco.mju_muscleGain(lr[0] + (1 - prm[0]) * L0, 0.0, lr, m.actuator_acc0[act], prm[:9])
    assert lims["mb"].upper == pytest.approx(-gain, rel=1e-12)
    assert "automatic" in lims["mb"].source
    assert lims["mo"].upper == 2.5 and "force range" in lims["mo"].source     # ctrl 3, force range cuts to 2.5
    assert lims["mf"].upper == 4.0                                           # force sign −1: |−4|
    # capacity in the model's units: the torque a pull of the peak force makes (B's column × limit)
    from synth.forces.model import model_forces
    mf = model_forces(limits_model, "s", faults=0, verify=False)
    np.testing.assert_allclose(mf.analysis.tension_max, [50.0, -gain, 2.5, 4.0])


def test_check_site_json_and_text(capsys):
    from synth.cli.main import main
    code = main(["check", FINGER, "--site", "tip", "--keyframe", "pinch", "--direction", "0,0,-1", "--json"])
    out = __import__("json").loads(capsys.readouterr().out)
    assert code == 0
    f = out["forces"]
    for k in ("intact", "after_loss", "robust", "robust_fraction", "worst_loss", "worst_loss_names", "direction",
              "direction_robust_max_force", "verified", "tension_max", "limits_source"):
        assert k in f
    assert f["verified"] and out["force_axes"] == ["x", "y", "z"] and len(f["after_loss"]) == 7
    assert f["tension_max"] == [86.0, 62.0, 22.0, 23.0, 9.0, 57.0, 31.0]
    assert f["robust_fraction"] == pytest.approx(f["robust"]["volume"] / f["intact"]["volume"])
    # the worst loss is the smallest remaining volume
    vols = {tuple(x["lost"]): x["volume"] for x in f["after_loss"]}
    assert tuple(f["worst_loss"]) == min(vols, key=vols.get)
    # the directional maximum: an LP on the same data, independently
    J, B = np.array(f["jacobian"]), np.array(f["structure_matrix"])
    hi = np.array(f["tension_max"])
    u = np.array([0, 0, -1.0])
    r = linprog(np.r_[-1.0, np.zeros(7)], A_eq=np.c_[J.T @ u, -B], b_eq=np.zeros(4),
                bounds=[(0, None)] + [(0, h) for h in hi], method="highs")
    assert f["direction"]["max_force"] == pytest.approx(-r.fun, rel=1e-7)
    code = main(["check", FINGER, "--site", "tip", "--tension-max", "10"])
    text = capsys.readouterr().out
    assert code == 0 and "given: [0, 10]" in text and "robust to 1" in text and "verified" in text


@pytest.mark.parametrize("argv, msg", [
    (["--site", "nope"], "no site named 'nope'"),
    (["--site", "tip", "--tension-max", "1,2"], "2 values for 7 tendons"),
    (["--site", "tip", "--direction", "1,0"], "--direction: expected 3 components"),
    (["--site", "tip", "--direction", "0,0,0"], "nonzero"),
])
def test_check_site_bad_input(argv, msg, capsys):
    from synth.cli.main import main
    code = main(["check", FINGER, *argv])
    err = capsys.readouterr().err
    assert code == 2 and msg in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_design_file_forces_and_per_tendon_limits(capsys, tmp_path):
    """A [forces] table: the same sets as the library on planar_jacobian; per-tendon limits: the capacity is
    that of B·diag(hi) with tensions in [0, 1]; the file round-trips its lists."""
    from synth.analysis.capacity import capacity_profile
    from synth.cli.main import main
    from synth.problem.design import load_design, write_design
    code = main(["check", PLANAR, "--json"])
    out = __import__("json").loads(capsys.readouterr().out)
    assert code == 0 and out["forces"]["verified"]
    d = load_design(PLANAR)
    lo, hi = d.limits.tension_arrays(d.tendons)
    J = planar_jacobian([0.045, 0.025, 0.02], [0.4, 0.7, 0.5])
    fa = analyse_forces(J, d.as_array(), lo, hi, faults=1, verify=False)
    assert out["forces"]["robust_fraction"] == pytest.approx(fa.robust_fraction, rel=1e-9)
    cap = capacity_profile(d.as_array() * hi, 0.0, 1.0, 1)
    assert out["capacity_radius"] == pytest.approx(cap.capacity_radius, rel=1e-12)
    write_design(d, tmp_path / "c.toml")
    assert load_design(tmp_path / "c.toml").limits == d.limits
    code = main(["check", PLANAR, "--tension-max", "1,2"])
    assert code == 2 and "2 values for 6 tendons" in capsys.readouterr().err


def test_force_workspace_rows_match_single_postures(tmp_path):
    """Each CSV row equals the analysis of that posture alone; the worst posture is the smallest fraction."""
    from synth.forces.model import model_forces
    from synth.forces.workspace import force_workspace
    ws = force_workspace(FINGER, "tip", grid=2, sample_rows=None, progress=False)
    assert ws.count == 16 and ws.verified
    fr = ws.fractions()
    assert ws.worst == int(np.nanargmin(fr))
    # pip = dip = 0 with mcp_fe at a limit: the finger is straight, J has rank 2 (a singular posture, no figures)
    straight = (ws.values[:, 2] == 0) & (ws.values[:, 3] == 0)
    assert np.array_equal(np.isnan(fr), straight) and ws.singular == int(straight.sum())
    for k in (1, 5, 6):
        post = dict(zip(ws.sampled_joints, ws.values[k]))
        mf = model_forces(FINGER, "tip", posture=post, verify=False)
        assert ws.rows[k].robust_fraction == pytest.approx(mf.analysis.robust_fraction, rel=1e-9, abs=1e-15)
        assert ws.rows[k].worst_loss == mf.analysis.worst_loss
    text = ws.csv_text().splitlines()
    assert text[0].startswith("mcp_aa,mcp_fe,pip,dip,intact_volume") and len(text) == 17


def test_plots_are_written(tmp_path, capsys):
    from synth.cli.main import main
    assert main(["plot", FINGER, "--site", "tip", "-o", str(tmp_path / "f.png")]) == 0
    assert main(["plot", PLANAR, "--kind", "forces", "-o", str(tmp_path / "p.png")]) == 0
    assert main(["plot", FINGER, "--site", "tip", "--workspace", "--axes", "pip,dip", "--grid", "3",
                 "-o", str(tmp_path / "w.png")]) == 0
    for f in ("f.png", "p.png", "w.png"):
        assert (tmp_path / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------------------------ design for the fingertip
def test_fingertip_design_keeps_fault_tolerance_and_its_objective_is_true():
    """From a 1-fault-tolerant start: the result is exactly re-checked, never worse than the start, and its
    objective is the force the tip exerts in every direction after any loss (directional LPs, independently)."""
    from synth.pipeline.fingertip import design_fingertip, fingertip_toml
    from synth.problem.design import Limits, load_design
    from synth.problem.spec import ProblemSpec
    d = load_design(PLANAR)
    spec = ProblemSpec(3, 6, faults=1, limits=Limits(0.0, 50.0, 0.0, 0.01))
    L, Q = [0.045, 0.025, 0.02], [[0.4, 0.7, 0.5], [0.2, 0.3, 0.2]]
    r = design_fingertip(spec, L, Q, start=d.as_array(), polish_time=3)
    assert r.ok and r.fault_tolerance >= 1
    assert r.objective >= r.start_objective * (1 - 1e-6)
    B = r.design.as_array()
    rng = np.random.default_rng(0)
    for q in Q:
        J = planar_jacobian(L, q)
        worst_dir = np.inf
        for u in rng.normal(size=(12, 2)):
            worst_dir = min(worst_dir, min(max_force_along(J, B, 0.0, 50.0, u, (k,)).lower for k in range(6)))
        assert worst_dir >= r.objective * (1 - 1e-7)
    text = fingertip_toml(r)
    assert "[forces]" in text and "link_lengths" in text


def test_checks_catch_a_missing_or_a_wrong_vertex():
    """The independent checks fail for a hull that lacks a vertex (a facet cuts F) or has one outside F."""
    import dataclasses
    J, B, lo, hi = finger(9)
    s = force_set(J, B, lo, hi)
    assert verify_force_set(J, B, lo, hi, s).ok
    far = int(np.argmax(np.linalg.norm(s.vertices, axis=1)))
    fewer = dataclasses.replace(s, vertices=np.delete(s.vertices, far, axis=0))
    c = verify_force_set(J, B, lo, hi, fewer)
    assert c.vertices_feasible and not c.facets_valid
    V = s.vertices.copy()
    V[far] *= 1.01
    c = verify_force_set(J, B, lo, hi, dataclasses.replace(s, vertices=V))
    assert not c.vertices_feasible


def test_check_model_strengths_capacity_in_newton_metres(capsys):
    """check MODEL.xml --strengths: the torque capacity with each muscle's peak force is that of B·diag(F0)."""
    import json

    from synth.analysis.capacity import capacity_profile
    from synth.cli.main import main
    code = main(["check", FINGER, "--strengths", "--keyframe", "pinch", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    B = np.array(out["structure_matrix"])
    F0 = np.array([86.0, 62.0, 22.0, 23.0, 9.0, 57.0, 31.0])
    assert out["tension_max"] == F0.tolist()
    assert out["capacity_radius"] == pytest.approx(capacity_profile(B * F0, 0.0, 1.0, 0).capacity_radius, abs=1e-12)
    assert any("the model's strengths" in n for n in out["notes"])
    code = main(["check", FINGER, "--strengths", "--workspace"])
    assert code == 2 and "per-tendon" in capsys.readouterr().err
