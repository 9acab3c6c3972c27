"""Rule: a rise of a trended quantity over the asset's baseline, in dB steps.

Amplitudes (acceleration RMS, velocity RMS, SR) and ratios (kurtosis, crest
factor) rise by ``20 log10(value / baseline)``; a family strength, already a
level in dB over the recording's own floor, rises by ``value - baseline``.
Each quantity of ``TrendConfig.rise_db`` gives ``warning`` from its first
step and ``alarm`` from its second (a quantity without a second step never
gives more than ``warning``).

An infinite indicator (a recording whose level exceeds float64, as samples of
1e200 m/s^2 give) has no rise and no ISO zone: it gives ``warning``, said so,
rather than passing as ``ok``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

from ._config import FAMILIES, TrendConfig
from ._states import State

__all__ = ["overflow_state", "rise_db", "rise_state"]


def rise_db(quantity: str, value: float, reference: float) -> float:
    """Return the rise of ``value`` over ``reference`` in dB (NaN when undefined).

    Examples
    --------
    >>> print(f"{rise_db('velocity_rms', 2e-3, 1e-3):.2f}", rise_db("outer_race", 30.0, 12.0))
    6.02 18.0
    """
    if not (math.isfinite(value) and math.isfinite(reference)):
        return math.nan
    if quantity in FAMILIES:
        return value - reference
    if value <= 0 or reference <= 0:
        return math.nan
    ratio = value / reference
    if ratio == 0 or math.isinf(ratio):  # 1e-300 over 1e300 underflows: the logs do not
        return 20.0 * (math.log10(value) - math.log10(reference))
    return 20.0 * math.log10(ratio)


def rise_state(rises: Mapping[str, float], config: TrendConfig) -> tuple[State, list[str]]:
    """Return the state given by the rises and the reasons for it."""
    state, reasons = State.OK, []
    for quantity, (warning, alarm) in config.rise_db.items():
        rise = rises.get(quantity, math.nan)
        if not math.isfinite(rise) or rise < warning:
            continue
        level = State.ALARM if alarm is not None and rise >= alarm else State.WARNING
        step = alarm if level is State.ALARM else warning
        reasons.append(f"{quantity} {rise:+.1f} dB over the baseline (>= {step:+g} dB: {level})")
        if level.rank > state.rank:
            state = level
    return state, reasons


def overflow_state(indicators: Mapping[str, float],
                   names: Iterable[str]) -> tuple[State, list[str]]:
    """Return ``warning`` and a reason per infinite indicator of ``names``, else ``ok``."""
    reasons = [f"{name} overflowed (inf), its rise and zone unknown: {State.WARNING}"
               for name in names if math.isinf(indicators.get(name, math.nan))]
    return (State.WARNING if reasons else State.OK), reasons
