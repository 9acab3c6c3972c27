"""Angular resampling contract: exact sample values, grid of phases, limits and error messages."""

import math
import re
import warnings

import numpy as np
import pytest
from scipy import ndimage

from cmtool import InvalidParameterError
from cmtool.dsp import angular_resample, order_spectrum
from cmtool.dsp._angular import UpsamplingError, fine_grid

FS = 5000.0
T = np.arange(20_000) / FS
CHIRP = 20.0 * T + 2.0 * T**2  # 20 -> 36 cycles/s
TONE = np.cos(2 * np.pi * CHIRP)


def _steps(phase, spc):
    """Independent grid: every whole step k / spc inside [phase[0], phase[-1]]."""
    return np.arange(math.ceil(phase[0] * spc), math.floor(phase[-1] * spc) + 1) / spc


# --- exact values ---------------------------------------------------------------------------

@pytest.mark.parametrize("spline_order", [1, 3])
def test_four_samples_one_step_apart_come_back_unchanged(spline_order):
    # one angular step per input sample (spc * rate == fs exactly): no finer grid, no
    # filter, and both interpolations pass through the samples; 4 samples are enough
    x = np.array([1.0, -2.0, 3.0, 0.5])
    y, cycles = angular_resample(x, 1.0, 0.5 * np.arange(4), samples_per_cycle=2,
                                 spline_order=spline_order)
    np.testing.assert_allclose(y, x, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(cycles, [0.0, 0.5, 1.0, 1.5])  # both ends are whole steps


@pytest.mark.parametrize("n", [6, 64])
def test_values_are_the_linear_and_cubic_mirror_spline_interpolants(rng, n):
    # a constant speed far from 0 (as a fault phase late in a run): the positions of the
    # steps are (cycles - phase[0]) / step, and the values there are np.interp (linear)
    # and scipy's cubic B-spline with mirror ends (cubic), up to the ends
    x = rng.standard_normal(n)
    phase = 1000.3 + 0.37 * np.arange(n)  # 1.48 steps per sample: no finer grid
    expected_cycles = _steps(phase, 4)
    where = (expected_cycles - 1000.3) / 0.37
    lin, c_lin = angular_resample(x, 1.0, phase, samples_per_cycle=4, spline_order=1)
    cub, c_cub = angular_resample(x, 1.0, phase, samples_per_cycle=4)
    np.testing.assert_allclose(c_lin, expected_cycles, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(c_cub, c_lin)
    np.testing.assert_allclose(lin, np.interp(where, np.arange(n), x), rtol=0, atol=1e-9)
    np.testing.assert_allclose(cub, ndimage.map_coordinates(x, [where], order=3, mode="mirror"),
                               rtol=0, atol=1e-9)


def test_a_constant_signal_stays_constant_up_to_both_ends_through_the_decimation():
    # spc 32 on a 20-36 cycles/s phase at 5 kHz needs the finer grid and the FIR: its
    # padding must not pull the ends of a constant towards 0
    y, _ = angular_resample(np.full(T.size, 2.5), FS, CHIRP, samples_per_cycle=32)
    np.testing.assert_allclose(y, 2.5, rtol=1e-12)


def test_twice_finer_grid_is_decimated_and_keeps_every_whole_step():
    # spc 130: a step of the 20 cycles/s start is 1.9 input samples, so the grid is 2x finer
    y, cycles = angular_resample(np.cos(2 * np.pi * 5 * CHIRP), FS, CHIRP, samples_per_cycle=130)
    np.testing.assert_allclose(cycles, _steps(CHIRP, 130), rtol=0, atol=1e-12)
    err = np.abs(y - np.cos(2 * np.pi * 5 * cycles))[500:-500]
    assert err.max() < 1e-4


def test_the_grid_holds_every_whole_step_of_an_offset_phase():
    phase = 10.0 + CHIRP + 0.949 / 32  # starts just below a step, ends inside one
    _, cycles = angular_resample(TONE, FS, phase, samples_per_cycle=32)
    np.testing.assert_allclose(cycles, _steps(phase, 32), rtol=0, atol=1e-12)


def test_two_samples_per_cycle_is_allowed():
    y, cycles = angular_resample(TONE, FS, CHIRP, samples_per_cycle=2)
    assert y.shape == cycles.shape and cycles.size == math.floor(CHIRP[-1] * 2) + 1


# --- limits ---------------------------------------------------------------------------------

def test_a_rate_at_exactly_one_64th_of_its_mean_is_accepted():
    # lowest rate 1/128, mean 1.5 / 3 = 0.5 cycles per sample (more is refused: order 1
    # above fs/2)
    phase = np.array([0.0, 1.0, 96.0, 192.0]) / 128
    y, cycles = angular_resample(np.arange(4.0), 1.0, phase, samples_per_cycle=2)
    assert y.shape == (4,)
    np.testing.assert_allclose(cycles, np.arange(4) / 2)


def test_a_phase_turning_exactly_two_coarse_steps_of_the_fine_grid_is_accepted():
    # q = 2, 4 fine samples (0, 0.25, 0.5, 0.75): 2 q, the fewest accepted
    y, cycles = angular_resample(np.ones(4), 1.0, np.array([0.0, 0.3, 0.6, 0.995]),
                                 samples_per_cycle=2)
    np.testing.assert_array_equal(cycles, [0.0, 0.5])
    np.testing.assert_allclose(y, 1.0)


def test_upsampling_limit_is_64_per_input_sample_plus_2_to_the_20():
    phase = np.arange(4) / 3  # one cycle over 4 samples
    limit = 64 * 4 + (1 << 20)
    y, cycles = angular_resample(np.ones(4), 1.0, phase, samples_per_cycle=limit - 1)
    assert y.shape == (limit,) and cycles[-1] == 1.0
    with pytest.raises(UpsamplingError, match="'samples_per_cycle'"):
        angular_resample(np.ones(4), 1.0, phase, samples_per_cycle=limit)


def test_mean_rate_is_the_cycles_turned_over_the_duration():
    phase = 1000.0 + CHIRP
    s = order_spectrum(TONE, FS, phase, samples_per_cycle=32)
    duration = (T.size - 1) / FS
    assert s.mean_rate_hz == pytest.approx((CHIRP[-1] - CHIRP[0]) / duration, rel=1e-12)
    assert s.mean_rate_hz == pytest.approx(20.0 + 2.0 * duration, rel=1e-12)


@pytest.mark.parametrize("spc", [32, 130, 512])
def test_fine_grid_is_the_coarsest_alias_free_one(spc):
    phi = 3.1 + CHIRP
    y, q, first, mean = fine_grid(TONE, FS, phi, spc, 3)
    lowest = np.min(np.diff(phi)) * FS
    assert spc * q * lowest >= FS * (1 - 1e-9) and (q == 1 or spc * (q - 1) * lowest < FS)
    assert first % q == 0 and first / (spc * q) >= phi[0] > (first - q) / (spc * q)
    last = (first + y.shape[-1] - 1) / (spc * q)
    assert last <= phi[-1] < last + 1 / (spc * q)  # the whole phase, not beyond
    assert mean == pytest.approx((phi[-1] - phi[0]) * FS / (T.size - 1), rel=1e-12)


@pytest.mark.parametrize("spc", [32, 130, 512])
def test_fine_grid_multiple_keeps_the_whole_blocks_of_q_inside_the_phase(spc):
    phi = 3.1 + CHIRP
    full, q, first, _ = fine_grid(TONE, FS, phi, spc, 3)
    y, q2, first2, _ = fine_grid(TONE, FS, phi, spc, 3, multiple=True)
    assert (q2, first2) == (q, first)
    assert y.shape[-1] == full.shape[-1] // q * q
    np.testing.assert_array_equal(y, full[:y.shape[-1]])


def test_exact_integer_step_ratio_needs_no_finer_grid():
    # 64 steps per cycle at 78.125 cycles/s is exactly 5 kHz: q = 1, not 2
    phi = np.arange(T.size) / 64  # steps of exactly 1/64 cycle per sample
    _, q, _, _ = fine_grid(TONE, FS, phi, 64, 3)
    assert q == 1
    _, q, _, _ = fine_grid(TONE, FS, phi, 32, 3)  # exactly half as fine: q = 2
    assert q == 2


# --- errors ---------------------------------------------------------------------------------

def _message(name, allowed, got):
    return (f"Invalid value for the '{name}' parameter. Allowed values are {allowed}, "
            f"but got {got} instead.")


def _no_tachometer(t):
    raise ValueError("no tachometer")


MONOTONIC = ("strictly monotonic phases (a fault phase whose speed keeps its sign; split the "
             "recording where it changes)")
SMALL = dict(x=np.ones(4), fs=1.0, samples_per_cycle=2)
MESSAGES = {
    "raising callable": (dict(phase=_no_tachometer), _message(
        "phase", "callables of time returning numbers", "'one raising no tachometer'")),
    "callable shape": (dict(phase=lambda t: t[:10]), _message(
        "phase", "callables returning one finite phase per time", "'shape (10,)'")),
    "text phase": (dict(phase="fast"), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)", "'phases of text'")),
    "callable returning text": (dict(phase=lambda t: ["x"] * t.size), _message(
        "phase", "callables returning one finite phase per time", "'phases of text'")),
    # numbers written as text were cast to the phase they spell
    "numeric text phase": (dict(phase=CHIRP.astype(str)), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)", "'phases of text'")),
    "bytes phase": (dict(phase=np.full(T.size, b"x")), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)", "'phases of bytes'")),
    "record phase": (dict(phase=np.zeros(T.size, dtype=[("a", "f8"), ("b", "f8")])), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)",
        "\"phases of [('a', '<f8'), ('b', '<f8')]\"")),
    "object phase": (dict(phase=np.full(T.size, "x", dtype=object)), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)",
        "'phases of Python objects'")),
    "ragged phase": (dict(phase=[[0.0], [1.0, 2.0]]), _message(
        "phase", "1-D arrays of phases or callables of time", "'list'")),
    "nan phase": (dict(phase=np.where(T > 1, np.nan, CHIRP)), _message(
        "phase", "1-D arrays of 20000 finite phases (one per sample)",
        "'a phase holding NaN or Inf'")),
    "inf from callable": (dict(phase=lambda t: np.where(t > 1, np.inf, t)), _message(
        "phase", "callables returning one finite phase per time",
        "'a phase holding NaN or Inf'")),
    "constant phase": (dict(phase=np.zeros(T.size)), _message(
        "phase", "strictly monotonic phases", "'a phase that does not advance'")),
    "reversing phase": (dict(phase=np.concatenate([CHIRP[:10_000], CHIRP[10_000:][::-1]])),
                        _message("phase", MONOTONIC, "'a phase that stalls or reverses at "
                                 "t = 2 s'")),
    "spline 2": (dict(spline_order=2), _message(
        "spline_order", "1 (linear) and 3 (cubic B-spline)", "2")),
    # an array was compared element by element: numpy's "truth value ... is ambiguous"
    "spline array": (dict(spline_order=np.array([3, 3])), _message(
        "spline_order", "1 (linear) and 3 (cubic B-spline)", "array([3, 3])")),
    "x of 3": (dict(x=np.ones(3), fs=1.0, phase=np.arange(3.0)), _message(
        "x", "signals of at least 4 samples", "'a signal of 3 samples'")),
    "x of 2": (dict(x=np.ones(2), fs=1.0, phase=np.arange(2.0)), _message(
        "x", "signals of at least 4 samples", "'a signal of 2 samples'")),
    "x of 1": (dict(x=np.ones(1), fs=1.0, phase=np.arange(1.0)), _message(
        "x", "arrays with at least 2 samples", "'an array of 1 samples'")),
    "rate near 0": (dict(SMALL, phase=np.array([0.0, 1.0, 131.0, 196.0])), _message(
        "phase", "phases whose rate stays above 1/64 of its mean (trim the recording where "
        "the speed is near zero)", "'a rate falling to 1 cycles/s against a mean of 65.33'")),
    "turns too little": (dict(SMALL, phase=10.0 + np.array([0.0, 0.2, 0.4, 0.6])), _message(
        "phase", "phases that turn at least 2 steps of 1/samples_per_cycle",
        "'a phase turning 0.6 cycles'")),
    "upsampling": (dict(SMALL, phase=np.arange(4) / 3, samples_per_cycle=1048833), _message(
        "samples_per_cycle", "values giving at most 64 angular samples per input sample",
        "1048833")),
    # radians for cycles: no samples_per_cycle is at fault (it once said "at most 64 ...,
    # but got 64")
    "phase too fast": (dict(x=TONE[:4096], phase=2 * np.pi * 1e4 * np.arange(4096) / FS,
                            samples_per_cycle=64), _message(
        "phase", "phases turning at most 0.5 cycles per input sample on average (order 1 "
        "below fs/2; a phase is in cycles, not radians)",
        "'a phase turning 12.57 cycles per input sample'")),
    # radians for cycles with few samples per cycle: the grid stayed small, so the phase
    # passed and its order 1 lay above fs/2 (a map of aliases)
    "radians, 2 per cycle": (dict(x=TONE[:4096], phase=2 * np.pi * 0.1 * np.arange(4096),
                                  samples_per_cycle=2), _message(
        "phase", "phases turning at most 0.5 cycles per input sample on average (order 1 "
        "below fs/2; a phase is in cycles, not radians)",
        "'a phase turning 0.6283 cycles per input sample'")),
}


