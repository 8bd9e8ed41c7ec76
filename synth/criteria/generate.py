"""Generated sign criteria.

The paper's criterion (section III) in general form: for a failure set F,
the remaining tendons R (in order) have the rational-basis null matrix
H = [N; I] with the first n remaining tendons P as pivots. By Cramer's rule
the entry of N in row k (1-based) for the non-pivot tendon j is

    N_kj = (−1)^(n−k+1) · D_{P∖p_k ∪ {j}} / D_P,

and the paper asks that some column of N be entirely positive (then P ∪ {j}
positively spans Rⁿ). Everything here is generated, never copied.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from synth.signs.combinatorics import label


@dataclass(frozen=True)
class NullEntry:
    """N_kj = coef · D_minor / D_pivots, with coef = ±1 and minor a sorted 0-based tuple."""

    row: int
    coef: int
    minor: tuple[int, ...]


@dataclass(frozen=True)
class RationalBasis:
    """Symbolic rational-basis null matrix of B with the tendons ``broken`` removed."""

    broken: tuple[int, ...]
    pivots: tuple[int, ...]
    columns: tuple[tuple[int, tuple[NullEntry, ...]], ...]  # (non-pivot tendon j, entries)


def rational_basis(n: int, m: int, broken: tuple[int, ...]) -> RationalBasis:
    rem = [t for t in range(m) if t not in broken]
    P = tuple(rem[:n])
    cols = []
    for j in rem[n:]:
        entries = []
        for k in range(1, n + 1):
            A = tuple(sorted(P[:k - 1] + P[k:] + (j,)))
            entries.append(NullEntry(k, (-1) ** (n - k + 1), A))
        cols.append((j, tuple(entries)))
    return RationalBasis(tuple(broken), P, tuple(cols))


def paper_structure(n: int, m: int, faults: int = 1) -> list[RationalBasis]:
    """One :class:`RationalBasis` per failure set of size ``faults`` (lexicographic)."""
    return [rational_basis(n, m, F) for F in combinations(range(m), faults)]


def paper_criterion_holds(signs: dict[tuple[int, ...], int], n: int, m: int, faults: int = 1) -> bool:
    """Evaluate the generated paper criterion on minor signs (sorted tuple → ±1/0)."""
    for rb in paper_structure(n, m, faults):
        sp = signs[rb.pivots]
        if sp == 0:
            return False
        if not any(all(e.coef * signs[e.minor] * sp > 0 for e in ents) for _, ents in rb.columns):
            return False
    return True


# ---------------------------------------------------------------------------
# The paper's criterion as a Boolean formula (generated), and its printing
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Literal:
    """``D_pivot × D_minor`` has sign ``sign`` (±1): coef · D_minor / D_pivot > 0."""

    pivot: tuple[int, ...]
    minor: tuple[int, ...]
    sign: int


@dataclass(frozen=True)
class FailureClause:
    """One failure set: OR over non-pivot columns j of AND over that column's literals."""

    broken: tuple[int, ...]
    pivot: tuple[int, ...]
    columns: tuple[tuple[int, tuple[Literal, ...]], ...]


def paper_formula(n: int, m: int, faults: int = 1) -> list[FailureClause]:
    """The paper's criterion as AND over failure sets of OR over columns of AND of literals."""
    out = []
    for rb in paper_structure(n, m, faults):
        cols = tuple((j, tuple(Literal(rb.pivots, e.minor, e.coef) for e in ents)) for j, ents in rb.columns)
        out.append(FailureClause(rb.broken, rb.pivots, cols))
    return out


def paper_variables(n: int, m: int, faults: int = 1) -> list[tuple[int, ...]]:
    """Sorted 0-based minors that the generated paper criterion involves (22 for (3, 7, 1))."""
    vs = set()
    for fc in paper_formula(n, m, faults):
        vs.add(fc.pivot)
        for _, lits in fc.columns:
            vs.update(lit.minor for lit in lits)
    return sorted(vs)


