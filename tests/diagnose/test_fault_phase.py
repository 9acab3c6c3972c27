"""Diagnosis at varying race speeds: every family read on its fault phase (order tracking)."""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest
from scipy import signal

from cmtool import Channel, OperatingCondition, Recording, get_bearing
from cmtool.cli import main
from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.exceptions import InvalidParameterError
from cmtool.io import write_recording
from cmtool.speed import SpeedProfile
from cmtool.synth import MeasurementChain, Resonance, impulse_signal

from .conftest import TEST_SEED, scaled

FS = 25_600.0
T = 8.0


def _ramp(inner_rpm, outer_rpm, outer_stop=T):
    """Both races from 40 % to 100 % of their top speed, the outer one done by ``outer_stop``."""
    times = np.array([0.0, outer_stop, T]) if outer_stop < T else np.array([0.0, T])
    inner = np.interp(times, [0.0, T], [0.4 * inner_rpm, inner_rpm])
    outer = np.interp(times, [0.0, outer_stop, T], [0.4 * outer_rpm, outer_rpm, outer_rpm])
    return SpeedProfile.from_rpm(times, inner, outer)


@functools.lru_cache(maxsize=16)
def runup(fault, outer_rpm=0.0, outer_stop=T, *, snr_db=5.0, slip=0.01, seed=TEST_SEED + 500):
    """A run-up recording that carries its speed profile."""
    b = get_bearing("skf-6205")
    speed = _ramp(2400.0, outer_rpm, outer_stop)
    src = impulse_signal(b, speed, fault, fs=FS, duration=T, width=0.5e-3, slip=slip, rng=seed)
    chain = MeasurementChain(resonances=(Resonance(6500.0, 0.04),), snr_db=snr_db)
    x = chain.apply(src, FS, speed, rng=seed + 1)
    return Recording(data=x[None], fs=FS, channels=[Channel(name="acc0", unit="m/s^2")],
                     bearing=b, speed=speed)


def at_mean_speed(r):
    """The same samples with only the mean speeds (what a file without /speed says)."""
    return Recording(data=r.data, fs=r.fs, channels=r.channels, bearing=r.bearing,
                     condition=r.condition)


@pytest.mark.parametrize("fault,outer_rpm,outer_stop", [
    ("outer_race", 0.0, T), ("inner_race", 0.0, T), ("rolling_element", 0.0, T),
    ("outer_race", -1500.0, 5.0), ("inner_race", 1200.0, 3.0), ("rolling_element", -1000.0, T),
])
def test_run_up_is_diagnosed_on_the_fault_phase(fault, outer_rpm, outer_stop):
    res = diagnose(runup(fault, outer_rpm, outer_stop))
    assert str(res.fault) == fault, res.summary()
    ev = res.evidence_for(fault)
    assert ev.domain == "fault phase"
    assert res.speed is not None
    assert any("read on" in n and "fault phase" in n for n in res.notes)
    assert res.severity.defect_width_mm is None  # one contact speed is needed for a width


def test_healthy_run_up_claims_no_fault():
    for outer in (0.0, -1500.0):
        res = diagnose(runup("healthy", outer, 5.0))
        assert not res.is_faulty, res.summary()


def test_a_smooth_vibration_that_grows_with_the_speed_is_not_impulsive():
    """Waviness-like: Gaussian noise whose level follows speed^2, modulated on the BPFI phase.

    Over the whole run-up its envelope power changes 40 times, which alone reads as an
    excess kurtosis of 1.4: the impulsiveness is read piece by piece.
    """
    from cmtool.bearing import fault_phase

    b = get_bearing("skf-6205")
    speed = _ramp(2400.0, 0.0)
    t = np.arange(int(T * FS)) / FS
    rng = np.random.default_rng(TEST_SEED + 510)
    level = (speed.speed_at(t)[0] / speed.speed_at(t)[0].max()) ** 2
    phase = fault_phase(b, speed, "bpfi", t)
    carrier = signal.sosfiltfilt(signal.butter(4, [5_000, 8_000], "bandpass", fs=FS,
                                               output="sos"), rng.standard_normal(t.size))
    x = level * carrier * (1.0 + 0.2 * np.cos(2 * np.pi * phase)) \
        + 0.05 * rng.standard_normal(t.size)
    rec = Recording(data=x[None], fs=FS, channels=[Channel(name="acc0", unit="m/s^2")],
                    bearing=b, speed=speed)
    res = diagnose(rec)
    ev = res.evidence_for("inner_race")
    assert ev.domain == "fault phase" and ev.kurtosis < 0.5  # 1.6 over the whole record
    assert not res.is_faulty, res.summary()


