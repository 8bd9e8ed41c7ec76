"""Routing topologies, structural zeros and bound per topology, against independent computations."""
import json
from fractions import Fraction
from itertools import combinations, product
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from synth.criteria.exact import masked_exact_criterion_holds
from synth.errors import InputError
from synth.problem.spec import ProblemSpec
from synth.problem.topology import Topology, parse_topology, topology_from_table
from synth.search.enumerate import enumerate_patterns
from synth.signs.chirotope import fault_tolerance_from_signs, gp_relations
from synth.signs.combinatorics import minor_index
from synth.signs.minors import compute_minors
from synth.signs.structural import is_generic_pattern, mask_symmetries, act_tables, structural_zeros
from synth.pipeline.topology import (
    alternating_matrix,
    composed_design,
    routing_bound,
    subtree_needs,
    topology_bound,
    unrestricted_bound,
)
from synth.verify.checks import verify_fault_tolerance


def allowed(mask: str) -> np.ndarray:
    return np.array([[c != "0" for c in row] for row in mask.split(";")])


def exact_signs(B) -> np.ndarray:
    return np.asarray(compute_minors([[Fraction(int(v)) for v in r] for r in B]).signs, dtype=np.int8)


# ------------------------------------------------------------------ topologies as inputs
def test_text_form_builds_the_masks_a_designer_means():
    t = parse_topology("wrist:2 > (index:4[7], thumb:5[8@wrist-])")
    assert t.n == 11 and t.m == 15
    M = t.mask()
    assert not M[:2, :7].any() and M[2:6, :7].all()          # index tendons start at the index
    assert M[:2, 7:].all() and M[6:, 7:].all() and not M[2:6, 7:].any()   # thumb ones from the wrist
    assert t.parent[2] == 1 and t.parent[6] == 1              # both chains hang below wrist2
    c = parse_topology("finger:(mcp, pip, dip)[2@mcp, 2@2, 3@?]")
    assert c.routing() == "*******;00*****;0000***" and c.free_ends == (False,) * 4 + (True,) * 3
    f = parse_topology("a:1, b:2[5]")                           # a forest: two roots
    assert f.roots == (0, 1) and f.m == 5


@pytest.mark.parametrize("text,where", [
    ("", "empty"), ("finger", "':'"), ("finger:0", "1 to"), ("f:2[3@4]", "not one of 1-2"),
    ("f:2 > (g:1, h:1", "')'"), ("f:2[3@?-2]", "'?'"), ("a:1 > b:1[2@c-]", "no joint or chain named 'c'"),
    ("a:1, a:1", "used twice"), ("a:2 > b:1[2@a1-b]", None), ("f:2 $", "unexpected '$'"),
])
def test_text_form_errors_are_one_line_and_name_the_problem(text, where):
    if where is None:                    # a start above its end on one path is fine
        assert parse_topology(text).routing() == "**;**;**"
        return
    with pytest.raises(InputError) as e:
        parse_topology(text)
    msg = str(e.value)
    assert msg.startswith("topology:") and "\n" not in msg and where in msg and e.value.params == ("topology",)


@st.composite
def trees(draw):
    """A random forest of chains with random tendons: (text, parents, paths) built independently."""
    k = draw(st.integers(1, 4))
    sizes = [draw(st.integers(1, 3)) for _ in range(k)]
    attach = [-1] + [draw(st.integers(-1, c - 1)) for c in range(1, k)]   # chain c hangs below chain attach[c]
    return sizes, attach, [draw(st.integers(0, 3)) for _ in range(k)]


@given(trees())
@settings(max_examples=60, deadline=None)
def test_text_form_against_an_independent_construction(tree):
    sizes, attach, counts = tree
    k = len(sizes)
    children = {c: [d for d in range(k) if attach[d] == c] for c in range(-1, k)}

    def text(c):
        s = f"c{c}:{sizes[c]}" + (f"[{counts[c]}]" if counts[c] else "")
        kids = children[c]
        if not kids:
            return s
        return s + " > " + (text(kids[0]) if len(kids) == 1 else "(" + ", ".join(text(d) for d in kids) + ")")
    t = parse_topology(", ".join(text(c) for c in children[-1]))
    assert t.n == sum(sizes) and t.m == sum(counts)
    # independently: each chain's joints, each joint's parent, each tendon crossing exactly its chain
    seg = dict(t.segments)
    for c in range(k):
        js = seg[f"c{c}"]
        assert len(js) == sizes[c]
        first_parent = -1 if attach[c] < 0 else seg[f"c{attach[c]}"][-1]
        assert t.parent[js[0]] == first_parent
    M = t.mask()
    col = 0
    for c in sorted(range(k), key=lambda c: seg[f"c{c}"][0]):
        for _ in range(counts[c]):
            assert set(np.flatnonzero(M[:, col])) == set(seg[f"c{c}"])
            col += 1
    assert topology_from_table(t.to_table()) == t
    assert ProblemSpec(None, faults=0, topology=t.skeleton()).n == t.n


