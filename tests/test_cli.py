import json
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest
import scipy.io

from cmtool import __version__
from cmtool.io import read_recording

from badfiles import BAD_FILES, write_valid_h5
from cli_helpers import assert_one_line_error, run


def test_frequencies_json(capsys):
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--outer-rpm", "-625", "--json")
    assert code == 0
    got = json.loads(out)
    assert got["bpfo"] == pytest.approx(145.376, abs=5e-4)
    assert got["bpfi"] == pytest.approx(206.707, abs=5e-4)
    assert {"ftf", "bsf"} <= set(got)
    assert got["rotation"] == "counter-rotation"
    # the speeds as given, not as Hz * 60 makes them (1000.0000000000001)
    assert (got["inner_race_rpm"], got["outer_race_rpm"]) == (1000.0, -625.0)


def test_frequencies_text(capsys):
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--outer-rpm", "625")
    assert code == 0
    assert "33.548 Hz" in out and "47.702 Hz" in out and "co-rotation" in out


def test_frequencies_refuse_a_geometry_file_whose_designation_holds_control_characters(
        capsys, tmp_path):
    # printed as written: the ESC sequence drove the terminal, the newline made a line
    geometry = tmp_path / "b.toml"
    geometry.write_text('designation = "my\\u001b[2Jb\\nfake"\nn_elements = 9\n'
                        "element_diameter_m = 0.005\npitch_diameter_m = 0.04\n")
    code, out, err = run(capsys, "frequencies", "--bearing", str(geometry), "--inner-rpm", "1000")
    assert code == 2 and out == "" and "\x1b" not in err and len(err.splitlines()) == 1
    assert "'designation'" in err and "control characters" in err


@pytest.mark.parametrize("speeds", [["--inner-rpm", "1.7e308"],
                                    ["--inner-rpm", "1e-300", "--outer-rpm", "1000"]])
def test_frequencies_orders_of_absurd_speeds_stay_readable(capsys, speeds):
    # the Hz column (and the orders of a race barely turning) printed 300-digit numbers
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", *speeds, "--orders")
    assert code == 0
    assert max(len(line) for line in out.splitlines()) < 120, out
    assert "e+30" in out
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--orders")
    assert "BPFI                              127.204     7.6323" in out  # ordinary: as before


def test_frequencies_say_a_load_has_no_effect(capsys):
    # --load-n 500 was read, listed in the help as the radial load, and silently ignored;
    # scripts pass one set of options to diagnose, simulate and frequencies: a warning
    args = ("frequencies", "--bearing", "nu1004", "--inner-rpm", "1000")
    code, out, err = run(capsys, *args, "--load-n", "500")
    assert code == 0 and err.strip() == (
        "cmtool: WARNING: --load-n 500 has no effect here: the fault frequencies are "
        "kinematic, set by the geometry and the race speeds alone")
    assert out == run(capsys, *args)[1]
    code, out, _ = run(capsys, "frequencies", "--help")
    assert code == 0 and "--load-n" not in out


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
def test_frequencies_refuse_two_still_races_as_diagnose_does(capsys, json_flag):
    # every line 0.000 Hz "(stationary)" and exit 0, where diagnose refused with exit 2
    code, out, err = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "0",
                         "--outer-rpm", "0", *json_flag)
    assert_one_line_error(code, err, "Both race speeds are 0: nothing turns, so there is no "
                                     "fault line; give the speed of a turning race, "
                                     "--inner-rpm or --outer-rpm.")
    assert out == ""


def test_frequencies_say_that_races_turning_together_make_no_fault_line(capsys):
    # 1000/1000 rpm: BPFO, BPFI and BSF 0 but a load-zone line of 216.667 Hz, with no word
    # that the races do not turn against each other (diagnose: inconclusive)
    args = ("frequencies", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "1000")
    code, out, err = run(capsys, *args)
    assert code == 0
    assert "BPFO                                0.000 Hz" in out
    assert "load-zone passing (healthy)       216.667 Hz" in out
    assert err.strip() == (
        "cmtool: WARNING: the races turn together at 1000 rpm, not against each other: no "
        "element rolls over a race, so BPFO, BPFI and BSF are 0 and diagnose finds no fault "
        "line; the cage and the elements turn with the races, past the load zone, which is "
        "fixed in space")
    code, _, err = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--outer-rpm", "999")
    assert code == 0 and err == ""


@pytest.mark.parametrize("argv", [
    ["-q", "frequencies", "--bearing", "mfpt", "--inner-rpm", "1500"],
    ["frequencies", "-v", "--bearing", "mfpt", "--inner-rpm", "1500"],
    ["frequencies", "--bearing", "mfpt", "--inner-rpm", "1500", "-q"],
])
def test_verbosity_anywhere(capsys, argv):
    assert run(capsys, *argv)[0] == 0


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and __version__ in out


@pytest.mark.parametrize(("argv", "match"), [
    (["frequencies", "--bearing", "nx99", "--inner-rpm", "1"], "Unknown bearing 'nx99'"),
    (["frequencies", "--bearing", "nu1004", "--inner-rpm", "fast"], "not a number: 'fast'"),
    (["frequencies", "--bearing", "nu1004", "--inner-rpm", "nan"], "not a finite number"),
    (["inspect", "missing.h5"], "No such file"),
])
def test_bad_arguments(capsys, argv, match):
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, match)


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_inspect_bad_files(capsys, tmp_path, case):
    changes, match = BAD_FILES[case]
    path = write_valid_h5(tmp_path / "bad.h5", **changes)
    code, _, err = run(capsys, "inspect", str(path))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_inspect_not_hdf5_and_truncated(capsys, tmp_path):
    text = tmp_path / "t.h5"
    text.write_text("not hdf5")
    assert_one_line_error(*run(capsys, "inspect", str(text))[::2], "not an HDF5 file")
    good = write_valid_h5(tmp_path / "g.h5")
    cut = tmp_path / "cut.h5"
    cut.write_bytes(good.read_bytes()[:800])
    assert_one_line_error(*run(capsys, "inspect", str(cut))[::2], "corrupt")


