"""Rule: a fault claimed by the diagnosis, with its severity, gives a state.

``TrendConfig.severity_states`` maps each severity level to a state; a claim
below ``TrendConfig.min_confidence`` is ignored (and said so). A claim without a
level (``none``: never from the diagnosis, which always gives one) is taken as
incipient, the least a claimed defect can be.

An ``inconclusive`` diagnosis assessed no fault (its notes say why: a speed
change without a profile, a recording too short, ...). It gives ``ok`` with a
reason saying so, not ``warning``: it is no evidence of a defect, the other
rules (rises, ISO zone, an overflow) still give the recording their states,
and a warning for every recording the diagnosis cannot read would raise
alerts that a look at the machine cannot clear. The reason keeps it from
reading as a finding of health.
"""

from __future__ import annotations

from ._config import TrendConfig
from ._point import RecordingPoint
from ._states import State

__all__ = ["INCONCLUSIVE", "claim_evidence", "fault_state"]

INCONCLUSIVE = ("diagnosis inconclusive: no fault assessed, which is not a finding of health "
                "(the notes of `cmtool diagnose` on this file say why); the state is that of "
                "the other rules")


def fault_state(point: RecordingPoint, config: TrendConfig) -> tuple[State, list[str]]:
    """Return the state given by the diagnosis of ``point`` and the reasons for it."""
    if point.fault == "inconclusive":
        return State.OK, [INCONCLUSIVE]
    if not point.is_faulty:
        return State.OK, []
    if point.confidence < config.min_confidence:
        return State.OK, [f"{point.fault} claimed with confidence {point.confidence:.2f}, "
                          f"below {config.min_confidence:g}: ignored"]
    level = point.severity_level
    used = level if level in config.severity_states else "incipient"
    state = State(config.severity_states[used])
    shown = level if used == level else f"{level} (taken as {used})"
    return state, [f"{point.fault} claimed {claim_evidence(point, shown)}: {state}"]


def claim_evidence(point: RecordingPoint, level: str | None = None) -> str:
    """Return ``(confidence 0.96), severity moderate, width 0.30 mm`` of a claim.

    ``level`` replaces the point's severity level in the text. Without a
    width the diagnosis took the level from its relative index (how clearly
    the defect stands out, not its size), which the text says: ``severity
    moderate (relative index, no width)``.
    """
    level = point.severity_level if level is None else level
    if point.defect_width_mm is not None:
        return (f"(confidence {point.confidence:.2f}), severity {level}, "
                f"width {point.defect_width_mm:.2f} mm")
    if point.severity_level != "none":  # 'none': a point made by hand, said as taken
        level = f"{level} (relative index, no width)"
    return f"(confidence {point.confidence:.2f}), severity {level}"
