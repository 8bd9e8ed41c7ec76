"""Routing topologies: joints on a kinematic tree, each tendon crossing one path towards a leaf.

A :class:`Topology` is what a hand or gripper designer draws: joints on a branching tree
(a forest: each joint has one parent joint or none), grouped into named chains (*segments*:
wrist, palm, index, thumb …), and tendons, each crossing the joints of one contiguous path
from the joint next to the link its actuator sits on (``start``) down to the last joint
before the link it ends on (``end``), with ``start`` an ancestor of (or equal to) ``end``.
Its routing mask has '*' where a tendon crosses a joint and '0' elsewhere: the structural
zeros of the structure matrix B.

The short text form (:func:`parse_topology`) ::

    topology := tree ("," tree)*                 several trees: a forest
    tree     := segment [">" (tree | "(" topology ")")]
    segment  := NAME ":" COUNT [tendons]          COUNT joints NAME1 … NAMEk (one joint: NAME)
              | NAME ":" "(" NAME ("," NAME)* ")" [tendons]   the joints named one by one
    tendons  := "[" item ("," item)* "]"
    item     := COUNT ["@" span]                  COUNT tendons with this span
    span     := END | START "-" [END]
    START    := a joint number in the segment (1-based) | a joint name | a segment name
                (its first joint): where the tendons start (default: the segment's first joint)
    END      := a joint number in the segment | a joint name of the segment | "?"
                (default: the segment's last joint; "?": synth chooses the end, see below)

``a > b`` attaches chain ``b``'s first joint below chain ``a``'s last joint;
``a > (b, c)`` attaches both. Tendons are numbered in the order they are written.

"Let synth choose the ends" (``@?``): the tendon may end on any link of its path. Its mask
allows the whole path (start to the segment's last joint), so the exact engine designs for the
whole path: fault tolerance is an open condition on the allowed entries, so a matrix whose
tendon ends earlier (trailing entries 0) is a limit of matrices with the whole path that are
fault tolerant too; a design for the whole path is never weaker in fault tolerance, and any
end is a specialisation of it. :attr:`Topology.free_ends` records which tendons may be
shortened after a design (:func:`shorten_free_ends` in :mod:`synth.pipeline.topology`).

>>> t = parse_topology("wrist:2 > (index:4[7], thumb:5[8])")
>>> t.n, t.m, t.joint_names[:3]
(11, 15, ('wrist1', 'wrist2', 'index1'))
>>> t.routing().split(";")[2]
'*******00000000'
>>> g = parse_topology("base:1 > (left:2[6@base-], right:2[6@base-])")
>>> g.routing()
'************;******000000;******000000;000000******;000000******'
>>> c = parse_topology("finger:3[2@1, 2@2, 3]")
>>> c.routing()
'*******;00*****;0000***'
>>> parse_topology("finger:(mcp, pip, dip)[5@?]").free_ends
(True, True, True, True, True)
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from synth.errors import InputError

#: Joints and tendons a topology may have (a 23-joint hand has about 40 tendons; the mask
#: and the per-subtree bounds are cheap, this only stops a typo like ``finger:300000``).
MAX_TOPOLOGY_JOINTS = 1000
MAX_TOPOLOGY_TENDONS = 5000


def _bad(text: str, param: str = "topology") -> InputError:
    return InputError(f"{param}: {text}", params=(param,))


@dataclass(frozen=True)
class Topology:
    """Joints on a forest, named chains, and tendons crossing contiguous root-ward paths.

    Parameters
    ----------
    joint_names : the n joints' names (unique).
    parent : each joint's parent joint (0-based index, smaller than its own), or -1 for a root.
    segments : named chains ``(name, joint indices)``; every joint in exactly one segment.
    tendon_paths : per tendon the joints it crosses, from its start down to its end (each the
        parent of the next).
    tendon_names : per tendon a name (default ``t1``, ``t2``, …).
    free_ends : per tendon whether synth may choose its end (default all False).

    Examples
    --------
    >>> t = Topology(("a", "b", "c"), (-1, 0, 0), (("a", (0,)), ("b", (1,)), ("c", (2,))),
    ...              ((0, 1), (0, 2), (1,)))
    >>> t.n, t.m, t.routing()
    (3, 3, '**0;*0*;0*0')
    >>> t.leaves, t.subtree(0)
    ((1, 2), (0, 1, 2))
    """

    joint_names: tuple[str, ...]
    parent: tuple[int, ...]
    segments: tuple[tuple[str, tuple[int, ...]], ...]
    tendon_paths: tuple[tuple[int, ...], ...]
    tendon_names: tuple[str, ...] = ()
    free_ends: tuple[bool, ...] = field(default=())

    def __post_init__(self):
        names = tuple(str(s) for s in self.joint_names)
        object.__setattr__(self, "joint_names", names)
        n = len(names)
        if n == 0:
            raise _bad("no joints; give at least one chain, e.g. \"finger:3\"")
        if n > MAX_TOPOLOGY_JOINTS:
            raise _bad(f"{n} joints is more than the {MAX_TOPOLOGY_JOINTS} a topology may have")
        dup = sorted({s for s in names if names.count(s) > 1})
        if dup:
            raise _bad(f"joint name {dup[0]!r} is used twice; joint names must be unique")
        par = tuple(int(p) for p in self.parent)
        if len(par) != n:
            raise _bad(f"{len(par)} parent(s) for {n} joints; give one parent per joint (-1 for a root)")
        for i, p in enumerate(par):
            if not -1 <= p < i:
                raise _bad(f"joint {names[i]!r} has parent {p}; a parent comes before its child (or -1 for a root)")
        object.__setattr__(self, "parent", par)
        segs = tuple((str(s), tuple(int(j) for j in js)) for s, js in self.segments)
        seen = [s for s, _ in segs]
        dup = sorted({s for s in seen if seen.count(s) > 1})
        if dup:
            raise _bad(f"segment name {dup[0]!r} is used twice; segment names must be unique")
        owner = [-1] * n
        for k, (s, js) in enumerate(segs):
            if not js:
                raise _bad(f"segment {s!r} has no joints")
            for a, b in zip(js, js[1:]):
                if not 0 <= b < n or par[b] != a:
                    raise _bad(f"segment {s!r} is not a chain: each joint's parent must be the one before it")
            for j in js:
                if not 0 <= j < n or owner[j] >= 0:
                    raise _bad(f"segment {s!r}: joint index {j} is out of range or in two segments")
                owner[j] = k
        if any(o < 0 for o in owner):
            raise _bad(f"joint {names[owner.index(-1)]!r} is in no segment")
        object.__setattr__(self, "segments", segs)
        paths = tuple(tuple(int(j) for j in p) for p in self.tendon_paths)
        if len(paths) > MAX_TOPOLOGY_TENDONS:
            raise _bad(f"{len(paths)} tendons is more than the {MAX_TOPOLOGY_TENDONS} a topology may have")
        for t, p in enumerate(paths):
            if not p or any(not 0 <= j < n for j in p):
                raise _bad(f"tendon {t + 1} crosses no joint or a joint out of range; each tendon crosses at "
                           f"least one of the {n} joints")
            for a, b in zip(p, p[1:]):
                if par[b] != a:
                    raise _bad(f"tendon {t + 1} does not cross a contiguous path towards a leaf ({names[b]!r} is "
                               f"not a child of {names[a]!r})")
        object.__setattr__(self, "tendon_paths", paths)
        tn = tuple(str(s) for s in self.tendon_names) or tuple(f"t{k + 1}" for k in range(len(paths)))
        if len(tn) != len(paths):
            raise _bad(f"{len(tn)} tendon name(s) for {len(paths)} tendons")
        object.__setattr__(self, "tendon_names", tn)
        fe = tuple(bool(x) for x in self.free_ends) or (False,) * len(paths)
        if len(fe) != len(paths):
            raise _bad(f"{len(fe)} free-end flag(s) for {len(paths)} tendons")
        object.__setattr__(self, "free_ends", fe)

    # ---------------------------------------------------------------- sizes and the mask
    @property
    def n(self) -> int:
        """Joints."""
        return len(self.joint_names)

    @property
    def m(self) -> int:
        """Tendons."""
        return len(self.tendon_paths)

    def mask(self) -> np.ndarray:
        """Bool (n, m): tendon j crosses joint i."""
        M = np.zeros((self.n, self.m), dtype=bool)
        for t, p in enumerate(self.tendon_paths):
            M[list(p), t] = True
        return M

    def routing(self) -> str:
        """The routing mask as text: rows (joints) by ';', '*' where a tendon crosses, '0' elsewhere."""
        if self.m == 0:
            raise _bad("the topology has no tendons; give tendon counts per segment, e.g. \"finger:3[6]\"")
        return ";".join("".join("*" if v else "0" for v in row) for row in self.mask().tolist())

    # ---------------------------------------------------------------- the tree
    @property
    def children(self) -> tuple[tuple[int, ...], ...]:
        """Each joint's child joints."""
        ch: list[list[int]] = [[] for _ in range(self.n)]
        for i, p in enumerate(self.parent):
            if p >= 0:
                ch[p].append(i)
        return tuple(map(tuple, ch))

    @property
    def roots(self) -> tuple[int, ...]:
        return tuple(i for i, p in enumerate(self.parent) if p < 0)

    @property
    def leaves(self) -> tuple[int, ...]:
        ch = self.children
        return tuple(i for i in range(self.n) if not ch[i])

    def subtree(self, i: int) -> tuple[int, ...]:
        """Joint ``i`` and its descendants, sorted (parents come before children)."""
        inside = [False] * self.n
        inside[i] = True
        for j in range(i + 1, self.n):
            p = self.parent[j]
            inside[j] = p >= 0 and inside[p]
        return tuple(j for j in range(self.n) if inside[j])

    def path_to_root(self, i: int) -> tuple[int, ...]:
        """The joints from a root down to ``i`` (root first)."""
        out = [i]
        while self.parent[out[-1]] >= 0:
            out.append(self.parent[out[-1]])
        return tuple(reversed(out))

    def segment_of(self, i: int) -> str:
        """The name of the segment joint ``i`` belongs to."""
        for s, js in self.segments:
            if i in js:
                return s
        raise _bad(f"joint index {i} is out of range")

    def joint_index(self, name: str) -> int:
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise _bad(f"no joint named {name!r}; the joints are {', '.join(self.joint_names)}") from None

    def crossing(self, joints) -> tuple[int, ...]:
        """The tendons that cross at least one of ``joints``."""
        S = set(joints)
        return tuple(t for t, p in enumerate(self.tendon_paths) if S.intersection(p))

    @property
    def is_chain(self) -> bool:
        """One root and one leaf: a serial chain."""
        return len(self.roots) == 1 and len(self.leaves) == 1

    # ---------------------------------------------------------------- variants
    def skeleton(self) -> "Topology":
        """The same joints and segments without tendons."""
        return Topology(self.joint_names, self.parent, self.segments, ())

    def with_tendons(self, paths, names=(), free_ends=()) -> "Topology":
        """The same joints and segments with the tendons ``paths``."""
        return Topology(self.joint_names, self.parent, self.segments, tuple(map(tuple, paths)), tuple(names),
                        tuple(free_ends))

    def root_to_leaf(self, counts: dict[int, int]) -> "Topology":
        """``counts[leaf]`` tendons from the leaf's root to the leaf, for each leaf (in leaf order)."""
        paths, names = [], []
        for leaf in self.leaves:
            k = int(counts.get(leaf, 0))
            seg = self.segment_of(leaf)
            paths += [self.path_to_root(leaf)] * k
            names += [f"{seg}.t{c + 1}" for c in range(k)]
        return self.with_tendons(paths, names)

    # ---------------------------------------------------------------- text
    def describe(self) -> str:
        """A few lines for reports: the chains, where each hangs, the tendons per segment.

        >>> print(parse_topology("base:1 > (left:2[6@base-], right:2[6@base-])").describe())
        5 joints, 12 tendons: base (1 joint); left (2 joints, below base); right (2 joints, below base)
          tendons: left.t1-left.t6 base-left2; right.t1-right.t6 base-right2
        """
        parts = []
        for s, js in self.segments:
            p = self.parent[js[0]]
            where = "" if p < 0 else f", below {self.joint_names[p]}"
            parts.append(f"{s} ({len(js)} joint{'s' if len(js) != 1 else ''}{where})")
        head = f"{self.n} joints, {self.m} tendons: " + "; ".join(parts)
        if not self.m:
            return head
        groups: list[list[int]] = []
        for t, p in enumerate(self.tendon_paths):
            if groups and self.tendon_paths[groups[-1][-1]] == p and self.free_ends[groups[-1][-1]] == \
                    self.free_ends[t]:
                groups[-1].append(t)
            else:
                groups.append([t])
        items = []
        for g in groups:
            p = self.tendon_paths[g[0]]
            who = self.tendon_names[g[0]] if len(g) == 1 else f"{self.tendon_names[g[0]]}-{self.tendon_names[g[-1]]}"
            span = self.joint_names[p[0]] if len(p) == 1 else f"{self.joint_names[p[0]]}-{self.joint_names[p[-1]]}"
            items.append(f"{who} {span}" + (" (end chosen by synth)" if self.free_ends[g[0]] else ""))
        return head + "\n  tendons: " + "; ".join(items)

    def to_table(self) -> dict[str, Any]:
        """The ``[topology]`` table of a design file (read back by :func:`topology_from_table`)."""
        return {
            "joints": list(self.joint_names),
            "parents": ["" if p < 0 else self.joint_names[p] for p in self.parent],
            "segments": {s: [self.joint_names[j] for j in js] for s, js in self.segments},
            "tendons": [[self.joint_names[p[0]], self.joint_names[p[-1]]] for p in self.tendon_paths],
            "tendon_names": list(self.tendon_names),
            "free_ends": [self.tendon_names[t] for t, f in enumerate(self.free_ends) if f],
        }


