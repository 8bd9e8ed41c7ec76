"""The pruned orbit search of synth.symmetry against a whole-group scan with the reference action ``act``."""
from itertools import permutations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.signs.combinatorics import colex_rank, minor_index
from synth.signs.minors import float_minors
from synth.signs.symmetry import act, lex_leader_elements, symmetry_group


def kernel_available():
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def reference(n, m, x):
    """(canonical, stabiliser order, lex-leader members) by scanning every renumbering with ``act``.

    Images of images come from composition, g·(π·x) = (g∘π)·x (checked on samples with ``act``
    itself), so each renumbering's image is computed once.
    """
    mi = minor_index(n, m)
    order = np.argsort(colex_rank(mi.sets, m), kind="stable")
    key = lambda z: tuple((z[order] < 0).tolist())  # noqa: E731  (colex key)
    taus = [tuple(int(v) for v in g) for g in lex_leader_elements(m)]
    assert len(taus) >= m * (m - 1) // 2          # at least every transposition (a b)
    perms = list(permutations(range(m)))
    at = {p: i for i, p in enumerate(perms)}
    im = [act(n, m, p, x) for p in perms]
    kp = [key(y) for y in im]
    kn = [key(-y) for y in im]
    rng = np.random.default_rng(len(perms))
    for _ in range(3):                              # the left action the composition relies on
        p, t = perms[rng.integers(len(perms))], taus[rng.integers(len(taus))]
        assert (act(n, m, t, im[at[p]]) == im[at[tuple(t[j] for j in p)]]).all()
    stab = sum(int((y == x).all()) + int((y == -x).all()) for y in im)
    imgs, members = {}, set()
    for i, p in enumerate(perms):
        z, kz = (im[i], kp[i]) if im[i][0] > 0 else (-im[i], kn[i])
        imgs[z.tobytes()] = z
        # key(z) ≤ key(τz) and key(z) ≤ key(−τz) for every lex-leader element τ
        if all(kz <= min(kp[q], kn[q]) for q in (at[tuple(t[j] for j in p)] for t in taus)):
            members.add(z.tobytes())
    canon = min(imgs.values(), key=key)
    orbit = set(imgs) | {(-z).tobytes() for z in imgs.values()}
    return canon, stab, members, orbit


def check(n, m, x):
    G = symmetry_group(n, m)
    canon, stab, members, orbit = reference(n, m, x)
    paths = [G.analyse(x), G.analyse_numpy(x), G.analyse_table(x)]
    if kernel_available():
        paths.append(G.analyse_compiled(x))
    for c, s, mem in paths:
        assert (c == canon).all()
        assert s == stab
        assert len(mem) == len(members) and {z.tobytes() for z in mem} == members
    for c, s, _ in (G.analyse_numpy(x, members=False), G.analyse_table(x, members=False)):
        assert (c == canon).all() and s == stab
    assert (G.canonical(x) == canon).all()
    assert 2 * len(orbit) // 2 == len(orbit) and G.order // stab == len(orbit)
    assert {z.tobytes() for z in G.orbit(x)} == orbit


SIZES = [(1, 3), (1, 4), (2, 3), (2, 4), (2, 5), (3, 4), (3, 5), (2, 6), (3, 6), (4, 6), (5, 6), (4, 4)]


@pytest.mark.parametrize("n,m", SIZES)
def test_random_sign_vectors_and_realisable_ones(n, m):
    rng = np.random.default_rng(n * 10 + m)
    mi = minor_index(n, m)
    for trial in range(4):
        if trial % 2:
            x = rng.choice([-1, 1], size=mi.size).astype(np.int8)
        else:
            x = np.sign(float_minors(rng.normal(size=(n, m)), mi.sets)).astype(np.int8)
        check(n, m, x)


def test_symmetric_patterns_have_large_stabilisers():
    # the regular polygon: dihedral symmetry (order 2m, with the global sign)
    for m in (5, 7):                 # odd: no two vectors antiparallel
        ang = 2 * np.pi * np.arange(m) / m
        B = np.vstack([np.cos(ang), np.sin(ang)])
        x = np.sign(float_minors(B, minor_index(2, m).sets)).astype(np.int8)
        check(2, m, x)
        assert symmetry_group(2, m).analyse(x)[1] == 2 * m
    # n = m: one minor, π·x = sign(π)·x, so (π, s) fixes x iff s = sign(π): half the group
    check(4, 4, np.ones(1, dtype=np.int8))
    assert symmetry_group(4, 4).analyse(np.ones(1, dtype=np.int8))[1] == 24


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2 ** 35 - 1))
def test_hypothesis_3_7_sign_vectors(seed):
    """(3, 7): 35 minors, 5040 renumberings; any sign vector (chirotope or not)."""
    x = np.where((seed >> np.arange(35)) & 1, -1, 1).astype(np.int8)
    check(3, 7, x)


@settings(max_examples=4, deadline=None)
@given(st.integers(0, 2 ** 32 - 1))
def test_hypothesis_realisable_4_7(seed):
    B = np.random.default_rng(seed).normal(size=(4, 7))
    x = np.sign(float_minors(B, minor_index(4, 7).sets)).astype(np.int8)
    check(4, 7, x)


def test_images_follow_perms():
    G = symmetry_group(3, 6)
    x = np.sign(float_minors(np.random.default_rng(5).normal(size=(3, 6)), minor_index(3, 6).sets)).astype(np.int8)
    Y = G.images(x)
    assert len(Y) == len(G.perms) == 720
    for k in (0, 1, 77, 719):
        assert (Y[k] == act(3, 6, G.perms[k].tolist(), x)).all()
    assert len(G.orbit(x, limit=3)) == 3 and (G.orbit(x, limit=3)[0] == x).all()


def test_key_order_is_colex():
    G = symmetry_group(3, 5)
    mi = minor_index(3, 5)
    assert ["".join(str(i + 1) for i in mi.sets[p]) for p in G.key_order[:5]] == ["123", "124", "134", "234", "125"]
