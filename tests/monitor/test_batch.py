"""Collections of recordings: the trend of a simulated history and the incremental index."""

from __future__ import annotations

import json
import logging
import os
import shutil
import stat

import numpy as np
import pytest

from cmtool.exceptions import InvalidParameterError, RecordingError
from cmtool.io import open_recording
from cmtool.monitor import State, TrendConfig, assess_trends, collect_points, diagnose_files
from cmtool.monitor._index import INDEX_NAME

from .conftest import BASELINE, new_recording
from badfiles import held_open_for_writing


def _trend(points):
    return assess_trends(points, TrendConfig(baseline_count=BASELINE))


def test_the_history_warns_then_alarms_on_the_faulty_asset_only(history_points):
    trend = _trend(history_points)
    healthy, faulty = trend.assets
    assert (healthy.asset, faulty.asset) == ("fan-1", "fan-2")
    assert [str(a.state) for a in healthy.assessments] == ["ok"] * 8
    states = [a.state.rank for a in faulty.assessments]
    assert states[:4] == [0] * 4  # before the defect
    assert states == sorted(states) and states[-1] == 2
    first_warning, first_alarm = faulty.first("warning"), faulty.first("alarm")
    assert first_warning.start_time < first_alarm.start_time
    assert [p.fault for p in faulty.points[4:]] == ["outer_race"] * 4


def test_points_carry_identity_and_si_indicators(history_points, history_master):
    p = history_points[0]
    assert (p.asset, p.measurement_point, p.channel) == ("fan-1", "DE", "casing_x")
    assert p.start_time.isoformat() == "2026-03-01T06:00:00+00:00"
    # the RMS of the recording's first channel in m/s^2 (the model's healthy vibration plus
    # the spec's 0.713 m/s^2 background)
    with open_recording(history_master / "fan-1" / "fan-1_DE_20260301T060000Z.h5") as f:
        x = f.read().channel_si(0)
    assert p.indicators["acceleration_rms"] == pytest.approx(np.sqrt(np.mean(x * x)), rel=1e-3)
    assert p.indicators["acceleration_rms"] > 0.713
    assert 0 < p.indicators["velocity_rms"] < 2e-3


def test_a_second_run_reads_only_the_new_recordings(history, caplog):
    first = collect_points([history], jobs=1)
    assert (first.analysed, first.reused) == (16, 0)
    index = json.loads((history / "fan-1" / INDEX_NAME).read_text())
    assert index["format"] == "cmtool-trend-index" and len(index["entries"]) == 8
    again = collect_points([history], jobs=1)
    assert (again.analysed, again.reused) == (0, 16)
    assert again.points == first.points
    # one new recording: only it is read
    newest = sorted((history / "fan-1").glob("*.h5"))[-1]
    shutil.copy(newest, newest.with_name("fan-1_DE_20260309T060000Z.h5"))
    third = collect_points([history], jobs=1)
    assert (third.analysed, third.reused) == (1, 16)


def test_changed_and_vanished_files(history):
    collect_points([history], jobs=1)
    files = sorted((history / "fan-2").glob("*.h5"))
    # replace a healthy recording by a faulty one (new content, new size/time)
    shutil.copy(files[-1], files[0])
    os.utime(files[0], ns=(1, 1))
    files[1].unlink()
    out = collect_points([history], jobs=1)
    assert (out.analysed, out.reused) == (1, 14)
    changed = [p for p in out.points if p.file == str(files[0])][0]
    assert changed.fault == "outer_race"
    entries = json.loads((history / "fan-2" / INDEX_NAME).read_text())["entries"]
    assert files[1].name not in entries and len(entries) == 7


def test_a_corrupt_index_is_ignored_and_rewritten(history, caplog):
    collect_points([history / "fan-1"], jobs=1)
    (history / "fan-1" / INDEX_NAME).write_text("{ not json")
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        out = collect_points([history / "fan-1"], jobs=1)
    assert out.analysed == 8 and "ignoring the trend index" in caplog.text
    assert json.loads((history / "fan-1" / INDEX_NAME).read_text())["entries"]


