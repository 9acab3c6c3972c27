"""Plot of a diagnosis: the envelope spectrum an engineer reads before the text."""

from __future__ import annotations

import math
import textwrap
from typing import Any

import numpy as np

from ..recording import one_line
from ._render import MAX_DRAWN
from ._text import drawn_name

__all__ = ["plot_diagnosis", "render_diagnosis_png"]

_COLOURS = {"inner_race": "tab:red", "outer_race": "tab:blue", "rolling_element": "tab:green"}
_LINE = {"inner_race": "BPFI", "outer_race": "BPFO", "rolling_element": "2xBSF"}
_NOTE_CHARS, _NOTE_LINES = 70, 6  # the reason drawn where there is no spectrum


def _db(ratio: np.ndarray) -> np.ndarray:
    return 10.0 * np.log10(np.maximum(np.asarray(ratio, dtype=np.float64), 1e-3))


def _families(ax: Any, result: Any, top: float, fmax: float, unit: float = 1.0) -> None:
    """Mark each family's harmonics: labelled, solid when found, dotted when not.

    Positions are divided by ``unit`` (1: Hz; the mean fault line: orders).
    """
    decided = str(result.fault)
    for ev in result.evidence:
        colour = _COLOURS.get(ev.fault, "tab:orange")
        main = ev.fault == decided or not result.is_faulty
        for k, h in enumerate(ev.harmonics, start=1):
            if h.expected_hz / unit > fmax:
                continue
            found = h.detected
            ax.axvline(h.expected_hz / unit, color=colour, lw=1.2 if found else 0.8,
                       ls="-" if found else ":", alpha=0.9 if main else 0.35,
                       label=f"{_LINE[ev.fault]} harmonics" if k == 1 else None)
            if main:
                ax.annotate(f"{k}x{_LINE[ev.fault]}", (h.expected_hz / unit, top), color=colour,
                            fontsize="x-small", rotation=90, ha="right", va="top",
                            xytext=(-1, 0), textcoords="offset points")
        if ev.fault == decided:
            for s in ev.sidebands:
                if s.detected and s.expected_hz / unit <= fmax:
                    ax.axvline(s.expected_hz / unit, color=colour, lw=0.6, ls="--", alpha=0.6)


_MAX_SHAFT_MARKS = 300


def _shafts(ax: Any, result: Any, fmax: float, bottom: float) -> None:
    """Mark the harmonics of each turning race along the axis: 1X, 2X, ..."""
    ff = result.fault_frequencies
    for name, f, marker in (("inner", abs(ff.inner_race_hz), "v"),
                            ("outer", abs(ff.outer_race_hz), "^")):
        if f <= 0:
            continue
        if fmax / f > _MAX_SHAFT_MARKS:
            # the marks would merge into a line (a race barely turning: billions of them);
            # a row cut short would look like harmonics missing, so none, and say so
            ax.plot([], [], ls="none", marker=marker, color="0.4",
                    label=f"{name}-race speed harmonics not marked (1X = {f:.3g} Hz: over "
                          f"{_MAX_SHAFT_MARKS} under the spectrum)")
            continue
        m = np.arange(1, int(fmax / f) + 1)
        if m.size == 0:
            continue
        ax.plot(m * f, np.full(m.size, bottom), ls="none", marker=marker, ms=4, color="0.4",
                label=f"{name}-race speed harmonics (1X = {f:.2f} Hz)")
        for k in m[:10]:
            ax.annotate(f"{k}X", (k * f, bottom), fontsize="xx-small", color="0.4",
                        ha="center", va="bottom", xytext=(0, 3), textcoords="offset points")


