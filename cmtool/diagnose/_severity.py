"""Severity: model-referenced defect width, level and square-root amplitude.

The width is read off the *pulse duration* (``_duration.py``): the
autocorrelation of the squared envelope of a fixed high band (above ten times
the highest fault line, where neither shaft lines nor the smooth load-zone
modulation reach) holds the delay between an element's entry into the defect
and its exit impact, which keeps growing with the width where the family
energy saturates. The measurement is fitted with the same feature of the model
reference: the recording's bearing and speeds simulated with defects of
``severity_widths_mm`` and their midpoints (cached). The family energy (the
high-band envelope energy of the fault family above the noise floor) enters
through the fitted amplitude ratio and, should the autocorrelation fit fail,
through the previous estimator (energy and harmonic profile read off the
reference curve).

Both features depend on the transfer path from the bearing to the sensor, which
the model knows only for its own casing channels. For a real machine the
width in mm is therefore not given (``method='relative'``): the family's
strength is reported as a severity index that ranks recordings of one machine.

The same family energy, read on longer segments (:func:`detection_spectra`)
and against the healthy model (:func:`healthy_reference`), decides whether a
simulated recording holds a defect at all; its evidence against noise is
:attr:`FamilyEnergy.significance` and :func:`joint_significance`.
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.special import gammaincc, ndtr, ndtri

from .. import dsp
from ..bearing import BearingGeometry, FaultFrequencies, FaultType, OperatingCondition
from ..exceptions import CmtoolError
from ._config import DiagnosisConfig
from ._duration import envelope_acf, n_lags, read_width
from ._results import ModelPrediction, SeverityEstimate, SeverityLevel

__all__ = ["FamilyEnergy", "compliance_harmonics", "detection_spectra", "family_energy",
           "healthy_reference", "high_band_spectra", "joint_significance",
           "level_for_width", "no_severity", "reference_curve", "severity"]

logger = logging.getLogger(__name__)

_RAYLEIGH_POWER = 1.0 / math.log(2.0)  # E[A^2] / median(A)^2 for Rayleigh amplitudes
_REFERENCE_SEED = 8_675_309
_MIDPOINT_SECONDS = 0.5  # model runs between the reference widths (autocorrelation only)
_SLIP_WINDOW = 0.015  # half-width of a harmonic's window over the line: 1 % slip and margin
_TINY_P = 1e-300  # smallest tail probability kept (z 37)


def _band(ff: FaultFrequencies, fs: float) -> tuple[float, float] | None:
    fmax = max(ff.bpfi, ff.bpfo, ff.two_bsf)
    lo = max(10.0 * fmax, 200.0)
    hi = 0.45 * fs
    if hi - lo < 2.5 * fmax * 5:
        return None
    return (lo, hi)


def no_severity(sr: float, note: str) -> SeverityEstimate:
    """Return the estimate of a result that claims no fault (level none, no width)."""
    return SeverityEstimate(level=SeverityLevel.NONE, defect_width_mm=None,
                            width_uncertainty_mm=None, sr=sr, index=None, method="none",
                            note=note)


@dataclass(frozen=True, slots=True)
class FamilyEnergy:
    """Energy of one fault family in the high-band squared envelope.

    ``energy = sqrt(sum_k excess_k)`` with ``excess_k`` the power about harmonic
    ``k`` above what the local noise floor puts there; ``sigma`` its noise;
    ``n_significant`` the harmonics whose excess exceeds three noise sigmas.
    Per harmonic (1, 2, ...; one left out holds NaN): ``excess``, ``variance``
    (of its noise) and ``floor_power`` (what the floor puts in its window);
    ``df`` the resolution of the spectra it was read on [Hz].
    """

    energy: float
    sigma: float
    n_significant: int
    excess: tuple[float, ...] = ()
    variance: tuple[float, ...] = ()
    floor_power: tuple[float, ...] = ()
    df: float = math.nan

    @classmethod
    def of(cls, excess: np.ndarray, variance: np.ndarray, floor_power: np.ndarray,
           df: float) -> FamilyEnergy:
        """Build the family's energy from its harmonics (NaN excess: left out)."""
        ok = np.isfinite(excess)
        e = max(float(excess[ok].sum()), 0.0)
        sd = float(np.sqrt(variance[ok].sum()))
        f = math.sqrt(e)
        sigma = sd / (2.0 * f) if f > 0 else math.sqrt(sd)
        n_sig = int(np.count_nonzero(excess[ok] > 3.0 * np.sqrt(variance[ok])))
        return cls(f, sigma, n_sig, tuple(float(v) for v in excess),
                   tuple(float(v) for v in variance), tuple(float(v) for v in floor_power),
                   float(df))

    def tail_z(self) -> tuple[float, ...]:
        """Evidence of the first ``K`` harmonics (``K = 1, 2, ...``) against noise, as z.

        Under noise the power of a window is a sum of correlated exponential
        bins; the sum over the first ``K`` (kept) harmonics is taken as the
        Gamma distribution of the floor's mean and variance there (the skew
        of few-bin windows makes a Gaussian tail far too thin). Each tail
        probability is given as the one-sided Gaussian z of the same tail
        (from -7.9 to 37).
        """
        out = []
        mean = var = power = 0.0
        for i, e in enumerate(self.excess):
            if not math.isfinite(e):
                continue
            mean += self.floor_power[i]
            var += self.variance[i]
            power += self.floor_power[i] + e
            if mean > 0 and var > 0:
                p = float(gammaincc(mean * mean / var, max(power, 0.0) * mean / var))
                out.append(float(-ndtri(min(max(p, _TINY_P), 1.0 - 1e-15))))
        return tuple(out)

    @property
    def significance(self) -> float:
        """The strongest evidence of :meth:`tail_z`, corrected for trying every ``K``, as z.

        A wide defect's long pulse puts its envelope energy in the first
        harmonics (a sinc of the duty cycle) and the higher ones only add
        noise, so every ``K`` is tried (Bonferroni). 0: no evidence.
        """
        return joint_significance((self,))

    def without(self, harmonics: tuple[int, ...]) -> FamilyEnergy:
        """Return the family read without the given harmonics (numbered from 1)."""
        if not harmonics or not self.excess:
            return self
        excess = np.array(self.excess)
        excess[[k - 1 for k in harmonics]] = math.nan
        return FamilyEnergy.of(excess, np.array(self.variance), np.array(self.floor_power),
                               self.df)

    @property
    def profile(self) -> float:
        """``log10`` of the higher harmonics' excess over the first's: the pulse shape.

        A wider defect gives a longer pulse, whose envelope harmonics die out
        sooner (a sinc of the duty cycle), so the profile falls with width
        while the energy may saturate.
        """
        if len(self.excess) < 2:
            return math.nan
        tiny = 1e-6 * max(self.energy * self.energy, 1e-300)
        higher = sum(max(v, 0.0) for v in self.excess[1:] if math.isfinite(v))
        return math.log10(max(higher, tiny) / max(self.excess[0], tiny))


