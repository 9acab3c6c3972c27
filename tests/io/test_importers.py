import re

import numpy as np
import pytest
import scipy.io

from cmtool import InvalidParameterError, RecordingError, get_bearing
from cmtool.io import detect_format, read_csv, read_cwru_mat, read_mfpt_mat, read_recording

CWRU = ["cwru_normal_097.mat", "cwru_12k_de_105.mat", "cwru_12k_de_106.mat",
        "cwru_12k_de_118.mat", "cwru_12k_de_130.mat", "cwru_12k_de_131.mat",
        "cwru_12k_de_169.mat", "cwru_12k_de_185.mat", "cwru_12k_de_197.mat",
        "cwru_12k_de_209.mat", "cwru_12k_de_222.mat", "cwru_12k_de_234.mat"]
MFPT = ["mfpt_InnerRaceFault_vload_2.mat", "mfpt_OuterRaceFault_vload_2.mat"]


@pytest.mark.parametrize("name", CWRU)
def test_every_cwru_record(name, real_file, real_manifest):
    path = real_file(name)
    entry = real_manifest[name]
    assert detect_format(path) == "cwru-mat"
    rec = read_cwru_mat(path, fs=entry["sampling_rate_hz"])
    expected_channels = [c["variable"].split("_")[1] for c in entry["channels"]]
    assert list(rec.channel_names) == expected_channels
    assert rec.n_samples == entry["channels"][0]["n_samples"]
    assert rec.condition.inner_race_rpm == pytest.approx(entry["shaft_speed_rpm"])
    assert rec.condition.outer_race_hz == 0.0
    assert rec.bearing == get_bearing("skf-6205")
    assert rec.metadata["record"] == entry["record_number"]
    de = entry["channels"][0]
    # the manifest's rms is taken about the mean
    np.testing.assert_allclose(rec.channel("DE").std(), de["rms"], rtol=1e-5)


def test_cwru_channel_selection_and_rpm_override(real_file):
    rec = read_cwru_mat(real_file("cwru_12k_de_105.mat"), fs=12000, channels=["FE"],
                        rpm=1800)
    assert rec.channel_names == ("FE",)
    assert rec.condition.inner_race_rpm == pytest.approx(1800)
    with pytest.raises(RecordingError, match="no BA channel"):
        read_cwru_mat(real_file("cwru_normal_097.mat"), fs=48000, channels=["BA"])


def _cwru(tmp_path):
    path = tmp_path / "105.mat"
    scipy.io.savemat(path, {"X105_DE_time": np.ones((100, 1)), "X105_FE_time": np.zeros((100, 1)),
                            "X105RPM": 1797.0})
    return path


def test_cwru_channels_given_as_one_name_or_none_at_all(tmp_path):
    # channels="DE" was split into 'D' and 'E' ("no D channel"); channels=[] was reported as
    # "channels [] have different lengths []"
    path = _cwru(tmp_path)
    rec = read_cwru_mat(path, fs=12000, channels="FE")
    assert rec.channel_names == ("FE",) and rec.data.tolist() == [[0.0] * 100]
    with pytest.raises(InvalidParameterError) as info:
        read_cwru_mat(path, fs=12000, channels=[])
    assert str(info.value) == ("Invalid value for the 'channels' parameter. Allowed values are "
                               "None (all present) or a non-empty sequence of 'DE', 'FE' and "
                               "'BA', but got [] instead.")
    with pytest.raises(RecordingError, match=r"^105\.mat: no BA channel; the file has DE, FE\.$"):
        read_cwru_mat(path, fs=12000, channels="BA")


def test_mat_channels_given_as_one_name_is_one_name(tmp_path):
    # channels="xy" silently named the two columns 'x' and 'y'
    from cmtool.io import read_mat

    path = tmp_path / "m.mat"
    scipy.io.savemat(path, {"sig": np.ones((100, 2))})
    assert read_mat(path, fs=100.0, channels=["x", "y"]).channel_names == ("x", "y")
    with pytest.raises(RecordingError, match=r"^m\.mat: 1 channel name\(s\) for 2 channel\(s\)\.$"):
        read_mat(path, fs=100.0, channels="xy")
    scipy.io.savemat(path, {"sig": np.ones(100)})
    assert read_mat(path, fs=100.0, channels="acc").channel_names == ("acc",)


@pytest.mark.parametrize("unit", [None, 5, [None, "g"]])
def test_csv_unit_that_is_no_text_is_refused_by_name(tmp_path, unit):
    # unit=None gave a bare "TypeError: 'NoneType' object is not iterable"
    path = tmp_path / "a.csv"
    path.write_text("a,b\n1,2\n3,4\n")
    with pytest.raises(InvalidParameterError) as info:
        read_csv(path, fs=100.0, unit=unit)
    assert str(info.value) == (
        "Invalid value for the 'unit' parameter. Allowed values are units ('g', 'm/s^2', "
        "'mm/s^2', 'm/s', 'mm/s', 'm', 'mm', 'um') or a sequence of them, one per channel, but "
        f"got {unit!r} instead.")
    assert read_csv(path, fs=100.0, unit=["g", "m/s"]).channels[1].unit == "m/s"


