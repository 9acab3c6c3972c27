"""Write a v1 HDF5 recording block by block, for signals too long to hold in memory."""

from __future__ import annotations

import contextlib
import logging
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import ArrayLike

from .._atomic import atomic_output, check_output_path, raise_if_interrupted
from ..exceptions import InvalidParameterError, RecordingError
from ..recording import Channel, Recording, check_si_range
from ._hdf5 import create_data, write_attributes

__all__ = ["RecordingStream", "estimated_size", "stream_recording", "write_stream"]

logger = logging.getLogger(__name__)


class RecordingStream:
    """The open ``/data`` of a recording being streamed (see :func:`stream_recording`).

    Parameters
    ----------
    dataset : h5py.Dataset
        The ``/data`` being written.
    channels : tuple of Channel, optional
        One per row: with them a block whose samples overflow float64 in SI
        (1e308 g) is refused, as :class:`~cmtool.Recording` refuses it.
    path : str or Path, optional
        The file's final name, for the messages.
    """

    def __init__(self, dataset: h5py.Dataset, channels: tuple[Channel, ...] = (),
                 path: str | Path | None = None) -> None:
        self._ds = dataset
        self._channels = tuple(channels)
        self._path = None if path is None else Path(path)
        self.written = 0
        self.blocks = 0
        self.refused: str | None = None
        """Why a block was refused, or None: after a refusal the file is not kept."""

    @property
    def n_samples(self) -> int:
        """Samples the recording will hold."""
        return int(self._ds.shape[1])

    def _refuse(self, reason: str) -> RecordingError:
        where = "" if self._path is None else f" written to {str(self._path)!r}"
        self.refused = f"Block {self.blocks} (from 0){where}: {reason}"
        return RecordingError(f"{self.refused}; the file is not kept.")

    def write(self, block: ArrayLike) -> None:
        """Append ``block`` (n_channels, k) to the samples written so far.

        Raises
        ------
        RecordingError
            If the block does not fit (shape, more samples than ``n_samples``;
            nothing is written). If it holds what a recording refuses (a NaN or
            Inf sample, a value beyond the largest of the file's dtype, such as
            1e300 into float32 data, or one that overflows float64 in SI), naming
            the block, channel and sample: nothing of it is written, no block is
            taken after it, and the file is not kept even if the error is caught.
        """
        if self.refused is not None:
            raise RecordingError(f"{self.refused}; the stream takes no more blocks and the "
                                 "file is not kept.")
        data = np.asarray(block)
        if data.ndim != 2 or data.shape[0] != self._ds.shape[0]:
            raise RecordingError(f"A block of shape {data.shape} does not fit a recording of "
                                 f"{self._ds.shape[0]} channels.")
        end = self.written + data.shape[1]
        if end > self.n_samples:
            raise RecordingError(f"{end} samples written to a recording of {self.n_samples}.")
        if data.dtype.kind not in "biuf":
            raise self._refuse(f"the block holds {data.dtype} values, not samples")
        with np.errstate(over="ignore", invalid="ignore"):  # 1e300 in float32: refused below
            samples = data.astype(self._ds.dtype, copy=False)  # as the file stores them
        finite = np.isfinite(samples)
        if not finite.all():
            row, col = (int(i) for i in np.argwhere(~finite)[0])
            value = data[row, col]
            name = self._channels[row].name if self._channels else row
            if np.isfinite(value):
                reason = (f"{float(value):g}, beyond the largest {self._ds.dtype} "
                          f"({float(np.finfo(self._ds.dtype).max):g}), the dtype of the "
                          "template's data; give the template float64 data")
            else:
                reason = f"{float(value)!r}; a recording holds finite samples only"
            raise self._refuse(f"channel {name!r}, sample {self.written + col} (from 0) is "
                               f"{reason}")
        if self._channels:
            try:
                check_si_range(samples, self._channels, start=self.written)
            except RecordingError as exc:
                raise self._refuse(str(exc)[:1].lower() + str(exc)[1:].rstrip(".")) from None
        self._ds[:, self.written:end] = samples
        self.written = end
        self.blocks += 1
        raise_if_interrupted()  # Ctrl-C / SIGTERM end the write between blocks


