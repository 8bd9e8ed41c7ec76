"""Command-line entry point: ``synth COMMAND ...``.

Errors a user can cause print one line ``synth: error: ...`` and exit 2. Exit statuses:
0 answer found (and verified), 1 no verified answer (e.g. ``solve`` found no design),
2 bad input, 3 internal error or out of memory (one line; ``SYNTH_DEBUG=1`` re-raises),
130 interrupted (Ctrl-C, one line).
"""
from __future__ import annotations

import argparse
import errno
import importlib
import signal
import socket
import sys
import threading
import time

from synth.errors import SynthError

#: Ctrl-C signals seen by the running command (commands may mark a partial result with it).
INTERRUPTED: list[int] = []

#: Seconds an enumeration's searches have, after the first Ctrl-C, to return (and close) before
#: the command is stopped outright, as by a second Ctrl-C; printing the partial result once
#: they have closed is not cut.
SOFT_GRACE = 10.0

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
    # enumerations (soft_interrupt) stop their searches on the first Ctrl-C and print what they
    # found; every other command stops at once
    interrupted, restore = _catch_interrupts(soft=bool(getattr(args, "soft_interrupt", False)))
    try:
        rc = int(args.func(args) or 0)
        if interrupted():       # an enumeration stopped by Ctrl-C has printed what it found
            sys.stderr.write("synth: interrupted (the result above is partial)\n")
            return 130
        return rc
    except KeyboardInterrupt:
        sys.stderr.write("synth: interrupted\n")
        return 130
    except SynthError as e:
        if interrupted():       # a backend turned Ctrl-C into its own error
            sys.stderr.write("synth: interrupted\n")
            return 130
        from synth.cli.common import flag_message

        msg = flag_message(e).replace("\n", " ")
        sys.stderr.write(f"synth: error: {msg}\n")
        return 2
    except BrokenPipeError:
        return 0
    except OSError as e:
        # a path the user gave that the system refuses (a folder without search permission,
        # a name past NAME_MAX): Path.exists() and friends raise these instead of answering
        if interrupted() or e.errno not in _PATH_ERRNOS or e.filename is None:
            if interrupted():
                sys.stderr.write("synth: interrupted\n")
                return 130
            from synth.cli import internal_error
            return internal_error(e)
        sys.stderr.write(f"synth: error: {path_error_message(e)}\n")
        return 2
    except MemoryError:
        sys.stderr.write("synth: error: out of memory; try a smaller size (see docs/limits.md)\n")
        return 3
    except Exception as e:  # the last line of defence: one line, never a traceback
        if interrupted():       # pysat raises "pysolvers.error: Caught keyboard interrupt"
            sys.stderr.write("synth: interrupted\n")
            return 130
        from synth.cli import internal_error
        return internal_error(e)
    finally:
        restore()


#: OS errors that mean "this path cannot be used" (the user's path, not synth's state).
_PATH_ERRNOS = {errno.EACCES, errno.EPERM, errno.ENAMETOOLONG, errno.ELOOP, errno.EROFS}


def path_error_message(e: OSError) -> str:
    """One line for an OS error on a user's path: the path (shortened), the reason, the fix."""
    name = str(e.filename)
    if len(name) > 80:
        name = name[:60] + f"… ({len(name):,} characters)"
    name = name.replace("\n", " ")
    if e.errno == errno.ENAMETOOLONG:
        fix = "give a shorter path (at most 255 bytes a name)"
    elif e.errno == errno.ELOOP:
        fix = "a symbolic link on the path loops; fix or remove it"
    elif e.errno == errno.EROFS:
        fix = "the file system is read-only; write somewhere else"
    else:
        fix = "check the permissions of the file and of the folders above it"
    return f"{name}: {e.strerror}; {fix}"


def _catch_interrupts(soft: bool):
    """Install the Ctrl-C handling of one command; returns (interrupted(), restore()).

    Ctrl-C raises KeyboardInterrupt as usual, and is remembered, so a solver that turns it
    into its own exception is still reported as an interruption (exit 130, one line). A SAT
    search inside ``solve_limited`` does not return to Python on a signal, so a watcher thread
    woken through :func:`signal.set_wakeup_fd` interrupts it. With ``soft`` (enumerations),
    the first Ctrl-C only stops the searches, which return what they found (printed, and
    written with ``--json``); a second one stops at once.
    """
    import _thread

    from synth.search.backends import interrupt_searches, reset_interrupt

    seen: list[int] = []
    INTERRUPTED.clear()
    reset_interrupt()

    done = threading.Event()

    def keep_stopping():
        # searches started after the Ctrl-C return at once (backends._STOP); a running one is
        # interrupted again every 20 ms in case it cleared the first interrupt. Searches still
        # open after SOFT_GRACE seconds (busy outside the solver) are stopped outright.
        t_end = time.monotonic() + SOFT_GRACE
        while not done.wait(0.02):
            if not interrupt_searches():      # every search has closed: the command prints its result
                return
            if time.monotonic() > t_end:
                _thread.interrupt_main()      # runs handler again: the second Ctrl-C raises
                return

    def handler(signum, frame):
        seen.append(signum)
        INTERRUPTED.append(signum)
        if soft and len(seen) == 1 and interrupt_searches():
            threading.Thread(target=keep_stopping, name="synth-stop", daemon=True).start()
            return
        raise KeyboardInterrupt

    try:
        old = signal.signal(signal.SIGINT, handler)
    except ValueError:          # not the main thread (e.g. called from a worker): leave it alone
        return (lambda: bool(seen)), (lambda: None)
    r, w = socket.socketpair()
    w.setblocking(False)
    old_fd = signal.set_wakeup_fd(w.fileno(), warn_on_full_buffer=False)

    def watch():
        while True:
            try:
                data = r.recv(64)
            except OSError:
                return
            if not data:
                return
            if signal.SIGINT in data:
                interrupt_searches()     # brings the main thread back to Python, where handler runs

    threading.Thread(target=watch, name="synth-sigint", daemon=True).start()

    def restore():
        done.set()
        if seen:     # a solver's deadline timer left running by the interruption would hold up the exit
            for t in threading.enumerate():
                if isinstance(t, threading.Timer):
                    t.cancel()
        signal.set_wakeup_fd(old_fd)
        signal.signal(signal.SIGINT, old)
        w.close()
        try:
            r.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        r.close()

    return (lambda: bool(seen)), restore

if __name__ == "__main__":
    sys.exit(main())
