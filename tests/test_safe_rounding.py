"""Printed numbers that back a claim are rounded towards safety.

Each test runs a real command (or the report function a command prints), parses the numbers
from the text and compares them with values computed here independently in exact rationals:
a guarantee (tolerance ε, capacity, minor margin, witness gap) printed <= its exact value, an
upper bound on something bad (ε's upper side, residual, peak tension, capacity bound) >=.
"""
from __future__ import annotations

import json
import math
import re
from fractions import Fraction
from itertools import combinations, product
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from synth.analysis.analyse import analyse
from synth.cli.main import main
from synth.numfmt import fmt_down, fmt_up
from synth.problem.design import load_design
from synth.verify.tolerance import radius_tolerance, tolerance_text

ROOT = Path(__file__).parent.parent
FIG2 = str(ROOT / "problems" / "fig2.toml")
NUM = r"(-?[0-9.]+(?:e[-+][0-9]+)?)"


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def flat(text: str) -> str:
    return " ".join(text.split())          # wrapped report lines read as one


def grab(pattern: str, text: str) -> Fraction:
    m = re.search(pattern, flat(text))
    assert m, f"{pattern!r} not in\n{text}"
    return Fraction(m.group(1))


# ------------------------------------------------------------ exact reference values (independent)

def _det(M):
    M = [list(r) for r in M]
    n, d = len(M), Fraction(1)
    for c in range(n):
        p = next((r for r in range(c, n) if M[r][c] != 0), None)
        if p is None:
            return Fraction(0)
        if p != c:
            M[c], M[p] = M[p], M[c]
            d = -d
        d *= M[c][c]
        for r in range(c + 1, n):
            f = M[r][c] / M[c][c]
            M[r] = [a - f * b for a, b in zip(M[r], M[c])]
    return d


def _normal(B, S):
    """u with u·x = det[B_S, x] (cofactor expansion along the last column)."""
    n = len(B)
    if n == 1:
        return [Fraction(1)]
    return [(-1) ** (i + n - 1) * _det([[B[r][j] for j in S] for r in range(n) if r != i]) for i in range(n)]


def radius_at_least(p: Fraction, B, alive, t_min=Fraction(0), t_max=Fraction(1)) -> bool:
    """Exactly: is p <= the capacity radius of the columns ``alive`` (t_min = 0: a flat set has radius 0)?

    The radius is the minimum over facet normals ±u (of n−1 alive columns) of h(u)/|u|,
    h(u) = Σ max(t_max·uᵀb_j, t_min·uᵀb_j); p·|u| <= h compared by squares, without a square root.
    """
    n = len(B)
    normals = [u for S in combinations(alive, n - 1) if any(u := _normal(B, S))]
    if not normals:
        return p <= 0
    for u0 in normals:
        for u in (u0, [-x for x in u0]):
            h = sum(max(t_max * d, t_min * d) for d in (sum(u[i] * B[i][j] for i in range(n)) for j in alive))
            uu = sum(x * x for x in u)
            if p > 0 and (h < 0 or p * p * uu > h * h):
                return False
            if p < 0 and h < 0 and p * p * uu < h * h:
                return False
    return True


def ft_radius_at_least(p: Fraction, B, faults: int, **kw) -> bool:
    m = len(B[0])
    return all(radius_at_least(p, B, [j for j in range(m) if j not in F], **kw)
               for k in range(faults + 1) for F in combinations(range(m), k))


def exact(B):
    return [[Fraction(x) for x in r] for r in B]


# ------------------------------------------------------------ the helper itself

