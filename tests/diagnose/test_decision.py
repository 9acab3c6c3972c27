"""The decision rules, on families whose evidence is given."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from cmtool.diagnose import DiagnosisConfig, Verdict
from cmtool.diagnose._decision import Decision, decide, is_confirmed

CFG = DiagnosisConfig()  # detection 3, modulation 2, strong 6, ambiguity 2, kurtosis 0.5
MOD = {"inner_race": 30.0, "outer_race": 0.0, "rolling_element": 12.0}


def fam(fault, level, *, sidebands=None, kurtosis=2.0, untested=()):
    sb = MOD[fault] > 0
    return SimpleNamespace(fault=fault, log10_p=level,
                           sideband_log10_p=(5.0 if sidebands is None else sidebands) if sb else 0,
                           sideband_window_hz=0.1 if sb else 0.0,  # one bin of 0.1 Hz
                           sidebands=("x",) if sb else (), kurtosis=kurtosis,
                           untested_low=untested)


def run(families, *, impulsive=None, given=None, cfg=CFG, modulation=MOD):
    best = {f.fault: f for f in families}
    imp = {f: True for f in best} if impulsive is None else impulsive

    def explain_away(a, b):
        level = (given or {}).get((a.fault, b.fault), 0.0)
        return SimpleNamespace(log10_p=level)

    return decide(best, correction=0.0, modulation=modulation, df={f: 0.1 for f in best},
                  impulsive=imp, cfg=cfg, explain_away=explain_away)


def test_nothing_found_is_healthy_with_the_near_miss_noted():
    d = run([fam("inner_race", 2.0), fam("outer_race", 1.0), fam("rolling_element", 0.5)])
    assert d.verdict is Verdict.HEALTHY
    assert d.confidence == pytest.approx(0.9)  # one decade below the threshold
    assert "strongest is inner_race at 2.0" in d.notes[-1]


def test_a_family_whose_first_lines_are_race_harmonics_is_not_ruled_out():
    d = run([fam("inner_race", 2.0), fam("outer_race", 1.0, untested=(1, 2)),
             fam("rolling_element", 0.5, untested=(2,))])
    assert d.verdict is Verdict.INCONCLUSIVE and d.confidence == 0.0
    assert "rolling_element: 2x could not be tested" in d.notes[-2]
    assert "outer_race cannot be ruled out" in d.notes[-1]
    # one line left to test still rules a family out
    d = run([fam("inner_race", 2.0), fam("outer_race", 1.0, untested=(1,))])
    assert d.verdict is Verdict.HEALTHY and "outer_race: 1x could not be tested" in d.notes[-1]


def test_a_hidden_family_in_no_impulsive_band_leaves_no_doubt():
    # its first two lines on race harmonics, but nothing impulsive anywhere: rule 1 would not
    # claim it with those lines tested either, so the verdict is healthy
    families = [fam("inner_race", 2.0, kurtosis=0.1), fam("outer_race", 1.0, kurtosis=0.1,
                                                          untested=(1, 2))]
    d = run(families, impulsive={"inner_race": False, "outer_race": False})
    assert d.verdict is Verdict.HEALTHY
    assert "outer_race: 1x and 2x could not be tested" in " ".join(d.notes)
    assert "outer_race: in no impulsive band (envelope excess kurtosis 0.10 < 0.5)" in d.notes[-1]
    # in an impulsive band the same family is still in doubt
    d = run(families, impulsive={"inner_race": True, "outer_race": True})
    assert d.verdict is Verdict.INCONCLUSIVE


def test_a_family_found_is_claimed_with_its_margin_as_confidence():
    d = run([fam("outer_race", 5.0), fam("inner_race", 1.0), fam("rolling_element", 0.0)])
    assert d.verdict is Verdict.OUTER_RACE
    assert d.confidence == pytest.approx(0.99, abs=1e-9)


def test_no_impulsive_band_no_defect():
    d = run([fam("outer_race", 9.0, kurtosis=0.1), fam("inner_race", 0.0)],
            impulsive={"outer_race": False, "inner_race": True})
    assert d.verdict is Verdict.HEALTHY
    assert any("no impulsive band" in n for n in d.notes)


@pytest.mark.parametrize(("level", "sidebands", "verdict"), [
    (4.0, 3.0, Verdict.INNER_RACE),   # confirmed modulation
    (4.0, 1.0, Verdict.HEALTHY),      # not confirmed, not strong
    (7.0, 1.0, Verdict.INNER_RACE),   # not confirmed but strong
])
def test_the_predicted_modulation_confirms_or_a_strong_family_goes_without(level, sidebands,
                                                                           verdict):
    assert run([fam("inner_race", level, sidebands=sidebands)]).verdict is verdict


def test_a_family_explained_by_the_winner_is_set_aside():
    d = run([fam("outer_race", 7.0), fam("inner_race", 4.0)],
            given={("outer_race", "inner_race"): 1.0, ("inner_race", "outer_race"): 6.5})
    assert d.verdict is Verdict.OUTER_RACE
    assert any("explained by the lines of outer_race" in n for n in d.notes)


def test_the_runner_up_can_explain_the_leader():
    d = run([fam("outer_race", 7.0), fam("inner_race", 6.5)],
            given={("outer_race", "inner_race"): 6.0, ("inner_race", "outer_race"): 1.0})
    assert d.verdict is Verdict.INNER_RACE


@pytest.mark.parametrize(("win", "run_left", "verdict"), [
    (9.0, 5.0, Verdict.OUTER_RACE),      # both survive, a lead of 4 decades: the stronger wins
    (6.0, 5.0, Verdict.INCONCLUSIVE),    # both survive, comparable
])
def test_two_surviving_families(win, run_left, verdict):
    d = run([fam("outer_race", win), fam("inner_race", 5.5)],
            given={("outer_race", "inner_race"): run_left, ("inner_race", "outer_race"): win})
    assert d.verdict is verdict


@pytest.mark.parametrize(("win", "verdict"), [(9.0, Verdict.OUTER_RACE),
                                              (5.0, Verdict.INCONCLUSIVE)])
def test_families_on_shared_lines_only(win, verdict):
    d = run([fam("outer_race", win), fam("inner_race", 4.0)],
            given={("outer_race", "inner_race"): 0.0, ("inner_race", "outer_race"): 0.0})
    assert d.verdict is verdict


SHARED = {("rolling_element", "inner_race"): 0.0, ("inner_race", "rolling_element"): 0.0}


def shared_pair(element, inner, *, sb_element, sb_inner, **kw):
    return run([fam("rolling_element", element, sidebands=sb_element),
                fam("inner_race", inner, sidebands=sb_inner)], given=SHARED, **kw)


def by_sidebands_note(win, sb_win, run_, sb_run):
    return (f"{win} and {run_} are found only on the lines they share; the sidebands their "
            f"kinematics predict decide: {win} {sb_win:.1f}, {run_} {sb_run:.1f}")


@pytest.mark.parametrize(("sb_inner", "sb_element"), [
    (9.0, 1.0),   # only the weaker family's sidebands are confirmed
    (9.0, 6.0),   # both are, with a lead of 3 decades
    (7.0, 5.0),   # a lead of exactly ambiguity_log10_p
])
def test_on_shared_lines_the_weaker_family_wins_by_its_sidebands(sb_inner, sb_element):
    d = shared_pair(9.0, 6.5, sb_element=sb_element, sb_inner=sb_inner)
    assert d.verdict is Verdict.INNER_RACE
    assert d.notes[-1] == by_sidebands_note("inner_race", sb_inner, "rolling_element", sb_element)
    # the margin over the threshold, times the sidebands' lead (not the lines')
    assert d.confidence == pytest.approx((1 - 10 ** -3.5) * (1 - 10 ** -(sb_inner - sb_element)))


def test_on_shared_lines_sidebands_settle_a_pair_the_lines_cannot():
    # a lead of 1 decade in the lines is not enough; 7 decades in the sidebands are
    d = shared_pair(7.0, 6.0, sb_element=9.0, sb_inner=2.0)
    assert d.verdict is Verdict.ROLLING_ELEMENT
    assert d.notes[-1] == by_sidebands_note("rolling_element", 9.0, "inner_race", 2.0)
    assert d.confidence == pytest.approx((1 - 10 ** -4.0) * (1 - 10 ** -7.0))


@pytest.mark.parametrize(("sb_inner", "sb_element", "kw"), [
    (7.0, 5.0 + 1e-9, {}),   # a lead just under ambiguity_log10_p
    (1.5, 0.0, {}),          # a lead under it, neither confirmed
    # the leader's sidebands not confirmed: a lead alone does not decide
    (3.0, 0.0, {"cfg": DiagnosisConfig(modulation_log10_p=4.0)}),
    # spacings closer than the two search windows: the same bins, nothing to compare
    (9.0, 1.0, {"modulation": {**MOD, "rolling_element": 30.15}}),
])
def test_on_shared_lines_the_lines_decide_where_the_sidebands_do_not(sb_inner, sb_element, kw):
    d = shared_pair(9.0, 6.5, sb_element=sb_element, sb_inner=sb_inner, **kw)
    assert d.verdict is Verdict.ROLLING_ELEMENT
    assert d.notes[-1] == "inner_race (6.5) shares its lines with the stronger rolling_element"
    assert d.confidence == pytest.approx((1 - 10 ** -6.0) * (1 - 10 ** -3.5))


def test_on_shared_lines_a_family_without_predicted_sidebands_is_not_decided_by_them():
    # the outer race predicts no modulation (a stationary outer race): the lines decide
    d = run([fam("outer_race", 5.0), fam("inner_race", 4.0, sidebands=9.0)],
            given={("outer_race", "inner_race"): 0.0, ("inner_race", "outer_race"): 0.0})
    assert d.verdict is Verdict.INCONCLUSIVE


def test_a_third_family_still_shares_in_a_sideband_decision():
    d = run([fam("rolling_element", 9.0, sidebands=1.0), fam("inner_race", 6.5, sidebands=9.0),
             fam("outer_race", 6.4)], given=SHARED)
    assert d.verdict is Verdict.INNER_RACE
    # the outer race, 0.1 decade behind, weighs more than the sidebands' lead of 8
    assert d.confidence == pytest.approx((1 - 10 ** -3.5) * (1 - 10 ** -1.1))


def test_sidebands_do_not_overrule_a_family_that_survives_on_its_own_lines():
    d = run([fam("rolling_element", 9.0, sidebands=0.0), fam("inner_race", 6.5, sidebands=9.0)],
            given={("rolling_element", "inner_race"): 1.0, ("inner_race", "rolling_element"): 8.0})
    assert d.verdict is Verdict.ROLLING_ELEMENT


# --- the rules at their boundaries (each threshold is reached with >=, as documented) -----------

def match(sidebands=("x",), sideband_log10_p=2.0):
    return SimpleNamespace(sidebands=sidebands, sideband_log10_p=sideband_log10_p)


@pytest.mark.parametrize(("modulation", "df", "sidebands", "expected"), [
    (0.0, 0.0, ("x",), None),      # no modulation predicted (outer race)
    (-1.0, 0.1, ("x",), None),
    (0.2, 0.1, ("x",), None),      # closer than 3 bins: cannot be resolved
    (0.5, 0.1, ("x",), True),      # resolvable (and above 1 Hz is not required)
    (0.35, 0.1, ("x",), True),     # 3.5 bins: resolvable
    (1.5, 0.5, ("x",), True),      # exactly 3 bins: resolvable
    (20.0, 0.1, ("x",), True),
    (20.0, 0.1, (), None),         # no sideband was searched
])
def test_a_modulation_is_confirmable_when_predicted_and_resolvable(modulation, df, sidebands,
                                                                   expected):
    assert is_confirmed(match(sidebands), modulation, CFG, df) is expected


def test_the_modulation_is_confirmed_from_its_threshold_on():
    assert is_confirmed(match(sideband_log10_p=CFG.modulation_log10_p), 20.0, CFG, 0.1) is True
    assert is_confirmed(match(sideband_log10_p=CFG.modulation_log10_p - 1e-6), 20.0, CFG,
                        0.1) is False


def test_the_multiple_test_correction_is_subtracted():
    best = {"outer_race": fam("outer_race", 3.5)}
    d = decide(best, correction=1.0, modulation=MOD, df={"outer_race": 0.1},
               impulsive={"outer_race": True}, cfg=CFG, explain_away=None)
    assert d.verdict is Verdict.HEALTHY
    assert "strongest is outer_race at 2.5" in d.notes[-1]
    assert d.confidence == pytest.approx(1 - 10 ** -0.5)


def test_a_family_at_the_detection_threshold_is_found():
    d = run([fam("outer_race", CFG.detection_log10_p)])
    assert d.verdict is Verdict.OUTER_RACE and d.confidence == 0.0


def test_a_family_without_its_sidebands_is_found_from_the_strong_threshold_on():
    d = run([fam("inner_race", CFG.strong_log10_p, sidebands=1.0)])
    assert d.verdict is Verdict.INNER_RACE
    d = run([fam("inner_race", 4.0, sidebands=1.0)])
    assert d.verdict is Verdict.HEALTHY
    assert d.notes[0] == ("inner_race: harmonics found (4.0) but not the predicted sidebands "
                          "(1.0 < 2), and not strong enough without them (< 6)")


def test_a_family_outside_any_impulsive_band_is_noted_and_counts_as_not_found():
    d = run([fam("outer_race", CFG.detection_log10_p, kurtosis=0.1)],
            impulsive={"outer_race": False})
    assert d.verdict is Verdict.HEALTHY
    assert d.notes[0].startswith("outer_race: harmonics found (3.0) but in no impulsive band "
                                 "(envelope excess kurtosis 0.10 < 0.5)")
    assert d.confidence == 0.0  # capped at the threshold: no confidence in "healthy" either
    assert "strongest is outer_race at 3.0" in d.notes[-1]
    d = run([fam("outer_race", 9.0, kurtosis=0.1)], impulsive={"outer_race": False})
    assert d.confidence == 0.0


def test_a_family_below_the_threshold_outside_any_impulsive_band_is_not_noted():
    d = run([fam("outer_race", 2.0, kurtosis=0.1)], impulsive={"outer_race": False})
    assert len(d.notes) == 1 and d.notes[0].startswith("no fault family found")


def test_a_non_impulsive_family_does_not_stop_the_others_being_tested():
    d = run([fam("outer_race", 9.0, kurtosis=0.1), fam("inner_race", 7.0)],
            impulsive={"outer_race": False, "inner_race": True})
    assert d.verdict is Verdict.INNER_RACE


def test_no_family_to_test_is_inconclusive():
    d = run([])
    assert d == Decision(Verdict.INCONCLUSIVE, 0.0, None, ("no family could be tested",))


def test_the_near_miss_is_the_deciding_family_of_a_healthy_verdict():
    near = fam("inner_race", 2.0)
    d = run([near, fam("outer_race", 1.0)])
    assert d.winner is near


def test_each_line_that_cannot_be_tested_is_named():
    hidden = fam("outer_race", 1.0, untested=(1, 2))
    d = run([fam("inner_race", 2.0), hidden, fam("rolling_element", 0.5, untested=(1, 2))])
    assert d.verdict is Verdict.INCONCLUSIVE
    assert "outer_race: 1x and 2x could not be tested: on a line of the healthy machine " \
           "(race-speed, mains or load-zone harmonic)" in d.notes
    assert d.notes[-1].startswith("inconclusive: outer_race, rolling_element cannot be ruled out")
    assert d.winner.fault == "inner_race"  # the near miss, not a hidden family


def test_the_strongest_family_is_tested_first():
    # both survive without the other's lines; inner leads by 5 decades
    d = run([fam("outer_race", 5.0), fam("inner_race", 9.0)],
            given={("inner_race", "outer_race"): 4.0, ("outer_race", "inner_race"): 9.0})
    assert d.verdict is Verdict.INNER_RACE
    assert "a weaker outer_race family (5.0) is found too, also without the lines of " \
           "inner_race" in d.notes


def test_a_runner_up_left_at_the_threshold_survives():
    d = run([fam("outer_race", 9.0), fam("inner_race", 5.0)],
            given={("outer_race", "inner_race"): CFG.detection_log10_p,
                   ("inner_race", "outer_race"): 9.0})
    assert d.verdict is Verdict.OUTER_RACE
    assert any(n.startswith("a weaker inner_race family") for n in d.notes)


def test_a_leader_left_at_the_threshold_survives():
    d = run([fam("outer_race", 9.0), fam("inner_race", 5.0)],
            given={("outer_race", "inner_race"): 4.0,
                   ("inner_race", "outer_race"): CFG.detection_log10_p})
    assert d.verdict is Verdict.OUTER_RACE


def test_a_lead_of_exactly_the_ambiguity_margin_decides():
    lead = CFG.ambiguity_log10_p
    d = run([fam("outer_race", 7.0), fam("inner_race", 6.0)],
            given={("outer_race", "inner_race"): 7.0 - lead, ("inner_race", "outer_race"): 7.0})
    assert d.verdict is Verdict.OUTER_RACE
    d = run([fam("outer_race", 4.0 + lead), fam("inner_race", 4.0)],
            given={("outer_race", "inner_race"): 0.0, ("inner_race", "outer_race"): 0.0})
    assert d.verdict is Verdict.OUTER_RACE
    assert d.notes[-1] == "inner_race (4.0) shares its lines with the stronger outer_race"


def test_comparable_surviving_families_are_inconclusive_with_the_reason():
    lead = run([fam("outer_race", 6.0)]).winner
    d = run([lead, fam("inner_race", 5.5)],
            given={("outer_race", "inner_race"): 5.0, ("inner_race", "outer_race"): 6.0})
    assert d == Decision(Verdict.INCONCLUSIVE, 0.0, lead, (
        "two fault families found: outer_race (6.0) and inner_race (5.5), each also without "
        "the other's lines; comparable evidence, not deciding",))


def test_comparable_families_on_shared_lines_are_inconclusive_with_the_reason():
    lead = fam("outer_race", 5.0)
    d = run([lead, fam("inner_race", 4.0)],
            given={("outer_race", "inner_race"): 0.0, ("inner_race", "outer_race"): 0.0})
    assert d == Decision(Verdict.INCONCLUSIVE, 0.0, lead, (
        "outer_race and inner_race are found only on the lines they share; not deciding",))


def test_the_confidence_is_the_margin_less_the_runner_ups_share():
    # outer 7 explains inner 6.5 away: margin 4 decades, lead 0.5 decades
    d = run([fam("outer_race", 7.0), fam("inner_race", 6.5)],
            given={("outer_race", "inner_race"): 1.0, ("inner_race", "outer_race"): 6.5})
    assert d.verdict is Verdict.OUTER_RACE
    assert d.confidence == pytest.approx((1 - 1e-4) * (1 - 10 ** -1.5), rel=1e-12)
    # three admitted families: the share is that of the strongest other one
    d = run([fam("outer_race", 7.0), fam("inner_race", 6.5), fam("rolling_element", 4.0)],
            given={("outer_race", "inner_race"): 1.0, ("inner_race", "outer_race"): 6.5})
    assert d.confidence == pytest.approx((1 - 1e-4) * (1 - 10 ** -1.5), rel=1e-12)


def test_the_confidence_is_never_negative():
    # inner (4) explains the far stronger outer (9) away: the winner trails the other by 5
    d = run([fam("outer_race", 9.0), fam("inner_race", 4.0)],
            given={("outer_race", "inner_race"): 4.0, ("inner_race", "outer_race"): 1.0})
    assert d.verdict is Verdict.INNER_RACE
    assert d.confidence == 0.0
