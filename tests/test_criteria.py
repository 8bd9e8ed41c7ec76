"""Generated criteria: the paper's (9) and (16), the "disregard" reading, the exact criterion.

The printed criteria below are the paper's text (Sheu & Lee, (9) and (16)), only
de-LaTeXed; DESIGN.md names their two transcription errors, which the tests
locate instead of assuming.
"""
import re
from itertools import combinations, product

import numpy as np
import pytest

from synth.criteria.exact import exact_criterion_holds
from synth.criteria.generate import (
    format_paper_criterion,
    paper_criterion_holds,
    paper_formula,
    paper_formula_holds,
    paper_formula_numpy,
    paper_variables,
    restrict_paper_formula,
)
from synth.criteria.named import NAMED_PATTERNS, PAPER_DROPPED_3_7
from synth.signs.chirotope import (
    fault_tolerance_from_signs,
    gp_relations,
    hyperplane_sides,
    is_uniform_chirotope,
)
from synth.signs.combinatorics import minor_index, parse_label
from synth.signs.minors import float_minors

PRINTED_9 = (
    '{(D34 × D23 > 0 and D24 × D23 < 0) or (D35 × D23 > 0 and D25 × D23 < 0)}, \\text{and } {(D34 × D13 > '
    '0 and D14 × D23 < 0) or (D35 × D13 > 0 and D15 × D13 < 0)}, and $[(D24 × D12 > 0 and D14 × D12 < 0) '
    'or (D25 × D12 > 0 and D15 × D12 < 0)]$, and $[(D23 × D12 > 0 and D13 × D12 < 0) or (D25 × D12 > 0 '
    'and D15 × D12 < 0)]$, and $[(D23 × D12 > 0 and D13 × D12 < 0) or (D24 × D12 > 0 and D14 × D12 < '
    '0)]}$ (9)'
)

PRINTED_16 = (
    '{(D234 × D345 < 0 and D234 × D245 > 0 and D234 × D235 < 0) or (D234 × D346 < 0 and D234 × D246 > 0 '
    'and D234 × D236 < 0) or (D234 × D347 < 0 and D234 × D247 > 0 and D234 × D237 < 0)} and [(D134 × D345'
    ' < 0 and D134 × D145 > 0 and D134 × D135 < 0) or (D134 × D346 < 0 and D134 × D146 > 0 and D134 × '
    'D136 < 0) or (D134 × D347 < 0 and D134 × D147 > 0 and D134 × D137 < 0)} and [(D124 × D245 < 0 and '
    'D124 × D145 > 0 and D124 × D125 < 0) or (D124 × D246 < 0 and D124 × D146 > 0 and D124 × D126 < 0) or'
    ' (D124 × D247 < 0 and D124 × D147 > 0 and D124 × D127 < 0)} and [(D123 × D235 < 0 and D123 × D135 > '
    '0 and D123 × D125 < 0) or (D123 × D236 < 0 and D123 × D136 > 0 and D123 × D126 < 0) or (D123 × D237 '
    '< 0 and D123 × D137 > 0 and D123 × D127 < 0)} and [(D123 × D234 < 0 and D123 × D134 > 0 and D123 × '
    'D124 < 0) or (D123 × D235 < 0 and D123 × D135 > 0 and D123 × D125 < 0) or (D123 × D237 < 0 and D123 '
    '× D137 > 0 and D123 × D127 < 0)} and [(D123 × D234 < 0 and D123 × D134 > 0 and D123 × D124 < 0) or '
    '(D123 × D235 < 0 and D123 × D135 > 0 and D123 × D125 < 0) or (D123 × D236 < 0 and D123 × D136 > 0 '
    'and D123 × D126 < 0)}]'
)


def parse_printed(text: str, m: int):
    """Printed criterion → list of failure clauses, each a set of columns (frozensets of literals).

    A literal "Dab × Dcd > 0" becomes (frozenset{S, T}, ±1); parenthesised groups joined by "or"
    belong to one failure, a connector containing "and" starts the next failure.
    """
    groups = [g for g in re.finditer(r"\(([^()]*)\)", text) if "×" in g.group(1)]   # not "(9)"
    clauses, cur = [], []
    for i, g in enumerate(groups):
        if i and "and" in text[groups[i - 1].end():g.start()]:
            clauses.append(frozenset(cur))
            cur = []
        lits = []
        for a, b, rel in re.findall(r"D(\d+) × D(\d+) ([<>]) 0", g.group(1)):
            lits.append((frozenset({parse_label(a, m), parse_label(b, m)}), 1 if rel == ">" else -1))
        cur.append(frozenset(lits))
    clauses.append(frozenset(cur))
    return clauses


