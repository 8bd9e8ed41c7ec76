"""Decide one uniform sign pattern: an exact realising matrix, a certificate, or undecided.

Stages, cheapest first (:func:`decide`):

1. ``sequential`` — :func:`synth.atlas.sequential.realise_sequential` in the
   tendons' own order, then a few random insertion orders and integer bases
   (a matrix realising a *relabelled* pattern realises the pattern once its
   columns are put back in order; the realiser works on the relabelling
   directly by choosing which tendon to place next);
2. ``final polynomial`` — one LP for a biquadratic final polynomial
   (:mod:`synth.atlas.bfp`), rounded to integer weights and checked exactly;
3. ``sequential`` again with many more random attempts, within the time left;
4. ``lp`` — the sequential-LP realiser of :mod:`synth.realise` (margin
   objective, a short time limit);
5. otherwise ``undecided``: nothing is claimed either way.

A pattern that breaks a three-term Grassmann–Plücker relation is refuted at
once (``certificate`` with the relation). Every matrix and every certificate
is re-checked exactly (:mod:`synth.atlas.check`) before it is returned; a
check that fails raises, since it means a bug, not a property of the pattern.
"""
from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from synth.atlas.bfp import FinalPolynomial, find_final_polynomial
from synth.atlas.check import check_final_polynomial, check_gp_violation, check_matrix
from synth.atlas.sequential import realise_sequential
from synth.errors import InputError, SolverError
from synth.signs.chirotope import gp_arrays, gp_relations
from synth.signs.combinatorics import minor_index

MATRIX, CERTIFICATE, UNDECIDED = "matrix", "certificate", "undecided"
STATUSES = (MATRIX, CERTIFICATE, UNDECIDED)

#: Random sequential attempts before the final-polynomial LP is tried (most realisable patterns
#: need one; a refuted one would waste them all, and the LP costs about as much as ten attempts).
QUICK_TRIES = 6
#: Random sequential attempts after the LP found no certificate (within the time limit).
MORE_TRIES = 400
#: Seconds given to the sequential-LP realiser of synth.realise as the last stage.
LP_REALISER_TIME = 20.0
#: Default seconds for one decision.
DECIDE_TIME = 60.0


@dataclass(frozen=True)
class Decision:
    """Outcome of :func:`decide` for one pattern.

    ``status``: ``"matrix"`` (``matrix``: exact integer rows whose minors have the
    pattern's signs, checked), ``"certificate"`` (``final_polynomial`` or
    ``gp_violation``, checked), ``"undecided"``. ``method`` names the stage that
    decided; ``attempts`` counts sequential attempts.
    """

    status: str
    dof: int
    tendons: int
    matrix: tuple[tuple[Fraction, ...], ...] | None = None
    final_polynomial: FinalPolynomial | None = None
    gp_violation: tuple | None = None          # (A, (a, b, c, d)), 0-based
    method: str = ""
    attempts: int = 0
    seconds: float = 0.0
    message: str = ""

    @property
    def realisable(self) -> bool | None:
        return {MATRIX: True, CERTIFICATE: False}.get(self.status)

    def reason(self) -> str:
        """One line a user can read: why the pattern can or cannot be built."""
        if self.status == MATRIX:
            return f"realised by an exact integer matrix ({self.method}); every minor sign checked exactly"
        if self.gp_violation is not None:
            A, (a, b, c, d) = self.gp_violation
            return (f"not a chirotope: the Grassmann–Plücker relation for A={[i + 1 for i in A]}, "
                    f"(a,b,c,d)=({a + 1},{b + 1},{c + 1},{d + 1}) has three terms of one sign")
        if self.status == CERTIFICATE:
            return (f"no real matrix has these signs: a biquadratic final polynomial — "
                    f"{len(self.final_polynomial)} Grassmann–Plücker inequalities log|D_big| > log|D_small| "
                    "that add up, with positive integer weights, to 0 > 0 (checked exactly)")
        return self.message or "undecided within the limits"


