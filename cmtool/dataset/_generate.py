"""Generate a dataset: plan, resume, compute the missing shards, publish labels and manifest."""

from __future__ import annotations

import contextlib
import csv
import hashlib
import logging
import multiprocessing
import secrets
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

import cmtool

from .. import _engines
from .._atomic import PART_SUFFIX, publish_guard, write_bytes_atomic
from .._validation import check_callback
from ..bearing import BearingGeometry
from ..exceptions import InvalidParameterError, RecordingError
from ._manifest import read_manifest
from ._output import (
    FEATURES,
    LABELS,
    MANIFEST,
    RunLock,
    check_free_space,
    check_out_dir,
    check_parent,
    remove_run_parts,
)
from ._shards import (
    INT_COLUMNS,
    LABEL_COLUMNS,
    SCHEMA_VERSION,
    STR_COLUMNS,
    file_sha256,
    json_bytes,
    label_row,
    labels_csv,
    read_shard,
    shard_name,
    write_shard,
)
from ._spec import DatasetSpec, Sample, load_spec

__all__ = ["DatasetResult", "generate_dataset", "read_labels", "verify_dataset"]

# the index cmtool trend keeps in a folder of recordings (cmtool.monitor's INDEX_NAME;
# named here, as the dataset layer sits below the monitor)
TREND_INDEX = ".cmtool-trend-index.json"

logger = logging.getLogger(__name__)


def _version() -> str:
    """Return the version of cmtool, recorded in every shard and the manifest."""
    return cmtool.__version__


_MANIFEST_EVERY_S = 2.0  # shards found on disk but not yet in the manifest are verified
_HISTORY_TEXT = ("asset", "measurement_point", "start_time", "file")  # text label columns


@dataclass(frozen=True, slots=True, kw_only=True)
class DatasetResult:
    """What :func:`generate_dataset` did.

    Attributes
    ----------
    out_dir : Path
    n_samples, n_shards : int
    computed_shards : tuple of str
        Shards simulated by this run.
    computed_samples : int
        Samples simulated by this run.
    reused_shards : tuple of str
        Complete shards of an earlier run, checked and kept (``resume=True``).
    elapsed_s : float
        Wall time of the run [s].
    busy_s : float
        Time the workers spent computing shards, summed over workers [s];
        ``elapsed_s * n_workers - busy_s`` is start-up and idle time.
    cpu_s : float
        CPU time of the workers on those shards [s]; below ``busy_s`` when the
        machine is shared with other work.
    engine : str
        ``'serial'``, ``'local'`` (process pool) or ``'dask'``.
    n_workers : int
        Worker processes (for Dask, those connected when the run started).
    manifest : dict
        The manifest as written.
    """

    out_dir: Path
    n_samples: int
    n_shards: int
    computed_shards: tuple[str, ...]
    computed_samples: int
    reused_shards: tuple[str, ...]
    elapsed_s: float
    busy_s: float
    cpu_s: float
    engine: str
    n_workers: int
    manifest: dict = field(repr=False)

    @property
    def samples_per_second(self) -> float:
        """Samples simulated by this run per second of wall time."""
        if self.elapsed_s <= 0:
            return 0.0
        return self.computed_samples / self.elapsed_s

    @property
    def labels_path(self) -> Path:
        """The labels table (CSV)."""
        return self.out_dir / LABELS

    @property
    def manifest_path(self) -> Path:
        """The manifest (JSON)."""
        return self.out_dir / MANIFEST


@dataclass(frozen=True, slots=True)
class _Job:
    """Everything a worker needs for one shard or history batch (picklable, no open handles)."""

    out_dir: str
    shard: int
    samples: tuple[Sample, ...]
    bearings: Mapping[str, BearingGeometry]
    duration: float
    fs: float
    dtype: str
    compression: str
    features: bool
    header: Mapping[str, Any]
    noise_rms: float = 0.0  # histories: the background added to every recording [m/s^2]
    run: str = ""  # the run's token, which a stopped Dask run tells its workers


# Worker side, per process: the tokens of the Dask runs stopped early. A cancelled task
# that is running goes on (Dask cannot end it); its writes are published under the lock
# only while its run is not among these, so nothing of it appears once the run is stopped.
_STOPPED_RUNS: set[str] = set()
_STOP_LOCK = threading.Lock()