@contextlib.contextmanager
def stream_recording(path: str | Path, template: Recording, n_samples: int, *,
                     overwrite: bool = False, compression: str | None = "gzip"
                     ) -> Iterator[RecordingStream]:
    """Open ``path`` for a recording of ``n_samples`` written block by block.

    Everything but the samples (channels, fs, bearing, condition, truth, ...) comes
    from ``template``, whose own data is not written. The file appears under
    ``path`` only when the block ends without an exception, no block was refused
    and every sample was written (:func:`cmtool._atomic.atomic_output`: a hidden
    ``.part`` file until then, removed on any exception).

    Parameters
    ----------
    path : str or Path
    template : Recording
        The recording's description; ``template.data`` sets the dtype.
    n_samples : int
        Samples per channel that the block will write, > 0.
    overwrite : bool, optional
        Replace an existing file.
    compression : {'gzip', None}, optional
        Compression of ``/data``, as in :func:`~cmtool.io.write_recording`.

    Yields
    ------
    RecordingStream
        ``.write(block)`` appends ``(n_channels, k)`` samples.

    Raises
    ------
    RecordingError
        If fewer or more samples than ``n_samples`` were written, or a block was
        refused (see :meth:`RecordingStream.write`: NaN, Inf, a value beyond the
        template's dtype), even if that error was caught inside the block. The
        file is then not kept, and an existing file under ``path`` stays as it was.

    Examples
    --------
    >>> import tempfile
    >>> from cmtool import Channel, Recording
    >>> from cmtool.io import read_recording
    >>> head = Recording(data=np.zeros((1, 1)), fs=1000.0, channels=[Channel(name="a", unit="g")])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     with stream_recording(f"{tmp}/s.h5", head, 6) as out:
    ...         out.write(np.ones((1, 4)))
    ...         out.write(np.full((1, 2), 2.0))
    ...     print(read_recording(f"{tmp}/s.h5").data)
    [[1. 1. 1. 1. 2. 2.]]
    """
    if not isinstance(template, Recording):
        raise TypeError(f"template must be a Recording, got {type(template).__name__}")
    if isinstance(n_samples, bool) or not isinstance(n_samples, int | np.integer) \
            or n_samples < 1:
        raise RecordingError(f"A recording needs at least one sample, not {n_samples!r}.")
    speed, last = template.speed, (n_samples - 1) / template.fs
    if speed is not None and not speed.covers(0.0, last):  # before any sample is streamed
        raise RecordingError(f"The template's speed profile spans {speed.start:.6g}-"
                             f"{speed.stop:.6g} s but the {n_samples} samples span "
                             f"0-{last:.6g} s; it must cover them all.")
    path = Path(path)
    with atomic_output(path, overwrite=overwrite) as tmp, h5py.File(tmp, "w") as f:
        ds = create_data(f, template, int(n_samples), compression)
        stream = RecordingStream(ds, template.channels, path)
        yield stream
        if stream.refused is not None:  # the error was caught inside the block
            raise RecordingError(f"{stream.refused}; the file is not kept.")
        if stream.written != stream.n_samples:
            raise RecordingError(f"{stream.written} of {stream.n_samples} samples were "
                                 f"written to {str(path)!r}; the file is not kept.")
        write_attributes(f, ds, template)
    logger.info("wrote %s (%d ch x %d samples, streamed)", path, template.n_channels,
                n_samples)


def write_stream(stream: Any, path: str | Path, *, overwrite: bool = False,
                 compression: str | None = "gzip") -> Path:
    """Write a recording that comes block by block, such as a ``SimulationStream``.

    ``stream`` needs ``template`` (a :class:`~cmtool.Recording` describing the
    file), ``n_samples`` and ``blocks()`` (an iterable of ``(n_channels, k)``
    arrays); see :func:`stream_recording` for the file.

    Raises
    ------
    InvalidParameterError
        If the file cannot be written (existing file without ``overwrite``,
        missing folder, an existing folder under the name), or the disk has not
        room for the estimated size (checked before any block is computed).
    """
    path = Path(path)
    check_output_path(path, overwrite=overwrite)
    template = stream.template
    need = estimated_size(template, stream.n_samples)
    free = shutil.disk_usage(path.parent).free
    if need > free:
        raise InvalidParameterError(
            f"{str(path)!r} would take about {need / 1e9:.3g} GB ({template.n_channels} "
            f"channels x {stream.n_samples} samples of {template.data.dtype}) but "
            f"{free / 1e9:.3g} GB are free there; shorten the duration or lower fs.")
    with stream_recording(path, template, stream.n_samples, overwrite=overwrite,
                          compression=compression) as out:
        for block in stream.blocks():
            out.write(block)
    return path


def estimated_size(template: Recording, n_samples: int) -> int:
    """Bytes a recording of ``n_samples`` like ``template`` takes, uncompressed.

    Compression usually saves little on vibration signals (float64: 10-20 %), so
    this is the size to plan for.
    """
    return int(template.n_channels * n_samples * template.data.dtype.itemsize) + (1 << 16)
