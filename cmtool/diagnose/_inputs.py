"""The recording as the diagnosis reads it: bearing, speeds, channels, and each channel's scale.

Nothing here looks at where a recording came from. The channels analysed are
chosen by their unit (every acceleration channel), never by their name; each
is divided by its own RMS before any spectrum, so that the gain, the unit
and the amplitude scale cannot change a verdict (values up to the largest
finite float and down to subnormals included: the maximum is divided out
first).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import invalid, shown
from ..bearing import BearingGeometry, OperatingCondition, get_bearing
from ..exceptions import InvalidParameterError, RecordingError
from ..recording import SI_UNITS, Channel
from ..speed import RACES, SpeedProfile, course_rpm

__all__ = ["ChannelScale", "channel_scale", "pick_channels", "replaced_speeds_note",
           "resolve_inputs", "si_unit"]

_ACCELERATION_UNITS = ("g", "m/s^2", "mm/s^2")
_BLOCK = 1 << 20


def resolve_inputs(source: Any, bearing: Any, condition: Any
                   ) -> tuple[BearingGeometry, OperatingCondition]:
    """Return the bearing and operating condition: given, else the recording's."""
    if bearing is None:
        bearing = getattr(source, "bearing", None)
    elif not isinstance(bearing, BearingGeometry):
        bearing = get_bearing(bearing)
    if bearing is None:
        raise InvalidParameterError(
            "The recording carries no bearing geometry; pass bearing= (a catalogue name, "
            "a geometry file or a BearingGeometry), on the command line --bearing NAME|FILE.")
    if condition is None:
        condition = getattr(source, "condition", None)
    if condition is None:
        raise InvalidParameterError(
            "The race speeds are missing: the recording has no operating condition; pass "
            "condition= (an OperatingCondition), on the command line --inner-rpm and "
            "--outer-rpm.")
    if not isinstance(condition, OperatingCondition):
        raise TypeError(f"condition must be an OperatingCondition, got "
                        f"{type(condition).__name__}")
    if condition.inner_race_hz == 0 and condition.outer_race_hz == 0:
        raise InvalidParameterError(
            "Both race speeds are 0: nothing turns, so there is no fault line; give the speed "
            "of a turning race (condition=, on the command line --inner-rpm or --outer-rpm).")
    return bearing, condition


def replaced_speeds_note(source: Any, condition: Any, speed: Any, duration: float,
                         tolerance: float) -> str | None:
    """Say how the speeds given differ from the recording's they replace, or None.

    ``speed`` (else ``condition``) replaces the recording's speed profile (else its
    operating condition). They are compared at every knot of either within
    ``[0, duration]`` (piecewise-linear speeds differ most there), except a profile
    given for a recording of constant speeds: by its mean speeds over
    ``[0, duration]``, since a measured profile's jitter contradicts nothing. A
    difference in either race of more than
    ``tolerance`` (``speed_tolerance``, the uncertainty the diagnosis allows a stated
    speed) of the fastest race is named. A given speed
    that contradicts the file (a wrong sign, a typo) else passed without a word,
    whatever the verdict. None when nothing is given, the recording states no
    speeds, or they agree; the load is not compared.
    """
    given = speed if speed is not None else condition
    own_profile = getattr(source, "speed", None)
    own = own_profile if own_profile is not None else getattr(source, "condition", None)
    if not isinstance(given, SpeedProfile | OperatingCondition) or \
            not isinstance(own, SpeedProfile | OperatingCondition):
        return None
    by_knots = not (isinstance(given, SpeedProfile) and isinstance(own, OperatingCondition))
    if by_knots:
        knots = [p.times for p in (given, own) if isinstance(p, SpeedProfile)]
        t = np.unique(np.concatenate([np.array([0.0, duration]), *knots]))
        t = t[(t >= 0.0) & (t <= duration)]
        a, b = _speeds_at(given, t), _speeds_at(own, t)
    else:
        t = np.zeros(1)
        a, b = _mean_speeds(given, duration), _mean_speeds(own, duration)
    with np.errstate(over="ignore", invalid="ignore"):  # speeds near 1e308 Hz
        diff = np.abs(a - b)
    fastest = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))))
    worst = np.unravel_index(int(np.argmax(diff)), diff.shape)
    if not diff[worst] > tolerance * fastest:
        return None
    race, at = RACES[int(worst[0])].replace("_", " "), float(t[worst[1]])
    where = ("" if all(isinstance(p, OperatingCondition) for p in (given, own)) else
             f" at {at:.6g} s" if by_knots else " on average over the recording")
    verb = "differs" if isinstance(given, SpeedProfile) else "differ"
    return (f"the {_speeds_text(given, 'given')} {verb} from the "
            f"{_speeds_text(own, 'recording')} by {60 * float(diff[worst]):.6g} rpm in the "
            f"{race}{where}, more than {100 * tolerance:g} % of the fastest race's speed "
            "(speed_tolerance, the uncertainty the diagnosis allows a stated speed): the speeds "
            "given were used; check their values and signs")


