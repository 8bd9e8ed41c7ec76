"""Pattern search: counts against brute force, backends against each other, symmetry reduction."""
from functools import lru_cache
from itertools import combinations, permutations
from math import factorial

import numpy as np
import pytest

from synth.criteria.generate import (
    paper_criterion_holds,
    paper_formula,
    paper_formula_numpy,
    paper_variables,
)
from synth.criteria.named import NAMED_PATTERNS, PAPER_DROPPED_3_7
from synth.errors import InputError
from synth.search.enumerate import compare_with_paper, enumerate_patterns
from synth.settings import SearchSettings
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.combinatorics import minor_index
from synth.signs.minors import float_minors
from synth.signs.symmetry import act, symmetry_group


def all_signs(k):
    return (1 - 2 * ((np.arange(2 ** k)[:, None] >> np.arange(k)[None, :]) & 1)).astype(np.int8)


def as_set(patterns, variables):
    return {tuple(p[v] for v in variables) for p in patterns}


# ------------------------------------------------------------------ independent exact brute force

@lru_cache(maxsize=None)
def brute_chirotopes(n, m):
    """All uniform chirotopes by the definition: three-term GP written out here, vectorised."""
    mi = minor_index(n, m)
    pos = {tuple(S): i for i, S in enumerate(mi.sets.tolist())}
    X = all_signs(mi.size)

    def col(seq):  # (sign, position) of χ(ordered seq)
        s = 1
        for i in range(len(seq)):
            for j in range(i + 1, len(seq)):
                s = -s if seq[i] > seq[j] else s
        return s, pos[tuple(sorted(seq))]

    ok = np.ones(len(X), dtype=bool)
    for A in combinations(range(m), n - 2):
        rest = [e for e in range(m) if e not in A]
        for a, b, c, d in combinations(rest, 4):
            ts = []
            for coef, p, q in ((1, (a, b), (c, d)), (-1, (a, c), (b, d)), (1, (a, d), (b, c))):
                s1, i1 = col(A + p)
                s2, i2 = col(A + q)
                ts.append(coef * s1 * s2 * X[:, i1] * X[:, i2])
            T = np.stack(ts, axis=1)
            ok &= (T > 0).any(axis=1) & (T < 0).any(axis=1)
    return X[ok]


@lru_cache(maxsize=None)
def brute_exact(n, m, f):
    C = brute_chirotopes(n, m)
    return C[[fault_tolerance_from_signs(x, n, m) >= f for x in C]]


@pytest.mark.parametrize("n,m,f", [(2, 5, 1), (2, 6, 1), (3, 6, 1), (3, 6, 0)])
@pytest.mark.parametrize("backend", ["sat", "z3"])
def test_exact_counts_equal_brute_force(n, m, f, backend):
    truth = brute_exact(n, m, f)
    r = enumerate_patterns(n, m, f, criterion="exact", backend=backend)
    assert r.complete and r.count == len(truth)
    listed, want = as_set(r.patterns, r.variables), {tuple(x.tolist()) for x in truth}
    cap = SearchSettings().pattern_list_cap
    assert len(listed) == min(r.count, cap)
    assert listed <= want and (r.count > cap or listed == want)
    # classes: orbits of the brute-force set under S_m × {±1}, computed here from the reference action
    seen, classes = set(), 0
    for x in truth:
        t = tuple(x.tolist())
        if t in seen:
            continue
        classes += 1
        for p in permutations(range(m)):
            y = act(n, m, p, x)
            seen.add(tuple(y.tolist()))
            seen.add(tuple((-y).tolist()))
    assert r.classes == classes == len(r.representatives)
    assert sum(r.orbit_sizes) == r.count


