"""Export a design as a MuJoCo model (MJCF): a planar chain driven by its tendons.

The model is an n-link planar chain in the x–z plane (hinge joints about −y,
so a positive angle turns a link counter-clockwise, up against gravity), with
one *fixed tendon* per column of B and one motor per tendon.

Sign convention — the part that is easy to get wrong. In the paper
τ = Bξ with ξ ≥ 0 the tendon *pulls*; by virtual work the tendon is drawn in
by s_j = Σ_i b_ij θ_i when the joints turn by θ (S = Bᵀθ, eq. (1)). MuJoCo's
fixed tendon has length L_j = Σ_i coef_ij q_i and an actuator of gear g on it
applies the joint force qfrc = g·coef_j·f for actuator force f (moment =
g·∂L/∂q); a positive force along a tendon *lengthens* it, so a pull is a
negative tendon force. synth therefore writes

* ``coef = −b_ij``: MuJoCo's tendon length is the physical length, which
  shortens by s_j (up to a constant) as the tendon is drawn in;
* ``gear = −1``: the actuator force f = ξ ≥ 0 is the tension, the tendon
  force g·f = −ξ is a pull, and qfrc_actuator = Σ_j (−1)(−b_j) ξ_j = Bξ;
* ``ctrlrange = forcerange = [t_min, t_max]``: the actuator cannot push and
  never exceeds the tension limit (MuJoCo clamps a control outside it).

A broken tendon is simulated by cutting its transmission (its actuator's gear
set to 0 in the compiled model): whatever its control, it no longer reaches
the joints. :func:`break_tendons` does that on a loaded model.

Examples
--------
>>> xml = to_mjcf([[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]])
>>> '<joint joint="joint1" coef="-1"' in xml and 'gear="-1"' in xml
True
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from synth.errors import InputError
from synth.problem.design import Design, Limits, as_exact_matrix, atomic_write_text


@dataclass(frozen=True)
class ChainGeometry:
    """Link sizes of the exported chain (SI units; only the dynamics depend on them)."""

    link_length: float = 0.1     # m
    link_mass: float = 0.05      # kg, spread along the link (capsule)
    link_radius: float = 0.008   # m, capsule radius (visual + inertia)
    damping: float = 0.0         # N·m·s/rad at every joint
    timestep: float = 0.001      # s

    def validate(self) -> "ChainGeometry":
        for k in ("link_length", "link_mass", "link_radius", "timestep"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and v > 0 and v < float("inf")):
                raise InputError(f"--{k.replace('_', '-')}: expected a positive finite number, got {v!r}")
        if not (0 <= self.damping < float("inf")):
            raise InputError(f"--damping: expected a finite number >= 0, got {self.damping!r}")
        return self


def _num(x) -> str:
    s = repr(float(x))
    return s[:-2] if s.endswith(".0") else s


def _safe(name: str, fallback: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")
    return s or fallback


def to_mjcf(design_or_matrix, limits: Limits | None = None, geometry: ChainGeometry | None = None,
            name: str | None = None) -> str:
    """MJCF text of the tendon-driven planar chain for a design (see module notes for signs).

    Joint ``joint{i}``, tendon ``tendon{j}``, actuator ``tendon{j}`` (1-based).
    """
    design = design_or_matrix if isinstance(design_or_matrix, Design) else \
        Design(matrix=as_exact_matrix(design_or_matrix))
    lim = (limits or design.limits).validate("limits")
    geo = (geometry or ChainGeometry()).validate()
    n, m = design.dof, design.tendons
    B = design.as_array()
    title = name if name is not None else (design.name or f"synth design, {n} joints, {m} tendons")
    L, r = geo.link_length, geo.link_radius
    out = [f"<mujoco model={quoteattr(title)}>",
           "  <!-- written by synth export. Planar chain in the x-z plane, hinges about -y.",
           "       Tendon j: fixed tendon with coef = -b_ij (MuJoCo length = physical length, a pull",
           "       shortens it); motor gear = -1, so control = tension xi_j >= 0 and",
           "       qfrc_actuator = B xi. Controls and forces limited to [tension_min, tension_max].",
           "       Links do not collide: the only forces are gravity, the tendons and joint damping. -->",
           '  <compiler angle="radian" autolimits="true"/>',
           f'  <option timestep="{_num(geo.timestep)}" gravity="0 0 -9.81" integrator="implicitfast"/>',
           "  <default>",
           f'    <joint type="hinge" axis="0 -1 0" damping="{_num(geo.damping)}"/>',
           f'    <geom type="capsule" size="{_num(r)}" contype="0" conaffinity="0" rgba="0.35 0.45 0.7 1"/>',
           "  </default>",
           "  <worldbody>",
           '    <light pos="0 -1 1" dir="0 1 -1"/>',
           f'    <geom name="base" type="cylinder" size="{_num(1.6 * r)} {_num(r)}" euler="1.5708 0 0" '
           'rgba="0.2 0.2 0.2 1"/>']
    ind = "    "
    for i in range(n):
        jn = f"joint{i + 1}"
        note = f"  <!-- {_safe(design.joint_names[i], jn)} -->" if design.joint_names else ""
        pos = "0 0 0" if i == 0 else f"{_num(L)} 0 0"
        out.append(f'{ind}<body name="link{i + 1}" pos="{pos}">')
        out.append(f'{ind}  <joint name="{jn}"/>{note}')
        out.append(f'{ind}  <geom name="link{i + 1}" fromto="0 0 0 {_num(L)} 0 0" mass="{_num(geo.link_mass)}"/>')
        ind += "  "
    for i in reversed(range(n)):
        ind = ind[:-2]
        out.append(f"{ind}</body>")
    out.append("  </worldbody>")
    out.append("  <tendon>")
    for j in range(m):
        tn = f"{_safe(design.tendon_names[j], '')}: " if design.tendon_names else ""
        out.append(f'    <fixed name="tendon{j + 1}">  <!-- {tn}column {j + 1} of B -->')
        for i in range(n):
            if B[i, j] != 0:
                out.append(f'      <joint joint="joint{i + 1}" coef="{_num(-B[i, j])}"/>')
        out.append("    </fixed>")
    out.append("  </tendon>")
    out.append("  <actuator>")
    lo, hi = _num(lim.tension_min), _num(lim.tension_max)
    for j in range(m):
        out.append(f'    <motor name="tendon{j + 1}" tendon="tendon{j + 1}" gear="-1" '
                   f'ctrlrange="{lo} {hi}" forcerange="{lo} {hi}"/>')
    out.append("  </actuator>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


def write_mjcf(design, path: str | Path, **kw) -> Path:
    """Write :func:`to_mjcf` atomically to ``path``."""
    return atomic_write_text(path, to_mjcf(design, **kw), "MJCF file")


def break_tendons(model, broken) -> None:
    """Cut the transmission of the 0-based tendons ``broken`` in a compiled MuJoCo model."""
    for j in broken:
        if not 0 <= j < model.nu:
            raise InputError(f"broken: tendon index {j} out of range 0..{model.nu - 1}")
        model.actuator_gear[j, :] = 0.0
