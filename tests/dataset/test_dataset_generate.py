"""Dataset generation with the real model: determinism, files, labels, resume."""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
import shutil
import threading

import numpy as np
import pytest

from cmtool import InvalidParameterError, get_bearing
from cmtool.dataset import (
    LABEL_COLUMNS,
    generate_dataset,
    load_spec,
    read_labels,
    read_shard,
    verify_dataset,
)
from cmtool.dataset._simulate import model_inputs

from dataset_helpers import SMALL_SPEC, folder_digest


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small spec generated once in this process (serial engine)."""
    out = tmp_path_factory.mktemp("ref") / "out"
    calls = []
    result = generate_dataset(SMALL_SPEC, out, jobs=1, progress=lambda d, t: calls.append((d, t)))
    return out, result, calls


def test_serial_run_writes_shards_labels_and_manifest(reference):
    out, result, _ = reference
    assert result.engine == "serial"
    assert result.n_samples == 10 and result.n_shards == 5
    assert sorted(p.name for p in out.iterdir()) == [
        "labels.csv", "manifest.json", *[f"shard-{k:05d}.h5" for k in range(5)]]
    assert verify_dataset(out) == ()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] is True
    assert manifest["spec"] == json.loads(json.dumps(load_spec(manifest["spec"]).source))
    assert manifest["cmtool_version"]
    assert set(manifest["shards"]) == {f"shard-{k:05d}.h5" for k in range(5)}


def test_progress_reports_every_shard(reference):
    _, _, calls = reference
    assert calls[0] == (0, 10)
    assert [d for d, _ in calls] == [0, 2, 4, 6, 8, 10]


def test_two_workers_give_bit_identical_files(reference, tmp_path, caplog):
    out, _, _ = reference
    caplog.set_level("INFO", logger="cmtool")
    result = generate_dataset(SMALL_SPEC, tmp_path / "two", jobs=2)
    assert result.engine == "local" and result.n_workers == 2
    assert folder_digest(tmp_path / "two") == folder_digest(out)
    method = "fork" if threading.active_count() == 1 else "spawn"
    assert f"local pool of 2 worker(s), started by {method}" in caplog.text


def test_spawned_workers_give_the_same_files(reference, tmp_path, caplog):
    """With another thread running in the driver the pool spawns instead of forking."""
    out, _, _ = reference
    caplog.set_level("INFO", logger="cmtool")
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait, daemon=True)
    thread.start()
    try:
        generate_dataset(SMALL_SPEC, tmp_path / "spawned", jobs=2)
    finally:
        stop.set()
        thread.join()
    assert "started by spawn" in caplog.text
    assert folder_digest(tmp_path / "spawned") == folder_digest(out)


def test_shards_hold_signals_and_the_labels_table(reference):
    out, _, _ = reference
    labels = read_labels(out)
    assert [row["id"] for row in labels] == list(range(10))
    header = (out / "labels.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == LABEL_COLUMNS
    for k in range(5):
        shard = read_shard(out / f"shard-{k:05d}.h5")
        sig = shard.signals
        assert sig.dtype == np.float32
        assert sig.shape[0] == 2 and sig.shape[2] == 2500  # 0.05 s at 50 kHz
        assert np.all(np.isfinite(sig)) and np.all(sig.std(axis=-1) > 0)
        assert set(shard.units) == {"m/s^2"}
        rows = labels[2 * k:2 * k + 2]
        for col in LABEL_COLUMNS:
            assert list(shard.labels[col]) == [row[col] for row in rows], col
    assert {row["rotation"] for row in labels} == {"co-rotation", "counter-rotation",
                                                  "stationary outer race"}
    healthy = [row for row in labels if row["fault_type"] == "none"]
    assert healthy and all(row["fault_size_mm"] == 0.0 for row in healthy)


def test_signals_are_reproduced_from_the_label_seed(reference):
    """A sample is the model run with the labelled parameters and rng = seed, nothing else."""
    from cmtool.model import simulate

    out, _, _ = reference
    spec = load_spec(json.loads((out / "manifest.json").read_text())["spec"])
    for index in (3, 8):
        s = spec.samples[index]
        row = read_labels(out)[index]
        condition, defect, params = model_inputs(s, get_bearing(row["bearing"]))
        rec = simulate(get_bearing(row["bearing"]), condition, defect, duration=0.05,
                       fs=50_000.0, params=params, rng=np.random.default_rng(row["seed"]))
        stored = read_shard(out / row["shard"]).signals[index % 2]
        np.testing.assert_array_equal(stored, rec.to_recording().data.astype(np.float32))


def test_seeds_change_the_signals(reference):
    out, _, _ = reference
    shard = read_shard(out / "shard-00000.h5").signals
    assert not np.array_equal(shard[0], shard[1])


def copy_dataset(src, out):
    """Copy a finished dataset folder; return the copy and its manifest."""
    shutil.copytree(src, out)
    return out, json.loads((out / "manifest.json").read_text())


def test_resume_recomputes_only_missing_or_corrupt_shards(reference, tmp_path):
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    (out / "labels.csv").unlink()
    (out / "shard-00001.h5").unlink()  # never finished
    corrupt = bytearray((out / "shard-00003.h5").read_bytes())
    corrupt[len(corrupt) // 2] ^= 0xFF
    (out / "shard-00003.h5").write_bytes(bytes(corrupt))
    (out / ".shard-00004.h5.deadbeef.part").write_bytes(b"half a shard")
    kept_mtime = (out / "shard-00000.h5").stat().st_mtime_ns
    assert verify_dataset(out) != ()

    spec = load_spec(manifest["spec"])
    result = generate_dataset(spec, out, jobs=1, resume=True)
    assert result.computed_shards == ("shard-00001.h5", "shard-00003.h5")
    assert result.reused_shards == ("shard-00000.h5", "shard-00002.h5", "shard-00004.h5")
    assert result.computed_samples == 4
    assert (out / "shard-00000.h5").stat().st_mtime_ns == kept_mtime
    assert folder_digest(out) == folder_digest(src)
    assert verify_dataset(out) == ()


def test_resume_keeps_a_shard_finished_after_the_last_manifest_update(reference, tmp_path):
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    del manifest["shards"]["shard-00002.h5"]
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    result = generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)
    assert result.computed_shards == ()
    assert "shard-00002.h5" in result.reused_shards
    assert folder_digest(out) == folder_digest(src)


def _rewrite_shard(path, edit):
    """Change a shard in place with h5py (outside damage that keeps it a valid HDF5 file)."""
    import h5py
    with h5py.File(path, "r+") as f:
        edit(f)


@pytest.mark.parametrize("damage", ["first sample", "last sample NaN", "label", "truncated",
                                    "shape"])
def test_resume_checks_the_data_of_a_shard_missing_from_the_manifest(reference, tmp_path,
                                                                     damage):
    # such a shard was kept on its header and ids alone: one with a changed sample was then
    # recorded in the manifest, and passed verify_dataset
    import h5py
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    del manifest["shards"]["shard-00002.h5"]
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    path = out / "shard-00002.h5"
    if damage == "first sample":
        _rewrite_shard(path, lambda f: f["signals"].__setitem__((0, 0, 5), 1e6))
    elif damage == "last sample NaN":
        _rewrite_shard(path, lambda f: f["signals"].__setitem__((-1, 1, 7), np.nan))
    elif damage == "label":
        _rewrite_shard(path, lambda f: f["labels/load_n"].__setitem__(0, 1.0))
    elif damage == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) * 3 // 4])
    else:
        def reshape(f):
            x = f["signals"][:, :, :-1]
            attrs = dict(f["signals"].attrs)
            del f["signals"]
            f.create_dataset("signals", data=x)
            f["signals"].attrs.update(attrs)
        _rewrite_shard(path, reshape)
    with h5py.File(src / "shard-00002.h5") as f:
        assert f["signals"].shape[0] == 2  # the last sample is not the first
    result = generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)
    assert result.computed_shards == ("shard-00002.h5",)
    assert folder_digest(out) == folder_digest(src)
    assert verify_dataset(out) == ()


def test_resume_refuses_another_spec(reference, tmp_path, small_spec):
    out = tmp_path / "out"
    small_spec["dataset"]["count"] = 2
    small_spec["dataset"]["samples_per_shard"] = 1
    generate_dataset(small_spec, out, jobs=1)
    small_spec["dataset"]["seed"] += 1
    with pytest.raises(InvalidParameterError, match="made from another spec"):
        generate_dataset(small_spec, out, jobs=1, resume=True)
    with pytest.raises(InvalidParameterError, match="already holds a dataset; pass --resume"):
        generate_dataset(small_spec, out, jobs=1)


_GEOMETRY = ('designation = "my-brg"\nn_elements = {n}\nelement_diameter_m = 0.0054\n'
             'pitch_diameter_m = 0.031\nelement_length_m = 0.006\nelement_type = "roller"\n')


@pytest.mark.parametrize("history", [False, True], ids=["shards", "history"])
def test_resume_refuses_kept_files_of_a_bearing_file_changed_since(tmp_path, history):
    # the spec's digest is of its text: with 13 elements in the file, then 11, a resume kept
    # the shards of 13 and computed the missing ones with 11, one dataset of two bearings
    (tmp_path / "brg.toml").write_text(_GEOMETRY.format(n=13), encoding="utf-8")
    spec = {"dataset": {"seed": 3, "duration_s": 0.05, "samples_per_shard": 1},
            "parameters": {"bearing": "brg.toml", "inner_rpm": 1000}}
    if history:
        spec["parameters"]["outer_rpm"] = -600
        spec["history"] = {"start": "2026-01-01", "count": 3, "assets": [{"name": "m"}]}
    else:
        spec["dataset"].update(sampling="lhs", count=3)
        spec["parameters"]["fault_type"] = "outer_race"
    path = tmp_path / "spec.toml"
    path.write_text(json_to_toml(spec), encoding="utf-8")
    out = tmp_path / "out"
    generate_dataset(path, out, jobs=1)
    lost = sorted(p for p in out.rglob("*.h5"))[-1]
    lost.unlink()
    (tmp_path / "brg.toml").write_text(_GEOMETRY.format(n=11), encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=r"kept from the earlier run, is not what "
                                                    r"this spec simulates now"):
        generate_dataset(path, out, jobs=1, resume=True)
    assert not lost.exists()
    (tmp_path / "brg.toml").write_text(_GEOMETRY.format(n=13), encoding="utf-8")
    result = generate_dataset(path, out, jobs=1, resume=True)
    assert len(result.computed_shards) == 1 and verify_dataset(out) == ()


def json_to_toml(spec):
    """The spec's tables as TOML (values of str, int and float, and lists of tables)."""
    lines = []
    for table, values in spec.items():
        plain = {k: v for k, v in values.items() if not isinstance(v, list)}
        lines.append(f"[{table}]")
        lines.extend(f"{k} = {json.dumps(v)}" for k, v in plain.items())
        for k, v in values.items():
            if isinstance(v, list):
                for item in v:
                    lines.append(f"[[{table}.{k}]]")
                    lines.extend(f"{a} = {json.dumps(b)}" for a, b in item.items())
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(("content", "why"), [
    ("[" * 100000, "nested more than 100 levels deep"),
    ("[1, 2]", "it holds a JSON list, not an object"),
], ids=["too deeply nested", "no JSON object"])
def test_a_manifest_that_cannot_be_read_is_a_bad_manifest(reference, tmp_path, content, why):
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    (out / "manifest.json").write_text(content)
    with pytest.raises(InvalidParameterError, match="Cannot read the dataset manifest .*: ?"
                                                    + re.escape(why)):
        generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)
    assert verify_dataset(out) == (f"cannot read manifest.json: {why}",)


