"""The labelled count by single-element extension (synth.search.extend, synth.distributed.extension_count).

Checked against independent computations: the extensions of a parent against a SAT solver's
enumeration of the same constraints (pysat, blocking clauses), every listed extension against the
chirotope and fault-tolerance checks of synth.signs.chirotope, and the summed count against the
orbit classification's labelled count (a different decomposition of the same set).
"""
from __future__ import annotations

import json
import subprocess
import sys
from itertools import combinations

import numpy as np
import pytest

from synth.distributed.checkpoint import record_digest
from synth.distributed.classify import classify
from synth.distributed.extension_count import count_by_extension
from synth.errors import InputError
from synth.search.extend import count_extensions, list_extensions
from synth.signs.chirotope import fault_tolerance_from_signs, is_uniform_chirotope
from synth.signs.combinatorics import minor_index


def _sat_count(x, n, m, f):
    """Extensions of x by SAT: the exact encoding on m tendons with the parent's signs fixed."""
    from synth.search.encoding import encode_exact
    enc = encode_exact(n, m, f)
    for S, s in zip(minor_index(n, m - 1).sets.tolist(), x.tolist()):
        v = enc.var(tuple(S))
        enc.clauses.append([v if s > 0 else -v])
    return _count_models(enc, [enc.var(tuple(A) + (m - 1,)) for A in combinations(range(m - 1), n - 1)])


def _count_models(enc, new):
    """Models of the encoding, told apart by the variables ``new`` (blocking clauses on them)."""
    from synth.search.backends import SatBackend
    be = SatBackend(enc)
    k = 0
    try:
        while be.s.solve():
            model = be.s.get_model()
            k += 1
            be.s.add_clause([-v if model[v - 1] > 0 else v for v in new])
    finally:
        be.close()
    return k


def _random_parent(rng, n, m1, f):
    """The chirotope of a random n × m1 matrix tolerating f faults (f < 0: any)."""
    mi = minor_index(n, m1)
    while True:
        B = rng.standard_normal((n, m1))
        x = np.sign([np.linalg.det(B[:, S]) for S in mi.sets.tolist()]).astype(np.int8)
        if f < 0 or fault_tolerance_from_signs(x, n, m1) >= f:
            return x


@pytest.mark.parametrize("n,m,f", [(2, 5, 1), (3, 7, 1), (3, 8, 2), (4, 8, 1), (4, 9, 1), (3, 7, 0)])
def test_extension_count_equals_sat_enumeration(n, m, f):
    rng = np.random.default_rng(n * 100 + m * 10 + f)
    for _ in range(1 if m >= 9 else 3):        # (4, 9, 1): thousands of SAT models per parent
        x = _random_parent(rng, n, m - 1, f - 1)
        assert count_extensions(x, n, m, f) == _sat_count(x, n, m, f)


def test_listed_extensions_are_distinct_fault_tolerant_chirotopes_over_the_parent():
    rng = np.random.default_rng(7)
    n, m, f = 4, 8, 1
    mi, mp = minor_index(n, m), minor_index(n, m - 1)
    old = [mi.position(S) for S in mp.sets.tolist()]
    for _ in range(3):
        x = _random_parent(rng, n, m - 1, f - 1)
        Z = list_extensions(x, n, m, f)
        assert len(Z) == count_extensions(x, n, m, f) > 0
        assert len({z.tobytes() for z in Z}) == len(Z)
        for z in Z:
            assert (z[old] == x).all()
            assert is_uniform_chirotope(z, n, m)
            assert fault_tolerance_from_signs(z, n, m) >= f
    with pytest.raises(InputError, match="limit"):
        list_extensions(x, n, m, f, limit=1)


def test_a_parent_that_tolerates_too_little_has_no_extension():
    """A parent on m−1 tendons that is not (f−1)-tolerant cannot become f-tolerant (the guard of
    the decomposition: deleting a tendon costs at most one fault)."""
    rng = np.random.default_rng(3)
    mi = minor_index(3, 6)
    while True:
        x = _random_parent(rng, 3, 6, -1)
        if fault_tolerance_from_signs(x, 3, 6) < 0:
            break
    assert count_extensions(x, 3, 7, 1) == 0
    assert len(mi.sets) == len(x)


def test_bad_parents_are_refused():
    with pytest.raises(InputError, match="signs"):
        count_extensions(np.ones(5, dtype=np.int8), 3, 7, 1)
    with pytest.raises(InputError, match="signs"):
        count_extensions(np.zeros(20, dtype=np.int8), 3, 7, 1)
    with pytest.raises(InputError, match="faults"):
        count_extensions(np.ones(20, dtype=np.int8), 3, 7, -1)


