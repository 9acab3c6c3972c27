"""Recordings with bad /speed or /tacho content, shared by the I/O and CLI tests."""

import h5py
import numpy as np

from badfiles import write_valid_h5


def with_content(path, **datasets):
    """A valid v1 file (2 x 100 samples at 1 kHz, 1000 rpm) plus datasets {path: (data, attrs)}."""
    write_valid_h5(path)
    with h5py.File(path, "a") as f:
        for name, (values, attrs) in datasets.items():
            if values is None:
                g = f.require_group(name)
            else:
                g = f.create_dataset(name, data=values)
            for k, v in attrs.items():
                g.attrs[k] = v
    return path


def speed_ds(values, **attrs):
    return {"speed": (values, {"fs": 10.0, "units": "rpm", **attrs})}


def knots(times):
    """/speed of 3 knots without 'fs', at ``times`` in /speed_time."""
    return {"speed": (np.full((2, 3), 1000.0), {"units": "rpm"}), "speed_time": (times, {})}


def tacho(values, **attrs):
    return {"tacho": (None, {}), "tacho/inner_race": (values, {"pulses_per_rev": 1, **attrs})}


BAD_SPEED = {
    "speed shape 3 rows": (speed_ds(np.ones((3, 5))), "must have shape (2, m)"),
    "speed 1-D": (speed_ds(np.ones(5)), "must have shape (2, m)"),
    "speed empty": (speed_ds(np.ones((2, 0))), "m >= 1"),
    "speed text": (speed_ds(np.array([["a", "b"], ["c", "d"]], dtype="S1")), "hold numbers"),
    "speed nan": (speed_ds(np.array([[1.0, np.nan], [0, 0]])), "NaN or Inf (1 sample(s); "
                                                               "first at sample 1, t = 0.1 s)"),
    "speed inf": (speed_ds(np.array([[1.0, 1.0], [np.inf, 0]])), "NaN or Inf"),
    "speed no fs": ({"speed": (np.ones((2, 5)), {"units": "rpm"})}, "lacks the 'fs' attribute"),
    "speed fs zero": (speed_ds(np.ones((2, 5)), fs=0.0), "'fs' must be positive"),
    "speed fs nan": (speed_ds(np.ones((2, 5)), fs=np.nan), "'fs' is not finite"),
    "speed fs text": (speed_ds(np.ones((2, 5)), fs="fast"), "'fs' is not a number"),
    "speed fs bool": (speed_ds(np.ones((2, 5)), fs=True), "'fs' is a boolean (True), not a "
                                                          "number"),
    "speed fs numeric text": (speed_ds(np.ones((2, 5)), fs="10"), "'fs' is text ('10'), not a "
                                                                  "number"),
    "speed units not utf-8": (speed_ds(np.ones((2, 5)), units=np.bytes_(b"\xff")),
                              "'units' is not valid UTF-8 text"),
    "speed no units": ({"speed": (np.ones((2, 5)), {"fs": 10.0})}, "'units' must be 'rpm'"),
    "speed hz units": (speed_ds(np.ones((2, 5)), units="Hz"), "'units' must be 'rpm', got 'Hz'"),
    "speed too short": (speed_ds(np.ones((2, 2)), fs=1000.0), "does not cover the recording: "
                                                               "2 samples at 1000 Hz"),
    "speed group": ({"speed": (None, {})}, "'/speed' must be a dataset"),
    "knot times count": (knots([0.0, 0.1]), "'/speed_time' holds 2 knot time(s) for the 3"),
    "knot times nan": (knots([0.0, np.nan, 0.1]), "'/speed_time' holds NaN or Inf"),
    "knot times text": (knots(np.array([b"a", b"b", b"c"])), "'/speed_time' must hold numbers"),
    "knot times 2-D": (knots(np.zeros((3, 1))), "'/speed_time' must have shape (n,)"),
    "knot times decreasing": (knots([0.0, 0.05, 0.05]), "must be strictly increasing; value 2 "
                                                       "(0.05 s) follows 0.05 s"),
    "knot times short": (knots([0.0, 0.02, 0.05]), "does not cover the recording: its knots "
                                                  "span 0 to 0.05 s, the samples 0 to 0.099 s"),
    "knot times late": (knots([0.01, 0.05, 0.1]), "does not cover the recording"),
    "tacho nan": (tacho(np.array([0.0, 0.02, np.nan, 0.06, 0.08, 0.1])),
                  "pulses holds NaN or Inf"),
    "tacho non-increasing": (tacho(np.array([0.0, 0.02, 0.02, 0.06, 0.08, 0.1])),
                             "pulses must be strictly increasing; value 2"),
    "tacho decreasing": (tacho(np.array([0.0, 0.05, 0.03, 0.1])), "strictly increasing"),
    "tacho one pulse": (tacho(np.array([0.05])), "at least 2 pulse times"),
    "tacho late start": (tacho(np.arange(0.05, 0.1, 0.01)), "first pulse comes 0.05 s after"),
    "tacho early end": (tacho(np.arange(0.0, 0.05, 0.01)), "last pulse comes 0.059 s before"),
    "tacho ppr zero": (tacho(np.arange(0.0, 0.11, 0.01), pulses_per_rev=0),
                       "'pulses_per_rev' must be an integer >= 1"),
    "tacho ppr fraction": (tacho(np.arange(0.0, 0.11, 0.01), pulses_per_rev=1.5),
                           "'pulses_per_rev' must be an integer >= 1"),
    "tacho no ppr": ({"tacho": (None, {}), "tacho/inner_race": (np.arange(0.0, 0.11, 0.01), {})},
                     "lacks the 'pulses_per_rev' attribute"),
    "tacho bad sign": (tacho(np.arange(0.0, 0.11, 0.01), sign=2), "'sign' must be +1 or -1"),
    "tacho 2-D": (tacho(np.ones((2, 3))), "must have shape (n,)"),
    "tacho unknown race": ({"tacho": (None, {}), "tacho/cage": (np.arange(3.0), {})},
                           "unknown dataset(s) ['cage']"),
    "tacho empty group": ({"tacho": (None, {})}, "/tacho is empty"),
    "tacho dataset": ({"tacho": (np.arange(3.0), {})}, "/tacho must be a group"),
}
