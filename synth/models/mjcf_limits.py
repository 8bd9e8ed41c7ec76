"""Size and file-kind guards of an MJCF model, read from its XML before MuJoCo compiles it.

MuJoCo allocates what a model declares: a 150-byte file with a 15000 × 15000 height field takes
3.6 GB, a builtin texture of 10⁵ × 10⁵ pixels 30 GB, ``<size memory="1T">`` a terabyte arena; and it
opens whatever a ``file`` attribute names, so an ``<include>`` of a FIFO blocks forever. So
:func:`check_mjcf` walks the model's XML (its includes too) first and refuses, with a one-line
:class:`InputError` naming the element:

* a referenced file (``include``, ``mesh``, ``hfield``, ``texture``, ``skin``, ``model`` …) that
  exists but is not a regular file (a FIFO, a device, a directory), or is larger than
  :data:`synth.models.mujoco.MAX_MODEL_BYTES`; includes nested deeper than
  :data:`MAX_INCLUDE_DEPTH` or more than :data:`MAX_INCLUDES` of them;
* a height field of more than :data:`MAX_HFIELD_CELLS` samples (``nrow`` × ``ncol``, or a PNG
  file's width × height read from its header), a texture of more than :data:`MAX_TEXTURE_PIXELS`
  pixels (builtin ``width`` × ``height``, or a PNG's);
* ``replicate`` and ``composite``/``flexcomp`` counts whose product passes
  :data:`MAX_REPLICATED`, and a ``<size memory>`` above :data:`MAX_MEMORY_BYTES`;
* a DTD (``<!DOCTYPE``/``<!ENTITY``): MJCF has none, and entities can expand a small file.

What it does not guard (MuJoCo's own checks, or bounded by the file's size): mesh vertex lists,
a binary height field (its header must match its size), keyframes, the numbers of bodies and
joints written out in the file.
"""
from __future__ import annotations

import os
import re
import stat
import xml.etree.ElementTree as ET
from pathlib import Path

from synth.errors import InputError

#: Includes nested deeper than this are refused (MuJoCo refuses a cycle; a deep chain is no model).
MAX_INCLUDE_DEPTH = 20
#: Files an MJCF model may include, in all.
MAX_INCLUDES = 1000
#: Samples of one height field (nrow × ncol): 2^24 = 4096 × 4096, 64 MB of float32 in MuJoCo.
MAX_HFIELD_CELLS = 1 << 24
#: Pixels of one texture (width × height, per face of a cube): 2^25, 100 MB of RGB.
MAX_TEXTURE_PIXELS = 1 << 25
#: Copies ``replicate`` (nested counts multiply) or a ``composite``/``flexcomp`` (count product) makes.
MAX_REPLICATED = 100_000
#: ``<size memory="…">``: MuJoCo's arena for a model's data (MjData), at most 1 GiB.
MAX_MEMORY_BYTES = 1 << 30

_INT = re.compile(r"\s*[+]?\d{1,12}\s*")
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40, "P": 1 << 50, "E": 1 << 60}


def _ints(text: str | None) -> list[int] | None:
    """Whole numbers of an attribute ("15000", "10 10 1"), or None if it is not one (MuJoCo judges it)."""
    if text is None:
        return None
    parts = text.split()
    if not parts or not all(_INT.fullmatch(p) for p in parts):
        return None
    return [int(p) for p in parts]


def _product(xs: list[int]) -> int:
    out = 1
    for x in xs:
        out *= x
    return out


def _memory_bytes(text: str) -> int | None:
    m = re.fullmatch(r"\s*(\d{1,20})\s*([KMGTPE]?)\s*", text or "", re.IGNORECASE)
    if not m:
        return None
    return int(m.group(1)) * _UNITS[m.group(2).upper()]


