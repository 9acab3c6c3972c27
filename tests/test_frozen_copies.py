"""Frozen objects stay frozen in their copies: numpy pickles an array without its write flag."""

from __future__ import annotations

import copy
import dataclasses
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
