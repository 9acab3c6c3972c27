"""Run-ups and run-downs of two spools: the order-tracked diagnosis against the constant-speed one.

Usage (from the repository root)::

    python bench/bench_runup.py                 # 3 cases per rotation x class x direction
    python bench/bench_runup.py --per-cell 5 --generator model
    python bench/bench_runup.py --dev           # the development seeds
    python bench/bench_runup.py --speed         # 10 s, 2 ch, 51.2 kHz run-up on one core

Each case: both spools ramp from 40 % to 100 % of their top speeds in 10 s,
each at its own rate (the outer spool reaches its top at a random time and
holds it), or the same backwards (a run-down); co-rotation, counter-rotation
or a stationary outer race; a healthy bearing or an inner-race, outer-race or
element defect; the literature generator of :mod:`cmtool.synth`
(``--generator impulses``) or the project's dynamic model simulating the
run-up (``--generator model``: its casing acceleration, transfer path off,
as in ``bench/robustness.py``), through a randomised measurement chain
(:meth:`cmtool.synth.MeasurementChain.random`). The recording carries its
speed profile, as a file with ``/speed`` does.

Printed beside the order-tracked diagnosis: the same recordings diagnosed
as if the speed were constant at its mean (what a file without ``/speed``
gets), and the textbook envelope analysis (``bench/baseline.py``) at the
mean speed.

Seeds from 7,700,000 (impulses) and 7,800,000 (model) on (``SEEDS``): used
nowhere else. The development of the order tracking looked at other draws of
the impulse generator; the model's run-ups were added after it was done.
``--dev`` draws the same cases from the development seeds (``DEV_SEEDS``:
7,300,000 and 7,400,000), on which the order tracking's constants are
measured (``docs/diagnosis.md``, "Constants").
"""

from __future__ import annotations

import os
import sys

if "--speed" in sys.argv:  # one core, set before numpy loads
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")

import argparse
import itertools
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import baseline

from cmtool import Channel, Recording, get_bearing
from cmtool.diagnose import diagnose
from cmtool.speed import SpeedProfile
from cmtool.synth import MeasurementChain, impulse_signal

import tables

SEEDS = {"impulses": 7_700_000, "model": 7_800_000}
DEV_SEEDS = {"impulses": 7_300_000, "model": 7_400_000}
SEED = SEEDS["impulses"]
ROTATIONS = ("co_rotation", "counter_rotation", "stationary_outer")
CLASSES = ("healthy", "inner_race", "outer_race", "rolling_element")
DIRECTIONS = ("up", "down")
DURATION = 10.0


@dataclass(frozen=True, slots=True)
class RunUp:
    """One run-up case, fully determined by its seed."""

    rotation: str
    fault: str
    direction: str
    seed: int
    generator: str = "impulses"


def cases(per_cell: int, generator: str = "impulses", first_seed: int | None = None
          ) -> list[RunUp]:
    out = []
    base = SEEDS[generator] if first_seed is None else first_seed
    for i, (rot, fault, way) in enumerate(itertools.product(ROTATIONS, CLASSES, DIRECTIONS)):
        out.extend(RunUp(rot, fault, way, base + 1000 * i + j, generator)
                   for j in range(per_cell))
    return out


def profile(case: RunUp, g: np.random.Generator) -> SpeedProfile:
    """Both spools from 40 % to 100 %, each at its own rate (or backwards)."""
    top_i = g.uniform(1500.0, 3000.0) / 60.0
    ratio = g.uniform(0.2, 0.8)
    top_o = {"co_rotation": ratio, "counter_rotation": -ratio,
             "stationary_outer": 0.0}[case.rotation] * top_i
    # when the outer spool is at its top; in co-rotation late enough that it stays below 95 %
    # of the inner spool's speed (the races never turn together: no fault line at 0 Hz)
    earliest = (ratio / 0.95 - 0.4) / 0.6 * DURATION if case.rotation == "co_rotation" else 0.0
    t_o = g.uniform(max(4.0, earliest), DURATION)
    times = np.array([0.0, t_o, DURATION])
    fi = np.interp(times, [0.0, DURATION], [0.4 * top_i, top_i])
    fo = np.interp(times, [0.0, t_o, DURATION], [0.4 * top_o, top_o, top_o])
    if case.direction == "down":
        times, fi, fo = DURATION - times[::-1], fi[::-1], fo[::-1]
    return SpeedProfile(times=times, inner_race_hz=fi, outer_race_hz=fo)


