"""One reader that detects the format (ObsPy's isFormat/readFormat pattern)."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..exceptions import RecordingError
from ..recording import Recording
from ._csv import read_csv
from ._files import CONVERT_OPTIONS, convert_hint, input_file, option_text
from ._hdf5 import HDF5_SUFFIXES, is_hdf5, read_cmtool_hdf5
from ._matlab import (
    is_cwru_mat,
    is_mat,
    is_mat73,
    is_mfpt_mat,
    read_cwru_mat,
    read_mat,
    read_mfpt_mat,
)

__all__ = ["FORMATS", "detect_format", "read_recording"]


def _is_csv(path: Path) -> bool:
    return path.suffix.lower() in (".csv", ".txt")


def _is_cmtool_h5(path: Path) -> bool:
    return is_hdf5(path) and not is_mat73(path)  # a v7.3 .mat file is HDF5 too


FORMATS: dict[str, tuple[Callable[[Path], bool], Callable[..., Recording]]] = {
    "cmtool-h5": (_is_cmtool_h5, read_cmtool_hdf5),
    "mfpt-mat": (is_mfpt_mat, read_mfpt_mat),
    "cwru-mat": (is_cwru_mat, read_cwru_mat),
    "mat": (is_mat, read_mat),
    "csv": (_is_csv, read_csv),
}
"""Format name -> (detector, reader); detectors are tried in this order."""

# Options a format cannot do without, and why (the file does not store them).
_REQUIRED = {
    "cwru-mat": ("fs", "a CWRU .mat file does not store its sample rate (12000 or 48000 Hz)"),
    "csv": ("fs", "a CSV file does not store its sample rate"),
}


def detect_format(path: str | Path) -> str:
    """Return the name of the format of ``path`` (a key of :data:`FORMATS`)."""
    path = input_file(path)
    for name, (is_format, _) in FORMATS.items():
        if is_format(path):
            return name
    if path.suffix.lower() in HDF5_SUFFIXES:
        raise RecordingError(f"{path.name} is not an HDF5 file.")
    raise RecordingError(f"{path.name}: unknown recording format; tried "
                         f"{', '.join(FORMATS)}.")


def read_recording(path: str | Path, *, format: str | None = None,
                   **options: Any) -> Recording:
    """Read a recording in any supported format.

    Parameters
    ----------
    path : str or Path
    format : str or None, optional
        A key of :data:`FORMATS`; default: detected from the content.
    **options
        Passed to the format's reader: ``channels`` for ``cmtool-h5``; ``fs``,
        ``bearing``, ``rpm``, ``channels`` for ``cwru-mat``; ``variable``,
        ``fs``, ``unit``, ``bearing``, ``condition`` for any other ``mat``;
        ``fs``, ``unit`` for ``csv`` (see :func:`read_cwru_mat`,
        :func:`read_mfpt_mat`, :func:`read_mat`, :func:`read_csv`).

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Missing, unreadable or malformed file, or no format fits.
    """
    name = detect_format(path) if format is None else format
    if name not in FORMATS:
        raise RecordingError(f"Unknown format {name!r}; known formats are "
                             f"{', '.join(FORMATS)}.")
    reader = FORMATS[name][1]
    if name in _REQUIRED and _REQUIRED[name][0] not in options:
        option, why = _REQUIRED[name]
        raise RecordingError(f"{Path(path).name}: {why}; "
                             f"{option_text(convert_hint(path, [option]), f'{option}=VALUE')}.")
    try:
        return reader(Path(path), **options)
    except TypeError as exc:
        raise RecordingError(f"{Path(path).name} ({name}): {exc}") from None
    except RecordingError as exc:
        # the remedy such a reader names is one of its options, which on the command line
        # only convert takes: diagnose, trend and report read the file without them
        named = [o for o in CONVERT_OPTIONS if re.search(rf"(?<![\w-])--{o}\b", str(exc))]
        if not named or name == "cmtool-h5" or "cmtool convert" in str(exc):
            raise
        raise type(exc)(f"{str(exc).rstrip('.')}; {convert_hint(path, named)}.") from None

