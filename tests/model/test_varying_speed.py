"""Time-varying race speeds (issue 12, item 4): ``simulate(..., speed=SpeedProfile)``."""

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from cmtool import OperatingCondition
from cmtool.bearing import fault_phase, fault_phases
from cmtool.dsp import envelope, envelope_order_spectrum
from cmtool.exceptions import InvalidParameterError
from cmtool.io import read_recording, write_recording, write_stream
from cmtool.model import LocalizedDefect, ModelParameters, simulate, simulate_stream
from cmtool.speed import SpeedProfile

# counter-rotating run-up; the condition's speeds are not used with speed=, only its load
RUNUP = SpeedProfile.from_rpm([0.0, 2.0], [300.0, 1000.0], [-200.0, -625.0])
COND = OperatingCondition.from_rpm(1000.0, -625.0, radial_load=300.0)
OUTER = LocalizedDefect(location="outer_race", width=0.5e-3)
BAND = (2000.0, 8000.0)  # around the transfer path's resonance


@pytest.fixture(scope="module")
def runup(nu1004):
    return simulate(nu1004, COND, OUTER, duration=2.0, fs=20000.0, rng=0, speed=RUNUP)


def test_runup_envelope_is_order_one_of_the_fault_phase(runup, nu1004):
    x = runup.casing_acceleration[0]
    tracked = envelope_order_spectrum(x, runup.fs,
                                      lambda t: fault_phase(nu1004, RUNUP, "bpfo", t),
                                      band=BAND)
    # order 1 (its sidebands at +-0.072 orders are the outer race's turns through the load
    # zone, as strong: the slip spreads the line by 1 %)
    assert tracked.peak_near(1.0, 0.03).freq == pytest.approx(1.0, abs=0.006)
    # on the phase of the mean speed the line is smeared over the run-up
    mean_bpfo = fault_phases(nu1004, runup.condition, [0.0]).frequencies["bpfo"][0]
    smeared = envelope_order_spectrum(x, runup.fs, lambda t: mean_bpfo * t, band=BAND)
    assert tracked.peak_near(1.0, 0.05).amplitude > 1.5 * smeared.peak_near(1.0, 0.05).amplitude


def test_impact_intervals_follow_the_instantaneous_fault_frequency(runup, nu1004):
    # the strongest envelope sample of each fault cycle is an impact; at two points of
    # the ramp the interval between impacts is 1 / BPFO(t) there (slip 1 %)
    env = envelope(runup.casing_acceleration[0], runup.fs, band=BAND)
    cycle = np.floor(np.abs(fault_phase(nu1004, RUNUP, "bpfo", runup.t))).astype(int)
    starts = np.flatnonzero(np.diff(cycle)) + 1
    impacts = np.array([a + np.argmax(env[a:b]) for a, b in zip(starts[:-1], starts[1:],
                                                                 strict=True)])
    times = runup.t[impacts]
    mids = 0.5 * (times[1:] + times[:-1])
    bpfo = np.abs(fault_phases(nu1004, RUNUP, mids, lines=["bpfo"]).frequencies["bpfo"])
    intervals = []
    for at in (0.3, 1.7):
        near = np.abs(mids - at) < 0.1
        intervals.append(np.median(np.diff(times)[near]))
        assert np.median(np.diff(times)[near] * bpfo[near]) == pytest.approx(1.0, rel=0.03)
    assert intervals[0] > 2.0 * intervals[1]  # the impacts speed up with the races


def test_result_carries_the_profile_and_the_mean_speeds(runup):
    assert runup.speed is RUNUP
    assert_allclose([runup.condition.inner_race_rpm, runup.condition.outer_race_rpm],
                    [650.0, -412.5])
    assert runup.condition.radial_load == 300.0
    rec = runup.to_recording()
    assert rec.speed is RUNUP
    assert_allclose(rec.condition.inner_race_rpm, 650.0)


def test_the_repr_is_one_line_naming_the_run_not_its_arrays(runup):
    # the generated repr printed every array and every input (about 16 kB per 1000 samples)
    text = repr(runup)
    assert text == ("<SimulationResult nu1004, outer_race, 40000 samples, fs 20000 Hz, 2 s, "
                    "inner 300..1000 rpm, outer -625..-200 rpm, 300 N, dt 5 us>")
    still = simulate(runup.bearing, COND, duration=0.01, fs=20000.0, rng=0)
    assert repr(still) == ("<SimulationResult nu1004, none, 200 samples, fs 20000 Hz, 0.01 s, "
                           "inner 1000 rpm, outer -625 rpm, 300 N, dt 5 us>")


