"""One reader that detects the format (ObsPy's isFormat/readFormat pattern)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..exceptions import RecordingError
from ..recording import Recording
from ._csv import read_csv
from ._hdf5 import is_hdf5, read_cmtool_hdf5
from ._matlab import is_cwru_mat, is_mfpt_mat, read_cwru_mat, read_mfpt_mat

__all__ = ["FORMATS", "detect_format", "read_recording"]


def _is_csv(path: Path) -> bool:
    return path.suffix.lower() in (".csv", ".txt")


FORMATS: dict[str, tuple[Callable[[Path], bool], Callable[..., Recording]]] = {
    "cmtool-h5": (is_hdf5, read_cmtool_hdf5),
    "mfpt-mat": (is_mfpt_mat, read_mfpt_mat),
    "cwru-mat": (is_cwru_mat, read_cwru_mat),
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
    path = Path(path)
    if not path.exists():
        raise RecordingError(f"No such file: {str(path)!r}.")
    if path.is_dir():
        raise RecordingError(f"{str(path)!r} is a directory, not a recording.")
    for name, (is_format, _) in FORMATS.items():
        if is_format(path):
            return name
    if path.suffix.lower() in (".h5", ".hdf5"):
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
        ``bearing``, ``rpm``, ``channels`` for ``cwru-mat``; ``fs``, ``unit``
        for ``csv`` (see :func:`read_cwru_mat`, :func:`read_mfpt_mat`,
        :func:`read_csv`).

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
        raise RecordingError(
            f"{Path(path).name}: {why}; give {option}= or convert it first with "
            f"'cmtool convert {Path(path).name} --{option} VALUE -o OUT.h5'.")
    try:
        return reader(Path(path), **options)
    except TypeError as exc:
        raise RecordingError(f"{Path(path).name} ({name}): {exc}") from None
