"""Rule: the rises compare recordings made at the baseline's speeds, else it is said.

A recording's levels follow its speeds (the unbalance and the impacts grow
with them), so its rise over a baseline made at other speeds compares
operating conditions as well as the bearing. A recording whose race speeds
differ from the baseline's (the median of its recordings' speeds) by more
than ``SPEED_TOLERANCE`` of the faster baseline race gets a reason saying so;
its state is left to the rules. Within 10 % the change of a level that grows
as the speed squared (an unbalance force) is at most 1.21 x, +1.7 dB, well
under the smallest rise step (+6 dB); past it the rise may be the speed's.
Recordings of unknown speed (points made without one) are not compared.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence

from ._point import RecordingPoint

__all__ = ["SPEED_TOLERANCE", "baseline_speeds", "speed_reason"]

SPEED_TOLERANCE = 0.1  # of the faster baseline race's speed


def _speeds(p: RecordingPoint) -> tuple[float, float] | None:
    if p.inner_race_hz is None or p.outer_race_hz is None:
        return None
    return p.inner_race_hz, p.outer_race_hz


def baseline_speeds(points: Sequence[RecordingPoint]) -> tuple[float, float] | None:
    """Return the median (inner, outer) race speed [Hz] of ``points`` (None if none known)."""
    known = [s for s in map(_speeds, points) if s is not None]
    if not known:
        return None
    return (statistics.median(s[0] for s in known), statistics.median(s[1] for s in known))


def _rpm(speeds: tuple[float, float]) -> str:
    # rounded to an int first: -0.0 (or -0.3 rpm) would read '-0'
    return f"{round(speeds[0] * 60.0)}/{round(speeds[1] * 60.0)} rpm"


def speed_reason(point: RecordingPoint, reference: tuple[float, float] | None) -> str | None:
    """Return why the rises of ``point`` compare other speeds, or None if they do not."""
    own = _speeds(point)
    if own is None or reference is None:
        return None
    scale = max(abs(reference[0]), abs(reference[1]))
    off = max(abs(own[0] - reference[0]), abs(own[1] - reference[1]))
    if off <= SPEED_TOLERANCE * scale:
        return None
    return (f"recorded at {_rpm(own)} (inner/outer race), the baseline at {_rpm(reference)}: "
            f"beyond +-{SPEED_TOLERANCE:.0%} of its speed, the rises compare different "
            "operating conditions")
