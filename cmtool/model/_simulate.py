"""``simulate``: the dynamic bearing model from inputs to a :class:`SimulationResult`."""

from __future__ import annotations

import copy
import dataclasses
import logging
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validation import MAX_FS, check_callback, check_rng, invalid
from ..bearing import BearingGeometry, FaultType, OperatingCondition, fault_line_coefficients
from ..exceptions import InvalidParameterError, SimulationError
from ..recording import Recording
from ..speed import SpeedProfile
from . import _kernel, _kernel_realistic
from ._antialias import MAX_DELAY, anti_alias_taps
from ._defects import LocalizedDefect
from ._equations import BearingSystem, build_system, with_waviness
from ._hertz import contacts, rolling_half_width
from ._limits import check_inputs, check_result_memory, peak_lines
from ._newmark import newmark
from ._parameters import ModelParameters
from ._results import SimulationResult, casing_recording, casing_rows, simulation_truth
from ._slip import SlipProcess, slip_process
from ._static import (
    StaticSolution,
    check_contact_damping,
    solve_static,
    solve_under_contact_damping,
)
from ._varying import StepKinematics
from ._waviness import raceway_waviness

__all__ = ["SimulationStream", "simulate", "simulate_reference", "simulate_stream"]

logger = logging.getLogger(__name__)

# Integrator steps per kernel call (and progress report; buffer 14 MB): few calls,
# since after the FIR's wide vector loops the scalar kernel runs slower for a while
# (measured: about 10 % at 8 calls per simulated second, also with a cache-resident
# FIR); 1 << 18 was slower again.
_CHUNK = 1 << 17
_STIFFENING = 1.2  # headroom on the static contact frequency for dynamic overloads
# Finest integrator step allowed, as a fraction of the step rule's: 10 times finer is 250
# steps per period of the highest natural frequency, well past where the result stops
# changing (docs/model.md), while the cost grows in proportion; an fs or time_step that
# forces more (fs = 1e9 Hz: 1e9 steps per simulated second) would run for hours for
# nothing the model contains.
_MAX_REFINEMENT = 10.0
_NO_KIN = np.zeros((_kernel.N_KIN, 0))  # constant speeds: the kernels compute the angles


def _step_limits(bearing: BearingGeometry, system: BearingSystem, static: StaticSolution,
                 defects: Sequence[LocalizedDefect], params: ModelParameters,
                 speed: SpeedProfile | None = None, duration: float = 0.0
                 ) -> tuple[float, float, bool]:
    """Return ``(dt_dynamics, dt_defect, path_sets_dynamics)``: the step rule's bounds [s].

    ``path_sets_dynamics`` tells whether the transfer path's frequency, not the
    contact's, sets ``dt_dynamics``. With a time-varying ``speed`` the defect
    passages are those at the highest relative speeds over ``[0, duration]``.
    """
    f_high = _STIFFENING * float(static.natural_frequencies[-1])
    path_sets_dynamics = params.transfer_path and params.transfer_frequency > f_high
    if path_sets_dynamics:
        f_high = params.transfer_frequency
    dt_dynamics = 1.0 / (params.steps_per_period * f_high)
    if not dt_dynamics > 0.0:  # 0 once the product passes float64: a division by 0 later
        name = "transfer_frequency" if path_sets_dynamics else "steps_per_period"
        raise InvalidParameterError(
            f"Invalid value for the {name!r} parameter: {params.steps_per_period:g} integrator "
            f"steps per period of {f_high:g} Hz is a step of 0 s in float64.")
    dt_defect = math.inf
    if speed is None:
        rates = {FaultType.INNER_RACE: abs(system.omega_cage - system.omega_inner),
                 FaultType.OUTER_RACE: abs(system.omega_cage - system.omega_outer),
                 FaultType.ROLLING_ELEMENT: abs(system.omega_spin)}
    else:  # BPFI = Z |f_i - f_c|, BPFO = Z |f_c - f_o|
        z = bearing.n_elements
        peak = peak_lines(bearing, speed, duration)
        rates = {FaultType.INNER_RACE: 2.0 * math.pi * peak["bpfi"] / z,
                 FaultType.OUTER_RACE: 2.0 * math.pi * peak["bpfo"] / z,
                 FaultType.ROLLING_ELEMENT: 2.0 * math.pi * peak["bsf"]}
    for d in defects:
        rate = rates[d.location]
        if rate > 0.0:
            passage = d.angular_width(bearing) / (rate * (1.0 + 4.0 * params.slip))
            dt_defect = min(dt_defect, passage / params.steps_per_defect)
    return dt_dynamics, dt_defect, path_sets_dynamics


def _check_refinement(dt: float, dt_max: float, fs: float, params: ModelParameters) -> None:
    """Refuse steps more than :data:`_MAX_REFINEMENT` times finer than the step rule's."""
    if dt * _MAX_REFINEMENT >= dt_max * (1.0 - 1e-9):
        return
    if params.time_step is None:
        raise InvalidParameterError(
            f"Invalid value for the 'fs' parameter: {fs:g} Hz needs integrator steps of at "
            f"most 1/fs = {1.0 / fs:.3g} s, more than {_MAX_REFINEMENT:g} times finer than "
            f"the model needs ({dt_max:.3g} s by its step rule), which resolves nothing more "
            f"and multiplies the run time; use fs of at most {_MAX_REFINEMENT / dt_max:.4g} Hz "
            "and resample.")
    raise InvalidParameterError(
        f"Invalid value for the 'time_step' parameter. Allowed values are steps of at least "
        f"1/{_MAX_REFINEMENT:g} of the step rule's {dt_max:.3g} s (finer ones resolve nothing "
        f"more and multiply the run time), but got {params.time_step!r} instead.")


