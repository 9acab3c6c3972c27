"""Order tracking on each fault's own phase, for race speeds that change during the recording.

With a speed profile, every kinematic line has a phase
``theta(t) = a phi_i(t) + b phi_o(t)`` (:func:`cmtool.bearing.fault_line_coefficients`),
and a defect strikes once per unit of its fault line's phase however both
speeds move. Each band is still demodulated in fixed Hz (the structure's
resonances do not move with the speed); its squared envelope is then
resampled at uniform steps of

    psi(t) = T (theta(t) - theta(0)) / (theta(T) - theta(0)),

the fault's phase counted in seconds of its mean rate over the recording of
length ``T``. In ``psi`` the impacts are periodic at the mean fault line, so
the constant-speed analysis applies unchanged, bin for bin: the same bands,
floors, families and rules.

Every fault line of a bearing with one row of elements turns with the races'
*relative* speed (BPFO, BPFI and BSF are fixed multiples of ``f_i - f_o``),
so one resampling serves all three hypotheses; each gets its own only for a
geometry where that does not hold. The modulations (each race's speed, the
cage's) and the shaft harmonics follow the relative speed only while the two
race speeds keep their ratio: where they drift apart, a sideband is searched
over the range it drifts over (up to ``_SIDEBAND_DRIFT``) and is not
predicted beyond, and a healthy comb that does not follow is neither
predicted nor masked (it smears into the floor).

Resampling: the squared envelope is low-passed in the frequency domain to
what ``psi`` needs (``f_max`` times the highest rate ratio), brought to four
times that rate, and read at the ``psi`` grid with cubic (Keys) interpolation;
the grid's rate leaves room for what the slowest stretch folds back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import fft as _fft

from ..bearing import BearingGeometry, fault_line_coefficients
from ..speed import SpeedProfile
from ._lines import LINE_LABELS, Comb, FaultLines

__all__ = ["PhaseDomains", "Warp", "phase_domains"]

_GRID = 4097  # time points at which the rate ratios are checked (the profile is piecewise linear)
_OVERSAMPLE = 4.0  # envelope rate over its highest frequency kept, for the cubic interpolation
_MIN_RATIO = 0.2  # a line slower than this fraction of its mean cannot be tracked
_SIDEBAND_SPREAD = 0.01  # how well the modulation rate is known at constant speeds
# sidebands are still predicted while the modulation drifts against the fault line by up to
# this much (searched over the drift), and not beyond (they smear into the floor)
_SIDEBAND_DRIFT = 0.1


@dataclass(frozen=True, slots=True, eq=False)
class Warp:
    """The map from time to one line's phase, in seconds of its mean rate."""

    coefficients: tuple[float, float]
    mean_hz: float
    ratio_min: float
    ratio_max: float

    def psi(self, speed: SpeedProfile, t: NDArray[np.float64], duration: float
            ) -> NDArray[np.float64]:
        """``psi`` at times ``t`` [s]: increasing from 0 at ``t = 0`` to ``duration``."""
        a, b = self.coefficients
        ph = speed.phase_at(np.concatenate([[0.0, duration], t]))
        theta = a * ph[0] + b * ph[1]
        return (theta[2:] - theta[0]) / (theta[1] - theta[0]) * duration


@dataclass(frozen=True, slots=True, eq=False)
class PhaseDomains:
    """The resampling domains of one recording and what each hypothesis reads in its own.

    Attributes
    ----------
    warps : tuple of Warp
        One per distinct phase.
    domain : dict of str to int
        The warp each fault hypothesis is read in.
    lines : tuple of FaultLines
        The hypotheses at their mean rates; a modulation that does not turn with
        the fault is 0 (not predicted).
    known : tuple of tuple of Comb
        Per warp, the healthy combs that turn with it, at their apparent rates.
    load_zone : tuple of float
        Per warp, the apparent load-zone rate (0 where it does not turn with it).
    spread : float
        The largest relative change of a fault line's rate over the recording.
    problem : str or None
        Why the recording cannot be order tracked.
    """

    warps: tuple[Warp, ...]
    domain: dict[str, int]
    lines: tuple[FaultLines, ...]
    known: tuple[tuple[Comb, ...], ...]
    load_zone: tuple[float, ...]
    spread: float
    problem: str | None = None

    def envelope_hz(self, f_max: float) -> float:
        """Highest envelope frequency [Hz] needed in time for ``f_max`` in every domain."""
        return 1.05 * f_max * max(w.ratio_max for w in self.warps)

    def resampler(self, speed: SpeedProfile, n: int, fs: float, f_max: float):
        """Return ``resample(env)`` for :func:`._spectra.resampled_band_spectra`.

        The grids depend only on the recording's length and rate and on ``f_max``,
        so they are computed once and serve every band and channel.
        """
        duration = n / fs
        m = int(math.ceil(f_max * duration)) + 2
        top = max(w.ratio_max for w in self.warps)
        low = min(w.ratio_min for w in self.warps)
        f_cut = self.envelope_hz(f_max)
        n_low = _fft.next_fast_len(int(math.ceil(2 * _OVERSAMPLE * f_cut * duration)), real=True)
        n_psi = _fft.next_fast_len(max(2 * m, int(math.ceil(
            1.1 * f_max * (1.0 + top / low) * duration))), real=True)
        t_low = np.arange(n_low) * (duration / n_low)
        grid = np.arange(n_psi) * (duration / n_psi)
        taps = []
        for w in self.warps:
            # where each uniform psi step falls on the envelope's time grid (psi increases)
            u = np.interp(grid, w.psi(speed, t_low, duration), np.arange(n_low, dtype=float))
            i = np.floor(u).astype(np.int64)
            f = (u - i).astype(np.float32)
            weights = np.stack([((-0.5 * f + 1.0) * f - 0.5) * f,
                                (1.5 * f - 2.5) * f * f + 1.0,
                                ((-1.5 * f + 2.0) * f + 0.5) * f,
                                (0.5 * f - 0.5) * f * f])
            index = np.stack([(i + k) % n_low for k in (-1, 0, 1, 2)])
            taps.append((index, weights))
        window = np.hanning(n_psi).astype(np.float32)
        keep = n_low // 2 + 1

        def resample(env: NDArray[np.float32]) -> NDArray[np.float64]:
            spec = _fft.rfft(env)
            low_spec = np.zeros(keep, dtype=spec.dtype)
            k = min(keep, spec.size)
            low_spec[:k] = spec[:k]
            slow = _fft.irfft(low_spec, n=n_low)  # the envelope up to f_cut, at 2x4 f_cut
            out = np.empty((len(taps), m))
            for d, (index, weights) in enumerate(taps):
                y = np.einsum("kn,kn->n", weights, slow[index])
                y -= y.mean()
                y *= window
                out[d] = np.abs(_fft.rfft(y)[:m]) ** 2
            return out

        return resample