def restrict_paper_formula(formula: list[FailureClause], drop) -> list[FailureClause]:
    """The paper's (3, 7) search "disregarding" minors, made precise.

    A column of N that contains a dropped minor is removed from its failure
    clause: it can no longer certify the failure, since the sign of one of
    its entries is unknown. Equivalently, the restricted formula holds iff the
    full formula holds *for every* sign of the dropped minors (universal
    quantification). Found by brute force over all 2²² assignments of the 22
    minors of (16): with D127, D146, D237, D247, D345 dropped this reading
    accepts exactly 4 of the 2¹⁷ combinations — (17), (18) and their
    negations — while projecting the dropped minors out existentially
    (accept if *some* signs of them work) or deleting their literals accept
    many more (``tests/test_criteria.py`` recomputes all three). A failure
    clause left without columns makes the formula false.
    """
    drop = {tuple(d) for d in drop}
    out = []
    for fc in formula:
        cols = tuple((j, lits) for j, lits in fc.columns if not any(lit.minor in drop for lit in lits))
        out.append(FailureClause(fc.broken, fc.pivot, cols))
    return out


def minor_name(S, m: int) -> str:
    return "D" + label(S, m)


def format_paper_criterion(n: int, m: int, faults: int = 1, drop=(), width: int = 0) -> str:
    """The generated criterion in the paper's notation, one failure set per line.

    Each literal reads ``D_P × D_A > 0`` (pivot minor first, as in (16));
    a column of N is a parenthesised conjunction, a failure set a bracketed
    disjunction, and the failure sets are joined by ``and``.

    >>> print(format_paper_criterion(2, 5).splitlines()[1])
    and [(D13 × D34 > 0 and D13 × D14 < 0) or (D13 × D35 > 0 and D13 × D15 < 0)]   # tendon 2 broken
    """
    formula = paper_formula(n, m, faults)
    if drop:
        formula = restrict_paper_formula(formula, drop)
    lines = []
    for i, fc in enumerate(formula):
        cols = []
        for _, lits in fc.columns:
            cols.append("(" + " and ".join(f"{minor_name(l.pivot, m)} × {minor_name(l.minor, m)} {'>' if l.sign > 0 else '<'} 0"
                                           for l in lits) + ")")
        body = " or ".join(cols) if cols else "false"
        who = ", ".join(str(t + 1) for t in fc.broken)
        note = f"   # tendon{'s' if len(fc.broken) != 1 else ''} {who} broken" if fc.broken else ""
        lines.append(("    " if i == 0 else "and ") + "[" + body + "]" + note)
    return "\n".join(lines)


def paper_formula_holds(formula: list[FailureClause], signs: dict[tuple[int, ...], int]) -> bool:
    """Evaluate a (possibly restricted) paper formula on a sign assignment."""
    return all(any(all(signs[l.pivot] * signs[l.minor] == l.sign for l in lits) for _, lits in fc.columns)
               for fc in formula)


def paper_formula_numpy(formula: list[FailureClause], variables: list[tuple[int, ...]], X: np.ndarray) -> np.ndarray:
    """Vectorised evaluation: rows of ``X`` (shape (N, len(variables)), entries ±1) → bool (N,)."""
    pos = {v: i for i, v in enumerate(variables)}
    ok = np.ones(X.shape[0], dtype=bool)
    for fc in formula:
        anyc = np.zeros(X.shape[0], dtype=bool)
        p = X[:, pos[fc.pivot]]
        for _, lits in fc.columns:
            allc = np.ones(X.shape[0], dtype=bool)
            for l in lits:
                allc &= (p * X[:, pos[l.minor]]) == l.sign
            anyc |= allc
        ok &= anyc
    return ok


# ---------------------------------------------------------------------------
# The exact criterion: chirotope (three-term Grassmann–Plücker) + hyperplane counts
# ---------------------------------------------------------------------------

