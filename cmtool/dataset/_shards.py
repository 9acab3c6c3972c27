"""Dataset shards on disk: HDF5 files written atomically, the labels table, checksums.

Layout of one shard (``docs/dataset.md`` is the reference):

- root attributes ``cmtool_dataset_schema`` (1), ``cmtool_version``,
  ``spec_sha256``, ``shard``, ``first_id``, ``n_samples``, ``fs`` [Hz],
  ``duration_s``;
- ``/signals``, shape (n_samples, n_channels, n_time), float32 or float64,
  chunked one channel of one sample at a time and compressed, with attributes
  ``channels``, ``units`` and ``locations``;
- ``/labels``, one 1-D dataset per label column (attribute ``columns`` gives
  their order), the shard's rows of ``labels.csv``;
- ``/features`` (optional), shape (n_samples, n_features), attribute ``names``.
"""

from __future__ import annotations

import csv
import hashlib
import io
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .._atomic import atomic_output, raise_if_interrupted
from .._frozen import FrozenMapping
from .._json import strict_json
from .._validation import check_option, loads_json
from ..exceptions import RecordingError
from ._spec import Sample

__all__ = [
    "LABEL_COLUMNS",
    "SCHEMA_VERSION",
    "Shard",
    "file_sha256",
    "label_row",
    "labels_csv",
    "read_shard",
    "shard_name",
    "write_shard",
]

SCHEMA_VERSION = 1
LABEL_COLUMNS = (
    "id", "shard", "bearing", "fault_type", "fault_size_mm", "fault_depth_mm",
    "fault_position_deg", "inner_rpm", "outer_rpm", "rotation", "load_n", "slip",
    "resonance_hz", "resonance_damping", "snr_db", "seed", "split",
)
INT_COLUMNS = ("id", "seed")
STR_COLUMNS = ("shard", "bearing", "fault_type", "rotation", "split")
_CHUNK_TIME = 1 << 16


def shard_name(index: int) -> str:
    """File name of shard ``index``."""
    return f"shard-{index:05d}.h5"


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes, in hex."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def label_row(sample: Sample) -> dict[str, Any]:
    """Return the labels-table row of ``sample``."""
    return {
        "id": sample.index, "shard": shard_name(sample.shard), "bearing": sample.bearing,
        "fault_type": sample.fault_type, "fault_size_mm": sample.fault_size_mm,
        "fault_depth_mm": sample.fault_depth_mm,
        "fault_position_deg": sample.fault_position_deg, "inner_rpm": sample.inner_rpm,
        "outer_rpm": sample.outer_rpm, "rotation": sample.rotation, "load_n": sample.load_n,
        "slip": sample.slip, "resonance_hz": sample.resonance_hz,
        "resonance_damping": sample.resonance_damping, "snr_db": sample.snr_db,
        "seed": sample.seed, "split": sample.split,
    }


