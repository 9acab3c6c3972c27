"""Every real recording of ``../shared/data/real`` through :func:`diagnose` (skipped when absent).

The figures pinned here are the ones the diagnosis scored when they were last
measured (``python bench/bench_diagnose.py --real`` prints the same tables
with the textbook baseline beside them). A change that loses a right answer
fails; a change that gains one must raise the pin. Nothing here names a file
to excuse: the pins are counts per data set and class, for the 57 shared
records. On a folder that holds another set of records the pinned counts
skip, saying so, and the checks that hold for any set still run.
"""

from __future__ import annotations

import collections
from concurrent.futures import ThreadPoolExecutor

import pytest

from cmtool.diagnose import Verdict, diagnose
from cmtool.io import read_cwru_mat

import real_data

# (data set, true class) -> right answers, of the records held
PINNED_RIGHT = {
    ("CWRU", "healthy"): 1, ("CWRU", "inner_race"): 11, ("CWRU", "outer_race"): 6,
    ("CWRU", "rolling_element"): 3, ("HIT-SM", "healthy"): 1, ("HIT-SM", "inner_race"): 5,
    ("HIT-SM", "outer_race"): 5, ("MFPT", "inner_race"): 1, ("MFPT", "outer_race"): 1,
    ("UESTC", "healthy"): 3, ("UESTC", "inner_race"): 2, ("UESTC", "outer_race"): 1,
}
PINNED_Y_GRADED_RIGHT = 18          # of the CWRU 12 kHz drive-end records graded Y1/Y2
PINNED_ELEMENT_AS_RACE = 2          # rolling-element records given a race fault
PINNED_UNDOCUMENTED_FALSE_ALARMS = 1  # healthy records of assumed geometry (UESTC) called faulty


@pytest.fixture(scope="module")
def outcomes(real_data_dir):
    records = real_data.records(real_data_dir)

    def run(rec):
        try:  # one unreadable entry spoils no other record's check
            recording = real_data.recording(rec, real_data_dir)
        except (OSError, ValueError) as exc:  # RecordingError is a ValueError
            return rec, f"not read: {exc}"
        return rec, diagnose(recording)

    with ThreadPoolExecutor(2) as pool:  # diagnose() is thread-safe
        return list(pool.map(run, records))


@pytest.fixture(scope="module")
def diagnosed(outcomes):
    """The outcomes of the records that were read."""
    return [(rec, res) for rec, res in outcomes if not isinstance(res, str)]


def test_every_manifest_entry_is_read_and_gets_a_verdict(outcomes, real_manifest):
    assert len(outcomes) == len(real_manifest)
    unread = {rec.file: res for rec, res in outcomes if isinstance(res, str)}
    assert not unread
    for rec, res in outcomes:
        assert res.fault in set(Verdict), rec.file
        assert res.notes or res.is_faulty, rec.file  # a verdict without a fault says why


def test_right_answers_per_source_and_class_hold(diagnosed, pinned_manifest):
    right = collections.Counter()
    held = collections.Counter()
    for rec, res in diagnosed:
        held[(rec.dataset, rec.label)] += 1
        right[(rec.dataset, rec.label)] += str(res.fault) == rec.label
    assert set(held) == set(PINNED_RIGHT)
    lost = {k: (right[k], n) for k, n in PINNED_RIGHT.items() if right[k] < n}
    assert not lost, f"fewer right than pinned (now, pinned): {lost}"


def test_no_fault_claimed_on_a_healthy_record_of_documented_geometry(diagnosed):
    alarms = [(rec.file, str(res.fault)) for rec, res in diagnosed
              if rec.label == "healthy" and rec.documented and res.is_faulty]
    assert not alarms


def test_false_alarms_on_assumed_geometry_do_not_grow(diagnosed, pinned_manifest):
    alarms = [rec.file for rec, res in diagnosed
              if rec.label == "healthy" and not rec.documented and res.is_faulty]
    assert len(alarms) <= PINNED_UNDOCUMENTED_FALSE_ALARMS, alarms


def test_rolling_element_records_given_a_race_fault_do_not_grow(diagnosed, pinned_manifest):
    wrong = [rec.file for rec, res in diagnosed if rec.label == "rolling_element"
             and res.fault in (Verdict.INNER_RACE, Verdict.OUTER_RACE)]
    assert len(wrong) <= PINNED_ELEMENT_AS_RACE, wrong


def test_smith_randall_diagnosable_records(diagnosed, pinned_manifest):
    graded = [(rec, res) for rec, res in diagnosed if rec.grade and rec.grade.startswith("Y")]
    right = sum(str(res.fault) == rec.label for rec, res in graded)
    assert len(graded) == 21
    assert right >= PINNED_Y_GRADED_RIGHT


def test_race_faults_of_documented_geometry_get_no_millimetres_below_the_resolvable_limit(
        diagnosed):
    for rec, res in diagnosed:
        sev = res.severity
        if sev.defect_width_mm is not None:
            assert sev.resolvable_mm is not None
            assert sev.defect_width_mm >= sev.resolvable_mm, rec.file


@pytest.mark.parametrize("name", ["cwru_12k_de_105.mat", "cwru_12k_de_106.mat"])
def test_the_verdict_does_not_depend_on_the_order_of_the_channels(real_file, name):
    # all three channels reach the bounded level of a strong family; which came first decided,
    # and the fan-end or base channel's non-impulsive band turned inner_race into healthy
    rec = read_cwru_mat(real_file(name), fs=12000)
    names = rec.channel_names
    results = [diagnose(rec.select(*names[k:], *names[:k])) for k in range(len(names))]
    assert len({(str(r.fault), r.channel, r.confidence) for r in results}) == 1
    assert results[0].fault is Verdict.INNER_RACE