def test_a_cwru_file_holding_two_records_reads_one_of_them_whole(tmp_path, caplog):
    # the channels of the first record were read with the speed of the other (X099RPM): the
    # data of record 98 went out as record 99 at 1750 rpm
    x = np.sin(np.arange(6000.0))[:, None]
    path = tmp_path / "99.mat"
    two = {"X098_DE_time": x, "X098_FE_time": x, "X099_DE_time": 2 * x, "X099_FE_time": 2 * x}
    scipy.io.savemat(path, {**two, "X099RPM": np.array([[1750]], dtype=np.uint16)})
    rec = read_cwru_mat(path, fs=48000.0)
    assert rec.metadata["record"] == 99 and rec.condition.inner_race_rpm == 1750.0
    np.testing.assert_array_equal(rec.data, 2 * x.T[[0, 0]])
    assert "holds the variables of CWRU records 98, 99; record 99, the one with a speed " \
           "(X099RPM), is read" in caplog.text
    for speeds in ({}, {"X098RPM": 1772.0, "X099RPM": 1750.0}):
        scipy.io.savemat(path, {**two, **speeds})
        with pytest.raises(RecordingError, match=r"^99\.mat: the file holds the variables of 2 "
                                                 r"CWRU records \(98, 99\), and its speed "
                                                 r"variables do not say which one it is"):
            read_cwru_mat(path, fs=48000.0)


def test_cwru_baseline_at_wrong_rate_is_logged(real_file, caplog):
    read_cwru_mat(real_file("cwru_normal_097.mat"), fs=12000)
    assert "48 kHz" in caplog.text


@pytest.mark.parametrize("name", MFPT)
def test_mfpt(name, real_file, real_manifest):
    path = real_file(name)
    entry = real_manifest[name]
    rec = read_recording(path)
    assert rec.fs == entry["sampling_rate_hz"]
    assert rec.n_samples == entry["verification"]["sample_count"]
    assert rec.condition.inner_race_rpm == pytest.approx(entry["shaft_speed_rpm"])
    assert rec.condition.radial_load == pytest.approx(50 * 4.4482216, rel=1e-6)
    assert rec.bearing.designation == "mfpt"
    np.testing.assert_allclose(rec.channel("gs").std(),
                               entry["verification"]["rms_g"], rtol=1e-5)


def test_mat_without_expected_variables(tmp_path):
    path = tmp_path / "other.mat"
    scipy.io.savemat(path, {"signal": np.ones(10)})
    assert detect_format(path) == "mat"  # any .mat file: its one data variable
    with pytest.raises(RecordingError,
                       match=r"stores no sample rate; .* \(fs=VALUE to the reader\)"):
        read_recording(path)
    assert read_recording(path, fs=10.0).channel_names == ("signal",)
    with pytest.raises(RecordingError, match="no CWRU variables"):
        read_cwru_mat(path, fs=12000)
    with pytest.raises(RecordingError, match="no MFPT 'bearing' struct"):
        read_mfpt_mat(path)
    scipy.io.savemat(path, {"X001_DE_time": np.ones((10, 1))})
    with pytest.raises(RecordingError, match="no XNNNRPM"):
        read_cwru_mat(path, fs=12000)


