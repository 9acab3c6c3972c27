"""Regenerate the simulated recordings in this folder.

Run from the repository root: ``python sample_data/make_sample_data.py``. Each file is a 2 s,
2-channel, 25.6 kHz recording (float32, under 1 MB) of the seed paper's NU1004 bearing under
300 N, simulated by :func:`cmtool.model.simulate` with a fixed seed and 10 dB of sensor noise,
so the same cmtool version rebuilds the same files.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

import cmtool
from cmtool import FaultType
from cmtool.io import write_recording
from cmtool.model import LocalizedDefect, ModelParameters, simulate

HERE = Path(__file__).resolve().parent
FS = 25600.0
DURATION = 2.0
LOAD_N = 300.0
WIDTH_M = 0.5e-3
DEPTH_M = 0.1e-3

# name -> (fault, inner rpm, outer rpm, seed)
SAMPLES = {
    "healthy_co_rotation": (FaultType.NONE, 1000.0, 625.0, 1),
    "outer_race_co_rotation": (FaultType.OUTER_RACE, 1000.0, 625.0, 2),
    "inner_race_co_rotation": (FaultType.INNER_RACE, 1000.0, 625.0, 3),
    "outer_race_counter_rotation": (FaultType.OUTER_RACE, 1000.0, -625.0, 4),
    "inner_race_counter_rotation": (FaultType.INNER_RACE, 1000.0, -625.0, 5),
    "outer_race_stationary_outer": (FaultType.OUTER_RACE, 1500.0, 0.0, 6),
}


def make(name: str) -> Path:
    fault, inner_rpm, outer_rpm, seed = SAMPLES[name]
    bearing = cmtool.get_bearing("nu1004")
    condition = cmtool.OperatingCondition.from_rpm(inner_rpm, outer_rpm, radial_load=LOAD_N)
    defect = None if fault is FaultType.NONE else LocalizedDefect(
        location=fault, width=WIDTH_M, depth=DEPTH_M)
    result = simulate(bearing, condition, defect, duration=DURATION, fs=FS,
                      params=ModelParameters(snr_db=10.0), rng=seed)
    rec = result.to_recording()
    rec = rec.with_data(rec.data.astype(np.float32), "stored as float32")
    rec = dataclasses.replace(rec, metadata={**rec.metadata, "sample": name})
    return write_recording(rec, HERE / f"{name}.h5", overwrite=True)


if __name__ == "__main__":
    for sample in SAMPLES:
        path = make(sample)
        print(f"{path.name}: {path.stat().st_size / 1e3:.0f} kB")