def test_the_constant_speed_reading_smears_the_run_up():
    """The reason for order tracking: at the mean speed the same samples show no family."""
    r = runup("outer_race")
    assert str(diagnose(at_mean_speed(r)).fault) != "outer_race"
    assert str(diagnose(r).fault) == "outer_race"


def test_fault_line_sits_at_its_orders_on_a_noiseless_run_up():
    r = runup("outer_race", -1500.0, 5.0, snr_db=200.0, slip=0.0)
    ev = diagnose(r).evidence_for("outer_race")
    fifth = ev.harmonics[4]
    assert abs(fifth.found_hz / ev.expected_hz - 5.0) <= 5.0 * 5e-4  # order 5 within 0.05 %
    assert abs(ev.scale - 1.0) <= 5e-4


def test_a_constant_profile_is_the_constant_speed_diagnosis():
    r = runup("outer_race")
    const = at_mean_speed(r)
    c = const.condition
    flat = SpeedProfile.constant(c.inner_race_hz, c.outer_race_hz)
    a = diagnose(const).to_dict()
    b = diagnose(const, speed=flat).to_dict()
    assert b["metadata"].pop("speed_range_hz")
    assert a == b


def test_verdict_does_not_follow_the_scale_on_the_fault_phase():
    r = runup("inner_race", 1200.0, 3.0)
    ref = diagnose(r)
    for factor in (1e-6, 1e6):
        s = scaled(r, factor)
        s = Recording(data=s.data, fs=s.fs, channels=s.channels, bearing=s.bearing,
                      speed=r.speed)
        out = diagnose(s)
        assert out.fault == ref.fault
        assert math.isclose(out.confidence, ref.confidence, rel_tol=1e-6, abs_tol=1e-9)


def test_a_line_that_nearly_stops_cannot_be_tracked():
    r = runup("outer_race")
    slow = SpeedProfile.from_rpm([0.0, 1.0, T], [2400.0, 60.0, 2400.0])
    res = diagnose(r, speed=slow)
    assert str(res.fault) == "inconclusive"
    assert any("cannot be tracked" in n for n in res.notes)


@pytest.mark.parametrize(("inner", "outer", "at"), [
    ([2400.0, -2400.0], [0.0, 0.0], "4 s"),          # a race reversing: both means 0
    ([2400.0, 1200.0], [1200.0, 2400.0], "4 s"),     # races crossing: relative mean 0
    ([2400.0, 2400.0, -600.0], [0.0, 0.0, 0.0], "7.2 s"),
])
def test_a_relative_speed_that_changes_sign_is_inconclusive_naming_when(inner, outer, at):
    # a reversal was refused as "both race speeds 0", a crossing called "the races do not turn
    # relative to each other": both false of the profile
    times = np.linspace(0.0, T, len(inner))
    res = diagnose(runup("outer_race"), speed=SpeedProfile.from_rpm(times, inner, outer))
    assert str(res.fault) == "inconclusive"
    assert res.notes[-1].startswith(f"inconclusive: the races' relative speed changes sign at "
                                    f"{at}: every fault line passes through zero")
    assert res.condition.inner_race_hz - res.condition.outer_race_hz > 0  # the speeds before


def test_a_profile_that_does_not_cover_the_recording_is_refused():
    with pytest.raises(InvalidParameterError, match="spans 0-2 s"):
        diagnose(runup("outer_race"), speed=SpeedProfile.from_rpm([0.0, 2.0], [1000.0, 1200.0]))
    with pytest.raises(TypeError, match="SpeedProfile"):
        diagnose(runup("outer_race"), speed=[1.0, 2.0])


def test_too_long_for_order_tracking_is_inconclusive(tmp_path):
    path = tmp_path / "runup.h5"
    write_recording(runup("outer_race"), path)
    res = diagnose(path, config=DiagnosisConfig(max_memory_samples=100_000))
    assert str(res.fault) == "inconclusive"
    assert any("diagnose it in parts" in n for n in res.notes)


