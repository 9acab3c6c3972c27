"""Reading and writing recordings.

Functions
---------
read_recording
    Read any supported format (detected from the content).
write_recording
    Write the cmtool HDF5 format v1, atomically.
write_stream, stream_recording
    The same, block by block, for recordings too long to hold in memory.
open_recording
    Open a v1 file lazily: header now, samples on request, channel views.
read_mat
    Any MATLAB .mat file (v4 to v7.3): a named data variable, or the only one.
read_cwru_mat, read_mfpt_mat, read_csv
    Importers for the CWRU and MFPT data sets and for plain CSV.
mat_variables
    The variables of a .mat file: name, shape, kind.
detect_format
    Name of a file's format.
"""

from ._csv import read_csv
from ._formats import FORMATS, detect_format, read_recording
from ._hdf5 import (
    HDF5_SUFFIXES,
    SCHEMA_VERSION,
    RecordingFile,
    open_recording,
    write_recording,
)
from ._matlab import MatVariable, mat_variables, read_cwru_mat, read_mat, read_mfpt_mat
from ._stream import stream_recording, write_stream

__all__ = [
    "FORMATS",
    "HDF5_SUFFIXES",
    "SCHEMA_VERSION",
    "MatVariable",
    "RecordingFile",
    "detect_format",
    "mat_variables",
    "open_recording",
    "read_csv",
    "read_cwru_mat",
    "read_mat",
    "read_mfpt_mat",
    "read_recording",
    "stream_recording",
    "write_recording",
    "write_stream",
]
