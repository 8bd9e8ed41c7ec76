"""Independent verification of claims, in exact arithmetic.

This module shares no decision code with :mod:`synth.analysis`: it does not
use the hyperplane counts. A claim "B is k-fault tolerant" is checked by one
LP per failure set whose answer is turned into an exact certificate:

* every failure set F of size k leaves a matrix with an exactly verified
  positive null vector (hence controllable; smaller sets follow since a
  superset of a positively spanning set spans positively);
* unless k = m − n, some failure set of size k+1 (the claimed fatal one, or
  found by LP) leaves a matrix with an exactly verified witness direction.

Claimed minor signs are checked by exact integer determinants (Bareiss).

>>> B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]      # the paper's Fig. 2
>>> verify_fault_tolerance(B, 1).ok, verify_fault_tolerance(B, 2).ok
(True, False)
>>> exact_minor_signs(B)[(0, 3)], verify_signs(B, {(0, 1): 1, (1, 2): 1}).problems
(-1, ('minor signs differ from the pattern at D23',))
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations

import numpy as np

from synth.signs import exact as X
from synth.verify.certificates import check_witness, column_scales, exact_witness_by_lp, positive_null_vector


@dataclass(frozen=True)
class Verification:
    """Outcome of an independent check: ``ok`` and what was checked or failed."""

    ok: bool
    checked: tuple[str, ...] = ()
    problems: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return self.ok


def _vec(v) -> str:
    return "(" + ", ".join(X.fmt(q) for q in v) + ")"


def _columns(B: X.Matrix, keep: list[int]) -> X.Matrix:
    return [[row[j] for j in keep] for row in B]


def _normal_if_witness(B: X.Matrix, cols: list[int]) -> list[Fraction] | None:
    """± the normal of span of the n−1 columns ``cols``, if it is a witness (exact)."""
    n = len(B)
    normal = X.cofactor_normal([[B[i][j] for i in range(n)] for j in cols]) if n > 1 else [Fraction(1)]
    if all(v == 0 for v in normal):          # the columns are dependent
        return None
    for cand in (normal, [-v for v in normal]):
        if check_witness(B, cand):
            return cand
    return None


def exact_witness(B: X.Matrix) -> list[Fraction] | None:
    """An exactly verified d ≠ 0 with dᵀb_j ≤ 0 ∀j, or None if B positively spans.

    Rank-deficient B: an exact left null vector. Otherwise a vertex of the
    LP {d : Bᵀd ≤ 0, −1ᵀBᵀd = 1} (a bounded section of the pointed cone, with
    a generic objective so that the simplex answer is a vertex) has n−1
    independent tight columns whose exact normal is the witness. Should the
    float vertex mislead, an exact rational LP decides
    (:func:`synth.verify.certificates.exact_witness_by_lp`).
    """
    n = len(B)
    if X.rank(B) < n:
        y = X.nullspace(X.transpose(B))[0]
        return y if check_witness(B, y) else [-v for v in y]
    D = column_scales(B)              # witnesses do not change under positive column scaling
    Bf = np.array([[float(x * d) for x, d in zip(r, D)] for r in B])
    m = Bf.shape[1]
    if n == 1:
        return _normal_if_witness(B, [])
    from scipy.optimize import linprog   # on first use: `synth --help` does not load scipy

    obj = np.random.default_rng(12345).normal(size=n)
    res = linprog(obj, A_ub=Bf.T, b_ub=np.zeros(m), A_eq=-(Bf @ np.ones(m))[None, :], b_eq=[1.0],
                  bounds=[(None, None)] * n, method="highs-ds", options={"presolve": False})
    if res.status == 0:
        d = res.x
        act = np.argsort(np.abs(Bf.T @ d) / np.maximum(np.linalg.norm(Bf, axis=0), 1e-300))
        chosen: list[int] = []      # the n−1 most nearly tight columns that are independent (exactly)
        for j in act.tolist():
            trial = chosen + [j]
            if X.rank(X.transpose(_columns(B, trial))) == len(trial):
                chosen = trial
            if len(chosen) == n - 1:
                break
        if len(chosen) == n - 1:
            w = _normal_if_witness(B, chosen)
            if w is not None:
                return w
    return exact_witness_by_lp(B)      # the float vertex misled: decide by an exact rational LP


def controllable_exact(B: X.Matrix) -> tuple[bool, list[Fraction] | None]:
    """(controllable, certificate): a positive null vector or a witness, verified exactly."""
    if X.rank(B) == len(B):
        xi = positive_null_vector(B)
        if xi is not None:
            return True, xi
    w = exact_witness(B)
    if w is None:
        raise Uncertified("neither a positive null vector nor a witness could be verified exactly")
    return False, w


class Uncertified(RuntimeError):
    """No exact certificate either way (the float LP failed to propose one): nothing is claimed."""


def verify_fault_tolerance(B, claimed: int, fatal: list[tuple[int, ...]] | None = None) -> Verification:
    """Check independently that B is exactly ``claimed``-fault tolerant (−1: not controllable).

    Every failure set of size ``claimed`` must keep an exact positive null vector (with
    rank n), checked in rational arithmetic, and some set of size ``claimed`` + 1 must be fatal,
    with an exact witness y (yᵀb_j ≥ 0 for the surviving tendons). Shares no decision code
    with :mod:`synth.analysis`.

    Parameters
    ----------
    B : the exact matrix (rows of Fractions, ints or decimal strings).
    claimed : the fault-tolerance level to confirm.
    fatal : failure sets of size ``claimed`` + 1 claimed fatal, to confirm (default: the first
        fatal one of all such sets is found).

    Returns
    -------
    Verification : ``ok`` and the ``checked`` statements, or the ``problems`` found.

    Raises
    ------
    ValueError : an entry that is not an exact number (read user matrices with
        :func:`synth.parse_matrix` or :func:`synth.load_design`, which say what is wrong). A wrong
        claim is never an error: it is a ``problem``.

    Examples
    --------
    >>> v = verify_fault_tolerance([["1/5", -1, -1, "1/2", 1], [-1, "-1/2", 1, 1, "-1/5"]], 1)
    >>> v.ok, v.checked[0]
    (True, 'all 5 failure sets of size 1 keep an exact positive null vector')
    """
    B = [[X.to_fraction(x) for x in r] for r in B]
    n, m = len(B), len(B[0])
    checked, problems = [], []
    if claimed >= 0:
        for F in combinations(range(m), claimed):
            keep = [j for j in range(m) if j not in F]
            try:
                ok, cert = controllable_exact(_columns(B, keep))
            except Uncertified as e:
                problems.append(f"after breaking {[i + 1 for i in F]}: {e}")
                break
            if not ok:
                problems.append(f"after breaking {[i + 1 for i in F]} not controllable (witness {_vec(cert)})")
                break
        else:
            checked.append(f"all {len(list(combinations(range(m), claimed)))} failure sets of size {claimed} "
                           "keep an exact positive null vector")
    if claimed + 1 <= m - n or claimed < 0:
        cands = [tuple(F) for F in (fatal or [])] or list(combinations(range(m), claimed + 1))
        for F in cands:
            if len(F) != claimed + 1:
                problems.append(f"fatal set {[i + 1 for i in F]} does not have size {claimed + 1}")
                break
            keep = [j for j in range(m) if j not in F]
            try:
                ok, cert = controllable_exact(_columns(B, keep))
            except Uncertified as e:
                problems.append(f"breaking {[i + 1 for i in F]}: {e}")
                break
            if not ok:
                checked.append(f"breaking {[i + 1 for i in F]} is fatal: exact witness {_vec(cert)}")
                break
            if fatal:
                problems.append(f"claimed fatal set {[i + 1 for i in F]} leaves the manipulator controllable")
                break
        else:
            problems.append(f"no failure set of size {claimed + 1} is fatal: tolerance is higher than claimed")
    return Verification(not problems, tuple(checked), tuple(problems))


def exact_minor_signs(B) -> dict[tuple[int, ...], int]:
    """All n×n minor signs by exact integer determinants (no floating point)."""
    B = [[X.to_fraction(x) for x in r] for r in B]
    Bi, _ = X.integer_rows(B)
    n, m = len(B), len(B[0])
    out = {}
    for S in combinations(range(m), n):
        d = X.det_int([[Bi[i][j] for j in S] for i in range(n)])
        out[S] = (d > 0) - (d < 0)
    return out


def verify_signs(B, pattern: dict[tuple[int, ...], int]) -> Verification:
    """Check exactly that B's minors have the signs ``pattern`` gives (sorted 0-based tuples).

    Parameters
    ----------
    B : the exact matrix.
    pattern : sorted 0-based column tuples → ±1.

    Returns
    -------
    Verification : ``ok`` when every sign matches (exact integer determinants).

    Raises
    ------
    ValueError : an entry that is not an exact number.

    Examples
    --------
    >>> verify_signs([[1, 0, -1], [0, 1, -1]], {(0, 1): 1, (0, 2): -1}).ok
    True
    """
    B = [[X.to_fraction(x) for x in r] for r in B]
    Bi, _ = X.integer_rows(B)
    n = len(B)
    bad = []
    for S, s in pattern.items():
        d = X.det_int([[Bi[i][j] for j in S] for i in range(n)])
        if (d > 0) - (d < 0) != s:
            bad.append("D" + "".join(str(i + 1) for i in S))
    if bad:
        return Verification(False, (), (f"minor signs differ from the pattern at {', '.join(bad[:10])}",))
    return Verification(True, (f"{len(pattern)} minor signs match the pattern exactly",))
