"""Running independent tasks in-process or on Dask (``dask.distributed``), with a time limit and Ctrl-C.

One small driver serves both the split classification and the sweeps: a list
of (name, function, arguments) tasks, run

- in-process, one after the other (the default: no cluster to start);
- on a :class:`distributed.LocalCluster` of ``workers`` single-threaded
  worker processes (``processes=True``: the SAT solver and numpy hold the GIL);
- on an existing cluster, ``scheduler`` = its address (``tcp://host:8786``,
  started with ``dask scheduler`` and ``dask worker ADDRESS``).

A caller that must plan its tasks first opens the connection before planning
(:func:`open_session`) and sends every worker a warm-up call, so that the
workers build what the tasks share while the caller plans.

Results are handed to ``on_result`` as they finish (``as_completed``), so the
caller can checkpoint each one at once. Tasks must be pure functions of their
arguments: when a worker dies, the scheduler reruns its tasks elsewhere
(up to ``distributed.scheduler.allowed-failures`` times, default 3), and a
rerun gives the same result.

At the time limit nothing more is started: queued tasks are cancelled and
running ones, which got the same deadline, are given :data:`GRACE` seconds to
return what they found. Ctrl-C (KeyboardInterrupt) cancels everything and
returns what finished before.
"""
from __future__ import annotations

import re
import sys
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from synth.errors import InputError

#: Seconds the driver waits after the time limit for running tasks to return their partial results
#: (they stop at the same deadline; this covers the round trip and a solver call finishing).
GRACE = 5.0

#: Start a LocalCluster's worker processes by forking the driver (Linux only; see :func:`_local_cluster`).
FORK_WORKERS = True

#: Dask settings of the local cluster: the tasks are long CPU-bound Python calls, so the worker's
#: statistical profiler (a thread sampling the task's stack every 10 ms, contending for the GIL)
#: is off and the event loops' health checks and system monitors run less often; a worker is given
#: one task at a time (saturation 1.0), so that a continuation, submitted with a higher priority,
#: runs before tasks not started yet.
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "5s",
}

#: Seconds to wait for a LocalCluster's workers, or for an existing scheduler to answer.
CONNECT_TIMEOUT = 30.0


@dataclass(frozen=True)
class RunSummary:
    """How a run ended: tasks finished (of total), ``stopped_by`` None | "time" | "interrupt", where it ran."""

    finished: int
    total: int
    stopped_by: str | None
    where: str
    workers: int


def check_where(workers: int | None, scheduler: str | None) -> None:
    if workers is not None and scheduler:
        raise InputError("--workers and --scheduler: give one (--workers N starts a local cluster, "
                         "--scheduler ADDRESS uses a running one)")
    if workers is not None and not 1 <= workers <= 256:
        raise InputError(f"--workers: expected 1..256 worker processes, got {workers}")
    if scheduler is not None and not scheduler.strip():
        raise InputError("--scheduler: expected an address like tcp://127.0.0.1:8786")
    if scheduler is not None and not _ADDRESS.fullmatch(scheduler.strip()):
        # Dask raises a bare ValueError for these ("unknown address scheme", "missing port number")
        shown = scheduler if len(scheduler) <= 80 else scheduler[:60] + "…"
        raise InputError(f"--scheduler {shown!r}: expected an address like tcp://127.0.0.1:8786 (tcp, tls, ws, "
                         "wss or ucx://, a host name or IP address, a port)")


#: A scheduler address: optional scheme, host (name, IPv4 or [IPv6]), port.
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):\d{1,5}/?")