def _choose_step(fs: float, dt_dynamics: float, dt_defect: float,
                 params: ModelParameters) -> tuple[float, int]:
    """Return ``(dt, decim)`` with ``dt = 1 / (fs decim)``."""
    dt_max = min(dt_dynamics, dt_defect)
    if params.time_step is None:
        decim = max(1, math.ceil(1.0 / (fs * dt_max) - 1e-9))
        _check_refinement(1.0 / (fs * decim), dt_max, fs, params)
        return 1.0 / (fs * decim), decim
    dt = params.time_step
    _check_refinement(dt, dt_max, fs, params)
    decim = round(1.0 / (fs * dt))
    if decim < 1 or abs(decim * fs * dt - 1.0) > 1e-6:
        raise InvalidParameterError(
            f"Invalid value for the 'time_step' parameter. Allowed values are steps that "
            f"divide the output sample period 1/fs = {1.0 / fs:.6g} s, but got {dt!r} instead."
        )
    if dt > dt_defect * (1.0 + 1e-9):
        raise InvalidParameterError(
            f"Invalid value for the 'time_step' parameter. Allowed values are steps of at "
            f"most {dt_defect:.4g} s (steps_per_defect steps across the shortest defect "
            f"passage), but got {dt!r} instead."
        )
    if dt > dt_dynamics * 2.0:
        logger.warning("time_step %.3g s gives fewer than %.0f steps per period of the "
                       "highest natural frequency; the response will be inaccurate.",
                       dt, params.steps_per_period / 2.0)
    return 1.0 / (fs * decim), decim


def prepare_system(bearing: BearingGeometry, condition: OperatingCondition,
                   defects: Sequence[LocalizedDefect], params: ModelParameters,
                   slip: tuple[float, NDArray[np.float64], NDArray[np.float64]],
                   rng: np.random.Generator) -> tuple[BearingSystem, StaticSolution]:
    """Build the system with its raceway profiles and solve its static equilibrium.

    The profiles are smoothed over the contact widths at the static load of the
    most loaded element, so the smooth system is solved first. A contact damping
    under which no static state exists (while one exists without it), or that
    makes a loaded contact a dashpot (:func:`check_contact_damping`), is refused
    naming its bound.
    """
    undamped_rng = copy.deepcopy(rng)  # the same profiles, should the damped statics fail
    system, static = solve_under_contact_damping(
        lambda: _prepare_system(bearing, condition, defects, params, slip, rng),
        params.contact_damping,
        lambda: _prepare_system(bearing, condition, defects,
                                params.replace(contact_damping=0.0), slip, undamped_rng))
    check_contact_damping(params.contact_damping, system, static)
    return system, static


def _prepare_system(bearing: BearingGeometry, condition: OperatingCondition,
                    defects: Sequence[LocalizedDefect], params: ModelParameters,
                    slip: tuple[float, NDArray[np.float64], NDArray[np.float64]],
                    rng: np.random.Generator) -> tuple[BearingSystem, StaticSolution]:
    system = build_system(bearing, condition, tuple(defects), params, slip)
    static = solve_static(system, 0.0)
    if params.waviness > 0.0:
        widths = tuple(rolling_half_width(c, static.max_load) for c in contacts(bearing))
        system = with_waviness(system, raceway_waviness(bearing, params.waviness, widths, rng))
        static = solve_static(system, 0.0)
    return system, static


def _realistic(system: BearingSystem) -> bool:
    """Whether ``system`` needs the realistic kernel (else the paper's)."""
    return system.film is not None or system.contact_damping > 0.0 \
        or system.waviness is not None


def _kernel_inputs(system: BearingSystem, dt: float, q_max: float, params: ModelParameters
                   ) -> tuple[Any, ...]:
    """Return the kernel to run and its leading arguments.

    ``(run_chunk, p, offset_cos, offset_sin)``, and for the realistic kernel also
    the film law's table, the flattened raceway profiles and their row count.
    """
    realistic = _realistic(system)
    p = np.zeros(_kernel_realistic.N_PARAM if realistic else _kernel.N_PARAM)
    p[_kernel.P_DT] = dt
    p[_kernel.P_K] = system.stiffness
    p[_kernel.P_N] = system.exponent
    p[_kernel.P_G0] = system.half_clearance
    p[_kernel.P_MI] = system.mass[0]
    p[_kernel.P_MO] = system.mass[2]
    p[_kernel.P_CI] = system.damping[0, 0]
    p[_kernel.P_CO] = system.damping[2, 2]
    p[_kernel.P_KS] = system.support_stiffness
    p[_kernel.P_WX], p[_kernel.P_WY] = system.load
    p[_kernel.P_UI] = system.unbalance_inner
    p[_kernel.P_UO] = system.unbalance_outer
    p[_kernel.P_OMI] = system.omega_inner
    p[_kernel.P_OMO] = system.omega_outer
    p[_kernel.P_OMC] = system.omega_cage
    p[_kernel.P_OMS] = system.omega_spin
    p[_kernel.P_TH0] = system.cage_angle0
    p[_kernel.P_SLIPH] = system.slip_h
    p[_kernel.P_TK] = system.transfer_k
    p[_kernel.P_TC] = system.transfer_c
    p[_kernel.P_TRANSFER] = 1.0 if system.transfer else 0.0
    p[_kernel.P_TOL] = params.newton_tol
    p[_kernel.P_MAXIT] = params.max_iter
    p[_kernel.P_QMAX] = q_max
    z = system.n_elements
    angles = 2.0 * math.pi * np.arange(z) / z
    if not realistic:
        return _kernel.run_chunk, p, np.cos(angles), np.sin(angles)
    kr = _kernel_realistic
    p[kr.P_ALPHA] = system.contact_damping
    film = system.film
    if film is not None:
        p[kr.P_FILM] = 1.0
        p[kr.P_FLO] = film.delta_lo
        p[kr.P_FSTEP] = film.step
        p[kr.P_FTOP] = film.top_film
        law = film.coefficients
    else:
        p[kr.P_FSTEP] = 1.0
        law = np.zeros((1, 9))
    if system.waviness is not None:
        wavy = system.waviness.by_spacing
    else:  # smooth races: profiles of zeros, one node per element spacing
        wavy = np.zeros((2, 2, 2, 2 * z))
    return (kr.run_chunk_realistic, p, np.cos(angles), np.sin(angles), law, wavy.reshape(-1),
            wavy.shape[2])