def _speeds_at(speeds: SpeedProfile | OperatingCondition, t: NDArray[np.float64]
               ) -> NDArray[np.float64]:
    """Race speeds [rev/s] at ``t``, shape (2, t.size)."""
    if isinstance(speeds, SpeedProfile):
        return speeds.speed_at(t)
    return np.repeat([[speeds.inner_race_hz], [speeds.outer_race_hz]], t.size, axis=1)


def _mean_speeds(speeds: SpeedProfile | OperatingCondition, duration: float
                 ) -> NDArray[np.float64]:
    """Mean race speeds [rev/s] over ``[0, duration]``, shape (2, 1)."""
    if isinstance(speeds, SpeedProfile):
        return np.array(speeds.mean_hz(0.0, duration), dtype=float)[:, None]
    return np.array([[speeds.inner_race_hz], [speeds.outer_race_hz]])


def _speeds_text(speeds: SpeedProfile | OperatingCondition, whose: str) -> str:
    if isinstance(speeds, SpeedProfile):
        what = "speed profile given" if whose == "given" else "recording's speed profile"
        return (f"{what} (inner {course_rpm(speeds.inner_race_hz)}, outer "
                f"{course_rpm(speeds.outer_race_hz)})")
    what = "speeds given" if whose == "given" else "recording's operating condition"
    return (f"{what} (inner {speeds.inner_race_rpm:.6g} rpm, outer "
            f"{speeds.outer_race_rpm:.6g} rpm)")


def _is_channel(c: Any) -> bool:
    """Whether ``c`` names one channel: a str, or an int (a bool is neither)."""
    return isinstance(c, str | int | np.integer) and not isinstance(c, bool | np.bool_)


def _as_list(channel: Any) -> list[Any] | None:
    """``channel`` as a list of channels (a sequence or a 1-D array of them), else None."""
    if isinstance(channel, np.ndarray):
        return channel.tolist() if channel.ndim == 1 else None
    if isinstance(channel, Sequence) and not isinstance(channel, str | bytes):
        return list(channel)
    return None


def _type_names(channel: Any) -> str:
    items = _as_list(channel)
    if items is not None:
        bad = next((c for c in items if not _is_channel(c)), None)
        return f"a {type(channel).__name__} holding {type(bad).__name__} {bad!r}"
    return f"{type(channel).__name__} {channel!r}"


def pick_channels(names: Sequence[str], units: Sequence[str], channel: Any) -> list[str]:
    """Return the channels to analyse: the given ones, else every acceleration channel."""
    if channel is not None:
        chosen = [channel] if _is_channel(channel) else _as_list(channel)
        if chosen is None or not all(map(_is_channel, chosen)):
            raise TypeError(
                "channel must be a channel name (str), an index (int), a sequence of those, "
                f"or None, got {_type_names(channel)}")
        if not chosen:  # else "no channel could be analysed": inconclusive for a typo
            raise invalid("channel", "a channel name, an index or a non-empty list of them",
                          channel)
        out = []
        for c in chosen:
            if not isinstance(c, str):
                c = int(c)
                if not 0 <= c < len(names):  # shown: 10**400 printed all its digits
                    raise RecordingError(f"Channel index {shown(c)} out of range for "
                                         f"{len(names)} channel(s).")
                out.append(names[c])
            elif c in names:
                out.append(c)
            else:
                raise RecordingError(
                    f"No channel {c!r}; the recording has {', '.join(map(repr, names))}.")
        return list(dict.fromkeys(out))
    acc = [n for n, u in zip(names, units, strict=True) if u in _ACCELERATION_UNITS]
    return acc or list(names)


