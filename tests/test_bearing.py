import json
import math

import pytest

from cmtool import (
    BearingGeometry,
    InvalidParameterError,
    OperatingCondition,
    RotationSense,
    example_bearing,
    fault_frequencies,
    fault_phases,
    get_bearing,
)


def ff(bearing, inner_rpm, outer_rpm):
    return fault_frequencies(bearing, OperatingCondition.from_rpm(inner_rpm, outer_rpm))


class TestTwoRaceKinematics:
    # Values from ../shared/docs/model-notes.md (the paper's Table 2, corrected).
    def test_co_rotation_nu1004(self):
        f = ff(example_bearing(), 1000, 625)
        assert f.bpfo == pytest.approx(33.548, abs=5e-4)
        assert f.bpfi == pytest.approx(47.702, abs=5e-4)
        assert f.ftf == pytest.approx(12.997, abs=5e-4)

    def test_counter_rotation_nu1004(self):
        f = ff(example_bearing(), 1000, -625)
        assert f.bpfo == pytest.approx(145.376, abs=5e-4)
        assert f.bpfi == pytest.approx(206.707, abs=5e-4)
        assert f.ftf == pytest.approx(0.766, abs=5e-4)
        assert f.bpfi > f.bpfo

    @pytest.mark.parametrize(("name", "expected"), [
        ("bpfi", 5.4152), ("bpfo", 3.5848), ("ftf", 0.39828), ("bsf", 2.357),
    ])
    def test_cwru_6205_published_orders(self, name, expected):
        f = ff(get_bearing("skf-6205"), 60.0, 0.0)  # 1 rev/s: frequencies are orders
        assert getattr(f, name) == pytest.approx(expected, rel=2e-4)

    def test_stationary_outer_race_textbook(self):
        b = get_bearing("skf-6205")
        f = ff(b, 1797, 0)
        r = b.diameter_ratio
        fr = 1797 / 60
        assert f.bpfo == pytest.approx(b.n_elements / 2 * fr * (1 - r), rel=1e-12)
        assert f.bpfi == pytest.approx(b.n_elements / 2 * fr * (1 + r), rel=1e-12)
        assert f.load_zone == pytest.approx(f.bpfo, rel=1e-12)
        assert f.outer_modulation == 0.0
        assert f.inner_modulation == pytest.approx(fr)

    @pytest.mark.parametrize("outer", [625, -625, 0, 1000, -2000])
    def test_reversing_both_senses_changes_nothing(self, outer):
        a = ff(example_bearing(), 1000, outer).to_dict()
        b = ff(example_bearing(), -1000, -outer).to_dict()
        for key in a:
            if key.endswith("race_hz"):
                assert b[key] == -a[key]
            else:
                assert b[key] == pytest.approx(a[key], rel=1e-12, abs=1e-12)

    def test_equal_speeds_nothing_rolls(self):
        f = ff(example_bearing(), 1000, 1000)
        assert f.bpfo == pytest.approx(0, abs=1e-12)
        assert f.bpfi == pytest.approx(0, abs=1e-12)
        assert f.bsf == 0
        assert f.ftf == pytest.approx(1000 / 60)

    def test_of_and_modulation(self):
        f = ff(example_bearing(), 1000, -625)
        assert f.of("outer_race") == f.bpfo
        assert f.of("rolling_element") == f.two_bsf == 2 * f.bsf
        assert f.modulation("inner_race") == pytest.approx(1000 / 60)
        assert f.modulation("rolling_element") == f.ftf


