"""Export a design as a MuJoCo model and read it back before the file is replaced.

:func:`export_mjcf` writes :func:`synth.report.mjcf.to_mjcf` to a temporary
file, loads it with MuJoCo, reads the moment arms back with synth's own model
reader (:meth:`synth.models.mujoco.TendonModel.read_matrix`, what ``synth
check model.xml`` reads) and compares them with B:

- every moment arm MuJoCo computes is within :data:`synth.tolerances.EXPORT_RTOL`
  of its entry of B (relative to the entry; a zero entry reads back as exactly 0),
  at the straight posture and, for the pulley model, at both ends of the joint range;
- the minor signs of the values read (exactly, as ``synth check`` decides them)
  are B's, and so is the fault-tolerance level; the model's precision decides
  every sign the level depends on.

Only then does the file replace the output (atomically). A design MuJoCo cannot
represent — an entry 1e-7 of its column's largest that the pulley geometry
turns into 0, entries 1e-12 and 1e12 in one column — is refused with what to
do: a positive factor on a tendon's column keeps every minor sign (so the fault
tolerance) and changes only the capacity's scale; the fixed tendon model keeps
each coefficient as written. Without MuJoCo installed the file is written and
:attr:`MjcfExport.read_back` is None (nothing was checked).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from synth.errors import InputError
from synth.problem.design import Design, Limits, as_exact_matrix, atomic_write_text
from synth.report.mjcf import (
    MAX_RADIUS_OF_LINK,
    ChainGeometry,
    default_scale,
    exported_names,
    to_mjcf,
    tree_parent,
)
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.combinatorics import minor_index
from synth.signs.minors import compute_minors, exact_minor
from synth.tolerances import EXPORT_RTOL

#: Fraction of the joint range at which the pulley model is read back at its ends (the range
#: itself is where MuJoCo's joint limit acts; the geometry holds to 120° either way).
RANGE_END = 0.999


@dataclass(frozen=True)
class ReadBack:
    """What MuJoCo's model gives back, compared with the design."""

    ok: bool
    postures: int                  # postures read (straight, and both range ends for pulleys)
    largest_error: float           # max |read − b_ij| / |b_ij| over nonzero entries and postures
    level: int                     # the design's fault-tolerance level (exact)
    level_read: int                # the level of the values read at the worst posture (exact)
    signs_differ: int              # minors whose sign read back differs from B's (at the worst posture)
    precision: str | None          # synth check's precision status of the straight posture
    problem: str | None            # the first thing that does not match, in words

    def to_json(self) -> dict:
        return {"ok": self.ok, "postures": self.postures, "largest_relative_error": self.largest_error,
                "tolerance": EXPORT_RTOL, "fault_tolerance": self.level, "fault_tolerance_read": self.level_read,
                "minor_signs_differing": self.signs_differ, "precision": self.precision, "problem": self.problem}


@dataclass(frozen=True)
class MjcfExport:
    """An exported model: where, what MuJoCo loaded, and the read back (None without MuJoCo)."""

    path: Path
    tendon_model: str
    scale: float | None
    mujoco_version: str | None
    nq: int | None
    ntendon: int | None
    nu: int | None
    read_back: ReadBack | None
    parent: tuple[int, ...] | None = None      # the tree exported (None: the chain)


def _design(design_or_matrix) -> Design:
    return design_or_matrix if isinstance(design_or_matrix, Design) else \
        Design(matrix=as_exact_matrix(design_or_matrix))


def _entry(i: int, j: int, b: Fraction, got: float) -> str:
    return f"b[{i + 1},{j + 1}] = {float(b):.6g} reads back as {got:.6g}"


#: Past this many n × n minors the read back decides the fault-tolerance level of the design and of
#: the values read by the LP/MILP method (exact certificates) instead of all minor signs: a
#: 23-joint, 46-tendon hand has C(46, 23) ≈ 8e12 of them.
MAX_READ_BACK_MINORS = 200_000


def _lp_level(M) -> int:
    from synth.analysis.lp import analyse_lp

    return analyse_lp([list(r) for r in M], ranges=False).fault_tolerance


