"""Build and execute ``paper_walkthrough.ipynb`` (cells below; outputs saved into the file).

    python notebooks/build_notebook.py            # write + execute + save (from the repository root)
    python notebooks/build_notebook.py --no-run   # write the cells only

The notebook is committed with its outputs so that the figures show on
GitHub without running it; ``tests/test_notebooks.py`` re-executes it.
"""
from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent
OUT = HERE / "paper_walkthrough.ipynb"

CELLS: list[tuple[str, str]] = []


def md(text: str) -> None:
    CELLS.append(("md", text.strip("\n")))


def code(text: str) -> None:
    CELLS.append(("code", text.strip("\n")))


md(r"""
# Sheu & Lee, *Synthesis of Tendon-Driven Manipulators with High Fault Tolerance* — walked through with `synth`

Everything below is computed live by `synth` (this notebook is executed by the test suite, so it cannot
drift from the code). The plan follows the paper:

1. **Section II–III.** The structure matrix, the paper's criterion (9) for 2 joints and 5 tendons and (16)
   for 3 joints and 7 tendons — *generated* from the rational-basis construction, printed beside the
   paper's text — and the pattern counts (10)/(11) and (17)/(18).
2. **What the exact criterion adds.** The paper's criterion is sufficient only; the exact test (every
   hyperplane spanned by n−1 tendons has ≥ 2 tendons strictly on each side) counts all 1-fault-tolerant
   patterns, and shows that 3 joints need only **6** tendons, not 7.
3. **Section IV.** The geometric method: the admissible regions for v4 and v5 once v1, v2, v3 are placed
   (Fig. 3 for (10), Fig. 5 for (11)); and what the printed Fig. 6 matrix gets wrong.
4. **Designs from `synth solve`** for 2 and 3 joints, and **what each design keeps after each tendon
   breaks**: capacity radii, tension distributions, figures, and a MuJoCo check.
""")

code(r"""
import time
import numpy as np
import matplotlib.pyplot as plt
from itertools import product

import synth
from synth import analyse, load_design
from synth.report.text import check_text
from synth.criteria.generate import format_paper_criterion, paper_formula, paper_variables, paper_formula_numpy, restrict_paper_formula
from synth.signs.combinatorics import label
from synth.search.enumerate import enumerate_patterns
from synth.report import plot as splot
from synth.analysis.tensions import distribute

T0 = time.time()
np.set_printoptions(precision=4, suppress=True)
print("synth", synth.__version__)
""")

md(r"""
## 1. The structure matrix of Fig. 2 and what `synth check` says about it

τ = Bξ with tensions ξ ≥ 0; b_ij ≠ 0 when tendon j crosses joint i, its sign the side, its magnitude the
pulley radius. The paper's Fig. 2 matrix, found by trial and error:
""")

code(r"""
fig2 = load_design("../problems/fig2.toml")
a = analyse(fig2)
print(check_text(a))
""")

md(r"""
## 2. Criterion (9), generated, beside the paper's text

For each broken tendon the remaining 2 × 4 matrix has the rational-basis null space H = [N; I] with the first
two remaining tendons as pivots; Cramer's rule writes N as ratios of minors, and the paper asks that some
column of N be all positive. `synth` generates that formula for any n, m and number of failures:
""")

code(r"""
print(format_paper_criterion(2, 5))
""")

md(r"""
The paper prints (9) by hand. Transcribed literally, its second clause reads `D14 × D23 < 0` where the
construction gives `D14 × D13 < 0` (the pivots after tendon 2 breaks are tendons 1 and 3). Both versions,
evaluated on all 2⁹ = 512 sign combinations of the nine minors:
""")

