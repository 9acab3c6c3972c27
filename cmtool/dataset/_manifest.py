"""Read a dataset's ``manifest.json`` and check its structure, field by field.

The manifest is read in one place, :func:`read_manifest`, so that ``--resume``
and :func:`~cmtool.dataset.verify_dataset` can use every field without checks of
their own: a manifest that an editor, a half-copy or a hostile user damaged
raises one ``ValueError`` that names the first bad field, never a ``TypeError``
or a ``KeyError`` from deep inside the code that uses it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path, PurePosixPath
from typing import Any

from ._shards import SCHEMA_VERSION, read_json
from ._spec import MAX_SAMPLES

__all__ = ["check_manifest", "read_manifest"]

_FORMAT = "cmtool-dataset"


def _what(value: Any) -> str:
    """Describe a JSON value for an error message: its kind, and a scalar's value."""
    if isinstance(value, dict):
        return "a JSON object"
    if isinstance(value, list):
        return "a JSON list"
    if value is None or isinstance(value, bool):
        return f"JSON {'null' if value is None else str(value).lower()}"
    return f"the JSON {'string' if isinstance(value, str) else 'number'} {_short(repr(value))}"


def _short(text: str) -> str:
    """Cut ``text`` to 40 characters: a message stays one readable line."""
    return text if len(text) <= 40 else text[:37] + "..."


def _key(name: str) -> str:
    """Quote a key of a field path as JSON (escapes included), cut to 40 characters."""
    return _short(json.dumps(name))


class _Fields:
    """The checks of one JSON object; errors name the field by its path from the top."""

    def __init__(self, value: Any, where: str = "") -> None:
        if not isinstance(value, dict):
            raise ValueError(f"field {where} is {_what(value)}, not an object")
        self.where = where
        self.value = value

    def path(self, key: str) -> str:
        """Path of ``key``: ``shards["shard-00000.h5"].sha256``, or ``seed`` at the top."""
        return f"{self.where}.{key}" if self.where else key

    def get(self, key: str, want: str, ok: Callable[[Any], bool], *, required: bool = True
            ) -> Any:
        if key not in self.value:
            if required:
                raise ValueError(f"field {self.path(key)} is missing")
            return None
        value = self.value[key]
        if not ok(value):
            raise ValueError(f"field {self.path(key)} is {_what(value)}, not {want}")
        return value

    def text(self, key: str) -> str:
        return self.get(key, "a string", lambda v: isinstance(v, str))

    def integer(self, key: str, lo: int, hi: float = math.inf) -> int:
        want = f"an integer >= {lo}" if hi == math.inf else f"an integer in [{lo}, {hi:.10g}]"
        return self.get(key, want, lambda v: _is_int(v, lo, hi))

    def table(self, key: str, *, required: bool = True) -> _Fields | None:
        """Return the object at ``key``; None if it is absent and not ``required``."""
        if key not in self.value and not required:
            return None
        return _Fields(self.get(key, "an object", lambda v: True), self.path(key))


def _is_int(value: Any, lo: int, hi: float) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and lo <= value <= hi


def _is_positive(value: Any) -> bool:
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0)


def _is_texts(value: Any) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


def _is_relative(value: Any) -> bool:
    """Tell whether ``value`` names a file inside the folder: relative, POSIX, no ``..``."""
    if not isinstance(value, str) or not value or "\\" in value or "\0" in value:
        return False
    path = PurePosixPath(value)
    return not path.is_absolute() and ".." not in path.parts and path.parts != ()


_RELATIVE = "a relative path inside the dataset folder"
_SHA256 = "a SHA-256 in hex"


def _is_sha256(value: Any) -> bool:
    return (isinstance(value, str) and len(value) == 64
            and all(c in "0123456789abcdef" for c in value))


def _check_file(fields: _Fields) -> None:
    """Check a checksummed file: its ``sha256`` and ``bytes``."""
    fields.get("sha256", _SHA256, _is_sha256)
    fields.integer("bytes", 0, 2**63 - 1)


def _check_entry(name: str, raw: Any) -> None:
    """Check one ``shards`` entry: a shard file, or a history batch with its ``files``."""
    entry = _Fields(raw, f"shards[{_key(name)}]")
    entry.integer("first_id", 0, MAX_SAMPLES - 1)
    entry.integer("n_samples", 1, MAX_SAMPLES)
    if name.startswith("batch-"):
        files = entry.table("files")
        assert files is not None  # required
        for rel, f in files.value.items():
            if not _is_relative(rel):
                raise ValueError(f"field {files.where} names {_short(repr(rel))}, not "
                                 f"{_RELATIVE}")
            _check_file(_Fields(f, f"{files.where}[{_key(rel)}]"))
    else:
        _check_file(entry)


def check_manifest(manifest: Any) -> dict[str, Any]:
    """Return ``manifest`` if every field that cmtool uses has its documented type.

    Raises
    ------
    ValueError
        Naming the first field that is missing or has the wrong type or range
        (``docs/dataset.md`` documents every field).
    """
    top = _Fields(manifest)
    top.get("format", repr(_FORMAT), lambda v: v == _FORMAT)
    top.get("schema", f"{SCHEMA_VERSION} (the schema this cmtool reads)",
            lambda v: _is_int(v, SCHEMA_VERSION, SCHEMA_VERSION))
    for key in ("cmtool_version", "name", "spec_sha256", "dtype"):
        top.text(key)
    top.table("spec")
    top.integer("seed", 0)
    n_samples = top.integer("n_samples", 1, MAX_SAMPLES)
    top.integer("n_shards", 1, n_samples)
    top.integer("samples_per_shard", 1)  # as the spec: one shard may hold more than it
    for key in ("fs_hz", "duration_s"):
        top.get(key, "a positive number", _is_positive)
    top.get("label_columns", "a list of strings", _is_texts)
    top.get("complete", "true or false", lambda v: isinstance(v, bool))
    for name, entry in top.get("shards", "an object", lambda v: isinstance(v, dict)).items():
        _check_entry(name, entry)
    for key in ("labels", "features"):
        table = top.table(key, required=False)
        if table is not None:
            table.get("file", _RELATIVE, _is_relative)
            table.get("sha256", _SHA256, _is_sha256)
            if key == "features":
                table.get("names", "a list of strings", _is_texts)
    history = top.table("history", required=False)
    if history is not None:
        history.get("assets", "a list of strings", _is_texts)
        history.integer("count", 1, MAX_SAMPLES)
    return manifest


def read_manifest(path: Path) -> dict[str, Any]:
    """Read and check the manifest at ``path``.

    Raises
    ------
    OSError
        If it cannot be read.
    ValueError
        If it is not valid JSON, not a regular file (a FIFO would block the
        read), or a field is missing or malformed (the message names it).
    """
    if path.exists() and not path.is_file():
        raise ValueError("it is not a regular file")
    return check_manifest(read_json(path))
