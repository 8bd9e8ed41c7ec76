"""The split classification (synth.distributed): same classes as in-process, each owned by one task.

The reference is the in-process orbit search put in canonical order; the labelled count is also
checked against the plain method (one solver call per labelled pattern, no symmetry at all).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.distributed.checkpoint import record_digest
from synth.distributed.classify import canonical_order, classify, verify_classes
from synth.distributed.split import (
    below_prefix_clauses,
    bits_text,
    candidate_prefixes,
    classify_prefix,
    key_tendons,
    plan,
)
from synth.errors import InputError, SolverError
from synth.search.enumerate import enumerate_patterns
from synth.signs.symmetry import symmetry_group

FIELDS = ("count", "classes", "representatives", "orbit_sizes", "complete", "patterns", "variables")


def same(a, b):
    for f in FIELDS:
        assert getattr(a, f) == getattr(b, f), f


_REF: dict = {}


def reference(n, m, f):
    if (n, m, f) not in _REF:
        # the single orbit search (method "auto" would run the split in-process from 8 tendons on)
        _REF[(n, m, f)] = canonical_order(enumerate_patterns(n, m, f, criterion="exact", method="orbits"))
    return _REF[(n, m, f)]


@pytest.fixture(scope="module")
def cluster():
    """One LocalCluster of 2 single-threaded worker processes for the module (--scheduler path)."""
    import logging

    from distributed import LocalCluster
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                     silence_logs=logging.CRITICAL)
    yield c
    c.close()


@pytest.mark.parametrize("n,m,bits", [(3, 6, 10), (2, 6, 8)])
def test_in_process_split_matches_plain_count(n, m, bits):
    """The split's classes, orbit sizes and labelled count against the plain search (no symmetry)."""
    s = classify(n, m, 1, bits=bits)
    plain = enumerate_patterns(n, m, 1, criterion="exact", method="plain")
    assert s.result.complete and plain.complete
    assert s.result.count == plain.count == sum(s.result.orbit_sizes)
    # the canonical forms of the plain search's labelled patterns are exactly the split's classes
    G = symmetry_group(n, m)
    V = plain.variables
    canon = {G.canonical(np.array([p[S] for S in V], dtype=np.int8)).tobytes() for p in plain.patterns}
    reps = {np.array([p[S] for S in V], dtype=np.int8).tobytes() for p in s.result.representatives}
    assert canon == reps


def test_in_process_split_371():
    same(classify(3, 7, 1, bits=18).result, reference(3, 7, 1))


def test_local_cluster_2_workers_371():
    from synth.distributed import engine, split
    split._task_encoding.cache_clear()
    s = classify(3, 7, 1, workers=2)
    assert s.run.where.startswith("local cluster of 2") and s.run.workers == 2
    same(s.result, reference(3, 7, 1))
    if engine.forks_local_workers() and split.can_fork_planner():
        # the driver built the tasks' encoding once (the forked workers inherit it; the plan ran in a child)
        assert split._task_encoding.cache_info().currsize == 1


def test_scheduler_381(cluster):
    s = classify(3, 8, 1, scheduler=cluster.scheduler_address)
    assert s.run.where == f"scheduler {cluster.scheduler_address}" and s.run.finished == s.tasks
    same(s.result, reference(3, 8, 1))


@pytest.mark.slow      # ~1 min; benchmarks/bench_distributed.py runs and compares (4, 8, 1) too
def test_scheduler_481(cluster):
    s = classify(4, 8, 1, scheduler=cluster.scheduler_address)
    same(s.result, reference(4, 8, 1))


def test_killed_worker_tasks_rerun(cluster):
    """Kill one worker process after the first finished task: Dask reruns its tasks, the result is unchanged."""
    from distributed import Client
    with Client(cluster.scheduler_address) as c:
        pids = c.run(os.getpid)
    killed = []

    def kill_one(_result):
        if not killed:
            pid = min(pids.values())
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    s = classify(3, 8, 1, scheduler=cluster.scheduler_address, on_task=kill_one)
    assert killed
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)                    # the worker really died
    same(s.result, reference(3, 8, 1))
    with Client(cluster.scheduler_address) as c:     # the nanny restarted it
        c.wait_for_workers(2, timeout=60)


