"""What the dynamic model refuses because it cannot represent it, and what it records.

The model is planar, its defects on one surface do not overlap, and an unbalance is a
force that turns with its race: inputs outside that are refused with one line.
"""

import dataclasses
import math

import pytest

from cmtool import OperatingCondition, fault_frequencies, get_bearing
from cmtool.exceptions import InvalidParameterError
from cmtool.model import (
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
