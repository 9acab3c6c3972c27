"""The dynamic model end to end: fault lines, convergence, kernels, errors, threads."""

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_allclose, assert_array_equal

from cmtool import BearingGeometry, OperatingCondition, example_bearing, fault_frequencies
from cmtool.exceptions import InvalidParameterError, SimulationError
from cmtool.model import (
    LocalizedDefect,
    ModelParameters,
    simulate,
    simulate_stream,
    static_load_distribution,
)
from cmtool.model._simulate import simulate_reference
from cmtool.synth import MeasurementChain

from model_helpers import SPEEDS, envelope_spectrum, peak_near

BAND = (1000.0, 10000.0)  # Hz: around the contact and casing resonances


def fault_line(result, f0):
    band = (BAND[0], min(BAND[1], 0.45 * result.fs))
    freqs, spec = envelope_spectrum(result.casing_acceleration[0], result.fs, band=band)
    return peak_near(freqs, spec, f0, 0.01)


@pytest.mark.parametrize("rotation", list(SPEEDS))
@pytest.mark.parametrize("location", ["outer_race", "inner_race"])
def test_envelope_fault_line_is_kinematic(envelope_runs, rotation, location):
    # Interpolated envelope peak within 0.01 % of the kinematic BPFO / BPFI (8 s, no slip).
    res = envelope_runs(rotation, location)
    f0 = fault_frequencies(res.bearing, res.condition).of(location)
    found, amplitude = fault_line(res, f0)
    assert abs(found / f0 - 1.0) < 1e-4, (found, f0)
    # ... and it is a line, not a local maximum of the background.
    freqs, spec = envelope_spectrum(res.casing_acceleration[0], res.fs, band=BAND)
    near = (freqs > 0.8 * f0) & (freqs < 1.2 * f0)
    assert amplitude > 5.0 * np.median(spec[near])


@pytest.mark.parametrize("rotation", ["co-rotation", "counter-rotation"])
def test_healthy_bearing_has_no_fault_line(envelope_runs, nu1004, rotation):
    # With a turning outer race the load-zone rate Z f_c differs from BPFO and BPFI:
    # a healthy bearing with smooth races shows at most 1/1000 of the faulty
    # bearing's line there, and with the default raceway waviness (whose profile
    # repeats at the race-relative speeds, so it has lines at BPFO and BPFI) less
    # than 1/10 (measured at 4 s without slip, other seeds: 0.7 % at BPFO, 2.6 % (counter-)
    # and 4.0 % (co-rotation) at BPFI, against a 0.5 mm defect).
    wavy = envelope_runs(rotation, None)
    ff = fault_frequencies(wavy.bearing, wavy.condition)
    assert abs(ff.load_zone - ff.bpfo) > 1.0 and abs(ff.load_zone - ff.bpfi) > 1.0
    smooth = simulate(nu1004, wavy.condition, None, duration=wavy.duration, fs=wavy.fs,
                      params=wavy.params.replace(waviness=0.0), rng=0)
    for healthy, limit in ((smooth, 1e-3), (wavy, 0.1)):
        freqs, spec = envelope_spectrum(healthy.casing_acceleration[0], healthy.fs, band=BAND)
        for location in ("outer_race", "inner_race"):
            f0 = ff.of(location)
            _, faulty = fault_line(envelope_runs(rotation, location), f0)
            at_line = spec[np.abs(freqs - f0) <= 1e-4 * f0].max()
            assert at_line < limit * faulty, (location, limit, at_line, faulty)


def test_stationary_outer_race_load_zone_line_is_weak(envelope_runs):
    # With a stationary outer race the load zone passes at BPFO: a healthy bearing
    # shows that (smooth, varying-compliance) line, but far below an outer-race defect.
    healthy = envelope_runs("stationary outer", None)
    ff = fault_frequencies(healthy.bearing, healthy.condition)
    assert_allclose(ff.load_zone, ff.bpfo, rtol=1e-12)
    _, line = fault_line(healthy, ff.bpfo)
    _, faulty = fault_line(envelope_runs("stationary outer", "outer_race"), ff.bpfo)
    freqs, spec = envelope_spectrum(healthy.casing_acceleration[0], healthy.fs, band=BAND)
    assert line > 10 * np.median(spec[(freqs > 0.8 * ff.bpfo) & (freqs < 1.2 * ff.bpfo)])
    assert line < 0.02 * faulty


@pytest.mark.parametrize("rotation", ["co-rotation", "counter-rotation"])
def test_rolling_element_defect_line_at_two_bsf(nu1004, rotation):
    cond = OperatingCondition.from_rpm(1000, SPEEDS[rotation], radial_load=300)
    res = simulate(nu1004, cond, LocalizedDefect(location="rolling_element", width=0.5e-3),
                   duration=4.0, fs=25000, params=ModelParameters(slip=0.0))
    f0 = fault_frequencies(nu1004, cond).two_bsf
    found, _ = fault_line(res, f0)
    assert abs(found / f0 - 1.0) < 1e-4


def test_ball_bearing_inner_race_line():
    # CWRU-like: SKF 6205, 1797 rpm, stationary outer race, point contact (n = 3/2).
    from cmtool import get_bearing
    b = get_bearing("skf-6205")
    cond = OperatingCondition.from_rpm(1797, 0, radial_load=500)
    # a fixed seed: it drew a fresh one (waviness), and failed once in a full run, not since
    res = simulate(b, cond, LocalizedDefect(location="inner_race", width=0.18e-3),
                   duration=2.0, fs=12000, params=ModelParameters(slip=0.0), rng=0)
    f0 = fault_frequencies(b, cond).bpfi
    freqs, spec = envelope_spectrum(res.casing_acceleration[0], res.fs, band=(1000, 5500))
    found, _ = peak_near(freqs, spec, f0, 0.01)
    assert abs(found / f0 - 1.0) < 1e-4