def test_an_entry_changed_by_hand_is_analysed_again(history):
    # a point with a line break in its asset could only be typed into the index: printed as
    # read it would split the summary's lines
    collect_points([history / "fan-1"], jobs=1)
    path = history / "fan-1" / INDEX_NAME
    index = json.loads(path.read_text())
    name = sorted(index["entries"])[0]
    index["entries"][name]["point"]["asset"] = "fan-1\nALARM"
    path.write_text(json.dumps(index))
    out = collect_points([history / "fan-1"], jobs=1)
    assert (out.analysed, out.reused) == (1, 7)
    assert {p.asset for p in out.points} == {"fan-1"}


@pytest.mark.parametrize("entry", [5, [1], "x", None])
def test_an_entry_that_is_not_an_object_is_analysed_again(history, caplog, entry):
    # an entry of a number or a list raised AttributeError: a traceback, exit code 1
    collect_points([history / "fan-1"], jobs=1)
    path = history / "fan-1" / INDEX_NAME
    index = json.loads(path.read_text())
    name = sorted(index["entries"])[0]
    index["entries"][name] = entry
    path.write_text(json.dumps(index))
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        out = collect_points([history / "fan-1"], jobs=1)
    assert (out.analysed, out.reused) == (1, 7) and len(out.points) == 8
    if entry is not None:  # null is no entry at all
        assert f"ignoring the trend index entry of {history / 'fan-1' / name}: not a JSON " \
               "object" in caplog.text
    assert isinstance(json.loads(path.read_text())["entries"][name], dict)


@pytest.mark.parametrize("text", ["[" * 100000, "[" * 500 + "]" * 500])
def test_a_too_deeply_nested_index_is_ignored_and_rewritten(history, caplog, text):
    (history / "fan-1" / INDEX_NAME).write_text(text)
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        out = collect_points([history / "fan-1"], jobs=1)
    assert out.analysed == 8 and "nested more than 100 levels deep" in caplog.text
    assert json.loads((history / "fan-1" / INDEX_NAME).read_text())["entries"]


def test_other_options_invalidate_the_index(history):
    collect_points([history / "fan-1"], jobs=1)
    out = collect_points([history / "fan-1"], jobs=1, channel="casing_y")
    assert out.analysed == 8 and {p.channel for p in out.points} == {"casing_y"}


def test_an_edited_bearing_file_invalidates_the_index(history, tmp_path):
    from cmtool import get_bearing

    geometry = get_bearing("skf-6205")
    path = tmp_path / "bearing.toml"

    def write(n_elements):
        path.write_text(f"""n_elements = {n_elements}
element_diameter_m = {geometry.element_diameter}
pitch_diameter_m = {geometry.pitch_diameter}
""")

    write(9)
    first = collect_points([history / "fan-1"], jobs=1, bearing=str(path))
    assert (first.analysed, first.reused) == (8, 0)
    assert collect_points([history / "fan-1"], jobs=1, bearing=str(path)).reused == 8
    write(10)  # the same file name, another bearing: no result of the old one is reused
    again = collect_points([history / "fan-1"], jobs=1, bearing=str(path))
    assert (again.analysed, again.reused) == (8, 0)


def test_a_folder_that_cannot_hold_the_index_still_trends(history, caplog):
    (history / "fan-1" / INDEX_NAME).mkdir()  # the index name is taken by a folder
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        out = collect_points([history / "fan-1"], jobs=1)
        again = collect_points([history / "fan-1"], jobs=1)
    assert out.analysed == again.analysed == 8
    assert "cannot write the trend index" in caplog.text


def test_an_index_that_is_a_fifo_is_ignored_without_blocking(history, tmp_path, caplog,
                                                             no_hang):
    folder = tmp_path / "two"
    folder.mkdir()
    for f in sorted((history / "fan-1").glob("*.h5"))[:2]:
        shutil.copy(f, folder / f.name)
    fifo = folder / INDEX_NAME
    os.mkfifo(fifo)  # neither read (its open would wait for a writer) nor written
    with caplog.at_level(logging.WARNING, logger="cmtool"):
        out = collect_points([folder], jobs=1)
    assert out.analysed == 2 and not out.errors
    assert f"ignoring the trend index {fifo}: not a regular file" in caplog.text
    assert "cannot write the trend index" in caplog.text
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)  # left as it is, like a folder there


