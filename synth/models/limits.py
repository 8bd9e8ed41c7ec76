"""Physical strengths of a MuJoCo model's pulling elements: the range of |f| each can exert.

A column of B is the joint torque per unit of the actuator's force magnitude |f|
(:mod:`synth.models.mujoco`), so a limit on |f| is a tension limit in B's units and every
capacity comes out in the model's units (N·m, N for MuJoCo's SI default):

* **muscle** — its peak active force F0 (``force``, MuJoCo's ``gainprm[2]``); when that is negative
  MuJoCo sets it automatically to ``scale / actuator_acc0`` (``gainprm[3] / acc0``, the scale over
  the joint acceleration a unit force produces at ``qpos0``), exactly as ``mju_muscleGain`` does.
  |f| ∈ [0, F0]: at full activation, optimal length and zero velocity (the force-length and
  force-velocity factors are 1; passive force is not counted).
* **motor / general with a fixed gain and no bias** — |f| = |gain·x| over the control range (or
  the activation range with dynamics), on the pulling side.
* **forcerange** (any kind) intersects.

An element whose force nothing bounds gets no limit (None): the caller's default is used and
the report says so.

>>> element_limit_text(("muscle", 0.0, 50.0, "muscle force 50"))
'[0, 50] (muscle force 50)'
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.models.mujoco import TendonModel, require_mujoco


@dataclass(frozen=True)
class ElementLimit:
    """The range of |f| one pulling element can exert, and where it came from."""

    name: str
    kind: str
    lower: float
    upper: float | None          # None: nothing in the model bounds it
    source: str


def element_limit_text(t) -> str:
    kind, lo, hi, src = t
    return f"[{lo:g}, {'∞' if hi is None else f'{hi:g}'}] ({src})"


def _side(lo: float, hi: float, s: int) -> tuple[float, float]:
    """The range of s·x for x ∈ [lo, hi], cut at 0 (a pull is s·f ≥ 0)."""
    a, b = sorted((s * lo, s * hi))
    return max(a, 0.0), max(b, 0.0)


def element_limits(tm: TendonModel, cols=None) -> tuple[ElementLimit, ...]:
    """The |f| range of each pulling element (all, or the columns ``cols``)."""
    mj = require_mujoco()
    m = tm.model
    G, D, Bi = mj.mjtGain, mj.mjtDyn, mj.mjtBias
    out = []
    cols = range(len(tm.elements)) if cols is None else cols
    for j in cols:
        e = tm.elements[j]
        a, s = e.actuator, e.force_sign
        gain, dyn, bias = int(m.actuator_gaintype[a]), int(m.actuator_dyntype[a]), int(m.actuator_biastype[a])
        lo, hi, src = 0.0, None, "nothing in the model limits its force"
        if gain == G.mjGAIN_MUSCLE:
            f0 = float(m.actuator_gainprm[a, 2])
            if f0 >= 0:
                hi, src = f0, f"muscle force {f0:g}"
            else:
                acc0 = float(m.actuator_acc0[a])
                scale = float(m.actuator_gainprm[a, 3])
                hi = scale / max(acc0, 1e-15)            # mju_muscleGain: scale / max(mjMINVAL, acc0)
                src = f"muscle force automatic: scale {scale:g} / acc0 {acc0:.6g}"
        elif gain == G.mjGAIN_FIXED and bias == Bi.mjBIAS_NONE:
            k = float(m.actuator_gainprm[a, 0])
            rng = None
            if dyn == D.mjDYN_NONE and m.actuator_ctrllimited[a]:
                rng, what = tuple(float(x) for x in m.actuator_ctrlrange[a]), "control range"
            elif dyn in (D.mjDYN_FILTER, D.mjDYN_FILTEREXACT) and m.actuator_ctrllimited[a]:
                c0, c1 = (float(x) for x in m.actuator_ctrlrange[a])
                rng, what = (min(c0, 0.0), max(c1, 0.0)), "control range (filtered)"
            if dyn != D.mjDYN_NONE and m.actuator_actlimited[a]:
                a0, a1 = (float(x) for x in m.actuator_actrange[a])
                rng = (a0, a1) if rng is None else (max(rng[0], a0), min(rng[1], a1))
                what = "activation range"
            if rng is not None:
                lo, hi = _side(k * rng[0], k * rng[1], s)
                src = f"gain {k:g} × {what} [{rng[0]:g}, {rng[1]:g}]"
        if m.actuator_forcelimited[a]:
            f_lo, f_hi = _side(*(float(x) for x in m.actuator_forcerange[a]), s)
            if hi is None or f_hi < hi:
                src = (f"force range [{m.actuator_forcerange[a][0]:g}, {m.actuator_forcerange[a][1]:g}]"
                       if hi is None else src + f", force range cuts it to {f_hi:g}")
                hi = f_hi
            if f_lo > lo:
                lo = f_lo
        if hi is not None and not (math.isfinite(hi) and hi > lo):
            src += f": no positive pulling force ({lo:g} to {hi:g})"
        out.append(ElementLimit(e.name, e.kind, lo, hi, src))
    return tuple(out)


def model_tension_limits(tm: TendonModel, cols, default_min: float = 0.0, default_max: float = 1.0):
    """(lo, hi, sources) arrays for the columns ``cols``: the model's strengths, defaults where none.

    ``sources`` says, per element, which limit was used.
    """
    lims = element_limits(tm, cols)
    lo = np.array([x.lower for x in lims], dtype=float)
    hi = np.array([default_max if x.upper is None else x.upper for x in lims], dtype=float)
    src = tuple(x.source if x.upper is not None else f"{x.source}: default {default_max:g} used" for x in lims)
    lo = np.where([x.upper is None for x in lims], np.maximum(lo, default_min), lo)
    return lo, hi, src
