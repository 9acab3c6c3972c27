"""Histories in the dataset spec: parsing, growth laws, drift, files with identity, resume."""

from __future__ import annotations

import copy
import json
import math
import re
import shutil
from datetime import UTC, datetime

import numpy as np
import pytest

from cmtool.dataset import generate_dataset, load_spec, read_labels, verify_dataset
from cmtool.exceptions import InvalidParameterError
from cmtool.io import open_recording

from dataset_helpers import folder_digest

HISTORY = {
    "dataset": {"name": "h", "seed": 11, "duration_s": 0.1, "fs_hz": 25600,
                "samples_per_shard": 3},
    "parameters": {"inner_rpm": 1000, "outer_rpm": -625, "load_n": 300},
    "history": {
        "start": "2026-04-01T06:00:00+02:00", "interval_h": 12, "count": 5,
        "speed_drift": 0.02, "speed_scatter": 0.005, "load_drift": 0.1, "load_scatter": 0.05,
        "drift_period_days": 2, "noise_rms_m_s2": 0.5,
        "assets": [
            {"name": "m1", "measurement_point": "DE"},
            {"name": "m2", "fault_type": "inner_race", "fault_start_day": 1.0,
             "width_start_mm": 0.2, "width_end_mm": 0.8, "growth": "linear"},
        ],
    },
}


@pytest.fixture
def history():
    return copy.deepcopy(HISTORY)


def test_the_recordings_of_each_asset_in_time_order(history):
    spec = load_spec(history)
    assert spec.sampling == "history" and spec.n_samples == 10 and spec.n_shards == 4
    m1, m2 = spec.samples[:5], spec.samples[5:]
    assert {s.asset for s in m1} == {"m1"} and {s.measurement_point for s in m2} == {""}
    times = [datetime.fromisoformat(s.start_time) for s in m1]
    assert times[0] == datetime(2026, 4, 1, 4, tzinfo=UTC)
    stamps = [t.timestamp() for t in times]
    assert list(np.diff(stamps)) == [12 * 3600.0] * 4
    # linear growth from day 1 (recording 2) to the last recording (day 2): 0.2, 0.5, 0.8 mm
    assert [s.fault_type for s in m2] == ["none"] * 2 + ["inner_race"] * 3
    assert [s.fault_size_mm for s in m2] == pytest.approx([0, 0, 0.2, 0.5, 0.8])
    assert all(s.fault_size_mm == 0 and s.fault_type == "none" for s in m1)


def test_a_mapping_read_by_tomllib_is_the_spec_of_its_file(history, tmp_path):
    # TOML gives history.start as a datetime: the tables tomllib reads are the file's spec
    import tomllib

    path = tmp_path / "history.toml"
    path.write_text('[dataset]\nseed = 11\nduration_s = 0.1\nfs_hz = 25600\n'
                    '[parameters]\ninner_rpm = 1000\nouter_rpm = -625\n'
                    '[history]\nstart = 2026-04-01T06:00:00+02:00\ncount = 2\n'
                    '[[history.assets]]\nname = "m1"\n', encoding="utf-8")
    tables = tomllib.loads(path.read_text(encoding="utf-8"))
    assert isinstance(tables["history"]["start"], datetime)
    spec = load_spec(tables)
    assert spec.digest == load_spec(path).digest
    assert datetime.fromisoformat(spec.samples[0].start_time) == datetime(2026, 4, 1, 4, tzinfo=UTC)
    tables["dataset"]["name"] = tables["history"]["start"]
    with pytest.raises(InvalidParameterError, match=r"'dataset.name' parameter"):
        load_spec(tables)


def test_a_recording_before_the_year_1000_is_named_by_four_digits_of_year(history):
    from cmtool.dataset._history import recording_path

    history["history"].update(start="0999-12-31T12:00:00Z", count=3)
    names = [recording_path(s) for s in load_spec(history).samples[:2]]
    assert names == ["m1/m1_DE_09991231T120000Z.h5", "m1/m1_DE_10000101T000000Z.h5"]


