"""Exact re-checks of the atlas's answers, from the pattern alone.

* a realising matrix: every n×n minor's sign equals the pattern's
  (:func:`synth.verify.verify_signs`, exact integer determinants);
* a biquadratic final polynomial: each of its rows is a valid inequality of
  the pattern (the term called big really has the sign opposite to the other
  two terms of its Grassmann–Plücker relation), the weights are positive
  integers, and the weighted sum of the rows is exactly the zero vector;
* a Grassmann–Plücker violation: the relation's three terms have one sign.

Nothing here trusts the code that produced the answer: the term signs are
recomputed from the pattern with their own sorting signs.
"""
from __future__ import annotations

from synth.atlas.bfp import FinalPolynomial
from synth.verify.checks import Verification, verify_signs


def _sort_sign(seq) -> tuple[tuple[int, ...], int]:
    s = list(seq)
    inv = sum(1 for i in range(len(s)) for j in range(i + 1, len(s)) if s[i] > s[j])
    t = tuple(sorted(s))
    return t, (0 if len(set(t)) < len(t) else (-1) ** inv)


def gp_term_signs(pattern: dict, A, abcd) -> list[int]:
    """Signs of the three terms [Aab][Acd], −[Aac][Abd], [Aad][Abc] under the pattern."""
    a, b, c, d = abcd
    out = []
    for coef, (x, y), (z, w) in ((1, (a, b), (c, d)), (-1, (a, c), (b, d)), (1, (a, d), (b, c))):
        S, s1 = _sort_sign(tuple(A) + (x, y))
        T, s2 = _sort_sign(tuple(A) + (z, w))
        if s1 == 0 or s2 == 0:
            raise ValueError(f"relation A={list(A)}, abcd={list(abcd)} repeats a tendon")
        out.append(coef * s1 * s2 * pattern[S] * pattern[T])
    return out


def _pairs(A, abcd, k: int):
    a, b, c, d = abcd
    (x, y), (z, w) = (((a, b), (c, d)), ((a, c), (b, d)), ((a, d), (b, c)))[k]
    return _sort_sign(tuple(A) + (x, y))[0], _sort_sign(tuple(A) + (z, w))[0]


def check_final_polynomial(pattern: dict, n: int, fp: FinalPolynomial) -> Verification:
    """Is ``fp`` a valid biquadratic final polynomial for ``pattern`` (sorted 0-based tuple → ±1)?"""
    if not fp.rows:
        return Verification(False, (), ("empty final polynomial",))
    total: dict[tuple, int] = {}
    for row, w in fp.rows:
        if not isinstance(w, int) or w <= 0:
            return Verification(False, (), (f"weight {w!r} is not a positive integer",))
        if len(row.A) != n - 2 or len(row.abcd) != 4 or sorted(row.abcd) != list(row.abcd) \
                or len(set(row.abcd)) < 4 or set(row.A) & set(row.abcd) or row.big == row.small \
                or not {row.big, row.small} <= {0, 1, 2}:
            return Verification(False, (), (f"malformed row A={list(row.A)} abcd={list(row.abcd)}",))
        try:
            t = gp_term_signs(pattern, row.A, row.abcd)
        except KeyError as e:
            return Verification(False, (), (f"the pattern has no sign for minor {e}",))
        others = [t[k] for k in range(3) if k != row.big]
        if not (others[0] == others[1] == -t[row.big]):
            return Verification(False, (), ((f"row A={list(row.A)} abcd={list(row.abcd)}: term {row.big} is not "
                                             "the one of opposite sign, so |big| > |small| does not follow"),))
        Sb, Tb = _pairs(row.A, row.abcd, row.big)
        Sj, Tj = _pairs(row.A, row.abcd, row.small)
        for S, c in ((Sb, w), (Tb, w), (Sj, -w), (Tj, -w)):
            total[S] = total.get(S, 0) + c
    left = {S: v for S, v in total.items() if v}
    if left:
        return Verification(False, (), (f"the weighted rows do not cancel ({len(left)} minors left)",))
    return Verification(True, ((f"{len(fp.rows)} Grassmann–Plücker inequalities with positive integer weights "
                                "sum to 0 > 0 exactly"),))


def check_matrix(pattern: dict, B) -> Verification:
    """Every minor of B has the sign the pattern gives (exact)."""
    return verify_signs(B, pattern)


def check_gp_violation(pattern: dict, A, abcd) -> Verification:
    """The relation's three terms have one strict sign: the pattern is not a chirotope."""
    t = gp_term_signs(pattern, A, abcd)
    if all(v > 0 for v in t) or all(v < 0 for v in t):
        return Verification(True, ("three Grassmann–Plücker terms of one sign cannot sum to 0",))
    return Verification(False, (), ("the relation's terms do not all have one sign",))
