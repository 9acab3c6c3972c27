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
    assert recs[0].problem == ""
    problems = [r.problem for r in recs[1:]]
    assert all(p.startswith("manifest entry: ") for p in problems)
    assert "'inner+outer' is not a known class" in problems[0]
    assert "shaft_speed_rpm is None, not a number" in problems[1]
    assert "sampling_rate_hz is '12 kHz', not a number" in problems[2]
    assert "no channels" in problems[3]
    assert recs[5].file == "entry 5" and "'file'" in problems[4]  # named by its place
    with pytest.raises(ValueError, match="inner\\+outer"):
        real_data.recording(recs[1], tmp_path)


@pytest.mark.parametrize("fields", [{"fault_label": None}, {"bearing": "SKF 6205-2RS"}])
def test_a_missing_label_or_a_bearing_without_dimensions_is_a_problem(tmp_path, fields):
    e = entry("cwru_12k_de_144.mat", **fields)
    if fields == {"fault_label": None}:
        del e["fault_label"]  # absent, not healthy
    (rec,) = write(tmp_path, [e])
    assert rec.problem.startswith("manifest entry: ") and rec.label == "unknown"


def test_a_verification_note_that_is_not_a_table_leaves_the_first_channel(tmp_path):
    (rec,) = write(tmp_path, [entry("cwru_12k_de_144.mat", verification="ok")])
    assert (rec.problem, rec.variable) == ("", "X144_DE_time")


def test_spellings_inches_numbers_positions_and_channels(tmp_path):
    inch = {k: v for k, v in GEOMETRY.items() if not k.endswith("_mm")}
    inch.update(element_diameter_in=0.3126, pitch_diameter_in=1.537, contact_angle_deg=None)
    recs = write(tmp_path, [
        entry("cwru_12k_de_144@3.mat", fault_label="Outer Race", bearing=inch,
              outer_race_fault_position="centred @3:00"),
        entry("cwru_12k_de_b.mat", record_number=156.0, fault_label="normal",
              dataset="Case Western Reserve University bearing data"),
        entry("cwru_12k_de_x.mat", record_number=258, fault_size="0.007 in (OR @12:00)",
              faulted_bearing="fan end",
              channels=[{"variable": "X258_DE_time"}, {"variable": "X258_FE_time"}]),
        entry("cwru_12k_de_d.mat", outer_race_fault_position="orthogonal (3:00)",
              channels=[{"variable": "X1_DE_time"}, {"variable": "X1_BA_time"}],
              verification={"analysed_channel": "X1_BA_time"}),
    ], grades={"144": "Y2", "156": "P2", "258": "Y1"})
    a, b, c, d = recs
    assert (a.label, a.grade, a.position) == ("outer_race", "Y2", "3:00")
    assert a.bearing.element_diameter == pytest.approx(7.94e-3, rel=1e-3)
    assert a.bearing.contact_angle == 0.0
    assert (b.label, b.dataset, b.grade, b.position) == ("healthy", "CWRU", "P2", "")
    assert (c.grade, c.position, c.variable) == ("Y1", "12:00", "X258_FE_time")
    assert (d.grade, d.position, d.variable) == (None, "3:00", "X1_BA_time")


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
    # no grades file: no grade, and the harness can say so
    assert write(tmp_path, [entry("cwru_12k_de_144.mat")])[0].grade is None
    assert real_data.grades(tmp_path) is None


def test_an_mfpt_rate_the_file_contradicts_is_refused(tmp_path):
    rng = np.random.default_rng(2)
    struct = {"gs": rng.normal(size=(8192, 1)), "sr": 48828.0, "rate": 25.0, "load": 270.0}
    scipy.io.savemat(tmp_path / "m.mat", {"bearing": struct})
    mfpt = {"dataset": "MFPT bearing fault data set", "channels": [{"variable": "bearing.gs"}],
            "bearing": {"rolling_elements": 8, "element_diameter_in": 0.235,
                        "pitch_diameter_in": 1.245}}
    good, bad = write(tmp_path, [entry("m.mat", sampling_rate_hz=48828, **mfpt),
                                 entry("m.mat", sampling_rate_hz=97656, **mfpt)])
    assert real_data.recording(good, tmp_path).fs == 48828
    with pytest.raises(RecordingError, match="contradicts the manifest's"):
        real_data.recording(bad, tmp_path)


@pytest.mark.parametrize(("text", "why"), [
    ("{not json", "not a readable JSON manifest"),
    (json.dumps({"records": []}), "holds no list of files"),
    (json.dumps([{"file": "a.mat"}]), "holds no list of files"),
])
def test_an_unreadable_manifest_is_one_clear_error(tmp_path, text, why):
    (tmp_path / "MANIFEST.json").write_text(text)
    with pytest.raises(real_data.ManifestError, match=why):
        real_data.records(tmp_path)
