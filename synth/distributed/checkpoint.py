"""Append-only result files: one line per finished task, each written whole and fsynced.

A line is written by a single ``os.write`` on a file opened with ``O_APPEND``
and flushed to disk with ``fsync`` before the driver goes on, so after a crash
the file holds every task reported as finished plus at most one torn last line
(no newline). Opening a file again drops a torn last line (truncating it
back to the last newline) so that later lines stay whole.

Two formats use it: the classification checkpoint (JSON lines, a header line
naming the problem, then one record per finished prefix task) and the sweep
table (CSV, a header row, then one row per finished case).
"""
from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

from synth.errors import InputError


class AppendFile:
    """An append-only text file of whole lines (created with ``header`` if it does not exist).

    An existing file is first recognised by its first line — ``recognise(first_line)``, by default
    "equals ``header``" — and refused with a one-line error, untouched, when it is not one of
    synth's (``what`` names the kind in the error). Only then is a torn last line (from a crash in
    the middle of an append) dropped.
    """

    def __init__(self, path: str | os.PathLike, header: str, flag: str,
                 recognise: Callable[[str], bool] | None = None, what: str = "a file"):
        self.path = Path(path)
        self.flag = flag
        if self.path.is_dir():
            raise InputError(f"{flag} {self.path}: is a directory; give a file name")
        if not self.path.parent.exists():
            raise InputError(f"{flag} {self.path}: the folder {self.path.parent} does not exist")
        if recognise is None:
            recognise = header.rstrip("\n").__eq__
        if self.path.exists() and self.path.stat().st_size > 0:
            data = self.path.read_bytes()
            cut = data.rfind(b"\n") + 1         # what follows the last newline: a torn last line
            try:
                text = data[:cut].decode("utf-8")
                ours = cut > 0 and recognise(text.split("\n", 1)[0])
            except (UnicodeDecodeError, ValueError):
                ours = False
            if not ours:
                raise InputError(f"{flag} {self.path}: not {what} written by synth (its first line "
                                 f"is not the header); give a new file name") from None
            if cut < len(data):                  # a torn last line from a crash: drop it
                with open(self.path, "r+b") as f:
                    f.truncate(cut)
                    f.flush()
                    os.fsync(f.fileno())
            self.lines = text.splitlines()
        else:
            self.lines = []
            self._create(header)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def _create(self, header: str) -> None:
        from synth.problem.design import atomic_write_text
        try:
            atomic_write_text(self.path, header.rstrip("\n") + "\n")
        except OSError as e:
            raise InputError(f"{self.flag} {self.path}: cannot write ({e.strerror})") from None
        self.lines = [header.rstrip("\n")]

    def append(self, line: str) -> None:
        data = (line.rstrip("\n") + "\n").encode("utf-8")
        n = os.write(self._fd, data)
        if n != len(data):                       # pragma: no cover - a full disk
            raise OSError(f"short write to {self.path}")
        os.fsync(self._fd)
        self.lines.append(line.rstrip("\n"))

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _is_kind(kind: str) -> Callable[[str], bool]:
    """``recognise`` of :class:`AppendFile` for a JSON-lines file whose header has ``"kind": kind``."""
    def recognise(first: str) -> bool:
        try:
            head = json.loads(first)
        except ValueError:
            return False
        return isinstance(head, dict) and head.get("kind") == kind
    return recognise


CHECKPOINT_KIND = "synth-classification-checkpoint"
CHECKPOINT_VERSION = 1


class ClassificationCheckpoint:
    """``--resume FILE`` of a split classification: a header, then one JSON record per finished task.

    The header names (dof, tendons, faults, criterion) and the split (key bits); a file written for
    another problem is refused with a one-line error. A task may have several records, one per time
    slice (its new classes; ``complete`` true on the last one). ``records``: prefix → the task's
    records merged (classes concatenated, ``complete`` when its last slice was written); a task not
    complete is continued with its classes so far blocked (a task stopped by the time limit without
    a slice record is rerun).
    """

    def __init__(self, path, n: int, m: int, faults: int, criterion: str, bits: int | None):
        self.path = Path(path)
        want = {"kind": CHECKPOINT_KIND, "version": CHECKPOINT_VERSION, "dof": n, "tendons": m,
                "faults": faults, "criterion": criterion}
        existing = None
        if self.path.exists() and self.path.is_file() and self.path.stat().st_size > 0:
            first = self.path.open("rb").readline()
            try:
                existing = json.loads(first)
            except ValueError:       # not JSON, not UTF-8, or an integer of more than 4,300 digits
                raise InputError(f"--resume {self.path}: not a synth classification checkpoint "
                                 f"(its first line is not JSON); give a new file name") from None
            if not isinstance(existing, dict) or existing.get("kind") != CHECKPOINT_KIND:
                raise InputError(f"--resume {self.path}: not a synth classification checkpoint; give a new file name")
            theirs = tuple(existing.get(k) for k in ("dof", "tendons", "faults", "criterion"))
            ours = (n, m, faults, criterion)
            if theirs != ours or existing.get("version") != CHECKPOINT_VERSION:
                raise InputError(f"--resume {self.path}: the checkpoint is for --dof {theirs[0]} --tendons "
                                 f"{theirs[1]} --faults {theirs[2]} --criterion {theirs[3]}, not --dof {n} "
                                 f"--tendons {m} --faults {faults} --criterion {criterion}; give another file")
            if bits is not None and existing.get("bits") != bits:
                raise InputError(f"--split-bits {bits}: the checkpoint {self.path} was split at "
                                 f"{existing.get('bits')} key bits; drop --split-bits or use a new file")
            bits = existing.get("bits")
            if not isinstance(bits, int) or bits < 1:
                raise InputError(f"--resume {self.path}: the header has no valid 'bits'; give a new file name")
        self.bits = bits
        self._want = want
        self._file = None
        self.records: dict[str, dict] = {}
        self._existing = existing

    def open(self, bits: int) -> ClassificationCheckpoint:
        """Create the file (header with ``bits``) or read the finished records of an existing one."""
        header = json.dumps({**self._want, "bits": bits})
        self.bits = bits
        self._file = AppendFile(self.path, header, "--resume", recognise=_is_kind(CHECKPOINT_KIND),
                                what="a classification checkpoint")
        for i, line in enumerate(self._file.lines[1:], start=2):
            try:
                rec = json.loads(line)
                prefix = rec["prefix"]
                reps, sizes = rec["representatives"], rec["orbit_sizes"]
                if not (isinstance(prefix, str) and len(prefix) == bits and isinstance(reps, list)
                        and isinstance(sizes, list) and len(reps) == len(sizes)
                        and isinstance(rec.get("complete"), bool)):
                    raise ValueError
                if self.records.get(prefix, {}).get("complete"):
                    raise ValueError             # nothing follows a task's last record
            except (ValueError, KeyError, TypeError):
                raise InputError(f"--resume {self.path}: line {i} is not a task record "
                                 f"(the file was edited or belongs to another program)") from None
            self._merge(rec)
        return self

    def _merge(self, rec: dict) -> None:
        old = self.records.get(rec["prefix"])
        if old is None:
            self.records[rec["prefix"]] = dict(rec)
            return
        old["representatives"] = old["representatives"] + list(rec["representatives"])
        old["orbit_sizes"] = old["orbit_sizes"] + list(rec["orbit_sizes"])
        old["solver_calls"] = int(old.get("solver_calls", 0)) + int(rec.get("solver_calls", 0))
        old["complete"] = rec["complete"]

    def add(self, record: dict) -> None:
        self._file.append(json.dumps(record, separators=(",", ":")))
        self._merge(record)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