def _set(path, value):
    """Return a change of a manifest: ``path`` (keys) set to ``value``, or deleted (None)."""
    def change(manifest):
        *parents, last = path
        for key in parents:
            manifest = manifest[key]
        if value is None:
            del manifest[last]
        else:
            manifest[last] = value
    return change


SHARD = ("shards", "shard-00000.h5")
BAD_MANIFESTS = {  # a damaged field -> the start of its message
    "shards a number": (_set(("shards",), 5), "field shards is the JSON number 5, not an object"),
    "shards a list": (_set(("shards",), []), "field shards is a JSON list, not an object"),
    "shard entry a number": (_set(SHARD, 3), 'field shards["shard-00000.h5"] is the JSON '
                                             "number 3, not an object"),
    "shard entry text": (_set(SHARD, "x"), 'field shards["shard-00000.h5"] is the JSON '
                                           "string 'x', not an object"),
    "checksum a number": (_set((*SHARD, "sha256"), 5),
                          'field shards["shard-00000.h5"].sha256 is the JSON number 5, not a '
                          "SHA-256 in hex"),
    "checksum missing": (_set((*SHARD, "sha256"), None),
                         'field shards["shard-00000.h5"].sha256 is missing'),
    "sample count as text": (_set((*SHARD, "n_samples"), "2"),
                             'field shards["shard-00000.h5"].n_samples is the JSON string '
                             "'2', not an integer in [1, 1000000]"),
    "seed as text": (_set(("seed",), "424242"),
                     "field seed is the JSON string '424242', not an integer >= 0"),
    "shard count as text": (_set(("n_shards",), "five"),
                            "field n_shards is the JSON string 'five', not an integer in "
                            "[1, 10]"),
    "a huge shard count": (_set(("n_shards",), 1e300),  # was a loop of 1e300 shards
                           "field n_shards is the JSON number 1e+300, not an integer"),
    "complete as text": (_set(("complete",), "yes"),
                         "field complete is the JSON string 'yes', not true or false"),
    "labels a number": (_set(("labels",), 7), "field labels is the JSON number 7, not an object"),
    "labels outside the folder": (_set(("labels", "file"), "../labels.csv"),
                                  "field labels.file is the JSON string '../labels.csv', not a "
                                  "relative path inside the dataset folder"),
    "history a list": (_set(("history",), ["m1"]),
                       "field history is a JSON list, not an object"),
    "version missing": (_set(("cmtool_version",), None), "field cmtool_version is missing"),
    "spec digest a list": (_set(("spec_sha256",), []),
                           "field spec_sha256 is a JSON list, not a string"),
}


