"""Plot of a diagnosis: envelope spectrum, expected families, model prediction, verdict."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_diagnosis"]

_COLOURS = {"inner_race": "tab:red", "outer_race": "tab:blue",
            "rolling_element": "tab:green", "load_zone": "tab:gray"}


def plot_diagnosis(result: Any, ax: Any = None) -> Any:
    """Plot a :class:`~cmtool.diagnose.DiagnosisResult`.

    The measured envelope spectrum (normalised to its median) with the expected
    harmonic families (solid: found, dotted: not found) and their sidebands,
    the model's predicted envelope spectrum mirrored below it, and the verdict
    in the title.

    Parameters
    ----------
    result : DiagnosisResult
    ax : matplotlib Axes or None, optional
        Axes to draw on; a new figure when None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(10, 5))
    ff = result.fault_frequencies
    fmax = (result.config.n_harmonics + 0.5) * max(ff.bpfi, ff.bpfo, ff.two_bsf)
    spectrum = result.spectrum
    if spectrum is not None:
        f = np.asarray(spectrum.freqs)
        a = np.asarray(spectrum.amplitude)
        keep = (f > 0) & (f <= fmax)
        floor = float(np.median(a[keep])) if keep.any() else 1.0
        floor = floor if floor > 0 else 1.0
        ax.plot(f[keep], a[keep] / floor, color="k", lw=0.7, label="measured")
    pred = result.prediction
    if pred is not None and len(pred.freqs):
        keep = np.asarray(pred.freqs) <= fmax
        ax.plot(np.asarray(pred.freqs)[keep], -np.asarray(pred.amplitude)[keep],
                color="tab:purple", lw=0.7,
                label=f"model, {pred.fault} {pred.defect_width_mm:g} mm (mirrored)")
    ax.axhline(0.0, color="0.6", lw=0.5)
    for ev in result.evidence:
        colour = _COLOURS.get(ev.fault, "tab:orange")
        for i, h in enumerate(ev.harmonics):
            ax.axvline(h.expected_hz, color=colour, lw=1.0 if h.detected else 0.6,
                       ls="-" if h.detected else ":", alpha=0.8,
                       label=f"{ev.fault} family" if i == 0 else None)
        for s in ev.sidebands:
            if s.detected:
                ax.axvline(s.expected_hz, color=colour, lw=0.5, ls="--", alpha=0.6)
    ax.set_xlim(0, fmax)
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel("Envelope spectrum / median")
    sev = result.severity
    width = "" if sev.defect_width_mm is None else (
        f", width {sev.defect_width_mm:.2f} +- {sev.width_uncertainty_mm:.2f} mm")
    ax.set_title(f"{result.fault} (confidence {result.confidence:.2f}), severity "
                 f"{sev.level}{width}; channel {result.channel}")
    ax.legend(loc="upper right", fontsize="small")
    return ax
