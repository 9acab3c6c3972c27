"""Any .mat file (v4-v7.3): a named variable or the only array; v7.3 through h5py."""

import io
import logging

import hdf5storage
import numpy as np
import pytest
import scipy.io

from cmtool import InvalidParameterError, OperatingCondition, RecordingError, get_bearing
from cmtool.io import (
    detect_format,
    mat_variables,
    read_cwru_mat,
    read_mat,
    read_mfpt_mat,
    read_recording,
)


def save(path, content, version):
    """Write ``content`` as a v5 (scipy) or v7.3 (hdf5storage, MATLAB's layout) file."""
    if version == "5":
        scipy.io.savemat(path, content)
    else:
        hdf5storage.savemat(str(path), content, format="7.3", matlab_compatible=True,
                            store_python_metadata=False)
    return path


VERSIONS = ["5", "7.3"]


@pytest.fixture
def signal(rng):
    return rng.standard_normal(4000)


@pytest.mark.parametrize("version", VERSIONS)
def test_uestc_like_file_gives_data_and_its_sample_rate(tmp_path, signal, version):
    path = save(tmp_path / "u.mat", {"Datacount": np.array([[4000.0]]), "Linecount": 1.0,
                                     "SampleFrequency": np.array([[20000.0]]),
                                     "StartTime": "19-23 00:0000:00:00:000 ",
                                     "Data": signal[:, None]}, version)
    assert detect_format(path) == "mat"
    rec = read_recording(path)
    assert rec.channel_names == ("Data",)
    assert rec.fs == 20000.0
    np.testing.assert_array_equal(rec.channel("Data"), signal)
    assert rec.metadata["variable"] == "Data"
    assert rec.channels[0].unit == "g"


@pytest.mark.parametrize("version", VERSIONS)
def test_hitsm_like_file_needs_fs(tmp_path, signal, version):
    path = save(tmp_path / "IR2_600.mat", {"z10_1": signal[:, None]}, version)
    with pytest.raises(RecordingError, match=r"IR2_600\.mat: the file stores no sample rate; "
                                             r"on the command line, convert it with 'cmtool "
                                             r"convert IR2_600\.mat --fs VALUE -o OUT\.h5' "
                                             r"\(fs=VALUE to the reader\)\.$"):
        read_mat(path)
    cond = OperatingCondition.from_rpm(600.0)
    rec = read_mat(path, fs=51200, bearing="skf-6205", condition=cond, unit="m/s^2")
    assert rec.fs == 51200 and rec.bearing == get_bearing("skf-6205")
    assert rec.condition == cond and rec.channels[0].unit == "m/s^2"
    np.testing.assert_array_equal(rec.channel("z10_1"), signal)


@pytest.mark.parametrize("version", VERSIONS)
def test_v5_and_v73_read_alike(tmp_path, rng, version):
    data = rng.standard_normal((3000, 2))
    path = save(tmp_path / "m.mat", {"acc": data, "fs": 1000.0, "note": "two columns"},
                version)
    rec = read_mat(path)
    assert rec.channel_names == ("acc_0", "acc_1")
    np.testing.assert_array_equal(rec.data, data.T)
    rows = save(tmp_path / "r.mat", {"acc": data.T, "fs": 1000.0}, version)
    np.testing.assert_array_equal(read_mat(rows).data, data.T)


@pytest.mark.parametrize("version", VERSIONS)
def test_several_candidates_are_named(tmp_path, signal, version):
    path = save(tmp_path / "two.mat", {"a": signal, "b": signal[::-1]}, version)
    with pytest.raises(RecordingError, match=r"2 arrays \(a \(1x4000 numeric\), b .*\) could be "
                                             r"the samples; name the variable.*--variable"):
        read_mat(path, fs=1e3)
    assert read_mat(path, fs=1e3, variable="b").channel_names == ("b",)
    both = read_mat(path, fs=1e3, variable=["a", "b"], channels=["x", "y"])
    assert both.channel_names == ("x", "y")
    np.testing.assert_array_equal(both.channel("y"), signal[::-1])


@pytest.mark.parametrize("version", VERSIONS)
def test_a_text_variable_is_refused_by_name(tmp_path, version):
    path = save(tmp_path / "t.mat", {"StartTime": "19-23 00:00", "fs": 10.0}, version)
    with pytest.raises(RecordingError, match="no numeric array could be the samples"):
        read_mat(path)
    with pytest.raises(RecordingError, match=r"variable 'StartTime' holds text, not samples"):
        read_mat(path, variable="StartTime")


