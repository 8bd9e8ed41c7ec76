"""Enumerate minor-sign patterns: every pattern a criterion accepts, counted and classified.

The constraints come from :mod:`synth.search.encoding`, the solvers from
:mod:`synth.search.backends`. Enumeration. ``plain``: solve, block the projection of the model
onto the sign variables, repeat — every labelled pattern once. ``orbits`` (exact criterion,
default): the criterion is invariant under the group G = S_m × {±1} (tendon renumbering, global
sign), so classes are enumerated instead. Lex-leader constraints (D_{1…n} > 0 and x ≤ gx,
x ≤ −gx for every transposition and every product of two disjoint transpositions g, keys read in
colex minor order) keep at least the smallest member of each orbit; when the solver returns a
pattern, a pruned search over partial renumberings
(:meth:`synth.signs.symmetry.SymmetryGroup.analyse`) finds its canonical form, its stabiliser
and every image that satisfies the lex-leader constraints, and all of those are blocked, so each
class costs one solver call. The labelled count is Σ |G| / |stabiliser|.

Also here: the paper's criterion against the exact one (:func:`compare_with_paper`).
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from math import comb
from typing import Any

import numpy as np

from synth.criteria.generate import (
    paper_formula,
    paper_variables,
)
from synth.errors import InputError, SolverError
from synth.problem.spec import (
    ProblemSpec,
    as_problem,
    check_choice,
    check_sizes,
    check_whole,
)
from synth.search.backends import BACKENDS, Z3Backend, make_backend
from synth.search.encoding import Encoding, encode, encode_exact, encode_paper, masked
from synth.settings import SearchSettings
from synth.signs.chirotope import gp_relations, hyperplane_sides
from synth.signs.combinatorics import label, minor_index, parse_label

CRITERIA = ("paper", "exact")
METHODS = ("auto", "plain", "orbits")


@dataclass(frozen=True)
class PatternSearch:
    """All patterns a criterion accepts (or what was found before a limit).

    ``variables``: sorted 0-based minors; ``patterns``: labelled patterns
    (minor → ±1), at most ``limit`` (or ``SearchSettings.pattern_list_cap``); ``count``: labelled
    patterns found (a pattern and its negation counted apart, as the paper
    counts); ``classes``: classes up to symmetry among them;
    (None when not computed: exact criterion above 9 tendons);
    ``representatives``: one per class (exact criterion: the lexicographically
    smallest image, D_{1…n} > 0 first; paper criterion, which is not symmetric:
    the class's first pattern found); ``complete``: the solver proved there are no more.
    """

    criterion: str
    dof: int
    tendons: int
    faults: int
    variables: list
    patterns: list
    count: int
    classes: int
    representatives: list
    complete: bool
    drop: tuple = ()
    backend: str = ""
    method: str = ""
    symmetry: str = ""
    orbit_sizes: list = field(default_factory=list)
    elapsed: float = 0.0
    solver_calls: int = 0
    stopped_by: str | None = None
    routing: str | None = None      # the routing mask: minors outside ``variables`` are structural zeros

    @property
    def uniform(self) -> bool:
        """Every minor is a variable (no routing mask with structural zeros)."""
        return len(self.variables) == comb(self.tendons, self.dof)

    def to_json(self) -> dict[str, Any]:
        m = self.tendons
        names: dict = {}          # each minor's label once (10,000 listed patterns: 850,000 lookups)

        def lab(p):
            out = {}
            for S, s in p.items():
                k = names.get(S)
                if k is None:
                    k = names[S] = label(S, m)
                out[k] = int(s)
            return out
        return {
            "criterion": self.criterion,
            "dof": self.dof,
            "tendons": self.tendons,
            "faults": self.faults,
            "drop": [label(S, m) for S in self.drop],
            "variables": [label(S, m) for S in self.variables],
            "count": self.count,
            "classes": self.classes,
            "complete": self.complete,
            "stopped_by": self.stopped_by,
            "uniform": self.uniform,
            "routing": self.routing,
            "symmetry": self.symmetry,
            "backend": self.backend,
            "method": self.method,
            "elapsed_s": round(self.elapsed, 3),
            "patterns": [lab(p) for p in self.patterns],
            "patterns_truncated": len(self.patterns) < self.count,
            "representatives": [lab(p) for p in self.representatives],
            "orbit_sizes": list(self.orbit_sizes),
        }


# ---------------------------------------------------------------------------
# Validation# ---------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------

def parse_drop(drop, n: int, m: int) -> tuple[tuple[int, ...], ...]:
    """``"127,146"`` or an iterable of labels / 0-based tuples → sorted 0-based tuples."""
    if drop is None or drop == "" or drop == ():
        return ()
    items = drop.replace(" ", ",").split(",") if isinstance(drop, str) else list(drop)
    out = []
    for it in items:
        if isinstance(it, str):
            if not it.strip():
                continue
            try:
                S = parse_label(it, m) if m < 10 or "," in it else tuple(int(c) - 1 for c in it.split("-"))
            except ValueError as e:
                raise InputError(f"drop: {e}", params=("drop",)) from None
        else:
            S = tuple(int(i) for i in it)
        if len(S) != n:
            raise InputError(f"drop: minor {label(S, m)!r} has {len(S)} tendons, a minor of a "
                             f"{n}-joint structure has {n} (e.g. {label(tuple(range(n)), m)})", params=("drop",))
        out.append(tuple(sorted(S)))
    return tuple(sorted(set(out)))


# ---------------------------------------------------------------------------
# Enumeration
# ---------------------------------------------------------------------------

class _Progress:
    def __init__(self, on: bool, what: str):
        self.on, self.what, self.last, self.t0 = on, what, 0.0, time.monotonic()

    def __call__(self, count: int, classes: int, force: bool = False):
        if not self.on:
            return
        now = time.monotonic()
        if force or now - self.last > 0.5:
            self.last = now
            sys.stderr.write(f"\r{self.what}: {count} patterns, {classes} classes, {now - self.t0:.1f} s   ")
            sys.stderr.flush()

    def done(self):
        if self.on:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _paper_classes(n, m, variables, found, subgroup_max: int):
    """Classes of paper-accepted patterns under global sign and the renumberings that map the variable set to itself."""
    from synth.signs.symmetry import action_tables, subgroup_preserving
    if not found:
        return [], []
    mi = minor_index(n, m)
    pos = np.array([mi.position(v) for v in variables], dtype=np.int64)
    where = np.full(mi.size, -1, dtype=np.int64)
    where[pos] = np.arange(len(pos))
    # renumberings that keep the variable set (m! candidates: only tried up to ``subgroup_max`` tendons)
    perms = np.array(subgroup_preserving(n, m, variables) if m <= subgroup_max else [tuple(range(m))],
                     dtype=np.int64).reshape(-1, m)
    src, sgn = action_tables(n, m, perms)
    X = np.array(found, dtype=np.int8)
    best = None
    for k in range(len(perms)):
        Y = sgn[k, pos][None, :] * X[:, where[src[k, pos]]]
        for s in (1, -1):
            Z = (s * Y).astype(np.int8)
            if best is None:
                best = Z
            else:
                # row-wise lexicographic min on bits "negative", most significant first
                zb, bb = Z < 0, best < 0
                diff = zb != bb
                first = np.where(diff.any(axis=1), diff.argmax(axis=1), 0)
                smaller = diff.any(axis=1) & ~zb[np.arange(len(Z)), first]
                best = np.where(smaller[:, None], Z, best)
    # representative of a class: its first pattern found (the criterion is not symmetric, so an
    # arbitrary image need not satisfy it); classes in order of discovery
    _, first, inv, cnt = np.unique(best, axis=0, return_index=True, return_inverse=True, return_counts=True)
    order = np.argsort(first)
    return [X[first[i]] for i in order], [int(cnt[i]) for i in order]


def enumerate_patterns(problem: ProblemSpec | int, m: int | None = None, faults: int | None = None,
                       criterion: str = "paper", drop=(), backend: str = "auto", limit: int | None = None,
                       time_limit: float | None = None, progress: bool = False, method: str = "auto",
                       keep: int | None = None, settings: SearchSettings | None = None,
                       on_class=None) -> PatternSearch:
    """Every sign pattern the criterion accepts, counted, and classified up to symmetry.

    Parameters
    ----------
    problem : a :class:`synth.ProblemSpec` (its n, m, faults and time_limit are used), or the
        number of joints n, with ``m`` tendons, ``faults`` failures to tolerate (default 1) and
        ``time_limit`` given here.
    criterion : ``"paper"`` (the generated rational-basis criterion) or ``"exact"``.
    drop : minors the paper's criterion disregards (labels like ``"127"`` or 0-based tuples).
    backend : ``"sat"`` (python-sat, Glucose 4), ``"z3"``, or ``"auto"`` (= sat).
    limit : stop once this many labelled patterns are found (``complete`` False unless the
        solver has also proved there are no more).
    time_limit : seconds; on expiry returns what was found with ``complete`` False.
    method : ``"plain"`` (block each labelled pattern), ``"orbits"`` (exact criterion: one solver
        call per class), ``"auto"`` (orbits for the exact criterion with m ≤ 9).
    keep : labelled patterns listed in ``patterns`` (default: ``limit``, else
        ``SearchSettings.pattern_list_cap``); ``0`` when only the count and the representatives
        are wanted (``synth solve``).
    settings : :class:`synth.settings.SearchSettings` (list cap, when to load the compiled kernel).
    on_class : orbit method only: ``on_class(representative, orbit_size, deadline)`` is called for
        each class as soon as it is found (sign vector in colex minor order; ``deadline`` the
        run's ``time.monotonic()`` limit or None) — the time it takes counts against ``time_limit``
        (the realisability atlas decides classes as they stream, :mod:`synth.atlas.atlas`).

    Returns
    -------
    PatternSearch : the count, the classes and their representatives; ``complete`` when the
        solver proved there are no more.

    Raises
    ------
    InputError : a parameter out of range (named in the message and in ``e.params``).

    Examples
    --------
    >>> r = enumerate_patterns(2, 5, criterion="paper")
    >>> r.count, r.complete
    (4, True)
    """
    t0 = time.monotonic()
    spec = as_problem(problem, m, faults=faults, time_limit=time_limit)
    st = settings or SearchSettings()
    drop, method, limit, keep = _check_options(spec, criterion, drop, backend, limit, method, keep)
    enc = encode(spec, criterion, drop, method)
    zeros = masked(spec)
    # a tenth of the limit and a second (at most half of it) are kept for what follows the search:
    # classifying, listing and writing what was found grows with it (50,000 plain patterns at
    # (4, 10): about 3 s of JSON)
    deadline = (None if spec.time_limit is None
                else t0 + spec.time_limit - min(0.5 * spec.time_limit, 0.1 * spec.time_limit + 1.0))
    n, m, faults = spec.n, spec.m, spec.faults
    tally = _Tally(keep if keep is not None else (limit if limit is not None else st.pattern_list_cap), limit)
    be = make_backend(enc, backend)
    prog = _Progress(progress, f"{criterion} ({n},{m},{faults})")
    try:
        if zeros:
            symmetry = _enumerate_masked(be, tally, deadline, prog, spec, enc.variables)
        elif method == "plain":
            symmetry = _enumerate_plain(be, tally, deadline, prog, spec, criterion, enc.variables, st)
        else:
            symmetry = _enumerate_orbits(be, tally, deadline, prog, spec, st, on_class)
    finally:
        be.close()
        prog(tally.count, len(tally.reps), force=True)
        prog.done()
    variables = list(enc.variables)
    as_dict = lambda x: {S: int(s) for S, s in zip(variables, x.tolist())}  # noqa: E731
    return PatternSearch(
        criterion=criterion, dof=n, tendons=m, faults=faults, variables=variables,
        patterns=[as_dict(x) for x in tally.listed[:tally.cap]], count=tally.count,
        classes=None if ((criterion == "exact" and method == "plain" and m > 9 and not zeros)
                         or symmetry.startswith("none (interr"))
        else len(tally.reps),
        representatives=[as_dict(x) for x in tally.reps], complete=tally.complete, drop=drop,
        backend="sat" if backend == "auto" else backend, method=method, symmetry=symmetry,
        orbit_sizes=tally.sizes, elapsed=time.monotonic() - t0, solver_calls=tally.calls, stopped_by=tally.stopped,
        routing=spec.routing)


def _check_options(spec: ProblemSpec, criterion, drop, backend, limit, method, keep):
    """The search's own options, checked: (drop as 0-based tuples, the method in use, limit, keep)."""
    n, m, faults = spec.n, spec.m, spec.faults
    if keep is not None:
        keep = check_whole("keep", keep)
    check_choice("criterion", criterion, CRITERIA)
    check_choice("backend", backend, BACKENDS)
    check_choice("method", method, METHODS)
    if limit is not None:
        limit = check_whole("limit", limit)
    drop = parse_drop(drop, n, m)
    if criterion == "exact" and drop:
        raise InputError("drop: only the paper criterion disregards minors; the exact criterion uses all of them "
                         "(remove drop or use criterion paper)", params=("drop", "criterion"))
    if criterion == "paper" and masked(spec):
        raise InputError("criterion: the paper's criterion assumes every minor nonzero; a routing mask with 0 "
                         "entries fixes some minors at 0 (structural zeros): use criterion exact",
                         params=("criterion", "routing"))
    if criterion == "paper":
        pv = set(paper_variables(n, m, faults))
        bad = [label(S, m) for S in drop if S not in pv]
        if bad:
            raise InputError(f"drop: minor(s) {', '.join('D' + b for b in bad)} do not occur in the paper "
                             f"criterion for {n} joints, {m} tendons, {faults} fault(s) (see synth patterns "
                             f"--print-criterion)", params=("drop",))
        piv = sorted({tuple(fc.pivot) for fc in paper_formula(n, m, faults)} & set(drop))
        if piv:
            raise InputError(f"drop: D{label(piv[0], m)} is a pivot of the paper criterion (the minor the others "
                             "are compared with) and cannot be disregarded; only minors that appear in its "
                             "conditions can be (see synth patterns --print-criterion)", params=("drop",))
        if method == "orbits":
            raise InputError("method: orbit enumeration needs the exact criterion (the paper's is not symmetric)",
                             params=("method",))
        return drop, "plain", limit, keep
    if masked(spec):
        if method == "orbits":
            raise InputError("method: orbit enumeration is for masks without structural zeros; a routing mask "
                             "with 0 entries is enumerated plainly (method plain or auto)", params=("method",))
        return drop, "plain", limit, keep
    from synth.signs.symmetry import MAX_TABULATED_TENDONS
    if method == "auto":
        method = "orbits" if m <= MAX_TABULATED_TENDONS else "plain"
    if method == "orbits" and m > MAX_TABULATED_TENDONS:
        raise InputError(f"method: orbit enumeration is tabulated for at most {MAX_TABULATED_TENDONS} tendons",
                         params=("method",))
    return drop, method, limit, keep


@dataclass
class _Tally:
    """What an enumeration has found so far."""

    cap: int                      # labelled patterns to list
    limit: int | None             # stop after this many labelled patterns
    listed: list = field(default_factory=list)
    reps: list = field(default_factory=list)
    sizes: list = field(default_factory=list)
    count: int = 0
    calls: int = 0
    complete: bool = False
    stopped: str | None = None

    def next_model(self, be, deadline):
        """The solver's next pattern, or None when the enumeration ends (and why)."""
        if self.limit is not None and self.count >= self.limit:
            self.stopped = "limit"
            return None
        self.calls += 1
        x = be.solve(deadline)
        if x is None:
            self.stopped = "time"
            return None
        if x is False:
            self.complete = True
            return None
        return x


def _enumerate_plain(be, tally: _Tally, deadline, prog, spec: ProblemSpec, criterion: str, variables,
                     st: SearchSettings) -> str:
    """Block each labelled pattern in turn; classes afterwards. Returns the symmetry used."""
    from synth.signs.symmetry import MAX_TABULATED_TENDONS
    n, m = spec.n, spec.m
    found = []
    while (x := tally.next_model(be, deadline)) is not None:
        be.block(x)
        found.append(x)
        tally.count += 1
        if len(tally.listed) < tally.cap:
            tally.listed.append(x)
        prog(tally.count, 0)
    from synth.search.backends import _STOP
    if _STOP.is_set() and not tally.complete:   # Ctrl-C: the labelled patterns found, no classes
        return "none (interrupted before the classes were computed)"
    if criterion == "paper":
        tally.reps, tally.sizes = _paper_classes(n, m, list(variables), found, st.paper_subgroup_max)
        return ("global sign and the tendon renumberings that map the criterion's minors to themselves"
                if m <= st.paper_subgroup_max else "global sign only")
    tally.reps, tally.sizes = _exact_classes(n, m, found)
    return ("tendon renumbering and global sign" if m <= MAX_TABULATED_TENDONS
            else "none (classes not computed above 9 tendons)")


def _enumerate_masked(be, tally: _Tally, deadline, prog, spec: ProblemSpec, variables) -> str:
    """Generic patterns of a routing mask: block each labelled pattern; classes under the mask's symmetries."""
    from synth.signs.structural import (
        MAX_ORBIT_GROUP,
        act_tables,
        classes_by_generators,
        mask_group_order_bound,
        mask_symmetries,
        orbit_by_generators,
    )
    n, m = spec.n, spec.m
    gens = mask_symmetries(spec.mask)
    mi = minor_index(n, m)
    pos = np.array([mi.position(v) for v in variables], dtype=np.int64)
    if mask_group_order_bound(spec.mask) <= MAX_ORBIT_GROUP:
        src, sgn = act_tables(n, m, gens) if gens else (np.zeros((0, mi.size), np.int64), np.zeros((0, mi.size),
                                                                                                    np.int8))
        while (x := tally.next_model(be, deadline)) is not None:
            full = np.zeros(mi.size, dtype=np.int8)
            full[pos] = x
            orbit = orbit_by_generators(full, src, sgn)[:, pos]
            for y in orbit:
                be.block(y)
            rep = min(orbit, key=lambda y: (y < 0).tolist())
            tally.reps.append(rep)
            tally.sizes.append(len(orbit))
            tally.count += len(orbit)
            if len(tally.listed) < tally.cap:
                tally.listed.extend(orbit[:tally.cap - len(tally.listed)])
            prog(tally.count, len(tally.reps))
        return ("tendon renumberings that keep the mask (with a renumbering of the joints), and global sign; "
                "each class's whole orbit blocked at once")
    found = []
    while (x := tally.next_model(be, deadline)) is not None:
        be.block(x)
        found.append(x)
        tally.count += 1
        if len(tally.listed) < tally.cap:
            tally.listed.append(x)
        prog(tally.count, 0)
    if not found:
        return "tendon renumberings that keep the mask, and global sign"
    full = np.zeros((len(found), mi.size), dtype=np.int8)
    full[:, pos] = np.array(found, dtype=np.int8)
    reps, sizes = classes_by_generators(full, n, m, gens, complete=tally.complete)
    tally.reps = [found[i] for i in reps]
    tally.sizes = sizes
    return ("tendon renumberings that keep the mask (with a renumbering of the joints), and global sign"
            + ("" if tally.complete else "; among the patterns found (a class may be split)"))


class OrbitAnalyser:
    """:meth:`SymmetryGroup.analyse` with the rent-or-buy choice of the compiled kernel.

    The kernel is not loaded within ``SearchSettings.kernel_load_margin`` seconds of the
    deadline, nor before ``kernel_switch_after`` seconds have been spent in numpy searches.
    """

    def __init__(self, G, settings: SearchSettings):
        self.G, self.st = G, settings
        self.compiled = None
        self.numpy_spent = 0.0

    def __call__(self, x: np.ndarray, deadline: float | None):
        from synth.signs.symmetry import kernel_ready
        if self.compiled is None and not kernel_ready() and deadline is not None \
                and deadline - time.monotonic() < self.st.kernel_load_margin:
            self.compiled = False      # too close to the time limit to load (or compile) the kernel
        use = self.compiled
        if use is None and not kernel_ready() and self.numpy_spent < self.st.kernel_switch_after:
            use = False                # a small search ends before loading the kernel would pay off
        ta = time.monotonic()
        got = self.G.analyse(x, compiled=use, deadline=deadline)
        if use is False:
            self.numpy_spent += time.monotonic() - ta
        return got


def _enumerate_orbits(be, tally: _Tally, deadline, prog, spec: ProblemSpec, st: SearchSettings,
                      on_class=None) -> str:
    """One solver call per class: canonical form, stabiliser and lex-leader images of each pattern
    found, all blocked. Returns the symmetry used."""
    from synth.signs.symmetry import symmetry_group
    G = symmetry_group(spec.n, spec.m)     # small tables only: nothing of size m! is built
    analyse = OrbitAnalyser(G, st)
    seen = set()
    while (x := tally.next_model(be, deadline)) is not None:
        got = analyse(x, deadline)
        if got is None:           # the limit passed inside the (numpy) orbit search
            tally.stopped = "time"
            break
        canon, stab, members = got
        if not any((members == x).all(axis=1)):
            raise SolverError("internal: the solver's pattern violates the lex-leader constraints "
                              "it was given (encoding and symmetry tables disagree)")
        for y in members:
            be.block(y)
        key = canon.tobytes()
        if key in seen:      # cannot happen when every lex-leader member is blocked
            raise SolverError("internal: a class was found twice")
        seen.add(key)
        tally.reps.append(canon)
        size = G.order // stab
        tally.sizes.append(size)
        tally.count += size
        if len(tally.listed) < tally.cap:
            tally.listed.extend(G.orbit(canon, tally.cap - len(tally.listed)))
        prog(tally.count, len(tally.reps))
        if on_class is not None:
            on_class(canon, size, deadline)
    return "tendon renumbering and global sign"


def _exact_classes(n, m, found):
    """Group labelled exact patterns into classes under S_m × {±1} (canonical forms)."""
    from synth.signs.symmetry import MAX_TABULATED_TENDONS, symmetry_group
    if not found or m > MAX_TABULATED_TENDONS:
        return [], []
    G = symmetry_group(n, m)
    seen, reps, sizes = {}, [], []
    for x in found:
        c = G.canonical(x)
        k = c.tobytes()
        if k not in seen:
            seen[k] = len(reps)
            reps.append(c)
            sizes.append(0)
        sizes[seen[k]] += 1
    return reps, sizes


def find_pattern(n: int, m: int, faults: int = 1, exclude=(), backend: str = "sat",
                 time_limit: float | None = None):
    """One exact f-fault-tolerant uniform chirotope (sign vector), ``False`` if none exists, ``None`` on timeout.

    ``exclude``: sign vectors whose whole symmetry orbits are to be skipped.
    """
    check_sizes(n, m, faults)
    enc = encode_exact(n, m, faults)
    be = make_backend(enc, backend)
    try:
        for x in exclude:
            if m <= 9:
                from synth.signs.symmetry import symmetry_group
                for y in symmetry_group(n, m).orbit(np.asarray(x, dtype=np.int8)):
                    be.block(y)
            else:
                be.block(np.asarray(x, dtype=np.int8))
        deadline = None if time_limit is None else time.monotonic() + time_limit
        return be.solve(deadline)
    finally:
        be.close()


def labelled_upper_bound(n: int, m: int) -> int:
    """2^C(m,n): the number of uniform sign vectors (for progress and sanity checks)."""
    return 2 ** comb(m, n)



# ---------------------------------------------------------------------------
# The fewest tendons: synth bound
# ---------------------------------------------------------------------------

# ---------------------------------------------------------------------------
# The paper's criterion against the exact one
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class PaperVsExact:
    """How the paper's (sufficient) criterion sits inside the exact one, over uniform chirotopes.

    ``exact_count``: labelled f-FT uniform chirotopes; ``paper_count``: those
    the paper's criterion also accepts; ``exact_only``: the difference;
    ``paper_chirotope_not_tolerant``: whether some uniform chirotope passes
    the paper's criterion but is not f-fault tolerant (the solver's answer;
    False confirms that the paper's criterion is sound on chirotopes).
    """

    dof: int
    tendons: int
    faults: int
    exact_count: int
    paper_count: int
    exact_only: int
    paper_chirotope_not_tolerant: bool | None
    complete: bool

    def to_json(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("dof", "tendons", "faults", "exact_count", "paper_count",
                                               "exact_only", "paper_chirotope_not_tolerant", "complete")}


def paper_chirotope_not_tolerant(n: int, m: int, faults: int = 1, time_limit: float | None = None) -> bool | None:
    """z3: is there a uniform chirotope that passes the paper's criterion but is not f-fault tolerant?"""
    import z3
    check_sizes(n, m, faults)
    deadline = None if time_limit is None else time.monotonic() + time_limit
    late = lambda: deadline is not None and time.monotonic() > deadline  # noqa: E731  (building is slow too)
    if late():
        return None
    mi = minor_index(n, m)
    allv = [tuple(S) for S in mi.sets.tolist()]
    enc = Encoding(allv)
    pe = encode_paper(n, m, faults)
    # paper clauses re-indexed onto all minors
    remap = {i + 1: enc.var(v) for i, v in enumerate(pe.variables)}
    off = enc.top
    def rl(l):
        a = abs(l)
        v = remap[a] if a in remap else off + a
        return v if l > 0 else -v
    enc.clauses += [[rl(l) for l in c] for c in pe.clauses]
    enc.top = off + pe.top
    for k, r in enumerate(gp_relations(n, m)):
        if k % 256 == 0 and late():
            return None
        ts = []
        for coef, S, T in r.terms:
            q = enc.equiv(enc.var(S), enc.var(T))
            ts.append(q if coef > 0 else -q)
        enc.clauses += [[-t for t in ts], list(ts)]
    if late():
        return None
    be = Z3Backend(enc)
    if late():
        be.close()
        return None
    bad = []
    for row in hyperplane_sides(n, m).sides:
        lits = [be.lit((p + 1) if f > 0 else -(p + 1)) for _, p, f in row]
        bad.append(z3.AtMost(*lits, faults))
        bad.append(z3.AtMost(*[z3.Not(x) for x in lits], faults))
    be.s.add(z3.Or(bad))
    try:
        r = be.solve(deadline)
    finally:
        be.close()
    return None if r is None else r is not False


def compare_with_paper(n: int, m: int, faults: int = 1, exact: PatternSearch | None = None,
                       time_limit: float | None = None) -> PaperVsExact:
    """Count, class by class, the exact patterns that the paper's criterion accepts (m ≤ 9).

    Within ``time_limit`` seconds: the classes are compared while the next one is expected to
    fit (as long as the slowest so far); the counts are then those of the classes compared,
    with ``complete`` false, and z3 gets what is left.
    """
    from synth.criteria.generate import paper_formula_numpy
    from synth.signs.symmetry import symmetry_group
    t0 = time.monotonic()
    if exact is None:
        exact = enumerate_patterns(n, m, faults, criterion="exact", time_limit=time_limit)
    if exact.method != "orbits":
        raise InputError("compare_with_paper: needs the orbit enumeration (at most 9 tendons)")
    deadline = None if time_limit is None else t0 + time_limit
    G = symmetry_group(n, m)
    formula = paper_formula(n, m, faults)
    allv = exact.variables
    paper = compared = 0
    slowest = 0.0
    done = 0
    for rep, size in zip(exact.representatives, exact.orbit_sizes):
        # the first class's cost estimated from its orbit (about 0.15 µs an image entry, measured)
        expect = slowest if done else 1.5e-7 * int(size) * len(allv)
        if deadline is not None and time.monotonic() + expect > deadline:
            break
        tc = time.monotonic()
        x = np.array([rep[S] for S in allv], dtype=np.int8)
        Y = G.orbit(x)
        paper += int(paper_formula_numpy(formula, allv, Y).sum())
        compared += int(size)
        done += 1
        slowest = max(slowest, time.monotonic() - tc)
    left = None if deadline is None else max(deadline - time.monotonic(), 1e-3)
    bad = paper_chirotope_not_tolerant(n, m, faults, left)
    complete = exact.complete and done == len(exact.representatives)
    return PaperVsExact(n, m, faults, compared, paper, compared - paper, bad, complete)


def exact_extension_exists(n: int, m: int, faults: int, partial: dict) -> bool:
    """Is some f-fault-tolerant uniform chirotope equal to ``partial`` (sorted tuple → ±1) on its minors?"""
    enc = encode_exact(n, m, faults)
    for S, s in partial.items():
        enc.clauses.append([enc.var(tuple(S)) if s > 0 else -enc.var(tuple(S))])
    be = make_backend(enc, "sat")
    try:
        return be.solve(None) is not False
    finally:
        be.close()
