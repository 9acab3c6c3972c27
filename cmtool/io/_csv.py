"""Importer for plain CSV recordings: one column per channel."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._validation import check_fs
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import RecordingError
from ..recording import Channel, Recording

__all__ = ["read_csv"]


def read_csv(path: str | Path, *, fs: float, unit: str | Sequence[str] = "g",
             bearing: BearingGeometry | None = None,
             condition: OperatingCondition | None = None,
             delimiter: str | None = None) -> Recording:
    """Read a CSV file with one column per channel.

    A first line that is not numeric is taken as the channel names; otherwise
    the channels are named ``ch0``, ``ch1``, ...

    Parameters
    ----------
    path : str or Path
    fs : float
        Sample rate [Hz].
    unit : str or sequence of str, optional
        Unit of every channel, or one per channel. Default ``'g'``.
    bearing, condition : optional
        Attached to the recording.
    delimiter : str or None, optional
        Column separator; default: ``','`` if the first line has one, else
        white space.
    """
    path = Path(path)
    fs = check_fs(fs)
    if not path.exists():
        raise RecordingError(f"No such file: {str(path)!r}.")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path.name}: cannot read as text ({exc}).") from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise RecordingError(f"{path.name}: the file is empty.")
    if delimiter is None:
        delimiter = "," if "," in lines[0] else None
    first = [c.strip() for c in lines[0].split(delimiter)]
    try:
        [float(c) for c in first]
        names = None
    except ValueError:
        names, lines = first, lines[1:]
    try:
        rows = [[float(c) for c in ln.split(delimiter)] for ln in lines]
        data = np.array(rows, dtype=np.float64)
    except ValueError as exc:
        raise RecordingError(f"{path.name}: non-numeric or ragged CSV data ({exc}).") from None
    if data.ndim != 2 or data.size == 0:
        raise RecordingError(f"{path.name}: no samples.")
    n_ch = data.shape[1]
    names = names or [f"ch{i}" for i in range(n_ch)]
    if len(names) != n_ch:
        raise RecordingError(f"{path.name}: {len(names)} header name(s) for {n_ch} column(s).")
    units = [unit] * n_ch if isinstance(unit, str) else list(unit)
    if len(units) != n_ch:
        raise RecordingError(f"{path.name}: {len(units)} unit(s) for {n_ch} channel(s).")
    return Recording(
        data=data.T, fs=fs,
        channels=tuple(Channel(name=n, unit=u) for n, u in zip(names, units, strict=True)),
        bearing=bearing, condition=condition,
        metadata={"original_file": path.name},
        processing=(f"imported from CSV {path.name}",),
    )
