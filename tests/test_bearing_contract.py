"""The bearing module's contract, pinned where mutation testing found it loose.

The catalogue against its published sources, every validation naming its own
parameter, the exact boundaries of the geometry checks, the defaults of
geometry files, and the load-zone line (issue 14 item 6).
"""

import json
import math
import os

import pytest

from cmtool import (
    CATALOGUE,
    BearingGeometry,
    FaultType,
    InvalidParameterError,
    OperatingCondition,
    fault_frequencies,
    fault_phases,
    get_bearing,
)

INCH = 0.0254
# Published geometry: Tian et al. Table 1 (NU 1004, roller length assumed 6 mm); CWRU
# Bearing Data Center specifications (SKF 6205, 6203); MFPT data set description.
PUBLISHED = {
    "nu1004": dict(n_elements=13, element_diameter_m=5.4e-3, pitch_diameter_m=31.0e-3,
                   element_length_m=6.0e-3, radial_clearance_m=12e-6, element_type="roller",
                   designation="nu1004", bore_diameter_m=20e-3, outside_diameter_m=42e-3),
    "skf-6205": dict(n_elements=9, element_diameter_m=0.3126 * INCH,
                     pitch_diameter_m=1.537 * INCH, element_type="ball",
                     designation="skf-6205", bore_diameter_m=25e-3, outside_diameter_m=52e-3),
    "skf-6203": dict(n_elements=8, element_diameter_m=0.2656 * INCH,
                     pitch_diameter_m=1.122 * INCH, element_type="ball",
                     designation="skf-6203", bore_diameter_m=17e-3, outside_diameter_m=40e-3),
    "mfpt": dict(n_elements=8, element_diameter_m=0.235 * INCH, pitch_diameter_m=1.245 * INCH,
                 element_type="ball", designation="mfpt"),
}


@pytest.mark.parametrize("name", PUBLISHED)
def test_the_catalogue_is_the_published_geometry(name):
    got = get_bearing(name).to_dict()
    expected = {"contact_angle_deg": 0.0, "radial_clearance_m": 0.0, **PUBLISHED[name]}
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-12) if isinstance(value, float) \
            else got[key] == value, key
    for key in ("element_length_m", "bore_diameter_m", "outside_diameter_m"):
        if key not in expected:
            assert got.get(key) is None, key
    assert set(CATALOGUE) == set(PUBLISHED)


GOOD = dict(n_elements=9, element_diameter=8e-3, pitch_diameter=39e-3)


@pytest.mark.parametrize("field, value", [
    ("n_elements", 2), ("element_diameter", 0.0), ("pitch_diameter", -1.0),
    ("contact_angle", float("nan")), ("element_length", 0.0), ("radial_clearance", -1e-6),
    ("element_type", "needle"), ("bore_diameter", 0.0), ("outside_diameter", -1.0),
])
def test_each_check_names_its_parameter(field, value):
    with pytest.raises(InvalidParameterError,
                       match=rf"^Invalid value for the '{field}' parameter\. Allowed values"):
        BearingGeometry(**{**GOOD, field: value})


def test_geometry_boundaries():
    with pytest.raises(InvalidParameterError, match=r"^Invalid bearing geometry: "
                                                    r"element_diameter \(0\.01 m\) must be "
                                                    r"smaller than pitch_diameter \(0\.01 m\)"):
        BearingGeometry(n_elements=3, element_diameter=0.01, pitch_diameter=0.01)
    # elements that exactly fill the pitch circle fit; one more micrometre does not
    BearingGeometry(n_elements=4, element_diameter=math.pi, pitch_diameter=4.0)
    with pytest.raises(InvalidParameterError, match=r"^Invalid bearing geometry: 4 elements "
                                                    r"of 3\.14159 m do not fit"):
        BearingGeometry(n_elements=4, element_diameter=math.pi + 1e-6, pitch_diameter=4.0)
    BearingGeometry(**GOOD, contact_angle=0.0)
    # the races need room: a bore or an outside diameter across the elements is refused
    BearingGeometry(**GOOD, bore_diameter=30.9e-3, outside_diameter=47.1e-3)
    with pytest.raises(InvalidParameterError, match=r"^Invalid bearing geometry: bore_diameter "
                                                    r"\(0\.031 m\) must be smaller than "
                                                    r"pitch_diameter - element_diameter "
                                                    r"\(0\.031 m\)"):
        BearingGeometry(**GOOD, bore_diameter=31e-3)
    with pytest.raises(InvalidParameterError, match=r"outside_diameter \(0\.01 m\) must be "
                                                    r"larger than pitch_diameter \+ "
                                                    r"element_diameter \(0\.047 m\)"):
        BearingGeometry(**GOOD, outside_diameter=0.01)
    BearingGeometry(**GOOD, contact_angle=math.pi / 2 - 1e-9)  # an angular-contact extreme
    for bad in (-1e-9, math.pi / 2):
        with pytest.raises(InvalidParameterError, match=r"^Invalid value for the "
                                                        r"'contact_angle' parameter\. Allowed "
                                                        r"values are angles in \[0, pi/2\)"):
            BearingGeometry(**GOOD, contact_angle=bad)
    assert BearingGeometry(**GOOD, radial_clearance=0.0).radial_clearance == 0.0


