"""The HTML report: self-contained, and checked in a real browser (headless Chromium)."""

from __future__ import annotations

import io
import os
import re
from pathlib import Path

import numpy as np
import pytest

from cmtool.monitor import TrendConfig, assess_trends, build_report, plot_selection

from .conftest import BASELINE
from browser_helpers import file_url, find_chromium, render

# Asks the page what a reader would see: the rows of the asset table, and whether every
# image was decoded; and where the asset table and the first trend plots are on the page.
_PAGE_QUERY = """(() => {
  const box = e => { const r = e.getBoundingClientRect();
                     return [r.left, r.top + window.scrollY, r.width, r.height]; };
  const table = document.querySelector('table#assets');
  const imgs = Array.from(document.images);
  return {rows: table ? Array.from(table.rows).slice(1).map(r => r.cells[0].innerText) : [],
          states: table ? Array.from(table.querySelectorAll('.state')).map(s => s.innerText)
                        : [],
          table: table ? box(table) : null,
          n_images: imgs.length,
          decoded: imgs.filter(i => i.complete && i.naturalWidth > 0).length,
          plots: imgs.slice(0, 2).map(box)};
})()"""
_STATE_RGB = {"ok": (0x2A, 0x7D, 0x2A), "alarm": (0xC6, 0x28, 0x28)}


@pytest.fixture(scope="module")
def report(history_points, tmp_path_factory) -> Path:
    trend = assess_trends(history_points, TrendConfig(baseline_count=BASELINE,
                                                      machine_class="I"))
    html = build_report(trend, plots_per_asset=2, jobs=1, dpi=60)
    path = tmp_path_factory.mktemp("report") / "report.html"
    path.write_text(html, encoding="utf-8")
    return path


def test_the_report_needs_no_network(report):
    html = report.read_text()
    sources = re.findall(r'(?:src|href)="([^"]*)"', html)
    assert sources and all(s.startswith(("data:image/png;base64,", "#")) for s in sources)
    assert "<script" not in html and "http://" not in html and "https://" not in html


def test_the_report_has_the_tables_and_images(report):
    html = report.read_text()
    assert html.count('<tr><td><a href="#asset-') == 2
    # per asset: 6 trend plots; per shown recording: its diagnosis plot and evidence
    assert html.count("<img") == 2 * 6 + 2 * 2
    assert html.count("<h3>") == 4 and "harmonics found" in html
    assert "ISO zone" not in html.split('id="asset-0"')[1].split('id="asset-1"')[0]


def test_the_diagnosis_plots_show_the_state_changes_and_the_latest(history_points):
    trend = assess_trends(history_points, TrendConfig(baseline_count=BASELINE))
    faulty = trend.assets[1]
    picked = plot_selection(faulty, 3)
    assert picked[-1] == faulty.points[-1].file
    changes = [p.file for p, a, b in zip(faulty.points[1:], faulty.assessments[1:],
                                         faulty.assessments[:-1], strict=True)
               if a.state is not b.state]
    assert set(changes[-2:]) <= set(picked)
    assert plot_selection(faulty, 0) == []


def test_choosing_the_plots_of_a_long_history_of_changes_takes_no_time():
    # every change was searched for in the whole list of changes picked so far (O(n^2)):
    # 20000 recordings alternating ok and warning took about 10 s, for 6 plots
    import time
    from datetime import UTC, datetime, timedelta

    from cmtool.monitor import RecordingPoint

    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    points = [RecordingPoint(
        file=f"/d/m/{i:05d}.h5", asset="m", measurement_point="DE",
        start_time=t0 + timedelta(hours=i), fault="inner_race" if i % 2 else "healthy",
        confidence=0.9, severity_level="incipient" if i % 2 else "none",
        defect_width_mm=None, width_uncertainty_mm=None,
        indicators={"velocity_rms": 1e-3, "acceleration_rms": 1.0, "sr": 0.5,
                    "kurtosis": 3.0, "crest_factor": 4.0}) for i in range(20000)]
    asset = assess_trends(points, TrendConfig(latch=False)).assets[0]
    start = time.perf_counter()
    picked = plot_selection(asset, 6)
    assert time.perf_counter() - start < 1.0
    assert picked == [f"/d/m/{i:05d}.h5" for i in range(19994, 20000)]


def _pixels(png: bytes) -> np.ndarray:
    import matplotlib.image

    return (matplotlib.image.imread(io.BytesIO(png))[..., :3] * 255).round().astype(int)


def _has_colour(img: np.ndarray, rgb: tuple[int, int, int], tol: int = 8) -> bool:
    return bool(np.any(np.all(np.abs(img - np.array(rgb)) <= tol, axis=-1)))


def test_the_report_in_headless_chromium(report, tmp_path):
    chromium = find_chromium()
    if chromium is None:
        pytest.skip("headless Chromium not found (Debian: apt-get install chromium); "
                    "the browser check of the report is skipped")
    png, page, errors = render(chromium, file_url(report), _PAGE_QUERY)
    keep = os.environ.get("CMTOOL_SCREENSHOT_DIR")
    if keep:  # to look at the screenshot: CMTOOL_SCREENSHOT_DIR=folder pytest ...
        Path(keep, "report-screenshot.png").write_bytes(png)
    assert errors == []
    assert page["rows"] == ["fan-1", "fan-2"] and page["states"] == ["ok", "alarm"]
    assert page["n_images"] == page["decoded"] == 16
    img = _pixels(png)
    assert img.shape[1] == 1400 and img.shape[0] > 2000
    # the asset table: dark text and its state badges, in the rendered pixels
    x, y, w, h = (int(round(v)) for v in page["table"])
    table = img[y:y + h, x:x + w]
    assert (table.sum(axis=-1) < 200).mean() > 0.01
    assert _has_colour(table, _STATE_RGB["ok"]) and _has_colour(table, _STATE_RGB["alarm"])
    # the first two trend plots: drawn (not blank), with coloured points and lines
    for x, y, w, h in page["plots"]:
        x, y, w, h = (int(round(v)) for v in (x, y, w, h))
        assert w > 200 and h > 100
        plot = img[y:y + h, x:x + w]
        assert (plot.std(axis=-1) > 40).sum() >= 10  # coloured points and lines, not blank
        assert (plot.sum(axis=-1) < 300).mean() > 0.005  # axes, ticks and labels