# -------------------------------------------------------------------- the text form
_TOKEN = re.compile(r"\s*(?:(?P<num>\d+)|(?P<name>[A-Za-z_][A-Za-z0-9_.]*)|(?P<op>[:>(),\[\]@?\-]))")


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out, k = [], 0
    while k < len(text):
        if text[k:].strip() == "":
            break
        mt = _TOKEN.match(text, k)
        if not mt:
            c = text[k:].lstrip()[0]
            raise _bad(f"unexpected {c!r} at character {len(text[:k]) + len(text[k:]) - len(text[k:].lstrip()) + 1}; "
                       "the form is NAME:JOINTS[TENDONS] joined by '>' and grouped by '(...)', e.g. "
                       "\"wrist:2 > (index:4[7], thumb:5[8])\"")
        kind = mt.lastgroup
        out.append((kind, mt.group(kind), mt.start(kind) + 1))
        k = mt.end()
    out.append(("end", "", len(text) + 1))
    return out


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.toks = _tokens(text)
        self.k = 0
        self.names: list[str] = []
        self.parent: list[int] = []
        self.segments: list[tuple[str, tuple[int, ...]]] = []
        self.pending: list[tuple[int, list]] = []      # (segment index, items) resolved at the end

    def peek(self):
        return self.toks[self.k]

    def take(self, kind: str, value: str | None = None, what: str = ""):
        t = self.toks[self.k]
        if t[0] != kind or (value is not None and t[1] != value):
            got = "the end" if t[0] == "end" else repr(t[1])
            raise _bad(f"expected {what or repr(value) or kind} at character {t[2]}, got {got} (e.g. "
                       "\"wrist:2 > (index:4[7], thumb:5[8])\")")
        self.k += 1
        return t

    def forest(self, attach: int) -> None:
        self.tree(attach)
        while self.peek()[:2] == ("op", ","):
            self.k += 1
            self.tree(attach)

    def tree(self, attach: int) -> None:
        last = self.segment(attach)
        if self.peek()[:2] == ("op", ">"):
            self.k += 1
            if self.peek()[:2] == ("op", "("):
                self.k += 1
                self.forest(last)
                self.take("op", ")", "')' closing the group")
            else:
                self.tree(last)

    def segment(self, attach: int) -> int:
        name = self.take("name", None, "a chain name")[1]
        self.take("op", ":", "':' after the chain name (NAME:JOINTS)")
        if self.peek()[:2] == ("op", "("):
            self.k += 1
            joints = [self.take("name", None, "a joint name")[1]]
            while self.peek()[:2] == ("op", ","):
                self.k += 1
                joints.append(self.take("name", None, "a joint name")[1])
            self.take("op", ")", "')' closing the joint names")
        else:
            tok = self.take("num", None, "the number of joints")
            count = int(tok[1])
            if not 1 <= count <= MAX_TOPOLOGY_JOINTS:
                raise _bad(f"chain {name!r} has {count} joints; give 1 to {MAX_TOPOLOGY_JOINTS}")
            joints = [name] if count == 1 else [f"{name}{i + 1}" for i in range(count)]
        if len(self.names) + len(joints) > MAX_TOPOLOGY_JOINTS:
            raise _bad(f"more than {MAX_TOPOLOGY_JOINTS} joints")
        idx = []
        for jn in joints:
            self.parent.append(attach if not idx else idx[-1])
            idx.append(len(self.names))
            self.names.append(jn)
        self.segments.append((name, tuple(idx)))
        if self.peek()[:2] == ("op", "["):
            self.k += 1
            items = [self.item()]
            while self.peek()[:2] == ("op", ","):
                self.k += 1
                items.append(self.item())
            self.take("op", "]", "']' closing the tendons")
            self.pending.append((len(self.segments) - 1, items))
        return idx[-1]

    def item(self):
        tok = self.take("num", None, "a number of tendons")
        count, start, end = int(tok[1]), None, None
        if self.peek()[:2] == ("op", "@"):
            self.k += 1
            first = self.ref()
            if self.peek()[:2] == ("op", "-"):
                self.k += 1
                start = first
                if self.peek()[0] in ("num", "name") or self.peek()[:2] == ("op", "?"):
                    end = self.ref()
            else:
                end = first
        return count, start, end, tok[2]

    def ref(self):
        t = self.peek()
        if t[0] in ("num", "name") or t[:2] == ("op", "?"):
            self.k += 1
            return t
        return self.take("num", None, "a joint number, a joint or chain name, or '?'")

    def resolve(self) -> Topology:
        par = tuple(self.parent)
        skel = Topology(tuple(self.names), par, tuple(self.segments), ())
        paths, names, free = [], [], []
        for si, items in self.pending:
            seg, js = self.segments[si]
            k = 0
            for count, start, end, pos in items:
                free_end = end is not None and end[1] == "?"
                e = js[-1] if end is None or free_end else self._joint(skel, seg, js, end, "end")
                if end is not None and not free_end and e not in js:
                    raise _bad(f"chain {seg!r}: a tendon's end must be a joint of its own chain, got {end[1]!r}")
                s = js[0] if start is None else self._joint(skel, seg, js, start, "start")
                path = skel.path_to_root(e)
                if s not in path:
                    raise _bad(f"chain {seg!r}: a tendon from {skel.joint_names[s]!r} cannot reach "
                               f"{skel.joint_names[e]!r} (its start must be above its end on one path)")
                p = path[path.index(s):]
                if len(paths) + count > MAX_TOPOLOGY_TENDONS:
                    raise _bad(f"more than {MAX_TOPOLOGY_TENDONS} tendons")
                for _ in range(count):
                    k += 1
                    paths.append(p)
                    names.append(f"{seg}.t{k}")
                    free.append(free_end)
        return skel.with_tendons(paths, names, free)

    @staticmethod
    def _joint(skel: Topology, seg: str, js, ref, what: str) -> int:
        kind, val, pos = ref
        if kind == "num":
            i = int(val)
            if not 1 <= i <= len(js):
                raise _bad(f"chain {seg!r} has {len(js)} joint(s); a tendon's {what} {i} at character {pos} is "
                           f"not one of 1-{len(js)}")
            return js[i - 1]
        if kind == "op":
            raise _bad(f"'?' (synth chooses) is for a tendon's end, not its {what} (character {pos})")
        if val in skel.joint_names:
            return skel.joint_names.index(val)
        for s, sj in skel.segments:
            if s == val:
                return sj[0] if what == "start" else sj[-1]
        raise _bad(f"no joint or chain named {val!r} (character {pos}); the joints are "
                   f"{', '.join(skel.joint_names[:20])}")


