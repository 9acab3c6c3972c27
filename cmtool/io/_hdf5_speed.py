"""Time-varying race speeds in the v1 HDF5 format: ``/speed`` and ``/tacho`` (private).

- ``/speed``: float64, shape (2, m), row 0 inner race, row 1 outer race, signed
  rpm; attribute ``units = "rpm"``, and either ``fs`` (its own sample rate, Hz:
  sample ``k`` is at ``k / fs`` from the recording's first sample; it must reach
  the last data sample within one of its own sample intervals, over which the
  last value is held) or, for knots at other times, the dataset ``/speed_time``
  (m knot times [s], strictly increasing, spanning the recording). One sample is
  a constant speed.
- ``/tacho/inner_race``, ``/tacho/outer_race``: pulse times [s], attribute
  ``pulses_per_rev`` (int >= 1) and optional ``sign`` (+1 or -1, default +1). A
  race without pulses keeps the constant speed of ``/operating_condition`` (0
  when absent). With ``/speed`` present the tacho is still checked, but
  ``/speed`` is used.
"""

from __future__ import annotations

import logging
from typing import Any

import h5py
import numpy as np

from ..exceptions import InvalidParameterError, RecordingError
from ..speed import RACES, SpeedProfile
from ._files import check_memory
from ._hdf5_attrs import attr_value, number_value

__all__ = ["read_speed", "write_speed"]

logger = logging.getLogger(__name__)

# /operating_condition rpm vs the mean of /speed or /tacho before a warning: a hundredth of
# a percent, 50 times below the diagnosis's speed_tolerance (0.5 %), so that what is named can
# matter and the rounding of a stated rpm or a tacho's pulse timing does not (at 1e-6, a
# tacho 2e-6 off was warned of as "1000 rpm but ... 1000 rpm")
_MEAN_RTOL = 1e-4
# float64 arrays of a /speed or /tacho dataset's size held at once while its profile is
# built: the values read, the rates (rpm / 60), the knot times and the profile's own copy
_SPEED_COPIES = 4


def _attr_number(ds: h5py.Dataset, key: str, where: str) -> float:
    if key not in ds.attrs:
        raise RecordingError(f"{where} lacks the {key!r} attribute.")
    value = attr_value(ds.attrs, key, where)
    if isinstance(value, list) and len(value) == 1:  # a one-element array, as MATLAB writes
        value = value[0]
    out = number_value(value, where, key)
    return out


def _float_dataset(obj: Any, where: str, ndim: int) -> np.ndarray:
    if not isinstance(obj, h5py.Dataset):
        raise RecordingError(f"{where} must be a dataset, not a group.")
    if obj.dtype.kind not in "fiu":
        raise RecordingError(f"{where} must hold numbers, not {obj.dtype}.")
    if obj.ndim != ndim:
        shape = "(2, m)" if ndim == 2 else "(n,)"
        raise RecordingError(f"{where} must have shape {shape}, got shape {obj.shape}.")
    # read whole: a chunked dataset holding only its fill value declares any size in a
    # few bytes of file, so refuse what cannot fit before h5py allocates it
    check_memory(_SPEED_COPIES * 8.0 * obj.size, f"{where} of shape {obj.shape}")
    try:
        return np.asarray(obj[()], dtype=np.float64)
    except OSError as exc:
        raise RecordingError(f"{where} cannot be read (truncated or corrupt file?): "
                             f"{exc}") from None


