"""Bearings, operating conditions and two-race fault kinematics.

Both the model and the diagnosis need the fault frequencies, so they live here.
Every quantity is in SI units (m, rad, Hz, N); rpm appears only in
:meth:`OperatingCondition.from_rpm` and the ``*_rpm`` properties.

Rotation convention
-------------------
Each race has one *signed* speed in rev/s. Equal signs mean co-rotation,
opposite signs counter-rotation, and an outer speed of zero is the ordinary
machine with a stationary outer race. With ``r = (d / D) cos(alpha)``:

- cage: ``f_c = [f_i (1 - r) + f_o (1 + r)] / 2``
- BPFO = ``Z |f_c - f_o|``, BPFI = ``Z |f_i - f_c|``
- BSF = ``(D / 2d) (1 - r^2) |f_i - f_o|``; a rolling-element defect strikes
  both races, at ``2 BSF``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from enum import StrEnum
from functools import partial
from pathlib import Path
from typing import Any, Self

import numpy as np

from ._frozen import FrozenMapping
from ._units import rpm
from ._validation import (
    check_finite_number,
    check_int,
    check_option,
    check_positive,
    control_character,
    invalid,
    loads_json,
    naming_file,
    parse_error,
    read_toml,
    refuse_special_file,
    refuse_text,
)
from .exceptions import InvalidParameterError
from .speed import SpeedProfile

__all__ = [
    "CATALOGUE",
    "FAULT_LINES",
    "BearingGeometry",
    "FaultFrequencies",
    "FaultPhases",
    "FaultType",
    "OperatingCondition",
    "RotationSense",
    "example_bearing",
    "fault_frequencies",
    "fault_line_coefficients",
    "fault_phase",
    "fault_phases",
    "get_bearing",
]

_INCH = 0.0254


class FaultType(StrEnum):
    """Where a localized defect sits."""

    NONE = "none"
    INNER_RACE = "inner_race"
    OUTER_RACE = "outer_race"
    ROLLING_ELEMENT = "rolling_element"


def _fault_type(fault: Any) -> FaultType:
    """Return ``fault`` as a FaultType, else raise naming the parameter and its values."""
    try:
        return FaultType(fault)
    except ValueError:
        names = [repr(f.value) for f in FaultType]
        raise invalid("fault", ", ".join(names[:-1]) + " and " + names[-1], fault) from None


class RotationSense(StrEnum):
    """How the two races turn relative to each other."""

    CO_ROTATION = "co-rotation"
    COUNTER_ROTATION = "counter-rotation"
    STATIONARY_OUTER = "stationary outer race"
    STATIONARY_INNER = "stationary inner race"
    STATIONARY = "stationary"


_FILE_KEYS = {
    "designation", "n_elements", "element_diameter_m", "pitch_diameter_m",
    "contact_angle_deg", "element_length_m", "radial_clearance_m", "element_type",
    "bore_diameter_m", "outside_diameter_m",
}

_NUMBER_KEYS = ("n_elements", "element_diameter_m", "pitch_diameter_m", "contact_angle_deg",
                "element_length_m", "radial_clearance_m", "bore_diameter_m",
                "outside_diameter_m")

_MAX_ELEMENTS = 10_000
"""Most rolling elements of a geometry: real bearings have a few hundred at most."""

# Largest total radial clearance, as a fraction of the element diameter d. Real clearances
# are a small fraction of d (the NU 1004's 12 um is 0.2 % of its 5.4 mm rollers), and a ball
# in grooves of radius 0.52 d (the model's assumption) cannot have more than
# 2 (0.52 + 0.52 - 1) d = 0.08 d at all: the rings would pass over it. A tenth of d is beyond
# any bearing, worn ones included; a larger value is a unit error (mm given as m) or an
# input the contact laws do not hold for (1 mm on the NU 1004's rollers ran, and diverged).
_MAX_CLEARANCE = 0.1


def _check_clearance(name: str, clearance: float, element_diameter: float) -> None:
    """Refuse a radial clearance above :data:`_MAX_CLEARANCE` of the element diameter."""
    if clearance > _MAX_CLEARANCE * element_diameter:
        raise invalid(name, f"clearances of at most {_MAX_CLEARANCE:g} of the element diameter "
                      f"({_MAX_CLEARANCE * element_diameter:.6g} m; real ones are a few "
                      "tenths of a percent of it)", clearance)


def _unique_keys(path: Path, pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` of a JSON bearing file: refuse a key given twice, naming it."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise InvalidParameterError(f"Bearing file {str(path)!r} gives the key {key!r} "
                                        "more than once; give it once.")
        out[key] = value
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class BearingGeometry:
    """Geometry of a rolling bearing, in SI units.

    Parameters
    ----------
    n_elements : int
        Number of rolling elements Z (3 to 10000).
    element_diameter : float
        Rolling-element diameter d [m].
    pitch_diameter : float
        Pitch diameter D [m]; must exceed ``element_diameter``.
    contact_angle : float, optional
        Contact angle alpha [rad], in [0, pi/2). Default 0.
    element_length : float or None, optional
        Effective roller length l [m] (line contact); None for balls.
    radial_clearance : float, optional
        Total radial internal clearance C_r [m], at most a tenth of
        ``element_diameter``. Default 0.
    element_type : {'roller', 'ball'}, optional
        Sets the Hertz exponent of the model: 10/9 for rollers, 3/2 for balls.
    designation : str or None, optional
        Catalogue name, such as ``'nu1004'`` (text).
    bore_diameter, outside_diameter : float or None, optional
        Bore and outside diameters [m], for information; the bore below
        ``pitch_diameter - element_diameter``, the outside diameter above
        ``pitch_diameter + element_diameter``.

    Examples
    --------
    >>> b = example_bearing()
    >>> print(b.designation, b.n_elements, f"{b.pitch_diameter * 1e3:.1f} mm")
    nu1004 13 31.0 mm
    """

    n_elements: int
    element_diameter: float
    pitch_diameter: float
    contact_angle: float = 0.0
    element_length: float | None = None
    radial_clearance: float = 0.0
    element_type: str = "roller"
    designation: str | None = None
    bore_diameter: float | None = None
    outside_diameter: float | None = None

    def __post_init__(self) -> None:
        n = check_int("n_elements", self.n_elements, minimum=3, maximum=_MAX_ELEMENTS)
        d = check_positive("element_diameter", self.element_diameter)
        dm = check_positive("pitch_diameter", self.pitch_diameter)
        if d >= dm:
            raise InvalidParameterError(
                "Invalid bearing geometry: element_diameter "
                f"({d:.6g} m) must be smaller than pitch_diameter ({dm:.6g} m)."
            )
        if n * d > math.pi * dm:
            raise InvalidParameterError(
                f"Invalid bearing geometry: {n} elements of {d:.6g} m do not fit on a "
                f"pitch circle of {dm:.6g} m."
            )
        alpha = check_finite_number("contact_angle", self.contact_angle)
        if not 0.0 <= alpha < math.pi / 2:
            raise InvalidParameterError(
                "Invalid value for the 'contact_angle' parameter. Allowed values are "
                f"angles in [0, pi/2) rad, but got {alpha!r} instead."
            )
        length = None
        if self.element_length is not None:
            length = check_positive("element_length", self.element_length)
        clearance = check_positive("radial_clearance", self.radial_clearance,
                                   allow_zero=True)
        _check_clearance("radial_clearance", clearance, d)
        check_option("element_type", self.element_type, ("roller", "ball"))
        if self.designation is not None and not isinstance(self.designation, str):
            # a number would be stored in a file as text and read back unequal
            raise invalid("designation", "text or None", self.designation)
        if self.designation is not None and control_character(self.designation):
            # a line break splits one-line output, a NUL cannot be stored in a file
            raise invalid("designation", "text without control characters (tab, newline, "
                          "NUL, ...)", self.designation)
        for name in ("bore_diameter", "outside_diameter"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        # the races need room on each side of the elements: a bore or an outside diameter
        # across the element set is a typing error (mm given as m, the two swapped)
        if self.bore_diameter is not None and self.bore_diameter >= dm - d:
            raise InvalidParameterError(
                f"Invalid bearing geometry: bore_diameter ({self.bore_diameter:.6g} m) must "
                f"be smaller than pitch_diameter - element_diameter ({dm - d:.6g} m).")
        if self.outside_diameter is not None and self.outside_diameter <= dm + d:
            raise InvalidParameterError(
                f"Invalid bearing geometry: outside_diameter ({self.outside_diameter:.6g} m) "
                f"must be larger than pitch_diameter + element_diameter ({dm + d:.6g} m).")
        for name, value in (("n_elements", n), ("element_diameter", d),
                            ("pitch_diameter", dm), ("contact_angle", alpha),
                            ("element_length", length), ("radial_clearance", clearance)):
            object.__setattr__(self, name, value)

    @property
    def diameter_ratio(self) -> float:
        """``r = (d / D) cos(alpha)``, the ratio in every kinematic formula."""
        return self.element_diameter / self.pitch_diameter * math.cos(self.contact_angle)

    @property
    def hertz_exponent(self) -> float:
        """Load-deflection exponent: 10/9 for line (roller), 3/2 for point (ball) contact."""
        return 10.0 / 9.0 if self.element_type == "roller" else 1.5

    @property
    def max_defect_width(self) -> float:
        """Widest localized defect [m] a generator takes on any surface of this bearing.

        Narrower than a rolling element (which would else fall to the floor of the
        defect) and than the element pitch on the inner raceway, ``pi (D - d) / Z``
        (two elements would else be in it at once).

        Examples
        --------
        >>> from cmtool import get_bearing
        >>> print(f"{get_bearing('skf-6205').max_defect_width * 1e3:.2f} mm")
        7.94 mm
        """
        pitch = math.pi * (self.pitch_diameter - self.element_diameter) / self.n_elements
        return min(self.element_diameter, pitch)

    def to_dict(self) -> dict[str, Any]:
        """Return the geometry with the keys of geometry files and HDF5 attributes."""
        out: dict[str, Any] = {
            "n_elements": self.n_elements,
            "element_diameter_m": self.element_diameter,
            "pitch_diameter_m": self.pitch_diameter,
            "contact_angle_deg": math.degrees(self.contact_angle),
            "radial_clearance_m": self.radial_clearance,
            "element_type": self.element_type,
        }
        optional = {
            "designation": self.designation,
            "element_length_m": self.element_length,
            "bore_diameter_m": self.bore_diameter,
            "outside_diameter_m": self.outside_diameter,
        }
        out.update({k: v for k, v in optional.items() if v is not None})
        return out

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> Self:
        """Build a geometry from the keys written by :meth:`to_dict`.

        A mapping with only ``designation`` returns that catalogue bearing; with
        more keys, they override nothing and must describe the whole geometry.
        Anything but a mapping is a TypeError.
        """
        if not isinstance(values, Mapping):  # a list was told it lacked the keys
            raise TypeError(f"values must be a mapping of bearing keys, got "
                            f"{type(values).__name__}")
        unknown = set(values) - _FILE_KEYS
        if unknown:
            raise InvalidParameterError(
                f"Unknown bearing key(s) {sorted(unknown)}; allowed keys are "
                f"{sorted(_FILE_KEYS)}."
            )
        if set(values) == {"designation"}:
            # a catalogue name only: a file (or HDF5 group) naming another file would make
            # cmtool open a path it was never given, and could name itself
            name = str(values["designation"])
            if name.strip().lower() not in CATALOGUE:
                raise InvalidParameterError(
                    f"Unknown bearing {name!r}: a designation alone names a catalogue bearing "
                    f"({', '.join(repr(k) for k in CATALOGUE)}); else give the whole geometry.")
            return CATALOGUE[name.strip().lower()]()  # type: ignore[return-value]
        missing = {"n_elements", "element_diameter_m", "pitch_diameter_m"} - set(values)
        if missing:
            raise InvalidParameterError(
                f"Bearing description lacks {sorted(missing)} (or give only a "
                "catalogue 'designation')."
            )
        for key in _NUMBER_KEYS:  # the constructor refuses text too, but by its own names
            refuse_text(key, values.get(key))
        # and so it would refuse NaN, 0 or -1: as 'element_diameter', a key the description
        # does not have; checked here by the description's keys (the lengths in m)
        for key in ("element_diameter_m", "pitch_diameter_m", "element_length_m",
                    "bore_diameter_m", "outside_diameter_m"):
            if values.get(key) is not None:
                check_positive(key, values[key])
        clearance = check_positive("radial_clearance_m", values.get("radial_clearance_m", 0.0),
                                   allow_zero=True)
        _check_clearance("radial_clearance_m", clearance,
                         check_positive("element_diameter_m", values["element_diameter_m"]))

        def opt(key: str) -> float | None:
            return None if values.get(key) is None else values[key]

        # checked in the description's degrees: its radians would name a key it does not have
        angle = check_finite_number("contact_angle_deg", values.get("contact_angle_deg", 0.0))
        if not 0.0 <= angle < 90.0:
            raise invalid("contact_angle_deg", "angles in [0, 90) degrees",
                          values["contact_angle_deg"])
        return cls(
            n_elements=values["n_elements"],
            element_diameter=values["element_diameter_m"],
            pitch_diameter=values["pitch_diameter_m"],
            contact_angle=math.radians(angle),
            element_length=opt("element_length_m"),
            radial_clearance=values.get("radial_clearance_m", 0.0),
            element_type=str(values.get("element_type", "roller")),
            designation=None if values.get("designation") is None
            else str(values["designation"]),
            bore_diameter=opt("bore_diameter_m"),
            outside_diameter=opt("outside_diameter_m"),
        )

    @classmethod
    def from_file(cls, path: str | Path) -> Self:
        """Read a geometry from a TOML or JSON file with the keys of :meth:`to_dict`.

        A TOML file may hold the keys at top level or in a ``[bearing]`` table.
        """
        path = Path(path)
        if path.suffix.lower() != ".json":
            values: Any = read_toml(path, "bearing file")
        else:
            refuse_special_file(path, "bearing file")
            try:
                text = path.read_text(encoding="utf-8-sig")
                values = loads_json(text)
                # json keeps the last of a repeated key without a word; TOML refuses it.
                # Parsed again only once the limits of loads_json have passed.
                json.loads(text, object_pairs_hook=partial(_unique_keys, path))
            except OSError as exc:
                raise InvalidParameterError(
                    f"Cannot read bearing file {str(path)!r}: {exc.strerror}.") from None
            except InvalidParameterError:  # a repeated key (_unique_keys)
                raise
            except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError, too deep
                raise parse_error("bearing file", path, exc, "JSON") from None
        if isinstance(values, dict) and isinstance(values.get("bearing"), dict):
            values = values["bearing"]
        if not isinstance(values, dict):
            raise InvalidParameterError(f"Bearing file {str(path)!r} holds no table of keys.")
        with naming_file("bearing file", path):
            return cls.from_dict(values)


# Catalogue ---------------------------------------------------------------------

def _nu1004() -> BearingGeometry:
    """SKF NU 1004 cylindrical roller bearing, the seed paper's Table 1.

    Bore 20 mm, outside 42 mm, pitch 31 mm, 13 rollers of 5.4 mm, contact angle
    0, total radial clearance 12 um (Tian et al., Table 1). The paper gives no
    roller length; we assume 6.0 mm, the length of an NU 1004's roller set
    inside its 12 mm width less the two guide ribs. It enters only the contact
    stiffness, as ``l^(8/9)``.
    """
    return BearingGeometry(
        n_elements=13, element_diameter=5.4e-3, pitch_diameter=31.0e-3,
        element_length=6.0e-3, radial_clearance=12e-6, element_type="roller",
        designation="nu1004", bore_diameter=20e-3, outside_diameter=42e-3,
    )


def _skf_6205() -> BearingGeometry:
    """SKF 6205-2RS JEM deep-groove ball bearing, CWRU drive end.

    9 balls of 0.3126 in on a 1.537 in pitch circle, contact angle 0 (CWRU
    Bearing Data Center, bearing specifications).
    """
    return BearingGeometry(
        n_elements=9, element_diameter=0.3126 * _INCH, pitch_diameter=1.537 * _INCH,
        element_type="ball", designation="skf-6205",
        bore_diameter=25e-3, outside_diameter=52e-3,
    )


def _skf_6203() -> BearingGeometry:
    """SKF 6203-2RS JEM deep-groove ball bearing, CWRU fan end.

    8 balls of 0.2656 in on a 1.122 in pitch circle, contact angle 0 (CWRU
    Bearing Data Center, bearing specifications).
    """
    return BearingGeometry(
        n_elements=8, element_diameter=0.2656 * _INCH, pitch_diameter=1.122 * _INCH,
        element_type="ball", designation="skf-6203",
        bore_diameter=17e-3, outside_diameter=40e-3,
    )


def _mfpt() -> BearingGeometry:
    """Test bearing of the MFPT Society fault data set (NICE bearing).

    8 rolling elements of 0.235 in on a 1.245 in pitch circle, contact angle 0
    (MFPT data set description). The description calls them rollers, but the
    bearing is a ball bearing, so the model uses point contact (exponent 3/2).
    """
    return BearingGeometry(
        n_elements=8, element_diameter=0.235 * _INCH, pitch_diameter=1.245 * _INCH,
        element_type="ball", designation="mfpt",
    )


# read-only: one thread or caller adding or removing a name would change every other's
CATALOGUE = FrozenMapping({
    "nu1004": _nu1004,
    "skf-6205": _skf_6205,
    "skf-6203": _skf_6203,
    "mfpt": _mfpt,
})
"""Catalogue bearings by name (read-only); each factory's docstring gives its source."""


