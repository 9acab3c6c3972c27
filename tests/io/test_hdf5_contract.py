"""The HDF5 format v1, pinned where mutation testing found it loose (issue 14 item 6).

Every refusal with its whole message, the layout a write produces (chunks,
gzip, shuffle), the defaults a reader fills in, and the boundaries of the
checks.
"""

import logging
from datetime import UTC, datetime

import h5py
import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, RecordingError, get_bearing
from cmtool.exceptions import InvalidParameterError
from cmtool.io import open_recording, read_recording, write_recording

from badfiles import write_valid_h5


def _edit(path, fn):
    with h5py.File(path, "a") as f:
        fn(f)
    return path


@pytest.mark.parametrize("change, message", [
    (lambda f: f.attrs.__delitem__("cmtool_schema"),
     "x.h5: not a cmtool recording (no 'cmtool_schema' root attribute; see "
     "docs/recording-format.md)."),
    (lambda f: f.attrs.__setitem__("cmtool_schema", 2),
     "x.h5: unsupported cmtool_schema 2; this version reads schema 1."),
    (lambda f: f.attrs.__delitem__("fs"), "x.h5: missing root attribute 'fs' (sample rate, Hz)."),
    (lambda f: f.attrs.__setitem__("fs", 0.0), "x.h5: 'fs' must be positive, got 0.0."),
    (lambda f: f.attrs.__setitem__("fs", "fast"),
     "x.h5: root attribute 'fs' is not a number: 'fast'."),
    (lambda f: f.attrs.__setitem__("fs", np.inf), "x.h5: root attribute 'fs' is not finite: inf."),
    (lambda f: f.__delitem__("data"), "x.h5: missing dataset '/data'."),
    (lambda f: f["data"].attrs.__delitem__("units"), "x.h5: '/data' lacks the 'units' attribute."),
    (lambda f: f["data"].attrs.__setitem__("locations", ["a"]),
     "x.h5: '/data' has 2 channel(s) but 1 locations."),
    (lambda f: f.attrs.__setitem__("start_time", "noon"),
     "x.h5: 'start_time' is not ISO 8601: 'noon'."),
    (lambda f: f["operating_condition"].attrs.__delitem__("inner_race_rpm"),
     "x.h5: /operating_condition lacks 'inner_race_rpm'."),
    (lambda f: f["operating_condition"].attrs.__setitem__("radial_load_n", "heavy"),
     "x.h5: /operating_condition attribute 'radial_load_n' is not a number: 'heavy'."),
    (lambda f: f["operating_condition"].attrs.__setitem__("outer_race_rpm", np.nan),
     "x.h5: /operating_condition attribute 'outer_race_rpm' is not finite: nan."),
    # bad content of an attribute is named, not reported as a corrupt file
    (lambda f: f.attrs.__setitem__("fs", True), "x.h5: root attribute 'fs' is a boolean (True), "
                                                "not a number."),
    (lambda f: f.attrs.__setitem__("fs", "51200"),
     "x.h5: root attribute 'fs' is text ('51200'), not a number; store it as a number."),
    (lambda f: f["operating_condition"].attrs.__setitem__("inner_race_rpm", "1000"),
     "x.h5: /operating_condition attribute 'inner_race_rpm' is text ('1000'), not a number; "
     "store it as a number."),
    (lambda f: f.attrs.__setitem__("fs", np.bytes_(b"\xff\xfe")),
     "x.h5: root attribute 'fs' is not valid UTF-8 text."),
    (lambda f: f.attrs.__setitem__("start_time", np.bytes_(b"\xff2026")),
     "x.h5: root attribute 'start_time' is not valid UTF-8 text."),
    (lambda f: f.attrs.create("start_time", b"\xff2026", dtype=h5py.string_dtype()),
     "x.h5: root attribute 'start_time' is not valid UTF-8 text."),  # h5py gives surrogates
    (lambda f: f["data"].attrs.__setitem__("channels", np.array([b"\xff", b"b"])),
     "x.h5: '/data' attribute 'channels' is not valid UTF-8 text."),
    (lambda f: f["data"].attrs.__setitem__("channels", np.array([1, 2])),
     "x.h5: '/data' attribute 'channels' must hold strings, got 1."),
    (lambda f: f["data"].attrs.__setitem__("units", np.array([["g", "g"]], dtype=object)),
     "x.h5: '/data' attribute 'units' must be a string or a 1-D array of strings, got shape "
     "(1, 2)."),
    (lambda f: f["data"].attrs.__setitem__("antialias_hz", np.array([[1.0, 1.0]])),
     "x.h5: '/data' attribute 'antialias_hz' must be a 1-D array (one number per channel), got "
     "shape (1, 2)."),
    (lambda f: f["data"].attrs.__setitem__("sensitivities", np.array([True, True])),
     "x.h5: '/data' attribute 'sensitivities' must hold numbers."),
    (lambda f: f.attrs.__setitem__("processing", 5),
     "x.h5: root attribute 'processing' must hold strings, got 5."),
    (lambda f: f["bearing"].attrs.__setitem__("designation", np.bytes_(b"\xff")),
     "x.h5: /bearing attribute 'designation' is not valid UTF-8 text."),
    (lambda f: f["bearing"].attrs.update({"n_elements": 9, "element_diameter_m": "0.005",
                                          "pitch_diameter_m": 0.03}),
     "x.h5: /bearing: Invalid value for the 'element_diameter_m' parameter. Allowed values are "
     "numbers, not text, but got '0.005' instead."),
    (lambda f: f.create_group("metadata").attrs.__setitem__("note", np.bytes_(b"\xff")),
     "x.h5: /metadata attribute 'note' is not valid UTF-8 text."),
])
def test_refusals_say_exactly_what_is_wrong(tmp_path, change, message):
    path = _edit(write_valid_h5(tmp_path / "x.h5"), change)
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == message


