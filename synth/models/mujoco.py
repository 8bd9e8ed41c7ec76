"""Structure matrices from MuJoCo models: pulling elements, moment arms, postures.

A MuJoCo model (MJCF ``.xml``/``.mjcf`` or compiled ``.mjb``) already knows its
tendons' geometry: after the position stage of ``mj_forward`` the tendon
Jacobian ``ten_J`` holds ∂L_t/∂q for every tendon t (its length L_t as a
function of the joint coordinates).

**Sign convention (derived, and tested against ``actuator_moment``,
``qfrc_actuator`` and finite differences of ``ten_length``).** An actuator
on tendon t has length ``gear·L_t``; its scalar force f acts along that
length, so it applies the joint force ``gear·f·∂L_t/∂q``
(``qfrc_actuator = actuator_momentᵀ·f`` with ``actuator_moment = gear·ten_J``)
and pulls on the tendon with tension ``−gear·f``. A *pulling element* is an
actuator on a tendon whose force can take one strict sign s only
(muscles: f ≤ 0; motors/general actuators: the sign their force range or
control range allows), with ``s·gear < 0`` so that it shortens the tendon.
Its column of B is the joint torque per unit of |f|::

    b = s · actuator_moment = −|gear| · ∂L_t/∂q

i.e. −(∂L/∂q)ᵀ per unit of tension, scaled by |gear| (a pull of tension t ≥ 0
produces the torque −t·∂L/∂q: the tendon shortens when it does work).
Entries are moment arms in the model's length unit (metres for MuJoCo's
SI default; radians for hinges, metres for slides).

Left out, and listed with the reason: actuators on joints, sites or bodies
(not a tendon); bidirectional actuators (their force can take both signs);
one-sided actuators that push (``s·gear > 0``: they lengthen the tendon);
actuators whose force is always zero; tendons without any pulling actuator
(passive). Rows are the hinge and slide joints; ball and free joints are
not rows (their coordinates are held at the posture) — a model whose pulling
elements act on a ball or free joint is refused unless ``--joints`` picks a
hinge/slide sub-chain (a floating base whose tendons all lie inside it has
zero moment arms there and is simply noted).

Both storages of ``ten_J`` are handled: MuJoCo ≥ 3.3 keeps it sparse in
compressed rows (``ten_J_rownnz/ten_J_rowadr/ten_J_colind``, on the model in
4.x, on the data in 3.x when ``mj_isSparse``), older versions dense
(ntendon × nv).
"""
from __future__ import annotations

import math
import re
from fractions import Fraction
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from synth.errors import InputError

#: Largest model file read (bytes). The biggest published hand and body models are a few MB
#: (meshes live in separate files); 64 MB keeps a wrong path (a video, a data dump) from
#: being read into memory and handed to the XML parser.
MAX_MODEL_BYTES = 64 * 2**20

#: A moment arm |b_ij| at most this fraction of the largest moment arm of its column is
#: MuJoCo's rounding, not geometry, and is set to exactly 0: ``ten_J`` entries of joints a
#: spatial tendon does not cross come out as ~1e-17 (a difference of site positions that
#: cancels); genuine moment arms of a pulley or via-point are ≥ 1e-6 of the largest one in
#: any sensible model.
MOMENT_ZERO = 1e-10

#: The model's precision: each nonzero moment arm MuJoCo computes may be off by this fraction of
#: its column's largest moment arm (over every joint). MuJoCo's geometry leaves a few ulps of
#: rounding in ``ten_J`` relative to the lever arms it subtracts (an exported pulley of radius 0.3
#: reads back as 0.30000000000000004); 2^-42 (about 2.3e-13, 1024 ulps) covers sites a hundred
#: pulley radii from the joint axis and is far below any geometry. A minor whose sign can change
#: within it is undecided at the model's precision (:mod:`synth.models.precision`).
MOMENT_PRECISION = 2.0 ** -42

#: Largest relative precision accepted (past it a moment arm is not known to three digits).
MAX_PRECISION = 1e-3


def check_precision(relative) -> float:
    """``relative`` as a model precision: a number in [0, MAX_PRECISION], else a one-line InputError."""
    try:
        r = float(relative)
    except (TypeError, ValueError):
        r = math.nan
    if isinstance(relative, bool) or not (0 <= r <= MAX_PRECISION):
        raise InputError(f"precision: expected a relative precision between 0 and {MAX_PRECISION:g} (default "
                         f"{MOMENT_PRECISION:.3g}: 2^-42 of each column's largest moment arm), got {relative!r}",
                         params=("precision",))
    return r


#: A moment arm within the model's precision of a decimal of at most this many significant
#: digits is read as that decimal (a value written in the model, or exported by synth, comes back
#: as it was written: an exactly antiparallel design stays exactly antiparallel); the others are
#: read as MuJoCo's float64, exactly.
MOMENT_DIGITS = 12

#: Failure units: a broken ``tendon`` removes every actuator on it; a lost ``actuator`` only itself.
FAILURE_UNITS = ("tendon", "actuator")

#: Postures on a joint's range are accepted within this (radians or metres): a value typed
#: from a range printed to 6 digits must not be refused for its last digit.
RANGE_SLACK = 1e-6

#: Default range of a hinge without a range (radians): one full turn.
HINGE_DEFAULT_RANGE = (-math.pi, math.pi)


def require_mujoco():
    """The ``mujoco`` module, or a one-line InputError saying how to install it."""
    try:
        import mujoco
    except ImportError:
        raise InputError("reading MuJoCo models needs the mujoco package: pip install mujoco "
                         "(it is a dependency of synth: pip install -e .)") from None
    return mujoco


@dataclass(frozen=True)
class Joint:
    """A hinge or slide joint (one row of B)."""

    name: str
    id: int
    kind: str            # "hinge" | "slide"
    qpos: int            # address in qpos
    dof: int             # address in qvel (column of ten_J)
    limited: bool
    range: tuple[float, float]

    @property
    def unit(self) -> str:
        return "rad" if self.kind == "hinge" else "m"