code(r"""
V = ["12", "13", "14", "15", "23", "24", "25", "34", "35"]

def printed_9(D):
    # equation (9) exactly as printed in the paper (including its second clause's D14 × D23)
    return ((D["34"] * D["23"] > 0 and D["24"] * D["23"] < 0) or (D["35"] * D["23"] > 0 and D["25"] * D["23"] < 0)) \
       and ((D["34"] * D["13"] > 0 and D["14"] * D["23"] < 0) or (D["35"] * D["13"] > 0 and D["15"] * D["13"] < 0)) \
       and ((D["24"] * D["12"] > 0 and D["14"] * D["12"] < 0) or (D["25"] * D["12"] > 0 and D["15"] * D["12"] < 0)) \
       and ((D["23"] * D["12"] > 0 and D["13"] * D["12"] < 0) or (D["25"] * D["12"] > 0 and D["15"] * D["12"] < 0)) \
       and ((D["23"] * D["12"] > 0 and D["13"] * D["12"] < 0) or (D["24"] * D["12"] > 0 and D["14"] * D["12"] < 0))

formula = paper_formula(2, 5)
variables = paper_variables(2, 5)
assert V == [label(v, 5) for v in variables]
X = np.array(list(product([1, -1], repeat=9)), dtype=np.int8)
generated = paper_formula_numpy(formula, variables, X)
printed = np.array([printed_9(dict(zip(V, row))) for row in X.tolist()])
print(f"generated criterion accepts {generated.sum()} of 512, the printed text {printed.sum()} of 512")

def show(row):
    return "  ".join(f"D{v}{'>' if s > 0 else '<'}0" for v, s in zip(V, row))

print("\ngenerated, accepted:")
for row in X[generated]:
    print("  ", show(row))
print("printed text, accepted but not by the generated criterion:")
for row in X[printed & ~generated]:
    print("  ", show(row))
""")

md(r"""
So the printed (9), read literally, accepts 6 patterns, of which only 2 are (10)/(11)-type and 4 are wrong.
Are those 4 wrong ones fault tolerant anyway? The exact criterion answers for any sign of the tenth minor D45
(which (9) does not involve):
""")

code(r"""
from synth.criteria.exact import exact_criterion_holds

never = 0
for row in X[printed & ~generated]:
    verdicts = [exact_criterion_holds(np.array(list(row) + [s45]), 2, 5, faults=1) for s45 in (1, -1)]
    never += not any(verdicts)
    print(show(row), "-> 1-fault tolerant for D45>0 / D45<0:", verdicts)
for row in X[generated]:
    verdicts = [exact_criterion_holds(np.array(list(row) + [s45]), 2, 5, faults=1) for s45 in (1, -1)]
    assert any(verdicts)
    print(show(row), "-> 1-fault tolerant for D45>0 / D45<0:", verdicts)
assert generated.sum() == 4 and printed.sum() == 6 and never == 2
""")

md(r"""
Two of the four extra patterns are not fault tolerant for either sign of D45: a design built from the printed
(9) as it reads could die after a single break. The four generated ones are each fault tolerant (with the D45
sign their realisations have — D45 < 0 for (10), as in Fig. 2's matrix).
""")

md(r"""
The generated criterion reproduces the paper's count: **4 of 512**, which are (10), (11) and their global
negations (every minor's sign flipped, i.e. a mirrored joint axis). The same answer from the SAT-based pattern
search of `synth patterns`, and the same question asked with the **exact** criterion:
""")

code(r"""
t = time.time()
p25 = enumerate_patterns(2, 5, criterion="paper")
e25 = enumerate_patterns(2, 5, criterion="exact")
print(f"paper criterion (2, 5): {p25.count} labelled patterns, complete={p25.complete}")
print(f"exact criterion (2, 5): {e25.count} labelled patterns in {e25.classes} class(es) up to renumbering "
      f"and global sign, complete={e25.complete}   ({time.time() - t:.2f} s)")
""")

