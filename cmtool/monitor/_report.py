"""The HTML report: one self-contained file (images inlined, no script, no network).

Layout: a table of the assets with their states; per asset its trend plots
(velocity, acceleration and SR amplitude, and the three family strengths,
each with its baseline and alarm levels), a table of every recording with its
state, verdict, evidence and the reasons for its state, and the diagnosis plot
with the full evidence of the recordings chosen by :func:`plot_selection`
(the first of each state change and the latest).
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from typing import Any

from .._validation import check_int
from ._config import FAMILIES
from ._results import AssetTrend, TrendResult, shown_labels, when_text

__all__ = ["TREND_PLOTS", "build_report", "plot_selection", "report_html"]

TREND_PLOTS = ("velocity_rms", "acceleration_rms", "sr", *FAMILIES)
"""Quantities drawn per asset, in this order."""

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:1.5em;color:#222}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:2em;border-bottom:1px solid #ccc}
h2,h3{overflow-wrap:anywhere}
table{border-collapse:collapse;margin:.5em 0;font-size:.85em}
th,td{border:1px solid #ccc;padding:.2em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}.num{text-align:right}
.state{font-weight:bold;padding:.1em .5em;border-radius:.3em;color:#fff}
.ok{background:#2a7d2a}.warning{background:#d98c00}.alarm{background:#c62828}
.plots{display:flex;flex-wrap:wrap;gap:.5em}.plots img{width:32%;min-width:360px}
img.diag{max-width:100%;width:900px}.small{font-size:.8em;color:#555}
"""


def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value))


def _badge(state: str) -> str:
    return f'<span class="state {_e(state)}">{_e(state)}</span>'


def _img(png: bytes, alt: str, cls: str = "") -> str:
    data = base64.b64encode(png).decode("ascii")
    klass = f' class="{cls}"' if cls else ""
    return f'<img{klass} alt="{_e(alt)}" src="data:image/png;base64,{data}">'


def _num(value: float | None, fmt: str) -> str:
    if value is None or not math.isfinite(value):
        return ""
    # 'z': a value that rounds to zero from below (a strength of -0.04 dB) is shown 0.0
    return format(value, "z" + fmt)


def plot_selection(asset: AssetTrend, limit: int) -> list[str]:
    """Return up to ``limit`` files of ``asset`` whose diagnosis plot the report shows.

    The first recording of each change of state comes first (latest changes
    first), then the latest recording; the rest of the history is in the
    table only.
    """
    if limit <= 0 or not asset.points:
        return []
    changes = [asset.points[i].file for i in range(len(asset.points))
               if i == 0 or asset.assessments[i].state is not asset.assessments[i - 1].state]
    picked = [asset.points[-1].file]
    for f in reversed(changes):
        if len(picked) >= limit:  # a long history of changes: the search stays short
            break
        if f not in picked:
            picked.append(f)
    order = {p.file: i for i, p in enumerate(asset.points)}
    return sorted(picked, key=order.__getitem__)


def _asset_table(result: TrendResult) -> str:
    rows = []
    for i, a in enumerate(result.assets):
        d = a.to_dict()
        last = a.points[-1]
        width = ("" if last.defect_width_mm is None
                 else f", {last.defect_width_mm:.2f} mm")
        rows.append(
            f'<tr><td><a href="#asset-{i}">{_e(a.asset)}</a></td><td>{_e(a.measurement_point)}'
            f'</td><td>{_badge(d["state"])}</td><td>{_e(when_text(a.since()))}</td>'
            f'<td class="num">{d["n_recordings"]}</td><td>{_e(last.fault)} '
            f'({_e(last.severity_level)}{_e(width)})</td>'
            f'<td>{_e(when_text(a.first("warning")) if d["first_warning"] else "")}'
            f'</td><td>{_e(when_text(a.first("alarm")) if d["first_alarm"] else "")}</td>'
            f'<td class="num">{d["baseline"]["n_recordings"]}/{d["baseline"]["wanted"]}</td>'
            "</tr>")
    return ('<table id="assets"><tr><th>asset</th><th>measurement point</th><th>state</th>'
            "<th>since</th><th>recordings</th><th>latest verdict (severity)</th>"
            "<th>first warning</th><th>first alarm</th><th>baseline</th></tr>"
            + "".join(rows) + "</table>")