@dataclass(frozen=True)
class PullingElement:
    """An actuator that can only pull on its tendon (one column of B)."""

    name: str
    actuator: int
    tendon: int
    tendon_name: str
    kind: str            # "muscle" | "motor" | "general"
    force_sign: int      # the one strict sign its force f can take
    gear: float


@dataclass(frozen=True)
class LeftOut:
    """Something of the model that is not a row or column of B, and why."""

    what: str            # "actuator" | "tendon" | "joint"
    name: str
    reason: str

    def __str__(self) -> str:
        return f"{self.what} {self.name}: {self.reason}"


_JNT = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}


def unique_names(mj, model, obj, prefix: str) -> list[str]:
    """Every object's name; an unnamed one gets ``{prefix}{id}``, or, if a named object of that kind
    has that name, ``{prefix}{id}~unnamed`` (``~`` repeated until it is unique): a generated name is
    never a real one.

    >>> mj = require_mujoco()
    >>> m = mj.MjModel.from_xml_string('<mujoco><worldbody><body><joint name="joint1"/><geom size="1"/>'
    ...     '<body><joint/><geom size="1"/></body></body></worldbody></mujoco>')
    >>> unique_names(mj, m, mj.mjtObj.mjOBJ_JOINT, "joint")
    ['joint1', 'joint1~unnamed']
    """
    count = {mj.mjtObj.mjOBJ_JOINT: model.njnt, mj.mjtObj.mjOBJ_ACTUATOR: model.nu,
             mj.mjtObj.mjOBJ_TENDON: model.ntendon, mj.mjtObj.mjOBJ_KEY: model.nkey}[obj]
    names = [mujoco_name(mj, model, obj, i) for i in range(count)]
    taken = {s for s in names if s}
    out = []
    for i, s in enumerate(names):
        if not s:
            s = f"{prefix}{i}"
            while s in taken:
                s += "~" if s.endswith("~unnamed") or s.endswith("~") else "~unnamed"
            taken.add(s)
        out.append(s)
    return out


def mujoco_name(mj, model, obj, i: int) -> str:
    """A model's name as printable text: control characters (a newline, ESC, a bidi override), which
    would be printed raw to the terminal, are shown escaped (``\\n``, ``\\x1b``), as by ``ascii()``."""
    s = mj.mj_id2name(model, obj, i) or ""
    return s if s.isprintable() else "".join(c if c.isprintable() else ascii(c)[1:-1] for c in s)


def _signs_of_range(lo: float, hi: float) -> set[int]:
    s = set()
    if hi > 0:
        s.add(1)
    if lo < 0:
        s.add(-1)
    return s


def force_signs(mj, model, a: int) -> tuple[set[int], str]:
    """The strict signs actuator ``a``'s scalar force can take, and what decided it.

    Muscles (MuJoCo's muscle gain and bias are −F0·FL·FV and −F0·FP): f ≤ 0.
    Gain fixed, no bias (motors, ``general`` without bias): f = gain·x with x
    the control (no dynamics), or the activation of a filter (it follows the
    control from 0, so it stays in the hull of the control range and 0) or of
    a limited integrator (its ``actrange``). ``forcerange`` intersects. Any
    other gain or bias (servos, affine, user) can take both signs unless the
    force range says otherwise.
    """
    G, D, Bi = mj.mjtGain, mj.mjtDyn, mj.mjtBias
    gain, dyn, bias = int(model.actuator_gaintype[a]), int(model.actuator_dyntype[a]), int(model.actuator_biastype[a])
    sg, why = {-1, 1}, "its force can take both signs"
    if gain == G.mjGAIN_MUSCLE and bias in (Bi.mjBIAS_MUSCLE, Bi.mjBIAS_NONE):
        sg, why = {-1}, "muscle (force ≤ 0)"
    elif gain == G.mjGAIN_FIXED and bias == Bi.mjBIAS_NONE:
        k = float(model.actuator_gainprm[a, 0])
        lo, hi, known = -math.inf, math.inf, False
        if dyn == D.mjDYN_NONE and model.actuator_ctrllimited[a]:
            (lo, hi), known = model.actuator_ctrlrange[a], True
        elif dyn in (D.mjDYN_FILTER, D.mjDYN_FILTEREXACT) and model.actuator_ctrllimited[a]:
            lo, hi = model.actuator_ctrlrange[a]
            lo, hi, known = min(lo, 0.0), max(hi, 0.0), True
        if dyn != D.mjDYN_NONE and model.actuator_actlimited[a]:
            alo, ahi = model.actuator_actrange[a]
            lo, hi, known = max(lo, alo), min(hi, ahi), True
        if k == 0:
            sg, why = set(), "its gain is 0"
        elif known:
            xs = _signs_of_range(lo, hi)
            sg = {int(math.copysign(1, k)) * s for s in xs}
            what = "control range" if dyn == D.mjDYN_NONE else "control/activation range"
            why = f"{what} [{lo:g}, {hi:g}] with gain {k:g}"
        else:
            why = "no control range limits its force to one sign"
    if model.actuator_forcelimited[a]:
        flo, fhi = model.actuator_forcerange[a]
        fs = _signs_of_range(flo, fhi)
        if sg - fs:
            why = f"force range [{flo:g}, {fhi:g}]"
        sg = sg & fs
    return sg, why


@dataclass(frozen=True)
class Equality:
    """An equality constraint of the model: ``kind`` joint | tendon | connect | weld | …, the
    ``objects`` it ties (joint1, joint2 for a joint coupling joint1 = f(joint2); one joint: locked),
    ``coef`` its polynomial (joint/tendon), ``active`` at load (``eq_active0``)."""

    kind: str
    objects: tuple[str, ...]
    coef: tuple[float, ...]
    active: bool

    def __str__(self) -> str:
        if self.kind == "joint" and len(self.objects) == 2:
            a, b = self.objects
            return f"{a} = f({b}) (joint equality, polycoef {' '.join(f'{c:g}' for c in self.coef)})"
        if self.kind == "joint":
            return f"{self.objects[0]} locked at {self.coef[0]:g} from its reference (joint equality)"
        return f"{self.kind} equality on {', '.join(self.objects)}"


