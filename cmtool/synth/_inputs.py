"""Inputs every generator of :mod:`cmtool.synth` checks alike: its sample rate and speeds."""

from __future__ import annotations

from typing import Any

from .._validation import check_fs, fs_too_high
from ..bearing import OperatingCondition
from ..exceptions import InvalidParameterError
from ..speed import SpeedProfile

__all__ = ["as_profile", "check_covers", "check_rate"]


def check_rate(fs: Any) -> float:
    """Return ``fs`` [Hz] as a float; refuse one no recording may have (a unit error)."""
    fs = check_fs(fs)
    too_high = fs_too_high(fs)  # 1e308 Hz gave NaN filter coefficients
    if too_high is not None:
        raise InvalidParameterError(too_high)
    return fs


def as_profile(speed: Any) -> SpeedProfile:
    """Return ``speed`` as a :class:`~cmtool.speed.SpeedProfile` (a condition: constant).

    Raises
    ------
    TypeError
        If ``speed`` is neither an OperatingCondition nor a SpeedProfile.
    """
    if isinstance(speed, OperatingCondition):
        return SpeedProfile.constant(speed.inner_race_hz, speed.outer_race_hz)
    if isinstance(speed, SpeedProfile):
        return speed
    raise TypeError(f"speed must be an OperatingCondition or a SpeedProfile, got "
                    f"{type(speed).__name__}")


def check_covers(profile: SpeedProfile, duration: float) -> None:
    """Refuse a profile whose knots do not span the signal's ``[0, duration]`` [s].

    As :func:`cmtool.model.simulate` does: beyond its knots a profile holds its
    first or last speed, which no measured run-up does.
    """
    if not profile.covers(0.0, duration):
        raise InvalidParameterError(
            f"The speed profile spans {profile.start:.6g}-{profile.stop:.6g} s but the signal "
            f"0-{duration:.6g} s; it must cover it.")
