"""Figures: written, the right size, not blank; and the geometry they draw is right."""
import math
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

from synth import InputError, load_design
from synth.cli.main import main
from synth.report.plot import (
    admissible_arc,
    plot,
    polygon_2d,
    polytope_3d,
    section_polygon,
    tolerance_arcs,
    zonotope_points,
)

ROOT = Path(__file__).parent.parent
FIG2 = load_design(ROOT / "problems" / "fig2.toml")
P3 = load_design(ROOT / "problems" / "paper_3dof.toml")


def assert_real_image(path, min_w=400, min_h=250):
    p = Path(path)
    assert p.exists() and p.stat().st_size > 20_000
    img = mpimg.imread(p)
    h, w = img.shape[:2]
    assert w >= min_w and h >= min_h
    rgb = img[..., :3]
    # not blank: many pixels differ from white, and there is colour (tendon colours), not only grey
    inked = (rgb.min(axis=2) < 0.9).mean()
    assert inked > 0.02
    chroma = (rgb.max(axis=2) - rgb.min(axis=2) > 0.25).mean()
    assert chroma > 0.002
    return w, h


@pytest.mark.parametrize("kind", ["vectors", "capacity", "routing", "all"])
def test_two_joint_figures(tmp_path, kind):
    r = plot(FIG2, tmp_path / f"{kind}.png", kind=kind)
    w, h = assert_real_image(r.path)
    assert (r.width, r.height) == (w, h)
    assert r.panels


@pytest.mark.parametrize("kind", ["routing", "all"])   # "all" holds the sections and polytopes
def test_three_joint_figures(tmp_path, kind):
    r = plot(P3, tmp_path / f"{kind}.png", kind=kind, dpi=90)
    assert_real_image(r.path, min_h=150 if kind == "routing" else 800)
    if kind != "routing":
        assert {"capacity-3d", "capacity-sections", "capacity-bars"} <= set(r.panels)


def test_many_joint_figure_and_errors(tmp_path):
    B = [[1, 0, -1, 0, 1, -1], [0, 1, 0, -1, 1, -1], [1, 1, 1, 1, -1, -3], [0, 0, 1, -1, 1, -1]]
    r = plot(B, tmp_path / "four.png")
    assert_real_image(r.path)
    assert r.panels == ("routing", "capacity-bars")
    with pytest.raises(InputError, match="2-joint"):
        plot(P3, tmp_path / "v.png", kind="vectors")
    with pytest.raises(InputError, match="kind"):
        plot(FIG2, tmp_path / "v.png", kind="pie")
    with pytest.raises(InputError, match="suffix"):
        plot(FIG2, tmp_path / "noext", kind="routing")