@pytest.mark.parametrize("version", VERSIONS)
def test_a_cwru_variable_holding_text_is_a_one_line_error(tmp_path, version):
    path = save(tmp_path / "c.mat", {"X105_DE_time": "not samples",
                                     "X105RPM": np.array([[1797.0]])}, version)
    assert detect_format(path) == "cwru-mat"
    with pytest.raises(RecordingError, match="'X105_DE_time' holds text, not samples"):
        read_cwru_mat(path, fs=12000)
    path = save(tmp_path / "r.mat", {"X105_DE_time": np.ones((100, 1)), "X105RPM": "fast"},
                version)
    with pytest.raises(RecordingError, match="'X105RPM' does not hold one speed"):
        read_cwru_mat(path, fs=12000)
    assert read_cwru_mat(path, fs=12000, rpm=1797).condition.inner_race_rpm == 1797


@pytest.mark.parametrize("version", VERSIONS)
def test_cwru_and_mfpt_layouts_in_v73(tmp_path, rng, version):
    de = rng.standard_normal((500, 1))
    path = save(tmp_path / "c.mat", {"X105_DE_time": de, "X105_FE_time": de * 2,
                                     "X105RPM": np.array([[1797.0]])}, version)
    rec = read_cwru_mat(path, fs=12000)
    assert rec.channel_names == ("DE", "FE") and rec.condition.inner_race_rpm == 1797
    np.testing.assert_array_equal(rec.channel("FE"), 2 * de.ravel())
    gs = rng.standard_normal((700, 1))
    path = save(tmp_path / "m.mat", {"bearing": {"gs": gs, "sr": np.array([[48828.0]]),
                                                 "rate": np.array([[25.0]]), "load": "50"}},
                version)
    assert detect_format(path) == "mfpt-mat"
    rec = read_mfpt_mat(path)
    assert rec.fs == 48828.0 and rec.condition.inner_race_hz == 25.0
    assert rec.condition.radial_load == pytest.approx(50 * 4.4482216152605)
    np.testing.assert_array_equal(rec.channel("gs"), gs.ravel())


def test_v73_is_not_taken_for_a_cmtool_file(tmp_path, signal):
    path = save(tmp_path / "x.mat", {"sig": signal, "fs": 100.0}, "7.3")
    assert detect_format(path) == "mat"
    assert [(v.name, v.shape, v.kind) for v in mat_variables(path)] == [
        ("fs", (1, 1), "numeric"), ("sig", (1, 4000), "numeric")]


@pytest.mark.parametrize("content, match", [
    ({"a": np.ones((5, 5))}, "square 5x5 matrix"),
    ({"a": np.ones((4, 5, 6))}, "3 dimensions"),
    ({"a": np.array([1 + 2j, 3, 4])}, "complex numbers"),
    ({"a": np.array([True, False, True])}, "is a logical"),
    ({"a": {"x": np.ones(3)}}, "is a struct"),
    ({"a": np.array([np.nan, 1.0, 2.0])}, r"x\.mat: variable 'a' holds nan at a\(1\)"),
])
def test_bad_variables_named(tmp_path, content, match):
    path = save(tmp_path / "x.mat", content, "5")
    with pytest.raises(RecordingError, match=match):
        read_mat(path, fs=10.0, variable="a")


def test_missing_variable_lists_the_file(tmp_path, signal):
    path = save(tmp_path / "x.mat", {"sig": signal}, "5")
    with pytest.raises(RecordingError, match=r"no variable 'data'; the file has sig "
                                             r"\(1x4000 numeric\)"):
        read_mat(path, fs=1.0, variable="data")
    with pytest.raises(InvalidParameterError, match="'variable' parameter"):
        read_mat(path, fs=1.0, variable=[])


def test_fs_that_contradicts_the_file(tmp_path, signal):
    path = save(tmp_path / "x.mat", {"sig": signal, "SampleFrequency": 20000.0}, "5")
    with pytest.raises(RecordingError, match=r"fs = 12000 Hz contradicts the file's sample "
                                             r"rate 20000 Hz"):
        read_mat(path, fs=12000)
    assert read_mat(path, fs=20000).fs == 20000


