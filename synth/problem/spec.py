"""The problem, validated once: sizes, faults, limits, margin, routing, seed and time limit.

A :class:`ProblemSpec` is built once (by the CLI from its flags, or by a caller)
and passed down to :func:`synth.solve`, :func:`synth.enumerate_patterns`,
:func:`synth.realise` and :func:`synth.minimum_tendons`; none of them checks
these values again. There is one set of rules, with one wording:

- ``n`` (joints) is a whole number >= 1;
- ``m`` (tendons) is a whole number >= n + 1 wherever a design is asked for:
  n tendons can never positively span the n joint torques, so at least one
  more is needed (``m`` is None only for "how many tendons?", i.e.
  :func:`synth.minimum_tendons`, which bounds the search by ``max_tendons``);
- ``faults`` is a whole number >= 0 with m − faults >= n + 1 (after any
  ``faults`` breaks at least n + 1 tendons remain);
- ``limits``: tensions 0 <= tension_min < tension_max, radii
  0 <= radius_min <= radius_max (radius_max defaults to 1 for a design), moment arms
  between 1e-15 and 1e15 (``MIN_ENTRY``, ``MAX_ENTRY``) and radius_max^n a float;
- ``margin`` (δ) is a finite number >= 0, or None for 1 % of radius_max^n;
- ``routing`` is a mask with one row per joint and one of + - 0 * per tendon
  (kept as the text ``"+0-;++*;..."``);
- ``seed`` is a whole number >= 0; ``time_limit`` is a number of seconds > 0 or None.

Errors are :class:`synth.errors.InputError` whose message starts with the
parameter's name (``margin: must be ...``) and whose ``params`` list the
parameters it names; the CLI shows its flags instead
(:func:`synth.cli.common.flag_message`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.problem.design import MAX_ENTRY, MIN_ENTRY, Limits

#: The default minor margin δ is this fraction of radius_max^n: far enough from zero that
#: rounding the entries to 2–3 decimals cannot flip a sign.
DEFAULT_MARGIN_FRACTION = 1e-2
#: |log(radius_max^n)| must stay below this: the minors (and δ) are of size radius_max^n, and
#: doubles hold e^±708 (about 1e±307) before they overflow or lose all precision.
MAX_LOG_MINOR = 708.0
#: radius_max of a design when the limits leave it open (the margin and the capacity are
#: measured against it).
DEFAULT_RADIUS_MAX = 1.0


def _bad(param: str, text: str, *also: str) -> InputError:
    return InputError(f"{param}: {text}", params=(param,) + also)


def _whole(v: Any) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def check_whole(param: str, v: Any, low: int = 0) -> int:
    """``v`` as an int, or an :class:`InputError` naming ``param`` (whole number >= ``low``)."""
    if not _whole(v) or v < low:
        raise _bad(param, f"expected a whole number >= {low}, got {v!r}")
    return int(v)


def check_choice(param: str, v: Any, choices) -> str:
    """``v`` if it is one of ``choices``, else an :class:`InputError` naming ``param``."""
    if v not in choices:
        raise _bad(param, f"expected one of {', '.join(map(str, choices))}, got {v!r}")
    return v


def check_sizes(n: Any, m: Any, faults: Any) -> None:
    """The size rules of a design problem (see the module docstring)."""
    if not _whole(n) or n < 1:
        raise _bad("n", f"the number of joints must be a whole number >= 1, got {n!r}")
    if not _whole(m) or m < n + 1:
        raise _bad("m", f"a {n}-joint manipulator needs at least {n + 1} tendons (n tendons never positively "
                        f"span the joint torques), got {m!r}")
    if not _whole(faults) or faults < 0:
        raise _bad("faults", f"expected a whole number >= 0, got {faults!r}")
    if m - faults < n + 1:
        raise _bad("faults", f"{faults} is impossible with {m} tendons and {n} joints: after {faults} breaks fewer "
                             f"than {n + 1} tendons remain (at most {m - n - 1} faults, or more tendons)")


def parse_routing(routing, n: int, m: int, param: str = "routing") -> np.ndarray | None:
    """A routing mask as an (n, m) array of '+', '-', '0', '*'.

    Accepts ``"+0-;++0;..."`` (rows by ';', entries + - 0 *, spaces
    ignored) or a nested list of such characters.

    >>> parse_routing("+*;0-", 2, 2).tolist()
    [['+', '*'], ['0', '-']]
    """
    if routing is None:
        return None
    if isinstance(routing, np.ndarray):
        rows = [list(map(str, r)) for r in routing.tolist()]
    elif isinstance(routing, str):
        text = routing.strip()
        if not text:
            raise _bad(param, "empty mask; give one row per joint separated by ';', e.g. \"+*-;0++\"")
        rows = [list(r.replace(" ", "").replace(",", "")) for r in text.replace("\n", ";").split(";") if r.strip()]
    else:
        rows = [[str(c) for c in r] for r in routing]
    if len(rows) != n:
        raise _bad(param, f"the mask has {len(rows)} row(s) but there are {n} joints; "
                          f"give one row per joint separated by ';'")
    for i, r in enumerate(rows):
        if len(r) != m:
            raise _bad(param, f"row {i + 1} has {len(r)} entries but there are {m} tendons; "
                              f"give one of + - 0 * per tendon")
        bad = [c for c in r if c not in "+-0*"]
        if bad:
            raise _bad(param, f"row {i + 1} has {bad[0]!r}; entries must be + (tendon on the positive "
                              f"side), - (negative side), 0 (does not cross the joint) or * (free)")
    return np.array(rows, dtype="<U1")


@dataclass(frozen=True)
class ProblemSpec:
    """A validated design problem (see the module docstring for the rules).

    Parameters
    ----------
    n : joints.
    m : tendons (None: the fewest tendons are asked for, up to ``max_tendons``).
    faults : broken tendons the design must survive (default 1).
    limits : tension and pulley-radius limits (radius_max None becomes 1).
    margin : δ, the smallest |D_S| on the minors whose signs are fixed (None: 1 % of radius_max^n).
    routing : routing mask ``"+0-;++*;..."`` (rows: joints; + - 0 * per tendon) or None.
    seed : random starts are reproducible for a seed.
    time_limit : seconds for the whole run, or None.
    max_tendons : with ``m`` None, the largest number of tendons tried (default n + 2·faults + 6).
    topology : a :class:`synth.problem.topology.Topology` or its text form
        (``"wrist:2 > (index:4[7], thumb:5[8])"``): sets n, and with tendons m and the routing mask.

    Raises
    ------
    InputError : naming the parameter (``e.params``) and what was expected.

    Examples
    --------
    >>> p = ProblemSpec(3, 7, margin=0.02, routing="+*-****;*******;*******")
    >>> p.delta, p.mask.shape, p.limits.radius_max
    (0.02, (3, 7), 1.0)
    >>> ProblemSpec(3, 3)
    Traceback (most recent call last):
    ...
    synth.errors.InputError: m: a 3-joint manipulator needs at least 4 tendons (n tendons never positively span the joint torques), got 3
    """

    n: int
    m: int | None = None
    faults: int = 1
    limits: Limits = field(default_factory=lambda: Limits(radius_max=DEFAULT_RADIUS_MAX))
    margin: float | None = None
    routing: str | None = None
    seed: int = 0
    time_limit: float | None = None
    max_tendons: int | None = None
    topology: Any = None

    def __post_init__(self):
        if self.topology is not None:
            self._take_topology()
        n, m, faults = self.n, self.m, self.faults
        if m is None:
            if not _whole(n) or n < 1:
                raise _bad("n", f"the number of joints must be a whole number >= 1, got {n!r}")
            check_whole("faults", faults)
            mt = n + 2 * faults + 6 if self.max_tendons is None else self.max_tendons
            if not _whole(mt) or mt < n + 1:
                raise _bad("max_tendons", f"must be a whole number >= n + 1 = {n + 1}, got {mt!r}", "n")
            object.__setattr__(self, "max_tendons", int(mt))
            if self.routing is not None:
                raise _bad("routing", "a routing mask needs the number of tendons (m)")
        else:
            check_sizes(n, m, faults)
            object.__setattr__(self, "m", int(m))
        object.__setattr__(self, "n", int(n))
        object.__setattr__(self, "faults", int(faults))
        if not isinstance(self.limits, Limits):
            raise _bad("limits", f"expected a synth.Limits, got {type(self.limits).__name__}")
        lim = self.limits if self.limits.radius_max is not None else replace(self.limits,
                                                                              radius_max=DEFAULT_RADIUS_MAX)
        lim = lim.validate("", as_params=True)
        lim = Limits(float(lim.tension_min), float(lim.tension_max), float(lim.radius_min), float(lim.radius_max))
        if not MIN_ENTRY <= lim.radius_max <= MAX_ENTRY:
            raise _bad("radius_max", f"moment arms must lie between {MIN_ENTRY:g} and {MAX_ENTRY:g} (change the "
                                     f"length unit), got {lim.radius_max:g}")
        if lim.radius_min and lim.radius_min < MIN_ENTRY:
            raise _bad("radius_min", f"a nonzero moment arm is at least {MIN_ENTRY:g} (use 0 for no lower limit), "
                                     f"got {lim.radius_min:g}")
        if abs(self.n * math.log(lim.radius_max)) > MAX_LOG_MINOR:
            raise _bad("radius_max", f"radius_max^n = {lim.radius_max:g}^{self.n} is beyond the float range "
                                     "(the minors are of that size); change the length unit", "n")
        object.__setattr__(self, "limits", lim)
        if self.margin is not None:
            if not _number(self.margin) or not math.isfinite(self.margin) or self.margin < 0:
                raise _bad("margin", f"must be a finite number >= 0, got {self.margin!r}")
            object.__setattr__(self, "margin", float(self.margin))
        if self.routing is not None:
            mask = parse_routing(self.routing, self.n, self.m)
            object.__setattr__(self, "routing", ";".join("".join(r) for r in mask.tolist()))
        object.__setattr__(self, "seed", check_whole("seed", self.seed))
        if self.time_limit is not None:
            if not _number(self.time_limit) or not self.time_limit > 0:
                raise _bad("time_limit", f"expected a positive number of seconds, got {self.time_limit!r}")
            object.__setattr__(self, "time_limit", float(self.time_limit))

    def _take_topology(self) -> None:
        """``topology`` (text or :class:`synth.problem.topology.Topology`) sets n, m and the routing."""
        from synth.problem.topology import Topology, parse_topology
        t = parse_topology(self.topology) if isinstance(self.topology, str) else self.topology
        if not isinstance(t, Topology):
            raise _bad("topology", f"expected a topology text or a synth Topology, got {type(t).__name__}")
        if self.routing is not None and (not t.m or parse_routing(self.routing, t.n, t.m).tolist()
                                         != parse_routing(t.routing(), t.n, t.m).tolist()):
            raise _bad("routing", "give a routing mask or a topology, not both (the topology sets the mask)",
                       "topology")
        if _whole(self.n) and self.n != t.n:
            raise _bad("n", f"the topology has {t.n} joints, got n = {self.n}", "topology")
        object.__setattr__(self, "topology", t)
        object.__setattr__(self, "n", t.n)
        if self.m is not None and t.m and self.m != t.m:
            raise _bad("m", f"the topology has {t.m} tendons, got m = {self.m}", "topology")
        if t.m:
            object.__setattr__(self, "m", t.m)
            object.__setattr__(self, "routing", t.routing())

    @property
    def delta(self) -> float:
        """The minor margin δ in use: ``margin``, or 1 % of radius_max^n."""
        if self.margin is not None:
            return self.margin
        return DEFAULT_MARGIN_FRACTION * self.limits.radius_max ** self.n

    @property
    def mask(self) -> np.ndarray | None:
        """The routing mask as an (n, m) array of '+', '-', '0', '*' (None: every entry free)."""
        return None if self.routing is None else parse_routing(self.routing, self.n, self.m)

    def with_size(self, m: int) -> "ProblemSpec":
        """The same problem with ``m`` tendons (for searches over m)."""
        return replace(self, m=m, max_tendons=None)


def as_problem(problem, m=None, *, limits: Limits | None = None, **given) -> ProblemSpec:
    """``problem`` itself when it is a :class:`ProblemSpec`, else one built from ``n = problem``.

    The library functions take either a spec or its fields (``solve(3, 7, margin=0.02)``);
    a field left at None keeps its default. ``tension_min``, ``tension_max``, ``radius_min``
    and ``radius_max`` override the matching fields of ``limits``. Giving fields beside a spec
    is an error (the spec is the one place they are set).

    >>> as_problem(2, 5, radius_max=2.0).limits.radius_max
    2.0
    """
    flat = {k: given.pop(k) for k in ("tension_min", "tension_max", "radius_min", "radius_max") if k in given}
    flat = {k: v for k, v in flat.items() if v is not None}
    given = {k: v for k, v in given.items() if v is not None}
    if isinstance(problem, ProblemSpec):
        extra = sorted(set(given) | set(flat) | ({"m"} if m is not None else set())
                       | ({"limits"} if limits is not None else set()))
        if extra:
            raise InputError(f"{extra[0]}: set in the ProblemSpec, not beside it (dataclasses.replace(spec, ...))",
                             params=tuple(extra))
        return problem
    lim = Limits(radius_max=DEFAULT_RADIUS_MAX) if limits is None else limits
    if flat:
        lim = replace(lim, **flat)
    return ProblemSpec(problem, m, limits=lim, **given)
