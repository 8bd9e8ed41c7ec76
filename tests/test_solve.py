"""End-to-end synthesis: every printed design passes the independent checker."""
import json
from fractions import Fraction
from itertools import product

import pytest

from synth import InputError, analyse, load_design
from synth.cli.main import main
from synth.criteria.generate import paper_criterion_holds, paper_variables
from synth.pipeline.solve import parse_pattern, solve, solve_text
from synth.problem.spec import parse_routing
from synth.signs.combinatorics import parse_label
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance, verify_signs

JSON_KEYS = {"dof", "tendons", "faults", "criterion", "pattern", "matrix", "minor_signs", "minor_margin",
             "fault_tolerance", "capacity_radius", "fault_tolerant_capacity", "verified"}


def independently_checked(r, faults):
    """The solve result, re-checked from scratch by synth.verify (LPs + exact certificates)."""
    assert r.status == "solved" and r.verified
    B = [list(row) for row in r.matrix]
    a = analyse(B, faults=faults, limits=r.limits)
    assert a.fault_tolerance == r.fault_tolerance >= faults
    v = verify_fault_tolerance(B, a.fault_tolerance, list(a.fatal_failures[:1]))
    assert v.ok, v.problems
    if r.pattern:
        assert verify_signs(B, r.pattern).ok
    signs = exact_minor_signs(B)
    assert {k: v for k, v in r.minor_signs.items()} == {
        "".join(str(i + 1) for i in S) if r.tendons < 10 else ",".join(str(i + 1) for i in S): s
        for S, s in signs.items()}
    assert r.fault_tolerant_capacity == pytest.approx(a.fault_tolerant_capacity, rel=1e-12)
    return a


def test_paper_criterion_2_5_gives_10_or_11():
    r = solve(2, 5, seed=0)
    a = independently_checked(r, 1)
    assert "yes" in (a.named_patterns["(10)"], a.named_patterns["(11)"])


def test_paper_criterion_3_7_gives_17_or_18():
    r = solve(3, 7, seed=0)
    a = independently_checked(r, 1)
    assert "yes" in (a.named_patterns["(17)"], a.named_patterns["(18)"])
    assert a.paper_criterion.passes
    # both printed classes were tried, and the best fault-tolerant capacity was kept
    assert {c.name for c in r.classes} == {"(17)", "(18)"}
    assert r.fault_tolerant_capacity == pytest.approx(max(c.fault_tolerant_capacity for c in r.classes), rel=1e-12)


def test_seed_reproduces_and_limits_hold_exactly():
    kw = dict(radius_max=0.8, radius_min=0.05, tension_min=0.1, tension_max=2.0, seed=4, starts=2)
    r1, r2 = solve(3, 7, **kw), solve(3, 7, **kw)
    assert r1.matrix == r2.matrix
    independently_checked(r1, 1)
    for row in r1.matrix:
        for q in row:
            assert abs(q) <= Fraction(4, 5) and (q == 0 or abs(q) >= Fraction(1, 20))
    # capacity is computed with the tension limits asked for
    a = analyse([list(x) for x in r1.matrix], faults=1)
    from synth.analysis.capacity import capacity_profile
    cp = capacity_profile(a.design.as_array(), 0.1, 2.0, 1)
    assert r1.fault_tolerant_capacity == pytest.approx(cp.fault_tolerant_capacity, rel=1e-12)


def test_routing_mask_is_respected_exactly():
    mask = "-+0-+0*;*++-+++;-+*00--"     # the sign layout of the paper's own (17) matrix, a few entries free
    r = solve(3, 7, routing=mask, seed=1, starts=2)
    independently_checked(r, 1)
    M = parse_routing(mask, 3, 7)
    for i in range(3):
        for j in range(7):
            q = r.matrix[i][j]
            assert {"0": q == 0, "+": q > 0, "-": q < 0, "*": True}[M[i, j]]


def test_exact_criterion_3_6_is_fault_tolerant():
    r = solve(3, 6, criterion="exact", seed=0)
    independently_checked(r, 1)


def test_paper_criterion_has_no_pattern_for_3_6():
    r = solve(3, 6, criterion="paper")
    assert r.status == "no_pattern" and r.matrix is None
    # brute force over every sign combination of the criterion's minors (independent of the SAT search)
    vs = paper_variables(3, 6, 1)
    assert not any(paper_criterion_holds(dict(zip(vs, sg)), 3, 6, 1) for sg in product((1, -1), repeat=len(vs)))


def test_given_pattern_is_realised():
    text = "12+ 13+ 14- 15- 23- 24+ 25+ 34- 35+"      # (10)
    r = solve(2, 5, pattern=text, margin=0.05)
    a = independently_checked(r, 1)
    assert a.named_patterns["(10)"] == "yes"
    B = [list(row) for row in r.matrix]
    from synth.signs.minors import exact_minor
    assert all(abs(exact_minor(B, S)) >= Fraction(1, 20) for S in r.pattern)