def test_resume_equals_uninterrupted(tmp_path):
    ck = tmp_path / "c371.jsonl"
    stop_after = [3]

    def interrupt(_r):
        stop_after[0] -= 1
        if stop_after[0] == 0:
            raise KeyboardInterrupt

    first = classify(3, 7, 1, bits=18, resume=str(ck), on_task=interrupt)
    assert not first.result.complete and first.result.stopped_by == "interrupt"
    lines = ck.read_text().splitlines()
    assert len(lines) == 1 + 3 and json.loads(lines[0])["kind"] == "synth-classification-checkpoint"
    with ck.open("a") as f:                      # a torn last line, as after a crash mid-write
        f.write('{"prefix": "0000')
    second = classify(3, 7, 1, resume=str(ck))    # the split level comes from the file
    assert second.resumed == 3 and second.bits == 18 and second.result.complete
    same(second.result, reference(3, 7, 1))
    assert all(json.loads(x)["complete"] for x in ck.read_text().splitlines()[1:])
    third = classify(3, 7, 1, resume=str(ck))     # everything from the file, nothing run
    assert third.resumed == third.tasks and third.run.finished == 0
    same(third.result, reference(3, 7, 1))


_WARM_UP_INTERRUPTED = r"""
import os, sys
from synth.distributed import classify as C, engine, split
if not (engine.forks_local_workers() and split.can_fork_planner()):
    print("skip"); sys.exit(0)
made = []
real = split.BackgroundPlan
def recording(*a, **k):
    made.append(real(*a, **k)); return made[-1]
def interrupted(*a):
    raise KeyboardInterrupt
C.BackgroundPlan, C.warm_up = recording, interrupted
try:
    C.classify(3, 7, 1, workers=2)
except KeyboardInterrupt:
    pass
else:
    raise SystemExit("no KeyboardInterrupt")
assert len(made) == 1
try:
    os.waitpid(made[0].pid or -1, os.WNOHANG)
    raise SystemExit("the planner child was not collected")
except ChildProcessError:
    print("ok")
"""


