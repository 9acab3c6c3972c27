"""The bad-input corpus of issue 14: every hostile command line gets exit 2 and one line.

Each case is a command line built from the files of the ``files`` fixture. The
expected outcome is exit code 2 with one line on stderr, no traceback, that
contains the given words (case-insensitive); or, for ``OK``, a correct run
(exit 0). ``ISSUE`` holds the cases that issue 14 lists (except those of
``simulate``, which tests/model covers, and the signal cases, which
``test_signals.py`` runs in a real process); ``OWN`` holds more of the same
kind across every other subcommand. Nothing here may hang: readers refuse
FIFOs before opening them.
"""

import json
import os
import shutil

import h5py
import numpy as np
import pytest
import scipy.io

from cmtool.cli import main
from cmtool.io import read_recording

from badfiles import write_valid_h5
from cli_helpers import assert_one_line_error
from dataset_helpers import SMALL_SPEC

OK = None
# a valid file nested too deep is not called invalid: the bound is cmtool's
DEEP = "': nested more than 100 levels deep (cmtool reads at most 100)."
SAMPLE = "outer_race_co_rotation.h5"


def _toml(tables):
    lines = []
    for table, keys in tables.items():
        lines.append(f"[{table}]")
        lines.extend(f"{k} = {json.dumps(v) if isinstance(v, str) else _value(v)}"
                     for k, v in keys.items())
    return "\n".join(lines) + "\n"


def _value(v):
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(json.dumps(x) if isinstance(x, str) else _value(x)
                               for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v)


def _spec(**dataset):
    spec = json.loads(json.dumps(SMALL_SPEC))
    spec["dataset"].update(dataset)
    return _toml(spec)


