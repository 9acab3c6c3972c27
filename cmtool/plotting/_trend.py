"""Plot of an asset's trend: one quantity over time, its alarm levels and the states."""

from __future__ import annotations

import math
from datetime import UTC, datetime
from typing import Any

import numpy as np

from ._render import MAX_DRAWN
from ._text import drawn_name

__all__ = ["plot_trend"]

_STATE_COLOURS = {"ok": "tab:green", "warning": "tab:orange", "alarm": "tab:red"}
_LABELS = {
    "acceleration_rms": ("acceleration RMS", "m/s$^2$", 1.0),
    "velocity_rms": ("velocity RMS 10-1000 Hz", "mm/s", 1e3),
    "sr": ("SR amplitude", "m/s$^2$", 1.0),
    "kurtosis": ("kurtosis", "", 1.0),
    "crest_factor": ("crest factor", "", 1.0),
    "inner_race": ("inner-race family strength", "dB", 1.0),
    "outer_race": ("outer-race family strength", "dB", 1.0),
    "rolling_element": ("rolling-element family strength", "dB", 1.0),
}
_FAMILIES = ("inner_race", "outer_race", "rolling_element")


def _times(trend: Any) -> tuple[list[Any], bool]:
    times = [p.start_time for p in trend.points]
    if times and all(t is not None for t in times):
        return times, True
    return list(range(len(trend.points))), False


def _clamp_dates(ax: Any) -> None:
    """Keep a date axis inside the years matplotlib can draw (0001 to 9999).

    A recording stamped at the edge of that range (year 1, an unset clock, or
    9999-12-31) would otherwise push the axis margin past it, and the date
    ticks could not be drawn.
    """
    from matplotlib import dates

    low = dates.date2num(datetime(1, 1, 1, tzinfo=UTC))
    high = dates.date2num(datetime(9999, 12, 31, 23, 59, 59, tzinfo=UTC))
    left, right = ax.get_xlim()
    left, right = max(left, low), min(right, high)
    if right <= left:  # one recording at an edge: a day on the inner side
        left, right = (low, low + 1.0) if left <= low else (high - 1.0, high)
    ax.set_xlim(left, right)


def _off_scale(ax: Any, x: list[Any], y: np.ndarray, off: np.ndarray, states: list[str],
               unit: str) -> None:
    """Mark the values past what an axis draws at its top (bottom if negative) edge.

    Placed in axes coordinates, so the axis keeps the scale of the other values.
    """
    index = np.flatnonzero(off)
    n = len(index)
    text = (f"{n} value{'s' if n > 1 else ''} off scale (|value| > {MAX_DRAWN:.2g}"
            f"{' ' + unit if unit else ''}, or inf)")
    ax.scatter([x[i] for i in index], [0.0 if y[i] < 0 else 1.0 for i in index],
               transform=ax.get_xaxis_transform(), clip_on=False, s=24, zorder=3,
               marker="^", color=[_STATE_COLOURS.get(states[i], "0.3") for i in index],
               label=text)


def _no_values(ax: Any, x: list[Any], dated: bool, name: str, n: int) -> None:
    """Say that no recording has a value, on the time axis of the recordings."""
    ax.text(0.5, 0.5, f"no {name} in any of the {n} recording(s) (unknown in each)",
            transform=ax.transAxes, ha="center", va="center", fontsize="small")
    ax.set_yticks([])  # a scale of nothing
    if not x:
        return
    if dated:
        from matplotlib import dates

        left, right = dates.date2num(min(x)), dates.date2num(max(x))
        pad = 0.05 * (right - left) or 0.5  # days; one time: a day around it
    else:
        left, right, pad = 0, len(x) - 1, 0.5
    ax.set_xlim(left - pad, right + pad)
    if dated:
        ax.xaxis_date()


