"""Force sets of a MuJoCo site: its Jacobian, the model's strengths, the analysis with the model's names.

The site's translational Jacobian comes from ``mj_jacSite`` at the posture, over the dofs of the
chosen joints (rows of B); a fingertip pressing on the world with force f is balanced by the
joint torques Jᵀf = B t. Components of the force along which the site cannot move at all (a
planar chain: the axis normal to its plane) are left out and named; a site whose motion spans a
plane that is not a coordinate plane is refused with that advice.

>>> mf = model_forces("problems/index_finger.xml", "tip", keyframe="pinch", faults=1, verify=False)
>>> mf.axes, len(mf.analysis.after)
(('x', 'y', 'z'), 7)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synth.errors import InputError
from synth.forces.analyse import ForceAnalysis, analyse_forces
from synth.forces.polytope import RANK_TOL
from synth.models.check import select
from synth.models.limits import model_tension_limits
from synth.models.mujoco import TendonModel, mujoco_name, parse_names, parse_posture, read_model, require_mujoco

AXES = ("x", "y", "z")


def site_index(tm: TendonModel, site: str) -> int:
    mj = require_mujoco()
    m = tm.model
    names = [mujoco_name(mj, m, mj.mjtObj.mjOBJ_SITE, i) for i in range(m.nsite)]
    if site not in names:
        shown = ", ".join([n for n in names if n][:12]) if any(names) else "no named sites"
        raise InputError(f"--site: no site named {site!r} in {tm.path}; it has {shown}", params=("site",))
    return names.index(site)


def site_jacobian(tm: TendonModel, site: str, q: np.ndarray, rows) -> np.ndarray:
    """3 × len(rows) translational Jacobian of ``site`` at posture q over the joints ``rows``."""
    mj = require_mujoco()
    sid = site_index(tm, site)
    m, d = tm.model, tm.data
    d.qpos[:] = q
    mj.mj_kinematics(m, d)
    mj.mj_comPos(m, d)
    jacp = np.zeros((3, m.nv))
    mj.mj_jacSite(m, d, jacp, None, sid)
    return jacp[:, [tm.joints[i].dof for i in rows]]


def site_jacobians(tm: TendonModel, site: str, Q: np.ndarray, rows) -> np.ndarray:
    """Jacobians at many postures: (N, 3, n)."""
    return np.stack([site_jacobian(tm, site, q, rows) for q in np.atleast_2d(Q)])


def force_axes(J: np.ndarray) -> tuple[int, ...]:
    """The force components the site can move along (rows of J that are not ~0), or an InputError."""
    nrm = np.linalg.norm(J, axis=1)
    keep = tuple(int(i) for i in np.flatnonzero(nrm > RANK_TOL * max(float(nrm.max(initial=0.0)), 1e-300)))
    if not keep:
        raise InputError("--site: the site does not move with these joints (its Jacobian is 0); pick a site on "
                         "the chain of --joints", params=("site",))
    Jk = J[list(keep)]
    if np.linalg.matrix_rank(Jk, tol=RANK_TOL * float(np.abs(Jk).max())) < len(keep):
        raise InputError(f"--site: the site moves in a {np.linalg.matrix_rank(Jk)}-D subspace that is not a "
                         "coordinate plane: the force along its normal is unbounded; rotate the model so that "
                         "the chain moves in a coordinate plane, or add joints", params=("site",))
    return keep


def parse_vector(text: str | None, flag: str) -> np.ndarray | None:
    """``"0,0,-1"`` → array; one-line errors naming the flag."""
    if text is None:
        return None
    try:
        v = np.array([float(s) for s in text.replace(";", ",").split(",") if s.strip()])
    except ValueError:
        raise InputError(f"{flag}: expected numbers separated by commas, e.g. {flag} 0,0,-1, got {text!r}") from None
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise InputError(f"{flag}: expected finite numbers separated by commas, e.g. {flag} 0,0,-1")
    return v


@dataclass(frozen=True)
class ModelForces:
    """The force analysis of a MuJoCo site at one posture, with the model's names and limits."""

    model: TendonModel
    site: str
    rows: tuple[int, ...]
    cols: tuple[int, ...]
    posture: dict
    keyframe: str | None
    axes: tuple[str, ...]
    analysis: ForceAnalysis
    limit_sources: tuple[str, ...]
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.joints[i].name for i in self.rows)

    @property
    def tendon_names(self) -> tuple[str, ...]:
        return tuple(self.model.elements[j].name for j in self.cols)

    def to_json(self) -> dict:
        return {"model": self.model.path, "site": self.site, "posture": self.posture, "keyframe": self.keyframe,
                "joint_names": list(self.joint_names), "tendon_names": list(self.tendon_names),
                "force_axes": list(self.axes), "limit_sources": list(self.limit_sources), "notes": list(self.notes),
                "forces": self.analysis.to_json()}