@pytest.mark.parametrize("n,m,f", [(3, 7, 1), (3, 8, 1), (4, 8, 1), (3, 8, 2), (4, 7, 1)])
def test_count_by_extension_equals_the_orbit_classification(n, m, f):
    r = count_by_extension(n, m, f)
    c = classify(n, m, f, keep=0).result
    assert r.complete and c.complete
    assert r.count == c.count
    assert r.parents_done == r.parent_classes
    assert r.classes_lower_bound <= c.classes          # a proved bound: orbits hold at most 2·m! patterns
    assert r.parent_count == classify(n, m - 1, f - 1, keep=0).result.count


def test_count_by_extension_on_two_local_workers():
    r = count_by_extension(3, 8, 1, workers=2, chunk=20)
    assert r.complete and r.where != "in-process"
    assert r.count == count_by_extension(3, 8, 1).count
    assert r.tasks[0] == r.tasks[1] > 1


def test_resumed_count_equals_uninterrupted(tmp_path):
    ck = tmp_path / "count.jsonl"
    full = count_by_extension(3, 8, 1, chunk=25, resume=str(ck))
    lines = ck.read_text().splitlines()
    chunks = [ln for ln in lines[1:] if '"first"' in ln]
    from synth.search.extend import symmetric_tables
    searched = sum(1 for ct, s, *_ in full.fixed if symmetric_tables(3, 8, 1, tuple(permutation_of(ct)), s))
    assert len(chunks) == -(-full.parent_classes // 25)
    assert len(lines) - 1 - len(chunks) == searched      # a record per searched symmetry (not the refuted at once)
    ck.write_text("\n".join(lines[:4]) + "\n" + lines[4][:10])       # three records kept, a torn line
    again = count_by_extension(3, 8, 1, chunk=25, resume=str(ck))
    assert (again.count, again.classes) == (full.count, full.classes) and again.complete
    assert sorted(ck.read_text().splitlines()) == sorted(lines)
    with pytest.raises(InputError, match="header differs"):
        count_by_extension(3, 8, 1, chunk=30, resume=str(ck))
    bad = tmp_path / "bad.jsonl"
    rec = {"first": 3, "count": 1, "done": 25}
    rec["digest"] = record_digest(json.loads(lines[0])["run_key"], rec)    # signed: the chunk check refuses it
    bad.write_text(lines[0] + "\n" + json.dumps(rec) + "\n")
    with pytest.raises(InputError, match="chunk"):
        count_by_extension(3, 8, 1, chunk=25, resume=str(bad))


def test_resumed_count_with_the_automatic_chunk(tmp_path):
    """The CLI gives no chunk: the file's header (written with the automatic one) must be accepted
    on the rerun, and a file of another size refused before the parents are classified."""
    ck = tmp_path / "auto.jsonl"
    full = count_by_extension(3, 8, 1, resume=str(ck))
    again = count_by_extension(3, 8, 1, resume=str(ck))
    assert again.complete and (again.count, again.classes) == (full.count, full.classes)
    assert again.tasks[0] == again.tasks[1]             # everything from the file
    with pytest.raises(InputError, match="header differs"):
        count_by_extension(3, 8, 2, resume=str(ck))


def test_time_limit_gives_an_incomplete_count_never_a_total():
    r = count_by_extension(3, 9, 2, chunk=1, time_limit=1e-3)
    assert not r.complete and r.stopped_by in ("time", "interrupt")
    assert not r.parents_complete and r.parents_done == 0 and r.count == 0 and r.classes is None
    assert r.to_json()["parents"]["complete"] is False
    p = _cli("--dof", "3", "--tendons", "9", "--faults", "2", "--criterion", "exact", "--count-only",
             "--time-limit", "1e-3")
    assert p.returncode == 0 and "INCOMPLETE" in p.stdout and "(incomplete)" in p.stdout, p.stdout


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "synth.cli", "patterns", *args], capture_output=True, text=True,
                          timeout=300)


def test_cli_count_only_and_its_errors():
    p = _cli("--dof", "3", "--tendons", "8", "--faults", "1", "--criterion", "exact", "--count-only", "--json")
    assert p.returncode == 0, p.stderr
    j = json.loads(p.stdout)
    assert j["count"] == classify(3, 8, 1, keep=0).result.count and j["complete"] is True
    assert j["method"] == "extension-count" and j["classes"] == classify(3, 8, 1, keep=0).result.classes
    for bad, word in ((["--faults", "0"], "--faults"), (["--realise"], "--realise"), (["--limit", "3"], "--limit"),
                      (["--tendons", "12"], "--tendons"), (["--resume", "/nonexistent/c.jsonl"], "--resume"),
                      (["--resume", "/"], "--resume")):
        args = ["--dof", "3", "--tendons", "8", "--faults", "1", "--criterion", "exact", "--count-only", *bad]
        p = _cli(*args)
        assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert word in p.stderr
    p = _cli("--dof", "3", "--tendons", "8", "--count-only")
    assert p.returncode == 2 and "--criterion exact" in p.stderr


# --- classes by Burnside's lemma (synth.search.burnside) -------------------------------------------

from synth.search.burnside import (  # noqa: E402
    burnside_classes, class_size, cycle_types, fixed_count_sat, permutation_of)
