"""``cmtool inspect``: what a recording holds."""

from __future__ import annotations

import argparse
import json

from ..bearing import fault_frequencies
from ..io import open_recording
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


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool inspect``."""
    with open_recording(args.file) as f:
        f.check_samples()
        ff = (fault_frequencies(f.bearing, f.condition)
              if f.bearing is not None and f.condition is not None else None)
        info = {
            "file": args.file,
            "fs_hz": f.fs,
            "n_samples": f.n_samples,
            "duration_s": f.duration,
            "channels": [{"name": c.name, "unit": c.unit, "location": c.location}
                         for c in f.channels],
            "inner_race_rpm": f.condition.inner_race_rpm if f.condition else None,
            "outer_race_rpm": f.condition.outer_race_rpm if f.condition else None,
            "radial_load_n": f.condition.radial_load if f.condition else None,
            "rotation": str(f.condition.rotation) if f.condition else None,
            "bearing": f.bearing.to_dict() if f.bearing else None,
            "fault_frequencies_hz": ff.to_dict() if ff else None,
            "truth": dict(f.truth),
        }
        if args.json:
            print(json.dumps(info))
            return 0
        print(f"{args.file}: {len(f.channels)} channel(s), {f.n_samples} samples, "
              f"{f.duration:.3f} s at {f.fs:g} Hz")
        for c in f.channels:
            print(f"  channel {c.name!r} [{c.unit}]" + (f" at {c.location}" if c.location else ""))
        if f.condition is not None:
            print(f"  speeds: inner {f.condition.inner_race_rpm:g} rpm, outer "
                  f"{f.condition.outer_race_rpm:g} rpm ({f.condition.rotation}); radial load "
                  f"{f.condition.radial_load:g} N")
        else:
            print("  speeds: not recorded (give --inner-rpm/--outer-rpm to diagnose)")
        if f.bearing is not None:
            b = f.bearing
            print(f"  bearing: {b.designation or 'custom'}, {b.n_elements} {b.element_type}s of "
                  f"{b.element_diameter * 1e3:.3f} mm on a {b.pitch_diameter * 1e3:.3f} mm "
                  "pitch circle")
        else:
            print("  bearing: not recorded (give --bearing to diagnose)")
        if ff is not None:
            print("  expected fault frequencies:")
            print(format_frequencies(ff))
        # long entries (model parameters, defect lists) are for --json and regeneration
        short = {k: v for k, v in f.truth.items() if len(str(v)) <= 40}
        if short:
            print("  truth: " + ", ".join(f"{k}={v}" for k, v in short.items()))
    return 0
