"""The dynamic model's envelope spectrum of the diagnosed fault, for the plot.

The model (:mod:`cmtool.model`) is simulated for the recording's bearing, race
speeds and load, with the diagnosed defect at the estimated width (0.5 mm
when none was estimated), and its casing signal is read like a measurement:
every band of the tree, the band where the fault's family is strongest, the
squared-envelope spectrum over its floor. Its transfer path is the model's,
not the machine's, so only the pattern compares: which harmonics and
sidebands stand out and how they fall off. The model never enters the
decision.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from .._validation import check_positive, invalid
from ..bearing import BearingGeometry, OperatingCondition, fault_frequencies
from ..dsp._common import array_cache
from ..exceptions import CmtoolError
from ._analysis import plan
from ._family import Prepared, known_line_mask, match_family
from ._results import ModelPrediction
from ._spectra import band_spectra

if TYPE_CHECKING:
    from ..model import LocalizedDefect, ModelParameters
    from ._results import DiagnosisResult

__all__ = ["predict"]

logger = logging.getLogger(__name__)

_SEED = 20_240_611  # one fixed realisation: the prediction is the same on every call
_DEFAULT_WIDTH_MM = 0.5
_DEFAULT_LOAD_N = 200.0  # the model needs a load to hold the inner race; the plot says so


def _model(fault: str, width_mm: float) -> tuple[LocalizedDefect, ModelParameters]:
    from ..model import LocalizedDefect, ModelParameters

    return (LocalizedDefect(location=fault, width=width_mm * 1e-3),
            ModelParameters(snr_db=None))


def _rate(bearing: BearingGeometry, condition: OperatingCondition, fault: str,
          width_mm: float, fs: float) -> float:
    """Return the model's output rate [Hz]: the recording's, or above the model's bound."""
    from ..model import minimum_sample_rate

    defect, params = _model(fault, width_mm)
    return float(max(fs, 1.05 * minimum_sample_rate(bearing, condition, defect,
                                                     params=params)))


#: Bytes of simulations kept for the next prediction or plot of the same fault (64 MiB):
#: 16 entries alone could keep 16 predictions of a minute at 1 MHz, 7.7 GB.
_SIMULATED_CACHE_BYTES = 64 << 20


@array_cache(_SIMULATED_CACHE_BYTES, 16)
def _simulated(bearing: BearingGeometry, condition: OperatingCondition, fault: str,
               width_mm: float, rate: float, duration: float) -> np.ndarray:
    from ..model import simulate

    defect, params = _model(fault, width_mm)
    sim = simulate(bearing, condition, defect, duration=duration, fs=rate, params=params,
                   rng=_SEED)
    out = np.array(sim.casing_acceleration[0], dtype=np.float64)  # its own: it is shared
    out.setflags(write=False)
    return out


def predict(result: DiagnosisResult, *, duration: float = 2.0) -> ModelPrediction | None:
    """Simulate the diagnosed fault and read its envelope spectrum (None if none or failed).

    Raises
    ------
    InvalidParameterError
        If ``duration`` is not a positive finite number of seconds, or, for a
        fault, shorter than two samples of the model (a bad argument is the
        caller's, not a model that cannot run).
    """
    duration = check_positive("duration", duration)
    if not result.is_faulty or result.bearing is None or result.condition is None:
        return None
    fault = str(result.fault)
    sev = result.severity
    width = sev.defect_width_mm if sev.defect_width_mm else _DEFAULT_WIDTH_MM
    cfg = result.config
    condition = result.condition
    if condition.radial_load <= 0:
        condition = OperatingCondition(inner_race_hz=condition.inner_race_hz,
                                       outer_race_hz=condition.outer_race_hz,
                                       radial_load=_DEFAULT_LOAD_N)
    width = round(width, 2)
    try:
        fs = _rate(result.bearing, condition, fault, width,
                   float(result.metadata.get("fs", 50_000.0)))
    except (CmtoolError, ValueError, RuntimeError) as exc:  # the plot goes on without it
        logger.warning("no model prediction: %s", exc)
        return None
    if duration * fs < 2.0:  # simulate() would refuse it, and a warning would hide that
        raise invalid("duration", f"durations of at least two samples of the model (2 / "
                      f"{fs:.6g} Hz = {2.0 / fs:.3g} s)", duration)
    try:
        x = _simulated(result.bearing, condition, fault, width, fs, duration)
    except (CmtoolError, ValueError, RuntimeError) as exc:  # the plot goes on without it
        logger.warning("no model prediction: %s", exc)
        return None
    ff = fault_frequencies(result.bearing, condition)
    p = plan(ff, fs, x.size, cfg)
    if p.problem is not None:
        logger.warning("no model prediction: %s", p.problem)
        return None
    specs = band_spectra(x / (np.std(x) or 1.0), fs, p.bands, f_max=p.f_max,
                         floor_hz=p.floor_hz)
    known = known_line_mask(np.stack([s.ratio for s in specs]), specs[0].df, p.known,
                            min_ratio=10 ** (cfg.shaft_line_db / 10))
    lines = next(ln for ln in p.lines if ln.fault == fault)
    best, _ = match_family(Prepared(specs, known), lines, n_harmonics=cfg.n_harmonics,
                           tolerance=cfg.tolerance, sideband_orders=cfg.sideband_orders,
                           low_hz=p.low_hz)
    spec = specs[best]
    return ModelPrediction(fault=fault, defect_width_mm=float(width),
                           radial_load=condition.radial_load, band_hz=spec.band,
                           freqs=spec.freqs, ratio=spec.ratio)
