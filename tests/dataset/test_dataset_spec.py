"""Dataset spec: parsing, validation before any work, sampling designs, seeds, splits."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from cmtool import InvalidParameterError
from cmtool.dataset import load_spec
from cmtool.dataset._spec import GROUPABLE

REPO = Path(__file__).resolve().parents[2]

BASE = {
    "dataset": {"seed": 11, "duration_s": 0.1, "fs_hz": 50_000, "samples_per_shard": 4},
    "parameters": {},
}


def spec_with(dataset=None, parameters=None, split=None, drop=()):
    raw = copy.deepcopy(BASE)
    raw["dataset"].update(dataset or {})
    raw["parameters"].update(parameters or {})
    for table, key in drop:
        del raw[table][key]
    if split is not None:
        raw["split"] = split
    return raw


# Validation: every bad spec fails in load_spec, naming the key ---------------------------

@pytest.mark.parametrize(("raw", "match"), [
    (spec_with(parameters={"lod_n": 300}), r"Unknown key 'parameters\.lod_n'"),
    (spec_with(dataset={"sead": 1}), r"Unknown key 'dataset\.sead'"),
    ({**spec_with(), "extra": {}}, r"Unknown key 'extra'"),
    (spec_with(parameters={"load_n": {"min": 1, "max": 2, "step": 1}}),
     r"Unknown key 'parameters\.load_n\.step'"),
    (spec_with(split={"train": 1.0, "tset": 0.0}), r"Unknown key 'split\.tset'"),
])
def test_unknown_key_is_named(raw, match):
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(raw)


@pytest.mark.parametrize(("parameters", "match"), [
    ({"load_n": []}, r"Empty range 'parameters\.load_n'"),
    ({"fault_type": []}, r"Empty range 'parameters\.fault_type'"),
    ({"bearing": []}, r"Empty range 'parameters\.bearing'"),
    ({"load_n": {"min": 200, "max": 200, "num": 3}}, r"Empty range 'parameters\.load_n'"),
    ({"inner_rpm": {"min": 1500, "max": 800, "num": 3}},
     r"Inverted range 'parameters\.inner_rpm'"),
])
def test_empty_and_inverted_ranges_are_rejected(parameters, match):
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(spec_with(parameters=parameters))


@pytest.mark.parametrize(("parameters", "match"), [
    ({"bearing": {"n_elements": 13, "element_diameter_m": 0.04, "pitch_diameter_m": 0.031}},
     r"parameters\.bearing.*element_diameter.*must be smaller than pitch_diameter"),
    ({"bearing": {"n_elements": 40, "element_diameter_m": 0.0054, "pitch_diameter_m": 0.031}},
     r"parameters\.bearing.*do not fit"),
    ({"fault_size_mm": 6.0}, r"Impossible defect geometry: 'parameters\.fault_size_mm'"),
    # Narrower than the roller (5.4 mm) but wider than the element pitch on the inner
    # raceway of 16 rollers (pi (31 - 5.4) / 16 = 5.03 mm).
    ({"fault_size_mm": {"min": 1.0, "max": 5.2, "num": 2},
      "bearing": {"n_elements": 16, "element_diameter_m": 0.0054, "pitch_diameter_m": 0.031,
                  "element_length_m": 0.006, "designation": "nu1004-16"}},
     r"'parameters\.fault_size_mm' reaches 5.2 mm, but on bearing 'nu1004-16'.*5.027 mm"),
    # A roller bearing without roller length has no contact stiffness: caught up front.
    ({"bearing": {"n_elements": 13, "element_diameter_m": 0.0054, "pitch_diameter_m": 0.031}},
     r"Sample 0 of the dataset spec cannot be simulated.*element_length"),
])
def test_impossible_geometry_is_rejected(parameters, match):
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(spec_with(parameters=parameters))


def test_healthy_only_spec_ignores_defect_width():
    spec = load_spec(spec_with(parameters={"fault_type": "none", "fault_size_mm": 6.0}))
    assert {s.fault_size_mm for s in spec.samples} == {0.0}


def test_fs_too_low_for_the_resonance_names_fs():
    with pytest.raises(InvalidParameterError, match=r"'dataset\.fs_hz' = 12000 Hz is too low"):
        load_spec(spec_with(dataset={"fs_hz": 12_000}, parameters={"resonance_hz": 6000}))


def test_fs_too_low_for_the_fault_harmonics_is_rejected_before_work():
    # 2 kHz is above 2.5 x the 500 Hz resonance, but cannot resolve 10 harmonics of the
    # outer-race line at 3000 rpm, which the model refuses: load_spec must find it.
    raw = spec_with(dataset={"fs_hz": 2_000},
                    parameters={"resonance_hz": 500, "inner_rpm": 3000,
                                "fault_type": "outer_race"})
    with pytest.raises(InvalidParameterError,
                       match=r"'dataset\.fs_hz' = 2000 Hz is too low: the model needs"):
        load_spec(raw)


@pytest.mark.parametrize(("dataset", "parameters", "match"), [
    ({"seed": -1}, {}, r"'dataset\.seed'"),
    # the progress bar and the log show the name on one line
    ({"name": "a\nb"}, {}, r"'dataset\.name' = 'a\\nb' holds the control character U\+000A"),
    # TOML integers are unbounded: one past float gave a bare OverflowError
    ({"fs_hz": 10**400}, {}, r"'dataset\.fs_hz'.*finite numbers"),
    ({}, {"load_n": [300, -10**400]}, r"'parameters\.load_n\[1\]'.*finite numbers"),
    ({}, {"load_n": {"min": 1, "max": 10**400, "num": 3}}, r"'parameters\.load_n\.max'"),
    ({"seed": 1.5}, {}, r"'dataset\.seed'"),
    ({"duration_s": 0}, {}, r"'dataset\.duration_s'"),
    ({"duration_s": 0.001}, {}, r"'dataset\.duration_s' x 'dataset\.fs_hz'"),
    ({"fs_hz": 5e6}, {}, r"'dataset\.fs_hz'.*numbers in \(0, 1e\+06\]"),
    ({"samples_per_shard": 0}, {}, r"'dataset\.samples_per_shard'"),
    ({"sampling": "sobol"}, {}, r"'dataset\.sampling'"),
    ({"sampling": "lhs"}, {}, r"'dataset\.count'.*required"),
    ({"count": 10}, {}, r"'dataset\.count' is only used with sampling = 'lhs'"),
    ({"sampling": "lhs", "count": 5}, {"load_n": {"min": 1, "max": 2, "num": 2}},
     r"'parameters\.load_n\.num' is only used with sampling = 'grid'"),
    ({}, {"load_n": {"min": 1, "max": 2}}, r"Range 'parameters\.load_n' needs 'num'"),
    ({"dtype": "int16"}, {}, r"'dataset\.dtype'"),
    ({"compression": "zstd"}, {}, r"'dataset\.compression'"),
    ({}, {"load_n": -5}, r"'parameters\.load_n'"),
    ({}, {"slip": 1.0}, r"'parameters\.slip'"),
    # the model's bound, named at the key (it failed later, at the per-sample check)
    ({}, {"slip": 0.7}, r"'parameters\.slip'.*numbers in \[0, 0\.5\]"),
    ({}, {"fault_type": ["none", "cage"]}, r"'parameters\.fault_type\[1\]'"),
    ({}, {"load_n": "heavy"}, r"'parameters\.load_n'"),
    ({}, {"bearing": "nu9999"}, r"'parameters\.bearing'.*Unknown bearing"),
    ({}, {"rotation": "co-rotation", "outer_rpm": -300}, r"'parameters\.outer_rpm'"),
    ({}, {"inner_rpm": 0, "outer_rpm": 0}, r"both 0"),
    ({}, {"inner_rpm": 1000, "outer_rpm": 1000, "fault_type": "outer_race"},
     r"Sample 0 .* relative speed of the races is zero"),
    ({}, {"inner_rpm": 1000, "outer_rpm": 999.9, "fault_type": "outer_race"},
     r"Sample 0 .* races turn too nearly together: over the 0\.1 s"),
    ({}, {"inner_rpm": 1e12}, r"Sample 0 .* race speeds reach 1.667e\+10 Hz"),
    ({"sampling": "lhs", "count": 10**6 + 1}, {}, r"'dataset\.count'.*integers in \[1, 1e\+06\]"),
    # the levels were built before the grid's size was checked: 7 TiB, a traceback
    ({}, {"inner_rpm": {"min": 500, "max": 1000, "num": 10**12}},
     r"'parameters\.inner_rpm\.num'.*integers in \[2, 1e\+06\]"),
    ({"duration_s": 1e9}, {}, r"'dataset\.duration_s' = 1e\+09 s.*needs .* GiB of memory"),
    ({}, {k: {"min": 1, "max": 2, "num": 30} for k in ("load_n", "inner_rpm", "outer_rpm",
                                                        "fault_size_mm", "snr_db")},
     r"grid of the dataset spec has up to .* samples"),
])
def test_bad_values_name_their_key(dataset, parameters, match):
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(spec_with(dataset=dataset, parameters=parameters))


def test_a_grid_or_history_just_over_the_limit_gives_its_exact_size():
    # '1e+06 samples, more than 1e+06' said nothing of how far over the limit it was
    levels = {"min": 1, "max": 2, "num": 1001}
    with pytest.raises(InvalidParameterError, match=r"has up to 1002001 samples, more than"):
        load_spec(spec_with(parameters={"load_n": levels, "inner_rpm": levels,
                                        "fault_type": "none"}))
    history = {"dataset": {"seed": 1, "duration_s": 0.05, "fs_hz": 25600},
               "parameters": {"inner_rpm": 1000, "outer_rpm": -600},
               "history": {"start": "2026-01-01", "count": 500001, "interval_h": 0.01,
                           "assets": [{"name": "a"}, {"name": "b"}]}}
    with pytest.raises(InvalidParameterError, match=r"is 1000002 recordings, more than"):
        load_spec(history)


def test_a_healthy_sample_below_one_element_pass_is_accepted():
    # the element-pass bound is for a defect that would never be struck: a healthy sample
    # is valid at any relative speed but zero, as simulate() takes it
    spec = load_spec(spec_with(parameters={"inner_rpm": 1000, "outer_rpm": 999.9,
                                           "fault_type": "none"}))
    assert spec.samples[0].fault_type == "none"


@pytest.mark.parametrize(("value", "ok"), [
    (None, True), (math.inf, True), (-math.inf, False), ([10.0, None], False),
    ({"min": 10.0, "max": math.inf}, False)])
def test_only_one_snr_db_may_be_infinite_or_null(value, ok):
    # null is a manifest's inf (no noise): read as inf for the one value of snr_db only;
    # a list or range of levels stays finite, and no other key takes null
    raw = spec_with(parameters={"snr_db": value}, dataset={"sampling": "lhs", "count": 2}
                    if isinstance(value, dict) else None)
    if ok:
        assert all(s.snr_db == math.inf for s in load_spec(raw).samples)
    else:
        with pytest.raises(InvalidParameterError, match=r"'parameters\.snr_db"):
            load_spec(raw)
    with pytest.raises(InvalidParameterError, match=r"'parameters\.load_n'.*numbers"):
        load_spec(spec_with(parameters={"load_n": None}))


def test_missing_seed_is_named():
    with pytest.raises(InvalidParameterError, match=r"'dataset\.seed'"):
        load_spec(spec_with(drop=[("dataset", "seed")]))


@pytest.mark.parametrize(("split", "match"), [
    ({"train": 0.5, "test": 0.4}, r"add up to 1"),
    # the total was printed with 6 digits: "must add up to 1, but add up to 1."
    ({"train": 0.5, "validation": 0.5, "test": 1e-7}, r"but add up to 1\.0000001\.$"),
    ({"train": 1.2, "test": -0.2}, r"'split\.train'"),
    ({"train": 1.0, "group_by": ["id"]}, r"'split\.group_by\[0\]'"),
    ({"train": 1.0, "group_by": []}, r"'split\.group_by'"),
])
def test_bad_split_is_rejected(split, match):
    with pytest.raises(InvalidParameterError, match=match):
        load_spec(spec_with(split=split))


def test_bad_toml_file_is_one_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[dataset\nseed = 1\n")
    with pytest.raises(InvalidParameterError, match="not valid TOML"):
        load_spec(path)
    with pytest.raises(InvalidParameterError, match="Cannot read dataset spec"):
        load_spec(tmp_path / "missing.toml")


# Designs ------------------------------------------------------------------------------

def test_grid_is_the_full_product_and_healthy_is_not_multiplied():
    raw = spec_with(parameters={
        "fault_type": ["none", "inner_race", "outer_race"],
        "fault_size_mm": [0.2, 0.5, 1.0],
        "load_n": {"min": 100, "max": 300, "num": 3},
        "inner_rpm": [600, 1200],
    }, dataset={"repeats": 2})
    spec = load_spec(raw)
    # healthy: 3 loads x 2 speeds; each fault: 3 sizes x 3 loads x 2 speeds; all x 2 repeats
    assert spec.n_samples == 2 * (6 + 2 * 18)
    healthy = [s for s in spec.samples if s.fault_type == "none"]
    assert {s.fault_size_mm for s in healthy} == {0.0}
    assert {s.load_n for s in spec.samples} == {100.0, 200.0, 300.0}
    assert [s.index for s in spec.samples] == list(range(spec.n_samples))
    assert spec.n_shards == math.ceil(spec.n_samples / 4)
    assert all(s.shard == s.index // 4 for s in spec.samples)


def test_rotation_sets_the_sign_of_the_outer_race():
    spec = load_spec(spec_with(parameters={
        "inner_rpm": [-1000, 1000], "outer_rpm": 600,
        "rotation": ["co-rotation", "counter-rotation", "stationary outer race"],
    }))
    by = {(s.inner_rpm, s.rotation): s.outer_rpm for s in spec.samples}
    assert by[(1000.0, "co-rotation")] == 600.0
    assert by[(-1000.0, "co-rotation")] == -600.0
    assert by[(1000.0, "counter-rotation")] == -600.0
    assert by[(-1000.0, "counter-rotation")] == 600.0
    assert by[(1000.0, "stationary outer race")] == 0.0
    # 2 inner speeds x 3 senses x 4 fault types
    assert spec.n_samples == 24


@pytest.mark.parametrize(("sampling", "parameters", "key"), [
    # outer_rpm at its default 0: neither sense asked for could be simulated
    ({}, {"rotation": ["co-rotation", "counter-rotation"]}, "outer_rpm"),
    ({}, {"rotation": "counter-rotation", "outer_rpm": [300, 0]}, "outer_rpm"),
    ({}, {"rotation": "co-rotation", "outer_rpm": {"min": 0, "max": 600, "num": 3}},
     "outer_rpm"),
    # inner_rpm 0: labelled "stationary inner race", a value rotation cannot ask for
    ({}, {"rotation": ["counter-rotation", "co-rotation"], "inner_rpm": [0, 1000],
          "outer_rpm": 300}, "inner_rpm"),
    ({"sampling": "lhs", "count": 4}, {"rotation": "co-rotation", "inner_rpm": [0, 1000],
                                       "outer_rpm": 300}, "inner_rpm"),
])
def test_rotation_with_a_speed_of_0_is_refused_naming_both_keys(sampling, parameters, key):
    with pytest.raises(InvalidParameterError,
                       match=rf"'parameters\.rotation'.*'parameters\.outer_rpm'.*"
                             rf"'parameters\.inner_rpm', but 'parameters\.{key}' has a level of 0"):
        load_spec(spec_with(dataset=sampling, parameters=parameters))


def test_rotation_without_a_sense_takes_any_speed():
    # "stationary outer race" sets outer_rpm to 0 itself; a continuous range is not refused
    spec = load_spec(spec_with(parameters={"rotation": "stationary outer race"}))
    assert {(s.outer_rpm, s.rotation) for s in spec.samples} == {(0.0, "stationary outer race")}
    spec = load_spec(spec_with(dataset={"sampling": "lhs", "count": 8}, parameters={
        "rotation": ["co-rotation", "counter-rotation"], "outer_rpm": {"min": 0, "max": 600}}))
    assert {s.rotation for s in spec.samples} == {"co-rotation", "counter-rotation"}


def test_latin_hypercube_puts_one_sample_in_each_stratum():
    n = 40
    spec = load_spec(spec_with(dataset={"sampling": "lhs", "count": n}, parameters={
        "load_n": {"min": 100, "max": 500}, "inner_rpm": {"min": 600, "max": 1800},
        "fault_type": ["inner_race", "outer_race"],
        "fault_size_mm": {"min": 0.2, "max": 1.0},
    }))
    assert spec.n_samples == n
    for key, lo, hi in (("load_n", 100, 500), ("inner_rpm", 600, 1800),
                        ("fault_size_mm", 0.2, 1.0)):
        values = np.array([getattr(s, key) for s in spec.samples])
        strata = np.floor((values - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n)), key
    faults = [s.fault_type for s in spec.samples]
    assert faults.count("inner_race") == faults.count("outer_race") == n // 2


def test_same_spec_same_design_other_seed_other_design():
    raw = spec_with(dataset={"sampling": "lhs", "count": 12},
                    parameters={"load_n": {"min": 100, "max": 500}})
    a, b = load_spec(raw), load_spec(copy.deepcopy(raw))
    assert a.samples == b.samples and a.digest == b.digest
    raw["dataset"]["seed"] = 12
    c = load_spec(raw)
    assert [s.load_n for s in c.samples] != [s.load_n for s in a.samples]
    assert c.digest != a.digest


def test_seeds_derive_from_master_seed_and_index_only():
    spec = load_spec(spec_with())
    for s in spec.samples:
        state = np.random.SeedSequence(11, spawn_key=(s.index,)).generate_state(1, np.uint64)
        assert s.seed == int(state[0]) >> 1
    assert len({s.seed for s in spec.samples}) == spec.n_samples
    # The shard size moves samples between shards but does not change a seed.
    other = load_spec(spec_with(dataset={"samples_per_shard": 1}))
    assert [s.seed for s in other.samples] == [s.seed for s in spec.samples]


def test_model_defaults_fill_unset_model_parameters():
    from cmtool.model import ModelParameters

    p = ModelParameters()
    s = load_spec(spec_with()).samples[0]
    assert (s.slip, s.resonance_hz, s.resonance_damping) == \
        (p.slip, p.transfer_frequency, p.transfer_damping)
    assert s.snr_db == (math.inf if p.snr_db is None else p.snr_db)


# Splits -------------------------------------------------------------------------------

def _grid_for_split(group_by=None, fractions=(0.6, 0.2, 0.2)):
    split = dict(zip(("train", "validation", "test"), fractions, strict=True))
    if group_by is not None:
        split["group_by"] = group_by
    return load_spec(spec_with(dataset={"repeats": 3}, split=split, parameters={
        "fault_type": ["inner_race", "outer_race"],
        "fault_size_mm": [0.2, 0.4, 0.6, 0.8, 1.0],
        "load_n": [100, 200, 300],
    }))


@pytest.mark.parametrize("group_by", [None, ["fault_size_mm"], ["fault_type", "load_n"]])
def test_split_never_separates_a_group(group_by):
    spec = _grid_for_split(group_by)
    columns = GROUPABLE if group_by is None else group_by
    seen = {}
    for s in spec.samples:
        key = tuple(getattr(s, c) for c in columns)
        assert seen.setdefault(key, s.split) == s.split
    assert {s.split for s in spec.samples} == {"train", "validation", "test"}


def test_split_follows_the_fractions():
    spec = _grid_for_split()  # 30 groups of 3 repeats
    counts = {k: sum(s.split == k for s in spec.samples) for k in ("train", "validation", "test")}
    assert counts == {"train": 54, "validation": 18, "test": 18}


def test_split_by_size_holds_out_whole_sizes():
    spec = _grid_for_split(["fault_size_mm"], fractions=(0.6, 0.2, 0.2))
    sizes = {k: {s.fault_size_mm for s in spec.samples if s.split == k}
             for k in ("train", "validation", "test")}
    assert [len(v) for v in sizes.values()] == [3, 1, 1]
    assert not (sizes["train"] & sizes["test"])


def test_no_split_leaves_the_column_empty():
    assert {s.split for s in load_spec(spec_with()).samples} == {""}


def test_example_spec_is_valid_and_small():
    spec = load_spec(REPO / "examples" / "dataset.toml")
    assert 24 <= spec.n_samples <= 60
    assert {s.fault_type for s in spec.samples} == {"none", "inner_race", "outer_race",
                                                   "rolling_element"}
    assert {s.rotation for s in spec.samples} == {"co-rotation", "counter-rotation",
                                                 "stationary outer race"}
    assert {s.split for s in spec.samples} == {"train", "validation", "test"}


def test_bearing_file_is_read_relative_to_the_spec(tmp_path):
    (tmp_path / "geo").mkdir()
    (tmp_path / "geo" / "mine.toml").write_text(
        "n_elements = 14\nelement_diameter_m = 0.005\npitch_diameter_m = 0.03\n"
        "element_length_m = 0.006\n")
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text('[dataset]\nseed = 1\nduration_s = 0.1\n'
                         '[parameters]\nbearing = ["geo/mine.toml", "nu1004"]\n'
                         'fault_type = "inner_race"\n')
    spec = load_spec(spec_path)
    assert set(spec.bearings) == {"mine", "nu1004"}
    assert spec.bearings["mine"].n_elements == 14
    assert {s.bearing for s in spec.samples} == {"mine", "nu1004"}


def test_docs_state_the_model_defaults_and_bounds_the_spec_uses():
    # docs/dataset.md said 6000 Hz (the model's default is 4000) and slip in [0, 1)
    from cmtool.model import ModelParameters
    text = (REPO / "docs" / "dataset.md").read_text()
    p = ModelParameters()
    assert f"| `resonance_hz` | model default ({p.transfer_frequency:g}) |" in text
    assert f"| `resonance_damping` | model default ({p.transfer_damping:g}) |" in text
    assert f"| `slip` | model default ({p.slip:g}) | [0, 0.5] |" in text
    with pytest.raises(InvalidParameterError):
        ModelParameters(slip=0.5000001)
    assert load_spec(spec_with(parameters={"slip": 0.5})).samples[0].slip == 0.5


def test_a_catalogue_designation_on_another_geometry_is_refused(tmp_path):
    # it was labelled "nu1004" though it has 10 rollers on 40 mm (the catalogue's: 13 on 31 mm)
    other = {"designation": "nu1004", "n_elements": 10, "element_diameter_m": 5e-3,
             "pitch_diameter_m": 40e-3, "element_length_m": 5e-3}
    with pytest.raises(InvalidParameterError,
                       match=r"'parameters\.bearing\[0\]' has the catalogue designation 'nu1004' "
                             r"but another geometry"):
        load_spec(spec_with(parameters={"bearing": [other], "fault_type": "none"}))
    (tmp_path / "nu1004.toml").write_text(  # a file stem is a label too
        "n_elements = 10\nelement_diameter_m = 0.005\npitch_diameter_m = 0.04\n")
    with pytest.raises(InvalidParameterError, match=r"catalogue designation 'nu1004'"):
        load_spec(spec_with(parameters={"bearing": "nu1004.toml"}), base_dir=tmp_path)
    # the catalogue's own geometry written out in full keeps its name; another name is free
    from cmtool.bearing import get_bearing
    same = get_bearing("nu1004").to_dict()
    assert load_spec(spec_with(parameters={"bearing": [same]})).samples[0].bearing == "nu1004"
    mine = {**other, "designation": "nu1004-mod"}
    assert load_spec(spec_with(parameters={"bearing": [mine]})).samples[0].bearing == "nu1004-mod"


@pytest.mark.parametrize("value", [10**400, -10**5000], ids=["400 digits", "5000 digits"])
def test_an_integer_past_float_is_named_by_its_size_not_its_digits(value):
    # the message printed all 401 digits, and 10**5000 raised Python's own ValueError
    # (the limit of digits an integer may be printed with) while it was made
    with pytest.raises(InvalidParameterError, match=r"'dataset\.fs_hz'") as info:
        load_spec(spec_with(dataset={"fs_hz": value}))
    assert len(str(info.value)) < 200 and "bits" in str(info.value)
