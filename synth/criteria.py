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