def certificate_lines(d: Decision, m: int, limit: int = 8) -> list[str]:
    """The certificate as inequalities a reader can follow: ``3 × |D124·D135| > |D125·D134|`` …

    Each line is one row |big term| > |small term| of a Grassmann–Plücker relation (with its weight);
    multiplied together (each to the power of its weight) the left sides equal the right sides, so
    the product of the inequalities reads X > X.
    """
    from synth.signs.combinatorics import label
    if d.gp_violation is not None:
        A, (a, b, c, d_) = d.gp_violation
        t = [tuple(sorted(A + p)) for p in ((a, b), (c, d_), (a, c), (b, d_), (a, d_), (b, c))]
        L = ["D" + label(S, m) for S in t]
        return [f"{L[0]}·{L[1]} − {L[2]}·{L[3]} + {L[4]}·{L[5]} = 0 has three terms of one sign"]
    if d.final_polynomial is None:
        return []
    out = []
    def term(row, k):
        a, b, c, e = row.abcd
        pair = (((a, b), (c, e)), ((a, c), (b, e)), ((a, e), (b, c)))[k]
        return "·".join("D" + label(tuple(sorted(row.A + q)), m) for q in pair)
    for row, w in d.final_polynomial.rows[:limit]:
        out.append(f"{'' if w == 1 else f'{w} × '}|{term(row, row.big)}| > |{term(row, row.small)}|")
    if len(d.final_polynomial.rows) > limit:
        out.append(f"… {len(d.final_polynomial.rows) - limit} more")
    return out


def as_sign_vector(pattern, n: int, m: int) -> np.ndarray:
    """A pattern (dict sorted 0-based tuple → ±1 over *all* minors, or a sign vector) as an int8 vector."""
    mi = minor_index(n, m)
    if isinstance(pattern, Mapping):
        try:
            x = np.array([int(pattern[tuple(S)]) for S in mi.sets.tolist()], dtype=np.int8)
        except KeyError as e:
            raise InputError(f"pattern: the realisability atlas needs the sign of every minor; "
                             f"D{''.join(str(i + 1) for i in e.args[0])} is missing") from None
        if len(pattern) != mi.size:
            raise InputError(f"pattern: expected the {mi.size} minors of {n} x {m}, got {len(pattern)} entries")
    else:
        x = np.asarray(pattern, dtype=np.int8).ravel()
        if x.shape != (mi.size,):
            raise InputError(f"pattern: expected {mi.size} signs, got {x.size}")
    if not np.isin(x, (-1, 1)).all():
        raise InputError("pattern: every minor sign must be +1 or -1 (uniform patterns only)")
    return x


def _as_dict(x: np.ndarray, n: int, m: int) -> dict:
    return {tuple(S): int(s) for S, s in zip(minor_index(n, m).sets.tolist(), x.tolist())}


def _gp_violation(x: np.ndarray, n: int, m: int):
    idx, coef = gp_arrays(n, m)
    if len(idx) == 0:
        return None
    t = coef * x[idx[:, :, 0]] * x[idx[:, :, 1]]
    bad = np.flatnonzero(~((t > 0).any(axis=1) & (t < 0).any(axis=1)))
    if len(bad) == 0:
        return None
    r = gp_relations(n, m)[int(bad[0])]
    return (r.A, r.abcd)


def _attempt(x, n, m, k, rng):
    if k == 0:
        return realise_sequential(x, n, m)
    order = rng.permutation(m).tolist()
    basis = None
    if k % 2 == 0:   # every other attempt: a random small integer basis instead of the identity
        basis = rng.integers(-3, 4, size=(n, n)).tolist()
    return realise_sequential(x, n, m, order=order, basis=basis, rng=rng)


def _lp_realiser():
    from synth.realise.api import realise
    return realise


