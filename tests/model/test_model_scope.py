"""What the dynamic model refuses because it cannot represent it, and what it records.

The model is planar, its defects on one surface do not overlap, and an unbalance is a
force that turns with its race: inputs outside that are refused with one line.
"""

import dataclasses
import math

import numpy as np
import pytest

from cmtool import OperatingCondition, fault_frequencies, get_bearing
from cmtool.exceptions import InvalidParameterError
from cmtool.model import (
    LocalizedDefect,
    ModelParameters,
    contact_stiffness,
    simulate,
    simulate_stream,
    static_load_distribution,
)

from cli_helpers import assert_one_line_error, run

COND = OperatingCondition.from_rpm(3000, 0, radial_load=500)


def _angular(degrees):
    """The SKF 6205's balls on its pitch circle, at a contact angle of ``degrees``."""
    return dataclasses.replace(get_bearing("skf-6205"), designation=None,
                               contact_angle=math.radians(degrees))


def _one_line(info):
    assert "\n" not in str(info.value)
    return str(info.value)


@pytest.mark.parametrize("degrees", [25.0, 1e-6])
def test_a_contact_angle_is_refused_by_every_entry_of_the_model(degrees):
    # the angle entered the kinematics alone: stiffness and force projection were those
    # of 0 deg, so 25, 40 and 60 deg gave the same static displacement (32.220 um)
    b = _angular(degrees)
    planar = rf"model is planar .* contact angle of this bearing \({degrees:g} deg\)"
    calls = [
        lambda: simulate(b, COND, duration=0.01, fs=20000, rng=1),
        lambda: simulate_stream(b, COND, duration=0.01, fs=20000, rng=1),
        lambda: static_load_distribution(b, COND),
        lambda: contact_stiffness(b),
        lambda: ModelParameters(contact_stiffness=1e9).stiffness_for(b),  # the force too
    ]
    for call in calls:
        with pytest.raises(InvalidParameterError, match=planar) as info:
            call()
        assert "fault frequencies and the diagnosis take it" in _one_line(info)
    # the kinematics keep it: r = (d / D) cos(alpha)
    assert fault_frequencies(_angular(25.0), COND).bpfo > \
        fault_frequencies(_angular(0.0), COND).bpfo
    assert fault_frequencies(b, COND).bpfo > 0.0
    # and a zero angle runs as before
    simulate(_angular(0.0), COND, duration=0.01, fs=20000, rng=1)


def test_a_contact_angle_names_a_catalogue_designation():
    b = dataclasses.replace(get_bearing("skf-6205"), contact_angle=math.radians(15.0))
    with pytest.raises(InvalidParameterError, match=r"bearing 'skf-6205' \(15 deg\)"):
        simulate(b, COND, duration=0.01, fs=20000, rng=1)


def test_every_catalogue_bearing_is_planar():
    from cmtool.bearing import CATALOGUE

    assert {name: get_bearing(name).contact_angle for name in CATALOGUE} == \
        dict.fromkeys(CATALOGUE, 0.0)


def test_the_command_line_refuses_a_contact_angle_in_one_line(capsys, tmp_path):
    path = tmp_path / "angular.toml"
    path.write_text("n_elements = 9\nelement_diameter_m = 0.00794\npitch_diameter_m = 0.039\n"
                    "element_type = 'ball'\ncontact_angle_deg = 40\n")
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, "simulate", "--bearing", str(path), "--inner-rpm", "3000",
                       "--load-n", "500", "--duration-s", "0.01", "--fs", "20000",
                       "-o", str(out))
    assert_one_line_error(code, err, "planar")
    assert "40 deg" in err and not out.exists()
    code, out_text, _ = run(capsys, "frequencies", "--bearing", str(path), "--inner-rpm",
                            "3000")
    assert code == 0 and out_text


NU = get_bearing("nu1004")
RUN = dict(duration=0.05, fs=20000, rng=1)


def _defect(location, position_deg, width=0.5e-3, element=0):
    return LocalizedDefect(location=location, width=width, position=math.radians(position_deg),
                           element=element)


