"""``cmtool diagnose FILE [FILE ...]``: fault type, evidence and severity per file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .._atomic import check_not_inputs
from .._json import strict_json
from ..exceptions import InvalidParameterError
from ..recording import one_line
from ._common import (
    add_bearing_arguments,
    bearing_from_args,
    cli_message,
    image_output,
    plain_int,
)
from ._monitor_args import (
    add_engine_arguments,
    add_fail_on,
    check_scheduler,
    exit_code,
    speed_overrides,
)

__all__ = ["add_parser", "plot_path_for", "run"]


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Register ``diagnose``."""
    p = subparsers.add_parser(
        "diagnose", parents=parents, help="diagnose bearing faults in recordings",
        description=(
            "Diagnose the bearing of each recording: healthy, inner_race, outer_race, "
            "rolling_element or inconclusive, with the spectral evidence and a severity. "
            "Speeds and bearing come from the file unless given. Several files are "
            "processed in parallel; a file that fails reports its error and the others go on. "
            "Exit code 2 if any file failed on bad input (or out of memory), else 1 if one "
            "failed on an internal error (a bug, named by its exception type)."))
    p.add_argument("files", nargs="+", metavar="FILE", help="recording files (v1 HDF5, ...)")
    add_bearing_arguments(p, required=False)
    p.add_argument("--speed-profile", metavar="CSV", default=None,
                   help="race speeds against time for every file: columns t_s,inner_rpm,"
                        "outer_rpm (time from the first sample); the families are then read "
                        "on each fault's own phase (order tracking)")
    p.add_argument("--channel", metavar="NAME", default=None,
                   help="channel to analyse (default: every acceleration channel)")
    p.add_argument("--config", metavar="TOML", default=None,
                   help="diagnosis configuration file (keys of DiagnosisConfig)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object per file, one per line")
    p.add_argument("--plot", metavar="PNG", default=None,
                   help="write the envelope spectrum with the expected families, the model's "
                        "prediction (at varying speed: the race speeds) and the verdict; with "
                        "several files one PNG per file, "
                        "named <PNG stem>_<file stem>.png beside PNG")
    p.add_argument("--overwrite", action="store_true",
                   help="replace existing --plot files")
    p.add_argument("--jobs", type=plain_int, default=None, metavar="N",
                   help="parallel local worker processes (default: one per CPU, at most one "
                        "per file)")
    add_engine_arguments(p, jobs=False)
    p.add_argument("--in-order", action="store_true",
                   help="print the results in input order (default: as they complete)")
    add_fail_on(p)
    p.set_defaults(run=run)


def plot_path_for(plot: str | None, file: str, n_files: int) -> str | None:
    """Return where the plot of ``file`` goes (the naming rule of ``--plot``)."""
    if plot is None:
        return None
    if n_files == 1:
        return plot
    base = Path(plot)
    return str(base.with_name(f"{base.stem}_{Path(file).stem}{base.suffix or '.png'}"))


def _print(out: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print(strict_json({k: v for k, v in out.items() if k != "summary"}), flush=True)
    elif "error" in out:
        print(one_line(f"cmtool diagnose: error: {out['file']}: {out['error']}"), file=sys.stderr,
              flush=True)
    else:
        # a file or channel name may hold control characters: each line stays one line
        # (split at newlines only: splitlines() also breaks at \x1c-\x1e, \x85, \u2028,
        # \v and \f, which one_line must see to escape them)
        lines = [f"== {out['file']}", *out["summary"].split("\n")]
        print("\n".join(one_line(line) for line in lines) + "\n", flush=True)


def _write_plot(out: dict[str, Any], path: str | None, overwrite: bool) -> None:
    """Write the PNG a worker returned, here where the command runs."""
    png = out.pop("png", None)
    if path is None or png is None:
        return
    from .._atomic import write_bytes_atomic

    write_bytes_atomic(path, png, overwrite=overwrite)
    out["plot"] = path


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool diagnose``."""
    check_scheduler(args)
    from ..diagnose import DiagnosisConfig
    from ..monitor import RecordingPoint, State, diagnose_files, recording_state
    from ._common import show_progress

    config = DiagnosisConfig.from_toml(args.config).to_dict() \
        if args.config is not None else None
    # read once, before any work: a bad file is one error naming it, not one per recording
    bearing = None if args.bearing is None else bearing_from_args(args)
    if args.jobs is not None and args.jobs < 1:
        raise InvalidParameterError(f"--jobs must be >= 1, got {args.jobs}.")
    files = list(args.files)
    if args.plot is not None:  # before any work: a bad --plot must not cost a diagnosis
        named = [plot_path_for(args.plot, f, len(files)) for f in files]
        inputs = [*files, *(f for f in (args.config, args.speed_profile) if f is not None)]
        for plot in named:
            image_output(plot, overwrite=args.overwrite)
        check_not_inputs(named, inputs, what="plot")  # each input examined once
        twice = sorted({p for p in named if named.count(p) > 1})
        if twice:
            raise InvalidParameterError(f"--plot: several files would write {twice[0]}; give "
                                        "files with different names.")
    speeds = speed_overrides(args)
    profile = None
    if args.speed_profile is not None:
        from ..speed import SpeedProfile

        if "inner_race_hz" in speeds or "outer_race_hz" in speeds:
            raise InvalidParameterError("--speed-profile and --inner-rpm/--outer-rpm both give "
                                        "the race speeds; give one of them.")
        profile = SpeedProfile.from_csv(args.speed_profile)
    plots = {f: plot_path_for(args.plot, f, len(files)) for f in files}
    progress = show_progress(args) and len(files) > 1
    code = 0
    worst = State.OK
    with diagnose_files(files, bearing=bearing, speeds=speeds, speed=profile,
                        channel=args.channel,
                        config=config, jobs=args.jobs, scheduler=args.scheduler,
                        ordered=args.in_order, retries=args.retries,
                        point=True, diagnosis=True,
                        plot=args.plot is not None) as batch:
        for out in _bar(batch, len(files), progress):
            path = out["file"]
            if "error" in out:
                # a locked file cannot be read now: bad input to whoever named it (exit 2)
                bad = out["bad_input"] or out.get("locked", False)
                code = max(code, 2 if bad else 1)
                # said as the command line says it, in its options (text and --json)
                out = {"file": path, "error": cli_message(out["error"]), "bad_input": bad,
                       **({"locked": True} if out.get("locked") else {})}
                _print(out, args.json)
                continue
            plot_error = None
            try:
                _write_plot(out, plots.get(path), args.overwrite)
            except InvalidParameterError as exc:  # checked first, but a disk fills up
                plot_error, code = cli_message(exc), 2  # the result is printed all the same
            record = {"file": path, **out["diagnosis"]}
            if "plot" in out:
                record["plot"] = out["plot"]
            # always: a reader of the JSON finds the state whether or not --fail-on decides
            # the exit code with it (the point costs nothing more: its indicators are
            # computed for the diagnosis anyway)
            state, reasons = recording_state(RecordingPoint.from_dict(out["point"]))
            record["state"], record["state_reasons"] = str(state), reasons
            worst = max(worst, state, key=lambda s: s.rank)
            if not args.json:
                record["summary"] = out["summary"]
            _print(record, args.json)
            if plot_error is not None:
                print(one_line(f"cmtool diagnose: error: {path}: plot not written: "
                               f"{plot_error}"), file=sys.stderr, flush=True)
    if code:
        return code
    return exit_code(worst, args.fail_on)


def _bar(iterable: Any, total: int, enabled: bool) -> Any:
    if not enabled:
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, total=total, unit="file", file=sys.stderr)