@pytest.mark.parametrize("n,m,f", [(2, 6, 1), (3, 6, 1), (4, 7, 1), (2, 7, 2), (3, 7, 2)])
def test_backends_and_methods_agree(n, m, f):
    runs = [enumerate_patterns(n, m, f, criterion="exact", backend=b, method=k)
            for b in ("sat", "z3") for k in ("plain", "orbits")]
    assert all(r.complete for r in runs)
    assert len({r.count for r in runs}) == 1 and len({r.classes for r in runs}) == 1
    reps = [as_set(r.representatives, r.variables) for r in runs]
    assert reps[1] == reps[3]                  # orbit method: canonical forms, backend-independent
    assert as_set(runs[0].patterns, runs[0].variables) == as_set(runs[2].patterns, runs[2].variables)


def test_exact_3_7_orbits_backends_agree_and_patterns_are_fault_tolerant_chirotopes():
    a = enumerate_patterns(3, 7, 1, criterion="exact", backend="sat")
    b = enumerate_patterns(3, 7, 1, criterion="exact", backend="z3")
    assert a.complete and b.complete and (a.count, a.classes) == (b.count, b.classes)
    assert as_set(a.representatives, a.variables) == as_set(b.representatives, b.variables)
    G = symmetry_group(3, 7)
    total = 0
    for rep in a.representatives:
        x = np.array([rep[v] for v in a.variables], dtype=np.int8)
        orb = G.orbit(x)
        total += len(orb)
        assert fault_tolerance_from_signs(x, 3, 7) >= 1
    assert total == a.count
    for p in a.patterns[:2000]:
        x = np.array([p[v] for v in a.variables], dtype=np.int8)
        assert fault_tolerance_from_signs(x, 3, 7) >= 1


# ------------------------------------------------------------------ the paper's criterion

@lru_cache(maxsize=None)
def brute_paper(n, m):
    V = paper_variables(n, m)
    X = all_signs(len(V))
    full = minor_index(n, m)
    ok = []
    for x in X:     # the core evaluator, on every sign vector (other minors irrelevant: set to +1)
        d = {tuple(S): 1 for S in full.sets.tolist()}
        d.update(zip(V, x.tolist()))
        ok.append(paper_criterion_holds(d, n, m))
    return frozenset(tuple(x.tolist()) for x, o in zip(X, ok) if o)


@pytest.mark.parametrize("n,m", [(2, 5), (2, 6), (3, 6)])
@pytest.mark.parametrize("backend", ["sat", "z3"])
def test_paper_counts_equal_brute_force(n, m, backend):
    V = paper_variables(n, m)
    truth = brute_paper(n, m)
    r = enumerate_patterns(n, m, criterion="paper", backend=backend)
    assert r.complete and r.variables == V
    assert as_set(r.patterns, V) == truth and r.count == len(truth)
    assert sum(r.orbit_sizes) == r.count


def test_reproduces_paper_2_5():
    r = enumerate_patterns(2, 5, criterion="paper")
    want = set()
    for name in ("(10)", "(11)"):
        pat = NAMED_PATTERNS[name][2]
        assert set(pat) == set(r.variables)
        want |= {tuple(s * pat[v] for v in r.variables) for s in (1, -1)}
    assert as_set(r.patterns, r.variables) == want


@pytest.mark.parametrize("backend", ["sat", "z3"])
def test_reproduces_paper_3_7_with_dropped_minors(backend):
    r = enumerate_patterns(3, 7, criterion="paper", drop=",".join(PAPER_DROPPED_3_7), backend=backend)
    want = set()
    for name in ("(17)", "(18)"):
        pat = NAMED_PATTERNS[name][2]
        assert set(pat) == set(r.variables)
        want |= {tuple(s * pat[v] for v in r.variables) for s in (1, -1)}
    assert r.complete and as_set(r.patterns, r.variables) == want


def test_paper_3_7_all_22_minors_equals_numpy_brute_force():
    V = paper_variables(3, 7)
    X = all_signs(len(V))
    ok = paper_formula_numpy(paper_formula(3, 7), V, X)
    r = enumerate_patterns(3, 7, criterion="paper")
    assert r.complete and r.count == int(ok.sum())
    assert as_set(r.patterns, V) == {tuple(x.tolist()) for x in X[ok]}


