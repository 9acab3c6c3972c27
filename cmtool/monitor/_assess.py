"""The trend, stage by stage: group, order, baseline, rises, rules, states."""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Mapping

from ._baseline import baseline
from ._config import RISE_QUANTITIES, TrendConfig
from ._fault_rule import fault_state
from ._identity import label_of, time_key
from ._indicators import TREND_INDICATORS
from ._iso_zones import ZONE_STATES, iso_zone
from ._latch_rule import latched_state
from ._point import RecordingPoint
from ._results import Assessment, AssetTrend, TrendResult
from ._rise_rule import overflow_state, rise_db, rise_state
from ._speed_rule import SPEED_TOLERANCE, baseline_speeds, mixed_speeds_note, speed_reason
from ._states import State, worst

__all__ = ["assess_trends"]

logger = logging.getLogger(__name__)


def _same_values(a: RecordingPoint, b: RecordingPoint) -> bool:
    da, db = a.to_dict(), b.to_dict()
    return all(da[k] == db[k] for k in da if k != "file")


def drop_duplicates(points: list[RecordingPoint]) -> tuple[list[RecordingPoint], list[str]]:
    """Rule: one recording per start time of an asset's measurement point.

    Two recordings of one asset and measurement point with the same start
    time are one measurement (a file copied under another name, say): the
    first file in sorted path order is kept, and the others are dropped from
    the trend and its baseline, each with a note naming both files.
    Recordings without a start time are never taken as duplicates.
    """
    kept: dict[tuple[int, int], RecordingPoint] = {}
    out, notes = [], []
    for p in sorted(points, key=lambda p: p.file):
        if p.start_time is None:
            out.append(p)
            continue
        first = kept.setdefault(time_key(p.start_time), p)
        if first is p:
            out.append(p)
            continue
        same = "identical values" if _same_values(first, p) else "other values"
        notes.append(f"duplicate recording {p.file} (same start_time "
                     f"{p.start_time.isoformat()} as {first.file}, {same}): not counted")
        # 'a / : ...' for an asset without a measurement point: named as everywhere else
        logger.warning("%s: %s", label_of(p.asset, p.measurement_point), notes[-1])
    return out, notes


def _assess_asset(points: list[RecordingPoint], config: TrendConfig) -> AssetTrend:
    points, notes = drop_duplicates(points)
    points.sort(key=lambda p: (time_key(p.start_time), p.file))
    base = baseline(points, config.baseline_count)
    in_base = set(base.files)
    bounds = config.zone_boundaries
    if not base.files:
        notes.append("no recording without a fault to take a baseline from: no rise rule")
    elif not base.complete:
        notes.append(f"baseline of {len(base.files)} recording(s), fewer than the "
                     f"{base.wanted} asked for")
    if any(p.start_time is None for p in points):
        notes.append("some recordings have no start_time: they come last, by file name")
    channels: dict[str, int] = {}
    for p in points:
        if p.channel is not None:
            channels[p.channel] = channels.get(p.channel, 0) + 1
    if len(channels) > 1:  # each file's first acceleration channel: another sensor, maybe
        counts = ", ".join(f"{c!r} in {n}" for c, n in sorted(channels.items()))
        notes.append(f"the recordings trend different channels ({counts}): their rises may "
                     "compare different sensors; name one with --channel")
        logger.warning("%s: %s", label_of(points[0].asset, points[0].measurement_point),
                       notes[-1])
    reference = baseline_speeds([p for p in points if p.file in in_base])
    mixed = mixed_speeds_note(reference)
    if mixed:
        notes.append(mixed)
        logger.warning("%s: %s", label_of(points[0].asset, points[0].measurement_point),
                       notes[-1])
    other_speeds = 0
    assessments = []
    latched: str | None = None  # the fault whose claim raised an alarm
    for p in points:
        r_speed = [] if not base.files else [r for r in (speed_reason(p, reference),) if r]
        other_speeds += bool(r_speed)
        rises = {q: rise_db(q, p.value(q), base.values.get(q, math.nan))
                 for q in RISE_QUANTITIES}
        s_rise, r_rise = rise_state(rises, config) if base.files else (State.OK, [])
        s_over, r_over = overflow_state(p.indicators, TREND_INDICATORS)
        s_fault, r_fault = fault_state(p, config)
        if config.latch:
            s_latch, r_latch = latched_state(p, latched, config.min_confidence)
            if s_latch.rank > s_fault.rank:
                s_fault, r_fault = s_latch, r_latch
            if p.fault != "inconclusive":  # assessed nothing: the latch holds through it
                latched = str(p.fault) if s_fault is State.ALARM else None
        zone = None if bounds is None else iso_zone(p.indicators["velocity_rms"], bounds)
        s_zone, r_zone = State.OK, []
        if zone is not None and ZONE_STATES[zone] is not State.OK:
            s_zone = ZONE_STATES[zone]
            r_zone = [f"velocity {p.indicators['velocity_rms'] * 1e3:.2f} mm/s in ISO zone "
                      f"{zone}: {s_zone}"]
        assessments.append(Assessment(
            state=worst((s_rise, s_fault, s_zone, s_over)),
            reasons=(*r_fault, *r_rise, *r_speed, *r_over, *r_zone, *p.notes),
            rises_db=rises, zone=zone, in_baseline=p.file in in_base))
    trend = AssetTrend(asset=points[0].asset, measurement_point=points[0].measurement_point,
                       points=tuple(points), assessments=tuple(assessments), baseline=base,
                       config=config, notes=tuple(notes))
    if other_speeds:
        logger.warning("%s: %d of %d recording(s) made at speeds beyond +-%.0f%% of the "
                       "baseline's: their rises compare different operating conditions",
                       trend.label, other_speeds, len(points), 100 * SPEED_TOLERANCE)
    return trend


