"""Frozen results of the diagnosis."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from ..bearing import FaultFrequencies

if TYPE_CHECKING:
    from ._config import DiagnosisConfig

__all__ = [
    "DiagnosisResult",
    "FaultEvidence",
    "LineMatch",
    "ModelPrediction",
    "SeverityEstimate",
    "SeverityLevel",
    "Verdict",
]


class Verdict(StrEnum):
    """The classes of the diagnosis."""

    HEALTHY = "healthy"
    INNER_RACE = "inner_race"
    OUTER_RACE = "outer_race"
    ROLLING_ELEMENT = "rolling_element"
    INCONCLUSIVE = "inconclusive"


class SeverityLevel(StrEnum):
    """Coarse severity of a defect."""

    NONE = "none"
    INCIPIENT = "incipient"
    MODERATE = "moderate"
    SEVERE = "severe"


def _num(value: float | None, digits: int = 6) -> float | None:
    """Return a JSON-safe rounded float (None for None/NaN/Inf)."""
    if value is None:
        return None
    value = float(value)
    if not math.isfinite(value):
        return None
    return float(f"{value:.{digits}g}")


@dataclass(frozen=True, slots=True, kw_only=True)
class LineMatch:
    """One expected spectral line and what was found there.

    Attributes
    ----------
    label : str
        ``'1x'``, ``'2x'``, ... for harmonics; ``'1x-1fm'``, ``'1x+1fm'`` for sidebands.
    expected_hz : float
        Where the line is expected after the family's slip/speed scale [Hz].
    found_hz : float
        Frequency of the largest bin near it [Hz].
    amplitude : float
        Envelope-spectrum amplitude there (units of the squared envelope).
    snr_db : float
        Amplitude over the local noise floor (median), in dB (``20 log10``).
    detected : bool
        Whether ``snr_db`` reaches the detection threshold.
    """

    label: str
    expected_hz: float
    found_hz: float
    amplitude: float
    snr_db: float
    detected: bool

    def to_dict(self) -> dict[str, Any]:
        """Return the match as JSON-safe values."""
        return {"label": self.label, "expected_hz": _num(self.expected_hz),
                "found_hz": _num(self.found_hz), "amplitude": _num(self.amplitude),
                "snr_db": _num(self.snr_db, 4), "detected": bool(self.detected)}


@dataclass(frozen=True, slots=True, kw_only=True)
class FaultEvidence:
    """Evidence for one fault type on one channel and demodulation band.

    Attributes
    ----------
    fault : str
        ``'inner_race'``, ``'outer_race'``, ``'rolling_element'`` (or
        ``'load_zone'`` for the healthy varying-compliance family).
    expected_hz : float
        Kinematic fault line without slip [Hz].
    scale : float
        Common factor of the whole family that fitted best (1 = no slip).
    harmonics, sidebands : tuple of LineMatch
    n_detected : int
        Harmonics found (a harmonic counts when its line, or a pair of its
        sidebands for a modulated fault, reaches the threshold).
    strength_db : float
        Sum of the clipped line-to-floor ratios of the found harmonics [dB].
    score : float
        Rule-based score in [0, 1].
    channel : str
    band_hz : tuple of float or None
        Demodulation band; None for the full band.
    impulsiveness : float
        Excess kurtosis of the demodulated band.
    """

    fault: str
    expected_hz: float
    scale: float
    harmonics: tuple[LineMatch, ...]
    sidebands: tuple[LineMatch, ...]
    n_detected: int
    strength_db: float
    score: float
    channel: str
    band_hz: tuple[float, float] | None
    impulsiveness: float

    def describe(self) -> str:
        """One line saying what was found."""
        found = [m.label for m in self.harmonics if m.detected]
        sb = sum(m.detected for m in self.sidebands)
        return (f"{self.fault}: {self.n_detected}/{len(self.harmonics)} harmonics of "
                f"{self.expected_hz * self.scale:.2f} Hz found ({', '.join(found) or 'none'}), "
                f"{sb} sideband(s), strength {self.strength_db:.1f} dB, score {self.score:.2f}")

    def to_dict(self) -> dict[str, Any]:
        """Return the evidence as JSON-safe values."""
        return {
            "fault": self.fault,
            "expected_hz": _num(self.expected_hz),
            "matched_hz": _num(self.expected_hz * self.scale),
            "scale": _num(self.scale),
            "n_detected": int(self.n_detected),
            "strength_db": _num(self.strength_db, 4),
            "score": _num(self.score, 4),
            "channel": self.channel,
            "band_hz": None if self.band_hz is None else [_num(b) for b in self.band_hz],
            "impulsiveness": _num(self.impulsiveness, 4),
            "harmonics": [m.to_dict() for m in self.harmonics],
            "sidebands": [m.to_dict() for m in self.sidebands],
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class SeverityEstimate:
    """Severity of the diagnosed defect.

    Attributes
    ----------
    level : SeverityLevel
    defect_width_mm : float or None
        Estimated defect width [mm], when the model reference supports it.
    width_uncertainty_mm : float or None
        One-sigma uncertainty of the width [mm].
    sr : float
        Square-root (SR) amplitude of the analysed channel in SI units,
        ``(mean sqrt|x|)^2``.
    index : float or None
        Relative severity index (the fault family's strength in dB), usable to
        rank recordings of one machine when no width can be given.
    method : str
        ``'model'`` (width from the model reference), ``'relative'`` or ``'none'``.
    note : str
        How the estimate was obtained or why no width is given.
    """

    level: SeverityLevel
    defect_width_mm: float | None
    width_uncertainty_mm: float | None
    sr: float
    index: float | None
    method: str
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Return the severity as JSON-safe values."""
        return {"level": str(self.level), "defect_width_mm": _num(self.defect_width_mm, 4),
                "width_uncertainty_mm": _num(self.width_uncertainty_mm, 3),
                "sr": _num(self.sr, 5), "index": _num(self.index, 4),
                "method": self.method, "note": self.note}


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ModelPrediction:
    """The model's envelope spectrum for the diagnosed fault, for comparison.

    Attributes
    ----------
    fault : str
    defect_width_mm : float
        Width simulated [mm].
    freqs : ndarray
        Frequencies [Hz].
    amplitude : ndarray
        Envelope spectrum of the simulation, normalised to its noise floor.
    """

    fault: str
    defect_width_mm: float
    freqs: np.ndarray
    amplitude: np.ndarray


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class DiagnosisResult:
    """What :func:`~cmtool.diagnose.diagnose` found.

    Attributes
    ----------
    fault : Verdict
        ``healthy``, ``inner_race``, ``outer_race``, ``rolling_element`` or
        ``inconclusive``.
    confidence : float
        In [0, 1].
    severity : SeverityEstimate
    evidence : tuple of FaultEvidence
        The three fault families (and the load-zone family) on the channel
        and band that decided.
    fault_frequencies : FaultFrequencies
    channel : str or None
        Channel that decided (None when no channel could be analysed).
    band_hz : tuple of float or None
        Demodulation band used on that channel (None = full band).
    spectrum : object or None
        The envelope spectrum (:class:`cmtool.dsp.Spectrum`) that decided.
    prediction : ModelPrediction or None
    indicators : mapping of str to float
        Time-domain indicators of the decisive channel (SI units).
    notes : tuple of str
        What was checked, noticed or why the result is inconclusive.
    channels : mapping of str to str
        Per analysed channel, its own verdict or why it was skipped.
    config : DiagnosisConfig
    """

    fault: Verdict
    confidence: float
    severity: SeverityEstimate
    evidence: tuple[FaultEvidence, ...]
    fault_frequencies: FaultFrequencies
    channel: str | None
    band_hz: tuple[float, float] | None
    spectrum: Any
    prediction: ModelPrediction | None
    indicators: Mapping[str, float]
    notes: tuple[str, ...]
    channels: Mapping[str, str]
    config: DiagnosisConfig
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "indicators", MappingProxyType(dict(self.indicators)))
        object.__setattr__(self, "channels", MappingProxyType(dict(self.channels)))
        object.__setattr__(self, "metadata", MappingProxyType(dict(self.metadata)))

    @property
    def is_faulty(self) -> bool:
        """Whether a fault is claimed."""
        return self.fault in (Verdict.INNER_RACE, Verdict.OUTER_RACE, Verdict.ROLLING_ELEMENT)

    def evidence_for(self, fault: str) -> FaultEvidence | None:
        """Return the evidence of one fault family (None if absent)."""
        for ev in self.evidence:
            if ev.fault == fault:
                return ev
        return None

    def summary(self) -> str:
        """Return a readable multi-line summary."""
        from ._report import summary

        return summary(self)

    def to_dict(self, *, include_spectrum: bool = False) -> dict[str, Any]:
        """Return the result as JSON-safe values (the keys of ``cmtool diagnose --json``)."""
        from ._report import to_dict

        return to_dict(self, include_spectrum=include_spectrum)

    def plot(self, ax: Any = None) -> Any:
        """Plot the envelope spectrum, expected families, model prediction and verdict.

        Returns the axes (see :func:`cmtool.plotting.plot_diagnosis`).
        """
        from ..plotting import plot_diagnosis

        return plot_diagnosis(self, ax=ax)
