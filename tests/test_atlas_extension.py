"""Reorientation classes by single-element extension; the atlas deciding classes as they stream."""
from itertools import permutations, product

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.atlas import build_atlas, decide
from synth.atlas.atlas import ClassDecider
from synth.atlas.extension import (
    canonical_form_numpy,
    canonical_forms,
    element_colours,
    extension_classes,
    extensions,
)
from synth.atlas.reorientation import reorientation_classes, reorientation_key
from synth.errors import InputError
from synth.search.enumerate import enumerate_patterns
from synth.signs.chirotope import is_uniform_chirotope
from synth.signs.combinatorics import minor_index
from synth.signs.symmetry import act
from synth.verify.checks import exact_minor_signs


def signs_of_matrix(B):
    d = exact_minor_signs(np.asarray(B).tolist())
    return np.array([d[tuple(S)] for S in minor_index(len(B), len(B[0])).sets.tolist()], dtype=np.int8)


def random_chirotope(rng, n, m):
    while True:
        B = rng.integers(-9, 10, size=(n, m))
        x = signs_of_matrix(B)
        if (x != 0).all():
            return x


def relabel_reorient(x, n, m, perm, r, s):
    """An element of the group, applied independently of synth.atlas: relabel (synth.signs.symmetry.act),
    then negate the elements with r_e = −1, then the global sign s."""
    y = act(n, m, perm, np.asarray(x, dtype=np.int8))
    sets = minor_index(n, m).sets
    return (s * np.prod(np.asarray(r)[sets], axis=1) * y).astype(np.int8)


# ------------------------------------------------------------------ counts
@pytest.mark.parametrize("n, m, classes", [(2, 5, 1), (3, 5, 1), (3, 6, 4), (3, 7, 11), (4, 6, 1), (4, 7, 11),
                                           (5, 7, 1), (3, 8, 135)])
def test_extension_class_counts(n, m, classes):
    # literature: simple arrangements of 6, 7, 8 pseudolines: 4, 11, 135; rank 4 on 7 is dual to
    # rank 3 on 7; rank 2 (and corank 1, 2) have a single class
    ec = extension_classes(n, m)
    assert ec.complete and len(ec.representatives) == classes
    assert len({x.tobytes() for x in ec.representatives}) == classes
    for x in ec.representatives:
        assert is_uniform_chirotope(x, n, m)


@pytest.mark.parametrize("n, m", [(3, 6), (3, 7), (4, 7)])
def test_extension_classes_are_the_sat_enumerations_classes(n, m):
    # an independent method (synth.atlas.reorientation: SAT over acyclic members with lex-leader
    # constraints and orbit analysis) must give the same classes, key for key
    ec = extension_classes(n, m)
    rc = reorientation_classes(n, m)
    assert {reorientation_key(x, n, m) for x in ec.representatives} == \
        {reorientation_key(x, n, m) for x in rc.representatives}


@pytest.mark.parametrize("n, m", [(2, 4), (3, 4), (3, 5), (2, 6), (4, 5)])
def test_extensions_are_every_uniform_chirotope_restricting_to_the_base(n, m):
    # brute force over all sign vectors of the new minors: those satisfying every three-term GP
    # relation with the first new minor positive must be exactly what the solver enumerates
    rng = np.random.default_rng(n * 10 + m)
    x = random_chirotope(rng, n, m)
    got, complete = extensions(x, n, m)
    assert complete
    mi0, mi1 = minor_index(n, m), minor_index(n, m + 1)
    old = [mi1.position(tuple(S)) for S in mi0.sets.tolist()]
    new = [p for p in range(mi1.size) if p not in old]
    first = mi1.position(tuple(range(n - 1)) + (m,))
    want = set()
    for signs in product((1, -1), repeat=len(new)):
        z = np.empty(mi1.size, dtype=np.int8)
        z[old] = x
        z[new] = signs
        if z[first] > 0 and is_uniform_chirotope(z, n, m + 1):
            want.add(z.tobytes())
    assert {z.tobytes() for z in got} == want
    if n == 2:
        assert len(want) == m        # a new vector in one of the 2m arcs, its orientation fixed


# ------------------------------------------------------------------ canonical form
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(size=st.sampled_from([(3, 6), (3, 7), (4, 7), (2, 6), (3, 8)]), seed=st.integers(0, 10 ** 6))
def test_canonical_form_is_constant_on_the_class(size, seed):
    n, m = size
    rng = np.random.default_rng(seed)
    x = random_chirotope(rng, n, m)
    y = relabel_reorient(x, n, m, rng.permutation(m), rng.choice([-1, 1], size=m), int(rng.choice([-1, 1])))
    cx, cy = canonical_forms(np.array([x, y]), n, m)
    assert (cx == cy).all()
    # the canonical form is itself in the class: same reorientation key (independent canonical form)
    assert reorientation_key(cx, n, m) == reorientation_key(x, n, m)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(size=st.sampled_from([(3, 6), (2, 5), (4, 6), (3, 7)]), seed=st.integers(0, 10 ** 6))
def test_compiled_scan_of_all_relabellings_equals_numpy_brute_force(size, seed):
    n, m = size
    x = random_chirotope(np.random.default_rng(seed), n, m)
    assert (canonical_forms(x, n, m, refine=False)[0] == canonical_form_numpy(x, n, m)).all()