def read_equalities(mj, model, jnames, tnames) -> tuple[Equality, ...]:
    """The model's equality constraints (``<equality>``), by the names synth uses."""
    out = []
    E = mj.mjtEq
    kinds = {int(E.mjEQ_CONNECT): "connect", int(E.mjEQ_WELD): "weld", int(E.mjEQ_JOINT): "joint",
             int(E.mjEQ_TENDON): "tendon", int(E.mjEQ_DISTANCE): "distance"}
    active = getattr(model, "eq_active0", None)
    for e in range(model.neq):
        k = kinds.get(int(model.eq_type[e]), "flex")
        a, b = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if k in ("joint", "tendon"):
            names = jnames if k == "joint" else tnames
            objs = (names[a],) + ((names[b],) if b >= 0 else ())
            coef = tuple(float(x) for x in model.eq_data[e, :5])
        else:
            objs, coef = (f"{k} #{e}",), ()
        out.append(Equality(k, objs, coef, True if active is None else bool(active[e])))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class TendonModel:
    """A loaded MuJoCo model read as a tendon-driven manipulator.

    ``joints`` are the rows (hinge/slide), ``elements`` the columns (pulling
    actuators), ``left_out`` the rest with the reason. :meth:`structure_matrix`
    gives B at a posture; :meth:`structure_matrices` at many.
    """

    path: str
    model: object
    data: object
    joints: tuple[Joint, ...]
    elements: tuple[PullingElement, ...]
    left_out: tuple[LeftOut, ...]
    other_dofs: tuple[tuple[str, str, tuple[int, ...]], ...] = ()   # (joint name, kind, dof addresses)
    equalities: tuple[Equality, ...] = ()
    _jac: dict = field(default_factory=dict, repr=False)

    # ---- names ---------------------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def tendon_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.elements)

    def joint_index(self, name: str, where: str = "--joints") -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        other = [o[0] for o in self.other_dofs]
        if name in other:
            raise InputError(f"{where}: joint {name!r} is a ball or free joint; synth's rows are hinge and "
                             "slide joints (set ball/free joints with --keyframe)")
        hint = ""
        if any(c in nm for nm in self.joint_names + tuple(other) for c in ',="'):
            hint = f" (a name with a comma, '=' or a quote: {QUOTING})"
        raise InputError(f"{where}: no hinge or slide joint named {name!r} in {self.path}; it has "
                         + _list(self.joint_names) + hint)

    # ---- postures ------------------------------------------------------------------------
    def posture(self, values: dict[str, float] | None = None, keyframe: str | None = None) -> np.ndarray:
        """qpos: ``qpos0``, or a keyframe's, with named hinge/slide joints set (MuJoCo units)."""
        mj, m = require_mujoco(), self.model
        q = np.array(m.qpos0, dtype=float)
        if keyframe is not None:
            names = [mujoco_name(mj, m, mj.mjtObj.mjOBJ_KEY, k) for k in range(m.nkey)]
            if keyframe not in names:
                raise InputError(f"--keyframe: no keyframe named {keyframe!r} in {self.path}; "
                                 + (f"it has {_list(names)}" if any(names) else "it has no named keyframes"))
            q = np.array(m.key_qpos[names.index(keyframe)], dtype=float)
            for j in self.joints:         # MuJoCo loads any keyframe; a posture must lie on the joints' ranges
                lo, hi = j.range
                v = float(q[j.qpos])
                if j.limited and not (lo - RANGE_SLACK <= v <= hi + RANGE_SLACK) and j.name not in (values or {}):
                    raise InputError(f"--keyframe: keyframe {keyframe!r} puts {j.name} at {v:g} {j.unit}, outside its "
                                     f"range [{lo:.6g}, {hi:.6g}] {j.unit}; fix the keyframe, or set the joint with "
                                     f"--posture {j.name}=VALUE")
        for name, v in (values or {}).items():
            j = self.joints[self.joint_index(name, "--posture")]
            if j.kind == "slide" and name in getattr(values, "degrees", ()):
                raise InputError(f"--posture: {name} is a slide joint; give its value in metres, not degrees")
            if not math.isfinite(v):
                raise InputError(f"--posture: {name} = {v}; give a finite number ({j.unit})")
            lo, hi = j.range
            if j.limited and not (lo - RANGE_SLACK <= v <= hi + RANGE_SLACK):
                raise InputError(f"--posture: {name} = {v:g} {j.unit} is outside its range "
                                 f"[{lo:.6g}, {hi:.6g}] {j.unit} (radians for hinges, or write e.g. 30deg)")
            q[j.qpos] = v
        return q

    def posture_dict(self, q: np.ndarray) -> dict[str, float]:
        return {j.name: float(q[j.qpos]) for j in self.joints}

    # ---- Jacobians -----------------------------------------------------------------------
    def _sparsity(self):
        """(row, col) index arrays of ``ten_J``'s stored entries when they are fixed by the model
        (MuJoCo 4: the sparsity lives on the model), else None (dense storage, or MuJoCo 3's
        per-posture sparsity on the data: decoded afresh at every posture)."""
        m = self.model
        if not hasattr(m, "ten_J_rownnz"):
            return None
        return ten_J_indices(np.asarray(m.ten_J_rownnz), np.asarray(m.ten_J_rowadr), np.asarray(m.ten_J_colind))

    def tendon_jacobian(self) -> np.ndarray:
        """Dense ∂L/∂q (ntendon × nv) from ``data.ten_J`` after the position stage."""
        return tendon_jacobian(self.model, self.data)

    def _position_stage(self, q: np.ndarray) -> None:
        mj = require_mujoco()
        self.data.qpos[:] = q
        mj.mj_kinematics(self.model, self.data)
        mj.mj_comPos(self.model, self.data)
        mj.mj_tendon(self.model, self.data)

    def element_matrix(self) -> np.ndarray:
        """(nelements, ntendon) selection with the signed gear: B = (S·J)[:, rows]ᵀ."""
        S = np.zeros((len(self.elements), self.model.ntendon))
        for k, e in enumerate(self.elements):
            S[k, e.tendon] = e.force_sign * e.gear
        return S

    # ---- equality constraints --------------------------------------------------------------
    def coupling_notes(self, rows) -> tuple[list[str], list[dict]]:
        """Notes on the active equality constraints for the analysed ``rows``, and their JSON.

        Raises InputError when a joint coupling ties two analysed rows, or locks one: B's rows would
        be taken as independent coordinates although they are not (pick independent joints with
        ``--joints``)."""
        names = {self.joints[i].name for i in rows}
        notes, js = [], []
        for eq in self.equalities:
            entry = {"kind": eq.kind, "objects": list(eq.objects), "coef": list(eq.coef), "active": eq.active}
            if not eq.active:
                entry["handling"] = "inactive"
            elif eq.kind == "joint":
                inside = [o for o in eq.objects if o in names]
                if len(inside) == len(eq.objects):
                    others = [self.joints[i].name for i in rows if self.joints[i].name not in eq.objects]
                    keep = ",".join(_quote(x) for x in others + list(eq.objects[1:])) or "JOINTS"
                    what = (f"joints {eq.objects[0]} and {eq.objects[1]} are coupled" if len(eq.objects) == 2
                            else f"joint {eq.objects[0]} is locked")
                    raise InputError(f"{self.path}: {what} by an equality constraint ({eq}); synth's rows are "
                                     "independent joints: pick independent ones with --joints, e.g. --joints "
                                     f"{keep}", params=("joints",))
                if inside:
                    other = [o for o in eq.objects if o not in names][0]
                    notes.append(f"joint {other} is coupled to {inside[0]} by an equality constraint; it is held "
                                 "at the posture here (the coupling's torque is not counted)")
                    entry["handling"] = "partner held at the posture"
                else:
                    entry["handling"] = "outside the analysed joints"
            else:
                notes.append(f"{eq}: not modelled (synth analyses the joints as an open chain driven by its "
                             "tendons)")
                entry["handling"] = "not modelled"
            js.append(entry)
        return notes, js

    # ---- failure units ---------------------------------------------------------------------
    def failure_units(self, cols=None, unit: str = "tendon") -> tuple[tuple[int, ...], ...]:
        """Columns of B as failure units: ``tendon`` groups the pulling elements ``cols`` by their
        MuJoCo tendon (a broken tendon removes every actuator on it; its column is their sum, the
        same torques: the actuators' columns are positive multiples of one another), ``actuator``
        keeps one column per pulling element (each may be lost alone)."""
        cols = self._cols(cols)
        if unit not in FAILURE_UNITS:
            raise InputError(f"failure_unit: expected tendon or actuator, got {unit!r}", params=("failure_unit",))
        if unit == "actuator":
            return tuple((j,) for j in cols)
        by: dict[int, list[int]] = {}
        for j in cols:
            by.setdefault(self.elements[j].tendon, []).append(j)
        return tuple(tuple(v) for v in by.values())

    def as_units(self, cols=None) -> tuple[tuple[int, ...], ...]:
        """``cols`` as failure units: pulling-element indices each their own unit, tuples kept."""
        return tuple(tuple(c) if isinstance(c, (tuple, list)) else (int(c),) for c in self._cols(cols))

    def unit_names(self, units) -> tuple[str, ...]:
        """A unit of one pulling element is named by it; a tendon with several by the tendon's name."""
        single = {self.elements[u[0]].name for u in units if len(u) == 1}
        out = []
        for u in units:
            if len(u) == 1:
                out.append(self.elements[u[0]].name)
            else:
                tn = self.elements[u[0]].tendon_name
                out.append(tn if tn not in single else f"{tn} (tendon)")
        return tuple(out)

    def unit_matrix(self, units) -> np.ndarray:
        """(nunits, ntendon) selection with the signed gears summed per unit: B = (S·J)[:, rows]ᵀ."""
        S = np.zeros((len(units), self.model.ntendon))
        for k, u in enumerate(units):
            for j in u:
                e = self.elements[j]
                S[k, e.tendon] += e.force_sign * e.gear
        return S

    def _finite(self, J: np.ndarray, units, sampled: bool = False) -> None:
        """A one-line InputError naming the first non-finite entry of the tendon Jacobian ``J``
        (ntendon × joints) on a tendon of ``units`` (MuJoCo computes NaN or ∞ from a NaN or infinite
        coefficient, or degenerate sites, and does not refuse the model)."""
        used = sorted({self.elements[j].tendon for u in units for j in u})
        bad = np.argwhere(~np.isfinite(J[used]))
        if len(bad):
            t, i = used[bad[0][0]], int(bad[0][1])
            name = next(e.tendon_name for e in self.elements if e.tendon == t)
            at = " at a sampled posture" if sampled else ""
            raise InputError(f"{self.path}: MuJoCo computes a moment arm of {J[t, i]} for tendon {name} on joint "
                             f"{self.joints[i].name}{at}; check that tendon's coefficients and sites (every moment "
                             "arm must be a finite number)")

    def read_matrix(self, q: np.ndarray | None = None, rows=None, units=None,
                    relative: float = MOMENT_PRECISION) -> ReadMatrix:
        """B at posture ``q`` as synth reads it (:class:`ReadMatrix`): rows × failure units
        (default: one unit per pulling element), each nonzero moment arm known within ``relative``
        of its column's largest."""
        mj = require_mujoco()
        relative = check_precision(relative)
        units = tuple((j,) for j in self._cols(None)) if units is None else tuple(tuple(u) for u in units)
        self.data.qpos[:] = self.model.qpos0 if q is None else q
        mj.mj_forward(self.model, self.data)
        J = self.tendon_jacobian()[:, [j.dof for j in self.joints]]
        self._finite(J, units)
        Sg = self.unit_matrix(units)
        used = sorted({self.elements[j].tendon for u in units for j in u})    # another tendon's ∞ must not leak
        full, col = _zeroed((Sg[:, used] @ J[used]).T)
        rows = self._rows(rows)
        raw = full[rows]
        tol = (relative * col).reshape(-1)
        vals, short = snap_short(raw, tol[None, :])
        exact = [list(r) for r in zip(*exact_reading(vals, short))]     # per column
        groups = tuple(self.elements[u[0]].tendon for u in units)
        first: dict[int, int] = {}
        for k, g in enumerate(groups):          # a second unit on one tendon: the first's multiple, exactly
            if g in first:
                a = first[g]
                ratio = Fraction(float(Sg[k, g])) / Fraction(float(Sg[a, g]))
                exact[k] = [ratio * x for x in exact[a]]
                short[:, k] = short[:, a]
            else:
                first[g] = k
        ex = tuple(tuple(exact[k][i] for k in range(len(units))) for i in range(len(rows)))
        fl = np.array([[float(x) for x in r] for r in ex], dtype=float).reshape(len(rows), len(units))
        return ReadMatrix(raw, ex, fl, short, tol, groups, relative)

    def structure_matrix(self, q: np.ndarray | None = None, rows=None, cols=None) -> np.ndarray:
        """B at posture ``q`` (default qpos0) after ``mj_forward``: rows × pulling elements."""
        mj = require_mujoco()
        self.data.qpos[:] = self.model.qpos0 if q is None else q
        mj.mj_forward(self.model, self.data)
        J = self.tendon_jacobian()
        return self._assemble(J[None], rows, cols)[0]

    def structure_matrices(self, Q: np.ndarray, rows=None, cols=None, deadline: float | None = None,
                           progress=None, relative: float | None = None):
        """B at every posture (rows of ``Q`` are full qpos vectors): (N, n, m).

        Runs only the position stage (kinematics, com, tendons), which is all
        ``ten_J`` depends on; stops early at ``deadline`` (time.monotonic) and
        returns the postures done. With ``relative`` (a model precision) it returns
        ``(B, raw, short, tol)``: the values read, MuJoCo's float64, the entries read as short
        decimals, and each column's precision (N, m), as :meth:`read_matrix` per posture.
        """
        import time
        Q = np.atleast_2d(Q)
        idx = self._sparsity()
        nt, nv = self.model.ntendon, self.model.nv
        sel = self._rows(rows)
        # every joint's moment arms, so that rounding is judged against the column's largest
        # over all joints (a tendon that crosses none of ``rows`` has only rounding there)
        dofs = np.array([j.dof for j in self.joints], dtype=np.intp)
        if idx is not None:
            r, c = idx
            keep = np.isin(c, dofs)
            nnz = len(r)
        out = np.zeros((len(Q), nt, len(dofs)))
        pos = np.full(nv, -1, dtype=np.intp)
        pos[dofs] = np.arange(len(dofs))
        done = len(Q)
        for k in range(len(Q)):
            if deadline is not None and k % 64 == 0 and time.monotonic() > deadline:
                done = k
                break
            self._position_stage(Q[k])
            if idx is None:
                out[k] = tendon_jacobian(self.model, self.data)[:, dofs]
            else:
                out[k, r[keep], pos[c[keep]]] = np.asarray(self.data.ten_J)[:nnz][keep]
            if progress is not None and k % 256 == 0:
                progress(k)
        out = out[:done]
        units = self.as_units(cols)
        for k in (np.flatnonzero(~np.isfinite(out).all(axis=(1, 2))).tolist()[:1]):
            self._finite(out[k], units, sampled=True)
        Sg = self.unit_matrix(units)
        used = sorted({self.elements[j].tendon for u in units for j in u})
        B = np.einsum("et,ntj->nje", Sg[:, used], out[:, used])
        if relative is None:
            return _clean(B)[:, sel]
        Bz, col = _zeroed(B)
        tol = check_precision(relative) * col
        vals, short = snap_short(Bz, tol)
        return vals[:, sel] + 0.0, Bz[:, sel], short[:, sel], tol[:, 0, :]

    def _rows(self, rows):
        return list(range(len(self.joints))) if rows is None else list(rows)

    def _cols(self, cols):
        return list(range(len(self.elements))) if cols is None else list(cols)

    def _assemble(self, J: np.ndarray, rows, cols) -> np.ndarray:
        dofs = [j.dof for j in self.joints]       # cleaned over every joint, then ``rows`` kept
        units = self.as_units(cols)
        Sg = self.unit_matrix(units)
        used = sorted({self.elements[j].tendon for u in units for j in u})
        return _clean(np.einsum("et,ntj->nje", Sg[:, used], J[:, used][:, :, dofs]))[:, self._rows(rows)]

    def ball_free_moments(self, q: np.ndarray | None = None) -> dict[str, float]:
        """Largest |moment arm| of any pulling element on each ball/free joint's dofs at q."""
        mj = require_mujoco()
        self.data.qpos[:] = self.model.qpos0 if q is None else q
        mj.mj_forward(self.model, self.data)
        J = self.tendon_jacobian()
        Sg = self.element_matrix()
        out = {}
        for name, _, dofs in self.other_dofs:
            M = Sg @ J[:, list(dofs)]
            scale = np.abs(Sg @ J).max(initial=0.0)
            v = float(np.abs(M).max(initial=0.0))
            out[name] = 0.0 if v <= MOMENT_ZERO * max(scale, 1e-300) else v
        return out

    def crossing(self, rows, q: np.ndarray | None = None, B: np.ndarray | None = None) -> list[int]:
        """Pulling elements with a nonzero moment arm on one of ``rows`` at posture q (``B`` given: its
        columns)."""
        if B is None:
            B = self.structure_matrix(q, rows=rows)
        return [j for j in range(B.shape[-1]) if np.any(B[..., j] != 0)]


