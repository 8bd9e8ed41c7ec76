"""Block-structured routing (fingers on shared joints): composition, whole verification, hands.

The composition rule is checked against independent computations: the exact hyperplane test
and one exact LP per failure set on the assembled matrix, a numeric minimisation of the
support function for the capacity bound, and the LP/MILP method against the exact one.
"""
from __future__ import annotations

import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synth import analyse, design_hand, hand_routing, solve
from synth.analysis.capacity import capacity_profile
from synth.pipeline import compose as C
from synth.problem.design import Limits
from synth.verify.checks import verify_fault_tolerance

GRIPPER = "************;******000000;******000000;000000******;000000******"


def moment_curve(n: int, f: int, ts) -> tuple:
    """Columns (−1)^j (1, t_j, …, t_j^{n−1}), m = n + 2f + 1: exactly f-fault tolerant (DESIGN.md §6)."""
    m = n + 2 * f + 1
    return tuple(tuple(Fraction((-1) ** j) * Fraction(ts[j]) ** i for j in range(m)) for i in range(n))


def compose_blocks(mask: str, n: int, m: int, f: int, mats) -> tuple:
    blocks = C.find_blocks(mask, n, m, f)
    designs = [C.BlockDesign(b, M, None, None, 0.0) for b, M in zip(blocks, mats)]
    return blocks, C._assemble(n, m, designs)


def test_find_blocks_gripper_and_merge():
    b = C.find_blocks(GRIPPER, 5, 12, 1)
    assert [(x.joints, x.tendons) for x in b] == [((0, 1, 2), tuple(range(6))), ((0, 3, 4), tuple(range(6, 12)))]
    assert C.find_blocks("*" * 12 + ";" + "*" * 12, 2, 12, 1) is None           # one block
    # wrist-only tendons (support inside both fingers' supports) join the first block
    n, m, mask = 3, 8, "********;****0000;0000****"
    assert [x.tendons for x in C.find_blocks(mask, n, m, 0)] == [(0, 1, 2, 3), (4, 5, 6, 7)]
    # a finger with too few tendons to be 1-fault tolerant alone merges with its neighbour: one block
    assert C.find_blocks("********;*****000;00000***", 3, 8, 1) is None
    # a joint no tendon crosses: no block structure (no matrix with the mask is controllable)
    assert C.find_blocks("******;******;000000", 3, 6, 0) is None


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 1), st.lists(st.integers(-9, 9), min_size=6, max_size=6, unique=True),
       st.lists(st.integers(-9, 9), min_size=6, max_size=6, unique=True))
def test_composition_is_fault_tolerant_exactly(f, ta, tb):
    """Two moment-curve blocks (3 joints each, one shared) composed: the whole is f-fault tolerant by
    the exact hyperplane test and one exact LP per failure set, and its exact capacity after f
    failures is at least the smaller block's."""
    ka = 3 + 2 * f + 1
    n, m, mask = hand_routing(1, (2, 2), (ka, ka), faults=f)
    A, B = moment_curve(3, f, sorted(ta)[:ka]), moment_curve(3, f, sorted(tb)[:ka])
    _, W = compose_blocks(mask, n, m, f, [A, B])
    a = analyse([list(r) for r in W], faults=f)
    assert a.fault_tolerance >= f
    assert verify_fault_tolerance([list(r) for r in W], f).checked          # every set of size f survives
    lows = [analyse([list(r) for r in X], faults=f).fault_tolerant_capacity for X in (A, B)]
    assert a.fault_tolerant_capacity >= min(lows) * (1 - 1e-9)


def test_composition_bound_against_numeric_minimum():
    """The capacity lower bound (smallest block) and the upper estimate bracket a numeric minimum of
    h(y)/|y| over directions (Nelder–Mead from many starts) for the intact 7 × 14 composition."""
    from scipy.optimize import minimize

    n, m, mask = hand_routing(1, (3, 3), faults=1)
    A = moment_curve(4, 1, [-3, -1, 0, 1, 2, 4, 5])
    B = moment_curve(4, 1, [-4, -2, -1, 0, 1, 3, 6])
    blocks, W = compose_blocks(mask, n, m, 1, [A, B])
    Wf = np.array(W, dtype=float)
    lim = Limits()
    low = min(capacity_profile(np.array(X, float), 0, 1, 0).capacity_radius for X in (A, B))
    exact = capacity_profile(Wf, 0, 1, 0).capacity_radius
    up = C.capacity_upper_estimate(Wf, blocks, 0, lim)
    rng = np.random.default_rng(3)
    h = lambda y: np.maximum(y @ Wf, 0).sum() / np.linalg.norm(y)          # noqa: E731
    num = min(minimize(h, rng.normal(size=n), method="Nelder-Mead",
                       options=dict(maxiter=3000, xatol=1e-9, fatol=1e-12)).fun for _ in range(60))
    assert low <= exact * (1 + 1e-9) and exact <= up * (1 + 1e-9)
    assert exact <= num * (1 + 1e-6)                         # any direction bounds the radius from above


