"""The search's constraints, generated and backend independent: clauses and cardinalities.

Variables: one Boolean v_S per minor S (true ⇔ D_S > 0; every minor is nonzero, so patterns
are *uniform*). Two criteria:

``paper``
    the generated rational-basis criterion of :mod:`synth.criteria` (sufficient only), over
    the minors it involves; ``drop`` disregards minors (columns of N containing them are
    removed — see :func:`synth.criteria.generate.restrict_paper_formula`).
``exact``
    uniform chirotope (three-term Grassmann–Plücker relations, one auxiliary v_S ≡ v_T per
    product) and the hyperplane counts (cardinality constraints: ≥ f+1 tendons strictly on each
    side of every hyperplane spanned by n−1 tendons), over all C(m, n) minors.

:func:`add_symmetry_breaking` adds the lex-leader constraints of the orbit method.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synth.criteria.generate import (
    paper_formula,
    paper_variables,
    restrict_paper_formula,
)
from synth.problem.spec import ProblemSpec
from synth.signs.chirotope import gp_relations, hyperplane_sides
from synth.signs.combinatorics import minor_index


@dataclass
class Encoding:
    """Clauses over integer literals (DIMACS style) plus cardinality constraints.

    Variables 1..len(variables) are the signs (true ⇔ minor > 0); the rest
    are auxiliary. ``cards``: (literals, lower, upper) meaning
    lower ≤ #true ≤ upper.
    """

    variables: list
    clauses: list = field(default_factory=list)
    cards: list = field(default_factory=list)
    top: int = 0

    def new(self) -> int:
        self.top += 1
        return self.top

    def var(self, S) -> int:
        return self._pos[tuple(S)] + 1

    def __post_init__(self):
        self._pos = {tuple(v): i for i, v in enumerate(self.variables)}
        self.top = len(self.variables)
        self._eq: dict = {}

    def equiv(self, a: int, b: int) -> int:
        """Auxiliary literal q ⇔ (a ≡ b)."""
        key = (min(a, b), max(a, b))
        if key not in self._eq:
            q = self.new()
            self.clauses += [[-q, -a, b], [-q, a, -b], [q, a, b], [q, -a, -b]]
            self._eq[key] = q
        return self._eq[key]

    def lex_leq(self, A: list[int], Bs: list[int]) -> None:
        """A ≤lex B for sequences of literals that are true for a *negative* minor (bit 1)."""
        e = None  # None: prefix certainly equal so far
        for a, b in zip(A, Bs):
            if a == b:
                continue
            if a == -b:          # differs for sure: need a = 0, b = 1, then strict
                self.clauses.append([-a] if e is None else [-e, -a])
                return
            self.clauses.append([-a, b] if e is None else [-e, -a, b])
            e2 = self.new()
            pre = [] if e is None else [-e]
            self.clauses += [pre + [a, b, e2], pre + [-a, -b, e2]]
            e = e2


def encode_paper(n: int, m: int, faults: int, drop=()) -> Encoding:
    formula = paper_formula(n, m, faults)
    if drop:
        formula = restrict_paper_formula(formula, drop)
    variables = [v for v in paper_variables(n, m, faults) if v not in set(drop)]
    enc = Encoding(variables)
    for fc in formula:
        cs = []
        for _, lits in fc.columns:
            c = enc.new()
            p = enc.var(fc.pivot)
            for l in lits:
                a = enc.var(l.minor)
                if l.sign > 0:   # v_a ≡ v_p
                    enc.clauses += [[-c, -p, a], [-c, p, -a]]
                else:            # v_a ≡ ¬v_p
                    enc.clauses += [[-c, -p, -a], [-c, p, a]]
            cs.append(c)
        enc.clauses.append(cs)   # empty clause when no column is left: unsatisfiable
    return enc


def encode_exact(n: int, m: int, faults: int) -> Encoding:
    mi = minor_index(n, m)
    enc = Encoding([tuple(S) for S in mi.sets.tolist()])
    for r in gp_relations(n, m):
        ts = []
        for coef, S, T in r.terms:
            q = enc.equiv(enc.var(S), enc.var(T))
            ts.append(q if coef > 0 else -q)
        enc.clauses.append([-t for t in ts])   # not all positive
        enc.clauses.append(list(ts))           # not all negative
    hs = hyperplane_sides(n, m)
    for row in hs.sides:
        lits = [(p + 1) if f > 0 else -(p + 1) for _, p, f in row]
        enc.cards.append((lits, faults + 1, len(lits) - faults - 1))
    return enc


def encode_exact_masked(n: int, m: int, faults: int, allowed) -> Encoding:
    """The exact criterion on the generic patterns of a routing mask (:mod:`synth.signs.structural`).

    Variables: the minors that are not structural zeros (the others are 0 in every pattern).
    GP relations with their zero terms dropped (two or three terms left, not all of one strict
    sign); for every (n−1)-set that spans a hyperplane (some D_{S∪e} not a structural zero), at
    least f+1 of those e strictly on each side. No matrix with the mask has rank n when every
    minor is a structural zero: then the encoding has an empty clause.
    """
    from synth.signs.structural import masked_gp_relations, structural_zeros
    mi = minor_index(n, m)
    zero = structural_zeros(allowed)
    live = np.flatnonzero(~zero)
    enc = Encoding([tuple(mi.sets[p].tolist()) for p in live])
    lit = np.zeros(mi.size, dtype=np.int64)
    lit[live] = np.arange(1, len(live) + 1)
    if not len(live):
        enc.clauses.append([])
        return enc
    for r in masked_gp_relations(allowed):
        ts = []
        for coef, p, q in r.terms:
            e = enc.equiv(int(lit[p]), int(lit[q]))
            ts.append(e if coef > 0 else -e)
        enc.clauses.append([-t for t in ts])
        enc.clauses.append(list(ts))
    hs = hyperplane_sides(n, m)
    for row in hs.sides:
        lits = [int(lit[p]) if f > 0 else -int(lit[p]) for _, p, f in row if not zero[p]]
        if not lits:
            continue                  # S does not span a hyperplane for any matrix with the mask
        if len(lits) < 2 * faults + 2:
            enc.clauses.append([])    # a hyperplane with too few columns off it: never f-fault tolerant
            continue
        enc.cards.append((lits, faults + 1, len(lits) - faults - 1))
    return enc


def add_symmetry_breaking(enc: Encoding, n: int, m: int) -> None:
    """Lex-leader constraints matching :meth:`synth.symmetry.SymmetryGroup.analyse`.

    Keys read the minors in colex order (:data:`SymmetryGroup.key_order`), so the
    sequences compared here are the sign bits in that order.
    """
    from synth.signs.symmetry import action_tables, symmetry_group
    N = len(enc.variables)
    G = symmetry_group(n, m)
    order = G.key_order.tolist()                  # key position → variable (lexicographic) position
    bit = [-(i + 1) for i in range(N)]           # literal "minor i is negative"
    enc.clauses.append([1])                       # D_{1…n} > 0 (x ≤ −x)
    els = G.breakers                              # transpositions and double transpositions
    src, sgn = action_tables(n, m, els) if len(els) else (np.zeros((0, N), int), np.zeros((0, N), int))
    own = [bit[i] for i in order]
    for k in range(len(els)):
        img = [bit[src[k, i]] * int(sgn[k, i]) for i in order]     # bits of g·x, key order
        enc.lex_leq(own, img)
        enc.lex_leq(own, [-v for v in img])                        # bits of −g·x


def masked(spec: ProblemSpec) -> bool:
    """The problem's routing mask has a '0' entry (then some minors may be structural zeros)."""
    return spec.routing is not None and "0" in spec.routing


def encode(spec: ProblemSpec, criterion: str, drop=(), method: str = "plain") -> Encoding:
    """The constraints of ``criterion`` (with the lex-leader constraints for the orbit method)."""
    n, m, faults = spec.n, spec.m, spec.faults
    if criterion == "exact" and masked(spec):
        return encode_exact_masked(n, m, faults, spec.mask)
    if criterion == "paper":
        return encode_paper(n, m, faults, drop)
    enc = encode_exact(n, m, faults)
    if method == "orbits":
        add_symmetry_breaking(enc, n, m)
    return enc
