"""Recordings for the diagnosis tests, built once per session.

They come from the phenomenological generator of :mod:`cmtool.synth` through
a fixed measurement chain (one resonance, white noise), with seeds from
20,261,213 on: neither the development seeds nor the robustness benchmark's
(``bench/robustness.py``).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from cmtool import OperatingCondition, Recording, get_bearing
from cmtool.synth import MeasurementChain, Resonance, impulse_signal

TEST_SEED = 20_261_213
SPEEDS_RPM = {"co": (1500.0, 900.0), "counter": (1500.0, -900.0), "stationary": (1800.0, 0.0)}


@functools.lru_cache(maxsize=128)
def recording(fault: str, rotation: str = "stationary", *, bearing: str = "skf-6205",
              width_mm: float = 0.5, slip: float = 0.01, snr_db: float = 5.0,
              duration: float = 4.0, fs: float = 25_600.0, seed: int = TEST_SEED,
              unit: str = "m/s^2", gain: float = 1.0) -> Recording:
    """A measured-looking recording of one bearing: one channel ``acc0``, nothing else."""
    inner, outer = SPEEDS_RPM[rotation]
    b = get_bearing(bearing)
    cond = OperatingCondition.from_rpm(inner, outer, radial_load=300.0)
    source = impulse_signal(b, cond, fault, fs=fs, duration=duration, width=width_mm * 1e-3,
                            slip=slip, rng=seed)
    # 6500 Hz, or lower where fs is too low to hold it (the chain refuses a structure
    # with no resonance below 0.49 fs)
    chain = MeasurementChain(resonances=(Resonance(min(6500.0, 0.3 * fs), 0.04),),
                             snr_db=snr_db, unit=unit, gain=gain)
    return chain.recording(source, fs, b, cond, rng=seed + 1)


@pytest.fixture(scope="session")
def rec():
    """The cached factory of test recordings."""
    return recording


def scaled(r: Recording, factor: float) -> Recording:
    """The same recording with every sample multiplied by ``factor``."""
    return Recording(data=np.asarray(r.data) * factor, fs=r.fs, channels=r.channels,
                     bearing=r.bearing, condition=r.condition)