def test_bad_files_are_reported_and_the_others_go_on(history):
    (history / "fan-1" / "broken.h5").write_bytes(b"not an hdf5 file")
    out = collect_points([history / "fan-1"], jobs=1, index=False)
    assert len(out.points) == 8 and out.bad_input
    (name, error), = out.errors.items()
    assert name.endswith("broken.h5") and "HDF5" in error


def test_a_file_being_written_is_skipped_and_read_next_time(history):
    busy = new_recording(history / "fan-1")
    with held_open_for_writing(busy):
        out = collect_points([history / "fan-1"], jobs=1)
        trend = assess_trends(out.points, skipped=out.skipped)
    assert len(out.points) == 8 and not out.errors and not out.bad_input
    (name, reason), = out.skipped.items()
    assert name == str(busy) and "locked by another process" in reason
    assert busy.name not in reason  # the file is named once, by whoever prints the reason
    assert "corrupt" not in reason
    assert trend.to_dict()["skipped"] == {str(busy): reason}
    entries = json.loads((history / "fan-1" / INDEX_NAME).read_text())["entries"]
    assert busy.name not in entries and len(entries) == 8  # not recorded as done
    again = collect_points([history / "fan-1"], jobs=1)
    assert (again.analysed, again.reused) == (1, 8) and not again.skipped
    assert len(again.points) == 9


def test_a_locked_file_is_not_bad_input_to_diagnose_files(history):
    # locked = being written: a transient condition a service retries, not a bad file
    busy = new_recording(history / "fan-1")
    good = sorted((history / "fan-1").glob("*.h5"))[0]
    with held_open_for_writing(busy):
        with diagnose_files([busy, good], jobs=1, ordered=True) as run:
            locked, other = run
    assert locked["file"] == str(busy) and "locked by another process" in locked["error"]
    assert locked["locked"] is True and locked["bad_input"] is False
    assert "error" not in other and "locked" not in other


def test_links_are_reported_by_their_own_path(history, tmp_path):
    folder = history / "fan-1"
    dangling = folder / "dangling.h5"
    dangling.symlink_to(tmp_path / "nonexistent" / "x.h5")
    first = sorted(folder.glob("fan-1_*.h5"))[0]
    link = tmp_path / "link.h5"
    link.symlink_to(first)
    out = collect_points([folder, link], jobs=1, index=False)
    assert len(out.points) == 8  # the link to a file already found is that file
    (name, error), = out.errors.items()
    assert name == str(dangling) and "dangling symbolic link" in error
    assert dangling.name not in error  # named once, by whoever prints the error
    only = collect_points([link], jobs=1, index=False)
    assert [p.file for p in only.points] == [str(link)]


def test_missing_paths_and_empty_folders(tmp_path):
    with pytest.raises(RecordingError, match="No such file or folder"):
        collect_points([tmp_path / "absent"])
    with pytest.raises(RecordingError, match="No recordings"):
        collect_points([tmp_path])
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        collect_points([tmp_path], colour="red")


def test_batch_options_are_checked_before_any_work(history):
    files = sorted(history.rglob("*.h5"))[:2]
    for kwargs, match in (({"jobs": 0}, "'jobs'"), ({"retries": -1}, "'retries'"),
                          ({"ordered": "yes"}, "'ordered'"), ({"scheduler": "nowhere"},
                                                              "'scheduler'")):
        with pytest.raises(InvalidParameterError, match=match):
            diagnose_files(files, **kwargs)


def test_retries_without_a_scheduler_are_refused_not_ignored(history):
    # local workers are never retried: retries=2 was silently dropped (the CLI refuses it)
    files = sorted(history.rglob("*.h5"))[:1]
    message = (r"^retries=2 is for scheduler runs \(a task whose Dask worker died\); local "
               r"runs are not retried\. Give scheduler= or leave retries at 0\.$")
    with pytest.raises(InvalidParameterError, match=message):
        diagnose_files(files, jobs=1, retries=2)
    with pytest.raises(InvalidParameterError, match=message):
        collect_points(files, index=False, retries=2)
    with diagnose_files(files, jobs=1, retries=0) as run:
        assert [o["file"] for o in run] == [str(files[0])]


