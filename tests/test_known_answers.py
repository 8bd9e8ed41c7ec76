"""Known answers: every shipped design in problems/ against its [expect] table."""
from pathlib import Path

import pytest

from synth import analyse, load_design
from synth.verify import verify_fault_tolerance

PROBLEMS = sorted((Path(__file__).parent.parent / "problems").glob("*.toml"))
DESIGNS = [p for p in PROBLEMS if "expect" in load_design(p).__dict__ and load_design(p).expect
           and "structure_matrix" in p.read_text()]


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_known_answer(path):
    d = load_design(path)
    a = analyse(d)
    exp = d.expect
    assert a.controllable == exp["controllable"]
    assert a.fault_tolerance == exp["fault_tolerance"]
    if "rank" in exp:
        assert a.rank == exp["rank"]
    if "fatal_failures" in exp:
        assert [[i + 1 for i in F] for F in a.fatal_failures] == exp["fatal_failures"]
    if "satisfies" in exp:
        assert sorted(k for k, v in a.named_patterns.items() if v == "yes") == sorted(exp["satisfies"])
    if "paper_criterion" in exp:
        assert a.paper_criterion.passes == exp["paper_criterion"]
    # the claim is re-checked by the independent LP + exact-certificate verifier
    v = verify_fault_tolerance(d.exact(), a.fault_tolerance, list(a.fatal_failures[:1]) or None)
    assert v.ok, v.problems
