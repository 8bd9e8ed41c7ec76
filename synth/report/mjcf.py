"""Export a design as a MuJoCo model (MJCF): a planar chain driven by its tendons.

The model is an n-link planar chain in the x–z plane (hinge joints about −y,
so a positive angle turns a link counter-clockwise, up against gravity), with
one tendon per column of B and one pull-only motor per tendon. Two tendon
models:

``pulley`` (the default) — a mechanism MuJoCo routes itself. At joint i every
tendon j that crosses it (b_ij ≠ 0) wraps its own wrapping cylinder, coaxial
with the joint, of radius S·|b_ij| (S: metres per unit of B, :func:`default_scale`),
on the side sign(b_ij) (+z for b > 0, −z for b < 0), chosen by a side site;
it enters from a via site on the link before the joint and leaves to a via
site on the link after it, both on the link's centre line at distance
ρ = S·|b_ij| / cos 30° from the joint axis. A tendon that does not cross
joint i (b_ij = 0) but runs on to a later joint passes through a site *on
the joint axis*: both of its segments there end on the axis, so their
lengths do not depend on q_i and the moment arm is exactly zero. Tendon j
starts at an anchor on the base and ends at the via site after the last
joint it crosses. Each tendon lies in its own plane y = y_j, so no wrap is
helical and the wrapping of different tendons never involves the same geom.
While the tendon touches the pulley its length is a constant ∓ S·|b_ij|·q_i, so
its moment arm is constant: contact is lost only after the joint bends by
π − 2·30° = 120° towards the tendon's side, beyond the exported joint range
(±90° by default, at most ±110°).

``fixed`` — one *fixed tendon* per column with coefficients −b_ij (the
linear model; kept for comparison and for designs whose entries are not
lengths).

Sign convention — the part that is easy to get wrong. In the paper
τ = Bξ with ξ ≥ 0 the tendon *pulls*; by virtual work the tendon is drawn in
by s_j = Σ_i b_ij θ_i when the joints turn by θ (S = Bᵀθ, eq. (1)). MuJoCo's
tendon length L_j(q) is the physical length and an actuator of gear g on it
applies the joint force qfrc = g·(∂L_j/∂q)·f for actuator force f; a positive
force *lengthens* the tendon, so a pull is a negative tendon force. synth
writes

* fixed model: ``coef = −b_ij`` so ∂L_j/∂q_i = −b_ij, and ``gear = −1``;
* pulley model: the geometry above, for which ∂L_j/∂q_i = −S·b_ij (MuJoCo
  computes this itself: ``ten_J``), and ``gear = −1/S``;

so in both the actuator force f = ξ ≥ 0 is the tension *in the design's
units* (the physical tendon force of the pulley model is ξ/S newtons when S is
in metres), ``actuator_moment = B`` and ``qfrc_actuator = Bξ``; and
``ctrlrange = forcerange = [t_min, t_max]``: the actuator cannot push and
never exceeds the tension limit (MuJoCo clamps a control outside it).

A broken tendon is simulated by cutting its transmission (its actuator's gear
set to 0 in the compiled model): whatever its control, it no longer reaches
the joints. :func:`break_tendons` does that on a loaded model.
:func:`moment_arms` reads MuJoCo's moment arms back (dense, n × m, from the
sparse ``ten_J``/``actuator_moment``), :func:`exported_names` lists the names
the export uses (joints, tendons, actuators) for readers of the file.
:func:`synth.report.mjcf_export.export_mjcf` writes the file only after MuJoCo
has loaded it and given back B, its minor signs and its fault tolerance.

Examples
--------
>>> xml = to_mjcf([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]], tendon_model="fixed")
>>> '<joint joint="joint1" coef="-1"' in xml and 'gear="-1"' in xml
True
>>> xml = to_mjcf([[1, 0, -1], [0, 1, -1]], scale=0.01)   # pulleys of radius 1 cm
>>> xml.count('type="cylinder" size="0.01 ')                 # one pulley per nonzero entry
4
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from synth.errors import InputError
from synth.problem.design import Design, Limits, as_exact_matrix, atomic_write_text


#: Half-angle β of the wrap geometry: the via sites sit at ρ = r / cos β from the joint axis, so a
#: tendon leaves its pulley β before the via-site direction and stays in contact until the joint
#: bends by π − 2β towards its side (120° for 30°) — 10° beyond the largest allowed joint range.
WRAP_HALF_ANGLE_DEG = 30.0
#: Tilt of a pulley's side site from straight above/below the axis towards the child link: keeps
#: MuJoCo's choice of wrap unambiguous to a 90° + 45° bend away from the tendon (see _side_site).
SIDE_SITE_TILT_DEG = 45.0
#: Largest exported joint range (degrees either side): contact holds to 180 − 2β = 120° on the
#: tendon's side and the wrap choice to 135° on the other.
MAX_JOINT_RANGE_DEG = 110.0
#: Largest pulley radius as a fraction of the link length: the in- and out-sites of two joints on one
#: link sit within ρ = r / cos β ≤ 0.41 L of their joints, so they never cross.
MAX_RADIUS_OF_LINK = 0.35
#: Default scale: the largest pulley is this fraction of the link length.
DEFAULT_RADIUS_OF_LINK = 0.25
TENDON_MODELS = ("pulley", "fixed")


@dataclass(frozen=True)
class ChainGeometry:
    """Link sizes of the exported chain (SI units; only the dynamics depend on them)."""

    link_length: float = 0.1     # m
    link_mass: float = 0.05      # kg, spread along the link (capsule)
    link_radius: float = 0.008   # m, capsule radius (visual + inertia)
    damping: float = 0.0         # N·m·s/rad at every joint
    timestep: float = 0.001      # s
    joint_range: float = 90.0    # degrees either side of straight (pulley model)

    def validate(self) -> "ChainGeometry":
        for k in ("link_length", "link_mass", "link_radius", "timestep", "joint_range"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and v > 0 and v < float("inf")):
                raise InputError(f"{k}: expected a positive finite number, got {v!r}", params=(k,))
        if not (0 <= self.damping < float("inf")):
            raise InputError(f"damping: expected a finite number >= 0, got {self.damping!r}", params=("damping",))
        if self.joint_range > MAX_JOINT_RANGE_DEG:
            raise InputError(f"joint_range: at most {MAX_JOINT_RANGE_DEG:g} degrees (the tendons stay on "
                             f"their pulleys to {180 - 2 * WRAP_HALF_ANGLE_DEG:g}), got {self.joint_range:g}",
                             params=("joint_range",))
        return self


def _num(x) -> str:
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


def _safe(name: str, fallback: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")
    return s or fallback


def _design(design_or_matrix) -> Design:
    return design_or_matrix if isinstance(design_or_matrix, Design) else \
        Design(matrix=as_exact_matrix(design_or_matrix))


def default_scale(design_or_matrix, geometry: ChainGeometry | None = None) -> float:
    """Metres per unit of B so that the largest pulley is a quarter of the link length (1 if B = 0)."""
    B = _design(design_or_matrix).as_array()
    geo = geometry or ChainGeometry()
    big = float(abs(B).max()) if B.size else 0.0
    return DEFAULT_RADIUS_OF_LINK * geo.link_length / big if big > 0 else 1.0


def _check_scale(scale, B, geo: ChainGeometry) -> float:
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (0 < scale < float("inf")):
        raise InputError(f"scale: expected a positive finite number of metres per unit of B, got {scale!r}",
                         params=("scale",))
    big = float(abs(B).max()) if B.size else 0.0
    if big * scale > MAX_RADIUS_OF_LINK * geo.link_length:
        raise InputError(f"scale {scale:g}: the largest pulley would be {big * scale:g} m, more than "
                         f"{MAX_RADIUS_OF_LINK:g} x the link length {geo.link_length:g} m; use scale <= "
                         f"{MAX_RADIUS_OF_LINK * geo.link_length / big:.4g} or a longer link_length",
                         params=("scale", "link_length"))
    return float(scale)


def exported_names(n: int, m: int) -> dict[str, list[str]]:
    """The names :func:`to_mjcf` gives joints, tendons and actuators (actuator j drives tendon j).

    >>> exported_names(2, 3)["actuators"]
    ['tendon1', 'tendon2', 'tendon3']
    """
    return {"joints": [f"joint{i + 1}" for i in range(n)], "tendons": [f"tendon{j + 1}" for j in range(m)],
            "actuators": [f"tendon{j + 1}" for j in range(m)]}


def to_mjcf(design_or_matrix, limits: Limits | None = None, geometry: ChainGeometry | None = None,
            name: str | None = None, tendon_model: str = "pulley", scale: float | None = None,
            parent=None) -> str:
    """MJCF text of the tendon-driven planar chain (or tree) for a design (see module notes for
    geometry and signs).

    Joint ``joint{i}``, tendon ``tendon{j}``, actuator ``tendon{j}`` (1-based). ``scale`` (pulley
    model): metres per unit of B, default :func:`default_scale`; recorded in the file as the custom
    numeric ``synth_scale``. ``parent`` (0-based, −1 for a root, each smaller than its joint; default
    the chain 0 ← 1 ← … ← n−1): the kinematic tree — each joint's link hangs from the end of its
    parent's link, sibling chains fanned out in the plane (:data:`FAN_DEG` apart), and a tendon
    must cross joints of one root-to-leaf path (:func:`tree_parent` reads a tree from B's zeros).
    """
    if tendon_model not in TENDON_MODELS:
        raise InputError(f"tendon_model: expected one of {', '.join(TENDON_MODELS)}, got {tendon_model!r}",
                         params=("tendon_model",))
    design = _design(design_or_matrix)
    lim = (limits or design.limits).validate("limits")
    geo = (geometry or ChainGeometry()).validate()
    n, m = design.dof, design.tendons
    B = design.as_array()
    S = None
    if tendon_model == "pulley":
        S = _check_scale(default_scale(design, geo) if scale is None else scale, B, geo)
    title = name if name is not None else (design.name or f"synth design, {n} joints, {m} tendons")
    parent = _check_parent(parent, n)
    L, r = geo.link_length, geo.link_radius
    if tendon_model == "fixed":
        note = ["  <!-- written by synth export (tendon model: fixed). Planar chain in the x-z plane, hinges",
                "       about -y. Tendon j: fixed tendon with coef = -b_ij (MuJoCo length = physical length,",
                "       a pull shortens it); motor gear = -1, so control = tension xi_j >= 0 and",
                "       qfrc_actuator = B xi. Controls and forces limited to [tension_min, tension_max].",
                "       Links do not collide: the only forces are gravity, the tendons and joint damping. -->"]
    else:
        note = ["  <!-- written by synth export (tendon model: pulley). Planar chain in the x-z plane, hinges",
                f"       about -y. Scale S = {_num(S)} m per unit of B: pulley (i, j) is a wrapping cylinder of",
                "       radius S|b_ij| on joint i's axis, wrapped by tendon j on the +z side if b_ij > 0, -z",
                "       if b_ij < 0 (side sites); a tendon with b_ij = 0 passes through a site on joint i's",
                "       axis (zero moment arm). MuJoCo's moment arm -dL_j/dq_i = S b_ij; motor gear = -1/S,",
                "       so control = tension xi_j >= 0 in B's units, actuator_moment = B, qfrc_actuator = B xi.",
                "       Controls and forces limited to [tension_min, tension_max]. Nothing collides. -->"]
    out = [f"<mujoco model={quoteattr(title)}>", *note,
           '  <compiler angle="radian" autolimits="true"/>',
           f'  <option timestep="{_num(geo.timestep)}" gravity="0 0 -9.81" integrator="implicitfast"/>']
    if S is not None:
        out += ["  <custom>", f'    <numeric name="synth_scale" data="{_num(S)}"/>', "  </custom>"]
    rng = f' range="{_num(-math.radians(geo.joint_range))} {_num(math.radians(geo.joint_range))}"' \
        if tendon_model == "pulley" else ""
    out += ["  <default>",
            f'    <joint type="hinge" axis="0 -1 0" damping="{_num(geo.damping)}"{rng}/>',
            f'    <geom type="capsule" size="{_num(r)}" contype="0" conaffinity="0" rgba="0.35 0.45 0.7 1"/>',
            f'    <site size="{_num(0.15 * r)}" rgba="0.9 0.9 0.9 1"/>',
            "  </default>",
            "  <worldbody>",
            '    <light pos="0 -1 1" dir="0 1 -1"/>',
            f'    <geom name="base" type="cylinder" size="{_num(1.6 * r)} {_num(r)}" euler="1.5708 0 0" '
            'rgba="0.2 0.2 0.2 1"/>']
    per_body: dict[int, list[str]] = {i: [] for i in range(n + 1)}   # 0 = world, i = link i
    tendons: list[list[str]] = []
    if tendon_model == "pulley":
        per_body, tendons = _pulley_routing(B, S, geo, parent)
    out += ["    " + s for s in per_body[0]]
    children: list[list[int]] = [[] for _ in range(n + 1)]     # by body: 0 = world, i + 1 = joint i's link
    for i in range(n):
        children[parent[i] + 1].append(i)

    def body(i: int, ind: str, turn: float) -> None:
        jn = f"joint{i + 1}"
        jnote = f"  <!-- {_safe(design.joint_names[i], jn)} -->" if design.joint_names else ""
        pos = "0 0 0" if parent[i] < 0 else f"{_num(L)} 0 0"
        rot = f' euler="0 {_num(turn)} 0"' if turn else ""
        out.append(f'{ind}<body name="link{i + 1}" pos="{pos}"{rot}>')
        out.append(f'{ind}  <joint name="{jn}"/>{jnote}')
        out.append(f'{ind}  <geom name="link{i + 1}" fromto="0 0 0 {_num(L)} 0 0" mass="{_num(geo.link_mass)}"/>')
        out.extend(f"{ind}  {s}" for s in per_body[i + 1])
        kids = children[i + 1]
        for c, k in zip(_fan(len(kids)), kids):
            body(k, ind + "  ", c)
        out.append(f"{ind}</body>")

    roots = children[0]
    for c, k in zip(_fan(len(roots)), roots):
        body(k, "    ", c)
    out.append("  </worldbody>")
    out.append("  <tendon>")
    for j in range(m):
        tn = f"{_safe(design.tendon_names[j], '')}: " if design.tendon_names else ""
        if tendon_model == "fixed":
            out.append(f'    <fixed name="tendon{j + 1}">  <!-- {tn}column {j + 1} of B -->')
            for i in range(n):
                if B[i, j] != 0:
                    out.append(f'      <joint joint="joint{i + 1}" coef="{_num(-B[i, j])}"/>')
            out.append("    </fixed>")
        else:
            out.append(f'    <spatial name="tendon{j + 1}" width="{_num(0.12 * r)}" rgba="0.9 0.3 0.3 1">  '
                       f'<!-- {tn}column {j + 1} of B -->')
            out += [f"      {s}" for s in tendons[j]]
            out.append("    </spatial>")
    out.append("  </tendon>")
    out.append("  <actuator>")
    los, his = lim.tension_arrays(m)          # one range per actuator: per-tendon strengths carry over
    gear = "-1" if S is None else _num(-1.0 / S)
    for j in range(m):
        lo, hi = _num(los[j]), _num(his[j])
        out.append(f'    <motor name="tendon{j + 1}" tendon="tendon{j + 1}" gear="{gear}" '
                   f'ctrlrange="{lo} {hi}" forcerange="{lo} {hi}"/>')
    out.append("  </actuator>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


#: Angle (degrees) between sibling chains of a tree in the plane. A sibling turned by θ starts at a
#: posture θ away from straight, so θ + joint_range must stay below the 120° of wrap contact: the
#: fan is at most FAN_MAX_DEG either side.
FAN_DEG = 10.0
FAN_MAX_DEG = 9.0


def _fan(k: int) -> list[float]:
    """In-plane turns (radians, about y) of k sibling chains: 0 for one, spread within ±FAN_MAX_DEG."""
    if k <= 1:
        return [0.0] * k
    step = min(FAN_DEG, 2 * FAN_MAX_DEG / (k - 1))
    return [math.radians(step * (c - (k - 1) / 2)) for c in range(k)]


def _check_parent(parent, n: int) -> tuple[int, ...]:
    """The tree as a tuple (default: the chain), or an InputError naming what is wrong."""
    if parent is None:
        return tuple(range(-1, n - 1))
    p = tuple(int(x) for x in parent)
    if len(p) != n or any(not (-1 <= x < i) for i, x in enumerate(p)):
        raise InputError(f"parent: one parent joint per joint ({n}), each -1 (a root) or an earlier joint "
                         f"(0-based), got {list(parent)!r}", params=("parent",))
    return p


def tree_parent(design_or_matrix) -> tuple[int, ...]:
    """A kinematic tree read from B's zeros: joint i hangs from the last earlier joint j every tendon
    crossing i also crosses (−1 if none). A full chain gives the chain; fingers on shared base
    joints give each finger's first joint the last base joint as parent.

    >>> tree_parent([[1, 1, 1, 1], [1, -1, 0, 0], [0, 0, 1, -1]])
    (-1, 0, 0)
    """
    B = _design(design_or_matrix).as_array()
    n = B.shape[0]
    cross = [set(np.flatnonzero(B[i] != 0).tolist()) for i in range(n)]
    return tuple(max((j for j in range(i) if cross[i] <= cross[j]), default=-1) for i in range(n))


def _path(parent, i: int) -> list[int]:
    out = [i]
    while parent[out[-1]] >= 0:
        out.append(parent[out[-1]])
    return out[::-1]


def _pulley_routing(B, S: float, geo: ChainGeometry, parent=None) -> tuple[dict[int, list[str]], list[list[str]]]:
    """Sites and pulleys per body (0 = world, i + 1 = joint i's link) and the path of each spatial
    tendon: from its anchor on the base through every joint from a root down to the deepest
    joint it crosses (an axis site where it does not cross)."""
    n, m = B.shape
    parent = _check_parent(parent, n)
    L, r = geo.link_length, geo.link_radius
    gap = 2.5 * r                                   # distance between tendon planes (visual only)
    cos_b = math.cos(math.radians(WRAP_HALF_ANGLE_DEG))
    per_body: dict[int, list[str]] = {i: [] for i in range(n + 1)}
    paths: list[list[str]] = []
    for j in range(m):
        y = _num((j - (m - 1) / 2) * gap)
        t = f"t{j + 1}"
        per_body[0].append(f'<site name="{t}_anchor" pos="{_num(-0.6 * L)} {y} 0"/>')
        path = [f'<site site="{t}_anchor"/>']
        crossed = [i for i in range(n) if B[i, j] != 0]
        if not crossed:                              # crosses nothing: a tendon fixed to the base
            per_body[0].append(f'<site name="{t}_end" pos="{_num(-0.8 * L)} {y} 0"/>')
            path.append(f'<site site="{t}_end"/>')
        route = _path(parent, crossed[-1]) if crossed else []
        off = [i for i in crossed if i not in route]
        if off:
            raise InputError(f"parent: tendon {j + 1} crosses joints {off[0] + 1} and {crossed[-1] + 1}, which are on "
                             f"different branches of the tree; a tendon crosses the joints of one path towards a "
                             f"leaf", params=("parent",))
        for i in route:
            at = L if parent[i] >= 0 else 0.0        # joint i's position along its parent's x-axis
            pb = parent[i] + 1                       # the body joint i sits on
            b = float(B[i, j])
            if b == 0:                               # through the axis: zero moment arm at joint i
                per_body[i + 1].append(f'<site name="{t}_axis{i + 1}" pos="0 {y} 0"/>')
                path.append(f'<site site="{t}_axis{i + 1}"/>')
                continue
            rad = abs(b) * S
            rho = rad / cos_b
            side = 1.0 if b > 0 else -1.0
            pn = f"pulley{i + 1}_{j + 1}"
            per_body[pb].append(f'<site name="{t}_in{i + 1}" pos="{_num(at - rho)} {y} 0"/>')
            sx, sz = _side_site(rad, side)
            per_body[pb].append(f'<site name="{t}_side{i + 1}" pos="{_num(at + sx)} {y} {_num(sz)}"/>')
            per_body[i + 1].append(f'<geom name="{pn}" type="cylinder" size="{_num(rad)} {_num(gap / 3)}" '
                                   f'pos="0 {y} 0" zaxis="0 1 0" density="0" group="1" '
                                   'rgba="0.3 0.8 0.3 0.5"/>')
            per_body[i + 1].append(f'<site name="{t}_out{i + 1}" pos="{_num(rho)} {y} 0"/>')
            path += [f'<site site="{t}_in{i + 1}"/>', f'<geom geom="{pn}" sidesite="{t}_side{i + 1}"/>',
                     f'<site site="{t}_out{i + 1}"/>']
        paths.append(path)
    return per_body, paths


def _side_site(rad: float, side: float) -> tuple[float, float]:
    """Side site of a pulley in the parent's frame (x along the child link at q = 0), relative to the axis.

    MuJoCo picks the wrap whose path winds like the polyline in-site → side site → out-site, each
    leg's winding taken in (−180°, 180°]. With the side site at angle side·(90° − SIDE_SITE_TILT_DEG)
    both legs stay below 180° for every posture from contact loss on the tendon's side (120°) to
    90° + SIDE_SITE_TILT_DEG on the other; a side site straight above the axis would make the
    out-leg exactly 180° (ambiguous) at a 90° bend away from the tendon.
    """
    a = math.radians(90.0 - SIDE_SITE_TILT_DEG)
    return 1.5 * rad * math.cos(a), side * 1.5 * rad * math.sin(a)


def write_mjcf(design, path: str | Path, **kw) -> Path:
    """Write :func:`to_mjcf` atomically to ``path``, without loading it in MuJoCo.

    :func:`synth.report.mjcf_export.export_mjcf` (what ``synth export`` runs) reads the model back
    and refuses a design MuJoCo cannot represent before it replaces the file.
    """
    return atomic_write_text(path, to_mjcf(design, **kw), "MJCF file")


def break_tendons(model, broken) -> None:
    """Cut the transmission of the 0-based tendons ``broken`` in a compiled MuJoCo model."""
    for j in broken:
        if not 0 <= j < model.nu:
            raise InputError(f"broken: tendon index {j} out of range 0..{model.nu - 1}")
        model.actuator_gear[j, :] = 0.0


def _dense(values, rownnz, rowadr, colind, rows: int, cols: int):
    import numpy as np
    out = np.zeros((rows, cols))
    values = np.asarray(values).ravel()
    if values.size == rows * cols and rownnz is None:
        return values.reshape(rows, cols).copy()
    for r_ in range(rows):
        a, k = int(rowadr[r_]), int(rownnz[r_])
        out[r_, colind[a:a + k]] = values[a:a + k]
    return out


def _sparse_index(model, data, prefix: str):
    for src in (data, model):
        if hasattr(src, f"{prefix}rownnz"):
            return getattr(src, f"{prefix}rownnz"), getattr(src, f"{prefix}rowadr"), getattr(src, f"{prefix}colind")
    return None, None, None


def tendon_jacobian(model, data):
    """MuJoCo's ``ten_J`` = ∂L/∂q as a dense (ntendon × nv) array (after ``mj_forward``; sparse or dense)."""
    return _dense(data.ten_J, *_sparse_index(model, data, "ten_J_"), model.ntendon, model.nv)


def moment_arms(model, data, per_actuator: bool = False):
    """MuJoCo's moment arms, n × m: −ten_J ᵀ (geometric, metres) or ``actuator_moment``ᵀ (per unit control).

    Read from MuJoCo's own arrays after ``mj_forward`` — never from B. For a synth pulley export the
    first is ``synth_scale``·B, the second B.
    """
    if per_actuator:
        return _dense(data.actuator_moment, *_sparse_index(model, data, "moment_"), model.nu, model.nv).T
    return -tendon_jacobian(model, data).T


def model_scale(model) -> float | None:
    """The ``synth_scale`` recorded in a pulley export (metres per unit of B), or None."""
    for k in range(model.nnumeric):
        if model.numeric(k).name == "synth_scale":
            return float(model.numeric_data[model.numeric_adr[k]])
    return None
