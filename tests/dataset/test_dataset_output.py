"""The output folder: size refused before the plan, no .part left by a signal, no parents made."""

from __future__ import annotations

import collections
import copy
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

from cmtool.cli import main
from cmtool.dataset import _output, _spec, generate_dataset, load_spec, verify_dataset
from cmtool.exceptions import InvalidParameterError

from dataset_helpers import SMALL_SPEC, subprocess_env

_Usage = collections.namedtuple("_Usage", "total used free")

# The documented limit: a 1000 x 1000 grid of one-second 50 kHz recordings (about 373 GiB).
HUGE_GRID = {
    "dataset": {"seed": 1},
    "parameters": {"inner_rpm": {"min": 500, "max": 1500, "num": 1000},
                   "load_n": {"min": 100, "max": 400, "num": 1000},
                   "fault_type": "outer_race"},
}
HUGE_GRID_TOML = """
[dataset]
seed = 1
[parameters]
inner_rpm = {min=500, max=1500, num=1000}
load_n = {min=100, max=400, num=1000}
fault_type = "outer_race"
"""


@pytest.fixture
def small_disk(monkeypatch):
    """A disk with 1 MB free, wherever the output is."""
    monkeypatch.setattr(shutil, "disk_usage", lambda p: _Usage(10**9, 10**9 - 10**6, 10**6))


@pytest.fixture
def no_plan(monkeypatch):
    """Laying out the samples of a grid, a Latin hypercube or a history fails the test."""
    def never(*args, **kwargs):
        raise AssertionError("the samples were laid out before the size was checked")

    monkeypatch.setattr(_spec, "_design", never)
    monkeypatch.setattr(_spec, "history_designs", never)


# 1. Size and disk space: from the sample count, before the plan ---------------------------

def test_a_spec_at_the_size_limit_is_refused_before_its_samples_are_laid_out(
        tmp_path, small_disk, no_plan):
    # was: a million Samples built and checked (minutes, 800 MB and more), then refused
    out = tmp_path / "out"
    with pytest.raises(InvalidParameterError,
                       match=r"needs about 373 GiB for its signals \(1000000 samples x 2 "
                             r"channels x 50000 time samples x 4 bytes"):
        load_spec(HUGE_GRID, out_dir=out)
    with pytest.raises(InvalidParameterError, match="needs about 373 GiB"):
        generate_dataset(HUGE_GRID, out)
    assert not out.exists()


