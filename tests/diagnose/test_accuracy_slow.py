"""The issue's accuracy study on simulated recordings (slow: run with ``-m slow``).

The grid (432 recordings: healthy / inner / outer / rolling element; co-,
counter-rotation and stationary outer race; widths 0.136-1.935 mm, half-way between the
severity references; loads 100-500 N;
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
    # 94.9 % before the detection read its envelope spectra on 200 fault periods: in
    # co-rotation the fault lines are a few tens of Hz and their one-second windows held
    # mostly floor (see docs/diagnosis.md)
    rows, conf, acc, mae, n = study
    assert len(rows) == 432
    assert acc >= 0.97, conf


def test_no_fault_claimed_on_a_healthy_bearing(study):
    conf = study[1]
    assert conf[0, 1:4].sum() == 0


def test_width_mae_at_most_0_15_mm(study):
    # the width is read off the model's envelope autocorrelation (pulse duration and
    # amplitude); its constants were chosen on seeds from 3,000,000 on, not on this grid
    rows, conf, acc, mae, n = study
    assert n >= 380
    assert mae <= 0.15


def test_width_uncertainty_covers_the_error(study):
    rows = study[0]
    inside = [abs(w - case[2]) <= 2 * s for case, got, w, s in rows
              if case[0] != "healthy" and got == case[0] and w is not None]
    assert sum(inside) / len(inside) >= 0.85