def generated_clauses(n, m, f=1):
    out = []
    for fc in paper_formula(n, m, f):
        out.append(frozenset(frozenset((frozenset({l.pivot, l.minor}), l.sign) for l in lits)
                             for _, lits in fc.columns))
    return out


def test_generated_9_matches_printed_except_the_known_typo():
    printed, gen = parse_printed(PRINTED_9, 5), generated_clauses(2, 5)
    assert len(printed) == len(gen) == 5
    differ = [i for i in range(5) if printed[i] != gen[i]]
    assert differ == [1]                       # only the clause for tendon 2
    # the difference is one literal: printed D14 × D23 where the construction gives D14 × D13
    p_lits = set().union(*printed[1]); g_lits = set().union(*gen[1])
    assert p_lits - g_lits == {(frozenset({(0, 3), (1, 2)}), -1)}
    assert g_lits - p_lits == {(frozenset({(0, 3), (0, 2)}), -1)}


def test_generated_16_matches_printed_with_tendon_5_missing():
    printed, gen = parse_printed(PRINTED_16, 7), generated_clauses(3, 7)
    assert len(gen) == 7 and len(printed) == 6
    # printed clauses are tendons 1, 2, 3, 4, 6, 7: tendon 5's clause is the one not printed
    assert printed == gen[:4] + gen[5:]
    assert gen[4] not in printed


def test_formatted_criterion_reparses_to_the_formula():
    for n, m, f in [(2, 5, 1), (3, 7, 1), (2, 7, 2), (4, 7, 1)]:
        text = format_paper_criterion(n, m, f)
        assert parse_printed(text, m) == generated_clauses(n, m, f)
    assert len(paper_variables(3, 7)) == 22


def test_formula_agrees_with_core_evaluator():
    """paper_formula_holds / the numpy evaluator vs criteria.paper_criterion_holds, all 2^10 vectors of (2, 5)."""
    n, m = 2, 5
    sets = [tuple(S) for S in minor_index(n, m).sets.tolist()]
    X = np.array(list(product((1, -1), repeat=len(sets))), dtype=np.int8)
    F = paper_formula(n, m)
    vec = paper_formula_numpy(F, sets, X)
    for x, v in zip(X, vec):
        d = dict(zip(sets, x.tolist()))
        assert paper_criterion_holds(d, n, m) == paper_formula_holds(F, d) == bool(v)


def _all_signs(k):
    return (1 - 2 * ((np.arange(2 ** k)[:, None] >> np.arange(k)[None, :]) & 1)).astype(np.int8)


@pytest.fixture(scope="module")
def brute_3_7():
    """The generated (16) on all 2^22 sign vectors of its 22 minors (numpy)."""
    V = paper_variables(3, 7)
    X = _all_signs(len(V))
    return V, X, paper_formula_numpy(paper_formula(3, 7), V, X)


def test_disregard_means_for_every_sign_of_the_dropped_minors(brute_3_7):
    V, X, ok = brute_3_7
    drop = [parse_label(d, 7) for d in PAPER_DROPPED_3_7]
    keep = [v for v in V if v not in drop]
    ki = [V.index(v) for v in keep]
    key = (X[:, ki] < 0).astype(np.int64) @ (1 << np.arange(len(ki)))
    per = np.bincount(key[ok], minlength=2 ** len(ki))
    universal = set(np.flatnonzero(per == 2 ** len(drop)).tolist())
    existential = set(np.flatnonzero(per > 0).tolist())
    # the restricted formula (columns with a dropped minor removed) is the universal reading
    R = restrict_paper_formula(paper_formula(3, 7), drop)
    Xk = _all_signs(len(keep))
    restricted = set(np.flatnonzero(paper_formula_numpy(R, keep, Xk)).tolist())
    assert restricted == universal
    # ... and it is exactly the paper's (17), (18) and their negations
    named = set()
    for name in ("(17)", "(18)"):
        pat = NAMED_PATTERNS[name][2]
        assert set(pat) == set(keep)
        for s in (1, -1):
            named.add(int(sum(1 << i for i, v in enumerate(keep) if s * pat[v] < 0)))
    assert restricted == named
    # the other readings accept more: existential projection and deleting the literals
    L = [type(fc)(fc.broken, fc.pivot, tuple((j, tuple(l for l in lits if l.minor not in drop))
                                             for j, lits in fc.columns)) for fc in paper_formula(3, 7)]
    deleted = int(paper_formula_numpy(L, keep, Xk).sum())
    assert len(existential) > len(named) and deleted > len(named)