@pytest.mark.parametrize("name", ["r.csv", "r.mat", "r73.h5"])
def test_inspect_says_a_file_it_does_not_read_needs_convert(capsys, tmp_path, name):
    # "r.mat is not an HDF5 file" named no way on, though diagnose reads the file
    path = tmp_path / name
    if name.endswith(".csv"):
        path.write_text("a\n" + "".join(f"{v}\n" for v in range(50)))
    elif name.endswith(".mat"):
        scipy.io.savemat(path, {"a": np.arange(50.0), "fs": 1000.0})
    else:  # a MATLAB v7.3 file is HDF5 with MATLAB's header
        import hdf5storage
        hdf5storage.savemat(str(tmp_path / "r73.mat"), {"a": np.arange(50.0)}, format="7.3",
                            matlab_compatible=True, store_python_metadata=False)
        (tmp_path / "r73.mat").rename(path)  # hdf5storage adds .mat to another name
    what = "a CSV" if name.endswith(".csv") else "a MATLAB .mat"
    code, _, err = run(capsys, "inspect", str(path))
    assert_one_line_error(code, err, f"It is {what} file, which inspect does not read: convert "
                                     f"it first, cmtool convert {path} -o OUT.h5")
    assert ("not a cmtool recording" if name.endswith(".h5") else "is not an HDF5 file") in err


def test_inspect_keeps_a_path_with_a_newline_on_one_line(capsys, tmp_path):
    folder = tmp_path / "pump\n2"
    folder.mkdir()
    good = write_valid_h5(folder / "g.h5")
    code, out, _ = run(capsys, "inspect", str(good))
    assert code == 0
    assert out.splitlines()[0].startswith(str(folder).replace("\n", "\\n") + "/g.h5: ")


def test_inspect_escapes_the_truth_a_file_holds_and_refuses_a_forged_designation(capsys,
                                                                                tmp_path):
    # both were printed as stored: a newline forged a line, an ESC drove the terminal
    path = write_valid_h5(tmp_path / "r.h5")
    with h5py.File(path, "a") as f:
        f.create_group("truth").attrs["fault"] = "inner\x1b[2J"
    code, out, _ = run(capsys, "inspect", str(path))
    assert code == 0 and "\x1b" not in out
    lines = out.splitlines()
    assert lines[-1] == "  truth: fault=inner\\x1b[2J"
    assert [ln for ln in lines if ln.startswith("  truth:")] == [lines[-1]]
    forged = write_valid_h5(tmp_path / "b.h5", bearing={
        "designation": "my\x1b[2Jbearing\n  truth: fault=none", "n_elements": 9,
        "element_diameter_m": 0.005, "pitch_diameter_m": 0.04})
    code, out, err = run(capsys, "inspect", str(forged))
    assert code == 2 and "\x1b" not in err and len(err.splitlines()) == 1
    assert "'designation'" in err


def test_convert_keeps_a_path_with_a_newline_on_one_line(capsys, tmp_path):
    folder = tmp_path / "pump\n2"
    folder.mkdir()
    src = tmp_path / "x.csv"
    src.write_text("a\n" + "\n".join(str(v) for v in np.sin(np.arange(2000.0))) + "\n")
    code, out, _ = run(capsys, "convert", str(src), "--fs", "1000", "-o", str(folder / "x.h5"))
    assert code == 0 and len(out.splitlines()) == 1 and "pump\\n2" in out


@pytest.mark.parametrize("kind", ["csv", "mat", "cwru"])
def test_convert_writes_a_file_name_that_is_not_utf8_escaped(capsys, tmp_path, kind,
                                                              request):
    # the name's byte 0xff is a lone surrogate in Python, which no UTF-8 text can hold: the
    # recording names its source escaped, as stderr shows it, instead of a traceback
    name = os.fsdecode(b"r\xff." + (b"csv" if kind == "csv" else b"mat"))
    src = tmp_path / name
    if kind == "csv":
        src.write_text("a\n" + "\n".join(str(v) for v in np.sin(np.arange(200.0))) + "\n")
    elif kind == "mat":
        scipy.io.savemat(src, {"x": np.sin(np.arange(200.0)), "fs": 1000.0})
    else:
        shutil.copy(request.getfixturevalue("real_file")("cwru_12k_de_105.mat"), src)
    fs = {"csv": ["--fs", "1000"], "mat": [], "cwru": ["--fs", "12000"]}[kind]
    code, _, err = run(capsys, "convert", str(src), *fs, "-o", str(tmp_path / "o.h5"))
    assert code == 0, err
    rec = read_recording(tmp_path / "o.h5")
    assert rec.metadata["original_file"] == "r\\udcff." + name.rsplit(".", 1)[1]
    assert "r\\udcff." in rec.processing[0]


@pytest.mark.parametrize(("sep", "option"), [(";", ";"), ("\t", "\\t"), ("|", "|")])
def test_convert_reads_a_csv_with_the_delimiter_given(capsys, tmp_path, sep, option):
    src = tmp_path / "x.csv"
    src.write_text(f"a{sep}b\n" + "".join(f"{v}{sep}{-v}\n" for v in range(50)))
    code, _, err = run(capsys, "convert", str(src), "--fs", "1000", "-o", str(tmp_path / "x.h5"),
                       "--delimiter", option)
    assert code == 0, err
    rec = read_recording(tmp_path / "x.h5")
    assert rec.channel_names == ("a", "b") and rec.data[1, 49] == -49.0
    code, _, err = run(capsys, "convert", str(src), "--fs", "1000", "-o", str(tmp_path / "y.h5"),
                       "--delimiter", option, "--format", "mat")
    assert_one_line_error(code, err, "--delimiter is for CSV files, not --format mat")


@pytest.mark.parametrize("name", ["x.csv", "x.mat"])
def test_convert_refuses_an_empty_unit(capsys, tmp_path, name):
    # --unit "" was taken for no --unit: the samples were written in g without a word
    src = tmp_path / name
    if name.endswith(".csv"):
        src.write_text("a\n" + "".join(f"{v}\n" for v in range(50)))
    else:
        scipy.io.savemat(src, {"a": np.arange(50.0)})
    code, _, err = run(capsys, "convert", str(src), "--fs", "1000", "-o",
                       str(tmp_path / "x.h5"), "--unit", "")
    assert_one_line_error(code, err, "--unit: an empty unit; known units are")
    assert not (tmp_path / "x.h5").exists()


