"""Rule: the ISO vibration-severity zone of the velocity RMS, when the machine class is known.

Zones (ISO 20816-1 terminology): A, newly commissioned; B, acceptable for
unrestricted long-term operation; C, unsatisfactory for long-term operation
(plan remedial action); D, severe enough to cause damage. Zone C gives
``warning`` and zone D ``alarm``.

The default boundaries are the typical zone boundaries of ISO 10816-1:1995,
Annex B, Table B.1 (broadband velocity RMS, 10-1000 Hz, on bearing housings),
for the machine classes of its Annex B:

====== ============================================= ===== ===== =====
class  machines                                      A/B   B/C   C/D
====== ============================================= ===== ===== =====
I      small machines, up to 15 kW                   0.71  1.8   4.5
II     medium machines, 15-75 kW (up to 300 kW on
       special foundations)                          1.12  2.8   7.1
III    large machines, rigid heavy foundations       1.8   4.5   11.2
IV     large machines, soft foundations              2.8   7.1   18.0
====== ============================================= ===== ===== =====

(mm/s). ISO 20816-1:2016 superseded ISO 10816-1; these class values of the
1995 edition remain the common general guidance. For a machine covered by a
machine-specific part (ISO 20816-3 for industrial machines above 15 kW, ...)
give that part's boundaries with ``TrendConfig.zone_boundaries_mm_s``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Real
from typing import Any

from .._validation import check_option, invalid, refuse_text
from ._states import State

__all__ = ["MACHINE_CLASSES", "ZONE_STATES", "iso_zone", "zone_boundaries"]

MACHINE_CLASSES: dict[str, tuple[float, float, float]] = {
    "I": (0.71, 1.8, 4.5),
    "II": (1.12, 2.8, 7.1),
    "III": (1.8, 4.5, 11.2),
    "IV": (2.8, 7.1, 18.0),
}
"""Zone boundaries A/B, B/C and C/D [mm/s] per machine class (ISO 10816-1 Table B.1)."""

ZONE_STATES = {"A": State.OK, "B": State.OK, "C": State.WARNING, "D": State.ALARM}
"""State of each zone."""


def _checked_boundaries(name: str, custom: Any) -> tuple[float, float, float]:
    """Return ``custom`` as three increasing positive velocities [mm/s], else raise."""
    try:
        values = tuple(float(v) for v in custom)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int past float
        raise invalid(name, "three increasing velocities [mm/s]", custom) from None
    if (len(values) != 3 or not all(math.isfinite(v) and v > 0 for v in values)
            or not values[0] < values[1] < values[2]):
        raise invalid(name, "three increasing velocities [mm/s]", custom)
    return values  # type: ignore[return-value]


def zone_boundaries(machine_class: str | None,
                    custom: Sequence[float] | None = None) -> tuple[float, float, float] | None:
    """Return the A/B, B/C, C/D boundaries [mm/s]: ``custom``, or those of the class."""
    if custom is not None:
        return _checked_boundaries("zone_boundaries_mm_s", custom)
    if machine_class is None:
        return None
    return MACHINE_CLASSES[check_option("machine_class", machine_class, MACHINE_CLASSES)]


def iso_zone(velocity_rms: float, boundaries_mm_s: Sequence[float]) -> str | None:
    """Return the zone (``'A'`` to ``'D'``) of a velocity RMS [m/s]; None if unknown.

    A value on a boundary belongs to the higher zone.

    Parameters
    ----------
    velocity_rms : float
        Velocity RMS [m/s], >= 0; NaN or Inf (unknown) gives None.
    boundaries_mm_s : sequence of float
        The A/B, B/C and C/D boundaries [mm/s]: three increasing positive numbers,
        such as ``MACHINE_CLASSES["I"]``.

    Returns
    -------
    str or None

    Raises
    ------
    InvalidParameterError
        If ``velocity_rms`` is not a number or is negative (an RMS never is, so it
        is no velocity RMS), or ``boundaries_mm_s`` is not three
        increasing positive numbers.

    Examples
    --------
    >>> print(iso_zone(2.0e-3, MACHINE_CLASSES["I"]), iso_zone(5e-3, MACHINE_CLASSES["I"]))
    C D
    """
    bounds = _checked_boundaries("boundaries_mm_s", boundaries_mm_s)
    refuse_text("velocity_rms", velocity_rms)
    if isinstance(velocity_rms, bool | complex) or not isinstance(velocity_rms, Real):
        raise invalid("velocity_rms", "numbers [m/s]", velocity_rms)
    if velocity_rms < 0:
        raise invalid("velocity_rms", "velocities RMS >= 0 [m/s]", velocity_rms)
    if not math.isfinite(velocity_rms):
        return None
    mm_s = velocity_rms * 1e3
    for zone, upper in zip("ABC", bounds, strict=True):
        if mm_s < upper:
            return zone
    return "D"
