"""Build and execute ``mujoco_models.ipynb``: from a MuJoCo model to synth's answers.

    python notebooks/build_mujoco_notebook.py            # write + execute + save (from the repository root)
    python notebooks/build_mujoco_notebook.py --no-run   # write the cells only

Committed with its outputs; ``tests/test_notebooks.py`` re-executes it (about 20 s).
"""
from __future__ import annotations

import sys
from pathlib import Path

import nbformat

HERE = Path(__file__).resolve().parent
OUT = HERE / "mujoco_models.ipynb"
sys.path.insert(0, str(HERE))
from build_notebook import execute  # the same kernel set-up as the paper walkthrough
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

CELLS: list[tuple[str, str]] = []


def md(text: str) -> None:
    CELLS.append(("md", text.strip("\n")))


def code(text: str) -> None:
    CELLS.append(("code", text.strip("\n")))


md(r"""
# From a MuJoCo model to answers

`synth` reads a MuJoCo model, finds its *pulling elements* (muscles, one-sided tendon motors), and computes
the structure matrix B(q) from MuJoCo's own tendon Jacobian. Then it answers, at any posture and over the
workspace: is the mechanism controllable, how many tendon breaks does it survive and which are fatal, how
much torque does it keep? This notebook walks through it on the models in `problems/`:

1. load the 3-joint finger and look at what synth reads from it;
2. check one posture, and check that MuJoCo agrees on the moment arms;
3. map the workspace — fractions per level, the worst posture, figures over two joints;
4. a 23-joint, 39-muscle hand: the LP method, and one finger of it with `joints=`;
5. which tendon losses are fatal where.
""")

code(r"""
import numpy as np
import matplotlib.pyplot as plt
import mujoco

from synth.models.mujoco import read_model
from synth.models.check import check_model
from synth.models.report import model_text
from synth.models.workspace import map_workspace
from synth.report.workspace import plot_workspace
np.set_printoptions(precision=4, suppress=True)
FINGER, HAND = "../problems/finger_3joint.xml", "../problems/hand_23joint.xml"
""")

md(r"""
## 1. Load a model

Rows are the hinge and slide joints; columns the actuators that can only pull on a tendon. Anything else
(bidirectional actuators, actuators on joints, passive tendons) would be listed as *left out* with the reason.
The finger has 7 spatial tendons through via sites, each with a motor of gear −1 and control in [0, 1].
""")

code(r"""
tm = read_model(FINGER)
print("joints:", tm.joint_names)
print("pulling elements:", [(e.name, e.kind, e.tendon_name, e.force_sign, e.gear) for e in tm.elements])
print("left out:", [str(x) for x in tm.left_out] or "nothing")
""")

md(r"""
## 2. Check a posture

At `qpos0` the finger's moment arms are the routing of the paper's 3-joint, 7-tendon design (4 mm per unit).
Bent, the straight tendon segments across each joint swing and the moment arms change.
""")

code(r"""
r = check_model(FINGER, posture="mcp=0.3,pip=0.4,dip=0.2")
print(model_text(r))
""")

md(r"""
The matrix is MuJoCo's: column j is the joint torque per unit pull, −|gear|·∂L_j/∂q. A finite difference of
MuJoCo's tendon lengths gives the same numbers:
""")

code(r"""
q = r.model.posture({"mcp": 0.3, "pip": 0.4, "dip": 0.2})
m, d = tm.model, tm.data
fd = np.zeros((3, 7))
for i, j in enumerate(tm.joints):
    L = []
    for s in (1, -1):
        d.qpos[:] = q; d.qpos[j.qpos] += s * 1e-6
        mujoco.mj_forward(m, d); L.append(d.ten_length.copy())
    fd[i] = -(L[0] - L[1]) / 2e-6
print("B (mm):\n", 1000 * r.matrix)
print("largest difference to finite differences:", np.abs(r.matrix - fd).max())
""")

md(r"""
## 3. Map the workspace

4096 scrambled Sobol postures over the three joints' ranges, each analysed exactly (the minors of all
postures in one batched LU; signs near zero re-decided in integers). The worst posture — lowest level, then
lowest capacity after any single failure — is analysed again on its own.
""")

code(r"""
ws = map_workspace(tm, [0, 1, 2], list(range(7)), tm.posture(), samples=4096, progress=False)
print({f"level {k}": f"{100 * v:.1f}%" for k, v in ws.level_fractions().items()})
print("worst posture:", {k: round(v, 3) for k, v in ws.worst_posture.items()},
      "level", ws.batch.levels[ws.worst])
print(f"{ws.count} postures in {ws.seconds:.2f} s")
""")