@pytest.mark.parametrize("n,m,f", [(2, 5, 1), (2, 6, 1), (3, 6, 1), (3, 7, 1)])
def test_paper_criterion_is_sound_on_chirotopes(n, m, f):
    c = compare_with_paper(n, m, f)
    assert c.paper_chirotope_not_tolerant is False      # z3: no chirotope passes the paper test and fails
    assert 0 <= c.paper_count <= c.exact_count and c.exact_only == c.exact_count - c.paper_count


def test_paper_criterion_on_all_chirotopes_brute_force():
    """(2, 5), (2, 6): every uniform chirotope accepted by the paper's criterion is 1-fault tolerant,
    and compare_with_paper's count is the brute-force count."""
    for n, m in [(2, 5), (2, 6)]:
        C = brute_chirotopes(n, m)
        sets = [tuple(S) for S in minor_index(n, m).sets.tolist()]
        acc = paper_formula_numpy(paper_formula(n, m), sets, C)
        assert all(fault_tolerance_from_signs(x, n, m) >= 1 for x in C[acc])
        assert compare_with_paper(n, m, 1).paper_count == int(acc.sum())


# ------------------------------------------------------------------ symmetry

def test_group_action_is_relabelling_of_real_matrices():
    rng = np.random.default_rng(2)
    for n, m in [(2, 5), (3, 6), (4, 7)]:
        G = symmetry_group(n, m)
        mi = minor_index(n, m)
        B = rng.normal(size=(n, m))
        x = np.sign(float_minors(B, mi.sets)).astype(np.int8)
        Y = G.images(x)
        for k in rng.integers(0, len(G.perms), 10).tolist():
            p = G.perms[k].astype(int)
            B2 = np.empty_like(B)
            B2[:, p] = B
            assert (np.sign(float_minors(B2, mi.sets)) == Y[k]).all()
        B3 = B.copy()
        B3[0] *= -1
        assert (np.sign(float_minors(B3, mi.sets)) == -x).all()


# ------------------------------------------------------------------ limits and errors

def test_limit_and_time_limit_return_partial_results():
    r = enumerate_patterns(2, 6, 1, criterion="exact", method="plain", limit=5)
    assert r.count == 5 and len(r.patterns) == 5 and not r.complete
    r = enumerate_patterns(3, 7, 1, criterion="paper", limit=10)
    assert r.count == 10 and not r.complete and r.stopped_by == "limit"
    r = enumerate_patterns(3, 7, 1, criterion="exact", limit=1)
    assert not r.complete and r.classes == 1 and len(r.patterns) == 1
    full = enumerate_patterns(2, 6, 1, criterion="exact", method="plain")
    r = enumerate_patterns(2, 6, 1, criterion="exact", method="plain", time_limit=1e-3)
    assert r.complete == (r.count == full.count)
    assert r.count <= full.count


def test_tiny_time_limit_returns_what_was_found():
    """A limit far below the run's length: complete is False and what was found is consistent."""
    from synth.signs.symmetry import symmetry_group
    symmetry_group.cache_clear()
    r = enumerate_patterns(3, 8, 1, criterion="exact", backend="sat", method="orbits", time_limit=0.05)
    assert not r.complete and r.stopped_by == "time"
    assert r.classes == len(r.representatives) == len(r.orbit_sizes) and sum(r.orbit_sizes) == r.count
    for rep in r.representatives:
        x = np.array([rep[v] for v in r.variables], dtype=np.int8)
        assert fault_tolerance_from_signs(x, 3, 8) >= 1
    # the group tables built for it are small: nothing of size 8! (the old tables were 8!·C(8,3))
    G = symmetry_group(3, 8)
    assert "perms" not in G.__dict__
    assert max(a.size for a in vars(G).values() if isinstance(a, np.ndarray)) < factorial(8)
    j = r.to_json()
    assert j["complete"] is False and j["count"] == r.count