def test_topology_sets_the_problem_and_refuses_contradictions():
    p = ProblemSpec(None, faults=1, topology="base:1 > (l:2[6@base-], r:2[6@base-])")
    assert (p.n, p.m) == (5, 12) and p.routing.split(";")[1] == "******000000"
    with pytest.raises(InputError, match="^n: the topology has 2 joints"):
        ProblemSpec(3, 7, topology="f:2[7]")
    with pytest.raises(InputError, match="^routing: give a routing mask or a topology"):
        ProblemSpec(2, 7, routing="*******;0******", topology="f:2[7]")
    with pytest.raises(InputError, match="parent"):
        Topology(("a", "b"), (1, -1), (("a", (0,)), ("b", (1,))), ())
    with pytest.raises(InputError, match="contiguous"):
        Topology(("a", "b", "c"), (-1, 0, 1), (("x", (0, 1, 2)),), ((0, 2),))


def test_mujoco_skeleton_follows_the_body_tree():
    mujoco = pytest.importorskip("mujoco")
    from synth.models.skeleton import topology_from_mujoco
    path = "problems/hand_23joint.xml"
    t = topology_from_mujoco(path)
    model = mujoco.MjModel.from_xml_path(path)
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] in (2, 3)]
    assert t.n == len(hinges) == 23 and t.m == 0 and len(t.leaves) == 5
    # independently: a joint's parent joint is the nearest earlier joint on its body or an ancestor body
    for k, j in enumerate(hinges):
        b = model.jnt_bodyid[j]
        chain, a = [], b
        while a > 0:
            chain.append(a)
            a = model.body_parentid[a]
        cands = [i for i, jj in enumerate(hinges[:k]) if model.jnt_bodyid[jj] in chain]
        assert t.parent[k] == (max(cands) if cands else -1)
        assert t.joint_names[k] == mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)


# ------------------------------------------------------------------ structural zeros
MASKS = ["*****;00***;***00", "******;****00;000***", "*******;****000;000****",
         "****;0***;00**"]


@pytest.mark.parametrize("mask", MASKS)
def test_structural_zeros_are_exactly_the_minors_every_masked_matrix_zeroes(mask):
    A = allowed(mask)
    n, m = A.shape
    z = structural_zeros(A)
    rng = np.random.default_rng(0)
    seen_nonzero = np.zeros_like(z)
    for _ in range(30):
        B = rng.integers(-9, 10, size=(n, m)) * A
        s = exact_signs(B.tolist())
        assert (s[z] == 0).all()                 # a structural zero for every matrix
        seen_nonzero |= s != 0
    assert (seen_nonzero | z).all()              # every other minor is nonzero for some (almost every) matrix


def _brute_force_patterns(A, f):
    """Every sign vector zero exactly on the structural zeros with GP (zero terms) and hyperplane counts."""
    n, m = A.shape
    z = structural_zeros(A)
    live = np.flatnonzero(~z)
    X = np.zeros((2 ** len(live), len(z)), dtype=np.int8)
    X[:, live] = np.array(list(product((1, -1), repeat=len(live))), dtype=np.int8)
    ok = np.ones(len(X), dtype=bool)
    mi = minor_index(n, m)
    for r in gp_relations(n, m):             # the sign rule written out here, not the library's check
        t = np.stack([c * X[:, mi.position(S)] * X[:, mi.position(T)] for c, S, T in r.terms], axis=1)
        ok &= ~(((t >= 0).all(axis=1) & (t > 0).any(axis=1)) | ((t <= 0).all(axis=1) & (t < 0).any(axis=1)))
    return {x.tobytes() for x in X[ok] if fault_tolerance_from_signs(x, n, m) >= f}


@pytest.mark.parametrize("mask,f", [("*****;0****", 1), ("*****;00***", 0), ("******;0*****", 1),
                                    ("****;0***;00**", 0)])
def test_masked_enumeration_counts_against_brute_force(mask, f):
    A = allowed(mask)
    n, m = A.shape
    r = enumerate_patterns(ProblemSpec(n, m, faults=f, routing=mask), criterion="exact")
    assert r.complete and r.uniform == (not structural_zeros(A).any())
    mi = minor_index(n, m)
    found = set()
    for p in r.patterns:
        x = np.zeros(mi.size, dtype=np.int8)
        for S, s in p.items():
            x[mi.position(S)] = s
        assert masked_exact_criterion_holds(x, A, f)
        found.add(x.tobytes())
    assert found == _brute_force_patterns(A, f) and r.count == len(found)
    assert sum(r.orbit_sizes) == r.count


