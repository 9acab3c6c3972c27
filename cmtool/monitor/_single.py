"""The state of one recording on its own: the rules that need no history."""

from __future__ import annotations

from ._config import TrendConfig
from ._fault_rule import fault_state
from ._indicators import TREND_INDICATORS
from ._iso_zones import ZONE_STATES, iso_zone
from ._point import RecordingPoint
from ._rise_rule import overflow_state
from ._states import State, worst

__all__ = ["recording_state"]


def recording_state(point: RecordingPoint, config: TrendConfig | None = None
                    ) -> tuple[State, list[str]]:
    """Return the state of one recording without a baseline, and the reasons.

    The fault claimed by the diagnosis with its severity, an infinite
    (overflowed) indicator, and the ISO zone of the velocity RMS when
    ``config`` gives a machine class; the rise rule needs an asset history
    (:func:`~cmtool.monitor.assess_trends`).

    Examples
    --------
    >>> p = RecordingPoint(file="r.h5", asset="a", measurement_point="", start_time=None,
    ...                    fault="inner_race", confidence=0.9, severity_level="moderate",
    ...                    defect_width_mm=0.6, width_uncertainty_mm=0.05)
    >>> state, reasons = recording_state(p)
    >>> print(state)
    alarm
    """
    config = TrendConfig() if config is None else config
    state, reasons = fault_state(point, config)
    s_over, r_over = overflow_state(point.indicators, TREND_INDICATORS)
    state, reasons = worst((state, s_over)), [*reasons, *r_over]
    bounds = config.zone_boundaries
    if bounds is not None:
        zone = iso_zone(point.indicators["velocity_rms"], bounds)
        if zone is not None and ZONE_STATES[zone] is not State.OK:
            reasons.append(f"velocity {point.indicators['velocity_rms'] * 1e3:.2f} mm/s in "
                           f"ISO zone {zone}: {ZONE_STATES[zone]}")
            state = worst((state, ZONE_STATES[zone]))
    return state, reasons