@pytest.mark.parametrize(("change", "why"), BAD_MANIFESTS.values(), ids=BAD_MANIFESTS)
def test_a_malformed_manifest_names_its_file_and_field(reference, tmp_path, change, why):
    # each was a TypeError, KeyError or ValueError from deep inside resume and verify_dataset
    # (or a hang), or (shards = []) a dataset that verified clean with no shard recorded
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    spec = load_spec(manifest["spec"])
    change(manifest)
    (out / "manifest.json").write_text(json.dumps(manifest))
    before = folder_digest(out)
    problems = verify_dataset(out)
    assert len(problems) == 1 and problems[0].startswith(f"cannot read manifest.json: {why}")
    with pytest.raises(InvalidParameterError) as info:
        generate_dataset(spec, out, jobs=1, resume=True)
    message = str(info.value)
    assert message.startswith(f"Cannot read the dataset manifest {str(out / 'manifest.json')!r}: "
                              f"{why}") and "\n" not in message
    assert folder_digest(out) == before  # nothing touched


def test_a_manifest_that_is_a_fifo_is_refused_without_blocking(reference, tmp_path):
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    (out / "manifest.json").unlink()
    os.mkfifo(out / "manifest.json")
    assert verify_dataset(out) == ("cannot read manifest.json: it is not a regular file",)
    with pytest.raises(InvalidParameterError, match="manifest.json': it is not a regular file"):
        generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)