@pytest.mark.parametrize("version", ["5", "7.3"])
def test_a_given_fs_reads_a_file_of_several_rate_variables(tmp_path, signal, version):
    # "several sample-rate variables (fs, SampleRate); give fs." even when fs was given
    path = save(tmp_path / "two.mat", {"x": signal, "fs": 1000.0, "SampleRate": 1000.0}, version)
    assert read_mat(path, fs=1000.0, variable="x").fs == 1000.0
    with pytest.raises(RecordingError, match=r"^two\.mat: several sample-rate variables "
                                             r"\(.*\); give fs\.$"):
        read_mat(path, variable="x")
    path = save(tmp_path / "odd.mat", {"x": signal, "fs": 1000.0, "SampleRate": 2000.0}, version)
    with pytest.raises(RecordingError, match=r"^odd\.mat: fs = 1000 Hz contradicts the file's "
                                             r"sample rate 2000 Hz \(SampleRate\); leave fs out"):
        read_mat(path, fs=1000.0, variable="x")


@pytest.mark.parametrize("bad", [0.0, -5.0, np.nan])
def test_a_given_fs_reads_a_file_whose_rate_variable_is_no_rate(tmp_path, signal, bad, caplog):
    # "the sample rate fs = 0.0 is not a positive number" even with a valid fs given
    path = save(tmp_path / "z.mat", {"x": signal, "fs": bad}, "5")
    with caplog.at_level(logging.WARNING, logger="cmtool.io"):
        assert read_mat(path, fs=500.0).fs == 500.0
    assert [r.getMessage() for r in caplog.records] == [
        f"z.mat: the sample rate fs = {bad!r} is not a positive number; it is "
        "ignored, fs = 500 Hz is used"]
    with pytest.raises(RecordingError, match=r"^z\.mat: the sample rate fs = .* is not a "
                                             r"positive number\.$"):
        read_mat(path)


def test_mismatched_lengths_and_names(tmp_path):
    path = save(tmp_path / "x.mat", {"a": np.ones(10), "b": np.ones(11)}, "5")
    with pytest.raises(RecordingError, match=r"different lengths \[10, 11\]"):
        read_mat(path, fs=1.0, variable=["a", "b"])
    with pytest.raises(RecordingError, match=r"1 channel name\(s\) for 2 channel\(s\)"):
        read_mat(path, fs=1.0, variable=["a", "a"], channels=["x"])
    with pytest.raises(RecordingError, match="Channel names must be unique"):
        read_mat(path, fs=1.0, variable=["a", "a"])


@pytest.mark.parametrize("content", [b"", b"MATLAB 5.0 MAT-file" + b"\0" * 50,
                                     b"MATLAB 7.3 MAT-file" + b"\0" * 600, b"\x00" * 300])
def test_garbage_with_a_mat_suffix(tmp_path, content):
    path = tmp_path / "g.mat"
    path.write_bytes(content)
    with pytest.raises(RecordingError, match="g.mat is not a readable MATLAB .mat file"):
        read_mat(path, fs=1.0)


@pytest.mark.parametrize("version", VERSIONS)
def test_a_truncated_file(tmp_path, signal, version):
    path = save(tmp_path / "t.mat", {"sig": signal, "fs": 100.0}, version)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(RecordingError, match="t.mat"):
        read_mat(path)


def _v5_bytes():
    buf = io.BytesIO()
    scipy.io.savemat(buf, {"sig": np.arange(300.0), "fs": 50.0, "note": "text"})
    raw = bytearray(buf.getvalue())
    # layout of scipy's file: 'sig' at 128 (flags 136, data tag 176), 'note' at 2648
    assert raw[176] == 9 and raw[144] == 6 and raw[2652] == 48
    return raw


def _edit(raw, **changes):
    raw = bytearray(raw)
    for offset, value in changes.values():
        raw[offset] = value
    return bytes(raw)


@pytest.mark.parametrize("changes, match", [
    ({"data type": (176, 159)}, "2400 bytes of type 159"),
    ({"complex flag": (145, 0x08)}, "an array of class 6 with 1 data parts"),
    ({"size past the end": (2652, 154)}, "an element of 154 bytes that runs past its end"),
    ({"small element size": (2627, 0xC4)}, "a small element of"),
    ({"negative dimension": (2623, 0xFF)}, "negative dimensions"),
])
def test_damage_that_crashed_scipy_is_refused_first(tmp_path, changes, match):
    # the first two make scipy.io.loadmat die with SIGSEGV (found by fuzzing; others of the
    # kind gave SIGBUS); the last three scipy reads or refuses, but they are damage all the same
    path = tmp_path / "d.mat"
    path.write_bytes(_edit(_v5_bytes(), **changes))
    with pytest.raises(RecordingError, match=match):
        read_mat(path, fs=1.0, variable="sig")


