"""Ctrl-C, tried for real: a subprocess gets SIGINT and must exit 130 with one line on stderr.

* during the start-up imports (several delays after the interpreter has started);
* during ``synth patterns`` once it has produced something: the partial result is printed as
  valid JSON with ``complete: false``, and every class it lists is re-checked from its signs;
* during ``solve``, ``bound`` and ``sweep`` (``sweep`` keeps the rows it finished in ``--out``).

No timing is asserted: the signals are sent after progress is seen, and every wait has a
generous timeout only so that a hang fails the test instead of blocking the suite.
"""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HANG = 120          # seconds: a run still alive after this has hung (the test fails)

# like the console script: import the entry point (``import synth`` and ``synth.cli`` are light:
# a few ms), say "ready", run it. A Ctrl-C that lands in the launcher itself, before main() runs,
# is not synth's: the launcher then exits 99 and the test accepts that.
_LAUNCH = ("import sys\nfrom synth.cli import main\ntry:\n sys.stderr.write('ready\\n'); sys.stderr.flush()\n"
           " f = main\nexcept KeyboardInterrupt:\n sys.exit(99)\nsys.exit(f(sys.argv[1:]))")


def _start(args: list[str]) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop("SYNTH_DEBUG", None)
    return subprocess.Popen([sys.executable, "-c", _LAUNCH, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT, env=env)


class _Lines:
    """stderr read line by line in a thread (so that stdout cannot fill its pipe meanwhile)."""

    def __init__(self, p: subprocess.Popen):
        self.lines: list[str] = []
        self.cond = threading.Condition()
        self.t = threading.Thread(target=self._read, args=(p,), daemon=True)
        self.t.start()

    def _read(self, p):
        for line in iter(p.stderr.readline, ""):
            with self.cond:
                self.lines.append(line.rstrip("\n"))
                self.cond.notify_all()

    def wait_for(self, pred, timeout=HANG) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: any(pred(s) for s in self.lines), timeout)


def _finish(p: subprocess.Popen, err: _Lines) -> tuple[int, str, list[str]]:
    try:
        out = p.stdout.read()
        p.wait(timeout=HANG)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the command did not stop after Ctrl-C (hang)")
    err.t.join(timeout=10)
    return p.returncode, out, err.lines


def _interrupt_after(args, ready, pause=0.0):
    p = _start(args)
    err = _Lines(p)
    assert err.wait_for(ready), f"no progress from {args}"
    time.sleep(pause)
    p.send_signal(signal.SIGINT)
    return _finish(p, err)


def _synth_lines(lines):
    """stderr without the launcher's marker and progress lines (which start with the command's stage)."""
    return [s for s in lines if s != "ready" and s.strip() and not s.startswith(("exact (", "paper ("))]


@pytest.mark.parametrize("pause", [0.0, 0.01, 0.03, 0.06, 0.1, 0.2, 0.4])
def test_ctrl_c_during_start_up(pause):
    rc, out, lines = _interrupt_after(["check", "--matrix", "1 1 1.5 -1.4 -2; -1 1 1 -1 -1"],
                                      lambda s: s == "ready", pause)
    rest = _synth_lines(lines)
    assert not any("Traceback" in s for s in lines), lines
    if rc == 99:                     # the signal came before main() was called
        return
    if rc == 0:                      # finished before the signal: a normal answer
        assert "fault tolerance" in out.lower() or out.strip(), out
        assert rest == []
    else:
        assert rc == 130, (rc, lines)
        assert rest == ["synth: interrupted"], lines


def _check_partial_patterns(j, n, m, f):
    import itertools

    import numpy as np

    from synth.signs.chirotope import fault_tolerance_from_signs, is_uniform_chirotope
    from synth.signs.combinatorics import label

    assert j["complete"] is False and j["stopped_by"] == "interrupt"
    reps = j["representatives"]
    assert 0 < len(reps) == len(j["orbit_sizes"]) == j["classes"]
    assert j["count"] == sum(j["orbit_sizes"])        # the count is the orbits of the classes found
    keys = [label(S, m) for S in itertools.combinations(range(m), n)]     # lexicographic order
    for rep in reps:                                  # each class's claim re-checked from its signs
        signs = np.array([rep[k] for k in keys], dtype=np.int8)
        assert is_uniform_chirotope(signs, n, m)
        assert fault_tolerance_from_signs(signs, n, m) >= f


