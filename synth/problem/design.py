"""Design files: the TOML description of a tendon-driven manipulator.

A design file (``problems/*.toml``) looks like::

    name = "Fig. 2: 2 joints, 5 tendons"
    dof = 2
    tendons = 5
    faults = 1                       # failures to tolerate (default 1)
    structure_matrix = [             # one row per joint, one column per tendon
      [ 1, 1, 1.5, -1.4, -2],
      [-1, 1, 1,   -1,   -1],
    ]
    joint_names = ["base", "tip"]    # optional
    tendon_names = ["t1", ...]       # optional

    [limits]                         # all optional
    tension_min = 0.0
    tension_max = 1.0
    radius_min = 0.0                 # smallest |b_ij| allowed for a nonzero entry
    radius_max = 2.0                 # largest |b_ij|

    [expect]                         # optional known answers, used by the tests
    controllable = true
    fault_tolerance = 1
    satisfies = ["(10)"]

Entries are read exactly: ``1.4`` is 7/5, and strings such as ``"1/3"`` are
allowed. Every error names the file, the field and what was expected.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.signs.exact import fmt, to_fraction


@dataclass(frozen=True)
class Limits:
    """Tension and pulley-radius limits (defaults: tensions in [0, 1])."""

    tension_min: float = 0.0
    tension_max: float = 1.0
    radius_min: float = 0.0
    radius_max: float | None = None

    def validate(self, where: str = "limits") -> "Limits":
        for k in ("tension_min", "tension_max", "radius_min"):
            v = getattr(self, k)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise InputError(f"{where}: {k} must be a finite number, got {v!r}")
        if self.radius_max is not None and (not math.isfinite(self.radius_max) or self.radius_max <= 0):
            raise InputError(f"{where}: radius_max must be a positive finite number, got {self.radius_max!r}")
        if self.tension_min < 0:
            raise InputError(f"{where}: tension_min must be >= 0 (tendons only pull), got {self.tension_min}")
        if self.tension_max <= self.tension_min:
            raise InputError(
                f"{where}: tension_max ({self.tension_max}) must exceed tension_min ({self.tension_min})")
        if self.radius_min < 0:
            raise InputError(f"{where}: radius_min must be >= 0, got {self.radius_min}")
        if self.radius_max is not None and self.radius_min > self.radius_max:
            raise InputError(
                f"{where}: radius_min ({self.radius_min}) must not exceed radius_max ({self.radius_max})")
        return self


@dataclass(frozen=True)
class Design:
    """A manipulator: exact structure matrix B (n joints × m tendons) and limits."""

    matrix: tuple[tuple[Fraction, ...], ...]
    faults: int = 1
    limits: Limits = field(default_factory=Limits)
    name: str = ""
    joint_names: tuple[str, ...] = ()
    tendon_names: tuple[str, ...] = ()
    expect: dict = field(default_factory=dict)
    source: str = ""

    @property
    def dof(self) -> int:
        return len(self.matrix)

    @property
    def tendons(self) -> int:
        return len(self.matrix[0])

    def exact(self) -> list[list[Fraction]]:
        return [list(r) for r in self.matrix]

    def as_array(self) -> np.ndarray:
        return np.array([[float(x) for x in r] for r in self.matrix], dtype=float)

    def with_matrix(self, B) -> "Design":
        return Design(matrix=as_exact_matrix(B), faults=self.faults, limits=self.limits, name=self.name)


#: Nonzero entries are limited to 1e-15 ≤ |b_ij| ≤ 1e15 (any physical moment arm in any
#: length unit): signs are exact at any size, but the float margins (minor values,
#: capacity) would overflow or underflow beyond, e.g. 8×8 minors of 1e40 entries.
MIN_ENTRY, MAX_ENTRY = 1e-15, 1e15


def as_exact_matrix(B, where: str = "structure_matrix") -> tuple[tuple[Fraction, ...], ...]:
    """Validate and read a matrix exactly: rows of equal length, finite numbers."""
    if isinstance(B, np.ndarray):
        if B.ndim != 2:
            raise InputError(f"{where}: expected a 2-D matrix (joints × tendons), got an array of shape {B.shape}")
        B = B.tolist()
    if not isinstance(B, (list, tuple)) or len(B) == 0:
        raise InputError(f"{where}: expected a non-empty list of rows, one per joint")
    rows = []
    for i, row in enumerate(B):
        if not isinstance(row, (list, tuple)) or len(row) == 0:
            raise InputError(f"{where}: row {i + 1} must be a non-empty list of numbers, one per tendon")
        out = []
        for j, x in enumerate(row):
            if isinstance(x, float) and not math.isfinite(x):
                raise InputError(f"{where}: entry ({i + 1}, {j + 1}) is {x}; every entry must be a finite number")
            try:
                out.append(to_fraction(x))
            except (TypeError, ValueError, ZeroDivisionError):
                raise InputError(
                    f"{where}: entry ({i + 1}, {j + 1}) is {x!r}; expected a number such as 1.5 or \"3/2\"") from None
            if out[-1] and not (MIN_ENTRY <= abs(out[-1]) <= MAX_ENTRY):
                raise InputError(f"{where}: entry ({i + 1}, {j + 1}) is {float(out[-1]):g}; nonzero moment arms "
                                 f"must lie between {MIN_ENTRY:g} and {MAX_ENTRY:g} in size (change the length unit)")
        rows.append(tuple(out))
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        lens = ", ".join(str(len(r)) for r in rows)
        raise InputError(f"{where}: ragged rows (lengths {lens}); every joint row needs one entry per tendon")
    n, m = len(rows), len(rows[0])
    if n > m:
        raise InputError(
            f"{where}: {n} joints but only {m} tendons; a controllable manipulator needs at least "
            f"n+1 = {n + 1} tendons")
    return tuple(rows)


def parse_matrix(text: str) -> tuple[tuple[Fraction, ...], ...]:
    """Parse an inline matrix: rows separated by ``;``, entries by spaces or commas.

    >>> row0, row1 = parse_matrix("1 1 1.5; -1 1 1")
    >>> row0
    (Fraction(1, 1), Fraction(1, 1), Fraction(3, 2))
    """
    rows = [r for r in text.replace("\n", ";").split(";")]
    if not text.strip():
        raise InputError("--matrix: empty matrix; give rows separated by ';', e.g. \"1 -1 0; 0 1 -1\"")
    parsed = []
    for i, r in enumerate(rows):
        toks = r.replace(",", " ").split()
        if not toks:
            raise InputError(f"--matrix: row {i + 1} is empty; give rows separated by ';', e.g. \"1 -1 0; 0 1 -1\"")
        row = []
        for t in toks:
            low = t.lower()
            if low in ("nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "-infinity"):
                raise InputError(f"--matrix: row {i + 1} has {t!r}; every entry must be a finite number")
            try:
                row.append(Fraction(t))
            except (ValueError, ZeroDivisionError):
                raise InputError(f"--matrix: row {i + 1} has {t!r}; expected numbers such as 1.5, -2 or 3/4") from None
        parsed.append(row)
    return as_exact_matrix(parsed, where="--matrix")


_TOP_KEYS = {"name", "dof", "tendons", "faults", "structure_matrix", "joint_names", "tendon_names",
             "limits", "expect", "description", "routing", "source"}
_LIMIT_KEYS = {"tension_min", "tension_max", "radius_min", "radius_max"}


def _num(d: dict, key: str, where: str, default=None):
    if key not in d:
        return default
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{where}: {key} must be a number, got {v!r}")
    if not math.isfinite(v):
        raise InputError(f"{where}: {key} must be finite, got {v}")
    return float(v)


def design_from_dict(data: dict[str, Any], where: str = "design") -> Design:
    """Build and validate a :class:`Design` from parsed TOML."""
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise InputError(f"{where}: unknown field(s) {', '.join(sorted(unknown))}; "
                         f"allowed: {', '.join(sorted(_TOP_KEYS))}")
    if "structure_matrix" not in data:
        raise InputError(f"{where}: missing field structure_matrix (a list of rows, one per joint)")
    M = as_exact_matrix(data["structure_matrix"], where=f"{where}: structure_matrix")
    n, m = len(M), len(M[0])
    for key, val in (("dof", n), ("tendons", m)):
        if key in data:
            v = data[key]
            if isinstance(v, bool) or not isinstance(v, int):
                raise InputError(f"{where}: {key} must be an integer, got {v!r}")
            if v != val:
                raise InputError(f"{where}: {key} = {v} but structure_matrix is {n}×{m}; make them agree")
    faults = data.get("faults", 1)
    if isinstance(faults, bool) or not isinstance(faults, int) or faults < 0:
        raise InputError(f"{where}: faults must be a non-negative integer, got {faults!r}")
    if faults > m - n:
        raise InputError(f"{where}: faults = {faults} is impossible with {m} tendons and {n} joints "
                         f"(at most m-n = {m - n} tendons can be lost)")
    lim = data.get("limits", {})
    if not isinstance(lim, dict):
        raise InputError(f"{where}: [limits] must be a table")
    bad = set(lim) - _LIMIT_KEYS
    if bad:
        raise InputError(f"{where}: [limits] unknown field(s) {', '.join(sorted(bad))}; allowed: "
                         f"{', '.join(sorted(_LIMIT_KEYS))}")
    limits = Limits(
        tension_min=_num(lim, "tension_min", f"{where}: [limits]", 0.0),
        tension_max=_num(lim, "tension_max", f"{where}: [limits]", 1.0),
        radius_min=_num(lim, "radius_min", f"{where}: [limits]", 0.0),
        radius_max=_num(lim, "radius_max", f"{where}: [limits]", None),
    ).validate(f"{where}: [limits]")
    names = {}
    for key, count, what in (("joint_names", n, "joint"), ("tendon_names", m, "tendon")):
        v = data.get(key, [])
        if not isinstance(v, list) or not all(isinstance(s, str) for s in v):
            raise InputError(f"{where}: {key} must be a list of strings")
        if v and len(v) != count:
            raise InputError(f"{where}: {key} has {len(v)} names but there are {count} {what}s")
        names[key] = tuple(v)
    expect = data.get("expect", {})
    if not isinstance(expect, dict):
        raise InputError(f"{where}: [expect] must be a table")
    name = data.get("name", "")
    if not isinstance(name, str):
        raise InputError(f"{where}: name must be a string")
    return Design(matrix=M, faults=faults, limits=limits, name=name, expect=expect, source=where, **names)


def load_design(path: str | Path) -> Design:
    """Read and validate a design file; errors name the file and the field."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such file; give the path of a design file (see problems/ for examples)")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{p}: not valid TOML ({e})") from None
    except UnicodeDecodeError:
        raise InputError(f"{p}: not a text file; a design file is TOML") from None
    except OSError as e:
        raise InputError(f"{p}: cannot read the design file ({e.strerror}); give the path of a TOML file") from None
    return design_from_dict(data, where=str(p))


