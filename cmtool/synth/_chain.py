"""A measurement chain the bearing signal passes before it is a recording.

Between a bearing and a data file stand the machine's structure (resonances
that carry the impacts to the sensor), other sources (shaft harmonics, a gear
mesh, mains pickup), sensor and electronic noise, a sensitivity and a unit,
and a speed reading that is not exact. :class:`MeasurementChain` holds one
such chain; :meth:`MeasurementChain.random` draws one from documented ranges,
so that a detector can be tested on recordings whose path it was not built
on.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._validation import (
    as_signal,
    check_finite_number,
    check_in_range,
    check_int,
    check_option,
    check_positive,
    check_rng,
    check_snr_db,
    invalid,
    memory_shortfall,
    shown,
)
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import CmtoolWarning, InvalidParameterError
from ..recording import STANDARD_GRAVITY, Channel, Recording
from ..speed import SpeedProfile
from ._inputs import as_profile, check_covers, check_rate

__all__ = ["MeasurementChain", "Resonance"]

# what interference() holds per sample: the times, both race phases, the sum and a term
_BYTES_PER_INTERFERENCE_SAMPLE = 6 * 8


#: Lowest sample rate [Hz] :meth:`MeasurementChain.random` takes: its resonances lie
#: from 1 kHz up to 0.4 fs.
MIN_RANDOM_FS = 2500.0

# Highest resonance the structure filters, as a fraction of fs: the bilinear transform
# pre-warps the mode by tan(pi f / fs), which grows without bound at Nyquist.
_TOP = 0.49


@dataclass(frozen=True, slots=True)
class Resonance:
    """One structural mode between the bearing and the sensor.

    Attributes
    ----------
    frequency : float
        Natural frequency [Hz], > 0 (a mode at or above 0.49 fs is left out by
        :meth:`MeasurementChain.structure`, with a warning; a chain with none
        below is refused there).
    damping : float
        Damping ratio, above 0 (an undamped mode rings for ever) and up to 1
        (critical damping).
    gain : float
        Relative participation of the mode (finite; its sign is the mode shape's).

    Raises
    ------
    InvalidParameterError
        If a field is out of its range (a negative frequency or damping made
        the filter unstable, NaN made the output NaN).
    """

    frequency: float
    damping: float
    gain: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "frequency", check_positive("frequency", self.frequency))
        object.__setattr__(self, "damping", check_in_range(
            "damping", self.damping, "damping ratios above 0 and up to 1",
            lambda v: 0.0 < v <= 1.0))
        object.__setattr__(self, "gain", check_finite_number("gain", self.gain))


def _pink(n: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """Gaussian noise with a 1/f power spectrum (above the first bin), unit RMS."""
    spec = rng.standard_normal(n // 2 + 1) + 1j * rng.standard_normal(n // 2 + 1)
    f = np.arange(spec.size, dtype=np.float64)
    f[0] = 1.0
    x = np.fft.irfft(spec / np.sqrt(f), n)
    return x / np.std(x)


@dataclass(frozen=True, slots=True, kw_only=True)
class MeasurementChain:
    """Structure, interference, noise, sensor and speed reading of one recording.

    Attributes
    ----------
    resonances : tuple of Resonance
        The structural path (accelerance of each mode, summed).
    shaft_harmonics : tuple of float
        Amplitude (>= 0) of harmonics 1, 2, ... of each turning race, relative to
        the bearing signal's RMS (the same profile for both races, random phases).
    gear_teeth : int
        Teeth of a gear on the inner-race shaft (0: no gear).
    gear_amplitude : float
        Amplitude (>= 0) of the mesh line relative to the bearing signal's RMS; its
        second and third harmonics and sidebands at the shaft speed decay from it.
    mains_hz : float
        Mains frequency (50 or 60 Hz; 0: none), >= 0, with harmonics 2, 3 and 5.
    mains_amplitude : float
        Amplitude (>= 0) of the mains fundamental relative to the bearing signal's RMS.
    noise : {'white', 'pink'}
    snr_db : float
        Bearing signal power over noise power [dB] after the structure, from -300
        to 300 dB (as for :class:`cmtool.model.ModelParameters`).
    unit : {'g', 'm/s^2'}
    gain : float
        Sensor sensitivity factor applied to the data, > 0.
    speed_error : tuple of float
        Relative error of the (inner, outer) race speed the recording reports,
        each between -1 and 1 (exclusive: the reported speed keeps its sign).

    Raises
    ------
    InvalidParameterError
        If a field is out of its range.
    TypeError
        If ``resonances`` is not a sequence of :class:`Resonance`.
    """

    resonances: tuple[Resonance, ...] = (Resonance(5000.0, 0.05),)
    shaft_harmonics: tuple[float, ...] = ()
    gear_teeth: int = 0
    gear_amplitude: float = 0.0
    mains_hz: float = 0.0
    mains_amplitude: float = 0.0
    noise: Literal["white", "pink"] = "white"
    snr_db: float = 10.0
    unit: Literal["g", "m/s^2"] = "m/s^2"
    gain: float = 1.0
    speed_error: tuple[float, float] = (0.0, 0.0)
    _extra: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        # checked here, not where they are used: NaN gave a NaN signal, gain='2' a numpy
        # UFuncTypeError, speed_error=0.01 "cannot unpack non-iterable float"
        res = self.resonances
        if isinstance(res, Resonance) or not isinstance(res, tuple | list) or \
                not all(isinstance(r, Resonance) for r in res):
            raise TypeError(f"resonances must be a tuple of Resonance, got {res!r}")
        object.__setattr__(self, "resonances", tuple(res))
        shafts = self.shaft_harmonics
        if not isinstance(shafts, tuple | list):
            raise invalid("shaft_harmonics", "tuples of amplitudes >= 0", shafts)
        object.__setattr__(self, "shaft_harmonics", tuple(
            check_positive(f"shaft_harmonics[{m}]", a, allow_zero=True)
            for m, a in enumerate(shafts)))
        object.__setattr__(self, "gear_teeth", check_int("gear_teeth", self.gear_teeth,
                                                         minimum=0))
        for name in ("gear_amplitude", "mains_hz", "mains_amplitude"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name),
                                                          allow_zero=True))
        check_option("noise", self.noise, ("white", "pink"))
        object.__setattr__(self, "snr_db", check_snr_db("snr_db", self.snr_db))
        check_option("unit", self.unit, ("g", "m/s^2"))
        object.__setattr__(self, "gain", check_positive("gain", self.gain))
        errors = self.speed_error
        allowed = "pairs (inner, outer) of relative errors between -1 and 1 (exclusive)"
        if not isinstance(errors, tuple | list) or len(errors) != 2:
            raise invalid("speed_error", allowed, errors)
        object.__setattr__(self, "speed_error", tuple(
            check_in_range(f"speed_error[{k}]", e, "relative errors between -1 and 1 (exclusive)",
                           lambda v: -1.0 < v < 1.0) for k, e in enumerate(errors)))

    @classmethod
    def random(cls, rng: np.random.Generator | int | None, fs: float, *,
               snr_db: tuple[float, float] = (-5.0, 20.0)) -> MeasurementChain:
        """Draw a chain from the ranges below.

        - 1 to 3 resonances, log-uniform between 1 kHz and ``min(20 kHz, 0.4 fs)``,
          damping ratios 1-10 %, participations 0.3-1;
        - shaft harmonics 1-10 (a random number of them), amplitudes 0.05-2
          decaying as 1/k^0.5 (no shaft lines in a quarter of the chains);
        - a gear on the inner shaft in half of the chains (17-61 teeth, mesh
          amplitude 0.1-2 when the mesh lies below 0.45 fs);
        - mains at 50 or 60 Hz in half of them (amplitude 0.02-0.5);
        - white or pink noise at ``snr_db`` (uniform in the range);
        - unit g or m/s^2, sensitivity 1e-2 to 1e2 (log-uniform);
        - each race speed reported with an error of up to +-0.5 %.

        Raises
        ------
        InvalidParameterError
            If ``fs`` is below :data:`MIN_RANDOM_FS` (2500 Hz: no resonance range
            from 1 kHz to 0.4 fs) or above 1 GHz (as :meth:`apply`), or ``snr_db``
            is not a range ``(low, high)``, ``low <= high``, within +-300 dB.
        """
        fs = check_rate(fs)  # 1e308 Hz drew a chain that apply() then refused
        if fs < MIN_RANDOM_FS:  # numpy's "high - low < 0" from the resonance draw
            raise invalid("fs", f"sample rates of at least {MIN_RANDOM_FS:g} Hz (the chain's "
                          "resonances lie from 1 kHz up to 0.4 fs)", fs)
        try:
            lo, hi = snr_db
        except (TypeError, ValueError):
            raise invalid("snr_db", "ranges (low, high) in dB", snr_db) from None
        lo, hi = check_snr_db("snr_db[0]", lo), check_snr_db("snr_db[1]", hi)
        if lo > hi:
            raise invalid("snr_db", "ranges (low, high) with low <= high", snr_db)
        g = check_rng(rng)
        f_hi = min(20_000.0, 0.4 * fs)
        res = tuple(Resonance(float(math.exp(g.uniform(math.log(1000.0), math.log(f_hi)))),
                              float(g.uniform(0.01, 0.10)), float(g.uniform(0.3, 1.0)))
                    for _ in range(int(g.integers(1, 4))))
        if g.random() < 0.25:
            shafts: tuple[float, ...] = ()
        else:
            k = int(g.integers(1, 11))
            base = g.uniform(0.05, 2.0)
            shafts = tuple(float(base * g.uniform(0.3, 1.0) / math.sqrt(m))
                           for m in range(1, k + 1))
        gear = int(g.integers(17, 62)) if g.random() < 0.5 else 0
        mains = float(g.choice([50.0, 60.0])) if g.random() < 0.5 else 0.0
        return cls(resonances=res, shaft_harmonics=shafts, gear_teeth=gear,
                   gear_amplitude=float(g.uniform(0.1, 2.0)) if gear else 0.0,
                   mains_hz=mains, mains_amplitude=float(g.uniform(0.02, 0.5)) if mains else 0.0,
                   noise=str(g.choice(["white", "pink"])),  # type: ignore[arg-type]
                   snr_db=float(g.uniform(lo, hi)), unit=str(g.choice(["g", "m/s^2"])),  # type: ignore[arg-type]
                   gain=float(10 ** g.uniform(-2, 2)),
                   speed_error=(float(g.uniform(-0.005, 0.005)), float(g.uniform(-0.005, 0.005))))

    def structure(self, x: NDArray[np.float64], fs: float) -> NDArray[np.float64]:
        """Filter a force-like signal through the resonances (accelerance of each mode).

        The filters start in the steady state of the first sample (as if the signal
        had stood there before), not at rest: a first sample away from zero rings
        nothing.

        A mode at or above ``0.49 fs`` is left out (its digital filter would sit at
        Nyquist), with a :class:`~cmtool.exceptions.CmtoolWarning` naming it.

        Raises
        ------
        InvalidParameterError
            If no resonance lies below ``0.49 fs``: the structure would pass
            nothing of the bearing signal (and :meth:`apply` would return noise
            alone, whatever ``snr_db`` asks for), ``x`` is not finite numbers
            or ``fs`` not a positive number, or the filtered signal overflows
            float64 (a participation near 1e308).
        """
        # fs '20000' failed in a multiplication, -1 was reported as no resonance below -0.49 Hz
        fs = check_rate(fs)
        x = as_signal(x, "x")
        kept = tuple(r for r in self.resonances if r.frequency < _TOP * fs)
        out = ", ".join(f"{r.frequency:g} Hz" for r in self.resonances if r not in kept)
        top = f"{_TOP:g} fs = {_TOP * fs:g} Hz at fs = {fs:g} Hz"
        if not kept:
            raise InvalidParameterError(
                f"The measurement chain has no resonance below {top} (resonances: "
                f"{out or 'none'}), so its structure would pass nothing of the bearing signal; "
                "raise fs, give a lower resonance, or apply it with through_structure=False.")
        if out:
            warnings.warn(f"The measurement chain leaves out its resonance(s) at or above "
                          f"{top}: {out}.", CmtoolWarning, stacklevel=2)
        # scipy.signal takes about a second to import: paid here, not by `import cmtool.synth`
        from scipy import signal as _signal

        # A recording starts on a running machine, mid-motion: filtered from rest, the
        # resonances rang with the step from 0 to the first sample (a model source's
        # 1e-2 m/s^2 of low-frequency motion, 100 times its band at 4.6 kHz). Each filter
        # starts as if the signal had stood at its first value before (the steady state
        # of that value: no output from the accelerance, no step).
        y = np.zeros_like(x)
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
            for r in kept:
                w = 2 * fs * math.tan(math.pi * r.frequency / fs)  # pre-warped: exact peak
                b, a = _signal.bilinear([r.gain, 0.0, 0.0], [1.0, 2 * r.damping * w, w * w], fs)
                y += _signal.lfilter(b, a, x, zi=_signal.lfilter_zi(b, a) * x[..., :1])[0]
        if not np.all(np.isfinite(y)):  # a participation of 1e308 returned NaN without a word
            gains = ", ".join(f"{r.gain:g}" for r in kept)
            raise InvalidParameterError(
                f"The measurement chain's structure overflows float64 on this signal (peak "
                f"{float(np.max(np.abs(x))):.3g}; resonance gains {gains}): give the "
                "participations relative to one another (of order 1).")
        return y

    def interference(self, n: int, fs: float, speed: OperatingCondition | SpeedProfile,
                     level: float, rng: np.random.Generator | int | None
                     ) -> NDArray[np.float64]:
        """Shaft harmonics of both races, the gear mesh and mains, at ``level`` RMS units.

        Parameters
        ----------
        n : int
            Samples, >= 1.
        fs : float
            Sample rate [Hz].
        speed : OperatingCondition or SpeedProfile
            Race speeds; a profile must cover the signal, ``[0, n / fs]``.
        level : float
            RMS unit of the amplitudes (the bearing signal's), >= 0.
        rng : Generator, int or None

        Raises
        ------
        InvalidParameterError
            For an ``n``, ``fs``, ``level`` or ``rng`` out of its range (``fs`` at
            most 1 GHz; ``n`` samples that memory can hold), or a speed profile
            that does not cover ``[0, n / fs]``.
        TypeError
            If ``speed`` is neither an OperatingCondition nor a SpeedProfile.
        """
        # checked: n = 0 failed with an IndexError, an int rng or a condition with an
        # AttributeError, fs = 0 in the profile's time check, a NaN level gave NaN
        n = check_int("n", n, minimum=1)
        fs = check_rate(fs)
        # an int product: float(10**400) raised an OverflowError
        short = memory_shortfall(_BYTES_PER_INTERFERENCE_SAMPLE * n)
        if short is not None:  # numpy's MemoryError or "Maximum allowed size exceeded"
            # n = 10**300 printed all 301 digits; beyond float64, its size in bits
            count = f"{n:.15g}" if n < 1e300 else shown(n)
            raise InvalidParameterError(f"MeasurementChain.interference cannot hold "
                                        f"n = {count} samples: {short}; ask for fewer.")
        speed = as_profile(speed)
        check_covers(speed, n / fs)  # its last speed was held beyond its last knot
        level = check_positive("level", level, allow_zero=True)
        rng = check_rng(rng)
        t = np.arange(n) / fs
        phase = speed.phase_at(t)  # [rev] of the inner and the outer race
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
            out = np.zeros(n)
            for row in (0, 1):
                if not np.any(phase[row]):
                    continue
                for m, a in enumerate(self.shaft_harmonics, start=1):
                    out += level * a * math.sqrt(2) * np.cos(2 * np.pi * m * phase[row]
                                                            + rng.uniform(0, 2 * np.pi))
            if self.gear_teeth:
                mesh = self.gear_teeth * phase[0]
                # the fastest mesh over the signal: a speed peaks at a knot inside it, too (the
                # ends alone let a harmonic beyond Nyquist through at the top of a run-up and down)
                (low, high), _ = speed.speed_range(float(t[0]), float(t[-1]))
                f_mesh = self.gear_teeth * max(abs(low), abs(high))
                for h in (1, 2, 3):
                    if h * f_mesh >= 0.45 * fs:
                        break
                    amp = level * self.gear_amplitude * math.sqrt(2) / h
                    for s in (-2, -1, 0, 1, 2):
                        out += amp * (0.3 ** abs(s)) * np.cos(
                            2 * np.pi * (h * mesh + s * phase[0]) + rng.uniform(0, 2 * np.pi))
            if self.mains_hz:
                for h, a in ((1, 1.0), (2, 0.3), (3, 0.5), (5, 0.2)):
                    if h * self.mains_hz < 0.45 * fs:
                        out += level * self.mains_amplitude * a * math.sqrt(2) * np.cos(
                            2 * np.pi * h * self.mains_hz * t + rng.uniform(0, 2 * np.pi))
        if not np.all(np.isfinite(out)):  # 1e308 gave inf and NaN with RuntimeWarnings
            raise InvalidParameterError(
                f"The measurement chain's interference overflows float64: shaft_harmonics "
                f"{list(self.shaft_harmonics)}, gear_amplitude {self.gear_amplitude:g} and "
                f"mains_amplitude {self.mains_amplitude:g} times the level {level:.3g}; give "
                "the amplitudes relative to the bearing signal's RMS.")
        return out

    def apply(self, source: NDArray[np.float64], fs: float,
              speed: OperatingCondition | SpeedProfile, *,
              rng: np.random.Generator | int | None = None,
              through_structure: bool = True) -> NDArray[np.float64]:
        """Return the measured signal (in ``unit``, times ``gain``) of a bearing source.

        Parameters
        ----------
        source : array_like, shape (n,)
            One channel of finite samples (at least 2 with pink noise).
        fs : float
            Sample rate [Hz].
        speed : OperatingCondition or SpeedProfile
            Race speeds, for the shaft and gear lines; a profile must cover the
            signal, ``[0, n / fs]`` (as for :func:`cmtool.model.simulate`).
        rng : Generator, int or None
        through_structure : bool
            Filter the source through the resonances (else add it as it is).

        Returns
        -------
        ndarray, shape (n,)

        Raises
        ------
        InvalidParameterError
            If ``fs`` is not a sample rate (> 0, at most ``MAX_FS`` = 1 GHz), if
            ``source`` is not one channel of finite samples (of a finite RMS after
            the structure), or holds a single
            sample with pink noise (a 1/f spectrum of one bin has no spread), or,
            through the structure, no resonance lies below ``0.49 fs``
            (:meth:`structure`; one above is left out with a warning), or a speed
            profile does not cover the signal, ``[0, n / fs]``.
        TypeError
            If ``speed`` is neither an OperatingCondition nor a SpeedProfile.
        """
        fs = check_rate(fs)
        check_option("noise", self.noise, ("white", "pink"))
        check_option("unit", self.unit, ("g", "m/s^2"))
        snr_db = check_snr_db("snr_db", self.snr_db)  # -1e6 dB overflowed 10 ** (-snr_db / 20)
        g = check_rng(rng)
        speed = as_profile(speed)
        x = as_signal(source, "source")
        if x.ndim != 1:  # a 2-D source failed in a broadcast with the noise
            raise invalid("source", "one-dimensional arrays (one channel)",
                          f"an array of shape {x.shape}")
        if self.noise == "pink" and x.size < 2:  # _pink divided by a zero std: [inf]
            raise invalid("source", "arrays of at least 2 samples with pink noise",
                          f"an array of {x.size} sample")
        x = np.asarray(x, dtype=np.float64)
        check_covers(speed, x.size / fs)  # before the structure's filtering
        y = self.structure(x, fs) if through_structure else x.copy()
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
            level = float(np.std(y)) or 1.0
        if not math.isfinite(level):  # was refused as a NaN 'level' of interference()
            raise invalid("source", "signals whose RMS (after the structure) is a finite "
                          "number", f"an RMS of {level}")
        y += self.interference(y.size, fs, speed, level, g)
        noise = _pink(y.size, g) if self.noise == "pink" else g.standard_normal(y.size)
        y += noise * level * 10 ** (-snr_db / 20)
        if self.unit == "g":
            y /= STANDARD_GRAVITY
        with np.errstate(over="ignore"):  # refused below, not warned
            out = y * self.gain
        if not np.all(np.isfinite(out)):  # gain = 1e308 gave inf with a RuntimeWarning
            peak = float(np.max(np.abs(y)))
            raise invalid("gain", f"sensitivities under which the measured signal is finite "
                          f"(its peak before the gain is {peak:.3g} {self.unit}: at most "
                          f"{np.finfo(np.float64).max / peak:.3g})", self.gain)
        return out

    def reported(self, condition: OperatingCondition) -> OperatingCondition:
        """Return the operating condition as the recording states it (speed error included)."""
        if not isinstance(condition, OperatingCondition):
            raise TypeError(f"condition must be an OperatingCondition, got "
                            f"{type(condition).__name__}")
        ei, eo = self.speed_error
        return OperatingCondition(inner_race_hz=condition.inner_race_hz * (1 + ei),
                                  outer_race_hz=condition.outer_race_hz * (1 + eo),
                                  radial_load=condition.radial_load)

    def recording(self, source: NDArray[np.float64], fs: float, bearing: BearingGeometry,
                  condition: OperatingCondition, *, rng: np.random.Generator | int | None = None,
                  through_structure: bool = True, channel: str = "acc0") -> Recording:
        """Return a measured recording: one channel, the bearing and the reported speeds only."""
        data = self.apply(source, fs, condition, rng=rng, through_structure=through_structure)
        return Recording(data=data[None, :], fs=fs,
                         channels=[Channel(name=channel, unit=self.unit)],
                         bearing=bearing, condition=self.reported(condition))