@pytest.mark.parametrize("mask,f", [("*******;****000;000****", 1), ("******;******;000***", 0),
                                    ("******;******;0*****", 1)])
def test_every_pattern_of_random_masked_matrices_is_enumerated(mask, f):
    A = allowed(mask)
    n, m = A.shape
    r = enumerate_patterns(ProblemSpec(n, m, faults=f, routing=mask), criterion="exact", keep=10 ** 6)
    mi = minor_index(n, m)
    found = set()
    for p in r.patterns:
        x = np.zeros(mi.size, dtype=np.int8)
        for S, s in p.items():
            x[mi.position(S)] = s
        found.add(x.tobytes())
    rng = np.random.default_rng(3)
    seen = 0
    for _ in range(400):
        B = (rng.integers(-6, 7, size=(n, m)) * A).tolist()
        s = exact_signs(B)
        if is_generic_pattern(s, A) and fault_tolerance_from_signs(s, n, m) >= f:
            seen += 1
            assert s.tobytes() in found
    assert seen > 0
    # classes: each class's images under the mask's symmetries stay among the patterns found
    gens = mask_symmetries(A)
    src, sgn = act_tables(n, m, gens) if gens else (np.zeros((0, mi.size), int), None)
    for rep in r.representatives:
        x = np.zeros(mi.size, dtype=np.int8)
        for S, s in rep.items():
            x[mi.position(S)] = s
        for k in range(len(src)):
            assert (sgn[k] * x[src[k]]).astype(np.int8).tobytes() in found


def _lp_tolerance(B, f):
    """f-fault tolerant by LPs (independent): every set of m − f columns has rank n and a ξ ≥ 1 with Bξ = 0."""
    B = np.asarray(B, dtype=float)
    n, m = B.shape
    for F in combinations(range(m), f):
        keep = [j for j in range(m) if j not in F]
        C = B[:, keep]
        if np.linalg.matrix_rank(C) < n:
            return False
        res = linprog(np.zeros(len(keep)), A_eq=C, b_eq=np.zeros(n), bounds=[(1, None)] * len(keep), method="highs")
        if res.status != 0:
            return False
    return True


@given(st.sampled_from(MASKS + ["*****;*****", "******;0*****;00****"]), st.integers(0, 2 ** 31))
@settings(max_examples=40, deadline=None)
def test_masked_criterion_agrees_with_the_lp_test(mask, seed):
    A = allowed(mask)
    n, m = A.shape
    rng = np.random.default_rng(seed)
    B = (rng.integers(-5, 6, size=(n, m)) * A)
    s = exact_signs(B.tolist())
    level = fault_tolerance_from_signs(s, n, m)
    for f in range(0, m - n):
        assert _lp_tolerance(B, f) == (level >= f)
    if is_generic_pattern(s, A):
        assert masked_exact_criterion_holds(s, A, max(level, 0)) == (level >= 0)


def test_representatives_are_realised_under_the_mask():
    from synth.realise import realise
    mask = "******;******;00****"
    spec = ProblemSpec(3, 6, faults=1, routing=mask)
    r = enumerate_patterns(spec, criterion="exact")
    assert r.complete and r.classes >= 1
    A = allowed(mask)
    for p in r.representatives:
        R = realise(p, spec, objective="margin", starts=4)
        assert R.ok
        B = [list(row) for row in R.matrix]
        assert all(B[i][j] == 0 for i in range(3) for j in range(6) if not A[i, j])
        assert verify_fault_tolerance(B, 1).ok


def test_paper_criterion_refuses_structural_zeros():
    with pytest.raises(InputError, match="^criterion: the paper's criterion assumes"):
        enumerate_patterns(ProblemSpec(2, 5, routing="*****;0****"), criterion="paper")


# ------------------------------------------------------------------ bound per topology
@pytest.mark.parametrize("n,f", [(n, f) for n in range(1, 7) for f in range(0, 4) if comb(n + 2 * f + 1, n) <= 3000])
@pytest.mark.parametrize("basis", ["short", "monomial"])
def test_alternating_matrix_is_exactly_f_tolerant(n, f, basis):
    B = alternating_matrix(n, f, basis)
    assert len(B) == n and len(B[0]) == n + 2 * f + 1
    assert fault_tolerance_from_signs(exact_signs(B), n, n + 2 * f + 1) == f


