"""One fault family tested against a spectrum's own unexplained lines."""

from __future__ import annotations

import numpy as np
import pytest

from cmtool.diagnose._family import (
    Prepared,
    family_mask,
    known_line_mask,
    line_mask,
    match_family,
)
from cmtool.diagnose._lines import Comb, FaultLines
from cmtool.diagnose._spectra import BandSpectrum

DF = 0.1
N = 10000  # 0 .. 1000 Hz
OUTER = FaultLines("outer_race", 107.3, 0.0)


def spectrum(ratio: np.ndarray, kurtosis: float = 2.0) -> BandSpectrum:
    return BandSpectrum(band=(2000.0, 4000.0), df=DF, ratio=ratio, floor=np.ones_like(ratio),
                        segments=1, kurtosis=kurtosis)


def noise(rng) -> np.ndarray:
    r = rng.exponential(size=N)
    r[:2] = 0.0
    return r


def plant(r: np.ndarray, f0: float, heights, scale: float = 1.0) -> np.ndarray:
    r = r.copy()
    for k, h in enumerate(heights, start=1):
        r[int(round(k * f0 * scale / DF))] = h
    return r


def match(r: np.ndarray, lines: FaultLines = OUTER, known=None):
    known = np.zeros((1, N), dtype=bool) if known is None else known
    return match_family(Prepared([spectrum(r)], known), lines, n_harmonics=5, tolerance=0.02,
                        sideband_orders=3, low_hz=20.0)[1]


def test_a_planted_family_is_found_at_its_scale(rng):
    m = match(plant(noise(rng), 107.3, [60, 50, 40, 30, 25], scale=1.006))
    assert m.log10_p > 10
    assert m.scale == pytest.approx(1.006, abs=0.001)
    assert [h.label for h in m.harmonics] == ["1x", "2x", "3x", "4x", "5x"]
    assert all(h.p_value < 1e-3 for h in m.harmonics)


def test_noise_alone_is_not_a_family(rng):
    levels = [match(noise(np.random.default_rng(s))).log10_p for s in range(40)]
    assert max(levels) < 2.5  # before the bands/hypotheses correction


def test_one_strong_line_is_never_a_family(rng):
    r = noise(rng)
    r[int(round(2 * 107.3 / DF))] = 1e6
    # below the detection threshold (3) even before the correction for the bands tried
    assert match(r).log10_p < 3.0


def test_a_line_rich_spectrum_weakens_the_same_family(rng):
    family = [30, 25, 22, 20, 18]
    clean = match(plant(noise(rng), 107.3, family))
    busy = noise(rng)
    busy[rng.choice(np.arange(100, N - 10), 400, replace=False)] = rng.uniform(20, 40, 400)
    rich = match(plant(busy, 107.3, family))
    assert rich.log10_p < clean.log10_p - 3


def test_harmonics_on_masked_lines_are_not_tested(rng):
    r = plant(noise(rng), 107.3, [60, 50, 40, 30, 25])
    known = np.zeros((1, N), dtype=bool)
    known[0, int(round(3 * 107.3 / DF)) - 2:int(round(3 * 107.3 / DF)) + 3] = True
    m = match(r, known=known)
    assert np.isnan(m.harmonics[2].p_value) and m.n_tested == 4


def test_sidebands_are_tested_where_the_modulation_predicts_them(rng):
    inner = FaultLines("inner_race", 162.2, 29.95)
    r = plant(noise(rng), 162.2, [60, 50, 40, 30, 25])
    for k in range(1, 6):
        for c in (-1, 1):
            r[int(round((k * 162.2 + c * 29.95) / DF))] = 40.0
    m = match(r, inner)
    assert m.sideband_log10_p > 8 and len(m.sidebands) == 10
    assert match(plant(noise(rng), 162.2, [60, 50, 40, 30, 25]), inner).sideband_log10_p < 2


def test_family_mask_covers_harmonics_half_orders_and_sidebands():
    ball = FaultLines("rolling_element", 141.1, 11.9, half_orders=True)
    m = family_mask(N, DF, ball, 1.0, 3, 0.02)
    for f in (141.1, 282.2, 70.55, 211.65, 141.1 + 3 * 11.9, 282.2 - 2 * 11.9):
        assert m[int(round(f / DF))], f
    assert not m[int(round(100.0 / DF))]


def test_the_cage_harmonics_belong_to_an_element_family_only():
    ball = FaultLines("rolling_element", 141.1, 11.9, half_orders=True,
                      modulation_harmonics=True)
    m = family_mask(N, DF, ball, 1.0, 3, 0.02)
    assert all(m[int(round(c * 11.9 / DF))] for c in (1, 2))
    m = family_mask(N, DF, ball, 1.0, 1, 0.02)  # the sidebands' orders bound them too
    assert m[int(round(11.9 / DF))] and not m[int(round(2 * 11.9 / DF))]
    race = FaultLines("inner_race", 141.1, 11.9)
    assert not family_mask(N, DF, race, 1.0, 3, 0.02)[int(round(11.9 / DF))]


def test_a_dense_family_gives_its_farthest_sidebands_back_to_the_reference(rng):
    # 4 s of envelope up to 1 kHz: half orders of 20.3 Hz with cage sidebands at
    # 4.1 Hz explain all but 5 bins; with 1 order of sidebands 136 bins are left,
    # and the first sidebands are still the family's
    df, n = 0.25, 4000
    ball = FaultLines("rolling_element", 20.3, 4.1, half_orders=True,
                      modulation_harmonics=True)
    assert (~family_mask(n, df, ball, 1.0, 3, 0.02)[80:]).sum() < 20
    r = rng.exponential(size=n)
    for k in range(1, 6):
        r[int(round(k * 20.3 / df))] = 60.0
        for c in (-1, 1):  # the first sidebands, stronger: kept out of the reference
            r[int(round((k * 20.3 + c * 4.1) / df))] = 80.0
    spec = BandSpectrum(band=(2000.0, 4000.0), df=df, ratio=r, floor=np.ones(n), segments=1,
                        kurtosis=2.0)
    _, m = match_family(Prepared([spec], np.zeros((1, n), dtype=bool)), ball, n_harmonics=5,
                        tolerance=0.02, sideband_orders=3, low_hz=20.0)
    assert all(h.p_value < 1e-3 for h in m.harmonics)
    assert m.log10_p > 10