def labels_csv(rows: Iterable[Mapping[str, Any]], columns: Sequence[str] = LABEL_COLUMNS
               ) -> bytes:
    """Return the labels table as CSV bytes; floats in shortest round-trip form."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([repr(float(row[c])) if isinstance(row[c], float) else row[c]
                         for c in columns])
    return buf.getvalue().encode()


def _label_columns(rows: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    out = {}
    for col in LABEL_COLUMNS:
        values = [row[col] for row in rows]
        if col in STR_COLUMNS:
            out[col] = np.array(values, dtype=h5py.string_dtype())
        elif col in INT_COLUMNS:
            out[col] = np.array(values, dtype=np.int64)
        else:
            out[col] = np.array(values, dtype=np.float64)
    return out


def write_shard(path: Path, samples: Sequence[Sample],
                simulate_one: Callable[[Sample], Any], *, header: Mapping[str, Any],
                dtype: str, compression: str,
                features: Callable[[Any], Mapping[str, float]] | None = None) -> None:
    """Simulate ``samples`` one by one into a new shard published atomically at ``path``.

    Only one sample's signals are in memory at a time. The file is written
    under a hidden temporary name in the same folder and renamed to ``path``
    once complete and flushed to disk, so ``path`` never names a partial file.
    """
    check_option("compression", compression, ("gzip", "lzf", "none"))
    with (atomic_output(path, overwrite=True) as tmp,
          h5py.File(tmp, "w", libver="earliest") as f):
        for key, value in header.items():
            f.attrs[key] = value
        f.attrs["n_samples"] = len(samples)
        ds = None
        feats: np.ndarray | None = None
        names: list[str] = []
        for j, sample in enumerate(samples):
            rec = simulate_one(sample)
            if ds is None:
                ds = _create_signals(f, rec, len(samples), dtype, compression)
            if rec.data.shape != ds.shape[1:]:
                raise RecordingError(
                    f"Sample {sample.index} has signals of shape {rec.data.shape}, the "
                    f"shard holds {ds.shape[1:]}."
                )
            ds[j] = rec.data.astype(dtype, copy=False)
            raise_if_interrupted()
            if features is not None:
                values = features(rec)
                if feats is None:
                    names = list(values)
                    feats = np.full((len(samples), len(names)), np.nan)
                feats[j] = [values[n] for n in names]
        g = f.create_group("labels")
        g.attrs["columns"] = np.array(LABEL_COLUMNS, dtype=h5py.string_dtype())
        for col, values in _label_columns([label_row(s) for s in samples]).items():
            g.create_dataset(col, data=values)
        if feats is not None:
            fd = f.create_dataset("features", data=feats)
            fd.attrs["names"] = np.array(names, dtype=h5py.string_dtype())


def _create_signals(f: h5py.File, rec: Any, n: int, dtype: str, compression: str
                    ) -> h5py.Dataset:
    n_ch, n_time = rec.data.shape
    kwargs: dict[str, Any] = {"chunks": (1, 1, min(n_time, _CHUNK_TIME))}
    if compression != "none":
        kwargs.update(compression=compression, shuffle=True)
        if compression == "gzip":
            kwargs["compression_opts"] = 1  # level 4+ compresses noise no better, 1.6x slower
    ds = f.create_dataset("signals", shape=(n, n_ch, n_time), dtype=dtype, **kwargs)
    strings = h5py.string_dtype()
    ds.attrs["channels"] = np.array([c.name for c in rec.channels], dtype=strings)
    ds.attrs["units"] = np.array([c.unit for c in rec.channels], dtype=strings)
    ds.attrs["locations"] = np.array([c.location or "" for c in rec.channels], dtype=strings)
    return ds


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class Shard:
    """The contents of one dataset shard, as :func:`read_shard` returns them.

    Attributes
    ----------
    attrs : mapping
        Root attributes (``shard``, ``first_id``, ``fs``, ``spec_sha256``, ...).
    labels : mapping of str to ndarray
        One 1-D array per label column (text columns hold Python str).
    channels, units : tuple of str
        Names and units of the signal channels.
    signals : ndarray, shape (n_samples, n_channels, n_time), or None
        None when read with ``signals=False``.
    features : mapping of str to ndarray
        One 1-D array per exported feature; empty without feature export.
    """

    attrs: Mapping[str, Any]
    labels: Mapping[str, np.ndarray]
    channels: tuple[str, ...]
    units: tuple[str, ...]
    signals: np.ndarray | None
    features: Mapping[str, np.ndarray]

    @property
    def n_samples(self) -> int:
        """Number of samples in the shard."""
        return int(self.attrs["n_samples"])

    @property
    def fs(self) -> float:
        """Sample rate of the signals [Hz]."""
        return float(self.attrs["fs"])


def read_shard(path: str | Path, *, signals: bool = True) -> Shard:
    """Read one dataset shard: attributes, labels, signals and features.

    Parameters
    ----------
    path : str or Path
        A ``shard-NNNNN.h5`` file.
    signals : bool, optional
        Read the signals too (default); False reads only the small parts.

    Returns
    -------
    Shard

    Raises
    ------
    RecordingError
        If the file is not a cmtool dataset shard.
    """
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RecordingError(f"Cannot open dataset shard {str(path)!r}: {exc}") from None
    with f:
        if f.attrs.get("cmtool_dataset_schema") != SCHEMA_VERSION or "signals" not in f:
            raise RecordingError(f"{str(path)!r} is not a cmtool dataset shard (schema 1).")
        attrs = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in f.attrs.items()}
        labels = {}
        for col in f["labels"].attrs["columns"]:
            col = col.decode() if isinstance(col, bytes) else str(col)
            data = f["labels"][col]
            labels[col] = (np.array(data.asstr()[()], dtype=object) if col in STR_COLUMNS
                           else data[()])
        ds = f["signals"]
        features = {}
        if "features" in f:
            names = [str(n) for n in f["features"].attrs["names"].astype(str)]
            table = f["features"][()]
            features = {n: table[:, k] for k, n in enumerate(names)}
        return Shard(
            attrs=FrozenMapping(attrs), labels=FrozenMapping(labels),
            channels=tuple(ds.attrs["channels"].astype(str)),
            units=tuple(ds.attrs["units"].astype(str)),
            signals=ds[()] if signals else None, features=FrozenMapping(features),
        )


def read_json(path: Path) -> dict[str, Any]:
    """Read a JSON object that this package wrote (a damaged one raises ValueError)."""
    value = loads_json(path.read_text(encoding="utf-8"))
    if not isinstance(value, dict):
        raise ValueError(f"it holds a JSON {type(value).__name__}, not an object")
    return value


def json_bytes(value: Any) -> bytes:
    """Canonical, stable, strict JSON bytes (sorted keys, indented; NaN and inf as null)."""
    return (strict_json(value, sort_keys=True, indent=1) + "\n").encode()
