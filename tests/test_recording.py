import re
import threading
from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, RecordingError
from cmtool._validation import MAX_FS
from cmtool.exceptions import InvalidParameterError
from cmtool.recording import MAX_DURATION


def make(data=None, **kw):
    data = np.arange(20.0).reshape(2, 10) if data is None else data
    chans = kw.pop("channels", [Channel(name="x", unit="g"), Channel(name="y", unit="m/s^2")])
    return Recording(data=data, fs=kw.pop("fs", 100.0), channels=chans, **kw)


def test_immutable_and_independent_of_caller():
    src = np.arange(20.0).reshape(2, 10)
    rec = make(src)
    src[0, 0] = 99.0
    assert rec.data[0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        rec.data[0, 0] = 1.0
    with pytest.raises(AttributeError):
        rec.fs = 5.0


@pytest.mark.parametrize("copier", ["pickle", "deepcopy"])
def test_a_recording_pickles_and_deep_copies_read_only(copier):
    # its read-only mappings could not be pickled: no process pool could take a recording
    import copy
    import pickle

    rec = make(metadata={"site": "a"}, truth={"fault": "outer_race"})
    out = pickle.loads(pickle.dumps(rec)) if copier == "pickle" else copy.deepcopy(rec)
    assert np.array_equal(out.data, rec.data) and out.channels == rec.channels
    assert dict(out.metadata) == {"site": "a"} and dict(out.truth) == {"fault": "outer_race"}
    with pytest.raises(TypeError):
        out.metadata["site"] = "b"  # read-only again


def test_read_only_view_of_writeable_data_is_copied():
    # a read-only view does not freeze its base: the caller could still write NaN into it
    src = np.arange(20.0).reshape(2, 10)
    view = src.view()
    view.setflags(write=False)
    rec = make(view)
    src[0, 0] = np.nan
    assert rec.data[0, 0] == 0.0 and not np.shares_memory(rec.data, src)
    # data nobody can write stays shared: a frozen array and a view of one
    frozen = np.arange(20.0).reshape(2, 10).copy()
    frozen.setflags(write=False)
    assert np.shares_memory(make(frozen).data, frozen)
    assert np.shares_memory(make(frozen[:, 2:]).data, frozen)
    # a read-only array over a foreign buffer is copied too
    raw = bytearray(np.arange(20.0).tobytes())
    foreign = np.frombuffer(bytes(raw), dtype=np.float64).reshape(2, 10)
    rec = make(foreign)
    assert not np.shares_memory(rec.data, foreign)
    # what the recording hands out cannot be made writeable again
    with pytest.raises(ValueError, match="WRITEABLE"):
        rec.data.setflags(write=True)

def test_derived_values():
    rec = make(condition=OperatingCondition.from_rpm(600))
    assert (rec.n_channels, rec.n_samples, rec.duration) == (2, 10, 0.1)
    assert rec.channel("y")[3] == 13.0
    np.testing.assert_allclose(rec.channel_si("x"), np.arange(10) * 9.80665, rtol=1e-15)
    np.testing.assert_allclose(rec.times()[[0, -1]], [0.0, 0.09], rtol=0, atol=1e-15)
    assert "inner 600 rpm" in repr(rec)


def test_select_and_with_data_keep_provenance():
    rec = make(processing=("imported",))
    sel = rec.select("y")
    assert sel.channel_names == ("y",)
    np.testing.assert_array_equal(sel.data[0], rec.data[1])
    new = rec.with_data(rec.data * 2, "doubled")
    assert new.processing == ("imported", "doubled")
    assert rec.processing == ("imported",)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"fs": 0}, "'fs'"),
    ({"fs": float("nan")}, "'fs'"),
    ({"data": np.zeros(10)}, "shape \\(n_channels, n_samples\\)"),
    ({"data": np.zeros((2, 0))}, "empty"),
    ({"data": np.array([[1.0, np.nan], [0, 0]])}, "NaN or Inf"),
    ({"data": np.array([[1.0, np.inf], [0, 0]])}, "NaN or Inf"),
    ({"data": np.zeros((3, 4))}, "2 channel description\\(s\\) for 3 data row"),
    ({"data": np.zeros((2, 4), dtype=complex)}, "float32 or float64"),
    # 1e308 g is inf in m/s^2 (channel_si gave inf with an overflow warning)
    ({"data": np.array([[0.0, -1e308], [0, 0]])},
     r"Channel 'x', sample 1 \(from 0\): -1e\+308 g is beyond the largest float64 in m/s\^2"),
])
def test_bad_recordings(kwargs, match):
    with pytest.raises(RecordingError, match=match):
        make(**kwargs)