def test_several_defects_at_once(nu1004):
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    ff = fault_frequencies(nu1004, cond)
    both = [LocalizedDefect(location="outer_race", width=0.5e-3),
            LocalizedDefect(location="inner_race", width=0.5e-3, position=1.0)]
    res = simulate(nu1004, cond, both, duration=2.0, fs=25000, params=ModelParameters(slip=0))
    assert res.fault == "inner_race+outer_race"
    for f0 in (ff.bpfo, ff.bpfi):
        found, _ = fault_line(res, f0)
        assert abs(found / f0 - 1.0) < 1e-4


def test_halving_the_step_changes_little(nu1004):
    # Newmark is second order: from the step rule's dt to dt/2 and dt/4 the signal
    # changes by a few percent (mostly the phase of the ringing), the error falls
    # about fourfold per halving, and the fault line's amplitude moves < 1 %.
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    defect = LocalizedDefect(location="outer_race", width=0.5e-3)
    base = simulate(nu1004, cond, defect, duration=0.2, fs=20000, rng=1)
    runs = [base] + [
        simulate(nu1004, cond, defect, duration=0.2, fs=20000, rng=1,
                 params=ModelParameters(time_step=base.time_step / k)) for k in (2, 4)]
    ref = runs[-1].casing_acceleration
    err = [np.linalg.norm(r.casing_acceleration - ref) / np.linalg.norm(ref) for r in runs[:2]]
    assert err[1] < 0.02  # dt/2 against dt/4 (stated tolerance: 2 % of the RMS)
    assert err[0] / err[1] > 3.0  # second order (4 in the limit)
    disp = [np.linalg.norm(r.displacement - runs[-1].displacement)
            / np.linalg.norm(runs[-1].displacement[0]) for r in runs[:2]]
    assert disp[1] < 1e-3
    f0 = fault_frequencies(nu1004, cond).bpfo
    amps = [fault_line(r, f0)[1] for r in runs]
    assert_allclose(amps[1], amps[2], rtol=0.01)


@pytest.mark.parametrize("params", [ModelParameters(),
                                    ModelParameters.paper(unbalance_inner=5.0,
                                                          unbalance_outer=3.0)])
def test_compiled_kernel_matches_reference(nu1004, params):
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    defects = [LocalizedDefect(location="inner_race", width=0.5e-3, position=0.02),
               LocalizedDefect(location="outer_race", width=0.4e-3, position=1.0),
               LocalizedDefect(location="rolling_element", width=0.3e-3, element=2)]
    kw = {"duration": 0.02, "fs": 20000, "rng": 3, "params": params}
    fast = simulate(nu1004, cond, defects, **kw)
    slow = simulate_reference(nu1004, cond, defects, **kw)
    # Same algorithm, different arithmetic order and a power series for delta^(1/9):
    # agreement to 1e-9 of each signal's peak (observed ~1e-12).
    for name in ("displacement", "velocity", "acceleration", "casing_acceleration"):
        a, b = getattr(fast, name), getattr(slow, name)
        assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max(), err_msg=name)
    assert_allclose(fast.newton_iterations, slow.newton_iterations, rtol=1e-3)


def test_seed_gives_bit_identical_output_and_slip_jitters_the_line(nu1004):
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    p = ModelParameters(snr_db=20.0)
    a = simulate(nu1004, cond, d, duration=0.1, fs=20000, params=p, rng=7)
    b = simulate(nu1004, cond, d, duration=0.1, fs=20000, params=p, rng=7)
    c = simulate(nu1004, cond, d, duration=0.1, fs=20000, params=p, rng=8)
    assert_array_equal(a.casing_acceleration, b.casing_acceleration)
    assert not np.array_equal(a.casing_acceleration, c.casing_acceleration)


@pytest.mark.parametrize("snr_db", [1e6, 300.5, -1000.0, -300.5])
def test_snr_db_is_bounded_so_the_noise_level_stays_finite(snr_db):
    # 10 ** (1e6 / 10) overflowed in the noise; -1000 dB drowned the signal in 1e100 noise
    with pytest.raises(InvalidParameterError, match=r"'snr_db' parameter\. Allowed values "
                       r"are levels from -300 to 300 dB or None"):
        ModelParameters(snr_db=snr_db)
    assert ModelParameters(snr_db=300.0).snr_db == 300.0
    assert ModelParameters(snr_db=-300.0).snr_db == -300.0


@pytest.mark.parametrize("snr_db", [-1e6, 1e6, 300.5, -300.5])
def test_the_measurement_chain_bounds_snr_db_as_the_model_does(nu1004, snr_db):
    # the synthetic chain used its own snr_db unchecked: -1e6 dB overflowed in 10 ** 5e4
    cond = OperatingCondition.from_rpm(1000, 0)
    source = np.sin(np.arange(2000.0))
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'snr_db' "
                       r"parameter\. Allowed values are levels from -300 to 300 dB, but got"):
        MeasurementChain(snr_db=snr_db).recording(source, 20000.0, nu1004, cond, rng=1)
    for ok in (-300.0, 300.0):
        rec = MeasurementChain(snr_db=ok).recording(source, 20000.0, nu1004, cond, rng=1)
        assert np.all(np.isfinite(rec.data))


@pytest.mark.parametrize("name, text", [("snr_db", "10"), ("slip", "0.01"),
                                        ("snr_db", b"10")])
def test_a_parameter_written_as_text_is_refused(name, text):
    # float("10") took the text for a number
    with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{name}' "
                       r"parameter\. Allowed values are numbers, not text, but got b?'[0-9.]+' "
                       r"instead\.$"):
        ModelParameters(**{name: text})


def test_noise_has_the_requested_snr(nu1004):
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    clean = simulate(nu1004, cond, d, duration=0.2, fs=20000, rng=5)
    noisy = simulate(nu1004, cond, d, duration=0.2, fs=20000, rng=5,
                     params=ModelParameters(snr_db=6.0))
    noise = noisy.casing_acceleration - clean.casing_acceleration
    snr = 10 * np.log10(clean.casing_acceleration.var(axis=1) / noise.var(axis=1))
    assert_allclose(snr, 6.0, atol=0.3)  # sample variance of 4000 samples


