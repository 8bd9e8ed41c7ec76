"""More bad inputs, each a one-line error with exit status 2 and nothing written (helper h1's fuzzing).

Paths the system refuses (a name past NAME_MAX, a folder without search permission), folders
that cannot be written found before the work, unreadable models, a --grid step so fine that its
count overflows a float, and failure-set counts that would run for hours.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from synth.analysis.capacity import MAX_FAILURE_SETS, capacity_profile, failure_sets_problem
from synth.cli.main import main
from synth.errors import InputError

ROOT = Path(__file__).parent.parent
FIG2 = ROOT / "problems" / "fig2.toml"
FINGER = ROOT / "problems" / "finger_3joint.xml"
AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def one_line_error(capsys, *words) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("synth: error:"), err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def listing(d: Path) -> list[str]:
    return sorted(str(p.relative_to(d)) for p in d.rglob("*"))


LONG = "a" * 300          # one name past NAME_MAX (255 bytes on Linux and macOS)


@pytest.mark.parametrize("argv", [
    ["export", str(FIG2), "--mjcf", f"{LONG}.xml"],
    ["plot", str(FIG2), "--kind", "vectors", "-o", f"{LONG}.png"],
    ["solve", "--dof", "2", "--tendons", "4", "--quiet", "-o", f"{LONG}.toml"],
    ["sweep", "--dof", "2", "--tendons", "4", "--out", f"{LONG}.csv"],
    ["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv", "--designs", LONG],
    ["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--resume", f"{LONG}.jsonl"],
    ["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--realise", "--certificates", LONG],
    ["check", str(FINGER), "--workspace", "--samples", "2", "--out", f"{LONG}.csv"],
    ["check", f"{LONG}.xml"],
    ["certify", f"{LONG}.json"],
])
def test_a_file_name_too_long_is_one_line_and_writes_nothing(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    line = one_line_error(capsys, "File name too long", "shorter path")
    assert len(line) < 300                       # the name is shortened in the message
    assert listing(tmp_path) == []


@pytest.mark.skipif(AS_ROOT, reason="root may enter any folder")
@pytest.mark.parametrize("argv", [
    ["export", str(FIG2), "--mjcf", "locked/e.xml"],
    ["solve", "--dof", "2", "--tendons", "4", "--quiet", "-o", "locked/o.toml"],
    ["sweep", "--dof", "2", "--tendons", "4", "--out", "locked/s.csv"],
    ["check", "locked/m.xml"],
    ["certify", "locked/c.json"],
])
def test_a_folder_without_search_permission_is_one_line(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "locked").mkdir()
    os.chmod(tmp_path / "locked", 0)
    try:
        assert main(argv) == 2
        one_line_error(capsys, "locked/", "Permission denied", "permissions")
    finally:
        os.chmod(tmp_path / "locked", 0o755)
    assert listing(tmp_path) == ["locked"]


def _deny_writes_to(monkeypatch, folder: Path):
    """os.access says ``folder`` cannot be written (what a read-only folder says to a user who is not root)."""
    real = os.access

    def access(path, mode, *a, **k):
        if Path(path).resolve() == folder.resolve() and mode & os.W_OK:
            return False
        return real(path, mode, *a, **k)
    monkeypatch.setattr(os, "access", access)


def test_certificates_in_a_folder_that_cannot_be_written_are_refused_before_the_atlas(tmp_path, monkeypatch, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    _deny_writes_to(monkeypatch, ro)
    assert main(["patterns", "--dof", "2", "--tendons", "5", "--criterion", "exact", "--realise",
                 "--certificates", str(ro)]) == 2
    one_line_error(capsys, "--certificates", "not writable")
    assert capsys.readouterr().out == ""                # refused before the classification
    assert listing(ro) == []


def test_sweep_designs_in_a_folder_that_cannot_be_written_are_refused_before_the_table(tmp_path, monkeypatch, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    _deny_writes_to(monkeypatch, ro)
    table = tmp_path / "s.csv"
    assert main(["sweep", "--dof", "2", "--tendons", "5", "--out", str(table), "--designs", str(ro)]) == 2
    one_line_error(capsys, "--designs", "not writable")
    assert not table.exists()                           # no table with only its header left behind
    assert listing(ro) == []


@pytest.mark.skipif(AS_ROOT, reason="root reads any file")
def test_an_unreadable_model_says_so_not_empty_file(tmp_path, capsys):
    m = tmp_path / "m.xml"
    m.write_bytes(FINGER.read_bytes())
    os.chmod(m, 0)
    try:
        assert main(["check", str(m)]) == 2
        line = one_line_error(capsys, "cannot read", "Permission denied")
        assert "empty file" not in line
    finally:
        os.chmod(m, 0o644)


@pytest.mark.parametrize("step", ["1e-320", "1e-400"])
def test_a_grid_step_whose_count_overflows_a_float_is_one_line(step, capsys):
    assert main(["solve", "--dof", "2", "--tendons", "5", "--quiet", "--grid", step]) == 2
    one_line_error(capsys, "--grid", "coarser grid")


# ------------------------------------------------------------------ failure sets

def test_failure_set_count_boundary_is_exact():
    total = lambda m, f: sum(math.comb(m, k) for k in range(f + 1))      # noqa: E731
    assert total(20, 5) <= MAX_FAILURE_SETS < total(20, 6)
    assert failure_sets_problem(20, 5) is None
    assert failure_sets_problem(20, 6).startswith("faults:")
    assert failure_sets_problem(10 ** 6, 10 ** 5) is not None            # answers at once at any size
    with pytest.raises(InputError):
        capacity_profile(np.array([[(-1.0) ** j for j in range(40)]]), 0.0, 1.0, 19)


def _one_joint(tmp_path: Path, m: int, faults: int) -> Path:
    p = tmp_path / "wide.toml"
    row = ", ".join(str((-1) ** j) for j in range(m))
    p.write_text(f"faults = {faults}\nstructure_matrix = [[{row}]]\n")
    return p


@pytest.mark.parametrize("cmd", [
    ["check"], ["check", "--json"], ["tensions", "--torque", "1", "--each-break"],
    ["plot", "-o", "OUT.png"], ["check", "--faults", "19"],
])
def test_a_design_with_too_many_failure_sets_is_refused_at_once(cmd, tmp_path, capsys):
    d = _one_joint(tmp_path, 40, 19)            # 1 joint, 40 tendons, 19 faults: 1.1e12 failure sets
    argv = [cmd[0], str(d)] + [str(tmp_path / a) if a == "OUT.png" else a for a in cmd[1:]]
    before = listing(tmp_path)
    rc = main(argv)
    if cmd[0] == "tensions":                    # tensions does not visit the failure sets: it answers
        assert rc == 0
        return
    assert rc == 2
    one_line_error(capsys, "--faults", "failure sets")
    assert listing(tmp_path) == before


def test_the_same_design_with_fewer_faults_is_analysed(tmp_path, capsys):
    d = _one_joint(tmp_path, 40, 19)
    assert main(["check", str(d), "--faults", "2", "--json"]) == 0
    import json
    js = json.loads(capsys.readouterr().out)
    assert js["fault_tolerance"] == 19          # 20 tendons pull each way: any 19 may break


@pytest.mark.parametrize("argv", [
    ["solve", "--dof", "2", "--tendons", "20", "--faults", "9", "--criterion", "exact", "--quiet"],
    ["solve", "--dof", "1", "--tendons", "40", "--faults", "19", "--criterion", "exact", "--quiet"],
    ["bound", "--dof", "1", "--faults", "15", "--search"],
    ["bound", "--dof", "2", "--faults", "4", "--max-tendons", "30", "--search"],
])
def test_searches_whose_designs_have_too_many_failure_sets_are_refused_before_the_search(argv, capsys):
    assert main(argv) == 2
    one_line_error(capsys, "failure" if argv[0] == "solve" else "broken tendons")
    assert capsys.readouterr().out == ""


# ------------------------------------------------------------------ figures

def test_vectors_of_a_two_joint_design_with_many_tendons_are_refused_before_drawing(tmp_path, capsys):
    from synth.report.plot import MAX_CONE_TENDONS
    m = MAX_CONE_TENDONS + 1
    th = [2 * math.pi * (j + 0.5) / m for j in range(m)]
    rows = [[round(math.cos(t), 6) for t in th], [round(math.sin(t), 6) for t in th]]
    d = tmp_path / "wide.toml"
    d.write_text("structure_matrix = [\n" + ",\n".join("  [" + ", ".join(map(str, r)) + "]" for r in rows) + "\n]\n")
    for kind in ("vectors", "all"):
        assert main(["plot", str(d), "--kind", kind, "-o", str(tmp_path / "p.png")]) == 2
        one_line_error(capsys, "--kind", "capacity or routing")
    assert not (tmp_path / "p.png").exists()
    assert main(["plot", str(d), "--kind", "capacity", "-o", str(tmp_path / "p.png")]) == 0
    assert (tmp_path / "p.png").exists()


@pytest.mark.parametrize("name", ["w.toml", "w.", "w.pgf"])
def test_a_workspace_figure_format_that_cannot_be_written_is_refused_before_the_map(name, tmp_path, monkeypatch, capsys):
    import synth.models.workspace as ws
    import shutil
    monkeypatch.setattr(shutil, "which", lambda *a, **k: None)       # no LaTeX here, for .pgf
    mapped = []
    monkeypatch.setattr(ws, "map_workspace", lambda *a, **k: mapped.append(1))
    monkeypatch.chdir(tmp_path)
    assert main(["plot", str(FINGER), "--workspace", "--axes", "mcp,pip", "--grid", "3", "-o", name]) == 2
    one_line_error(capsys, "-o")
    assert mapped == [] and listing(tmp_path) == []


def test_a_pgf_figure_without_latex_is_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import shutil
    monkeypatch.setattr(shutil, "which", lambda *a, **k: None)
    out = tmp_path / "p.pgf"
    out.write_text("precious\n")
    assert main(["plot", str(FIG2), "--kind", "vectors", "-o", str(out)]) == 2
    one_line_error(capsys, ".pgf", "LaTeX")
    assert out.read_text() == "precious\n" and listing(tmp_path) == ["p.pgf"]


# ------------------------------------------------------------------ empty names, time limits

@pytest.mark.parametrize("argv,flag", [
    (["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--realise", "--certificates="], "--certificates"),
    (["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--realise", "--certificates", "  "],
     "--certificates"),
    (["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv", "--designs", "  "], "--designs"),
])
def test_an_empty_folder_name_is_refused_not_the_working_directory(argv, flag, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)          # --certificates "" wrote atlas.json here; "  " made a folder "  "
    assert main(argv) == 2
    one_line_error(capsys, flag, "empty folder name")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("value", ["0", "-1", "-0"])
def test_check_refuses_a_time_limit_that_is_not_positive_for_design_files_too(value, capsys):
    assert main(["check", str(FIG2), "--method", "lp", f"--time-limit={value}"]) == 2
    one_line_error(capsys, "--time-limit", "positive")
    assert capsys.readouterr().out == ""


# ------------------------------------------------------------------ MuJoCo names

def test_control_characters_in_mujoco_names_are_shown_escaped_not_sent_to_the_terminal(tmp_path, capsys):
    pytest.importorskip("mujoco")
    j = "h&#10;x&#27;[31m"                     # a newline and an ESC colour sequence in the joint's name
    m = tmp_path / "m.xml"
    m.write_text(f"""<mujoco><worldbody><body><joint name="{j}" type="hinge" range="-1 1"/><geom size="0.1"/></body>