def test_ctrl_c_in_the_drivers_warm_up_leaves_no_planner_child():
    """The driver warms up while a forked child plans; a Ctrl-C there kills and reaps the child
    (in a fresh interpreter: the child is forked only when no foreign thread runs)."""
    p = subprocess.run([sys.executable, "-c", _WARM_UP_INTERRUPTED], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    if p.stdout.strip() == "skip":
        pytest.skip("the planner child and forked workers are Linux-only")
    assert p.stdout.strip() == "ok"


def test_tasks_stopped_by_the_time_limit_are_not_counted_as_finished(tmp_path):
    """A task cut by the time limit returns what it found (checkpointed, complete false) but is not
    finished: the split line counts only the complete ones, as the checkpoint does."""
    from synth.distributed.classify import split_row
    ck = tmp_path / "c481.jsonl"
    s = classify(4, 8, 1, time_limit=2.0, resume=str(ck))
    assert not s.result.complete and s.result.stopped_by == "time"
    records = [json.loads(x) for x in ck.read_text().splitlines()[1:]]
    done = {r["prefix"] for r in records if r["complete"]}
    assert s.finished == len(done) < s.tasks
    assert s.run.finished >= s.finished
    assert f"{s.finished} finished" in split_row(s)[1] and s.to_json()["split"]["finished"] == s.finished
    again = classify(4, 8, 1, resume=str(ck))
    assert again.result.complete and again.finished == again.tasks and again.resumed == len(done)


def test_checkpoint_of_another_problem_is_refused(tmp_path):
    ck = tmp_path / "c.jsonl"
    classify(3, 6, 1, resume=str(ck))
    with pytest.raises(InputError, match="checkpoint is for --dof 3 --tendons 6 --faults 1"):
        classify(3, 7, 1, resume=str(ck))
    with pytest.raises(InputError, match="split at"):
        classify(3, 6, 1, resume=str(ck), bits=3)
    bad = tmp_path / "bad.jsonl"
    bad.write_text("hello\n")
    with pytest.raises(InputError, match="not a synth classification checkpoint"):
        classify(3, 6, 1, resume=str(bad))


def test_edited_checkpoint_moving_a_class_is_caught(tmp_path):
    """A record whose class does not start with its prefix fails the merge's ownership check."""
    ck = tmp_path / "c.jsonl"
    s = classify(3, 7, 1, bits=18, resume=str(ck))
    lines = ck.read_text().splitlines()
    recs = [json.loads(x) for x in lines[1:]]
    full = next(i for i, r in enumerate(recs) if r["representatives"])
    empty = next(i for i, r in enumerate(recs) if not r["representatives"])
    recs[empty]["representatives"] = [recs[full]["representatives"].pop()]
    recs[empty]["orbit_sizes"] = [recs[full]["orbit_sizes"].pop()]
    key = json.loads(lines[0])["run_key"]
    for r in recs:                       # re-signed, so that the re-check itself is what fails
        r["digest"] = record_digest(key, r)
    ck.write_text("\n".join([lines[0]] + [json.dumps(r) for r in recs]) + "\n")
    with pytest.raises(InputError, match="does not start with its task's prefix"):
        classify(3, 7, 1, resume=str(ck))
    assert s.result.complete


def test_verify_classes_guards():
    r = reference(3, 7, 1)
    X = np.array([[p[S] for S in r.variables] for p in r.representatives], dtype=np.int8)
    verify_classes(3, 7, 1, X)
    with pytest.raises(SolverError, match="twice"):
        verify_classes(3, 7, 1, np.concatenate([X, X[:1]]))
    Y = X.copy()
    Y[0, 5] = -Y[0, 5]          # one flipped minor: a GP relation or a hyperplane count breaks
    with pytest.raises(SolverError):
        verify_classes(3, 7, 1, Y)
    with pytest.raises(SolverError, match="tolerate"):
        verify_classes(3, 7, 2, X)       # 1-tolerant classes are not 2-tolerant
    with pytest.raises(SolverError, match="normalised"):
        verify_classes(3, 7, 1, -X[:1])


@pytest.mark.parametrize("k", [6, 10, 15, 20, 24])
def test_candidates_cover_every_canonical_prefix(k):
    """The k-prefix of every canonical form is a candidate, and the plan keeps it."""
    r = reference(3, 8, 1)
    G = symmetry_group(3, 8)
    have = {bits_text(np.array([p[S] for S in r.variables])[G.key_order[:k]] < 0) for p in r.representatives}
    assert have <= set(candidate_prefixes(3, 8, k))
    assert have <= set(plan(3, 8, 1, k).prefixes)


def test_each_task_holds_exactly_its_classes():
    """Task by task (3, 7, 1) at 18 bits: a task's classes are the canonical forms starting with its prefix."""
    r = reference(3, 7, 1)
    G = symmetry_group(3, 7)
    by_prefix: dict = {}
    for p in r.representatives:
        x = np.array([p[S] for S in r.variables], dtype=np.int8)
        by_prefix.setdefault(bits_text(x[G.key_order[:18]] < 0), set()).add("".join("+" if v > 0 else "-" for v in x))
    for pre in plan(3, 7, 1, 18).prefixes:
        t = classify_prefix(3, 7, 1, pre)
        assert t.complete and set(t.representatives) == by_prefix.get(pre, set())
        assert len(t.representatives) == len(set(t.representatives))


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_cuts_exclude_the_foreign_pattern_and_keep_owned_classes(data):
    """below_prefix_clauses(P, y) for an image y of a class owned below P: y violates every cut,
    every canonical form starting with P satisfies all of them."""
    n, m, k = 3, 7, 18
    r = reference(n, m, 1)
    G = symmetry_group(n, m)
    V = r.variables
    reps = [np.array([p[S] for S in V], dtype=np.int8) for p in r.representatives]
    pre = lambda x: bits_text(x[G.key_order[:k]] < 0)
    x = reps[data.draw(st.integers(0, len(reps) - 1))]
    imgs = [y for y in G.orbit(x, 400) if pre(y) > pre(x)]
    y = imgs[data.draw(st.integers(0, len(imgs) - 1))]
    P = pre(y)
    cuts = below_prefix_clauses(n, m, P, y)
    assert cuts
    val = lambda z, lit: (z[abs(lit) - 1] > 0) == (lit > 0)
    assert not any(any(val(y, l) for l in c) for c in cuts)
    for c_ in (z for z in reps if pre(z) == P):
        assert all(any(val(c_, l) for l in c) for c in cuts)


def test_key_tendons():
    assert [key_tendons(3, k) for k in (1, 2, 4, 5, 10, 11, 20, 21)] == [3, 4, 4, 5, 5, 6, 6, 7]


def test_split_request_errors():
    from synth.distributed.classify import check_split_request
    with pytest.raises(InputError, match="exact criterion"):
        check_split_request("paper")
    with pytest.raises(InputError, match="--method plain"):
        check_split_request("exact", "plain")
    with pytest.raises(InputError, match="one"):
        classify(3, 7, 1, workers=2, scheduler="tcp://127.0.0.1:1")
    with pytest.raises(InputError, match="at most 9"):
        classify(3, 10, 1)


def test_cli_split_and_errors(tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "synth.cli", "patterns", *a],
                                    check=False, capture_output=True, text=True, timeout=300)
    p = run("--dof", "3", "--tendons", "6", "--criterion", "exact", "--split-bits", "10", "--json")
    assert p.returncode == 0, p.stderr
    j = json.loads(p.stdout)
    ref = enumerate_patterns(3, 6, 1, criterion="exact")
    assert (j["count"], j["classes"], j["complete"]) == (ref.count, ref.classes, True)
    assert j["split"]["bits"] == 10 and j["split"]["where"] == "in-process"
    p = run("--dof", "3", "--tendons", "6", "--workers", "2")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "exact criterion" in p.stderr
    ck = tmp_path / "c.jsonl"
    assert run("--dof", "3", "--tendons", "6", "--criterion", "exact", "--resume", str(ck)).returncode == 0
    p = run("--dof", "3", "--tendons", "7", "--criterion", "exact", "--resume", str(ck))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "checkpoint is for" in p.stderr


