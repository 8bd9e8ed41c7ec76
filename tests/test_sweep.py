"""synth sweep: solve over lists and ranges, one CSV row per case, resumable, each row re-checked."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from fractions import Fraction

import pytest

from synth.analysis.analyse import analyse
from synth.distributed.sweep import (
    COLUMNS,
    INPUTS,
    SweepSpec,
    parse_values,
    recheck_row,
    run_sweep,
    solve_case,
)
from synth.errors import InputError
from synth.problem.design import load_design

# cells that depend on the run, not on the case
VOLATILE = ("seconds", "design")


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def stable(rows):
    return sorted(tuple((k, v) for k, v in r.items() if k not in VOLATILE) for r in rows)


def test_parse_values():
    assert parse_values("6:9", "--tendons") == [6, 7, 8, 9]
    assert parse_values("6:12:3", "--tendons") == [6, 9, 12]
    assert parse_values("2,1,2", "--faults") == [1, 2]
    assert parse_values("0.5,1", "--radius-max", float) == [0.5, 1.0]
    for bad in ("", "6:x", "9:6", "1.5", "6:9:0"):
        with pytest.raises(InputError, match="--tendons"):
            parse_values(bad, "--tendons")
    with pytest.raises(InputError, match="--radius-max"):
        parse_values("nan", "--radius-max", float)


def test_sweep_rows_rechecked_and_impossible_rows(tmp_path):
    out = tmp_path / "s.csv"
    spec = SweepSpec(dof=(2,), tendons=(3, 5), faults=(1,), radius_max=(0.5, 1.0), time_limit=120)
    r = run_sweep(spec, str(out), designs=str(tmp_path / "d"))
    assert r.complete and r.ran == 4 and len(rows_of(out)) == 4
    assert list(rows_of(out)[0]) == list(COLUMNS)
    for row in rows_of(out):
        if row["tendons"] == "3":       # 2 joints, 3 tendons, 1 fault: after a break only 2 remain
            assert row["status"] == "impossible" and "tendons" in row["reason"] and row["rechecked"] == ""
            continue
        assert row["status"] == "solved" and row["verified"] == "true" and row["rechecked"] == "true"
        # an independent look at the written design: exact tolerance, radii within the limit, capacity
        a = analyse(load_design(row["design"]))
        assert a.fault_tolerance >= 1
        assert all(abs(q) <= Fraction(row["radius_max"]) for r_ in a.design.exact() for q in r_)
        assert a.capacity.fault_tolerant_capacity == pytest.approx(float(row["fault_tolerant_capacity"]), rel=1e-9)
    caps = {row["radius_max"]: float(row["fault_tolerant_capacity"]) for row in rows_of(out) if row["tendons"] == "5"}
    assert caps["0.5"] < caps["1.0"]    # shorter moment arms, less torque


def test_recheck_catches_a_wrong_report():
    case = SweepSpec(dof=(2,), tendons=(5,), time_limit=120).cases()[0]
    out = solve_case(case)
    assert recheck_row(case, out)
    lie = {**out, "row": {**out["row"], "fault_tolerant_capacity": out["row"]["fault_tolerant_capacity"] * 1.01}}
    assert not recheck_row(case, lie)
    lie = {**out, "row": {**out["row"], "fault_tolerance": 2}}
    assert not recheck_row(case, lie)
    M = [list(r) for r in out["matrix"]]
    M[0][0] = str(-Fraction(M[0][0]))          # one flipped entry: another matrix than the one reported
    assert not recheck_row(case, {**out, "matrix": M})
    big = {**case, "radius_max": 0.01}
    assert not recheck_row(big, out)           # entries above the radius limit


def test_resumed_sweep_equals_uninterrupted(tmp_path):
    spec = SweepSpec(dof=(2,), tendons=(4, 5, 6), faults=(1,), criterion=("paper", "exact"), time_limit=120)
    full = tmp_path / "full.csv"
    run_sweep(spec, str(full))
    part = tmp_path / "part.csv"
    first = run_sweep(SweepSpec(dof=(2,), tendons=(5,), faults=(1,), criterion=("paper", "exact"), time_limit=120),
                      str(part))
    assert first.ran == 2
    with part.open("a") as f:
        f.write("2,6,1,paper,0.0")             # a torn last row, as after a crash mid-write
    again = run_sweep(spec, str(part))
    assert again.skipped == 2 and again.ran == 4 and again.complete
    assert stable(rows_of(part)) == stable(rows_of(full))
    assert run_sweep(spec, str(part)).ran == 0


def test_sweep_on_two_local_workers_matches_in_process(tmp_path):
    spec = SweepSpec(dof=(2,), tendons=(4, 5, 6), faults=(1,), time_limit=120)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    run_sweep(spec, str(a))
    r = run_sweep(spec, str(b), workers=2)
    assert r.run.where.startswith("local cluster of 2") and r.complete
    # Dask workers run BLAS single-threaded (OMP_NUM_THREADS=1): the LPs may round differently in
    # the last bits, so the figures agree to float precision and everything else exactly
    floats = ("capacity_radius", "fault_tolerant_capacity", "minor_margin")
    ra, rb = sorted(rows_of(a), key=lambda x: x["tendons"]), sorted(rows_of(b), key=lambda x: x["tendons"])
    assert [{k: v for k, v in x.items() if k not in VOLATILE + floats} for x in ra] == \
        [{k: v for k, v in x.items() if k not in VOLATILE + floats} for x in rb]
    for x, y in zip(ra, rb):
        for k in floats:
            assert (x[k] == y[k] == "") or float(x[k]) == pytest.approx(float(y[k]), rel=1e-9)


def test_table_of_another_kind_is_refused(tmp_path):
    bad = tmp_path / "x.csv"
    bad.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(InputError, match="not a sweep table written by synth"):
        run_sweep(SweepSpec(dof=(2,), tendons=(5,)), str(bad))
    assert bad.read_text() == "a,b,c\n1,2,3\n"     # untouched


def run_cli(*a):
    return subprocess.run([sys.executable, "-m", "synth.cli", *a], check=False, capture_output=True, text=True, timeout=600)


def test_cli_sweep_plot_and_errors(tmp_path):
    out = tmp_path / "s.csv"
    p = run_cli("sweep", "--dof", "2", "--tendons", "4:5", "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    j = json.loads(p.stdout)
    assert j["complete"] and j["cases"] == 2 and [r["status"] for r in j["rows"]] == ["no_pattern", "solved"]
    p = run_cli("sweep", "--dof", "2", "--tendons", "4:5", "--out", str(out))
    assert p.returncode == 0 and "0 run now, 2 from before" in p.stdout
    fig = tmp_path / "s.png"
    p = run_cli("plot", str(out), "-o", str(fig))
    assert p.returncode == 0 and fig.stat().st_size > 1000 and "1 line(s)" in p.stdout
    for args, what in ((("--tendons", "5:x"), "--tendons"), (("--tendons", "5", "--workers", "0"), "--workers"),
                       (("--tendons", "5", "--criterion", "best"), "--criterion")):
        p = run_cli("sweep", "--dof", "2", *args, "--out", str(tmp_path / "e.csv"))
        assert p.returncode == 2 and p.stderr.count("\n") == 1 and what in p.stderr, p.stderr


def test_best_capacities_picks_the_best_verified_row():
    from synth.distributed.plot import best_capacities
    base = dict.fromkeys(COLUMNS, "")
    rows = [dict(base, dof="3", faults="1", tendons="6", status="solved", rechecked="true", fault_tolerant_capacity="0.2"),
            dict(base, dof="3", faults="1", tendons="6", status="solved", rechecked="true", fault_tolerant_capacity="0.3"),
            dict(base, dof="3", faults="1", tendons="7", status="solved", rechecked="false", fault_tolerant_capacity="9"),
            dict(base, dof="3", faults="2", tendons="7", status="no_pattern")]
    assert best_capacities(rows) == {(3, 1): [(6, 0.3), (7, None)], (3, 2): [(7, None)]}
    assert set(INPUTS) < set(COLUMNS)


def test_case_budget_is_what_the_sweep_deadline_leaves():
    import time

    from synth.distributed.sweep import MIN_CASE_SECONDS, SOLVE_OVERRUN, case_budget
    case = SweepSpec(dof=(2,), tendons=(5,), time_limit=120).cases()[0]
    assert case_budget(case, None) == (120, False)
    assert case_budget(case, time.time() + 10_000) == (120, False)      # the case's own limit applies
    a, b = SOLVE_OVERRUN
    limit, short = case_budget(case, time.time() + 23.0)
    assert short and (23.0 - 60.0 - b) / a < limit <= (23.0 - b) / a   # (left − 1 s) / 1.1, never more
    unlimited = {**case, "time_limit": None}
    assert case_budget(unlimited, None) == (None, False) and case_budget(unlimited, time.time() + 50)[1]
    # less than MIN_CASE_SECONDS of solve time left: the case is not run at all
    assert solve_case(case, time.time() + b + a * MIN_CASE_SECONDS / 2)["row"] is None


def test_shortened_cases_kept_only_when_the_time_did_not_decide_them():
    from synth.distributed.sweep import NOT_BINDING, kept_when_shortened

    def res(status, seconds, shortened):
        return {"row": {"status": status, "seconds": seconds}, "shortened": shortened}
    assert kept_when_shortened(res("not_realised", 100.0, None))          # its own limit: always kept
    assert kept_when_shortened(res("solved", 9.9, 10.0))                  # a verified design
    assert kept_when_shortened(res("impossible", 0.0, 10.0))
    assert kept_when_shortened(res("no_pattern", NOT_BINDING * 10.0 * 0.9, 10.0))   # ended long before
    for status in ("no_pattern", "not_realised", "error"):                # may owe it to the budget
        assert not kept_when_shortened(res(status, NOT_BINDING * 10.0 * 1.1, 10.0))


def test_sweep_time_limit_bounds_the_sweep_and_a_rerun_completes_it(tmp_path):
    spec = SweepSpec(dof=(2,), tendons=(4, 5, 6), faults=(1,), time_limit=120)
    full = tmp_path / "full.csv"
    run_sweep(spec, str(full))
    part = tmp_path / "part.csv"
    # a budget below the least a case is started with: cases are started (the deadline has not
    # passed) but run nothing and write nothing, and the run says it was cut short
    r = run_sweep(spec, str(part), time_limit=0.5)
    assert not r.complete and r.rows == () and r.ran == 0 and r.cut >= 1
    assert rows_of(part) == []
    again = run_sweep(spec, str(part))
    assert again.complete and again.ran == 3
    assert stable(rows_of(part)) == stable(rows_of(full))


def test_cli_sweep_time_limit_is_total_and_case_limit_per_case(tmp_path):
    p = run_cli("sweep", "--help")
    assert "whole sweep (total, not per case)" in " ".join(p.stdout.split()) and "--case-time-limit" in p.stdout
    out = tmp_path / "s.csv"
    p = run_cli("sweep", "--dof", "2", "--tendons", "5", "--case-time-limit", "30", "--time-limit", "300",
                "--out", str(out), "--json")
    assert p.returncode == 0, p.stderr
    assert [r["time_limit"] for r in rows_of(out)] == ["30.0"]            # the case's own limit is recorded
    p = run_cli("sweep", "--dof", "2", "--tendons", "5", "--case-time-limit", "-1", "--out", str(out))
    assert p.returncode == 2 and "--case-time-limit" in p.stderr and p.stderr.count("\n") == 1


def test_a_solved_case_the_budget_decided_says_so():
    from synth.distributed.sweep import NOT_BINDING, reason_with_budget
    case = SweepSpec(dof=(2,), tendons=(5,), time_limit=600).cases()[0]

    def res(status, seconds, shortened, reason=""):
        return {"row": {"status": status, "seconds": seconds, "reason": reason}, "shortened": shortened}
    assert reason_with_budget(case, res("solved", 9.0, None)) == ""                  # its own limit
    assert reason_with_budget(case, res("solved", NOT_BINDING * 0.5, 10.0)) == ""    # ended long before
    said = reason_with_budget(case, res("solved", 9.0, 10.0))
    assert "ran with 10 s of its 600 s case limit" in said
    assert reason_with_budget(case, res("solved", 9.0, 10.0, "x")).startswith("x; ran with 10 s")
    assert reason_with_budget(case, res("no_pattern", 9.0, 10.0, "why")) == "why"
