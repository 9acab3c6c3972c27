import os
import re
import subprocess
import sys
from datetime import UTC, datetime

import h5py
import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, RecordingError, get_bearing
from cmtool.io import open_recording, read_recording, write_recording

from badfiles import BAD_FILES, write_valid_h5


@pytest.fixture
def recording(rng):
    return Recording(
        data=rng.normal(size=(2, 5000)).astype(np.float32), fs=25600.0,
        channels=[Channel(name="casing_x", unit="m/s^2", location="pedestal"),
                  Channel(name="casing_y", unit="m/s^2")],
        start_time=datetime(2026, 12, 1, 8, 30, tzinfo=UTC),
        bearing=get_bearing("nu1004"),
        condition=OperatingCondition.from_rpm(1000, -625, radial_load=300),
        truth={"fault": "inner_race", "defect_width_mm": 0.5, "seed": 7},
        metadata={"rig": "birotor", "gain": 2.5},
        processing=("simulated",),
    )


def test_round_trip_is_exact(recording, tmp_path):
    path = write_recording(recording, tmp_path / "r.h5")
    back = read_recording(path)
    assert back.data.dtype == np.float32
    np.testing.assert_array_equal(back.data, recording.data)
    for name in ("fs", "channels", "start_time", "bearing", "processing"):
        assert getattr(back, name) == getattr(recording, name), name
    assert back.condition.inner_race_hz == pytest.approx(recording.condition.inner_race_hz,
                                                         rel=1e-15)
    assert back.condition.outer_race_hz == pytest.approx(recording.condition.outer_race_hz,
                                                         rel=1e-15)
    assert dict(back.truth) == dict(recording.truth)
    assert dict(back.metadata) == dict(recording.metadata)


def test_lazy_channel_selection_reads_one_row(recording, tmp_path):
    path = write_recording(recording, tmp_path / "r.h5")
    with open_recording(path) as f:
        assert f.n_samples == 5000
        assert f.channel_names == ("casing_x", "casing_y")
        part = f.read("casing_y", start=100, stop=200)
        view = f.channel_view("casing_y")
        np.testing.assert_array_equal(view[100:200], recording.data[1, 100:200])
        assert len(view) == 5000
    assert part.channel_names == ("casing_y",)
    np.testing.assert_array_equal(part.data[0], recording.data[1, 100:200])
    with h5py.File(path) as f:
        assert f["data"].chunks[0] == 1  # one row per chunk: a channel reads alone


def test_refuses_overwrite_and_keeps_old_file(recording, tmp_path):
    path = write_recording(recording, tmp_path / "r.h5")
    before = path.read_bytes()
    with pytest.raises(ValueError, match="refusing to overwrite"):
        write_recording(recording, path)
    assert path.read_bytes() == before
    write_recording(recording.select("casing_x"), path, overwrite=True)
    assert read_recording(path).n_channels == 1
    assert [p.name for p in tmp_path.iterdir()] == ["r.h5"]  # no temp file left


def test_any_h5py_program_can_write_it(tmp_path):
    path = tmp_path / "ext.h5"
    with h5py.File(path, "w") as f:
        f.attrs["cmtool_schema"] = 1
        f.attrs["fs"] = 12000.0
        d = f.create_dataset("data", data=np.ones((1, 64)))
        d.attrs["channels"] = ["DE"]
        d.attrs["units"] = ["g"]
        f.create_group("operating_condition").attrs["inner_race_rpm"] = 1797
        f.create_group("bearing").attrs["designation"] = "skf-6205"
    rec = read_recording(path)
    assert rec.bearing == get_bearing("skf-6205")
    assert rec.condition.outer_race_hz == 0.0


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_files_named_clearly(case, tmp_path):
    changes, match = BAD_FILES[case]
    path = write_valid_h5(tmp_path / "bad.h5", **changes)
    with pytest.raises(RecordingError, match=match):
        read_recording(path)


def test_missing_not_hdf5_and_truncated(recording, tmp_path):
    with pytest.raises(RecordingError, match="No such file"):
        read_recording(tmp_path / "nope.h5")
    text = tmp_path / "notes.h5"
    text.write_text("hello")
    with pytest.raises(RecordingError, match="not an HDF5 file"):
        read_recording(text)
    good = write_recording(recording, tmp_path / "good.h5", compression=None)
    cut = tmp_path / "cut.h5"
    cut.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(RecordingError, match="truncated or corrupt"):
        read_recording(cut)