def test_known_lines_are_masked_only_where_they_are(rng):
    r = noise(rng)
    r[int(round(29.95 / DF))] = 200.0  # 1X present
    r[int(round(3 * 29.95 / DF))] = 200.0  # 3X present
    comb = (Comb(29.95, 0.005, False, "inner_modulation"),)
    mask = known_line_mask(r, DF, comb, min_ratio=10.0)[0]
    assert mask[int(round(29.95 / DF))] and mask[int(round(3 * 29.95 / DF))]
    assert not mask[int(round(2 * 29.95 / DF))]  # no line there: nothing masked


def test_an_anchored_comb_needs_its_first_harmonics(rng):
    r = noise(rng)
    r[int(round(7 * 60.0 / DF))] = 300.0  # a line at 420 Hz, but no 60 or 120 Hz line
    comb = (Comb(60.0, 0.001, True, None),)
    assert not known_line_mask(r, DF, comb, min_ratio=10.0)[0].any()
    r[int(round(120.0 / DF))] = 50.0  # the comb's second harmonic: now it is the mains
    mask = known_line_mask(r, DF, comb, min_ratio=10.0)[0]
    assert mask[int(round(420.0 / DF))]


def test_a_skirt_is_not_a_line(rng):
    r = noise(rng)
    i = int(round(419.67 / DF))  # a strong line just inside the 420 Hz window's edge ...
    r[i - 3:i + 4] = [5, 20, 80, 300, 80, 20, 5]
    r[int(round(60.0 / DF))] = 50.0
    mask = known_line_mask(r, DF, (Comb(60.0, 0.0002, True, None),), min_ratio=10.0)[0]
    assert not mask[i]  # ... outside the tolerance: its skirt is not the mains


def test_line_mask_widths():
    m = line_mask(1000, 1.0, [100.0, 500.0], relative=0.01)
    assert m[97:104].all() and not m[95]
    assert m[493:508].all() and not m[490]


def test_the_strongest_band_is_chosen_and_read_as_it_is_alone(rng):
    inner = FaultLines("inner_race", 107.3, 23.0)  # with sidebands
    rows = [noise(rng), plant(noise(rng), 107.3, [60, 50, 40, 30, 25]),
            plant(noise(rng), 107.3, [20, 15, 10, 8, 6])]
    for k in range(1, 6):  # sidebands of the strongest band only
        for side in (-1, 1):
            rows[1][int(round((k * 107.3 + side * 23.0) / DF))] = 30.0
    known = np.zeros((3, N), dtype=bool)
    b, m = match_family(Prepared([spectrum(r) for r in rows], known), inner, n_harmonics=5,
                        tolerance=0.02, sideband_orders=3, low_hz=20.0)
    alone = [match(r, inner) for r in rows]
    assert b == 1 == int(np.argmax([a.log10_p for a in alone]))
    assert m.log10_p == alone[1].log10_p and m.scale == alone[1].scale
    assert m.sideband_log10_p == alone[1].sideband_log10_p > 5
    assert [h.p_value for h in m.harmonics] == [h.p_value for h in alone[1].harmonics]
    assert [s.snr_db for s in m.sidebands] == [s.snr_db for s in alone[1].sidebands]


def test_of_equally_strong_bands_the_first_is_chosen(rng):
    r = plant(noise(rng), 107.3, [60, 50, 40, 30, 25])
    b, _ = match_family(Prepared([spectrum(noise(rng)), spectrum(r), spectrum(r.copy())],
                                 np.zeros((3, N), dtype=bool)), OUTER, n_harmonics=5,
                        tolerance=0.02, sideband_orders=3, low_hz=20.0)
    assert b == 1


def test_neighbour_maxima_are_those_of_a_maximum_filter(rng):
    from scipy import ndimage

    from cmtool.diagnose._family import _max3

    r = rng.exponential(size=(4, 500))
    np.testing.assert_array_equal(
        _max3(r), ndimage.maximum_filter1d(r, 3, axis=1, mode="constant"))
    mask = rng.random((4, 500)) < 0.05
    np.testing.assert_array_equal(
        _max3(mask), ndimage.maximum_filter1d(mask.astype(np.uint8), 3, axis=1,
                                              mode="constant") > 0)
    prep = Prepared([spectrum(row) for row in r], np.zeros((4, 500), dtype=bool))
    idx = np.array([0, 3, 250, 497, 499])
    for half in (1, 4):
        full = ndimage.maximum_filter1d(r, 2 * half + 1, axis=1, mode="constant")
        np.testing.assert_array_equal(prep.wide(2, idx, half), full[2, idx])


def test_a_value_far_below_the_reference_tail_warns_of_nothing(rng):
    import warnings

    from cmtool.diagnose._family import _References

    stack = np.exp(rng.normal(size=(1, 200)))  # a tail with a small mean excess
    refs = _References(stack)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow in the tail formula would raise here
        p = refs.p_values(np.array([[-1e4, stack.max() + 5.0]]), 3.0)
    assert p[0, 0] == pytest.approx(1.0)  # below every reference bin: its rank, the last
    assert 0.0 < p[0, 1] < 0.01  # above it: the exponential tail
