"""The realisability atlas: every class of fault-tolerant uniform chirotopes decided.

:func:`build_atlas` classifies the f-fault-tolerant uniform chirotopes of
n × m (:func:`synth.search.enumerate_patterns`, exact criterion, classes up to
tendon renumbering and global sign — both preserve realisability: permute the
columns, negate a row) and runs :func:`synth.atlas.decide` on each class
representative: an exact integer matrix, a certificate of non-realisability,
or ``undecided`` (never counted either way). The labelled counts add the
class sizes.

With ``certificates=DIR`` each decided class is written to
``DIR/class-00001.json`` … (atomically, as soon as it is decided) in the
format :func:`certificate_json` documents, which ``synth certify`` re-checks
without this package; ``DIR/atlas.json`` holds the totals.
"""
from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synth.atlas.decide import CERTIFICATE, MATRIX, UNDECIDED, Decision, _as_dict, as_sign_vector, decide
from synth.errors import InputError
from synth.signs.combinatorics import label
from synth.signs.exact import fmt

FORMAT = "synth-realisability-certificate"
FORMAT_VERSION = 1
TERM_NAMES = ("ab|cd", "ac|bd", "ad|bc")
#: Default seconds for one class's decision inside an atlas (an undecided class is reported as such).
CLASS_TIME = 30.0


@dataclass(frozen=True)
class ClassEntry:
    """One class of the atlas: 1-based index, labelled size, representative, decision."""

    index: int
    size: int
    pattern: dict
    decision: Decision

    @property
    def realisation(self) -> str:
        return self.decision.status


@dataclass(frozen=True)
class Atlas:
    """Result of :func:`build_atlas`.

    ``complete``: the classification is complete and no class is undecided. When the
    classification stopped early (``classification_complete`` False) the counts are those of the
    ``classes`` reached, not totals.
    Counts: ``*_classes`` classes, ``*_count`` labelled patterns.
    """

    dof: int
    tendons: int
    faults: int
    entries: tuple[ClassEntry, ...]
    classes: int                       # classes found by the classification
    labelled: int
    classification_complete: bool
    elapsed: float
    stopped_by: str | None = None
    written: int = 0                   # certificate files written
    cut_by_time: int = 0               # undecided classes the time limit (or Ctrl-C) cut short or left untried
    counts: dict = field(default_factory=dict)

    def _tally(self, status):
        es = [e for e in self.entries if e.decision.status == status]
        return len(es), sum(e.size for e in es)

    @property
    def realisable_classes(self) -> int:
        return self._tally(MATRIX)[0]

    @property
    def realisable_count(self) -> int:
        return self._tally(MATRIX)[1]

    @property
    def nonrealisable_classes(self) -> int:
        return self._tally(CERTIFICATE)[0]

    @property
    def nonrealisable_count(self) -> int:
        return self._tally(CERTIFICATE)[1]

    @property
    def undecided_classes(self) -> int:
        """Classes found but not decided, including those the time limit left untried."""
        return self.classes - self.realisable_classes - self.nonrealisable_classes

    @property
    def undecided_count(self) -> int:
        return self.labelled - self.realisable_count - self.nonrealisable_count

    @property
    def complete(self) -> bool:
        return self.classification_complete and self.undecided_classes == 0

    def to_json(self, per_class: bool = True) -> dict[str, Any]:
        out = {
            "realisable_classes": self.realisable_classes,
            "realisable_count": self.realisable_count,
            "nonrealisable_classes": self.nonrealisable_classes,
            "nonrealisable_count": self.nonrealisable_count,
            "undecided_classes": self.undecided_classes,
            "undecided_count": self.undecided_count,
            "undecided_cut_by_time": self.cut_by_time,
            "atlas_classes_reached": self.classes,
            "atlas_classification_complete": self.classification_complete,
            "atlas_complete": self.complete,
            "atlas_stopped_by": self.stopped_by,
            "atlas_elapsed_s": round(self.elapsed, 3),
        }
        if per_class:
            out["atlas"] = [entry_json(e, self.tendons, with_pattern=False) for e in self.entries]
        return out