def _stop_run(run: str) -> None:
    """Worker side: no file of ``run`` is published from now on (one being renamed, first)."""
    with _STOP_LOCK:
        _STOPPED_RUNS.add(run)


@contextlib.contextmanager
def _unless_stopped(run: str) -> Iterator[None]:
    with _STOP_LOCK:
        if run in _STOPPED_RUNS:
            raise InvalidParameterError("The dataset run was stopped; this task's file is "
                                        "not published.")
        yield


def _stop_dask_run(client: Any, run: str) -> None:
    """Tell every Dask worker that ``run`` is stopped; return once none publishes for it."""
    try:
        client.run(_stop_run, run)
    except Exception as exc:  # the run is already stopping: say so, go on
        logger.warning("cannot tell the Dask workers that the run stopped (%s: %s); a "
                       "cancelled task may still write a file of it (--resume checks it)",
                       type(exc).__name__, exc)


def _build_shard(job: _Job) -> dict[str, Any]:
    """Worker side: simulate one shard into its final file; return its checksum."""
    from ._simulate import simulate_sample

    start = time.perf_counter()
    cpu = time.process_time()
    path = Path(job.out_dir) / shard_name(job.shard)

    def one(sample: Sample) -> Any:
        return simulate_sample(sample, job.bearings[sample.bearing], duration=job.duration,
                               fs=job.fs)

    features = _feature_function() if job.features else None
    with publish_guard(lambda: _unless_stopped(job.run)):
        write_shard(path, job.samples, one, header=job.header, dtype=job.dtype,
                    compression=job.compression, features=features)
    return {"shard": job.shard, "name": path.name, "sha256": file_sha256(path),
            "bytes": path.stat().st_size, "seconds": time.perf_counter() - start,
            "cpu_seconds": time.process_time() - cpu}


def _feature_function() -> Callable[[Any], Mapping[str, float]]:
    from ._features import sample_features

    return sample_features