def test_geometry_file_defaults_and_errors(tmp_path):
    minimal = {"n_elements": 9, "element_diameter_m": 8e-3, "pitch_diameter_m": 39e-3}
    b = BearingGeometry.from_dict(minimal)
    assert (b.contact_angle, b.radial_clearance, b.element_type, b.element_length) == \
        (0.0, 0.0, "roller", None)
    path = tmp_path / "b.json"
    path.write_text(json.dumps({**minimal, "designation": "lager-ü"}), encoding="utf-8")
    assert BearingGeometry.from_file(path).designation == "lager-ü"
    with pytest.raises(InvalidParameterError, match=r"^Bearing description lacks "
                                                    r"\['pitch_diameter_m'\] \(or give only a "
                                                    r"catalogue 'designation'\)\.$"):
        BearingGeometry.from_dict({"n_elements": 9, "element_diameter_m": 8e-3})
    path.write_text("[1, 2]")
    with pytest.raises(InvalidParameterError, match=rf"^Bearing file '{path}' holds no table "
                                                    r"of keys\.$"):
        BearingGeometry.from_file(path)
    path.write_text("{not json")
    with pytest.raises(InvalidParameterError, match=rf"^Bearing file '{path}' is not valid "
                                                    "JSON: "):
        BearingGeometry.from_file(path)
    with pytest.raises(InvalidParameterError, match=r"^Cannot read bearing file "
                                                    r"'.*nope\.json': No such file"):
        BearingGeometry.from_file(tmp_path / "nope.json")
    with pytest.raises(InvalidParameterError, match=r"^Unknown bearing 'nx42'\. Allowed values "
                                                    r"are 'nu1004', 'skf-6205', 'skf-6203', "
                                                    r"'mfpt' or a \.toml/\.json geometry "
                                                    r"file\.$"):
        get_bearing("nx42")


@pytest.mark.parametrize("kwargs, field", [
    ({"inner_race_hz": float("inf")}, "inner_race_hz"),
    ({"inner_race_hz": 1.0, "outer_race_hz": float("nan")}, "outer_race_hz"),
    ({"inner_race_hz": 1.0, "radial_load": -1.0}, "radial_load"),
])
def test_condition_checks_name_their_parameter(kwargs, field):
    with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{field}' "):
        OperatingCondition(**kwargs)


def test_from_rpm_names_the_rpm_and_defaults_to_no_load():
    assert OperatingCondition.from_rpm(600.0).radial_load == 0.0
    assert OperatingCondition.from_rpm(600.0).outer_race_hz == 0.0
    for args, field in (((float("nan"),), "inner_rpm"), ((1.0, float("inf")), "outer_rpm")):
        with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{field}' "):
            OperatingCondition.from_rpm(*args)


def test_the_load_zone_line_is_elements_times_cage_speed():
    # a healthy loaded bearing: every element passes the load zone once per cage turn
    b = get_bearing("skf-6205")
    for inner, outer in ((1797.0, 0.0), (1000.0, -625.0), (1000.0, 625.0)):
        ff = fault_frequencies(b, OperatingCondition.from_rpm(inner, outer))
        r = b.element_diameter / b.pitch_diameter
        cage = 0.5 * (inner / 60 * (1 - r) + outer / 60 * (1 + r))
        assert ff.load_zone == pytest.approx(9 * abs(cage), rel=1e-12)
        assert ff.of(FaultType.NONE) == 0.0 and ff.modulation(FaultType.NONE) == 0.0
        assert ff.of("outer_race") == ff.bpfo and ff.modulation("inner_race") == abs(inner / 60)
    # the enum's own "'cage' is not a valid FaultType" named neither parameter nor choices
    phases = fault_phases(b, OperatingCondition.from_rpm(1000.0), [0.0, 1.0])
    for call in (ff.of, ff.modulation, phases.of, phases.frequency_of):
        with pytest.raises(InvalidParameterError, match="'fault' parameter. Allowed values are "
                                                        "'none', 'inner_race', 'outer_race' and "
                                                        "'rolling_element', but got 'cage'"):
            call("cage")


def test_wrong_types_are_named():
    cond = OperatingCondition.from_rpm(1000.0)
    with pytest.raises(TypeError, match=r"^bearing must be a BearingGeometry, got str$"):
        fault_frequencies("nu1004", cond)
    with pytest.raises(TypeError, match=r"^condition must be an OperatingCondition, got "
                                        r"dict$"):
        fault_frequencies(get_bearing("nu1004"), {})


def test_geometry_file_messages_name_the_key_and_the_file(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the "
                                                    r"'contact_angle_deg' parameter"):
        BearingGeometry.from_dict({"n_elements": 9, "element_diameter_m": 8e-3,
                                   "pitch_diameter_m": 39e-3, "contact_angle_deg": "steep"})
    with pytest.raises(InvalidParameterError, match=r"^Cannot read bearing file "
                                                    r"'.*nope\.toml': No such file"):
        BearingGeometry.from_file(tmp_path / "nope.toml")
    fifo = tmp_path / "b.json"
    os.mkfifo(fifo)
    with pytest.raises(InvalidParameterError, match=r"^Cannot read bearing file '.*b\.json': "
                                                    r"not a regular file"):
        BearingGeometry.from_file(fifo)


def test_a_bad_value_in_a_geometry_file_names_the_file(tmp_path):
    path = tmp_path / "b.toml"
    path.write_text('n_elements = 13\nelement_diameter_m = 0.0054\npitch_diameter_m = 0.031\n'
                    'element_type = "cube"\n')
    with pytest.raises(InvalidParameterError, match=rf"^Bearing file '{path}': Invalid value "
                                                    r"for the 'element_type' parameter"):
        BearingGeometry.from_file(path)