def test_truth_holds_the_phases_at_the_knots(runup, nu1004):
    import json

    truth = runup.truth()
    json.dumps(truth)  # JSON-safe
    assert truth["phase_times_s"] == [0.0, 2.0]
    assert_allclose(truth["inner_race_phase_rev"], [0.0, 650.0 / 60.0 * 2.0])
    assert_allclose(truth["outer_race_phase_rev"], [0.0, -412.5 / 60.0 * 2.0])
    assert_allclose(truth["fault_phase_cycles"], fault_phase(nu1004, RUNUP, "bpfo", [0.0, 2.0]))
    assert_allclose(truth["cage_phase_rev"],
                    runup.params.cage_angle / (2 * np.pi)
                    + fault_phase(nu1004, RUNUP, "ftf", [0.0, 2.0]))
    lo, hi = truth["fault_frequency_range_hz"]
    assert hi / lo == pytest.approx(1625.0 / 500.0)  # BPFO follows the relative speed


def test_many_knots_give_evenly_spaced_phase_times(nu1004):
    t = np.linspace(0.0, 0.2, 2000)
    speed = SpeedProfile.from_rpm(t, 1000.0 + 100.0 * np.sin(40.0 * t), np.full(t.size, -625.0))
    res = simulate(nu1004, COND, OUTER, duration=0.2, fs=20000.0, rng=0, speed=speed)
    truth = res.truth()
    assert len(truth["phase_times_s"]) == 513
    assert_allclose(truth["fault_phase_cycles"],
                    fault_phase(nu1004, speed, "bpfo", truth["phase_times_s"]))


@pytest.mark.parametrize("params", [ModelParameters(snr_db=20.0), ModelParameters.paper()],
                         ids=["realistic", "paper"])
def test_constant_profile_is_the_constant_speed_result_bit_for_bit(nu1004, params):
    constant = SpeedProfile.from_rpm([0.0, 0.5], [1000.0, 1000.0], [-625.0, -625.0])
    other = OperatingCondition.from_rpm(3000.0, 10.0, radial_load=300.0)  # speeds ignored
    a = simulate(nu1004, COND, OUTER, duration=0.1, fs=20000.0, rng=2, params=params)
    b = simulate(nu1004, other, OUTER, duration=0.1, fs=20000.0, rng=2, params=params,
                 speed=constant)
    assert_array_equal(a.casing_acceleration, b.casing_acceleration)
    assert_array_equal(a.displacement, b.displacement)
    stream = simulate_stream(nu1004, other, OUTER, duration=0.1, fs=20000.0, rng=2,
                             params=params, speed=constant)
    assert_array_equal(np.concatenate(list(stream.blocks()), axis=1), a.casing_acceleration)


@pytest.mark.parametrize("params", [ModelParameters(unbalance_inner=5.0, unbalance_outer=3.0),
                                    ModelParameters.paper(slip=0.01, unbalance_inner=5.0)],
                         ids=["realistic", "paper"])
@pytest.mark.parametrize("location", ["inner_race", "outer_race", "rolling_element"])
def test_varying_kernels_reduce_to_the_constant_ones(nu1004, params, location):
    # a profile that changes by 1e-13 runs the time-varying path (angles from the profile,
    # slip integrated over the steps): it gives the constant-speed signal to round-off
    speed = SpeedProfile.from_rpm([0.0, 0.3], [1000.0, 1000.0 * (1 + 1e-13)], [-625.0, -625.0])
    assert not speed.is_constant
    defect = LocalizedDefect(location=location, width=0.4e-3)
    a = simulate(nu1004, COND, defect, duration=0.3, fs=20000.0, rng=3, params=params)
    b = simulate(nu1004, COND, defect, duration=0.3, fs=20000.0, rng=3, params=params,
                 speed=speed)
    assert b.time_step == a.time_step
    peak = np.max(np.abs(a.casing_acceleration))
    assert_allclose(b.casing_acceleration, a.casing_acceleration, rtol=0, atol=1e-8 * peak)


