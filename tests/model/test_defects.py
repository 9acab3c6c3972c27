"""Defect geometry and validation, and the parameter checks."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool import FaultType, example_bearing, get_bearing
from cmtool.exceptions import InvalidParameterError
from cmtool.model import LocalizedDefect, ModelParameters, contact_stiffness, defect_depth_profile


def test_sagitta_and_depth_limit():
    b = example_bearing()  # d = 5.4 mm
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    he = 2.7e-3 - math.sqrt(2.7e-3**2 - 0.25e-3**2)
    assert_allclose(d.sagitta(b), he, rtol=1e-12)
    assert_allclose(d.displacement(b), he, rtol=1e-12)  # no depth: sagitta-limited
    shallow = LocalizedDefect(location="outer_race", width=0.5e-3, depth=2e-6)
    assert shallow.displacement(b) == 2e-6  # min(H_e, H)


def test_angular_width_uses_the_raceway_radius():
    b = example_bearing()
    for loc, radius in (("inner_race", (31e-3 - 5.4e-3) / 2), ("outer_race", (31e-3 + 5.4e-3) / 2),
                        ("rolling_element", 5.4e-3 / 2)):
        assert_allclose(LocalizedDefect(location=loc, width=1e-3).angular_width(b),
                        1e-3 / radius, rtol=1e-12)


def test_half_sine_profile():
    s = np.linspace(-0.1, 0.3, 401)
    h = defect_depth_profile(s, 0.2, 1e-5)
    inside = (s >= 0) & (s <= 0.2)
    assert_allclose(h[inside], 1e-5 * np.sin(np.pi * s[inside] / 0.2), atol=1e-20)
    assert np.all(h[~inside] == 0.0)
    assert_allclose(defect_depth_profile(2 * np.pi + 0.1, 0.2, 1.0), 1.0)  # periodic


@pytest.mark.parametrize(("args", "match"), [
    ((0.05, 0.0, 1e-5), "'angular_width'"),  # used to warn 0/0 and return 0
    ((0.05, -0.1, 1e-5), "'angular_width'"),
    ((0.05, np.nan, 1e-5), "'angular_width'"),
    ((0.05, 0.1, -1e-5), "'drop'"),  # used to return a negative drop
    ((np.array([0.05, np.nan]), 0.1, 1e-5), "'s'"),  # used to return 0 for NaN
])
def test_half_sine_profile_rejects_bad_input(args, match):
    with pytest.raises(InvalidParameterError, match=match):
        defect_depth_profile(*args)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"location": "outer_race", "width": -1e-3}, "'width'"),
    ({"location": "outer_race", "width": 0.0}, "'width'"),
    ({"location": "none", "width": 1e-3}, "'location'"),
    ({"location": "cage", "width": 1e-3}, "'location'"),
    ({"location": "inner_race", "width": 1e-3, "depth": -1e-6}, "'depth'"),
    ({"location": "inner_race", "width": 1e-3, "position": math.inf}, "'position'"),
    ({"location": "rolling_element", "width": 1e-3, "element": -1}, "'element'"),
])
def test_bad_defects_are_rejected(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        LocalizedDefect(**kwargs)


def test_defect_wider_than_the_element_or_the_spacing_is_rejected():
    b = example_bearing()
    with pytest.raises(InvalidParameterError, match="smaller than the element diameter"):
        LocalizedDefect(location="outer_race", width=6e-3).check(b)
    # 13 rollers: spacing 27.7 deg; a 5 mm inner-race defect spans 22.4 deg, fits; on a
    # 6205 (9 balls, 40 deg) too. A bearing with many elements is stricter:
    many = get_bearing("skf-6205")
    LocalizedDefect(location="inner_race", width=5e-3).check(b)
    LocalizedDefect(location="inner_race", width=7e-3).check(many)
    with pytest.raises(InvalidParameterError, match="element spacing"):
        from cmtool import BearingGeometry
        dense = BearingGeometry(n_elements=30, element_diameter=5e-3, pitch_diameter=50e-3,
                                element_length=5e-3)
        LocalizedDefect(location="inner_race", width=4.9e-3).check(dense)
    with pytest.raises(InvalidParameterError, match="'element'"):
        LocalizedDefect(location="rolling_element", width=1e-3, element=13).check(b)


def test_location_accepts_the_enum_and_strings():
    assert LocalizedDefect(location=FaultType.INNER_RACE, width=1e-4).location == "inner_race"


def test_ball_stiffness_is_in_the_published_range():
    # Deep-groove ball bearings of this size: K of order 1e10 N/m^1.5 (Harris).
    k = contact_stiffness(get_bearing("skf-6205"))
    assert 5e9 < k < 2e10


def test_roller_bearing_without_length_needs_a_stiffness():
    from cmtool import BearingGeometry
    b = BearingGeometry(n_elements=12, element_diameter=5e-3, pitch_diameter=40e-3)
    with pytest.raises(InvalidParameterError, match="element_length"):
        contact_stiffness(b)
    assert ModelParameters(contact_stiffness=1e9).stiffness_for(b) == 1e9


@pytest.mark.parametrize("designation, which", [(None, "of the bearing, but"),
                                                ("r-12", "of bearing 'r-12', but")])
def test_a_too_wide_defect_names_the_bearing_only_if_it_has_a_name(designation, which):
    from cmtool import BearingGeometry
    b = BearingGeometry(n_elements=12, element_diameter=5e-3, pitch_diameter=40e-3,
                        element_length=5e-3, designation=designation)
    with pytest.raises(InvalidParameterError) as info:
        LocalizedDefect(location="outer_race", width=6e-3).check(b)
    assert f"smaller than the element diameter (5 mm) {which} got 6 mm instead." \
        in str(info.value)


@pytest.mark.parametrize("designation, which", [(None, "this bearing"),
                                                ("r-12", "bearing 'r-12'")])
def test_a_missing_roller_length_names_the_bearing_only_if_it_has_a_name(designation, which):
    from cmtool import BearingGeometry
    b = BearingGeometry(n_elements=12, element_diameter=5e-3, pitch_diameter=40e-3,
                        designation=designation)
    with pytest.raises(InvalidParameterError) as info:
        contact_stiffness(b)
    assert f"'element_length'; {which} has none. Give the geometry an element_length " \
           "('element_length_m' in a bearing file)" in str(info.value)
    assert "None" not in str(info.value)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"inner_race_mass": 0.0}, "'inner_race_mass'"),
    ({"damping": -1.0}, "'damping'"),
    ({"slip": -0.01}, "'slip'"),
    ({"transfer_damping": 1.5}, "'transfer_damping'"),
    ({"hertz_exponent": 3.0}, "'hertz_exponent'"),
    ({"time_step": 0.0}, "'time_step'"),
    ({"steps_per_period": 4}, "'steps_per_period'"),
    ({"max_iter": 1}, "'max_iter'"),
    ({"transfer_path": "yes"}, "'transfer_path'"),
])
def test_bad_parameters_are_rejected(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        ModelParameters(**kwargs)


@pytest.mark.parametrize("n", [10 / 9, 1.5, 2.0])
def test_a_hertz_exponent_without_a_stiffness_is_refused(n):
    # the geometry's K is in N/m^(10/9) for rollers: kept with n = 1.5 it made the NU 1004's
    # ring approach 47.5 um instead of 7.9 um, and n = 2 "compressed one element by 0.87 mm"
    with pytest.raises(InvalidParameterError, match=r"hertz_exponent=.*needs an explicit "
                       r"contact_stiffness.*set both, or neither\.$") as info:
        ModelParameters(hertz_exponent=n)
    assert "\n" not in str(info.value)
    with pytest.raises(InvalidParameterError, match="contact_stiffness"):
        ModelParameters(hertz_exponent=n, contact_stiffness=1e9).replace(contact_stiffness=None)
    both = ModelParameters(hertz_exponent=n, contact_stiffness=1e9)  # the explicit pair runs
    assert (both.exponent_for(example_bearing()), both.stiffness_for(example_bearing())) == \
        (n, 1e9)


def test_paper_switches_off_the_realism():
    p = ModelParameters.paper()
    assert (p.slip, p.transfer_path, p.snr_db) == (0.0, False, None)
    assert p.inner_race_mass == 0.3 and p.damping == 200.0


@pytest.mark.parametrize("s", ["a", ["0.1"], [0.1 + 1j], [[0.1], [0.2, 0.3]], [None]])
def test_depth_profile_refuses_angles_that_are_not_real_numbers(s):
    # "a" died in numpy ("could not convert string to float"), 0.1 + 1j lost its imaginary part
    with pytest.raises(InvalidParameterError, match="'s' parameter"):
        defect_depth_profile(s, 0.1, 1e-5)


def test_contact_stiffness_names_a_bearing_that_is_no_geometry():
    with pytest.raises(TypeError, match="bearing must be a BearingGeometry.*get_bearing.*str"):
        contact_stiffness("nu1004")  # was AttributeError: 'str' has no 'hertz_exponent'


def test_minimum_sample_rate_checks_its_arguments():
    from cmtool import OperatingCondition
    from cmtool.model import minimum_sample_rate

    b = example_bearing()
    c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    d = LocalizedDefect(location="inner_race", width=0.5e-3)
    with pytest.raises(TypeError, match="speed must be a SpeedProfile or None, got str"):
        minimum_sample_rate(b, c, d, speed="x")  # was AttributeError
    with pytest.raises(TypeError, match="bearing must be a BearingGeometry"):
        minimum_sample_rate("nu1004", c, d)
    with pytest.raises(TypeError, match="condition must be an OperatingCondition"):
        minimum_sample_rate(b, (1000, -625), d)
    with pytest.raises(TypeError, match="params must be ModelParameters"):
        minimum_sample_rate(b, c, d, params={"max_harmonic": 3})
    from cmtool import SpeedProfile
    with pytest.raises(InvalidParameterError, match="'duration' parameter"):
        minimum_sample_rate(b, c, d, speed=SpeedProfile.constant(10.0), duration=-1.0)


@pytest.mark.parametrize(("given", "kept"), [(-1e-20, 0.0), (-2.0 * math.pi, 0.0),
                                             (-0.5, 2.0 * math.pi - 0.5), (7.0, 7.0 - 2 * math.pi)])
def test_position_is_kept_within_zero_to_two_pi(given, kept):
    # a tiny negative angle plus 2 pi rounded to 2 pi itself, outside the documented range
    # (and so in the truth's defects)
    d = LocalizedDefect(location="outer_race", width=0.5e-3, position=given)
    assert 0.0 <= d.position < 2.0 * math.pi
    assert d.position == pytest.approx(kept, abs=1e-15)


@pytest.mark.parametrize("method", [
    lambda b: LocalizedDefect(location="outer_race", width=1e-4).check(b),
    lambda b: LocalizedDefect(location="outer_race", width=1e-4).displacement(b),
    lambda b: LocalizedDefect(location="inner_race", width=1e-4).angular_width(b),
    lambda b: ModelParameters().stiffness_for(b),
    lambda b: ModelParameters().exponent_for(b),
])
@pytest.mark.parametrize("bearing", ["nu1004", None])
def test_methods_taking_a_bearing_refuse_another_type(method, bearing):
    # each failed with an AttributeError ('str' object has no attribute 'element_diameter')
    with pytest.raises(TypeError, match="^bearing must be a BearingGeometry, got "):
        method(bearing)


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("max_iter", 10**19, "integers from 2 to 1000000"),
    ("max_harmonic", 10**400, "integers from 1 to 1000000"),
])
def test_counts_beyond_what_the_kernels_hold_are_refused(name, value, allowed):
    # max_iter = 1e19 became no iteration in the kernel ("did not converge" at the first
    # step); max_harmonic = 10**400 raised an OverflowError in the sample-rate check
    with pytest.raises(InvalidParameterError, match=rf"'{name}' parameter\. Allowed values are "
                                                    rf"{allowed}, but got"):
        ModelParameters(**{name: value})
    assert getattr(ModelParameters(**{name: 10**6}), name) == 10**6  # the bound is taken


@pytest.mark.parametrize(("element", "allowed"), [(10**400, r"integers in \[0, 12\]"),
                                                  (-10**400, "integers >= 0")],
                         ids=["1e400", "-1e400"])
def test_a_huge_element_index_is_refused_by_its_size_not_its_digits(element, allowed):
    # the message printed all 401 digits of the index
    with pytest.raises(InvalidParameterError, match=rf"'element' parameter\. Allowed values are "
                                                    rf"{allowed}, but got an? (negative )?"
                                                    rf"integer of 1329 bits instead\.$"):
        LocalizedDefect(location="rolling_element", width=1e-3,
                        element=element).check(example_bearing())


def test_minimum_sample_rate_refuses_a_duration_its_speed_profile_does_not_cover():
    # a 0.05 s profile over 0.1 s: the rate as if its last speed held on, which simulate
    # refuses
    from cmtool import OperatingCondition, SpeedProfile
    from cmtool.model import minimum_sample_rate

    b = example_bearing()
    c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    d = LocalizedDefect(location="outer_race", width=0.5e-3)
    p = SpeedProfile(times=[0.0, 0.05], inner_race_hz=[10.0, 20.0], outer_race_hz=[-5.0, -10.0])
    with pytest.raises(InvalidParameterError, match=r"^The speed profile spans 0-0\.05 s but the "
                                                    r"duration 0-0\.1 s; it must cover it\.$"):
        minimum_sample_rate(b, c, d, speed=p, duration=0.1)
    assert minimum_sample_rate(b, c, d, speed=p, duration=0.05) == minimum_sample_rate(b, c, d,
                                                                                       speed=p)
