"""The real CWRU and MFPT records of ../shared/data/real (skipped when absent).

What is pinned: the right fault on every inner- and outer-race record except
CWRU 197 (see below), no fault on the healthy record, no wrong fault on the
ball records (hard cases: Smith & Randall 2015 found most CWRU ball records not
diagnosable).
"""

from __future__ import annotations

import functools

import pytest

from cmtool.diagnose import Verdict, diagnose
from cmtool.io import read_cwru_mat, read_mfpt_mat

LABELS = {"inner": "inner_race", "outer": "outer_race", "ball": "rolling_element",
          "healthy": "healthy"}


@functools.cache
def _result(path: str, fs: float, rpm: float):
    if "mfpt" in path:
        rec = read_mfpt_mat(path)
    else:
        rec = read_cwru_mat(path, fs=fs, rpm=rpm)
    return diagnose(rec, channel=None if "mfpt" in path else "DE")


def _entries(manifest, label):
    return [e for e in manifest.values() if e["fault_label"] == label]


def _diagnose_entry(real_data_dir, entry):
    return _result(str(real_data_dir / entry["file"]), float(entry["sampling_rate_hz"]),
                   float(entry["shaft_speed_rpm"]))


KNOWN_HARD = {
    # the 0.014" outer-race record: with the file's speed its envelope shows no BPFO family
    # (the manifest's own check finds BPFO at 13 dB, BPFI stronger); we say healthy
    "cwru_12k_de_197.mat",
}


@pytest.mark.parametrize("label", ["inner", "outer"])
def test_race_faults_are_found(real_data_dir, real_manifest, label):
    wrong = {}
    for entry in _entries(real_manifest, label):
        res = _diagnose_entry(real_data_dir, entry)
        if res.fault != LABELS[label] and entry["file"] not in KNOWN_HARD:
            wrong[entry["file"]] = str(res.fault)
        if entry["file"] not in KNOWN_HARD:
            assert res.severity.method == "relative"  # no mm on an unknown transfer path
    assert not wrong


@pytest.mark.xfail(strict=True, reason="CWRU 197 (outer race 0.014 in) is not diagnosed: "
                   "no BPFO family in its DE envelope spectrum with the file's speed")
def test_cwru_197(real_data_dir, real_manifest):
    res = _diagnose_entry(real_data_dir, real_manifest["cwru_12k_de_197.mat"])
    assert res.fault == "outer_race"


def test_healthy_record_claims_no_fault(real_data_dir, real_manifest):
    for entry in _entries(real_manifest, "healthy"):
        res = _diagnose_entry(real_data_dir, entry)
        assert not res.is_faulty, res.summary()


def test_ball_records_claim_no_wrong_fault(real_data_dir, real_manifest):
    for entry in _entries(real_manifest, "ball"):
        res = _diagnose_entry(real_data_dir, entry)
        assert res.fault in (Verdict.HEALTHY, Verdict.INCONCLUSIVE, Verdict.ROLLING_ELEMENT), \
            (entry["file"], res.summary())


@pytest.mark.xfail(strict=True, reason="the relative severity index (family strength) does "
                   "not rank the CWRU inner-race sizes 0.178 < 0.356 < 0.533 mm")
def test_severity_ranks_cwru_inner_sizes(real_data_dir, real_manifest):
    rows = sorted((e["fault_size_mm"], _diagnose_entry(real_data_dir, e).severity.index)
                  for e in _entries(real_manifest, "inner") if e.get("motor_load_hp") == 0)
    indices = [i for _, i in rows]
    assert indices == sorted(indices)
