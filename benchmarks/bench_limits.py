"""Do the commands honour ``--time-limit``?  Limit against wall time, side by side, with peak memory.

Each case runs ``synth`` in a subprocess (the real command line: start-up, search, exact
verification, output) and records its wall time and peak resident memory (``os.wait4``'s
``ru_maxrss`` of that process alone). The goal (docs/limits.md) is wall ≤ 1.1·limit + 1 s.

    .venv/bin/python benchmarks/bench_limits.py              # every case (about 3 minutes)
    .venv/bin/python benchmarks/bench_limits.py --quick      # the short limits only
    .venv/bin/python benchmarks/bench_limits.py --only solve # cases whose name contains "solve"

No assertion: this prints a table (and exits 1 if a case misses the goal, for scripts).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SYNTH = [sys.executable, "-m", "synth.cli"]

#: (name, limit in seconds, arguments after ``synth``; "{tmp}" is a scratch directory)
CASES = [
    ("patterns 3x9 exact", 5, ["patterns", "--dof", "3", "--tendons", "9", "--criterion", "exact", "--json"]),
    ("patterns 4x10 paper", 5, ["patterns", "--dof", "4", "--tendons", "10", "--json"]),
    ("patterns 3x9 --compare-paper", 3, ["patterns", "--dof", "3", "--tendons", "9", "--criterion", "exact",
                                         "--compare-paper", "--json"]),
    ("bound --dof 8 --faults 3 --search", 5, ["bound", "--dof", "8", "--faults", "3", "--search", "--json"]),
    ("solve 6x13", 10, ["solve", "--dof", "6", "--tendons", "13", "--json", "--quiet"]),
    ("solve 7x16 f=2", 20, ["solve", "--dof", "7", "--tendons", "16", "--faults", "2", "--json", "--quiet"]),
    ("solve 8x20", 10, ["solve", "--dof", "8", "--tendons", "20", "--json", "--quiet"]),
    ("solve 8x20 (30 s)", 30, ["solve", "--dof", "8", "--tendons", "20", "--json", "--quiet"]),
    ("solve 8x24", 20, ["solve", "--dof", "8", "--tendons", "24", "--json", "--quiet"]),
    ("bound --dof 9 --faults 3 --search", 3, ["bound", "--dof", "9", "--faults", "3", "--search", "--json"]),
    ("sweep 3x7:9 (whole sweep)", 5, ["sweep", "--dof", "3", "--tendons", "7:9", "--out", "{tmp}/sweep.csv",
                                         "--json"]),
    ("check --workspace hand", 5, ["check", "problems/hand_23joint.xml", "--workspace", "--samples", "100000",
                                   "--json"]),
]
QUICK = {"patterns 3x9 exact", "bound --dof 8 --faults 3 --search", "solve 6x13", "solve 8x20", "check --workspace hand"}


def run_case(args: list[str], limit: float, tmp: str) -> tuple[float, float, int, str]:
    """(wall seconds, peak MB, exit status, last stderr line) of one command."""
    argv = SYNTH + [a.format(tmp=tmp) for a in args] + ["--time-limit", f"{limit:g}"]
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as err:
        p = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.monotonic() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        lines = err.read().decode(errors="replace").strip().splitlines()
    return wall, usage.ru_maxrss / 1024, p.returncode, (lines[-1][:60] if lines else "")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only " + ", ".join(sorted(QUICK)))
    ap.add_argument("--only", default="", help="cases whose name contains this text")
    a = ap.parse_args()
    cases = [c for c in CASES if (not a.quick or c[0] in QUICK) and a.only in c[0]]
    print(f"{'case':<30} {'limit s':>7} {'wall s':>7} {'over':>7} {'goal':>5} {'peak MB':>8} {'exit':>4}  last stderr line")
    missed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, limit, args in cases:
            wall, mb, rc, last = run_case(args, limit, tmp)
            goal = 1.1 * limit + 1.0
            ok = wall <= goal
            missed += not ok
            print(f"{name:<30} {limit:>7g} {wall:>7.1f} {100 * (wall - limit) / limit:>+6.0f}% {'met' if ok else 'MISS':>5} "
                  f"{mb:>8.0f} {rc:>4}  {last}", flush=True)
    print(f"goal: wall <= 1.1 x limit + 1 s; {len(cases) - missed} of {len(cases)} met")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