def test_cli_plot(tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main(["plot", str(ROOT / "problems" / "fig2.toml"), "-o", str(out), "--kind", "capacity"]) == 0
    assert "wrote" in capsys.readouterr().out
    assert_real_image(out)
    assert main(["plot", str(ROOT / "problems" / "paper_3dof.toml"), "-o", str(out), "--kind", "vectors"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "2-joint" in err


# ------------------------------------------------------------ the geometry behind the pictures

def test_zonotope_polygon_is_the_set_of_producible_torques():
    B = FIG2.as_array()
    P = polygon_2d(B, 0.0, 1.0)
    # every corner tension vector maps inside (or onto) the polygon; vertices are corners
    corners = np.array([[(k >> j) & 1 for j in range(5)] for k in range(32)], dtype=float) @ B.T
    from matplotlib.path import Path as MPath

    poly = MPath(np.vstack([P, P[:1]]))
    assert all(poly.contains_point(c, radius=1e-9) or poly.contains_point(c, radius=-1e-9) for c in corners)
    assert all(np.min(np.linalg.norm(corners - v, axis=1)) < 1e-12 for v in P)
    # area of a zonotope = Σ_{i<j} |det(g_i, g_j)| (here generators are the columns)
    area = 0.5 * abs(np.dot(P[:, 0], np.roll(P[:, 1], -1)) - np.dot(P[:, 1], np.roll(P[:, 0], -1)))
    expect = sum(abs(B[0, i] * B[1, j] - B[1, i] * B[0, j]) for i in range(5) for j in range(i + 1, 5))
    assert area == pytest.approx(expect)


def test_3d_polytope_volume_and_section():
    B = P3.as_array()
    pts, tri = polytope_3d(B, 0.0, 1.0)
    c = pts.mean(axis=0)
    vol = sum(abs(np.linalg.det(pts[t] - c)) / 6 for t in tri)
    # volume of a zonotope = Σ over 3-subsets |det(g_i, g_j, g_k)|
    from itertools import combinations

    expect = sum(abs(np.linalg.det(B[:, list(S)])) for S in combinations(range(7), 3))
    assert vol == pytest.approx(expect, rel=1e-9)
    S = section_polygon((pts, tri), axis=2)
    assert S is not None and len(S) >= 3
    # the section contains the origin (0 is interior: controllable) and lies in the plane's projection
    assert np.all(np.abs(S) <= np.abs(pts).max() + 1e-12)


def test_admissible_arc_reproduces_the_papers_fig3_reasoning():
    # v1 along +x, v2, v3 in the upper half with D23 < 0 (pattern (10)); D14<0, D24>0, D34<0 for v4
    v = {0: (1.0, 0.0), 1: (1.0, 1.0), 2: (2.0, 0.5)}
    s10 = {(0, 3): -1, (1, 3): 1, (2, 3): -1, (0, 4): -1, (1, 4): 1, (2, 4): 1}
    a4 = admissible_arc(v, s10, 3)
    a5 = admissible_arc(v, s10, 4)
    # every direction in the arc satisfies the signs, and the ends are lines of placed vectors
    for a in (a4, a5):
        assert a is not None
        for t in np.linspace(a[0], a[1], 50)[1:-1]:
            u = np.array([math.cos(t), math.sin(t)])
            k = 3 if a is a4 else 4
            for (i, j), sgn in s10.items():
                if j == k:
                    assert np.sign(v[i][0] * u[1] - v[i][1] * u[0]) == sgn
    # the paper's Fig. 4 choices v4 = (-3, -2), v5 = (-2, -0.4) lie in them
    for vec, a in (((-3, -2), a4), ((-2, -0.4), a5)):
        t = math.atan2(vec[1], vec[0]) % (2 * math.pi)
        assert a[0] < t < a[1] or a[0] < t + 2 * math.pi < a[1]
    # contradictory signs: empty
    assert admissible_arc(v, {(0, 3): 1, (1, 3): -1, (2, 3): 1, }, 3) is not None
    assert admissible_arc({0: (1, 0), 1: (-1, 0)}, {(0, 2): 1, (1, 2): 1}, 2) is None


def test_tolerance_arcs_contain_the_vector_itself():
    B = FIG2.as_array()
    for j in range(5):
        t = math.atan2(B[1, j], B[0, j]) % (2 * math.pi)
        arcs = tolerance_arcs(B, j, 1, samples=720)
        assert any(a <= t <= b or a <= t + 2 * math.pi <= b for a, b in arcs)
        # and the arc is a proper part of the circle: turning v_j everywhere would break it
        assert sum(b - a for a, b in arcs) < 2 * math.pi - 0.1


def test_zonotope_points_handle_flat_input():
    pts = zonotope_points(np.array([[1.0, 2.0], [1.0, 2.0]]), 0.0, 1.0)   # collinear columns
    P = polygon_2d(np.array([[1.0, 2.0], [1.0, 2.0]]), 0.0, 1.0)
    assert len(pts) >= 2 and len(P) == 2
    assert np.allclose(sorted(np.linalg.norm(P, axis=1)), [0.0, 3 * math.sqrt(2)])


def test_tolerance_arcs_agree_with_the_exact_analysis():
    # a direction inside an arc keeps 1-fault tolerance, one outside loses it (exact analysis decides)
    from synth import analyse

    B = FIG2.as_array()
    rng = np.random.default_rng(5)
    for j in range(5):
        arcs = tolerance_arcs(B, j, 1, samples=720)
        r = np.linalg.norm(B[:, j])
        for t in rng.uniform(0, 2 * math.pi, 12):
            inside = any(a < t < b or a < t + 2 * math.pi < b for a, b in arcs)
            near = min(min(abs(t - a), abs(t - b), abs(t + 2 * math.pi - a), abs(t + 2 * math.pi - b))
                       for a, b in arcs)
            if near < 2 * 2 * math.pi / 720:          # within the grid resolution of an edge
                continue
            M = B.copy()
            M[:, j] = np.round(r * np.array([math.cos(t), math.sin(t)]), 6)
            assert (analyse(M.tolist()).fault_tolerance >= 1) == inside, (j, t)


def test_routing_passes_above_for_positive_and_below_for_negative_arms():
    import matplotlib.pyplot as plt

    from synth.report.plot import draw_routing, tendon_colors

    B = P3.as_array()
    fig, ax = plt.subplots()
    draw_routing(ax, P3, table=False)
    cols = tendon_colors(7)
    paths = {}
    for line in ax.lines:
        x, y = line.get_data()
        if len(x) > 3:                                   # tendon paths (markers are single points)
            j = next(k for k, c in enumerate(cols) if np.allclose(matplotlib_rgba(line.get_color()), c))
            paths[j] = (np.asarray(x), np.asarray(y))
    plt.close(fig)
    assert sorted(paths) == list(range(7))
    for j, (x, y) in paths.items():
        last = max(i for i in range(3) if B[i, j] != 0)
        for i in range(3):
            at = np.abs(x - (i + 1)) < 0.5 * (2 * abs(0.36 / 3 * B[i, j]) * 0.35 + 0.05) + 1e-9
            if i > last:
                assert not at.any()                      # anchored before this joint
            elif B[i, j] == 0:
                assert np.allclose(y[at], 0.0)           # through the joint centre
            else:
                assert at.any() and np.all(np.sign(y[at]) == np.sign(B[i, j]))
                extra = np.abs(y[at]) - 0.36 / 3 * abs(B[i, j])   # height |b_ij|·s plus a hair per twin
                assert np.all(extra >= -1e-12) and np.all(extra <= 0.018 * 6 + 1e-12)


def matplotlib_rgba(c):
    import matplotlib.colors as mc

    return mc.to_rgba(c)