@pytest.mark.parametrize(("first", "second", "where"), [
    (_defect("outer_race", 0.0), _defect("outer_race", 0.0), "outer race"),  # the same place
    (_defect("outer_race", 10.0), _defect("outer_race", 10.5), "outer race"),  # partly
    (_defect("inner_race", 359.5), _defect("inner_race", 0.2), "inner race"),  # across 2 pi
    (_defect("inner_race", 0.2), _defect("inner_race", 359.5), "inner race"),  # either order
    (_defect("rolling_element", 30.0, element=4), _defect("rolling_element", 32.0, element=4),
     "rolling element 4"),
])
def test_overlapping_defects_on_one_surface_are_refused(first, second, where):
    # their drops added: two identical outer-race defects dropped the element twice the
    # sagitta (peak 904 m/s^2 against 578) while the truth recorded one drop
    c = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    for call in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError,
                           match=rf"^Defects 0 and 1 overlap on the {where} \(from ") as info:
            call(NU, c, [first, second], **RUN)
        assert "apart" in _one_line(info)
    with pytest.raises(InvalidParameterError, match="Defects 1 and 2 overlap"):
        simulate(NU, c, [_defect("outer_race", 180.0), first, second], **RUN)


def test_defects_apart_or_on_different_surfaces_are_simulated():
    c = OperatingCondition.from_rpm(1000, 0, radial_load=300)
    width = _defect("outer_race", 0.0).angular_width(NU)
    apart = [
        [_defect("outer_race", 0.0), _defect("outer_race", math.degrees(width))],  # touching
        [_defect("inner_race", 357.0), _defect("inner_race", 0.5)],  # 357 deg + 2.24 deg
        [_defect("outer_race", 0.0), _defect("inner_race", 0.0)],  # two races
        [_defect("rolling_element", 0.0, element=1), _defect("rolling_element", 0.0, element=2)],
        [_defect("rolling_element", 0.0), _defect("rolling_element", 180.0)],  # one element
    ]
    assert math.degrees(_defect("inner_race", 0.0).angular_width(NU)) < 2.5
    for defects in apart:
        res = simulate(NU, c, defects, params=ModelParameters.paper(), **RUN)
        assert np.isfinite(res.casing_acceleration).all()


@pytest.mark.parametrize("params", [ModelParameters(), ModelParameters.paper()],
                         ids=["default", "paper"])
def test_a_clearance_at_its_bound_runs_under_an_oblique_heavy_load(params):
    # the divergence limit was 0.1 d whatever the clearance, while the races sit C_r / 2 plus
    # the compression apart at rest: 1 mm on the NU 1004 "diverged ... reduce the time
    # step" at once, and so did its bound (0.54 mm) at 40 kN along 45 deg (|dx| + |dy|)
    b = dataclasses.replace(NU, radial_clearance=0.1 * NU.element_diameter)
    c = OperatingCondition.from_rpm(1000, -625, radial_load=40e3)
    res = simulate(b, c, None, duration=0.01, fs=40000, rng=1,
                   params=params.replace(load_angle=math.pi / 4))
    offset = res.displacement[0:2].mean(axis=1) - res.displacement[2:4].mean(axis=1)
    assert b.radial_clearance / 2 < np.hypot(*offset) < b.radial_clearance / 2 + 0.3e-3
    assert abs(offset[0] - offset[1]) < 0.05 * np.hypot(*offset)  # about along the load


@pytest.mark.parametrize("degrees", [10.0, 20.0, 30.0, 45.0, 60.0, 90.0])
def test_the_statics_of_a_large_clearance_are_found_with_the_load_between_elements(degrees):
    # from a start along the load only the element under it may touch, and with 200 um or
    # more of clearance the Newton iteration stalled ("did not converge under 300 N")
    b = dataclasses.replace(NU, radial_clearance=400e-6)
    c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    s = static_load_distribution(b, c, params=ModelParameters.paper(
        load_angle=math.radians(degrees)))
    angles = s.element_angles
    load = np.array([np.sum(s.element_loads * np.cos(angles)),
                     np.sum(s.element_loads * np.sin(angles))])
    np.testing.assert_allclose(load, 300.0 * np.array([math.cos(math.radians(degrees)),
                                                       math.sin(math.radians(degrees))]),
                               rtol=0, atol=1e-6)


@pytest.mark.parametrize(("inner_rpm", "outer_rpm", "race"), [
    (1000.0, 0.0, "outer"), (0.0, 1000.0, "inner")])
def test_an_unbalance_on_a_race_at_rest_is_refused(capsys, tmp_path, inner_rpm, outer_rpm, race):
    # U cos(0 t) was a constant side force: 100 N on the stationary outer race moved the
    # static state by 5 um, where m e omega^2 is zero
    c = OperatingCondition.from_rpm(inner_rpm, outer_rpm, radial_load=300)
    p = ModelParameters.paper(**{f"unbalance_{race}": 100.0})
    match = (rf"^Invalid value for the 'unbalance_{race}' parameter: 100 N, but the {race} "
             r"race does not turn; an unbalance is a force turning with its race")
    for call in (simulate, simulate_stream):
        with pytest.raises(InvalidParameterError, match=match) as info:
            call(NU, c, params=p, **RUN)
        assert "give 0 for that race" in _one_line(info)
    other = "inner" if race == "outer" else "outer"  # the turning race keeps its unbalance
    res = simulate(NU, c, params=ModelParameters.paper(**{f"unbalance_{other}": 100.0}), **RUN)
    assert np.isfinite(res.displacement).all()
    values = ["100", "0"] if race == "inner" else ["0", "100"]
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--inner-rpm",
                       str(inner_rpm), "--outer-rpm", str(outer_rpm), "--load-n", "300",
                       "--duration-s", "0.05", "--fs", "20000", "--unbalance-n", *values,
                       "-o", str(out))
    assert_one_line_error(code, err, f"unbalance_{race}")
    assert not out.exists()


