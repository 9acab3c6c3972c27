"""Configuration of the diagnosis: :class:`DiagnosisConfig` (frozen)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Self

from .._validation import check_int, check_option, check_positive, invalid, read_toml
from ..exceptions import InvalidParameterError

__all__ = ["DiagnosisConfig"]

_STEPS = ("prewhiten", "wavelet", "mmf")
_BANDS = ("kurtogram", "full")


@dataclass(frozen=True, slots=True, kw_only=True)
class DiagnosisConfig:
    """Every tunable of :func:`~cmtool.diagnose.diagnose`, frozen.

    Vary it with :func:`dataclasses.replace`; read it from a file with
    :meth:`from_toml`, which rejects unknown keys.

    Parameters
    ----------
    preprocess : tuple of {'prewhiten', 'wavelet', 'mmf'}
        Pre-processing chain applied to each channel, in order. ``'prewhiten'``
        is cepstrum pre-whitening (removes discrete lines such as shaft and gear
        harmonics), ``'wavelet'`` wavelet denoising and ``'mmf'`` the multiscale
        morphological filter of the seed paper. Default ``('prewhiten',)``: on the
        simulated and real test sets the paper's MMF + wavelet chain did not add
        evidence and cost time (see ``docs/diagnosis.md``).
    bands : tuple of {'kurtogram', 'full'}
        Demodulation bands tried per channel: the band of highest spectral
        kurtosis (fast kurtogram) and the full band. The band with the strongest
        evidence is kept.
    kurtogram_levels : int
        Depth of the fast kurtogram. Default 5.
    kurtogram_seconds : float
        Length of the segment used to select the band [s], bounding its cost.
    segment_cycles : float
        Length of the Welch segments of the envelope spectrum, in periods of
        the lowest fault line (at least 1 s); recordings shorter than 2.5
        segments use one FFT of the whole record.
    n_harmonics : int
        Harmonics of each fault line searched. Default 5.
    min_harmonics : int
        Harmonics that must be found to claim a fault (at least 3).
    tolerance : float
        Relative tolerance on the fault lines for slip and speed error
        (a common scale of the whole family is searched within it). Default 0.02.
    jitter : float
        Extra relative freedom of each harmonic about the family's scale.
    slip_spread : float
        Relative half-width over which random slip smears a line; a harmonic
        whose power in that window exceeds the noise's by ``detection_power_db``
        counts as found even when its peak does not stand out. 0 switches it off.
    detection_power_db : float
        Threshold of that window power over the noise floor's [dB, power].
    n_sidebands : int
        Sidebands at the modulation frequency examined on each side.
    detection_db : float
        Line-to-noise-floor ratio [dB, amplitude] above which a line counts as found.
    floor_width_hz : float
        Total width of the neighbourhood whose median is the noise floor [Hz].
    model_ratio : float
        For a recording that shares the model's transfer path (a simulation),
        how many times the healthy model's family energy a defect family must
        hold to be claimed.
    detection_cycles : float
        For such a recording, length of the segments of the high-band envelope
        spectra that the family energies are read on, in periods of the lowest
        fault line (the whole recording when it is shorter than two segments).
        At 200 periods the three-bin resolution limit of the first harmonic's
        window equals its +-1.5 % slip width, so the window holds the
        slip-smeared line and as little of the floor as the slip allows.
    detection_sigmas : float
        For such a recording, the evidence against noise (one-sided z of the
        family's power in its harmonic windows, every number of first
        harmonics tried) that a family must reach over all analysed channels
        together, besides ``model_ratio``. The healthy model is noiseless, so
        in a noisy recording this is the test against noise.
    channel_sigmas : float
        The same evidence on one channel alone that also suffices (a defect
        seen mostly along one axis). 4.5 and 5.5 were chosen on recordings
        outside the tests and the benchmark grid: of 12,000 white-noise
        recordings (2 and 4 s, two channels, the three rotations of the
        NU 1004; seeds 1,800,000 on; the worst case, a healthy model silent at
        every family) 2 pass, of 2,700 healthy model recordings (seeds
        3,600,000 and 3,900,000 on, 1,800 of them at -5 dB) none, and all 360
        defects of 4 s of the calibration set (seeds 3,000,000 on) do.
    template_margin : float
        For such a recording, the fault whose model-predicted envelope
        signature correlates best is chosen; below this margin over the second
        the result is ``inconclusive``.
    min_cycles : float
        Fault periods the recording must span for the lowest fault line.
    min_impulsiveness : float
        Spectral kurtosis (excess kurtosis of the demodulation band) a fault
        family must show when it coincides with the varying-compliance line of
        a healthy loaded bearing (``load_zone``), so that smooth load-zone
        modulation is not called a defect.
    ambiguity_ratio : float
        When the second fault family's strength reaches this fraction of the
        first's, the result is ``inconclusive``.
    severity : {'auto', 'model', 'relative', 'off'}
        ``'model'`` estimates the defect width [mm] by inverting simulations of
        the recording's bearing and speeds; ``'relative'`` reports only a
        severity index; ``'off'`` skips severity; ``'auto'`` (default) uses the
        model when the recording shares its transfer path (a cmtool.model
        simulation) and ``'relative'`` otherwise.
    severity_widths_mm : tuple of float
        Defect widths of the model reference [mm].
    severity_seconds : float
        Segment length of the severity feature [s] (measurement and reference).
    reference_seconds : float
        Length of each reference simulation [s].
    level_thresholds_mm : tuple of 2 floats
        Widths separating ``incipient`` / ``moderate`` / ``severe`` [mm].
    prediction : bool
        Compute the model's predicted envelope spectrum for the verdict.
    classifier : str or None
        Path of a trained :class:`~cmtool.diagnose.FaultClassifier` (``.json``)
        or ``'builtin'``; None (default) uses the rule-based scores only.
    max_memory_samples : int
        Above this many samples per channel a file is analysed in blocks
        (Welch-averaged envelope spectrum) instead of being loaded.
    welch_seconds : float
        Segment length of the block-wise envelope spectrum [s].

    Examples
    --------
    >>> import dataclasses
    >>> cfg = dataclasses.replace(DiagnosisConfig(), tolerance=0.03)
    >>> print(cfg.tolerance, cfg.min_harmonics)
    0.03 3
    """

    preprocess: tuple[str, ...] = ("prewhiten",)
    bands: tuple[str, ...] = ("kurtogram", "full")
    kurtogram_levels: int = 5
    kurtogram_seconds: float = 1.0
    segment_cycles: float = 40.0
    n_harmonics: int = 5
    min_harmonics: int = 3
    tolerance: float = 0.02
    jitter: float = 0.002
    slip_spread: float = 0.01
    detection_power_db: float = 6.0
    n_sidebands: int = 1
    detection_db: float = 9.0
    floor_width_hz: float = 20.0
    model_ratio: float = 10.0
    detection_cycles: float = 200.0
    detection_sigmas: float = 4.5
    channel_sigmas: float = 5.5
    template_margin: float = 0.02
    min_cycles: float = 20.0
    min_impulsiveness: float = 0.5
    ambiguity_ratio: float = 0.85
    severity: str = "auto"
    severity_widths_mm: tuple[float, ...] = (0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0,
                                             1.25, 1.5, 1.75, 2.0)
    severity_seconds: float = 1.0
    reference_seconds: float = 1.0
    level_thresholds_mm: tuple[float, float] = (0.3, 1.0)
    prediction: bool = True
    classifier: str | None = None
    max_memory_samples: int = 1 << 24
    welch_seconds: float = 8.0

    def __post_init__(self) -> None:
        steps = tuple(self.preprocess)
        for step in steps:
            check_option("preprocess", step, _STEPS)
        bands = tuple(self.bands)
        if not bands:
            raise invalid("bands", "a non-empty tuple of 'full' and 'kurtogram'", bands)
        for band in bands:
            check_option("bands", band, _BANDS)
        object.__setattr__(self, "preprocess", steps)
        object.__setattr__(self, "bands", bands)
        check_int("kurtogram_levels", self.kurtogram_levels, minimum=1)
        check_positive("segment_cycles", self.segment_cycles)
        check_positive("kurtogram_seconds", self.kurtogram_seconds)
        n_h = check_int("n_harmonics", self.n_harmonics, minimum=3)
        m_h = check_int("min_harmonics", self.min_harmonics, minimum=3)
        if m_h > n_h:
            raise invalid("min_harmonics", f"integers in [3, n_harmonics={n_h}]", m_h)
        tol = check_positive("tolerance", self.tolerance)
        if tol >= 0.2:
            raise invalid("tolerance", "relative tolerances in (0, 0.2)", tol)
        check_positive("jitter", self.jitter, allow_zero=True)
        check_int("n_sidebands", self.n_sidebands, minimum=0)
        check_positive("slip_spread", self.slip_spread, allow_zero=True)
        check_positive("detection_power_db", self.detection_power_db)
        check_positive("detection_db", self.detection_db)
        check_positive("floor_width_hz", self.floor_width_hz)
        check_positive("model_ratio", self.model_ratio)
        check_positive("detection_cycles", self.detection_cycles)
        check_positive("detection_sigmas", self.detection_sigmas)
        check_positive("channel_sigmas", self.channel_sigmas)
        check_positive("template_margin", self.template_margin, allow_zero=True)
        check_positive("min_cycles", self.min_cycles)
        check_positive("min_impulsiveness", self.min_impulsiveness, allow_zero=True)
        ratio = check_positive("ambiguity_ratio", self.ambiguity_ratio)
        if ratio > 1:
            raise invalid("ambiguity_ratio", "numbers in (0, 1]", ratio)
        check_option("severity", self.severity, ("auto", "model", "relative", "off"))
        widths = tuple(float(check_positive("severity_widths_mm", w))
                       for w in self.severity_widths_mm)
        if len(widths) < 3 or list(widths) != sorted(set(widths)):
            raise invalid("severity_widths_mm", "at least 3 increasing widths [mm]", widths)
        object.__setattr__(self, "severity_widths_mm", widths)
        check_positive("severity_seconds", self.severity_seconds)
        check_positive("reference_seconds", self.reference_seconds)
        thr = tuple(float(check_positive("level_thresholds_mm", t))
                    for t in self.level_thresholds_mm)
        if len(thr) != 2 or thr[0] >= thr[1]:
            raise invalid("level_thresholds_mm", "two increasing widths [mm]", thr)
        object.__setattr__(self, "level_thresholds_mm", thr)
        if self.classifier is not None and not isinstance(self.classifier, str):
            raise invalid("classifier", "None, 'builtin' or a path", self.classifier)
        check_int("max_memory_samples", self.max_memory_samples, minimum=1 << 12)
        check_positive("welch_seconds", self.welch_seconds)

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
                f"{sorted(names)}."
            )
        kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        return cls(**kwargs)

    @classmethod
    def from_toml(cls, path: str | Path) -> Self:
        """Read a configuration from a TOML file (top level or a ``[diagnose]`` table).

        Raises
        ------
        InvalidParameterError
            If the file cannot be read or parsed, or holds an unknown key.
        """
        values = read_toml(path, "configuration file")
        if isinstance(values.get("diagnose"), dict) and len(values) == 1:
            values = values["diagnose"]
        return cls.from_dict(values)