def _initial_state(static: StaticSolution, system: BearingSystem) -> NDArray[np.float64]:
    """Return the state at t = 0: the static equilibrium, at rest."""
    state = np.zeros(_kernel.N_STATE)
    state[0:4] = static.displacement
    if system.transfer:
        state[4:6] = static.displacement[2:4]
    return state


# Simulated time before t = 0, discarded: the start from the static equilibrium at rest
# rings the system's modes (the running bearing's races are not at rest: NU 1004, 1881 rpm,
# 383 N, the inner race moves at 1.6e-4 m/s as the elements roll), and that ringing filled
# the first 4 ms of every output (4-8 kHz: 5.7e-3 m/s^2, 50-100 times a smooth-race run).
# 16 decay times of the slowest mode (NU 1004: 857 Hz, 6 % damping: 3 ms each).
RUN_IN = 0.05


def _run_in_steps(dt: float, delay: int) -> int:
    """Integrator steps of the run-in: at least the anti-alias filter's half-width."""
    return max(int(math.ceil(RUN_IN / dt - 1e-9)), delay + 1)


def _run_in_system(system: BearingSystem, speeds: tuple[float, float, float, float] | None
                   ) -> BearingSystem:
    """Return the system of the run-in: at the speeds of t = 0 (a speed profile's first)."""
    if speeds is None:
        return system
    w_i, w_o, w_c, w_s = speeds
    return dataclasses.replace(system, omega_inner=w_i, omega_outer=w_o, omega_cage=w_c,
                               omega_spin=w_s)


def _run_in_kinematics(system: BearingSystem, eps0: float, step0: int, n: int, dt: float
                       ) -> NDArray[np.float64]:
    """Return the kernels' ``kin`` rows for steps ``step0 + 1 .. step0 + n`` (t <= 0).

    Constant speeds (``system``'s), the slip held at its value at t = 0: the angles
    are those the kernels compute at t = 0 continued backwards.
    """
    t = (step0 + 1 + np.arange(n)) * dt
    w_i, w_o = system.omega_inner, system.omega_outer
    om_c = w_o + (system.omega_cage - w_o) * (1.0 + eps0)
    om_s = system.omega_spin * (1.0 + eps0)
    kin = np.empty((_kernel.N_KIN, n))
    kin[_kernel.K_CAGE] = system.cage_angle0 + om_c * t
    kin[_kernel.K_OMC] = om_c
    kin[_kernel.K_PHI_I] = w_i * t
    kin[_kernel.K_PHI_O] = w_o * t
    kin[_kernel.K_OMI] = w_i
    kin[_kernel.K_OMO] = w_o
    kin[_kernel.K_SPIN] = om_s * t
    kin[_kernel.K_OMS] = om_s
    return kin


def _total_steps(n_out: int, decim: int) -> int:
    """Integrator steps of one run: to the last output sample and its filter's half-width."""
    return (n_out - 1) * decim + (anti_alias_taps(decim).size - 1) // 2


def _raise_failure(code: int, info: NDArray[np.float64], params: ModelParameters) -> None:
    t_fail, last = info[2], info[3]
    # the run-in before t = 0 (RUN_IN) is no part of the recording a user asked for
    when = (f"t = {t_fail:.6g} s" if t_fail >= 0.0 else
            f"{-t_fail:.6g} s before t = 0 (in the run-in that settles the start)")
    if code == _kernel.NO_CONVERGENCE:
        raise SimulationError(
            f"Newton did not converge at {when} within {params.max_iter} "
            f"iterations (last correction {last:.3g} m); reduce ModelParameters.time_step, "
            "or raise max_iter or newton_tol."
        )
    raise SimulationError(
        f"The simulation diverged at {when}: the races moved {last:.3g} m "
        "relative to each other (or the state became NaN); check the stiffness, masses "
        "and load, or reduce the time step."
    )