def _rates(bearing: BearingGeometry, speed: SpeedProfile, duration: float
           ) -> tuple[dict[str, tuple[float, float]], NDArray[np.float64]]:
    coeff = fault_line_coefficients(bearing)
    t = np.linspace(0.0, duration, _GRID)
    return coeff, speed.speed_at(t)


def _rate(coeff: tuple[float, float], speeds: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.abs(coeff[0] * speeds[0] + coeff[1] * speeds[1])


def _apparent(rate: NDArray[np.float64], warp_rate: NDArray[np.float64]
              ) -> tuple[float, float]:
    """Mean apparent rate in a warp's domain, and its relative spread."""
    with np.errstate(divide="ignore", invalid="ignore"):
        seen = rate / warp_rate
    mean = float(np.mean(seen))
    if not math.isfinite(mean) or mean <= 0:
        return 0.0, math.inf
    return mean, float((seen.max() - seen.min()) / mean)


def phase_domains(bearing: BearingGeometry, speed: SpeedProfile, duration: float,
                  lines: tuple[FaultLines, ...], known: tuple[Comb, ...],
                  speed_tolerance: float) -> PhaseDomains | None:
    """Return the domains to read each hypothesis in, or None when the speeds hold still.

    None means every fault line's rate stays within ``speed_tolerance`` of its
    mean: the constant-speed analysis at the mean speeds reads it as well.
    """
    coeff, speeds = _rates(bearing, speed, duration)
    warps: list[Warp] = []
    domain: dict[str, int] = {}
    spread = 0.0
    rates = {}
    problem = None
    for ln in lines:
        r = _rate(coeff[ln.line], speeds)
        rates[ln.fault] = r
        mean = float(np.mean(r))
        if mean <= 0:
            problem = f"the {LINE_LABELS[ln.line]} line does not turn"
            continue
        lo, hi = float(r.min() / mean), float(r.max() / mean)
        spread = max(spread, hi - lo)
        if lo < _MIN_RATIO:
            problem = (f"the {LINE_LABELS[ln.line]} rate falls to {100 * lo:.0f} % of its mean "
                       "during the recording: its phase cannot be tracked")
        for d, w in enumerate(warps):  # the same phase as a warp already made?
            _, s = _apparent(r, _rate(w.coefficients, speeds))
            if s <= 1e-9:
                domain[ln.fault] = d
                break
        else:
            domain[ln.fault] = len(warps)
            warps.append(Warp(coeff[ln.line], mean, lo, hi))
    if spread <= speed_tolerance and problem is None:
        return None
    if problem is not None:
        return PhaseDomains((), {}, lines, (), (), spread, problem)
    warp_rates = [_rate(w.coefficients, speeds) / w.mean_hz for w in warps]
    out_lines = []
    for ln in lines:
        wr = warp_rates[domain[ln.fault]]
        f0, _ = _apparent(rates[ln.fault], wr)
        fm, s = _apparent(_rate(coeff[ln.modulation_line], speeds), wr)
        out_lines.append(ln.at(f0, fm if s <= _SIDEBAND_DRIFT else 0.0,
                               max(_SIDEBAND_SPREAD, s / 2)))
    known_d, load_zone = [], []
    for wr in warp_rates:
        combs = []
        for c in known:
            rate = (_rate(coeff[c.line], speeds) if c.line is not None
                    else np.full(wr.size, c.f))
            f, s = _apparent(rate, wr)
            if s <= c.tol:
                combs.append(c._replace(f=f))
        known_d.append(tuple(combs))
        f, s = _apparent(_rate(coeff["load_zone"], speeds), wr)
        load_zone.append(f if s <= speed_tolerance else 0.0)
    return PhaseDomains(tuple(warps), domain, tuple(out_lines), tuple(known_d),
                        tuple(load_zone), spread)
