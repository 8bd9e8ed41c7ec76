"""What synth reads back from its own files is re-derived or re-checked before it counts.

Classification checkpoints (``patterns --resume``), extension-count checkpoints
(``--count-only --resume``) and sweep tables (``sweep --out``) are edited, truncated and given
values of the wrong type here. Each edit is either a one-line error (exit 2) or, where the file
was only cut (a torn last line), a run whose totals equal a fresh run's. Edits re-signed with the
file's own run key (what someone who reads the code can do) are caught by the re-derivations
(orbit sizes from stabilisers, canonical forms, fault tolerance, count bounds); what cannot be
re-derived is named in the output.
"""
from __future__ import annotations

import csv
import json
import os
import stat
from itertools import permutations
from pathlib import Path

import numpy as np
import pytest

from synth.cli.main import main
from synth.distributed.checkpoint import digest_matches, record_digest, whole_number
from synth.distributed.classify import classify
from synth.distributed.split import parse_signs, signs_text
from synth.signs.symmetry import act, symmetry_group

PAT = ["patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact"]
COUNT, CLASSES = 241920, 30                     # (3, 7, 1): labelled patterns, classes


def one_line_error(capsys, *words) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("synth: error:"), err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def resign(path: Path, line: int, edit) -> None:
    """Edit record ``line`` (1-based) with ``edit(record)`` and recompute its digest with the header's key."""
    lines = path.read_text().splitlines()
    key = json.loads(lines[0])["run_key"]
    rec = json.loads(lines[line - 1])
    edit(rec)
    rec["digest"] = record_digest(key, rec)
    lines[line - 1] = json.dumps(rec)
    path.write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------- the integrity record itself

def test_the_digest_fails_on_every_tampered_field_and_on_another_key():
    key, other = "0" * 32, "1" * 32
    rec = {"prefix": "0101", "representatives": ["++-"], "orbit_sizes": [5040], "complete": True}
    rec["digest"] = record_digest(key, rec)
    assert digest_matches(key, rec)
    assert not digest_matches(other, rec)
    for field, value in (("orbit_sizes", [5040000]), ("orbit_sizes", [5040.0]), ("complete", False),
                         ("representatives", []), ("prefix", "0100"), ("extra", 1)):
        assert not digest_matches(key, {**rec, field: value}), field
    assert not digest_matches(key, {k: v for k, v in rec.items() if k != "complete"})
    assert not digest_matches(key, {**rec, "digest": rec["digest"][:-1] + "0"})


@pytest.mark.parametrize("value", [True, 1.5, 1e300, "12", "1e300", "abc", None, -1, [], 10 ** 40])
def test_whole_number_is_strict(value):
    with pytest.raises(ValueError):
        whole_number(value, 0, 10 ** 30)


# ---------------------------------------------------------------- classification checkpoints

@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory) -> str:
    p = tmp_path_factory.mktemp("ck") / "ck.jsonl"
    s = classify(3, 7, 1, resume=str(p))
    assert (s.result.count, s.result.classes) == (COUNT, CLASSES)
    return p.read_text()


def first_with_classes(lines: list[str]) -> int:
    return next(i for i, ln in enumerate(lines[1:], 2) if json.loads(ln)["representatives"])


def test_the_issues_edit_of_an_orbit_size_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    i = first_with_classes(lines)
    rec = json.loads(lines[i - 1])
    size = rec["orbit_sizes"][0]
    lines[i - 1] = lines[i - 1].replace(f"[{size},", f"[{size * 1000},", 1).replace(f"[{size}]", f"[{size * 1000}]")
    assert lines[i - 1] != checkpoint.splitlines()[i - 1]
    ck.write_text("\n".join(lines) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, f"line {i}", "digest")


@pytest.mark.parametrize("field,value", [
    ("orbit_sizes", ["1e300"]), ("orbit_sizes", ["abc"]), ("orbit_sizes", [True]), ("orbit_sizes", [1.5]),
    ("orbit_sizes", [-5]), ("orbit_sizes", [10 ** 30]), ("representatives", []), ("complete", "yes"),
    ("solver_calls", 1e300), ("prefix", 7)])
def test_an_edited_record_is_a_one_line_error(tmp_path, capsys, checkpoint, field, value):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    i = first_with_classes(lines)
    rec = json.loads(lines[i - 1])
    rec[field] = value if not isinstance(value, list) or not value else value * len(rec[field])
    if field == "representatives":
        rec["orbit_sizes"] = []                          # emptied: both lists
    lines[i - 1] = json.dumps(rec)
    ck.write_text("\n".join(lines) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "--resume", f"line {i}")


