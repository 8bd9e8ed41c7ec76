"""synth bound: both sides of the answer checked independently."""
import json

import numpy as np
import pytest

from synth.errors import InputError
from synth.pipeline.bound import minimum_tendons
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.combinatorics import minor_index
from synth.verify.checks import exact_minor_signs, verify_fault_tolerance


def brute_force_has_tolerant_chirotope(n, m, f):
    """Any uniform sign vector (chirotope or not) with every hyperplane split ≥ f+1 / ≥ f+1?"""
    mi = minor_index(n, m)
    k = mi.size
    for code in range(2 ** k):
        x = np.array([1 - 2 * ((code >> i) & 1) for i in range(k)], dtype=np.int8)
        if fault_tolerance_from_signs(x, n, m) >= f:
            return True
    return False


@pytest.mark.parametrize("n,f", [(2, 1), (3, 1), (2, 2), (1, 1)])
def test_bound_is_proved_on_both_sides(n, f):
    r = minimum_tendons(n, f)
    assert r.complete and r.min_tendons is not None
    m = r.min_tendons
    assert r.infeasible_below == m - 1
    # upper side: the witness matrix, by the independent checker and by exact minors
    B = [list(row) for row in r.matrix]
    assert len(B) == n and len(B[0]) == m
    assert verify_fault_tolerance(B, r.fault_tolerance).ok and r.fault_tolerance >= f
    signs = exact_minor_signs(B)
    assert {S: signs[S] for S in r.pattern} == r.pattern
    # lower side: for m−1 tendons no sign vector at all passes the hyperplane test (brute force,
    # a superset of the chirotopes the solver excluded) whenever that is small enough to try
    if minor_index(n, m - 1).size <= 16:
        assert not brute_force_has_tolerant_chirotope(n, m - 1, f)
    # and every size the solver called impossible is below m
    assert all(s.tendons < m for s in r.steps if s.status == "infeasible")


def test_random_matrices_never_beat_the_bound():
    """Gaussian n × (m−1) matrices are never f-fault tolerant when the solver says m−1 is impossible."""
    rng = np.random.default_rng(0)
    for n, f in [(2, 1), (3, 1)]:
        r = minimum_tendons(n, f)
        m = r.min_tendons - 1
        mi = minor_index(n, m)
        from synth.signs.minors import float_minors
        for _ in range(2000):
            x = np.sign(float_minors(rng.normal(size=(n, m)), mi.sets)).astype(np.int8)
            assert fault_tolerance_from_signs(x, n, m) < f


def test_bound_json_and_errors(capsys):
    from synth.cli.main import main
    assert main(["bound", "--dof", "2", "--faults", "1", "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    for k in ("dof", "faults", "min_tendons", "matrix", "infeasible_below", "complete"):
        assert k in j
    assert j["infeasible_below"] == j["min_tendons"] - 1 and len(j["matrix"][0]) == j["min_tendons"]
    assert main(["bound", "--dof", "2", "--faults", "1", "--max-tendons", "2"]) == 2
    assert "--max-tendons" in capsys.readouterr().err
    with pytest.raises(InputError, match="^n:"):
        minimum_tendons(0, 1)


def test_bound_gives_up_honestly_below_the_answer():
    r = minimum_tendons(2, 1, max_tendons=4)
    assert r.min_tendons is None and not r.complete and r.infeasible_below == 4
