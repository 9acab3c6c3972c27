"""Frozen results of the trend: per recording, per asset, and for all assets."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any

from .._frozen import FrozenMapping
from .._json import json_float
from ._baseline import Baseline
from ._config import FAMILIES, RISE_QUANTITIES, TrendConfig
from ._identity import label_of
from ._point import RecordingPoint
from ._states import State, worst

__all__ = ["CSV_COLUMNS", "SCHEMA", "Assessment", "AssetTrend", "TrendResult", "shown_labels"]

SCHEMA = 1
"""Version of the JSON and CSV records of the trend (``schema`` key)."""


def _version() -> str:
    import cmtool

    return cmtool.__version__


def _db(value: float) -> float | None:
    # + 0.0 makes the -0.0 of a fall below 0.05 dB (or of -0.0 itself) a plain 0.0
    return round(value, 1) + 0.0 if math.isfinite(value) else None


def _iso(t: datetime | None) -> str | None:
    return None if t is None else t.isoformat()


def when_text(p: RecordingPoint | None, *, say_undated: bool = True) -> str:
    """Return when a recording was made, for text: its start time, else its file.

    A file is said to have no start_time unless ``say_undated`` is False (a
    line naming several recordings says it once, see :func:`undated_clause`).
    """
    if p is None:
        return "-"
    if p.start_time is None:
        return (f"recording {p.file}, which has no start_time" if say_undated
                else f"recording {p.file}")
    return p.start_time.isoformat()


def undated_clause(points: Iterable[RecordingPoint | None]) -> str:
    """Return ``"; recordings named by file have no start_time"`` if one of ``points`` has none."""
    if any(p is not None and p.start_time is None for p in points):
        return "; recordings named by file have no start_time"
    return ""


@dataclass(frozen=True, slots=True, kw_only=True)
class Assessment:
    """The state of one recording and why.

    Attributes
    ----------
    state : State
    reasons : tuple of str
        One line per rule that raised the state (empty for ``ok``), plus the notes
        of this recording itself (an asset named after its folder); those of the
        whole asset are :attr:`AssetTrend.notes`.
    rises_db : mapping of str to float
        Rise of each quantity over the asset's baseline [dB] (NaN when undefined).
    zone : str or None
        ISO zone A-D of the velocity RMS (None without a machine class).
    in_baseline : bool
        Whether the recording is one of the baseline's.
    """

    state: State
    reasons: tuple[str, ...]
    rises_db: Mapping[str, float]
    zone: str | None
    in_baseline: bool

    def __post_init__(self) -> None:
        object.__setattr__(self, "rises_db", FrozenMapping(self.rises_db))
        object.__setattr__(self, "reasons", tuple(self.reasons))


def _indicators_json(point: RecordingPoint) -> dict[str, float | None]:
    ind = point.indicators
    return {
        "acceleration_rms_m_s2": json_float(ind["acceleration_rms"], 4),
        "velocity_rms_mm_s": json_float(ind["velocity_rms"] * 1e3, 4),
        "kurtosis": json_float(ind["kurtosis"], 3),
        "crest_factor": json_float(ind["crest_factor"], 3),
        "sr_m_s2": json_float(ind["sr"], 4),
    }


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class AssetTrend:
    """The history of one asset and measurement point.

    Attributes
    ----------
    asset, measurement_point : str
    points : tuple of RecordingPoint
        In time order.
    assessments : tuple of Assessment
        One per point.
    baseline : Baseline
    config : TrendConfig
    notes : tuple of str
        Notes about the asset as a whole, not one of its recordings: a
        duplicate recording left out, a baseline shorter than asked for or
        missing, recordings without a start time.
    """

    asset: str
    measurement_point: str
    points: tuple[RecordingPoint, ...]
    assessments: tuple[Assessment, ...]
    baseline: Baseline
    config: TrendConfig
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def state(self) -> State:
        """State of the latest recording."""
        return self.assessments[-1].state if self.assessments else State.OK

    @property
    def label(self) -> str:
        """``asset`` or ``asset / measurement_point``."""
        return label_of(self.asset, self.measurement_point)

    def first(self, state: State | str) -> RecordingPoint | None:
        """Return the first recording at ``state`` or above (None if none)."""
        rank = State(state).rank
        for p, a in zip(self.points, self.assessments, strict=True):
            if a.state.rank >= rank:
                return p
        return None

    def since(self) -> RecordingPoint | None:
        """Return the first recording of the latest unbroken run at the current state."""
        start = None
        for p, a in zip(self.points, self.assessments, strict=True):
            if a.state is self.state:
                start = start or p
            else:
                start = None
        return start

    def records(self) -> Iterator[dict[str, Any]]:
        """Yield one JSON-safe record per recording, in time order."""
        version = _version()
        for p, a in zip(self.points, self.assessments, strict=True):
            yield {
                "format": "cmtool-trend-recording", "schema": SCHEMA, "cmtool_version": version,
                "asset": p.asset, "measurement_point": p.measurement_point,
                "start_time": _iso(p.start_time), "file": p.file, "state": str(a.state),
                "reasons": list(a.reasons), "fault": p.fault,
                "confidence": json_float(p.confidence, 3),
                "severity": {"level": p.severity_level,
                             "defect_width_mm": json_float(p.defect_width_mm, 3),
                             "width_uncertainty_mm": json_float(p.width_uncertainty_mm, 2)},
                "indicators": _indicators_json(p),
                "strength_db": {f: _db(p.strengths_db[f]) for f in FAMILIES},
                "rise_db": {q: _db(a.rises_db.get(q, math.nan)) for q in RISE_QUANTITIES},
                "iso_zone": a.zone, "in_baseline": a.in_baseline, "channel": p.channel,
            }

    def to_dict(self) -> dict[str, Any]:
        """Return the asset's summary as JSON-safe values."""
        def time_of(p: RecordingPoint | None) -> str | None:
            return None if p is None else _iso(p.start_time) or p.file

        base = self.baseline.values
        return {
            "format": "cmtool-trend-asset", "schema": SCHEMA, "cmtool_version": _version(),
            "asset": self.asset, "measurement_point": self.measurement_point,
            "n_recordings": len(self.points), "state": str(self.state),
            "since": time_of(self.since()),
            "first_warning": time_of(self.first(State.WARNING)),
            "first_alarm": time_of(self.first(State.ALARM)),
            "first_time": time_of(self.points[0]) if self.points else None,
            "last_time": time_of(self.points[-1]) if self.points else None,
            "latest_fault": self.points[-1].fault if self.points else None,
            "notes": list(self.notes),
            "baseline": {
                "n_recordings": len(self.baseline.files), "wanted": self.baseline.wanted,
                "acceleration_rms_m_s2": json_float(base.get("acceleration_rms", math.nan), 4),
                "velocity_rms_mm_s": json_float(base.get("velocity_rms", math.nan) * 1e3, 4),
                "sr_m_s2": json_float(base.get("sr", math.nan), 4),
                "strength_db": {f: _db(base.get(f, math.nan)) for f in FAMILIES},
            },
        }

    def plot(self, ax: Any = None, *, quantity: str = "velocity_rms") -> Any:
        """Plot one quantity over time with its alarm levels; return the axes.

        See :func:`cmtool.plotting.plot_trend`.
        """
        from ..plotting import plot_trend

        return plot_trend(self, ax=ax, quantity=quantity)