def _png_size(path: Path) -> tuple[int, int] | None:
    """(width, height) from a PNG file's IHDR header (24 bytes read), or None if it is not a PNG."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
    except OSError:
        return None
    if len(head) < 24 or head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def _regular(path: Path, where: str, limit: int) -> bool:
    """Whether ``path`` exists; refuses (InputError) one that is not a regular file or is too large."""
    try:
        st = os.stat(path)
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode)
                else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
                else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise InputError(f"{where}: {path} is {kind}, not a regular file; a model may name only files")
    if st.st_size > limit:
        raise InputError(f"{where}: {path} has {st.st_size / 2**20:.0f} MB, more than the "
                         f"{limit // 2**20} MB a model file may have")
    return True


class _Walk:
    def __init__(self, main: Path, limit: int):
        self.main, self.limit = main, limit
        self.base = main.parent
        self.dirs: dict[str, str] = {}          # compiler meshdir / texturedir / assetdir
        self.includes = 0

    def candidates(self, name: str, here: Path, tag: str) -> list[Path]:
        p = Path(name)
        if p.is_absolute():
            return [p]
        sub = self.dirs.get("meshdir" if tag in ("mesh", "skin") else "texturedir" if tag in ("texture", "hfield")
                            else "", self.dirs.get("assetdir", ""))
        out = [self.base / sub / p, self.base / p, here.parent / p]
        return list(dict.fromkeys(out))

    def parse(self, path: Path, where: str) -> ET.Element | None:
        try:
            with open(path, "rb") as f:
                data = f.read(self.limit + 1)
        except OSError as e:
            raise InputError(f"{where}: cannot read {path} ({e.strerror})") from None
        if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
            raise InputError(f"{where}: {path} has a DTD (<!DOCTYPE or <!ENTITY); MJCF has none, remove it")
        try:
            return ET.fromstring(data)
        except (ET.ParseError, ValueError, RecursionError):
            return None                          # MuJoCo reports the XML error itself

    def walk(self, root: ET.Element, here: Path, depth: int, copies: int) -> None:
        where = str(self.main)
        for el in root.iter():
            tag = el.tag if isinstance(el.tag, str) else ""
            if tag == "compiler":
                for k in ("meshdir", "texturedir", "assetdir"):
                    if el.get(k) is not None:
                        self.dirs[k] = el.get(k)
            name = el.get("file")
            if name is not None and tag != "include":
                for c in self.candidates(name, here, tag):
                    if _regular(c, f"{where}: <{tag} file=\"{name[:60]}\">", self.limit):
                        if tag in ("hfield", "texture") and c.suffix.lower() == ".png":
                            wh = _png_size(c)
                            cap = MAX_HFIELD_CELLS if tag == "hfield" else MAX_TEXTURE_PIXELS
                            if wh and wh[0] * wh[1] > cap:
                                raise InputError(f"{where}: <{tag} file=\"{name[:60]}\"> is a {wh[0]} × {wh[1]} "
                                                 f"image, more than the {cap:,} samples a {tag} may have")
                        break
            if tag == "hfield":
                nr, nc = _ints(el.get("nrow")), _ints(el.get("ncol"))
                if nr and nc and nr[0] * nc[0] > MAX_HFIELD_CELLS:
                    raise InputError(f"{where}: <hfield nrow=\"{nr[0]}\" ncol=\"{nc[0]}\"> declares "
                                     f"{nr[0] * nc[0]:,} samples, more than the {MAX_HFIELD_CELLS:,} synth allows "
                                     f"(MuJoCo would allocate them before anything is checked)")
            elif tag == "texture":
                w, h = _ints(el.get("width")), _ints(el.get("height"))
                if w and h and w[0] * h[0] > MAX_TEXTURE_PIXELS:
                    raise InputError(f"{where}: <texture width=\"{w[0]}\" height=\"{h[0]}\"> declares "
                                     f"{w[0] * h[0]:,} pixels, more than the {MAX_TEXTURE_PIXELS:,} synth allows")
            elif tag in ("composite", "flexcomp"):
                cnt = _ints(el.get("count"))
                if cnt and _product(cnt) * copies > MAX_REPLICATED:
                    raise InputError(f"{where}: <{tag} count=\"{el.get('count')[:40]}\"> makes more than "
                                     f"{MAX_REPLICATED:,} elements")
            elif tag == "size" and el.get("memory") is not None:
                mem = _memory_bytes(el.get("memory"))
                if mem is not None and mem > MAX_MEMORY_BYTES:
                    raise InputError(f"{where}: <size memory=\"{el.get('memory')[:30]}\"> asks for more than the "
                                     f"{MAX_MEMORY_BYTES // 2**20:,} MB synth allows")
            elif tag == "include" and name is not None:
                self.include(name, here, depth, copies)
        parent = {c: q for q in root.iter() for c in q}
        for rep in root.iter("replicate"):
            total, up = 1, rep
            while up is not None:                # nested counts multiply
                if up.tag == "replicate":
                    cnt = _ints(up.get("count"))
                    total *= cnt[0] if cnt else 1
                up = parent.get(up)
            if total * copies > MAX_REPLICATED:
                raise InputError(f"{self.main}: <replicate count=\"{(rep.get('count') or '')[:30]}\"> (nested "
                                 f"counts multiply) makes more than {MAX_REPLICATED:,} copies")

    def include(self, name: str, here: Path, depth: int, copies: int) -> None:
        where = f"{self.main}: <include file=\"{name[:60]}\">"
        self.includes += 1
        if self.includes > MAX_INCLUDES:
            raise InputError(f"{self.main}: more than {MAX_INCLUDES} included files")
        if depth >= MAX_INCLUDE_DEPTH:
            raise InputError(f"{where}: includes nested more than {MAX_INCLUDE_DEPTH} deep")
        for c in self.candidates(name, here, "include"):
            if _regular(c, where, self.limit):
                sub = self.parse(c, where)
                if sub is not None:
                    self.walk(sub, c, depth + 1, copies)
                return


def check_mjcf(path: str | Path, max_bytes: int) -> None:
    """Refuse (one-line :class:`InputError`) an MJCF file whose declared sizes or referenced files
    MuJoCo must not be handed (module docstring); a file it cannot parse is left to MuJoCo's error."""
    p = Path(path)
    w = _Walk(p, max_bytes)
    root = w.parse(p, str(p))
    if root is not None:
        w.walk(root, p, 0, 1)
