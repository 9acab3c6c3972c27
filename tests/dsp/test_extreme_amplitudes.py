"""Finite signals of extreme amplitude: computed exactly scaled by a power of two, or refused.

Squares of 1e160 overflow float64 and squares of 1e-170 underflow; the functions scale
such a signal by an exact power of two first, so the result is the ordinary one scaled
(to rounding), and refuse by name a result float64 cannot hold. Amplitudes within
1e-120..1e120 are computed as before (bit-identical).
"""

import warnings

import numpy as np
import pytest

from cmtool import InvalidParameterError, dsp

FS = 10_000.0
X = np.random.default_rng(0).standard_normal(4096)
PHASE = 30.0 * np.arange(4096) / FS


@pytest.fixture(autouse=True)
def no_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow RuntimeWarning on stderr
        yield


def close(got, want, scale, power=1):
    assert np.all(np.isfinite(got))
    err = np.max(np.abs(got / scale**power - want)) / np.max(np.abs(want))
    assert err < 1e-13, err


@pytest.mark.parametrize("scale", [1e160, 1e300, 1e-170, 1e-300])
def test_envelopes_scale_with_the_signal(scale):
    close(dsp.envelope(X * scale), dsp.envelope(X), scale)
    close(dsp.envelope(X * scale, FS, band=(1000.0, 3000.0)),
          dsp.envelope(X, FS, band=(1000.0, 3000.0)), scale)
    close(dsp.envelope_spectrum(X * scale, FS, squared=False).amplitude,
          dsp.envelope_spectrum(X, FS, squared=False).amplitude, scale)
    close(dsp.band_envelope(X * scale, FS, (1000.0, 3000.0), squared=False).values,
          dsp.band_envelope(X, FS, (1000.0, 3000.0), squared=False).values, scale)
    close(dsp.order_spectrum(X * scale, FS, PHASE, samples_per_cycle=64).amplitude,
          dsp.order_spectrum(X, FS, PHASE, samples_per_cycle=64).amplitude, scale)


@pytest.mark.parametrize("scale", [1e130, 1e-130])
def test_squared_envelopes_scale_with_the_square_where_float64_holds_it(scale):
    close(dsp.envelope(X * scale, squared=True), dsp.envelope(X, squared=True), scale, 2)
    close(dsp.envelope_spectrum(X * scale, FS).amplitude, dsp.envelope_spectrum(X, FS).amplitude,
          scale, 2)
    close(dsp.band_envelope(X * scale, FS, (1000.0, 3000.0)).values,
          dsp.band_envelope(X, FS, (1000.0, 3000.0)).values, scale, 2)


def test_an_unrepresentable_squared_envelope_is_refused_by_name():
    message = r"'x' parameter.*squared envelope.*float64 can hold.*beyond 1e154"
    for call in (lambda x: dsp.envelope(x, squared=True),
                 lambda x: dsp.envelope_spectrum(x, FS),
                 lambda x: dsp.band_envelope(x, FS, (1000.0, 3000.0))):
        with pytest.raises(InvalidParameterError, match=message):
            call(X * 1e160)


@pytest.mark.parametrize("scale", [1e100, 1e-100])
def test_welch_refuses_amplitudes_whose_fourth_power_float64_cannot_sum(scale):
    with pytest.raises(InvalidParameterError, match=r"'x'.*within 1e-60 and 1e60.*samples 0 to"):
        dsp.envelope_spectrum_welch(X * scale, FS, nperseg=1024)
    assert dsp.envelope_spectrum_welch(X * 1e50, FS, nperseg=1024).amplitude.max() > 0


@pytest.mark.parametrize("scale", [1e150, 1e-150])
def test_kurtosis_weights_are_scale_free(scale):
    x = X.copy()
    x[::500] += 8
    kw = dict(scales=[3, 5, 7], weights="kurtosis")
    close(dsp.multiscale_morphological_filter(x * scale, **kw),
          dsp.multiscale_morphological_filter(x, **kw), scale)


def test_cepstrum_of_a_subnormal_signal():
    y = dsp.cepstrum_prewhiten(X * 1e-310)  # |X| of such a signal underflows
    close(y, dsp.cepstrum_prewhiten(X), 1.0)


def test_ordinary_amplitudes_are_computed_as_given():
    for scale in (1e-100, 1e100):  # inside the safe range: no scaling at all
        x = X * scale
        assert np.array_equal(dsp.envelope(x), dsp._envelope._magnitude(
            *dsp._envelope._band_and_hilbert(x, None, None, 1), False))


@pytest.mark.parametrize("dtype", [np.float32, np.float16])
def test_single_precision_signals_give_no_overflow_warning(dtype):
    # the safe range was compared in the signal's own dtype, where 2**400 overflows
    x = X.astype(dtype)
    dsp.envelope(x)
    dsp.envelope(x, FS, band=(1000.0, 3000.0), squared=True)
    dsp.envelope_spectrum(x, FS)
    dsp.band_envelope(x, FS, (1000.0, 3000.0))
    dsp.envelope_order_spectrum(x, FS, PHASE, band=(1000.0, 3000.0))
    dsp.cepstrum_prewhiten(x)