def test_each_result_names_its_file_as_given(history, monkeypatch):
    # results named the absolute path of their job: each caller mapped it back by itself
    monkeypatch.chdir(history.parent)
    given = os.path.relpath(sorted(history.rglob("*.h5"))[0])
    with diagnose_files([given], jobs=1) as run:
        assert [o["file"] for o in run] == [given]


def test_local_pool_results_in_input_order_on_request(history):
    files = sorted(history.rglob("*.h5"))[::3]
    with diagnose_files(files, jobs=2, ordered=True, diagnosis=True, plot=True,
                        plot_dpi=40) as run:
        assert run.engine == "local" and run.n_workers == 2
        out = list(run)
    assert [o["file"] for o in out] == [str(f) for f in files]
    assert all(o["png"][:4] == b"\x89PNG" and "Verdict:" in o["summary"] for o in out)
    assert {o["diagnosis"]["fault"] for o in out} <= {"healthy", "outer_race"}


def test_the_healthy_asset_stays_ok_with_the_zone_rule(history_points):
    trend = assess_trends(history_points, TrendConfig(baseline_count=BASELINE,
                                                      machine_class="I"))
    assert trend.assets[0].state is State.OK
    assert all(a.zone == "A" for a in trend.assets[0].assessments)


def test_a_progress_that_is_not_callable_is_refused_at_the_entry(history):
    with pytest.raises(TypeError, match=r"progress must be a callable .* or None, got int"):
        collect_points([history], jobs=1, progress=5)
    assert not list(history.rglob(INDEX_NAME))  # refused before any recording was read


def test_a_dangling_link_given_by_name_is_an_unreadable_file(history, tmp_path):
    # it stopped the whole run with "No such file or folder"
    dangling = tmp_path / "dang.h5"
    dangling.symlink_to(tmp_path / "nonexistent.h5")
    first = sorted((history / "fan-1").glob("fan-1_*.h5"))[0]
    out = collect_points([dangling, first], jobs=1, index=False)
    assert [p.file for p in out.points] == [str(first)] and out.bad_input
    (name, error), = out.errors.items()
    assert name == str(dangling) and "dangling symbolic link" in error


def test_a_renamed_folder_names_its_recordings_anew(tmp_path, sample_dir):
    # recordings that name no asset are the folder's: the index kept the old folder's name,
    # and one machine's history split in two
    old = tmp_path / "pA"
    old.mkdir()
    for name in ("healthy_co_rotation.h5", "outer_race_co_rotation.h5"):
        shutil.copy(sample_dir / name, old / name)
    assert {p.asset for p in collect_points([old], jobs=1).points} == {"pA"}
    new = old.rename(tmp_path / "pB")
    out = collect_points([new], jobs=1)
    # named anew from the index: the files themselves did not change
    assert {p.asset for p in out.points} == {"pB"} and out.reused == 2


def test_a_folder_reached_through_a_link_of_another_name_keeps_its_index(tmp_path, sample_dir):
    # the index was keyed by the folder's name: each spelling threw away the other's index,
    # and files named through both in one run each kept only their own folder's entries
    real = tmp_path / "pA"
    real.mkdir()
    names = ("healthy_co_rotation.h5", "outer_race_co_rotation.h5")
    for name in names:
        shutil.copy(sample_dir / name, real / name)
    alias = tmp_path / "alias"
    alias.symlink_to(real)
    first = collect_points([real], jobs=1)
    assert first.analysed == 2
    through = collect_points([alias], jobs=1)
    assert (through.analysed, through.reused) == (0, 2)
    # a recording that names no asset is the folder's, as it is reached now
    assert {p.asset for p in through.points} == {"alias"}
    assert all(p.notes == ("the file names no asset: the folder name 'alias' stands in",)
               for p in through.points)
    again = collect_points([real], jobs=1)
    assert (again.reused, {p.asset for p in again.points}) == (2, {"pA"})
    assert [p.indicators for p in again.points] == [p.indicators for p in first.points]
    mixed = [real / names[0], alias / names[1]]
    (real / INDEX_NAME).unlink()
    assert collect_points(mixed, jobs=1).analysed == 2
    assert collect_points(mixed, jobs=1).reused == 2
    # a spelling whose name cannot stand in is analysed, and refused, as without an index
    bad = tmp_path / "p\nA"
    bad.symlink_to(real)
    out = collect_points([bad / names[0]], jobs=1)
    assert not out.points and "control character U+000A" in out.errors[str(bad / names[0])]