def test_a_speed_change_without_a_profile_is_inconclusive():
    """Shaft harmonics that move 20 -> 40 Hz while the recording says 30 Hz."""
    rng = np.random.default_rng(TEST_SEED + 600)
    fs, dur = 20_000.0, 10.0
    t = np.arange(int(fs * dur)) / fs
    phase = 20.0 * t + 20.0 * t * t / (2 * dur)
    x = sum(np.cos(2 * np.pi * h * phase + rng.uniform(0, 2 * np.pi)) / h for h in range(1, 11))
    x = x + rng.normal(0.0, 1.0, t.size)
    rec = Recording(data=x[None], fs=fs, channels=[Channel(name="acc0", unit="m/s^2")],
                    bearing=get_bearing("skf-6205"), condition=OperatingCondition.from_rpm(1800))
    res = diagnose(rec)
    assert str(res.fault) == "inconclusive"
    assert any("speed is not constant" in n for n in res.notes)
    # the same harmonics at a constant 30 Hz hold still: no such note
    x = sum(np.cos(2 * np.pi * h * 30.0 * t + rng.uniform(0, 2 * np.pi)) / h
            for h in range(1, 11)) + rng.normal(0.0, 1.0, t.size)
    res = diagnose(Recording(data=x[None], fs=fs, channels=rec.channels, bearing=rec.bearing,
                             condition=rec.condition))
    assert not any("speed is not constant" in n for n in res.notes)


def test_a_speed_change_seen_on_any_channel_makes_it_inconclusive_in_either_order():
    """Moving shaft harmonics on one channel, line-free noise on the other."""
    rng = np.random.default_rng(TEST_SEED + 601)
    fs, dur = 20_000.0, 10.0
    t = np.arange(int(fs * dur)) / fs
    phase = 20.0 * t + 20.0 * t * t / (2 * dur)
    moving = sum(np.cos(2 * np.pi * h * phase + rng.uniform(0, 2 * np.pi)) / h
                 for h in range(1, 11)) + rng.normal(0.0, 1.0, t.size)
    noise = rng.normal(0.0, 1.0, t.size)
    for data, names in (((noise, moving), ("quiet", "lines")),
                        ((moving, noise), ("lines", "quiet"))):
        rec = Recording(data=np.stack(data), fs=fs,
                        channels=[Channel(name=c, unit="m/s^2") for c in names],
                        bearing=get_bearing("skf-6205"),
                        condition=OperatingCondition.from_rpm(1800))
        res = diagnose(rec)
        assert str(res.fault) == "inconclusive", names
        assert any("speed is not constant" in n and "'lines'" in n for n in res.notes), names


