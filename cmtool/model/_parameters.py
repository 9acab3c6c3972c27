"""Model parameters of the dynamic bearing model and the default contact stiffness."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Self

from .._validation import check_finite_number, check_int, check_positive, check_snr_db, invalid
from ..bearing import BearingGeometry, _check_bearing
from ..exceptions import InvalidParameterError
from ._hertz import contacts

__all__ = ["ModelParameters", "contact_stiffness"]

# Palmgren line contact, one roller-race contact: delta = 3.84e-5 Q^0.9 / l^0.8 (mm, N, mm),
# inverted: Q = 8.06e4 l^(8/9) delta^(10/9) in N and mm (model-notes item 3).
_PALMGREN_COEFF = 8.06e4
_MM_TO_M_10_9 = 1000.0 ** (10.0 / 9.0)  # N/mm^(10/9) -> N/m^(10/9)


def _series(k_inner: float, k_outer: float, n: float) -> float:
    """Stiffness of two Hertz contacts in series: the paper's eq. (3)."""
    return (k_inner ** (-1.0 / n) + k_outer ** (-1.0 / n)) ** (-n)


def check_planar(bearing: BearingGeometry) -> None:
    """Refuse a bearing with a non-zero contact angle: the dynamic model is planar.

    Its 4 degrees of freedom are the radial motions of the rings, its contact
    deflections, stiffness and forces those of radial contacts; an angular-contact
    bearing needs the axial motion and the contact angle in the contact law, which
    the model does not have (the kinematics, :func:`cmtool.fault_frequencies`, do).
    """
    if bearing.contact_angle != 0.0:
        which = "this bearing" if bearing.designation is None \
            else f"bearing {bearing.designation!r}"
        raise InvalidParameterError(
            f"The dynamic model is planar (4 radial degrees of freedom, radial contacts): it "
            f"cannot simulate the contact angle of {which} "
            f"({math.degrees(bearing.contact_angle):.6g} deg), only 0; the fault "
            "frequencies and the diagnosis take it.")


def contact_stiffness(bearing: BearingGeometry) -> float:
    """Return the load-deflection coefficient K of one rolling element, both contacts.

    ``Q = K delta^n`` with ``delta`` the total compression of the element between
    the two races [m] and ``Q`` the element load [N]; K is in N/m^n.

    Parameters
    ----------
    bearing : BearingGeometry
        A roller bearing needs ``element_length``.

    Returns
    -------
    float
        K [N/m^(10/9)] for rollers, [N/m^(3/2)] for balls.

    Raises
    ------
    TypeError
        If ``bearing`` is not a :class:`~cmtool.BearingGeometry` (a designation
        such as ``'nu1004'`` is not looked up: use :func:`cmtool.get_bearing`).
    InvalidParameterError
        For a roller bearing without ``element_length``, or a bearing with a
        non-zero contact angle (the model is planar: :func:`check_planar`).

    Notes
    -----
    Rollers: Palmgren's line-contact formula for one roller-race contact,
    ``delta = 3.84e-5 Q^0.9 / l^0.8`` (mm, N), inverted to
    ``K_1 = 8.06e4 l^(8/9)`` N/mm^(10/9) and converted with ``1000^(10/9)``. The
    formula does not depend on the race curvature, so both contacts are equal and
    in series ``K = K_1 / 2^(10/9)``.

    Balls: Hertz point contact with the Hamrock-Brewe approximations of the
    ellipticity and the elliptic integrals, steel on steel (E = 208 GPa,
    nu = 0.3), groove radius 0.52 d on both races (an assumption: catalogues do
    not give it), zero contact angle; inner and outer contact in series
    (eq. 3 of the paper).

    Examples
    --------
    >>> from cmtool import example_bearing
    >>> print(f"{contact_stiffness(example_bearing()):.3e}")
    3.953e+08
    """
    if not isinstance(bearing, BearingGeometry):
        raise TypeError("bearing must be a BearingGeometry (cmtool.get_bearing() looks one up "
                        f"by designation), got {type(bearing).__name__}")
    check_planar(bearing)
    n = bearing.hertz_exponent
    if bearing.element_type == "roller":
        if bearing.element_length is None:
            which = ("this bearing" if bearing.designation is None
                     else f"bearing {bearing.designation!r}")
            raise InvalidParameterError(
                "The contact stiffness of a roller bearing needs its 'element_length'; "
                f"{which} has none. Give the geometry an element_length "
                "('element_length_m' in a bearing file) or set "
                "ModelParameters(contact_stiffness=...)."
            )
        k_one = _PALMGREN_COEFF * (bearing.element_length * 1e3) ** (8.0 / 9.0) * _MM_TO_M_10_9
        return _series(k_one, k_one, n)
    inner, outer = contacts(bearing)
    return _series(inner.point_coefficient(), outer.point_coefficient(), n)


