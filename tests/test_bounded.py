"""Every wait has a deadline, every input the limits of a design file.

A ``--scheduler`` that answers but is not Dask (silent, an HTTP banner, a byte drip, a Dask comm
that never replies) is a one-line error, and the run ends (the subprocess's timeout is a safety
net far above the limit, not a timing assertion); ``certify`` refuses declared sizes and numbers
it would take forever to build; an MJCF model's referenced files must be regular files and its
declared sizes are guarded before MuJoCo allocates them.
"""
from __future__ import annotations

import asyncio
import os
import socket
import subprocess
import sys
import threading
import time
import zlib
from pathlib import Path

import pytest

from synth.cli.main import main

ROOT = Path(__file__).parent.parent
FINGER = ROOT / "problems" / "finger_3joint.xml"


def one_line_error(text: str, *words) -> str:
    assert "Traceback" not in text and "internal error" not in text, text
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("synth: error:"), text
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def synth(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("SYNTH_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "synth.cli", *args], capture_output=True, text=True,
                          timeout=300, env=env, cwd=ROOT, stdin=subprocess.DEVNULL)


# ---------------------------------------------------------------- servers that are not Dask

class FakeServer:
    """A TCP server on 127.0.0.1 that accepts and then: ``silent`` says nothing, ``http`` sends an
    HTTP banner, ``drip`` one zero byte every half second."""

    def __init__(self, mode: str):
        self.mode = mode
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.address = f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        self.conns: list = []
        self.stop = threading.Event()
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while not self.stop.is_set():
            try:
                c, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(c)
            if isinstance(self.mode, bytes):               # these bytes, then silence
                try:
                    c.sendall(self.mode)
                except OSError:
                    pass
            elif self.mode == "http":
                try:
                    c.sendall(b"HTTP/1.0 200 OK\r\nContent-Type: text/html\r\n\r\n<html>hello</html>")
                except OSError:
                    pass
            elif self.mode == "drip":
                threading.Thread(target=self._drip, args=(c,), daemon=True).start()

    def _drip(self, c):
        while not self.stop.is_set():
            try:
                c.sendall(b"\x00")
            except OSError:
                return
            time.sleep(0.5)

    def close(self):
        self.stop.set()
        self.sock.close()
        for c in self.conns:
            c.close()


class DaskCommThatNeverReplies:
    """A Dask comm listener (the real handshake) whose handler never answers: past the probe, only
    the overall connection deadline ends the wait."""

    def __init__(self):
        from distributed.comm import listen
        ready = threading.Event()
        box = {}

        async def handler(comm):
            await asyncio.sleep(3600)

        async def serve():
            lst = listen("tcp://127.0.0.1:0", handler)
            await lst.start()
            box["address"] = lst.contact_address
            ready.set()
            await asyncio.sleep(3600)

        threading.Thread(target=lambda: asyncio.run(serve()), daemon=True).start()
        assert ready.wait(30)
        self.address = box["address"]


@pytest.fixture(params=["silent", "http", "drip"])
def fake(request):
    s = FakeServer(request.param)
    yield s
    s.close()


def test_patterns_with_a_scheduler_that_is_not_dask_is_a_one_line_error(fake):
    r = synth("patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact", "--scheduler", fake.address,
              "--time-limit", "3")
    assert r.returncode == 2
    one_line_error(r.stderr, "--scheduler", fake.address)
    assert r.stdout == ""


def test_sweep_and_count_with_a_silent_scheduler_end_in_a_one_line_error(tmp_path):
    s = FakeServer("silent")
    try:
        out = tmp_path / "t.csv"
        r = synth("sweep", "--dof", "2", "--tendons", "5", "--out", str(out), "--scheduler", s.address,
                  "--time-limit", "3")
        assert r.returncode == 2
        one_line_error(r.stderr, "--scheduler", "handshake")
        assert not out.exists()                     # nothing written half-way
        r = synth("patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact", "--count-only",
                  "--scheduler", s.address, "--time-limit", "3")
        assert r.returncode == 2
        one_line_error(r.stderr, "--scheduler")
    finally:
        s.close()


def test_a_dask_comm_that_never_replies_is_ended_by_the_connection_deadline():
    srv = DaskCommThatNeverReplies()
    r = synth("patterns", "--dof", "3", "--tendons", "7", "--criterion", "exact", "--scheduler", srv.address,
              "--time-limit", "4")
    assert r.returncode == 2
    one_line_error(r.stderr, "--scheduler", "no Dask scheduler replied")


def test_the_probe_refuses_what_is_not_a_handshake():
    from synth.distributed.engine import probe_scheduler
    from synth.errors import InputError
    for mode, words in (("http", "not a Dask scheduler"), ("drip", "no Dask handshake"), ("silent", "no Dask")):
        s = FakeServer(mode)
        try:
            with pytest.raises(InputError, match=words):
                probe_scheduler(s.address, 1.5)
        finally:
            s.close()
    probe_scheduler("tls://127.0.0.1:1", 0.1)       # other schemes: left to the overall deadline


# ---------------------------------------------------------------- certify: sizes and numbers

def cert(tmp_path, text: str) -> Path:
    p = tmp_path / "class-00001.json"
    p.write_text(text)
    assert p.stat().st_size < 200                  # a tiny file
    return p


@pytest.mark.parametrize("text,words", [
    ('{"format":"synth-realisability-certificate","dof":100000000,"tendons":200000000,"faults":0,'
     '"realisation":"matrix","pattern":{"1":1}}', "more than 20,000 minors"),
    ('{"format":"synth-realisability-certificate","dof":1,"tendons":2,"faults":0,"realisation":"matrix",'
     '"pattern":{"1":1,"2":1},"matrix":[["1e100000000","1"]]}', "exponent"),
    ('{"format":"synth-realisability-certificate","dof":1,"tendons":2,"faults":0,"realisation":"matrix",'
     '"pattern":{"1":1,"2":1},"matrix":[["1E-100000000","1"]]}', "exponent"),
    ('{"format":"synth-realisability-certificate","dof":1,"tendons":2,"faults":0,"realisation":"matrix",'
     '"pattern":{"1":1,"2":1},"matrix":[[true,"1"]]}', "not an exact number"),
    ('{"format":"synth-realisability-certificate","dof":2,"tendons":3,"faults":5,"realisation":"matrix",'
     '"pattern":{}}', "impossible"),
])
def test_certify_refuses_huge_declared_sizes_at_once(tmp_path, capsys, text, words):
    assert main(["certify", str(cert(tmp_path, text))]) == 2
    one_line_error(capsys.readouterr().err, words)


def test_certify_number_limits_are_the_design_files():
    from synth.cli import certify
    from synth.signs import exact
    assert (certify.MAX_NUMBER_CHARS, certify.MAX_EXPONENT) == (exact.MAX_NUMBER_CHARS, exact.MAX_EXPONENT)
    from synth.cli.common import MAX_MINORS
    assert certify.MAX_CERTIFICATE_MINORS == MAX_MINORS


def test_the_early_exit_binomial_agrees_with_comb():
    from math import comb

    from synth.cli.certify import _minors_at_most
    for m in range(0, 40):
        for n in range(0, m + 2):
            c = comb(m, n)
            assert _minors_at_most(m, n, 20_000) == (c if c <= 20_000 else None), (m, n)


# ---------------------------------------------------------------- MJCF: files and declared sizes

BODY = '<worldbody><body><joint name="j"/><geom size="1"/></body></worldbody>'


def model(tmp_path, text: str, name="m.xml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def png_header(width: int, height: int) -> bytes:
    ihdr = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
    return (b"\x89PNG\r\n\x1a\n" + len(ihdr).to_bytes(4, "big") + b"IHDR" + ihdr
            + zlib.crc32(b"IHDR" + ihdr).to_bytes(4, "big"))


@pytest.mark.parametrize("xml,words", [
    (f'<mujoco><asset><hfield name="h" nrow="15000" ncol="15000" size="1 1 1 1"/></asset>{BODY}</mujoco>',
     "225,000,000 samples"),
    (f'<mujoco><asset><texture name="t" type="2d" builtin="checker" width="100000" height="100000"/></asset>'
     f'{BODY}</mujoco>', "pixels"),
    ('<mujoco><worldbody><replicate count="1000" offset="1 0 0"><replicate count="1000" offset="0 1 0">'
     '<body><joint/><geom size="0.1"/></body></replicate></replicate></worldbody></mujoco>', "copies"),
    (f'<mujoco><size memory="100G"/>{BODY}</mujoco>', "memory"),
    (f'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY a "b">]><mujoco>{BODY}</mujoco>', "DTD"),
])
def test_a_small_mjcf_declaring_huge_sizes_is_refused_before_mujoco(tmp_path, capsys, xml, words):
    p = model(tmp_path, xml)
    assert p.stat().st_size < 300
    assert main(["check", str(p)]) == 2
    one_line_error(capsys.readouterr().err, str(p), words)


def test_a_png_height_field_is_sized_from_its_header(tmp_path, capsys):
    (tmp_path / "terrain.png").write_bytes(png_header(20000, 20000) + b"\0" * 64)
    p = model(tmp_path, f'<mujoco><asset><hfield name="h" file="terrain.png" size="1 1 1 1"/></asset>{BODY}</mujoco>')
    assert main(["check", str(p)]) == 2
    one_line_error(capsys.readouterr().err, "20000 × 20000")


@pytest.mark.parametrize("kind", ["fifo", "dir", "device"])
def test_an_include_that_is_not_a_regular_file_is_refused(tmp_path, capsys, kind):
    if kind == "fifo":
        os.mkfifo(tmp_path / "part.xml")
        target = "part.xml"
    elif kind == "dir":
        (tmp_path / "part.xml").mkdir()
        target = "part.xml"
    else:
        target = "/dev/zero"
    p = model(tmp_path, f'<mujoco><include file="{target}"/>{BODY}</mujoco>')
    assert main(["check", str(p)]) == 2
    one_line_error(capsys.readouterr().err, "not a regular file")


def test_a_mesh_that_is_a_fifo_is_refused(tmp_path, capsys):
    os.mkfifo(tmp_path / "hand.stl")
    p = model(tmp_path, f'<mujoco><asset><mesh name="a" file="hand.stl"/></asset>{BODY}</mujoco>')
    assert main(["check", str(p)]) == 2
    one_line_error(capsys.readouterr().err, "FIFO")


def test_nested_includes_are_bounded(tmp_path, capsys):
    from synth.models.mjcf_limits import MAX_INCLUDE_DEPTH
    for i in range(MAX_INCLUDE_DEPTH + 2):
        (tmp_path / f"p{i}.xml").write_text(f'<mujoco><include file="p{i + 1}.xml"/></mujoco>')
    p = model(tmp_path, f'<mujoco><include file="p0.xml"/>{BODY}</mujoco>')
    assert main(["check", str(p)]) == 2
    one_line_error(capsys.readouterr().err, "nested")


def test_a_model_with_a_regular_include_and_sizes_within_the_limits_loads(tmp_path, capsys):
    """The guards refuse only what they name: the finger model split into a main file and an
    included body, with a small height field, still gives the whole model's answer."""
    text = FINGER.read_text()
    start, end = text.index("<worldbody>"), text.index("</worldbody>") + len("</worldbody>")
    (tmp_path / "body.xml").write_text("<mujoco>" + text[start:end] + "</mujoco>")
    whole = model(tmp_path, text, "whole.xml")
    split = model(tmp_path, text[:start] + '<include file="body.xml"/>'
                  + '<asset><hfield name="h" nrow="64" ncol="64" size="1 1 1 1"/></asset>' + text[end:], "split.xml")
    assert main(["check", str(whole), "--json"]) == 0
    a = capsys.readouterr().out
    assert main(["check", str(split), "--json"]) == 0
    b = capsys.readouterr().out
    import json
    ja, jb = json.loads(a), json.loads(b)
    assert ja["structure_matrix"] == jb["structure_matrix"] and ja["fault_tolerance"] == jb["fault_tolerance"]


def test_the_probe_accepts_a_dask_handshake():
    """The other side of the probe's guards: a real Dask comm's first message passes it."""
    from synth.distributed.engine import probe_scheduler
    probe_scheduler(DaskCommThatNeverReplies().address, 10.0)


def dask_message(msg) -> bytes:
    """``msg`` as a Dask comm sends it: the 8-byte length, then the frames (prelude and msgpack)."""
    import struct

    from distributed.protocol import dumps
    from distributed.protocol.utils import pack_frames
    body = pack_frames(dumps(msg))
    return struct.pack("<Q", len(body)) + body


def _probe_says(payload: bytes) -> str:
    from synth.distributed.engine import probe_scheduler
    from synth.errors import InputError
    s = FakeServer(payload)
    try:
        with pytest.raises(InputError) as e:
            probe_scheduler(s.address, 1.5)
        return str(e.value)
    finally:
        s.close()


def test_the_probe_bounds_are_exact():
    """Each bound of the probe on its failing and its passing side (what a mutant of it changes)."""
    import struct

    from synth.distributed.engine import MAX_HANDSHAKE_BYTES as MAX
    first = "its first bytes are not a Dask message"
    for size in (0, 7, MAX + 1, 10 ** 12):                       # a frame length no handshake has
        assert first in _probe_says(struct.pack("<Q", size) + b"\0" * 16), size
    for size in (8, MAX):                                        # allowed lengths, then no frames: not Dask
        said = _probe_says(struct.pack("<Q", size) + b"\0" * size)
        assert first not in said and "not a Dask scheduler" in said, size
    # frames that announce buffers: more than MAX in all is refused at once; MAX is read (then not Dask)
    big = struct.pack("<Q", 1) + struct.pack("<Q", 10 ** 6)
    assert "too large" in _probe_says(struct.pack("<Q", len(big)) + big)
    edge = struct.pack("<Q", 1) + struct.pack("<Q", MAX)
    said = _probe_says(struct.pack("<Q", len(edge)) + edge + b"\0" * MAX)
    assert "too large" not in said and "not a Dask scheduler" in said
    # a well-formed Dask message that is not a handshake
    for msg in ({"op": "hello"}, ["pickle-protocol"]):
        assert "not a Dask handshake" in _probe_says(dask_message(msg)), msg
