"""Every public signal function rejects empty, NaN and bad fs with the standard message."""

import numpy as np
import pytest

from cmtool import dsp
from cmtool.exceptions import InvalidParameterError

FS = 1000.0

# name -> call(x, fs); x is the signal under test
CALLS = {
    "erosion": lambda x, fs: dsp.erosion(x, 1),
    "opening": lambda x, fs: dsp.opening(x, 1),
    "morphological_filter": lambda x, fs: dsp.morphological_filter(x, 1),
    "multiscale_morphological_filter": lambda x, fs: dsp.multiscale_morphological_filter(
        x, scales=[1]),
    "wavelet_denoise": lambda x, fs: dsp.wavelet_denoise(x),
    "cepstrum_prewhiten": lambda x, fs: dsp.cepstrum_prewhiten(x),
    "analytic_signal": lambda x, fs: dsp.analytic_signal(x),
    "envelope": lambda x, fs: dsp.envelope(x, fs, band=(10.0, 100.0)),
    "bandpass": lambda x, fs: dsp.bandpass(x, fs, (10.0, 100.0)),
    "amplitude_spectrum": lambda x, fs: dsp.amplitude_spectrum(x, fs),
    "envelope_spectrum": lambda x, fs: dsp.envelope_spectrum(x, fs),
    "envelope_spectrum_welch": lambda x, fs: dsp.envelope_spectrum_welch(x, fs, nperseg=16),
    "fast_kurtogram": lambda x, fs: dsp.fast_kurtogram(x, fs, nlevel=1),
    "spectral_kurtosis": lambda x, fs: dsp.spectral_kurtosis(x, fs, nperseg=16),
    "sqrt_amplitude": lambda x, fs: dsp.sqrt_amplitude(x),
    "indicators": lambda x, fs: dsp.indicators(x),
}
NEEDS_FS = ["envelope", "bandpass", "amplitude_spectrum", "envelope_spectrum",
            "envelope_spectrum_welch", "fast_kurtogram", "spectral_kurtosis"]


def _numbers(result):
    """The numeric arrays of any result type of cmtool.dsp."""
    if isinstance(result, dict):
        return [np.asarray(v) for v in result.values()]
    if isinstance(result, tuple):
        return [np.asarray(v) for v in result]
    if isinstance(result, dsp.Spectrum):
        return [result.freqs, result.amplitude]
    if isinstance(result, dsp.Kurtogram):
        return [result.kurtosis, np.asarray(result.best_band.center)]
    return [np.asarray(result)]


@pytest.mark.parametrize("name", sorted(CALLS))
def test_good_input_runs(name):
    result = CALLS[name](np.random.default_rng(0).standard_normal(256), FS)
    arrays = _numbers(result)
    assert arrays and all(a.size > 0 and np.all(np.isfinite(a)) for a in arrays), name


@pytest.mark.parametrize("name", sorted(CALLS))
def test_empty(name):
    with pytest.raises(InvalidParameterError, match="'x' parameter. Allowed values are non-empty"):
        CALLS[name](np.array([]), FS)


@pytest.mark.parametrize("name", sorted(CALLS))
def test_nan(name):
    x = np.ones(256)
    x[100] = np.nan
    with pytest.raises(InvalidParameterError, match="'x' parameter.*finite"):
        CALLS[name](x, FS)


@pytest.mark.parametrize("name", NEEDS_FS)
@pytest.mark.parametrize("fs", [0.0, -10.0, np.inf, None])
def test_bad_fs(name, fs):
    with pytest.raises(InvalidParameterError,
                       match="'fs' parameter. Allowed values are positive finite numbers"):
        CALLS[name](np.ones(256), fs)


@pytest.mark.parametrize("name", sorted(CALLS))
def test_read_only_input_gives_the_same_result(name):
    # Recording.data is read-only: a function must not need to write into its input
    x = np.random.default_rng(0).standard_normal(256)
    expected = _numbers(CALLS[name](x, FS))
    frozen = x.copy()
    frozen.flags.writeable = False
    got = _numbers(CALLS[name](frozen, FS))
    assert len(got) == len(expected)
    for a, b in zip(got, expected, strict=True):
        np.testing.assert_array_equal(a, b)


HUGE = 10**400  # an int beyond float64, of 401 digits


@pytest.mark.parametrize(("call", "name"), [
    # a bare OverflowError: "int too large to convert to float"
    (lambda x: dsp.bandpass(x, FS, (1.0, HUGE)), "band"),
    (lambda x: dsp.envelope(x, FS, band=(-HUGE, 100.0)), "band"),
    # refused, but with all 401 digits in the message
    (lambda x: dsp.wavelet_denoise(x, level=HUGE), "level"),
    (lambda x: dsp.fast_kurtogram(x, FS, nlevel=HUGE), "nlevel"),
    (lambda x: dsp.spectral_kurtosis(x, FS, nperseg=HUGE), "nperseg"),
    (lambda x: dsp.spectral_kurtosis(x, FS, nperseg=16, noverlap=HUGE), "noverlap"),
    (lambda x: dsp.rms(x, axis=HUGE), "axis"),
    (lambda x: dsp.erosion(x, HUGE), "se"),
    (lambda x: dsp.harmonic_family(dsp.amplitude_spectrum(x, FS), 1e-300, tol=1.0,
                                   n_harmonics=HUGE), "n_harmonics"),  # a bare OverflowError
    (lambda x: dsp.angular_resample(x, FS, np.arange(x.size) * 0.01, samples_per_cycle=HUGE),
     "samples_per_cycle"),  # a bare OverflowError
])
def test_an_int_beyond_float64_is_refused_by_its_size(call, name):
    x = np.random.default_rng(0).standard_normal(256)
    if name == "n_harmonics":  # within the spectrum, that many harmonics are found
        assert len(dsp.harmonic_family(dsp.amplitude_spectrum(x, FS), 100.0, tol=1.0,
                                       n_harmonics=HUGE).lines) == 4
    with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{name}' ") as err:
        call(x)
    assert "integer of 1329 bits" in str(err.value) and "0000000000" not in str(err.value)


@pytest.mark.parametrize("bad", [[None] * 100_000, [1.0, HUGE], [[1.0]] * 50_000 + [[1.0, 2.0]]])
def test_a_large_or_huge_array_refused_is_described_not_printed(bad):
    # real_array printed the value given: 600 kB of "[None, None, ..." in one message
    from cmtool.diagnose import ModelPrediction

    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'freqs' ") as err:
        ModelPrediction(fault="outer_race", defect_width_mm=0.5, radial_load=1.0,
                        band_hz=(1.0, 2.0), freqs=bad, ratio=np.zeros(3))
    assert len(str(err.value)) < 300, str(err.value)[:300]
    with pytest.raises(InvalidParameterError, match=r"got \[None\] instead"):  # short: as is
        dsp.zero_phase_gain([None], FS, (10.0, 100.0))
