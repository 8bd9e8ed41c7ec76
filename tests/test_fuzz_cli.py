"""Fuzz harness: hypothesis-generated command lines, each run in a subprocess under caps.

Every run must end in one of two ways (issue 15):

* exit 0 with an answer that is re-verified here, independently of synth's own
  checks (``check --json``: the claimed fault-tolerance level by
  :func:`synth.verify.checks.verify_fault_tolerance`, an LP-free exact
  re-check; ``tensions --json``: the produced torque recomputed in Fractions);
  ``solve``/``bound`` may exit 1 when they found no verified answer;
* exit 2 with exactly one line on stderr, ``synth: error: ...``;

never a traceback, never an "internal error" (exit 3), never over the memory
cap (``RLIMIT_AS``) or the wall-clock timeout.

The default run tries a few inputs per category (``SYNTH_FUZZ_EXAMPLES``, default
3, sets how many); ``SYNTH_FUZZ_REPORT=path`` appends the counts per category
and outcome as JSON lines.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from collections import Counter
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from synth.signs.exact import to_fraction
from synth.verify.checks import verify_fault_tolerance

ROOT = Path(__file__).parent.parent
EXAMPLES = int(os.environ.get("SYNTH_FUZZ_EXAMPLES", "3"))
MEM_CAP = 3 * 1024 ** 3          # bytes of address space per run
TIMEOUT = 120                    # seconds per run (every run that can search gets --time-limit 2)
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=os.environ.get("SYNTH_FUZZ_RANDOM") is None,
                suppress_health_check=list(HealthCheck))
TRIED: Counter = Counter()


def _cap():
    resource.setrlimit(resource.RLIMIT_AS, (MEM_CAP, MEM_CAP))


def synth(*args: str, category: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.pop("SYNTH_DEBUG", None)
    try:
        r = subprocess.run([sys.executable, "-m", "synth.cli", *args], capture_output=True, text=True,
                           timeout=TIMEOUT, preexec_fn=_cap, env=env, cwd=ROOT, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"over the {TIMEOUT} s timeout: synth {' '.join(args)}")
    TRIED[(category, r.returncode)] += 1
    log = os.environ.get("SYNTH_FUZZ_LOG")
    if log:
        with open(log, "a") as f:
            f.write(json.dumps({"category": category, "exit": r.returncode, "args": list(args),
                                "stderr": r.stderr[-300:]}) + "\n")
    return r


def assert_clean(r: subprocess.CompletedProcess, ok_codes=(0, 2)) -> None:
    cmd = " ".join(map(repr, r.args[3:]))
    assert "Traceback" not in r.stderr, f"traceback for {cmd}:\n{r.stderr[-2000:]}"
    assert r.returncode in ok_codes, f"exit {r.returncode} for {cmd}:\n{r.stderr[-2000:]}"
    if r.returncode == 2:
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("synth: error: "), f"{cmd}: stderr {r.stderr!r}"


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    path = os.environ.get("SYNTH_FUZZ_REPORT")
    if path:
        with open(path, "a") as f:
            for (cat, rc), k in sorted(TRIED.items()):
                f.write(json.dumps({"category": cat, "exit": rc, "runs": k}) + "\n")


# ------------------------------------------------------------------ strategies

GOOD_ENTRY = st.one_of(st.integers(-3, 3).map(str),
                       st.sampled_from(["1.5", "-1.4", "0.1", "1/3", "-2/7", "-0", "+1", ".5", "1e-15", "-1e15",
                                        "1e15", "1e-7", "123456789", "0.3333333333333333"]))
BAD_ENTRY = st.one_of(
    st.sampled_from(["1e-16", "2e15", "1e308", "1e309", "-1e-400", "nan", "inf", "-inf", "abc", "1/0", "1e99999",
                     "0x10", "1_000", "--1", "١", "1e", "9" * 40]),
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
)
# mostly valid entries (so that many matrices get analysed and their answers re-verified)
ENTRY = st.integers(0, 19).flatmap(lambda k: GOOD_ENTRY if k else BAD_ENTRY)


@st.composite
def matrix_text(draw):
    n = draw(st.integers(1, 4))
    m = draw(st.integers(1, 7))
    rows = []
    for _ in range(n):
        k = m if draw(st.integers(0, 9)) else draw(st.integers(0, 8))      # sometimes ragged or empty
        rows.append(" ".join(draw(ENTRY) for _ in range(k)))
    return draw(st.sampled_from([";", "; ", "\n", ";;"])).join(rows)


def is_number(t: str) -> bool:
    try:
        to_fraction(t)
        return True
    except (ValueError, ZeroDivisionError, TypeError):
        return False


FLOAT_FLAG = st.one_of(st.sampled_from(["0", "1", "-1", "0.5", "1e308", "1e-308", "5e6", "1e20", "nan", "-inf",
                                        "x", "1e400", "-0", "2", "1e-15"]),
                       st.floats(allow_nan=False, allow_infinity=False).map(repr))
INT_FLAG = st.one_of(st.integers(-3, 12).map(str),
                     st.sampled_from(["99999999999999999999", "1e3", "x", "", "-0", "3.0", "１"]))


# ------------------------------------------------------------------ check and tensions: verified answers

@FUZZ
@given(matrix_text(), st.one_of(st.none(), INT_FLAG), st.one_of(st.none(), FLOAT_FLAG))
def test_fuzz_check_matrix(text, faults, tmax):
    args = ["check", f"--matrix={text}", "--json"]
    if faults is not None:
        args += ["--faults", faults]
    if tmax is not None:
        args += ["--tension-max", tmax]
    r = synth(*args, category="check --matrix")
    assert_clean(r)
    if r.returncode == 0:
        out = json.loads(r.stdout)
        B = [[to_fraction(t) for t in row.replace(",", " ").split()]
             for row in text.replace("\n", ";").split(";") if row.strip()]
        level = out["fault_tolerance"]
        v = verify_fault_tolerance(B, level)        # exact, independent of synth's hyperplane counts
        assert v.ok, (text, level, v.problems)


@FUZZ
@given(st.sampled_from(["fig2", "fig4", "paper_3dof", "single_joint", "antagonistic_2dof"]),
       st.lists(FLOAT_FLAG, min_size=1, max_size=4), st.one_of(st.none(), FLOAT_FLAG),
       st.one_of(st.none(), FLOAT_FLAG), st.one_of(st.none(), st.sampled_from(["1", "2,3", "0", "9", "1,1", "a"])),
       st.booleans())
def test_fuzz_tensions(problem, torque, tmin, tmax, broken, peak):
    path = ROOT / "problems" / f"{problem}.toml"
    args = ["tensions", str(path), f"--torque={','.join(torque)}", "--json"]
    for flag, v in (("--tension-min", tmin), ("--tension-max", tmax), ("--broken", broken)):
        if v is not None:
            args.append(f"{flag}={v}")
    if peak:
        args.append("--peak")
    r = synth(*args, category="tensions")
    assert_clean(r)
    if r.returncode == 0:
        out = json.loads(r.stdout)
        if out["feasible"]:
            from synth.problem.design import load_design

            B = load_design(path).exact()
            xi = [Fraction(x) for x in out["tensions"]]
            tau = [Fraction(float(t)) for t in out["torque"]]
            lo, hi = Fraction(out["tension_min"]), Fraction(out["tension_max"])
            br = {j - 1 for j in out["broken"]}
            for j, x in enumerate(xi):
                assert x == 0 if j in br else lo <= x <= hi
            for i, row in enumerate(B):
                terms = [b * x for b, x in zip(row, xi)]
                size = abs(tau[i]) + sum(abs(t) for t in terms)
                assert abs(sum(terms) - tau[i]) <= Fraction(1, 10**9) * size, (args, out)


# ------------------------------------------------------------------ design files with garbage

TOML_VALUE = st.one_of(
    st.integers(-5, 10).map(str), st.sampled_from(['"x"', "true", "nan", "inf", "1e400", "[]", "[[1, -1]]",
                                                    "[[1, 1], [1]]", '"1/3"', "{}", "99999999999999999999",
                                                    '"\\u001b[31m"', '"a\\u202eb"', "[[1e309, -1]]",
                                                    '[["1e999999999", -1]]']),
)


@st.composite
def design_file(draw):
    kind = draw(st.integers(0, 3))
    if kind == 0:                                   # raw bytes
        return draw(st.binary(max_size=300))
    lines = []
    if draw(st.booleans()):
        lines.append(f"name = {draw(TOML_VALUE)}")
    mat = draw(matrix_text())
    rows = [r.split() for r in mat.replace("\n", ";").split(";") if r.strip()]
    cells = [[t if is_number(t) and "/" not in t else f'"{t}"' for t in r] for r in rows]
    lines.append("structure_matrix = [" + ", ".join("[" + ", ".join(r) + "]" for r in cells) + "]")
    for key in ("faults", "dof", "tendons", "unknown_key"):
        if draw(st.integers(0, 3)) == 0:
            lines.append(f"{key} = {draw(TOML_VALUE)}")
    if draw(st.booleans()):
        lines.append("[limits]")
        for key in ("tension_min", "tension_max", "radius_min", "radius_max"):
            if draw(st.booleans()):
                lines.append(f"{key} = {draw(st.sampled_from(['0', '1', '-1', '1e308', '0.5', 'nan', '2', '1e-300']))}")
    text = "\n".join(lines) + "\n"
    data = text.encode()
    if kind == 2:
        data = b"\xef\xbb\xbf" + data                 # byte-order mark
    if kind == 3:
        cut = draw(st.integers(0, len(data)))
        data = data[:cut]                              # truncated file
    return data


@FUZZ
@given(design_file(), st.sampled_from(["check", "tensions", "plot", "export"]))
def test_fuzz_design_files(tmp_path_factory, data, command):
    d = tmp_path_factory.mktemp("fuzz")
    p = d / "design.toml"
    p.write_bytes(data)
    args = {"check": ["check", str(p), "--json"],
            "tensions": ["tensions", str(p), "--torque=0.1", "--json"],
            "plot": ["plot", str(p), "-o", str(d / "out.png"), "--kind", "vectors"],
            "export": ["export", str(p), "--mjcf", str(d / "out.xml"), "--tendon-model", "fixed"]}[command]
    r = synth(*args, category=f"{command} file")
    assert_clean(r)
    if r.returncode == 0 and command == "check":
        from synth.problem.design import load_design

        out = json.loads(r.stdout)
        assert verify_fault_tolerance(load_design(p).exact(), out["fault_tolerance"]).ok


# ------------------------------------------------------------------ sizes and flags of the searches

@FUZZ
@given(st.sampled_from(["patterns", "solve", "bound"]), INT_FLAG, INT_FLAG, st.one_of(st.none(), INT_FLAG),
       st.sampled_from([None, "paper", "exact"]), st.sampled_from(["2", "1e308", "-5", "0.5", "nan"]))
def test_fuzz_search_sizes(command, dof, tendons, faults, criterion, tl):
    args = [command, f"--dof={dof}", f"--time-limit={tl}"]
    if command != "bound":
        args.append(f"--tendons={tendons}")
    if faults is not None:
        args.append(f"--faults={faults}")
    if criterion is not None and command != "bound":
        args.append(f"--criterion={criterion}")
    if command != "solve":
        args.append("--json")
    r = synth(*args, category=f"{command} sizes")
    assert_clean(r, ok_codes=(0, 1, 2) if command in ("solve", "bound") else (0, 2))


@FUZZ
@given(st.sampled_from(["/dev/null", "/dev/zero", "/nonexistent/x", "", ".", "dir/", "link", "dangling",
                        "ok.toml", "ro.toml"]),
       st.sampled_from(["solve", "plot", "export"]))
def test_fuzz_output_paths(tmp_path_factory, target, command):
    d = tmp_path_factory.mktemp("out")
    (d / "dir").mkdir()
    (d / "real.toml").write_text("old\n")
    (d / "link").symlink_to(d / "real.toml")
    (d / "dangling").symlink_to(d / "missing")
    ro = d / "ro.toml"
    ro.write_text("old\n")
    ro.chmod(0o444)
    path = target if target.startswith("/") or target == "" else str(d / target)
    args = {"solve": ["solve", "--dof", "2", "--tendons", "5", "--time-limit", "5", "--quiet", "-o", path],
            "plot": ["plot", "problems/fig2.toml", "--kind", "vectors", "-o", path],
            "export": ["export", "problems/fig2.toml", "--tendon-model", "fixed", "--mjcf", path]}[command]
    r = synth(*args, category=f"{command} output")
    assert_clean(r, ok_codes=(0, 1, 2))
    assert (d / "real.toml").exists() and (d / "link").is_symlink()      # written through, never replaced
    if r.returncode != 0:
        assert (d / "real.toml").read_text() == "old\n"      # a failed run damages nothing
    leftovers = [q.name for q in d.iterdir() if q.name.endswith(".tmp")]
    assert not leftovers


@FUZZ
@given(st.integers(1, 3).flatmap(lambda n: st.tuples(st.just(n), st.integers(n + 1, n + 4))).flatmap(
    lambda nm: st.lists(st.lists(st.integers(-3, 3), min_size=nm[1], max_size=nm[1]), min_size=nm[0],
                        max_size=nm[0])))
def test_fuzz_check_valid_matrices(B):
    # well-formed matrices must be answered (exit 0), and the level synth claims must verify exactly
    text = "; ".join(" ".join(map(str, r)) for r in B)
    r = synth("check", f"--matrix={text}", "--json", category="check valid matrix")
    assert_clean(r, ok_codes=(0,))
    out = json.loads(r.stdout)
    v = verify_fault_tolerance(B, out["fault_tolerance"])
    assert v.ok, (text, out["fault_tolerance"], v.problems)
    assert out["controllable"] == (out["fault_tolerance"] >= 0)


# ------------------------------------------------------------------ MuJoCo models: malformed XML, wrong tags, size

FINGER = (ROOT / "problems" / "finger_3joint.xml").read_text()


@st.composite
def mujoco_xml(draw):
    kind = draw(st.sampled_from(["cut", "bytes", "tag", "attr", "bomb", "huge", "empty", "binary", "nested",
                                 "declared"]))
    if kind == "declared":                             # a small file declaring sizes MuJoCo would allocate
        big = draw(st.sampled_from(["15000", "100000", "4097", "999999999999"]))
        decl = draw(st.sampled_from([
            f'<asset><hfield name="h" nrow="{big}" ncol="{big}" size="1 1 1 1"/></asset>',
            f'<asset><texture name="t" type="2d" builtin="checker" width="{big}" height="{big}"/></asset>',
            f'<size memory="{big}G"/>',
            f'<worldbody><replicate count="{big}" offset="1 0 0"><body><geom size="0.1"/></body></replicate>'
            '</worldbody>']))
        return FINGER.replace("<worldbody>", decl + "<worldbody>", 1).encode()
    if kind == "cut":                                  # truncated anywhere
        return FINGER[:draw(st.integers(0, len(FINGER)))].encode()
    if kind == "bytes":                                # a few bytes replaced
        b = bytearray(FINGER.encode())
        for _ in range(draw(st.integers(1, 5))):
            b[draw(st.integers(0, len(b) - 1))] = draw(st.integers(0, 255))
        return bytes(b)
    if kind == "tag":                                  # a tag renamed (unknown element, or a wrong one)
        old = draw(st.sampled_from(["joint", "tendon", "spatial", "site", "body", "worldbody", "mujoco"]))
        new = draw(st.sampled_from(["jiont", "geom", "x", "body", "tendon", ""]))
        return FINGER.replace(f"<{old}", f"<{new}", draw(st.integers(1, 3))).encode()
    if kind == "attr":                                 # attribute values out of range or garbage
        v = draw(st.sampled_from(["nan", "1e309", "-1e400", "abc", "", "1 2 3 4 5 6 7", "0 0", "-inf"]))
        a = draw(st.sampled_from(["pos", "range", "axis", "size", "timestep"]))
        return FINGER.replace(f'{a}="', f'{a}="{v} ', 1).encode()
    if kind == "bomb":                                 # entity expansion
        return (b'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY a "aaaaaaaaaa">' +
                b"".join(b'<!ENTITY %c "&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;&%c;">' % ((c,) + (c - 1,) * 10)
                         for c in range(ord("b"), ord("j"))) + b']><mujoco model="&i;"/>')
    if kind == "huge":                                 # far over the size cap (a sparse file: no disk use)
        return None
    if kind == "empty":
        return b""
    if kind == "binary":
        return draw(st.binary(min_size=1, max_size=200))
    depth = draw(st.integers(100, 3000))               # deeply nested bodies
    return (b"<mujoco><worldbody>" + b"<body>" * depth + b"</body>" * depth + b"</worldbody></mujoco>")


@FUZZ
@given(mujoco_xml(), st.sampled_from([[], ["--workspace", "--samples", "16"], ["--posture", "0,0,0"]]))
def test_fuzz_check_mujoco_xml(tmp_path_factory, data, extra):
    d = tmp_path_factory.mktemp("xml")
    p = d / "model.xml"
    if data is None:
        with open(p, "wb") as f:
            f.truncate(2 * 1024 ** 3)                  # 2 GiB, sparse
    else:
        p.write_bytes(data)
    r = synth("check", str(p), "--json", "--time-limit", "5", *extra, category="check MuJoCo XML")
    assert_clean(r)
    if r.returncode == 0 and not extra:                # a model MuJoCo accepted: its claim re-verified
        out = json.loads(r.stdout)
        if "structure_matrix" in out and out.get("fault_tolerance") is not None:
            assert verify_fault_tolerance(out["structure_matrix"], out["fault_tolerance"]).ok


# ------------------------------------------------------------------ certify: garbage certificate files

CERT_VALUE = st.one_of(st.integers(-3, 10), st.sampled_from(["x", "", None, [], {}, [[1, -1]], 1e308, "1/0", True]))


@st.composite
def certificate_file(draw):
    kind = draw(st.sampled_from(["json", "bytes", "cut", "huge", "deep"]))
    if kind == "bytes":
        return draw(st.binary(max_size=300))
    if kind == "huge":
        return None
    if kind == "deep":
        k = draw(st.integers(100, 100000))
        return b"[" * k + b"]" * k
    obj = {}
    for key in draw(st.lists(st.sampled_from(["format", "dof", "tendons", "faults", "pattern", "decision",
                                              "matrix", "certificate", "class", "signs", "weights"]),
                             max_size=8, unique=True)):
        obj[key] = draw(CERT_VALUE)
    text = json.dumps(obj).encode()
    if kind == "cut":
        text = text[:draw(st.integers(0, len(text)))]
    return text


@FUZZ
@given(certificate_file(), st.booleans())
def test_fuzz_certify(tmp_path_factory, data, as_dir):
    d = tmp_path_factory.mktemp("cert")
    p = d / "class-00001.json"
    if data is None:
        with open(p, "wb") as f:
            f.truncate(2 * 1024 ** 3)
    else:
        p.write_bytes(data)
    r = synth("certify", str(d if as_dir else p), "--json", category="certify files")
    assert_clean(r, ok_codes=(1, 2))              # garbage is never certified (exit 0)


# ------------------------------------------------------------------ sweep: lists, ranges, sizes

SWEEP_LIST = st.one_of(st.sampled_from(["2", "2,3", "2:3", "3:2", "1:0", "a", "", "2,,3", "0", "-1", "2:99999999",
                                        "99999999999", "1e3", "2:4:1", " 2 , 3 "]), INT_FLAG)


@FUZZ
@given(SWEEP_LIST, SWEEP_LIST, st.sampled_from(["1", "0,1", "5", "x"]),
       st.sampled_from(["1", "0.5,1", "nan", "-1", "1e308", "0"]), st.sampled_from(["paper", "exact", "paper,exact", "x"]))
def test_fuzz_sweep(tmp_path_factory, dof, tendons, faults, rmax, criterion):
    d = tmp_path_factory.mktemp("sweep")
    out = d / "table.csv"
    r = synth("sweep", f"--dof={dof}", f"--tendons={tendons}", f"--faults={faults}", f"--radius-max={rmax}",
              f"--criterion={criterion}", "--case-time-limit", "2", "--time-limit", "20", "--out", str(out),
              "--designs", str(d / "designs"), "--json", category="sweep flags")
    assert_clean(r, ok_codes=(0, 1, 2))
    if r.returncode == 2:
        return
    import csv

    from synth.problem.design import load_design
    rows = list(csv.DictReader(out.open())) if out.exists() else []
    for row in rows:                               # every solved row: its design re-verified here
        if row["status"] == "solved":
            assert row["design"], row                 # the design file the row names
            B = load_design(row["design"]).exact()
            assert verify_fault_tolerance(B, int(row["fault_tolerance"])).ok
            assert int(row["fault_tolerance"]) >= int(row["faults"])


# ------------------------------------------------------------------ files synth wrote itself, edited

_WRITTEN: dict = {}


def _written(kind: str) -> dict[str, str]:
    """A classification checkpoint, a count checkpoint (and its parents) or a sweep table (and its
    design) of a small problem, written once per session: file name → text."""
    if kind not in _WRITTEN:
        import tempfile
        d = Path(tempfile.mkdtemp(prefix=f"synth-fuzz-{kind}-"))
        if kind == "classification":
            from synth.distributed.classify import classify
            classify(3, 7, 1, resume=str(d / "ck.jsonl"), slice_seconds=0.0)
        elif kind == "count":
            from synth.distributed.extension_count import count_by_extension
            count_by_extension(3, 7, 1, resume=str(d / "ck.jsonl"))
        else:
            from synth.cli.main import main
            import contextlib
            import io
            with contextlib.redirect_stdout(io.StringIO()):
                assert main(["sweep", "--dof", "2", "--tendons", "5", "--out", str(d / "t.csv"),
                             "--designs", str(d / "designs")]) == 0
        _WRITTEN[kind] = {str(p.relative_to(d)): p.read_text() for p in sorted(d.rglob("*")) if p.is_file()}
    return _WRITTEN[kind]


HOSTILE = st.sampled_from(["1e300", "abc", True, False, 1.5, -1, 0, 10 ** 40, None, [], {}, "", 1e300,
                           "+++", [1.5], ["1e300"], 5040000])


@st.composite
def edited_lines(draw, lines: list[str]):
    """``lines`` of a file synth wrote, with one hostile edit."""
    lines = list(lines)
    how = draw(st.sampled_from(["field", "cut", "bytes", "drop", "dup", "swap"]))
    i = draw(st.integers(0, len(lines) - 1))
    if how == "field" and lines[i].startswith("{"):
        rec = json.loads(lines[i])
        key = draw(st.sampled_from(sorted(rec)))
        rec[key] = draw(HOSTILE)
        lines[i] = json.dumps(rec)
    elif how == "cut":
        text = "\n".join(lines) + "\n"
        return text[:draw(st.integers(0, len(text)))]
    elif how == "bytes" and lines[i]:
        b = list(lines[i])
        for _ in range(draw(st.integers(1, 3))):
            b[draw(st.integers(0, len(b) - 1))] = draw(st.sampled_from(list("0123456789+-,:.\"e")))
        lines[i] = "".join(b)
    elif how == "drop" and len(lines) > 1:
        del lines[i]
    elif how == "dup":
        lines.insert(i, lines[i])
    elif how == "swap" and len(lines) > 2:
        j = draw(st.integers(1, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines) + "\n"


@FUZZ
@given(st.data(), st.sampled_from(["classification", "count"]))
def test_fuzz_resume_files(tmp_path_factory, data, kind):
    """An edited checkpoint is refused in one line, or (a torn last line dropped, a task record
    removed) resumed to exactly the fresh totals: never a wrong total, never exit 3."""
    files = _written(kind)
    d = tmp_path_factory.mktemp("resume")
    for name, text in files.items():
        (d / name).write_text(text)
    (d / "ck.jsonl").write_text(data.draw(edited_lines(files["ck.jsonl"].splitlines())))
    args = ["patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact", "--resume", str(d / "ck.jsonl"),
            "--json", "--time-limit", "60"] + (["--count-only"] if kind == "count" else [])
    r = synth(*args, category=f"resume {kind}")
    assert_clean(r)
    if r.returncode == 0:
        out = json.loads(r.stdout)
        assert (out["count"], out["classes"], out["complete"]) == (241920, 30, True), out


SWEEP_HOSTILE = st.sampled_from(["abc", "1e400", "nan", "-1", "1.5", "", "solved", "true", "false", "2", "0",
                                 "9" * 50, "/dev/zero", "designs/none.toml"])


@FUZZ
@given(st.data())
def test_fuzz_sweep_table_read_back(tmp_path_factory, data):
    """An edited sweep table: a one-line error, or rows whose 'checked yes' is true of the design."""
    import csv
    files = _written("sweep")
    d = tmp_path_factory.mktemp("sweepback")
    for name, text in files.items():
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        (d / name).write_text(text)
    rows = list(csv.DictReader(io_text(files["t.csv"])))
    for r in rows:
        if r["design"]:
            r["design"] = str(d / "designs" / Path(r["design"]).name)
    r0 = rows[0]
    cell = data.draw(st.sampled_from(["status", "verified", "rechecked", "fault_tolerance", "capacity_radius",
                                      "fault_tolerant_capacity", "minor_margin", "seconds", "design"]))
    r0[cell] = data.draw(SWEEP_HOSTILE)
    with (d / "t.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    r = synth("sweep", "--dof", "2", "--tendons", "5", "--out", str(d / "t.csv"), "--json", "--time-limit", "60",
              category="sweep read back")
    assert_clean(r, ok_codes=(0, 1, 2))
    if r.returncode in (0, 1):
        from synth.problem.design import load_design
        for row in json.loads(r.stdout)["rows"]:
            if row["status"] == "solved" and row["rechecked"] == "true":
                B = load_design(row["design"]).exact()
                assert verify_fault_tolerance(B, int(row["fault_tolerance"])).ok, row


def io_text(text: str):
    import io
    return io.StringIO(text)


# ------------------------------------------------------------------ MuJoCo models at the edge of their precision

COEF = st.one_of(st.integers(-3, 3).map(str),
                 st.tuples(st.integers(-3, 3), st.integers(-9, 9), st.sampled_from([1e-13, 1e-12, 1e-10]))
                 .map(lambda t: repr(t[0] + t[1] * t[2])),
                 st.sampled_from(["0.3", "-0.2", "1.0000000000051", "3.0000000000154"]))


@st.composite
def edge_model(draw):
    """Two hinges, 3–5 fixed tendons with coefficients near degenerate, 1–2 motors per tendon."""
    k = draw(st.integers(3, 5))
    ten, act, gears = [], [], []
    near = draw(st.sampled_from([None, 0.0, 1e-13, 3e-12, 1e-9]))   # tendon 1 nearly antiparallel to 0
    first = None
    for t in range(k):
        a, b = draw(COEF), draw(COEF)
        if t == 0:
            first = (a, b)
        if t == 1 and near is not None:
            a = repr(-float(first[0]) * (1 + near))
            b = repr(-float(first[1]) * (1 + draw(st.sampled_from([0.0, near, -near]))))
        ten.append(f'<fixed name="t{t}"><joint joint="a" coef="{a}"/><joint joint="b" coef="{b}"/></fixed>')
        for e in range(draw(st.integers(1, 2))):
            g = draw(st.sampled_from(["-1", "-2", "-0.7", "-1e-9"]))
            act.append(f'<motor name="m{t}_{e}" tendon="t{t}" gear="{g}" ctrlrange="0 1"/>')
            gears.append((t, g))
    xml = ('<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 1 0"/><geom size=".1"/>'
           '<body pos=".3 0 0"><joint name="b" type="hinge" axis="0 1 0"/><geom size=".1"/></body></body>'
           f'</worldbody><tendon>{"".join(ten)}</tendon><actuator>{"".join(act)}</actuator></mujoco>')
    bad = draw(st.sampled_from([None] * 8 + ["nan", "1/3", "1e-300", "inf"]))     # now and then a broken one
    if bad is not None:
        i = xml.index('coef="') + 6
        xml = xml[:i] + bad + xml[xml.index('"', i):]
    return xml


EDGE_ISSUE = ('<mujoco><worldbody><body><joint name="a" type="hinge" axis="0 1 0"/><geom size=".1"/><body pos=".3 0 0">'
              '<joint name="b" type="hinge" axis="0 1 0"/><geom size=".1"/></body></body></worldbody><tendon>'
              '<fixed name="t0"><joint joint="a" coef="-1"/><joint joint="b" coef="-3"/></fixed>'
              '<fixed name="t1"><joint joint="a" coef="1.0000000000051"/><joint joint="b" coef="3.0000000000154"/>'
              '</fixed><fixed name="t2"><joint joint="a" coef="-1"/><joint joint="b" coef="1"/></fixed></tendon>'
              '<actuator><motor tendon="t0" gear="-1" ctrlrange="0 1"/><motor tendon="t1" gear="-1" ctrlrange="0 1"/>'
              '<motor tendon="t2" gear="-1" ctrlrange="0 1"/></actuator></mujoco>')


@FUZZ
@given(edge_model(), st.sampled_from([[], ["--fail-unit", "actuator"], ["--precision", "0"],
                                      ["--precision", "1e-11"], ["--joints", '"a",b']]))
@example(EDGE_ISSUE, [])                       # undecided: exit 1
@example(EDGE_ISSUE, ["--precision", "0"])     # decided by the float64: not controllable
def test_fuzz_check_models_at_their_precision(tmp_path_factory, xml, extra):
    """exit 0 with status exact: the level holds for MuJoCo's values and at a corner of the precision box
    (independent exact verifier); status short: for the values read; exit 1 only for an undecided model."""
    d = tmp_path_factory.mktemp("edge")
    p = d / "edge.xml"
    p.write_text(xml)
    r = synth("check", str(p), "--json", *extra, category="check MuJoCo precision")
    assert_clean(r, ok_codes=(0, 1, 2))
    if r.returncode == 2:
        return
    out = json.loads(r.stdout)
    assert (r.returncode == 1) == (out["status"] == "undecided")
    lo, hi = out["precision"]["level_range"]
    assert lo <= out["precision"]["level_as_read"] <= hi
    # the values read are within the precision of their printed decimals, except at precision 0: the float64
    exact = Fraction if "0" in extra else to_fraction
    B = [[exact(x) for x in row] for row in out["structure_matrix"]]
    level = out["fault_tolerance"]
    if out["status"] == "short":
        assert verify_fault_tolerance(B, level).ok
    if out["status"] == "exact":
        assert lo == hi == level and verify_fault_tolerance(B, level).ok
        rel = Fraction(out["precision"]["relative_precision"])
        cols = list(zip(*B))
        tol = [rel * max(abs(x) for x in c) * Fraction(99, 100) for c in cols]
        for sgn in (1, -1):                      # two corners of the box: every nonzero entry moved
            C = [[x + sgn * (-1) ** (i + j) * tol[j] if x else x for j, x in enumerate(row)]
                 for i, row in enumerate(B)]
            assert verify_fault_tolerance(C, level).ok


# ------------------------------------------------------------------ export: the model read back before it is written

WIDE_ENTRY = st.one_of(st.just("0"), st.integers(-3, 3).map(str),
                       st.tuples(st.sampled_from(["", "-"]), st.integers(1, 9), st.integers(-14, 14)).map(
                           lambda t: f"{t[0]}{t[1]}e{t[2]}"))


def _independent_moments(xml_path):
    """B as MuJoCo gives it (actuator_moment at qpos0), decoded here without synth's reader."""
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_path(str(xml_path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nu, m.nv))
    vals = np.asarray(d.actuator_moment).ravel()
    for a in range(m.nu):
        k, adr = int(d.moment_rownnz[a]), int(d.moment_rowadr[a])
        M[a, d.moment_colind[adr:adr + k]] = vals[adr:adr + k]
    return M.T


