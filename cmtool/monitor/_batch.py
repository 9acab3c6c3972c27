"""Many files at once: batch diagnosis on an engine, and the trend points of a collection.

:func:`diagnose_files` runs one :class:`~cmtool.monitor._jobs.FileJob` per file
in this process, on a local process pool, or on a Dask cluster (the engines of
:mod:`cmtool._engines`), and streams the results as they complete or in input
order. :func:`collect_points` adds the incremental index and :func:`trend`
the assessment.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import _engines
from .._validation import check_callback, check_int, invalid
from ..bearing import BearingGeometry, get_bearing
from ..exceptions import InvalidParameterError
from ..speed import SpeedProfile
from ._assess import assess_trends
from ._config import TrendConfig
from ._discover import find_recordings, path_list
from ._index import TrendIndex, options_key, stamp_of
from ._jobs import FileJob, run_job
from ._point import RecordingPoint
from ._results import TrendResult

__all__ = ["BatchRun", "Collected", "collect_points", "diagnose_files", "trend"]

logger = logging.getLogger(__name__)

_PRELOAD = ("cmtool.monitor._jobs", "cmtool.diagnose")
_INDEX_EVERY_S = 30.0  # a long run saves its index this often: a killed run loses little


class BatchRun:
    """Results of :func:`diagnose_files`: iterate for one dict per file; ``close()`` stops.

    Attributes
    ----------
    engine : str
        ``'serial'``, ``'local'`` or ``'dask'``.
    n_workers : int
    """

    def __init__(self, results: Any, engine: str, n_workers: int,
                 names: Mapping[str, str]) -> None:
        self._results, self.engine, self.n_workers = results, engine, n_workers
        self._names = names

    def __iter__(self) -> Iterator[dict[str, Any]]:
        for out in self._results:  # a job's path is absolute: named back as the caller did
            yield {**out, "file": self._names.get(out["file"], out["file"])}

    def close(self) -> None:
        """Stop the pool or cancel the Dask tasks left (an owned client is closed)."""
        self._results.close()

    def __enter__(self) -> BatchRun:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _check_jobs(jobs: Any) -> int | None:
    return None if jobs is None else check_int("jobs", jobs, minimum=1)


def _check_retries(retries: Any, scheduler: Any) -> int:
    """Return ``retries`` checked: an int >= 0, and 0 unless a scheduler is given."""
    retries = check_int("retries", retries, minimum=0)
    if retries and scheduler is None:  # local workers are never retried: not ignored silently
        raise InvalidParameterError(f"retries={retries} is for scheduler runs (a task whose "
                                    "Dask worker died); local runs are not retried. Give "
                                    "scheduler= or leave retries at 0.")
    return retries


def diagnose_files(paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]], *,
                   bearing: BearingGeometry | str | None = None,
                   speeds: Mapping[str, float] | None = None,
                   speed: SpeedProfile | None = None, channel: str | None = None,
                   config: Mapping[str, Any] | None = None, jobs: int | None = None,
                   scheduler: str | Any = None, ordered: bool = False, retries: int = 0,
                   point: bool = True, diagnosis: bool = False, plot: bool = False,
                   plot_dpi: float = 100.0) -> BatchRun:
    """Diagnose many files; results stream as they complete (or in input order).

    Parameters
    ----------
    paths : path or sequence of path
        Recording files (one str or path-like object is one file); the workers
        are given them absolute (symbolic links are kept, not resolved), so that
        workers started elsewhere find them (a Dask cluster needs a shared file
        system), and each result names its file as given here.
    bearing : BearingGeometry or str, optional
        Overrides each file's bearing.
    speeds : mapping, optional
        Overrides part of each file's operating condition: ``inner_race_hz``,
        ``outer_race_hz`` [rev/s], ``radial_load`` [N].
    speed : SpeedProfile, optional
        Race speeds against time for every file (see :func:`cmtool.diagnose.diagnose`).
    channel : str, optional
        Channel to diagnose and trend.
    config : mapping, optional
        ``DiagnosisConfig.to_dict()`` values.
    jobs : int, optional
        Local worker processes; default one per core, at most one per file;
        1 runs in this process. Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address, or an existing client (left open).
    ordered : bool, optional
        Yield the results in input order instead of as they complete.
    retries : int, optional
        Extra attempts of a Dask task whose worker died (default 0); only with
        ``scheduler`` (local workers are never retried).
    point, diagnosis, plot : bool, optional
        What each result holds besides ``file``: the trend point (``point``,
        default), ``diagnosis`` and ``summary``, and the diagnosis plot as
        PNG bytes (``png``), drawn on the worker and returned, never written
        there.
    plot_dpi : float, optional

    Returns
    -------
    BatchRun
        Iterable of dicts with ``file`` (as given) and the parts asked for, or ``error``
        and ``bad_input`` for a file that failed (the others go on); a file
        locked by another process (being written) is not bad input: it has
        ``locked`` True and ``bad_input`` False (try it again later). The
        engine is started before this returns.

    Raises
    ------
    InvalidParameterError
        Bad options (``retries`` > 0 without ``scheduler`` too), an unreachable
        scheduler or workers that do not run this cmtool version; raised before
        any file is read.
    """
    n_jobs = _check_jobs(jobs)
    retries = _check_retries(retries, scheduler)
    if not isinstance(ordered, bool):
        raise invalid("ordered", "True and False", ordered)
    if scheduler is not None and not _engines.is_dask_client(scheduler):
        scheduler = _engines.normalise_address(scheduler)
    if speed is not None and not isinstance(speed, SpeedProfile):
        raise invalid("speed", "a SpeedProfile or None", type(speed).__name__)
    paths = path_list(paths)  # a str is one file, not its characters
    work = [FileJob(path=os.path.abspath(p), bearing=bearing, speeds=dict(speeds or {}),
                    speed=speed, channel=channel, config=None if config is None else dict(config),
                    point=point, diagnosis=diagnosis, plot=plot, plot_dpi=plot_dpi)
            for p in paths]
    names: dict[str, str] = {}  # the absolute path a worker reads -> the path as given
    for job, p in zip(work, paths, strict=True):
        names.setdefault(job.path, os.fspath(p))
    if scheduler is not None:
        client, owned = _engines.dask_client(scheduler)
        try:
            n_workers = _engines.check_workers(client)
            results: Any = _engines.run_dask(run_job, work, client, retries=retries,
                                             ordered=ordered, owned=owned)
        except BaseException:
            if owned:
                client.close()
            raise
        return BatchRun(results, "dask", n_workers, names)
    n_workers = _engines.local_workers(n_jobs, len(work))
    if n_workers == 1:
        return BatchRun(_engines.run_serial(run_job, work), "serial", 1, names)
    return BatchRun(_engines.run_local(run_job, work, n_workers, preload=_PRELOAD,
                                       ordered=ordered), "local", n_workers, names)


@dataclass(frozen=True, slots=True)
class Collected:
    """What :func:`collect_points` gathered.

    Attributes
    ----------
    points : tuple of RecordingPoint
    errors : mapping of str to str
        Files that could not be used, with the reason.
    skipped : mapping of str to str
        Files skipped in this run, with the reason: locked by another process
        (being written). They are not errors, nor recorded in the index, so
        that the next call reads them.
    bad_input : bool
        Whether any error is bad input (an unreadable file, missing speeds, ...)
        rather than a bug.
    analysed, reused : int
        Recordings analysed by this call, and taken from the index.
    """

    points: tuple[RecordingPoint, ...]
    errors: Mapping[str, str] = field(default_factory=dict)
    skipped: Mapping[str, str] = field(default_factory=dict)
    bad_input: bool = False
    analysed: int = 0
    reused: int = 0


def collect_points(paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]], *,
                   index: bool = True, progress: Callable[[int, int], None] | None = None,
                   **options: Any) -> Collected:
    """Return the trend points of the recordings in ``paths`` (files or folders).

    Parameters
    ----------
    paths : path or iterable of path
        Files and folders (searched recursively, see :func:`find_recordings`); one
        str or path-like object is one path.
        The points and the errors name each file as these paths do (a
        relative path stays relative).
    index : bool, optional
        Use and update the incremental index beside the data (default): only
        recordings that are new or changed since the last call are read.
    progress : callable, optional
        Called as ``progress(done, total)`` in recordings.
    **options
        ``bearing``, ``speeds``, ``channel``, ``config``, ``jobs``,
        ``scheduler``, ``retries`` of :func:`diagnose_files`.

    Returns
    -------
    Collected
    """
    check_callback("progress", progress, "progress(done, total)")
    allowed = {"bearing", "speeds", "channel", "config", "jobs", "scheduler", "retries"}
    extra = sorted(set(options) - allowed)
    if extra:
        raise TypeError(f"collect_points() got an unexpected keyword argument {extra[0]!r}")
    scheduler = options.get("scheduler")
    # checked even when the index has it all, and no engine is started
    _check_jobs(options.get("jobs"))
    _check_retries(options.get("retries", 0), scheduler)
    if options.get("bearing") is not None:
        # read once, here: the index is keyed by the geometry, so an edited bearing file
        # makes every recording be analysed again, and no worker reads the file itself
        options = {**options, "bearing": get_bearing(options["bearing"])}
    files = find_recordings(paths)  # as the user named them: the outputs name them so
    if scheduler is not None and not _engines.is_dask_client(scheduler):
        # connect now: an unreachable scheduler is an error even when the index has it all
        client = _engines.connect_dask(scheduler)
        try:
            return collect_points(files, index=index, progress=progress,
                                  **{**options, "scheduler": client})
        finally:
            client.close()
    bearing = options.get("bearing")
    key = options_key({"bearing": None if bearing is None else asdict(bearing),
                       "speeds": dict(options.get("speeds") or {}),
                       "channel": options.get("channel"),
                       "config": dict(options.get("config") or {}) or None})
    # one index per folder, however its files are named ('d/x.h5', './d/y.h5', absolute,
    # through a link to the folder: two would each save only their own entries); it is
    # named (in its warnings) as the first of them names the folder
    folder = {f: Path(os.path.realpath(os.path.dirname(os.path.abspath(f)))) for f in files}
    indexes: dict[Path, TrendIndex] = {}
    points: dict[str, RecordingPoint] = {}
    todo = []
    for f in files:
        if index and folder[f] not in indexes:
            indexes[folder[f]] = TrendIndex(Path(f).parent, key)
        cached = indexes[folder[f]].get(f) if index else None
        if cached is None:
            todo.append(f)
        else:
            points[f] = cached
    reused = len(points)
    logger.info("trend: %d recording(s), %d from the index, %d to analyse", len(files),
                reused, len(todo))
    errors: dict[str, str] = {}
    skipped: dict[str, str] = {}
    bad = False
    done = reused
    if progress is not None:
        progress(done, len(files))
    # each file's size and time before any worker reads it: the index stores them with the
    # point, so a file that changes during its analysis is analysed again by the next call
    stamps = {f: stamp_of(f) for f in todo} if index else {}
    last_save = time.monotonic()
    try:
        if todo:
            with diagnose_files(todo, point=True, **options) as run:
                for out in run:
                    if time.monotonic() - last_save > _INDEX_EVERY_S:
                        for idx in indexes.values():
                            idx.save()
                        last_save = time.monotonic()
                    done += 1
                    path = out["file"]
                    if out.get("locked"):  # being written: read next time
                        skipped[path] = out["error"]
                        logger.info("%s: %s; skipped in this run", path, out["error"])
                    elif "error" in out:
                        errors[path] = out["error"]
                        bad = bad or out["bad_input"]
                    else:
                        point = RecordingPoint.from_dict({**out["point"], "file": path})
                        points[path] = point
                        if index:
                            indexes[folder[path]].put(path, point, stamps.get(path))
                    if progress is not None:
                        progress(done, len(files))
    finally:  # what was analysed is kept, even when interrupted
        for idx in indexes.values():
            idx.save()
    ordered = tuple(points[f] for f in files if f in points)
    return Collected(points=ordered, errors=errors, skipped=skipped, bad_input=bad,
                     analysed=len(todo), reused=reused)


def trend(paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
          config: TrendConfig | None = None, *, index: bool = True,
          progress: Callable[[int, int], None] | None = None, **options: Any) -> TrendResult:
    """Trend the recordings of ``paths``: :func:`collect_points`, then :func:`assess_trends`.

    Parameters
    ----------
    paths : path or iterable of path
        Files and folders; one str or path-like object is one path.
    config : TrendConfig, optional
        Baseline and alarm levels.
    index : bool, optional
        Use the incremental index (default).
    progress : callable, optional
        ``progress(done, total)`` in recordings.
    **options
        Diagnosis and engine options of :func:`diagnose_files`.

    Returns
    -------
    TrendResult
        With the files that could not be used in ``errors``, those locked by
        another process (being written) in ``skipped``, and ``options`` (for
        :func:`~cmtool.monitor.build_report`).
    """
    collected = collect_points(paths, index=index, progress=progress, **options)
    result = assess_trends(collected.points, config, errors=collected.errors,
                           skipped=collected.skipped)
    return replace(result, options=options)