def get_bearing(name_or_path: str | Path | BearingGeometry) -> BearingGeometry:
    """Return a catalogue bearing by name, or read one from a TOML/JSON file.

    Parameters
    ----------
    name_or_path : str, path or BearingGeometry
        A name from :data:`CATALOGUE` (case-insensitive), a path to a ``.toml``
        or ``.json`` geometry file, or a geometry (returned as is).

    Examples
    --------
    >>> print(get_bearing("skf-6205").n_elements)
    9
    """
    if isinstance(name_or_path, BearingGeometry):
        return name_or_path
    if not isinstance(name_or_path, str | os.PathLike):
        raise InvalidParameterError(
            f"A bearing is a catalogue name, a geometry file or a BearingGeometry, not "
            f"{type(name_or_path).__name__} {name_or_path!r}.")
    key = str(name_or_path).strip().lower()
    if key in CATALOGUE:
        return CATALOGUE[key]()
    path = Path(name_or_path)
    if path.suffix.lower() in (".toml", ".json"):
        return BearingGeometry.from_file(path)
    raise InvalidParameterError(
        f"Unknown bearing {str(name_or_path)!r}. Allowed values are "
        f"{', '.join(repr(k) for k in CATALOGUE)} or a .toml/.json geometry file."
    )


def example_bearing() -> BearingGeometry:
    """Return the seed paper's NU 1004 bearing, for examples and tests."""
    return _nu1004()


