"""CLI: what ``cmtool inspect`` says of the load and the ground truth a recording holds."""

import json

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, SpeedProfile, get_bearing
from cmtool.io import write_recording

from cli_helpers import run


def _recording(tmp_path, load, truth=None):
    rec = Recording(data=np.zeros((1, 100)), fs=1000.0, channels=[Channel(name="a", unit="g")],
                    condition=OperatingCondition.from_rpm(1797.0, 0.0, radial_load=load),
                    truth=truth or {})
    return str(write_recording(rec, tmp_path / "r.h5"))


def test_an_unknown_radial_load_is_said_to_be_unknown(capsys, tmp_path):
    # a converted CWRU file, whose records give no radial load, read "radial load 0 N"
    path = _recording(tmp_path, 0.0)
    code, out, _ = run(capsys, "inspect", path)
    assert code == 0
    assert "(stationary outer race); radial load unknown" in out and "0 N" not in out
    code, out, _ = run(capsys, "inspect", path, "--json")
    assert json.loads(out)["radial_load_n"] is None


def test_a_known_radial_load_is_given(capsys, tmp_path):
    path = _recording(tmp_path, 500.0)
    code, out, _ = run(capsys, "inspect", path)
    assert code == 0 and "radial load 500 N" in out
    code, out, _ = run(capsys, "inspect", path, "--json")
    assert json.loads(out)["radial_load_n"] == pytest.approx(500.0)


def test_truth_stored_as_json_text_is_given_as_json(capsys, tmp_path):
    # the simulator stores its defect list as JSON text: --json gave a string inside the JSON
    defects = [{"location": "outer_race", "width_m": 0.0005}]
    path = _recording(tmp_path, 500.0, {"defects": json.dumps(defects), "fault": "outer",
                                        "note": "[not JSON"})
    code, out, _ = run(capsys, "inspect", path, "--json")
    assert code == 0
    truth = json.loads(out)["truth"]
    assert truth["defects"] == defects
    assert truth["fault"] == "outer" and truth["note"] == "[not JSON"


@pytest.mark.parametrize("inner, outer, said", [
    (0.0, 0.0, "  expected fault frequencies: none, both races stand still (diagnose needs "
               "--inner-rpm or --outer-rpm)\n"),
    (600.0, 600.0, "  (the races turn together, not against each other: no fault line)\n"),
])
def test_inspect_says_when_the_speeds_make_no_fault_line(capsys, tmp_path, inner, outer, said):
    # every expected line printed at 0.000 Hz, with no word of why (diagnose refuses still
    # races and finds no fault line when they turn together)
    rec = Recording(data=np.zeros((1, 100)), fs=1000.0, channels=[Channel(name="a", unit="g")],
                    condition=OperatingCondition.from_rpm(inner, outer),
                    bearing=get_bearing("nu1004"))
    code, out, _ = run(capsys, "inspect", str(write_recording(rec, tmp_path / "r.h5")))
    assert code == 0 and said in out


def test_inspect_of_a_speed_whose_mean_is_zero_gives_the_lines(capsys, tmp_path):
    # a race reversing, 600 to -600 rpm, has a mean of 0 but turns
    rec = Recording(data=np.zeros((1, 1000)), fs=1000.0, channels=[Channel(name="a", unit="g")],
                    speed=SpeedProfile.from_rpm([0.0, 1.0], [600.0, -600.0], [0.0, 0.0]),
                    bearing=get_bearing("nu1004"))
    code, out, _ = run(capsys, "inspect", str(write_recording(rec, tmp_path / "r.h5")))
    assert code == 0
    assert "expected fault frequencies (at the mean speeds):" in out
    assert "stand still" not in out and "turn together" not in out


def test_truth_text_that_is_not_strict_json_is_given_as_it_is(capsys, tmp_path):
    # "[NaN, Infinity]" was decoded and written back as [null, null]: values lost
    path = _recording(tmp_path, 500.0, {"x": "[NaN, Infinity]", "z": "[1e999]"})
    code, out, _ = run(capsys, "inspect", path, "--json")
    assert code == 0
    assert json.loads(out)["truth"] == {"x": "[NaN, Infinity]", "z": "[1e999]"}