@pytest.mark.parametrize("changes, match", [
    ({"data type": (176, 159)}, "2400 bytes of type 159"),
    ({"complex flag": (145, 0x08)}, "an array of class 6 with 1 data parts"),
])
def test_damage_in_a_v5_file_of_another_writer_is_refused_first(tmp_path, changes, match):
    # scipy reads a file as v5 by its version bytes, whatever its header text says; one
    # not labelled 'MATLAB 5.0 MAT-file' skipped the walk, and its damage was a SIGSEGV
    raw = bytearray(_edit(_v5_bytes(), **changes))
    raw[:19] = b"Written by MyLogger"
    path = tmp_path / "d.mat"
    path.write_bytes(raw)
    with pytest.raises(RecordingError, match=match):
        read_mat(path, fs=1.0, variable="sig")
    raw[:] = _v5_bytes()
    raw[:19] = b"Written by MyLogger"
    path.write_bytes(raw)  # undamaged, it is read as before
    np.testing.assert_array_equal(read_mat(path, variable="sig").channel("sig"),
                                  np.arange(300.0))


def test_a_short_file_read_as_mat_is_said_to_be_cut_short(tmp_path):
    # scipy's own words were "(IndexError: index out of range)"
    path = tmp_path / "t.csv"
    path.write_text("time,a\n0,1\n0.001,2\n0.002,3\n")  # 20 to 127 bytes
    with pytest.raises(RecordingError, match=r"^t\.csv is not a readable MATLAB \.mat file "
                                             r"\(the header is cut short\)\.$"):
        read_mat(path, fs=1000.0)


@pytest.mark.parametrize("complex_data", [False, True])
def test_a_v4_file_is_detected_by_its_first_matrix(tmp_path, complex_data):
    x = np.sin(np.arange(3000.0))
    path = tmp_path / "v4.mat"
    scipy.io.savemat(path, {"sig": x + 1j * x if complex_data else x}, format="4")
    assert detect_format(path) == "mat"
    if not complex_data:
        rec = read_recording(path, fs=1000.0)
        np.testing.assert_array_equal(rec.data[0], x)


def test_zeros_named_mat_are_not_taken_for_v4(tmp_path):
    path = tmp_path / "zeros.mat"
    path.write_bytes(bytes(40))  # a name length of 0 cannot be
    with pytest.raises(RecordingError, match="unknown recording format"):
        detect_format(path)


def test_a_complex_sample_rate_is_refused(tmp_path):
    path = tmp_path / "m.mat"
    scipy.io.savemat(path, {"sig": np.ones(3000), "fs": 12000 + 1j})
    with pytest.raises(RecordingError, match=r"sample rate fs = \(12000\+1j\) is not a positive"):
        read_recording(path)


@pytest.mark.parametrize("variable", [5, 1.5, [1, 2], []])
def test_a_variable_that_is_no_name_is_refused(tmp_path, variable):
    path = tmp_path / "m.mat"
    scipy.io.savemat(path, {"sig": np.ones(3000)})
    with pytest.raises(InvalidParameterError, match="'variable' parameter"):
        read_mat(path, variable=variable, fs=1000.0)


def _v73_file(path, fill):
    """A v7.3 file as MATLAB writes it: HDF5 behind a 512-byte user block with its header."""
    import h5py

    with h5py.File(path, "w", userblock_size=512) as f:
        fill(f)
    with open(path, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64".ljust(116, b" ") + bytes(8)
                 + b"\x00\x02IM")
    return path


@pytest.fixture
def small_memory(monkeypatch):
    from cmtool import _validation

    monkeypatch.setattr(_validation, "physical_memory", lambda: 8 * 2**30)  # any machine alike