# Operating condition and kinematics ---------------------------------------------

@dataclass(frozen=True, slots=True, kw_only=True)
class OperatingCondition:
    """Speeds of both races and the radial load.

    Parameters
    ----------
    inner_race_hz : float
        Signed inner-race speed [rev/s].
    outer_race_hz : float, optional
        Signed outer-race speed [rev/s]; 0 (default) is a stationary outer race.
    radial_load : float, optional
        Radial load carried by the bearing [N], fixed in space. Default 0.

    Examples
    --------
    >>> c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    >>> print(c.rotation, f"{c.inner_race_hz:.3f} Hz")
    counter-rotation 16.667 Hz
    """

    inner_race_hz: float
    outer_race_hz: float = 0.0
    radial_load: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "inner_race_hz",
                           check_finite_number("inner_race_hz", self.inner_race_hz))
        object.__setattr__(self, "outer_race_hz",
                           check_finite_number("outer_race_hz", self.outer_race_hz))
        object.__setattr__(self, "radial_load",
                           check_positive("radial_load", self.radial_load, allow_zero=True))

    @classmethod
    def from_rpm(cls, inner_rpm: float, outer_rpm: float = 0.0, *,
                 radial_load: float = 0.0) -> Self:
        """Build a condition from signed speeds in rpm and a load in N."""
        return cls(
            inner_race_hz=check_finite_number("inner_rpm", inner_rpm) / 60.0,
            outer_race_hz=check_finite_number("outer_rpm", outer_rpm) / 60.0,
            radial_load=radial_load,
        )

    @classmethod
    def from_speed(cls, speed: SpeedProfile, *, radial_load: float = 0.0,
                   start: float | None = None, stop: float | None = None) -> Self:
        """Return the mean speeds of a :class:`~cmtool.speed.SpeedProfile` over a span.

        Examples
        --------
        >>> from cmtool.speed import SpeedProfile
        >>> p = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [-250.0, -625.0])
        >>> c = OperatingCondition.from_speed(p, radial_load=300.0)
        >>> print(f"{c.inner_race_rpm:.1f} {c.outer_race_rpm:.1f} {c.rotation}")
        700.0 -437.5 counter-rotation
        """
        if not isinstance(speed, SpeedProfile):
            raise TypeError(f"speed must be a SpeedProfile, got {type(speed).__name__}")
        inner, outer = speed.mean_hz(start, stop)
        return cls(inner_race_hz=inner, outer_race_hz=outer, radial_load=radial_load)

    @property
    def inner_race_rpm(self) -> float:
        """Signed inner-race speed [rpm]."""
        return rpm(self.inner_race_hz)

    @property
    def outer_race_rpm(self) -> float:
        """Signed outer-race speed [rpm]."""
        return rpm(self.outer_race_hz)

    @property
    def relative_hz(self) -> float:
        """Speed of the inner race relative to the outer race [rev/s]."""
        return self.inner_race_hz - self.outer_race_hz

    @property
    def rotation(self) -> RotationSense:
        """Co-rotation, counter-rotation or a stationary race, from the signs."""
        fi, fo = self.inner_race_hz, self.outer_race_hz
        if fi == 0 and fo == 0:
            return RotationSense.STATIONARY
        if fo == 0:
            return RotationSense.STATIONARY_OUTER
        if fi == 0:
            return RotationSense.STATIONARY_INNER
        same = (fi > 0) == (fo > 0)
        return RotationSense.CO_ROTATION if same else RotationSense.COUNTER_ROTATION

    def to_dict(self) -> dict[str, Any]:
        """Return the condition with the keys of HDF5 attributes (JSON-safe).

        The speeds in rpm, as the files hold them, the load in N and the sense of
        rotation.
        """
        return {"inner_race_rpm": self.inner_race_rpm, "outer_race_rpm": self.outer_race_rpm,
                "radial_load_n": self.radial_load, "rotation": self.rotation.value}