def test_not_a_cmtool_file(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["x"] = 1
    with pytest.raises(RecordingError, match="not a cmtool recording"):
        read_recording(path)


def test_written_file_has_the_usual_permissions(recording, tmp_path):
    import os

    umask = os.umask(0)
    os.umask(umask)
    path = write_recording(recording, tmp_path / "r.h5")
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


@pytest.mark.parametrize("text", ["2016-12-31T23:59:60Z", "2016-12-31T23:59:60.25+00:00",
                                  "20161231T235960Z"])
def test_a_leap_second_start_time_is_refused_as_such(tmp_path, text):
    # it was "'start_time' is not ISO 8601", but 23:59:60 is valid ISO 8601 and UTC
    path = write_valid_h5(tmp_path / "leap.h5")
    with h5py.File(path, "a") as f:
        f.attrs["start_time"] = text
    message = (f"leap.h5: 'start_time' {text!r} is a leap second (second 60), and leap seconds "
               "are not supported (a time in cmtool, as in POSIX, has none); give the second "
               "before or after.")
    for read in (read_recording, open_recording):
        with pytest.raises(RecordingError) as caught:
            read(path)
        assert str(caught.value) == message


@pytest.mark.parametrize(("text", "side"), [("0001-01-01T00:00:00+05:00", "before 0001-01-01"),
                                            ("9999-12-31T23:00:00-05:00", "after 9999-12-31")])
def test_a_start_time_outside_the_utc_calendar_is_refused(tmp_path, text, side):
    # it was read, and trend --plot and report died with matplotlib's OverflowError
    path = write_valid_h5(tmp_path / "t.h5")
    with h5py.File(path, "a") as f:
        f.attrs["start_time"] = text
    message = (f"t.h5: 'start_time' {text!r} lies {side} in UTC, outside the years 1 to 9999 "
               "a time in cmtool can take.")
    for read in (read_recording, open_recording):
        with pytest.raises(RecordingError) as caught:
            read(path)
        assert str(caught.value) == message


@pytest.mark.parametrize("text", ["9999-12-31T23:59:59+00:00", "9999-12-31T23:59:59",
                                  "9999-12-31T18:59:59-05:00"])
def test_a_window_starting_after_year_9999_is_refused(tmp_path, text):
    # start_time + start / fs overflowed: a bare OverflowError from datetime
    path = write_valid_h5(tmp_path / "t.h5", fs=10.0)
    with h5py.File(path, "a") as f:
        f.attrs["start_time"] = text
    with open_recording(path) as f:
        assert f.read(start=0, stop=10).start_time == datetime.fromisoformat(text)
        with pytest.raises(RecordingError, match=r"^t\.h5: the window from sample 50 would start "
                                                 r"5 s after 'start_time' .*, past 9999-12-31"):
            f.read(start=50)


@pytest.mark.parametrize("dtype", [">f8", ">f4"])
def test_big_endian_data_is_read_in_native_byte_order(tmp_path, dtype):
    # it was refused: "'/data' must be float32 or float64, not >f8"
    data = np.arange(200.0).reshape(2, 100).astype(dtype)
    path = write_valid_h5(tmp_path / "be.h5", data=data)
    native = np.dtype(dtype).newbyteorder("=")
    with open_recording(path) as f:
        for rec in (f.read(), f.read(["b"]), f.read(start=10, stop=20)):
            assert rec.data.dtype == native and rec.data.dtype.isnative
        np.testing.assert_array_equal(f.read().data, data)
        np.testing.assert_array_equal(f.read(["b", "a"]).data, data[::-1])
        view = f.channel_view("b")
        assert view.dtype == native
        np.testing.assert_array_equal(view[5:9], data[1, 5:9])
        f.check_samples()
    out = write_recording(read_recording(path), tmp_path / "out.h5")
    with h5py.File(out) as f:
        assert f["data"].dtype == native


def _relink_data(path, make):
    """Replace '/data' of the file ``path`` by ``make(f, attrs)`` (its attributes kept)."""
    with h5py.File(path, "a") as f:
        attrs = dict(f["data"].attrs)
        del f["data"]
        make(f)
        if isinstance(f.get("data"), h5py.Dataset):
            f["data"].attrs.update(attrs)
    return path


def _virtual(file_name, dset_name):
    def make(f):
        layout = h5py.VirtualLayout(shape=(2, 100), dtype="f8")
        layout[:] = h5py.VirtualSource(file_name, dset_name, shape=(2, 100))
        f.create_virtual_dataset("data", layout, fillvalue=0.0)
    return make


@pytest.mark.parametrize(("make", "problem"), [
    # h5py's KeyError read "a truncated or corrupt HDF5 file (KeyError: ... can't open file)"
    (lambda f: f.__setitem__("data", h5py.ExternalLink("gone.h5", "/data")),
     "is an external link to '/data' in 'gone.h5', a file that does not exist"),
    (lambda f: f.__setitem__("data", h5py.SoftLink("/nowhere")),
     "is a soft link to '/nowhere', which does not exist in the file"),
    # HDF5 read the missing source as the fill value: zeros, diagnosed without a word
    (_virtual("gone.h5", "data"), "is a virtual dataset whose source file 'gone.h5' does not "
                                  "exist (HDF5 would read its part as the fill value)"),
    (_virtual("other.h5", "nothing"), "is a virtual dataset whose source 'nothing' is not in "
                                      "'other.h5'"),
    (_virtual(".", "nothing"), "is a virtual dataset whose source 'nothing' does not exist in "
                               "the file"),
])
def test_data_stored_in_a_missing_file_is_named(tmp_path, make, problem):
    write_valid_h5(tmp_path / "other.h5")
    path = _relink_data(write_valid_h5(tmp_path / "x.h5"), make)
    for read in (read_recording, open_recording):
        with pytest.raises(RecordingError) as caught:
            read(path)
        assert str(caught.value) == f"x.h5: '/data' {problem}."


def test_data_stored_in_another_file_that_is_there_is_read(tmp_path):
    data = np.arange(200.0).reshape(2, 100)
    write_valid_h5(tmp_path / "other.h5", data=data)
    for make in (lambda f: f.__setitem__("data", h5py.ExternalLink("other.h5", "/data")),
                 _virtual("other.h5", "data")):
        path = _relink_data(write_valid_h5(tmp_path / "x.h5"), make)
        np.testing.assert_array_equal(read_recording(path).data, data)

    def same_file(f):
        f["stored"] = data
        layout = h5py.VirtualLayout(shape=(2, 100), dtype="f8")
        layout[:] = h5py.VirtualSource(f["stored"])
        f.create_virtual_dataset("data", layout)

    path = _relink_data(write_valid_h5(tmp_path / "x.h5"), same_file)
    with h5py.File(path) as f:
        assert f["data"].virtual_sources()[0].file_name == "."
    np.testing.assert_array_equal(read_recording(path).data, data)


def test_samples_kept_in_an_external_raw_file_are_read_only_when_it_holds_them(tmp_path):
    # HDF5 read a raw file that is too short as zeros, and a missing one named no file
    data = np.arange(200.0).reshape(2, 100)
    raw = tmp_path / "raw.bin"

    def external(f):
        f.create_dataset("data", shape=(2, 100), dtype="f8",
                         external=[(str(raw), 0, h5py.h5f.UNLIMITED)])

    path = _relink_data(write_valid_h5(tmp_path / "x.h5"), external)
    raw.write_bytes(data.tobytes())
    np.testing.assert_array_equal(read_recording(path).data, data)
    raw.write_bytes(data.tobytes()[:100])
    with pytest.raises(RecordingError, match=r"^x\.h5: '/data' keeps its samples in the "
                       r"external file '.*raw\.bin', which holds 100 of the 1600 bytes it "
                       r"should \(HDF5 would read the rest as zeros\)\.$"):
        read_recording(path)
    raw.unlink()
    with pytest.raises(RecordingError, match=r"^x\.h5: '/data' keeps its samples in the "
                       r"external file '.*raw\.bin', which does not exist\.$"):
        open_recording(path)


def test_a_relative_external_raw_file_is_looked_for_where_hdf5_reads_it(tmp_path,
                                                                         monkeypatch):
    # HDF5 reads a relative raw file name in the working directory, not beside the file:
    # found beside it, it would read it as no file there
    data = np.arange(200.0).reshape(2, 100)
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "raw.bin").write_bytes(data.tobytes())

    def external(f):
        f.create_dataset("data", shape=(2, 100), dtype="f8",
                         external=[("raw.bin", 0, h5py.h5f.UNLIMITED)])

    path = _relink_data(write_valid_h5(tmp_path / "d" / "x.h5"), external)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(RecordingError, match=r"external file 'raw\.bin', which does not exist "
                                             r"in '.*' \(where HDF5 looks for it\)"):
        open_recording(path)
    monkeypatch.chdir(tmp_path / "d")
    np.testing.assert_array_equal(read_recording(path).data, data)
    # a short file in the working directory is the one read, whatever lies beside the file
    monkeypatch.chdir(tmp_path)
    (tmp_path / "raw.bin").write_bytes(data.tobytes()[:8])
    with pytest.raises(RecordingError, match="which holds 8 of the 1600 bytes"):
        read_recording(path)
    # HDF5 takes its prefix from the environment when it starts: a new process
    code = (f"from cmtool.io import read_recording; import numpy as np; "
            f"print(np.ptp(read_recording({str(path)!r}).data))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "HDF5_EXTFILE_PREFIX": "${ORIGIN}"}, check=True)
    assert out.stdout.strip() == "199.0"


def test_a_second_60_that_is_no_time_is_not_iso_8601(tmp_path):
    path = write_valid_h5(tmp_path / "t.h5")
    with h5py.File(path, "a") as f:
        f.attrs["start_time"] = "2016-12-31T23:61:60Z"
    with pytest.raises(RecordingError, match=r"^t\.h5: 'start_time' is not ISO 8601: "):
        read_recording(path)


def _head(dtype=np.float32):
    return Recording(data=np.zeros((2, 1), dtype=dtype), fs=100.0,
                     channels=[Channel(name="a", unit="g"), Channel(name="b", unit="g")])


@pytest.mark.parametrize(("bad", "dtype", "reason"), [
    (np.nan, np.float32, "is nan; a recording holds finite samples only"),
    (-np.inf, np.float64, "is -inf; a recording holds finite samples only"),
    (1e300, np.float32, r"is 1e\+300, beyond the largest float32 \(3\.40282e\+38\), the dtype "
                        r"of the template's data; give the template float64 data"),
    (1e308, np.float64, r": 1e\+308 g is beyond the largest float64 in m/s\^2; give the "
                        r"samples in a unit they fit"),
])
def test_a_streamed_block_a_recording_refuses_is_refused_and_no_file_is_left(
        tmp_path, bad, dtype, reason):
    # the block was written (1e300 as inf in float32), and the file published: read_recording
    # and diagnose refused it afterwards
    from cmtool.io import stream_recording

    path = tmp_path / "s.h5"
    block = np.ones((2, 50))
    block[1, 7] = bad
    with pytest.raises(RecordingError) as info:
        with stream_recording(path, _head(dtype), 100) as out:
            out.write(np.ones((2, 50)))
            out.write(block)
    assert re.fullmatch(rf"Block 1 \(from 0\) written to '{re.escape(str(path))}': channel 'b', "
                        rf"sample 57 \(from 0\) ?{reason}; the file is not kept\.",
                        str(info.value)), str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_a_refused_block_keeps_the_file_out_even_if_caught_and_an_old_file_stays(tmp_path):
    from cmtool.io import stream_recording

    path = write_recording(_head(np.float64), tmp_path / "s.h5")
    before = path.read_bytes()
    with pytest.raises(RecordingError, match=r"^Block 0 \(from 0\) written to .*sample 3 "
                                             r"\(from 0\) is nan; .*the file is not kept\.$"):
        with stream_recording(path, _head(), 10, overwrite=True) as out:
            block = np.zeros((2, 10))
            block[0, 3] = np.nan
            with pytest.raises(RecordingError, match="is nan"):
                out.write(block)
            with pytest.raises(RecordingError, match="the stream takes no more blocks"):
                out.write(np.zeros((2, 10)))  # would complete the file
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["s.h5"]


def test_reading_nan_samples_names_the_file(tmp_path):
    path = tmp_path / "n.h5"
    write_valid_h5(path, data=np.array([[0.0, np.nan, 1.0]]), channels=["a"], units=["g"])
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == "n.h5: Recording data holds NaN or Inf samples."


@pytest.mark.parametrize("fs", [1e308, 2e9])
def test_a_file_of_a_sample_rate_above_the_limit_is_refused_with_its_name(tmp_path, fs):
    # the lazy reader (inspect) showed 1e+308 Hz; a Recording now refuses such a rate itself
    path = write_valid_h5(tmp_path / "fast.h5", fs=fs)
    message = (rf"^fast\.h5: The sample rate fs = {re.escape(f'{fs:g}')} Hz is too high: "
               r"cmtool takes at most 1e\+09 Hz")
    with pytest.raises(RecordingError, match=message):
        read_recording(path)
    with pytest.raises(RecordingError, match=message):
        open_recording(path)
    assert read_recording(write_valid_h5(tmp_path / "ok.h5", fs=1e9)).fs == 1e9
