"""Solver backends of the search: SAT (python-sat, Glucose 4) and SMT (z3), one interface.

A backend is built from an :class:`synth.search.encoding.Encoding` and offers
``solve(deadline)`` (a ±1 sign vector, ``False`` when there is none, ``None`` on the deadline),
``block(x)`` (exclude that sign vector) and ``close()``. Both get the same generated constraints;
the SAT backend encodes the cardinalities with :mod:`pysat.card` (sequential counters), z3 with
its native pseudo-Boolean ``AtLeast``/``AtMost``. A new backend is a class of this shape, named
in :func:`make_backend` and :data:`BACKENDS`.
"""
from __future__ import annotations

import threading
import time

import numpy as np

from synth.problem.spec import check_choice
from synth.search.encoding import Encoding

BACKENDS = ("auto", "z3", "sat")


#: SAT solvers being used, so that Ctrl-C can interrupt one that is inside ``solve_limited``
#: (there Python's own SIGINT handling waits until the solver returns); see
#: :func:`interrupt_searches`.
_ACTIVE_SAT: set = set()
_ACTIVE_LOCK = threading.RLock()      # re-entrant: the SIGINT handler may run while it is held


#: Set by :func:`interrupt_searches`: every search call made afterwards returns ``None`` at
#: once (as on its deadline), so an interrupt that falls between two solver calls is not lost.
_STOP = threading.Event()


class _Watchdog:
    """One thread that interrupts a running SAT call at its deadline.

    A ``threading.Timer`` per solver call cost more than the calls themselves when a plain
    enumeration makes ten thousand of them (2 of 5 s at (4, 10)); here a call only registers its
    deadline. Re-created in a forked child (the thread does not survive a fork).
    """

    def __init__(self):
        self._cv = threading.Condition()
        self._items: dict[int, tuple[float, object]] = {}
        self._next = 0
        self._thread: threading.Thread | None = None

    def arm(self, deadline: float, interrupt) -> int:
        with self._cv:
            self._next += 1
            self._items[self._next] = (deadline, interrupt)
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name="synth-sat-watchdog", daemon=True)
                self._thread.start()
            self._cv.notify()
            return self._next

    def disarm(self, key: int) -> None:
        with self._cv:
            self._items.pop(key, None)

    def _run(self) -> None:
        with self._cv:
            while True:
                if not self._items:
                    self._cv.wait()
                    continue
                key, (deadline, interrupt) = min(self._items.items(), key=lambda kv: kv[1][0])
                left = deadline - time.monotonic()
                if left > 0:
                    self._cv.wait(left)
                    continue
                del self._items[key]
                interrupt()


_WATCHDOG = _Watchdog()


def _new_watchdog_after_fork() -> None:
    global _WATCHDOG
    _WATCHDOG = _Watchdog()


if hasattr(__import__("os"), "register_at_fork"):
    __import__("os").register_at_fork(after_in_child=_new_watchdog_after_fork)


def interrupt_searches() -> bool:
    """Interrupt every running SAT/SMT search (safe from another thread); True if there was one.

    The interrupted search returns what it found so far, as on a time limit, and so does every
    search started afterwards, until :func:`reset_interrupt`.
    """
    _STOP.set()
    with _ACTIVE_LOCK:
        for s in list(_ACTIVE_SAT):
            s.interrupt()
        return bool(_ACTIVE_SAT)


def reset_interrupt() -> None:
    """Searches run normally again (a command calls this before it starts)."""
    _STOP.clear()


def _pysat_leaves_sigint_alone() -> None:
    """Stop pysat from installing its own SIGINT handler around solver calls.

    Called from the main thread, pysat's ``solve_limited`` replaces the process's SIGINT handler
    by one that ``longjmp`` out of the solver. With ``expect_interrupt=True`` the solver runs
    without the GIL, and that jump skips re-acquiring it: the interpreter then hangs (or the
    signal lands on another thread and jumps onto the main thread's stack). synth handles
    Ctrl-C itself (:func:`synth.cli.main._catch_interrupts` interrupts the solver from a
    watcher thread through :func:`interrupt_searches`), so pysat is told it is never on the
    main thread, which is the only thing its check decides.
    """
    from pysat import _utils

    _utils.MainThread.check = staticmethod(lambda: False)


