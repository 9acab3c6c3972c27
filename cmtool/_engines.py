"""Where batches of jobs run: in process, a local process pool, or a Dask cluster.

Every engine takes picklable jobs and a module-level function and yields the
results as they complete, or in input order on request. The dataset generator
and the batch diagnosis (``cmtool.monitor``) both run on these engines; neither
owns them. A Dask run takes a scheduler address or an existing
``distributed.Client`` (which it then leaves open for its owner).

A real cluster needs, on every worker, the same cmtool version as the client
(checked by :func:`check_workers`), the input and output files at the same
absolute paths (a shared file system), and a writable ``NUMBA_CACHE_DIR`` when
the installed package is read-only; ``docs/distributed.md`` shows the set-up.
"""

from __future__ import annotations

import concurrent.futures as cf
import importlib
import importlib.util
import logging
import multiprocessing
import os
import pickle
import re
import signal
import socket
import sys
import threading
import time
import weakref
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from .exceptions import InvalidParameterError

__all__ = [
    "check_workers",
    "connect_dask",
    "dask_client",
    "is_dask_client",
    "local_workers",
    "normalise_address",
    "probe_scheduler",
    "run_dask",
    "run_local",
    "run_serial",
    "start_method",
]

logger = logging.getLogger(__name__)

# How long a connection attempt may take before the scheduler counts as unreachable [s].
# A refused or unresolvable address fails at once; this bounds a silently dropped one.
CONNECT_TIMEOUT_S = 5.0
# How long to wait for a reachable scheduler to have at least one worker [s].
WORKER_WAIT_S = 10.0
_ADDRESS = re.compile(r"^(?:(?P<scheme>[a-z][a-z0-9+.-]*)://)?(?P<host>\[[^\]]+\]|[^:/\s]+)"
                      r":(?P<port>\d{1,5})/?$")


class _SerialRun:
    """Results of :func:`run_serial`, computed one by one when asked for."""

    def __init__(self, fn: Callable[[Any], Any], jobs: Sequence[Any]) -> None:
        self._fn, self._jobs = fn, jobs

    def __iter__(self) -> Iterator[Any]:
        for job in self._jobs:
            yield self._fn(job)

    def close(self) -> None:
        """Nothing to stop."""


def local_workers(requested: int | None, n_tasks: int) -> int:
    """Return the size of a local pool for ``n_tasks`` tasks.

    ``requested`` (default: the CPUs), but no more than one worker per task and
    twice the CPUs they share: a pool starts every worker at once (``--jobs
    100000`` started one process per file). The CPUs are those this process may
    run on (:func:`usable_cpus`).

    Examples
    --------
    >>> local_workers(4, 2), local_workers(3, 0)
    (2, 1)
    >>> local_workers(10**5, 10**5) == 2 * usable_cpus()
    True
    """
    cpus = usable_cpus()
    return max(1, min(requested or cpus, n_tasks, 2 * cpus))


def usable_cpus() -> int:
    """Return the number of CPUs this process may run on (at least 1).

    Not ``os.cpu_count()``, the machine's: a process confined to some of them
    (``taskset``, a batch scheduler's cpuset) started one worker per CPU of the
    machine, each with its own memory, on the few it may use.
    """
    if hasattr(os, "sched_getaffinity"):
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except OSError:
            pass
    return os.cpu_count() or 1


def run_serial(fn: Callable[[Any], Any], jobs: Sequence[Any]) -> _SerialRun:
    """Run the jobs one after the other in this process, in input order."""
    return _SerialRun(fn, jobs)


def _stderr_logging() -> tuple[int, tuple[logging.Formatter | None, ...]]:
    """Return the level of the ``cmtool`` logger and the formatters of its handlers on stderr.

    A forked worker inherits them; a spawned one starts without them (its
    warnings would go nowhere: the package's logger has only a NullHandler), so
    the initializer installs them there. Only stderr handlers are copied (the
    workers share the driver's stderr, not its files), and only formatters
    that pickle (the CLI's, which escapes control characters, does).
    """
    logger = logging.getLogger("cmtool")
    formatters = []
    for handler in logger.handlers:
        if type(handler) is logging.StreamHandler and handler.stream is sys.stderr:
            try:
                pickle.dumps(handler.formatter)
            except Exception:  # a formatter of the caller's that cannot travel: left out
                continue
            formatters.append(handler.formatter)
    return logger.level, tuple(formatters)


