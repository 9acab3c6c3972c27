"""``diagnose()``: the sequence of stages, nothing else.

1. inputs: bearing, speeds, channels (:mod:`._inputs`);
2. plan: bands and ranges from the kinematics, or why nothing can be
   analysed (:mod:`._analysis`);
3. per channel: scale, conditioning, band spectra, every family in every
   band (:mod:`._analysis`, :mod:`._spectra`, :mod:`._family`);
4. the rules (:mod:`._decision`);
5. severity: width from the entry-to-impact time, level (:mod:`._severity`);
6. the result (:mod:`._results`).

With a speed profile each family is read on its fault phase
(:mod:`._fault_phase`); without one, a speed that visibly changes makes the
result inconclusive (:mod:`._speed_check`).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Iterable
from dataclasses import replace
from typing import Any

from ..bearing import BearingGeometry, OperatingCondition, fault_frequencies
from ..exceptions import InvalidParameterError, RecordingError
from ..recording import Recording
from ..speed import SpeedProfile
from ._analysis import Tested, analyse_channel, explain_away, plan
from ._config import DiagnosisConfig
from ._decision import decide, is_confirmed
from ._fault_phase import phase_domains
from ._inputs import (
    channel_scale,
    pick_channels,
    replaced_speeds_note,
    resolve_inputs,
    si_unit,
)
from ._lines import speed_error_note
from ._results import DiagnosisResult, FaultEvidence, Verdict
from ._severity import no_severity, severity
from ._speed_check import speed_change

__all__ = ["diagnose"]

logger = logging.getLogger(__name__)


def diagnose(recording: Recording | str | os.PathLike[str] | Any, *,
             bearing: BearingGeometry | str | None = None,
             condition: OperatingCondition | None = None,
             channel: str | int | list[str] | None = None,
             config: DiagnosisConfig | None = None,
             speed: SpeedProfile | None = None) -> DiagnosisResult:
    """Diagnose the bearing of a recording: fault type, evidence and severity.

    Parameters
    ----------
    recording : Recording, path or open recording
        A :class:`~cmtool.Recording`, the path of a recording file (any format
        :func:`cmtool.io.read_recording` detects and reads without options; a
        CSV or CWRU file, which needs ``fs=``, is refused with that said: read
        it with ``read_recording`` first), or an object of
        :func:`cmtool.io.open_recording`. A cmtool HDF5 file (its path or an
        open recording) with more than ``config.max_memory_samples`` samples
        per channel is read segment by segment; a shorter one is read whole,
        either way it is given.
    bearing : BearingGeometry, str or None, optional
        The bearing (or a catalogue name / geometry file); default the recording's.
    condition : OperatingCondition or None, optional
        Signed race speeds and load; default the recording's. Given, it
        replaces the recording's speed profile too (constant speeds).
    channel : str, int, sequence or None, optional
        Channel(s) to analyse, by name (str) or index (int, not bool), or a sequence
        (or 1-D array) of them; default every acceleration channel. Another type is a
        TypeError.
    config : DiagnosisConfig or None, optional
    speed : SpeedProfile or None, optional
        Race speeds against time (from the recording's first sample); default
        the recording's profile, if any. When a fault line's rate changes by
        more than ``config.speed_tolerance`` over the recording, each family is
        read on its own fault phase (order tracking, see
        :mod:`cmtool.diagnose._fault_phase`). Given with ``condition``, the
        speeds are the profile's: only the condition's load is used.

    Returns
    -------
    DiagnosisResult

    Raises
    ------
    InvalidParameterError
        Missing bearing or speeds, or a bad option.
    RecordingError
        An unreadable file, an unknown channel, or a recording of one sample per
        channel (no signal: in memory as in a file).
    TypeError
        A ``channel`` or ``config`` of another type.

    Notes
    -----
    One decision path for every recording: nothing depends on where it came
    from, on its channel names or on its amplitude scale. Each channel is
    normalised, optionally conditioned, and demodulated in every band of a
    1/3-binary tree; in each band's squared-envelope spectrum every fault
    family (harmonics of the two-race fault lines, one common slip scale) is
    tested against the spectrum's own unexplained lines; the rules of
    :mod:`cmtool.diagnose._decision` decide. See ``docs/diagnosis.md``. The
    function keeps no state and is safe to call from many threads.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool import Channel, OperatingCondition, Recording, example_bearing
    >>> rng = np.random.default_rng(0)
    >>> rec = Recording(data=rng.normal(size=(1, 40000)), fs=20000.0,
    ...                 channels=[Channel(name="acc", unit="m/s^2")],
    ...                 bearing=example_bearing(),
    ...                 condition=OperatingCondition.from_rpm(3000))
    >>> print(diagnose(rec).fault)
    healthy
    """
    cfg = DiagnosisConfig() if config is None else config
    if not isinstance(cfg, DiagnosisConfig):
        raise TypeError(f"config must be a DiagnosisConfig, got {type(cfg).__name__}")
    if isinstance(recording, str | os.PathLike):
        from ..io import detect_format, open_recording, read_recording

        # the reader selection of the CLI (monitor._jobs): only cmtool HDF5 reads lazily
        if detect_format(recording) != "cmtool-h5":
            return _diagnose(read_recording(recording), bearing, condition, channel, cfg, speed)
        with open_recording(recording) as handle:
            return _diagnose(_source(handle, cfg), bearing, condition, channel, cfg, speed)
    if not isinstance(recording, Recording) and not hasattr(recording, "channel_view"):
        raise TypeError("recording must be a Recording, a path or an open recording, got "
                        f"{type(recording).__name__}")
    if hasattr(recording, "check_open"):  # a closed file could else end inconclusive
        recording.check_open()
    return _diagnose(_source(recording, cfg), bearing, condition, channel, cfg, speed)


def _source(recording: Any, cfg: DiagnosisConfig) -> Any:
    """Return an open file within ``max_memory_samples`` read whole, however it was given."""
    if not isinstance(recording, Recording) and recording.n_samples <= cfg.max_memory_samples:
        return recording.read()
    return recording


def _speed(src: Any, speed: Any, condition: Any, duration: float) -> SpeedProfile | None:
    """Return the speed profile: given, else the recording's unless a condition is given."""
    if speed is None:
        return getattr(src, "speed", None) if condition is None else None
    if not isinstance(speed, SpeedProfile):
        raise TypeError(f"speed must be a SpeedProfile, got {type(speed).__name__}")
    if not speed.covers(0.0, duration):
        raise InvalidParameterError(
            f"The speed profile spans {speed.start:.6g}-{speed.stop:.6g} s but the recording "
            f"lasts 0-{duration:.6g} s; give speeds over the whole recording.")
    return speed


def _evidence(t: Tested, correction: float, cfg: DiagnosisConfig, domain: str
              ) -> FaultEvidence:
    m = t.match
    return FaultEvidence(
        fault=m.fault, expected_hz=t.lines.f0, scale=m.scale, channel=t.channel,
        band_hz=m.band, harmonics=m.harmonics,
        sidebands=m.sidebands, log10_p=m.log10_p - correction,
        sideband_log10_p=m.sideband_log10_p,
        modulation_confirmed=is_confirmed(m, t.lines.modulation, cfg, t.spectrum.df),
        strength_db=m.strength_db, kurtosis=m.kurtosis, domain=domain)


def _rank(t: Tested, correction: float, cfg: DiagnosisConfig) -> tuple[float, bool, float, float]:
    """Order one family's evidence across channels, whatever the order of the channels.

    First the level the rules will use (held at the threshold in no impulsive
    band); each line's p-value is bounded, so strong families often tie, and a
    tie goes to the impulsive band, then to the stronger family over its floor.
    """
    m = t.match
    held = m.log10_p if t.impulsive else min(m.log10_p, cfg.detection_log10_p + correction)
    return (held, t.impulsive, m.log10_p, m.strength_db)


def _diagnose(src: Any, bearing: Any, condition: Any, channel: Any,
              cfg: DiagnosisConfig, speed: Any = None) -> DiagnosisResult:
    fs = float(src.fs)
    n = int(src.n_samples)
    if n < 2:  # said here, for a Recording and a file alike (the trend indicators need 2)
        raise RecordingError(f"The recording holds {n} sample per channel: no signal to "
                             "diagnose; at least 2 are needed.")
    if not isinstance(src, Recording) and hasattr(src, "check_samples"):
        src.check_samples()  # what read() refuses (NaN, Inf, inf in SI), a file refuses too
    profile = _speed(src, speed, condition, (n - 1) / fs)
    replaced = replaced_speeds_note(src, condition, speed, (n - 1) / fs, cfg.speed_tolerance)
    reversal = None
    if profile is not None:
        load = getattr(condition or getattr(src, "condition", None), "radial_load", 0.0)
        flips = profile.sign_changes("relative", 0.0, n / fs).tolist()
        # where the races' relative speed changes sign every fault line passes through zero
        # and its phase turns back: the speeds stated are those before it
        reversal = flips[0] if flips else None
        condition = OperatingCondition.from_speed(profile, radial_load=load, start=0.0,
                                                  stop=n / fs if reversal is None else reversal)
    bearing, condition = resolve_inputs(src, bearing, condition)
    ff = fault_frequencies(bearing, condition)
    chans = tuple(src.channels)
    names_all = tuple(c.name for c in chans)
    names = pick_channels(names_all, [c.unit for c in chans], channel)
    in_memory = isinstance(src, Recording)
    meta = {"bearing": bearing.designation, "inner_race_hz": condition.inner_race_hz,
            "outer_race_hz": condition.outer_race_hz, "radial_load_n": condition.radial_load,
            "fs": fs, "duration_s": n / fs}
    notes: list[str] = [] if replaced is None else [replaced]
    channels: dict[str, str] = {}
    if reversal is not None:
        notes.append(f"inconclusive: the races' relative speed changes sign at {reversal:.4g} "
                     "s: every fault line passes through zero and turns back, which no fault "
                     "phase follows; diagnose the parts before and after it (the speeds "
                     "stated are the means before it)")
        return _inconclusive(ff, cfg, notes, {c: "not analysed" for c in names}, meta,
                             bearing, condition)
    p = plan(ff, fs, n, cfg)
    domains = None
    caution = speed_error_note(ff, cfg.speed_tolerance, cfg.tolerance)
    if profile is None and p.problem is None and caution is not None:
        notes.append(caution)
    if p.problem is None and profile is not None:
        domains = phase_domains(bearing, profile, n / fs, p.lines, p.known,
                                cfg.speed_tolerance)
        (inner_lo, inner_hi), (outer_lo, outer_hi) = profile.speed_range(0.0, n / fs)
        meta["speed_range_hz"] = {"inner_race": [inner_lo, inner_hi],
                                  "outer_race": [outer_lo, outer_hi]}
        if domains is not None and domains.problem is not None:
            p = replace(p, problem=domains.problem)
        elif domains is not None and not in_memory:
            p = replace(p, problem=f"the speed varies and the recording ({n} samples per "
                                   f"channel) is longer than the {cfg.max_memory_samples} "
                                   "order tracking reads at once: diagnose it in parts")
        elif domains is not None:
            shared = len(domains.warps) == 1
            notes.append(f"the fault lines' rates change by up to {100 * domains.spread:.0f} % "
                         "over the recording: each family is read on "
                         + ("the fault phase (every fault line turns with the races' "
                            "relative speed)" if shared else
                            "its own fault phase (sidebands not predicted where they do not "
                            "follow it)"))
    if p.problem is not None:
        notes.append(f"inconclusive: {p.problem}")
        return _inconclusive(ff, cfg, notes, {c: "not analysed" for c in names}, meta,
                             bearing, condition)
    if not in_memory:
        notes.append(f"{n} samples per channel read in segments of {cfg.segment_seconds:g} s "
                     "(no pre-processing)")
    def data(name: str) -> Any:
        return src.data[names_all.index(name)] if in_memory else src.channel_view(name)

    scales = {}
    for name in names:
        sc = channel_scale(data(name), n, chans[names_all.index(name)].to_si)
        if sc.problem is not None:
            channels[name] = f"skipped: {sc.problem}"
            notes.append(f"channel {name!r} skipped: {sc.problem}")
            continue
        scales[name] = sc
    # one normalised channel at a time: a copy of each would hold the whole recording twice
    moving = _speed_moves(((c, sc.normalise(data(c))) for c, sc in scales.items()), fs, n,
                          condition, cfg) if profile is None and in_memory else None
    if moving is not None:
        name, change = moving
        notes.append(f"inconclusive: the vibration's speed-locked lines move by up to "
                     f"{100 * change:.0f} % during the recording (channel {name!r}): "
                     "the speed is not constant; give the race speeds against time "
                     "(speed=, on the command line --speed-profile FILE.csv)")
        return _inconclusive(ff, cfg, notes, {c: "not analysed" for c in names},
                             meta, bearing, condition)
    analyses = [analyse_channel(name, data(name), n, fs, sc, ff, p, cfg, in_memory=in_memory,
                                domains=domains, speed=profile) for name, sc in scales.items()]
    if not analyses:
        notes.append("inconclusive: no channel could be analysed")
        return _inconclusive(ff, cfg, notes, channels, meta, bearing, condition)
    n_tests = sum(a.n_tests for a in analyses)
    correction = math.log10(max(n_tests, 1))
    best: dict[str, Tested] = {}
    for a in analyses:
        top = max(a.best.values(), key=lambda t: t.match.log10_p)
        level = top.match.log10_p - correction
        channels[a.name] = f"strongest family {top.match.fault} ({level:.1f})"
        for f, t in a.best.items():
            if f not in best or _rank(t, correction, cfg) > _rank(best[f], correction, cfg):
                best[f] = t
    decision = decide({f: t.match for f, t in best.items()}, correction=correction,
                      modulation={f: t.lines.modulation for f, t in best.items()},
                      df={f: t.spectrum.df for f, t in best.items()},
                      impulsive={f: t.impulsive for f, t in best.items()}, cfg=cfg,
                      explain_away=lambda a, b: explain_away(
                          best[a.fault], best[b.fault], cfg, p.low_hz))
    notes.extend(decision.notes)
    deciding = best[decision.winner.fault] if decision.winner is not None else None
    domain = "time" if domains is None else "fault phase"
    evidence = tuple(_evidence(best[f], correction, cfg, domain) for f in
                     ("inner_race", "outer_race", "rolling_element") if f in best)
    key = deciding.channel if deciding is not None else analyses[0].name
    sc = scales[key]
    if decision.verdict in (Verdict.INNER_RACE, Verdict.OUTER_RACE, Verdict.ROLLING_ELEMENT):
        analysis = next(a for a in analyses if a.name == key)
        if domains is None:
            sev = severity(deciding, analysis.conditioned, fs, bearing, ff, sc, cfg)
        else:  # the entry-to-impact time needs one contact speed
            sev = replace(severity(deciding, None, fs, bearing, ff, sc, cfg),
                          note="no width at a varying speed; level from the family's height "
                               "over the floor")
    else:
        sev = no_severity(sc.indicators.get("sr", math.nan),
                          "no fault claimed" if decision.verdict is Verdict.HEALTHY
                          else "no fault decided")
    logger.info("diagnosis: %s (confidence %.2f) on %s", decision.verdict,
                decision.confidence, key)
    return DiagnosisResult(
        fault=decision.verdict, confidence=decision.confidence, severity=sev,
        evidence=evidence, fault_frequencies=ff, channel=key,
        band_hz=deciding.match.band if deciding is not None else None,
        spectrum=deciding.spectrum if deciding is not None else None,
        indicators=sc.indicators, notes=tuple(notes), channels=channels, config=cfg,
        bearing=bearing, condition=condition, metadata=meta,
        speed=profile if domains is not None else None,
        indicator_unit=si_unit(chans[names_all.index(key)]))


def _speed_moves(normalised: Iterable[tuple[str, Any]], fs: float, n: int,
                 condition: OperatingCondition,
                 cfg: DiagnosisConfig) -> tuple[str, float] | None:
    """Find the channel whose lines move most, and by how much, where any moves past the slip band.

    Every channel is read: one whose band holds no line pattern cannot see a change
    that another shows, and the verdict must not depend on which channel comes first.
    """
    races = tuple(abs(f) for f in (condition.inner_race_hz, condition.outer_race_hz) if f != 0)
    seen = []
    for name, x in normalised:
        change = speed_change(x, fs, n, races, cfg.tolerance)
        if change is not None and change > cfg.tolerance:
            seen.append((-change, name))
    return (min(seen)[1], -min(seen)[0]) if seen else None


def _inconclusive(ff: Any, cfg: DiagnosisConfig, notes: list[str], channels: dict[str, str],
                  meta: dict[str, Any], bearing: BearingGeometry,
                  condition: OperatingCondition) -> DiagnosisResult:
    return DiagnosisResult(fault=Verdict.INCONCLUSIVE, confidence=0.0,
                           severity=no_severity(math.nan, "no diagnosis"), evidence=(),
                           fault_frequencies=ff, channel=None, band_hz=None, spectrum=None,
                           indicators={}, notes=tuple(notes), channels=channels, config=cfg,
                           bearing=bearing, condition=condition, metadata=meta)
