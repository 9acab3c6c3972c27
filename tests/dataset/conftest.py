"""Fixtures of the dataset tests: small real-model specs and a real Dask cluster."""

from __future__ import annotations

import copy
import socket
import subprocess
import sys
import time

import pytest

from dataset_helpers import SMALL_SPEC, subprocess_env


@pytest.fixture
def small_spec() -> dict:
    return copy.deepcopy(SMALL_SPEC)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    deadline = time.monotonic() + 15
    for p in procs:
        try:
            p.wait(timeout=max(deadline - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


@pytest.fixture(scope="module")
def dask_scheduler(tmp_path_factory) -> str:
    """A real ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1.

    Random free port, bounded wait for both workers, always torn down. The
    workers run from a scratch folder and import cmtool through PYTHONPATH.
    """
    distributed = pytest.importorskip("distributed")
    scratch = tmp_path_factory.mktemp("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = subprocess_env()
    logs = []
    procs: list[subprocess.Popen] = []

    def start(args: list[str], name: str) -> None:
        log = open(scratch / f"{name}.log", "wb")
        logs.append(log)
        procs.append(subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=scratch,
                                      env=env, stdout=log, stderr=subprocess.STDOUT))

    try:
        start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
              "scheduler")
        for k in range(2):
            start(["worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                   "--nworkers", "1", "--no-nanny", "--no-dashboard", "--memory-limit", "0",
                   "--local-directory", str(scratch / f"w{k}"), "--name", f"w{k}"],
                  f"worker{k}")
        deadline = time.monotonic() + 90
        n_workers = 0
        while time.monotonic() < deadline:
            if any(p.poll() is not None for p in procs):
                break
            try:
                with distributed.Client(address, timeout=5, set_as_default=False) as client:
                    n_workers = len(client.scheduler_info()["workers"])
            except (OSError, TimeoutError):
                n_workers = 0
            if n_workers == 2:
                break
            time.sleep(0.5)
        if n_workers != 2:
            tail = "\n".join((scratch / f"{n}.log").read_text(errors="replace")[-2000:]
                             for n in ("scheduler", "worker0", "worker1"))
            pytest.fail(f"Dask cluster did not come up with 2 workers:\n{tail}")
        yield address
    finally:
        _stop(procs[::-1])
        for log in logs:
            log.close()