def test_lp_method_agrees_with_exact_on_composition(monkeypatch):
    """verify_whole past the exact limits (forced) uses the LP/MILP method: same level as the exact test."""
    n, m, mask = hand_routing(1, (2, 2, 2), faults=1)
    mats = [moment_curve(3, 1, ts) for ts in ([-2, -1, 0, 1, 2, 3], [-3, -1, 0, 2, 3, 5], [-1, 0, 1, 2, 4, 6])]
    _, W = compose_blocks(mask, n, m, 1, mats)
    level_x, _, prob_x, how_x = C.verify_whole(W, 1, Limits())
    monkeypatch.setattr(C, "exact_fits", lambda *a: False)
    level_l, checked, prob_l, how_l = C.verify_whole(W, 1, Limits())
    assert (how_x, how_l) == ("exact", "lp") and not prob_x and not prob_l
    assert level_x == level_l == analyse([list(r) for r in W], faults=1).fault_tolerance
    assert any("LP/MILP" in c for c in checked)


def test_a_wrong_composition_is_caught():
    """A block that is not f-fault tolerant (an antagonistic pair per joint) makes the whole fail the
    independent check: the composition rule is not taken on trust."""
    n, m, mask = hand_routing(1, (1, 1), (4, 4), faults=0)
    good = ((1, -1, 1, -1), (1, 1, -1, -1))
    bad = ((1, -1, 0, 0), (0, 0, 1, -1))        # controllable, not 1-fault tolerant
    _, W = compose_blocks(mask, n, m, 0, [good, bad])
    level, _, problems, _ = C.verify_whole(W, 1, Limits())
    assert level == 0 and problems


def test_gripper_example_solves():
    """The mask that answered NO DESIGN: 1-fault tolerant, verified independently, and at least as
    strong as the composition of its own block design (figured here exactly, apart from compose)."""
    from synth.problem.spec import ProblemSpec

    spec = ProblemSpec(5, 12, faults=1, routing=GRIPPER, time_limit=25)
    c = C.compose(spec, lambda sub: solve(sub, criterion="exact"))
    assert c.verified and c.method == "exact"
    W = [list(x) for x in c.matrix]
    a = analyse(W, faults=1)
    assert a.fault_tolerance >= 1 and verify_fault_tolerance(W, a.fault_tolerance).ok
    assert all(W[i][j] == 0 for i in (1, 2) for j in range(6, 12)) and all(W[i][j] == 0 for i in (3, 4)
                                                                          for j in range(6))
    composed = C._assemble(5, 12, c.blocks)
    ac = analyse([list(r) for r in composed], faults=1)
    assert ac.fault_tolerance >= 1
    assert a.fault_tolerant_capacity >= ac.fault_tolerant_capacity * (1 - 1e-9)
    assert a.fault_tolerant_capacity == pytest.approx(c.fault_tolerant_capacity, rel=1e-9)
    # at least the smallest block's exact figure (the composition bound)
    assert a.fault_tolerant_capacity >= min(d.fault_tolerant_capacity for d in c.blocks) * (1 - 1e-9)


def test_small_hand_wrist_and_two_fingers():
    """Wrist 1 + two fingers of 3 (7 joints, 14 tendons): composed, verified exactly by an independent
    check, polished result never below the composition."""
    n, m, mask = hand_routing(1, (3, 3), faults=1)
    r = design_hand(mask, faults=1, time_limit=20)
    assert r.ok and (n, m) == (r.dof, r.tendons) == (7, 14)
    W = [list(x) for x in r.matrix]
    a = analyse(W, faults=1)
    assert a.fault_tolerance >= 1 and abs(a.fault_tolerant_capacity - r.fault_tolerant_capacity) < 1e-9
    assert all(verify_fault_tolerance(W, 1).checked)
    mk = C.parse_routing(mask, n, m)
    assert all(W[i][j] == 0 for i in range(n) for j in range(m) if mk[i, j] == "0")