md(r"""
**What the exact criterion adds for 2 joints.** The paper's criterion depends on how the tendons are numbered
(it always pivots on the first remaining tendons), so it accepts only 4 labelled patterns. The exact test
accepts 24: they are all *one* arrangement up to renumbering and mirroring — five directions in which every line
through one of them has two of the others strictly on each side — labelled in the 24 = 2·5!/10 distinct
ways (the dihedral symmetry of order 10 fixes the rest). Any 2-joint, 5-tendon design that survives a break has
that arrangement; 20 of its labellings are invisible to the paper's criterion.
""")

md(r"""
## 3. Criterion (16), generated — and the missing clause

For 3 joints and 7 tendons the generated criterion has one clause per broken tendon, each with three columns of N:
""")

code(r"""
print(format_paper_criterion(3, 7))
""")

md(r"""
The paper's printed (16) has six bracketed clauses, not seven. Its fifth clause (transcribed below) uses
non-pivot tendons 4, 5, 7 — that is the clause for tendon **6** broken; the clause for tendon **5** broken
(non-pivots 4, 6, 7) is missing:
""")

code(r"""
printed_fifth = ("[(D123 × D234 < 0 and D123 × D134 > 0 and D123 × D124 < 0) or "
                 "(D123 × D235 < 0 and D123 × D135 > 0 and D123 × D125 < 0) or "
                 "(D123 × D237 < 0 and D123 × D137 > 0 and D123 × D127 < 0)]")
gen = format_paper_criterion(3, 7).splitlines()
print("printed fifth clause:          ", printed_fifth)
print("generated, tendon 5 broken:    ", gen[4].removeprefix("and ").split("   #")[0])
print("generated, tendon 6 broken:    ", gen[5].removeprefix("and ").split("   #")[0])
""")

md(r"""
The paper then "disregards" five minors (D127, D146, D237, D247, D345) and checks the 2¹⁷ remaining sign
combinations, finding 4: (17), (18) and their negations. `synth` makes "disregard" precise (a column of N that
contains a disregarded minor can no longer certify its failure) and reproduces the count; a brute-force pass
over all 2¹⁷ combinations agrees with the SAT search:
""")

code(r"""
drop = ["127", "146", "237", "247", "345"]
t = time.time()
p37 = enumerate_patterns(3, 7, criterion="paper", drop=drop)
print(f"SAT search, paper criterion (3, 7) without {', '.join('D' + d for d in drop)}: {p37.count} patterns "
      f"({time.time() - t:.2f} s)")

f37 = restrict_paper_formula(paper_formula(3, 7), [tuple(int(c) - 1 for c in d) for d in drop])
v37 = [v for v in paper_variables(3, 7) if label(v, 7) not in drop]
X = np.array(list(product([1, -1], repeat=len(v37))), dtype=np.int8)
ok = paper_formula_numpy(f37, v37, X)
print(f"brute force over 2^{len(v37)} = {len(X)} combinations: {ok.sum()} accepted")
assert ok.sum() == p37.count == 4
for row in X[ok]:
    if row[v37.index((0, 1, 2))] > 0:
        print("  ", "  ".join(f"D{label(v, 7)}{'>' if s > 0 else '<'}0" for v, s in zip(v37, row)))
""")

md(r"""
Those two are (17) and (18) as printed. The paper's own 3-joint matrix (section III-B) satisfies (17);
`synth check` confirms that and that it is 1-fault tolerant:
""")

code(r"""
p3 = load_design("../problems/paper_3dof.toml")
a3 = analyse(p3)
print(check_text(a3, show_minors=False))
""")

md(r"""
**What the exact criterion adds for 3 joints.** The paper takes 7 tendons as the minimum for 3 joints (from
Kobayashi's count for symmetric routings). The exact criterion says a hyperplane spanned by two tendons needs
two of the other tendons strictly on each side — possible with **6** tendons — and the search finds those
patterns; for 7 tendons it counts every 1-fault-tolerant pattern, far more than the paper's criterion sees:
""")

