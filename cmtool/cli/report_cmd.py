"""``cmtool report FILES_OR_DIRS... -o report.html``: the monitoring report as one HTML file."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import bounded_int
from ._monitor_args import (
    add_history_arguments,
    check_outputs_not_inputs,
    check_scheduler,
    collect_and_assess,
    find_inputs,
    history_exit_code,
    nothing_read,
)

__all__ = ["add_parser", "run"]


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Register ``report``."""
    p = subparsers.add_parser(
        "report", parents=parents, help="write the monitoring report (one HTML file)",
        description=(
            "Trend the recordings as 'cmtool trend' does and write one self-contained HTML "
            "file (images inlined, no network needed): a table of the assets and their "
            "states, per asset the trend plots with the alarm levels and a table of every "
            "recording, and the diagnosis plot with its evidence for the recordings where "
            "the state changed and the latest. Exit codes as for 'cmtool trend'."))
    add_history_arguments(p)
    p.add_argument("-o", "--out", required=True, metavar="HTML", help="the report file")
    p.add_argument("--overwrite", action="store_true", help="replace an existing report")
    p.add_argument("--plots-per-asset", type=bounded_int(0), default=6, metavar="N",
                   help="diagnosis plots per asset: the state changes and the latest "
                        "(default 6; 0 for none)")
    p.add_argument("--title", default="cmtool condition monitoring report",
                   help="title of the report")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool report``."""
    check_scheduler(args)
    from .._atomic import check_output, write_bytes_atomic
    from ..monitor import build_report

    out = check_output(args.out, suffixes=(".html", ".htm"), overwrite=args.overwrite,
                       what="report")
    recordings = find_inputs(args)  # found once: checked against the report, then collected
    check_outputs_not_inputs(args, recordings, [out], "report")
    collected, result, options = collect_and_assess(args, recordings)
    withheld = nothing_read(args, collected, [out])
    if withheld is not None:  # an existing report stays as it is
        return withheld
    text = build_report(result, plots_per_asset=args.plots_per_asset, title=args.title,
                        **options)
    # a file name or --title that is not UTF-8 (bytes kept as lone surrogates) is written
    # escaped, as stdout and stderr show it: the page stays UTF-8 and complete. Without
    # --overwrite, a file made under its name during the run (another run's) is kept.
    write_bytes_atomic(out, text.encode("utf-8", "backslashreplace"),
                       overwrite=args.overwrite)
    if not args.quiet:
        from ..recording import one_line  # a path may hold a newline: escaped as on stderr

        print(one_line(f"{out}: {len(result.assets)} asset(s), "
                       f"{sum(len(a.points) for a in result.assets)} recording(s), overall "
                       f"state {result.state}"))
    return history_exit_code(result.state, args.fail_on, collected)
