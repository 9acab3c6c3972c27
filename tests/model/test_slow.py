"""Longer accuracy studies of the model (run with ``pytest -m slow``)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool import OperatingCondition, example_bearing, fault_frequencies
from cmtool.model import LocalizedDefect, ModelParameters, simulate
from cmtool.model._simulate import simulate_reference

from model_helpers import SPEEDS, envelope_spectrum, peak_near

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("rotation", list(SPEEDS))
@pytest.mark.parametrize("location", ["outer_race", "inner_race"])
def test_fault_line_with_noise_and_default_step(rotation, location):
    # Transfer path on, 10 dB sensor noise, step from the rule, 8 s: still within 0.01 %.
    b = example_bearing()
    cond = OperatingCondition.from_rpm(1000, SPEEDS[rotation], radial_load=300)
    res = simulate(b, cond, LocalizedDefect(location=location, width=0.3e-3), duration=8.0,
                   fs=25000, params=ModelParameters(slip=0.0, snr_db=10.0), rng=2)
    f0 = fault_frequencies(b, cond).of(location)
    freqs, spec = envelope_spectrum(res.casing_acceleration[0], res.fs, band=(1000, 10000),
                                    pad=8)
    found, _ = peak_near(freqs, spec, f0, 0.01)
    assert abs(found / f0 - 1.0) < 1e-4


def test_step_halving_over_one_second():
    b = example_bearing()
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    d = LocalizedDefect(location="inner_race", width=0.5e-3)
    base = simulate(b, cond, d, duration=1.0, fs=25000, rng=4)
    half = simulate(b, cond, d, duration=1.0, fs=25000, rng=4,
                    params=ModelParameters(time_step=base.time_step / 2))
    assert_allclose(half.casing_acceleration.std(axis=1), base.casing_acceleration.std(axis=1),
                    rtol=0.01)
    f0 = fault_frequencies(b, cond).bpfi
    amps = []
    for r in (base, half):
        freqs, spec = envelope_spectrum(r.casing_acceleration[0], r.fs, band=(1000, 10000))
        amps.append(peak_near(freqs, spec, f0, 0.02)[1])
    assert_allclose(amps[0], amps[1], rtol=0.02)


def test_reference_agrees_over_a_longer_run_with_slip():
    b = example_bearing()
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    d = [LocalizedDefect(location="outer_race", width=0.5e-3)]
    kw = {"duration": 0.1, "fs": 20000, "rng": 9, "params": ModelParameters(slip=0.02)}
    fast, slow = simulate(b, cond, d, **kw), simulate_reference(b, cond, d, **kw)
    scale = np.abs(slow.casing_acceleration).max()
    assert_allclose(fast.casing_acceleration, slow.casing_acceleration, rtol=0,
                    atol=1e-9 * scale)