code(r"""
t = time.time()
e36 = enumerate_patterns(3, 6, criterion="exact")
e37 = enumerate_patterns(3, 7, criterion="exact")
for r in (e36, e37):
    print(f"exact criterion ({r.dof}, {r.tendons}, 1 fault): {r.count} labelled patterns, {r.classes} class(es) "
          f"up to renumbering and global sign, complete={r.complete}")
print(f"({time.time() - t:.2f} s)")
""")

md(r"""
How much of that the paper's criterion sees, over the same uniform chirotopes (and a z3 proof that it never
accepts a chirotope that is *not* fault tolerant — it is sound, only conservative):
""")

code(r"""
from synth.search.enumerate import compare_with_paper

print(f"{'(n, m)':8s} {'exact':>8s} {'paper':>7s} {'exact only':>11s}  paper ever wrong?")
for n, m in ((2, 5), (3, 6), (3, 7)):
    c = compare_with_paper(n, m)
    print(f"({n}, {m})   {c.exact_count:8d} {c.paper_count:7d} {c.exact_only:11d}  {c.paper_chirotope_not_tolerant}")
    assert c.paper_chirotope_not_tolerant is False and (c.paper_count == 0) == ((n, m) == (3, 6))
""")

md(r"""
For 6 tendons the paper's criterion accepts *none* of the 120 fault-tolerant patterns: it asks, after each break,
that the first three remaining tendons plus one other positively span R³ on their own, and with 6 tendons no
fault-tolerant pattern meets that for every break. Followed literally, the paper's method says 3 joints need 7
tendons; the exact criterion shows that 6 suffice. `synth bound` (`minimum_tendons`) proves both sides — no
uniform pattern with fewer tendons survives a break, and a verified matrix with the minimum does:
""")

code(r"""
from synth.pipeline.bound import minimum_tendons

for n in (2, 3):
    b = minimum_tendons(n, faults=1)
    print(f"{n} joints, 1 fault: at least {b.min_tendons} tendons (none with {b.infeasible_below}: solver-proved; "
          f"complete={b.complete})")
    print("   witness:", np.array([[float(x) for x in r] for r in b.matrix]).tolist(), "|", "; ".join(b.verification))
""")

md(r"""
## 4. Section IV: the geometric method (Fig. 3 and Fig. 5)

With two joints each column of B is a plane vector and D_ij = v_i × v_j > 0 means v_j lies counter-clockwise of
v_i within 180°. Place v1 along +x and v2, v3 in the upper half-plane with D12 > 0, D13 > 0, D23 < 0 (the
first three columns of the paper's Fig. 4 matrix). Each remaining sign of (10) puts v4 (and v5) on one side of
the line through v1, v2 or v3; the intersection of those half-planes is the admissible region.
`synth.plot.admissible_arc` computes it exactly and `draw_geometric_method` draws it — v4's region
cross-hatched, v5's shaded, as in the paper:
""")

code(r"""
def signs_of(pattern_text):
    out = {}
    for tok in pattern_text.replace(";", " ").split():
        key, s = tok[1:3], (1 if ">" in tok else -1)
        out[(int(key[0]) - 1, int(key[1]) - 1)] = s
    return out

P10 = signs_of("D12>0 D13>0 D14<0 D15<0 D23<0 D24>0 D25>0 D34<0 D35>0")
P11 = signs_of("D12>0 D13>0 D14<0 D15<0 D23<0 D24>0 D25>0 D34>0 D35<0")
placed = {0: (1.0, 0.0), 1: (1.0, 1.0), 2: (2.0, 0.5)}

fig, axes = plt.subplots(1, 2, figsize=(11, 5.4))
arcs10 = splot.draw_geometric_method(axes[0], placed, P10, free=[3, 4], chosen={3: (-3, -2), 4: (-2, -0.4)},
                                     title="Fig. 3: pattern (10); dashed: the paper's Fig. 4 choice")
arcs11 = splot.draw_geometric_method(axes[1], placed, P11, free=[3, 4],
                                     title="Fig. 5: pattern (11), same v1, v2, v3")
plt.tight_layout()
assert all(a is not None for a in list(arcs10.values()) + list(arcs11.values()))
for name, arcs in (("(10)", arcs10), ("(11)", arcs11)):
    for k, (lo, hi) in arcs.items():
        print(f"{name}: v{k + 1} admissible between {np.degrees(lo):.1f}° and {np.degrees(hi):.1f}°")
""")

