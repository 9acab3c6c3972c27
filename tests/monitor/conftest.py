"""Fixtures of the monitoring tests: a small simulated history, generated once."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

# Two counter-rotating NU1004 assets, 8 daily recordings each; fan-2 has an outer-race
# defect from day 4, growing 0.1 -> 1.5 mm (exponential: 0.10, 0.25, 0.61, 1.50 mm).
# Constant speed, so the diagnosis computes its model reference once per process.
# The outer race turns at -600 rpm, not the paper's -625: there BPFO is 13.95 times the
# outer-race speed, within the speed tolerance of its 14th harmonic, and a 1-s recording
# cannot tell the two apart (the diagnosis then says inconclusive).
HISTORY_SPEC = {
    "dataset": {"name": "test-history", "seed": 1313, "duration_s": 1.0, "fs_hz": 25600,
                "samples_per_shard": 4},
    "parameters": {"bearing": "nu1004", "inner_rpm": 1000, "outer_rpm": -600, "load_n": 300},
    "history": {
        "start": "2026-03-01T06:00:00+00:00", "interval_h": 24, "count": 8,
        "noise_rms_m_s2": 0.713,
        "assets": [
            {"name": "fan-1", "measurement_point": "DE"},
            {"name": "fan-2", "measurement_point": "DE", "fault_type": "outer_race",
             "fault_start_day": 4, "width_start_mm": 0.1, "width_end_mm": 1.5},
        ],
    },
}
BASELINE = 4


@pytest.fixture(scope="session")
def history_master(tmp_path_factory) -> Path:
    """The generated history (read-only: copy it with ``history``)."""
    from cmtool.dataset import generate_dataset

    out = tmp_path_factory.mktemp("history") / "data"
    generate_dataset(HISTORY_SPEC, out, jobs=1)
    return out


@pytest.fixture
def history(history_master, tmp_path) -> Path:
    """A private copy of the history folder (recordings only, no index)."""
    dest = tmp_path / "data"
    shutil.copytree(history_master, dest, ignore=shutil.ignore_patterns(".cmtool-trend-index*"))
    return dest


@pytest.fixture(scope="session")
def history_points(history_master):
    """The trend points of the history, collected once without an index."""
    from cmtool.monitor import collect_points

    collected = collect_points([history_master], index=False, jobs=1)
    assert not collected.errors
    return collected.points


def new_recording(folder: Path, day: int = 9) -> Path:
    """A copy of the folder's last recording as that of another day (a new measurement)."""
    import h5py

    dest = folder / f"{folder.name}_DE_202603{day:02d}T060000Z.h5"
    shutil.copy(sorted(folder.glob("*.h5"))[-1], dest)
    with h5py.File(dest, "r+") as f:
        f.attrs["start_time"] = f"2026-03-{day:02d}T06:00:00+00:00"
    return dest