def test_unreachable_scheduler_is_one_line_error(monkeypatch):
    from synth.distributed import engine
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 2.0)
    with pytest.raises(InputError, match="cannot connect") as e:
        classify(3, 6, 1, scheduler="tcp://127.0.0.1:9")
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("where", ["in-process", "scheduler"])
def test_time_limit_returns_a_subset(where, request):
    """Stopped by --time-limit: complete False, and every class reported is a true class with its orbit size.

    (4, 9, 1) takes hours, so a few seconds always stop it; each class is re-checked on its own: a
    canonical form (its own smallest image), an f-tolerant uniform chirotope (verify_classes), the orbit
    size 2·9!/|stabiliser| from the whole orbit search."""
    kw = {"scheduler": request.getfixturevalue("cluster").scheduler_address} if where == "scheduler" else {}
    n, m = 4, 9
    s = classify(n, m, 1, time_limit=3.0, keep=0, **kw)
    r = s.result
    assert not r.complete and r.stopped_by == "time"
    G = symmetry_group(n, m)
    X = np.array([[p[S] for S in r.variables] for p in r.representatives], dtype=np.int8).reshape(-1, G.N)
    verify_classes(n, m, 1, X)
    sizes = []
    for x in X[:40]:
        canon, stab, _ = G.analyse(x, members=False)
        assert (canon == x).all()
        sizes.append(G.order // stab)
    assert r.orbit_sizes[:40] == sizes and r.count == sum(r.orbit_sizes)


def _exact_patterns(n, m, f, count, seed):
    """Some exact patterns (first solutions of the plain encoding) and random images of them."""
    from synth.search import encode_exact, make_backend
    be = make_backend(encode_exact(n, m, f), "sat")
    xs = []
    try:
        while len(xs) < count and (x := be.solve(None)) is not False:
            be.block(x)
            xs.append(x)
    finally:
        be.close()
    rng = np.random.default_rng(seed)
    G = symmetry_group(n, m)
    return [G.orbit(x, 60)[rng.integers(0, 60)] * rng.choice([-1, 1]) for x in xs]


@pytest.mark.parametrize("n,m,f", [(3, 8, 1), (4, 8, 1)])
def test_prefix_restricted_orbit_search_matches_the_whole_one(n, m, f):
    """analyse_prefix(x, P) for P = the k-bit prefix of x's normalised form: None exactly when the
    canonical form starts below P; else the canonical form and stabiliser of analyse(x), and the
    members of analyse(x) that start with P. The cuts of the compiled search equal the numpy ones."""
    from synth.distributed.split import below_prefix_clauses_numpy, choose_bits
    G = symmetry_group(n, m)
    k = choose_bits(n, m)
    seen = {None: 0, "own": 0}
    xs = _exact_patterns(n, m, f, 8 if n == 3 else 4, 1)
    for x in list(xs):                                    # and lex-leader images (members), canonical first
        xs.extend(G.analyse(x, compiled=False)[2][:3])
    for x in xs:
        x = x * x[G.key_order[0]]                       # normalised: D_{1…n} > 0
        pre = (x[G.key_order[:k]] < 0).astype(np.uint8)
        canon, stab, members = G.analyse(x, compiled=False)
        got = G.analyse_prefix(x, pre)
        below = bits_text(canon[G.key_order[:k]] < 0) < bits_text(pre)
        assert (got is None) == below
        mine = members[((members[:, G.key_order[:k]] < 0) == pre.astype(bool)).all(axis=1)]
        pm = G.prefix_members(x, pre)
        assert sorted(r.tobytes() for r in pm) == sorted(r.tobytes() for r in mine)
        if got is not None:
            c2, s2, m2 = got
            assert (c2 == canon).all() and s2 == stab
            assert sorted(r.tobytes() for r in m2) == sorted(r.tobytes() for r in mine)
        seen["own" if got is not None else None] += 1
        P = bits_text(pre)
        assert below_prefix_clauses(n, m, P, x) == below_prefix_clauses_numpy(n, m, P, x)
        assert bool(below_prefix_clauses(n, m, P, x)) == below
    assert seen[None] and seen["own"]                     # both branches were exercised


def test_sliced_tasks_checkpoint_and_continue(tmp_path):
    """slice_seconds=0: every slice of a task finds one new class, is checkpointed and continued with its
    classes so far blocked; interrupted after a few slices and resumed, the result is the uninterrupted one."""
    ck = tmp_path / "c381.jsonl"
    count = [0]

    def interrupt(_r):
        count[0] += 1
        if count[0] == 40:
            raise KeyboardInterrupt

    first = classify(3, 8, 1, resume=str(ck), slice_seconds=0.0, on_task=interrupt)
    assert not first.result.complete and first.result.stopped_by == "interrupt"
    recs = [json.loads(x) for x in ck.read_text().splitlines()[1:]]
    assert len(recs) == 40 and any(not r["complete"] for r in recs)
    assert all(len(r["representatives"]) <= 1 for r in recs)          # one new class per slice
    second = classify(3, 8, 1, resume=str(ck), slice_seconds=0.5)
    same(second.result, reference(3, 8, 1))
    lines = ck.read_text().splitlines()[1:]
    texts = [t for x in lines for t in json.loads(x)["representatives"]]
    assert len(texts) == len(set(texts)) == 2958                      # no class written twice


def test_checkpoint_record_after_a_complete_one_is_refused(tmp_path):
    ck = tmp_path / "c.jsonl"
    classify(3, 6, 1, resume=str(ck))
    last = ck.read_text().splitlines()[-1]
    with ck.open("a") as f:
        f.write(last + "\n")
    with pytest.raises(InputError, match="line 3: a record of task .* after its last one"):
        classify(3, 6, 1, resume=str(ck))


def test_sliced_tasks_on_a_cluster(cluster):
    """Continuations are submitted to the cluster as slices finish: the same classes."""
    s = classify(3, 7, 1, scheduler=cluster.scheduler_address, slice_seconds=0.0, bits=18)
    same(s.result, reference(3, 7, 1))


def test_cli_default_from_8_tendons_is_the_split_with_the_same_classes(capsys):
    """``synth patterns --criterion exact`` from 8 tendons runs the prefix tasks in-process: the same
    count, classes and (representative, orbit size) pairs as the single orbit search (--method orbits)."""
    from synth.cli.main import main

    def run(*extra):
        assert main(["patterns", "--dof", "3", "--tendons", "8", "--criterion", "exact", "--json", *extra]) == 0
        return json.loads(capsys.readouterr().out)

    auto, single = run(), run("--method", "orbits")
    assert "split" in auto and "split" not in single
    for k in ("count", "classes", "complete", "variables"):
        assert auto[k] == single[k]
    pairs = lambda j: sorted(zip(map(json.dumps, j["representatives"]), j["orbit_sizes"]))
    assert pairs(auto) == pairs(single)
    assert sum(auto["orbit_sizes"]) == auto["count"] == 229_506_480


def test_session_warms_every_worker_before_any_task():
    """open_session submits the warm-up to each worker (pinned to it), not to the driver."""
    from synth.distributed.engine import open_session
    s = open_session(2, None, warm=(os.getpid, ()))
    try:
        pids = [f.result(timeout=60) for f in s.warm]
        assert len(s.warm) == 2 and len(set(pids)) == 2 and os.getpid() not in pids
    finally:
        s.close()
    assert s.client.status == "closed"


def test_interrupted_planning_closes_the_session(monkeypatch):
    """Ctrl-C while the driver plans (the workers warming up): the cluster started for the run is closed."""
    import synth.distributed.classify as C
    from synth.distributed import engine
    opened = []
    real = engine.open_session

    def spy(*a, **k):
        opened.append(real(*a, **k))
        return opened[-1]

    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(engine, "open_session", spy)
    monkeypatch.setattr(C, "plan", interrupted)                          # planning here
    monkeypatch.setattr(C.BackgroundPlan, "result", interrupted)        # waiting for the forked planner
    for fork in (False, True):
        monkeypatch.setattr(C, "can_fork_planner", lambda fork=fork: fork)
        with pytest.raises(KeyboardInterrupt):
            classify(3, 7, 1, workers=1)
        assert opened[-1].client.status == "closed" and opened[-1].cluster.status.name == "closed"
    assert len(opened) == 2


def test_split_grows_with_the_workers_only_past_balanced():
    import synth.distributed.split as sp
    assert all(sp.target_tasks(w) == sp.TARGET_TASKS for w in (None, 1, 2, sp.BALANCED_WORKERS))
    assert sp.target_tasks(sp.BALANCED_WORKERS + 1) == max(sp.TARGET_TASKS, sp.TARGET_PER_WORKER * (sp.BALANCED_WORKERS + 1))
    bits = [sp.choose_bits(4, 8, sp.target_tasks(w)) for w in (2, 6, 8, 12, 100)]
    assert bits == sorted(bits) and bits[0] < bits[-1] <= 35            # never past the 7-tendon bits


def test_cluster_size_sets_the_split_and_the_classes_do_not_change(cluster, monkeypatch):
    """With the per-worker target in force (BALANCED_WORKERS lowered), 2 workers get a finer split, same classes."""
    import synth.distributed.split as sp
    monkeypatch.setattr(sp, "BALANCED_WORKERS", 1)
    monkeypatch.setattr(sp, "TARGET_PER_WORKER", 40)
    s = classify(3, 8, 1, scheduler=cluster.scheduler_address)
    assert s.bits == sp.choose_bits(3, 8, 80) != sp.choose_bits(3, 8, sp.TARGET_TASKS)
    same(s.result, reference(3, 8, 1))


def test_background_plan_is_the_plan():
    """The plan a forked child computed (and sent through the pipe) is plan()'s; the child is collected.

    (Forked here even beside the idle threads an earlier test's cluster may leave: the child takes
    no lock of theirs; classify itself forks only when can_fork_planner() allows it.)"""
    from synth.distributed.split import BackgroundPlan
    b = BackgroundPlan(3, 8, 1, None, 60)
    pid = b.pid
    p = b.result()
    assert b.from_child and p == plan(3, 8, 1, None, 60)
    assert set(p.prefixes) <= set(candidate_prefixes(3, 8, p.bits)) and len(p.prefixes) <= p.candidates
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)                    # reaped: no zombie left behind


