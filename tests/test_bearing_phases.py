"""Fault phases for two time-varying race speeds (cmtool.bearing.fault_phases)."""

import json
import warnings

import numpy as np
import pytest

from cmtool import InvalidParameterError, OperatingCondition, example_bearing, fault_frequencies
from cmtool.bearing import (
    FAULT_LINES,
    fault_line_coefficients,
    fault_phase,
    fault_phases,
    get_bearing,
)
from cmtool.speed import SpeedProfile

CONDITIONS = {
    "co-rotation": (1000.0, 625.0),
    "counter-rotation": (1000.0, -625.0),
    "stationary outer": (1797.0, 0.0),
    "outer faster": (300.0, 900.0),
}


@pytest.mark.parametrize("inner, outer", CONDITIONS.values(), ids=CONDITIONS.keys())
@pytest.mark.parametrize("name", ["nu1004", "skf-6205"])
def test_constant_speeds_give_phase_equal_to_frequency_times_time(name, inner, outer):
    bearing = get_bearing(name)
    cond = OperatingCondition.from_rpm(inner, outer)
    ff = fault_frequencies(bearing, cond)
    t = np.linspace(0.0, 7.3, 50)
    for speed in (cond, SpeedProfile.constant(cond.inner_race_hz, cond.outer_race_hz)):
        ph = fault_phases(bearing, speed, t)
        for line in FAULT_LINES:
            np.testing.assert_allclose(np.abs(ph.phases[line]), getattr(ff, line) * t,
                                       rtol=1e-13, atol=1e-12, err_msg=line)
            np.testing.assert_allclose(np.abs(ph.frequencies[line]), getattr(ff, line),
                                       rtol=1e-13, atol=1e-12, err_msg=line)


def test_phase_derivative_is_the_instantaneous_frequency():
    b = example_bearing()
    p = SpeedProfile.from_rpm([0.0, 4.0, 10.0], [400.0, 900.0, 1000.0], [-250.0, -600.0, -625.0])
    t = np.linspace(0.0, 10.0, 100_001)
    ph = fault_phases(b, p, t)
    for line in FAULT_LINES:
        rate = np.gradient(ph.phases[line], t)
        smooth = np.abs(t - 4.0) > 1e-3  # the speed has a kink at the knot t = 4 s
        smooth[[0, -1]] = False
        np.testing.assert_allclose(rate[smooth], ph.frequencies[line][smooth], rtol=1e-6,
                                   err_msg=line)


def test_instantaneous_frequencies_match_fault_frequencies_at_each_time():
    b = example_bearing()
    p = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [250.0, 625.0])
    t = np.array([0.0, 2.5, 6.0, 10.0])
    ph = fault_phases(b, p, t)
    for k, tk in enumerate(t):
        fi, fo = p.speed_at(tk)
        ff = fault_frequencies(b, OperatingCondition(inner_race_hz=fi, outer_race_hz=fo))
        for fault, line in (("outer_race", "bpfo"), ("inner_race", "bpfi"),
                            ("rolling_element", "two_bsf")):
            assert abs(ph.frequency_of(fault)[k]) == pytest.approx(getattr(ff, line), rel=1e-13)
            assert ph.of(fault)[k] == ph.phases[line][k]


def test_signs_follow_the_relative_speed():
    b = example_bearing()
    t = np.array([1.0])
    fwd = fault_phases(b, OperatingCondition.from_rpm(1000, 200), t)
    rev = fault_phases(b, OperatingCondition.from_rpm(-1000, -200), t)
    for line in FAULT_LINES:
        assert rev.phases[line][0] == pytest.approx(-fwd.phases[line][0], rel=1e-15)
    assert fwd.phases["bpfo"][0] > 0 and fwd.phases["bpfi"][0] > 0
    slower = fault_phases(b, OperatingCondition.from_rpm(200, 1000), t)
    assert slower.phases["bpfo"][0] < 0 and slower.phases["two_bsf"][0] < 0


def test_coefficients_reproduce_the_lines():
    b = example_bearing()
    coef = fault_line_coefficients(b)
    ff = fault_frequencies(b, OperatingCondition.from_rpm(1000, -625))
    fi, fo = 1000 / 60, -625 / 60
    for line in FAULT_LINES:
        a, c = coef[line]
        assert abs(a * fi + c * fo) == pytest.approx(getattr(ff, line), rel=1e-14)


def test_subset_of_lines_and_errors():
    b = example_bearing()
    ph = fault_phases(b, SpeedProfile.constant(10.0), [0.0, 1.0], lines=["bpfo"])
    assert set(ph.phases) == {"bpfo"}
    np.testing.assert_array_equal(ph.of("none"), [0.0, 0.0])
    with pytest.raises(InvalidParameterError, match="'bpfi' line was not computed"):
        ph.of("inner_race")
    with pytest.raises(InvalidParameterError, match="'lines' parameter"):
        fault_phases(b, SpeedProfile.constant(10.0), [0.0], lines=["bpfx"])
    with pytest.raises(TypeError, match="SpeedProfile or an OperatingCondition"):
        fault_phases(b, 10.0, [0.0])
    with pytest.raises(InvalidParameterError, match="'t' parameter"):
        fault_phases(b, SpeedProfile.constant(10.0), [np.inf])


def test_condition_from_speed_holds_the_means():
    p = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [-250.0, -625.0])
    c = OperatingCondition.from_speed(p, radial_load=200.0, start=0.0, stop=5.0)
    assert c.inner_race_rpm == pytest.approx(550.0, rel=1e-14)
    assert c.outer_race_rpm == pytest.approx(-343.75, rel=1e-14)
    assert c.radial_load == 200.0


