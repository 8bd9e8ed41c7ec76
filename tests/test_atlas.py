"""Realisability atlas: realisers, final-polynomial certificates, the independent checker, the CLI."""
import importlib
import json
from fractions import Fraction
from itertools import combinations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.atlas import build_atlas, decide
from synth.atlas.bfp import FinalPolynomial, find_final_polynomial
from synth.atlas.check import check_final_polynomial
from synth.atlas.reorientation import reorientation_classes, reorientation_signs
from synth.cli.certify import check_certificate
from synth.cli.main import main
from synth.errors import InputError, SolverError
from synth.search.enumerate import enumerate_patterns
from synth.signs.chirotope import fault_tolerance_from_signs, is_uniform_chirotope
from synth.signs.combinatorics import minor_index
from synth.verify.checks import exact_minor_signs

#: Input data: the representative of a class that the (4, 8, 1) atlas refutes (signs of D1234, D1235, …
#: in lexicographic order; benchmarks/bench_atlas.py recomputes the whole atlas). The tests below do
#: not trust this label: they check it is a 1-fault-tolerant uniform chirotope, find the certificate
#: and check it twice.
REFUTED_4_8 = "+++--++--++-+++++--++-+-+--+-------++--++-++++--+++----++-++++++++++++"


def signs_of(text):
    return np.array([1 if c == "+" else -1 for c in text], dtype=np.int8)


def as_dict(x, n, m):
    return {tuple(S): int(s) for S, s in zip(minor_index(n, m).sets.tolist(), np.asarray(x).tolist())}


def certificate_file(decision, x, n, m, f):
    from synth.atlas.atlas import ClassEntry, certificate_json
    return json.loads(json.dumps(certificate_json(ClassEntry(1, 1, as_dict(x, n, m), decision), n, m, f)))


@pytest.fixture(scope="module")
def refuted():
    x = signs_of(REFUTED_4_8)
    d = decide(x, 4, 8)
    return x, d


# ------------------------------------------------------------------ realisation
def test_every_class_of_3_7_1_is_realised_and_rechecked():
    a = build_atlas(3, 7, 1)
    ref = enumerate_patterns(3, 7, 1, criterion="exact", keep=0)
    assert a.complete and a.classes == ref.classes == 30
    assert a.realisable_count == ref.count and a.nonrealisable_classes == 0 == a.undecided_classes
    for e in a.entries:
        assert e.realisation == "matrix"
        assert exact_minor_signs(e.decision.matrix) == e.pattern   # independent exact determinants
        assert all(v.denominator == 1 for r in e.decision.matrix for v in r)


@pytest.mark.parametrize("n, m, classes", [(3, 6, 4), (3, 7, 11), (4, 7, 11),
                                             pytest.param(3, 8, 135, marks=pytest.mark.slow)])
def test_reorientation_class_counts_and_every_class_is_realised(n, m, classes):
    # uniform oriented matroids up to relabelling, sign and reorientation (simple pseudoline
    # arrangements: 4, 11, 135; rank 4 on 7 is dual to rank 3 on 7): counted by the enumeration,
    # each class then realised exactly — so every uniform chirotope of that size is realisable
    rc = reorientation_classes(n, m)
    assert rc.complete and len(rc.representatives) == classes
    for x in rc.representatives:
        d = decide(x, n, m)
        assert d.status == "matrix"
        assert exact_minor_signs(d.matrix) == as_dict(x, n, m)


def test_reorientation_members_add_up_to_the_controllable_classes():
    # every relabelling class of totally cyclic (0-fault-tolerant) chirotopes lies in exactly one
    # reorientation class: the members found must add up to the exact classification's count
    for n, m in [(3, 6), (3, 7)]:
        rc = reorientation_classes(n, m, kind="totally cyclic")
        assert sum(rc.members) == enumerate_patterns(n, m, 0, criterion="exact", keep=0).classes
    rc = reorientation_classes(3, 7, kind="acyclic")
    assert len(rc.representatives) == 11


