"""Importers for the public CWRU and MFPT bearing data sets (MATLAB ``.mat`` v5)."""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io
from scipy.io.matlab import MatReadError

from .._validation import check_fs
from ..bearing import BearingGeometry, OperatingCondition, get_bearing
from ..exceptions import InvalidParameterError, RecordingError
from ..recording import Channel, Recording

__all__ = ["is_cwru_mat", "is_mfpt_mat", "read_cwru_mat", "read_mfpt_mat"]

logger = logging.getLogger(__name__)

_CWRU_VAR = re.compile(r"^X(\d+)_(DE|FE|BA)_time$")
_CWRU_LOCATIONS = {"DE": "drive end", "FE": "fan end", "BA": "base"}
_LBF = 4.4482216152605  # N per pound-force
# Normal-baseline records of the CWRU set are 48 kHz, though often read as 12 kHz.
_CWRU_48K_BASELINES = {97, 98, 99, 100}


def _loadmat(path: Path) -> dict[str, Any]:
    if not path.exists():
        raise RecordingError(f"No such file: {str(path)!r}.")
    try:
        return scipy.io.loadmat(path)
    except NotImplementedError:
        raise RecordingError(f"{path.name}: MATLAB v7.3 files are HDF5; "
                             "export as v5 or convert with h5py.") from None
    except (MatReadError, ValueError, OSError, TypeError) as exc:
        raise RecordingError(f"{path.name} is not a readable MATLAB .mat file ({exc}).") from None


def _variables(path: Path) -> set[str]:
    try:
        with open(path, "rb") as fh:
            if not fh.read(10).startswith(b"MATLAB"):  # the v5 header's text
                return set()
        return {name for name, _, _ in scipy.io.whosmat(path)}
    except (MatReadError, ValueError, OSError, TypeError, IndexError, NotImplementedError):
        return set()


def is_cwru_mat(path: str | Path) -> bool:
    """Return True if ``path`` is a .mat file with CWRU ``XNNN_DE_time``-style variables."""
    return any(_CWRU_VAR.match(v) for v in _variables(Path(path)))


def is_mfpt_mat(path: str | Path) -> bool:
    """Return True if ``path`` is a .mat file with an MFPT ``bearing`` struct."""
    return "bearing" in _variables(Path(path))


def read_cwru_mat(path: str | Path, *, fs: float,
                  bearing: str | Path | BearingGeometry = "skf-6205",
                  rpm: float | None = None, radial_load: float = 0.0,
                  channels: Sequence[str] | None = None) -> Recording:
    """Read a CWRU Bearing Data Center record.

    Parameters
    ----------
    path : str or Path
        A ``.mat`` file with variables ``XNNN_DE_time``, ``XNNN_FE_time``,
        ``XNNN_BA_time`` (acceleration in g) and optionally ``XNNNRPM``.
    fs : float
        Sample rate [Hz]; the files do not store it (12000 or 48000; the
        normal baselines 97-100 are 48 kHz).
    bearing : str, Path or BearingGeometry, optional
        The monitored bearing; default the drive-end SKF 6205.
    rpm : float or None, optional
        Shaft (inner-race) speed [rpm]; default the file's ``XNNNRPM``.
    radial_load : float, optional
        Radial load [N] if known (the data set gives motor load in hp only).
    channels : sequence of {'DE', 'FE', 'BA'}, optional
        Channels to keep, in order; default all present.

    Returns
    -------
    Recording
        Channels named ``DE``, ``FE``, ``BA`` in g; outer race stationary.
    """
    path = Path(path)
    fs = check_fs(fs)
    content = _loadmat(path)
    found: dict[str, tuple[int, np.ndarray]] = {}
    for name, value in content.items():
        m = _CWRU_VAR.match(name)
        if m:
            found.setdefault(m.group(2), (int(m.group(1)), value))
    if not found:
        raise RecordingError(f"{path.name}: no CWRU variables XNNN_DE_time/_FE_time/_BA_time "
                             f"(found {sorted(k for k in content if not k.startswith('__'))}).")
    wanted = list(channels) if channels is not None else [c for c in ("DE", "FE", "BA")
                                                          if c in found]
    for ch in wanted:
        if ch not in found:
            raise RecordingError(f"{path.name}: no {ch} channel; the file has "
                                 f"{', '.join(sorted(found))}.")
    lengths = {found[c][1].size for c in wanted}
    if len(lengths) != 1:
        raise RecordingError(f"{path.name}: channels {wanted} have different lengths {lengths}.")
    data = np.vstack([np.asarray(found[c][1], dtype=np.float64).ravel() for c in wanted])
    record = found[wanted[0]][0]
    if rpm is None:
        rpm_vars = [k for k in content if re.fullmatch(r"X\d+RPM", k)]
        if not rpm_vars:
            raise RecordingError(f"{path.name}: no XNNNRPM variable; give the speed (rpm).")
        rpm = float(np.asarray(content[rpm_vars[0]]).ravel()[0])
    if record in _CWRU_48K_BASELINES and fs != 48000:
        logger.warning("%s: CWRU normal baseline %d is 48 kHz data, read here at %g Hz",
                       path.name, record, fs)
    geometry = get_bearing(bearing)
    return Recording(
        data=data, fs=fs,
        channels=tuple(Channel(name=c, unit="g", location=_CWRU_LOCATIONS[c]) for c in wanted),
        bearing=geometry,
        condition=OperatingCondition.from_rpm(rpm, 0.0, radial_load=radial_load),
        metadata={"source": "CWRU Bearing Data Center", "record": record,
                  "original_file": path.name},
        processing=(f"imported from CWRU record {record} ({path.name})",),
    )