def _toml_num(q: Fraction) -> str:
    if q.denominator == 1:
        return str(q.numerator)
    f = float(q)
    if Fraction(repr(f)) == q:
        return repr(f)
    return f'"{fmt(q)}"'


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def design_to_toml(d: Design, comment: str = "") -> str:
    """Serialise a design so that :func:`load_design` reads back the same exact matrix."""
    lines = []
    if comment:
        lines += [f"# {c}" for c in comment.splitlines()]
    if d.name:
        lines.append(f"name = {_toml_str(d.name)}")
    lines += [f"dof = {d.dof}", f"tendons = {d.tendons}", f"faults = {d.faults}", "structure_matrix = ["]
    for row in d.matrix:
        lines.append("  [" + ", ".join(_toml_num(q) for q in row) + "],")
    lines.append("]")
    if d.joint_names:
        lines.append("joint_names = [" + ", ".join(map(_toml_str, d.joint_names)) + "]")
    if d.tendon_names:
        lines.append("tendon_names = [" + ", ".join(map(_toml_str, d.tendon_names)) + "]")
    L = d.limits
    lines += ["", "[limits]", f"tension_min = {float(L.tension_min)!r}", f"tension_max = {float(L.tension_max)!r}",
              f"radius_min = {float(L.radius_min)!r}"]
    if L.radius_max is not None:
        lines.append(f"radius_max = {float(L.radius_max)!r}")
    return "\n".join(lines) + "\n"


def atomic_write_text(path: str | Path, text: str, what: str = "file") -> Path:
    """Write ``text`` to ``path`` atomically (temp file, then rename).

    Nothing is left half-written: on error the temp file is removed and an
    :class:`InputError` names the path.
    """
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    try:
        tmp.write_text(text)
        tmp.replace(p)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise InputError(f"{p}: cannot write the {what} ({e.strerror})") from None
    return p


def write_design(d: Design, path: str | Path, comment: str = "") -> None:
    """Write atomically (temp file, then rename): nothing is left half-written."""
    atomic_write_text(path, design_to_toml(d, comment), "design file")