from synth.search.extend import count_symmetric  # noqa: E402


def test_cycle_types_and_class_sizes_partition_the_symmetric_group():
    from math import factorial
    for m in range(1, 10):
        assert sum(class_size(ct) for ct in cycle_types(m)) == factorial(m)
        for ct in cycle_types(m):
            pi = permutation_of(ct)
            assert sorted(pi) == list(range(m))
            seen, lengths = set(), []
            for e in range(m):          # the cycle lengths of the permutation built
                if e in seen:
                    continue
                k, x = 0, e
                while x not in seen:
                    seen.add(x)
                    x = pi[x]
                    k += 1
                lengths.append(k)
            assert sorted(lengths, reverse=True) == list(ct)


@pytest.mark.parametrize("n,m,f", [(3, 7, 1), (3, 8, 2), (2, 6, 1)])
def test_symmetric_count_equals_sat_enumeration(n, m, f):
    for ct in cycle_types(m)[:-1]:          # not the identity: its count is checked against the classification
        for s in (1, -1):
            pi = permutation_of(ct)
            assert count_symmetric(n, m, f, pi, s) == fixed_count_sat(n, m, f, pi, s)[0], (ct, s)


def test_symmetric_count_of_the_identity_is_the_labelled_count():
    c = classify(3, 7, 1, keep=0).result
    assert count_symmetric(3, 7, 1, tuple(range(7)), 1) == c.count
    assert count_symmetric(3, 7, 1, tuple(range(7)), -1) == 0


@pytest.mark.parametrize("n,m,f", [(3, 6, 1), (2, 6, 1), (2, 7, 2)])
def test_symmetric_count_equals_brute_force_over_every_listed_pattern(n, m, f):
    """Every labelled pattern listed (the sizes are small), and for every (cycle type, sign) those it
    fixes counted directly."""
    from synth.signs.chirotope import _sort_sign
    r = classify(n, m, f, keep=10 ** 6).result
    assert len(r.patterns) == r.count
    total = 0
    for ct in cycle_types(m):
        for s in (1, -1):
            pi = permutation_of(ct)
            img = {S: _sort_sign([pi[e] for e in S]) for S in r.variables}
            brute = sum(1 for p in r.patterns if all(p[T] == s * eps * p[S] for S, (T, eps) in img.items()))
            assert count_symmetric(n, m, f, pi, s) == brute, (ct, s)
            total += class_size(ct) * brute
    from math import factorial
    assert total == 2 * factorial(m) * r.classes                     # Burnside's lemma, by hand


@pytest.mark.parametrize("n,m,f", [(3, 7, 1), (4, 8, 1), (3, 8, 2)])
def test_burnside_classes_equal_the_orbit_classification(n, m, f):
    c = classify(n, m, f, keep=0).result
    b = burnside_classes(n, m, f, c.count)
    assert b.complete and b.classes == c.classes
    assert count_by_extension(n, m, f).classes == c.classes


def test_burnside_refuses_a_wrong_labelled_count():
    from synth.errors import SolverError
    c = classify(3, 8, 1, keep=0).result
    with pytest.raises(SolverError, match="not divisible"):
        burnside_classes(3, 8, 1, c.count + 1).classes


def test_the_search_resumed_in_small_steps_counts_the_same(monkeypatch):
    """The compiled search stops every NODES_PER_CALL nodes (to look at the clock) and resumes: in
    steps of 7 nodes it must count exactly what one call counts."""
    import synth.search.extend as ext
    rng = np.random.default_rng(11)
    x = _random_parent(rng, 4, 7, 0)
    pi = permutation_of((2, 2, 2, 1))
    whole = (count_extensions(x, 4, 8, 1), count_symmetric(3, 8, 1, permutation_of((2, 2, 2, 2)), 1),
             len(list_extensions(x, 4, 8, 1)))
    monkeypatch.setattr(ext, "NODES_PER_CALL", 7)
    assert (count_extensions(x, 4, 8, 1), count_symmetric(3, 8, 1, permutation_of((2, 2, 2, 2)), 1),
            len(list_extensions(x, 4, 8, 1))) == whole
    assert count_symmetric(3, 7, 1, pi, 1, deadline=float("inf")) == (count_symmetric(3, 7, 1, pi, 1), True)


def test_symmetric_count_and_burnside_stop_at_the_deadline(monkeypatch):
    import time
    import synth.search.extend as ext
    monkeypatch.setattr(ext, "NODES_PER_CALL", 50)
    pi = permutation_of((2, 2, 2, 2))
    full = count_symmetric(3, 8, 1, pi, 1)
    c, done = count_symmetric(3, 8, 1, pi, 1, deadline=time.monotonic() - 1)
    assert not done and c < full
    b = burnside_classes(3, 8, 1, classify(3, 8, 1, keep=0).result.count, time_limit=1e-9)
    assert not b.complete and b.classes is None