def decide(pattern, n: int, m: int, *, time_limit: float | None = DECIDE_TIME, seed: int = 0,
           quick_tries: int = QUICK_TRIES, more_tries: int = MORE_TRIES, certificates: bool = True,
           lp_realiser: bool = True, deadline: float | None = None) -> Decision:
    """Realise the uniform sign pattern exactly, or prove that no real matrix has it, or say undecided.

    Parameters
    ----------
    pattern : all C(m, n) minor signs (dict sorted 0-based tuple → ±1, or a sign vector in
        lexicographic minor order).
    n, m : joints and tendons.
    time_limit : seconds for this decision (None: no limit); ``deadline`` (time.monotonic) caps it too.
    seed : the random attempts are reproducible for a seed.
    quick_tries, more_tries : sequential attempts before and after the final-polynomial LP.
    certificates : look for a final polynomial; lp_realiser : try synth.realise last.

    Examples
    --------
    >>> from synth.verify.checks import exact_minor_signs
    >>> fig2 = exact_minor_signs([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])   # the paper's Fig. 2
    >>> d = decide(fig2, 2, 5)
    >>> d.status, exact_minor_signs(d.matrix) == fig2
    ('matrix', True)
    """
    t0 = time.monotonic()
    if not (isinstance(n, int) and isinstance(m, int)) or n < 1 or m < n:
        raise InputError(f"decide: need whole numbers 1 <= n <= m, got n={n!r}, m={m!r}")
    if time_limit is not None and not time_limit > 0:
        raise InputError(f"--time-limit: expected a positive number of seconds, got {time_limit!r}")
    x = as_sign_vector(pattern, n, m)
    pat = _as_dict(x, n, m)
    end = None if time_limit is None else t0 + float(time_limit)
    if deadline is not None:
        end = deadline if end is None else min(end, deadline)
    left = (lambda: float("inf")) if end is None else (lambda: end - time.monotonic())
    rng = np.random.default_rng(seed)

    def done(status, **kw):
        return Decision(status=status, dof=n, tendons=m, seconds=time.monotonic() - t0, **kw)

    def matrix_found(B, method, attempts):
        v = check_matrix(pat, B)
        if not v.ok:
            raise SolverError(f"internal: the {method} realiser returned a matrix that fails the exact check: "
                              f"{v.problems[0]}")
        return done(MATRIX, matrix=tuple(tuple(Fraction(v) for v in r) for r in B), method=method,
                    attempts=attempts)

    gp = _gp_violation(x, n, m)
    if gp is not None:
        if not check_gp_violation(pat, *gp).ok:
            raise SolverError("internal: Grassmann–Plücker violation not confirmed by the exact check")
        return done(CERTIFICATE, gp_violation=gp, method="grassmann-plucker")
    k = 0
    while k < 1 + quick_tries and left() > 0:
        B = _attempt(x, n, m, k, rng)
        k += 1
        if B is not None:
            return matrix_found(B, "sequential" + ("" if k == 1 else f", {k} attempts"), k)
    if certificates and n >= 2 and left() > 0:
        fp = find_final_polynomial(x, n, m)
        if fp is not None:
            v = check_final_polynomial(pat, n, fp)
            if not v.ok:
                raise SolverError(f"internal: a final polynomial failed the exact check: {v.problems[0]}")
            return done(CERTIFICATE, final_polynomial=fp, method="final polynomial", attempts=k)
    stop = 1 + quick_tries + more_tries
    while k < stop and left() > 0:
        B = _attempt(x, n, m, k, rng)
        k += 1
        if B is not None:
            return matrix_found(B, f"sequential, {k} attempts", k)
    if lp_realiser and left() > 1.0:
        fn = _lp_realiser()
        r = fn(pat, n, m, objective="margin", starts=4, seed=seed, faults=0,
               time_limit=min(LP_REALISER_TIME, left()))
        if r.status == "realised":
            B, _ = _integer_matrix(r.matrix)
            return matrix_found(B, "sequential LP (synth.realise)", k)
    return done(UNDECIDED, attempts=k,
                message=f"undecided: {k} sequential attempts and the LP realiser found no matrix, "
                        "and the final-polynomial LP found no certificate" if certificates else
                        f"undecided: {k} sequential attempts found no matrix")


def _integer_matrix(M) -> tuple[list[list[int]], list[int]]:
    """Scale each row by its denominators' LCM (positive: minor signs unchanged)."""
    from synth.signs.exact import integer_rows, to_fraction
    return integer_rows([[to_fraction(v) for v in r] for r in M])
