"""Figures of ``cmtool reproduce``: the Figs. 9-13 analogues (matplotlib imported inside).

The functions take the result objects of :mod:`cmtool.reproduce` (duck-typed:
this package imports only the core) and draw with units, legends and the fault
lines marked. ``save_case_figure`` and ``save_sweep_figure`` build their
figures without pyplot, so they leave no global figure state behind.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import atomic_output

__all__ = ["plot_case_spectrum", "plot_case_time", "plot_sr_sweep", "save_case_figure",
           "save_sweep_figure"]

_SENSE_STYLE = {"co": ("tab:blue", "o", "co-rotation"),
                "counter": ("tab:red", "s", "counter-rotation")}
_LOCATION = {"outer_race": "outer race", "inner_race": "inner race"}
_ACC = "m/s$^2$"


def _axes(ax: Any) -> Any:
    if ax is None:  # a pyplot figure of its own (see _render)
        from ._render import new_axes

        _, ax = new_axes()
    return ax


def plot_case_time(case: Any, ax: Any = None) -> Any:
    """Plot the start of a validation case's time signal; return the axes.

    Parameters
    ----------
    case : cmtool.reproduce.FaultCase
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    """
    ax = _axes(ax)
    ax.plot(case.time * 1e3, case.signal, color="tab:gray", linewidth=0.6,
            label=f"outer-race acceleration ({case.label})")
    period = 1.0 / case.f_kinematic
    # Mark the fault period on both sides of the largest impact of the window.
    t_big = float(case.time[int(np.argmax(np.abs(case.signal)))])
    k = np.arange(np.ceil((case.time[0] - t_big) / period),
                  np.floor((case.time[-1] - t_big) / period) + 1)
    for i, t in enumerate(t_big + k * period):
        ax.axvline(t * 1e3, color="tab:orange", linestyle=":", linewidth=0.8,
                   label=f"impacts every 1/{case.symbol} = {period * 1e3:.2f} ms"
                   if i == 0 else None)
    ax.set_xlim(case.time[0] * 1e3, case.time[-1] * 1e3)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel(f"acceleration [{_ACC}]")
    ax.set_title(f"(a) time signal, {case.label}", fontsize="medium")
    ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_case_spectrum(case: Any, ax: Any = None) -> Any:
    """Plot a validation case's envelope spectrum with the fault harmonics; return the axes.

    Parameters
    ----------
    case : cmtool.reproduce.FaultCase
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    """
    ax = _axes(ax)
    ax.plot(case.spectrum_freqs, case.spectrum_amplitude, color="tab:blue", linewidth=0.8,
            label="envelope spectrum")
    top = float(np.max(case.spectrum_amplitude[case.spectrum_freqs >= 1.0]))
    for k in range(1, case.harmonic_freqs.size + 1):
        ax.axvline(k * case.f_kinematic, color="k", linestyle="--", linewidth=0.6,
                   label=f"k x {case.symbol} (kinematic {case.f_kinematic:.2f} Hz)"
                   if k == 1 else None)
        ax.annotate(f"{k}x", (k * case.f_kinematic, 1.0), xycoords=("data", "axes fraction"),
                    ha="left", va="top", fontsize="small")
    ax.plot(case.harmonic_freqs, case.harmonic_amplitudes, "v", color="tab:red",
            label="peaks found")
    ax.annotate(f"peak {case.peak_freq:.2f} Hz vs kinematic {case.f_kinematic:.2f} Hz "
                f"({case.error * 100:+.2f} %)",
                (case.peak_freq, case.peak_amplitude), xytext=(0.30, 0.92),
                textcoords="axes fraction", fontsize="small",
                arrowprops={"arrowstyle": "->", "linewidth": 0.6})
    ax.set_xlim(0.0, case.spectrum_freqs[-1])
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"envelope amplitude [{_ACC}]")
    ax.set_title(f"(b) envelope spectrum, {case.label}", fontsize="medium")
    ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_sr_sweep(sweep: Any, location: str, ax: Any = None) -> Any:
    """Plot SR against the sweep variable for one defect location; return the axes.

    Co- and counter-rotation are drawn as curves, the healthy bearing at the
    same conditions as dashed lines of the same colour.

    Parameters
    ----------
    sweep : cmtool.reproduce.SRSweep
    location : {'outer_race', 'inner_race'}
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    """
    ax = _axes(ax)
    x = sweep.display_values
    for sense, (color, marker, name) in _SENSE_STYLE.items():
        ax.plot(x, sweep.sr[(location, sense)], color=color, marker=marker, markersize=4,
                label=f"{_LOCATION[location]} defect, {name}")
        ax.plot(x, sweep.healthy[sense], color=color, linestyle="--", linewidth=0.8,
                label=f"healthy, {name}")
    if sweep.variable == "width":
        ax.set_xlabel("defect width B [mm]")
        fixed = f"radial load {sweep.fixed:g} N"
    else:
        ax.set_xlabel("radial load [N]")
        fixed = f"defect width {sweep.fixed * 1e3:g} mm"
    ax.set_ylabel(f"SR amplitude [{_ACC}]")
    ax.set_ylim(bottom=0.0)
    ax.set_title(f"{_LOCATION[location]} defect, {fixed}", fontsize="medium")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small")
    return ax


def _save(fig: Any, path: str | Path, overwrite: bool) -> Path:
    path = Path(path)
    with atomic_output(path, overwrite=overwrite) as tmp:  # the name ends in .part: say the format
        fig.savefig(tmp, dpi=110, format=path.suffix.lstrip(".").lower() or "png")
    return path


def save_case_figure(case: Any, path: str | Path, *, title: str | None = None,
                     overwrite: bool = True) -> Path:
    """Write the time signal and envelope spectrum of a case as a PNG; return the path.

    An existing file is replaced; with ``overwrite=False`` it is kept and
    :class:`~cmtool.InvalidParameterError` raised instead.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 7.0), layout="constrained")
    ax_time, ax_spec = fig.subplots(2, 1)
    plot_case_time(case, ax_time)
    plot_case_spectrum(case, ax_spec)
    if title:
        fig.suptitle(title)
    return _save(fig, path, overwrite)


def save_sweep_figure(sweep: Any, path: str | Path, *, title: str | None = None,
                      overwrite: bool = True) -> Path:
    """Write the SR sweep as a PNG, (a) outer and (b) inner race; return the path.

    ``overwrite`` as in :func:`save_case_figure`.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 4.5), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, location, tag in zip(axes, ("outer_race", "inner_race"), "ab", strict=True):
        plot_sr_sweep(sweep, location, ax)
        ax.set_title(f"({tag}) " + ax.get_title(), fontsize="medium")
    if title:
        fig.suptitle(title)
    return _save(fig, path, overwrite)