def plot_trend(trend: Any, ax: Any = None, *, quantity: str = "velocity_rms") -> Any:
    """Plot one trended quantity of a :class:`~cmtool.monitor.AssetTrend` over time.

    The points are coloured by their state; the baseline and its warning and
    alarm levels (``config.rise_db``) are drawn as horizontal lines, and for
    the velocity RMS the ISO zone boundaries when a machine class is set. A
    value no axis can draw (past ``MAX_DRAWN``, or inf) is marked at the top
    edge and counted in the legend as off scale.

    Parameters
    ----------
    trend : AssetTrend
    ax : matplotlib Axes or None, optional
        Axes to draw on; a new figure when None.
    quantity : str, optional
        ``'velocity_rms'`` (default), ``'acceleration_rms'``, ``'sr'``,
        ``'kurtosis'``, ``'crest_factor'`` or a fault family.

    Returns
    -------
    matplotlib.axes.Axes
    """
    # a list or dict made the lookup in _LABELS a TypeError (unhashable type)
    if not isinstance(quantity, str) or quantity not in _LABELS:
        from .._validation import check_option

        check_option("quantity", quantity, _LABELS)
    if ax is None:  # a pyplot figure of its own (see _render)
        from ._render import new_axes

        _, ax = new_axes(figsize=(10, 4))
    name, unit, scale = _LABELS[quantity]
    x, dated = _times(trend)
    with np.errstate(over="ignore"):  # 1e306 m/s in mm/s: inf, marked off scale below
        y = np.array([p.value(quantity) for p in trend.points], dtype=float) * scale
    states = [str(a.state) for a in trend.assessments]
    # past MAX_DRAWN (an overflowing recording's inf included) no axis can draw a value:
    # matplotlib overflowed on it, or left it out unsaid; it is marked at the edge instead
    off = np.abs(y) > MAX_DRAWN
    drawn = np.where(off, np.nan, y) if off.any() else y
    ax.plot(x, drawn, color="0.6", lw=0.8, zorder=1)
    empty = not (np.isfinite(drawn).any() or off.any())
    if empty:
        # no value to draw (a velocity of recordings under 0.4 s, the family strengths of
        # inconclusive ones): the panel was blank, its time axis of 1970-01-01, unsaid
        _no_values(ax, x, dated, name, len(y))
    for state, colour in _STATE_COLOURS.items():
        keep = [i for i, s in enumerate(states) if s == state]
        if keep and not empty:
            ax.scatter([x[i] for i in keep], drawn[keep], s=12, color=colour, zorder=2,
                       label=state)
    if off.any():
        _off_scale(ax, x, y, off, states, unit)
    raw = trend.baseline.values.get(quantity, math.nan)  # finite, or NaN when there is none
    base = raw * scale  # inf past float64 in the plotted unit
    steps = trend.config.rise_db.get(quantity)
    if math.isfinite(raw):
        if abs(base) > MAX_DRAWN:  # as a value past it (and so are its levels)
            ax.plot([], [], color="tab:blue", lw=0.8, ls="-", label="baseline, off scale")
        else:
            ax.axhline(base, color="tab:blue", lw=0.8, ls="-", label="baseline")
        if steps is not None:
            for step, colour, label in zip(steps, ("tab:orange", "tab:red"),
                                           ("warning", "alarm"), strict=True):
                if step is None:
                    continue
                try:
                    level = base + step if quantity in _FAMILIES else base * 10 ** (step / 20)
                except OverflowError:  # 10 ** 350: a level past float64
                    level = math.inf
                text = f"{label} level (+{step:g} dB)"
                if abs(level) > MAX_DRAWN:  # no axis reaches it (nor any value); say so
                    ax.plot([], [], color=colour, lw=0.8, ls="--", label=f"{text}, off scale")
                    continue
                ax.axhline(level, color=colour, lw=0.8, ls="--", label=text)
    bounds = trend.config.zone_boundaries
    if quantity == "velocity_rms" and bounds is not None:
        for b, zone in zip(bounds, ("A/B", "B/C", "C/D"), strict=True):
            if b > MAX_DRAWN:  # as a level past it
                ax.plot([], [], color="k", lw=0.6, ls=":", label=f"ISO {zone} ({b:g} mm/s), "
                                                                 "off scale")
                continue
            ax.axhline(b, color="k", lw=0.6, ls=":")
            ax.annotate(f"ISO {zone}", (1.0, b), xycoords=("axes fraction", "data"),
                        fontsize="x-small", ha="right", va="bottom")
    ax.set_ylabel(f"{name} [{unit}]" if unit else name)
    ax.set_xlabel("start time" if dated else "recording (no start times)")
    ax.set_title(f"{drawn_name(trend.label)}: {name}, now {trend.state}", parse_math=False)
    if ax.get_legend_handles_labels()[0]:  # none when nothing is drawn (matplotlib warns)
        ax.legend(loc="upper left", fontsize="x-small", ncol=3)
    if dated:
        _clamp_dates(ax)
        ax.figure.autofmt_xdate()
    return ax