def test_threads_give_the_serial_result(nu1004):
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    jobs = [(LocalizedDefect(location=loc, width=0.5e-3), seed)
            for loc in ("inner_race", "outer_race") for seed in (1, 2)]

    def run(job):
        return simulate(nu1004, cond, job[0], duration=0.2, fs=20000, rng=job[1])

    serial = [run(j) for j in jobs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(run, jobs))
    for s, p in zip(serial, parallel, strict=True):
        assert_array_equal(s.casing_acceleration, p.casing_acceleration)


def test_bearing_carries_the_load_on_average(nu1004):
    # The supported outer race reacts W: its mean displacement is W / k_s.
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    res = simulate(nu1004, cond, None, duration=0.2, fs=20000, rng=1)
    k_s = res.params.outer_support_stiffness
    assert_allclose(res.displacement[2].mean() * k_s, 300.0, rtol=1e-3)
    assert abs(res.displacement[3].mean() * k_s) < 0.3


def test_reversing_both_senses_changes_only_the_mirror_image(nu1004):
    # Turning both races the other way, with the defect mirrored about the load axis
    # (x), mirrors the motion: x unchanged, y reversed.
    d = LocalizedDefect(location="outer_race", width=0.5e-3, position=0.3)
    mirrored = LocalizedDefect(location="outer_race", width=0.5e-3,
                               position=-0.3 - d.angular_width(nu1004))
    p = ModelParameters.paper()
    a = simulate(nu1004, OperatingCondition.from_rpm(1000, -625, radial_load=300), d,
                 duration=0.05, fs=20000, params=p)
    b = simulate(nu1004, OperatingCondition.from_rpm(-1000, 625, radial_load=300), mirrored,
                 duration=0.05, fs=20000, params=p)
    scale = np.abs(a.acceleration).max()
    assert_allclose(b.acceleration[[0, 2]], a.acceleration[[0, 2]], atol=1e-6 * scale)
    assert_allclose(b.acceleration[[1, 3]], -a.acceleration[[1, 3]], atol=1e-6 * scale)


def test_to_recording_carries_truth_that_regenerates_the_signal(nu1004):
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=250)
    d = LocalizedDefect(location="inner_race", width=0.3e-3, depth=5e-6, position=0.4)
    res = simulate(nu1004, cond, d, duration=0.1, fs=20000, rng=11,
                   params=ModelParameters(snr_db=10.0, slip=0.02))
    rec = res.to_recording()
    assert rec.channel_names == ("casing_x", "casing_y")
    assert rec.channels[0].unit == "m/s^2"
    assert rec.bearing == nu1004 and rec.condition == cond
    truth = dict(rec.truth)
    assert truth["fault"] == "inner_race" and truth["seed"] == 11
    assert_allclose([truth["defect_width_mm"], truth["defect_depth_mm"]], [0.3, 5e-3])
    json.dumps(truth)  # JSON-safe
    defects = [LocalizedDefect(**x) for x in json.loads(truth["defects"])]
    params = ModelParameters(**json.loads(truth["model_parameters"]))
    again = simulate(rec.bearing, rec.condition, defects, duration=truth["duration_s"],
                     fs=truth["fs"], params=params, rng=truth["seed"])
    assert_array_equal(again.to_recording().data, rec.data)
    assert res.to_recording(channels=("y",)).channel_names == ("casing_y",)
    with pytest.raises(InvalidParameterError, match="'channels'"):
        res.to_recording(channels=("z",))