@dataclass(frozen=True, slots=True, kw_only=True)
class FaultFrequencies:
    """Characteristic frequencies of a bearing at one operating condition [Hz].

    Attributes
    ----------
    ftf : float
        Cage (fundamental train) speed in the fixed frame, ``|f_c|``.
    bpfo, bpfi : float
        Rate at which elements pass a point of the outer / inner race.
    bsf : float
        Element spin relative to the cage; a rolling-element defect strikes the
        races at ``two_bsf``.
    two_bsf : float
        ``2 BSF``.
    inner_modulation, outer_modulation, element_modulation : float
        Sideband spacing of each fault for a load fixed in space: the speed at
        which the defect passes through the load zone (``|f_i|``, ``|f_o|``,
        ``|f_c|``). Zero means no load-zone modulation.
    load_zone : float
        Rate at which elements pass a point fixed in space, ``Z |f_c|``: the
        varying-compliance line of a healthy loaded bearing. With a stationary
        outer race it coincides with BPFO.
    inner_race_hz, outer_race_hz : float
        The absolute race speeds used.
    """

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float
    two_bsf: float
    inner_modulation: float
    outer_modulation: float
    element_modulation: float
    load_zone: float
    inner_race_hz: float
    outer_race_hz: float

    def of(self, fault: FaultType | str) -> float:
        """Return the fault line of ``fault`` (0 for ``'none'``)."""
        fault = _fault_type(fault)
        return {
            FaultType.NONE: 0.0,
            FaultType.INNER_RACE: self.bpfi,
            FaultType.OUTER_RACE: self.bpfo,
            FaultType.ROLLING_ELEMENT: self.two_bsf,
        }[fault]

    def modulation(self, fault: FaultType | str) -> float:
        """Return the sideband spacing of ``fault`` for a load fixed in space."""
        fault = _fault_type(fault)
        return {
            FaultType.NONE: 0.0,
            FaultType.INNER_RACE: self.inner_modulation,
            FaultType.OUTER_RACE: self.outer_modulation,
            FaultType.ROLLING_ELEMENT: self.element_modulation,
        }[fault]

    def to_dict(self) -> dict[str, float]:
        """Return every frequency by name (JSON-safe)."""
        return asdict(self)


