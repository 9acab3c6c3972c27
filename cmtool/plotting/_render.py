"""New axes for a plot of one's own, and PNG bytes drawn off-screen without pyplot.

A plotting function given ``ax=None`` draws on :func:`new_axes`: a pyplot figure,
as ``plt.subplots`` makes, so that ``plt.show()`` and a notebook show it (the
convention of scikit-learn's and MNE's plots). pyplot keeps such a figure until
it is closed and its state is not thread-safe, so matplotlib advises against it
in a server ("Embedding in a web application server"): there, draw on axes of
a :class:`~matplotlib.figure.Figure` of one's own (``ax=``), or use
:func:`render_png`; given axes, no plotting function imports pyplot.
"""

from __future__ import annotations

import io
import sys
from collections.abc import Callable
from typing import Any

from .._validation import check_int, check_positive, invalid, memory_shortfall
from ..exceptions import InvalidParameterError

__all__ = ["new_axes", "off_screen_figure", "png_bytes", "render_png"]

_MAX_SIDE = 2**23  # pixels: matplotlib's Agg canvas refuses a side of 2**23 or more
# Largest magnitude drawn on an axis. Within 40 times below float64's largest value
# matplotlib's axis margins and tick steps (up to ten times the axis' scale) overflow:
# the axis collapses to +-1e-12 and the line is lost. A hundredth of it leaves room.
MAX_DRAWN = sys.float_info.max / 100.0


def _pair(name: str, value: Any, check: Callable[[str, Any], Any]) -> tuple[Any, Any]:
    """Return ``value`` as two values, each passing ``check``, else raise naming ``name``."""
    try:
        first, second = value
    except (TypeError, ValueError):
        raise invalid(name, "pairs of two values", value) from None
    return check(name, first), check(name, second)


def new_axes(nrows: int = 1, ncols: int = 1, **kwargs: Any) -> tuple[Any, Any]:
    """Return ``(figure, axes)`` of ``plt.subplots``: a pyplot figure, until ``plt.close``."""
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, **kwargs)


def render_png(draw: Callable[[Any], Any], *, figsize: tuple[float, float] = (10.0, 5.0),
               dpi: float = 100.0, grid: tuple[int, int] = (1, 1)) -> bytes:
    """Call ``draw(ax)`` on a new off-screen figure and return it as PNG bytes.

    The figure is a plain :class:`matplotlib.figure.Figure` with the Agg
    canvas, not a pyplot figure: nothing is registered globally, so this is
    safe in worker processes and threads and needs no display.

    Parameters
    ----------
    draw : callable
        Draws on the axes it is given (e.g. ``result.plot``).
    figsize : (float, float), optional
        Size [in].
    dpi : float, optional
    grid : (int, int), optional
        Rows and columns of axes; with more than one, ``draw`` gets the list of
        axes, row by row.

    Returns
    -------
    bytes

    Raises
    ------
    InvalidParameterError
        If ``grid`` is not two integers >= 1, ``figsize`` and ``dpi`` are not
        positive finite numbers, or the image they make (``figsize * dpi``
        pixels) has a side of 2**23 pixels or more or does not fit in memory.
    TypeError
        If ``draw`` is not callable.

    Examples
    --------
    >>> png = render_png(lambda ax: ax.plot([0, 1], [1, 0]), figsize=(2, 1), dpi=50)
    >>> print(png[:4] == bytes([0x89]) + b"PNG")
    True
    """
    # checked here: a grid of (0, 0) drew an empty image, a figsize of (0, 0) warned
    rows, cols = _pair("grid", grid, lambda name, v: check_int(name, v, minimum=1))
    fig = off_screen_figure(figsize, dpi)
    if not callable(draw):  # else "'int' object is not callable" once the figure is drawn
        raise TypeError(f"draw must be a callable draw(ax), got {type(draw).__name__}")
    if rows * cols == 1:
        draw(fig.add_subplot())
    else:
        draw([fig.add_subplot(rows, cols, k + 1) for k in range(rows * cols)])
        fig.tight_layout()
    return png_bytes(fig)


def off_screen_figure(figsize: tuple[float, float], dpi: float) -> Any:
    """Return a new :class:`~matplotlib.figure.Figure` on the Agg canvas (no pyplot).

    Raises
    ------
    InvalidParameterError
        As :func:`render_png`, for ``figsize`` and ``dpi``.
    """
    figsize = _pair("figsize", figsize, check_positive)
    dpi = check_positive("dpi", dpi)
    # before drawing: matplotlib refused dpi=1e6 only at the end (its own ValueError), and
    # figsize=(1e4, 1e4) at 100 dpi failed in the allocation (MemoryError: std::bad_alloc)
    width, height = figsize[0] * dpi, figsize[1] * dpi
    if max(width, height) >= _MAX_SIDE:
        raise InvalidParameterError(
            f"A figure of figsize={figsize} in at dpi={dpi:g} is {width:.3g} x {height:.3g} "
            f"pixels; matplotlib draws fewer than 2**23 = {_MAX_SIDE} a side.")
    short = memory_shortfall(4.0 * width * height)  # RGBA bytes of the canvas
    if short is not None:
        raise InvalidParameterError(
            f"A figure of figsize={figsize} in at dpi={dpi:g} is {width:.3g} x {height:.3g} "
            f"pixels, which needs {short}; lower figsize or dpi.")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def png_bytes(fig: Any) -> bytes:
    """Return ``fig`` (of :func:`off_screen_figure`) as PNG bytes at its own dpi."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi, bbox_inches="tight")
    return buf.getvalue()
