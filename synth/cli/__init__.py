"""Command-line interface: one module per command, each a thin layer over the library.

:func:`main` is the entry point. It imports nothing heavy itself, so Ctrl-C during the start-up
imports (numpy, scipy, the solvers) is caught too: one line, exit 130, no traceback.
"""


def main(argv: list[str] | None = None) -> int:
    import os
    import signal
    import sys

    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)   # Ctrl-C raises, from here on
    except ValueError:          # not the main thread: the caller handles signals
        pass
    try:
        from synth.cli.main import main as run
        rc = run(argv)
    except KeyboardInterrupt:   # before the command installed its own handling (imports, parsing)
        sys.stderr.write("synth: interrupted\n")
        rc = 130
    try:    # a Ctrl-C during the interpreter's exit ends it quietly
        signal.signal(signal.SIGINT, lambda *_: os._exit(130))
    except ValueError:
        pass
    return rc


__all__ = ["main"]