def test_background_plan_falls_back_to_planning_here(monkeypatch):
    """Another target, a child that dies, or a bad --split-bits: the plan (or the error) is plan()'s, made here."""
    import synth.distributed.split as sp
    from synth.distributed.split import BackgroundPlan
    b = BackgroundPlan(3, 8, 1, None, 60)
    p = b.result(target=90)                            # the cluster turned out to want more prefixes
    assert not b.from_child and p == plan(3, 8, 1, None, 90) and p.bits == sp.choose_bits(3, 8, 90)
    parent, real = os.getpid(), sp.plan

    def dies_in_the_child(*a):
        if os.getpid() != parent:
            os._exit(9)
        return real(*a)
    monkeypatch.setattr(sp, "plan", dies_in_the_child)
    b = BackgroundPlan(3, 7, 1, None, 60)
    assert b.result() == real(3, 7, 1, None, 60) and not b.from_child
    monkeypatch.setattr(sp, "plan", real)
    with pytest.raises(InputError) as here:
        plan(3, 8, 1, 10_000)
    with pytest.raises(InputError) as there:
        BackgroundPlan(3, 8, 1, 10_000, 60).result()
    assert str(there.value) == str(here.value)


def test_background_plan_interrupted_kills_the_child(monkeypatch):
    """Ctrl-C while the driver waits for the child's plan: the child is killed and collected at once."""
    import _thread
    import threading
    import time

    import synth.distributed.split as sp
    from synth.distributed.split import BackgroundPlan
    parent, real = os.getpid(), sp.plan

    def slow_in_the_child(*a):
        if os.getpid() != parent:
            time.sleep(60)
        return real(*a)
    monkeypatch.setattr(sp, "plan", slow_in_the_child)
    import signal
    # Python's own SIGINT handler, whatever an earlier test left installed (synth's soft Ctrl-C
    # handler turns a first interrupt into a flag, and the wait would then run to the child's end)
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        b = BackgroundPlan(3, 7, 1, None, 60)
        pid = b.pid
        timer = threading.Timer(0.5, _thread.interrupt_main)
        timer.start()
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            b.result()
    finally:
        signal.signal(signal.SIGINT, old)
    assert time.monotonic() - t0 < 30 and b.pid is None
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)