def fault_frequencies(bearing: BearingGeometry,
                      condition: OperatingCondition) -> FaultFrequencies:
    """Return the fault frequencies of ``bearing`` for two turning races.

    Parameters
    ----------
    bearing : BearingGeometry
    condition : OperatingCondition
        Signed race speeds; the load does not enter the kinematics.

    Returns
    -------
    FaultFrequencies

    Raises
    ------
    InvalidParameterError
        If a line of the speeds overflows float64 (speeds near 1e308 Hz).

    Notes
    -----
    Rolling without slip, with ``r = (d/D) cos(alpha)``, the cage turns at
    ``f_c = [f_i (1 - r) + f_o (1 + r)] / 2``; then ``BPFO = Z |f_c - f_o|``,
    ``BPFI = Z |f_i - f_c|`` and ``BSF = (D / 2d)(1 - r^2) |f_i - f_o|``
    (Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., sec. 7; extended
    to a turning outer race by working in the cage frame).

    Examples
    --------
    The seed paper's bearing, co- and counter-rotating:

    >>> b = example_bearing()
    >>> co = fault_frequencies(b, OperatingCondition.from_rpm(1000, 625))
    >>> print(f"{co.bpfo:.3f} {co.bpfi:.3f}")
    33.548 47.702
    >>> counter = fault_frequencies(b, OperatingCondition.from_rpm(1000, -625))
    >>> print(f"{counter.bpfo:.3f} {counter.bpfi:.3f}")
    145.376 206.707
    """
    _check_bearing(bearing)
    if not isinstance(condition, OperatingCondition):
        raise TypeError(
            f"condition must be an OperatingCondition, got {type(condition).__name__}"
        )
    fi, fo = condition.inner_race_hz, condition.outer_race_hz
    lines = {name: abs(value) for name, value in _signed_lines(bearing, fi, fo).items()}
    over = [name for name, value in lines.items() if not math.isfinite(value)]
    if over:  # 1e308 Hz returned lines of inf without a word
        raise InvalidParameterError(
            f"The fault lines of race speeds {fi:g} Hz (inner) and {fo:g} Hz (outer) overflow "
            f"float64 ({', '.join(over)}); give the speeds in Hz (rev/s).")
    return FaultFrequencies(**lines, inner_race_hz=fi, outer_race_hz=fo)


