"""Tuning settings of every stage, with their defaults: frozen dataclasses, in one place.

Pass them explicitly; change one field with :func:`dataclasses.replace`::

    from dataclasses import replace
    from synth.settings import RealiseSettings
    fast = replace(RealiseSettings(), max_iter=25)
    fast = RealiseSettings().with_(lp_backend="cvxpy", polish=replace(RealiseSettings().polish, iters=0))

Nothing here changes *what* is true of a result (every design is re-verified
exactly whatever the settings); they change how hard the optimisers try and
in what order. Internal units of the realiser: the matrix is scaled so that
r_max = 1 and t_max = 1, and δ is the minor margin.

Numerical tolerances (thresholds that decide "zero", "converged", "spans")
are in :mod:`synth.tolerances`, each with the reason for its value.

>>> RealiseSettings().trust.rho_start, ScreeningSettings().keep, SolveSettings().max_classes
(0.3, 3, 60)
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable


class _With:
    def with_(self, **changes: Any):
        """A copy with some fields changed (:func:`dataclasses.replace`)."""
        return replace(self, **changes)


# ------------------------------------------------------------------ realise
@dataclass(frozen=True)
class TrustRegion(_With):
    """The trust-region sequential LP of :mod:`synth.realise.slp` (radius in entries, units of r_max)."""

    #: Radius of the first step.
    rho_start: float = 0.3
    #: The SLP stops when the radius falls below this (no step of this size improves).
    rho_min: float = 1e-5
    #: Largest radius (the entries live in [-1, 1]: a larger box changes nothing).
    rho_max: float = 1.0
    #: A step is accepted when the true improvement is at least this fraction of the predicted one.
    eta_accept: float = 0.05
    #: ... and the radius doubles (``grow``) when the ratio is above this and the step reached the edge.
    eta_grow: float = 0.6
    #: ... and halves (``shrink_poor``) when the ratio is below this.
    eta_poor: float = 0.25
    #: Radius factors: after a very good step at the edge, a poor but accepted one, a rejected step,
    #: and an LP that failed or a step that broke a constraint.
    grow: float = 2.0
    shrink_poor: float = 0.5
    shrink_reject: float = 0.35
    shrink_fail: float = 0.25
    #: A step "reached the edge" when its largest entry change is at least this fraction of the radius.
    edge: float = 0.9
    #: With no predicted gain, the model's optimum is interior (converged) when the step is below this
    #: fraction of the (shrunk) radius.
    interior: float = 0.5
    #: Cap on the linearised rows per LP: objective rows and constraint rows. The rows that could be
    #: active within the trust region are taken first; all rows are checked exactly at every trial
    #: point, so a capped row can only cause a rejection.
    max_obj_rows: int = 120
    max_con_rows: int = 400
    #: Gradients are computed for this many times the cap of lowest-valued rows.
    preselect: int = 4
    #: Phase 2 stops when the objective gained less than ``rel_stall`` (relative) over the last
    #: ``stall_iters`` accepted steps.
    stall_iters: int = 6
    rel_stall: float = 1e-4
    #: The feasibility phase gives up when its merit gained less than ``feas_stall_gain`` of the cap
    #: (per minor) over ``feas_stall`` iterations: a new start is cheaper.
    feas_stall: int = 12
    feas_stall_gain: float = 1e-3
    #: Facet rows are split by failure set over the f + split_extra largest facing contributions
    #: (:meth:`synth.realise.facets.Facets.evaluate_split`); 0 keeps one row per facet.
    split_extra: int = 2


@dataclass(frozen=True)
class PolishSettings(_With):
    """The second-order polish (SLSQP, :mod:`synth.realise.sqp`)."""

    #: The polish: a name of :data:`synth.realise.sqp.POLISHERS` ("slsqp") or a function with the
    #: signature of :func:`synth.realise.sqp.sqp_polish`.
    method: str | Callable = "slsqp"
    #: Per start, with every minor's sign given: SLSQP iterations per round (0: no polish), rounds
    #: (the frozen rows are re-read after each).
    iters: int = 100
    rounds: int = 2
    #: The best start of a full run (``max_iter`` >= ``final_after_iter``) is polished once more,
    #: ``final_rounds`` rounds of ``final_iters`` iterations, unless its start was already polished
    #: to convergence (every minor's sign given and ``iters`` >= ``converged_iters``).
    final_rounds: int = 3
    final_iters: int = 200
    final_after_iter: int = 100
    converged_iters: int = 100
    #: Without a pattern, the final polish fixes the signs of the minors below ``near`` · δ.
    near: float = 4.0
    #: At most this many of the lowest facet rows; with every minor's sign fixed, every failure set
    #: of every facet when there are at most ``all_rows``.
    rows: int = 600
    all_rows: int = 20_000
    #: The polish may use entries anywhere in the limits: its box has this radius (units of r_max).
    box: float = 2.0


@dataclass(frozen=True)
class RoundingSettings(_With):
    """How the best float matrix becomes an exact one (:mod:`synth.realise.rounding`)."""

    #: Decimals tried, fewest first (of r_max); after them each float's own shortest decimal
    #: (the float itself, which loses nothing).
    digits: tuple[int, ...] = tuple(range(1, 16))
    #: Rounding may cost at most this fraction of the optimised objective (0: none; the exact
    #: matrix's figures are the ones reported).
    loss: float = 0.0
    #: Snapping entries a few ulps inside ±r_max onto it (and nothing else) may cost this fraction:
    #: the float evaluation error of the capacity itself, so that 1 − 10⁻¹⁶ can become 1.
    snap_loss: float = 1e-14
    #: Entries below this (units of r_max) are tried as exact zeros (a tendon that skips the joint).
    snap_zero: float = 2e-3
    #: Entries within this of ±r_max are tried at ±r_max exactly first (an optimiser stops a few
    #: ulps inside an active bound: 0.9999999999999998 is meant to be 1).
    snap_bound: float = 1e-9


@dataclass(frozen=True)
class StartSettings(_With):
    """Where the realiser starts (:mod:`synth.realise.starts`)."""

    #: Start generators, tried in order until enough starts have reached the pattern's signs: names
    #: of :data:`synth.realise.starts.STRATEGIES` or callables ``(setup, offset) -> iterable of flat
    #: start matrices`` (internal units; ``offset``: starts produced before this generator).
    #: "given": the ``initial`` matrices; "cyclic": the alternating-matroid start (no pattern, free
    #: routing, capacity objectives); "random": seeded random matrices.
    strategies: tuple[str | Callable, ...] = ("given", "cyclic", "random")
    #: A start whose signs cannot be reached is replaced by a new one, up to this many times ``starts``.
    tries: int = 4
    #: Random starts: magnitudes uniform in [max(r_min, magnitude_min), 1], random signs.
    magnitude_min: float = 0.2
    #: :func:`synth.realise.feasible_starts` (batched Gauss–Newton to the pattern's signs): target
    #: |D_S| (at least ``gn_target_margins`` · δ), largest change of an entry per step, steps; a start
    #: is kept when every |D_S| >= ``gn_keep_margins`` · δ.
    gn_target: float = 0.2
    gn_target_margins: float = 4.0
    gn_keep_margins: float = 2.0
    gn_rho: float = 0.3
    gn_iters: int = 40


@dataclass(frozen=True)
class RealiseSettings(_With):
    """Everything :func:`synth.realise` can be tuned by (see the module docstring)."""

    #: LPs per phase and start (the SLP iterations).
    max_iter: int = 200
    trust: TrustRegion = field(default_factory=TrustRegion)
    polish: PolishSettings = field(default_factory=PolishSettings)
    rounding: RoundingSettings = field(default_factory=RoundingSettings)
    starts: StartSettings = field(default_factory=StartSettings)
    #: The LP path of the SLP: "clarabel" hands the small dense LPs straight to Clarabel; "cvxpy"
    #: goes through DPP-compiled cvxpy problems (same LPs, same solver; the tests check both agree).
    #: cvxpy's per-solve canonicalisation costs more than the ~1 ms solve, so the direct path is
    #: several times faster. See :data:`synth.realise.lp.LP_BACKENDS`.
    lp_backend: str = "clarabel"
    #: Entries a routing mask fixes to + or − are kept at least this fraction of r_max from zero when
    #: no radius_min is given (a routed tendon has a pulley of nonzero radius).
    mask_min_fraction: float = 1e-2
    #: While B is not yet f-fault tolerant the capacity is optimised on a surrogate with t_min raised
    #: to ``surrogate_tmin`` · t_max, until the fault-tolerant capacity exceeds ``reach_ft``; the
    #: surrogate (a ratio in [-1, 1]) must exceed ``reach_ratio`` before phase 2 starts.
    surrogate_tmin: float = 0.1
    reach_ft: float = 1e-3
    reach_ratio: float = 1e-3
    #: Phase 1 aims at |D_S| >= feasibility_target · δ (a cushion for phase 2's linearisation);
    #: phase 2 and the polish keep σ·D_S >= keep_shift · δ in their models and accept only points
    #: with σ·D_S >= accept_shift · δ (SLSQP meets constraints only to its tolerance).
    feasibility_target: float = 1.5
    keep_shift: float = 1.02
    accept_shift: float = 1.01


# ------------------------------------------------------------------ search
@dataclass(frozen=True)
class SearchSettings(_With):
    """The pattern search (:func:`synth.enumerate_patterns`)."""

    #: Patterns kept in ``PatternSearch.patterns`` when no ``limit`` is given (the count is always complete).
    pattern_list_cap: int = 10_000
    #: Seconds left before a time limit below which the orbit search does not load the compiled orbit
    #: kernel (about 1 s from numba's disk cache, a few seconds to compile) and uses numpy instead, so
    #: that ``time_limit`` is honoured.
    kernel_load_margin: float = 10.0
    #: Seconds of numpy orbit searches after which the compiled kernel is loaded (when it is not loaded
    #: already). Loading costs about 0.4 s even from numba's disk cache, more than a whole small
    #: classification in numpy ((3, 7, 1): 30 classes, 0.3 s), so small searches never pay it and large
    #: ones pay it once, after at most this much time (a rent-or-buy rule: never worse than 2x the better).
    kernel_switch_after: float = 0.4
    #: Above this many tendons the paper criterion's classes use the global sign only (m! renumberings).
    paper_subgroup_max: int = 8


# ------------------------------------------------------------------ bound
@dataclass(frozen=True)
class BoundSettings(_With):
    """:func:`synth.minimum_tendons`: how hard each pattern found is realised.

    A pattern gets up to ``attempts`` realisations (objective "margin"), the k-th (from 0) with
    ``starts`` · (k + 1) starts, seed + ``seed_stride`` · k, and at most ``attempt_time`` seconds.
    """

    attempts: int = 3
    starts: int = 8
    seed_stride: int = 1000
    attempt_time: float = 120.0
    realise: RealiseSettings = field(default_factory=RealiseSettings)


# ------------------------------------------------------------------ solve
@dataclass(frozen=True)
class ScreeningSettings(_With):
    """The screening schedule of :func:`synth.solve` when there are many pattern classes.

    With more than ``above`` classes each is first screened by ``starts`` short float run(s) (from
    :func:`synth.realise.feasible_starts`, at most ``iters`` LPs per phase and ``sqp_iters``
    iterations of one SQP round; not rounded or checked: a ranking), the ``keep2`` best get a second
    short run, and only the ``keep`` best are optimised in full and checked exactly, each from its
    screening matrix and ``refine_starts`` − 1 new starts; the best class then runs once more from
    ``winner_starts`` new starts (a class can have several local optima). The ranking is a
    heuristic: a class ranked below its true place is not optimised in full.
    """

    above: int = 6
    iters: int = 25
    sqp_iters: int = 10
    keep: int = 3
    starts: int = 1
    refine_starts: int = 1
    keep2: int = 8
    winner_starts: int = 1


@dataclass(frozen=True)
class SolveSettings(_With):
    """:func:`synth.solve`: when to search patterns, the screening schedule, and the stages' settings."""

    #: Pattern enumeration is attempted only up to this many n×n minors (C(m, n)): beyond it the
    #: SAT encodings grow past what finishes in seconds, and the matrix is optimised directly.
    search_max_minors: int = 56
    #: At most this many classes are realised one by one; with more, direct optimisation.
    max_classes: int = 60
    #: Seconds given to the pattern search (it returns what it has found by then); with a time limit,
    #: at most ``search_share`` of what is left, and at least ``search_min`` seconds.
    search_time: float = 20.0
    search_share: float = 0.3
    search_min: float = 0.5
    #: Random starts per class by size when none are asked: (largest n·m, starts), first match;
    #: ``starts_large`` above the last.
    starts_by_size: tuple[tuple[int, int], ...] = ((40, 4), (80, 3))
    starts_large: int = 2
    #: Seconds a stage is given at least, however little of the time limit is left.
    min_stage_time: float = 0.05
    screening: ScreeningSettings = field(default_factory=ScreeningSettings)
    realise: RealiseSettings = field(default_factory=RealiseSettings)
    search: SearchSettings = field(default_factory=SearchSettings)

    def default_starts(self, n: int, m: int) -> int:
        """Random starts per class for an n × m problem when none are asked."""
        for size, k in self.starts_by_size:
            if n * m <= size:
                return k
        return self.starts_large