def test_progress_is_reported_to_the_end(nu1004):
    calls = []
    cond = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    simulate(nu1004, cond, None, duration=0.5, fs=20000,
             progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (10000, 10000)
    assert all(b[0] >= a[0] for a, b in zip(calls, calls[1:], strict=False))


def test_a_stream_counts_its_steps_and_reports_progress_over_both_runs_of_sensor_noise(
        nu1004):
    # with noise the first run (the signal's level) reported nothing: half the run silent
    cond = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    for snr, passes in ((None, 1), (20.0, 2)):
        calls: list = []
        stream = simulate_stream(nu1004, cond, duration=0.1, fs=20000, rng=3,
                                 params=ModelParameters(snr_db=snr),
                                 progress=lambda done, total, calls=calls: calls.append(
                                     (done, total)))
        decim = round(1.0 / (stream.time_step * 20000))
        assert stream.passes == passes
        # the run-in before t = 0 (0.05 s of steps) is counted too: it was left out, 5 % of
        # a 1 s run
        run_in = math.ceil(0.05 / stream.time_step - 1e-9)
        assert stream.integrator_steps == passes * ((2000 - 1) * decim + 8 * decim + run_in)
        data = np.concatenate(list(stream.blocks()), axis=1)
        assert calls[-1] == (passes * 2000, passes * 2000)
        assert all(b[0] >= a[0] for a, b in zip(calls, calls[1:], strict=False))
        whole = simulate(nu1004, cond, duration=0.1, fs=20000, rng=3,
                         params=ModelParameters(snr_db=snr))
        assert_array_equal(data, whole.casing_acceleration)  # the numbers are untouched


def test_a_stream_repr_leaves_out_the_prepared_system(nu1004):
    # it printed the private setup: the system's arrays, the statics, the generators (4.8 kB)
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    stream = simulate_stream(nu1004, cond, duration=0.05, fs=20000, rng=1)
    assert repr(stream) == (
        "SimulationStream(template=<Recording 2 ch x 1 samples, fs 20000 Hz, 5e-05 s, "
        "inner 1000 rpm, outer -625 rpm>, n_samples=1000, time_step=5e-06)")


def test_anti_aliasing_removes_content_above_the_output_nyquist(nu1004):
    # The casing resonance at 9 kHz is above the 4 kHz Nyquist of fs = 8 kHz: with
    # proper anti-aliasing nothing folds into the alias-free band (0.8 of Nyquist),
    # whose content matches the same simulation output at 40 kHz.
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    p = ModelParameters(transfer_frequency=9000.0, slip=0.0)
    # one seed for both: a fresh seed each draws its own surface and noise, which moved
    # the comparison by up to 4 % (the same seed leaves 0.3 % over seeds 0-7)
    low = simulate(nu1004, cond, d, duration=0.2, fs=8000, params=p, rng=0)
    high = simulate(nu1004, cond, d, duration=0.2, fs=40000, params=p, rng=0)

    def rms_below(res, f):
        freqs, psd = scipy.signal.welch(res.casing_acceleration[0], res.fs,
                                        nperseg=int(res.fs / 20))
        return np.sqrt(np.trapezoid(psd[freqs <= f], freqs[freqs <= f]))

    assert high.casing_acceleration[0].std() > 10 * rms_below(high, 4000)  # aliasing would show
    assert rms_below(low, 3200) == pytest.approx(rms_below(high, 3200), rel=0.01)


# -- bad input ---------------------------------------------------------------------

COND = OperatingCondition.from_rpm(1000, -625, radial_load=300)


@pytest.mark.parametrize(("defect", "kwargs", "match"), [
    (None, {"duration": 0.0, "fs": 20000}, "'duration'"),
    (None, {"duration": -1.0, "fs": 20000}, "'duration'"),
    (None, {"duration": 1.0, "fs": 0.0}, "'fs'"),
    ({"location": "inner_race", "width": 6e-3}, {"duration": 1.0, "fs": 20000},
     "smaller than the element diameter"),
    ({"location": "inner_race", "width": 0.5e-3}, {"duration": 1.0, "fs": 4000},
     r"'fs'.*2 x 10 harmonics x 206.7 Hz"),
    ({"location": "outer_race", "width": 0.5e-3},
     {"duration": 1.0, "fs": 20000, "params": ModelParameters(time_step=3e-6)},
     "'time_step'.*divide"),
    ({"location": "outer_race", "width": 0.05e-3},
     {"duration": 1.0, "fs": 20000, "params": ModelParameters(time_step=2.5e-5)},
     "'time_step'.*defect"),
])
def test_bad_parameters_give_clear_errors(nu1004, defect, kwargs, match):
    d = None if defect is None else LocalizedDefect(**defect)
    with pytest.raises(InvalidParameterError, match=match):
        simulate(nu1004, COND, d, **kwargs)


@pytest.mark.parametrize(("inner_rpm", "outer_rpm", "location"), [
    (1000.0, 1000.0, "outer_race"), (0.0, 0.0, "inner_race"), (-300.0, -300.0, None)])
def test_constant_speeds_without_relative_speed_are_refused(nu1004, inner_rpm, outer_rpm,
                                                            location):
    # Races turning together pass no defect: the signal would be labelled with a fault
    # at 0 Hz. Refused as a ramp through zero relative speed is.
    cond = OperatingCondition.from_rpm(inner_rpm, outer_rpm, radial_load=300)
    d = None if location is None else LocalizedDefect(location=location, width=0.5e-3)
    for run in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError, match="relative speed of the races is zero"):
            run(nu1004, cond, d, duration=0.01, fs=20000)


@pytest.mark.parametrize(("outer_rpm", "location"), [
    (999.9999, "outer_race"), (1000.0 - 1e-9, "outer_race"), (999.0, "inner_race"),
    (-999.9999, "rolling_element")])  # -999.9999 against an inner race at -1000 rpm
def test_a_relative_speed_too_small_for_one_element_pass_is_refused(nu1004, outer_rpm,
                                                                    location):
    # 1000 against 999.9999 rpm ran as usual and gave a signal labelled with a defect that
    # no element reached (BPFO 9e-6 Hz: one pass in 31 hours), the healthy signal to the
    # last digit; the bound is one element pass over a point of the outer raceway
    inner = -1000.0 if outer_rpm < 0 else 1000.0
    cond = OperatingCondition.from_rpm(inner, outer_rpm, radial_load=300)
    d = LocalizedDefect(location=location, width=0.5e-3)
    for run in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError, match=r"races turn too nearly together: "
                           r"over the 0\.1 s .* at least 1, .* at least 111\.8 rpm") as info:
            run(nu1004, cond, d, duration=0.1, fs=20000)
        assert "\n" not in str(info.value)
    # just above the bound it runs: 111.8 rpm of relative speed is one pass in 0.1 s
    ok = OperatingCondition.from_rpm(1000.0, 1000.0 - 112.0, radial_load=300)
    simulate_stream(nu1004, ok, d, duration=0.1, fs=20000)


@pytest.mark.parametrize("outer_rpm", [999.9999, 990.0, 1000.0 - 1e-9])
def test_a_healthy_run_below_one_element_pass_is_simulated(nu1004, outer_rpm):
    # the element-pass bound is for a defect that would never be struck: a healthy short
    # run (or a slow machine) is a valid simulation at any relative speed but zero
    cond = OperatingCondition.from_rpm(1000.0, outer_rpm, radial_load=300)
    res = simulate(nu1004, cond, None, duration=0.02, fs=20000, rng=1)
    assert res.casing_acceleration.shape == (2, 400)
    assert np.isfinite(res.casing_acceleration).all()
    slow = OperatingCondition.from_rpm(10.0, 0.0, radial_load=300)  # 0.4 passes in 1 s
    simulate_stream(nu1004, slow, None, duration=1.0, fs=20000)
    with pytest.raises(InvalidParameterError, match="races turn too nearly together"):
        simulate(nu1004, cond, LocalizedDefect(location="outer_race", width=0.5e-3),
                 duration=0.02, fs=20000)


