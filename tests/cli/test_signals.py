"""SIGINT, SIGTERM, SIGKILL and a closed stdout: Unix exit codes, no traceback, no partial file."""

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import time
import weakref
from pathlib import Path

import pytest

from cmtool._atomic import atomic_output, part_files
from cmtool.cli import main
from cmtool.cli._signals import unix_signals

# `cmtool convert` of a CSV whose HDF5 write is slowed down inside h5py's own
# writing (one chunk at a time), so that a signal lands in the middle of it.
_SLOW_CONVERT = textwrap.dedent("""
    import sys, time
    import cmtool.io._hdf5 as hdf5
    real = hdf5._write

    def slow(f, rec, compression):
        real(f, rec, compression)
        ds = f["data"]
        print("writing", flush=True)
        for _ in range(600):  # rewrite the samples slowly: the file stays open in h5py
            ds[0, :] = ds[0, :]
            time.sleep(0.05)

    hdf5._write = slow
    from cmtool.cli import main
    raise SystemExit(main(sys.argv[1:]))
""")


def _csv(tmp_path):
    path = tmp_path / "in.csv"
    path.write_text("a,b\n" + "".join(f"{i},{-i}\n" for i in range(2000)))
    return path


def _start_slow_convert(tmp_path, out):
    proc = subprocess.Popen(
        [sys.executable, "-c", _SLOW_CONVERT, "convert", str(_csv(tmp_path)), "--fs", "1000",
         "-o", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout.readline() == b"writing\n"
    return proc


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
def test_a_signal_during_the_hdf5_write(tmp_path, sig, code, word):
    out = tmp_path / "out.h5"
    proc = _start_slow_convert(tmp_path, out)
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    text = err.decode()
    assert proc.returncode == code, text
    assert text.strip() == f"cmtool convert: {word}"
    assert not out.exists()
    assert part_files(out) == []


def test_kill_9_leaves_no_final_file_and_the_next_run_cleans_up(tmp_path):
    out = tmp_path / "out.h5"
    proc = _start_slow_convert(tmp_path, out)
    proc.kill()
    proc.communicate(timeout=60)
    assert not out.exists()
    assert len(part_files(out)) == 1  # SIGKILL cannot be caught
    assert main(["convert", str(tmp_path / "in.csv"), "--fs", "1000", "-o", str(out)]) == 0
    assert out.exists() and part_files(out) == []


@pytest.mark.parametrize("argv, code", [
    (["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625"], 141),
    (["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000", "--json"], 141),
    (["inspect", "sample_data/outer_race_co_rotation.h5"], 141),
    (["diagnose", "--help"], 141),  # argparse itself dropped a failed write of the help: 0
])
def test_a_closed_stdout_is_exit_141_without_a_word(argv, code):
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the first line, as after `| head -0`
    try:
        proc = subprocess.run([sys.executable, "-m", "cmtool", *argv], stdout=write,
                              stderr=subprocess.PIPE, timeout=120,
                              cwd=os.path.dirname(os.path.dirname(os.path.dirname(
                                  os.path.abspath(__file__)))))
    finally:
        os.close(write)
    assert proc.returncode == code, proc.stderr.decode()
    assert proc.stderr == b""


_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _buffered(argv, stdout):
    """Run cmtool with its stdout buffered, as without PYTHONUNBUFFERED (a user's shell)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    return subprocess.run([sys.executable, "-m", "cmtool", *argv], stdout=stdout,
                          stderr=subprocess.PIPE, timeout=120, cwd=_ROOT, env=env)


@pytest.mark.parametrize("argv", [["inspect", "sample_data/outer_race_co_rotation.h5"],
                                  ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000"],
                                  ["--help"]])
def test_buffered_output_whose_reader_is_gone_is_exit_141_without_a_word(argv):
    # the buffer was written as the interpreter exited: Python's "Exception ignored ...
    # BrokenPipeError" lines and exit code 120
    read, write = os.pipe()
    os.close(read)
    try:
        proc = _buffered(argv, write)
    finally:
        os.close(write)
    assert proc.returncode == 141, proc.stderr.decode()
    assert proc.stderr == b""


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("argv, prog", [
    (["inspect", "sample_data/outer_race_co_rotation.h5"], "cmtool inspect"),
    (["--version"], "cmtool")])
def test_output_to_a_full_disk_is_a_one_line_error(argv, prog):
    # buffered: "Exception ignored ... OSError: [Errno 28]" and exit 120; unbuffered,
    # --help and --version exited 0 (argparse drops a failed write). It said only "No space
    # left on device", as of an output file
    with open("/dev/full", "w") as full:
        proc = _buffered(argv, full)
    assert proc.returncode == 2, proc.stderr.decode()
    assert proc.stderr.decode().splitlines() == [
        f"{prog}: error: cannot write to standard output: No space left on device"]
    with open("/dev/full", "w") as full:
        unbuffered = subprocess.run([sys.executable, "-m", "cmtool", "--help"], stdout=full,
                                    stderr=subprocess.PIPE, timeout=120, cwd=_ROOT)
    assert unbuffered.returncode == 2
    assert unbuffered.stderr.decode() == ("cmtool: error: cannot write to standard output: No "
                                          "space left on device\n")
    # unbuffered (or more than a buffer), the print itself fails, inside the command
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    with open("/dev/full", "w") as full:
        printing = subprocess.run([sys.executable, "-m", "cmtool", *argv], stdout=full,
                                  stderr=subprocess.PIPE, timeout=120, cwd=_ROOT, env=env)
    assert printing.returncode == 2
    assert printing.stderr.decode().splitlines() == [
        f"{prog}: error: cannot write to standard output: No space left on device"]


def _drop_an_interrupt():
    """Raise SIGINT's KeyboardInterrupt inside a weakref callback, where Python drops it."""
    class Thing:
        pass

    def callback(ref):
        signal.raise_signal(signal.SIGINT)
        for _ in range(10_000):  # the handler runs here, inside the callback
            pass

    thing = Thing()
    ref = weakref.ref(thing, callback)
    del thing
    return ref


def test_an_interrupt_dropped_in_a_finaliser_still_stops_the_write(tmp_path, monkeypatch):
    dropped = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: dropped.append(u.exc_type))
    target = tmp_path / "a.bin"
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as tmp:
        tmp.write_bytes(b"half")
        _drop_an_interrupt()  # as h5py's registry does when the signal lands in it
        tmp.write_bytes(b"all of it")  # the write goes on ...
    assert dropped == [KeyboardInterrupt]  # (Python would print "Exception ignored")
    assert not target.exists()  # ... but it is not published
    assert part_files(target) == []


def test_the_command_line_hides_the_dropped_report_and_raises_again(tmp_path, monkeypatch):
    reported = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: reported.append(u.exc_type))
    target = tmp_path / "a.bin"
    reached = []
    with pytest.raises(KeyboardInterrupt), unix_signals() as received:
        with atomic_output(target) as tmp:
            _drop_an_interrupt()
            for _ in range(100):  # raised again here, at the next chance
                time.sleep(0.01)
            reached.append("end of the block")
            tmp.write_bytes(b"never published")
    assert received and reported == [] and reached == []
    assert not target.exists()


