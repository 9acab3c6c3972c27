"""The output folder of a dataset: the checks that need no plan, and the run's temporary files.

Kept apart from :mod:`._spec` and :mod:`._generate` so that both use them:
:func:`~cmtool.dataset.load_spec` refuses a folder and a size from what the spec
says, before it lays out any sample, and the driver checks again once it knows
the shards an earlier run left.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from .._atomic import PART_SUFFIX, process_alive
from ..exceptions import InvalidParameterError

__all__ = ["RunLock", "check_free_space", "check_new_output", "check_out_dir", "check_parent",
           "remove_run_parts", "signal_bytes"]

MANIFEST = "manifest.json"
LABELS = "labels.csv"
FEATURES = "features.csv"
N_CHANNELS = 2  # the model's casing_x and casing_y, as every sample stores them


def signal_bytes(n_samples: int, n_time: int, dtype: str) -> int:
    """Bytes of the signals of ``n_samples`` samples, uncompressed."""
    return n_samples * N_CHANNELS * n_time * np.dtype(dtype).itemsize


def check_parent(out: Path) -> None:
    """Refuse an output folder whose parent folder is missing or not a folder.

    The output folder itself is made when missing, but not the folders above it,
    as other commands' outputs: a mistyped path is a mistake, not a tree to create.
    """
    if out.exists():
        return
    parent = out.parent
    if not parent.exists():
        raise InvalidParameterError(f"Folder {str(parent)!r} of the output {str(out)!r} "
                                    "does not exist.")
    if not parent.is_dir():
        raise InvalidParameterError(f"{str(parent)!r} is not a folder, so the output "
                                    f"{str(out)!r} cannot be made.")


def check_out_dir(out: Path, resume: bool | None) -> None:
    """Refuse an existing ``out`` that no run may write to; the first check of a run.

    Refused: a file in the way; a folder that holds something but no dataset
    manifest (temporary ``.part`` files alone do not count: the run deletes
    them); and, unless ``resume`` is True or None (not known yet), a folder
    that holds a dataset. Cheap, so made before the plan is laid out.
    """
    if not out.exists():
        return
    if not out.is_dir():
        raise InvalidParameterError(f"Output {str(out)!r} exists and is not a folder.")
    if (out / MANIFEST).exists():
        if resume is not None and not resume:
            raise InvalidParameterError(
                f"Output folder {str(out)!r} already holds a dataset; pass --resume "
                "(resume=True) to complete it, or choose another folder."
            )
        return
    try:
        with os.scandir(out) as entries:
            other = any(not entry.name.endswith(PART_SUFFIX) for entry in entries)
    except OSError:
        return  # unreadable: the driver says so when it lists the folder
    if other:
        raise InvalidParameterError(
            f"Output folder {str(out)!r} is not empty and holds no dataset manifest; "
            "choose an empty or new folder."
        )


class RunLock:
    """The lock a run holds on its output folder, from its first change to its end.

    A second run on the folder (``--resume`` while the first still writes)
    deleted the first run's temporary files, which then could not be published,
    and both rewrote the manifest. The lock is an exclusive ``flock`` of the
    folder itself (no file is added to it), released when the run ends or its
    process dies. Where there are no such locks (Windows, a file system that
    refuses them) the run goes on without one.
    """

    def __init__(self) -> None:
        self._fd: int | None = None

    def acquire(self, out: Path) -> None:
        """Take the lock of ``out``.

        Raises
        ------
        InvalidParameterError
            If another run holds it.
        """
        try:
            import fcntl
        except ImportError:  # Windows
            return
        try:
            fd = os.open(out, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0)
                         | getattr(os, "O_CLOEXEC", 0))
        except OSError:
            return  # the run says what is wrong with the folder when it lists it
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise InvalidParameterError(
                f"Output folder {str(out)!r} is being written by another dataset run; let "
                "it end (or stop it), then resume.") from None
        except OSError:
            os.close(fd)  # a file system without locks
            return
        self._fd = fd

    def release(self) -> None:
        """Release the lock, if held; a forked worker's copy of it releases too."""
        if self._fd is None:
            return
        import fcntl

        fd, self._fd = self._fd, None
        try:
            fcntl.flock(fd, fcntl.LOCK_UN)
        finally:
            os.close(fd)


def check_free_space(out: Path, n_samples: int, n_time: int, dtype: str, *,
                     reclaimed: int = 0) -> None:
    """Refuse ``n_samples`` samples whose signals cannot fit on the disk of ``out``.

    ``reclaimed`` bytes (temporary files the run deletes first) count as free.
    """
    need = signal_bytes(n_samples, n_time, dtype)
    existing = next(p for p in (out, *out.parents) if p.exists())  # before it is created
    free = shutil.disk_usage(existing).free + reclaimed
    if need > free:
        raise InvalidParameterError(
            f"The dataset needs about {need / 2**30:.3g} GiB for its signals ({n_samples} "
            f"samples x {N_CHANNELS} channels x {n_time} time samples x "
            f"{np.dtype(dtype).itemsize} bytes, before compression), but {str(out)!r} "
            f"has {free / 2**30:.3g} GiB free; shorten the signals, use fewer samples, or "
            "choose another disk."
        )


def check_new_output(out: Path, n_samples: int, n_time: int, dtype: str) -> None:
    """Check ``out`` with what needs only the sample count, before the plan is laid out.

    A missing parent folder is refused. When ``out`` holds nothing to resume
    (it is missing, or a folder with no manifest and only temporary files, which
    the run deletes) every sample is still to compute, so its free space is
    checked as the driver checks it later, with the same numbers. Otherwise the
    shards to keep are known only once their checksums are, and the driver checks.
    """
    check_parent(out)
    if not out.exists():
        check_free_space(out, n_samples, n_time, dtype)
        return
    if not out.is_dir() or (out / MANIFEST).exists():
        return  # refused, or resumed, by the driver
    reclaimed = 0
    try:
        with os.scandir(out) as entries:
            for entry in entries:
                if not entry.name.endswith(PART_SUFFIX):
                    return  # not empty: refused by the driver
                with contextlib.suppress(OSError):
                    if entry.is_file(follow_symlinks=False):
                        reclaimed += entry.stat(follow_symlinks=False).st_size
    except OSError:
        return  # unreadable: the driver says so
    check_free_space(out, n_samples, n_time, dtype, reclaimed=reclaimed)


# The temporary name cmtool._atomic gives a file NAME while it is written:
# '.NAME.<pid>.<hex>.part' (a digest of NAME for a very long one; no shard or recording has one).
_PART = re.compile(rf"\.(?P<name>.+)\.(?P<pid>\d+)\.[0-9a-f]+{re.escape(PART_SUFFIX)}")


def remove_run_parts(folder: Path, names: Iterable[str], pids: Iterable[int] | None
                     ) -> list[Path]:
    """Remove the temporary files of targets ``names`` in ``folder`` written by ``pids``.

    For a run stopped early: its workers are ended without their clean-up, and
    each leaves the ``.part`` file of the shard it was writing. Only files of
    this run's targets and processes match; anything else in the folder stays.
    ``pids`` None: any process that is gone (a pool stopped before its workers
    were known).
    """
    wanted = set(names)
    owners = None if pids is None else set(pids)
    removed = []
    try:
        with os.scandir(folder) as entries:
            found = [e.name for e in entries]
    except OSError:
        return removed
    for name in found:
        match = _PART.fullmatch(name)
        if match is None or match["name"] not in wanted:
            continue
        pid = int(match["pid"])
        if (pid not in owners) if owners is not None else process_alive(pid):
            continue
        path = folder / name
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
            removed.append(path)
    return removed
