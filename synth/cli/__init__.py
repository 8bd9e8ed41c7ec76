"""Command-line interface: one module per command, each a thin layer over the library.

:func:`main` is the entry point. It imports nothing heavy itself and installs the Ctrl-C
handling first, so Ctrl-C during the start-up imports (numpy, scipy, the solvers) is caught
too: one line, exit 130, no traceback — also when an extension module turns the
KeyboardInterrupt into its own ImportError (numpy does).
"""
import os
import signal
import sys
import time

#: When the command line started (``--time-limit`` counts from here: synth.cli.common.command_time_limit).
STARTED = time.monotonic()


def main(argv: list[str] | None = None) -> int:
    seen: list[int] = []

    def handler(signum, frame):
        seen.append(signum)
        raise KeyboardInterrupt

    hook = sys.unraisablehook

    def unraisable(u):      # Ctrl-C inside an import's weakref callback: remembered, not printed
        if not (isinstance(u.exc_type, type) and issubclass(u.exc_type, KeyboardInterrupt)):
            hook(u)

    sys.unraisablehook = unraisable
    try:
        try:
            signal.signal(signal.SIGINT, handler)     # Ctrl-C raises (and is remembered), from here on
        except ValueError:          # not the main thread: the caller handles signals
            pass
        from synth.cli.main import main as run
        rc = run(argv)
        if seen and rc != 130:   # a Ctrl-C swallowed during the start-up (see unraisable)
            sys.stderr.write("synth: interrupted\n")
            rc = 130
    except BaseException as e:      # before the command installed its own handling (imports, parsing)
        if isinstance(e, SystemExit):
            raise
        if not (seen or isinstance(e, KeyboardInterrupt)):
            return internal_error(e)
        sys.stderr.write("synth: interrupted\n")
        rc = 130
    try:    # a Ctrl-C during the interpreter's exit ends it quietly
        signal.signal(signal.SIGINT, lambda *_: os._exit(130))
    except ValueError:
        pass
    return rc


def internal_error(e: BaseException) -> int:
    """Call while handling ``e``: one line on stderr and exit status 3 (``SYNTH_DEBUG=1``: re-raise)."""
    if os.environ.get("SYNTH_DEBUG"):
        raise
    msg = f"{type(e).__name__}: {e}".replace("\n", " ")[:300]
    sys.stderr.write(f"synth: internal error: {msg} (a bug: please report it; SYNTH_DEBUG=1 shows "
                     "the traceback)\n")
    return 3


__all__ = ["main"]
