"""Which asset and measurement point a recording belongs to, and when it was taken.

The recording format carries the identity as ``/metadata`` attributes ``asset``
and ``measurement_point`` beside the root attribute ``start_time``
(``docs/recording-format.md``); :class:`~cmtool.Recording` and the open file
give them as the fields ``asset``, ``measurement_point`` and ``start_time``.
This module is the one place of the monitor that reads them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from ..exceptions import RecordingError
from ..recording import control_character

__all__ = ["Identity", "folder_asset", "folder_note", "identity_of", "label_of", "time_key"]


@dataclass(frozen=True, slots=True)
class Identity:
    """Asset, measurement point and start time of one recording.

    Attributes
    ----------
    asset : str
        The machine (or bearing position) the recording belongs to.
    measurement_point : str
        The sensor position on that asset; ``''`` when the file does not say.
    start_time : datetime or None
        When the recording started; None when the file does not say.
    asset_from_file : bool
        True when the file names no asset and the folder name stands in.
    """

    asset: str
    measurement_point: str
    start_time: datetime | None
    asset_from_file: bool = False


def _text(value: Any) -> str:
    return "" if value is None else str(value).strip()


def folder_asset(path: str | os.PathLike[str]) -> str:
    """Return the asset of a file that names none: the name of the folder it is found in.

    For a symbolic link, the folder holding the link, not its target's, as the
    file is reported by its path.

    Raises
    ------
    RecordingError
        If the folder's name holds a control character.
    """
    asset = Path(os.path.abspath(path)).parent.name
    # a name goes into CSV rows and one-line summaries, which a line break would split
    bad = control_character(asset)
    if bad is not None:
        raise RecordingError(f"the file names no asset and its folder's name, {asset!r}, "
                             f"holds the control character {bad}; give the recording "
                             f"an asset")
    return asset


def label_of(asset: str, measurement_point: str) -> str:
    """Return ``asset / measurement_point``, or ``asset`` alone when it names no point."""
    return f"{asset} / {measurement_point}" if measurement_point else asset


def folder_note(asset: str) -> str:
    """Return the note of a trend point whose asset is the folder name ``asset``."""
    return f"the file names no asset: the folder name {asset!r} stands in"


def identity_of(recording: Any, path: str | Path | None = None) -> Identity:
    """Return the identity of a recording (or an open recording file).

    Parameters
    ----------
    recording : Recording or RecordingFile
        Anything with ``asset``, ``measurement_point`` and ``start_time``.
    path : str or Path, optional
        Its file; the folder name is the asset when the file names none
        (the usual layout of one folder per machine). For a symbolic link,
        the folder holding the link, not its target's.

    Returns
    -------
    Identity

    Raises
    ------
    RecordingError
        If the folder name would stand in and holds a control character.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool import Channel, Recording
    >>> rec = Recording(data=np.zeros((1, 8)), fs=8.0, channels=[Channel(name="a", unit="g")],
    ...                 asset="pump-3", measurement_point="DE")
    >>> ident = identity_of(rec)
    >>> print(ident.asset, ident.measurement_point, ident.start_time)
    pump-3 DE None
    """
    asset = _text(getattr(recording, "asset", None))
    point = _text(getattr(recording, "measurement_point", None))
    from_file = not asset
    if from_file:
        asset = folder_asset(path) if path is not None else "unknown"
    start = getattr(recording, "start_time", None)
    return Identity(asset=asset, measurement_point=point,
                    start_time=start if isinstance(start, datetime) else None,
                    asset_from_file=from_file)


_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)
_MICROSECOND = timedelta(microseconds=1)


def time_key(start: datetime | None) -> tuple[int, int]:
    """Sort key of a start time: known times first, in time order.

    A time without a zone is taken as UTC, so that files with and without a
    zone can be ordered together. The instant is counted in whole
    microseconds, the resolution of a ``datetime``: a float timestamp would
    make two times 1 us apart equal after about the year 2240.
    """
    if start is None:
        return (1, 0)
    if start.tzinfo is None:
        start = start.replace(tzinfo=UTC)
    return (0, (start - _EPOCH) // _MICROSECOND)
