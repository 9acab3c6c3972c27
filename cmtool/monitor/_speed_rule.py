"""Rule: the rises compare recordings made at the baseline's speeds, else it is said.

A recording's levels follow its speeds (the unbalance and the impacts grow
with them), so its rise over a baseline made at other speeds compares
operating conditions as well as the bearing. A recording is at the
baseline's speeds if its race speeds are within ``SPEED_TOLERANCE`` of the
faster race of one of the baseline recordings' own speed pairs (a speed of
each race taken from different recordings, as a median would, is a speed
no recording ran at: co- and counter-rotation at 1000/625 and 1000/-625 rpm
gave 1000/0 rpm). Beyond it a recording gets a reason saying so; its state
is left to the rules. A baseline whose recordings differ among themselves
beyond the tolerance mixes operating conditions, which is said once for the
asset. Within 10 % the change of a level that grows as the speed squared (an
unbalance force) is at most 1.21 x, +1.7 dB, well under the smallest rise
step (+6 dB); past it the rise may be the speed's. Recordings of unknown
speed (points made without one) are not compared.
"""

from __future__ import annotations

from collections.abc import Sequence

from ._point import RecordingPoint

__all__ = ["SPEED_TOLERANCE", "baseline_speeds", "mixed_speeds_note", "speed_reason"]

SPEED_TOLERANCE = 0.1  # of the faster race's speed of the baseline recording compared with

Speeds = tuple[float, float]  # (inner, outer) race speed [Hz]


def _speeds(p: RecordingPoint) -> Speeds | None:
    if p.inner_race_hz is None or p.outer_race_hz is None:
        return None
    return p.inner_race_hz, p.outer_race_hz


def _off(a: Speeds, b: Speeds) -> float:
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def _near(own: Speeds, reference: Speeds) -> bool:
    return _off(own, reference) <= SPEED_TOLERANCE * max(abs(reference[0]), abs(reference[1]))


def baseline_speeds(points: Sequence[RecordingPoint]) -> tuple[Speeds, ...]:
    """Return the (inner, outer) race speeds [Hz] of those of ``points`` whose speeds are known."""
    return tuple(s for s in map(_speeds, points) if s is not None)


def _conditions(reference: Sequence[Speeds]) -> list[Speeds]:
    """Return the operating conditions of ``reference``: one pair of speeds, or one per group.

    Speeds all within the tolerance of each other are named by their medoid
    (the pair closest to the others, a speed a recording ran at); otherwise
    each pair not within the tolerance of an earlier named one is named.
    """
    if all(_near(a, b) for a in reference for b in reference):
        return [min(reference, key=lambda a: sum(_off(a, b) for b in reference))]
    named: list[Speeds] = []
    for s in reference:
        if not any(_near(s, n) for n in named):
            named.append(s)
    return named


def _rpm(speeds: Sequence[Speeds]) -> str:
    # rounded to an int first: -0.0 (or -0.3 rpm) would read '-0'
    return " and ".join(f"{round(s[0] * 60.0)}/{round(s[1] * 60.0)}" for s in speeds) + " rpm"


def speed_reason(point: RecordingPoint, reference: Sequence[Speeds]) -> str | None:
    """Return why the rises of ``point`` compare other speeds, or None if they do not.

    ``reference`` holds the baseline recordings' speeds (:func:`baseline_speeds`).
    """
    own = _speeds(point)
    if own is None or not reference or any(_near(own, s) for s in reference):
        return None
    return (f"recorded at {_rpm([own])} (inner/outer race), the baseline at "
            f"{_rpm(_conditions(reference))}: beyond +-{SPEED_TOLERANCE:.0%} of its speed, the "
            "rises compare different operating conditions")


def mixed_speeds_note(reference: Sequence[Speeds]) -> str | None:
    """Return a note if the baseline recordings' speeds ``reference`` differ beyond the tolerance.

    The baseline's levels are the median of its recordings', so with them all
    of the rises compare different operating conditions.
    """
    conditions = _conditions(reference) if reference else []
    if len(conditions) < 2:
        return None
    return (f"the baseline mixes operating conditions ({_rpm(conditions)}, inner/outer race, "
            f"beyond +-{SPEED_TOLERANCE:.0%} of each other): its levels are their median, so the "
            "rises compare different operating conditions; trend one operating condition per "
            "asset")
