"""radius_tolerance: the certified ε is sound (no error below it lowers the level, checked exactly
on the box's worst corners and at random), the upper side really lowers the level, the bounds
meet a closed form for one joint, and the guaranteed capacity holds inside the box."""
from fractions import Fraction
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synth import load_design
from synth.analysis.capacity import capacity_profile
from synth.cli.main import main
from synth.errors import InputError
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.minors import compute_minors
from synth.verify import tolerance as T
from synth.verify.checks import controllable_exact

ROOT = Path(__file__).parent.parent


def level(B):
    """Exact level by brute force over failure sets (independent of the minor-sign test)."""
    B = [[Fraction(x) for x in r] for r in B]
    n, m = len(B), len(B[0])
    k = -1
    for f in range(0, m - n + 1):
        if all(controllable_exact([[r[j] for j in range(m) if j not in F] for r in B])[0]
               for F in combinations(range(m), f)):
            k = f
        else:
            break
    return k


def worst_corners(B, eps, rng, count):
    """Perturbations of the box |Δb_ij| <= eps on the support: each column moved by −eps·σ on its
    support for every orthant σ (the worst case of the argument), plus random sign corners."""
    B = [[Fraction(x) for x in r] for r in B]
    n, m = len(B), len(B[0])
    out = []
    for sig in np.array(np.meshgrid(*[[1, -1]] * n)).reshape(n, -1).T:
        out.append([[B[i][j] - eps * int(sig[i]) if B[i][j] else B[i][j] for j in range(m)] for i in range(n)])
    for _ in range(count):
        s = rng.choice([-1, 1], size=(n, m))
        out.append([[B[i][j] + eps * int(s[i, j]) if B[i][j] else B[i][j] for j in range(m)] for i in range(n)])
    return out


@pytest.mark.parametrize("name", ["fig2", "fig4", "paper_3dof", "single_joint", "antagonistic_doubled_2dof"])
def test_certified_epsilon_is_sound_and_the_upper_side_lowers_the_level(name):
    d = load_design(ROOT / "problems" / f"{name}.toml")
    B = [list(r) for r in d.matrix]
    t = T.radius_tolerance(B)
    assert t.level == level(B) >= 0
    assert 0 < t.epsilon <= t.epsilon_upper
    # just below ε, the worst corners (and random ones) keep the level — exact check
    below = t.epsilon * Fraction(999, 1000)
    for Bp in worst_corners(B, below, np.random.default_rng(0), 20):
        assert level(Bp) >= t.level
    # the upper side: an explicit B', every change at most ε_up, zeros kept, exact level lower
    Bp = [list(r) for r in t.perturbation]
    assert max(abs(Bp[i][j] - B[i][j]) for i in range(len(B)) for j in range(len(B[0]))) <= t.epsilon_upper
    assert all((B[i][j] == 0) == (Bp[i][j] == 0) or B[i][j] != 0
               for i in range(len(B)) for j in range(len(B[0])))
    assert all(Bp[i][j] == 0 for i in range(len(B)) for j in range(len(B[0])) if B[i][j] == 0)
    assert level(Bp) == t.perturbed_level < t.level
    # the witness: y·b'_j <= 0 for every tendon outside the fatal set
    y = t.witness
    assert all(sum(y[i] * Bp[i][j] for i in range(len(B))) <= 0
               for j in range(len(B[0])) if j not in t.fatal_set)


def test_one_joint_closed_form():
    # one joint: after losing the k largest pulls on one side the (k+1)-th largest must stay > ε,
    # so ε* = min((k+1)-th largest positive entry, (k+1)-th largest |negative| entry)
    rng = np.random.default_rng(4)
    for _ in range(12):
        p = sorted((Fraction(int(x), 8) for x in rng.integers(1, 17, size=rng.integers(1, 5))), reverse=True)
        q = sorted((Fraction(int(x), 8) for x in rng.integers(1, 17, size=rng.integers(1, 5))), reverse=True)
        row = p + [-x for x in q] + [Fraction(0)]
        k = min(len(p), len(q)) - 1
        t = T.radius_tolerance([row])
        assert t.level == k
        want = min(p[k], q[k])
        assert t.epsilon <= want <= t.epsilon_upper
        assert want - t.epsilon <= want * Fraction(1, 10**5)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_random_designs_sound(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 4))
    m = int(rng.integers(n + 2, n + 4))
    B = [[Fraction(int(x), 4) for x in r] for r in rng.integers(-4, 5, size=(n, m))]
    t = T.radius_tolerance(B)
    if t.level < 0:
        assert t.epsilon is None
        return
    assert t.level == level(B)
    assert t.epsilon <= t.epsilon_upper
    if t.epsilon > 0:
        for Bp in worst_corners(B, t.epsilon * Fraction(99, 100), rng, 4):
            assert level(Bp) >= t.level
    assert t.perturbation is not None and level(t.perturbation) < t.level


