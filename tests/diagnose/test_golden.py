"""Golden masters: what ``cmtool diagnose --json`` shows for the samples and a few real records.

A change in any verdict, number or note fails here; when the change is meant,
regenerate the masters and read their diff before committing it::

    CMTOOL_REGENERATE_GOLDEN=1 python -m pytest tests/diagnose/test_golden.py

Numbers compare to a relative 1e-6 (FFT round-off differs between builds);
``cmtool_version`` is not compared.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from cmtool.diagnose import diagnose
from cmtool.io import read_recording

import real_data

GOLDEN = Path(__file__).parent / "golden"
SAMPLES = sorted(p.name for p in (Path(__file__).parents[2] / "sample_data").glob("*.h5"))
REAL = ["cwru_normal_097.mat", "cwru_12k_de_105.mat", "cwru_12k_de_130.mat",
        "cwru_12k_de_3005.mat", "hitsm_spectraquest_OR2_600.mat",
        "mfpt_InnerRaceFault_vload_2.mat"]
REGENERATE = os.environ.get("CMTOOL_REGENERATE_GOLDEN") == "1"


def _check(name: str, result: dict) -> None:
    result = {k: v for k, v in result.items() if k != "cmtool_version"}
    path = GOLDEN / (Path(name).stem + ".json")
    if REGENERATE:
        path.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    assert path.is_file(), f"no golden master {path.name}; regenerate (see this module)"
    _same(result, json.loads(path.read_text()), "")


def _same(got, want, where: str) -> None:
    if isinstance(want, dict):
        assert isinstance(got, dict) and set(got) == set(want), (where, set(got) ^ set(want))
        for k in want:
            _same(got[k], want[k], f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _same(g, w, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(got, bool):
        assert isinstance(got, int | float) and math.isclose(got, want, rel_tol=1e-6,
                                                              abs_tol=1e-9), (where, got, want)
    else:
        assert got == want, (where, got, want)


@pytest.mark.parametrize("name", SAMPLES)
def test_sample_recordings(sample_dir, name):
    _check(name, diagnose(read_recording(sample_dir / name)).to_dict())


@pytest.mark.parametrize("name", REAL)
def test_real_recordings(real_data_dir, real_file, name):
    real_file(name)
    rec = next(r for r in real_data.records(real_data_dir) if r.file == name)
    _check(name, diagnose(real_data.recording(rec, real_data_dir)).to_dict())
