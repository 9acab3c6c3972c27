"""Matching of whole harmonic families and their sidebands in an envelope spectrum.

A detector that takes the largest peak near BPFO picks a sideband or a
shaft line. Here the whole family ``k * s * f0`` (k = 1..n) is fitted with one
common scale ``s`` within the slip/speed tolerance, so that isolated lines do
not count; each harmonic is then allowed a small extra jitter.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._config import DiagnosisConfig
from ._results import FaultEvidence, LineMatch

__all__ = ["harmonic_strength", "match_family"]

_CAP_DB = 30.0  # one line cannot carry a family


def _ratio_db(amplitude: float, floor: float) -> float:
    if floor <= 0 or amplitude <= 0:
        return 0.0
    return 20.0 * math.log10(amplitude / floor)


def harmonic_strength(hit: bool, snr_db: float, sideband_db: list[float]) -> float | None:
    """Return what one harmonic adds to its family's strength [dB], None when it does not count.

    A harmonic counts when its line is found (``hit``), or when a pair of its
    sidebands is (``sideband_db`` holds the SNR of the sidebands found).
    """
    pair = len(sideband_db) >= 2
    if not (hit or pair):
        return None
    return min(max(snr_db if hit else 0.0, min(sideband_db) if pair else 0.0), _CAP_DB)


def match_family(spectrum: Any, fault: str, f0: float, fm: float, cfg: DiagnosisConfig, *,
                 channel: str, band: tuple[float, float] | None,
                 impulsiveness: float) -> FaultEvidence:
    """Fit the harmonic family of ``f0`` (sidebands at ``fm``) in ``spectrum``.

    Parameters
    ----------
    spectrum : cmtool.dsp.Spectrum
        Envelope spectrum.
    fault : str
        Name of the family.
    f0 : float
        Kinematic fault line [Hz].
    fm : float
        Sideband spacing [Hz] (0: none).
    cfg : DiagnosisConfig

    Returns
    -------
    FaultEvidence
        With ``score`` left at 0; :mod:`._classify` scores it.
    """
    freqs = np.asarray(spectrum.freqs)
    amp = np.asarray(spectrum.amplitude)
    df = float(spectrum.df)
    n_h = cfg.n_harmonics
    ks = np.arange(1, n_h + 1, dtype=float)
    width = max(cfg.floor_width_hz, 8 * df)
    floors = np.array([spectrum.noise_floor(k * f0, width=width) for k in ks])
    floors = np.where(floors > 0, floors, np.finfo(float).tiny)

    def local_max(fc: float, half: float) -> tuple[int, float]:
        lo = max(int(math.floor((fc - half) / df)), 1)
        hi = min(int(math.ceil((fc + half) / df)), amp.size - 1)
        if hi < lo:
            return min(max(int(round(fc / df)), 0), amp.size - 1), 0.0
        i = lo + int(np.argmax(amp[lo:hi + 1]))
        return i, float(amp[i])

    # 1. common scale of the family: maximise the summed clipped line-to-floor ratio
    step = max(df / (n_h * f0), 1e-5)
    scales = np.arange(1.0 - cfg.tolerance, 1.0 + cfg.tolerance + step / 2, step)
    centres = np.outer(scales, ks * f0)  # (n_scales, n_h)
    idx = np.clip(np.rint(centres / df).astype(int), 1, amp.size - 2)
    local = np.maximum(np.maximum(amp[idx - 1], amp[idx]), amp[idx + 1])
    ratio = 20.0 * np.log10(np.maximum(local / floors, 1e-12))
    objective = np.clip(ratio, 0.0, _CAP_DB).sum(axis=1)
    scale = float(scales[int(np.argmax(objective))])

    # 2. each harmonic and its sidebands about the fitted scale
    harmonics = []
    sidebands = []
    n_detected = 0
    strength = 0.0
    n_avg = max(int(getattr(spectrum, "n_averages", 1) or 1), 1)
    # mean / median of the noise power of a bin (Wilson-Hilferty, K averages)
    unit = 1.0 / (1.0 - 1.0 / (9.0 * n_avg)) ** 3

    def window_db(fc: float, floor: float) -> float:
        """Power in a slip-wide window over what the noise floor puts there [dB]."""
        half = max(1.51 * df, cfg.slip_spread * fc)
        lo = max(int(math.floor((fc - half) / df)), 1)
        hi = min(int(math.ceil((fc + half) / df)), amp.size - 1)
        if hi < lo or floor <= 0:
            return 0.0
        ratio = float(np.sum(amp[lo:hi + 1] ** 2)) / ((hi + 1 - lo) * floor * floor * unit)
        return 10.0 * math.log10(max(ratio, 1e-12))

    for j, k in enumerate(ks):
        fk = k * scale * f0
        half = max(1.01 * df, cfg.jitter * fk)
        i, a = local_max(fk, half)
        snr = _ratio_db(a, floors[j])
        hit = snr >= cfg.detection_db
        if not hit and cfg.slip_spread > 0:
            # a line smeared by random slip: its power, not its peak, stands out
            wdb = window_db(fk, floors[j])
            if wdb >= cfg.detection_power_db:
                hit = True
                snr = max(snr, cfg.detection_db + (wdb - cfg.detection_power_db))
        harmonics.append(LineMatch(label=f"{int(k)}x", expected_hz=fk,
                                   found_hz=float(freqs[i]), amplitude=a, snr_db=snr,
                                   detected=hit))
        sb_hits = []
        if fm > 0 and cfg.n_sidebands > 0:
            for m in range(1, cfg.n_sidebands + 1):
                for sign in (-1, 1):
                    fs_ = fk + sign * m * fm
                    if fs_ <= 2 * df:
                        continue
                    si, sa = local_max(fs_, max(1.01 * df, cfg.jitter * fs_))
                    snr_sb = _ratio_db(sa, floors[j])
                    if snr_sb >= cfg.detection_db:
                        sb_hits.append(snr_sb)
                    sidebands.append(LineMatch(
                        label=f"{int(k)}x{'+' if sign > 0 else '-'}{m}fm", expected_hz=fs_,
                        found_hz=float(freqs[si]), amplitude=sa, snr_db=snr_sb,
                        detected=snr_sb >= cfg.detection_db))
        added = harmonic_strength(hit, snr, sb_hits)
        if added is not None:
            n_detected += 1
            strength += added
    return FaultEvidence(
        fault=fault, expected_hz=f0, scale=scale, harmonics=tuple(harmonics),
        sidebands=tuple(sidebands), n_detected=n_detected, strength_db=strength, score=0.0,
        channel=channel, band_hz=band, impulsiveness=impulsiveness,
    )