@pytest.mark.parametrize("call", ["angular_resample", "order_spectrum", "band_envelope"])
def test_a_phase_in_radians_is_refused_however_coarse_the_grid(call):
    phase = 2 * np.pi * 0.1 * np.arange(4096)  # 0.1 cycles per sample, given in radians
    x = TONE[:4096]
    with pytest.raises(InvalidParameterError, match="'phase'.*cycles, not radians"):
        if call == "angular_resample":
            angular_resample(x, FS, phase, samples_per_cycle=2)
        elif call == "order_spectrum":
            order_spectrum(x, FS, phase, samples_per_cycle=4)
        else:
            from cmtool.dsp import band_envelope
            band_envelope(x, FS, (None, 0.4 * FS)).order_spectrum(
                lambda t: 2 * np.pi * 0.1 * FS * t, samples_per_cycle=2)
    # in cycles it is taken, and 0.5 cycles per sample (order 1 at fs/2) too
    angular_resample(x, FS, phase / (2 * np.pi), samples_per_cycle=2)
    angular_resample(x, FS, 0.5 * np.arange(4096), samples_per_cycle=2)


@pytest.mark.parametrize("kwargs, message", MESSAGES.values(), ids=MESSAGES.keys())
def test_error_messages_name_the_parameter_what_is_allowed_and_what_came(kwargs, message):
    args = {"x": TONE, "fs": FS, "phase": CHIRP, "samples_per_cycle": 32, **kwargs}
    with pytest.raises(InvalidParameterError, match=re.escape(message) + "$"):
        angular_resample(args.pop("x"), args.pop("fs"), args.pop("phase"), **args)


