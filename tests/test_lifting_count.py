"""The labelled count by contraction (liftings: synth.search.extend.count_liftings), the second split.

Checked against independent computations: the liftings of a contraction against a SAT solver's
enumeration of the same constraints (pysat, blocking clauses); every listed lifting against the
chirotope and fault-tolerance checks of synth.signs.chirotope; the chirotope of a random matrix
among the liftings of its own contraction (numpy determinants); and the summed count against the
orbit classification's labelled count and against the count by deletion (the first split).
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from synth.distributed.classify import classify
from synth.distributed.extension_count import count_by_extension
from synth.errors import InputError
from synth.search.extend import count_liftings, list_liftings
from synth.signs.chirotope import fault_tolerance_from_signs, is_uniform_chirotope
from synth.signs.combinatorics import minor_index
from test_extension_count import _count_models     # the same blocking-clause enumeration


def _contraction_positions(n, m):
    mi = minor_index(n, m)
    return [mi.position(tuple(A) + (m - 1,)) for A in minor_index(n - 1, m - 1).sets.tolist()]


def _sat_count(x, n, m, f):
    """Liftings of x by SAT: the exact encoding on m tendons with the contraction's signs fixed."""
    from synth.search.encoding import encode_exact
    enc = encode_exact(n, m, f)
    for A, s in zip(minor_index(n - 1, m - 1).sets.tolist(), x.tolist()):
        v = enc.var(tuple(A) + (m - 1,))
        enc.clauses.append([v if s > 0 else -v])
    return _count_models(enc, [enc.var(tuple(S)) for S in minor_index(n, m).sets.tolist() if m - 1 not in S])


def _random_matrix(rng, n, m, f):
    """A random n × m matrix whose chirotope tolerates f faults, and that chirotope."""
    mi = minor_index(n, m)
    while True:
        B = rng.standard_normal((n, m))
        x = np.sign([np.linalg.det(B[:, S]) for S in mi.sets.tolist()]).astype(np.int8)
        if fault_tolerance_from_signs(x, n, m) >= f:
            return B, x


@pytest.mark.parametrize("n,m,f", [(2, 5, 0), (3, 6, 0), (3, 7, 1), (3, 8, 2), (4, 8, 1), (3, 7, 0)])
def test_lifting_count_equals_sat_enumeration(n, m, f):
    rng = np.random.default_rng(n * 100 + m * 10 + f)
    pos = _contraction_positions(n, m)
    for _ in range(2):
        _, chi = _random_matrix(rng, n, m, f)
        x = chi[pos]                                   # its contraction by the last tendon
        assert count_liftings(x, n, m, f) == _sat_count(x, n, m, f)


def test_a_matrix_is_among_the_liftings_of_its_contraction():
    """The chirotope of a random fault-tolerant matrix (numpy determinants) is one of the listed
    liftings of its own contraction, and every listed lifting is a distinct uniform chirotope
    with that contraction that tolerates the faults."""
    rng = np.random.default_rng(11)
    for n, m, f in ((3, 7, 1), (4, 8, 1), (3, 8, 2)):
        pos = _contraction_positions(n, m)
        _, chi = _random_matrix(rng, n, m, f)
        Z = list_liftings(chi[pos], n, m, f)
        assert len(Z) == count_liftings(chi[pos], n, m, f) > 0
        assert len({z.tobytes() for z in Z}) == len(Z)
        assert any((z == chi).all() for z in Z)
        for z in Z:
            assert (z[pos] == chi[pos]).all()
            assert is_uniform_chirotope(z, n, m)
            assert fault_tolerance_from_signs(z, n, m) >= f


def test_a_contraction_that_tolerates_too_little_has_no_lifting():
    """Contraction keeps every hyperplane through the last tendon with its sides, so a contraction
    tolerating fewer than f faults has no f-tolerant lifting."""
    rng = np.random.default_rng(5)
    mc = minor_index(2, 6)
    while True:
        x = np.sign(rng.standard_normal(mc.size)).astype(np.int8)
        if is_uniform_chirotope(x, 2, 6) and fault_tolerance_from_signs(x, 2, 6) == 0:
            break
    assert count_liftings(x, 3, 7, 1) == 0


