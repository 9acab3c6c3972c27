"""``cmtool inspect``: what a recording holds."""

from __future__ import annotations

import argparse
import json

import numpy as np

from .._json import strict_json
from .._units import rpm
from .._validation import loads_json
from ..bearing import fault_frequencies
from ..recording import one_line
from ..speed import RACES
from .frequencies_cmd import format_frequencies

__all__ = ["add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction, parents: list) -> None:
    """Register the subcommand."""
    p = subparsers.add_parser(
        "inspect", parents=parents, help="show a recording's channels, speeds and bearing",
        description="Show the channels, duration, sample rate, race speeds, bearing, rotation "
                    "sense and expected fault frequencies of a cmtool HDF5 recording.")
    p.add_argument("file", help="recording (.h5)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def _opened(path: str):
    """Open ``path`` as a cmtool recording; a file of another format is said to need convert.

    ``diagnose`` reads .mat and CSV files, ``inspect`` only recordings: "x.mat is not an
    HDF5 file" named no way on.
    """
    from ..exceptions import RecordingError
    from ..io import detect_format, open_recording  # h5py and scipy.io: when the command runs

    try:
        return open_recording(path)
    except RecordingError as exc:
        try:
            kind = detect_format(path)
        except RecordingError:
            raise exc from None
        if kind == "cmtool-h5":
            raise
        what = "a CSV" if kind == "csv" else "a MATLAB .mat"
        raise RecordingError(f"{exc} It is {what} file, which inspect does not read: convert "
                             f"it first, cmtool convert {path} -o OUT.h5 (CSV and CWRU files "
                             "need --fs).") from None


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool inspect``."""
    with _opened(args.file) as f:
        f.check_samples()
        ff = (fault_frequencies(f.bearing, f.condition)
              if f.bearing is not None and f.condition is not None else None)
        info = {
            "file": args.file,
            "fs_hz": f.fs,
            "n_samples": f.n_samples,
            "duration_s": f.duration,
            "channels": [{"name": c.name, "unit": c.unit, "location": c.location,
                          "axis": c.axis, "sensitivity": c.sensitivity,
                          "antialias_hz": c.antialias_hz} for c in f.channels],
            "start_time": f.start_time.isoformat() if f.start_time else None,
            "asset": f.asset,
            "measurement_point": f.measurement_point,
            "speed": _speed_info(f.speed, f.duration),
            "inner_race_rpm": f.condition.inner_race_rpm if f.condition else None,
            "outer_race_rpm": f.condition.outer_race_rpm if f.condition else None,
            # a file records an unknown load as 0 (or not at all): no bearing runs unloaded
            "radial_load_n": f.condition.radial_load if f.condition and
            f.condition.radial_load > 0 else None,
            "rotation": str(f.condition.rotation) if f.condition else None,
            "bearing": f.bearing.to_dict() if f.bearing else None,
            "fault_frequencies_hz": ff.to_dict() if ff else None,
            "truth": {k: _json_text(v) for k, v in f.truth.items()},
        }
        if args.json:
            print(strict_json(info))
            return 0
        # a path or a truth value from the file may hold a newline or ESC: each line is one
        # line, escaped as on stderr
        _say(f"{args.file}: {len(f.channels)} channel(s), {f.n_samples} samples, "
             f"{f.duration:.3f} s at {f.fs:g} Hz")
        for c in f.channels:
            _say(f"  channel {c.name!r} [{c.unit}]" + (f" at {c.location}" if c.location else "")
                 + _sensor_text(c))
        for label, value in (("asset", f.asset), ("measurement point", f.measurement_point),
                             ("start time", f.start_time and f.start_time.isoformat())):
            if value:
                _say(f"  {label}: {value}")
        if info["speed"] is not None:
            _say(_speed_text(info["speed"]), block=True)
        if f.condition is not None:
            load = info["radial_load_n"]
            _say(f"  speeds: inner {f.condition.inner_race_rpm:g} rpm, outer "
                 f"{f.condition.outer_race_rpm:g} rpm ({f.condition.rotation}); radial load "
                 + ("unknown" if load is None else f"{load:g} N"))
        else:
            _say("  speeds: not recorded (give --inner-rpm/--outer-rpm to diagnose)")
        if f.speed is not None and f.condition is not None:
            _say("  (the speeds above are the means of the time-varying speed)")
        if f.bearing is not None:
            b = f.bearing
            _say(f"  bearing: {b.designation or 'custom'}, {b.n_elements} {b.element_type}s of "
                 f"{b.element_diameter * 1e3:.3f} mm on a {b.pitch_diameter * 1e3:.3f} mm "
                 "pitch circle")
        else:
            _say("  bearing: not recorded (give --bearing to diagnose)")
        # constant speeds only: means of a time-varying speed may be 0 or equal while it turns
        constant = ff is not None and f.speed is None
        if constant and ff.inner_race_hz == 0 and ff.outer_race_hz == 0:
            # every line at 0.000 Hz said nothing; diagnose refuses these speeds
            _say("  expected fault frequencies: none, both races stand still (diagnose "
                 "needs --inner-rpm or --outer-rpm)")
        elif ff is not None:
            _say("  expected fault frequencies" + (" (at the mean speeds):" if f.speed is not None
                                                   else ":"))
            _say(format_frequencies(ff), block=True)
            if constant and ff.inner_race_hz == ff.outer_race_hz:  # diagnose: inconclusive
                _say("  (the races turn together, not against each other: no fault line)")
        # long entries (model parameters, defect lists) are for --json and regeneration
        short = {k: v for k, v in f.truth.items() if len(str(v)) <= 40}
        if short:
            _say("  truth: " + ", ".join(f"{k}={v}" for k, v in short.items()))
    return 0


def _say(text: str, *, block: bool = False) -> None:
    """Print ``text`` as one line, escaped (:func:`one_line`).

    A ``block`` (text cmtool wrote) is printed line by line, split at newlines only:
    splitlines() also breaks at what one_line escapes.
    """
    for part in text.split("\n") if block else (text,):
        print(one_line(part))


def _json_text(value):
    """Return a truth value stored as JSON text (an object or a list) as that JSON.

    A recording keeps no nested value, so the simulator stores its defect list and model
    parameters as JSON text; ``--json`` gave them as strings inside the JSON. Text that
    is not strict JSON (free text starting with a bracket, or holding NaN or Infinity,
    which strict JSON would give as null) is given as it is.
    """
    if isinstance(value, str) and value.lstrip()[:1] in ("[", "{"):
        try:
            decoded = loads_json(value)
            json.dumps(decoded, allow_nan=False)
        except ValueError:
            return value
        return decoded
    return value


def _speed_info(speed, duration: float) -> dict | None:
    """Start, end, range, mean and sign changes [rpm, s] of each race over the recording.

    ``monotonic``: whether the speed only rises or only falls (or holds), so that start
    and end say its whole course; a range alone does not tell a run-up from a run-down.
    """
    if speed is None:
        return None
    ranges = speed.speed_range(0.0, duration)
    means = speed.mean_hz(0.0, duration)
    # the extremes of a piecewise-linear speed lie at its knots or at the ends
    times = np.concatenate([[0.0], speed.times[(speed.times > 0.0) & (speed.times < duration)],
                            [duration]])
    course = speed.speed_at(times)
    out: dict = {"n_knots": speed.n_knots}
    for race, (lo, hi), mean, values in zip(RACES, ranges, means, course, strict=True):
        steps = np.diff(values)
        out[race] = {"start_rpm": rpm(values[0]), "end_rpm": rpm(values[-1]),
                     "min_rpm": rpm(lo), "max_rpm": rpm(hi), "mean_rpm": rpm(mean),
                     "monotonic": bool(np.all(steps >= 0) or np.all(steps <= 0)),
                     "sign_changes_s": speed.sign_changes(race, 0.0, duration).tolist()}
    return out


def _speed_text(info: dict) -> str:
    lines = ["  time-varying speed:"]
    for race in RACES:
        r = info[race]
        text = (f"    {race.replace('_', ' '):<11s} {r['start_rpm']:10.4g} -> "
                f"{r['end_rpm']:<10.4g} rpm")
        if not r["monotonic"]:
            text += f", not monotonic: {r['min_rpm']:.4g} .. {r['max_rpm']:.4g} rpm"
        text += f" (mean {r['mean_rpm']:.6g})"
        if r["sign_changes_s"]:
            text += " changes sign at " + ", ".join(f"{t:.4g}" for t in r["sign_changes_s"]) \
                + " s"
        lines.append(text)
    return "\n".join(lines)


def _sensor_text(channel) -> str:
    parts = []
    if channel.axis:
        parts.append(f"axis {channel.axis}")
    if channel.sensitivity is not None:
        parts.append(f"sensitivity {channel.sensitivity:g} V/SI unit")
    if channel.antialias_hz is not None:
        parts.append(f"anti-alias {channel.antialias_hz:g} Hz")
    return f" ({', '.join(parts)})" if parts else ""
