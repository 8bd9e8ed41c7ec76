"""``synth export`` reads the MuJoCo model back before replacing the output, and refuses what MuJoCo cannot represent.

The read back is checked here independently: the file is loaded again with MuJoCo and its
``actuator_moment`` (not synth's model reader) compared with B; levels from exact minor signs.
"""
from __future__ import annotations

import os
import sys
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from synth.cli.main import main
from synth.errors import InputError
from synth.report import mjcf_export
from synth.report.mjcf_export import export_mjcf
from synth.signs.chirotope import fault_tolerance_from_signs
from synth.signs.minors import compute_minors

mujoco = pytest.importorskip("mujoco")

TINY = "1 1 -1 -1e-7"                      # 1-fault tolerant; the pulley of -1e-7 reads back as 0
WIDE = "1e-12 1 -1 -1; 1 -1e12 1 -1"       # controllable; 1e-12 next to 1 in a column is lost in both models


def exact(x) -> Fraction:
    """An entry as synth reads it: a float by its shortest decimal (the design), a Fraction as it is."""
    return x if isinstance(x, Fraction) else Fraction(repr(float(x)))


def level(B) -> int:
    Bq = [[exact(x) for x in r] for r in B]
    return fault_tolerance_from_signs(compute_minors(Bq).signs, len(Bq), len(Bq[0]))


def signs(B):
    return compute_minors([[exact(x) for x in r] for r in B]).signs


def mujoco_moments(path) -> np.ndarray:
    """B as MuJoCo gives it: actuator_moment (per unit control, pulls positive) at qpos0, n × m."""
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nu, m.nv))
    vals = np.asarray(d.actuator_moment).ravel()
    if hasattr(d, "moment_rownnz"):                  # compressed rows (MuJoCo >= 3)
        for a in range(m.nu):
            k, adr = int(d.moment_rownnz[a]), int(d.moment_rowadr[a])
            M[a, d.moment_colind[adr:adr + k]] = vals[adr:adr + k]
    else:
        M[:] = vals[:m.nu * m.nv].reshape(m.nu, m.nv)
    return M.T          # ctrlrange [t_min, t_max] >= 0: force sign +1, so the column is the moment itself


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("matrix, model", [(TINY, "pulley"), (WIDE, "pulley"), (WIDE, "fixed")])
def test_unrepresentable_design_is_refused_and_the_output_left_alone(tmp_path, capsys, matrix, model):
    out = tmp_path / "model.xml"
    out.write_bytes(b"the user's old model\n")
    code, stdout, err = run(["export", "--matrix", matrix, "--mjcf", str(out), "--tendon-model", model], capsys)
    assert code == 2 and stdout == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "reads back as 0" in err and "nothing was written" in err
    assert ("--scale" in err and "--tendon-model fixed" in err) if model == "pulley" else "row" in err
    assert out.read_bytes() == b"the user's old model\n"
    assert sorted(os.listdir(tmp_path)) == ["model.xml"]            # no temporary file left behind


def test_tiny_entry_is_kept_by_the_fixed_model_and_read_back_exactly(tmp_path, capsys):
    out = tmp_path / "fixed.xml"
    code, stdout, err = run(["export", "--matrix", TINY, "--mjcf", str(out), "--tendon-model", "fixed"], capsys)
    assert code == 0, err
    assert "read back: moment arms within" in stdout and "(1-fault tolerant) exactly as designed" in stdout
    B = np.array([[1, 1, -1, -1e-7]])
    assert np.array_equal(mujoco_moments(out), B) and level(mujoco_moments(out)) == level(B) == 1


def test_what_the_pulley_model_loses_independently(tmp_path):
    """The refusal is right: written without the check, MuJoCo itself gives the tiny moment arm as 0."""
    from synth.report.mjcf import to_mjcf

    p = tmp_path / "raw.xml"
    p.write_text(to_mjcf([[1, 1, -1, -1e-7]]))
    got = mujoco_moments(p)
    assert level(got) < level([[1, 1, -1, -1e-7]]) == 1
    with pytest.raises(InputError, match="reads back as 0") as e:
        export_mjcf([[1, 1, -1, -1e-7]], tmp_path / "checked.xml")
    assert set(e.value.params) >= {"scale", "tendon_model"} and not (tmp_path / "checked.xml").exists()


