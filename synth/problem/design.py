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
    # or: joints = ["base", "tip"] and tendons = ["t1", ...] (tendons as a list names them;
    #     tendons as an integer is the count, as above)

    [limits]                         # all optional
    tension_min = 0.0
    tension_max = 1.0                # or one value per tendon: [86, 62, 22, 23, 9, 57, 31]
    radius_min = 0.0                 # smallest |b_ij| allowed for a nonzero entry
    radius_max = 2.0                 # largest |b_ij|

    [forces]                         # optional: the fingertip (read by synth.forces.design)
    link_lengths = [0.045, 0.025, 0.02]   # a planar chain, joint 1 at the origin
    posture = [0.3, 0.6, 0.4]             # joint angles (rad); or jacobian = [[...], [...]] (2 or 3 rows)

    [expect]                         # optional known answers, used by the tests
    controllable = true
    fault_tolerance = 1
    satisfies = ["(10)"]

Entries are read exactly: ``1.4`` is 7/5, and strings such as ``"1/3"`` are
allowed. Every error names the file, the field and what was expected.
"""
from __future__ import annotations

import math
import os
import stat
import sys
import tempfile
import tomllib
import unicodedata
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from synth.errors import InputError
from synth.signs.exact import fmt, to_fraction


@dataclass(frozen=True)
class Limits:
    """Tension and pulley-radius limits (defaults: tensions in [0, 1]).

    ``tension_min`` and ``tension_max`` are each one number for every tendon, or a tuple with one
    value per tendon (a muscle's or motor's own strength); :meth:`tension_arrays` gives both as
    arrays for ``m`` tendons.

    >>> Limits(tension_max=(40.0, 30.0)).tension_arrays(2)[1].tolist()
    [40.0, 30.0]
    >>> Limits(tension_max=(40.0, 30.0)).describe()
    'per tendon: min 0, max 40, 30'
    """

    tension_min: float | tuple[float, ...] = 0.0
    tension_max: float | tuple[float, ...] = 1.0
    radius_min: float = 0.0
    radius_max: float | None = None

    @property
    def per_tendon(self) -> bool:
        """Whether either tension limit is given per tendon."""
        return isinstance(self.tension_min, (tuple, list)) or isinstance(self.tension_max, (tuple, list))

    def tension_arrays(self, m: int, where: str = "limits"):
        """(lo, hi) as float arrays of length ``m``; an InputError when a per-tendon list has another length."""
        out = []
        for k in ("tension_min", "tension_max"):
            v = getattr(self, k)
            if isinstance(v, (tuple, list)):
                if len(v) != m:
                    raise InputError(f"{where}: {k} has {len(v)} values for {m} tendons; give one number, or one "
                                     "per tendon", params=(k,))
                out.append(np.array(v, dtype=float))
            else:
                out.append(np.full(m, float(v)))
        return out[0], out[1]

    def describe(self) -> str:
        """The tension limits as a short text: ``[0, 1]`` or ``per tendon: min 0, max 40, 30``."""
        if not self.per_tendon:
            return f"[{self.tension_min:g}, {self.tension_max:g}]"
        show = lambda v: ", ".join(f"{x:g}" for x in v) if isinstance(v, (tuple, list)) else f"{v:g}"
        return f"per tendon: min {show(self.tension_min)}, max {show(self.tension_max)}"

    def scalar(self, what: str) -> "Limits":
        """These limits, if they are one number for every tendon; else an InputError naming ``what``."""
        if self.per_tendon:
            raise InputError(f"{what} takes one tension_min and one tension_max for every tendon; per-tendon "
                             "limits are used by 'synth check' (capacity, force sets); give single numbers",
                             params=("tension_min", "tension_max"))
        return self

    def proportional(self, m: int):
        """(hi, r) with lo = r·hi for every tendon, when per-tendon limits allow it (lo = 0 always does); else None.

        The torque capacity with such limits is that of B·diag(hi) with tensions in [r, 1].
        """
        lo, hi = self.tension_arrays(m)
        r = lo / hi
        if np.all(np.abs(r - r[0]) <= 1e-12 * max(1.0, float(r.max()))):
            return hi, float(r[0])
        return None

    def validate(self, where: str = "limits", as_params: bool = False) -> "Limits":
        """Check the limits; ``where`` starts every message (a file's ``[limits]`` table, ...).

        With ``as_params`` the limits are a function's parameters (:class:`synth.ProblemSpec`):
        each error lists the fields it names in ``InputError.params``, so the CLI can show its
        flags instead.
        """
        def bad(text: str, *names: str) -> InputError:
            return InputError(f"{where}: {text}" if where else text, params=names if as_params else ())

        if self.per_tendon:
            return self._validate_per_tendon(bad)
        for k in ("tension_min", "tension_max", "radius_min"):
            v = getattr(self, k)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise bad(f"{k} must be a finite number, got {v!r}", k)
        if self.radius_max is not None and (isinstance(self.radius_max, bool)
                                            or not isinstance(self.radius_max, (int, float))
                                            or not math.isfinite(self.radius_max) or self.radius_max <= 0):
            raise bad(f"radius_max must be a positive finite number, got {self.radius_max!r}", "radius_max")
        if self.tension_min < 0:
            raise bad(f"tension_min must be >= 0 (tendons only pull), got {self.tension_min}", "tension_min")
        if self.tension_max <= self.tension_min:
            raise bad(f"tension_max ({self.tension_max}) must exceed tension_min ({self.tension_min})",
                      "tension_max", "tension_min")
        if self.radius_min < 0:
            raise bad(f"radius_min must be >= 0, got {self.radius_min}", "radius_min")
        if self.radius_max is not None and self.radius_min > self.radius_max:
            raise bad(f"radius_min ({self.radius_min}) must not exceed radius_max ({self.radius_max})",
                      "radius_min", "radius_max")
        return self

    def _validate_per_tendon(self, bad) -> "Limits":
        vals = {}
        for k in ("tension_min", "tension_max"):
            v = getattr(self, k)
            seq = v if isinstance(v, (tuple, list)) else (v,)
            if not seq:
                raise bad(f"{k} is an empty list; give one number, or one per tendon", k)
            for i, x in enumerate(seq):
                if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
                    raise bad(f"{k}[{i + 1}] must be a finite number, got {x!r}", k)
            vals[k] = seq
        lo, hi = vals["tension_min"], vals["tension_max"]
        if len(lo) > 1 and len(hi) > 1 and len(lo) != len(hi):
            raise bad(f"tension_min has {len(lo)} values and tension_max {len(hi)}; give one per tendon in both",
                      "tension_min", "tension_max")
        k = max(len(lo), len(hi))
        lo, hi = (lo * k if len(lo) == 1 else lo), (hi * k if len(hi) == 1 else hi)
        for i, (a, b) in enumerate(zip(lo, hi)):
            if a < 0:
                raise bad(f"tension_min of tendon {i + 1} must be >= 0 (tendons only pull), got {a}", "tension_min")
            if b <= a:
                raise bad(f"tension_max of tendon {i + 1} ({b}) must exceed its tension_min ({a})",
                          "tension_max", "tension_min")
        for k in ("radius_min",):
            v = getattr(self, k)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
                raise bad(f"{k} must be a finite number >= 0, got {v!r}", k)
        if self.radius_max is not None and (isinstance(self.radius_max, bool)
                                            or not isinstance(self.radius_max, (int, float))
                                            or not math.isfinite(self.radius_max) or self.radius_max <= 0
                                            or self.radius_min > self.radius_max):
            raise bad(f"radius_max must be a positive finite number at least radius_min, got {self.radius_max!r}",
                      "radius_max")
        as_t = lambda v: tuple(float(x) for x in v) if isinstance(v, (tuple, list)) else float(v)
        return replace(self, tension_min=as_t(self.tension_min), tension_max=as_t(self.tension_max))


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
    topology: Any = None        # a synth.problem.topology.Topology: joints on a tree, tendon paths

    def __post_init__(self):
        # the exact analysis trusts these entries to be Fractions: floats (or strings) given
        # directly are read exactly here, as the file and flag readers do
        if not (isinstance(self.matrix, tuple) and all(isinstance(r, tuple) and all(type(x) is Fraction for x in r)
                                                        for r in self.matrix)):
            object.__setattr__(self, "matrix", as_exact_matrix(self.matrix, self.source or "structure_matrix"))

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


_MIN_Q, _MAX_Q = Fraction("1e-15"), Fraction("1e15")     # the decimal bounds exactly, as a user writes them


def _show(q: Fraction) -> str:
    """A rational of any size in short scientific notation (float() would overflow at 1e309)."""
    try:
        f = float(q)
        if f != 0 and math.isfinite(f):
            return f"{f:g}"
    except OverflowError:
        pass
    sign = "-" if q < 0 else ""
    q = abs(q)
    e = len(str(q.numerator)) - len(str(q.denominator))
    if q < Fraction(10) ** e:
        e -= 1
    return f"{sign}~1e{e:+d}"


def _short(x, n: int = 40) -> str:
    """repr of a value, cut to ``n`` characters (a nested list from a file can be huge)."""
    r = repr(x)
    return r if len(r) <= n else r[:n] + "…"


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
                    f"{where}: entry ({i + 1}, {j + 1}) is {_short(x)}; expected a number such as 1.5 or \"3/2\"") \
                    from None
            if out[-1] and not (_MIN_Q <= abs(out[-1]) <= _MAX_Q):
                raise InputError(f"{where}: entry ({i + 1}, {j + 1}) is {_show(out[-1])}; nonzero moment arms "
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

    Parameters
    ----------
    text : e.g. ``"1 1 1.5; -1 1 1"``; entries are read exactly (decimals, ``"1/3"``).

    Returns
    -------
    tuple of rows of Fractions.

    Raises
    ------
    InputError : rows of different lengths, an entry that is not a finite number, an empty matrix.

    Examples
    --------
    >>> row0, row1 = parse_matrix("1 1 1.5; -1 1 1")
    >>> row0
    (Fraction(1, 1), Fraction(1, 1), Fraction(3, 2))
    """
    rows = [r for r in text.replace("\n", ";").split(";")]
    if not text.strip():
        raise InputError("text: empty matrix; give rows separated by ';', e.g. \"1 -1 0; 0 1 -1\"", params=("text",))
    parsed = []
    for i, r in enumerate(rows):
        toks = r.replace(",", " ").split()
        if not toks:
            raise InputError(f"text: row {i + 1} is empty; give rows separated by ';', e.g. \"1 -1 0; 0 1 -1\"", params=("text",))
        row = []
        for t in toks:
            low = t.lower()
            if low in ("nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "-infinity"):
                raise InputError(f"text: row {i + 1} has {t!r}; every entry must be a finite number", params=("text",))
            try:
                row.append(to_fraction(t))
            except (ValueError, ZeroDivisionError):
                raise InputError(f"text: row {i + 1} has {t!r}; expected numbers such as 1.5, -2 or 3/4", params=("text",)) from None
        parsed.append(row)
    try:
        return as_exact_matrix(parsed, where="text")
    except InputError as e:
        e.params = ("text",)          # the CLI names its flag (--matrix) in its place
        raise


#: Longest name or label kept (a title line; MJCF names).
MAX_LABEL = 200


def check_label(s: str, where: str) -> str:
    """A name printed to a terminal and written into TOML/MJCF: printable, one line, not too long.

    Control characters (ESC sequences, newlines, NUL), bidirectional overrides
    and unpaired surrogates are refused, not copied raw to the terminal.

    >>> check_label("finger 1", "name")
    'finger 1'
    >>> check_label("a\x1b[2Jb", "name")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: name: character 2 is a control character (U+001B); names must be printable text
    """
    if len(s) > MAX_LABEL:
        raise InputError(f"{where}: {len(s)} characters; at most {MAX_LABEL}")
    for k, ch in enumerate(s):
        cat = unicodedata.category(ch)
        if cat in ("Cc", "Cs", "Zl", "Zp") or ch in _BIDI:
            raise InputError(f"{where}: character {k + 1} is a control character (U+{ord(ch):04X}); "
                             "names must be printable text")
    return s


_BIDI = set("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")


_TOP_KEYS = {"forces", "name", "dof", "tendons", "faults", "structure_matrix", "joint_names", "tendon_names",
             "limits", "expect", "description", "routing", "source", "joints", "topology"}


def _name_aliases(data: dict[str, Any], where: str) -> dict[str, Any]:
    """``joints = [...]`` names the joints; ``tendons = [...]`` (a list; an integer stays the count) names the tendons."""
    data = dict(data)
    for alias, key in (("joints", "joint_names"), ("tendons", "tendon_names")):
        v = data.get(alias)
        if isinstance(v, list):
            if key in data:
                raise InputError(f"{where}: give the names once: {alias} = [...] or {key} = [...], not both")
            data[key] = data.pop(alias)
        elif alias == "joints" and alias in data:
            raise InputError(f"{where}: joints must be a list of names, e.g. joints = [\"mcp\", \"pip\"]; got {v!r}")
    return data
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


def _num_or_list(d: dict, key: str, where: str, default, m: int):
    """A number, or a list of one number per tendon (a tuple of floats)."""
    v = d.get(key)
    if not isinstance(v, list):
        return _num(d, key, where, default)
    if len(v) != m:
        raise InputError(f"{where}: {key} has {len(v)} values but there are {m} tendons; give one number, or one "
                         "per tendon")
    out = []
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise InputError(f"{where}: {key}[{i + 1}] must be a finite number, got {x!r}")
        out.append(float(x))
    return tuple(out)


def design_from_dict(data: dict[str, Any], where: str = "design") -> Design:
    """Build and validate a :class:`Design` from parsed TOML."""
    data = _name_aliases(data, where)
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
    faults = data.get("faults", min(1, m - n))     # default 1, or 0 where no tendon can be lost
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
        tension_min=_num_or_list(lim, "tension_min", f"{where}: [limits]", 0.0, m),
        tension_max=_num_or_list(lim, "tension_max", f"{where}: [limits]", 1.0, m),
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
        for k, s_ in enumerate(v):
            check_label(s_, f"{where}: {key}[{k + 1}]")
        names[key] = tuple(v)
    expect = data.get("expect", {})
    if not isinstance(expect, dict):
        raise InputError(f"{where}: [expect] must be a table")
    name = data.get("name", "")
    if not isinstance(name, str):
        raise InputError(f"{where}: name must be a string")
    check_label(name, f"{where}: name")
    topo = None
    if "topology" in data:
        topo = design_topology(data["topology"], M, where)
        if not names["joint_names"]:
            names["joint_names"] = topo.joint_names
        if not names["tendon_names"]:
            names["tendon_names"] = topo.tendon_names
    return Design(matrix=M, faults=faults, limits=limits, name=name, expect=expect, source=where, topology=topo,
                  **names)


def design_topology(table, M, where: str = "design"):
    """The ``[topology]`` table of a design file, checked against its matrix (sizes, zeros off the paths)."""
    from synth.problem.topology import topology_from_table
    try:
        t = topology_from_table(table)
    except InputError as e:
        raise InputError(f"{where}: {e}") from None
    n, m = len(M), len(M[0])
    if (t.n, t.m) != (n, m):
        raise InputError(f"{where}: [topology] has {t.n} joints and {t.m} tendons but structure_matrix is {n}×{m}; "
                         "make them agree")
    mask = t.mask()
    for i in range(n):
        for j in range(m):
            if M[i][j] != 0 and not mask[i, j]:
                raise InputError(f"{where}: entry ({i + 1}, {j + 1}) is nonzero but [topology] says tendon "
                                 f"{t.tendon_names[j]} does not cross joint {t.joint_names[i]}")
    return t


def load_design(path: str | Path) -> Design:
    """Read and validate a design file (TOML, see the module docstring).

    Parameters
    ----------
    path : the file, e.g. ``problems/fig2.toml``.

    Returns
    -------
    Design : the exact matrix (entries read as rationals: ``1.4`` is 7/5), faults, limits, names.

    Raises
    ------
    InputError : a missing or unreadable file, bad TOML, a wrong shape or value; the message
        names the file and the field.

    Examples
    --------
    >>> d = load_design("problems/fig2.toml")
    >>> d.dof, d.tendons, d.matrix[0][2]
    (2, 5, Fraction(3, 2))
    """
    p = Path(path)
    text = read_text_file(p, what="design file (TOML, see problems/ for examples)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{p}: not valid TOML ({e})") from None
    except RecursionError:
        raise InputError(f"{p}: not valid TOML (nested too deeply)") from None
    except ValueError:          # an integer of more digits than Python converts (4,300)
        raise InputError(f"{p}: a number of more than {sys.get_int_max_str_digits():,} digits; moment arms are at "
                         f"most {MAX_ENTRY:g} (change the length unit)") from None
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
    if d.topology is not None:
        tt = d.topology.to_table()
        lines += ["", "[topology]"]
        for k in ("joints", "parents", "tendon_names", "free_ends"):
            lines.append(f"{k} = [" + ", ".join(map(_toml_str, tt[k])) + "]")
        lines.append("tendons = [" + ", ".join("[" + ", ".join(map(_toml_str, p)) + "]" for p in tt["tendons"]) + "]")
        lines += ["", "[topology.segments]"]
        lines += [f"{_toml_str(k)} = [" + ", ".join(map(_toml_str, v)) + "]" for k, v in tt["segments"].items()]
    tl = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]" if isinstance(v, (tuple, list)) else repr(float(v))
    lines += ["", "[limits]", f"tension_min = {tl(L.tension_min)}", f"tension_max = {tl(L.tension_max)}",
              f"radius_min = {float(L.radius_min)!r}"]
    if L.radius_max is not None:
        lines.append(f"radius_max = {float(L.radius_max)!r}")
    return "\n".join(lines) + "\n"


#: Largest text file synth reads (design files, pattern files, MJCF): a 20 × 200 design is
#: about 40 kB; a file past this is refused before a byte is read (``check /dev/zero``).
MAX_TEXT_BYTES = 8 * 1024 * 1024


def read_text_file(path: str | Path, max_bytes: int = MAX_TEXT_BYTES, what: str = "file") -> str:
    """Read a UTF-8 text file, bounded: stat first, refuse what is not a regular file or too big.

    A UTF-8 byte-order mark is dropped; errors are :class:`InputError` naming
    the path (no such file, a directory, a device or FIFO, too large, not
    UTF-8, unreadable). At most ``max_bytes + 1`` bytes are ever read, so a
    file that grows while it is read is refused too.

    >>> read_text_file("/dev/zero", what="design file")
    Traceback (most recent call last):
    ...
    synth.errors.InputError: /dev/zero: not a regular file (a character device); give the path of a design file
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputError(f"{p}: no such file; give the path of a {what}") from None
    except OSError as e:
        raise InputError(f"{p}: cannot read the {what} ({e.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a character device" if stat.S_ISCHR(st.st_mode)
                else "a block device" if stat.S_ISBLK(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode)
                else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a file")
        raise InputError(f"{p}: not a regular file ({kind}); give the path of a {what}")
    if st.st_size > max_bytes:
        raise InputError(f"{p}: {st.st_size:,} bytes; a {what} may have at most {max_bytes:,} bytes")
    try:
        with open(p, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as e:
        raise InputError(f"{p}: cannot read the {what} ({e.strerror})") from None
    if len(data) > max_bytes:
        raise InputError(f"{p}: more than {max_bytes:,} bytes; a {what} may have at most {max_bytes:,} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{p}: not UTF-8 text; a {what} is a text file") from None


def _kind_of(mode: int) -> str:
    return ("a directory" if stat.S_ISDIR(mode) else "a character device" if stat.S_ISCHR(mode)
            else "a block device" if stat.S_ISBLK(mode) else "a FIFO" if stat.S_ISFIFO(mode)
            else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")


def check_output_path(path: str | Path, what: str = "file", flag: str = "") -> Path:
    """Check before any work that ``path`` can be written; return the path written to.

    Policy (every synth writer): the directory must exist and be writable; an
    existing target must be a regular file — directories, devices, FIFOs and
    sockets are refused; a symlink is *written through* (its target is
    replaced atomically, the link stays; a dangling link is refused). The file
    is replaced atomically by :func:`atomic_write_text`, keeping the mode of
    the file it replaces.
    """
    label = f"{flag}: " if flag else ""
    p = Path(path)
    if not str(path).strip():
        raise InputError(f"{label}empty file name; give the path of the {what}")
    bad = next((c for c in str(path) if unicodedata.category(c) == "Cc"), None)
    if bad is not None:     # a newline or ESC in a name would be printed raw ("wrote a<newline>b")
        raise InputError(f"{label}{ascii(str(path))[1:-1][:80]}: the file name has a control character "
                         f"(U+{ord(bad):04X}); give a printable name")
    if os.path.islink(p):
        try:
            target = Path(os.path.realpath(p))
        except OSError as e:  # pragma: no cover - a symlink loop
            raise InputError(f"{label}{p}: cannot resolve the symbolic link ({e.strerror})") from None
        if not target.exists():
            raise InputError(f"{label}{p}: a symbolic link to {target}, which does not exist; remove the link "
                             "or point it at a file")
        p = target
    if p.exists():
        mode = os.stat(p).st_mode
        if not stat.S_ISREG(mode):
            raise InputError(f"{label}{p}: {_kind_of(mode)}; give the path of a regular file for the {what}")
        if not os.access(p, os.W_OK):
            raise InputError(f"{label}{p}: the existing {what} is not writable")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        raise InputError(f"{label}{p}: directory {parent} does not exist; create it first")
    if not parent.is_dir():
        raise InputError(f"{label}{p}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{label}{p}: directory {parent} is not writable")
    return p


def atomic_write_bytes(path: str | Path, data: bytes, what: str = "file", check=None) -> Path:
    """Write ``data`` to ``path`` atomically (unique temp file in the same directory, then rename).

    Nothing is left half-written and a failure leaves an existing file
    untouched: on any error the temp file is removed and an
    :class:`InputError` names the path. ``check(temp_path)``, if given, runs
    on the complete temp file before it replaces the target (e.g. "MuJoCo
    loads it"); if it raises, the old file stays. Symlinks are written
    through and modes kept (:func:`check_output_path`).
    """
    p = check_output_path(path, what)
    mode = os.stat(p).st_mode & 0o7777 if p.exists() else None
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if mode is None:
            um = os.umask(0)
            os.umask(um)
            mode = 0o666 & ~um
        os.chmod(tmp, mode)
        if check is not None:
            check(Path(tmp))
        os.replace(tmp, p)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise InputError(f"{p}: cannot write the {what} ({e.strerror})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def atomic_write_text(path: str | Path, text: str, what: str = "file", check=None) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"), what, check)


def write_design(d: Design, path: str | Path, comment: str = "") -> None:
    """Write a design file that :func:`load_design` reads back exactly.

    Written atomically (temp file, then rename): nothing is left half-written.

    Parameters
    ----------
    d : the design.
    path : the file to write.
    comment : lines written as ``#`` comments at the top.

    Returns
    -------
    None : the file is written (or left as it was on an error).

    Raises
    ------
    InputError : the path cannot be written (the message says why).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = load_design("problems/fig2.toml")
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "copy.toml"
    >>> write_design(d, p, comment="a copy")
    >>> load_design(p).matrix == d.matrix
    True
    """
    atomic_write_text(path, design_to_toml(d, comment), "design file")
