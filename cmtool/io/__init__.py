"""Reading and writing recordings.

Functions
---------
read_recording
    Read any supported format (detected from the content).
write_recording
    Write the cmtool HDF5 format v1, atomically.
open_recording
    Open a v1 file lazily: header now, samples on request, channel views.
read_cwru_mat, read_mfpt_mat, read_csv
    Importers for the CWRU and MFPT data sets and for plain CSV.
detect_format
    Name of a file's format.
"""

from ._csv import read_csv
from ._formats import FORMATS, detect_format, read_recording
from ._hdf5 import SCHEMA_VERSION, RecordingFile, open_recording, write_recording
from ._matlab import read_cwru_mat, read_mfpt_mat

__all__ = [
    "FORMATS",
    "SCHEMA_VERSION",
    "RecordingFile",
    "detect_format",
    "open_recording",
    "read_csv",
    "read_cwru_mat",
    "read_mfpt_mat",
    "read_recording",
    "write_recording",
]