def _up_then_down(t):
    return np.where(t <= 1, t, 1 - 3 * (t - 1))  # ends below its start: a decreasing phase


def _down_then_jump():
    phase = -CHIRP.copy()
    phase[-1] = 1.0  # ends above its start: an increasing phase that falls from t = 0
    return phase


def _jump_at_second_sample():
    phase = CHIRP.copy()
    phase[1] = 200.0  # above the end: an increasing phase that falls after sample 1
    return phase


def _stall_at_start():
    phase = CHIRP.copy()
    phase[1] = phase[0]
    return phase


STALLS = {
    "rises then falls further": (_up_then_down(T), "0"),
    "falls then ends above": (_down_then_jump(), "0"),
    "jumps above the end": (_jump_at_second_sample(), "0.0002"),
    "stalls at once": (_stall_at_start(), "0"),
}


@pytest.mark.parametrize("phase, when", STALLS.values(), ids=STALLS.keys())
def test_direction_is_first_to_last_and_the_stall_time_is_named(phase, when):
    with pytest.raises(InvalidParameterError,
                       match=re.escape(f"stalls or reverses at t = {when} s'")):
        angular_resample(TONE, FS, phase, samples_per_cycle=32)


@pytest.mark.parametrize("phase", [
    [complex(v) for v in 0.5 * np.arange(4)],
    0.5 * np.arange(4) + 0j,       # an array too: a cast to float would drop the imaginary part
    lambda t: 0.5 * t + 0j,
], ids=["list", "array", "callable"])
def test_complex_phases_are_refused_as_phase_errors(phase):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning on the way
        with pytest.raises(InvalidParameterError, match="'phase' parameter.*(1-D arrays of 4 "
                           r"finite phases \(one per sample\)|callables returning one finite "
                           "phase per time), but got 'complex phases'"):
            angular_resample(np.ones(4), 1.0, phase, samples_per_cycle=2)