def test_csv(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("acc_x,acc_y\n1,2\n3,4\n5,6\n")
    rec = read_recording(path, fs=1000.0, unit="m/s^2")
    assert rec.channel_names == ("acc_x", "acc_y")
    np.testing.assert_array_equal(rec.channel("acc_y"), [2, 4, 6])
    path.write_text("1 2\n3 x\n")
    with pytest.raises(RecordingError, match="non-numeric"):
        read_csv(path, fs=1000.0)


def test_csv_values_that_overflow_in_si_are_refused_by_file_line_column_and_unit(tmp_path):
    # 1e308 g is inf m/s^2: it was accepted, and diagnose later failed on an internal 'x'
    path = tmp_path / "huge.csv"
    path.write_text("a,b\n1.0,2.0\n0.5,1e308\n")
    with pytest.raises(RecordingError, match=r"^huge\.csv: line 3, column 'b': 1e\+308 g "
                       r"is beyond the largest float64 in m/s\^2"):
        read_csv(path, fs=1000.0)
    assert read_csv(path, fs=1000.0, unit="m/s^2").data[1, 1] == 1e308  # fits in SI


# numpy counts data rows, from 0 for a value it cannot read and from 1 for a change of
# width ("row 499" was line 501 of the file); the error names the line an editor shows
_PREAMBLE = "# logger v2\n\nt,a\n" + "0.1,0.2\n" * 496 + "# gap\n\n"  # 501 lines


@pytest.mark.parametrize(("last", "message"), [
    ("0.1,abc", "non-numeric or ragged CSV data at line 502, column 2 ('a'): 'abc' is not a "
                "number."),
    ("0.1,0.2,0.3", "non-numeric or ragged CSV data at line 502: 3 column(s), where line 4 "
                    "has 2."),
    ("0.1,", "non-numeric or ragged CSV data at line 502, column 2 ('a'): '' is not a number."),
    ("0.1 # a comment, 0.2", "non-numeric or ragged CSV data at line 502: 1 column(s), where "
                             "line 4 has 2."),
    ("0.1,1_0", "at line 502, column 2 ('a'): '1_0' is not a number."),  # float() takes it
    ("0.1," + "9" * 5000 + "x", "at line 502, column 2 ('a'): '" + "9" * 40 + "'... (5001 "
                                "characters) is not a number."),
    ("0.1,1e308", "line 502, column 'a': 1e+308 g is beyond the largest float64 in m/s^2"),
    # numpy reads these as numbers; the recording would refuse them without a line
    ("0.1,1e999", "line 502, column 'a': '1e999' is read as inf, not a finite sample."),
    ("nan,0.2", "line 502, column 't': 'nan' is read as nan, not a finite sample."),
], ids=["not a number", "ragged", "empty", "commented out", "underscore", "huge field",
        "overflow in SI", "beyond float64", "nan"])
def test_a_bad_csv_line_is_named_by_its_line_in_the_file(tmp_path, last, message):
    path = tmp_path / "log.csv"
    path.write_text(_PREAMBLE + last + "\n" + "0.1,0.2\n" * 3)
    with pytest.raises(RecordingError) as caught:
        read_csv(path, fs=1000.0)
    text = str(caught.value)
    assert text.startswith("log.csv: ") and message in text and "row" not in text


def test_a_bad_csv_line_is_named_by_its_line_with_white_space_columns(tmp_path):
    path = tmp_path / "log.txt"
    path.write_text("1 2\n\n# c\n3 x\n")
    with pytest.raises(RecordingError, match=r"^log\.txt: non-numeric or ragged CSV data at "
                                             r"line 4, column 2: 'x' is not a number\.$"):
        read_csv(path, fs=1000.0)


def test_format_that_needs_the_sample_rate_says_so(tmp_path):
    path = tmp_path / "cwru_like.mat"
    scipy.io.savemat(path, {"X001_DE_time": np.ones((10, 1)), "X001RPM": np.array([[1797]])})
    with pytest.raises(RecordingError, match="does not store its sample rate.*cmtool convert"):
        read_recording(path)
    assert read_recording(path, fs=12000.0).fs == 12000.0


def test_a_byte_order_mark_is_not_part_of_the_first_name(tmp_path):
    path = tmp_path / "excel.csv"
    path.write_bytes("\ufeffa,b\n1,2\n3,4\n".encode())
    assert [c.name for c in read_csv(path, fs=100.0).channels] == ["a", "b"]
    path.write_bytes("\ufeff1,2\n3,4\n".encode())  # no header: the data start at once
    np.testing.assert_array_equal(read_csv(path, fs=100.0).data, [[1, 3], [2, 4]])


def test_convert_refuses_the_options_an_mfpt_file_overrides(real_file, tmp_path, capsys):
    # an MFPT file stores its rate and is in g: --fs and --unit were dropped without a word
    from cmtool.cli import main

    path = real_file(MFPT[1])
    for extra, why in ((["--fs", "1000"], "--fs is not used for MFPT files"),
                       (["--unit", "furlong"], "--unit is for CSV and plain .mat files")):
        assert main(["convert", str(path), *extra, "-o", str(tmp_path / "o.h5")]) == 2
        assert why in capsys.readouterr().err
    assert not (tmp_path / "o.h5").exists()


@pytest.mark.parametrize("delimiter", ["", ",,", "#", "\n", "\r", 1, b","])
def test_a_delimiter_numpy_cannot_take_is_refused_by_name(tmp_path, delimiter):
    # '' was numpy's ValueError "empty separator", ',,' its TypeError
    path = tmp_path / "x.csv"
    path.write_text("a;b\n1;2\n3;4\n")
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'delimiter' "
                                                    r"parameter\. Allowed values are None or one "
                                                    r"character other than '#'"):
        read_csv(path, fs=100.0, delimiter=delimiter)
    np.testing.assert_array_equal(read_csv(path, fs=100.0, delimiter=";").data, [[1, 3], [2, 4]])


def test_a_column_of_numbers_with_decimal_commas_is_refused(tmp_path):
    # "-0,5370" was read as two channels, 0 and 5370: the integer part and the fraction digits
    path = tmp_path / "de.csv"
    values = [0.1257, 0.3, -0.537, 1.05]
    path.write_text("".join(f"{v:.4f}\n".replace(".", ",") for v in values))
    with pytest.raises(RecordingError, match=r"^de\.csv: line 3 \('-0,5370'\) reads as the two "
                                             r"columns -0 and 5370: a number with a decimal "
                                             r"comma\?"):
        read_csv(path, fs=100.0)
    path.write_text("0,1257\n1,05\n")  # a fraction with a leading zero
    with pytest.raises(RecordingError, match=r"line 2 \('1,05'\) reads as the two columns 1 "
                                             r"and 05"):
        read_csv(path, fs=100.0)
    # the comma given as the separator: two columns of integers, as written
    np.testing.assert_array_equal(read_csv(path, fs=100.0, delimiter=",").data,
                                  [[0, 1], [1257, 5]])