class Progress:
    """``name: done/total tasks, extra, seconds`` on stderr (when enabled), refreshed every second.

    A daemon thread redraws the line once a second so that the clock moves while long tasks
    run; calls update the counts (and redraw at most twice a second).
    """

    def __init__(self, on: bool, name: str):
        import threading
        self.on, self.name, self.t0, self.last = on, name, time.monotonic(), 0.0
        self.state = (0, 0, "")
        self._lock = threading.Lock()
        self._stop = threading.Event()
        if on:
            threading.Thread(target=self._tick, daemon=True).start()

    def _tick(self):
        while not self._stop.wait(1.0):
            self._draw()

    def _draw(self):
        with self._lock:
            if self._stop.is_set():
                return
            done, total, extra = self.state
            sys.stderr.write(f"\r{self.name}: {done}/{total} tasks{', ' + extra if extra else ''}, "
                             f"{time.monotonic() - self.t0:.0f} s   ")
            sys.stderr.flush()

    def __call__(self, done: int, total: int, extra: str = "", force: bool = False):
        if not self.on:
            return
        self.state = (done, total, extra)
        now = time.monotonic()
        if force or now - self.last > 0.5:
            self.last = now
            self._draw()

    def done(self):
        if self.on:
            self._draw()
            with self._lock:
                self._stop.set()
                sys.stderr.write("\n")
                sys.stderr.flush()


def run_tasks(tasks: list[tuple[str, Callable, tuple]], on_result: Callable[[str, Any], None], *,
              workers: int | None = None, scheduler: str | None = None,
              deadline_epoch: float | None = None, progress: Callable | None = None,
              cluster=None, session: Session | None = None) -> RunSummary:
    """Run ``tasks`` (name, fn, args); ``on_result(name, fn(*args))`` in the driver as each finishes.

    ``on_result`` may return more tasks (a list of (name, fn, args)), e.g. the continuation of a
    task that stopped at the end of its time slice; they are run too (not after the deadline).

    ``deadline_epoch`` (``time.time()`` seconds): start nothing after it (the tasks get it too).
    ``cluster``: a LocalCluster of ``workers`` processes started already (:func:`start_local_cluster`,
    e.g. while the caller was planning), or ``session`` a connection opened already
    (:func:`open_session`); either is closed at the end. Exceptions raised by a task propagate
    (after the cluster is closed).
    """
    check_where(workers, scheduler)
    if session is None and workers is None and not scheduler:
        return _run_here(tasks, on_result, deadline_epoch, progress)
    return _run_dask(tasks, on_result, workers, scheduler, deadline_epoch, progress, cluster, session)


def _run_here(tasks, on_result, deadline_epoch, progress) -> RunSummary:
    from collections import deque

    # _STOP is set by Ctrl-C (synth.cli): the searches return at once
    from synth.search.backends import _STOP
    done, stopped = 0, None
    queue = deque(tasks)
    try:
        while queue:
            name, fn, args = queue.popleft()
            if _STOP.is_set():
                stopped = "interrupt"
                break
            if deadline_epoch is not None and time.time() >= deadline_epoch:
                stopped = "time"
                break
            queue.extend(on_result(name, fn(*args)) or ())
            done += 1
            if progress:
                progress(done, len(tasks))
        if _STOP.is_set():
            stopped = "interrupt"
    except KeyboardInterrupt:
        stopped = "interrupt"
    return RunSummary(done, len(tasks), stopped, "in-process", 1)


def forks_local_workers() -> bool:
    """Whether a LocalCluster's worker processes are forked from this one (:data:`FORK_WORKERS`, Linux)."""
    return FORK_WORKERS and sys.platform.startswith("linux")


def start_local_cluster(workers: int):
    """A LocalCluster of ``workers`` single-threaded worker processes (close it, or pass it to :func:`run_tasks`)."""
    import logging
    check_where(workers, None)
    return _local_cluster(workers, logging.CRITICAL)


#: The warm-up (fn, args) a worker process forked from this one runs as it starts (:func:`dask_setup`);
#: set by :func:`open_session` while it starts a local cluster, inherited by the fork.
_FORK_WARM: tuple | None = None


def dask_setup(worker) -> None:
    """Dask preload hook (this module is the local cluster's ``preload``): run the session's warm-up
    in a worker process forked from the driver as soon as it starts, before it registers with the
    scheduler — so the warm-up overlaps the rest of the cluster's start instead of waiting for the
    client's pinned warm-up call (which then finds everything built). A failing warm-up is left to
    the tasks (they build the same on first use and report the error)."""
    warm = _FORK_WARM
    if warm is None:
        return
    fn, args = warm
    try:
        fn(*args)
    except Exception:  # noqa: BLE001, S110 - the first task builds the same and raises there
        pass