@pytest.mark.parametrize("data, message", [
    (np.zeros((0, 5)), "x.h5: '/data' is empty (shape (0, 5))."),
    (np.zeros((2, 0)), "x.h5: '/data' is empty (shape (2, 0))."),
    (np.zeros(5), "x.h5: '/data' must have shape (n_channels, n_samples), got shape (5,)."),
    (np.zeros((2, 3), dtype=np.int16), "x.h5: '/data' must be float32 or float64, not int16."),
])
def test_data_refusals(tmp_path, data, message):
    n = data.shape[0] if data.ndim == 2 else 1
    path = write_valid_h5(tmp_path / "x.h5", data=data, channels=[f"c{i}" for i in range(n)],
                          units=["g"] * n)
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == message


def test_boundaries_that_are_valid(tmp_path):
    one = read_recording(write_valid_h5(tmp_path / "one.h5", data=np.ones((1, 1)),
                                        channels=["a"], units=["g"]))
    assert one.n_samples == 1
    assert read_recording(write_valid_h5(tmp_path / "slow.h5", fs=0.5)).fs == 0.5
    path = write_valid_h5(tmp_path / "three.h5", channels=["a", "b", "c"],
                          data=np.zeros((3, 10)), units=["g"] * 3)
    with h5py.File(path, "a") as f:
        f["data"].attrs["channels"] = ["a", "b", "a"]
    with pytest.raises(RecordingError, match=r"^three\.h5: channel name 'a' appears more than "
                                             r"once in '/data' \(channels \['a', 'b', 'a'\]\)\."):
        open_recording(path)
    with open_recording(write_valid_h5(tmp_path / "r.h5")) as f:
        assert f.read(start=2, stop=3).n_samples == 1
        with pytest.raises(RecordingError, match=r"^r\.h5: empty sample range 3:3\.$"):
            f.read(start=3, stop=3)


def test_readers_fill_in_the_documented_defaults(tmp_path):
    path = _edit(write_valid_h5(tmp_path / "x.h5"), lambda f: (
        f["operating_condition"].attrs.__delitem__("outer_race_rpm")))
    rec = read_recording(path)
    assert rec.condition.outer_race_rpm == 0.0 and rec.condition.radial_load == 0.0
    assert rec.start_time is None and rec.processing == () and dict(rec.metadata) == {}
    assert [c.location for c in rec.channels] == [None, None]


def test_byte_strings_are_decoded(tmp_path):
    path = write_valid_h5(tmp_path / "x.h5", channels=np.array([b"left", b"right"]),
                          units=np.array([b"g", b"m/s^2"]))
    rec = read_recording(path)
    assert rec.channel_names == ("left", "right")
    assert [c.unit for c in rec.channels] == ["g", "m/s^2"]


@pytest.fixture
def recording():
    return Recording(
        data=np.arange(3 * 70_000, dtype=np.float64).reshape(3, 70_000) % 97, fs=1e3,
        channels=[Channel(name=n, unit="g", location="bearing house" if n == "y" else None)
                  for n in "xyz"],
        bearing=get_bearing("skf-6205"),
        condition=OperatingCondition.from_rpm(1797.0, -3.5, radial_load=12.5),
        truth={"fault": "outer_race", "widths": [0.1, 0.2]},
        metadata={"source": "test", "tags": ["a", "b"], "count": 3},
        processing=("made", "tested"))


def test_the_written_layout(recording, tmp_path):
    path = write_recording(recording, tmp_path / "w.h5")
    with h5py.File(path, "r") as f:
        ds = f["data"]
        assert ds.chunks == (1, 65536) and ds.compression == "gzip" and ds.shuffle
        assert list(ds.attrs["locations"].astype(str)) == ["", "bearing house", ""]
        assert f["operating_condition"].attrs["radial_load_n"] == 12.5
        assert f["bearing"].attrs["designation"] == "skf-6205"
        assert list(f["metadata"].attrs["tags"].astype(str)) == ["a", "b"]
        assert f["metadata"].attrs["count"] == 3
    plain = write_recording(recording, tmp_path / "p.h5", compression=None)
    with h5py.File(plain, "r") as f:
        assert f["data"].compression is None and not f["data"].shuffle
    back = read_recording(path)
    np.testing.assert_array_equal(back.data, recording.data)
    assert not back.data.flags.writeable
    assert back.condition == recording.condition and back.bearing == recording.bearing
    assert dict(back.truth) == {"fault": "outer_race", "widths": [0.1, 0.2]}
    assert back.processing == ("made", "tested")


def test_channel_views(recording, tmp_path):
    path = write_recording(recording, tmp_path / "w.h5")
    with open_recording(path) as f:
        view = f.channel_view("y")
        assert (view.ndim, view.shape, len(view)) == (1, (70_000,), 70_000)
        assert view.dtype == np.float64
        part = view[10:13]
        assert part.dtype == np.float64 and list(part) == list(recording.data[1, 10:13])
        with pytest.raises(TypeError, match=r"^a channel view takes only slices$"):
            view[3]
        sub = f.read(["z", "x"], start=5, stop=8)
        assert sub.channel_names == ("z", "x") and not sub.data.flags.writeable
        np.testing.assert_array_equal(sub.data, recording.data[[2, 0], 5:8])



