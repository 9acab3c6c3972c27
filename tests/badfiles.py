"""Malformed recordings shared by the I/O and CLI tests, and a file another process locks."""

import contextlib
import subprocess
import sys

import h5py
import numpy as np


def write_valid_h5(path, **changes):
    """Write a v1 file with h5py, then apply ``changes`` (None deletes)."""
    with h5py.File(path, "w") as f:
        f.attrs["cmtool_schema"] = 1
        f.attrs["fs"] = changes.pop("fs", 1000.0)
        data = changes.pop("data", np.zeros((2, 100)))
        d = f.create_dataset("data", data=data)
        d.attrs["channels"] = changes.pop("channels", ["a", "b"])
        d.attrs["units"] = changes.pop("units", ["g", "g"])
        oc = f.create_group("operating_condition")
        oc.attrs["inner_race_rpm"] = changes.pop("inner_race_rpm", 1000.0)
        oc.attrs["outer_race_rpm"] = 0.0
        b = f.create_group("bearing")
        for k, v in changes.pop("bearing", {"designation": "nu1004"}).items():
            b.attrs[k] = v
        for key in changes.pop("delete", ()):
            if key in f.attrs:
                del f.attrs[key]
            else:
                del f[key]
    return path


BAD_FILES = {
    "missing fs": ({"delete": ["fs"]}, "missing root attribute 'fs'"),
    "missing data": ({"delete": ["data"]}, "missing dataset '/data'"),
    "fs zero": ({"fs": 0.0}, "'fs' must be positive"),
    "fs negative": ({"fs": -5.0}, "'fs' must be positive"),
    "fs nan": ({"fs": np.nan}, "'fs' is not finite"),
    "rank 1": ({"data": np.zeros(100), "channels": ["a"], "units": ["g"]}, "shape"),
    "rank 3": ({"data": np.zeros((2, 3, 4))}, "shape"),
    "empty": ({"data": np.zeros((2, 0))}, "empty"),
    "nan": ({"data": np.array([[0.0, np.nan], [0, 0]])}, "NaN or Inf"),
    "inf": ({"data": np.array([[0.0, np.inf], [0, 0]])}, "NaN or Inf"),
    "channel count": ({"channels": ["a"]}, "2 channel\\(s\\) but 1 channels"),
    "unit count": ({"units": ["g", "g", "g"]}, "2 channel\\(s\\) but 3 units"),
    "unknown unit": ({"units": ["g", "parsec"]}, "Unknown unit 'parsec'"),
    "unknown bearing": ({"bearing": {"designation": "nx42"}}, "Unknown bearing 'nx42'"),
    "element >= pitch": ({"bearing": {"n_elements": 9, "element_diameter_m": 0.05,
                                      "pitch_diameter_m": 0.04}}, "element_diameter"),
    "too few elements": ({"bearing": {"n_elements": 2, "element_diameter_m": 0.005,
                                      "pitch_diameter_m": 0.04}}, "'n_elements'"),
    "non-numeric rpm": ({"inner_race_rpm": "fast"}, "'inner_race_rpm' is not a number"),
}


@contextlib.contextmanager
def held_open_for_writing(path):
    """Hold ``path`` open with h5py in mode 'r+' in another process (HDF5 locks it)."""
    code = ("import sys, h5py\n"
            "f = h5py.File(sys.argv[1], 'r+')\n"
            "print('open', flush=True)\n"
            "sys.stdin.read()\n"
            "f.close()\n")
    with subprocess.Popen([sys.executable, "-c", code, str(path)], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, text=True) as proc:
        assert proc.stdout.readline().strip() == "open"
        yield  # leaving the block closes stdin: the other process closes the file and exits
