"""`kill -9` in the middle of `cmtool dataset`, then `--resume`: nothing lost or doubled."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from cmtool.dataset import generate_dataset, load_spec, read_shard, verify_dataset

from dataset_helpers import folder_digest, subprocess_env

# 24 shards of 2 half-second samples: a few seconds of work on two workers.
SPEC_TOML = """
[dataset]
name = "kill"
seed = 99
sampling = "lhs"
count = 48
duration_s = 0.5
fs_hz = 50000
samples_per_shard = 2

[parameters]
fault_type = ["none", "inner_race", "outer_race", "rolling_element"]
fault_size_mm = { min = 0.3, max = 1.0 }
inner_rpm = { min = 900, max = 1500 }
outer_rpm = { min = 300, max = 600 }
rotation = ["co-rotation", "counter-rotation"]
load_n = { min = 150, max = 400 }
snr_db = 15.0
"""


def _session_alive(sid: int) -> list[int]:
    """Pids of the processes still in session ``sid`` (the CLI and its workers)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getsid(int(entry.name)) == sid:
                    stat = (entry / "stat").read_text()
                    if stat.rsplit(")", 1)[1].split()[0] != "Z":
                        pids.append(int(entry.name))
            except (ProcessLookupError, PermissionError, FileNotFoundError, OSError):
                continue
    return pids


def _check_only_complete_shards(out: Path, spec) -> set[str]:
    names = set()
    for p in out.iterdir():
        if p.name.startswith("shard-"):
            shard = read_shard(p)  # a partial HDF5 file would not open
            k = int(p.name[6:11])
            assert list(shard.labels["id"]) == [s.index for s in spec.shard_samples(k)]
            assert shard.signals.shape[0] == 2
            names.add(p.name)
        else:
            assert p.name == "manifest.json" or p.name.endswith(".part"), p.name
    return names


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
def test_kill_9_then_resume_equals_an_uninterrupted_run(tmp_path):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC_TOML)
    spec = load_spec(spec_path)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cmtool", "dataset", str(spec_path), "-o", str(out),
         "--jobs", "2", "-q"],
        cwd=tmp_path, env=subprocess_env(), start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if out.is_dir() and any(p.name.startswith("shard-") for p in out.iterdir()):
                break
            time.sleep(0.005)
        assert proc.poll() is None, proc.communicate()
        os.kill(proc.pid, signal.SIGKILL)  # the driver only, as `kill -9 PID` does
        proc.wait(timeout=30)
        at_kill = _check_only_complete_shards(out, spec)
        assert 1 <= len(at_kill) < spec.n_shards
        assert not (out / "labels.csv").exists()
        assert json.loads((out / "manifest.json").read_text())["complete"] is False
        # The orphaned workers notice that their driver is gone and stop by themselves.
        deadline = time.monotonic() + 60
        while _session_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _session_alive(proc.pid), "orphaned workers kept running"
    finally:
        if _session_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    after = _check_only_complete_shards(out, spec)
    assert at_kill <= after  # what orphans finished before stopping is complete too
    before = {n: (out / n).stat().st_mtime_ns for n in after}

    result = generate_dataset(spec, out, jobs=2, resume=True)
    assert set(result.reused_shards) == after
    assert set(result.computed_shards) == {f"shard-{k:05d}.h5" for k in range(24)} - after
    assert all((out / n).stat().st_mtime_ns == t for n, t in before.items())
    assert verify_dataset(out) == ()
    assert not [p for p in out.iterdir() if p.name.endswith(".part")]

    fresh = generate_dataset(tomllib.loads(SPEC_TOML), tmp_path / "fresh", jobs=2)
    assert fresh.computed_samples == 48
    assert folder_digest(out) == folder_digest(tmp_path / "fresh")
