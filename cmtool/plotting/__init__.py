"""Plots of cmtool results; the only package that imports matplotlib.

matplotlib is imported inside each function, so importing cmtool stays light
and services that never plot never load it. Each plotting function takes
``ax=None`` (a new figure when None) and returns the axes it drew on.
"""
from ._dsp import plot_kurtogram, plot_spectrum  # noqa: F401
from ._reproduce import (  # noqa: F401
    plot_case_spectrum,
    plot_case_time,
    plot_sr_sweep,
    save_case_figure,
    save_sweep_figure,
)