def _local_cluster(workers: int, log_level: int, warm: tuple | None = None):
    """A LocalCluster whose worker processes ignore SIGINT.

    Ctrl-C on a terminal signals the whole process group; the worker processes inherit an
    ignored SIGINT (Python leaves an ignored signal ignored at start-up), so only the driver
    sees it, cancels the tasks and closes the cluster, without a traceback from every worker.

    ``warm`` = (fn, args): with forked workers, each runs ``fn(*args)`` as it starts (:func:`dask_setup`).
    """
    global _FORK_WARM
    import signal
    import threading
    import warnings

    import dask
    from distributed import LocalCluster
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    # Linux: fork the worker processes from this one (they inherit the imports, tables and compiled
    # searches the caller loaded: about 1 s of start-up instead of 3–6 s for fresh interpreters);
    # a worker the nanny restarts later is spawned afresh (Dask's default)
    method = forks_local_workers()
    preload = {"preload": [__name__]} if method and warm is not None else {}
    try:
        with warnings.catch_warnings(), dask.config.set({**QUIET_CLUSTER, **(
                {"distributed.worker.multiprocessing-method": "fork"} if method else {})}):
            warnings.simplefilter("ignore")          # "port 8787 in use" and similar start-up notes
            _FORK_WARM = warm if preload else None
            return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                dashboard_address=None, silence_logs=log_level, **preload)
    finally:
        _FORK_WARM = None                    # workers forked later (a restarted one) warm up on their first task
        if main:
            signal.signal(signal.SIGINT, old)


@dataclass
class Session:
    """A Dask client (and the LocalCluster it owns, if any), opened before the tasks are known.

    ``warm``: futures of the warm-up calls submitted to every worker at connection (kept here so
    that the scheduler does not forget them before they run). :func:`run_tasks` closes it.
    """

    client: Any
    cluster: Any
    where: str
    warm: list
    #: :func:`run_tasks` starts closing it in a background thread (shutting the workers down while the
    #: caller merges the results) instead of waiting; the caller then calls :meth:`join`
    close_later: bool = False
    _closer: Any = None
    _close_error: BaseException | None = None

    def close(self) -> None:
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()

    def finish(self) -> None:
        """Close (in a background thread with ``close_later``: see :meth:`join`)."""
        if not self.close_later:
            self.close()
            return
        import threading

        def close():
            try:
                self.close()
            except BaseException as e:          # noqa: BLE001 - re-raised by join()
                self._close_error = e
        self._closer = threading.Thread(target=close, name="synth-close-cluster", daemon=True)
        self._closer.start()

    def join(self) -> None:
        """Wait until a background close (:meth:`finish`) has ended; re-raise its error."""
        if self._closer is not None:
            self._closer.join()
            self._closer = None
            if self._close_error is not None:
                e, self._close_error = self._close_error, None
                raise e


#: Bytes the first message of a Dask scheduler (its comm handshake: compression, python and pickle
#: versions, a few hundred bytes of msgpack) may have; anything longer is not a Dask handshake.
MAX_HANDSHAKE_BYTES = 1 << 16


def _connect_seconds(deadline_epoch: float | None) -> float:
    """Seconds a connection may take: :data:`CONNECT_TIMEOUT`, less when the caller's deadline is nearer
    (nine tenths of the time left less half a second: the error and the exit fit in the rest)."""
    if deadline_epoch is None:
        return CONNECT_TIMEOUT
    return max(0.0, min(CONNECT_TIMEOUT, 0.9 * (deadline_epoch - time.time()) - 0.5))