def recording(case: RunUp, *, fs: float | None = None, channels: int = 1) -> Recording:
    g = np.random.default_rng(case.seed)
    bearing = get_bearing(str(g.choice(["skf-6205", "nu1004"])))
    speed = profile(case, g)
    fs = fs or float(g.choice([25_600.0, 48_000.0, 51_200.0]))
    width = float(np.exp(g.uniform(np.log(0.1e-3), np.log(2e-3))))
    slip = 0.0 if g.random() < 0.2 else float(g.uniform(0.0, 0.02))
    if case.generator == "model":
        from cmtool import OperatingCondition
        from cmtool.model import LocalizedDefect, ModelParameters, simulate

        defect = None if case.fault == "healthy" else LocalizedDefect(
            location=case.fault, width=width, position=float(g.uniform(0, 2 * np.pi)))
        sim = simulate(bearing, OperatingCondition(inner_race_hz=0.0,
                                                   radial_load=float(g.uniform(100, 500))),
                       defect, duration=DURATION, fs=fs, speed=speed, rng=case.seed + 1,
                       params=ModelParameters(slip=slip, transfer_path=False, snr_db=None))
        src = np.asarray(sim.casing_acceleration[0], dtype=np.float64)
    else:
        src = impulse_signal(bearing, speed, case.fault, fs=fs, duration=DURATION, width=width,
                             slip=slip, load_extent=float(g.uniform(0.3, 0.5)),
                             entry_ratio=float(g.uniform(0.2, 0.6)),
                             defect_angle=float(g.uniform(-0.5, 0.5)), rng=case.seed + 1)
    rows, unit = [], "m/s^2"
    for k in range(channels):
        chain = MeasurementChain.random(np.random.default_rng(case.seed + 10 + k), fs)
        unit = chain.unit if k == 0 else unit
        rows.append(replace(chain, unit=unit).apply(src, fs, speed, rng=case.seed + 20 + k))
    return Recording(data=np.stack(rows), fs=fs, bearing=bearing, speed=speed,
                     channels=[Channel(name=f"acc{k}", unit=unit) for k in range(channels)])


def at_mean(rec: Recording) -> Recording:
    """The recording as a file without ``/speed`` has it: the mean speeds only."""
    return Recording(data=rec.data, fs=rec.fs, channels=rec.channels, bearing=rec.bearing,
                     condition=rec.condition)


def _run(case: RunUp) -> tables.Outcome:
    rec = recording(case)
    tracked, dt = tables.timed(diagnose, rec)
    mean = at_mean(rec)
    return tables.Outcome(
        key={"rotation": case.rotation, "direction": case.direction, "seed": case.seed},
        truth=case.fault, cmtool=str(tracked.fault), baseline=baseline.textbook_diagnose(mean),
        seconds=dt, extra={"constant": str(diagnose(mean).fault)})


def bench_accuracy(per_cell: int, generator: str, first_seed: int | None = None) -> bool:
    t0 = time.perf_counter()
    outs = tables.run_parallel(_run, cases(per_cell, generator, first_seed))
    base = SEEDS[generator] if first_seed is None else first_seed
    print(f"## Run-ups, generator '{generator}' ({len(outs)} recordings of 10 s, seeds from "
          f"{base:_}, {time.perf_counter() - t0:.0f} s)\n")
    as_constant = [tables.Outcome(key=o.key, truth=o.truth, cmtool=o.extra["constant"],
                                  baseline=o.baseline) for o in outs]
    for title, by in (("rotation", lambda o: o.key["rotation"]), ("class", lambda o: o.truth),
                      ("direction", lambda o: o.key["direction"])):
        print("order-tracked (cmtool) and textbook at the mean speed:")
        print(tables.grouped(outs, by, title), end="\n\n")
        print("cmtool at the mean speed, as if constant:")
        print(tables.grouped(as_constant, by, title), end="\n\n")
    print(tables.confusion(outs))
    right = sum(o.cmtool == o.truth for o in outs)
    alarms = sum(o.truth == "healthy" and o.cmtool not in ("healthy", "inconclusive")
                 for o in outs)
    ok = right >= 0.95 * len(outs) and alarms == 0
    print(f"\n  target >= 95 % right ({100 * right / len(outs):.1f} %) and no healthy "
          f"recording called faulty ({alarms}): {'met' if ok else 'MISSED'}")
    return ok


def bench_speed(repeats: int = 5) -> bool:
    rec = recording(RunUp("counter_rotation", "outer_race", "up", SEED - 1), fs=51_200.0,
                    channels=2)
    res, first = tables.timed(diagnose, rec)
    cpu = []
    for _ in range(repeats):
        c0 = time.process_time()
        diagnose(rec)
        cpu.append(time.process_time() - c0)
    med = float(np.median(cpu))
    mean = at_mean(rec)
    c0 = time.process_time()
    diagnose(mean)
    const = time.process_time() - c0
    print(f"\n## Speed (one core; load average {os.getloadavg()[0]:.1f})\n\norder tracking and "
          f"diagnosis of a 10 s, 2 ch, 51.2 kHz run-up: median CPU {med:.3f} s over {repeats} "
          f"(first call {first:.2f} s wall), verdict {res.fault}; the same at constant speed "
          f"{const:.3f} s")
    ok = med <= 0.6
    print(f"  target <= 0.6 s: {'met' if ok else 'MISSED'}")
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-cell", type=int, default=3)
    ap.add_argument("--generator", choices=("impulses", "model"), action="append")
    ap.add_argument("--first-seed", type=int, default=None,
                    help="other draws of the same kind (default: SEEDS)")
    ap.add_argument("--dev", action="store_true", help="the development seeds (DEV_SEEDS)")
    ap.add_argument("--speed", action="store_true", help="only the speed figure")
    a = ap.parse_args(argv)
    if a.speed:
        return 0 if bench_speed() else 1
    if a.dev and a.first_seed is not None:
        ap.error("--dev and --first-seed both choose the seeds: give one")
    ok = [bench_accuracy(a.per_cell, g, DEV_SEEDS[g] if a.dev else a.first_seed)
          for g in a.generator or ("impulses", "model")]
    return 0 if all(ok) else 1


if __name__ == "__main__":
    raise SystemExit(main())
