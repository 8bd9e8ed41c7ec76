"""The mutant generator of tools/mutate_guards.py on a toy module (the harness itself is not run here)."""
from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def mg():
    spec = importlib.util.spec_from_file_location("mutate_guards", ROOT / "tools" / "mutate_guards.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["mutate_guards"] = mod          # dataclasses look their module up
    try:
        spec.loader.exec_module(mod)
        yield mod
    finally:
        sys.modules.pop("mutate_guards", None)


TOY = '''def ok(x, tol=1e-9):
    """Docstring: 1 < 2 is not mutated."""
    if x <= 2 and not tol:
        return x > 0
    return x[:n] == "ε ≠ 0"


def other(y):
    return y < 1
'''


def test_every_mutant_of_the_guard_lines_and_nothing_else(mg):
    got = {(m.kind, m.before, m.after) for m in mg.mutants(TOY, "toy.py", [mg.Guard("ok", "toy claim")])}
    cmp = {"<", "<=", ">", ">=", "==", "!="}
    want = {("compare", "x <= 2", f"x {op} 2") for op in cmp - {"<="}}
    want |= {("compare", "x > 0", f"x {op} 0") for op in cmp - {">"}}
    want |= {("compare", "x[:n] == 'ε ≠ 0'", f"x[:n] {op} 'ε ≠ 0'") for op in cmp - {"=="}}
    want |= {("off-by-one", "2", "1"), ("off-by-one", "2", "3"), ("off-by-one", "0", "-1"), ("off-by-one", "0", "1"),
             ("off-by-one", "x[:n]", "x[:n + 1]"), ("off-by-one", "x[:n]", "x[:n - 1]"),
             ("and/or", "x <= 2 and (not tol)", "x <= 2 or not tol"),
             ("negation", "not tol", "tol"),
             ("condition", "x <= 2 and (not tol)", "True"), ("condition", "x <= 2 and (not tol)", "False"),
             ("return", "x > 0", "True"), ("return", "x > 0", "False"),
             ("return", "x[:n] == 'ε ≠ 0'", "True"), ("return", "x[:n] == 'ε ≠ 0'", "False")}
    assert got == want
    # `other` and the docstring are not guard lines; the default 1e-9 sits on the def line
    assert not any(m.function != "ok" for m in mg.mutants(TOY, "toy.py", [mg.Guard("ok", "c")]))


def test_anchors_tolerances_and_applying_a_mutant(mg):
    src = "R_TOL = 1e-9\n\ndef f(a, b):\n    r = a - b\n    return abs(r) <= R_TOL * 0.5\n"
    muts = mg.mutants(src, "t.py", [mg.Guard("f", "c", "return")])
    tol = {(m.before, m.after) for m in muts if m.kind == "tolerance"}
    assert tol == {("R_TOL", "R_TOL * 1000"), ("0.5", "500.0")}
    assert {m.line for m in muts} == {5}
    consts = mg.mutants(src, "t.py", [mg.Guard("<module>", "c", "R_TOL =")])
    assert [(m.before, m.after) for m in consts] == [("1e-09", "1e-06")]
    for m in muts:
        new = m.apply(src.encode()).decode()
        ast.parse(new)
        assert new.splitlines()[:4] == src.splitlines()[:4]          # only the guard line changes
        assert f"({m.after})" in new.splitlines()[4]


def test_keys_survive_edits_elsewhere_and_bad_guards_are_refused(mg):
    g = [mg.Guard("ok", "c")]
    a = {m.key for m in mg.mutants(TOY, "toy.py", g)}
    b = {m.key for m in mg.mutants("import os\n\n\n" + TOY, "toy.py", g)}
    assert a == b
    with pytest.raises(SystemExit, match="no guard lines"):
        mg.mutants(TOY, "toy.py", [mg.Guard("missing", "c")])


def test_every_guard_of_the_table_finds_its_lines(mg):
    for mod in mg.GUARDS:
        src = (ROOT / mod.path).read_text()
        for g in mod.guards:
            assert mg.guard_lines(src, g), (mod.path, g.function, g.lines)
        assert all(t.split("::")[0].startswith("tests/") and (ROOT / t.split("::")[0]).exists() for t in mod.tests)


def test_equivalence_notes_match_by_line_text_and_mutation(mg):
    src = "def f(n):\n    return n >= 0\n"
    muts = {(m.before, m.after): m for m in mg.mutants(src, "synth/verify/checks.py", [mg.Guard("f", "c")])}
    x = muts[("n >= 0", "n > 0")]
    assert mg.note_for(x) is None
    assert all(len(rule) == 4 and (rule[2] == "*" or isinstance(rule[2], tuple)) for rule in mg.EQUIVALENT)
    rule = ("synth/verify/checks.py", "return n >= 0", ("n >= 0 -> n > 0",), "why")
    mg.EQUIVALENT += (rule,)
    try:
        assert mg.note_for(x) == "why" and mg.note_for(muts[("n >= 0", "n < 0")]) is None
    finally:
        mg.EQUIVALENT = mg.EQUIVALENT[:-1]
