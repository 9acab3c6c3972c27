"""Plots of cmtool results; the only package that imports matplotlib.

matplotlib is imported inside each function, so importing cmtool stays light
and services that never plot never load it. Each plotting function takes
``ax=None`` and returns the axes it drew on. With None it draws on a new pyplot
figure (``plt.show()`` and notebooks show it; ``plt.close`` frees it); a service
passes axes of a :class:`matplotlib.figure.Figure` of its own, or uses
:func:`render_png`, and pyplot is then never imported (it keeps every figure
until closed and is not thread-safe).

Functions
---------
plot_spectrum, plot_kurtogram
    A :class:`cmtool.dsp.Spectrum` and a :class:`cmtool.dsp.Kurtogram`.
plot_diagnosis
    A :class:`cmtool.diagnose.DiagnosisResult`: envelope spectrum, expected
    families and sidebands, the model's prediction and the verdict.
plot_speed_profile, plot_order_map
    Both race speeds against time; the order map of :func:`cmtool.diagnose.order_map`.
plot_trend
    A :class:`cmtool.monitor.AssetTrend`: one quantity over time, its
    baseline, warning and alarm levels, and the state of each recording.
render_png, render_diagnosis_png
    Draw on an off-screen figure and return PNG bytes (no pyplot); the second
    draws the figure of ``plot_diagnosis`` with all its panels.
plot_case_time, plot_case_spectrum, plot_sr_sweep, save_case_figure, save_sweep_figure
    The figures of ``cmtool reproduce``.
"""

from ._diagnosis import plot_diagnosis, render_diagnosis_png
from ._dsp import plot_kurtogram, plot_spectrum
from ._render import render_png
from ._reproduce import (
    plot_case_spectrum,
    plot_case_time,
    plot_sr_sweep,
    save_case_figure,
    save_sweep_figure,
)
from ._speed import plot_order_map, plot_speed_profile
from ._trend import plot_trend

__all__ = [
    "plot_case_spectrum",
    "plot_case_time",
    "plot_diagnosis",
    "plot_kurtogram",
    "plot_order_map",
    "plot_spectrum",
    "plot_speed_profile",
    "plot_sr_sweep",
    "plot_trend",
    "render_diagnosis_png",
    "render_png",
    "save_case_figure",
    "save_sweep_figure",
]
