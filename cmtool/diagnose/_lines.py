"""What each fault hypothesis predicts in the envelope spectrum, from the two-race kinematics.

For a radial load fixed in space (cmtool's condition), a localized defect
repeats at its fault line and is modulated at the rate it passes the load
zone, which the rotation case decides:

- inner-race defect: BPFI harmonics, sidebands at the inner race's speed ``|f_i|``;
- outer-race defect: BPFO harmonics, sidebands at the outer race's speed
  ``|f_o|`` (none when the outer race stands still);
- rolling-element defect: harmonics of 2 x BSF (the element meets both races
  once per spin; where the two contacts differ, the odd harmonics of BSF
  appear too), sidebands at the cage's speed ``|f_c|``.

Every line comes from :func:`cmtool.bearing.fault_frequencies`, the same
formulas the dynamic model uses; nothing here depends on a model's amplitudes.
A healthy loaded bearing also vibrates at the rate elements pass the load,
``Z |f_c|``; with a stationary outer race that is BPFO itself (the load-zone
coincidence, handled by the decision rules).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

from ..bearing import FaultFrequencies

__all__ = ["FAULTS", "LINE_LABELS", "MAINS_HZ", "Comb", "FaultLines", "fault_lines",
           "healthy_lines", "speed_error_note", "speed_error_reach"]

MAINS_HZ = (50.0, 60.0)
_MAINS_TOLERANCE = 0.001  # grids hold their frequency to about 0.1 %
_CAGE_TOLERANCE = 0.01  # the load-zone rate follows the cage, which slips

FAULTS = ("inner_race", "outer_race", "rolling_element")
# each fault line as the user reads it in notes and plots
LINE_LABELS = {"bpfi": "BPFI", "bpfo": "BPFO", "two_bsf": "2xBSF"}


@dataclass(frozen=True, slots=True)
class FaultLines:
    """The envelope lines one fault hypothesis predicts.

    Attributes
    ----------
    fault : str
    f0 : float
        Kinematic fault line [Hz] (before slip).
    modulation : float
        Sideband spacing [Hz]: the rate the defect passes the load; 0 = none.
    half_orders : bool
        Whether odd multiples of ``f0 / 2`` belong to the family too (BSF for an
        element defect).
    line, modulation_line : str
        Names of the fault line and of its modulation among
        :data:`cmtool.bearing.FAULT_LINES` (their phases, for order tracking).
    modulation_spread : float
        Relative half-width of the band the modulation rate is searched in
        (its slip, or how far it drifts against the fault line).
    modulation_harmonics : bool
        Whether the modulation's own harmonics belong to the family: an element
        defect swept through the load zone with the cage puts lines at the cage
        rate's harmonics, which no line of a healthy machine explains (a race
        defect's modulation is its race's speed, whose harmonics are the
        healthy machine's own lines, :func:`healthy_lines`).
    """

    fault: str
    f0: float
    modulation: float
    half_orders: bool = False
    line: str = ""
    modulation_line: str = ""
    modulation_spread: float = 0.01
    modulation_harmonics: bool = False

    def at(self, f0: float, modulation: float, modulation_spread: float) -> FaultLines:
        """Return the same hypothesis with other line and modulation rates."""
        return replace(self, f0=f0, modulation=modulation,
                       modulation_spread=modulation_spread)


class Comb(NamedTuple):
    """A line family of a machine without a bearing defect.

    ``f`` [Hz] and its harmonics, within ``tol``; ``anchored``: counted only
    where its first or second harmonic is seen; ``line``: the kinematic line
    (:data:`cmtool.bearing.FAULT_LINES`) it turns with, None for a fixed
    frequency (the mains).
    """

    f: float
    tol: float
    anchored: bool
    line: str | None


def fault_lines(ff: FaultFrequencies) -> tuple[FaultLines, ...]:
    """Return the three hypotheses for one bearing at one operating condition."""
    return (
        FaultLines("inner_race", ff.bpfi, ff.inner_modulation, line="bpfi",
                   modulation_line="inner_modulation"),
        FaultLines("outer_race", ff.bpfo, ff.outer_modulation, line="bpfo",
                   modulation_line="outer_modulation"),
        FaultLines("rolling_element", ff.two_bsf, ff.element_modulation, half_orders=True,
                   line="two_bsf", modulation_line="element_modulation",
                   modulation_harmonics=True),
    )


def healthy_lines(ff: FaultFrequencies, speed_tolerance: float, tolerance: float
                  ) -> tuple[Comb, ...]:
    """Return the line families of a machine without a bearing defect.

    The harmonics of each turning race (shafts, unbalance, misalignment, gear
    meshes on them), of the mains, and of the load-zone rate ``Z |f_c|`` at
    which a healthy loaded bearing's stiffness varies, except where that rate
    is BPFO itself (stationary outer race: there only its first harmonic is
    set aside, by the caller). The mains and load-zone combs are *anchored*:
    they count only where their first or second harmonic is seen (see
    :func:`._family.known_line_mask`).
    """
    combs = [Comb(abs(f), speed_tolerance, False, line)
             for f, line in ((ff.inner_race_hz, "inner_modulation"),
                             (ff.outer_race_hz, "outer_modulation")) if f != 0]
    combs += [Comb(f, _MAINS_TOLERANCE, True, None) for f in MAINS_HZ]
    if ff.load_zone > 0 and abs(ff.load_zone - ff.bpfo) > tolerance * ff.bpfo:
        combs.append(Comb(ff.load_zone, _CAGE_TOLERANCE, True, "load_zone"))
    return tuple(combs)


def speed_error_reach(ff: FaultFrequencies, speed_tolerance: float) -> float:
    """Relative shift of every race-fault line that the speeds' uncertainty allows.

    BPFO, BPFI and 2 x BSF are proportional to the races' relative speed
    ``|f_i - f_o|``; with each stated speed off by up to ``speed_tolerance``
    of itself, they move by up to
    ``speed_tolerance (|f_i| + |f_o|) / |f_i - f_o|``: the tolerance itself
    for a stationary outer race or counter-rotation, more where co-rotating
    races turn at close speeds (inf where they turn together).

    Examples
    --------
    >>> from cmtool import OperatingCondition, fault_frequencies, get_bearing
    >>> ff = fault_frequencies(get_bearing("nu1004"),
    ...                        OperatingCondition.from_rpm(1000.0, 625.0))
    >>> round(speed_error_reach(ff, 0.005), 4)
    0.0217
    """
    relative = abs(ff.inner_race_hz - ff.outer_race_hz)
    if relative == 0:
        return float("inf")
    return speed_tolerance * (abs(ff.inner_race_hz) + abs(ff.outer_race_hz)) / relative


def speed_error_note(ff: FaultFrequencies, speed_tolerance: float, tolerance: float
                     ) -> str | None:
    """Return the caution for speeds whose uncertainty moves the lines beyond ``tolerance``.

    None where :func:`speed_error_reach` stays within the family search's
    ``tolerance`` (and where the races turn together: no line to move).
    """
    reach = speed_error_reach(ff, speed_tolerance)
    if not tolerance < reach < float("inf"):
        return None
    slow, fast = sorted((abs(ff.inner_race_hz), abs(ff.outer_race_hz)))
    # only co-rotation amplifies the error; otherwise a speed_tolerance above the tolerance
    # reaches beyond it by itself
    why = (f"the races co-rotate at close speeds (the slower at {100 * slow / fast:.0f} % of "
           "the faster): " if ff.inner_race_hz * ff.outer_race_hz > 0 else "")
    return (f"{why}an error of {100 * speed_tolerance:g} % in each stated speed moves "
            f"every fault line by up to {100 * reach:.1f} %, beyond the {100 * tolerance:g} % "
            "searched around it, and a defect can be missed; measured speeds (speed=, on the "
            "command line --speed-profile FILE.csv) leave less doubt")