def test_a_result_too_big_for_memory_is_refused_before_allocating(nu1004, monkeypatch):
    from cmtool import _validation

    monkeypatch.setattr(_validation, "physical_memory", lambda: 2**30)  # 1 GiB: 512 MiB allowed
    with pytest.raises(InvalidParameterError, match=r"'duration'.*6.33 GiB.*simulate_stream"):
        simulate(nu1004, COND, duration=1000.0, fs=50000, rng=1)
    stream = simulate_stream(nu1004, COND, duration=1000.0, fs=50000, rng=1)  # no bound
    assert stream.n_samples == 50_000_000
    monkeypatch.setattr(_validation, "physical_memory", lambda: None)  # unknown: no bound
    assert _validation.memory_limit() is None


def test_one_memory_check_words_every_refusal_alike(monkeypatch):
    # the model, the dataset spec and the file readers each had their own comparison,
    # worded differently, and an infinite size passed the readers' where memory was unknown
    from cmtool import _validation

    monkeypatch.setattr(_validation, "physical_memory", lambda: 8 * 2**30)
    assert _validation.memory_shortfall(4 * 2**30) is None
    assert _validation.memory_shortfall(6 * 2**30) == (
        "6 GiB of memory, more than 4 GiB (50% of this machine's 8 GiB)")
    # an int beyond float: it read "inf GiB of memory"
    assert _validation.memory_shortfall(10**400) == (
        "over 1.8e+308 bytes of memory (the size overflows float64), more than 4 GiB (50% of "
        "this machine's 8 GiB)")
    monkeypatch.setattr(_validation, "physical_memory", lambda: None)  # unknown memory
    assert _validation.memory_shortfall(1e300) is None  # a finite need is let through
    assert _validation.memory_shortfall(math.inf) == (
        "over 1.8e+308 bytes of memory (the size overflows float64), more than any machine has")


def test_the_dataset_spec_and_simulate_share_one_memory_check(nu1004, monkeypatch):
    # each compared the result's size with the physical memory on its own; the spec's
    # message looked the memory up a second time
    from cmtool import _validation
    from cmtool.dataset import load_spec

    monkeypatch.setattr(_validation, "physical_memory", lambda: 2**30)
    where = r"more than 0\.5 GiB \(50% of this machine's 1 GiB\)"
    with pytest.raises(InvalidParameterError, match=r"'duration'.*0\.633 GiB of memory, " + where):
        simulate(nu1004, COND, duration=100.0, fs=50000, rng=1)
    spec = {"dataset": {"seed": 1, "duration_s": 100.0, "fs_hz": 50_000}, "parameters": {}}
    with pytest.raises(InvalidParameterError, match=r"'dataset\.duration_s' = 100 s.*needs "
                       r"0\.633 GiB of memory, " + where):
        load_spec(spec)


def test_slip_correlation_time_below_an_integrator_step_is_refused(nu1004):
    # the slip grid has 8 points per correlation time: 1e-12 s asked for terabytes
    p = ModelParameters(slip_correlation_time=1e-12)
    with pytest.raises(InvalidParameterError, match=r"'slip_correlation_time'.*dt = 5e-06"):
        simulate(nu1004, COND, duration=0.01, fs=20000, params=p)
    with pytest.raises(InvalidParameterError, match=r"'slip_correlation_time'"):
        simulate_stream(nu1004, COND, duration=0.01, fs=20000, params=p)
    simulate(nu1004, COND, duration=0.01, fs=20000, params=p.replace(
        slip_correlation_time=5e-6))


def test_steps_far_finer_than_the_step_rule_are_refused(nu1004):
    # fs and time_step may refine the step rule's step (about 5 us here) at most 10 times;
    # fs = 1e9 asked for 1e9 integrator steps per simulated second
    base = simulate(nu1004, COND, duration=0.002, fs=400_000, rng=1)  # finer than the rule
    with pytest.raises(InvalidParameterError, match=r"'fs'.*at most 1\.9\d*e\+06 Hz"):
        simulate(nu1004, COND, duration=0.001, fs=1e9)
    with pytest.raises(InvalidParameterError, match=r"'time_step'.*got 1e-09"):
        simulate(nu1004, COND, duration=0.01, fs=20000, params=ModelParameters(time_step=1e-9))
    assert base.casing_acceleration.shape == (2, 800)


@pytest.mark.parametrize("rpm", [4e5, 1e9, 1e12, 1e300])
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_absurd_speeds_are_refused_naming_the_speed(nu1004, rpm):
    # they used to fail the static solution ("check the stiffness and the load") with
    # RuntimeWarnings; the bound is n d_m = 1e7 rpm mm: 322 581 rpm on the 31 mm pitch
    cond = OperatingCondition.from_rpm(rpm, 0.0, radial_load=300)
    with pytest.raises(InvalidParameterError, match=r"race speeds reach .* \(322581 rpm\)"):
        simulate(nu1004, cond, duration=0.01, fs=20000)
    counter = OperatingCondition.from_rpm(2e5, -2e5, radial_load=300)  # relative: 4e5 rpm
    with pytest.raises(InvalidParameterError, match="race speeds reach"):
        simulate(nu1004, counter, duration=0.01, fs=20000)


def test_model_parameters_that_broke_the_statics_are_bounded_or_reduced(nu1004):
    with pytest.raises(InvalidParameterError, match=r"'waviness'.*1e-06 m"):
        ModelParameters(waviness=1e-3)
    assert ModelParameters(waviness=1e-6).waviness == 1e-6
    # every element sat at the one angle 1e300 rad: now reduced to one turn
    p = ModelParameters(cage_angle=1e300)
    assert abs(p.cage_angle) < 2 * math.pi
    assert ModelParameters(cage_angle=0.3).cage_angle == 0.3  # exact within a turn
    res = simulate(nu1004, COND, duration=0.01, fs=20000, params=p, rng=1)
    assert np.isfinite(res.casing_acceleration).all()