def assess_trends(points: Iterable[RecordingPoint], config: TrendConfig | None = None, *,
                  errors: Mapping[str, str] | None = None,
                  skipped: Mapping[str, str] | None = None) -> TrendResult:
    """Group recordings by asset, order them in time, and give each its state.

    Parameters
    ----------
    points : iterable of RecordingPoint
        The recordings, in any order (see :func:`~cmtool.monitor.collect_points`).
    config : TrendConfig, optional
        Baseline size and alarm levels; default ``TrendConfig()``.
    errors : mapping of str to str, optional
        Files that could not be read, carried into the result.
    skipped : mapping of str to str, optional
        Files skipped in this run (locked by another process), carried into
        the result.

    Returns
    -------
    TrendResult

    Notes
    -----
    Per asset and measurement point, recordings are ordered by start time
    (those without one last, by file name); of two or more with the same
    start time only the first file in sorted path order is kept, with a note
    naming the others (:func:`drop_duplicates`). The baseline is the median of
    the first ``config.baseline_count`` recordings that are not faulty (a
    shorter baseline is noted). The notes about the asset as a whole (a
    duplicate, a short or missing baseline, recordings without a start time, channels of
    different names, a baseline of mixed speeds)
    are its :attr:`~AssetTrend.notes`, not reasons of its recordings. Each
    recording's state is the highest given by three rules: the rise of each
    quantity over the baseline (``config.rise_db``), the fault claimed by its
    diagnosis and its severity (``config.severity_states``), and, when a
    machine class or zone boundaries are given, the ISO zone of its velocity
    RMS. The asset's state is that of its latest recording.

    Examples
    --------
    >>> from cmtool.monitor import RecordingPoint
    >>> pts = [RecordingPoint(file=f"/d/r{i}.h5", asset="fan", measurement_point="DE",
    ...                       start_time=None, fault="healthy", confidence=0.9,
    ...                       severity_level="none", defect_width_mm=None,
    ...                       width_uncertainty_mm=None,
    ...                       indicators={"velocity_rms": v * 1e-3})
    ...        for i, v in enumerate([1.0, 1.1, 0.9, 2.5, 4.5])]
    >>> trend = assess_trends(pts, TrendConfig(baseline_count=3))
    >>> print([str(a.state) for a in trend.assets[0].assessments])
    ['ok', 'ok', 'ok', 'warning', 'alarm']
    """
    config = TrendConfig() if config is None else config
    if not isinstance(config, TrendConfig):
        raise TypeError(f"config must be a TrendConfig, got {type(config).__name__}")
    groups: dict[tuple[str, str], list[RecordingPoint]] = {}
    for p in points:
        if not isinstance(p, RecordingPoint):
            raise TypeError(f"points must be RecordingPoint objects, got {type(p).__name__}")
        groups.setdefault((p.asset, p.measurement_point), []).append(p)
    assets = tuple(_assess_asset(groups[key], config) for key in sorted(groups))
    for a in assets:
        logger.info("asset %s: %d recording(s), state %s", a.label, len(a.points), a.state)
    return TrendResult(assets=assets, config=config, errors=errors or {},
                       skipped=skipped or {})