def test_convert_and_inspect_cwru(capsys, tmp_path, real_file):
    out = tmp_path / "105.h5"
    code, text, _ = run(capsys, "convert", str(real_file("cwru_12k_de_105.mat")),
                        "--fs", "12000", "-o", str(out))
    assert code == 0 and out.exists()
    code, text, _ = run(capsys, "inspect", str(out), "--json")
    info = json.loads(text)
    assert [c["name"] for c in info["channels"]] == ["DE", "FE", "BA"]
    assert info["inner_race_rpm"] == pytest.approx(1797)
    assert info["fault_frequencies_hz"]["bpfi"] == pytest.approx(5.4152 * 1797 / 60, rel=2e-4)
    before = out.read_bytes()
    code, _, err = run(capsys, "convert", str(real_file("cwru_12k_de_106.mat")),
                       "--fs", "12000", "-o", str(out))
    assert_one_line_error(code, err, "exists")
    assert out.read_bytes() == before


@pytest.mark.parametrize("fs", ["11025", "12000.5", "24000"])
def test_convert_refuses_a_rate_the_cwru_data_set_does_not_have(capsys, tmp_path, real_file,
                                                                 fs):
    code, _, err = run(capsys, "convert", str(real_file("cwru_12k_de_105.mat")), "--fs", fs,
                       "-o", str(tmp_path / "c.h5"))
    assert_one_line_error(code, err, "CWRU records are sampled at 12000 or 48000 Hz, not at "
                                     f"fs = {float(fs):g} Hz")
    assert not (tmp_path / "c.h5").exists()


def test_convert_mfpt(capsys, tmp_path, real_file):
    out = tmp_path / "m.h5"
    code, _, _ = run(capsys, "convert", str(real_file("mfpt_OuterRaceFault_vload_2.mat")),
                     "-o", str(out))
    assert code == 0
    code, text, _ = run(capsys, "inspect", str(out))
    assert "48828 Hz" in text and "mfpt" in text


def _mfpt_like(path):
    """An MFPT-style file: struct 'bearing' with gs [g], sr [Hz], rate [Hz] and load [lbf]."""
    gs = np.sin(np.arange(20000.0))[:, None]
    scipy.io.savemat(path, {"bearing": {"gs": gs, "sr": 48828.0, "rate": 25.0, "load": 50.0}})
    return path


def test_convert_mfpt_takes_the_speed_given_alone(capsys, tmp_path):
    # --inner-rpm alone was dropped without a word (the file's 1500 rpm was written); with
    # --outer-rpm beside it, it was used
    mat = _mfpt_like(tmp_path / "m.mat")
    for extra in ([], ["--outer-rpm", "0"]):
        out = tmp_path / f"m{len(extra)}.h5"
        code, _, err = run(capsys, "convert", str(mat), "--inner-rpm", "3000", *extra,
                           "-o", str(out))
        assert code == 0, err
        rec = read_recording(out)
        assert rec.condition.inner_race_rpm == pytest.approx(3000.0)
        assert rec.condition.radial_load == pytest.approx(50.0 * 4.4482216152605)
    code, _, _ = run(capsys, "convert", str(mat), "-o", str(tmp_path / "file.h5"))
    assert code == 0 and read_recording(tmp_path / "file.h5").condition.inner_race_rpm == \
        pytest.approx(1500.0)


