"""The diagnosis PNG (``diagnose --plot``, the report) has the panels of result.plot()."""

from __future__ import annotations

import numpy as np
import pytest

from cmtool import Channel, Recording, get_bearing
from cmtool.diagnose import diagnose
from cmtool.io import read_recording, write_recording
from cmtool.monitor import diagnose_files
from cmtool.speed import SpeedProfile
from cmtool.synth import MeasurementChain, Resonance, impulse_signal

pytest.importorskip("matplotlib")


def _drawn_panels(monkeypatch, path):
    """Return the (title, ylabel) of each axes of the figure saved as the job's PNG."""
    from matplotlib.figure import Figure

    saved = []
    save = Figure.savefig

    def spy(fig, *args, **kwargs):
        saved.append([(a.get_title(), a.get_ylabel()) for a in fig.axes])
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", spy)
    with diagnose_files([path], jobs=1, point=False, plot=True, plot_dpi=30) as run:
        (out,) = list(run)
    assert out["png"][:4] == b"\x89PNG"
    (panels,) = saved
    return panels


def _own_panels(result):
    import matplotlib.pyplot as plt

    ax = result.plot()
    try:
        return [(a.get_title(), a.get_ylabel()) for a in ax.figure.axes]
    finally:
        plt.close(ax.figure)


def test_the_png_has_the_model_panel_of_result_plot(monkeypatch, sample_dir):
    # diagnose --plot drew one panel: render_png(result.plot) passes ax=, which leaves the
    # model's panel out
    import matplotlib.pyplot as plt

    path = sample_dir / "inner_race_counter_rotation.h5"
    figures = plt.get_fignums()
    panels = _drawn_panels(monkeypatch, path)
    assert plt.get_fignums() == figures  # no pyplot figure made in the job
    assert len(panels) == 2 and panels[1][0].startswith("dynamic model: inner_race")
    assert panels == _own_panels(diagnose(read_recording(path)))


def test_the_png_has_the_speed_panel_at_varying_speed(monkeypatch, tmp_path):
    fs, duration = 25_600.0, 4.0
    b = get_bearing("skf-6205")
    speed = SpeedProfile.from_rpm(np.array([0.0, duration]), np.array([960.0, 2400.0]),
                                  np.zeros(2))
    src = impulse_signal(b, speed, "outer_race", fs=fs, duration=duration, width=0.5e-3,
                         slip=0.01, rng=7)
    x = MeasurementChain(resonances=(Resonance(6500.0, 0.04),), snr_db=5.0).apply(
        src, fs, speed, rng=8)
    path = tmp_path / "runup.h5"
    write_recording(Recording(data=x[None], fs=fs, channels=[Channel(name="acc0", unit="m/s^2")],
                              bearing=b, speed=speed), path)
    panels = _drawn_panels(monkeypatch, path)
    assert len(panels) == 2 and panels[1][1] == "Speed [rpm]"
    assert panels == _own_panels(diagnose(read_recording(path)))


def test_a_healthy_recording_has_one_panel(monkeypatch, sample_dir):
    path = sample_dir / "healthy_co_rotation.h5"
    panels = _drawn_panels(monkeypatch, path)
    assert len(panels) == 1 and panels == _own_panels(diagnose(read_recording(path)))