def _spectrum_panel(ax: Any, freqs: np.ndarray, ratio: np.ndarray, fmax: float,
                    colour: str, label: str) -> tuple[float, float]:
    keep = (freqs > 0) & (freqs <= fmax)
    y = _db(ratio[keep])
    ax.plot(freqs[keep], y, color=colour, lw=0.7, label=label)
    top = float(np.max(y)) + 3.0 if y.size else 10.0
    bottom = min(-3.0, float(np.percentile(y, 1)) if y.size else -3.0)
    ax.set_ylim(bottom, top)
    ax.set_xlim(0, fmax)
    ax.axhline(0.0, color="0.7", lw=0.5)
    ax.set_ylabel("dB over the floor")
    return top, bottom


def plot_diagnosis(result: Any, ax: Any = None, *, prediction: bool = True) -> Any:
    """Plot a :class:`~cmtool.diagnose.DiagnosisResult`.

    The deciding envelope spectrum in dB over its own floor, up to the highest
    marked harmonic; every harmonic of the fault families marked and labelled
    (``kxBPFO``), solid where it stands out and dotted where it does not, the
    decided family's sidebands dashed; the harmonics of each turning race
    along the axis (1X, 2X, ...); the demodulation band, channel, verdict and
    severity in the title. Below it, when ``ax`` is None and ``prediction`` is
    True, the dynamic model's envelope spectrum of the same fault read the
    same way (:meth:`~cmtool.diagnose.DiagnosisResult.prediction`), for its
    pattern only.

    Parameters
    ----------
    result : DiagnosisResult
    ax : matplotlib Axes or None, optional
        Axes to draw the measured spectrum on (then no prediction panel); a new
        figure when None.
    prediction : bool, optional
        Whether to add the model's panel (only with ``ax=None`` and a fault).

    Returns
    -------
    matplotlib.axes.Axes
        The axes of the measured spectrum.
    """
    pred, tracked, rows = _layout(result, prediction and ax is None)
    if ax is None:
        # pyplot only for a figure of its own (see _render)
        from ._render import new_axes

        _, axes = new_axes(rows, 1, figsize=_figsize(rows), squeeze=False, sharex=not tracked)
        return _draw(result, axes[:, 0], pred, tracked)
    return _draw(result, [ax], None, tracked)


def render_diagnosis_png(result: Any, *, dpi: float = 100.0, prediction: bool = True) -> bytes:
    """Return the figure of :func:`plot_diagnosis` (``ax=None``) as PNG bytes, without pyplot.

    The same panels as ``result.plot()``: the model's below the measured
    spectrum, or at varying speed the race speeds; drawn off-screen as
    :func:`~cmtool.plotting.render_png` draws (for worker processes and
    threads). :func:`~cmtool.plotting.render_png` given ``result.plot``
    draws on one axes it is given, so the measured spectrum alone.

    Parameters
    ----------
    result : DiagnosisResult
    dpi : float, optional
    prediction : bool, optional
        Whether to add the model's panel (as in :func:`plot_diagnosis`).

    Returns
    -------
    bytes

    Raises
    ------
    InvalidParameterError
        If ``dpi`` is not a positive finite number or makes too large an image.
    """
    from ._render import off_screen_figure, png_bytes

    pred, tracked, rows = _layout(result, prediction)
    fig = off_screen_figure(_figsize(rows), dpi)
    axes = fig.subplots(rows, 1, squeeze=False, sharex=not tracked)
    _draw(result, axes[:, 0], pred, tracked)
    return png_bytes(fig)


def _figsize(rows: int) -> tuple[float, float]:
    return (10.0, 4.2 * rows)


def _layout(result: Any, prediction: bool) -> tuple[Any, bool, int]:
    """Return the model's prediction to draw (or None), whether at varying speed, the rows."""
    tracked = result.speed is not None and any(e.domain != "time" for e in result.evidence)
    # at varying speed the model (constant speeds) has no counterpart: the speeds instead
    pred = result.prediction() if (prediction and result.is_faulty and not tracked) else None
    return pred, tracked, 2 if (pred is not None or tracked) else 1