@pytest.mark.parametrize("n,f", [(2, 1), (3, 1), (2, 2), (1, 1)])
def test_closed_form_agrees_with_the_exhaustive_search(n, f):
    from synth.pipeline.bound import minimum_tendons
    r = unrestricted_bound(n, f)
    assert r.exact and r.verified and r.lower == minimum_tendons(n, f).min_tendons == n + 2 * f + 1
    assert verify_fault_tolerance([list(x) for x in r.matrix], f).ok


def test_large_closed_form_answers_with_its_proofs():
    r = unrestricted_bound(8, 3)
    assert r.lower == r.upper == 15 and r.verified
    assert max(abs(v) for row in r.matrix for v in row) <= 210
    big = unrestricted_bound(2000, 7)
    assert big.lower == 2015 and big.matrix is None and big.verified is None and "proofs" in big.verification[0]


def _projection_ilp(t: Topology, f: int) -> int:
    """min Σ x_P over every contiguous path P towards a leaf, s.t. every joint set S is crossed ≥ |S|+2f+1 times."""
    from scipy.optimize import milp, LinearConstraint, Bounds
    paths = []
    for b in range(t.n):
        root_path = t.path_to_root(b)
        for a in range(len(root_path)):
            paths.append(set(root_path[a:]))
    rows, lo = [], []
    for k in range(1, t.n + 1):
        for S in combinations(range(t.n), k):
            rows.append([1 if set(S) & P else 0 for P in paths])
            lo.append(k + 2 * f + 1)
    res = milp(np.ones(len(paths)), constraints=LinearConstraint(np.array(rows), lo, np.inf),
               integrality=np.ones(len(paths)), bounds=Bounds(0, np.inf))
    return int(round(res.fun))


@pytest.mark.parametrize("text", ["f:3", "a:1 > (b:1, c:1)", "base:1 > (l:2, r:2)", "a:2 > (b:1, c:2 > (d:1, e:1))",
                                  "a:1, b:2", "w:1 > (x:1, y:1, z:1)"])
@pytest.mark.parametrize("f", [0, 1, 2])
def test_projection_bound_is_the_optimum_over_every_joint_set(text, f):
    t = parse_topology(text)
    r = topology_bound(t, f, search=False)
    assert r.lower == _projection_ilp(t, f)
    need, _ = subtree_needs(t, f)
    # the binding sets: no tendon path meets two of them, and their needs add up to the bound
    sets = [set(t.joint_index(j) for j in b) for b in r.binding]
    assert sum(len(s) + 2 * f + 1 for s in sets) == r.lower
    for P in (set(t.path_to_root(leaf)) for leaf in t.leaves):
        assert sum(bool(P & s) for s in sets) <= 1


@pytest.mark.parametrize("text", ["f:3", "base:1 > (l:2, r:2)", "a:2 > (b:1, c:2 > (d:1, e:1))", "a:1, b:2"])
def test_block_design_is_verified_independently_and_keeps_the_topology(text):
    t = parse_topology(text)
    for f in (1, 2):
        dt, B = composed_design(t, f)
        assert dt.m == t.n + len(t.leaves) * (2 * f + 1)
        A = dt.mask()
        assert all(B[i][j] == 0 for i in range(t.n) for j in range(dt.m) if not A[i, j])
        assert verify_fault_tolerance(B, f).ok


def test_gripper_bound_is_exact_by_search():
    r = topology_bound("base:1 > (left:2, right:2)", 1, time_limit=120)
    assert (r.lower, r.upper) == (10, 10) and r.verified
    B = [list(x) for x in r.matrix]
    A = r.design_topology.mask()
    assert all(B[i][j] == 0 for i in range(5) for j in range(10) if not A[i, j])
    assert verify_fault_tolerance(B, 1).ok


def test_routing_bound_decides_masks_against_brute_force():
    # too few tendons on joint 2: the projection proof
    r = routing_bound(ProblemSpec(2, 5, 1, routing="*****;00***"))
    assert r.status == "infeasible" and r.short == ("2",)
    # passes every projection yet has no pattern: brute force over all sign vectors agrees with the search
    for mask in ("*****;0****", "******;0*****"):
        A = allowed(mask)
        r = routing_bound(ProblemSpec(2, len(A[0]), 1, routing=mask))
        assert (r.status == "infeasible") == (not _brute_force_patterns(A, 1))
        if r.status == "feasible":
            assert verify_fault_tolerance([list(x) for x in r.matrix], 1).ok