def test_compose_keeps_composition_when_polish_loses(monkeypatch):
    """compose never returns less than the composition: a polish that gives a weaker matrix is dropped."""
    n, m, mask = hand_routing(1, (2, 2), faults=1)
    A = moment_curve(3, 1, [-2, -1, 0, 1, 2, 3])

    class R:
        ok, message = True, ""
        matrix = A

    weak = tuple(tuple(q / 2 for q in row) for row in C._assemble(n, m, [
        C.BlockDesign(b, A, None, None, 0.0) for b in C.find_blocks(mask, n, m, 1)]))
    monkeypatch.setattr(C, "polish_whole", lambda *a, **k: (weak, 1e-9))
    from synth.problem.spec import ProblemSpec

    c = C.compose(ProblemSpec(n, m, faults=1, routing=mask, time_limit=30, limits=Limits(radius_max=10.0)),
                  lambda sub: R())
    assert c.verified and not c.polished and c.fault_tolerant_capacity == pytest.approx(c.composed_capacity)


@pytest.mark.slow
def test_cli_gripper_routing(tmp_path):
    """The issue's command, through the CLI, then read back by synth check (about a minute on a loaded
    machine; benchmarks/bench_hand.py runs the same gripper)."""
    import json

    out = tmp_path / "g.toml"
    p = subprocess.run([sys.executable, "-m", "synth.cli", "solve", "--dof", "5", "--tendons", "12", "--faults", "1",
                        "--time-limit", "30", "--quiet", "--routing", GRIPPER, "-o", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "survives any 1 broken tendon" in p.stdout and "[verified exactly]" in p.stdout
    c = subprocess.run([sys.executable, "-m", "synth.cli", "check", str(out), "--json"], capture_output=True, text=True)
    assert c.returncode == 0, c.stderr
    assert json.loads(c.stdout)["fault_tolerance"] >= 1


@pytest.mark.slow
def test_23_joint_hand():
    """The whole hand (covered by benchmarks/bench_hand.py): verified by the LP method, at least the
    composition's bound."""
    n, m, mask = hand_routing(2, (4, 4, 4, 4, 5), faults=1)
    r = design_hand(mask, faults=1, time_limit=150)
    assert r.ok and (r.dof, r.tendons) == (23, 46) and not r.capacity_exact
    assert any("LP/MILP" in c for c in r.checks)


def _scaled_moment_curve(n, f, ts):
    M = moment_curve(n, f, ts)
    return tuple(tuple(q / max(abs(x) for x in r) for q in r) for r in M)


def test_tree_parent_and_branch_error():
    from synth.errors import InputError
    from synth.report.mjcf import to_mjcf, tree_parent

    n, m, mask = hand_routing(2, (2, 3), faults=1)
    _, W = compose_blocks(mask, n, m, 1, [_scaled_moment_curve(4, 1, [-3, -2, -1, 1, 2, 3, 4]),
                                           _scaled_moment_curve(5, 1, [-4, -3, -2, -1, 1, 2, 3, 4])])
    assert tree_parent(W) == (-1, 0, 1, 2, 1, 4, 5)
    assert tree_parent([[1, -1, 2], [1, 1, -1]]) == (-1, 0)                 # a full chain
    with pytest.raises(InputError, match="different branches"):
        to_mjcf([[1, -1, 1, 1], [1, 1, 0, 1], [0, 0, 1, 1]], parent=(-1, 0, 0))   # tendon 4 over two siblings
    assert "<body" in to_mjcf([[1, -1, 1, -1], [1, 1, 0, 0], [0, 0, 1, 1]], parent=(-1, 0, 0))


@pytest.mark.parametrize("base,fingers", [(1, (2, 2)), (1, (2, 2, 2)),
                                          pytest.param(2, (4, 4, 4, 4, 5), marks=pytest.mark.slow)])
def test_tree_export_round_trip(tmp_path, base, fingers):
    """A composed hand exported as a branching pulley model; synth's model reader gives back B (MuJoCo
    computes the moment arms from the wrapping geometry) at the straight posture."""
    mujoco = pytest.importorskip("mujoco")
    from synth.models.mujoco import read_model
    from synth.report.mjcf_export import export_mjcf

    n, m, mask = hand_routing(base, fingers, faults=1)
    mats = [_scaled_moment_curve(base + k, 1, [t for t in range(-6, 7) if t][:base + k + 3]) for k in fingers]
    _, W = compose_blocks(mask, n, m, 1, mats)
    e = export_mjcf([list(r) for r in W], tmp_path / "hand.xml", parent="auto")
    assert e.read_back.ok and e.read_back.level >= 1 and e.read_back.level_read == e.read_back.level
    assert e.parent == C_tree(base, fingers)
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "hand.xml"))
    raw = np.asarray(read_model(model).read_matrix(np.array(model.qpos0)).raw, dtype=float)
    Wf = np.array(W, dtype=float)
    assert np.all(raw[Wf == 0] == 0)
    assert np.max(np.abs(raw - Wf)) <= 1e-9 * np.abs(Wf).max()