def _check_bearing(bearing: Any) -> None:
    if not isinstance(bearing, BearingGeometry):
        raise TypeError(f"bearing must be a BearingGeometry, got {type(bearing).__name__}")


def _signed_lines(bearing: BearingGeometry, fi: Any, fo: Any) -> dict[str, Any]:
    """Every kinematic line, signed, from the race speeds (or race phases) ``fi``, ``fo``.

    The one set of formulas behind :func:`fault_frequencies` (which takes the
    magnitudes) and :func:`fault_phases` (which feeds it the race phases: every line
    is linear in the two race speeds, so the same formula integrates term by term).
    Works elementwise on floats and arrays.
    """
    z = bearing.n_elements
    r = bearing.diameter_ratio
    fc = 0.5 * (fi * (1.0 - r) + fo * (1.0 + r))
    bsf = bearing.pitch_diameter / (2.0 * bearing.element_diameter) * (1.0 - r * r) \
        * (fi - fo)
    return {
        "ftf": fc,
        "bpfo": z * (fc - fo),
        "bpfi": z * (fi - fc),
        "bsf": bsf,
        "two_bsf": 2.0 * bsf,
        "inner_modulation": fi,
        "outer_modulation": fo,
        "element_modulation": fc,
        "load_zone": z * fc,
    }


