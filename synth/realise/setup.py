"""The realiser's first stage: the validated problem in internal units (r_max = 1, t_max = 1).

:func:`parse` checks what :class:`synth.ProblemSpec` does not (the objective, the torque box,
the pattern) and builds a :class:`Setup`: plain data that every later stage reads — the
pattern as arrays, the entry bounds, the facet evaluators, the settings and the clock.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from math import comb
from typing import Callable

import numpy as np

from synth.errors import InputError
from synth.problem.design import Limits
from synth.problem.spec import ProblemSpec
from synth.realise.bounds import Bounds, make_bounds
from synth.realise.facets import Facets
from synth.realise.lp import lp_backend
from synth.realise.starts import strategy
from synth.settings import RealiseSettings
from synth.signs.combinatorics import label

#: What :func:`synth.realise` can maximise.
OBJECTIVES = ("capacity", "margin", "torque_box")


@dataclass(frozen=True)
class Setup:
    """One realisation problem, ready for the optimisers (internal units unless said)."""

    spec: ProblemSpec
    settings: RealiseSettings
    objective: str
    pattern: dict                 # sorted 0-based minor → ±1 (may be empty)
    sets: np.ndarray              # (K, n) the pattern's minors
    sig: np.ndarray               # (K,) their signs (float)
    box: np.ndarray | None        # required torque per joint (objective "torque_box")
    R: float                      # r_max (user units)
    rmin: float                   # r_min / r_max
    tmin: float                   # t_min / t_max
    delta: float                  # δ / r_max^n
    bounds: Bounds
    fixed_min: float              # smallest |b| of an entry the mask fixes (internal units)
    mask: np.ndarray | None
    fac: Facets                   # the fault-tolerant capacity rows
    fac_reach: Facets             # the same with t_min raised (the reaching surrogate)
    starts: int                   # starts that must reach the pattern's signs
    inits: tuple                  # given start matrices (flat, internal units)
    lp: object                    # the LP backend
    t0: float
    deadline: float | None
    say: Callable[[str], None]

    @property
    def n(self) -> int:
        return self.spec.n

    @property
    def m(self) -> int:
        return self.spec.m

    @property
    def faults(self) -> int:
        return self.spec.faults

    @property
    def limits(self) -> Limits:
        return self.spec.limits

    @property
    def full_pattern(self) -> bool:
        """Every minor's sign is fixed (then every tendon's side of every facet is too)."""
        return len(self.sets) == comb(self.m, self.n)

    @property
    def use_cyclic(self) -> bool:
        """The alternating-matroid start applies: no pattern, free routing, a capacity objective."""
        free_layout = self.mask is None or bool((self.mask == "*").all())
        return not self.pattern and free_layout and self.objective != "margin"

    def out_of_time(self) -> bool:
        return self.deadline is not None and time.monotonic() > self.deadline


def norm_pattern(pattern, n: int, m: int) -> dict[tuple[int, ...], int]:
    """A pattern as sorted 0-based column tuples → ±1, checked."""
    if pattern is None:
        return {}
    out = {}
    for S, s in dict(pattern).items():
        S = tuple(int(i) for i in S)
        if len(S) != n or list(S) != sorted(set(S)) or S[0] < 0 or S[-1] >= m:
            raise InputError(f"pattern: minor {S!r} must be {n} distinct increasing tendon indices in 0..{m - 1}",
                             params=("pattern",))
        if s not in (1, -1):
            raise InputError(f"pattern: sign of D{label(S, m)} must be +1 or -1, got {s!r}", params=("pattern",))
        out[S] = int(s)
    return out


def torque_box(objective: str, box, n: int) -> np.ndarray | None:
    """The required torque per joint of the torque-box objective (None for the others), checked."""
    if objective != "torque_box":
        return None
    if box is None:
        raise InputError("torque_box: objective 'torque_box' needs the required torque per joint, e.g. [1, 0.5, 0.2]",
                         params=("torque_box",))
    b = np.asarray(box, dtype=float).ravel()
    if b.shape != (n,) or not np.all(np.isfinite(b)) or (b < 0).any() or not (b > 0).any():
        raise InputError(f"torque_box: give {n} finite non-negative torques, not all zero; got {box!r}",
                         params=("torque_box",))
    return b


def start_matrices(initial, n: int, m: int) -> np.ndarray:
    """Given start matrices as (k, n·m) floats: one n × m matrix or several ((k, n, m), or flat), finite."""
    try:
        x = np.asarray(initial, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"initial: expected {n} × {m} matrices of numbers", params=("initial",)) from None
    if x.size == 0 or not (x.shape[-2:] == (n, m) or x.shape[-1:] == (n * m,)):
        raise InputError(f"initial: expected one or more {n} × {m} matrices, got an array of shape {x.shape}",
                         params=("initial",))
    if not np.isfinite(x).all():
        raise InputError("initial: the start matrices must be finite", params=("initial",))
    return x.reshape(-1, n * m)


def parse(pattern, spec: ProblemSpec, *, objective: str, box, starts: int, initial,
          settings: RealiseSettings, progress: Callable[[str], None] | None, t0: float) -> Setup:
    """Check the realiser's own arguments and put the problem in internal units."""
    n, m = spec.n, spec.m
    if objective not in OBJECTIVES:
        raise InputError(f"objective: must be one of {', '.join(OBJECTIVES)}, got {objective!r}",
                         params=("objective",))
    box = torque_box(objective, box, n)
    pat = norm_pattern(pattern, n, m)
    mask = spec.mask
    lp = lp_backend(settings.lp_backend)
    for s in settings.starts.strategies:      # an unknown start strategy is an error before any work
        strategy(s)
    R = spec.limits.radius_max
    rmin = spec.limits.radius_min / R
    tmin = spec.limits.tension_min / spec.limits.tension_max
    bounds, fixed_min = make_bounds(n, m, rmin, mask, settings.mask_min_fraction)
    inits = [] if initial is None else list(start_matrices(initial, n, m))
    return Setup(
        spec=spec, settings=settings, objective=objective, pattern=pat,
        sets=np.array(list(pat.keys()), dtype=np.int64).reshape(-1, n),
        sig=np.array(list(pat.values()), dtype=float), box=box, R=R, rmin=rmin, tmin=tmin,
        delta=spec.delta / R ** n, bounds=bounds, fixed_min=fixed_min, mask=mask,
        fac=Facets(n, m, spec.faults, tmin, 1.0, box),
        fac_reach=Facets(n, m, spec.faults, max(tmin, settings.surrogate_tmin), 1.0, box),
        starts=max(1, int(starts)), inits=tuple(np.clip(x0 / R, bounds.lo, bounds.hi) for x0 in inits), lp=lp,
        t0=t0, deadline=None if spec.time_limit is None else t0 + spec.time_limit,
        say=progress or (lambda s: None))