def shown_labels(assets: Sequence[AssetTrend]) -> list[str]:
    """Return the label of each asset for text, telling apart assets that share one.

    The label of asset ``'a / b'`` is also that of asset ``'a'`` at ``'b'``:
    those are shown as ``asset 'a / b'`` and ``asset 'a' at 'b'``; every other
    asset by its plain label.
    """
    count = Counter(a.label for a in assets)
    return [a.label if count[a.label] == 1 else
            f"asset {a.asset!r}" + (f" at {a.measurement_point!r}" if a.measurement_point
                                    else "")
            for a in assets]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class TrendResult:
    """The trends of every asset found.

    Attributes
    ----------
    assets : tuple of AssetTrend
        Sorted by asset and measurement point.
    config : TrendConfig
    errors : mapping of str to str
        Files that could not be used, with the reason.
    skipped : mapping of str to str
        Files skipped in this run, with the reason: locked by another process
        (being written); the next run reads them.
    options : mapping of str to object
        The diagnosis and engine options of :func:`~cmtool.monitor.diagnose_files`
        that :func:`~cmtool.monitor.trend` was called with (``jobs``,
        ``bearing``, ...); empty from :func:`~cmtool.monitor.assess_trends`.
        :func:`~cmtool.monitor.build_report` diagnoses again with them unless
        told otherwise. Not part of :meth:`to_dict`.
    """

    assets: tuple[AssetTrend, ...]
    config: TrendConfig
    errors: Mapping[str, str] = field(default_factory=dict)
    skipped: Mapping[str, str] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "errors", FrozenMapping(self.errors))
        object.__setattr__(self, "skipped", FrozenMapping(self.skipped))
        object.__setattr__(self, "options", FrozenMapping(self.options))

    @property
    def state(self) -> State:
        """The worst current state over the assets."""
        return worst(a.state for a in self.assets)

    def records(self) -> Iterator[dict[str, Any]]:
        """Yield the per-recording records of every asset (time order within each)."""
        for asset in self.assets:
            yield from asset.records()

    def to_dict(self) -> dict[str, Any]:
        """Return the summary of every asset, the errors and the skipped files, JSON-safe."""
        return {"format": "cmtool-trend", "schema": SCHEMA, "cmtool_version": _version(),
                "state": str(self.state), "assets": [a.to_dict() for a in self.assets],
                "errors": dict(self.errors), "skipped": dict(self.skipped),
                "config": self.config.to_dict()}


CSV_COLUMNS = (
    "asset", "measurement_point", "start_time", "file", "state", "fault", "confidence",
    "severity_level", "defect_width_mm", "width_uncertainty_mm", "acceleration_rms_m_s2",
    "velocity_rms_mm_s", "kurtosis", "crest_factor", "sr_m_s2",
    *(f"strength_db_{f}" for f in FAMILIES), *(f"rise_db_{q}" for q in RISE_QUANTITIES),
    "iso_zone", "in_baseline", "reasons",
)
"""Columns of ``cmtool trend --csv`` (units in the names)."""