def test_to_json_keys():
    j = enumerate_patterns(2, 5, criterion="paper").to_json()
    for k in ("criterion", "dof", "tendons", "faults", "variables", "count", "classes", "complete",
              "patterns", "representatives"):
        assert k in j
    assert j["variables"][0] == "12" and set(j["patterns"][0]) == set(j["variables"])
    assert all(v in (1, -1) for p in j["patterns"] for v in p.values())


@pytest.mark.parametrize("kw,word", [
    (dict(n=3, m=2), "m"),
    (dict(n=2, m=5, faults=3), "faults"),
    (dict(n=3, m=7, drop="128"), "drop"),
    (dict(n=3, m=7, drop="12"), "drop"),
    (dict(n=3, m=7, drop="567"), "drop"),
    (dict(n=3, m=7, drop="127", criterion="exact"), "drop"),
    (dict(n=2, m=5, criterion="nope"), "criterion"),
    (dict(n=2, m=5, backend="nope"), "backend"),
    (dict(n=2, m=5, limit=-1), "limit"),
])
def test_bad_input_names_the_parameter(kw, word):
    """Library errors name the parameter (first, and in ``params``); the CLI shows its flag instead."""
    from synth.cli.common import FLAGS, flag_message

    n, m = kw.pop("n"), kw.pop("m")
    with pytest.raises(InputError, match=f"^{word}:") as e:
        enumerate_patterns(n, m, **kw)
    assert word in e.value.params
    assert flag_message(e.value).startswith(FLAGS[word] + ":")


def test_cli_patterns(capsys):
    from synth.cli.main import main
    assert main(["patterns", "--dof", "2", "--tendons", "5", "--json"]) == 0
    import json
    j = json.loads(capsys.readouterr().out)
    assert j["count"] == len(j["patterns"]) and j["complete"]
    assert main(["patterns", "--dof", "3", "--tendons", "2"]) == 2
    assert "--tendons" in capsys.readouterr().err
    assert main(["patterns", "--dof", "2", "--tendons", "5", "--print-criterion"]) == 0
    out = capsys.readouterr().out
    assert "D23 × D34 > 0" in out and out.index("patterns") > out.index("broken")


@pytest.mark.parametrize("n,m,f", [(2, 6, 1), (3, 6, 1), (4, 7, 1), (2, 7, 2), (3, 7, 1)])
def test_every_representative_realised_is_verified(n, m, f):
    """Realise each class representative; every matrix found has exactly the pattern's signs and the
    pattern's fault tolerance by the independent checker (unrealised ones are only counted)."""
    from synth.realise import realise
    from synth.verify.checks import verify_fault_tolerance, verify_signs
    r = enumerate_patterns(n, m, f, criterion="exact")
    realised = 0
    for rep in r.representatives:
        z = realise(rep, n, m, faults=f, objective="margin", starts=4, seed=1)
        if not z.ok:
            continue
        realised += 1
        B = [list(row) for row in z.matrix]
        assert verify_signs(B, rep).ok
        x = np.array([rep[v] for v in r.variables], dtype=np.int8)
        level = fault_tolerance_from_signs(x, n, m)
        assert level >= f and verify_fault_tolerance(B, level).ok
    assert realised >= 1


def test_keep_bounds_the_listed_patterns_not_the_count():
    full = enumerate_patterns(2, 6, 1, criterion="exact")
    none = enumerate_patterns(2, 6, 1, criterion="exact", keep=0)
    few = enumerate_patterns(2, 6, 1, criterion="exact", keep=5)
    assert none.patterns == [] and none.complete and none.count == full.count == 960
    assert none.representatives == full.representatives
    assert len(few.patterns) == 5 and all(p in full.patterns for p in few.patterns)
    with pytest.raises(InputError):
        enumerate_patterns(2, 6, 1, criterion="exact", keep=-1)
