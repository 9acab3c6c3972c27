"""Frozen results of the diagnosis."""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from enum import StrEnum
from typing import Any

import numpy as np

from .._frozen import FrozenMapping, FrozenValue, ReadOnlyArrays, deep_frozen
from .._json import json_float
from .._validation import (
    MAX_FS,
    check_finite_number,
    check_in_range,
    check_option,
    check_positive,
    check_real,
    check_sequence_of,
    invalid,
    real_array,
    shown,
)
from ..bearing import BearingGeometry, FaultFrequencies, OperatingCondition
from ..recording import SI_UNITS
from ..speed import SpeedProfile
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


_INDICATOR_KEYS = ("rms", "peak", "crest_factor", "kurtosis", "sr")
"""Keys of :attr:`DiagnosisResult.indicators`, always present (NaN when not measured)."""

_FAULTS = ("inner_race", "outer_race", "rolling_element")

_KINEMATIC = {"inner_race": "BPFI", "outer_race": "BPFO", "rolling_element": "2xBSF"}
"""Name of each family's kinematic line (its ``expected_hz``), as the summary lists them."""

_SI_UNITS = tuple(SI_UNITS.values())
"""Units of :attr:`DiagnosisResult.indicator_unit`: acceleration, velocity, displacement."""

_MAX_FLOAT = sys.float_info.max


def hz_text(value: float) -> str:
    """Return a frequency [Hz] for a summary: to 0.01 Hz, or 6 digits above any sample rate.

    A line above :data:`~cmtool._validation.MAX_FS` is measured by no recording, and
    1e308 rpm would print a BPFO of over 300 digits.

    Examples
    --------
    >>> hz_text(107.36456), hz_text(5.97e306)
    ('107.36', '5.97e+306')
    """
    return f"{value:.2f}" if abs(value) <= MAX_FS else f"{value:.6g}"


def _check_text(name: str, value: Any) -> None:
    if not isinstance(value, str):
        raise invalid(name, "text", value)


def _check_band(band: Any) -> None:
    pair = isinstance(band, tuple) and len(band) == 2 and all(
        isinstance(b, float | int) and not isinstance(b, bool) for b in band)
    # an int beyond float64 (10**400) was a bare OverflowError in math.isfinite
    if not (pair and all(abs(b) <= _MAX_FLOAT and math.isfinite(b) for b in band)
            and 0 <= band[0] < band[1]):
        raise invalid("band_hz", "pairs (low, high) of finite frequencies, 0 <= low < high",
                      tuple(map(shown, band)) if pair else band)


def _check_instance(name: str, value: Any, kind: type | tuple[type, ...], what: str) -> None:
    if not isinstance(value, kind):
        raise invalid(name, what, type(value).__name__)


