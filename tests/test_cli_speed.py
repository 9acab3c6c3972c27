"""CLI: speed ranges in ``inspect``, ``frequencies --orders`` and the identity flags."""

import json
from datetime import UTC, datetime

import h5py
import numpy as np
import pytest

from cmtool import Channel, Recording, SpeedProfile, get_bearing
from cmtool.io import read_recording, write_recording

from badfiles import write_valid_h5
from cli_helpers import assert_one_line_error, run
from speedfiles import BAD_SPEED, tacho, with_content


@pytest.fixture
def speed_file(tmp_path):
    speed = SpeedProfile.from_rpm(np.arange(11.0), np.linspace(400, 1000, 11),
                                  np.linspace(-250, -625, 11))
    rec = Recording(data=np.zeros((1, 10_000)), fs=1000.0,
                    channels=[Channel(name="acc", unit="g", axis="radial", sensitivity=0.0102)],
                    speed=speed, bearing=get_bearing("nu1004"), asset="engine-7",
                    measurement_point="#3 radial",
                    start_time=datetime(2026, 3, 1, 6, tzinfo=UTC))
    return write_recording(rec, tmp_path / "run-up.h5")


def test_inspect_shows_each_race_speed_range(capsys, speed_file):
    code, out, _ = run(capsys, "inspect", str(speed_file))
    assert code == 0
    assert "inner race         400 -> 1000       rpm (mean 700)" in out
    assert "outer race        -250 -> -625       rpm (mean -437.5)" in out
    assert "asset: engine-7" in out and "measurement point: #3 radial" in out
    assert "start time: 2026-03-01T06:00:00+00:00" in out
    assert "(axis radial, sensitivity 0.0102 V/SI unit)" in out
    assert "expected fault frequencies (at the mean speeds)" in out
    code, out, _ = run(capsys, "inspect", str(speed_file), "--json")
    info = json.loads(out)
    assert info["speed"]["inner_race"]["min_rpm"] == pytest.approx(400.0)
    assert info["speed"]["outer_race"]["start_rpm"] == pytest.approx(-250.0)
    assert info["speed"]["outer_race"]["end_rpm"] == pytest.approx(-625.0)
    assert info["speed"]["outer_race"]["mean_rpm"] == pytest.approx(-437.5)
    assert info["asset"] == "engine-7" and info["channels"][0]["axis"] == "radial"


def test_inspect_tells_a_run_up_from_a_run_down(capsys, tmp_path):
    # "-625 .. -200 rpm" was printed for an outer race running from -200 to -625 rpm and
    # for one running from -625 to -200 rpm alike: a range has no direction
    texts = {}
    for name, outer in (("up", [-200.0, -625.0]), ("down", [-625.0, -200.0])):
        rec = Recording(data=np.zeros((1, 1000)), fs=1000.0, channels=[Channel(name="a", unit="g")],
                        speed=SpeedProfile.from_rpm([0.0, 1.0], [600.0, 600.0], outer))
        code, out, _ = run(capsys, "inspect", str(write_recording(rec, tmp_path / f"{name}.h5")))
        assert code == 0
        texts[name] = out
    assert "outer race        -200 -> -625       rpm (mean -412.5)" in texts["up"]
    assert "outer race        -625 -> -200       rpm (mean -412.5)" in texts["down"]
    assert "not monotonic" not in texts["up"] + texts["down"]


def test_inspect_gives_the_range_of_a_speed_that_turns_back(capsys, tmp_path):
    rec = Recording(data=np.zeros((1, 2000)), fs=1000.0, channels=[Channel(name="a", unit="g")],
                    speed=SpeedProfile.from_rpm([0.0, 1.0, 2.0], [600.0, 1200.0, 600.0],
                                                [0.0, 0.0, 0.0]))
    path = write_recording(rec, tmp_path / "updown.h5")
    code, out, _ = run(capsys, "inspect", str(path))
    assert code == 0
    assert "inner race         600 -> 600        rpm, not monotonic: 600 .. 1200 rpm" in out
    code, out, _ = run(capsys, "inspect", str(path), "--json")
    inner = json.loads(out)["speed"]["inner_race"]
    assert inner["monotonic"] is False and inner["max_rpm"] == pytest.approx(1200.0)


def test_inspect_states_a_sign_change(capsys, caplog, tmp_path):
    path = write_valid_h5(tmp_path / "rev.h5")
    with h5py.File(path, "a") as f:
        d = f.create_dataset("speed", data=[[600.0, -600.0], [0.0, 0.0]])
        d.attrs.update(fs=1 / 0.099, units="rpm")
    code, out, _ = run(capsys, "inspect", str(path))
    assert code == 0
    assert "changes sign at 0.0495 s" in out
    # the reader's warning (caught here: the CLI's own handler writes to the real stderr)
    assert "inner race speed changes sign at 0.0495 s" in caplog.text