@pytest.mark.parametrize("kwargs, shown", [
    ({"start": -10}, "-10"), ({"stop": -10}, "-10"), ({"start": 5.7}, "5.7"),
    ({"start": "5"}, "'5'"), ({"start": float("nan")}, "nan"), ({"start": float("inf")}, "inf"),
    ({"start": None}, "None"), ({"start": True}, "True"), ({"stop": 2.5}, "2.5"),
])
def test_a_window_bound_that_is_not_an_integer_from_0_is_refused(tmp_path, kwargs, shown):
    # -10 must not read the whole file, 5.7 must not become 5, NaN must not be a raw ValueError
    name = next(iter(kwargs))
    with open_recording(write_valid_h5(tmp_path / "r.h5")) as f:
        with pytest.raises(InvalidParameterError) as info:
            f.read(**kwargs)
    assert str(info.value) == (f"Invalid value for the {name!r} parameter. Allowed values are "
                               f"integers >= 0, but got {shown} instead.")


def test_window_refusals_and_its_start_time(tmp_path):
    rec = Recording(data=np.arange(200.0).reshape(2, 100), fs=1000.0,
                    channels=[Channel(name="a", unit="g"), Channel(name="b", unit="g")],
                    start_time=datetime(2026, 1, 1, tzinfo=UTC))
    path = write_recording(rec, tmp_path / "r.h5")
    with open_recording(path) as f:
        with pytest.raises(RecordingError, match=r"^r\.h5: empty sample range 8:3\.$"):
            f.read(start=8, stop=3)
        with pytest.raises(RecordingError, match=r"^r\.h5: start \(100\) lies beyond the last "
                                                 r"sample \(100 samples per channel\)\.$"):
            f.read(start=100)
        with pytest.raises(InvalidParameterError, match=r"^r\.h5: no channel selected"):
            f.read([])
        with pytest.raises(InvalidParameterError, match=r"^r\.h5: channels must be a name, an "
                                                        r"index or a sequence of them, got slice"):
            f.read(slice(0, 1))
        part = f.read(start=25, stop=30.0)  # an integral float is an integer
        assert part.start_time == datetime(2026, 1, 1, 0, 0, 0, 25_000, tzinfo=UTC)
        assert part.data[0].tolist() == [25.0, 26.0, 27.0, 28.0, 29.0]
        assert f.read(stop=500).n_samples == 100  # a stop past the end ends at the end
        assert f.read().start_time == rec.start_time
        with pytest.raises(InvalidParameterError, match=r"^r\.h5: a channel view reads forward "
                                                        r"only: the slice step must be an "
                                                        r"integer >= 1, got -1"):
            f.channel_view("a")[::-1]
        view = f.channel_view("a")
        assert view[::50].tolist() == [0.0, 50.0]
        assert view[np.int64(2):5].tolist() == [2.0, 3.0, 4.0]
        # h5py's TypeError was reported as "cannot read '/data' (truncated or corrupt file?)"
        for key, what in ((slice(2.0, 5), "start is 2.0"), (slice(2, "5"), "stop is '5'"),
                          (slice(True, 5), "start is True")):
            with pytest.raises(InvalidParameterError) as info:
                view[key]
            assert str(info.value) == ("r.h5: a channel view takes integer slice bounds or "
                                       f"None, but the {what}.")


def test_a_closed_file_is_said_to_be_closed(tmp_path):
    from cmtool.diagnose import diagnose

    f = open_recording(write_valid_h5(tmp_path / "r.h5", data=np.ones((2, 100))))
    view = f.channel_view("a")
    f.close()
    message = r"^r\.h5: the recording file is closed; open it again with open_recording\(\)\.$"
    for call in (f.read, f.check_samples, lambda: f.channel_view("a"), lambda: view[:5],
                 lambda: diagnose(f)):
        with pytest.raises(RecordingError, match=message):
            call()

def test_write_refusals_and_log(recording, tmp_path, caplog):
    with pytest.raises(TypeError, match=r"^recording must be a Recording, got dict$"):
        write_recording({}, tmp_path / "a.h5")
    with pytest.raises(RecordingError, match=r"^metadata value 'thing' is a dict \(nested "
                                             r"mappings are not stored: store it as JSON "
                                             r"text\); a recording file stores numbers, "
                                             r"booleans, text and \(nested\) lists of one of "
                                             r"them\.$"):  # refused before any file is made
        Recording(data=np.ones((1, 4)), fs=1.0, channels=[Channel(name="a", unit="g")],
                  metadata={"thing": {"nested": 1}})
    with caplog.at_level(logging.INFO, logger="cmtool"):
        write_recording(recording, tmp_path / "c.h5")
    assert f"wrote {tmp_path / 'c.h5'} (3 ch x 70000 samples)" in caplog.text


@pytest.mark.parametrize(("value", "words"), [
    ("\udc80", "is not valid Unicode text"), ([1, "a"], "mixes text and numbers"),
    (2**70, "is an integer of 71 bits")])
