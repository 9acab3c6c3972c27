"""HDF5 objects stored in other files: links and datasets that lead nowhere (private).

An HDF5 member may be a link to another file (an external link), a link by
path (a soft link), a virtual dataset whose samples live in source files, or
a dataset whose raw bytes live in external files. When the other file is
missing, h5py raises a bare ``KeyError`` for a link (which reads like
damage), reads a virtual dataset's missing part as its fill value, zeros,
without a word, and reads an external file that is too short as zeros too.
These checks name the missing piece.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py

__all__ = ["external_problem", "link_problem", "virtual_problem"]


def _candidates(name: str, file: Path, prefixes: str) -> list[Path]:
    """Where HDF5 looks for the file ``name`` of a link or virtual dataset of ``file``, in order.

    An absolute name first as is; then its last component, or a relative name,
    under each folder of ``prefixes`` (``os.pathsep``-separated; ``${ORIGIN}``
    is the folder of ``file``), beside ``file`` and in the working directory
    (what HDF5 2.0 was seen to do).
    """
    first = [Path(name)] if os.path.isabs(name) else []
    tail = Path(name).name if first else name
    folders = [Path(p.replace("${ORIGIN}", str(file.parent)))
               for p in prefixes.split(os.pathsep) if p]
    return first + [p / tail for p in folders] + [file.parent / tail, Path.cwd() / tail]


def _access_prefix(dataset: h5py.Dataset, kind: str) -> str:
    # the prefix HDF5 itself uses, from $HDF5_EXTFILE_PREFIX / $HDF5_VDS_PREFIX as it read
    # them when it started: the environment may have changed since
    plist = dataset.id.get_access_plist()
    raw = plist.get_efile_prefix() if kind == "efile" else plist.get_virtual_prefix()
    return os.fsdecode(raw or b"")


def _raw_file(name: str, dataset: h5py.Dataset) -> Path:
    """Return the one path HDF5 reads the external raw file ``name`` of ``dataset`` from.

    A relative name is taken under the dataset's external-file prefix (one
    folder, ``$HDF5_EXTFILE_PREFIX``) or else the working directory, never
    beside the file unless the prefix says so, and nowhere else when missing
    there (what HDF5 2.0 was seen to do).
    """
    if os.path.isabs(name):
        return Path(name)
    prefix = _access_prefix(dataset, "efile")
    return (Path(prefix) if prefix else Path.cwd()) / name


def link_problem(group: h5py.Group, member: str, file: Path) -> str | None:
    """Say why ``group[member]`` cannot be opened through its link, or return None.

    Parameters
    ----------
    group : h5py.Group
        The group holding the link (it exists: ``member in group``).
    member : str
        The link's name in ``group``.
    file : Path
        The file ``group`` belongs to; a relative external file is looked for beside it.

    Returns
    -------
    str or None
        ``"is an external link to '/data' in 'missing.h5', a file that does not
        exist"`` and the like, to follow the object's name in a message; None if
        the member opens (or is no link that can dangle).
    """
    link = group.get(member, getlink=True)
    if not isinstance(link, h5py.ExternalLink | h5py.SoftLink):
        return None
    try:
        group[member]
    except (KeyError, OSError, RuntimeError, ValueError):
        pass
    else:
        return None
    if isinstance(link, h5py.SoftLink):
        return f"is a soft link to {link.path!r}, which does not exist in the file"
    target = f"an external link to {link.path!r} in {link.filename!r}"
    prefixes = os.environ.get("HDF5_EXT_PREFIX", "")
    if not any(p.is_file() for p in _candidates(link.filename, file, prefixes)):
        return f"is {target}, a file that does not exist"
    return f"is {target}, which cannot be opened (no such object, or not an HDF5 file)"


def virtual_problem(dataset: h5py.Dataset, file: Path) -> str | None:
    """Say which source of the virtual ``dataset`` is missing, or return None.

    HDF5 reads the part of a virtual dataset whose source file or dataset is
    missing as the fill value: a recording of zeros that is diagnosed as such.
    A source file ``'.'`` is the file itself.

    Returns
    -------
    str or None
        ``"is a virtual dataset whose source file 'a.h5' does not exist (...)"`` and the
        like, to follow the dataset's name in a message; None if every source is
        there (or the dataset is not virtual).
    """
    if not dataset.is_virtual:
        return None
    seen: set[tuple[str, str]] = set()
    prefixes = _access_prefix(dataset, "virtual")
    for source in dataset.virtual_sources():
        key = (source.file_name, source.dset_name)
        if key in seen:
            continue
        seen.add(key)
        if "%" in source.file_name + source.dset_name:
            continue  # a printf-style pattern (%b): HDF5 makes the names, not checked here
        what = "is a virtual dataset whose source"
        if source.file_name == ".":
            if not isinstance(dataset.file.get(source.dset_name), h5py.Dataset):
                return f"{what} {source.dset_name!r} does not exist in the file"
            continue
        found = [p for p in _candidates(source.file_name, file, prefixes) if p.is_file()]
        if not found:
            return (f"{what} file {source.file_name!r} does not exist (HDF5 would read its "
                    "part as the fill value)")
        try:
            with h5py.File(found[0], "r") as other:
                present = isinstance(other.get(source.dset_name), h5py.Dataset)
        except (OSError, KeyError, RuntimeError, ValueError):
            return f"{what} file {source.file_name!r} cannot be read (not an HDF5 file?)"
        if not present:
            return f"{what} {source.dset_name!r} is not in {source.file_name!r}"
    return None


def external_problem(dataset: h5py.Dataset) -> str | None:
    """Say which external raw file of ``dataset`` is missing or too short, or return None.

    A dataset may keep its bytes in plain files (``h5py`` ``external=``);
    HDF5 reads what such a file lacks as zeros, and a missing one as an
    "unable to open external raw data file" that names no file.
    """
    segments = dataset.external
    if not segments:
        return None
    need = dataset.size * dataset.dtype.itemsize
    for name, offset, size in segments:
        if need <= 0:
            break
        name = os.fsdecode(name)
        raw = _raw_file(name, dataset)
        if not raw.is_file():
            where = "" if os.path.isabs(name) else (
                f" in {str(raw.parent)!r} (where HDF5 looks for it)")
            return (f"keeps its samples in the external file {name!r}, which does not "
                    f"exist{where}")
        # an unlimited segment (size H5F_UNLIMITED) takes the rest of what is needed
        part = min(need, size) if size > 0 else need
        have = max(raw.stat().st_size - offset, 0)
        if have < part:
            return (f"keeps its samples in the external file {name!r}, which holds {have} of "
                    f"the {part} bytes it should (HDF5 would read the rest as zeros)")
        need -= part
    return None
