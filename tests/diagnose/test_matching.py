"""Harmonic-family matching on synthetic envelope spectra with known lines."""

import numpy as np
import pytest

from cmtool.diagnose import DiagnosisConfig
from cmtool.diagnose._matching import match_family
from cmtool.dsp import envelope_spectrum

FS = 20_000.0


def _impulses(f0, fm, duration, rng, *, carrier=5000.0, depth=0.9, noise=0.5):
    """Decaying bursts at rate f0, amplitude-modulated at fm (a defect in the load zone)."""
    t = np.arange(int(duration * FS)) / FS
    x = np.zeros_like(t)
    ring = np.exp(-t[:200] * 2000.0) * np.sin(2 * np.pi * carrier * t[:200])
    for t0 in np.arange(0.0, duration - 0.02, 1.0 / f0):
        i = int(t0 * FS)
        amp = 1.0 - depth * 0.5 * (1 - np.cos(2 * np.pi * fm * t0)) if fm else 1.0
        x[i:i + 200] += amp * ring
    return x + noise * rng.standard_normal(t.size)


def test_whole_family_is_found_with_its_sidebands(rng):
    f0, fm = 97.0, 23.0
    s = envelope_spectrum(_impulses(f0, fm, 4.0, rng), FS, band=(3000.0, 7000.0))
    ev = match_family(s, "inner_race", f0, fm, DiagnosisConfig(), channel="x", band=None,
                      impulsiveness=5.0)
    assert ev.n_detected == 5
    assert ev.harmonics[0].found_hz == pytest.approx(f0, abs=s.df)
    assert sum(m.detected for m in ev.sidebands) >= 4
    # a family at an unrelated line finds nothing
    other = match_family(s, "outer_race", 61.3, 0.0, DiagnosisConfig(), channel="x",
                         band=None, impulsiveness=5.0)
    assert other.n_detected <= 1


def test_slip_is_absorbed_by_the_common_scale(rng):
    f0 = 97.0
    s = envelope_spectrum(_impulses(f0 * 0.988, 0.0, 4.0, rng), FS, band=(3000.0, 7000.0))
    ev = match_family(s, "outer_race", f0, 0.0, DiagnosisConfig(), channel="x", band=None,
                      impulsiveness=5.0)
    assert ev.scale == pytest.approx(0.988, abs=0.002)
    assert ev.n_detected == 5


def test_noise_alone_gives_no_family(rng):
    s = envelope_spectrum(rng.standard_normal(int(4 * FS)), FS, band=(3000.0, 7000.0))
    for f0 in (33.5, 61.3, 97.0, 144.0):
        ev = match_family(s, "outer_race", f0, 0.0, DiagnosisConfig(), channel="x", band=None,
                          impulsiveness=0.0)
        assert ev.n_detected < 3, f0