def _init_worker(parent: int, interval: float, modules: Sequence[str],
                 log: tuple[int, tuple[logging.Formatter | None, ...]]) -> None:
    """Worker initializer: log as the driver, import ``modules``, leave once the driver is gone.

    A driver killed with SIGKILL cannot stop its pool; without the watch an
    idle worker would wait for work forever and a busy one would finish its
    job. Importing up front keeps the start-up (numpy, scipy, numba: about a
    second) out of the first job's time. ``log`` is :func:`_stderr_logging` of
    the driver, installed where the worker has no handler of its own (spawned).
    """
    # Ctrl-C reaches every process of the terminal's group: the driver stops the pool, and a
    # worker interrupted inside the job queue's shared lock would hold it for good (the
    # other workers and the driver's shutdown then wait forever); SIGTERM, the driver's
    # way of stopping a worker, ends it without the traceback of a handler it inherited
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    level, formatters = log
    logger = logging.getLogger("cmtool")
    logger.setLevel(level)
    if not any(type(h) is logging.StreamHandler for h in logger.handlers):
        for formatter in formatters:
            handler = logging.StreamHandler(sys.stderr)
            handler.setFormatter(formatter)
            logger.addHandler(handler)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        os._exit(1)

    threading.Thread(target=watch, name="cmtool-parent-watch", daemon=True).start()
    for name in modules:
        importlib.import_module(name)


def start_method() -> str:
    """Return the start method of the local pool: ``'fork'`` when safe, else ``'spawn'``.

    A fork copies the driver with everything it has imported, so the workers
    start at once; it is safe only while the driver runs no other Python
    thread (a thread holding a lock at the fork would leave the lock held in
    the child). Otherwise, and where fork does not exist, workers are spawned:
    fresh interpreters that import cmtool (about a second each).
    """
    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return "fork"
    return "spawn"


def run_local(fn: Callable[[Any], Any], jobs: Sequence[Any], n_workers: int, *,
              preload: Sequence[str] = (), ordered: bool = False) -> _LocalRun:
    """Run the jobs on a pool of ``n_workers`` processes.

    The pool starts, and every job is submitted, before this returns, so the
    workers exist before the caller starts any thread (a progress bar). Each
    worker imports ``preload`` when it starts. Results come as they complete,
    or in input order with ``ordered``.
    """
    method = start_method()
    logger.info("local pool of %d worker(s), started by %s", n_workers, method)
    pool = cf.ProcessPoolExecutor(max_workers=n_workers,
                                  mp_context=multiprocessing.get_context(method),
                                  initializer=_init_worker,
                                  initargs=(os.getpid(), 0.2, tuple(preload),
                                            _stderr_logging()))
    try:
        futures = [pool.submit(fn, job) for job in jobs]
    except BaseException:
        _stop(pool)
        raise
    return _LocalRun(pool, futures, ordered)


