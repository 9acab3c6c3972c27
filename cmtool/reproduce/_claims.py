"""Table 2 and the claims table: pure functions of the measured numbers.

Nothing here simulates; the verdicts follow fixed rules written down in
``docs/reproduce.md`` and are never adjusted to the outcome.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.stats import rankdata

from ._config import PAPER_TABLE2
from ._results import (
    LOCATION_NAMES,
    LOCATIONS,
    SENSE_NAMES,
    SYMBOL,
    Claim,
    FaultCase,
    SRSweep,
    Table2Row,
)

__all__ = ["Trend", "build_claims", "build_table2", "trend"]

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"
_ERRATUM_TOL = 0.005  # a printed value within 0.5 % of the kinematics is taken as right
_FREQ_CLAIM = 0.01  # the paper: "errors of fault frequency ... less than 1 %"


def build_table2(kinematic: Mapping[tuple[str, str], float],
                 simulated: Mapping[tuple[str, str], float],
                 paper: Mapping[tuple[str, str], float] = PAPER_TABLE2) -> tuple[Table2Row, ...]:
    """Return Table 2 with every printed value checked against the kinematics.

    Parameters
    ----------
    kinematic, simulated, paper : mapping
        ``(sense, location) -> Hz`` for ``sense`` in ``'co'``, ``'counter'`` and
        ``location`` in ``'inner_race'``, ``'outer_race'``.

    Returns
    -------
    tuple of Table2Row
        Co-rotation first, inner race before outer race (the paper's order).

    Examples
    --------
    >>> kin = {("co", "inner_race"): 47.702, ("co", "outer_race"): 33.548,
    ...        ("counter", "inner_race"): 206.707, ("counter", "outer_race"): 145.376}
    >>> rows = build_table2(kin, kin)
    >>> [r.erratum is None for r in rows]
    [False, True, False, False]
    >>> print(rows[2].erratum)
    columns swapped: 145.3 Hz is the kinematic BPFO (145.38 Hz); BPFI is 206.71 Hz
    """
    rows = []
    for sense in ("co", "counter"):
        for location in ("inner_race", "outer_race"):
            key = (sense, location)
            kin, printed = float(kinematic[key]), float(paper[key])
            other = "outer_race" if location == "inner_race" else "inner_race"
            other_kin = float(kinematic[(sense, other)])
            erratum = None
            if abs(printed - kin) > _ERRATUM_TOL * kin:
                if abs(printed - other_kin) <= _ERRATUM_TOL * other_kin:
                    erratum = (f"columns swapped: {printed:g} Hz is the kinematic "
                               f"{SYMBOL[other]} ({other_kin:.2f} Hz); {SYMBOL[location]} "
                               f"is {kin:.2f} Hz")
                else:
                    erratum = (f"misprint: the kinematics give {kin:.2f} Hz, not "
                               f"{printed:g} Hz")
            rows.append(Table2Row(sense=sense, location=location, kinematic=kin,
                                  simulated=float(simulated[key]), paper=printed,
                                  erratum=erratum))
    return tuple(rows)


@dataclass(frozen=True, kw_only=True)
class Trend:
    """How a curve changes along its grid.

    ``verdict``: ``'holds'`` when every step increases, ``'partly'`` when the
    Spearman rank correlation is at least 0.5 but some steps decrease,
    ``'does not hold'`` otherwise.
    """

    n_up: int
    n_steps: int
    rho: float
    ratio: float
    drops: tuple[tuple[float, float], ...]
    verdict: str


def trend(x: ArrayLike, y: ArrayLike) -> Trend:
    """Classify the growth of ``y`` along the increasing grid ``x``.

    Examples
    --------
    >>> t = trend([1, 2, 3, 4], [1.0, 2.0, 1.5, 3.0])
    >>> print(t.verdict, t.n_up, t.n_steps, t.drops, round(t.rho, 2))
    partly 2 3 ((2.0, 3.0),) 0.8
    >>> print(trend([1, 2, 3], [1.0, 2.0, 3.0]).verdict)
    holds
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    steps = np.diff(ya)
    n_up = int(np.sum(steps > 0))
    rx, ry = rankdata(xa), rankdata(ya)  # average ranks for ties (Spearman)
    rho = float(np.corrcoef(rx, ry)[0, 1]) if ya.size > 1 and np.ptp(ya) > 0 else 0.0
    drops = tuple((float(xa[i]), float(xa[i + 1])) for i in np.flatnonzero(steps <= 0))
    if n_up == steps.size:
        verdict = HOLDS
    elif rho >= 0.5:
        verdict = PARTLY
    else:
        verdict = FAILS
    ratio = float(ya[-1] / ya[0]) if ya[0] != 0 else math.inf
    return Trend(n_up=n_up, n_steps=int(steps.size), rho=rho, ratio=ratio, drops=drops,
                 verdict=verdict)


def _combine(verdicts: Sequence[str]) -> str:
    if all(v == HOLDS for v in verdicts):
        return HOLDS
    if all(v == FAILS for v in verdicts):
        return FAILS
    return PARTLY


def _fraction_verdict(n_true: int, n: int) -> str:
    if n_true == n:
        return HOLDS
    return PARTLY if 2 * n_true >= n else FAILS


def _label(location: str, sense: str) -> str:
    return f"{LOCATION_NAMES[location]} {SENSE_NAMES[sense]}"


def _fmt_grid(values: Sequence[float], unit: str) -> str:
    return ", ".join(f"{v:g}" for v in values) + f" {unit}"


def _growth_claim(sweep: SRSweep, claim: str, source: str, why: str) -> Claim:
    x = sweep.display_values
    parts, where_ok, where_not, verdicts = [], [], [], []
    for location in LOCATIONS:
        for sense in ("co", "counter"):
            t = trend(x, sweep.sr[(location, sense)])
            verdicts.append(t.verdict)
            parts.append(f"{_label(location, sense)}: x{t.ratio:.2f} from first to last, "
                         f"{t.n_up}/{t.n_steps} steps up, rank corr. {t.rho:+.2f}")
            if t.verdict == HOLDS:
                where_ok.append(_label(location, sense))
            else:
                drops = "; ".join(f"{a:g}->{b:g}" for a, b in t.drops)
                where_not.append(f"{_label(location, sense)} ({t.verdict}; SR falls at "
                                 f"{drops} {sweep.unit})")
    where = ("holds for " + (", ".join(where_ok) if where_ok else "no curve")
             + ("; not for " + ", ".join(where_not) if where_not else ""))
    return Claim(claim=claim, source=source, model="; ".join(parts),
                 verdict=_combine(verdicts), where=where, why=why)


def _compare_claim(sweeps: Sequence[SRSweep], claim: str, source: str, pairs: Sequence[Any],
                   why: str) -> Claim:
    """``pairs``: ``(name, key_big, key_small)`` with keys into ``SRSweep.sr``."""
    parts, where_parts, n_all, n_true_all = [], [], 0, 0
    for name, big, small in pairs:
        true_at, false_at = [], []
        for sweep in sweeps:
            a, b = sweep.sr[big], sweep.sr[small]
            for v, ya, yb in zip(sweep.display_values, a, b, strict=True):
                (true_at if ya > yb else false_at).append(f"{v:g} {sweep.unit}")
        n = len(true_at) + len(false_at)
        n_all += n
        n_true_all += len(true_at)
        parts.append(f"{name}: {len(true_at)}/{n} grid points")
        if false_at:
            where_parts.append(f"{name} fails at {', '.join(false_at)}")
    where = "; ".join(where_parts) if where_parts else "at every grid point of both sweeps"
    return Claim(claim=claim, source=source, model="; ".join(parts),
                 verdict=_fraction_verdict(n_true_all, n_all), where=where, why=why)


def build_claims(cases: Sequence[FaultCase], table2: Sequence[Table2Row], width_sweep: SRSweep,
                 load_sweep: SRSweep, notes: Mapping[str, Any]) -> tuple[Claim, ...]:
    """Return the claims table: each conclusion of the paper against what the model gives.

    Parameters
    ----------
    cases : sequence of FaultCase
        The four validation cases.
    table2 : sequence of Table2Row
    width_sweep, load_sweep : SRSweep
        The Fig. 12 and Fig. 13 sweeps.
    notes : mapping
        Numbers the explanations quote (see ``_run.physics_notes``): ``unload_width_mm``
        (per sense), ``passage_periods`` (per location and sense), ``impact_rate``
        (per location and sense), ``contact_mode_hz``.

    Returns
    -------
    tuple of Claim
    """
    claims = []
    # 1. Fault frequencies within 1 % of the theory (sections 3.3 and 5, conclusion 2).
    errs = [abs(r.simulated_error) for r in table2]
    worst = max(table2, key=lambda r: abs(r.simulated_error))
    n_ok = sum(e < _FREQ_CLAIM for e in errs)
    claims.append(Claim(
        claim="The model's fault frequencies are within 1 % of the theoretical values",
        source="3.3, Figs. 9-11; conclusion 2",
        model=f"largest error {abs(worst.simulated_error) * 100:.3f} % "
              f"({SYMBOL[worst.location]}, {SENSE_NAMES[worst.sense]})",
        verdict=_fraction_verdict(n_ok, len(errs)),
        where="all four cases" if n_ok == len(errs) else f"{n_ok} of {len(errs)} cases",
        why="The model has no slip here (switched off, as in the paper), so the defect is "
            "struck exactly at the kinematic rate; the residual error is the interpolation "
            "of the spectral peak on a grid of df = "
            f"{min(c.df for c in cases):.3g} Hz. Compared with the paper's printed Table 2 "
            "the co-rotation BPFI and both counter-rotation cells differ: those are errata "
            "of the table, not model errors (see Table 2).",
    ))
    # 2. Envelope spectrum: 1-4 harmonics with decreasing amplitudes (3.3, Fig. 9(b)).
    dec, parts, where_not = 0, [], []
    for c in cases:
        amps = c.harmonic_amplitudes
        present = bool(np.all(c.harmonic_snr > 3.0))
        falling = bool(np.all(np.diff(amps) < 0))
        dec += present and falling
        rel = "/".join(f"{a / amps[0]:.2f}" for a in amps)
        parts.append(f"{c.label}: {rel} (SNR >= {c.harmonic_snr.min():.0f})")
        if not (present and falling):
            where_not.append(c.label)
    largest = [c for c in cases if abs(c.largest_freq - c.f_kinematic) > c.tolerance]
    why = ("Each roller entering and leaving the defect gives a short impulse train; a "
           "train of identical short pulses has an envelope spectrum of many harmonics "
           "whose amplitudes fall with the pulse's own spectrum.")
    if largest:
        why += (" But the largest line of the envelope spectrum is not the fault line in "
                + ", ".join(f"{c.label} ({c.largest_freq:.2f} Hz)" for c in largest)
                + ": the defect passes through the load zone once per turn of its race, "
                  "so the impulses are amplitude-modulated at the race speed, and that "
                  "line dominates; a detector must match the harmonic family, not the "
                  "largest peak.")
    claims.append(Claim(
        claim="The envelope spectrum shows the 1st-4th harmonics of the passing frequency, "
              "with decreasing amplitudes",
        source="3.3, Figs. 9(b), 10, 11",
        model="amplitudes relative to the 1st harmonic: " + "; ".join(parts),
        verdict=_fraction_verdict(dec, len(cases)),
        where="all four cases" if not where_not else "not in " + ", ".join(where_not),
        why=why,
    ))
    # 3. SR grows with defect size (4.1, Fig. 12, conclusion 3(i)).
    unload = notes["unload_width_mm"]
    periods = notes["passage_periods"]
    step = float(np.min(np.diff(width_sweep.display_values)))
    claims.append(_growth_claim(
        width_sweep,
        "SR amplitude grows with defect size (0.1-2 mm, 300 N), for both races and senses",
        "4.1, 4.3, Fig. 12; conclusion 3(i)",
        "The drop of a roller into the defect is the chord sagitta H_e ~ B^2 / (4 d), so "
        "the impulse grows with B at first. The most loaded roller is compressed by only "
        + ", ".join(f"{v * 1e6:.2f} um ({SENSE_NAMES[s]})" for s, v
                    in notes["roller_compression_m"].items())
        + " in the static solution, so it unloads completely once H_e exceeds that: from "
          "about B = "
        + ", ".join(f"{v:.2f} mm" for v in unload.values())
        + ". Beyond it a wider defect lengthens the unloading but does not deepen it, so "
          "SR grows slowly or saturates. In counter-rotation the roller crosses a "
        f"{step:g} mm step of width in "
        + ", ".join(f"{periods[(loc, 'counter')]:.2f}" for loc in LOCATIONS)
        + " periods (outer, inner race) of the highest contact mode "
        f"({notes['contact_mode_hz']:.0f} Hz), against "
        + ", ".join(f"{periods[(loc, 'co')]:.2f}" for loc in LOCATIONS)
        + " in co-rotation: entry and exit impulses then ring in or out of phase "
          "depending on the width, which makes the counter-rotation curves zig-zag "
          "(a likely explanation, not isolated by a separate experiment)."
        ,
    ))
    # 4. SR grows with radial load (4.2, Fig. 13, conclusion 3(i)).
    healthy_share = {s: float(np.max(load_sweep.healthy[s]
                                     / np.minimum(load_sweep.sr[("outer_race", s)],
                                                  load_sweep.sr[("inner_race", s)])))
                     for s in ("co", "counter")}
    healthy_trend = {s: trend(load_sweep.display_values, load_sweep.healthy[s])
                     for s in ("co", "counter")}
    background, n_falls, n_shared = [], 0, 0
    for s in ("co", "counter"):
        t = healthy_trend[s]
        shape = ("rises at every step" if t.verdict == HOLDS else
                 "falls at " + "; ".join(f"{a:g}->{b:g}" for a, b in t.drops) + " N")
        background.append(f"{SENSE_NAMES[s]}: up to {healthy_share[s] * 100:.2g} % of the "
                          f"defect signal's SR, and it {shape}")
        for loc in LOCATIONS:
            drops = trend(load_sweep.display_values, load_sweep.sr[(loc, s)]).drops
            n_falls += len(drops)
            n_shared += len(set(drops) & set(t.drops))
    claims.append(_growth_claim(
        load_sweep,
        "SR amplitude grows with radial load (0.5 mm defect), for both races and senses",
        "4.2, 4.3, Fig. 13; conclusion 3(i)",
        "A larger load compresses the rollers more, so a roller entering the defect "
        "releases more force. But SR measures the whole signal, and the healthy bearing "
        "vibrates too (varying compliance: rollers passing the load direction at Z f_c = "
        f"{notes['load_zone_hz']['co']:.0f} Hz in co-rotation, "
        f"{notes['load_zone_hz']['counter']:.1f} Hz in counter-rotation). Its SR (dashed "
        "in Fig. 13) is, for " + "; for ".join(background) + f". {n_shared} of the "
        f"{n_falls} falls of the defect curves coincide with a fall of this background. "
        "Where the background is a large share (co-rotation), SR follows the defect-free "
        "vibration, whose own load dependence is not monotonic in this model (its cause is "
        "not isolated here; the linearised natural frequencies shift with load across "
        "harmonics of Z f_c).",
    ))
    rates = notes["impact_rate"]
    # 5. Counter-rotation > co-rotation (4.3, conclusion 3(ii)).
    claims.append(_compare_claim(
        (width_sweep, load_sweep),
        "SR amplitude is larger in counter-rotation than in co-rotation",
        "3.3, 4.3; conclusion 3(ii)",
        [(LOCATION_NAMES[loc], (loc, "counter"), (loc, "co")) for loc in LOCATIONS],
        "In counter-rotation the rollers strike the defect "
        + ", ".join(f"{rates[(loc, 'counter')] / rates[(loc, 'co')]:.1f}x" for loc in LOCATIONS)
        + " as often (outer, inner race) and roll over it faster, so more and sharper "
          "impulses fall in the same time (the paper's reasoning, which the model follows "
          "where it holds).",
    ))
    # 6. Inner > outer (4.3, conclusion 3(iii)).
    claims.append(_compare_claim(
        (width_sweep, load_sweep),
        "SR amplitude is larger for an inner-race defect than for an outer-race defect",
        "3.3, 4.3; conclusion 3(iii)",
        [(SENSE_NAMES[s], ("inner_race", s), ("outer_race", s)) for s in ("co", "counter")],
        "The inner-race defect is struck "
        + ", ".join(f"{rates[('inner_race', s)] / rates[('outer_race', s)]:.2f}x"
                    for s in ("co", "counter"))
        + " as often (co, counter), and on the smaller inner raceway the same width spans a "
          "larger angle. Both defects move through the load zone here (the inner one at "
          "|f_i|, the outer one at |f_o|), so neither is loaded all the time.",
    ))
    # 7. Load matters more than size (4.3).
    w_gain = {k: float(v[-1] / v[0]) for k, v in width_sweep.sr.items()}
    l_gain = {k: float(v[-1] / v[0]) for k, v in load_sweep.sr.items()}
    n_more = sum(l_gain[k] > w_gain[k] for k in w_gain)
    claims.append(Claim(
        claim="The SR trend is more pronounced with load than with defect size",
        source="4.3",
        model="; ".join(f"{_label(*k)}: x{l_gain[k]:.2f} over the loads vs x{w_gain[k]:.2f} "
                        "over the widths" for k in w_gain),
        verdict=_fraction_verdict(n_more, len(w_gain)),
        where=f"{n_more} of {len(w_gain)} curves",
        why="Depends on the grids: the paper does not give its load range; this run uses "
            f"{_fmt_grid(load_sweep.display_values[[0, -1]], 'N')} (first, last) against "
            f"widths {_fmt_grid(width_sweep.display_values[[0, -1]], 'mm')}. Once the "
            "roller unloads completely inside the defect (see the size claim) the width "
            "stops mattering while the released load keeps growing with the radial load.",
    ))
    return tuple(claims)
