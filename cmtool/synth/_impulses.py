"""A phenomenological bearing signal: impulse trains from the kinematics alone.

This generator is written from the literature, not from the dynamic model of
:mod:`cmtool.model`: each passage of a rolling element over a localized defect
is an *entry* event (the element drops, a soft de-stressing pulse) followed
``dt = B / v`` later by an *exit* event (it strikes the far edge, an impact)
(Sawalhi & Randall 2011); the passages repeat at the fault line with a random
slip of the cage (Antoni & Randall 2003, "pseudo-cyclostationary"); their
strength follows the load distribution of the element at the defect's angle
relative to the load (McFadden & Smith 1984). The structural resonances that
turn these force pulses into an acceleration belong to the measurement chain
(:class:`~cmtool.synth.MeasurementChain`).

A healthy bearing gives broadband roughness noise, smoothly modulated at the
rate elements pass the load zone (the varying compliance), with no impulses.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numpy.typing import NDArray

from .._validation import (
    check_finite_number,
    check_in_range,
    check_option,
    check_positive,
    check_rng,
    invalid,
    memory_shortfall,
)
from ..bearing import (
    BearingGeometry,
    FaultType,
    OperatingCondition,
    _check_bearing,
    fault_phases,
)
from ..exceptions import InvalidParameterError
from ..speed import SpeedProfile
from ._inputs import as_profile, check_covers, check_rate

__all__ = ["impulse_signal"]

logger = logging.getLogger(__name__)

# "none" is FaultType.NONE, the name every other API gives the healthy case; "healthy" is
# this function's own (kept: scripts and the robustness benchmark pass it)
_FAULTS = ("healthy", "none", "inner_race", "outer_race", "rolling_element")
_TAPS = 8  # windowed-sinc taps of the fractional-delay pulses
_GRID_RATE = 2000.0  # points per second of the kinematic grid
_BLOCK = 1 << 16  # grid points whose kinematics are computed at once
# Bytes held per grid point, output sample and passage at the peak (measured with
# tracemalloc, rounded up): the grid's phases, speeds and contact speed; the output, the
# entry pulses and their convolution; a passage's times, amplitudes and its 8 pulse taps.
_BYTES_PER_POINT, _BYTES_PER_SAMPLE, _BYTES_PER_PASSAGE = 72, 48, 480
# The relative standard deviation of the interval between passages: as the model's slip,
# at most 0.5 (the intervals are clipped at 0.05 of the mean, which beyond it would no
# longer be a rare tail but a good part of the draws)
_MAX_SLIP = 0.5


def _check_rolling(profile: SpeedProfile, duration: float) -> None:
    """Refuse race speeds under which the elements do not roll one way over a defect.

    Every fault line is proportional to the relative speed of the races, and the
    passages are the crossings of a fault line's phase: where the relative speed
    changes sign the phase turns back, and at zero it stands still (no passage
    at all). As :func:`cmtool.model.simulate`, each race alone may pass through
    zero; unlike it, the relative speed may touch zero (a run-up from rest).
    """
    inside = profile.times[(profile.times > 0.0) & (profile.times < duration)]
    # piecewise linear: zero at the ends and the knots between is zero throughout
    inner, outer = profile.speed_at(np.concatenate([[0.0, duration], inside]))
    if not np.any(inner - outer):
        both = (f"both turn at {inner[0]:.6g} Hz" if np.all(inner == inner[0])
                else f"over 0-{duration:.6g} s")
        raise InvalidParameterError(
            f"The relative speed of the races is zero ({both}); impulse_signal needs the "
            "elements rolling for a defect to be struck (give the races different speeds).")
    at = profile.sign_changes("relative", 0.0, duration)
    if at.size:
        raise InvalidParameterError(
            f"The relative speed of the races reaches zero and changes sign at t = "
            f"{at[0]:.6g} s; impulse_signal needs the elements rolling one way over the "
            "defect (either race alone may pass through zero; a healthy bearing may reverse).")


def _kinematics(bearing: BearingGeometry, profile: SpeedProfile, grid: NDArray[np.float64],
                lines: tuple[str, ...], rates: tuple[str, ...] = ()
                ) -> tuple[dict[str, NDArray[np.float64]], dict[str, NDArray[np.float64]],
                           NDArray[np.float64]]:
    """Phases of ``lines``, frequencies of ``rates`` and race phases on ``grid``, by blocks.

    :func:`cmtool.bearing.fault_phases` computes every line (two arrays of the
    grid's size each, about 20 in all); each value depends on its time alone,
    so blocks of the grid give the same values while only the lines asked for
    are held whole.
    """
    phases = {name: np.empty(grid.size) for name in lines}
    freqs = {name: np.empty(grid.size) for name in rates}
    race = np.empty((2, grid.size))
    for start in range(0, grid.size, _BLOCK):
        part = slice(start, start + _BLOCK)
        ph = fault_phases(bearing, profile, grid[part], lines=sorted({*lines, *rates}))
        for name in lines:
            phases[name][part] = ph.phases[name]
        for name in rates:
            freqs[name][part] = ph.frequencies[name]
        race[:, part] = profile.phase_at(grid[part])
    return phases, freqs, race


def _check_size(bearing: BearingGeometry, profile: SpeedProfile, fault: str, n: int,
                grid_size: int, duration: float, slip: float) -> None:
    """Refuse, before any allocation, a signal whose work cannot be held in memory."""
    passages = 0.0
    if fault != "healthy":  # the phase's magnitude grows monotonically (_check_rolling)
        line = {FaultType.OUTER_RACE: "bpfo", FaultType.INNER_RACE: "bpfi"}.get(fault, "two_bsf")
        span = abs(float(fault_phases(bearing, profile, [0.0, duration],
                                      lines=[line]).phases[line][-1]))
        passages = span * (1 + 4 * slip) + 2
    need = (_BYTES_PER_POINT * float(grid_size) + _BYTES_PER_SAMPLE * float(n)
            + _BYTES_PER_PASSAGE * passages)
    short = memory_shortfall(need)
    if short is not None:
        raise InvalidParameterError(
            # counts to 15 digits: duration = 1e300 s printed a 301-digit number of samples
            f"impulse_signal cannot hold this signal's work: {short} ({n:.15g} samples, a "
            f"kinematic grid of {grid_size:.15g} points over duration = {duration:.6g} s"
            + (f", {passages:.3g} passages of the {fault} defect" if passages else "")
            + "); give a shorter duration" + (" or lower race speeds" if passages else "")
            + ".")


def _check_width(bearing: BearingGeometry, width: float) -> float:
    """Refuse a defect at least as wide as the element or the element pitch."""
    width = check_positive("width", width)
    limit = bearing.max_defect_width  # each passage is one element's entry and exit
    if width >= limit:
        raise invalid("width", f"defect widths below {limit:.4g} m on this bearing (the "
                      "rolling-element diameter and the element pitch on the inner raceway)",
                      width)
    return width


def _load_factor(angle: NDArray[np.float64], extent: float, exponent: float) -> NDArray[np.float64]:
    """Stribeck load distribution at angle [rad] from the load's direction, peak 1."""
    c = 1.0 - (1.0 - np.cos(angle)) / (2.0 * extent)
    return np.where(c > 0, np.maximum(c, 0.0) ** exponent, 0.0)


def _event_times(phase: NDArray[np.float64], t: NDArray[np.float64], jitter: float,
                 rng: np.random.Generator) -> NDArray[np.float64]:
    """Passage times: the phase [cycles] advances by ``1 + e_k`` between passages.

    ``abs(phase - phase[0])`` must not decrease: :func:`_check_rolling` refuses a
    relative speed that changes sign.

    ``e_k`` are independent with standard deviation ``jitter`` (a renewal process:
    the passages drift, so lines broaden with the harmonic number, as real slip does).
    """
    ph = np.abs(phase - phase[0])
    span = ph[-1]
    n = int(span * (1 + 4 * jitter)) + 2
    steps = 1.0 + jitter * rng.standard_normal(n)
    marks = rng.uniform(0, 1) + np.concatenate([[0.0], np.cumsum(np.maximum(steps, 0.05))])
    marks = marks[marks <= span]
    return np.interp(marks, ph, t)


def _deposit(out: NDArray[np.float64], times: NDArray[np.float64], amps: NDArray[np.float64],
             fs: float) -> None:
    """Add band-limited unit pulses at fractional sample times (windowed sinc)."""
    pos = times * fs
    n0 = np.floor(pos).astype(np.int64)
    offs = np.arange(-_TAPS // 2 + 1, _TAPS // 2 + 1)
    idx = n0[:, None] + offs[None, :]
    d = idx - pos[:, None]
    w = np.sinc(d) * (0.5 + 0.5 * np.cos(np.pi * d / (_TAPS / 2 + 1)))
    ok = (idx >= 0) & (idx < out.size)
    np.add.at(out, idx[ok], (amps[:, None] * w)[ok])


def impulse_signal(bearing: BearingGeometry, speed: OperatingCondition | SpeedProfile,
                   fault: str = "outer_race", *, fs: float, duration: float,
                   width: float = 0.5e-3, slip: float = 0.01, load_extent: float = 0.4,
                   entry_ratio: float = 0.4, amplitude_jitter: float = 0.1,
                   defect_angle: float = 0.0, compliance_depth: float = 0.2,
                   rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
    """Return a force-like bearing signal from the kinematics: impulses or roughness.

    Parameters
    ----------
    bearing : BearingGeometry
    speed : OperatingCondition or SpeedProfile
        Signed race speeds (constant or varying); the radial load is fixed in space.
        A profile must cover ``[0, duration]``, as for :func:`cmtool.model.simulate`.
        With a defect, the relative speed of the races must keep one sign over
        ``[0, duration]`` and not be zero throughout (it may touch zero, and
        either race alone may pass through it); a healthy bearing takes any.
    fault : {'healthy', 'none', 'inner_race', 'outer_race', 'rolling_element'}
        ``'none'`` (the name of :class:`~cmtool.bearing.FaultType` and of the other
        APIs) and ``'healthy'`` are the same: no defect.
    fs : float
        Sample rate [Hz], at most 1 GHz (as every sample rate of cmtool).
    duration : float
        Length [s]; at least one sample (``round(duration * fs) >= 1``).
    width : float
        Defect width B along the rolling direction [m], narrower than the rolling
        element and than the element pitch on the inner raceway
        (``pi (D - d) / Z``), as in the dynamic model.
    slip : float
        Relative standard deviation of the interval between passages, from 0
        (strictly periodic passages) to 0.5, as the model's slip.
    load_extent : float
        Stribeck load-zone parameter epsilon, > 0: the loaded arc spans
        ``+-arccos(1 - 2 epsilon)`` around the load (0.5: half the bearing
        loaded; 1 or more: all of it).
    entry_ratio : float
        Amplitude of the entry event relative to the exit impact, from 0 (no
        entry event) to 1 (the soft de-stressing is no stronger than the impact).
    amplitude_jitter : float
        Relative standard deviation of the passage-to-passage amplitude, from 0
        to 1 (a log-normal factor ``exp(amplitude_jitter N)``: at 1 the
        amplitudes already spread over a factor e either way).
    defect_angle : float
        Angle of an outer-race defect from the load direction [rad].
    compliance_depth : float
        Depth of the healthy roughness modulation at the load-zone rate, from 0
        (none) to 1 (the envelope just reaches zero).
    rng : Generator, int or None

    Returns
    -------
    ndarray, shape (round(duration * fs),)
        The signal, normalised to unit RMS (the chain sets the level).

    Raises
    ------
    TypeError
        If ``bearing`` is not a :class:`~cmtool.BearingGeometry` or ``speed`` neither
        an OperatingCondition nor a SpeedProfile.
    InvalidParameterError
        If a parameter is out of its range, a speed profile does not cover
        ``[0, duration]``, or, with a defect, the relative
        speed of the races changes sign within ``(0, duration)`` (the elements
        would roll back over the defect, which this generator does not model)
        or is zero throughout (no element passes the defect), or if the work
        cannot be held in memory (see Notes).

    Notes
    -----
    Passages are at the crossings of the fault line's phase (from
    :func:`cmtool.bearing.fault_phases`, so any two race speeds, constant or
    not) with a renewal jitter: the phase advances by ``1 + e_k`` between
    passages, ``e_k`` independent of standard deviation ``slip``. The time over
    the defect is ``dt = B / v``, ``v`` the speed of the contact relative to
    the defective surface: ``2 pi r |f_race - f_c|`` for a race of raceway
    radius ``r``, ``pi d BSF`` for a defect on an element. The exponent of the
    Stribeck load distribution is the bearing's Hertz exponent.

    The kinematics are computed on a grid of 2000 points per second whatever
    ``fs``, and every passage is drawn: the memory grows with ``duration`` and
    with the number of passages (the race speeds times ``duration``), about
    72 bytes per grid point, 48 per output sample and 480 per passage. A call
    whose estimate exceeds half the machine's physical memory (the bound of
    every memory check of cmtool) is refused before any work.

    A defect that no element strikes under load gives a signal of zeros, with a
    warning logged (``cmtool.synth._impulses``): an outer-race defect outside the
    load zone (``defect_angle`` beyond ``+-arccos(1 - 2 load_extent)``) on a
    stationary outer race, or a ``duration`` shorter than the first passage.

    References
    ----------
    P.D. McFadden, J.D. Smith, "Model for the vibration produced by a single
    point defect in a rolling element bearing", J. Sound Vib. 96 (1984) 69-82.
    J. Antoni, R.B. Randall, "A stochastic model for simulation and diagnostics
    of rolling element bearings with localized faults", J. Vib. Acoust. 125
    (2003) 282-289. N. Sawalhi, R.B. Randall, "Vibration response of spalled
    rolling element bearings: observations, simulations and signal processing
    techniques to track the spall size", Mech. Syst. Signal Process. 25 (2011)
    846-870.

    Examples
    --------
    >>> from cmtool import OperatingCondition, example_bearing
    >>> x = impulse_signal(example_bearing(), OperatingCondition.from_rpm(1000, -625),
    ...                    "inner_race", fs=20_000.0, duration=0.5, rng=1)
    >>> print(x.shape, f"{float((x ** 2).mean()):.2f}")
    (10000,) 1.00
    """
    _check_bearing(bearing)  # a designation failed with an AttributeError
    fs = check_rate(fs)  # 1e300 Hz let a 1e-299 s signal divide by zero on its grid
    duration = check_positive("duration", duration)
    check_option("fault", fault, _FAULTS)
    fault = "healthy" if fault == "none" else str(fault)
    width = _check_width(bearing, width)
    slip = check_in_range("slip", slip, f"numbers from 0 to {_MAX_SLIP:g}",
                          lambda v: 0.0 <= v <= _MAX_SLIP)
    check_finite_number("defect_angle", defect_angle)
    # 0 divided by zero in the load factor (silent zeros), NaN gave an all-NaN signal, a
    # jitter of 1e3 overflowed in exp
    load_extent = check_positive("load_extent", load_extent)
    entry_ratio, amplitude_jitter, compliance_depth = (
        check_in_range(name, value, "numbers from 0 to 1", lambda v: 0.0 <= v <= 1.0)
        for name, value in (("entry_ratio", entry_ratio), ("amplitude_jitter", amplitude_jitter),
                            ("compliance_depth", compliance_depth)))
    if not math.isfinite(duration * fs):  # round(inf) raised an OverflowError
        raise invalid("duration", f"durations with a finite number of samples at fs = {fs:g} Hz",
                      duration)
    n = int(round(duration * fs))
    if n < 1:  # an empty signal, normalised by the mean of nothing
        raise invalid("duration", f"durations of at least one sample at fs = {fs:g} Hz "
                      "(round(duration * fs) >= 1)", duration)
    gen = check_rng(rng)
    profile = as_profile(speed)
    check_covers(profile, duration)  # its last speed was held beyond its last knot
    if fault != "healthy":  # the roughness noise is right at any speeds (a cosine of a phase)
        _check_rolling(profile, duration)
    grid_size = max(int(duration * _GRID_RATE), 16)
    _check_size(bearing, profile, fault, n, grid_size, duration, slip)
    grid = np.linspace(0.0, duration, grid_size)  # kinematics, cheaply
    if fault == "healthy":
        # roughness noise, smoothly modulated as elements pass the load direction
        load_zone = _kinematics(bearing, profile, grid, ("load_zone",))[0]["load_zone"]
        mod = 1.0 + compliance_depth * np.cos(
            2 * np.pi * np.interp(np.arange(n) / fs, grid, load_zone))
        out = gen.standard_normal(n) * mod
        return out / np.sqrt(np.mean(out ** 2))
    line = {FaultType.OUTER_RACE: "bpfo", FaultType.INNER_RACE: "bpfi"}.get(fault, "two_bsf")
    phases, freqs, race = _kinematics(bearing, profile, grid, ("ftf", line),
                                      ("bsf",) if line == "two_bsf" else ())
    cage, passage = phases["ftf"], phases[line]
    if fault == FaultType.OUTER_RACE:
        v = np.pi * (bearing.pitch_diameter + bearing.element_diameter) * np.abs(
            np.gradient(cage - race[1], grid))
    elif fault == FaultType.INNER_RACE:
        v = np.pi * (bearing.pitch_diameter - bearing.element_diameter) * np.abs(
            np.gradient(race[0] - cage, grid))
    else:
        # the defect on one element meets the outer and the inner race once per spin each
        v = np.pi * bearing.element_diameter * np.abs(freqs["bsf"])
    t_exit = _event_times(passage, grid, slip, gen)
    t_exit = t_exit[(t_exit > 0) & (t_exit < duration)]
    out = np.zeros(n)
    if t_exit.size == 0:
        logger.warning("impulse_signal: no element passes the %s defect within duration = %.6g s; "
                       "the signal is all zeros (make it longer)", fault, duration)
        return out
    dt = width / np.maximum(np.interp(t_exit, grid, v), 1e-9)
    # load on the contact: the defect's (or the element's) angle from the load direction
    if fault == FaultType.OUTER_RACE:
        angle = 2 * np.pi * np.interp(t_exit, grid, race[1]) + defect_angle
    elif fault == FaultType.INNER_RACE:
        angle = 2 * np.pi * np.interp(t_exit, grid, race[0]) + gen.uniform(0, 2 * np.pi)
    else:
        angle = 2 * np.pi * np.interp(t_exit, grid, cage) + gen.uniform(0, 2 * np.pi)
    amp = _load_factor(angle, load_extent, bearing.hertz_exponent)
    if fault == FaultType.ROLLING_ELEMENT:
        # the inner-race contact reaches the casing through one more interface
        amp = amp * np.where(np.arange(t_exit.size) % 2 == 0, 1.0, gen.uniform(0.3, 0.7))
    amp = amp * np.exp(amplitude_jitter * gen.standard_normal(t_exit.size))
    _deposit(out, t_exit, amp, fs)
    # entry: a soft pulse (raised cosine of a quarter of the time over the defect, <= 0.2 ms)
    entry = np.zeros(n)
    t_entry = t_exit - dt
    keep = t_entry > 0
    _deposit(entry, t_entry[keep], entry_ratio * amp[keep], fs)
    w = max(2, int(min(float(np.median(dt)) / 4, 2e-4) * fs))
    kernel = np.hanning(w + 2)[1:-1]
    if n >= w:
        out += np.convolve(entry, kernel / kernel.sum(), mode="same")
    else:  # 'same' is as long as the longer input: the centre n samples of the full one
        full = np.convolve(entry, kernel / kernel.sum(), mode="full")
        out += full[(w - 1) // 2:(w - 1) // 2 + n]
    rms = np.sqrt(np.mean(out ** 2))
    if rms == 0:  # every passage is unloaded: valid physics, but say so, not silent zeros
        _warn_unloaded(fault, profile, duration, defect_angle, load_extent)
    return out / rms if rms > 0 else out


def _warn_unloaded(fault: str, profile: SpeedProfile, duration: float, defect_angle: float,
                   load_extent: float) -> None:
    """Log why a defect gave no impulse: each of its passages was outside the load zone."""
    arc = math.acos(1.0 - 2.0 * load_extent) if load_extent < 1.0 else math.pi
    zone = f"the load zone (+-{arc:.3g} rad around the load for load_extent = {load_extent:g})"
    _, outer = profile.speed_at(np.array([0.0, duration]))
    if fault == FaultType.OUTER_RACE and not np.any(outer) and profile.is_constant:
        why = (f"the outer-race defect at defect_angle = {defect_angle:g} rad lies outside "
               f"{zone} and the outer race does not turn")
    else:
        why = f"every passage of the {fault} defect falls outside {zone}"
    logger.warning("impulse_signal: %s, so no element strikes it under load; the signal is "
                   "all zeros", why)
