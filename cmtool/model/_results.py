"""The result of a simulation and its conversion to a :class:`~cmtool.Recording`."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._frozen import ReadOnlyArrays
from .._validation import check_option, invalid
from ..bearing import (
    BearingGeometry,
    FaultType,
    OperatingCondition,
    fault_frequencies,
    fault_line_coefficients,
)
from ..recording import Channel, Recording
from ..speed import SpeedProfile
from ._defects import LocalizedDefect
from ._parameters import ModelParameters
from ._static import StaticSolution

__all__ = ["DOF_NAMES", "SimulationResult", "casing_recording", "casing_rows", "fault_label",
           "simulation_truth"]

DOF_NAMES = ("inner_x", "inner_y", "outer_x", "outer_y")
_AXES = ("x", "y")


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class SimulationResult(ReadOnlyArrays):
    """Output of :func:`simulate`, at the output sample rate ``fs``.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times [s], ``k / fs``.
    displacement, velocity, acceleration : ndarray, shape (4, n)
        Of the degrees of freedom ``[inner x, inner y, outer x, outer y]``
        ([m], [m/s], [m/s^2]), anti-alias filtered, without sensor noise.
    casing_acceleration : ndarray, shape (2, n)
        What the casing accelerometers measure, x and y [m/s^2]: the outer race
        seen through the transfer path (or the outer race itself when
        ``params.transfer_path`` is False), plus sensor noise when
        ``params.snr_db`` is set.
    fs : float
        Output sample rate [Hz].
    time_step : float
        Integrator step [s].
    bearing, condition, params, defects
        The inputs.
    seed : int or None
        The integer seed when ``rng`` was one, else None.
    static : StaticSolution
        The equilibrium the simulation starts from.
    newton_iterations : float
        Mean Newton iterations per step.
    speed : SpeedProfile or None
        The time-varying race speeds simulated (None: ``condition``'s, constant);
        ``condition`` then holds their means over the simulation.
    """

    t: NDArray[np.float64]
    displacement: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    casing_acceleration: NDArray[np.float64]
    fs: float
    time_step: float
    bearing: BearingGeometry
    condition: OperatingCondition
    params: ModelParameters
    defects: tuple[LocalizedDefect, ...]
    seed: int | None
    static: StaticSolution
    newton_iterations: float
    speed: SpeedProfile | None = None

    def __post_init__(self) -> None:
        for name in ("t", "displacement", "velocity", "acceleration", "casing_acceleration"):
            getattr(self, name).setflags(write=False)

    @property
    def duration(self) -> float:
        """Simulated length [s]."""
        return self.t.size / self.fs

    def __repr__(self) -> str:
        # the generated repr printed every array (16 kB for 1000 samples), as Recording's
        # does not
        name = self.bearing.designation or "bearing"
        if self.speed is not None and not self.speed.is_constant:
            (imin, imax), (omin, omax) = self.speed.speed_range(0.0, self.duration)
            speeds = (f"inner {imin * 60:g}..{imax * 60:g} rpm, "
                      f"outer {omin * 60:g}..{omax * 60:g} rpm")
        else:
            speeds = (f"inner {self.condition.inner_race_rpm:g} rpm, "
                      f"outer {self.condition.outer_race_rpm:g} rpm")
        return (f"<SimulationResult {name}, {self.fault}, {self.t.size} samples, "
                f"fs {self.fs:g} Hz, {self.duration:.3g} s, {speeds}, "
                f"{self.condition.radial_load:g} N, dt {self.time_step * 1e6:.3g} us>")

    @property
    def fault(self) -> str:
        """Fault label: ``'none'``, a :class:`FaultType` value, or several joined by '+'."""
        return fault_label(self.defects)

    def truth(self) -> dict[str, Any]:
        """Return the ground truth of this simulation (JSON-safe scalars).

        It holds what is needed to regenerate the signal with :func:`simulate`:
        ``defects`` and ``model_parameters`` (JSON text), ``seed``, ``duration_s``
        and ``fs`` (the bearing, condition and speed profile travel with the
        recording). With a speed profile also the true phases (see
        :func:`simulation_truth`).
        """
        return simulation_truth(self.bearing, self.condition, self.params, self.defects,
                                seed=self.seed, n_samples=self.t.size, fs=self.fs,
                                time_step=self.time_step, speed=self.speed)

    def to_dict(self, *, include_signals: bool = False) -> dict[str, Any]:
        """Return the result as JSON-safe values (SI units, the inputs as their ``to_dict``).

        Parameters
        ----------
        include_signals : bool, optional
            Also the sample times ``t_s`` and the signals ``displacement``,
            ``velocity``, ``acceleration`` and ``casing_acceleration`` (nested
            lists, one per row); by default only their size.
        """
        out: dict[str, Any] = {
            "fault": self.fault,
            "n_samples": int(self.t.size),
            "fs": float(self.fs),
            "duration_s": self.duration,
            "time_step_s": float(self.time_step),
            "seed": self.seed,
            "newton_iterations": float(self.newton_iterations),
            "bearing": self.bearing.to_dict(),
            "condition": self.condition.to_dict(),
            "speed": None if self.speed is None else self.speed.to_dict(),
            "params": self.params.to_dict(),
            "defects": [d.to_dict() for d in self.defects],
            "static": self.static.to_dict(),
        }
        if include_signals:
            out["t_s"] = self.t.tolist()
            for name in ("displacement", "velocity", "acceleration", "casing_acceleration"):
                out[name] = getattr(self, name).tolist()
        return out

    def to_recording(self, *, channels: tuple[str, ...] = ("x", "y")) -> Recording:
        """Return the casing accelerations as a v1 :class:`~cmtool.Recording`.

        Parameters
        ----------
        channels : tuple of {'x', 'y'}, optional
            Which casing directions to include, as channels ``casing_x`` and
            ``casing_y`` [m/s^2].

        Returns
        -------
        Recording
            With ``bearing``, ``condition``, ``speed`` and ``truth`` (see
            :meth:`truth`) set.
        """
        rows = casing_rows(channels)
        return casing_recording(self.casing_acceleration[rows], self.fs, self.bearing,
                                self.condition, self.params, rows, self.truth(),
                                speed=self.speed)


#: Most times at which the truth of a time-varying simulation gives the phases (HDF5
#: attributes stay small): the profile's knots, or this many evenly spaced times.
MAX_PHASE_TIMES = 513


def simulation_truth(bearing: BearingGeometry, condition: OperatingCondition,
                     params: ModelParameters, defects: tuple[LocalizedDefect, ...], *,
                     seed: int | None, n_samples: int, fs: float, time_step: float,
                     speed: SpeedProfile | None = None) -> dict[str, Any]:
    """Return the ground truth of a simulation (see :meth:`SimulationResult.truth`).

    With a speed profile, ``condition`` holds its means (and ``fault_frequency_hz``
    is the mean line; ``modulation_frequency_hz`` is the mean of the modulating
    rate's magnitude, the mean-speed line unless that race, or the cage, reverses,
    where the mean speed would give about 0), and the truth adds the true phases at
    ``phase_times_s`` (the profile's knots in ``[0, duration]`` and both ends; at most
    :data:`MAX_PHASE_TIMES`, else that many evenly spaced times): the race
    phases ``inner_race_phase_rev`` and ``outer_race_phase_rev``, the cage's
    ``cage_phase_rev`` (rolling without slip, from ``params.cage_angle``), and
    with a defect ``fault_phase_cycles`` (the first defect's line, signed: one
    impact per cycle, as :func:`cmtool.bearing.fault_phase`) and
    ``fault_frequency_range_hz`` (its lowest and highest ``|line|``).
    """
    ff = fault_frequencies(bearing, condition)
    out: dict[str, Any] = {
        "source": "cmtool.model.simulate",
        "fault": fault_label(defects),
        "n_defects": len(defects),
        "slip": params.slip,
        "transfer_path": params.transfer_path,
        "duration_s": n_samples / fs,
        "fs": fs,
        "time_step_s": time_step,
        "radial_load_n": condition.radial_load,
        "defects": json.dumps([d.to_dict() for d in defects]),
        "model_parameters": json.dumps(params.to_dict()),
    }
    if defects:
        first = defects[0]
        out["defect_width_mm"] = first.width * 1e3
        out["defect_drop_mm"] = first.displacement(bearing) * 1e3
        if first.depth is not None:
            out["defect_depth_mm"] = first.depth * 1e3
        out["fault_frequency_hz"] = ff.of(first.location)
        out["modulation_frequency_hz"] = ff.modulation(first.location)
        if speed is not None:
            reversing = _mean_abs_rate(bearing, speed, first.location, n_samples / fs)
            if reversing is not None:
                out["modulation_frequency_hz"] = reversing
    if seed is not None:
        out["seed"] = seed
    if params.snr_db is not None:
        out["snr_db"] = params.snr_db
    if speed is not None:
        out.update(_phase_truth(bearing, speed, defects, params, n_samples / fs))
    return out


_LINE = {FaultType.INNER_RACE: "bpfi", FaultType.OUTER_RACE: "bpfo",
         FaultType.ROLLING_ELEMENT: "two_bsf"}


def _mean_abs_rate(bearing: BearingGeometry, speed: SpeedProfile, location: FaultType,
                   duration: float) -> float | None:
    """Mean ``|rate|`` [Hz] over ``[0, duration]`` of what carries a defect through the load.

    The inner race, the outer race or the cage (``FaultFrequencies.modulation``), as
    the phase it turns in either sense over the duration; None when that rate keeps
    its sign (the mean of ``|rate|`` is then ``|mean rate|``, the mean-speed line the
    truth already holds, kept bit for bit). The rate is linear between knots, so it
    changes sign at knots or at the roots between them.
    """
    a, b = {FaultType.INNER_RACE: (1.0, 0.0), FaultType.OUTER_RACE: (0.0, 1.0),
            FaultType.ROLLING_ELEMENT: fault_line_coefficients(bearing)["ftf"]}[location]
    knots = speed.times[(speed.times > 0.0) & (speed.times < duration)]
    times = np.concatenate([[0.0], knots, [duration]])
    f = speed.speed_at(times)
    rate = a * f[0] + b * f[1]
    signs = np.sign(rate[rate != 0.0])
    if not np.any(signs[1:] != signs[:-1]):  # touching zero without turning back: no change
        return None
    flips = np.flatnonzero(rate[:-1] * rate[1:] < 0.0)  # roots between knots (else at knots)
    roots = times[flips] - rate[flips] * (times[flips + 1] - times[flips]) \
        / (rate[flips + 1] - rate[flips])
    cuts = np.sort(np.concatenate([times, roots]))
    inner, outer = speed.phase_at(cuts)
    return float(np.sum(np.abs(np.diff(a * inner + b * outer))) / duration)


def _phase_truth(bearing: BearingGeometry, speed: SpeedProfile,
                 defects: tuple[LocalizedDefect, ...], params: ModelParameters,
                 duration: float) -> dict[str, Any]:
    """Return the true phases of a simulation at time-varying speeds (see simulation_truth)."""
    knots = speed.times[(speed.times > 0.0) & (speed.times < duration)]
    if knots.size + 2 > MAX_PHASE_TIMES:
        times = np.linspace(0.0, duration, MAX_PHASE_TIMES)
    else:
        times = np.concatenate([[0.0], knots, [duration]])
    inner, outer = speed.phase_at(times)
    lines = fault_line_coefficients(bearing)
    a, b = lines["ftf"]
    out: dict[str, Any] = {
        "phase_times_s": times.tolist(),
        "inner_race_phase_rev": inner.tolist(),
        "outer_race_phase_rev": outer.tolist(),
        "cage_phase_rev": (params.cage_angle / (2.0 * np.pi) + a * inner + b * outer).tolist(),
    }
    if defects:
        a, b = lines[_LINE[defects[0].location]]
        out["fault_phase_cycles"] = (a * inner + b * outer).tolist()
        f = speed.speed_at(np.concatenate([[0.0, duration], knots]))  # extremes: knots, ends
        line = np.abs(a * f[0] + b * f[1])
        out["fault_frequency_range_hz"] = [float(line.min()), float(line.max())]
    return out


def fault_label(defects: tuple[LocalizedDefect, ...]) -> str:
    """``'none'``, a :class:`FaultType` value, or several joined by '+'."""
    kinds = sorted({d.location.value for d in defects})
    return "+".join(kinds) if kinds else FaultType.NONE.value


def casing_rows(channels: Any) -> list[int]:
    """Rows of the casing directions ``channels`` ('x', 'y'), checked."""
    if isinstance(channels, str):
        channels = (channels,)
    allowed = "non-empty tuples of distinct 'x' and 'y'"
    if not isinstance(channels, tuple | list):  # 5 or None: "'int' object is not iterable"
        raise invalid("channels", allowed, channels)
    rows = [_AXES.index(check_option("channels", c, _AXES)) for c in channels]
    if not rows or len(set(rows)) < len(rows):  # ('x', 'x') failed in Recording, unnamed
        raise invalid("channels", allowed, channels)
    return rows


def casing_recording(data: Any, fs: float, bearing: BearingGeometry,
                     condition: OperatingCondition, params: ModelParameters,
                     rows: list[int], truth: dict[str, Any],
                     speed: SpeedProfile | None = None) -> Recording:
    """Return the recording of casing channels ``rows`` holding ``data``."""
    where = ("casing, outer race seen through the transfer path"
             if params.transfer_path else "outer race")
    return Recording(
        data=data,
        fs=fs,
        channels=tuple(Channel(name=f"casing_{_AXES[r]}", unit="m/s^2", location=where)
                       for r in rows),
        bearing=bearing,
        condition=condition,
        speed=speed,
        truth=truth,
        metadata={"generator": "cmtool.model.simulate"},
        processing=("cmtool.model.simulate",),
    )
