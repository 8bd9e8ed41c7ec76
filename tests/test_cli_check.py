"""``synth check`` as a user runs it: JSON keys and values, text report, bad input."""
from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from synth.cli.main import main
from synth.criteria.named import NAMED_PATTERNS
from synth.signs.combinatorics import label

ROOT = Path(__file__).parent.parent
FIG2 = str(ROOT / "problems" / "fig2.toml")


def run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as e:     # argparse errors
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def check_json(argv, capsys) -> dict:
    code, out, err = run(["check", "--json", *argv], capsys)
    assert code == 0, err
    return json.loads(out)


# ----------------------------------------------------------------------------- JSON

def test_json_keys_and_types(capsys):
    j = check_json([FIG2], capsys)
    for key in ("dof", "tendons", "rank", "controllable", "fault_tolerance", "fatal_failures",
                "positive_null_vector", "witness", "minor_signs", "paper_criterion", "capacity_radius",
                "fault_tolerant_capacity"):
        assert key in j, key
    # the paper's facts: Fig. 2 is 1-fault tolerant and has the signs of pattern (10)
    assert (j["dof"], j["tendons"], j["rank"], j["controllable"], j["fault_tolerance"]) == (2, 5, 2, True, 1)
    assert j["minor_signs"] == {label(S, 5): s for S, s in NAMED_PATTERNS["(10)"][2].items()} | \
        {"45": j["minor_signs"]["45"]}                                   # (10) leaves D45 free
    assert j["witness"] is None
    # the fatal sets, 1-based: exactly the pairs after whose loss an LP finds no ξ ≥ 1 with Bξ = 0
    B = np.array([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
    killing = [[a + 1, b + 1] for a, b in combinations(range(5), 2)
               if linprog(np.zeros(3), A_eq=np.delete(B, [a, b], axis=1), b_eq=[0, 0], bounds=[(1, None)] * 3,
                          method="highs").status == 2]
    assert j["fatal_failures"] == killing and len(killing) > 0
    assert j["paper_criterion"]["passes"] is True
    assert all(isinstance(c["passes"], bool) for c in j["paper_criterion"]["cases"])
    assert isinstance(j["capacity_radius"], float) and j["fault_tolerant_capacity"] <= j["capacity_radius"]


def test_json_certificates_verify(capsys):
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    j = check_json(["--matrix", "; ".join(" ".join(map(str, r)) for r in B)], capsys)
    xi = [Fraction(s) for s in j["positive_null_vector"]]
    Bx = [[Fraction(str(x)) for x in r] for r in B]
    assert all(x > 0 for x in xi) and all(sum(a * b for a, b in zip(r, xi)) == 0 for r in Bx)

    j = check_json(["--matrix", "1 0 -1 2; 0 1 0 3"], capsys)           # nothing pulls joint 2 down
    assert j["controllable"] is False and j["fault_tolerance"] == -1 and j["positive_null_vector"] is None
    d = [Fraction(s) for s in j["witness"]]
    cols = [(1, 0), (0, 1), (-1, 0), (2, 3)]
    assert any(d) and all(d[0] * x + d[1] * y <= 0 for x, y in cols)
    assert j["fatal_failures"] == []


def test_json_minor_labels_with_many_tendons(capsys):
    j = check_json(["--matrix", "1 0 -1 0 1 1 -1 -1 2 -2 3; 0 1 0 -1 1 -1 1 -1 1 1 -1"], capsys)
    assert j["tendons"] == 11 and len(j["minor_signs"]) == 55
    assert j["minor_signs"]["1,3"] == 0 and j["minor_signs"]["10,11"] in (1, -1)
    assert set(j["minor_signs"].values()) <= {-1, 0, 1}


def test_all_fatal_and_limit(capsys):
    small = check_json([FIG2], capsys)["fatal_failures"]
    every = check_json([FIG2, "--all-fatal"], capsys)
    assert set(map(tuple, small)) <= set(map(tuple, every["fatal_failures"]))
    assert every["fatal_failures_complete"] is True
    lim = check_json([FIG2, "--all-fatal", "--limit", "2"], capsys)
    assert lim["fatal_failures"] == every["fatal_failures"][:2] and lim["fatal_failures_complete"] is False


def test_faults_option_changes_paper_cases(capsys):
    j = check_json([FIG2, "--faults", "2"], capsys)
    assert len(j["paper_criterion"]["cases"]) == 10 and j["paper_criterion"]["passes"] is False
    assert j["fault_tolerance"] == 1     # the level itself does not depend on --faults


# ----------------------------------------------------------------------------- text

def test_text_verdict_first(capsys):
    code, out, err = run(["check", FIG2], capsys)
    lines = out.splitlines()
    assert code == 0 and err == ""
    assert lines[1].split()[0] == "verdict" and "1-fault tolerant" in lines[1]
    assert all(len(line) <= 110 for line in lines)
    col = lines[1].index("controllable")
    for line in lines[2:5]:         # labels aligned
        assert line[col - 1] == " " and line[col] != " "

    code, out, _ = run(["check", "--matrix", "1 1; 1 -1"], capsys)
    assert code == 0 and "NOT controllable" in out.splitlines()[1] and "witness" in out


# ----------------------------------------------------------------------------- bad input

BAD_FILES = {
    "malformed": ("structure_matrix = [[1, 2], [3\n", "TOML"),
    "ragged": ("structure_matrix = [[1, 2, 3], [3, 4]]\n", "ragged"),
    "nan": ("structure_matrix = [[1, nan, 3], [3, 4, 5]]\n", "finite"),
    "inf": ("structure_matrix = [[1, -inf, 3], [3, 4, 5]]\n", "finite"),
    "tall": ("structure_matrix = [[1, 2], [3, 4], [5, 6]]\n", "tendons"),
    "empty": ("structure_matrix = []\n", "non-empty"),
    "empty_row": ("structure_matrix = [[]]\n", "non-empty"),
    "no_matrix": ('name = "x"\n', "structure_matrix"),
    "tension": ("structure_matrix = [[1, -1]]\n[limits]\ntension_min = 1.0\ntension_max = 0.5\n", "tension_max"),
    "equal_tension": ("structure_matrix = [[1, -1]]\n[limits]\ntension_min = 1\ntension_max = 1\n", "tension_max"),
    "radius": ("structure_matrix = [[1, -1]]\n[limits]\nradius_min = 2.0\nradius_max = 1.0\n", "radius_min"),
    "unknown": ('structure_matrix = [[1, -1]]\ncolour = "red"\n', "colour"),
    "unknown_limit": ("structure_matrix = [[1, -1]]\n[limits]\ntensoin_max = 2\n", "tensoin_max"),
    "dof": ("dof = 2\nstructure_matrix = [[1, -1]]\n", "dof"),
    "tendons": ("tendons = 3\nstructure_matrix = [[1, -1]]\n", "tendons"),
    "text_entry": ('structure_matrix = [[1, "x"]]\n', "(1, 2)"),
    "faults": ("structure_matrix = [[1, -1]]\nfaults = -1\n", "faults"),
    "too_many_faults": ("structure_matrix = [[1, -1, 2]]\nfaults = 3\n", "faults"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_design_file(case, tmp_path, capsys):
    text, needle = BAD_FILES[case]
    p = tmp_path / f"{case}.toml"
    p.write_text(text)
    code, out, err = run(["check", str(p)], capsys)
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and err.startswith("synth: error: ")
    assert str(p) in err and needle in err


@pytest.mark.parametrize("argv, needle", [
    (["check", "/nonexistent/design.toml"], "no such file"),
    (["check", "--matrix", ""], "empty"),
    (["check", "--matrix", "1 2; 3"], "ragged"),
    (["check", "--matrix", "1 nan; 1 2"], "finite"),
    (["check", "--matrix", "1 inf"], "finite"),
    (["check", "--matrix", "1 2; 3 4; 5 6"], "tendons"),
    (["check", "--matrix", "1 x"], "'x'"),
    (["check"], "no design given"),
    (["check", "--faults", "-1", "--matrix", "1 -1"], "--faults"),
    (["check", "--tension-min", "2", "--matrix", "1 -1"], "tension_max"),
    (["check", "--faults", "3", "--matrix", "1 -1 2"], "--faults 3"),
])
def test_bad_command_line(argv, needle, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and needle in err


def test_subprocess_error_has_no_traceback(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("structure_matrix = [[1, 2, 3], [3, 4]]\n")
    r = subprocess.run([sys.executable, "-m", "synth.cli", "check", str(p)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stdout == "" and "Traceback" not in r.stderr
    assert len(r.stderr.splitlines()) == 1
    r = subprocess.run([sys.executable, "-m", "synth.cli", "check", "--json", FIG2], capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout)["fault_tolerance"] == 1


# ----------------------------------------------------------------------------- README examples

# The manual lives in docs/ (README.md is the short front page); sections are marked
# <!-- SECTION:name --> … <!-- /SECTION:name --> wherever they are.
README = "\n".join(f.read_text() for f in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))])


def _section(name: str) -> str:
    return README[README.index(f"<!-- SECTION:{name} -->"):README.index(f"<!-- /SECTION:{name} -->")]


@pytest.mark.parametrize("name", ["api", "verify"])
def test_readme_python_examples_run(name, monkeypatch):
    import doctest
    import re
    monkeypatch.chdir(ROOT)
    code = "\n".join(re.findall(r"```python\n(.*?)```", _section(name), re.S))
    test = doctest.DocTestParser().get_doctest(code, {}, f"README:{name}", "README.md", 0)
    runner = doctest.DocTestRunner()
    runner.run(test)
    assert test.examples and runner.failures == 0


def test_readme_check_outputs_are_real(capsys, monkeypatch):
    """Every complete `$ synth check …` example in the README prints exactly what is shown."""
    import re
    import shlex
    monkeypatch.chdir(ROOT)
    shown = 0
    for block in re.findall(r"```console\n(.*?)```", _section("check"), re.S):
        for cmd in re.split(r"^\$ ", block, flags=re.M)[1:]:
            line, _, expected = cmd.partition("\n")
            if "..." in expected or "|" in line or "bad.toml" in line:
                continue                        # excerpts
            argv = shlex.split(line)
            assert argv[0] == "synth"
            code, out, _ = run(argv[1:], capsys)
            assert code == 0 and out == expected, line
            shown += 1
    assert shown >= 3