def _recording_table(asset: AssetTrend) -> str:
    head = ("<tr><th>start time</th><th>file</th><th>state</th><th>verdict</th>"
            "<th>confidence</th><th>severity</th><th>width [mm]</th>"
            + "".join(f"<th>{_e(f)} [dB]</th>" for f in FAMILIES)
            + "<th>acc. RMS [m/s²]</th><th>vel. RMS [mm/s]</th><th>SR [m/s²]</th>"
              "<th>kurtosis</th><th>zone</th><th>reasons</th></tr>")
    rows = []
    for p, a in zip(asset.points, asset.assessments, strict=True):
        ind = p.indicators
        rows.append(
            f"<tr><td>{_e(p.start_time.isoformat() if p.start_time else '')}</td>"
            f"<td>{_e(p.file.rsplit('/', 1)[-1])}</td><td>{_badge(str(a.state))}</td>"
            f"<td>{_e(p.fault)}</td><td class=num>{_num(p.confidence, '.2f')}</td>"
            f"<td>{_e(p.severity_level)}</td><td class=num>{_num(p.defect_width_mm, '.2f')}</td>"
            + "".join(f"<td class=num>{_num(p.strengths_db[f], '.1f')}</td>" for f in FAMILIES)
            + f"<td class=num>{_num(ind['acceleration_rms'], '.3g')}</td>"
              f"<td class=num>{_num(ind['velocity_rms'] * 1e3, '.3g')}</td>"
              f"<td class=num>{_num(ind['sr'], '.3g')}</td>"
              f"<td class=num>{_num(ind['kurtosis'], '.3g')}</td><td>{_e(a.zone or '')}</td>"
              f"<td class=small>{'<br>'.join(_e(r) for r in a.reasons)}</td></tr>")
    return (f"<details><summary>All {len(asset.points)} recordings</summary>"
            f"<table>{head}{''.join(rows)}</table></details>")


def _evidence(log10_p: Any) -> str:
    """Return the evidence cell: ``-log10 p``, a negative one (a corrected p above 1) as none."""
    if isinstance(log10_p, int | float) and not isinstance(log10_p, bool) and log10_p < 0:
        return "0 (none)"
    return _e(log10_p)


def _evidence_table(diagnosis: Mapping[str, Any]) -> str:
    rows = []
    for ev in diagnosis.get("evidence", []):
        rows.append(f"<tr><td>{_e(ev.get('fault'))}</td><td class=num>"
                    f"{_e(ev.get('matched_hz'))}</td><td class=num>{_e(ev.get('n_detected'))}"
                    f"/{len(ev.get('harmonics', []))}</td><td class=num>"
                    f"{_e(ev.get('strength_db'))}</td><td class=num>"
                    f"{_evidence(ev.get('log10_p'))}</td></tr>")
    sev = diagnosis.get("severity", {})
    width = ""
    if sev.get("defect_width_mm") is not None:
        width = f", width {_e(sev['defect_width_mm'])} mm"
        if sev.get("width_uncertainty_mm") is not None:
            width = f"{width[:-3]} ± {_e(sev['width_uncertainty_mm'])} mm"
    return ("<table><tr><th>family</th><th>line [Hz]</th><th>harmonics found</th>"
            "<th>over the floor [dB]</th><th>evidence [-log10 p]</th></tr>" + "".join(rows)
            + "</table>"
            # the diagnosis corrects p for every band, hypothesis and channel tried, which
            # may take it above 1: a negative -log10 p, shown as none rather than as a number
            "<p class=small>evidence: -log10 of the family's p-value, corrected for every "
            "band, hypothesis and channel tried (2: a chance of 1 in 100); a corrected p of "
            "1 or more is no evidence, shown as 0 (none)</p>"
            f"<p class=small>verdict {_e(diagnosis.get('fault'))} (confidence "
            f"{_e(diagnosis.get('confidence'))}); severity {_e(sev.get('level'))}{width}; "
            f"channel {_e(diagnosis.get('channel'))}</p>")


def _plots_of(trend_plots: Mapping[Any, Sequence[bytes]], asset: AssetTrend
              ) -> Sequence[bytes]:
    key = (asset.asset, asset.measurement_point)
    return trend_plots[key] if key in trend_plots else trend_plots.get(asset.label, ())