class SatBackend:
    name = "sat"

    def __init__(self, enc: Encoding, solver: str = "glucose4"):
        from pysat.solvers import Solver
        self.nv = len(enc.variables)
        _pysat_leaves_sigint_alone()
        self.s = Solver(name=solver)
        with _ACTIVE_LOCK:
            _ACTIVE_SAT.add(self.s)
        try:
            self._load(enc)
        except BaseException:       # Ctrl-C while loading: no solver is left for the exit to delete
            self.close()
            raise

    def _load(self, enc: Encoding) -> None:
        from pysat.card import CardEnc, EncType
        top = enc.top
        for c in enc.clauses:
            self.s.add_clause(c)
        for lits, lo, hi in enc.cards:
            if lo > len(lits) or hi < 0 or lo > hi:
                self.s.add_clause([])
                continue
            parts = ([(CardEnc.atleast, lo)] if lo > 0 else []) + ([(CardEnc.atmost, hi)] if hi < len(lits) else [])
            for make, k in parts:      # one at a time: each needs fresh auxiliary ids above ``top``
                cnf = make(lits, k, top_id=top, encoding=EncType.seqcounter)
                top = max(top, cnf.nv)
                for c in cnf.clauses:
                    self.s.add_clause(c)

    def solve(self, deadline: float | None):
        if _STOP.is_set():
            return None
        key = None
        if deadline is not None:
            if deadline - time.monotonic() <= 0:
                return None
            key = _WATCHDOG.arm(deadline, self.s.interrupt)
        # always interruptible (GIL released): Ctrl-C reaches the solver through interrupt()
        r = self.s.solve_limited(expect_interrupt=True)
        if key is not None:
            _WATCHDOG.disarm(key)       # a late interrupt() is undone by clear_interrupt() below
        self.s.clear_interrupt()
        if r is None or _STOP.is_set():
            return None
        if r is False:
            return False
        model = self.s.get_model()      # a variable in no clause yet is missing: either value is a model
        return np.array([1 if i < len(model) and model[i] > 0 else -1 for i in range(self.nv)], dtype=np.int8)

    def block(self, x: np.ndarray):
        self.s.add_clause([-(i + 1) if x[i] > 0 else (i + 1) for i in range(self.nv)])

    def block_on(self, x: np.ndarray, variables: list[int]):
        """Exclude the values x takes on ``variables`` (1-based ids that determine the rest)."""
        self.s.add_clause([-v if x[v - 1] > 0 else v for v in variables])

    def close(self):
        with _ACTIVE_LOCK:
            _ACTIVE_SAT.discard(self.s)
        self.s.delete()


def _delete_open_solvers() -> None:
    """At exit, delete the SAT solvers a Ctrl-C left open, while pysat's modules still exist.

    Left to the interpreter's final clean-up, ``Solver.__del__`` runs after its C module is torn
    down and prints a traceback ("Exception ignored in ...") after synth's own one-line message.
    """
    with _ACTIVE_LOCK:
        left = [s for s in _ACTIVE_SAT if hasattr(s, "delete") and hasattr(s, "solver")]
        _ACTIVE_SAT.clear()
    for s in left:
        try:
            s.delete()
        except Exception:       # noqa: BLE001 - exiting anyway; nothing to report
            pass


__import__("atexit").register(_delete_open_solvers)


class Z3Backend:
    name = "z3"

    def __init__(self, enc: Encoding):
        import z3
        self.z3 = z3
        self.nv = len(enc.variables)
        self.v = [None] + [z3.Bool(f"v{i}") for i in range(1, enc.top + 1)]
        lit = lambda l: self.v[l] if l > 0 else z3.Not(self.v[-l])  # noqa: E731
        self.lit = lit
        self.s = z3.Solver()
        with _ACTIVE_LOCK:
            _ACTIVE_SAT.add(self)         # interrupt() below: Ctrl-C cancels a running check()
        for c in enc.clauses:
            self.s.add(z3.Or([lit(l) for l in c]) if c else z3.BoolVal(False))
        for lits, lo, hi in enc.cards:
            zl = [lit(l) for l in lits]
            if lo > 0:
                self.s.add(z3.AtLeast(*zl, lo))
            if hi < len(lits):
                self.s.add(z3.AtMost(*zl, hi))

    def solve(self, deadline: float | None):
        z3 = self.z3
        if _STOP.is_set():
            return None
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self.s.set("timeout", max(1, int(left * 1000)))
        r = self.s.check()
        if r == z3.unsat:
            return False
        if r != z3.sat or _STOP.is_set():
            return None
        mdl = self.s.model()
        return np.array([1 if z3.is_true(mdl.eval(self.v[i + 1], model_completion=True)) else -1
                         for i in range(self.nv)], dtype=np.int8)

    def block(self, x: np.ndarray):
        z3 = self.z3
        self.s.add(z3.Or([z3.Not(self.v[i + 1]) if x[i] > 0 else self.v[i + 1] for i in range(self.nv)]))

    def interrupt(self):
        self.s.ctx.interrupt()        # Z3_interrupt: a running check() returns unknown

    def close(self):
        with _ACTIVE_LOCK:
            _ACTIVE_SAT.discard(self)


def make_backend(enc: Encoding, backend: str):
    """The solver for ``backend`` (one of BACKENDS; ``"auto"`` is the SAT backend)."""
    check_choice("backend", backend, BACKENDS)
    return Z3Backend(enc) if backend == "z3" else SatBackend(enc)