def test_canonical_forms_separate_classes():
    # two sign vectors from different reorientation classes (independent keys differ) never share a form
    rc = reorientation_classes(3, 7)
    C = canonical_forms(np.array(rc.representatives), 3, 7)
    assert len({c.tobytes() for c in C}) == len(rc.representatives) == 11


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(size=st.sampled_from([(3, 6), (3, 7), (4, 7)]), seed=st.integers(0, 10 ** 6))
def test_element_colours_are_carried_along_by_relabelling_and_ignore_reorientation(size, seed):
    n, m = size
    rng = np.random.default_rng(seed)
    x = random_chirotope(rng, n, m)
    perm = rng.permutation(m)
    y = relabel_reorient(x, n, m, perm, rng.choice([-1, 1], size=m), -1)
    cx, cy = element_colours(x, n, m), element_colours(y, n, m)
    # act(perm) sends element e to position perm[e]... or its inverse: one of the two must match
    inv = np.argsort(perm)
    assert (cy[perm] == cx).all() or (cy[inv] == cx).all()


def test_canonical_forms_guards():
    with pytest.raises(InputError):
        canonical_forms(np.ones(10, dtype=np.int8), 3, 10)
    with pytest.raises(InputError):
        extension_classes(3, 10)
    with pytest.raises(InputError):
        extension_classes(4, 3)
    ec = extension_classes(3, 8, time_limit=1e-6)
    assert not ec.complete and ec.representatives == []


def test_relabel_reorient_helper_is_a_group_action():
    # the test's own group element agrees with permuting and negating the columns of a matrix
    rng = np.random.default_rng(1)
    B = rng.integers(-9, 10, size=(3, 6))
    for perm in list(permutations(range(6)))[::97][:5]:
        perm = np.array(perm)
        r = rng.choice([-1, 1], size=6)
        x = signs_of_matrix(B)
        y = relabel_reorient(x, 3, 6, perm, r, 1)
        ys = [signs_of_matrix((B * r[None, :])[:, np.argsort(perm)]), signs_of_matrix((B * r[None, :])[:, perm]),
              signs_of_matrix(B[:, np.argsort(perm)] * r[None, :]), signs_of_matrix(B[:, perm] * r[None, :])]
        assert any((y == z).all() for z in ys)


@pytest.mark.slow
def test_rank_4_on_8_has_2628_classes_24_not_realisable():
    # covered by benchmarks/bench_atlas.py (the reorientation table); about two minutes alone
    ec = extension_classes(4, 8)
    assert ec.complete and len(ec.representatives) == 2628
    status = [decide(x, 4, 8).status for x in ec.representatives]
    assert status.count("certificate") == 24 and status.count("undecided") == 0


# ------------------------------------------------------------------ streaming atlas
def test_on_class_sees_every_class_as_it_is_found():
    seen = []
    ps = enumerate_patterns(3, 7, 1, criterion="exact", keep=0,
                            on_class=lambda rep, size, deadline: seen.append((rep.copy(), size, deadline)))
    assert len(seen) == ps.classes == 30
    for (rep, size, deadline), want, wsize in zip(seen, ps.representatives, ps.orbit_sizes):
        assert deadline is None and size == wsize
        assert [want[tuple(S)] for S in minor_index(3, 7).sets.tolist()] == rep.tolist()


def test_streamed_atlas_decides_classes_before_the_classification_ends():
    # (3,8,1) classifies 2,958 classes in several seconds: with 2 s, the classification is cut short,
    # yet every class reached is decided except at most the one the deadline interrupted
    a = build_atlas(3, 8, 1, time_limit=2.0)
    assert not a.classification_complete and not a.complete
    assert a.classes == len(a.entries)
    assert a.realisable_classes + a.nonrealisable_classes >= a.classes - 1
    j = a.to_json()
    assert j["atlas_classification_complete"] is False and j["atlas_complete"] is False
    assert j["atlas_classes_reached"] == a.classes


def test_a_class_arriving_after_the_deadline_is_undecided_not_counted():
    import time
    ps = enumerate_patterns(3, 6, 1, criterion="exact", keep=0)
    cd = ClassDecider(3, 6, 1, deadline=time.monotonic() - 1)
    for rep, size in zip(ps.representatives, ps.orbit_sizes):
        cd(rep, size)
    a = cd.finish(ps, time.monotonic())
    assert a.undecided_classes == a.classes == 1 and a.stopped_by == "time" and not a.complete
    assert a.entries[0].decision.message.startswith("not tried")


def test_canonical_forms_and_extensions_honour_a_past_deadline():
    import time
    x = random_chirotope(np.random.default_rng(0), 3, 6)
    assert canonical_forms(np.array([x]), 3, 6, deadline=time.monotonic() - 1) is None
    got, complete = extensions(x, 3, 6, deadline=time.monotonic() - 1)
    assert got == [] and not complete


def test_pattern_certificate_refuses_an_undecided_pattern(monkeypatch, tmp_path):
    from synth.atlas import atlas as A
    from synth.atlas.decide import Decision
    monkeypatch.setattr(A, "decide", lambda x, n, m, **kw: Decision("undecided", n, m, message="stub"))
    x = signs_of_matrix([[10, 10, 15, -14, -20], [-10, 10, 10, -10, -10]])    # the paper's Fig. 2
    with pytest.raises(InputError, match="undecided"):
        A.pattern_certificate(x, 2, 5, path=tmp_path / "u.json")
    assert not (tmp_path / "u.json").exists()


def test_after_an_interrupt_no_more_classes_are_decided():
    import time

    from synth.search.backends import interrupt_searches, reset_interrupt
    ps = enumerate_patterns(3, 6, 1, criterion="exact", keep=0)
    cd = ClassDecider(3, 6, 1)
    try:
        interrupt_searches()
        cd(ps.representatives[0], ps.orbit_sizes[0])
    finally:
        reset_interrupt()
    a = cd.finish(ps, time.monotonic())
    assert a.undecided_classes == 1 and a.cut_by_time == 1
    assert "interrupted" in a.entries[0].decision.message