class TestRotationSense:
    @pytest.mark.parametrize(("inner", "outer", "sense"), [
        (1000, 625, RotationSense.CO_ROTATION),
        (1000, -625, RotationSense.COUNTER_ROTATION),
        (-1000, 625, RotationSense.COUNTER_ROTATION),
        (1000, 0, RotationSense.STATIONARY_OUTER),
        (0, 600, RotationSense.STATIONARY_INNER),
    ])
    def test_from_signs(self, inner, outer, sense):
        assert OperatingCondition.from_rpm(inner, outer).rotation is sense

    def test_rpm_stored_as_hz(self):
        c = OperatingCondition.from_rpm(1500, -600, radial_load=200)
        assert c.inner_race_hz == 25.0
        assert c.outer_race_hz == -10.0
        assert c.outer_race_rpm == pytest.approx(-600)

    @pytest.mark.parametrize("bad", ["fast", float("nan"), None])
    def test_non_numeric_rpm(self, bad):
        with pytest.raises(InvalidParameterError, match="'inner_rpm'"):
            OperatingCondition.from_rpm(bad)

    def test_negative_load(self):
        with pytest.raises(InvalidParameterError, match="'radial_load'"):
            OperatingCondition.from_rpm(1000, radial_load=-1)


class TestGeometry:
    def test_catalogue(self):
        nu = get_bearing("NU1004")
        assert (nu.n_elements, nu.element_diameter, nu.pitch_diameter) == (13, 5.4e-3, 31e-3)
        assert nu.radial_clearance == 12e-6
        assert nu.hertz_exponent == pytest.approx(10 / 9)
        assert get_bearing("skf-6203").n_elements == 8
        assert get_bearing("mfpt").element_diameter == pytest.approx(0.235 * 0.0254)
        assert get_bearing("skf-6205").hertz_exponent == 1.5

    def test_unknown_name(self):
        with pytest.raises(InvalidParameterError, match="Unknown bearing 'nu9999'"):
            get_bearing("nu9999")

    def test_element_larger_than_pitch(self):
        with pytest.raises(InvalidParameterError, match="element_diameter"):
            BearingGeometry(n_elements=9, element_diameter=0.04, pitch_diameter=0.03)

    def test_too_few_elements(self):
        with pytest.raises(InvalidParameterError, match="'n_elements'.*integers from 3 to 10000"):
            BearingGeometry(n_elements=2, element_diameter=0.005, pitch_diameter=0.03)

    @pytest.mark.parametrize("n, shown", [(10_001, "10001"), (10**25, "an integer of 84 bits"),
                                          (10**400, "an integer of 1329 bits")],
                             ids=["10001", "25 digits", "401 digits"])
    def test_too_many_elements(self, n, shown):
        with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'n_elements' "
                           r"parameter\. Allowed values are integers from 3 to 10000, but got "
                           f"{shown} instead\\.$"):
            BearingGeometry(n_elements=n, element_diameter=1e-9, pitch_diameter=0.03)

    def test_a_bearing_json_with_a_401_digit_element_count_names_the_parameter(self, tmp_path):
        path = tmp_path / "b.json"
        path.write_text('{"n_elements": ' + "9" * 401 + ', "element_diameter_m": 0.005, '
                        '"pitch_diameter_m": 0.03}')
        with pytest.raises(InvalidParameterError, match="'n_elements' parameter"):
            get_bearing(path)

    def test_elements_do_not_fit(self):
        with pytest.raises(InvalidParameterError, match="do not fit"):
            BearingGeometry(n_elements=30, element_diameter=0.005, pitch_diameter=0.03)

    def test_contact_angle_range(self):
        with pytest.raises(InvalidParameterError, match="'contact_angle'"):
            BearingGeometry(n_elements=9, element_diameter=0.005, pitch_diameter=0.03,
                            contact_angle=math.pi / 2)

    @pytest.mark.parametrize("clearance", [0.5401e-3, 1e-3, 1.0])
    def test_a_clearance_beyond_a_tenth_of_the_element_is_refused(self, clearance):
        # 1 mm on the NU 1004's 5.4 mm rollers was accepted, then "diverged ... reduce the
        # time step"; 1 m on its 31 mm pitch was accepted too
        dims = {"n_elements": 13, "element_diameter": 5.4e-3, "pitch_diameter": 31e-3}
        with pytest.raises(InvalidParameterError, match=r"^Invalid value for the "
                           r"'radial_clearance' parameter\. Allowed values are clearances of "
                           r"at most 0\.1 of the element diameter \(0\.00054 m; real ones "
                           rf".*but got {clearance!r} instead\.$"):
            BearingGeometry(**dims, radial_clearance=clearance)
        values = {f"{k}_m" if k != "n_elements" else k: v for k, v in dims.items()}
        with pytest.raises(InvalidParameterError, match=r"'radial_clearance_m' parameter"):
            BearingGeometry.from_dict({**values, "radial_clearance_m": clearance})
        assert BearingGeometry(**dims, radial_clearance=0.54e-3).radial_clearance == 0.54e-3

    @pytest.mark.parametrize("degrees", [90, -1, 400])
    def test_a_file_contact_angle_is_refused_in_its_own_degrees(self, degrees):
        # it was refused as 'contact_angle' in radians: a key the file does not have
        values = {"n_elements": 9, "element_diameter_m": 0.005, "pitch_diameter_m": 0.03,
                  "contact_angle_deg": degrees}
        with pytest.raises(InvalidParameterError, match=r"'contact_angle_deg' parameter\. "
                           rf"Allowed values are angles in \[0, 90\) degrees, but got "
                           rf"{degrees} instead\.$"):
            BearingGeometry.from_dict(values)

    def test_dict_round_trip(self):
        b = get_bearing("nu1004")
        assert BearingGeometry.from_dict(b.to_dict()) == b

    def test_toml_and_json_files(self, tmp_path):
        toml = tmp_path / "b.toml"
        toml.write_text("[bearing]\nn_elements = 10\nelement_diameter_m = 0.006\n"
                        "pitch_diameter_m = 0.04\ncontact_angle_deg = 15\n"
                        "element_type = 'ball'\n")
        b = get_bearing(toml)
        assert b.n_elements == 10
        assert b.contact_angle == pytest.approx(math.radians(15))
        js = tmp_path / "b.json"
        js.write_text(json.dumps(b.to_dict()))
        assert get_bearing(js) == b

    def test_bad_files(self, tmp_path):
        bad = tmp_path / "b.toml"
        bad.write_text("n_elements = 10\nelement_diameter_m = 0.006\npitch_diameter_m = 0.04\n"
                       "rollers = 3\n")
        with pytest.raises(InvalidParameterError, match="Unknown bearing key.*rollers"):
            get_bearing(bad)
        bad.write_text("n_elements = [")
        with pytest.raises(InvalidParameterError, match="not valid TOML"):
            get_bearing(bad)
        with pytest.raises(InvalidParameterError, match="Cannot read bearing file"):
            get_bearing(tmp_path / "missing.json")