def parse_topology(text: str) -> Topology:
    """A topology from its short text form (see the module docstring).

    Raises
    ------
    InputError : naming the character where the text goes wrong.

    Examples
    --------
    >>> parse_topology("finger:3[7]").routing()
    '*******;*******;*******'
    >>> t = parse_topology("palm:1 > f:2[3@palm-1, 4@palm-]")
    >>> t.routing(), t.joint_names
    ('*******;*******;000****', ('palm', 'f1', 'f2'))
    >>> parse_topology("finger:3 >")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: topology: expected a chain name at character 11, got the end (e.g. "wrist:2 > (index:4[7], thumb:5[8])")
    """
    if not isinstance(text, str) or not text.strip():
        raise _bad("empty; give chains NAME:JOINTS[TENDONS] joined by '>', e.g. \"finger:3[7]\"")
    p = _Parser(text)
    p.forest(-1)
    t = p.peek()
    if t[0] != "end":
        raise _bad(f"unexpected {t[1]!r} at character {t[2]} (join chains with '>' or ',', group with '(...)')")
    return p.resolve()


def topology_from_table(table: dict) -> Topology:
    """A topology from a design file's ``[topology]`` table.

    Either ``text = "wrist:2 > (index:4[7], thumb:5[8])"`` (the short form), or the joints one by
    one: ``joints`` (names), ``parents`` (the parent joint's name, ``""`` for a root), optional
    ``segments`` (chain name → its joints, default one chain per joint), ``tendons`` (per
    tendon ``[start, end]`` joint names), optional ``tendon_names`` and ``free_ends`` (names of
    tendons whose end synth may choose).

    >>> t = topology_from_table({"joints": ["mcp", "pip"], "parents": ["", "mcp"],
    ...                          "segments": {"finger": ["mcp", "pip"]},
    ...                          "tendons": [["mcp", "pip"], ["mcp", "mcp"], ["pip", "pip"]]})
    >>> t.routing()
    '**0;*0*'
    >>> topology_from_table(t.to_table()) == t
    True
    """
    if not isinstance(table, dict):
        raise _bad("the [topology] table must be a table", "[topology]")
    unknown = sorted(set(table) - {"text", "joints", "parents", "segments", "tendons", "tendon_names",
                                   "free_ends"})
    if unknown:
        raise _bad(f"unknown key {unknown[0]!r}; expected text, or joints, parents, segments, tendons, "
                   "tendon_names, free_ends", "[topology]")
    if "text" in table:
        if set(table) != {"text"}:
            raise _bad("give either text or the joints one by one, not both", "[topology]")
        return parse_topology(table["text"])
    joints = table.get("joints")
    if not isinstance(joints, list) or not all(isinstance(s, str) for s in joints) or not joints:
        raise _bad("joints must be a list of joint names", "[topology]")
    parents = table.get("parents", [""] * len(joints))
    if not isinstance(parents, list) or len(parents) != len(joints) or not all(isinstance(s, str) for s in parents):
        raise _bad(f"parents must list one parent joint name per joint ({len(joints)}), \"\" for a root",
                   "[topology]")
    pos = {s: i for i, s in enumerate(joints)}
    try:
        par = tuple(-1 if p == "" else pos[p] for p in parents)
    except KeyError as e:
        raise _bad(f"parents names {e.args[0]!r}, which is not a joint", "[topology]") from None
    segs_t = table.get("segments")
    if segs_t is None:
        segs = tuple((s, (i,)) for i, s in enumerate(joints))
    else:
        if not isinstance(segs_t, dict):
            raise _bad("segments must be a table: chain name = [joint names]", "[topology]")
        try:
            segs = tuple((s, tuple(pos[j] for j in js)) for s, js in segs_t.items())
        except (KeyError, TypeError):
            raise _bad("segments must map chain names to lists of joint names", "[topology]") from None
    tend = table.get("tendons", [])
    if not isinstance(tend, list) or not all(isinstance(x, list) and len(x) == 2 for x in tend):
        raise _bad("tendons must list [start, end] joint names per tendon", "[topology]")
    skel = Topology(tuple(joints), par, segs, ())
    paths = []
    for k, (s, e) in enumerate(tend):
        if s not in pos or e not in pos:
            raise _bad(f"tendon {k + 1}: {s if s not in pos else e!r} is not a joint", "[topology]")
        path = skel.path_to_root(pos[e])
        if pos[s] not in path:
            raise _bad(f"tendon {k + 1}: {s!r} is not above {e!r} on one path", "[topology]")
        paths.append(path[path.index(pos[s]):])
    names = table.get("tendon_names", [])
    if not isinstance(names, list) or not all(isinstance(s, str) for s in names):
        raise _bad("tendon_names must be a list of names", "[topology]")
    fe = table.get("free_ends", [])
    if not isinstance(fe, list) or not all(isinstance(s, str) for s in fe):
        raise _bad("free_ends must list tendon names", "[topology]")
    t = skel.with_tendons(paths, names)
    missing = sorted(set(fe) - set(t.tendon_names))
    if missing:
        raise _bad(f"free_ends names {missing[0]!r}, which is not a tendon", "[topology]")
    return t.with_tendons(paths, t.tendon_names, [s in set(fe) for s in t.tendon_names])
