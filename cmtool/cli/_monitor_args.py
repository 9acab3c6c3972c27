"""Arguments shared by ``cmtool trend`` and ``cmtool report`` (and ``diagnose --fail-on``)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..recording import one_line
from ._common import add_bearing_arguments, bounded_int, cli_message, show_progress

__all__ = [
    "add_engine_arguments",
    "collect_and_assess",
    "check_scheduler",
    "nothing_read",
    "add_fail_on",
    "add_history_arguments",
    "check_outputs_not_inputs",
    "diagnosis_options",
    "exit_code",
    "find_inputs",
    "history_exit_code",
    "progress_bar",
    "refuse_jobs_with_scheduler",
    "speed_overrides",
    "TREND_CONFIG_KEYS",
    "trend_config",
]

_STATES = ("warning", "alarm")


def add_fail_on(p: argparse.ArgumentParser) -> None:
    """Add ``--fail-on warning|alarm``."""
    p.add_argument("--fail-on", choices=_STATES, default=None,
                   help="exit with code 1 when a state reaches this level (0 below it, "
                        "2 on bad input)")


def add_engine_arguments(p: argparse.ArgumentParser, *, jobs: bool = True) -> None:
    """Add ``--jobs``, ``--scheduler`` and ``--retries``."""
    if jobs:
        p.add_argument("--jobs", type=bounded_int(1), default=None, metavar="N",
                       help="parallel local worker processes (default: one per CPU, at most "
                            "one per file; 1 runs in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run on the Dask cluster at ADDRESS ([tcp://]HOST:PORT); the workers "
                        "need this cmtool version and the files at the same absolute paths")
    p.add_argument("--retries", type=bounded_int(0), default=0, metavar="N",
                   help="with --scheduler, retry a task whose worker died N times "
                        "(default 0)")


#: The fields of :class:`cmtool.monitor.TrendConfig`, the keys of a ``--levels`` file, for
#: its help: importing cmtool.monitor (scipy, numba) to build the parser would slow every
#: command's start-up; a test holds the two equal.
TREND_CONFIG_KEYS = ("baseline_count", "rise_db", "severity_states", "min_confidence", "latch",
                     "machine_class", "zone_boundaries_mm_s")


def add_history_arguments(p: argparse.ArgumentParser) -> None:
    """Add the inputs, the diagnosis overrides and the trend levels of trend/report."""
    p.add_argument("paths", nargs="+", metavar="FILES_OR_DIRS",
                   help="recordings, or folders searched recursively for *.h5 recordings")
    p.add_argument("--baseline", type=bounded_int(1), default=None, metavar="N",
                   help="baseline: median of the first N recordings of each asset that are "
                        "not faulty (default 10)")
    p.add_argument("--machine-class", choices=("I", "II", "III", "IV"), default=None,
                   help="ISO 10816-1 machine class: adds the velocity zones (C: warning, "
                        "D: alarm); replaces the zones of --levels (machine_class and "
                        "zone_boundaries_mm_s)")
    p.add_argument("--levels", metavar="TOML", default=None,
                   help=f"trend configuration file ({', '.join(TREND_CONFIG_KEYS)}; see "
                        "docs/monitoring.md); --baseline and --machine-class override it")
    p.add_argument("--no-index", action="store_true",
                   help="read every recording, ignoring and not updating the index beside "
                        "the data")
    add_bearing_arguments(p, required=False)
    p.add_argument("--channel", metavar="NAME", default=None,
                   help="channel to diagnose and trend (default: the first acceleration "
                        "channel for the trend, all of them for the diagnosis)")
    p.add_argument("--config", metavar="TOML", default=None,
                   help="diagnosis configuration file (keys of DiagnosisConfig)")
    add_engine_arguments(p)
    add_fail_on(p)


def refuse_jobs_with_scheduler(args: argparse.Namespace) -> None:
    """Raise if ``--jobs`` is given with ``--scheduler``: it would be silently ignored."""
    if getattr(args, "jobs", None) is not None and getattr(args, "scheduler", None) is not None:
        from ..exceptions import InvalidParameterError

        raise InvalidParameterError(f"--jobs {args.jobs} is for local runs; with --scheduler "
                                    "the cluster's workers run the tasks. Drop one of them.")


def check_scheduler(args: argparse.Namespace) -> None:
    """Fail at once on a scheduler address nobody listens at, before any heavy import.

    ``--retries N`` (N > 0) without ``--scheduler`` is a usage error: local
    workers are never retried, so it would be silently ignored; so is ``--jobs``
    with ``--scheduler``, whose workers are the cluster's.
    """
    refuse_jobs_with_scheduler(args)
    if getattr(args, "retries", 0) and getattr(args, "scheduler", None) is None:
        from ..exceptions import InvalidParameterError

        raise InvalidParameterError(f"--retries {args.retries} is for --scheduler runs (a "
                                    "task whose Dask worker died); local runs are not "
                                    "retried. Give --scheduler or drop --retries.")
    if getattr(args, "scheduler", None) is not None:
        from .._engines import probe_scheduler

        probe_scheduler(args.scheduler)


def find_inputs(args: argparse.Namespace) -> list[str]:
    """Return the recordings that ``args.paths`` name, found once for a whole command.

    :func:`check_outputs_not_inputs` checks the outputs against them and
    :func:`collect_and_assess` collects them, so folders are walked once.

    Raises
    ------
    RecordingError
        If ``args.paths`` holds a missing path or no recording.
    """
    from ..monitor import find_recordings

    return find_recordings(args.paths)


def check_outputs_not_inputs(args: argparse.Namespace, recordings: list[str],
                             outputs: list[Any], what: str) -> None:
    """Refuse an output of trend/report that is one of the files it reads.

    The inputs are ``recordings`` (:func:`find_inputs`) and the ``--levels``
    and ``--config`` files; see :func:`cmtool._atomic.check_not_inputs`, which
    examines each input once whatever the number of outputs.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line: ``levels`` and ``config``.
    recordings : list of str
        The recordings the command reads, from :func:`find_inputs`.
    outputs : list of path-like
        The files the command would write.
    what : str
        What they hold, for the message ("write the <what> to another name").

    Returns
    -------
    None

    Raises
    ------
    InvalidParameterError
        If an output is the same file as an input (by any name or link).
    """
    from .._atomic import check_not_inputs

    inputs = [*recordings, *(f for f in (args.levels, args.config) if f is not None)]
    check_not_inputs(outputs, inputs, what=what)


def trend_config(args: argparse.Namespace) -> Any:
    """Return the TrendConfig of ``--levels``, ``--baseline`` and ``--machine-class``.

    The options override the file: ``--machine-class`` replaces its zones whole, the
    class it names and the explicit ``zone_boundaries_mm_s``, which would otherwise be
    used instead of the class (``TrendConfig.zone_boundaries``).
    """
    from ..monitor import TrendConfig

    config = TrendConfig.from_toml(args.levels) if args.levels is not None \
        else TrendConfig()
    changes: dict[str, Any] = {}
    if args.baseline is not None:
        changes["baseline_count"] = args.baseline
    if args.machine_class is not None:
        changes["machine_class"] = args.machine_class
        changes["zone_boundaries_mm_s"] = None
    return config.replace(**changes) if changes else config


def speed_overrides(args: argparse.Namespace) -> dict[str, float]:
    """Return the speeds and load given on the command line in SI (rev/s, N): rpm ends here."""
    speeds: dict[str, float] = {}
    if args.inner_rpm is not None:
        speeds["inner_race_hz"] = args.inner_rpm / 60.0
    if args.outer_rpm is not None:
        speeds["outer_race_hz"] = args.outer_rpm / 60.0
    if args.load_n is not None:
        speeds["radial_load"] = args.load_n
    return speeds


def diagnosis_options(args: argparse.Namespace) -> dict[str, Any]:
    """Return the diagnosis and engine options of :func:`cmtool.monitor.diagnose_files`.

    Speeds given in rpm become SI here (rev/s); the job completes them from
    each file's own operating condition.
    """
    from ..diagnose import DiagnosisConfig

    speeds = speed_overrides(args)
    if args.bearing is not None:
        from ..bearing import get_bearing

        get_bearing(args.bearing)  # a bad name fails now, not once per file
    config = DiagnosisConfig.from_toml(args.config).to_dict() \
        if args.config is not None else None
    return {"bearing": args.bearing, "speeds": speeds, "channel": args.channel,
            "config": config, "jobs": getattr(args, "jobs", None),
            "scheduler": args.scheduler, "retries": args.retries}


def collect_and_assess(args: argparse.Namespace, recordings: list[str]
                       ) -> tuple[Any, Any, dict[str, Any]]:
    """Collect the points of ``recordings`` (with a progress bar) and assess them.

    ``recordings`` are those :func:`find_inputs` found in ``args.paths``: the
    folders are not walked again.

    Returns ``(collected, result, options)``; the files that could not be used
    are reported on stderr, one line each, and so are those skipped because
    another process holds them open for writing (a warning, not bad input).
    """
    from ..monitor import assess_trends, collect_points

    config = trend_config(args)
    options = diagnosis_options(args)
    bar = progress_bar(args)
    try:
        collected = collect_points(recordings, index=not args.no_index, progress=bar,
                                   **options)
    finally:
        bar.close()
    # said as the command line says it, in its options: on stderr and in the report's list
    errors = {file: cli_message(error) for file, error in collected.errors.items()}
    result = assess_trends(collected.points, config, errors=errors, skipped=collected.skipped)
    for file, error in errors.items():
        print(one_line(f"cmtool {args.command}: error: {file}: {error}"), file=sys.stderr)
    for file, reason in collected.skipped.items():  # being written: not an error
        print(one_line(f"cmtool {args.command}: warning: {file}: skipped in this run (the "
                       f"next run reads it): {reason}"), file=sys.stderr)
    return collected, result, options


def nothing_read(args: argparse.Namespace, collected: Any, outputs: list[Any]) -> int | None:
    """Refuse to write ``outputs`` when no recording could be read; return the exit code.

    An empty report or a CSV of its header alone would replace a good one ("nothing
    already written is lost"), so none is written and one line says so: an error (exit 2)
    when recordings failed, a warning (the usual exit code) when they were only skipped
    (being written). Returns None when there are points, or no output to withhold.
    """
    if collected.points or not outputs:
        return None
    named = ", ".join(repr(str(o)) for o in outputs)
    if collected.errors:
        print(one_line(f"cmtool {args.command}: error: no recording could be read "
                       f"({len(collected.errors)} failed); {named} not written."),
              file=sys.stderr)
        return history_exit_code("ok", None, collected)
    print(one_line(f"cmtool {args.command}: warning: no recording could be read in this run "
                   f"({len(collected.skipped)} skipped); {named} not written."), file=sys.stderr)
    return history_exit_code("ok", args.fail_on, collected)


def history_exit_code(state: Any, fail_on: str | None, collected: Any) -> int:
    """Return the exit code of trend and report: that of ``diagnose`` for the same failures.

    2 when a recording failed on bad input; else 1 when one failed on an internal
    error (a bug, reported with its exception type: nothing to fix in the input, but the
    trend lacks it); else :func:`exit_code` of ``state``. Whatever outputs were asked for.
    """
    if collected.bad_input:
        return 2
    if collected.errors:
        return 1
    return exit_code(state, fail_on)


def exit_code(state: Any, fail_on: str | None) -> int:
    """1 when ``state`` reaches ``fail_on``, else 0 (bad input is the caller's: 2)."""
    if fail_on is None:
        return 0
    from ..monitor import State

    return 1 if State(state).rank >= State(fail_on).rank else 0


class _Bar:
    """A tqdm bar on a terminal when tqdm is installed (see ``show_progress``)."""

    def __init__(self, args: argparse.Namespace, unit: str) -> None:
        self._bar: Any = None
        self._enabled = show_progress(args)
        self._unit = unit

    def __call__(self, done: int, total: int) -> None:
        if not self._enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, unit=self._unit, file=sys.stderr,
                             dynamic_ncols=True)
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def progress_bar(args: argparse.Namespace, unit: str = "rec") -> _Bar:
    """Return a ``progress(done, total)`` callable that draws a bar when it should."""
    return _Bar(args, unit)