@pytest.mark.parametrize(("outer_rpm", "at"), [
    ([0.0, 300.0], "0"),  # a run-up from rest
    ([-200.0, 200.0], "0.025"),  # through zero between the knots
    ([200.0, 0.0, 0.0], "0.025"),  # to rest at a knot
])
def test_an_unbalance_on_a_race_whose_profile_reaches_rest_is_refused(outer_rpm, at):
    from cmtool import SpeedProfile

    times = np.linspace(0.0, 0.05, len(outer_rpm))
    speed = SpeedProfile.from_rpm(times, np.full(times.size, 1000.0), outer_rpm)
    c = OperatingCondition.from_rpm(0, 0, radial_load=300)
    with pytest.raises(InvalidParameterError, match=r"'unbalance_outer' parameter: 5 N, but "
                       rf"the outer race's speed reaches zero at t = {at} s of the profile"):
        simulate(NU, c, params=ModelParameters(unbalance_outer=5.0), speed=speed, **RUN)
    # a profile on which the outer race keeps turning takes it, and the inner race's too
    turning = SpeedProfile.from_rpm([0.0, 0.05], [1000.0, 1000.0], [200.0, 400.0])
    simulate(NU, c, params=ModelParameters(unbalance_outer=5.0), speed=turning, **RUN)
    simulate(NU, c, params=ModelParameters(unbalance_inner=5.0), speed=speed, **RUN)


@pytest.mark.parametrize(("location", "inner_rpm", "outer_rpm", "mean_abs_hz"), [
    ("outer_race", [1000.0, 1000.0], [-200.0, 200.0], 200.0 / 60.0 / 2.0),
    ("outer_race", [1000.0, 1000.0, 1000.0], [-200.0, 0.0, 200.0], 200.0 / 60.0 / 2.0),
    ("inner_race", [-300.0, 300.0], [1000.0, 1000.0], 300.0 / 60.0 / 2.0),
    ("outer_race", [1000.0, 1000.0], [-300.0, 100.0], (300.0**2 + 100.0**2) / 2 / 400 / 60),
])
def test_the_truth_modulation_of_a_reversing_race_is_its_mean_absolute_speed(
        location, inner_rpm, outer_rpm, mean_abs_hz):
    # the truth took |mean speed|: 5.6e-16 Hz ("no load-zone modulation") for an outer race
    # going from -200 to +200 rpm, whose mean |f_o| is 1.67 Hz
    from cmtool import SpeedProfile

    speed = SpeedProfile.from_rpm(np.linspace(0.0, 0.1, len(outer_rpm)), inner_rpm, outer_rpm)
    c = OperatingCondition.from_rpm(0, 0, radial_load=300)
    res = simulate(NU, c, _defect(location, 0.0), duration=0.1, fs=20000, rng=1, speed=speed,
                   params=ModelParameters.paper())
    assert abs(res.condition.outer_race_hz if location == "outer_race"
               else res.condition.inner_race_hz) < 0.9 * mean_abs_hz  # the mean speed's line
    truth = res.truth()
    assert truth["modulation_frequency_hz"] == pytest.approx(mean_abs_hz, rel=1e-12)
    assert res.to_recording().truth["modulation_frequency_hz"] == truth["modulation_frequency_hz"]


def test_the_truth_modulation_of_a_race_keeping_its_sense_is_the_mean_speed_line():
    from cmtool import SpeedProfile

    speed = SpeedProfile.from_rpm([0.0, 0.05, 0.1], [1000.0, 1000.0, 1000.0],
                                  [0.0, 200.0, 0.0])  # touches zero, never reverses
    c = OperatingCondition.from_rpm(0, 0, radial_load=300)
    res = simulate(NU, c, _defect("outer_race", 0.0), duration=0.1, fs=20000, rng=1,
                   speed=speed, params=ModelParameters.paper())
    assert res.truth()["modulation_frequency_hz"] == \
        fault_frequencies(NU, res.condition).outer_modulation  # bit for bit, as before
