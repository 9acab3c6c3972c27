"""Property tests of the readers (hypothesis): exact round trips, and for any bytes at all
either a recording or a one-line RecordingError, never another exception."""

import io

import hdf5storage
import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cmtool import Channel, Recording, RecordingError
from cmtool.io import read_csv, read_mat, read_recording, write_recording
from cmtool.recording import control_character

SETTINGS = settings(max_examples=40, deadline=None, database=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])

# any sample that stays finite in SI: a value in g beyond 1.8e307 is inf in m/s^2, refused
_FITS_IN_G = float(np.finfo(np.float64).max) / 9.80665
finite = st.floats(-_FITS_IN_G, _FITS_IN_G, allow_nan=False, allow_infinity=False, width=64)
signals = arrays(np.float64, st.tuples(st.integers(1, 3), st.integers(2, 60)), elements=finite)
# a channel name is one line: no control character (bidi controls too) or line separator,
# not only blanks
names = st.text(st.characters(codec="utf-8", exclude_categories=("Cc", "Zl", "Zp")), min_size=1,
                max_size=12).filter(lambda s: s.strip() and control_character(s) is None)


def _one_line(exc):
    assert "\n" not in str(exc), str(exc)


@SETTINGS
@given(data=signals, fs=st.floats(1e-3, 1e9), unit=st.sampled_from(["g", "m/s^2", "mm/s"]),
       labels=st.lists(names, min_size=3, max_size=3, unique=True))
def test_hdf5_round_trip_is_exact(tmp_path, data, fs, unit, labels):
    rec = Recording(data=data, fs=fs, channels=[Channel(name=n, unit=unit)
                                                for n in labels[:data.shape[0]]])
    path = tmp_path / "r.h5"
    write_recording(rec, path, overwrite=True)
    back = read_recording(path)
    np.testing.assert_array_equal(back.data, data)
    assert back.fs == fs and back.channels == rec.channels


@pytest.fixture(scope="module")
def valid_h5(tmp_path_factory):
    path = tmp_path_factory.mktemp("h5") / "v.h5"
    rec = Recording(data=np.arange(2000.0).reshape(2, 1000), fs=100.0,
                    channels=[Channel(name="a", unit="g"), Channel(name="b", unit="g")])
    write_recording(rec, path, compression=None)
    return path.read_bytes()


DAMAGE = dict(edits=st.lists(st.tuples(st.integers(0, 2**31), st.integers(0, 255)),
                            min_size=1, max_size=8),
              cut=st.one_of(st.none(), st.integers(0, 2**31)))


def _read_damaged(path, raw, edits, cut, **options):
    """Write ``raw`` with bytes changed and perhaps cut short; it reads or is refused."""
    raw = bytearray(raw)
    for where, value in edits:
        raw[where % len(raw)] = value
    if cut is not None:
        raw = raw[:cut % len(raw)]
    path.write_bytes(bytes(raw))
    try:
        rec = read_recording(path, **options)
    except RecordingError as exc:
        _one_line(exc)
    else:
        assert rec.data.shape[0] >= 1 and np.isfinite(rec.data).all()


@SETTINGS
@given(**DAMAGE)
def test_a_damaged_hdf5_file_reads_or_is_refused(tmp_path, valid_h5, edits, cut):
    _read_damaged(tmp_path / "d.h5", valid_h5, edits, cut)


@SETTINGS
@given(table=arrays(np.float64, st.tuples(st.integers(1, 40), st.integers(1, 4)),
                    elements=finite), header=st.booleans(), comma=st.booleans())
def test_csv_round_trip_is_exact(tmp_path, table, header, comma):
    sep = "," if comma else " "
    lines = [sep.join(f"c{i}" for i in range(table.shape[1]))] if header else []
    lines += [sep.join(repr(float(v)) for v in row) for row in table]
    path = tmp_path / "t.csv"
    path.write_text("\n".join(lines) + "\n")
    rec = read_csv(path, fs=10.0)
    np.testing.assert_array_equal(rec.data, table.T)
    if header:
        assert rec.channel_names == tuple(f"c{i}" for i in range(table.shape[1]))


@SETTINGS
@given(content=st.one_of(st.binary(max_size=300),
                         st.text(st.sampled_from("0123456789.,-+eE \n\t#naifx\"'"),
                                 max_size=300)))
def test_any_csv_content_reads_or_is_refused(tmp_path, content):
    path = tmp_path / "x.csv"
    if isinstance(content, str):
        path.write_text(content)
    else:
        path.write_bytes(content)
    try:
        rec = read_csv(path, fs=1.0)
    except RecordingError as exc:
        _one_line(exc)
    else:
        assert np.isfinite(rec.data).all() and rec.n_samples >= 1


@SETTINGS
@given(data=arrays(np.float64, st.tuples(st.integers(2, 50), st.integers(1, 3)),
                   elements=finite), version=st.sampled_from(["5", "7.3"]),
       name=st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,20}", fullmatch=True))
def test_mat_round_trip_is_exact(tmp_path, data, version, name):
    if data.shape[0] == data.shape[1]:
        data = np.vstack([data, data[:1]])  # square matrices have no time axis
    path = tmp_path / "m.mat"
    path.unlink(missing_ok=True)  # hdf5storage would add to the file of an earlier example
    if version == "5":
        scipy.io.savemat(path, {name: data})
    else:
        hdf5storage.savemat(str(path), {name: data}, format="7.3", matlab_compatible=True,
                            store_python_metadata=False)
    rec = read_mat(path, fs=1.0)
    expected = data.T if data.shape[0] > data.shape[1] else data
    np.testing.assert_array_equal(rec.data, expected)


@pytest.fixture(scope="module")
def valid_mat():
    buf = io.BytesIO()
    scipy.io.savemat(buf, {"sig": np.arange(300.0), "fs": 50.0, "note": "text"})
    return buf.getvalue()


@SETTINGS
@given(**DAMAGE)
def test_a_damaged_mat_file_reads_or_is_refused(tmp_path, valid_mat, edits, cut):
    _read_damaged(tmp_path / "d.mat", valid_mat, edits, cut, fs=50.0)
