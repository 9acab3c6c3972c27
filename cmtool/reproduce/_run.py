"""Run a reproduction: the simulations, then Table 2, the sweeps and the claims."""

from __future__ import annotations

import datetime
import logging
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import __version__
from .._engines import local_workers
from .._validation import check_callback, check_int
from ..bearing import fault_frequencies
from ..model import LocalizedDefect
from ._claims import build_claims, build_table2
from ._config import SENSES, ReproduceConfig
from ._results import LOCATIONS, FaultCase, ReproductionResult, SRSweep
from ._simulations import Task, condition_of, run_tasks

__all__ = ["physics_notes", "run_reproduction"]

logger = logging.getLogger(__name__)


def _tasks(config: ReproduceConfig) -> dict[str, list[Task]]:
    groups: dict[str, list[Task]] = {"cases": [], "width": [], "load": [], "check": []}
    index = 0

    def add(group: str, *args: Any, **kwargs: Any) -> None:
        nonlocal index
        groups[group].append(Task(index, *args, **kwargs))
        index += 1

    for sense in SENSES:
        for location in LOCATIONS:
            add("cases", location, sense, config.validation_width, config.validation_load,
                config.validation_duration, detail=True)
    for sense in SENSES:
        add("width", "none", sense, 0.0, config.sweep_load, config.sweep_duration)
        for location in LOCATIONS:
            for width in config.widths:
                add("width", location, sense, width, config.sweep_load, config.sweep_duration)
    for sense in SENSES:
        for load in config.loads:
            add("load", "none", sense, 0.0, load, config.sweep_duration)
        for location in LOCATIONS:
            for load in config.loads:
                add("load", location, sense, config.sweep_width, load, config.sweep_duration)
    # Convergence of SR with the simulated length: the widest defect at twice the length.
    for sense in SENSES:
        for location in LOCATIONS:
            add("check", location, sense, config.widths[-1], config.sweep_load,
                2.0 * config.sweep_duration)
    return groups


def _case(config: ReproduceConfig, task: Task, out: dict[str, Any]) -> FaultCase:
    cond = condition_of(config, task.sense, task.load)
    return FaultCase(
        location=task.location, sense=task.sense, inner_hz=cond.inner_race_hz,
        outer_hz=cond.outer_race_hz, load=task.load, width=task.width,
        f_kinematic=out["f_fault"], f_modulation=out["f_modulation"],
        tolerance=out["tolerance"], peak_freq=out["peak_freq"],
        peak_amplitude=out["peak_amplitude"], df=out["df"],
        harmonic_freqs=out["harmonic_freqs"], harmonic_amplitudes=out["harmonic_amplitudes"],
        harmonic_snr=out["harmonic_snr"], largest_freq=out["largest_freq"],
        largest_amplitude=out["largest_amplitude"], sr=out["sr"],
        spectrum_freqs=out["spectrum_freqs"], spectrum_amplitude=out["spectrum_amplitude"],
        time=out["time"], signal=out["signal"],
    )


def _sweep(variable: str, values: tuple[float, ...], fixed: float, tasks: list[Task],
           outs: list[dict[str, Any]]) -> SRSweep:
    sr: dict[tuple[str, str], list[float]] = {}
    healthy: dict[str, list[float]] = {}
    n_loaded: dict[str, list[float]] = {}
    max_load: dict[str, list[float]] = {}
    for task, out in zip(tasks, outs, strict=True):
        if task.location == "none":
            healthy.setdefault(task.sense, []).append(out["sr"])
            n_loaded.setdefault(task.sense, []).append(out["n_loaded"])
            max_load.setdefault(task.sense, []).append(out["max_element_load"])
        else:
            sr.setdefault((task.location, task.sense), []).append(out["sr"])
    n = len(values)
    for sense in healthy:  # the width sweep has one healthy signal per sense
        for d in (healthy, n_loaded, max_load):
            if len(d[sense]) == 1:
                d[sense] = d[sense] * n
    return SRSweep(variable=variable, values=np.array(values), sr=sr, healthy=healthy,
                   fixed=fixed, n_loaded=n_loaded, max_element_load=max_load)


