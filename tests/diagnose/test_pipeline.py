"""End-to-end diagnosis of simulated recordings, result API and bad input."""

from __future__ import annotations

import dataclasses
import json
import zlib
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, example_bearing
from cmtool.diagnose import DiagnosisConfig, DiagnosisResult, Verdict, diagnose
from cmtool.exceptions import InvalidParameterError, RecordingError

from .conftest import TEST_SEED

# a small, fast subset of the accuracy grid (bench/bench_diagnose.py --accuracy runs it all)
FAST_CASES = [
    ("healthy", "stationary", 0.5, 300.0, 10.0),
    ("healthy", "co", 0.5, 200.0, -5.0),
    ("inner_race", "stationary", 0.3, 300.0, 0.0),
    ("outer_race", "stationary", 0.2, 300.0, -5.0),
    ("rolling_element", "stationary", 0.5, 300.0, 10.0),
    ("inner_race", "counter", 1.0, 300.0, 10.0),
    ("outer_race", "co", 0.6, 200.0, 0.0),
    ("rolling_element", "counter", 0.1, 300.0, -5.0),
]


@pytest.mark.parametrize(("fault", "rotation", "width", "load", "snr"), FAST_CASES)
def test_simulated_fault_is_found(sim, fault, rotation, width, load, snr):
    # crc32, not hash(): str hashes change from one interpreter to the next
    rec = sim(fault, rotation, width, load, snr,
              TEST_SEED + zlib.crc32(f"{fault}/{rotation}".encode()) % 997)
    res = diagnose(rec)
    assert res.fault == fault, res.summary()
    if fault == "healthy":
        assert res.severity.level == "none"
        assert res.severity.defect_width_mm is None
    else:
        assert res.severity.method == "model"
        assert res.severity.defect_width_mm is not None
        assert res.confidence > 0.5


def test_healthy_load_zone_modulation_is_not_called_outer_race(sim):
    # stationary outer race: the varying-compliance line Z*f_cage equals BPFO
    rec = sim("healthy", "stationary", 0.5, 500.0, None, TEST_SEED + 1)
    res = diagnose(rec)
    ff = res.fault_frequencies
    assert ff.load_zone == pytest.approx(ff.bpfo)
    assert res.fault == Verdict.HEALTHY, res.summary()
    assert any("load-zone" in n or "healthy model" in n for n in res.notes)


