"""Design files: exact reading, validation that names the field, and a lossless round trip."""
from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from synth import Design, InputError, Limits, load_design, parse_matrix, write_design
from synth.problem.design import design_from_dict

PROBLEMS = sorted((Path(__file__).parent.parent / "problems").glob("*.toml"))


def test_entries_are_read_exactly():
    d = design_from_dict({"structure_matrix": [[1, 1.4, "1/3"], [-0.7, 2, "-2.5"]]})
    assert d.matrix[0] == (Fraction(1), Fraction(7, 5), Fraction(1, 3))
    assert d.matrix[1] == (Fraction(-7, 10), Fraction(2), Fraction(-5, 2))
    assert parse_matrix("0.1 0.2 -1/3; 1 2 3")[0] == (Fraction(1, 10), Fraction(1, 5), Fraction(-1, 3))


def test_defaults():
    d = design_from_dict({"structure_matrix": [[1, -1, 2]]})
    assert (d.dof, d.tendons, d.faults) == (1, 3, 1)
    assert d.limits == Limits(0.0, 1.0, 0.0, None)


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_shipped_files_round_trip(path, tmp_path):
    d = load_design(path)
    assert d.dof == len(d.matrix) and d.expect, "every shipped design states its expected answer"
    out = tmp_path / "copy.toml"
    write_design(d, out, comment="round trip")
    e = load_design(out)
    assert e.matrix == d.matrix and e.limits == d.limits and e.faults == d.faults and e.name == d.name
    assert not list(tmp_path.glob("*.tmp"))


def test_round_trip_of_a_non_decimal_fraction(tmp_path):
    d = Design(matrix=((Fraction(1, 3), Fraction(-1)), ), faults=0, limits=Limits(0.1, 2.0, 0.0, 3.0),
               name='quote " and backslash \\', joint_names=("j",), tendon_names=("a", "b"))
    write_design(d, tmp_path / "d.toml")
    e = load_design(tmp_path / "d.toml")
    assert e.matrix == d.matrix and e.name == d.name and e.tendon_names == ("a", "b") and e.limits == d.limits


@pytest.mark.parametrize("data, field", [
    ({"structure_matrix": [[1, 2], [3]]}, "ragged"),
    ({"structure_matrix": "1 2"}, "structure_matrix"),
    ({"structure_matrix": [1, 2]}, "row 1"),
    ({"structure_matrix": [[1, True]]}, "entry (1, 2)"),
    ({"structure_matrix": [[1, float("nan")]]}, "entry (1, 2)"),
    ({"structure_matrix": [[1, -1]], "faults": 1.5}, "faults"),
    ({"structure_matrix": [[1, -1]], "faults": 2}, "faults"),
    ({"structure_matrix": [[1, -1]], "dof": "1"}, "dof"),
    ({"structure_matrix": [[1, -1]], "joint_names": ["a", "b"]}, "joint_names"),
    ({"structure_matrix": [[1, -1]], "tendon_names": [1, 2]}, "tendon_names"),
    ({"structure_matrix": [[1, -1]], "limits": 3}, "[limits]"),
    ({"structure_matrix": [[1, -1]], "limits": {"tension_min": -1}}, "tension_min"),
    ({"structure_matrix": [[1, -1]], "limits": {"tension_max": "big"}}, "tension_max"),
    ({"structure_matrix": [[1, -1]], "limits": {"radius_max": 0}}, "radius_max"),
    ({"structure_matrix": [[1, -1]], "limits": {"radius_max": float("inf")}}, "radius_max"),
    ({"structure_matrix": [[1, -1]], "name": 3}, "name"),
    ({"structure_matrix": [[1, -1]], "expect": 3}, "[expect]"),
])
def test_validation_names_the_field(data, field):
    with pytest.raises(InputError) as e:
        design_from_dict(data, where="my.toml")
    msg = str(e.value)
    assert msg.startswith("my.toml") and field in msg and "\n" not in msg


def test_write_into_missing_directory_is_an_input_error(tmp_path):
    d = design_from_dict({"structure_matrix": [[1, -1]]})
    with pytest.raises(InputError):
        write_design(d, tmp_path / "no" / "such" / "dir.toml")


def test_absurd_magnitudes_are_rejected():
    for x in (1e20, -1e-20):
        with pytest.raises(InputError, match="moment arms"):
            design_from_dict({"structure_matrix": [[1, x, -1]]}, where="my.toml")
    assert design_from_dict({"structure_matrix": [[1e-14, 1e14, 0]]}).matrix[0][2] == 0


def test_numpy_scalars_read_exactly():
    """numpy 2 floats (repr 'np.float64(...)') are read by their decimal value."""
    import numpy as np

    from synth.problem.design import as_exact_matrix

    M = as_exact_matrix([[1, 0, np.float64(-1.99)], [0, np.int64(1), 1]])
    assert M[0][2] == Fraction(-199, 100) and M[1][1] == 1
    M2 = as_exact_matrix(np.array([[0.7, -1.0], [0.1, 2.0]]))
    assert M2[0][0] == Fraction(7, 10) and M2[1][0] == Fraction(1, 10)