def test_samples_that_fit_in_si_are_kept():
    rec = make(np.array([[1e307, -1e307], [1e308, 0.0]]))  # 9.8e307 m/s^2; y is in m/s^2
    assert np.isfinite(rec.channel_si("x")).all() and rec.channel_si("y")[0] == 1e308


def test_bad_channels():
    with pytest.raises(RecordingError, match="Unknown unit 'furlong'"):
        Channel(name="x", unit="furlong")
    with pytest.raises(RecordingError, match="unique"):
        make(channels=[Channel(name="x", unit="g"), Channel(name="x", unit="g")])
    with pytest.raises(RecordingError, match="No channel 'z'"):
        make().channel("z")


def test_share_across_threads():
    rec = make(np.random.default_rng(0).normal(size=(2, 10000)))
    out = []
    threads = [threading.Thread(target=lambda: out.append(rec.channel_si(1).sum()))
               for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(out)) == 1


@pytest.mark.parametrize("data", [[[1.0, 2.0], [1.0]], [[1.0], [1.0, [2.0]]]])
def test_ragged_data_is_named(data):
    # numpy's "setting an array element with a sequence ... inhomogeneous shape" named nothing
    with pytest.raises(RecordingError, match=r"^Recording data must be a rectangular array of "
                                             r"shape \(n_channels, n_samples\): its rows have "
                                             r"different lengths \(ragged rows\)\.$"):
        Recording(data=data, fs=1.0, channels=[Channel(name="x", unit="g"),
                                               Channel(name="y", unit="g")])


@pytest.mark.parametrize(("fs", "lasts"), [(5e-324, "inf"), (1e-300, "4e\\+300")])
def test_a_sample_rate_whose_duration_is_absurd_is_refused(fs, lasts):
    # a denormal fs gave an infinite duration, 1e-300 Hz one of 300 digits
    with pytest.raises(RecordingError, match=rf"^The sample rate fs = {fs!r} Hz is too low: 4 "
                                             rf"sample\(s\) would last {lasts} s, more than "
                                             r"1e\+10 s \(317 years\); give fs in Hz\.$"):
        make(data=np.zeros((2, 4)), fs=fs)
    # the bound is on the duration: 4 samples may last up to MAX_DURATION
    assert make(data=np.zeros((2, 4)), fs=4 / MAX_DURATION).duration == MAX_DURATION


@pytest.mark.parametrize("fs", [1e308, 1.5e9, np.float64(2e9)])
def test_a_sample_rate_above_the_limit_is_refused_by_the_recording_itself(fs):
    # only the command line and the monitor refused it: library users met an overflow later
    shown = re.escape(f"{fs:g}")
    with pytest.raises(RecordingError, match=rf"^The sample rate fs = {shown} Hz is too high: "
                                             r"cmtool takes at most 1e\+09 Hz; give fs in "
                                             r"Hz\.$"):
        make(fs=fs)
    assert make(fs=MAX_FS).fs == MAX_FS


@pytest.mark.parametrize("start", [
    datetime(1, 1, 1, tzinfo=timezone(timedelta(hours=5))),
    datetime(9999, 12, 31, 23, tzinfo=timezone(timedelta(hours=-5))),
])
def test_a_start_time_outside_the_utc_calendar_is_refused(start):
    # a trend sorts and plots it in UTC: it was a matplotlib OverflowError there
    with pytest.raises(RecordingError, match=rf"^start_time {re.escape(repr(start.isoformat()))} "
                                             r"lies (before 0001-01-01|after 9999-12-31) in UTC"):
        make(start_time=start)


def test_start_times_at_the_edges_of_the_utc_calendar_are_kept():
    for start in (datetime(1, 1, 1, tzinfo=UTC), datetime(1, 1, 1, 5, tzinfo=timezone(
            timedelta(hours=5))), datetime(9999, 12, 31, 23, 59, 59), datetime(1, 1, 1)):
        assert make(start_time=start).start_time == start