def test_a_positive_column_factor_is_the_fix_the_message_names(tmp_path):
    ex = export_mjcf([[1, 1, -1, -1e-7 * 1e7]], tmp_path / "ok.xml")
    assert ex.read_back.ok and ex.read_back.level == ex.read_back.level_read == 1


def test_the_tolerance_guard_decides(tmp_path, monkeypatch):
    """With no tolerance even MuJoCo's 1e-16 rounding of a pulley refuses the export: the guard is used."""
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    ex = export_mjcf(B, tmp_path / "a.xml")
    assert 0 < ex.read_back.largest_error <= mjcf_export.EXPORT_RTOL
    monkeypatch.setattr(mjcf_export, "EXPORT_RTOL", 0.0)
    with pytest.raises(InputError, match="reads back as"):
        export_mjcf(B, tmp_path / "b.xml")
    assert not (tmp_path / "b.xml").exists()


def test_without_mujoco_the_file_is_written_and_says_it_was_not_read_back(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)          # import mujoco raises ImportError
    code, stdout, err = run(["export", "--matrix", TINY, "--mjcf", str(tmp_path / "m.xml")], capsys)
    assert code == 0 and "not read back: MuJoCo is not installed" in stdout
    assert export_mjcf([[1, -1]], tmp_path / "n.xml").read_back is None


entries = st.one_of(st.just(0.0), st.floats(0.05, 1.0), st.floats(-1.0, -0.05), st.integers(-3, 3).map(float),
                    st.integers(-40, 40).map(lambda k: k / 20))


@st.composite
def designs(draw):
    n = draw(st.integers(1, 3))
    m = draw(st.integers(n + 1, n + 4))
    return [[draw(entries) for _ in range(m)] for _ in range(n)]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(B=designs(), model=st.sampled_from(["pulley", "fixed"]))
@example(B=[[0.0, 0.15, 0.0, 0.05], [0.0, 3.0, 0.0, 0.9999999999999999]], model="pulley")   # D24 = -1.5e-17
@example(B=[[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, -0.9999999999999999, 1.0], [0.0, 0.0, -1.0, 1.0]], model="pulley")
def test_random_round_trip(tmp_path_factory, B, model):
    """A random design (nonzero entries at most 60× apart) exports and MuJoCo gives back B and its level, or it
    is refused and MuJoCo indeed gives back something else."""
    p = tmp_path_factory.mktemp("rt") / "d.xml"
    if model == "fixed" and any(all(r[j] == 0 for r in B) for j in range(len(B[0]))):
        with pytest.raises(InputError, match="crosses no joint"):     # MuJoCo has no fixed tendon without joints
            export_mjcf(B, p, tendon_model=model)
        assert not p.exists()
        return
    Bf = np.array(B)
    try:
        ex = export_mjcf(B, p, tendon_model=model)
    except InputError:
        # refused: then an independent read of the export written without the check must differ from B
        # (a moment arm, or the exact minor signs of MuJoCo's values read to 12 digits: -0.9999999999999999
        # next to 1 is a minor of 1e-16 that MuJoCo's precision cannot keep)
        from synth.report.mjcf import to_mjcf

        assert not p.exists()
        raw = p.with_name("raw.xml")
        raw.write_text(to_mjcf(B, tendon_model=model))
        got = mujoco_moments(raw)
        nz = Bf != 0
        close = np.all(got[~nz] == 0) and np.all(np.abs(got[nz] - Bf[nz]) <= 1e-8 * np.abs(Bf[nz]))
        rounded = [[Fraction(f"{x:.12g}") for x in r] for r in got]
        assert not close or not np.array_equal(signs(rounded), signs(B)), B
        return
    got = mujoco_moments(p)                         # per unit control: B itself in both models
    nz = Bf != 0
    assert np.all(got[~nz] == 0)
    assert np.all(np.abs(got[nz] - Bf[nz]) <= 1e-12 * np.abs(Bf[nz]))
    # the exact level of MuJoCo's values, rounded to 12 digits as any reader must (its 1e-16 noise
    # decides exactly degenerate minors otherwise), is the design's
    rounded = [[Fraction(f"{x:.12g}") for x in r] for r in got]
    assert level(rounded) == level(B) == ex.read_back.level_read == ex.read_back.level
    assert ex.read_back.ok and ex.read_back.signs_differ == 0