def test_stream_gives_the_whole_result_and_the_file_round_trips(nu1004, tmp_path):
    speed = SpeedProfile.from_rpm([0.0, 0.2, 0.4], [300.0, 800.0, 1000.0],
                                  [-200.0, -200.0, -625.0])
    kw = dict(duration=0.4, fs=20000.0, rng=1, params=ModelParameters(snr_db=20.0),
              speed=speed)
    whole = simulate(nu1004, COND, OUTER, **kw)
    stream = simulate_stream(nu1004, COND, OUTER, **kw)
    write_stream(stream, tmp_path / "s.h5")
    write_recording(whole.to_recording(), tmp_path / "w.h5")
    for name in ("s.h5", "w.h5"):
        rec = read_recording(tmp_path / name)
        assert_array_equal(rec.data, whole.casing_acceleration)
        assert_array_equal(rec.speed.times, speed.times)
        assert_allclose(rec.speed.inner_race_hz, speed.inner_race_hz, rtol=1e-15)
        assert_allclose(rec.speed.outer_race_hz, speed.outer_race_hz, rtol=1e-15)
        assert_allclose(rec.condition.inner_race_rpm, whole.condition.inner_race_rpm)
        assert_allclose(rec.condition.outer_race_rpm, whole.condition.outer_race_rpm)
        assert_allclose(rec.truth["fault_phase_cycles"], whole.truth()["fault_phase_cycles"])
        assert list(rec.truth["phase_times_s"]) == [0.0, 0.2, 0.4]


def test_recording_regenerates_the_signal(runup, nu1004, tmp_path):
    import json

    write_recording(runup.to_recording(), tmp_path / "r.h5")
    rec = read_recording(tmp_path / "r.h5")
    truth = rec.truth
    defects = [LocalizedDefect(**d) for d in json.loads(truth["defects"])]
    again = simulate(rec.bearing, rec.condition, defects, duration=truth["duration_s"],
                     fs=truth["fs"], params=ModelParameters(**json.loads(
                         truth["model_parameters"])), rng=int(truth["seed"]), speed=rec.speed)
    assert_array_equal(again.to_recording().data, rec.data)


@pytest.mark.parametrize(("speed", "match"), [
    (SpeedProfile.from_rpm([0.0, 0.05], [300.0, 1000.0]), "must cover it"),
    (SpeedProfile.from_rpm([0.1, 0.2], [300.0, 1000.0]), "must cover it"),
    (SpeedProfile.from_rpm([0.0, 0.2], [300.0, -300.0]), "relative speed .* zero at t = 0.1 s"),
    (SpeedProfile.from_rpm([0.0, 0.2], [-200.0, 300.0], [-200.0, -200.0]),
     "relative speed .* zero at t = 0 s"),
    # never zero, but 0.01 rpm apart at most: 9e-5 element passes in 0.2 s
    (SpeedProfile.from_rpm([0.0, 0.2], [1000.0, 1000.0], [999.99, 999.9999]),
     r"too nearly together: .* 0\.2 s .* 9\.04e-05 times .* mean relative speed .* 55\.89"),
    # absurd knots: they gave a misleading static-convergence error (or NaN) and warnings
    (SpeedProfile.from_rpm([0.0, 0.2], [1000.0, 1e300]), r"reach 1.667e\+298 Hz at the knot"),
    (SpeedProfile.from_rpm([0.0, 1e300], [1000.0, 1000.0]), r"knot at 1e\+300 s"),
])
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_bad_profiles_are_refused_before_the_simulation(nu1004, speed, match):
    with pytest.raises(InvalidParameterError, match=match) as info:
        simulate(nu1004, COND, OUTER, duration=0.2, fs=20000.0, speed=speed)
    assert "\n" not in str(info.value)


def test_a_race_may_pass_through_zero(nu1004):
    speed = SpeedProfile.from_rpm([0.0, 0.2], [1000.0, 1000.0], [-200.0, 200.0])
    res = simulate(nu1004, COND, OUTER, duration=0.2, fs=20000.0, rng=0, speed=speed)
    assert np.isfinite(res.casing_acceleration).all()


def test_wrong_speed_type_is_a_type_error(nu1004):
    with pytest.raises(TypeError, match="SpeedProfile"):
        simulate(nu1004, COND, OUTER, duration=0.2, fs=20000.0, speed=COND)