def _non_negative(name: str, value: Any) -> float:
    return check_positive(name, value, allow_zero=True)


def _at_least(minimum: float) -> Callable[[str, Any], float]:
    def check(name: str, value: Any) -> float:
        out = check_positive(name, value)
        if out < minimum:
            raise invalid(name, f"numbers >= {minimum:g}", out)
        return out
    return check


def _angle(name: str, value: Any) -> float:
    # reduced to one turn (exact below 2 pi): at 1e300 rad every element sat at one angle
    return math.fmod(check_finite_number(name, value), 2.0 * math.pi)


# Largest raceway waviness RMS [m]: ground raceways have tens of nanometres (default 10 nm);
# beyond a micrometre the profile rivals the clearance and the contact deflections
# (about 12 and 10 um on the NU 1004) and is a form error, not waviness.
_MAX_WAVINESS = 1e-6


def _waviness(name: str, value: Any) -> float:
    out = check_positive(name, value, allow_zero=True)
    if out > _MAX_WAVINESS:
        raise invalid(name, f"RMS heights from 0 to {_MAX_WAVINESS:g} m (1 um; ground "
                      "raceways have tens of nm)", out)
    return out


# Largest inlet viscosity [Pa s] and pressure-viscosity coefficient [1/Pa] of a lubricant:
# bearing oils run at 1e-3 to 1 Pa s (a heavy gear oil cold at some 10) and have 0.3e-8
# (water glycol) to 4e-8 1/Pa (traction fluids). Far beyond (1e30 of either) the film at
# the load was metres thick and the static load distribution failed after some 5 s with
# "did not converge", naming neither.
_MAX_VISCOSITY = 1e3
_MAX_PRESSURE_VISCOSITY = 1e-7


def _lubricant_viscosity(name: str, value: Any) -> float:
    out = check_positive(name, value)
    if out > _MAX_VISCOSITY:
        raise InvalidParameterError(
            f"Invalid value for the {name!r} parameter: lubricant_viscosity = {out:g} Pa s is "
            f"beyond any lubricant (bearing oils run at 1e-3 to 1 Pa s); the model takes up to "
            f"{_MAX_VISCOSITY:g} Pa s: give the dynamic viscosity in Pa s (not mPa s), or None "
            "for dry contacts.")
    return out


def _pressure_viscosity(name: str, value: Any) -> float:
    out = check_positive(name, value, allow_zero=True)
    if out > _MAX_PRESSURE_VISCOSITY:
        raise InvalidParameterError(
            f"Invalid value for the {name!r} parameter: pressure_viscosity = {out:g} 1/Pa is "
            "beyond any lubricant (0.3e-8 for water glycol to 4e-8 1/Pa for traction "
            f"fluids); the model takes 0 to {_MAX_PRESSURE_VISCOSITY:g} 1/Pa: give it in 1/Pa "
            "(not 1/GPa).")
    return out


def _snr_db(name: str, value: Any) -> float:
    return check_snr_db(name, value, none_allowed=True)  # None is taken before the check


def _fraction(name: str, value: Any) -> float:
    out = check_positive(name, value, allow_zero=True)
    # The jitter eps of the cage speed relative to the outer race is Gaussian: the cage runs
    # backwards relative to it (1 + eps < 0) a fraction Phi(-1 / slip) of the time, at any
    # slip above 0: 3e-7 at 0.2, 2.3 % at the bound 0.5 (the step rule's 4 standard
    # deviations of headroom then triple the steps); real cage slip is 1-2 %.
    if out > 0.5:
        raise invalid(name, "fractions from 0 to 0.5", out)
    return out