def entry_json(e: ClassEntry, m: int, with_pattern: bool = True) -> dict[str, Any]:
    d = e.decision
    out: dict[str, Any] = {"class": e.index, "class_size": e.size, "realisation": d.status, "method": d.method}
    if with_pattern:
        out["pattern"] = {label(S, m): int(s) for S, s in sorted(e.pattern.items())}
    if d.status == MATRIX:
        out["matrix"] = [[fmt(q) for q in r] for r in d.matrix]
    elif d.status == CERTIFICATE:
        out["certificate"] = certificate_body(d)
    else:
        out["reason"] = d.reason()
    return out


def certificate_body(d: Decision) -> dict[str, Any]:
    """The certificate part of a file: 1-based tendons, terms named ab|cd, ac|bd, ad|bc."""
    if d.gp_violation is not None:
        A, abcd = d.gp_violation
        return {"kind": "grassmann-plucker", "A": [i + 1 for i in A], "abcd": [i + 1 for i in abcd]}
    rows = [{"A": [i + 1 for i in r.A], "abcd": [i + 1 for i in r.abcd], "big": TERM_NAMES[r.big],
             "small": TERM_NAMES[r.small], "weight": w} for r, w in d.final_polynomial.rows]
    return {"kind": "biquadratic final polynomial", "rows": rows}


def certificate_json(e: ClassEntry, n: int, m: int, f: int) -> dict[str, Any]:
    """One class as a self-contained file.

    Keys: ``format`` ("synth-realisability-certificate"), ``version`` (1), ``dof``,
    ``tendons``, ``faults`` (the class is claimed ``faults``-fault tolerant), ``class``,
    ``class_size``, ``pattern`` (every minor: label → ±1), ``realisation``
    ("matrix" | "certificate"), then ``matrix`` (rows of exact numbers as strings) or
    ``certificate``: ``{"kind": "biquadratic final polynomial", "rows": [{"A", "abcd",
    "big", "small", "weight"}]}`` — for the (n−2)-set A and a<b<c<d (1-based), the
    terms ab|cd = [Aab][Acd], ac|bd = −[Aac][Abd], ad|bc = [Aad][Abc] ([Axy] the
    determinant of the columns in that order) sum to zero, so the term ``big``, of
    the sign opposite to the other two, has |big| > |small|; the rows, weighted,
    must cancel — or ``{"kind": "grassmann-plucker", "A", "abcd"}``: three terms of
    one sign.
    """
    out = {"format": FORMAT, "version": FORMAT_VERSION, "dof": n, "tendons": m, "faults": f}
    out.update(entry_json(e, m, with_pattern=True))
    return out


def pattern_certificate(pattern, n: int, m: int, faults: int | None = None, *, path=None,
                        time_limit: float | None = 60.0) -> dict[str, Any]:
    """Decide one pattern and return its certificate file (the format of :func:`certificate_json`,
    class 1 of size 1), written atomically to ``path`` if given; ``faults`` defaults to the
    pattern's own fault-tolerance level (what ``synth certify`` re-checks). An undecided pattern
    raises :class:`InputError` (nothing to certify, nothing written).

    Examples
    --------
    >>> from synth.verify.checks import exact_minor_signs
    >>> c = pattern_certificate(exact_minor_signs([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]), 2, 5)
    >>> c["realisation"], c["faults"]
    ('matrix', 1)
    """
    from synth.signs.chirotope import fault_tolerance_from_signs
    x = as_sign_vector(pattern, n, m)
    pat = _as_dict(x, n, m)
    if faults is None:
        faults = int(fault_tolerance_from_signs(x, n, m))
        if faults < 0:
            raise InputError("pattern: not controllable (some hyperplane has every tendon on one side); "
                             "a certificate file is for a fault-tolerant pattern (synth certify checks the level)")
    d = decide(x, n, m, time_limit=time_limit)
    if d.status == UNDECIDED:
        raise InputError(f"pattern: undecided within {time_limit} s ({d.reason()}); nothing to certify")
    out = certificate_json(ClassEntry(1, 1, pat, d), n, m, faults)
    if path is not None:
        _atomic_write(Path(path), json.dumps(out, indent=1) + "\n")
    return out


