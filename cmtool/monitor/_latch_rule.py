"""Rule: a defect does not heal, so a fault alarm holds while the fault is still claimed.

A spall only grows. Once a claimed fault has put an asset in ``alarm``, a
later recording in which the diagnosis claims the same fault keeps the
``alarm`` even when it gives no severity estimate (no width: the level then
comes from the relative index, which says how clearly the defect stands out,
not its size). A recording that claims no fault, or another one, releases it.
An inconclusive one assessed no fault, so it is no sign that the defect
healed: the alarm holds through it, said so, and the next recording is
judged against the same latched fault.
"""

from __future__ import annotations

from ._fault_rule import claim_evidence
from ._point import RecordingPoint
from ._states import State

__all__ = ["latched_state"]


def latched_state(point: RecordingPoint, latched_fault: str | None, min_confidence: float
                  ) -> tuple[State, list[str]]:
    """Return ``alarm`` (with the reason) when ``point`` claims the latched fault.

    The claim must reach ``min_confidence``, as for :func:`._fault_rule.fault_state`.
    An inconclusive ``point`` holds the alarm too (it assessed nothing).
    """
    if latched_fault is not None and point.fault == "inconclusive":
        return State.ALARM, [f"diagnosis inconclusive after an alarm on {latched_fault}, no "
                             "sign that it healed (a defect does not heal): alarm"]
    if (latched_fault is None or not point.is_faulty or str(point.fault) != latched_fault
            or point.confidence < min_confidence):
        return State.OK, []
    return State.ALARM, [f"{latched_fault} claimed again {claim_evidence(point)}, after an "
                         f"alarm on it (a defect does not heal): alarm"]
