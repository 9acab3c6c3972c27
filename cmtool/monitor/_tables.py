"""The trend as a CSV table and as a short text table for the terminal."""

from __future__ import annotations

import csv
import io
from typing import Any

from ..recording import one_line
from ._config import FAMILIES, RISE_QUANTITIES
from ._results import CSV_COLUMNS, TrendResult, shown_labels, undated_clause, when_text

__all__ = ["csv_text", "summary_text"]


# a cell a spreadsheet would run as a formula (=, +, -, @, or a tab or carriage return
# before one): OWASP's advice for CSV injection is a leading apostrophe, shown as text
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, str) and value.startswith(_FORMULA_START):
        return "'" + value
    return value


def _row(record: dict[str, Any]) -> dict[str, Any]:
    row = {k: record[k] for k in ("asset", "measurement_point", "start_time", "file",
                                  "state", "fault", "confidence", "iso_zone", "in_baseline")}
    row["severity_level"] = record["severity"]["level"]
    row["defect_width_mm"] = record["severity"]["defect_width_mm"]
    row["width_uncertainty_mm"] = record["severity"]["width_uncertainty_mm"]
    row.update(record["indicators"])
    row.update({f"strength_db_{f}": record["strength_db"][f] for f in FAMILIES})
    row.update({f"rise_db_{q}": record["rise_db"][q] for q in RISE_QUANTITIES})
    row["reasons"] = "; ".join(record["reasons"])
    return {k: _cell(v) for k, v in row.items()}


def csv_text(result: TrendResult) -> str:
    """Return one CSV row per recording (columns :data:`CSV_COLUMNS`), time order per asset.

    A text cell that a spreadsheet would take for a formula (it starts with
    ``=``, ``+``, ``-``, ``@``, a tab or a carriage return: an asset named
    ``=1+1``) is written with a leading apostrophe, as OWASP advises against
    CSV injection; numbers are written as they are.
    """
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for record in result.records():
        writer.writerow(_row(record))
    return buf.getvalue()


def summary_text(result: TrendResult) -> str:
    """Return one line per asset: state, since when, recordings and the latest verdict."""
    lines = []
    for a, label in zip(result.assets, shown_labels(result.assets), strict=True):
        d = a.to_dict()
        # a recording without a start time is named by its file, and said so once: the
        # clause after each of the three repeated itself
        since, warned, alarmed = a.since(), a.first("warning"), a.first("alarm")
        lines.append(f"{label}: {d['state']} since {when_text(since, say_undated=False)} "
                     f"({d['n_recordings']} recording(s); latest verdict {d['latest_fault']}; "
                     f"first warning {when_text(warned, say_undated=False)}, first alarm "
                     f"{when_text(alarmed, say_undated=False)}"
                     f"{undated_clause((since, warned, alarmed))})")
        reasons = a.assessments[-1].reasons if a.assessments else ()
        lines.extend(f"  - {r}" for r in (*reasons, *a.notes))
    for file, error in result.errors.items():
        lines.append(one_line(f"not used: {file}: {error}"))
    for file, reason in result.skipped.items():
        lines.append(one_line(f"skipped in this run: {file}: {reason}"))
    return "\n".join(lines)
