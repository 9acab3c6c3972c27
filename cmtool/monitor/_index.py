"""The incremental index: a trend run reads only the recordings it has not seen.

Each folder of recordings gets a hidden JSON file, ``.cmtool-trend-index.json``,
that maps the name of every recording already analysed to its size, its
modification time (ns), both taken before it was read, and its trend point. A
file whose size or time changed is analysed again (one replaced during its
analysis too); an entry whose file has vanished is dropped at the next write.
The index is read again just before it is written, so that the entries another
run on the same folder saved meanwhile are kept. The whole index is ignored when
it was made by another cmtool version or with other options (diagnosis
settings, bearing geometry, speeds, channel), or when it cannot be read; it is
rewritten atomically, and a folder that cannot be written to is simply left
without an index. A recording that names no asset is the folder's asset, named
after the folder as it is reached now (a renamed folder, or one reached through
a link of another name, names it anew), so one index serves every spelling of
its folder.
"""

from __future__ import annotations

import errno
import hashlib
import json
import logging
import os
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .._atomic import write_bytes_atomic
from .._validation import loads_json
from ..exceptions import CmtoolError, RecordingError
from ._identity import folder_asset, folder_note
from ._point import RecordingPoint

__all__ = ["INDEX_NAME", "TrendIndex", "options_key", "stamp_of"]

logger = logging.getLogger(__name__)

INDEX_NAME = ".cmtool-trend-index.json"
_FORMAT = "cmtool-trend-index"
_SCHEMA = 2  # 2: points hold their race speeds (entries of 1 would trend without them)


