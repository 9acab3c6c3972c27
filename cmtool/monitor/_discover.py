"""FILES_OR_DIRS to recording files: folders are searched for HDF5 recordings."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

from .._atomic import HDF5_SUFFIXES
from ..exceptions import RecordingError

__all__ = ["find_recordings", "path_list"]

# A folder gives its files with the suffixes ``cmtool convert`` may write to (HDF5_SUFFIXES,
# any case), so a converted file is always found; hidden files are skipped.


def path_list(paths: Any) -> list[str | os.PathLike[str]]:
    """Return ``paths`` as a list; a single ``str`` or path-like object is one path.

    A str is iterable, so without this ``trend("plant")`` would take each character
    for a path.
    """
    if isinstance(paths, bytes):
        raise TypeError("paths must be a str, a path-like object or an iterable of them, "
                        "not bytes")
    out = [paths] if isinstance(paths, str | os.PathLike) else list(paths)
    for p in out:
        # a bytes path (or bytes from os.fspath) would meet str names further on
        if not isinstance(p, str | os.PathLike) or not isinstance(os.fspath(p), str):
            raise TypeError(f"each path must be a str or a path-like object of str, not "
                            f"{type(p).__name__} {p!r}")
    if any(os.fspath(p) == "" for p in out):
        raise RecordingError("A recording path is empty; give a file or folder name.")
    return out


_CONVERTIBLE = (".mat", ".csv")  # what ``cmtool convert`` reads (a .txt may be anything)


def _walk(folder: str) -> tuple[list[str], int]:
    """Return the recordings under ``folder`` and how many files there are to convert first.

    Linked folders are followed (os.walk alone does not) after every folder
    reached without a link, and each real folder is walked once, so a cycle
    of links ends and a recording reachable both ways keeps the name it has
    without the link (its asset, named after its folder, stays the same).
    """
    found, convertible = [], 0
    seen: set[str] = set()
    tops = [folder]
    for i, top in enumerate(tops):  # grows as links are met
        # a folder entered without a link is its parent's real path joined with its name:
        # realpath once per top, not per folder (it was most of the walk's time)
        real = {top: os.path.realpath(top)}
        if real[top] in seen:
            continue
        for root, dirs, files in os.walk(top):  # root starts with top as given
            seen.add(real[root])
            kept = []
            for d in sorted(d for d in dirs if not d.startswith(".")):
                path = os.path.join(root, d)
                if os.path.islink(path):
                    tops.append(path)
                    continue
                real[path] = os.path.join(real[root], d)
                # before any link is followed no folder is reached twice
                if i == 0 or real[path] not in seen:
                    kept.append(d)
            dirs[:] = kept
            shown = [f for f in sorted(files) if not f.startswith(".")]
            found.extend(os.path.join(root, f) for f in shown
                         if f.lower().endswith(HDF5_SUFFIXES))
            convertible += sum(f.lower().endswith(_CONVERTIBLE) for f in shown)
    return found, convertible


def find_recordings(paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]]
                    ) -> list[str]:
    """Return the paths of the recordings named by ``paths``, without repeats.

    Each is named as the user named it: a file as given, a file found in a
    folder as the folder given joined with the file's path inside it (a
    relative path stays relative). A symbolic link keeps its own path (a
    dangling one is reported by it); two paths to one file (a link beside its
    target, ``d/x.h5`` and ``./d/x.h5``) are one recording, the first found.

    ``paths`` is one path (a str or path-like object) or an iterable of them.
    A file is taken as it is (any format :func:`cmtool.io.read_recording`
    reads); a folder is searched recursively for ``*.h5`` and ``*.hdf5``
    files, skipping hidden files and folders (temporary ``.part`` files,
    the trend index).

    Raises
    ------
    RecordingError
        A path that does not exist (a dangling link is a file, reported when
        it is read), or no recording found at all.
    """
    # real path (identity, internal) -> the path as named (a link's own path, not its target)
    out: dict[str, str] = {}

    def add(f: str) -> None:
        out.setdefault(os.path.realpath(f), f)

    given = [os.fspath(p) for p in path_list(paths)]
    if not given:
        raise RecordingError("No recording files or folders given.")
    convertible = 0
    for path in given:
        if os.path.isdir(path):
            files, n = _walk(path)
            convertible += n
            for f in files:
                add(f)
        elif os.path.lexists(path):  # a dangling link: an unreadable file
            add(path)
        else:
            raise RecordingError(f"No such file or folder: {path!r}.")
    if not out:
        hint = ("" if not convertible else
                f"; {convertible} {'/'.join(_CONVERTIBLE)} file(s) there are read once converted "
                "(cmtool convert FILE -o FILE.h5, with --fs HZ, the sample rate, for a CSV or "
                "CWRU file)")
        raise RecordingError(f"No recordings ({', '.join(HDF5_SUFFIXES)} files) found in "
                             f"{', '.join(repr(str(p)) for p in given)}{hint}.")
    return list(out.values())
