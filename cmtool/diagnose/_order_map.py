"""The order-versus-time map of a diagnosis at varying speed."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._validation import check_in_range, check_int, invalid
from ..bearing import fault_phase
from ..dsp import angular_resample, band_envelope
from ..dsp._angular import UpsamplingError
from ..exceptions import InvalidParameterError
from ..recording import Recording
from ._lines import LINE_LABELS
from ._results import DiagnosisResult

__all__ = ["OrderMap", "order_map"]

_LINE = {"inner_race": "bpfi", "outer_race": "bpfo", "rolling_element": "two_bsf"}


class OrderMap(NamedTuple):
    """A spectrogram in orders of a fault phase (``plot_order_map`` draws it).

    Its arrays are read-only, in its copies and pickles too.
    """

    times: np.ndarray
    """Centre of each window [s]."""
    orders: np.ndarray
    """Orders of the fault phase."""
    db: np.ndarray
    """Power, shape ``(len(times), len(orders))``, in dB over each window's median."""
    fault: str
    """The fault whose phase is the abscissa."""
    line: str
    """Its fault line (``"BPFI"``, ``"BPFO"`` or ``"2xBSF"``)."""
    band_hz: tuple[float, float]
    """The demodulation band [Hz]."""

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return _frozen_order_map, tuple(self)


def _frozen_order_map(*fields: Any) -> OrderMap:
    # numpy pickles (and deep-copies) an array without its read-only flag
    for value in fields[:3]:
        value.setflags(write=False)
    return OrderMap(*fields)


def order_map(recording: Any, result: Any, *, cycles: int = 64,
              max_order: float = 6.5) -> OrderMap:
    """Map the order of the fault phase against time.

    The squared envelope of the result's demodulation band, resampled on the
    phase of the decided (or strongest) fault line, in windows of ``cycles``
    cycles that overlap by half; each window in dB over its own median. A
    defect stays at orders 1, 2, 3, ... however both speeds move.

    Parameters
    ----------
    recording : Recording
        The recording diagnosed, with its speed profile (``recording.speed``) or
        the result's.
    result : DiagnosisResult
        Its bearing is the one diagnosed (``bearing=`` of ``diagnose``), else the
        recording's.
    cycles : int, optional
        Fault-phase cycles per window, at least 1 (the order resolution is
        ``1 / cycles``).
    max_order : float, optional
        Highest order mapped, above 0.25 (two samples per cycle of the phase).

    Returns
    -------
    OrderMap

    Raises
    ------
    InvalidParameterError
        Without a speed profile or a demodulation band, a bad ``cycles`` or
        ``max_order``, or when the recording holds fewer than ``2 * cycles`` cycles.
    TypeError
        If ``recording`` is not a Recording or ``result`` not a DiagnosisResult.

    Examples
    --------
    >>> from cmtool.diagnose import diagnose, order_map
    >>> from cmtool.plotting import plot_order_map
    >>> m = order_map(recording, diagnose(recording))  # doctest: +SKIP
    >>> plot_order_map(m)                               # doctest: +SKIP
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    if not isinstance(result, DiagnosisResult):  # else an AttributeError: no 'speed'
        raise TypeError(f"result must be a DiagnosisResult, got {type(result).__name__}")
    cycles = check_int("cycles", cycles, minimum=1)
    # fewer than 2 samples per cycle of the phase would resolve no order at all
    max_order = check_in_range("max_order", max_order, "orders above 0.25",
                               lambda v: v > 0.25)
    speed = result.speed if result.speed is not None else recording.speed
    if speed is None or result.band_hz is None:
        raise InvalidParameterError("The order map needs a speed profile and a demodulation "
                                    "band (a result read on the fault phase).")
    if not result.is_faulty and not result.evidence:  # built by hand: max() of nothing
        raise InvalidParameterError("The order map needs a decided fault or the evidence of "
                                    "a fault family (the result holds neither).")
    fault = str(result.fault) if result.is_faulty else max(
        result.evidence, key=lambda e: e.log10_p).fault
    line = _LINE[fault]
    # the bearing diagnosed: given to diagnose() it need not be the recording's
    bearing = result.bearing if result.bearing is not None else recording.bearing
    x = recording.channel_si(result.channel)
    top = float(np.max(np.abs(speed.speed_at(np.linspace(0, recording.duration, 256))))) or 1.0
    ff = result.fault_frequencies
    rate = max(ff.bpfi, ff.bpfo, ff.two_bsf) / max(abs(ff.inner_race_hz), abs(ff.outer_race_hz),
                                                  1e-9)
    env = band_envelope(x, recording.fs, result.band_hz, fmax=2 * max_order * rate * top)
    spc = int(2 ** np.ceil(np.log2(4 * max_order)))
    try:
        y, cyc = angular_resample(env.values, env.fs,
                                  lambda t: fault_phase(bearing, speed, line, t),
                                  samples_per_cycle=spc)
    except UpsamplingError:
        # spc follows from max_order alone: name the parameter the caller gave
        raise invalid("max_order", "orders above 0.25 that the band's envelope resolves "
                      "(at most 64 angular samples per envelope sample)", max_order) from None
    win = cycles * spc
    if y.size < 2 * win:
        raise InvalidParameterError(f"The recording holds {cyc[-1] - cyc[0]:.0f} cycles of "
                                    f"the fault phase; the map needs at least {2 * cycles}.")
    starts = np.arange(0, y.size - win + 1, win // 2)
    frames = np.stack([y[a:a + win] - y[a:a + win].mean() for a in starts]) * np.hanning(win)
    power = np.abs(np.fft.rfft(frames, axis=1)) ** 2
    orders = np.fft.rfftfreq(win, 1.0 / spc)
    keep = orders <= max_order
    db = 10 * np.log10(np.maximum(power[:, keep], 1e-300)
                       / np.median(power[:, keep], axis=1, keepdims=True))
    # each window's centre, from the phase back to time
    t_grid = np.linspace(0.0, recording.duration, 2048)
    ph = np.abs(fault_phase(bearing, speed, line, t_grid))
    times = np.interp(cyc[np.minimum(starts + win // 2, cyc.size - 1)], ph, t_grid)
    return _frozen_order_map(times, orders[keep], db, fault, LINE_LABELS[line],
                             (float(result.band_hz[0]), float(result.band_hz[1])))