def probe_scheduler(address: str, seconds: float) -> None:
    """Check within ``seconds`` that ``address`` answers like a Dask scheduler, before Dask connects.

    A Dask server sends its comm handshake (an 8-byte frame length, then msgpack frames holding
    ``pickle-protocol``) as soon as a connection opens. Dask's own client waits for it without a
    bound, and takes another server's first bytes (an HTTP banner) for a frame length to allocate;
    so this reads at most :data:`MAX_HANDSHAKE_BYTES`, with a deadline, and raises a one-line
    :class:`InputError` for anything else (no answer, a closed connection, bytes that are not a
    handshake). Only ``tcp://`` (and scheme-less) addresses are probed; the others are bounded by
    :func:`open_session`'s overall deadline alone.
    """
    import socket
    import struct
    addr = address.strip().rstrip("/")
    scheme, _, rest = addr.rpartition("://")
    if scheme not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    end = time.monotonic() + seconds
    fix = (f"check the address, start a scheduler there with 'dask scheduler' and workers with "
           f"'dask worker {address}'")

    def left() -> float:
        t = end - time.monotonic()
        if t <= 0:
            raise TimeoutError
        return t

    def read(sock, n: int) -> bytes:
        buf = bytearray()
        while len(buf) < n:
            sock.settimeout(left())
            chunk = sock.recv(n - len(buf))
            if not chunk:
                raise ConnectionError("the connection was closed")
            buf += chunk
        return bytes(buf)

    try:
        with socket.create_connection((host, int(port)), timeout=max(left(), 1e-3)) as sock:
            (size,) = struct.unpack("<Q", read(sock, 8))
            if not 8 <= size <= MAX_HANDSHAKE_BYTES:
                raise ValueError(f"its first bytes are not a Dask message ({size:,}-byte frame)")
            body = read(sock, size)
            from distributed.protocol import loads
            from distributed.protocol.utils import unpack_frames
            frames, rest_sizes = unpack_frames(body, partial=True)
            if sum(rest_sizes) > MAX_HANDSHAKE_BYTES:
                raise ValueError("its first message is too large for a Dask handshake")
            for k in rest_sizes:
                frames.append(read(sock, k))
            msg = loads(frames)
            if not (isinstance(msg, dict) and "pickle-protocol" in msg):
                raise ValueError("its first message is not a Dask handshake")
    except TimeoutError:
        raise InputError(f"--scheduler {address}: no Dask handshake within {seconds:.3g} s (the time limit or "
                         f"{CONNECT_TIMEOUT:g} s); {fix}") from None
    except OSError as e:
        raise InputError(f"--scheduler {address}: cannot connect ({e.strerror or e}); {fix}") from None
    except Exception as e:        # noqa: BLE001 - any undecodable answer: not a Dask scheduler
        why = str(e) if isinstance(e, ValueError) and str(e).startswith("its ") else "its answer is not a Dask handshake"
        raise InputError(f"--scheduler {address}: answers, but is not a Dask scheduler ({why}); {fix}") from None


def _client_within(scheduler: str, seconds: float):
    """``distributed.Client(scheduler)`` made in a helper thread, abandoned (a one-line
    :class:`InputError`) if it is not ready within ``seconds`` plus a second."""
    import threading

    from distributed import Client
    out: dict = {}

    def connect():
        try:
            out["client"] = Client(scheduler, timeout=max(seconds, 1e-3))
        except BaseException as e:       # noqa: BLE001 - handed to the caller
            out["error"] = e

    t = threading.Thread(target=connect, name="synth-dask-connect", daemon=True)
    t.start()
    t.join(seconds + 1.0)
    if t.is_alive() or "error" in out:
        # the half-open connection is dropped with the error: Dask's "closing dangling stream"
        # warning about it would be a second line on stderr
        import logging
        logging.getLogger("distributed.comm").setLevel(logging.CRITICAL)
    if t.is_alive():
        raise InputError(f"--scheduler {scheduler}: the Dask connection did not complete within {seconds:.3g} s "
                         f"(the time limit or {CONNECT_TIMEOUT:g} s); check that a Dask scheduler runs there")
    if "error" in out:
        e = out["error"]
        if isinstance(e, TimeoutError):
            raise InputError(f"--scheduler {scheduler}: answers, but no Dask scheduler replied within "
                             f"{seconds:.3g} s (the time limit or {CONNECT_TIMEOUT:g} s); check that a Dask "
                             f"scheduler runs there") from None
        if isinstance(e, OSError):
            raise InputError(f"--scheduler {scheduler}: cannot connect ({type(e).__name__}: {e}); start one "
                             f"with 'dask scheduler' and workers with 'dask worker {scheduler}'") from None
        if isinstance(e, (KeyboardInterrupt, SystemExit)):
            raise e
        raise InputError(f"--scheduler {scheduler}: answers, but the Dask connection failed "
                         f"({type(e).__name__}: {str(e)[:120]}); check that a Dask scheduler of the same "
                         f"version runs there") from None
    return out["client"]