def test_reorientation_signs_flip_exactly_the_minors_through_negated_columns():
    rng = np.random.default_rng(3)
    B = rng.integers(-5, 6, size=(3, 6))
    F = reorientation_signs(3, 6)
    base = exact_minor_signs(B.tolist())
    from itertools import product
    rs = [(1,) + r for r in product((1, -1), repeat=5)]      # the rows' order: tendon 1 never negated
    for k in (1, 5, 17, 31):
        r = np.array(rs[k])
        got = exact_minor_signs((B * r[None, :]).tolist())
        assert [got[S] for S in sorted(got)] == [F[k, i] * base[S] for i, S in enumerate(sorted(base))]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([(3, 6), (3, 7), (4, 7), (2, 5)]), st.integers(0, 2 ** 32 - 1))
def test_patterns_of_random_matrices_are_realised_never_refuted(size, seed):
    n, m = size
    B = np.random.default_rng(seed).integers(-9, 10, size=(n, m)).tolist()
    pat = exact_minor_signs(B)
    if 0 in pat.values():
        return
    d = decide(pat, n, m)
    assert d.status == "matrix"      # realisable by construction: a certificate would be a bug
    assert exact_minor_signs(d.matrix) == pat
    x = np.array([pat[S] for S in sorted(pat)], dtype=np.int8)
    assert find_final_polynomial(x, n, m) is None


# ------------------------------------------------------------------ certificates
def test_refuted_pattern_has_a_checked_final_polynomial(refuted):
    x, d = refuted
    assert is_uniform_chirotope(x, 4, 8) and fault_tolerance_from_signs(x, 4, 8) == 1
    assert d.status == "certificate" and d.final_polynomial is not None
    assert check_final_polynomial(as_dict(x, 4, 8), 4, d.final_polynomial).ok
    res = check_certificate(certificate_file(d, x, 4, 8, 1))
    assert res.ok and res.claim == "not realisable"
    assert all(w > 0 for _, w in d.final_polynomial.rows)
    assert "0 > 0" in d.reason()


def test_checker_rejects_tampered_certificates(refuted):
    x, d = refuted
    good = certificate_file(d, x, 4, 8, 1)
    rows = good["certificate"]["rows"]
    bad_weight = json.loads(json.dumps(good))
    bad_weight["certificate"]["rows"][0]["weight"] += 1
    dropped = json.loads(json.dumps(good))
    dropped["certificate"]["rows"] = rows[1:]
    swapped = json.loads(json.dumps(good))
    r0 = swapped["certificate"]["rows"][0]
    r0["big"], r0["small"] = r0["small"], r0["big"]
    zero = json.loads(json.dumps(good))
    zero["certificate"]["rows"][0]["weight"] = 0
    flipped = json.loads(json.dumps(good))      # a pattern sign changed under the certificate
    A, abcd = rows[0]["A"], rows[0]["abcd"]
    key = "".join(str(i) for i in sorted(A + abcd[:2]))
    flipped["pattern"][key] = -flipped["pattern"][key]
    for bad in (bad_weight, dropped, swapped, zero, flipped):
        assert not check_certificate(bad).ok
    # the atlas's own checker agrees on the tampered weights
    fp = d.final_polynomial
    worse = FinalPolynomial(((fp.rows[0][0], fp.rows[0][1] + 1),) + fp.rows[1:])
    assert not check_final_polynomial(as_dict(x, 4, 8), 4, worse).ok
    assert not check_final_polynomial(as_dict(x, 4, 8), 4, FinalPolynomial(fp.rows[1:])).ok