def test_paper_printed_matrix_satisfies_17_and_generated_criterion():
    B = np.array([[-0.4, 1, 0, -0.7, 0.7, 0, 0.8], [-2, 1, 1.2, -1, 2, 1, 1], [-1, 1, 1.2, 0, 0, -3, -0.5]])
    mi = minor_index(3, 7)
    x = np.sign(float_minors(B, mi.sets)).astype(np.int8)
    d = dict(zip(map(tuple, mi.sets.tolist()), x.tolist()))
    assert all(d[S] == s for S, s in NAMED_PATTERNS["(17)"][2].items())
    assert paper_formula_holds(restrict_paper_formula(paper_formula(3, 7), [parse_label(t, 7) for t in PAPER_DROPPED_3_7]), d)


# ---------------------------------------------------------------- exact criterion

def _chi_ordered(d, seq):
    """χ of an ordered tuple from the sorted-minor dictionary (definition, no shared code)."""
    if len(set(seq)) < len(seq):
        return 0
    s = 1
    for i in range(len(seq)):
        for j in range(i + 1, len(seq)):
            if seq[i] > seq[j]:
                s = -s
    return s * d[tuple(sorted(seq))]


@pytest.mark.parametrize("n,m", [(2, 5), (3, 5), (3, 6), (4, 6)])
def test_gp_relations_hold_for_real_matrices_and_match_definition(n, m):
    rng = np.random.default_rng(n * 10 + m)
    mi = minor_index(n, m)
    rels = gp_relations(n, m)
    assert len(rels) == len(list(combinations(range(m), n - 2))) * len(list(combinations(range(m - n + 2), 4)))
    for _ in range(30):
        B = rng.normal(size=(n, m))
        x = np.sign(float_minors(B, mi.sets)).astype(np.int8)
        assert is_uniform_chirotope(x, n, m)
        d = dict(zip(map(tuple, mi.sets.tolist()), x.tolist()))
        for r in rels:
            A = r.A
            a, b, c, e = r.abcd
            terms = [_chi_ordered(d, A + (a, b)) * _chi_ordered(d, A + (c, e)),
                     -_chi_ordered(d, A + (a, c)) * _chi_ordered(d, A + (b, e)),
                     _chi_ordered(d, A + (a, e)) * _chi_ordered(d, A + (b, c))]
            assert terms == [coef * d[S] * d[T] for coef, S, T in r.terms]


def test_some_sign_vector_is_not_a_chirotope():
    # flipping one minor of a realisable (3, 6) pattern breaks a GP relation for some choice
    rng = np.random.default_rng(5)
    mi = minor_index(3, 6)
    x = np.sign(float_minors(rng.normal(size=(3, 6)), mi.sets)).astype(np.int8)
    flipped = [is_uniform_chirotope(np.where(np.arange(mi.size) == i, -x, x), 3, 6) for i in range(mi.size)]
    assert not all(flipped)


def test_hyperplane_sides_are_signed_determinants():
    rng = np.random.default_rng(3)
    for n, m in [(2, 5), (3, 6), (4, 7)]:
        B = rng.normal(size=(n, m))
        mi = minor_index(n, m)
        vals = float_minors(B, mi.sets)
        hs = hyperplane_sides(n, m)
        for S, row in zip(hs.hyper, hs.sides):
            for e, p, f in row:
                direct = np.linalg.det(B[:, list(S) + [e]])
                assert np.isclose(direct, f * vals[p])


def test_exact_criterion_agrees_with_fault_tolerance_on_matrices():
    rng = np.random.default_rng(11)
    for n, m in [(2, 5), (3, 6), (3, 7)]:
        mi = minor_index(n, m)
        for _ in range(200):
            x = np.sign(float_minors(rng.normal(size=(n, m)), mi.sets)).astype(np.int8)
            assert exact_criterion_holds(x, n, m, 1) == (fault_tolerance_from_signs(x, n, m) >= 1)