md(r"""
Picking v4 and v5 inside the regions gives a design. For (10) the paper's Fig. 4 choice lies inside; for (11)
take the middle of each region — both are checked exactly:
""")

code(r"""
def pick(arcs, k, r=2.0):
    lo, hi = arcs[k]
    t = 0.5 * (lo + hi)
    return [round(float(r * np.cos(t)), 2), round(float(r * np.sin(t)), 2)]

fig4 = [[1, 1, 2, -3, -2], [0, 1, 0.5, -2, -0.4]]
v4, v5 = pick(arcs11, 3), pick(arcs11, 4)
fig5 = [[1, 1, 2, v4[0], v5[0]], [0, 1, 0.5, v4[1], v5[1]]]
for name, B in (("Fig. 4 (paper)", fig4), ("from the (11) regions", fig5)):
    r = analyse(B)
    yes = [k for k, v in r.named_patterns.items() if v == "yes"]
    print(f"{name:24s} B = {np.array(B, dtype=float).tolist()}\n{'':24s} fault tolerance {r.fault_tolerance}, "
          f"satisfies {yes}, capacity after any break {r.fault_tolerant_capacity:.3g}")
    assert r.fault_tolerance == 1
""")

md(r"""
The paper's own Fig. 5/6 matrix is offered as a solution of (11), but as printed it is **not** fault tolerant:
tendon 2 is the only one with a negative moment arm on joint 1, so when it breaks no negative joint-1 torque can
be produced (its D13 = −6 < 0 contradicts (11) too). `synth plot --kind vectors` shows, for each column, where
it would have to point for the design to survive any break — for Fig. 6 only v1, v3 (turned to the upper left)
or v4, v5 (to the lower left) can repair it:
""")

code(r"""
fig6 = load_design("../problems/fig6.toml")
a6 = analyse(fig6)
print(check_text(a6, show_minors=False).split("\n  paper patterns")[0])
fig, ax = plt.subplots(figsize=(5.4, 5.4))
splot.draw_vectors(ax, fig6)
""")

SOLVE_MD = r"""
## 5. Designs from `synth solve`, and what each keeps after each tendon breaks

`synth solve` replaces the trial and error: generated criterion → sign patterns → numeric realisation with
margins (sequential LP) → independent exact verification. With |b_ij| ≤ 1 and tensions in [0, 1]:
"""


SOLVE_CODE = r"""
from synth.pipeline.solve import solve

designs = {}
for n, m, crit in ((2, 5, "paper"), (3, 7, "paper"), (3, 6, "exact")):
    res = solve(n, m, faults=1, criterion=crit, seed=0)
    B = np.array([[float(x) for x in row] for row in res.matrix])
    designs[(n, m, crit)] = B
    chk = analyse(res.matrix)                     # re-checked here, independently of solve's own verification
    yes = [k for k, v in chk.named_patterns.items() if v == "yes"]
    assert res.verified and chk.fault_tolerance >= 1
    print(f"solve({n}, {m}, criterion={crit!r}): {res.status}, verified={res.verified}, {res.seconds:.1f} s")
    print("  " + np.array2string(B, precision=3).replace("\n", "\n  "))
    print(f"  check: fault tolerance {chk.fault_tolerance}, satisfies {yes or 'no named pattern'}, minor margin "
          f"{res.minor_margin:.3g}, capacity {chk.capacity_radius:.3f}, after any break {chk.fault_tolerant_capacity:.3f}\n")
"""