def check_request(criterion: str, m: int, certificates=None, method: str = "auto", *,
                  n: int | None = None, faults: int | None = None) -> None:
    """Refuse an atlas request that cannot work, before any classification is run (``n``, ``faults``:
    the problem, so that a ``certificates`` folder holding another problem's files is refused too)."""
    from synth.signs.symmetry import MAX_TABULATED_TENDONS
    if criterion != "exact":
        raise InputError("--realise: the atlas decides uniform chirotopes; add --criterion exact")
    if method == "plain":
        raise InputError("--realise: the atlas decides the classes of the orbit enumeration; drop --method plain")
    if m > MAX_TABULATED_TENDONS:
        raise InputError(f"--realise: the atlas needs the classes of the orbit enumeration, which is tabulated for "
                         f"at most {MAX_TABULATED_TENDONS} tendons (got --tendons {m})")
    if certificates is not None:
        _check_dir(certificates, (n, m, faults), create=False)


#: Bytes of a file in a ``--certificates`` folder read to recognise it (its header: format to faults).
HEADER_BYTES = 512

_HEADER = re.compile(r'\A\{\s*"format": "(synth-realisability-certificate(?:-index)?)",\s*"version": (\d{1,6}),'
                     r'\s*"dof": (\d{1,6}),\s*"tendons": (\d{1,6}),\s*"faults": (\d{1,6}),')
_OWN_NAME = re.compile(r"\A(?:class-\d{5,9}\.json|atlas\.json)\Z")
#: what an interrupted atomic write may leave (the temp file of :func:`_atomic_write`)
_TEMP_NAME = re.compile(r"\A\.(?:class-\d{5,9}|atlas)\.json\.[A-Za-z0-9_]{1,16}\.tmp\Z")


def own_certificate(path: Path, problem: tuple) -> str | None:
    """Why ``path`` (an entry of a ``--certificates`` folder) is not one of the certificate files
    synth writes for ``problem`` = (dof, tendons, faults) (None when it is): its name must be
    ``class-NNNNN.json`` or ``atlas.json``, it must be a regular file (not a link) and its header
    name the format and the problem (a None in ``problem`` matches any value)."""
    import stat as _stat
    name = path.name
    if _TEMP_NAME.match(name):
        return None                       # a temp file of an interrupted write: ours, removed by nobody else
    if not _OWN_NAME.match(name):
        return "not a certificate file's name (class-NNNNN.json, atlas.json)"
    try:
        st = os.lstat(path)
    except OSError as e:
        return f"cannot be read ({e.strerror})"
    if not _stat.S_ISREG(st.st_mode):
        return "not a regular file"
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        try:
            head = os.read(fd, HEADER_BYTES)
        finally:
            os.close(fd)
        text = head.decode("utf-8", errors="replace")
    except OSError as e:
        return f"cannot be read ({e.strerror})"
    got = _HEADER.match(text)
    want_format = FORMAT + "-index" if name == "atlas.json" else FORMAT
    if got is None or got.group(1) != want_format:
        return "not a synth certificate file (its header)"
    theirs = tuple(int(v) for v in got.group(3, 4, 5))
    if any(w is not None and w != t for w, t in zip(problem, theirs)):
        return (f"the certificate of another problem (--dof {theirs[0]} --tendons {theirs[1]} "
                f"--faults {theirs[2]})")
    return None


def _check_dir(path, problem: tuple = (None, None, None), create: bool = True) -> Path:
    """The ``--certificates`` folder, checked: a new one (made when ``create``), or an existing one
    that holds nothing but this problem's own certificate files (:func:`own_certificate`): synth
    replaces those and nothing else."""
    if not str(path).strip():       # Path("") is the working directory: its atlas.json would land there
        raise InputError("--certificates: empty folder name; give the folder for the class files, "
                         "e.g. --certificates atlas")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"--certificates {p}: exists and is not a directory; name a directory")
    if not p.exists():
        if not p.parent.exists():
            raise InputError(f"--certificates {p}: parent directory {p.parent} does not exist; create it first")
        if create:
            try:
                p.mkdir()
            except OSError as e:
                raise InputError(f"--certificates {p}: cannot create the folder ({e.strerror})") from None
        elif not os.access(p.parent, os.W_OK | os.X_OK):
            raise InputError(f"--certificates {p}: the folder {p.parent} is not writable; name one you can write to")
        return p
    if not os.access(p, os.R_OK | os.W_OK | os.X_OK):      # found only at the end, after the whole atlas, otherwise
        raise InputError(f"--certificates {p}: the directory is not writable; name one you can write to")
    try:
        with os.scandir(p) as it:
            for entry in it:
                why = own_certificate(Path(entry.path), problem)
                if why:
                    raise InputError(f"--certificates {p}: holds {entry.name[:60]!r}, {why}; synth writes only "
                                     f"into a new or empty folder or one holding this problem's certificates — "
                                     f"name another folder")
    except OSError as e:
        raise InputError(f"--certificates {p}: cannot list the folder ({e.strerror})") from None
    return p