def test_fs_is_checked_against_the_highest_speed(nu1004):
    # BPFI at 1000 / -625 rpm is 206.7 Hz: 10 harmonics need fs > 4134 Hz; the run-up's
    # mean line is lower, its last one is not
    inner = LocalizedDefect(location="inner_race", width=0.5e-3)
    with pytest.raises(InvalidParameterError, match="over the speed profile"):
        simulate(nu1004, COND, inner, duration=2.0, fs=4000.0, speed=RUNUP)
    from cmtool.model import minimum_sample_rate

    need = minimum_sample_rate(nu1004, COND, inner, speed=RUNUP, duration=2.0)
    assert need == pytest.approx(minimum_sample_rate(nu1004, COND, inner))
    assert minimum_sample_rate(nu1004, COND, inner, speed=RUNUP) == need  # to the last knot


# -- the command line ---------------------------------------------------------------

RAMP_ARGS = ["simulate", "--bearing", "nu1004", "--fault", "outer", "--load-n", "300",
             "--duration-s", "0.4", "--fs", "20000", "--seed", "1"]


def test_cli_ramps_write_the_profile_and_match_simulate(capsys, tmp_path, nu1004):
    from cli_helpers import run

    path = tmp_path / "ramp.h5"
    code, out, _ = run(capsys, *RAMP_ARGS, "--inner-rpm", "300:1000", "--outer-rpm",
                       "-200:-625", "-o", str(path))
    assert code == 0 and "outer_race" in out
    rec = read_recording(path)
    assert_array_equal(rec.speed.times, [0.0, 0.4])
    assert_allclose(rec.speed.inner_race_hz * 60.0, [300.0, 1000.0])
    assert_allclose(rec.speed.outer_race_hz * 60.0, [-200.0, -625.0])
    assert_allclose(rec.condition.inner_race_rpm, 650.0)
    speed = SpeedProfile.from_rpm([0.0, 0.4], [300.0, 1000.0], [-200.0, -625.0])
    res = simulate(nu1004, COND, OUTER, duration=0.4, fs=20000.0, rng=1, speed=speed)
    assert_array_equal(rec.data, res.casing_acceleration)
    assert_allclose(rec.truth["fault_phase_cycles"], fault_phase(nu1004, speed, "bpfo",
                                                                 [0.0, 0.4]))


def test_cli_one_ramp_and_a_constant_speed(capsys, tmp_path):
    from cli_helpers import run

    path = tmp_path / "one.h5"
    code, _, _ = run(capsys, *RAMP_ARGS, "--inner-rpm", "1000:600", "--outer-rpm", "-625",
                     "-o", str(path))
    assert code == 0
    rec = read_recording(path)
    assert_allclose(rec.speed.inner_race_hz * 60.0, [1000.0, 600.0])
    assert_allclose(rec.speed.outer_race_hz * 60.0, [-625.0, -625.0])


def test_cli_speed_profile_csv(capsys, tmp_path):
    from cli_helpers import run

    csv = tmp_path / "runup.csv"
    csv.write_text("t_s,inner_rpm\n0,600\n0.2,900\n0.4,1000\n")  # outer race at rest
    path = tmp_path / "csv.h5"
    code, _, _ = run(capsys, *RAMP_ARGS, "--speed-profile", str(csv), "-o", str(path))
    assert code == 0
    rec = read_recording(path)
    assert_allclose(rec.speed.speed_at([0.0, 0.2, 0.4])[0] * 60.0, [600.0, 900.0, 1000.0])
    assert_array_equal(rec.speed.outer_race_hz, 0.0)
    assert list(rec.truth["phase_times_s"]) == [0.0, 0.2, 0.4]


