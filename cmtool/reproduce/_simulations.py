"""The simulations of a reproduction, one task per signal, run on a process pool."""

from __future__ import annotations

import logging
import multiprocessing
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..bearing import FaultType, OperatingCondition, fault_frequencies
from ..dsp import envelope_spectrum, harmonic_family, sqrt_amplitude
from ..model import LocalizedDefect, simulate
from ._config import ReproduceConfig

__all__ = ["Task", "run_tasks", "seed_for"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class Task:
    """One simulation: a defect (or none) at one operating point.

    ``detail`` asks for the time signal, the envelope spectrum and the harmonic
    family (the validation cases); otherwise only the SR amplitude is returned.
    """

    index: int
    location: str  # 'inner_race', 'outer_race' or 'none'
    sense: str  # 'co' or 'counter'
    width: float  # [m], ignored for 'none'
    load: float  # [N]
    duration: float  # [s]
    detail: bool = False


def seed_for(root: int, index: int) -> int:
    """Return the seed of simulation ``index``, derived from the root seed.

    Examples
    --------
    >>> seed_for(1, 0) == seed_for(1, 0), seed_for(1, 0) == seed_for(1, 1)
    (True, False)
    """
    state = np.random.SeedSequence([root, index]).generate_state(1, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))


def condition_of(config: ReproduceConfig, sense: str, load: float) -> OperatingCondition:
    """Return the operating condition of a task."""
    return OperatingCondition.from_rpm(config.inner_rpm, config.outer_rpm_for(sense),
                                       radial_load=load)


def peak_tolerance(f_fault: float, f_modulation: float) -> float:
    """Half width of the search for the fault line around its kinematic value [Hz].

    5 % of the line, but less than half the sideband spacing (the modulation
    frequency), so that the window can never hold a sideband: the model's
    sidebands are about as strong as the line itself (``model-notes``).

    Examples
    --------
    >>> print(round(peak_tolerance(145.376, 10.417), 3), round(peak_tolerance(33.5, 10.4), 3))
    4.167 1.675
    """
    tol = 0.05 * f_fault
    if f_modulation > 0.0:
        tol = min(tol, 0.4 * f_modulation)
    return tol


def run_task(config: ReproduceConfig, task: Task) -> dict[str, Any]:
    """Simulate one task and return its measurements (plain, picklable values)."""
    bearing = config.bearing
    condition = condition_of(config, task.sense, task.load)
    ff = fault_frequencies(bearing, condition)
    defect = None
    if task.location != FaultType.NONE.value:
        defect = LocalizedDefect(location=task.location, width=task.width,
                                 depth=config.defect_depth)
    res = simulate(bearing, condition, defect, duration=task.duration, fs=config.fs,
                   params=config.params, rng=seed_for(config.seed, task.index))
    skip = int(round(config.settle * config.fs))
    x = np.asarray(res.casing_acceleration[config.channel_index, skip:], dtype=float)
    out: dict[str, Any] = {
        "index": task.index,
        "sr": float(sqrt_amplitude(x)),
        "time_step": res.time_step,
        "max_element_load": float(res.static.max_load),
        "n_loaded": int(res.static.n_loaded),
        "natural_frequencies": tuple(float(f) for f in res.static.natural_frequencies),
    }
    if not task.detail or defect is None:
        return out
    f_fault = ff.of(defect.location)
    f_mod = ff.modulation(defect.location)
    spec = envelope_spectrum(x, config.fs, squared=False)
    tol = peak_tolerance(f_fault, f_mod)
    peak = spec.peak_near(f_fault, tol)
    fam = harmonic_family(spec, f_fault, n_harmonics=config.n_harmonics, tol=tol)
    fmax = (config.n_harmonics + 1.5) * f_fault
    keep = spec.freqs <= fmax
    above = spec.freqs >= 1.0  # the largest line, leaving out the DC bins
    big = int(np.argmax(np.where(above & keep, spec.amplitude, -np.inf)))
    n_time = int(round(config.time_window * config.fs))
    out.update({
        "f_fault": f_fault,
        "f_modulation": f_mod,
        "tolerance": tol,
        "peak_freq": peak.freq,
        "peak_amplitude": peak.amplitude,
        "df": spec.df,
        "harmonic_freqs": tuple(float(line.peak.freq) for line in fam.harmonics),
        "harmonic_amplitudes": tuple(float(a) for a in fam.amplitudes),
        "harmonic_snr": tuple(float(s) for s in fam.snr),
        "largest_freq": float(spec.freqs[big]),
        "largest_amplitude": float(spec.amplitude[big]),
        "spectrum_freqs": np.array(spec.freqs[keep]),
        "spectrum_amplitude": np.array(spec.amplitude[keep]),
        "time": np.arange(n_time) / config.fs + skip / config.fs,
        "signal": np.array(x[:n_time]),
    })
    return out


def _context() -> multiprocessing.context.BaseContext:
    """Return the start method of the workers: fork where safe, else spawn.

    Fork (POSIX, no other thread alive) starts the workers in milliseconds with
    the compiled kernel loaded; spawn starts a fresh interpreter per worker (a
    few seconds of imports) and is always safe.
    """
    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def run_tasks(config: ReproduceConfig, tasks: Sequence[Task], *, workers: int = 2,
              progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """Run ``tasks`` on ``workers`` processes (in this process for 1); keep their order.

    With the spawn start method (where fork is unavailable or unsafe) a script
    that calls this needs the usual ``if __name__ == "__main__":`` guard.
    """
    total = len(tasks)
    results: list[dict[str, Any] | None] = [None] * total
    done = 0
    if workers == 1:
        if progress is not None:
            progress(0, total)
        for i, task in enumerate(tasks):
            results[i] = run_task(config, task)
            done += 1
            if progress is not None:
                progress(done, total)
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=_context()) as pool:
            futures = {pool.submit(run_task, config, task): i for i, task in enumerate(tasks)}
            # Only now (workers started): a progress bar may start a monitor thread.
            if progress is not None:
                progress(0, total)
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                done += 1
                if progress is not None:
                    progress(done, total)
    logger.info("reproduce: %d simulations done on %d worker(s)", total, workers)
    return [r for r in results if r is not None]