def joint_significance(families: tuple[FamilyEnergy, ...]) -> float:
    """Evidence of one fault family over several channels together, as z (0: none).

    For each ``K`` the channels' :meth:`FamilyEnergy.tail_z` are combined
    (Stouffer: their sum over the root of their number; the channels' noise is
    independent, the defect is in the bearing that all of them see); the
    strongest ``K`` counts, its tail probability multiplied by the number of
    ``K`` tried (Bonferroni).
    """
    zs = [f.tail_z() for f in families]
    zs = [z for z in zs if z]
    if not zs:
        return 0.0
    n_k = min(len(z) for z in zs)
    best = max(sum(z[k] for z in zs) / math.sqrt(len(zs)) for k in range(n_k))
    p = min(float(ndtr(-best)) * n_k, 0.5)
    return max(float(-ndtri(max(p, _TINY_P))), 0.0)


def high_band_spectra(x: np.ndarray, fs: float, ff: FaultFrequencies,
                      cfg: DiagnosisConfig) -> tuple[Any, ...]:
    """Envelope spectra of the high band on segments of ``cfg.severity_seconds``."""
    band = _band(ff, fs)
    if band is None:
        return ()
    n_seg = max(int(round(cfg.severity_seconds * fs)), 1 << 10)
    n_parts = max(1, x.size // n_seg)
    out = []
    for p in range(n_parts):
        seg = x[p * n_seg:(p + 1) * n_seg] if n_parts > 1 else x
        out.append(dsp.envelope_spectrum(seg - seg.mean(), fs, band=band, squared=True))
    return tuple(out)


def detection_spectra(x: np.ndarray, fs: float, ff: FaultFrequencies,
                      cfg: DiagnosisConfig) -> tuple[Any, ...]:
    """High-band envelope spectra of the model-referenced detection (long segments).

    The recording is cut into the fewest equal segments of at least
    ``cfg.detection_cycles`` periods of the lowest fault line (one segment when
    it is shorter than two). The harmonic windows of :func:`family_energy` are
    +-1.5 % of the line (its slip spread) but at least three bins: on the
    one-second segments of :func:`high_band_spectra` a line of a few tens of Hz
    (co-rotating races: the fault lines are differences of two speeds) is
    resolution-limited, and its window holds several times the floor it needs.
    The floor's share of the window falls as the segment grows until the
    window is the slip's, and so does the noise of the excess; the line's own
    power does not depend on the resolution.
    """
    band = _band(ff, fs)
    lines = [f for f in (ff.bpfi, ff.bpfo, ff.two_bsf) if f > 0]
    if band is None or not lines:
        return ()
    n_parts = max(1, int(x.size // (cfg.detection_cycles / min(lines) * fs)))
    n_seg = x.size // n_parts
    out = []
    for p in range(n_parts):
        seg = x[p * n_seg:(p + 1) * n_seg]
        out.append(dsp.envelope_spectrum(seg - seg.mean(), fs, band=band, squared=True))
    return tuple(out)


def _hann_sum_factor(n: int) -> float:
    """Variance of the power summed over ``n`` adjacent bins of noise, in units of ``n``'s.

    Hann-windowed bins of noise are correlated (complex correlation -2/3 at one
    bin, 1/6 at two), so their powers are too (4/9, 1/36): the sum of a
    window's bins varies almost twice as much as that of independent bins.
    Without this the excess's sigma is 1.4 times too small (white noise gives a
    summed excess of 1.4 such sigmas' standard deviation, 1.0 with it).
    """
    return 1.0 + 2.0 * (4.0 / 9.0) * max(n - 1, 0) / n + 2.0 * (1.0 / 36.0) * max(n - 2, 0) / n


def _window_half(fk: float, df: float) -> float:
    """Half-width of the window about harmonic ``fk`` [Hz]: its slip spread, at least 3 bins."""
    return max(3.0 * df, _SLIP_WINDOW * fk)


def family_energy(spectra: tuple[Any, ...], f0: float, cfg: DiagnosisConfig) -> FamilyEnergy:
    """Return the :class:`FamilyEnergy` of the family ``k * f0`` averaged over ``spectra``.

    The spectra are those of :func:`dsp.envelope_spectrum` (Hann window).
    """
    if not spectra or f0 <= 0:
        return FamilyEnergy(math.nan, math.nan, 0)
    n_h = cfg.n_harmonics
    excess = np.zeros(n_h)
    var = np.zeros(n_h)
    floor_power = np.zeros(n_h)
    for s in spectra:
        amp = np.asarray(s.amplitude)
        df = float(s.df)
        for j in range(n_h):
            fk = (j + 1) * f0
            half = _window_half(fk, df)
            lo = max(int(math.floor((fk - half) / df)), 1)
            hi = min(int(math.ceil((fk + half) / df)), amp.size - 1)
            if hi <= lo:
                continue
            n = hi + 1 - lo
            power = float(np.sum(amp[lo:hi + 1] ** 2))
            floor = float(s.noise_floor(fk, width=max(2 * cfg.floor_width_hz, 16 * df)))
            unit = floor * floor * _RAYLEIGH_POWER
            excess[j] += power - n * unit
            floor_power[j] += n * unit
            var[j] += n * unit * unit * _hann_sum_factor(n)
    m = len(spectra)
    return FamilyEnergy.of(excess / m, var / (m * m), floor_power / m, float(spectra[0].df))


def compliance_harmonics(f0: float, load_zone: float, df: float,
                         cfg: DiagnosisConfig) -> tuple[int, ...]:
    """Harmonics of ``f0`` whose window holds a line of the healthy bearing's compliance.

    A healthy loaded bearing vibrates at the rate ``load_zone`` at which the
    elements pass the load zone, and at its harmonics. Where a harmonic of a
    fault family falls on one of them (co-rotation of the NU 1004: 5 x BPFO is
    1.3 Hz from the load-zone line), the healthy model's family energy is that
    line, which a defect can only add to, and a defect that puts most of its
    energy in the other harmonics is measured against it. Those harmonics are
    left out of the detection, unless fewer than ``cfg.min_harmonics`` would
    remain (a stationary outer race: BPFO *is* the load-zone line, and the
    ratio to the healthy model is the test). ``df`` is the coarsest resolution
    the family is read at [Hz].
    """
    if load_zone <= 0 or f0 <= 0:
        return ()
    n_h = cfg.n_harmonics
    out = []
    for k in range(1, n_h + 1):
        fk = k * f0
        m = round(fk / load_zone)
        if 1 <= m <= n_h and abs(fk - m * load_zone) <= _window_half(fk, df):
            out.append(k)
    return tuple(out) if n_h - len(out) >= cfg.min_harmonics else ()


@functools.lru_cache(maxsize=32)
def healthy_reference(bearing: BearingGeometry, condition: OperatingCondition, fs: float,
                      channel: str, cfg: DiagnosisConfig) -> dict[str, FamilyEnergy]:
    """Family energies of the *healthy* model at this bearing and condition (cached).

    A healthy loaded bearing already shows the load-zone (varying-compliance)
    family; a defect must add energy well above it. Read on the spectra of
    :func:`detection_spectra`, like the measurement.
    """
    from ..bearing import fault_frequencies

    ff = fault_frequencies(bearing, condition)
    rec = _simulate(bearing, condition, None, 0.0, fs, 2 * cfg.severity_seconds,
                    _REFERENCE_SEED)
    name = channel if channel in rec.channel_names else rec.channel_names[-1]
    spectra = detection_spectra(rec.channel_si(name), fs, ff, cfg)
    return {f: family_energy(spectra, ff.of(f), cfg)
            for f in ("inner_race", "outer_race", "rolling_element")}


def level_for_width(width_mm: float | None, cfg: DiagnosisConfig) -> SeverityLevel:
    """Map a defect width [mm] to a level with ``cfg.level_thresholds_mm``."""
    if width_mm is None or not math.isfinite(width_mm):
        return SeverityLevel.INCIPIENT
    lo, hi = cfg.level_thresholds_mm
    if width_mm < lo:
        return SeverityLevel.INCIPIENT
    if width_mm < hi:
        return SeverityLevel.MODERATE
    return SeverityLevel.SEVERE


@dataclass(frozen=True, slots=True)
class ReferenceCurve:
    """Model reference: feature of each simulated width for one bearing/condition."""

    widths_mm: tuple[float, ...]
    features: tuple[float, ...]
    profiles: tuple[float, ...]
    channel: str
    # the model's envelope spectrum (over its median) at each width: (width, freqs, amplitude)
    predictions: tuple[tuple[float, tuple[float, ...], tuple[float, ...]], ...]
    acf_widths_mm: tuple[float, ...] = ()
    acf_channels: tuple[str, ...] = ()
    acfs: tuple[tuple[np.ndarray, ...], ...] = ()  # per channel of acf_channels, per width
    acf_band: tuple[float, float] | None = None


def _load_channel(names: tuple[str, ...]) -> str | None:
    """Return the model's casing channel along the radial load (its ``load_angle``)."""
    from ..model import ModelParameters

    psi = ModelParameters().load_angle
    want = "casing_x" if abs(math.cos(psi)) >= abs(math.sin(psi)) else "casing_y"
    return want if want in names else None


def _channel_acfs(rec: Any, fs: float, band: tuple[float, float], n_lag: int
                  ) -> dict[str, np.ndarray]:
    out = {}
    for name in rec.channel_names:
        acf = envelope_acf(rec.channel_si(name), fs, band, n_lag)
        acf.flags.writeable = False
        out[name] = acf
    return out


def _simulate(bearing: BearingGeometry, condition: OperatingCondition, fault: str | None,
              width_mm: float, fs: float, seconds: float, seed: int) -> Any:
    from ..model import LocalizedDefect, ModelParameters, simulate

    defect = None if fault is None else LocalizedDefect(location=FaultType(fault),
                                                        width=width_mm * 1e-3)
    params = ModelParameters(snr_db=None)
    return simulate(bearing, condition, defect, duration=seconds, fs=fs, params=params,
                    rng=seed).to_recording()


@functools.lru_cache(maxsize=32)
def reference_curve(bearing: BearingGeometry, condition: OperatingCondition, fault: str,
                    fs: float, channel: str, cfg: DiagnosisConfig) -> ReferenceCurve:
    """Simulate the recording's bearing and speeds at the reference widths (cached).

    The cache is bounded and keyed on frozen, hashable inputs, so concurrent
    callers share it safely.
    """
    from ..bearing import fault_frequencies

    ff = fault_frequencies(bearing, condition)
    widths = []
    feats = []
    profiles = []
    predictions = []
    acfs = []
    band = _band(ff, fs)
    n_lag = n_lags(ff.of(fault), fs)
    max_width = bearing.element_diameter * 1e3 * 0.95
    for w in cfg.severity_widths_mm:
        if w >= max_width:
            continue
        try:
            rec = _simulate(bearing, condition, fault, w, fs, cfg.reference_seconds,
                            _REFERENCE_SEED)
        except ValueError as exc:  # width does not fit this bearing
            logger.debug("reference width %.3g mm skipped: %s", w, exc)
            continue
        name = channel if channel in rec.channel_names else rec.channel_names[-1]
        x = rec.channel_si(name)
        fe = family_energy(high_band_spectra(x, fs, ff, cfg), ff.of(fault), cfg)
        widths.append(w)
        feats.append(fe.energy)
        profiles.append(fe.profile)
        if band is not None:
            acfs.append((w, _channel_acfs(rec, fs, band, n_lag)))
        s = dsp.envelope_spectrum(x - x.mean(), fs, band=band, squared=True)
        top = min(s.freqs.size, int((cfg.n_harmonics + 1.5) * max(ff.bpfi, ff.bpfo,
                                                                 ff.two_bsf) / s.df))
        floor = np.median(s.amplitude[1:top]) or 1.0
        predictions.append((w, tuple(float(v) for v in s.freqs[:top]),
                            tuple(float(v) for v in s.amplitude[:top] / floor)))
    if acfs:
        # the autocorrelation changes shape between the widths: midpoints (shorter runs)
        for a, b in zip(widths[:-1], widths[1:], strict=True):
            w = math.sqrt(a * b)
            try:
                rec = _simulate(bearing, condition, fault, w, fs, _MIDPOINT_SECONDS,
                                _REFERENCE_SEED)
            except ValueError as exc:  # width does not fit this bearing
                logger.debug("reference width %.3g mm skipped: %s", w, exc)
                continue
            acfs.append((w, _channel_acfs(rec, fs, band, n_lag)))
        acfs.sort(key=lambda item: item[0])
    names = tuple(acfs[0][1]) if acfs else ()
    acf_widths = tuple(w for w, _ in acfs)
    per_channel = tuple(tuple(d[n] for _, d in acfs) for n in names)
    return ReferenceCurve(tuple(widths), tuple(feats), tuple(profiles), channel,
                          tuple(predictions), acf_widths, names, per_channel, band)


def _prediction(curve: ReferenceCurve | None, fault: str,
                width_mm: float | None) -> ModelPrediction | None:
    """Return the model's envelope spectrum at the reference width nearest ``width_mm``.

    Without a width estimate, the middle reference width is shown.
    """
    if curve is None or not curve.predictions:
        return None
    if width_mm is None or not math.isfinite(width_mm) or width_mm <= 0:
        w, freqs, amp = curve.predictions[len(curve.predictions) // 2]
    else:
        w, freqs, amp = min(curve.predictions,
                            key=lambda item: abs(math.log(item[0] / width_mm)))
    return ModelPrediction(fault=fault, defect_width_mm=w, freqs=np.asarray(freqs),
                           amplitude=np.asarray(amp))


def _invert(curve: ReferenceCurve, fe: FamilyEnergy) -> tuple[float, float] | None:
    """Read the width off the reference: nearest point of the (log energy, profile) curve.

    The curve is interpolated in log width; each feature is scaled by its
    spread along the curve. The uncertainty combines the feature noise
    (propagated by re-reading at +-1 sigma of the energy) and the width range
    whose distance stays within 1 of the best.
    """
    w = np.asarray(curve.widths_mm, dtype=float)
    y = np.asarray(curve.features, dtype=float)
    p = np.asarray(curve.profiles, dtype=float)
    ok = np.isfinite(y) & (y > 0) & np.isfinite(p)
    f = fe.energy
    if ok.sum() < 3 or not math.isfinite(f) or f <= 0:
        return None
    w, ly, p = np.log(w[ok]), np.log(y[ok]), p[ok]
    if np.ptp(ly) < 0.1 and np.ptp(p) < 0.05:
        return None  # neither feature varies with width here
    fine = np.linspace(w[0], w[-1], 400)
    cy, cp = np.interp(fine, w, ly), np.interp(fine, w, p)
    sy = max(float(np.ptp(ly)), 0.1) / (w.size - 1)
    sp = max(float(np.ptp(p)), 0.05) / (w.size - 1)
    mp = fe.profile if math.isfinite(fe.profile) else float(np.median(p))

    def best(lf: float) -> tuple[int, np.ndarray]:
        d = ((cy - lf) / sy) ** 2 + ((cp - mp) / sp) ** 2
        return int(np.argmin(d)), d

    i, d = best(math.log(f))
    near = np.exp(fine[d <= d[i] + 2.0])
    # where the curve is flat many widths fit about as well: take their median, which
    # minimises the expected absolute error, and report their spread
    est = float(np.median(near))
    spread = 0.5 * float(near.max() - near.min())
    lo = math.exp(fine[best(math.log(max(f - fe.sigma, 0.05 * f)))[0]])
    hi = math.exp(fine[best(math.log(f + fe.sigma))[0]])
    sigma = math.hypot(0.5 * abs(hi - lo), spread)
    return est, max(sigma, 0.02 * est)


def severity(*, fault: str | None, x: np.ndarray | None, fs: float, ff: FaultFrequencies,
             strength_db: float | None, sr: float, bearing: BearingGeometry,
             condition: OperatingCondition, channel: str | None, model_supported: bool,
             cfg: DiagnosisConfig, spectra: tuple[Any, ...] | None = None,
             channel_data: dict[str, np.ndarray] | None = None
             ) -> tuple[SeverityEstimate, ModelPrediction | None]:
    """Estimate severity of the diagnosed fault (``fault`` None: no fault claimed).

    ``x`` is the decisive channel's signal (SI); ``channel_data`` optionally all
    analysed channels: the width is read on the model's channel along the load
    when it is among them, else on the decisive channel.
    """
    if fault is None:
        return no_severity(sr, "no fault claimed"), None
    index = strength_db
    if cfg.severity == "off" or x is None:
        return SeverityEstimate(level=SeverityLevel.INCIPIENT, defect_width_mm=None,
                                width_uncertainty_mm=None, sr=sr, index=index,
                                method="relative", note="severity estimation switched off"
                                ), None
    use_model = cfg.severity == "model" or (cfg.severity == "auto" and model_supported)
    try:
        curve = reference_curve(bearing, condition, fault, float(fs), channel or "",
                                cfg)
    except (CmtoolError, ValueError, RuntimeError) as exc:  # model reference is optional
        logger.warning("model reference unavailable: %s", exc)
        curve = None
    prediction = _prediction(curve, fault, None)
    if not use_model or curve is None:
        why = ("the transfer path from this machine's bearing to its sensor is unknown to the "
               "model, so the measured amplitude cannot be converted to a width; the index "
               "(family strength, dB) ranks recordings of one machine")
        if curve is None and use_model:
            why = "the model reference could not be computed"
        level = SeverityLevel.INCIPIENT if (index or 0) < 90 else SeverityLevel.MODERATE
        return SeverityEstimate(level=level, defect_width_mm=None, width_uncertainty_mm=None,
                                sr=sr, index=index, method="relative", note=why), prediction
    if spectra is None:
        spectra = high_band_spectra(x, fs, ff, cfg)
    # the reference is read at the kinematic lines (its slip is the model's), so is this
    fe = family_energy(spectra, ff.of(fault), cfg)
    f, df_ = fe.energy, fe.sigma
    fit = None
    width_channel = channel or ""
    if curve.acfs and curve.acf_band is not None:
        # read the width along the load (the reference's load direction): across it the
        # envelope depends on the realisation (slip, element phases), not only the width
        pool = dict(channel_data or {})
        pool.setdefault(width_channel, x)
        along = _load_channel(tuple(n for n in pool if n in curve.acf_channels))
        if along is not None:
            width_channel = along
        if width_channel in curve.acf_channels:
            refs = curve.acfs[curve.acf_channels.index(width_channel)]
            acf = envelope_acf(pool[width_channel], fs, curve.acf_band, refs[0].size)
            fit = read_width(curve.acf_widths_mm, refs, acf, fs, curve.acf_band)
    widths = ", ".join(f"{w:g}" for w in curve.widths_mm)
    if fit is not None:
        return SeverityEstimate(
            level=level_for_width(fit.width_mm, cfg), defect_width_mm=fit.width_mm,
            width_uncertainty_mm=fit.sigma_mm, sr=sr, index=index, method="model",
            note=(f"pulse duration and amplitude (envelope autocorrelation) read off the model "
                  f"reference at {widths} mm and their midpoints on {width_channel}: widths "
                  f"{fit.low_mm:.3g}-{fit.high_mm:.3g} mm fit, amplitude "
                  f"{fit.amplitude:.2f} x the reference's; family energy {f:.3g} "
                  f"(+-{df_:.2g})")), _prediction(curve, fault, fit.width_mm)
    inv = _invert(curve, fe)
    if inv is None:
        return SeverityEstimate(
            level=SeverityLevel.INCIPIENT, defect_width_mm=None, width_uncertainty_mm=None,
            sr=sr, index=index, method="relative",
            note="the model's reference feature does not vary with width here"), prediction
    width, sigma = inv
    return SeverityEstimate(
        level=level_for_width(width, cfg), defect_width_mm=width, width_uncertainty_mm=sigma,
        sr=sr, index=index, method="model",
        note=(f"family energy {f:.3g} (+-{df_:.2g}) read off the model reference at "
              f"{widths} mm")), _prediction(curve, fault, width)


def spectrum_signature(spectra: tuple[Any, ...], ff: FaultFrequencies,
                       cfg: DiagnosisConfig) -> np.ndarray:
    """Line-enhanced log envelope spectrum (segments averaged) up to the searched harmonics.

    ``log(max(A / median, 1))`` per bin, widened by a running maximum over
    +-2 bins so that small slip differences do not decorrelate it.
    """
    power = np.mean([np.asarray(s.amplitude) ** 2 for s in spectra], axis=0)
    amp = np.sqrt(power)
    df = float(spectra[0].df)
    top = int((cfg.n_harmonics + 0.5) * max(ff.bpfi, ff.bpfo, ff.two_bsf) / df)
    top = min(top, amp.size)
    lo = max(1, int(2.0 / df))
    seg = amp[lo:top]
    med = float(np.median(seg)) if seg.size else 1.0
    v = np.log(np.maximum(seg / (med if med > 0 else 1.0), 1.0))
    from scipy.ndimage import maximum_filter1d

    return maximum_filter1d(v, size=5, mode="nearest")


def _cosine(a: np.ndarray, b: np.ndarray) -> float:
    n = min(a.size, b.size)
    a, b = a[:n] - a[:n].mean(), b[:n] - b[:n].mean()
    den = float(np.linalg.norm(a) * np.linalg.norm(b))
    return float(a @ b / den) if den > 0 else 0.0


@functools.lru_cache(maxsize=32)
def fault_templates(bearing: BearingGeometry, condition: OperatingCondition, fs: float,
                    channel: str, cfg: DiagnosisConfig) -> dict[str, np.ndarray]:
    """Model-predicted envelope signatures of each fault at a mid width (cached)."""
    from ..bearing import fault_frequencies

    ff = fault_frequencies(bearing, condition)
    width = cfg.severity_widths_mm[len(cfg.severity_widths_mm) // 2]
    out = {}
    for f in ("inner_race", "outer_race", "rolling_element"):
        rec = _simulate(bearing, condition, f, width, fs, 2 * cfg.severity_seconds,
                        _REFERENCE_SEED + 1)
        name = channel if channel in rec.channel_names else rec.channel_names[-1]
        out[f] = spectrum_signature(high_band_spectra(rec.channel_si(name), fs, ff, cfg),
                                    ff, cfg)
    return out


def template_similarity(spectra: tuple[Any, ...], templates: dict[str, np.ndarray],
                        ff: FaultFrequencies, cfg: DiagnosisConfig) -> dict[str, float]:
    """Cosine similarity of the measured signature with each fault's model signature."""
    v = spectrum_signature(spectra, ff, cfg)
    return {f: _cosine(v, t) for f, t in templates.items()}