@pytest.mark.parametrize("method", ["orbits", "plain"])
def test_ctrl_c_patterns_returns_partial_json(method):
    n, m, f = 4, 9, 1
    args = ["patterns", "--dof", str(n), "--tendons", str(m), "--faults", str(f), "--criterion", "exact",
            "--method", method, "--json", "--progress"]
    # progress lines read "exact (4,9,1): N patterns, K classes, T s"; wait until something was found
    found = lambda s: s.startswith("exact (") and not s.split(": ", 1)[1].startswith("0 patterns")  # noqa: E731
    rc, out, lines = _interrupt_after(args, found)
    assert rc == 130, lines
    assert not any("Traceback" in s for s in lines), lines
    assert _synth_lines(lines) == ["synth: interrupted (the result above is partial)"], lines
    j = json.loads(out)            # the whole JSON object: nothing half-written
    if method == "orbits":
        _check_partial_patterns(j, n, m, f)
    else:
        assert j["complete"] is False and j["stopped_by"] == "interrupt" and j["count"] > 0
        assert j["classes"] is None      # interrupted before the classes of the labelled patterns
        assert j["count"] >= len(j["patterns"]) > 0


def test_two_ctrl_c_stop_at_once():
    p = _start(["patterns", "--dof", "4", "--tendons", "9", "--criterion", "exact", "--json", "--progress"])
    err = _Lines(p)
    assert err.wait_for(lambda s: s.startswith("exact ("))
    p.send_signal(signal.SIGINT)
    p.send_signal(signal.SIGINT)
    rc, out, lines = _finish(p, err)
    assert rc == 130 and not any("Traceback" in s for s in lines), lines
    rest = _synth_lines(lines)
    assert len(rest) == 1 and rest[0].startswith("synth: interrupted"), lines
    if out.strip():               # the partial result if it got that far, whole
        assert json.loads(out)["complete"] is False


@pytest.mark.parametrize("args", [
    ["solve", "--dof", "5", "--tendons", "10", "--json"],
    ["bound", "--dof", "8", "--faults", "3", "--search", "--json"],
])
def test_ctrl_c_solve_and_bound(args):
    # 1.5 s after start-up: inside the search (both run for minutes at these sizes)
    rc, out, lines = _interrupt_after(args, lambda s: s == "ready", pause=1.5)
    assert rc == 130, lines
    assert not any("Traceback" in s for s in lines), lines
    assert [s for s in lines if s.startswith("synth:")] == ["synth: interrupted"], lines
    assert out == ""           # nothing half-printed


def test_ctrl_c_sweep_keeps_finished_rows(tmp_path):
    table = tmp_path / "sweep.csv"
    p = _start(["sweep", "--dof", "3", "--tendons", "6:9", "--out", str(table), "--json"])
    err = _Lines(p)
    deadline = time.monotonic() + HANG
    while time.monotonic() < deadline:        # wait until a row was appended
        if table.exists() and len(table.read_text().splitlines()) >= 2:
            break
        if p.poll() is not None:
            break
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    rc, out, lines = _finish(p, err)
    assert not any("Traceback" in s for s in lines), lines
    assert rc in (0, 130), lines           # 0: it finished all four before the signal
    rows = list(csv.DictReader(table.open()))
    assert rows and all(r["dof"] == "3" for r in rows)
    assert len({r["tendons"] for r in rows}) == len(rows)          # no half-written or repeated row
    if rc == 130:
        assert [s for s in lines if s.startswith("synth:")][-1].startswith("synth: interrupted"), lines


def test_entry_point_imports_nothing_heavy_before_its_handler():
    """``import synth`` and ``synth.cli`` load no numpy (so the entry point's Ctrl-C handler is in
    place before any heavy import), and building the parser (``synth --help``) loads no scipy or
    solver; the public names still resolve (lazily) and ``synth.realise`` stays the function."""
    code = ("import sys; import synth, synth.cli; a = 'numpy' in sys.modules; "
            "from synth.cli.main import build_parser; build_parser(); "
            "heavy = sorted(m for m in ('scipy', 'z3', 'cvxpy', 'mujoco', 'dask', 'numba', 'pysat', 'matplotlib') "
            "if m in sys.modules); "
            "import synth.realise.api; from synth import realise, analyse, Status, enumerate_patterns; "
            "print(a, heavy, callable(synth.realise), synth.realise is realise, analyse([[1, -1]]).controllable)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=HANG)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "[]", "True", "True", "True"], r.stdout


def test_solvers_left_open_by_an_interruption_are_deleted_at_exit():
    """A SAT solver an interruption left open is deleted by the exit hook while pysat still
    exists (left to the interpreter's teardown, its ``__del__`` printed a traceback after
    synth's one-line message); one interrupted while loading its clauses is closed at once."""
    from synth.search import backends
    from synth.search.encoding import encode_exact

    be = backends.make_backend(encode_exact(3, 6, 1), "sat")
    assert be.s in backends._ACTIVE_SAT
    backends._delete_open_solvers()
    assert be.s.solver is None and be.s not in backends._ACTIVE_SAT

    class Boom(Exception):
        pass

    class Enc:          # an encoding whose clauses raise half-way, like a Ctrl-C while loading
        variables = range(3)
        top = 3
        cards = ()

        @property
        def clauses(self):
            yield [1, 2]
            raise Boom

    before = set(backends._ACTIVE_SAT)
    with pytest.raises(Boom):
        backends.SatBackend(Enc())
    assert backends._ACTIVE_SAT == before