def _quote(name: str) -> str:
    """A name as typed in --joints/--posture (double quotes when it has a comma, '=' or a quote)."""
    return '"' + name.replace('"', '""') + '"' if any(c in name for c in ',="') or name != name.strip() else name


def _list(names, k: int = 12) -> str:
    names = [n for n in names if n]
    s = ", ".join(names[:k])
    return s + (f", … ({len(names)} in all)" if len(names) > k else "") if names else "none"


def _zeroed(B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Moment arms below MOMENT_ZERO of their column's largest (over every joint of ``B``) set to
    exactly 0 (per posture), and each column's largest |moment arm| (shape (..., 1, m))."""
    B = np.array(B, dtype=float)
    col = np.abs(B).max(axis=-2, keepdims=True)
    B[np.abs(B) <= MOMENT_ZERO * col] = 0.0
    return B + 0.0, col        # no −0.0


def snap_short(B: np.ndarray, tol) -> tuple[np.ndarray, np.ndarray]:
    """Each nonzero entry replaced by the shortest decimal of at most MOMENT_DIGITS significant
    digits within ``tol`` (broadcast to B) of it, where there is one (as the nearest float).

    Returns the floats and a mask of the entries so read ("short"): the exact value of such an
    entry is its decimal, ``Fraction(repr(x))``; the other entries are kept as they were.

    >>> x, short = snap_short(np.array([[0.30000000000000004, 1.0000000000051, 0.0]]), 1e-13)
    >>> x.tolist(), short.tolist()
    ([[0.3, 1.0000000000051, 0.0]], [[True, False, False]])
    """
    B = np.asarray(B, dtype=float)
    out, short = B.copy(), np.zeros(B.shape, dtype=bool)
    nz = (B != 0) & np.isfinite(B)
    if not nz.any():
        return out, short
    tol = np.broadcast_to(np.asarray(tol, dtype=float), B.shape)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        e = np.floor(np.log10(np.abs(np.where(nz, B, 1.0))))
        todo = nz.copy()
        for d in range(1, MOMENT_DIGITS + 1):
            k = d - 1 - e                               # decimals kept
            ok_k = np.abs(k) <= 22                      # 10^k exact in a double
            p = 10.0 ** np.clip(np.abs(k), 0, 22)
            # the nearest double of the d-digit decimal: one correctly rounded * or / of exact operands;
            # the decimal itself is within half an ulp of it, so |decimal − B| ≤ |cand − B| + ulp(B)
            cand = np.where(k >= 0, np.round(B * p) / p, np.round(B / p) * p)
            ok = todo & ok_k & np.isfinite(cand) & (cand != 0) & (np.abs(cand - B) + np.spacing(np.abs(B)) <= tol)
            out[ok] = cand[ok]
            short |= ok
            todo &= ~ok
            if not todo.any():
                break
    return out, short


def _clean(B: np.ndarray) -> np.ndarray:
    """Moment arms below MOMENT_ZERO of their column's largest set to exactly 0 (per posture), the
    others read as short decimals where that is within the model's precision (:func:`snap_short`)."""
    B, col = _zeroed(B)
    return snap_short(B, MOMENT_PRECISION * col)[0] + 0.0


def exact_reading(values: np.ndarray, short: np.ndarray) -> list[list[Fraction]]:
    """The exact numbers a matrix of moment arms is read as: a short entry its decimal, any other
    entry the float64 itself (``Fraction(x)``, every binary digit)."""
    return [[Fraction(repr(float(x))) if s else Fraction(float(x)) for x, s in zip(r, sr)]
            for r, sr in zip(np.asarray(values).tolist(), np.asarray(short).tolist())]


@dataclass(frozen=True)
class ReadMatrix:
    """B at one posture as synth reads it from MuJoCo, with what is needed to judge its precision.

    ``raw`` holds MuJoCo's float64 moment arms (n × m; below-MOMENT_ZERO entries 0), ``exact``
    the values read (short decimals where within the precision, else the float64 exactly; a
    column of a second actuator on one tendon is the first's times the ratio of their gears,
    exactly), ``values`` their floats, ``short`` the entries read as short decimals, ``tol`` the
    precision of each column's nonzero entries (MOMENT_PRECISION times its largest moment arm
    over every joint), ``groups`` the MuJoCo tendon of each column.
    """

    raw: np.ndarray
    exact: tuple[tuple[Fraction, ...], ...]
    values: np.ndarray
    short: np.ndarray
    tol: np.ndarray
    groups: tuple[int, ...]
    relative: float = MOMENT_PRECISION


def ten_J_indices(rownnz: np.ndarray, rowadr: np.ndarray, colind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of every stored entry of a compressed-row matrix, in storage order.

    >>> r, c = ten_J_indices(np.array([2, 1]), np.array([0, 2]), np.array([0, 3, 1]))
    >>> r.tolist(), c.tolist()
    ([0, 0, 1], [0, 3, 1])
    """
    nnz = int(rowadr[-1] + rownnz[-1]) if len(rownnz) else 0
    rows = np.empty(nnz, dtype=np.intp)
    for t, (k, a) in enumerate(zip(rownnz.tolist(), rowadr.tolist())):
        rows[a:a + k] = t
    return rows, np.asarray(colind[:nnz], dtype=np.intp)


def sparse_to_dense(values, rownnz, rowadr, colind, shape) -> np.ndarray:
    """Dense matrix of a MuJoCo compressed-row matrix (rows may be stored out of order)."""
    out = np.zeros(shape)
    for t in range(shape[0]):
        a, k = int(rowadr[t]), int(rownnz[t])
        out[t, np.asarray(colind[a:a + k], dtype=np.intp)] = values[a:a + k]
    return out


def tendon_jacobian(model, data) -> np.ndarray:
    """Dense ten_J (ntendon × nv) for either storage."""
    nt, nv = model.ntendon, model.nv
    vals = np.asarray(data.ten_J).ravel()
    for src in (model, data):
        if hasattr(src, "ten_J_rownnz"):
            if src is data:
                mj = require_mujoco()
                if not mj.mj_isSparse(model):
                    break
            return sparse_to_dense(vals, src.ten_J_rownnz, src.ten_J_rowadr, src.ten_J_colind, (nt, nv))
    return vals[:nt * nv].reshape(nt, nv).copy()


def actuator_moment(model, data) -> np.ndarray:
    """Dense actuator_moment (nu × nv): sparse (moment_rownnz/…) in MuJoCo ≥ 3.0, dense before."""
    nu, nv = model.nu, model.nv
    vals = np.asarray(data.actuator_moment).ravel()
    if hasattr(data, "moment_rownnz"):
        return sparse_to_dense(vals, data.moment_rownnz, data.moment_rowadr, data.moment_colind, (nu, nv))
    return vals[:nu * nv].reshape(nu, nv).copy()


def load_model_file(path: str | Path):
    """MjModel from an MJCF (.xml/.mjcf) or compiled (.mjb) file, with one-line errors."""
    mj = require_mujoco()
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such file; give the path of a MuJoCo model (.xml, .mjcf or .mjb)")
    if not p.is_file():
        raise InputError(f"{p}: not a file; give the path of a MuJoCo model (.xml, .mjcf or .mjb)")
    try:        # MuJoCo reports an unreadable file as "empty file"
        with open(p, "rb"):
            pass
    except OSError as e:
        raise InputError(f"{p}: cannot read the MuJoCo model ({e.strerror})") from None
    size = p.stat().st_size
    if size > MAX_MODEL_BYTES:
        raise InputError(f"{p}: {size / 2**20:.0f} MB is more than the {MAX_MODEL_BYTES // 2**20} MB a model "
                         "file may have; is this a MuJoCo model?")
    suffix = p.suffix.lower()
    if suffix not in (".xml", ".mjcf", ".mjb"):
        raise InputError(f"{p}: unknown model type {suffix or '(no suffix)'}; expected .xml, .mjcf or .mjb")
    if suffix != ".mjb":        # declared sizes and referenced files, before MuJoCo allocates or opens them
        from synth.models.mjcf_limits import check_mjcf
        check_mjcf(p, MAX_MODEL_BYTES)
    # MuJoCo's default warning handler prints to the terminal and appends to MUJOCO_LOG.TXT in the
    # working directory (a broken .mjb: "Model file has an incomplete header"); while loading, the
    # warnings are collected instead and named in the one-line error if the load fails
    warned: list[str] = []
    old = mj.get_mju_user_warning()
    mj.set_mju_user_warning(warned.append)
    try:
        if suffix == ".mjb":
            return mj.MjModel.from_binary_path(str(p))
        return mj.MjModel.from_xml_path(str(p))
    except Exception as e:  # noqa: BLE001  mujoco raises ValueError (XML, compile) and others for broken files
        msg = re.sub(r"\s+", " ", str(e)).strip() or type(e).__name__
        if warned:
            msg += "; MuJoCo warned: " + re.sub(r"\s+", " ", "; ".join(warned)).strip()
        raise InputError(f"{p}: MuJoCo cannot load this model ({msg[:300]})") from None
    finally:
        mj.set_mju_user_warning(old)


def read_model(path_or_model, data=None, name: str = "") -> TendonModel:
    """Read a model (path, or a loaded ``MjModel``) as a tendon-driven manipulator.

    Raises
    ------
    InputError
        The file cannot be loaded, has no hinge/slide joint, or has no pulling element
        (the message lists what was left out and why).
    """
    mj = require_mujoco()
    if isinstance(path_or_model, (str, Path)):
        model, where = load_model_file(path_or_model), str(path_or_model)
    else:
        model, where = path_or_model, name or "model"
    data = data if data is not None else mj.MjData(model)
    O = mj.mjtObj
    joints, other, left = [], [], []
    jnames = unique_names(mj, model, O.mjOBJ_JOINT, "joint")
    anames = unique_names(mj, model, O.mjOBJ_ACTUATOR, "actuator")
    tnames = unique_names(mj, model, O.mjOBJ_TENDON, "tendon")
    for j in range(model.njnt):
        kind = _JNT.get(int(model.jnt_type[j]), "unknown")
        nm = jnames[j]
        if kind in ("hinge", "slide"):
            lim = bool(model.jnt_limited[j])
            rng = tuple(float(x) for x in model.jnt_range[j]) if lim else (
                HINGE_DEFAULT_RANGE if kind == "hinge" else (-math.inf, math.inf))
            joints.append(Joint(nm, j, kind, int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j]), lim, rng))
        else:
            nd = 6 if kind == "free" else 3
            a = int(model.jnt_dofadr[j])
            other.append((nm, kind, tuple(range(a, a + nd))))
            left.append(LeftOut("joint", nm, f"{kind} joint: not a row (synth's rows are hinge and slide "
                                             "joints); held at the posture"))
    elements, used = [], set()
    T = mj.mjtTrn
    trn_names = {int(T.mjTRN_JOINT): "joint", int(T.mjTRN_JOINTINPARENT): "joint",
                 int(T.mjTRN_SLIDERCRANK): "slider-crank", int(T.mjTRN_SITE): "site", int(T.mjTRN_BODY): "body"}
    for a in range(model.nu):
        nm = anames[a]
        trn = int(model.actuator_trntype[a])
        if trn != int(T.mjTRN_TENDON):
            left.append(LeftOut("actuator", nm, f"acts on a {trn_names.get(trn, 'non-tendon')} "
                                                "transmission, not on a tendon"))
            continue
        t = int(model.actuator_trnid[a, 0])
        used.add(t)
        tn = tnames[t]
        g = float(model.actuator_gear[a, 0])
        sg, why = force_signs(mj, model, a)
        if g == 0 or not sg:
            left.append(LeftOut("actuator", nm, "its gear is 0" if g == 0 else f"its force is always 0 ({why})"))
            continue
        if len(sg) == 2:
            left.append(LeftOut("actuator", nm, f"bidirectional on tendon {tn}: {why} (a tendon only pulls; "
                                                "give it ctrlrange/forcerange of one sign)"))
            continue
        s = next(iter(sg))
        if s * g > 0:
            left.append(LeftOut("actuator", nm, f"pushes on tendon {tn}: force sign {s:+d} with gear {g:g} "
                                                "lengthens it (a pull needs force sign opposite to the gear)"))
            continue
        gain = int(model.actuator_gaintype[a])
        kind = ("muscle" if gain == int(mj.mjtGain.mjGAIN_MUSCLE) else
                "motor" if (gain == int(mj.mjtGain.mjGAIN_FIXED) and model.actuator_gainprm[a, 0] == 1
                            and int(model.actuator_biastype[a]) == 0 and int(model.actuator_dyntype[a]) == 0)
                else "general")
        elements.append(PullingElement(nm, a, t, tn, kind, s, g))
    pulled = {e.tendon for e in elements}
    for t in range(model.ntendon):
        if t not in used:
            left.append(LeftOut("tendon", tnames[t],
                                "passive (no actuator pulls on it)"))
    # tendons reached only by left-out actuators are named there already
    _ = pulled
    if not joints:
        raise InputError(f"{where}: no hinge or slide joint; synth analyses the hinge and slide joints a "
                         "model's tendons cross")
    if not elements:
        why = "; ".join(str(x) for x in left if x.what != "joint")[:400] or "the model has no actuators"
        raise InputError(f"{where}: no pulling elements (muscles, or motors/general actuators on a tendon that "
                         f"only pull); left out: {why}")
    names = [e.name for e in elements]
    dup = sorted({s for s in names if names.count(s) > 1})
    if dup:
        elements = [PullingElement(f"{e.name}#{e.actuator}" if e.name in dup else e.name, e.actuator, e.tendon,
                                   e.tendon_name, e.kind, e.force_sign, e.gear) for e in elements]
    return TendonModel(where, model, data, tuple(joints), tuple(elements), tuple(left), tuple(other),
                       equalities=read_equalities(mj, model, jnames, tnames))


class Posture(dict):
    """Joint name → value in MuJoCo units; ``degrees`` names the values that were typed in degrees."""

    degrees: frozenset = frozenset()


#: How a joint name with a comma, ``=`` or a double quote is written in ``--joints``/``--posture``.
QUOTING = ('put it in double quotes, doubling a quote inside: --joints \'"a,b",c\' or '
           '--posture \'"a,b"=0.3\'')


def split_items(text: str, flag: str) -> list[tuple[str | None, str]]:
    """Split at commas outside double quotes: per item (quoted name or None, the rest of the item).

    A quoted name is taken as written, ``""`` inside it being one quote; the rest is what follows
    its closing quote (``=value`` for a posture).

    >>> split_items('a, "b,c"=1,"d""e"', "--posture")
    [(None, 'a'), ('b,c', '=1'), ('d"e', '')]
    """
    items: list[tuple[str | None, str]] = []
    name: list[str] | None = None
    cur: list[str] = []
    k = 0
    while k <= len(text):
        c = text[k] if k < len(text) else ","
        if c == '"':
            if name is not None or "".join(cur).strip():
                raise InputError(f"{flag}: a double quote inside a name or value ({text!r}); {QUOTING}")
            j, nm = k + 1, []
            while True:
                if j >= len(text):
                    raise InputError(f"{flag}: unclosed double quote in {text!r}; {QUOTING}")
                if text[j] == '"' and text[j + 1:j + 2] == '"':
                    nm.append('"')
                    j += 2
                elif text[j] == '"':
                    break
                else:
                    nm.append(text[j])
                    j += 1
            name, cur, k = nm, [], j + 1
            continue
        if c == ",":
            rest = "".join(cur).strip()
            if name is not None:
                items.append(("".join(name), rest))
            elif rest:
                items.append((None, rest))
            name, cur = None, []
        else:
            cur.append(c)
        k += 1
    return items


def parse_posture(text: str | None) -> dict[str, float]:
    """``"a=0.3, b=-1"`` → {"a": 0.3, "b": -1.0}; ``deg`` (or ``°``) after a hinge's value converts it.
    A name with a comma or ``=`` goes in double quotes (:data:`QUOTING`).

    >>> parse_posture("mcp=0.5, pip = -0.25")
    {'mcp': 0.5, 'pip': -0.25}
    >>> parse_posture("mcp=90deg")["mcp"] == math.pi / 2
    True
    >>> parse_posture('"index,mcp" = 0.5, "a=b"=1')
    {'index,mcp': 0.5, 'a=b': 1.0}
    """
    if text is None:
        return {}
    out = Posture()
    deg = set()
    for quoted, part in split_items(text, "--posture"):
        if quoted is not None:
            if not part.startswith("="):
                raise InputError(f"--posture: {quoted!r} has no =value; e.g. --posture '\"{quoted}\"=0.3'")
            k, v = quoted, part[1:].strip()
        else:
            if "=" not in part:
                raise InputError(f"--posture: {part.strip()!r} is not name=value; e.g. --posture \"mcp=0.5,pip=0.2\" "
                                 f"(a name with a comma or '=': {QUOTING})")
            k, v = (x.strip() for x in part.split("=", 1))
        unit = 1.0
        for suf in ("deg", "°"):
            if v.lower().endswith(suf):
                v, unit = v[: -len(suf)].strip(), math.pi / 180
                deg.add(k)
        try:
            x = float(v) * unit
        except ValueError:
            raise InputError(f"--posture: {k} = {v!r} is not a number (MuJoCo units: radians or metres)") from None
        if not math.isfinite(x):
            raise InputError(f"--posture: {k} = {v}; give a finite number")
        if k in out:
            raise InputError(f"--posture: joint {k!r} given twice")
        out[k] = x
    if not out:
        raise InputError("--posture: empty; give name=value pairs, e.g. --posture \"mcp=0.5,pip=0.2\"")
    out.degrees = frozenset(deg)
    return out


def parse_names(text: str | None, flag: str) -> list[str] | None:
    """Names separated by commas; a name with a comma goes in double quotes (:data:`QUOTING`).

    >>> parse_names('mcp, "index,pip"', "--joints")
    ['mcp', 'index,pip']
    """
    if text is None:
        return None
    names = []
    for quoted, rest in split_items(text, flag):
        if quoted is not None and rest:
            raise InputError(f"{flag}: {rest!r} after the quoted name {quoted!r}; {QUOTING}")
        names.append(rest if quoted is None else quoted)
    names = [s for s in names if s]
    if not names:
        raise InputError(f"{flag}: empty; give joint names separated by commas, e.g. {flag} mcp,pip,dip")
    if len(set(names)) != len(names):
        raise InputError(f"{flag}: a joint is named twice ({text})")
    return names


def is_model_path(path: str | None) -> bool:
    return bool(path) and Path(path).suffix.lower() in (".xml", ".mjcf", ".mjb")
