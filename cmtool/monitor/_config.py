"""The alarm levels of the trend: frozen, explicit, readable from TOML."""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._frozen import FrozenMapping
from .._validation import (
    check_finite_number,
    check_int,
    check_option,
    invalid,
    naming_file,
    read_toml,
)
from ..exceptions import InvalidParameterError
from ._iso_zones import MACHINE_CLASSES, zone_boundaries
from ._states import State

logger = logging.getLogger(__name__)

__all__ = ["FAMILIES", "RISE_QUANTITIES", "SEVERITY_LEVELS", "TrendConfig"]

FAMILIES = ("inner_race", "outer_race", "rolling_element")
"""Fault families whose envelope strength [dB over the recording's floor] is trended."""

RISE_QUANTITIES = ("acceleration_rms", "velocity_rms", "sr", "kurtosis", "crest_factor",
                   *FAMILIES)
"""Quantities that a rise step may be set for."""

# Rise steps [dB] (warning, alarm; None: never alarm), from vibration monitoring practice:
# a change to twice the healthy baseline (+6 dB) is the usual first (alert) level and four
# times (+12 dB) the alarm level. Only the velocity RMS, the severity measure of ISO 20816,
# alarms on a rise: overall acceleration and the SR amplitude react to any impulsive change
# but do not grow with the defect (on the CWRU drive-end records, over the normal baseline
# 97: 0.178 mm defects +5.6 to +19.3 dB, 0.356 mm +2.7 to +8.6 dB, 0.533 mm +5.3 to
# +18.1 dB; docs/monitoring.md), so they mark a change (warning) and leave the severity to
# the diagnosis and the velocity. Family strengths, kurtosis and crest factor are reported
# but not alarmed on by default (see docs/monitoring.md for why).
_DEFAULT_RISE_DB: dict[str, tuple[float, float | None]] = {
    "velocity_rms": (6.0, 12.0),
    "acceleration_rms": (6.0, None),
    "sr": (6.0, None),
}
SEVERITY_LEVELS = ("none", "incipient", "moderate", "severe")
"""Severity levels of a diagnosis; ``none`` is that of a recording without a claimed fault."""

# A claimed fault: incipient (narrower than the diagnosis's first level threshold, 0.3 mm)
# is a warning; from moderate on the defect is wide enough to plan the replacement now.
# 'none' takes no state: the diagnosis gives every fault it claims one of these levels (the
# relative one where it has no width), so a state for 'none' would never apply.
_DEFAULT_SEVERITY_STATES = {"incipient": "warning", "moderate": "alarm", "severe": "alarm"}


