"""Plots for recordings at varying speed: the race speeds, and the order-versus-time map."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import check_positive, invalid
from ..exceptions import InvalidParameterError
from ..speed import SpeedProfile
from ._render import MAX_DRAWN

__all__ = ["plot_order_map", "plot_speed_profile"]



def _axes(ax: Any) -> Any:
    if ax is None:  # a pyplot figure of its own (see _render)
        from ._render import new_axes

        _, ax = new_axes(figsize=(10, 3))
    return ax


def plot_speed_profile(speed: Any, ax: Any = None, *, duration: float | None = None) -> Any:
    """Plot both race speeds [rpm] against time.

    Parameters
    ----------
    speed : SpeedProfile
    ax : matplotlib Axes or None, optional
    duration : float, optional
        Time span to draw [s], positive (default the profile's knots).

    Raises
    ------
    InvalidParameterError
        If ``duration`` is not a positive finite number, or a race turns faster
        than about 3e304 Hz within it (too fast to draw in rpm).
    TypeError
        If ``speed`` is not a SpeedProfile.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile, got {type(speed).__name__}")
    # checked before any axes are made: 0 or -1 drew an empty nanosecond, NaN named 't'
    stop = speed.stop if duration is None else check_positive("duration", duration)
    t = np.linspace(0.0, max(stop, 1e-9), 512)
    hz = speed.speed_at(t)
    fastest = np.abs(hz).max(axis=1)
    if fastest.max() > MAX_DRAWN / 60.0:  # past float64, inf rpm: a line not drawn
        race = ("inner", "outer")[int(fastest.argmax())]
        raise InvalidParameterError(f"The {race} race turns at {fastest.max():g} Hz, too "
                                    f"fast to plot in rpm (at most {MAX_DRAWN / 60.0:.3g} Hz).")
    ax = _axes(ax)
    inner, outer = hz * 60.0
    ax.plot(t, inner, color="tab:red", label="inner race")
    ax.plot(t, outer, color="tab:blue", label="outer race")
    ax.axhline(0.0, color="0.7", lw=0.5)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Speed [rpm]")
    ax.legend(loc="best", fontsize="x-small")
    return ax


def plot_order_map(order_map: Any, ax: Any = None) -> Any:
    """Plot an order-versus-time map (see :func:`cmtool.diagnose.order_map`).

    Parameters
    ----------
    order_map : OrderMap
    ax : matplotlib Axes or None, optional

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    TypeError
        If ``order_map`` is not an OrderMap.
    InvalidParameterError
        If its ``db`` is not of shape ``(len(times), len(orders))``, it holds no
        window or no order, or a time or order is not finite or is past what
        an axis can draw.
    """
    m = order_map
    # before any axes: None raised AttributeError, a map built by hand with its axes
    # swapped matplotlib's TypeError, one of lists an AttributeError (no .T)
    if not all(hasattr(m, a) for a in ("times", "orders", "db", "fault", "line", "band_hz")):
        raise TypeError(f"order_map must be an OrderMap (cmtool.diagnose.order_map), got "
                        f"{type(m).__name__}")
    times, orders, db = (np.asarray(v, dtype=np.float64) for v in (m.times, m.orders, m.db))
    if times.ndim != 1 or orders.ndim != 1 or db.shape != (times.size, orders.size):
        raise invalid("order_map", "OrderMaps whose db is of shape (len(times), len(orders))",
                      f"shapes {db.shape}, {times.shape} and {orders.shape}")
    # an empty map raised IndexError (its percentile); a time past MAX_DRAWN broke the
    # figure when saved, a NaN one was matplotlib's ValueError after the axes were made
    for name, values, what in (("times", times, "window"), ("orders", orders, "order")):
        if values.size == 0:
            raise InvalidParameterError(f"The order map holds no {what}: there is nothing "
                                        "to draw.")
        if not np.all(np.abs(values) <= MAX_DRAWN):
            raise InvalidParameterError(f"The order map's {name} must be finite numbers "
                                        f"within +-{MAX_DRAWN:.3g}, which an axis can draw.")
    ax = _axes(ax)
    mesh = ax.pcolormesh(times, orders, db.T, shading="nearest", cmap="magma",
                         vmin=0.0, vmax=max(10.0, float(np.percentile(db, 99.5))))
    ax.figure.colorbar(mesh, ax=ax, label="dB over the window's median")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel(f"Order of the {m.line} phase")
    ax.set_title(f"{m.fault}: squared envelope {m.band_hz[0]:.0f}-{m.band_hz[1]:.0f} Hz "
                 f"on the {m.line} phase", fontsize="medium")
    return ax
