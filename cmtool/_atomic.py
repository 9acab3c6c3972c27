"""Atomic file output: the one way cmtool puts a file under its final name.

A file is written under a hidden temporary name beside its target,
``.NAME.<pid>.<random>.part``, flushed to disk (``fsync``), and renamed into
place in one step; the folder is flushed too, so the rename survives a power
cut. A file under the final name is therefore always complete, and an existing
file is replaced whole or not at all.

- The temporary file gets the usual permissions of a new file (``0o666`` less
  the umask), not ``mkstemp``'s ``0o600``.
- On any exception, ``KeyboardInterrupt`` included, the temporary file is
  removed.
- A signal whose handler raises (SIGINT's ``KeyboardInterrupt``; the command
  line's SIGTERM) is noted while the file is written, so the file is not
  published even when Python drops the exception inside a finaliser (h5py
  closes objects in weakref callbacks): the handler is called again before
  the rename, and its exception ends the write.
- A process killed with SIGKILL cannot clean up: its ``.part`` file stays. The
  next write of the same target removes those whose process (the ``<pid>`` in
  the name) is gone on this machine.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import logging
import os
import re
import secrets
import signal
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from .exceptions import InvalidParameterError

__all__ = [
    "HDF5_SUFFIXES",
    "OVERWRITE_HINT",
    "PART_SUFFIX",
    "atomic_output",
    "check_not_inputs",
    "check_output",
    "check_output_path",
    "part_files",
    "probe_folder",
    "process_alive",
    "publish_guard",
    "raise_if_interrupted",
    "remove_stale_parts",
    "write_bytes_atomic",
    "write_text_atomic",
]

logger = logging.getLogger(__name__)

PART_SUFFIX = ".part"
OVERWRITE_HINT = "(pass --overwrite, or overwrite=True)"
"""How a refusal to replace a file says to allow it; the command line shows only its option."""
HDF5_SUFFIXES = (".h5", ".hdf5")
"""Suffixes of a cmtool recording's name (any case): what ``convert`` and ``simulate`` may
write to, and what ``trend`` and ``report`` take from a folder. Defined here, in a module
that loads nothing heavy, so that the folder search and the CLI checks share it."""


def _display(path: Path) -> str:
    return repr(str(path))


def check_output(path: str | os.PathLike[str], *, suffixes: Sequence[str] = (),
                 overwrite: bool = False, what: str = "output") -> Path:
    """Return ``path`` if a file of one of ``suffixes`` (any case) may be written there.

    The folder is asked whether it takes a new file (:func:`probe_folder`), so a
    command that checks its outputs with this before any work does not find an
    unwritable folder only at the end.

    Raises
    ------
    InvalidParameterError
        An empty path, a wrong suffix, a missing folder, a folder in the way, a
        folder that takes no new file, or an existing file without ``overwrite``.
    """
    if os.fspath(path) == "":  # Path('') is '.', which would be shown instead
        raise InvalidParameterError(f"The {what} path is empty; give a file name.")
    out = Path(path)
    if suffixes and out.suffix.lower() not in suffixes:
        raise InvalidParameterError(
            f"The {what} {str(out)!r} must end in {' or '.join(suffixes)}.")
    check_output_path(out, overwrite=overwrite)
    probe_folder(out)
    return out


def probe_folder(path: str | os.PathLike[str]) -> None:
    """Raise unless the folder of ``path`` takes a file as :func:`atomic_output` writes one.

    ``os.access`` says yes to root whatever the folder's mode, and knows nothing of
    read-only mounts, quotas, ACLs or an append-only folder, so the folder is asked
    by doing what a write does: a uniquely named hidden file (a ``.part`` name of
    ``path``, which :func:`remove_stale_parts` clears if the process dies meanwhile)
    is created, renamed (as the finished file is published) and removed (as a
    replaced or failed one is).

    Raises
    ------
    InvalidParameterError
        If the file cannot be created, renamed or removed (an append-only folder
        takes new files but allows neither); the message names ``path`` and the
        reason.
    """
    target = Path(path)
    probe = _create_part(target, 0o600)
    renamed = _new_part_name(target)
    try:
        os.rename(probe, renamed)
        probe = renamed
        probe.unlink()
    except OSError as exc:
        with contextlib.suppress(OSError):
            probe.unlink()
        raise InvalidParameterError(
            f"Cannot write {_display(target)}: its folder takes a new file but refuses to "
            f"rename or remove it ({exc.strerror or exc}), as writing a file does; is the "
            "folder append-only?") from None


def check_output_path(path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Return ``path`` as a Path if a file may be written there, else raise.

    Parameters
    ----------
    path : path-like
        The final name of the file.
    overwrite : bool, optional
        Whether an existing file may be replaced.

    Returns
    -------
    Path

    Raises
    ------
    InvalidParameterError
        If ``path`` is empty, an existing folder, device, pipe or socket, its parent
        folder is missing or not a folder, or it names an existing file and
        ``overwrite`` is False.
    """
    if os.fspath(path) == "":  # Path('') is '.', which would be shown instead
        raise InvalidParameterError("The output path is empty; give a file name.")
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise InvalidParameterError(f"Output {_display(path)} names no file.")
    if path.is_dir():
        raise InvalidParameterError(f"Output {_display(path)} is an existing folder, "
                                    "not a file name.")
    parent = path.parent
    if not parent.exists():
        raise InvalidParameterError(f"Folder {_display(parent)} of the output "
                                    f"{_display(path)} does not exist.")
    if not parent.is_dir():
        raise InvalidParameterError(f"{_display(parent)} is not a folder, so the output "
                                    f"{_display(path)} cannot be written.")
    if path.exists() and not path.is_file():
        raise InvalidParameterError(f"Output {_display(path)} is a device, pipe or socket, "
                                    "not a file; refusing to replace it.")
    if (path.exists() or path.is_symlink()) and not overwrite:
        raise InvalidParameterError(f"{_display(path)} exists; refusing to overwrite it "
                                    f"{OVERWRITE_HINT}.")
    return path


