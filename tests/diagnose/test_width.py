"""Defect width from the entry-to-impact delay (cmtool.diagnose._width).

The signals are analytic: per passage an entry event and an impact ``dt``
apart, through one or two structural resonances, with renewal slip, a
load-zone modulation and white noise. Their delay is known exactly, so each
test can fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize, signal

from cmtool import Channel, OperatingCondition, Recording, fault_frequencies, get_bearing
from cmtool.diagnose import diagnose
from cmtool.diagnose._width import (
    contact_speed,
    delay_for_width,
    estimate_width,
    width_for_delay,
)

from .conftest import TEST_SEED

FS = 51_200.0
V = 2.0  # contact speed [m/s] of the analytic signals
D_ELEMENT = 8e-3


def pulse_pairs(dt: float, *, seed: int, fs: float = FS, duration: float = 3.0,
                period: float = 6e-3, slip: float = 0.01, entry: float = 0.4,
                modes: tuple[tuple[float, float], ...] = ((9_000.0, 0.03),),
                snr_db: float = 5.0, load_zone: float = 0.5) -> np.ndarray:
    """Entry and impact ``dt`` apart once per passage, through resonances, with noise.

    ``entry`` is the entry's amplitude relative to the impact's; passages are
    renewal-jittered by ``slip`` (standard deviation of each period); their
    amplitudes follow ``1 - load_zone + load_zone cos`` of a 7-passage cycle.
    """
    rng = np.random.default_rng(seed)
    n = int(duration * fs)
    x = np.zeros(n + 2)
    t = 0.01
    k = 0
    while t + dt < duration - 0.01:
        a = 1.0 - load_zone + load_zone * math.cos(2 * math.pi * k / 7.0)
        for when, amp in ((t, entry * a), (t + dt, a)):
            i = when * fs
            j = int(i)
            x[j] += amp * (1.0 - (i - j))  # fractional placement
            x[j + 1] += amp * (i - j)
        t += period * (1.0 + slip * rng.standard_normal())
        k += 1
    y = np.zeros(n)
    for f, zeta in modes:
        w = 2 * math.pi * f
        b, a = signal.bilinear([w, 0.0], [1.0, 2 * zeta * w, w * w], fs)
        y += signal.lfilter(b, a, x[:n])
    noise = rng.standard_normal(n) * math.sqrt(np.mean(y ** 2) / 10 ** (snr_db / 10))
    return y + noise


def estimate(y: np.ndarray, *, period: float = 6e-3, band=(7_000.0, 11_000.0), fs=FS):
    return estimate_width(y, fs, band, period, V, element_diameter=D_ELEMENT)


def test_width_is_the_contact_travel_and_the_rigid_element_bound_is_half_of_it():
    width = 0.6e-3
    assert width_for_delay(delay_for_width(width, V), V) == pytest.approx(width, rel=1e-12)
    assert delay_for_width(width, V) == pytest.approx(width / V, rel=1e-12)
    # the documented bound: a rigid circle pivoting about the near edge (0, 0) touches the
    # far edge (B, 0) when its centre has crossed half the width
    r = 0.5 * D_ELEMENT

    def gap(x: float) -> float:
        centre = np.array([x, math.sqrt(r * r - x * x)])
        return float(np.hypot(*(centre - [width, 0.0]))) - r

    x_touch = optimize.brentq(gap, 1e-9, width - 1e-9)
    assert x_touch == pytest.approx(0.5 * width, rel=1e-9)


def test_contact_speed_is_the_same_on_both_races_when_the_elements_roll():
    # without slip the contact moves over both races at one speed (stationary outer race)
    b = get_bearing("skf-6205")
    ff = fault_frequencies(b, OperatingCondition.from_rpm(1797.0))
    inner, outer = contact_speed("inner_race", b, ff), contact_speed("outer_race", b, ff)
    assert inner == pytest.approx(outer, rel=1e-12)
    assert inner == pytest.approx(math.pi * (b.pitch_diameter - b.element_diameter)
                                  * (ff.inner_race_hz - ff.ftf), rel=1e-12)


# within 2 resolvable delays (2 / W, W <= fs / 4 here: 0.16 ms) the entry's ringing under
# the impact's rise shifts the edges by up to a quarter of that: the sigma holds it
@pytest.mark.parametrize(("dt", "rel"), [(0.30e-3, 0.2), (0.55e-3, 0.05), (1.1e-3, 0.05)])
def test_the_delay_of_pulse_pairs_is_recovered(dt, rel):
    est = estimate(pulse_pairs(dt, seed=TEST_SEED + int(dt * 1e6)))
    assert est.dt is not None, est.note
    sigma_dt = delay_for_width(est.sigma, V)
    assert abs(est.dt - dt) <= 2 * sigma_dt
    assert est.dt == pytest.approx(dt, rel=rel)
    assert est.width == pytest.approx(width_for_delay(dt, V), rel=rel)
    assert len(est.bands) >= 2


def test_an_entry_as_strong_as_the_impact_still_gives_the_delay():
    # the stronger event of each passage is then either one: the average holds both orders
    dt = 0.5e-3
    est = estimate(pulse_pairs(dt, seed=TEST_SEED + 1, entry=1.0))
    assert est.dt is not None, est.note
    assert est.dt == pytest.approx(dt, rel=0.05)


def test_two_structural_modes_and_heavy_slip_do_not_move_the_delay():
    dt = 0.6e-3
    y = pulse_pairs(dt, seed=TEST_SEED + 2, slip=0.02,
                    modes=((6_000.0, 0.02), (11_000.0, 0.04)))
    est = estimate(y, band=(5_000.0, 12_000.0))
    assert est.dt is not None, est.note
    assert abs(est.dt - dt) <= max(2 * delay_for_width(est.sigma, V), 0.05 * dt)


def test_the_width_does_not_depend_on_the_amplitude_scale():
    y = pulse_pairs(0.5e-3, seed=TEST_SEED + 3)
    ref = estimate(y)
    for factor in (1e-6, 1e6):
        other = estimate(y * factor)
        assert other.width == pytest.approx(ref.width, rel=1e-6)
        assert other.sigma == pytest.approx(ref.sigma, rel=1e-6)


def test_no_width_below_the_resolvable_delay():
    # 40 us apart: inside one impact's envelope in every band (2 / W >= 0.16 ms here)
    est = estimate(pulse_pairs(40e-6, seed=TEST_SEED + 4))
    assert est.width is None
    assert est.resolvable >= width_for_delay(2.0 / (FS / 4), V) * (1 - 1e-9)


@pytest.mark.parametrize("case", ["impacts only", "noise only", "two modes, impacts only"])
def test_no_width_without_an_entry(case):
    rng_seed = TEST_SEED + 5
    if case == "noise only":
        y = np.random.default_rng(rng_seed).standard_normal(int(3 * FS))
        est = estimate(y)
    elif case == "impacts only":
        est = estimate(pulse_pairs(0.5e-3, seed=rng_seed, entry=0.0))
    else:  # the beating of two modes is structure after each impact, not an entry
        y = pulse_pairs(0.5e-3, seed=rng_seed, entry=0.0, snr_db=15.0,
                        modes=((8_000.0, 0.01), (9_500.0, 0.01)))
        est = estimate(y, band=(7_000.0, 11_000.0))
    assert est.width is None, est.note
    assert est.note


def test_a_deciding_band_below_the_carrier_limit_is_left_out():
    # period 2 ms: the master band starts ten fault lines up, at 5 kHz of a 12 kHz
    # recording; the deciding band 2-4 kHz lies wholly below it and is not read
    fs = 12_000.0
    y = pulse_pairs(0.3e-3, seed=TEST_SEED + 6, fs=fs, period=2e-3, modes=((5_500.0, 0.03),))
    est = estimate_width(y, fs, (2_000.0, 4_000.0), 2e-3, V, element_diameter=D_ELEMENT)
    assert est.resolvable > 0 and est.note
    assert est.width is None or est.width > 0


def test_no_width_where_ten_fault_lines_lie_above_the_deciding_band():
    # 12 kHz, a 3.1 ms period: ten fault lines up is 3.22 kHz, above the deciding band
    # 0.74-3 kHz and its tree band 0-3 kHz, so no band is left to read the delay in (the
    # impulse generator's development draw 7,283,017 raised IndexError in diagnose)
    fs, period = 12_000.0, 0.0031046
    y = pulse_pairs(0.3e-3, seed=TEST_SEED + 7, fs=fs, period=period, modes=((2_000.0, 0.03),))
    est = estimate_width(y, fs, (741.6, 3_000.0), period, V, element_diameter=D_ELEMENT)
    assert est.width is None and est.dt is None
    assert "fewer than 2 bands" in est.note
    assert 0 < est.resolvable < math.inf


def test_the_uncertainty_covers_the_truth():
    # 12 recordings of random delays, entries, slips and noise: the truth within 2 sigma of
    # at least 10 (a 95 % coverage makes fewer than 10 a 2 % event)
    rng = np.random.default_rng(TEST_SEED + 6)
    hits = claimed = 0
    for k in range(12):
        dt = float(rng.uniform(0.25e-3, 1.2e-3))
        y = pulse_pairs(dt, seed=TEST_SEED + 100 + k, duration=2.0,
                        entry=float(rng.uniform(0.2, 0.8)), slip=float(rng.uniform(0, 0.02)),
                        snr_db=float(rng.uniform(0.0, 10.0)),
                        modes=((float(rng.uniform(6e3, 15e3)), float(rng.uniform(0.01, 0.08))),))
        est = estimate(y, band=(5_000.0, 16_000.0))
        if est.dt is None:
            continue
        claimed += 1
        hits += abs(est.dt - dt) <= 2 * delay_for_width(est.sigma, V)
    assert claimed >= 10
    assert hits >= claimed - 2


@pytest.mark.parametrize("width", [0.8e-3, 1.5e-3])
def test_diagnose_reports_the_width_of_an_outer_race_defect(width):
    # the analytic pulse pairs at the BPFO of a 6205 with a stationary outer race
    bearing = get_bearing("skf-6205")
    cond = OperatingCondition.from_rpm(1500.0, radial_load=300.0)
    ff = fault_frequencies(bearing, cond)
    v = contact_speed("outer_race", bearing, ff)
    y = pulse_pairs(delay_for_width(width, v), seed=TEST_SEED + 7, period=1.0 / ff.bpfo,
                    duration=4.0, load_zone=0.0, snr_db=0.0)
    rec = Recording(data=y[None, :], fs=FS, channels=[Channel(name="acc0", unit="m/s^2")],
                    bearing=bearing, condition=cond)
    res = diagnose(rec)
    assert res.fault == "outer_race", res.summary()
    sev = res.severity
    assert sev.resolvable_mm < width * 1e3
    if width < 1e-3:  # 0.27 ms: about 2 resolvable delays of the bands around 9 kHz
        if sev.method != "duration":  # silent is allowed this close; wrong is not
            assert sev.defect_width_mm is None and "not resolvable" in sev.note
            return
    assert sev.method == "duration", sev.note
    assert sev.defect_width_mm == pytest.approx(width * 1e3, rel=0.2 if width < 1e-3 else 0.05)
    assert abs(sev.defect_width_mm - width * 1e3) <= 2 * sev.width_uncertainty_mm
    assert sev.level == ("moderate" if width < 1e-3 else "severe")