def test_a_file_replaced_during_its_analysis_is_analysed_again(history, monkeypatch):
    from cmtool.monitor import _batch

    files = sorted((history / "fan-2").glob("*.h5"))
    healthy, faulty = files[0], files[-1]
    real = _batch.run_job

    def replaced_after_reading(job):
        out = real(job)
        if job.path == os.path.abspath(healthy):  # read and analysed: now it changes
            shutil.copy(faulty, healthy)
            os.utime(healthy, ns=(1, 1))
        return out

    monkeypatch.setattr(_batch, "run_job", replaced_after_reading)
    first = collect_points([healthy], jobs=1)
    assert first.points[0].fault == "healthy"  # what was read
    monkeypatch.setattr(_batch, "run_job", real)
    again = collect_points([healthy], jobs=1)
    # the stored stamp is the old file's: the new file is read, not the old result reused
    assert (again.analysed, again.reused) == (1, 0)
    assert again.points[0].fault == "outer_race"
    assert (collect_points([healthy], jobs=1).reused) == 1


def test_one_path_given_as_a_str_or_path_is_one_path(history, monkeypatch):
    from pathlib import Path

    from cmtool.monitor import find_recordings, trend

    fan1 = history / "fan-1"
    assert find_recordings(str(fan1)) == find_recordings([str(fan1)])
    assert len(find_recordings(fan1)) == 8
    one = str(sorted(fan1.glob("*.h5"))[0])
    monkeypatch.chdir(history)
    # not the folders 'f', 'a', 'n', ... of its characters
    with pytest.raises(RecordingError, match="No such file or folder: 'fan'"):
        trend("fan", index=False, jobs=1)
    assert [a.asset for a in trend("fan-1", index=False, jobs=1).assets] == ["fan-1"]
    assert len(collect_points(Path("fan-1"), index=False, jobs=1).points) == 8
    with diagnose_files(one, jobs=1) as run:
        assert [out["file"] for out in run] == [one]
    # bytes would be iterated as numbers; '' would be the working folder
    with pytest.raises(TypeError, match="not bytes"):
        find_recordings(b"fan-1")
    for item in (b"fan-1", 1, None):  # inside a list: named, not a TypeError from os.walk
        with pytest.raises(TypeError, match=f"not {type(item).__name__} {item!r}"):
            collect_points([item], index=False, jobs=1)
    with pytest.raises(RecordingError, match="A recording path is empty"):
        diagnose_files("")


def test_bad_jobs_are_refused_even_when_the_index_has_every_file(history):
    from cmtool.monitor import trend

    collect_points([history], jobs=1)
    for jobs in (0, -2, 1.5):
        with pytest.raises(InvalidParameterError, match="'jobs'"):
            collect_points([history], jobs=jobs)
        with pytest.raises(InvalidParameterError, match="'jobs'"):
            trend([history], jobs=jobs)
    assert collect_points([history], jobs=1).reused == 16


@pytest.mark.parametrize(("fs", "n", "expected"), [
    (1e308, 5000, 5000),  # a minute of it is inf: bounded by the recording, no OverflowError
    (1e3, 10 ** 6, 60000), (1e3, 100, 100), (1e-3, 100, 2)])
def test_the_indicators_take_the_first_minute_whatever_the_rate(fs, n, expected):
    from cmtool.monitor._jobs import _indicator_samples

    assert _indicator_samples(fs, n) == expected