@pytest.fixture
def files(tmp_path, sample_dir):
    """Every input the corpus needs, by name."""
    f = {"tmp": tmp_path}
    f["rec"] = tmp_path / "rec.h5"
    shutil.copy(sample_dir / SAMPLE, f["rec"])
    f["nobearing"] = write_valid_h5(tmp_path / "nobearing.h5", delete=["bearing"])
    f["nospeed"] = write_valid_h5(tmp_path / "nospeed.h5", delete=["operating_condition"])
    f["dup"] = write_valid_h5(tmp_path / "dup.h5", channels=["a", "a"])
    f["fifo"] = tmp_path / "fifo.h5"
    os.mkfifo(f["fifo"])
    f["fifo_toml"] = tmp_path / "fifo.toml"
    os.mkfifo(f["fifo_toml"])
    f["dir"] = tmp_path / "adir"
    f["dir"].mkdir()
    f["dir_h5"] = tmp_path / "adir.h5"  # a folder with a recording's name
    f["dir_h5"].mkdir()
    f["dir_png"] = tmp_path / "plots.png"
    f["dir_png"].mkdir()
    f["png"] = tmp_path / "old.png"
    f["png"].write_bytes(b"an earlier plot")
    f["text_h5"] = tmp_path / "text.h5"
    f["text_h5"].write_text("not hdf5 at all\n")
    f["empty_h5"] = tmp_path / "empty.h5"
    f["empty_h5"].write_bytes(b"")
    f["truncated"] = tmp_path / "truncated.h5"
    f["truncated"].write_bytes(f["rec"].read_bytes()[:2000])
    f["foreign_h5"] = tmp_path / "foreign.h5"
    with h5py.File(f["foreign_h5"], "w") as h:
        h["x"] = np.ones(10)
    f["schema2"] = write_valid_h5(tmp_path / "schema2.h5")
    with h5py.File(f["schema2"], "a") as h:
        h.attrs["cmtool_schema"] = 2
    f["int_data"] = write_valid_h5(tmp_path / "int.h5", data=np.zeros((2, 100), dtype=np.int32))
    f["bad_time"] = write_valid_h5(tmp_path / "time.h5")
    with h5py.File(f["bad_time"], "a") as h:
        h.attrs["start_time"] = "yesterday"
    f["csv"] = tmp_path / "ok.csv"
    f["csv"].write_text("x,y\n" + "".join(f"{i % 7},{-i % 5}\n" for i in range(500)))
    for name, text in {"ragged": "1,2\n3,4,5\n", "words": "1,2\nthree,4\n",
                       "nan": "a\n1\nnan\n2\n", "empty": "", "header": "a,b\n",
                       "blank": "\n\n   \n"}.items():
        f[f"csv_{name}"] = tmp_path / f"{name}.csv"
        f[f"csv_{name}"].write_text(text)
    f["csv_decimal_comma"] = tmp_path / "decimal_comma.csv"
    f["csv_decimal_comma"].write_text("0,5\n-0,25\n1,75\n")
    f["csv_time"] = tmp_path / "daq.csv"
    f["csv_time"].write_text("Time [s],x\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(200)))
    f["csv_binary"] = tmp_path / "binary.csv"
    f["csv_binary"].write_bytes(bytes(range(256)) * 4)
    f["mat_text"] = tmp_path / "cwru_text.mat"
    scipy.io.savemat(f["mat_text"], {"X105_DE_time": "a text", "X105RPM": 1797.0})
    f["mat_rpm_text"] = tmp_path / "cwru_rpm.mat"
    scipy.io.savemat(f["mat_rpm_text"], {"X105_DE_time": np.ones((500, 1)), "X105RPM": "fast"})
    f["mat_two"] = tmp_path / "two.mat"
    scipy.io.savemat(f["mat_two"], {"a": np.ones(300), "b": np.zeros(300)})
    f["mat_struct"] = tmp_path / "struct.mat"
    scipy.io.savemat(f["mat_struct"], {"s": {"x": np.ones(3)}, "sig": np.ones(300)})
    f["mat_fs"] = tmp_path / "uestc_like.mat"
    scipy.io.savemat(f["mat_fs"], {"Data": np.sin(np.arange(4000.0))[:, None],
                                   "SampleFrequency": 20000.0, "StartTime": "19-23"})
    f["mat_garbage"] = tmp_path / "garbage.mat"
    f["mat_garbage"].write_bytes(b"MATLAB 5.0 MAT-file" + b"\x00" * 100)
    f["toml_bad"] = tmp_path / "bad.toml"
    f["toml_bad"].write_text("[dataset\nname = ")
    f["bearing_json"] = tmp_path / "bearing.json"
    f["bearing_json"].write_text('{"n_elements": 9, "element_diameter_m": -0.01, '
                                 '"pitch_diameter_m": 0.04}')
    huge = "9" * 401  # tomllib and json take it as an int, beyond any float
    f["bearing_huge_json"] = tmp_path / "huge_bearing.json"
    f["bearing_huge_json"].write_text(f'{{"n_elements": 9, "element_diameter_m": {huge}, '
                                      '"pitch_diameter_m": 0.04}')
    f["bearing_huge_toml"] = tmp_path / "huge_bearing.toml"
    f["bearing_huge_toml"].write_text(f"n_elements = 9\nelement_diameter_m = 0.005\n"
                                      f"pitch_diameter_m = -{huge}\n")
    f["bearing_bin"] = tmp_path / "bearing.toml"
    f["bearing_bin"].write_bytes(b"\xff\xfe\x00garbage")
    f["toml_deep"] = tmp_path / "deep.toml"  # valid TOML, too deep for the parser
    f["toml_deep"].write_text("a = " + "[" * 3000 + "]" * 3000 + "\n")
    f["json_deep"] = tmp_path / "deep.json"
    f["json_deep"].write_text("[" * 3000 + "]" * 3000)  # valid JSON, too deep as well
    f["levels_none"] = tmp_path / "levels_none.toml"
    f["levels_none"].write_text('[severity_states]\nnone = "panic"\n')
    f["config_unknown"] = tmp_path / "config.toml"
    f["config_unknown"].write_text("no_such_key = 3\n")
    f["config_text"] = tmp_path / "text_config.toml"
    f["config_text"].write_text('tolerance = "0.03"\n')
    f["spec_huge"] = tmp_path / "huge.toml"
    f["spec_huge"].write_text(_spec(duration_s=1e9))
    f["spec_overflow"] = tmp_path / "overflow.toml"
    f["spec_overflow"].write_text(_spec(duration_s=1e308, fs_hz=1e6))
    f["spec_unknown"] = tmp_path / "unknown.toml"
    f["spec_unknown"].write_text(_spec(colour="blue"))
    f["spec_noseed"] = tmp_path / "noseed.toml"
    spec = json.loads(json.dumps(SMALL_SPEC))
    del spec["dataset"]["seed"]
    f["spec_noseed"].write_text(_toml(spec))
    f["spec_ok"] = tmp_path / "small.toml"
    f["spec_ok"].write_text(_toml(SMALL_SPEC))
    f["nonempty"] = tmp_path / "nonempty"
    f["nonempty"].mkdir()
    (f["nonempty"] / "notes.txt").write_text("mine")
    f["velocity"] = write_valid_h5(tmp_path / "velocity.h5", units=["m/s", "m/s"])
    f["fs_tiny"] = write_valid_h5(tmp_path / "fs_tiny.h5")
    with h5py.File(f["fs_tiny"], "a") as h:
        h.attrs["fs"] = 0.01  # a segment of 60 s holds no sample
    f["config_orders"] = tmp_path / "orders.toml"
    f["config_orders"].write_text("sideband_orders = 1000\n")
    f["config_float_int"] = tmp_path / "float_int.toml"
    f["config_float_int"].write_text("n_harmonics = 5.0\nsideband_orders = 3.0\n")
    f["config_thresholds"] = tmp_path / "thresholds.toml"
    f["config_thresholds"].write_text("level_thresholds_mm = 5\n")
    f["config_line_db"] = tmp_path / "line_db.toml"
    f["config_line_db"].write_text("shaft_line_db = 1e300\n")
    f["out_fifo"] = tmp_path / "out_fifo.h5"
    os.mkfifo(f["out_fifo"])
    f["mat_plain"] = tmp_path / "plain.mat"
    scipy.io.savemat(f["mat_plain"], {"sig": np.sin(np.arange(3000.0))})
    f["report_dir"] = tmp_path / "report"
    f["report_dir"].mkdir()
    (f["report_dir"] / "report.md").write_text("an earlier report")
    return f


ISSUE = {
    "diagnose on a FIFO": (
        lambda f: ["diagnose", f["fifo"]], "a FIFO (named pipe), not a regular file"),
    "seed -1": (
        lambda f: ["reproduce", "--quick", "--seed", "-1", "-o", f["tmp"] / "r"],
        "a seed is an integer from 0 to 2**63 - 1"),
    "seed 2**200": (
        lambda f: ["reproduce", "--quick", "--seed", str(2**200), "-o", f["tmp"] / "r"],
        "a seed is an integer from 0 to 2**63 - 1"),
    "convert to an existing folder with --overwrite": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["dir_h5"], "--overwrite"],
        "is an existing folder, not a file name"),
    "--plot out.xyz": (
        lambda f: ["diagnose", f["rec"], "--plot", f["tmp"] / "out.xyz"],
        "out.xyz' must end in .png"),
    "--plot rec.h5": (
        lambda f: ["diagnose", f["rec"], "--plot", f["tmp"] / "rec2.h5"],
        "rec2.h5' must end in .png"),
    "--plot nodir/x.png": (
        lambda f: ["diagnose", f["rec"], "--plot", f["tmp"] / "nodir" / "x.png"],
        "nodir' of the output"),
    "--plot onto an existing PNG": (
        lambda f: ["diagnose", f["rec"], "--plot", f["png"]],
        "exists; refusing to overwrite it (pass --overwrite"),
    "file without read permission": ("denied", "Permission denied"),
    "--outer-rpm -6.25e2 is a number": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                   "--outer-rpm", "-6.25e2"], OK),
    "CWRU .mat variable holding text": (
        lambda f: ["convert", f["mat_text"], "--fs", "12000", "-o", f["tmp"] / "o.h5"],
        "'X105_DE_time' holds text, not samples"),
    "recording without a bearing names --bearing": (
        lambda f: ["diagnose", f["nobearing"]], "--bearing NAME|FILE"),
    "inspect refuses duplicate channel names": (
        lambda f: ["inspect", f["dup"]], "channel name 'a' appears more than once"),
    "reproduce refuses to overwrite a report": (
        lambda f: ["reproduce", "--quick", "--no-figures", "-o", f["report_dir"]],
        "report.md' exists; refusing to overwrite it"),
    "dataset spec with duration_s = 1e9": (
        lambda f: ["dataset", f["spec_huge"], "-o", f["tmp"] / "ds"],
        "simulating one sample needs 6.33e+06 GiB of memory"),
}