def _damping_ratio(name: str, value: Any) -> float:
    out = check_positive(name, value)
    if out >= 1.0:
        raise invalid(name, "damping ratios in (0, 1)", out)
    return out


def _hertz_exponent(name: str, value: Any) -> float:
    out = check_finite_number(name, value)
    if not 1.0 <= out <= 2.0:
        raise invalid(name, "numbers in [1, 2] or None", value)
    return out


def _integer(minimum: int, maximum: int | None = None) -> Callable[[str, Any], int]:
    return lambda name, value: check_int(name, value, minimum=minimum, maximum=maximum)


# Most Newton iterations per step and harmonics of a fault line: far beyond use (the
# default 30 iterations converge in 2-3; 10 harmonics), and within what the kernels read:
# they hold max_iter as a float64 cast to int64, so 1e19 iterations were none ("did not
# converge" at the first step), and max_harmonic = 10**400 overflowed float64 (an
# OverflowError).
_MAX_COUNT = 10**6


def _boolean(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise invalid(name, "True and False", value)
    return value


# The validator of every field (None stays None for the optional ones).
_CHECKS: dict[str, Callable[[str, Any], Any]] = {
    "inner_race_mass": check_positive,
    "outer_race_mass": check_positive,
    "damping": _non_negative,
    "contact_stiffness": check_positive,
    "hertz_exponent": _hertz_exponent,
    "outer_support_stiffness": check_positive,
    "outer_support_damping": _non_negative,
    "load_angle": check_finite_number,
    "unbalance_inner": _non_negative,
    "unbalance_outer": _non_negative,
    "slip": _fraction,
    "slip_correlation_time": check_positive,
    "transfer_path": _boolean,
    "transfer_frequency": check_positive,
    "transfer_damping": _damping_ratio,
    "snr_db": _snr_db,
    "time_step": check_positive,
    "steps_per_period": _at_least(8),
    "steps_per_defect": _at_least(4),
    "newton_tol": check_positive,
    "max_iter": _integer(2, _MAX_COUNT),
    "max_harmonic": _integer(1, _MAX_COUNT),
    "cage_angle": _angle,
    "lubricant_viscosity": _lubricant_viscosity,
    "pressure_viscosity": _pressure_viscosity,
    "contact_damping": _non_negative,
    "waviness": _waviness,
}
_OPTIONAL = ("contact_stiffness", "hertz_exponent", "snr_db", "time_step", "lubricant_viscosity")

# The SI unit of every field ("1": a dimensionless number, a ratio or a count; the flag
# transfer_path has none), the one source of the units that tables of parameters print
# (ModelParameters.units). n in N/m^n is the Hertz exponent.
_UNITS: dict[str, str] = {
    "inner_race_mass": "kg",
    "outer_race_mass": "kg",
    "damping": "N s/m",
    "contact_stiffness": "N/m^n",
    "hertz_exponent": "1",
    "outer_support_stiffness": "N/m",
    "outer_support_damping": "N s/m",
    "load_angle": "rad",
    "unbalance_inner": "N",
    "unbalance_outer": "N",
    "slip": "1",
    "slip_correlation_time": "s",
    "transfer_path": "-",
    "transfer_frequency": "Hz",
    "transfer_damping": "1",
    "snr_db": "dB",
    "time_step": "s",
    "steps_per_period": "1",
    "steps_per_defect": "1",
    "newton_tol": "m/s^2",
    "max_iter": "1",
    "max_harmonic": "1",
    "cage_angle": "rad",
    "lubricant_viscosity": "Pa s",
    "pressure_viscosity": "1/Pa",
    "contact_damping": "s/m",
    "waviness": "m",
}


@dataclass(frozen=True, slots=True, kw_only=True)
class ModelParameters:
    """Physical and numerical parameters of the dynamic bearing model (SI units).

    The defaults are the seed paper's (Tian et al., Table 1) where it gives a
    value, the lead's choices elsewhere (see ``docs/model.md``). The realism
    options (an EHL film in series with Hertz, Hunt-Crossley contact damping,
    raceway waviness, slip, the casing transfer path, sensor noise) can be
    switched off to reproduce the paper: :meth:`paper` does that.

    Parameters
    ----------
    inner_race_mass, outer_race_mass : float
        Masses of the two rings with what moves rigidly with them [kg]. Paper: 0.3.
    damping : float
        Viscous damping of each race to ground [N s/m]. Paper: 200.
    contact_stiffness : float or None
        K of one element, both contacts in series [N/m^n]; None computes it from
        the geometry with :func:`contact_stiffness`. :func:`simulate` refuses a K
        under which one element would carry more than 1e9 N at a compression of
        1 um (the NU 1004's carries 85 N).
    hertz_exponent : float or None
        n; None takes ``bearing.hertz_exponent`` (10/9 rollers, 3/2 balls).
        Another n needs ``contact_stiffness`` too (refused without it: the
        geometry's K is in the units of the bearing's own exponent).
    outer_support_stiffness, outer_support_damping : float
        Support of the outer race (the outer rotor and its bearings, or the
        housing) [N/m], [N s/m]. It reacts the load; defaults 2e7 and 250.
    load_angle : float
        Direction of the radial load on the inner race [rad] from the x axis.
        Default 0 (the paper puts W in the x equations).
    unbalance_inner, unbalance_outer : float
        Amplitude of the rotating unbalance force of each rotor at its operating
        speed [N], applied to its race and turning with it; the same magnitude
        over a speed profile (not scaled with the speed squared). Default 0.
        :func:`simulate` refuses it on a race at rest (``m e omega^2`` is zero
        there), also on one whose profile reaches zero speed.
    slip : float
        Standard deviation of the random relative jitter of the cage speed
        (relative to the outer race); 0 switches slip off. Default 0.01 (1 %).
    slip_correlation_time : float
        Correlation time of the slip (an Ornstein-Uhlenbeck process) [s]; simulate
        needs at least one integrator step. Default 0.02.
    transfer_path : bool
        Whether the casing channels see the outer race through a structural
        resonance (True) or are the outer-race accelerations themselves.
    transfer_frequency : float
        Natural frequency of the casing transfer path [Hz]. Default 4000.
    transfer_damping : float
        Damping ratio of the transfer path. Default 0.05.
    snr_db : float or None
        Signal-to-noise ratio of additive white sensor noise on each casing
        channel [dB], from -300 to 300 dB (a power ratio of 1e-30 to 1e30);
        None for no noise.
    time_step : float or None
        Integrator step [s]; None chooses it with the rule of :func:`simulate`.
        It must divide the output sample period.
    steps_per_period : float
        Steps per period of the highest linearised natural frequency (step rule).
    steps_per_defect : float
        Minimum steps across the shortest defect passage (step rule).
    newton_tol : float
        Newton stops when the correction changes the acceleration of every
        degree of freedom by less than this [m/s^2].
    max_iter : int
        Newton iterations per step before a :class:`SimulationError`, from 2 to
        1e6.
    max_harmonic : int
        Highest harmonic of a fault line that ``fs`` must resolve: simulate
        refuses ``fs <= 2 max_harmonic f_fault``. From 1 to 1e6.
    cage_angle : float
        Angle of the first element from the x axis at t = 0 [rad]; reduced to
        ``(-2 pi, 2 pi)`` (``math.fmod``, exact within it).
    lubricant_viscosity : float or None
        Dynamic viscosity of the oil at the contact inlet [Pa s]; None for dry
        contacts (the Hertz law alone). Default 0.0275 (ISO VG 32 mineral oil at
        40 C), at most 1e3 (bearing oils run at 1e-3 to 1 Pa s). Sets the EHL film
        in series with Hertz (``_film.py``).
    pressure_viscosity : float
        Pressure-viscosity coefficient of the oil [1/Pa]. Default 2e-8, at most 1e-7
        (lubricants have 0.3e-8 to 4e-8); 0 gives a film of zero thickness, the
        Hertz law alone (as ``lubricant_viscosity=None``).
    contact_damping : float
        Hunt-Crossley coefficient alpha [s/m]: each element's force is
        ``Q (1 + alpha d(delta)/dt)``, so the damping vanishes with the load.
        Default 1.5; 0 switches it off. The simulation refuses, naming the bound,
        an alpha under which no static state exists or which makes the most
        loaded contact a dashpot (``c/k`` above 2.5e-3 s; ``docs/model.md``).
    waviness : float
        RMS of each raceway's random profile over wavelengths of 0.05-1 mm [m]
        (``_waviness.py``). Default 10e-9; 0 for smooth races; at most 1e-6.

    Examples
    --------
    >>> p = ModelParameters()
    >>> print(p.inner_race_mass, p.damping, p.slip, p.contact_damping)
    0.3 200.0 0.01 1.5
    >>> q = ModelParameters.paper()
    >>> print(q.transfer_path, q.lubricant_viscosity, q.waviness)
    False None 0.0
    """

    inner_race_mass: float = 0.3
    outer_race_mass: float = 0.3
    damping: float = 200.0
    contact_stiffness: float | None = None
    hertz_exponent: float | None = None
    outer_support_stiffness: float = 2.0e7
    outer_support_damping: float = 250.0
    load_angle: float = 0.0
    unbalance_inner: float = 0.0
    unbalance_outer: float = 0.0
    slip: float = 0.01
    slip_correlation_time: float = 0.02
    transfer_path: bool = True
    transfer_frequency: float = 4000.0
    transfer_damping: float = 0.05
    snr_db: float | None = None
    time_step: float | None = None
    steps_per_period: float = 25.0
    steps_per_defect: float = 10.0
    newton_tol: float = 1e-6
    max_iter: int = 30
    max_harmonic: int = 10
    cage_angle: float = 0.0
    lubricant_viscosity: float | None = 0.0275
    pressure_viscosity: float = 2.0e-8
    contact_damping: float = 1.5
    waviness: float = 10e-9

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):  # a new field without a check is a KeyError
            name = field.name
            value = getattr(self, name)
            if value is not None or name not in _OPTIONAL:
                object.__setattr__(self, name, _CHECKS[name](name, value))
        if self.hertz_exponent is not None and self.contact_stiffness is None:
            # the geometry's K is in N/m^n of the bearing's own exponent (10/9 or 3/2): with
            # another n it is a number of the wrong units (1.5 made a roller 41 um softer)
            raise InvalidParameterError(
                f"ModelParameters(hertz_exponent={self.hertz_exponent!r}) needs an explicit "
                "contact_stiffness [N/m^n]: with contact_stiffness=None the stiffness comes "
                "from the geometry for the bearing's own exponent (10/9 rollers, 3/2 balls); "
                "set both, or neither.")

    @classmethod
    def paper(cls, **changes: Any) -> Self:
        """Return the paper's model: no film, damping, waviness, slip, transfer path, noise.

        The contacts are dry and undamped (Hertz), the races smooth.
        """
        values: dict[str, Any] = {"slip": 0.0, "transfer_path": False, "snr_db": None,
                                  "lubricant_viscosity": None, "contact_damping": 0.0,
                                  "waviness": 0.0}
        values.update(changes)
        return cls(**values)

    def replace(self, **changes: Any) -> Self:
        """Return a copy with ``changes`` applied (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Return the parameters by name (JSON-safe; None where unset)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def units(cls) -> dict[str, str]:
        """Return the SI unit of every parameter by name, in the order of :meth:`to_dict`.

        ``'1'`` marks a dimensionless number (a ratio, a fraction, a count), ``'-'``
        the flag ``transfer_path``; ``n`` in ``'N/m^n'`` is the Hertz exponent.

        Examples
        --------
        >>> u = ModelParameters.units()
        >>> print(u["inner_race_mass"], u["damping"], u["contact_damping"])
        kg N s/m s/m
        """
        return {f.name: _UNITS[f.name] for f in dataclasses.fields(cls)}

    def stiffness_for(self, bearing: BearingGeometry) -> float:
        """Return the contact stiffness K used with ``bearing`` [N/m^n].

        Refuses a bearing with a non-zero contact angle (:func:`check_planar`); one
        that is no :class:`~cmtool.BearingGeometry` is a TypeError.
        """
        _check_bearing(bearing)
        check_planar(bearing)
        if self.contact_stiffness is not None:
            return self.contact_stiffness
        return contact_stiffness(bearing)

    def exponent_for(self, bearing: BearingGeometry) -> float:
        """Return the Hertz exponent n used with ``bearing`` (a TypeError if it is none)."""
        _check_bearing(bearing)
        return bearing.hertz_exponent if self.hertz_exponent is None else self.hertz_exponent