def test_a_metadata_value_hdf5_cannot_hold_is_refused_by_its_key(value, words):
    # h5py raised its own UnicodeEncodeError or TypeError from write_recording; now the
    # Recording refuses it, before a (streamed) write begins
    with pytest.raises(RecordingError, match=rf"^metadata value 'k' {words}"):
        Recording(data=np.ones((1, 4)), fs=1.0, channels=[Channel(name="a", unit="g")],
                  metadata={"k": value})


def test_the_most_channels_a_file_holds_are_written_and_one_more_refused(tmp_path):
    # each channel attribute is at most 64 KiB: HDF5 said "object header message is too large"
    def rec(n):
        return Recording(data=np.zeros((n, 2)), fs=1.0, channels=[
            Channel(name=f"c{i}", unit="g", location="x", axis="x", sensitivity=1.0)
            for i in range(n)])

    assert read_recording(write_recording(rec(4000), tmp_path / "a.h5")).n_channels == 4000
    with pytest.raises(RecordingError, match=r"^The recording has 4001 channels; a cmtool HDF5 "
                                             r"file holds at most 4000 \(a table"):
        write_recording(rec(4001), tmp_path / "b.h5")
    assert not (tmp_path / "b.h5").exists()


@pytest.fixture
def float32_file(tmp_path):
    return write_valid_h5(tmp_path / "f32.h5", data=np.arange(20, dtype=np.float32)
                          .reshape(2, 10))


def test_float32_files_keep_their_type_and_views_give_float64(float32_file):
    with open_recording(float32_file) as f:
        assert f.read(["b"]).data.dtype == np.float32  # one row at a time, same type
        assert f.read().data.dtype == np.float32
        part = f.channel_view("a")[2:4]
        assert part.dtype == np.float64 and list(part) == [2.0, 3.0]


@pytest.mark.parametrize("where", [0, 4, 9])
def test_check_samples_scans_every_block(tmp_path, where):
    data = np.zeros((2, 10))
    data[1, where] = np.nan
    with open_recording(write_valid_h5(tmp_path / "n.h5", data=data)) as f:
        with pytest.raises(RecordingError, match=r"^n\.h5: '/data' holds NaN or Inf "
                                                 r"samples\.$"):
            f.check_samples(block=3)
    with open_recording(write_valid_h5(tmp_path / "ok.h5")) as f:
        f.check_samples(block=3)


def _declared(path, n, fill=0.0, write=(), contiguous=False, units=("g", "g"), **layout):
    """A recording of 2 x ``n`` samples of which only ``write`` (row, start, values) is stored."""
    write_valid_h5(path, delete=["data"])
    with h5py.File(path, "a") as f:
        layout = layout if contiguous else {"chunks": (1, 1 << 16), **layout}
        d = f.create_dataset("data", shape=(2, n), dtype="f8", fillvalue=fill, **layout)
        d.attrs["channels"], d.attrs["units"] = ["a", "b"], list(units)
        for row, start, values in write:
            d[row, start:start + len(values)] = values
    return path


class _Counting:
    """A '/data' that counts the samples read from it."""

    def __init__(self, data):
        self._data, self.read = data, 0

    def __getattr__(self, name):
        return getattr(self._data, name)

    def __getitem__(self, key):
        part = self._data[key]
        self.read += part.size
        return part


@pytest.mark.parametrize("contiguous", [False, True])
def test_check_samples_does_not_scan_samples_never_written(tmp_path, monkeypatch, contiguous):
    # a 15 kB file declaring 1e11 samples of its fill value kept inspect and diagnose
    # scanning them block by block for hours
    path = _declared(tmp_path / "d.h5", 10**7, contiguous=contiguous)
    with open_recording(path) as f:
        counting = _Counting(f._data)
        monkeypatch.setattr(f, "_data", counting)
        f.check_samples()
    assert counting.read <= 2  # one sample of each row of chunks


@pytest.mark.parametrize("kwargs, match", [
    ({"fill": np.nan}, "holds NaN or Inf samples"),
    ({"fill": 1e308}, r"Channel 'a', sample 0 \(from 0\): 1e\+308 g is beyond"),
    ({"write": [(0, 5 * 10**8, [0.0, np.inf])]}, "holds NaN or Inf samples"),  # after a gap
    ({"fill": 1e308, "write": [(0, 0, [1.0] * 131_072), (1, 0, [1.0] * 131_072)]},
     r"Channel 'a', sample 131072 \(from 0\)"),  # the first chunk never written
    ({"fill": 1e308, "write": [(0, 0, [1.0] * 70_000), (1, 0, [2e307] * 10 + [1e308])]},
     r"Channel 'a', sample 70000 \(from 0\)"),  # a stored block reads its fill values too
    ({"contiguous": True, "fill": np.nan}, "holds NaN or Inf samples"),
])
def test_check_samples_checks_the_fill_value_of_chunks_never_written(tmp_path, kwargs, match):
    with open_recording(_declared(tmp_path / "d.h5", 10**9, **kwargs)) as f, \
            pytest.raises(RecordingError, match=match):
        f.check_samples()