@pytest.mark.parametrize("dtype", [">f8", ">f4"])
def test_big_endian_samples_are_kept_in_native_byte_order(dtype):
    # they were refused as "must be float32 or float64, not >f8"
    data = np.arange(20.0).reshape(2, 10).astype(dtype)
    rec = make(data)
    assert rec.data.dtype == np.dtype(dtype).newbyteorder("=") and rec.data.dtype.isnative
    np.testing.assert_array_equal(rec.data, data)
    assert not rec.data.flags.writeable
    with pytest.raises(RecordingError, match="float32 or float64, not >f2"):
        make(data.astype(">f2"))


@pytest.mark.parametrize(("key", "message"), [
    ("", "metadata key '' is empty; a recording file cannot store an attribute without a name."),
    (1, "metadata key 1 is not text (int); a recording file stores only text keys."),
    (b"k", "metadata key b'k' is not text (bytes); a recording file stores only text keys."),
    ("k\ud800", r"metadata key 'k\ud800' is not valid Unicode text (it holds a lone surrogate)."),
])
def test_a_metadata_key_a_file_cannot_store_is_refused(key, message):
    # h5py refused them only on writing, with its own errors ('' RuntimeError, 1 TypeError)
    with pytest.raises(RecordingError) as caught:
        make(metadata={key: 1})
    assert str(caught.value) == message
    with pytest.raises(RecordingError, match="^truth key "):
        make(truth={key: 1})


def test_metadata_keys_with_a_slash_or_spaces_are_kept(tmp_path):
    from cmtool.io import read_recording, write_recording

    meta = {"a/b": 1, " ": "x", "é": 2.5}
    path = write_recording(make(metadata=meta), tmp_path / "m.h5")
    assert dict(read_recording(path).metadata) == meta


@pytest.mark.parametrize(("field", "value", "message"), [
    ("metadata", [1, "a"], "metadata value 'v' mixes text and numbers"),
    ("metadata", [[1, 2], [3]], "metadata value 'v' is a ragged list"),
    ("metadata", [None, 1], "metadata value 'v': an item is None"),
    ("metadata", 10**30, "metadata value 'v' is an integer of 100 bits, beyond the 64 bits"),
    ("metadata", [2**63 + 1, 0.5], "metadata value 'v' mixes integers and numbers"),
    ("metadata", {}, r"metadata value 'v' is a dict \(nested mappings are not stored"),
    ("truth", {"x": 1}, r"truth value 'v' is a dict \(nested mappings are not stored"),
    ("metadata", b"x", "metadata value 'v' is of type bytes; a recording file stores numbers"),
    ("metadata", 1j, "metadata value 'v' is of type complex; a recording file stores numbers"),
    ("metadata", "a\ud800", "metadata value 'v' is not valid Unicode text"),
    ("metadata", list(range(9000)), "metadata value 'v' is too large for a recording file"),
])
def test_a_value_a_file_cannot_store_is_refused_at_once(field, value, message):
    # it was refused only when written: a long streamed write failed after its last sample
    with pytest.raises(RecordingError, match=f"^{message}") as caught:
        make(**{field: {"v": value}})
    assert "\n" not in str(caught.value)


def test_a_processing_step_that_is_not_text_is_refused_at_once():
    # h5py's TypeError "Can't implicitly convert non-string objects to strings" came at the end
    with pytest.raises(RecordingError, match=r"^processing step 1 \(from 0\) is 5 \(int\), "
                                             "not text"):
        make(processing=("x", 5))
    with pytest.raises(ValueError, match="'step' parameter.*but got 5 instead"):
        make().with_data(np.zeros((2, 10)), 5)


def test_a_plain_string_of_processing_is_one_step_not_one_per_character():
    # "abc" was split into the three steps 'a', 'b', 'c'
    rec = make(processing="imported from a.csv")
    assert rec.processing == ("imported from a.csv",)
    assert rec.with_data(np.zeros((2, 10)), "doubled").processing == (
        "imported from a.csv", "doubled")
    with pytest.raises(RecordingError, match=r"^processing is of type int, not a sequence "
                                             r"of text \(one string per step\)\.$"):
        make(processing=5)


