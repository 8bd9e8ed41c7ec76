"""Known answers: every shipped design in problems/ against its [expect] table.

The expectations are the paper's facts (Fig. 2, Fig. 4 and the III-B matrix
satisfy (10)/(17) and are 1-fault tolerant; antagonistic pairs are not) and
answers that follow by hand from the geometry, stated in each file's comment.
Each analysis is also re-checked by the independent verifier.
"""
import json
from pathlib import Path

import pytest

from synth import analyse, load_design
from synth.cli.main import main
from synth.verify.checks import verify_fault_tolerance

PROBLEMS = sorted((Path(__file__).parent.parent / "problems").glob("*.toml"))
DESIGNS = [p for p in PROBLEMS if "structure_matrix" in p.read_text() and load_design(p).expect]


def test_every_shipped_design_has_an_expectation():
    assert len(DESIGNS) == len(PROBLEMS) >= 9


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


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_synth_check_runs_on_shipped_design(path, capsys):
    assert main(["check", str(path)]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[1].split()[0] == "verdict"
    assert main(["check", "--json", str(path)]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["fault_tolerance"] == load_design(path).expect["fault_tolerance"]


def test_paper_facts():
    """DESIGN.md section 3, stated directly."""
    root = Path(__file__).parent.parent / "problems"
    for name, pattern in (("fig2", "(10)"), ("fig4", "(10)"), ("paper_3dof", "(17)")):
        a = analyse(load_design(root / f"{name}.toml"))
        assert a.named_patterns[pattern] == "yes" and a.fault_tolerance == 1
    for name in ("antagonistic_2dof", "antagonistic_3dof"):
        a = analyse(load_design(root / f"{name}.toml"))
        assert a.controllable and a.fault_tolerance == 0