def test_the_report_of_a_trend_diagnoses_with_the_trends_options(history, monkeypatch):
    # trend(jobs=1) then build_report(result), as docs/monitoring.md shows: no process pool
    # (a script without a __main__ guard would be run again by spawned workers)
    from cmtool import _engines
    from cmtool.monitor import trend

    def no_pool(*args, **kwargs):
        raise AssertionError("build_report started a process pool")

    monkeypatch.setattr(_engines, "run_local", no_pool)
    # as on a machine of several cores, where two files would go to a pool of two
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    # the CPUs this process may run on, which the pool counts where the platform says
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(4)), raising=False)
    files = sorted((history / "fan-1").glob("*.h5"))[:2]
    result = trend(files, TrendConfig(baseline_count=1), index=False, jobs=1)
    html = build_report(result, plots_per_asset=2, dpi=30)
    assert html.count("harmonics found") == 2
    assert dict(result.options) == {"jobs": 1} and "options" not in result.to_dict()
    # options given to build_report replace the trend's
    with pytest.raises(AssertionError, match="started a process pool"):
        build_report(result, plots_per_asset=2, dpi=30, jobs=2)


@pytest.mark.parametrize("count", [-1, 1.5, "2", True])
def test_a_bad_plot_count_is_refused_before_any_drawing(history_points, monkeypatch, count):
    import cmtool.plotting
    from cmtool.exceptions import InvalidParameterError

    def never(*args, **kwargs):
        raise AssertionError("drew before checking plots_per_asset")

    monkeypatch.setattr(cmtool.plotting, "render_png", never)
    result = assess_trends(history_points, TrendConfig(baseline_count=BASELINE))
    with pytest.raises(InvalidParameterError, match=r"'plots_per_asset' parameter"):
        build_report(result, plots_per_asset=count, jobs=1)


def test_assets_of_one_label_get_their_own_trend_plots(history_points):
    # asset 'a / b' and asset 'a' at point 'b' are both labelled 'a / b': each shows its plots
    from dataclasses import replace

    names = {"fan-1": ("a / b", ""), "fan-2": ("a", "b")}
    points = [replace(p, asset=names[p.asset][0], measurement_point=names[p.asset][1])
              for p in history_points]
    trend = assess_trends(points, TrendConfig(baseline_count=BASELINE))
    assert [a.label for a in trend.assets] == ["a / b", "a / b"]
    html = build_report(trend, plots_per_asset=0, jobs=1, dpi=30)
    first, second = html.split('id="asset-0"')[1].split('id="asset-1"')
    images = [re.findall(r'src="(data:image/png[^"]*)"', part) for part in (first, second)]
    assert len(images[0]) == len(images[1]) == 6
    assert images[0] != images[1]
    # and each heading says which of the two it is
    assert first.startswith(">asset &#x27;a&#x27; at &#x27;b&#x27; <span")
    assert second.startswith(">asset &#x27;a / b&#x27; <span")


def test_a_strength_just_below_zero_is_shown_as_0_0():
    # a strength of -0.04 dB was formatted '-0.0' in the recordings table
    from datetime import UTC, datetime, timedelta

    from cmtool.monitor import RecordingPoint

    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    points = [RecordingPoint(
        file=f"/d/m/{i}.h5", asset="m", measurement_point="DE",
        start_time=t0 + timedelta(hours=i), fault="healthy", confidence=0.9,
        severity_level="none", defect_width_mm=None, width_uncertainty_mm=None,
        indicators={"velocity_rms": 1e-3, "acceleration_rms": 1.0, "sr": 0.5,
                    "kurtosis": 3.0, "crest_factor": 4.0},
        strengths_db={"inner_race": -0.04, "outer_race": -0.06, "rolling_element": 2.0})
        for i in range(3)]
    html = build_report(assess_trends(points, TrendConfig(baseline_count=2)),
                        plots_per_asset=0, jobs=1, dpi=30)
    cells = re.findall(r"<td class=num>([^<]*)</td>", html)
    assert cells.count("0.0") == 3 and cells.count("-0.1") == 3 and cells.count("2.0") == 3
    assert "-0.0<" not in html


def test_a_negative_evidence_reads_as_none():
    # a corrected p above 1 gave 'evidence [-log10 p]' cells of -0.8: no reader knew what it meant
    from cmtool.monitor._report import _evidence_table

    diagnosis = {"fault": "healthy", "confidence": 0.9, "channel": "acc0",
                 "severity": {"level": "none"},
                 "evidence": [{"fault": "outer_race", "matched_hz": 107.4, "n_detected": 0,
                               "harmonics": [{}] * 5, "strength_db": 0.0, "log10_p": -0.8261},
                              {"fault": "inner_race", "matched_hz": 162.2, "n_detected": 3,
                               "harmonics": [{}] * 5, "strength_db": 12.5, "log10_p": 4.25}]}
    html = _evidence_table(diagnosis)
    cells = re.findall(r"<td class=num>([^<]*)</td></tr>", html)
    assert cells == ["0 (none)", "4.25"]
    assert "a corrected p of 1 or more is no evidence, shown as 0 (none)" in html