# ------------------------------------------------------------------ command line
def test_cli_bound_answers_at_once_with_both_proofs(capsys):
    from synth.cli.main import main
    assert main(["bound", "--dof", "8", "--faults", "3"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("15 tendons: the fewest for 8 joints") and "lower bound (proof)" in out
    assert "upper bound (proof)" in out and "exact hyperplane test" in out
    assert main(["bound", "--topology", "base:1 > (left:2, right:2)", "--no-search", "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert (j["lower_bound"], j["upper_bound"], j["verified"]) == (10, 11, True) and j["min_tendons"] is None


@pytest.mark.parametrize("argv,flag", [
    (["bound", "--topology", "f:2 >"], "--topology"),
    (["bound", "--topology", "f:2", "--dof", "3"], "--dof"),
    (["patterns", "--topology", "f:2", "--criterion", "exact"], "--topology"),
    (["patterns", "--routing", "*****;0****"], "--criterion"),
    (["check", "--matrix", "1 -1 1 -1 1; 2 -1 0 1 -2", "--topology", "f:2[4@1, 1]"], "--topology"),
])
def test_cli_topology_errors_are_one_line(argv, flag, capsys):
    from synth.cli.main import main
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and flag in err and "Traceback" not in err


def test_cli_solve_and_check_carry_the_topology(tmp_path, capsys):
    from synth.cli.main import main
    out = tmp_path / "f.toml"
    assert main(["solve", "--topology", "finger:(mcp, pip)[5]", "--time-limit", "60", "--quiet", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "topology" in text and "rows       mcp, pip" in text
    from synth.problem.design import load_design
    d = load_design(out)
    assert d.topology is not None and d.joint_names == ("mcp", "pip") and d.tendon_names[0] == "finger.t1"
    assert verify_fault_tolerance(d.exact(), 1).ok
    assert main(["check", str(out), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["topology"]["projection"] == [{"set": "finger", "crossing": 5, "needed": 5}]
    # a matrix with a nonzero entry off a tendon's path is refused, naming the entry
    bad = tmp_path / "bad.toml"
    bad.write_text(out.read_text().replace('tendons = [["mcp", "pip"], ', 'tendons = [["mcp", "mcp"], '))
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "entry (2, 1) is nonzero" in err and "finger.t1" in err and "\n" not in err.strip()


def test_cli_bound_writes_its_design(tmp_path, capsys):
    from synth.cli.main import main
    out = tmp_path / "g.toml"
    assert main(["bound", "--topology", "base:1 > (l:1, r:1)", "-o", str(out), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["written"] == str(out) and j["lower_bound"] == j["upper_bound"] == 8
    from synth.problem.design import load_design
    d = load_design(out)
    assert d.topology.routing() == j["routing"] and verify_fault_tolerance(d.exact(), 1).ok


@pytest.mark.parametrize("mask", ["*******;****000;000****", "******;******;00****", "*****;0****"])
def test_orbit_blocking_and_plain_blocking_give_the_same_classes(mask, monkeypatch):
    import synth.signs.structural as structural
    A = allowed(mask)
    spec = ProblemSpec(A.shape[0], A.shape[1], faults=1, routing=mask)
    by_orbit = enumerate_patterns(spec, criterion="exact")
    monkeypatch.setattr(structural, "MAX_ORBIT_GROUP", 0)       # one solver call per labelled pattern
    plain = enumerate_patterns(spec, criterion="exact")
    assert "orbit blocked" in by_orbit.symmetry and "orbit blocked" not in plain.symmetry
    assert by_orbit.complete and plain.complete and by_orbit.count == plain.count
    assert sorted(by_orbit.orbit_sizes) == sorted(plain.orbit_sizes) and plain.solver_calls == plain.count + 1
    canon = lambda ps: sorted(tuple(sorted(p.items())) for p in ps)     # noqa: E731
    assert canon(by_orbit.representatives) == canon(plain.representatives)   # the same least member per class


@given(trees(), st.integers(0, 2))
@settings(max_examples=25, deadline=None)
def test_projection_bound_on_random_trees_against_the_milp(tree, f):
    sizes, attach, _ = tree
    k = len(sizes)
    children = {c: [d for d in range(k) if attach[d] == c] for c in range(-1, k)}

    def text(c):
        kids = children[c]
        s = f"c{c}:{sizes[c]}"
        if not kids:
            return s
        return s + " > " + (text(kids[0]) if len(kids) == 1 else "(" + ", ".join(text(d) for d in kids) + ")")
    t = parse_topology(", ".join(text(c) for c in children[-1]))
    if t.n > 8:
        return                               # 2^n joint sets in the MILP
    assert topology_bound(t, f, search=False).lower == _projection_ilp(t, f)
