"""Readable summary and JSON-safe dictionary of a :class:`DiagnosisResult`."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._frozen import thawed
from .._json import json_float
from ._results import hz_text

if TYPE_CHECKING:
    from ._results import DiagnosisResult

__all__ = ["SCHEMA", "summary", "to_dict"]

SCHEMA = 1
"""Version of the keys of :func:`to_dict` (``schema``); raised when a key changes meaning."""


def to_dict(result: DiagnosisResult, *, include_spectrum: bool = False) -> dict[str, Any]:
    """Return the keys of ``cmtool diagnose --json`` (JSON-safe values).

    Units are in the keys' names (``_hz``, ``_mm``, ``_db``, ``_n``, ``_s``; ``fs`` in Hz,
    ``severity.index`` in dB). The ``indicators`` ``rms``, ``peak`` and ``sr`` (and
    ``severity.sr``) are in the SI unit of the deciding channel's quantity, m/s^2 for an
    acceleration channel whatever its own unit (a channel in g included); ``crest_factor``
    and ``kurtosis`` have no unit. ``log10_p`` and ``sideband_log10_p`` are ``-log10`` of
    p-values.
    """
    from .. import __version__

    ff = result.fault_frequencies
    out: dict[str, Any] = {
        "format": "cmtool-diagnosis",
        "schema": SCHEMA,
        "cmtool_version": __version__,
        "fault": str(result.fault),
        "confidence": json_float(result.confidence, 3),
        "severity": result.severity.to_dict(),
        "fault_frequencies_hz": {k: json_float(getattr(ff, k)) for k in
                                 ("ftf", "bpfo", "bpfi", "bsf", "two_bsf", "load_zone")},
        "evidence": [ev.to_dict() for ev in result.evidence],
        "channel": result.channel,
        "band_hz": None if result.band_hz is None else [json_float(b) for b in result.band_hz],
        "indicators": {k: json_float(v) for k, v in result.indicators.items()},
        "channels": dict(result.channels),
        "notes": list(result.notes),
        "metadata": {k: (json_float(v) if isinstance(v, float) else _finite(thawed(v)))
                     for k, v in result.metadata.items()},
    }
    if include_spectrum and result.spectrum is not None:
        out["spectrum"] = {"freqs": np.asarray(result.spectrum.freqs).tolist(),
                           "ratio_db": (10 * np.log10(np.maximum(result.spectrum.ratio, 1e-12))
                                        ).tolist()}
    return out


def _finite(value: Any) -> Any:
    """Return JSON ``value`` with None for its nested NaN and Inf (strict JSON has neither)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def summary(result: DiagnosisResult) -> str:
    """Return a readable multi-line summary of the verdict and its evidence."""
    ff = result.fault_frequencies
    sev = result.severity
    lines = [f"Verdict: {result.fault} (confidence {result.confidence:.2f})"]
    if result.band_hz is not None:
        lines.append(f"Channel: {result.channel}, band {result.band_hz[0]:.0f}-"
                     f"{result.band_hz[1]:.0f} Hz")
    lines.append(f"Fault lines: BPFO {hz_text(ff.bpfo)} Hz, BPFI {hz_text(ff.bpfi)} Hz, "
                 f"2xBSF {hz_text(ff.two_bsf)} Hz, FTF {hz_text(ff.ftf)} Hz, "
                 f"load zone {hz_text(ff.load_zone)} Hz")
    if sev.defect_width_mm is not None:
        width = (f"defect width {sev.defect_width_mm:.2f} +- "
                 f"{sev.width_uncertainty_mm:.2f} mm")
    elif sev.method == "none":
        # an inconclusive verdict has not ruled a defect out
        width = "no defect" if result.fault == "healthy" else "no fault decided"
    else:
        width = "no width"
    idx = "" if sev.index is None else f", index {sev.index:.1f} dB"
    # the indicators are in the SI unit of the channel's quantity, not the channel's own (g)
    unit = " (SI units)" if result.indicator_unit is None else f" {result.indicator_unit}"
    # NaN when no channel was analysed (races without relative motion, ...)
    sr = ("SR amplitude not available" if sev.sr is None or not math.isfinite(sev.sr)
          else f"SR amplitude {sev.sr:.4g}{unit}")
    lines.append(f"Severity: {sev.level} ({width}; {sr}{idx})")
    if sev.note:
        lines.append(f"  {sev.note}")
    if result.evidence:
        # said once: "evidence 4.0", "(15.6)" and the channels' "(4.0)" are these numbers
        lines.append("Evidence (numbers are -log10 of p-values: 3 is p = 0.001; a family's is "
                     "corrected for every band, hypothesis and channel tried, and a fault "
                     f"needs at least {result.config.detection_log10_p:g}; its sidebands' in "
                     "parentheses):")
        lines.extend(f"  {ev.describe()}" for ev in result.evidence)
    if result.channels:
        lines.append("Channels: " + ", ".join(f"{k}: {v}" for k, v in result.channels.items()))
    if result.notes:
        lines.append("Notes:")
        lines.extend(f"  - {n}" for n in result.notes)
    return "\n".join(lines)
