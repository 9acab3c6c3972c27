"""Static load distribution against an independent solution."""

import math

import numpy as np
import pytest
import scipy.optimize
from numpy.testing import assert_allclose

from cmtool import BearingGeometry, OperatingCondition, example_bearing
from cmtool.exceptions import InvalidParameterError
from cmtool.model import ModelParameters, contact_stiffness, static_load_distribution


def palmgren_k(length_mm: float) -> float:
    # One roller-race contact: delta[mm] = 3.84e-5 Q^0.9 / l^0.8; two in series.
    k_one_mm = (3.84e-5 / length_mm**0.8) ** (-10 / 9)  # N/mm^(10/9)
    return k_one_mm * 1000 ** (10 / 9) / 2 ** (10 / 9)


def independent(bearing, load, k, n, cage_angle):
    """Scalar root of W = sum K (u cos th - c/2)^n cos th (load on the x axis)."""
    theta = cage_angle + 2 * np.pi * np.arange(bearing.n_elements) / bearing.n_elements
    gap = bearing.radial_clearance / 2

    def balance(u):
        d = np.maximum(u * np.cos(theta) - gap, 0.0)
        return np.sum(k * d**n * np.cos(theta)) - load

    u = scipy.optimize.brentq(balance, gap, gap + 1e-3, xtol=1e-16, rtol=1e-14)
    q = k * np.maximum(u * np.cos(theta) - gap, 0.0) ** n
    return u, q


def test_palmgren_stiffness_of_the_nu1004():
    # model-notes item 3: 8.06e4 l^(8/9) N/mm^(10/9), x 2154.4, / 2^(10/9).
    assert_allclose(palmgren_k(6.0), 8.06e4 * 6.0 ** (8 / 9) * 2154.4 / 2 ** (10 / 9),
                    rtol=2e-3)  # 8.06e4 and 2154.4 are the notes' rounded values
    assert_allclose(contact_stiffness(example_bearing()), palmgren_k(6.0), rtol=2e-3)


@pytest.mark.parametrize("cage_angle", [0.0, math.pi / 13])
@pytest.mark.parametrize("load", [50.0, 300.0, 2000.0])
def test_nu1004_distribution_matches_independent_solution(load, cage_angle):
    b = example_bearing()
    params = ModelParameters(cage_angle=cage_angle)
    s = static_load_distribution(b, OperatingCondition(inner_race_hz=0.0, radial_load=load),
                                 params=params)
    u, q = independent(b, load, contact_stiffness(b), 10 / 9, cage_angle)
    assert s.n_loaded == np.count_nonzero(q > 0)
    assert_allclose(s.max_load, q.max(), rtol=1e-8)
    assert_allclose(s.element_loads, q, rtol=1e-8, atol=1e-9 * load)
    rel = s.displacement[0:2] - s.displacement[2:4]
    assert_allclose(rel, [u, 0.0], rtol=1e-9, atol=1e-15)
    # The supported outer race carries the whole load.
    assert_allclose(s.displacement[2] * params.outer_support_stiffness, load, rtol=1e-9)


def test_clearance_narrows_the_load_zone():
    b = example_bearing()
    tight = BearingGeometry(n_elements=13, element_diameter=b.element_diameter,
                            pitch_diameter=b.pitch_diameter, element_length=6e-3,
                            radial_clearance=0.0)
    cond = OperatingCondition(inner_race_hz=0.0, radial_load=300.0)
    s_loose = static_load_distribution(b, cond)
    s_tight = static_load_distribution(tight, cond)
    assert s_tight.n_loaded > s_loose.n_loaded
    assert s_tight.max_load < s_loose.max_load


def test_stribeck_constant_for_zero_clearance_point_contact():
    # Stribeck: Q_max = 4.37 W / Z for point contact without clearance (many balls).
    b = BearingGeometry(n_elements=24, element_diameter=8e-3, pitch_diameter=80e-3,
                        element_type="ball")
    s = static_load_distribution(b, OperatingCondition(inner_race_hz=0.0, radial_load=1000.0))
    assert_allclose(s.max_load * b.n_elements / 1000.0, 4.37, rtol=0.01)


def test_no_load_is_rejected():
    with pytest.raises(InvalidParameterError, match="'radial_load'"):
        static_load_distribution(example_bearing(), OperatingCondition(inner_race_hz=10.0))


