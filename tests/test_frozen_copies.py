"""Frozen objects stay frozen in their copies: numpy pickles an array without its write flag."""

from __future__ import annotations

import copy
import dataclasses
import math
import pickle
from collections.abc import Mapping

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, SpeedProfile, get_bearing
from cmtool._frozen import FrozenMapping, ReadOnlyArrays
from cmtool.dsp import band_envelope, envelope_spectrum, fast_kurtogram
from cmtool.model import LocalizedDefect, simulate, static_load_distribution


def _arrays(obj):
    for name in getattr(type(obj), "__dataclass_fields__", {}):
        value = getattr(obj, name)
        if isinstance(value, np.ndarray):
            yield name, value


def _objects():
    rng = np.random.default_rng(5)
    x = rng.standard_normal(4096)
    cond = OperatingCondition.from_rpm(1200, -600, radial_load=300)
    sim = simulate(get_bearing("nu1004"), cond, LocalizedDefect(location="outer_race",
                                                                 width=0.5e-3),
                   duration=0.02, fs=20_000.0, rng=1)
    return {
        "Recording": Recording(data=x[None], fs=1e4, channels=[Channel(name="a", unit="g")],
                               truth={"trace": np.arange(3.0)}),
        "SpeedProfile": SpeedProfile.from_rpm([0.0, 10.0], [600.0, 1200.0]),
        "Spectrum": envelope_spectrum(x, 1e4),
        "Kurtogram": fast_kurtogram(x, 1e4, nlevel=3),
        "BandEnvelope": band_envelope(x, 1e4, (1000.0, 3000.0)),
        "SimulationResult": sim,
        "StaticSolution": static_load_distribution(get_bearing("nu1004"), cond),
    }


@pytest.mark.parametrize("copier", ["pickle", "deepcopy"])
def test_the_arrays_of_a_copy_are_read_only(copier):
    objects = _objects()
    for kind, obj in objects.items():
        out = pickle.loads(pickle.dumps(obj)) if copier == "pickle" else copy.deepcopy(obj)
        arrays = dict(_arrays(out))
        assert arrays, kind
        for name, value in arrays.items():
            np.testing.assert_array_equal(value, getattr(obj, name))
            assert not value.flags.writeable, (kind, name)
            assert value is not getattr(obj, name), (kind, name)
    rec = pickle.loads(pickle.dumps(objects["Recording"]))
    # a Recording keeps an array of its truth as the file gives it back, a list
    assert rec.truth["trace"] == [0.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="read-only"):
        rec.data[0, 0] = np.nan


@dataclasses.dataclass(frozen=True, eq=False)
class _Holder(ReadOnlyArrays):
    values: Mapping[str, np.ndarray]


def test_an_array_in_a_mapping_field_of_a_copy_is_read_only():
    # what the truth of a Recording held before it kept its arrays as lists
    trace = np.arange(3.0)
    trace.setflags(write=False)
    out = pickle.loads(pickle.dumps(_Holder(values=FrozenMapping({"trace": trace}))))
    assert not out.values["trace"].flags.writeable and out.values["trace"] is not trace


def test_a_shallow_copy_is_the_object_itself():
    # nothing of a frozen object can change: copy.copy need not rebuild it (nor touch the
    # arrays the original shares with its caller)
    truth = {"trace": np.arange(3.0)}
    rec = Recording(data=np.zeros((1, 8)), fs=8.0, channels=[Channel(name="a", unit="g")],
                    truth=truth)
    assert copy.copy(rec) is rec and truth["trace"].flags.writeable


def test_a_diagnosis_hands_out_read_only_spectra(sample_dir):
    from cmtool.diagnose import diagnose
    from cmtool.io import read_recording

    result = diagnose(read_recording(sample_dir / "outer_race_stationary_outer.h5"))
    prediction = result.prediction(duration=0.5)
    pairs = [(result.spectrum, ("ratio", "floor")), (prediction, ("freqs", "ratio"))]
    for obj, names in pairs:
        for out in (obj, pickle.loads(pickle.dumps(obj)), copy.deepcopy(obj)):
            for name in names:
                value = getattr(out, name)
                np.testing.assert_array_equal(value, getattr(obj, name))
                with pytest.raises(ValueError, match="read-only"):
                    value[0] = 1.0
    again = pickle.loads(pickle.dumps(result))
    assert not again.spectrum.ratio.flags.writeable
    assert again.to_dict(include_spectrum=True) == result.to_dict(include_spectrum=True)