def test_a_load_that_drift_and_scatter_take_to_zero_is_refused_before_any_work():
    # both at their bounds: this seed takes recording 152 of 400 to no load, where the model
    # refused it; the run stopped there, after writing the recordings before it
    spec = {"dataset": {"seed": 1, "duration_s": 0.05, "fs_hz": 25600},
            "parameters": {"inner_rpm": 1000, "outer_rpm": -600, "load_n": 300},
            "history": {"start": "2026-01-01T06:00:00Z", "count": 400, "load_drift": 0.9,
                        "load_scatter": 0.3, "assets": [{"name": "p1"}]}}
    with pytest.raises(InvalidParameterError,
                       match=r"Recording 152 of asset 'p1' \(2026-06-02T06:00:00\+00:00\) "
                             r"would have no load: 'history.load_drift'"):
        load_spec(spec)
    spec["history"].update(load_drift=0.5, load_scatter=0.1)
    assert min(s.load_n for s in load_spec(spec).samples) > 0


@pytest.mark.parametrize(("name", "point", "match"), [
    # each was accepted, then failed once the output folder and manifest were made (or, for
    # labels.csv, once every recording was written)
    ("p1\n", "DE", r"'history.assets\[0\].name' parameter"),
    ("m1", "DE\n", r"'history.assets\[0\].measurement_point' parameter"),
    ("manifest.json", "", r"'manifest.json' is the name of a file of the dataset"),
    ("Labels.CSV", "", r"'Labels.CSV' is the name of a file of the dataset"),
    ("a" * 240, "DE", r"file names of 263 characters, more than the 255"),
])
def test_an_asset_name_that_cannot_be_its_folder_or_file_is_refused(history, tmp_path, name,
                                                                     point, match):
    history["history"]["assets"][0].update(name=name, measurement_point=point)
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(history, out_dir=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_an_asset_name_of_the_longest_file_name_is_taken(history):
    history["history"]["assets"][0].update(name="a" * 232, measurement_point="DE")
    assert load_spec(history).n_samples == 10


def test_the_exponential_law(history):
    history["history"]["assets"][1]["growth"] = "exponential"
    widths = [s.fault_size_mm for s in load_spec(history).samples[7:]]
    assert widths == pytest.approx([0.2, 0.4, 0.8])  # 0.2 * 4 ** u, u = 0, 1/2, 1


def test_speed_and_load_drift_keep_the_rotation_and_stay_in_bounds(history):
    spec = load_spec(history)
    ratio = [s.outer_rpm / s.inner_rpm for s in spec.samples]
    assert ratio == pytest.approx([-0.625] * 10)
    speeds = np.array([s.inner_rpm for s in spec.samples]) / 1000 - 1
    loads = np.array([s.load_n for s in spec.samples]) / 300 - 1
    assert np.all(np.abs(speeds) < 0.02 + 5 * 0.005) and speeds.std() > 0
    assert np.all(np.abs(loads) < 0.1 + 5 * 0.05) and loads.std() > 0
    again = load_spec(history)
    assert [s.load_n for s in again.samples] == [s.load_n for s in spec.samples]
    history["dataset"]["seed"] = 12
    assert [s.load_n for s in load_spec(history).samples] != [s.load_n for s in spec.samples]


@pytest.mark.parametrize(("change", "match"), [
    (lambda h: h["history"].update(colour=1), "Unknown key 'history.colour'"),
    (lambda h: h["history"].pop("start"), "lacks 'start'"),
    (lambda h: h["history"].update(start="yesterday"), "'history.start'"),
    (lambda h: h["history"].update(count=0), "'history.count'"),
    (lambda h: h["history"].update(interval_h=0), "'history.interval_h'"),
    (lambda h: h["history"].update(speed_scatter=0.5), "'history.speed_scatter'"),
    (lambda h: h["history"].update(noise_rms_m_s2=-1), "'history.noise_rms_m_s2'"),
    # an integer past float (TOML integers are unbounded) gave a bare OverflowError
    (lambda h: h["history"].update(noise_rms_m_s2=10**400), "'history.noise_rms_m_s2'"),
    (lambda h: h["history"].update(assets=[]), "'history.assets'"),
    (lambda h: h["history"]["assets"].append({"name": "m1", "measurement_point": "DE"}),
     "Repeated asset and measurement point in 'history.assets': [0] and [2] are both "
     "asset 'm1' at 'DE'"),
    # one folder, or one file name, where case is ignored (macOS, Windows)
    (lambda h: h["history"]["assets"].append({"name": "M1", "measurement_point": "NDE"}),
     "'history.assets[0].name' = 'm1' and 'history.assets[2].name' = 'M1' differ "
     "only in case"),
    (lambda h: h["history"]["assets"].append({"name": "m1", "measurement_point": "de"}),
     "'history.assets[0].measurement_point' = 'DE' and "
     "'history.assets[2].measurement_point' = 'de' of asset 'm1' differ only in case"),
    (lambda h: h["history"]["assets"][0].update(name="bad name"), "'history.assets[0].name'"),
    # its folder was taken for a temporary file: verify_dataset said it was left behind
    (lambda h: h["history"]["assets"][0].update(name="m1.PART"),
     "'history.assets[0].name' = 'm1.PART' ends in '.part'"),
    (lambda h: h["history"]["assets"][0].update(width_start_mm=0.1),
     "'history.assets[0].width_start_mm' needs a 'fault_type'"),
    (lambda h: h["history"]["assets"][1].pop("width_end_mm"), "no 'width_end_mm'"),
    (lambda h: h["history"]["assets"][1].update(fault_start_day=9), "fault_start_day"),
    (lambda h: h["history"]["assets"][1].update(growth="cubic"), "'history.assets[1].growth'"),
    (lambda h: h["history"]["assets"][1].update(width_end_mm=9.0), "Impossible defect"),
    (lambda h: h["parameters"].update(load_n={"min": 1, "max": 2}), "must be one value"),
    (lambda h: h["parameters"].update(fault_type="none"), "'parameters.fault_type' is not used"),
    (lambda h: h["dataset"].update(count=3), "'dataset.count' is not used with [history]"),
    (lambda h: h.update(split={"train": 1.0}), "has no [split]"),
    # refused up front, not after building 1e8 recordings (or a raw OverflowError)
    (lambda h: h["history"].update(count=10**8), "'history.count'"),
    (lambda h: h["history"].update(count=10**11), "'history.count'"),
    (lambda h: h["history"].update(count=6 * 10**5, interval_h=1), "1200000 recordings"),
    (lambda h: h["history"].update(interval_h=1e9), "beyond the calendar"),
    (lambda h: h["history"].update(interval_h=1e300), "beyond the calendar"),
    (lambda h: h["history"].update(start="9999-12-31T23:00:00Z", interval_h=24, count=3),
     "beyond the calendar"),
    (lambda h: h["history"].update(start="0001-01-01T00:00:00+01:00"), "'history.start'"),
    # a leap second is named as such, as for a recording's start time (it read "not ISO 8601")
    (lambda h: h["history"].update(start="2016-12-31T23:59:60Z"),
     "history.start: '2016-12-31T23:59:60Z' is a leap second"),
    # recordings less than a second apart would share a file name (one overwrites the other)
    (lambda h: h["history"].update(interval_h=1e-4), "'history.interval_h'"),
])
def test_bad_histories_name_the_key(history, change, match):
    change(history)
    with pytest.raises(InvalidParameterError, match=re.escape(match)):
        load_spec(history)


def test_recordings_with_identity_labels_and_a_manifest(history, tmp_path):
    out = tmp_path / "out"
    result = generate_dataset(history, out, jobs=1)
    assert result.n_samples == 10 and verify_dataset(out) == ()
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.h5"))
    assert files[0] == "m1/m1_DE_20260401T040000Z.h5" and len(files) == 10
    assert files[-1] == "m2/m2_20260403T040000Z.h5"
    labels = read_labels(out)
    assert [row["file"] for row in labels] == [f for f in files if f.startswith("m1")] + [
        f for f in files if f.startswith("m2")]
    assert labels[9]["fault_type"] == "inner_race" and labels[9]["shard"] == "batch-00003"
    with open_recording(out / labels[9]["file"]) as rec:
        assert rec.asset == "m2" and rec.measurement_point is None
        assert rec.start_time.isoformat() == labels[9]["start_time"]
        assert rec.truth["fault_size_mm"] == pytest.approx(0.8)
        assert rec.condition.inner_race_rpm == pytest.approx(labels[9]["inner_rpm"])
        assert any("background" in step for step in rec.processing)
        data = rec.read().data
    # the background: the same history without it differs by white noise of 0.5 m/s^2
    history["history"]["noise_rms_m_s2"] = 0.0
    generate_dataset(history, tmp_path / "quiet", jobs=1)
    with open_recording(out / labels[0]["file"]) as noisy, \
            open_recording(tmp_path / "quiet" / labels[0]["file"]) as quiet:
        background = noisy.read().data.astype(np.float64) - quiet.read().data
    assert np.std(background) == pytest.approx(0.5, rel=0.05)
    assert data.dtype == np.float32
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["history"]["assets"] == ["m1", "m2"] and manifest["complete"]


def test_engines_give_the_same_files_and_resume_recomputes_a_changed_batch(history, tmp_path):
    generate_dataset(history, tmp_path / "serial", jobs=1)
    generate_dataset(history, tmp_path / "pool", jobs=2)

    def digests(folder):
        return {p.relative_to(folder).as_posix(): d for sub in ("m1", "m2")
                for p, d in ((folder / sub / n, h)
                             for n, h in folder_digest(folder / sub, "*.h5").items())}

    reference = digests(tmp_path / "serial")
    assert digests(tmp_path / "pool") == reference
    out = tmp_path / "pool"
    victim = sorted((out / "m2").glob("*.h5"))[0]
    victim.write_bytes(b"damaged")
    assert verify_dataset(out) == (f"m2/{victim.name} does not match its checksum",)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    result = generate_dataset(history, out, jobs=1, resume=True)
    assert len(result.computed_shards) == 1 and len(result.reused_shards) == 3
    assert digests(out) == reference and verify_dataset(out) == ()
    assert math.isfinite(result.elapsed_s)


def test_a_batch_file_outside_the_folder_is_a_malformed_manifest(history, tmp_path):
    out = tmp_path / "out"
    generate_dataset(history, out, jobs=1)
    manifest = json.loads((out / "manifest.json").read_text())
    files = manifest["shards"]["batch-00000"]["files"]
    files["../elsewhere.h5"] = files.popitem()[1]  # resume and verify would hash it
    (out / "manifest.json").write_text(json.dumps(manifest))
    assert verify_dataset(out) == (
        'cannot read manifest.json: field shards["batch-00000"].files names '
        "'../elsewhere.h5', not a relative path inside the dataset folder",)
    with pytest.raises(InvalidParameterError, match=r"field shards\["):
        generate_dataset(history, out, jobs=1, resume=True)


def test_a_batch_that_lists_fewer_files_than_recordings_is_a_problem(history, tmp_path):
    # verify checked only the files listed: with none listed and none on disk it found none
    out = tmp_path / "out"
    generate_dataset(history, out, jobs=1)
    manifest = json.loads((out / "manifest.json").read_text())
    entry = manifest["shards"]["batch-00000"]
    for rel in entry["files"]:
        (out / rel).unlink()
    entry["files"] = {}
    (out / "manifest.json").write_text(json.dumps(manifest))
    assert verify_dataset(out) == (
        f"batch-00000 lists 0 file(s) for its {entry['n_samples']} recordings",)


def test_resume_keeps_only_the_spec_batches_whole_with_the_spec_counts(history, tmp_path):
    # a recorded batch the spec does not have was kept (and counted), one with a file left
    # out of its entry was kept without it, and a kept entry's counts came from the manifest
    out = tmp_path / "out"
    generate_dataset(history, out, jobs=1)
    reference = json.loads((out / "manifest.json").read_text())
    manifest = copy.deepcopy(reference)
    manifest["complete"] = False
    manifest["shards"]["batch-00099"] = manifest["shards"]["batch-00000"]
    manifest["shards"]["batch-00001"]["files"].popitem()
    manifest["shards"]["batch-00002"]["n_samples"] = 7
    (out / "manifest.json").write_text(json.dumps(manifest))
    result = generate_dataset(history, out, jobs=1, resume=True)
    assert result.computed_shards == ("batch-00001",)
    assert result.manifest["shards"] == reference["shards"]
    assert verify_dataset(out) == ()


def test_an_interrupted_history_run_is_verified_by_batch(history, tmp_path):
    # the manifest got its history entry only when the run completed: verify read an
    # interrupted run's batches as shards and named shard files that no history run has
    out = tmp_path / "out"
    calls = []

    def stop_after_the_first_batch(done, total):
        calls.append(done)
        if done:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        generate_dataset(history, out, jobs=1, progress=stop_after_the_first_batch)
    manifest = json.loads((out / "manifest.json").read_text())
    assert not manifest["complete"] and list(manifest["shards"]) == ["batch-00000"]
    assert manifest["history"] == {"assets": ["m1", "m2"], "count": 5}
    assert verify_dataset(out) == ("the run is not complete (resume it)",
                                   "batch-00001 is not recorded in the manifest",
                                   "batch-00002 is not recorded in the manifest",
                                   "batch-00003 is not recorded in the manifest")
    generate_dataset(history, out, jobs=1, resume=True)
    assert verify_dataset(out) == ()


def test_a_resume_counts_only_the_recordings_still_to_compute_against_the_disk(
        history, tmp_path, monkeypatch):
    # the kept batches were looked up under shard names: every recording counted as to do
    from cmtool.dataset import _generate

    out = tmp_path / "out"
    generate_dataset(history, out, jobs=1)
    manifest = json.loads((out / "manifest.json").read_text())
    del manifest["shards"]["batch-00001"]
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    counted = []
    real = _generate.check_free_space

    def spy(folder, n_samples, *args, **kwargs):
        counted.append(n_samples)
        return real(folder, n_samples, *args, **kwargs)

    monkeypatch.setattr(_generate, "check_free_space", spy)
    result = generate_dataset(history, out, jobs=1, resume=True)
    assert result.computed_shards == ("batch-00001",) and counted == [3]
    assert verify_dataset(out) == ()


def test_verify_lists_what_does_not_belong_to_the_dataset(history, tmp_path):
    # an extra.h5 dropped into an asset folder passed verify_dataset (and trend would read it)
    out = tmp_path / "out"
    generate_dataset(history, out, jobs=1)
    one = next((out / "m1").glob("*.h5"))
    shutil.copyfile(one, out / "m1" / "extra.h5")
    (out / "notes.txt").write_text("mine")
    (out / "stray").mkdir()
    # what cmtool trend keeps, under the monitor's own name for it
    from cmtool.monitor._index import INDEX_NAME

    (out / "m2" / INDEX_NAME).write_text("{}")
    (out / INDEX_NAME).write_text("{}")
    assert verify_dataset(out) == (
        "notes.txt does not belong to the dataset (not in its manifest)",
        "stray/ does not belong to the dataset (not in its manifest)",
        "m1/extra.h5 does not belong to the dataset (not in its manifest)",
    )
    for p in (out / "m1" / "extra.h5", out / "notes.txt"):
        p.unlink()
    (out / "stray").rmdir()
    assert verify_dataset(out) == ()


@pytest.mark.parametrize("value", [10**400, -10**5000], ids=["400 digits", "5000 digits"])
def test_an_integer_past_float_is_named_by_its_size_not_its_digits(history, value):
    # as in the dataset table: all the digits printed, or Python's ValueError for 5000
    history["history"]["interval_h"] = value
    with pytest.raises(InvalidParameterError, match=r"'history\.interval_h'") as info:
        load_spec(history)
    assert len(str(info.value)) < 200 and "bits" in str(info.value)
