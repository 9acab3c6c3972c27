"""HDF5 v1: /speed, /tacho, identity, per-channel sensor attributes and xarray readability."""

import logging
from datetime import UTC, datetime

import h5py
import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, RecordingError, SpeedProfile
from cmtool.io import open_recording, read_recording, write_recording

from badfiles import write_valid_h5
from speedfiles import BAD_SPEED, with_content

FS = 1000.0
N = 2000  # 2 s; last sample at 1.999 s


def recording(**kw):
    rng = np.random.default_rng(3)
    return Recording(data=rng.normal(size=(2, N)), fs=FS,
                     channels=kw.pop("channels", [Channel(name="a", unit="g"),
                                                  Channel(name="b", unit="g")]), **kw)


RAMP = SpeedProfile(times=np.arange(21) / 10.0, inner_race_hz=np.linspace(10, 20, 21),
                    outer_race_hz=np.linspace(-5, -8, 21))


def test_speed_round_trip_and_means_in_operating_condition(tmp_path):
    rec = recording(speed=RAMP, condition=OperatingCondition(inner_race_hz=1, radial_load=50.0))
    path = write_recording(rec, tmp_path / "r.h5")
    with h5py.File(path) as f:
        assert f["speed"].shape == (2, 21) and f["speed"].dtype == np.float64
        assert f["speed"].attrs["fs"] == pytest.approx(10.0) and f["speed"].attrs["units"] == "rpm"
        np.testing.assert_allclose(f["speed"][0], RAMP.inner_race_hz * 60.0, rtol=1e-15)
        oc = f["operating_condition"].attrs
        assert oc["inner_race_rpm"] == pytest.approx(rec.condition.inner_race_rpm, rel=1e-15)
        assert oc["radial_load_n"] == 50.0
    back = read_recording(path)
    np.testing.assert_allclose(back.speed.times, RAMP.times, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(back.speed.inner_race_hz, RAMP.inner_race_hz, rtol=1e-15)
    np.testing.assert_allclose(back.speed.outer_race_hz, RAMP.outer_race_hz, rtol=1e-15)
    assert back.condition.inner_race_hz == pytest.approx(rec.condition.inner_race_hz, rel=1e-14)
    assert back.condition.radial_load == 50.0


def test_irregular_knots_are_written_as_they_are(tmp_path):
    # knots off any common grid, one after the last sample: the profile read back is the one
    # written (sampling it at the finest knot spacing from t = 0 cut the corner at 0.7 s)
    irregular = SpeedProfile(times=[0.0, 0.3, 0.7, 1.0, 2.4], inner_race_hz=[10, 30, 5, 20, 9],
                             outer_race_hz=[0, 1, -2, 0, 3])
    rec = recording(speed=irregular)
    path = write_recording(rec, tmp_path / "i.h5")
    with h5py.File(path) as f:
        assert "fs" not in f["speed"].attrs
        assert f["speed_time"][()].tolist() == irregular.times.tolist()
    back = read_recording(path)
    assert back.speed.times.tolist() == irregular.times.tolist()
    assert back.speed.inner_race_hz.tolist() == irregular.inner_race_hz.tolist()
    assert back.speed.outer_race_hz.tolist() == irregular.outer_race_hz.tolist()
    assert back.condition == rec.condition
    # from a knot before the first sample, the speed from t = 0 on is kept
    early = SpeedProfile(times=[-0.5, 0.3, 0.7, 2.0], inner_race_hz=[10, 30, 5, 20],
                         outer_race_hz=[0, 0, 0, 0])
    back = read_recording(write_recording(recording(speed=early), tmp_path / "e.h5"))
    t = np.linspace(0.0, 1.999, 301)
    np.testing.assert_allclose(back.speed.speed_at(t), early.speed_at(t), rtol=1e-14)
    assert back.speed.times.tolist() == [0.0, 0.3, 0.7, 2.0]
    constant = read_recording(write_recording(recording(speed=SpeedProfile.constant(7.0, -2.0)),
                                              tmp_path / "c.h5"))
    assert constant.speed.is_constant and constant.speed.n_knots == 1
    assert constant.speed.speed_at(1.5).tolist() == [7.0, -2.0]


def test_a_window_written_again_keeps_its_speed(tmp_path):
    # a part read from a file has knots at its ends and the file's knots inside: not a grid
    path = write_recording(recording(speed=RAMP), tmp_path / "r.h5")
    with open_recording(path) as f:
        part = f.read(start=333, stop=1555)
    again = read_recording(write_recording(part, tmp_path / "part.h5"))
    assert again.speed.times.tolist() == part.speed.times.tolist()
    assert again.speed.inner_race_hz.tolist() == part.speed.inner_race_hz.tolist()
    assert again.condition == part.condition


def test_partial_read_rebases_the_speed(tmp_path):
    path = write_recording(recording(speed=RAMP), tmp_path / "r.h5")
    with open_recording(path) as f:
        part = f.read(start=500, stop=1500)
    np.testing.assert_allclose(part.speed.speed_at([0.0, 1.0]), RAMP.speed_at([0.5, 1.5]),
                               rtol=1e-14)
    assert part.condition.inner_race_hz == pytest.approx(15.0, rel=1e-12)


def test_identity_and_channel_attributes_round_trip(tmp_path):
    chans = [Channel(name="a", unit="g", axis="radial", sensitivity=0.0102, antialias_hz=20e3),
             Channel(name="b", unit="m/s^2", location="casing")]
    rec = recording(channels=chans, asset="engine-7", measurement_point="#3 bearing",
                    start_time=datetime(2026, 3, 1, 6, 0, tzinfo=UTC), metadata={"rig": "r1"})
    path = write_recording(rec, tmp_path / "r.h5")
    with h5py.File(path) as f:
        assert f["metadata"].attrs["asset"] == "engine-7"
        assert f["metadata"].attrs["measurement_point"] == "#3 bearing"
        assert np.isnan(f["data"].attrs["sensitivities"][1])
    back = read_recording(path)
    assert back.channels == tuple(chans)
    assert (back.asset, back.measurement_point) == ("engine-7", "#3 bearing")
    assert back.start_time == rec.start_time and dict(back.metadata) == {"rig": "r1"}


def test_a_file_without_the_new_content_reads_as_before(tmp_path):
    rec = read_recording(write_valid_h5(tmp_path / "old.h5"))
    assert rec.speed is None and rec.asset is None and rec.measurement_point is None
    assert rec.channels[0] == Channel(name="a", unit="g")
    assert rec.condition.inner_race_rpm == pytest.approx(1000.0, rel=1e-15)


def test_xarray_reads_a_written_recording(tmp_path):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    rec = recording(speed=RAMP, asset="engine-7")
    path = write_recording(rec, tmp_path / "r.h5")
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds["data"].dims == ("channel", "time")
        assert ds["channel"].values.tolist() == ["a", "b"]
        assert "time" not in ds.coords and ds.sizes["time"] == N  # a dimension only
        np.testing.assert_array_equal(ds["data"].values, rec.data)
        timed = ds.assign_coords(time=np.arange(ds.sizes["time"]) / ds.attrs["fs"])
        np.testing.assert_array_equal(timed["time"].values, rec.times())
        assert ds["speed"].dims == ("race", "speed_time")
        assert ds["race"].values.tolist() == ["inner_race", "outer_race"]
        np.testing.assert_allclose(ds["speed"].sel(race="inner_race").values / 60,
                                   RAMP.inner_race_hz, rtol=1e-15)
    with h5py.File(path) as f:
        assert f["time"].id.get_storage_size() == 0  # the time scale stores nothing
    # the in-memory twin says the same
    da = read_recording(path).to_xarray()
    np.testing.assert_array_equal(da.values, rec.data)


def test_speed_covering_within_one_of_its_samples_is_held(tmp_path):
    # 100 data samples at 1 kHz: the last is at 0.099 s
    rpm = np.array([[600.0, 1200.0], [0.0, 0.0]])
    path = with_content(tmp_path / "h.h5", speed=(rpm, {"fs": 20.0, "units": "rpm"}))
    speed = read_recording(path).speed  # samples at 0 and 0.05 s, held to 0.1 s
    assert speed.sample_rate == pytest.approx(20.0)
    np.testing.assert_allclose(speed.speed_at([0.025, 0.05, 0.099]) * 60, [[900, 1200, 1200],
                                                                           [0, 0, 0]])
    path = with_content(tmp_path / "s.h5", speed=(rpm, {"fs": 25.0, "units": "rpm"}))
    with pytest.raises(RecordingError, match=r"reach 0.04 s \(held to 0.08 s\) but the last "
                                             r"data sample is at 0.099 s"):
        read_recording(path)
    one = with_content(tmp_path / "c.h5", speed=(rpm[:, :1], {"fs": 1.0, "units": "rpm"}))
    assert read_recording(one).speed.is_constant


def test_sign_change_is_read_and_stated(tmp_path, caplog):
    rpm = np.array([[600.0, -600.0], [0.0, 0.0]])
    path = with_content(tmp_path / "s.h5", speed=(rpm, {"fs": 1 / 0.099, "units": "rpm"}))
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        rec = read_recording(path)
    assert rec.speed.changes_sign
    assert "inner race speed changes sign at 0.0495 s" in caplog.text


def test_condition_that_disagrees_with_speed_is_stated(tmp_path, caplog):
    path = with_content(tmp_path / "s.h5",
                        speed=(np.array([[900.0, 900.0], [0, 0]]), {"fs": 10.0, "units": "rpm"}))
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        rec = read_recording(path)
    assert rec.condition.inner_race_rpm == pytest.approx(900.0)
    assert "gives the inner race 1000 rpm but the mean of /speed is 900 rpm" in caplog.text


def pulses(rate, start=0.01, stop=0.1):
    return np.arange(start, stop + 1e-9, 1.0 / rate)


def test_tacho_pulses_become_speed(tmp_path):
    path = with_content(tmp_path / "t.h5",
                        **{"tacho": (None, {}),
                           "tacho/inner_race": (pulses(50.0), {"pulses_per_rev": 2}),
                           "tacho/outer_race": (pulses(30.0, 0.005), {"pulses_per_rev": 1,
                                                                      "sign": -1})})
    rec = read_recording(path)
    np.testing.assert_allclose(rec.speed.speed_at([0.0, 0.05, 0.099]),
                               [[25.0] * 3, [-30.0] * 3], rtol=1e-9)
    assert rec.condition.inner_race_rpm == pytest.approx(1500.0, rel=1e-9)


def test_tacho_that_disagrees_with_the_condition_is_stated(tmp_path, caplog):
    path = with_content(tmp_path / "t.h5",
                        **{"tacho": (None, {}),
                           "tacho/inner_race": (pulses(20.0), {"pulses_per_rev": 1})})
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        rec = read_recording(path)
    assert rec.condition.inner_race_rpm == pytest.approx(1200.0, rel=1e-9)
    assert "gives the inner race 1000 rpm but the mean of /tacho is 1200 rpm" in caplog.text


@pytest.mark.parametrize(("off", "warned"), [(2e-6, False), (5e-5, False), (1e-3, True)])
def test_a_tacho_is_warned_of_only_where_it_differs_in_a_way_that_matters(tmp_path, caplog,
                                                                            off, warned):
    path = with_content(tmp_path / "t.h5",
                        **{"tacho": (None, {}),
                           "tacho/inner_race": (pulses(1000.0 / 60.0 * (1 + off), stop=1.0),
                                                {"pulses_per_rev": 1})})
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        read_recording(path)
    assert ("gives the inner race 1000 rpm but the mean of /tacho is 1001 rpm" in caplog.text
            if warned else caplog.text == "")


def test_tacho_of_one_race_keeps_the_other_constant(tmp_path):
    path = with_content(tmp_path / "t.h5",
                        **{"tacho": (None, {}),
                           "tacho/outer_race": (pulses(40.0), {"pulses_per_rev": 1})})
    rec = read_recording(path)  # inner race 1000 rpm from /operating_condition
    np.testing.assert_allclose(rec.speed.speed_at([0.0, 0.099]),
                               [[1000 / 60] * 2, [40.0] * 2], rtol=1e-9)


@pytest.mark.parametrize("content, match", BAD_SPEED.values(), ids=BAD_SPEED.keys())
def test_bad_speed_and_tacho_give_one_line_errors(tmp_path, content, match):
    path = with_content(tmp_path / "bad.h5", **content)
    with pytest.raises(RecordingError, match="bad.h5") as info:
        read_recording(path)
    assert match in str(info.value)
    assert "\n" not in str(info.value)


BAD_META = {
    "asset number": ({"asset": 5}, "/metadata attribute 'asset' must be a non-empty string"),
    "point empty": ({"measurement_point": " "}, "'measurement_point' must be a non-empty"),
    "sensitivity negative": ({"data.sensitivities": np.array([-1.0, 1.0])},
                             "sensitivity must be a positive"),
    "sensitivity count": ({"data.sensitivities": np.array([1.0])},
                          "2 channel(s) but 1 sensitivities"),
    "antialias text": ({"data.antialias_hz": np.array([b"x", b"y"])}, "must hold numbers"),
    "axes count": ({"data.axes": np.array(["x", "y", "z"], dtype=h5py.string_dtype())},
                   "2 channel(s) but 3 axes"),
}


@pytest.mark.parametrize("attrs, match", BAD_META.values(), ids=BAD_META.keys())
def test_bad_identity_and_channel_attributes(tmp_path, attrs, match):
    path = write_valid_h5(tmp_path / "bad.h5")
    with h5py.File(path, "a") as f:
        for key, value in attrs.items():
            where, _, name = key.rpartition(".")
            target = f[where] if where else f.require_group("metadata")
            target.attrs[name] = value
    with pytest.raises(RecordingError) as info:
        read_recording(path)
    assert match in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("name, shape, attrs", [
    ("speed", (2, 10**9), {"fs": 1e9, "units": "rpm"}),
    ("tacho/inner_race", (2 * 10**9,), {"pulses_per_rev": 1}),
])
def test_a_huge_declared_speed_or_tacho_is_refused_before_reading(tmp_path, monkeypatch, name,
                                                                 shape, attrs):
    # chunked and holding only its fill value: 16 GB declared in a few KB of file, which
    # h5py would allocate whole (the kernel killed inspect and diagnose)
    from cmtool import _validation

    monkeypatch.setattr(_validation, "physical_memory", lambda: 8 * 2**30)  # any machine alike
    path = write_valid_h5(tmp_path / "s.h5")
    with h5py.File(path, "a") as f:
        ds = f.create_dataset(name, shape=shape, chunks=(1,) * (len(shape) - 1) + (65536,),
                              dtype=np.float64, fillvalue=1000.0)
        for k, v in attrs.items():
            ds.attrs[k] = v
    assert path.stat().st_size < 100_000
    where = "'/speed'" if name == "speed" else "/tacho/inner_race"
    with pytest.raises(RecordingError, match=rf"^s\.h5: {where} of shape \({shape[0]},.* cannot "
                                             r"be read whole: it would take 59\.6 GiB of "
                                             r"memory, more than 4 GiB \(50% of this "
                                             r"machine's 8 GiB\)"):
        open_recording(path)
