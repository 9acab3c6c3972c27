"""The diagnosis as a library: its input checks, result objects and helpers, as documented."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cmtool.diagnose import diagnose
from cmtool.diagnose._inputs import channel_scale
from cmtool.exceptions import InvalidParameterError


@pytest.mark.parametrize(("at_edge", "skipped"), [(6, False), (7, False), (8, True)])
def test_a_channel_is_clipped_beyond_the_documented_count_on_its_extremes(at_edge, skipped):
    # docs/diagnosis.md, stage 3: more than max(4, 1e-4 n) + 2 samples on the extremes
    n = 51_200  # max(4, 5.12) + 2 = 7.12
    x = np.random.default_rng(0).uniform(-0.9, 0.9, n)
    x[:at_edge // 2] = 1.0
    x[at_edge // 2:at_edge] = -1.0
    problem = channel_scale(x, n, 1.0).problem
    assert (problem is not None and problem.startswith("clipped")) == skipped, problem


def test_the_summary_of_an_inconclusive_result_does_not_say_no_defect():
    from .conftest import recording

    short = recording("outer_race", duration=0.05)  # too few periods: inconclusive
    res = diagnose(short)
    assert res.fault == "inconclusive"
    assert "no defect" not in res.summary()
    assert "Severity: none (no fault decided;" in res.summary()
    assert "Severity: none (no defect;" in diagnose(recording("healthy")).summary()


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf, True, "2"])
def test_a_bad_prediction_duration_is_an_error_not_a_missing_prediction(duration):
    from .conftest import recording

    res = diagnose(recording("outer_race"))
    assert res.is_faulty
    with pytest.raises(InvalidParameterError, match="'duration'"):
        res.prediction(duration=duration)