def read_back(design_or_matrix, model, tendon_model: str = "pulley", joint_range: float | None = None) -> ReadBack:
    """Compare a loaded exported model (``mujoco.MjModel``) with the design it was written from.

    ``joint_range`` (degrees, pulley model): the model is also read at ±RANGE_END of it. Past
    :data:`MAX_READ_BACK_MINORS` minors the levels are decided by the LP/MILP method and the minor
    signs are not compared (``signs_differ`` 0, ``precision`` None); every moment arm still is.
    """
    from synth.models.mujoco import read_model
    from synth.models.precision import assess

    d = _design(design_or_matrix)
    n, m = d.dof, d.tendons
    Bq = [list(r) for r in d.matrix]
    B = np.array([[float(x) for x in r] for r in Bq])
    by_lp = math.comb(m, n) > MAX_READ_BACK_MINORS
    signs = None if by_lp else compute_minors(Bq).signs
    level = _lp_level(Bq) if by_lp else fault_tolerance_from_signs(signs, n, m)
    tm = read_model(model, name="the exported model")
    names = exported_names(n, m)

    def result(problem, err=0.0, lvl=level, differ=0, prec=None, k=1):
        return ReadBack(problem is None, k, err, level, lvl, differ, prec, problem)

    if list(tm.joint_names) != names["joints"] or [e.name for e in tm.elements] != names["actuators"]:
        return result(f"MuJoCo reads joints {', '.join(tm.joint_names)} and pulling elements "
                      f"{', '.join(e.name for e in tm.elements) or 'none'}, not the {n} joints and {m} tendons written")
    q0 = np.array(model.qpos0, dtype=float)
    postures = [q0]
    if tendon_model == "pulley" and joint_range:
        a = math.radians(joint_range) * RANGE_END
        postures += [q0 + a, q0 - a]
    worst = 0.0
    mi = None if by_lp else minor_index(n, m)
    precision = None
    for k, q in enumerate(postures):
        rm = tm.read_matrix(q)
        raw = np.asarray(rm.raw, dtype=float)
        zero = B == 0
        if np.any(raw[zero] != 0):
            i, j = map(int, np.argwhere(zero & (raw != 0))[0])
            return result(f"{_entry(i, j, Bq[i][j], raw[i, j])}: a tendon that does not cross a joint moves it",
                          math.inf, k=k + 1)
        rel = np.zeros_like(B)
        rel[~zero] = np.abs(raw[~zero] - B[~zero]) / np.abs(B[~zero])
        worst = max(worst, float(rel.max(initial=0.0)))
        if by_lp:
            lvl, differ = _lp_level(rm.exact), 0
        else:
            read_signs = compute_minors([list(r) for r in rm.exact]).signs
            lvl = fault_tolerance_from_signs(read_signs, n, m)
            differ = int(np.sum(read_signs != signs))
            if k == 0:
                precision = assess(rm, read_signs).status
        if worst > EXPORT_RTOL or differ or lvl != level:
            i, j = map(int, np.unravel_index(int(np.argmax(rel)), rel.shape))
            what = [_entry(i, j, Bq[i][j], raw[i, j])] if rel[i, j] > EXPORT_RTOL else []
            if differ:
                S = tuple(int(c) for c in mi.sets[int(np.flatnonzero(read_signs != signs)[0])])
                name = "D" + ("".join(str(c + 1) for c in S) if m < 10 else str([c + 1 for c in S]))
                what.append(f"{differ} minor sign(s) differ ({name})")
                if not what[:-1]:            # every moment arm is right: the minor itself is below the precision
                    D = exact_minor(Bq, S)
                    what.append(f"{name} of B is {float(D):.3g} against {_column_scale(B, S):.3g} for the product "
                                f"of its columns' lengths, {SIGN_BELOW_PRECISION}")
            if lvl != level:
                what.append(f"it reads back {_level(lvl)}, the design is {_level(level)}")
            where = "" if k == 0 else f" at the {'upper' if k == 1 else 'lower'} end of the joint range"
            return result("; ".join(what) + where, worst, lvl, differ, precision, k + 1)
        if k == 0 and precision == "undecided":
            return result("the minor signs are not decided at the model's precision (synth check would call the "
                          "verdict undecided)", worst, lvl, 0, precision, 1)
    return result(None, worst, level, 0, precision, len(postures))


#: The words of a refusal whose moment arms are all right but a minor's sign is lost in MuJoCo's float64.
SIGN_BELOW_PRECISION = "a sign MuJoCo's float64 moment arms do not keep"