def _check_json(name: str, value: Any) -> None:
    """Refuse what ``to_dict()`` could not write as JSON (numpy ints, bytes, objects)."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            if not isinstance(key, str):
                raise invalid(name, "mappings of text keys to JSON values", shown(key))
            _check_json(name, item)
    elif isinstance(value, list | tuple):
        for item in value:
            _check_json(name, item)
    elif value is not None and not isinstance(value, bool | int | float | str):
        raise invalid(name, "mappings of text keys to JSON values (None, bools, ints, floats, "
                      "text, and lists and mappings of them)", f"a {type(value).__name__}")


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


# the frozen results compare as values (FrozenValue): a pickled copy is equal to its
# original, also where a line was not tested and its fields are NaN
@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class LineMatch(FrozenValue):
    """One predicted spectral line and what was found there.

    Attributes
    ----------
    label : str
        ``'1x'``, ``'2x'``, ... for harmonics; ``'1x-1fm'``, ``'1x+1fm'`` for sidebands.
    expected_hz : float
        Where the line is expected after the family's scale [Hz].
    found_hz : float
        The highest bin within one bin of it [Hz].
    snr_db : float
        Its height over the local floor of the envelope spectrum [dB] (NaN where
        not tested: on a shaft line or beyond the spectrum).
    p_value : float
        Fraction of the spectrum's unexplained bins at least as high (NaN where
        not tested).
    """

    label: str
    expected_hz: float
    found_hz: float
    snr_db: float
    p_value: float

    def __post_init__(self) -> None:
        # built by hand too: checked, not converted (diagnose() builds Python floats)
        _check_text("label", self.label)
        check_finite_number("expected_hz", self.expected_hz)
        check_finite_number("found_hz", self.found_hz)
        check_real("snr_db", self.snr_db)
        p = check_real("p_value", self.p_value)
        if not (math.isnan(p) or 0.0 <= p <= 1.0):
            raise invalid("p_value", "numbers from 0 to 1 and NaN (not tested)", self.p_value)

    @property
    def detected(self) -> bool:
        """Whether the line stands out: at most 1 % of the unexplained bins are as high."""
        return bool(self.p_value <= 0.01)

    def to_dict(self) -> dict[str, Any]:
        """Return the match as JSON-safe values."""
        return {"label": self.label, "expected_hz": json_float(self.expected_hz),
                "found_hz": json_float(self.found_hz), "snr_db": json_float(self.snr_db, 3),
                "p_value": json_float(self.p_value, 3), "detected": self.detected}


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class FaultEvidence(FrozenValue):
    """The evidence for one fault family, where it was strongest.

    Attributes
    ----------
    fault : str
        ``'inner_race'``, ``'outer_race'`` or ``'rolling_element'``.
    expected_hz : float
        Kinematic fault line (no slip) [Hz].
    scale : float
        Common factor of the family that fitted (1 = the kinematic line).
    channel : str
    band_hz : tuple of float
        Demodulation band [Hz].
    harmonics, sidebands : tuple of LineMatch
    log10_p : float
        ``-log10`` of the family's p-value, corrected for every band,
        hypothesis and channel tried: the evidence, in decades.
    sideband_log10_p : float
        ``-log10`` of the p-value of the predicted sidebands (0: none predicted).
    modulation_confirmed : bool or None
        Whether the predicted sidebands are seen (None: none predicted or
        closer than the resolution allows).
    strength_db : float
        Mean height of the tested harmonics over the floor [dB].
    kurtosis : float
        Excess kurtosis of the band's complex envelope (0 for Gaussian noise).
    domain : {'time', 'fault phase'}
        Where the spectrum was read: in time at constant speeds, or on the
        fault line's phase (order tracking; frequencies are then the mean rate
        times the order, ``expected_hz`` the mean fault line).
    """

    fault: str
    expected_hz: float
    scale: float
    channel: str
    band_hz: tuple[float, float]
    harmonics: tuple[LineMatch, ...]
    sidebands: tuple[LineMatch, ...]
    log10_p: float
    sideband_log10_p: float
    modulation_confirmed: bool | None
    strength_db: float
    kurtosis: float
    domain: str = "time"

    def __post_init__(self) -> None:
        # built by hand too: an expected_hz of 0 was a ZeroDivisionError in to_dict()
        check_option("fault", self.fault, _FAULTS)
        check_positive("expected_hz", self.expected_hz)
        check_positive("scale", self.scale)
        _check_text("channel", self.channel)
        _check_band(self.band_hz)
        for name in ("harmonics", "sidebands"):
            object.__setattr__(self, name, check_sequence_of(name, getattr(self, name), LineMatch))
        for name in ("log10_p", "sideband_log10_p"):
            check_finite_number(name, getattr(self, name))
        check_real("strength_db", self.strength_db)
        check_real("kurtosis", self.kurtosis)
        if self.modulation_confirmed is not None and not isinstance(self.modulation_confirmed,
                                                                    bool):  # JSON's own
            raise invalid("modulation_confirmed", "True, False and None",
                          self.modulation_confirmed)
        check_option("domain", self.domain, ("time", "fault phase"))

    @property
    def n_detected(self) -> int:
        """Harmonics that stand out (see :attr:`LineMatch.detected`)."""
        return sum(h.detected for h in self.harmonics)

    def describe(self) -> str:
        """Return one line saying what was found.

        The fitted line with the kinematic one beside it, the harmonics that stand
        out and those not tested (on a line of the healthy machine or beyond the
        spectrum: neither for nor against the fault), the evidence and the
        sidebands' as ``-log10 p``.
        """
        found = [h.label for h in self.harmonics if h.detected]
        sb = ("no sidebands predicted" if self.modulation_confirmed is None else
              f"sidebands {'seen' if self.modulation_confirmed else 'not seen'} "
              f"({self.sideband_log10_p:.1f}{_untested(self.sidebands, '; ')})")
        fitted = hz_text(self.expected_hz * self.scale)
        kinematic = (f"{_KINEMATIC[self.fault]} {'' if self.domain == 'time' else 'mean '}"
                     f"{hz_text(self.expected_hz)} Hz, {_percent(self.scale - 1)} %")
        line = (f"{fitted} Hz ({kinematic})" if self.domain == "time" else
                f"order {self.scale:.3f} of the fault phase (mean {fitted} Hz; {kinematic})")
        return (f"{self.fault}: {self.n_detected}/{len(self.harmonics)} harmonics of "
                f"{line} stand out "
                f"({', '.join(found) or 'none'}{_untested(self.harmonics, '; ')}), "
                f"evidence {self.log10_p:.1f}, {sb}, "
                f"{self.strength_db:.1f} dB over the floor, band "
                f"{self.band_hz[0]:.0f}-{self.band_hz[1]:.0f} Hz on {self.channel}")

    def to_dict(self) -> dict[str, Any]:
        """Return the evidence as JSON-safe values."""
        return {
            "fault": self.fault,
            "expected_hz": json_float(self.expected_hz),
            "matched_hz": json_float(self.expected_hz * self.scale),
            "scale": json_float(self.scale),
            "channel": self.channel,
            "band_hz": [json_float(b) for b in self.band_hz],
            "log10_p": json_float(self.log10_p, 4),
            "sideband_log10_p": json_float(self.sideband_log10_p, 4),
            "modulation_confirmed": self.modulation_confirmed,
            "n_detected": self.n_detected,
            "strength_db": json_float(self.strength_db, 4),
            "kurtosis": json_float(self.kurtosis, 4),
            "domain": self.domain,
            "harmonics": [{**m.to_dict(), "order": json_float(m.found_hz / self.expected_hz)}
                          for m in self.harmonics],
            "sidebands": [{**m.to_dict(), "order": json_float(m.found_hz / self.expected_hz)}
                          for m in self.sidebands],
        }


def _percent(fraction: float) -> str:
    """``fraction`` in signed percent to 0.1, without a '-0.0' for a tiny negative one."""
    return f"{round(100 * fraction, 1) + 0.0:+.1f}"


def _untested(lines: tuple[LineMatch, ...], lead: str) -> str:
    """``lead`` and the labels of the lines not tested (NaN p-value), or nothing."""
    labels = [m.label for m in lines if math.isnan(m.p_value)]
    return f"{lead}{', '.join(labels)} not tested" if labels else ""


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SeverityEstimate(FrozenValue):
    """Severity of the diagnosed defect.

    Attributes
    ----------
    level : SeverityLevel
    defect_width_mm : float or None
        Defect width along the rolling direction [mm], from the time an element
        spends over it; None where the sample rate cannot resolve it.
    width_uncertainty_mm : float or None
        One-sigma uncertainty of the width [mm].
    resolvable_mm : float or None
        Smallest width this recording resolves [mm].
    sr : float
        Square-root (SR) amplitude of the deciding channel, ``(mean sqrt|x|)^2``,
        in SI units (the seed paper's indicator; it follows the amplitude scale).
    index : float or None
        The fault family's mean height over the floor [dB]: ranks recordings of
        one machine at one speed, is not a width.
    method : str
        ``'duration'`` (width from the entry-to-impact time), ``'relative'``
        (index only) or ``'none'`` (no fault).
    note : str
        How the estimate was made, or why there is no width.
    """

    level: SeverityLevel
    defect_width_mm: float | None
    width_uncertainty_mm: float | None
    resolvable_mm: float | None
    sr: float
    index: float | None
    method: str
    note: str = ""

    def __post_init__(self) -> None:
        # built by hand too: checked, not converted
        check_option("level", self.level, list(SeverityLevel))
        for name in ("defect_width_mm", "width_uncertainty_mm", "resolvable_mm"):
            if getattr(self, name) is not None:
                check_positive(name, getattr(self, name), allow_zero=True)
        if (self.width_uncertainty_mm is None) != (self.defect_width_mm is None):
            # a width without its uncertainty was a TypeError in summary()
            raise invalid("width_uncertainty_mm", "numbers >= 0 with a defect_width_mm and "
                          "None without one", self.width_uncertainty_mm)
        check_real("sr", self.sr)
        if self.index is not None:
            check_real("index", self.index)
        check_option("method", self.method, ("duration", "relative", "none"))
        _check_text("note", self.note)

    def to_dict(self) -> dict[str, Any]:
        """Return the severity as JSON-safe values."""
        return {"level": str(self.level), "defect_width_mm": json_float(self.defect_width_mm, 3),
                "width_uncertainty_mm": json_float(self.width_uncertainty_mm, 2),
                "resolvable_mm": json_float(self.resolvable_mm, 2),
                "sr": json_float(self.sr, 4), "index": json_float(self.index, 3),
                "method": self.method, "note": self.note}


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ModelPrediction(ReadOnlyArrays, FrozenValue):
    """The dynamic model's envelope spectrum for the diagnosed fault, for comparison.

    Attributes
    ----------
    fault : str
    defect_width_mm : float
        Width simulated [mm].
    radial_load : float
        Load simulated [N] (200 N when the recording states none).
    band_hz : tuple of float
        Demodulation band of the simulation [Hz].
    freqs : ndarray
        Frequencies [Hz].
    ratio : ndarray
        Envelope power over its running median (as the measured spectrum).

    Its arrays are read-only copies of those given. It compares as a value (equal to
    its pickled copy, arrays compared whole); it holds arrays, so it is not hashable.
    """

    __hash__ = None  # type: ignore[assignment]  # it holds arrays

    fault: str
    defect_width_mm: float
    radial_load: float
    band_hz: tuple[float, float]
    freqs: np.ndarray
    ratio: np.ndarray

    def __post_init__(self) -> None:
        # built by hand too: the caller's own arrays were made read-only, a list was an
        # AttributeError, and a fault of 'bogus' or a load of 'x' passed
        check_option("fault", self.fault, _FAULTS)
        check_positive("defect_width_mm", self.defect_width_mm)
        check_positive("radial_load", self.radial_load, allow_zero=True)
        _check_band(self.band_hz)
        arrays = {name: real_array(name, getattr(self, name), "1-D arrays of real numbers",
                                   finite=False) for name in ("freqs", "ratio")}
        if arrays["freqs"].ndim != 1 or arrays["ratio"].shape != arrays["freqs"].shape:
            raise invalid("ratio", "1-D arrays of one value per frequency",
                          f"shapes {arrays['ratio'].shape} and {arrays['freqs'].shape}")
        for name, arr in arrays.items():
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def to_dict(self) -> dict[str, Any]:
        """Return the prediction as JSON-safe values (the arrays as lists of floats).

        Examples
        --------
        >>> import numpy as np
        >>> p = ModelPrediction(fault="outer_race", defect_width_mm=0.5, radial_load=200.0,
        ...                     band_hz=(2000.0, 4000.0), freqs=np.array([0.0, 1.0]),
        ...                     ratio=np.array([1.0, 2.5]))
        >>> p.to_dict()["ratio"]
        [1.0, 2.5]
        """
        return {"fault": self.fault, "defect_width_mm": json_float(self.defect_width_mm),
                "radial_load": json_float(self.radial_load),
                "band_hz": [json_float(b) for b in self.band_hz],
                "freqs": [json_float(f, 17) for f in self.freqs.tolist()],
                "ratio": [json_float(r, 17) for r in self.ratio.tolist()]}


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class DiagnosisResult(FrozenValue):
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
        The three fault families, each where its evidence was strongest.
    fault_frequencies : FaultFrequencies
    channel : str or None
        Channel that decided (None when none could be analysed).
    band_hz : tuple of float or None
        Demodulation band of the deciding evidence.
    spectrum : object or None
        The envelope spectrum of that band (``freqs``, ``ratio``, ``floor``).
    indicators : mapping of str to float
        ``rms``, ``peak``, ``crest_factor``, ``kurtosis``, ``sr`` of the deciding
        channel; each key is always there, NaN when no channel was measured (an
        inconclusive result). ``rms``, ``peak`` and ``sr`` are in
        :attr:`indicator_unit`, the SI unit of the channel's quantity whatever its
        own unit (m/s^2 for a channel in g); ``crest_factor`` and ``kurtosis``
        have none (kurtosis 3 for Gaussian noise).
    notes : tuple of str
        What was checked, noticed, or why the result is inconclusive.
    channels : mapping of str to str
        Per channel, its own strongest family or why it was skipped.
    config : DiagnosisConfig
    bearing : BearingGeometry or None
        The bearing diagnosed.
    condition : OperatingCondition or None
        The race speeds and load used.
    metadata : mapping
        Bearing, speeds, load, sample rate and duration used (JSON-safe).
    speed : SpeedProfile or None
        The race speeds against time the families were order-tracked on (None:
        constant speeds).
    indicator_unit : {'m/s^2', 'm/s', 'm'} or None
        Unit of ``rms``, ``peak`` and ``sr`` of :attr:`indicators` and of
        ``severity.sr``: the SI unit of the deciding channel's quantity
        (acceleration, velocity or displacement); None when no channel was
        measured or not known (a result built without it). Not a key of
        :meth:`to_dict`, whose values are always in SI units.

    Notes
    -----
    A result is frozen all through: its mappings, the values nested in
    ``metadata`` (``speed_range_hz``: tuples) and its arrays are read-only. It
    compares as a value: equal to a result with the same fields, such as its
    pickled copy, where NaN equals NaN and arrays compare whole
    (:func:`cmtool._frozen.same_value`); it holds arrays, so it is not hashable.
    Its evidence, line matches and severity compare the same way and are hashable.
    """

    fault: Verdict
    confidence: float
    severity: SeverityEstimate
    evidence: tuple[FaultEvidence, ...]
    fault_frequencies: FaultFrequencies
    channel: str | None
    band_hz: tuple[float, float] | None
    spectrum: Any
    indicators: Mapping[str, float]
    notes: tuple[str, ...]
    channels: Mapping[str, str]
    config: DiagnosisConfig
    bearing: BearingGeometry | None = None
    condition: OperatingCondition | None = None
    metadata: Mapping[str, Any] = field(default_factory=dict)
    speed: Any = None
    indicator_unit: str | None = None

    __hash__ = None  # type: ignore[assignment]  # it holds arrays (the spectrum)

    def __post_init__(self) -> None:
        # built by hand too: checked, not converted (a confidence of "high", an evidence of
        # dicts or a config of None failed only later, in summary(), to_dict() or plot())
        check_option("fault", self.fault, list(Verdict))
        check_in_range("confidence", self.confidence, "numbers from 0 to 1",
                       lambda v: 0.0 <= v <= 1.0)
        _check_instance("severity", self.severity, SeverityEstimate, "SeverityEstimate objects")
        object.__setattr__(self, "evidence",
                           check_sequence_of("evidence", self.evidence, FaultEvidence))
        _check_instance("fault_frequencies", self.fault_frequencies, FaultFrequencies,
                        "FaultFrequencies objects")
        if self.channel is not None:
            _check_text("channel", self.channel)
        if self.band_hz is not None:
            _check_band(self.band_hz)
        if self.spectrum is not None and not all(hasattr(self.spectrum, a)
                                                 for a in ("freqs", "ratio")):
            # to_dict(include_spectrum=True) and plot() read them: an AttributeError there
            raise invalid("spectrum", "None and spectra with freqs and ratio",
                          f"a {type(self.spectrum).__name__}")
        _check_instance("indicators", self.indicators, Mapping,
                        "mappings of indicator names to numbers")
        for key, value in self.indicators.items():
            _check_text("indicators", key)
            check_real(f"indicators[{key!r}]", value)
        object.__setattr__(self, "notes", check_sequence_of("notes", self.notes, str))
        _check_instance("channels", self.channels, Mapping,
                        "mappings of channel names to text")
        for key, value in self.channels.items():
            _check_text("channels", key)
            _check_text(f"channels[{key!r}]", value)
        _check_instance("config", self.config, DiagnosisConfig, "DiagnosisConfig objects")
        if self.bearing is not None:
            _check_instance("bearing", self.bearing, BearingGeometry,
                            "BearingGeometry objects and None")
        if self.condition is not None:
            _check_instance("condition", self.condition, OperatingCondition,
                            "OperatingCondition objects and None")
        _check_instance("metadata", self.metadata, Mapping, "mappings")
        _check_json("metadata", self.metadata)
        if self.speed is not None:
            _check_instance("speed", self.speed, SpeedProfile, "SpeedProfile objects and None")
        if self.indicator_unit is not None:
            check_option("indicator_unit", self.indicator_unit, _SI_UNITS + (None,))
        # the documented keys, NaN where no channel was measured (to_dict writes null)
        indicators = dict(self.indicators)
        indicators.update({k: math.nan for k in _INDICATOR_KEYS if k not in indicators})
        object.__setattr__(self, "indicators", FrozenMapping(indicators))
        object.__setattr__(self, "channels", FrozenMapping(self.channels))
        # frozen all through: speed_range_hz is a mapping of lists
        object.__setattr__(self, "metadata", deep_frozen(self.metadata))

    def __repr__(self) -> str:
        # the spectrum's arrays printed whole (numpy shows up to 1000 values each) made a
        # result's repr over 30 kB; it is named by its size
        def text(name: str, value: Any) -> str:
            if name != "spectrum" or value is None:
                return repr(value)
            return f"<{type(value).__name__} of {np.size(value.freqs)} frequencies>"

        shown = (f"{f.name}={text(f.name, getattr(self, f.name))}" for f in fields(self))
        return f"{type(self).__name__}({', '.join(shown)})"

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

    def prediction(self, *, duration: float = 2.0) -> ModelPrediction | None:
        """Simulate the diagnosed fault with the dynamic model; its envelope spectrum.

        The model runs for the recording's bearing and speeds at the estimated
        width (0.5 mm when none was estimated), and its envelope spectrum is
        read like the measurement's. Only its *shape* is comparable: the
        model's transfer path is not the machine's. None for a verdict
        without a fault or when the model cannot run (a warning says why: too
        long a ``duration`` for memory, or too short for one element pass); a
        ``duration`` [s] that is not a positive finite number, or for a fault
        shorter than two samples of the model, raises InvalidParameterError.
        """
        from ._prediction import predict

        return predict(self, duration=duration)

    def plot(self, ax: Any = None, *, prediction: bool = True) -> Any:
        """Plot the envelope spectrum with the fault lines, the model's shape, the verdict.

        Returns the axes (see :func:`cmtool.plotting.plot_diagnosis`).
        """
        from ..plotting import plot_diagnosis

        return plot_diagnosis(self, ax=ax, prediction=prediction)
