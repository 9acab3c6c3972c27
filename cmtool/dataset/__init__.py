"""Labelled synthetic-fault datasets from the dynamic bearing model, at scale.

A TOML spec says which bearings, speeds, loads, defects and model settings to
simulate, on a grid or a Latin hypercube, with a master seed and an optional
train/validation/test split grouped by physical parameters.
:func:`generate_dataset` simulates every sample into compressed HDF5 shards
(local processes, or a Dask cluster), writes the labels table and a manifest
with checksums, and resumes an interrupted run. ``docs/dataset.md`` documents
every spec key and the shard layout.

Public API
----------
load_spec, DatasetSpec, Sample
    Read and check a spec; the samples it implies, with their seeds.
generate_dataset, DatasetResult
    Simulate a spec into an output folder (``--resume`` semantics included).
verify_dataset, read_labels, read_shard, Shard
    Check a folder against its manifest; read its labels and shards.
LABEL_COLUMNS
    Columns of the labels table.
"""

from ._generate import DatasetResult, generate_dataset, read_labels, verify_dataset
from ._shards import LABEL_COLUMNS, Shard, read_shard
from ._spec import DatasetSpec, Sample, load_spec

__all__ = [
    "LABEL_COLUMNS",
    "DatasetResult",
    "DatasetSpec",
    "Sample",
    "Shard",
    "generate_dataset",
    "load_spec",
    "read_labels",
    "read_shard",
    "verify_dataset",
]
