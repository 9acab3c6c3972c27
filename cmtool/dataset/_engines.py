"""Where shards are computed: in process, a local process pool, or a Dask cluster.

Every engine takes the same picklable jobs and the same module-level function
and yields results as they complete; a sample's signals depend only on its
seed, so the engine and the number of workers never change them.
"""

from __future__ import annotations

import concurrent.futures as cf
import importlib
import logging
import multiprocessing
import os
import socket
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..exceptions import InvalidParameterError

__all__ = ["connect_dask", "run_dask", "run_local", "run_serial", "start_method"]

logger = logging.getLogger(__name__)


def run_serial(fn: Callable[[Any], Any], jobs: Sequence[Any]) -> Iterator[Any]:
    """Run the jobs one after the other in this process."""
    for job in jobs:
        yield fn(job)


def _init_worker(parent: int, interval: float, modules: Sequence[str]) -> None:
    """Worker initializer: import ``modules`` now, and leave as soon as the driver is gone.

    A driver killed with SIGKILL cannot stop its pool; without the watch an
    idle worker would wait for work forever and a busy one would finish its
    shard. A shard being written is left as a hidden ``.part`` file, which the
    next ``resume`` deletes. Importing up front keeps the start-up (numpy,
    scipy, numba: about a second) out of the first job's time.
    """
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
              preload: Sequence[str] = ()) -> Iterator[Any]:
    """Run the jobs on a pool of ``n_workers`` processes; yield results as they complete.

    The pool starts, and every job is submitted, before this returns, so the
    workers exist before the caller starts any thread (a progress bar). Each
    worker imports ``preload`` when it starts.
    """
    method = start_method()
    logger.info("local pool of %d worker(s), started by %s", n_workers, method)
    pool = cf.ProcessPoolExecutor(max_workers=n_workers,
                                  mp_context=multiprocessing.get_context(method),
                                  initializer=_init_worker,
                                  initargs=(os.getpid(), 0.2, tuple(preload)))
    try:
        futures = [pool.submit(fn, job) for job in jobs]
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    return _LocalRun(pool, futures)


class _LocalRun:
    """Results of a local pool as they complete; ``close()`` stops and joins the pool."""

    def __init__(self, pool: cf.ProcessPoolExecutor, futures: list[cf.Future]) -> None:
        self._pool = pool
        self._futures = futures

    def __iter__(self) -> Iterator[Any]:
        for future in cf.as_completed(self._futures):
            yield future.result()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def connect_dask(address: str, timeout: float = 30.0) -> Any:
    """Return a ``distributed.Client`` of the scheduler at ``address``, or raise at once."""
    try:
        import distributed
    except ImportError:  # pragma: no cover - dask[distributed] is a dependency
        raise InvalidParameterError(
            "The 'scheduler' option needs the dask 'distributed' package."
        ) from None
    host, _, port = address.partition("://")[2].rpartition(":")
    if address.startswith("tcp://") and port.isdigit():
        # Fail fast on a refused connection rather than retrying for `timeout`.
        try:
            socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
        except OSError as exc:
            raise InvalidParameterError(
                f"Cannot reach the Dask scheduler at {address!r}: {exc}"
            ) from None
    try:
        client = distributed.Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InvalidParameterError(
            f"Cannot reach the Dask scheduler at {address!r}: {exc}"
        ) from None
    n_workers = len(client.scheduler_info().get("workers", {}))
    logger.info("Dask scheduler %s with %d worker(s)", address, n_workers)
    return client


def run_dask(fn: Callable[[Any], Any], jobs: Sequence[Any], client: Any) -> Iterator[Any]:
    """Run the jobs as tasks of the Dask ``client``; close the client at the end."""
    import distributed

    try:
        futures = client.map(fn, jobs, pure=False)
        try:
            for future in distributed.as_completed(futures, loop=client.loop):
                yield future.result()
        finally:
            client.cancel(futures)
    finally:
        client.close()
