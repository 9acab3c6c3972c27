"""One file's work, as a picklable job: read, diagnose, measure, and optionally draw.

The job runs wherever the engine puts it (this process, a local worker, a
Dask worker) and returns plain values only: the diagnosis as its JSON dict,
the trend point, and the plot as PNG bytes, so that files are written where
the caller runs, never on a worker.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._validation import fs_too_high
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import CmtoolError, InvalidParameterError, RecordingError, RecordingLockedError
from ..speed import SpeedProfile
from ._identity import folder_note, identity_of
from ._indicators import trend_indicators
from ._point import RecordingPoint

__all__ = ["FileJob", "run_job"]

logger = logging.getLogger(__name__)

_ACCELERATION_UNITS = ("g", "m/s^2", "mm/s^2")
_SPEED_KEYS = ("inner_race_hz", "outer_race_hz", "radial_load")
_INDICATOR_SECONDS = 60.0  # indicators of a long file: its first minute


@dataclass(frozen=True, slots=True, kw_only=True)
class FileJob:
    """What to do with one file (picklable; the path is absolute).

    Attributes
    ----------
    path : str
    bearing : BearingGeometry, str or None
        Overrides the file's bearing.
    speeds : mapping
        Overrides part of the file's operating condition: any of
        ``inner_race_hz``, ``outer_race_hz`` [rev/s] and ``radial_load`` [N].
    speed : SpeedProfile or None
        Race speeds against time (overrides the file's profile).
    channel : str or None
        Channel to diagnose and trend (default: every acceleration channel for
        the diagnosis, the first one for the trend).
    config : mapping or None
        ``DiagnosisConfig.to_dict()`` values; None for the defaults.
    point : bool
        Return the trend point.
    diagnosis : bool
        Return ``DiagnosisResult.to_dict()`` and its summary.
    plot : bool
        Return the diagnosis plot as PNG bytes.
    plot_dpi : float
    """

    path: str
    bearing: BearingGeometry | str | None = None
    speeds: Mapping[str, float] = field(default_factory=dict)
    speed: SpeedProfile | None = None
    channel: str | None = None
    config: Mapping[str, Any] | None = None
    point: bool = True
    diagnosis: bool = False
    plot: bool = False
    plot_dpi: float = 100.0


def _condition(job: FileJob, fallback: OperatingCondition | None) -> OperatingCondition | None:
    if not job.speeds:
        return fallback
    unknown = set(job.speeds) - set(_SPEED_KEYS)
    if unknown:
        raise InvalidParameterError(f"Unknown speed keys {sorted(unknown)}; allowed are "
                                    f"{', '.join(_SPEED_KEYS)}.")
    if "inner_race_hz" not in job.speeds and fallback is None:
        raise InvalidParameterError(
            "The outer-race speed or the load is given (--outer-rpm/--load-n), but not the "
            "inner-race speed (--inner-rpm), and the file has none.")
    values = {"inner_race_hz": 0.0, "outer_race_hz": 0.0, "radial_load": 0.0}
    if fallback is not None:
        values = {k: getattr(fallback, k) for k in _SPEED_KEYS}
    values.update(job.speeds)
    return OperatingCondition(**values)


def _speed(job: FileJob, source: Any) -> SpeedProfile | None:
    """Return the profile: the job's, else the file's unless the job gives its own speeds."""
    if job.speed is not None:
        return job.speed
    if {"inner_race_hz", "outer_race_hz"} & set(job.speeds):
        return None
    return getattr(source, "speed", None)


def _trend_channel(channels: tuple[Any, ...], wanted: str | None) -> int:
    names = [c.name for c in channels]
    if wanted is not None:
        if wanted not in names:
            raise RecordingError(f"No channel {wanted!r}; the recording has "
                                 f"{', '.join(map(repr, names))}.")
        row = names.index(wanted)
        if channels[row].unit not in _ACCELERATION_UNITS:
            raise RecordingError(f"Channel {wanted!r} is in {channels[row].unit!r}; diagnosis "
                                 "and trend read an acceleration channel.")
        return row
    for row, c in enumerate(channels):
        if c.unit in _ACCELERATION_UNITS:
            return row
    raise RecordingError("The recording has no acceleration channel (units "
                         f"{', '.join(c.unit for c in channels)}); diagnosis and trend read "
                         "acceleration.")


def _indicator_samples(fs: float, n_samples: int) -> int:
    """Return how many samples the indicators take: the first minute, at least two.

    Counted in floats and bounded by the recording's length before ``int``: a sample
    rate near the float limit makes a minute of it inf, which ``int`` refuses.
    """
    return max(int(min(_INDICATOR_SECONDS * fs, float(n_samples))), 2)


def _check_fs(fs: float) -> None:
    # a file of another writer may store any rate; the diagnosis and the indicators
    # count samples from it (cmtool._validation.MAX_FS)
    why = fs_too_high(fs)
    if why is not None:
        raise RecordingError(why)


def _diagnose(job: FileJob) -> tuple[Any, Any, dict[str, float], str]:
    """Return (result, identity, indicators, trended channel) of the job's file."""
    import numpy as np

    from ..diagnose import DiagnosisConfig, diagnose
    from ..io import detect_format, open_recording, read_recording

    cfg = DiagnosisConfig() if job.config is None else DiagnosisConfig.from_dict(job.config)
    if detect_format(job.path) == "cmtool-h5":
        with open_recording(job.path) as handle:
            _check_fs(handle.fs)
            ident = identity_of(handle, job.path)
            row = _trend_channel(handle.channels, job.channel)
            condition = _condition(job, handle.condition)
            source: Any = (handle.read() if handle.n_samples <= cfg.max_memory_samples
                           else handle)
            # diagnose checks the samples of a file it streams (NaN, Inf, inf in SI) first
            result = diagnose(source, bearing=job.bearing, condition=condition,
                              channel=job.channel, config=cfg, speed=_speed(job, handle))
            if source is not handle:
                x = source.channel_si(row)[:_indicator_samples(source.fs, source.n_samples)]
            else:
                stop = min(handle.n_samples, _indicator_samples(handle.fs, handle.n_samples))
                x = np.asarray(handle.channel_view(row)[:stop], dtype=np.float64) \
                    * handle.channels[row].to_si
            fs, name = handle.fs, handle.channels[row].name
    else:
        rec = read_recording(job.path)
        _check_fs(rec.fs)
        ident = identity_of(rec, job.path)
        row = _trend_channel(rec.channels, job.channel)
        result = diagnose(rec, bearing=job.bearing, condition=_condition(job, rec.condition),
                          channel=job.channel, config=cfg, speed=_speed(job, rec))
        x = rec.channel_si(row)[:_indicator_samples(rec.fs, rec.n_samples)]
        fs, name = rec.fs, rec.channels[row].name
    return result, ident, trend_indicators(x, fs), name


def _point(path: str, result: Any, ident: Any, indicators: dict[str, float],
           channel: str) -> RecordingPoint:
    sev = result.severity
    notes = []
    if ident.asset_from_file:
        notes.append(folder_note(ident.asset))
    return RecordingPoint(
        file=path, asset=ident.asset, measurement_point=ident.measurement_point,
        start_time=ident.start_time, fault=str(result.fault),
        confidence=float(result.confidence), severity_level=str(sev.level),
        defect_width_mm=sev.defect_width_mm, width_uncertainty_mm=sev.width_uncertainty_mm,
        strengths_db={ev.fault: float(ev.strength_db) for ev in result.evidence},
        indicators=indicators, channel=channel, notes=tuple(notes),
        inner_race_hz=result.fault_frequencies.inner_race_hz,
        outer_race_hz=result.fault_frequencies.outer_race_hz)


def _run(job: FileJob) -> dict[str, Any]:
    result, ident, indicators, channel = _diagnose(job)
    out: dict[str, Any] = {"file": job.path}
    if job.point:
        out["point"] = _point(job.path, result, ident, indicators, channel).to_dict()
    if job.diagnosis:
        out["diagnosis"] = result.to_dict()
        out["summary"] = result.summary()
    if job.plot:
        from ..plotting import render_diagnosis_png

        # the figure of result.plot(): render_png(result.plot) passes one axes, which draws
        # the measured spectrum alone
        out["png"] = render_diagnosis_png(result, dpi=job.plot_dpi)
    logger.debug("%s: %s (%.2f)", job.path, result.fault,
                 result.confidence if math.isfinite(result.confidence) else math.nan)
    return out


def _without_file(message: str, path: str) -> str:
    """Return a reader's ``message`` without the file it names.

    A reader names its file first: ``name: ...``, ``name is ...`` or, where
    the whole path matters (a link), ``'path' is ...``; the checks made before
    a file is opened quote its path inside the sentence instead (``No such
    file: 'path'.``, ``Cannot read 'path': ...``). The result names its file
    (``file``), which every caller prints before the error; the reader's own
    reference would repeat it (``a/x.h5: x.h5 is ...``) and, the job's path
    being absolute, show a path the caller never gave, so it is left out,
    with its ``is``: ``a/x.h5: not an HDF5 file.``, ``a/x.h5: No such file.``.
    """
    quoted = repr(str(Path(path)))
    for ref in (Path(path).name, quoted):
        for sep in (": ", " is "):
            if message.startswith(ref + sep):
                return message[len(ref) + len(sep):]
    return message.replace(f": {quoted}", "").replace(f" {quoted}", "")


def _out_of_memory(path: str) -> str:
    """Say that ``path`` could not be analysed in the memory this process may take."""
    try:
        size = f"the file holds {os.path.getsize(path) / 2**20:.3g} MiB; "
    except OSError:
        size = ""
    return (f"out of memory: analysing it needs more memory than this process may take "
            f"({size}a memory limit such as ulimit -v counts every copy made); free memory or "
            "raise the limit, or split the recording into shorter files.")


def run_job(job: FileJob) -> dict[str, Any]:
    """Run one job; never raises: a failure is returned as ``error`` and ``bad_input``.

    ``bad_input`` is True for a cmtool error (bad file, missing speeds, ...),
    an unreadable file or running out of memory (a limit, said so), and False
    for anything else (a bug, reported with its type). A file locked by another
    process (being written) cannot be read now but is not bad: it has ``locked``
    True and ``bad_input`` False, so that a trend skips it in this run and a
    caller can try it again later.
    """
    try:
        return _run(job)
    except RecordingLockedError as exc:
        return {"file": job.path, "error": _without_file(str(exc), job.path),
                "bad_input": False, "locked": True}
    except CmtoolError as exc:
        return {"file": job.path, "error": _without_file(str(exc), job.path), "bad_input": True}
    except OSError as exc:
        return {"file": job.path, "error": _without_file(f"cannot read: {exc}", job.path),
                "bad_input": True}
    except MemoryError:  # a limit of this machine or process, not a bug (numpy's subclass too)
        return {"file": job.path, "error": _out_of_memory(job.path), "bad_input": True}
    except Exception as exc:  # reported per file; the other files go on
        logger.debug("job %s failed", job.path, exc_info=True)
        return {"file": job.path, "error": f"{type(exc).__name__}: {exc}", "bad_input": False}
