"""Classification from the evidence: physics-first rules.

A fault is claimed only when its whole harmonic family is in the envelope
spectrum: at least ``min_harmonics`` harmonics above the detection threshold
(or two harmonics completed by their sidebands), the fundamental among them
(or both its sidebands), after removing lines that a stronger family already
explains. A family that coincides with the varying-compliance
line of a healthy loaded bearing (``load_zone``, which equals BPFO when the
outer race stands still) must also be impulsive.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ._config import DiagnosisConfig
from ._matching import harmonic_strength
from ._results import FaultEvidence, Verdict
from ._severity import joint_significance

__all__ = ["Decision", "classify", "classify_model", "family_valid", "score_family"]

FAULTS = ("inner_race", "outer_race", "rolling_element")
_STRENGTH_REF_DB = 40.0


@dataclass(frozen=True, slots=True)
class Decision:
    """Outcome of the rules for the whole recording."""

    fault: Verdict
    confidence: float
    channel: str | None
    band: tuple[float, float] | None
    key: tuple[str, int] | None
    notes: tuple[str, ...]
    spectra: tuple[Any, ...] | None = None


def _explained(freq: float, taken: list[float], tol_hz: float) -> bool:
    return any(abs(freq - t) <= tol_hz for t in taken)


def _recount(ev: FaultEvidence, taken: list[float], cfg: DiagnosisConfig,
             df: float) -> FaultEvidence:
    """Recount the family without the lines already explained by another family."""
    n = 0
    strength = 0.0
    harmonics = []
    sidebands = list(ev.sidebands)
    for h in ev.harmonics:
        tol_hz = max(2.0 * df, cfg.jitter * h.expected_hz * 2)
        line = h.snr_db if h.detected and not _explained(h.found_hz, taken, tol_hz) else 0.0
        sb = [s.snr_db for s in sidebands if s.label.startswith(h.label) and s.detected
              and not _explained(s.found_hz, taken, tol_hz)]
        hit = line >= cfg.detection_db
        added = harmonic_strength(hit, line, sb)
        if added is not None:
            n += 1
            strength += added
        harmonics.append(dataclasses.replace(h, detected=hit))
    return dataclasses.replace(ev, harmonics=tuple(harmonics), n_detected=n,
                               strength_db=strength)


def family_valid(ev: FaultEvidence, cfg: DiagnosisConfig, load_zone_hz: float, *,
                 resolvable_fm: float = 0.0) -> tuple[bool, str]:
    """Whether ``ev`` is a fault signature; the reason when it is not."""
    n_sb = sum(s.detected for s in ev.sidebands)
    if ev.n_detected < cfg.min_harmonics and not (ev.n_detected >= 2 and n_sb >= 2):
        # a wide defect gives a long pulse whose envelope harmonics die out early
        # (sinc of the duty cycle); its sidebands then complete the family
        return False, f"only {ev.n_detected} harmonic(s) and {n_sb} sideband(s) found"
    sb_first = [s.detected for s in ev.sidebands if s.label.startswith("1x")]
    if not ev.harmonics[0].detected and sum(sb_first) < 2:
        return False, "the fundamental (1x) of the family is not present"
    if ev.strength_db < cfg.min_harmonics * (cfg.detection_db + 3.0):
        return False, f"family too weak ({ev.strength_db:.1f} dB)"
    top = max([h.snr_db for h in ev.harmonics if h.detected], default=0.0)
    if top < cfg.detection_db + 6.0:
        return False, f"no line of the family stands out (strongest {top:.1f} dB)"
    if ev.fault == "rolling_element" and resolvable_fm > 0 and \
            not any(s.detected for s in ev.sidebands):
        return False, ("no cage sideband, which a rolling-element defect passing the load "
                       "zone produces")
    if load_zone_hz > 0 and abs(ev.expected_hz - load_zone_hz) <= cfg.tolerance * ev.expected_hz:
        if ev.impulsiveness < cfg.min_impulsiveness:
            return False, (f"coincides with the load-zone (varying-compliance) line "
                           f"{load_zone_hz:.2f} Hz of a healthy loaded bearing and is not "
                           f"impulsive (excess kurtosis {ev.impulsiveness:.2f} < "
                           f"{cfg.min_impulsiveness:g})")
    return True, ""


def score_family(ev: FaultEvidence, valid: bool) -> float:
    """Map the family strength to a score in [0, 1] (above 0.5 only when valid)."""
    s = ev.strength_db / (ev.strength_db + _STRENGTH_REF_DB)
    s = 0.5 + 0.5 * s if valid else 0.5 * s
    return float(min(max(s, 0.0), 1.0))


def resolve(evidence: dict[str, FaultEvidence], cfg: DiagnosisConfig, df: float,
            load_zone_hz: float, fm: dict[str, float]
            ) -> tuple[dict[str, FaultEvidence], list[str], dict[str, str]]:
    """Score the families of one channel/band; return them, the valid ones in order, reasons."""
    order = sorted(FAULTS, key=lambda f: evidence[f].strength_db, reverse=True)
    taken: list[float] = []
    out: dict[str, FaultEvidence] = {}
    valid: list[str] = []
    reasons: dict[str, str] = {}
    for fault in order:
        ev = _recount(evidence[fault], taken, cfg, df) if taken else evidence[fault]
        ok, why = family_valid(ev, cfg, load_zone_hz if fault == "outer_race" else 0.0,
                               resolvable_fm=fm.get(fault, 0.0) if fm.get(fault, 0.0)
                               > 4 * df else 0.0)
        ev = dataclasses.replace(ev, score=score_family(ev, ok))
        out[fault] = ev
        if ok:
            valid.append(fault)
            taken.extend(h.found_hz for h in ev.harmonics if h.detected)
            taken.extend(s.found_hz for s in ev.sidebands if s.detected)
        else:
            reasons[fault] = why
    for extra in evidence:
        if extra not in out:
            out[extra] = evidence[extra]
    valid.sort(key=lambda f: out[f].strength_db, reverse=True)
    return out, valid, reasons


def classify(candidates: dict[tuple[str, int], tuple[dict[str, FaultEvidence], list[str],
                                                      dict[str, str]]],
             cfg: DiagnosisConfig) -> Decision:
    """Decide over every channel and band.

    Parameters
    ----------
    candidates : dict
        ``(channel, band index) -> (evidence by fault, valid faults, reasons)``.
    """
    best_key = None
    best_strength = -1.0
    for key, (evs, valid, _) in candidates.items():
        if valid and evs[valid[0]].strength_db > best_strength:
            best_key, best_strength = key, evs[valid[0]].strength_db
    if best_key is None:
        # healthy: report the channel/band with the strongest (invalid) family
        key = max(candidates, key=lambda k: max(candidates[k][0][f].strength_db
                                                for f in FAULTS))
        evs, _, reasons = candidates[key]
        top = max(FAULTS, key=lambda f: evs[f].strength_db)
        best = evs[top]
        # "no fault found" is weaker than a found fault: at most 0.9, lower near a claim
        conf = min(max(1.0 - 1.6 * max(evs[f].score for f in FAULTS), 0.05), 0.9)
        notes = [f"no fault family found; strongest was {top} ({reasons.get(top, '')})"]
        return Decision(Verdict.HEALTHY, float(conf), best.channel, best.band_hz, key,
                        tuple(notes))
    evs, valid, _ = candidates[best_key]
    fault = valid[0]
    best = evs[fault]
    notes = []
    rivals = []
    if len(valid) > 1:
        rivals.append((evs[valid[1]].strength_db, valid[1], best_key))
    for key, (evs2, valid2, _) in candidates.items():
        if key != best_key and valid2 and valid2[0] != fault:
            rivals.append((evs2[valid2[0]].strength_db, valid2[0], key))
    rival_strength = max((r[0] for r in rivals), default=0.0)
    if rivals and rival_strength >= cfg.ambiguity_ratio * best.strength_db:
        r = max(rivals)
        notes.append(
            f"two fault families compete: {fault} ({best.strength_db:.1f} dB on "
            f"{best.channel}) and {r[1]} ({r[0]:.1f} dB on {r[2][0]}); not deciding")
        return Decision(Verdict.INCONCLUSIVE, 0.0, best.channel, best.band_hz, best_key,
                        tuple(notes))
    margin = 1.0 - rival_strength / best.strength_db if best.strength_db > 0 else 0.0
    conf = best.score * (0.6 + 0.4 * margin)
    if rivals:
        r = max(rivals)
        notes.append(f"weaker competing family {r[1]} ({r[0]:.1f} dB on {r[2][0]})")
    return Decision(Verdict(fault), float(min(max(conf, 0.0), 1.0)), best.channel,
                    best.band_hz, best_key, tuple(notes))


def classify_model(energies: dict[str, dict[str, Any]], reference: dict[str, dict[str, Any]],
                   cfg: DiagnosisConfig) -> tuple[Verdict, float, str, list[str]]:
    """Decide from the family energies against the model's healthy reference.

    Used when the recording shares the model's transfer path (a simulation):
    a healthy loaded bearing already shows the load-zone family, so a defect
    is claimed only when its family holds ``cfg.model_ratio`` times the energy
    the healthy model puts there (or its detection limit, three of its
    sigmas) on a channel, and stands out of the recording's noise by
    ``cfg.detection_sigmas`` over all channels together or
    ``cfg.channel_sigmas`` on that channel alone: the healthy model is
    noiseless, so the ratio alone does not guard against noise.

    Parameters
    ----------
    energies, reference : dict
        ``channel -> fault -> FamilyEnergy`` of the recording and of the
        healthy model, read on the same harmonics.

    Returns
    -------
    verdict, confidence, channel, notes
    """
    joint = {f: joint_significance(tuple(fam[f] for fam in energies.values())) for f in FAULTS}
    rows = []
    for ch, fam in energies.items():
        for f in FAULTS:
            e = fam[f]
            ref = reference[ch][f]
            limit = max(ref.energy, 3.0 * ref.sigma) if math.isfinite(ref.energy) else 0.0
            ratio = e.energy / max(limit, 1e-12) if math.isfinite(e.energy) else 0.0
            rows.append((ratio, f, ch, e))
    rows.sort(key=lambda r: r[0], reverse=True)
    notes = []
    valid = [r for r in rows if r[0] >= cfg.model_ratio
             and (joint[r[1]] >= cfg.detection_sigmas
                  or r[3].significance >= cfg.channel_sigmas)]
    if not valid:
        best = rows[0]
        notes.append(f"model reference: no family holds {cfg.model_ratio:g} x the healthy "
                     f"model's energy and stands out of the noise (best {best[1]} on "
                     f"{best[2]}: {best[0]:.2f} x, {best[3].significance:.1f} sigma there, "
                     f"{joint[best[1]]:.1f} over the channels)")
        conf = 0.9 - min(best[0] / cfg.model_ratio, 1.0) * 0.5
        return Verdict.HEALTHY, conf, best[2], notes
    best = valid[0]
    others = [r for r in valid if r[1] != best[1]]
    notes.append(f"model reference: {best[1]} family on {best[2]} holds {best[0]:.3g} x the "
                 f"healthy model's energy, {best[3].significance:.1f} sigma over the noise "
                 f"there, {joint[best[1]]:.1f} over the channels")
    if others:
        # the energy of one family leaks into the windows of another only partly
        rival = max(others, key=lambda r: r[3].energy)
        share = rival[3].energy / best[3].energy if best[3].energy > 0 else 1.0
        if share >= cfg.ambiguity_ratio:
            notes.append(f"model reference: {rival[1]} holds a similar energy "
                         f"({share:.2f} of {best[1]}); not deciding")
            return Verdict.INCONCLUSIVE, 0.0, best[2], notes
        conf = 1.0 - 0.5 * share
    else:
        conf = 1.0
    conf *= min(1.0, math.log10(best[0]) / (math.log10(cfg.model_ratio) + 1.0))
    return Verdict(best[1]), float(min(max(conf, 0.0), 1.0)), best[2], notes
