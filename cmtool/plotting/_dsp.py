"""Plots of the DSP results: spectra and kurtograms (matplotlib imported inside)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._validation import check_bool, check_finite_number, check_positive, invalid
from ..exceptions import InvalidParameterError
from ._render import MAX_DRAWN

__all__ = ["plot_kurtogram", "plot_spectrum"]

_YLABELS = {
    "amplitude": "amplitude",
    "envelope": "envelope amplitude",
    "squared_envelope": "squared-envelope amplitude",
}


def _axes(ax: Any) -> Any:
    if ax is None:  # a pyplot figure of its own (see _render)
        from ._render import new_axes

        _, ax = new_axes()
    return ax


def plot_spectrum(spectrum: Any, ax: Any = None, *, fmax: float | None = None,
                  markers: dict[str, float] | None = None, **kwargs: Any) -> Any:
    """Plot a :class:`cmtool.dsp.Spectrum` (a line per signal); return the axes.

    Parameters
    ----------
    spectrum : Spectrum
        The spectrum to draw.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    fmax : float, optional
        Upper frequency limit in Hz, positive (default the last bin).
    markers : dict of str to float, optional
        Labelled vertical lines at finite frequencies in Hz, e.g. ``{"BPFO": 107.4}``.
    **kwargs
        Passed to ``Axes.plot``.

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    InvalidParameterError
        If ``fmax`` is not a positive finite number, ``markers`` not a mapping of
        labels to finite numbers, the spectrum holds no bin, or ``fmax``, a
        marker or an amplitude is past what an axis can draw (``MAX_DRAWN``,
        about 1.8e306).

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> from cmtool.dsp import amplitude_spectrum
    >>> from cmtool.plotting import plot_spectrum
    >>> x = np.sin(2 * np.pi * 50 * np.arange(1000) / 1000.0)
    >>> ax = plot_spectrum(amplitude_spectrum(x, 1000.0), Figure().subplots(), fmax=200.0,
    ...                    markers={"f0": 50.0})
    >>> print(ax.get_title(), "|", ax.get_xlabel())
    amplitude spectrum | frequency [Hz]
    """
    if fmax is not None:  # before any axes: 0 warned, -5 reversed the axis, NaN raised late
        fmax = check_positive("fmax", fmax)
    # matplotlib drew a frequency of '50' as text, none at NaN, and raised its own
    # TypeError for None or a list of pairs
    if markers is not None and not isinstance(markers, Mapping):
        raise invalid("markers", "mappings of labels to frequencies in Hz",
                      type(markers).__name__)
    lines = {label: check_finite_number(f"markers[{label!r}]", freq)
             for label, freq in (markers or {}).items()}
    if spectrum.freqs.size == 0:  # numpy's "cannot reshape" named nothing
        raise InvalidParameterError("The spectrum holds no frequency bin (a band beyond its "
                                    "range?): there is nothing to draw.")
    # past MAX_DRAWN matplotlib's axis overflowed: a RuntimeWarning, or, for an amplitude,
    # a ValueError from its tick locator once the figure was saved
    for name, value in (("fmax", fmax), *((f"markers[{k!r}]", f) for k, f in lines.items())):
        if value is not None and abs(value) > MAX_DRAWN:
            raise InvalidParameterError(f"{name} = {value:g} Hz is past the {MAX_DRAWN:.3g} "
                                        "an axis can draw.")
    amp = np.atleast_2d(spectrum.amplitude)
    amp = amp.reshape(-1, amp.shape[-1])
    finite = np.abs(amp[np.isfinite(amp)])
    if finite.size and finite.max() > MAX_DRAWN:
        raise InvalidParameterError(
            f"The spectrum reaches {finite.max():.3g}, past the {MAX_DRAWN:.3g} an axis can "
            "draw; scale the signal down (another unit) to plot it.")
    ax = _axes(ax)
    for row in amp:
        ax.plot(spectrum.freqs, row, **{"linewidth": 0.8, **kwargs})
    for label, freq in lines.items():
        ax.axvline(freq, color="k", linestyle="--", linewidth=0.6)
        ax.annotate(label, (freq, 1.0), xycoords=("data", "axes fraction"),
                    ha="left", va="top", fontsize="small")
    right = float(spectrum.freqs[-1]) if fmax is None else fmax
    if right > 0:  # a spectrum of one bin (0 Hz) has no span to show
        ax.set_xlim(0, right)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(_YLABELS.get(spectrum.kind, "amplitude"))
    title = spectrum.kind.replace("_", " ") + " spectrum"
    if spectrum.n_averages > 1:
        title += f" ({spectrum.n_averages} averages)"
    ax.set_title(title)
    return ax


def plot_kurtogram(kurtogram: Any, ax: Any = None, *, cmap: str = "viridis",
                   colorbar: bool = True, **kwargs: Any) -> Any:
    """Plot a :class:`cmtool.dsp.Kurtogram` as an image with the best band marked.

    Parameters
    ----------
    kurtogram : Kurtogram
        The kurtogram to draw.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default: a new figure).
    cmap : str or matplotlib.colors.Colormap, optional
        Colormap, or the name of one of ``matplotlib.colormaps`` (default
        ``'viridis'``; None: matplotlib's default).
    colorbar : bool, optional
        Add a colour bar (default True).
    **kwargs
        Passed to ``Axes.imshow``.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> from cmtool.dsp import fast_kurtogram
    >>> from cmtool.plotting import plot_kurtogram
    >>> kg = fast_kurtogram(np.random.default_rng(0).standard_normal(4096), 1000.0, nlevel=3)
    >>> ax = plot_kurtogram(kg, Figure().subplots())
    >>> print(len(ax.get_yticks()), ax.get_ylabel())
    6 level

    Raises
    ------
    InvalidParameterError
        If ``cmap`` names no colormap or ``colorbar`` is not a bool.
    """
    from matplotlib import colormaps
    from matplotlib.colors import Colormap

    # before any axes: colorbar='no' drew a colour bar, an unknown cmap raised
    # matplotlib's ValueError after the figure was made
    colorbar = check_bool("colorbar", colorbar)
    if not (cmap is None or isinstance(cmap, Colormap)
            or (isinstance(cmap, str) and cmap in colormaps)):
        raise invalid("cmap", "names of matplotlib.colormaps (e.g. 'viridis'), Colormaps "
                      "and None (matplotlib's default)", cmap)
    ax = _axes(ax)
    nyq = kurtogram.fs / 2
    n_rows = kurtogram.levels.size
    image = ax.imshow(kurtogram.kurtosis, aspect="auto", origin="upper", cmap=cmap,
                      extent=(0.0, nyq, n_rows - 0.5, -0.5), interpolation="nearest", **kwargs)
    ax.set_yticks(np.arange(n_rows))
    ax.set_yticklabels([f"{lv:.1f}" for lv in kurtogram.levels])
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("level")
    best = kurtogram.best_band
    row = int(np.argmin(np.abs(kurtogram.levels - best.level)))
    low, high = best.band
    ax.plot([low, high, high, low, low], [row - 0.5, row - 0.5, row + 0.5, row + 0.5, row - 0.5],
            color="w", linewidth=1.0)
    ax.set_title(f"fast kurtogram: best band {best.center:.0f} Hz, "
                 f"width {best.bandwidth:.0f} Hz, level {best.level:.1f}, "
                 f"SK {best.kurtosis:.2f}")
    if colorbar:
        ax.figure.colorbar(image, ax=ax, label="spectral kurtosis")
    return ax