def test_no_fork_beside_foreign_threads():
    """A thread that is not synth's own (it may hold a lock the child needs): no background plan."""
    import threading

    from synth.distributed.split import can_fork_planner
    stop = threading.Event()
    t = threading.Thread(target=stop.wait, name="someone-else", daemon=True)
    t.start()
    try:
        assert not can_fork_planner()
    finally:
        stop.set()
        t.join()


def test_local_cluster_run_plans_in_a_child_and_finds_the_same_classes():
    """classify(workers=2) from a fresh (single-threaded) process: the plan comes from the forked child,
    the classes, orbit sizes and count are the in-process search's."""
    code = r"""
import json
import synth.distributed.split as sp
seen = []
real = sp.BackgroundPlan.result
def spy(self, *a, **k):
    p = real(self, *a, **k)
    seen.append(self.from_child)
    return p
sp.BackgroundPlan.result = spy
from synth.distributed.classify import classify
s = classify(3, 7, 1, workers=2)
r = s.result
print(json.dumps({"seen": seen, "count": r.count, "classes": r.classes, "complete": r.complete,
                  "sizes": r.orbit_sizes, "reps": [sorted((str(k), v) for k, v in p.items()) for p in r.representatives]}))
"""
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert out.returncode == 0, out.stderr[-2000:]
    j = json.loads(out.stdout.strip().splitlines()[-1])
    ref = reference(3, 7, 1)
    assert j["seen"] == [True]
    assert (j["count"], j["classes"], j["complete"], j["sizes"]) == (ref.count, ref.classes, True, ref.orbit_sizes)
    assert j["reps"] == [sorted([str(k), v] for k, v in p.items()) for p in ref.representatives]


