"""Model-referenced detection: long envelope segments, the noise test, the compliance lines."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cmtool import OperatingCondition, example_bearing, fault_frequencies
from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.diagnose._severity import (
    compliance_harmonics,
    detection_spectra,
    family_energy,
    joint_significance,
)
from cmtool.exceptions import InvalidParameterError

from .conftest import SPEEDS_RPM, TEST_SEED

FS = 51_200.0
CFG = DiagnosisConfig()


def _ff(rotation: str):
    return fault_frequencies(example_bearing(),
                             OperatingCondition.from_rpm(*SPEEDS_RPM[rotation], radial_load=300.0))


def test_detection_segments_span_the_configured_fault_periods():
    ff = _ff("stationary")  # lowest line BPFO 89.5 Hz: 200 periods are 2.24 s
    x = np.random.default_rng(TEST_SEED).normal(size=int(10 * FS))
    spectra = detection_spectra(x, FS, ff, CFG)
    assert len(spectra) == 4  # the fewest equal segments of at least 2.24 s
    assert spectra[0].df == pytest.approx(1 / 2.5)
    co = detection_spectra(x[:int(4 * FS)], FS, _ff("co"), CFG)  # 200 periods: 6 s
    assert len(co) == 1 and co[0].df == pytest.approx(0.25)


def test_the_excess_noise_is_that_of_hann_windowed_bins():
    # without the bins' correlation the summed excess of white noise varies 1.4 sigmas
    ff = _ff("counter")
    rng = np.random.default_rng(TEST_SEED + 1)
    z = []
    for _ in range(150):
        e = family_energy(detection_spectra(rng.normal(size=int(FS)), FS, ff, CFG), ff.bpfi,
                          CFG)
        z.append(sum(e.excess) / np.sqrt(sum(e.variance)))
    assert 0.85 < np.std(z) < 1.15
    assert abs(np.mean(z)) < 0.3


def test_white_noise_does_not_stand_out():
    ff = _ff("co")
    rng = np.random.default_rng(TEST_SEED + 2)
    worst = 0.0
    for _ in range(60):
        spectra = [detection_spectra(rng.normal(size=int(4 * FS)), FS, ff, CFG)
                   for _ in range(2)]
        for f in (ff.bpfi, ff.bpfo, ff.two_bsf):
            fams = tuple(family_energy(s, f, CFG) for s in spectra)
            worst = max(worst, joint_significance(fams), *(e.significance for e in fams))
    assert worst < CFG.detection_sigmas


def test_joint_significance_of_one_channel_is_its_own():
    ff = _ff("stationary")
    x = np.random.default_rng(TEST_SEED + 3).normal(size=int(4 * FS))
    t = np.arange(x.size) / FS
    x = x * (1 + 0.3 * (np.sin(2 * np.pi * ff.bpfi * t) > 0.9))  # a weak impulsive family
    e = family_energy(detection_spectra(x, FS, ff, CFG), ff.bpfi, CFG)
    assert e.significance > CFG.channel_sigmas
    assert joint_significance((e,)) == pytest.approx(e.significance)


def test_compliance_harmonics():
    co, st = _ff("co"), _ff("stationary")
    # co-rotation: 5 x BPFO (167.7 Hz) falls on the load-zone line (169.0 Hz)
    assert compliance_harmonics(co.bpfo, co.load_zone, 0.25, CFG) == (5,)
    assert compliance_harmonics(co.bpfi, co.load_zone, 0.25, CFG) == ()
    # stationary outer race: BPFO is the load-zone line, all of it is kept
    assert compliance_harmonics(st.bpfo, st.load_zone, 0.25, CFG) == ()
    assert compliance_harmonics(co.bpfo, 0.0, 0.25, CFG) == ()


@pytest.mark.parametrize("fault", ["inner_race", "outer_race", "rolling_element"])
def test_co_rotation_defect_between_the_references_is_found(sim, fault):
    # in co-rotation the fault lines are differences of two speeds (tens of Hz): on
    # one-second segments their windows held mostly floor and these were called healthy
    i = ("inner_race", "outer_race", "rolling_element").index(fault)
    rec = sim(fault, "co", 0.27, 300.0, 2.5, TEST_SEED + 3000 + i, duration=4.0)
    res = diagnose(rec)
    assert res.fault == fault, res.summary()
    assert res.severity.defect_width_mm == pytest.approx(0.27, abs=0.1)


@pytest.mark.parametrize("i", range(3))
def test_noisy_healthy_co_rotation_is_healthy(sim, i):
    # the healthy model is noiseless: at -5 dB only the noise test keeps the inner-race
    # family (which the healthy model leaves empty) from being claimed
    res = diagnose(sim("healthy", "co", 0.0, 300.0, -5.0, TEST_SEED + 3100 + i, duration=4.0))
    assert res.fault == "healthy", res.summary()


def test_the_noise_test_is_configurable(sim):
    rec = sim("outer_race", "co", 0.27, 300.0, 2.5, TEST_SEED + 3001, duration=4.0)
    cfg = dataclasses.replace(CFG, detection_sigmas=1e3, channel_sigmas=1e3)
    notes = " ".join(diagnose(rec, config=cfg).notes)
    assert "no family holds 10 x the healthy model's energy and stands out" in notes
    with pytest.raises(InvalidParameterError):
        DiagnosisConfig(detection_sigmas=0.0)
