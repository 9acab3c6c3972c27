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