def test_numbers_in_double_quotes_are_read(tmp_path):
    # pandas (quoting=QUOTE_ALL) and spreadsheets quote every field: '"1"' was refused as
    # "not a number", though the header's quotes were taken off
    path = tmp_path / "q.csv"
    path.write_text('"a","b"\n"1.5","-2"\n"3",4e-3\n')
    rec = read_csv(path, fs=100.0)
    assert rec.channel_names == ("a", "b")
    np.testing.assert_array_equal(rec.data, [[1.5, 3.0], [-2.0, 4e-3]])
    path.write_text('"a";"b"\n"1,5";"2"\n"3";"4"\n')
    with pytest.raises(RecordingError, match=r"at line 2, column 1 \('a'\): '\"1,5\"' is not a "
                                             r"number \(a decimal comma\?"):
        read_csv(path, fs=100.0)


def test_a_quoted_header_name_may_hold_the_separator(tmp_path):
    # the header was split at every comma, its quotes ignored: '"a","b, c"' was "3 header
    # name(s) for 2 column(s)", though numpy reads the quoted numbers as two columns
    path = tmp_path / "q.csv"
    path.write_text('"a","b, c"\n"0.5","1.5"\n"0.25","2.5"\n')
    rec = read_csv(path, fs=100.0)
    assert rec.channel_names == ("a", "b, c")
    np.testing.assert_array_equal(rec.data, [[0.5, 0.25], [1.5, 2.5]])
    path.write_text('"time";"acc; x [g]"\n0;1\n0.01;2\n0.02;3\n0.03;4\n')
    assert read_csv(path, fs=100.0).channel_names == ("acc; x [g]",)


def test_two_columns_of_integers_are_still_read(tmp_path):
    path = tmp_path / "counts.csv"
    path.write_text("12,-40\n0,7\n-3,100\n")
    np.testing.assert_array_equal(read_csv(path, fs=100.0).data, [[12, 0, -3], [-40, 7, 100]])


@pytest.mark.parametrize("name, step", [("time", 1e-3), ("Time [s]", 1e-3), ("t", 1e-3),
                                        ("time_ms", 1.0)])
def test_a_time_column_is_left_out_when_it_runs_at_fs(tmp_path, caplog, name, step):
    # the time of each line was read as a channel in g: diagnose and trend (which takes the
    # first acceleration channel) analysed the time axis
    path = tmp_path / "daq.csv"
    acc = np.sin(np.arange(300.0))
    path.write_text(f"{name},acc\n" + "".join(f"{i * step:.6g},{a!r}\n"
                                               for i, a in enumerate(acc.tolist())))
    rec = read_csv(path, fs=1000.0)
    assert rec.channel_names == ("acc",)
    np.testing.assert_array_equal(rec.data[0], acc)
    assert f"column {name!r} is the time axis (at fs, 1000 Hz), not a channel" in caplog.text


@pytest.mark.parametrize("name", ["time_us", "Time [us]", "time (\u00b5s)", "t_\u03bcs"])
def test_a_time_column_in_microseconds_is_left_out_when_it_runs_at_fs(tmp_path, caplog, name):
    # it was read as an acceleration channel in g: diagnose analysed the time axis
    path = tmp_path / "daq.csv"
    acc = np.sin(np.arange(300.0))
    path.write_text(f"{name},acc\n" + "".join(f"{i * 1e6 / 25_600:.4f},{a!r}\n"
                                               for i, a in enumerate(acc.tolist())),
                    encoding="utf-8")
    rec = read_csv(path, fs=25_600.0)
    assert rec.channel_names == ("acc",)
    np.testing.assert_array_equal(rec.data[0], acc)
    assert f"column {name!r} is the time axis (at fs, 25600 Hz), not a channel" in caplog.text
    if name.startswith("t_"):
        return  # 't' may name a temperature: off the grid, a channel
    with pytest.raises(RecordingError, match=r"does not run at fs = 12800 Hz: its value 39\.0625 "
                                             r"at data row 2 is off the grid of 1/fs from 0 "
                                             r"\(us\)"):
        read_csv(path, fs=12_800.0)


def test_a_time_column_that_contradicts_fs_is_refused(tmp_path):
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(300)))
    with pytest.raises(RecordingError, match=r"^daq\.csv: the time column 'time' does not run at "
                                             r"fs = 2000 Hz: its value 0\.003 at data row 4 is "
                                             r"off the grid of 1/fs from 0 \(s\), a gap, an "
                                             r"uneven step or another rate; give the rate it was "
                                             r"recorded at, or leave the column out"):
        read_csv(path, fs=2000.0)
    assert read_csv(path, fs=1e6).channel_names == ("acc",)  # its values in ms agree
    path.write_text("time\n0\n0.001\n0.002\n")
    with pytest.raises(RecordingError, match="column 'time' is the time axis; the file holds no "
                                             "other column"):
        read_csv(path, fs=1000.0)


