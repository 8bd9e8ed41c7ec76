"""Write the MuJoCo models of problems/: a 3-joint finger and a 23-joint, 39-muscle hand.

    .venv/bin/python problems/make_hand.py        # rewrites finger_3joint.xml and hand_23joint.xml

Both are tendon-driven chains whose tendons are MuJoCo *spatial* tendons routed
through sites. Where a tendon crosses a joint it passes a site on the parent
link just before the joint and one on the child link just after it, both at
the offset (y, z) from the joint axis: MuJoCo computes the moment arm from
that geometry, and it changes with the joint angle (at 0 it is the offset
itself; as the joint turns, the straight segment between the two sites
swings, and far enough it crosses to the other side of the axis, so the
moment arm changes sign). A tendon's length depends on joint i only through
its segment across joint i.

* ``finger_3joint.xml``: the routing of problems/paper_3dof.toml (Sheu & Lee
  III-B) as 7 spatial tendons with one motor each (gear −1, control in
  [0, 1]: pull only), offsets 4 mm per unit of b_ij. At qpos0 its matrix is
  0.004·B of the paper (1-fault tolerant); bending the joints changes the
  moment arms and the level.
* ``hand_23joint.xml``: wrist (2), thumb (5), four fingers (4 each: MCP
  abduction and flexion, PIP, DIP), driven by 39 muscles named after the
  human ones (FDP, FDS, EDC, lumbricals, interossei, the thumb's eight, five
  wrist muscles, EIP, EDM). A hand-like structure, not an anatomical model.
  Muscle length ranges are computed here by sampling the joint ranges and
  written into the file, so MuJoCo need not compute them on load.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

HERE = Path(__file__).parent
DELTA = 0.003          # m: via sites this far before/after each joint along the link
PAPER_B = [[-0.4, 1, 0, -0.7, 0.7, 0, 0.8],
           [-2, 1, 1.2, -1, 2, 1, 1],
           [-1, 1, 1.2, 0, 0, -3, -0.5]]


class Chain:
    """Bodies (name, parent, pos in parent, joints [(name, axis, range)], link length) and tendons."""

    def __init__(self):
        self.bodies: dict[str, dict] = {}
        self.order: list[str] = []
        self.sites: dict[str, list[str]] = {}
        self.tendons: list[tuple[str, list[str]]] = []

    def body(self, name, parent, pos, joints, length, radius=0.007):
        self.bodies[name] = {"parent": parent, "pos": pos, "joints": joints, "length": length, "radius": radius}
        self.order.append(name)
        self.sites[name] = []

    def site(self, body, name, pos):
        self.sites[body].append(f'<site name="{name}" pos="{pos[0]:.5g} {pos[1]:.5g} {pos[2]:.5g}" size="0.001"/>')
        return name

    def tendon(self, name, origin, origin_pos, crossings, insertion_pos=None):
        """crossings: [(child body, (oy, oz))] in order from the origin outwards."""
        sites = [self.site(origin, f"{name}_o", origin_pos)]
        for k, (child, (oy, oz)) in enumerate(crossings):
            parent = self.bodies[child]["parent"]
            px, py, pz = self.bodies[child]["pos"]
            sites.append(self.site(parent, f"{name}_{k}a", (px - DELTA, py + oy, pz + oz)))
            sites.append(self.site(child, f"{name}_{k}b", (DELTA, oy, oz)))
        last = crossings[-1][0]
        L = self.bodies[last]["length"]
        oy, oz = crossings[-1][1]
        sites.append(self.site(last, f"{name}_i", insertion_pos or (min(0.6 * L, L - 0.002), oy, oz)))
        self.tendons.append((name, sites))

    def xml_bodies(self, name, indent):
        b = self.bodies[name]
        pad = " " * indent
        x, y, z = b["pos"]
        out = [f'{pad}<body name="{name}" pos="{x:.5g} {y:.5g} {z:.5g}">']
        for jn, axis, (lo, hi) in b["joints"]:
            out.append(f'{pad}  <joint name="{jn}" type="hinge" axis="{axis}" range="{lo:.6g} {hi:.6g}"/>')
        L = b["length"]
        out.append(f'{pad}  <geom type="capsule" fromto="0 0 0 {L:.5g} 0 0" size="{b["radius"]:.4g}"/>')
        out += [pad + "  " + s for s in self.sites[name]]
        for c in self.order:
            if self.bodies[c]["parent"] == name:
                out += self.xml_bodies(c, indent + 2)
        out.append(f"{pad}</body>")
        return out


def _xml(chain: Chain, model: str, actuators: list[str], comment: str, root_geom: str) -> str:
    lines = [f"<!-- {comment} -->", f'<mujoco model="{model}">',
             '  <compiler angle="radian"/>', '  <option timestep="0.002" gravity="0 0 0"/>',
             ('  <default><geom rgba="0.8 0.7 0.6 1" density="1000"/><site rgba="0.2 0.2 0.9 1"/>'
              '<tendon width="0.0008" rgba="0.9 0.2 0.2 1"/></default>'), "  <worldbody>",
             f"    {root_geom}"]
    lines += ["    " + s for s in chain.sites.get("world", [])]
    for c in chain.order:
        if chain.bodies[c]["parent"] == "world":
            lines += chain.xml_bodies(c, 4)
    lines.append("  </worldbody>")
    lines.append("  <tendon>")
    for name, sites in chain.tendons:
        lines.append(f'    <spatial name="{name}">' + "".join(f'<site site="{s}"/>' for s in sites) + "</spatial>")
    lines.append("  </tendon>")
    lines.append("  <actuator>")
    lines += ["    " + a for a in actuators]
    lines.append("  </actuator>")
    return lines


def finger() -> str:
    c = Chain()
    c.sites["world"] = []
    c.bodies["world"] = {"parent": None, "pos": (0, 0, 0), "joints": [], "length": 0.0}
    rng = {"mcp": (-0.3, 1.0), "pip": (0.0, 1.2), "dip": (0.0, 1.0)}
    L = [0.045, 0.03, 0.025]
    names = ["mcp", "pip", "dip"]
    links = ["proximal", "middle", "distal"]
    for i, (jn, ln) in enumerate(zip(names, links)):
        parent = "world" if i == 0 else links[i - 1]
        c.body(ln, parent, (0.0 if i == 0 else L[i - 1], 0, 0), [(jn, "0 1 0", rng[jn])], L[i])
    acts = []
    for j in range(7):
        col = [PAPER_B[i][j] for i in range(3)]
        crossed = [i for i in range(3) if col[i] != 0]
        assert crossed == list(range(crossed[0], crossed[-1] + 1)), "tendons cross consecutive joints"
        origin = "world" if crossed[0] == 0 else links[crossed[0] - 1]
        first_z = -0.004 * col[crossed[0]]
        ox = -0.02 if origin == "world" else 0.3 * L[crossed[0] - 1]
        # at 0 the moment arm of a segment at height z is −z (hinge about +y): z = −0.004·b
        c.tendon(f"t{j + 1}", origin, (ox, 0, first_z), [(links[i], (0.0, -0.004 * col[i])) for i in crossed])
        acts.append(f'<motor name="t{j + 1}" tendon="t{j + 1}" gear="-1" ctrllimited="true" ctrlrange="0 1"/>')
    lines = _xml(c, "finger_3joint", acts, "3-joint planar finger, 7 spatial tendons through sites (routing of "
                 "problems/paper_3dof.toml, 4 mm per unit). Written by problems/make_hand.py.",
                 '<geom type="box" pos="-0.02 0 0" size="0.02 0.01 0.01"/>')
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"


def hand(lengthranges: dict[str, tuple[float, float]] | None = None) -> str:
    c = Chain()
    c.sites["world"] = []
    c.bodies["world"] = {"parent": None, "pos": (0, 0, 0), "joints": [], "length": 0.0}
    r = 0.006
    c.body("palm", "world", (0, 0, 0), [("wrist_flex", "0 1 0", (-1.2, 1.2)), ("wrist_dev", "0 0 1", (-0.4, 0.6))],
           0.08, 0.012)
    fingers = {"index": 0.027, "middle": 0.009, "ring": -0.009, "little": -0.027}
    lens = {"index": (0.040, 0.025, 0.020), "middle": (0.045, 0.028, 0.022), "ring": (0.042, 0.026, 0.021),
            "little": (0.033, 0.020, 0.018)}
    for f, y in fingers.items():
        a, b, d = lens[f]
        c.body(f"{f}_prox", "palm", (0.085, y, 0), [(f"{f}_abd", "0 0 1", (-0.35, 0.35)),
                                                      (f"{f}_mcp", "0 1 0", (-0.3, 1.57))], a)
        c.body(f"{f}_mid", f"{f}_prox", (a, 0, 0), [(f"{f}_pip", "0 1 0", (0.0, 1.75))], b)
        c.body(f"{f}_dist", f"{f}_mid", (b, 0, 0), [(f"{f}_dip", "0 1 0", (0.0, 1.4))], d)
    c.body("thumb_meta", "palm", (0.02, 0.03, -0.01), [("thumb_cmc_abd", "0 0 1", (-0.6, 0.6)),
                                                       ("thumb_cmc_flex", "0 1 0", (-0.5, 0.8))], 0.04)
    c.body("thumb_prox", "thumb_meta", (0.04, 0, 0), [("thumb_mcp_abd", "0 0 1", (-0.3, 0.3)),
                                                      ("thumb_mcp_flex", "0 1 0", (-0.2, 1.0))], 0.03)
    c.body("thumb_dist", "thumb_prox", (0.03, 0, 0), [("thumb_ip", "0 1 0", (-0.3, 1.3))], 0.025)
    forearm = lambda y, z: ("world", (-0.06, y, z))
    palm = lambda y, z: ("palm", (0.03, y, z))
    muscles = []

    def m(name, origin, crossings):
        c.tendon(name, origin[0], origin[1], crossings)
        muscles.append(name)

    for f, y in fingers.items():
        P, M, D = f"{f}_prox", f"{f}_mid", f"{f}_dist"
        m(f"FDP_{f}", forearm(y / 3, -r), [("palm", (y / 3, -r)), (P, (0, -r)), (M, (0, -0.6 * r)), (D, (0, -0.8 * r))])
        m(f"FDS_{f}", forearm(y / 3, -1.3 * r), [("palm", (y / 3, -1.3 * r)), (P, (0, -1.2 * r)), (M, (0, -r))])
        m(f"EDC_{f}", forearm(y / 3, r), [("palm", (y / 3, r)), (P, (0, 0.8 * r)), (M, (0, 0.5 * r)),
                                          (D, (0, 0.3 * r))])
        m(f"LUM_{f}", palm(y, -0.5 * r), [(P, (0.2 * r, -0.5 * r)), (M, (0, 0.2 * r)), (D, (0, 0.5 * r))])
        m(f"DI_{f}", palm(y, -0.2 * r), [(P, (0.9 * r, -0.3 * r))])
        m(f"PI_{f}", palm(y, -0.2 * r), [(P, (-0.9 * r, -0.3 * r))])
    TM, TP, TD = "thumb_meta", "thumb_prox", "thumb_dist"
    m("FPL", forearm(0.01, -r), [("palm", (0.005, -r)), (TM, (0, -0.8 * r)), (TP, (0, -0.8 * r)), (TD, (0, -0.6 * r))])
    m("EPL", forearm(0.015, r), [("palm", (0.01, r)), (TM, (-0.5 * r, 0.8 * r)), (TP, (0, 0.6 * r)),
                                 (TD, (0, 0.5 * r))])
    m("EPB", forearm(0.02, 0.8 * r), [("palm", (0.012, 0.8 * r)), (TM, (0.2 * r, 0.7 * r)), (TP, (0, 0.6 * r))])
    m("APL", forearm(0.025, 0.3 * r), [("palm", (0.015, 0.5 * r)), (TM, (0.9 * r, 0.3 * r))])
    m("APB", palm(0.03, -0.8 * r), [(TM, (0.8 * r, -0.6 * r)), (TP, (0.5 * r, -0.5 * r))])
    m("FPB", palm(0.02, -r), [(TM, (0.2 * r, -0.9 * r)), (TP, (0.1 * r, -0.8 * r))])
    m("OP", palm(0.0, -r), [(TM, (-0.7 * r, -0.8 * r))])
    m("ADP", palm(-0.01, -0.6 * r), [(TM, (-r, -0.3 * r)), (TP, (-0.6 * r, -0.4 * r))])
    m("FCR", forearm(0.01, -1.5 * r), [("palm", (0.012, -1.5 * r))])
    m("FCU", forearm(-0.02, -1.5 * r), [("palm", (-0.022, -1.5 * r))])
    m("ECRL", forearm(0.02, 1.5 * r), [("palm", (0.022, 1.5 * r))])
    m("ECRB", forearm(0.01, 1.6 * r), [("palm", (0.008, 1.6 * r))])
    m("ECU", forearm(-0.02, 1.5 * r), [("palm", (-0.022, 1.4 * r))])
    m("EIP", forearm(0.012, 1.1 * r), [("palm", (0.012, 1.1 * r)), ("index_prox", (0.1 * r, 0.9 * r)),
                                       ("index_mid", (0, 0.5 * r)), ("index_dist", (0, 0.4 * r))])
    m("EDM", forearm(-0.012, 1.1 * r), [("palm", (-0.012, 1.1 * r)), ("little_prox", (-0.1 * r, 0.9 * r)),
                                        ("little_mid", (0, 0.5 * r)), ("little_dist", (0, 0.4 * r))])
    acts = []
    for nm in muscles:
        lr = "" if lengthranges is None else ' lengthrange="{:.6g} {:.6g}"'.format(*lengthranges[nm])
        acts.append(f'<muscle name="{nm}" tendon="{nm}"{lr}/>')
    comment = ("hand-like model: 23 hinge joints (wrist 2, thumb 5, fingers 4 each), 39 muscles on spatial "
               "tendons through sites. Written by problems/make_hand.py.")
    lines = _xml(c, "hand_23joint", acts, comment, '<geom type="capsule" fromto="-0.2 0 0 -0.01 0 0" size="0.02"/>')
    if lengthranges is not None:
        pass
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"


def muscle_lengthranges(xml: str, samples: int = 4000) -> dict[str, tuple[float, float]]:
    """Tendon length ranges over the joint ranges (sampled, 2% margin): what a muscle needs."""
    import mujoco
    import numpy as np

    text = xml.replace('<compiler angle="radian"/>', '<compiler angle="radian"><lengthrange mode="none"/></compiler>')
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    lo, hi = model.jnt_range[:, 0], model.jnt_range[:, 1]
    Ls = []
    for k in range(samples):
        data.qpos[:] = lo + rng.random(model.nq) * (hi - lo)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_tendon(model, data)
        Ls.append(data.ten_length.copy())
    L = np.array(Ls)
    out = {}
    for t in range(model.ntendon):
        a, b = L[:, t].min(), L[:, t].max()
        pad = 0.02 * (b - a) + 1e-4
        out[mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_TENDON, t)] = (max(a - pad, 1e-4), b + pad)
    return out


def main(argv=None) -> int:
    (HERE / "finger_3joint.xml").write_text(finger())
    h0 = hand()
    (HERE / "hand_23joint.xml").write_text(hand(muscle_lengthranges(h0)))
    print("wrote", HERE / "finger_3joint.xml", "and", HERE / "hand_23joint.xml")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
_ = math
