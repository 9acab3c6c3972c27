"""Bad input to the library's public calls ends in the package's own errors."""

from __future__ import annotations

import numpy as np
import pytest

from cmtool import InvalidParameterError, OperatingCondition, example_bearing
from cmtool.synth import impulse_signal


@pytest.mark.parametrize("duration", [1e308, np.finfo(float).max])
def test_impulse_signal_refuses_a_duration_of_infinitely_many_samples(duration):
    # round(duration * fs) was round(inf): an OverflowError escaped
    with pytest.raises(InvalidParameterError, match="'duration'"):
        impulse_signal(example_bearing(), OperatingCondition.from_rpm(1000), "outer_race",
                       fs=20000.0, duration=duration)


def test_catalogue_is_read_only():
    # a dict shared by every caller: one service thread could drop or replace a bearing
    from cmtool import CATALOGUE, get_bearing

    with pytest.raises(TypeError):
        CATALOGUE["skf-6205"] = example_bearing  # type: ignore[index]
    with pytest.raises(AttributeError):
        CATALOGUE.pop("skf-6205")  # type: ignore[attr-defined]
    assert list(CATALOGUE) == ["nu1004", "skf-6205", "skf-6203", "mfpt"]
    assert get_bearing("SKF-6205").n_elements == 9