def options_key(options: Mapping[str, Any]) -> str:
    """SHA-256 of the options and the cmtool version an index entry depends on."""
    import cmtool

    text = json.dumps({"cmtool_version": cmtool.__version__, **options}, sort_keys=True,
                      default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def stamp_of(path: str | os.PathLike[str]) -> tuple[int, int] | None:
    """Return the file's (size, modification time in ns), or None if it cannot be examined.

    Taken before the file is read and stored with its point (:meth:`TrendIndex.put`): a
    file replaced while it was analysed then no longer matches, and is analysed again.
    """
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_size, st.st_mtime_ns


def _named_anew(stored: Any, path: str) -> dict[str, Any]:
    """Return the asset and notes a stored point takes from its folder now ({} if none).

    Raises
    ------
    RecordingError
        If the folder's name, as ``path`` reaches it, cannot stand in for the asset.
    """
    if not isinstance(stored, dict):
        return {}  # a damaged entry: from_dict names what is wrong
    asset, notes = stored.get("asset"), stored.get("notes")
    if not (isinstance(asset, str) and isinstance(notes, list)) \
            or folder_note(asset) not in notes:
        return {}
    new = folder_asset(path)
    return {"asset": new,
            "notes": [folder_note(new) if n == folder_note(asset) else n for n in notes]}


class TrendIndex:
    """The index of one folder (load, look up, update, save)."""

    def __init__(self, folder: Path, key: str) -> None:
        # not keyed by the folder's name: the asset a recording takes from it is set anew
        # by get(), so a folder reached through a link of another name keeps its index
        self.folder = folder
        self.key = hashlib.sha256(key.encode()).hexdigest()
        # the key an index written before this one held: the folder's name came into it
        # (of its absolute path: the folder of 'x.h5' is '.', whose name is '')
        name = Path(os.path.abspath(folder)).name
        self._named_key = hashlib.sha256(f"{key}\0{name}".encode()).hexdigest()
        self.path = folder / INDEX_NAME
        self._entries: dict[str, dict[str, Any]] = {}
        self._put: set[str] = set()  # the names this run analysed
        self._dirty = False
        self._load()

    def _read(self) -> str | None:
        """Return the index's text, or None when it is not a regular file (said so).

        A FIFO is never read: its open would wait for a writer, and its read for
        data. It is opened without blocking (``O_NONBLOCK``) and examined through
        the open descriptor, so one put there between a check and the open is
        refused too; a folder fails as reading it always did.
        """
        flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
        fd = os.open(self.path, flags)
        try:
            mode = os.fstat(fd).st_mode
            if stat.S_ISDIR(mode):
                raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR),
                                        str(self.path))
            if not stat.S_ISREG(mode):
                logger.warning("ignoring the trend index %s: not a regular file (a FIFO, "
                               "socket or device)", self.path)
                return None
            os.set_blocking(fd, True)
            with os.fdopen(fd, "rb") as fh:
                fd = -1  # closed by fh
                data = fh.read()
        finally:
            if fd >= 0:
                os.close(fd)
        return data.decode("utf-8")

    def _on_disk(self, quiet: bool = False) -> tuple[dict[str, Any], bool]:
        """Return the entries of the index file that hold for this key, and if it is old.

        ``quiet``: say nothing of a file that cannot be used (it was said when loaded).
        """
        warn = logger.debug if quiet else logger.warning
        try:
            text = self._read()
            if text is None:
                return {}, False
            raw = loads_json(text)
        except FileNotFoundError:
            return {}, False
        except (OSError, ValueError) as exc:
            warn("ignoring the trend index %s: %s", self.path, exc)
            return {}, False
        if (isinstance(raw, dict) and raw.get("format") == _FORMAT
                and raw.get("schema") in range(1, _SCHEMA)):
            # an earlier cmtool's, not a damaged one: its points lack what is trended now
            (logger.debug if quiet else logger.info)(
                "trend index %s is of schema %d, before %d (points with their speeds): "
                "every recording is analysed again", self.path, raw["schema"], _SCHEMA)
            return {}, False
        if not (isinstance(raw, dict) and raw.get("format") == _FORMAT
                and raw.get("schema") == _SCHEMA and isinstance(raw.get("entries"), dict)):
            warn("ignoring the trend index %s: not a trend index of schema %d",
                 self.path, _SCHEMA)
            return {}, False
        if raw.get("key") == self._named_key:  # its entries hold; it is saved anew
            return raw["entries"], True
        if raw.get("key") != self.key:
            (logger.debug if quiet else logger.info)(
                "trend index %s was made with other options or another cmtool version: "
                "every recording is analysed again", self.path)
            return {}, False
        return raw["entries"], False

    def _load(self) -> None:
        self._entries, old = self._on_disk()
        self._dirty = self._dirty or old

    def get(self, path: str | os.PathLike[str]) -> RecordingPoint | None:
        """Return the stored point of ``path`` if the file is unchanged, else None.

        The point names the file as ``path`` does, spelt as given (``./d/x.h5``).
        """
        name = os.fspath(path)
        path = Path(name)
        entry = self._entries.get(path.name)
        if entry is not None and not isinstance(entry, dict):
            # an entry edited or damaged on disk: the file is analysed again
            logger.warning("ignoring the trend index entry of %s: not a JSON object", path)
            return None
        stamp = stamp_of(path)
        if entry is None or stamp is None or [entry.get("size"), entry.get("mtime_ns")] \
                != list(stamp):
            return None
        try:
            stored = _named_anew(entry.get("point"), name)
        except RecordingError:
            return None  # the folder's name cannot stand in: the analysis says so
        try:
            point = RecordingPoint.from_dict({**entry["point"], **stored, "file": name})
        except (KeyError, TypeError, ValueError) as exc:
            # an entry edited or damaged on disk: the file is analysed again
            logger.warning("ignoring the trend index entry of %s: %s", path, exc)
            return None
        return point

    def put(self, path: str | os.PathLike[str], point: RecordingPoint,
            stamp: tuple[int, int] | None) -> None:
        """Record the point of ``path`` with ``stamp``: the size and time before it was read.

        Not the file's stamp now: a file replaced during the analysis would keep the old
        file's point under the new file's stamp for ever. None (the file could not be
        examined then) records nothing.
        """
        path = Path(path)
        if stamp is None:
            return
        # not its path: that is how a run names the file (get() sets it), not the file's
        stored = {k: v for k, v in point.to_dict().items() if k != "file"}
        self._entries[path.name] = {"size": stamp[0], "mtime_ns": stamp[1], "point": stored}
        self._put.add(path.name)
        self._dirty = True

    def save(self) -> None:
        """Write the index if anything changed; drop entries whose file is gone.

        The file is read again first: what another run saved since this one loaded
        it is kept, and this run's own points replace those of the same files.
        """
        alive = {n: e for n, e in self._entries.items() if (self.folder / n).is_file()}
        if not self._dirty and len(alive) == len(self._entries):
            return
        # another run on the folder (or an earlier save of this one) wrote it meanwhile
        disk, _ = self._on_disk(quiet=True)
        alive.update({n: e for n, e in disk.items()  # each file examined once
                      if n not in self._put and (n in alive or (self.folder / n).is_file())})
        payload = {"format": _FORMAT, "schema": _SCHEMA, "key": self.key,
                   "entries": dict(sorted(alive.items()))}
        try:
            write_bytes_atomic(self.path, (json.dumps(payload, separators=(",", ":"))
                                            + "\n").encode(), overwrite=True)
        except (OSError, CmtoolError) as exc:
            logger.warning("cannot write the trend index %s (%s); the next run reads every "
                           "recording again", self.path, exc)
            return
        self._entries, self._dirty = alive, False
