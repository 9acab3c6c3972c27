"""One recording as the trend sees it: identity, verdict, severity and indicators."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

from .._frozen import FrozenMapping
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


def _finite_or_nan(value: Any) -> float:
    return math.nan if value is None else float(value)


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordingPoint:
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

    def __post_init__(self) -> None:
        # a point may come from a trend index on disk: what it cannot be is refused
        if self.fault not in _VERDICTS:
            raise RecordingError(f"Malformed trend record: fault {self.fault!r} is none of "
                                 f"{', '.join(_VERDICTS)}.")
        if self.severity_level not in _LEVELS:
            raise RecordingError(f"Malformed trend record: severity level "
                                 f"{self.severity_level!r} is none of {', '.join(_LEVELS)}.")
        confidence = _finite_or_nan(self.confidence)
        if not (math.isnan(confidence) or 0.0 <= confidence <= 1.0):
            raise RecordingError(f"Malformed trend record: confidence {confidence!r} "
                                 "is not in [0, 1].")
        indicators = {k: _finite_or_nan(self.indicators.get(k)) for k in TREND_INDICATORS}
        # each is a level (an overflowing recording may give inf): none is negative
        bad = [k for k, v in indicators.items() if v < 0.0]
        if bad:
            raise RecordingError(f"Malformed trend record: indicator {bad[0]} = "
                                 f"{indicators[bad[0]]!r} (a level is >= 0).")
        object.__setattr__(self, "strengths_db", FrozenMapping(
            {f: _finite_or_nan(self.strengths_db.get(f)) for f in FAMILIES}))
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
            # a time past the years 1 to 9999 in UTC cannot be sorted or drawn: an edited entry
            start = None if start is None else check_time_range(datetime.fromisoformat(start))
            return cls(
                file=str(values["file"]), asset=str(values["asset"]),
                measurement_point=str(values["measurement_point"]),
                start_time=start,
                fault=str(values["fault"]), confidence=_finite_or_nan(values["confidence"]),
                severity_level=str(values["severity_level"]),
                defect_width_mm=values["defect_width_mm"],
                width_uncertainty_mm=values["width_uncertainty_mm"],
                strengths_db=dict(values["strengths_db"]),
                indicators=dict(values["indicators"]),
                channel=values.get("channel"), notes=tuple(values.get("notes", ())),
            )
        except RecordingError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise RecordingError(f"Malformed trend record: {type(exc).__name__}: {exc}.") \
                from None
