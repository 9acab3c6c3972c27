"""The trend plots of recordings whose files say odd things (dates, names)."""

from __future__ import annotations

import dataclasses
from datetime import UTC, datetime, timedelta

import pytest

from cmtool.monitor import TrendConfig, assess_trends, build_report
from cmtool.plotting import render_png

from .conftest import BASELINE

_YEAR_1 = datetime(1, 1, 1, tzinfo=UTC)  # .NET's DateTime.MinValue: an unset clock
_YEAR_9999 = datetime(9999, 12, 31, 23, 59, 59, tzinfo=UTC)


def _fan_1(history_points):
    return [p for p in history_points if p.asset == "fan-1"]


def _dated(points, when):
    return [dataclasses.replace(p, start_time=when(i)) for i, p in enumerate(points)]


@pytest.mark.parametrize("when", [
    pytest.param(lambda i: _YEAR_1, id="year-1"),
    pytest.param(lambda i: _YEAR_1 + timedelta(hours=i), id="year-1-hours"),
    pytest.param(lambda i: _YEAR_9999, id="year-9999"),
    pytest.param(lambda i: _YEAR_9999 - timedelta(days=i), id="year-9999-days"),
    pytest.param(lambda i: _YEAR_1 if i < 4 else datetime(2026, 1, i, tzinfo=UTC),
                 id="year-1-and-2026"),
    pytest.param(lambda i: _YEAR_1 if i < 4 else _YEAR_9999, id="year-1-and-9999"),
])
def test_start_times_at_the_ends_of_the_calendar_are_plotted(history_points, when):
    points = _dated(_fan_1(history_points), when)
    [asset] = assess_trends(points, TrendConfig(baseline_count=BASELINE)).assets
    for quantity in ("velocity_rms", "inner_race"):
        png = render_png(lambda ax, q=quantity: asset.plot(ax, quantity=q), figsize=(4, 2),
                         dpi=40)
        assert png.startswith(b"\x89PNG")


def test_the_report_of_a_year_1_recording_is_written(history_points):
    points = _dated(_fan_1(history_points), lambda i: _YEAR_1 + timedelta(minutes=i))
    result = assess_trends(points, TrendConfig(baseline_count=BASELINE))
    html = build_report(result, plots_per_asset=0, jobs=1, dpi=30)
    assert html.count("<img") == 6 and "0001-01-01T00:00:00+00:00" in html
