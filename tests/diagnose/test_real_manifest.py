"""The real-data harness (``bench/real_data.py``) on manifests written for the test.

No real recording is needed: each entry is built here, in the manifest's
own schema, with a small .mat file where one is read.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.io

from cmtool import RecordingError

import real_data

GEOMETRY = {"model": "SKF 6205", "rolling_elements": 9, "element_diameter_mm": 7.94,
            "pitch_diameter_mm": 39.04, "contact_angle_deg": 0.0}


def entry(name: str, **fields) -> dict:
    base = {"file": name, "dataset": "CWRU Bearing Data Center (Case Western Reserve University)",
            "fault_label": "outer", "sampling_rate_hz": 12000, "shaft_speed_rpm": 1797,
            "bearing": dict(GEOMETRY), "channels": [{"variable": "X144_DE_time"}]}
    return {**base, **fields}


def write(folder, entries, grades=None):
    (folder / "MANIFEST.json").write_text(json.dumps({"files": entries}))
    if grades is not None:
        (folder / "smith_randall_grades.json").write_text(
            json.dumps({"grades_12k_drive_end": grades}))
    return real_data.records(folder)


def test_each_bad_entry_names_its_problem_and_spoils_no_other(tmp_path):
    recs = write(tmp_path, [
        entry("cwru_12k_de_144.mat"),
        entry("a.mat", fault_label="inner+outer"),
        entry("b.mat", shaft_speed_rpm=None),
        entry("c.mat", sampling_rate_hz="12 kHz"),
        entry("d.mat", channels=[]),
        {"dataset": "CWRU"},
    ])
    assert [r.problem for r in recs][0] == ""
    problems = [r.problem for r in recs[1:]]
    assert all(p.startswith("manifest entry: ") for p in problems)
    assert "'inner+outer'" in problems[0]
    assert "'file'" in problems[4]  # the entry without a file name is named by its place
    with pytest.raises(ValueError, match="inner\\+outer"):
        real_data.recording(recs[1], tmp_path)


def test_spellings_inches_numbers_positions_and_channels(tmp_path):
    inch = {k: v for k, v in GEOMETRY.items() if not k.endswith("_mm")}
    inch.update(element_diameter_in=0.3126, pitch_diameter_in=1.537, contact_angle_deg=None)
    recs = write(tmp_path, [
        entry("cwru_12k_de_144@3.mat", fault_label="Outer Race", bearing=inch,
              outer_race_fault_position="centred @3:00"),
        entry("x.mat", record_number=156.0, fault_label="normal",
              dataset="Case Western Reserve University bearing data"),
        entry("cwru_12k_de_x.mat", record_number=258, fault_size="0.007 in (OR @12:00)",
              faulted_bearing="fan end",
              channels=[{"variable": "X258_DE_time"}, {"variable": "X258_FE_time"}]),
    ], grades={"144": "Y2", "258": "Y1"})
    a, b, c = recs
    assert (a.label, a.grade, a.position) == ("outer_race", "Y2", "3:00")
    assert a.bearing.element_diameter == pytest.approx(7.94e-3, rel=1e-3)
    assert a.bearing.contact_angle == 0.0
    assert (b.label, b.dataset, b.grade, b.position) == ("healthy", "CWRU", None, "")
    assert (c.grade, c.position, c.variable) == ("Y1", "12:00", "X258_FE_time")


def test_a_file_that_contradicts_its_entry_is_refused(tmp_path):
    rng = np.random.default_rng(1)
    scipy.io.savemat(tmp_path / "u.mat", {"Data": rng.normal(size=(4096, 1)),
                                          "SampleFrequency": 20000.0})
    rec, missing = write(tmp_path, [
        entry("u.mat", dataset="UESTC Bearing Dataset", sampling_rate_hz=25600,
              channels=[{"variable": "Data"}]),
        entry("absent.mat"),
    ])
    with pytest.raises(RecordingError, match="contradicts"):
        real_data.recording(rec, tmp_path)
    with pytest.raises(RecordingError, match="No such file"):
        real_data.recording(missing, tmp_path)
    assert write(tmp_path, [entry("u.mat")])[0].grade is None  # no grades file: no grade
