"""One channel through the stages: conditioning, band spectra, every family in every band.

:func:`plan` fixes, from the kinematics and the recording's sample rate and
length alone, what is analysed (bands, envelope range, floor width, segment
length) or why nothing can be. :func:`analyse_channel` then keeps, for each
fault family, the band where its evidence is strongest, with what is needed
to test it again with another family's lines taken out
(:func:`explain_away`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..bearing import FaultFrequencies
from ._conditioning import condition
from ._config import DiagnosisConfig
from ._family import FamilyMatch, Prepared, known_line_mask, line_mask, match_family
from ._fault_phase import PhaseDomains
from ._inputs import ChannelScale
from ._lines import FaultLines, fault_lines, healthy_lines
from ._spectra import BandSpectrum, band_spectra, demodulation_bands, resampled_band_spectra

__all__ = ["ChannelAnalysis", "Plan", "Tested", "analyse_channel", "explain_away", "plan"]


@dataclass(frozen=True, slots=True)
class Plan:
    """What is analysed for one recording (or ``problem``: why nothing can be)."""

    lines: tuple[FaultLines, ...]
    known: tuple[tuple[float, float], ...]
    bands: tuple[tuple[float, float], ...]
    f_max: float
    floor_hz: float
    low_hz: float
    segment: int | None
    load_zone: float
    problem: str | None = None


def plan(ff: FaultFrequencies, fs: float, n: int, cfg: DiagnosisConfig) -> Plan:
    """Bands, envelope range and segment length for this bearing, speed, fs and length."""
    lines = fault_lines(ff)
    known = healthy_lines(ff, cfg.speed_tolerance, cfg.tolerance)
    k = cfg.n_harmonics
    f0s = [ln.f0 for ln in lines]
    empty = Plan(lines, known, (), 0.0, 0.0, 0.0, None, ff.load_zone)
    if min(f0s) <= 0:
        return replace(empty, problem="the races do not turn relative to each other: no fault "
                                      "line")
    f0max, f0min = max(f0s), min(f0s)
    fm = max(ln.modulation for ln in lines)
    duration = n / fs
    if duration * f0min < cfg.min_cycles:
        return replace(empty, problem=f"the recording holds {duration * f0min:.1f} periods of "
                                      f"the lowest fault line ({f0min:.2f} Hz); at least "
                                      f"{cfg.min_cycles:g} are needed")
    # the sample rate first: too low a rate would else be blamed on segment_seconds
    bands = demodulation_bands(fs, 2.0 * f0max, (k + 1) * f0max, cfg.max_level)
    if not bands:
        need = 2.0 * (2.0 + k + 1) * f0max / 0.98
        # .6g: a speed of 1e300 rpm would else print a 300-digit number
        return replace(empty, problem=f"the sample rate ({fs:g} Hz) leaves no demodulation "
                                      f"band above {k} harmonics of {f0max:.6g} Hz; at least "
                                      f"{need:.6g} Hz is needed")
    seg = int(cfg.segment_seconds * fs)
    if seg < 2:
        return replace(empty, problem=f"a segment of {cfg.segment_seconds:g} s holds {seg} "
                                      f"samples at {fs:g} Hz; at least 2 are needed "
                                      "(segment_seconds)")
    seg_n = min(n, seg)
    df = fs / seg_n
    if df > 0.25 * f0min:
        return replace(empty, problem=f"the resolution ({df:.2f} Hz) cannot separate lines "
                                      f"{f0min:.2f} Hz apart")
    f_max = (k + 0.5) * f0max * (1 + cfg.tolerance) + (cfg.sideband_orders + 0.5) * fm
    floor_hz = max(0.25 * f0min, cfg.floor_hz)
    return Plan(lines, known, tuple(bands), f_max, floor_hz, 0.5 * f0min,
                seg if n > seg else None, ff.load_zone)


@dataclass(frozen=True, slots=True, eq=False)
class Tested:
    """A family's best match with the spectrum and masks it was tested on."""

    match: FamilyMatch
    prepared: Prepared
    lines: FaultLines
    channel: str
    impulsive: bool
    domain: int = 0

    @property
    def spectrum(self) -> BandSpectrum:
        """The band spectrum the match was read on."""
        return self.prepared.specs[0]


@dataclass(frozen=True, slots=True, eq=False)
class ChannelAnalysis:
    """Per fault family, its strongest evidence on one channel."""

    name: str
    best: dict[str, Tested]
    n_tests: int
    conditioned: NDArray[np.float64] | None