def test_a_zero_entry_that_reads_back_nonzero_is_named(tmp_path):
    """A model whose tendon 1 crosses joint 2 (a small pulley) is not the design whose b[2,1] is 0."""
    from synth.report.mjcf import to_mjcf
    from synth.report.mjcf_export import read_back

    B = [[1, 1, -1, -1, 1], [0, 1, 1, -1, -1]]
    for small in (Fraction(1, 1000), Fraction(-1, 1000)):        # read back above 0 and below it
        other = [[1, 1, -1, -1, 1], [small, 1, 1, -1, -1]]
        p = tmp_path / "other.xml"
        p.write_text(to_mjcf(other))
        rb = read_back(B, mujoco.MjModel.from_xml_path(str(p)), "pulley", 90.0)
        assert not rb.ok and f"b[2,1] = 0 reads back as {float(small):g}" in rb.problem
        assert "does not cross a joint" in rb.problem
        assert level(B) == level(other)        # same level: only the zero check tells them apart


@pytest.mark.parametrize("matrix, minor", [("0 1 0 0; 0 0 -0.9999999999999999 1; 0 0 -1 1", "1e-16"),
                                           ("0 1 0 0; 0 0 1 -0.9999999999999999; 0 0 1 -1", "-1e-16")])
def test_a_minor_below_mujocos_precision_is_refused_with_its_size(tmp_path, capsys, matrix, minor):
    """-0.9999999999999999 next to 1: every moment arm reads back within 1e-16, but D234 = ±1e-16 becomes 0
    (a positive minor read lower, a negative one read higher)."""
    out = tmp_path / "z.xml"
    code, stdout, err = run(["export", "--matrix", matrix, "--mjcf", str(out)], capsys)
    assert code == 2 and err.count("\n") == 1 and not out.exists()
    assert f"D234 of B is {minor} " in err and "-1, not -0.9999999999999999" in err and "reads back as" not in err


def test_the_tolerance_is_inclusive(tmp_path, monkeypatch):
    """An error exactly at EXPORT_RTOL is accepted: the bound is 'within', not 'below'."""
    B = [[1, 1, 1.5, -1.4, -2], [-1, 1, 1, -1, -1]]
    err = export_mjcf(B, tmp_path / "a.xml").read_back.largest_error
    assert err > 0
    monkeypatch.setattr(mjcf_export, "EXPORT_RTOL", err)
    assert export_mjcf(B, tmp_path / "b.xml").read_back.ok


@pytest.mark.parametrize("model", ["fixed", "pulley"])
def test_signs_right_but_undecided_at_the_models_precision_is_refused(tmp_path, capsys, model):
    """Two tendons 1e-13 apart in direction: MuJoCo keeps the sign of their minor (-1e-13), but no reader can
    tell it from 0 at the model's precision, and the level depends on it: synth check would say undecided."""
    a, b = "0.7071067811865476", "0.7071067811865475"
    c = repr(float(Fraction(a) + Fraction(14, 10**14)))
    out = tmp_path / "u.xml"
    code, _, err = run(["export", "--matrix", f"{a} {c} -1 1; {b} {b} -1 -1", "--mjcf", str(out),
                        "--tendon-model", model], capsys)
    assert code == 2 and err.count("\n") == 1 and not out.exists()
    assert "make the design exact" in err
    if model == "fixed":            # coefficients kept exactly: every sign reads back, D12 is undecided
        assert "not decided at the model's precision" in err
    else:                           # the pulley geometry also loses D13 = b - a = -1e-16
        assert "D13 of B is -1e-16" in err