def _atomic_write(path: Path, text: str) -> None:
    """Temp file in the same directory, then rename: a reader never sees half a file.

    A file it replaces keeps its mode; a new one gets the usual mode (0666 less the umask), not the
    temp file's 0600. (No fsync per file, unlike :func:`synth.problem.design.atomic_write_text`: an
    atlas writes thousands of files and a rename is already atomic for every other process.)
    """
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        um = os.umask(0)
        os.umask(um)
        mode = 0o666 & ~um
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"{path}: cannot write the certificate file ({e.strerror})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_certificate(directory: Path, e: ClassEntry, n: int, m: int, f: int) -> Path:
    path = directory / f"class-{e.index:05d}.json"
    _atomic_write(path, json.dumps(certificate_json(e, n, m, f), indent=1) + "\n")
    return path


class _Progress:
    def __init__(self, on: bool, what: str):
        self.on, self.what, self.last, self.t0 = on, what, 0.0, time.monotonic()

    def __call__(self, i: int, total: int, r: int, c: int, u: int, force: bool = False):
        now = time.monotonic()
        if self.on and (force or now - self.last > 0.5):
            self.last = now
            sys.stderr.write(f"\r{self.what}: {i}/{total} classes decided: {r} realised, {c} refuted, "
                             f"{u} undecided, {now - self.t0:.1f} s   ")
            sys.stderr.flush()

    def done(self):
        if self.on:
            sys.stderr.write("\n")


def _searches_stopped() -> bool:
    """Whether Ctrl-C has stopped the searches (synth.search.backends.interrupt_searches)."""
    from synth.search import backends
    return backends._STOP.is_set()


class ClassDecider:
    """Decides classes one at a time as they arrive (the ``on_class`` hook of the enumeration).

    ``deadline`` (time.monotonic) bounds every decision; a class that arrives after it, or whose
    decision it interrupts, is ``undecided``. :meth:`finish` makes the :class:`Atlas`.
    """

    def __init__(self, n: int, m: int, f: int, *, class_time: float | None = CLASS_TIME, seed: int = 0,
                 certificates=None, progress: bool = False, deadline: float | None = None, decider=decide):
        self.n, self.m, self.f = n, m, f
        self.class_time, self.seed, self.deadline, self.decider = class_time, seed, deadline, decider
        self.directory = _check_dir(certificates, (n, m, f)) if certificates is not None else None
        self.prog = _Progress(progress, f"atlas ({n},{m},{f})")
        self.entries: list[ClassEntry] = []
        self.written = 0
        self.cut = 0
        self.ran_out = False           # a class was left undecided because the time budget ended
        self.tally = {MATRIX: 0, CERTIFICATE: 0, UNDECIDED: 0}
        self.total: int | str = "?"    # classes to decide, when known in advance
        self.t0 = time.monotonic()

    def __call__(self, rep, size: int, deadline: float | None = None) -> None:
        deadline = min((d for d in (deadline, self.deadline) if d is not None), default=None)
        i = len(self.entries)
        x = as_sign_vector(rep, self.n, self.m) if isinstance(rep, dict) else np.asarray(rep, dtype=np.int8)
        if _searches_stopped():          # Ctrl-C: the enumeration stops at its next call; decide no more
            d = Decision(UNDECIDED, self.n, self.m, method="not tried",
                         message="not tried: interrupted before this class's turn")
            self.cut += 1
        elif deadline is not None and time.monotonic() >= deadline:
            d = Decision(UNDECIDED, self.n, self.m, method="not tried",
                         message="not tried: the time limit ended before this class's turn")
            self.ran_out = True
            self.cut += 1
        else:
            d = self.decider(x, self.n, self.m, time_limit=self.class_time, seed=self.seed + i, deadline=deadline)
            if d.status == UNDECIDED and deadline is not None and time.monotonic() >= deadline:
                self.ran_out = True
                self.cut += 1
        e = ClassEntry(i + 1, int(size), _as_dict(x, self.n, self.m), d)
        self.entries.append(e)
        self.tally[d.status] += 1
        if self.directory is not None and d.status != UNDECIDED:
            write_certificate(self.directory, e, self.n, self.m, self.f)
            self.written += 1
        self.prog(i + 1, self.total, self.tally[MATRIX], self.tally[CERTIFICATE], self.tally[UNDECIDED])

    def finish(self, search, started: float) -> Atlas:
        """The atlas of the classes decided so far, against the classification ``search``."""
        self.prog(len(self.entries), self.total, self.tally[MATRIX], self.tally[CERTIFICATE],
                  self.tally[UNDECIDED], force=True)
        self.prog.done()
        n, m, f = self.n, self.m, self.f
        classes = len(search.representatives)
        stopped = search.stopped_by or ("time" if self.ran_out else None)
        atlas = Atlas(n, m, f, tuple(self.entries), classes=classes, labelled=search.count,
                      classification_complete=search.complete, elapsed=time.monotonic() - started,
                      stopped_by=stopped, written=self.written, cut_by_time=self.cut)
        if self.directory is not None:
            summary = {"format": FORMAT + "-index", "version": FORMAT_VERSION, "dof": n, "tendons": m,
                       "faults": f, "classes": classes, "labelled": search.count,
                       "classification_complete": search.complete, **atlas.to_json(per_class=False),
                       "files": [f"class-{e.index:05d}.json" for e in self.entries
                                 if e.decision.status != UNDECIDED]}
            _atomic_write(self.directory / "atlas.json", json.dumps(summary, indent=1) + "\n")
        return atlas