@pytest.mark.parametrize("inner, outer", CONDITIONS.values(), ids=CONDITIONS.keys())
def test_the_light_fault_phase_is_the_line_of_fault_phases(inner, outer):
    b = get_bearing("nu1004")
    p = SpeedProfile.from_rpm([0.0, 3.0, 8.0], [inner / 3, inner, inner],
                              [outer / 2, outer, 0.8 * outer])
    t = np.linspace(0.0, 8.0, 97)
    full = fault_phases(b, p, t)
    for line in FAULT_LINES:
        np.testing.assert_allclose(fault_phase(b, p, line, t), full.phases[line],
                                   rtol=1e-13, atol=1e-12, err_msg=line)
    # a constant condition is the constant profile
    c = OperatingCondition.from_rpm(inner, outer)
    np.testing.assert_allclose(fault_phase(b, c, "bsf", t),
                               fault_phases(b, c, t).phases["bsf"], rtol=1e-13, atol=1e-12)
    assert np.shape(fault_phase(b, c, "ftf", 2.0)) == ()


def test_fault_phase_refuses_what_it_cannot_read():
    b = example_bearing()
    c = OperatingCondition.from_rpm(1000.0)
    with pytest.raises(InvalidParameterError, match="'line' parameter.*'bpfx'"):
        fault_phase(b, c, "bpfx", [0.0])
    with pytest.raises(TypeError, match="speed must be a SpeedProfile or an OperatingCondition, "
                                        "got float"):
        fault_phase(b, 10.0, "bpfo", [0.0])
    with pytest.raises(TypeError, match="bearing must be a BearingGeometry, got str"):
        fault_phase("skf-6205", c, "bpfo", [0.0])


def test_fault_phases_to_dict_is_plain_json():
    b = example_bearing()
    ph = fault_phases(b, SpeedProfile.constant(10.0, -5.0), [0.0, 0.5], lines=["bpfo", "ftf"])
    d = ph.to_dict()
    assert d == json.loads(json.dumps(d))
    ff = fault_frequencies(b, OperatingCondition(inner_race_hz=10.0, outer_race_hz=-5.0))
    assert d["t_s"] == [0.0, 0.5] and set(d) == {"t_s", "phases_cycles", "frequencies_hz"}
    for line in ("bpfo", "ftf"):
        f = getattr(ff, line)
        assert np.abs(d["phases_cycles"][line]) == pytest.approx([0.0, 0.5 * f], rel=1e-13)
        assert np.abs(d["frequencies_hz"][line]) == pytest.approx([f, f], rel=1e-13)
    assert all(type(v) is float for v in d["phases_cycles"]["bpfo"])


def test_fault_phases_are_read_only_float_arrays_of_the_times():
    ph = fault_phases(example_bearing(), SpeedProfile.constant(10.0, -4.0), [0, 1, 2])
    assert ph.t.dtype == np.float64 and not ph.t.flags.writeable
    for table in (ph.phases, ph.frequencies):
        for line, values in table.items():
            assert values.dtype == np.float64 and values.shape == (3,), line
            assert not values.flags.writeable, line
    assert ph.of("none").shape == (3,) and ph.frequency_of("none").shape == (3,)


def test_one_line_may_be_named_alone():
    ph = fault_phases(example_bearing(), SpeedProfile.constant(10.0), [0.0, 1.0], lines="bpfo")
    assert set(ph.phases) == {"bpfo"}


def test_fault_phases_names_what_it_got_instead_of_a_speed():
    with pytest.raises(TypeError, match="SpeedProfile or an OperatingCondition, got float"):
        fault_phases(example_bearing(), 10.0, [0.0])


def test_condition_from_speed_over_a_window_and_its_defaults():
    p = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [-250.0, -625.0])
    c = OperatingCondition.from_speed(p, start=2.0, stop=6.0)
    assert c.inner_race_rpm == pytest.approx(640.0, rel=1e-14)  # the mean of 520 and 760
    assert c.outer_race_rpm == pytest.approx(-400.0, rel=1e-14)
    assert c.radial_load == 0.0
    with pytest.raises(TypeError, match="speed must be a SpeedProfile, got float"):
        OperatingCondition.from_speed(1000.0)


def test_the_nu1004_has_rollers():
    nu = get_bearing("nu1004")
    assert nu.element_type == "roller" and nu.hertz_exponent == pytest.approx(10 / 9)


@pytest.mark.parametrize("call", [
    lambda b, c: fault_phase(b, c, "bpfo", 1e308),
    lambda b, c: fault_phase(b, c, "bpfo", [0.0, 1.0, 1e308]),
    lambda b, c: fault_phases(b, c, [0.0, 1e308], lines=["bpfi"]),
])
def test_a_time_whose_phase_overflows_is_refused_without_a_warning(call):
    # 1e308 s returned a phase of inf, with numpy's "overflow encountered in multiply"
    cond = OperatingCondition.from_rpm(1000, -625)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=r"'t' parameter.*at 1e\+308 s a phase "
                                                        r"exceeds float64"):
            call(example_bearing(), cond)


def test_fault_frequencies_refuse_speeds_whose_lines_overflow():
    # 1e308 Hz returned BPFO, BPFI and BSF of inf without a word
    cond = OperatingCondition(inner_race_hz=1e308)
    with pytest.raises(InvalidParameterError, match=r"^The fault lines of race speeds 1e\+308 Hz "
                                                    r"\(inner\) and 0 Hz \(outer\) overflow "
                                                    r"float64 \(bpfo, bpfi, bsf"):
        fault_frequencies(example_bearing(), cond)