FAULT_LINES = ("ftf", "bpfo", "bpfi", "bsf", "two_bsf", "inner_modulation",
               "outer_modulation", "element_modulation", "load_zone")
"""Names of the kinematic lines, as in :class:`FaultFrequencies` and :class:`FaultPhases`."""

_FAULT_LINE = {FaultType.INNER_RACE: "bpfi", FaultType.OUTER_RACE: "bpfo",
               FaultType.ROLLING_ELEMENT: "two_bsf"}


def fault_line_coefficients(bearing: BearingGeometry) -> dict[str, tuple[float, float]]:
    """Each kinematic line as a signed combination of the two race speeds.

    Every line is ``a f_i + b f_o`` (and its phase ``a phi_i + b phi_o``); this
    returns ``(a, b)`` by line name (:data:`FAULT_LINES`). The order of a line per
    revolution of the inner race is then ``a + b f_o / f_i``.

    Examples
    --------
    >>> c = fault_line_coefficients(example_bearing())
    >>> print([f"{v:.4f}" for v in c["bpfo"]], [f"{v:.4f}" for v in c["ftf"]])
    ['5.3677', '-5.3677'] ['0.4129', '0.5871']
    """
    _check_bearing(bearing)
    inner = _signed_lines(bearing, 1.0, 0.0)
    outer = _signed_lines(bearing, 0.0, 1.0)
    return {name: (float(inner[name]), float(outer[name])) for name in FAULT_LINES}