@pytest.mark.parametrize("kwargs", [
    # the fill of channel b (1e308 m/s^2) was checked in g, as channel a's, whose every
    # chunk is written: a file read() takes was refused, naming a
    {"fill": 1e308, "units": ("g", "m/s^2"),
     "write": [(0, 0, [1.0] * 400_000), (1, 0, [1.0] * 70_000)]},
    # chunks never written read as 0 where the fill value is never written: not NaN
    {"fill": np.nan, "fill_time": "never", "compression": "gzip",
     "write": [(0, 0, [1.0] * 70_000), (1, 0, [1.0] * 70_000)]},
])
def test_check_samples_takes_chunks_never_written_as_read_takes_them(tmp_path, kwargs):
    with open_recording(_declared(tmp_path / "d.h5", 400_000, **kwargs)) as f:
        f.check_samples()
        assert np.isfinite(f.read().data).all()


@pytest.mark.parametrize("where", [0, 4, 9])
def test_check_samples_refuses_samples_that_overflow_in_si_as_read_does(tmp_path, where):
    # check_samples looked for NaN/Inf only: 1e308 g (inf in m/s^2) passed, read() refused it
    data = np.zeros((2, 10))
    data[1, where] = -1e308
    path = write_valid_h5(tmp_path / "o.h5", data=data)
    reason = (f"Channel 'b', sample {where} (from 0): -1e+308 g is beyond the largest float64 "
              "in m/s^2; give the samples in a unit they fit.")
    with open_recording(path) as f:
        with pytest.raises(RecordingError) as info:
            f.check_samples(block=3)
        assert str(info.value) == f"o.h5: {reason}"
        with pytest.raises(RecordingError) as info:
            f.read()
        assert str(info.value) == f"o.h5: {reason}"
    data[1, where] = 1e308  # in m/s^2 it fits
    with open_recording(write_valid_h5(tmp_path / "si.h5", data=data,
                                       units=["g", "m/s^2"])) as f:
        f.check_samples(block=3)


def test_more_refusals_word_for_word(tmp_path):
    path = write_valid_h5(tmp_path / "x.h5", inner_race_rpm="fast")
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == ("x.h5: /operating_condition attribute 'inner_race_rpm' is not "
                               "a number: 'fast'.")
    path = _edit(write_valid_h5(tmp_path / "y.h5"), lambda f: f["operating_condition"].attrs
                 .__setitem__("radial_load_n", -5.0))
    with pytest.raises(RecordingError, match=r"^y\.h5: /operating_condition: Invalid value for "
                                             r"the 'radial_load' parameter"):
        read_recording(path)
    with open_recording(write_valid_h5(tmp_path / "z.h5")) as f:
        with pytest.raises(RecordingError) as info:
            f.read(["q"])
    assert str(info.value) == "z.h5: No channel 'q'; the recording has 'a', 'b'."


def test_zero_dimensional_attributes_are_scalars(tmp_path):
    path = _edit(write_valid_h5(tmp_path / "x.h5"), lambda f: f.create_group("metadata")
                 .attrs.__setitem__("gain", np.array(2.5)))
    assert read_recording(path).metadata["gain"] == 2.5


def _exotic(f):
    meta = f.create_group("metadata")
    meta.attrs["gain"] = 2.5
    meta.attrs["z"] = 1 + 2j
    meta.attrs["ref"] = f["data"].ref
    meta.attrs["names"] = np.array([["a", "b"], ["c", "d"]], dtype=h5py.string_dtype())
    f.create_group("truth").attrs["none"] = h5py.Empty("f")


def test_an_attribute_a_recording_cannot_hold_is_skipped_with_a_warning(tmp_path, caplog):
    # another program's complex number, object reference or empty attribute: the samples are
    # read, the attribute is named in a warning (a Recording holding it could not be written)
    path = _edit(write_valid_h5(tmp_path / "x.h5"), _exotic)
    with caplog.at_level(logging.WARNING, logger="cmtool.io"):
        rec = read_recording(path)
    assert dict(rec.metadata) == {"gain": 2.5, "names": [["a", "b"], ["c", "d"]]}
    assert dict(rec.truth) == {}
    tail = ("; a recording file stores numbers, booleans, text and (nested) lists of one of "
            "them. The attribute is not read.")
    assert sorted(r.getMessage() for r in caplog.records) == [
        f"x.h5: /metadata attribute 'ref' is of type Reference{tail}",
        f"x.h5: /metadata attribute 'z' is of type complex{tail}",
        f"x.h5: /truth attribute 'none' is of type Empty{tail}"]
    back = read_recording(write_recording(rec, tmp_path / "y.h5"))
    assert dict(back.metadata) == dict(rec.metadata)


def test_damaged_metadata_is_a_one_line_error(tmp_path, monkeypatch):
    import cmtool.io._hdf5 as hdf5

    path = write_valid_h5(tmp_path / "x.h5")

    def damaged(self):
        raise KeyError("Unable to synchronously open object (addr overflow)\nsecond line")

    monkeypatch.setattr(hdf5.RecordingFile, "_read_header", damaged)
    with pytest.raises(RecordingError) as info:
        open_recording(path)
    assert str(info.value) == ("x.h5 is a truncated or corrupt HDF5 file (KeyError: Unable "
                               "to synchronously open object (addr overflow)).")


def test_a_failing_read_is_a_one_line_error(tmp_path, monkeypatch):
    path = write_valid_h5(tmp_path / "x.h5")
    with open_recording(path) as f:
        class Broken:
            shape, dtype = f._data.shape, f._data.dtype

            def __getitem__(self, key):
                raise OSError("Can't synchronously read data (inflate() failed)")

        monkeypatch.setattr(f, "_data", Broken())
        with pytest.raises(RecordingError) as info:
            f.read()
    assert str(info.value) == ("x.h5: cannot read '/data' (truncated or corrupt file?): "
                               "OSError: Can't synchronously read data (inflate() failed)")


