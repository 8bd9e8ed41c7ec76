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

import hashlib
import hmac
import json
import os
import secrets
from collections.abc import Callable
from pathlib import Path

from synth.errors import InputError

#: Hex digits of the run key a checkpoint header holds (128 bits, :func:`new_run_key`).
RUN_KEY_HEX = 32


def new_run_key() -> str:
    """A fresh random key for a checkpoint's integrity records (stored in its header)."""
    return secrets.token_hex(RUN_KEY_HEX // 2)


def valid_run_key(key) -> bool:
    """Whether ``key`` (read from a header) is a run key of :func:`new_run_key`'s form."""
    return (isinstance(key, str) and len(key) == RUN_KEY_HEX
            and all(c in "0123456789abcdef" for c in key))


def record_digest(key: str, record: dict) -> str:
    """The integrity record of a checkpoint line: HMAC-SHA256 of its fields (all but ``digest``, as
    sorted compact JSON) under the run key of the file's header.

    It detects a record edited, truncated or copied from another run (another key) by anything that
    does not recompute it: the key sits in the same file, so it is a check against accidents and
    casual edits, not a signature against someone who reads the code. Values that can be re-derived
    are re-derived on resume besides (docs/limits.md says which are not).
    """
    body = json.dumps({k: v for k, v in record.items() if k != "digest"}, sort_keys=True, separators=(",", ":"))
    return hmac.new(key.encode("ascii"), body.encode("utf-8"), hashlib.sha256).hexdigest()


def digest_matches(key: str, record: dict) -> bool:
    """Whether ``record["digest"]`` is :func:`record_digest` of the record under ``key``."""
    got = record.get("digest")
    return isinstance(got, str) and hmac.compare_digest(got, record_digest(key, record))


def whole_number(value, low: int = 0, high: int | None = None) -> int:
    """``value`` (read from a JSON file) if it is an integer in [low, high], else ValueError.

    Strict: JSON ``true``, ``1.5``, ``1e300``, ``"12"`` and ``null`` are refused, never converted
    (``int()`` would truncate 1.5 and take ``true`` for 1)."""
    if type(value) is not int or value < low or (high is not None and value > high):
        raise ValueError(f"expected a whole number in [{low}, {'∞' if high is None else high}], got {value!r}")
    return value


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
CHECKPOINT_VERSION = 2


class ClassificationCheckpoint:
    """``--resume FILE`` of a split classification: a header, then one JSON record per finished task.

    The header names (dof, tendons, faults, criterion), the split (key bits) and a random run key;
    a file written for another problem is refused with a one-line error. A task may have several
    records, one per time slice (its new classes; ``complete`` true on the last one), numbered by
    ``slice`` and holding ``before``, the task's classes in its earlier slices, and ``digest``, the
    integrity record (:func:`record_digest`). ``records``: prefix → the task's records merged
    (classes concatenated, ``complete`` when its last slice was written); a task not complete is
    continued with its classes so far blocked (a task stopped by the time limit without a slice
    record is rerun).

    Reading checks every field's type and range, the digests and the slice sequence (a record
    edited, truncated, dropped from the middle of a task or copied from another run is a one-line
    error); the caller re-derives what can be (orbit sizes, canonical forms, fault tolerance:
    :func:`synth.distributed.classify.recheck_resumed`). That a task marked complete found all its
    classes is taken from the file.
    """

    def __init__(self, path, n: int, m: int, faults: int, criterion: str, bits: int | None):
        self.path = Path(path)
        want = {"kind": CHECKPOINT_KIND, "version": CHECKPOINT_VERSION, "dof": n, "tendons": m,
                "faults": faults, "criterion": criterion}
        existing = None
        self.key = new_run_key()
        if self.path.exists() and self.path.is_file() and self.path.stat().st_size > 0:
            with self.path.open("rb") as fh:
                first = fh.readline()
            try:
                existing = json.loads(first)
            except ValueError:       # not JSON, not UTF-8, or an integer of more than 4,300 digits
                raise InputError(f"--resume {self.path}: not a synth classification checkpoint "
                                 f"(its first line is not JSON); give a new file name") from None
            if not isinstance(existing, dict) or existing.get("kind") != CHECKPOINT_KIND:
                raise InputError(f"--resume {self.path}: not a synth classification checkpoint; give a new file name")
            if existing.get("version") != CHECKPOINT_VERSION:
                raise InputError(f"--resume {self.path}: a checkpoint of format version "
                                 f"{str(existing.get('version'))[:20]}, this synth reads version "
                                 f"{CHECKPOINT_VERSION}; give a new file name")
            theirs = tuple(existing.get(k) for k in ("dof", "tendons", "faults", "criterion"))
            ours = (n, m, faults, criterion)
            if theirs != ours or any(type(v) is bool for v in theirs):
                shown = tuple(str(v)[:20] for v in theirs)
                raise InputError(f"--resume {self.path}: the checkpoint is for --dof {shown[0]} --tendons "
                                 f"{shown[1]} --faults {shown[2]} --criterion {shown[3]}, not --dof {n} "
                                 f"--tendons {m} --faults {faults} --criterion {criterion}; give another file")
            theirs_bits = existing.get("bits")
            if type(theirs_bits) is not int or not 1 <= theirs_bits <= 10_000:
                raise InputError(f"--resume {self.path}: the header has no valid 'bits'; give a new file name")
            if bits is not None and theirs_bits != bits:
                raise InputError(f"--split-bits {bits}: the checkpoint {self.path} was split at "
                                 f"{theirs_bits} key bits; drop --split-bits or use a new file")
            bits = theirs_bits
            if not valid_run_key(existing.get("run_key")):
                raise InputError(f"--resume {self.path}: the header has no valid 'run_key' (the file was "
                                 f"edited); give a new file name")
            self.key = existing["run_key"]
        self.bits = bits
        self._want = want
        self._file = None
        self.records: dict[str, dict] = {}
        #: prefix → the checkpoint line of each of its classes (for the error messages of re-checks)
        self.lines: dict[str, list[int]] = {}
        self._existing = existing

    def open(self, bits: int, order: int | None = None) -> ClassificationCheckpoint:
        """Create the file (header with ``bits``) or read the finished records of an existing one
        (``order``: the symmetry group's, bounding the orbit sizes)."""
        header = json.dumps({**self._want, "bits": bits, "run_key": self.key})
        self.bits = bits
        self._file = AppendFile(self.path, header, "--resume", recognise=_is_kind(CHECKPOINT_KIND),
                                what="a classification checkpoint")
        for i, line in enumerate(self._file.lines[1:], start=2):
            try:
                rec = json.loads(line)
                why = self._check_record(rec, bits, order)
            except ValueError as e:          # not JSON, a huge integer, or a field of the wrong type
                why = f"not a task record ({str(e)[:80]})"
            if why:
                raise InputError(f"--resume {self.path}: line {i}: {why} (the file was edited, truncated or "
                                 f"belongs to another run); give a new file name or remove the line")
            self.lines.setdefault(rec["prefix"], []).extend([i] * len(rec["representatives"]))
            self._merge(rec)
        return self

    def _check_record(self, rec, bits: int, order: int | None) -> str | None:
        """Why ``rec`` is not a valid next record of this file (None when it is)."""
        if not isinstance(rec, dict):
            return "not a task record"
        prefix = rec.get("prefix")
        if not (isinstance(prefix, str) and len(prefix) == bits and set(prefix) <= {"0", "1"}):
            return f"'prefix' is not a string of {bits} key bits"
        if not digest_matches(self.key, rec):
            return "its integrity digest does not match its fields"
        reps, sizes = rec.get("representatives"), rec.get("orbit_sizes")
        if not (isinstance(reps, list) and all(isinstance(t, str) for t in reps)):
            return "'representatives' is not a list of sign strings"
        if not (isinstance(sizes, list) and len(sizes) == len(reps)):
            return "'orbit_sizes' is not a list as long as 'representatives'"
        for v in sizes:
            whole_number(v, 1, order)
        if not isinstance(rec.get("complete"), bool):
            return "'complete' is not true or false"
        whole_number(rec.get("solver_calls", 0))
        old = self.records.get(prefix)
        if old is not None and old["complete"]:
            return f"a record of task {prefix} after its last one"
        if whole_number(rec.get("slice")) != (0 if old is None else old["slices"]):
            return f"slice {rec.get('slice')} of task {prefix} out of sequence (a record is missing)"
        if whole_number(rec.get("before")) != (0 if old is None else len(old["representatives"])):
            return f"task {prefix}: 'before' does not match the classes of its earlier records"
        return None

    def _merge(self, rec: dict) -> None:
        old = self.records.get(rec["prefix"])
        if old is None:
            self.records[rec["prefix"]] = {**rec, "representatives": list(rec["representatives"]),
                                           "orbit_sizes": list(rec["orbit_sizes"]), "slices": 1}
            return
        old["representatives"] = old["representatives"] + list(rec["representatives"])
        old["orbit_sizes"] = old["orbit_sizes"] + list(rec["orbit_sizes"])
        old["solver_calls"] = old.get("solver_calls", 0) + rec.get("solver_calls", 0)
        old["complete"] = rec["complete"]
        old["slices"] += 1

    def add(self, record: dict) -> None:
        """Append a task's record (its slice number, classes before and digest are added here)."""
        old = self.records.get(record["prefix"])
        rec = {**record, "slice": 0 if old is None else old["slices"],
               "before": 0 if old is None else len(old["representatives"])}
        rec["digest"] = record_digest(self.key, rec)
        self._file.append(json.dumps(rec, separators=(",", ":")))
        self._merge(rec)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
