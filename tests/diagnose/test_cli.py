"""``cmtool diagnose`` through ``main([...])``."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

from cmtool.cli import main
from cmtool.cli.diagnose_cmd import plot_path_for
from cmtool.io import write_recording

from .conftest import TEST_SEED, recording


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("diag")
    out = {}
    for fault in ("healthy", "outer_race"):
        path = d / f"{fault}.h5"
        write_recording(recording(fault, "stationary", seed=TEST_SEED + 11), path)
        out[fault] = path
    broken = d / "broken.h5"
    broken.write_bytes(b"not an hdf5 file")
    out["broken"] = broken
    return out


def test_json_lines_one_per_file(files, capsys):
    code = main(["diagnose", str(files["healthy"]), str(files["outer_race"]), "--json",
                 "--jobs", "1"])
    assert code == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2
    objs = [json.loads(line) for line in lines]
    assert [o["fault"] for o in objs] == ["healthy", "outer_race"]
    for o in objs:
        assert {"file", "fault", "confidence", "severity", "fault_frequencies_hz", "evidence",
                "channel"} <= set(o)
        assert {"level", "defect_width_mm", "sr"} <= set(o["severity"])


def test_a_bad_file_does_not_stop_the_others(files, capsys):
    code = main(["diagnose", str(files["broken"]), str(files["outer_race"]), "--json",
                 "--jobs", "2", "--in-order"])
    assert code == 2
    objs = [json.loads(line) for line in capsys.readouterr().out.strip().splitlines()]
    assert "error" in objs[0] and objs[0]["file"].endswith("broken.h5")
    assert objs[1]["fault"] == "outer_race"


def test_readable_summary_speed_override_and_plot(files, capsys, tmp_path):
    png = tmp_path / "out.png"
    code = main(["diagnose", str(files["outer_race"]), "--inner-rpm", "1800", "--outer-rpm",
                 "0", "--plot", str(png)])
    assert code == 0
    out = capsys.readouterr().out
    assert "Verdict: outer_race" in out
    assert png.stat().st_size > 1000


def test_races_without_relative_motion_print_no_nan_sr_amplitude(files, capsys):
    code = main(["diagnose", str(files["healthy"]), "--inner-rpm", "600", "--outer-rpm", "600"])
    assert code == 0
    out = capsys.readouterr().out
    assert "Verdict: inconclusive" in out and "do not turn relative to each other" in out
    assert "SR amplitude not available" in out and "nan" not in out.lower()


def test_plot_naming_rule():
    assert plot_path_for("a/p.png", "x/rec1.h5", 1) == "a/p.png"
    assert plot_path_for("a/p.png", "x/rec1.h5", 3) == "a/p_rec1.png"
    assert plot_path_for(None, "x.h5", 2) is None


def test_bad_jobs_is_a_one_line_error(files, capsys):
    assert main(["diagnose", str(files["healthy"]), "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err


def test_a_file_error_names_the_file_once(tmp_path, capsys):
    # the reader's message starts with the file's name, which the command printed too
    from badfiles import write_valid_h5

    path = write_valid_h5(tmp_path / "bool.h5", data=np.ones((2, 100), dtype=bool))
    assert main(["diagnose", str(path), "--jobs", "1"]) == 2
    assert capsys.readouterr().err == (f"cmtool diagnose: error: {path}: '/data' must be "
                                       "float32 or float64, not bool.\n")
    assert main(["diagnose", str(path), "--json", "--jobs", "1"]) == 2
    assert json.loads(capsys.readouterr().out)["error"] == \
        "'/data' must be float32 or float64, not bool."


@pytest.mark.parametrize("case", ["missing", "unreadable", "io_error"])
def test_a_file_named_inside_the_message_is_named_once_as_typed(files, tmp_path, capsys,
                                                                 monkeypatch, case):
    # the reader names the absolute path the job was given inside its sentence ("No such
    # file: '/abs/nope.h5'.", "Cannot read '/abs/r.h5': ...", an OSError's "...: '/abs/r.h5'"),
    # after the name as typed
    import cmtool.io
    import cmtool.io._files

    shutil.copy(files["healthy"], tmp_path / "r.h5")
    monkeypatch.chdir(tmp_path)
    if case == "missing":
        name, reason = "nope.h5", "No such file."
    elif case == "io_error":
        name, reason = "r.h5", "cannot read: [Errno 5] Input/output error"

        def fail(path):
            raise OSError(5, "Input/output error", path)

        monkeypatch.setattr(cmtool.io, "detect_format", fail)
    else:
        name, reason = "r.h5", "Cannot read: Permission denied."
        real_open = os.open

        def deny(p, flags, *args):
            if os.path.basename(os.fspath(p)) == name:
                raise PermissionError(13, "Permission denied")
            return real_open(p, flags, *args)

        monkeypatch.setattr(cmtool.io._files.os, "open", deny)
    assert main(["diagnose", name, "--jobs", "1"]) == 2
    assert capsys.readouterr().err == f"cmtool diagnose: error: {name}: {reason}\n"
    assert main(["diagnose", name, "--json", "--jobs", "1"]) == 2
    assert json.loads(capsys.readouterr().out)["error"] == reason


def test_a_recording_of_one_sample_is_refused_alike_in_a_file_and_in_memory(tmp_path, capsys):
    # the file gave "Invalid value for the 'x' parameter ... at least 2 samples" (the trend
    # indicators), the same recording in memory an inconclusive result
    from cmtool import Channel, OperatingCondition, Recording, RecordingError
    from cmtool.diagnose import diagnose

    rec = Recording(data=np.zeros((1, 1)), fs=20000.0, channels=[Channel(name="a", unit="g")],
                    condition=OperatingCondition.from_rpm(1000.0))
    message = ("The recording holds 1 sample per channel: no signal to diagnose; at least 2 "
               "are needed.")
    with pytest.raises(RecordingError, match=f"^{message}$"):
        diagnose(rec, bearing="nu1004")
    path = write_recording(rec, tmp_path / "one.h5")
    assert main(["diagnose", str(path), "--bearing", "nu1004", "--jobs", "1"]) == 2
    assert capsys.readouterr().err == f"cmtool diagnose: error: {path}: {message}\n"


def test_a_link_is_named_by_its_own_path_and_gets_its_plot(files, tmp_path, capsys,
                                                           monkeypatch):
    # the results carry the link's absolute path, not its target's: the CLI looked up the
    # name and the plot by the resolved path, wrote no plot and printed the absolute path
    (tmp_path / "link.h5").symlink_to(files["outer_race"])
    (tmp_path / "folder").symlink_to(files["outer_race"].parent, target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    code = main(["diagnose", "link.h5", "--plot", "p.png", "--jobs", "1"])
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("== link.h5\n")
    assert (tmp_path / "p.png").stat().st_size > 0
    code = main(["diagnose", "folder/outer_race.h5", "link.h5", "--plot", "q.png", "--jobs",
                 "1", "--in-order"])
    out = capsys.readouterr().out
    assert code == 0
    assert [line for line in out.splitlines() if line.startswith("== ")] == \
        ["== folder/outer_race.h5", "== link.h5"]
    assert (tmp_path / "q_outer_race.png").exists() and (tmp_path / "q_link.png").exists()


def test_a_dangling_link_is_one_line_naming_the_link(tmp_path, capsys, monkeypatch):
    (tmp_path / "dang.h5").symlink_to(tmp_path / "nowhere.h5")
    monkeypatch.chdir(tmp_path)
    assert main(["diagnose", "dang.h5", "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cmtool diagnose: error: dang.h5: ") and err.count("\n") == 1
    assert "dangling symbolic link" in err and err.count("dang.h5") == 1


def test_a_file_locked_by_another_process_is_bad_input(files, tmp_path, capsys):
    # the user named the file and it cannot be read now: one line, exit 2 (not 1, a bug)
    import shutil

    from badfiles import held_open_for_writing

    busy = shutil.copy(files["healthy"], tmp_path / "w.h5")
    with held_open_for_writing(busy):
        code = main(["diagnose", str(busy), "--jobs", "1"])
        err = capsys.readouterr().err
        assert code == 2
        assert err == (f"cmtool diagnose: error: {busy}: locked by another process (being "
                       "written?); try again once that process has closed it.\n")
        code = main(["diagnose", str(busy), str(files["outer_race"]), "--json", "--jobs", "1",
                     "--in-order"])
        first, second = (json.loads(line) for line in capsys.readouterr().out.splitlines())
    assert code == 2
    assert first["file"] == str(busy) and first["bad_input"] is True and first["locked"] is True
    assert "locked by another process" in first["error"] and "w.h5" not in first["error"]
    assert second["fault"] == "outer_race"


def test_the_summary_escapes_control_characters_of_the_file_name(files, tmp_path, capsys):
    odd = tmp_path / "pump\x1b[2J\nfake.h5"
    shutil.copy(files["outer_race"], odd)
    assert main(["diagnose", str(odd), "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out
    head = out.splitlines()[0]
    assert head.startswith("== ") and head.endswith(r"pump\x1b[2J\nfake.h5")
    assert "Verdict: outer_race" in out


@pytest.mark.parametrize("scale", [1e200, 1e-300])
def test_a_recording_scaled_to_extreme_amplitudes_diagnoses_without_warnings(
        files, tmp_path, capsys, scale):
    # at 1e200 the indicators squared the samples: RuntimeWarning overflow lines, and
    # under python -W error the command failed
    import warnings

    import h5py

    path = tmp_path / "scaled.h5"
    shutil.copy(files["outer_race"], path)
    with h5py.File(path, "r+") as f:
        f["data"][...] = f["data"][...] * scale
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        codes = [main(["diagnose", str(p), "--json", "--jobs", "1"])
                 for p in (files["outer_race"], path)]
    out, err = capsys.readouterr()
    assert codes == [0, 0] and err == ""
    ref, scaled = (json.loads(line) for line in out.splitlines())
    assert scaled["fault"] == ref["fault"] == "outer_race"
    assert scaled["confidence"] == ref["confidence"]
    assert scaled["severity"]["sr"] == pytest.approx(ref["severity"]["sr"] * scale, rel=1e-3)


def test_a_file_whose_samples_overflow_in_si_names_the_channel(tmp_path, capsys):
    # a file written before convert refused 1e308 g: diagnose named an internal 'x' parameter
    from badfiles import write_valid_h5

    data = np.zeros((2, 2000))
    data[1, 7] = 1e308
    path = write_valid_h5(tmp_path / "huge.h5", data=data, channels=["DE", "FE"])
    code = main(["diagnose", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "Channel 'FE', sample 7 (from 0): 1e+308 g is beyond the largest float64" in err
    assert "'x' parameter" not in err


@pytest.mark.parametrize("sep", ["\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\v", "\f"])
def test_a_summary_line_break_other_than_newline_is_escaped_not_split(sep, capsys):
    # str.splitlines() broke the line at these before one_line could escape them
    from cmtool.cli.diagnose_cmd import _print

    _print({"file": "a.h5", "summary": f"x{sep}y\nz"}, as_json=False)
    assert capsys.readouterr().out == f"== a.h5\nx{repr(sep)[1:-1]}y\nz\n\n"


@pytest.mark.parametrize("bad", [1e308, np.nan])
def test_a_streamed_file_refuses_what_reading_it_refuses(tmp_path, capsys, bad):
    # above max_memory_samples the file was streamed unchecked: 1e308 g gave an overflow
    # warning and "Invalid value for the 'x' parameter", NaN the same 'x' error
    from badfiles import write_valid_h5

    data = np.zeros((2, 5000))
    data[1, 4500] = bad
    path = write_valid_h5(tmp_path / "huge.h5", data=data, channels=["DE", "FE"])
    (tmp_path / "c.toml").write_text("max_memory_samples = 4096\n")
    reason = ("Channel 'FE', sample 4500 (from 0): 1e+308 g is beyond the largest float64 in "
              "m/s^2; give the samples in a unit they fit." if bad == 1e308 else
              "'/data' holds NaN or Inf samples.")
    code = main(["diagnose", str(path), "--config", str(tmp_path / "c.toml"), "--jobs", "1"])
    assert (code, capsys.readouterr().err) == (2, f"cmtool diagnose: error: {path}: {reason}\n")
    code = main(["inspect", str(path)])
    assert (code, capsys.readouterr().err) == (2, f"cmtool inspect: error: huge.h5: {reason}\n")


def test_speeds_that_contradict_the_file_are_printed_as_a_note(sample_dir, capsys):
    # the file holds 1000 / +625 rpm: -625 gave "healthy (confidence 1.00)" without a word
    path = str(sample_dir / "outer_race_co_rotation.h5")
    assert main(["diagnose", path, "--inner-rpm", "1000", "--outer-rpm", "-625"]) == 0
    out = capsys.readouterr().out
    assert ("  - the speeds given (inner 1000 rpm, outer -625 rpm) differ from the recording's "
            "operating condition (inner 1000 rpm, outer 625 rpm) by 1250 rpm in the outer "
            "race, ") in out
    for agreeing in (["--inner-rpm", "1000", "--outer-rpm", "625"], ["--load-n", "100"], []):
        assert main(["diagnose", path, *agreeing]) == 0
        assert "differ from" not in capsys.readouterr().out