def si_unit(channel: Channel) -> str:
    """Return the SI unit of a channel's quantity, that of its indicators (m/s^2 for g)."""
    return SI_UNITS[channel.quantity]


@dataclass(frozen=True, slots=True)
class ChannelScale:
    """How to normalise one channel, and its indicators in SI units.

    ``y = (x / peak - mean) / std`` has unit RMS (``mean`` in units of ``peak``:
    dividing first keeps values near the largest float finite); ``problem`` says why the
    channel cannot be analysed (None when it can).
    """

    mean: float
    peak: float
    std: float
    indicators: dict[str, float]
    problem: str | None

    def normalise(self, block: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``block`` with unit RMS (peak divided out first, then the mean removed)."""
        return (np.asarray(block, dtype=np.float64) / self.peak - self.mean) / self.std


def _si(value: float, factor: float) -> float:
    with np.errstate(over="ignore"):
        out = float(np.float64(value) * np.float64(factor))
    return out if math.isfinite(out) else math.nan


def _fewer_distinct(x: Any, n: int, k: int) -> bool:
    """Whether the whole channel holds fewer than ``k`` distinct values (read until ``k`` are).

    The whole channel, not its start: a recording that begins with seconds of silence
    has its signal after them.
    """
    seen = np.empty(0)
    for a in range(0, n, _BLOCK):
        seen = np.union1d(seen, np.asarray(x[a:a + _BLOCK], dtype=np.float64))
        if seen.size >= k:
            return False
    return True


def channel_scale(x: Any, n: int, to_si: float) -> ChannelScale:
    """Scale and indicators of a channel (an array or a lazy sliceable), block by block.

    A channel is refused (``problem``) when it is constant, holds fewer than 8
    distinct values, or sits on its extreme values for more than
    ``max(4, 1e-4 n) + 2`` samples (clipped; the two extremes themselves are
    always there).
    """
    lo, hi, first = math.inf, -math.inf, None
    for a in range(0, n, _BLOCK):
        b = np.asarray(x[a:a + _BLOCK], dtype=np.float64)
        lo, hi = min(lo, float(b.min())), max(hi, float(b.max()))
        if first is None:
            first = b[:4096]
    peak = max(abs(lo), abs(hi))
    if peak == 0 or lo == hi:
        return ChannelScale(0.0, 1.0, 1.0, {}, "the channel is constant")
    if np.unique(first).size < 8 and _fewer_distinct(x, n, 8):
        return ChannelScale(0.0, 1.0, 1.0, {}, "fewer than 8 distinct values")
    s1 = s2 = s4 = sq = 0.0
    at_edge = 0
    for a in range(0, n, _BLOCK):
        b = np.asarray(x[a:a + _BLOCK], dtype=np.float64) / peak
        s1 += float(b.sum())
        at_edge += int(np.count_nonzero(b >= hi / peak) + np.count_nonzero(b <= lo / peak))
    mean_u = s1 / n
    for a in range(0, n, _BLOCK):
        b = np.asarray(x[a:a + _BLOCK], dtype=np.float64) / peak - mean_u
        s2 += float(np.dot(b, b))
        b2 = b * b  # a general power (b ** 4) costs twenty times as much
        s4 += float(np.dot(b2, b2))
        sq += float(np.sqrt(np.abs(b, out=b2), out=b2).sum())  # b2 is not needed any more
    var = s2 / n
    std = math.sqrt(var)
    if std == 0:
        return ChannelScale(0.0, 1.0, 1.0, {}, "the channel is constant")
    if at_edge > max(4, 1e-4 * n) + 2:
        return ChannelScale(mean_u, peak, std, {},
                            f"clipped: {at_edge} samples on its extreme values")
    full = peak * to_si
    indicators = {
        "rms": _si(std, full),
        "peak": _si(max(abs(hi / peak - mean_u), abs(lo / peak - mean_u)), full),
        "crest_factor": max(abs(hi / peak - mean_u), abs(lo / peak - mean_u)) / std,
        "kurtosis": (s4 / n) / var ** 2,  # 3 for Gaussian noise, as dsp.kurtosis
        "sr": _si((sq / n) ** 2, full),
    }
    return ChannelScale(mean_u, peak, std, indicators, None)

