"""``cmtool trend FILES_OR_DIRS...``: per asset, the history and its state."""

from __future__ import annotations

import argparse
import hashlib
import re
from pathlib import Path
from typing import Any

from .._json import strict_json
from ..exceptions import InvalidParameterError
from ._monitor_args import (
    add_history_arguments,
    check_outputs_not_inputs,
    check_scheduler,
    collect_and_assess,
    find_inputs,
    history_exit_code,
    nothing_read,
)

__all__ = ["add_parser", "plot_paths", "run"]

_PANELS = ("velocity_rms", "acceleration_rms", "sr", "inner_race", "outer_race",
           "rolling_element")


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Register ``trend``."""
    p = subparsers.add_parser(
        "trend", parents=parents, help="trend recordings per asset: baseline, alarms, states",
        description=(
            "Group recordings by asset and measurement point, order them by start time, "
            "diagnose each and trend its indicators against the asset's baseline; give every "
            "recording a state ok, warning or alarm (see docs/monitoring.md). An index "
            "beside the data makes a second run read only new recordings. Exit code 0 below "
            "the --fail-on level, 1 at or above it or when a recording failed on an "
            "internal error (a bug, named by its exception type), 2 when one failed on bad "
            "input (which wins), as for 'cmtool diagnose', whatever outputs are asked for."))
    add_history_arguments(p)
    p.add_argument("--json", action="store_true",
                   help="print one JSON object per recording, in time order within each asset")
    p.add_argument("--csv", metavar="FILE", default=None,
                   help="write one row per recording to FILE (units in the column names)")
    p.add_argument("--plot", metavar="PNG", default=None,
                   help="write the trend plots of each asset; with several assets one PNG per "
                        "asset, named <PNG stem>_<asset>[_<point>].png beside PNG")
    p.add_argument("--overwrite", action="store_true",
                   help="replace existing --csv and --plot files")
    p.set_defaults(run=run)


_MAX_SLUG = 64
_SAFE = re.compile(r"[A-Za-z0-9._-]+")


def _slug(text: str) -> str:
    """``text`` where it is a safe short file name, else its safe part and a digest of it."""
    if _SAFE.fullmatch(text) and len(text) <= _MAX_SLUG and text.strip("-") == text:
        return text
    # the digest of the exact name keeps apart names that differ only in what a file name
    # cannot hold ('p/1', 'p:1') or past the length limit, whatever other assets there are
    digest = hashlib.sha1(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
    safe = re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-")[:_MAX_SLUG - 9]
    return f"{safe}-{digest}" if safe else digest


def _name(label: tuple[str, str]) -> str:
    """Return the label for a message, each name bounded (50,000 characters are shortened)."""
    from ..plotting._text import drawn_name

    return f"asset {drawn_name(label[0])!r}" + (f" at {drawn_name(label[1])!r}" if label[1]
                                                else "")


def plot_paths(plot: str, labels: list[tuple[str, str]]) -> list[Path]:
    """Return the PNG of each (asset, measurement point) under the naming rule of --plot.

    A name that is not a safe file name ('p/1', a name of 300 characters) is
    written as its safe part and a digest of the exact name.

    Raises
    ------
    InvalidParameterError
        If two labels would write one file (names equal but for case, on a
        file system that ignores case).
    """
    base = Path(plot)
    if len(labels) == 1:
        return [base]
    paths = [base.with_name(f"{base.stem}_{_slug(a)}{'_' + _slug(m) if m else ''}"
                            f"{base.suffix or '.png'}") for a, m in labels]
    seen: dict[str, tuple[str, str]] = {}
    for path, label in zip(paths, labels, strict=True):
        other = seen.setdefault(path.name.casefold(), label)
        if other != label:
            raise InvalidParameterError(f"--plot: {_name(other)} and {_name(label)} would "
                                        f"write one file ({path.name}); rename one of them.")
    return paths


def _checked_plot_paths(result: Any, plot: str, overwrite: bool) -> list[Path]:
    from .._atomic import check_output

    paths = plot_paths(plot, [(a.asset, a.measurement_point) for a in result.assets])
    for path in paths:
        check_output(path, suffixes=(".png",), overwrite=overwrite, what="plot")
    return paths


def _write_plots(result: Any, paths: list[Path], overwrite: bool) -> None:
    from .._atomic import write_bytes_atomic
    from ..plotting import render_png

    for asset, path in zip(result.assets, paths, strict=True):
        def draw(axes: list[Any], asset: Any = asset) -> None:
            for ax, quantity in zip(axes, _PANELS, strict=True):
                asset.plot(ax, quantity=quantity)

        write_bytes_atomic(path, render_png(draw, figsize=(18.0, 8.0), dpi=90, grid=(2, 3)),
                           overwrite=overwrite)


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool trend``."""
    check_scheduler(args)
    from .._atomic import check_output, write_bytes_atomic
    from ..monitor import csv_text, summary_text

    if args.csv is not None:  # checked before any work
        check_output(args.csv, suffixes=(".csv", ".txt"), overwrite=args.overwrite, what="CSV")
    if args.plot is not None:  # suffix and folder now; each asset's file once it is known
        check_output(args.plot, suffixes=(".png",), overwrite=True, what="plot")
    recordings = find_inputs(args)  # found once: checked against the outputs, then collected
    if args.csv is not None:  # an input recording is never replaced by the CSV
        check_outputs_not_inputs(args, recordings, [args.csv], "CSV")
    collected, result, _ = collect_and_assess(args, recordings)
    # each asset's plot file is known only once the recordings are read (their assets): it
    # is checked then, before any output is printed or written (the index beside the
    # recordings is saved by then)
    plots = (_checked_plot_paths(result, args.plot, args.overwrite)
             if args.plot is not None and result.assets else [])
    if plots:
        check_outputs_not_inputs(args, recordings, plots, "plot")
    if args.json:
        for record in result.records():
            print(strict_json(record), flush=True)
    elif collected.points:  # the result, printed with -q too (-q drops progress and notes)
        # with no point, the summary would only repeat the errors just printed
        print(summary_text(result), flush=True)
    withheld = nothing_read(args, collected, [] if args.csv is None else [args.csv])
    if withheld is not None:  # an existing CSV stays as it is
        return withheld
    if args.csv is not None:
        # a file name that is not UTF-8 (its bytes kept as lone surrogates) is written
        # escaped, as stdout and stderr show it: the table stays UTF-8 and complete.
        # Without --overwrite, a file made under its name during the run is kept.
        write_bytes_atomic(args.csv, csv_text(result).encode("utf-8", "backslashreplace"),
                           overwrite=args.overwrite)
    if plots:
        _write_plots(result, plots, args.overwrite)
    return history_exit_code(result.state, args.fail_on, collected)