@FUZZ
@given(st.integers(1, 3).flatmap(lambda n: st.tuples(st.just(n), st.integers(n + 1, n + 3))).flatmap(
    lambda nm: st.lists(st.lists(WIDE_ENTRY, min_size=nm[1], max_size=nm[1]), min_size=nm[0], max_size=nm[0])),
    st.sampled_from(["pulley", "fixed"]))
def test_fuzz_export_reads_back_or_refuses(tmp_path_factory, rows, model):
    """exit 0: MuJoCo's own moment arms are B (1e-8 relative, zeros exact) with B's exact level; exit 2:
    one line, the old file untouched, and (for a read-back refusal) the raw export indeed differs."""
    pytest.importorskip("mujoco")
    from synth.report.mjcf import to_mjcf
    from synth.signs.chirotope import fault_tolerance_from_signs
    from synth.signs.minors import compute_minors

    def level(M):
        Mq = [[Fraction(x) for x in r] for r in M]
        return fault_tolerance_from_signs(compute_minors(Mq).signs, len(Mq), len(Mq[0]))

    d = tmp_path_factory.mktemp("export")
    out = d / "out.xml"
    out.write_text("old\n")
    text = "; ".join(" ".join(r) for r in rows)
    r = synth("export", f"--matrix={text}", "--mjcf", str(out), "--tendon-model", model, category="export read back")
    assert_clean(r)
    Bx = [[to_fraction(x) for x in row] for row in rows]             # the design, exactly
    B = [[float(x) for x in row] for row in Bx]
    if r.returncode == 2:
        assert out.read_text() == "old\n"
        if "reads back" in r.stderr or "minor sign" in r.stderr:
            raw = d / "raw.xml"
            raw.write_text(to_mjcf([[to_fraction(x) for x in row] for row in rows], tendon_model=model))
            got = _independent_moments(raw)
            close = all((b == 0 and g == 0) or (b != 0 and abs(g - b) <= 1e-8 * abs(b))
                        for gr, br in zip(got, B) for g, b in zip(gr, br))
            rounded = [[Fraction(f"{x:.12g}") for x in gr] for gr in got]     # short decimals, exactly
            from synth.models.mujoco import MOMENT_ZERO     # synth's reader: below it, rounding noise, read as 0
            below = any(0 < abs(b) <= MOMENT_ZERO * max(abs(c[j]) for c in B)
                        for br in B for j, b in enumerate(br))
            assert not close or below or level(rounded) != level(Bx), (text, model, r.stderr)
        return
    got = _independent_moments(out)
    for gr, br in zip(got, B):
        for g, b in zip(gr, br):
            assert (g == 0) if b == 0 else abs(g - b) <= 1e-8 * abs(b), (text, model, g, b)
    assert level([[Fraction(f"{x:.12g}") for x in gr] for gr in got]) == level(Bx)