OWN = {
    "diagnose at a sample rate whose segment holds no sample": (
        lambda f: ["diagnose", f["fs_tiny"], "--json"], OK),
    "diagnose a recording of velocity only": (
        lambda f: ["diagnose", f["velocity"]],
        "no acceleration channel (units m/s, m/s); diagnosis and trend read acceleration"),
    "sideband_orders 1000 in --config": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_orders"]],
        "'sideband_orders' parameter. Allowed values are integers from 0 to 10"),
    "n_harmonics = 5.0 in --config (an integer written as a float)": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_float_int"], "--json"], OK),
    "level_thresholds_mm = 5 in --config": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_thresholds"]],
        "'level_thresholds_mm' parameter. Allowed values are two increasing widths [mm]"),
    "shaft_line_db = 1e300 in --config": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_line_db"]],
        "'shaft_line_db' parameter. Allowed values are levels up to 100 dB"),
    "convert onto a FIFO with --overwrite": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["out_fifo"], "--overwrite"],
        "is a device, pipe or socket, not a file"),
    "convert onto its own input": (
        lambda f: ["convert", f["rec"], "--format", "csv", "--fs", "1000", "-o", f["rec"],
                   "--overwrite"],
        "the output is the input file"),
    # convert wrote HDF5 under any name, and trend and report search folders for *.h5 and
    # *.hdf5 only: a recording named x.csv was silently left out of a trend
    "convert to a .csv name": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["tmp"] / "x.csv"],
        "-o: The HDF5 recording '"),
    "convert onto its own .mat input": (
        lambda f: ["convert", f["mat_plain"], "--fs", "1000", "-o", f["mat_plain"],
                   "--overwrite"],
        "plain.mat' must end in .h5 or .hdf5."),
    "convert to a name without a suffix": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["dir"]],
        "adir' must end in .h5 or .hdf5."),
    # --retries was silently ignored without --scheduler
    "diagnose --retries without --scheduler": (
        lambda f: ["diagnose", f["rec"], "--retries", "2"],
        "--retries 2 is for --scheduler runs"),
    "trend --retries without --scheduler": (
        lambda f: ["trend", f["rec"], "--no-index", "--retries", "1"],
        "--retries 1 is for --scheduler runs"),
    "report --retries without --scheduler": (
        lambda f: ["report", f["rec"], "--no-index", "-o", f["tmp"] / "r.html", "--retries",
                   "1"], "--retries 1 is for --scheduler runs"),
    # --jobs was silently ignored with --scheduler (the cluster's workers run the tasks); the
    # refusal comes before the scheduler is asked for, so no cluster is needed here
    "diagnose --jobs with --scheduler": (
        lambda f: ["diagnose", f["rec"], "--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"],
        "--jobs 2 is for local runs; with --scheduler the cluster's workers run the tasks"),
    "trend --jobs with --scheduler": (
        lambda f: ["trend", f["rec"], "--no-index", "--jobs", "1", "--scheduler",
                   "tcp://127.0.0.1:1"], "--jobs 1 is for local runs"),
    "report --jobs with --scheduler": (
        lambda f: ["report", f["rec"], "--no-index", "-o", f["tmp"] / "r.html", "--jobs", "1",
                   "--scheduler", "tcp://127.0.0.1:1"], "--jobs 1 is for local runs"),
    "dataset --jobs with --scheduler": (
        lambda f: ["dataset", f["spec_ok"], "-o", f["tmp"] / "ds", "--jobs", "2", "--scheduler",
                   "tcp://127.0.0.1:1"], "--jobs 2 is for local runs"),
    "diagnose --retries 0 without --scheduler (the default)": (
        lambda f: ["diagnose", f["rec"], "--retries", "0", "--json"], OK),
    "--plot out.pdf (the plot is a PNG)": (
        lambda f: ["diagnose", f["rec"], "--plot", f["tmp"] / "out.pdf"],
        "out.pdf' must end in .png"),
    # inspect
    "inspect a missing file": (lambda f: ["inspect", f["tmp"] / "nope.h5"], "No such file"),
    "inspect a folder": (lambda f: ["inspect", f["dir"]], "is a directory, not a recording"),
    "inspect a device": (lambda f: ["inspect", "/dev/null"], "is a device, not a regular file"),
    "inspect a FIFO": (lambda f: ["inspect", f["fifo"]], "is a FIFO"),
    "inspect an empty file": (lambda f: ["inspect", f["empty_h5"]], "not an HDF5 file"),
    "inspect a text file named .h5": (lambda f: ["inspect", f["text_h5"]], "not an HDF5 file"),
    "inspect a truncated file": (lambda f: ["inspect", f["truncated"]], "truncated or corrupt"),
    "inspect a foreign HDF5 file": (lambda f: ["inspect", f["foreign_h5"]],
                                    "not a cmtool recording"),
    "inspect schema 2": (lambda f: ["inspect", f["schema2"]], "unsupported cmtool_schema 2"),
    "inspect integer samples": (lambda f: ["inspect", f["int_data"]],
                                "must be float32 or float64"),
    "inspect a bad start_time": (lambda f: ["inspect", f["bad_time"]], "not ISO 8601"),
    # 23:59:60 is valid ISO 8601 and UTC; it was called "not ISO 8601"
    "convert with a leap second as the start time": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["tmp"] / "o.h5",
                   "--start-time", "2016-12-31T23:59:60Z"],
        "argument --start-time: '2016-12-31T23:59:60Z' is a leap second (second 60), and leap "
        "seconds are not supported (a time in cmtool, as in POSIX, has none); give the second "
        "before or after"),
    # valid ISO 8601, but before year 1 in UTC: it was called "not an ISO 8601 time"
    "convert with a start time before year 1 in UTC": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["tmp"] / "o.h5",
                   "--start-time", "0001-01-01T00:00:00+05:00"],
        "argument --start-time: '0001-01-01T00:00:00+05:00' lies before 0001-01-01 in UTC, "
        "outside the years 1 to 9999 a time in cmtool can take"),
    "inspect a .mat file": (lambda f: ["inspect", f["mat_two"]], "not an HDF5 file"),
    "inspect an unknown option": (lambda f: ["inspect", f["rec"], "--colour"],
                                  "unrecognized arguments: --colour"),
    "inspect --json": (lambda f: ["inspect", f["rec"], "--json"], OK),
    # convert
    "convert into a missing folder": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["tmp"] / "no" / "o.h5"],
        "does not exist"),
    "convert onto an existing file": (
        lambda f: ["convert", f["csv"], "--fs", "1000", "-o", f["rec"]],
        "exists; refusing to overwrite it"),
    "convert a CWRU file with --unit": (
        lambda f: ["convert", f["mat_text"], "--fs", "12000", "--unit", "furlong", "-o",
                   f["tmp"] / "o.h5"], "--unit is for CSV and plain .mat files; CWRU files"),
    "convert with --fs 0": (lambda f: ["convert", f["csv"], "--fs", "0", "-o", f["tmp"] / "o.h5"],
                            "argument --fs: must be a number > 0, got '0'"),
    "convert with --fs -5": (lambda f: ["convert", f["csv"], "--fs", "-5", "-o",
                                        f["tmp"] / "o.h5"],
                             "argument --fs: must be a number > 0, got '-5'"),
    "convert with --fs nan": (lambda f: ["convert", f["csv"], "--fs", "nan", "-o",
                                         f["tmp"] / "o.h5"], "not a finite number"),
    "convert with --fs -inf": (lambda f: ["convert", f["csv"], "--fs", "-inf", "-o",
                                          f["tmp"] / "o.h5"], "not a finite number"),
    "convert a ragged CSV": (lambda f: ["convert", f["csv_ragged"], "--fs", "1", "-o",
                                        f["tmp"] / "o.h5"], "non-numeric or ragged"),
    "convert a CSV with words": (lambda f: ["convert", f["csv_words"], "--fs", "1", "-o",
                                            f["tmp"] / "o.h5"], "non-numeric or ragged"),
    "convert a CSV holding NaN": (lambda f: ["convert", f["csv_nan"], "--fs", "1", "-o",
                                             f["tmp"] / "o.h5"], "not a finite sample"),
    "convert an empty CSV": (lambda f: ["convert", f["csv_empty"], "--fs", "1", "-o",
                                        f["tmp"] / "o.h5"], "the file is empty"),
    "convert a blank CSV": (lambda f: ["convert", f["csv_blank"], "--fs", "1", "-o",
                                       f["tmp"] / "o.h5"], "the file is empty"),
    "convert a CSV with a header only": (lambda f: ["convert", f["csv_header"], "--fs", "1",
                                                    "-o", f["tmp"] / "o.h5"], "no samples"),
    "convert a binary CSV": (lambda f: ["convert", f["csv_binary"], "--fs", "1", "-o",
                                        f["tmp"] / "o.h5"], "binary.csv"),
    # a column written with decimal commas was two channels: integer part, fraction digits
    "convert a column of numbers with decimal commas": (
        lambda f: ["convert", f["csv_decimal_comma"], "--fs", "1000", "-o", f["tmp"] / "o.h5"],
        "line 2 ('-0,25') reads as the two columns -0 and 25: a number with a decimal comma?"),
    # a time column was a channel in g, which trend took as the first acceleration channel
    "convert a CSV whose time column contradicts --fs": (
        lambda f: ["convert", f["csv_time"], "--fs", "2000", "-o", f["tmp"] / "o.h5"],
        "the time column 'Time [s]' does not run at fs = 2000 Hz"),
    "convert a CSV with a time column": (
        lambda f: ["convert", f["csv_time"], "--fs", "1000", "-o", f["tmp"] / "o.h5"], OK),
    "convert a CSV without --fs": (lambda f: ["convert", f["csv"], "-o", f["tmp"] / "o.h5"],
                                   "--fs is required"),
    "convert a CSV with an unknown unit": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--unit", "parsec", "-o",
                   f["tmp"] / "o.h5"], "Unknown unit 'parsec'"),
    "convert a CSV keeping an unknown channel": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--channels", "z", "-o",
                   f["tmp"] / "o.h5"], "No channel 'z'"),
    # an empty list kept every channel; an empty name among others was looked for as ''
    "convert a CSV keeping no channel": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--channels", "", "-o",
                   f["tmp"] / "o.h5"], "--channels: give channel names"),
    "convert a CSV keeping an empty channel name": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--channels", "a,,b", "-o",
                   f["tmp"] / "o.h5"], "--channels: give channel names"),
    "convert with an unknown bearing": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--bearing", "nx42", "-o",
                   f["tmp"] / "o.h5"], "Unknown bearing 'nx42'"),
    "convert with --inner-rpm nan": (
        lambda f: ["convert", f["csv"], "--fs", "1", "--inner-rpm", "nan", "-o",
                   f["tmp"] / "o.h5"], "not a finite number"),
    "convert a FIFO": (lambda f: ["convert", f["fifo"], "--fs", "1", "-o", f["tmp"] / "o.h5"],
                       "is a FIFO"),
    "convert a cmtool recording": (lambda f: ["convert", f["rec"], "-o", f["tmp"] / "o.h5"],
                                   "already a cmtool recording"),
    "convert a .mat with two arrays": (
        lambda f: ["convert", f["mat_two"], "--fs", "1", "-o", f["tmp"] / "o.h5"],
        "2 arrays (a (1x300 numeric), b (1x300 numeric)) could be the samples"),
    "convert a missing --variable": (
        lambda f: ["convert", f["mat_two"], "--fs", "1", "--variable", "c", "-o",
                   f["tmp"] / "o.h5"], "no variable 'c'"),
    "convert a struct --variable": (
        lambda f: ["convert", f["mat_struct"], "--fs", "1", "--variable", "s", "-o",
                   f["tmp"] / "o.h5"], "variable 's' is a struct"),
    "convert a .mat whose rate contradicts --fs": (
        lambda f: ["convert", f["mat_fs"], "--fs", "12000", "-o", f["tmp"] / "o.h5"],
        "contradicts the file's sample rate 20000 Hz"),
    "convert a CWRU file whose RPM is text": (
        lambda f: ["convert", f["mat_rpm_text"], "--fs", "12000", "-o", f["tmp"] / "o.h5"],
        "'X105RPM' does not hold one speed"),
    "convert a garbage .mat": (
        lambda f: ["convert", f["mat_garbage"], "--variable", "x", "--fs", "1", "-o",
                   f["tmp"] / "o.h5"], "is not a readable MATLAB .mat file"),
    "convert --variable for --format csv": (
        lambda f: ["convert", f["csv"], "--format", "csv", "--variable", "x", "--fs", "1",
                   "-o", f["tmp"] / "o.h5"], "--variable is for .mat files"),
    "convert a UESTC-like .mat": (
        lambda f: ["convert", f["mat_fs"], "-o", f["tmp"] / "o.h5"], OK),
    # frequencies
    "frequencies without --inner-rpm": (
        lambda f: ["frequencies", "--bearing", "nu1004"], "required: --inner-rpm"),
    "frequencies with a word for a speed": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm", "fast"],
        "not a number: 'fast'"),
    "frequencies with --inner-rpm inf": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm", "inf"],
        "not a finite number"),
    "frequencies with a negative load": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1", "--load-n", "-5"],
        "argument --load-n: must be a number >= 0, got '-5'"),
    "frequencies of an unknown bearing": (
        lambda f: ["frequencies", "--bearing", "nx42", "--inner-rpm", "1"],
        "Unknown bearing 'nx42'"),
    "frequencies of a bearing FIFO": (
        lambda f: ["frequencies", "--bearing", f["fifo_toml"], "--inner-rpm", "1"],
        "not a regular file"),
    "frequencies of a binary bearing file": (
        lambda f: ["frequencies", "--bearing", f["bearing_bin"], "--inner-rpm", "1"],
        "is not valid TOML"),
    "frequencies of a deeply nested bearing TOML": (
        lambda f: ["frequencies", "--bearing", f["toml_deep"], "--inner-rpm", "1"],
        DEEP),
    "frequencies of a deeply nested bearing JSON": (
        lambda f: ["frequencies", "--bearing", f["json_deep"], "--inner-rpm", "1"],
        DEEP),
    "frequencies of an impossible bearing": (
        lambda f: ["frequencies", "--bearing", f["bearing_json"], "--inner-rpm", "1"],
        "element_diameter"),
    "frequencies of a bearing JSON with a 401-digit diameter": (
        lambda f: ["frequencies", "--bearing", f["bearing_huge_json"], "--inner-rpm", "1"],
        "'element_diameter_m' parameter. Allowed values are positive finite numbers, "
        "but got an integer of 1333 bits"),
    "frequencies of a bearing TOML with a negative 401-digit diameter": (
        lambda f: ["frequencies", "--bearing", f["bearing_huge_toml"], "--inner-rpm", "1"],
        "'pitch_diameter_m' parameter. Allowed values are positive finite numbers, "
        "but got a negative integer of 1333 bits"),
    "frequencies with --inner-rpm=-1E3": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm=-1E3", "--json"], OK),
    "frequencies at 1e308 rpm both ways": (
        lambda f: ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1e308",
                   "--outer-rpm", "-1e308"], OK),
    # diagnose
    "diagnose a missing file": (lambda f: ["diagnose", f["tmp"] / "nope.h5"], "No such file"),
    "diagnose a device": (lambda f: ["diagnose", "/dev/zero"], "a device, not a regular file"),
    "diagnose without speeds names --inner-rpm": (
        lambda f: ["diagnose", f["nospeed"]], "--inner-rpm"),
    "diagnose --outer-rpm alone on a file without speeds": (
        lambda f: ["diagnose", f["nospeed"], "--outer-rpm", "-6.25e2"],
        "(--outer-rpm/--load-n), but not the inner-race speed (--inner-rpm)"),
    "diagnose with both races still": (
        lambda f: ["diagnose", f["rec"], "--inner-rpm", "0", "--outer-rpm", "0"],
        "Both race speeds are 0: nothing turns"),
    "diagnose duplicate channel names": (lambda f: ["diagnose", f["dup"]],
                                         "appears more than once"),
    "diagnose --jobs 0": (lambda f: ["diagnose", f["rec"], "--jobs", "0"], "--jobs must be >= 1"),
    "diagnose --jobs -3": (lambda f: ["diagnose", f["rec"], "--jobs", "-3"],
                           "--jobs must be >= 1"),
    "diagnose --jobs many": (lambda f: ["diagnose", f["rec"], "--jobs", "many"],
                             "argument --jobs: not an integer: 'many'"),
    "diagnose an unknown channel": (lambda f: ["diagnose", f["rec"], "--channel", "z"],
                                    "No channel 'z'"),
    "diagnose a missing config": (lambda f: ["diagnose", f["rec"], "--config",
                                             f["tmp"] / "no.toml"], "Cannot read"),
    "diagnose a config FIFO": (lambda f: ["diagnose", f["rec"], "--config", f["fifo_toml"]],
                               "not a regular file"),
    "diagnose a bad config": (lambda f: ["diagnose", f["rec"], "--config", f["toml_bad"]],
                              "is not valid TOML"),
    "diagnose a deeply nested config": (
        lambda f: ["diagnose", f["rec"], "--config", f["toml_deep"]],
        DEEP),
    "trend with a bad state for severity none": (  # a good one is ignored, with a warning
        lambda f: ["trend", f["rec"], "--levels", f["levels_none"]],
        "'severity_states.none'"),
    "trend with deeply nested levels": (
        lambda f: ["trend", f["rec"], "--levels", f["toml_deep"]],
        DEEP),
    "diagnose an unknown config key": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_unknown"]], "no_such_key"),
    "diagnose with a config number written as text": (
        lambda f: ["diagnose", f["rec"], "--config", f["config_text"]],
        "Invalid value for the 'tolerance' parameter. Allowed values are numbers, not text, "
        "but got '0.03' instead."),
    # Path('') is '.': these read the working folder, or ran with the defaults
    "diagnose an empty path": (lambda f: ["diagnose", ""], "A recording path is empty"),
    "inspect an empty path": (lambda f: ["inspect", ""], "The recording path is empty"),
    "trend an empty path": (lambda f: ["trend", ""], "A recording path is empty"),
    "diagnose with an empty --config": (lambda f: ["diagnose", f["rec"], "--config", ""],
                                        "The configuration file path is empty"),
    "trend with an empty --levels": (lambda f: ["trend", f["rec"], "--levels", ""],
                                     "The trend configuration path is empty"),
    "diagnose with an empty --speed-profile": (
        lambda f: ["diagnose", f["rec"], "--speed-profile", ""],
        "The speed profile path is empty"),
    "simulate with an empty --speed-profile": (
        lambda f: ["simulate", "--bearing", "nu1004", "--load-n", "300", "--speed-profile", "",
                   "-o", f["tmp"] / "sim.h5"], "The speed profile path is empty"),
    "diagnose an unknown bearing": (lambda f: ["diagnose", f["rec"], "--bearing", "nx42"],
                                    "Unknown bearing 'nx42'"),
    "diagnose --plot without a suffix": (
        lambda f: ["diagnose", f["rec"], "--plot", f["tmp"] / "plot"], "plot' must end in .png"),
    "diagnose --plot onto a folder": (
        lambda f: ["diagnose", f["rec"], "--plot", f["dir_png"], "--overwrite"],
        "is an existing folder, not a file name"),
    "diagnose two files that would share a plot": (
        lambda f: ["diagnose", f["rec"], f["dir"] / ".." / "rec.h5", "--plot",
                   f["tmp"] / "p.png"], "several files would write"),
    "diagnose a CSV without its sample rate": (
        lambda f: ["diagnose", f["csv"]], "does not store its sample rate"),
    "diagnose -6.25e2 as the outer speed": (
        lambda f: ["diagnose", f["rec"], "--inner-rpm", "1000", "--outer-rpm", "-6.25e2",
                   "--json"], OK),
    # dataset
    "dataset of a missing spec": (lambda f: ["dataset", f["tmp"] / "no.toml", "-o",
                                             f["tmp"] / "ds"], "Cannot read dataset spec"),
    "dataset of a spec FIFO": (lambda f: ["dataset", f["fifo_toml"], "-o", f["tmp"] / "ds"],
                               "not a regular file"),
    "dataset of a bad spec": (lambda f: ["dataset", f["toml_bad"], "-o", f["tmp"] / "ds"],
                              "is not valid TOML"),
    "dataset of a deeply nested spec": (
        lambda f: ["dataset", f["toml_deep"], "-o", f["tmp"] / "ds"],
        DEEP),
    "dataset with an unknown key": (lambda f: ["dataset", f["spec_unknown"], "-o",
                                               f["tmp"] / "ds"], "colour"),
    "dataset without a seed": (lambda f: ["dataset", f["spec_noseed"], "-o", f["tmp"] / "ds"],
                               "lacks 'dataset.seed'"),
    "dataset whose size overflows": (lambda f: ["dataset", f["spec_overflow"], "-o",
                                                f["tmp"] / "ds"], "gives inf time samples"),
    "dataset into a file": (lambda f: ["dataset", f["spec_ok"], "-o", f["csv"]],
                            "exists and is not a folder"),
    "dataset into a folder holding other files": (
        lambda f: ["dataset", f["spec_ok"], "-o", f["nonempty"]], "is not empty"),
    "dataset --jobs 0": (lambda f: ["dataset", f["spec_ok"], "-o", f["tmp"] / "ds", "--jobs",
                                    "0"], "must be at least 1"),
    "dataset with a bad scheduler address": (
        lambda f: ["dataset", f["spec_ok"], "-o", f["tmp"] / "ds", "--scheduler", "nowhere"],
        "'scheduler' parameter"),
    # reproduce
    "reproduce --seed abc": (lambda f: ["reproduce", "--seed", "abc", "-o", f["tmp"] / "r"],
                             "not an integer: 'abc'"),
    "reproduce --workers 0": (lambda f: ["reproduce", "--quick", "--workers", "0", "-o",
                                         f["tmp"] / "r"], "'workers' parameter"),
    "reproduce into a file": (lambda f: ["reproduce", "--quick", "-o", f["csv"]],
                              "'-o/--output' parameter"),
    "reproduce into a missing parent": (
        lambda f: ["reproduce", "--quick", "-o", f["tmp"] / "a" / "b"], "does not exist"),
    "reproduce under a file": (  # it said the file 'does not exist'
        lambda f: ["reproduce", "--quick", "-o", f["csv"] / "x"], "is not a folder"),
    # the command itself
    "no subcommand": (lambda f: [], "required: COMMAND"),
    "an unknown subcommand": (lambda f: ["explode"], "invalid choice: 'explode'"),
}