def physics_notes(config: ReproduceConfig, width_sweep: SRSweep,
                  natural_frequencies: tuple[float, ...]) -> dict[str, Any]:
    """Numbers that the claims table quotes to explain what the model gives.

    Parameters
    ----------
    config : ReproduceConfig
    width_sweep : SRSweep
        Its ``max_element_load`` gives the static load of the most loaded roller.
    natural_frequencies : tuple of float
        Linearised natural frequencies at the sweep load [Hz].

    Returns
    -------
    dict
        ``roller_compression_m``, ``unload_width_mm`` and ``load_zone_hz`` (per
        sense), ``contact_mode_hz``, ``passage_periods`` and ``impact_rate`` (per
        ``(location, sense)``), ``contact_stiffness`` and ``hertz_exponent``.
    """
    bearing, params = config.bearing, config.params
    k = params.stiffness_for(bearing)
    n = params.exponent_for(bearing)
    r = 0.5 * bearing.element_diameter
    compression, unload = {}, {}
    for sense in SENSES:
        q_max = float(width_sweep.max_element_load[sense][0])
        delta = (q_max / k) ** (1.0 / n)
        compression[sense] = delta
        unload[sense] = 2.0e3 * math.sqrt(max(r * r - (r - delta) ** 2, 0.0))
    f_mode = float(max(natural_frequencies))
    step = float(np.min(np.diff(config.widths)))
    periods, rates, load_zone = {}, {}, {}
    for sense in SENSES:
        ff = fault_frequencies(bearing, condition_of(config, sense, config.sweep_load))
        load_zone[sense] = ff.load_zone
        for location in LOCATIONS:
            line = ff.of(location)
            rates[(location, sense)] = line
            angle = LocalizedDefect(location=location, width=step).angular_width(bearing)
            rel_rate = 2.0 * math.pi * line / bearing.n_elements  # roller relative to race
            periods[(location, sense)] = angle / rel_rate * f_mode
    return {"roller_compression_m": compression, "unload_width_mm": unload,
            "contact_mode_hz": f_mode, "load_zone_hz": load_zone, "passage_periods": periods,
            "impact_rate": rates,
            "contact_stiffness": k, "hertz_exponent": n}


def run_reproduction(config: ReproduceConfig | None = None, *, workers: int = 2,
                     progress: Callable[[int, int], None] | None = None
                     ) -> ReproductionResult:
    """Simulate the seed paper's validation cases and sweeps and check its claims.

    Parameters
    ----------
    config : ReproduceConfig or None, optional
        What to simulate; None for :meth:`ReproduceConfig.full`.
    workers : int, optional
        Worker processes (default 2), at most one per simulation and two per CPU
        (the report gives the number used); 1 runs everything in this process.
    progress : callable or None, optional
        Called as ``progress(done, total)`` in simulations.

    Returns
    -------
    ReproductionResult

    Examples
    --------
    >>> cfg = ReproduceConfig.quick(widths=(0.5e-3, 1e-3), loads=(200.0, 400.0),
    ...                             validation_duration=1.0, sweep_duration=0.2)
    >>> res = run_reproduction(cfg, workers=1)
    >>> row = res.table2[1]  # co-rotation, outer race
    >>> print(row.location, round(row.kinematic, 2), abs(row.simulated_error) < 0.01)
    outer_race 33.55 True
    """
    config = ReproduceConfig.full() if config is None else config
    if not isinstance(config, ReproduceConfig):
        raise TypeError(f"config must be a ReproduceConfig, got {type(config).__name__}")
    workers = check_int("workers", workers, minimum=1)
    check_callback("progress", progress, "progress(done, total)")
    started = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    t0 = time.perf_counter()
    groups = _tasks(config)
    # Longest simulations first, so that the two workers finish together.
    tasks = sorted((t for g in groups.values() for t in g), key=lambda t: -t.duration)
    # workers=1000 started 1000 processes for 54 simulations
    workers = local_workers(workers, len(tasks))
    logger.info("reproduce: %d simulations on %d worker(s)", len(tasks), workers)
    outs = {o["index"]: o for o in run_tasks(config, tasks, workers=workers,
                                             progress=progress)}
    cases = tuple(_case(config, t, outs[t.index]) for t in groups["cases"])
    width_sweep = _sweep("width", config.widths, config.sweep_load, groups["width"],
                         [outs[t.index] for t in groups["width"]])
    load_sweep = _sweep("load", config.loads, config.sweep_width, groups["load"],
                        [outs[t.index] for t in groups["load"]])
    healthy_width = next(t for t in groups["width"] if t.location == "none")
    notes = physics_notes(config, width_sweep,
                          outs[healthy_width.index]["natural_frequencies"])
    notes["time_step"] = outs[groups["cases"][0].index]["time_step"]
    last = len(config.widths) - 1
    notes["sr_convergence"] = {
        (t.location, t.sense): outs[t.index]["sr"] / width_sweep.sr[(t.location, t.sense)][last]
        - 1.0 for t in groups["check"]}
    kinematic, simulated = {}, {}
    for c in cases:
        kinematic[(c.sense, c.location)] = c.f_kinematic
        simulated[(c.sense, c.location)] = c.peak_freq
    table2 = build_table2(kinematic, simulated)
    claims = build_claims(cases, table2, width_sweep, load_sweep, notes)
    run_time = time.perf_counter() - t0
    logger.info("reproduce: done in %.1f s", run_time)
    return ReproductionResult(config=config, cases=cases, table2=table2,
                              width_sweep=width_sweep, load_sweep=load_sweep, claims=claims,
                              notes=notes, run_time=run_time, n_simulations=len(tasks),
                              workers=workers, version=__version__, started=started)
