"""Defect width from the pulse duration (envelope autocorrelation against the model)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.diagnose._duration import envelope_acf, read_width

from .conftest import TEST_SEED

FS = 51_200.0
BAND = (2_000.0, 20_000.0)
SAMPLE_DATA = Path(__file__).resolve().parents[2] / "sample_data"


def _pulse_pairs(delay: int, rng: np.random.Generator, n: int = 1 << 16,
                 period: int = 512, noise: float = 0.02) -> np.ndarray:
    """Entry and exit bursts ``delay`` samples apart, once per ``period`` (a defect passage)."""
    t = np.arange(48)
    burst = np.exp(-t / 4.0) * np.sin(2 * np.pi * 7_000.0 * t / FS)
    x = np.zeros(n)
    for start in range(0, n - period, period):
        s = start + int(rng.integers(0, 3))  # a little slip
        x[s:s + t.size] += 0.6 * burst
        x[s + delay:s + delay + t.size] += burst
    return x + noise * rng.normal(size=n)


def test_envelope_autocorrelation_peaks_at_the_entry_to_exit_delay():
    rng = np.random.default_rng(TEST_SEED)
    r = envelope_acf(_pulse_pairs(40, rng), FS, BAND, 200)
    window = slice(25, 200)  # beyond one burst's own correlation
    assert 25 + int(np.argmax(r[window])) == pytest.approx(40, abs=2)


def test_read_width_finds_the_width_between_references():
    # a stand-in model: the delay grows in proportion to the width
    widths = (0.1, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0, 1.25, 1.5)
    refs = tuple(envelope_acf(_pulse_pairs(int(round(80 * w)), np.random.default_rng(k)),
                              FS, BAND, 200) for k, w in enumerate(widths))
    meas = envelope_acf(_pulse_pairs(int(round(80 * 0.72)), np.random.default_rng(99),
                                     noise=0.05), FS, BAND, 200)
    fit = read_width(widths, refs, meas, FS, BAND)
    assert fit is not None
    assert fit.width_mm == pytest.approx(0.72, abs=0.08)
    assert fit.low_mm <= 0.72 <= fit.high_mm or abs(fit.width_mm - 0.72) <= fit.sigma_mm
    assert 0.5 < fit.amplitude < 2.0


def test_read_width_declines_a_flat_measurement():
    widths = (0.1, 0.2, 0.3)
    refs = tuple(envelope_acf(_pulse_pairs(int(80 * w), np.random.default_rng(k)), FS, BAND,
                              100) for k, w in enumerate(widths))
    assert read_width(widths, refs, np.zeros(100), FS, BAND) is None


def test_sample_counter_rotation_outer_race_width():
    # was 1.99 +- 0.04 mm with the energy inversion (true 0.5 mm): confidently wrong
    from cmtool.io import read_recording

    path = SAMPLE_DATA / "outer_race_counter_rotation.h5"
    if not path.is_file():
        pytest.skip("sample_data/outer_race_counter_rotation.h5 not found")
    rec = read_recording(path)
    res = diagnose(rec)
    true = float(rec.truth["defect_width_mm"])
    assert res.fault == "outer_race"
    assert res.severity.method == "model"
    assert res.severity.defect_width_mm == pytest.approx(true, abs=0.15)
    assert abs(res.severity.defect_width_mm - true) <= 2 * res.severity.width_uncertainty_mm


def test_wide_defect_past_energy_saturation(sim):
    # 1.5 mm rolling-element defect, counter-rotation: the family energy is flat there
    rec = sim("rolling_element", "counter", 1.5, 300.0, 5.0, TEST_SEED + 31)
    res = diagnose(rec)
    assert res.fault == "rolling_element", res.summary()
    width, sigma = res.severity.defect_width_mm, res.severity.width_uncertainty_mm
    assert width == pytest.approx(1.5, abs=0.3)
    assert abs(width - 1.5) <= 2 * sigma
    assert res.severity.level == "severe"


def test_prediction_is_shown_at_the_reference_width_nearest_the_estimate():
    res = diagnose(SAMPLE_DATA / "inner_race_counter_rotation.h5")
    refs = DiagnosisConfig().severity_widths_mm
    nearest = min(refs, key=lambda w: abs(np.log(w / res.severity.defect_width_mm)))
    assert res.prediction.defect_width_mm == nearest