def analyse_channel(name: str, x: Any, n: int, fs: float, scale: ChannelScale,
                    ff: FaultFrequencies, p: Plan, cfg: DiagnosisConfig, *,
                    in_memory: bool, domains: PhaseDomains | None = None,
                    speed: Any = None) -> ChannelAnalysis:
    """Condition one channel, demodulate every band, test every family in each.

    With ``domains`` (race speeds that change), each family is read in its own
    phase's domain (:mod:`._fault_phase`); the recording is then in memory.
    """
    conditioned = None
    if in_memory:
        y = condition(scale.normalise(x), fs, ff, cfg.preprocess if domains is None else
                      _speed_free(cfg.preprocess), cfg.speed_tolerance)
        conditioned = y
        if domains is None:
            by_domain = [band_spectra(y, fs, p.bands, f_max=p.f_max, floor_hz=p.floor_hz,
                                      segment=p.segment)]
        else:
            by_domain = resampled_band_spectra(
                y, fs, p.bands, domains.resampler(speed, n, fs, p.f_max), len(domains.warps),
                f_max=p.f_max, f_envelope=domains.envelope_hz(p.f_max), floor_hz=p.floor_hz)
    else:  # a file too long for memory: read segment by segment, no conditioning
        by_domain = [band_spectra(x, fs, p.bands, f_max=p.f_max, floor_hz=p.floor_hz, n=n,
                                  segment=p.segment, transform=scale.normalise)]
    specs = by_domain[0]
    eligible = [b for b, s in enumerate(specs) if s.kurtosis >= cfg.min_kurtosis]
    # only an impulsive band can hold a defect's family; with none, every band is read
    rows = eligible or list(range(len(specs)))
    best: dict[str, Tested] = {}
    for d, domain_specs in enumerate(by_domain):
        if domains is None:
            lines, known, load_zone = p.lines, p.known, p.load_zone
        else:
            lines = tuple(ln for ln in domains.lines if domains.domain[ln.fault] == d)
            known, load_zone = domains.known[d], domains.load_zone[d]
        tested = [domain_specs[b] for b in rows]
        m_bins, df = tested[0].ratio.size, tested[0].df
        ratio = np.stack([s.ratio for s in tested])
        mask = known_line_mask(ratio, df, known, min_ratio=10.0 ** (cfg.shaft_line_db / 10.0))
        # the healthy bearing's own load-zone (varying-compliance) line is no defect evidence
        exclude = (line_mask(m_bins, df, [load_zone], load_zone * cfg.speed_tolerance)
                   if load_zone > 0 else None)
        prep = Prepared(tested, mask, exclude, ratio=ratio)
        for ln in lines:
            b, match = match_family(prep, ln, n_harmonics=cfg.n_harmonics,
                                    tolerance=cfg.tolerance,
                                    sideband_orders=cfg.sideband_orders, low_hz=p.low_hz)
            best[ln.fault] = Tested(match, prep.band(b), ln, name, bool(eligible), d)
    return ChannelAnalysis(name=name, best=best, n_tests=len(specs) * len(p.lines),
                           conditioned=conditioned)


def _speed_free(preprocess: str) -> str:
    # synchronous averaging needs constant speeds; the other chains do not look at the speed
    return "none" if preprocess == "synchronous" else preprocess


# a predicted line is taken as present where the spectrum stands 6 dB over its floor there
# (noise reaches that in e^-4, 2 % of the bins)
_PRESENT = 4.0


def explain_away(given: Tested, tested: Tested, cfg: DiagnosisConfig, low_hz: float
                 ) -> FamilyMatch:
    """Re-test ``tested`` without the lines that ``given`` explains.

    Every line the ``given`` hypothesis predicts (its harmonics at the scale it
    fitted and their sidebands up to ``sideband_orders``) that stands out in
    the tested spectrum is taken out, with half of the +-1 % a line may spread
    over, so that another family's lines that coincide with them (a sideband
    landing on another fault line, say) count for neither. Families read in
    different phase domains share no lines: nothing is taken out.
    """
    if given.domain != tested.domain:
        return tested.match
    spec = tested.spectrum
    ln, scale = given.lines, given.match.scale
    step = 0.5 if ln.half_orders else 1.0
    orders = np.arange(step, cfg.n_harmonics + step / 2, step)
    sides = (np.arange(-cfg.sideband_orders, cfg.sideband_orders + 1) if ln.modulation > 0
             else np.zeros(1))
    centres = (orders[:, None] * scale * ln.f0 + sides[None, :] * ln.modulation).ravel()
    centres = centres[(centres > 0) & (centres < (spec.ratio.size - 2) * spec.df)]
    idx = np.rint(centres / spec.df).astype(np.int64)
    reach = np.maximum(1, np.rint(0.005 * centres / spec.df).astype(np.int64))
    present = [c for c, i, r in zip(centres, idx, reach, strict=True)
               if spec.ratio[max(i - r, 0):i + r + 1].max() >= _PRESENT]
    other = line_mask(spec.ratio.size, spec.df, present, relative=0.005)
    return match_family(tested.prepared, tested.lines, n_harmonics=cfg.n_harmonics,
                        tolerance=cfg.tolerance, sideband_orders=cfg.sideband_orders,
                        low_hz=low_hz, exclude=other)[1]
