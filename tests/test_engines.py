"""The engines shared by the dataset generator and the batch diagnosis (cmtool/_engines.py)."""

from __future__ import annotations

import logging
import os
import socket
import sys
import time

import pytest

from cmtool import _engines
from cmtool.exceptions import InvalidParameterError


def _square(x: int) -> int:
    time.sleep(0.05 * (3 - x))  # the first job finishes last
    return x * x


@pytest.mark.parametrize(("given", "expected"), [
    ("tcp://127.0.0.1:8786", "tcp://127.0.0.1:8786"),
    ("127.0.0.1:8786", "tcp://127.0.0.1:8786"),
    ("  scheduler.example:8786 ", "tcp://scheduler.example:8786"),
    ("tls://[::1]:9000", "tls://[::1]:9000"),
])
def test_addresses_are_normalised(given, expected):
    assert _engines.normalise_address(given) == expected


@pytest.mark.parametrize("bad", ["", "8786", "tcp://host", "tcp://host:0", "tcp://host:70000",
                                 "host:port", None, 8786])
def test_malformed_addresses_name_the_parameter(bad):
    with pytest.raises(InvalidParameterError, match="'scheduler'"):
        _engines.normalise_address(bad)


def test_a_refused_scheduler_fails_at_once():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.perf_counter()
    with pytest.raises(InvalidParameterError, match=f"Cannot reach the Dask scheduler at "
                                                    f"'tcp://127.0.0.1:{port}'"):
        _engines.connect_dask(f"127.0.0.1:{port}")
    assert time.perf_counter() - start < _engines.CONNECT_TIMEOUT_S


def test_an_unknown_host_fails_with_one_message():
    with pytest.raises(InvalidParameterError, match="Cannot reach the Dask scheduler"):
        _engines.connect_dask("tcp://no-such-host.invalid:8786")


def test_serial_results_come_in_input_order():
    run = _engines.run_serial(_square, [1, 2, 3])
    assert list(run) == [1, 4, 9]
    run.close()


def test_local_results_in_input_order_on_request():
    run = _engines.run_local(_square, [0, 1, 2], 2, ordered=True)
    try:
        assert list(run) == [0, 1, 4]
    finally:
        run.close()


def _wait_for_marker(job: tuple[int, str]) -> int:
    """Job 0 finishes only after job 1 has left its marker: completion order is 1, 0."""
    index, marker = job
    if index == 1:
        open(marker, "w").close()
        return index
    deadline = time.monotonic() + 60
    while not os.path.exists(marker) and time.monotonic() < deadline:
        time.sleep(0.01)
    return index


def test_local_results_as_they_complete(tmp_path):
    marker = str(tmp_path / "job1-done")
    run = _engines.run_local(_wait_for_marker, [(0, marker), (1, marker)], 2)
    try:
        assert list(run) == [1, 0]
    finally:
        run.close()


def _mark(job: tuple[int, str]) -> int:
    """Sleep a little, then leave a marker: how many jobs ran is the number of markers."""
    index, folder = job
    time.sleep(0.2)
    open(os.path.join(folder, f"job-{index}"), "w").close()
    return index


def _wait_gone(workers, timeout=10.0):
    deadline = time.monotonic() + timeout
    while any(w.is_alive() for w in workers) and time.monotonic() < deadline:
        time.sleep(0.02)
    return [w for w in workers if w.is_alive()]


def test_a_dropped_run_cancels_its_queued_jobs(tmp_path):
    # a run dropped without close() (a consumer that stops reading, or raises) went on running
    # every queued job at full CPU, for results no one would read
    import gc
    run = _engines.run_local(_mark, [(i, str(tmp_path)) for i in range(40)], 2)
    workers = list(run._pool._processes.values())
    assert next(iter(run)) in range(40)
    del run
    gc.collect()
    assert _wait_gone(workers) == []
    ran = len(os.listdir(tmp_path))
    time.sleep(0.5)  # nothing runs on after the workers are ended
    assert len(os.listdir(tmp_path)) == ran < 40


def test_a_consumed_run_ends_its_idle_workers():
    # a run kept referenced after its last result kept its idle workers (and the pool's
    # threads) until close()
    run = _engines.run_local(_square, [0, 1, 2], 2)
    workers = list(run._pool._processes.values())
    assert sorted(run) == [0, 1, 4]
    assert _wait_gone(workers, timeout=5.0) == []
    assert sorted(run) == [0, 1, 4]  # the results stay; close() is then a no-op
    run.close()


def test_a_referenced_run_does_not_hold_up_interpreter_exit(tmp_path):
    # at exit concurrent.futures joins a live pool after its queued jobs have all run
    # (here 40 x 0.5 s on one worker); the run is released before that
    import subprocess
    import textwrap
    script = textwrap.dedent("""
        import time
        from cmtool import _engines
        def job(x):
            time.sleep(0.5)
            return x
        if __name__ == "__main__":
            run = _engines.run_local(job, list(range(40)), 1)
            assert next(iter(run)) == 0
            print("taken", flush=True)
    """)
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": repo}
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=env, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "taken\n"
    assert time.monotonic() - start < 15.0  # 20 s of queued jobs were not run


def test_spawned_workers_log_through_the_drivers_formatter(capfd, monkeypatch):
    # a forked worker inherits the handlers of the 'cmtool' logger (the CLI's escapes control
    # characters); a spawned one had only the package's NullHandler: its warnings were lost
    # where a forked worker's were printed, one line each, a newline or ESC in a name escaped
    from engine_helpers import warn

    from cmtool.cli import _OneLineFormatter

    monkeypatch.setattr(_engines, "start_method", lambda: "spawn")
    logger = logging.getLogger("cmtool")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_OneLineFormatter("cmtool: %(levelname)s: %(message)s"))
    logger.addHandler(handler)
    level = logger.level
    logger.setLevel(logging.WARNING)  # whatever a CLI test left (-q)
    text = "rev\ncmtool: ERROR: forged\x1b[2J.h5: the speed changes sign"
    try:
        run = _engines.run_local(warn, [text], 1)
        try:
            assert list(run) == [text]
        finally:
            run.close()
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    err = capfd.readouterr().err
    lines = err.splitlines()
    assert lines and all(line.startswith("cmtool: WARNING: ") for line in lines), lines
    assert "\x1b" not in err
    assert "rev\\ncmtool: ERROR: forged\\x1b[2J.h5: the speed changes sign" in err


def test_a_client_is_recognised_without_importing_distributed():
    class Client:
        def scheduler_info(self):
            return {}

        def map(self, *a, **k):
            return []

    assert _engines.is_dask_client(Client())
    assert not _engines.is_dask_client("tcp://127.0.0.1:8786")
    client = Client()
    assert _engines.dask_client(client) == (client, False)


@pytest.mark.skipif(not hasattr(os, "sched_getaffinity"), reason="no CPU affinity")
def test_the_default_pool_has_one_worker_per_cpu_the_process_may_use(monkeypatch):
    # a process confined to 2 CPUs of a 64-CPU machine (taskset, a batch scheduler's
    # cpuset) started 64 workers by default, each with its own memory
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3, 7})
    assert _engines.local_workers(None, 100) == 2
    assert _engines.local_workers(10**5, 10**5) == 4  # at most twice the usable CPUs
    assert _engines.local_workers(3, 100) == 3


def test_the_machine_s_cpus_count_where_affinity_is_unknown(monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 6)
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)
    assert _engines.local_workers(None, 100) == 6
