"""One dataset sample through the dynamic model: spec values in, signals out."""

from __future__ import annotations

import math
from typing import Any

from ..bearing import BearingGeometry, FaultType, OperatingCondition
from ._spec import Sample

__all__ = ["model_inputs", "simulate_sample"]


def model_inputs(sample: Sample, bearing: BearingGeometry,
                 duration: float | None = None) -> tuple[Any, ...]:
    """Return ``(condition, defect, params)`` of ``sample`` for :func:`cmtool.model.simulate`.

    Building them runs the model's own checks, so a sample that the model
    would reject fails here, before any simulation; with ``duration`` [s] that
    of the rolling too (a faulty sample needs at least one element pass over the
    signal; a healthy one any relative speed but zero).
    """
    from ..model import LocalizedDefect, ModelParameters
    from ..model._limits import check_race_speeds, check_rolling

    condition = OperatingCondition.from_rpm(sample.inner_rpm, sample.outer_rpm,
                                            radial_load=sample.load_n)
    check_race_speeds(bearing, condition.inner_race_hz, condition.outer_race_hz)
    check_rolling(condition, bearing, duration,
                  defective=sample.fault_type != FaultType.NONE)
    defect = None
    if sample.fault_type != FaultType.NONE:
        defect = LocalizedDefect(
            location=FaultType(sample.fault_type),
            width=sample.fault_size_mm * 1e-3,
            depth=sample.fault_depth_mm * 1e-3,
            position=math.radians(sample.fault_position_deg),
        )
        defect.check(bearing)
    snr = None if math.isinf(sample.snr_db) else sample.snr_db
    params = ModelParameters(slip=sample.slip, transfer_frequency=sample.resonance_hz,
                             transfer_damping=sample.resonance_damping, snr_db=snr)
    params.stiffness_for(bearing)  # a roller bearing needs its roller length
    return condition, defect, params


def simulate_sample(sample: Sample, bearing: BearingGeometry, *, duration: float,
                    fs: float) -> Any:
    """Simulate ``sample`` and return its :class:`~cmtool.Recording`.

    The sample's seed, given to the model as ``rng`` (which it normalises with
    ``np.random.default_rng``), drives everything random in the model, so the
    result depends on the sample alone.
    """
    from ..model import simulate

    condition, defect, params = model_inputs(sample, bearing, duration)
    result = simulate(bearing, condition, defect, duration=duration, fs=fs, params=params,
                      rng=sample.seed)
    return result.to_recording()