@pytest.mark.parametrize("scale", [1e20, 1e-25])
def test_float32_signals_whose_squares_float32_cannot_hold_are_computed_in_float64(scale):
    # the FFTs keep float32, so the squared envelope of 1e20 was inf (a NaN spectrum)
    # and that of 1e-25 zero
    x = (X * scale).astype(np.float32)
    wide = x.astype(np.float64)
    for squared in (False, True):
        got = dsp.envelope(x, FS, band=(1000.0, 3000.0), squared=squared)
        assert np.array_equal(got, dsp.envelope(wide, FS, band=(1000.0, 3000.0),
                                                squared=squared))
        assert np.array_equal(dsp.envelope_spectrum(x, FS, squared=squared).amplitude,
                              dsp.envelope_spectrum(wide, FS, squared=squared).amplitude)
    assert dsp.envelope_spectrum(x, FS).amplitude.max() > 0


def test_float16_squared_envelopes_are_formed_in_float32():
    x = (300 * X).astype(np.float16)  # squares above 65504 overflowed float16
    got = dsp.envelope(x, squared=True)
    assert got.dtype == np.float32
    assert np.array_equal(got, dsp.envelope(x.astype(np.float32), squared=True))
    assert np.all(np.isfinite(dsp.envelope_spectrum(x, FS).amplitude))


def test_ordinary_float32_signals_are_computed_in_float32_as_given():
    x = X.astype(np.float32)
    for scale in (1e-12, 1.0, 1e12):
        xs = x * np.float32(scale)
        want = dsp._envelope._magnitude(*dsp._envelope._band_and_hilbert(xs, None, None, 1),
                                        True)
        got = dsp.envelope(xs, squared=True)
        assert got.dtype == np.float32
        assert np.array_equal(got, want)


@pytest.mark.parametrize("peak", [1e308, 1.7e308])
def test_linear_transforms_of_a_signal_near_the_largest_float64_are_finite(peak):
    # the FFT sums the samples: at 1e308 the amplitude spectrum and the analytic signal
    # were inf and NaN, though every value of them fits float64
    x = X / np.max(np.abs(X))
    y = x * peak
    close(dsp.amplitude_spectrum(y, FS).amplitude, dsp.amplitude_spectrum(x, FS).amplitude,
          peak)
    close(dsp.amplitude_spectrum(y, FS, detrend=True).amplitude,
          dsp.amplitude_spectrum(x, FS, detrend=True).amplitude, peak)
    z = dsp.analytic_signal(y)
    close(z.real, dsp.analytic_signal(x).real, peak)
    close(z.imag, dsp.analytic_signal(x).imag, peak)


@pytest.mark.parametrize("peak", [1e308, 1e-300])
def test_spectral_kurtosis_is_scale_free_up_to_the_largest_float64(peak):
    # the mean of samples near 1e308 overflowed: every band's kurtosis came out 0 and the
    # best band was the whole spectrum
    x = X.copy()
    x[::300] += 6.0
    x /= np.max(np.abs(x))
    kg = dsp.fast_kurtogram(x * peak, FS, nlevel=4)
    want = dsp.fast_kurtogram(x, FS, nlevel=4)
    assert kg.best_band == want.best_band and kg.best_band.kurtosis > 1
    assert np.array_equal(kg.kurtosis, want.kurtosis)
    _, sk = dsp.spectral_kurtosis(x * peak, FS, nperseg=64)
    np.testing.assert_allclose(sk, dsp.spectral_kurtosis(x, FS, nperseg=64)[1], atol=1e-12)


@pytest.mark.parametrize("method", ["decimated", "stationary"])
@pytest.mark.parametrize("threshold", ["universal", "sure"])
def test_wavelet_denoising_of_a_signal_near_the_largest_float64(method, threshold):
    # the stationary transform's sums overflowed to inf and NaN at 1.7e308, the
    # decimated one warned of an overflow at 1e308; the shrinkage scales with the signal
    x = X / np.max(np.abs(X)) * 1.5
    scale = 2.0**1023  # exact: the result is the ordinary one times it
    kw = dict(method=method, threshold=threshold)
    got = dsp.wavelet_denoise(x * scale, **kw)
    assert np.array_equal(got / scale, dsp.wavelet_denoise(x, **kw))


@pytest.mark.parametrize("peak", [3e38, 1e-40])
def test_float32_signals_whose_sums_float32_cannot_hold_are_computed_in_float64(peak):
    # the FFTs keep float32, where the bounds of safe_exponent (float64's) never scaled:
    # at 3e38 the analytic signal was NaN, the kurtogram's and spectral kurtosis' bands
    # all 0, the SURE denoising NaN and band_envelope blamed a 'values' parameter; the
    # cepstrum of a subnormal float32 signal was NaN
    x = (X / np.max(np.abs(X)) * peak).astype(np.float32)
    wide = x.astype(np.float64)
    calls = [dsp.analytic_signal, dsp.cepstrum_prewhiten,
             lambda s: dsp.fast_kurtogram(s, FS, nlevel=4).kurtosis,
             lambda s: dsp.spectral_kurtosis(s, FS, nperseg=64)[1],
             lambda s: dsp.wavelet_denoise(s, threshold="sure", method="stationary"),
             lambda s: dsp.wavelet_denoise(s),
             lambda s: dsp.band_envelope(s, FS, (1000.0, 3000.0), squared=False).values]
    for call in calls:
        got = call(x)
        assert np.all(np.isfinite(got))
        assert np.array_equal(got, call(wide))


def test_ordinary_float32_signals_keep_float32_in_linear_transforms():
    x = X.astype(np.float32) * np.float32(1e20)  # sums far below float32's overflow
    assert dsp.analytic_signal(x).dtype == np.complex64
    assert dsp.cepstrum_prewhiten(x).dtype == np.float32