@pytest.mark.parametrize("alpha", [1e4, 1e9])
def test_an_absurd_contact_damping_is_named_with_its_bound(nu1004, alpha):
    # it failed the static solution with "check the stiffness and the load"
    p = ModelParameters(contact_damping=alpha)
    match = (r"'contact_damping' parameter\. Allowed values are Hunt-Crossley coefficients of "
             r"at most 6\d\d s/m at these speeds and this load .* but got ")
    outer = LocalizedDefect(location="outer_race", width=0.5e-3)
    for run in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError, match=match):
            run(nu1004, COND, outer, duration=0.05, fs=20000, params=p, rng=1)
    if alpha > 1e5:  # the smooth races of static_load_distribution take more
        with pytest.raises(InvalidParameterError, match=r"'contact_damping'.*at most 1\.7\de\+04"):
            static_load_distribution(nu1004, COND, params=p)
    # below the bound it runs (the bound leaves a margin: 1000 s/m still has a static state)
    simulate(nu1004, COND, outer, duration=0.05, fs=20000, params=p.replace(
        contact_damping=600.0), rng=1)


def test_an_absurd_contact_damping_is_refused_with_a_stationary_cage(nu1004):
    # no loaded element rolls, so the rolling-rate bound is infinite: 1e15 s/m ran until
    # "Newton did not converge ... reduce ModelParameters.time_step", the wrong cause
    r = nu1004.diameter_ratio
    inner = 1000.0 / 60.0
    still = OperatingCondition(inner_race_hz=inner, outer_race_hz=-inner * (1 - r) / (1 + r),
                               radial_load=300.0)
    p = ModelParameters(contact_damping=1e15, waviness=0.0, slip=0.0, unbalance_inner=10.0)
    match = (r"'contact_damping' parameter\. Allowed values are Hunt-Crossley coefficients of "
             r"at most 1\.5e\+03 s/m for this bearing and load \(beyond, .* c/k .* dashpot")
    for run in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError, match=match):
            run(nu1004, still, duration=0.02, fs=20000, params=p, rng=1)
    # within the bound it runs, there and at the speeds of the rolling-rate bound's test
    simulate(nu1004, still, duration=0.02, fs=20000, params=p.replace(contact_damping=1400.0),
             rng=1)
    simulate(nu1004, COND, duration=0.02, fs=20000, rng=1,
             params=ModelParameters(contact_damping=600.0))


def test_the_first_static_error_stands_when_the_undamped_statics_fail_too(nu1004,
                                                                          monkeypatch):
    # a bare raise in the fallback re-raised the undamped run's error, not the first one
    import cmtool.model._simulate as sim
    import cmtool.model._static as static
    from cmtool.exceptions import SimulationError

    def fails(system, *args, **kwargs):
        raise SimulationError("damped" if system.contact_damping > 0.0 else "undamped")

    monkeypatch.setattr(static, "solve_static", fails)
    p = ModelParameters(contact_damping=1.5)
    with pytest.raises(SimulationError, match="^damped$"):
        static_load_distribution(nu1004, COND, params=p)
    with pytest.raises(SimulationError, match="^undamped$"):  # no damping: no second try
        static_load_distribution(nu1004, COND, params=p.replace(contact_damping=0.0))

    def prepare_fails(bearing, condition, defects, params, slip, rng):
        raise SimulationError("damped" if params.contact_damping > 0.0 else "undamped")

    monkeypatch.setattr(sim, "_prepare_system", prepare_fails)
    for run in (simulate, simulate_stream):
        with pytest.raises(SimulationError, match="^damped$"):
            run(nu1004, COND, duration=0.01, fs=20000, params=p, rng=1)


def test_a_progress_that_is_not_callable_is_refused_at_the_entry(nu1004):
    # it failed at the first block with "'int' object is not callable"
    match = r"progress must be a callable progress\(done, total\) or None, got int"
    with pytest.raises(TypeError, match=match):
        simulate(nu1004, COND, duration=0.05, fs=20000, progress=5)
    with pytest.raises(TypeError, match=match):
        simulate_stream(nu1004, COND, duration=0.05, fs=20000, progress=5)


def test_negative_width_is_rejected_at_construction():
    with pytest.raises(InvalidParameterError, match="'width'"):
        LocalizedDefect(location="inner_race", width=-0.5e-3)


def test_zero_rollers_is_rejected():
    with pytest.raises(InvalidParameterError, match="'n_elements'"):
        BearingGeometry(n_elements=0, element_diameter=5e-3, pitch_diameter=30e-3)


def test_no_load_and_wrong_types_are_rejected(nu1004):
    with pytest.raises(InvalidParameterError, match="'radial_load'"):
        simulate(nu1004, OperatingCondition(inner_race_hz=10.0), duration=0.1, fs=20000)
    with pytest.raises(TypeError, match="defect must"):
        simulate(nu1004, COND, "inner", duration=0.1, fs=20000)
    with pytest.raises(TypeError, match="bearing must"):
        simulate("nu1004", COND, duration=0.1, fs=20000)


def test_newton_failure_raises_simulation_error_with_the_time(nu1004):
    p = ModelParameters(newton_tol=1e-30, max_iter=2)
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    # max_iter is one of the three remedies: 2 iterations are too few here
    # it fails in the run-in before t = 0, which the message named as a negative time
    with pytest.raises(SimulationError, match=r"did not converge at [0-9.e]+ s before t = 0 "
                       r"\(in the run-in that settles the start\) within 2 "
                       r"iterations \(last correction .* m\); reduce ModelParameters\."
                       r"time_step, or raise max_iter or newton_tol\.$"):
        simulate(nu1004, COND, d, duration=0.01, fs=20000, params=p)


def test_absurd_loads_are_refused_before_the_simulation(nu1004):
    # An absurdly soft contact under a huge load would compress an element by metres.
    p = ModelParameters(outer_support_stiffness=1e3, contact_stiffness=1e3)
    cond = OperatingCondition.from_rpm(1000, 0, radial_load=1e4)
    with pytest.raises(InvalidParameterError, match="'radial_load'.*compress one element"):
        simulate(nu1004, cond, None, duration=0.05, fs=20000, params=p)


