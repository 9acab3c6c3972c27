"""The decision rules: which fault, if any, the evidence supports.

Each rule is a physical expectation or a significance level; the constants
are fields of :class:`DiagnosisConfig` with their sources.

1. **Found.** A family is found when its p-value, corrected for every band,
   hypothesis and channel tried (Bonferroni), reaches ``detection_log10_p``
   in a band whose envelope is impulsive (excess kurtosis at least
   ``min_kurtosis``): a localized defect strikes.
2. **Modulated as predicted.** A defect that passes the load at a rate
   ``f_m`` (inner race: ``|f_i|``; outer race: ``|f_o|``; element: the cage)
   shows sidebands at ``f_m``. Where the hypothesis predicts resolvable
   sidebands and they are not confirmed (``modulation_log10_p``), the family
   must reach ``strong_log10_p`` instead.
3. **One explanation at a time.** When two families are found, each is
   tested again without the lines the other holds. If both survive, two
   signatures are present: the stronger is the verdict when it leads by
   ``ambiguity_log10_p`` decades (the other is named in the notes), else the
   verdict is ``inconclusive`` naming both; if only one survives, the other's
   evidence was the shared lines and the survivor wins; if neither survives,
   they rest on shared lines, and the sidebands each predicts (rule 2) decide
   first: where both are predicted and resolvable, at spacings whose search
   windows do not overlap, and one family's are confirmed and lead the other's
   by ``ambiguity_log10_p`` decades, that family wins, however the shared
   lines rank them; otherwise the stronger wins by that lead, or the verdict
   is ``inconclusive``.
4. **Nothing found** is ``healthy``, with the strongest near miss in the notes,
   unless a family's first two harmonics could not be tested (on lines of the
   healthy machine) in an impulsive band: it cannot be ruled out, and the
   verdict is ``inconclusive``. In no impulsive band such a family could not
   be claimed with those lines tested either (rule 1): no doubt.

The confidence of a claim is ``1 - 10^-(L - T)``: how many decades the
winner's evidence ``L`` stands above the threshold ``T``, less each rival's
share ``10^-(lead + 1)`` for its lead in decades (``10^-lead`` for the
sidebands' lead where they decided); of a ``healthy`` verdict, how far below
it the best family stays.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from ._config import DiagnosisConfig
from ._family import FamilyMatch
from ._results import Verdict

__all__ = ["Decision", "decide", "is_confirmed"]


@dataclass(frozen=True, slots=True)
class Decision:
    """The outcome of the rules: verdict, confidence, the deciding family, notes."""

    verdict: Verdict
    confidence: float
    winner: FamilyMatch | None
    notes: tuple[str, ...]


def is_confirmed(match: FamilyMatch, modulation: float, cfg: DiagnosisConfig,
                 df: float) -> bool | None:
    """Whether the predicted modulation is seen (None: none predicted or unresolvable)."""
    if modulation <= 0 or modulation < 3 * df or not match.sidebands:
        return None
    return match.sideband_log10_p >= cfg.modulation_log10_p


def _level(match: FamilyMatch, correction: float) -> float:
    return match.log10_p - correction


def _admissible(match: FamilyMatch, level: float, confirmed: bool | None,
                cfg: DiagnosisConfig) -> tuple[bool, str | None]:
    if level < cfg.detection_log10_p:
        return False, None
    if confirmed is False and level < cfg.strong_log10_p:
        return False, (f"{match.fault}: harmonics found ({level:.1f}) but not the predicted "
                       f"sidebands ({match.sideband_log10_p:.1f} < {cfg.modulation_log10_p:g}), "
                       f"and not strong enough without them (< {cfg.strong_log10_p:g})")
    return True, None


def _sideband_leader(a: FamilyMatch, b: FamilyMatch, confirmed: Mapping[str, bool | None],
                     modulation: Mapping[str, float], cfg: DiagnosisConfig
                     ) -> FamilyMatch | None:
    """Of two families on shared lines, the one whose predicted sidebands clearly lead.

    Both must predict resolvable sidebands, at spacings whose search windows
    do not overlap (else they read the same bins); the leader's must be
    confirmed and lead by ``ambiguity_log10_p`` decades; else None.
    """
    if confirmed[a.fault] is None or confirmed[b.fault] is None:
        return None
    if (abs(modulation[a.fault] - modulation[b.fault])
            <= a.sideband_window_hz + b.sideband_window_hz):
        return None
    lead, other = sorted((a, b), key=lambda m: m.sideband_log10_p, reverse=True)
    if (not confirmed[lead.fault]
            or lead.sideband_log10_p - other.sideband_log10_p < cfg.ambiguity_log10_p):
        return None
    return lead


def decide(best: Mapping[str, FamilyMatch], *, correction: float,
           modulation: Mapping[str, float], df: Mapping[str, float],
           impulsive: Mapping[str, bool], cfg: DiagnosisConfig,
           explain_away: Callable[[FamilyMatch, FamilyMatch], FamilyMatch]) -> Decision:
    """Apply the rules to the best match of each fault family.

    Parameters
    ----------
    best : mapping of fault -> FamilyMatch
        Each family's strongest evidence over bands and channels.
    correction : float
        ``log10`` of the number of (band, hypothesis, channel) tests.
    modulation : mapping of fault -> float
        The sideband spacing each hypothesis predicts [Hz].
    df : mapping of fault -> float
        Resolution of the spectrum each best match was read on [Hz].
    impulsive : mapping of fault -> bool
        Whether that spectrum's band is impulsive (``min_kurtosis``).
    cfg : DiagnosisConfig
    explain_away : callable
        ``explain_away(a, b)`` returns ``b`` re-tested with ``a``'s lines taken out.
    """
    notes: list[str] = []
    levels = {f: _level(m, correction) for f, m in best.items()}
    found = dict(levels)  # before a family in no impulsive band is held at the threshold
    ok = []
    confirmed: dict[str, bool | None] = {}
    for f, m in best.items():
        if not impulsive[f]:
            if levels[f] >= cfg.detection_log10_p:
                notes.append(f"{f}: harmonics found ({levels[f]:.1f}) but in no impulsive band "
                             f"(envelope excess kurtosis {m.kurtosis:.2f} < "
                             f"{cfg.min_kurtosis:g}): not a defect's impacts")
            levels[f] = min(levels[f], cfg.detection_log10_p)
            continue
        confirmed[f] = is_confirmed(m, modulation[f], cfg, df[f])
        admit, why = _admissible(m, levels[f], confirmed[f], cfg)
        if why:
            notes.append(why)
        if admit:
            ok.append(f)
    thr = cfg.detection_log10_p
    if not ok:
        if not levels:
            return Decision(Verdict.INCONCLUSIVE, 0.0, None, ("no family could be tested",))
        near = max(levels, key=levels.__getitem__)
        held = ("" if found[near] == levels[near] else
                f", held at {levels[near]:.1f} in no impulsive band")
        notes.append(f"no fault family found; the strongest is {near} at {found[near]:.1f}"
                     f"{held} (threshold {thr:g})")
        hidden = []
        for f, m in best.items():
            # a fault line on a race-speed or mains harmonic is not evidence either way
            untested = [f"{k}x" for k in m.untested_low]
            if untested:
                notes.append(f"{f}: {' and '.join(untested)} could not be tested: on a line of "
                             f"the healthy machine (race-speed, mains or load-zone harmonic)")
            if len(untested) == 2 and impulsive[f]:
                hidden.append(f)
            elif len(untested) == 2:
                # rule 1: in no impulsive band no family is claimed, whatever its lines, so
                # lines it could not test leave no doubt
                notes.append(f"{f}: in no impulsive band (envelope excess kurtosis "
                             f"{m.kurtosis:.2f} < {cfg.min_kurtosis:g}): not claimable with "
                             "those lines tested either, so not in doubt")
        if hidden:
            notes.append(f"inconclusive: {', '.join(hidden)} cannot be ruled out (its first two "
                         f"lines cannot be told from those of the healthy machine at these speeds)")
            return Decision(Verdict.INCONCLUSIVE, 0.0, best[near], tuple(notes))
        conf = 1.0 - 10.0 ** -max(thr - levels[near], 0.0)
        return Decision(Verdict.HEALTHY, float(conf), best[near], tuple(notes))
    ok.sort(key=levels.__getitem__, reverse=True)
    win = ok[0]
    by_sidebands = None
    if len(ok) > 1:
        run = ok[1]
        run_given = explain_away(best[win], best[run])
        win_given = explain_away(best[run], best[win])
        run_left = _level(run_given, correction) >= thr
        win_left = _level(win_given, correction) >= thr
        if run_left and win_left:
            if levels[win] - _level(run_given, correction) < cfg.ambiguity_log10_p:
                notes.append(f"two fault families found: {win} ({levels[win]:.1f}) and {run} "
                             f"({levels[run]:.1f}), each also without the other's lines; "
                             "comparable evidence, not deciding")
                return Decision(Verdict.INCONCLUSIVE, 0.0, best[win], tuple(notes))
            notes.append(f"a weaker {run} family ({levels[run]:.1f}) is found too, "
                         f"also without the lines of {win}")
        elif not run_left and not win_left:
            by_sidebands = _sideband_leader(best[win], best[run], confirmed, modulation, cfg)
            if by_sidebands is not None:
                if by_sidebands.fault != win:
                    win, run = run, win
                notes.append(f"{win} and {run} are found only on the lines they share; the "
                             f"sidebands their kinematics predict decide: {win} "
                             f"{best[win].sideband_log10_p:.1f}, {run} "
                             f"{best[run].sideband_log10_p:.1f}")
            elif levels[win] - levels[run] < cfg.ambiguity_log10_p:
                notes.append(f"{win} and {run} are found only on the lines they share; "
                             "not deciding")
                return Decision(Verdict.INCONCLUSIVE, 0.0, best[win], tuple(notes))
            else:
                notes.append(f"{run} ({levels[run]:.1f}) shares its lines with the stronger {win}")
        else:
            if not win_left:
                win, run = run, win
            notes.append(f"{run} ({levels[run]:.1f}) is explained by the lines of {win}")
    margin = levels[win] - thr
    conf = 1.0 - 10.0 ** -margin
    # each rival's share: 10^-lead, the lead in decades (plus one for the lines)
    leads = [levels[win] - levels[f] + 1.0 for f in ok
             if f != win and not (by_sidebands is not None and f == run)]
    if by_sidebands is not None:
        leads.append(best[win].sideband_log10_p - best[run].sideband_log10_p)
    if leads:
        conf *= 1.0 - 10.0 ** -min(leads)
    # at most 1 (the winner is admitted); negative when the winner is the weaker family
    # and explains the stronger one away, hence the floor at 0
    return Decision(Verdict(win), max(0.0, float(conf)), best[win], tuple(notes))