def _draw(result: Any, axes: Any, pred: Any, tracked: bool) -> Any:
    """Draw the measured spectrum on ``axes[0]`` and, if there is one, the lower panel."""
    ax = axes[0]
    own = len(axes) > 1
    ff = result.fault_frequencies
    unit = 1.0
    if tracked:  # x in orders of the decided (else the strongest) family's fault phase
        lead = (result.evidence_for(str(result.fault)) if result.is_faulty else
                max(result.evidence, key=lambda e: e.log10_p))
        unit = lead.expected_hz
    top_line = max((h.expected_hz for ev in result.evidence for h in ev.harmonics
                    if not math.isnan(h.expected_hz)), default=5 * max(ff.bpfi, ff.bpfo, 1.0))
    fmax = 1.04 * top_line / unit
    if not fmax <= MAX_DRAWN:
        # race speeds near 1e308 put the 5th harmonic (and its 4 % margin) at inf, which
        # matplotlib refuses as a limit, and its tick steps overflow well before that
        fmax = MAX_DRAWN
    spectrum = result.spectrum
    if spectrum is not None:
        top, bottom = _spectrum_panel(ax, np.asarray(spectrum.freqs) / unit,
                                      np.asarray(spectrum.ratio), fmax, "k", "measured")
    else:
        top, bottom = 10.0, -3.0
        ax.set_xlim(0, fmax)
        ax.set_ylim(bottom, top)
        # the note quotes channel names: drawn as text ('$' is no mathtext), wrapped and
        # bounded inside the axes however long they are
        why = textwrap.fill(one_line("no spectrum: " + (result.notes[-1] if result.notes
                                                        else "")),
                            width=_NOTE_CHARS, max_lines=_NOTE_LINES, placeholder=" ...")
        ax.text(0.5, 0.5, why, transform=ax.transAxes, ha="center", va="center",
                fontsize="small", parse_math=False)
    _families(ax, result, top, fmax, unit)
    if not tracked:  # shaft harmonics are lines only at constant speeds
        _shafts(ax, result, fmax, bottom)
    sev = result.severity
    width = ("" if sev.defect_width_mm is None else
             f", width {sev.defect_width_mm:.2f} +- {sev.width_uncertainty_mm:.2f} mm")
    band = ("" if result.band_hz is None else
            f"demodulated {result.band_hz[0]:.0f}-{result.band_hz[1]:.0f} Hz, ")
    domain = "" if not tracked else f"envelope order spectrum on the {_LINE[lead.fault]} phase, "
    channel = ("no channel decided" if result.channel is None
               else f"channel {drawn_name(result.channel)}")
    ax.set_title(f"{result.fault} (confidence {result.confidence:.2f}), severity "
                 f"{sev.level}{width}\n{domain}{band}{channel}",
                 fontsize="medium", parse_math=False)
    _legend(ax)
    if tracked:
        ax.set_xlabel(f"Order of the {_LINE[lead.fault]} phase (1 = {unit:.2f} Hz at the mean "
                      "speed)")
        if own:
            from ._speed import plot_speed_profile

            duration = result.metadata.get("duration_s")
            plot_speed_profile(result.speed, axes[1], duration=duration)
    elif pred is not None:
        pax = axes[1]
        ptop, _ = _spectrum_panel(pax, np.asarray(pred.freqs), np.asarray(pred.ratio), fmax,
                                  "tab:purple", "dynamic model")
        _families(pax, result, ptop, fmax)
        pax.set_title(f"dynamic model: {pred.fault}, {pred.defect_width_mm:g} mm, "
                      f"{pred.radial_load:g} N, demodulated "
                      f"{pred.band_hz[0]:.0f}-{pred.band_hz[1]:.0f} Hz (its own transfer path: "
                      "compare the pattern, not the levels)", fontsize="small")
        pax.set_xlabel("Frequency [Hz]")
        _legend(pax)
    else:
        ax.set_xlabel("Frequency [Hz]")
    return ax


def _legend(ax: Any) -> None:
    # races that do not turn relative to each other draw no fault line: nothing to name, and
    # matplotlib warns of an empty legend
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize="x-small")