def test_a_short_time_column_that_runs_as_well_at_another_rate_is_refused(tmp_path, caplog):
    # 0, 1, 2 ms at fs = 2000 Hz lay on the 0.5 ms grid to the 1 ms they are written to: the
    # column was left out as confirming 2000 Hz, which it contradicts
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n0,1\n0.001,2\n0.002,3\n")
    for fs, other in ((2000.0, 1000), (1000.0, 2000)):
        with pytest.raises(RecordingError, match=rf"^daq\.csv: the time column 'time' cannot "
                                                 rf"confirm fs = {fs:g} Hz: its 3 values, written "
                                                 rf"to 0\.001 s, run as well at {other} Hz; "):
            read_csv(path, fs=fs)
    assert "left out" not in caplog.text
    path.write_text("time,acc\n0,1\n0.0005,2\n0.0010,3\n")  # finer than a sample: it shows fs
    assert read_csv(path, fs=2000.0).channel_names == ("acc",)


def test_a_time_column_written_with_g_is_on_its_grid(tmp_path, caplog):
    # %g writes six significant digits: 1.00006 s to 1e-5 s, 3.90625e-05 s to 1e-10 s; held
    # to the finest for all, a 3 s record at 25.6 kHz was "off the grid" at row 25606
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{k / 25_600:g},{k % 7}\n" for k in range(76_800)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)
    for fs in (12_800.0, 25_625.6):  # another rate, or one 0.1 % off, is still refused
        with pytest.raises(RecordingError, match=rf"does not run at fs = {fs:g} Hz"):
            read_csv(path, fs=fs)
    # from 0.5 s, the finest decade is the most populated: 1.00002 s is still held to 1e-5 s
    path.write_text("time,acc\n" + "".join(f"{0.5 + k / 25_600:g},{k % 7}\n"
                                           for k in range(15_360)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)


def test_a_time_column_of_epoch_times_is_held_to_its_written_resolution(tmp_path, caplog):
    # 1702900000.000039 was taken as written to whole seconds (a tolerance relative to the
    # value): a second of 25.6 kHz samples passed as well at 12.8 and 51.2 kHz
    path = tmp_path / "daq.csv"
    path.write_text("timestamp,acc\n" + "".join(f"{1702900000 + k / 25_600:.6f},{k % 7}\n"
                                                 for k in range(25_600)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)
    for fs in (12_800.0, 51_200.0):
        with pytest.raises(RecordingError, match=rf"does not run at fs = {fs:g} Hz: its value "):
            read_csv(path, fs=fs)
    # each value as the file writes it: with :g every one was 1.7029e+09
    with pytest.raises(RecordingError, match=r"its value 1702900000\.000039 at data row 2 is "
                                             r"off the grid of 1/fs from 1702900000 \(s\)"):
        read_csv(path, fs=51_200.0)


@pytest.mark.parametrize("fs, fmt", [(1000.0, "{:.6f}"), (25_600.0, "{:.6f}"), (25_600.0, "{:g}"),
                                     (25_600.0, "{:.9e}")])
def test_a_pre_trigger_time_column_is_held_to_its_written_resolution(tmp_path, caplog, fs, fmt):
    # from -1 s, the first value alone in its decade was written to 1 s: every file from
    # -1.000000 to below +1 s was refused as "written to 1 s", and a gap of 0.3 s passed
    path = tmp_path / "trig.csv"
    times = np.arange(-int(fs), int(fs)) / fs
    path.write_text("time,acc\n" + "".join(f"{fmt.format(t)},{k % 7}\n"
                                           for k, t in enumerate(times)))
    assert read_csv(path, fs=fs).channel_names == ("acc",)
    for other in (fs / 2.0, fs * 2.0):
        with pytest.raises(RecordingError, match=rf"does not run at fs = {other:g} Hz"):
            read_csv(path, fs=other)
    gap = np.concatenate([times[:int(0.4 * fs)], times[int(0.7 * fs):]])  # 0.3 s missing
    path.write_text("time,acc\n" + "".join(f"{fmt.format(t)},{k % 7}\n"
                                           for k, t in enumerate(gap)))
    with pytest.raises(RecordingError, match=rf"does not run at fs = {fs:g} Hz: its value \S+ "
                                             rf"at data row {int(0.4 * fs) + 1} is off the grid"):
        read_csv(path, fs=fs)


def test_a_time_columns_resolution_is_worked_out_once_per_read(tmp_path, monkeypatch, caplog):
    # it was worked out for the grid and again for the half and twice rate, each a fifth of
    # the time a 20 s record at 25.6 kHz takes to read
    from cmtool.io import _csv
    calls = []
    resolution = _csv._resolution
    monkeypatch.setattr(_csv, "_resolution", lambda values: calls.append(1) or resolution(values))
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{k / 25_600:.6f},{k % 7}\n" for k in range(2560)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)
    assert len(calls) == 1


@pytest.mark.parametrize("times, row", [
    ([0.1 * i + 0.05 * (i % 2) for i in range(1001)], 2),  # steps of 0.15 and 0.05 s, fs 10 Hz
    ([0.1 * i + (10.0 if i >= 500 else 0.0) for i in range(1001)], 501),  # 100 samples missing
])
def test_a_time_column_with_an_uneven_step_or_a_gap_is_refused_at_its_line(tmp_path, times,
                                                                           row):
    # only the mean rate was compared: uneven steps passed as uniform samples, and a gap was
    # told to "give the rate the file was recorded at"
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{t:.4f},{i % 7}\n" for i, t in enumerate(times)))
    with pytest.raises(RecordingError, match=rf"does not run at fs = 10 Hz: its value \S+ at data "
                                             rf"row {row} is off the grid"):
        read_csv(path, fs=10.0)


def test_a_time_column_written_to_the_millisecond_is_on_its_grid(tmp_path, caplog):
    # LabVIEW writes %.3f: the last time of a short 25.6 kHz record is 0.2 % off its rate
    path = tmp_path / "lv.csv"
    path.write_text("Time,acc\n" + "".join(f"{i / 25_600:.3f},{i % 7}\n" for i in range(200)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)
    path.write_text("t,acc\n" + "".join(f"{i / 25.6:.6f},{i % 7}\n" for i in range(200)))
    assert read_csv(path, fs=25_600.0).channel_names == ("acc",)  # in ms, as agrees


@pytest.mark.parametrize("name", ["T", "t", "Temps", "TS"])
def test_a_column_named_t_that_is_no_time_axis_is_a_channel(tmp_path, name):
    # a temperature 'T' rising 40.0 ... 41.0 was refused as a time axis at 1999 Hz
    path = tmp_path / "temp.csv"
    temps = np.repeat(np.arange(40.0, 41.05, 0.1), 200)[:2000]
    path.write_text(f"{name},acc\n" + "".join(f"{t:.1f},{i % 7}\n" for i, t in
                                               enumerate(temps)))
    assert read_csv(path, fs=25_600.0).channel_names == (name, "acc")


def test_a_time_column_that_is_not_finite_is_named_at_its_line(tmp_path, caplog):
    # "runs at 0 Hz (3 lines from 0 to inf s)"; the warning that it was left out came first
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n0,1\n0.001,2\ninf,3\n")
    with pytest.raises(RecordingError, match=r"^daq\.csv: line 4, column 'time': 'inf' is read as "
                                             r"inf, not a finite sample\.$"):
        read_csv(path, fs=1000.0)
    path.write_text("time,acc\n0,1\n0.001,nan\n0.002,3\n")
    with pytest.raises(RecordingError, match="'nan' is read as nan"):
        read_csv(path, fs=1000.0)
    assert "left out" not in caplog.text


def test_the_unit_count_names_the_time_column_left_out(tmp_path):
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(9)))
    with pytest.raises(RecordingError, match=r"2 unit\(s\) for 1 channel\(s\) \(column 'time', "
                                             r"the time axis, is no channel\)\.$"):
        read_csv(path, fs=1000.0, unit=["g", "g"])


def test_a_column_named_time_that_does_not_rise_is_a_channel(tmp_path):
    path = tmp_path / "odd.csv"
    path.write_text("time,acc\n0.5,1\n0.2,2\n0.9,3\n")
    assert read_csv(path, fs=1000.0).channel_names == ("time", "acc")


def test_columns_separated_by_semicolons_are_found(tmp_path):
    # the export of a spreadsheet whose decimal separator is the comma; white space was taken
    # as the separator: "'1.5;2.5' is not a number" at column 1 ('a;b')
    path = tmp_path / "excel.csv"
    path.write_text("a;b\n1.5;2.5\n3;4\n")
    rec = read_csv(path, fs=100.0)
    assert rec.channel_names == ("a", "b")
    np.testing.assert_array_equal(rec.data, [[1.5, 3], [2.5, 4]])
    path.write_text("acc;x\n1\n2\n")  # a ';' in the one name of a column, none in the data
    assert read_csv(path, fs=100.0).channel_names == ("acc;x",)


@pytest.mark.parametrize("text, where", [
    ("a;b\n0,5;1,25\n", r"line 2, column 1 \('a'\): '0,5'"),
    ("0,5;1,25\n0,75;1\n", r"line 1, column 1: '0,5'"),  # no header: numbers are no names
])
def test_numbers_with_a_decimal_comma_between_semicolons_are_named_as_such(tmp_path, text,
                                                                           where):
    path = tmp_path / "excel.csv"
    path.write_text(text)
    with pytest.raises(RecordingError, match=rf"^excel\.csv: non-numeric or ragged CSV data at "
                                             rf"{where} is not a number \(a decimal comma\? "
                                             r"cmtool reads decimal points only\)\.$"):
        read_csv(path, fs=100.0)


def test_a_column_without_a_name_is_named_by_its_number(tmp_path):
    # "Channel name must be a non-empty string, got ''" named no column
    path = tmp_path / "frame.csv"
    path.write_text(",a,b\n" + "".join(f"{i},{i % 3}.5,{-i}.25\n" for i in range(5)))
    with pytest.raises(RecordingError, match=r"^frame\.csv: column 1 of the header line 1 has no "
                                             r"name; its values 0, 1, 2, \.\.\. are a row index, "
                                             r"not samples \(pandas writes one unless"):
        read_csv(path, fs=100.0)
    path.write_text("# exported\n\na,,b\n1,2,3\n")
    with pytest.raises(RecordingError, match=r"^frame\.csv: column 2 of the header line 3 has no "
                                             r"name\.$"):
        read_csv(path, fs=100.0)


def test_names_holding_spaces_split_at_white_space_say_to_give_the_separator(tmp_path):
    # "5 header name(s) for 2 column(s)." did not say why: a tab-separated export whose names
    # hold spaces is split at every blank
    path = tmp_path / "export.txt"
    path.write_text("Time (s)\tAccel X (g)\n" + "".join(f"{i / 1000}\t{i % 7}\n" for i in range(9)))
    with pytest.raises(RecordingError, match=r"^export\.txt: 5 header name\(s\) for 2 column\(s\); "
                                             r"the columns are split at white space, so a name "
                                             r"holding a space is several: give the separator"):
        read_csv(path, fs=1000.0)
    rec = read_csv(path, fs=1000.0, delimiter="\t")
    assert rec.channel_names == ("Accel X (g)",)


def test_the_units_given_are_those_of_the_channels_a_time_column_is_not_one(tmp_path):
    # with the time column left out last, one unit per channel was "1 unit(s) for 2
    # channel(s)"; a sample that is not finite was named by the field left of it
    path = tmp_path / "daq.csv"
    path.write_text("time,acc\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(9)))
    assert read_csv(path, fs=1000.0, unit=["m/s^2"]).channels[0].unit == "m/s^2"
    path.write_text("time,acc,b\n0,1,2\n0.001,nan,3\n0.002,1,2\n")
    with pytest.raises(RecordingError, match=r"^daq\.csv: line 3, column 'acc': 'nan' is read as "
                                             r"nan, not a finite sample\.$"):
        read_csv(path, fs=1000.0)
    path.write_text("time,,b\n0,1,2\n0.001,1,3\n0.002,1,2\n")
    with pytest.raises(RecordingError, match=r"column 2 of the header line 1 has no name\.$"):
        read_csv(path, fs=1000.0)


@pytest.mark.parametrize("name, unit", [("acc [m/s^2]", "m/s^2"), ("acc (m/s²)", "m/s^2"),
                                        ("acc [m/s2]", "m/s^2"), ("v[mm/s]", "mm/s"),
                                        ("x (µm)", "um")])
def test_a_unit_in_a_header_name_that_contradicts_the_unit_given_is_refused(tmp_path, name,
                                                                            unit):
    # read in g (the default), a column in m/s^2 was 9.81 times too large, without a word
    path = tmp_path / "u.csv"
    path.write_text(f"{name},b (G)\n1,2\n3,4\n")
    with pytest.raises(RecordingError, match=rf"^u\.csv: column {re.escape(repr(name))} names "
                                             rf"its unit {re.escape(unit)}, but the unit given "
                                             r"is g \(the default when none is given\)"):
        read_csv(path, fs=100.0)
    rec = read_csv(path, fs=100.0, unit=[unit, "g"])
    assert [c.unit for c in rec.channels] == [unit, "g"]


def test_a_bracket_that_names_no_unit_is_part_of_the_name(tmp_path):
    path = tmp_path / "u.csv"
    path.write_text("acc [front],acc (g)\n1,2\n3,4\n")
    assert read_csv(path, fs=100.0).channel_names == ("acc [front]", "acc (g)")


def test_convert_takes_one_unit_per_csv_channel(tmp_path, capsys):
    from cmtool.cli import main

    path = tmp_path / "u.csv"
    path.write_text("acc (g),vel [mm/s]\n1,2\n3,4\n")
    out = tmp_path / "u.h5"
    assert main(["convert", str(path), "--fs", "100", "-o", str(out)]) == 2
    assert "column 'vel [mm/s]' names its unit mm/s" in capsys.readouterr().err
    assert main(["convert", str(path), "--fs", "100", "--unit", "g, mm/s", "-o", str(out)]) == 0
    assert [c.unit for c in read_recording(out).channels] == ["g", "mm/s"]  # spaces around


def test_excels_sep_line_names_the_separator(tmp_path):
    # 'sep=;' was taken as the header: "column 1 ('sep='): 'a' is not a number"
    path = tmp_path / "excel.csv"
    path.write_text("sep=;\na;b\n1.5;2\n3;4\n")
    rec = read_csv(path, fs=100.0)
    assert rec.channel_names == ("a", "b")
    np.testing.assert_array_equal(rec.data, [[1.5, 3], [2, 4]])
    path.write_text("sep=;\na;b\n1.5;x\n")  # lines are counted as the editor does
    with pytest.raises(RecordingError, match=r"at line 3, column 2 \('b'\): 'x' is not a number"):
        read_csv(path, fs=100.0)
    path.write_text("sep=;\n")
    with pytest.raises(RecordingError, match=r"holds only the line 'sep=;', no samples"):
        read_csv(path, fs=100.0)


def test_zero_padded_counts_are_no_decimal_commas(tmp_path):
    # fixed-width ADC counts '01511,03392' were refused as numbers with a decimal comma
    path = tmp_path / "adc.csv"
    path.write_text("01511,03392\n00020,-0007\n12000,00001\n")
    np.testing.assert_array_equal(read_csv(path, fs=100.0).data,
                                  [[1511, 20, 12000], [3392, -7, 1]])


def test_an_unknown_unit_is_named_before_the_header_is_compared_with_it(tmp_path):
    # "names its unit g, but the unit given is xyz": xyz is no unit at all
    path = tmp_path / "u.csv"
    path.write_text("acc (g),b\n1,2\n3,4\n")
    with pytest.raises(RecordingError, match=r"^u\.csv: unknown unit 'xyz'; known units are "):
        read_csv(path, fs=100.0, unit="xyz")
    with pytest.raises(RecordingError, match=r"^u\.csv: unknown unit ''"):
        read_csv(path, fs=100.0, unit=["g", ""])


def test_the_format_doc_names_every_time_unit_a_time_column_is_read_in():
    # docs/recording-format.md said "in seconds or milliseconds as its name says" once
    # time_us was read too
    from pathlib import Path

    from cmtool.io._csv import _TIME_UNITS

    doc = " ".join((Path(__file__).parents[2] / "docs" / "recording-format.md")
                   .read_text(encoding="utf-8").split())
    named = re.search(r"it is left out, with a warning, in ([^.]*?) as its name says", doc)
    assert named is not None
    words = {1.0: "seconds", 1e-3: "milliseconds", 1e-6: "microseconds"}
    for scale in {1.0} | {s for s, _ in _TIME_UNITS.values()}:
        assert words[scale] in named.group(1), named.group(1)


@pytest.mark.parametrize("text, names, data", [
    ("acc,\n0.1,\n0.2,\n0.3,\n", ("acc",), [[0.1, 0.2, 0.3]]),
    ("0.1,\n0.2,\n0.3,\n", ("ch0",), [[0.1, 0.2, 0.3]]),  # '0.1,' was taken as a header
    ("a,b,\n0.1,1,\n0.2,2,\n", ("a", "b"), [[0.1, 0.2], [1.0, 2.0]]),
    ("a,b\n0.1,1,\n0.2,2,\n", ("a", "b"), [[0.1, 0.2], [1.0, 2.0]]),
    ("a;b;\n0,1;1;\n0,2;2;\n", ("a", "b"), None),  # decimal commas: refused as before
], ids=["header", "no-header", "two", "data-only", "semicolon"])
def test_an_empty_last_field_on_every_line_is_left_out(tmp_path, text, names, data):
    # an export that ends each line with the separator was refused ("'' is not a number")
    path = tmp_path / "export.csv"
    path.write_text(text)
    if data is None:
        with pytest.raises(RecordingError, match="decimal comma"):
            read_csv(path, fs=1000.0)
        return
    rec = read_csv(path, fs=1000.0)
    assert rec.channel_names == names
    np.testing.assert_array_equal(rec.data, data)


def test_an_empty_last_field_does_not_hide_a_bad_number_further_on(tmp_path):
    path = tmp_path / "export.csv"
    path.write_text("a,b,\n0.1,1,\n0.2,x,\n0.3,3,\n")
    with pytest.raises(RecordingError, match=r"at line 3, column 2 \('b'\): 'x' is not a number"):
        read_csv(path, fs=1000.0)
    path.write_text("1,5,\n2,05,\n")  # two integer columns: the decimal-comma check sees two
    with pytest.raises(RecordingError, match=r"line 2 \('2,05,'\) reads as the two columns"):
        read_csv(path, fs=1000.0)
    path.write_text("a,b,\n0.1,1,2\n0.2,2,\n")  # not empty on every line: a third column
    with pytest.raises(RecordingError, match=r"at line 3, column 3 \(''\): '' is not a number"):
        read_csv(path, fs=1000.0)


def test_read_csv_refuses_the_quote_character_as_delimiter(tmp_path):
    # numpy.loadtxt raised "The values for control characters 'quotechar' and 'delimiter'
    # are incompatible", a TypeError
    path = tmp_path / "x.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(InvalidParameterError, match="one character other than '#', '\"'"):
        read_csv(path, fs=10.0, delimiter='"')


def test_a_csv_header_naming_a_column_twice_is_refused_naming_the_columns(tmp_path):
    # "Channel names must be unique, got ['a', 'a']" named neither the columns nor the line
    path = tmp_path / "x.csv"
    path.write_text("# exported\nt,a,b,a\n0,1,2,3\n0.1,3,4,5\n")
    with pytest.raises(RecordingError, match=r"^x\.csv: columns 2 and 4 of the header line 2 "
                                             r"are both named 'a'; each channel needs a name "
                                             r"of its own\.$"):
        read_csv(path, fs=10.0)
