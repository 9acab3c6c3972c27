"""The trend plots of recordings whose files say odd things (dates, names)."""

from __future__ import annotations

import base64
import dataclasses
import io
import math
import re
from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

from cmtool.monitor import TrendConfig, assess_trends, build_report
from cmtool.plotting import render_png
from cmtool.plotting._text import NAME_CHARS, drawn_name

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


def _png_size(png: bytes) -> tuple[int, int]:
    return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")


def test_a_drawn_name_is_one_bounded_line_that_tells_long_names_apart():
    assert drawn_name("pump-3 / DE") == "pump-3 / DE"
    assert drawn_name("pump\n3\x00") == r"pump\n3\x00"
    one, two = "a" * 5000 + "1" + "z" * 5000, "a" * 5000 + "2" + "z" * 5000
    assert len(drawn_name(one)) == NAME_CHARS and drawn_name(one) != drawn_name(two)
    assert drawn_name(one).startswith("aaa") and "…" in drawn_name(one)
    assert len(drawn_name("x" * 100, limit=20)) == 20


@pytest.mark.parametrize("asset, point", [
    pytest.param("p" * 20000, "DE", id="long-asset"),
    pytest.param("pump", "m" * 20000, id="long-point"),
    pytest.param("pump\n" * 500, "DE", id="line-breaks"),
    pytest.param(r"pump $\frac$", "$x$", id="dollars"),
])
def test_a_long_or_odd_name_neither_grows_nor_breaks_the_trend_plot(history_points, asset,
                                                                     point):
    plain = _fan_1(history_points)
    odd = [dataclasses.replace(p, asset=asset, measurement_point=point) for p in plain]
    sizes = []
    for points in (plain, odd):
        [a] = assess_trends(points, TrendConfig(baseline_count=BASELINE)).assets
        png = render_png(a.plot, figsize=(7.0, 3.6), dpi=40)
        sizes.append(_png_size(png))
    (width, height), (odd_width, odd_height) = sizes
    # a name at the bound may widen the title a little, never without bound
    assert odd_width <= 2 * width and odd_height <= 1.2 * height


def test_the_report_names_an_asset_in_full_and_its_plots_stay_bounded(history_points):
    name = "<b>" + "p" * 20000
    points = [dataclasses.replace(p, asset=name) for p in _fan_1(history_points)]
    result = assess_trends(points, TrendConfig(baseline_count=BASELINE))
    html = build_report(result, plots_per_asset=0, jobs=1, dpi=30)
    full = "&lt;b&gt;" + "p" * 20000
    assert f'<a href="#asset-0">{full}</a>' in html and f'<h2 id="asset-0">{full} / DE' in html
    assert "<b>" not in html and html.count("<img") == 6
    widths = [_png_size(base64.b64decode(src))[0]
              for src in re.findall(r'src="data:image/png;base64,([^"]*)"', html)]
    assert max(widths) < 2 * 7.0 * 30


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("quantity, steps", [
    ("velocity_rms", (6.0, 7000.0)), ("sr", (7000.0,)), ("inner_race", (1e308,))])
def test_a_level_past_what_an_axis_can_draw_is_named_off_scale(quantity, steps):
    # base * 10 ** (7000 / 20) raised OverflowError (a traceback from 'cmtool trend
    # --plot' with such --levels); a family level of base + 1e308 overflowed the axis
    from matplotlib.figure import Figure

    from cmtool.monitor import RecordingPoint
    from cmtool.plotting import plot_trend

    points = [RecordingPoint(
        file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
        fault="healthy", confidence=0.9, severity_level="none", defect_width_mm=None,
        width_uncertainty_mm=None, indicators={"velocity_rms": v, "sr": v},
        strengths_db={"inner_race": 3.0}) for i, v in enumerate([1e-3, 2e-3, 1e-3])]
    config = TrendConfig(baseline_count=2, rise_db={quantity: steps})
    ax = plot_trend(assess_trends(points, config).assets[0], Figure().subplots(),
                    quantity=quantity)
    labels = ax.get_legend_handles_labels()[1]
    assert f"warning level (+{steps[0]:g} dB)" + (", off scale" if len(steps) == 1 else "") \
        in labels
    if len(steps) == 2:
        assert f"alarm level (+{steps[1]:g} dB), off scale" in labels
    low, high = ax.get_ylim()
    assert 0 < high < 1e3 and np.isfinite(low)  # the recordings' scale, not the level's
    ax.figure.savefig(io.BytesIO(), format="png")