def test_cli_speed_profile(tmp_path, capsys):
    r = runup("outer_race", -1500.0, 5.0)
    path = tmp_path / "runup.h5"
    write_recording(at_mean_speed(r), path)
    csv = tmp_path / "speed.csv"
    knots = r.speed
    csv.write_text("t_s,inner_rpm,outer_rpm\n" + "".join(
        f"{float(t)!r},{float(a)!r},{float(b)!r}\n"
        for t, a, b in zip(knots.times, knots.inner_race_hz * 60, knots.outer_race_hz * 60,
                           strict=True)))
    assert main(["diagnose", str(path), "--speed-profile", str(csv), "--json", "--jobs",
                 "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["fault"] == "outer_race"
    assert {e["domain"] for e in out["evidence"]} == {"fault phase"}
    ev = next(e for e in out["evidence"] if e["fault"] == "outer_race")
    assert [round(h["order"]) for h in ev["harmonics"]] == [1, 2, 3, 4, 5]


@pytest.mark.parametrize("text,message", [
    ("", "is empty"),
    ("time,rpm\n0,1\n", "must start with the header"),
    ("t_s,inner_rpm\n", "no knot"),
    ("t_s,inner_rpm\n0,fast\n", "Line 2 .* is not a number"),
    ("t_s,inner_rpm\n0,1000,3\n", "Line 2 .* has 3 field"),
    ("t_s,inner_rpm\n1,1000\n0,1200\n", "increasing"),
    ("t_s,inner_rpm\n0,nan\n", "finite|NaN"),
    # an extra column was ignored: a misspelt outer_rpm left the outer race still
    ("t_s,inner_rpm,outer_rmp\n0,1000,625\n", "unknown column\\(s\\) 'outer_rmp'"),
    ("t_s,inner_rpm,outer_rpm,load_n\n0,1000,625,300\n", "unknown column\\(s\\) 'load_n'"),
])
def test_cli_bad_speed_profile_is_one_line_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "rec.h5"
    write_recording(at_mean_speed(runup("outer_race")), path)
    csv = tmp_path / "speed.csv"
    csv.write_text(text)
    assert main(["diagnose", str(path), "--speed-profile", str(csv)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert __import__("re").search(message, err), err


def test_cli_speed_profile_and_rpm_conflict(tmp_path, capsys):
    csv = tmp_path / "speed.csv"
    csv.write_text("t_s,inner_rpm\n0,1000\n")
    assert main(["diagnose", "x.h5", "--speed-profile", str(csv), "--inner-rpm", "100"]) == 2
    assert "give one of them" in capsys.readouterr().err


def test_plots_at_varying_speed():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cmtool.diagnose import order_map
    from cmtool.plotting import plot_order_map

    r = runup("outer_race", -1500.0, 5.0)
    res = diagnose(r)
    ax = res.plot()
    assert "Order of the BPFO phase" in ax.get_xlabel()
    assert ax.figure.axes[1].get_ylabel() == "Speed [rpm]"
    plt.close(ax.figure)
    fig, ax = plt.subplots()
    m = order_map(r, res)
    assert m.line == "BPFO" and m.db.shape == (m.times.size, m.orders.size)
    # the defect's line stays at order 1 through the run-up
    one = np.argmin(np.abs(m.orders - 1.0))
    assert np.median(m.db[:, one]) > 6.0
    plot_order_map(m, ax)
    assert "Order" in ax.get_ylabel()
    plt.close(fig)


def test_the_order_map_is_read_only_in_its_copies_too():
    import copy
    import pickle

    from cmtool.diagnose import order_map

    r = runup("outer_race", -1500.0, 5.0)
    m = order_map(r, diagnose(r))
    for out in (m, pickle.loads(pickle.dumps(m)), copy.deepcopy(m), copy.copy(m)):
        assert out.fault == m.fault and out.band_hz == m.band_hz
        for name in ("times", "orders", "db"):
            np.testing.assert_array_equal(getattr(out, name), getattr(m, name))
            with pytest.raises(ValueError, match="read-only"):
                getattr(out, name)[0] = 0.0


def test_the_order_map_uses_the_bearing_diagnosed():
    from cmtool.diagnose import order_map

    r = runup("outer_race", -1500.0, 5.0)
    bare = Recording(data=r.data, fs=r.fs, channels=r.channels, speed=r.speed)  # no bearing
    res = diagnose(bare, bearing=r.bearing)
    m = order_map(bare, res)
    reference = order_map(r, diagnose(r))
    np.testing.assert_array_equal(m.db, reference.db)


@pytest.mark.parametrize("kwargs,name", [
    ({"cycles": 0}, "cycles"), ({"cycles": -3}, "cycles"), ({"cycles": 2.5}, "cycles"),
    ({"cycles": True}, "cycles"), ({"cycles": "8"}, "cycles"), ({"max_order": 0.0}, "max_order"),
    ({"max_order": -1.0}, "max_order"), ({"max_order": 0.25}, "max_order"),
    ({"max_order": math.nan}, "max_order"),
])
def test_the_order_map_refuses_bad_options_by_name(kwargs, name):
    from cmtool.diagnose import order_map

    r = runup("outer_race", -1500.0, 5.0)
    res = diagnose(r)
    with pytest.raises(InvalidParameterError, match=f"'{name}'"):
        order_map(r, res, **kwargs)
    with pytest.raises(TypeError, match="recording must be a Recording"):
        order_map(None, res)


def test_an_untrackable_line_is_named_as_the_user_reads_it():
    # the note said "the TWO_BSF rate falls ...", the code's name of the line
    from .conftest import recording

    res = diagnose(recording("outer_race"), speed=SpeedProfile.from_rpm([0.0, 4.0],
                                                                        [60.0, 1500.0]))
    assert res.fault == "inconclusive"
    assert any("the 2xBSF rate falls to 8 % of its mean" in n for n in res.notes)
    assert not any("TWO_BSF" in n for n in res.notes)