def open_session(workers: int | None, scheduler: str | None, warm: tuple | None = None,
                 cluster=None, deadline_epoch: float | None = None) -> Session:
    """Connect to a running scheduler, or start a LocalCluster of ``workers`` processes.

    ``warm`` = (fn, args): ``fn(*args)`` is submitted at once to every worker connected (pinned to
    it, before any task), so that the workers build what every task shares (tables, encoding,
    compiled kernels) while the caller is still planning the tasks; a task on a worker that joins
    later builds it on first use. Ctrl-C here closes what was started and propagates.
    """
    import logging

    from distributed import Client
    check_where(workers, scheduler)
    client = None
    try:
        if scheduler:
            # a handshake deadline (the probe), then an overall one (the connection in a helper thread)
            probe_scheduler(scheduler, _connect_seconds(deadline_epoch))
            client = _client_within(scheduler, _connect_seconds(deadline_epoch))
            where = f"scheduler {scheduler}"
        else:
            cluster = cluster or _local_cluster(workers, logging.CRITICAL, warm)
            client = Client(cluster, timeout=CONNECT_TIMEOUT)
            where = f"local cluster of {workers} worker process{'es' if workers != 1 else ''}"
        futures = []
        if warm is not None:
            fn, args = warm
            token = uuid.uuid4().hex[:8]
            for i, addr in enumerate(client.scheduler_info().get("workers", {})):
                futures.append(client.submit(fn, *args, key=f"synth-warm-{token}-{i}", workers=[addr],
                                             allow_other_workers=False, priority=1 << 30, pure=False))
        return Session(client, cluster, where, futures)
    except BaseException:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        raise


def _run_dask(tasks, on_result, workers, scheduler, deadline_epoch, progress, cluster=None,
              session: Session | None = None) -> RunSummary:
    from distributed import as_completed

    if session is None:
        try:
            session = open_session(workers, scheduler, cluster=cluster, deadline_epoch=deadline_epoch)
        except KeyboardInterrupt:
            return RunSummary(0, len(tasks), "interrupt", "dask", 0)
    client, where = session.client, session.where
    n_workers = len(client.scheduler_info().get("workers", {}))
    token = uuid.uuid4().hex[:8]
    done, stopped = 0, None
    futures = {}
    try:
        for i, (name, fn, args) in enumerate(tasks):
            # earlier tasks first (callers list the big ones first); unique keys per run
            fut = client.submit(fn, *args, key=f"synth-{token}-{i}", priority=len(tasks) - i, pure=False)
            futures[fut.key] = (name, fut)
        names = {fut.key: name for name, fut in futures.values()}
        left = None if deadline_epoch is None else max(deadline_epoch - time.time(), 0.001)
        pending = [fut for _, fut in futures.values()]
        handled: set = set()
        more = 0
        try:
            ac = as_completed(pending, timeout=left)
            for fut in ac:
                follow = on_result(names[fut.key], fut.result()) or ()
                handled.add(fut.key)
                done += 1
                for name, fn, args in follow:       # continuations: next to run, same order as before
                    if deadline_epoch is not None and time.time() >= deadline_epoch:
                        break
                    more += 1
                    nxt = client.submit(fn, *args, key=f"synth-{token}-c{more}", priority=len(tasks) + more,
                                        pure=False)
                    futures[nxt.key] = (name, nxt)
                    names[nxt.key] = name
                    pending.append(nxt)
                    ac.add(nxt)
                if progress:
                    progress(done, len(tasks))
        except TimeoutError:
            stopped = "time"
            unhandled = [f for f in pending if f.key not in handled]
            try:   # running tasks stop at the same deadline: collect what they found
                for fut in as_completed(unhandled, timeout=GRACE):
                    on_result(names[fut.key], fut.result())
                    done += 1
            except TimeoutError:
                pass
    except KeyboardInterrupt:
        stopped = "interrupt"
    finally:
        try:
            client.cancel([fut for _, fut in futures.values() if not fut.done()])
        except Exception:  # noqa: BLE001, S110 - best effort while shutting down
            pass
        session.finish()
    return RunSummary(done, len(tasks), stopped, where, n_workers)