def _field(struct: np.ndarray, name: str, path: Path) -> Any:
    if name not in (struct.dtype.names or ()):
        raise RecordingError(f"{path.name}: the 'bearing' struct lacks the field {name!r} "
                             f"(has {struct.dtype.names}).")
    return struct[name][0, 0]


def read_mfpt_mat(path: str | Path, *,
                  bearing: str | Path | BearingGeometry = "mfpt") -> Recording:
    """Read an MFPT Society bearing fault data set record.

    Parameters
    ----------
    path : str or Path
        A ``.mat`` file with a struct ``bearing`` holding ``gs`` (acceleration,
        g), ``sr`` or ``rate`` fields (sample rate; shaft rate in Hz) and
        ``load`` (radial load in lbf, as a string or number).
    bearing : str, Path or BearingGeometry, optional
        Default the MFPT test bearing.

    Returns
    -------
    Recording
        One channel ``gs`` in g; shaft speed from ``rate``, outer race
        stationary, load converted to N.
    """
    path = Path(path)
    content = _loadmat(path)
    if "bearing" not in content:
        raise RecordingError(f"{path.name}: no MFPT 'bearing' struct.")
    struct = content["bearing"]
    if struct.dtype.names is None:
        raise RecordingError(f"{path.name}: 'bearing' is not a struct.")
    gs = np.asarray(_field(struct, "gs", path), dtype=np.float64).ravel()
    sr = float(np.asarray(_field(struct, "sr", path)).ravel()[0])
    rate = float(np.asarray(_field(struct, "rate", path)).ravel()[0])
    load_n = 0.0
    if "load" in struct.dtype.names:
        raw = np.asarray(struct["load"][0, 0]).ravel()
        try:
            load_n = float(raw[0]) * _LBF
        except (ValueError, IndexError):
            logger.warning("%s: unreadable load %r; using 0 N", path.name, raw)
    try:
        fs = check_fs(sr)
    except InvalidParameterError as exc:
        raise RecordingError(f"{path.name}: {exc}") from None
    return Recording(
        data=gs[np.newaxis, :], fs=fs, channels=(Channel(name="gs", unit="g"),),
        bearing=get_bearing(bearing),
        condition=OperatingCondition(inner_race_hz=rate, outer_race_hz=0.0,
                                     radial_load=load_n),
        metadata={"source": "MFPT Society bearing fault data set",
                  "original_file": path.name},
        processing=(f"imported from MFPT file {path.name}",),
    )