def test_is_hdf5_is_false_for_what_is_not_a_file(tmp_path):
    from cmtool.io._hdf5 import is_hdf5

    assert not is_hdf5(tmp_path) and not is_hdf5(tmp_path / "nope.h5")
    assert is_hdf5(write_valid_h5(tmp_path / "x.h5"))


# --- per-channel attributes, identity, speeds (pinned where mutation testing found gaps) ---


def _sensor_channels():
    return [Channel(name="x", unit="g", axis="radial", sensitivity=0.0102, antialias_hz=10e3),
            Channel(name="y", unit="g", antialias_hz=5e3)]


def test_axes_sensitivities_and_antialias_are_written_with_nan_for_unknown(tmp_path):
    rec = Recording(data=np.zeros((2, 8)), fs=1e3, channels=_sensor_channels())
    path = write_recording(rec, tmp_path / "s.h5")
    with h5py.File(path, "r") as f:
        attrs = f["data"].attrs
        assert list(attrs["axes"].astype(str)) == ["radial", ""]
        np.testing.assert_array_equal(attrs["sensitivities"], [0.0102, np.nan])
        np.testing.assert_array_equal(attrs["antialias_hz"], [10e3, 5e3])
    assert read_recording(path).channels == tuple(_sensor_channels())


def test_unknown_per_channel_values_leave_no_attribute(tmp_path):
    rec = Recording(data=np.zeros((1, 8)), fs=1e3, channels=[Channel(name="x", unit="g")])
    with h5py.File(write_recording(rec, tmp_path / "p.h5"), "r") as f:
        assert not {"axes", "locations", "sensitivities", "antialias_hz"} & set(f["data"].attrs)


def test_a_file_from_any_program_gives_nan_as_unknown(tmp_path):
    path = _edit(write_valid_h5(tmp_path / "x.h5"), lambda f: (
        f["data"].attrs.__setitem__("sensitivities", [np.nan, 0.1]),
        f["data"].attrs.__setitem__("antialias_hz", [2e3, np.nan]),
        f["data"].attrs.__setitem__("axes", ["", "z"])))
    a, b = read_recording(path).channels
    assert (a.sensitivity, a.antialias_hz, a.axis) == (None, 2e3, None)
    assert (b.sensitivity, b.antialias_hz, b.axis) == (0.1, None, "z")


@pytest.mark.parametrize("key", ["axes", "sensitivities", "antialias_hz"])
def test_a_per_channel_attribute_of_the_wrong_length_is_named(tmp_path, key):
    value = ["z"] if key == "axes" else [1.0]
    path = _edit(write_valid_h5(tmp_path / "x.h5"),
                 lambda f: f["data"].attrs.__setitem__(key, value))
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == f"x.h5: '/data' has 2 channel(s) but 1 {key}."


@pytest.mark.parametrize("key", ["sensitivities", "antialias_hz"])
def test_per_channel_numbers_that_are_text_are_refused(tmp_path, key):
    path = _edit(write_valid_h5(tmp_path / "x.h5"),
                 lambda f: f["data"].attrs.__setitem__(key, ["high", "low"]))
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == f"x.h5: '/data' attribute {key!r} must hold numbers."


def test_asset_and_measurement_point_round_trip_outside_metadata(tmp_path):
    rec = Recording(data=np.zeros((1, 8)), fs=1e3, channels=[Channel(name="x", unit="g")],
                    asset="engine-7 #3", metadata={"note": None, "gain": np.float64(2.5),
                                                   "count": np.int64(3)})
    path = write_recording(rec, tmp_path / "i.h5")
    with h5py.File(path, "r") as f:
        assert dict(f["metadata"].attrs) == {"gain": 2.5, "count": 3, "asset": "engine-7 #3"}
    back = read_recording(path)
    assert (back.asset, back.measurement_point) == ("engine-7 #3", None)
    assert dict(back.metadata) == {"gain": 2.5, "count": 3}
    with open_recording(path) as f:
        part = f.read(start=2, stop=4)
    assert (part.asset, part.measurement_point) == ("engine-7 #3", None)
    both = Recording(data=np.zeros((1, 8)), fs=1e3, channels=[Channel(name="x", unit="g")],
                     measurement_point="gearbox DE", asset="pump")
    back = read_recording(write_recording(both, tmp_path / "b.h5"))
    assert (back.asset, back.measurement_point) == ("pump", "gearbox DE")
    assert dict(back.metadata) == {}


@pytest.mark.parametrize("value", [7, "  "])
def test_an_identity_attribute_must_be_a_non_empty_string(tmp_path, value):
    path = _edit(write_valid_h5(tmp_path / "x.h5"),
                 lambda f: f.create_group("metadata").attrs.__setitem__("asset", value))
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == (f"x.h5: /metadata attribute 'asset' must be a non-empty "
                               f"string, got {value!r}.")