@pytest.mark.parametrize("value,words", [
    (1.5, "whole number"), (True, "whole number"), ("1e300", "whole number"), (-5, "whole number"),
    (10 ** 30, "whole number"), (0, "whole number")])
def test_a_resigned_orbit_size_of_the_wrong_type_is_refused(tmp_path, capsys, checkpoint, value, words):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    i = first_with_classes(checkpoint.splitlines())
    resign(ck, i, lambda r: r["orbit_sizes"].__setitem__(0, value))
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, words)


def test_a_resigned_orbit_size_is_re_derived_from_the_stabiliser(tmp_path, capsys, checkpoint):
    """5040 ↔ 10080 are both possible orbit sizes of (3, 7, 1): only |G|/|Stab| of the representative decides."""
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    i = first_with_classes(checkpoint.splitlines())
    G = symmetry_group(3, 7)
    rec = json.loads(checkpoint.splitlines()[i - 1])
    true = G.order // G.analyse(parse_signs(rec["representatives"][0], G.N), members=False)[1]
    assert rec["orbit_sizes"][0] == true
    wrong = 5040 if true == 10080 else 10080
    resign(ck, i, lambda r: r["orbit_sizes"].__setitem__(0, wrong))
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, f"orbit size {wrong}", f"= {true}")


def test_a_resigned_representative_that_is_not_canonical_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    i = first_with_classes(checkpoint.splitlines())
    G = symmetry_group(3, 7)
    x = parse_signs(json.loads(checkpoint.splitlines()[i - 1])["representatives"][0], G.N)
    y = next(z for p in permutations(range(7)) for z in [act(3, 7, p, x)]
             if z[0] > 0 and not np.array_equal(z, x))           # another image, normalised
    resign(ck, i, lambda r: r["representatives"].__setitem__(0, signs_text(y)))
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "not the canonical form")


def test_a_resigned_duplicate_class_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    i = first_with_classes(checkpoint.splitlines())

    def twice(r):
        r["representatives"].append(r["representatives"][0])
        r["orbit_sizes"].append(r["orbit_sizes"][0])
    resign(ck, i, twice)
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "twice", "fail the re-check")


def test_a_resigned_flipped_sign_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    i = first_with_classes(checkpoint.splitlines())

    def flip(r):
        t = r["representatives"][0]
        r["representatives"][0] = t[:-1] + ("+" if t[-1] == "-" else "-")
    resign(ck, i, flip)
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "--resume")


def test_a_header_without_its_run_key_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    head = json.loads(lines[0])
    head["run_key"] = "abc"
    ck.write_text("\n".join([json.dumps(head)] + lines[1:]) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "no valid 'run_key'")


@pytest.mark.parametrize("key,value", [("faults", True), ("bits", 1.5), ("bits", "20"), ("version", 1)])
def test_a_header_field_of_the_wrong_type_is_refused(tmp_path, capsys, checkpoint, key, value):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    head = json.loads(lines[0])
    head[key] = value
    ck.write_text("\n".join([json.dumps(head)] + lines[1:]) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "--resume")