def test_a_support_too_soft_for_the_output_is_refused_before_the_simulation(nu1004):
    # k_s = 1e-6 N/m gave casing channels of exactly 0 (the rounding of a 3e8 m position)
    p = ModelParameters(outer_support_stiffness=1e-6)
    with pytest.raises(InvalidParameterError, match="'outer_support_stiffness'.*300 N/m"):
        simulate(nu1004, COND, None, duration=0.05, fs=20000, params=p)
    p = ModelParameters(outer_support_stiffness=250.0, unbalance_inner=10.0)  # 310 N / 250
    with pytest.raises(InvalidParameterError, match="'outer_support_stiffness'.*310 N/m"):
        simulate(nu1004, COND, None, duration=0.05, fs=20000, params=p)


def test_divergence_raises_simulation_error(nu1004):
    # The kernel's divergence guard (races further apart than its limit) ends in a
    # SimulationError naming the time: here with a limit of 1 nm.
    from cmtool.model._simulate import _raise_failure, _setup

    setup = _setup(nu1004, COND, None, duration=0.01, fs=20000, params=None, rng=1)
    run = setup.run()
    run.q_max = 1e-9
    with pytest.raises(SimulationError,
                       match=r"diverged at [0-9.e]+ s before t = 0 \(in the run-in"):
        list(run.blocks())
    with pytest.raises(SimulationError, match="did not converge at t = 0.5 s"):
        _raise_failure(1, np.array([0.0, 0.0, 0.5, 1e-3]), ModelParameters())


def test_step_rule_resolves_contact_and_defect(nu1004):
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    res = simulate(nu1004, cond, LocalizedDefect(location="outer_race", width=0.05e-3),
                   duration=0.01, fs=20000)
    f_high = res.static.natural_frequencies[-1]
    assert res.time_step <= 1.0 / (25 * 1.2 * f_high)
    rel = 2 * math.pi * fault_frequencies(nu1004, cond).bpfo / nu1004.n_elements
    passage = LocalizedDefect(location="outer_race", width=0.05e-3).angular_width(nu1004) / rel
    assert res.time_step <= passage / 10
    assert_allclose(1.0 / (res.fs * res.time_step), round(1.0 / (res.fs * res.time_step)))


def test_slip_spreads_the_fault_line(envelope_runs, nu1004):
    # 1 % random cage slip: the line stays within 0.5 % of BPFO but spreads, so its
    # peak falls well below the slip-free one (amplitude spread over neighbouring bins).
    exact = envelope_runs("counter-rotation", "outer_race")
    f0 = fault_frequencies(nu1004, exact.condition).bpfo
    slipping = simulate(nu1004, exact.condition, exact.defects, duration=exact.duration,
                        fs=exact.fs, params=ModelParameters(slip=0.01), rng=3)
    found, amp = fault_line(slipping, f0)
    _, amp_exact = fault_line(exact, f0)
    assert abs(found / f0 - 1.0) < 5e-3
    assert amp < 0.85 * amp_exact


def test_without_rng_a_seed_is_drawn_and_recorded(nu1004):
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    a = simulate(nu1004, cond, None, duration=0.02, fs=20000)
    b = simulate(nu1004, cond, None, duration=0.02, fs=20000, rng=a.seed)
    assert isinstance(a.seed, int)
    assert_array_equal(a.casing_acceleration, b.casing_acceleration)
    assert simulate(nu1004, cond, None, duration=0.02, fs=20000,
                    rng=np.random.default_rng(1)).seed is None



@pytest.mark.parametrize("rotation", list(SPEEDS))
def test_inner_race_line_carries_sidebands_at_the_inner_speed(envelope_runs, rotation):
    # The inner-race defect turns through the load zone once per inner-race turn: the
    # envelope shows BPFI +- f_i (model-notes, Modulation). Had the defect not moved with
    # its race, neither the line at BPFI nor these sidebands would be there.
    res = envelope_runs(rotation, "inner_race")
    ff = fault_frequencies(res.bearing, res.condition)
    freqs, spec = envelope_spectrum(res.casing_acceleration[0], res.fs, band=BAND)
    for side in (-1.0, 1.0):
        f0 = ff.bpfi + side * ff.inner_modulation
        found, amp = peak_near(freqs, spec, f0, 0.005)
        assert abs(found / f0 - 1.0) < 1e-4
        assert amp > 10 * np.median(spec[np.abs(freqs - f0) < 5.0])


@pytest.mark.parametrize("rng", ["a", -1, True, 1.5])
def test_an_rng_that_is_no_seed_or_generator_is_refused(rng):
    cond = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    with pytest.raises(InvalidParameterError, match="'rng' parameter"):
        simulate(example_bearing(), cond, None, duration=0.02, fs=20000, rng=rng)


@pytest.mark.parametrize("stream", [False, True])
def test_a_seed_beyond_64_bits_is_refused_before_the_run(monkeypatch, stream):
    # the truth records the seed: it was refused only when the recording was built, after
    # the whole simulation (for a stream, after every sample was written)
    import cmtool.model._simulate as module

    def no_run(*args, **kwargs):
        raise AssertionError("the model ran")

    monkeypatch.setattr(module, "prepare_system", no_run)
    cond = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    run = simulate_stream if stream else simulate
    with pytest.raises(InvalidParameterError, match=r"'rng' parameter\. Allowed values are "
                                                    r"None, integer seeds from 0 to 2\*\*64 - 1 "
                                                    r".*but got 18446744073709551616 instead\.$"):
        run(example_bearing(), cond, None, duration=0.02, fs=20000, rng=2**64)
    monkeypatch.undo()  # the largest seed runs, and its recording is built
    res = simulate(example_bearing(), cond, None, duration=0.02, fs=20000, rng=2**64 - 1)
    assert res.to_recording().truth["seed"] == 2**64 - 1


