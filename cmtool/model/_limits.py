"""The inputs of a simulation, checked before anything heavy is imported or computed.

Only numpy and the core are needed here, so that the command line refuses bad
arguments at once, before numba and scipy load.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import check_fs, check_positive, fs_too_high, invalid, memory_shortfall
from ..bearing import (
    BearingGeometry,
    FaultType,
    OperatingCondition,
    fault_frequencies,
    fault_line_coefficients,
)
from ..exceptions import InvalidParameterError
from ..recording import MAX_DURATION, MAX_DURATION_YEARS
from ..speed import SpeedProfile
from ._defects import LocalizedDefect, as_defects
from ._parameters import ModelParameters

__all__ = ["MAX_NDM", "MAX_PROFILE_TIME", "MAX_SAMPLES", "MAX_STIFF_LOAD", "MAX_SUPPORT_SAG",
           "MIN_ELEMENT_PASSES", "STIFF_COMPRESSION", "check_compression", "check_inputs",
           "check_profile_span", "check_race_speeds", "check_radial_load", "check_result_memory",
           "check_support", "check_types",
           "check_rolling", "check_speed", "minimum_sample_rate", "peak_lines",
           "result_bytes"]

_LINE = {FaultType.INNER_RACE: "bpfi", FaultType.OUTER_RACE: "bpfo",
         FaultType.ROLLING_ELEMENT: "two_bsf"}

#: Most output samples per channel of one simulation: 2**48 (time values and step
#: counts stay exact in float64; at 50 kHz that is 178 years).
MAX_SAMPLES = 1 << 48

#: Highest race speed the model holds, as the speed factor n d_m [rpm mm] (speed times
#: pitch diameter) of each race and of the races relative to each other: the fastest
#: rolling bearings in service (jet-engine main shafts, spindles) run at about 3e6; far
#: beyond, the EHL film, Hertz and rigid-ring laws mean nothing (at 1e9 rpm the static
#: solution no longer exists).
MAX_NDM = 1e7

#: Latest (and earliest) knot time of a speed profile [s]: the longest recording
#: (:data:`cmtool.recording.MAX_DURATION`, about 317 years), beyond any simulation
#: (MAX_SAMPLES at 1 MHz is 9 years) and small enough that phases stay finite.
MAX_PROFILE_TIME = MAX_DURATION

#: Fewest elements that must roll over a point of the outer raceway during one simulation
#: (BPFO x duration; the inner raceway and the elements' own spin see more): see
#: :func:`check_rolling`.
MIN_ELEMENT_PASSES = 1.0

# float64 rows per output sample that simulate() holds at once: the kernel's 14 output
# rows (q, v, a of both races, casing), the noisy casing copy (2) and the time axis
_RESULT_ROWS = 14 + 2 + 1


def minimum_sample_rate(bearing: BearingGeometry, condition: OperatingCondition,
                        defect: LocalizedDefect | Sequence[LocalizedDefect] | None = None, *,
                        params: ModelParameters | None = None,
                        speed: SpeedProfile | None = None,
                        duration: float | None = None) -> float:
    """Return the output rate [Hz] that :func:`simulate` needs to exceed.

    The output must resolve ``params.max_harmonic`` harmonics of the highest
    fault line of the given defects: ``fs > 2 * max_harmonic * max(line)``.
    A healthy bearing sets no bound (0). With a time-varying ``speed`` the line
    is its highest over ``[0, duration]`` (default: to the profile's last knot)
    and the condition's speeds are not used.

    Parameters
    ----------
    bearing : BearingGeometry
    condition : OperatingCondition
        Its race speeds set the lines unless ``speed`` is given.
    defect : LocalizedDefect, sequence of them, or None, optional
        None: a healthy bearing (0 Hz).
    params : ModelParameters or None, optional
        Its ``max_harmonic`` counts; None: the defaults.
    speed : SpeedProfile or None, optional
        A time-varying speed, which replaces the condition's.
    duration : float or None, optional
        Positive span [s] of ``speed`` to look at; None: to its last knot.

    Returns
    -------
    float
        The rate [Hz] that the output rate must exceed.

    Raises
    ------
    TypeError
        If ``bearing``, ``condition``, ``params`` or ``speed`` is not of its type.
    InvalidParameterError
        For a ``duration`` that is not positive and finite, or that ``speed`` does
        not cover (as :func:`simulate` refuses it).

    Examples
    --------
    >>> from cmtool import FaultType, OperatingCondition, example_bearing
    >>> c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    >>> d = LocalizedDefect(location=FaultType.INNER_RACE, width=0.5e-3)
    >>> print(f"{minimum_sample_rate(example_bearing(), c, d):.1f}")
    4134.1
    """
    params = check_types(bearing, condition, params)
    if speed is not None and not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile or None, got {type(speed).__name__}")
    if duration is not None:
        duration = check_positive("duration", duration)
    if speed is None:
        ff = fault_frequencies(bearing, condition)
        lines = [ff.of(d.location) for d in as_defects(defect, bearing)]
    else:
        if duration is not None and not speed.covers(0.0, duration):
            # its last speed was held beyond its last knot, which simulate refuses
            raise InvalidParameterError(
                f"The speed profile spans {speed.start:.6g}-{speed.stop:.6g} s but the "
                f"duration 0-{duration:.6g} s; it must cover it.")
        peak = peak_lines(bearing, speed, max(speed.stop, 0.0) if duration is None
                          else duration)
        lines = [peak[_LINE[d.location]] for d in as_defects(defect, bearing)]
    return 2.0 * params.max_harmonic * max(lines) if lines else 0.0


def _span_times(speed: SpeedProfile, duration: float) -> NDArray[np.float64]:
    """``0``, ``duration`` and the knots between: where a linear speed has its extremes."""
    knots = speed.times[(speed.times > 0.0) & (speed.times < duration)]
    return np.concatenate([[0.0, duration], knots])


def peak_lines(bearing: BearingGeometry, speed: SpeedProfile, duration: float
               ) -> dict[str, float]:
    """Highest ``|line|`` [Hz] of each kinematic line over ``[0, duration]``.

    Every line is linear in the race speeds (:func:`fault_line_coefficients`),
    so its extremes lie at the profile's knots or at the ends.
    """
    f = speed.speed_at(_span_times(speed, duration))
    return {name: float(np.max(np.abs(a * f[0] + b * f[1])))
            for name, (a, b) in fault_line_coefficients(bearing).items()}


def check_race_speeds(bearing: BearingGeometry, inner_hz: Any, outer_hz: Any,
                      times: Any = None) -> None:
    """Refuse race speeds [Hz] beyond :data:`MAX_NDM` for ``bearing``.

    Each race's speed and their difference (the rolling) count; with ``times``
    (the knots of a profile) the message names the knot.
    """
    fi = np.atleast_1d(np.asarray(inner_hz, dtype=float))
    fo = np.atleast_1d(np.asarray(outer_hz, dtype=float))
    with np.errstate(over="ignore"):  # 1e308 - (-1e308) is inf: refused all the same
        speeds = np.maximum(np.maximum(np.abs(fi), np.abs(fo)), np.abs(fi - fo))
    k = int(np.argmax(speeds))
    top = float(speeds[k])
    dm_mm = bearing.pitch_diameter * 1e3
    limit = MAX_NDM / dm_mm / 60.0
    if top > limit:
        where = "" if times is None else f" at the knot t = {float(times[k]):.6g} s"
        raise InvalidParameterError(
            f"The race speeds reach {top:.4g} Hz{where} (either race, or one relative to the "
            f"other); the model holds up to {limit:.4g} Hz ({limit * 60.0:.0f} rpm) on this "
            "bearing: a speed factor "
            f"n d_m of {MAX_NDM:.0e} rpm mm at its {dm_mm:.4g} mm pitch diameter, about 3 times "
            "the fastest bearings in service.")


def check_profile_span(speed: SpeedProfile) -> None:
    """Refuse a profile with knots beyond +-:data:`MAX_PROFILE_TIME` seconds."""
    late = float(np.max(np.abs(speed.times)))
    if late > MAX_PROFILE_TIME:
        raise InvalidParameterError(
            f"The speed profile has a knot at {late:.3g} s from its start; the model takes "
            f"knots within {MAX_PROFILE_TIME:.0e} s (about {MAX_DURATION_YEARS:.0f} years).")


def check_speed(speed: Any, duration: float, bearing: BearingGeometry | None = None,
                defective: bool = False) -> SpeedProfile:
    """Check a speed profile for a simulation of ``duration`` seconds; return it.

    It must cover ``[0, duration]`` and keep the races rolling over each other:
    the relative speed may not reach zero (the film law, the step rule and the
    pure-rolling kinematics need it; each race may pass through zero). Its knots
    must lie within :data:`MAX_PROFILE_TIME` and, with ``bearing``, its speeds
    within :data:`MAX_NDM`. With ``bearing`` and ``defective`` (a defect is
    simulated) at least :data:`MIN_ELEMENT_PASSES` elements must also roll over a
    point of the outer raceway in ``duration`` (as :func:`check_rolling`).
    """
    if not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile or None, got {type(speed).__name__}")
    check_profile_span(speed)
    if bearing is not None:
        check_race_speeds(bearing, speed.inner_race_hz, speed.outer_race_hz, speed.times)
    if not speed.covers(0.0, duration):
        raise InvalidParameterError(
            f"The speed profile spans {speed.start:.6g}-{speed.stop:.6g} s but the simulation "
            f"0-{duration:.6g} s; it must cover it.")
    times = _span_times(speed, duration)
    f = speed.speed_at(times)
    rel = f[0] - f[1]
    if np.any(rel == 0.0) or np.any(np.sign(rel) != np.sign(rel[0])):
        at = [t for t in speed.sign_changes("relative") if 0.0 <= t <= duration]
        when = at[0] if at else float(times[np.flatnonzero(rel == 0.0)[0]])
        raise InvalidParameterError(
            f"The relative speed of the races reaches zero at t = {when:.6g} s; the model "
            "needs the elements rolling (either race alone may pass through zero).")
    if bearing is not None and defective:
        a, b = fault_line_coefficients(bearing)["bpfo"]
        phase = speed.phase_at(np.array([0.0, duration]))
        passes = abs(a * (phase[0, 1] - phase[0, 0]) + b * (phase[1, 1] - phase[1, 0]))
        _check_passes(bearing, passes, duration, "mean ")
    return speed


def _check_passes(bearing: BearingGeometry, passes: float, duration: float,
                  mean: str = "") -> None:
    """Refuse a defect run in which fewer than :data:`MIN_ELEMENT_PASSES` elements roll by.

    ``passes`` counts the elements that pass one point of the outer raceway over
    ``duration`` (BPFO times the duration: the fewest of any raceway point). Only
    for a simulation with a defect: a healthy run is valid at any relative speed
    but zero (a short run or a slow machine shows part of a compliance period).
    """
    # Below one pass the races turn almost together: a defect may never be struck (its
    # label and fault frequency in the truth then describe nothing in the signal).
    # Nothing numerical fails (the run takes its usual time), so only this physical
    # bound tells such a request apart.
    if passes < MIN_ELEMENT_PASSES:
        per_hz = abs(fault_line_coefficients(bearing)["bpfo"][0])  # BPFO per Hz of rel. speed
        need_rpm = 60.0 * MIN_ELEMENT_PASSES / (per_hz * duration)
        raise InvalidParameterError(
            f"The races turn too nearly together: over the {duration:.6g} s simulated the "
            f"elements pass a point of the outer raceway {passes:.3g} times (BPFO x "
            f"duration); the model needs at least {MIN_ELEMENT_PASSES:g}, so that a defect "
            f"is struck: a {mean}relative speed of the races of at least {need_rpm:.4g} rpm "
            "on this bearing, or a longer duration.")


def check_rolling(condition: OperatingCondition, bearing: BearingGeometry | None = None,
                  duration: float | None = None, defective: bool = False) -> None:
    """Refuse constant race speeds without relative speed, as :func:`check_speed` does ramps.

    With the races turning together (or both at rest) the elements do not roll:
    no defect is ever passed, so a faulty bearing's signal would carry a fault
    label and a fault frequency of 0 Hz; the film law and the step rule need
    the rolling too. With ``bearing``, ``duration`` and ``defective`` (a defect
    is simulated) a relative speed so small that fewer than
    :data:`MIN_ELEMENT_PASSES` elements roll over a point of the outer raceway
    in ``duration`` seconds is refused as well: the defect would never be struck.
    A healthy run is valid at any relative speed but zero.
    """
    if condition.inner_race_hz == condition.outer_race_hz:
        raise InvalidParameterError(
            f"The relative speed of the races is zero (both turn at "
            f"{condition.inner_race_hz:.6g} Hz); the model needs the elements rolling "
            "(give the races different speeds).")
    if bearing is not None and duration is not None and defective:
        _check_passes(bearing, fault_frequencies(bearing, condition).bpfo * duration, duration)


def _first_stop(speed: SpeedProfile, row: int, duration: float) -> float | None:
    """First time in ``[0, duration]`` at which race ``row`` of ``speed`` is at rest, or None."""
    times = np.sort(_span_times(speed, duration))  # a linear speed: zero at a knot or between
    v = speed.speed_at(times)[row]
    for k in range(times.size):
        if v[k] == 0.0:
            return float(times[k])
        if k + 1 < times.size and v[k] * v[k + 1] < 0.0:
            return float(times[k] - v[k] * (times[k + 1] - times[k]) / (v[k + 1] - v[k]))
    return None


def _check_unbalance(params: ModelParameters, condition: OperatingCondition,
                     speed: SpeedProfile | None, duration: float) -> None:
    """Refuse an unbalance on a race that is at rest (at some time, with a profile).

    An unbalance is a force that turns with its rotor, ``m e omega^2`` at the race's
    speed: none at rest. The model applies ``U cos(phi(t))`` with the given ``U``
    (over a profile too: it does not scale it with ``omega^2``), so on a race at rest
    it was a constant side force that moved the static state (100 N: 5 um).
    """
    for row, race in enumerate(("inner", "outer")):
        force = getattr(params, f"unbalance_{race}")
        if force == 0.0:
            continue
        if speed is None:
            at = 0.0 if getattr(condition, f"{race}_race_hz") == 0.0 else None
            where = f"the {race} race does not turn"
        else:
            at = _first_stop(speed, row, duration)
            where = f"the {race} race's speed reaches zero at t = {at:.6g} s of the profile" \
                if at is not None else ""
        if at is not None:
            raise InvalidParameterError(
                f"Invalid value for the 'unbalance_{race}' parameter: {force:g} N, but {where}; "
                "an unbalance is a force turning with its race at its speed (m e omega^2, "
                "none at rest), kept at its given magnitude by the model, which on a race at "
                "rest would be a constant side force: give 0 for that race.")


def _check_fs(fs: float, bearing: BearingGeometry, condition: OperatingCondition,
              defects: Sequence[LocalizedDefect], params: ModelParameters,
              speed: SpeedProfile | None = None, duration: float = 0.0) -> None:
    need = minimum_sample_rate(bearing, condition, defects, params=params, speed=speed,
                               duration=duration)
    if fs <= need:
        peak = " over the speed profile" if speed is not None else ""
        raise InvalidParameterError(
            f"Invalid value for the 'fs' parameter. Allowed values are sample rates above "
            f"2 x {params.max_harmonic} harmonics x {need / (2.0 * params.max_harmonic):.4g} Hz "
            f"(the highest fault line{peak}) = {need:.6g} Hz, but got {fs!r} instead (lower "
            "ModelParameters.max_harmonic to allow it)."
        )


def check_types(bearing: Any, condition: Any, params: Any) -> ModelParameters:
    """Refuse a bearing, condition or params of another type; return the params (None: defaults)."""
    if not isinstance(bearing, BearingGeometry):
        raise TypeError(f"bearing must be a BearingGeometry, got {type(bearing).__name__}")
    if not isinstance(condition, OperatingCondition):
        raise TypeError(
            f"condition must be an OperatingCondition, got {type(condition).__name__}")
    params = ModelParameters() if params is None else params
    if not isinstance(params, ModelParameters):
        raise TypeError(f"params must be ModelParameters or None, got {type(params).__name__}")
    return params


def check_radial_load(condition: OperatingCondition) -> None:
    """Refuse a condition without a positive radial load: the model needs one."""
    if condition.radial_load <= 0.0:
        raise InvalidParameterError(
            "Invalid value for the 'radial_load' parameter of the condition. Allowed values "
            f"are positive loads [N] (the model needs one to hold the inner race), but got "
            f"{condition.radial_load!r} instead."
        )


def _normalise(bearing: Any, condition: Any, duration: Any, fs: Any, params: Any
               ) -> tuple[float, float, ModelParameters]:
    params = check_types(bearing, condition, params)
    duration = check_positive("duration", duration)
    fs = check_fs(fs)
    too_high = fs_too_high(fs)  # 2e9 Hz ran, then its recording was refused
    if too_high is not None:
        raise InvalidParameterError(too_high)
    if duration * fs < 2.0:
        raise InvalidParameterError(
            f"Invalid value for the 'duration' parameter. Allowed values are durations of at "
            f"least two samples (2 / fs = {2.0 / fs:.3g} s), but got {duration!r} instead."
        )
    check_radial_load(condition)
    return duration, fs, params


#: Largest load [N] of one element compressed by :data:`STIFF_COMPRESSION` that the
#: contact stiffness may give: the NU 1004's carries 85 N there, a large slewing ring's
#: rollers some 1e3 N. Far stiffer (K = 1e300) the contact forces and stiffnesses
#: overflowed and the static load distribution failed after some 5 s with "did not
#: converge", naming no cause.
MAX_STIFF_LOAD = 1e9
STIFF_COMPRESSION = 1e-6  # m


def check_compression(bearing: BearingGeometry, condition: OperatingCondition,
                      params: ModelParameters, *, unbalance: bool = True) -> None:
    """Refuse a load under which one element would be compressed by over 10 % of its diameter.

    One element carrying the whole load (with ``unbalance``, the load and both
    unbalance forces) must stay within that: beyond it the contact laws (and the
    rigid rings) mean nothing. A contact stiffness under which one element would
    carry more than :data:`MAX_STIFF_LOAD` at :data:`STIFF_COMPRESSION` is refused
    too.
    """
    k, n = params.stiffness_for(bearing), params.exponent_for(bearing)
    with np.errstate(over="ignore"):  # inf: refused all the same
        stiff_load = k * STIFF_COMPRESSION ** n
    if not stiff_load <= MAX_STIFF_LOAD:
        raise InvalidParameterError(
            f"Invalid value for the 'contact_stiffness' parameter: {k:g} N/m^{n:.4g} would make "
            f"one element carry {stiff_load:.3g} N at a compression of "
            f"{STIFF_COMPRESSION * 1e6:g} um; the model takes stiffnesses up to "
            f"{MAX_STIFF_LOAD:.0e} N there (the NU 1004's roller carries 85 N): give K in "
            "N/m^n, or None for the geometry's.")
    loads = [("radial_load", condition.radial_load)]
    if unbalance:
        loads.append(("unbalance", condition.radial_load + params.unbalance_inner
                      + params.unbalance_outer))
    for name, force in loads:
        squeeze = (force / k) ** (1.0 / n)
        if not squeeze <= 0.1 * bearing.element_diameter:
            raise InvalidParameterError(
                f"Invalid value for the {name!r} parameter: {force:g} N (load and unbalance) "
                f"would compress one element by {squeeze * 1e3:.3g} mm, more than 10 % of "
                f"its diameter ({bearing.element_diameter * 1e3:.3g} mm); the model does "
                "not hold there.")


#: Largest static displacement of the outer race on its support, ``W / k_s`` [m]. The
#: kernels integrate absolute race positions, whose float64 rounding (about 2e-16 of them)
#: enters the accelerations times 4 / dt^2, while the contact deflections are micrometres:
#: on the NU 1004 under 300 N the casing RMS was the same to 4 digits from a sag of 0.3 mm
#: to 3 km, 16 % low at 300 km and exactly 0 at 3e5 km (k_s = 1e-6 N/m). A metre is far
#: beyond any support of a bearing and well within the sags that come out right.
MAX_SUPPORT_SAG = 1.0


def check_support(condition: OperatingCondition, params: ModelParameters, *,
                  unbalance: bool = True) -> None:
    """Refuse an outer-race support under which the load moves the race by over a metre.

    The bound is :data:`MAX_SUPPORT_SAG`. With ``unbalance`` the load and both
    unbalance forces count, as in :func:`check_compression`.
    """
    force = condition.radial_load
    if unbalance:
        force += params.unbalance_inner + params.unbalance_outer
    stiffness = params.outer_support_stiffness
    if not force / stiffness <= MAX_SUPPORT_SAG:
        raise invalid("outer_support_stiffness", f"stiffnesses of at least {force:g} N / "
                      f"{MAX_SUPPORT_SAG:g} m = {force / MAX_SUPPORT_SAG:.3g} N/m for this load "
                      "(softer, the load moves the outer race by more than that, and the "
                      "rounding of its position swamps the contact deflections)", stiffness)


def result_bytes(n_samples: float) -> float:
    """Bytes that :func:`simulate` holds for a result of ``n_samples`` samples per channel."""
    return _RESULT_ROWS * 8.0 * n_samples


def check_result_memory(duration: float, fs: float) -> None:
    """Refuse a :func:`simulate` whose result would not fit in memory, before allocating it.

    The bound is :func:`cmtool._validation.memory_shortfall`'s, on
    :func:`result_bytes`; :func:`simulate_stream` (and ``cmtool simulate``) hold
    one block at a time instead, whatever the duration.
    """
    shortfall = memory_shortfall(result_bytes(round(duration * fs)))
    if shortfall is not None:
        raise InvalidParameterError(
            f"Invalid value for the 'duration' parameter: {duration:g} s at {fs:g} Hz would "
            f"hold {_RESULT_ROWS} float64 rows per sample: {shortfall}; use simulate_stream "
            "(block by block, as cmtool simulate does), or shorten it or lower fs.")


def check_inputs(bearing: Any, condition: Any, defect: Any, *, duration: Any, fs: Any,
                 params: Any, speed: Any = None
                 ) -> tuple[float, float, ModelParameters, tuple[LocalizedDefect, ...]]:
    """Check the inputs of :func:`simulate`; return ``(duration, fs, params, defects)``.

    With ``speed`` (a time-varying profile) also :func:`check_speed`, and ``fs``
    against the highest fault line over the profile; without, :func:`check_race_speeds`
    and :func:`check_rolling`.

    Raises
    ------
    InvalidParameterError, TypeError
        As :func:`simulate` documents: bad types, durations, rates, loads (also
        loads that would compress one element by more than 10 % of its diameter),
        an unbalance on a race at rest (at any time of a speed profile),
        defects that do not fit the bearing, an ``fs`` below the fault lines'
        needs, or more than :data:`MAX_SAMPLES` samples.
    """
    duration, fs, params = _normalise(bearing, condition, duration, fs, params)
    check_compression(bearing, condition, params)
    check_support(condition, params)
    defects = as_defects(defect, bearing)
    if speed is not None:
        speed = check_speed(speed, duration, bearing, defective=bool(defects))
    else:
        check_race_speeds(bearing, condition.inner_race_hz, condition.outer_race_hz)
        check_rolling(condition, bearing, duration, defective=bool(defects))
    _check_unbalance(params, condition, speed, duration)
    _check_fs(fs, bearing, condition, defects, params, speed, duration)
    n_out = duration * fs  # inf past float64 (1e308 s): round() of it raised OverflowError
    if not n_out <= MAX_SAMPLES:
        raise InvalidParameterError(
            f"Invalid value for the 'duration' parameter: {duration:g} s at {fs:g} Hz is "
            f"{n_out:.3g} samples per channel, more than one simulation holds "
            f"({MAX_SAMPLES:.3g}); shorten it or lower fs.")
    return duration, fs, params, defects