def test_result_api(sim, tmp_path):
    res = diagnose(sim("outer_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 2))
    assert isinstance(res, DiagnosisResult)
    d = json.loads(json.dumps(res.to_dict()))  # JSON-safe
    for key in ("fault", "confidence", "severity", "fault_frequencies_hz", "evidence",
                "channel"):
        assert key in d
    assert set(d["severity"]) >= {"level", "defect_width_mm", "sr"}
    assert set(d["fault_frequencies_hz"]) >= {"ftf", "bpfo", "bpfi", "bsf"}
    assert d["fault"] == "outer_race"
    ev = res.evidence_for("outer_race")
    assert ev.n_detected >= 3
    assert "outer_race" in res.summary()
    ax = res.plot()
    ax.figure.savefig(tmp_path / "d.png")
    assert (tmp_path / "d.png").stat().st_size > 1000


def test_threads_give_the_same_answer(sim):
    recs = [sim(f, "stationary", 0.5, 300.0, 10.0, TEST_SEED + 3)
            for f in ("healthy", "inner_race", "outer_race", "rolling_element")]
    serial = [diagnose(r).to_dict() for r in recs]
    with ThreadPoolExecutor(4) as pool:
        parallel = [r.to_dict() for r in pool.map(diagnose, recs * 2)]
    assert parallel == serial * 2


def test_channel_order_does_not_matter(sim):
    rec = sim("inner_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 4)
    a = diagnose(rec)
    b = diagnose(rec.select("casing_y", "casing_x"))
    assert a.fault == b.fault and a.channel == b.channel


# --- bad input ---------------------------------------------------------------------------

def _noise_rec(n=20_000, fs=20_000.0, *, condition=True, data=None, unit="m/s^2"):
    rng = np.random.default_rng(0)
    data = rng.normal(size=(1, n)) if data is None else data
    return Recording(data=data, fs=fs, channels=[Channel(name="acc", unit=unit)],
                     bearing=example_bearing(),
                     condition=OperatingCondition.from_rpm(3000) if condition else None)


def test_missing_speeds_is_an_error():
    with pytest.raises(InvalidParameterError, match="race speeds are missing"):
        diagnose(_noise_rec(condition=False))


def test_missing_bearing_is_an_error():
    rec = dataclasses.replace(_noise_rec(), bearing=None)
    with pytest.raises(InvalidParameterError, match="no bearing geometry"):
        diagnose(rec)


def test_unknown_channel_is_an_error():
    with pytest.raises(RecordingError, match="No channel 'nope'"):
        diagnose(_noise_rec(), channel="nope")


def test_too_short_is_inconclusive_with_reason():
    res = diagnose(_noise_rec(n=2_000))  # 0.1 s: a few periods of the fault lines
    assert res.fault == Verdict.INCONCLUSIVE
    assert any("too short" in n for n in res.notes)


def test_fs_too_low_is_inconclusive_with_reason():
    res = diagnose(_noise_rec(n=20_000, fs=1_000.0))
    assert res.fault == Verdict.INCONCLUSIVE
    assert any("sample rate" in n for n in res.notes)


def test_constant_channel_is_inconclusive():
    res = diagnose(_noise_rec(data=np.full((1, 20_000), 0.3)))
    assert res.fault == Verdict.INCONCLUSIVE
    assert any("constant" in n for n in res.notes)


def test_clipped_channel_is_inconclusive(sim):
    rec = sim("outer_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 5).select("casing_x")
    x = rec.data[0]
    lim = 0.2 * np.max(np.abs(x))
    res = diagnose(rec.with_data(np.clip(rec.data, -lim, lim), "clipped"))
    assert res.fault == Verdict.INCONCLUSIVE
    assert any("clipped" in n for n in res.notes)


def test_a_clipped_channel_is_skipped_when_another_is_good(sim):
    rec = sim("outer_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 6)
    data = np.array(rec.data)
    lim = 0.2 * np.max(np.abs(data[1]))
    data[1] = np.clip(data[1], -lim, lim)
    res = diagnose(rec.with_data(data, "channel y clipped"))
    assert res.fault == "outer_race"
    assert res.channel == "casing_x"
    assert res.channels["casing_y"].startswith("skipped")


def test_bad_config_type():
    with pytest.raises(TypeError, match="DiagnosisConfig"):
        diagnose(_noise_rec(), config={"tolerance": 0.1})


def test_healthy_noise_is_not_a_fault():
    res = diagnose(_noise_rec(n=80_000))
    assert res.fault == Verdict.HEALTHY
    assert res.severity.level == "none"


def test_rules_only_configuration_still_decides(sim):
    cfg = DiagnosisConfig(severity="relative", prediction=False)
    res = diagnose(sim("inner_race", "stationary", 1.0, 300.0, 10.0, TEST_SEED + 7), config=cfg)
    assert res.fault == "inner_race"
    assert res.severity.defect_width_mm is None and res.severity.method == "relative"


def test_verdict_does_not_read_the_truth(sim):
    rec = sim("outer_race", "co", 0.3, 300.0, 0.0, TEST_SEED + 11)
    blind = dataclasses.replace(rec, truth={})
    a, b = diagnose(rec), diagnose(blind)
    assert a.fault == b.fault == "outer_race"
    assert a.confidence == b.confidence
    assert a.severity.defect_width_mm == b.severity.defect_width_mm


def test_long_file_skips_an_impossible_kurtogram_like_in_memory(sim, tmp_path):
    # a file longer than max_memory_samples is analysed block by block; a kurtogram
    # deeper than its segment allows must fall back to the full band there too
    from cmtool.io import write_recording

    rec = sim("inner_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 13)
    path = tmp_path / "long.h5"
    write_recording(rec, path)
    cfg = DiagnosisConfig(kurtogram_levels=10, kurtogram_seconds=0.01)
    for source, config in ((rec, cfg), (path, dataclasses.replace(cfg,
                                                                  max_memory_samples=1 << 14))):
        res = diagnose(source, config=config)
        assert res.band_hz is None
        assert any("kurtogram skipped" in n for n in res.notes), res.notes