@pytest.mark.parametrize(("speeds", "match"), [
    (["--inner-rpm", "300:"], "ramp FROM:TO"),
    (["--inner-rpm", "a:b"], "ramp FROM:TO"),
    (["--inner-rpm", "1:2:3"], "ramp FROM:TO"),
    (["--inner-rpm", "1000", "--outer-rpm", "-300:"], "ramp FROM:TO"),
    (["--inner-rpm", "300:-300"], "relative speed of the races reaches zero at t = 0.2 s"),
    (["--inner-rpm", "300:1000", "--fs", "1500"], "over the speed profile"),  # mean: 1163 Hz
    (["--outer-rpm", "-625"], "--speed-profile"),
    (["--inner-rpm", "1000:1e300"], "race speeds reach"),
])
def test_cli_bad_speeds_give_one_line(capsys, tmp_path, speeds, match):
    from cli_helpers import assert_one_line_error, run

    code, _, err = run(capsys, *RAMP_ARGS, *speeds, "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, match)
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.parametrize(("text", "extra", "match"), [
    ("t_s,inner_rpm\n0,600\n0.2,900\n", [], "must cover it"),
    ("time,inner_rpm\n0,600\n0.4,900\n", [], "header"),
    ("t_s,inner_rpm\n0,600\n0.4,fast\n", [], "not a number"),
    ("t_s,inner_rpm\n0,600\n0.4,900\n", ["--inner-rpm", "300:1000"], "give one of them"),
    ("t_s,inner_rpm\n0,600\n0.4,900\n", ["--inner-rpm", "600"], "give one of them"),
    (None, [], "no such file"),
    ("t_s,inner_rpm\n0,1000\n1e300,1000\n", [], "knot at 1e+300 s"),  # its mean was NaN
    ("t_s,inner_rpm\n0,1000\n1,1e300\n", [], "race speeds reach"),
])
def test_cli_bad_speed_profiles_give_one_line(capsys, tmp_path, text, extra, match):
    from cli_helpers import assert_one_line_error, run

    csv = tmp_path / "p.csv"
    if text is not None:
        csv.write_text(text)
    code, _, err = run(capsys, *RAMP_ARGS, "--speed-profile", str(csv), *extra,
                       "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, match)
    assert not (tmp_path / "x.h5").exists()


def test_the_profile_span_is_the_longest_recording():
    # two constants of 1e10 s held one bound, and the messages typed "317 years" in
    from cmtool.model._limits import MAX_PROFILE_TIME, check_profile_span
    from cmtool.recording import MAX_DURATION

    assert MAX_PROFILE_TIME == MAX_DURATION
    with pytest.raises(InvalidParameterError, match=r"knots within 1e\+10 s \(about 317 years\)"):
        check_profile_span(SpeedProfile.from_rpm([0.0, 2 * MAX_DURATION], [1000.0, 1000.0]))


def test_the_first_step_of_a_chunk_reads_the_slip_at_its_start(nu1004, monkeypatch):
    # With a slip grid finer than the step (correlation time 20 us: h = 2.5 us, dt = 5 us)
    # the window began after the chunk's start, and the kinematics read its point -1 (the
    # window's last) for the trapezoid of the first step: the cage angle was 1.3e-6 rad off.
    import copy

    from cmtool.bearing import fault_line_coefficients
    from cmtool.model import _simulate, _varying
    from cmtool.model._slip import slip_process

    params = ModelParameters(slip=0.05, slip_correlation_time=2e-5)
    profile = SpeedProfile.from_rpm([0.0, 0.05], [1000.0, 1200.0], [-625.0, -700.0])
    first = []
    chunk = _varying.StepKinematics.chunk

    def spy(self, done, n, k0, eps):
        kin = chunk(self, done, n, k0, eps)
        if not first:
            first.append(kin[:, 0].copy())
        return kin

    monkeypatch.setattr(_varying.StepKinematics, "chunk", spy)
    setup = _simulate._setup(nu1004, COND, None, duration=0.05, fs=20000.0, params=params,
                             rng=3, speed=profile)
    for _ in setup.run().blocks():
        pass
    dt = setup.dt
    h, eps, _ = slip_process(0.06, params, copy.deepcopy(setup.slip_rng))
    assert h < dt
    a, b = fault_line_coefficients(nu1004)["ftf"]
    tt = np.array([0.0, dt])
    w, phase = profile.speed_at(tt) * 2 * np.pi, profile.phase_at(tt) * 2 * np.pi
    jitter = np.interp(tt, np.arange(eps.size) * h, eps)
    rel = (a * w[0] + b * w[1]) - w[1]  # the cage relative to the outer race
    cage = setup.system.cage_angle0 + a * phase[0, 1] + b * phase[1, 1] \
        + 0.5 * dt * np.sum(rel * jitter)
    assert first[0][0] == pytest.approx(cage, rel=1e-12)