md(SOLVE_MD)
code(SOLVE_CODE)

md(r"""
**What each design keeps after each tendon breaks.** The capacity radius is the largest torque the design is
sure to produce in *every* direction with tensions in [0, 1]; the table compares the paper's trial-and-error
matrices with the solved ones, failure by failure:
""")

code(r"""
from synth.analysis.capacity import capacity_profile

def unit(B):                      # scale to |b_ij| <= 1, the limit solve used (capacity scales with B)
    return B / np.abs(B).max()

rows = {"paper Fig. 2 (2, 5)": unit(fig2.as_array()), "solve (2, 5)": designs[(2, 5, "paper")],
        "paper III-B (3, 7)": unit(p3.as_array()), "solve (3, 7)": designs[(3, 7, "paper")],
        "solve exact (3, 6)": designs[(3, 6, "exact")]}
print("capacity radius, |b_ij| <= 1, tensions in [0, 1]; columns: tendon broken")
print(f"{'design':20s} {'intact':>7s} " + "".join(f"{'-' + str(j + 1):>7s}" for j in range(7)) + "    worst")
for name, B in rows.items():
    c = capacity_profile(B, 0.0, 1.0, 1)
    per = "".join(f"{c.per_failure[(j,)]:7.3f}" for j in range(B.shape[1])) + " " * 7 * (7 - B.shape[1])
    print(f"{name:20s} {c.capacity_radius:7.3f} {per}    {c.fault_tolerant_capacity:.3f}")

worst = {name: capacity_profile(B, 0.0, 1.0, 1).fault_tolerant_capacity for name, B in rows.items()}
for a, b in (("solve (2, 5)", "paper Fig. 2 (2, 5)"), ("solve (3, 7)", "paper III-B (3, 7)"),
             ("solve exact (3, 6)", "paper III-B (3, 7)")):
    print(f"{a} keeps {worst[a] / worst[b]:.0f}x what {b} keeps after its worst break")
    assert worst[a] > 5 * worst[b]
""")

md(r"""
With the same pulley-radius bound, the solved designs keep many times the paper's trial-and-error capacity after
the worst break (ratios above), and even the 6-tendon design that only the exact criterion allows beats the paper's
7-tendon matrix.
""")

md(r"""
The figures of the solved 2-joint design: its vectors and the cones that keep it 1-fault tolerant, the
capacity polygon intact and after each break, the routing, and the radii:
""")

code(r"""
fig = splot.figure(designs[(2, 5, "paper")].tolist(), kind="all")
""")

md(r"""
For the solved 3-joint design, the capacity polytopes intact and after each break (sections through the origin
on top; red: the ball that survives any break):
""")

code(r"""
fig = splot.figure(designs[(3, 7, "paper")].tolist(), kind="capacity")
""")

md(r"""
**Tensions after a break.** `synth tensions` (here `distribute`) gives, for a torque and a broken tendon, the
minimum-norm tensions within the limits, or a proof that none exist. For the solved 3-joint design, the torque
(1, −0.5, 0.5) — larger than its fault-tolerant capacity, so not every break can keep it — with each tendon broken
in turn:
""")

code(r"""
B = designs[(3, 7, "paper")]
tau = [1.0, -0.5, 0.5]
assert np.linalg.norm(tau) > capacity_profile(B, 0.0, 1.0, 1).fault_tolerant_capacity
impossible = 0
for j in range(B.shape[1]):
    r = distribute(B.tolist(), tau, broken=[j])
    impossible += not r.feasible
    if r.feasible:
        print(f"tendon {j + 1} broken: ξ = {np.array(r.tensions).round(3)}  residual {r.residual:.1e}")
    else:
        print(f"tendon {j + 1} broken: impossible — witness d = {np.round(r.witness, 3)}, gap {r.witness_gap:.3g}")
print(f"{B.shape[1] - impossible} of {B.shape[1]} single breaks still produce this torque")
""")

