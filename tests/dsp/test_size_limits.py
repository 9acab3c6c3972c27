"""Sizes beyond any use (nfft, SE length, ...) are refused by name before anything is allocated.

Each call below would, without its check, ask for hundreds of GiB (a MemoryError, or
swapping): the check must come first. ``tracemalloc`` (which numpy reports its buffers
to) shows that nothing large was allocated before the error.
"""

import tracemalloc

import numpy as np
import pytest

from cmtool.dsp import (
    amplitude_spectrum,
    envelope_order_spectrum,
    envelope_spectrum,
    envelope_spectrum_welch,
    order_spectrum,
    structuring_element,
)
from cmtool.dsp._common import MAX_PADDING, NFFT_ALLOWANCE, check_nfft
from cmtool.exceptions import InvalidParameterError

FS = 10_000.0
N = 20_000


def refused_without_allocating(call, match):
    """Assert ``call()`` raises InvalidParameterError matching ``match``, allocating < 16 MiB."""
    tracemalloc.start()
    try:
        with pytest.raises(InvalidParameterError, match=match):
            call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 16 * 2**20, peak


@pytest.fixture(scope="module")
def signal():
    return np.random.default_rng(0).standard_normal(N)


@pytest.mark.parametrize("spectrum", [amplitude_spectrum, envelope_spectrum])
def test_huge_nfft_is_refused_naming_the_limit(signal, spectrum):
    refused_without_allocating(
        lambda: spectrum(signal, FS, nfft=2**36),
        r"'nfft' parameter.*integers from 20000 to 134217728 \(zero padding to at most 4 "
        r"times the signal length, or to 2\*\*27 FFT samples.*but got 68719476736 instead")


def test_huge_nfft_of_welch_segments_is_refused(signal):
    refused_without_allocating(
        lambda: envelope_spectrum_welch(signal, FS, nperseg=256, nfft=2**36),
        r"'nfft'.*integers from 256 to 134217728 \(.*4 times the segment length nperseg")


def test_the_allowance_is_shared_by_the_rows(monkeypatch):
    # a small allowance, so that going past it allocates little even without the check
    monkeypatch.setattr("cmtool.dsp._common.NFFT_ALLOWANCE", 4096)
    x = np.ones((4, 100))
    with pytest.raises(InvalidParameterError,
                       match=r"'nfft'.*from 100 to 1024 .*2\*\*12 FFT samples over all 4 rows"):
        amplitude_spectrum(x, FS, nfft=1025)
    assert amplitude_spectrum(x, FS, nfft=1024).nfft == 1024
    assert amplitude_spectrum(x[0], FS, nfft=4096).nfft == 4096


@pytest.mark.parametrize("call", [order_spectrum, envelope_order_spectrum])
def test_huge_nfft_of_an_order_spectrum_is_refused(signal, call):
    phase = 10.0 * np.arange(N) / FS
    kwargs = {"band": (1000.0, 3000.0)} if call is envelope_order_spectrum else {}
    refused_without_allocating(
        lambda: call(signal, FS, phase, nfft=2**40, **kwargs),
        r"'nfft'.*(zero padding to at most 4 times the segment length).*but got "
        r"1099511627776 instead")


def test_nfft_bound_is_the_larger_of_the_padding_and_the_allowance():
    n = NFFT_ALLOWANCE  # a long signal: 4 times its length is the bound
    assert check_nfft(MAX_PADDING * n, n) == MAX_PADDING * n
    with pytest.raises(InvalidParameterError, match=rf"from {n} to {MAX_PADDING * n} "):
        check_nfft(MAX_PADDING * n + 1, n)
    assert check_nfft(NFFT_ALLOWANCE, 10) == NFFT_ALLOWANCE  # a short one: the allowance
    with pytest.raises(InvalidParameterError, match=r"but got an integer of 100 bits"):
        check_nfft(2**99, 10)
    assert check_nfft(NFFT_ALLOWANCE // 4, 100, rows=4) == NFFT_ALLOWANCE // 4
    with pytest.raises(InvalidParameterError, match=r"over all 4 rows"):
        check_nfft(NFFT_ALLOWANCE // 4 + 1, 100, rows=4)
    with pytest.raises(InvalidParameterError, match=r"2\*\*27 FFT samples of the 3 times finer "
                       r"angular grid over all 4 rows"):
        check_nfft(NFFT_ALLOWANCE // 12 + 1, 100, rows=4, fine=3)
    assert check_nfft(None, 10) == 10
    with pytest.raises(InvalidParameterError, match=r"'nfft'.*integers >= 10, but got 9"):
        check_nfft(9, 10)


@pytest.mark.parametrize("shape", ["flat", "triangle", "semicircle"])
def test_huge_structuring_element_is_refused(shape):
    refused_without_allocating(
        lambda: structuring_element(2**36, shape),
        r"'length' parameter.*integers from 1 to 134217728 \(2\*\*27 samples.*but got "
        r"68719476736 instead")


def test_padding_beyond_the_signal_needs_a_fast_length():
    # 10**8 + 7 is prime: Bluestein's transform took GiBs for a 4096-sample signal
    x = np.ones(4096)
    with pytest.raises(InvalidParameterError, match=r"'nfft'.*no prime factor above 5 \(e\.g\. "
                       r"100663296\) when padding beyond 4 times the signal length.*100000007"):
        amplitude_spectrum(x, FS, nfft=10**8 + 7)
    with pytest.raises(InvalidParameterError, match=r"'nfft'.*segment length nperseg"):
        envelope_spectrum_welch(x, FS, nperseg=256, nfft=1031)
    assert amplitude_spectrum(x, FS, nfft=16381).nfft == 16381  # within 4 times: any length
    assert amplitude_spectrum(x, FS, nfft=2**20).nfft == 2**20
