"""Per-channel checks and pre-processing: the signal that is demodulated.

Stages for one channel: SI units and mean removal -> checks (constant, clipped)
-> the configured chain (cepstrum pre-whitening, wavelet denoising, multiscale
morphological filter) -> demodulation bands (fast-kurtogram band on a bounded
segment, and the full band) -> one envelope spectrum per band.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import dsp
from ..bearing import FaultFrequencies
from ._config import DiagnosisConfig

__all__ = ["ChannelSignal", "analyse_channel", "channel_problem", "min_band_width",
           "select_bands"]

logger = logging.getLogger(__name__)

_CLIP_FRACTION = 1e-4  # share of samples sitting on the extreme value that marks clipping


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class ChannelSignal:
    """One channel ready for matching: its envelope spectra per band."""

    name: str
    problem: str | None
    spectra: tuple[tuple[tuple[float, float] | None, Any, float], ...] = ()
    indicators: dict[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def channel_problem(x: np.ndarray) -> str | None:
    """Return why a channel cannot be diagnosed (constant, clipped), or None."""
    if x.size < 16:
        return "fewer than 16 samples"
    lo, hi = float(np.min(x)), float(np.max(x))
    span = hi - lo
    if span <= 1e-12 * max(abs(hi), abs(lo), 1e-300):
        return "the channel is constant"
    if np.unique(x[: 1 << 16]).size < 8:
        return "the channel holds fewer than 8 distinct values (stuck or digitised to nothing)"
    tol = 1e-6 * span
    n_rail = int(np.count_nonzero(x >= hi - tol)) + int(np.count_nonzero(x <= lo + tol))
    if n_rail > max(4, _CLIP_FRACTION * x.size):
        return (f"the channel is clipped ({n_rail} samples sit on its extreme values "
                f"{lo:.4g} / {hi:.4g})")
    return None


def min_band_width(ff: FaultFrequencies, cfg: DiagnosisConfig) -> float:
    """Narrowest demodulation band that keeps every searched harmonic and sideband [Hz]."""
    fmax = max(ff.bpfi, ff.bpfo, ff.two_bsf)
    fm = max(ff.inner_modulation, ff.outer_modulation, ff.element_modulation)
    return 1.2 * (cfg.n_harmonics * fmax + cfg.n_sidebands * fm)


def _fit_band(band: tuple[float, float], fs: float, width: float) -> tuple[float, float]:
    lo, hi = float(band[0]), float(band[1])
    top = 0.49 * fs
    if hi - lo < width:
        c = 0.5 * (lo + hi)
        lo, hi = c - width / 2, c + width / 2
        if lo < 1.0:
            lo, hi = 1.0, 1.0 + width
        if hi > top:
            lo, hi = max(1.0, top - width), top
    return max(lo, 1.0), min(hi, top)


def _chain(x: np.ndarray, cfg: DiagnosisConfig, fs: float, ff: FaultFrequencies) -> np.ndarray:
    for step in cfg.preprocess:
        if step == "prewhiten":
            x = dsp.cepstrum_prewhiten(x)
        elif step == "wavelet":
            x = dsp.wavelet_denoise(x)
        elif step == "mmf":
            # structuring elements from a tenth of the shortest fault period down to 2 samples
            longest = max(2, int(0.1 * fs / max(ff.bpfi, ff.bpfo, ff.two_bsf)))
            scales = tuple(sorted({max(2, int(s)) for s in np.geomspace(2, longest, 4)}))
            x = dsp.multiscale_morphological_filter(x, scales=scales)
    return x


def segment_samples(n: int, fs: float, ff: FaultFrequencies, cfg: DiagnosisConfig) -> int:
    """Welch segment length [samples]: resolves the family, averages the noise.

    ``cfg.segment_cycles`` periods of the lowest fault line (at least 1 s); the
    whole recording when it is shorter than 2.5 segments. Segments do not overlap.
    """
    lines = [f for f in (ff.bpfi, ff.bpfo, ff.two_bsf) if f > 0]
    seg = max(1.0, cfg.segment_cycles / min(lines)) * fs
    return n if n < 2.5 * seg else int(seg)


def _spectrum(x: np.ndarray, fs: float, band: tuple[float, float] | None,
              ff: FaultFrequencies, cfg: DiagnosisConfig) -> Any:
    nperseg = segment_samples(x.size, fs, ff, cfg)
    if nperseg >= x.size:
        return dsp.envelope_spectrum(x, fs, band=band, squared=True)
    # no overlap: half the cost of 50 %, and the averages stay independent
    return dsp.envelope_spectrum_welch(x, fs, nperseg=nperseg, noverlap=0, band=band,
                                       squared=True)


def _excess_kurtosis(x: np.ndarray) -> float:
    return float(dsp.kurtosis(x)) - 3.0


def analyse_channel(x: np.ndarray, fs: float, ff: FaultFrequencies, cfg: DiagnosisConfig, *,
                    name: str) -> ChannelSignal:
    """Check and pre-process one channel; return its envelope spectra per band.

    Parameters
    ----------
    x : ndarray, shape (n_samples,)
        Samples in SI units.
    fs : float
        Sample rate [Hz].
    """
    x = np.asarray(x, dtype=np.float64)
    x = x - x.mean()
    problem = channel_problem(x)
    if problem is not None:
        return ChannelSignal(name=name, problem=problem)
    indicators = {
        "rms": float(dsp.rms(x)),
        "sr": float(dsp.sqrt_amplitude(x)),
        "kurtosis": float(dsp.kurtosis(x)),
        "crest_factor": float(dsp.crest_factor(x)),
    }
    xp = _chain(x, cfg, fs, ff)
    bands, notes = select_bands(xp, fs, ff, cfg, name=name)
    spectra = []
    for band, imp in bands:
        spectra.append((band, _spectrum(xp, fs, band, ff, cfg), imp))
        logger.debug("%s: band %s, excess kurtosis %.2f", name, band, imp)
    return ChannelSignal(name=name, problem=None, spectra=tuple(spectra),
                         indicators=indicators, notes=tuple(notes))


def select_bands(x: np.ndarray, fs: float, ff: FaultFrequencies, cfg: DiagnosisConfig, *,
                 name: str) -> tuple[list[tuple[tuple[float, float] | None, float]], list[str]]:
    """Return the demodulation bands of ``cfg.bands`` with their excess kurtosis, and notes.

    The kurtogram runs on the first ``kurtogram_seconds`` of ``x`` (at least
    4096 samples); its band is skipped, with a note, when the segment is too
    short for the levels or the band cannot hold the searched harmonics.
    """
    seg = x[:min(x.size, max(int(cfg.kurtogram_seconds * fs), 1 << 12))]
    width = min_band_width(ff, cfg)
    bands: list[tuple[tuple[float, float] | None, float]] = []
    notes = []
    for kind in cfg.bands:
        if kind == "full":
            bands.append((None, _excess_kurtosis(seg)))
            continue
        try:
            kg = dsp.fast_kurtogram(seg, fs, nlevel=cfg.kurtogram_levels)
        except (ValueError, RuntimeError) as exc:  # segment too short for the levels
            notes.append(f"{name}: kurtogram skipped ({exc})")
            continue
        band = _fit_band(kg.best_band.band, fs, width)
        if band[1] - band[0] < 0.999 * width:
            notes.append(f"{name}: kurtogram band too narrow for the harmonics; skipped")
            continue
        bands.append((band, _excess_kurtosis(dsp.bandpass(seg, fs, band))))
    return bands, notes


def resolution_problem(duration: float, fs: float, ff: FaultFrequencies,
                       cfg: DiagnosisConfig) -> str | None:
    """Return why the recording cannot resolve the fault lines, or None."""
    lines = [f for f in (ff.bpfi, ff.bpfo, ff.two_bsf) if f > 0]
    if not lines:
        return "the race speeds give no fault lines (both races at the same speed)"
    fmin = min(lines)
    if duration * fmin < cfg.min_cycles:
        need = cfg.min_cycles / fmin
        return (f"the recording is too short to resolve the fault lines: {duration:.3g} s "
                f"spans {duration * fmin:.1f} periods of the lowest fault line "
                f"({fmin:.2f} Hz); at least {cfg.min_cycles:g} periods ({need:.3g} s) are needed")
    seps = [abs(a - b) for i, a in enumerate(lines) for b in lines[i + 1:] if a != b]
    if seps and duration < 2.0 / min(seps):
        return (f"the recording is too short to resolve the fault lines: {duration:.3g} s "
                f"gives a resolution of {1 / duration:.3g} Hz, but the closest fault lines "
                f"are {min(seps):.3g} Hz apart; at least {2.0 / min(seps):.3g} s are needed")
    fmax = max(lines)
    need_fs = 2.0 * 2.0 * cfg.min_harmonics * fmax
    if fs < need_fs:
        return (f"the sample rate {fs:g} Hz is too low for the fault harmonics: "
                f"{cfg.min_harmonics} harmonics of {fmax:.2f} Hz need a carrier band "
                f"below fs/2, i.e. fs >= {need_fs:.0f} Hz")
    if not math.isfinite(duration):
        return "the recording has no finite duration"
    return None