def test_bad_contractions_are_refused():
    with pytest.raises(InputError, match="contraction must be 15 signs"):
        count_liftings(np.ones(20, dtype=np.int8), 3, 7, 1)      # rank 3 signs given, rank 2 needed
    with pytest.raises(InputError, match="signs"):
        count_liftings(np.zeros(15, dtype=np.int8), 3, 7, 1)
    with pytest.raises(InputError, match="2 <= n"):
        count_liftings(np.ones(1, dtype=np.int8), 1, 2, 0)


@pytest.mark.parametrize("n,m,f", [(3, 7, 1), (3, 8, 1), (4, 8, 1), (3, 8, 2), (3, 7, 0), (4, 7, 0)])
def test_count_by_contraction_equals_the_orbit_classification(n, m, f):
    r = count_by_extension(n, m, f, by="contraction")
    c = classify(n, m, f, keep=0).result
    assert r.complete and c.complete and r.by == "contraction"
    assert r.count == c.count
    assert r.classes == c.classes                     # Burnside's division on the contraction count
    assert r.parent_size == (n - 1, m - 1, f)
    assert r.parent_count == classify(n - 1, m - 1, f, keep=0).result.count


def test_the_two_splits_agree_past_the_classification():
    """(3, 9, 1): 399,852 classes, too many to list in a test; deletion (classes of (3, 8, 0)) and
    contraction (classes of (2, 8, 1)) cut the same set along different lines."""
    d = count_by_extension(3, 9, 1, chunk=2000)
    c = count_by_extension(3, 9, 1, by="contraction")
    assert d.complete and c.complete
    assert d.parent_size == (3, 8, 0) and c.parent_size == (2, 8, 1)
    assert d.count == c.count and d.classes == c.classes


def test_contraction_on_two_workers_resumed_and_stopped(tmp_path):
    full = count_by_extension(4, 8, 1, by="contraction")
    two = count_by_extension(4, 8, 1, by="contraction", workers=2, chunk=3)
    assert two.complete and two.where != "in-process" and two.count == full.count
    ck = tmp_path / "c.jsonl"
    count_by_extension(4, 8, 1, by="contraction", chunk=3, resume=str(ck))
    lines = ck.read_text().splitlines()
    ck.write_text("\n".join(lines[:5]) + "\n")
    again = count_by_extension(4, 8, 1, by="contraction", chunk=3, resume=str(ck))
    assert (again.count, again.classes) == (full.count, full.classes)
    with pytest.raises(InputError, match="checkpoint is for|header differs"):   # a deletion count: other parents
        count_by_extension(4, 8, 1, chunk=3, resume=str(ck))
    late = count_by_extension(4, 8, 1, by="contraction", chunk=1, time_limit=1e-3)
    assert not late.complete and late.classes is None


def test_a_chunk_cut_by_the_time_limit_is_not_a_finished_task():
    """(3, 9, 1) by contraction: 8 parents, a lifting search of about a second each; at a 4 s limit
    some chunks finish and the running one returns unfinished. Finished tasks = whole chunks (one
    parent each) + symmetries counted (those decided at once included)."""
    r = count_by_extension(3, 9, 1, by="contraction", chunk=1, time_limit=4.0)
    assert r.tasks[0] == r.parents_done + len(r.fixed) <= r.tasks[1]
    assert r.complete == (r.parents_done == r.parent_classes)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "synth.cli", "patterns", *args], capture_output=True, text=True,
                          timeout=300)