@pytest.mark.parametrize("value", [None, 5, 1.5, ["skf-6205"]])
def test_a_bearing_that_is_no_name_file_or_geometry_is_refused(value):
    with pytest.raises(InvalidParameterError, match="A bearing is a catalogue name, a geometry "
                                                    "file or a BearingGeometry, not"):
        get_bearing(value)


def test_a_json_bearing_file_may_start_with_a_byte_order_mark_as_a_toml_one_may(tmp_path):
    b = get_bearing("skf-6205")
    js, toml = tmp_path / "b.json", tmp_path / "b.toml"
    js.write_text(json.dumps(b.to_dict()), encoding="utf-8-sig")
    toml.write_text("designation = 'skf-6205'\n", encoding="utf-8-sig")
    assert get_bearing(js) == b
    assert get_bearing(toml) == b


def test_a_bearing_file_whose_designation_names_a_file_is_refused(tmp_path):
    # a designation alone is a catalogue name: a file naming itself, or a chain of files,
    # is refused before any second file is opened
    me = tmp_path / "self.toml"
    me.write_text(f"designation = {json.dumps(str(me))}\n")
    with pytest.raises(InvalidParameterError, match="designation alone names a catalogue bearing"):
        get_bearing(me)
    a, b = tmp_path / "a.json", tmp_path / "b.toml"
    a.write_text(json.dumps({"designation": str(b)}))
    b.write_text("designation = 'mfpt'\n")
    with pytest.raises(InvalidParameterError,
                       match=r"Unknown bearing '.*b\.toml': a designation alone"):
        get_bearing(a)
    assert get_bearing(b) == get_bearing("mfpt")  # a catalogue designation reads