@pytest.mark.filterwarnings("error")
def test_an_iso_boundary_past_what_an_axis_can_draw_is_named_off_scale():
    # a C/D boundary of 1e308 mm/s overflowed matplotlib's axis (a RuntimeWarning, and
    # the velocity axis lost)
    from matplotlib.figure import Figure

    from cmtool.monitor import RecordingPoint
    from cmtool.plotting import plot_trend

    points = [RecordingPoint(
        file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
        fault="healthy", confidence=0.9, severity_level="none", defect_width_mm=None,
        width_uncertainty_mm=None, indicators={"velocity_rms": v})
        for i, v in enumerate([1e-3, 2e-3, 1e-3])]
    config = TrendConfig(baseline_count=2, zone_boundaries_mm_s=(1.0, 2.0, 1e308))
    ax = plot_trend(assess_trends(points, config).assets[0], Figure().subplots())
    assert "ISO C/D (1e+308 mm/s), off scale" in ax.get_legend_handles_labels()[1]
    assert [t.get_text() for t in ax.texts] == ["ISO A/B", "ISO B/C"]
    assert 0 < ax.get_ylim()[1] < 1e3
    ax.figure.savefig(io.BytesIO(), format="png")


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("quantity, big", [
    ("velocity_rms", 1e305), ("velocity_rms", 1e306), ("velocity_rms", float("inf")),
    ("sr", 1.7e308)])
def test_a_value_past_what_an_axis_can_draw_is_marked_at_the_edge(quantity, big):
    # a velocity of 1e305 m/s is 1e308 mm/s: matplotlib's axis overflowed (a RuntimeWarning,
    # or LinAlgError when drawn) and an inf (an overflowing recording) was left out unsaid
    from matplotlib.figure import Figure

    from cmtool.monitor import RecordingPoint
    from cmtool.plotting import plot_trend

    values = [1e-3, 2e-3, 1e-3, big, 1.5e-3]
    points = [RecordingPoint(
        file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
        fault="healthy", confidence=0.9, severity_level="none", defect_width_mm=None,
        width_uncertainty_mm=None, indicators={"velocity_rms": v, "sr": v})
        for i, v in enumerate(values)]
    asset = assess_trends(points, TrendConfig(baseline_count=2)).assets[0]
    ax = plot_trend(asset, Figure().subplots(), quantity=quantity)
    labels = ax.get_legend_handles_labels()[1]
    [text] = [t for t in labels if "off scale" in t]
    assert text.startswith("1 value off scale")
    [marks] = [c for c in ax.collections if c.get_label() == text]
    assert marks.get_offsets().tolist() == [[3.0, 1.0]]  # its recording, at the top edge
    low, high = ax.get_ylim()
    assert np.isfinite(low) and 0 < high < 1e3  # the other recordings' scale
    ax.figure.savefig(io.BytesIO(), format="png")


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("quantity, values", [
    ("velocity_rms", [1e305] * 4),  # 1e308 mm/s: savefig raised ValueError (arange)
    ("velocity_rms", [1e306] * 4),  # inf in mm/s: the baseline was left out unsaid
    ("inner_race", [-1e308, 3.0, 4.0, 5.0])])  # a baseline of -1e308 dB: RuntimeWarning
def test_a_baseline_past_what_an_axis_can_draw_is_named_off_scale(quantity, values):
    from matplotlib.figure import Figure

    from cmtool.monitor import RecordingPoint
    from cmtool.plotting import plot_trend

    points = [RecordingPoint(
        file=f"r{i}.h5", asset="fan", measurement_point="", start_time=None,
        fault="healthy", confidence=0.9, severity_level="none", defect_width_mm=None,
        width_uncertainty_mm=None, indicators={"velocity_rms": v if v > 0 else 1e-3},
        strengths_db={"inner_race": v}) for i, v in enumerate(values)]
    asset = assess_trends(points, TrendConfig(baseline_count=1)).assets[0]
    ax = plot_trend(asset, Figure().subplots(), quantity=quantity)
    labels = ax.get_legend_handles_labels()[1]
    assert "baseline, off scale" in labels and "baseline" not in labels
    assert all(np.isfinite(ax.get_ylim()))
    ax.figure.savefig(io.BytesIO(), format="png")


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("dated", [True, False])
def test_a_quantity_no_recording_has_is_said_on_the_recordings_time_axis(history_points,
                                                                          dated):
    # recordings under 0.4 s have no velocity: the panel was blank, its time axis 1970-01-01
    from matplotlib import dates
    from matplotlib.figure import Figure

    points = [dataclasses.replace(p, indicators={**p.indicators, "velocity_rms": math.nan},
                                  start_time=p.start_time if dated else None)
              for p in _fan_1(history_points)[:4]]
    [asset] = assess_trends(points, TrendConfig(baseline_count=2)).assets
    ax = asset.plot(Figure().subplots(), quantity="velocity_rms")
    ax.figure.savefig(io.BytesIO(), format="png")
    assert [t.get_text() for t in ax.texts] == [
        "no velocity RMS 10-1000 Hz in any of the 4 recording(s) (unknown in each)"]
    left, right = ax.get_xlim()
    if dated:
        first, last = (dates.date2num(p.start_time) for p in (points[0], points[-1]))
        assert left < first < last < right and right - left < 2 * (last - first)
    else:
        assert (left, right) == (-0.5, 3.5)
    assert ax.get_legend() is None  # no state drawn, no entry for it