@pytest.mark.parametrize("keep", [1, 3, 7])
def test_a_truncated_checkpoint_resumes_to_the_fresh_totals(tmp_path, capsys, checkpoint, keep):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    ck.write_text("\n".join(lines[:keep]) + "\n" + lines[keep][:25])        # whole lines, then a torn one
    assert main([*PAT, "--resume", str(ck), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["count"], out["classes"], out["complete"]) == (COUNT, CLASSES, True)
    done = sum(len(json.loads(x)["representatives"]) for x in lines[1:keep])
    assert out["split"]["resume_check"]["classes_rechecked"] == done


def test_a_resumed_run_says_what_it_rechecked_and_what_not(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    assert main([*PAT, "--resume", str(ck), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["count"], out["classes"]) == (COUNT, CLASSES)
    rc = out["split"]["resume_check"]
    assert rc["classes_rechecked"] == CLASSES and "|G|/|Stab|" in rc["rechecked"]
    assert "complete" in rc["not_rechecked"]
    assert main([*PAT, "--resume", str(ck)]) == 0
    text = capsys.readouterr().out
    assert "30 classes re-checked" in text and "not re-checked" in text


def test_a_slice_dropped_from_the_middle_of_a_task_is_refused(tmp_path, capsys):
    ck = tmp_path / "ck.jsonl"
    classify(3, 7, 1, resume=str(ck), slice_seconds=0.0)
    lines = ck.read_text().splitlines()
    recs = [json.loads(x) for x in lines[1:]]
    # a task with at least three records: drop its second
    by = {}
    for i, r in enumerate(recs, 2):
        by.setdefault(r["prefix"], []).append(i)
    many = next(v for v in by.values() if len(v) >= 3)
    ck.write_text("\n".join(ln for i, ln in enumerate(lines, 1) if i != many[1]) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "out of sequence")


# ---------------------------------------------------------------- count checkpoints

@pytest.fixture(scope="module")
def count_checkpoint(tmp_path_factory) -> tuple[str, str]:
    from synth.distributed.extension_count import count_by_extension
    p = tmp_path_factory.mktemp("count") / "count.jsonl"
    r = count_by_extension(3, 7, 1, resume=str(p))
    assert (r.count, r.classes) == (COUNT, CLASSES)
    return p.read_text(), Path(f"{p}.parents").read_text()


def count_files(tmp_path, count_checkpoint) -> Path:
    ck = tmp_path / "count.jsonl"
    ck.write_text(count_checkpoint[0])
    Path(f"{ck}.parents").write_text(count_checkpoint[1])
    return ck


def chunk_line(ck: Path) -> int:
    return next(i for i, ln in enumerate(ck.read_text().splitlines(), 1) if '"first"' in ln)


def fixed_line(ck: Path, count=None) -> int:
    return next(i for i, ln in enumerate(ck.read_text().splitlines(), 1)
                if '"fixed"' in ln and (count is None or json.loads(ln)["count"] == count))


CNT = [*PAT, "--count-only"]


def test_a_count_raised_by_the_group_order_fails_its_digest(tmp_path, capsys, count_checkpoint):
    ck = count_files(tmp_path, count_checkpoint)
    lines = ck.read_text().splitlines()
    i = chunk_line(ck)
    rec = json.loads(lines[i - 1])
    rec["count"] += 2 * 5040                  # passes Burnside's division: only the digest catches it
    lines[i - 1] = json.dumps(rec)
    ck.write_text("\n".join(lines) + "\n")
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "digest")


@pytest.mark.parametrize("value", [1.5, True, "1e300", "abc", -1, 1e300, None])
def test_a_resigned_count_of_the_wrong_type_is_refused(tmp_path, capsys, count_checkpoint, value):
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, chunk_line(ck), lambda r: r.__setitem__("count", value))
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "whole number")


def test_a_resigned_count_past_its_chunks_patterns_is_refused(tmp_path, capsys, count_checkpoint):
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, chunk_line(ck), lambda r: r.__setitem__("count", 10 ** 27))
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "not a possible count")


def test_a_resigned_count_off_the_orbit_gcd_is_refused(tmp_path, capsys, count_checkpoint):
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, chunk_line(ck), lambda r: r.__setitem__("count", r["count"] + 1))
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "not a possible count", "a multiple of")