def _deny_reading(monkeypatch, path):
    import cmtool.io._files as files

    real = os.open

    def deny(p, flags, *args):
        if os.fspath(p) == os.fspath(path):
            raise PermissionError(13, "Permission denied")
        return real(p, flags, *args)

    monkeypatch.setattr(files.os, "open", deny)


def _run_case(case, files, capsys, monkeypatch):
    build, expected = case
    if build == "denied":  # root reads every file: the denial is made where readers open
        _deny_reading(monkeypatch, files["rec"])
        argv = ["diagnose", files["rec"]]
    else:
        argv = build(files)
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    if expected is OK:
        assert code == 0, err
        assert "Traceback" not in err
    else:
        assert_one_line_error(code, err, expected)
    return out


@pytest.mark.parametrize("name", ISSUE)
def test_issue_cases(name, files, capsys, monkeypatch):
    _run_case(ISSUE[name], files, capsys, monkeypatch)


@pytest.mark.parametrize("name", OWN)
def test_own_cases(name, files, capsys, monkeypatch):
    _run_case(OWN[name], files, capsys, monkeypatch)


def test_the_corpus_has_every_issue_case_and_40_more():
    assert len(ISSUE) == 15 and len(OWN) >= 40


def test_a_bad_plot_is_refused_before_the_diagnosis(files, capsys, monkeypatch):
    import cmtool.diagnose

    def never(*args, **kwargs):
        raise AssertionError("diagnosed before checking --plot")

    monkeypatch.setattr(cmtool.diagnose, "diagnose", never)
    for plot in ("out.xyz", "nodir/x.png", files["png"]):
        code, err = main(["diagnose", str(files["rec"]), "--plot", str(files["tmp"] / plot)]), \
            capsys.readouterr().err
        assert code == 2 and "diagnosed before" not in err