def test_verify_reports_a_shard_that_is_not_a_file(reference, tmp_path):
    src, _, _ = reference
    out, _ = copy_dataset(src, tmp_path / "out")
    (out / "shard-00001.h5").unlink()
    (out / "shard-00001.h5").mkdir()  # was IsADirectoryError; a FIFO blocked the check
    (out / "labels.csv").unlink()
    os.mkfifo(out / "labels.csv")
    assert verify_dataset(out) == ("shard-00001.h5 is not a regular file",
                                   "labels.csv is not a regular file")


def test_refuses_a_folder_that_holds_something_else(tmp_path, small_spec):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(InvalidParameterError, match="not empty and holds no dataset manifest"):
        generate_dataset(small_spec, tmp_path, jobs=1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_bad_spec_fails_before_anything_is_written(tmp_path, small_spec):
    small_spec["parameters"]["load_n"] = {"min": 400, "max": 100}
    out = tmp_path / "out"
    with pytest.raises(InvalidParameterError, match=r"Inverted range 'parameters\.load_n'"):
        generate_dataset(small_spec, out, jobs=1)
    assert not out.exists()


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"jobs": 0}, "'jobs'"),
    ({"scheduler": "no-port-here"}, "'scheduler'"),
])
def test_bad_engine_options(tmp_path, small_spec, kwargs, match):
    with pytest.raises(InvalidParameterError, match=match):
        generate_dataset(small_spec, tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("progress", [5, "bar"])
def test_a_progress_that_is_not_callable_is_refused_before_anything_is_written(
        tmp_path, small_spec, progress):
    # it was called first after the folder and its manifest were made: 'int' object is not
    # callable
    with pytest.raises(TypeError, match=r"progress must be a callable progress\(done, "
                       r"total\) or None, got (int|str)"):
        generate_dataset(small_spec, tmp_path / "out", jobs=1, progress=progress)
    assert not (tmp_path / "out").exists()


def test_unreachable_scheduler_is_one_error(tmp_path, small_spec):
    import socket

    with socket.socket() as s:  # a port that nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InvalidParameterError, match="Cannot reach the Dask scheduler"):
        generate_dataset(small_spec, tmp_path / "out", scheduler=f"tcp://127.0.0.1:{port}")
    assert not (tmp_path / "out").exists()


def test_noise_free_float64_uncompressed(tmp_path, small_spec):
    small_spec["dataset"].update(count=2, samples_per_shard=2, dtype="float64",
                                 compression="none")
    small_spec["parameters"]["snr_db"] = math.inf
    out = tmp_path / "out"
    generate_dataset(small_spec, out, jobs=1)
    shard = read_shard(out / "shard-00000.h5")
    assert shard.signals.dtype == np.float64
    assert all(row["snr_db"] == math.inf for row in read_labels(out))
    assert os.path.getsize(out / "shard-00000.h5") > 2 * 2 * 2500 * 8


def _strict_loads(text):
    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")
    return json.loads(text, parse_constant=refuse)


def test_a_spec_of_one_huge_shard_verifies(tmp_path, small_spec):
    # its manifest was refused: the manifest bounded samples_per_shard, the spec did not
    small_spec["dataset"].update(count=1, samples_per_shard=20_000_000)
    out = tmp_path / "out"
    generate_dataset(small_spec, out, jobs=1)
    assert verify_dataset(out) == ()


def test_manifest_of_a_noise_free_spec_is_strict_json(tmp_path, small_spec):
    small_spec["dataset"].update(count=2, samples_per_shard=2)
    small_spec["parameters"]["snr_db"] = math.inf
    out = tmp_path / "out"
    generate_dataset(small_spec, out, jobs=1)
    manifest = _strict_loads((out / "manifest.json").read_text())
    assert manifest["spec"]["parameters"]["snr_db"] is None  # null: no noise
    again = load_spec(manifest["spec"])
    assert again.digest == manifest["spec_sha256"] == load_spec(small_spec).digest
    assert again.samples == load_spec(small_spec).samples
    result = generate_dataset(small_spec, out, jobs=1, resume=True)
    assert result.computed_shards == ()
    assert verify_dataset(out) == ()


def test_a_noise_free_dataset_made_before_the_strict_manifest_resumes(tmp_path, small_spec):
    # the digest hashed Python's JSON then (snr_db = inf as Infinity): such a dataset
    # refused --resume once the digest hashed the strict JSON (inf as null)
    import h5py

    small_spec["dataset"].update(count=4, samples_per_shard=2)
    small_spec["parameters"]["snr_db"] = math.inf
    spec = load_spec(small_spec)
    legacy = hashlib.sha256(json.dumps(spec.source, sort_keys=True, separators=(",", ":"))
                            .encode()).hexdigest()
    assert spec.digests == (spec.digest, legacy) and legacy != spec.digest
    out = tmp_path / "out"
    generate_dataset(small_spec, out, jobs=1)
    manifest = json.loads((out / "manifest.json").read_text())
    manifest.update(spec=spec.source, spec_sha256=legacy, complete=False)  # as written then
    del manifest["shards"]["shard-00001.h5"]  # finished after the last manifest update
    (out / "manifest.json").write_text(json.dumps(manifest))
    with h5py.File(out / "shard-00001.h5", "a") as f:
        f.attrs["spec_sha256"] = legacy
    result = generate_dataset(small_spec, out, jobs=1, resume=True)
    assert result.computed_shards == ()
    assert result.reused_shards == ("shard-00000.h5", "shard-00001.h5")
    assert json.loads((out / "manifest.json").read_text())["spec_sha256"] == spec.digest
    assert verify_dataset(out) == ()


def test_a_spec_of_finite_values_has_one_digest_unchanged(small_spec):
    # the strict JSON of finite values is Python's JSON: the digest did not change
    spec = load_spec(small_spec)
    old = hashlib.sha256(json.dumps(spec.source, sort_keys=True, separators=(",", ":"))
                         .encode()).hexdigest()
    assert spec.digests == (spec.digest,) and spec.digest == old


def test_feature_export_matches_the_diagnosis_of_each_sample(tmp_path, small_spec):
    from cmtool.dataset._simulate import simulate_sample
    from cmtool.diagnose import diagnose, diagnosis_features

    # One second: long enough for the diagnosis to resolve the fault lines.
    small_spec["dataset"].update(count=2, samples_per_shard=2, duration_s=1.0, features=True)
    small_spec["parameters"].update(fault_type="outer_race", rotation="stationary outer race")
    out = tmp_path / "out"
    result = generate_dataset(small_spec, out, jobs=1)
    assert verify_dataset(out) == ()
    spec = load_spec(small_spec)
    table = (out / "features.csv").read_text().splitlines()
    names = table[0].split(",")[1:]
    assert table[0].startswith("id,") and len(table) == 3
    assert result.manifest["features"]["names"] == names
    feats = read_shard(out / "shard-00000.h5", signals=False).features
    assert list(feats) == names
    for j, s in enumerate(spec.samples):
        rec = simulate_sample(s, spec.bearings[s.bearing], duration=spec.duration, fs=spec.fs)
        expected = diagnosis_features(diagnose(rec))
        assert np.count_nonzero(expected) > 0  # a diagnosis that found something
        got = np.array([feats[n][j] for n in names])
        np.testing.assert_array_equal(got, expected)
        row = table[1 + j].split(",")
        assert int(row[0]) == s.index
        np.testing.assert_array_equal(np.array(row[1:], dtype=float), expected)


def test_resume_takes_a_kept_shard_counts_from_the_spec(reference, tmp_path):
    # they came from the manifest, which is checked for types, not against the spec
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    recorded = copy.deepcopy(manifest["shards"])
    manifest["complete"] = False
    manifest["shards"]["shard-00001.h5"].update(n_samples=9, first_id=5, bytes=1)
    (out / "manifest.json").write_text(json.dumps(manifest))
    result = generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)
    assert result.computed_shards == () and result.manifest["shards"] == recorded


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_resume_refuses_a_shard_that_is_not_a_file(reference, tmp_path, kind):
    # a folder was IsADirectoryError; a FIFO blocked the checksum for ever
    src, _, _ = reference
    out, manifest = copy_dataset(src, tmp_path / "out")
    (out / "shard-00003.h5").unlink()
    if kind == "folder":
        (out / "shard-00003.h5").mkdir()
        (out / "shard-00003.h5" / "mine.txt").write_text("keep")
    else:
        os.mkfifo(out / "shard-00003.h5")
    with pytest.raises(InvalidParameterError, match=r"shard-00003\.h5' is not a regular file"):
        generate_dataset(load_spec(manifest["spec"]), out, jobs=1, resume=True)
    if kind == "folder":
        assert (out / "shard-00003.h5" / "mine.txt").read_text() == "keep"


def test_verify_lists_files_that_do_not_belong(reference, tmp_path):
    # only .part files were reported: a file dropped beside the shards passed unseen
    src, _, _ = reference
    out, _ = copy_dataset(src, tmp_path / "out")
    shutil.copyfile(out / "shard-00000.h5", out / "shard-00000 (copy).h5")
    (out / ".shard-00001.h5.1234.abcd.part").write_bytes(b"half")
    assert verify_dataset(out) == (
        "temporary file .shard-00001.h5.1234.abcd.part left behind",
        "shard-00000 (copy).h5 does not belong to the dataset (not in its manifest)",
    )


def test_a_huge_jobs_count_starts_at_most_twice_the_cpus(reference, tmp_path, monkeypatch):
    # jobs=100000 started a process per shard, however few CPUs shared them
    out, _, _ = reference
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    # the CPUs this process may run on, which the pool counts where the platform says
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(1)), raising=False)
    result = generate_dataset(SMALL_SPEC, tmp_path / "many", jobs=100_000)
    assert result.engine == "local" and result.n_workers == 2
    assert folder_digest(tmp_path / "many") == folder_digest(out)