code(r"""
fig, axs = plt.subplots(1, 3, figsize=(13, 3.6), constrained_layout=True)
lv = ws.batch.levels
for ax, (a, b) in zip(axs, [(0, 1), (0, 2), (1, 2)]):
    sc = ax.scatter(ws.values[:, a], ws.values[:, b], c=lv, s=4, cmap="RdYlBu", vmin=-1, vmax=1)
    ax.set_xlabel(ws.sampled_joints[a] + " (rad)"); ax.set_ylabel(ws.sampled_joints[b] + " (rad)")
fig.colorbar(sc, ax=axs, ticks=[-1, 0, 1], label="fault-tolerance level (−1: not controllable)")
fig.suptitle("finger: level at 4096 postures, projected on each pair of joints")
plt.show()
""")

md(r"""
On a grid over two joints with the third held (what `synth plot MODEL.xml --workspace --axes mcp,pip` draws):
""")

code(r"""
g = map_workspace(tm, [0, 1, 2], list(range(7)), tm.posture({"dip": 0.3}), grid=41, sample_rows=[0, 1],
                  analyse_worst=False, progress=False)
import os, tempfile
from IPython.display import Image
p = plot_workspace(g, os.path.join(tempfile.mkdtemp(), "finger_mcp_pip.png"))
Image(p.path)
""")

md(r"""
## 4. A hand: 23 joints, 39 muscles, and one finger of it

The exact test would visit C(39, 22) ≈ 10¹¹ hyperplanes. `method="auto"` picks the LP method: an exact
positive null vector for controllability, a MILP for the smallest fatal failure set (re-proved by an exact
witness), LPs for the lower side and for each joint's torque range.
""")

code(r"""
h = check_model(HAND)
print(model_text(h)[-2500:])
""")

md(r"""
One finger: `joints=` takes the rows of the index finger and the muscles with a moment arm on them; the
rest of the hand is held at the posture.
""")

code(r"""
idx = check_model(HAND, joints="index_abd,index_mcp,index_pip,index_dip", posture="index_mcp=0.4,index_pip=0.3")
print(model_text(idx))
""")

md(r"""
## 5. Which tendon losses are fatal where

Per tendon, the fraction of the finger's postures where losing it alone destroys controllability (among all
postures; the not-controllable ones count as no), and where in the (mcp, pip) plane the loss of the most
critical tendon is fatal.
""")

code(r"""
fr = ws.single_fatal_fractions()
fig, axs = plt.subplots(1, 2, figsize=(12, 3.8), constrained_layout=True)
axs[0].bar(list(fr), [100 * v for v in fr.values()], color="#b2182b")
axs[0].set_ylabel("% of postures where losing it alone is fatal")
axs[0].set_title("finger: fatal single losses")
worst_t = max(fr, key=fr.get)
j = ws.tendon_names.index(worst_t)
sf = ws.batch.single_fatal[:, j]
axs[1].scatter(ws.values[~sf, 0], ws.values[~sf, 1], s=3, c="#cccccc", label="survives")
axs[1].scatter(ws.values[sf, 0], ws.values[sf, 1], s=3, c="#b2182b", label=f"losing {worst_t} is fatal")
axs[1].set_xlabel("mcp (rad)"); axs[1].set_ylabel("pip (rad)"); axs[1].legend(markerscale=4)
plt.show()
""")

code(r"""
hand_tm = read_model(HAND)
rows = [hand_tm.joint_index(n) for n in ("index_abd", "index_mcp", "index_pip", "index_dip")]
cols = hand_tm.crossing(rows, hand_tm.posture())
wi = map_workspace(hand_tm, rows, cols, hand_tm.posture(), samples=2048, progress=False)
print("index finger:", {f"level {k}": f"{100 * v:.1f}%" for k, v in wi.level_fractions().items()})
print("fatal alone:", {t: f"{100 * v:.0f}%" for t, v in wi.single_fatal_fractions().items()})
""")


def build() -> nbformat.NotebookNode:
    nb = new_notebook()
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata["language_info"] = {"name": "python"}
    for kind, text in CELLS:
        nb.cells.append(new_markdown_cell(text) if kind == "md" else new_code_cell(text))
    return nb


if __name__ == "__main__":
    nb = build()
    if "--no-run" not in sys.argv:
        execute(nb)
    nbformat.write(nb, OUT)
    print(f"wrote {OUT}")
