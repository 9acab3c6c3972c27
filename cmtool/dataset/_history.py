"""Histories: the ``[history]`` table of a dataset spec, and its recordings on disk.

A history simulates assets over time instead of a design of independent
samples: each asset gets ``count`` recordings, ``interval_h`` hours apart
from ``start``, at the common ``[parameters]`` with a slow drift and a
day-to-day scatter of speed and load, and optionally a defect that appears at
``fault_start_day`` and grows by a linear or exponential law. Every recording
carries its asset, measurement point and start time and is written as a
cmtool HDF5 file, ``<asset>/<asset>_<point>_<UTC time>.h5``, ready for
``cmtool trend``. ``docs/dataset.md`` documents every key.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, date, datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np

from .._atomic import PART_SUFFIX
from .._validation import LeapSecondError, TimeRangeError, invalid, iso_time
from ..bearing import FaultType
from ..exceptions import InvalidParameterError
from ._numbers import spec_number
from ._output import FEATURES, LABELS, MANIFEST

__all__ = ["HISTORY_COLUMNS", "AssetHistory", "HistorySpec", "history_designs",
           "parse_history", "recording_path", "write_history_batch"]

HISTORY_COLUMNS = ("asset", "measurement_point", "start_time", "file")
"""Extra label columns of a history (after the usual ones)."""

_HISTORY_KEYS = {"start", "interval_h", "count", "speed_drift", "speed_scatter", "load_drift",
                 "load_scatter", "drift_period_days", "noise_rms_m_s2", "assets"}
_ASSET_KEYS = {"name", "measurement_point", "fault_type", "fault_start_day", "width_start_mm",
               "width_end_mm", "growth", "fault_depth_mm", "fault_position_deg"}
_GROWTH = ("linear", "exponential")
_DRIFT_STREAM = 0x48495354  # "HIST": the drift phases and scatter, apart from any sample seed
_NOISE_STREAM = 0x4E4F4953  # "NOIS": the background of one recording, from its sample seed
_MIN_INTERVAL_H = 1.0 / 3600.0  # one second: the resolution of the file names
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")  # fullmatch: '$' passes a final newline
_NAME_MAX = 255  # bytes of a file name (NAME_MAX of Linux, macOS and Windows)
_STAMP_LEN = len("20261231T060000Z")


@dataclass(frozen=True, slots=True, kw_only=True)
class AssetHistory:
    """One asset of a history.

    Attributes
    ----------
    name, measurement_point : str
    fault_type : str
        ``'none'`` or the defect that develops.
    fault_start_day : float
        Days from ``start`` to the first faulty recording.
    width_start_mm, width_end_mm : float
        Defect width at the first faulty and at the last recording [mm].
    growth : {'linear', 'exponential'}
    fault_depth_mm, fault_position_deg : float
    """

    name: str
    measurement_point: str
    fault_type: str
    fault_start_day: float
    width_start_mm: float
    width_end_mm: float
    growth: str
    fault_depth_mm: float
    fault_position_deg: float

    def width_mm(self, day: float, last_day: float) -> float:
        """Defect width on ``day`` [mm]: 0 before the fault, then the growth law.

        Linear: ``w0 + (w1 - w0) u``; exponential: ``w0 (w1 / w0) ** u``, with
        ``u`` the fraction of the time from the first faulty to the last
        recording (1 when they coincide).
        """
        if self.fault_type == FaultType.NONE or day < self.fault_start_day:
            return 0.0
        span = last_day - self.fault_start_day
        u = 1.0 if span <= 0 else min((day - self.fault_start_day) / span, 1.0)
        w0, w1 = self.width_start_mm, self.width_end_mm
        if self.growth == "linear":
            return w0 + (w1 - w0) * u
        return w0 * (w1 / w0) ** u


@dataclass(frozen=True, slots=True, kw_only=True)
class HistorySpec:
    """A validated ``[history]`` table.

    Attributes
    ----------
    start : datetime
        Time of the first recording of every asset (UTC when the spec gives no zone).
    interval_h : float
        Hours between recordings.
    count : int
        Recordings per asset.
    speed_drift, load_drift : float
        Relative peak amplitude of the slow sinusoidal drift of the race speeds
        and of the load (period ``drift_period_days``, a phase per asset).
    speed_scatter, load_scatter : float
        Relative standard deviation of the day-to-day scatter.
    drift_period_days : float
    noise_rms_m_s2 : float
        RMS of the white background added to every casing channel [m/s^2]:
        the machine and sensor noise the bearing model does not produce.
    assets : tuple of AssetHistory
    """

    start: datetime
    interval_h: float
    count: int
    speed_drift: float
    speed_scatter: float
    load_drift: float
    load_scatter: float
    drift_period_days: float
    noise_rms_m_s2: float
    assets: tuple[AssetHistory, ...]

    def time_of(self, k: int) -> datetime:
        """Start time of recording ``k`` of each asset."""
        return self.start + timedelta(hours=self.interval_h * k)

    @property
    def last_day(self) -> float:
        """Days from ``start`` to the last recording."""
        return self.interval_h * (self.count - 1) / 24.0


def _num(key: str, value: Any, lo: float, hi: float = math.inf, *, lo_open: bool = False
         ) -> float:
    return spec_number(key, value, (lo, hi, lo_open, False))


def _start(value: Any) -> datetime:
    if isinstance(value, datetime):
        start = value
    elif isinstance(value, date):
        start = datetime(value.year, value.month, value.day)
    elif isinstance(value, str):
        try:
            start = iso_time(value)
        except TimeRangeError:  # worded as _check_calendar words a datetime given
            raise invalid("history.start", "times from 0001-01-01 to 9999-12-31 in UTC",
                          value) from None
        except LeapSecondError as exc:
            raise InvalidParameterError(f"history.start: {exc}.") from None
        except ValueError:
            raise invalid("history.start", "ISO 8601 dates and times", value) from None
    else:
        raise invalid("history.start", "ISO 8601 dates and times", value)
    return start if start.tzinfo is not None else start.replace(tzinfo=UTC)


def _check_calendar(start: datetime, interval_h: float, count: int) -> None:
    """Refuse a history whose first or last recording has no date (after year 9999, UTC)."""
    try:
        start.astimezone(UTC)
    except (OverflowError, ValueError):
        raise invalid("history.start", "times from 0001-01-01 to 9999-12-31 in UTC",
                      start.isoformat()) from None
    try:
        last = start + timedelta(hours=interval_h * (count - 1))
        last.astimezone(UTC)
    except (OverflowError, ValueError):
        years = interval_h * (count - 1) / (24.0 * 365.25)
        raise InvalidParameterError(
            f"The history ends beyond the calendar: {count} recordings {interval_h:g} h "
            f"apart from 'history.start' = {start.isoformat()} span {years:.3g} years, past "
            "9999-12-31 (UTC); lower 'history.count' or 'history.interval_h', or start "
            "earlier.") from None


def _asset(i: int, raw: Any, defaults: Mapping[str, float], last_day: float) -> AssetHistory:
    where = f"history.assets[{i}]"
    if not isinstance(raw, Mapping):
        raise InvalidParameterError(f"{where!r} in the dataset spec must be a table.")
    extra = sorted(set(raw) - _ASSET_KEYS)
    if extra:
        raise InvalidParameterError(
            f"Unknown key '{where}.{extra[0]}' in the dataset spec; allowed keys are "
            f"{', '.join(repr(k) for k in sorted(_ASSET_KEYS))}.")
    name = raw.get("name")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise invalid(f"{where}.name", "names of letters, digits, '.', '_' and '-'", name)
    if name.casefold() in (MANIFEST, LABELS, FEATURES):  # its folder would take their place
        raise InvalidParameterError(
            f"'{where}.name' = {name!r} is the name of a file of the dataset; the asset's "
            "folder cannot have it. Rename the asset.")
    if name.casefold().endswith(PART_SUFFIX):  # taken for a temporary file of a run
        raise InvalidParameterError(
            f"'{where}.name' = {name!r} ends in {PART_SUFFIX!r}, the suffix of the temporary "
            "files of a run: its folder would be taken for one (verify_dataset says it was "
            "left behind). Rename the asset.")
    point = raw.get("measurement_point", "")
    if not isinstance(point, str) or (point and not _NAME.fullmatch(point)):
        raise invalid(f"{where}.measurement_point",
                      "names of letters, digits, '.', '_' and '-'", point)
    # <asset>_<point>_<stamp>.h5 (recording_path), which the file system must take
    length = len(name) + (len(point) + 1 if point else 0) + 1 + _STAMP_LEN + len(".h5")
    if length > _NAME_MAX:
        raise InvalidParameterError(
            f"'{where}.name' and 'measurement_point' make recording file names of {length} "
            f"characters, more than the {_NAME_MAX} a file system takes; shorten them.")
    fault = raw.get("fault_type", FaultType.NONE.value)
    allowed = [f.value for f in FaultType]
    if fault not in allowed:
        raise invalid(f"{where}.fault_type", ", ".join(repr(a) for a in allowed), fault)
    faulty = fault != FaultType.NONE
    fault_keys = ("fault_start_day", "width_start_mm", "width_end_mm")
    if not faulty:
        given = [k for k in (*fault_keys, "growth") if k in raw]
        if given:
            raise InvalidParameterError(
                f"'{where}.{given[0]}' needs a 'fault_type' other than 'none'.")
        return AssetHistory(name=name, measurement_point=point, fault_type=fault,
                            fault_start_day=math.inf, width_start_mm=0.0, width_end_mm=0.0,
                            growth="linear", fault_depth_mm=0.0, fault_position_deg=0.0)
    for k in fault_keys:
        if k not in raw:
            raise InvalidParameterError(f"'{where}' has a fault but no {k!r}.")
    start_day = _num(f"{where}.fault_start_day", raw["fault_start_day"], 0.0, last_day)
    w0 = _num(f"{where}.width_start_mm", raw["width_start_mm"], 0.0, lo_open=True)
    w1 = _num(f"{where}.width_end_mm", raw["width_end_mm"], 0.0, lo_open=True)
    growth = raw.get("growth", "exponential")
    if growth not in _GROWTH:
        raise invalid(f"{where}.growth", "'exponential' and 'linear'", growth)
    depth = _num(f"{where}.fault_depth_mm", raw.get("fault_depth_mm",
                                                     defaults["fault_depth_mm"]),
                 0.0, lo_open=True)
    position = _num(f"{where}.fault_position_deg",
                    raw.get("fault_position_deg", defaults["fault_position_deg"]),
                    -360.0, 360.0)
    return AssetHistory(name=name, measurement_point=point, fault_type=fault,
                        fault_start_day=start_day, width_start_mm=w0, width_end_mm=w1,
                        growth=growth, fault_depth_mm=depth, fault_position_deg=position)


def _check_distinct(assets: Sequence[AssetHistory]) -> None:
    """Refuse assets that would write one folder or one file, here or where case is ignored.

    A file system that ignores case (macOS, Windows) takes asset ``Pump`` and
    asset ``pump`` for one folder, and points ``DE`` and ``de`` of one asset
    for one file name: one history would overwrite the other.
    """
    names: dict[str, tuple[int, str]] = {}
    keys: dict[tuple[str, str], tuple[int, AssetHistory]] = {}
    for i, a in enumerate(assets):
        j, name = names.setdefault(a.name.casefold(), (i, a.name))
        if name != a.name:
            raise InvalidParameterError(
                f"'history.assets[{j}].name' = {name!r} and 'history.assets[{i}].name' = "
                f"{a.name!r} differ only in case: a file system that ignores case (macOS, "
                "Windows) takes their folders for one. Rename one of them.")
        j, b = keys.setdefault((a.name.casefold(), a.measurement_point.casefold()), (i, a))
        if b is a:
            continue
        if b.measurement_point == a.measurement_point:
            raise InvalidParameterError(
                f"Repeated asset and measurement point in 'history.assets': [{j}] and "
                f"[{i}] are both asset {a.name!r} at {a.measurement_point!r}.")
        raise InvalidParameterError(
            f"'history.assets[{j}].measurement_point' = {b.measurement_point!r} and "
            f"'history.assets[{i}].measurement_point' = {a.measurement_point!r} of asset "
            f"{a.name!r} differ only in case: a file system that ignores case (macOS, "
            "Windows) takes their recordings' names for one. Rename one of them.")


def parse_history(raw: Mapping[str, Any], defaults: Mapping[str, float]) -> HistorySpec:
    """Check a ``[history]`` table; ``defaults`` give the fixed defect depth and position.

    Raises
    ------
    InvalidParameterError
        For an unknown key (named), a value out of bounds, repeated asset
        names, or fault keys on a healthy asset.
    """
    extra = sorted(set(raw) - _HISTORY_KEYS)
    if extra:
        raise InvalidParameterError(
            f"Unknown key 'history.{extra[0]}' in the dataset spec; allowed keys are "
            f"{', '.join(repr(k) for k in sorted(_HISTORY_KEYS))}.")
    for k in ("start", "count", "assets"):
        if k not in raw:
            raise InvalidParameterError(f"The [history] table lacks {k!r}.")
    from ._spec import MAX_SAMPLES  # here: _spec imports this module

    count = raw["count"]
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_SAMPLES:
        # the plan (labels, seeds) of every recording is held in memory, as for a design
        raise invalid("history.count", f"integers in [1, {MAX_SAMPLES:.0e}]", count)
    interval = _num("history.interval_h", raw.get("interval_h", 24.0), 0.0, lo_open=True)
    if interval < _MIN_INTERVAL_H:  # closer recordings would share (overwrite) a file
        raise invalid("history.interval_h", "hours >= 1/3600 (one second: the file names "
                      "stamp the time to the second)", interval)
    start = _start(raw["start"])
    _check_calendar(start, interval, count)
    last_day = interval * (count - 1) / 24.0
    assets_raw = raw["assets"]
    if not isinstance(assets_raw, list) or not assets_raw:
        raise invalid("history.assets", "non-empty arrays of tables ([[history.assets]])",
                      assets_raw)
    if count * len(assets_raw) > MAX_SAMPLES:
        raise InvalidParameterError(
            f"'history.count' = {count} recordings for each of {len(assets_raw)} assets is "
            f"{count * len(assets_raw)} recordings, more than {MAX_SAMPLES:.0e}; record "
            "fewer times or split the assets over several specs.")
    assets = tuple(_asset(i, a, defaults, last_day) for i, a in enumerate(assets_raw))
    _check_distinct(assets)
    return HistorySpec(
        start=start, interval_h=interval, count=count,
        speed_drift=_num("history.speed_drift", raw.get("speed_drift", 0.0), 0.0, 0.5),
        speed_scatter=_num("history.speed_scatter", raw.get("speed_scatter", 0.0), 0.0, 0.1),
        load_drift=_num("history.load_drift", raw.get("load_drift", 0.0), 0.0, 0.9),
        load_scatter=_num("history.load_scatter", raw.get("load_scatter", 0.0), 0.0, 0.3),
        drift_period_days=_num("history.drift_period_days",
                               raw.get("drift_period_days", 365.0), 0.0, lo_open=True),
        noise_rms_m_s2=_num("history.noise_rms_m_s2", raw.get("noise_rms_m_s2", 0.0), 0.0),
        assets=assets)


def history_designs(history: HistorySpec, fixed: Mapping[str, Any], seed: int
                    ) -> list[dict[str, Any]]:
    """Return the physical parameters of every recording: asset by asset, in time order.

    ``fixed`` holds the spec's single values of every sample column. Speed and
    load are ``value * (1 + drift sin(2 pi t / period + phase) + scatter z)``,
    with a phase per asset and ``z`` standard normal per recording, both drawn
    from the master seed; both race speeds take the same factor, so the
    rotation sense and the speed ratio stay.

    Raises
    ------
    InvalidParameterError
        If drift and scatter take the load of a recording to 0 or below.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, _DRIFT_STREAM]))
    rows = []
    for asset in history.assets:
        phase_speed, phase_load = rng.uniform(0.0, 2 * np.pi, size=2)
        z_speed = rng.standard_normal(history.count)
        z_load = rng.standard_normal(history.count)
        for k in range(history.count):
            day = history.interval_h * k / 24.0
            angle = 2 * np.pi * day / history.drift_period_days
            f_speed = (1.0 + history.speed_drift * math.sin(angle + phase_speed)
                       + history.speed_scatter * float(z_speed[k]))
            f_load = (1.0 + history.load_drift * math.sin(angle + phase_load)
                      + history.load_scatter * float(z_load[k]))
            if f_load <= 0.0:  # the model needs a load to hold the inner race
                raise InvalidParameterError(
                    f"Recording {k} of asset {asset.name!r} ({history.time_of(k).isoformat()}) "
                    f"would have no load: 'history.load_drift' and 'history.load_scatter' "
                    f"take 'parameters.load_n' to {f_load:.3g} times its value there, and the "
                    "model needs a positive load; lower them.")
            width = asset.width_mm(day, history.last_day)
            faulty = width > 0
            rows.append({
                **fixed,
                "fault_type": asset.fault_type if faulty else FaultType.NONE.value,
                "fault_size_mm": width,
                "fault_depth_mm": asset.fault_depth_mm if faulty else 0.0,
                "fault_position_deg": asset.fault_position_deg if faulty else 0.0,
                "inner_rpm": fixed["inner_rpm"] * f_speed,
                "outer_rpm": fixed["outer_rpm"] * f_speed,
                "load_n": max(fixed["load_n"] * f_load, 0.0),
                "asset": asset.name, "measurement_point": asset.measurement_point,
                "start_time": history.time_of(k).isoformat(),
            })
    return rows