def test_checker_rejects_a_tampered_matrix():
    n, m = 3, 7
    rep = enumerate_patterns(3, 7, 1, criterion="exact", keep=0).representatives[0]
    x = np.array([rep[S] for S in sorted(rep)], dtype=np.int8)
    d = decide(x, n, m)
    good = certificate_file(d, x, n, m, 1)
    assert check_certificate(good).ok
    B = [[Fraction(v) for v in r] for r in good["matrix"]]
    # move one column onto the span of two others: some minor becomes 0 (sign differs)
    bad = json.loads(json.dumps(good))
    bad["matrix"] = [[str(v) for v in r] for r in B]
    for i in range(n):
        bad["matrix"][i][6] = str(B[i][0] + B[i][1])
    assert not check_certificate(bad).ok
    neg = json.loads(json.dumps(good))          # negating a column flips every minor through it
    for i in range(n):
        neg["matrix"][i][2] = str(-B[i][2])
    res = check_certificate(neg)
    assert not res.ok and "differ" in res.problems[0]
    wrong_level = json.loads(json.dumps(good))  # the class is 1-fault tolerant, not 2
    wrong_level["faults"] = 2
    assert not check_certificate(wrong_level).ok


def test_not_a_chirotope_is_refuted_by_one_relation():
    from itertools import product
    # a controllable 2 x 5 sign pattern that breaks a Grassmann–Plücker relation (found by search)
    x = next(np.array(s, dtype=np.int8) for s in product((1, -1), repeat=10)
             if not is_uniform_chirotope(np.array(s), 2, 5) and fault_tolerance_from_signs(np.array(s), 2, 5) >= 0)
    d = decide(x, 2, 5)
    assert d.status == "certificate" and d.gp_violation is not None and "Grassmann" in d.reason()
    f = certificate_file(d, x, 2, 5, 0)
    assert f["certificate"]["kind"] == "grassmann-plucker"
    assert check_certificate(f).ok
    other = json.loads(json.dumps(f))      # another relation (one whose terms are not of one sign) is refused
    for q in combinations(range(1, 6), 4):
        other["certificate"]["abcd"] = list(q)
        if not check_certificate(other).ok:
            break
    else:
        pytest.fail("every relation has terms of one sign")
    assert not check_certificate(other).ok


# ------------------------------------------------------------------ guards
def test_decide_refuses_partial_and_nonuniform_patterns():
    with pytest.raises(InputError, match="every minor"):
        decide({(0, 1): 1}, 2, 4)
    with pytest.raises(InputError, match=r"\+1 or -1"):
        decide([1, 0, 1, 1, 1, 1], 2, 4)


def test_undecided_is_reported_not_counted(refuted):
    x, _ = refuted
    d = decide(x, 4, 8, certificates=False, more_tries=0, lp_realiser=False)
    assert d.status == "undecided" and d.realisable is None


def test_atlas_time_limit_leaves_classes_undecided():
    a = build_atlas(3, 7, 1, time_limit=0.3)
    assert a.undecided_classes + a.realisable_classes + a.nonrealisable_classes == a.classes
    assert a.realisable_count + a.nonrealisable_count + a.undecided_count == a.labelled
    if a.undecided_classes:
        assert not a.complete


def test_a_wrong_matrix_from_a_realiser_is_never_returned(monkeypatch):
    D = importlib.import_module("synth.atlas.decide")
    monkeypatch.setattr(D, "realise_sequential", lambda *a, **k: [[1, 0, 1, 1], [0, 1, 1, -1]])
    pat = exact_minor_signs([[1, 0, 1, -1], [0, 1, 1, 1]])
    with pytest.raises(SolverError, match="fails the exact check"):
        decide(pat, 2, 4)


def test_a_wrong_final_polynomial_is_never_returned(monkeypatch, refuted):
    D = importlib.import_module("synth.atlas.decide")
    x, d = refuted
    fp = d.final_polynomial
    monkeypatch.setattr(D, "find_final_polynomial", lambda *a: FinalPolynomial(fp.rows[1:]))
    monkeypatch.setattr(D, "realise_sequential", lambda *a, **k: None)
    with pytest.raises(SolverError, match="final polynomial failed"):
        decide(x, 4, 8, lp_realiser=False, more_tries=0)