def test_cli_count_by_contraction_and_its_errors():
    p = _cli("--dof", "3", "--tendons", "7", "--faults", "0", "--criterion", "exact", "--count-only",
             "--count-by", "contraction", "--json")
    assert p.returncode == 0, p.stderr
    j = json.loads(p.stdout)
    c = classify(3, 7, 0, keep=0).result
    assert (j["count"], j["classes"], j["method"], j["split"]) == (c.count, c.classes, "lifting-count", "contraction")
    assert (j["parents"]["dof"], j["parents"]["tendons"], j["parents"]["faults"]) == (2, 6, 0)
    base = ["--tendons", "7", "--criterion", "exact"]
    for bad, word in ((["--dof", "2", "--count-only", "--count-by", "contraction"], "--dof"),
                      (["--dof", "3", "--count-by", "contraction"], "--count-only"),
                      (["--dof", "3", "--count-only", "--count-by", "both"], "--count-by"),
                      (["--dof", "3", "--faults", "0", "--count-only"], "--count-by contraction")):
        p = _cli(*base, *bad)
        assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert word in p.stderr


def test_ten_tendons_both_splits_and_the_symmetric_counts():
    """At 10 tendons (past the classification's 9): (3, 10, 3) by deletion (the 10,914 classes of
    (3, 9, 2)) and by contraction (the one class of (2, 9, 3)) agree, Burnside's division over the
    84 conjugacy classes of the 10-tendon group is exact for both, and the patterns each symmetry
    fixes equal a SAT enumeration (all but the involutions 2·2·2·2·2, whose SAT runs take minutes)."""
    from synth.search.burnside import cycle_types, fixed_count_sat, permutation_of
    from synth.search.extend import count_symmetric
    d = count_by_extension(3, 10, 3, chunk=2000)
    c = count_by_extension(3, 10, 3, by="contraction")
    assert d.complete and c.complete and d.parent_classes > 10 * c.parent_classes
    assert d.count == c.count > 0 and d.classes == c.classes is not None
    assert d.classes_lower_bound <= d.classes
    nonzero = 0
    for ct in cycle_types(10)[:-1]:
        if ct == (2, 2, 2, 2, 2):
            continue
        for s in (1, -1):
            pi = permutation_of(ct)
            k = count_symmetric(3, 10, 3, pi, s)
            assert k == fixed_count_sat(3, 10, 3, pi, s)[0], (ct, s)
            nonzero += k > 0
    assert nonzero >= 3          # the test meets symmetric patterns, not only zeros


def test_a_long_lifting_count_stops_at_the_deadline():
    """One contraction's liftings can take minutes (10 tendons): the search stops at the deadline
    and the unfinished contraction is not counted (never a partial count as a whole one)."""
    import time

    from synth.distributed.extension_count import count_chunk
    from synth.search.extend import count_until
    pr = classify(3, 8, 1, keep=0).result
    labels = [tuple(S) for S in minor_index(3, 8).sets.tolist()]
    X = np.array([[r[S] for S in labels] for r in pr.representatives[:2]], dtype=np.int8)
    O = np.array(pr.orbit_sizes[:2], dtype=np.int64)
    assert count_until(X[0], 4, 9, 1, True, time.monotonic()) is None
    assert count_chunk(4, 9, 1, X, O, time.time() + 0.05, by="contraction") == (0, 0)
    whole = count_until(X[0], 4, 9, 1, True, None)
    assert whole == count_liftings(X[0], 4, 9, 1) > 200_000       # more than one step of the search


def test_an_unfinished_listing_names_the_count_that_finishes():
    """A classification stopped by its time limit points to --count-only with the split its size
    allows (f = 0: by contraction), and that command is accepted as printed."""
    import shlex
    p = _cli("--dof", "3", "--tendons", "9", "--faults", "0", "--criterion", "exact", "--time-limit", "2")
    assert p.returncode == 0 and "INCOMPLETE" in p.stdout
    hint = [line for line in p.stdout.splitlines() if line.strip().startswith("totals")]
    assert len(hint) == 1 and "--count-only --count-by contraction" in hint[0]
    cmd = shlex.split(hint[0].split("'")[1])
    assert cmd[:2] == ["synth", "patterns"]
    q = _cli(*cmd[2:], "--time-limit", "3", "--json")
    assert q.returncode == 0 and json.loads(q.stdout)["method"] == "lifting-count"