def test_a_huge_samples_per_cycle_is_shown_by_its_size():
    # the message held all 31 digits of 10**30
    with pytest.raises(InvalidParameterError, match=r"'samples_per_cycle'.*64 angular samples "
                                                    r"per input sample, but got an integer of "
                                                    r"100 bits instead"):
        angular_resample(np.ones(8), 8.0, np.arange(8.0) / 3, samples_per_cycle=10**30)


@pytest.mark.parametrize("scale", [2.0**1023, 2.0**-1000])
@pytest.mark.parametrize("rate", [10.0, 0.5])  # 0.5 cycles/s: the anti-alias filter too
def test_angular_resampling_scales_with_a_signal_near_the_float64_limits(scale, rate):
    # the cubic prefilter's sums of samples near 1e308 made every output inf or NaN,
    # without a word (order_spectrum scaled, angular_resample did not)
    x = np.random.default_rng(0).standard_normal(1024)
    x /= np.max(np.abs(x))
    want, cycles = angular_resample(x, 1000.0, lambda t: rate * t, samples_per_cycle=16)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got, got_cycles = angular_resample(x * scale, 1000.0, lambda t: rate * t,
                                           samples_per_cycle=16)
    assert np.array_equal(got / scale, want) and np.array_equal(got_cycles, cycles)