def test_inspect_without_speed_is_unchanged(capsys, tmp_path):
    code, out, _ = run(capsys, "inspect", str(write_valid_h5(tmp_path / "old.h5")))
    assert code == 0 and "time-varying" not in out and "asset" not in out


@pytest.mark.parametrize("content, match", BAD_SPEED.values(), ids=BAD_SPEED.keys())
@pytest.mark.parametrize("command", ["inspect", "diagnose"])
def test_bad_speed_and_tacho_are_one_line_errors(capsys, tmp_path, command, content, match):
    path = with_content(tmp_path / "bad.h5", **content)
    code, _, err = run(capsys, command, str(path))
    assert_one_line_error(code, err, match)


@pytest.mark.parametrize("command", ["inspect", "diagnose"])
def test_tacho_pulses_too_close_for_a_float_speed_are_one_line(capsys, tmp_path, command):
    # numpy's "RuntimeWarning: overflow encountered in divide" and its source line came first
    pulses = np.array([0.0, 5e-324, *np.arange(0.01, 0.11, 0.01)])
    path = with_content(tmp_path / "bad.h5", **tacho(pulses))
    code, _, err = run(capsys, command, str(path))
    assert_one_line_error(code, err, "pulses value 0 (0 s) and value 1 (4.94066e-324 s) are too "
                                     "close")


def test_frequencies_orders(capsys):
    args = ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625"]
    code, out, _ = run(capsys, *args, "--orders")
    assert code == 0
    assert "BPFO                              145.376     8.7226    13.9561   +5.3677 phi_i " \
           "-5.3677 phi_o" in out
    code, out, _ = run(capsys, *args, "--orders", "--json")
    orders = json.loads(out)["orders"]
    assert orders["bpfi"]["inner_race"] == pytest.approx(206.707 / (1000 / 60), rel=1e-5)
    assert orders["bpfi"]["own_phase"] == 1.0
    a, b = orders["bpfo"]["phase_coefficients"]
    assert abs(a * 1000 / 60 + b * -625 / 60) == pytest.approx(145.376, rel=1e-5)
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1797",
                       "--orders")
    assert "BPFO" in out and "         -" in out  # the still outer race has no order
    code, out, _ = run(capsys, *args, "--json")
    assert "orders" not in json.loads(out)


def test_convert_sets_identity(capsys, tmp_path):
    csv = tmp_path / "x.csv"
    csv.write_text("a,b\n" + "\n".join(f"{i},{-i}" for i in range(200)))
    out = tmp_path / "x.h5"
    code, _, _ = run(capsys, "convert", str(csv), "-o", str(out), "--fs", "1000",
                     "--asset", "pump-2", "--measurement-point", "NDE axial",
                     "--start-time", "2026-05-04T12:30:00+02:00")
    assert code == 0
    rec = read_recording(out)
    assert (rec.asset, rec.measurement_point) == ("pump-2", "NDE axial")
    assert rec.start_time.isoformat() == "2026-05-04T12:30:00+02:00"


@pytest.mark.parametrize("flags, match", [
    (["--start-time", "yesterday"], "not an ISO 8601 time"),
    (["--asset", " "], "--asset: must not be empty"),
    (["--measurement-point", ""], "--measurement-point: must not be empty"),
    (["--asset", "pump\r1"], "--asset: must not hold control characters (tab, newline, ...): "
                              "'pump\\r1' holds U+000D"),
    (["--measurement-point", "DE\tradial"], "'DE\\tradial' holds U+0009"),
])
def test_convert_bad_identity(capsys, tmp_path, flags, match):
    csv = tmp_path / "x.csv"
    csv.write_text("1\n2\n3\n")
    code, _, err = run(capsys, "convert", str(csv), "-o", str(tmp_path / "x.h5"), "--fs", "10",
                       *flags)
    assert_one_line_error(code, err, match)
    assert not (tmp_path / "x.h5").exists()


def test_simulate_sets_identity(capsys, tmp_path):
    out = tmp_path / "sim.h5"
    code, _, _ = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm", "1000",
                     "--load-n", "300", "--duration-s", "0.05", "--fs", "20000", "--seed", "1",
                     "-o", str(out), "--asset", "rig-1", "--measurement-point", "casing",
                     "--start-time", "2026-01-01T00:00:00")
    assert code == 0
    rec = read_recording(out)
    assert (rec.asset, rec.measurement_point) == ("rig-1", "casing")
    assert rec.start_time == datetime(2026, 1, 1)


def test_a_speed_profile_whose_knot_step_overflows_is_one_line(capsys, tmp_path, sample_dir):
    # numpy's "RuntimeWarning: overflow encountered in subtract" and its source line came first
    profile = tmp_path / "speeds.csv"
    profile.write_text("t_s,inner_rpm,outer_rpm\n-1e308,600,0\n1e308,600,0\n")
    code, _, err = run(capsys, "diagnose", str(sample_dir / "outer_race_co_rotation.h5"),
                       "--speed-profile", str(profile))
    assert_one_line_error(code, err, "speeds.csv': The speed profile's phase overflows")