def check_not_inputs(outputs: Iterable[str | os.PathLike[str]],
                     inputs: Iterable[str | os.PathLike[str]], *,
                     what: str = "recording") -> None:
    """Raise if one of ``outputs`` is one of ``inputs``: writing it would destroy an input.

    The comparison is by file, not by name: a symbolic link to an input, an
    input that is a link to an output, a hard link, and any spelling of the
    same path are all the same file. Each input is examined once (``os.stat``:
    its device and inode), and each output once against all of them, so many
    outputs and many inputs cost ``len(outputs) + len(inputs)`` system calls,
    not their product. An input that cannot be examined (missing, no
    permission) is compared by its resolved name instead.

    Parameters
    ----------
    outputs : iterable of path-like
        The outputs' final names.
    inputs : iterable of path-like
        The files the command reads.
    what : str, optional
        What the outputs hold, for the message ("write the <what> to another name").

    Returns
    -------
    None

    Raises
    ------
    InvalidParameterError
        For the first output that is the same file as one of ``inputs``,
        naming the output (quoted) and, when it is spelt otherwise, the input.
    """
    outputs = [out for out in outputs if os.path.lexists(out)]  # a new file is no input
    if not outputs:
        return
    by_id: dict[tuple[int, int], str | os.PathLike[str]] = {}
    by_name: dict[str, str | os.PathLike[str]] = {}  # inputs that cannot be examined
    for source in inputs:
        try:
            st = os.stat(source)
        except OSError:  # compared by name, as far as it exists
            if os.path.lexists(source):
                by_name.setdefault(os.path.realpath(source), source)
            continue
        by_id.setdefault((st.st_dev, st.st_ino), source)
    for out in outputs:
        try:
            st = os.stat(out)
        except OSError:  # a dangling link, say: compared by the name it resolves to
            source = by_name.get(os.path.realpath(out))
        else:
            source = by_id.get((st.st_dev, st.st_ino))
        if source is not None:
            same = ("" if os.path.abspath(source) == os.path.abspath(out)
                    else f" {os.fspath(source)!r}")
            raise InvalidParameterError(f"{_display(Path(out))}: the output is the input "
                                        f"file{same}; write the {what} to another name.")


# '.', '.<pid>.<12 hex>' and '.part' add at most 31 bytes to the name: a name near the usual
# 255-byte limit of a file name gives its temporary file a digest of it instead
_MAX_PART_STEM = 255 - 31


def _part_stem(path: Path) -> str:
    name = os.fsencode(path.name)
    if len(name) <= _MAX_PART_STEM:
        return path.name
    return hashlib.sha256(name).hexdigest()


def _part_pattern(path: Path) -> re.Pattern[str]:
    return re.compile(rf"\.{re.escape(_part_stem(path))}\.(\d+)\.[0-9a-f]+"
                      rf"{re.escape(PART_SUFFIX)}")


