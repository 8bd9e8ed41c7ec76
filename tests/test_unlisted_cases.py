"""Valid inputs no other test lists, each re-checked independently of synth's analysis code."""
from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog

from synth.cli.main import main


def _positively_spans(B: np.ndarray) -> bool:
    """Rank n and some ξ ≥ 1 with Bξ = 0 (an LP, not synth's hyperplane test)."""
    n, m = B.shape
    if np.linalg.matrix_rank(B) < n:
        return False
    res = linprog(np.zeros(m), A_eq=B, b_eq=np.zeros(n), bounds=[(1, None)] * m, method="highs")
    return res.status == 0


@pytest.mark.parametrize("matrix", ["0.3 -0.2 -0.53; 0.3 -0.2 -0.97",
                                    "0.1 -0.066667 -0.13; 0.1 -0.066667 -0.59",
                                    "1 -1 2; 2 -2 4"])
def test_exported_degenerate_design_reads_back_with_the_same_verdict(tmp_path, capsys, matrix):
    """Columns 1 and 2 are exactly antiparallel: not controllable (a half-plane), and MuJoCo's
    ~1e-16 rounding of the exported pulleys must not make the model 'controllable'."""
    pytest.importorskip("mujoco")
    B = np.array([[float(x) for x in r.split()] for r in matrix.split(";")])
    assert not _positively_spans(B)
    xml = tmp_path / "d.xml"
    assert main(["export", "--matrix", matrix, "--mjcf", str(xml)]) == 0
    capsys.readouterr()
    assert main(["check", "--matrix", matrix, "--json"]) == 0
    from_matrix = json.loads(capsys.readouterr().out)
    assert main(["check", str(xml), "--json"]) == 0
    from_model = json.loads(capsys.readouterr().out)
    assert np.allclose(from_model["structure_matrix"], B, rtol=1e-12, atol=0)
    for key in ("controllable", "fault_tolerance", "rank"):
        assert from_model[key] == from_matrix[key], key
    assert from_model["controllable"] is False