@pytest.mark.parametrize("key", ["asset", "measurement_point"])
def test_an_identity_attribute_with_a_control_character_is_named(tmp_path, key):
    path = _edit(write_valid_h5(tmp_path / "x.h5"),
                 lambda f: f.create_group("metadata").attrs.__setitem__(key, "pump\r1"))
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == (f"x.h5: /metadata attribute {key!r} must not hold control "
                               "characters (tab, newline, NUL, ...): 'pump\\r1' holds U+000D.")
    path = _edit(write_valid_h5(tmp_path / "c.h5"),
                 lambda f: f["data"].attrs.__setitem__("channels", ["a\nb", "c"]))
    with pytest.raises(RecordingError, match=r"^c\.h5: Channel name must not hold control "
                                             r"characters .*: 'a\\nb' holds U\+000A\.$"):
        open_recording(path)


def test_read_cmtool_hdf5_reads_only_the_channels_asked_for(tmp_path):
    from cmtool.io._hdf5 import read_cmtool_hdf5

    data = np.arange(20, dtype=np.float64).reshape(2, 10)
    rec = read_cmtool_hdf5(write_valid_h5(tmp_path / "x.h5", data=data), channels=["b"])
    assert rec.channel_names == ("b",)
    np.testing.assert_array_equal(rec.data, data[1:])


def test_the_write_log_message_is_exact(tmp_path, caplog):
    rec = Recording(data=np.zeros((2, 8)), fs=1e3, channels=_sensor_channels())
    with caplog.at_level(logging.INFO, logger="cmtool.io"):
        path = write_recording(rec, tmp_path / "w.h5")
    assert [r.getMessage() for r in caplog.records if r.name == "cmtool.io._hdf5"] == [
        f"wrote {path} (2 ch x 8 samples)"]


class _Failing:
    """A '/data' stand-in whose every read raises ``exc``."""

    def __init__(self, data, exc):
        self.shape, self.dtype, self._exc = data.shape, data.dtype, exc
        # how its storage is laid out, as the real dataset's: only the reads fail
        self.is_virtual, self.external, self.chunks = data.is_virtual, data.external, data.chunks
        self.id, self.fillvalue = data.id, data.fillvalue

    def __getitem__(self, key):
        raise self._exc


@pytest.mark.parametrize("exc, shown", [
    (OSError(5, "Input/output error"), "OSError: [Errno 5] Input/output error"),
    (OSError(), "OSError: "),
    (RuntimeError("Can't read data\n(inflate() failed)"), "RuntimeError: Can't read data"),
])
def test_a_failing_scan_is_a_one_line_error(tmp_path, monkeypatch, exc, shown):
    with open_recording(write_valid_h5(tmp_path / "x.h5")) as f:
        monkeypatch.setattr(f, "_data", _Failing(f._data, exc))
        with pytest.raises(RecordingError) as info:
            f.check_samples()
    assert str(info.value) == f"x.h5: cannot read '/data' (truncated or corrupt file?): {shown}"


def test_an_unreadable_path_is_said_so_and_is_not_hdf5(tmp_path, monkeypatch):
    import cmtool.io._hdf5 as hdf5

    path = write_valid_h5(tmp_path / "x.h5")

    def failing(p):
        raise OSError("Input/output error")

    monkeypatch.setattr(hdf5.h5py, "is_hdf5", failing)
    assert hdf5.is_hdf5(path) is False
    with pytest.raises(RecordingError) as info:
        open_recording(path)
    assert str(info.value) == f"Cannot read {str(path)!r}: Input/output error."


def _ramp():
    """Inner race 600 rpm at t = 0 rising 600 rpm/s, outer race -300 rpm; knots from t = -1 s."""
    from cmtool.speed import SpeedProfile

    return SpeedProfile.from_rpm([-1.0, 0.0, 1.0, 2.0], [0.0, 600.0, 1200.0, 1800.0],
                                 [-300.0] * 4)


def _ramp_recording(n_samples=101):
    # 101 samples at 100 Hz: 1.01 s, mean inner speed 600 + 300 * 1.01 = 903 rpm
    return Recording(data=np.zeros((1, n_samples)), fs=100.0,
                     channels=[Channel(name="x", unit="g")], speed=_ramp(),
                     condition=OperatingCondition.from_rpm(600.0, -300.0, radial_load=250.0))


def _assert_ramp_condition(attrs):
    assert attrs["inner_race_rpm"] == pytest.approx(903.0, rel=1e-12)
    assert attrs["outer_race_rpm"] == pytest.approx(-300.0, rel=1e-12)
    assert attrs["radial_load_n"] == 250.0


def test_a_speed_is_written_from_t0_with_the_mean_speeds_as_condition(tmp_path):
    path = write_recording(_ramp_recording(), tmp_path / "v.h5")
    with h5py.File(path, "r") as f:
        np.testing.assert_allclose(f["speed"][()], [[600.0, 1200.0, 1800.0], [-300.0] * 3],
                                   rtol=1e-12)
        assert f["speed"].attrs["fs"] == 1.0
        _assert_ramp_condition(f["operating_condition"].attrs)


def test_a_streamed_file_stores_the_mean_speeds_of_the_samples_written(tmp_path):
    from cmtool.io import stream_recording

    template = _ramp_recording(n_samples=1)  # its own condition: the mean over 0.01 s
    with stream_recording(tmp_path / "s.h5", template, 101) as stream:
        stream.write(np.zeros((1, 101)))
    with h5py.File(tmp_path / "s.h5", "r") as f:
        _assert_ramp_condition(f["operating_condition"].attrs)