def test_a_processing_history_too_long_for_its_attribute_is_refused_when_built(tmp_path):
    # it was refused by HDF5 only when the file was written (for a stream, after every sample)
    from cmtool.io import read_recording, write_recording

    longest = tuple(f"step {i}" for i in range(4000))  # 16 bytes an item in the file
    back = read_recording(write_recording(make(processing=longest), tmp_path / "p.h5"))
    assert back.processing == longest
    with pytest.raises(RecordingError, match=r"^processing is too large for a recording file: "
                                             r"its 4100 items take \d+ bytes"):
        make(processing=tuple(f"step {i}" for i in range(4100)))
    at_limit = make(processing=tuple(f"step {i}" for i in range(4060)))
    with pytest.raises(RecordingError, match="^processing is too large"):
        at_limit.with_data(np.zeros((2, 10)), "one step more")


def test_every_accepted_value_reads_back_equal(tmp_path):
    from cmtool.io import read_recording, write_recording

    meta = {"tuple": (1, 2), "f32": np.arange(3.0, dtype=np.float32), "text2d": [["a", "b"],
            ["c", ""]], "empty": [], "bool": True, "bools": [True, False], "i8": np.int8(3),
            "u64": 2**64 - 1, "i64": -(2**63), "mixed": [1, 2.5], "zero_d": np.array(5),
            "nested": [[1, 2], [3, 4]], "texts": ("x",), "text": "é\nx", "number": 0.1,
            "largest": list(range(8000))}
    rec = make(metadata=meta, truth={"seed": 2**63 - 1, "fault": "outer_race"},
               processing=("a", "b"))
    # kept as the file gives them back: a tuple or array as a list, numpy scalars as Python's
    assert rec.metadata["tuple"] == [1, 2] and rec.metadata["f32"] == [0.0, 1.0, 2.0]
    assert type(rec.metadata["i8"]) is int and rec.metadata["zero_d"] == 5
    back = read_recording(write_recording(rec, tmp_path / "m.h5"))
    assert dict(back.metadata) == dict(rec.metadata)
    assert dict(back.truth) == dict(rec.truth) and back.processing == rec.processing


def test_a_key_whose_value_is_none_is_left_out_as_in_a_file(tmp_path):
    # it was kept in memory and dropped by the writer: the file read back differed
    from cmtool.io import read_recording, write_recording

    rec = make(metadata={"n": None, "gain": 2.5}, truth={"seed": None})
    assert dict(rec.metadata) == {"gain": 2.5} and dict(rec.truth) == {}
    back = read_recording(write_recording(rec, tmp_path / "n.h5"))
    assert dict(back.metadata) == dict(rec.metadata) and dict(back.truth) == {}


def test_a_masked_array_with_masked_samples_is_refused_not_read_unmasked():
    data = np.ma.masked_array(np.arange(20.0).reshape(2, 10), mask=np.zeros((2, 10), bool))
    data[1, 3] = np.ma.masked
    with pytest.raises(RecordingError, match="masked array with 1 masked sample"):
        make(data)
    data.mask[:] = False  # nothing masked: the values are the samples
    np.testing.assert_array_equal(make(data).data, np.arange(20.0).reshape(2, 10))


@pytest.mark.parametrize("field, value, message", [
    ("channels", None, "channels must be a sequence of Channel, got NoneType"),
    ("channels", Channel(name="x", unit="g"),
     "channels must be a sequence of Channel, got Channel"),
    ("metadata", None, "metadata must be a mapping of text keys to values, got NoneType"),
    ("truth", 5, "truth must be a mapping of text keys to values, got int"),
])
def test_a_field_of_the_wrong_type_is_named(field, value, message):
    # they were "'NoneType' object is not iterable" and the like
    kwargs = {"data": np.zeros((1, 10)), "fs": 100.0, "channels": [Channel(name="x", unit="g")],
              field: value}
    with pytest.raises(TypeError, match=f"^{re.escape(message)}$"):
        Recording(**kwargs)


def test_a_unit_that_is_no_text_is_an_unknown_unit():
    with pytest.raises(RecordingError, match=r"Unknown unit \['g'\] for channel 'x'"):
        Channel(name="x", unit=["g"])  # was "unhashable type: 'list'"