def test_guaranteed_capacity_holds_inside_the_box_and_is_attained():
    d = load_design(ROOT / "problems" / "fig4.toml")
    B = [list(r) for r in d.matrix]
    t = T.radius_tolerance(B)
    rng = np.random.default_rng(1)
    Bf = np.array(B, dtype=float)
    mask = Bf != 0
    (e1, c1), (e2, c2), _, (e4, c4) = t.capacity_guaranteed
    assert t.capacity > c1 > c2 > 0 and c4 == pytest.approx(0.0, abs=1e-9)
    for e, c in ((e1, c1), (e2, c2)):
        for _ in range(150):
            Bp = Bf + mask * (rng.uniform(-e, e, size=Bf.shape) if rng.random() < 0.5 else
                              e * rng.choice([-1, 1], size=Bf.shape))
            assert capacity_profile(Bp, 0.0, 1.0, t.level).fault_tolerant_capacity >= c - 1e-12
        # attained: the worst orthant corner B − e·σ∘S is a matrix of the box with exactly that capacity
        corners = [capacity_profile(Bf - e * np.array(s)[:, None] * mask, 0.0, 1.0, t.level).fault_tolerant_capacity
                   for s in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        assert min(corners) == pytest.approx(c, rel=1e-12)


def test_a_wrong_certificate_would_be_caught():
    # the guard: r(λ) is recomputed exactly; a λ that certifies nothing gives 0, never a positive ε
    B = [[Fraction(1), Fraction(1), Fraction(-1), Fraction(-1)]]
    supp = [[True] * 4]
    bad = [Fraction(1), Fraction(0), Fraction(0), Fraction(0)]     # all weight on pulls of one sign
    assert T._ratio(B, supp, [0], [0, 1, 2, 3], (-1,), bad) == 0
    good = [Fraction(0), Fraction(0), Fraction(1, 2), Fraction(1, 2)]
    assert T._ratio(B, supp, [0], [0, 1, 2, 3], (-1,), good) == 1
    # and the reported ε is never above the exact threshold found by the closed form
    t = T.radius_tolerance([[2, 1, -3, -1]])
    assert t.level == 1 and t.epsilon <= 1 <= t.epsilon_upper   # 2nd largest pull each way: 1 and 1


def test_not_controllable_and_size_guard():
    t = T.radius_tolerance([[1, 1, 1]])
    assert t.level == -1 and t.epsilon is None
    tri = [[1, -1, 0], [0, 1, -1]]                   # level 0: C(3, 0)·2² = 4 cases
    assert T.radius_tolerance(tri, max_cases=4).level == 0
    with pytest.raises(InputError, match="max_cases = 3"):
        T.radius_tolerance(tri, max_cases=3)


def test_level_from_minor_signs_agrees_with_brute_force():
    # the exact level the report uses (minor signs) against the brute-force LP-free count above
    rng = np.random.default_rng(9)
    for _ in range(20):
        B = [[Fraction(int(x)) for x in r] for r in rng.integers(-2, 3, size=(2, 5))]
        assert fault_tolerance_from_signs(compute_minors(B).signs, 2, 5) == level(B)


def test_check_reports_radius_tolerance(capsys):
    assert main(["check", str(ROOT / "problems" / "fig2.toml")]) == 0
    out = capsys.readouterr().out
    assert "radius tolerance" in out and "certified exactly" in out
    assert main(["check", str(ROOT / "problems" / "fig2.toml"), "--json"]) == 0
    import json
    js = json.loads(capsys.readouterr().out)
    rt = js["radius_tolerance"]
    assert Fraction(rt["epsilon_exact"]) == T.radius_tolerance(load_design(ROOT / "problems" / "fig2.toml").matrix).epsilon
    assert rt["perturbed_level"] < rt["level"] == 1