def test_a_huge_jobs_count_starts_at_most_twice_the_cpus(history, monkeypatch):
    # jobs=100000 started a process per file, however few CPUs shared them
    files = sorted(history.rglob("*.h5"))[:3]
    with diagnose_files(files, jobs=2, diagnosis=True, ordered=True) as run:
        expected = [o["diagnosis"] for o in run]
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    # the CPUs this process may run on, which the pool counts where the platform says
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(1)), raising=False)
    with diagnose_files(files, jobs=100_000, diagnosis=True, ordered=True) as run:
        assert run.engine == "local" and run.n_workers == 2
        assert [o["diagnosis"] for o in run] == expected


def test_an_index_written_with_the_folder_name_in_its_key_is_still_used(tmp_path, sample_dir,
                                                                        monkeypatch):
    # the folder's name left the key: every index written before was thrown away once,
    # each folder's recordings all analysed again
    import hashlib
    import json

    from cmtool.monitor import _index

    folder = tmp_path / "pA"
    folder.mkdir()
    for name in ("healthy_co_rotation.h5", "outer_race_co_rotation.h5"):
        shutil.copy(sample_dir / name, folder / name)
    options = []
    real_init = _index.TrendIndex.__init__
    monkeypatch.setattr(_index.TrendIndex, "__init__", lambda self, where, key: (
        options.append(key), real_init(self, where, key))[-1])
    assert collect_points([folder], jobs=1).analysed == 2
    index = json.loads((folder / INDEX_NAME).read_text())
    assert index["key"] == hashlib.sha256(options[0].encode()).hexdigest()
    # as it was written before: the options and, after a NUL, the folder's name
    index["key"] = hashlib.sha256(f"{options[0]}\0pA".encode()).hexdigest()
    (folder / INDEX_NAME).write_text(json.dumps(index))
    out = collect_points([folder], jobs=1)
    assert (out.analysed, out.reused) == (0, 2)
    assert json.loads((folder / INDEX_NAME).read_text())["key"] == \
        hashlib.sha256(options[0].encode()).hexdigest()  # saved with the key of now
    (folder / INDEX_NAME).write_text(json.dumps(index))  # the files named from inside it
    monkeypatch.chdir(folder)
    out = collect_points(["healthy_co_rotation.h5", "outer_race_co_rotation.h5"], jobs=1)
    assert (out.analysed, out.reused) == (0, 2)
    monkeypatch.chdir(tmp_path)
    index["key"] = hashlib.sha256(f"{options[0]}\0pB".encode()).hexdigest()
    (folder / INDEX_NAME).write_text(json.dumps(index))
    assert collect_points([folder], jobs=1).analysed == 2  # another folder's: not this one's


def test_two_runs_on_one_folder_keep_each_other_s_index_entries(history):
    # each run saved the index it had loaded plus its own points: the run that saved last
    # dropped the points the other had saved meanwhile, which the next run read again
    files = sorted(str(p) for p in (history / "fan-1").glob("*.h5"))
    first, second = files[:4], files[4:]
    calls = []

    def meanwhile(done, total):  # the first run has loaded its index: the second runs now
        if not calls:
            calls.append(collect_points(second, jobs=1))

    collect_points(first, jobs=1, progress=meanwhile)
    assert calls[0].analysed == len(second)
    again = collect_points(files, jobs=1)
    assert again.analysed == 0 and again.reused == len(files)


def test_points_carry_their_race_speeds_and_an_older_index_is_read_again(tmp_path, sample_dir,
                                                                         caplog):
    # the speeds the rises are compared at; an index of schema 1 holds points without them
    folder = tmp_path / "m"
    folder.mkdir()
    shutil.copy(sample_dir / "outer_race_counter_rotation.h5", folder / "r.h5")
    with open_recording(folder / "r.h5") as rec:
        cond = rec.condition
    (p,) = collect_points([folder], jobs=1).points
    assert (p.inner_race_hz, p.outer_race_hz) == (cond.inner_race_hz, cond.outer_race_hz)
    assert p.outer_race_hz < 0 < p.inner_race_hz
    index = json.loads((folder / INDEX_NAME).read_text())
    assert index["schema"] == 2
    index["schema"] = 1
    for entry in index["entries"].values():
        del entry["point"]["inner_race_hz"], entry["point"]["outer_race_hz"]
    (folder / INDEX_NAME).write_text(json.dumps(index))
    with caplog.at_level(logging.INFO, logger="cmtool.monitor"):
        out = collect_points([folder], jobs=1)
    assert (out.analysed, out.reused) == (1, 0) and out.points == (p,)
    assert "is of schema 1, before 2" in caplog.text and "WARNING" not in caplog.text