# ------------------------------------------------------------------ CLI
def test_cli_realise_json_and_certificates(tmp_path, capsys):
    out = tmp_path / "certs"
    assert main(["patterns", "--dof", "3", "--tendons", "6", "--faults", "1", "--criterion", "exact",
                 "--realise", "--certificates", str(out), "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    for k in ("realisable_classes", "realisable_count", "nonrealisable_classes", "nonrealisable_count",
              "undecided_classes"):
        assert k in j
    assert j["realisable_classes"] == j["classes"] == 1 and j["realisable_count"] == j["count"] == 120
    assert j["atlas"][0]["realisation"] == "matrix"
    files = sorted(out.glob("class-*.json"))
    assert len(files) == 1 and (out / "atlas.json").exists()
    assert main(["certify", str(out)]) == 0
    assert "1 of 1" in capsys.readouterr().out
    d = json.loads(files[0].read_text())
    for row in d["matrix"]:                      # negate tendon 1: every minor through it flips
        row[0] = str(-Fraction(row[0]))
    files[0].write_text(json.dumps(d))
    assert main(["certify", str(files[0])]) == 1
    assert "FAILED" in capsys.readouterr().out


def test_cli_bad_input_one_line_exit_2(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["patterns", "--dof", "3", "--tendons", "6", "--criterion", "exact", "--realise",
                 "--certificates", str(f)]) == 2
    assert main(["patterns", "--dof", "3", "--tendons", "6", "--realise"]) == 2
    assert main(["patterns", "--dof", "3", "--tendons", "6", "--criterion", "exact", "--realise",
                 "--method", "plain"]) == 2
    assert main(["certify", str(f)]) == 2
    assert main(["certify", str(tmp_path / "missing.json")]) == 2
    (tmp_path / "atlas.json").write_text(json.dumps({"format": "other"}))
    assert main(["certify", str(tmp_path / "atlas.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 6 and all(e.startswith("synth: error:") for e in err)


def test_certify_imports_nothing_of_the_atlas():
    import ast
    import inspect

    import synth.cli.certify as C
    tree = ast.parse(inspect.getsource(C))
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | \
        {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not any(m and m.startswith(("synth.atlas", "synth.signs")) for m in mods)


def test_solve_screen_drops_refuted_classes_and_starts_from_the_matrix(refuted):
    from synth.atlas.hook import screen_candidates
    x, _ = refuted
    B = np.random.default_rng(0).integers(-5, 6, size=(4, 8)).tolist()
    good = exact_minor_signs(B)
    assert 0 not in good.values()
    partial = {(0, 1, 2, 3): 1}
    sc = screen_candidates([as_dict(x, 4, 8), good, partial], 4, 8, radius_max=2.0)
    assert [i for i, _ in sc.refuted] == [0] and sc.kept == [1, 2]
    start = sc.starts[1]
    assert np.abs(start).max() == pytest.approx(2.0)
    assert exact_minor_signs(start.tolist()) == good        # the start already has every sign
    assert 2 not in sc.decisions                            # partial patterns are left to solve


def test_sequential_cofactors_are_determinants():
    from synth.atlas.sequential import _cofactor
    from synth.signs.exact import det_int
    rng = np.random.default_rng(7)
    for n in (2, 3, 4, 5):
        for _ in range(30):
            C = rng.integers(-9, 10, size=(n - 1, n)).tolist()
            v = rng.integers(-9, 10, size=n).tolist()
            M = [[C[j][i] for j in range(n - 1)] + [v[i]] for i in range(n)]
            assert sum(a * b for a, b in zip(_cofactor(C, n), v)) == det_int(M)


# ------------------------------------------------------------------ Ringel: rank 3 on 9 elements
#: Input data: the perturbation signs of the nine Pappus lines (in the order pappus_perturbations lists
#: the zero minors) that the full scan below finds refuted, with their negation. The default test only
#: re-derives their certificates; the slow test (and benchmarks/bench_atlas.py) recomputes all 512.
RINGEL_SIGNS = (1, -1, 1, 1, -1, -1, 1, 1, 1)


def test_pappus_has_exactly_its_nine_lines():
    from synth.atlas.examples import pappus_perturbations
    zeros, _ = pappus_perturbations()
    A, B, C = (0, 1, 2), (3, 4, 5), {(0, 1): 6, (0, 2): 7, (1, 2): 8}
    lines = {A, B, (6, 7, 8)}
    for (i, j), c in C.items():
        lines |= {tuple(sorted((A[i], B[j], c))), tuple(sorted((A[j], B[i], c)))}
    assert set(zeros) == lines and len(zeros) == 9


def test_ringel_perturbation_of_pappus_is_refuted():
    from synth.atlas.examples import pappus_perturbations
    from synth.atlas.reorientation import reorientation_key
    zeros, gen = pappus_perturbations()
    xs = {tuple(int(x[minor_index(3, 9).position(S)]) for S in zeros): x for x in gen}
    refuted = []
    for sg in (RINGEL_SIGNS, tuple(-s for s in RINGEL_SIGNS)):
        x = xs[sg]
        assert is_uniform_chirotope(x, 3, 9)
        d = decide(x, 3, 9)
        assert d.status == "certificate" and d.final_polynomial is not None
        assert check_final_polynomial(as_dict(x, 3, 9), 3, d.final_polynomial).ok
        # a final polynomial holds for every reorientation (each relation's terms flip together):
        # the same certificate, for a controllable reorientation, passes the independent checker
        from synth.atlas.reorientation import reorientation_signs, totally_cyclic_mask
        Y = reorientation_signs(3, 9) * x[None, :]
        y = Y[totally_cyclic_mask(Y, 3, 9)][0]
        assert check_certificate(certificate_file(d, y, 3, 9, fault_tolerance_from_signs(y, 3, 9))).ok
        refuted.append(reorientation_key(x, 3, 9))
    assert refuted[0] == refuted[1]                       # one reorientation class
    # flipping the Pappus line's sign alone gives a realisable perturbation
    other = RINGEL_SIGNS[:8] + (-RINGEL_SIGNS[8],)
    d = decide(xs[other], 3, 9)
    assert d.status == "matrix" and exact_minor_signs(d.matrix) == as_dict(xs[other], 3, 9)


@pytest.mark.slow
def test_all_512_pappus_perturbations_decided():
    from synth.atlas.examples import pappus_perturbations
    zeros, gen = pappus_perturbations()
    got = {"matrix": [], "certificate": [], "undecided": []}
    for x in gen:
        assert is_uniform_chirotope(x, 3, 9)
        got[decide(x, 3, 9).status].append(tuple(int(x[minor_index(3, 9).position(S)]) for S in zeros))
    assert sorted(got["certificate"]) == sorted([RINGEL_SIGNS, tuple(-s for s in RINGEL_SIGNS)])
    assert len(got["matrix"]) == 510 and not got["undecided"]


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([(2, 4), (3, 6), (3, 7), (4, 7)]), st.integers(0, 2 ** 32 - 1))
def test_acyclic_and_totally_cyclic_masks_against_lps(size, seed):
    from scipy.optimize import linprog

    from synth.atlas.reorientation import acyclic_mask, totally_cyclic_mask
    n, m = size
    B = np.random.default_rng(seed).integers(-6, 7, size=(n, m))
    pat = exact_minor_signs(B.tolist())
    if 0 in pat.values():
        return
    x = np.array([[pat[S] for S in sorted(pat)]], dtype=np.int8)
    # acyclic: some y has yᵀb_j ≥ 1 for every column; totally cyclic: some ξ ≥ 1 has Bξ = 0
    acyc = linprog(np.zeros(n), A_ub=-B.T, b_ub=-np.ones(m), bounds=[(None, None)] * n).status == 0
    tcyc = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m).status == 0
    assert bool(acyclic_mask(x, n, m)[0]) == acyc
    assert bool(totally_cyclic_mask(x, n, m)[0]) == tcyc


def test_certificate_lines_multiply_to_x_greater_than_x(refuted):
    import re
    from collections import Counter

    from synth.atlas.decide import certificate_lines
    _, d = refuted
    lines = certificate_lines(d, 8, limit=10_000)
    assert len(lines) == len(d.final_polynomial)
    left, right = Counter(), Counter()
    for line in lines:
        w = int(line.split(" × ")[0]) if " × " in line else 1
        lhs, rhs = line.split(" > ")
        for k in re.findall(r"D\d+", lhs):
            left[k] += w
        for k in re.findall(r"D\d+", rhs):
            right[k] += w
    assert left == right and left


def test_solve_refuses_a_refuted_pattern_with_its_certificate(refuted, capsys):
    from synth.pipeline.solve import solve
    from synth.status import PROVED_IMPOSSIBLE, Status
    x, _ = refuted
    r = solve(4, 8, pattern=as_dict(x, 4, 8), time_limit=60)
    assert r.status == Status.NOT_REALISABLE and r.status in PROVED_IMPOSSIBLE and r.matrix is None
    assert "cannot be built" in r.message and "X > X" in r.message
    # the same from the command line, the pattern inline (70 labels)
    text = ",".join(l + ("+" if s > 0 else "-") for l, s in zip(minor_index(4, 8).labels, x.tolist()))
    assert main(["solve", "--dof", "4", "--tendons", "8", "--pattern", text]) != 0
    assert "cannot be built" in capsys.readouterr().out


def test_solve_plan_gets_the_atlas_start():
    from synth.atlas.hook import apply_to_plan
    from synth.pipeline.solve import Plan
    from synth.problem.spec import ProblemSpec
    rng = np.random.default_rng(5)
    pat = {(0, 1, 2): 0}
    while 0 in pat.values():
        pat = exact_minor_signs(rng.integers(-5, 6, size=(3, 7)).tolist())
    plan = apply_to_plan(Plan("given", [pat], "pattern given"), ProblemSpec(3, 7))
    assert plan.status is None and list(plan.starts) == [0]
    assert exact_minor_signs(plan.starts[0].tolist()) == pat and np.abs(plan.starts[0]).max() <= 1.0
    masked = apply_to_plan(Plan("given", [pat], ""), ProblemSpec(3, 7, routing="*******;*******;*******"))
    assert masked.status is None


def test_refusal_message_lists_every_row_and_they_balance(refuted):
    # the reader's proof: the numbered rows of the message, each |P| > |Q| (with its weight), must
    # carry every minor equally often on both sides — recounted here from the printed text
    import re
    from collections import Counter

    from synth.atlas.hook import REFUSAL_ROWS, refusal_message
    _, d = refuted
    msg = refusal_message(d, 8)
    rows = re.findall(r"^\s+\d+\. (?:(\d+) × )?\|([^|]+)\| > \|([^|]+)\|$", msg, flags=re.M)
    k = len(d.final_polynomial)
    assert len(rows) == (k if k <= REFUSAL_ROWS else 12) and f"{k} such relations" in msg
    left, right = Counter(), Counter()
    for w, lhs, rhs in rows:
        for side, text in ((left, lhs), (right, rhs)):
            for minor in re.findall(r"D\d+", text):
                side[minor] += int(w or 1)
    if k <= REFUSAL_ROWS:
        assert left == right and left
    for line in msg.splitlines()[1:]:
        assert line.startswith(" " * 20)          # under the value column of solve's report


def test_pattern_certificate_file_is_rechecked_by_certify(refuted, tmp_path):
    from synth.atlas import pattern_certificate
    x, _ = refuted
    path = tmp_path / "p.json"
    c = pattern_certificate(x, 4, 8, path=path)
    assert c["realisation"] == "certificate" and c["faults"] == 1
    assert check_certificate(json.loads(path.read_text())).ok
    with pytest.raises(InputError):              # all + : not controllable, no level to certify
        pattern_certificate(np.ones(10, dtype=np.int8), 2, 5, path=tmp_path / "q.json")
    assert not (tmp_path / "q.json").exists()