def test_given_non_chirotope_is_reported():
    r = solve(2, 4, faults=0, pattern="12+,34+,13-,24+,14+,23+")
    assert r.status == "not_realised" and r.matrix is None and "chirotope" in r.message


def test_direct_mode_for_many_minors():
    r = solve(4, 9, faults=1, seed=0, starts=2)
    assert r.method == "direct" and "directly" in r.search
    independently_checked(r, 1)
    # no sign is fixed in direct mode, so --margin is reported, not imposed, and says so
    assert r.to_json()["margin_imposed"] is False
    assert "NOT imposed" in solve_text(r)


def test_margin_is_imposed_when_patterns_are_enumerated():
    r = solve(2, 5, margin=0.05, seed=0)
    assert r.to_json()["margin_imposed"] is True
    assert r.minor_margin >= 0.05 * (1 - 1e-9)


def test_rounding_keeps_the_optimised_capacity():
    # (2, 5, 1): the optimum is a vertex, ~0.60739056325720; rounding to short decimals used to cost 1.4e-7
    r = solve(2, 5, criterion="exact", seed=0)
    independently_checked(r, 1)
    assert r.fault_tolerant_capacity > 0.6073905632571


def test_cli_json_and_design_file_round_trip(tmp_path, capsys):
    out = tmp_path / "design.toml"
    assert main(["solve", "--dof", "2", "--tendons", "5", "--json", "--quiet", "-o", str(out)]) == 0
    js = json.loads(capsys.readouterr().out)
    assert JSON_KEYS <= set(js)
    assert js["verified"] is True and js["fault_tolerance"] >= 1
    d = load_design(out)
    assert [[float(q) for q in row] for row in d.matrix] == js["matrix"]
    a = analyse(d)
    assert a.fault_tolerance == js["fault_tolerance"]
    assert a.fault_tolerant_capacity == pytest.approx(js["fault_tolerant_capacity"], rel=1e-12)
    assert main(["check", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["fault_tolerance"] == js["fault_tolerance"]


@pytest.mark.parametrize("argv,word", [
    (["--routing", "++;+-"], "--routing"),
    (["--radius-min", "2"], "--radius-min"),
    (["--faults", "9"], "--faults"),
    (["--pattern", "12"], "--pattern"),
    (["--tension-max", "-1"], "--tension-max"),
])
def test_cli_bad_input_is_one_line(argv, word, capsys):
    assert main(["solve", "--dof", "2", "--tendons", "5", "--quiet"] + argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("synth: error:") and word in err and "\n" not in err


def test_no_file_written_without_a_design(tmp_path, capsys):
    out = tmp_path / "none.toml"
    assert main(["solve", "--dof", "3", "--tendons", "6", "--quiet", "-o", str(out)]) == 1
    assert not out.exists() and not (tmp_path / "none.toml.tmp").exists()


def test_parse_pattern_formats():
    p = parse_pattern("D12>0 D13<0\n# comment\n14+", 2, 5)
    assert p == {parse_label("12", 5): 1, parse_label("13", 5): -1, parse_label("14", 5): 1}
    with pytest.raises(InputError, match="both signs"):
        parse_pattern("12+,12-", 2, 5)


def test_exact_criterion_tries_every_class_and_keeps_the_best():
    from synth.search.enumerate import enumerate_patterns

    r = solve(3, 7, criterion="exact", seed=0)
    a = independently_checked(r, 1)
    classes = enumerate_patterns(3, 7, 1, criterion="exact").classes
    assert len(r.classes) == classes
    # every uniform rank-3 oriented matroid on 7 elements is realisable (Goodman-Pollack): each class
    # was screened (float run) and the best few were realised and checked exactly
    assert all(c.status in ("realised", "screened") and c.screen_capacity > 0 for c in r.classes)
    refined = [c for c in r.classes if c.refined]
    assert refined and all(c.status == "realised" for c in refined)
    assert all(c.fault_tolerant_capacity is None for c in r.classes if not c.refined)
    assert r.fault_tolerant_capacity == pytest.approx(max(c.fault_tolerant_capacity for c in refined), rel=1e-12)
    best_screen = max(c.screen_capacity for c in r.classes)
    assert r.fault_tolerant_capacity >= best_screen - 1e-12
    # the design's full sign pattern is the class it came from
    assert all(a.minor_signs[k] == s for k, s in
               {"".join(str(i + 1) for i in S): s for S, s in r.pattern.items()}.items())
    # the exact criterion covers the paper's patterns' full classes: its best is at least as strong
    assert r.fault_tolerant_capacity >= solve(3, 7, seed=0).fault_tolerant_capacity - 1e-9


def test_cli_routing_mask_may_start_with_minus(capsys):
    mask = "-+0-+0*;*++-+++;-+*00--"
    assert main(["solve", "--dof", "3", "--tendons", "7", "--routing", mask, "--json", "--quiet"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["verified"] and js["routing"] == mask


def test_exact_criterion_does_not_depend_on_the_class_representatives():
    """Renumbering tendons and negating a row preserve every limit, so the capacity of a class does
    not depend on which member of it the search returns; the screening's short runs still do (a
    class can be ranked below its true place, or end in a second local optimum), so this checks
    the chosen design stays within 2 % of the reference for relabelled representatives. The
    relabelled classes go through solve's own realisation and verification steps."""
    import time

    import numpy as np

    from synth.pipeline.solve import Plan, Run, normalise_sign, realise_classes, verified_result
    from synth.problem.spec import ProblemSpec
    from synth.search import enumerate_patterns
    from synth.settings import SolveSettings
    from synth.signs.combinatorics import minor_index
    from synth.signs.symmetry import act

    n, m = 3, 7
    ps = enumerate_patterns(n, m, 1, criterion="exact")
    sets = [tuple(S) for S in minor_index(n, m).sets.tolist()]

    def relabel(p, perm, sign):
        y = act(n, m, perm, np.array([p[S] for S in sets], dtype=np.int8), sign)
        return {S: int(v) for S, v in zip(sets, y)}

    def solve_classes(reps):
        st = SolveSettings()
        run = Run(ProblemSpec(n, m, seed=0), st, "exact", st.default_starts(n, m), time.monotonic(), lambda s: None)
        plan = Plan("patterns", [normalise_sign(p) for p in reps], "relabelled classes")
        return verified_result(run, plan, realise_classes(run, plan))

    ref = solve_classes(ps.representatives)
    independently_checked(ref, 1)
    rng = np.random.default_rng(3)
    for _ in range(2):
        reps = [relabel(p, rng.permutation(m).tolist(), int(rng.choice([-1, 1]))) for p in ps.representatives]
        r = solve_classes(reps)
        independently_checked(r, 1)
        assert r.fault_tolerant_capacity == pytest.approx(ref.fault_tolerant_capacity, rel=2e-2)


def test_entries_at_the_radius_limit_are_exact_and_long_entries_are_marked():
    from fractions import Fraction

    from synth.report.solve import SHOWN_DIGITS, short_entry as _short, solve_text
    r = solve(3, 7, faults=1, seed=0)
    for row in r.matrix:
        for q in row:
            assert not (0 < abs(1 - abs(Fraction(q))) < Fraction(1, 10 ** 9))   # ±1 exactly, or clearly inside
    assert _short(Fraction(1, 4)) == "0.25" and _short(Fraction(-1)) == "-1"
    q = Fraction(1234567891234, 10 ** 13)
    long = _short(q)
    assert long.endswith("…") and abs(float(long[:-1]) - float(q)) < 10 ** -SHOWN_DIGITS
    text = solve_text(r)
    assert ("…" in text) == ("shown to" in text)


def test_direct_mode_polish_does_not_collapse_a_minor():
    """Direct optimisation (126 minors) fixes no signs; its final polish must not buy capacity by
    driving a minor to zero (it did at (6,13,1): margin 5e-15). A polish that returns a matrix with
    two equal columns (every minor holding both is zero) and claims more capacity is refused."""
    import numpy as np

    from synth.realise.sqp import sqp_polish
    from synth.settings import RealiseSettings, SolveSettings

    calls = []

    def collapsing(x0, *a, **k):
        xq, sq, nq = sqp_polish(x0, *a, **k)
        bad = np.array(xq, dtype=float).reshape(4, 9)
        bad[:, 1] = bad[:, 0]
        calls.append(1)
        return bad.ravel(), sq + 1.0, nq

    rs = RealiseSettings()
    r = solve(4, 9, faults=1, seed=0, settings=SolveSettings(realise=rs.with_(polish=rs.polish.with_(method=collapsing))))
    assert calls and r.method == "direct" and r.verified
    assert r.minor_margin > 1e-3


@pytest.mark.parametrize("n,m,f", [(2, 4, 1), (3, 5, 1), (4, 6, 1), (2, 6, 2), (3, 7, 2)])
def test_below_n_plus_2f_plus_1_tendons_no_pattern_exists(n, m, f):
    """m = n + 2f: the exhaustive exact search finds no fault-tolerant pattern (the theorem's
    instances, independently of its proof), and solve says so at once, with the reason."""
    from synth.search.enumerate import enumerate_patterns
    ps = enumerate_patterns(n, m, f, criterion="exact", keep=0)
    assert ps.complete and ps.count == 0
    r = solve(n, m, faults=f, criterion="exact")
    assert r.status == "no_pattern" and r.matrix is None and "n + 2f + 1" in r.message


def test_a_size_too_large_to_search_below_the_bound_is_no_pattern_not_unrealised():
    """(4, 8, 2): the class search cannot finish in seconds, so solve used to answer 'no matrix
    found' (not realised); 8 < 4 + 2·2 + 1 proves that none exists."""
    r = solve(4, 8, faults=2, criterion="exact", time_limit=20)
    assert r.status == "no_pattern" and "9 tendons are needed" in r.message