def test_a_huge_declared_v73_variable_is_refused_before_reading(tmp_path, small_memory):
    # only the fill value is stored: 24 GB declared in a file of a few KB, which h5py
    # allocated whole (the kernel killed cmtool convert)
    def fill(f):
        x = f.create_dataset("x", shape=(3 * 10**9, 1), dtype="f8", chunks=(1 << 20, 1),
                             fillvalue=1.0)
        x.attrs["MATLAB_class"] = np.bytes_("double")
        fs = f.create_dataset("fs", data=np.array([[12000.0]]))
        fs.attrs["MATLAB_class"] = np.bytes_("double")

    path = _v73_file(tmp_path / "big.mat", fill)
    assert path.stat().st_size < 100_000
    with pytest.raises(RecordingError, match=r"^big\.mat: variable x \(1x3000000000 numeric\) "
                                             r"cannot be read whole: it would take 89\.4 "
                                             r"GiB of memory, more than 4 GiB \(50% of this "
                                             r"machine's 8 GiB\)\.$"):
        read_mat(path)


def test_a_huge_declared_field_of_a_v73_struct_is_refused(tmp_path, small_memory):
    def fill(f):
        g = f.create_group("bearing")
        g.attrs["MATLAB_class"] = np.bytes_("struct")
        g.create_dataset("gs", shape=(3 * 10**9, 1), dtype="f8", chunks=(1 << 20, 1))
        for key in ("sr", "rate"):
            g.create_dataset(key, data=np.array([[100.0]]))

    path = _v73_file(tmp_path / "m.mat", fill)
    with pytest.raises(RecordingError, match=r"^m\.mat: variable 'bearing'\.gs \(1x3000000000\) "
                                             r"cannot be read whole: it would take 89\.4 GiB"):
        read_mfpt_mat(path)


def _compressed_v5(path, elements):
    """A v5 file whose data elements (bytes, each a whole miMATRIX element) are compressed."""
    import struct
    import zlib

    raw = bytearray(b"MATLAB 5.0 MAT-file".ljust(116, b" ") + bytes(8) + b"\x00\x01IM")
    for element in elements:
        packed = zlib.compress(element, 9)
        raw += struct.pack("<II", 15, len(packed)) + packed
    path.write_bytes(bytes(raw))
    return path


def _double_row(name, n, values=b""):
    """The start of a miMATRIX element of a 1 x n double row; ``values`` follow its header."""
    import struct

    body = (struct.pack("<IIII", 6, 8, 6, 0) + struct.pack("<IIii", 5, 8, 1, n)
            + struct.pack("<II", 1, len(name)) + name.ljust(8, b"\0")
            + struct.pack("<II", 9, 8 * n))
    return struct.pack("<II", 14, len(body) + 8 * n) + body + values


def test_a_compressed_v5_variable_too_big_to_read_is_refused_before_inflating(tmp_path,
                                                                          monkeypatch):
    from cmtool import _validation

    # a 1 x 4e8 row of zeros is 3.2 GB inflated from 3 MB; the check inflated it whole to
    # walk it, then scipy again (minutes, > 6 GB): here the stream is cut after 1 MB of
    # values, which only inflating past the array's header could notice
    path = _compressed_v5(tmp_path / "z.mat", [_double_row(b"x", 4 * 10**8, bytes(1 << 20))])
    monkeypatch.setattr(_validation, "physical_memory", lambda: 8 * 2**30)
    assert [v.describe() for v in mat_variables(path)] == ["x (1x400000000 numeric)"]
    with pytest.raises(RecordingError, match=r"^z\.mat: variable x \(1x400000000 numeric\) "
                                             r"cannot be read whole: it would take 11\.9 "
                                             r"GiB of memory, more than 4 GiB \(50% of this "
                                             r"machine's 8 GiB\)\.$"):
        read_mat(path, fs=1000.0)


def test_a_compressed_v5_variable_is_checked_and_read_whole_within_the_bound(tmp_path,
                                                                           monkeypatch):
    from cmtool import _validation

    n = 2 * 10**6  # 16 MB of values
    path = _compressed_v5(tmp_path / "z.mat", [_double_row(b"x", n, bytes(8 * n))])
    assert read_mat(path, fs=1000.0).n_samples == n
    monkeypatch.setattr(_validation, "physical_memory", lambda: 2**26)  # 32 MiB allowed
    with pytest.raises(RecordingError, match=r"^z\.mat: variable x \(1x2000000 numeric\) cannot "
                                             r"be read whole: it would take 0\.0596 GiB of "
                                             r"memory, more than 0\.0312 GiB"):
        read_mat(path, fs=1000.0)


