"""The plots leave no pyplot state: a service plotting every recording neither leaks nor races."""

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
# 22 new figures: pyplot warned at 21 ("More than 20 figures") and kept every one
axes = []
for _ in range(11):
    axes += [res.plot(prediction=False), plot_spectrum(dsp.envelope_spectrum(x, 1e4))]
axes += [res.plot(), tracked.plot(), plot_speed_profile(speed, duration=rec.duration),
         plot_order_map(order_map(rec, tracked)),
         plot_kurtogram(dsp.fast_kurtogram(x, 1e4, nlevel=3))]
pts = [RecordingPoint(file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
                      fault="healthy", confidence=0.9, severity_level="none",
                      defect_width_mm=None, width_uncertainty_mm=None,
                      indicators={"velocity_rms": v}) for i, v in enumerate([1e-3, 2e-3])]
axes.append(plot_trend(assess_trends(pts).assets[0]))
assert all(type(ax.figure) is Figure for ax in axes)
assert len(res.plot().figure.axes) == 2  # the model's panel, as before
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported for a new figure"
import io
buf = io.BytesIO()
axes[0].figure.savefig(buf, format="png")  # a new figure can be saved as before
assert buf.getvalue().startswith(b"\x89PNG")
print("ok")
"""


def test_plots_build_their_figures_without_pyplot(sample_dir):
    out = subprocess.run([sys.executable, "-c", _CODE,
                          str(sample_dir / "outer_race_stationary_outer.h5")],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ok" and out.stderr == ""
