"""Robustness cases: recordings the diagnosis was not built on.

Two generators, each through a randomised measurement chain
(:meth:`cmtool.synth.MeasurementChain.random`: 1-3 structural resonances
between 1 and 20 kHz with 1-10 % damping, shaft harmonics up to 10x, a gear
mesh with sidebands, 50/60 Hz mains and harmonics, white or pink noise at
-5 to +20 dB, gain 1e-2 to 1e2 in g or m/s^2, each race speed reported up
to 0.5 % off):

- ``'model'``: the project's dynamic model (:func:`cmtool.model.simulate`,
  casing channel along the load, its own casing path switched off: the
  chain's resonances are the path), random slip 0-2 % (exactly 0 in a fifth
  of the cases);
- ``'impulses'``: the phenomenological generator of :mod:`cmtool.synth`
  (impulse trains from the kinematics, written from the literature, not
  from the model), renewal jitter 0-2 % (exactly 0 in a fifth).

A case is a seed: everything (speeds, load, width, fs, length, chain) is
drawn from it. The seeds of this benchmark (``SEEDS``) are used nowhere
else: not by any test, calibration or tuning. Development looked only at
``DEV_SEEDS`` (the same draws from other seeds).

Every recording is what a measured file holds: one channel named ``acc0``,
no metadata, no processing history, no truth.

:func:`load_zone_side` tells, for the model's outer-race defects on a
stationary outer race, whether the defect lies in the static load zone: one
outside it is never struck by a loaded element, and the benchmark prints
those cases apart.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from cmtool import OperatingCondition, fault_frequencies, get_bearing
from cmtool.synth import MeasurementChain, impulse_signal

ROTATIONS = ("co_rotation", "counter_rotation", "stationary_outer")
LENGTHS = (1.0, 2.0, 4.0, 10.0, 30.0)
CLASSES = ("healthy", "inner_race", "outer_race", "rolling_element")
SAMPLE_RATES = (12_000.0, 20_000.0, 25_600.0, 48_000.0, 51_200.0, 100_000.0)
SEEDS = {"model": 7_500_000, "impulses": 7_600_000}
DEV_SEEDS = {"model": 7_100_000, "impulses": 7_200_000}
BEARINGS = {"model": ("nu1004",), "impulses": ("nu1004", "skf-6205")}


@dataclass(frozen=True, slots=True)
class Case:
    """One robustness recording, fully determined by its seed."""

    generator: str
    rotation: str
    length: float
    fault: str
    seed: int
    bearing: str
    inner_rpm: float
    outer_rpm: float
    load_n: float
    width_mm: float
    slip: float
    fs: float


def _draw(generator: str, rotation: str, length: float, fault: str, seed: int) -> Case:
    g = np.random.default_rng(seed)
    bearing = str(g.choice(BEARINGS[generator]))
    inner = float(g.uniform(600.0, 3000.0))
    ratio = float(g.uniform(0.2, 0.8))
    outer = {"co_rotation": ratio, "counter_rotation": -ratio, "stationary_outer": 0.0}[rotation]
    outer *= inner
    load = float(g.uniform(100.0, 500.0))
    width = float(math.exp(g.uniform(math.log(0.1), math.log(2.0))))
    slip = 0.0 if g.random() < 0.2 else float(g.uniform(0.0, 0.02))
    ff = fault_frequencies(get_bearing(bearing), OperatingCondition.from_rpm(inner, outer))
    need = 2.2 * 9.0 * max(ff.bpfi, ff.bpfo, ff.two_bsf)  # room for 5 harmonics above a band
    rates = [f for f in SAMPLE_RATES if f >= need] or [SAMPLE_RATES[-1]]
    fs = float(g.choice(rates))
    return Case(generator, rotation, length, fault, seed, bearing, inner, outer, load,
                width if fault != "healthy" else 0.0, slip, fs)


def cases(generator: str, per_cell: int, *, dev: bool = False) -> list[Case]:
    """``per_cell`` cases for every rotation x length x class, seeded from ``SEEDS``."""
    out = []
    base = (DEV_SEEDS if dev else SEEDS)[generator]
    for i, (rot, length, fault) in enumerate(itertools.product(ROTATIONS, LENGTHS, CLASSES)):
        for j in range(per_cell):
            out.append(_draw(generator, rot, length, fault, base + 1000 * i + j))
    return out


def _chain_draws(case: Case) -> tuple[MeasurementChain, np.random.Generator]:
    # the chain is drawn first; what a generator draws next comes from the same stream
    g = np.random.default_rng(case.seed + 1)
    return MeasurementChain.random(g, case.fs), g


def recording(case: Case):
    """The measured recording of a case (and nothing the measurement would not have)."""
    bearing = get_bearing(case.bearing)
    cond = OperatingCondition.from_rpm(case.inner_rpm, case.outer_rpm, radial_load=case.load_n)
    chain, g = _chain_draws(case)
    if case.generator == "model":
        from cmtool.model import simulate

        sim = simulate(bearing, cond, _defect(case, g), duration=case.length, fs=case.fs,
                       params=_model_params(case), rng=case.seed + 2)
        source = np.asarray(sim.casing_acceleration[0], dtype=np.float64)
    else:
        source = impulse_signal(bearing, cond, case.fault, fs=case.fs, duration=case.length,
                                width=case.width_mm * 1e-3 if case.width_mm else 0.5e-3,
                                slip=case.slip, load_extent=float(g.uniform(0.3, 0.5)),
                                entry_ratio=float(g.uniform(0.2, 0.6)),
                                defect_angle=float(g.uniform(-0.5, 0.5)), rng=case.seed + 2)
    return chain.recording(source, case.fs, bearing, cond, rng=case.seed + 3)


def chain(case: Case) -> MeasurementChain:
    """The measurement chain of a case (the one :func:`recording` draws)."""
    return _chain_draws(case)[0]


def _model_params(case: Case):
    from cmtool.model import ModelParameters

    return ModelParameters(slip=case.slip, transfer_path=False, snr_db=None)


def _defect(case: Case, g: np.random.Generator):
    from cmtool.model import LocalizedDefect

    return (None if case.fault == "healthy" else
            LocalizedDefect(location=case.fault, width=case.width_mm * 1e-3,
                            position=float(g.uniform(0, 2 * math.pi))))


def load_zone_side(case: Case) -> str | None:
    """Whether a model case's outer-race defect on a stationary outer race is ever loaded.

    Such a defect stays where it was drawn; an element strikes it under load
    only inside the static load zone, ``|theta| < psi`` from the load. ``psi``
    follows from the two most loaded elements of the static solution and the
    Hertz law (``Q ~ (u cos theta - e)^n``). Returns ``'inside'`` when any part
    of the defect lies in the zone, ``'outside'`` when none does, None for
    every other case (a defect that turns passes through the zone).
    """
    if (case.generator != "model" or case.fault != "outer_race"
            or case.rotation != "stationary_outer"):
        return None
    from cmtool.model import static_load_distribution

    bearing = get_bearing(case.bearing)
    defect = _defect(case, _chain_draws(case)[1])
    params = _model_params(case)
    cond = OperatingCondition.from_rpm(case.inner_rpm, case.outer_rpm, radial_load=case.load_n)
    st = static_load_distribution(bearing, cond, params=params)
    rel = np.angle(np.exp(1j * (st.element_angles - params.load_angle)))
    # the most loaded element and the next one at another angle from the load: two
    # deflections u cos(theta) - e give u and e
    order = np.argsort(st.element_loads)[::-1]
    j0 = order[0]
    j1 = next(j for j in order[1:] if abs(math.cos(rel[j]) - math.cos(rel[j0])) > 1e-6)
    rho = (st.element_loads[j1] / st.element_loads[j0]) ** (1.0 / bearing.hertz_exponent)
    c0, c1 = math.cos(rel[j0]), math.cos(rel[j1])
    psi = math.acos(float(np.clip((c1 - rho * c0) / (1.0 - rho), -1.0, 1.0)))
    span = defect.position + np.linspace(0.0, defect.angular_width(bearing), 16)
    inside = np.abs(np.angle(np.exp(1j * (span - params.load_angle)))) < psi
    return "inside" if inside.any() else "outside"