def report_html(result: TrendResult, *, trend_plots: Mapping[Any, Sequence[bytes]],
                diagnoses: Mapping[str, Mapping[str, Any]], title: str = "cmtool report"
                ) -> str:
    """Return the report as one HTML document.

    Parameters
    ----------
    result : TrendResult
    trend_plots : mapping of tuple or str to sequence of bytes
        Per asset, its trend plots as PNG bytes, keyed by ``(asset,
        measurement_point)``; a key of the asset's label (``asset / point``) is
        taken too, but the label of asset ``'a / b'`` is also that of asset
        ``'a'`` at ``'b'``.
    diagnoses : mapping of str to mapping
        Per file, ``{"diagnosis": DiagnosisResult.to_dict(), "png": bytes}``
        of the recordings to show in full (see :func:`plot_selection`).
    title : str, optional

    Returns
    -------
    str
    """
    import cmtool

    made = datetime.now(UTC).replace(microsecond=0).isoformat()
    parts = [f"<!DOCTYPE html><html lang=en><head><meta charset=utf-8><title>{_e(title)}"
             f"</title><style>{_CSS}</style></head><body><h1>{_e(title)}</h1>"
             f"<p class=small>cmtool {_e(cmtool.__version__)}, made {_e(made)}; "
             f"{sum(len(a.points) for a in result.assets)} recordings of "
             f"{len(result.assets)} asset(s); overall state {_badge(str(result.state))}</p>",
             "<h2>Assets</h2>", _asset_table(result)]
    if result.errors:
        parts.append("<h2>Recordings not used</h2><ul>" + "".join(
            f"<li>{_e(f)}: {_e(err)}</li>" for f, err in result.errors.items()) + "</ul>")
    if result.skipped:
        parts.append("<h2>Recordings skipped in this run</h2><ul>" + "".join(
            f"<li>{_e(f)}: {_e(why)}</li>" for f, why in result.skipped.items()) + "</ul>")
    for i, (a, label) in enumerate(zip(result.assets, shown_labels(result.assets),
                                       strict=True)):
        parts.append(f'<h2 id="asset-{i}">{_e(label)} {_badge(str(a.state))}</h2>')
        base = a.baseline
        parts.append(f"<p class=small>baseline: median of {len(base.files)} recording(s) "
                     f"without a fault (asked for {base.wanted}); warning and alarm levels "
                     "drawn as dashed lines.</p>")
        if a.notes:  # about the asset, not one of its recordings
            parts.append("<p class=small>" + "<br>".join(_e(n) for n in a.notes) + "</p>")
        parts.append('<div class="plots">' + "".join(
            _img(png, f"trend of {label}") for png in _plots_of(trend_plots, a))
            + "</div>")
        parts.append(_recording_table(a))
        for p in a.points:
            shown = diagnoses.get(p.file)
            if shown is None:
                continue
            when = p.start_time.isoformat() if p.start_time else p.file
            parts.append(f"<h3>{_e(when)}: {_e(p.file.rsplit('/', 1)[-1])}</h3>")
            if shown.get("png"):
                parts.append(_img(shown["png"], f"diagnosis of {p.file}", "diag"))
            if "diagnosis" in shown:
                parts.append(_evidence_table(shown["diagnosis"]))
            elif "error" in shown:
                parts.append(f"<p>diagnosis plot not available: {_e(shown['error'])}</p>")
    parts.append("</body></html>\n")
    return "".join(parts)


def build_report(result: TrendResult, *, plots_per_asset: int = 6, dpi: float = 80.0,
                 title: str = "cmtool report", **options: Any) -> str:
    """Draw the trend plots, diagnose the chosen recordings again, and return the HTML.

    Parameters
    ----------
    result : TrendResult
    plots_per_asset : int, optional
        Diagnosis plots per asset (:func:`plot_selection`); 0 for none.
    dpi : float, optional
        Resolution of the inlined images.
    title : str, optional
    **options
        Diagnosis and engine options of :func:`~cmtool.monitor.diagnose_files`
        (the same as for the trend, so that the plots show what was trended).
        By default those :func:`~cmtool.monitor.trend` was called with
        (``result.options``: ``trend(..., jobs=1)`` diagnoses in this process
        here too); the ones given here replace them. A result of
        :func:`~cmtool.monitor.assess_trends` has none: give them here
        (without ``jobs`` the recordings are diagnosed on a pool of one
        process per core, which, like ``trend``'s, needs the
        ``if __name__ == "__main__":`` guard in a script: its workers may be
        spawned, and a spawned worker imports the script again).

    Returns
    -------
    str

    Raises
    ------
    InvalidParameterError
        If ``plots_per_asset`` is not an integer >= 0 (checked before any work).
    """
    from ..plotting import render_png
    from ._batch import diagnose_files

    # before any drawing; plot_selection alone would take a negative count for 0
    plots_per_asset = check_int("plots_per_asset", plots_per_asset, minimum=0)
    trend_plots: dict[tuple[str, str], list[bytes]] = {}
    for a in result.assets:
        # not by label: asset 'a / b' and asset 'a' at 'b' share one
        trend_plots[(a.asset, a.measurement_point)] = [
            render_png(lambda ax, q=q, a=a: a.plot(ax, quantity=q), figsize=(7.0, 3.6),
                       dpi=dpi) for q in TREND_PLOTS]
    options = {**result.options, **options}
    chosen = [f for a in result.assets for f in plot_selection(a, plots_per_asset)]
    diagnoses: dict[str, dict[str, Any]] = {}
    if chosen:
        with diagnose_files(chosen, point=False, diagnosis=True, plot=True, plot_dpi=dpi,
                            **options) as run:
            for out in run:
                diagnoses[out["file"]] = out
    return report_html(result, trend_plots=trend_plots, diagnoses=diagnoses, title=title)