md(r"""
## 6. A physics check (MuJoCo)

`synth export --mjcf` writes the design as a planar chain whose fixed tendons carry B's coefficients (coef = −b_ij,
motor gear −1, so that the control is the tension and `qfrc_actuator = Bξ`). Break each tendon in turn, hold the
gravity-loaded chain at a pose with the distributed gravity compensation, and watch it not move:
""")

code(r"""
import mujoco
from synth.report.mjcf import ChainGeometry, break_tendons, to_mjcf

d = load_design("../problems/paper_3dof.toml")
q0 = np.array([0.3, -0.4, 0.5])
xml = to_mjcf(d, geometry=ChainGeometry(link_mass=0.01))
for j in range(d.tendons):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    break_tendons(model, [j])
    data.qpos[:] = q0
    mujoco.mj_forward(model, data)
    tau_g = data.qfrc_bias.copy()                      # gravity torque at the pose
    r = distribute(d, tau_g, broken=[j])
    data.ctrl[:] = r.tensions
    mujoco.mj_forward(model, data)
    err = np.abs(data.qfrc_actuator - tau_g).max()
    drift = 0.0
    for _ in range(500):                               # 0.5 s, open loop
        mujoco.mj_step(model, data)
        drift = max(drift, np.abs(data.qpos - q0).max())
    print(f"tendon {j + 1} broken: |qfrc_actuator − τ_g| = {err:.1e}, largest drift in 0.5 s = {drift:.1e} rad")
    assert err < 1e-9 and drift < 1e-6
print(f"\nnotebook ran in {time.time() - T0:.1f} s")
""")

md(r"""
## Summary

* The paper's criteria (9) and (16), generated from the rational-basis construction, reproduce its counts — 4 of
  512 for (2, 5), 4 of 2¹⁷ for (3, 7) with the five disregarded minors — and locate the two misprints (the second
  clause of (9), the missing tendon-5 clause of (16)).
* The paper's criterion is sound but conservative: of the 24 (2, 5) and 241 920 (3, 7) labelled fault-tolerant
  patterns it accepts 4 and 2 208, and for (3, 6) none, although 6 tendons suffice for 3 joints.
* Section IV's geometric method is reproduced exactly (admissible cones for v4, v5); the printed Fig. 6 matrix is
  not fault tolerant, and the vector plot shows how to repair it.
* `synth solve` designs keep many times the fault-tolerant capacity of the paper's trial-and-error matrices at the
  same pulley-radius bound, and MuJoCo holds the chain after every single break with the distributed tensions.
""")


def build() -> nbformat.NotebookNode:
    nb = new_notebook()
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata["language_info"] = {"name": "python"}
    for kind, text in CELLS:
        nb.cells.append(new_markdown_cell(text) if kind == "md" else new_code_cell(text))
    return nb


def execute(nb: nbformat.NotebookNode, timeout: int = 600) -> nbformat.NotebookNode:
    """Run every cell on a kernel of *this* interpreter (a temporary kernel spec found first)."""
    import json
    import os
    import tempfile

    from nbclient import NotebookClient

    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "kernels" / "synth-build"
        spec.mkdir(parents=True)
        (spec / "kernel.json").write_text(json.dumps({
            "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
            "display_name": "synth build", "language": "python"}))
        old = os.environ.get("JUPYTER_PATH")
        os.environ["JUPYTER_PATH"] = tmp
        try:
            NotebookClient(nb, timeout=timeout, kernel_name="synth-build",
                           resources={"metadata": {"path": str(HERE)}}).execute()
        finally:
            if old is None:
                os.environ.pop("JUPYTER_PATH", None)
            else:
                os.environ["JUPYTER_PATH"] = old
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    return nb


if __name__ == "__main__":
    nb = build()
    if "--no-run" not in sys.argv:
        execute(nb)
    nbformat.write(nb, OUT)
    print(f"wrote {OUT}")
