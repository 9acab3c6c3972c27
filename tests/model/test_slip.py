"""The slip grid drawn block by block."""

import numpy as np
import pytest

from cmtool.model import ModelParameters
from cmtool.model._slip import SlipProcess, slip_process


def test_blocks_give_the_whole_grid():
    params = ModelParameters(slip=0.02)
    h, eps, s = slip_process(0.05, params, np.random.default_rng(3))
    process = SlipProcess(params, np.random.default_rng(3))
    first = process.window(0, 20)
    later = process.window(10, eps.size)
    assert process.h == h
    np.testing.assert_array_equal(first[0], eps[:20])
    np.testing.assert_array_equal(later[0], eps[10:])
    np.testing.assert_array_equal(later[1], s[10:])


def test_a_window_before_the_dropped_points_names_the_index():
    # the message printed '{first}' literally
    process = SlipProcess(ModelParameters(), np.random.default_rng(0))
    process.window(5, 10)
    with pytest.raises(ValueError, match=r"before index 5 was dropped \(asked from 3\)"):
        process.window(3, 8)