def recording_path(sample: Any) -> str:
    """Path of a history recording, relative to the output folder (POSIX separators)."""
    when = datetime.fromisoformat(sample.start_time).astimezone(UTC)
    # the year by hand: strftime's %Y does not pad a year before 1000 to four digits on glibc
    stamp = f"{when.year:04d}{when:%m%dT%H%M%SZ}"
    point = f"_{sample.measurement_point}" if sample.measurement_point else ""
    return f"{sample.asset}/{sample.asset}{point}_{stamp}.h5"


def _recording(sample: Any, bearing: Any, *, duration: float, fs: float, noise_rms: float,
               dtype: str) -> Any:
    """Simulate one history recording with its background and identity."""
    import dataclasses

    from ._simulate import simulate_sample

    rec = simulate_sample(sample, bearing, duration=duration, fs=fs)
    data = np.asarray(rec.data, dtype=np.float64)
    processing = rec.processing
    if noise_rms > 0:
        gen = np.random.default_rng(np.random.SeedSequence([sample.seed, _NOISE_STREAM]))
        data = data + noise_rms * gen.standard_normal(data.shape)
        processing = (*processing, f"background: white noise {noise_rms:g} m/s^2 RMS")
    truth = {**rec.truth, "fault_type": sample.fault_type,
             "fault_size_mm": sample.fault_size_mm, "seed": sample.seed}
    return dataclasses.replace(
        rec, data=data.astype(dtype), processing=processing, truth=truth,
        start_time=datetime.fromisoformat(sample.start_time), asset=sample.asset,
        measurement_point=sample.measurement_point or None)


def write_history_batch(out_dir: str, samples: Sequence[Any], bearings: Mapping[str, Any], *,
                        duration: float, fs: float, noise_rms: float, dtype: str
                        ) -> dict[str, Any]:
    """Worker side: simulate and write the recordings of one batch; return their checksums.

    Each file is written atomically by :func:`cmtool.io.write_recording`
    (an existing one, left by an interrupted run, is replaced).
    """
    from ..io import write_recording
    from ._shards import file_sha256

    begin, cpu = time.perf_counter(), time.process_time()
    files = {}
    for sample in samples:
        rel = recording_path(sample)
        path = Path(out_dir) / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        rec = _recording(sample, bearings[sample.bearing], duration=duration, fs=fs,
                         noise_rms=noise_rms, dtype=dtype)
        write_recording(rec, path, overwrite=True)
        files[rel] = {"sha256": file_sha256(path), "bytes": path.stat().st_size}
    return {"files": files, "seconds": time.perf_counter() - begin,
            "cpu_seconds": time.process_time() - cpu}
