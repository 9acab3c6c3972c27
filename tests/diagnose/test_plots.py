"""Plots on a service's own axes never touch pyplot; plots of their own are pyplot figures."""

from __future__ import annotations

import subprocess
import sys

_CODE = r"""
import sys, warnings
warnings.simplefilter("error")
import numpy as np
from matplotlib.figure import Figure
from cmtool import SpeedProfile, dsp
from cmtool.diagnose import diagnose, order_map
from cmtool.io import read_recording
from cmtool.monitor import RecordingPoint, assess_trends
from cmtool.plotting import (plot_diagnosis, plot_kurtogram, plot_order_map, plot_spectrum,
                             plot_speed_profile, plot_trend, render_png)

rec = read_recording(sys.argv[1])
res = diagnose(rec)
speed = SpeedProfile.from_rpm([0, rec.duration], [1400, 1600], [0, 0])
tracked = diagnose(rec, speed=speed)
x = np.random.default_rng(0).standard_normal(4096)
# drawn on given axes (what render_png does for a report): pyplot is not even imported
png = render_png(lambda ax: plot_diagnosis(res, ax=ax), figsize=(4, 2), dpi=40)
assert png.startswith(b"\x89PNG")
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported for given axes"
# on axes of a Figure of one's own (a service): every plot, and pyplot is never imported
axes = []
for _ in range(11):
    axes += [res.plot(Figure().subplots(), prediction=False),
             plot_spectrum(dsp.envelope_spectrum(x, 1e4), ax=Figure().subplots())]
axes += [res.plot(Figure().subplots()), tracked.plot(Figure().subplots()),
         plot_speed_profile(speed, duration=rec.duration, ax=Figure().subplots()),
         plot_order_map(order_map(rec, tracked), ax=Figure().subplots()),
         plot_kurtogram(dsp.fast_kurtogram(x, 1e4, nlevel=3), ax=Figure().subplots())]
pts = [RecordingPoint(file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
                      fault="healthy", confidence=0.9, severity_level="none",
                      defect_width_mm=None, width_uncertainty_mm=None,
                      indicators={"velocity_rms": v}) for i, v in enumerate([1e-3, 2e-3])]
trend = assess_trends(pts).assets[0]
axes.append(plot_trend(trend, ax=Figure().subplots()))
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported for given axes"
# with no axes, a pyplot figure, as plt.subplots makes (plt.show and notebooks show it)
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
own = [res.plot(), plot_spectrum(dsp.envelope_spectrum(x, 1e4)), plot_trend(trend),
       plot_speed_profile(speed, duration=rec.duration)]
assert plt.get_fignums() == [ax.figure.number for ax in own]
assert len(own[0].figure.axes) == 2  # the model's panel, as before
plt.close("all")
print("ok")
"""


def test_plots_on_given_axes_never_import_pyplot(sample_dir):
    out = subprocess.run([sys.executable, "-c", _CODE,
                          str(sample_dir / "outer_race_stationary_outer.h5")],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ok" and out.stderr == ""