def tension_arrays(lo_default, hi_default, m: int, tension_min=None, tension_max=None, sources=()):
    """Override the model's limits by the caller's (a scalar or one value per tendon)."""
    lo, hi, src = np.array(lo_default, float), np.array(hi_default, float), list(sources)
    for key, val in (("tension_min", tension_min), ("tension_max", tension_max)):
        if val is None:
            continue
        arr = np.broadcast_to(np.asarray(val, dtype=float), (m,)) if np.ndim(val) == 0 else np.asarray(val, float)
        if arr.shape != (m,):
            raise InputError(f"{key}: {arr.size} values for {m} tendons; give one value or one per tendon",
                             params=(key,))
        if key == "tension_min":
            lo = arr.copy()
        else:
            hi = arr.copy()
    if tension_min is not None or tension_max is not None:
        src = [f"given: [{lo[j]:g}, {hi[j]:g}]" for j in range(m)]
    return lo, hi, tuple(src)


def model_forces(path, site: str, posture: str | dict | None = None, keyframe: str | None = None,
                 joints: str | list[str] | None = None, faults: int = 1, direction=None,
                 tension_min=None, tension_max=None, verify: bool = True) -> ModelForces:
    """The force sets of a MuJoCo site at a posture (intact, after each loss of ``faults``, robust).

    Tension limits: the model's strengths (:func:`synth.models.limits.element_limits`), unless
    ``tension_min``/``tension_max`` (a scalar or one per pulling element) are given.
    """
    tm = path if isinstance(path, TendonModel) else read_model(path)
    vals = parse_posture(posture) if isinstance(posture, str) else (posture or {})
    q = tm.posture(vals, keyframe)
    jn = parse_names(joints, "--joints") if isinstance(joints, str) else joints
    rows, cols, notes = select(tm, jn, q)
    B = tm.structure_matrix(q, rows=rows, cols=cols)
    lo, hi, src = model_tension_limits(tm, cols)
    lo, hi, src = tension_arrays(lo, hi, len(cols), tension_min, tension_max, src)
    J3 = site_jacobian(tm, site, q, rows)
    keep = force_axes(J3)
    axes = tuple(AXES[i] for i in keep)
    if len(keep) < 3:
        notes.append(f"the site moves in the {'-'.join(axes)} plane: forces along "
                     f"{', '.join(AXES[i] for i in range(3) if i not in keep)} are held by the joints' structure "
                     "and left out")
    u = None
    if direction is not None:
        u3 = np.asarray(direction, dtype=float).ravel()
        if u3.shape != (3,):
            raise InputError(f"direction: expected 3 components (x, y, z), got {u3.size}", params=("direction",))
        off = [i for i in range(3) if i not in keep]
        if off and np.abs(u3[off]).max() > 1e-12 * np.abs(u3).max():
            raise InputError(f"direction: the site moves in the {'-'.join(axes)} plane; give a direction in it "
                             f"(component {AXES[off[0]]} = 0)", params=("direction",))
        u = u3[list(keep)]
    fa = analyse_forces(J3[list(keep)], B, lo, hi, faults=faults, direction=u, verify=verify,
                        tendon_names=tuple(tm.elements[j].name for j in cols),
                        limits_source="the model's strengths" if tension_min is None and tension_max is None
                        else "given")
    return ModelForces(tm, site, tuple(rows), tuple(cols), tm.posture_dict(q), keyframe, axes, fa, src,
                       tuple(notes))
