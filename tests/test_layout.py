"""The layout: stages import only earlier stages, and no module imports itself back (no cycles).

Read from the source with :mod:`ast` (every ``import``, module-level or inside a function,
except those under ``if TYPE_CHECKING:``), so a lazy import cannot hide a dependency.
"""
import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "synth"

#: What each stage must not import (subpackages and top-level modules of synth). The pipeline reads
#: problem → signs → criteria → search → realise → verify → report; cli sits on top of everything.
FORBIDDEN = {
    "errors": {"*"}, "tolerances": {"*"}, "status": {"*"}, "settings": {"*"}, "progress": {"*"}, "numfmt": {"*"},
    "signs": {"problem", "criteria", "search", "realise", "analysis", "verify", "pipeline", "report", "cli",
              "atlas", "distributed", "models"},
    "problem": {"criteria", "search", "realise", "analysis", "verify", "pipeline", "report", "cli"},
    "criteria": {"search", "realise", "analysis", "verify", "pipeline", "report", "cli"},
    "search": {"realise", "analysis", "verify", "pipeline", "report", "cli", "atlas", "distributed", "models"},
    "atlas": {"pipeline", "report", "cli", "distributed", "models"},
    "realise": {"search", "pipeline", "report", "cli"},
    "analysis": {"search", "realise", "pipeline", "report", "cli"},
    "verify": {"search", "realise", "pipeline", "report", "cli"},
    "pipeline": {"cli"},
    "report": {"cli"},
    "forces": {"criteria", "search", "realise", "pipeline", "report", "cli", "atlas", "distributed"},
    "distributed": {"cli"},      # a library module: the command line passes in what it needs (synth sweep)
}
#: Modules a forbidden "*" still allows (the leaf modules need nothing but the standard library).
LEAF_OK = {"errors", "tolerances", "numfmt"}


def _modname(p: Path) -> str:
    parts = list(p.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_modname(p): p for p in ROOT.rglob("*.py")}


class _Imports(ast.NodeVisitor):
    def __init__(self):
        self.found: set[str] = set()

    def visit_If(self, node):
        t = node.test
        if getattr(t, "id", None) == "TYPE_CHECKING" or getattr(t, "attr", None) == "TYPE_CHECKING":
            for n in node.orelse:
                self.visit(n)
            return
        self.generic_visit(node)

    def visit_ImportFrom(self, node):
        if node.module and node.module.split(".")[0] == "synth" and node.level == 0:
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                self.found.add(sub if sub in MODULES else node.module)

    def visit_Import(self, node):
        self.found.update(a.name for a in node.names if a.name.split(".")[0] == "synth")


def _graph() -> dict[str, set[str]]:
    g = defaultdict(set)
    for name, path in MODULES.items():
        v = _Imports()
        v.visit(ast.parse(path.read_text(encoding="utf-8")))
        for target in v.found:
            # importing a.b.c runs a/__init__ and a/b/__init__ first
            parts = target.split(".")
            for k in range(2, len(parts) + 1):
                t = ".".join(parts[:k])
                if t in MODULES and t != name and not name.startswith(t + "."):
                    g[name].add(t)
    return g


GRAPH = _graph()


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("stage", sorted(FORBIDDEN))
def test_stage_imports_only_earlier_stages(stage):
    bad = []
    for mod, targets in GRAPH.items():
        if _stage(mod) != stage:
            continue
        for t in targets:
            ts = _stage(t)
            if ts == stage or not ts:
                continue
            if ("*" in FORBIDDEN[stage] and ts not in LEAF_OK) or ts in FORBIDDEN[stage]:
                bad.append(f"{mod} imports {t}")
    assert not bad, bad


def test_no_import_cycles():
    index, low, stack, on, cycles = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    assert not cycles, cycles


def test_the_rules_see_lazy_imports():
    """A function-level import counts (the checker would otherwise miss the cycles lazy imports hide)."""
    v = _Imports()
    v.visit(ast.parse("def f():\n    from synth.realise import realise\n"))
    assert v.found == {"synth.realise"}
    v = _Imports()
    v.visit(ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from synth.pipeline import solve\n"))
    assert v.found == set()