def C_tree(base, fingers):
    """The expected tree: a base chain, each finger a chain on the base's last joint."""
    p = list(range(-1, base - 1))
    off = base
    for k in fingers:
        p += [base - 1] + list(range(off, off + k - 1))
        off += k
    return tuple(p)


def test_buildable_sizes_and_tolerance_block_by_block():
    """discretise_composed keeps the mask's zeros and every entry on the grid, verifies the whole; the
    composed tolerance is the smallest block's, and random errors below it keep the level (checked
    exactly), as the composition rule says."""
    from synth.realise.discrete import grid_catalogue

    n, m, mask = hand_routing(1, (2, 2, 2), faults=1)
    mats = [_scaled_moment_curve(3, 1, [-3, -2, -1, 1, 2, 3])] * 3       # one distinct block: one search
    _, W = compose_blocks(mask, n, m, 1, mats)
    cat = grid_catalogue(0.1)
    d = C.discretise_composed(W, mask, 1, cat, Limits(), time_limit=10)
    assert d.ok and d.fault_tolerance >= 1
    mk = C.parse_routing(mask, n, m)
    assert all(d.matrix[i][j] == 0 for i in range(n) for j in range(m) if mk[i, j] == "0")
    assert all(cat.allows(q) for r in d.matrix for q in r)
    assert analyse([list(r) for r in d.matrix], faults=1).fault_tolerance >= 1          # independent, exact
    eps, k = C.composed_tolerance(d.matrix, mask, 1, Limits())
    assert eps > 0
    rng = np.random.default_rng(0)
    for _ in range(2):
        P = [[q + Fraction(float(rng.uniform(-0.99, 0.99)) * eps).limit_denominator(10 ** 6) if q else q
              for q in r] for r in d.matrix]
        assert analyse(P, faults=1).fault_tolerance >= 1


def test_discretise_keeps_mask_zeros():
    """The buildable search never puts a pulley where the routing mask says a tendon does not cross."""
    from synth.realise.discrete import discretise, grid_catalogue

    A = _scaled_moment_curve(3, 1, [-3, -2, -1, 1, 2, 3])
    B = [list(A[0]), [A[1][j] if j < 3 else 0 for j in range(6)], list(A[2])]
    mask = "******;***000;******"
    if analyse(B, faults=0).fault_tolerance < 0:
        pytest.skip("the masked start is not controllable")
    d = discretise(B, 0, grid_catalogue(0.5), time_limit=10, mask=mask)
    assert all(d.matrix[1][j] == 0 for j in range(3, 6))


def test_plot_topology(tmp_path):
    """synth plot --kind topology draws the tree and the routing of a composed design."""
    from synth.problem.design import Design, write_design
    from synth.report.topology_plot import supports_blocks

    n, m, mask = hand_routing(1, (2, 2), faults=1)
    _, W = compose_blocks(mask, n, m, 1, [_scaled_moment_curve(3, 1, [-3, -2, -1, 1, 2, 3])] * 2)
    assert [sorted(S) for S, _ in supports_blocks(np.array(W, dtype=float))] == [[0, 1, 2], [0, 3, 4]]
    f = tmp_path / "g.toml"
    write_design(Design(matrix=W, faults=1), f)
    p = subprocess.run([sys.executable, "-m", "synth.cli", "plot", str(f), "--kind", "topology", "-o",
                        str(tmp_path / "t.png")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "kinematic tree, routing" in p.stdout and (tmp_path / "t.png").stat().st_size > 1000