def test_overwrite_replaces_the_plot(files, capsys):
    assert main(["diagnose", str(files["rec"]), "--plot", str(files["png"]), "--overwrite",
                 "-q"]) == 0
    assert files["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_huge_dataset_leaves_nothing_behind(files, capsys):
    out = files["tmp"] / "ds"
    assert main(["dataset", str(files["spec_huge"]), "-o", str(out)]) == 2
    assert not out.exists()


def test_a_dataset_that_cannot_fit_on_the_disk_is_refused_before_its_manifest(
        files, capsys, monkeypatch):
    import collections
    import shutil as sh

    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(sh, "disk_usage", lambda p: usage(10**6, 0, 10**5))
    out = files["tmp"] / "ds"
    code = main(["dataset", str(files["spec_ok"]), "-o", str(out)])
    err = capsys.readouterr().err
    assert_one_line_error(code, err, "(10 samples x 2 channels x 2500 time samples x 4 bytes, "
                                     "before compression)")
    assert not out.exists()
    out.mkdir()  # an existing (empty) folder: refused before manifest.json is written
    assert main(["dataset", str(files["spec_ok"]), "-o", str(out)]) == 2
    assert list(out.iterdir()) == []


def test_reproduce_refusal_comes_before_the_simulations(files, capsys, monkeypatch):
    import cmtool.reproduce

    def never(*args, **kwargs):
        raise AssertionError("simulated before checking the output")

    monkeypatch.setattr(cmtool.reproduce, "run_reproduction", never)
    assert main(["reproduce", "--quick", "-o", str(files["report_dir"])]) == 2
    assert (files["report_dir"] / "report.md").read_text() == "an earlier report"


def test_converted_uestc_like_file_keeps_its_rate(files, capsys):
    assert main(["convert", str(files["mat_fs"]), "-o", str(files["tmp"] / "u.h5")]) == 0
    rec = read_recording(files["tmp"] / "u.h5")
    assert rec.fs == 20000 and rec.channel_names == ("Data",)
