"""Simulated recordings for the diagnosis tests (built once per session).

Seeds start at 20_261_213: the training script of the optional classifier
(scripts/train_classifier.py) uses seeds from 1_000_000 to 1_999_999, so the
tests never see a recording it was trained on.
"""

from __future__ import annotations

import functools

import pytest

from cmtool import OperatingCondition, example_bearing
from cmtool.model import LocalizedDefect, ModelParameters, simulate

SPEEDS_RPM = {"co": (1000.0, 625.0), "counter": (1000.0, -625.0), "stationary": (1000.0, 0.0)}
TEST_SEED = 20_261_213


@functools.lru_cache(maxsize=64)
def simulated(fault: str, rotation: str = "stationary", width_mm: float = 0.5,
              load: float = 300.0, snr_db: float | None = 10.0, seed: int = TEST_SEED,
              duration: float = 2.0, fs: float = 51_200.0):
    """Return a simulated Recording (casing_x, casing_y) with its truth."""
    inner, outer = SPEEDS_RPM[rotation]
    cond = OperatingCondition.from_rpm(inner, outer, radial_load=load)
    defect = None if fault == "healthy" else LocalizedDefect(location=fault,
                                                              width=width_mm * 1e-3)
    return simulate(example_bearing(), cond, defect, duration=duration, fs=fs,
                    params=ModelParameters(snr_db=snr_db), rng=seed).to_recording()


@pytest.fixture(scope="session")
def sim():
    """The cached factory of simulated recordings."""
    return simulated