def test_the_cli_refuses_a_spec_at_the_size_limit_in_one_line_before_the_plan(
        tmp_path, small_disk, no_plan, capsys):
    spec = tmp_path / "huge.toml"
    spec.write_text(HUGE_GRID_TOML)
    out = tmp_path / "out"
    assert main(["dataset", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs about 373 GiB" in err and "GiB free" in err
    assert not out.exists()


def test_the_cli_refuses_a_folder_that_holds_a_dataset_before_the_plan(tmp_path, no_plan,
                                                                       capsys):
    spec = tmp_path / "huge.toml"
    spec.write_text(HUGE_GRID_TOML)
    done = tmp_path / "done"
    done.mkdir()
    (done / "manifest.json").write_text("{}")
    assert main(["dataset", str(spec), "-o", str(done)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "already holds a dataset; pass --resume" in err
    assert sorted(p.name for p in done.iterdir()) == ["manifest.json"]


def test_a_lhs_and_a_history_are_refused_before_their_plan(tmp_path, small_disk, no_plan):
    lhs = {"dataset": {"seed": 1, "sampling": "lhs", "count": 1_000_000},
           "parameters": {"inner_rpm": {"min": 500, "max": 1500}}}
    with pytest.raises(InvalidParameterError, match=r"\(1000000 samples x 2 channels"):
        load_spec(lhs, out_dir=tmp_path / "a")
    history = {"dataset": {"seed": 1}, "parameters": {},
               "history": {"start": "2026-01-01T00:00:00", "count": 1000,
                           "assets": [{"name": "p1"}, {"name": "p2"}]}}
    with pytest.raises(InvalidParameterError, match=r"\(2000 samples x 2 channels"):
        load_spec(history, out_dir=tmp_path / "b")


def _refusal(call) -> str:
    with pytest.raises(InvalidParameterError) as info:
        call()
    return str(info.value)


@pytest.mark.parametrize("fresh", [True, False], ids=["new folder", "empty folder"])
def test_the_early_estimate_is_the_drivers(tmp_path, small_disk, fresh):
    # the same numbers as the check the driver makes once the plan exists
    raw = copy.deepcopy(SMALL_SPEC)
    raw["dataset"]["duration_s"] = 1.0
    out = tmp_path / "out"
    if not fresh:
        out.mkdir()
    spec = load_spec(raw)  # no out_dir: the plan, then the driver's own check
    late = _refusal(lambda: generate_dataset(spec, out))
    early = _refusal(lambda: load_spec(raw, out_dir=out))
    assert early == late and "(10 samples x 2 channels x 50000 time samples x 4 bytes" in late
    assert (list(out.iterdir()) == []) if not fresh else not out.exists()


def test_an_earlier_run_is_left_to_the_driver(tmp_path, small_disk):
    # the shards kept by --resume are known from their checksums only: no early refusal
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text("{}")
    assert load_spec(SMALL_SPEC, out_dir=out).n_samples == 10


GRIDS = [
    {"fault_type": ["none", "inner_race"], "fault_size_mm": [0.2, 0.4, 0.6]},
    # (a co- or counter-rotation with a speed level of 0 is refused: no merged 0-rpm rows)
    {"fault_type": ["none", "outer_race"], "inner_rpm": [-600, 900],
     "outer_rpm": [300, 500],
     "rotation": ["co-rotation", "counter-rotation", "stationary outer race"]},
    {"fault_type": "inner_race", "inner_rpm": [-600, 900], "outer_rpm": [300, 500],
     "rotation": ["co-rotation", "counter-rotation"]},
    {"fault_type": "outer_race", "inner_rpm": [-800, -400], "outer_rpm": [250],
     "rotation": ["counter-rotation", "co-rotation"]},
    {"fault_type": "outer_race", "outer_rpm": [0, 250], "rotation": ["stationary outer race"]},
    # levels closer than a float resolves: linspace repeats some, which the grid keeps once
    {"fault_type": "none", "load_n": {"min": 100, "max": 100 + 1e-13, "num": 9}},
    {"bearing": ["nu1004", "skf-6205"], "fault_type": ["none", "rolling_element"],
     "load_n": {"min": 100, "max": 400, "num": 4}, "snr_db": [10, 20]},
]


@pytest.mark.parametrize("params", GRIDS)
def test_the_grid_count_is_the_number_of_samples_laid_out(params, monkeypatch):
    counted = []
    real = _spec._grid_count
    monkeypatch.setattr(_spec, "_grid_count", lambda *a: counted.append(real(*a)) or counted[-1])
    monkeypatch.setattr(_spec, "check_new_output", lambda *a: None)  # the count only
    raw = {"dataset": {"seed": 3, "duration_s": 0.5, "repeats": 2}, "parameters": params}
    spec = load_spec(raw, out_dir="out")
    assert counted == [spec.n_samples]


def test_repeated_model_inputs_are_checked_once(monkeypatch):
    from cmtool.dataset import _simulate

    calls = []
    real = _simulate.model_inputs
    monkeypatch.setattr(_simulate, "model_inputs", lambda s, *a: calls.append(s.index)
                        or real(s, *a))
    raw = {"dataset": {"seed": 3, "duration_s": 0.5, "repeats": 25},
           "parameters": {"fault_type": ["none", "inner_race"]}}
    spec = load_spec(raw)
    assert spec.n_samples == 50 and calls == [0, 25]


def test_a_bad_sample_is_still_named_by_its_first_index():
    raw = {"dataset": {"seed": 3, "duration_s": 0.5, "repeats": 3},
           "parameters": {"fault_type": "outer_race", "inner_rpm": [1000, 0.001]}}
    with pytest.raises(InvalidParameterError, match=r"^Sample 3 of the dataset spec"):
        load_spec(raw)


# 2. A signal to a parallel run leaves no temporary file -----------------------------------

# 2-sample shards of one-second recordings: each worker is mid-shard for about a second.
_SIGNAL_SPEC = """
[dataset]
name = "sig"
seed = 5
duration_s = 1.0
fs_hz = 50000
samples_per_shard = 2
repeats = 12
[parameters]
fault_type = ["none", "outer_race"]
inner_rpm = 1000
"""
_PART = re.compile(r"\.shard-\d{5}\.h5\.\d+\.[0-9a-f]+\.part")


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_to_a_parallel_run_leaves_no_part_file(tmp_path, sig, code):
    spec = tmp_path / "spec.toml"
    spec.write_text(_SIGNAL_SPEC)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "cmtool", "dataset", str(spec), "-o",
                             str(out), "--jobs", "2", "-q"], env=subprocess_env(),
                            stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + 120  # until a worker is writing its shard
        while proc.poll() is None and time.monotonic() < deadline and not (
                out.is_dir() and any(_PART.fullmatch(p.name) for p in out.iterdir())):
            time.sleep(0.01)
        assert proc.poll() is None, proc.communicate()
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)  # a terminal's Ctrl-C: the whole group
        else:
            proc.send_signal(sig)  # `kill PID`: the driver only
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == code, err.decode()
    assert [p.name for p in out.iterdir() if p.name.endswith(".part")] == []
    # what finished is kept: --resume completes the run
    assert main(["dataset", str(spec), "-o", str(out), "--jobs", "1", "-q", "--resume"]) == 0
    assert verify_dataset(out) == ()


def test_an_interrupt_while_the_jobs_are_handed_out_leaves_no_part_file(tmp_path,
                                                                          monkeypatch):
    # the workers start on the first job while the driver hands out the others: a Ctrl-C
    # then stopped the pool before its workers were known, and their .part files stayed
    import concurrent.futures as cf

    spec = tmp_path / "spec.toml"
    spec.write_text(_SIGNAL_SPEC)
    out = tmp_path / "out"
    real = cf.ProcessPoolExecutor.submit
    calls = []

    def submit(pool, *a, **k):
        calls.append(1)
        if len(calls) == 3:  # two jobs handed out: wait until a worker writes, then Ctrl-C
            deadline = time.monotonic() + 120
            while not any(_PART.fullmatch(p.name) for p in out.iterdir()):
                assert time.monotonic() < deadline, "no worker started writing"
                time.sleep(0.01)
            raise KeyboardInterrupt
        return real(pool, *a, **k)

    monkeypatch.setattr(cf.ProcessPoolExecutor, "submit", submit)
    with pytest.raises(KeyboardInterrupt):
        generate_dataset(spec, out, jobs=2)
    assert [p.name for p in out.iterdir() if p.name.endswith(".part")] == []
    monkeypatch.undo()
    generate_dataset(spec, out, jobs=1, resume=True)
    assert verify_dataset(out) == ()


def test_an_interrupt_once_the_pool_has_started_stops_it(tmp_path, monkeypatch):
    # a Ctrl-C after the pool started but before its workers' ids were read left the
    # pool running (its workers went on writing shards after the run had stopped, the
    # folder's lock released), until the traceback holding it was freed
    import multiprocessing

    from cmtool import _engines
    from cmtool.dataset import _generate

    spec = tmp_path / "spec.toml"
    spec.write_text(_SIGNAL_SPEC)
    out = tmp_path / "out"
    runs = []
    real_run = _engines.run_local

    def run_local(*a, **k):
        runs.append(real_run(*a, **k))
        return runs[-1]

    def active_children():
        raise KeyboardInterrupt

    monkeypatch.setattr(_engines, "run_local", run_local)
    monkeypatch.setattr(_generate.multiprocessing, "active_children", active_children)
    with pytest.raises(KeyboardInterrupt) as stopped:
        generate_dataset(spec, out, jobs=2)
    monkeypatch.undo()
    assert stopped.traceback  # the frames, and the run in them, are still referenced
    assert len(runs) == 1 and not runs[0]._finalizer.alive  # closed: the pool stopped
    assert multiprocessing.active_children() == []
    assert [p.name for p in out.iterdir() if p.name.endswith(".part")] == []
    generate_dataset(spec, out, jobs=1, resume=True)
    assert verify_dataset(out) == ()


def test_only_this_runs_part_files_are_removed(tmp_path):
    ours = tmp_path / ".shard-00001.h5.4242.0123456789ab.part"
    others = [tmp_path / ".shard-00001.h5.999.0123456789ab.part",  # another process
              tmp_path / ".shard-00009.h5.4242.0123456789ab.part",  # another shard
              tmp_path / ".notes.txt.4242.0123456789ab.part",  # another file
              tmp_path / "shard-00001.h5",  # a final name
              tmp_path / ".shard-00001.h5.4242.xyz.part"]  # not the writer's pattern
    for p in (ours, *others):
        p.write_bytes(b"x")
    removed = _output.remove_run_parts(tmp_path, ["shard-00001.h5", "shard-00002.h5"], {4242})
    assert removed == [ours] and not ours.exists() and all(p.exists() for p in others)


def test_the_part_files_of_a_stopped_history_are_removed(tmp_path):
    from cmtool.dataset._generate import _remove_worker_parts, batch_name
    from cmtool.dataset._history import recording_path

    spec = load_spec({"dataset": {"seed": 1, "duration_s": 0.1, "samples_per_shard": 2},
                      "parameters": {},
                      "history": {"start": "2026-01-01T00:00:00", "count": 3,
                                  "assets": [{"name": "p1"}, {"name": "p2"}]}})
    files = [tmp_path / recording_path(s) for s in spec.samples]
    parts = [f.with_name(f".{f.name}.4242.0123456789ab.part") for f in files]
    for p in parts:
        p.parent.mkdir(exist_ok=True)
        p.write_bytes(b"x")
    _remove_worker_parts(spec, tmp_path, {batch_name(0): {}}, {4242})  # batch 0 is done
    assert [p.exists() for p in parts] == [True, True, False, False, False, False]


@pytest.mark.skipif(sys.platform == "win32", reason="no flock")
def test_a_run_on_a_folder_another_run_writes_is_refused_and_changes_nothing(tmp_path,
                                                                              capsys):
    # a --resume beside a running run deleted that run's .part files, and the running one
    # failed with "Cannot write 'shard-00017.h5': No such file or directory"
    spec = tmp_path / "spec.toml"
    spec.write_text('[dataset]\nseed = 7\nduration_s = 0.05\nsamples_per_shard = 1\n'
                    '[parameters]\nfault_type = ["none", "inner_race", "outer_race"]\n')
    out = tmp_path / "out"
    generate_dataset(spec, out, jobs=1)
    (out / "shard-00001.h5").unlink()
    live = out / f".shard-00001.h5.{os.getpid()}.0123456789ab.part"  # the other run's
    live.write_bytes(b"x")
    other = _output.RunLock()
    other.acquire(out)  # the running run (a lock is its open file, in any process)
    try:
        with pytest.raises(InvalidParameterError,
                           match=r"is being written by another dataset run; let it end"):
            generate_dataset(spec, out, jobs=1, resume=True)
        assert main(["dataset", str(spec), "-o", str(out), "--resume", "--jobs", "1"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "being written by another dataset run" in err
        assert live.exists() and not (out / "shard-00001.h5").exists()
    finally:
        other.release()
    result = generate_dataset(spec, out, jobs=1, resume=True)  # once it has ended
    assert result.computed_shards == ("shard-00001.h5",) and verify_dataset(out) == ()
    # and the lock is released with the run: another run takes it
    again = _output.RunLock()
    again.acquire(out)
    again.release()


# 3. The output folder is made, its parents are not ----------------------------------------

def test_a_missing_parent_folder_is_refused_in_one_line(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(HUGE_GRID_TOML.replace("num=1000", "num=2"))
    out = tmp_path / "nope" / "deeper" / "out"
    assert main(["dataset", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"Folder {str(tmp_path / 'nope' / 'deeper')!r} of the output {str(out)!r} " \
           "does not exist." in err
    assert not (tmp_path / "nope").exists()
    with pytest.raises(InvalidParameterError, match="does not exist"):
        generate_dataset(load_spec(spec), out)  # a spec laid out already: the same refusal
    assert not (tmp_path / "nope").exists()


def test_a_parent_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(InvalidParameterError, match="is not a folder"):
        generate_dataset(SMALL_SPEC, tmp_path / "file" / "out", jobs=1)


def test_a_missing_output_folder_is_made(tmp_path):
    out = tmp_path / "new"
    generate_dataset(SMALL_SPEC, out, jobs=1)
    assert verify_dataset(out) == ()


def test_a_folder_that_holds_a_dataset_is_refused_before_the_plan(tmp_path, no_plan):
    # "already holds a dataset" came only after the samples were laid out (minutes for a
    # million); so did "not empty and holds no dataset manifest"
    done = tmp_path / "done"
    done.mkdir()
    (done / "manifest.json").write_text("{}")
    for call in (lambda: generate_dataset(HUGE_GRID, done),
                 lambda: load_spec(HUGE_GRID, out_dir=done, resume=False)):
        assert re.fullmatch(r"Output folder '.*done' already holds a dataset; pass --resume "
                            r"\(resume=True\) to complete it, or choose another folder\.",
                            _refusal(call))
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    for call in (lambda: generate_dataset(HUGE_GRID, other, resume=True),
                 lambda: load_spec(HUGE_GRID, out_dir=other)):
        assert "is not empty and holds no dataset manifest" in _refusal(call)
    assert sorted(p.name for p in done.iterdir()) == ["manifest.json"]
    assert (other / "notes.txt").read_text() == "mine"
