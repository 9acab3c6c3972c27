"""Configuration of the diagnosis: :class:`DiagnosisConfig` (frozen).

The tunables of the decision live here, each with the data or the reasoning
it was chosen on where there is one; the fixed constants of a stage live in
its module, documented there. None was chosen on the real recordings or on
the robustness benchmark's recordings, which are the tests.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Self

import numpy as np

from .._validation import (
    check_finite_number,
    check_int,
    check_option,
    check_positive,
    invalid,
    naming_file,
    read_toml,
)
from ..exceptions import InvalidParameterError

__all__ = ["PREPROCESS_CHAINS", "DiagnosisConfig"]

PREPROCESS_CHAINS = ("none", "synchronous", "cepstrum", "mmf-wavelet")
"""Pre-processing chains (see :mod:`cmtool.diagnose._conditioning`)."""


# Bounds that keep a configuration's cost finite: a defect's envelope spectrum
# holds a handful of harmonics and sideband orders (Randall & Antoni 2011), and
# level 7 already reads bands of fs/256.
_MAX_HARMONICS = 20
_MAX_SIDEBAND_ORDERS = 10
_MAX_LEVEL = 7
# a line 100 dB over its floor: beyond what single-precision spectra resolve (about 140 dB
# of power) less any real spectrum's floor; higher would only overflow
_MAX_LINE_DB = 100.0
# -log10 p of a family is Fisher's combination of at most 20 lines of at most 1e-5 each:
# about 72 at most (less after the corrections); a threshold above 100 could never be met
_MAX_LOG10_P = 100.0
# a relative speed uncertainty t masks harmonic k of a race over k (1 +- t): from k >=
# (1 - t) / (2 t) a mask meets the next one (the 5th on at t = 0.1, the 1st at t = 1/3), and at
# t >= 1 the masks reach 0 Hz; 0.1, as for `tolerance`, keeps the lines ordered and apart
_MAX_SPEED_TOLERANCE = 0.1
# a running-median half-width of 1 kHz already spans the envelope range of the fault lines
# (5.5 BPFI, a few hundred Hz to about 2 kHz): wider, the floor is not local
_MAX_FLOOR_HZ = 1000.0
# 10,000 periods of the lowest fault line is 17 min of recording at 10 Hz: more would refuse
# any recording
_MAX_CYCLES = 10_000.0
# a segment of an hour is 92 M samples at 25.6 kHz, beyond the memory the segments bound
_MAX_SEGMENT_S = 3600.0
# a segment of T seconds resolves 1/T Hz, and the plan needs lines apart by 4 times that
# (resolution at most a quarter of the lowest fault line): at 1 ms the lowest line must lie
# at 4 kHz or above, beyond the envelope range of bearing fault lines (a few hundred Hz to
# about 2 kHz, see _MAX_FLOOR_HZ); a shorter segment can resolve no bearing's lines, and
# every file would come out inconclusive
_MIN_SEGMENT_S = 1e-3
# the complex envelope's excess kurtosis is at least -1 (a steady tone); impacts carrying all of
# their band's power with a duty cycle d give 1/d - 2, about 100 at d = 1 %
_KURTOSIS_RANGE = (-1.0, 100.0)
_MAX_WIDTH_MM = 1000.0  # a severity threshold: no defect is a metre wide
_MAX_MEMORY_SAMPLES = 1 << 34  # 16 Gi samples, 128 GiB of float64 per channel


@dataclass(frozen=True, slots=True, kw_only=True)
class DiagnosisConfig:
    """Every tunable of :func:`~cmtool.diagnose.diagnose`, frozen.

    Vary it with :func:`dataclasses.replace`; read it from a file with
    :meth:`from_toml`, which rejects unknown keys.

    Parameters
    ----------
    preprocess : {'none', 'synchronous', 'cepstrum', 'mmf-wavelet'}
        Pre-processing of each channel before demodulation. ``'synchronous'``
        subtracts what repeats with each turning race and with the mains
        (synchronous averages), ``'cepstrum'`` is cepstrum pre-whitening,
        ``'mmf-wavelet'`` the seed paper's chain (multiscale morphological
        filter, then wavelet denoising). The default was picked by the
        comparison in ``docs/diagnosis.md``.
    n_harmonics : int
        Harmonics of each fault line tested (K). 5, as in the envelope-analysis
        literature (Randall & Antoni 2011). At most 20.
    tolerance : float
        Half-range of the family's common scale: random slip of 1-2 %
        (Randall & Antoni 2011) and a speed reading off by up to 0.5 %.
    sideband_orders : int
        Sidebands ``+-1 .. +-n`` of each harmonic that belong to the family
        (taken out of the reference bins of its test). At most 10.
    max_level : int
        Depth of the 1/3-binary tree of demodulation bands (level k: bands of
        ``fs / 2**(k+1)``). 4 gives up to 52 bands, the narrowest fs/32. At most 7.
    detection_log10_p : float
        A family is found when ``-log10`` of its p-value, corrected for the
        bands, hypotheses and channels tried, reaches this: 3 is a 1e-3 false
        alarm rate per recording for a calibrated p-value. Checked on the null
        recordings of ``bench/calibrate_diagnose.py`` (no bearing defect:
        coloured noise, shaft harmonics, sinusoids, modulated carriers; seeds
        from 9,000,000). This and the other ``*_log10_p`` are at most 100: a
        family's level never exceeds about 72.
    modulation_log10_p : float
        The predicted modulation (sidebands at the rate the defect passes the
        load) is confirmed at this ``-log10 p`` (0.01, one test per family).
    strong_log10_p : float
        A family whose predicted modulation is not confirmed is claimed only
        at this stronger level: twice the detection threshold in log p.
    ambiguity_log10_p : float
        When two families are each found without the other's lines, the
        stronger is the verdict if its evidence exceeds the other's by this
        many decades (a factor of 100 in p), else the verdict is inconclusive.
        Of two families found only on the lines they share, both predicting
        resolvable sidebands at distinct spacings, the one whose confirmed
        sidebands lead the other's by as many decades wins.
    min_kurtosis : float
        A family counts only in a band whose complex envelope is impulsive:
        excess kurtosis at least this (0 for Gaussian noise, -1 for a steady
        tone). Impacts of a localized defect that carry a quarter of their
        band's power with a duty cycle of a tenth give about 0.5; smooth
        modulations (waviness, the varying compliance, a gear mesh) stay near
        or below 0. The value comes from that reasoning, not from any data.
        From -1 to 100.
    shaft_line_db : float
        A harmonic of a race speed counts as a shaft line (and is masked) when
        it stands this far over the floor [dB]; 10 dB is ``P = e^-10`` for noise.
        At most 100 dB.
    speed_tolerance : float
        Relative uncertainty of the race speeds when masking shaft lines.
        Below 0.1, so that the masks of a race's harmonics stay ordered and
        apart.
    floor_hz : float
        Smallest half-width of the running median that makes the floor [Hz]
        (else a quarter of the lowest fault line). At most 1000 Hz.
    min_cycles : float
        Periods of the lowest fault line the recording must hold. At most
        10,000.
    segment_seconds : float
        Longest envelope segment [s]: a longer recording is Welch-averaged over
        segments this long, which bounds the memory. From 0.001 s (a shorter
        segment resolves no fault line) to 3600 s.
    max_memory_samples : int
        Files with more samples per channel are read segment by segment.
        From 2**12 to 2**34.
    width : {'auto', 'off'}
        Estimate the defect width from the entry-to-impact time, or not.
    level_thresholds_mm : tuple of float
        Widths [mm] separating incipient, moderate and severe; at most 1000 mm.
    """

    preprocess: str = "none"
    n_harmonics: int = 5
    tolerance: float = 0.02
    sideband_orders: int = 3
    max_level: int = 4
    detection_log10_p: float = 3.0
    modulation_log10_p: float = 2.0
    strong_log10_p: float = 6.0
    ambiguity_log10_p: float = 2.0
    min_kurtosis: float = 0.5
    shaft_line_db: float = 10.0
    speed_tolerance: float = 0.005
    floor_hz: float = 5.0
    min_cycles: float = 20.0
    segment_seconds: float = 60.0
    max_memory_samples: int = 1 << 24
    width: str = "auto"
    level_thresholds_mm: tuple[float, float] = (0.3, 1.0)

    def __post_init__(self) -> None:
        # every field keeps the value its check returns (an int for 5.0, a float for a
        # numeric string): what the diagnosis computes with is what was checked
        def keep(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        check_option("preprocess", self.preprocess, PREPROCESS_CHAINS)
        keep("n_harmonics", check_int("n_harmonics", self.n_harmonics, minimum=3,
                                      maximum=_MAX_HARMONICS))
        tol = check_positive("tolerance", self.tolerance)
        if tol >= 0.1:
            raise invalid("tolerance", "relative tolerances in (0, 0.1)", tol)
        keep("tolerance", tol)
        keep("sideband_orders", check_int("sideband_orders", self.sideband_orders, minimum=0,
                                          maximum=_MAX_SIDEBAND_ORDERS))
        keep("max_level", check_int("max_level", self.max_level, minimum=0,
                                    maximum=_MAX_LEVEL))
        for name, high, unit in (
                ("detection_log10_p", _MAX_LOG10_P, ""), ("modulation_log10_p", _MAX_LOG10_P, ""),
                ("strong_log10_p", _MAX_LOG10_P, ""), ("floor_hz", _MAX_FLOOR_HZ, " Hz"),
                ("min_cycles", _MAX_CYCLES, ""), ("segment_seconds", _MAX_SEGMENT_S, " s")):
            value = check_positive(name, getattr(self, name))
            if value > high:
                raise invalid(name, f"positive numbers up to {high:g}{unit}", value)
            keep(name, value)
        if self.segment_seconds < _MIN_SEGMENT_S:
            raise invalid("segment_seconds", f"segments from {_MIN_SEGMENT_S:g} s (shorter ones "
                          f"resolve no fault line) up to {_MAX_SEGMENT_S:g} s",
                          self.segment_seconds)
        speed_tol = check_positive("speed_tolerance", self.speed_tolerance)
        if speed_tol >= _MAX_SPEED_TOLERANCE:
            raise invalid("speed_tolerance", "relative tolerances in "
                          f"(0, {_MAX_SPEED_TOLERANCE:g})", speed_tol)
        keep("speed_tolerance", speed_tol)
        if self.strong_log10_p < self.detection_log10_p:
            raise invalid("strong_log10_p", f"numbers >= detection_log10_p "
                          f"({self.detection_log10_p})", self.strong_log10_p)
        ambiguity = check_positive("ambiguity_log10_p", self.ambiguity_log10_p, allow_zero=True)
        if ambiguity > _MAX_LOG10_P:
            raise invalid("ambiguity_log10_p", f"numbers from 0 to {_MAX_LOG10_P:g}", ambiguity)
        keep("ambiguity_log10_p", ambiguity)
        kurt = check_finite_number("min_kurtosis", self.min_kurtosis)
        if not _KURTOSIS_RANGE[0] <= kurt <= _KURTOSIS_RANGE[1]:
            raise invalid("min_kurtosis", "excess kurtosis from {:g} to {:g}".format(
                *_KURTOSIS_RANGE), kurt)
        keep("min_kurtosis", kurt)
        shaft = check_positive("shaft_line_db", self.shaft_line_db)
        if shaft > _MAX_LINE_DB:
            raise invalid("shaft_line_db", f"levels up to {_MAX_LINE_DB:g} dB", shaft)
        keep("shaft_line_db", shaft)
        keep("max_memory_samples", check_int("max_memory_samples", self.max_memory_samples,
                                             minimum=1 << 12, maximum=_MAX_MEMORY_SAMPLES))
        check_option("width", self.width, ("auto", "off"))
        if isinstance(self.level_thresholds_mm, str | bytes) or \
                not isinstance(self.level_thresholds_mm, Sequence | np.ndarray):
            raise invalid("level_thresholds_mm", "two increasing widths [mm]",
                          self.level_thresholds_mm)
        thr = tuple(float(check_positive("level_thresholds_mm", t))
                    for t in self.level_thresholds_mm)
        if len(thr) != 2 or thr[0] >= thr[1] or thr[1] > _MAX_WIDTH_MM:
            raise invalid("level_thresholds_mm", "two increasing widths up to "
                          f"{_MAX_WIDTH_MM:g} mm", thr)
        keep("level_thresholds_mm", thr)

    def to_dict(self) -> dict[str, Any]:
        """Return the configuration as TOML/JSON-safe values."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> Self:
        """Build a configuration from a mapping; unknown keys are an error."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise InvalidParameterError(
                f"Unknown diagnosis configuration key(s) {unknown}; allowed keys are "
                f"{sorted(names)}.")
        kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        return cls(**kwargs)

    @classmethod
    def from_toml(cls, path: str | Path) -> Self:
        """Read a configuration from a TOML file (top level or a ``[diagnose]`` table).

        Raises
        ------
        InvalidParameterError
            If the file cannot be read or parsed, or holds an unknown key or a bad
            value; the message names the file.
        """
        values = read_toml(path, "configuration file")
        if isinstance(values.get("diagnose"), dict) and len(values) == 1:
            values = values["diagnose"]
        with naming_file("configuration file", path):
            return cls.from_dict(values)