@pytest.mark.parametrize(("args", "what"), [
    (("nu1004", OperatingCondition(inner_race_hz=10.0, radial_load=300.0)), "bearing"),
    ((example_bearing(), None), "condition"),
    ((example_bearing(), OperatingCondition(inner_race_hz=10.0, radial_load=300.0), {}),
     "params"),
])
def test_wrong_types_are_a_type_error_naming_the_argument(args, what):
    # they failed deep inside with an AttributeError ('str' object has no attribute ...)
    bearing, condition, *params = args
    with pytest.raises(TypeError, match=f"^{what} must be"):
        static_load_distribution(bearing, condition, params=params[0] if params else None)


def test_load_beyond_the_contact_law_is_refused_as_simulate_refuses_it():
    # 1e12 N returned a static state 50 km away (the dry paper model), without a word
    cond = OperatingCondition(inner_race_hz=10.0, radial_load=1e12)
    with pytest.raises(InvalidParameterError, match="'radial_load'.*10 % of its diameter"):
        static_load_distribution(example_bearing(), cond, params=ModelParameters.paper())


def test_race_speed_beyond_the_model_is_refused_naming_the_speed():
    # 1e9 rpm was refused as a contact damping without a static state
    cond = OperatingCondition.from_rpm(1e9, radial_load=300.0)
    with pytest.raises(InvalidParameterError, match="race speeds reach"):
        static_load_distribution(example_bearing(), cond)


def test_a_support_that_lets_the_load_move_the_outer_race_a_metre_is_refused():
    # k_s = 1e-6 N/m put the outer race 3e8 m away and the casing channels at exactly 0
    cond = OperatingCondition(inner_race_hz=10.0, radial_load=300.0)
    soft = ModelParameters(outer_support_stiffness=1e-6)
    with pytest.raises(InvalidParameterError, match="'outer_support_stiffness'.*at least "
                                                    "300 N / 1 m = 300 N/m"):
        static_load_distribution(example_bearing(), cond, params=soft)
    s = static_load_distribution(example_bearing(), cond,
                                 params=ModelParameters(outer_support_stiffness=300.0))
    assert s.displacement[2] == pytest.approx(1.0, rel=1e-9)  # the bound itself is taken


@pytest.mark.parametrize("changes, match", [
    ({"lubricant_viscosity": 1e30}, r"'lubricant_viscosity'.*up to 1000 Pa s"),
    ({"pressure_viscosity": 1e30}, r"'pressure_viscosity'.*0 to 1e-07 1/Pa"),
])
def test_a_lubricant_beyond_any_oil_is_refused_naming_its_range(changes, match):
    # 1e30 of either made the film metres thick: "did not converge" after some 5 s
    with pytest.raises(InvalidParameterError, match=match):
        ModelParameters(**changes)
    name, = changes
    edge = {"lubricant_viscosity": 1e3, "pressure_viscosity": 1e-7}[name]
    assert getattr(ModelParameters(**{name: edge}), name) == edge  # the bound is taken


def test_a_contact_stiffness_beyond_any_bearing_is_refused_before_the_statics():
    # K = 1e300 overflowed the contact forces: "did not converge" after some 5 s, no cause
    import time

    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    start = time.monotonic()
    with pytest.raises(InvalidParameterError, match=r"'contact_stiffness'.*1e\+300 N/m\^1.111 "
                                                    r".*up to 1e\+09 N there"):
        static_load_distribution(example_bearing(), cond,
                                 params=ModelParameters(contact_stiffness=1e300))
    assert time.monotonic() - start < 2.5  # it ran some 5 s before
    k = 1e9 / 1e-6 ** (10 / 9)  # the bound itself is taken
    assert static_load_distribution(example_bearing(), cond,
                                    params=ModelParameters(contact_stiffness=k)).max_load > 0


def test_a_contact_damping_without_statics_is_refused_without_a_warning():
    # contact_damping = 1e300: the refusal naming its bound came after numpy's "overflow
    # encountered in dot" from the norms of the failed static iteration
    import warnings

    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=r"'contact_damping' parameter\. Allowed "
                                                        r"values are Hunt-Crossley coefficients "
                                                        r"of at most"):
            static_load_distribution(example_bearing(), cond,
                                     params=ModelParameters(contact_damping=1e300))
