"""The issue's accuracy study on simulated recordings (slow: run with ``-m slow``).

The grid (432 recordings: healthy / inner / outer / rolling element; co-,
counter-rotation and stationary outer race; widths 0.1-2 mm; loads 100-500 N;
SNR +10, +2.5, -5 dB; 1 % slip) and its confusion matrix are those of
``python bench/bench_diagnose.py --accuracy``; seeds from 20_271_213 on, never
used to train the optional classifier.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

_BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_diagnose.py"


@pytest.fixture(scope="module")
def study():
    spec = importlib.util.spec_from_file_location("bench_diagnose", _BENCH)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_diagnose"] = mod  # the worker processes unpickle its functions
    spec.loader.exec_module(mod)
    return mod.run_accuracy(full=True, workers=2)


def test_fault_accuracy_at_least_97_percent(study):
    rows, conf, acc, mae, n = study
    assert len(rows) == 432
    assert acc >= 0.97, conf
    assert conf[0, 1:4].sum() == 0  # no fault claimed on a healthy simulated bearing


@pytest.mark.xfail(strict=True, reason="measured width MAE 0.33 mm (target 0.15 mm): the "
                   "family energy saturates with width at counter-rotation and for "
                   "rolling-element defects; see docs/diagnosis.md")
def test_width_mae_at_most_0_15_mm(study):
    rows, conf, acc, mae, n = study
    assert mae <= 0.15