def test_a_diagnosis_is_equal_to_its_copies_and_frozen_all_through(sample_dir):
    from cmtool.diagnose import diagnose
    from cmtool.io import read_recording

    # at varying speed metadata["speed_range_hz"] was a dict of lists: the result changed
    result = diagnose(read_recording(sample_dir / "outer_race_stationary_outer.h5"),
                      speed=SpeedProfile.from_rpm([0, 2], [1490, 1510], [0, 0]))
    ranges = result.metadata["speed_range_hz"]
    with pytest.raises(TypeError, match="does not support item assignment"):
        ranges["inner_race"][0] = -999.0
    with pytest.raises(TypeError, match="does not support item assignment"):
        ranges["outer_race"] = [0.0, 0.0]
    # written as before: a mapping of lists of full-precision speeds
    d = result.to_dict()
    assert list(d["metadata"]["speed_range_hz"]) == ["inner_race", "outer_race"]
    assert d["metadata"]["speed_range_hz"]["outer_race"] == [0.0, 0.0]
    assert isinstance(d["metadata"]["speed_range_hz"]["inner_race"], list)
    # a frozen result is a value: a copy equals it, also where a line was not tested (NaN)
    assert any(math.isnan(m.snr_db) for ev in result.evidence for m in ev.harmonics)
    for out in (pickle.loads(pickle.dumps(result)), copy.deepcopy(result)):
        assert out == result and out is not result
        assert [e == o for e, o in zip(result.evidence, out.evidence, strict=True)] == [True] * 3
        assert {hash(e) for e in result.evidence} == {hash(e) for e in out.evidence}
        assert out.severity == result.severity and hash(out.severity) == hash(result.severity)
    other = diagnose(read_recording(sample_dir / "outer_race_stationary_outer.h5"))
    assert other != result  # other speeds, other evidence
    with pytest.raises(TypeError, match="unhashable"):
        hash(result)  # it holds arrays


def test_frozen_values_compare_with_nan_equal_to_nan():
    from cmtool._frozen import same_value, value_hash
    from cmtool.diagnose import LineMatch

    nan = float("nan")
    line = LineMatch(label="1x", expected_hz=10.0, found_hz=10.0, snr_db=nan, p_value=nan)
    twin = pickle.loads(pickle.dumps(line))
    assert line == twin and hash(line) == hash(twin) and len({line, twin}) == 1
    assert line != dataclasses.replace(line, p_value=0.5)
    assert FrozenMapping({"a": nan}) == {"a": float("nan")} and FrozenMapping({"a": 1.0}) != {}
    assert hash(FrozenMapping({"a": nan})) == hash(FrozenMapping({"a": float("nan")}))
    assert same_value(np.array([1.0, nan]), np.array([1.0, nan]))
    assert not same_value(np.array([1.0, nan]), np.array([1.0, 2.0]))
    assert not same_value(np.zeros(2), np.zeros(3)) and not same_value(np.zeros(2), [0.0, 0.0])
    with pytest.raises(TypeError, match="unhashable"):
        value_hash({"a": np.zeros(2)})


def test_an_inconclusive_diagnosis_keeps_the_documented_indicator_keys():
    from cmtool.diagnose import diagnose

    rec = Recording(data=np.zeros((1, 51200)), fs=25600.0,
                    channels=[Channel(name="a", unit="m/s^2")], bearing=get_bearing("nu1004"),
                    condition=OperatingCondition.from_rpm(1000, -625))
    result = diagnose(rec)
    assert str(result.fault) == "inconclusive"
    assert list(result.indicators) == ["rms", "peak", "crest_factor", "kurtosis", "sr"]
    assert all(math.isnan(v) for v in result.indicators.values())
    assert result.to_dict()["indicators"] == dict.fromkeys(
        ["rms", "peak", "crest_factor", "kurtosis", "sr"])