@pytest.mark.parametrize("changes, match", [
    ({"data type": (176, 159)}, "2400 bytes of type 159"),
    ({"complex flag": (145, 0x08)}, "an array of class 6 with 1 data parts"),
    ({"data size": (180, 0x70)}, "an element of 2416 bytes that runs past its end"),
])
def test_damage_inside_a_compressed_element_is_refused(tmp_path, changes, match):
    # the streamed walk of a compressed array makes the checks of an uncompressed one
    raw = _edit(_v5_bytes(), **changes)
    path = _compressed_v5(tmp_path / "d.mat", [raw[128:2648]])  # the 'sig' element
    with pytest.raises(RecordingError, match=match):
        read_mat(path, fs=1.0, variable="sig")


@pytest.mark.parametrize("kind", ["external", "virtual"])
def test_a_v73_variable_stored_in_a_missing_file_is_named(tmp_path, kind):
    # a dangling external link read as "(AttributeError: 'NoneType' object has no attribute
    # 'shape')"; a virtual dataset whose source is missing would be read as zeros
    import h5py

    def fill(f):
        if kind == "external":
            f["acc"] = h5py.ExternalLink("gone.h5", "/acc")
        else:
            layout = h5py.VirtualLayout(shape=(1, 100), dtype="f8")
            layout[:] = h5py.VirtualSource("gone.h5", "acc", shape=(1, 100))
            f.create_virtual_dataset("acc", layout, fillvalue=0.0)
            f["acc"].attrs["MATLAB_class"] = np.bytes_("double")

    path = _v73_file(tmp_path / "x.mat", fill)
    problem = ("is an external link to '/acc' in 'gone.h5', a file that does not exist"
               if kind == "external" else "is a virtual dataset whose source file 'gone.h5' "
               "does not exist (HDF5 would read its part as the fill value)")
    for read in (mat_variables, lambda p: read_mat(p, fs=1000.0)):
        with pytest.raises(RecordingError) as caught:
            read(path)
        assert str(caught.value) == f"x.mat: variable 'acc' {problem}."


def test_lengths_that_differ_are_listed_in_the_order_of_the_names(tmp_path):
    # they were sorted ("['b', 'a'] have different lengths [10, 11]"): not the names' order
    path = save(tmp_path / "x.mat", {"a": np.ones(10), "b": np.ones(11)}, "5")
    with pytest.raises(RecordingError, match=r"the variables \['b', 'a'\] have different "
                                             r"lengths \[11, 10\]\.$"):
        read_mat(path, fs=1.0, variable=["b", "a"])
    path = save(tmp_path / "c.mat", {"X105_DE_time": np.ones((12, 1)),
                                     "X105_FE_time": np.ones((10, 1)),
                                     "X105RPM": np.array([[1797.0]])}, "5")
    with pytest.raises(RecordingError, match=r"channels \['FE', 'DE'\] have different lengths "
                                             r"\[10, 12\]\.$"):
        read_cwru_mat(path, fs=12000, channels=["FE", "DE"])


def test_what_is_no_array_of_samples_is_worded_for_its_kind(tmp_path):
    # "variable 'g' is a other", and a v7.3 struct was listed as "s ( struct)"
    def fill(f):
        f.create_group("g")
        s = f.create_group("s")
        s.attrs["MATLAB_class"] = np.bytes_("struct")

    path = _v73_file(tmp_path / "x.mat", fill)
    assert [v.describe() for v in mat_variables(path)] == ["g (other)", "s (struct)"]
    with pytest.raises(RecordingError, match=r"^x\.mat: variable 'g' is of a class cmtool does "
                                             r"not read \(a MATLAB object, a function handle, "
                                             r"a plain HDF5 group, \.\.\.\), not an array of "
                                             r"samples\.$"):
        read_mat(path, fs=1.0, variable="g")
    path = save(tmp_path / "c.mat", {"c": np.array([np.ones(3), "x"], dtype=object)}, "5")
    with pytest.raises(RecordingError, match=r"^c\.mat: variable 'c' is a cell array, not an "
                                             r"array of samples\.$"):
        read_mat(path, fs=1.0, variable="c")