@pytest.mark.parametrize("name, text", [("element_diameter", "0.005"), ("pitch_diameter", "0.03"),
                                        ("contact_angle", "0.1"), ("radial_clearance", b"0"),
                                        ("element_length", "0.005")])
def test_a_geometry_given_a_number_as_text_is_refused(name, text):
    values = {"n_elements": 9, "element_diameter": 0.005, "pitch_diameter": 0.03, name: text}
    with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{name}' parameter\. "
                       rf"Allowed values are numbers, not text, but got {text!r} instead\.$"):
        BearingGeometry(**values)


@pytest.mark.parametrize("key, text", [("element_diameter_m", "0.005"), ("n_elements", "9"),
                                       ("contact_angle_deg", "5"), ("radial_clearance_m", "0")])
@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_a_bearing_file_that_writes_a_number_as_text_is_refused(tmp_path, key, text, suffix):
    values = {"n_elements": 9, "element_diameter_m": 0.005, "pitch_diameter_m": 0.03, key: text}
    path = tmp_path / f"b{suffix}"
    path.write_text(json.dumps(values) if suffix == ".json" else
                    "".join(f"{k} = {json.dumps(v)}\n" for k, v in values.items()))
    # the file is named first: a command that reads it must not blame a recording
    with pytest.raises(InvalidParameterError, match=rf"^Bearing file '{path}': Invalid value "
                       rf"for the '{key}' parameter\. Allowed values are numbers, not text, "
                       rf"but got '{text}' instead\.$"):
        get_bearing(path)



@pytest.mark.parametrize("designation", [5, 6205.0, b"nu1004"])
def test_a_designation_that_is_not_text_is_refused(designation):
    # 5 was written to a file as '5' and read back unequal
    with pytest.raises(InvalidParameterError, match=r"'designation' parameter.*text or None"):
        BearingGeometry(n_elements=9, element_diameter=0.005, pitch_diameter=0.03,
                        designation=designation)
    for kept in ("nu1004", "6205-2RS JEM", None):
        assert BearingGeometry(n_elements=9, element_diameter=0.005, pitch_diameter=0.03,
                               designation=kept).designation == kept


@pytest.mark.parametrize("designation", ["pump\nDE", "a\x00b", "6205\t2RS", "x\u2028y"])
def test_a_designation_with_a_control_character_is_refused(designation):
    # a newline split the one-line output of cmtool frequencies and inspect; a NUL was
    # refused only when a file was written
    with pytest.raises(InvalidParameterError, match=r"'designation'.*control characters"):
        BearingGeometry(n_elements=9, element_diameter=0.005, pitch_diameter=0.03,
                        designation=designation)


@pytest.mark.parametrize("values", [None, [], "nu1004"])
def test_from_dict_of_no_mapping_is_a_type_error(values):
    # a list was told it lacked the geometry's keys, None was 'not iterable'
    with pytest.raises(TypeError, match="^values must be a mapping of bearing keys, got "):
        BearingGeometry.from_dict(values)


def test_fault_phases_names_lines_that_are_no_sequence():
    # lines=5 failed with "'int' object is not iterable"
    with pytest.raises(InvalidParameterError, match="'lines' parameter.*got 5 instead"):
        fault_phases(example_bearing(), OperatingCondition(inner_race_hz=10.0), [0.0, 1.0],
                     lines=5)