def _column_scale(B: np.ndarray, S) -> float:
    """Hadamard's bound of the minor of columns S: the size a minor of those columns can have."""
    return float(np.prod(np.linalg.norm(B[:, list(S)], axis=0)))


def _level(k: int) -> str:
    return "not controllable" if k < 0 else f"{k}-fault tolerant"


def _advice(tendon_model: str, scale: float | None, geo: ChainGeometry) -> str:
    from synth.models.mujoco import MOMENT_ZERO

    keep = ("(a positive factor on a column or a row keeps every minor sign, so the fault tolerance; only the "
            "capacity changes)")
    if tendon_model == "pulley":
        return (f"pulleys have radius scale·|b_ij| (scale {scale:g} m here, the largest pulley at most "
                f"{MAX_RADIUS_OF_LINK:g} × link_length), so an entry far below B's largest is lost in MuJoCo's "
                f"wrapping geometry: multiply that tendon's column by a positive factor {keep}, or use "
                "tendon_model fixed")
    return (f"synth reads a moment arm below {MOMENT_ZERO:g} of its tendon's largest as 0: multiply that joint's "
            f"row or that tendon's column by a positive factor {keep}")


def export_mjcf(design_or_matrix, path: str | Path, limits: Limits | None = None,
                geometry: ChainGeometry | None = None, tendon_model: str = "pulley", scale: float | None = None,
                name: str | None = None, parent=None) -> MjcfExport:
    """Write the MuJoCo model of a design to ``path`` after reading it back (see the module notes).

    ``parent``: the kinematic tree (see :func:`synth.report.mjcf.to_mjcf`; ``"auto"``: read from B's
    zeros by :func:`synth.report.mjcf.tree_parent`, each finger a chain on the shared base).

    Raises
    ------
    InputError : MuJoCo rejects the model, or reads back other moment arms, minor signs or
        fault tolerance than the design's (the message says which entry and what to do); ``path``
        is then left as it was.
    """
    d = _design(design_or_matrix)
    geo = (geometry or ChainGeometry()).validate()
    empty = [j + 1 for j in range(d.tendons) if all(r[j] == 0 for r in d.matrix)]
    if tendon_model == "fixed" and empty:
        raise InputError(f"tendon_model fixed: tendon {empty[0]} crosses no joint (column {empty[0]} of B is 0), and "
                         "MuJoCo refuses a fixed tendon without joints; use tendon_model pulley (it anchors such a "
                         "tendon to the base) or leave the column out", params=("tendon_model",))
    if tendon_model == "pulley" and scale is None:
        scale = default_scale(d, geo)
    if isinstance(parent, str) and parent == "auto":
        parent = tree_parent(d)
    text = to_mjcf(d, limits=limits, geometry=geo, name=name, tendon_model=tendon_model,
                   scale=scale if tendon_model == "pulley" else None, parent=parent)
    try:
        import mujoco
    except ImportError:
        mujoco = None
    loaded: list = []

    def check(tmp) -> None:           # on the complete temporary file: nothing replaces the output unless it passes
        try:
            model = mujoco.MjModel.from_xml_path(str(tmp))
        except ValueError as e:
            raise InputError(f"{path}: MuJoCo rejects the exported model ({e}); nothing was written") from None
        rb = read_back(d, model, tendon_model, geo.joint_range if tendon_model == "pulley" else None)
        if not rb.ok:
            fix = ("make the design exact where it is degenerate (-1, not -0.9999999999999999) or move it away "
                   "from the degeneracy (synth solve keeps a minor margin)"
                   if SIGN_BELOW_PRECISION in rb.problem or rb.precision == "undecided"
                   else _advice(tendon_model, scale, geo))
            raise InputError(f"{path}: MuJoCo does not represent this design as exported: {rb.problem}; nothing "
                             f"was written. To fix: {fix}",
                             params=("scale", "link_length", "tendon_model"))
        loaded.append((model, rb))

    out = atomic_write_text(path, text, "MJCF file", check=check if mujoco is not None else None)
    tree = None if parent is None else tuple(int(p) for p in parent)
    if not loaded:
        return MjcfExport(out, tendon_model, scale, None, None, None, None, None, tree)
    model, rb = loaded[0]
    return MjcfExport(out, tendon_model, scale, mujoco.__version__, int(model.nq), int(model.ntendon),
                      int(model.nu), rb, tree)
