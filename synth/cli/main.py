"""Command-line entry point: ``synth COMMAND ...``.

Errors a user can cause print one line ``synth: error: ...`` and exit 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from synth.errors import SynthError

COMMANDS = ["check", "patterns", "bound", "solve", "tensions", "plot", "export", "certify", "sweep"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        self.exit(2, f"synth: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    from synth import __version__

    p = _Parser(prog="synth", description="Design and analyse fault-tolerant tendon-driven manipulators.")
    p.add_argument("--version", action="version", version=f"synth {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"synth.cli.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"synth.cli.{name}":
                continue
            raise
        mod.register(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except SynthError as e:
        from synth.cli.common import flag_message

        msg = flag_message(e).replace("\n", " ")
        sys.stderr.write(f"synth: error: {msg}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("synth: interrupted\n")
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
