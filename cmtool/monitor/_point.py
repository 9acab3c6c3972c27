"""One recording as the trend sees it: identity, verdict, severity and indicators."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from numbers import Real
from typing import Any

from .._frozen import FrozenMapping, FrozenValue
from .._validation import check_time_range
from ..exceptions import RecordingError
from ..recording import control_character
from ._config import FAMILIES, SEVERITY_LEVELS
from ._indicators import TREND_INDICATORS

__all__ = ["RecordingPoint"]

_FAULTS = ("inner_race", "outer_race", "rolling_element")
# the diagnosis's verdicts and levels, named here: importing cmtool.diagnose for them would
# cost every trend read from its index the diagnosis's start-up (tests/monitor pin them equal)
_VERDICTS = ("healthy", *_FAULTS, "inconclusive")
_LEVELS = SEVERITY_LEVELS


def _number(name: str, value: Any) -> float:
    """Return ``value`` as a float (None as NaN), else refuse it by ``name``."""
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, Real):
        raise RecordingError(f"Malformed trend record: {name} {value!r} is not a number.")
    return float(value)


# the columns of the trend's table and JSON (TrendResult.records) that carry a unit in
# their name: a service feeding those back gets the point's own key named, not NaN
_TABLE_NAMES = {"acceleration_rms_m_s2": ("acceleration_rms", "m/s^2"),
                "velocity_rms_mm_s": ("velocity_rms", "m/s, not mm/s"),
                "sr_m_s2": ("sr", "m/s^2")}


def _known_keys(what: str, values: Mapping[str, Any], allowed: tuple[str, ...]) -> None:
    """Refuse a key of ``values`` that is none of ``allowed``, by name."""
    for key in values:
        if key in allowed:
            continue
        if key in _TABLE_NAMES:
            right, unit = _TABLE_NAMES[key]
            raise RecordingError(f"Malformed trend record: {what} {key!r} is a column of the "
                                 f"trend's table; give {right!r} [{unit}].")
        raise RecordingError(f"Malformed trend record: unknown {what} {key!r}; allowed "
                             f"are {', '.join(allowed)}.")


def _speed(name: str, value: Any) -> float | None:
    """Return a race speed [Hz]: None (unknown; NaN too), else a finite number."""
    if value is None:
        return None
    speed = _number(name, value)
    if math.isnan(speed):
        return None
    if math.isinf(speed):
        raise RecordingError(f"Malformed trend record: {name} {speed!r} is not a finite speed.")
    return speed


def _width(name: str, value: Any) -> float | None:
    """Return a width [mm]: None (not estimated; NaN too), else a finite number >= 0."""
    width = _number(name, value)
    if math.isnan(width):
        return None
    if not 0.0 <= width < math.inf:
        raise RecordingError(f"Malformed trend record: {name} {width!r} is not a finite "
                             "width >= 0.")
    return width


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class RecordingPoint(FrozenValue):
    """The per-recording values of a trend (SI units).

    Attributes
    ----------
    file : str
        Path of the recording, as the caller named it (a relative path stays
        relative; :func:`~cmtool.monitor.find_recordings`).
    asset, measurement_point : str
        Identity (see :func:`~cmtool.monitor.identity_of`).
    start_time : datetime or None
    fault : str
        Verdict of the diagnosis (``healthy``, ``inner_race``, ...,
        ``inconclusive``).
    confidence : float
        In [0, 1].
    severity_level : str
        ``none``, ``incipient``, ``moderate`` or ``severe``.
    defect_width_mm, width_uncertainty_mm : float or None
        Estimated defect width and its one-sigma uncertainty [mm].
    strengths_db : mapping of str to float
        Per fault family, its strength over the recording's own floor [dB]
        (NaN when the diagnosis gave no evidence).
    indicators : mapping of str to float
        :func:`~cmtool.monitor.trend_indicators` of the trended channel.
    channel : str or None
        The trended channel (the first acceleration channel).
    notes : tuple of str
        What the trend should know (asset taken from the folder name, ...).
    inner_race_hz, outer_race_hz : float or None
        The race speeds the recording was diagnosed at (the mean ones at
        varying speed) [Hz, signed]; None when unknown (a point made without
        them).

    Notes
    -----
    A point is a frozen value: equal to a point of the same fields (its
    pickled copy, or :meth:`from_dict` of its :meth:`to_dict`), a NaN equal to
    a NaN, and hashable, so it can be a dict key.
    """

    file: str
    asset: str
    measurement_point: str
    start_time: datetime | None
    fault: str
    confidence: float
    severity_level: str
    defect_width_mm: float | None
    width_uncertainty_mm: float | None
    strengths_db: Mapping[str, float] = field(default_factory=dict)
    indicators: Mapping[str, float] = field(default_factory=dict)
    channel: str | None = None
    notes: tuple[str, ...] = ()
    inner_race_hz: float | None = None
    outer_race_hz: float | None = None

    def __post_init__(self) -> None:
        # a point may come from a trend index on disk: what it cannot be is refused
        if self.start_time is not None:
            if not isinstance(self.start_time, datetime):
                raise RecordingError(f"Malformed trend record: start_time "
                                     f"{self.start_time!r} is not a datetime.")
            # a time past the years 1 to 9999 in UTC cannot be sorted or drawn
            try:
                check_time_range(self.start_time)
            except ValueError as exc:
                raise RecordingError(f"Malformed trend record: start_time {exc}.") from None
        if self.fault not in _VERDICTS:
            raise RecordingError(f"Malformed trend record: fault {self.fault!r} is none of "
                                 f"{', '.join(_VERDICTS)}.")
        if self.severity_level not in _LEVELS:
            raise RecordingError(f"Malformed trend record: severity level "
                                 f"{self.severity_level!r} is none of {', '.join(_LEVELS)}.")
        confidence = _number("confidence", self.confidence)
        if not (math.isnan(confidence) or 0.0 <= confidence <= 1.0):
            raise RecordingError(f"Malformed trend record: confidence {confidence!r} "
                                 "is not in [0, 1].")
        # a claim always has a confidence (the diagnosis gives one): NaN would pass any
        # TrendConfig.min_confidence, as no comparison with NaN is true
        if math.isnan(confidence) and self.fault in _FAULTS:
            raise RecordingError(f"Malformed trend record: {self.fault} claimed without a "
                                 "confidence (NaN).")
        for name in ("defect_width_mm", "width_uncertainty_mm"):
            object.__setattr__(self, name, _width(name, getattr(self, name)))
        for name in ("inner_race_hz", "outer_race_hz"):
            object.__setattr__(self, name, _speed(name, getattr(self, name)))
        if not isinstance(self.indicators, Mapping) or not isinstance(self.strengths_db,
                                                                      Mapping):
            raise RecordingError("Malformed trend record: indicators and strengths_db "
                                 "must be mappings.")
        _known_keys("indicator", self.indicators, TREND_INDICATORS)
        _known_keys("strength", self.strengths_db, FAMILIES)
        indicators = {k: _number(f"indicator {k}", self.indicators.get(k))
                      for k in TREND_INDICATORS}
        # each is a level (an overflowing recording may give inf): none is negative
        bad = [k for k, v in indicators.items() if v < 0.0]
        if bad:
            raise RecordingError(f"Malformed trend record: indicator {bad[0]} = "
                                 f"{indicators[bad[0]]!r} (a level is >= 0).")
        if not (isinstance(self.notes, tuple | list)
                and all(isinstance(n, str) for n in self.notes)):
            raise RecordingError(f"Malformed trend record: notes {self.notes!r} is not a "
                                 "sequence of texts.")
        object.__setattr__(self, "confidence", confidence)
        object.__setattr__(self, "strengths_db", FrozenMapping(
            {f: _number(f"strength {f}", self.strengths_db.get(f)) for f in FAMILIES}))
        object.__setattr__(self, "indicators", FrozenMapping(indicators))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def is_faulty(self) -> bool:
        """Whether the diagnosis claims a fault."""
        return self.fault in _FAULTS

    def value(self, quantity: str) -> float:
        """Return an indicator or a family strength by name (NaN if unknown)."""
        if quantity in self.strengths_db:
            return self.strengths_db[quantity]
        return self.indicators.get(quantity, math.nan)

    def to_dict(self) -> dict[str, Any]:
        """Return the point as JSON values, full precision (what :meth:`from_dict` reads)."""
        def num(v: float | None) -> float | None:
            return None if v is None or not math.isfinite(v) else float(v)

        return {
            "file": self.file, "asset": self.asset, "measurement_point": self.measurement_point,
            "start_time": None if self.start_time is None else self.start_time.isoformat(),
            "fault": self.fault, "confidence": num(self.confidence),
            "severity_level": self.severity_level,
            "defect_width_mm": num(self.defect_width_mm),
            "width_uncertainty_mm": num(self.width_uncertainty_mm),
            "strengths_db": {k: num(v) for k, v in self.strengths_db.items()},
            "indicators": {k: num(v) for k, v in self.indicators.items()},
            "channel": self.channel, "notes": list(self.notes),
            "inner_race_hz": num(self.inner_race_hz), "outer_race_hz": num(self.outer_race_hz),
        }

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> RecordingPoint:
        """Rebuild a point from :meth:`to_dict` (an index entry or a worker's result).

        Neither holds a name with a control character (:func:`~cmtool.monitor.identity_of`
        refuses one), so such an entry was changed by hand: refused, as an
        entry that is not a point is.
        """
        for key in ("asset", "measurement_point"):
            bad = control_character(str(values.get(key, "")))
            if bad is not None:
                raise RecordingError(f"Malformed trend record: {key.replace('_', ' ')} "
                                     f"holds the control character {bad}.")
        try:
            start = values["start_time"]
            start = None if start is None else datetime.fromisoformat(start)
            return cls(
                file=str(values["file"]), asset=str(values["asset"]),
                measurement_point=str(values["measurement_point"]),
                start_time=start,
                fault=str(values["fault"]), confidence=values["confidence"],
                severity_level=str(values["severity_level"]),
                defect_width_mm=values["defect_width_mm"],
                width_uncertainty_mm=values["width_uncertainty_mm"],
                strengths_db=dict(values["strengths_db"]),
                indicators=dict(values["indicators"]),
                channel=values.get("channel"), notes=values.get("notes", ()),
                inner_race_hz=values.get("inner_race_hz"),
                outer_race_hz=values.get("outer_race_hz"),
            )
        except RecordingError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise RecordingError(f"Malformed trend record: {type(exc).__name__}: {exc}.") \
                from None