def test_a_resigned_fixed_point_count_is_checked_against_burnside(tmp_path, capsys, count_checkpoint):
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, fixed_line(ck, 72), lambda r: r.__setitem__("count", 73))
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "not divisible")
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, fixed_line(ck, 72), lambda r: r.__setitem__("count", COUNT + 1))
    assert main([*CNT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "exceeds the total count")


def test_what_a_resumed_count_did_not_recount_is_said(tmp_path, capsys, count_checkpoint):
    """A count re-signed by a multiple of |G| passes every check synth can make without recounting:
    the run says, in text and JSON, that the counts were taken from the file."""
    ck = count_files(tmp_path, count_checkpoint)
    resign(ck, chunk_line(ck), lambda r: r.__setitem__("count", r["count"] + 2 * 5040))
    assert main([*CNT, "--resume", str(ck), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rc = out["resume_check"]
    assert rc["chunk_counts_from_checkpoint"] == 1 and "not recounted" in rc["not_rechecked"]
    assert main([*CNT, "--resume", str(ck)]) == 0
    assert "NOT recounted" in capsys.readouterr().out


def test_a_fresh_count_has_no_resume_note(tmp_path, capsys):
    assert main([*CNT, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["count"] == COUNT and out["resume_check"] is None


# ---------------------------------------------------------------- sweep tables

@pytest.fixture(scope="module")
def sweep_table(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    assert main(["sweep", "--dof", "2", "--tendons", "5", "--out", str(d / "t.csv"), "--designs",
                 str(d / "designs")]) == 0
    return d


SWEEP = ["sweep", "--dof", "2", "--tendons", "5"]


def sweep_copy(tmp_path, sweep_table, edit_cell=None, designs=True):
    import shutil
    shutil.copytree(sweep_table / "designs", tmp_path / "designs")
    rows = list(csv.DictReader((sweep_table / "t.csv").open()))
    for r in rows:
        r["design"] = str(tmp_path / "designs" / Path(r["design"]).name) if designs and r["design"] else ""
        if edit_cell:
            r[edit_cell[0]] = edit_cell[1]
    out = tmp_path / "t.csv"
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return out


def test_a_sweep_row_read_back_is_re_verified(tmp_path, capsys, sweep_table):
    out = sweep_copy(tmp_path, sweep_table)
    assert main([*SWEEP, "--out", str(out), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["skipped"] == 1 and [r["rechecked"] for r in got["rows"]] == ["true"]


@pytest.mark.parametrize("cell,value", [("fault_tolerance", "2"), ("capacity_radius", "1.9")])
def test_an_edited_sweep_row_is_not_printed_checked(tmp_path, capsys, sweep_table, cell, value):
    out = sweep_copy(tmp_path, sweep_table, (cell, value))
    assert main([*SWEEP, "--out", str(out), "--json"]) == 1
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["rechecked"] for r in rows] == ["false"]


def test_an_edited_design_file_fails_the_re_check(tmp_path, capsys, sweep_table):
    out = sweep_copy(tmp_path, sweep_table)
    (design,) = (tmp_path / "designs").iterdir()
    text = design.read_text()
    design.write_text(text.replace("[-1, 1,", "[-1, 0,", 1).replace("[1, -1,", "[1, 0,", 1))
    assert design.read_text() != text
    assert main([*SWEEP, "--out", str(out)]) == 1
    assert "NO" in capsys.readouterr().out


def test_a_sweep_row_without_a_design_is_marked_unchecked(tmp_path, capsys, sweep_table):
    out = sweep_copy(tmp_path, sweep_table, designs=False)
    assert main([*SWEEP, "--out", str(out), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert [r["rechecked"] for r in got["rows"]] == ["unchecked"] and got["unchecked"] == 1
    assert main([*SWEEP, "--out", str(out)]) == 0
    assert "name no design file to re-verify" in capsys.readouterr().out


@pytest.mark.parametrize("cell,value", [("fault_tolerance", "abc"), ("fault_tolerance", "1.5"),
                                        ("capacity_radius", "1e400"), ("capacity_radius", "nan"),
                                        ("status", "solvd"), ("rechecked", "yes"), ("seconds", "-1")])
def test_a_sweep_cell_of_the_wrong_type_is_a_one_line_error(tmp_path, capsys, sweep_table, cell, value):
    out = sweep_copy(tmp_path, sweep_table, (cell, value))
    assert main([*SWEEP, "--out", str(out)]) == 2
    one_line_error(capsys, "--out", "line 2")


# ---------------------------------------------------------------- --certificates DIR

CERT = ["patterns", "--dof", "3", "--tendons", "6", "--criterion", "exact", "--realise", "--certificates"]


def test_certificates_refuse_a_folder_with_other_files_untouched(tmp_path, capsys):
    d = tmp_path / "atlas"
    d.mkdir()
    mine = d / "notes.txt"
    mine.write_text("mine")
    os.chmod(mine, 0o640)
    assert main([*CERT, str(d)]) == 2
    one_line_error(capsys, "notes.txt")
    assert sorted(p.name for p in d.iterdir()) == ["notes.txt"]
    assert mine.read_text() == "mine" and stat.S_IMODE(mine.stat().st_mode) == 0o640


@pytest.mark.parametrize("name,text", [("class-00001.json", '{"a": 1}'), ("atlas.json", "[]"),
                                       ("class-00001.json.bak", "x")])
def test_certificates_refuse_files_that_only_look_like_certificates(tmp_path, capsys, name, text):
    d = tmp_path / "atlas"
    d.mkdir()
    (d / name).write_text(text)
    assert main([*CERT, str(d)]) == 2
    one_line_error(capsys, "--certificates", name)
    assert (d / name).read_text() == text


def test_certificates_refuse_another_problems_and_a_fifo(tmp_path, capsys):
    d = tmp_path / "atlas"
    assert main([*CERT, str(d)]) == 0
    capsys.readouterr()
    assert main(["patterns", "--dof", "2", "--tendons", "5", "--criterion", "exact", "--realise",
                 "--certificates", str(d)]) == 2
    one_line_error(capsys, "another problem")
    f = tmp_path / "fifo"
    f.mkdir()
    os.mkfifo(f / "atlas.json")
    assert main([*CERT, str(f)]) == 2
    one_line_error(capsys, "not a regular file")


def test_certificates_rewrite_their_own_files_keeping_modes(tmp_path, capsys):
    d = tmp_path / "atlas"
    assert main([*CERT, str(d)]) == 0
    um = os.umask(0)
    os.umask(um)
    for p in d.iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~um, p        # not the temp file's 0600
    c = d / "class-00001.json"
    os.chmod(c, 0o604)
    assert main([*CERT, str(d)]) == 0
    assert stat.S_IMODE(c.stat().st_mode) == 0o604
    assert main(["certify", str(d)]) == 0


def test_a_slow_recheck_honours_the_time_limit_and_leaves_tasks_out(tmp_path, monkeypatch, checkpoint):
    """Re-checking is part of the run: with slowness injected into the stabiliser computation, the
    tasks not re-checked before the limit are left out (incomplete), and a later run counts them."""
    import time as _time

    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    G = symmetry_group(3, 7)
    slow_from = type(G).analyse

    def slow(self, *a, **k):
        _time.sleep(0.2)
        return slow_from(self, *a, **k)
    monkeypatch.setattr(type(G), "analyse", slow)
    s = classify(3, 7, 1, resume=str(ck), time_limit=2.0)
    assert not s.result.complete and s.unread > 0 and s.result.count < COUNT
    assert s.resume_check()["tasks_not_reached"] == s.unread
    monkeypatch.setattr(type(G), "analyse", slow_from)
    again = classify(3, 7, 1, resume=str(ck))
    assert (again.result.count, again.result.classes, again.result.complete) == (COUNT, CLASSES, True)


# ---------------------------------------------------------------- each record check on its own

def _sizes_plus_one(r):
    r["orbit_sizes"] = r["orbit_sizes"] + [5040]


@pytest.mark.parametrize("edit,words", [
    (lambda r: r.__setitem__("representatives", [5] * len(r["representatives"])), "'representatives' is not a list"),
    (lambda r: r.__setitem__("representatives", "+-+"), "'representatives' is not a list"),
    (lambda r: r.__setitem__("orbit_sizes", "5040"), "'orbit_sizes' is not a list as long"),
    (_sizes_plus_one, "'orbit_sizes' is not a list as long"),
    (lambda r: r.__setitem__("orbit_sizes", r["orbit_sizes"][:-1]), "'orbit_sizes' is not a list as long"),
    (lambda r: r["orbit_sizes"].__setitem__(0, 1), "orbit size 1 of task"),          # in range: re-derived
    (lambda r: r.__setitem__("complete", "yes"), "'complete' is not true or false"),
    (lambda r: r.__setitem__("complete", 1), "'complete' is not true or false"),
    (lambda r: r.__setitem__("slice", 1), "out of sequence"),
    (lambda r: r.__setitem__("slice", "0"), "whole number"),
    (lambda r: r.__setitem__("before", 3), "'before' does not match"),
])
def test_each_field_of_a_resigned_record_is_checked(tmp_path, capsys, checkpoint, edit, words):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    resign(ck, first_with_classes(checkpoint.splitlines()), edit)
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, words)


def test_a_resigned_record_without_solver_calls_is_accepted(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint)
    resign(ck, first_with_classes(checkpoint.splitlines()), lambda r: r.pop("solver_calls"))
    assert main([*PAT, "--resume", str(ck), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["count"] == COUNT


@pytest.mark.parametrize("line,words", [("[1, 2]", "not a task record"), ("5", "not a task record"),
                                        ("null", "not a task record"), ('{"prefix": 7}', "'prefix' is not"),
                                        ('{"prefix": "01"}', "'prefix' is not"),
                                        ('{"prefix": "' + "2" * 20 + '"}', "'prefix' is not"),
                                        ('{"prefix": "0' + "2" * 18 + '1"}', "'prefix' is not")])
def test_a_line_that_is_not_a_record_is_refused(tmp_path, capsys, checkpoint, line, words):
    ck = tmp_path / "ck.jsonl"
    ck.write_text(checkpoint + line + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, words)


def test_a_prefix_one_bit_off_is_refused_even_when_resigned(tmp_path, capsys, checkpoint):
    for cut in (lambda p: p[:-1], lambda p: p + "0"):
        ck = tmp_path / "ck.jsonl"
        ck.write_text(checkpoint)
        resign(ck, first_with_classes(checkpoint.splitlines()), lambda r: r.__setitem__("prefix", cut(r["prefix"])))
        assert main([*PAT, "--resume", str(ck)]) == 2
        one_line_error(capsys, "'prefix' is not a string of 20 key bits")


def test_a_record_after_a_tasks_last_one_is_refused(tmp_path, capsys, checkpoint):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    rec = json.loads(lines[first_with_classes(lines) - 1])
    rec["slice"] = 1
    rec["before"] = len(rec["representatives"])
    rec["digest"] = record_digest(json.loads(lines[0])["run_key"], rec)
    ck.write_text(checkpoint + json.dumps(rec) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "after its last one")


def test_a_slice_numbered_back_is_out_of_sequence(tmp_path, capsys):
    ck = tmp_path / "ck.jsonl"
    classify(3, 7, 1, resume=str(ck), slice_seconds=0.0)
    lines = ck.read_text().splitlines()
    second = next(i for i, ln in enumerate(lines[1:], 2) if json.loads(ln)["slice"] == 1)
    resign(ck, second, lambda r: (r.__setitem__("slice", 0), r.__setitem__("before", 0)))
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "out of sequence")


@pytest.mark.parametrize("key", ["0" * 33, "0" * 31, "G" * 32, 5])
def test_a_run_key_not_of_synths_form_is_refused(tmp_path, capsys, checkpoint, key):
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    head = json.loads(lines[0])
    head["run_key"] = key
    ck.write_text("\n".join([json.dumps(head)] + lines[1:]) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "no valid 'run_key'")


def test_the_record_check_accepts_prefixes_of_one_symbol(tmp_path):
    """A prefix of zeros only (or ones only) is a valid task: the check is 'only 0 and 1'."""
    from synth.distributed.checkpoint import ClassificationCheckpoint
    ck = ClassificationCheckpoint(tmp_path / "c.jsonl", 3, 7, 1, "exact", 4)
    for prefix in ("0000", "1111", "0101"):
        rec = {"prefix": prefix, "representatives": [], "orbit_sizes": [], "complete": True, "slice": 0,
               "before": 0}
        rec["digest"] = record_digest(ck.key, rec)
        assert ck._check_record(rec, 4, 10080) is None, prefix


@pytest.mark.parametrize("direction", ["to a smaller prefix", "to a larger prefix"])
def test_a_resigned_class_moved_to_another_task_is_refused(tmp_path, capsys, checkpoint, direction):
    """A canonical class in the record of a task whose prefix it does not start with (below or above it)."""
    ck = tmp_path / "ck.jsonl"
    lines = checkpoint.splitlines()
    recs = [json.loads(x) for x in lines[1:]]
    pairs = [(i, j) for i, r in enumerate(recs) if r["representatives"]
             for j, q in enumerate(recs) if not q["representatives"]
             and (q["prefix"] < r["prefix"]) == (direction == "to a smaller prefix")]
    full, empty = pairs[0]
    recs[empty]["representatives"] = [recs[full]["representatives"].pop()]
    recs[empty]["orbit_sizes"] = [recs[full]["orbit_sizes"].pop()]
    key = json.loads(lines[0])["run_key"]
    for r in recs:
        r["digest"] = record_digest(key, r)
    ck.write_text("\n".join([lines[0]] + [json.dumps(r) for r in recs]) + "\n")
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "does not start with its task's prefix")


def test_a_later_slice_claiming_fewer_classes_before_is_refused(tmp_path, capsys):
    ck = tmp_path / "ck.jsonl"
    classify(3, 7, 1, resume=str(ck), slice_seconds=0.0)
    lines = ck.read_text().splitlines()
    later = next(i for i, ln in enumerate(lines[1:], 2) if json.loads(ln)["before"] > 0)
    resign(ck, later, lambda r: r.__setitem__("before", r["before"] - 1))
    assert main([*PAT, "--resume", str(ck)]) == 2
    one_line_error(capsys, "'before' does not match")