@dataclass(frozen=True, slots=True, kw_only=True)
class TrendConfig:
    """Baseline and alarm levels of :func:`~cmtool.monitor.assess_trends`.

    Parameters
    ----------
    baseline_count : int
        N: the baseline of an asset is the median of its first N recordings
        (in time order) that are not faulty. Default 10.
    rise_db : mapping of str to (float, float or None)
        Per trended quantity, the rise over the baseline [dB] that gives
        ``warning`` and the one that gives ``alarm`` (None: the quantity never
        alarms). Amplitudes and ratios rise by ``20 log10(value / baseline)``;
        family strengths, already in dB, by ``value - baseline``. Quantities:
        :data:`RISE_QUANTITIES`. Default: velocity RMS +6 / +12 dB;
        acceleration RMS and SR amplitude +6 dB to ``warning`` only; the
        others are reported but not alarmed on.
    severity_states : mapping of str to str
        State given by a claimed fault, per severity level (``incipient``,
        ``moderate``, ``severe``). Default: incipient ``warning``, moderate and
        severe ``alarm``. ``none`` is ignored, with a warning: the diagnosis
        gives every fault it claims one of the three (a point made otherwise,
        claiming a fault with level ``none``, is taken as incipient).
    min_confidence : float
        A claimed fault counts only at this confidence or above. Default 0.
    latch : bool
        Once a claimed fault has put the asset in ``alarm``, every later
        recording that claims the same fault stays in ``alarm`` (a defect does
        not heal; :mod:`._latch_rule`). Default True.
    machine_class : {'I', 'II', 'III', 'IV'} or None
        ISO 10816-1 machine class for the velocity zones (zone C ``warning``,
        zone D ``alarm``); None (default) applies no zone rule.
    zone_boundaries_mm_s : (float, float, float) or None
        A/B, B/C and C/D boundaries [mm/s] to use instead of the class's.

    Examples
    --------
    >>> cfg = TrendConfig(baseline_count=5, machine_class="II")
    >>> print(cfg.baseline_count, cfg.rise_db["velocity_rms"], cfg.rise_db["sr"])
    5 (6.0, 12.0) (6.0, None)
    >>> print(cfg.zone_boundaries)
    (1.12, 2.8, 7.1)
    """

    baseline_count: int = 10
    rise_db: Mapping[str, tuple[float, float | None]] = field(
        default_factory=lambda: dict(_DEFAULT_RISE_DB))
    severity_states: Mapping[str, str] = field(
        default_factory=lambda: dict(_DEFAULT_SEVERITY_STATES))
    min_confidence: float = 0.0
    latch: bool = True
    machine_class: str | None = None
    zone_boundaries_mm_s: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "baseline_count",
                           check_int("baseline_count", self.baseline_count, minimum=1))
        if not isinstance(self.rise_db, Mapping):
            raise invalid("rise_db", "tables of quantity = [warning_db, alarm_db]",
                          self.rise_db)
        steps = {}
        for name, pair in self.rise_db.items():
            check_option("rise_db", name, RISE_QUANTITIES)
            steps[name] = self._steps(name, pair)
        object.__setattr__(self, "rise_db", FrozenMapping(steps))
        if not isinstance(self.severity_states, Mapping):
            raise invalid("severity_states", "tables of level = state", self.severity_states)
        states = dict(_DEFAULT_SEVERITY_STATES)
        for level, state in self.severity_states.items():
            if level != "none":
                check_option("severity_states", level, _DEFAULT_SEVERITY_STATES)
            state = str(check_option(f"severity_states.{level}", state,
                                     [s.value for s in State]))
            if level == "none":
                # it never applied, silently; earlier versions wrote it in every saved
                # configuration, so it is ignored with a warning rather than refused
                logger.warning("severity_states.none is ignored: the diagnosis gives every "
                               "fault it claims a level (incipient, moderate or severe), so a "
                               "state for 'none' never applies; set those levels instead")
                continue
            states[level] = state
        object.__setattr__(self, "severity_states", FrozenMapping(states))
        conf = check_finite_number("min_confidence", self.min_confidence)
        if not 0.0 <= conf <= 1.0:
            raise invalid("min_confidence", "numbers in [0, 1]", self.min_confidence)
        object.__setattr__(self, "min_confidence", conf)
        if not isinstance(self.latch, bool):
            raise invalid("latch", "true or false", self.latch)
        if self.machine_class is not None:
            check_option("machine_class", self.machine_class, MACHINE_CLASSES)
        if self.zone_boundaries_mm_s is not None:
            object.__setattr__(self, "zone_boundaries_mm_s",
                               zone_boundaries(None, self.zone_boundaries_mm_s))

    @staticmethod
    def _steps(name: str, pair: Any) -> tuple[float, float | None]:
        key = f"rise_db.{name}"
        allowed = "[warning_db] or [warning_db, alarm_db] with 0 < warning_db <= alarm_db"
        try:
            if isinstance(pair, str | bytes) or any(isinstance(v, bool | str) for v in pair):
                raise TypeError
            values = [None if v is None else float(v) for v in pair]
        except (TypeError, ValueError, OverflowError):  # OverflowError: an int past float
            raise invalid(key, allowed, pair) from None
        if len(values) == 1:
            values.append(None)
        if len(values) != 2 or values[0] is None:
            raise invalid(key, allowed, pair)
        warning, alarm = values
        if not (math.isfinite(warning) and warning > 0) or (
                alarm is not None and not (math.isfinite(alarm) and alarm >= warning)):
            raise invalid(key, allowed, pair)
        return (warning, alarm)

    @property
    def zone_boundaries(self) -> tuple[float, float, float] | None:
        """The A/B, B/C, C/D boundaries [mm/s] in use, or None without a zone rule."""
        return zone_boundaries(self.machine_class, self.zone_boundaries_mm_s)

    def replace(self, **changes: Any) -> TrendConfig:
        """Return a copy with ``changes`` applied (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Return the configuration as JSON-safe values (what :meth:`from_dict` reads)."""
        return {
            "baseline_count": self.baseline_count,
            "rise_db": {k: [w] if a is None else [w, a] for k, (w, a) in self.rise_db.items()},
            "severity_states": dict(self.severity_states),
            "min_confidence": self.min_confidence,
            "latch": self.latch,
            "machine_class": self.machine_class,
            "zone_boundaries_mm_s": (None if self.zone_boundaries_mm_s is None
                                     else list(self.zone_boundaries_mm_s)),
        }

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> TrendConfig:
        """Build a configuration from a mapping; unknown keys are refused by name.

        ``rise_db`` replaces the default table whole (a quantity left out is
        not alarmed on); ``severity_states`` changes only the levels it names.
        """
        if not isinstance(values, Mapping):
            raise TypeError(f"values must be a mapping, got {type(values).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise InvalidParameterError(
                f"Unknown key {unknown[0]!r} in the trend configuration; allowed keys are "
                f"{', '.join(repr(k) for k in sorted(known))}.")
        return cls(**dict(values))

    @classmethod
    def from_toml(cls, path: str | Path) -> TrendConfig:
        """Read a configuration from a TOML file with the keys of :meth:`to_dict`.

        Raises
        ------
        InvalidParameterError
            If the file cannot be read or parsed, or holds an unknown key or a bad
            value; the message names the file.
        """
        values = read_toml(path, "trend configuration")
        with naming_file("trend configuration", path):
            return cls.from_dict(values)