def test_a_stream_whose_speed_ends_before_its_samples_is_refused_before_any_is_written(
        tmp_path):
    from cmtool.io import stream_recording

    template = _ramp_recording(n_samples=1)  # knots to t = 2 s: 201 samples at 100 Hz fit
    with pytest.raises(RecordingError, match=r"spans -1-2 s but the 202 samples span "
                                             r"0-2.01 s") as info:
        with stream_recording(tmp_path / "s.h5", template, 202):
            pytest.fail("the stream was opened")  # the refusal comes before the first block
    assert "\n" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_reading_a_speed_gives_its_means_and_the_stored_load(tmp_path):
    path = write_recording(_ramp_recording(), tmp_path / "v.h5")
    with open_recording(path) as f:
        whole = f.read()
        part = f.read(start=50, stop=80)
    np.testing.assert_array_equal(whole.speed.times, [0.0, 1.0, 2.0])
    assert whole.condition.inner_race_rpm == pytest.approx(903.0, rel=1e-12)
    assert whole.condition.outer_race_rpm == pytest.approx(-300.0, rel=1e-12)
    assert whole.condition.radial_load == 250.0
    # samples 50:80 are t = 0.5 .. 0.8 s: re-based to t = 0, speeds 900 and 1080 rpm
    np.testing.assert_allclose(part.speed.times, [0.0, 0.3], atol=1e-12)
    np.testing.assert_allclose(part.speed.inner_race_hz * 60.0, [900.0, 1080.0], rtol=1e-12)
    np.testing.assert_allclose(part.speed.outer_race_hz * 60.0, [-300.0, -300.0], rtol=1e-12)
    assert part.condition.inner_race_rpm == pytest.approx(600.0 + 600.0 * 0.65, rel=1e-12)
    assert part.condition.radial_load == 250.0


def test_a_speed_without_operating_condition_has_no_load(tmp_path):
    path = _edit(write_recording(_ramp_recording(), tmp_path / "v.h5"),
                 lambda f: f.__delitem__("operating_condition"))
    rec = read_recording(path)
    assert rec.condition.radial_load == 0.0
    assert rec.condition.inner_race_rpm == pytest.approx(903.0, rel=1e-12)


def test_a_race_without_tacho_pulses_keeps_the_condition_speed(tmp_path):
    def add_tacho(f):
        f["operating_condition"].attrs["outer_race_rpm"] = -300.0
        pulses = f.create_group("tacho").create_dataset("inner_race",
                                                        data=np.arange(-2, 13) * 0.01)
        pulses.attrs["pulses_per_rev"] = 1  # one pulse per 10 ms: 6000 rpm

    rec = read_recording(_edit(write_valid_h5(tmp_path / "t.h5"), add_tacho))
    np.testing.assert_allclose(rec.speed.inner_race_hz, 100.0, rtol=1e-9)
    np.testing.assert_array_equal(rec.speed.outer_race_hz, -5.0)
    assert rec.condition.outer_race_rpm == pytest.approx(-300.0, rel=1e-12)


def test_a_speed_refusal_names_the_file(tmp_path):
    path = _edit(write_recording(_ramp_recording(), tmp_path / "v.h5"),
                 lambda f: f["speed"].attrs.__setitem__("units", "rps"))
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert str(info.value) == "v.h5: '/speed' attribute 'units' must be 'rpm', got 'rps'."


def test_the_open_file_condition_is_the_mean_over_the_samples_not_the_whole_speed(tmp_path):
    path = write_recording(_ramp_recording(), tmp_path / "v.h5")
    with open_recording(path) as f:  # '/speed' runs to t = 2 s, the samples to 1.01 s
        assert f.speed.stop == 2.0
        assert f.condition.inner_race_rpm == pytest.approx(903.0, rel=1e-12)
        assert f.condition.radial_load == 250.0


@pytest.mark.parametrize("fs", [5e-324, 1e-300])
def test_a_sample_rate_whose_duration_is_absurd_is_refused_on_opening(tmp_path, fs):
    # inspect printed "100 samples, inf s at 4.94066e-324 Hz", diagnose gave duration null
    path = write_valid_h5(tmp_path / "x.h5", fs=fs)
    with pytest.raises(RecordingError, match=rf"^x\.h5: The sample rate fs = {fs!r} Hz is too "
                                             r"low: 100 sample\(s\) would last .* s, more than "
                                             r"1e\+10 s"):
        open_recording(path)


@pytest.mark.parametrize("compression", ["zip", "GZIP", "", 5.5, [1], 10])
def test_a_compression_h5py_does_not_know_is_refused_by_name(tmp_path, compression):
    # h5py's ValueError 'Compression filter "zip" is unavailable' named no parameter
    rec = Recording(data=np.ones((1, 100)), fs=100.0, channels=[Channel(name="a", unit="g")])
    with pytest.raises(InvalidParameterError) as info:
        write_recording(rec, tmp_path / "c.h5", compression=compression)
    assert str(info.value) == (
        "Invalid value for the 'compression' parameter. Allowed values are 'gzip', None, and "
        "the other filters h5py has ('lzf', a gzip level from 0 to 9), but got "
        f"{compression!r} instead.")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("compression", ["gzip", None, "lzf", 9, True])
def test_the_compressions_h5py_has_still_write(tmp_path, compression):
    rec = Recording(data=np.arange(100.0)[None], fs=100.0, channels=[Channel(name="a", unit="g")])
    back = read_recording(write_recording(rec, tmp_path / "c.h5", compression=compression))
    np.testing.assert_array_equal(back.data, rec.data)
