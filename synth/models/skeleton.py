"""A MuJoCo model's body tree as a routing topology (a skeleton to design tendons for).

Every hinge and slide joint is a joint of the topology; its parent is the joint before it on
the same body (MuJoCo orders a body's joints), else the last joint of the nearest ancestor
body that has one. Joints with one child continue a chain; a chain ends where the tree
branches or at a leaf, and is named after the body of its first joint. Tendons in the model
are ignored: the skeleton is what synth designs the tendons for.
"""
from __future__ import annotations

from pathlib import Path

from synth.errors import InputError
from synth.models.mujoco import load_model_file, mujoco_name, require_mujoco
from synth.problem.topology import Topology

#: MuJoCo joint types that are rows of B (mjtJoint: free 0, ball 1, slide 2, hinge 3).
_ROW_TYPES = (2, 3)


def topology_from_mujoco(path_or_model, name: str = "") -> Topology:
    """The hinge/slide joints of a MuJoCo model (path, or a loaded ``MjModel``) as a skeleton.

    Raises
    ------
    InputError : the file cannot be loaded, or it has no hinge or slide joint.
    """
    mj = require_mujoco()
    if isinstance(path_or_model, (str, Path)):
        model, where = load_model_file(path_or_model), str(path_or_model)
    else:
        model, where = path_or_model, name or "model"
    O = mj.mjtObj
    rows = [j for j in range(model.njnt) if int(model.jnt_type[j]) in _ROW_TYPES]
    if not rows:
        raise InputError(f"{where}: no hinge or slide joint; a skeleton needs bodies with hinges")
    index = {j: k for k, j in enumerate(rows)}
    last_on_body: dict[int, int] = {}
    parent = []
    for j in rows:
        b = int(model.jnt_bodyid[j])
        p = -1
        if b in last_on_body:
            p = last_on_body[b]
        else:
            a = int(model.body_parentid[b])
            while a > 0 and a not in last_on_body:
                a = int(model.body_parentid[a])
            p = last_on_body.get(a, -1) if a > 0 else -1
        parent.append(p)
        last_on_body[b] = index[j]
    names = []
    for j in rows:
        names.append(mujoco_name(mj, model, O.mjOBJ_JOINT, j) or f"joint{j}")
    seen: dict[str, int] = {}
    for k, nm in enumerate(names):        # unnamed or repeated names get the joint's number
        if nm in seen:
            names[k] = f"{nm}#{k + 1}"
        seen[names[k]] = k
    nch = [0] * len(rows)
    for p in parent:
        if p >= 0:
            nch[p] += 1
    segments, used = [], set()
    for k in range(len(rows)):
        if parent[k] >= 0 and nch[parent[k]] == 1:
            continue                      # continues its parent's chain
        chain = [k]
        while nch[chain[-1]] == 1:
            chain.append(next(c for c in range(chain[-1] + 1, len(rows)) if parent[c] == chain[-1]))
        b = int(model.jnt_bodyid[rows[k]])
        body = mujoco_name(mj, model, O.mjOBJ_BODY, b) or f"body{b}"
        seg = body
        i = 2
        while seg in used:
            seg, i = f"{body}#{i}", i + 1
        used.add(seg)
        segments.append((seg, tuple(chain)))
    return Topology(tuple(names), tuple(parent), tuple(segments), ())