@dataclass(frozen=True, slots=True, eq=False)
class FaultPhases:
    """Signed phases and instantaneous frequencies of the kinematic lines at times ``t``.

    The phase of a line counts its events: an outer-race defect is struck once
    per unit of ``phases['bpfo']``, so resampling at uniform steps of that phase
    puts the defect at order 1 however both speeds move. Signs follow the race
    speeds (a line turns negative when the relative speed does); with constant
    speeds, ``|phase| = frequency * t`` exactly.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times [s] from the recording's first sample.
    phases : mapping of str to ndarray, shape (n,)
        Phase [cycles] of each requested line (names of :data:`FAULT_LINES`),
        zero at ``t = 0``.
    frequencies : mapping of str to ndarray, shape (n,)
        Signed instantaneous frequency [Hz] of each requested line.
    """

    t: Any
    phases: Mapping[str, Any]
    frequencies: Mapping[str, Any]

    def _line(self, fault: FaultType | str, table: Mapping[str, Any]) -> Any:
        fault = _fault_type(fault)
        if fault is FaultType.NONE:
            return np.zeros_like(self.t)
        name = _FAULT_LINE[fault]
        if name not in table:
            raise InvalidParameterError(
                f"The {name!r} line was not computed; pass lines=None or include it.")
        return table[name]

    def of(self, fault: FaultType | str) -> Any:
        """Phase [cycles] of the fault line of ``fault`` (zeros for ``'none'``)."""
        return self._line(fault, self.phases)

    def frequency_of(self, fault: FaultType | str) -> Any:
        """Instantaneous frequency [Hz] of the fault line of ``fault``."""
        return self._line(fault, self.frequencies)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict (lists of floats)."""
        return {"t_s": np.asarray(self.t).tolist(),
                "phases_cycles": {k: np.asarray(v).tolist() for k, v in self.phases.items()},
                "frequencies_hz": {k: np.asarray(v).tolist()
                                   for k, v in self.frequencies.items()}}


def fault_phases(bearing: BearingGeometry, speed: SpeedProfile | OperatingCondition,
                 t: Any, *, lines: Sequence[str] | None = None) -> FaultPhases:
    """Phases and instantaneous frequencies of the fault lines for time-varying speeds.

    Parameters
    ----------
    bearing : BearingGeometry
    speed : SpeedProfile or OperatingCondition
        Signed race speeds against time; a condition is a constant profile.
    t : array_like
        Times [s] from the recording's first sample (any shape; flattened to 1-D).
    lines : sequence of str, optional
        Names of :data:`FAULT_LINES` to compute (default all); each line costs
        two arrays of ``t``'s size.

    Returns
    -------
    FaultPhases

    Notes
    -----
    Every line is the same linear combination of the race speeds as in
    :func:`fault_frequencies`, e.g. ``BPFO = Z (f_c - f_o)`` with
    ``f_c = [f_i (1 - r) + f_o (1 + r)] / 2``. Replacing the speeds by the exact
    race phases of :meth:`SpeedProfile.phase_at` gives the line's phase, and by
    the speeds at ``t`` its instantaneous frequency.

    Examples
    --------
    Both spools ramping, counter-rotating; the BPFO phase over 10 s:

    >>> from cmtool.speed import SpeedProfile
    >>> b = example_bearing()
    >>> p = SpeedProfile.from_rpm([0.0, 10.0], [400.0, 1000.0], [-250.0, -625.0])
    >>> ph = fault_phases(b, p, [0.0, 10.0], lines=["bpfo"])
    >>> print(f"{ph.phases['bpfo'][-1]:.2f} cycles, {ph.frequencies['bpfo'][-1]:.3f} Hz")
    1017.63 cycles, 145.376 Hz
    """
    _check_bearing(bearing)
    if isinstance(speed, OperatingCondition):
        speed = SpeedProfile.constant(speed.inner_race_hz, speed.outer_race_hz)
    if not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile or an OperatingCondition, got "
                        f"{type(speed).__name__}")
    if lines is None:
        names = FAULT_LINES
    else:
        if not isinstance(lines, str) and not isinstance(lines, Iterable):
            raise invalid("lines", "None, a line name or a sequence of them", lines)
        names = tuple(lines) if not isinstance(lines, str) else (lines,)
        for name in names:
            check_option("lines", name, FAULT_LINES)
    with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
        phase = speed.phase_at(t).reshape(2, -1)  # validates t
        all_phases = _signed_lines(bearing, phase[0], phase[1])
    tt = np.array(t, dtype=np.float64).ravel()
    _check_phases(tt, (all_phases[n] for n in names))
    rate = speed.speed_at(tt)
    all_rates = _signed_lines(bearing, rate[0], rate[1])
    tt.setflags(write=False)
    return FaultPhases(
        t=tt,
        phases=FrozenMapping({n: _frozen(all_phases[n], tt) for n in names}),
        frequencies=FrozenMapping({n: _frozen(all_rates[n], tt) for n in names}),
    )


def fault_phase(bearing: BearingGeometry, speed: SpeedProfile | OperatingCondition,
                line: str, t: Any) -> Any:
    """Phase [cycles] of one kinematic line at times ``t``: the light form of :func:`fault_phases`.

    The line's phase is ``a phi_i + b phi_o`` with the coefficients of
    :func:`fault_line_coefficients` and the exact race phases of the profile; no
    frequencies are computed. Made for order tracking, e.g.
    ``angular_resample(x, fs, lambda t: fault_phase(bearing, speed, "bpfo", t), ...)``.

    Parameters
    ----------
    bearing : BearingGeometry
    speed : SpeedProfile or OperatingCondition
    line : str
        One of :data:`FAULT_LINES`.
    t : array_like
        Times [s] from the recording's first sample.

    Returns
    -------
    ndarray
        Same shape as ``t``; signed as in :func:`fault_phases`.

    Examples
    --------
    >>> c = OperatingCondition.from_rpm(1000, -625)
    >>> print(f"{float(fault_phase(example_bearing(), c, 'bpfo', 2.0)):.3f}")
    290.753
    """
    _check_bearing(bearing)
    check_option("line", line, FAULT_LINES)
    if isinstance(speed, OperatingCondition):
        speed = SpeedProfile.constant(speed.inner_race_hz, speed.outer_race_hz)
    if not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile or an OperatingCondition, got "
                        f"{type(speed).__name__}")
    a, b = fault_line_coefficients(bearing)[line]
    with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
        inner, outer = speed.phase_at(t)
        out = a * inner + b * outer
    _check_phases(np.asarray(t, dtype=np.float64), (out,))
    return out


def _check_phases(t: Any, phases: Iterable[Any]) -> None:
    """Refuse times at which a phase overflows float64 (1e308 s gave inf with a warning)."""
    for phase in phases:
        bad = ~np.isfinite(np.asarray(phase))
        if np.any(bad):
            at = float(np.broadcast_to(t, bad.shape)[bad].flat[0])
            raise invalid("t", "times [s] at which the phases of the lines are finite "
                          f"(at {at:.3g} s a phase exceeds float64's 1.8e308 cycles)", at)


def _frozen(values: Any, like: Any) -> Any:
    out = np.array(np.broadcast_to(values, like.shape), dtype=np.float64)
    out.setflags(write=False)
    return out