def _read_speed_dataset(ds: Any, where: str, last: float) -> SpeedProfile:
    rpm = _float_dataset(ds, where, 2)
    if rpm.shape[0] != 2 or rpm.shape[1] == 0:
        raise RecordingError(f"{where} must have shape (2, m) with m >= 1 (row 0 inner race, "
                             f"row 1 outer race), got shape {rpm.shape}.")
    units = attr_value(ds.attrs, "units", where) if "units" in ds.attrs else None
    fs = None  # knots at the times of /speed_time
    if "fs" in ds.attrs or "speed_time" not in ds.file:
        if "fs" not in ds.attrs:
            raise RecordingError(f"{where} lacks the 'fs' attribute (its sample rate; or give "
                                 "its knot times as the dataset '/speed_time').")
        fs = _attr_number(ds, "fs", where)
        if fs <= 0:
            raise RecordingError(f"{where} attribute 'fs' must be positive, got {fs!r}.")
    if units != "rpm":
        raise RecordingError(f"{where} attribute 'units' must be 'rpm', got {units!r}.")
    bad = np.flatnonzero(~np.all(np.isfinite(rpm), axis=0))
    if bad.size:
        at = "" if fs is None else f", t = {bad[0] / fs:.6g} s"
        raise RecordingError(f"{where} holds NaN or Inf ({bad.size} sample(s); first at sample "
                             f"{bad[0]}{at}).")
    m = rpm.shape[1]
    if fs is None:
        return _read_speed_knots(rpm, ds.file["speed_time"],
                                 where.replace("'/speed'", "'/speed_time'"), last)
    if m == 1:
        return SpeedProfile.constant(rpm[0, 0] / 60.0, rpm[1, 0] / 60.0)
    if m / fs < last * (1 - 1e-12):
        raise RecordingError(
            f"{where} does not cover the recording: {m} samples at {fs:g} Hz reach "
            f"{(m - 1) / fs:.6g} s (held to {m / fs:.6g} s) but the last data sample is at "
            f"{last:.6g} s.")
    times = np.arange(m) / fs
    hz = rpm / 60.0
    if times[-1] < last:  # hold the last value over its own interval, keeping the grid
        times = np.arange(m + 1) / fs
        hz = np.concatenate([hz, hz[:, -1:]], axis=1)
    return SpeedProfile(times=times, inner_race_hz=hz[0], outer_race_hz=hz[1])


def _read_speed_knots(rpm: np.ndarray, ds: Any, name: str, last: float) -> SpeedProfile:
    """Return the profile of a ``/speed`` whose knot times are ``ds`` (``/speed_time``)."""
    times = _float_dataset(ds, name, 1)
    if times.size != rpm.shape[1]:
        raise RecordingError(f"{name} holds {times.size} knot time(s) for the "
                             f"{rpm.shape[1]} sample(s) of '/speed'.")
    if not np.all(np.isfinite(times)):
        raise RecordingError(f"{name} holds NaN or Inf.")
    if times.size == 1:
        return SpeedProfile.constant(rpm[0, 0] / 60.0, rpm[1, 0] / 60.0)
    step = np.flatnonzero(np.diff(times) <= 0)
    if step.size:
        raise RecordingError(f"{name} must be strictly increasing; value {step[0] + 1} "
                             f"({times[step[0] + 1]:.6g} s) follows {times[step[0]]:.6g} s.")
    profile = SpeedProfile(times=times, inner_race_hz=rpm[0] / 60.0, outer_race_hz=rpm[1] / 60.0)
    if not profile.covers(0.0, last):
        raise RecordingError(f"{name} does not cover the recording: its knots span "
                             f"{times[0]:.6g} to {times[-1]:.6g} s, the samples 0 to "
                             f"{last:.6g} s.")
    return profile


def _read_tacho(group: Any, where: str, last: float, constant_hz: tuple[float, float]
                ) -> SpeedProfile:
    if not isinstance(group, h5py.Group):  # /tacho is a group of pulse datasets
        raise RecordingError(f"{where} must be a group holding 'inner_race' and/or "
                             "'outer_race' pulse times.")
    unknown = sorted(set(group) - set(RACES))
    if unknown:
        raise RecordingError(f"{where} holds unknown dataset(s) {unknown}; allowed are "
                             "'inner_race' and 'outer_race'.")
    if len(group) == 0:  # (an h5py group's truth value is its validity)
        raise RecordingError(f"{where} is empty; give 'inner_race' and/or 'outer_race' pulse "
                             "times.")
    races: list[Any] = []
    for race, constant in zip(RACES, constant_hz, strict=True):
        if race not in group:
            races.append(constant)
            continue
        name = f"{where}/{race}"
        ds = group[race]
        pulses = _float_dataset(ds, name, 1)
        ppr = _attr_number(ds, "pulses_per_rev", name)
        if ppr < 1 or not ppr.is_integer():
            raise RecordingError(f"{name} attribute 'pulses_per_rev' must be an integer >= 1, "
                                 f"got {ppr!r}.")
        sign = _attr_number(ds, "sign", name) if "sign" in ds.attrs else 1.0
        if sign not in (1.0, -1.0):
            raise RecordingError(f"{name} attribute 'sign' must be +1 or -1, got {sign!r}.")
        races.append((pulses, int(ppr), sign))
    inner, outer = races
    pulses = [r[0] if isinstance(r, tuple) else None for r in races]
    ppr = tuple(r[1] if isinstance(r, tuple) else 1 for r in races)
    signs = tuple(r[2] if isinstance(r, tuple) else 1.0 for r in races)
    span = (0.0, last) if last > 0 else (0.0, 1e-9)
    try:
        profile = SpeedProfile.from_pulses(pulses[0], pulses[1], pulses_per_rev=ppr,
                                           signs=signs, span=span)
    except InvalidParameterError as exc:
        raise RecordingError(f"{where}: {exc}") from None
    for row, r in enumerate(races):  # a race without pulses keeps its constant speed
        if not isinstance(r, tuple) and r != 0.0:
            hz = [profile.inner_race_hz, profile.outer_race_hz]
            hz[row] = np.full(profile.n_knots, r)
            profile = SpeedProfile(times=profile.times, inner_race_hz=hz[0],
                                   outer_race_hz=hz[1])
    return profile