@pytest.mark.parametrize("version", VERSIONS)
def test_a_sample_that_is_not_finite_is_named_by_variable_and_index(tmp_path, signal, version):
    # "Recording data holds NaN or Inf samples." named neither the variable nor the place
    matrix = np.column_stack([signal, signal])
    matrix[2999, 1] = -np.inf
    path = save(tmp_path / "m.mat", {"acc": matrix, "fs": 1000.0}, version)
    with pytest.raises(RecordingError, match=r"^m\.mat: variable 'acc' holds -inf at "
                                             r"acc\(3000, 2\), not a finite sample\.$"):
        read_mat(path)
    signal[10] = np.nan
    path = save(tmp_path / "v.mat", {"acc": signal[:, None], "fs": 1000.0}, version)
    with pytest.raises(RecordingError, match=r"holds nan at acc\(11\), not a finite sample"):
        read_mat(path)


def test_the_samples_of_a_mat_file_are_checked_for_nan_once(tmp_path, signal, monkeypatch):
    # each variable was searched for NaN and Inf to name the place, and the Recording made of
    # them searched all of them again; the place is looked for only once the Recording refused
    import cmtool.io._matlab as matlab

    searched = []

    def counted(arr):
        searched.append(arr.shape)
        return first_not_finite(arr)

    first_not_finite = matlab._first_not_finite
    monkeypatch.setattr(matlab, "_first_not_finite", counted)
    path = save(tmp_path / "m.mat", {"acc": np.column_stack([signal, signal]), "fs": 1000.0},
                "5")
    assert read_mat(path).n_channels == 2
    assert searched == []
    signal[10] = np.inf
    path = save(tmp_path / "v.mat", {"acc": signal, "fs": 1000.0}, "5")
    with pytest.raises(RecordingError, match=r"^v\.mat: variable 'acc' holds inf at "
                                             r"acc\(11\), not a finite sample\.$"):
        read_mat(path)
    assert len(searched) == 1


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("dtype", [np.int16, np.uint8, np.int32])
def test_integer_samples_are_read_as_they_are_with_a_warning(tmp_path, version, dtype, caplog):
    # an ADC's counts were read as g without a word: 2000 counts became 2000 g
    counts = (np.arange(4000) % 200).astype(dtype)
    path = save(tmp_path / "adc.mat", {"x": counts[:, None], "fs": 1000.0}, version)
    with caplog.at_level(logging.WARNING, logger="cmtool.io"):
        rec = read_mat(path, unit="m/s^2")
    np.testing.assert_array_equal(rec.channel("x"), counts.astype(np.float64))
    assert [r.getMessage() for r in caplog.records] == [
        f"adc.mat: variable 'x' holds integers ({np.dtype(dtype)}), read as samples in m/s^2 "
        "as they are; if they are raw counts of a converter, scale them to m/s^2 first"]


def test_float_samples_are_read_without_a_warning(tmp_path, signal, caplog):
    path = save(tmp_path / "f.mat", {"x": signal.astype(np.float32), "fs": 1000.0}, "5")
    with caplog.at_level(logging.WARNING, logger="cmtool.io"):
        read_mat(path)
    assert caplog.records == []


def test_integer_samples_refused_for_another_reason_are_not_warned_of(tmp_path, caplog):
    path = save(tmp_path / "adc.mat", {"x": np.arange(4000, dtype=np.int16), "fs": 1.0}, "5")
    with caplog.at_level(logging.WARNING, logger="cmtool.io"), \
            pytest.raises(RecordingError, match="Unknown unit 'parsec'"):
        read_mat(path, unit="parsec")
    assert caplog.records == []


@pytest.mark.parametrize("version", VERSIONS)
def test_a_sample_that_is_not_finite_is_found_block_by_block(tmp_path, signal, version,
                                                            monkeypatch):
    # the whole variable was masked at once, a byte per sample beside the Recording's own
    # block-by-block check: blocks of rows name the same place, in a later block too
    from cmtool.io import _matlab

    monkeypatch.setattr(_matlab, "FINITE_CHECK_BLOCK", 6)  # 3 rows of 2 channels
    matrix = np.column_stack([signal, signal])
    matrix[2999, 1] = np.inf
    matrix[3000, 0] = np.nan
    path = save(tmp_path / "m.mat", {"acc": matrix, "fs": 1000.0}, version)
    with pytest.raises(RecordingError, match=r"holds inf at acc\(3000, 2\), not a finite"):
        read_mat(path)
    assert _matlab._first_not_finite(matrix[:2999]) is None
