"""Command-line interface: one module per command, each a thin layer over the library."""
from synth.cli.main import main

__all__ = ["main"]