def test_a_linked_folder_is_searched_once_and_a_cycle_ends(tmp_path, sample_dir):
    # os.walk does not follow links: 'trend top' with top/link -> ../real found nothing
    from cmtool.monitor import find_recordings

    (tmp_path / "top").mkdir()
    (tmp_path / "real").mkdir()
    shutil.copy(sample_dir / "outer_race_co_rotation.h5", tmp_path / "real" / "a.h5")
    os.symlink("../real", tmp_path / "top" / "link")
    os.symlink("..", tmp_path / "real" / "loop")  # a cycle: real/loop/real/loop/...
    assert find_recordings(tmp_path / "top") == [str(tmp_path / "top" / "link" / "a.h5")]
    points = collect_points([tmp_path / "top"], jobs=1).points
    assert [p.asset for p in points] == ["link"]


def test_a_link_beside_its_target_leaves_the_recording_its_name(tmp_path, sample_dir):
    # following links first would name it by the link sorted before its target (asset
    # 'a_link' instead of 'z_real')
    from cmtool.monitor import find_recordings

    (tmp_path / "z_real" / "deep").mkdir(parents=True)
    shutil.copy(sample_dir / "outer_race_co_rotation.h5", tmp_path / "z_real" / "deep" / "r.h5")
    os.symlink("z_real/deep", tmp_path / "a_link")
    (tmp_path / "b").mkdir()
    os.symlink("../z_real", tmp_path / "b" / "up")
    assert find_recordings(tmp_path) == [str(tmp_path / "z_real" / "deep" / "r.h5")]


def test_a_folder_of_files_to_convert_says_so(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "97.MAT").write_bytes(b"")
    (tmp_path / "x.csv").write_text("1\n")
    (tmp_path / "readme.txt").write_text("notes\n")
    from cmtool.monitor import find_recordings

    with pytest.raises(RecordingError) as info:
        find_recordings(tmp_path)
    # the command hinted at lacked --fs: 'cmtool convert x.csv -o x.h5' says it is required
    assert str(info.value) == (
        f"No recordings (.h5, .hdf5 files) found in {str(tmp_path)!r}; 2 .mat/.csv file(s) "
        "there are read once converted (cmtool convert FILE -o FILE.h5, with --fs HZ, the "
        "sample rate, for a CSV or CWRU file).")
    (tmp_path / "sub" / "97.MAT").unlink()
    (tmp_path / "x.csv").unlink()
    with pytest.raises(RecordingError, match=r"found in '[^']*'\.$"):
        find_recordings(tmp_path)


def test_a_folder_walk_resolves_each_top_once_not_each_folder(tmp_path, sample_dir,
                                                              monkeypatch):
    # each folder's real path was resolved twice (10,000 files in 1000 folders: 0.33 -> 0.59 s)
    from cmtool.monitor import find_recordings

    for i in range(5):
        (tmp_path / "top" / f"a{i}" / "deep").mkdir(parents=True)
    shutil.copy(sample_dir / "outer_race_co_rotation.h5", tmp_path / "top" / "a0" / "deep" / "r.h5")
    os.symlink("../a0", tmp_path / "top" / "a4" / "link")  # followed, a folder seen before
    calls = []
    real = os.path.realpath

    def counted(path, *args, **kwargs):
        calls.append(os.fspath(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(os.path, "realpath", counted)
    assert find_recordings(tmp_path / "top") == [str(tmp_path / "top" / "a0" / "deep" / "r.h5")]
    # the folder given, the link, and the recording (one file, two paths, is one recording)
    assert len(calls) == 3