@pytest.mark.parametrize(("kwargs", "match"), [
    # round() of an infinite sample count: OverflowError
    ({"duration": 1e308}, r"'duration' parameter: 1e\+308 s at 20000 Hz is inf samples"),
    # a step of 1 / inf = 0 s: ZeroDivisionError in the choice of the step
    ({"params": ModelParameters(transfer_frequency=1e308)},
     r"'transfer_frequency' parameter: 25 integrator steps per period of 1e\+308 Hz"),
    ({"params": ModelParameters(steps_per_period=1e308)}, r"'steps_per_period' parameter"),
])
@pytest.mark.parametrize("run", [simulate, simulate_stream])
def test_numbers_whose_step_or_length_pass_float64_are_refused_by_name(run, kwargs, match):
    bearing, condition = example_bearing(), OperatingCondition.from_rpm(1000, -625,
                                                                        radial_load=300)
    with pytest.raises(InvalidParameterError, match=match):
        run(bearing, condition, None, **{"duration": 0.1, "fs": 20_000, **kwargs})


def test_simulate_refuses_a_contact_stiffness_beyond_any_bearing():
    # K = 1e300: "The static load distribution did not converge" after some 5 s
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    with pytest.raises(InvalidParameterError, match="'contact_stiffness'"):
        simulate(example_bearing(), cond, duration=0.01, fs=20000,
                 params=ModelParameters(contact_stiffness=1e300), rng=1)


@pytest.mark.parametrize("channels", [("x", "x"), 5, None], ids=["twice", "int", "none"])
def test_casing_channels_that_are_no_tuple_of_distinct_axes_are_refused(channels):
    # ('x', 'x') failed in Recording ("Channel names must be unique"), naming no parameter;
    # 5 and None raised "'int' object is not iterable"
    from cmtool.model import simulate_stream

    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    with pytest.raises(InvalidParameterError, match=r"'channels' parameter\. Allowed values are "
                                                    r"non-empty tuples of distinct 'x' and 'y'"):
        simulate_stream(example_bearing(), cond, duration=0.01, fs=20000, rng=1,
                        channels=channels)


def test_simulate_refuses_a_sample_rate_no_recording_may_have():
    # fs = 2e9 Hz (with a step rule fine enough for it) ran, and the result's to_recording()
    # was then refused; simulate_stream refused it up front, as a RecordingError
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    fine = ModelParameters(steps_per_period=1e5)
    with pytest.raises(InvalidParameterError, match=r"^The sample rate fs = 2e\+09 Hz is too "
                                                    r"high: cmtool takes at most 1e\+09 Hz"):
        simulate(example_bearing(), cond, duration=2e-6, fs=2e9, params=fine, rng=1)


@pytest.mark.parametrize(("defect", "changes", "way"), [
    (None, {"steps_per_period": 1e300}, r"no output rate up to 1e\+09 Hz fits: "
                                        r"steps_per_period = 1e\+300 steps per period .*; lower "
                                        r"steps_per_period\.$"),
    (LocalizedDefect(location="outer_race", width=1e-300), {},
     r"no output rate up to 1e\+09 Hz fits: steps_per_defect = 10 steps across the shortest "
     r"defect passage .*; lower steps_per_defect, or give a wider defect\.$"),
    (None, {"transfer_frequency": 1e300}, r"1e\+300 Hz sets the integrator step: .*; lower "
                                          r"transfer_frequency\.$"),
], ids=["steps_per_period", "width", "transfer_frequency"])
def test_a_step_no_output_rate_can_hold_names_what_sets_it(defect, changes, way):
    # "raise fs to at least 8.23e+298 Hz": beyond the 1 GHz simulate takes, no way out
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    with pytest.raises(InvalidParameterError, match=way):
        simulate(example_bearing(), cond, defect, duration=0.01, fs=20000,
                 params=ModelParameters(**changes), rng=1)


def test_every_parameter_has_its_si_unit_in_one_place():
    # the report of `cmtool reproduce` printed 0.3 and 200.0 without units; the units
    # are one mapping beside the class, which must cover every field (and no other name)
    units = ModelParameters.units()
    assert list(units) == list(ModelParameters().to_dict())
    assert all(isinstance(u, str) and u for u in units.values())
    assert units["inner_race_mass"] == "kg" and units["damping"] == "N s/m"
    assert units["contact_stiffness"] == "N/m^n" and units["waviness"] == "m"
    assert units["transfer_frequency"] == "Hz" and units["pressure_viscosity"] == "1/Pa"


@pytest.mark.parametrize("params", [ModelParameters(slip=0.0, transfer_path=False, waviness=0.0),
                                    ModelParameters.paper()], ids=["smooth-film", "paper"])
def test_the_output_starts_on_the_running_bearing_not_at_rest(nu1004, params):
    # A run whose cage starts where another's is 20 ms later is that run 20 ms later, if
    # both start on the running bearing's path. They started from the static equilibrium
    # at rest, and the ringing of that start was in the output: 40 times the signal's RMS
    # over the first 5 ms (0.4 times later on) with the film on smooth races, 3.6 times
    # with the paper's contact; a robustness case (7140011 of the development seeds, with
    # waviness 0) had an envelope kurtosis of 944 from it. The run-in before t = 0 is
    # simulated and discarded.
    cond = OperatingCondition.from_rpm(1881.31, 0.0, radial_load=382.56)  # outer race at rest
    fs, shift = 51_200.0, 1024
    cage = 2.0 * math.pi * fault_frequencies(nu1004, cond).ftf
    a = simulate(nu1004, cond, None, duration=0.1, fs=fs, params=params,
                 rng=1).casing_acceleration[0]
    b = simulate(nu1004, cond, None, duration=0.1 - shift / fs, fs=fs,
                 params=params.replace(cage_angle=cage * shift / fs), rng=1).casing_acceleration[0]
    assert np.max(np.abs(b - a[shift:shift + b.size])) < 1e-5 * np.std(a)