def _stop(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now, the jobs they run with them.

    For a run stopped early (an interrupt, an error), whose results no one
    takes: waiting would let the queued jobs run on, possibly for minutes (a
    dataset shard), and a second interrupt would leave them running after the
    driver has gone. A file a job was writing is left as a ``.part`` file,
    which a resume removes.
    """
    # no public handle on the workers before Python 3.14; shutdown() forgets them
    workers = list((pool._processes or {}).values())
    calls = pool._call_queue
    pool.shutdown(wait=False, cancel_futures=True)
    if calls is not None:  # jobs queued for workers that are ended: not flushed at exit
        calls.cancel_join_thread()
    for worker in workers:
        worker.terminate()
    for worker in workers:
        worker.join()
    pool.shutdown(wait=True)


def _release(pool: cf.ProcessPoolExecutor, futures: list[cf.Future]) -> None:
    """Join a pool whose jobs are done, or stop one whose results are no one's."""
    if all(f.done() for f in futures):
        pool.shutdown(wait=True)
    else:
        _stop(pool)


# Finalisers of the local runs not yet released. At interpreter exit concurrent.futures
# joins every pool it knows, after letting its queued jobs run to their end (minutes of a
# batch no one reads); a run still referenced then is released first, by this hook.
_LIVE_RUNS: weakref.WeakSet[_LocalRun] = weakref.WeakSet()
_AT_EXIT_LOCK = threading.Lock()
_at_exit_registered = False


def _release_all_at_exit() -> None:
    for run in list(_LIVE_RUNS):
        run.close()


def _register_at_exit() -> None:
    global _at_exit_registered
    with _AT_EXIT_LOCK:
        if _at_exit_registered:
            return
        # threading's exit hooks run in reverse order of registration, before the atexit
        # ones (where weakref.finalize runs, too late): registered after concurrent.futures'
        # own (it registers when its process module is imported), this one runs first
        register = getattr(threading, "_register_atexit", None)
        if register is not None:
            register(_release_all_at_exit)
        _at_exit_registered = True


class _LocalRun:
    """Results of a local pool; ``close()`` stops and joins the pool.

    Nothing but this object takes the results, so the pool is released (as by
    ``close()``) once they have all been iterated, and when the object is
    dropped (garbage collected, or at interpreter exit) before: the queued jobs
    are then cancelled and the running ones ended, not left to run for no one.
    """

    def __init__(self, pool: cf.ProcessPoolExecutor, futures: list[cf.Future],
                 ordered: bool) -> None:
        self._pool, self._futures, self._ordered = pool, futures, ordered
        # the finaliser holds the pool and the futures, never the run itself
        self._finalizer = weakref.finalize(self, _release, pool, futures)
        self._finalizer.atexit = False  # the threading hook does it, in time
        _LIVE_RUNS.add(self)
        _register_at_exit()

    def __iter__(self) -> Iterator[Any]:
        done = self._futures if self._ordered else cf.as_completed(self._futures)
        for future in done:
            yield future.result()
        self.close()  # every result taken: the idle workers are of no more use

    def close(self) -> None:
        """Join the pool, or stop it if results are still to come (they are no one's)."""
        self._finalizer()  # runs once: a second close(), or the finaliser after it, is a no-op
        _LIVE_RUNS.discard(self)


def normalise_address(address: Any) -> str:
    """Return a scheduler address as ``'scheme://host:port'`` (``tcp`` by default).

    Raises
    ------
    InvalidParameterError
        If ``address`` is not of the form ``[scheme://]host:port``.
    """
    match = _ADDRESS.match(address.strip()) if isinstance(address, str) else None
    if match is None or not 0 < int(match["port"]) < 65536:
        raise InvalidParameterError(
            f"Invalid value for the 'scheduler' parameter. Allowed values are addresses "
            f"such as 'tcp://127.0.0.1:8786', but got {address!r} instead."
        )
    scheme = match["scheme"] or "tcp"
    return f"{scheme}://{match['host']}:{int(match['port'])}"


def is_dask_client(obj: Any) -> bool:
    """Whether ``obj`` is a ``distributed.Client`` (without importing distributed)."""
    return type(obj).__name__ == "Client" and hasattr(obj, "scheduler_info") \
        and hasattr(obj, "map")


_NO_DISTRIBUTED = ("The 'scheduler' option needs the dask 'distributed' package: "
                   "pip install 'cmtool[dask]'.")


def _check_distributed() -> None:
    """Raise the one-line error when distributed is not installed (without importing it)."""
    try:
        found = importlib.util.find_spec("distributed") is not None
    except ImportError:
        found = False
    if not found:
        raise InvalidParameterError(_NO_DISTRIBUTED)


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise InvalidParameterError(_NO_DISTRIBUTED) from None
    return distributed


def probe_scheduler(address: str, timeout: float = CONNECT_TIMEOUT_S) -> str:
    """Check that something listens at a scheduler address; return the address normalised.

    A plain TCP connection, without importing distributed, so that a command
    given a wrong address fails in milliseconds, before any heavy import.

    Raises
    ------
    InvalidParameterError
        A malformed address, no dask 'distributed' package, an unknown host,
        or a port that refuses or does not answer within ``timeout``.
    """
    address = normalise_address(address)
    _check_distributed()
    scheme, _, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if scheme in ("tcp", "tls"):
        try:
            socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
        except OSError as exc:
            reason = exc.strerror or str(exc) or type(exc).__name__
            raise InvalidParameterError(
                f"Cannot reach the Dask scheduler at {address!r}: {reason}."
            ) from None
    return address


def _handshake(address: str, timeout: float) -> None:
    """Open and close one Dask comm to ``address`` (raises what the handshake raises).

    Done in a thread of its own with its own event loop, so that a peer that
    is not a Dask scheduler fails here, without leaving a half-built client
    behind.
    """
    import asyncio

    from distributed.comm import connect

    async def shake() -> None:
        comm = await connect(address, timeout=timeout)
        await comm.close()

    errors: list[BaseException] = []

    def target() -> None:
        try:
            asyncio.run(asyncio.wait_for(shake(), timeout + 1.0))
        except BaseException as exc:  # reported to the caller
            errors.append(exc)

    thread = threading.Thread(target=target, name="cmtool-dask-probe", daemon=True)
    thread.start()
    thread.join(timeout + 2.0)
    if thread.is_alive():
        raise TimeoutError(f"no answer within {timeout:g} s")
    if errors:
        raise errors[0]


def connect_dask(address: str, timeout: float = CONNECT_TIMEOUT_S,
                 worker_wait: float = WORKER_WAIT_S) -> Any:
    """Return a ``distributed.Client`` of the scheduler at ``address``, or raise at once.

    Parameters
    ----------
    address : str
        ``[scheme://]host:port``; ``tcp`` when no scheme is given.
    timeout : float, optional
        Longest wait for the connection [s].
    worker_wait : float, optional
        Longest wait for the scheduler to have a worker [s].

    Raises
    ------
    InvalidParameterError
        A malformed address, a scheduler that cannot be reached within
        ``timeout`` (a refused connection fails at once), a peer that is not a
        Dask scheduler, or a scheduler without workers.
    """
    address = probe_scheduler(address, timeout)
    distributed = _import_distributed()
    try:
        _handshake(address, timeout)
    except Exception as exc:
        raise InvalidParameterError(
            f"No Dask scheduler answers at {address!r} "
            f"({type(exc).__name__}: {str(exc)[:120] or 'no detail'})."
        ) from None
    try:
        client = distributed.Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InvalidParameterError(
            f"Cannot reach the Dask scheduler at {address!r}: {exc or type(exc).__name__}."
        ) from None
    try:
        client.wait_for_workers(1, timeout=worker_wait)
    except (OSError, TimeoutError):
        client.close()
        raise InvalidParameterError(
            f"The Dask scheduler at {address!r} has no worker (waited {worker_wait:g} s); "
            "start workers with 'dask worker ADDRESS'."
        ) from None
    n_workers = len(client.scheduler_info().get("workers", {}))
    logger.info("Dask scheduler %s with %d worker(s)", address, n_workers)
    return client


def dask_client(scheduler: Any) -> tuple[Any, bool]:
    """Return ``(client, owned)`` for a scheduler address or an existing client.

    An address is connected with :func:`connect_dask` and the client is owned
    (the run closes it); an existing ``distributed.Client`` is used as it is
    and left open.
    """
    if is_dask_client(scheduler):
        return scheduler, False
    return connect_dask(scheduler), True


def _worker_version() -> str:  # pragma: no cover - runs on the workers
    import cmtool

    return cmtool.__version__


def check_workers(client: Any) -> int:
    """Check that every worker runs this cmtool version; return the number of workers.

    Raises
    ------
    InvalidParameterError
        If a worker cannot import cmtool or runs another version; the message
        names the workers and the versions.
    """
    import cmtool

    try:
        versions = client.run(_worker_version)
    except Exception as exc:  # a worker that cannot import cmtool fails to unpickle the probe
        raise InvalidParameterError(
            f"The Dask workers cannot run cmtool ({type(exc).__name__}: {exc}); install "
            f"cmtool {cmtool.__version__} in the workers' environment."
        ) from None
    wrong = {w: v for w, v in versions.items() if v != cmtool.__version__}
    if wrong:
        listed = ", ".join(f"{w} has {v}" for w, v in sorted(wrong.items()))
        raise InvalidParameterError(
            f"The Dask workers must run cmtool {cmtool.__version__} like this client: "
            f"{listed}."
        )
    return len(versions)


def _worker_pid() -> int:  # pragma: no cover - runs on the workers
    return os.getpid()


class _DaskRun:
    """Results of Dask tasks; ``close()`` cancels what is left (and closes an owned client).

    A cancelled task that is already running goes on (Dask cannot stop it): the
    process ids of the workers, taken when a run is stopped early, let the caller
    remove the temporary files those tasks write (:attr:`worker_pids`).
    """

    def __init__(self, client: Any, futures: list[Any], ordered: bool, owned: bool) -> None:
        self._client, self._futures = client, futures
        self._ordered, self._owned = ordered, owned
        self.worker_pids: set[int] = set()

    def __iter__(self) -> Iterator[Any]:
        import distributed

        if self._ordered:
            done: Any = self._futures
        else:
            done = distributed.as_completed(self._futures, loop=self._client.loop)
        for future in done:
            yield future.result()

    def close(self) -> None:
        try:
            stopped = not all(f.done() for f in self._futures)
            self._client.cancel(self._futures)
            if stopped:  # before an owned client is closed; a worker that is gone has no task
                try:
                    self.worker_pids = set(self._client.run(_worker_pid).values())
                except Exception as exc:  # the run is already stopping: say so, go on
                    logger.warning("cannot ask the Dask workers for their process ids (%s: "
                                   "%s); their temporary files stay for --resume",
                                   type(exc).__name__, exc)
        finally:
            if self._owned:
                self._client.close()


def run_dask(fn: Callable[[Any], Any], jobs: Sequence[Any], client: Any, *,
             retries: int = 0, ordered: bool = False, owned: bool = True) -> _DaskRun:
    """Run the jobs as tasks of the Dask ``client``.

    Each task is tried ``1 + retries`` times (a worker that dies or a task
    that raises is retried elsewhere). ``close()`` cancels the tasks left and,
    when ``owned``, closes the client.
    """
    try:
        futures = client.map(fn, jobs, pure=False, retries=retries or None)
    except BaseException:
        if owned:
            client.close()
        raise
    return _DaskRun(client, futures, ordered, owned)
