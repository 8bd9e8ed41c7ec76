"""A one-line progress bar on stderr (a leaf module: any stage may use it)."""
from __future__ import annotations

import sys
import time


class Progress:
    """A one-line progress bar on stderr when it is a terminal (nothing otherwise)."""

    def __init__(self, total: int, label: str, stream=None):
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.on = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.last = 0.0

    def __call__(self, k: int) -> None:
        if not self.on:
            return
        now = time.monotonic()
        if now - self.last < 0.2 and k < self.total:
            return
        self.last = now
        w = 30
        f = k / max(1, self.total)
        self.stream.write(f"\r{self.label} [{'#' * int(w * f):<{w}}] {k}/{self.total}")
        self.stream.flush()

    def done(self) -> None:
        if self.on:
            self.stream.write("\r" + " " * (len(self.label) + 50) + "\r")
            self.stream.flush()