def test_handlers_are_restored():
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    with unix_signals():
        assert signal.getsignal(signal.SIGTERM) is not before[1]
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


_PARALLEL_SPEC = """
[dataset]
name = "t"
seed = 1
duration_s = 0.5
fs_hz = 20000
samples_per_shard = 2
repeats = 100
[parameters]
bearing = "nu1004"
fault_type = ["none", "inner_race"]
inner_rpm = 1000
load_n = 300
"""


@pytest.mark.parametrize("shards_first", [0, 3, 12, 30])
def test_ctrl_c_stops_a_parallel_run_and_its_workers_at_once(tmp_path, shards_first):
    # SIGINT reaches every process of the group (a terminal's Ctrl-C), the driver twice
    # here: workers interrupted inside the job queue's shared lock, or a second signal
    # cutting the pool's shut-down short, left the driver waiting for ever (4 runs in 10)
    spec = tmp_path / "spec.toml"
    spec.write_text(_PARALLEL_SPEC)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "cmtool", "dataset", str(spec), "-o",
                             str(out), "--jobs", "2", "-q"], stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while (len(list(out.glob("*.h5"))) < shards_first or not out.is_dir()) \
                and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)  # as `timeout -s INT` does: the command, then its group
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        left = _session(proc.pid)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err.decode()
    assert err.decode().strip() == "cmtool dataset: interrupted"
    assert left == [], "workers still running"


def _session(sid: int) -> list[int]:
    """Processes of session ``sid`` (Linux /proc; elsewhere none are seen)."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[3]) == sid:  # the session id, after state, ppid and pgrp
                pids.append(int(stat.parent.name))
    return pids


# Loaded first (sitecustomize): sends the signal to its own process when the package
# imports numpy, in the middle of `import cmtool`, before any code of cmtool.cli runs.
_SIGNAL_WHILE_LOADING = textwrap.dedent("""
    import builtins, os, signal
    real = builtins.__import__
    sent = []

    def spy(name, *args, **kwargs):
        if name == "numpy" and not sent:
            sent.append(os.kill(os.getpid(), signal.{sig}))
        return real(name, *args, **kwargs)

    builtins.__import__ = spy
""")


def _program(tmp_path, how):
    """The command line of ``cmtool --version`` as the console script or ``python -m``."""
    if how == "-m":
        return [sys.executable, "-m", "cmtool", "--version"]
    script = tmp_path / "cmtool"  # what pip writes for [project.scripts]
    script.write_text("import sys\nfrom cmtool.cli import main\nsys.exit(main())\n")
    return [sys.executable, str(script), "--version"]


@pytest.mark.parametrize("how", ["console script", "-m"])
@pytest.mark.parametrize(("sig", "code", "word"), [("SIGINT", 130, "interrupted"),
                                                   ("SIGTERM", 143, "terminated")])
def test_a_signal_while_the_package_loads(tmp_path, how, sig, code, word):
    # Ctrl-C during `import cmtool` (0.4 s: numpy) printed Python's traceback and ended the
    # process by the signal
    from dataset_helpers import subprocess_env

    (tmp_path / "sitecustomize.py").write_text(_SIGNAL_WHILE_LOADING.format(sig=sig))
    env = subprocess_env()
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), env["PYTHONPATH"]])
    proc = subprocess.run(_program(tmp_path, how), capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=120)
    assert (proc.returncode, proc.stderr, proc.stdout) == (code, f"cmtool: {word}\n", "")


def test_the_package_imported_as_a_library_leaves_the_signals_alone(tmp_path):
    from dataset_helpers import subprocess_env

    code = ("import signal, cmtool\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler,"
            " signal.getsignal(signal.SIGTERM) is signal.SIG_DFL, cmtool._signals_while_loading)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=subprocess_env(), cwd=tmp_path, timeout=120)
    assert proc.stdout.strip() == "True True []", proc.stderr