def _new_part_name(path: Path) -> Path:
    return path.with_name(f".{_part_stem(path)}.{os.getpid()}.{secrets.token_hex(6)}"
                          f"{PART_SUFFIX}")


def _create_part(path: Path, mode: int) -> Path:
    """Create a new empty temporary file for target ``path``; an error names ``path``."""
    part = _new_part_name(path)
    try:
        # O_EXCL: the name is ours alone
        os.close(os.open(part, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode))
    except OSError as exc:
        raise InvalidParameterError(f"Cannot write {_display(path)}: "
                                    f"{exc.strerror or exc}.") from None
    return part


def part_files(path: str | os.PathLike[str]) -> list[Path]:
    """Return the temporary ``.part`` files of target ``path`` that exist now."""
    path = Path(path)
    pattern = _part_pattern(path)
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return []
    return sorted(path.with_name(e.name) for e in entries if pattern.fullmatch(e.name))


def process_alive(pid: int) -> bool:
    """Return whether process ``pid`` may still run on this machine, so its files stay.

    Only a pid that surely names no process gives False; a pid of another user's
    process, one that cannot be asked about, and one no ``.part`` name holds
    (0 or less) give True, as a file must not be removed on a guess.

    Parameters
    ----------
    pid : int
        The pid in a temporary file's name.

    Returns
    -------
    bool
    """
    if pid <= 0:
        return True  # not a pid this module writes: leave the file alone
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # exists (another user's), or cannot tell: keep the file
    return True


def remove_stale_parts(path: str | os.PathLike[str]) -> list[Path]:
    """Remove the ``.part`` files of target ``path`` whose writing process is gone.

    Files of processes still running are kept (they may be writing now).

    Returns
    -------
    list of Path
        The files removed.

    Raises
    ------
    InvalidParameterError
        If a stale file cannot be removed; the message names it.
    """
    path = Path(path)
    pattern = _part_pattern(path)
    removed = []
    for part in part_files(path):
        match = pattern.fullmatch(part.name)
        if match is None or process_alive(int(match.group(1))):
            continue
        try:
            part.unlink()
        except FileNotFoundError:
            continue  # another writer removed it first
        except OSError as exc:
            raise InvalidParameterError(
                f"Cannot remove the stale temporary file {_display(part)} left by an "
                f"interrupted write of {_display(path)}: {exc.strerror}.") from None
        logger.info("removed %s, left by an interrupted write", part)
        removed.append(part)
    return removed


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    # not every platform or file system can open or flush a folder; the rename is
    # atomic all the same, only its durability after a power cut is then weaker
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _publish(tmp: Path, path: Path, overwrite: bool) -> None:
    """Rename ``tmp`` to ``path``; without ``overwrite``, never replace a file."""
    if overwrite:
        os.replace(tmp, path)
        return
    # a hard link fails if the name exists, so a file that appeared since the check
    # is never replaced; some file systems have no hard links, then rename
    try:
        os.link(tmp, path)
    except FileExistsError:
        raise InvalidParameterError(f"{_display(path)} exists; refusing to overwrite it "
                                    f"{OVERWRITE_HINT}.") from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EXDEV,
                             errno.EMLINK, errno.ENOSYS):
            raise
        if path.exists():
            raise InvalidParameterError(f"{_display(path)} exists; refusing to overwrite "
                                        f"it {OVERWRITE_HINT}.") from None
        os.replace(tmp, path)
        return
    tmp.unlink()


# The noted signals of each atomic write in progress in the main thread, innermost
# last. Process-wide because signals are: a handler runs in the main thread only.
_ACTIVE: list[dict[int, Callable[..., Any]]] = []


def raise_if_interrupted() -> None:
    """Raise now what a signal raised during an atomic write, even if Python dropped it.

    Writers call it between blocks: a signal handled inside a finaliser (h5py
    frees its objects through weakref callbacks after every read or write) has
    its exception dropped, so without this a long write would run to its end.
    Does nothing outside the main thread or when no signal arrived.
    """
    if threading.current_thread() is threading.main_thread():
        for noted in list(_ACTIVE):
            _raise_noted(noted)