</worldbody><tendon><fixed name="f&#10;1"><joint joint="{j}" coef="1"/></fixed><fixed name="f2"><joint joint="{j}"
coef="-1"/></fixed></tendon><actuator><motor tendon="f&#10;1" ctrlrange="-1 0" ctrllimited="true"/>
<motor tendon="f2" ctrlrange="-1 0" ctrllimited="true"/></actuator></mujoco>""")
    assert main(["check", str(m)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "h\\nx\\x1b[31m" in out and "f\\n1" in out
    assert main(["check", str(m), "--json"]) == 0
    import json
    js = json.loads(capsys.readouterr().out)
    assert list(js["posture"]) == ["h\\nx\\x1b[31m"]


# ------------------------------------------------------------------ integers past Python's 4,300 digits

BIG = "9" * 5000


@pytest.mark.parametrize("text", [f"structure_matrix = [[{BIG}, -1]]\n", f"dof = {BIG}\nstructure_matrix = [[1, -1]]\n"])
def test_a_design_file_with_an_integer_of_5000_digits_is_one_line(text, tmp_path, capsys):
    d = tmp_path / "big.toml"
    d.write_text(text)
    assert main(["check", str(d)]) == 2
    one_line_error(capsys, "big.toml", "digits")


def test_a_certificate_with_an_integer_of_5000_digits_is_one_line(tmp_path, capsys):
    c = tmp_path / "class-00001.json"
    c.write_text('{"format": "synth-realisability-certificate", "dof": ' + BIG + "}")
    assert main(["certify", str(c)]) == 2
    one_line_error(capsys, "class-00001.json", "digits")


def test_a_resume_file_whose_header_has_an_integer_of_5000_digits_is_refused_untouched(tmp_path, capsys):
    ck = tmp_path / "ck.jsonl"
    ck.write_text('{"kind": ' + BIG + "}\n")
    before = ck.read_bytes()
    assert main(["patterns", "--dof", "2", "--tendons", "4", "--criterion", "exact", "--resume", str(ck)]) == 2
    one_line_error(capsys, "--resume", "not a synth classification checkpoint")
    assert ck.read_bytes() == before and listing(tmp_path) == ["ck.jsonl"]


def test_a_raster_figure_past_its_pixel_limit_is_refused_before_drawing(tmp_path, capsys):
    from synth.report.plot import MAX_FIGURE_PIXELS
    out = tmp_path / "p.png"
    out.write_bytes(b"old figure")
    # the paper's 3-joint design, all panels, at 1200 dpi: 14,400 x 18,240 px (8 GB, minutes) before this guard
    assert main(["plot", str(ROOT / "problems" / "paper_3dof.toml"), "--dpi", "1200", "-o", str(out)]) == 2
    line = one_line_error(capsys, "--dpi 1200", "lower --dpi")
    assert f"{MAX_FIGURE_PIXELS / 1e6:.0f} million" in line
    assert out.read_bytes() == b"old figure" and listing(tmp_path) == ["p.png"]


# ------------------------------------------------------------------ outputs that would destroy an input; schedulers

def test_check_workspace_out_onto_its_own_model_is_refused(tmp_path, capsys):
    pytest.importorskip("mujoco")
    m = tmp_path / "m.xml"
    m.write_bytes(FINGER.read_bytes())
    before = m.read_bytes()
    assert main(["check", str(m), "--workspace", "--samples", "2", "--out", str(m)]) == 2
    one_line_error(capsys, "--out", "input file")
    assert m.read_bytes() == before          # was replaced by the workspace table


@pytest.mark.parametrize("via_link", [False, True])
def test_export_onto_its_own_design_file_is_refused(via_link, tmp_path, capsys):
    d = tmp_path / "d.toml"
    d.write_bytes(FIG2.read_bytes())
    out = d
    if via_link:
        out = tmp_path / "link.toml"
        out.symlink_to(d)
    assert main(["export", str(d), "--mjcf", str(out)]) == 2
    one_line_error(capsys, "--mjcf", "input file")
    assert d.read_bytes() == FIG2.read_bytes()


def test_sweep_designs_and_out_the_same_path_and_a_refused_out_leave_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv", "--designs", "s.csv"]) == 2
    one_line_error(capsys, "--designs", "same path as --out")
    assert listing(tmp_path) == []
    Path("notes.txt").write_text("mine\n")
    assert main(["sweep", "--dof", "2", "--tendons", "4", "--out", "notes.txt", "--designs", "newdir"]) == 2
    one_line_error(capsys, "--out")
    assert listing(tmp_path) == ["notes.txt"]          # the designs folder was made before --out was refused


@pytest.mark.parametrize("cmd", [
    ["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv"],
    ["patterns", "--dof", "2", "--tendons", "5", "--criterion", "exact"],
])
@pytest.mark.parametrize("address", ["not a url", "\u00e9\u00e9://::::", "tcp://host-without-port"])
def test_a_scheduler_address_that_is_not_one_is_refused_before_anything(cmd, address, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(cmd + ["--scheduler", address]) == 2     # Dask's ValueError was an internal error
    one_line_error(capsys, "--scheduler", "tcp://127.0.0.1:8786")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("argv", [
    ["export", str(FIG2), "--mjcf", "a\nb.xml"],
    ["solve", "--dof", "2", "--tendons", "5", "--quiet", "-o", "x\x1b[31m.toml"],
    ["sweep", "--dof", "2", "--tendons", "4", "--out", "s\x01.csv"],
    ["plot", str(FIG2), "-o", "p\tq.png"],
])
def test_an_output_name_with_a_control_character_is_refused(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)              # "wrote a<newline>b.xml" was two lines, ESC sequences raw
    assert main(argv) == 2
    one_line_error(capsys, "control character")
    assert listing(tmp_path) == []


def test_an_output_name_with_unicode_letters_is_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["export", str(FIG2), "--mjcf", "ünïcødé 😀.xml"]) == 0
    assert listing(tmp_path) == ["ünïcødé 😀.xml"]


def test_a_sweep_that_fails_before_its_first_row_leaves_no_table_of_its_own(tmp_path, monkeypatch, capsys):
    import synth.distributed.engine as engine

    def no_scheduler(*a, **k):          # what an unreachable --scheduler does after its 30 s
        raise InputError("--scheduler tcp://127.0.0.1:1: cannot connect")
    monkeypatch.setattr(engine, "run_tasks", no_scheduler)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv", "--designs", "dd"]) == 2
    one_line_error(capsys, "--scheduler")
    assert listing(tmp_path) == []                     # a header-only s.csv and dd/ were left behind
    monkeypatch.undo()
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--dof", "2", "--tendons", "4", "--out", "s.csv"]) == 0
    before = Path("s.csv").read_bytes()
    monkeypatch.setattr(engine, "run_tasks", no_scheduler)
    assert main(["sweep", "--dof", "2", "--tendons", "4:5", "--out", "s.csv"]) == 2
    assert Path("s.csv").read_bytes() == before        # an existing table stays


def test_a_dot_file_figure_name_gets_a_sensible_suggestion(tmp_path, capsys):
    """'-o .png' is a hidden file name without a suffix: suggest figure.png, not .png.png."""
    from synth.cli.main import main as cli_main
    root = Path(__file__).parent.parent
    assert cli_main(["plot", str(root / "problems" / "fig2.toml"), "-o", str(tmp_path / ".png")]) == 2
    err = capsys.readouterr().err
    assert "figure.png" in err and ".png.png" not in err and not list(tmp_path.iterdir())
