"""plot_order_map on maps built by hand that hold nothing to draw, or what no axis draws."""

from __future__ import annotations

import io

import numpy as np
import pytest

from cmtool.diagnose import OrderMap
from cmtool.exceptions import InvalidParameterError
from cmtool.plotting import plot_order_map


def _map(times, orders, db=None):
    times, orders = np.asarray(times, dtype=float), np.asarray(orders, dtype=float)
    db = np.zeros((times.size, orders.size)) if db is None else db
    return OrderMap(times, orders, db, "outer_race", "BPFO", (1e3, 2e3))


@pytest.mark.parametrize("times, orders, why", [
    pytest.param([], [1.0, 2.0], "no window", id="no-window"),  # IndexError (percentile)
    pytest.param([0.0, 1.0], [], "no order", id="no-order"),
    pytest.param([0.0, 1e308], [1.0, 2.0], "times", id="huge-time"),  # savefig: ValueError
    pytest.param([0.0, 1.0], [1.0, np.nan], "orders", id="nan-order"),
])
def test_an_order_map_that_cannot_be_drawn_is_refused_before_drawing(times, orders, why):
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match=why):
        plot_order_map(_map(times, orders), ax)
    assert not ax.collections


@pytest.mark.filterwarnings("error")
def test_an_order_map_of_one_window_is_drawn():
    from matplotlib.figure import Figure

    ax = plot_order_map(_map([0.5], [1.0, 2.0], np.array([[3.0, 4.0]])), Figure().subplots())
    ax.figure.savefig(io.BytesIO(), format="png")
    assert len(ax.collections) == 1