def _oracle(x: Fraction, digits: int) -> tuple[Fraction, Fraction]:
    """floor/ceil of x at ``digits`` significant digits, by integer arithmetic."""
    a = abs(x)
    e = len(str(a.numerator // a.denominator)) - 1 if a >= 1 else -len(str(a.denominator // a.numerator))
    while Fraction(10) ** e > a:
        e -= 1
    while Fraction(10) ** (e + 1) <= a:
        e += 1
    unit = Fraction(10) ** (e - digits + 1)
    return math.floor(x / unit) * unit, math.ceil(x / unit) * unit


@settings(max_examples=400, deadline=None)
@given(num=st.integers(-10**30, 10**30).filter(lambda v: v != 0), den=st.integers(1, 10**30),
       digits=st.integers(1, 9))
def test_fmt_fractions_round_in_the_stated_direction(num, den, digits):
    x = Fraction(num, den)
    lo, hi = _oracle(x, digits)
    assert Fraction(fmt_down(x, digits)) == lo <= x <= hi == Fraction(fmt_up(x, digits))


@settings(max_examples=400, deadline=None)
@given(x=st.floats(allow_nan=False, allow_infinity=False, min_value=-1e300, max_value=1e300), digits=st.integers(1, 9))
def test_fmt_floats_bracket_the_value_held_and_look_like_g(x, digits):
    d, u = fmt_down(x, digits), fmt_up(x, digits)
    assert Fraction(d) <= Fraction(x) <= Fraction(u)
    if x != 0:
        lo, hi = _oracle(Fraction(x), digits)
        assert (Fraction(d), Fraction(u)) == (lo, hi)
    assert x == 0 or format(x, f".{digits}g") in (d, u)       # the text of :g, whichever way it rounded


def test_fmt_decimals_and_specials():
    assert fmt_down(Fraction(200, 3), decimals=1) == "66.6" and fmt_up(Fraction(200, 3), decimals=1) == "66.7"
    assert fmt_up(Fraction(-1, 30), decimals=1) == "0.0" and fmt_down(Fraction(-1, 30), decimals=1) == "-0.1"
    assert fmt_down(100, decimals=1) == "100.0"
    assert (fmt_down(Fraction(27, 10), decimals=0), fmt_up(Fraction(27, 10), decimals=0)) == ("2", "3")
    assert (fmt_down(float("inf")), fmt_up(float("-inf")), fmt_down(float("nan"))) == ("inf", "-inf", "nan")
    assert fmt_down(np.float64(2 / 3), 3) == "0.666" and fmt_up(np.int64(7)) == "7"
    with pytest.raises(ValueError):
        fmt_down(1.0, 0)
    with pytest.raises(ValueError):
        fmt_up(1.0, decimals=-1)


@pytest.mark.parametrize("x, digits, down, up", [
    (Fraction(12345, 10**8), 3, "0.000123", "0.000124"),     # 10^-4 <= x < 10^-3: still fixed, as :g
    (Fraction(12345, 10**9), 3, "1.23e-05", "1.24e-05"),     # below 10^-4: exponent form
    (Fraction(123456), 6, "123456", "123456"),               # 10^(digits-1) <= x < 10^digits: fixed
    (Fraction(1234567), 6, "1.23456e+06", "1.23457e+06"),    # from 10^digits: exponent form
    (Fraction(-1, 7), 1, "-0.2", "-0.1"),
    (Fraction(99999, 10), 4, "9999", "1e+04"),               # rounding up crosses a power of ten
    (Fraction(5, 10**300), 2, "5e-300", "5e-300"),
])
def test_fmt_text_at_the_boundaries_of_the_g_style(x, digits, down, up):
    assert (fmt_down(x, digits), fmt_up(x, digits)) == (down, up)
    assert format(float(x), f".{digits}g") in (down, up)


# ------------------------------------------------------------ synth check (tolerance ε, capacity)

def test_check_fig2_prints_epsilon_below_one_49th_and_the_upper_side_above(capsys):
    out = run(["check", FIG2], capsys)
    B = exact(load_design(FIG2).matrix)
    t = radius_tolerance(B)
    assert t.epsilon == Fraction(1, 49)
    eps = grab(r"ε = " + NUM + r" \[certified", out)
    assert eps <= t.epsilon and "ε = 0.0204081 " in out          # not 0.0204082: that error is fatal
    assert t.epsilon - eps < Fraction(1, 10**7)                   # the largest 6-digit decimal below
    up = grab(r"errors of at most " + NUM + " lower", out)
    assert up >= t.epsilon_upper
    cap = grab(r"radius " + NUM + r" with tensions", out)
    ft = grab(r"after any 1 failure: " + NUM, out)
    assert radius_at_least(cap, B, range(5)) and ft_radius_at_least(ft, B, 1)
    assert not ft_radius_at_least(ft + Fraction(1, 10**4), B, 1)   # 4 digits: at most one unit below
    # worst capacity over every error up to e: e printed below the e used, capacity below its exact value
    pairs = re.findall(r"e = " + NUM + " → " + NUM, flat(out))
    assert len(pairs) == len(t.capacity_guaranteed)
    for (es, cs), (e, _) in zip(pairs, t.capacity_guaranteed):
        assert Fraction(es) <= Fraction(e)
        E = Fraction(e)
        S = [[1 if x != 0 else 0 for x in r] for r in B]
        worst_ok = all(ft_radius_at_least(Fraction(cs), [[B[i][j] - E * sg[i] * S[i][j] for j in range(5)]
                                                         for i in range(2)], 1)
                       for sg in product((1, -1), repeat=2))
        assert worst_ok or Fraction(cs) <= 0


def test_check_json_carries_the_exact_epsilon(capsys):
    js = json.loads(run(["check", FIG2, "--json"], capsys))
    rt = js["radius_tolerance"]
    assert Fraction(rt["epsilon_exact"]) == Fraction(1, 49) and rt["epsilon"] == 1 / 49


small = st.lists(st.lists(st.integers(-3, 3), min_size=5, max_size=5), min_size=2, max_size=2)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(B=small)
def test_check_and_tolerance_text_of_random_designs_never_overstate(B):
    from synth.report.text import check_text

    a = analyse(B)
    text = check_text(a, show_minors=False)
    Bq = exact(B)
    cap = grab(r"radius " + NUM + r" with tensions", text)
    assert radius_at_least(cap, Bq, range(5))
    if a.faults and a.controllable:
        ft = grab(r"after any \d+ failures?: " + NUM, text)
        assert ft_radius_at_least(ft, Bq, a.faults)
    t = radius_tolerance(B)
    tt = tolerance_text(t)
    if t.epsilon is None:
        return
    assert grab(r"ε = " + NUM, tt) <= t.epsilon
    if t.epsilon_upper is not None and t.perturbation is not None:
        assert grab(r"errors of at most " + NUM, tt) >= t.epsilon_upper


# ------------------------------------------------------------ synth solve

def _minors(B, S):
    return _det([[B[i][j] for j in S] for i in range(len(B))])


def test_solve_small_prints_margin_and_capacity_below_their_exact_values(capsys, tmp_path):
    out = run(["solve", "--dof", "2", "--tendons", "5", "-o", str(tmp_path / "d.toml"), "--quiet"], capsys)
    B = exact(load_design(str(tmp_path / "d.toml")).matrix)
    pattern = re.search(r"pattern +(?:\(\d+\) +)?((?:D\d+[+-] ?)+)", out).group(1).split()
    margin = min(abs(_minors(B, [int(c) - 1 for c in lab[1:-1]])) for lab in pattern)
    assert grab(r"minor margin +" + NUM, out) <= margin
    assert radius_at_least(grab(r"radius " + NUM + " with", out), B, range(5))
    assert ft_radius_at_least(grab(r"failure\(s\): " + NUM, out), B, 1)
    # the summary says what was verified in short words: no 30-digit fractions
    assert not re.search(r"\d{13,}", out), out


def test_solve_upper_bound_and_gap_are_rounded_up(capsys):
    import dataclasses

    from synth.pipeline.solve import solve
    from synth.report.solve import solve_text

    r = solve(2, 5, faults=1)
    bound = 0.61234567891
    text = solve_text(dataclasses.replace(r, capacity_bound=bound))
    assert grab(r"upper bound +" + NUM, text) >= Fraction(bound)
    assert grab(r"\(gap " + NUM, text) >= Fraction(bound) - Fraction(r.fault_tolerant_capacity)


def test_solve_summary_of_the_readme_command_is_short(capsys):
    out = run(["solve", "--dof", "3", "--tendons", "7", "--quiet"], capsys)
    verified = out[out.index("  verified"):out.index("  classes tried") if "classes tried" in out else None]
    assert "exact witness" in verified and "/" not in verified.split("exact witness")[1].split("\n")[0]
    js = json.loads(run(["solve", "--dof", "3", "--tendons", "7", "--quiet", "--json"], capsys))
    fatal = next(c for c in js["checks"] if "is fatal" in c)
    assert re.search(r"exact witness \(-?\d+/\d+", fatal)      # the exact rationals are in --json


# ------------------------------------------------------------ synth tensions

def _exact_residual(B, xi, tau):
    return max(abs(sum(B[i][j] * Fraction(x) for j, x in enumerate(xi)) - Fraction(tau[i])) for i in range(len(B)))


def test_tensions_residual_and_peak_rounded_up(capsys):
    B = exact(load_design(FIG2).matrix)
    out = run(["tensions", FIG2, "--torque", "0.1,-0.05"], capsys)
    js = json.loads(run(["tensions", FIG2, "--torque", "0.1,-0.05", "--json"], capsys))
    xi = js["tensions"]
    assert grab(r"‖Bξ − τ‖∞ = " + NUM, out) >= _exact_residual(B, xi, [0.1, -0.05])
    assert grab(r"peak / norm +" + NUM, out) >= max(Fraction(x) for x in xi)
    each = run(["tensions", FIG2, "--torque", "0.3,0.3", "--each-break"], capsys)
    for line in each.splitlines():
        m = re.match(r"\s+(none|\d+)\s+feasible\s+" + NUM + r"\s+" + NUM, line)
        if m:
            broken = [] if m.group(1) == "none" else [int(m.group(1))]
            js = json.loads(run(["tensions", FIG2, "--torque", "0.3,0.3", "--json"]
                                + (["--broken", m.group(1)] if broken else []), capsys))
            assert Fraction(m.group(2)) >= max(Fraction(x) for x in js["tensions"])
            assert Fraction(m.group(3)) >= _exact_residual(B, js["tensions"], [0.3, 0.3])


def test_tensions_witness_gap_rounded_down(capsys):
    B = exact(load_design(FIG2).matrix)
    out = run(["tensions", FIG2, "--torque", "3,-2"], capsys)
    js = json.loads(run(["tensions", FIG2, "--torque", "3,-2", "--json"], capsys))
    d = [Fraction(x) for x in js["witness"]]
    h = sum(max(Fraction(0), sum(d[i] * B[i][j] for i in range(2))) for j in range(5))   # t in [0, 1]
    gap = d[0] * 3 + d[1] * -2 - h
    assert gap > 0
    assert grab(r"by " + NUM + r" \(checked exactly\)", out) <= gap
    assert grab(r"= " + NUM + r" > 0", out) <= gap


# ------------------------------------------------------------ synth sweep's table

def test_sweep_table_rounds_capacities_down():
    from synth.cli.sweep import sweep_text

    row = {"dof": "2", "tendons": "5", "faults": "1", "criterion": "paper", "radius_max": "1", "status": "solved",
           "rechecked": "true", "fault_tolerance": "1", "capacity_radius": repr(1.5549999999),
           "fault_tolerant_capacity": repr(0.60739999), "seconds": "1.0", "reason": ""}
    r = SimpleNamespace(rows=[row], total=1, complete=True, out="s.csv", ran=1, skipped=0, cut=0,
                        run=SimpleNamespace(stopped_by=None, where="in-process"))
    text = sweep_text(r)
    assert " 1.554 " in text and " 0.6073 " in text


# ------------------------------------------------------------ synth check MODEL.xml --workspace

def test_workspace_shares_round_the_bad_up_and_the_good_down(capsys):
    model = str(ROOT / "problems" / "finger_3joint.xml")
    text = run(["check", model, "--workspace", "--samples", "9"], capsys)
    w = json.loads(run(["check", model, "--workspace", "--samples", "9", "--json"], capsys))["workspace"]
    N = w["postures"]
    line = next(s for s in text.splitlines() if s.startswith("  levels"))
    shown = dict(re.findall(r"(not controllable|level \d+): ([0-9.]+)%", line))
    assert shown
    for k, frac in w["level_fractions"].items():
        exact = Fraction(100 * round(frac * N), N)
        p = Fraction(shown["not controllable" if k == "-1" else f"level {k}"])
        assert (p >= exact if int(k) <= 0 else p <= exact) and abs(p - exact) < Fraction(1, 10)
    fatal = next(s for s in text.splitlines() if s.startswith("  fatal alone"))
    for t, pct in re.findall(r"(\S+) ([0-9.]+)%", fatal):
        assert Fraction(pct) >= Fraction(100 * round(w["single_fatal_fractions"][t] * N), N)
    cap_min = grab(r"radius min " + NUM, text)
    assert cap_min <= Fraction(w["capacity_min"])