def _check_search(search) -> None:
    if search.criterion != "exact":
        raise InputError("--realise: the atlas decides uniform chirotopes; add --criterion exact")
    if search.method != "orbits" or search.classes is None:
        raise InputError("--realise: needs the classes of the orbit enumeration (at most 9 tendons)")


def decide_classes(search, *, time_limit: float | None = None, class_time: float | None = CLASS_TIME,
                   seed: int = 0, certificates=None, progress: bool = False, started: float | None = None,
                   decider=decide, streamed: ClassDecider | None = None) -> Atlas:
    """Decide every class representative of an exact-criterion :class:`PatternSearch`.

    ``time_limit`` (seconds from now) bounds the decisions; ``started`` (time.monotonic) is when the
    whole run began, for ``elapsed``. ``streamed``: the :class:`ClassDecider` that was the search's
    ``on_class`` hook — the classes it has decided are kept, only the rest are decided here.
    """
    t0 = time.monotonic()
    started = (t0 if streamed is None else streamed.t0) if started is None else started
    _check_search(search)
    n, m, f = search.dof, search.tendons, search.faults
    deadline = None if time_limit is None else t0 + time_limit
    cd = streamed if streamed is not None else ClassDecider(
        n, m, f, class_time=class_time, seed=seed, certificates=certificates, progress=progress,
        deadline=deadline, decider=decider)
    if streamed is not None:
        cd.deadline = deadline if cd.deadline is None else cd.deadline if deadline is None else min(cd.deadline, deadline)
    cd.total = len(search.representatives)
    try:
        for rep, size in list(zip(search.representatives, search.orbit_sizes))[len(cd.entries):]:
            cd(rep, size)
    finally:
        atlas = cd.finish(search, started)
    return atlas


def build_atlas(n: int, m: int, faults: int = 1, *, time_limit: float | None = None,
                class_time: float | None = CLASS_TIME, seed: int = 0, certificates=None,
                progress: bool = False, backend: str = "auto") -> Atlas:
    """Classify the f-fault-tolerant uniform chirotopes of n × m and decide every class.

    ``time_limit`` covers both the classification and the decisions (what is not decided by then
    is ``undecided``); ``class_time`` caps one class.

    Examples
    --------
    >>> a = build_atlas(3, 6, 1)
    >>> a.classes, a.realisable_classes, a.nonrealisable_classes, a.complete
    (1, 1, 0, True)
    """
    from synth.search.enumerate import enumerate_patterns
    t0 = time.monotonic()
    check_request("exact", m, certificates, n=n, faults=faults)
    deadline = None if time_limit is None else t0 + time_limit
    cd = ClassDecider(n, m, faults, class_time=class_time, seed=seed, certificates=certificates,
                      progress=progress, deadline=deadline)
    ps = enumerate_patterns(n, m, faults, criterion="exact", backend=backend, time_limit=time_limit,
                            progress=progress, keep=0, on_class=cd)
    return decide_classes(ps, started=t0, streamed=cd)