def _manifest(spec: DatasetSpec, shards: Mapping[str, Mapping[str, Any]], *,
              complete: bool, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    out = {
        "format": "cmtool-dataset",
        "schema": SCHEMA_VERSION,
        "cmtool_version": _version(),
        "name": spec.name,
        "spec": spec.source,
        "spec_sha256": spec.digest,
        "seed": spec.seed,
        "n_samples": spec.n_samples,
        "n_shards": spec.n_shards,
        "samples_per_shard": spec.samples_per_shard,
        "fs_hz": spec.fs,
        "duration_s": spec.duration,
        "dtype": spec.dtype,
        "label_columns": list(LABEL_COLUMNS),
        "shards": {k: dict(shards[k]) for k in sorted(shards)},
        "complete": complete,
    }
    if spec.history is not None:  # from the first write: an interrupted run is read by batch
        out["history"] = {"assets": [a.name for a in spec.history.assets],
                          "count": spec.history.count}
    if extra:
        out.update(extra)
    return out


def _shard_header(spec: DatasetSpec, shard: int) -> dict[str, Any]:
    return {
        "cmtool_dataset_schema": SCHEMA_VERSION,
        "cmtool_version": _version(),
        "spec_sha256": spec.digest,
        "shard": shard,
        "first_id": shard * spec.samples_per_shard,
        "fs": spec.fs,
        "duration_s": spec.duration,
    }


def _check_existing_shard(spec: DatasetSpec, shard: int, path: Path) -> bool:
    """Tell whether an unrecorded shard file is this spec's shard, whole.

    Such a shard was finished after the manifest's last update, so there is no
    checksum to compare it with. What is checked instead, for about the cost of
    one sample: the header and every label are the spec's; the signals have the
    spec's shape and type and each sample decodes to finite values (a truncated
    or damaged compressed chunk fails there); the features are there exactly
    when the spec asks for them; and the first sample is bit for bit a fresh
    simulation of it (its seed alone decides it). Damage to another sample
    that leaves it finite is not seen: it would take recomputing the shard.
    """
    samples = spec.shard_samples(shard)
    try:
        data = read_shard(path, signals=False)
        attrs = data.attrs
        expected_attrs = {**_shard_header(spec, shard), "n_samples": len(samples)}
        if attrs.get("spec_sha256") not in spec.digests or any(
                attrs.get(k) != v for k, v in expected_attrs.items() if k != "spec_sha256"):
            return False
        for col, values in _label_columns_of(samples).items():
            have = data.labels.get(col)
            if have is None or len(have) != len(values) or any(
                    a != b for a, b in zip(have.tolist(), values, strict=True)):
                return False
        if bool(data.features) != spec.features:
            return False
        with h5py.File(path, "r") as f:
            ds = f["signals"]
            if ds.ndim != 3 or ds.shape[0] != len(samples) or ds.shape[2] != spec.n_time \
                    or ds.dtype != np.dtype(spec.dtype):
                return False
            for j in range(len(samples)):  # one sample in memory at a time, as written
                x = ds[j]
                if not np.all(np.isfinite(x)):
                    return False
                if j == 0:
                    first = x
        return _resimulates(spec, samples[0], first)
    except (RecordingError, OSError, KeyError, ValueError, TypeError):
        return False


def _label_columns_of(samples: Sequence[Sample]) -> dict[str, list[Any]]:
    rows = [label_row(s) for s in samples]
    return {col: [row[col] for row in rows] for col in LABEL_COLUMNS}


def _resimulates(spec: DatasetSpec, sample: Sample, stored: np.ndarray) -> bool:
    """Tell whether ``stored`` is what simulating ``sample`` writes, bit for bit."""
    if spec.history is not None:  # with its background, as write_history_batch writes it
        from ._history import _recording

        rec = _recording(sample, spec.bearings[sample.bearing], duration=spec.duration,
                         fs=spec.fs, noise_rms=spec.history.noise_rms_m_s2, dtype=spec.dtype)
    else:
        from ._simulate import simulate_sample

        rec = simulate_sample(sample, spec.bearings[sample.bearing], duration=spec.duration,
                              fs=spec.fs)
    fresh = rec.data.astype(spec.dtype, copy=False)
    return fresh.shape == stored.shape and fresh.tobytes() == stored.tobytes()


def _check_disk(spec: DatasetSpec, out: Path, kept: Mapping[str, Any]) -> None:
    """Refuse, before the manifest is written, shards that cannot fit on the disk of ``out``."""
    unit = batch_name if spec.history is not None else shard_name  # the keys of ``kept``
    todo = sum(len(spec.shard_samples(s)) for s in range(spec.n_shards) if unit(s) not in kept)
    check_free_space(out, todo, spec.n_time, spec.dtype)


def _prepare_out_dir(spec: DatasetSpec, out: Path, resume: bool, lock: RunLock
                     ) -> dict[str, dict[str, Any]]:
    """Lock ``out`` and check it against the spec; return the complete shards to keep."""
    manifest_path = out / MANIFEST
    if not out.exists():
        out.mkdir()  # not its parents: check_parent refused a missing one
        lock.acquire(out)
        return {}
    lock.acquire(out)  # before anything in it is deleted: another run may be writing it
    check_out_dir(out, resume)  # again: the folder may have changed since load_spec
    entries = list(out.iterdir())
    if not manifest_path.exists():
        old: dict[str, Any] = {"shards": {}}
    else:
        try:
            old = read_manifest(manifest_path)
        except (OSError, ValueError) as exc:
            raise InvalidParameterError(
                f"Cannot read the dataset manifest {str(manifest_path)!r}: {exc}") from None
        if old["spec_sha256"] not in spec.digests:
            raise InvalidParameterError(
                f"The dataset in {str(out)!r} was made from another spec (its spec_sha256 "
                "differs); resume it with the same spec, or choose another folder."
            )
        if old["cmtool_version"] != _version():
            raise InvalidParameterError(
                f"The dataset in {str(out)!r} was made by cmtool "
                f"{old['cmtool_version']!r}, this is {_version()!r}; signals could "
                "differ, so resume it with that version or start a new folder."
            )
    for p in entries:  # leftovers of an interrupted run: never final names
        if p.name.endswith(PART_SUFFIX):
            with contextlib.suppress(OSError):
                p.unlink()
    recorded = old["shards"]
    if spec.history is not None:
        return _check_kept(spec, out, _keep_batches(spec, out, recorded))
    keep: dict[str, dict[str, Any]] = {}
    for shard in range(spec.n_shards):
        name = shard_name(shard)
        path = out / name
        if not path.exists():
            continue
        if not path.is_file():  # hashing a FIFO would block; a folder is not ours to delete
            raise InvalidParameterError(
                f"{str(path)!r} is not a regular file, so it is no shard of this dataset; "
                "move it away, then resume.")
        sha = file_sha256(path)
        entry = recorded.get(name)
        if (entry is not None and entry["sha256"] == sha) or \
                (entry is None and _check_existing_shard(spec, shard, path)):
            # the counts from the spec, not the manifest: it is checked for types only
            keep[name] = _shard_entry(spec, shard, sha, path.stat().st_size)
        else:
            logger.warning("shard %s fails its checksum; recomputing it", name)
            path.unlink()
    return _check_kept(spec, out, keep)


def _check_kept(spec: DatasetSpec, out: Path, keep: dict[str, dict[str, Any]]
                ) -> dict[str, dict[str, Any]]:
    """Return ``keep`` if its first sample is what the spec simulates now, else refuse.

    The spec's digest covers its text, not the files it names: a bearing file
    edited since the earlier run leaves the digest as it was, and the shards
    computed now would join shards of the old geometry. One sample's
    simulation (the first kept one) tells the two apart.
    """
    if not keep:
        return keep
    name = next(iter(keep))
    index = int(keep[name]["first_id"])
    sample = spec.samples[index]
    if spec.history is not None:
        from ._history import recording_path

        path = out / recording_path(sample)
        with h5py.File(path, "r") as f:
            stored = f["data"][...]
    else:
        path = out / name
        with h5py.File(path, "r") as f:
            stored = f["signals"][0]
    if not _resimulates(spec, sample, stored):
        raise InvalidParameterError(
            f"{str(path)!r}, kept from the earlier run, is not what this spec simulates now "
            "(a bearing file it names changed since?); resume with the files of that run, "
            "or start a new folder.")
    return keep


def _shard_entry(spec: DatasetSpec, shard: int, sha: str, size: int) -> dict[str, Any]:
    samples = spec.shard_samples(shard)
    return {"sha256": sha, "bytes": size, "first_id": samples[0].index,
            "n_samples": len(samples)}


def batch_name(index: int) -> str:
    """Name of batch ``index`` of a history (its recordings are written together)."""
    return f"batch-{index:05d}"


def _keep_batches(spec: DatasetSpec, out: Path, recorded: Mapping[str, Any]
                  ) -> dict[str, dict[str, Any]]:
    """Return the batches of an earlier history run whose every file matches its checksum.

    Hidden temporary files left in the asset folders are removed; a batch
    with a missing or changed file, or whose recorded files are not its
    recordings, is computed again (its files rewritten).
    """
    for folder in {out / a.name for a in spec.history.assets}:
        if folder.is_dir():
            for p in folder.iterdir():
                if p.name.startswith(".") and p.name.endswith(PART_SUFFIX):
                    with contextlib.suppress(OSError):
                        p.unlink()
    from ._history import recording_path

    keep = {}
    for index in range(spec.n_shards):  # the spec's batches only, whatever else is recorded
        name = batch_name(index)
        if name not in recorded:
            continue
        samples = spec.shard_samples(index)
        files = recorded[name]["files"]
        # every recording of the batch, each matching its checksum; the counts from the spec
        if set(files) == {recording_path(s) for s in samples} and not any(
                _check_file(out, rel, f["sha256"]) for rel, f in files.items()):
            keep[name] = {"files": dict(files), "first_id": samples[0].index,
                          "n_samples": len(samples)}
        else:
            logger.warning("batch %s is incomplete or changed; recomputing it", name)
    return keep


def _entry(spec: DatasetSpec, res: Mapping[str, Any]) -> dict[str, Any]:
    """Manifest entry of a finished shard, or of a finished batch of a history."""
    if spec.history is None:
        return _shard_entry(spec, res["shard"], res["sha256"], res["bytes"])
    samples = spec.shard_samples(res["shard"])
    return {"files": dict(sorted(res["files"].items())), "first_id": samples[0].index,
            "n_samples": len(samples)}


def _build_batch(job: _Job) -> dict[str, Any]:
    """Worker side: simulate and write one batch of history recordings."""
    from ._history import write_history_batch

    with publish_guard(lambda: _unless_stopped(job.run)):
        res = write_history_batch(job.out_dir, job.samples, job.bearings,
                                  duration=job.duration, fs=job.fs, noise_rms=job.noise_rms,
                                  dtype=job.dtype)
    return {"shard": job.shard, "name": batch_name(job.shard), **res}


def generate_dataset(spec: DatasetSpec | str | Path | Mapping[str, Any],
                     out_dir: str | Path, *, jobs: int | None = None,
                     scheduler: str | Any = None, resume: bool = False,
                     progress: Callable[[int, int], None] | None = None) -> DatasetResult:
    """Simulate the samples of ``spec`` into HDF5 shards, a labels table and a manifest.

    Parameters
    ----------
    spec : DatasetSpec, path or mapping
        The spec, or what :func:`load_spec` reads. It is checked completely
        before anything is written.
    out_dir : str or Path
        Output folder: new, empty, or (with ``resume``) an earlier run of the
        same spec. With a Dask cluster the workers must see it at the same path.
    jobs : int, optional
        Local worker processes; default the CPUs this process may use. 1 runs in this
        process. Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        Address of a Dask distributed scheduler (``'tcp://host:port'``) to run
        on instead of local processes, or an existing ``distributed.Client``
        (used as it is and left open). The workers must run this cmtool
        version and see ``out_dir`` at the same path.
    resume : bool, optional
        Complete an interrupted run: shards that match the manifest checksums
        (or, written after its last update, this spec's ids) are kept and only
        the missing ones are computed.
    progress : callable, optional
        Called as ``progress(done, total)`` in samples, when the run starts and
        after each shard.

    Returns
    -------
    DatasetResult

    Raises
    ------
    InvalidParameterError
        For a bad spec, an output folder that holds something else, or a
        scheduler that cannot be reached.

    Notes
    -----
    Sample ``i`` is simulated with ``np.random.default_rng(seed_i)``, where
    ``seed_i`` comes from ``np.random.SeedSequence(master_seed, spawn_key=(i,))``,
    so the signals are bit-identical whatever the engine and number of workers.
    Each shard is written under a hidden ``.part`` name and renamed when
    complete, so an interrupted run (even by ``kill -9``) leaves only complete
    shards under their final names.
    """
    check_callback("progress", progress, "progress(done, total)")
    if isinstance(out_dir, str) and not out_dir:  # as a Path, "" would be the working folder
        raise InvalidParameterError(f"The output folder is {out_dir!r}: name a folder.")
    out = Path(out_dir).resolve()
    if not isinstance(spec, DatasetSpec):  # the folder and size: before its plan is laid out
        spec = load_spec(spec, out_dir=out, resume=resume)
    check_parent(out)
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InvalidParameterError(
            f"Invalid value for the 'jobs' parameter. Allowed values are integers "
            f">= 1, but got {jobs!r} instead."
        )
    if scheduler is not None and not _engines.is_dask_client(scheduler):
        scheduler = _engines.normalise_address(scheduler)
    lock = RunLock()
    try:
        return _generate(spec, out, jobs, scheduler, resume, progress, lock)
    finally:
        lock.release()


def _generate(spec: DatasetSpec, out: Path, jobs: int | None, scheduler: Any, resume: bool,
              progress: Callable[[int, int], None] | None, lock: RunLock) -> DatasetResult:
    """Run :func:`generate_dataset` on checked arguments; ``lock`` is released by the caller."""
    start = time.perf_counter()
    client, owned = (None, False) if scheduler is None else _engines.dask_client(scheduler)
    prepared = False
    results: Any = None
    run = secrets.token_hex(8)
    try:
        if client is not None:
            _engines.check_workers(client)
        if not out.exists():  # refused before the folder is made
            _check_disk(spec, out, {})
        done_shards = _prepare_out_dir(spec, out, resume, lock)
        prepared = True
        _check_disk(spec, out, done_shards)  # before the manifest is written
        results, engine, n_workers = _start(spec, out, done_shards, jobs, client, owned, run)
        # the pool's processes: ended without their clean-up when the run stops early
        workers = {p.pid for p in multiprocessing.active_children()} \
            if engine == "local" else set()
    except BaseException:
        # the pool had started: stop it now, not once the traceback holding it is freed
        if results is not None:
            try:
                if client is not None:
                    _stop_dask_run(client, run)
            finally:
                with contextlib.suppress(Exception):
                    results.close()
        if owned:
            client.close()
        if prepared:
            # stopped while the jobs were handed to a pool (Ctrl-C): it ended its workers
            # before they were known here, and each left the .part file it was writing
            with contextlib.suppress(Exception):
                _remove_worker_parts(spec, out, done_shards, None)
        raise
    reused = tuple(sorted(done_shards))
    total = spec.n_samples
    done = sum(int(e["n_samples"]) for e in done_shards.values())
    computed = []
    busy = cpu_total = 0.0
    stopped = True
    try:
        if progress is not None:
            progress(done, total)
        last_write = time.monotonic()
        for res in results:
            name = res["name"]
            done_shards[name] = _entry(spec, res)
            computed.append(name)
            busy += res["seconds"]
            cpu_total += res["cpu_seconds"]
            done += done_shards[name]["n_samples"]
            logger.debug("shard %s done in %.2f s", name, res["seconds"])
            if progress is not None:
                progress(done, total)
            if time.monotonic() - last_write > _MANIFEST_EVERY_S:
                write_bytes_atomic(out / MANIFEST,
                                   json_bytes(_manifest(spec, done_shards, complete=False)),
                                   overwrite=True)
                last_write = time.monotonic()
        stopped = False
    finally:
        try:
            if stopped and engine == "dask":  # before its client is closed
                _stop_dask_run(client, run)
        finally:  # a second Ctrl-C meanwhile: the pool or the tasks are stopped all the same
            results.close()  # stops the pool, or cancels the Dask tasks (closes an owned client)
        if engine == "dask":  # a cancelled task still running: removing its file stops it
            workers = results.worker_pids
        if stopped and workers:  # interrupted, or failed: the ended workers' files
            _remove_worker_parts(spec, out, done_shards, workers)
        if computed:  # what finished is on record, even when interrupted
            with contextlib.suppress(OSError):
                write_bytes_atomic(out / MANIFEST, json_bytes(
                    _manifest(spec, done_shards, complete=False)), overwrite=True)

    extra = _write_tables(spec, out)
    manifest = _manifest(spec, done_shards, complete=True, extra=extra)
    write_bytes_atomic(out / MANIFEST, json_bytes(manifest), overwrite=True)
    elapsed = time.perf_counter() - start
    logger.info("dataset %r complete in %.1f s (%d shard(s) computed, %d reused)",
                spec.name, elapsed, len(computed), len(reused))
    return DatasetResult(out_dir=out, n_samples=total, n_shards=spec.n_shards,
                         computed_shards=tuple(sorted(computed)),
                         computed_samples=sum(done_shards[n]["n_samples"] for n in computed),
                         reused_shards=reused,
                         elapsed_s=elapsed, busy_s=busy, cpu_s=cpu_total,
                         engine=engine, n_workers=n_workers,
                         manifest=manifest)


def _start(spec: DatasetSpec, out: Path, done_shards: Mapping[str, Any], jobs: int | None,
           client: Any, owned: bool, run: str) -> tuple[Any, str, int]:
    """Write the first manifest and start the missing shards; return (results, engine, n)."""
    write_bytes_atomic(out / MANIFEST, json_bytes(_manifest(spec, done_shards, complete=False)),
                       overwrite=True)

    unit = batch_name if spec.history is not None else shard_name
    todo = [s for s in range(spec.n_shards) if unit(s) not in done_shards]
    if client is not None:
        engine = "dask"
        n_workers = len(client.scheduler_info().get("workers", {}))
    else:
        n_workers = _engines.local_workers(jobs, len(todo))
        engine = "serial" if n_workers == 1 else "local"
    fn: Any
    work: list[Any]
    if spec.history is None:
        fn = _build_shard
        work = [
            _Job(out_dir=str(out), shard=s, samples=spec.shard_samples(s),
                 bearings={b: spec.bearings[b]
                           for b in {x.bearing for x in spec.shard_samples(s)}},
                 duration=spec.duration, fs=spec.fs, dtype=spec.dtype,
                 compression=spec.compression, features=spec.features,
                 header=_shard_header(spec, s), run=run)
            for s in todo
        ]
    else:
        fn = _build_batch
        work = [_Job(out_dir=str(out), shard=s, samples=spec.shard_samples(s),
                     bearings=dict(spec.bearings), duration=spec.duration, fs=spec.fs,
                     dtype=spec.dtype, compression=spec.compression, features=False, header={},
                     noise_rms=spec.history.noise_rms_m_s2, run=run)
                for s in todo]
    logger.info("dataset %r: %d samples in %d shards; %d shard(s) to compute (%s)",
                spec.name, spec.n_samples, spec.n_shards, len(todo), engine)
    if engine == "dask":
        results: Any = _engines.run_dask(fn, work, client, owned=owned)
    elif engine == "local":  # before the first progress call, which may start a thread
        results = _engines.run_local(fn, work, n_workers,
                                     preload=("cmtool.dataset._simulate", "cmtool.model"))
    else:
        results = _engines.run_serial(fn, work)
    return results, engine, n_workers


def _remove_worker_parts(spec: DatasetSpec, out: Path, done: Mapping[str, Any],
                         workers: set[int] | None) -> None:
    """Remove the temporary files that ``workers``, ended early, left of the shards not done.

    ``workers`` None: those of any process that is gone.

    A local pool stopped by an interrupt or an error has its workers terminated
    (:func:`cmtool._engines.run_local`), so a shard or recording one was writing
    stays as its ``.part`` file; only those of this run's targets and workers go.
    A cancelled Dask task that is running goes on writing: told that its run is
    stopped (:func:`_stop_dask_run`) it publishes nothing more, and with its file
    removed it ends leaving nothing.
    """
    if spec.history is None:
        names = [shard_name(s) for s in range(spec.n_shards) if shard_name(s) not in done]
        removed = remove_run_parts(out, names, workers)
    else:
        from ._history import recording_path

        folders: dict[Path, list[str]] = {}
        for index in range(spec.n_shards):
            if batch_name(index) not in done:
                for sample in spec.shard_samples(index):
                    path = out / recording_path(sample)
                    folders.setdefault(path.parent, []).append(path.name)
        removed = [p for folder, names in folders.items()
                   for p in remove_run_parts(folder, names, workers)]
    for path in removed:
        logger.debug("removed %s of a stopped worker", path.name)


def _write_tables(spec: DatasetSpec, out: Path) -> dict[str, Any]:
    """Write labels.csv (and features.csv); return their manifest entries."""
    if spec.history is not None:
        from ._history import HISTORY_COLUMNS, recording_path

        rows = ({**label_row(s), "shard": batch_name(s.shard), "asset": s.asset,
                 "measurement_point": s.measurement_point, "start_time": s.start_time,
                 "file": recording_path(s)} for s in spec.samples)
        data = labels_csv(rows, (*LABEL_COLUMNS, *HISTORY_COLUMNS))
        write_bytes_atomic(out / LABELS, data, overwrite=True)
        return {"labels": {"file": LABELS, "sha256": _sha(data)}}
    data = labels_csv(label_row(s) for s in spec.samples)
    write_bytes_atomic(out / LABELS, data, overwrite=True)
    extra: dict[str, Any] = {"labels": {"file": LABELS, "sha256": _sha(data)}}
    if spec.features:
        rows = []
        names: list[str] = []
        for shard in range(spec.n_shards):
            feats = read_shard(out / shard_name(shard), signals=False)
            names = list(feats.features)
            for k, i in enumerate(feats.labels["id"]):
                rows.append({"id": int(i), **{n: float(feats.features[n][k]) for n in names}})
        fdata = labels_csv(rows, ("id", *names))
        write_bytes_atomic(out / FEATURES, fdata, overwrite=True)
        extra["features"] = {"file": FEATURES, "sha256": _sha(fdata), "names": names}
    return extra


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def verify_dataset(out_dir: str | Path) -> tuple[str, ...]:
    """Check a dataset folder against its manifest; return the problems found.

    Parameters
    ----------
    out_dir : str or Path

    Returns
    -------
    tuple of str
        One message per missing, extra or corrupt file; empty when the dataset
        is complete and every checksum matches.
    """
    out = Path(out_dir)
    try:
        manifest = read_manifest(out / MANIFEST)
    except (OSError, ValueError) as exc:
        return (f"cannot read {MANIFEST}: {exc}",)
    problems = []
    if not manifest["complete"]:
        problems.append("the run is not complete (resume it)")
    shards = manifest["shards"]  # read_manifest checked every entry that is used below
    for shard in range(manifest["n_shards"]):
        if "history" in manifest:  # a batch of recordings, each with its checksum
            name = batch_name(shard)
            files = shards[name]["files"] if name in shards else None
        else:
            name = shard_name(shard)
            files = {name: shards[name]} if name in shards else None
        if files is None:
            problems.append(f"{name} is not recorded in the manifest")
            continue
        if "history" in manifest and len(files) != shards[name]["n_samples"]:
            # one file per recording: an entry that lists fewer would leave some unchecked
            problems.append(f"{name} lists {len(files)} file(s) for its "
                            f"{shards[name]['n_samples']} recordings")
        for rel, f in files.items():
            problems.extend(_check_file(out, rel, f["sha256"]))
    for key in ("labels", "features"):
        entry = manifest.get(key)
        if entry is not None:
            problems.extend(_check_file(out, entry["file"], entry["sha256"]))
    problems.extend(_foreign_entries(out, manifest))
    return tuple(problems)


def _foreign_entries(out: Path, manifest: Mapping[str, Any]) -> list[str]:
    """Name what the folder holds beyond the dataset: temporary files, then anything else.

    A file that does not belong would pass unseen (and ``cmtool trend`` would take a
    recording dropped into an asset's folder for one of the asset's). The dataset is
    the manifest, the files it records, the shards its plan names (an unfinished run's
    are reported above), the asset folders of a history, and the index ``cmtool
    trend`` keeps in a folder of recordings.
    """
    known = {MANIFEST}
    folders = set()
    if "history" in manifest:
        folders = {str(a) for a in manifest["history"]["assets"]}
        for entry in manifest["shards"].values():
            known.update(entry.get("files", {}))
    else:
        known.update(shard_name(k) for k in range(manifest["n_shards"]))
    known.update(manifest[key]["file"] for key in ("labels", "features") if key in manifest)
    parts, others = [], []
    for folder in ("", *sorted(folders)):
        where = out / folder if folder else out
        if folder and not where.is_dir():
            continue  # a missing recording is reported by its batch
        with contextlib.suppress(OSError):
            for p in sorted(where.iterdir()):
                rel = f"{folder}/{p.name}" if folder else p.name
                if p.name.endswith(PART_SUFFIX):
                    parts.append(rel)
                elif not (p.name == TREND_INDEX or rel in known
                          or (not folder and p.name in folders)):
                    others.append(rel + ("/" if p.is_dir() else ""))
    return ([f"temporary file {n} left behind" for n in parts]
            + [f"{n} does not belong to the dataset (not in its manifest)" for n in others])


def _check_file(out: Path, rel: str, sha256: str) -> list[str]:
    """Return the problem of file ``rel`` of ``out``: missing, special or changed (or none)."""
    path = out / rel
    if not path.exists():
        return [f"{rel} is missing"]
    if not path.is_file():  # a folder cannot be hashed, and reading a FIFO would block
        return [f"{rel} is not a regular file"]
    if file_sha256(path) != sha256:
        return [f"{rel} does not match its checksum"]
    return []


def read_labels(out_dir: str | Path) -> list[dict[str, Any]]:
    """Read ``labels.csv`` of a dataset folder: one dict per sample, typed.

    Parameters
    ----------
    out_dir : str or Path

    Returns
    -------
    list of dict
        Keys are :data:`LABEL_COLUMNS`; ``id`` and ``seed`` are int, the text
        columns str, the others float.
    """
    path = Path(out_dir) / LABELS
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise RecordingError(f"Cannot read {str(path)!r}: {exc.strerror}.") from None
    rows = []
    for row in csv.DictReader(text.splitlines()):
        typed: dict[str, Any] = {}
        for key, value in row.items():
            if key in INT_COLUMNS:
                typed[key] = int(value)
            elif key in STR_COLUMNS or key in _HISTORY_TEXT:
                typed[key] = value
            else:
                typed[key] = float(value)
        rows.append(typed)
    return rows