class _Run:
    """One integration: the kernel chunk by chunk, decimated as it goes.

    ``blocks()`` yields ``(start, block)``: output samples ``start .. start + k - 1``
    of every output channel (``N_OUT`` rows; the array is reused, copy it to keep
    it). The slip grid is drawn chunk by chunk from ``slip``, so memory does not
    grow with the duration.
    """

    def __init__(self, system: BearingSystem, static: StaticSolution, slip: SlipProcess, *,
                 dt: float, decim: int, n_out: int, q_max: float, params: ModelParameters,
                 progress: Callable[[int, int], None] | None = None) -> None:
        self.system, self.static, self.slip = system, static, slip
        self.dt, self.decim, self.n_out, self.q_max = dt, decim, n_out, q_max
        self.params, self.progress = params, progress
        self.kinematics: StepKinematics | None = None  # set for time-varying speeds
        # (omega_i, omega_o, omega_c, omega_s) at t = 0 of a speed profile, for the run-in
        self.start_speeds: tuple[float, float, float, float] | None = None
        self.iterations = 0.0  # Newton iterations, summed over the steps done

    @property
    def total_steps(self) -> int:
        return _total_steps(self.n_out, self.decim)

    def blocks(self) -> Iterator[tuple[int, NDArray[np.float64]]]:
        system, dt, decim, n_out = self.system, self.dt, self.decim, self.n_out
        taps = anti_alias_taps(decim)
        delay = (taps.size - 1) // 2  # full-rate samples, a multiple of decim
        total_steps = self.total_steps
        run_chunk, p, oc, osn, *tables = _kernel_inputs(system, dt, self.q_max, self.params)
        info = np.zeros(4)
        # full-rate output by phase (column col at [:, col % decim, col // decim]): the FIR
        # then reads contiguous rows; zeros, since it reads up to three columns past the end
        chunk = min(_CHUNK, total_steps)
        width = chunk + 2 * delay + 2 * decim + 1
        buf = np.zeros((_kernel.N_OUT, decim, -(-width // decim) + 3))
        block = np.empty((_kernel.N_OUT, width // decim + 2))
        state = self._run_in(run_chunk, p, oc, osn, tables, buf, delay, chunk)
        base = -delay  # absolute step of buf column 0; stays a multiple of decim
        filled = delay + 1
        done = 0
        next_out = 0
        h = self.slip.h
        while next_out < n_out:
            n = min(chunk, total_steps - done)
            if n > 0:
                # the slip grid points this chunk reads (one spare either side), from the
                # chunk's start: the time-varying kinematics read it there (from its first
                # step, with a grid finer than the step, they read the window at index -1)
                k0 = max(0, int(done * dt / h) - 1)
                eps, s_int = self.slip.window(k0, int((done + n) * dt / h) + 3)
                p[_kernel.P_SLIPK0] = k0
                kin = _NO_KIN if self.kinematics is None else \
                    self.kinematics.chunk(done, n, k0, eps)
                code = run_chunk(p, oc, osn, system.defect_ints, system.defect_vals, eps,
                                 s_int, kin, *tables, state, done, n, buf, filled, info)
                if code != _kernel.OK:
                    _raise_failure(code, info, self.params)
                self.iterations += info[0]
                done += n
                filled += n
            last = base + filled - 1
            k_max = min(n_out - 1, (last - delay) // decim)
            count = k_max - next_out + 1
            if count > 0:
                _kernel.fir_decimate(buf, taps, (next_out * decim - delay - base) // decim,
                                     count, block, 0)
                yield next_out, block[:, :count]
                next_out += count
            keep_from = (next_out * decim - delay - base) // decim  # in columns per phase
            if keep_from > 0:
                used = -(-filled // decim)
                buf[:, :, : used - keep_from] = buf[:, :, keep_from:used]
                filled -= keep_from * decim
                base += keep_from * decim
            if self.progress is not None:
                self.progress(next_out, n_out)

    def _run_in(self, run_chunk: Any, p: NDArray[np.float64], oc: NDArray[np.float64],
                osn: NDArray[np.float64], tables: list[Any], buf: NDArray[np.float64],
                delay: int, chunk: int) -> NDArray[np.float64]:
        """Integrate from rest at ``-RUN_IN`` to t = 0; return the state at t = 0.

        The last ``delay + 1`` steps (to t = 0) are left in ``buf``'s first columns,
        where the anti-alias filter reads them; the rest of ``buf`` is zero again.
        """
        system, dt = _run_in_system(self.system, self.start_speeds), self.dt
        n_run = _run_in_steps(dt, delay)
        eps, s_int = self.slip.window(0, 2)
        eps0 = float(eps[0])
        static = solve_static(system, -n_run * dt)
        state = _initial_state(static, system)
        info = np.zeros(4)
        done = -n_run
        while done < 0:
            # the last piece is the filter's half-width and t = 0, into columns 0 .. delay
            n = min(chunk, -done - (delay + 1)) if -done > delay + 1 else -done
            kin = _run_in_kinematics(system, eps0, done, n, dt)
            code = run_chunk(p, oc, osn, system.defect_ints, system.defect_vals, eps, s_int,
                             kin, *tables, state, done, n, buf, 0, info)
            if code != _kernel.OK:
                _raise_failure(code, info, self.params)
            done += n
        cols = np.arange(buf.shape[1] * buf.shape[2]).reshape(buf.shape[2], buf.shape[1]).T
        buf[:, cols > delay] = 0.0
        return state


def integrate_reference(system: BearingSystem, static: StaticSolution, *, dt: float,
                        decim: int, n_out: int, params: ModelParameters
                        ) -> tuple[NDArray[np.float64], float]:
    """Do what :func:`integrate` does with the generic :func:`newmark` and numpy only.

    Slow (a Python callback per step): for tests on short signals.
    """
    taps = anti_alias_taps(decim)
    delay = (taps.size - 1) // 2
    total_steps = _total_steps(n_out, decim)
    n_run = _run_in_steps(dt, delay)
    q0 = _initial_state(solve_static(system, -n_run * dt), system)[0:6]
    t = np.arange(-n_run, total_steps + 1) * dt
    res = newmark(system.mass, system.damping, system.force, t, q0, np.zeros(6),
                  tol=params.newton_tol, max_iter=params.max_iter, a0=np.zeros(6),
                  correction_bound=system.next_correction_bound)
    casing = res.a[4:6] if system.transfer else res.a[2:4]
    full = np.concatenate([res.q[0:4], res.v[0:4], res.a[0:4], casing])
    padded = full[:, n_run - delay:]  # from step -delay: the filter reads the run-in
    out = np.empty((full.shape[0], n_out))
    for row in range(full.shape[0]):
        filtered = np.convolve(padded[row], taps[::-1], mode="valid")  # index i <-> step i
        out[row] = filtered[: (n_out - 1) * decim + 1: decim]
    return out, float(res.iterations[n_run:].mean())


def simulate(bearing: BearingGeometry, condition: OperatingCondition,
             defect: LocalizedDefect | Sequence[LocalizedDefect] | None = None, *,
             duration: float, fs: float, params: ModelParameters | None = None,
             rng: np.random.Generator | int | None = None,
             progress: Callable[[int, int], None] | None = None,
             speed: SpeedProfile | None = None) -> SimulationResult:
    """Simulate the vibration of a bearing with both races turning.

    Parameters
    ----------
    bearing : BearingGeometry
        Rollers (Hertz exponent 10/9) or balls (3/2).
    condition : OperatingCondition
        Signed race speeds and the radial load (> 0) [N]. With ``speed`` only its
        load is used.
    defect : LocalizedDefect, sequence of them, or None, optional
        Localized defects; None (default) for a healthy bearing.
    duration : float
        Simulated length [s], > 0.
    fs : float
        Output sample rate [Hz]; the integrator runs at an integer multiple of it.
        Must exceed ``2 * params.max_harmonic`` times the highest fault line.
    params : ModelParameters or None, optional
        Model parameters; None for the defaults.
    rng : numpy.random.Generator, int or None, optional
        Source of the slip and the sensor noise; an int seed (0 to 2**64 - 1, as
        the truth stores it) gives bit-identical results and is recorded in the
        truth. None draws a fresh seed (also recorded); with a Generator the
        truth has no seed.
    progress : callable or None, optional
        Called as ``progress(done, total)`` in output samples after each block.
    speed : SpeedProfile or None, optional
        Time-varying race speeds (``t = 0`` at the first sample); they replace the
        condition's, whose load alone is used. It must cover ``[0, duration]`` and
        the relative speed of the races may not reach zero. The race angles are
        the profile's exact phase integrals; ``fs`` and the step rule are checked
        against the highest speeds over the profile. A constant profile gives
        the constant-speed result bit for bit. The result's ``condition`` holds
        the mean speeds over the simulation, its ``speed`` the profile. See
        "Time-varying speeds" in ``docs/model.md`` for what stays at the mean
        speed.

    Returns
    -------
    SimulationResult

    Raises
    ------
    InvalidParameterError
        For bad inputs (a bearing with a non-zero contact angle: the model is
        planar; defect wider than the element or than the element spacing,
        duration <= 0, fs too low, no radial load, a speed profile that does not
        cover the duration, a defect with the races turning so nearly together that
        fewer than one element passes a point of the outer raceway over the duration,
        ...).
    SimulationError
        If Newton does not converge or the solution diverges; the message gives
        the time and the reason.

    Notes
    -----
    The equations, the step rule and every choice that differs from the seed
    paper are in ``docs/model.md``. In short: 4 DOF (rigid inner and outer
    rings), ``Q_j = K max(delta_j, 0)^n`` with ``delta_j = (x_i - x_o) cos theta_j
    + (y_i - y_o) sin theta_j - C_r/2 - H_d``, the load on the inner race reacted
    by a supported outer race, Newmark (gamma 1/2, beta 1/4) with Newton on the
    contact forces, step ``dt = 1 / (fs m)`` with the smallest integer ``m`` such
    that ``dt`` resolves the highest linearised natural frequency with
    ``steps_per_period`` steps (after 20 % headroom for dynamic stiffening) and
    the shortest defect passage with ``steps_per_defect`` steps. The output is
    low-pass filtered (linear-phase FIR: flat within 0.04 dB to 0.8 ``fs/2``, 60 dB
    down from 1.2 ``fs/2``) and decimated by ``m``.

    Examples
    --------
    >>> from cmtool import example_bearing, OperatingCondition
    >>> cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    >>> res = simulate(example_bearing(), cond,
    ...                LocalizedDefect(location="outer_race", width=0.5e-3),
    ...                duration=0.05, fs=20000, rng=1)
    >>> print(res.casing_acceleration.shape, f"{res.time_step * 1e6:.2f} us")
    (2, 1000) 5.00 us
    """
    return _run(bearing, condition, defect, duration=duration, fs=fs, params=params, rng=rng,
                progress=progress, engine="compiled", speed=speed)


def simulate_reference(bearing: BearingGeometry, condition: OperatingCondition,
                       defect: LocalizedDefect | Sequence[LocalizedDefect] | None = None, *,
                       duration: float, fs: float, params: ModelParameters | None = None,
                       rng: np.random.Generator | int | None = None) -> SimulationResult:
    """:func:`simulate` on the readable reference path (generic Newmark, numpy).

    Thousands of times slower; it exists to test the compiled kernel against.
    """
    return _run(bearing, condition, defect, duration=duration, fs=fs, params=params, rng=rng,
                progress=None, engine="reference", speed=None)


@dataclass(frozen=True, slots=True, eq=False)
class _Setup:
    """A simulation, ready to run: inputs checked, system built, step chosen."""

    bearing: BearingGeometry
    condition: OperatingCondition
    defects: tuple[LocalizedDefect, ...]
    params: ModelParameters
    fs: float
    n_out: int
    seed: int | None
    system: BearingSystem
    static: StaticSolution
    dt: float
    decim: int
    slip_rng: np.random.Generator  # untouched: copy it for each run
    noise_rng: np.random.Generator  # untouched: copy it for each run
    speed: SpeedProfile | None  # as given (None: constant speeds)
    varying: bool  # the speed profile is not constant: the kernels get the kinematics

    def run(self, progress: Callable[[int, int], None] | None = None) -> _Run:
        slip = SlipProcess(self.params, copy.deepcopy(self.slip_rng))
        run = _Run(self.system, self.static, slip, dt=self.dt, decim=self.decim,
                   n_out=self.n_out, q_max=_separation_limit(self.bearing),
                   params=self.params, progress=progress)
        if self.varying:
            assert self.speed is not None
            run.kinematics = StepKinematics(self.bearing, self.speed, self.system.cage_angle0,
                                            self.dt, slip.h)
            run.start_speeds = _start_speeds(self.bearing, self.speed)
        return run


def _start_speeds(bearing: BearingGeometry, speed: SpeedProfile
                  ) -> tuple[float, float, float, float]:
    """Race, cage and spin speeds [rad/s] of a speed profile at t = 0."""
    lines = fault_line_coefficients(bearing)
    w_i, w_o = (2.0 * math.pi * float(v) for v in speed.speed_at(0.0))
    (ac, bc), (asp, bsp) = lines["ftf"], lines["bsf"]
    return w_i, w_o, ac * w_i + bc * w_o, asp * w_i + bsp * w_o


_MAX_SEED = 2**64 - 1  # an HDF5 attribute holds a uint64 at most (cmtool.recording)


def _setup(bearing: Any, condition: Any, defect: Any, *, duration: Any, fs: Any, params: Any,
           rng: Any, speed: Any = None) -> _Setup:
    duration, fs, params, defects = check_inputs(bearing, condition, defect, duration=duration,
                                                 fs=fs, params=params, speed=speed)
    varying = speed is not None and not speed.is_constant
    if speed is not None:  # the profile's speeds, the condition's load
        if varying:
            inner, outer = speed.mean_hz(0.0, round(duration * fs) / fs)
        else:
            inner, outer = (float(v) for v in speed.speed_at(0.0))
        condition = OperatingCondition(inner_race_hz=inner, outer_race_hz=outer,
                                       radial_load=condition.radial_load)
    if isinstance(rng, int | np.integer) and not isinstance(rng, bool) and rng > _MAX_SEED:
        # the truth records the seed: refused now, not when the recording is built at the end
        raise invalid("rng", "None, integer seeds from 0 to 2**64 - 1 (the largest a "
                      "recording's truth stores), SeedSequences and Generators", int(rng))
    if rng is None:  # draw a seed, so that the truth can regenerate the signal
        rng = int(np.random.default_rng().integers(2**63 - 1))
    seed = int(rng) if isinstance(rng, int | np.integer) and not isinstance(rng, bool) \
        else None
    # one stream per random input, so that chunked and whole runs draw the same numbers
    slip_rng, surface_rng, noise_rng = check_rng(rng).spawn(3)
    n_out = int(round(duration * fs))
    first = SlipProcess(params, copy.deepcopy(slip_rng))  # the grid at t = 0, for the statics
    h = first.h
    system, static = prepare_system(bearing, condition, defects, params,
                                    (h, *first.window(0, 4)), surface_rng)
    dt_dynamics, dt_defect, path_sets_dynamics = _step_limits(
        bearing, system, static, defects, params, speed if varying else None, duration)
    dt, decim = _choose_step(fs, dt_dynamics, dt_defect, params)
    path_sets_step = path_sets_dynamics and dt_dynamics <= dt_defect
    if dt_defect < dt_dynamics:
        rule = (f"steps_per_defect = {params.steps_per_defect:g} steps across the shortest "
                f"defect passage ({dt_defect * params.steps_per_defect:.3g} s) set the step; "
                "lower steps_per_defect, or give a wider defect")
    else:
        rule = (f"steps_per_period = {params.steps_per_period:g} steps per period of the "
                "highest natural frequency set the step; lower steps_per_period")
    _check_buffer(fs, dt, decim, params.transfer_frequency if path_sets_step else None, rule)
    if params.slip_correlation_time < dt:
        # the slip grid has 8 points per correlation time: a shorter one is white noise
        # to the integrator, and its grid would grow without bound per kernel chunk
        raise InvalidParameterError(
            f"Invalid value for the 'slip_correlation_time' parameter. Allowed values are "
            f"times of at least one integrator step (dt = {dt:.3g} s), but got "
            f"{params.slip_correlation_time!r} instead.")
    logger.info("simulate: %s, %d defect(s), %.3g s at fs %.6g Hz, dt %.3g us (x%d)",
                bearing.designation or "bearing", len(defects), duration, fs, dt * 1e6, decim)
    return _Setup(bearing=bearing, condition=condition, defects=defects, params=params, fs=fs,
                  n_out=n_out, seed=seed, system=system, static=static, dt=dt, decim=decim,
                  slip_rng=slip_rng, noise_rng=noise_rng, speed=speed, varying=varying)


def _separation_limit(bearing: BearingGeometry) -> float:
    """Relative motion of the races [m] beyond which the kernels report a divergence.

    A tenth of the element diameter beyond the clearance: the static state alone
    sits ``C_r / 2`` plus the elements' compression away, so 0.1 d alone reported
    a large clearance (1 mm on the NU 1004's 5.4 mm rollers) as a divergence
    blaming the time step; the whole ``C_r``, since the kernels measure the
    separation as ``|dx| + |dy|``, up to sqrt(2) times the distance. Only a
    comparison: it changes no result that does not diverge.
    """
    return 0.1 * bearing.element_diameter + bearing.radial_clearance


_MAX_BUFFER = 256 * 2**20  # bytes of the kernel's full-rate buffer (14 MB at 50 kHz)


def _check_buffer(fs: float, dt: float, decim: int, transfer: float | None = None,
                  rule: str = "") -> None:
    """Refuse output rates so low against the integrator's that its buffer would not fit.

    The anti-alias filter spans ``2 * 8 decim`` full-rate steps (``2 * 10 decim``
    beyond decim 128), held with the kernel's chunk for every output channel.
    ``transfer`` is the transfer path's frequency [Hz] when it sets the step: the
    parameter to blame then. ``rule`` says what else sets the step, for when no
    output rate up to :data:`~cmtool._validation.MAX_FS` would fit.
    """
    delay = (anti_alias_taps(decim).size - 1) // 2 if decim <= 4096 else 10 * decim
    need = _kernel.N_OUT * 8 * (_CHUNK + 2 * delay + 5 * decim)
    if need > _MAX_BUFFER:
        # the most steps per sample that fit (beyond 4096, where the buffer fails)
        most = (_MAX_BUFFER // (_kernel.N_OUT * 8) - _CHUNK) // 25
        low = 1.0 / (dt * most)  # rounded up to 3 digits: the rate shown must fit
        unit = 10.0 ** (math.floor(math.log10(low)) - 2)
        lowest = math.ceil(low / unit) * unit
        steps = (f"{decim:.3g} integrator steps (dt {dt * 1e6:.3g} us) per output sample, and "
                 f"the anti-alias buffer would take about {need / 2**20:.3g} MB (at most "
                 f"{_MAX_BUFFER / 2**20:.0f} MB)")
        # simulate takes fs up to MAX_FS: beyond, "raise fs to at least 8.23e+298 Hz" (a
        # step rule of steps_per_period = 1e300, a defect 1e-300 m wide) was no way out
        raise_fs = f"raise fs to at least {lowest:.3g} Hz" if lowest <= MAX_FS else ""
        if transfer is None:
            way = raise_fs or f"no output rate up to {MAX_FS:g} Hz fits: {rule}"
            raise InvalidParameterError(f"Invalid value for the 'fs' parameter: {fs:g} Hz is "
                                        f"{steps}; {way}.")
        raise InvalidParameterError(
            f"Invalid value for the 'transfer_frequency' parameter: {transfer:g} Hz sets the "
            f"integrator step: at fs = {fs:g} Hz that is {steps}; lower transfer_frequency"
            + (f", or {raise_fs}." if raise_fs else "."))


class _Noise:
    """Sensor noise at ``params.snr_db``, block by block.

    Each channel's variance is summed block by block (the same blocks in memory and
    when streaming, so both give the same numbers); the noise is drawn from its own
    stream, ``(2, k)`` per block.
    """

    def __init__(self, snr_db: float, power: NDArray[np.float64],
                 rng: np.random.Generator) -> None:
        self.std = np.sqrt(power / 10.0 ** (snr_db / 10.0))
        self.rng = rng

    def add(self, block: NDArray[np.float64]) -> NDArray[np.float64]:
        return block + self.std[:, None] * self.rng.standard_normal(block.shape)

    @staticmethod
    def power(blocks: Iterator[NDArray[np.float64]]) -> NDArray[np.float64]:
        """Variance of each row over the blocks (sums of x and x^2, block by block)."""
        total = total2 = None
        n = 0
        for b in blocks:
            s1, s2 = b.sum(axis=1), (b * b).sum(axis=1)
            total = s1 if total is None else total + s1
            total2 = s2 if total2 is None else total2 + s2
            n += b.shape[1]
        mean = total / n
        return np.maximum(total2 / n - mean * mean, 0.0)


def _run(bearing: Any, condition: Any, defect: Any, *, duration: Any, fs: Any, params: Any,
         rng: Any, progress: Callable[[int, int], None] | None, engine: str,
         speed: Any) -> SimulationResult:
    check_callback("progress", progress, "progress(done, total)")
    setup = _setup(bearing, condition, defect, duration=duration, fs=fs, params=params,
                   rng=rng, speed=speed)
    params, n_out = setup.params, setup.n_out
    check_result_memory(n_out / setup.fs, setup.fs)
    if engine == "reference":
        margin = 2.0 * MAX_DELAY / setup.fs + 1e-3
        slip = slip_process(n_out / setup.fs + margin, params,
                            copy.deepcopy(setup.slip_rng))
        system = dataclasses.replace(setup.system, slip_h=slip[0], slip_eps=slip[1],
                                     slip_int=slip[2])
        out, iterations = integrate_reference(system, setup.static, dt=setup.dt,
                                              decim=setup.decim, n_out=n_out, params=params)
        spans = [(0, n_out)]
    else:
        run = setup.run(progress)
        out = np.empty((_kernel.N_OUT, n_out))
        spans = []
        for start, block in run.blocks():
            out[:, start:start + block.shape[1]] = block
            spans.append((start, block.shape[1]))
        iterations = run.iterations / max(run.total_steps, 1)
    casing = out[12:14]
    if params.snr_db is not None:
        noise = _Noise(params.snr_db, _Noise.power(casing[:, a:a + k] for a, k in spans),
                       copy.deepcopy(setup.noise_rng))
        casing = np.concatenate([noise.add(casing[:, a:a + k]) for a, k in spans], axis=1)
    logger.debug("simulate: %.2f Newton iterations per step", iterations)
    return SimulationResult(
        t=np.arange(n_out) / setup.fs,
        displacement=out[0:4],
        velocity=out[4:8],
        acceleration=out[8:12],
        casing_acceleration=casing,
        fs=setup.fs,
        time_step=setup.dt,
        bearing=setup.bearing,
        condition=setup.condition,
        params=params,
        defects=setup.defects,
        seed=setup.seed,
        static=setup.static,
        newton_iterations=iterations,
        speed=setup.speed,
    )


@dataclass(frozen=True, slots=True, eq=False)
class SimulationStream:
    """A simulation whose casing channels come block by block (:func:`simulate_stream`).

    Attributes
    ----------
    template : Recording
        Everything of the recording but its samples: channels, fs, bearing,
        condition, speed profile and truth (its own data is one sample of zeros;
        with a speed profile its ``condition`` holds the means over that sample,
        and ``cmtool.io.write_stream`` writes those over all samples).
    n_samples : int
        Samples per channel that :meth:`blocks` yields in all.
    time_step : float
        Integrator step [s].
    """

    template: Recording
    n_samples: int
    time_step: float
    # private: their repr printed the whole prepared system (some 5 kB of arrays)
    _setup: _Setup = dataclasses.field(repr=False)
    _rows: tuple[int, ...] = dataclasses.field(repr=False)
    _progress: Callable[[int, int], None] | None = dataclasses.field(repr=False)

    @property
    def passes(self) -> int:
        """Times :meth:`blocks` runs the simulation: 2 with sensor noise, else 1."""
        return 1 if self._setup.params.snr_db is None else 2

    @property
    def integrator_steps(self) -> int:
        """Integrator steps that :meth:`blocks` takes in all, over its :attr:`passes`.

        The run time is about proportional to it (``docs/model.md``); each pass
        includes the run-in before t = 0.
        """
        s = self._setup
        run_in = _run_in_steps(s.dt, (anti_alias_taps(s.decim).size - 1) // 2)
        return self.passes * (_total_steps(s.n_out, s.decim) + run_in)

    def _pass_progress(self, index: int) -> Callable[[int, int], None] | None:
        """Progress of pass ``index``, reported over all passes (total: passes x n)."""
        progress, passes, offset = self._progress, self.passes, index * self._setup.n_out
        if progress is None:
            return None
        return lambda done, total: progress(offset + done, passes * total)

    def blocks(self) -> Iterator[NDArray[np.float64]]:
        """Yield the casing channels, ``(n_channels, k)`` per block, in order.

        Each call runs the simulation again (deterministically). With sensor noise
        the simulation runs twice: once for the signal's variance, then for the
        blocks; ``progress`` then counts both runs (its total is ``2 n_samples``).
        The blocks are those of :func:`simulate` bit for bit.
        """
        setup, rows = self._setup, [12 + r for r in self._rows]
        params = setup.params
        noise = None
        if params.snr_db is not None:
            power = _Noise.power(b[12:14].copy()
                                 for _, b in setup.run(self._pass_progress(0)).blocks())
            noise = _Noise(params.snr_db, power, copy.deepcopy(setup.noise_rng))
        for _, block in setup.run(self._pass_progress(self.passes - 1)).blocks():
            casing = block[12:14]
            if noise is not None:
                casing = noise.add(casing)
            yield np.ascontiguousarray(casing[[r - 12 for r in rows]])


def simulate_stream(bearing: BearingGeometry, condition: OperatingCondition,
                    defect: LocalizedDefect | Sequence[LocalizedDefect] | None = None, *,
                    duration: float, fs: float, params: ModelParameters | None = None,
                    rng: np.random.Generator | int | None = None,
                    progress: Callable[[int, int], None] | None = None,
                    channels: tuple[str, ...] = ("x", "y"),
                    speed: SpeedProfile | None = None) -> SimulationStream:
    """Prepare a simulation whose casing channels are produced block by block.

    The same inputs as :func:`simulate` (checked here, before any integration);
    the memory does not grow with ``duration``: the kernel's buffer (about 14 MB),
    one decimated block and a window of the slip grid. ``cmtool.io.write_stream``
    writes the blocks to a file as they come.

    Parameters
    ----------
    bearing, condition, defect, duration, fs, params, rng, progress, speed
        As for :func:`simulate` (``progress`` is called by :meth:`SimulationStream.blocks`;
        with sensor noise it counts both of its runs, to a total of ``2 n_samples``).
    channels : tuple of {'x', 'y'}, optional
        Casing directions to produce, as in :meth:`SimulationResult.to_recording`.

    Returns
    -------
    SimulationStream

    Examples
    --------
    >>> from cmtool import OperatingCondition, example_bearing
    >>> cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    >>> stream = simulate_stream(example_bearing(), cond, duration=0.05, fs=20000, rng=1)
    >>> whole = simulate(example_bearing(), cond, duration=0.05, fs=20000, rng=1)
    >>> blocks = np.concatenate(list(stream.blocks()), axis=1)
    >>> print(stream.n_samples, np.array_equal(blocks, whole.casing_acceleration))
    1000 True
    """
    check_callback("progress", progress, "progress(done, total)")
    if isinstance(rng, np.random.Generator):  # blocks() runs again: keep the caller's intact
        rng = copy.deepcopy(rng)
    setup = _setup(bearing, condition, defect, duration=duration, fs=fs, params=params,
                   rng=rng, speed=speed)
    rows = casing_rows(channels)
    truth = simulation_truth(setup.bearing, setup.condition, setup.params, setup.defects,
                             seed=setup.seed, n_samples=setup.n_out, fs=setup.fs,
                             time_step=setup.dt, speed=setup.speed)
    template = casing_recording(np.zeros((len(rows), 1)), setup.fs, setup.bearing,
                                setup.condition, setup.params, rows, truth, speed=setup.speed)
    return SimulationStream(template=template, n_samples=setup.n_out, time_step=setup.dt,
                            _setup=setup, _rows=tuple(rows), _progress=progress)