def test_convert_mfpt_keeps_only_channels_it_has(capsys, tmp_path):
    # --channels was dropped without a word for MFPT files: 'nope' wrote the file
    mat = _mfpt_like(tmp_path / "m.mat")
    code, _, err = run(capsys, "convert", str(mat), "--channels", "nope", "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "No channel 'nope'; the recording has 'gs'")
    assert not (tmp_path / "o.h5").exists()
    code, _, _ = run(capsys, "convert", str(mat), "--channels", "gs", "-o",
                     str(tmp_path / "o.h5"))
    assert code == 0 and read_recording(tmp_path / "o.h5").channel_names == ("gs",)


def test_convert_says_what_an_hdf5_file_that_is_no_recording_is(capsys, tmp_path):
    # an HDF5 file that h5py wrote, named .mat or .h5, was "already a cmtool recording or not
    # a .mat/CSV file; give --format", and with --format mat "Unknown mat file type, version
    # 0, 0"; a truncated recording was said to be a recording too
    for name in ("plain.mat", "plain.h5"):
        with h5py.File(tmp_path / name, "w") as f:
            f["d"] = np.ones((1, 500))
        code, _, err = run(capsys, "convert", str(tmp_path / name), "-o", str(tmp_path / "o.h5"))
        assert_one_line_error(code, err, f"{name}: an HDF5 file, but neither a cmtool recording "
                                         "(no 'cmtool_schema' root attribute) nor a MATLAB v7.3 "
                                         "file (its first bytes are not MATLAB's header")
        code, _, err = run(capsys, "convert", str(tmp_path / name), "--format", "mat", "--fs",
                           "1000", "-o", str(tmp_path / "o.h5"))
        assert_one_line_error(code, err, f"{name}: a MATLAB v7.3 file without MATLAB's header "
                                         "(an HDF5 file); save it again with MATLAB")
    recording = write_valid_h5(tmp_path / "r.h5")
    code, _, err = run(capsys, "convert", str(recording), "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "r.h5: already a cmtool recording; nothing to convert.")
    cut = tmp_path / "cut.h5"
    cut.write_bytes(recording.read_bytes()[:1500])
    code, _, err = run(capsys, "convert", str(cut), "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "cut.h5 is a truncated or corrupt HDF5 file")
    assert not (tmp_path / "o.h5").exists()


def test_convert_bad_inputs(capsys, tmp_path):
    mat = tmp_path / "x.mat"
    scipy.io.savemat(mat, {"foo": np.ones(3), "bar": np.ones(3)})
    code, _, err = run(capsys, "convert", str(mat), "--fs", "12000", "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "2 arrays (foo (1x3 numeric), bar (1x3 numeric)) could "
                                     "be the samples; name the variable")
    code, _, err = run(capsys, "convert", str(mat), "--variable", "foo", "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "stores no sample rate; on the command line, convert it "
                                     "with 'cmtool convert x.mat --fs VALUE -o OUT.h5'.")
    code, _, err = run(capsys, "convert", str(mat), "--format", "cwru", "--fs", "12000",
                       "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "no CWRU variables")
    csv = tmp_path / "r.csv"
    csv.write_text("1,2\n3,4\n")
    code, _, err = run(capsys, "convert", str(csv), "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "--fs is required")
    assert not (tmp_path / "o.h5").exists()


def test_convert_refuses_an_absurd_sample_rate(capsys, tmp_path):
    src = tmp_path / "x.csv"
    src.write_text("a\n" + "\n".join(str(v) for v in np.sin(np.arange(200.0))) + "\n")
    code, _, err = run(capsys, "convert", str(src), "--fs", "1e308", "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "fs = 1e+308 Hz is too high: cmtool takes at most 1e+09 Hz")
    mat = tmp_path / "x.mat"  # a rate the file stores
    scipy.io.savemat(mat, {"x": np.sin(np.arange(200.0)), "fs": 1e300})
    code, _, err = run(capsys, "convert", str(mat), "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "fs = 1e+300 Hz is too high")
    assert not (tmp_path / "o.h5").exists()
    code, _, err = run(capsys, "convert", str(src), "--fs", "1e9", "-o", str(tmp_path / "o.h5"))
    assert code == 0, err


@pytest.mark.parametrize("command", ["diagnose", "trend"])
def test_a_file_with_an_absurd_sample_rate_is_bad_input(capsys, tmp_path, command):
    rng = np.random.default_rng(1)
    path = write_valid_h5(tmp_path / "r.h5", fs=1e308, data=rng.standard_normal((2, 2000)))
    extra = ["--no-index"] if command == "trend" else []
    code, _, err = run(capsys, command, str(path), "--bearing", "nu1004", "--jobs", "1", *extra)
    assert_one_line_error(code, err, "r.h5: The sample rate fs = 1e+308 Hz is too high")


def test_python_dash_m():
    proc = subprocess.run([sys.executable, "-m", "cmtool", "--version"], capture_output=True,
                          text=True, check=False)
    assert proc.returncode == 0 and __version__ in proc.stdout


def test_a_file_name_the_terminal_cannot_show_is_printed_escaped(tmp_path, sample_dir):
    path = tmp_path / "ü ñ.h5"
    shutil.copy(sample_dir / "outer_race_co_rotation.h5", path)
    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    proc = subprocess.run([sys.executable, "-m", "cmtool", "inspect", str(path)], env=env,
                          capture_output=True, text=True, encoding="ascii",
                          errors="replace", timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "\\xfc \\xf1.h5: 2 channel(s)" in proc.stdout


@pytest.mark.parametrize("command", ["diagnose", "trend"])
@pytest.mark.parametrize("error", [MemoryError("std::bad_alloc"), MemoryError()])
def test_out_of_memory_is_said_in_one_line(capsys, monkeypatch, sample_dir, error, command):
    # under ulimit -v it said 'MemoryError: std::bad_alloc', an internal error, exit 1
    import cmtool.monitor._jobs as jobs

    def fail(job):
        raise error

    monkeypatch.setattr(jobs, "_run", fail)
    path = sample_dir / "outer_race_co_rotation.h5"
    extra = ["--no-index"] if command == "trend" else []
    code, out, err = run(capsys, command, str(path), "--jobs", "1", *extra)
    size = path.stat().st_size / 2**20
    assert code == 2 and "Traceback" not in err, err
    assert (f"{path}: out of memory: analysing it needs more memory than this process may "
            f"take (the file holds {size:.3g} MiB") in err
    assert "free memory or raise the limit" in err
    if command == "diagnose":
        assert_one_line_error(code, err, "out of memory")
        assert out == ""


def _closed_stdout():
    os.close(1)


def test_a_closed_stdout_is_an_error_not_silence(tmp_path, sample_dir):
    # inspect x.h5 >&- exited 0 having printed nothing: Python's print() drops every line
    # when sys.stdout is None
    proc = subprocess.run([sys.executable, "-m", "cmtool", "inspect",
                           str(sample_dir / "outer_race_co_rotation.h5")], stdout=None,
                          stderr=subprocess.PIPE, text=True, timeout=120,
                          preexec_fn=_closed_stdout, check=False)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "cmtool inspect: error: standard output is closed (>&-): nothing can be printed; give "
        "the command a standard output or redirect it to a file"]
    # a command that prints nothing still runs
    csv = tmp_path / "x.csv"
    csv.write_text("".join(f"{np.sin(k):.6f}\n" for k in range(64)))
    proc = subprocess.run([sys.executable, "-m", "cmtool", "-q", "convert", str(csv), "--fs",
                           "1000", "-o", str(tmp_path / "x.h5")], stderr=subprocess.PIPE,
                          text=True, timeout=120, preexec_fn=_closed_stdout, check=False)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert read_recording(tmp_path / "x.h5").n_samples == 64


@pytest.mark.parametrize("argv, prog", [(["--help"], "cmtool"), (["--version"], "cmtool"),
                                        (["inspect", "--help"], "cmtool inspect")])
def test_help_and_version_with_a_closed_stdout_are_an_error_too(argv, prog):
    # argparse drops a failed write of its help: exit 0 having printed nothing, where every
    # command says that its standard output is closed
    proc = subprocess.run([sys.executable, "-m", "cmtool", *argv], stderr=subprocess.PIPE,
                          text=True, timeout=120, preexec_fn=_closed_stdout, check=False)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        f"{prog}: error: standard output is closed (>&-): nothing can be printed; give the "
        "command a standard output or redirect it to a file"]


def test_a_warning_quoting_a_file_name_stays_one_line(tmp_path):
    # a newline or ESC in a name must not forge a log line or reach the terminal raw
    path = write_valid_h5(tmp_path / "rev\ncmtool: ERROR: forged\x1b[2J.h5")
    with h5py.File(path, "a") as f:
        d = f.create_dataset("speed", data=[[600.0, -600.0], [0.0, 0.0]])
        d.attrs.update(fs=1 / 0.099, units="rpm")
    proc = subprocess.run([sys.executable, "-m", "cmtool", "inspect", str(path)],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert lines and all(line.startswith("cmtool: WARNING: ") for line in lines), lines
    assert "\x1b" not in proc.stderr
    assert "rev\\ncmtool: ERROR: forged\\x1b[2J.h5: the inner race speed changes sign" \
        in proc.stderr


@pytest.mark.parametrize("name", ["x.csv", "x.txt", "x", "x.h5.part"])
def test_convert_refuses_a_name_that_is_not_a_recording_s(capsys, tmp_path, name):
    # the output is HDF5 whatever its name; trend and report take only *.h5 and *.hdf5 from
    # a folder, so 'x.csv' would have been silently left out of a trend
    csv = tmp_path / "r.csv"
    csv.write_text("1,2\n3,4\n")
    code, _, err = run(capsys, "convert", str(csv), "--fs", "1000", "-o", str(tmp_path / name))
    assert_one_line_error(code, err, f"-o: The HDF5 recording '{tmp_path / name}' must end in "
                                     ".h5 or .hdf5.")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_every_name_convert_writes_is_found_in_a_folder_by_trend(capsys, tmp_path):
    csv = tmp_path / "r.csv"
    csv.write_text("a\n" + "\n".join(str(v) for v in np.sin(np.arange(4000) / 3.0)) + "\n")
    folder = tmp_path / "fan"
    folder.mkdir()
    for name in ("a.h5", "b.HDF5", "c.hdf5"):
        code, _, err = run(capsys, "convert", str(csv), "--fs", "4000", "--bearing", "skf-6205",
                           "--inner-rpm", "1500", "-o", str(folder / name))
        assert code == 0, err
    code, out, err = run(capsys, "trend", str(folder), "--json", "--jobs", "1", "--no-index")
    assert code == 0, err
    assert sorted(os.path.basename(json.loads(line)["file"]) for line in out.splitlines()) \
        == ["a.h5", "b.HDF5", "c.hdf5"]


def test_each_run_logs_to_the_stderr_of_its_own_time(tmp_path):
    # the CLI's handler kept the stderr of the first main() call: a service capturing each run
    # got the warnings of later runs in the first run's buffer (or "--- Logging error ---")
    import contextlib
    import io

    from cmtool.cli import main

    from speedfiles import with_content

    path = with_content(tmp_path / "s.h5",
                        speed=(np.array([[900.0, 900.0], [0, 0]]), {"fs": 10.0, "units": "rpm"}))
    first, second = io.StringIO(), io.StringIO()
    for buffer in (first, second):
        with contextlib.redirect_stderr(buffer), contextlib.redirect_stdout(io.StringIO()):
            assert main(["inspect", str(path)]) == 0
    assert first.getvalue() == second.getvalue() != ""
    assert "the mean of /speed is 900 rpm" in second.getvalue()


@pytest.mark.parametrize("option", ["--defect-width-mm", "--defect-depth-mm",
                                    "--defect-position-deg"])
def test_simulate_refuses_a_defect_shape_without_a_fault(capsys, tmp_path, option):
    # it simulated a healthy bearing and said nothing of the defect asked for
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--load-n", "500", "--duration-s", "0.05", "-o", str(out), option, "1")
    assert_one_line_error(code, err, f"{option} describes a defect: give --fault too.")
    assert not out.exists()


@pytest.mark.parametrize("without", ["--no-transfer-path", "--paper"])
def test_simulate_refuses_a_transfer_frequency_without_the_transfer_path(capsys, tmp_path,
                                                                          without):
    # the file said transfer_path=False and --transfer-hz was silently ignored
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--load-n", "500", "--duration-s", "0.05", "-o", str(out), without,
                       "--transfer-hz", "3000")
    assert_one_line_error(code, err, f"--transfer-hz sets the casing transfer path, which "
                                     f"{without}")
    assert not out.exists()


@pytest.mark.parametrize(("step", "allowed"), [
    ("1e-9", "steps of at least 1/10 of the step rule's "),
    ("3", "steps that divide the output sample period 1/fs = 20 us")])
def test_simulate_names_a_refused_step_as_given(capsys, tmp_path, step, allowed):
    # it named the 'time_step' parameter and showed 1e-15 (seconds) for the 1e-9 us typed
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--load-n", "500", "--duration-s", "0.05", "--time-step-us", step,
                       "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, f"Invalid value for --time-step-us [us]. Allowed values "
                                     f"are {allowed}")
    assert f"but got {float(step):g} instead." in err and "time_step" not in err
    assert not re.search(r"\d s\b", err)  # every time in microseconds, as the option


@pytest.mark.parametrize("key", ["element_diameter_m", "pitch_diameter_m", "element_length_m",
                                 "radial_clearance_m", "bore_diameter_m", "outside_diameter_m"])
@pytest.mark.parametrize("value", ["nan", "-1.0"])
def test_a_bad_bearing_file_value_is_named_by_its_key(capsys, tmp_path, key, value):
    # the message named the geometry's attribute ('element_diameter'), not the file's key
    keys = {"n_elements": "9", "element_diameter_m": "0.005", "pitch_diameter_m": "0.03",
            key: value}
    path = tmp_path / "b.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in keys.items()))
    code, _, err = run(capsys, "frequencies", "--bearing", str(path), "--inner-rpm", "1000")
    assert_one_line_error(code, err, f"Invalid value for the '{key}' parameter")


@pytest.mark.parametrize("command", ["convert", "simulate", "trend"])
def test_a_refusal_to_overwrite_names_the_option_only(capsys, tmp_path, command):
    # it said "(pass --overwrite, or overwrite=True)", the library's keyword too
    src = tmp_path / "x.csv"
    src.write_text("a\n" + "\n".join(str(v) for v in np.sin(np.arange(200.0))) + "\n")
    out = tmp_path / ("t.csv" if command == "trend" else "x.h5")
    out.write_bytes(b"keep")
    argv = {"convert": ["convert", str(src), "--fs", "1000", "-o", str(out)],
            "simulate": ["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--load-n",
                         "500", "--duration-s", "0.05", "-o", str(out)],
            "trend": ["trend", str(tmp_path), "--csv", str(out)]}[command]
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, "exists; refusing to overwrite it (pass --overwrite).")
    assert "overwrite=True" not in err and out.read_bytes() == b"keep"


def test_convert_says_variable_is_for_mat_files_to_a_csv(capsys, tmp_path):
    # it read the CSV as a .mat file: "not a readable MATLAB .mat file (IndexError: ...)"
    src = tmp_path / "ab.csv"
    src.write_text("a,b\n1,2\n3,4\n5,6\n7,8\n")
    code, _, err = run(capsys, "convert", str(src), "--fs", "1000", "--variable", "a", "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, f"--variable is for .mat files; {src} is a CSV file")
    assert "MATLAB" not in err and not (tmp_path / "o.h5").exists()
    mat = tmp_path / "x.mat"  # a .mat file is still read by the variable named
    scipy.io.savemat(mat, {"a": np.sin(np.arange(200.0)), "b": np.ones(200)})
    code, _, err = run(capsys, "convert", str(mat), "--fs", "1000", "--variable", "a", "-o",
                       str(tmp_path / "o.h5"))
    assert code == 0, err
    assert read_recording(tmp_path / "o.h5").n_channels == 1


def test_simulate_help_and_parser_require_the_load(capsys, tmp_path):
    # the usage showed [--load-n N], and the run then refused to go without it
    code, out, _ = run(capsys, "simulate", "--help")
    usage = " ".join(out.split("\n\n")[0].split())
    assert code == 0 and " --load-n N " in usage and "[--load-n N]" not in usage
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, "the following arguments are required: --load-n")


def test_simulate_help_says_a_one_row_profile_is_a_constant_speed(capsys, tmp_path):
    # the help said every profile must cover 0 to --duration-s; one row covers any duration
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0 and "a single row is a constant speed, for any duration" in " ".join(
        out.split())
    one, two = tmp_path / "one.csv", tmp_path / "two.csv"
    one.write_text("t_s,inner_rpm,outer_rpm\n0.05,1000,0\n")
    two.write_text("t_s,inner_rpm,outer_rpm\n0,1000,0\n0.05,1000,0\n")
    argv = ["simulate", "--bearing", "nu1004", "--load-n", "500", "--duration-s", "0.1",
            "--fs", "20000", "-q", "--speed-profile"]
    code, _, err = run(capsys, *argv, str(one), "-o", str(tmp_path / "one.h5"))
    assert code == 0, err
    assert read_recording(tmp_path / "one.h5").condition.inner_race_rpm == pytest.approx(1000)
    code, _, err = run(capsys, *argv, str(two), "-o", str(tmp_path / "two.h5"))
    assert_one_line_error(code, err, "must cover it")


def test_diagnose_json_has_the_state_with_and_without_fail_on(capsys, sample_dir):
    # state and state_reasons came only with --fail-on: a script reading them broke without it
    files = [str(sample_dir / n) for n in ("healthy_co_rotation.h5",
                                           "outer_race_co_rotation.h5")]
    argv = ["diagnose", *files, "--json", "--jobs", "1", "--in-order"]
    code, out, _ = run(capsys, *argv)
    plain = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and [r["state"] for r in plain] == ["ok", "warning"]
    assert plain[0]["state_reasons"] == [] and "outer_race claimed" in plain[1]["state_reasons"][0]
    code, out, _ = run(capsys, *argv, "--fail-on", "alarm")
    assert code == 0 and [json.loads(line) for line in out.splitlines()] == plain


def _closed_stdin_and_stdout():
    os.close(0)
    os.close(1)


def test_with_stdin_closed_too_no_file_opened_later_takes_descriptor_1(tmp_path):
    # devnull took descriptor 0, the lowest free one, and the next file opened took 1,
    # where C-level output of any library would have gone into it
    script = ("import os, sys; from cmtool.cli import _check_stdout; _check_stdout(); "
              f"fd = os.open({str(tmp_path / 'f')!r}, os.O_WRONLY | os.O_CREAT); "
              "sys.stderr.write(str(fd))")
    proc = subprocess.run([sys.executable, "-c", script], stdin=None, stdout=None,
                          stderr=subprocess.PIPE, text=True, timeout=120,
                          preexec_fn=_closed_stdin_and_stdout, check=False)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stderr) != 1


@pytest.mark.parametrize("command", ["diagnose", "trend", "report"])
def test_a_mat_file_that_needs_an_option_of_convert_says_to_convert_it(tmp_path, capsys,
                                                                       command):
    # "name the variable (variable=NAME, or --variable NAME)": an option these commands do
    # not have; only inspect and convert said to convert the file first
    path = tmp_path / "two.mat"
    scipy.io.savemat(path, {"a": np.arange(500.0), "b": np.arange(500.0), "fs": 1000.0})
    extra = ["-o", str(tmp_path / "r.html")] if command == "report" else []
    code, _, err = run(capsys, command, str(path), "--bearing", "skf-6205", "--inner-rpm",
                       "1000", *extra)
    assert code == 2, err
    assert ("two.mat: 2 arrays (a (1x500 numeric), b (1x500 numeric)) could be the samples; "
            "name the variable") in err
    assert ("; on the command line, convert it with 'cmtool convert two.mat --variable NAME "
            "-o OUT.h5'.") in err
    assert "Traceback" not in err


def test_convert_refuses_a_csv_of_one_row_that_diagnose_would_refuse(tmp_path, capsys):
    # it was written, and diagnose then said the recording holds 1 sample per channel
    path = tmp_path / "one.csv"
    path.write_text("acc\n0.5\n")
    out = tmp_path / "one.h5"
    code, _, err = run(capsys, "convert", str(path), "--fs", "1000", "-o", str(out))
    assert_one_line_error(code, err, f"cmtool convert: error: {path}: it holds 1 sample per "
                                     "channel: no signal; diagnose and trend need at least 2.")
    assert not out.exists()
    path.write_text("acc\n0.5\n0.25\n")
    assert run(capsys, "convert", str(path), "--fs", "1000", "-o", str(out))[0] == 0


def test_convert_channels_naming_the_time_axis_says_it_is_the_time_axis(tmp_path, capsys):
    # "No channel 'Time [s]'; the recording has 'a', 'b'": the column is in the file
    path = tmp_path / "daq.csv"
    path.write_text("Time [s],a,b\n" + "".join(f"{i / 1000:.3f},{i % 7},{i % 5}\n"
                                               for i in range(100)))
    out = tmp_path / "daq.h5"
    code, _, err = run(capsys, "convert", str(path), "--fs", "1000", "--channels", "a,Time [s]",
                       "-o", str(out))
    assert code == 2 and not out.exists()
    assert err.splitlines()[-1] == (
        f"cmtool convert: error: --channels: 'Time [s]' is the time axis of {path} (left out: "
        "it runs at --fs), not a channel; the channels are 'a', 'b'.")
    code, _, err = run(capsys, "convert", str(path), "--fs", "1000", "--channels", "c",
                       "-o", str(out))
    assert code == 2 and "No channel 'c'; the recording has 'a', 'b'." in err
    assert run(capsys, "convert", str(path), "--fs", "1000", "--channels", "b", "-o",
               str(out))[0] == 0
    assert read_recording(out).channel_names == ("b",)


def test_convert_channels_naming_one_twice_names_the_option(tmp_path, capsys):
    # "Channel names must be unique, got ['a', 'a']": no option named
    path = tmp_path / "ab.csv"
    path.write_text("a,b\n1,2\n3,4\n5,6\n")
    out = tmp_path / "ab.h5"
    code, _, err = run(capsys, "convert", str(path), "--fs", "1000", "--channels", "a,b,a",
                       "-o", str(out))
    assert_one_line_error(code, err, "cmtool convert: error: --channels: 'a' is named twice; "
                                     "name each channel once.")
    assert not out.exists()


@pytest.mark.parametrize("name", ["data.dat", "data.h5"])
def test_convert_of_a_file_no_format_fits_says_to_name_its_format(tmp_path, capsys, name):
    # "unknown recording format; tried cmtool-h5, ..., csv": a CSV file is known by its
    # suffix only, and --format csv, which reads it, was not named
    path = tmp_path / name
    path.write_text("a,b\n1,2\n3,4\n5,6\n")
    out = tmp_path / "out.h5"
    code, _, err = run(capsys, "convert", str(path), "--fs", "1000", "-o", str(out))
    assert_one_line_error(code, err, "; if it is one of the formats convert reads, name it: "
                                     "--format cwru, mfpt, mat or csv.")
    assert not out.exists()
    assert run(capsys, "convert", str(path), "--format", "csv", "--fs", "1000", "-o",
               str(out))[0] == 0
    assert read_recording(out).channel_names == ("a", "b")
    code, _, err = run(capsys, "convert", str(tmp_path / "none.csv"), "--fs", "1000", "-o",
                       str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, "No such file")
    assert "--format" not in err


@pytest.mark.parametrize("content, args, said", [
    ("acc_(m/s^2)\n1\n2\n", [], "column 'acc_(m/s^2)' names its unit m/s^2, but the unit given "
     "is g (the default when none is given); give --unit m/s^2, or one unit per channel."),
    ("a b\n1\n2\n", [], "the columns are split at white space, so a name holding a space is "
     "several: give the separator, for a tab --delimiter '\\t'."),
    ("1,5\n-0,7\n", [], "give the comma as the delimiter, --delimiter ',', if these are two "
     "columns of integers."),
])
def test_convert_names_the_options_of_a_csv_file_in_options_only(capsys, tmp_path, content,
                                                                  args, said):
    # "give unit='g' (--unit g ...)": the reader's keyword beside the option
    path = tmp_path / "x.csv"
    path.write_text(content)
    code, _, err = run(capsys, "convert", str(path), "--fs", "10", "-o",
                       str(tmp_path / "x.h5"), *args)
    assert_one_line_error(code, err, said)
    assert "to the reader" not in err and "=" not in err.split("error: ")[1]


@pytest.mark.parametrize("command", ["convert", "diagnose"])
def test_a_file_needing_an_option_is_said_in_options_only(capsys, tmp_path, command):
    mat = tmp_path / "two.mat"
    scipy.io.savemat(mat, {"a": np.arange(500.0), "b": np.arange(500.0), "fs": 1000.0})
    csv = tmp_path / "x.csv"
    csv.write_text("a\n1\n2\n")
    extra = (["-o", str(tmp_path / "o.h5")] if command == "convert" else
             ["--bearing", "skf-6205", "--inner-rpm", "1000"])
    code, _, err = run(capsys, command, str(mat), *extra)
    assert_one_line_error(code, err, "could be the samples; name the variable, --variable NAME;")
    assert "variable=" not in err
    if command == "diagnose":  # convert requires --fs for a CSV file before it reads it
        code, _, err = run(capsys, command, str(csv), *extra)
        assert_one_line_error(code, err, "x.csv: a CSV file does not store its sample rate; on "
                                         "the command line, convert it with 'cmtool convert "
                                         "x.csv --fs VALUE -o OUT.h5'.")
        assert "fs=" not in err


def test_a_mat_file_without_variables_is_not_said_to_need_one_named(capsys, tmp_path):
    path = tmp_path / "empty.mat"
    scipy.io.savemat(path, {})
    code, _, err = run(capsys, "convert", str(path), "-o", str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, "empty.mat: the file holds no variables, no samples.")


@pytest.mark.parametrize("command", ["trend", "report"])
def test_levels_help_names_every_key_of_a_trend_configuration(capsys, command):
    # the help listed the keys but not latch, which a --levels file takes
    import dataclasses

    from cmtool.cli._monitor_args import TREND_CONFIG_KEYS
    from cmtool.monitor import TrendConfig

    keys = tuple(f.name for f in dataclasses.fields(TrendConfig))
    assert TREND_CONFIG_KEYS == keys
    code, out, _ = run(capsys, command, "--help")
    assert code == 0
    assert f"({', '.join(keys)}; see docs/monitoring.md)" in " ".join(out.split())


@pytest.mark.parametrize("suffix, unit, said", [
    (".csv", "g,", "--unit: an empty unit in 'g,'; known units are 'g', "),
    (".csv", "", "--unit: an empty unit; known units are 'g', "),
    (".csv", "gee", "--unit: unknown unit 'gee'; known units are 'g', "),
    (".mat", "g,m", "--unit: one unit per channel ('g,m') is for CSV files"),
    (".mat", "gee", "--unit: unknown unit 'gee'; known units are 'g', "),
])
def test_convert_names_unit_when_it_names_no_unit(capsys, tmp_path, suffix, unit, said):
    # --unit 'g,' said "x.csv: unknown unit ''", naming no option
    path = tmp_path / f"x{suffix}"
    if suffix == ".csv":
        path.write_text("a,b\n1,2\n3,4\n")
    else:
        scipy.io.savemat(path, {"a": np.arange(10.0), "fs": 10.0})
    code, _, err = run(capsys, "convert", str(path), *(["--fs", "10"] if suffix == ".csv" else []),
                       "--unit", unit, "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, said)
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.parametrize("argv", [["inspect", "-x.h5"], ["diagnose", "ok.h5", "-x.h5"],
                                  ["trend", "-x.h5"]])
def test_a_file_named_with_a_leading_dash_is_said_how_to_give(capsys, tmp_path, monkeypatch,
                                                              argv):
    # "the following arguments are required: file", naming neither the file nor the way
    monkeypatch.chdir(tmp_path)
    write_valid_h5(tmp_path / "-x.h5")
    write_valid_h5(tmp_path / "ok.h5")
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, "'-x.h5' was read as an option: give a file whose name "
                                     "starts with '-' as ./-x.h5, or after a '--' that ends "
                                     "the options")
    code, out, _ = run(capsys, "inspect", "--", "-x.h5")
    assert code == 0 and out.startswith("-x.h5: 2 channel(s)")


def test_an_unknown_option_that_is_no_file_gets_no_file_hint(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "inspect", "--jsn")
    assert_one_line_error(code, err, "the following arguments are required: file")
    assert "read as an option" not in err


def test_diagnose_json_gives_a_reader_error_in_options_only(capsys, tmp_path):
    # the error record of diagnose --json kept the reader's "(fs=VALUE to the reader)"
    path = tmp_path / "x.csv"
    path.write_text("a\n1\n2\n")
    code, out, _ = run(capsys, "diagnose", str(path), "--bearing", "nu1004", "--inner-rpm",
                       "1000", "--json")
    assert code == 2
    assert json.loads(out)["error"] == (
        "a CSV file does not store its sample rate; on the command line, convert it with "
        "'cmtool convert x.csv --fs VALUE -o OUT.h5'.")


def test_report_says_an_output_name_holding_a_newline_on_one_line(capsys, tmp_path):
    # "r\nx.html: 1 asset(s), ..." came out as two lines, where every other command escapes
    folder = tmp_path / "h"
    folder.mkdir()
    write_valid_h5(folder / "a.h5")
    out = tmp_path / "r\nx.html"
    code, text, _ = run(capsys, "report", str(folder), "--no-index", "-o", str(out))
    assert code == 0 and out.exists()
    assert text.count("\n") == 1 and text.startswith(f"{tmp_path}/r\\nx.html: 1 asset(s), ")


def test_reproduce_says_a_report_path_holding_a_newline_on_one_line(capsys, tmp_path,
                                                                    monkeypatch):
    # the path of the report was printed as it is: a newline in it made two lines
    import types

    import cmtool.reproduce as reproduce

    result = types.SimpleNamespace(n_simulations=3, run_time=1.25)
    monkeypatch.setattr(reproduce, "run_reproduction", lambda config, **_: result)
    monkeypatch.setattr(reproduce, "write_report",
                        lambda result, out, **_: f"{out}/report.md")
    out = tmp_path / "r\nx"
    code, text, _ = run(capsys, "reproduce", "--quick", "-o", str(out))
    assert code == 0
    assert text == f"{tmp_path}/r\\nx/report.md (3 simulations in 1.2 s)\n"


def test_an_option_value_with_a_leading_dash_is_said_how_to_give(capsys, tmp_path):
    # "argument -o/--output: expected one argument", the name given right after -o
    src = tmp_path / "x.csv"
    src.write_text("a\n1\n2\n")
    code, _, err = run(capsys, "convert", str(src), "--fs", "10", "-o", "-x.h5")
    assert_one_line_error(code, err, "argument -o/--output: expected one argument; '-x.h5' was "
                                     "read as an option: give a value that starts with '-' as "
                                     "--output=-x.h5")
    code, _, err = run(capsys, "convert", str(src), "--fs", "10", "-o", "--overwrite")
    assert_one_line_error(code, err, "argument -o/--output: expected one argument")
    assert "read as an option" not in err


def test_report_lists_a_reader_error_in_options_only(capsys, tmp_path):
    # the report's list of unreadable files kept "(fs=VALUE to the reader)", which the
    # command's own line on stderr leaves out
    csv = tmp_path / "x.csv"
    csv.write_text("a\n1\n2\n")
    good = write_valid_h5(tmp_path / "a.h5")
    out = tmp_path / "r.html"
    code, _, err = run(capsys, "report", str(good), str(csv), "--no-index", "-o", str(out))
    assert "x.csv: a CSV file does not store its sample rate" in err
    page = out.read_text()
    assert "x.csv: a CSV file does not store its sample rate" in page
    assert "to the reader" not in page and "to the reader" not in err


@pytest.mark.parametrize("variable, said", [
    ("a,a", "--variable: 'a' is named twice; name each variable once."),
    ("a,", "--variable: give variable names separated by commas, got 'a,'."),
    ("", "--variable: give variable names separated by commas, got ''."),
])
def test_convert_names_variable_when_its_list_is_bad(capsys, tmp_path, variable, said):
    # 'a,a' said "Channel names must be unique", 'a,' "no variable ''", and '' was taken
    # for no --variable (the file's arrays were then said to need one named)
    path = tmp_path / "two.mat"
    scipy.io.savemat(path, {"a": np.arange(50.0), "b": np.arange(50.0), "fs": 100.0})
    code, _, err = run(capsys, "convert", str(path), "--variable", variable, "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, said)
    code, _, _ = run(capsys, "convert", str(path), "--variable", " a , b", "-o",
                     str(tmp_path / "o.h5"))
    assert code == 0 and read_recording(tmp_path / "o.h5").channel_names == ("a", "b")


@pytest.mark.parametrize("delimiter", ['"', "ab", ""])
def test_convert_names_delimiter_when_it_is_none(capsys, tmp_path, delimiter):
    # '"' (the quote character of a field) raised numpy's TypeError with a traceback; the
    # others said "Invalid value for the 'delimiter' parameter. Allowed values are None ..."
    src = tmp_path / "x.csv"
    src.write_text("a,b\n1,2\n3,4\n")
    code, _, err = run(capsys, "convert", str(src), "--fs", "10", "--delimiter", delimiter,
                       "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, "--delimiter: give one character other than '#', '\"', "
                                     f"'\\r' and '\\n' ('\\t' for a tab), got {delimiter!r}.")


@pytest.mark.parametrize("argv", [["inspect", "-"], ["diagnose", "-"],
                                  ["convert", "-", "--fs", "10", "-o", "x.h5"]])
def test_a_dash_for_standard_input_is_said_to_be_a_file_name(capsys, tmp_path, monkeypatch,
                                                             argv):
    # "No such file: '-'", where many tools read standard input
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, "(a file name: recordings are read from files, not "
                                     "standard input).")


def test_convert_format_csv_of_a_mat_file_says_what_the_file_is(capsys, tmp_path):
    # "cannot read as text ('utf-8' codec can't decode byte 0xe8 ...)"
    mat = tmp_path / "two.mat"
    scipy.io.savemat(mat, {"a": np.arange(50.0), "fs": 100.0})
    code, _, err = run(capsys, "convert", str(mat), "--format", "csv", "--fs", "100", "-o",
                       str(tmp_path / "o.h5"))
    assert_one_line_error(code, err, f"--format csv: {mat} is a MATLAB .mat file, not text; "
                                     "leave out --format to read it as what it is.")
    dat = tmp_path / "x.dat"  # text no format is detected in: read as CSV, as asked
    dat.write_text("a\n1\n2\n")
    code, _, err = run(capsys, "convert", str(dat), "--format", "csv", "--fs", "100", "-o",
                       str(tmp_path / "o.h5"))
    assert code == 0, err