def test_merge_helpers_match_the_one_at_a_time_versions():
    """parse_signs_many and key_sort against parse_signs and sorted(..., key=sort_key); bad text is refused alike."""
    from synth.distributed.classify import key_sort, sort_key
    from synth.distributed.split import parse_signs, parse_signs_many, signs_text
    G = symmetry_group(3, 7)
    rng = np.random.default_rng(5)
    X = np.where(rng.random((300, G.N)) < 0.5, 1, -1).astype(np.int8)
    X[7] = X[3]                                         # a repeat: the order stays stable
    texts = [signs_text(x) for x in X]
    assert (parse_signs_many(texts, G.N) == np.array([parse_signs(t, G.N) for t in texts])).all()
    assert parse_signs_many([], G.N).shape == (0, G.N)
    assert key_sort(G, X).tolist() == sorted(range(len(X)), key=lambda i: sort_key(G, X[i]))
    for bad in (texts[0][:-1], texts[0][:-1] + "x", texts[0][:-1] + "é"):
        with pytest.raises(ValueError) as one:
            parse_signs(bad, G.N)
        with pytest.raises(ValueError) as many:
            parse_signs_many(texts[:2] + [bad], G.N)
        assert str(many.value) == str(one.value)


def _note_where(path):
    """Warm-up stand-in: append (process id, thread name) to ``path``."""
    import threading
    with open(path, "a") as f:
        f.write(f"{os.getpid()} {threading.current_thread().name}\n")


def test_forked_workers_warm_up_as_they_start(tmp_path):
    """A local cluster's forked workers run the warm-up while they start (the Dask preload, on their
    main thread, before the cluster is up), and the pinned warm-up call once more as a task."""
    from synth.distributed import engine
    if not (engine.FORK_WORKERS and sys.platform.startswith("linux")):
        pytest.skip("workers are forked only on Linux")
    path = tmp_path / "warm.txt"
    s = engine.open_session(2, None, warm=(_note_where, (str(path),)))
    try:
        at_start = [line.split(" ", 1) for line in path.read_text().splitlines()]
        workers = {int(pid) for pid, _ in at_start}
        assert len(workers) == 2 and os.getpid() not in workers
        assert all(name == "MainThread" for _, name in at_start)           # not a task: the preload
        for f in s.warm:
            f.result(timeout=60)
        later = [line.split(" ", 1) for line in path.read_text().splitlines()]
        assert {int(pid) for pid, name in later if name != "MainThread"} == workers   # and the pinned call
    finally:
        s.close()
    assert engine._FORK_WARM is None              # a worker forked later (restarted) is not sent it