def read_speed(f: h5py.File, name: str, n_samples: int, fs: float,
               condition_rpm: tuple[float, float] | None) -> Any:
    """Return the speed profile of an open v1 file, or None when it has none.

    ``condition_rpm`` are the speeds of ``/operating_condition`` (a race without a
    tachometer keeps them; they are compared with the means of ``/speed``).
    """
    if "speed" not in f and "tacho" not in f:
        return None
    last = (n_samples - 1) / fs
    constant = (0.0, 0.0) if condition_rpm is None else \
        (condition_rpm[0] / 60.0, condition_rpm[1] / 60.0)
    tacho = None
    if "tacho" in f:
        tacho = _read_tacho(f["tacho"], f"{name}: /tacho", last, constant)
    if "speed" in f:
        profile = _read_speed_dataset(f["speed"], f"{name}: '/speed'", last)
        if tacho is not None:
            logger.info("%s: both /speed and /tacho; using /speed", name)
    else:
        profile = tacho
    _state_sign_changes(profile, name, last)
    if condition_rpm is not None:
        measured = RACES if "speed" in f else tuple(r for r in RACES if r in f["tacho"])
        source = "/speed" if "speed" in f else "/tacho"
        means = profile.mean_hz(0.0, n_samples / fs)
        for race, given, mean in zip(RACES, condition_rpm, means, strict=True):
            if race not in measured:
                continue
            if abs(given - 60.0 * mean) > _MEAN_RTOL * max(abs(60.0 * mean), 1.0):
                logger.warning("%s: /operating_condition gives the %s %.6g rpm but the mean of "
                               "%s is %.6g rpm; using the mean", name,
                               race.replace("_", " "), given, source, 60.0 * mean)
    return profile


def _state_sign_changes(profile: SpeedProfile, name: str, last: float) -> None:
    for race in (*RACES, "relative"):
        times = profile.sign_changes(race, 0.0, last)  # type: ignore[arg-type]
        if times.size:
            what = "relative speed of the races" if race == "relative" else \
                f"{race.replace('_', ' ')} speed"
            logger.warning("%s: the %s changes sign at %s s (allowed; fault phases reverse "
                           "there)", name, what, ", ".join(f"{t:.6g}" for t in times[:5]))


def write_speed(f: h5py.File, profile: SpeedProfile, n_samples: int, fs: float
                ) -> np.ndarray:
    """Write ``profile`` as ``/speed``; return the knot times written [s].

    Knots ``k / rate`` from t = 0 get the attribute ``fs``; any others are
    written as they are, with their times in ``/speed_time``, so that what is
    read back is the speed given from the first sample on (knots before it are
    replaced by the speed at t = 0).
    """
    last = (n_samples - 1) / fs
    if not profile.covers(0.0, last):
        raise RecordingError(f"The speed profile spans {profile.start:.6g}-{profile.stop:.6g} s "
                             f"but the recording's samples span 0-{last:.6g} s; it must cover "
                             "them all.")
    if profile.n_knots > 1 and profile.start < 0.0:
        profile = profile.between(0.0, profile.stop) if profile.stop > 0.0 else \
            SpeedProfile.constant(*profile.speed_at(0.0))
    rate = profile.sample_rate
    times = profile.times
    if profile.n_knots == 1:  # a constant speed: one sample over the recording
        rate, times = 1.0 / max(n_samples / fs, 1e-12), np.zeros(1)
    hz = np.stack([profile.inner_race_hz, profile.outer_race_hz])
    ds = f.create_dataset("speed", data=hz * 60.0, dtype=np.float64)
    if rate is not None:
        ds.attrs["fs"] = float(rate)
    ds.attrs["units"] = "rpm"
    return times