@pytest.mark.parametrize("location", [5, ["a"], b"DE"])
def test_a_channel_location_that_is_not_text_is_refused_before_any_file(location):
    # 5 failed in h5py's writer; ['a'] was written, and the file could not be read back
    with pytest.raises(RecordingError, match=r"Channel 'x': location must be text or None"):
        Channel(name="x", unit="g", location=location)
    assert Channel(name="x", unit="g", location="bearing housing").location == "bearing housing"


@pytest.mark.parametrize("value", [True, np.True_, np.False_])
def test_a_truth_value_is_no_number(value):
    # np.False_ passed as 0.0 where False was refused
    from cmtool._validation import check_finite_number, check_positive

    with pytest.raises(InvalidParameterError, match="'x' parameter"):
        check_finite_number("x", value)
    with pytest.raises(InvalidParameterError, match="'x' parameter"):
        check_positive("x", value, allow_zero=True)


class _Numpy23Array(np.ndarray):
    """An array whose float() is numpy's before 2.4: a 1-element array's element."""

    def __float__(self):
        return float(self.reshape(-1)[0])


@pytest.mark.parametrize("value", [np.array([48_000.0]), np.array([[48_000.0]]),
                                   np.array([48_000.0]).view(_Numpy23Array)])
def test_a_one_element_array_is_no_number(value):
    # numpy < 2.4 (cmtool takes numpy >= 2.0) converted it with a DeprecationWarning only,
    # so Recording(fs=np.array([48000.0])) was taken
    from cmtool._validation import check_finite_number

    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'x' parameter\. "
                                                    r"Allowed values are finite numbers, "):
        check_finite_number("x", value)
    with pytest.raises(RecordingError, match="'fs' parameter"):
        Recording(data=np.zeros((1, 100)), fs=value, channels=[Channel(name="x", unit="g")])
    assert check_finite_number("x", np.array(48_000.0)) == 48_000.0  # 0-d: a number


def test_one_check_of_the_sample_rate_for_recordings_files_and_options():
    # the check of fs and then of fs_too_high was written out in Recording, the HDF5 reader
    # and convert; one helper says it, with the place before the message
    from cmtool.recording import check_sample_rate

    assert check_sample_rate(48000) == 48000.0 and check_sample_rate(MAX_FS) == MAX_FS
    high = ("The sample rate fs = 1e+12 Hz is too high: cmtool takes at most 1e+09 Hz; give fs "
            "in Hz.")
    with pytest.raises(RecordingError, match=f"^x.h5: {re.escape(high)}$"):
        check_sample_rate(1e12, where="x.h5: ")
    with pytest.raises(InvalidParameterError, match=f"^{re.escape(high)}$"):
        check_sample_rate(1e12, error=InvalidParameterError)
    with pytest.raises(RecordingError, match=r"^Invalid value for the 'fs' parameter"):
        check_sample_rate(-1.0)
    with pytest.raises(RecordingError, match=f"^{re.escape(high)}$"):
        Recording(data=np.zeros((1, 4)), fs=1e12, channels=[Channel(name="a", unit="g")])


def test_a_channel_named_in_another_unicode_form_is_said_to_be_one():
    # "No channel 'acc_é'; the recording has 'acc_é'": a name written on macOS (e + U+0301)
    # and the same name typed (U+00E9) look alike
    rec = Recording(data=np.zeros((2, 4)), fs=10.0,
                    channels=[Channel(name="acc_e\u0301", unit="g"), Channel(name="b", unit="g")])
    with pytest.raises(RecordingError, match=re.escape(
            "No channel 'acc_\u00e9'; the recording has 'acc_e\u0301', 'b'; 'acc_e\u0301' is "
            "the same text in another Unicode form ('acc_e\\u0301', not 'acc_\\xe9'): give the "
            "name as the recording writes it.")):
        rec.select("acc_\u00e9")
    with pytest.raises(RecordingError, match=r"^No channel 'c'; the recording has 'acc_e\u0301', "
                                             r"'b'\.$"):
        rec.channel("c")
    assert rec.select("acc_e\u0301").channel_names == ("acc_e\u0301",)
