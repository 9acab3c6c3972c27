"""The figures of ``cmtool reproduce``: units, legends and marked fault lines."""

from __future__ import annotations

import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

from cmtool.plotting import (
    plot_case_spectrum,
    plot_case_time,
    plot_sr_sweep,
    save_case_figure,
    save_sweep_figure,
)
from cmtool.reproduce import FaultCase, SRSweep


@pytest.fixture
def case():
    fs, f = 5000.0, 33.5
    t = 0.05 + np.arange(1000) / fs
    signal = np.sin(2 * np.pi * 1000 * t) * (np.mod(t, 1 / f) < 0.003)
    freqs = np.linspace(0, 190, 400)
    amp = sum(np.exp(-((freqs - k * f) / 0.5) ** 2) / k for k in range(1, 5))
    return FaultCase(location="outer_race", sense="co", inner_hz=16.7, outer_hz=10.4, load=200.0,
                     width=5e-4, f_kinematic=f, f_modulation=10.4, tolerance=1.6,
                     peak_freq=33.51, peak_amplitude=1.0, df=0.25,
                     harmonic_freqs=f * np.arange(1, 5), harmonic_amplitudes=1 / np.arange(1, 5),
                     harmonic_snr=np.full(4, 20.0), largest_freq=33.51, largest_amplitude=1.0,
                     sr=0.5, spectrum_freqs=freqs, spectrum_amplitude=amp, time=t, signal=signal)


@pytest.fixture
def sweep():
    x = np.array([100.0, 200.0, 300.0])
    sr = {(loc, s): x / 100 * (2 if s == "counter" else 1)
          for loc in ("outer_race", "inner_race") for s in ("co", "counter")}
    return SRSweep(variable="load", values=x, sr=sr,
                   healthy={s: np.full(3, 0.3) for s in ("co", "counter")}, fixed=5e-4)


def test_spectrum_axes_have_units_legend_and_harmonic_lines(case):
    ax = plot_case_spectrum(case)
    try:
        assert ax.get_xlabel() == "frequency [Hz]"
        assert "[m/s$^2$]" in ax.get_ylabel()
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("BPFO" in label and "33.50 Hz" in label for label in labels)
        vlines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert sorted(round(ln.get_xdata()[0], 6) for ln in vlines) == \
            [round(k * 33.5, 6) for k in range(1, 5)]
        texts = " ".join(t.get_text() for t in ax.texts)
        assert "peak 33.51 Hz vs kinematic 33.50 Hz" in texts
    finally:
        plt.close(ax.figure)


def test_time_axes_mark_the_fault_period(case):
    ax = plot_case_time(case)
    try:
        assert ax.get_xlabel() == "time [ms]"
        assert "[m/s$^2$]" in ax.get_ylabel()
        marks = [ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_linestyle() == ":"]
        assert np.allclose(np.diff(marks), 1e3 / 33.5)
        assert any("1/BPFO" in t.get_text() for t in ax.get_legend().get_texts())
    finally:
        plt.close(ax.figure)


def test_sweep_axes(sweep):
    ax = plot_sr_sweep(sweep, "inner_race")
    try:
        assert ax.get_xlabel() == "radial load [N]"
        assert ax.get_ylabel().startswith("SR amplitude [")
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels == ["inner race defect, co-rotation", "healthy, co-rotation",
                          "inner race defect, counter-rotation", "healthy, counter-rotation"]
    finally:
        plt.close(ax.figure)


def test_saved_figures_are_pngs(case, sweep, tmp_path):
    n_open = len(plt.get_fignums())
    a = save_case_figure(case, tmp_path / "case.png", title="case")
    b = save_sweep_figure(sweep, tmp_path / "sweep.png", title="sweep")
    for path in (a, b):
        img = matplotlib.image.imread(path)
        assert img.ndim == 3 and img.shape[1] > 600
    assert len(plt.get_fignums()) == n_open  # no pyplot figure left behind
