"""The atlas inside ``synth solve``: skip classes no matrix has, start from a realising matrix.

:func:`screen_candidates` decides each class representative solve is about to
realise (quick stages only: column-by-column attempts and the final-polynomial
LP, no long searches — an undecided class is simply kept for solve's own
realiser). A refuted class is dropped with its reason; a realised one brings
its exact integer matrix, scaled into the radius limit (a positive scale keeps
every minor's sign), as the first start of the optimisation.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from synth.atlas.decide import CERTIFICATE, MATRIX, Decision, decide
from synth.signs.combinatorics import minor_index

#: Seconds for one class inside solve (quick stages only).
SOLVE_CLASS_TIME = 3.0
#: Random column-by-column attempts inside solve, after the first and before the final-polynomial LP.
SOLVE_QUICK_TRIES = 6
#: ... and after it (solve's own realiser takes over for what is still undecided).
SOLVE_MORE_TRIES = 20


@dataclass
class Screen:
    """Outcome of :func:`screen_candidates`: indices kept, refuted (index, decision), starts by index."""

    kept: list = field(default_factory=list)
    refuted: list = field(default_factory=list)
    starts: dict = field(default_factory=dict)
    decisions: dict = field(default_factory=dict)
    seconds: float = 0.0

    def note(self) -> str:
        r = sum(1 for d in self.decisions.values() if d.status == MATRIX)
        return (f"atlas: {r} class(es) realised exactly, {len(self.refuted)} refuted and skipped"
                + (f", {len(self.decisions) - r - len(self.refuted)} undecided (kept)"
                   if len(self.decisions) - r - len(self.refuted) else "")
                + f" ({self.seconds:.2f} s)")


def is_full_pattern(p: dict, n: int, m: int) -> bool:
    return len(p) == minor_index(n, m).size and all(v in (1, -1) for v in p.values())


def screen_candidates(candidates, n: int, m: int, *, radius_max: float = 1.0, deadline: float | None = None,
                      with_starts: bool = True, seed: int = 0) -> Screen:
    """Decide the full uniform patterns among ``candidates`` quickly (others are kept untouched, and so
    are patterns that are not chirotopes: solve reports those itself)."""
    t0 = time.monotonic()
    sc = Screen()
    for i, p in enumerate(candidates):
        if not is_full_pattern(p, n, m) or (deadline is not None and time.monotonic() >= deadline):
            sc.kept.append(i)
            continue
        d: Decision = decide(p, n, m, time_limit=SOLVE_CLASS_TIME, deadline=deadline, seed=seed + i,
                             quick_tries=SOLVE_QUICK_TRIES, more_tries=SOLVE_MORE_TRIES, lp_realiser=False)
        if d.gp_violation is not None:      # not a chirotope: solve's own checks report it
            sc.kept.append(i)
            continue
        sc.decisions[i] = d
        if d.status == CERTIFICATE:
            sc.refuted.append((i, d))
            continue
        sc.kept.append(i)
        if d.status == MATRIX and with_starts:
            B = np.array([[float(v) for v in r] for r in d.matrix])
            sc.starts[i] = B * (float(radius_max) / np.abs(B).max())
    sc.seconds = time.monotonic() - t0
    return sc


@dataclass
class SolvePlan:
    """What solve does after the atlas: the candidates left, their starts (by new index), a note,
    and, when every candidate is refuted, the message saying why nothing can be built."""

    candidates: list
    starts: dict
    note: str
    refusal: str | None = None


#: A refusal lists every row of the final polynomial up to this many (else the first ones).
REFUSAL_ROWS = 20
_INDENT = "\n" + " " * 20          # under the value column of synth solve's report


def refusal_message(d: Decision, m: int) -> str:
    """Why a refuted pattern cannot be built, for a reader: the final polynomial's rows as
    inequalities between products of minors, and why together they are impossible."""
    from synth.atlas.decide import certificate_lines
    if d.final_polynomial is None:
        return "this sign pattern cannot be built: " + d.reason()
    k = len(d.final_polynomial)
    rows = certificate_lines(d, m, limit=k if k <= REFUSAL_ROWS else 12)
    numbered = [f"  {i + 1:>2}. {r}" if not r.startswith("…") else f"      {r}" for i, r in enumerate(rows)]
    text = [
        f"this sign pattern cannot be built: no real matrix has these {d.dof}x{d.dof} minor signs.",
        "Proof (a biquadratic final polynomial, checked exactly in integer arithmetic):",
        "in a matrix with these signs, each three-term Grassmann–Plücker relation",
        "D_Aab·D_Acd − D_Aac·D_Abd + D_Aad·D_Abc = 0 has two terms of one sign and one of",
        "the other, so that odd term is, in absolute value, the sum of the other two and",
        f"larger than each. {k} such relations give:",
        *numbered,
        "Multiply the inequalities" + (" (\"w ×\": raised to the power w)" if any(
            w != 1 for _, w in d.final_polynomial.rows) else "") + ": every minor occurs",
        "equally often on both sides, so the product says X > X — impossible.",
    ]
    if k > REFUSAL_ROWS:
        text.append(f"(all {k} rows: synth.atlas.decide(pattern, {d.dof}, {m}); docs/atlas.md shows how to "
                    "write them to a file that synth certify re-checks)")
    return _INDENT.join(text)


def screen_plan(candidates, n: int, m: int, *, given: bool, radius_max: float = 1.0,
                deadline: float | None = None, with_starts: bool = True, seed: int = 0) -> SolvePlan:
    """:func:`screen_candidates` as solve needs it: refuted classes removed, starts re-indexed."""
    sc = screen_candidates(candidates, n, m, radius_max=radius_max, deadline=deadline,
                           with_starts=with_starts, seed=seed)
    kept = [candidates[i] for i in sc.kept]
    starts = {k: sc.starts[i] for k, i in enumerate(sc.kept) if i in sc.starts}
    refusal = None
    if not kept and sc.refuted:
        d = sc.refuted[0][1]
        refusal = (refusal_message(d, m) if given else
                   f"every one of the {len(sc.refuted)} class(es) is refuted: no real matrix has their signs "
                   f"(first: {d.reason()})")
    return SolvePlan(kept, starts, sc.note() if sc.decisions else "", refusal)


def apply_to_plan(plan, spec, deadline: float | None = None):
    """``synth solve``'s hook: the plan with refuted classes removed and the atlas's starts attached,
    or (every candidate refuted) the plan with status ``not_realisable`` and the reason.

    Starts are attached only without a routing mask and a minimum radius (the atlas's matrix knows
    neither); the plan's candidates are kept unchanged when solve ends here (they are reported).
    """
    from dataclasses import replace

    from synth.status import Status
    n, m = spec.n, spec.m
    lim = spec.limits
    with_starts = getattr(spec, "mask", None) is None and not (lim.radius_min or 0)
    sp = screen_plan(plan.candidates, n, m, given=plan.method == "given", radius_max=lim.radius_max or 1.0,
                     deadline=deadline, with_starts=with_starts, seed=getattr(spec, "seed", 0) or 0)
    note = plan.note + ("; " + sp.note if sp.note else "")
    if sp.refusal is not None:
        return replace(plan, note=note, status=Status.NOT_REALISABLE, message=sp.refusal)
    return replace(plan, candidates=sp.candidates, starts=sp.starts, note=note)