@contextlib.contextmanager
def _signals_noted() -> Iterator[dict[int, Callable[..., Any]]]:
    """Note the signals whose handler raised during the block; yield {signal: handler}.

    Only Python-level handlers are wrapped (SIG_DFL and SIG_IGN stay as they
    are), and only in the main thread, where handlers run.
    """
    noted: dict[int, Callable[..., Any]] = {}
    if threading.current_thread() is not threading.main_thread():
        yield noted
        return
    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        handler = signal.getsignal(signum)
        if not callable(handler):
            continue

        def chained(num: int, frame: Any, _handler: Callable[..., Any] = handler) -> None:
            try:
                _handler(num, frame)
            except BaseException:
                noted[num] = _handler
                raise

        previous[signum] = handler
        signal.signal(signum, chained)
    _ACTIVE.append(noted)
    try:
        yield noted
    finally:
        _ACTIVE.remove(noted)
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _raise_noted(noted: dict[int, Callable[..., Any]]) -> None:
    for signum, handler in list(noted.items()):
        handler(signum, None)  # raises again what was raised (and perhaps dropped) before


# The guards of the atomic writes of each thread (see publish_guard), innermost last.
_GUARDS = threading.local()


@contextlib.contextmanager
def publish_guard(guard: Callable[[], contextlib.AbstractContextManager[Any]]
                  ) -> Iterator[None]:
    """Publish the files this thread writes atomically during the block only inside ``guard()``.

    Every :func:`atomic_output` of this thread, in the block, renames its finished
    file into place inside ``with guard():``. A guard that raises stops the file
    from being published (its temporary file is removed); one that holds a lock
    lets another thread, taking the same lock, wait for a rename in progress. So a
    task whose run was stopped elsewhere (a cancelled Dask task, which Dask cannot
    end) publishes nothing after the stop, whichever writer it calls.

    Parameters
    ----------
    guard : callable
        Returns a context manager; called once per file, just before its rename.
    """
    stack = _GUARDS.__dict__.setdefault("stack", [])
    stack.append(guard)
    try:
        yield
    finally:
        stack.remove(guard)


def _guarded() -> contextlib.AbstractContextManager[Any]:
    stack = _GUARDS.__dict__.get("stack")
    return stack[-1]() if stack else contextlib.nullcontext()


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str], *, overwrite: bool = False
                  ) -> Iterator[Path]:
    """Yield a temporary path to write; publish it as ``path`` when the block succeeds.

    The temporary file exists (empty) when the block starts, so writers that
    truncate (``open(tmp, "wb")``, ``h5py.File(tmp, "w")``) can use it; its name
    ends in ``.part``, so give writers that guess a format from the suffix
    (matplotlib) the format explicitly.

    Parameters
    ----------
    path : path-like
        The final name.
    overwrite : bool, optional
        Replace an existing file (default False: an existing file is an error,
        checked before the block runs and again when publishing).

    Yields
    ------
    Path
        The temporary file, beside ``path``.

    Raises
    ------
    InvalidParameterError
        If ``path`` cannot be written (see :func:`check_output_path`), the
        folder refuses a new file, or writing fails with an operating-system
        error (disk full, ...); the message names the file and the reason.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     with atomic_output(f"{tmp}/a.txt") as part:
    ...         _ = part.write_text("done")
    ...     print(Path(tmp, "a.txt").read_text(), sorted(p.name for p in Path(tmp).iterdir()))
    done ['a.txt']
    """
    path = check_output_path(path, overwrite=overwrite)
    remove_stale_parts(path)
    tmp = _create_part(path, 0o666)  # reduced by the umask
    try:
        try:
            with _signals_noted() as noted:
                yield tmp
                _fsync_file(tmp)
                _raise_noted(noted)
                with _guarded():
                    _publish(tmp, path, overwrite)
        except OSError as exc:
            if isinstance(exc, IsADirectoryError) and path.is_dir():
                raise InvalidParameterError(f"Output {_display(path)} is an existing "
                                            "folder, not a file name.") from None
            raise InvalidParameterError(f"Cannot write {_display(path)}: "
                                        f"{exc.strerror or exc}.") from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes, *,
                       overwrite: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_output`); return the path.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     print(write_bytes_atomic(f"{tmp}/a.bin", b"123").read_bytes())
    b'123'
    """
    with atomic_output(path, overwrite=overwrite) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
    return Path(path)


def write_text_atomic(path: str | os.PathLike[str], text: str, *, overwrite: bool = False,
                      encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_output`); return the path."""
    return write_bytes_atomic(path, text.encode(encoding), overwrite=overwrite)
